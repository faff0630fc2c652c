// The job's template fit (job_steps.hpp fit_template_step, SPEC.md §6.15): after the cameras (and the mattes),
// before the parametrization. --deform mesh moves the template's vertices onto the person in the photos
// (facetex/fit.hpp) and refines the cameras with it; the bake then runs on the fitted shape, and the texture,
// on the template's own UVs, is written onto the template (model.obj) and the fitted shape (fitted.obj).
#include "job_steps.hpp"

#include "facetex/fit.hpp"
#include "facetex/project.hpp"

namespace facetex::job_steps {

DeformMode deform_mode(const TextureJob& job) {
    if (job.deform) return *job.deform;
    return job.align == AlignMode::landmarks && !job.landmarks_path.empty() ? DeformMode::mesh : DeformMode::none;
}

namespace {

Json views_json(const std::vector<BakeView>& views, const TemplateFit& f, const std::vector<std::vector<FitPin>>& pins,
                const std::vector<double>& iou_before, const std::vector<double>& iou_after) {
    Json a = Json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
        Json j = Json::object();
        j.set("view", Json::string(views[v].name));
        j.set("pins", num(static_cast<double>(pins[v].size())));
        j.set("rms_before_px", num(f.rms_before_px[v]));
        j.set("rms_after_px", num(f.rms_after_px[v]));
        j.set("focal_px", num(f.cameras[v].fx));
        j.set("yaw_deg", num(camera_yaw_deg(f.cameras[v])));
        j.set("silhouette_iou_before", num(iou_before[v]));
        j.set("silhouette_iou_after", num(iou_after[v]));
        j.set("outline_vertices", num(v < f.outline_vertices.size() ? f.outline_vertices[v] : 0));
        a.push(j);
    }
    return a;
}

Json energy_json(double pins, double smooth, double rest, double contour) {
    Json j = Json::object();
    j.set("pins_px2", num(pins));
    j.set("smooth_px2", num(smooth));
    j.set("rest_px2", num(rest));
    j.set("contour_px2", num(contour));
    j.set("total_px2", num(((pins + smooth) + rest) + contour));
    return j;
}

}  // namespace

Result<JobFit> fit_template_step(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views,
                                 const JobCameras& cameras) {
    JobFit out;
    out.mode = deform_mode(job);
    out.json = Json::null();
    // --deform warp: job_warp.cpp (texture_job.cpp runs it); nothing to fit here.
    if (out.mode != DeformMode::mesh) return out;
    if (job.align != AlignMode::landmarks || cameras.pinhole.size() != views.size())
        return Error("--deform mesh needs pins: --align landmarks --landmarks L.json");

    std::vector<FitView> fv(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
        fv[v].name = views[v].name;
        fv[v].camera = cameras.pinhole[v];
        fv[v].pins = cameras.fit_pins[v];
    }
    TemplateFitOptions o;
    std::vector<ContourMap> maps(views.size());
    std::vector<std::array<Index, 3>> faces;
    // The contour term: each photo's matte outline as a signed distance map, the template's triangles.
    if (job.contour_weight > 0.0) {
        o.contour_weight = job.contour_weight;
        o.threads = job.threads;
        // The outline is chosen again at every step, so E keeps moving and the 1e-10 stop rarely comes: 12
        // accepted steps. Measured on the template test data (README): 10, 15, 20 and 30 steps give the same
        // PSNR within 0.2 dB, and 30 steps cost 2.6× the bake on the LPS head.
        o.max_iterations = 12;
        for (const Triangle& t : mesh.triangles) faces.push_back({t.p[0], t.p[1], t.p[2]});
        o.faces = &faces;
        for (std::size_t v = 0; v < views.size(); ++v) {
            maps[v] = contour_map(views[v].matte.data.data(), views[v].matte.width, views[v].matte.height);
            fv[v].contour = &maps[v];
        }
    }
    o.shared_focal = job.focal == FocalMode::shared;
    if (o.shared_focal) {
        const CameraLimits l = camera_limits(views[0].photo.width, views[0].photo.height);
        o.f_min = l.focal_min_px;
        o.f_max = l.focal_max_px;
    }
    auto fit = fit_template(mesh.positions, fv, o);
    if (!fit) return Error(job.landmarks_path, fit.error().message);
    out.fit = std::move(*fit);
    out.start = cameras.pinhole;
    out.pins = cameras.fit_pins;

    // How the silhouettes sit on the mattes: the template through the rigid fit's camera, then (below) the
    // fitted shape through the refined one (report only: the energy has no silhouette term, SPEC.md §6.15).
    std::vector<double> iou_before(views.size(), 0.0), iou_after(views.size(), 0.0);
    for (std::size_t v = 0; v < views.size(); ++v) {
        auto sil = mesh_silhouette(mesh, views[v].camera, job.threads);
        if (!sil) return sil.error();
        iou_before[v] = iou_after[v] = silhouette_iou(views[v].matte, *sil);
    }

    // The fitted shape in binary32 (each coordinate rounded to nearest); an exact template keeps its bytes.
    out.fitted = mesh;
    if (!out.fit.skipped) {
        for (std::size_t i = 0; i < mesh.positions.size(); ++i)
            out.fitted.positions[i] = glm::vec3(static_cast<float>(out.fit.positions[i].x),
                                                static_cast<float>(out.fit.positions[i].y),
                                                static_cast<float>(out.fit.positions[i].z));
        const BoundingSphere sphere = bounding_sphere(out.fitted.positions);
        for (std::size_t v = 0; v < views.size(); ++v) {
            Camera c = camera_from_pinhole(out.fit.cameras[v], sphere.centre, sphere.radius);
            c.name = views[v].name;
            views[v].camera = c;
            auto sil = mesh_silhouette(out.fitted, c, job.threads);
            if (!sil) return sil.error();
            iou_after[v] = silhouette_iou(views[v].matte, *sil);
        }
    }

    Json j = Json::object();
    j.set("mode", Json::string(to_string(out.mode)));
    j.set("skipped", Json::boolean(out.fit.skipped));
    j.set("nodes", num(out.fit.nodes));
    j.set("pixels_per_unit", num(out.fit.pixels_per_unit));
    j.set("iterations", num(out.fit.iterations));
    j.set("rejected_steps", num(out.fit.rejected));
    j.set("max_displacement", num(out.fit.max_displacement));
    j.set("max_displacement_vertex", num(static_cast<double>(out.fit.max_displacement_vertex)));
    j.set("contour_weight", num(o.contour_weight));
    j.set("energy_before", energy_json(out.fit.energy_pins_before, out.fit.energy_smooth_before, out.fit.energy_rest_before,
                                       out.fit.energy_contour_before));
    j.set("energy_after", energy_json(out.fit.energy_pins, out.fit.energy_smooth, out.fit.energy_rest, out.fit.energy_contour));
    j.set("views", views_json(views, out.fit, out.pins, iou_before, iou_after));
    out.json = j;
    return out;
}

}  // namespace facetex::job_steps
