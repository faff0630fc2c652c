// The fast path's kernel for draws with the GPU features of SPEC.md §5.11–5.13 (raster_kernels.hpp
// rect_extended): mipmaps with the LOD from the exact derivatives, sRGB textures and targets, alpha blending.
// Scalar, one pixel at a time, every shade mode and the wireframe overlay; the SIMD kernels never see these
// draws (DrawState::extended routes them here), so no SIMD lane has to reproduce them. Depth, coverage and
// interpolation are shade_fragment's (raster_scalar.cpp) operations in the same order; the reference path
// (raster_ref.cpp) writes all of it a second time.
#include "raster_kernels.hpp"
#include "raster_sampler.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace facetex::raster_detail {
namespace {

// sat8r / sat16r of SPEC.md §5.7: 0 if NaN or x + 0.5 < 0, max if x + 0.5 ≥ max, else trunc(x + 0.5).
inline std::uint32_t sat_round(float x, float max) {
    const float y = x + 0.5f;
    if (!(y >= 0.0f)) return 0;
    if (y >= max) return static_cast<std::uint32_t>(max);
    return static_cast<std::uint32_t>(static_cast<std::int32_t>(y));
}

// The texel at (i, j) (already wrapped; j counted from the bottom) in the working precision: 8-bit, or
// 16-bit with RGB decoded from sRGB (srgb) or each channel ·257 (promote, a linear texture on a P16 draw).
inline void texel4(const Texture& t, int i, int j, bool srgb, bool promote, std::uint32_t out[4]) {
    const std::uint32_t c = t.texels[std::size_t(t.height - 1 - j) * std::size_t(t.width) + std::size_t(i)];
    for (int ch = 0; ch < 4; ++ch) {
        const std::uint32_t v = (c >> (8 * ch)) & 255u;
        out[ch] = srgb ? (ch < 3 ? srgb_decode16(v) : v * 257u) : (promote ? v * 257u : v);
    }
}

inline std::uint32_t lerp_w(std::uint32_t a, std::uint32_t b, std::uint32_t w) { return (a * (256u - w) + b * w + 128u) >> 8; }

// §5.8 at OBJ (u, v) on one level, 4 channels in the working precision.
void sample_level(const Texture& t, float u, float v, const Sampler& s, bool srgb, bool promote, std::uint32_t out[4]) {
    const std::int32_t S = texel_fixed(u * static_cast<float>(t.width * 256), s.filter);
    const std::int32_t T = texel_fixed(v * static_cast<float>(t.height * 256), s.filter);
    if (s.filter == Filter::nearest) {
        const int i = wrap_coord(floor_div256(std::int64_t(S) + 128), t.width, s.wrap);
        const int j = wrap_coord(floor_div256(std::int64_t(T) + 128), t.height, s.wrap);
        texel4(t, i, j, srgb, promote, out);
        return;
    }
    const std::int32_t x0 = floor_div256(S), y0 = floor_div256(T);
    const std::uint32_t fx = std::uint32_t(S - x0 * 256), fy = std::uint32_t(T - y0 * 256);
    const int i0 = wrap_coord(x0, t.width, s.wrap), i1 = wrap_coord(x0 + 1, t.width, s.wrap);
    const int j0 = wrap_coord(y0, t.height, s.wrap), j1 = wrap_coord(y0 + 1, t.height, s.wrap);
    std::uint32_t c00[4], c10[4], c01[4], c11[4];
    texel4(t, i0, j0, srgb, promote, c00);
    texel4(t, i1, j0, srgb, promote, c10);
    texel4(t, i0, j1, srgb, promote, c01);
    texel4(t, i1, j1, srgb, promote, c11);
    for (int ch = 0; ch < 4; ++ch) out[ch] = lerp_w(lerp_w(c00[ch], c10[ch], fx), lerp_w(c01[ch], c11[ch], fx), fy);
}

// The LOD of SPEC.md §5.11 in 1/256 level: floor(256·log2 ρ) + bias, clamped to [min_lod, max_lod].
inline std::int32_t lod_fixed(const DrawState& ds, const FragConsts& fc, float r, float u, float v) {
    const float dux = (((fc.gx[0] * (fc.a[0][0] - u)) + (fc.gx[1] * (fc.a[1][0] - u))) + (fc.gx[2] * (fc.a[2][0] - u))) * r;
    const float dvx = (((fc.gx[0] * (fc.a[0][1] - v)) + (fc.gx[1] * (fc.a[1][1] - v))) + (fc.gx[2] * (fc.a[2][1] - v))) * r;
    const float duy = (((fc.gy[0] * (fc.a[0][0] - u)) + (fc.gy[1] * (fc.a[1][0] - u))) + (fc.gy[2] * (fc.a[2][0] - u))) * r;
    const float dvy = (((fc.gy[0] * (fc.a[0][1] - v)) + (fc.gy[1] * (fc.a[1][1] - v))) + (fc.gy[2] * (fc.a[2][1] - v))) * r;
    const float W = static_cast<float>(ds.texture->width), H = static_cast<float>(ds.texture->height);
    const float sx = dux * W, tx = dvx * H, sy = duy * W, ty = dvy * H;
    const float rx = (sx * sx) + (tx * tx), ry = (sy * sy) + (ty * ty);
    const float rho2 = rx > ry ? rx : ry;
    std::int32_t lam = lod_log2_fixed(rho2) + ds.lod_bias_f;
    if (lam < ds.min_lod_f) lam = ds.min_lod_f;
    if (lam > ds.max_lod_f) lam = ds.max_lod_f;
    return lam;
}

// The texture colour at (u, v) with mipmapping (§5.11) in the working precision.
void sample_mip(const DrawState& ds, const FragConsts& fc, float r, float u, float v, bool promote, std::uint32_t out[4]) {
    const bool srgb = ds.srgb_texture;
    if (ds.mip == MipFilter::none) {
        sample_level(*ds.texture, u, v, ds.sampler, srgb, promote, out);
        return;
    }
    const std::int32_t lam = lod_fixed(ds, fc, r, u, v);
    const int q = int(ds.levels.size()) - 1;
    if (lam <= 0) {
        sample_level(*ds.levels[0], u, v, ds.sampler, srgb, promote, out);
        return;
    }
    if (ds.mip == MipFilter::nearest) {
        const std::int32_t d = (lam + 127) >> 8;
        sample_level(*ds.levels[std::size_t(d < q ? d : q)], u, v, ds.sampler, srgb, promote, out);
        return;
    }
    const std::int32_t d1 = lam >> 8;
    if (d1 >= q) {
        sample_level(*ds.levels[std::size_t(q)], u, v, ds.sampler, srgb, promote, out);
        return;
    }
    const std::uint32_t f = std::uint32_t(lam & 255);
    std::uint32_t a[4], b[4];
    sample_level(*ds.levels[std::size_t(d1)], u, v, ds.sampler, srgb, promote, a);
    sample_level(*ds.levels[std::size_t(d1 + 1)], u, v, ds.sampler, srgb, promote, b);
    for (int ch = 0; ch < 4; ++ch) out[ch] = lerp_w(a[ch], b[ch], f);
}

void shade_extended(const DrawState& ds, const FragConsts& fc, std::int64_t e0, std::int64_t e1, std::int64_t e2,
                    std::int32_t px, std::int32_t py, std::uint8_t* color, float* depth, std::uint32_t* ids) {
    const float f0 = static_cast<float>(e0), f1 = static_cast<float>(e1), f2 = static_cast<float>(e2);
    float z = ((f0 * fc.zc[0]) + (f1 * fc.zc[1])) + (f2 * fc.zc[2]);
    z = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
    const std::size_t idx = std::size_t(ds.fb_h - 1 - py) * std::size_t(ds.fb_w) + std::size_t(px);
    const float zb = depth[idx];
    const bool pass = ds.depth_func == DepthFunc::less ? z < zb : (ds.depth_func == DepthFunc::lequal ? z <= zb : true);
    if (!pass) return;
    // Working precision (§5.12): 16-bit linear when a texture or the target is sRGB, else 8-bit.
    const bool p16 = ds.srgb_texture || ds.srgb_target;
    const std::uint32_t M = p16 ? 65535u : 255u;
    const std::uint32_t up = p16 ? 257u : 1u;  // 8-bit value → working precision
    const float Mf = static_cast<float>(M);
    std::uint32_t c[4];
    auto set8 = [&](std::uint32_t packed_rgb, std::uint32_t alpha) {
        for (int ch = 0; ch < 3; ++ch) c[ch] = ((packed_rgb >> (8 * ch)) & 255u) * up;
        c[3] = alpha * up;
    };
    if (ds.shade == Shade::flat || (ds.shade == Shade::unlit && !ds.texture)) {
        set8(ds.flat, ds.flat_alpha);
    } else {
        const float w0 = f0 * fc.q[0], w1 = f1 * fc.q[1], w2 = f2 * fc.q[2];
        const float r = 1.0f / ((w0 + w1) + w2);
        const float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
        auto interp = [&](int k) { return ((l0 * fc.a[0][k]) + (l1 * fc.a[1][k])) + (l2 * fc.a[2][k]); };
        if (ds.shade == Shade::color) {
            for (int ch = 0; ch < 3; ++ch) c[ch] = sat_round(interp(2 + ch) * Mf, Mf);
            c[3] = M;
        } else {
            if (ds.texture) sample_mip(ds, fc, r, interp(0), interp(1), p16 && !ds.srgb_texture, c);
            else set8(ds.flat, ds.flat_alpha);
            if (ds.shade == Shade::lambert) {
                const float nx = interp(2), ny = interp(3), nz = interp(4);
                const float len2 = ((nx * nx) + (ny * ny)) + (nz * nz);
                float factor = ds.ambient;
                if (len2 > 0.0f) {
                    const float nl = (((nx * ds.lx) + (ny * ds.ly)) + (nz * ds.lz)) / std::sqrt(len2);
                    factor = ds.ambient + (ds.diffuse * (nl > 0.0f ? nl : 0.0f));
                }
                for (int ch = 0; ch < 3; ++ch) c[ch] = sat_round(static_cast<float>(c[ch]) * factor, Mf);
            }
        }
    }
    if (ds.wireframe && (e0 < fc.wire_thr[0] || e1 < fc.wire_thr[1] || e2 < fc.wire_thr[2])) set8(ds.wire, ds.wire_alpha);
    std::uint8_t* o = color + idx * 4;
    if (ds.blend == Blend::alpha) {
        // §5.13: out = (s·α + d·(M − α) + (M − 1)/2) / M per channel (alpha too), d the stored value in the
        // working precision (sRGB target: RGB decoded).
        const std::uint32_t a = c[3];
        for (int ch = 0; ch < 4; ++ch) {
            const std::uint32_t d = (ds.srgb_target && ch < 3) ? srgb_decode16(o[ch]) : std::uint32_t(o[ch]) * up;
            c[ch] = (c[ch] * a + d * (M - a) + (M - 1u) / 2u) / M;
        }
    } else {
        c[3] = M;  // alpha = coverage
    }
    for (int ch = 0; ch < 4; ++ch) {
        std::uint32_t b = c[ch];
        if (p16) b = (ds.srgb_target && ch < 3) ? srgb_encode16(b) : (b + 128u) / 257u;
        o[ch] = static_cast<std::uint8_t>(b);
    }
    if (ds.depth_write) depth[idx] = z;
    ids[idx] = fc.tri;
}

}  // namespace

void rect_extended(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                   float* depth, std::uint32_t* ids) {
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const std::int64_t e0 = edge_at(fc.edge[0], x, y) + fc.edge[0].bias;
            const std::int64_t e1 = edge_at(fc.edge[1], x, y) + fc.edge[1].bias;
            const std::int64_t e2 = edge_at(fc.edge[2], x, y) + fc.edge[2].bias;
            if ((e0 | e1 | e2) >= 0)
                shade_extended(ds, fc, e0 - fc.edge[0].bias, e1 - fc.edge[1].bias, e2 - fc.edge[2].bias, x, y, color,
                               depth, ids);
        }
}

}  // namespace facetex::raster_detail
