// Error statistics and colour differences for reports (facetex/texture.hpp).
#include "facetex/detmath.hpp"
#include "facetex/texture.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace facetex {

ErrorStats error_stats(ConstImageView a, ConstImageView b, ConstImageView mask, int channels) {
    assert(a.width == b.width && a.height == b.height && channels <= a.channels && channels <= b.channels);
    assert(mask.empty() || (mask.width == a.width && mask.height == a.height));
    ErrorStats s;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!mask.empty() && !mask.pixel(x, y)[0]) continue;
            ++s.pixels;
            int worst = 0;
            for (int k = 0; k < channels; ++k) {
                const int d = std::abs(int(a.pixel(x, y)[k]) - int(b.pixel(x, y)[k]));
                s.sum_sq += static_cast<std::uint64_t>(d * d);
                s.sum_abs += static_cast<std::uint64_t>(d);
                if (d > worst) worst = d;
            }
            if (worst > 10) ++s.off_by_10;
        }
    return s;
}

double ErrorStats::mse(int channels) const {
    return pixels ? static_cast<double>(sum_sq) / (static_cast<double>(pixels) * channels) : 0.0;
}

double ErrorStats::mae(int channels) const {
    return pixels ? static_cast<double>(sum_abs) / (static_cast<double>(pixels) * channels) : 0.0;
}

double ErrorStats::psnr(int channels) const { return psnr_from_mse(mse(channels)); }

namespace {
// sRGB decoding of the 256 byte values, computed once (the same det_pow values every time).
const double* srgb_linear_table() {
    static const std::array<double, 256> table = [] {
        std::array<double, 256> t{};
        for (int i = 0; i < 256; ++i) {
            const double v = i / 255.0;
            t[static_cast<std::size_t>(i)] = v <= 0.04045 ? v / 12.92 : det_pow((v + 0.055) / 1.055, 2.4);
        }
        return t;
    }();
    return table.data();
}
}  // namespace

void srgb_to_lab(const std::uint8_t rgb[3], double lab[3]) {
    const double* table = srgb_linear_table();
    double lin[3];
    for (int k = 0; k < 3; ++k) lin[k] = table[rgb[k]];
    // sRGB (D65) to XYZ, normalised by the D65 white point.
    const double X = ((0.4124564 * lin[0]) + (0.3575761 * lin[1]) + (0.1804375 * lin[2])) / 0.95047;
    const double Y = ((0.2126729 * lin[0]) + (0.7151522 * lin[1]) + (0.0721750 * lin[2])) / 1.0;
    const double Z = ((0.0193339 * lin[0]) + (0.1191920 * lin[1]) + (0.9503041 * lin[2])) / 1.08883;
    auto f = [](double t) {
        const double e = 216.0 / 24389.0, kappa = 24389.0 / 27.0;
        return t > e ? det_cbrt(t) : ((kappa * t) + 16.0) / 116.0;
    };
    const double fx = f(X), fy = f(Y), fz = f(Z);
    lab[0] = (116.0 * fy) - 16.0;
    lab[1] = 500.0 * (fx - fy);
    lab[2] = 200.0 * (fy - fz);
}

double delta_e76(const std::uint8_t a[3], const std::uint8_t b[3]) {
    double la[3], lb[3];
    srgb_to_lab(a, la);
    srgb_to_lab(b, lb);
    const double d0 = la[0] - lb[0], d1 = la[1] - lb[1], d2 = la[2] - lb[2];
    return std::sqrt((d0 * d0) + (d1 * d1) + (d2 * d2));
}

}  // namespace facetex
