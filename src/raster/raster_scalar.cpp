// The fast path's scalar kernels (raster_kernels.hpp): the general fragment path (every shade mode, the
// wireframe overlay) and the scalar textured-unlit kernel, both stepping 64-bit integer edge functions one pixel
// at a time (SPEC.md §5.5).
#include "raster_kernels.hpp"
#include "raster_sampler.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace facetex::raster_detail {
namespace {

// A shaded channel value to 8 bits (SPEC.md §5.7): sat8(floor(x + 0.5)); NaN → 0.
inline std::uint8_t sat8_round(float x) {
    const float y = x + 0.5f;
    if (!(y >= 0.0f)) return 0;
    if (y >= 255.0f) return 255;
    return static_cast<std::uint8_t>(static_cast<std::int32_t>(y));  // y ≥ 0: truncation is floor
}

// Shades one covered pixel (SPEC.md §5.6 depth, §5.7 interpolation and shading, §5.9 the write). e0..e2 are the
// unbiased edge values (≥ 0), (px, py) the window pixel. Writes colour/depth/id at image row fb_h − 1 − py when
// the depth test passes.
// raster_ref.cpp ref_fragment / ref_shade compute the same operations in the same order, on purpose, and stay
// separate: SPEC.md §5.5 "Implementation paths" requires the reference path to be §5 written a second time,
// sharing no depth, interpolation, sampling or shading code with this path, so that a mistake here shows up as a
// difference between the two (tools/mutation-check proves the tests see it) instead of being copied into both.
inline void shade_fragment(const DrawState& ds, const FragConsts& fc, std::int64_t e0, std::int64_t e1,
                           std::int64_t e2, std::int32_t px, std::int32_t py, std::uint8_t* color,
                           float* depth, std::uint32_t* ids) {
    const float f0 = static_cast<float>(e0), f1 = static_cast<float>(e1), f2 = static_cast<float>(e2);
    float z = ((f0 * fc.zc[0]) + (f1 * fc.zc[1])) + (f2 * fc.zc[2]);
    z = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
    const std::size_t idx = std::size_t(ds.fb_h - 1 - py) * std::size_t(ds.fb_w) + std::size_t(px);
    const float zb = depth[idx];
    const bool pass = ds.depth_func == DepthFunc::less ? z < zb : (ds.depth_func == DepthFunc::lequal ? z <= zb : true);
    if (!pass) return;
    std::uint32_t out;
    if (ds.shade == Shade::flat || (ds.shade == Shade::unlit && !ds.texture)) {
        out = ds.flat;
    } else {
        const float w0 = f0 * fc.q[0], w1 = f1 * fc.q[1], w2 = f2 * fc.q[2];
        const float r = 1.0f / ((w0 + w1) + w2);
        const float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
        auto interp = [&](int k) { return ((l0 * fc.a[0][k]) + (l1 * fc.a[1][k])) + (l2 * fc.a[2][k]); };
        if (ds.shade == Shade::color) {
            out = std::uint32_t(sat8_round(interp(2) * 255.0f)) | (std::uint32_t(sat8_round(interp(3) * 255.0f)) << 8) |
                  (std::uint32_t(sat8_round(interp(4) * 255.0f)) << 16) | 0xff000000u;
        } else {
            const std::uint32_t base = ds.texture ? sample_uv(*ds.texture, interp(0), interp(1), ds.sampler) : ds.flat;
            if (ds.shade == Shade::unlit) {
                out = base;
            } else {
                const float nx = interp(2), ny = interp(3), nz = interp(4);
                const float len2 = ((nx * nx) + (ny * ny)) + (nz * nz);
                float factor = ds.ambient;
                if (len2 > 0.0f) {
                    const float nl = (((nx * ds.lx) + (ny * ds.ly)) + (nz * ds.lz)) / std::sqrt(len2);
                    factor = ds.ambient + (ds.diffuse * (nl > 0.0f ? nl : 0.0f));
                }
                out = 0;
                for (int sh = 0; sh < 24; sh += 8)
                    out |= std::uint32_t(sat8_round(static_cast<float>((base >> sh) & 255u) * factor)) << sh;
            }
        }
        out = (out & 0x00ffffffu) | 0xff000000u;
    }
    if (ds.wireframe && (e0 < fc.wire_thr[0] || e1 < fc.wire_thr[1] || e2 < fc.wire_thr[2])) out = ds.wire;
    std::uint8_t* c = color + idx * 4;
    c[0] = static_cast<std::uint8_t>(out);
    c[1] = static_cast<std::uint8_t>(out >> 8);
    c[2] = static_cast<std::uint8_t>(out >> 16);
    c[3] = 255;  // alpha = coverage
    if (ds.depth_write) depth[idx] = z;
    ids[idx] = fc.tri;
}

// Specialised kernel for the texture-evaluation mode (Shade::unlit with a texture, no wireframe): the
// arithmetic of shade_fragment's textured path with every constant held in a local, so the byte stores into
// the framebuffer (which may alias anything) do not force reloads.
template <bool Nearest>
void raster_unlit_tex(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                      std::uint8_t* color, float* depth, std::uint32_t* ids) {
    std::int64_t row0 = edge_at(fc.edge[0], x0, y0) + fc.edge[0].bias;
    std::int64_t row1 = edge_at(fc.edge[1], x0, y0) + fc.edge[1].bias;
    std::int64_t row2 = edge_at(fc.edge[2], x0, y0) + fc.edge[2].bias;
    const std::int64_t sx0 = -std::int64_t(fc.edge[0].dy) * kSubpixelScale, sy0 = std::int64_t(fc.edge[0].dx) * kSubpixelScale;
    const std::int64_t sx1 = -std::int64_t(fc.edge[1].dy) * kSubpixelScale, sy1 = std::int64_t(fc.edge[1].dx) * kSubpixelScale;
    const std::int64_t sx2 = -std::int64_t(fc.edge[2].dy) * kSubpixelScale, sy2 = std::int64_t(fc.edge[2].dx) * kSubpixelScale;
    const std::int64_t b0 = fc.edge[0].bias, b1 = fc.edge[1].bias, b2 = fc.edge[2].bias;
    const float zc0 = fc.zc[0], zc1 = fc.zc[1], zc2 = fc.zc[2];
    const float q0 = fc.q[0], q1 = fc.q[1], q2 = fc.q[2];
    const float u0 = fc.a[0][0], u1 = fc.a[1][0], u2 = fc.a[2][0];
    const float v0 = fc.a[0][1], v1 = fc.a[1][1], v2 = fc.a[2][1];
    const std::uint32_t tri = fc.tri;
    const bool lequal = ds.depth_func == DepthFunc::lequal, always = ds.depth_func == DepthFunc::always;
    const bool write_depth = ds.depth_write;
    const Texture& tex = *ds.texture;
    const float sw = static_cast<float>(tex.width * 256), sh = static_cast<float>(tex.height * 256);
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    for (int y = y0; y <= y1; ++y) {
        std::int64_t e0 = row0, e1 = row1, e2 = row2;
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        for (int x = x0; x <= x1; ++x, e0 += sx0, e1 += sx1, e2 += sx2) {
            if ((e0 | e1 | e2) < 0) continue;
            const float f0 = static_cast<float>(e0 - b0), f1 = static_cast<float>(e1 - b1), f2 = static_cast<float>(e2 - b2);
            float z = ((f0 * zc0) + (f1 * zc1)) + (f2 * zc2);
            z = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
            const std::size_t idx = rowbase + std::size_t(x);
            const float zb = depth[idx];
            if (!(always || z < zb || (lequal && z == zb))) continue;
            const float w0 = f0 * q0, w1 = f1 * q1, w2 = f2 * q2;
            const float r = 1.0f / ((w0 + w1) + w2);
            const float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
            const float u = ((l0 * u0) + (l1 * u1)) + (l2 * u2);
            const float v = ((l0 * v0) + (l1 * v1)) + (l2 * v2);
            const std::int32_t S = texel_fixed(u * sw, smp.filter), T = texel_fixed(v * sh, smp.filter);
            const std::uint32_t c = sample_fixed_inline(tex, S, T, true, smp);
            store_rgba(color + idx * 4, c | 0xff000000u);
            if (write_depth) depth[idx] = z;
            ids[idx] = tri;
        }
        row0 += sy0;
        row1 += sy1;
        row2 += sy2;
    }
}

}  // namespace

void rect_unlit_scalar(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                       std::uint8_t* color, float* depth, std::uint32_t* ids) {
    if (ds.sampler.filter == Filter::nearest) raster_unlit_tex<true>(ds, fc, x0, y0, x1, y1, color, depth, ids);
    else raster_unlit_tex<false>(ds, fc, x0, y0, x1, y1, color, depth, ids);
}

void rect_general(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                  float* depth, std::uint32_t* ids) {
    std::int64_t row[3], sx[3], sy[3], bias[3];
    for (int k = 0; k < 3; ++k) {
        row[k] = edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias;
        sx[k] = -std::int64_t(fc.edge[k].dy) * kSubpixelScale;
        sy[k] = std::int64_t(fc.edge[k].dx) * kSubpixelScale;
        bias[k] = fc.edge[k].bias;
    }
    for (int y = y0; y <= y1; ++y) {
        std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
        for (int x = x0; x <= x1; ++x) {
            if ((e0 | e1 | e2) >= 0)
                shade_fragment(ds, fc, e0 - bias[0], e1 - bias[1], e2 - bias[2], x, y, color, depth, ids);
            e0 += sx[0];
            e1 += sx[1];
            e2 += sx[2];
        }
        row[0] += sy[0];
        row[1] += sy[1];
        row[2] += sy[2];
    }
}

}  // namespace facetex::raster_detail
