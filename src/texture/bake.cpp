// Baking a texture atlas from calibrated photos (facetex/texture.hpp, SPEC.md §6.3–6.7).
//
// Per texel of the mesh's UV atlas: its triangle (rasterized in UV space by the facetex rasterizer, so the
// coverage rule is the renderer's), its 3D point and normal (binary64, fixed order), then for every view:
// projection into the photo, visibility against that view's z-buffer, a weight from the view angle and the
// distance to matte/occlusion edges, and a bilinear photo sample (the renderer's sampler). Gains are solved
// over texels two views see, divided out, and the per-view layers are multi-band blended in texture space.
// Every loop writes only its own row's outputs; sums are in fixed order; the result never depends on threads.
#include "facetex/texture.hpp"

#include "facetex/blend.hpp"
#include "facetex/parallel.hpp"
#include "facetex/raster.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

namespace facetex {

Status draw_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, Framebuffer& fb, int threads, bool wireframe) {
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.cull = Cull::none;
    rp.shade = Shade::unlit;
    rp.texture = &tex;
    rp.sampler.filter = Filter::bilinear;
    rp.sampler.wrap = Wrap::repeat;
    rp.wireframe = wireframe;
    rp.threads = threads;
    return render(mesh, rp, fb);
}

std::vector<glm::dvec3> vertex_normals(const Mesh& mesh) {
    const std::size_t nv = mesh.positions.size();
    std::vector<glm::dvec3> n(nv, glm::dvec3(0.0));
    bool own = !mesh.normals.empty() && !mesh.triangles.empty();
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3 && own; ++k)
            if (t.n[k] == kNoIndex || t.n[k] >= mesh.normals.size()) own = false;
    for (const Triangle& t : mesh.triangles) {
        if (own) {
            for (int k = 0; k < 3; ++k) {
                const glm::vec3& m = mesh.normals[t.n[k]];
                n[t.p[k]] = n[t.p[k]] + glm::dvec3(m.x, m.y, m.z);
            }
            continue;
        }
        const glm::dvec3 a(mesh.positions[t.p[0]]), b(mesh.positions[t.p[1]]), c(mesh.positions[t.p[2]]);
        const glm::dvec3 e1 = b - a, e2 = c - a;
        // Cross product written out: its length is twice the area, so the sum is area-weighted.
        const glm::dvec3 f((e1.y * e2.z) - (e1.z * e2.y), (e1.z * e2.x) - (e1.x * e2.z), (e1.x * e2.y) - (e1.y * e2.x));
        for (int k = 0; k < 3; ++k) n[t.p[k]] = n[t.p[k]] + f;
    }
    for (auto& v : n) {
        const double len = std::sqrt(((v.x * v.x) + (v.y * v.y)) + (v.z * v.z));
        v = len > 0.0 ? glm::dvec3(v.x / len, v.y / len, v.z / len) : glm::dvec3(0.0, 0.0, 1.0);
    }
    return n;
}

namespace {

// clip = proj·(view·[p 1]) in binary64, sums left to right.
glm::dvec4 project_point(const glm::dmat4& view, const glm::dmat4& proj, const glm::dvec3& p) {
    auto mul = [](const glm::dmat4& m, const glm::dvec4& v) {
        glm::dvec4 r;
        for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * v.x) + (m[1][k] * v.y)) + (m[2][k] * v.z)) + (m[3][k] * v.w);
        return r;
    };
    return mul(proj, mul(view, glm::dvec4(p, 1.0)));
}

// Eye-space distance (−z_eye) of a window depth d in [0, 1] for an OpenGL projection.
double eye_distance_of_depth(const glm::dmat4& proj, double d) {
    const double zn = (2.0 * d) - 1.0;
    const double A = proj[2][2], B = proj[3][2];
    if (proj[2][3] == 0.0) return -((zn - B) / A);  // orthographic
    return B / (zn + A);
}

// Two-pass 3-4 chamfer distance (in thirds of a pixel) to the nearest pixel with bad != 0, capped.
std::vector<std::uint16_t> chamfer_distance(const std::vector<std::uint8_t>& bad, int w, int h, int cap) {
    std::vector<std::uint16_t> d(bad.size());
    for (std::size_t i = 0; i < bad.size(); ++i) d[i] = bad[i] ? 0 : static_cast<std::uint16_t>(cap);
    auto at = [&](int x, int y) -> std::uint16_t& { return d[static_cast<std::size_t>(y) * w + x]; };
    auto relax = [&](int x, int y, int nx, int ny, int cost) {
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
        const int v = at(nx, ny) + cost;
        if (v < at(x, y)) at(x, y) = static_cast<std::uint16_t>(v);
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            relax(x, y, x - 1, y, 3);
            relax(x, y, x, y - 1, 3);
            relax(x, y, x - 1, y - 1, 4);
            relax(x, y, x + 1, y - 1, 4);
        }
    for (int y = h - 1; y >= 0; --y)
        for (int x = w - 1; x >= 0; --x) {
            relax(x, y, x + 1, y, 3);
            relax(x, y, x, y + 1, 3);
            relax(x, y, x + 1, y + 1, 4);
            relax(x, y, x - 1, y + 1, 4);
        }
    return d;
}

// What a view knows for sampling: its z-buffer and the distance of each pixel to an unusable one.
struct ViewData {
    glm::dmat4 view{1.0}, proj{1.0};
    glm::dvec3 eye{0.0};
    Framebuffer fb;
    std::vector<std::uint16_t> dist;  // chamfer distance (1/3 px) to matte < matte_min, no surface, or a depth step
    Texture photo;
    int part = -1;                    // thesis method: the part this view textures
};

constexpr std::uint16_t kWeightOne = 65535;

}  // namespace

// Everything the photos told about the atlas; gains, assignment and blending are decided from it.
struct BakeCache {
    struct Sample {
        std::uint8_t rgb[3];
        std::uint16_t w;
    };
    const Mesh* mesh = nullptr;
    std::vector<std::string> names;
    BakeOptions prepared;                       // the options prepare_bake ran with
    int T = 0;
    std::size_t NV = 0, texels = 0;
    std::vector<std::uint32_t> texel_tri;       // mesh triangle per texel or kNoIndex
    std::vector<Sample> samples;                // texels × NV
    std::vector<std::uint8_t> visible;          // texel seen by some view at a usable angle
    std::vector<std::uint8_t> near_split;       // thesis: texel near a split plane
};

void BakeCacheDeleter::operator()(BakeCache* c) const { delete c; }

Result<BakeCachePtr> prepare_bake(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& o) {
    using Sample = BakeCache::Sample;
    const int T = o.texture_size;
    if (views.empty()) return Error("no views to bake from");
    if (views.size() > static_cast<std::size_t>(kMaxBlendLayers)) return Error("too many views");
    if (T < 16 || T > 8192) return Error("texture size " + std::to_string(T) + " is outside 16..8192");
    if (!o.manual_gains.empty() && o.manual_gains.size() != views.size())
        return Error("manual gains: " + std::to_string(o.manual_gains.size()) + " given for " +
                     std::to_string(views.size()) + " views");
    if (o.cos_power < 0 || o.cos_power > 8 || o.feather_px < 1 || o.feather_px > 1000 || o.gutter_px < 0)
        return Error("bake options out of range");
    for (const BakeView& v : views) {
        if (v.photo.channels != 3) return Error(v.name, "photo must be RGB (3 channels)");
        if (v.photo.width != v.camera.width || v.photo.height != v.camera.height)
            return Error(v.name, "photo is " + std::to_string(v.photo.width) + "x" + std::to_string(v.photo.height) +
                                     " but its camera is " + std::to_string(v.camera.width) + "x" +
                                     std::to_string(v.camera.height));
        if (v.matte.channels != 1 || v.matte.width != v.photo.width || v.matte.height != v.photo.height)
            return Error(v.name, "matte must be 1 channel of the photo's size");
    }
    const std::size_t np = mesh.positions.size(), nt = mesh.texcoords.size();
    std::uint64_t textured = 0;
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            if (t.p[k] >= np) return Error("triangle position index out of range");
            if (t.t[k] != kNoIndex && t.t[k] >= nt) return Error("triangle texcoord index out of range");
        }
    for (const Triangle& t : mesh.triangles)
        if (t.t[0] != kNoIndex && t.t[1] != kNoIndex && t.t[2] != kNoIndex) ++textured;
    if (textured == 0) return Error("mesh has no triangles with texture coordinates (use --uv cylindrical)");

    const int threads = o.threads;
    const std::size_t NV = views.size();
    const std::size_t texels = static_cast<std::size_t>(T) * T;

    // ---- A. the atlas: which triangle covers each texel centre (rasterized in UV space) ----------------
    // Texcoords outside [0, 1] (wrapped atlases such as the cylindrical seam duplicates, sampled with
    // GL_REPEAT) are baked where the sampler reads them: a triangle reaching past an edge is rasterized again
    // shifted by a whole texture, so both sides of the wrap are covered.
    struct UvTri {
        std::uint32_t tri;
        float du, dv;  // shift added to the texcoords of this copy
    };
    Mesh uv;
    std::vector<UvTri> uv_tris;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const Triangle& t = mesh.triangles[i];
        if (t.t[0] == kNoIndex || t.t[1] == kNoIndex || t.t[2] == kNoIndex) continue;
        float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 2; ++a) {
                lo[a] = std::min(lo[a], mesh.texcoords[t.t[k]][a]);
                hi[a] = std::max(hi[a], mesh.texcoords[t.t[k]][a]);
            }
        if (!(lo[0] >= -8.0f && hi[0] <= 9.0f && lo[1] >= -8.0f && hi[1] <= 9.0f))
            return Error("triangle " + std::to_string(i) + " has texcoords outside [-8, 9]");
        // Integer shifts that bring some part of the triangle's box into [0, 1].
        for (int sy = -static_cast<int>(std::floor(hi[1])); sy <= -static_cast<int>(std::floor(lo[1])); ++sy)
            for (int sx = -static_cast<int>(std::floor(hi[0])); sx <= -static_cast<int>(std::floor(lo[0])); ++sx) {
                Triangle u;
                for (int k = 0; k < 3; ++k) {
                    const glm::vec3& tc = mesh.texcoords[t.t[k]];
                    u.p[k] = static_cast<Index>(uv.positions.size());
                    // NDC = 2·uv − 1; OBJ v = 0 is the bottom row and so is window y = 0: no flip here.
                    uv.positions.push_back(glm::vec3((2.0f * (tc.x + static_cast<float>(sx))) - 1.0f,
                                                     (2.0f * (tc.y + static_cast<float>(sy))) - 1.0f, 0.0f));
                }
                uv.triangles.push_back(u);
                uv_tris.push_back(UvTri{static_cast<std::uint32_t>(i), static_cast<float>(sx), static_cast<float>(sy)});
            }
    }
    Framebuffer atlas(T, T);
    {
        RenderParams rp;
        rp.cull = Cull::none;
        rp.depth_func = DepthFunc::always;  // overlapping charts: the later triangle wins, as in submission order
        rp.shade = Shade::flat;
        rp.threads = threads;
        Status st = render(uv, rp, atlas);
        if (!st) return st.error();
    }
    std::vector<std::uint32_t> texel_tri(texels, kNoIndex), texel_uv(texels, kNoIndex);
    for (std::size_t i = 0; i < texels; ++i)
        if (atlas.triangle_id[i] != kNoIndex) {
            texel_uv[i] = atlas.triangle_id[i];
            texel_tri[i] = uv_tris[atlas.triangle_id[i]].tri;
        }
    atlas = Framebuffer();

    const std::vector<glm::dvec3> normals = vertex_normals(mesh);
    glm::dvec3 bmin(1e300), bmax(-1e300);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, glm::dvec3(p));
        bmax = glm::max(bmax, glm::dvec3(p));
    }
    const glm::dvec3 ext = bmax - bmin;
    const double diag = std::sqrt(((ext.x * ext.x) + (ext.y * ext.y)) + (ext.z * ext.z));
    const double depth_tol = o.depth_tolerance * diag;

    // ---- B. per view: z-buffer, usable-pixel distance map, photo as a texture ---------------------------
    std::vector<ViewData> vd(NV);
    const int cap = 3 * o.feather_px;
    for (std::size_t v = 0; v < NV; ++v) {
        const BakeView& in = views[v];
        ViewData& d = vd[v];
        d.view = glm::dmat4(in.camera.view);
        d.proj = glm::dmat4(in.camera.proj);
        // Eye position from the inverse view matrix's translation: eye = −Rᵀ·t.
        const glm::dmat4& V = d.view;
        for (int k = 0; k < 3; ++k)
            d.eye[k] = -(((V[k][0] * V[3][0]) + (V[k][1] * V[3][1])) + (V[k][2] * V[3][2]));
        d.fb = Framebuffer(in.camera.width, in.camera.height);
        if (o.thesis)
            for (int k = 0; k < 3; ++k)
                if (o.thesis->view_of_part[static_cast<std::size_t>(k)] == static_cast<int>(v)) d.part = k;
        RenderParams rp;
        rp.view = in.camera.view;
        rp.proj = in.camera.proj;
        rp.cull = Cull::none;
        rp.shade = Shade::flat;
        rp.threads = threads;
        if (!o.thesis) {
            Status st = render(mesh, rp, d.fb);
            if (!st) return Error(in.name, st.error().message);
        }
        const int W = in.camera.width, H = in.camera.height;
        std::vector<std::uint8_t> bad(static_cast<std::size_t>(W) * H, 0);
        std::vector<double> dist_eye(bad.size(), 0.0);
        for (std::size_t i = 0; i < bad.size(); ++i)
            dist_eye[i] = d.fb.triangle_id[i] == kNoIndex ? 0.0 : eye_distance_of_depth(d.proj, d.fb.depth[i]);
        const double step = 4.0 * depth_tol;  // a depth step larger than this between neighbours is an occlusion edge
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * W + x;
                bool b = in.matte.data[i] < o.matte_min || (!o.thesis && d.fb.triangle_id[i] == kNoIndex);
                if (!b && x + 1 < W && d.fb.triangle_id[i + 1] != kNoIndex &&
                    std::fabs(dist_eye[i + 1] - dist_eye[i]) > step)
                    b = true;
                if (!b && y + 1 < H && d.fb.triangle_id[i + W] != kNoIndex &&
                    std::fabs(dist_eye[i + W] - dist_eye[i]) > step)
                    b = true;
                if (b) bad[i] = 1;
            }
        // Mark both sides of a depth step: the far side of an occlusion edge is the risky one.
        std::vector<std::uint8_t> bad2 = bad;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (bad[static_cast<std::size_t>(y) * W + x]) {
                    if (x + 1 < W) bad2[static_cast<std::size_t>(y) * W + x + 1] = 1;
                    if (y + 1 < H) bad2[static_cast<std::size_t>(y + 1) * W + x] = 1;
                }
        d.dist = chamfer_distance(bad2, W, H, cap);
        d.photo = make_texture(in.photo.view());
    }

    // ---- C. per texel and view: sample and weight ------------------------------------------------------
    std::vector<Sample> samples(texels * NV);
    std::vector<std::uint8_t> visible(texels, 0);  // front-facing and unoccluded in at least one photo
    std::vector<std::uint8_t> near_split(o.thesis ? texels : 0, 0);  // thesis: texel near a split plane
    const double inv_T = 1.0 / static_cast<double>(T);
    Sampler bilinear;
    bilinear.filter = Filter::bilinear;
    bilinear.wrap = Wrap::clamp;
    parallel_for(T, threads, [&](std::int64_t row) {
        const int y = static_cast<int>(row);
        for (int x = 0; x < T; ++x) {
            const std::size_t ti = static_cast<std::size_t>(y) * T + x;
            Sample* out = &samples[ti * NV];
            for (std::size_t v = 0; v < NV; ++v) out[v] = Sample{{0, 0, 0}, 0};
            const std::uint32_t tri = texel_tri[ti];
            if (tri == kNoIndex) continue;
            const Triangle& t = mesh.triangles[tri];
            // Texel centre in UV: u = (x + 0.5)/T, v = 1 − (y + 0.5)/T (row 0 = top = v 1).
            const UvTri& ut = uv_tris[texel_uv[ti]];
            const double u = ((static_cast<double>(x) + 0.5) * inv_T) - static_cast<double>(ut.du);
            const double vv = (1.0 - ((static_cast<double>(y) + 0.5) * inv_T)) - static_cast<double>(ut.dv);
            const glm::dvec3 t0(mesh.texcoords[t.t[0]]), t1(mesh.texcoords[t.t[1]]), t2(mesh.texcoords[t.t[2]]);
            const double area = ((t1.x - t0.x) * (t2.y - t0.y)) - ((t2.x - t0.x) * (t1.y - t0.y));
            if (area == 0.0) continue;
            double b1 = (((u - t0.x) * (t2.y - t0.y)) - ((t2.x - t0.x) * (vv - t0.y))) / area;
            double b2 = (((t1.x - t0.x) * (vv - t0.y)) - ((u - t0.x) * (t1.y - t0.y))) / area;
            b1 = std::min(1.0, std::max(0.0, b1));
            b2 = std::min(1.0 - b1, std::max(0.0, b2));
            const double b0 = (1.0 - b1) - b2;
            const glm::dvec3 p0(mesh.positions[t.p[0]]), p1(mesh.positions[t.p[1]]), p2(mesh.positions[t.p[2]]);
            const glm::dvec3 P = ((p0 * b0) + (p1 * b1)) + (p2 * b2);
            glm::dvec3 N = ((normals[t.p[0]] * b0) + (normals[t.p[1]] * b1)) + (normals[t.p[2]] * b2);
            const double nl = std::sqrt(((N.x * N.x) + (N.y * N.y)) + (N.z * N.z));
            if (nl == 0.0) continue;
            N = glm::dvec3(N.x / nl, N.y / nl, N.z / nl);
            if (o.thesis) {
                const ThesisBake& th = *o.thesis;
                const double xr = th.result.face_max - th.result.face_min;
                const double band = th.seam_band * (xr > 0.0 ? xr : 1.0);
                if (std::fabs(P.x - th.result.face_min) < band || std::fabs(P.x - th.result.face_max) < band) near_split[ti] = 1;
                for (std::size_t v = 0; v < NV; ++v) {
                    const ViewData& d = vd[v];
                    if (d.part < 0) continue;
                    const int W = d.fb.width(), H = d.fb.height();
                    const double he = th.result.half_extent;
                    glm::dvec3 n((P.x - th.result.center.x) / he, (P.y - th.result.center.y) / he, (P.z - th.result.center.z) / he);
                    if (d.part == 0) n = thesis_rotate_y(n, th.params.degreeL, th.params.centerL_x, th.params.centerL_z);
                    if (d.part == 2) n = thesis_rotate_y(n, th.params.degreeR, th.params.centerR_x, th.params.centerR_z);
                    glm::dvec2 xy;
                    if (!thesis_perspective(n, th.params, &xy)) continue;
                    const std::array<double, 4>& a = th.affine[static_cast<std::size_t>(d.part)];
                    const double px = (a[0] * xy.x) + a[1], py = (a[2] * xy.y) + a[3];
                    if (!(px >= 0.0 && py >= 0.0 && px < W && py < H)) continue;
                    const std::size_t pi = static_cast<std::size_t>(static_cast<int>(py)) * W + static_cast<std::size_t>(static_cast<int>(px));
                    if (d.dist[pi] == 0) continue;
                    visible[ti] = 1;
                    const double feather = std::min(1.0, static_cast<double>(d.dist[pi]) / static_cast<double>(cap));
                    const std::uint32_t wq = std::max<std::uint32_t>(1u, static_cast<std::uint32_t>(std::floor((feather * kWeightOne) + 0.5)));
                    const std::uint32_t rgba = sample_image(d.photo, static_cast<float>(px), static_cast<float>(py), bilinear);
                    out[v].rgb[0] = static_cast<std::uint8_t>(rgba & 255u);
                    out[v].rgb[1] = static_cast<std::uint8_t>((rgba >> 8) & 255u);
                    out[v].rgb[2] = static_cast<std::uint8_t>((rgba >> 16) & 255u);
                    out[v].w = static_cast<std::uint16_t>(std::min<std::uint32_t>(wq, kWeightOne));
                }
                continue;
            }
            for (std::size_t v = 0; v < NV; ++v) {
                const ViewData& d = vd[v];
                const int W = d.fb.width(), H = d.fb.height();
                // The view angle first: most texels face away from most views, and it needs no projection.
                const glm::dvec3 e = d.eye - P;
                const double el = std::sqrt(((e.x * e.x) + (e.y * e.y)) + (e.z * e.z));
                const double cs = (((N.x * e.x) + (N.y * e.y)) + (N.z * e.z)) / el;
                if (cs < o.grazing_cos) continue;
                const glm::dvec4 c = project_point(d.view, d.proj, P);
                if (!(c.w > 0.0)) continue;
                const double px = (((c.x / c.w) + 1.0) * 0.5) * W;
                const double py = ((1.0 - (c.y / c.w)) * 0.5) * H;
                if (!(px >= 0.0 && py >= 0.0 && px < W && py < H)) continue;
                const int ix = static_cast<int>(px), iy = static_cast<int>(py);
                const std::size_t pi = static_cast<std::size_t>(iy) * W + ix;
                const std::uint32_t seen = d.fb.triangle_id[pi];
                if (seen == kNoIndex) continue;
                if (seen != tri) {
                    // Another triangle at this pixel: visible only if it lies at the same depth (a neighbour).
                    const double zb = eye_distance_of_depth(d.proj, d.fb.depth[pi]);
                    // Compare along the view axis: −z_eye of P is c.w for a perspective projection.
                    const double zp = d.proj[2][3] == 0.0 ? el : c.w;
                    if (zp > zb + depth_tol) continue;
                }
                // Seen: unoccluded, at a usable angle (cos ≥ grazing_cos), on a photo pixel that is pure
                // foreground (not mixed with the backdrop, not on an occlusion edge). Grazing views are left
                // out: their samples are smeared, and hole filling from well-seen neighbours does better.
                if (d.dist[pi] == 0) continue;
                visible[ti] = 1;
                const double feather = std::min(1.0, static_cast<double>(d.dist[pi]) / static_cast<double>(cap));
                double wc = 1.0;
                for (int k = 0; k < o.cos_power; ++k) wc = wc * cs;
                const double w = (wc * feather) * static_cast<double>(kWeightOne);
                const std::uint32_t wq = std::max<std::uint32_t>(1u, static_cast<std::uint32_t>(std::floor(w + 0.5)));
                const std::uint32_t rgba = sample_image(d.photo, static_cast<float>(px), static_cast<float>(py), bilinear);
                out[v].rgb[0] = static_cast<std::uint8_t>(rgba & 255u);
                out[v].rgb[1] = static_cast<std::uint8_t>((rgba >> 8) & 255u);
                out[v].rgb[2] = static_cast<std::uint8_t>((rgba >> 16) & 255u);
                out[v].w = static_cast<std::uint16_t>(std::min<std::uint32_t>(wq, kWeightOne));
            }
        }
    });
    vd.clear();
    BakeCachePtr cache(new BakeCache);
    cache->mesh = &mesh;
    for (const BakeView& v : views) cache->names.push_back(v.name);
    cache->prepared = o;
    cache->T = T;
    cache->NV = NV;
    cache->texels = texels;
    cache->texel_tri = std::move(texel_tri);
    cache->samples = std::move(samples);
    cache->visible = std::move(visible);
    cache->near_split = std::move(near_split);
    return cache;
}

namespace {

// The seam-aware labelling of best_view (SPEC.md §6.7). Nodes: triangles some view sees (score > 0);
// edges: shared mesh edges between two such triangles. Integer costs:
//   data(t, v)   = ⌊Kd · (area_t / mean area) · (1 − score_tv / (65535 · n_t)) + 0.5⌋ (n_t: texels of t;
//                  Kd = mrf_data_weight); when score_tv = 0 (v sees none of t) ⌊Kd · (area_t / mean area) · U
//                  + 0.5⌋ with U = mrf_unseen_factor, or kMrfInfinity when U = 0. Inside eye and lip slits and
//                  nostrils many triangles are seen by one view only; with "cannot" there, every such triangle
//                  forces a seam against its neighbours' view, right inside the feature. At U times the cost of
//                  a weight-0 sample, a view may take them instead, and their texels come from that view's
//                  hole-filled layer (stage F): colours continued from its own neighbourhood, not another
//                  photo's. Both data costs are capped at kMrfInfinity / 16;
//   V_e(a, b)    = ⌊256 · len_e / mean len + 0.5⌋ · (Σ_k Σ_c |c_a,k − c_b,k| + λ · Σ_k g_k) for a ≠ b, over
//                  8 points k on the edge (4 on each side, in each triangle's own UVs), c = gain-applied samples
//                  of the texel there (765 for a point either view misses), g = the photo-structure feature
//                  (below) in the reference view of the edge (largest score_ta + score_tb, lowest index on
//                  ties), λ = mrf_feature_weight. V_e is a metric per edge, so every expansion move is an exact
//                  minimum cut.
// Start: the per-triangle argmax; then alpha_expansion with mrf_cycles.
template <class EdgeAt>
void label_seam_mrf(const Mesh& mesh, int T, std::size_t NV, const std::vector<std::uint32_t>& texel_tri,
                    const std::vector<BakeCache::Sample>& samples, const std::vector<LayerGain>& inverse,
                    const std::vector<std::uint64_t>& score, const BakeOptions& o, EdgeAt edge_at, std::size_t nedges,
                    std::vector<std::int32_t>& choice, BakeReport& rep) {
    const std::size_t ntri = mesh.triangles.size();
    const std::size_t texels = static_cast<std::size_t>(T) * static_cast<std::size_t>(T);
    std::vector<std::uint32_t> node_of(ntri, kNoIndex), tri_of;
    for (std::size_t t = 0; t < ntri; ++t)
        if (choice[t] >= 0) {
            node_of[t] = static_cast<std::uint32_t>(tri_of.size());
            tri_of.push_back(static_cast<std::uint32_t>(t));
        }
    const std::size_t n = tri_of.size();
    if (n == 0) return;
    std::vector<std::uint64_t> ntex(ntri, 0);
    for (std::size_t i = 0; i < texels; ++i)
        if (texel_tri[i] != kNoIndex) ++ntex[texel_tri[i]];
    auto P = [&](std::uint32_t v) { return glm::dvec3(mesh.positions[v]); };
    std::vector<double> area(n, 0.0);
    double area_sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        const Triangle& t = mesh.triangles[tri_of[k]];
        const glm::dvec3 a = P(t.p[1]) - P(t.p[0]), b = P(t.p[2]) - P(t.p[0]);
        const glm::dvec3 c((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
        area[k] = 0.5 * std::sqrt(((c.x * c.x) + (c.y * c.y)) + (c.z * c.z));
        area_sum += area[k];
    }
    const double mean_area = area_sum > 0.0 ? area_sum / static_cast<double>(n) : 1.0;
    std::vector<std::int64_t> data(n * NV, kMrfInfinity);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t t = tri_of[k];
        for (std::size_t v = 0; v < NV; ++v) {
            const std::uint64_t sc = score[t * NV + v];
            if (!sc && o.mrf_unseen_factor == 0) continue;
            const double q = static_cast<double>(sc) / (65535.0 * static_cast<double>(ntex[t]));
            const double c = (static_cast<double>(o.mrf_data_weight) * (area[k] / mean_area)) *
                             (sc ? 1.0 - std::min(1.0, q) : static_cast<double>(o.mrf_unseen_factor));
            data[k * NV + v] = std::min<std::int64_t>(kMrfInfinity / 16, static_cast<std::int64_t>(std::floor(c + 0.5)));
        }
    }
    // Edges between two nodes, with their length weight, per-view colour descriptors and feature sum.
    constexpr int kPts = 8;
    constexpr int kFeatR = 8;   // feature boxes are 17×17 texels
    constexpr int kFeatW = 12;  // ... their steps averaged over 25×25 texels
    std::vector<std::array<std::uint32_t, 2>> medges;
    std::vector<std::int64_t> lw, feat;
    std::vector<std::int16_t> desc;  // per edge: kPts × NV × 3, −1 = unseen
    std::vector<double> lens;
    double len_sum = 0.0;
    for (std::size_t e = 0; e < nedges; ++e) {
        const std::array<std::uint32_t, 4> E = edge_at(e);
        if (node_of[E[2]] == kNoIndex || node_of[E[3]] == kNoIndex) continue;
        medges.push_back({{node_of[E[2]], node_of[E[3]]}});
        const glm::dvec3 d = P(E[1]) - P(E[0]);
        lens.push_back(std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z)));
        len_sum += lens.back();
    }
    const double mean_len = len_sum > 0.0 ? len_sum / static_cast<double>(lens.size()) : 1.0;
    auto texel_at = [&](double u, double v) -> std::size_t {
        // Texture wraps (GL_REPEAT atlases): texel column ⌊u·T⌋ mod T, row ⌊(1 − v)·T⌋ mod T.
        long long x = static_cast<long long>(std::floor(u * static_cast<double>(T)));
        long long y = static_cast<long long>(std::floor((1.0 - v) * static_cast<double>(T)));
        x %= T;
        y %= T;
        if (x < 0) x += T;
        if (y < 0) y += T;
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
    };
    auto gained = [&](std::size_t i, std::size_t v, int c) {
        return static_cast<int>(apply_gain(samples[i * NV + v].rgb[c], inverse[v].q[static_cast<std::size_t>(c)]));
    };
    desc.assign(medges.size() * kPts * NV * 3, -1);
    feat.assign(medges.size(), 0);
    lw.assign(medges.size(), 0);
    struct FeaturePoint {
        std::size_t edge, texel, view;
    };
    std::vector<FeaturePoint> fpts;
    std::size_t m = 0;
    for (std::size_t e = 0; e < nedges; ++e) {
        const std::array<std::uint32_t, 4> E = edge_at(e);
        if (node_of[E[2]] == kNoIndex || node_of[E[3]] == kNoIndex) continue;
        lw[m] = static_cast<std::int64_t>(std::floor((256.0 * (lens[m] / mean_len)) + 0.5));
        std::size_t ref = 0;
        std::uint64_t best = 0;
        for (std::size_t v = 0; v < NV; ++v) {
            const std::uint64_t s2 = score[E[2] * NV + v] + score[E[3] * NV + v];
            if (s2 > best) {
                best = s2;
                ref = v;
            }
        }
        int pt = 0;
        for (int side = 0; side < 2; ++side) {
            const Triangle& t = mesh.triangles[E[2 + side]];
            int ka = -1, kb = -1;
            for (int c = 0; c < 3; ++c) {
                if (t.p[c] == E[0]) ka = c;
                if (t.p[c] == E[1]) kb = c;
            }
            const bool uv_ok = ka >= 0 && kb >= 0 && t.t[0] != kNoIndex && t.t[1] != kNoIndex && t.t[2] != kNoIndex;
            for (int s = 0; s < kPts / 2; ++s, ++pt) {
                if (!uv_ok) continue;
                const int kc = 3 - ka - kb;
                const glm::dvec3 A(mesh.texcoords[t.t[ka]]), B(mesh.texcoords[t.t[kb]]), C(mesh.texcoords[t.t[kc]]);
                // Point at (2s + 1)/8 along the edge, moved a fifth of the way towards the triangle's centroid.
                const double f = static_cast<double>((2 * s) + 1) / static_cast<double>(kPts);
                const double eu = A.x + ((B.x - A.x) * f), ev = A.y + ((B.y - A.y) * f);
                const double cu = ((A.x + B.x) + C.x) / 3.0, cv = ((A.y + B.y) + C.y) / 3.0;
                const double u = eu + ((cu - eu) * 0.2), v = ev + ((cv - ev) * 0.2);
                const std::size_t i = texel_at(u, v);
                for (std::size_t w = 0; w < NV; ++w) {
                    if (!samples[i * NV + w].w) continue;
                    for (int c = 0; c < 3; ++c)
                        desc[((m * kPts + static_cast<std::size_t>(pt)) * NV + w) * 3 + static_cast<std::size_t>(c)] =
                            static_cast<std::int16_t>(gained(i, w, c));
                }
                if (samples[i * NV + ref].w) fpts.push_back(FeaturePoint{m, i, ref});
            }
        }
        ++m;
    }
    // Feature term: photo structure at the scale of eyes, brows and lips, not of stubble and noise. Per view,
    // over the texels it sees: Y = R + G + B (gain-applied); box means over (2R+1)² (R = kFeatR) of the seen
    // texels (a box needs half of them seen); G(x, y) = |box(x+R+1, y) − box(x−R−1, y)| + |box(x, y+R+1) −
    // box(x, y−R−1)| (an axis whose boxes are not both valid adds 0); the feature at a point is the mean of G
    // over the seen texels of the (2W+1)² window around it (W = kFeatW), rounded down. Integer sums.
    {
        const std::size_t TT = static_cast<std::size_t>(T), T1 = TT + 1;
        constexpr long long W = kFeatW;
        const std::int64_t floor_g = o.mrf_feature_floor;
        for (std::size_t v = 0; v < NV; ++v) {
            bool any = false;
            for (const FeaturePoint& fp : fpts) any = any || fp.view == v;
            if (!any) continue;
            // Summed-area tables in modular 32-bit arithmetic (wrapping is defined for unsigned and exact for
            // every rectangle whose true sum is below 2^32, as all queried ones are).
            std::vector<std::uint32_t> iy[3], ic(T1 * T1, 0);
            for (int c = 0; c < 3; ++c) iy[c].assign(T1 * T1, 0);
            for (std::size_t y = 0; y < TT; ++y)
                for (std::size_t x = 0; x < TT; ++x) {
                    const std::size_t i = y * TT + x;
                    const bool seen = samples[i * NV + v].w != 0;
                    for (int c = 0; c < 3; ++c)
                        iy[c][(y + 1) * T1 + x + 1] = ((iy[c][y * T1 + x + 1] + iy[c][(y + 1) * T1 + x]) - iy[c][y * T1 + x]) + (seen ? static_cast<std::uint32_t>(gained(i, v, c)) : 0u);
                    ic[(y + 1) * T1 + x + 1] = ((ic[y * T1 + x + 1] + ic[(y + 1) * T1 + x]) - ic[y * T1 + x]) + (seen ? 1u : 0u);
                }
            auto rect = [&](const auto& I, long long x0, long long y0, long long x1, long long y1) -> std::int64_t {
                // Sum over [x0, x1] × [y0, y1] clipped to the atlas.
                x0 = std::max(0LL, x0);
                y0 = std::max(0LL, y0);
                x1 = std::min(static_cast<long long>(TT) - 1, x1);
                y1 = std::min(static_cast<long long>(TT) - 1, y1);
                if (x0 > x1 || y0 > y1) return std::int64_t{0};
                const std::size_t X0 = static_cast<std::size_t>(x0), Y0 = static_cast<std::size_t>(y0);
                const std::size_t X1 = static_cast<std::size_t>(x1) + 1, Y1 = static_cast<std::size_t>(y1) + 1;
                return static_cast<std::int64_t>(static_cast<std::uint32_t>(((I[Y1 * T1 + X1] - I[Y0 * T1 + X1]) - I[Y1 * T1 + X0]) + I[Y0 * T1 + X0]));
            };
            constexpr long long R = kFeatR;
            constexpr std::int64_t full = ((2 * R) + 1) * ((2 * R) + 1);
            auto box = [&](long long cx, long long cy, std::array<std::int64_t, 3>& mean) {
                const std::int64_t cnt = rect(ic, cx - R, cy - R, cx + R, cy + R);
                if (2 * cnt < full) return false;
                for (int c = 0; c < 3; ++c) mean[static_cast<std::size_t>(c)] = (rect(iy[c], cx - R, cy - R, cx + R, cy + R) + cnt / 2) / cnt;
                return true;
            };
            auto l1 = [](const std::array<std::int64_t, 3>& p, const std::array<std::int64_t, 3>& q) {
                return (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1])) + std::abs(p[2] - q[2]);
            };
            std::vector<std::uint32_t> ig(T1 * T1, 0);
            for (std::size_t y = 0; y < TT; ++y)
                for (std::size_t x = 0; x < TT; ++x) {
                    const std::size_t i = y * TT + x;
                    std::int64_t g = 0;
                    if (samples[i * NV + v].w) {
                        const long long X = static_cast<long long>(x), Y = static_cast<long long>(y);
                        std::array<std::int64_t, 3> b0{}, b1{};
                        if (box(X - R - 1, Y, b0) && box(X + R + 1, Y, b1)) g += l1(b1, b0);
                        if (box(X, Y - R - 1, b0) && box(X, Y + R + 1, b1)) g += l1(b1, b0);
                    }
                    ig[(y + 1) * T1 + x + 1] = ((ig[y * T1 + x + 1] + ig[(y + 1) * T1 + x]) - ig[y * T1 + x]) + static_cast<std::uint32_t>(g);
                }
            for (const FeaturePoint& fp : fpts) {
                if (fp.view != v) continue;
                const long long X = static_cast<long long>(fp.texel % TT), Y = static_cast<long long>(fp.texel / TT);
                const std::int64_t c = rect(ic, X - W, Y - W, X + W, Y + W);
                if (c > 0) feat[fp.edge] += std::max<std::int64_t>(0, (rect(ig, X - W, Y - W, X + W, Y + W) / c) - floor_g);
            }
        }
    }
    const std::int64_t lambda = o.mrf_feature_weight;
    auto pairwise = [&](std::size_t e, int a, int b) -> std::int64_t {
        std::int64_t dsum = 0;
        for (int k = 0; k < kPts; ++k) {
            const std::int16_t* ca = &desc[((e * kPts + static_cast<std::size_t>(k)) * NV + static_cast<std::size_t>(a)) * 3];
            const std::int16_t* cb = &desc[((e * kPts + static_cast<std::size_t>(k)) * NV + static_cast<std::size_t>(b)) * 3];
            if (ca[0] < 0 || cb[0] < 0) {
                dsum += 765;
                continue;
            }
            for (int c = 0; c < 3; ++c) dsum += std::abs(static_cast<int>(ca[c]) - static_cast<int>(cb[c]));
        }
        return lw[e] * (dsum + (lambda * feat[e]));
    };
    std::vector<std::int32_t> label(n);
    for (std::size_t k = 0; k < n; ++k) label[k] = choice[tri_of[k]];
    const MrfStats st = alpha_expansion(n, static_cast<int>(NV), data, medges, pairwise, label, o.mrf_cycles);
    for (std::size_t k = 0; k < n; ++k) {
        choice[tri_of[k]] = label[k];
        if (!score[tri_of[k] * NV + static_cast<std::size_t>(label[k])]) ++rep.mrf_unseen_triangles;
    }
    rep.mrf_energy_initial = st.energy_initial;
    rep.mrf_energy_final = st.energy_final;
    rep.mrf_cycles_run = st.cycles;
}

}  // namespace

Result<BakeResult> finish_bake(const BakeCache& cache, const BakeOptions& options) {
    using Sample = BakeCache::Sample;
    const Mesh& mesh = *cache.mesh;
    // Sampling options are those of prepare_bake; the rest (gains, assignment, blending) come from `options`.
    BakeOptions o = cache.prepared;
    o.assign = options.assign;
    o.gains = options.gains;
    o.reference_view = options.reference_view;
    o.manual_gains = options.manual_gains;
    o.blend_levels = options.blend_levels;
    o.smoothing_passes = options.smoothing_passes;
    o.seam_rule = options.seam_rule;
    o.mrf_cycles = options.mrf_cycles;
    o.mrf_data_weight = options.mrf_data_weight;
    o.mrf_feature_weight = options.mrf_feature_weight;
    o.mrf_feature_floor = options.mrf_feature_floor;
    // An unseen-view label takes its texels from that view's hole-filled layer; one blend level builds no
    // layers, so there a view may never take a triangle it does not see.
    o.mrf_unseen_factor = options.blend_levels == 1 ? 0 : options.mrf_unseen_factor;
    o.seam_regions = options.seam_regions;
    o.gutter_px = options.gutter_px;
    o.threads = options.threads;
    const int T = cache.T;
    const std::size_t NV = cache.NV, texels = cache.texels;
    const int threads = o.threads;
    const std::vector<std::uint32_t>& texel_tri = cache.texel_tri;
    const std::vector<Sample>& samples = cache.samples;
    const std::vector<std::uint8_t>& visible = cache.visible;
    const std::vector<std::uint8_t>& near_split = cache.near_split;
    struct NameOnly {
        std::string name;
    };
    std::vector<NameOnly> views;
    for (const auto& n : cache.names) views.push_back(NameOnly{n});
    if (!o.manual_gains.empty() && o.manual_gains.size() != NV)
        return Error("manual gains: " + std::to_string(o.manual_gains.size()) + " given for " + std::to_string(NV) + " views");

    BakeResult res;
    BakeReport& rep = res.report;
    rep.view_texels.assign(NV, 0);
    rep.view_triangles.assign(NV, 0);
    res.atlas_mask = Image(T, T, 1);
    res.seen_mask = Image(T, T, 1);
    for (std::size_t i = 0; i < texels; ++i) {
        if (texel_tri[i] == kNoIndex) continue;
        res.atlas_mask.data[i] = 255;
        ++rep.atlas_texels;
        std::uint16_t best = 0;
        std::size_t bv = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (samples[i * NV + v].w > best) {
                best = samples[i * NV + v].w;
                bv = v;
            }
        if (visible[i]) ++rep.visible_texels;
        if (best) {
            res.seen_mask.data[i] = 255;
            ++rep.seen_texels;
            ++rep.view_texels[bv];
        }
    }
    rep.coverage = rep.visible_texels ? static_cast<double>(rep.seen_texels) / static_cast<double>(rep.visible_texels) : 0.0;

    // ---- D. gains over texels two views see -------------------------------------------------------------
    std::vector<std::array<double, 4>> gains(NV, std::array<double, 4>{{1.0, 1.0, 1.0, 1.0}});
    {
        // Per pair: integer sums of both views' samples, in texel order.
        struct PairSum {
            std::uint64_t n = 0;
            std::uint64_t si[3] = {0, 0, 0}, sj[3] = {0, 0, 0};
            double de = 0.0;
        };
        std::vector<PairSum> pairs(NV * NV);
        const std::uint16_t strong = kWeightOne / 8;  // only well-seen samples inform the gains
        for (std::size_t i = 0; i < texels; ++i) {
            // The thesis' projection has no visibility: only texels near a split are seen by both neighbours.
            if (o.thesis && !near_split[i]) continue;
            const Sample* s = &samples[i * NV];
            for (std::size_t a = 0; a < NV; ++a) {
                if (s[a].w < strong) continue;
                for (std::size_t b = a + 1; b < NV; ++b) {
                    if (s[b].w < strong) continue;
                    PairSum& p = pairs[a * NV + b];
                    ++p.n;
                    for (int k = 0; k < 3; ++k) {
                        p.si[k] += s[a].rgb[k];
                        p.sj[k] += s[b].rgb[k];
                    }
                }
            }
        }
        std::vector<OverlapStat> stats;
        for (std::size_t a = 0; a < NV; ++a)
            for (std::size_t b = a + 1; b < NV; ++b) {
                const PairSum& p = pairs[a * NV + b];
                if (!p.n) continue;
                OverlapStat st;
                st.i = static_cast<int>(a);
                st.j = static_cast<int>(b);
                st.count = static_cast<double>(p.n);
                for (int k = 0; k < 3; ++k) {
                    st.mean_i[k] = static_cast<double>(p.si[k]) / st.count;
                    st.mean_j[k] = static_cast<double>(p.sj[k]) / st.count;
                }
                stats.push_back(st);
            }
        if (o.gains == GainMode::automatic && !stats.empty()) {
            GainSolveOptions go;
            auto g = solve_gains(static_cast<int>(NV), 3, stats, go);
            if (!g) return g.error();
            gains = *g;
        }
        // The solve fixes gains only up to a common factor (its prior pulls their mean to 1). The reference
        // view's exposure is taken as correct, as the thesis matched the side parts to the front photo.
        if (o.gains == GainMode::automatic && o.reference_view >= 0) {
            const std::size_t r = static_cast<std::size_t>(o.reference_view);
            if (r >= NV) return Error("gain reference view " + std::to_string(r) + " does not exist");
            const std::array<double, 4> ref = gains[r];
            for (std::size_t v = 0; v < NV; ++v)
                for (int k = 0; k < 3; ++k) gains[v][static_cast<std::size_t>(k)] /= ref[static_cast<std::size_t>(k)];
        }
        for (std::size_t v = 0; v < o.manual_gains.size(); ++v)
            for (int k = 0; k < 3; ++k) gains[v][static_cast<std::size_t>(k)] *= o.manual_gains[v];
        rep.gains = gains;
    }
    std::vector<LayerGain> inverse(NV);  // the quantized gains actually applied
    for (std::size_t v = 0; v < NV; ++v)
        for (int k = 0; k < 3; ++k) {
            // solve_gains returns compensation factors: layer values are MULTIPLIED by them.
            const double g = gains[v][static_cast<std::size_t>(k)];
            if (!(g > 0.0) || g > 16.0) return Error(views[v].name, "gain must be in (0, 16]");
            inverse[v].q[static_cast<std::size_t>(k)] = quantize_gain(g);
        }

    // Seam colour difference: mean CIE76 between the two strongest views over texels both see well,
    // before and after the gains (report only).
    {
        double before = 0.0, after = 0.0;
        std::uint64_t n = 0;
        const std::uint16_t strong = kWeightOne / 8;
        for (std::size_t i = 0; i < texels; i += 61) {  // every 61st texel: a fixed subsample (report only)
            const Sample* s = &samples[i * NV];
            for (std::size_t a = 0; a < NV; ++a)
                for (std::size_t b = a + 1; b < NV; ++b) {
                    if (s[a].w < strong || s[b].w < strong) continue;
                    before += delta_e76(s[a].rgb, s[b].rgb);
                    std::uint8_t ca[3], cb[3];
                    for (int k = 0; k < 3; ++k) {
                        ca[k] = apply_gain(s[a].rgb[k], inverse[a].q[static_cast<std::size_t>(k)]);
                        cb[k] = apply_gain(s[b].rgb[k], inverse[b].q[static_cast<std::size_t>(k)]);
                    }
                    after += delta_e76(ca, cb);
                    ++n;
                }
        }
        rep.seam_delta_e_before = n ? before / static_cast<double>(n) : 0.0;
        rep.seam_delta_e_after = n ? after / static_cast<double>(n) : 0.0;
    }

    // ---- E. view weights per texel (weighted, or best-view per triangle) ---------------------------------
    std::vector<std::uint16_t> weights(texels * NV, 0);
    if (o.thesis) {
        for (std::size_t i = 0; i < texels; ++i) {
            const std::uint32_t tri = texel_tri[i];
            if (tri == kNoIndex) continue;
            const int part = static_cast<int>(o.thesis->result.triangle_part[tri]);
            const int c = o.thesis->view_of_part[static_cast<std::size_t>(part)];
            if (c >= 0 && samples[i * NV + static_cast<std::size_t>(c)].w) weights[i * NV + static_cast<std::size_t>(c)] = kWeightOne;
        }
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            const int c = o.thesis->view_of_part[static_cast<std::size_t>(o.thesis->result.triangle_part[t])];
            if (c >= 0) ++rep.view_triangles[static_cast<std::size_t>(c)];
        }
    } else if (o.assign == ViewAssign::weighted) {
        for (std::size_t i = 0; i < texels * NV; ++i) weights[i] = samples[i].w;
    } else {
        const std::size_t ntri = mesh.triangles.size();
        std::vector<std::uint64_t> score(ntri * NV, 0);
        for (std::size_t i = 0; i < texels; ++i) {
            const std::uint32_t tri = texel_tri[i];
            if (tri == kNoIndex) continue;
            for (std::size_t v = 0; v < NV; ++v) score[tri * NV + v] += samples[i * NV + v].w;
        }
        std::vector<std::int32_t> choice(ntri, -1);
        for (std::size_t t = 0; t < ntri; ++t) {
            std::uint64_t best = 0;
            for (std::size_t v = 0; v < NV; ++v)
                if (score[t * NV + v] > best) {
                    best = score[t * NV + v];
                    choice[t] = static_cast<std::int32_t>(v);
                }
        }
        // Triangle adjacency through shared position edges, sorted so the result has no hash order.
        std::vector<std::array<std::uint32_t, 3>> edges;  // (min vertex, max vertex, triangle)
        edges.reserve(ntri * 3);
        for (std::size_t t = 0; t < ntri; ++t)
            for (int k = 0; k < 3; ++k) {
                std::uint32_t a = mesh.triangles[t].p[k], b = mesh.triangles[t].p[(k + 1) % 3];
                if (a > b) std::swap(a, b);
                edges.push_back({a, b, static_cast<std::uint32_t>(t)});
            }
        std::sort(edges.begin(), edges.end());
        std::vector<std::vector<std::uint32_t>> adj(ntri);
        struct MeshEdge {
            std::uint32_t va, vb, ta, tb;  // shared vertices (va < vb), triangles (ta < tb in sorted order)
        };
        std::vector<MeshEdge> shared;
        for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
            std::size_t j = i + 1;
            while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) {
                adj[edges[i][2]].push_back(edges[j][2]);
                adj[edges[j][2]].push_back(edges[i][2]);
                shared.push_back(MeshEdge{edges[i][0], edges[i][1], edges[i][2], edges[j][2]});
                ++j;
            }
        }
        auto edge_length = [&](const MeshEdge& e) {
            const glm::dvec3 d = glm::dvec3(mesh.positions[e.vb]) - glm::dvec3(mesh.positions[e.va]);
            return std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z));
        };
        if (o.seam_rule == SeamRule::mrf)
            label_seam_mrf(mesh, T, NV, texel_tri, samples, inverse, score, o, [&](std::size_t k) {
                return std::array<std::uint32_t, 4>{{shared[k].va, shared[k].vb, shared[k].ta, shared[k].tb}};
            }, shared.size(), choice, rep);
        // Smoothing: a triangle takes the view most of its neighbours use when that view sees it at least
        // half as well as its own choice (shorter, straighter seams). Synchronous passes (snapshot).
        for (int pass = 0; o.seam_rule == SeamRule::majority && pass < o.smoothing_passes; ++pass) {
            const std::vector<std::int32_t> prev = choice;
            for (std::size_t t = 0; t < ntri; ++t) {
                if (prev[t] < 0) continue;
                std::vector<int> votes(NV, 0);
                for (std::uint32_t nb : adj[t])
                    if (prev[nb] >= 0) ++votes[static_cast<std::size_t>(prev[nb])];
                std::size_t top = static_cast<std::size_t>(prev[t]);
                for (std::size_t v = 0; v < NV; ++v)
                    if (votes[v] > votes[top]) top = v;
                if (top != static_cast<std::size_t>(prev[t]) && 2 * score[t * NV + top] >= score[t * NV + static_cast<std::size_t>(prev[t])])
                    choice[t] = static_cast<std::int32_t>(top);
            }
        }
        for (std::size_t t = 0; t < ntri; ++t)
            if (choice[t] >= 0) ++rep.view_triangles[static_cast<std::size_t>(choice[t])];
        // The seam on the mesh: shared edges between two chosen, different views (edge order).
        rep.seam_length_in_region.assign(o.seam_regions.size(), 0.0);
        for (const MeshEdge& e : shared) {
            if (choice[e.ta] < 0 || choice[e.tb] < 0 || choice[e.ta] == choice[e.tb]) continue;
            ++rep.seam_mesh_edges;
            rep.seam_length += edge_length(e);
            for (std::size_t r = 0; r < o.seam_regions.size(); ++r) {
                const SeamRegion& sr = o.seam_regions[r];
                if (!sr.uv) {
                    rep.seam_length_in_region[r] += segment_length_in_box(glm::dvec3(mesh.positions[e.va]), glm::dvec3(mesh.positions[e.vb]), sr.lo, sr.hi);
                    continue;
                }
                // Texture rectangle: the share of the edge's UV segment inside it (the larger of its two
                // triangles' UVs) times its 3D length.
                double share = 0.0;
                for (std::uint32_t t : {e.ta, e.tb}) {
                    const Triangle& tr = mesh.triangles[t];
                    glm::dvec3 ua(0.0), ub(0.0);
                    bool fa = false, fb = false;
                    for (int c = 0; c < 3; ++c) {
                        if (tr.t[c] == kNoIndex) continue;
                        const glm::dvec3 uvc(mesh.texcoords[tr.t[c]].x, mesh.texcoords[tr.t[c]].y, 0.0);
                        if (tr.p[c] == e.va) { ua = uvc; fa = true; }
                        if (tr.p[c] == e.vb) { ub = uvc; fb = true; }
                    }
                    if (!fa || !fb) continue;
                    const glm::dvec3 d = ub - ua;
                    const double l = std::sqrt((d.x * d.x) + (d.y * d.y));
                    if (l == 0.0) continue;
                    const glm::dvec3 lo(sr.lo.x, sr.lo.y, -1.0), hi(sr.hi.x, sr.hi.y, 1.0);
                    share = std::max(share, segment_length_in_box(ua, ub, lo, hi) / l);
                }
                rep.seam_length_in_region[r] += share * edge_length(e);
            }
        }
        rep.triangle_view = choice;
        for (std::size_t i = 0; i < texels; ++i) {
            const std::uint32_t tri = texel_tri[i];
            if (tri == kNoIndex || choice[tri] < 0) continue;
            const std::size_t c = static_cast<std::size_t>(choice[tri]);
            if (samples[i * NV + c].w || !score[static_cast<std::size_t>(tri) * NV + c]) {
                // Seen by the chosen view, or a triangle the chosen view sees nowhere (mrf_unseen_factor):
                // that view's layer, hole-filled there, owns the texel.
                weights[i * NV + c] = kWeightOne;
            } else {
                // The chosen view misses this texel (edge of its visibility): fall back to the others' weights.
                for (std::size_t v = 0; v < NV; ++v) weights[i * NV + v] = samples[i * NV + v].w;
            }
        }
    }

    // ---- F. per-view layers (gain-corrected, holes pushed-pulled) and the multi-band blend ----------------
    // One level is a per-texel weighted mean, computed directly: texel = (Σ w_v·c_v + W/2) / W with
    // c_v = apply_gain(sample, q_v) and W = Σ w_v (integers, exact). More levels go through blend_multiband.
    // Weighted views with exact cameras need no band splitting (their weights are already smooth; measured
    // best on captures/lps_flat); one view per triangle leaves hard seams that multi-band blending hides.
    const int levels = o.blend_levels != 0 ? o.blend_levels : (o.assign == ViewAssign::weighted && !o.thesis ? 1 : 0);
    if (levels == 1) {
        res.texture = Image(T, T, 3);
        parallel_for(T, threads, [&](std::int64_t row) {
            const std::size_t r0 = static_cast<std::size_t>(row) * static_cast<std::size_t>(T);
            for (std::size_t i = r0; i < r0 + static_cast<std::size_t>(T); ++i) {
                std::uint64_t W = 0, acc[3] = {0, 0, 0};
                for (std::size_t v = 0; v < NV; ++v) {
                    const std::uint64_t w = weights[i * NV + v];
                    if (!w) continue;
                    const Sample& sm = samples[i * NV + v];
                    for (int k = 0; k < 3; ++k)
                        acc[k] += w * apply_gain(sm.rgb[k], inverse[v].q[static_cast<std::size_t>(k)]);
                    W += w;
                }
                if (!W) continue;
                for (int k = 0; k < 3; ++k) res.texture.data[i * 3 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>((acc[k] + W / 2) / W);
            }
        });
        rep.blend_levels = 1;
    } else {
        std::vector<Image> layers(NV);
        std::vector<ImageT<std::uint16_t>> wmask(NV);
        for (std::size_t v = 0; v < NV; ++v) {
            Image L(T, T, 3), valid(T, T, 1);
            ImageT<std::uint16_t> M(T, T, 1);
            for (std::size_t i = 0; i < texels; ++i) {
                const Sample& sm = samples[i * NV + v];
                M.data[i] = weights[i * NV + v];  // also where the layer is hole-filled (unseen-view labels)
                if (!sm.w) continue;
                for (int k = 0; k < 3; ++k) L.data[i * 3 + static_cast<std::size_t>(k)] = apply_gain(sm.rgb[k], inverse[v].q[static_cast<std::size_t>(k)]);
                valid.data[i] = 255;
            }
            // Low bands of a layer reach beyond where it has data: fill those texels smoothly so they do not
            // bleed black into the blend.
            push_pull_fill(L, valid);
            layers[v] = std::move(L);
            wmask[v] = std::move(M);
        }
        std::vector<BlendLayer> bl(NV);
        for (std::size_t v = 0; v < NV; ++v) {
            bl[v].image = layers[v].view();
            bl[v].mask16 = wmask[v].view();
        }
        BlendOptions bo;
        bo.levels = levels;
        bo.threads = threads;
        auto blended = blend_multiband(bl, bo);
        if (!blended) return blended.error();
        rep.blend_levels = blended->levels;
        res.texture = std::move(blended->image);
    }

    // ---- G. source-view and weight figures; holes and gutters ---------------------------------------------
    static const std::uint8_t palette[6][3] = {{230, 80, 60}, {80, 200, 90}, {70, 120, 230}, {230, 200, 60}, {200, 90, 210}, {60, 200, 210}};
    res.source_map = Image(T, T, 3);
    res.weight_map = Image(T, T, 1);
    for (std::size_t i = 0; i < texels; ++i) {
        std::uint16_t best = 0;
        std::size_t bv = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (weights[i * NV + v] > best) {
                best = weights[i * NV + v];
                bv = v;
            }
        if (!best) continue;
        for (int k = 0; k < 3; ++k) res.source_map.data[i * 3 + static_cast<std::size_t>(k)] = palette[bv % 6][k];
        res.weight_map.data[i] = static_cast<std::uint8_t>((best * 255u + 32767u) / 65535u);
    }
    // Seams: texel pairs (right and lower neighbours) whose dominant views differ. The step across each is
    // measured as CIE76 ΔE between the two texels, "before" in the hard cut of raw samples (each texel its
    // dominant view's photo value: what the thesis had without buttons or blending), "after" in the final
    // texture. Mean per view pair (report only; binary64 sums in texel order).
    {
        std::vector<std::uint8_t> dom(texels, 0xFF);
        for (std::size_t i = 0; i < texels; ++i) {
            std::uint16_t best = 0;
            for (std::size_t v = 0; v < NV; ++v)
                if (weights[i * NV + v] > best && samples[i * NV + v].w) {
                    best = weights[i * NV + v];
                    dom[i] = static_cast<std::uint8_t>(v);
                }
        }
        rep.seams.clear();
        std::vector<double> sb(NV * NV, 0.0), sa(NV * NV, 0.0);
        std::vector<std::uint64_t> sn(NV * NV, 0);
        for (int y = 0; y < T; ++y)
            for (int x = 0; x < T; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * T + x;
                if (dom[i] == 0xFF) continue;
                for (int d = 0; d < 2; ++d) {
                    if ((d == 0 && x + 1 >= T) || (d == 1 && y + 1 >= T)) continue;
                    const std::size_t j = d == 0 ? i + 1 : i + static_cast<std::size_t>(T);
                    if (dom[j] == 0xFF || dom[j] == dom[i]) continue;
                    const std::size_t a = std::min(dom[i], dom[j]), b = std::max(dom[i], dom[j]);
                    sb[a * NV + b] += delta_e76(samples[i * NV + dom[i]].rgb, samples[j * NV + dom[j]].rgb);
                    sa[a * NV + b] += delta_e76(&res.texture.data[i * 3], &res.texture.data[j * 3]);
                    ++sn[a * NV + b];
                }
            }
        for (std::size_t a = 0; a < NV; ++a)
            for (std::size_t b = a + 1; b < NV; ++b) {
                if (!sn[a * NV + b]) continue;
                SeamReport sr;
                sr.view_a = static_cast<int>(a);
                sr.view_b = static_cast<int>(b);
                sr.edges = sn[a * NV + b];
                sr.delta_e_before = sb[a * NV + b] / static_cast<double>(sn[a * NV + b]);
                sr.delta_e_after = sa[a * NV + b] / static_cast<double>(sn[a * NV + b]);
                rep.seams.push_back(sr);
            }
    }
    Image filled = res.seen_mask;
    for (std::size_t i = 0; i < texels; ++i)
        if (!filled.data[i]) res.texture.data[i * 3] = res.texture.data[i * 3 + 1] = res.texture.data[i * 3 + 2] = 0;
    dilate_gutter(res.texture, filled, o.gutter_px);
    push_pull_fill(res.texture, filled);
    for (std::size_t i = 0; i < texels; ++i) {
        if (!res.atlas_mask.data[i]) continue;
        if (!res.seen_mask.data[i]) ++rep.filled_texels;
        const std::uint8_t* c = &res.texture.data[i * 3];
        if (int(c[1]) > std::max(int(c[0]), int(c[2])) + 8) ++rep.green_texels;
    }
    return res;
}

Result<BakeResult> bake_texture(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& options) {
    auto cache = prepare_bake(mesh, views, options);
    if (!cache) return cache.error();
    return finish_bake(**cache, options);
}

}  // namespace facetex
