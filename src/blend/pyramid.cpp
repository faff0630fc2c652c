// Pyramids: pyr_down / pyr_up (OpenCV 4.6 integer definitions), Gaussian and Laplacian pyramids, collapse.
// The formulas are in include/facetex/pyramid.hpp and SPEC.md §4.1; the row kernels in pyramid_rows.hpp; the
// reference pyr_down_reference / pyr_up_reference (per-pixel 5x5 sums) in pyramid_ref.cpp.
#include "facetex/pyramid.hpp"

#include "facetex/parallel.hpp"
#include "pyramid_rows.hpp"

#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace facetex {

static_assert((-1 >> 1) == -1, "facetex needs arithmetic right shifts (only applied to biased, non-negative sums)");

int reflect101(int p, int n) {
    assert(n >= 1);
    if (n == 1) return 0;
    // Period 2(n-1): fold p into [0, 2(n-1)), then mirror the upper half. Same result as OpenCV's iterated
    // borderInterpolate(BORDER_REFLECT_101) for any p.
    const int period = 2 * (n - 1);
    int q = p % period;
    if (q < 0) q += period;
    return q < n ? q : period - q;
}

void pyramid_level_size(int w, int h, int level, int* out_w, int* out_h) {
    for (int k = 0; k < level; ++k) {
        w = (w + 1) / 2;
        h = (h + 1) / 2;
    }
    *out_w = w;
    *out_h = h;
}

namespace detail {

FACETEX_CLONES
void down_row_u8(const std::uint8_t* const r[5], int sw, int cn, int dw, int add, std::uint16_t* vbuf,
                 std::uint8_t* hbuf, std::uint8_t* out) {
    const int n = sw * cn;
    std::uint16_t* v = vbuf + 4 * cn;
    const std::uint8_t *r0 = r[0], *r1 = r[1], *r2 = r[2], *r3 = r[3], *r4 = r[4];
    for (int i = 0; i < n; ++i)
        v[i] = static_cast<std::uint16_t>(r0[i] + r4[i] + 4 * (r1[i] + r3[i]) + 6 * r2[i]);
    pad_reflect(v, sw, cn, 4);
    // Horizontal sum and rounding shift at every position (contiguous, so it vectorises), then keep the even
    // pixels. hbuf has 2 * dw * cn + 4 bytes: the decimation copies 4 bytes per 3-channel pixel (the 4th byte is
    // overwritten by the next pixel, or lands in the slack).
    const int m = 2 * dw * cn, c2 = 2 * cn;
    for (int i = 0; i < m; ++i)
        hbuf[i] = static_cast<std::uint8_t>(
            static_cast<std::uint16_t>(v[i - c2] + v[i + c2] + 4 * (v[i - cn] + v[i + cn]) + 6 * v[i] + add) >> 8);
    switch (cn) {
        case 1:
            for (int x = 0; x < dw; ++x) out[x] = hbuf[2 * x];
            break;
        case 3:
            for (int x = 0; x + 1 < dw; ++x) std::memcpy(out + 3 * x, hbuf + 6 * x, 4);
            std::memcpy(out + 3 * (dw - 1), hbuf + 6 * (dw - 1), 3);
            break;
        case 4:
            for (int x = 0; x < dw; ++x) std::memcpy(out + 4 * x, hbuf + 8 * x, 4);
            break;
        default:
            for (int x = 0; x < dw; ++x)
                for (int c = 0; c < cn; ++c) out[x * cn + c] = hbuf[2 * x * cn + c];
            break;
    }
}

}  // namespace detail

namespace {

constexpr int kRowsPerItem = 16;  // rows per parallel work item (fixed, so bytes never depend on threads)

template <class T>
void pyr_down_rows(ImageViewT<const T> src, ImageViewT<T> dst, PyrRound round, int threads) {
    using A = typename detail::PyrTraits<T>::Acc;
    const int cn = src.channels, sw = src.width, sh = src.height, dw = dst.width, dh = dst.height;
    assert(!src.empty() && src.channels >= 1 && src.channels <= 4 && dst.channels == cn);
    assert(std::abs(2 * dw - sw) <= 2 && std::abs(2 * dh - sh) <= 2 && dw >= 1 && dh >= 1);
    const A add = static_cast<A>((round == PyrRound::ceil ? 255 : 128) + detail::PyrTraits<T>::bias);
    const std::int64_t items = (dh + kRowsPerItem - 1) / kRowsPerItem;
    parallel_for(items, threads, [&](std::int64_t item) {
        const int y0 = static_cast<int>(item) * kRowsPerItem, y1 = std::min(dh, y0 + kRowsPerItem);
        if constexpr (std::is_same_v<T, std::uint8_t>) {
            std::vector<std::uint16_t> vbuf(static_cast<std::size_t>(sw + 8) * static_cast<std::size_t>(cn));
            std::vector<std::uint8_t> hbuf(static_cast<std::size_t>(2 * dw) * static_cast<std::size_t>(cn) + 4);
            for (int y = y0; y < y1; ++y) {
                const std::uint8_t* r[5];
                for (int j = 0; j < 5; ++j) r[j] = src.row(reflect101(2 * y + j - 2, sh));
                detail::down_row_u8(r, sw, cn, dw, static_cast<int>(add), vbuf.data(), hbuf.data(), dst.row(y));
            }
        } else {
            std::vector<A> buf(static_cast<std::size_t>(sw + 6) * static_cast<std::size_t>(cn));
            A* acc = buf.data() + 3 * cn;
            for (int y = y0; y < y1; ++y) {
                const T* r[5];
                for (int j = 0; j < 5; ++j) r[j] = src.row(reflect101(2 * y + j - 2, sh));
                detail::down_vertical(r[0], r[1], r[2], r[3], r[4], sw * cn, acc);
                detail::pad_reflect(acc, sw, cn, 3);
                detail::down_horizontal_cn(cn, acc, dw, add, dst.row(y));
            }
        }
    });
}

template <class T>
ImageT<T> pyr_down_fast(ImageViewT<const T> src, int dw, int dh, PyrRound round, int threads) {
    ImageT<T> dst(dw, dh, src.channels);
    pyr_down_rows(src, dst.view(), round, threads);
    return dst;
}

template <class T>
ImageT<T> pyr_up_fast(ImageViewT<const T> src, int dw, int dh, int threads) {
    using A = typename detail::PyrTraits<T>::Acc;
    assert(!src.empty() && src.channels >= 1 && src.channels <= 4);
    const int cn = src.channels, sw = src.width, sh = src.height;
    if (dw == 0) dw = 2 * sw;
    if (dh == 0) dh = 2 * sh;
    assert(std::abs(dw - 2 * sw) <= 1 && std::abs(dh - 2 * sh) <= 1 && dw >= 1 && dh >= 1);
    ImageT<T> dst(dw, dh, cn);
    const int cw = std::min(dw, 2 * sw);  // columns given by the formula; a 2W+1'th repeats column 2W-1
    const std::int64_t items = (dh + kRowsPerItem - 1) / kRowsPerItem;
    parallel_for(items, threads, [&](std::int64_t item) {
        std::vector<A> buf(static_cast<std::size_t>(sw + 2) * static_cast<std::size_t>(cn));
        A* acc = buf.data() + cn;
        const int y0 = static_cast<int>(item) * kRowsPerItem, y1 = std::min(dh, y0 + kRowsPerItem);
        for (int y = y0; y < y1; ++y) {
            const int Y = y < 2 * sh ? y : 2 * sh - 2;  // a 2H+1'th row repeats row 2H-2 (see pyramid.hpp)
            const detail::UpRows r = detail::up_rows(Y, sh);
            detail::up_vertical(r, src.row(r.r0), src.row(r.r1), src.row(r.odd ? r.r1 : r.r2), sw * cn, acc);
            detail::up_pad(acc, sw, cn);
            T* out = dst.row(y);
            detail::up_horizontal_cn(cn, acc, cw, out);
            if (dw > cw)
                for (int c = 0; c < cn; ++c) out[cw * cn + c] = out[(cw - 1) * cn + c];
        }
    });
    return dst;
}

}  // namespace


Image pyr_down(ConstImageView src, int threads) {
    return pyr_down_fast(src, (src.width + 1) / 2, (src.height + 1) / 2, PyrRound::nearest, threads);
}
Image pyr_down(ConstImageView src, int dst_w, int dst_h, int threads) {
    return pyr_down_fast(src, dst_w, dst_h, PyrRound::nearest, threads);
}
ImageU16 pyr_down(ImageViewT<const std::uint16_t> src, PyrRound round, int threads) {
    return pyr_down_fast(src, (src.width + 1) / 2, (src.height + 1) / 2, round, threads);
}
ImageS16 pyr_down(ImageViewT<const std::int16_t> src, int threads) {
    return pyr_down_fast(src, (src.width + 1) / 2, (src.height + 1) / 2, PyrRound::nearest, threads);
}
ImageS32 pyr_down(ImageViewT<const std::int32_t> src, int threads) {
    return pyr_down_fast(src, (src.width + 1) / 2, (src.height + 1) / 2, PyrRound::nearest, threads);
}

Image pyr_up(ConstImageView src, int dst_w, int dst_h, int threads) { return pyr_up_fast(src, dst_w, dst_h, threads); }
ImageS16 pyr_up(ImageViewT<const std::int16_t> src, int dst_w, int dst_h, int threads) {
    return pyr_up_fast(src, dst_w, dst_h, threads);
}
ImageS32 pyr_up(ImageViewT<const std::int32_t> src, int dst_w, int dst_h, int threads) {
    return pyr_up_fast(src, dst_w, dst_h, threads);
}

std::vector<Image> gaussian_pyramid(ConstImageView src, int levels, int threads) {
    assert(levels >= 1);
    std::vector<Image> g;
    g.reserve(static_cast<std::size_t>(levels));
    g.push_back(to_image(src));
    for (int k = 1; k < levels; ++k) g.push_back(pyr_down(g.back().view(), threads));
    return g;
}

LaplacianPyramid laplacian_pyramid(ConstImageView src, int levels, int threads) {
    assert(levels >= 1);
    LaplacianPyramid p;
    Image cur = to_image(src);
    for (int k = 0; k + 1 < levels; ++k) {
        Image next = pyr_down(cur.view(), threads);
        Image up = pyr_up(next.view(), cur.width, cur.height, threads);
        ImageS16 band(cur.width, cur.height, cur.channels);
        for (std::size_t i = 0; i < band.data.size(); ++i)
            band.data[i] = static_cast<std::int16_t>(int(cur.data[i]) - int(up.data[i]));
        p.bands.push_back(std::move(band));
        cur = std::move(next);
    }
    ImageS16 residual(cur.width, cur.height, cur.channels);
    for (std::size_t i = 0; i < residual.data.size(); ++i) residual.data[i] = static_cast<std::int16_t>(cur.data[i]);
    p.bands.push_back(std::move(residual));
    return p;
}

Image collapse(const LaplacianPyramid& pyr, int threads) {
    assert(!pyr.bands.empty());
    ImageS16 r = pyr.bands.back();
    for (std::size_t k = pyr.bands.size() - 1; k-- > 0;) {
        const ImageS16& band = pyr.bands[k];
        assert(band.channels == r.channels && (band.width + 1) / 2 == r.width && (band.height + 1) / 2 == r.height);
        ImageS16 up = pyr_up(r.view(), band.width, band.height, threads);
        for (std::size_t i = 0; i < up.data.size(); ++i)
            up.data[i] = static_cast<std::int16_t>(int(up.data[i]) + int(band.data[i]));
        r = std::move(up);
    }
    Image out(r.width, r.height, r.channels);
    for (std::size_t i = 0; i < out.data.size(); ++i)
        out.data[i] = static_cast<std::uint8_t>(std::clamp<int>(r.data[i], 0, 255));
    return out;
}

}  // namespace facetex
