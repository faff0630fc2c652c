// Landmark maps, rays into a mesh and the face core (SPEC.md §3.6); the maps of reference/landmarks/ checked
// on the shared meshes, and with dlib (when facetex is built with it) on photos they were not made from.
#include "facetex/head.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"

#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace facetex;

namespace {

Result<MeshLandmarkMap> map_of(const std::string& text) {
    auto j = parse_json(text, "map.json");
    if (!j) return j.error();
    return mesh_landmarks_from_json(*j, "map.json");
}

std::string error_of(const std::string& text) {
    auto m = map_of(text);
    REQUIRE_FALSE(m);
    return m.error().to_string();
}

// A 9 × 7 grid in the z = 0 plane (x 0..8, y 0..6), two triangles per cell, counter-clockwise seen from +z.
Mesh landmark_grid_mesh() {
    Mesh m;
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) m.positions.push_back(glm::vec3(static_cast<float>(x), static_cast<float>(y), 0.0f));
    for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 8; ++x) {
            const Index a = static_cast<Index>(y * 9 + x), b = a + 1, c = a + 9, d = a + 10;
            Triangle t1, t2;
            t1.p[0] = a, t1.p[1] = b, t1.p[2] = d;
            t2.p[0] = a, t2.p[1] = d, t2.p[2] = c;
            m.triangles.push_back(t1);
            m.triangles.push_back(t2);
        }
    return m;
}

// An ibug68 map on grid_mesh whose points 18..68 are the vertices of a small face: brows on row 5, eyes on
// row 4 (right eye x 2..3, left eye x 5..6), nose at x = 4, mouth on rows 1..2.
MeshLandmarkMap grid_face_map() {
    MeshLandmarkMap map;
    map.scheme = "ibug68";
    auto vid = [](int x, int y) { return static_cast<Index>(y * 9 + x); };
    auto add = [&](int i, Index v) {
        MeshPoint p;
        p.name = "ibug_" + std::to_string(i);
        p.vertex = v;
        map.points.push_back(p);
    };
    for (int i = 18; i <= 27; ++i) add(i, vid(i <= 22 ? 2 + (i - 18) / 3 : 5 + (i - 23) / 3, 5));
    for (int i = 28; i <= 36; ++i) add(i, vid(4, i <= 31 ? 4 : 3));
    for (int i = 37; i <= 42; ++i) add(i, vid(i % 2 ? 2 : 3, 4));
    for (int i = 43; i <= 48; ++i) add(i, vid(i % 2 ? 5 : 6, 4));
    for (int i = 49; i <= 68; ++i) add(i, vid(3 + (i % 3), 1 + (i % 2)));
    return map;
}

}  // namespace

TEST_CASE("landmark map: read - written back - positions of vertices and barycentric points", "[camera]") {
    auto m = map_of(R"({"scheme": "ibug68", "origin": "by hand",
                        "points": {"ibug_31": {"vertex": 3}, "ibug_9": {"triangle": 1, "bary": [0.25, 0.25, 0.5]}}})");
    REQUIRE(m);
    REQUIRE(m->points.size() == 2);
    CHECK(m->scheme == "ibug68");
    CHECK(m->origin == "by hand");
    CHECK(m->points[0].name == "ibug_31");
    CHECK(m->points[0].vertex == 3);
    CHECK(m->points[1].triangle == 1);
    CHECK(m->points[1].bary[2] == 0.5);
    CHECK(mesh_landmarks_to_json(*m).dump(-1) ==
          R"({"scheme":"ibug68","origin":"by hand","points":{"ibug_31":{"vertex":3},"ibug_9":{"triangle":1,"bary":[0.25,0.25,0.5]}}})");
    const Mesh g = landmark_grid_mesh();
    REQUIRE(check_mesh_landmarks(*m, g, "map.json"));
    CHECK(mesh_point_position(g, m->points[0]) == glm::dvec3(3.0, 0.0, 0.0));
    // Triangle 1 = (0, 10, 9): (0,0), (1,1), (0,1) → 0.25·(1,1) + 0.5·(0,1).
    CHECK(mesh_point_position(g, m->points[1]) == glm::dvec3(0.25, 0.75, 0.0));
    CHECK(find_mesh_point(*m, "ibug_9") == &m->points[1]);
    CHECK(find_mesh_point(*m, "ibug_10") == nullptr);
}

TEST_CASE("landmark map: bad files are errors at their line and column", "[camera]") {
    CHECK(error_of("[1]") == "map.json:1:1: error: landmark map: expected an object with \"scheme\" and \"points\"");
    CHECK(error_of(R"({"points": {}})") == "map.json:1:1: error: landmark map: missing \"scheme\"");
    CHECK(error_of(R"({"scheme": "ibug68"})") == "map.json:1:1: error: landmark map: missing \"points\"");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {}, "note": 1})") ==
          "map.json:1:44: error: landmark map: unknown member 'note' (expected scheme, origin, points)");
    CHECK(error_of("{\"scheme\": \"ibug68\",\n \"points\": {\"ibug_1\": {\"vertex\": -1}}}") ==
          "map.json:2:34: error: landmark map: point 'ibug_1': vertex: expected a non-negative integer id");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"vertex": 2.5}}})") ==
          "map.json:1:54: error: landmark map: point 'ibug_1': vertex: expected a non-negative integer id");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"vertex": 2, "triangle": 1, "bary": [1, 0, 0]}}})") ==
          "map.json:1:43: error: landmark map: point 'ibug_1': give either \"vertex\" or \"triangle\" with \"bary\"");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"triangle": 1}}})") ==
          "map.json:1:43: error: landmark map: point 'ibug_1': give either \"vertex\" or \"triangle\" with \"bary\"");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"triangle": 1, "bary": [1, 0]}}})") ==
          "map.json:1:67: error: landmark map: point 'ibug_1': bary must be an array of three numbers");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"triangle": 1, "bary": [1, "0", 0]}}})") ==
          "map.json:1:71: error: landmark map: point 'ibug_1': bary[1]: expected a finite number");
    CHECK(error_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"vertex": 1}, "ibug_1": {"vertex": 2}}})").find("duplicate") !=
          std::string::npos);
    auto m = map_of(R"({"scheme": "ibug68", "points": {"ibug_1": {"vertex": 63}, "ibug_2": {"triangle": 96, "bary": [1, 0, 0]}}})");
    REQUIRE(m);
    const Mesh g = landmark_grid_mesh();
    Status s = check_mesh_landmarks(*m, g, "map.json");
    REQUIRE_FALSE(s);
    CHECK(s.error().to_string() == "map.json: error: landmark map: point 'ibug_1': vertex 63 out of range (the mesh has 63 vertices)");
    m->points.erase(m->points.begin());
    s = check_mesh_landmarks(*m, g, "map.json");
    REQUIRE_FALSE(s);
    CHECK(s.error().to_string() == "map.json: error: landmark map: point 'ibug_2': triangle 96 out of range (the mesh has 96 triangles)");
}

TEST_CASE("cast_ray: the nearest hit with its barycentrics - front_only skips triangles facing away", "[camera]") {
    const Mesh g = landmark_grid_mesh();
    // Straight down onto (2.25, 3.5): cell (2, 3), triangle 2·(3·8 + 2) + 1 = 53 = (29, 39, 38).
    auto h = cast_ray(g, glm::dvec3(2.25, 3.5, 5.0), glm::dvec3(0.0, 0.0, -1.0), true);
    REQUIRE(h);
    CHECK(h->triangle == 53);
    CHECK(h->t == 5.0);
    CHECK(h->bary[0] == 0.5);
    CHECK(h->bary[1] == 0.25);
    CHECK(h->bary[2] == 0.25);
    // From below the grid faces away: hit both ways, not front_only.
    CHECK(cast_ray(g, glm::dvec3(2.25, 3.5, -5.0), glm::dvec3(0.0, 0.0, 1.0), false));
    CHECK_FALSE(cast_ray(g, glm::dvec3(2.25, 3.5, -5.0), glm::dvec3(0.0, 0.0, 1.0), true));
    CHECK_FALSE(cast_ray(g, glm::dvec3(9.5, 3.5, 5.0), glm::dvec3(0.0, 0.0, -1.0), true));
    // A camera's centre ray goes through its target.
    const Camera cam = orbit_camera(glm::vec3(0.0f), glm::vec3(8.0f, 6.0f, 0.0f), 0.0, 0.0, 20.0, 30.0, 64, 48);
    glm::dvec3 o, d;
    camera_pixel_ray(cam, 32.0, 24.0, o, d);
    auto c = cast_ray(g, o, d, true);
    REQUIRE(c);
    const glm::dvec3 p = o + (c->t * d);
    CHECK(std::fabs(p.x - 4.0) < 1e-5);
    CHECK(std::fabs(p.y - 3.0) < 1e-5);
}

TEST_CASE("face core: the hull of brows - eyes - nose and mouth with its margin in the face's own frame", "[camera]") {
    const Mesh g = landmark_grid_mesh();
    const MeshLandmarkMap map = grid_face_map();
    auto fc = face_core(g, map);
    REQUIRE(fc);
    CHECK(fc->iod == 3.0);
    CHECK(fc->origin == glm::dvec3(4.0, 4.0, 0.0));
    CHECK(fc->x == glm::dvec3(1.0, 0.0, 0.0));
    CHECK(fc->y == glm::dvec3(0.0, 1.0, 0.0));
    CHECK(fc->z == glm::dvec3(0.0, 0.0, 1.0));
    // Hull: x 2..6, y 1..5 minus the corners the mouth (x 3..5 on rows 1..2) leaves out; margin 3/8 IOD =
    // 1.125 grid units. Count the zones.
    std::size_t z1 = 0, z2 = 0;
    for (std::uint8_t z : fc->in_core) {
        if (z == 1) ++z1;
        if (z == 2) ++z2;
    }
    CHECK(fc->triangles == z1 + z2);
    CHECK(z2 > 0);
    CHECK(z1 > 0);
    // The cell at (4, 3) (in the hull) and the corner cell (0, 0) (2 units from it) are zone 2 and 0.
    CHECK(fc->in_core[2 * (3 * 8 + 4)] == 2);
    CHECK(fc->in_core[0] == 0);
    // Moved and scaled meshes give the same core: the frame follows the landmarks.
    Mesh moved = g;
    for (glm::vec3& p : moved.positions) p = p * 2.0f + glm::vec3(10.0f, -3.0f, 7.0f);
    auto fm = face_core(moved, map);
    REQUIRE(fm);
    CHECK(fm->in_core == fc->in_core);
    CHECK(fm->iod == 6.0);
    // The depth band: a copy of the grid 2 IOD behind is not the face.
    FaceCoreOptions shallow;
    shallow.depth = 0.0;
    Mesh two = g;
    const std::size_t nv = two.positions.size(), nt = two.triangles.size();
    for (std::size_t v = 0; v < nv; ++v) two.positions.push_back(two.positions[v] - glm::vec3(0.0f, 0.0f, 6.0f));
    for (std::size_t t = 0; t < nt; ++t) {
        Triangle tr = two.triangles[t];
        for (Index& p : tr.p) p += static_cast<Index>(nv);
        two.triangles.push_back(tr);
    }
    auto f2 = face_core(two, map, shallow);
    REQUIRE(f2);
    for (std::size_t t = 0; t < nt; ++t) CHECK(f2->in_core[nt + t] == 0);
    CHECK(std::vector<std::uint8_t>(f2->in_core.begin(), f2->in_core.begin() + static_cast<std::ptrdiff_t>(nt)) == fc->in_core);
}

TEST_CASE("face core: errors name what the map lacks", "[camera]") {
    const Mesh g = landmark_grid_mesh();
    MeshLandmarkMap map = grid_face_map();
    map.scheme = "mp468";
    CHECK(face_core(g, map).error().message == "face core: the landmark map's scheme is 'mp468', expected ibug68");
    map = grid_face_map();
    map.points.erase(map.points.begin() + 20);  // ibug_38
    CHECK(face_core(g, map).error().message ==
          "face core: the map has no ibug_38 (the face core needs ibug_18 ... ibug_68: brows, nose, eyes, mouth)");
    map = grid_face_map();
    for (MeshPoint& p : map.points) p.vertex = 40;
    CHECK(face_core(g, map).error().message == "face core: the eye centres coincide");
    map = grid_face_map();
    for (MeshPoint& p : map.points)
        if (p.name >= "ibug_49" && p.name.size() == 7) p.vertex = 4 * 9 + 4;  // mouth on the eye line
    CHECK(face_core(g, map).error().message == "face core: the mouth is on the line through the eyes");
}

TEST_CASE("reference/landmarks: the Lee Perry-Smith map fits its mesh and gives the face core", "[camera]") {
    auto data = test::shared_data_or_skip("Lee Perry-Smith mesh");
    if (!data) return;
    auto mesh = load_obj(*data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    REQUIRE(mesh);
    auto map = load_mesh_landmarks(test::source_path("reference/landmarks/lee_perry_smith.ibug68.json"));
    REQUIRE(map);
    CHECK(map->points.size() == 68);
    REQUIRE(check_mesh_landmarks(*map, *mesh, "lee_perry_smith.ibug68.json"));
    auto fc = face_core(*mesh, *map);
    REQUIRE(fc);
    // The face faces +Z, up +Y, the subject's left +X (the mesh's convention, SPEC.md §3.5).
    CHECK(fc->z.z > 0.95);
    CHECK(fc->y.y > 0.95);
    CHECK(fc->x.x > 0.95);
    // 8161 of the mesh's 17684 triangles (of them the lps_flat views see 4426: the rest is inside the eye
    // and mouth slits and the nostrils).
    CHECK(fc->triangles == 8161);
}

TEST_CASE("reference/landmarks: the procedural head's map fits the built-in head", "[camera]") {
    const Mesh head = procedural_head_mesh();
    auto map = load_mesh_landmarks(test::source_path("reference/landmarks/procedural_head.ibug68.json"));
    REQUIRE(map);
    CHECK(map->points.size() == 68);
    REQUIRE(check_mesh_landmarks(*map, head, "procedural_head.ibug68.json"));
    auto fc = face_core(head, *map);
    REQUIRE(fc);
    CHECK(fc->z.z > 0.95);
    CHECK(fc->y.y > 0.95);
    INFO("core " << fc->triangles << ", IOD " << fc->iod);
    // The eye sockets of SPEC.md §3.5 are at θ = ±17°: IOD ≈ 2·1.72·sin 17° ≈ 1.0 on the head's 1.72 radius.
    CHECK(fc->iod > 0.8);
    CHECK(fc->iod < 1.2);
    CHECK(fc->triangles == 1317);
}

TEST_CASE("facetex landmarks: dlib on the corrected lps_flat photos against the Lee Perry-Smith map", "[camera]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const std::string P = *data + "/captures/lps_flat/photos";
    auto r = test::run_cli({"--quiet", "landmarks", P + "/front.png", P + "/left.png", "--compare-map",
                            test::source_path("reference/landmarks/lee_perry_smith.ibug68.json"), "--mesh",
                            *data + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--cameras", P + "/cameras.json",
                            "-o", out.file("l.json"), "--report", out.file("r.json")}, 300);
    if (r.exit_code == 1 && r.err.find("built without dlib") != std::string::npos) {
        WARN("SKIPPED: facetex was built without dlib (FACETEX_DLIB=1 tools/setup installs it)");
        return;
    }
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto pins = load_json(out.file("l.json"));
    REQUIRE(pins);
    REQUIRE(pins->find("views")->find("front")->size() == 68);
    auto doc = load_json(out.file("r.json"));
    REQUIRE(doc);
    CHECK(doc->find("detections")->find("front")->find("faces")->as_number() == 1);
    const Json* inner = doc->find("compare_map")->find("front")->find("inner_18_68");
    // The issue's bar (inner points: median <= 3 px, max <= 8 px). Measured 2026-12-20: median 1.81, max 7.79
    // (eyes: median 4.97 px; the scan's eyes are slits whose dark inside dlib follows differently in the two
    // renderers' views).
    INFO("front inner: median " << inner->find("median_px")->as_number() << ", max " << inner->find("max_px")->as_number());
    CHECK(inner->find("points")->as_number() == 51);
    CHECK(inner->find("median_px")->as_number() <= 3.0);
    CHECK(inner->find("max_px")->as_number() <= 8.0);
    // Side views: what dlib finds at 45 degrees, reported (README), not held to the frontal bar.
    CHECK(doc->find("compare_map")->find("left")->find("inner_18_68")->find("points")->as_number() == 51);
}

TEST_CASE("facetex landmarks and landmark-map: usage and data errors", "[camera]") {
    test::TempDir out;
    auto r = test::run_cli({"landmarks", "/nonexistent.png", "-o", out.file("l.json")});
    CHECK(r.exit_code == 1);
    CHECK_FALSE(test::file_exists(out.file("l.json")));
    r = test::run_cli({"landmark-map", "/nonexistent.obj", "-o", out.file("m.json")});
    if (r.err.find("built without dlib") != std::string::npos) {
        CHECK(r.exit_code == 1);  // the command is there and says what it needs
        return;
    }
    // Without --texture the mesh is drawn shaded (--shade lambert): the missing mesh is the error.
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("/nonexistent.obj") != std::string::npos);
    CHECK_FALSE(test::file_exists(out.file("m.json")));
    r = test::run_cli({"landmark-map", "/nonexistent.obj", "--shade", "unlit", "-o", out.file("m.json")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--shade unlit needs --texture T.png") != std::string::npos);
    r = test::run_cli({"landmark-map", "/nonexistent.obj", "--shade", "phong", "-o", out.file("m.json")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("option --shade: expected unlit or lambert") != std::string::npos);
    for (const char* bad : {"0-68", "18-69", "30-20", "a", "18-68,"}) {
        INFO(bad);
        r = test::run_cli({"landmark-map", "/nonexistent.obj", "--points", bad, "-o", out.file("m.json")});
        CHECK(r.exit_code == 2);
        CHECK(r.err.find("option --points: expected ibug ids 1..68 as A-B,C,...") != std::string::npos);
    }
}
