// Tests of the thesis parametrization and the pinhole camera (SPEC.md §3.1, §3.2).
#include "facetex/head.hpp"
#include "facetex/project.hpp"

#include <catch2/catch.hpp>

#include <set>

using namespace facetex;

namespace {

// A 7 x 4 vertex grid in x (columns 0..6, x = column) and y (rows 0..3, y = 0.5 row) with a small asymmetric z
// relief; cell (i, j) is split into (a, d, c) and (a, c, b) with a = (i, j), b = (i+1, j), c = (i+1, j+1),
// d = (i, j+1): centroids at x = i + 1/3 and i + 2/3.
Mesh grid_mesh() {
    Mesh m;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 7; ++i)
            m.positions.push_back(glm::vec3(static_cast<float>(i), 0.5f * static_cast<float>(j),
                                            0.125f * static_cast<float>((i * 3 + j * 5) % 7) - 0.25f));
    auto V = [](int i, int j) { return static_cast<Index>(j * 7 + i); };
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 6; ++i) {
            Triangle t1, t2;
            t1.p[0] = V(i, j); t1.p[1] = V(i, j + 1); t1.p[2] = V(i + 1, j + 1);
            t2.p[0] = V(i, j); t2.p[1] = V(i + 1, j + 1); t2.p[2] = V(i + 1, j);
            m.triangles.push_back(t1);
            m.triangles.push_back(t2);
        }
    return m;
}

}  // namespace

TEST_CASE("thesis perspective (3.5): hand-computed values", "[project]") {
    ThesisParams p;
    glm::dvec2 o;
    // On the view plane (z = zvp) a point projects onto itself: (0.5 * 1.9) / 1.9 = 0.5 exactly, xprp term 0.
    REQUIRE(thesis_perspective({0.5, -0.25, 0.1}, p, &o));
    CHECK(o.x == 0.5);
    CHECK(o.y == -0.25);
    // zprp = 2, zvp = 0, xprp = 0: xp = 2x / (2 - z); z = 1 doubles x and y.
    p.zvp = 0.0;
    p.xprp = 0.0;
    p.yprp = 0.0;
    REQUIRE(thesis_perspective({0.75, -0.375, 1.0}, p, &o));
    CHECK(o.x == 1.5);
    CHECK(o.y == -0.75);
    // xprp = 1, yprp = -3: a point on the axis at z = 1 lands at (-xprp, -yprp) * (z - zvp) / (zprp - z).
    p.xprp = 1.0;
    p.yprp = -3.0;
    REQUIRE(thesis_perspective({0.0, 0.0, 1.0}, p, &o));
    CHECK(o.x == -1.0);
    CHECK(o.y == 3.0);
    // Defaults: x = 0.5, z = 0.6: (0.5 * 1.9) / 1.4 + (-1.2 * -0.5) / 1.4 = 1.55 / 1.4.
    ThesisParams d;
    REQUIRE(thesis_perspective({0.5, 0.3, 0.6}, d, &o));
    CHECK(o.x == Approx(1.55 / 1.4).epsilon(1e-15));
    CHECK(o.y == Approx((0.3 * 1.9 + 0.2 * 0.5) / 1.4).epsilon(1e-15));
    // z >= zprp: no value, no crash.
    glm::dvec2 untouched(7.0, 7.0);
    CHECK_FALSE(thesis_perspective({0.0, 0.0, 2.0}, d, &untouched));
    CHECK_FALSE(thesis_perspective({0.0, 0.0, 3.5}, d, &untouched));
    CHECK(untouched == glm::dvec2(7.0, 7.0));
}

TEST_CASE("thesis rotation about y: exact at multiples of 90 degrees - centre honoured", "[project]") {
    // R_y(90): +X goes to -Z, -X (the subject's right cheek) comes to the front (+Z).
    CHECK(thesis_rotate_y({1.0, 2.0, 0.0}, 90.0, 0.0, 0.0) == glm::dvec3(0.0, 2.0, -1.0));
    CHECK(thesis_rotate_y({-1.0, 0.5, 0.0}, 90.0, 0.0, 0.0) == glm::dvec3(0.0, 0.5, 1.0));
    CHECK(thesis_rotate_y({2.0, 0.0, 0.0}, 90.0, 1.0, 0.0) == glm::dvec3(1.0, 0.0, -1.0));
    CHECK(thesis_rotate_y({0.0, 0.0, 1.0}, 180.0, 0.0, 0.5) == glm::dvec3(0.0, 0.0, 0.0));
    // degreeL = 45 turns the direction a yaw -45 camera looks from toward +Z.
    const double h = 0.70710678118654752;
    const glm::dvec3 r = thesis_rotate_y({-h, 0.0, h}, 45.0, 0.0, 0.0);
    CHECK(r.x == Approx(0.0).margin(1e-15));
    CHECK(r.z == Approx(1.0).epsilon(1e-15));
}

TEST_CASE("thesis assignment by centroid x: ties go to the middle", "[project]") {
    CHECK(thesis_assign(0.0, 0.0, 3.0, 1.0, 2.0) == ThesisPart::Middle);   // centroid exactly face_min
    CHECK(thesis_assign(0.0, 0.0, 6.0, 1.0, 2.0) == ThesisPart::Middle);   // exactly face_max
    CHECK(thesis_assign(0.0, 0.0, 2.9, 1.0, 2.0) == ThesisPart::Left);
    CHECK(thesis_assign(0.0, 0.0, 6.1, 1.0, 2.0) == ThesisPart::Right);
    CHECK(std::string(thesis_part_name(ThesisPart::Left)) == "left");
    CHECK(std::string(thesis_part_name(ThesisPart::Right)) == "right");
}

TEST_CASE("thesis split counts on an asymmetric grid", "[project]") {
    const Mesh m = grid_mesh();
    ThesisParams p;
    p.has_face_min = true;
    p.face_min = 1.7;
    p.has_face_max = true;
    p.face_max = 4.5;
    auto r = thesis_parametrize(m, p);
    REQUIRE(r.ok());
    // Left: centroids 0.33, 0.67, 1.33, 1.67 per row; right: 4.67, 5.33, 5.67 per row.
    CHECK(r->triangle_count[0] == 12);
    CHECK(r->triangle_count[1] == 15);
    CHECK(r->triangle_count[2] == 9);
    // Vertices: left uses columns 0..2 (12); middle columns 2..4 plus column 5 rows 1..3, from the (a, d, c)
    // triangles at i = 4 (centroid 4.33, corners (4, j), (4, j+1), (5, j+1)) (15); right column 4 rows 0..2,
    // from the (a, c, b) triangles at i = 4, and columns 5 and 6 (11).
    CHECK(r->parts[0].vertices.size() == 12);
    CHECK(r->parts[1].vertices.size() == 15);
    CHECK(r->parts[2].vertices.size() == 11);
    // Middle: column 5 rows 1..3 (from (a, d, c) at i = 4), not row 0.
    const auto& mid = r->parts[1].vertices;
    CHECK(std::find(mid.begin(), mid.end(), Index(5)) == mid.end());
    CHECK(std::find(mid.begin(), mid.end(), Index(12)) != mid.end());
    // Every triangle in exactly one part; faces index the part's own vertices; sorted vertex lists.
    std::set<Index> all;
    for (const auto& part : r->parts) {
        for (Index t : part.triangles) CHECK(all.insert(t).second);
        CHECK(std::is_sorted(part.vertices.begin(), part.vertices.end()));
        for (std::size_t f = 0; f < part.faces.size(); ++f)
            for (int k = 0; k < 3; ++k) {
                REQUIRE(part.faces[f][k] < part.vertices.size());
                CHECK(part.vertices[part.faces[f][k]] == m.triangles[part.triangles[f]].p[k]);
            }
    }
    CHECK(all.size() == m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const double c = t % 2 == 0 ? 1.0 / 3.0 : 2.0 / 3.0;
        const double x = static_cast<double>((t / 2) % 6) + c;
        const ThesisPart want = x < 1.7 ? ThesisPart::Left : (x > 4.5 ? ThesisPart::Right : ThesisPart::Middle);
        CHECK(r->triangle_part[t] == want);
    }
}

TEST_CASE("thesis derived split planes and normalisation", "[project]") {
    const Mesh m = grid_mesh();
    ThesisParams p;
    auto r = thesis_parametrize(m, p);
    REQUIRE(r.ok());
    // x in [0, 6]: face_min = 0 + 6 * fl(1/3), face_max = 0 + 6 * fl(2/3).
    CHECK(r->face_min == 6.0 * (1.0 / 3.0));
    CHECK(r->face_max == 6.0 * (2.0 / 3.0));
    // face_min ~ 2, face_max ~ 4: left i = 0, 1 (4 per row), middle i = 2, 3, right i = 4, 5.
    CHECK(r->triangle_count[0] == 12);
    CHECK(r->triangle_count[1] == 12);
    CHECK(r->triangle_count[2] == 12);
    // Bounding box x [0, 6], y [0, 1.5], z [-0.25, 0.5]: centre (3, 0.75, 0.125), half extent 3.
    CHECK(r->center == glm::dvec3(3.0, 0.75, 0.125));
    CHECK(r->half_extent == 3.0);
    // The middle part is not rotated: vertex 3 = (3, 0, z) → (0, -0.25, (z - 0.125) / 3).
    const auto& mid = r->parts[1];
    const auto it = std::find(mid.vertices.begin(), mid.vertices.end(), Index(3));
    REQUIRE(it != mid.vertices.end());
    const glm::dvec3 q = mid.rotated[static_cast<std::size_t>(it - mid.vertices.begin())];
    CHECK(q.x == 0.0);
    CHECK(q.y == -0.25);
    CHECK(q.z == (static_cast<double>(m.positions[3].z) - 0.125) / 3.0);
}

TEST_CASE("thesis unit square and photo mapping", "[project]") {
    const Mesh m = grid_mesh();
    ThesisParams p;
    p.map[1] = ThesisViewMap{200.0, 100.0, 10.0, 20.0};
    for (bool aspect : {true, false}) {
        p.keep_aspect = aspect;
        auto r = thesis_parametrize(m, p);
        REQUIRE(r.ok());
        for (const auto& part : r->parts) {
            REQUIRE(!part.unit.empty());
            double mn[2] = {1e9, 1e9}, mx[2] = {-1e9, -1e9};
            for (const auto& uv : part.unit) {
                mn[0] = std::min(mn[0], uv.x);
                mn[1] = std::min(mn[1], uv.y);
                mx[0] = std::max(mx[0], uv.x);
                mx[1] = std::max(mx[1], uv.y);
            }
            const double w = part.planar_max[0] - part.planar_min[0], h = part.planar_max[1] - part.planar_min[1];
            if (!aspect) {
                CHECK(mn[0] == 0.0);
                CHECK(mn[1] == 0.0);
                CHECK(mx[0] == 1.0);
                CHECK(mx[1] == 1.0);
            } else if (w >= h) {
                CHECK(mn[0] == 0.0);
                CHECK(mx[0] == 1.0);
                CHECK((mn[1] + mx[1]) == Approx(1.0).epsilon(1e-12));  // centred
            }
        }
        const auto& mid = r->parts[1];
        for (std::size_t i = 0; i < mid.unit.size(); ++i) {
            CHECK(mid.pixels[i].x == 10.0 + mid.unit[i].x * 200.0);
            CHECK(mid.pixels[i].y == 20.0 + (1.0 - mid.unit[i].y) * 100.0);
        }
    }
}

TEST_CASE("thesis errors", "[project]") {
    Mesh empty;
    empty.positions.push_back(glm::vec3(0.0f));
    CHECK(thesis_parametrize(empty, {}).error().message == "thesis: the mesh has no triangles");

    Mesh m = grid_mesh();
    m.triangles[5].p[2] = 99;
    CHECK(thesis_parametrize(m, {}).error().message ==
          "thesis: triangle 5 corner 2: position index 99 out of range (mesh has 28 positions)");

    m = grid_mesh();
    ThesisParams p;
    p.has_face_min = p.has_face_max = true;
    p.face_min = 3.0;
    p.face_max = 2.0;
    CHECK(thesis_parametrize(m, p).error().message == "thesis: face_min (3) is greater than face_max (2)");

    p = ThesisParams();
    p.zvp = 2.0;
    CHECK(thesis_parametrize(m, p).error().message == "thesis: zvp (2) must be less than zprp (2)");

    p = ThesisParams();
    p.degreeR = std::numeric_limits<double>::quiet_NaN();
    CHECK(thesis_parametrize(m, p).error().message == "thesis: parameter degreeR is not finite");

    // Raw coordinates with a vertex on the reference plane z = zprp: an error value naming it.
    p = ThesisParams();
    p.normalize_mesh = false;
    p.has_face_min = p.has_face_max = true;
    p.face_min = -1.0;
    p.face_max = 10.0;
    m.positions[9].z = 2.0f;
    CHECK(thesis_parametrize(m, p).error().message ==
          "thesis: vertex 9 of the middle part is at or behind the projection reference point (z = 2 >= zprp = 2)");
    m.positions[9].z = 5.0f;
    CHECK(thesis_parametrize(m, p).error().message ==
          "thesis: vertex 9 of the middle part is at or behind the projection reference point (z = 5 >= zprp = 2)");

    // All vertices coincide.
    Mesh dot;
    dot.positions.assign(3, glm::vec3(1.0f, 2.0f, 0.5f));
    dot.triangles.resize(1);
    dot.triangles[0].p[0] = 0; dot.triangles[0].p[1] = 1; dot.triangles[0].p[2] = 2;
    CHECK(thesis_parametrize(dot, {}).error().message == "thesis: the mesh is degenerate (all its vertices coincide)");
    // A part that projects to a single point (un-normalised so the coincident vertices survive).
    ThesisParams raw;
    raw.normalize_mesh = false;
    CHECK(thesis_parametrize(dot, raw).error().message == "thesis: the middle part projects to a single point");
}

TEST_CASE("thesis on the procedural head: every triangle once - parts symmetric", "[project]") {
    const Mesh head = procedural_head_mesh();
    auto r = thesis_parametrize(head, {});
    REQUIRE(r.ok());
    CHECK(r->triangle_count[0] + r->triangle_count[1] + r->triangle_count[2] == head.triangles.size());
    CHECK(r->triangle_count[0] == r->triangle_count[2]);  // the head is mirror-symmetric in x
    CHECK(r->triangle_count[0] > 0);
    CHECK(r->triangle_count[1] > r->triangle_count[0]);
    for (const auto& part : r->parts)
        for (const auto& uv : part.unit) {
            CHECK(uv.x >= 0.0);
            CHECK(uv.x <= 1.0);
            CHECK(uv.y >= 0.0);
            CHECK(uv.y <= 1.0);
        }
}

TEST_CASE("thesis view map fit recovers scale and offset", "[project]") {
    const ThesisViewMap want{640.0, -480.5, 12.25, 700.0};
    std::vector<glm::dvec2> unit = {{0.0, 0.0}, {1.0, 0.25}, {0.5, 1.0}, {0.125, 0.75}, {0.875, 0.5}};
    std::vector<glm::dvec2> px;
    for (const auto& u : unit)
        px.push_back({want.offset_x + u.x * want.scale_x, want.offset_y + (1.0 - u.y) * want.scale_y});
    auto m = thesis_fit_view_map(unit, px);
    REQUIRE(m.ok());
    CHECK(m->scale_x == Approx(want.scale_x).epsilon(1e-14));
    CHECK(m->scale_y == Approx(want.scale_y).epsilon(1e-14));
    CHECK(m->offset_x == Approx(want.offset_x).epsilon(1e-14));
    CHECK(m->offset_y == Approx(want.offset_y).epsilon(1e-14));
    CHECK(thesis_fit_view_map({{0.5, 0.1}}, {{1.0, 2.0}}).error().message ==
          "thesis view map: need at least 2 points, got 1");
    CHECK(thesis_fit_view_map({{0.5, 0.1}, {0.5, 0.9}}, {{1.0, 2.0}, {3.0, 4.0}}).error().message ==
          "thesis view map: all points have the same u (or are not finite)");
    CHECK(thesis_fit_view_map({{0.5, 0.1}}, {}).error().message == "thesis view map: point counts differ (1 vs 0)");
}

// ------------------------------------------------------------------------------------------------------
// Pinhole camera
// ------------------------------------------------------------------------------------------------------

TEST_CASE("pinhole projection: hand-computed pixels", "[project]") {
    PinholeCamera c;
    c.width = 101;
    c.height = 81;
    c.fx = 100.0;
    c.fy = 80.0;
    c.cx = 50.5;
    c.cy = 40.0;
    c.t[2] = -10.0;  // camera at the origin's +Z side: world origin 10 units in front
    glm::dvec2 px;
    REQUIRE(pinhole_project(c, {1.0, 2.0, 0.0}, &px));
    CHECK(px.x == 60.5);   // 50.5 + 100 * 1 / 10
    CHECK(px.y == 24.0);   // 40 - 80 * 2 / 10 (y down)
    REQUIRE(pinhole_project(c, {-2.5, -1.25, 5.0}, &px));
    CHECK(px.x == 0.5);    // 50.5 + 100 * -2.5 / 5: the centre of column 0
    CHECK(px.y == 60.0);
    // Behind or on the camera plane: no value.
    glm::dvec2 keep(3.0, 4.0);
    CHECK_FALSE(pinhole_project(c, {0.0, 0.0, 10.0}, &keep));
    CHECK_FALSE(pinhole_project(c, {0.0, 0.0, 11.0}, &keep));
    CHECK(keep == glm::dvec2(3.0, 4.0));
}

TEST_CASE("pinhole from an OpenGL view matrix (captures/*/cameras.json) and back", "[project]") {
    // The "left" view of captures/lps_flat/photos/cameras.json.
    const double view[16] = {0.707106781, 0, -0.707106781, 0, -0, 1, -0, 0, 0.707106781, 0, 0.707106781, 0,
                             7.08067055e-06, -0, -21.1065926, 1};
    const PinholeCamera c = pinhole_from_gl_view(view, 1910.81001, 1910.81001, 512, 512, 1024, 1024);
    CHECK(c.R[0][0] == 0.707106781);
    CHECK(c.R[0][2] == 0.707106781);
    CHECK(c.R[2][0] == -0.707106781);
    CHECK(c.t[2] == -21.1065926);
    double back[16];
    pinhole_to_gl_view(c, back);
    for (int i = 0; i < 16; ++i) CHECK(back[i] == view[i]);
    // The target (origin) projects to the image centre; +X of the world goes right, +Y goes up (smaller rows).
    glm::dvec2 px;
    REQUIRE(pinhole_project(c, {0.0, 0.0, 0.0}, &px));
    CHECK(px.x == Approx(512.0).margin(1e-3));
    CHECK(px.y == 512.0);
    glm::dvec2 up;
    REQUIRE(pinhole_project(c, {0.0, 1.0, 0.0}, &up));
    CHECK(up.y < px.y);

    // pinhole_look_at reproduces the same camera from eye/target/up/fovy.
    auto la = pinhole_look_at({-14.9246198, 0, 14.9246098}, {0, 0, -1.00135803e-05}, {0, 1, 0}, 30.0, 1024, 1024);
    REQUIRE(la.ok());
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) CHECK(la->R[r][k] == Approx(c.R[r][k]).margin(1e-8));
        CHECK(la->t[r] == Approx(c.t[r]).margin(1e-5));
    }
    CHECK(la->fy == Approx(1910.81001).epsilon(1e-8));
    CHECK(la->fx == la->fy);
    CHECK(la->cx == 512.0);
}

TEST_CASE("pinhole look-at errors", "[project]") {
    CHECK(pinhole_look_at({0, 0, 1}, {0, 0, 1}, {0, 1, 0}, 30, 10, 10).error().message ==
          "look-at: eye and target coincide");
    CHECK(pinhole_look_at({0, 5, 0}, {0, 0, 0}, {0, 1, 0}, 30, 10, 10).error().message ==
          "look-at: up is parallel to the view direction");
    CHECK(pinhole_look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 180, 10, 10).error().message ==
          "look-at: fovy_deg must be in (0, 180), got 180");
    CHECK(pinhole_look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 30, 0, 10).error().message ==
          "look-at: image size 0x10 must be positive");
}

TEST_CASE("thesis parameter file and landmark file", "[project]") {
    auto j = parse_json(R"({
  "method": "thesis",
  "face_min": -1.25, "degreeL": 40, "zvp": 0.2, "keep_aspect": false,
  "centerR": [0.5, -0.25],
  "views": {"front": {"scale": [700, 650.5], "offset": [150, 100]}}
})", "P.json");
    REQUIRE(j.ok());
    auto p = thesis_params_from_json(*j, "P.json");
    REQUIRE(p.ok());
    CHECK(p->has_face_min);
    CHECK(p->face_min == -1.25);
    CHECK_FALSE(p->has_face_max);
    CHECK(p->degreeL == 40.0);
    CHECK(p->degreeR == -45.0);
    CHECK(p->zvp == 0.2);
    CHECK(p->zprp == 2.0);
    CHECK_FALSE(p->keep_aspect);
    CHECK(p->centerR_x == 0.5);
    CHECK(p->centerR_z == -0.25);
    CHECK(p->map[1].scale_y == 650.5);
    CHECK(p->map[1].offset_x == 150.0);
    CHECK(p->map[0].scale_x == 1.0);

    auto err = [](const char* text) {
        auto jj = parse_json(text, "P.json");
        REQUIRE(jj.ok());
        return thesis_params_from_json(*jj, "P.json").error().to_string();
    };
    CHECK(err("{\"degreel\": 45}") == "P.json:1:13: error: thesis parameters: unknown member 'degreel'");
    CHECK(err("{\n  \"zprp\": \"2\"}") == "P.json:2:11: error: zprp: expected a finite number");
    CHECK(err("{\"centerL\": [1]}") == "P.json:1:13: error: centerL: expected an array of 2 numbers");
    CHECK(err("{\"views\": {\"top\": {}}}") ==
          "P.json:1:19: error: views: unknown view 'top' (expected left, front or right)");
    CHECK(err("{\"method\": \"pinhole\"}") == "P.json:1:12: error: method: expected \"thesis\" in a thesis parameter file");

    auto lj = parse_json(R"({"views": {"front": [{"vertex": 12, "x": 100.5, "y": 200.25}, {"x": 1, "y": 2, "vertex": 7}],
 "left": []}})", "L.json");
    REQUIRE(lj.ok());
    auto lm = landmarks_from_json(*lj, "L.json");
    REQUIRE(lm.ok());
    REQUIRE(lm->size() == 2);
    CHECK((*lm)[0].name == "front");
    REQUIRE((*lm)[0].points.size() == 2);
    CHECK((*lm)[0].points[0].vertex == 12);
    CHECK((*lm)[0].points[0].x == 100.5);
    CHECK((*lm)[0].points[1].vertex == 7);
    CHECK((*lm)[0].points[1].y == 2.0);
    CHECK((*lm)[1].name == "left");
    auto lerr = [](const char* text) {
        auto jj = parse_json(text, "L.json");
        REQUIRE(jj.ok());
        return landmarks_from_json(*jj, "L.json").error().to_string();
    };
    CHECK(lerr(R"({"views": {"front": [{"vertex": 1.5, "x": 1, "y": 2}]}})") ==
          "L.json:1:33: error: landmarks: view 'front' point 0: vertex must be a non-negative integer id");
    CHECK(lerr(R"({"views": {"front": [{"vertex": 1, "x": 1}]}})") ==
          "L.json:1:22: error: landmarks: view 'front' point 0: needs vertex or name, and x and y");
    CHECK(lerr(R"({"view": {}})") == "L.json:1:10: error: landmarks: unknown member 'view' (expected views, scheme, detector, "
                                      "detections, compare_map)");
}

TEST_CASE("orbit camera: the cameras.json convention and roll", "[project]") {
    OrbitCamera o;
    o.yaw_deg = -45.0;
    o.distance = 21.1065926;
    o.target = glm::dvec3(0.0, 0.0, -1.00135803e-05);
    o.fovy_deg = 30.0;
    o.width = o.height = 1024;
    auto c = pinhole_orbit(o);
    REQUIRE(c.ok());
    // captures/lps_flat "left": eye (-14.9246198, 0, 14.9246098).
    const double view[16] = {0.707106781, 0, -0.707106781, 0, -0, 1, -0, 0, 0.707106781, 0, 0.707106781, 0,
                             7.08067055e-06, -0, -21.1065926, 1};
    const PinholeCamera ref = pinhole_from_gl_view(view, 1910.81001, 1910.81001, 512, 512, 1024, 1024);
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) CHECK(c->R[r][k] == Approx(ref.R[r][k]).margin(1e-8));
        CHECK(c->t[r] == Approx(ref.t[r]).margin(1e-6));
    }
    // Roll 90: world up goes to image right.
    o.yaw_deg = 0.0;
    o.target = glm::dvec3(0.0);
    o.roll_deg = 90.0;
    auto r = pinhole_orbit(o);
    REQUIRE(r.ok());
    glm::dvec2 centre, up;
    REQUIRE(pinhole_project(*r, {0.0, 0.0, 0.0}, &centre));
    REQUIRE(pinhole_project(*r, {0.0, 1.0, 0.0}, &up));
    CHECK(centre == glm::dvec2(512.0, 512.0));
    CHECK(up.x > 600.0);
    CHECK(up.y == 512.0);
    o.pitch_deg = 90.0;
    CHECK(pinhole_orbit(o).error().message == "orbit camera: pitch_deg must be in (-90, 90), got 90");
    o.pitch_deg = 0.0;
    o.distance = 0.0;
    CHECK(pinhole_orbit(o).error().message == "orbit camera: distance must be positive, got 0");
}

TEST_CASE("thesis charts atlas: three cells - margins - per-part texcoords", "[project]") {
    Mesh m = grid_mesh();
    ThesisParams p;
    p.has_face_min = p.has_face_max = true;
    p.face_min = 1.7;
    p.face_max = 4.5;
    auto r = thesis_parametrize(m, p);
    REQUIRE(r.ok());
    thesis_chart_uvs(*r, m, 0.125);
    // One texcoord per (part, vertex): 12 + 15 + 11.
    REQUIRE(m.texcoords.size() == 38);
    // Left chart fills [0.125, 0.375] x [0.625, 0.875]: its first texcoord is unit[0] mapped.
    const glm::dvec2 u0 = r->parts[0].unit[0];
    CHECK(m.texcoords[0].x == static_cast<float>(0.0 + (0.125 + u0.x * 0.25)));
    CHECK(m.texcoords[0].y == static_cast<float>(0.5 + (0.125 + u0.y * 0.25)));
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const int part = static_cast<int>(r->triangle_part[t]);
        const float ulo = part == 1 ? 0.625f : 0.125f, vlo = part == 2 ? 0.125f : 0.625f;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 uv = m.texcoords[m.triangles[t].t[k]];
            CHECK(uv.x >= ulo);
            CHECK(uv.x <= ulo + 0.25f);
            CHECK(uv.y >= vlo);
            CHECK(uv.y <= vlo + 0.25f);
        }
    }
    // Vertex 9 (column 2, row 1) is on the cut: the left and the middle part each give it a texcoord in its cell.
    const auto& lv = r->parts[0].vertices;
    const auto& mv = r->parts[1].vertices;
    const auto li = std::find(lv.begin(), lv.end(), Index(9)), mi = std::find(mv.begin(), mv.end(), Index(9));
    REQUIRE(li != lv.end());
    REQUIRE(mi != mv.end());
    const glm::vec3 tl = m.texcoords[static_cast<std::size_t>(li - lv.begin())];
    const glm::vec3 tm = m.texcoords[12 + static_cast<std::size_t>(mi - mv.begin())];
    CHECK(tl.x < 0.5f);
    CHECK(tm.x > 0.5f);
}
