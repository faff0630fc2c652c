// facetex/pyramid.hpp — Gaussian and Laplacian image pyramids with OpenCV 4.6's integer arithmetic.
//
// Kernel. Both directions use the 5-tap binomial kernel k = [1 4 6 4 1] applied separably:
//
//   pyr_down:  S(x, y) = sum_{i,j=-2..2} k[i+2] k[j+2] src(R(2x+i, W), R(2y+j, H))     (sum of weights 256)
//              dst(x, y) = (S + 128) >> 8          (round half up; "floor((S+128)/256)" for negative S)
//   pyr_up:    u = src zero-stuffed on a 2W x 2H grid: u(2x, 2y) = src(x, y), u = 0 elsewhere
//              S(X, Y) = sum_{i,j=-2..2} k[i+2] k[j+2] u(R(X+i, 2W), R(Y+j, 2H))  (non-zero weights sum to 64)
//              dst(X, Y) = (S + 32) >> 6
//
// R(p, n) is BORDER_REFLECT_101 ("gfedcb|abcdefgh|gfedcba"), repeated until it lands in [0, n), and R(p, 1) = 0.
// For pyr_up it is applied on the zero-stuffed grid of length 2W, which is what OpenCV 4.6 computes: the left
// border reflects across source column 0 (u(-2) = src(1)), the right border across grid column 2W-1, so that
// u(2W) = u(2W-2) = src(W-1) (OpenCV's "src[w-2] + 7 src[w-1]" for the last even column).
//
// Output sizes. pyr_down: ((W+1)/2, (H+1)/2) by default; any (w, h) with |2w - W| <= 2 and |2h - H| <= 2 may be
// asked for (OpenCV's rule), computed by the same formula. pyr_up: (2W, 2H) by default; a width of 2W-1 (or a
// height of 2H-1) is the 2W x 2H result with its last column (row) dropped — the value OpenCV 4.6 intends;
// its SIMD path writes the wrong phase into part of the last row when the height is 2H-1 (see SPEC.md §4.1);
// a width of 2W+1 repeats column 2W-1 and a height of 2H+1 repeats row 2H-2 (which is the formula evaluated at
// Y = 2H), as OpenCV does for one channel (its 3-channel path leaves that column uninitialised). Sizes with one dimension zero are not allowed (W, H >= 1).
//
// Element types. 8-bit (images), 16-bit unsigned (blend weights), 16-bit signed and 32-bit signed (Laplacian
// bands, collapse). 1..4 interleaved channels. Sums are exact in 32-bit (64-bit for int32 elements). Results of
// a weighted average with rounding half up stay inside [min, max] of the inputs, so no saturation is ever needed.
// Negative sums are divided by first adding a bias that makes them non-negative (no shift of a negative value).
//
// Layout: every function takes views (stride in elements) and returns tightly packed images (image.hpp).
// Threads: `threads` (0 = default_threads()) splits output rows into fixed chunks; bytes never depend on it.
#pragma once

#include "facetex/image.hpp"

#include <cstdint>
#include <vector>

namespace facetex {

using ImageU16 = ImageT<std::uint16_t>;
using ImageS32 = ImageT<std::int32_t>;

// Rounding of pyr_down's division by 256. Nearest: (S + 128) >> 8 (OpenCV). Ceil: (S + 255) >> 8, used for
// blend weights so that a weight that is non-zero anywhere under the kernel stays non-zero (unsigned only).
enum class PyrRound { nearest, ceil };

// Default-size pyr_down. Contract: src non-empty, 1..4 channels.
Image pyr_down(ConstImageView src, int threads = 0);
ImageU16 pyr_down(ImageViewT<const std::uint16_t> src, PyrRound round = PyrRound::nearest, int threads = 0);
ImageS16 pyr_down(ImageViewT<const std::int16_t> src, int threads = 0);
ImageS32 pyr_down(ImageViewT<const std::int32_t> src, int threads = 0);
// Explicit output size; contract: |2*dst_w - W| <= 2, |2*dst_h - H| <= 2, dst_w, dst_h >= 1.
Image pyr_down(ConstImageView src, int dst_w, int dst_h, int threads = 0);

// pyr_up to (dst_w, dst_h); 0 means the default 2W (2H). Contract: dst_w in {2W-1, 2W, 2W+1} and likewise
// dst_h, both >= 1.
Image pyr_up(ConstImageView src, int dst_w = 0, int dst_h = 0, int threads = 0);
ImageS16 pyr_up(ImageViewT<const std::int16_t> src, int dst_w = 0, int dst_h = 0, int threads = 0);
ImageS32 pyr_up(ImageViewT<const std::int32_t> src, int dst_w = 0, int dst_h = 0, int threads = 0);

// The reference path (pyramid_ref.cpp): slow, obvious implementations of the formulas above (a direct 5x5 sum
// per output pixel with R() evaluated
// per tap), kept to test the fast separable code byte for byte. Same contracts.
Image pyr_down_reference(ConstImageView src, int dst_w = 0, int dst_h = 0, PyrRound round = PyrRound::nearest);
ImageU16 pyr_down_reference(ImageViewT<const std::uint16_t> src, int dst_w = 0, int dst_h = 0,
                            PyrRound round = PyrRound::nearest);
ImageS16 pyr_down_reference(ImageViewT<const std::int16_t> src, int dst_w = 0, int dst_h = 0);
Image pyr_up_reference(ConstImageView src, int dst_w = 0, int dst_h = 0);
ImageS16 pyr_up_reference(ImageViewT<const std::int16_t> src, int dst_w = 0, int dst_h = 0);

// BORDER_REFLECT_101 index as defined above. Contract: n >= 1.
int reflect101(int p, int n);

// Size of pyramid level `level` of a W x H image: level 0 is (W, H), each level is ((w+1)/2, (h+1)/2).
void pyramid_level_size(int w, int h, int level, int* out_w, int* out_h);

// Gaussian pyramid with `levels` levels: [0] is a copy of src, [k+1] = pyr_down([k]). Contract: levels >= 1.
std::vector<Image> gaussian_pyramid(ConstImageView src, int levels, int threads = 0);

// Laplacian pyramid with `levels` levels (bands). For k < levels-1:
//   band[k] = G[k] - pyr_up(G[k+1], size of G[k])   (int16, in [-255, 255]; pyr_up on the 8-bit G[k+1])
// and band[levels-1] = G[levels-1] (the Gaussian residual, 0..255, stored as int16). levels = 1 gives the image
// itself as int16. This is cv::detail::createLaplacePyr(src, levels-1, pyr) for 8-bit input.
struct LaplacianPyramid {
    std::vector<ImageS16> bands;
};
LaplacianPyramid laplacian_pyramid(ConstImageView src, int levels, int threads = 0);

// Collapse: R[n-1] = band[n-1]; R[k] = band[k] + pyr_up(R[k+1], size of band[k]) with the int16 pyr_up (values
// must stay in int16: true for any band set whose magnitudes are <= 255 and n <= 128); result sat8(R[0]).
// collapse(laplacian_pyramid(img, n)) == img exactly, for any size and n, because the int16 pyr_up of values
// 0..255 equals the 8-bit pyr_up. Contract: band k+1 has the pyramid size of band k, channels equal.
Image collapse(const LaplacianPyramid& pyr, int threads = 0);

}  // namespace facetex
