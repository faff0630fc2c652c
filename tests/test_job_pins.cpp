// `facetex texture --align landmarks` with named pins (SPEC.md §3.3.1): photo points named by the iBUG scheme,
// resolved through the template's map (--mesh-landmarks), mixed with vertex pins; the job record keeps what a
// rerun needs; bad pin files exit 1 with the pin named and write nothing.
#include "test_support.hpp"

#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/texture_job.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>

using namespace facetex;
using facetex::test::run_cli;

namespace {


// The procedural capture's photos, --align landmarks with the pin file L (no --cameras).
std::vector<std::string> pin_args(const std::string& cap, const std::string& pins, const std::string& out) {
    return {"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
            cap + "/front.png", "--right", cap + "/right.png", "--align", "landmarks", "--landmarks", pins,
            "--texture-size", "256", "--turntable", "0", "--render-size", "64", "--no-figures", "-o", out};
}

// The pixel of world point p through a camera's GL matrices (binary64, the true cameras of the capture).
glm::dvec2 project(const Camera& c, const glm::dvec3& p) {
    const glm::dmat4 V(c.view), P(c.proj);
    glm::dvec4 e, q;
    for (int r = 0; r < 4; ++r) e[r] = (((V[0][r] * p.x) + (V[1][r] * p.y)) + (V[2][r] * p.z)) + V[3][r];
    for (int r = 0; r < 4; ++r) q[r] = (((P[0][r] * e.x) + (P[1][r] * e.y)) + (P[2][r] * e.z)) + (P[3][r] * e.w);
    return {(((q.x / q.w) + 1.0) * 0.5) * c.width, ((1.0 - (q.y / q.w)) * 0.5) * c.height};
}

Json pin(const std::string& name, Index vertex, const glm::dvec2& px) {
    Json p = Json::object();
    if (vertex != kNoIndex) p.set("vertex", Json::number(static_cast<double>(vertex)));
    if (!name.empty()) p.set("name", Json::string(name));
    p.set("x", Json::number(px.x));
    p.set("y", Json::number(px.y));
    return p;
}

}  // namespace

TEST_CASE("texture --align landmarks: named pins through --mesh-landmarks - vertex pins override - the job record reruns it", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    const std::string map_path = test::source_path("reference/landmarks/procedural_head.ibug68.json");
    test::TempDir out;
    auto mesh = load_obj(cap + "/mesh.obj");
    REQUIRE(mesh.ok());
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    auto map = load_mesh_landmarks(map_path);
    REQUIRE(map.ok());
    // Named points where the true cameras put the map's points: the front photo all of the map's, each side
    // photo brows, nose and eyes only (the map's other points are simply not pinned there), plus two vertex
    // pins; in the front photo a vertex pin for ibug_34 (the pin beats the named one, wherever it is).
    Json views = Json::object();
    for (const Camera& c : *cams) {
        Json pts = Json::array();
        const bool front = c.name == "front";
        for (const MeshPoint& p : map->points) {
            const int n = std::stoi(p.name.substr(5));
            if (front || (n >= 18 && n <= 48)) pts.push(pin(p.name, kNoIndex, project(c, mesh_point_position(*mesh, p))));
        }
        for (Index v : {Index(100), Index(4000)}) pts.push(pin("", v, project(c, glm::dvec3(mesh->positions[v]))));
        if (front) pts.push(pin("ibug_34", 2000, project(c, glm::dvec3(mesh->positions[2000]))));
        views.set(c.name, pts);
    }
    Json doc = Json::object();
    doc.set("scheme", Json::string("ibug68"));
    doc.set("views", views);
    const std::string pins = out.file("pins.json");
    test::write_text(pins, doc.dump());

    auto args = pin_args(cap, pins, out.file("named"));
    args.insert(args.end(), {"--mesh-landmarks", map_path});
    auto r = run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto rep = load_json(out.file("named") + "/report.json");
    REQUIRE(rep.ok());
    const Json& al = *rep->find("alignment");
    for (const Json& v : al.find("views")->items()) {
        const bool front = v.find("view")->as_string() == "front";
        INFO(v.dump(-1));
        CHECK(v.find("rms_px")->as_number() < 0.01);
        CHECK(v.find("named_pins")->as_number() == (front ? 67 : 31));
        CHECK(v.find("vertex_pins")->as_number() == (front ? 3 : 2));
        CHECK(v.find("overridden")->dump(-1) == (front ? "[\"ibug_34\"]" : "[]"));
    }
    // The map served the pins only (--assign weighted has no face core).
    CHECK(al.find("mesh_landmarks")->dump(-1) == "{\"file\":\"" + map_path + "\",\"used_for\":[\"pins\"]}");
    CHECK_FALSE(rep->find("seams")->find("mesh_seam"));
    // The job record names both files; read back it is the same job.
    const Json& job = *rep->find("job");
    CHECK(job.find("landmarks")->as_string() == pins);
    CHECK(job.find("mesh_landmarks")->as_string() == map_path);
    auto back = texture_job_from_json(job, "report.json");
    REQUIRE(back.ok());
    CHECK(texture_job_to_json(*back).dump() == job.dump());

    // With the best-view MRF the map gives the face core as well.
    auto mrf = pin_args(cap, pins, out.file("mrf"));
    mrf.insert(mrf.end(), {"--mesh-landmarks", map_path, "--assign", "best-view"});
    r = run_cli(mrf);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto rep2 = load_json(out.file("mrf") + "/report.json");
    REQUIRE(rep2.ok());
    CHECK(rep2->find("alignment")->find("mesh_landmarks")->find("used_for")->dump(-1) == "[\"pins\",\"face_core\"]");
    CHECK(rep2->find("seams")->find("mesh_seam")->find("face_core"));
}

TEST_CASE("texture --align landmarks: bad pins exit 1 naming the view and pin - nothing written", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    const std::string map_path = test::source_path("reference/landmarks/procedural_head.ibug68.json");
    test::TempDir out;
    auto mesh = load_obj(cap + "/mesh.obj");
    REQUIRE(mesh.ok());
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    // 8 good vertex pins per view; each case edits the front view.
    auto good = [&](const Camera& c) {
        Json pts = Json::array();
        for (int k = 0; k < 8; ++k) {
            const Index id = static_cast<Index>((k * 337 + 11) % 8066);
            pts.push(pin("", id, project(c, glm::dvec3(mesh->positions[id]))));
        }
        return pts;
    };
    auto write = [&](const std::string& name, const std::function<void(Json&)>& edit_front) {
        Json views = Json::object();
        for (const Camera& c : *cams) {
            Json pts = good(c);
            if (c.name == "front") edit_front(pts);
            views.set(c.name, pts);
        }
        Json doc = Json::object();
        doc.set("views", views);
        test::write_text(out.file(name), doc.dump(-1));
        return out.file(name);
    };
    struct Case {
        std::string file;
        bool with_map;
        std::string message;
    };
    const Camera& front = (*cams)[1];
    REQUIRE(front.name == "front");
    const std::vector<Case> cases = {
        {write("named_no_map.json", [](Json& p) { p.push(pin("ibug_31", kNoIndex, {100.0, 100.0})); }), false,
         "named_no_map.json:1:" },
        {write("unknown_name.json", [](Json& p) { p.push(pin("ibug_99", kNoIndex, {100.0, 100.0})); }), true,
         "unknown_name.json:1:"},
        {write("outside.json", [](Json& p) { p.push(pin("", 5, {300.0, 100.0})); }), false, "outside.json:1:"},
        {write("range.json", [](Json& p) { p.push(pin("", 9000, {10.0, 10.0})); }), false, "range.json:1:"},
        {write("few.json", [](Json& p) { p = Json::array(); for (int k = 0; k < 5; ++k) p.push(pin("", static_cast<Index>(k * 1000), {10.0 + k, 20.0})); }), false,
         "few.json: error: view \"front\": landmark fit: need at least 6 point correspondences, got 5"},
        {write("collinear.json", [](Json& p) { p = Json::array(); for (int k = 0; k < 8; ++k) p.push(pin("", static_cast<Index>(k * 1000 + 7), {10.0 + k, 20.0 + 2 * k})); }), false,
         "collinear.json: error: view \"front\": landmark fit: the 2D points are collinear (or coincident)"},
        {write("unused_map.json", [](Json&) {}), true,
         "unused_map.json"},
    };
    const std::vector<std::string> tails = {
        ": error: landmarks: view 'front' pin 8 (ibug_31): a named pin needs the template's landmark map (--mesh-landmarks M.json)",
        ": error: landmarks: view 'front' pin 8 (ibug_99): 'ibug_99' is not in the landmark map " + map_path,
        ": error: landmarks: view 'front' pin 8 (vertex 5): pixel (300, 100) is outside the 256x256 photo",
        ": error: landmarks: view 'front' pin 8 (vertex 9000): vertex id 9000 out of range (the mesh has 8066 vertices)",
        "", "",
        ""};
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        auto args = pin_args(cap, c.file, out.file("o" + std::to_string(i)));
        if (c.with_map) args.insert(args.end(), {"--mesh-landmarks", map_path});
        auto r = run_cli(args);
        INFO(c.file << ": " << r.err);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find(c.message) != std::string::npos);
        if (!tails[i].empty()) CHECK(r.err.find(tails[i]) != std::string::npos);
        CHECK_FALSE(test::file_exists(out.file("o" + std::to_string(i))));
    }
    // The exact unused-map message (no named pins, and a rule without a face core).
    auto args = pin_args(cap, out.file("unused_map.json"), out.file("o_unused"));
    args.insert(args.end(), {"--mesh-landmarks", map_path});
    auto r = run_cli(args);
    CHECK(r.err == "facetex: " + map_path + ": error: --mesh-landmarks is not used: the pins of " +
                       out.file("unused_map.json") +
                       " name no points, and only --assign best-view --seam mrf (pinhole cameras) has a face core\n");
}

TEST_CASE("texture --align landmarks: the detector's file as it is - a hand pin on a vertex overrides a detected point", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const std::string P = *data + "/captures/lps_flat/photos";
    const std::string mesh_path = *data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
    const std::string map_path = test::source_path("reference/landmarks/lee_perry_smith.ibug68.json");
    auto r = run_cli({"--quiet", "landmarks", P + "/left.png", P + "/front.png", P + "/right.png", "-o",
                      out.file("detected.json")}, 300);
    if (r.exit_code == 1 && r.err.find("built without dlib") != std::string::npos) {
        WARN("SKIPPED: facetex was built without dlib (FACETEX_DLIB=1 tools/setup installs it)");
        return;
    }
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // The user's correction: ibug_31 (the nose tip) pinned on the map's nearest vertex where the capture's
    // camera puts it, appended to the detector's front view.
    auto doc = load_json(out.file("detected.json"));
    REQUIRE(doc.ok());
    auto mesh = load_obj(mesh_path);
    REQUIRE(mesh.ok());
    auto cams = load_cameras(P + "/cameras.json");
    REQUIRE(cams.ok());
    const Camera* front = nullptr;
    for (const Camera& c : *cams)
        if (c.name == "front") front = &c;
    REQUIRE(front);
    auto map = load_mesh_landmarks(map_path);
    REQUIRE(map.ok());
    const MeshPoint* tip = find_mesh_point(*map, "ibug_31");
    REQUIRE(tip);
    const glm::dvec3 at = mesh_point_position(*mesh, *tip);
    Index nose = 0;
    for (Index i = 0; i < mesh->positions.size(); ++i)
        if (glm::length(glm::dvec3(mesh->positions[i]) - at) < glm::length(glm::dvec3(mesh->positions[nose]) - at)) nose = i;
    Json fixed = Json::object();
    for (const auto& [k, v] : doc->members()) {
        if (k != "views") {
            fixed.set(k, v);
            continue;
        }
        Json views = Json::object();
        for (const auto& [name, pts] : v.members()) {
            Json p = pts;
            if (name == "front") p.push(pin("ibug_31", nose, project(*front, glm::dvec3(mesh->positions[nose]))));
            views.set(name, p);
        }
        fixed.set("views", views);
    }
    test::write_text(out.file("pins.json"), fixed.dump());
    for (const char* file : {"detected.json", "pins.json"}) {
        r = run_cli({"--quiet", "texture", "--mesh", mesh_path, "--left", P + "/left.png", "--front", P + "/front.png",
                     "--right", P + "/right.png", "--align", "landmarks", "--landmarks", out.file(file),
                     "--mesh-landmarks", map_path, "--texture-size", "256", "--turntable", "0", "--no-figures",
                     "-o", out.file(std::string("o_") + file)}, 300);
        INFO(file << ": " << r.err);
        REQUIRE(r.exit_code == 0);
        auto rep = load_json(out.file(std::string("o_") + file) + "/report.json");
        REQUIRE(rep.ok());
        const bool hand = std::string(file) == "pins.json";
        for (const Json& v : rep->find("alignment")->find("views")->items()) {
            const bool is_front = v.find("view")->as_string() == "front";
            INFO(v.dump(-1));
            CHECK(v.find("named_pins")->as_number() == (hand && is_front ? 67 : 68));
            CHECK(v.find("vertex_pins")->as_number() == (hand && is_front ? 1 : 0));
            CHECK(v.find("overridden")->dump(-1) == (hand && is_front ? "[\"ibug_31\"]" : "[]"));
            // Measured 2026-12-21 with a focal length per photo: front 2.84 px (the detector's points), sides 11.8
            // and 13.4 px (dlib's frontal model misplaces the far side at 45 degrees, README "Landmarks"); the
            // bound leaves room for a fit that shares one focal length between the photos.
            if (is_front) CHECK(v.find("rms_px")->as_number() < 8.0);
        }
    }
}
