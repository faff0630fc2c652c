// The job's parametrization (job_steps.hpp): the atlas (--uv: the mesh's UVs, a cylindrical unwrap, the
// thesis' charts) and, with --method thesis, each part's affine map into its photo (SPEC.md §3.1).
#include "job_steps.hpp"

#include "facetex/project.hpp"

#include <algorithm>
#include <cmath>

namespace facetex::job_steps {

namespace {

// The thesis' parameters (job.config_path, else the defaults) and its split of the mesh into parts. The
// result says whether the config gives the per-view maps ("views").
Result<bool> thesis_split(const TextureJob& job, const Mesh& mesh, ThesisBake& thesis) {
    bool has_maps = false;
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
    return has_maps;
}

// Fitted: the per-view map that best sends the part's unit square onto the part's projection by its photo's
// camera (least squares, thesis_fit_view_map); "map" and "fit_rms_px" set in f.
Result<ThesisViewMap> fit_part_view_map(const TextureJob& job, const Mesh& mesh, const ThesisPartMesh& pm, int k,
                                        const Camera& cam, Json& f) {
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
    const ThesisViewMap m = *fm;
    double e2 = 0.0;
    for (std::size_t i = 0; i < unit.size(); ++i) {
        const double dx = (m.offset_x + (unit[i].x * m.scale_x)) - pixels[i].x;
        const double dy = (m.offset_y + ((1.0 - unit[i].y) * m.scale_y)) - pixels[i].y;
        e2 += (dx * dx) + (dy * dy);
    }
    f.set("map", Json::string("fitted to the camera"));
    f.set("fit_rms_px", num(std::sqrt(e2 / static_cast<double>(unit.size()))));
    return m;
}

// Compose step 5 (planar → unit, SPEC §3.1) with the view map into one affine map of (xp, yp).
std::array<double, 4> part_affine(const ThesisPartMesh& pm, const ThesisParams& params, const ThesisViewMap& m) {
    std::array<double, 4> a{};
    const double w = pm.planar_max[0] - pm.planar_min[0], h = pm.planar_max[1] - pm.planar_min[1];
    const double s = std::max(w, h);
    const double dx = params.keep_aspect ? s : w, dy = params.keep_aspect ? s : h;
    const double ox = params.keep_aspect ? (s - w) * 0.5 : 0.0, oy = params.keep_aspect ? (s - h) * 0.5 : 0.0;
    a[0] = m.scale_x / dx;
    a[1] = m.offset_x + (m.scale_x * ((ox - pm.planar_min[0]) / dx));
    a[2] = -(m.scale_y / dy);
    a[3] = m.offset_y + (m.scale_y * (1.0 - ((oy - pm.planar_min[1]) / dy)));
    return a;
}

// Part k (left, middle, right): its view (the photo of the same side), its affine map; report.json entry.
Result<Json> thesis_part(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views, bool has_maps,
                         int k, ThesisBake& thesis) {
    static const char* part_view[3] = {"left", "front", "right"};
    const std::size_t ku = static_cast<std::size_t>(k);
    thesis.view_of_part[ku] = -1;
    for (std::size_t v = 0; v < views.size(); ++v)
        if (views[v].name == part_view[k]) thesis.view_of_part[ku] = static_cast<int>(v);
    if (thesis.view_of_part[ku] < 0)
        return Error(std::string("--method thesis needs a photo for the ") + thesis_part_name(static_cast<ThesisPart>(k)) +
                     " part (--" + part_view[k] + ")");
    const ThesisPartMesh& pm = thesis.result.parts[ku];
    std::array<double, 4>& a = thesis.affine[ku];
    Json f = Json::object();
    f.set("part", Json::string(thesis_part_name(static_cast<ThesisPart>(k))));
    f.set("triangles", num(static_cast<double>(pm.triangles.size())));
    if (pm.vertices.empty()) {
        a = {1.0, 0.0, 1.0, 0.0};
        return f;
    }
    ThesisViewMap m = thesis.params.map[k];
    if (has_maps) {
        f.set("map", Json::string("given"));
    } else {
        auto fm = fit_part_view_map(job, mesh, pm, k, views[static_cast<std::size_t>(thesis.view_of_part[ku])].camera, f);
        if (!fm) return fm.error();
        m = *fm;
    }
    a = part_affine(pm, thesis.params, m);
    Json mj = Json::object();
    mj.set("scale", vec_json({m.scale_x, m.scale_y}));
    mj.set("offset", vec_json({m.offset_x, m.offset_y}));
    f.set("view_map", mj);
    return f;
}

}  // namespace

Result<Parametrization> parametrize(const TextureJob& job, Mesh& mesh, const std::vector<BakeView>& views) {
    Parametrization out;
    out.json = Json::object();
    out.json.set("method", Json::string(to_string(job.method)));
    out.json.set("uv", Json::string(to_string(job.uv)));
    // The ground-truth texture belongs to the mesh's own UVs, whatever atlas the result uses.
    out.source_mesh = mesh;
    if (job.uv == UvAtlas::cylindrical) {
        auto cs = cylindrical_unwrap(mesh);
        if (!cs) return Error(job.mesh_path, cs.error().message);
        out.json.set("cylindrical_seam_triangles", num(static_cast<double>(cs->seam_triangles)));
    }
    bool has_maps = false;
    if (job.method == ProjectionMethod::thesis || job.uv == UvAtlas::charts) {
        auto hm = thesis_split(job, mesh, out.thesis);
        if (!hm) return hm.error();
        has_maps = *hm;
    }
    if (job.uv == UvAtlas::charts) thesis_chart_uvs(out.thesis.result, mesh);
    if (job.method == ProjectionMethod::thesis) {
        Json fits = Json::array();
        for (int k = 0; k < 3; ++k) {
            auto f = thesis_part(job, mesh, views, has_maps, k, out.thesis);
            if (!f) return f.error();
            fits.push(*f);
        }
        out.json.set("face_min", num(out.thesis.result.face_min));
        out.json.set("face_max", num(out.thesis.result.face_max));
        out.json.set("parts", fits);
    }
    return out;
}

}  // namespace facetex::job_steps
