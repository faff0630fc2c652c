// Sampling the views into the bake's cache (SPEC.md §6.3–6.5): the atlas rasterized in UV space, per view
// its z-buffer and usable-pixel distance map, per texel and view a photo sample and its weight.
//
// Per texel of the mesh's UV atlas: its triangle (rasterized in UV space by the facetex rasterizer, so the
// coverage rule is the renderer's), its 3D point and normal (binary64, fixed order), then for every view:
// projection into the photo, visibility against that view's z-buffer, a weight from the view angle and the
// distance to matte/occlusion edges, and a bilinear photo sample (the renderer's sampler). Every loop writes
// only its own row's outputs; the result never depends on threads.
#include "bake_internal.hpp"
#include "photo_kernel.hpp"
#include "register.hpp"

#include "facetex/parallel.hpp"
#include "facetex/prefault.hpp"
#include "facetex/progress.hpp"
#include "facetex/raster.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace facetex {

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

namespace bake {

Status check_manual_gains(std::size_t given, std::size_t views) {
    if (given != 0 && given != views)
        return Error("manual gains: " + std::to_string(given) + " given for " + std::to_string(views) + " views");
    return Status::success();
}

Status check_bake_inputs(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& o) {
    const int T = o.texture_size;
    if (views.empty()) return Error("no views to bake from");
    if (views.size() > static_cast<std::size_t>(kMaxBlendLayers)) return Error("too many views");
    if (T < 16 || T > 8192) return Error("texture size " + std::to_string(T) + " is outside 16..8192");
    if (Status st = check_manual_gains(o.manual_gains.size(), views.size()); !st) return st;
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
    return Status::success();
}

// ---- A. the atlas: which triangle covers each texel centre (rasterized in UV space) -------------------------

Result<UvAtlas> rasterize_atlas(const Mesh& mesh, int T, int threads) {
    // Texcoords outside [0, 1] (wrapped atlases such as the cylindrical seam duplicates, sampled with
    // GL_REPEAT) are baked where the sampler reads them: a triangle reaching past an edge is rasterized again
    // shifted by a whole texture, so both sides of the wrap are covered.
    UvAtlas out;
    Mesh uv;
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
                out.copies.push_back(UvCopy{static_cast<std::uint32_t>(i), static_cast<float>(sx), static_cast<float>(sy)});
            }
    }
    Framebuffer atlas(T, T);
    RenderParams rp;
    rp.cull = Cull::none;
    rp.depth_func = DepthFunc::always;  // overlapping charts: the later triangle wins, as in submission order
    rp.shade = Shade::flat;
    rp.threads = threads;
    Status st = render(uv, rp, atlas);
    if (!st) return st.error();
    const std::size_t texels = static_cast<std::size_t>(T) * T;
    assign_prefaulted(out.texel_tri, texels, kNoIndex, threads);  // prefault.hpp
    assign_prefaulted(out.texel_copy, texels, kNoIndex, threads);
    for (std::size_t i = 0; i < texels; ++i)
        if (atlas.triangle_id[i] != kNoIndex) {
            out.texel_copy[i] = atlas.triangle_id[i];
            out.texel_tri[i] = out.copies[atlas.triangle_id[i]].tri;
        }
    return out;
}

double bounding_box_diagonal(const Mesh& mesh) {
    glm::dvec3 bmin(1e300), bmax(-1e300);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, glm::dvec3(p));
        bmax = glm::max(bmax, glm::dvec3(p));
    }
    const glm::dvec3 ext = bmax - bmin;
    return std::sqrt(((ext.x * ext.x) + (ext.y * ext.y)) + (ext.z * ext.z));
}

// ---- B. per view: z-buffer, usable-pixel distance map, photo as a texture -------------------------------------

namespace {

// Eye-space distance (−z_eye) of a window depth d in [0, 1] for an OpenGL projection.
double eye_distance_of_depth(const glm::dmat4& proj, double d) {
    const double zn = (2.0 * d) - 1.0;
    const double A = proj[2][2], B = proj[3][2];
    if (proj[2][3] == 0.0) return -((zn - B) / A);  // orthographic
    return B / (zn + A);
}

// The 3-4 chamfer distance (in thirds of a pixel) to the nearest pixel with bad != 0, capped: the length of
// the shortest 8-neighbour path, axial steps 3, diagonal steps 4. For an offset (dx, dy) that is
// 3·max(|dx|, |dy|) + min(|dx|, |dy|) (the diagonal steps first); a path of that length stays inside the
// offset's bounding box, hence inside the photo. This is what the classic two raster scans give exactly
// (the definition, SPEC.md §6.5), computed here by rows on up to `threads` threads: per row the horizontal
// distance h to the nearest bad pixel of that row (capped), then per pixel the minimum over the rows within
// the cap of 3·max(h, |dy|) + min(h, |dy|), which rises with h, so the nearest bad pixel of each row is the
// only one to try. Rows farther than cap/3 cannot beat the cap.
// best[x] = min(best[x], 3·max(o[x], dy) + min(o[x], dy)): the cost of the nearest bad pixel of a row dy away
// (its horizontal distance o[x]). Separate arrays (restrict), so the loop vectorises.
void chamfer_row(const int* __restrict o, int dy, int w, int* __restrict best) {
    for (int x = 0; x < w; ++x) {
        const int a = o[x];
        const int hi = a > dy ? a : dy, lo = a > dy ? dy : a;
        const int c = (3 * hi) + lo;
        best[x] = c < best[x] ? c : best[x];
    }
}

std::vector<std::uint16_t> chamfer_distance(const std::vector<std::uint8_t>& bad, int w, int h, int cap,
                                            int threads) {
    std::vector<std::uint16_t> d(bad.size());
    std::vector<int> hd(bad.size());
    const int none = w + h + cap;  // no bad pixel in the row: farther than any cap can see
    parallel_for(h, threads, [&](std::int64_t yy) {
        const std::size_t r = static_cast<std::size_t>(yy) * static_cast<std::size_t>(w);
        int run = none;
        for (int x = 0; x < w; ++x) {
            run = bad[r + x] ? 0 : std::min(run + 1, none);
            hd[r + x] = run;
        }
        run = none;
        for (int x = w - 1; x >= 0; --x) {
            run = bad[r + x] ? 0 : std::min(run + 1, none);
            hd[r + x] = std::min(hd[r + x], run);
        }
    });
    // Row against row (dy outer, x inner): contiguous loads the compiler vectorises, instead of a column walk
    // per pixel; min and max are exact, so the order changes nothing. A row dy away costs at least 3·dy, so
    // the walk stops once no pixel of the row has a larger best.
    parallel_for(h, threads, [&](std::int64_t yy) {
        const int y = static_cast<int>(yy);
        const std::size_t r = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        std::vector<int> best(static_cast<std::size_t>(w));
        int top = 0;
        for (int x = 0; x < w; ++x) {
            best[static_cast<std::size_t>(x)] = std::min(cap, 3 * hd[r + x]);
            top = std::max(top, best[static_cast<std::size_t>(x)]);
        }
        for (int dy = 1; 3 * dy < top; ++dy) {
            for (int side = 0; side < 2; ++side) {
                const int ny = side == 0 ? y - dy : y + dy;
                if (ny < 0 || ny >= h) continue;
                chamfer_row(hd.data() + static_cast<std::size_t>(ny) * static_cast<std::size_t>(w), dy, w,
                            best.data());
            }
            top = 0;
            for (int x = 0; x < w; ++x) top = std::max(top, best[static_cast<std::size_t>(x)]);
        }
        for (int x = 0; x < w; ++x) d[r + x] = static_cast<std::uint16_t>(best[static_cast<std::size_t>(x)]);
    });
    return d;
}

// Photo pixels no sample may come from: matte < matte_min, no surface (pinhole cameras only), or a depth
// step of more than 4·depth_tol to the right or lower neighbour; then the right and lower neighbours of each
// such pixel too. 1 = unusable. Rows on up to `threads` threads (each writes only its own pixels).
std::vector<std::uint8_t> unusable_pixels(const Image& matte, const Framebuffer& fb, const glm::dmat4& proj,
                                          const BakeOptions& o, double depth_tol) {
    const int W = fb.width(), H = fb.height();
    std::vector<std::uint8_t> bad(static_cast<std::size_t>(W) * H, 0);
    std::vector<double> dist_eye(bad.size(), 0.0);
    parallel_for(H, o.threads, [&](std::int64_t y) {
        for (std::size_t i = static_cast<std::size_t>(y) * W; i < static_cast<std::size_t>(y + 1) * W; ++i)
            dist_eye[i] = fb.triangle_id[i] == kNoIndex ? 0.0 : eye_distance_of_depth(proj, fb.depth[i]);
    });
    const double step = 4.0 * depth_tol;  // a depth step larger than this between neighbours is an occlusion edge
    parallel_for(H, o.threads, [&](std::int64_t yy) {
        const int y = static_cast<int>(yy);
        for (int x = 0; x < W; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            bool b = matte.data[i] < o.matte_min || (!o.thesis && fb.triangle_id[i] == kNoIndex);
            if (!b && x + 1 < W && fb.triangle_id[i + 1] != kNoIndex &&
                std::fabs(dist_eye[i + 1] - dist_eye[i]) > step)
                b = true;
            if (!b && y + 1 < H && fb.triangle_id[i + W] != kNoIndex &&
                std::fabs(dist_eye[i + W] - dist_eye[i]) > step)
                b = true;
            if (b) bad[i] = 1;
        }
    });
    // Mark both sides of a depth step: the far side of an occlusion edge is the risky one. A pixel is
    // unusable when it, its left or its upper neighbour is.
    std::vector<std::uint8_t> bad2(bad.size(), 0);
    parallel_for(H, o.threads, [&](std::int64_t yy) {
        const int y = static_cast<int>(yy);
        for (int x = 0; x < W; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            bad2[i] = (bad[i] || (x > 0 && bad[i - 1]) || (y > 0 && bad[i - W])) ? 1 : 0;
        }
    });
    return bad2;
}

}  // namespace

Result<ViewData> prepare_view(const Mesh& mesh, const BakeView& in, std::size_t index, const BakeOptions& o,
                              double depth_tol) {
    ViewData d;
    d.view = glm::dmat4(in.camera.view);
    d.proj = glm::dmat4(in.camera.proj);
    // Eye position from the inverse view matrix's translation: eye = −Rᵀ·t.
    const glm::dmat4& V = d.view;
    for (int k = 0; k < 3; ++k)
        d.eye[k] = -(((V[k][0] * V[3][0]) + (V[k][1] * V[3][1])) + (V[k][2] * V[3][2]));
    d.fb = Framebuffer(in.camera.width, in.camera.height);
    if (o.thesis)
        for (int k = 0; k < 3; ++k)
            if (o.thesis->view_of_part[static_cast<std::size_t>(k)] == static_cast<int>(index)) d.part = k;
    if (!o.thesis) {
        Status st = render(mesh, coverage_render_params(in.camera, o.threads), d.fb);
        if (!st) return Error(in.name, st.error().message);
    }
    // Every pixel within the kernel's reach r (Chebyshev) of a sampled pixel must be usable: such a pixel lies
    // at a 3-4 chamfer distance of at most 4r, so a distance of 4r + 1 or more rules it out. Without the
    // rule a sample one pixel inside the matte mixed the backdrop (and the photo's rim spill) in through
    // the kernel's outer taps, and where only such samples saw a texel (the bust's open lower edge, the
    // outline) the atlas took it: lps_flat 44.34 → 44.86 dB with Catmull-Rom (SPEC.md §6.5).
    d.min_dist = static_cast<std::uint16_t>(4 * kernel_reach(o.kernel) + 1);
    d.dist = chamfer_distance(unusable_pixels(in.matte, d.fb, d.proj, o, depth_tol), in.camera.width,
                              in.camera.height, std::max(3 * o.feather_px, int(d.min_dist)), o.threads);
    d.photo = make_texture(in.photo.view());
    return d;
}

// ---- C. per texel and view: sample and weight -------------------------------------------------------------

// §6.4: the clamped barycentrics (b0, b1, b2) of the centre of texel (x, y) of the UV copy ut in triangle t.
// False when the triangle's UV area is 0. Shared by the bake's texel points and de-lighting's normals (§6.17).
bool texel_barycentrics(const Mesh& mesh, const Triangle& t, const UvCopy& ut, int x, int y, double inv_T,
                        double& b0, double& b1, double& b2) {
    // Texel centre in UV: u = (x + 0.5)/T, v = 1 − (y + 0.5)/T (row 0 = top = v 1).
    const double u = ((static_cast<double>(x) + 0.5) * inv_T) - static_cast<double>(ut.du);
    const double vv = (1.0 - ((static_cast<double>(y) + 0.5) * inv_T)) - static_cast<double>(ut.dv);
    const glm::dvec3 t0(mesh.texcoords[t.t[0]]), t1(mesh.texcoords[t.t[1]]), t2(mesh.texcoords[t.t[2]]);
    const double area = ((t1.x - t0.x) * (t2.y - t0.y)) - ((t2.x - t0.x) * (t1.y - t0.y));
    if (area == 0.0) return false;
    b1 = (((u - t0.x) * (t2.y - t0.y)) - ((t2.x - t0.x) * (vv - t0.y))) / area;
    b2 = (((t1.x - t0.x) * (vv - t0.y)) - ((u - t0.x) * (t1.y - t0.y))) / area;
    b1 = std::min(1.0, std::max(0.0, b1));
    b2 = std::min(1.0 - b1, std::max(0.0, b2));
    b0 = (1.0 - b1) - b2;
    return true;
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

// Surface point and unit normal of a texel.
struct TexelPoint {
    glm::dvec3 P{0.0}, N{0.0};
};

// §6.4: the point of triangle t at the centre of texel (x, y) of the UV copy ut, and its interpolated
// normal. False when the triangle's UV area or the normal is 0.
bool texel_point(const Mesh& mesh, const std::vector<glm::dvec3>& normals, const Triangle& t, const UvCopy& ut,
                 int x, int y, double inv_T, TexelPoint& out) {
    double b0 = 0.0, b1 = 0.0, b2 = 0.0;
    if (!texel_barycentrics(mesh, t, ut, x, y, inv_T, b0, b1, b2)) return false;
    const glm::dvec3 p0(mesh.positions[t.p[0]]), p1(mesh.positions[t.p[1]]), p2(mesh.positions[t.p[2]]);
    const glm::dvec3 P = ((p0 * b0) + (p1 * b1)) + (p2 * b2);
    glm::dvec3 N = ((normals[t.p[0]] * b0) + (normals[t.p[1]] * b1)) + (normals[t.p[2]] * b2);
    const double nl = std::sqrt(((N.x * N.x) + (N.y * N.y)) + (N.z * N.z));
    if (nl == 0.0) return false;
    out.P = P;
    out.N = glm::dvec3(N.x / nl, N.y / nl, N.z / nl);
    return true;
}

// How the photos are read: the renderer's bilinear sampler or a fixed-point kernel (§6.5), each view
// through its registration flow (§6.18).
struct PhotoReader {
    PhotoKernel kernel = PhotoKernel::bilinear;
    const KernelTable* table = nullptr;  // kernel ≠ bilinear
    Sampler bilinear;
    explicit PhotoReader(PhotoKernel k) : kernel(k) {
        bilinear.filter = Filter::bilinear;
        bilinear.wrap = Wrap::clamp;
        if (k != PhotoKernel::bilinear) table = &kernel_table(k);
    }
    // The photo's sample at (px, py) moved by the view's flow, with weight wq (≥ 1, capped at kWeightOne).
    Sample read(const Texture& photo, const ViewFlow* flow, double px, double py, std::uint32_t wq) const {
        if (flow) {
            double dx, dy;
            flow_at(*flow, photo.width, photo.height, px, py, dx, dy);
            px = px + dx;
            py = py + dy;
        }
        Sample s;
        if (kernel == PhotoKernel::bilinear) {
            const std::uint32_t rgba = sample_image(photo, static_cast<float>(px), static_cast<float>(py), bilinear);
            s.rgb[0] = static_cast<std::uint8_t>(rgba & 255u);
            s.rgb[1] = static_cast<std::uint8_t>((rgba >> 8) & 255u);
            s.rgb[2] = static_cast<std::uint8_t>((rgba >> 16) & 255u);
        } else {
            std::int64_t q[3];
            kernel_sum_q28(photo, *table, px, py, q);
            for (int k = 0; k < 3; ++k) s.rgb[k] = q28_to_byte(q[k]);
        }
        s.w = static_cast<std::uint16_t>(std::min<std::uint32_t>(wq, kWeightOne));
        return s;
    }
};

// Thesis method: the texel lies within seam_band of the x extent from a split plane (gain statistics).
bool near_split_plane(const ThesisBake& th, const glm::dvec3& P) {
    const double xr = th.result.face_max - th.result.face_min;
    const double band = th.seam_band * (xr > 0.0 ? xr : 1.0);
    return std::fabs(P.x - th.result.face_min) < band || std::fabs(P.x - th.result.face_max) < band;
}

// Where a view sees a texel: photo position, base weight cos^p · feather (binary64, before quantising) and the
// texel's projected area up to a factor common to every view (footprint, §6.5).
struct ViewHit {
    double px = 0.0, py = 0.0;
    double w = 0.0;
    double area = 0.0;
};

// Thesis method, one view d (of a part): P through (3.5) after the part's rotation, then the part's affine map
// to photo pixels; no z-buffer, no view angle: weight = the feather term only. False: nothing seen.
bool locate_thesis_view(const ThesisBake& th, const ViewData& d, const glm::dvec3& P, int cap, ViewHit& out) {
    const int W = d.fb.width(), H = d.fb.height();
    const double he = th.result.half_extent;
    glm::dvec3 n((P.x - th.result.center.x) / he, (P.y - th.result.center.y) / he, (P.z - th.result.center.z) / he);
    if (d.part == 0) n = thesis_rotate_y(n, th.params.degreeL, th.params.centerL_x, th.params.centerL_z);
    if (d.part == 2) n = thesis_rotate_y(n, th.params.degreeR, th.params.centerR_x, th.params.centerR_z);
    glm::dvec2 xy;
    if (!thesis_perspective(n, th.params, &xy)) return false;
    const std::array<double, 4>& a = th.affine[static_cast<std::size_t>(d.part)];
    const double px = (a[0] * xy.x) + a[1], py = (a[2] * xy.y) + a[3];
    if (!(px >= 0.0 && py >= 0.0 && px < W && py < H)) return false;
    const std::size_t pi = static_cast<std::size_t>(static_cast<int>(py)) * W + static_cast<std::size_t>(static_cast<int>(px));
    if (d.dist[pi] < d.min_dist) return false;
    out.px = px;
    out.py = py;
    out.w = std::min(1.0, static_cast<double>(d.dist[pi]) / static_cast<double>(cap));
    out.area = 1.0;
    return true;
}

// Pinhole camera, one view d: the view angle, the projection, visibility against d's z-buffer, a usable photo
// pixel; base weight cos^p · feather. False: nothing seen.
bool locate_pinhole_view(const ViewData& d, std::uint32_t tri, const TexelPoint& tp, const BakeOptions& o,
                         double depth_tol, int cap, ViewHit& out) {
    const glm::dvec3& P = tp.P;
    const glm::dvec3& N = tp.N;
    const int W = d.fb.width(), H = d.fb.height();
    // The view angle first: most texels face away from most views, and it needs no projection.
    const glm::dvec3 e = d.eye - P;
    const double el = std::sqrt(((e.x * e.x) + (e.y * e.y)) + (e.z * e.z));
    const double cs = (((N.x * e.x) + (N.y * e.y)) + (N.z * e.z)) / el;
    if (cs < o.grazing_cos) return false;
    const glm::dvec4 c = project_point(d.view, d.proj, P);
    if (!(c.w > 0.0)) return false;
    const double px = (((c.x / c.w) + 1.0) * 0.5) * W;
    const double py = ((1.0 - (c.y / c.w)) * 0.5) * H;
    if (!(px >= 0.0 && py >= 0.0 && px < W && py < H)) return false;
    const int ix = static_cast<int>(px), iy = static_cast<int>(py);
    const std::size_t pi = static_cast<std::size_t>(iy) * W + ix;
    const std::uint32_t seen = d.fb.triangle_id[pi];
    if (seen == kNoIndex) return false;
    const bool ortho = d.proj[2][3] == 0.0;
    if (seen != tri) {
        // Another triangle at this pixel: visible only if it lies at the same depth (a neighbour).
        const double zb = eye_distance_of_depth(d.proj, d.fb.depth[pi]);
        // Compare along the view axis: −z_eye of P is c.w for a perspective projection.
        const double zp = ortho ? el : c.w;
        if (zp > zb + depth_tol) return false;
    }
    // Seen: unoccluded, at a usable angle (cos ≥ grazing_cos), on a photo pixel that is pure
    // foreground (not mixed with the backdrop, not on an occlusion edge). Grazing views are left
    // out: their samples are smeared, and hole filling from well-seen neighbours does better.
    if (d.dist[pi] < d.min_dist) return false;
    const double feather = std::min(1.0, static_cast<double>(d.dist[pi]) / static_cast<double>(cap));
    double wc = 1.0;
    for (int k = 0; k < o.cos_power; ++k) wc = wc * cs;
    out.px = px;
    out.py = py;
    out.w = wc * feather;
    // Projected area of a small patch dA: dA · cos · fx · fy · |e| / z³ (perspective, z = c.w) or
    // dA · cos · fx · fy (orthographic); dA is the texel's, common to every view, and left out.
    const double fxy = std::fabs((d.proj[0][0] * (0.5 * W)) * (d.proj[1][1] * (0.5 * H)));
    out.area = projected_texel_area(cs, fxy, el, c.w, ortho);
    return true;
}

// ⌊w · 65535 + 0.5⌋, at least 1.
std::uint32_t quantise_weight(double w) {
    return std::max<std::uint32_t>(1u, static_cast<std::uint32_t>(std::floor((w * static_cast<double>(kWeightOne)) + 0.5)));
}

// Where every view sees texel (x, y): false when the texel has no triangle or no geometry.
bool locate_texel(const Mesh& mesh, const std::vector<glm::dvec3>& normals, const UvAtlas& atlas,
                  const std::vector<ViewData>& views, const BakeOptions& o, double depth_tol, int cap, int x, int y,
                  double inv_T, TexelPoint& tp, ViewHit* hit, bool* seen) {
    const int T = o.texture_size;
    const std::size_t ti = static_cast<std::size_t>(y) * T + x;
    const std::uint32_t tri = atlas.texel_tri[ti];
    if (tri == kNoIndex) return false;
    if (!texel_point(mesh, normals, mesh.triangles[tri], atlas.copies[atlas.texel_copy[ti]], x, y, inv_T, tp))
        return false;
    for (std::size_t v = 0; v < views.size(); ++v)
        seen[v] = o.thesis ? views[v].part >= 0 && locate_thesis_view(*o.thesis, views[v], tp.P, cap, hit[v])
                           : locate_pinhole_view(views[v], tri, tp, o, depth_tol, cap, hit[v]);
    return true;
}

// §6.18: the registration points (every kRegStride-th texel in x and y, from kRegStride/2), their hits, and
// the flows.
constexpr int kRegStride = 4;
std::vector<ViewFlow> estimate_flows(const Mesh& mesh, const std::vector<glm::dvec3>& normals,
                                     const UvAtlas& atlas, const std::vector<ViewData>& views,
                                     const BakeOptions& o, double depth_tol, int cap, double inv_T) {
    const int T = o.texture_size;
    const std::size_t NV = views.size();
    const int G = (T - kRegStride / 2 + kRegStride - 1) / kRegStride;  // grid points per row and column
    std::vector<RegHit> hits(static_cast<std::size_t>(G) * G * NV);
    parallel_for(G, o.threads, [&](std::int64_t gy) {
        ViewHit hit[kMaxBlendLayers];
        bool seen[kMaxBlendLayers];
        for (int gx = 0; gx < G; ++gx) {
            TexelPoint tp;
            const int x = (kRegStride / 2) + kRegStride * gx, y = (kRegStride / 2) + kRegStride * static_cast<int>(gy);
            if (!locate_texel(mesh, normals, atlas, views, o, depth_tol, cap, x, y, inv_T, tp, hit, seen)) continue;
            RegHit* h = &hits[(static_cast<std::size_t>(gy) * G + gx) * NV];
            for (std::size_t v = 0; v < NV; ++v)
                if (seen[v]) h[v] = RegHit{hit[v].px, hit[v].py, quantise_weight(hit[v].w)};
        }
    });
    std::vector<const Texture*> photos;
    for (const ViewData& d : views) photos.push_back(&d.photo);
    return register_views(photos, hits, o.reference_view);
}

}  // namespace

TexelSamples sample_texels(const Mesh& mesh, const UvAtlas& atlas, const std::vector<ViewData>& views,
                           const BakeOptions& o, double depth_tol) {
    const int T = o.texture_size;
    const std::size_t NV = views.size();
    const std::size_t texels = static_cast<std::size_t>(T) * T;
    const int cap = 3 * o.feather_px;
    const std::vector<glm::dvec3> normals = vertex_normals(mesh);
    TexelSamples out;
    // The samples' 75 MB (2048², 3 views) faulted in on the loop's threads first (prefault.hpp).
    assign_prefaulted(out.samples, texels * NV, Sample{{0, 0, 0}, 0}, o.threads);
    assign_prefaulted(out.visible, texels, std::uint8_t(0), o.threads);
    out.near_split.assign(o.thesis ? texels : 0, 0);
    const double inv_T = 1.0 / static_cast<double>(T);
    if (o.registration == ViewRegistration::automatic && !o.thesis)
        out.flows = estimate_flows(mesh, normals, atlas, views, o, depth_tol, cap, inv_T);
    else
        out.flows.assign(NV, ViewFlow{});
    const PhotoReader reader(o.kernel);
    const bool footprint = o.footprint_weight && !o.thesis;
    parallel_for(T, o.threads, [&](std::int64_t row) {
        const int y = static_cast<int>(row);
        ViewHit hit[kMaxBlendLayers];
        bool seen[kMaxBlendLayers];
        for (int x = 0; x < T; ++x) {
            const std::size_t ti = static_cast<std::size_t>(y) * T + x;
            Sample* s = &out.samples[ti * NV];
            for (std::size_t v = 0; v < NV; ++v) s[v] = Sample{{0, 0, 0}, 0};
            TexelPoint tp;
            if (!locate_texel(mesh, normals, atlas, views, o, depth_tol, cap, x, y, inv_T, tp, hit, seen)) continue;
            if (o.thesis && near_split_plane(*o.thesis, tp.P)) out.near_split[ti] = 1;
            // Footprint: each view's weight × its projected texel area over the largest among the views that
            // see the texel (1 for the best-resolving view).
            double amax = 0.0;
            for (std::size_t v = 0; v < NV; ++v)
                if (seen[v]) amax = std::max(amax, hit[v].area);
            for (std::size_t v = 0; v < NV; ++v) {
                if (!seen[v]) continue;
                out.visible[ti] = 1;
                const double w = footprint && amax > 0.0 ? hit[v].w * (hit[v].area / amax) : hit[v].w;
                const ViewFlow* f = out.flows[v].identity() ? nullptr : &out.flows[v];
                s[v] = reader.read(views[v].photo, f, hit[v].px, hit[v].py, quantise_weight(w));
            }
        }
        progress_advance(o.progress);  // an atomic add: the row's bytes and the loop's split are untouched
    });
    return out;
}

}  // namespace bake
}  // namespace facetex
