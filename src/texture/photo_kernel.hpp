// src/texture/photo_kernel.hpp — reading a photo at a sub-pixel point with a separable fixed-point kernel
// (SPEC.md §6.5). Not installed.
#pragma once

#include "facetex/raster.hpp"
#include "facetex/texture.hpp"

#include <cstdint>
#include <vector>

namespace facetex {
namespace bake {

// One in the kernels' fixed point (Q14).
constexpr std::int32_t kKernelOne = 16384;

// A separable kernel at the 256 sub-pixel phases: row f holds the `taps` weights (Q14, summing to exactly
// kKernelOne) of pixels i0 + first … i0 + first + taps − 1, for a point at phase f/256 past pixel centre i0.
struct KernelTable {
    int taps = 0;
    int first = 0;
    std::vector<std::int32_t> w;  // 256 × taps
    const std::int32_t* row(int f) const { return w.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(taps); }
};

// The table of PhotoKernel::bicubic (Catmull-Rom, 4 taps) or ::lanczos3 (6 taps); built once. Contract: not
// bilinear (that is the renderer's sampler, §5.8).
const KernelTable& kernel_table(PhotoKernel k);

// How many pixels beyond the one a point falls in the kernel reads, in x and in y: bilinear 1 (pixels
// ⌊p − ½⌋ and ⌊p − ½⌋ + 1), Catmull-Rom 2 (i0 − 1 … i0 + 2), Lanczos-3 3 (i0 − 2 … i0 + 3), with i0 = ⌊p − ½⌋.
inline int kernel_reach(PhotoKernel k) {
    return k == PhotoKernel::bilinear ? 1 : (k == PhotoKernel::bicubic ? 2 : 3);
}

// The continuous kernel of the table at offset x (binary64): Catmull-Rom or Lanczos-3.
double kernel_value(PhotoKernel k, double x);

// The kernel's weighted sum at photo point (px, py) (pixel centres at i + 0.5) per channel R, G, B in Q28
// (one = 2^28), before rounding: S = ⌊256·px + 0.5⌋ − 128, i0 = ⌊S/256⌋, f = S − 256·i0 (same for y);
// rows h_j = Σ_i wx_i·p(clamp(i), clamp(j)) (int32), then Σ_j wy_j·h_j (int64). Pixels outside the photo
// are clamped to its edge. Contract: px, py finite and in [−2^20, 2^20].
// kernel_sum_q28 takes an SSE2 path for the 4-tap kernel away from the photo's left and right edges;
// kernel_sum_q28_reference is the plain loops. Both give the same sums for every input (integer arithmetic;
// tests/test_texture_kernel.cpp compares them).
void kernel_sum_q28(const Texture& photo, const KernelTable& kt, double px, double py, std::int64_t out[3]);
void kernel_sum_q28_reference(const Texture& photo, const KernelTable& kt, double px, double py, std::int64_t out[3]);

// Q28 → 0..255: 0 for a negative sum, else min(255, (q + 2^27) >> 28).
inline std::uint8_t q28_to_byte(std::int64_t q) {
    if (q <= 0) return 0;
    const std::int64_t r = (q + (std::int64_t(1) << 27)) >> 28;
    return static_cast<std::uint8_t>(r > 255 ? 255 : r);
}

}  // namespace bake
}  // namespace facetex
