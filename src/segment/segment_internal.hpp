// Internal to the green-screen keying (facetex/segment.hpp, SPEC.md 2.5): the steps both paths chain, shared
// helpers and the key-distance formulas. Files:
//   segment_steps.cpp  steps shared by both paths: key colour (1), threshold (3), ramp and counts (5), cut-out (6)
//   segment.cpp        the fast path: SIMD distance rows, separable morphology, run-based components, the
//                      banded soft alpha; segment_green_screen chains the steps
//   segment_ref.cpp    the reference path: per-pixel windows and flood fills, one thread;
//                      segment_green_screen_reference chains the same steps with them
#pragma once

#include "facetex/segment.hpp"
#include "facetex/threshold.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

namespace facetex::segment_detail {

// Bands of kBand rows are the parallel items (fixed by the image size).
inline constexpr int kBand = 64;

inline int band_count(int h) { return (h + kBand - 1) / kBand; }

// fn(y0, y1) for every band, on up to `threads` threads (1: in order on this thread).
void for_bands(int height, int threads, const std::function<void(int y0, int y1)>& fn);

// "R,G,B" for messages.
std::string rgb_text(const std::array<std::uint8_t, 3>& k);

// ---------------------------------------------------------------------------------------------------------
// Key distance D (SPEC.md 2.5.2)
// ---------------------------------------------------------------------------------------------------------
struct Measure {
    KeyMeasure kind = KeyMeasure::hue;
    std::array<int, 3> key{};
    int key_hue = 0;
    int dominant = 1;  // channel index of the key's strongest channel (ties: G, then B, then R)
    int min_s = 48, min_v = 32;
};

// D = round(dh * 255 / 90) = (dh * 255 + 45) / 90 for the circular hue distance dh in 0..90.
inline std::uint8_t hue_distance_value(int h, int s, int v, const Measure& m) {
    if (s < m.min_s || v < m.min_v) return 255;
    int dh = std::abs(h - m.key_hue);
    if (dh > 90) dh = 180 - dh;
    return static_cast<std::uint8_t>((dh * 255 + 45) / 90);
}

inline std::uint8_t chroma_value(const std::uint8_t* p, const Measure& m) {
    const int c = m.dominant, o1 = c == 0 ? 1 : 0, o2 = c == 2 ? 1 : 2;
    int e = p[c] - std::max(p[o1], p[o2]);  // -255..255
    return static_cast<std::uint8_t>((255 - e) >> 1);
}

inline std::uint8_t rgb_distance_value(const std::uint8_t* p, const Measure& m) {
    int d = std::max(std::max(std::abs(p[0] - m.key[0]), std::abs(p[1] - m.key[1])), std::abs(p[2] - m.key[2]));
    return static_cast<std::uint8_t>(d);
}

// Reallocates img only when its size or channel count differs.
inline void ensure_image(Image& img, int w, int h, int c) {
    if (img.width == w && img.height == h && img.channels == c) return;
    img = Image(w, h, c);
}

// "invalid segment options: ..." for a value out of its range, else success.
Status validate(const SegmentOptions& o);

// The checks before step 1: img has 3 or 4 channels (asserted), is not empty, and the options are valid.
Status check_input(ConstImageView img, const SegmentOptions& o);

// Step 1: the key colour (given or the border median) and the measure it implies, into rep (key, key_hsv,
// key_estimated, border, border_key_fraction, measure). An estimated key that is not saturated green, or a
// border mostly far from it, is "no green background detected: ...".
Result<Measure> choose_key(ConstImageView img, const SegmentOptions& o, SegmentReport& rep);

// The histogram of D summed band by band in band order (band_hist: one per band).
Histogram256 sum_band_histograms(const std::vector<Histogram256>& band_hist);

// Step 3: T from the histogram (Otsu, BHT or given), raised to D(K) + min_key_margin when automatic, into
// rep (method, threshold, key_distance). No pixel above T is "no foreground found: ...".
Status choose_threshold(const Histogram256& hist, const Measure& m, const SegmentOptions& o, SegmentReport& rep);

// The binary image D > T (255) of rows in bands.
Image binarize(const Image& dist, std::uint8_t t, int threads);

// Step 5, the ramp: rep.ramp_lo/ramp_hi from T and soft_width.
void set_ramp(const SegmentOptions& o, SegmentReport& rep);

// The soft alpha of one band pixel with distance d: q = clamp(D - T - 1 + sw, 0, 2 sw);
// alpha = (255 q + sw) / (2 sw), kept on its side of 128 (a: the hard matte's 0 or 255 in, alpha out).
inline void soften(std::uint8_t& a, std::uint8_t d, int threshold, int sw) {
    int q = std::min(std::max(d - threshold - 1 + sw, 0), 2 * sw);
    int al = (255 * q + sw) / (2 * sw);
    a = static_cast<std::uint8_t>(a ? std::max(al, 128) : std::min(al, 127));
}

// Per band: pixels with alpha >= 128.
std::vector<std::uint64_t> count_foreground(const Image& matte, int threads);

// Step 5, the totals: soft and foreground pixels from their per-band counts, and the foreground fraction.
void sum_counts(const std::vector<std::uint64_t>& band_soft, const std::vector<std::uint64_t>& band_fg, int w, int h,
                SegmentReport& rep);

// Step 6: the RGBA cut-out (or an empty image without make_cutout); simd = false is the plain per-pixel loop
// of the reference path (same bytes).
void cut_out(ConstImageView img, const SegmentOptions& o, const Measure& m, int threads, bool simd,
             SegmentResult& res);

}  // namespace facetex::segment_detail
