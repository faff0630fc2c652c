// The job's report.json (job_steps.hpp): what went in, the cameras, each step's part, the bake's report,
// timings. Members are set in a fixed order (report.json's bytes are part of the output).
#include "job_steps.hpp"

#include <cstdlib>
#include <fstream>

namespace facetex::job_steps {

namespace {

std::uint64_t peak_rss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024ull;
    return 0;
}

// "inputs": the mesh, each view's photo and its size, the cameras file.
Json inputs_json(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views) {
    Json in = Json::object();
    in.set("mesh", Json::string(job.mesh_path));
    in.set("mesh_triangles", num(static_cast<double>(mesh.triangles.size())));
    in.set("mesh_vertices", num(static_cast<double>(mesh.positions.size())));
    Json ph = Json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
        Json p = Json::object();
        p.set("view", Json::string(views[v].name));
        p.set("photo", Json::string(job.photo_paths[v]));
        p.set("width", num(views[v].photo.width));
        p.set("height", num(views[v].photo.height));
        ph.push(p);
    }
    in.set("photos", ph);
    in.set("cameras", Json::string(job.cameras_path));
    return in;
}

// "cameras": each view's camera as camera_to_json writes it.
Json cameras_json(const std::vector<BakeView>& views) {
    Json cj = Json::array();
    for (const BakeView& view : views) {
        auto parsed = parse_json(camera_to_json(view.camera));
        if (parsed) cj.push(*parsed);
    }
    return cj;
}

Json bake_json(const BakeOptions& bo, const BakeReport& R) {
    Json bj = Json::object();
    bj.set("texture_size", num(bo.texture_size));
    bj.set("assign", Json::string(assign_word(bo.assign)));
    bj.set("blend_levels", num(R.blend_levels));
    bj.set("grazing_cos", num(bo.grazing_cos));
    bj.set("feather_px", num(bo.feather_px));
    bj.set("kernel", Json::string(kernel_word(bo.kernel)));
    bj.set("footprint_weight", Json::boolean(bo.footprint_weight));
    bj.set("registration", Json::string(registration_word(bo.registration)));
    Json rv = Json::array();
    for (const ViewRegistrationReport& r : R.registration) {
        Json f = Json::array();
        for (double a : r.flow) f.push(num(a));
        Json o = Json::object();
        o.set("flow", f);
        o.set("points", num(static_cast<double>(r.points)));
        o.set("iterations", num(r.iterations));
        o.set("rms_before", num(r.rms_before));
        o.set("rms_after", num(r.rms_after));
        rv.push(o);
    }
    if (!R.registration.empty()) bj.set("registration_views", rv);
    return bj;
}

// "delight" (SPEC.md §6.17): the mode, whether it was applied (or why not), the shading model, per view its
// coefficients and shading range, and the counts of floored and clamped samples.
Json delight_json(const std::vector<BakeView>& views, const BakeOptions& bo, const BakeReport& R) {
    const DelightReport& D = R.delight;
    Json j = Json::object();
    j.set("mode", Json::string(delight_mode_word(bo.delight)));
    j.set("applied", Json::boolean(D.applied));
    if (bo.delight == DelightMode::none) return j;
    if (!D.skipped.empty()) j.set("skipped", Json::string(D.skipped));
    j.set("model", Json::string(D.basis));
    j.set("ratio_cost_constant", num(D.ratio_cost_constant));
    j.set("ratio_cost_lit", num(D.ratio_cost_lit));
    if (!D.applied) return j;
    j.set("fit_texels", num(static_cast<double>(D.fit_texels)));
    Json per = Json::array();
    for (std::size_t v = 0; v < D.coefficients.size() && v < views.size(); ++v) {
        Json pv = Json::object();
        pv.set("view", Json::string(views[v].name));
        Json c = Json::array();
        for (double x : D.coefficients[v]) c.push(num(x));
        pv.set("coefficients", c);
        pv.set("shading_min", num(D.shading_min[v]));
        pv.set("shading_max", num(D.shading_max[v]));
        pv.set("exposure", num(D.exposure[v]));
        per.push(pv);
    }
    j.set("views", per);
    j.set("samples", num(static_cast<double>(D.samples)));
    j.set("floored", num(static_cast<double>(D.floored)));
    j.set("clamped", num(static_cast<double>(D.clamped)));
    j.set("clamped_fraction", num(D.clamped_fraction));
    return j;
}

// "views": per view its gains, the exposure they estimate (and the one the cameras file states), its texels.
Json views_json(const std::vector<BakeView>& views, const std::vector<double>& file_gain, const BakeOptions& bo,
                const BakeReport& R) {
    Json gains = Json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
        Json g = Json::object();
        g.set("view", Json::string(views[v].name));
        g.set("gain_rgb", vec_json({R.gains[v][0], R.gains[v][1], R.gains[v][2]}));
        g.set("estimated_exposure", num(3.0 / ((R.gains[v][0] + R.gains[v][1]) + R.gains[v][2])));
        if (file_gain[v] > 0.0) g.set("exposure_in_cameras_file", num(file_gain[v]));
        g.set("texels_from_view", num(static_cast<double>(R.view_texels[v])));
        if (bo.assign == ViewAssign::best_view) g.set("triangles", num(static_cast<double>(R.view_triangles[v])));
        gains.push(g);
    }
    return gains;
}

Json coverage_json(const BakeReport& R) {
    Json cov = Json::object();
    cov.set("atlas_texels", num(static_cast<double>(R.atlas_texels)));
    cov.set("visible_texels", num(static_cast<double>(R.visible_texels)));
    cov.set("seen_texels", num(static_cast<double>(R.seen_texels)));
    cov.set("coverage", num(R.coverage));
    cov.set("filled_texels", num(static_cast<double>(R.filled_texels)));
    cov.set("green_texels", num(static_cast<double>(R.green_texels)));
    return cov;
}

// The seam on the mesh (best-view): length of the shared edges between triangles of different views.
Json mesh_seam_json(const BakeOptions& bo, const BakeReport& R) {
    Json sm = Json::object();
    sm.set("rule", Json::string(seam_rule_word(bo.seam_rule)));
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
        if (!bo.face_core.empty()) {
            Json fc = Json::object();
            fc.set("view", num(R.face_core_view));
            fc.set("triangles", num(static_cast<double>(R.face_core_triangles)));
            fc.set("owned", num(static_cast<double>(R.face_core_owned)));
            sm.set("face_core", fc);
        }
    }
    return sm;
}

// "seams": the colour step across the views' seams in the texture (and the seam on the mesh).
Json seams_json(const std::vector<BakeView>& views, const BakeOptions& bo, const BakeReport& R) {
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
    if (bo.assign == ViewAssign::best_view && !bo.thesis) seam.set("mesh_seam", mesh_seam_json(bo, R));
    return seam;
}

}  // namespace

Json make_report(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                 const JobCameras& cameras, const Segmentation& seg, const Parametrization& param,
                 const JobBake& bake, const Json& truth, const Outputs& out, const Json& figures,
                 const Json& deform) {
    const BakeOptions& bo = bake.options;
    const BakeReport& R = bake.result.report;
    Json rep = Json::object();
    rep.set("facetex_version", Json::string(version()));
    rep.set("inputs", inputs_json(job, mesh, views));
    rep.set("job", texture_job_to_json(job));
    rep.set("cameras", cameras_json(views));
    rep.set("segmentation", seg.json);
    rep.set("parametrization", param.json);
    rep.set("alignment", cameras.alignment);
    if (!deform.is_null()) rep.set("deform", deform);
    rep.set("bake", bake_json(bo, R));
    rep.set("views", views_json(views, cameras.file_gain, bo, R));
    rep.set("delight", delight_json(views, bo, R));
    rep.set("coverage", coverage_json(R));
    rep.set("seams", seams_json(views, bo, R));
    rep.set("truth", truth);
    rep.set("renders", out.renders);
    rep.set("figures", figures);
    return rep;
}

void finish_report(Json& report, Timings& timings, Clock::time_point t_start) {
    timings.json.set("total_s", num(seconds_since(t_start)));
    report.set("timings", timings.json);
    report.set("peak_rss_bytes", num(static_cast<double>(peak_rss())));
}

}  // namespace facetex::job_steps
