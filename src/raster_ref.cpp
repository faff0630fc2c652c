// The reference rasterizer: SPEC.md §5 read literally, one triangle at a time in submission order, every pixel
// of its bounding box tested with edge functions computed from scratch (no binning, no tiles, no incremental
// stepping, no threads). It shares the arithmetic of raster_internal.hpp with the fast path; tests require
// the two to produce identical framebuffers.
#include "raster_internal.hpp"

#include <cstdio>
#include <limits>
#include <string>

namespace facetex {

using namespace raster_detail;

namespace {

// The attribute export of one fragment (AttributeExport). Values: shade_fragment's own binary32 expressions,
// operation for operation (so they are the bits the sampler received); derivatives: binary64 from the same
// integer edge values. Writes only when the fragment passes the depth test against `zb` (the depth-buffer
// value before shade_fragment ran), i.e. exactly when shade_fragment writes the pixel.
void export_fragment(const DrawState& ds, const FragConsts& fc, const std::int64_t e[3], float zb, float* out) {
    const float f0 = static_cast<float>(e[0]), f1 = static_cast<float>(e[1]), f2 = static_cast<float>(e[2]);
    float z = ((f0 * fc.zc[0]) + (f1 * fc.zc[1])) + (f2 * fc.zc[2]);
    z = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
    const bool pass = ds.depth_func == DepthFunc::less ? z < zb : (ds.depth_func == DepthFunc::lequal ? z <= zb : true);
    if (!pass) return;
    const float w0 = f0 * fc.q[0], w1 = f1 * fc.q[1], w2 = f2 * fc.q[2];
    const float r = 1.0f / ((w0 + w1) + w2);
    const float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
    // attr = Σ w_k a_k / Σ w_k with w_k = e_k q_k: ∂attr = Σ ∂w_k (a_k − attr) / Σ w_k.
    const double W[3] = {double(e[0]) * double(fc.q[0]), double(e[1]) * double(fc.q[1]), double(e[2]) * double(fc.q[2])};
    const double sw = W[0] + W[1] + W[2];
    double dWx[3], dWy[3];
    for (int k = 0; k < 3; ++k) {
        dWx[k] = -256.0 * double(fc.edge[k].dy) * double(fc.q[k]);
        dWy[k] = 256.0 * double(fc.edge[k].dx) * double(fc.q[k]);
    }
    for (int j = 0; j < kAttrs; ++j) {
        out[j] = ((l0 * fc.a[0][j]) + (l1 * fc.a[1][j])) + (l2 * fc.a[2][j]);
        const double a = (W[0] * fc.a[0][j] + W[1] * fc.a[1][j] + W[2] * fc.a[2][j]) / sw;
        double gx = 0.0, gy = 0.0;
        for (int k = 0; k < 3; ++k) {
            gx += dWx[k] * (double(fc.a[k][j]) - a);
            gy += dWy[k] * (double(fc.a[k][j]) - a);
        }
        out[kAttrs + j] = static_cast<float>(gx / sw);
        out[2 * kAttrs + j] = static_cast<float>(gy / sw);
    }
}

}  // namespace

static_assert(AttributeExport::kChannels == 3 * kAttrs, "export layout: values, d/dx, d/dy");

Status render_reference(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats,
                        AttributeExport* attrs) {
    DrawState ds;
    Status st = prepare_draw(mesh, params, fb, ds);
    if (!st) return st;
    if (params.clear) fb.clear(params.clear_color);
    RenderStats rs;
    std::uint8_t* color = fb.color.data.data();
    float* depth = fb.depth.data();
    std::uint32_t* ids = fb.triangle_id.data();
    float* ex = nullptr;
    if (attrs) {
        attrs->width = fb.width();
        attrs->height = fb.height();
        attrs->values.assign(std::size_t(fb.width()) * std::size_t(fb.height()) * AttributeExport::kChannels,
                             std::numeric_limits<float>::quiet_NaN());
        ex = attrs->values.data();
    }

    auto draw_prim = [&](const Prim& p) {
        ++rs.triangles_setup;
        FragConsts fc;
        make_frag_consts(ds, p, fc);
        for (std::int32_t y = p.by0; y <= p.by1; ++y) {
            for (std::int32_t x = p.bx0; x <= p.bx1; ++x) {
                std::int64_t e[3];
                bool inside = true;
                for (int k = 0; k < 3; ++k) {
                    e[k] = edge_at(fc.edge[k], x, y);
                    // Covered: E > 0, or E == 0 on a top-left edge.
                    if (!(e[k] > 0 || (e[k] == 0 && fc.edge[k].bias == 0))) inside = false;
                }
                if (!inside) continue;
                if (ex) {
                    const std::size_t idx = std::size_t(ds.fb_h - 1 - y) * std::size_t(ds.fb_w) + std::size_t(x);
                    export_fragment(ds, fc, e, depth[idx], ex + idx * AttributeExport::kChannels);
                }
                shade_fragment(ds, fc, e[0], e[1], e[2], x, y, color, depth, ids);
            }
        }
    };

    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        ++rs.triangles_in;
        const Triangle& t = mesh.triangles[i];
        ClipVert cv[3];
        std::uint32_t o[3];
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = mesh.positions[t.p[k]];
            const glm::vec4 cl = transform(ds.mvp, p);
            cv[k].c[0] = cl.x;
            cv[k].c[1] = cl.y;
            cv[k].c[2] = cl.z;
            cv[k].c[3] = cl.w;
            corner_attrs(mesh, t, k, ds, cv[k].a);
            o[k] = outcode(cv[k].c);
        }
        if ((o[0] | o[1] | o[2]) & kBad) continue;        // NaN/infinite position: nothing drawn
        if (o[0] & o[1] & o[2] & kRejectMask) continue;   // wholly outside one frustum plane
        const std::uint32_t planes = (o[0] | o[1] | o[2]) & kClipMask;
        if (planes) ++rs.triangles_clipped;
        // Unclipped triangles take the same path: with no plane selected the clipper returns the triangle.
        rs.triangles_culled += std::uint64_t(clip_and_emit(ds, cv, planes, static_cast<std::uint32_t>(i), draw_prim));
    }
    if (stats) *stats = rs;
    return Status::success();
}

std::vector<std::uint8_t> encode_attributes(const AttributeExport& a) {
    const std::string head = "facetex-attributes 1\n" + std::to_string(a.width) + " " + std::to_string(a.height) + " " +
                             std::to_string(AttributeExport::kChannels) + "\n";
    std::vector<std::uint8_t> out(head.begin(), head.end());
    out.reserve(head.size() + a.values.size() * 4);
    for (float f : a.values) {
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        for (int b = 0; b < 32; b += 8) out.push_back(static_cast<std::uint8_t>(u >> b));
    }
    return out;
}

Result<AttributeExport> decode_attributes(const std::vector<std::uint8_t>& bytes) {
    const std::string magic = "facetex-attributes 1\n";
    if (bytes.size() < magic.size() || std::memcmp(bytes.data(), magic.data(), magic.size()) != 0)
        return Error("not a facetex attribute export (expected \"facetex-attributes 1\")");
    std::size_t p = magic.size();
    std::string line;
    while (p < bytes.size() && bytes[p] != '\n' && line.size() < 64) line.push_back(char(bytes[p++]));
    ++p;
    AttributeExport a;
    int c = 0;
    if (std::sscanf(line.c_str(), "%d %d %d", &a.width, &a.height, &c) != 3 || a.width < 1 || a.height < 1 ||
        a.width > kMaxTarget || a.height > kMaxTarget || c != AttributeExport::kChannels)
        return Error("attribute export: bad size line '" + line + "'");
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height) * std::size_t(c);
    if (p > bytes.size() || bytes.size() - p != n * 4) return Error("attribute export: truncated or overlong data");
    a.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* b = &bytes[p + 4 * i];
        const std::uint32_t u = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
        std::memcpy(&a.values[i], &u, 4);
    }
    return a;
}

}  // namespace facetex
