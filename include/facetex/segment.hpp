// facetex/segment.hpp — green-screen keying: an 8-bit matte, a cut-out and a report (SPEC.md section 2.5).
//
// Pipeline (integer arithmetic except the binary64 steps of Otsu, which are specified operation by operation;
// same bytes for any thread count, CPU or compiler):
//   1. key colour K: the per-channel lower median of the image border (a frame `border` pixels wide), or given;
//      an estimated key must be saturated green, else the call fails with "no green background detected: ...";
//   2. per-pixel key distance D in 0..255 (0 = exactly the key, 255 = far from it):
//        hue     (chromatic key): circular hue distance to K's hue, gated by saturation and value;
//        chroma  (chromatic key, default): dominance of K's strongest channel, D = (255 - (P[c] - max(other two))) >> 1;
//        distance (neutral key, e.g. a dark backdrop; chosen automatically when K is not saturated):
//                 Chebyshev distance max |P - K| over R, G, B;
//   3. threshold T on the histogram of D: Otsu (default), BHT, or given; an automatic T is raised to at least
//      D(K) + min_key_margin; foreground is D > T;
//   4. cleanup: optional morphological open then close (square (2r+1)^2 windows clipped at the image border),
//      keep the largest connected foreground component (4- or 8-connectivity), fill background components that
//      do not touch the image border (holes; the complementary connectivity is used for background);
//   5. soft alpha: pixels within `soft_radius` (Chebyshev) of the hard matte's boundary get a linear ramp of D
//      around T (half-width `soft_width`), kept on their side of 128 so that (matte >= 128) == hard matte;
//   6. cut-out: RGBA, colour of every pixel with alpha > 0 (despilled on request: the key's dominant channel is
//      limited to the larger of the other two, G <- min(G, max(R, B)) for green), alpha = matte; 0 elsewhere.
//
// Memory layout: the matte is a 1-channel Image (0 background ... 255 foreground) of the input's size; the
// cut-out a 4-channel RGBA Image of the same size. Input: 3 (RGB) or 4 (RGBA, alpha ignored) channels.
#pragma once

#include "facetex/color.hpp"
#include "facetex/common.hpp"
#include "facetex/image.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace facetex {

enum class KeyMeasure { hue, chroma, distance };
enum class ThresholdMethod { otsu, bht, fixed };

const char* to_string(KeyMeasure m);
const char* to_string(ThresholdMethod m);

struct SegmentOptions {
    // Key colour R, G, B; nullopt (default) = estimated from the image border.
    std::optional<std::array<std::uint8_t, 3>> key;
    // Border frame width in pixels for the key estimate; 0 (default) = min(16, max(1, min(width, height) / 64)).
    int border = 0;
    // Measure for a chromatic key (key S >= min_key_saturation and V >= min_value). A neutral key always uses
    // KeyMeasure::distance. Default: chroma (measured better than hue on the shared captures: IoU 0.997-0.998 vs
    // 0.991-0.996, lit skin in shadow drifts toward yellow hues).
    KeyMeasure measure = KeyMeasure::chroma;
    ThresholdMethod method = ThresholdMethod::otsu;
    int threshold = 0;  // used when method == fixed, 0..254
    // Automatic thresholds are raised to at least D(K) + min_key_margin (D(K) = the key's own distance: 0 for
    // hue and distance, (255 - (K[c] - max(others))) >> 1 for chroma). Default 8.
    int min_key_margin = 8;
    // Gates of the hue measure (8-bit S and V, 0..255): a pixel with S < min_saturation or V < min_value is not
    // key-coloured (D = 255). Defaults 48 and 32.
    int min_saturation = 48;
    int min_value = 32;
    // A key is chromatic when its S >= min_key_saturation (default 64) and V >= min_value.
    int min_key_saturation = 64;
    // Estimated keys: at least this per-mille of border pixels must be within 15 hue steps (30 degrees) of
    // the key and pass the gates (default 500 = half).
    int min_border_key_permille = 500;
    int connectivity = 8;     // 4 or 8, for foreground components (background uses the other one)
    bool keep_largest = true;
    bool fill_holes = true;
    int open_radius = 0;      // 0 = off; else erode then dilate with a (2r+1)^2 square
    int close_radius = 0;     // 0 = off; else dilate then erode (after the opening)
    int soft_radius = 2;      // 0 = hard matte
    int soft_width = 16;      // ramp half-width in D units, >= 1
    bool despill = false;
    bool make_cutout = true;
    int threads = 0;          // 0 = default_threads(); segment_green_screen_reference ignores it
};

struct SegmentReport {
    std::array<std::uint8_t, 3> key{};  // R, G, B
    Hsv8 key_hsv;                       // H in 0..179
    bool key_estimated = false;
    int border = 0;                     // frame width used for the estimate (0 when the key was given)
    double border_key_fraction = 0.0;   // border pixels near the key (estimated keys only)
    KeyMeasure measure = KeyMeasure::chroma;
    ThresholdMethod method = ThresholdMethod::otsu;
    int threshold = 0;                  // T: foreground is D > T (after the key margin)
    int key_distance = 0;               // D(K), the key colour's own distance
    int ramp_lo = 0, ramp_hi = 0;       // soft alpha goes 0 -> 255 over D in [ramp_lo, ramp_hi]
    int components = 0;                 // foreground components after open/close, before keep-largest
    int holes_filled = 0;               // background components turned foreground
    std::uint64_t foreground_pixels = 0;  // matte >= 128
    double foreground_fraction = 0.0;     // foreground_pixels / (width * height)
    std::uint64_t soft_pixels = 0;        // pixels in the soft band
};

// Working memory of the fast path, kept in the result so that repeated calls on images of one size reuse it
// (fresh pages are expensive on some hosts). Contents are unspecified between calls.
struct SegmentScratch {
    std::vector<std::uint8_t> a, b;
};

struct SegmentResult {
    Image matte;     // 1 channel
    Image cutout;    // 4 channels RGBA (empty when make_cutout is false)
    Image distance;  // 1 channel, D per pixel (kept for diagnostics)
    SegmentReport report;
    SegmentScratch scratch;
};

// Errors (Error::message; file empty): "no green background detected: ...", "no foreground found: ...",
// "invalid segment options: ...". Contract: img has 3 or 4 channels.
Result<SegmentResult> segment_green_screen(ConstImageView img, const SegmentOptions& options = {});
// Same, into `out`, reusing its images and scratch when they already have the right size. On error `out`'s
// contents are unspecified.
Status segment_green_screen(ConstImageView img, const SegmentOptions& options, SegmentResult& out);

// The reference path (segment_ref.cpp): the slow, obvious implementation of every step on one thread
// (per-pixel windows, flood fills, the scalar HSV kernel). Same results, errors and bytes as
// segment_green_screen; the tests compare them byte for byte.
Result<SegmentResult> segment_green_screen_reference(ConstImageView img, const SegmentOptions& options = {});
Status segment_green_screen_reference(ConstImageView img, const SegmentOptions& options, SegmentResult& out);

// Building blocks, exposed for tests and other stages.
// Per-channel lower median of the border frame: the smallest v whose cumulative count reaches (n + 1) / 2.
std::array<std::uint8_t, 3> border_median(ConstImageView img, int border);
// Square (2r+1)^2 min (erode) / max (dilate) of a 1-channel image, window clipped at the image border.
Image erode_square(ConstImageView img, int radius, int threads = 0);
Image dilate_square(ConstImageView img, int radius, int threads = 0);

}  // namespace facetex
