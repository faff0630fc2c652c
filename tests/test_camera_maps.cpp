// The shipped landmark maps of the shared template heads (reference/landmarks/, README "Landmarks"): each
// loaded against its mesh from ../shared/data (skipped when absent) and checked — ids in range, the points it
// should have, every point facing and visible from the front camera it was snapped with, left/right pairs
// mirrored about the face's mid-plane, the face core — and, where facetex is built with dlib, made again
// with `facetex landmark-map` and compared byte for byte with the shipped file.
#include "facetex/camera.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"

#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace facetex;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// iBUG 68's mirror partner of point i (1-based; the subject's right ↔ left), i itself on the mid-line.
int ibug_mirror(int i) {
    if (i <= 17) return 18 - i;                           // jaw
    if (i <= 27) return 45 - i;                           // brows 18..22 ↔ 27..23
    if (i <= 31) return i;                                // nose bridge
    if (i <= 36) return 68 - i;                           // nostrils 32..36
    static const int eye[12] = {46, 45, 44, 43, 48, 47, 40, 39, 38, 37, 42, 41};
    if (i <= 48) return eye[i - 37];                      // 37..42 ↔ 46,45,44,43,48,47
    if (i <= 60) {                                        // outer lip: 49 ↔ 55, 56 ↔ 60, 52 and 58 mid
        if (i <= 55) return 104 - i;
        return 116 - i;
    }
    if (i <= 65) return 126 - i;                          // inner lip: 61 ↔ 65, 63 mid
    return 134 - i;                                       // 66 ↔ 68, 67 mid
}

struct MapCheck {
    std::size_t points = 0;
    int hidden = 0;               // points not facing or not visible from the front camera
    double sym_inner_max = 0.0;   // max over ibug 18..68 of the mirror distance, IOD units
    double sym_inner_median = 0.0;
    double sym_jaw_max = 0.0;      // jaw 2..16
    double sym_jaw_ends = 0.0;     // jaw 1 and 17 (by the ears, where the contour's rays graze the cheek)
    std::size_t core_triangles = 0;
    double iod = 0.0;
};

// Whether a point faces the eye: its triangle's counter-clockwise side towards it; for a vertex point (the
// rim vertex a point over an eye or lip slit is stored as) any triangle around the vertex.
bool faces(const Mesh& mesh, const MeshPoint& p, const glm::dvec3& eye) {
    auto tri_faces = [&](const Triangle& t) {
        const glm::dvec3 a(mesh.positions[t.p[0]]), b(mesh.positions[t.p[1]]), c(mesh.positions[t.p[2]]);
        return glm::dot(glm::cross(b - a, c - a), eye - a) > 0.0;
    };
    if (p.vertex == kNoIndex) return tri_faces(mesh.triangles[p.triangle]);
    for (const Triangle& t : mesh.triangles)
        if ((t.p[0] == p.vertex || t.p[1] == p.vertex || t.p[2] == p.vertex) && tri_faces(t)) return true;
    return false;
}

MapCheck check_map(const Mesh& mesh, const MeshLandmarkMap& map, const std::string& file) {
    MapCheck r;
    REQUIRE(map.scheme == "ibug68");
    REQUIRE(check_mesh_landmarks(map, mesh, file));
    r.points = map.points.size();
    for (const MeshPoint& p : map.points) {
        INFO(p.name);
        CHECK(p.name.compare(0, 5, "ibug_") == 0);
        const int id = std::stoi(p.name.substr(5));
        CHECK((id >= 1 && id <= 68 && p.name == "ibug_" + std::to_string(id)));
    }
    // Front-facing and visible from the camera the map was snapped with (yaw 0, 1024², SPEC.md §3.6): the
    // point's normal towards the eye, and no front-facing triangle nearer on the ray from the eye to it.
    auto cam = scene_camera(mesh.positions, std::string(), std::string(), std::make_pair(1024, 1024), OrbitSpec{});
    REQUIRE(cam);
    for (const MeshPoint& p : map.points) {
        const glm::dvec3 at = mesh_point_position(mesh, p);
        const glm::dvec3 to = at - cam->eye;
        const bool facing = faces(mesh, p, cam->eye);
        const auto hit = cast_ray(mesh, cam->eye, to, true);
        const bool visible = hit && hit->t >= 1.0 - 1e-3;
        if (!facing || !visible) {
            ++r.hidden;
            UNSCOPED_INFO(p.name << (facing ? "" : " faces away") << (visible ? "" : " is hidden"));
        }
    }
    auto fc = face_core(mesh, map);
    REQUIRE(fc);
    r.core_triangles = fc->triangles;
    r.iod = fc->iod;
    // Mirror symmetry about the face's mid-plane (through the eye centres' midpoint o, normal x̂).
    std::vector<double> inner;
    for (int i = 1; i <= 68; ++i) {
        const MeshPoint* p = find_mesh_point(map, "ibug_" + std::to_string(i));
        const MeshPoint* q = find_mesh_point(map, "ibug_" + std::to_string(ibug_mirror(i)));
        if (!p || !q) continue;
        const glm::dvec3 a = mesh_point_position(mesh, *p), b = mesh_point_position(mesh, *q);
        const glm::dvec3 ar = a - (2.0 * glm::dot(a - fc->origin, fc->x)) * fc->x;
        const double d = glm::length(ar - b) / fc->iod;
        if (i >= 18) inner.push_back(d);
        else if (i == 1 || i == 17) r.sym_jaw_ends = std::max(r.sym_jaw_ends, d);
        else r.sym_jaw_max = std::max(r.sym_jaw_max, d);
    }
    std::sort(inner.begin(), inner.end());
    if (!inner.empty()) {
        r.sym_inner_max = inner.back();
        r.sym_inner_median = inner.size() % 2 ? inner[inner.size() / 2] : 0.5 * (inner[inner.size() / 2 - 1] + inner[inner.size() / 2]);
    }
    return r;
}

// `facetex landmark-map` made again into a temporary file, compared with the shipped one (a warning and
// nothing else when facetex is built without dlib). Same bytes need the same dlib build (Debian's 19.24 here;
// it is compiled for the baseline x86-64, so its floating point does not depend on the CPU it runs on). With
// check_yaw, the new map is also checked on the shaded render at that yaw (not one it was made from):
// its inner points' median and largest distance in pixels must be within the bounds.
void check_remade(const std::vector<std::string>& args, const std::string& shipped, double check_yaw = 0.0,
                  double median_px = 0.0, double max_px = 0.0) {
    test::TempDir out;
    std::vector<std::string> a = {"--quiet", "landmark-map"};
    a.insert(a.end(), args.begin(), args.end());
    a.push_back("-o");
    a.push_back(out.file("map.json"));
    if (median_px > 0.0) {
        a.insert(a.end(), {"--check-yaws", json_number(check_yaw), "--report", out.file("report.json")});
    }
    auto r = test::run_cli(a, 600);
    if (r.exit_code == 1 && r.err.find("built without dlib") != std::string::npos) {
        WARN("SKIPPED: facetex was built without dlib (FACETEX_DLIB=1 tools/setup installs it)");
        return;
    }
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(slurp(out.file("map.json")) == slurp(test::source_path(shipped)));
    if (median_px > 0.0) {
        auto rep = load_json(out.file("report.json"));
        REQUIRE(rep);
        const Json& c = rep->find("checks")->items().at(0);
        CHECK(c.find("faces")->as_number() == 1);
        const Json* inner = c.find("compare")->find("inner_18_68");
        INFO("yaw " << check_yaw << ": inner median " << inner->find("median_px")->as_number() << " px, max "
                    << inner->find("max_px")->as_number() << " px");
        CHECK(inner->find("points")->as_number() == 51);
        CHECK(inner->find("median_px")->as_number() <= median_px);
        CHECK(inner->find("max_px")->as_number() <= max_px);
    }
}

}  // namespace

TEST_CASE("reference/landmarks: the ICT-FaceKit map fits its head - all 68 points facing the front", "[camera]") {
    auto data = test::shared_data_or_skip("ICT-FaceKit head");
    if (!data) return;
    auto mesh = load_obj(*data + "/meshes/ict_facekit_neutral/ict_face_head_tri.obj");
    REQUIRE(mesh);
    auto map = load_mesh_landmarks(test::source_path("reference/landmarks/ict_facekit.ibug68.json"));
    REQUIRE(map);
    const MapCheck c = check_map(*mesh, *map, "ict_facekit.ibug68.json");
    CHECK(c.points == 68);
    CHECK(c.hidden == 0);
    INFO("symmetry (IOD units): inner median " << c.sym_inner_median << " max " << c.sym_inner_max << ", jaw 2-16 max "
                                                << c.sym_jaw_max << ", jaw 1/17 " << c.sym_jaw_ends << "; core " << c.core_triangles << ", IOD " << c.iod);
    // Measured 2026-12-21 (README "Landmarks"): inner points mirrored to within 0.041 IOD (median 0.0076;
    // IOD 6.008 cm), jaw 2..16 within 0.087; jaw 1 and 17 (the contour by the ears) 0.57: their rays graze
    // the cheek, so their depth is poorly placed. The core: 11106 of 22288 triangles.
    CHECK(c.sym_inner_max <= 0.05);
    CHECK(c.sym_jaw_max <= 0.10);
    CHECK(c.sym_jaw_ends <= 0.60);
    CHECK(c.core_triangles == 11106);
}

TEST_CASE("reference/landmarks: the ICT-FaceKit map is what landmark-map makes (dlib)", "[camera]") {
    auto data = test::shared_data_or_skip("ICT-FaceKit head");
    if (!data) return;
    // Checked at yaw 5 (measured 2026-12-21: inner median 1.42 px, max 6.51 px; box 311 px).
    check_remade({*data + "/meshes/ict_facekit_neutral/ict_face_head_tri.obj"}, "reference/landmarks/ict_facekit.ibug68.json",
                 5.0, 2.0, 8.0);
}

TEST_CASE("reference/landmarks: the MediaPipe map fits the canonical face - ibug 18 to 68 facing the front", "[camera]") {
    auto data = test::shared_data_or_skip("MediaPipe canonical face");
    if (!data) return;
    auto mesh = load_obj(*data + "/meshes/mediapipe_canonical_face/canonical_face_model.obj");
    REQUIRE(mesh);
    auto map = load_mesh_landmarks(test::source_path("reference/landmarks/mediapipe_canonical_face.ibug68.json"));
    REQUIRE(map);
    const MapCheck c = check_map(*mesh, *map, "mediapipe_canonical_face.ibug68.json");
    // The jaw (ibug 1..17) is left out (--points 18-68): the mask ends at the face's outline, so dlib's jaw
    // contour lies on the mask's border (11-12 px median off on renders at yaw ±5, README). The rest is
    // there, in order, which is all the face core needs.
    REQUIRE(c.points == 51);
    for (std::size_t k = 0; k < map->points.size(); ++k) CHECK(map->points[k].name == "ibug_" + std::to_string(18 + k));
    CHECK(c.hidden == 0);
    INFO("symmetry (IOD units): inner median " << c.sym_inner_median << " max " << c.sym_inner_max << "; core "
                                                << c.core_triangles << ", IOD " << c.iod);
    // Measured 2026-12-21: mirrored to within 0.016 IOD (median 0.0083; IOD 5.82 cm); the core is 788 of the
    // mask's 898 triangles (all but its rim).
    CHECK(c.sym_inner_max <= 0.03);
    CHECK(c.core_triangles == 788);
}

TEST_CASE("reference/landmarks: the MediaPipe map is what landmark-map makes (dlib)", "[camera]") {
    auto data = test::shared_data_or_skip("MediaPipe canonical face");
    if (!data) return;
    // Checked at yaw -5 (measured 2026-12-21: inner median 2.79 px, max 6.86 px; box 536 px).
    check_remade({*data + "/meshes/mediapipe_canonical_face/canonical_face_model.obj", "--points", "18-68"},
                 "reference/landmarks/mediapipe_canonical_face.ibug68.json", -5.0, 3.5, 8.0);
}

TEST_CASE("reference/landmarks: the Lee Perry-Smith map is what landmark-map makes (dlib)", "[camera]") {
    auto data = test::shared_data_or_skip("Lee Perry-Smith mesh");
    if (!data) return;
    const std::string D = *data + "/meshes/lee_perry_smith/";
    check_remade({D + "LeePerrySmith.obj", "--texture", D + "Map-COL.jpg"}, "reference/landmarks/lee_perry_smith.ibug68.json");
}

TEST_CASE("reference/landmarks: the procedural head's map is what landmark-map makes (dlib)", "[camera]") {
    // The head and texture as `facetex synth --procedural` writes them (neither depends on --size); asked
    // only of a facetex with dlib (the sanitizer and emulator legs have none: no synth run for nothing).
    test::TempDir syn;
    auto r = test::run_cli({"landmark-map", syn.file("none.obj"), "-o", syn.file("m.json")});
    if (r.exit_code == 1 && r.err.find("built without dlib") != std::string::npos) {
        WARN("SKIPPED: facetex was built without dlib (FACETEX_DLIB=1 tools/setup installs it)");
        return;
    }
    r = test::run_cli({"--quiet", "synth", "--procedural", "--size", "256", "--supersample", "1", "-o", syn.file("s")});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    check_remade({syn.file("s/mesh.obj"), "--texture", syn.file("s/texture.png")}, "reference/landmarks/procedural_head.ibug68.json");
}
