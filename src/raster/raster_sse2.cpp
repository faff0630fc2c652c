// The SSE2 textured-unlit kernel (raster_kernels.hpp rect_unlit_sse2): the arithmetic of the scalar kernel
// (raster_scalar.cpp raster_unlit_tex) on four pixels of a row at a time. SSE2 is the x86-64 baseline, so this
// file needs no target attribute or flag; it is empty where the compiler has no SSE2.
#include "raster_kernels.hpp"
#include "raster_sampler.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>

#include <cstddef>
#include <cstdint>

namespace facetex::raster_detail {
namespace {

// SSE2 version of raster_unlit_tex, four pixels of a row at a time. The edge values travel in one of two
// exact lane types (the Edges template argument):
// - EdgesI32, for triangles whose snapped extent is at most 2^14 sub-pixel units (64 px) on both axes:
//   every edge value of a pixel centre inside the bounding box — and of the up to three lanes past its
//   right end — satisfies |e| ≤ 2·2^14·(2^14 + 3·2^8) < 2^30, so int32 lanes hold it exactly (the lanes
//   beyond the last row may wrap; SSE2 integer adds are modular and those values are never used);
// - EdgesF64, for extents up to 2^20 (4096 px): |e| ≤ 2·2^20·(2^20 + 2^10) < 2^42, exact in binary64 lanes.
// Either way converting a lane to binary32 (cvtdq2ps / cvtpd2ps, round to nearest even) gives the same
// float as the scalar int64 → float conversion, and every later operation is the same IEEE operation in
// the same order on each lane (mulps/addps/divps, min/max clamps that agree with the scalar ternaries for
// non-NaN values and send NaN to the same bound, cvtps2dq rounding to nearest even like nearbyint).
struct EdgesI32 {
    __m128i row[3], step4[3], sy[3], nb[3], e[3];
    EdgesI32(const FragConsts& fc, int x0, int y0) {
        for (int k = 0; k < 3; ++k) {
            const std::int32_t sx = -fc.edge[k].dy * kSubpixelScale;
            const std::int32_t e00 = static_cast<std::int32_t>(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias);
            row[k] = _mm_add_epi32(_mm_set1_epi32(e00), _mm_setr_epi32(0, sx, 2 * sx, 3 * sx));
            step4[k] = _mm_set1_epi32(4 * sx);
            sy[k] = _mm_set1_epi32(fc.edge[k].dx * kSubpixelScale);
            nb[k] = _mm_set1_epi32(-static_cast<std::int32_t>(fc.edge[k].bias));
        }
    }
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 14) && ext_y <= (1 << 14); }
    void begin_row() {
        for (int k = 0; k < 3; ++k) e[k] = row[k];
    }
    int mask() const {  // lanes with e0, e1, e2 all ≥ 0: the sign bit of e0 | e1 | e2 is clear
        const __m128i o = _mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]);
        return ~_mm_movemask_ps(_mm_castsi128_ps(o)) & 15;
    }
    __m128 f(int k) const { return _mm_cvtepi32_ps(_mm_add_epi32(e[k], nb[k])); }
    void step() {
        for (int k = 0; k < 3; ++k) e[k] = _mm_add_epi32(e[k], step4[k]);
    }
    void next_row() {
        for (int k = 0; k < 3; ++k) row[k] = _mm_add_epi32(row[k], sy[k]);
    }
};

struct EdgesF64 {
    __m128d row[3], step4[3], off01[3], off23[3], sy[3], nb[3], ea[3], eb[3];
    EdgesF64(const FragConsts& fc, int x0, int y0) {
        for (int k = 0; k < 3; ++k) {
            const double sx = -double(fc.edge[k].dy) * kSubpixelScale;
            row[k] = _mm_set1_pd(double(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias));
            off01[k] = _mm_set_pd(sx, 0.0);
            off23[k] = _mm_set_pd(3.0 * sx, 2.0 * sx);
            step4[k] = _mm_set1_pd(4.0 * sx);
            sy[k] = _mm_set1_pd(double(fc.edge[k].dx) * kSubpixelScale);
            nb[k] = _mm_set1_pd(-double(fc.edge[k].bias));
        }
    }
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 20) && ext_y <= (1 << 20); }
    void begin_row() {
        for (int k = 0; k < 3; ++k) {
            ea[k] = _mm_add_pd(row[k], off01[k]);
            eb[k] = _mm_add_pd(row[k], off23[k]);
        }
    }
    int mask() const {
        const __m128d z = _mm_setzero_pd();
        const int ma = _mm_movemask_pd(_mm_and_pd(_mm_and_pd(_mm_cmpge_pd(ea[0], z), _mm_cmpge_pd(ea[1], z)),
                                                  _mm_cmpge_pd(ea[2], z)));
        const int mb = _mm_movemask_pd(_mm_and_pd(_mm_and_pd(_mm_cmpge_pd(eb[0], z), _mm_cmpge_pd(eb[1], z)),
                                                  _mm_cmpge_pd(eb[2], z)));
        return ma | (mb << 2);
    }
    __m128 f(int k) const {
        return _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(ea[k], nb[k])), _mm_cvtpd_ps(_mm_add_pd(eb[k], nb[k])));
    }
    void step() {
        for (int k = 0; k < 3; ++k) {
            ea[k] = _mm_add_pd(ea[k], step4[k]);
            eb[k] = _mm_add_pd(eb[k], step4[k]);
        }
    }
    void next_row() {
        for (int k = 0; k < 3; ++k) row[k] = _mm_add_pd(row[k], sy[k]);
    }
};

// Four 32-bit values from four scalars, in registers (building the vector through memory would stall on
// store forwarding).
inline __m128i gather4(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    const __m128i ab = _mm_unpacklo_epi32(_mm_cvtsi32_si128(std::int32_t(a)), _mm_cvtsi32_si128(std::int32_t(b)));
    const __m128i cd = _mm_unpacklo_epi32(_mm_cvtsi32_si128(std::int32_t(c)), _mm_cvtsi32_si128(std::int32_t(d)));
    return _mm_unpacklo_epi64(ab, cd);
}

// Bilinear samples of four lanes at once: the texel addressing of sample_fixed_inline per written lane, then
// both lerp stages on 16-bit lanes — per channel (a·(256 − w) + b·w + 128) >> 8 < 2^16, so mullo/add/srli
// are exact — giving the same bytes as sample_fixed_inline.
inline __m128i bilinear4(const Texture& tex, Wrap wrap, __m128i Sv, __m128i Tv, int mask) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    // floor(S / 256) without shifting a negative value: (S + 2^31 as unsigned) >> 8, minus 2^23; the
    // fraction is S − 256·floor(S / 256) = S & 255.
    const __m128i bias = _mm_set1_epi32(std::int32_t(0x80000000u)), b23 = _mm_set1_epi32(1 << 23);
    const __m128i c255 = _mm_set1_epi32(255);
    // Lanes nobody writes get coordinate 0, so their (possibly far out of range) addressing is never used.
    const __m128i lanes = _mm_cmpgt_epi32(_mm_and_si128(_mm_set1_epi32(mask), _mm_setr_epi32(1, 2, 4, 8)),
                                          _mm_setzero_si128());
    const __m128i x0v = _mm_and_si128(_mm_sub_epi32(_mm_srli_epi32(_mm_add_epi32(Sv, bias), 8), b23), lanes);
    const __m128i y0v = _mm_and_si128(_mm_sub_epi32(_mm_srli_epi32(_mm_add_epi32(Tv, bias), 8), b23), lanes);
    const __m128i fxv = _mm_and_si128(Sv, c255), fyv = _mm_and_si128(Tv, c255);
    // Interior fast path: every written lane has its 2×2 footprint inside the texture (no wrapping). Then
    // W ≥ 2 and H ≥ 2, so the zeroed lanes address texels (0..1, 0..1), inside too.
    const __m128i out_x = _mm_or_si128(_mm_cmpgt_epi32(x0v, _mm_set1_epi32(W - 2)), _mm_cmplt_epi32(x0v, _mm_setzero_si128()));
    const __m128i out_y = _mm_or_si128(_mm_cmpgt_epi32(y0v, _mm_set1_epi32(H - 2)), _mm_cmplt_epi32(y0v, _mm_setzero_si128()));
    const int outside = _mm_movemask_ps(_mm_castsi128_ps(_mm_or_si128(out_x, out_y))) & mask;
    alignas(16) std::int32_t X0[4], Y0[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(X0), x0v);
    _mm_store_si128(reinterpret_cast<__m128i*>(Y0), y0v);
    __m128i A, B, C, D;  // c00, c10, c01, c11 of the four lanes
    if (!outside) {
        // Each lane's two texels of a row are adjacent: one 64-bit load per row and lane, then
        // [c00 c10 | c00' c10'] pairs are split into A/B (and C/D) with shufps.
        const std::size_t top = std::size_t(H - 1) * std::size_t(W);
        __m128i p0[4], p1[4];
        for (int i = 0; i < 4; ++i) {
            const std::uint32_t* r0 = tx + (top - std::size_t(Y0[i]) * std::size_t(W) + std::size_t(X0[i]));
            p0[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0));
            p1[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0 - W));
        }
        const __m128 t01 = _mm_castsi128_ps(_mm_unpacklo_epi64(p0[0], p0[1]));
        const __m128 t23 = _mm_castsi128_ps(_mm_unpacklo_epi64(p0[2], p0[3]));
        const __m128 b01 = _mm_castsi128_ps(_mm_unpacklo_epi64(p1[0], p1[1]));
        const __m128 b23v = _mm_castsi128_ps(_mm_unpacklo_epi64(p1[2], p1[3]));
        A = _mm_castps_si128(_mm_shuffle_ps(t01, t23, _MM_SHUFFLE(2, 0, 2, 0)));
        B = _mm_castps_si128(_mm_shuffle_ps(t01, t23, _MM_SHUFFLE(3, 1, 3, 1)));
        C = _mm_castps_si128(_mm_shuffle_ps(b01, b23v, _MM_SHUFFLE(2, 0, 2, 0)));
        D = _mm_castps_si128(_mm_shuffle_ps(b01, b23v, _MM_SHUFFLE(3, 1, 3, 1)));
    } else {
        std::uint32_t c[4][4] = {};
        wrapped_footprints<4>(tex, wrap, X0, Y0, mask, c);
        A = gather4(c[0][0], c[0][1], c[0][2], c[0][3]);
        B = gather4(c[1][0], c[1][1], c[1][2], c[1][3]);
        C = gather4(c[2][0], c[2][1], c[2][2], c[2][3]);
        D = gather4(c[3][0], c[3][1], c[3][2], c[3][3]);
    }
    const __m128i z = _mm_setzero_si128(), c256 = _mm_set1_epi16(256), c128 = _mm_set1_epi16(128);
    auto lerp = [&](__m128i a, __m128i b, __m128i w) {
        const __m128i sum = _mm_add_epi16(_mm_mullo_epi16(a, _mm_sub_epi16(c256, w)), _mm_mullo_epi16(b, w));
        return _mm_srli_epi16(_mm_add_epi16(sum, c128), 8);
    };
    // Weights per lane broadcast to its four channels: [w0 w0 w0 w0 w1 w1 w1 w1] and [w2 ×4, w3 ×4].
    const __m128i fx16 = _mm_packs_epi32(fxv, fxv), fy16 = _mm_packs_epi32(fyv, fyv);
    const __m128i fx2 = _mm_unpacklo_epi16(fx16, fx16), fy2 = _mm_unpacklo_epi16(fy16, fy16);
    const __m128i wx_lo = _mm_unpacklo_epi32(fx2, fx2), wx_hi = _mm_unpackhi_epi32(fx2, fx2);
    const __m128i wy_lo = _mm_unpacklo_epi32(fy2, fy2), wy_hi = _mm_unpackhi_epi32(fy2, fy2);
    const __m128i top_lo = lerp(_mm_unpacklo_epi8(A, z), _mm_unpacklo_epi8(B, z), wx_lo);
    const __m128i top_hi = lerp(_mm_unpackhi_epi8(A, z), _mm_unpackhi_epi8(B, z), wx_hi);
    const __m128i bot_lo = lerp(_mm_unpacklo_epi8(C, z), _mm_unpacklo_epi8(D, z), wx_lo);
    const __m128i bot_hi = lerp(_mm_unpackhi_epi8(C, z), _mm_unpackhi_epi8(D, z), wx_hi);
    return _mm_packus_epi16(lerp(top_lo, bot_lo, wy_lo), lerp(top_hi, bot_hi, wy_hi));
}

template <bool Nearest, class Edges>
void raster_unlit_tex_sse2(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                           std::uint8_t* color, float* depth, std::uint32_t* ids) {
    Edges E(fc, x0, y0);
    const __m128 zc0 = _mm_set1_ps(fc.zc[0]), zc1 = _mm_set1_ps(fc.zc[1]), zc2 = _mm_set1_ps(fc.zc[2]);
    const __m128 q0 = _mm_set1_ps(fc.q[0]), q1 = _mm_set1_ps(fc.q[1]), q2 = _mm_set1_ps(fc.q[2]);
    const __m128 u0 = _mm_set1_ps(fc.a[0][0]), u1 = _mm_set1_ps(fc.a[1][0]), u2 = _mm_set1_ps(fc.a[2][0]);
    const __m128 v0 = _mm_set1_ps(fc.a[0][1]), v1 = _mm_set1_ps(fc.a[1][1]), v2 = _mm_set1_ps(fc.a[2][1]);
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128 lim = _mm_set1_ps(1073741824.0f), nlim = _mm_set1_ps(-1073741824.0f);
    const Texture& tex = *ds.texture;
    const __m128 sw = _mm_set1_ps(static_cast<float>(tex.width * 256));
    const __m128 sh = _mm_set1_ps(static_cast<float>(tex.height * 256));
    const __m128i c128 = _mm_set1_epi32(128);
    const __m128i alpha = _mm_set1_epi32(std::int32_t(0xff000000u));
    const __m128i triv = _mm_set1_epi32(std::int32_t(fc.tri));
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const std::uint32_t tri = fc.tri;
    const int func = ds.depth_func == DepthFunc::less ? 0 : (ds.depth_func == DepthFunc::lequal ? 1 : 2);
    const bool write_depth = ds.depth_write;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    auto floor_or_round = [&](__m128 x) {
        x = _mm_min_ps(_mm_max_ps(x, nlim), lim);  // NaN → −2^30 (maxps returns its second operand)
        if (Nearest) {
            const __m128i t = _mm_cvttps_epi32(x);
            const __m128 gt = _mm_cmpgt_ps(_mm_cvtepi32_ps(t), x);  // truncation went up: subtract 1
            return _mm_sub_epi32(_mm_add_epi32(t, _mm_castps_si128(gt)), c128);
        }
        return _mm_sub_epi32(_mm_cvtps_epi32(x), c128);
    };
    for (int y = y0; y <= y1; ++y, E.next_row()) {
        E.begin_row();
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        for (int x = x0; x <= x1; x += 4, E.step()) {
            const int n_in = x1 - x + 1;  // lanes inside the rectangle (≥ 1)
            int mask = E.mask() & (n_in >= 4 ? 15 : (1 << n_in) - 1);
            if (!mask) continue;
            const __m128 f0 = E.f(0), f1 = E.f(1), f2 = E.f(2);
            __m128 z = _mm_add_ps(_mm_add_ps(_mm_mul_ps(f0, zc0), _mm_mul_ps(f1, zc1)), _mm_mul_ps(f2, zc2));
            z = _mm_min_ps(_mm_max_ps(z, zero), one);
            const std::size_t idx = rowbase + std::size_t(x);
            // Stored depths of the lanes inside this rectangle (never a neighbour tile's pixels, which another
            // thread may be writing); lanes past x1 read as 0 and are masked off anyway.
            const float* dp = depth + idx;
            const __m128 zbv = n_in >= 4 ? _mm_loadu_ps(dp)
                                         : _mm_setr_ps(dp[0], n_in > 1 ? dp[1] : 0.0f, n_in > 2 ? dp[2] : 0.0f, 0.0f);
            if (func == 0) mask &= _mm_movemask_ps(_mm_cmplt_ps(z, zbv));
            else if (func == 1) mask &= _mm_movemask_ps(_mm_cmple_ps(z, zbv));
            if (!mask) continue;
            const __m128 w0 = _mm_mul_ps(f0, q0), w1 = _mm_mul_ps(f1, q1), w2 = _mm_mul_ps(f2, q2);
            const __m128 r = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(w0, w1), w2));
            const __m128 l0 = _mm_mul_ps(w0, r), l1 = _mm_mul_ps(w1, r), l2 = _mm_mul_ps(w2, r);
            const __m128 u = _mm_add_ps(_mm_add_ps(_mm_mul_ps(l0, u0), _mm_mul_ps(l1, u1)), _mm_mul_ps(l2, u2));
            const __m128 v = _mm_add_ps(_mm_add_ps(_mm_mul_ps(l0, v0), _mm_mul_ps(l1, v1)), _mm_mul_ps(l2, v2));
            const __m128i Sv = floor_or_round(_mm_mul_ps(u, sw)), Tv = floor_or_round(_mm_mul_ps(v, sh));
            __m128i texel;
            if (Nearest) {
                alignas(16) std::int32_t S[4], T[4];
                _mm_store_si128(reinterpret_cast<__m128i*>(S), Sv);
                _mm_store_si128(reinterpret_cast<__m128i*>(T), Tv);
                std::uint32_t t4[4] = {};
                for (int i = 0; i < 4; ++i)
                    if (mask & (1 << i)) t4[i] = sample_fixed_inline(tex, S[i], T[i], true, smp);
                texel = gather4(t4[0], t4[1], t4[2], t4[3]);
            } else {
                texel = bilinear4(tex, smp.wrap, Sv, Tv, mask);
            }
            texel = _mm_or_si128(texel, alpha);
            if (mask == 15) {  // the whole group: three vector stores
                _mm_storeu_si128(reinterpret_cast<__m128i*>(color + idx * 4), texel);
                if (write_depth) _mm_storeu_ps(depth + idx, z);
                _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + idx), triv);
                continue;
            }
            alignas(16) float zs[4];
            alignas(16) std::uint32_t cs[4];
            _mm_store_ps(zs, z);
            _mm_store_si128(reinterpret_cast<__m128i*>(cs), texel);
            for (int i = 0; i < 4; ++i) {
                if (!(mask & (1 << i))) continue;
                const std::size_t j = idx + std::size_t(i);
                store_rgba(color + j * 4, cs[i]);
                if (write_depth) depth[j] = zs[i];
                ids[j] = tri;
            }
        }
    }
}

// The kernel with edge lanes Edges, instantiated per filter; returns true (drawn).
template <class Edges>
bool unlit_kernel(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                  float* depth, std::uint32_t* ids) {
    if (ds.sampler.filter == Filter::nearest) raster_unlit_tex_sse2<true, Edges>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    else raster_unlit_tex_sse2<false, Edges>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    return true;
}

}  // namespace

// int32 lanes when they hold the prim's extent, else binary64 lanes.
bool rect_unlit_sse2(const DrawState& ds, const FragConsts& fc, std::int32_t ext_x, std::int32_t ext_y, int x0,
                     int y0, int x1, int y1, std::uint8_t* color, float* depth, std::uint32_t* ids) {
    if (EdgesI32::fits(ext_x, ext_y)) return unlit_kernel<EdgesI32>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    if (EdgesF64::fits(ext_x, ext_y)) return unlit_kernel<EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    return false;
}

}  // namespace facetex::raster_detail
#endif
