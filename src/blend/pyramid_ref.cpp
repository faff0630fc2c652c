// pyr_down / pyr_up, the reference path (facetex/pyramid.hpp, SPEC.md 4.1): a direct 5x5 sum per output
// pixel with R() evaluated per tap, the obvious definition of the formulas. The separable row kernels of
// pyramid.cpp give the same bytes; the tests compare them.
#include "facetex/pyramid.hpp"

#include <algorithm>
#include <cstdint>

namespace facetex {

namespace {

// floor(a / b) for b > 0, any sign of a (the obvious definition the reference path uses).
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
    std::int64_t q = a / b;
    if ((a % b) != 0 && a < 0) --q;
    return q;
}

constexpr int kKernel[5] = {1, 4, 6, 4, 1};

template <class T>
ImageT<T> pyr_down_ref(ImageViewT<const T> src, int dw, int dh, PyrRound round) {
    const int cn = src.channels, sw = src.width, sh = src.height;
    if (dw == 0) dw = (sw + 1) / 2;
    if (dh == 0) dh = (sh + 1) / 2;
    ImageT<T> dst(dw, dh, cn);
    for (int y = 0; y < dh; ++y)
        for (int x = 0; x < dw; ++x)
            for (int c = 0; c < cn; ++c) {
                std::int64_t s = 0;
                for (int j = -2; j <= 2; ++j)
                    for (int i = -2; i <= 2; ++i)
                        s += std::int64_t(kKernel[i + 2] * kKernel[j + 2]) *
                             std::int64_t(src.pixel(reflect101(2 * x + i, sw), reflect101(2 * y + j, sh))[c]);
                dst.pixel(x, y)[c] = static_cast<T>(floor_div(s + (round == PyrRound::ceil ? 255 : 128), 256));
            }
    return dst;
}

template <class T>
ImageT<T> pyr_up_ref(ImageViewT<const T> src, int dw, int dh) {
    const int cn = src.channels, sw = src.width, sh = src.height;
    if (dw == 0) dw = 2 * sw;
    if (dh == 0) dh = 2 * sh;
    ImageT<T> dst(dw, dh, cn);
    for (int y = 0; y < dh; ++y)
        for (int x = 0; x < dw; ++x) {
            // Column 2W repeats column 2W-1, row 2H repeats row 2H-2 (OpenCV 4.6, one channel); the rest is the
            // zero-stuffed 5x5 sum.
            const int X = std::min(x, 2 * sw - 1), Y = y < 2 * sh ? y : 2 * sh - 2;
            for (int c = 0; c < cn; ++c) {
                std::int64_t s = 0;
                for (int j = -2; j <= 2; ++j)
                    for (int i = -2; i <= 2; ++i) {
                        const int gx = reflect101(X + i, 2 * sw), gy = reflect101(Y + j, 2 * sh);
                        if ((gx & 1) || (gy & 1)) continue;  // zero-stuffed position
                        s += std::int64_t(kKernel[i + 2] * kKernel[j + 2]) * std::int64_t(src.pixel(gx / 2, gy / 2)[c]);
                    }
                dst.pixel(x, y)[c] = static_cast<T>(floor_div(s + 32, 64));
            }
        }
    return dst;
}

}  // namespace

Image pyr_down_reference(ConstImageView src, int dst_w, int dst_h, PyrRound round) {
    return pyr_down_ref(src, dst_w, dst_h, round);
}
ImageU16 pyr_down_reference(ImageViewT<const std::uint16_t> src, int dst_w, int dst_h, PyrRound round) {
    return pyr_down_ref(src, dst_w, dst_h, round);
}
ImageS16 pyr_down_reference(ImageViewT<const std::int16_t> src, int dst_w, int dst_h) {
    return pyr_down_ref(src, dst_w, dst_h, PyrRound::nearest);
}
Image pyr_up_reference(ConstImageView src, int dst_w, int dst_h) { return pyr_up_ref(src, dst_w, dst_h); }
ImageS16 pyr_up_reference(ImageViewT<const std::int16_t> src, int dst_w, int dst_h) {
    return pyr_up_ref(src, dst_w, dst_h);
}

}  // namespace facetex
