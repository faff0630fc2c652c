// The fast path's vertex stage, clipping, snapping and edge set-up (SPEC.md §5.1–5.5), private to the
// rasterizer: the tiled fast path (raster.cpp, raster_tile.cpp and the kernels) and the GL variant's exact mode
// (tools/gl), which does the vertex stage, clipping and set-up on the CPU with this code. Everything here decides
// bytes. The reference path (raster_ref.cpp) does NOT include this header: it is SPEC.md §5 written a second
// time from the text, so that a mistake here shows up as a difference between the two paths instead of being
// copied into both (SPEC.md §5.5, "Implementation paths"). The per-triangle and per-(triangle, tile) functions
// are inline here because the set-up and tile loops call them once per triangle or per corner from other
// translation units (raster_tile.cpp, raster_kernels.hpp); prepare_draw, once per draw, is in raster_setup.cpp.
// The sampler's inline core is raster_sampler.hpp, the kernels are declared in raster_kernels.hpp.
#pragma once

#include "facetex/raster.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace facetex::raster_detail {

using namespace raster_limits;

// Attribute slots carried through clipping and interpolated per fragment:
//   [0] u, [1] v            (OBJ texcoords; 0 when the corner has none)
//   [2..4] colour (Shade::color, linear 0..1) or normal (Shade::lambert)
constexpr int kAttrs = 5;

// A vertex in clip space with its attributes (clipping interpolates all 9 floats alike).
struct ClipVert {
    float c[4];        // x, y, z, w
    float a[kAttrs];
};

// A vertex after the viewport transform: snapped window position, window depth, 1/w, attributes.
struct PrimVert {
    std::int32_t X, Y;  // window coordinates × 256, round to nearest even
    float z;            // window depth, (z_ndc · 0.5) + 0.5
    float q;            // 1 / w_clip
    float a[kAttrs];
};

// A corner of a set-up prim: snapped window position, zc = z / float(A) (SPEC.md §5.6: the window depth over
// the doubled area, divided once at set-up instead of once per tile the prim touches) and q = 1 / w.
struct PrimCorner {
    std::int32_t X, Y;
    float zc, q;
};

// A triangle after set-up, as the tiles store it: counter-clockwise (A > 0), one 64-byte cache line (set-up
// writes every prim once and each tile it touches reads it again, so its size is the stage's memory traffic).
// Its corners' attributes are stored beside it (prim_attrs per corner, DrawState::prim_attrs), not in it; the
// doubled area itself is not needed after set-up (only zc used it).
// edge_real bit k: edge k is an edge of the mesh (not a clip-plane edge or a fan diagonal) — only the
// wireframe overlay uses it. Edge k is opposite vertex k: edge 0 = v1→v2, edge 1 = v2→v0, edge 2 = v0→v1.
struct Prim {
    PrimCorner v[3];
    std::uint16_t bx0, by0, bx1, by1;  // inclusive pixel bounding box (window coordinates), inside the scissor
    std::uint32_t tri;                 // mesh triangle index
    std::uint32_t edge_real;           // bits 0..2
};
static_assert(sizeof(Prim) == 64, "a prim is one cache line");
static_assert(kMaxTarget <= 65536, "bounding boxes inside the scissor fit uint16");

// Scissor rectangle in window pixels, [x0, x1) × [y0, y1).
struct Rect {
    int x0, y0, x1, y1;
};

// Per-draw constants derived from RenderParams.
struct DrawState {
    glm::mat4 mvp;
    float vp_half_w, vp_half_h, vp_ox, vp_oy;  // viewport transform (GL: x_w = x_ndc·(w/2) + (x + w/2))
    Rect scissor;
    Cull cull;
    DepthFunc depth_func;
    bool depth_write;
    Shade shade;
    const Texture* texture;  // null when not sampling (no texture, or mesh without texcoords)
    Sampler sampler;
    std::uint32_t flat;      // packed RGBA
    float lx, ly, lz;        // normalised light direction
    float ambient, diffuse;
    bool wireframe;
    std::uint32_t wire;      // packed RGBA
    double wire_half;        // wire_width / 2
    int fb_w, fb_h;
    // Attributes stored per prim corner: kAttrs for Shade::color and Shade::lambert, else 2 (u, v): the other
    // modes never read a2..a4, which corner_attrs sets to 0 for them and make_frag_consts restores as 0.
    int prim_attrs;
    int simd_level = 0;      // fast path only: 0 scalar, 1 SSE2, 2 AVX2 kernels (same bytes; FACETEX_SIMD caps it)
    // The GPU features of SPEC.md §5.11–5.13. `extended` = any of them affects this draw; such draws take the
    // scalar kernel rect_extended (raster_extended.cpp), never the SIMD ones.
    bool extended = false;
    MipFilter mip = MipFilter::none;         // none unless a texture is sampled
    std::vector<Texture> own_levels;         // make_mip_chain(*texture) when the caller gave no levels
    std::vector<const Texture*> levels;      // mip levels 0..q (level 0 = texture); empty without mipmapping
    std::int32_t lod_bias_f = 0, min_lod_f = 0, max_lod_f = 0;  // 1/256 level, rne
    bool srgb_texture = false, srgb_target = false;
    Blend blend = Blend::none;
    std::uint32_t flat_alpha = 255, wire_alpha = 255;  // alpha of the flat and wire colours (blending only)
};

// Stores packed R | G<<8 | B<<16 | A<<24 as the bytes R, G, B, A (one 32-bit store on little-endian hosts).
inline void store_rgba(std::uint8_t* o, std::uint32_t c) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    std::memcpy(o, &c, 4);
#else
    o[0] = static_cast<std::uint8_t>(c);
    o[1] = static_cast<std::uint8_t>(c >> 8);
    o[2] = static_cast<std::uint8_t>(c >> 16);
    o[3] = static_cast<std::uint8_t>(c >> 24);
#endif
}

// Rgba8 as the packed R | G<<8 | B<<16 | A<<24 of Texture texels and DrawState colours.
inline std::uint32_t pack(Rgba8 c) {
    return std::uint32_t(c.r) | (std::uint32_t(c.g) << 8) | (std::uint32_t(c.b) << 16) | (std::uint32_t(c.a) << 24);
}

// mat_mul_vec of SPEC.md §5.1, inline for the vertex loops (raster.hpp exports the same function).
inline glm::vec4 transform(const glm::mat4& m, const glm::vec3& p) {
    glm::vec4 r;
    for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * p.x) + (m[1][k] * p.y)) + (m[2][k] * p.z)) + (m[3][k] * 1.0f);
    return r;
}

// Validates the draw (validate_draw, raster_validate.hpp) and fills DrawState.
Status prepare_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb, DrawState& ds);

// Attributes of corner k of triangle t (SPEC.md §5.7): texcoords, colour or normal per shade mode; the face
// normal (cross product of the world-space edges) stands in when the corner has no normal.
inline void corner_attrs(const Mesh& mesh, const Triangle& t, int k, const DrawState& ds, float out[kAttrs]) {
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

// ---------------------------------------------------------------------------------------------------------
// Clip-space classification (SPEC.md §5.2). Each plane is a signed distance computed in binary32; a vertex
// is inside a plane when its distance is ≥ 0.
// ---------------------------------------------------------------------------------------------------------
enum : std::uint32_t {
    kNear = 1u << 0,   // z + w
    kFar = 1u << 1,    // w − z
    kGxPos = 1u << 2,  // G·w − x
    kGxNeg = 1u << 3,  // G·w + x
    kGyPos = 1u << 4,  // G·w − y
    kGyNeg = 1u << 5,  // G·w + y
    kXPos = 1u << 6,   // w − x   (view frustum, used only for trivial rejection)
    kXNeg = 1u << 7,   // w + x
    kYPos = 1u << 8,   // w − y
    kYNeg = 1u << 9,   // w + y
    kBad = 1u << 10,   // a coordinate is NaN or infinite
    kClipMask = kNear | kFar | kGxPos | kGxNeg | kGyPos | kGyNeg,
    kRejectMask = kNear | kFar | kXPos | kXNeg | kYPos | kYNeg,
};

inline float plane_distance(const float c[4], int plane) {
    const float gw = kGuardBandNdc * c[3];  // exact: power-of-two scaling
    switch (plane) {
        case 0: return c[2] + c[3];
        case 1: return c[3] - c[2];
        case 2: return gw - c[0];
        case 3: return gw + c[0];
        case 4: return gw - c[1];
        default: return gw + c[1];
    }
}

inline std::uint32_t outcode(const float c[4]) {
    if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]) && std::isfinite(c[3]))) return kBad;
    std::uint32_t o = 0;
    for (int p = 0; p < 6; ++p)
        if (!(plane_distance(c, p) >= 0.0f)) o |= 1u << p;
    if (!((c[3] - c[0]) >= 0.0f)) o |= kXPos;
    if (!((c[3] + c[0]) >= 0.0f)) o |= kXNeg;
    if (!((c[3] - c[1]) >= 0.0f)) o |= kYPos;
    if (!((c[3] + c[1]) >= 0.0f)) o |= kYNeg;
    // Inside every clip plane yet w ≤ 0 is only the point (0, 0, 0, 0): no position, dropped like NaN.
    if ((o & kClipMask) == 0 && !(c[3] > 0.0f)) return kBad;
    return o;
}

// Viewport transform and snapping of one clip-space vertex (SPEC.md §5.3–5.4). Contract: w > 0, finite.
inline void to_window(const DrawState& ds, const float c[4], const float* a, PrimVert& out) {
    const float xn = c[0] / c[3];
    const float yn = c[1] / c[3];
    const float zn = c[2] / c[3];
    const float xw = (xn * ds.vp_half_w) + ds.vp_ox;
    const float yw = (yn * ds.vp_half_h) + ds.vp_oy;
    const float lim = static_cast<float>(kMaxFixed);
    float xs = xw * static_cast<float>(kSubpixelScale);  // exact (power of two)
    float ys = yw * static_cast<float>(kSubpixelScale);
    xs = xs < -lim ? -lim : (xs > lim ? lim : xs);
    ys = ys < -lim ? -lim : (ys > lim ? lim : ys);
    out.X = static_cast<std::int32_t>(std::nearbyint(xs));  // default rounding mode: to nearest, ties even
    out.Y = static_cast<std::int32_t>(std::nearbyint(ys));
    out.z = (zn * 0.5f) + 0.5f;
    out.q = 1.0f / c[3];
    if (a) std::memcpy(out.a, a, sizeof out.a);
}

// Floor division by 256 of a value in [−2^31, 2^31) without shifting a negative number: bias by 2^31.
inline std::int32_t floor_div256(std::int64_t s) {
    return static_cast<std::int32_t>(((s + (std::int64_t(1) << 31)) >> 8) - (std::int64_t(1) << 23));
}

// Pixel-centre range covered by [lo, hi] in 1/256 px: centres 256·p + 128 with lo ≤ centre ≤ hi.
inline std::int32_t first_centre(std::int32_t lo) { return -floor_div256(std::int64_t(128) - lo); }  // ceil
inline std::int32_t last_centre(std::int32_t hi) { return floor_div256(std::int64_t(hi) - 128); }

// Edge setup + culling of one triangle (SPEC.md §5.5). Returns false when the triangle is dropped (zero area,
// culled, or no pixel centre of the scissor in its bounding box); *culled is set when culling dropped it.
// Otherwise fills out and attrs[0 .. 3·ds.prim_attrs): the first prim_attrs attributes of each of out's
// corners in out's (counter-clockwise) order — corner-major, room for 3·kAttrs floats.
inline bool setup_prim(const DrawState& ds, const PrimVert& v0, const PrimVert& v1, const PrimVert& v2,
                       std::uint32_t edge_real, std::uint32_t tri, Prim& out, float* attrs, bool* culled) {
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
    const std::int32_t bx0 = std::max<std::int32_t>(first_centre(minX), ds.scissor.x0);
    const std::int32_t bx1 = std::min<std::int32_t>(last_centre(maxX), ds.scissor.x1 - 1);
    const std::int32_t by0 = std::max<std::int32_t>(first_centre(minY), ds.scissor.y0);
    const std::int32_t by1 = std::min<std::int32_t>(last_centre(maxY), ds.scissor.y1 - 1);
    if (bx0 > bx1 || by0 > by1) return false;
    // Non-empty, so inside the scissor: 0 ≤ b < kMaxTarget.
    out.bx0 = static_cast<std::uint16_t>(bx0);
    out.bx1 = static_cast<std::uint16_t>(bx1);
    out.by0 = static_cast<std::uint16_t>(by0);
    out.by1 = static_cast<std::uint16_t>(by1);
    // Make it counter-clockwise when it is not: (v0, v2, v1). Edge 0 (v2→v1) is old edge 0 reversed; edge 1
    // (v1→v0) is old edge 2; edge 2 (v0→v2) is old edge 1.
    const PrimVert* const c[3] = {&v0, front ? &v1 : &v2, front ? &v2 : &v1};
    out.edge_real = front ? edge_real : (edge_real & 1u) | ((edge_real >> 1) & 2u) | ((edge_real << 1) & 4u);
    const float fA = static_cast<float>(front ? A : -A);  // float(A) of the counter-clockwise order, rne
    const int n = ds.prim_attrs;
    for (int k = 0; k < 3; ++k) {
        out.v[k] = PrimCorner{c[k]->X, c[k]->Y, c[k]->z / fA, c[k]->q};
        float* ak = attrs + k * n;
        ak[0] = c[k]->a[0];
        ak[1] = c[k]->a[1];
        if (n == kAttrs)
            for (int j = 2; j < kAttrs; ++j) ak[j] = c[k]->a[j];
    }
    out.tri = tri;
    return true;
}

// Homogeneous clipping of one triangle and fan triangulation (SPEC.md §5.2). Calls emit(prim, attrs) for every
// resulting triangle that survives setup, in fan order, attrs as setup_prim fills it. Returns the number of
// culled fan triangles.
template <class Emit>
int clip_and_emit(const DrawState& ds, const ClipVert in[3], std::uint32_t clip_planes, std::uint32_t tri,
                  Emit&& emit) {
    constexpr int kMaxPoly = 3 + 6;
    ClipVert buf[2][kMaxPoly + 1];
    bool real[2][kMaxPoly + 1];
    int n = 3;
    for (int k = 0; k < 3; ++k) {
        buf[0][k] = in[k];
        real[0][k] = true;  // polygon edge k runs from vertex k to vertex k+1
    }
    int cur = 0;
    for (int plane = 0; plane < 6 && n >= 3; ++plane) {
        if (!(clip_planes & (1u << plane))) continue;
        const int nxt = cur ^ 1;
        int m = 0;
        float d[kMaxPoly + 1];
        for (int k = 0; k < n; ++k) d[k] = plane_distance(buf[cur][k].c, plane);
        for (int k = 0; k < n; ++k) {
            const int k1 = k + 1 == n ? 0 : k + 1;
            const bool in0 = d[k] >= 0.0f, in1 = d[k1] >= 0.0f;
            if (in0) {
                buf[nxt][m] = buf[cur][k];
                real[nxt][m++] = real[cur][k];
            }
            if (in0 != in1) {
                // Always interpolate from the inside vertex I toward the outside vertex O: the same edge met
                // from either neighbouring triangle gives the same bits.
                const ClipVert& I = in0 ? buf[cur][k] : buf[cur][k1];
                const ClipVert& O = in0 ? buf[cur][k1] : buf[cur][k];
                const float di = in0 ? d[k] : d[k1];
                const float dout = in0 ? d[k1] : d[k];
                const float t = di / (di - dout);
                ClipVert& r = buf[nxt][m];
                for (int j = 0; j < 4; ++j) r.c[j] = I.c[j] + (t * (O.c[j] - I.c[j]));
                for (int j = 0; j < kAttrs; ++j) r.a[j] = I.a[j] + (t * (O.a[j] - I.a[j]));
                // Leaving: the edge from here runs along the plane. Entering: it continues the original edge.
                real[nxt][m++] = in0 ? false : real[cur][k];
            }
        }
        n = m;
        cur = nxt;
    }
    if (n < 3) return 0;
    PrimVert pv[kMaxPoly + 1];
    for (int k = 0; k < n; ++k) {
        const float* c = buf[cur][k].c;
        if (!(c[3] > 0.0f) || !std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2])) return 0;
        to_window(ds, c, buf[cur][k].a, pv[k]);
    }
    int culled_count = 0;
    for (int k = 1; k + 1 < n; ++k) {
        std::uint32_t er = 0;
        if (k == 1 && real[cur][0]) er |= 4u;             // v0→v1 is fan-triangle edge 2
        if (real[cur][k]) er |= 1u;                       // v1→v2 is edge 0
        if (k + 2 == n && real[cur][n - 1]) er |= 2u;     // v2→v0 is edge 1
        Prim prim;
        float attrs[3 * kAttrs];
        bool culled = false;
        if (setup_prim(ds, pv[0], pv[k], pv[k + 1], er, tri, prim, attrs, &culled)) emit(prim, attrs);
        if (culled) ++culled_count;
    }
    return culled_count;
}

// ---------------------------------------------------------------------------------------------------------
// Per-triangle constants for fragment shading (SPEC.md §5.6–5.7) and the fragment itself.
// ---------------------------------------------------------------------------------------------------------
struct EdgeEq {
    std::int32_t dx, dy;   // b − a
    std::int32_t ax, ay;   // start vertex a
    std::int64_t bias;     // 0 for a top-left edge, −1 otherwise: covered when E + bias ≥ 0
};

struct FragConsts {
    EdgeEq edge[3];
    float zc[3];          // z_k / float(A)
    float q[3];
    float a[3][kAttrs];
    std::int64_t wire_thr[3];  // wire when e_k < thr_k on a real edge (thr = 0 when not real or no wireframe)
    std::uint32_t tri;
    // ∂W_k/∂x = (float(−dy_k)·256)·q_k and ∂W_k/∂y = (float(dx_k)·256)·q_k (SPEC.md §5.11), for the LOD;
    // set only when ds.mip != none.
    float gx[3], gy[3];
};

// The fragment constants of prim p (SPEC.md §5.5–5.7) whose corner attributes setup_prim wrote to attrs
// (3·ds.prim_attrs floats); the attributes past prim_attrs are 0, as corner_attrs gives them in those modes.
inline void make_frag_consts(const DrawState& ds, const Prim& p, const float* attrs, FragConsts& fc) {
    const int n = ds.prim_attrs;  // 2 or kAttrs
    for (int k = 0; k < 3; ++k) {
        const PrimCorner& a = p.v[k == 2 ? 0 : k + 1];
        const PrimCorner& b = p.v[k == 0 ? 2 : (k == 1 ? 0 : 1)];
        EdgeEq& e = fc.edge[k];
        e.dx = b.X - a.X;
        e.dy = b.Y - a.Y;
        e.ax = a.X;
        e.ay = a.Y;
        // Top-left rule in window coordinates (y up, CCW): a left edge runs downward (dy < 0), a top edge is
        // horizontal running toward −x (interior below it).
        const bool top_left = e.dy < 0 || (e.dy == 0 && e.dx < 0);
        e.bias = top_left ? 0 : -1;
        fc.zc[k] = p.v[k].zc;
        fc.q[k] = p.v[k].q;
        const float* ak = attrs + k * n;
        fc.a[k][0] = ak[0];
        fc.a[k][1] = ak[1];
        for (int j = 2; j < kAttrs; ++j) fc.a[k][j] = n == kAttrs ? ak[j] : 0.0f;
        fc.wire_thr[k] = 0;
        if (ds.wireframe && ((p.edge_real >> k) & 1u)) {
            const double dx = e.dx, dy = e.dy;
            fc.wire_thr[k] = static_cast<std::int64_t>(std::ceil((ds.wire_half * 256.0) * std::sqrt((dx * dx) + (dy * dy))));
        }
    }
    fc.tri = p.tri;
    if (ds.mip != MipFilter::none)
        for (int k = 0; k < 3; ++k) {
            fc.gx[k] = (static_cast<float>(-fc.edge[k].dy) * 256.0f) * fc.q[k];
            fc.gy[k] = (static_cast<float>(fc.edge[k].dx) * 256.0f) * fc.q[k];
        }
}

// E_k at pixel-centre (px, py) (window pixels), exact.
inline std::int64_t edge_at(const EdgeEq& e, std::int32_t px, std::int32_t py) {
    const std::int64_t cx = std::int64_t(px) * kSubpixelScale + kSubpixelScale / 2;
    const std::int64_t cy = std::int64_t(py) * kSubpixelScale + kSubpixelScale / 2;
    return std::int64_t(e.dx) * (cy - e.ay) - std::int64_t(e.dy) * (cx - e.ax);
}

}  // namespace facetex::raster_detail
