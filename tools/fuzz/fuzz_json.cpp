// libFuzzer target for the JSON reader and the readers built on it: camera files (parse_cameras), pin files
// (landmark_file_from_json, with resolve_pins and the landmark fit on what they give) and landmark maps
// (mesh_landmarks_from_json), scene files (parse_scene, src/cli/scene/scene_file.cpp). For every input:
//  * each reader gives a value or an error (a message with a position), never a crash, UB or a leak;
//  * JSON: dump -> parse -> dump is the same text (compact and indented);
//  * where a writer exists, parse -> write -> parse gives the same value, bit for bit: cameras (camera_to_json),
//    pin files (landmark_file_to_json), maps (mesh_landmarks_to_json), scene files (scene_to_json).
// Any disagreement aborts (a finding), like a sanitizer report.
#include "scene.hpp"  // src/cli/scene

#include "facetex/camera.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/project.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

using namespace facetex;

namespace {
[[noreturn]] void finding(const char* what, const std::string& detail) {
    std::fprintf(stderr, "fuzz_json finding: %s: %s\n", what, detail.c_str());
    std::abort();
}

void check_error(const char* reader, const Error& e) {
    if (e.message.empty()) finding(reader, "an error without a message");
}

template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_camera(const Camera& a, const Camera& b) {
    return a.name == b.name && a.width == b.width && a.height == b.height && same_bits(a.view, b.view) &&
           same_bits(a.proj, b.proj) && a.has_pose == b.has_pose &&
           (!a.has_pose || (same_bits(a.eye, b.eye) && same_bits(a.target, b.target) && same_bits(a.up, b.up) &&
                            same_bits(a.fovy_deg, b.fovy_deg) && same_bits(a.near, b.near) && same_bits(a.far, b.far)));
}

void check_json(const Json& j) {
    for (int indent : {-1, 2}) {
        const std::string d = j.dump(indent);
        auto again = parse_json(d, "rt.json");
        if (!again) finding("json round trip", again.error().to_string() + " in " + d);
        if (again->dump(indent) != d) finding("json round trip", d + " vs " + again->dump(indent));
    }
}

void check_cameras(const Json& j) {
    auto cams = parse_cameras(j, "fuzz.json");
    if (!cams) return check_error("cameras", cams.error());
    for (const Camera& c : *cams) {
        const std::string text = camera_to_json(c);
        auto doc = parse_json(text, "rt.json");
        if (!doc) finding("camera round trip", doc.error().to_string() + " in " + text);
        auto back = parse_cameras(*doc, "rt.json");
        if (!back) finding("camera round trip", back.error().to_string() + " in " + text);
        if (back->size() != 1 || !same_camera(c, (*back)[0])) finding("camera round trip", text);
    }
}

// A tetrahedron-ish mesh of 8 vertices and a map naming its points, for resolve_pins on fuzzed pin files.
Mesh small_mesh() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0.5f}, {0.5f, 1, 1}, {1, 0.3f, 1}, {0.2f, 0.7f, 0.4f}};
    for (Index t = 0; t + 2 < 8; ++t) {
        Triangle tri;
        for (Index k = 0; k < 3; ++k) tri.p[k] = t + k;
        m.triangles.push_back(tri);
    }
    return m;
}
MeshLandmarkMap small_map() {
    MeshLandmarkMap map;
    map.scheme = "ibug68";
    for (int i = 1; i <= 8; ++i) {
        MeshPoint p;
        p.name = "ibug_" + std::to_string(i);
        if (i % 2) p.vertex = static_cast<Index>(i - 1);
        else {
            p.triangle = static_cast<Index>(i % 6);
            p.bary = {{0.25, 0.5, 0.25}};
        }
        map.points.push_back(p);
    }
    return map;
}

void check_pins(const Json& j) {
    auto pf = landmark_file_from_json(j, "fuzz.json");
    if (!pf) return check_error("pins", pf.error());
    const std::string text = landmark_file_to_json(*pf).dump(-1);
    auto doc = parse_json(text, "rt.json");
    if (!doc) finding("pin round trip", doc.error().to_string() + " in " + text);
    auto back = landmark_file_from_json(*doc, "rt.json");
    if (!back) finding("pin round trip", back.error().to_string() + " in " + text);
    if (landmark_file_to_json(*back).dump(-1) != text) finding("pin round trip", text);
    static const Mesh mesh = small_mesh();
    static const MeshLandmarkMap map = small_map();
    for (const LandmarkView& v : pf->views) {
        auto rv = resolve_pins(*pf, v, mesh, &map, "fuzz.json", "map.json", 64, 48);
        if (!rv) {
            check_error("resolve", rv.error());
            continue;
        }
        if (rv->pins.size() + rv->overridden.size() != v.pins.size()) finding("resolve", "pins lost");
        LandmarkFitOptions o;
        o.width = 64;
        o.height = 48;
        o.max_iterations = 20;
        std::vector<glm::dvec3> world;
        std::vector<glm::dvec2> image;
        for (const ResolvedPin& p : rv->pins) {
            world.push_back(p.world);
            image.push_back(p.pixel);
            o.labels.push_back(p.label);
        }
        auto fit = fit_camera_points(world, image, o);
        if (!fit) check_error("fit", fit.error());
    }
}

void check_map(const Json& j) {
    auto m = mesh_landmarks_from_json(j, "fuzz.json");
    if (!m) return check_error("map", m.error());
    const std::string text = mesh_landmarks_to_json(*m).dump(-1);
    auto doc = parse_json(text, "rt.json");
    if (!doc) finding("map round trip", doc.error().to_string() + " in " + text);
    auto back = mesh_landmarks_from_json(*doc, "rt.json");
    if (!back) finding("map round trip", back.error().to_string() + " in " + text);
    if (mesh_landmarks_to_json(*back).dump(-1) != text) finding("map round trip", text);
    if (back->points.size() != m->points.size()) finding("map round trip", "point count");
    for (std::size_t i = 0; i < m->points.size(); ++i) {
        const MeshPoint &a = m->points[i], &b = back->points[i];
        if (a.name != b.name || a.vertex != b.vertex || a.triangle != b.triangle || !same_bits(a.bary, b.bary))
            finding("map round trip", "point " + a.name);
    }
}
}  // namespace

// A scene file read, written back (scene_to_json, the paths as read) and read again is the same scene.
void check_scene(const Json& j) {
    auto s = scene::parse_scene(j, "<memory>");
    if (!s) return check_error("scene", s.error());
    std::vector<std::string> meshes, textures;
    for (const scene::DrawSpec& d : s->draws) {
        meshes.push_back(d.mesh);
        textures.push_back(d.texture ? *d.texture : std::string());
    }
    const std::string text = scene::scene_to_json(*s, meshes, textures);
    auto doc = parse_json(text, "rt.json");
    if (!doc) finding("scene round trip", doc.error().to_string() + " in " + text);
    auto b = scene::parse_scene(*doc, "<memory>");
    if (!b) finding("scene round trip", b.error().to_string() + " in " + text);
    const scene::SceneSpec& a = *s;
    bool same = a.draws.size() == b->draws.size() && a.orbit.yaw == b->orbit.yaw && a.orbit.pitch == b->orbit.pitch &&
                a.orbit.dist == b->orbit.dist && a.orbit.fov == b->orbit.fov && a.size == b->size &&
                a.words.filter == b->words.filter && a.words.wrap == b->words.wrap && a.words.cull == b->words.cull &&
                a.words.shade == b->words.shade && same_bits(a.params.light_dir, b->params.light_dir) &&
                same_bits(a.params.flat_color, b->params.flat_color) && same_bits(a.background, b->background) &&
                a.params.depth_func == b->params.depth_func && a.params.wireframe == b->params.wireframe &&
                bool(a.camera) == bool(b->camera) && (!a.camera || same_camera(*a.camera, *b->camera));
    for (std::size_t d = 0; same && d < a.draws.size(); ++d)
        same = a.draws[d].mesh == b->draws[d].mesh && a.draws[d].texture == b->draws[d].texture &&
               a.draws[d].has_model == b->draws[d].has_model && same_bits(a.draws[d].model, b->draws[d].model);
    if (!same) finding("scene round trip", text);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto j = parse_json(text, "fuzz.json");
    if (!j) {
        check_error("json", j.error());
        return 0;
    }
    check_json(*j);
    check_cameras(*j);
    check_pins(*j);
    check_map(*j);
    check_scene(*j);
    return 0;
}
