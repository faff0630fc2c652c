// The photo reconstruction kernels of the bake (SPEC.md §6.5): Catmull-Rom (the cubic convolution kernel
// with a = −1/2, Keys 1981: exact on quadratics, no overshoot on a step beyond 7 %) and Lanczos-3 (a windowed
// sinc, sharper, with ringing), tabulated at 256 phases in Q14 so every sample is integer arithmetic.
//
// Why not bilinear: the atlas (2048² on a 1024² photo) magnifies the photo ~2×, so every texel is an
// interpolation, and the linear one is a triangle filter whose response at half the photo's Nyquist
// frequency is 0.81 (Catmull-Rom 0.95, Lanczos-3 0.99): the detail the photos hold is lost before the atlas
// is even rendered (bilinearly again) for the truth comparison.
#include "photo_kernel.hpp"

#include "facetex/detmath.hpp"

#include <cassert>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace facetex {
namespace bake {

double kernel_value(PhotoKernel k, double x) {
    const double a = std::fabs(x);
    if (k == PhotoKernel::bicubic) {
        // Catmull-Rom: 1.5|x|³ − 2.5|x|² + 1 on [0, 1), −0.5|x|³ + 2.5|x|² − 4|x| + 2 on [1, 2).
        if (a < 1.0) return (((1.5 * a) - 2.5) * a * a) + 1.0;
        if (a < 2.0) return (((((-0.5 * a) + 2.5) * a) - 4.0) * a) + 2.0;
        return 0.0;
    }
    assert(k == PhotoKernel::lanczos3);
    if (a == 0.0) return 1.0;
    if (a >= 3.0) return 0.0;
    const double pi = 3.141592653589793;
    const double px = pi * a;
    return (3.0 * det_sin(px) * det_sin(px / 3.0)) / (px * px);
}

namespace {

KernelTable build_table(PhotoKernel kind) {
    KernelTable t;
    t.taps = kind == PhotoKernel::bicubic ? 4 : 6;
    t.first = kind == PhotoKernel::bicubic ? -1 : -2;
    t.w.resize(static_cast<std::size_t>(256) * static_cast<std::size_t>(t.taps));
    for (int f = 0; f < 256; ++f) {
        std::int32_t* w = t.w.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(t.taps);
        const double ph = static_cast<double>(f) / 256.0;
        // Normalised first (Lanczos-3's taps sum to 0.994–1.000; Catmull-Rom's to exactly 1), then Q14.
        double k[6], ks = 0.0;
        for (int j = 0; j < t.taps; ++j) {
            // Tap j is pixel i0 + first + j, at offset (first + j) − phase from the point.
            k[j] = kernel_value(kind, static_cast<double>(t.first + j) - ph);
            ks += k[j];
        }
        std::int32_t sum = 0;
        int big = 0;
        for (int j = 0; j < t.taps; ++j) {
            w[j] = static_cast<std::int32_t>(std::floor(((k[j] / ks) * kKernelOne) + 0.5));
            sum += w[j];
            if (w[j] > w[big]) big = j;
        }
        w[big] += kKernelOne - sum;  // the rounding residue goes to the largest weight (first of equals)
    }
    return t;
}

}  // namespace

const KernelTable& kernel_table(PhotoKernel k) {
    assert(k != PhotoKernel::bilinear);
    static const KernelTable bicubic = build_table(PhotoKernel::bicubic);
    static const KernelTable lanczos3 = build_table(PhotoKernel::lanczos3);
    return k == PhotoKernel::bicubic ? bicubic : lanczos3;
}

namespace {

// The fixed-point position of px (and py): S = ⌊256·p + 0.5⌋ − 128, i0 = ⌊S/256⌋, phase f = S − 256·i0.
struct KernelPos {
    std::int64_t i0;
    int f;
};
KernelPos kernel_pos(double p) {
    const std::int64_t S = static_cast<std::int64_t>(std::floor((p * 256.0) + 0.5)) - 128;
    const std::int64_t i = (S >= 0 ? S / 256 : -((-S + 255) / 256));  // floor division, negative S too
    return KernelPos{i, static_cast<int>(S - 256 * i)};
}

int clamp_to(std::int64_t v, int n) { return static_cast<int>(v < 0 ? 0 : (v >= n ? n - 1 : v)); }

#if defined(__SSE2__)
// kernel_sum_q28 for the 4-tap kernel when the four columns x0 .. x0 + 3 lie inside the photo: per row the
// four texels (R, G, B, A bytes each) widened to int16 and paired (R0 R1 G0 G1 ...), so one pmaddwd forms
// wx0·c0 + wx1·c1 per channel and a second wx2·c2 + wx3·c3; their int32 sum is the row's h exactly (integer
// arithmetic: the order of the additions cannot change it; |h| < 2^23, Q14 weights fit int16).
void kernel_sum4_sse2(const Texture& photo, const std::int32_t* wx, const std::int32_t* wy, int x0, const int y[4],
                      std::int64_t out[3]) {
    const __m128i zero = _mm_setzero_si128();
    const short a0 = static_cast<short>(wx[0]), a1 = static_cast<short>(wx[1]);
    const short a2 = static_cast<short>(wx[2]), a3 = static_cast<short>(wx[3]);
    const __m128i w01 = _mm_set_epi16(a1, a0, a1, a0, a1, a0, a1, a0);
    const __m128i w23 = _mm_set_epi16(a3, a2, a3, a2, a3, a2, a3, a2);
    std::int64_t acc[3] = {0, 0, 0};
    const std::size_t W = static_cast<std::size_t>(photo.width);
    for (int j = 0; j < 4; ++j) {
        const std::uint32_t* p = photo.texels.data() + static_cast<std::size_t>(y[j]) * W + static_cast<std::size_t>(x0);
        const __m128i px = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        const __m128i lo = _mm_unpacklo_epi8(px, zero), hi = _mm_unpackhi_epi8(px, zero);
        const __m128i p01 = _mm_unpacklo_epi16(lo, _mm_srli_si128(lo, 8));
        const __m128i p23 = _mm_unpacklo_epi16(hi, _mm_srli_si128(hi, 8));
        const __m128i h = _mm_add_epi32(_mm_madd_epi16(p01, w01), _mm_madd_epi16(p23, w23));
        const std::int64_t wyj = wy[j];
        acc[0] += wyj * _mm_cvtsi128_si32(h);
        acc[1] += wyj * _mm_cvtsi128_si32(_mm_srli_si128(h, 4));
        acc[2] += wyj * _mm_cvtsi128_si32(_mm_srli_si128(h, 8));
    }
    for (int k = 0; k < 3; ++k) out[k] = acc[k];
}
#endif

}  // namespace

void kernel_sum_q28_reference(const Texture& photo, const KernelTable& kt, double px, double py, std::int64_t out[3]) {
    const int W = photo.width, H = photo.height;
    const KernelPos X = kernel_pos(px), Y = kernel_pos(py);
    const std::int32_t* wx = kt.row(X.f);
    const std::int32_t* wy = kt.row(Y.f);
    int cx[8];
    for (int i = 0; i < kt.taps; ++i) cx[i] = clamp_to(X.i0 + kt.first + i, W);
    std::int64_t acc[3] = {0, 0, 0};
    for (int j = 0; j < kt.taps; ++j) {
        const int y = clamp_to(Y.i0 + kt.first + j, H);
        const std::uint32_t* row = photo.texels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(W);
        std::int32_t h[3] = {0, 0, 0};
        for (int i = 0; i < kt.taps; ++i) {
            const std::uint32_t c = row[cx[i]];
            h[0] += wx[i] * static_cast<std::int32_t>(c & 255u);
            h[1] += wx[i] * static_cast<std::int32_t>((c >> 8) & 255u);
            h[2] += wx[i] * static_cast<std::int32_t>((c >> 16) & 255u);
        }
        for (int k = 0; k < 3; ++k) acc[k] += static_cast<std::int64_t>(wy[j]) * h[k];
    }
    for (int k = 0; k < 3; ++k) out[k] = acc[k];
}

void kernel_sum_q28(const Texture& photo, const KernelTable& kt, double px, double py, std::int64_t out[3]) {
#if defined(__SSE2__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    if (kt.taps == 4) {
        const KernelPos X = kernel_pos(px);
        const std::int64_t x0 = X.i0 + kt.first;
        if (x0 >= 0 && x0 + 3 < photo.width) {
            const KernelPos Y = kernel_pos(py);
            int y[4];
            for (int j = 0; j < 4; ++j) y[j] = clamp_to(Y.i0 + kt.first + j, photo.height);
            kernel_sum4_sse2(photo, kt.row(X.f), kt.row(Y.f), static_cast<int>(x0), y, out);
            return;
        }
    }
#endif
    kernel_sum_q28_reference(photo, kt, px, py, out);
}

}  // namespace bake
}  // namespace facetex
