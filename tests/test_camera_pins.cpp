// Pin files with named points (SPEC.md §3.3.1): the reader, resolve_pins (vertex and named pins, the override
// rule, every bad input with its exact message) and the fit on resolved points.
#include "test_support.hpp"

#include "facetex/detmath.hpp"
#include "facetex/head.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/project.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace facetex;

namespace {

Result<LandmarkFile> pins_of(const std::string& text) {
    auto j = parse_json(text, "L.json");
    if (!j) return j.error();
    return landmark_file_from_json(*j, "L.json");
}

std::string pin_error(const std::string& text) {
    auto p = pins_of(text);
    REQUIRE_FALSE(p.ok());
    return p.error().to_string();
}

PinholeCamera front_camera() {
    return pinhole_look_at({0.0, 1.5, 21.0}, {0.0, 1.4, 0.0}, {0.0, 1.0, 0.0}, 30.0, 1024, 768).value();
}

const MeshLandmarkMap& head_map() {
    static const MeshLandmarkMap map =
        load_mesh_landmarks(test::source_path("reference/landmarks/procedural_head.ibug68.json")).value();
    return map;
}

// {"name": NAME, "x", "y"} of the map's points ibug_first..ibug_last seen through `cam`.
std::string named_pins(const Mesh& head, const PinholeCamera& cam, int first, int last) {
    std::string s;
    for (int i = first; i <= last; ++i) {
        const MeshPoint* p = find_mesh_point(head_map(), "ibug_" + std::to_string(i));
        REQUIRE(p);
        glm::dvec2 px;
        REQUIRE(pinhole_project(cam, mesh_point_position(head, *p), &px));
        s += std::string(s.empty() ? "" : ", ") + "{\"name\": \"" + p->name + "\", \"x\": " + json_number(px.x) +
             ", \"y\": " + json_number(px.y) + "}";
    }
    return s;
}

}  // namespace

TEST_CASE("pin file: vertex and named pins - the detector's own output - written back exactly", "[camera]") {
    auto p = pins_of(R"({"scheme": "ibug68", "detector": "dlib 19.24",
 "views": {"front": [{"name": "ibug_31", "x": 10.5, "y": 20, "confidence": 0.75},
                     {"vertex": 12, "x": 1, "y": 2},
                     {"vertex": 13, "name": "ibug_9", "x": 3, "y": 4, "spread_px": 1.5}]},
 "detections": {"front": {"faces": 1}}, "compare_map": {}})");
    REQUIRE(p.ok());
    CHECK(p->scheme == "ibug68");
    CHECK(p->scheme_line == 1);
    CHECK(p->scheme_column == 12);
    REQUIRE(p->views.size() == 1);
    const LandmarkView& v = p->views[0];
    CHECK(v.name == "front");
    REQUIRE(v.pins.size() == 3);
    CHECK(v.pins[0].vertex == kNoIndex);
    CHECK(v.pins[0].name == "ibug_31");
    CHECK(v.pins[0].confidence == 0.75);
    CHECK(v.pins[0].line == 2);
    CHECK(v.pins[0].column == 22);
    CHECK(v.pins[2].vertex == 13);
    CHECK(v.pins[2].name == "ibug_9");
    CHECK(v.pins[2].spread_px == 1.5);
    // The vertex pins alone, as before.
    REQUIRE(v.points.size() == 2);
    CHECK(v.points[0].vertex == 12);
    CHECK(v.points[1].x == 3.0);
    const std::string out = landmark_file_to_json(*p).dump(-1);
    CHECK(out == R"({"scheme":"ibug68","views":{"front":[{"name":"ibug_31","x":10.5,"y":20,"confidence":0.75},)"
                 R"({"vertex":12,"x":1,"y":2},{"vertex":13,"name":"ibug_9","x":3,"y":4,"spread_px":1.5}]}})");
    auto again = pins_of(out);
    REQUIRE(again.ok());
    CHECK(landmark_file_to_json(*again).dump(-1) == out);
}

TEST_CASE("pin file: bad members and duplicates fail at their line and column", "[camera]") {
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": "3", "y": 2}]}})") ==
          "L.json:1:46: error: landmarks: view 'front' point 0: x: expected a finite number");
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": NaN, "y": 2}]}})") ==
          "L.json:1:46: error: expected a value");
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": Infinity, "y": 2}]}})") ==
          "L.json:1:46: error: expected a value");
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": 1e999, "y": 2}]}})") ==
          "L.json:1:46: error: number out of range");
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": 1, "y": 2, "colour": 1}]}})") ==
          "L.json:1:67: error: landmarks: view 'front' point 0: unknown member 'colour' (expected vertex, name, x, y, "
          "confidence, spread_px)");
    CHECK(pin_error(R"({"views": {"front": []}, "sheme": "ibug68"})") ==
          "L.json:1:35: error: landmarks: unknown member 'sheme' (expected views, scheme, detector, detections, "
          "compare_map)");
    CHECK(pin_error(R"({"scheme": 68, "views": {}})") == "L.json:1:12: error: landmarks: \"scheme\" must be a string");
    CHECK(pin_error(R"({"views": {"front": [{"name": "ibug_1", "x": 1, "y": 2, "confidence": 1.5}]}})") ==
          "L.json:1:71: error: landmarks: view 'front' point 0: confidence must be a number in [0, 1]");
    CHECK(pin_error(R"({"views": {"front": [{"name": "", "x": 1, "y": 2}]}})") ==
          "L.json:1:31: error: landmarks: view 'front' point 0: name must be a non-empty string");
    CHECK(pin_error(R"({"views": {"front": [{"x": 1, "y": 2}]}})") ==
          "L.json:1:22: error: landmarks: view 'front' point 0: needs vertex or name, and x and y");
    CHECK(pin_error("{\"views\": {\"front\": [{\"vertex\": 4, \"x\": 1, \"y\": 2},\n {\"vertex\": 4, \"x\": 5, \"y\": 6}]}}") ==
          "L.json:2:2: error: landmarks: view 'front' pin 1: vertex 4 is pinned twice (first at 1:22)");
    CHECK(pin_error("{\"views\": {\"front\": [{\"name\": \"ibug_3\", \"x\": 1, \"y\": 2},\n {\"name\": \"ibug_3\", \"x\": 5, \"y\": 6}]}}") ==
          "L.json:2:2: error: landmarks: view 'front' pin 1: 'ibug_3' is pinned twice (first at 1:22)");
    CHECK(pin_error("{\"views\": {\"front\": [{\"vertex\": 1, \"name\": \"a\", \"x\": 1, \"y\": 2},\n {\"vertex\": 2, \"name\": \"a\", \"x\": 5, \"y\": 6}]}}") ==
          "L.json:2:2: error: landmarks: view 'front' pin 1: 'a' is pinned twice (first at 1:22)");
    // A vertex pin and a named pin of one name are not duplicates (the vertex pin overrides: resolve_pins).
    CHECK(pins_of(R"({"views": {"front": [{"name": "ibug_3", "x": 1, "y": 2}, {"vertex": 9, "name": "ibug_3", "x": 1, "y": 2}]}})").ok());
}

TEST_CASE("resolve_pins: named pins through the map - vertex pins override them - the fit recovers the camera", "[camera]") {
    const Mesh head = procedural_head_mesh();
    REQUIRE(check_mesh_landmarks(head_map(), head, "map.json"));
    const PinholeCamera truth = front_camera();
    const MeshPoint* p31 = find_mesh_point(head_map(), "ibug_31");
    REQUIRE(p31);
    // ibug_9 by name with the vertex pin 9000 (not a map point); ibug_31 overridden by a pin on a vertex.
    glm::dvec2 v12;
    REQUIRE(pinhole_project(truth, glm::dvec3(head.positions[12]), &v12));
    const std::string text = "{\"scheme\": \"ibug68\", \"views\": {\"front\": [" + named_pins(head, truth, 18, 48) +
                             ", {\"vertex\": 12, \"name\": \"ibug_30\", \"x\": " + json_number(v12.x) +
                             ", \"y\": " + json_number(v12.y) + "}]}}";
    auto pf = pins_of(text);
    REQUIRE(pf.ok());
    auto rv = resolve_pins(*pf, pf->views[0], head, &head_map(), "L.json", "M.json", 1024, 768);
    REQUIRE(rv.ok());
    CHECK(rv->named_pins == 30);
    CHECK(rv->vertex_pins == 1);
    REQUIRE(rv->overridden.size() == 1);
    CHECK(rv->overridden[0] == "ibug_30");
    REQUIRE(rv->pins.size() == 31);
    CHECK(rv->pins[0].label == "ibug_18");
    CHECK(rv->pins[30].label == "ibug_30 (vertex 12)");
    CHECK(rv->pins[30].vertex == 12);
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    for (const ResolvedPin& r : rv->pins) {
        world.push_back(r.world);
        image.push_back(r.pixel);
    }
    CHECK(world[12] == mesh_point_position(head, *p31));  // ibug_30 (index 12) is overridden
    LandmarkFitOptions o;
    o.width = 1024;
    o.height = 768;
    auto fit = fit_camera_points(world, image, o);
    REQUIRE(fit.ok());
    CHECK(fit->rms_px < 1e-6);
    CHECK(fit->camera.fx == Approx(truth.fx).epsilon(1e-7));

    // A vertex pin on the vertex a map point names overrides it too (the map's vertex points: ibug_N with
    // {"vertex": V}; the procedural map has none, so make one).
    MeshLandmarkMap map = head_map();
    for (MeshPoint& m : map.points)
        if (m.name == "ibug_31") {
            m.vertex = 77;
            m.triangle = kNoIndex;
        }
    auto pv = pins_of(R"({"views": {"front": [{"name": "ibug_31", "x": 1, "y": 2}, {"vertex": 77, "x": 3, "y": 4}]}})");
    REQUIRE(pv.ok());
    auto rv2 = resolve_pins(*pv, pv->views[0], head, &map, "L.json", "M.json", 1024, 768);
    REQUIRE(rv2.ok());
    REQUIRE(rv2->pins.size() == 1);
    CHECK(rv2->pins[0].label == "vertex 77");
    CHECK(rv2->overridden == std::vector<std::string>{"ibug_31"});
}

TEST_CASE("resolve_pins: each bad pin names its view and pin and position", "[camera]") {
    const Mesh head = procedural_head_mesh();
    auto err = [&](const std::string& text, const MeshLandmarkMap* map) {
        auto pf = pins_of(text);
        REQUIRE(pf.ok());
        auto rv = resolve_pins(*pf, pf->views[0], head, map, "L.json", "M.json", 1024, 768);
        REQUIRE_FALSE(rv.ok());
        return rv.error().to_string();
    };
    const MeshLandmarkMap* map = &head_map();
    CHECK(err(R"({"views": {"front": [{"vertex": 1, "x": 1, "y": 2}, {"vertex": 99999, "x": 1, "y": 2}]}})", map) ==
          "L.json:1:53: error: landmarks: view 'front' pin 1 (vertex 99999): vertex id 99999 out of range (the mesh "
          "has 8066 vertices)");
    CHECK(err(R"({"views": {"front": [{"name": "ibug_69", "x": 1, "y": 2}]}})", map) ==
          "L.json:1:22: error: landmarks: view 'front' pin 0 (ibug_69): 'ibug_69' is not in the landmark map M.json");
    CHECK(err(R"({"views": {"front": [{"name": "ibug_31", "x": 1, "y": 2}]}})", nullptr) ==
          "L.json:1:22: error: landmarks: view 'front' pin 0 (ibug_31): a named pin needs the template's landmark "
          "map (--mesh-landmarks M.json)");
    CHECK(err(R"({"views": {"front": [{"name": "ibug_31", "x": 1024.5, "y": 2}]}})", map) ==
          "L.json:1:22: error: landmarks: view 'front' pin 0 (ibug_31): pixel (1024.5, 2) is outside the 1024x768 photo");
    CHECK(err(R"({"views": {"front": [{"vertex": 5, "name": "chin", "x": 3, "y": -0.25}]}})", map) ==
          "L.json:1:22: error: landmarks: view 'front' pin 0 (chin (vertex 5)): pixel (3, -0.25) is outside the "
          "1024x768 photo");
    CHECK(err(R"({"scheme": "mp468", "views": {"front": [{"name": "ibug_31", "x": 1, "y": 2}]}})", map) ==
          "L.json:1:12: error: landmarks: the pins' scheme is 'mp468' but the landmark map M.json is 'ibug68'");
    // The photo's edges are inside; a wrong scheme does not matter to vertex pins.
    auto pf = pins_of(R"({"scheme": "mp468", "views": {"front": [{"vertex": 5, "x": 0, "y": 768}, {"vertex": 6, "x": 1024, "y": 0}]}})");
    REQUIRE(pf.ok());
    CHECK(resolve_pins(*pf, pf->views[0], head, nullptr, "L.json", "M.json", 1024, 768).ok());
}

TEST_CASE("landmark fit: the pins' labels in the messages about single points", "[camera]") {
    PinholeCamera c;
    c.fx = c.fy = 500.0;
    c.cx = 320.0;
    c.cy = 240.0;
    std::vector<glm::dvec3> w = {{0.1, 0.2, -5.3}, {1.3, -0.4, -6.2}, {-0.9, 1.1, -4.5}, {0.4, 1.7, -5.9},
                                 {-1.2, -0.8, -4.4}, {0.7, 0.5, 5.1}, {-0.3, -1.3, 4.8}, {0.9, -1.1, -7.0}};
    std::vector<glm::dvec2> px;
    for (const auto& p : w) px.push_back({c.cx + c.fx * p.x / -p.z, c.cy - c.fy * p.y / -p.z});
    LandmarkFitOptions o;
    o.width = 640;
    o.height = 480;
    o.labels = {"vertex 1", "vertex 2", "vertex 3", "vertex 4", "vertex 5", "ibug_31", "ibug_9 (vertex 7)", "vertex 8"};
    CHECK(fit_camera_points(w, px, o).error().message ==
          "landmark fit: 2 of 8 points are behind the fitted camera: ibug_31, ibug_9 (vertex 7)");
    px[2].x = std::nan("");
    CHECK(fit_camera_points(w, px, o).error().message == "landmark fit: point 2 (vertex 3) is not finite");
}

TEST_CASE("camera file: a matrix entry beyond binary32 is an error at its position (a fuzz_json finding)", "[camera]") {
    auto cam_error = [](const std::string& text) {
        auto j = parse_json(text, "C.json");
        REQUIRE(j.ok());
        auto c = parse_cameras(*j, "C.json");
        REQUIRE_FALSE(c.ok());
        return c.error().to_string();
    };
    CHECK(cam_error(R"({"width": 2, "height": 3, "view": [1,0,0,0, 0,1e39,0,0, 0,0,1,0, 0,0,-5,1], "proj": [1,0,0,0, 0,1,0,0, 0,0,-1,-1, 0,0,-0.2,0]})") ==
          "C.json:1:47: error: camera: \"view\"[5] is not finite in binary32 (the matrices are stored as float)");
    CHECK(cam_error(R"({"width": 2, "height": 3, "eye": [1e300, 0, 0], "target": [0, 0, 0], "fovy_deg": 30, "near": 1, "far": 2})") ==
          "C.json:1:1: error: camera: \"view\"[0] is not finite in binary32 (the matrices are stored as float)");
}
