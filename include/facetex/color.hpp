// facetex/color.hpp — RGB <-> HSV, 8-bit (bit-exact with OpenCV 4.6 cv::cvtColor) and float.
//
// 8-bit HSV layout: 3 bytes per pixel H, S, V (in that order), row 0 = top, tightly packed like every Image.
//   * H: 0..179 (hue in degrees / 2) for the default range, 0..255 (hue * 256/360) for the FULL range;
//   * S: 0..255 = round(255 * (max - min) / max) by OpenCV's fixed-point tables;
//   * V: max(R, G, B).
// Inputs with 4 channels (RGBA) are accepted; alpha is ignored. Outputs never carry alpha.
//
// Forward 8-bit conversion (SPEC.md section 2.1): with v = max, m = min, d = v - m,
//     sdiv[i] = round(255 * 2^12 / i), hdiv[i] = round(HR * 2^12 / (6 i))   (i = 1..255; [0] = 0; HR = 180|256)
//     S = (d * sdiv[v] + 2^11) >> 12
//     n = (v == R) ? G - B : (v == G) ? B - R + 2d : R - G + 4d    (ties: R first, then G)
//     H = floor((n * hdiv[d] + 2^11) / 2^12);  H += HR if H < 0
// This reproduces cv::cvtColor(COLOR_RGB2HSV / COLOR_RGB2HSV_FULL) on all 2^24 colours (tested by hash).
//
// Kernels: rgb_to_hsv() / rgb_to_hsv_row() use an AVX2 kernel when the CPU has AVX2 (checked at run time with
// __builtin_cpu_supports), otherwise the scalar reference; rgb_to_hsv_reference() / rgb_to_hsv_row_reference()
// always the scalar one (color_ref.cpp). Both give the same bytes (tested exhaustively).
//
// 8-bit HSV -> RGB follows the scalar definition of OpenCV 4.6 (COLOR_HSV2RGB, the loop tail, which rounds).
// OpenCV's own SIMD body truncates instead, so OpenCV's output differs by up to 1 depending on the pixel's
// position in the row and on the CPU; facetex has one definition (SPEC.md section 2.2).
//
// Float conversions take and give R, G, B in [0, 1], H in degrees [0, 360), S and V in [0, 1], following
// OpenCV's scalar RGB2HSV_f / HSV2RGB_f formulas operation for operation (SPEC.md section 2.3).
#pragma once

#include "facetex/image.hpp"

#include <cstdint>

namespace facetex {

enum class HueRange {
    deg180,   // H = hue/2, 0..179 (COLOR_RGB2HSV)
    full256,  // H = hue*256/360, 0..255 (COLOR_RGB2HSV_FULL)
};

struct Hsv8 {
    std::uint8_t h = 0, s = 0, v = 0;
};

// One colour, reference formula.
Hsv8 rgb_to_hsv8(std::uint8_t r, std::uint8_t g, std::uint8_t b, HueRange range = HueRange::deg180);
// One colour back to RGB by the rounding (scalar) definition. out = {R, G, B}.
void hsv8_to_rgb(Hsv8 hsv, std::uint8_t out[3], HueRange range = HueRange::deg180);

// The fixed-point tables of the forward conversion (entry 0 is 0). Exposed for tests and ports.
const std::int32_t* hsv_sdiv_table();                  // 256 entries
const std::int32_t* hsv_hdiv_table(HueRange range);    // 256 entries

// Converts n pixels of a row. src has src_channels (3 or 4) bytes per pixel (R, G, B[, A]); dst 3 bytes per
// pixel (H, S, V). src and dst must not overlap.
void rgb_to_hsv_row(const std::uint8_t* src, int src_channels, std::uint8_t* dst, int n, HueRange range);
// Same bytes by the scalar reference kernel.
void rgb_to_hsv_row_reference(const std::uint8_t* src, int src_channels, std::uint8_t* dst, int n, HueRange range);

// Whole image: src has 3 or 4 channels; returns a 3-channel H,S,V image. threads = 0: default_threads().
// Output bytes do not depend on threads or kernel.
Image rgb_to_hsv(ConstImageView src, HueRange range = HueRange::deg180, int threads = 0);
// Same, into a caller-owned view (dst: 3 channels, src's width and height; no overlap). Reusing dst across
// calls avoids touching fresh memory, as cv::cvtColor does with an existing dst.
void rgb_to_hsv(ConstImageView src, ImageView dst, HueRange range = HueRange::deg180, int threads = 0);
// The reference path: the scalar kernel, rows in order on one thread. Same bytes as rgb_to_hsv.
Image rgb_to_hsv_reference(ConstImageView src, HueRange range = HueRange::deg180);
void rgb_to_hsv_reference(ConstImageView src, ImageView dst, HueRange range = HueRange::deg180);
// src: 3 channels H,S,V; returns a 3-channel RGB image (rounding definition).
Image hsv_to_rgb(ConstImageView src, HueRange range = HueRange::deg180, int threads = 0);

// Name of the kernel rgb_to_hsv uses on this CPU: "avx2" or "scalar".
const char* hsv_kernel_name();

// Float colours.
struct HsvF {
    float h = 0, s = 0, v = 0;
};
HsvF rgb_to_hsv_f(float r, float g, float b);
void hsv_f_to_rgb(HsvF hsv, float out[3]);

// Float images: 3 (or 4, alpha ignored) channels in, 3 channels out.
ImageF32 rgb_to_hsv_f32(const ImageF32& src);
ImageF32 hsv_to_rgb_f32(const ImageF32& src);

}  // namespace facetex
