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

// Tiled texcoords (UDIM-style layouts: a game's or ICT-FaceKit's head puts the face in [0, 1]² and the back of
// the head in [1, 2] × [0, 1]): the atlas wraps texcoords into one unit square (§6.3, for the duplicates of
// wrapped charts), so the tiles would land on each other and the later one would win the texels — measured on
// ICT-FaceKit: the face got no sample at all. When every triangle lies inside one integer tile and at least two
// tiles are used, the texcoords are mapped once, uniformly, into the unit square: (u, v) ->
// ((u − tx0)/n, (v − ty0)/n), n = the larger side of the used tiles' grid (binary64, rounded once to binary32),
// so the tiles sit side by side in one atlas at the same texel density. model.obj then carries these texcoords
// (report: parametrization.uv_tiles). Returns the JSON, or null when the layout is one tile or wrapped charts.
Json pack_uv_tiles(Mesh& mesh) {
    long tx0 = 0, tx1 = 0, ty0 = 0, ty1 = 0;
    bool any = false;
    std::vector<std::pair<long, long>> used;
    for (const Triangle& t : mesh.triangles) {
        if (t.t[0] == kNoIndex || t.t[1] == kNoIndex || t.t[2] == kNoIndex) continue;
        double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& c = mesh.texcoords[t.t[k]];
            u0 = std::min(u0, double(c.x)), u1 = std::max(u1, double(c.x));
            v0 = std::min(v0, double(c.y)), v1 = std::max(v1, double(c.y));
        }
        if (!(std::fabs(u0) < 1e6 && std::fabs(u1) < 1e6 && std::fabs(v0) < 1e6 && std::fabs(v1) < 1e6)) return Json::null();
        const long tu = static_cast<long>(std::floor(u0)), tv = static_cast<long>(std::floor(v0));
        if (u1 > double(tu + 1) || v1 > double(tv + 1)) return Json::null();  // straddles a tile edge: wrapped charts
        if (!any) tx0 = tx1 = tu, ty0 = ty1 = tv, any = true;
        tx0 = std::min(tx0, tu), tx1 = std::max(tx1, tu), ty0 = std::min(ty0, tv), ty1 = std::max(ty1, tv);
        if (std::find(used.begin(), used.end(), std::make_pair(tu, tv)) == used.end()) used.emplace_back(tu, tv);
    }
    if (used.size() < 2) return Json::null();
    const long n = std::max(tx1 - tx0 + 1, ty1 - ty0 + 1);
    for (glm::vec3& c : mesh.texcoords) {
        c.x = static_cast<float>((double(c.x) - double(tx0)) / double(n));
        c.y = static_cast<float>((double(c.y) - double(ty0)) / double(n));
    }
    std::sort(used.begin(), used.end());
    Json tiles = Json::array();
    for (const auto& u : used) {
        Json a = Json::array();
        a.push(num(double(u.first)));
        a.push(num(double(u.second)));
        tiles.push(std::move(a));
    }
    Json j = Json::object();
    j.set("tiles", std::move(tiles));
    j.set("origin", vec_json({double(tx0), double(ty0)}));
    j.set("grid", num(double(n)));
    j.set("rule", Json::string("u' = (u - origin_u) / grid, v' = (v - origin_v) / grid: the tiles side by side in one atlas "
                               "(model.obj carries u', v')"));
    return j;
}

}  // namespace

Result<Parametrization> parametrize(const TextureJob& job, Mesh& mesh, const std::vector<BakeView>& views) {
    Parametrization out;
    out.json = Json::object();
    out.json.set("method", Json::string(to_string(job.method)));
    out.json.set("uv", Json::string(to_string(job.uv)));
    // The ground-truth texture belongs to the mesh's own UVs, whatever atlas the result uses.
    out.source_mesh = mesh;
    if (job.uv == UvAtlas::mesh) {
        Json tiles = pack_uv_tiles(mesh);
        if (!tiles.is_null()) out.json.set("uv_tiles", std::move(tiles));
    }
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
