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

void kernel_sum_q28(const Texture& photo, const KernelTable& kt, double px, double py, std::int64_t out[3]) {
    const int W = photo.width, H = photo.height;
    const std::int64_t Sx = static_cast<std::int64_t>(std::floor((px * 256.0) + 0.5)) - 128;
    const std::int64_t Sy = static_cast<std::int64_t>(std::floor((py * 256.0) + 0.5)) - 128;
    // Floor division by 256 for negative S too.
    const std::int64_t ix = (Sx >= 0 ? Sx / 256 : -((-Sx + 255) / 256));
    const std::int64_t iy = (Sy >= 0 ? Sy / 256 : -((-Sy + 255) / 256));
    const std::int32_t* wx = kt.row(static_cast<int>(Sx - 256 * ix));
    const std::int32_t* wy = kt.row(static_cast<int>(Sy - 256 * iy));
    int cx[8];
    for (int i = 0; i < kt.taps; ++i) {
        const std::int64_t x = ix + kt.first + i;
        cx[i] = static_cast<int>(x < 0 ? 0 : (x >= W ? W - 1 : x));
    }
    std::int64_t acc[3] = {0, 0, 0};
    for (int j = 0; j < kt.taps; ++j) {
        const std::int64_t yy = iy + kt.first + j;
        const int y = static_cast<int>(yy < 0 ? 0 : (yy >= H ? H - 1 : yy));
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

}  // namespace bake
}  // namespace facetex
