// The texturing job (facetex/texture_job.hpp): OUTDIR and inputs validated first, everything written into a
// staging directory, which replaces OUTDIR only when complete (io.hpp OutputDir).
#include "facetex/texture_job.hpp"

#include "facetex/blend.hpp"
#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/parallel.hpp"
#include "facetex/project.hpp"
#include "facetex/raster.hpp"
#include "facetex/segment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace facetex {

namespace {

std::uint64_t peak_rss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024ull;
    return 0;
}

// An OUTDIR written by facetex texture before output markers existed (io.hpp OutputDir): report.json names
// its renders and figures; with the fixed files that is everything it wrote.
std::optional<std::vector<std::string>> unmarked_texture_output(const std::string& dir) {
    auto rep = load_json(dir + "/report.json");
    if (!rep) return std::nullopt;
    const Json* version = rep->find("facetex_version");
    const Json* job = rep->find("job");
    const Json* renders = rep->find("renders");
    const Json* figures = rep->find("figures");
    if (!version || !version->is_string() || !job || !job->is_object() || !renders || !renders->is_array() ||
        !figures || !figures->is_array())
        return std::nullopt;
    std::vector<std::string> files = {"model.obj", "model.mtl", "texture.png", "report.json", "renders/", "figures/"};
    for (const Json* list : {renders, figures})
        for (const Json& f : list->items()) {
            if (!f.is_string()) return std::nullopt;
            const std::string& n = f.as_string();
            if (n.rfind("renders/", 0) != 0 && n.rfind("figures/", 0) != 0) return std::nullopt;
            files.push_back(n);
        }
    return files;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Json num(double v) { return Json::number(v); }

Json vec_json(const std::vector<double>& v) {
    Json a = Json::array();
    for (double x : v) a.push(num(x));
    return a;
}

// 4x4 determinant in binary64 (cofactor expansion, fixed order) to reject singular camera matrices.
double det4(const glm::mat4& m32) {
    const glm::dmat4 m(m32);
    auto det3 = [&](int c0, int c1, int c2, int r0, int r1, int r2) {
        return (m[c0][r0] * ((m[c1][r1] * m[c2][r2]) - (m[c2][r1] * m[c1][r2]))) -
               (m[c1][r0] * ((m[c0][r1] * m[c2][r2]) - (m[c2][r1] * m[c0][r2]))) +
               (m[c2][r0] * ((m[c0][r1] * m[c1][r2]) - (m[c1][r1] * m[c0][r2])));
    };
    return (((m[0][0] * det3(1, 2, 3, 1, 2, 3)) - (m[1][0] * det3(0, 2, 3, 1, 2, 3))) +
            (m[2][0] * det3(0, 1, 3, 1, 2, 3))) -
           (m[3][0] * det3(0, 1, 2, 1, 2, 3));
}

Image rgba_to_rgb(const Image& img) {
    Image out(img.width, img.height, 3);
    for (std::size_t i = 0, n = static_cast<std::size_t>(img.width) * img.height; i < n; ++i)
        for (int k = 0; k < 3; ++k) out.data[i * 3 + static_cast<std::size_t>(k)] = img.data[i * static_cast<std::size_t>(img.channels) + static_cast<std::size_t>(k)];
    return out;
}

// A fresh transparent framebuffer of the camera's size with the mesh drawn by draw_textured().
Result<Framebuffer> render_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, int threads,
                                    bool wireframe = false) {
    Framebuffer fb(cam.width, cam.height, Rgba8{0, 0, 0, 0});
    Status st = draw_textured(mesh, tex, cam, fb, threads, wireframe);
    if (!st) return st.error();
    return fb;
}

struct TruthView {
    std::string name, file, mask;
    double yaw = 0.0;
    Camera camera;
};

Result<std::vector<TruthView>> load_truth(const std::string& dir) {
    const std::string path = dir + "/truth_cameras.json";
    auto doc = load_json(path);
    if (!doc) return doc.error();
    auto cams = parse_cameras(*doc, path);
    if (!cams) return cams.error();
    const Json* views = doc->find("views");
    if (!views || !views->is_array() || views->size() != cams->size())
        return Error(path, "expected a \"views\" array with file and mask names");
    std::vector<TruthView> out;
    for (std::size_t i = 0; i < views->size(); ++i) {
        const Json& v = (*views)[i];
        const Json* f = v.find("file");
        const Json* m = v.find("mask");
        const Json* y = v.find("yaw_deg");
        if (!f || !f->is_string() || !m || !m->is_string())
            return Error(path, v.line, v.column, "truth view needs \"file\" and \"mask\" strings");
        TruthView t;
        t.name = (*cams)[i].name;
        t.file = dir + "/" + f->as_string();
        t.mask = dir + "/" + m->as_string();
        t.yaw = (y && y->is_number()) ? y->as_number() : 0.0;
        t.camera = (*cams)[i];
        out.push_back(std::move(t));
    }
    return out;
}

// PSNR of a textured render against each truth view (inside the truth mask eroded by 1 px).
Result<Json> evaluate_truth(const Mesh& mesh, const Texture& tex, const std::vector<TruthView>& truth, int threads,
                            ErrorStats& pooled_30, const std::string& label) {
    Json views = Json::array();
    for (const TruthView& t : truth) {
        auto img = load_image(t.file, 3);
        if (!img) return img.error();
        auto mask = load_image(t.mask, 1);
        if (!mask) return mask.error();
        if (img->width != t.camera.width || img->height != t.camera.height || mask->width != img->width ||
            mask->height != img->height)
            return Error(t.file, "truth image and mask must match the camera size");
        auto fb = render_textured(mesh, tex, t.camera, threads);
        if (!fb) return fb.error();
        Image r = rgba_to_rgb(fb->color);
        Image m = erode_mask(*mask, 1);
        ErrorStats s = error_stats(r.view(), img->view(), m.view(), 3);
        if (std::fabs(t.yaw) <= 30.0 + 1e-9) pooled_30.add(s);
        Json j = Json::object();
        j.set("name", Json::string(t.name));
        j.set("yaw_deg", num(t.yaw));
        j.set("pixels", num(static_cast<double>(s.pixels)));
        j.set("psnr_db", std::isfinite(s.psnr(3)) ? num(s.psnr(3)) : Json::string("inf"));
        j.set("mae", num(s.mae(3)));
        j.set("share_off_by_10", num(s.pixels ? static_cast<double>(s.off_by_10) / static_cast<double>(s.pixels) : 0.0));
        j.set("what", Json::string(label));
        views.push(j);
    }
    return views;
}


}  // namespace

Result<Json> run_texture_job(const TextureJob& job, OutputDirOutcome* outcome) {
    using clock = std::chrono::steady_clock;
    const auto t_start = clock::now();
    Json timings = Json::object();
    const int threads = job.threads;
    const std::size_t NV = job.photo_paths.size();
    if (NV == 0) return Error("no photos given");
    if (job.view_names.size() != NV) return Error("internal: view names and photos differ in count");
    if (!job.matte_paths.empty() && job.matte_paths.size() != NV) return Error("give a matte for every photo or none");
    if (job.out_dir.empty()) return Error("no output directory given (-o OUTDIR)");
    OutputDirOptions oo;
    oo.generator = "facetex texture";
    oo.force = job.force;
    oo.unmarked_files = unmarked_texture_output;
    OutputDir stage(job.out_dir, oo);
    // OUTDIR first, before any work: refused, nothing is read. A job with on_prepared (the viewer) may
    // write nothing; commit() inspects OUTDIR again in any case.
    if (!job.on_prepared) {
        Status s = stage.check();
        if (!s) return s.error();
    }

    // ---- inputs (all validated before anything is written) ----
    auto t0 = clock::now();
    auto mesh_r = load_obj(job.mesh_path);
    if (!mesh_r) return mesh_r.error();
    Mesh mesh = std::move(*mesh_r);
    if (mesh.triangles.empty()) return Error(job.mesh_path, "mesh has no faces");
    timings.set("load_mesh_s", num(seconds_since(t0)));

    t0 = clock::now();
    std::vector<BakeView> views(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        views[v].name = job.view_names[v];
        auto img = load_image(job.photo_paths[v], 3);
        if (!img) return img.error();
        views[v].photo = std::move(*img);
        if (v > 0 && (views[v].photo.width != views[0].photo.width || views[v].photo.height != views[0].photo.height))
            return Error(job.photo_paths[v], "photo is " + std::to_string(views[v].photo.width) + "x" +
                                                 std::to_string(views[v].photo.height) + " but " + job.photo_paths[0] +
                                                 " is " + std::to_string(views[0].photo.width) + "x" +
                                                 std::to_string(views[0].photo.height) + ": photos must have one size");
    }
    std::vector<Camera> fitted;
    Json align_json = Json::object();
    align_json.set("mode", Json::string(job.align));
    if (job.align == "landmarks") {
        // Each photo's camera from >= 6 landmarks: normalised DLT + Levenberg–Marquardt (project.hpp), then
        // the OpenGL matrices of that pinhole camera (near/far from the mesh's bounding sphere).
        if (job.landmarks_path.empty()) return Error("--align landmarks needs --landmarks L.json");
        auto doc = load_json(job.landmarks_path);
        if (!doc) return doc.error();
        auto lv = landmarks_from_json(*doc, job.landmarks_path);
        if (!lv) return lv.error();
        glm::dvec3 lo(1e300), hi(-1e300);
        for (const auto& p : mesh.positions) {
            lo = glm::min(lo, glm::dvec3(p));
            hi = glm::max(hi, glm::dvec3(p));
        }
        const glm::dvec3 centre = (lo + hi) * 0.5, half = (hi - lo) * 0.5;
        const double radius = std::sqrt(((half.x * half.x) + (half.y * half.y)) + (half.z * half.z));
        Json per = Json::array();
        for (std::size_t v = 0; v < NV; ++v) {
            const LandmarkView* found = nullptr;
            for (const auto& l : *lv)
                if (l.name == views[v].name) found = &l;
            if (!found) return Error(job.landmarks_path, "no landmarks for view \"" + views[v].name + "\"");
            LandmarkFitOptions fo;
            fo.width = views[v].photo.width;
            fo.height = views[v].photo.height;
            auto fit = fit_camera_landmarks(mesh, found->points, fo);
            if (!fit) return Error(job.landmarks_path, "view \"" + views[v].name + "\": " + fit.error().message);
            const PinholeCamera& pc = fit->camera;
            Camera c;
            c.name = views[v].name;
            c.width = pc.width;
            c.height = pc.height;
            double vm[16];
            pinhole_to_gl_view(pc, vm);
            for (int i = 0; i < 16; ++i) c.view[i / 4][i % 4] = static_cast<float>(vm[i]);
            // Distance of the mesh centre along the optical axis bounds near and far.
            const double zc = -((((pc.R[2][0] * centre.x) + (pc.R[2][1] * centre.y)) + (pc.R[2][2] * centre.z)) + pc.t[2]);
            const double n = std::max(zc - (1.5 * radius), zc / 100.0), f = zc + (1.5 * radius);
            const double W = pc.width, H = pc.height;
            glm::dmat4 P(0.0);
            P[0][0] = (2.0 * pc.fx) / W;
            P[1][1] = (2.0 * pc.fy) / H;
            P[2][0] = 1.0 - ((2.0 * pc.cx) / W);
            P[2][1] = ((2.0 * pc.cy) / H) - 1.0;
            P[2][2] = -((f + n) / (f - n));
            P[2][3] = -1.0;
            P[3][2] = -((2.0 * f * n) / (f - n));
            c.proj = glm::mat4(P);
            fitted.push_back(c);
            Json j = Json::object();
            j.set("view", Json::string(views[v].name));
            j.set("landmarks", num(static_cast<double>(found->points.size())));
            j.set("rms_px", num(fit->rms_px));
            j.set("dlt_rms_px", num(fit->dlt_rms_px));
            j.set("focal_px", num(pc.fx));
            per.push(j);
        }
        align_json.set("views", per);
    } else if (job.align == "silhouette") {
        // Cameras come from the mattes, after segmentation; placeholders of the photo size until then.
        for (std::size_t v = 0; v < NV; ++v) {
            Camera c = orbit_camera(glm::vec3(-1.0f), glm::vec3(1.0f), 0.0, 0.0, 0.0, 30.0, views[v].photo.width,
                                    views[v].photo.height);
            c.name = views[v].name;
            fitted.push_back(c);
        }
    } else if (job.align != "none") {
        return Error("unknown --align '" + job.align + "'");
    }
    if (job.align == "none" && job.cameras_path.empty()) return Error("no cameras given (--cameras C.json, or --align landmarks)");
    auto cams = job.align == "none" ? load_cameras(job.cameras_path) : Result<std::vector<Camera>>(fitted);
    if (!cams) return cams.error();
    // Capture files state each photo's exposure ("gain"); the report sets the recovered one beside it.
    std::vector<double> file_gain(NV, 0.0);
    if (job.align == "none")
        if (auto doc = load_json(job.cameras_path); doc)
            if (const Json* vs = doc->find("views"); vs && vs->is_array())
                for (const Json& vj : vs->items()) {
                    const Json* n = vj.find("name");
                    const Json* g = vj.find("gain");
                    if (!n || !n->is_string() || !g || !g->is_number()) continue;
                    for (std::size_t v = 0; v < NV; ++v)
                        if (views[v].name == n->as_string()) file_gain[v] = g->as_number();
                }
    for (std::size_t v = 0; v < NV; ++v) {
        const Camera* found = nullptr;
        for (const Camera& c : *cams)
            if (c.name == views[v].name) found = &c;
        if (!found && cams->size() == NV) found = &(*cams)[v];
        if (!found) return Error(job.cameras_path, "no camera named \"" + views[v].name + "\"");
        if (det4(found->view) == 0.0 || det4(found->proj) == 0.0)
            return Error(job.cameras_path, "camera \"" + views[v].name + "\" has a singular view or projection matrix");
        if (found->width != views[v].photo.width || found->height != views[v].photo.height)
            return Error(job.cameras_path, "camera \"" + views[v].name + "\" is " + std::to_string(found->width) + "x" +
                                               std::to_string(found->height) + " but its photo is " +
                                               std::to_string(views[v].photo.width) + "x" +
                                               std::to_string(views[v].photo.height));
        views[v].camera = *found;
    }
    std::vector<TruthView> truth;
    if (!job.truth_dir.empty()) {
        auto t = load_truth(job.truth_dir);
        if (!t) return t.error();
        truth = std::move(*t);
    }
    Texture truth_texture;
    if (!job.truth_texture_path.empty()) {
        auto img = load_image(job.truth_texture_path);
        if (!img) return img.error();
        truth_texture = make_texture(img->view());
    }
    timings.set("load_photos_s", num(seconds_since(t0)));

    // ---- 1. segmentation ----
    t0 = clock::now();
    Json seg_json = Json::array();
    std::vector<Image> cutouts(NV), originals(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        Json sj = Json::object();
        sj.set("view", Json::string(views[v].name));
        if (!job.matte_paths.empty()) {
            auto m = load_image(job.matte_paths[v], 1);
            if (!m) return m.error();
            if (m->width != views[v].photo.width || m->height != views[v].photo.height)
                return Error(job.matte_paths[v], "matte size differs from its photo");
            views[v].matte = std::move(*m);
            sj.set("matte", Json::string("given: " + job.matte_paths[v]));
        } else {
            SegmentOptions so;
            so.despill = job.despill;
            so.threads = threads;
            auto s = segment_green_screen(views[v].photo.view(), so);
            if (!s) return Error(job.photo_paths[v], s.error().message);
            views[v].matte = std::move(s->matte);
            if (job.despill && !s->cutout.empty()) {
                // Sample the despilled colours (the cut-out's RGB) so no key colour reaches the texture.
                originals[v] = std::move(views[v].photo);
                views[v].photo = rgba_to_rgb(s->cutout);
            }
            cutouts[v] = std::move(s->cutout);
            const SegmentReport& r = s->report;
            Json key = Json::array();
            for (int k = 0; k < 3; ++k) key.push(num(r.key[static_cast<std::size_t>(k)]));
            sj.set("key_rgb", key);
            sj.set("method", Json::string(to_string(r.method)));
            sj.set("measure", Json::string(to_string(r.measure)));
            sj.set("threshold", num(r.threshold));
            sj.set("foreground_fraction", num(r.foreground_fraction));
            sj.set("components", num(r.components));
        }
        seg_json.push(sj);
    }
    timings.set("segment_s", num(seconds_since(t0)));

    if (job.align == "silhouette") {
        t0 = clock::now();
        Json per = Json::array();
        // With --search-fov every photo first searches its own field of view; the photos share one lens,
        // so the median of those is then fixed for the final fit of every photo (a frontal bust alone
        // separates focal length from distance poorly).
        double fovy = job.fovy_deg;
        if (job.search_fov) {
            std::vector<double> found;
            for (std::size_t v = 0; v < NV; ++v) {
                SilhouetteOptions so;
                so.yaw_deg = views[v].name == "left" ? -45.0 : (views[v].name == "right" ? 45.0 : 0.0);
                so.fovy_deg = job.fovy_deg;
                so.search_fov = true;
                so.threads = threads;
                auto fit = align_silhouette(mesh, views[v].matte, so);
                if (!fit) return Error(job.photo_paths[v], fit.error().message);
                found.push_back(fit->fovy_deg);
            }
            std::sort(found.begin(), found.end());
            fovy = found.size() % 2 ? found[found.size() / 2] : 0.5 * (found[found.size() / 2 - 1] + found[found.size() / 2]);
            align_json.set("fovy_per_photo_search", vec_json(found));
        }
        for (std::size_t v = 0; v < NV; ++v) {
            SilhouetteOptions so;
            so.yaw_deg = views[v].name == "left" ? -45.0 : (views[v].name == "right" ? 45.0 : 0.0);
            so.fovy_deg = fovy;
            so.search_fov = false;
            so.threads = threads;
            auto fit = align_silhouette(mesh, views[v].matte, so);
            if (!fit) return Error(job.photo_paths[v], fit.error().message);
            views[v].camera = fit->camera;
            views[v].camera.name = views[v].name;
            Json j = Json::object();
            j.set("view", Json::string(views[v].name));
            j.set("iou", num(fit->iou));
            j.set("yaw_deg", num(fit->yaw_deg));
            j.set("pitch_deg", num(fit->pitch_deg));
            j.set("roll_deg", num(fit->roll_deg));
            j.set("distance", num(fit->distance));
            j.set("fovy_deg", num(fit->fovy_deg));
            j.set("evaluations", num(fit->evaluations));
            per.push(j);
        }
        align_json.set("views", per);
        timings.set("align_s", num(seconds_since(t0)));
    }

    // ---- 2. parametrization: the mesh's UVs or a cylindrical unwrap; cameras or the thesis' projection ----
    t0 = clock::now();
    Json param_json = Json::object();
    param_json.set("method", Json::string(job.method));
    param_json.set("uv", Json::string(job.uv));
    // The ground-truth texture belongs to the mesh's own UVs, whatever atlas the result uses.
    const Mesh source_mesh = mesh;
    if (job.uv == "cylindrical") {
        auto cs = cylindrical_unwrap(mesh);
        if (!cs) return Error(job.mesh_path, cs.error().message);
        param_json.set("cylindrical_seam_triangles", num(static_cast<double>(cs->seam_triangles)));
    } else if (job.uv != "mesh" && job.uv != "charts") {
        return Error("unknown --uv '" + job.uv + "'");
    }
    ThesisBake thesis;
    BakeOptions bo = job.bake;
    bo.threads = threads;
    bool has_maps = false;
    if (job.method == "thesis" || job.uv == "charts") {
        if (!job.config_path.empty()) {
            auto doc = load_json(job.config_path);
            if (!doc) return doc.error();
            auto tp = thesis_params_from_json(*doc, job.config_path);
            if (!tp) return tp.error();
            thesis.params = *tp;
            has_maps = doc->find("views") != nullptr;
        }
        auto tr = thesis_parametrize(mesh, thesis.params);
        if (!tr) return Error(job.mesh_path, tr.error().message);
        thesis.result = std::move(*tr);
    }
    if (job.uv == "charts") thesis_chart_uvs(thesis.result, mesh);
    if (job.method == "thesis") {
        static const char* part_view[3] = {"left", "front", "right"};
        Json fits = Json::array();
        for (int k = 0; k < 3; ++k) {
            thesis.view_of_part[static_cast<std::size_t>(k)] = -1;
            for (std::size_t v = 0; v < NV; ++v)
                if (views[v].name == part_view[k]) thesis.view_of_part[static_cast<std::size_t>(k)] = static_cast<int>(v);
            if (thesis.view_of_part[static_cast<std::size_t>(k)] < 0)
                return Error(std::string("--method thesis needs a photo for the ") + thesis_part_name(static_cast<ThesisPart>(k)) +
                             " part (--" + part_view[k] + ")");
            const ThesisPartMesh& pm = thesis.result.parts[static_cast<std::size_t>(k)];
            std::array<double, 4>& a = thesis.affine[static_cast<std::size_t>(k)];
            Json f = Json::object();
            f.set("part", Json::string(thesis_part_name(static_cast<ThesisPart>(k))));
            f.set("triangles", num(static_cast<double>(pm.triangles.size())));
            if (pm.vertices.empty()) {
                a = {1.0, 0.0, 1.0, 0.0};
                fits.push(f);
                continue;
            }
            ThesisViewMap m = thesis.params.map[k];
            if (has_maps) {
                f.set("map", Json::string("given"));
            } else {
                // Fitted: the per-view map that best sends the part's unit square onto the part's projection by
                // its photo's camera (least squares, thesis_fit_view_map).
                const Camera& cam = views[static_cast<std::size_t>(thesis.view_of_part[static_cast<std::size_t>(k)])].camera;
                const glm::dmat4 V(cam.view), P(cam.proj);
                std::vector<glm::dvec2> unit, pixels;
                for (std::size_t i = 0; i < pm.vertices.size(); ++i) {
                    const glm::dvec3 p(mesh.positions[pm.vertices[i]]);
                    glm::dvec4 e, c;
                    for (int r = 0; r < 4; ++r) e[r] = (((V[0][r] * p.x) + (V[1][r] * p.y)) + (V[2][r] * p.z)) + V[3][r];
                    for (int r = 0; r < 4; ++r) c[r] = (((P[0][r] * e.x) + (P[1][r] * e.y)) + (P[2][r] * e.z)) + (P[3][r] * e.w);
                    if (!(c.w > 0.0)) continue;
                    unit.push_back(pm.unit[i]);
                    pixels.push_back(glm::dvec2((((c.x / c.w) + 1.0) * 0.5) * cam.width, ((1.0 - (c.y / c.w)) * 0.5) * cam.height));
                }
                auto fm = thesis_fit_view_map(unit, pixels);
                if (!fm) return Error(job.cameras_path, std::string("thesis: cannot fit the ") + thesis_part_name(static_cast<ThesisPart>(k)) + " part's view map: " + fm.error().message);
                m = *fm;
                double e2 = 0.0;
                for (std::size_t i = 0; i < unit.size(); ++i) {
                    const double dx = (m.offset_x + (unit[i].x * m.scale_x)) - pixels[i].x;
                    const double dy = (m.offset_y + ((1.0 - unit[i].y) * m.scale_y)) - pixels[i].y;
                    e2 += (dx * dx) + (dy * dy);
                }
                f.set("map", Json::string("fitted to the camera"));
                f.set("fit_rms_px", num(std::sqrt(e2 / static_cast<double>(unit.size()))));
            }
            // Compose step 5 (planar → unit, SPEC §3.1) with the view map into one affine map of (xp, yp).
            const double w = pm.planar_max[0] - pm.planar_min[0], h = pm.planar_max[1] - pm.planar_min[1];
            const double s = std::max(w, h);
            const double dx = thesis.params.keep_aspect ? s : w, dy = thesis.params.keep_aspect ? s : h;
            const double ox = thesis.params.keep_aspect ? (s - w) * 0.5 : 0.0, oy = thesis.params.keep_aspect ? (s - h) * 0.5 : 0.0;
            a[0] = m.scale_x / dx;
            a[1] = m.offset_x + (m.scale_x * ((ox - pm.planar_min[0]) / dx));
            a[2] = -(m.scale_y / dy);
            a[3] = m.offset_y + (m.scale_y * (1.0 - ((oy - pm.planar_min[1]) / dy)));
            Json mj = Json::object();
            mj.set("scale", vec_json({m.scale_x, m.scale_y}));
            mj.set("offset", vec_json({m.offset_x, m.offset_y}));
            f.set("view_map", mj);
            fits.push(f);
        }
        param_json.set("face_min", num(thesis.result.face_min));
        param_json.set("face_max", num(thesis.result.face_max));
        param_json.set("parts", fits);
        bo.thesis = &thesis;
    } else if (job.method != "pinhole") {
        return Error("unknown --method '" + job.method + "'");
    }
    timings.set("parametrize_s", num(seconds_since(t0)));

    // ---- 3-8. bake ----
    t0 = clock::now();
    if (bo.reference_view < 0 && job.gain_reference.empty()) {
        for (std::size_t v = 0; v < NV; ++v)
            if (views[v].name == "front") bo.reference_view = static_cast<int>(v);
    } else if (!job.gain_reference.empty() && job.gain_reference != "none") {
        for (std::size_t v = 0; v < NV; ++v)
            if (views[v].name == job.gain_reference) bo.reference_view = static_cast<int>(v);
        if (bo.reference_view < 0) return Error("--gain-reference: no view named \"" + job.gain_reference + "\"");
    }
    auto cache = prepare_bake(mesh, views, bo);
    if (!cache) return cache.error();
    if (job.on_prepared && !job.on_prepared(PreparedBake{mesh, views, bo, **cache})) return Json::null();
    auto baked = finish_bake(**cache, bo);
    if (!baked) return baked.error();
    timings.set("bake_s", num(seconds_since(t0)));
    const BakeResult& B = *baked;
    const int R_levels = B.report.blend_levels;

    // ---- outputs into the staging directory ----
    t0 = clock::now();
    Status st = stage.stage();
    for (const char* sub : {"renders", "figures"})
        if (st) st = make_directories(stage.path(sub));
    if (!st) return st.error();
    st = save_png(stage.path("texture.png"), B.texture.view());
    if (!st) return st.error();
    Mesh out_mesh = mesh;
    Material mat;
    mat.name = "facetex";
    mat.Kd = glm::vec3(1.0f, 1.0f, 1.0f);
    mat.has_Kd = true;
    mat.illum = 1;
    mat.maps.emplace_back("map_Kd", "texture.png");
    out_mesh.materials = {mat};
    for (Triangle& t : out_mesh.triangles) t.material = 0;
    ObjWriteOptions wo;
    wo.mtl_name = "model.mtl";
    st = write_obj(stage.path("model.obj"), out_mesh, wo);
    if (!st) return st.error();

    const Texture tex = make_texture(B.texture.view());
    Json renders = Json::array();
    for (std::size_t v = 0; v < NV; ++v) {
        auto fb = render_textured(mesh, tex, views[v].camera, threads);
        if (!fb) return fb.error();
        const std::string name = "renders/view_" + views[v].name + ".png";
        st = save_png(stage.path(name), fb->color.view());
        if (!st) return st.error();
        renders.push(Json::string(name));
    }
    glm::vec3 bmin(1e30f), bmax(-1e30f);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, p);
        bmax = glm::max(bmax, p);
    }
    for (int i = 0; i < job.turntable; ++i) {
        const double yaw = -180.0 + (360.0 * i) / job.turntable;
        Camera c = orbit_camera(bmin, bmax, yaw, 0.0, 0.0, 30.0, job.render_size, job.render_size);
        auto fb = render_textured(mesh, tex, c, threads);
        if (!fb) return fb.error();
        char name[64];
        std::snprintf(name, sizeof name, "renders/turntable_%02d.png", i);
        st = save_png(stage.path(name), fb->color.view());
        if (!st) return st.error();
        renders.push(Json::string(name));
    }
    timings.set("renders_s", num(seconds_since(t0)));

    // ---- truth evaluation ----
    t0 = clock::now();
    Json truth_json = Json::null();
    if (!truth.empty()) {
        truth_json = Json::object();
        ErrorStats pooled;
        auto per_view = evaluate_truth(mesh, tex, truth, threads, pooled, "result");
        if (!per_view) return per_view.error();
        truth_json.set("views", *per_view);
        truth_json.set("pooled_psnr_db_yaw_pm30", std::isfinite(pooled.psnr(3)) ? num(pooled.psnr(3)) : Json::string("inf"));
        truth_json.set("pooled_mae_yaw_pm30", num(pooled.mae(3)));
        if (!truth_texture.texels.empty()) {
            // The ground-truth texture itself, rendered the same way: measures the renderers' agreement.
            ErrorStats gt;
            auto gv = evaluate_truth(source_mesh, truth_texture, truth, threads, gt, "ground-truth texture");
            if (!gv) return gv.error();
            truth_json.set("ground_truth_texture_views", *gv);
            truth_json.set("ground_truth_texture_pooled_psnr_db_yaw_pm30", std::isfinite(gt.psnr(3)) ? num(gt.psnr(3)) : Json::string("inf"));
            // Upper bound: ideal photos (the ground-truth texture rendered unlit by facetex from the same
            // cameras, gain 1, exact coverage mattes) baked with the same options through the same atlas. The
            // gap between it and the result is the error of segmentation, gains, noise and blending; what
            // remains in it is the loss of resampling through the photos' resolution.
            std::vector<BakeView> ideal(NV);
            for (std::size_t v = 0; v < NV; ++v) {
                auto fb = render_textured(source_mesh, truth_texture, views[v].camera, threads);
                if (!fb) return fb.error();
                ideal[v].name = views[v].name;
                ideal[v].camera = views[v].camera;
                ideal[v].photo = rgba_to_rgb(fb->color);
                ideal[v].matte = Image(fb->width(), fb->height(), 1);
                for (std::size_t i = 0; i < ideal[v].matte.data.size(); ++i)
                    ideal[v].matte.data[i] = fb->color.data[i * 4 + 3] ? 255 : 0;
            }
            BakeOptions ib = bo;
            ib.gains = GainMode::none;
            ib.manual_gains.clear();
            auto ub_tex = bake_texture(mesh, ideal, ib);
            if (!ub_tex) return ub_tex.error();
            const Texture ubt = make_texture(ub_tex->texture.view());
            ErrorStats up;
            auto ub = evaluate_truth(mesh, ubt, truth, threads, up, "upper bound (ideal photos, same bake)");
            if (!ub) return ub.error();
            truth_json.set("upper_bound_views", *ub);
            truth_json.set("upper_bound_pooled_psnr_db_yaw_pm30", std::isfinite(up.psnr(3)) ? num(up.psnr(3)) : Json::string("inf"));
        }
    }
    timings.set("truth_s", num(seconds_since(t0)));

    // ---- figures ----
    t0 = clock::now();
    Json figures = Json::array();
    if (job.figures) {
        std::vector<SheetPanel> panels;
        auto save_fig = [&](const std::string& name, const Image& img, const std::string& label) -> Status {
            Status s = save_png(stage.path("figures/" + name), img.view());
            if (!s) return s;
            figures.push(Json::string("figures/" + name));
            panels.push_back(SheetPanel{label, img});
            return Status::success();
        };
        for (std::size_t v = 0; v < NV; ++v) {
            st = save_fig("4.1_" + views[v].name + "_photo.png", originals[v].empty() ? views[v].photo : originals[v],
                          "4.1 " + views[v].name + " photo");
            if (!st) return st.error();
            st = save_fig("4.1_" + views[v].name + "_matte.png", views[v].matte, "4.1 " + views[v].name + " matte");
            if (!st) return st.error();
            if (!cutouts[v].empty()) {
                st = save_fig("4.1_" + views[v].name + "_cutout.png", cutouts[v], "4.1 " + views[v].name + " cut-out");
                if (!st) return st.error();
            }
        }
        // 5.2 (thesis method): each part's planar mesh, mapped into its photo, drawn over it (as the thesis).
        if (bo.thesis) {
            for (int k = 0; k < 3; ++k) {
                const std::size_t v = static_cast<std::size_t>(thesis.view_of_part[static_cast<std::size_t>(k)]);
                const ThesisPartMesh& pm = thesis.result.parts[static_cast<std::size_t>(k)];
                const std::array<double, 4>& a = thesis.affine[static_cast<std::size_t>(k)];
                Image over = originals[v].empty() ? views[v].photo : originals[v];
                auto plot = [&](int x, int y) {
                    if (x < 0 || y < 0 || x >= over.width || y >= over.height) return;
                    std::uint8_t* p = over.pixel(x, y);
                    p[0] = 255;
                    p[1] = 255;
                    p[2] = 0;
                };
                // Edges as DDA lines with a fixed step count (max |dx|, |dy| in pixels), rounded half up.
                for (const auto& f : pm.faces)
                    for (int e = 0; e < 3; ++e) {
                        const glm::dvec2 p0 = pm.planar[f[static_cast<std::size_t>(e)]], p1 = pm.planar[f[static_cast<std::size_t>((e + 1) % 3)]];
                        const double x0 = (a[0] * p0.x) + a[1], y0 = (a[2] * p0.y) + a[3];
                        const double x1 = (a[0] * p1.x) + a[1], y1 = (a[2] * p1.y) + a[3];
                        const int n = static_cast<int>(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
                        if (n > 4096) continue;
                        for (int i = 0; i <= n; ++i) {
                            const double t = static_cast<double>(i) / n;
                            plot(static_cast<int>(std::floor((x0 + ((x1 - x0) * t)) + 0.5)),
                                 static_cast<int>(std::floor((y0 + ((y1 - y0) * t)) + 0.5)));
                        }
                    }
                st = save_fig(std::string("5.2_") + thesis_part_name(static_cast<ThesisPart>(k)) + "_planar_mesh.png", over,
                              std::string("5.2 ") + thesis_part_name(static_cast<ThesisPart>(k)) + " planar mesh");
                if (!st) return st.error();
            }
        }
        // 5.2: the mesh's visible edges, projected by each camera, over its photo.
        for (std::size_t v = 0; v < NV && !bo.thesis; ++v) {
            Framebuffer fb(views[v].camera.width, views[v].camera.height, Rgba8{0, 0, 0, 0});
            RenderParams rp;
            rp.view = views[v].camera.view;
            rp.proj = views[v].camera.proj;
            rp.shade = Shade::flat;
            rp.flat_color = Rgba8{1, 2, 3, 255};
            rp.wireframe = true;
            rp.wire_color = Rgba8{255, 255, 0, 255};
            rp.threads = threads;
            st = render(mesh, rp, fb);
            if (!st) return st.error();
            Image over = originals[v].empty() ? views[v].photo : originals[v];
            for (std::size_t i = 0, n = static_cast<std::size_t>(over.width) * over.height; i < n; ++i) {
                const std::uint8_t* c = &fb.color.data[i * 4];
                if (c[0] == 255 && c[1] == 255 && c[2] == 0) {
                    over.data[i * 3] = 255;
                    over.data[i * 3 + 1] = 255;
                    over.data[i * 3 + 2] = 0;
                }
            }
            st = save_fig("5.2_" + views[v].name + "_projected_mesh.png", over, "5.2 " + views[v].name + " projected mesh");
            if (!st) return st.error();
        }
        // 5.1: the mesh coloured by the view each texel is taken from (its parts), front camera.
        {
            const Texture src = make_texture(B.source_map.view());
            const Camera& c = views[NV / 2].camera;
            auto fb = render_textured(mesh, src, c, threads, true);
            if (!fb) return fb.error();
            st = save_fig("5.1_mesh_parts.png", fb->color, "5.1 mesh parts by source view");
            if (!st) return st.error();
        }
        st = save_fig("source_view_map.png", B.source_map, "source view per texel");
        if (!st) return st.error();
        st = save_fig("weight_map.png", B.weight_map, "largest view weight per texel");
        if (!st) return st.error();
        // 5.3: the same texture without multi-band blending (1 level = per-texel weighted mean, no gains).
        {
            BakeOptions raw = bo;
            raw.blend_levels = 1;
            raw.gains = GainMode::none;
            raw.manual_gains.clear();
            auto before = finish_bake(**cache, raw);
            if (!before) return before.error();
            st = save_fig("5.3_before_blending.png", before->texture, "5.3 before: no gains, no bands");
            if (!st) return st.error();
            st = save_fig("5.3_after_blending.png", B.texture,
                          "5.3 after: gains + " + std::to_string(R_levels) + "-level blend");
            if (!st) return st.error();
        }
        {
            const Camera& c = views[NV / 2].camera;
            auto fb = render_textured(mesh, tex, c, threads);
            if (!fb) return fb.error();
            st = save_fig("5.4_textured_model.png", fb->color, "5.4 textured model");
            if (!st) return st.error();
        }
        {
            const Camera c = orbit_camera(bmin, bmax, 30.0, 10.0, 0.0, 30.0, job.render_size, job.render_size);
            auto fb = render_textured(mesh, tex, c, threads);
            if (!fb) return fb.error();
            st = save_fig("5.4_novel_view.png", fb->color, "5.4 novel view (yaw 30, pitch 10)");
            if (!st) return st.error();
        }
        Image sheet = contact_sheet(panels, 4, 320, 320);
        st = save_png(stage.path("figures/sheet.png"), sheet.view());
        if (!st) return st.error();
        figures.push(Json::string("figures/sheet.png"));
    }
    timings.set("figures_s", num(seconds_since(t0)));

    // ---- report ----
    const BakeReport& R = B.report;
    Json rep = Json::object();
    rep.set("facetex_version", Json::string(version()));
    Json in = Json::object();
    in.set("mesh", Json::string(job.mesh_path));
    in.set("mesh_triangles", num(static_cast<double>(mesh.triangles.size())));
    in.set("mesh_vertices", num(static_cast<double>(mesh.positions.size())));
    Json ph = Json::array();
    for (std::size_t v = 0; v < NV; ++v) {
        Json p = Json::object();
        p.set("view", Json::string(views[v].name));
        p.set("photo", Json::string(job.photo_paths[v]));
        p.set("width", num(views[v].photo.width));
        p.set("height", num(views[v].photo.height));
        ph.push(p);
    }
    in.set("photos", ph);
    in.set("cameras", Json::string(job.cameras_path));
    rep.set("inputs", in);
    rep.set("job", texture_job_to_json(job));
    Json cj = Json::array();
    for (std::size_t v = 0; v < NV; ++v) {
        auto parsed = parse_json(camera_to_json(views[v].camera));
        if (parsed) cj.push(*parsed);
    }
    rep.set("cameras", cj);
    rep.set("segmentation", seg_json);
    rep.set("parametrization", param_json);
    rep.set("alignment", align_json);
    Json bj = Json::object();
    bj.set("texture_size", num(bo.texture_size));
    bj.set("assign", Json::string(bo.assign == ViewAssign::weighted ? "weighted" : "best-view"));
    bj.set("blend_levels", num(R.blend_levels));
    bj.set("grazing_cos", num(bo.grazing_cos));
    bj.set("feather_px", num(bo.feather_px));
    rep.set("bake", bj);
    Json gains = Json::array();
    for (std::size_t v = 0; v < NV; ++v) {
        Json g = Json::object();
        g.set("view", Json::string(views[v].name));
        g.set("gain_rgb", vec_json({R.gains[v][0], R.gains[v][1], R.gains[v][2]}));
        g.set("estimated_exposure", num(3.0 / ((R.gains[v][0] + R.gains[v][1]) + R.gains[v][2])));
        if (file_gain[v] > 0.0) g.set("exposure_in_cameras_file", num(file_gain[v]));
        g.set("texels_from_view", num(static_cast<double>(R.view_texels[v])));
        if (bo.assign == ViewAssign::best_view) g.set("triangles", num(static_cast<double>(R.view_triangles[v])));
        gains.push(g);
    }
    rep.set("views", gains);
    Json cov = Json::object();
    cov.set("atlas_texels", num(static_cast<double>(R.atlas_texels)));
    cov.set("visible_texels", num(static_cast<double>(R.visible_texels)));
    cov.set("seen_texels", num(static_cast<double>(R.seen_texels)));
    cov.set("coverage", num(R.coverage));
    cov.set("filled_texels", num(static_cast<double>(R.filled_texels)));
    cov.set("green_texels", num(static_cast<double>(R.green_texels)));
    rep.set("coverage", cov);
    Json seam = Json::object();
    seam.set("delta_e76_before_gains", num(R.seam_delta_e_before));
    seam.set("delta_e76_after_gains", num(R.seam_delta_e_after));
    Json per_seam = Json::array();
    for (const SeamReport& sr : R.seams) {
        Json j = Json::object();
        j.set("views", Json::string(views[static_cast<std::size_t>(sr.view_a)].name + "|" + views[static_cast<std::size_t>(sr.view_b)].name));
        j.set("texel_edges", num(static_cast<double>(sr.edges)));
        j.set("delta_e76_hard_cut_raw", num(sr.delta_e_before));
        j.set("delta_e76_final", num(sr.delta_e_after));
        per_seam.push(j);
    }
    seam.set("per_seam", per_seam);
    if (bo.assign == ViewAssign::best_view && !bo.thesis) {
        // The seam on the mesh (best-view): length of the shared edges between triangles of different views.
        Json sm = Json::object();
        sm.set("rule", Json::string(bo.seam_rule == SeamRule::mrf ? "mrf" : "majority"));
        sm.set("edges", num(static_cast<double>(R.seam_mesh_edges)));
        sm.set("length", num(R.seam_length));
        Json regions = Json::array();
        for (std::size_t r = 0; r < bo.seam_regions.size() && r < R.seam_length_in_region.size(); ++r) {
            Json j = Json::object();
            j.set("name", Json::string(bo.seam_regions[r].name));
            j.set("length", num(R.seam_length_in_region[r]));
            regions.push(j);
        }
        sm.set("length_in_regions", regions);
        if (bo.seam_rule == SeamRule::mrf) {
            sm.set("mrf_energy_initial", num(static_cast<double>(R.mrf_energy_initial)));
            sm.set("mrf_energy_final", num(static_cast<double>(R.mrf_energy_final)));
            sm.set("mrf_cycles", num(R.mrf_cycles_run));
            sm.set("unseen_view_triangles", num(static_cast<double>(R.mrf_unseen_triangles)));
        }
        seam.set("mesh_seam", sm);
    }
    rep.set("seams", seam);
    rep.set("truth", truth_json);
    rep.set("renders", renders);
    rep.set("figures", figures);
    timings.set("total_s", num(seconds_since(t_start)));
    rep.set("timings", timings);
    rep.set("peak_rss_bytes", num(static_cast<double>(peak_rss())));
    st = write_file_atomic(stage.path("report.json"), rep.dump() + "\n");
    if (!st) return st.error();
    st = stage.commit();
    if (!st) return st.error();
    if (outcome) *outcome = stage.outcome();
    return rep;
}

}  // namespace facetex
