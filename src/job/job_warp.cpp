// --deform warp (job_steps.hpp, SPEC.md §6.16): after the cameras and the mattes, each view's photo and matte
// are replaced by their warp (facetex/warp.hpp) that brings the photo's pins onto the template's projection of
// their points; the bake then samples the warped photos through the rigid cameras.
#include "job_steps.hpp"

#include "facetex/landmarks.hpp"
#include "facetex/progress.hpp"
#include "facetex/project.hpp"
#include "facetex/warp.hpp"

#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>

namespace facetex::job_steps {

namespace {

// The pixel of world point p through the camera's GL matrices widened to binary64 (SPEC.md §6.4's rule: sums
// left to right, px = ((x/w + 1)·0.5)·W, py = ((1 − y/w)·0.5)·H); false when w ≤ 0.
bool project_gl(const Camera& c, const glm::dvec3& p, glm::dvec2& px) {
    const glm::dmat4 V(c.view), P(c.proj);
    glm::dvec4 e, q;
    for (int r = 0; r < 4; ++r) e[r] = (((V[0][r] * p.x) + (V[1][r] * p.y)) + (V[2][r] * p.z)) + V[3][r];
    for (int r = 0; r < 4; ++r) q[r] = (((P[0][r] * e.x) + (P[1][r] * e.y)) + (P[2][r] * e.z)) + (P[3][r] * e.w);
    if (!(q.w > 0.0)) return false;
    px = glm::dvec2((((q.x / q.w) + 1.0) * 0.5) * c.width, ((1.0 - (q.y / q.w)) * 0.5) * c.height);
    return true;
}

}  // namespace

double silhouette_iou(const Image& matte, const Image& sil) {
    std::uint64_t both = 0, either = 0;
    const std::size_t n = std::min(matte.data.size(), sil.data.size());
    for (std::size_t i = 0; i < n; ++i) {
        const bool a = matte.data[i] >= 128, b = sil.data[i] != 0;
        both += a && b;
        either += a || b;
    }
    return either ? static_cast<double>(both) / static_cast<double>(either) : 1.0;
}

Result<Image> mesh_silhouette(const Mesh& mesh, const Camera& camera, int threads) {
    Framebuffer fb(camera.width, camera.height);
    if (Status st = render(mesh, coverage_render_params(camera, threads), fb); !st) return st.error();
    Image sil(fb.width(), fb.height(), 1);
    for (std::size_t i = 0; i < sil.data.size(); ++i) sil.data[i] = fb.triangle_id[i] != kNoIndex ? 255 : 0;
    return sil;
}

Result<JobWarp> warp_views(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views,
                           Progress* progress) {
    if (job.align != AlignMode::landmarks || job.landmarks_path.empty())
        return Error("--deform warp needs pins: --align landmarks --landmarks L.json");
    // The pins as the camera fit resolved them (the same file, map and rules: job_cameras.cpp).
    auto doc = load_json(job.landmarks_path);
    if (!doc) return doc.error();
    auto pf = landmark_file_from_json(*doc, job.landmarks_path);
    if (!pf) return pf.error();
    std::optional<MeshLandmarkMap> map;
    if (pins_need_map(*pf) && !job.mesh_landmarks_path.empty()) {
        auto m = load_mesh_landmarks(job.mesh_landmarks_path);
        if (!m) return m.error();
        map = std::move(*m);
    }
    const WarpParams params;
    const std::size_t NV = views.size();
    std::vector<std::vector<glm::dvec2>> tpl(NV), photo(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        const LandmarkView* found = nullptr;
        for (const auto& l : pf->views)
            if (l.name == views[v].name) found = &l;
        if (!found) return Error(job.landmarks_path, "no landmarks for view \"" + views[v].name + "\"");
        auto rv = resolve_pins(*pf, *found, mesh, map ? &*map : nullptr, job.landmarks_path, job.mesh_landmarks_path,
                               views[v].photo.width, views[v].photo.height);
        if (!rv) return rv.error();
        for (const ResolvedPin& p : rv->pins) {
            glm::dvec2 q;
            if (!project_gl(views[v].camera, p.world, q)) continue;  // behind the fitted camera: no control point
            tpl[v].push_back(q);
            photo[v].push_back(p.pixel);
        }
    }
    JobWarp jw;
    for (const BakeView& bv : views) jw.before.push_back(bv.photo);
    std::vector<PhotoWarpResult>& res = jw.views;
    res.resize(NV);
    jw.silhouette.resize(NV);
    jw.matte_before.resize(NV);
    std::vector<std::function<Status()>> tasks;
    if (progress) progress->begin("warp", std::max<std::int64_t>(1, static_cast<std::int64_t>(NV)));
    for (std::size_t v = 0; v < NV; ++v)
        tasks.push_back([&, v]() -> Status {
            // The template's silhouette in this view (its coverage through the camera, §5): the matched
            // contour rule's target, and the matte's measure before and after.
            const bool matched = params.contour == ContourRule::matched && !warp_is_identity(tpl[v], photo[v], params);
            auto silr = mesh_silhouette(mesh, views[v].camera, 1);
            if (!silr) return silr.error();
            Image sil = std::move(*silr);
            jw.matte_before[v] = views[v].matte;
            auto r = warp_photo(views[v].photo, views[v].matte, matched ? &sil : nullptr,
                                tpl[v], photo[v], params);
            jw.silhouette[v] = std::move(sil);
            if (!r) return Error("--deform warp: view \"" + views[v].name + "\": " + r.error().message);
            res[v] = *r;
            progress_advance(progress);  // an atomic add: which task ends first changes no event
            return Status::success();
        });
    if (Status s = run_tasks(tasks, job.threads); !s) return s.error();

    Json out = Json::object();
    out.set("mode", Json::string("warp"));
    out.set("lambda", num(params.lambda));
    out.set("grid_cells", num(params.grid_cells));
    out.set("contour_lines", num(params.contour_lines));
    Json vj = Json::array();
    for (std::size_t v = 0; v < NV; ++v) {
        Json j = Json::object();
        j.set("view", Json::string(views[v].name));
        j.set("warped", Json::boolean(res[v].warped));
        j.set("pins", num(res[v].pins));
        j.set("anchors", num(res[v].anchors));
        j.set("control_points", num(res[v].pins + res[v].anchors));
        j.set("pin_rms_before_px", num(res[v].rms_before_px));
        j.set("pin_rms_after_px", num(res[v].rms_after_px));
        j.set("grid_cell_px", num(res[v].grid_cell_px));
        j.set("max_displacement_px", num(res[v].max_displacement_px));
        j.set("silhouette_iou_before", num(silhouette_iou(jw.matte_before[v], jw.silhouette[v])));
        j.set("silhouette_iou_after", num(silhouette_iou(views[v].matte, jw.silhouette[v])));
        vj.push(j);
    }
    out.set("views", vj);
    jw.json = std::move(out);
    jw.template_px = std::move(tpl);
    jw.photo_px = std::move(photo);
    return jw;
}

namespace {

void put(Image& img, int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::uint8_t* p = &img.data[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
}

// A straight line from a to b, one dot per step of at most 1/2 px (positions floored).
void line(Image& img, glm::dvec2 a, glm::dvec2 b, std::uint8_t r, std::uint8_t g, std::uint8_t bl) {
    const double len = std::sqrt(((b.x - a.x) * (b.x - a.x)) + ((b.y - a.y) * (b.y - a.y)));
    const int n = static_cast<int>(len * 2.0) + 1;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / double(n);
        put(img, static_cast<int>(std::floor(a.x + (b.x - a.x) * t)), static_cast<int>(std::floor(a.y + (b.y - a.y) * t)),
            r, g, bl);
    }
}

}  // namespace

Status write_warp_figures(const OutputDir& stage, const std::vector<BakeView>& views, JobWarp& warp) {
    Json names = Json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
        Image img = warp.before[v];
        if (img.channels != 3) continue;
        const PhotoWarpResult& r = warp.views[v];
        const int W = img.width, H = img.height;
        // The template frame's grid lines x = 32k and y = 32k, each point x drawn where the photo is read: x + d(x).
        if (r.warped)
            for (int k = 0; k * 32 <= W || k * 32 <= H; ++k)
                for (int t = 0; t < 2 * (W > H ? W : H); ++t) {
                    const double s = t * 0.5;
                    for (int axis = 0; axis < 2; ++axis) {
                        const glm::dvec2 x = axis == 0 ? glm::dvec2(32.0 * k, s) : glm::dvec2(s, 32.0 * k);
                        if (x.x > W || x.y > H) continue;
                        const glm::dvec2 d = grid_displacement(r.grid, x);
                        put(img, static_cast<int>(std::floor(x.x + d.x)), static_cast<int>(std::floor(x.y + d.y)), 255,
                            220, 0);
                    }
                }
        for (std::size_t i = 0; i < warp.template_px[v].size(); ++i) {
            const glm::dvec2 q = warp.template_px[v][i], p = warp.photo_px[v][i];
            line(img, q, p, 255, 255, 255);
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    put(img, static_cast<int>(std::floor(q.x)) + dx, static_cast<int>(std::floor(q.y)) + dy, 0, 200, 0);
                    put(img, static_cast<int>(std::floor(p.x)) + dx, static_cast<int>(std::floor(p.y)) + dy, 230, 0, 0);
                }
        }
        const std::string name = "warp_" + views[v].name + ".png";
        if (Status s = save_png(stage.path("figures/" + name), img.view()); !s) return s;
        names.push(Json::string("figures/" + name));
        // The matte before | after the warp against the template's silhouette.
        const Image& sil = warp.silhouette[v];
        if (sil.width != W || sil.height != H) continue;
        Image m(2 * W, H, 3);
        for (int half = 0; half < 2; ++half) {
            const Image& matte = half == 0 ? warp.matte_before[v] : views[v].matte;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const std::size_t i = std::size_t(y) * std::size_t(W) + std::size_t(x);
                    const bool a = matte.data[i] >= 128, b = sil.data[i] != 0;
                    put(m, half * W + x, y, a && b ? 255 : (b ? 230 : 0), a && b ? 255 : (a ? 200 : 0),
                        a && b ? 255 : (a ? 230 : 0));
                }
        }
        const std::string mname = "warp_matte_" + views[v].name + ".png";
        if (Status s = save_png(stage.path("figures/" + mname), m.view()); !s) return s;
        names.push(Json::string("figures/" + mname));
    }
    warp.json.set("figures", names);
    return Status::success();
}

}  // namespace facetex::job_steps
