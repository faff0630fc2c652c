// Multi-band blending, the fast path (include/facetex/blend.hpp, SPEC.md §4.2): a streaming implementation,
// tested byte for byte against the obvious reference in blend_ref.cpp. The shared setup is blend_setup.cpp.
#include "blend_internal.hpp"

#include "facetex/parallel.hpp"
#include "facetex/pyramid.hpp"
#include "pyramid_rows.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <type_traits>

#if defined(FACETEX_CORE_ONLY)
#include "../core/arena.hpp"
#elif defined(__linux__)
#include <sys/mman.h>
#endif


namespace facetex {

using namespace blend_detail;

namespace {

// Weights of image row iy (all image columns): the mask (x257 for 8-bit), 0 where the valid mask is 0.
void image_row_weights(const BlendLayer& l, ImageViewT<const std::uint8_t> valid, int iy, std::uint16_t* out) {
    const int w = l.image.width;
    if (l.mask8.data) {
        const std::uint8_t* m = l.mask8.row(iy);
        for (int x = 0; x < w; ++x) out[x] = static_cast<std::uint16_t>(m[x] * 257);
    } else {
        const std::uint16_t* m = l.mask16.row(iy);
        std::copy(m, m + w, out);
    }
    if (valid.data) {
        const std::uint8_t* vr = valid.row(l.y + iy) + l.x;
        for (int x = 0; x < w; ++x) out[x] = vr[x] ? out[x] : std::uint16_t(0);
    }
}

// Row v of a layer's level-0 frame: clamped image pixels through the gain tables (a plain copy without gains).
void frame_row_g0(const BlendLayer& l, const Frame& f, const std::array<std::array<std::uint8_t, 256>, 4>& lut,
                  bool identity, int cn, int v, std::uint8_t* out) {
    const int iy = std::clamp(f.y0 + v - l.y, 0, l.image.height - 1);
    const std::uint8_t* src = l.image.row(iy);
    const int left = l.x - f.x0, w = l.image.width;  // frame columns [left, left + w) are the image
    std::uint8_t* mid = out + static_cast<std::ptrdiff_t>(left) * cn;
    if (identity) {
        std::copy(src, src + static_cast<std::ptrdiff_t>(w) * cn, mid);
    } else {
        for (int e = 0; e < w * cn; ++e) mid[e] = lut[static_cast<std::size_t>(e % cn)][src[e]];
    }
    for (int u = 0; u < left; ++u)
        for (int c = 0; c < cn; ++c) out[u * cn + c] = mid[c];
    for (int u = left + w; u < f.w; ++u)
        for (int c = 0; c < cn; ++c) out[u * cn + c] = mid[(w - 1) * cn + c];
}

// Row v of a layer's level-0 weight frame: image_row_weights inside the image, 0 in the frame's padding.
void frame_row_w0(const BlendLayer& l, const Frame& f, ImageViewT<const std::uint8_t> valid, int v,
                  std::uint16_t* out) {
    std::fill(out, out + f.w, std::uint16_t(0));
    const int iy = f.y0 + v - l.y;
    if (iy < 0 || iy >= l.image.height) return;
    image_row_weights(l, valid, iy, out + (l.x - f.x0));
}

// Owning, tightly packed, uninitialised 2-D buffer for intermediate levels (every element is written before it
// is read). Large ones are 2 MiB aligned and advised for transparent huge pages on Linux: the blend's working
// set is allocated afresh on every call, and 4 KiB page faults were a large part of its time.
#if defined(FACETEX_CORE_ONLY)
// The core without an OS (SPEC.md §8.8): from the caller's arena like every other allocation (operator new,
// which never returns on exhaustion: src/core/arena.hpp).
struct FreeDeleter {
    void operator()(void* p) const { ::operator delete(p); }
};
#else
struct FreeDeleter {
    void operator()(void* p) const { std::free(p); }
};
#endif
template <class T>
struct Plane {
    int width = 0, height = 0, channels = 0;
    std::unique_ptr<T, FreeDeleter> mem;

    Plane() = default;
    Plane(int w, int h, int c) : width(w), height(h), channels(c) {
        const std::size_t bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) *
                                  static_cast<std::size_t>(c) * sizeof(T);
#if defined(FACETEX_CORE_ONLY)
        void* p = ::operator new(bytes > 0 ? bytes : 1);
#else
        void* p = nullptr;
        constexpr std::size_t kHuge = std::size_t(1) << 21;
        if (bytes >= 2 * kHuge) {
            const std::size_t size = (bytes + kHuge - 1) / kHuge * kHuge;
            p = std::aligned_alloc(kHuge, size);
#ifdef __linux__
            if (p) madvise(p, size, MADV_HUGEPAGE);
#endif
        } else {
            p = std::malloc(bytes > 0 ? bytes : 1);
        }
        if (!p) throw std::bad_alloc();
#endif
        mem.reset(static_cast<T*>(p));
    }
    T* row(int y) const {
        return mem.get() + static_cast<std::ptrdiff_t>(y) * width * channels;
    }
    ImageViewT<T> view() const { return ImageViewT<T>{mem.get(), width, height, channels, static_cast<std::ptrdiff_t>(width) * channels}; }
    ImageViewT<const T> cview() const { return view(); }
};

// Scratch array without value-initialisation (every element is written before it is read).
template <class T>
struct Scratch {
    std::unique_ptr<T[]> p;
    std::size_t n = 0;
    T* get(std::size_t size) {
        if (size > n) {
            p.reset(new T[size]);
            n = size;
        }
        return p.get();
    }
};
// Per-thread scratch, reused by every work item a thread runs (one slot per use). Allocating it per item made
// each item touch fresh heap pages once more than one thread ran, and page faults are expensive.
template <class T, int Slot>
T* thread_scratch(std::size_t n) {
#if defined(FACETEX_CORE_ONLY)
    // One thread, and nothing may outlive a C API call (src/core/arena.hpp): the call's scratch slot instead.
    return static_cast<T*>(core::call_scratch(Slot, n * sizeof(T)));
#else
    thread_local Scratch<T> s;
    return s.get(n);
#endif
}

// Rows [y0, y1) of pyr_down of a sw x sh frame whose rows come from `row_fn(v, scratch)` (which returns row v,
// either written into scratch or pointing at data of its own) into dst. One work item of phase 1.
template <class T, class RowFn>
void down_chunk(int sw, int sh, int cn, PyrRound round, const RowFn& row_fn, const Plane<T>& dst, int y0, int y1) {
    using A = typename detail::PyrTraits<T>::Acc;
    const int dw = dst.width;
    const A add = static_cast<A>(round == PyrRound::ceil ? 255 : 128);
    const std::size_t rs = static_cast<std::size_t>(sw) * static_cast<std::size_t>(cn);
    const int p0 = 2 * y0 - 2, np = 2 * (y1 - 1) + 2 - p0 + 1;  // source rows p0 .. p0+np-1 (unreflected)
    T* rows = thread_scratch<T, 0>(rs * static_cast<std::size_t>(np));
    const T** ptr = thread_scratch<const T*, 1>(static_cast<std::size_t>(np));
    for (int p = 0; p < np; ++p) ptr[p] = row_fn(reflect101(p0 + p, sh), rows + rs * static_cast<std::size_t>(p));
    if constexpr (std::is_same_v<T, std::uint8_t>) {
        std::uint16_t* vbuf = thread_scratch<std::uint16_t, 2>(static_cast<std::size_t>(sw + 8) * static_cast<std::size_t>(cn));
        std::uint8_t* hbuf = thread_scratch<std::uint8_t, 3>(static_cast<std::size_t>(2 * dw) * static_cast<std::size_t>(cn) + 4);
        for (int y = y0; y < y1; ++y) {
            const T* r[5];
            for (int j = 0; j < 5; ++j) r[j] = ptr[2 * y + j - 2 - p0];
            detail::down_row_u8(r, sw, cn, dw, static_cast<int>(add), vbuf, hbuf, dst.row(y));
        }
    } else {
        A* acc = thread_scratch<A, 4>(static_cast<std::size_t>(sw + 6) * static_cast<std::size_t>(cn)) + 3 * cn;
        for (int y = y0; y < y1; ++y) {
            const T* r[5];
            for (int j = 0; j < 5; ++j) r[j] = ptr[2 * y + j - 2 - p0];
            detail::down_vertical(r[0], r[1], r[2], r[3], r[4], sw * cn, acc);
            detail::pad_reflect(acc, sw, cn, 3);
            detail::down_horizontal_cn(cn, acc, dw, add, dst.row(y));
        }
    }
}

// One output row of pyr_up(src) (row Y of the 2h grid, dw columns) into out, using acc (src.width + 2 pixels).
template <class T, class A>
FACETEX_INLINE void up_row(ImageViewT<const T> src, int Y, int dw, A* acc_base, T* out) {
    const int cn = src.channels;
    A* acc = acc_base + cn;
    const detail::UpRows r = detail::up_rows(Y, src.height);
    detail::up_vertical(r, src.row(r.r0), src.row(r.r1), src.row(r.odd ? r.r1 : r.r2), src.width * cn, acc);
    detail::up_pad(acc, src.width, cn);
    detail::up_horizontal_cn(cn, acc, dw, out);
}
FACETEX_CLONES
void up_row_u8(ImageViewT<const std::uint8_t> src, int Y, int dw, std::int32_t* acc, std::uint8_t* out) {
    up_row<std::uint8_t>(src, Y, dw, acc, out);
}
FACETEX_CLONES
void up_row_s16(ImageViewT<const std::int16_t> src, int Y, int dw, std::int32_t* acc, std::int16_t* out) {
    up_row<std::int16_t>(src, Y, dw, acc, out);
}

// num[u*CN + c] += W[u] * (g - up) (up = nullptr: the residual level, band = g); den[u] += W[u].
template <int CN>
FACETEX_INLINE void accumulate(const std::uint16_t* wr, const std::uint8_t* g, const std::uint8_t* up, int count, std::int32_t* num,
                std::int32_t* den) {
    for (int u = 0; u < count; ++u) den[u] += wr[u];
    if (up) {
        for (int u = 0; u < count; ++u) {
            const std::int32_t wt = wr[u];
            for (int c = 0; c < CN; ++c)
                num[u * CN + c] += wt * (std::int32_t(g[u * CN + c]) - std::int32_t(up[u * CN + c]));
        }
    } else {
        for (int u = 0; u < count; ++u) {
            const std::int32_t wt = wr[u];
            for (int c = 0; c < CN; ++c) num[u * CN + c] += wt * std::int32_t(g[u * CN + c]);
        }
    }
}
FACETEX_CLONES
void accumulate_cn(int cn, const std::uint16_t* wr, const std::uint8_t* g, const std::uint8_t* up, int count,
                   std::int32_t* num, std::int32_t* den) {
    switch (cn) {
        case 1: accumulate<1>(wr, g, up, count, num, den); break;
        case 2: accumulate<2>(wr, g, up, count, num, den); break;
        case 3: accumulate<3>(wr, g, up, count, num, den); break;
        default: accumulate<4>(wr, g, up, count, num, den); break;
    }
}

// Pixels per chunk of the division loops: the expanded divisors and quotients stay in L1.
constexpr int kDivChunk = 128;

// q[e] = round_half_away(num[e] / max(den[x], 1)) for the CN elements e of pixels x in [x0, x0 + m), m <=
// kDivChunk (den = 0 means num = 0, so the quotient is then 0). Contiguous element loops, so that the binary64
// division, the truncation and the sign select vectorise. num is cleared for the next row while it is in L1.
// Exactness (SPEC.md section 4.2): |num| < 2^31 and den < 2^23, so a quotient that is not a half-integer lies at
// least 1/(2 den) >= 2^-24 from one, while the binary64 errors of the division and of "+ 0.5" stay below 2^-37;
// exact half-integers are representable. So trunc(|q| + 0.5) with the sign restored is the integer definition.
template <int CN>
FACETEX_INLINE void quotients(std::int32_t* num, const std::int32_t* den, int x0, int m, std::int32_t* q) {
    double d[kDivChunk * CN];
    for (int x = 0; x < m; ++x) {
        const double dx = static_cast<double>(std::max(den[x0 + x], std::int32_t(1)));
        for (int c = 0; c < CN; ++c) d[x * CN + c] = dx;
    }
    std::int32_t* nm = num + static_cast<std::ptrdiff_t>(x0) * CN;
    for (int e = 0; e < m * CN; ++e) {
        const double v = static_cast<double>(nm[e]) / d[e];
        const std::int32_t r = static_cast<std::int32_t>(std::fabs(v) + 0.5);  // truncation of a value >= 0 = floor
        q[e] = v < 0.0 ? -r : r;
    }
    std::fill(nm, nm + m * CN, 0);
}

// R row of a level k > 0: B + up(R_{k+1}) (B alone at the residual level). Leaves num and den zeroed.
template <int CN>
FACETEX_INLINE void normalize(std::int32_t* num, std::int32_t* den, const std::int16_t* rup, int kw,
                              std::int16_t* out) {
    std::int32_t q[kDivChunk * CN];
    for (int x0 = 0; x0 < kw; x0 += kDivChunk) {
        const int m = std::min(kDivChunk, kw - x0), base = x0 * CN;
        quotients<CN>(num, den, x0, m, q);
        std::fill(den + x0, den + x0 + m, 0);
        if (rup) {
            for (int e = 0; e < m * CN; ++e) out[base + e] = static_cast<std::int16_t>(q[e] + rup[base + e]);
        } else {
            for (int e = 0; e < m * CN; ++e) out[base + e] = static_cast<std::int16_t>(q[e]);
        }
    }
}
FACETEX_CLONES
void normalize_cn(int cn, std::int32_t* num, std::int32_t* den, const std::int16_t* rup, int kw, std::int16_t* out) {
    switch (cn) {
        case 1: normalize<1>(num, den, rup, kw, out); break;
        case 2: normalize<2>(num, den, rup, kw, out); break;
        case 3: normalize<3>(num, den, rup, kw, out); break;
        default: normalize<4>(num, den, rup, kw, out); break;
    }
}

// Level-0 output row: sat8(B + up(R_1)) where covered and valid; 0 elsewhere; uncovered = 255 where valid and
// den = 0. Returns the number of uncovered pixels. Leaves num and den zeroed.
template <int CN>
FACETEX_INLINE std::uint64_t finish(std::int32_t* num, std::int32_t* den, const std::int16_t* rup, int kw,
                                    const std::uint8_t* valid, std::uint8_t* out, std::uint8_t* unc) {
    std::int32_t q[kDivChunk * CN];
    std::uint64_t count = 0;
    for (int x0 = 0; x0 < kw; x0 += kDivChunk) {
        const int m = std::min(kDivChunk, kw - x0), base = x0 * CN;
        quotients<CN>(num, den, x0, m, q);
        if (rup) {
            for (int e = 0; e < m * CN; ++e)
                out[base + e] = static_cast<std::uint8_t>(std::clamp<std::int32_t>(q[e] + rup[base + e], 0, 255));
        } else {
            for (int e = 0; e < m * CN; ++e) out[base + e] = static_cast<std::uint8_t>(std::clamp<std::int32_t>(q[e], 0, 255));
        }
        for (int x = x0; x < x0 + m; ++x) {
            const bool ok = valid == nullptr || valid[x] != 0;
            const bool empty = den[x] == 0;
            unc[x] = ok && empty ? 255 : 0;
            count += ok && empty ? 1u : 0u;
            if (!ok || empty)
                for (int c = 0; c < CN; ++c) out[x * CN + c] = 0;
        }
        std::fill(den + x0, den + x0 + m, 0);
    }
    return count;
}
FACETEX_CLONES
std::uint64_t finish_cn(int cn, std::int32_t* num, std::int32_t* den, const std::int16_t* rup, int kw,
                        const std::uint8_t* valid, std::uint8_t* out, std::uint8_t* unc) {
    switch (cn) {
        case 1: return finish<1>(num, den, rup, kw, valid, out, unc);
        case 2: return finish<2>(num, den, rup, kw, valid, out, unc);
        case 3: return finish<3>(num, den, rup, kw, valid, out, unc);
        default: return finish<4>(num, den, rup, kw, valid, out, unc);
    }
}

// Phase 1's storage: per layer, the 8-bit Gaussian levels 1..L-1 of its frame (g) and the 16-bit weight
// levels 1..L-1 (w); index 0 stays empty (level 0 is read from the inputs).
struct LayerLevels {
    std::vector<std::vector<Plane<std::uint8_t>>> g;
    std::vector<std::vector<Plane<std::uint16_t>>> w;
};

LayerLevels allocate_levels(const Setup& s, int n) {
    const int L = s.levels, cn = s.cn;
    LayerLevels lv;
    std::vector<std::vector<Plane<std::uint8_t>>>& g = lv.g;
    std::vector<std::vector<Plane<std::uint16_t>>>& w = lv.w;
    g.resize(static_cast<std::size_t>(n));
    w.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const Frame& f = s.frames[static_cast<std::size_t>(i)];
        g[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(L));
        w[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(L));
        for (int k = 1; k < L; ++k) {
            int fw = 0, fh = 0;
            pyramid_level_size(f.w, f.h, k, &fw, &fh);
            g[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = Plane<std::uint8_t>(fw, fh, cn);
            w[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = Plane<std::uint16_t>(fw, fh, 1);
        }
    }
    return lv;
}

// Phase 1, level k >= 1 of every layer: Gaussian level (8-bit) and weight level (16-bit, ceil rounding) from
// level k - 1 (level 0: the frame rows built from the inputs). One parallel loop over (layer, image or
// weights, 16-row chunk) items, in that fixed order.
void down_level(const std::vector<BlendLayer>& layers, const Setup& s, const BlendOptions& options, int k,
                LayerLevels& lv) {
    const int cn = s.cn, n = static_cast<int>(layers.size());
    std::vector<std::vector<Plane<std::uint8_t>>>& g = lv.g;
    std::vector<std::vector<Plane<std::uint16_t>>>& w = lv.w;
    struct DownJob {
        int layer;
        bool weights;
        int y0, y1;
    };
    constexpr int kDownItem = 16;
    std::vector<DownJob> jobs;
    for (int i = 0; i < n; ++i)
        for (int kind = 0; kind < 2; ++kind) {
            const int h = g[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].height;
            for (int y0 = 0; y0 < h; y0 += kDownItem) jobs.push_back({i, kind == 1, y0, std::min(h, y0 + kDownItem)});
        }
    parallel_for(static_cast<std::int64_t>(jobs.size()), options.threads, [&](std::int64_t j) {
        const DownJob& job = jobs[static_cast<std::size_t>(j)];
        const std::size_t i = static_cast<std::size_t>(job.layer);
        const BlendLayer& l = layers[i];
        const Frame& f = s.frames[i];
        const std::size_t kk = static_cast<std::size_t>(k);
        if (k == 1 && !job.weights) {
            // Without gains, and when the frame has no padding columns, frame rows are the image's own rows.
            const bool ident = s.identity[i];
            const bool direct = ident && f.x0 == l.x && f.w == l.image.width;
            down_chunk<std::uint8_t>(f.w, f.h, cn, PyrRound::nearest,
                                     [&](int v, std::uint8_t* out) -> const std::uint8_t* {
                                         if (direct) return l.image.row(std::clamp(f.y0 + v - l.y, 0, l.image.height - 1));
                                         frame_row_g0(l, f, s.lut[i], ident, cn, v, out);
                                         return out;
                                     },
                                     g[i][kk], job.y0, job.y1);
        } else if (k == 1) {
            down_chunk<std::uint16_t>(f.w, f.h, 1, PyrRound::ceil,
                                      [&](int v, std::uint16_t* out) -> const std::uint16_t* {
                                          frame_row_w0(l, f, options.valid, v, out);
                                          return out;
                                      },
                                      w[i][kk], job.y0, job.y1);
        } else if (!job.weights) {
            const Plane<std::uint8_t>& src = g[i][kk - 1];
            down_chunk<std::uint8_t>(src.width, src.height, cn, PyrRound::nearest,
                                     [&](int v, std::uint8_t*) -> const std::uint8_t* { return src.row(v); },
                                     g[i][kk], job.y0, job.y1);
        } else {
            const Plane<std::uint16_t>& src = w[i][kk - 1];
            down_chunk<std::uint16_t>(src.width, src.height, 1, PyrRound::ceil,
                                      [&](int v, std::uint16_t*) -> const std::uint16_t* { return src.row(v); },
                                      w[i][kk], job.y0, job.y1);
        }
    });
}

// Phase 2, one row y of canvas level k: every layer's band row (G_k - pyr_up(G_{k+1}) on the fly, the top
// level G_k alone) times its weight row accumulated into num (per channel) and den. At level 0 the rows come
// straight from the inputs (through the gain tables), over the image columns only.
void add_layer_rows(const std::vector<BlendLayer>& layers, const Setup& s, const BlendOptions& options,
                    const LayerLevels& lv, int k, int y, std::int32_t* num, std::int32_t* den) {
    const int L = s.levels, cn = s.cn, n = static_cast<int>(layers.size());
    const bool top = k == L - 1;
    const std::vector<std::vector<Plane<std::uint8_t>>>& g = lv.g;
    const std::vector<std::vector<Plane<std::uint16_t>>>& w = lv.w;
    for (int i = 0; i < n; ++i) {
        const BlendLayer& l = layers[static_cast<std::size_t>(i)];
        const Frame& f = s.frames[static_cast<std::size_t>(i)];
        int fw = 0, fh = 0;
        pyramid_level_size(f.w, f.h, k, &fw, &fh);
        const int ox = f.x0 >> k, oy = f.y0 >> k, v = y - oy;
        if (v < 0 || v >= fh) continue;
        // Columns that can carry weight: the whole frame at k > 0, the image itself at level 0
        // (frame columns [u0, u0 + count)), where the rows come straight from the inputs.
        int u0 = 0, count = fw;
        const std::uint16_t* wr;
        const std::uint8_t* gr;
        if (k == 0) {
            const int iy = y - l.y;
            if (iy < 0 || iy >= l.image.height) continue;
            u0 = l.x - f.x0;
            count = l.image.width;
            std::uint16_t* wrow = thread_scratch<std::uint16_t, 13>(static_cast<std::size_t>(count));
            image_row_weights(l, options.valid, iy, wrow);
            wr = wrow;
            if (s.identity[static_cast<std::size_t>(i)]) {
                gr = l.image.row(iy);
            } else {
                std::uint8_t* grow = thread_scratch<std::uint8_t, 14>(static_cast<std::size_t>(count) * static_cast<std::size_t>(cn));
                const auto& lut = s.lut[static_cast<std::size_t>(i)];
                const std::uint8_t* src = l.image.row(iy);
                for (int e = 0; e < count * cn; ++e) grow[e] = lut[static_cast<std::size_t>(e % cn)][src[e]];
                gr = grow;
            }
        } else {
            wr = w[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].row(v);
            gr = g[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].row(v);
        }
        std::int32_t* nr = num + static_cast<std::size_t>(ox + u0) * static_cast<std::size_t>(cn);
        std::int32_t* dr = den + (ox + u0);
        if (top) {
            accumulate_cn(cn, wr, gr, nullptr, count, nr, dr);
        } else {
            const Plane<std::uint8_t>& gn = g[static_cast<std::size_t>(i)][static_cast<std::size_t>(k + 1)];
            std::int32_t* acc = thread_scratch<std::int32_t, 16>(static_cast<std::size_t>(gn.width + 2) * static_cast<std::size_t>(cn));
            std::uint8_t* uprow = thread_scratch<std::uint8_t, 15>(static_cast<std::size_t>(fw) * static_cast<std::size_t>(cn));
            up_row_u8(gn.cview(), v, fw, acc, uprow);
            accumulate_cn(cn, wr, gr, uprow + static_cast<std::ptrdiff_t>(u0) * cn, count, nr, dr);
        }
    }
}

// Phase 2: coarse to fine, each level in parallel items of kItem rows; level k's inputs are dropped once
// it is done.
BlendResult blend_levels(const std::vector<BlendLayer>& layers, const Setup& s, const BlendOptions& options,
                         LayerLevels& lv) {
    const int L = s.levels, cn = s.cn, n = static_cast<int>(layers.size());
    const int threads = options.threads;
    std::vector<std::vector<Plane<std::uint8_t>>>& g = lv.g;
    std::vector<std::vector<Plane<std::uint16_t>>>& w = lv.w;
    // Phase 2: coarse to fine. Row y of canvas level k: B_k from the layers' bands and weights, then
    // R_k = B_k + pyr_up(R_{k+1}); level 0 goes straight to the 8-bit output.
    BlendResult res = make_result(s.cw, s.ch, cn, L);
    Plane<std::int16_t> r_prev;  // R_{k+1}
    constexpr int kItem = 8;
    for (int k = L - 1; k >= 0; --k) {
        int kw = 0, kh = 0;
        pyramid_level_size(s.cw, s.ch, k, &kw, &kh);
        Plane<std::int16_t> r_cur;
        if (k > 0) r_cur = Plane<std::int16_t>(kw, kh, cn);
        const bool top = k == L - 1;
        std::vector<std::uint64_t> uncovered_rows(static_cast<std::size_t>(k == 0 ? kh : 0), 0);
        parallel_for((kh + kItem - 1) / kItem, threads, [&](std::int64_t item) {
            const std::size_t kwc = static_cast<std::size_t>(kw) * static_cast<std::size_t>(cn);
            std::int32_t* num = thread_scratch<std::int32_t, 10>(kwc);
            std::int32_t* den = thread_scratch<std::int32_t, 11>(static_cast<std::size_t>(kw));
            std::fill(num, num + kwc, 0);  // kept zero between rows by normalize/finish
            std::fill(den, den + kw, 0);
            std::int16_t* rup = top ? nullptr : thread_scratch<std::int16_t, 12>(kwc);
            const int y0 = static_cast<int>(item) * kItem, y1 = std::min(kh, y0 + kItem);
            for (int y = y0; y < y1; ++y) {
                add_layer_rows(layers, s, options, lv, k, y, num, den);
                if (!top) {
                    std::int32_t* acc = thread_scratch<std::int32_t, 16>(static_cast<std::size_t>(r_prev.width + 2) * static_cast<std::size_t>(cn));
                    up_row_s16(r_prev.cview(), y, kw, acc, rup);
                }
                const std::int16_t* ru = rup;
                if (k > 0) {
                    normalize_cn(cn, num, den, ru, kw, r_cur.row(y));
                } else {
                    uncovered_rows[static_cast<std::size_t>(y)] =
                        finish_cn(cn, num, den, ru, kw, options.valid.data ? options.valid.row(y) : nullptr,
                                  res.image.row(y), res.uncovered.row(y));
                }
            }
        });
        for (std::uint64_t c : uncovered_rows) res.uncovered_count += c;
        // Level k is done: drop what only it needed.
        for (int i = 0; i < n; ++i) {
            if (k + 1 < L) g[static_cast<std::size_t>(i)][static_cast<std::size_t>(k + 1)] = Plane<std::uint8_t>();
            w[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = Plane<std::uint16_t>();
        }
        r_prev = std::move(r_cur);
    }
    return res;
}

}  // namespace

// The streaming blend: setup, phase 1 (the layers' Gaussian and weight levels), phase 2 (coarse to fine, the
// blended bands collapsed row by row).
Result<BlendResult> blend_multiband(const std::vector<BlendLayer>& layers, const BlendOptions& options) {
    auto setup = prepare(layers, options, true);
    if (!setup) return setup.error();
    const Setup& s = *setup;
    LayerLevels lv = allocate_levels(s, static_cast<int>(layers.size()));
    for (int k = 1; k < s.levels; ++k) down_level(layers, s, options, k, lv);
    return blend_levels(layers, s, options, lv);
}

}  // namespace facetex
