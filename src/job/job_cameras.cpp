// The job's cameras (job_steps.hpp, SPEC.md §6.2): given (--cameras), fitted to landmarks (--align
// landmarks) or searched against the mattes (--align silhouette, after segmentation).
#include "job_progress.hpp"
#include "job_steps.hpp"

#include "facetex/detmath.hpp"
#include "facetex/fit.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/progress.hpp"
#include "facetex/project.hpp"

#include <algorithm>
#include <optional>

namespace facetex::job_steps {

namespace {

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

struct LandmarkCameras {
    std::vector<Camera> cameras;         // one per view, in view order
    Json views;                          // report.json "alignment" "views"
    Json focal;                          // report.json "alignment" "focal"
    std::vector<CameraFigures> figures;  // per view, for the plausibility checks
    bool named_pins = false;             // the pins used the landmark map (--mesh-landmarks)
    std::vector<PinholeCamera> pinhole;  // the fitted pinhole cameras, in view order (the template fit's start)
    std::vector<std::vector<FitPin>> fit_pins;  // per view: its pins as template points (the template fit's)
};
// The template's landmark map for named pins (--mesh-landmarks; checked against the mesh), or nullopt when the
// pin file names no points. Named pins without a map, and a map that nothing uses, are errors.
Result<std::optional<MeshLandmarkMap>> pin_map(const TextureJob& job, const Mesh& mesh, const LandmarkFile& pins) {
    if (!pins_need_map(pins)) {
        if (!job.mesh_landmarks_path.empty() && !face_core_rule(job))
            return Error(job.mesh_landmarks_path, "--mesh-landmarks is not used: the pins of " + job.landmarks_path +
                                                      " name no points, and only --assign best-view --seam mrf "
                                                      "(pinhole cameras) has a face core");
        return std::optional<MeshLandmarkMap>();
    }
    if (job.mesh_landmarks_path.empty()) return std::optional<MeshLandmarkMap>();  // resolve_pins names the pin
    auto map = load_mesh_landmarks(job.mesh_landmarks_path);
    if (!map) return map.error();
    if (Status s = check_mesh_landmarks(*map, mesh, job.mesh_landmarks_path); !s) return s.error();
    return std::optional<MeshLandmarkMap>(std::move(*map));
}

// The cameras from >= 6 pins per photo (vertex pins, and named pins through the map: resolve_pins): with
// --focal shared (the default) one joint fit, one focal length for all photos bounded to the plausible range
// (camera_limits); with --focal per-view each photo's own DLT + Levenberg–Marquardt (project.hpp). Then the
// OpenGL matrices of each pinhole camera (near/far from the mesh's bounding sphere, camera.hpp). Every view is
// resolved before any is fitted, so a bad pin is reported whichever view it is in.
Result<LandmarkCameras> fit_landmark_cameras(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views) {
    if (job.landmarks_path.empty()) return Error("--align landmarks needs --landmarks L.json");
    auto doc = load_json(job.landmarks_path);
    if (!doc) return doc.error();
    auto pf = landmark_file_from_json(*doc, job.landmarks_path);
    if (!pf) return pf.error();
    auto map = pin_map(job, mesh, *pf);
    if (!map) return map.error();
    const MeshLandmarkMap* mp = *map ? &**map : nullptr;
    std::vector<ResolvedView> resolved;
    for (const BakeView& view : views) {
        const LandmarkView* found = nullptr;
        for (const auto& l : pf->views)
            if (l.name == view.name) found = &l;
        if (!found) return Error(job.landmarks_path, "no landmarks for view \"" + view.name + "\"");
        auto rv = resolve_pins(*pf, *found, mesh, mp, job.landmarks_path, job.mesh_landmarks_path,
                               view.photo.width, view.photo.height);
        if (!rv) return rv.error();
        resolved.push_back(std::move(*rv));
    }
    const BoundingSphere sphere = bounding_sphere(mesh.positions);
    const int W = views.empty() ? 0 : views[0].photo.width, H = views.empty() ? 0 : views[0].photo.height;
    const CameraLimits limits = camera_limits(W, H);
    std::vector<PinholeCamera> cams;
    std::vector<double> rms, dlt;
    LandmarkCameras out;
    out.named_pins = mp != nullptr;
    out.focal = Json::object();
    out.focal.set("mode", Json::string(to_string(job.focal)));
    if (job.focal == FocalMode::shared) {
        std::vector<SharedFitView> sv(views.size());
        for (std::size_t v = 0; v < views.size(); ++v) {
            sv[v].name = views[v].name;
            for (const ResolvedPin& p : resolved[v].pins) {
                sv[v].world.push_back(p.world);
                sv[v].image.push_back(p.pixel);
                sv[v].labels.push_back(p.label);
            }
            // The thesis' views, as the silhouette search starts them: the start where a DLT gives no camera.
            const std::string& n = views[v].name;
            sv[v].has_start_yaw = n == "left" || n == "front" || n == "right";
            sv[v].start_yaw_deg = n == "left" ? -45.0 : (n == "right" ? 45.0 : 0.0);
        }
        SharedFitOptions so;
        so.width = W;
        so.height = H;
        so.f_min = limits.focal_min_px;
        so.f_max = limits.focal_max_px;
        auto fit = fit_shared_camera_points(sv, so);
        if (!fit) return Error(job.landmarks_path, fit.error().message);
        cams = fit->cameras;
        rms = fit->rms_px;
        dlt = fit->dlt_focal_px;
        for (std::size_t v = 0; v < views.size(); ++v)
            if (fit->started_from_yaw[v]) dlt[v] = 0.0;  // report.json: dlt_focal_px 0 = no DLT camera, the orbit start
        out.focal.set("focal_px", num(fit->focal_px));
        out.focal.set("start_focal_px", num(fit->start_focal_px));
        out.focal.set("range_px", vec_json({limits.focal_min_px, limits.focal_max_px}));
        out.focal.set("at_bound", Json::boolean(fit->focal_at_bound));
        out.focal.set("rms_px", num(fit->rms_px_all));
        out.focal.set("iterations", num(fit->iterations));
    } else {
        for (std::size_t v = 0; v < views.size(); ++v) {
            LandmarkFitOptions fo;
            fo.width = views[v].photo.width;
            fo.height = views[v].photo.height;
            std::vector<glm::dvec3> world;
            std::vector<glm::dvec2> image;
            for (const ResolvedPin& p : resolved[v].pins) {
                world.push_back(p.world);
                image.push_back(p.pixel);
                fo.labels.push_back(p.label);
            }
            auto fit = fit_camera_points(world, image, fo);
            if (!fit) return Error(job.landmarks_path, "view \"" + views[v].name + "\": " + fit.error().message);
            cams.push_back(fit->camera);
            rms.push_back(fit->rms_px);
            dlt.push_back(fit->dlt_rms_px);
        }
    }
    out.pinhole = cams;
    for (std::size_t v = 0; v < views.size(); ++v) {
        std::vector<FitPin> fp;
        for (const ResolvedPin& p : resolved[v].pins) {
            FitPin q;
            q.pixel = p.pixel;
            const MeshPoint* mpt = p.vertex == kNoIndex && mp ? find_mesh_point(*mp, p.label) : nullptr;
            if (p.vertex != kNoIndex) {
                q.vertex = {p.vertex, p.vertex, p.vertex};
            } else if (mpt && mpt->vertex != kNoIndex) {
                q.vertex = {mpt->vertex, mpt->vertex, mpt->vertex};
            } else if (mpt) {
                const Triangle& t = mesh.triangles[mpt->triangle];
                q.vertex = {t.p[0], t.p[1], t.p[2]};
                q.bary = mpt->bary;
            } else {
                continue;  // resolve_pins resolved every pin: not reached
            }
            fp.push_back(q);
        }
        out.fit_pins.push_back(std::move(fp));
    }
    out.views = Json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
        const ResolvedView& rv = resolved[v];
        Camera c = camera_from_pinhole(cams[v], sphere.centre, sphere.radius);
        c.name = views[v].name;
        out.cameras.push_back(c);
        Json j = Json::object();
        j.set("view", Json::string(views[v].name));
        j.set("landmarks", num(static_cast<double>(rv.pins.size())));
        j.set("vertex_pins", num(static_cast<double>(rv.vertex_pins)));
        j.set("named_pins", num(static_cast<double>(rv.named_pins)));
        Json ov = Json::array();
        for (const std::string& n : rv.overridden) ov.push(Json::string(n));
        j.set("overridden", ov);
        j.set("rms_px", num(rms[v]));
        j.set(job.focal == FocalMode::shared ? "dlt_focal_px" : "dlt_rms_px", num(dlt[v]));
        j.set("focal_px", num(cams[v].fx));
        j.set("yaw_deg", num(camera_yaw_deg(cams[v])));
        out.views.push(j);
        CameraFigures f;
        f.view = views[v].name;
        f.focal_px = cams[v].fx;
        f.yaw_deg = camera_yaw_deg(cams[v]);
        f.has_rms = true;
        f.rms_px = rms[v];
        out.figures.push_back(f);
    }
    return out;
}

// The plausibility checks (SPEC.md §3.7) on every fitted view: alignment "checks" gets the limits and, with
// CameraChecks::warn, "warnings" (every failure, in view order); with CameraChecks::error the first view's
// failures are the error (every one of that view, joined by "; ").
Status check_fitted_cameras(const TextureJob& job, int width, int height, const std::vector<CameraFigures>& figures,
                            Json& alignment) {
    const CameraLimits l = camera_limits(width, height);
    Json c = Json::object();
    c.set("on_failure", Json::string(to_string(job.camera_checks)));
    c.set("focal_range_px", vec_json({l.focal_min_px, l.focal_max_px}));
    c.set("side_yaw_min_deg", num(l.side_yaw_min_deg));
    c.set("front_yaw_max_deg", num(l.front_yaw_max_deg));
    if (job.align == AlignMode::landmarks) c.set("rms_max_px", num(l.rms_max_px));
    if (job.align == AlignMode::silhouette) c.set("iou_min", num(l.iou_min));
    Json warnings = Json::array();
    for (const CameraFigures& f : figures) {
        const std::vector<std::string> fails = camera_check_failures(l, f);
        if (fails.empty()) continue;
        if (job.camera_checks == CameraChecks::error) {
            std::string msg;
            for (const std::string& m : fails) msg += (msg.empty() ? "" : "; ") + m;
            return Error(msg + " (--force accepts the cameras, with warnings)");
        }
        for (const std::string& m : fails) warnings.push(Json::string(m));
    }
    c.set("warnings", warnings);
    alignment.set("checks", c);
    return Status::success();
}

// --align silhouette: the cameras come from the mattes, after segmentation; placeholders of the photo size
// until then.
std::vector<Camera> silhouette_placeholders(const std::vector<BakeView>& views) {
    std::vector<Camera> out;
    for (const BakeView& view : views) {
        Camera c = orbit_camera(glm::vec3(-1.0f), glm::vec3(1.0f), 0.0, 0.0, 0.0, 30.0, view.photo.width,
                                view.photo.height);
        c.name = view.name;
        out.push_back(c);
    }
    return out;
}

// Capture files state each photo's exposure ("gain"); the report sets the recovered one beside it. A file
// that is not JSON or has no such members gives 0 (none) for every view.
std::vector<double> exposures_in_cameras_file(const std::string& path, const std::vector<BakeView>& views) {
    std::vector<double> file_gain(views.size(), 0.0);
    if (auto doc = load_json(path); doc)
        if (const Json* vs = doc->find("views"); vs && vs->is_array())
            for (const Json& vj : vs->items()) {
                const Json* n = vj.find("name");
                const Json* g = vj.find("gain");
                if (!n || !n->is_string() || !g || !g->is_number()) continue;
                for (std::size_t v = 0; v < views.size(); ++v)
                    if (views[v].name == n->as_string()) file_gain[v] = g->as_number();
            }
    return file_gain;
}

// Each view's camera: the one of its name, else (as many cameras as views) the one at its index.
Status match_cameras(const TextureJob& job, const std::vector<Camera>& cams, std::vector<BakeView>& views) {
    for (std::size_t v = 0; v < views.size(); ++v) {
        const Camera* found = nullptr;
        for (const Camera& c : cams)
            if (c.name == views[v].name) found = &c;
        if (!found && cams.size() == views.size()) found = &cams[v];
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
    return Status::success();
}

SilhouetteOptions silhouette_options(const BakeView& view, double fovy_deg, bool search_fov, int threads,
                                     Progress* progress) {
    SilhouetteOptions so;
    so.yaw_deg = view.name == "left" ? -45.0 : (view.name == "right" ? 45.0 : 0.0);
    so.fovy_deg = fovy_deg;
    so.search_fov = search_fov;
    so.threads = threads;
    so.progress = progress;
    return so;
}

// --search-fov: every photo first searches its own field of view, starting at job.fovy_deg; the fields
// found, in ascending order (their median is then the shared one).
Result<std::vector<double>> search_fields_of_view(const TextureJob& job, const Mesh& mesh,
                                                  const std::vector<BakeView>& views, Progress* progress) {
    std::vector<double> found;
    for (std::size_t v = 0; v < views.size(); ++v) {
        auto fit = align_silhouette(mesh, views[v].matte, silhouette_options(views[v], job.fovy_deg, true, job.threads, progress));
        if (!fit) return Error(job.photo_paths[v], fit.error().message);
        found.push_back(fit->fovy_deg);
    }
    std::sort(found.begin(), found.end());
    return found;
}

}  // namespace

Result<JobCameras> set_cameras(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views) {
    JobCameras out;
    out.alignment = Json::object();
    out.alignment.set("mode", Json::string(to_string(job.align)));
    std::vector<Camera> fitted;
    if (job.align == AlignMode::landmarks) {
        auto lm = fit_landmark_cameras(job, mesh, views);
        if (!lm) return lm.error();
        fitted = std::move(lm->cameras);
        out.alignment.set("focal", lm->focal);
        out.alignment.set("views", lm->views);
        if (Status s = check_fitted_cameras(job, views[0].photo.width, views[0].photo.height, lm->figures, out.alignment); !s)
            return s.error();
        out.map_for_pins = lm->named_pins;
        out.pinhole = std::move(lm->pinhole);
        out.fit_pins = std::move(lm->fit_pins);
    } else if (job.align == AlignMode::silhouette) {
        fitted = silhouette_placeholders(views);
    }
    if (job.align == AlignMode::none && job.cameras_path.empty())
        return Error("no cameras given (--cameras C.json, or --align landmarks)");
    auto cams = job.align == AlignMode::none ? load_cameras(job.cameras_path) : Result<std::vector<Camera>>(fitted);
    if (!cams) return cams.error();
    out.file_gain = job.align == AlignMode::none ? exposures_in_cameras_file(job.cameras_path, views)
                                                 : std::vector<double>(views.size(), 0.0);
    if (Status s = match_cameras(job, *cams, views); !s) return s.error();
    if (!job.mesh_landmarks_path.empty()) {
        // What the map was used for: named pins (here) and/or the face core (the bake's, face_core_rule).
        Json ml = Json::object(), used = Json::array();
        ml.set("file", Json::string(job.mesh_landmarks_path));
        if (out.map_for_pins) used.push(Json::string("pins"));
        if (face_core_rule(job)) used.push(Json::string("face_core"));
        ml.set("used_for", used);
        out.alignment.set("mesh_landmarks", ml);
    }
    return out;
}

Status align_silhouettes(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views, Json& alignment,
                         Progress* progress) {
    Json per = Json::array();
    std::vector<CameraFigures> figures;
    if (progress) progress->begin("align", align_progress_units(job, views.size()));
    // With --search-fov every photo first searches its own field of view; the photos share one lens,
    // so the median of those is then fixed for the final fit of every photo (a frontal bust alone
    // separates focal length from distance poorly).
    double fovy = job.fovy_deg;
    if (job.search_fov) {
        auto found = search_fields_of_view(job, mesh, views, progress);
        if (!found) return found.error();
        const std::vector<double>& f = *found;
        fovy = f.size() % 2 ? f[f.size() / 2] : 0.5 * (f[f.size() / 2 - 1] + f[f.size() / 2]);
        alignment.set("fovy_per_photo_search", vec_json(f));
    }
    for (std::size_t v = 0; v < views.size(); ++v) {
        auto fit = align_silhouette(mesh, views[v].matte, silhouette_options(views[v], fovy, false, job.threads, progress));
        if (!fit) return Error(job.photo_paths[v], fit.error().message);
        views[v].camera = fit->camera;
        views[v].camera.name = views[v].name;
        CameraFigures f;
        f.view = views[v].name;
        f.focal_px = (static_cast<double>(views[v].photo.height) * 0.5) / det_tan_deg(fit->fovy_deg * 0.5);
        f.yaw_deg = fit->yaw_deg;
        f.has_iou = true;
        f.iou = fit->iou;
        figures.push_back(f);
        // Refused as soon as a view fails (the later views' searches would be wasted).
        if (job.camera_checks == CameraChecks::error &&
            !camera_check_failures(camera_limits(views[v].photo.width, views[v].photo.height), f).empty())
            return check_fitted_cameras(job, views[v].photo.width, views[v].photo.height, figures, alignment);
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
    alignment.set("views", per);
    if (views.empty()) return Status::success();
    return check_fitted_cameras(job, views[0].photo.width, views[0].photo.height, figures, alignment);
}

}  // namespace facetex::job_steps
