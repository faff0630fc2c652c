// The fast path's per-draw constants and triangle set-up (SPEC.md §5.1–5.7, raster_setup.hpp): shared by the
// tiled fast path and the GL variant's exact mode (tools/gl), never by the reference path (raster_ref.cpp
// writes the same paragraphs a second time, SPEC.md §5.5 "Implementation paths").
#include "raster_setup.hpp"

#include "raster_validate.hpp"

#include <algorithm>

namespace facetex::raster_detail {

Status prepare_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb, DrawState& ds) {
    Status st = validate_draw(mesh, p, fb);
    if (!st) return st;
    const int W = fb.width(), H = fb.height();
    Viewport vp = p.viewport;
    if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
    ds.mvp = mat_mul(p.proj, p.view);
    ds.vp_half_w = static_cast<float>(vp.width) * 0.5f;
    ds.vp_half_h = static_cast<float>(vp.height) * 0.5f;
    ds.vp_ox = static_cast<float>(vp.x) + ds.vp_half_w;
    ds.vp_oy = static_cast<float>(vp.y) + ds.vp_half_h;
    ds.scissor = Rect{vp.x, vp.y, std::min(vp.x + vp.width, W), std::min(vp.y + vp.height, H)};
    ds.cull = p.cull;
    ds.depth_func = p.depth_func;
    ds.depth_write = p.depth_write;
    ds.shade = p.shade;
    ds.texture = (p.texture && !mesh.texcoords.empty() && (p.shade == Shade::unlit || p.shade == Shade::lambert))
                     ? p.texture
                     : nullptr;
    ds.sampler = p.sampler;
    ds.flat = pack(p.flat_color) | 0xff000000u;
    const float len = std::sqrt(((p.light_dir.x * p.light_dir.x) + (p.light_dir.y * p.light_dir.y)) +
                                (p.light_dir.z * p.light_dir.z));
    if (len > 0.0f && std::isfinite(len)) {
        ds.lx = p.light_dir.x / len;
        ds.ly = p.light_dir.y / len;
        ds.lz = p.light_dir.z / len;
    } else {
        ds.lx = ds.ly = ds.lz = 0.0f;
    }
    ds.ambient = p.ambient;
    ds.diffuse = p.diffuse;
    ds.wireframe = p.wireframe;
    ds.wire = pack(p.wire_color) | 0xff000000u;
    ds.wire_half = static_cast<double>(p.wire_width) * 0.5;
    ds.fb_w = W;
    ds.fb_h = H;
    return Status::success();
}

void corner_attrs(const Mesh& mesh, const Triangle& t, int k, const DrawState& ds, float out[kAttrs]) {
    if (t.t[k] != kNoIndex) {
        out[0] = mesh.texcoords[t.t[k]].x;
        out[1] = mesh.texcoords[t.t[k]].y;
    } else {
        out[0] = out[1] = 0.0f;
    }
    out[2] = out[3] = out[4] = 0.0f;
    if (ds.shade == Shade::color) {
        const glm::vec3 c = mesh.colors.empty() ? glm::vec3(1.0f) : mesh.colors[t.p[k]];
        out[2] = c.x;
        out[3] = c.y;
        out[4] = c.z;
    } else if (ds.shade == Shade::lambert) {
        glm::vec3 n;
        if (t.n[k] != kNoIndex) {
            n = mesh.normals[t.n[k]];
        } else {
            const glm::vec3 p0 = mesh.positions[t.p[0]], p1 = mesh.positions[t.p[1]], p2 = mesh.positions[t.p[2]];
            const glm::vec3 a(p1.x - p0.x, p1.y - p0.y, p1.z - p0.z), b(p2.x - p0.x, p2.y - p0.y, p2.z - p0.z);
            n = glm::vec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
        }
        out[2] = n.x;
        out[3] = n.y;
        out[4] = n.z;
    }
}

bool setup_prim(const DrawState& ds, const PrimVert& v0, const PrimVert& v1, const PrimVert& v2,
                std::uint32_t edge_real, std::uint32_t tri, Prim& out, bool* culled) {
    *culled = false;
    const std::int64_t A = std::int64_t(v1.X - v0.X) * std::int64_t(v2.Y - v0.Y) -
                           std::int64_t(v2.X - v0.X) * std::int64_t(v1.Y - v0.Y);
    if (A == 0) return false;
    const bool front = A > 0;  // counter-clockwise in window coordinates (y up) = GL front face
    if ((ds.cull == Cull::back && !front) || (ds.cull == Cull::front && front)) {
        *culled = true;
        return false;
    }
    const std::int32_t minX = std::min({v0.X, v1.X, v2.X}), maxX = std::max({v0.X, v1.X, v2.X});
    const std::int32_t minY = std::min({v0.Y, v1.Y, v2.Y}), maxY = std::max({v0.Y, v1.Y, v2.Y});
    out.bx0 = std::max(first_centre(minX), ds.scissor.x0);
    out.bx1 = std::min(last_centre(maxX), ds.scissor.x1 - 1);
    out.by0 = std::max(first_centre(minY), ds.scissor.y0);
    out.by1 = std::min(last_centre(maxY), ds.scissor.y1 - 1);
    if (out.bx0 > out.bx1 || out.by0 > out.by1) return false;
    out.v[0] = v0;
    if (front) {
        out.v[1] = v1;
        out.v[2] = v2;
        out.edge_real = edge_real;
        out.area = A;
    } else {
        // Make it counter-clockwise: (v0, v2, v1). Edge 0 (v2→v1) is old edge 0 reversed; edge 1 (v1→v0) is
        // old edge 2; edge 2 (v0→v2) is old edge 1.
        out.v[1] = v2;
        out.v[2] = v1;
        out.edge_real = (edge_real & 1u) | ((edge_real >> 1) & 2u) | ((edge_real << 1) & 4u);
        out.area = -A;
    }
    out.tri = tri;
    return true;
}

void make_frag_consts(const DrawState& ds, const Prim& p, FragConsts& fc) {
    const float fA = static_cast<float>(p.area);
    for (int k = 0; k < 3; ++k) {
        const PrimVert& a = p.v[k == 2 ? 0 : k + 1];
        const PrimVert& b = p.v[k == 0 ? 2 : (k == 1 ? 0 : 1)];
        EdgeEq& e = fc.edge[k];
        e.dx = b.X - a.X;
        e.dy = b.Y - a.Y;
        e.ax = a.X;
        e.ay = a.Y;
        // Top-left rule in window coordinates (y up, CCW): a left edge runs downward (dy < 0), a top edge is
        // horizontal running toward −x (interior below it).
        const bool top_left = e.dy < 0 || (e.dy == 0 && e.dx < 0);
        e.bias = top_left ? 0 : -1;
        fc.zc[k] = p.v[k].z / fA;
        fc.q[k] = p.v[k].q;
        for (int j = 0; j < kAttrs; ++j) fc.a[k][j] = p.v[k].a[j];
        fc.wire_thr[k] = 0;
        if (ds.wireframe && ((p.edge_real >> k) & 1u)) {
            const double dx = e.dx, dy = e.dy;
            fc.wire_thr[k] = static_cast<std::int64_t>(std::ceil((ds.wire_half * 256.0) * std::sqrt((dx * dx) + (dy * dy))));
        }
    }
    fc.tri = p.tri;
}

}  // namespace facetex::raster_detail
