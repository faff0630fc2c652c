// The AVX2 textured-unlit kernel (raster_kernels.hpp rect_unlit_avx2). Every function that uses AVX2 carries
// the FACETEX_AVX2 target attribute (no per-file flag): the rest of the library, and every inline function this
// file shares with it, stays baseline x86-64, and the dispatch (raster_kernels.hpp raster_unlit_rect) calls
// rect_unlit_avx2 only when the CPU has AVX2.
#include "raster_kernels.hpp"
#include "raster_sampler.hpp"

#if defined(FACETEX_HAVE_AVX2_KERNEL)
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace facetex::raster_detail {
namespace {

// AVX2 version of raster_unlit_tex_sse2: eight pixels of a row at a time, the same IEEE operations in the
// same order per lane, so the same bytes (tested against the SSE2, scalar and reference paths). Edge lanes:
// int32 for extents ≤ 2^14 sub-pixel units (|e| ≤ 2·2^14·(2^14 + 7·2^8) < 2^30, lanes past x1 included),
// binary64 (two registers of four) for extents ≤ 2^20 (|e| < 2^42). Texel indices are computed in 32-bit
// lanes, so the kernel is used only for textures of fewer than 2^31 texels.
struct Avx2EdgesF64 {
    static constexpr int kRows = 1, kCols = 8;
    __m256d row[3], step8[3], off_lo[3], off_hi[3], sy[3], nb[3], ea[3], eb[3];
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 20) && ext_y <= (1 << 20); }
};

// int32 edge lanes in one of two layouts: Rows = 1, lane i = pixel (x + i, y) (8×1 groups); Rows = 2,
// lane i = pixel (x + (i & 3), y + (i >> 2)) (4×2 blocks, for narrow triangles: a dense mesh has rows of
// 2–4 pixels, which would leave most of an 8×1 group empty). The lanes reach at most 7 pixels right (or 3
// right and 1 up) of the rectangle, inside the bound above.
template <int Rows>
struct Avx2EdgesI32 {
    static constexpr int kRows = Rows, kCols = 8 / Rows;
    __m256i row[3], step[3], rowstep[3], nb[3], e[3];
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 14) && ext_y <= (1 << 14); }
};
template <int Rows>
FACETEX_AVX2 inline void edges_init(Avx2EdgesI32<Rows>& E, const FragConsts& fc, int x0, int y0) {
    constexpr int C = Avx2EdgesI32<Rows>::kCols;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i dx = _mm256_and_si256(lane, _mm256_set1_epi32(C - 1));
    const __m256i dy = _mm256_srli_epi32(lane, C == 8 ? 3 : 2);
    for (int k = 0; k < 3; ++k) {
        const std::int32_t sx = -fc.edge[k].dy * kSubpixelScale, sy = fc.edge[k].dx * kSubpixelScale;
        const std::int32_t e00 = static_cast<std::int32_t>(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias);
        const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_set1_epi32(sx), dx),
                                             _mm256_mullo_epi32(_mm256_set1_epi32(sy), dy));
        E.row[k] = _mm256_add_epi32(_mm256_set1_epi32(e00), off);
        E.step[k] = _mm256_set1_epi32(C * sx);
        E.rowstep[k] = _mm256_set1_epi32(Rows * sy);
        E.nb[k] = _mm256_set1_epi32(-static_cast<std::int32_t>(fc.edge[k].bias));
    }
}
template <int Rows>
FACETEX_AVX2 inline void edges_begin_row(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.e[k] = E.row[k];
}
template <int Rows>
FACETEX_AVX2 inline int edges_mask(const Avx2EdgesI32<Rows>& E) {
    const __m256i o = _mm256_or_si256(_mm256_or_si256(E.e[0], E.e[1]), E.e[2]);
    return ~_mm256_movemask_ps(_mm256_castsi256_ps(o)) & 255;
}
template <int Rows>
FACETEX_AVX2 inline __m256 edges_f(const Avx2EdgesI32<Rows>& E, int k) {
    return _mm256_cvtepi32_ps(_mm256_add_epi32(E.e[k], E.nb[k]));
}
template <int Rows>
FACETEX_AVX2 inline void edges_step(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.e[k] = _mm256_add_epi32(E.e[k], E.step[k]);
}
template <int Rows>
FACETEX_AVX2 inline void edges_next_row(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.row[k] = _mm256_add_epi32(E.row[k], E.rowstep[k]);
}

// Stores four lanes of one row: all four at once, or those of m4 (bit i = lane i).
FACETEX_AVX2 inline void store_row4(std::uint8_t* color, float* depth, std::uint32_t* ids, int m4, __m128i c4, __m128 z4,
                                    __m128i t4, bool write_depth) {
    if (m4 == 15) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(color), c4);
        if (write_depth) _mm_storeu_ps(depth, z4);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ids), t4);
        return;
    }
    const __m128i l4 = _mm_cmpgt_epi32(_mm_and_si128(_mm_set1_epi32(m4), _mm_setr_epi32(1, 2, 4, 8)), _mm_setzero_si128());
    _mm_maskstore_epi32(reinterpret_cast<int*>(color), l4, c4);
    if (write_depth) _mm_maskstore_ps(depth, l4, z4);
    _mm_maskstore_epi32(reinterpret_cast<int*>(ids), l4, t4);
}

FACETEX_AVX2 inline void edges_init(Avx2EdgesF64& E, const FragConsts& fc, int x0, int y0) {
    for (int k = 0; k < 3; ++k) {
        const double sx = -double(fc.edge[k].dy) * kSubpixelScale;
        E.row[k] = _mm256_set1_pd(double(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias));
        E.off_lo[k] = _mm256_setr_pd(0.0, sx, 2.0 * sx, 3.0 * sx);
        E.off_hi[k] = _mm256_setr_pd(4.0 * sx, 5.0 * sx, 6.0 * sx, 7.0 * sx);
        E.step8[k] = _mm256_set1_pd(8.0 * sx);
        E.sy[k] = _mm256_set1_pd(double(fc.edge[k].dx) * kSubpixelScale);
        E.nb[k] = _mm256_set1_pd(-double(fc.edge[k].bias));
    }
}
FACETEX_AVX2 inline void edges_begin_row(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) {
        E.ea[k] = _mm256_add_pd(E.row[k], E.off_lo[k]);
        E.eb[k] = _mm256_add_pd(E.row[k], E.off_hi[k]);
    }
}
FACETEX_AVX2 inline int edges_mask(const Avx2EdgesF64& E) {
    // Sign bits: e ≥ 0 exactly when the sign bit is clear (the values are integers, never −0).
    const int ma = _mm256_movemask_pd(_mm256_or_pd(_mm256_or_pd(E.ea[0], E.ea[1]), E.ea[2]));
    const int mb = _mm256_movemask_pd(_mm256_or_pd(_mm256_or_pd(E.eb[0], E.eb[1]), E.eb[2]));
    return ~(ma | (mb << 4)) & 255;
}
FACETEX_AVX2 inline __m256 edges_f(const Avx2EdgesF64& E, int k) {
    const __m128 lo = _mm256_cvtpd_ps(_mm256_add_pd(E.ea[k], E.nb[k]));
    const __m128 hi = _mm256_cvtpd_ps(_mm256_add_pd(E.eb[k], E.nb[k]));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
}
FACETEX_AVX2 inline void edges_step(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) {
        E.ea[k] = _mm256_add_pd(E.ea[k], E.step8[k]);
        E.eb[k] = _mm256_add_pd(E.eb[k], E.step8[k]);
    }
}
FACETEX_AVX2 inline void edges_next_row(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) E.row[k] = _mm256_add_pd(E.row[k], E.sy[k]);
}

FACETEX_AVX2 inline __m256i lerp16_avx2(__m256i a, __m256i b, __m256i w) {
    const __m256i sum = _mm256_add_epi16(_mm256_mullo_epi16(a, _mm256_sub_epi16(_mm256_set1_epi16(256), w)),
                                         _mm256_mullo_epi16(b, w));
    return _mm256_srli_epi16(_mm256_add_epi16(sum, _mm256_set1_epi16(128)), 8);
}

// Bilinear samples of eight lanes (the arithmetic of bilinear4). `lanes`: −1 in the lanes that are written.
FACETEX_AVX2 inline __m256i bilinear8(const Texture& tex, Wrap wrap, __m256i Sv, __m256i Tv, __m256i lanes, int mask) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    const __m256i bias = _mm256_set1_epi32(std::int32_t(0x80000000u)), b23 = _mm256_set1_epi32(1 << 23);
    const __m256i c255 = _mm256_set1_epi32(255);
    const __m256i x0v = _mm256_and_si256(_mm256_sub_epi32(_mm256_srli_epi32(_mm256_add_epi32(Sv, bias), 8), b23), lanes);
    const __m256i y0v = _mm256_and_si256(_mm256_sub_epi32(_mm256_srli_epi32(_mm256_add_epi32(Tv, bias), 8), b23), lanes);
    const __m256i fxv = _mm256_and_si256(Sv, c255), fyv = _mm256_and_si256(Tv, c255);
    const __m256i zero = _mm256_setzero_si256();
    const __m256i out_x = _mm256_or_si256(_mm256_cmpgt_epi32(x0v, _mm256_set1_epi32(W - 2)), _mm256_cmpgt_epi32(zero, x0v));
    const __m256i out_y = _mm256_or_si256(_mm256_cmpgt_epi32(y0v, _mm256_set1_epi32(H - 2)), _mm256_cmpgt_epi32(zero, y0v));
    const int outside = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(out_x, out_y))) & mask;
    __m256i A, B, C, D;
    if (!outside) {
        // Index of texel (x0, y0) in the row-0-at-top array: (H − 1 − y0)·W + x0 < 2^31 (checked by the caller).
        const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(_mm256_set1_epi32(H - 1), y0v),
                                                                _mm256_set1_epi32(W)), x0v);
        // A lane's two texels of a row are adjacent: one 64-bit load per row and lane (hardware gathers are
        // several times slower here), then [c00 c10 | c00' c10'] pairs are split into A/B and C/D with
        // in-lane shufps, halves 0–3 | 4–7.
        alignas(32) std::int32_t I[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(I), idx);
        const std::uint32_t* t1 = tx - W;  // the row above in memory = texel row y0 + 1
        __m128i p0[8], p1[8];
        for (int i = 0; i < 8; ++i) {
            p0[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(tx + I[i]));
            p1[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(t1 + I[i]));
        }
        const __m256 T0 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p0[0], p0[1])), _mm_unpacklo_epi64(p0[4], p0[5]), 1));
        const __m256 T1 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p0[2], p0[3])), _mm_unpacklo_epi64(p0[6], p0[7]), 1));
        const __m256 B0 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p1[0], p1[1])), _mm_unpacklo_epi64(p1[4], p1[5]), 1));
        const __m256 B1 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p1[2], p1[3])), _mm_unpacklo_epi64(p1[6], p1[7]), 1));
        A = _mm256_castps_si256(_mm256_shuffle_ps(T0, T1, _MM_SHUFFLE(2, 0, 2, 0)));
        B = _mm256_castps_si256(_mm256_shuffle_ps(T0, T1, _MM_SHUFFLE(3, 1, 3, 1)));
        C = _mm256_castps_si256(_mm256_shuffle_ps(B0, B1, _MM_SHUFFLE(2, 0, 2, 0)));
        D = _mm256_castps_si256(_mm256_shuffle_ps(B0, B1, _MM_SHUFFLE(3, 1, 3, 1)));
    } else {
        alignas(32) std::int32_t X0[8], Y0[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(X0), x0v);
        _mm256_store_si256(reinterpret_cast<__m256i*>(Y0), y0v);
        alignas(32) std::uint32_t c[4][8] = {};
        wrapped_footprints<8>(tex, wrap, X0, Y0, mask, c);
        A = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[0]));
        B = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[1]));
        C = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[2]));
        D = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[3]));
    }
    // Unpacks work within each 128-bit half, for texels and weights alike, so lane i's weight meets lane i's
    // channels: [w0 ×4, w1 ×4 | w4 ×4, w5 ×4] (lo) and [w2, w3 | w6, w7] (hi).
    const __m256i fx16 = _mm256_packs_epi32(fxv, fxv), fy16 = _mm256_packs_epi32(fyv, fyv);
    const __m256i fx2 = _mm256_unpacklo_epi16(fx16, fx16), fy2 = _mm256_unpacklo_epi16(fy16, fy16);
    const __m256i wx_lo = _mm256_unpacklo_epi32(fx2, fx2), wx_hi = _mm256_unpackhi_epi32(fx2, fx2);
    const __m256i wy_lo = _mm256_unpacklo_epi32(fy2, fy2), wy_hi = _mm256_unpackhi_epi32(fy2, fy2);
    const __m256i top_lo = lerp16_avx2(_mm256_unpacklo_epi8(A, zero), _mm256_unpacklo_epi8(B, zero), wx_lo);
    const __m256i top_hi = lerp16_avx2(_mm256_unpackhi_epi8(A, zero), _mm256_unpackhi_epi8(B, zero), wx_hi);
    const __m256i bot_lo = lerp16_avx2(_mm256_unpacklo_epi8(C, zero), _mm256_unpacklo_epi8(D, zero), wx_lo);
    const __m256i bot_hi = lerp16_avx2(_mm256_unpackhi_epi8(C, zero), _mm256_unpackhi_epi8(D, zero), wx_hi);
    return _mm256_packus_epi16(lerp16_avx2(top_lo, bot_lo, wy_lo), lerp16_avx2(top_hi, bot_hi, wy_hi));
}

FACETEX_AVX2 inline __m256i floor_or_round8(__m256 x, bool nearest) {
    x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-1073741824.0f)), _mm256_set1_ps(1073741824.0f));
    const __m256i c128 = _mm256_set1_epi32(128);
    if (nearest) {
        const __m256i t = _mm256_cvttps_epi32(x);
        const __m256 gt = _mm256_cmp_ps(_mm256_cvtepi32_ps(t), x, _CMP_GT_OQ);  // truncation went up: subtract 1
        return _mm256_sub_epi32(_mm256_add_epi32(t, _mm256_castps_si256(gt)), c128);
    }
    return _mm256_sub_epi32(_mm256_cvtps_epi32(x), c128);  // MXCSR default: round to nearest even
}

template <bool Nearest, class Edges>
FACETEX_AVX2 void raster_unlit_tex_avx2(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                                        std::uint8_t* color, float* depth, std::uint32_t* ids) {
    Edges E;
    edges_init(E, fc, x0, y0);
    const __m256 zc0 = _mm256_set1_ps(fc.zc[0]), zc1 = _mm256_set1_ps(fc.zc[1]), zc2 = _mm256_set1_ps(fc.zc[2]);
    const __m256 q0 = _mm256_set1_ps(fc.q[0]), q1 = _mm256_set1_ps(fc.q[1]), q2 = _mm256_set1_ps(fc.q[2]);
    const __m256 u0 = _mm256_set1_ps(fc.a[0][0]), u1 = _mm256_set1_ps(fc.a[1][0]), u2 = _mm256_set1_ps(fc.a[2][0]);
    const __m256 v0 = _mm256_set1_ps(fc.a[0][1]), v1 = _mm256_set1_ps(fc.a[1][1]), v2 = _mm256_set1_ps(fc.a[2][1]);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const Texture& tex = *ds.texture;
    const __m256 sw = _mm256_set1_ps(static_cast<float>(tex.width * 256));
    const __m256 sh = _mm256_set1_ps(static_cast<float>(tex.height * 256));
    const __m256i alpha = _mm256_set1_epi32(std::int32_t(0xff000000u));
    const __m256i triv = _mm256_set1_epi32(std::int32_t(fc.tri));
    const __m256i lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const int func = ds.depth_func == DepthFunc::less ? 0 : (ds.depth_func == DepthFunc::lequal ? 1 : 2);
    const bool write_depth = ds.depth_write;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    constexpr int kRows = Edges::kRows, kCols = Edges::kCols;
    for (int y = y0; y <= y1; y += kRows, edges_next_row(E)) {
        edges_begin_row(E);
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        const bool row2 = kRows == 2 && y + 1 <= y1;  // the block's upper row is inside the rectangle
        for (int x = x0; x <= x1; x += kCols, edges_step(E)) {
            const int n_in = x1 - x + 1;  // columns inside the rectangle (≥ 1)
            int valid;
            if (kRows == 1) {
                valid = n_in >= 8 ? 255 : (1 << n_in) - 1;
            } else {
                const int r4 = n_in >= 4 ? 15 : (1 << n_in) - 1;
                valid = r4 | (row2 ? r4 << 4 : 0);
            }
            int mask = edges_mask(E) & valid;
            if (!mask) continue;
            const __m256 f0 = edges_f(E, 0), f1 = edges_f(E, 1), f2 = edges_f(E, 2);
            __m256 z = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, zc0), _mm256_mul_ps(f1, zc1)), _mm256_mul_ps(f2, zc2));
            z = _mm256_min_ps(_mm256_max_ps(z, zero), one);
            const std::size_t idx = rowbase + std::size_t(x);
            // Masked load: lanes past x1 (a neighbour tile's pixels, which another thread may be writing) are
            // not read at all.
            __m256 zbv;
            if (kRows == 1) {
                const __m256i inside = _mm256_cmpgt_epi32(_mm256_set1_epi32(n_in), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
                zbv = n_in >= 8 ? _mm256_loadu_ps(depth + idx) : _mm256_maskload_ps(depth + idx, inside);
            } else {
                // Window row y + 1 is the image row above (row 0 = top): index − fb_w, formed only when inside.
                const __m128i in4 = _mm_cmpgt_epi32(_mm_set1_epi32(n_in), _mm_setr_epi32(0, 1, 2, 3));
                const __m128 lo = n_in >= 4 ? _mm_loadu_ps(depth + idx) : _mm_maskload_ps(depth + idx, in4);
                const __m128 hi = !row2 ? _mm_setzero_ps()
                                        : (n_in >= 4 ? _mm_loadu_ps(depth + (idx - std::size_t(fb_w)))
                                                     : _mm_maskload_ps(depth + (idx - std::size_t(fb_w)), in4));
                zbv = _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
            }
            if (func == 0) mask &= _mm256_movemask_ps(_mm256_cmp_ps(z, zbv, _CMP_LT_OQ));
            else if (func == 1) mask &= _mm256_movemask_ps(_mm256_cmp_ps(z, zbv, _CMP_LE_OQ));
            if (!mask) continue;
            const __m256 w0 = _mm256_mul_ps(f0, q0), w1 = _mm256_mul_ps(f1, q1), w2 = _mm256_mul_ps(f2, q2);
            const __m256 r = _mm256_div_ps(one, _mm256_add_ps(_mm256_add_ps(w0, w1), w2));
            const __m256 l0 = _mm256_mul_ps(w0, r), l1 = _mm256_mul_ps(w1, r), l2 = _mm256_mul_ps(w2, r);
            const __m256 u = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(l0, u0), _mm256_mul_ps(l1, u1)), _mm256_mul_ps(l2, u2));
            const __m256 v = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(l0, v0), _mm256_mul_ps(l1, v1)), _mm256_mul_ps(l2, v2));
            const __m256i Sv = floor_or_round8(_mm256_mul_ps(u, sw), Nearest);
            const __m256i Tv = floor_or_round8(_mm256_mul_ps(v, sh), Nearest);
            const __m256i lanes = _mm256_cmpgt_epi32(_mm256_and_si256(_mm256_set1_epi32(mask), lane_bits), _mm256_setzero_si256());
            __m256i texel;
            if (Nearest) {
                alignas(32) std::int32_t S[8], T[8];
                alignas(32) std::uint32_t t8[8] = {};
                _mm256_store_si256(reinterpret_cast<__m256i*>(S), Sv);
                _mm256_store_si256(reinterpret_cast<__m256i*>(T), Tv);
                for (int i = 0; i < 8; ++i)
                    if (mask & (1 << i)) t8[i] = sample_fixed_inline(tex, S[i], T[i], true, smp);
                texel = _mm256_load_si256(reinterpret_cast<const __m256i*>(t8));
            } else {
                texel = bilinear8(tex, smp.wrap, Sv, Tv, lanes, mask);
            }
            texel = _mm256_or_si256(texel, alpha);
            if (kRows == 2) {
                store_row4(color + idx * 4, depth + idx, ids + idx, mask & 15, _mm256_castsi256_si128(texel),
                           _mm256_castps256_ps128(z), _mm256_castsi256_si128(triv), write_depth);
                if (mask >> 4) {
                    const std::size_t up = idx - std::size_t(fb_w);
                    store_row4(color + up * 4, depth + up, ids + up, mask >> 4, _mm256_extracti128_si256(texel, 1),
                               _mm256_extractf128_ps(z, 1), _mm256_castsi256_si128(triv), write_depth);
                }
            } else if (mask == 255) {
                _mm256_storeu_si256(reinterpret_cast<__m256i*>(color + idx * 4), texel);
                if (write_depth) _mm256_storeu_ps(depth + idx, z);
                _mm256_storeu_si256(reinterpret_cast<__m256i*>(ids + idx), triv);
            } else {
                _mm256_maskstore_epi32(reinterpret_cast<int*>(color + idx * 4), lanes, texel);
                if (write_depth) _mm256_maskstore_ps(depth + idx, lanes, z);
                _mm256_maskstore_epi32(reinterpret_cast<int*>(ids + idx), lanes, triv);
            }
        }
    }
}

// Rectangles narrower than this use the 4×2 blocks: on the dense-sphere benchmark (rows of ~3 pixels,
// 2.8 of 8 lanes used in 8×1 groups) widths below 16 gave the fewest instructions (callgrind: −3 % of the
// whole run, ~−6 % of the frame) and the best times.
constexpr int kBlockMaxWidth = 16;

// The kernel with edge lanes Edges, instantiated per filter; returns true (drawn).
template <class Edges>
bool unlit_kernel(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                  float* depth, std::uint32_t* ids) {
    if (ds.sampler.filter == Filter::nearest) raster_unlit_tex_avx2<true, Edges>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    else raster_unlit_tex_avx2<false, Edges>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    return true;
}

}  // namespace

// The widest exact lane type that holds the prim's extent (the 4×2 blocks only for narrow rectangles).
bool rect_unlit_avx2(const DrawState& ds, const FragConsts& fc, std::int32_t ext_x, std::int32_t ext_y, int x0,
                     int y0, int x1, int y1, std::uint8_t* color, float* depth, std::uint32_t* ids) {
    if (Avx2EdgesI32<2>::fits(ext_x, ext_y) && x1 - x0 < kBlockMaxWidth)
        return unlit_kernel<Avx2EdgesI32<2>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    if (Avx2EdgesI32<1>::fits(ext_x, ext_y)) return unlit_kernel<Avx2EdgesI32<1>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    if (Avx2EdgesF64::fits(ext_x, ext_y)) return unlit_kernel<Avx2EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    return false;
}

}  // namespace facetex::raster_detail
#endif
