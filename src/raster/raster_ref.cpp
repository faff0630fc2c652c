// The reference rasterizer: SPEC.md §5 written out a second time, from the text, as plainly as it can be.
//
// It shares no vertex, clipping, set-up, coverage, depth, interpolation, sampling or shading code with the fast
// path (raster.cpp and the raster_setup / raster_tile / raster_sampler / kernel files; this file includes none of
// their private headers): a mistake in either path
// shows up as a difference between the two, which the determinism tests and every golden test check, instead
// of being copied into both. The only code the two paths share is the input validation (raster_validate.hpp),
// which decides whether a draw happens, never a byte of it, and the public Framebuffer and Texture types.
//
// The chain, one small function per SPEC paragraph, each called for one triangle at a time in submission
// order, with no binning, no tiles, no incremental edge stepping, no SIMD and one thread:
//   ref_constants       §5.1 mvp, §5.3 viewport and scissor, §5.7 light and which base colour is sampled
//   ref_vertex          §5.1 clip coordinates and §5.7 corner attributes of one triangle corner
//   ref_clip            §5.2 rejection, Sutherland–Hodgman against the planes some corner is outside of
//   ref_window          §5.3 viewport transform, §5.4 snapping
//   ref_setup           §5.5 area, culling, counter-clockwise order, edges, top-left rule, bounding box
//   ref_draw_triangle   §5.5 every pixel of the bounding box: edge functions from scratch, coverage
//   ref_fragment        §5.6 depth test, §5.7 interpolation and shading, §5.9 the write
//   ref_sample          §5.8 the sampler (wrap, nearest, bilinear with 8-bit weights)
//   ref_export          §5.9 the attribute export
// Integer values are exact (int64 where products are formed); every binary32 or binary64 expression is
// written in the operation order SPEC.md §5 states (the build has no FMA contraction and no fast-math).
#include "facetex/raster.hpp"

#include "raster_validate.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace facetex {

namespace {

constexpr int kRefAttrs = 5;  // u, v, then colour (Shade::color) or normal (Shade::lambert), else 0

// ---------------------------------------------------------------------------------------------------------
// Integer helpers
// ---------------------------------------------------------------------------------------------------------

// floor(a / b) for b > 0, exact (C++ division truncates toward zero; step down when a negative quotient
// had a remainder).
std::int64_t ref_floor_div(std::int64_t a, std::int64_t b) {
    std::int64_t q = a / b;
    if (a % b != 0 && a < 0) q -= 1;
    return q;
}

// ceil(a / b) for b > 0, exact.
std::int64_t ref_ceil_div(std::int64_t a, std::int64_t b) { return -ref_floor_div(-a, b); }

// ---------------------------------------------------------------------------------------------------------
// §5.1, §5.3, §5.7: per-draw constants
// ---------------------------------------------------------------------------------------------------------
struct RefConstants {
    float mvp[4][4];                 // column-major: mvp[col][row]
    float half_w, half_h, ox, oy;    // viewport transform: xw = (xn·half_w) + ox
    int sc_x0, sc_y0, sc_x1, sc_y1;  // scissor = viewport ∩ framebuffer, [x0, x1) × [y0, y1), window pixels
    int fb_w, fb_h;
    const Texture* texture;          // the texture sampled for the base colour, or null: the flat colour
    float light[3];                  // normalised direction toward the light, or (0, 0, 0)
    // §5.11–5.13
    std::vector<Texture> own_levels;     // this path's own mip chain when the caller gave none
    std::vector<const Texture*> levels;  // levels 0..q when mipmapping, else empty
    std::int64_t bias, min_lod, max_lod; // 1/256 level
    bool p16;                            // working precision 16-bit linear (an sRGB texture or target)
};

// §5.11: level d + 1 of level d, a 2×2 box of texels (min(2i + a, W − 1), min(2j + b, H − 1)), per channel
// (sum + 2) / 4 rounded down; sizes max(1, W / 2) × max(1, H / 2).
Texture ref_mip_level(const Texture& t) {
    Texture d;
    d.width = t.width == 1 ? 1 : t.width / 2;
    d.height = t.height == 1 ? 1 : t.height / 2;
    for (int j = 0; j < d.height; ++j)
        for (int i = 0; i < d.width; ++i) {
            std::uint32_t packed = 0;
            for (int ch = 0; ch < 4; ++ch) {
                std::uint32_t sum = 0;
                for (int b = 0; b < 2; ++b)
                    for (int a = 0; a < 2; ++a) {
                        const int x = 2 * i + a < t.width - 1 ? 2 * i + a : t.width - 1;
                        const int y = 2 * j + b < t.height - 1 ? 2 * j + b : t.height - 1;
                        sum += (t.texels[std::size_t(y) * std::size_t(t.width) + std::size_t(x)] >> (8 * ch)) & 255u;
                    }
                packed |= ((sum + 2) / 4) << (8 * ch);
            }
            d.texels.push_back(packed);
        }
    return d;
}

// Contract: validate_draw succeeded. mvp = proj·view with the sum order of §5.1; viewport defaults to the
// whole framebuffer; the texture is sampled only for unlit and lambert shading of a mesh with texcoords;
// the light is divided by its length once (zero when that length is 0 or not finite).
void ref_constants(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb, RefConstants& k) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            k.mvp[c][r] = (((p.proj[0][r] * p.view[c][0]) + (p.proj[1][r] * p.view[c][1])) +
                           (p.proj[2][r] * p.view[c][2])) +
                          (p.proj[3][r] * p.view[c][3]);
    k.fb_w = fb.width();
    k.fb_h = fb.height();
    int vx = p.viewport.x, vy = p.viewport.y, vw = p.viewport.width, vh = p.viewport.height;
    if (vw == 0 && vh == 0) {
        vx = 0;
        vy = 0;
        vw = k.fb_w;
        vh = k.fb_h;
    }
    k.half_w = float(vw) * 0.5f;
    k.half_h = float(vh) * 0.5f;
    k.ox = float(vx) + k.half_w;
    k.oy = float(vy) + k.half_h;
    k.sc_x0 = vx;
    k.sc_y0 = vy;
    k.sc_x1 = vx + vw < k.fb_w ? vx + vw : k.fb_w;
    k.sc_y1 = vy + vh < k.fb_h ? vy + vh : k.fb_h;
    const bool samples = p.shade == Shade::unlit || p.shade == Shade::lambert;
    k.texture = p.texture != nullptr && !mesh.texcoords.empty() && samples ? p.texture : nullptr;
    const glm::vec3 l = p.light_dir;
    const float len = std::sqrt(((l.x * l.x) + (l.y * l.y)) + (l.z * l.z));
    const bool usable = len > 0.0f && std::isfinite(len);
    k.light[0] = usable ? l.x / len : 0.0f;
    k.light[1] = usable ? l.y / len : 0.0f;
    k.light[2] = usable ? l.z / len : 0.0f;
    k.bias = std::int64_t(std::nearbyint(p.sampler.lod_bias * 256.0f));
    k.min_lod = std::int64_t(std::nearbyint(p.sampler.min_lod * 256.0f));
    k.max_lod = std::int64_t(std::nearbyint(p.sampler.max_lod * 256.0f));
    k.p16 = (p.srgb_texture && k.texture != nullptr) || p.srgb_target;
    if (k.texture != nullptr && p.sampler.mip != MipFilter::none) {
        if (p.mip_levels == nullptr) {
            for (const Texture* t = k.texture; t->width > 1 || t->height > 1; t = &k.own_levels.back())
                k.own_levels.push_back(ref_mip_level(*t));
        }
        const std::vector<Texture>& lv = p.mip_levels != nullptr ? *p.mip_levels : k.own_levels;
        k.levels.push_back(k.texture);
        for (const Texture& t : lv) k.levels.push_back(&t);
    }
}

// ---------------------------------------------------------------------------------------------------------
// §5.1, §5.7: one triangle corner
// ---------------------------------------------------------------------------------------------------------
struct RefVertex {
    float x, y, z, w;    // clip coordinates
    float a[kRefAttrs];  // attributes, interpolated by the clipper like the coordinates
};

// Corner k of triangle t: clip = mvp·(p, 1) with the sum order of §5.1; attributes (u, v) or (0, 0), then
// the vertex colour (white without colours) for Shade::color, the normal for Shade::lambert (the face
// normal (p1 − p0) × (p2 − p0) when the corner has none), zeros otherwise.
RefVertex ref_vertex(const RefConstants& k, const Mesh& mesh, const Triangle& t, int corner, Shade shade) {
    const glm::vec3 p = mesh.positions[t.p[corner]];
    float c[4];
    for (int r = 0; r < 4; ++r)
        c[r] = (((k.mvp[0][r] * p.x) + (k.mvp[1][r] * p.y)) + (k.mvp[2][r] * p.z)) + (k.mvp[3][r] * 1.0f);
    RefVertex v{c[0], c[1], c[2], c[3], {0.0f, 0.0f, 0.0f, 0.0f, 0.0f}};
    if (t.t[corner] != kNoIndex) {
        v.a[0] = mesh.texcoords[t.t[corner]].x;
        v.a[1] = mesh.texcoords[t.t[corner]].y;
    }
    if (shade == Shade::color) {
        const glm::vec3 col = mesh.colors.empty() ? glm::vec3(1.0f, 1.0f, 1.0f) : mesh.colors[t.p[corner]];
        v.a[2] = col.x;
        v.a[3] = col.y;
        v.a[4] = col.z;
    } else if (shade == Shade::lambert) {
        glm::vec3 n;
        if (t.n[corner] != kNoIndex) {
            n = mesh.normals[t.n[corner]];
        } else {
            const glm::vec3 p0 = mesh.positions[t.p[0]], p1 = mesh.positions[t.p[1]], p2 = mesh.positions[t.p[2]];
            const float ax = p1.x - p0.x, ay = p1.y - p0.y, az = p1.z - p0.z;
            const float bx = p2.x - p0.x, by = p2.y - p0.y, bz = p2.z - p0.z;
            n = glm::vec3((ay * bz) - (az * by), (az * bx) - (ax * bz), (ax * by) - (ay * bx));
        }
        v.a[2] = n.x;
        v.a[3] = n.y;
        v.a[4] = n.z;
    }
    return v;
}

// ---------------------------------------------------------------------------------------------------------
// §5.2: clipping
// ---------------------------------------------------------------------------------------------------------

// Signed distance of v to clip plane `plane` (0 near, 1 far, 2 +x guard, 3 −x guard, 4 +y guard, 5 −y
// guard), binary32, G·w with G = 32 (exact: a power of two). Inside: distance ≥ 0.
float ref_clip_distance(const RefVertex& v, int plane) {
    const float gw = 32.0f * v.w;
    if (plane == 0) return v.z + v.w;
    if (plane == 1) return v.w - v.z;
    if (plane == 2) return gw - v.x;
    if (plane == 3) return gw + v.x;
    if (plane == 4) return gw - v.y;
    return gw + v.y;
}

// Signed distance to the rejection planes (0 near, 1 far, 2..5 the view frustum w − x, w + x, w − y,
// w + y): a triangle with all three corners outside one of them is not drawn.
float ref_reject_distance(const RefVertex& v, int plane) {
    if (plane == 0) return v.z + v.w;
    if (plane == 1) return v.w - v.z;
    if (plane == 2) return v.w - v.x;
    if (plane == 3) return v.w + v.x;
    if (plane == 4) return v.w - v.y;
    return v.w + v.y;
}

bool ref_finite(const RefVertex& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

// A convex polygon from the clipper: vertices in order, and for each edge from vertex i to vertex i + 1
// (cyclic) whether it lies on an edge of the mesh triangle (the wireframe draws only those). Each plane adds
// at most one vertex to a convex polygon (at most 3 + 6 in all); vectors, so that no bound is assumed.
struct RefPolygon {
    std::vector<RefVertex> v;
    std::vector<bool> mesh_edge;
    int n() const { return int(v.size()); }
    void add(const RefVertex& x, bool on_mesh_edge) {
        v.push_back(x);
        mesh_edge.push_back(on_mesh_edge);
    }
};

// The point on segment I→O where the plane distance is 0, computed from the inside vertex I toward the
// outside vertex O (di ≥ 0 > do): t = di / (di − do), c = I.c + (t·(O.c − I.c)) for every coordinate and
// attribute.
RefVertex ref_intersect(const RefVertex& I, const RefVertex& O, float di, float dout) {
    const float t = di / (di - dout);
    RefVertex r;
    r.x = I.x + (t * (O.x - I.x));
    r.y = I.y + (t * (O.y - I.y));
    r.z = I.z + (t * (O.z - I.z));
    r.w = I.w + (t * (O.w - I.w));
    for (int j = 0; j < kRefAttrs; ++j) r.a[j] = I.a[j] + (t * (O.a[j] - I.a[j]));
    return r;
}

// Clips polygon `in` against one plane (Sutherland–Hodgman): for each edge i → i + 1, keep i when inside;
// when exactly one end is inside, add the intersection. An edge starting at a kept vertex or at an entering
// intersection continues the original edge i; the edge starting at a leaving intersection runs along the
// plane (not a mesh edge).
RefPolygon ref_clip_plane(const RefPolygon& in, int plane) {
    RefPolygon out;
    const int n = in.n();
    for (int i = 0; i < n; ++i) {
        const int i1 = (i + 1) % n;
        const float d0 = ref_clip_distance(in.v[i], plane), d1 = ref_clip_distance(in.v[i1], plane);
        const bool in0 = d0 >= 0.0f, in1 = d1 >= 0.0f;
        if (in0) out.add(in.v[i], in.mesh_edge[i]);
        if (in0 && !in1) out.add(ref_intersect(in.v[i], in.v[i1], d0, d1), false);  // leaving: along the plane
        if (!in0 && in1) out.add(ref_intersect(in.v[i1], in.v[i], d1, d0), in.mesh_edge[i]);  // entering: on edge i
    }
    return out;
}

// §5.2 for one triangle: returns the polygon to fan (n = 0: nothing drawn) and sets *clipped when the
// clipper ran. Dropped: a corner with a NaN or infinite coordinate; a corner inside all six clip planes with
// w ≤ 0; all three corners outside one rejection plane; after clipping, fewer than 3 vertices, or a vertex
// with w not > 0 or a non-finite x, y or z.
RefPolygon ref_clip(const RefVertex corner[3], bool* clipped) {
    *clipped = false;
    RefPolygon none;
    int outside_some = 0;  // bit p: some corner is outside clip plane p
    for (int c = 0; c < 3; ++c) {
        if (!ref_finite(corner[c])) return none;
        int out = 0;
        for (int p = 0; p < 6; ++p)
            if (!(ref_clip_distance(corner[c], p) >= 0.0f)) out |= 1 << p;
        if (out == 0 && !(corner[c].w > 0.0f)) return none;  // only (0, 0, 0, 0): no position
        outside_some |= out;
    }
    for (int p = 0; p < 6; ++p) {
        bool all_out = true;
        for (int c = 0; c < 3; ++c) all_out = all_out && !(ref_reject_distance(corner[c], p) >= 0.0f);
        if (all_out) return none;
    }
    RefPolygon poly;
    for (int c = 0; c < 3; ++c) poly.add(corner[c], true);
    if (outside_some == 0) return poly;
    *clipped = true;
    for (int p = 0; p < 6; ++p)
        if (outside_some & (1 << p)) poly = ref_clip_plane(poly, p);
    if (poly.n() < 3) return none;
    for (const RefVertex& v : poly.v) {
        if (!(v.w > 0.0f) || !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return none;
    }
    return poly;
}

// ---------------------------------------------------------------------------------------------------------
// §5.3, §5.4: window coordinates and snapping
// ---------------------------------------------------------------------------------------------------------
struct RefWindow {
    std::int64_t X, Y;   // window x, y in 1/256 px (8 sub-pixel bits), |X|, |Y| ≤ 2^28
    float fx, fy;        // the window x, y before snapping (the primitive log, AttributeExport)
    float z;             // window depth
    float q;             // 1 / w
    float a[kRefAttrs];
};

// Round to nearest, ties to even, of a binary32 value clamped to [−2^28, 2^28] (std::nearbyint in the
// default rounding mode; the ·256 before it is exact).
std::int64_t ref_snap(float window) {
    float s = window * 256.0f;
    const float lim = 268435456.0f;  // 2^28
    if (s < -lim) s = -lim;
    if (s > lim) s = lim;
    return static_cast<std::int64_t>(std::nearbyint(s));
}

// Contract: v.w > 0 and finite x, y, z (ref_clip's output).
RefWindow ref_window(const RefConstants& k, const RefVertex& v) {
    const float xn = v.x / v.w, yn = v.y / v.w, zn = v.z / v.w;
    RefWindow r;
    r.fx = (xn * k.half_w) + k.ox;
    r.fy = (yn * k.half_h) + k.oy;
    r.X = ref_snap(r.fx);
    r.Y = ref_snap(r.fy);
    r.z = (zn * 0.5f) + 0.5f;
    r.q = 1.0f / v.w;
    for (int j = 0; j < kRefAttrs; ++j) r.a[j] = v.a[j];
    return r;
}

// ---------------------------------------------------------------------------------------------------------
// §5.5: triangle set-up
// ---------------------------------------------------------------------------------------------------------
struct RefEdge {
    std::int64_t ax, ay, dx, dy;  // start vertex a and b − a, 1/256 px
    bool top_left;                // e = 0 counts as covered
    std::int64_t wire_thr;        // wireframe: covered pixels with e < wire_thr get the wire colour (0: never)
};

struct RefTriangle {
    RefWindow v[3];               // counter-clockwise
    RefEdge edge[3];              // edge k is opposite vertex k: v1→v2, v2→v0, v0→v1
    std::int64_t area;            // doubled area, 1/65536 px², > 0
    int px0, py0, px1, py1;       // inclusive candidate pixels, inside the scissor
    std::uint32_t tri;            // mesh triangle index
};

// Set-up of fan triangle (c0, c1, c2); mesh_edge[i][j]: the side between corners i and j is a mesh edge.
// Returns false when the triangle is dropped: A = 0, culled (*culled set), or no pixel centre of the
// scissor in its bounding box. A clockwise triangle is reordered to (c0, c2, c1).
bool ref_setup(const RefConstants& k, const RenderParams& p, const RefWindow c[3], const bool mesh_edge[3][3],
               std::uint32_t tri, RefTriangle& out, bool* culled) {
    *culled = false;
    const std::int64_t A = (c[1].X - c[0].X) * (c[2].Y - c[0].Y) - (c[2].X - c[0].X) * (c[1].Y - c[0].Y);
    if (A == 0) return false;
    const bool front = A > 0;
    if ((p.cull == Cull::back && !front) || (p.cull == Cull::front && front)) {
        *culled = true;
        return false;
    }
    const int order[3] = {0, front ? 1 : 2, front ? 2 : 1};  // slot → corner
    std::int64_t minX = c[0].X, maxX = c[0].X, minY = c[0].Y, maxY = c[0].Y;
    for (int i = 1; i < 3; ++i) {
        minX = c[i].X < minX ? c[i].X : minX;
        maxX = c[i].X > maxX ? c[i].X : maxX;
        minY = c[i].Y < minY ? c[i].Y : minY;
        maxY = c[i].Y > maxY ? c[i].Y : maxY;
    }
    // Pixel centres 256·px + 128 inside [minX, maxX]: px from ceil((minX − 128)/256) to floor((maxX − 128)/256).
    std::int64_t px0 = ref_ceil_div(minX - 128, 256), px1 = ref_floor_div(maxX - 128, 256);
    std::int64_t py0 = ref_ceil_div(minY - 128, 256), py1 = ref_floor_div(maxY - 128, 256);
    px0 = px0 > k.sc_x0 ? px0 : k.sc_x0;
    py0 = py0 > k.sc_y0 ? py0 : k.sc_y0;
    px1 = px1 < k.sc_x1 - 1 ? px1 : k.sc_x1 - 1;
    py1 = py1 < k.sc_y1 - 1 ? py1 : k.sc_y1 - 1;
    if (px0 > px1 || py0 > py1) return false;
    out.px0 = int(px0);
    out.py0 = int(py0);
    out.px1 = int(px1);
    out.py1 = int(py1);
    for (int s = 0; s < 3; ++s) out.v[s] = c[order[s]];
    out.area = front ? A : -A;
    out.tri = tri;
    for (int e = 0; e < 3; ++e) {
        const int a = (e + 1) % 3, b = (e + 2) % 3;  // slots
        RefEdge& E = out.edge[e];
        E.ax = out.v[a].X;
        E.ay = out.v[a].Y;
        E.dx = out.v[b].X - out.v[a].X;
        E.dy = out.v[b].Y - out.v[a].Y;
        // Window y points up and the triangle is counter-clockwise: the interior is to the left of a→b.
        // A left edge runs downward (dy < 0); a top edge is horizontal and runs toward −x (dy = 0, dx < 0).
        E.top_left = E.dy < 0 || (E.dy == 0 && E.dx < 0);
        E.wire_thr = 0;
        if (p.wireframe && mesh_edge[order[a]][order[b]]) {
            const double half = double(p.wire_width) * 0.5;
            const double dx = double(E.dx), dy = double(E.dy);
            E.wire_thr = static_cast<std::int64_t>(std::ceil((half * 256.0) * std::sqrt((dx * dx) + (dy * dy))));
        }
    }
    return true;
}

// e = dx·(cy − ay) − dy·(cx − ax) at the centre (256·px + 128, 256·py + 128) of window pixel (px, py):
// positive on the interior side; |e| < 2^60, exact in int64.
std::int64_t ref_edge_value(const RefEdge& E, int px, int py) {
    const std::int64_t cx = 256 * std::int64_t(px) + 128, cy = 256 * std::int64_t(py) + 128;
    return E.dx * (cy - E.ay) - E.dy * (cx - E.ax);
}

// ---------------------------------------------------------------------------------------------------------
// §5.8: the sampler
// ---------------------------------------------------------------------------------------------------------

// Texel index i wrapped into [0, n).
int ref_wrap(std::int64_t i, int n, Wrap w) {
    if (w == Wrap::clamp) return int(i < 0 ? 0 : (i > n - 1 ? n - 1 : i));
    if (w == Wrap::repeat) return int(i - std::int64_t(n) * ref_floor_div(i, n));
    const std::int64_t m = i - 2 * std::int64_t(n) * ref_floor_div(i, 2 * std::int64_t(n));  // mirror
    return int(m < n ? m : 2 * std::int64_t(n) - 1 - m);
}

// Texel coordinate × 256 from OBJ coordinate c over `size` texels: R(c·float(size·256)) − 128 with R = floor
// (nearest) or round to nearest even (bilinear), after clamping to [−2^30, 2^30] (NaN → −2^30).
std::int64_t ref_texel_fixed(float c, int size, Filter f) {
    float s = c * float(size * 256);
    const float lim = 1073741824.0f;  // 2^30
    if (std::isnan(s) || s < -lim) s = -lim;
    if (s > lim) s = lim;
    const float r = f == Filter::nearest ? std::floor(s) : std::nearbyint(s);
    return static_cast<std::int64_t>(r) - 128;
}

// Channel ch (0 R, 1 G, 2 B, 3 A) of the texel in column i, row j counted from the bottom (row H − 1 − j of
// the array, whose row 0 is the top).
int ref_texel(const Texture& tex, int i, int j, int ch) {
    const std::size_t row = std::size_t(tex.height - 1 - j);
    return int((tex.texels[row * std::size_t(tex.width) + std::size_t(i)] >> (8 * ch)) & 255u);
}

// §5.12: the working value of a stored texel channel: 8-bit as stored; in 16-bit precision the sRGB decode
// table for R, G, B of an sRGB texture, else the byte times 257.
int ref_texel_value(const Texture& tex, int i, int j, int ch, bool p16, bool srgb) {
    const int c = ref_texel(tex, i, j, ch);
    if (!p16) return c;
    if (srgb && ch < 3) return int(srgb_decode16_table()[c]);
    return c * 257;
}

// R, G, B, A of one texture level at OBJ coordinates (u, v) (§5.8), in the working precision.
void ref_sample(const Texture& tex, const Sampler& smp, float u, float v, bool p16, bool srgb, int out[4]) {
    const std::int64_t S = ref_texel_fixed(u, tex.width, smp.filter);
    const std::int64_t T = ref_texel_fixed(v, tex.height, smp.filter);
    if (smp.filter == Filter::nearest) {
        const int i = ref_wrap(ref_floor_div(S + 128, 256), tex.width, smp.wrap);
        const int j = ref_wrap(ref_floor_div(T + 128, 256), tex.height, smp.wrap);
        for (int ch = 0; ch < 4; ++ch) out[ch] = ref_texel_value(tex, i, j, ch, p16, srgb);
        return;
    }
    const std::int64_t x0 = ref_floor_div(S, 256), y0 = ref_floor_div(T, 256);
    const int fx = int(S - 256 * x0), fy = int(T - 256 * y0);  // 0..255
    const int i0 = ref_wrap(x0, tex.width, smp.wrap), i1 = ref_wrap(x0 + 1, tex.width, smp.wrap);
    const int j0 = ref_wrap(y0, tex.height, smp.wrap), j1 = ref_wrap(y0 + 1, tex.height, smp.wrap);
    for (int ch = 0; ch < 4; ++ch) {
        const int c00 = ref_texel_value(tex, i0, j0, ch, p16, srgb), c10 = ref_texel_value(tex, i1, j0, ch, p16, srgb);
        const int c01 = ref_texel_value(tex, i0, j1, ch, p16, srgb), c11 = ref_texel_value(tex, i1, j1, ch, p16, srgb);
        // 8-bit weights, rounded after each direction (llvmpipe's 8-bit path): x first, then y.
        const int top = (c00 * (256 - fx) + c10 * fx + 128) >> 8;
        const int bottom = (c01 * (256 - fx) + c11 * fx + 128) >> 8;
        out[ch] = (top * (256 - fy) + bottom * fy + 128) >> 8;
    }
}

// §5.11: floor(128·log2 x) of a binary32 x > 0 written from the definition: x = M·2^(e − 23) with
// 2^23 ≤ M < 2^24 (frexp gives x = m·2^E, m in [0.5, 1): e = E − 1, M = m·2^24 exactly), then the number of
// thresholds t[1..127] at or below M. 0 or NaN → −32768, +inf → 16384.
std::int64_t ref_log2_128(float x) {
    if (std::isnan(x) || x <= 0.0f) return -32768;
    if (std::isinf(x)) return 16384;
    int E = 0;
    const double m = std::frexp(double(x), &E);
    const std::int64_t M = std::int64_t(std::ldexp(m, 24));
    std::int64_t k = 0;
    for (int i = 1; i < 128; ++i)
        if (M >= std::int64_t(lod_log2_thresholds()[i])) k = i;
    return 128 * std::int64_t(E - 1) + k;
}

// §5.11: the texture colour at (u, v) of the triangle's fragment with level-of-detail selection. l: the
// perspective weights' reciprocal sum r = 1 / ((w0 + w1) + w2) of the fragment.
void ref_sample_lod(const RefConstants& k, const RenderParams& p, const RefTriangle& t, float r, float u, float v,
                    int out[4]) {
    const bool srgb = p.srgb_texture;
    if (k.levels.empty()) {
        ref_sample(*k.texture, p.sampler, u, v, k.p16, srgb, out);
        return;
    }
    // Exact derivatives of u, v per window pixel: ∂W_k/∂x = (float(−dy_k)·256)·q_k, ∂W_k/∂y =
    // (float(dx_k)·256)·q_k, ∂u/∂x = (((∂W_0·(u_0 − u)) + (∂W_1·(u_1 − u))) + (∂W_2·(u_2 − u)))·r.
    float gx[3], gy[3];
    for (int e = 0; e < 3; ++e) {
        gx[e] = (float(-t.edge[e].dy) * 256.0f) * t.v[e].q;
        gy[e] = (float(t.edge[e].dx) * 256.0f) * t.v[e].q;
    }
    auto deriv = [&](const float g[3], int j, float a) {
        return (((g[0] * (t.v[0].a[j] - a)) + (g[1] * (t.v[1].a[j] - a))) + (g[2] * (t.v[2].a[j] - a))) * r;
    };
    const float W = float(k.texture->width), H = float(k.texture->height);
    const float sx = deriv(gx, 0, u) * W, tx = deriv(gx, 1, v) * H;
    const float sy = deriv(gy, 0, u) * W, ty = deriv(gy, 1, v) * H;
    const float rho_x2 = (sx * sx) + (tx * tx), rho_y2 = (sy * sy) + (ty * ty);
    const float rho2 = rho_x2 > rho_y2 ? rho_x2 : rho_y2;
    std::int64_t lam = ref_log2_128(rho2) + k.bias;
    lam = lam < k.min_lod ? k.min_lod : lam;
    lam = lam > k.max_lod ? k.max_lod : lam;
    const std::int64_t q = std::int64_t(k.levels.size()) - 1;
    if (lam <= 0) {  // magnified: level 0
        ref_sample(*k.levels[0], p.sampler, u, v, k.p16, srgb, out);
        return;
    }
    if (p.sampler.mip == MipFilter::nearest) {  // GL: d = ceil(λ + 1/2) − 1 for λ > 1/2, else 0
        std::int64_t d = ref_ceil_div(lam + 128, 256) - 1;
        d = d > q ? q : d;
        ref_sample(*k.levels[std::size_t(d)], p.sampler, u, v, k.p16, srgb, out);
        return;
    }
    const std::int64_t d1 = ref_floor_div(lam, 256);
    if (d1 >= q) {
        ref_sample(*k.levels[std::size_t(q)], p.sampler, u, v, k.p16, srgb, out);
        return;
    }
    const int f = int(lam - 256 * d1);
    int a[4], b[4];
    ref_sample(*k.levels[std::size_t(d1)], p.sampler, u, v, k.p16, srgb, a);
    ref_sample(*k.levels[std::size_t(d1 + 1)], p.sampler, u, v, k.p16, srgb, b);
    for (int ch = 0; ch < 4; ++ch) out[ch] = (a[ch] * (256 - f) + b[ch] * f + 128) >> 8;
}

// ---------------------------------------------------------------------------------------------------------
// §5.6, §5.7, §5.9: one covered pixel
// ---------------------------------------------------------------------------------------------------------

// 0 if NaN or x + 0.5 < 0, 255 if x + 0.5 ≥ 255, else trunc(x + 0.5) (binary32 add).
int ref_sat8r(float x) {
    const float y = x + 0.5f;
    if (std::isnan(y) || y < 0.0f) return 0;
    if (y >= 255.0f) return 255;
    return int(y);
}

// z = ((f0·zc0) + (f1·zc1)) + (f2·zc2) with f_k = float(e_k), zc_k = z_k / float(A), clamped to [0, 1].
float ref_depth(const RefTriangle& t, const std::int64_t e[3]) {
    const float fA = float(t.area);
    const float zc0 = t.v[0].z / fA, zc1 = t.v[1].z / fA, zc2 = t.v[2].z / fA;
    float z = ((float(e[0]) * zc0) + (float(e[1]) * zc1)) + (float(e[2]) * zc2);
    if (z < 0.0f) z = 0.0f;
    if (z > 1.0f) z = 1.0f;
    return z;
}

bool ref_depth_passes(DepthFunc f, float z, float stored) {
    if (f == DepthFunc::less) return z < stored;
    if (f == DepthFunc::lequal) return z <= stored;
    return true;
}

// Perspective-correct attributes: w_k = float(e_k)·q_k, r = 1 / ((w0 + w1) + w2), l_k = w_k·r,
// a = ((l0·a_0) + (l1·a_1)) + (l2·a_2).
void ref_interpolate(const RefTriangle& t, const std::int64_t e[3], float out[kRefAttrs], float* r_out) {
    float w[3];
    for (int k = 0; k < 3; ++k) w[k] = float(e[k]) * t.v[k].q;
    const float r = 1.0f / ((w[0] + w[1]) + w[2]);
    *r_out = r;
    float l[3];
    for (int k = 0; k < 3; ++k) l[k] = w[k] * r;
    for (int j = 0; j < kRefAttrs; ++j) out[j] = ((l[0] * t.v[0].a[j]) + (l[1] * t.v[1].a[j])) + (l[2] * t.v[2].a[j]);
}

// 0 if NaN or x + 0.5 < 0, 65535 if x + 0.5 ≥ 65535, else trunc(x + 0.5) (binary32 add): §5.12's sat16r.
int ref_sat16r(float x) {
    const float y = x + 0.5f;
    if (std::isnan(y) || y < 0.0f) return 0;
    if (y >= 65535.0f) return 65535;
    return int(y);
}

// The colour of a fragment (R, G, B, A in the working precision: 0..255, or 0..65535 linear when k.p16) by
// shading mode, before the wireframe overlay. Alpha: the texture's, the flat colour's, or opaque for vertex
// colours (used only by blending, §5.13).
void ref_shade(const RefConstants& k, const RenderParams& p, const RefTriangle& t, const float a[kRefAttrs], float r,
               int rgba[4]) {
    const int up = k.p16 ? 257 : 1;
    const int flat[4] = {p.flat_color.r * up, p.flat_color.g * up, p.flat_color.b * up, p.flat_color.a * up};
    if (p.shade == Shade::color) {
        for (int ch = 0; ch < 3; ++ch) rgba[ch] = k.p16 ? ref_sat16r(a[2 + ch] * 65535.0f) : ref_sat8r(a[2 + ch] * 255.0f);
        rgba[3] = 255 * up;
        return;
    }
    int base[4] = {flat[0], flat[1], flat[2], flat[3]};
    if (p.shade != Shade::flat && k.texture != nullptr) ref_sample_lod(k, p, t, r, a[0], a[1], base);
    rgba[3] = base[3];
    if (p.shade != Shade::lambert) {
        for (int ch = 0; ch < 3; ++ch) rgba[ch] = base[ch];
        return;
    }
    const float nx = a[2], ny = a[3], nz = a[4];
    const float n2 = ((nx * nx) + (ny * ny)) + (nz * nz);
    float factor = p.ambient;
    if (n2 > 0.0f) {
        const float nl = (((nx * k.light[0]) + (ny * k.light[1])) + (nz * k.light[2])) / std::sqrt(n2);
        factor = p.ambient + (p.diffuse * (nl > 0.0f ? nl : 0.0f));  // max(nl, 0), NaN → 0
    }
    for (int ch = 0; ch < 3; ++ch)
        rgba[ch] = k.p16 ? ref_sat16r(float(base[ch]) * factor) : ref_sat8r(float(base[ch]) * factor);
}

// §5.12: the byte stored for working value x of channel ch: itself in 8-bit precision; in 16-bit the sRGB
// encoding (the largest c with threshold[c] ≤ x) for R, G, B of an sRGB target, else round(x / 257).
int ref_store(const RenderParams& p, bool p16, int ch, int x) {
    if (!p16) return x;
    if (p.srgb_target && ch < 3) {
        int c = 0;
        for (int i = 1; i < 256; ++i)
            if (std::uint32_t(x) >= srgb_encode16_thresholds()[i]) c = i;
        return c;
    }
    return (x + 128) / 257;
}

// The attribute export of a fragment that passes the depth test (AttributeExport, §5.9): the five binary32
// attributes exactly as shaded, then ∂/∂x and ∂/∂y in binary64 from the snapped edges:
//   W_k = e_k·q_k, Σ = (W0 + W1) + W2, a = ((W0·a_0 + W1·a_1) + W2·a_2) / Σ,
//   ∂a/∂x = ((0 + ∂xW_0·(a_0 − a)) + ∂xW_1·(a_1 − a)) + ∂xW_2·(a_2 − a)) / Σ, ∂xW_k = −256·dy_k·q_k,
//   ∂yW_k = 256·dx_k·q_k (dx_k, dy_k of edge k), each result rounded once to binary32.
void ref_export(const RefTriangle& t, const std::int64_t e[3], const float a[kRefAttrs], float* out) {
    double W[3], dWx[3], dWy[3];
    for (int k = 0; k < 3; ++k) {
        const double q = double(t.v[k].q);
        W[k] = double(e[k]) * q;
        dWx[k] = -256.0 * double(t.edge[k].dy) * q;
        dWy[k] = 256.0 * double(t.edge[k].dx) * q;
    }
    const double sum = (W[0] + W[1]) + W[2];
    for (int j = 0; j < kRefAttrs; ++j) {
        out[j] = a[j];
        const double aj = ((W[0] * double(t.v[0].a[j]) + W[1] * double(t.v[1].a[j])) + W[2] * double(t.v[2].a[j])) / sum;
        double gx = 0.0, gy = 0.0;
        for (int k = 0; k < 3; ++k) {
            gx = gx + dWx[k] * (double(t.v[k].a[j]) - aj);
            gy = gy + dWy[k] * (double(t.v[k].a[j]) - aj);
        }
        out[kRefAttrs + j] = float(gx / sum);
        out[2 * kRefAttrs + j] = float(gy / sum);
    }
}

// One covered pixel (px, py) with its (unbiased) edge values: depth test against the stored depth, then the
// export (when asked), the shading, the wireframe overlay, and the write of colour (alpha 255), depth (when
// depth writes are on) and id, at image row H − 1 − py of every plane.
// The fast path's shade_fragment (raster_scalar.cpp) computes the same operations in the same order, and the two
// stay separate on purpose: SPEC.md §5.5 "Implementation paths" makes this path §5 written a second time,
// sharing no depth, interpolation, sampling or shading code with the fast path, so that a mistake in either
// shows up as a difference between them instead of being copied into both.
void ref_fragment(const RefConstants& k, const RenderParams& p, const RefTriangle& t, const std::int64_t e[3], int px,
                  int py, Framebuffer& fb, AttributeExport* attrs) {
    const std::size_t idx = std::size_t(k.fb_h - 1 - py) * std::size_t(k.fb_w) + std::size_t(px);
    const float z = ref_depth(t, e);
    if (!ref_depth_passes(p.depth_func, z, fb.depth[idx])) return;
    float a[kRefAttrs];
    float r = 0.0f;
    ref_interpolate(t, e, a, &r);
    if (attrs) {
        float* out = attrs->values.data() + idx * AttributeExport::kChannels;
        ref_export(t, e, a, out);
        if (attrs->log_fragments) {  // every fragment in submission order (blending verdicts, SPEC.md §7.4)
            attrs->fragment_pixel.push_back(std::uint32_t(idx));
            attrs->fragment_triangle.push_back(t.tri);
            attrs->fragment_values.insert(attrs->fragment_values.end(), out, out + AttributeExport::kChannels);
        }
    }
    int rgba[4];
    ref_shade(k, p, t, a, r, rgba);
    const int up = k.p16 ? 257 : 1, M = 255 * up;
    if (p.wireframe)
        for (int ek = 0; ek < 3; ++ek)
            if (e[ek] < t.edge[ek].wire_thr) {
                rgba[0] = p.wire_color.r * up;
                rgba[1] = p.wire_color.g * up;
                rgba[2] = p.wire_color.b * up;
                rgba[3] = p.wire_color.a * up;
            }
    std::uint8_t* c = fb.color.data.data() + idx * 4;
    if (p.blend == Blend::alpha) {
        // §5.13: source·α + destination·(1 − α), α the source alpha, on every channel, rounded to nearest
        // (M is odd: never a tie); the destination read back in the working precision.
        const std::int64_t al = rgba[3];
        for (int ch = 0; ch < 4; ++ch) {
            std::int64_t d = c[ch];
            if (k.p16) d = (p.srgb_target && ch < 3) ? std::int64_t(srgb_decode16_table()[c[ch]]) : d * 257;
            const std::int64_t num = std::int64_t(rgba[ch]) * al + d * (M - al);
            rgba[ch] = int(ref_floor_div(2 * num + M, 2 * std::int64_t(M)));  // floor(num / M + 1/2)
        }
    } else {
        rgba[3] = M;  // alpha = coverage
    }
    for (int ch = 0; ch < 4; ++ch) c[ch] = static_cast<std::uint8_t>(ref_store(p, k.p16, ch, rgba[ch]));
    if (p.depth_write) fb.depth[idx] = z;
    fb.triangle_id[idx] = t.tri;
}

// Every pixel of the bounding box, edge functions from scratch: covered when for every edge e > 0, or e = 0
// on a top-left edge.
void ref_draw_triangle(const RefConstants& k, const RenderParams& p, const RefTriangle& t, Framebuffer& fb,
                       AttributeExport* attrs) {
    for (int py = t.py0; py <= t.py1; ++py)
        for (int px = t.px0; px <= t.px1; ++px) {
            std::int64_t e[3];
            bool covered = true;
            for (int ek = 0; ek < 3; ++ek) {
                e[ek] = ref_edge_value(t.edge[ek], px, py);
                covered = covered && (e[ek] > 0 || (e[ek] == 0 && t.edge[ek].top_left));
            }
            if (covered) ref_fragment(k, p, t, e, px, py, fb, attrs);
        }
}

}  // namespace

Status render_reference(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats,
                        AttributeExport* attrs) {
    Status st = raster_detail::validate_draw(mesh, params, fb);
    if (!st) return st;
    RefConstants k{};
    ref_constants(mesh, params, fb, k);
    if (params.clear) {
        for (std::size_t i = 0; i < fb.depth.size(); ++i) {
            fb.color.data[4 * i + 0] = params.clear_color.r;
            fb.color.data[4 * i + 1] = params.clear_color.g;
            fb.color.data[4 * i + 2] = params.clear_color.b;
            fb.color.data[4 * i + 3] = params.clear_color.a;
            fb.depth[i] = 1.0f;
            fb.triangle_id[i] = kNoIndex;
        }
    }
    if (attrs) {
        attrs->width = fb.width();
        attrs->height = fb.height();
        attrs->values.assign(std::size_t(fb.width()) * std::size_t(fb.height()) * AttributeExport::kChannels,
                             std::numeric_limits<float>::quiet_NaN());
        attrs->fragment_pixel.clear();
        attrs->fragment_triangle.clear();
        attrs->fragment_values.clear();
        attrs->primitives.clear();
    }
    RenderStats rs;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        ++rs.triangles_in;
        const Triangle& tri = mesh.triangles[i];
        RefVertex corner[3];
        for (int c = 0; c < 3; ++c) corner[c] = ref_vertex(k, mesh, tri, c, params.shade);
        bool clipped = false;
        const RefPolygon poly = ref_clip(corner, &clipped);
        if (clipped) ++rs.triangles_clipped;
        const int n = poly.n();
        if (n < 3) continue;
        std::vector<RefWindow> win;
        for (const RefVertex& v : poly.v) win.push_back(ref_window(k, v));
        // Fan (P0, Pj, Pj+1), j = 1..n−2. Its sides: P0–Pj is polygon edge 0 only for j = 1, Pj–Pj+1 is
        // polygon edge j, Pj+1–P0 is polygon edge n−1 only for j = n−2; other sides are fan diagonals.
        for (int j = 1; j + 1 < n; ++j) {
            const RefWindow fan[3] = {win[0], win[j], win[j + 1]};
            if (attrs && attrs->log_primitives) {
                AttributeExport::Primitive pr;
                pr.triangle = static_cast<std::uint32_t>(i);
                for (int c = 0; c < 3; ++c) {
                    pr.x[c] = fan[c].fx, pr.y[c] = fan[c].fy, pr.z[c] = fan[c].z, pr.q[c] = fan[c].q;
                    for (int j2 = 0; j2 < kRefAttrs; ++j2) pr.a[c][j2] = fan[c].a[j2];
                }
                attrs->primitives.push_back(pr);
            }
            bool mesh_edge[3][3] = {};
            mesh_edge[0][1] = mesh_edge[1][0] = j == 1 && poly.mesh_edge[0];
            mesh_edge[1][2] = mesh_edge[2][1] = poly.mesh_edge[std::size_t(j)];
            mesh_edge[2][0] = mesh_edge[0][2] = j + 2 == n && poly.mesh_edge[std::size_t(n - 1)];
            RefTriangle t;
            bool culled = false;
            if (ref_setup(k, params, fan, mesh_edge, static_cast<std::uint32_t>(i), t, &culled)) {
                ++rs.triangles_setup;
                ref_draw_triangle(k, params, t, fb, attrs);
            }
            if (culled) ++rs.triangles_culled;
        }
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
        a.width > raster_limits::kMaxTarget || a.height > raster_limits::kMaxTarget || c != AttributeExport::kChannels)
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
