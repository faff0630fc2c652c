// Plausible cameras or a clear refusal (SPEC.md §3.3 shared focal length, §3.7 checks) on the shared captures:
// pins made from the Lee Perry-Smith map projected with the true lps_flat cameras (the pixel where the
// person's feature is), placed on a template's vertices of the same names; the ICT-FaceKit head as a template
// of a different person, refused by the silhouette checks and accepted with pins. Skips without the data.
#include "test_support.hpp"

#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/project.hpp"

#include <catch2/catch.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace facetex;
using facetex::test::run_cli;

namespace {

constexpr double kTrueFocal = 1910.81001;  // captures/lps_flat/photos/cameras.json fx_px = fy_px

using test::report_of;

// The capture's camera as a PinholeCamera: the view matrix as it is, the intrinsics from the projection
// (camera_from_pinhole's formulas inverted).
PinholeCamera pinhole_of(const Camera& c) {
    double view[16];
    for (int k = 0; k < 16; ++k) view[k] = static_cast<double>(glm::value_ptr(c.view)[k]);
    const glm::dmat4 P(c.proj);
    const double W = c.width, H = c.height;
    return pinhole_from_gl_view(view, P[0][0] * W * 0.5, P[1][1] * H * 0.5, (1.0 - P[2][0]) * W * 0.5,
                                (P[2][1] + 1.0) * H * 0.5, c.width, c.height);
}

// The face normal of a map point (of its triangle, or of the first triangle using its vertex).
glm::dvec3 normal_of(const Mesh& mesh, const MeshPoint& p) {
    Index t = p.triangle;
    if (t == kNoIndex)
        for (Index i = 0; i < mesh.triangles.size() && t == kNoIndex; ++i)
            for (int k = 0; k < 3; ++k)
                if (mesh.triangles[i].p[k] == p.vertex) t = i;
    const glm::dvec3 a(mesh.positions[mesh.triangles[t].p[0]]), b(mesh.positions[mesh.triangles[t].p[1]]),
        c(mesh.positions[mesh.triangles[t].p[2]]);
    return glm::cross(b - a, c - a);
}

// Named pins {"scheme": "ibug68", "views": {NAME: [{"name", "x", "y"}]}}: for each inner point ibug_18..ibug_68
// of the person's map (on the person's mesh) that faces the view's camera and is not hidden (cast_ray from the
// camera centre stops no earlier) and that the template's map has, the pixel where the true camera sees it;
// the job resolves the name through the template's map (--mesh-landmarks). `counts` gets the pins per view.
Json pins_for(const Mesh& person, const MeshLandmarkMap& person_map, const MeshLandmarkMap& tmpl_map,
              const std::vector<Camera>& cams, std::vector<int>& counts) {
    Json views = Json::object();
    for (const Camera& c : cams) {
        const PinholeCamera pc = pinhole_of(c);
        glm::dvec3 eye(0.0);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) eye[k] -= pc.R[r][k] * pc.t[r];
        Json pts = Json::array();
        for (int i = 18; i <= 68; ++i) {
            const std::string name = "ibug_" + std::to_string(i);
            const MeshPoint* pp = find_mesh_point(person_map, name);
            const MeshPoint* tp = find_mesh_point(tmpl_map, name);
            if (!pp || !tp) continue;
            const glm::dvec3 p = mesh_point_position(person, *pp);
            if (!(glm::dot(normal_of(person, *pp), eye - p) > 0.0)) continue;
            const auto hit = cast_ray(person, eye, p - eye);
            if (hit && hit->t < 1.0 - 1e-4) continue;
            glm::dvec2 px;
            REQUIRE(pinhole_project(pc, p, &px));
            Json pt = Json::object();
            pt.set("name", Json::string(name));
            pt.set("x", Json::number(px.x));
            pt.set("y", Json::number(px.y));
            pts.push(pt);
        }
        counts.push_back(static_cast<int>(pts.size()));
        views.set(c.name, pts);
    }
    Json doc = Json::object();
    doc.set("scheme", Json::string("ibug68"));
    doc.set("views", views);
    return doc;
}

struct Capture {
    std::string d;  // shared data
    std::vector<std::string> photos() const {
        const std::string p = d + "/captures/lps_flat/photos/";
        return {"--left", p + "left.png", "--front", p + "front.png", "--right", p + "right.png", "--mattes", p + "matte"};
    }
};

std::vector<std::string> texture_args(const Capture& cap, const std::string& mesh, const std::string& out) {
    std::vector<std::string> a = {"texture", "--mesh", mesh};
    const auto ph = cap.photos();
    a.insert(a.end(), ph.begin(), ph.end());
    a.insert(a.end(), {"--texture-size", "256", "--turntable", "0", "--render-size", "64", "--no-figures", "-o", out});
    return a;
}

std::string lps_mesh(const Capture& c) { return c.d + "/meshes/lee_perry_smith/LeePerrySmith.obj"; }
std::string ict_mesh(const Capture& c) { return c.d + "/meshes/ict_facekit_neutral/ict_face_head_tri.obj"; }
std::string lps_map() { return test::source_path("reference/landmarks/lee_perry_smith.ibug68.json"); }

// Named pins for a template with the map `tmpl_map_path` (pins_for) written to `path`.
std::vector<int> write_pins(const Capture& cap, const std::string& tmpl_map_path, const std::string& path) {
    auto person = load_obj(lps_mesh(cap));
    REQUIRE(person.ok());
    auto person_map = load_mesh_landmarks(test::source_path("reference/landmarks/lee_perry_smith.ibug68.json"));
    REQUIRE(person_map.ok());
    auto tmpl_map = load_mesh_landmarks(tmpl_map_path);
    REQUIRE(tmpl_map.ok());
    auto cams = load_cameras(cap.d + "/captures/lps_flat/photos/cameras.json");
    REQUIRE(cams.ok());
    std::vector<int> counts;
    const Json doc = pins_for(*person, *person_map, *tmpl_map, *cams, counts);
    test::write_text(path, doc.dump());
    return counts;
}

std::string figures_of(const Json& rep) {
    std::string s;
    const Json* al = rep.find("alignment");
    if (const Json* f = al->find("focal"); f && f->find("focal_px"))
        s += "shared focal " + std::to_string(f->find("focal_px")->as_number()) + " px; ";
    for (const Json& v : al->find("views")->items()) {
        s += v.find("view")->as_string() + ": yaw " + std::to_string(v.find("yaw_deg")->as_number());
        if (const Json* r = v.find("rms_px")) s += " rms " + std::to_string(r->as_number());
        if (const Json* r = v.find("iou")) s += " iou " + std::to_string(r->as_number());
        if (const Json* r = v.find("focal_px")) s += " focal " + std::to_string(r->as_number());
        if (const Json* r = v.find("fovy_deg")) s += " fovy " + std::to_string(r->as_number());
        s += "; ";
    }
    return s;
}

}  // namespace

// The person's own mesh as the template, named pins at the exact pixels of the map's points: both focal
// modes recover the capture's camera (measured: f 1910.8103 px shared, 1910.8101-1910.8105 per view, against
// 1910.81; yaws -45.000 / 0.000 / +45.000; RMS < 1e-6 px), every check passed; --focal is recorded in the job.
TEST_CASE("texture --align landmarks: the LPS map's pins on lps_flat give one focal length near the capture's", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture and LPS mesh");
    if (!data) return;
    const Capture cap{*data};
    test::TempDir out;
    const std::vector<int> counts = write_pins(cap, lps_map(), out.file("pins.json"));
    INFO("pins per view: " << counts[0] << " " << counts[1] << " " << counts[2]);
    CHECK(counts[1] == 51);
    for (int n : counts) CHECK(n >= 20);
    for (const char* focal : {"shared", "per-view"}) {
        auto args = texture_args(cap, lps_mesh(cap), out.file(focal));
        args.insert(args.end(), {"--align", "landmarks", "--landmarks", out.file("pins.json"), "--mesh-landmarks", lps_map(),
                                 "--focal", focal});
        auto r = run_cli(args, 600);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        const Json rep = report_of(out.file(focal));
        INFO(focal << ": " << figures_of(rep));
        CHECK(rep.find("job")->find("focal")->as_string() == focal);
        CHECK(rep.find("job")->find("camera_checks")->as_string() == "error");
        const Json* al = rep.find("alignment");
        CHECK(al->find("checks")->find("warnings")->size() == 0);
        CHECK(al->find("checks")->find("on_failure")->as_string() == "error");
        // The same person (pins from the true mesh): --deform mesh (the default with pins) leaves the mesh and
        // the cameras as they are (every view's pin RMS <= 0.001 px, SPEC.md 6.15): the bytes of --deform none.
        const Json* deform = rep.find("deform");
        REQUIRE(deform);
        CHECK(deform->find("mode")->as_string() == "mesh");
        CHECK(deform->find("skipped")->as_bool());
        const bool shared = std::string(focal) == "shared";
        const double want_yaw[3] = {-45.0, 0.0, 45.0};
        std::size_t v = 0;
        double fmin = 1e300, fmax = 0.0;
        for (const Json& view : al->find("views")->items()) {
            CHECK(std::fabs(view.find("yaw_deg")->as_number() - want_yaw[v]) < 0.01);
            CHECK(view.find("rms_px")->as_number() < 0.01);
            CHECK(view.find("named_pins")->as_number() == counts[v]);
            CHECK(view.find("vertex_pins")->as_number() == 0);
            fmin = std::min(fmin, view.find("focal_px")->as_number());
            fmax = std::max(fmax, view.find("focal_px")->as_number());
            ++v;
        }
        if (shared) {
            CHECK(r.err.find("cameras: shared focal length 1910.8 px") != std::string::npos);
            CHECK(std::fabs(al->find("focal")->find("focal_px")->as_number() / kTrueFocal - 1.0) < 1e-5);
            CHECK(fmin == fmax);
        } else {
            // One focal length per photo: exact pins leave nothing for a free focal length to absorb (the
            // drift shows with another head: the ICT case below).
            CHECK(fmin / kTrueFocal - 1.0 > -1e-5);
            CHECK(fmax / kTrueFocal - 1.0 < 1e-5);
            CHECK(r.err.find("(45 pins, focal 1910.8 px)") != std::string::npos);
        }
    }
}

// The acceptance of issue 15 item 4, part 1: the ICT head fitted to the LPS photos' silhouettes ends with
// side cameras far short of their ±45° (the template's shape pulls them toward the front): refused, the view
// and the figure named, nothing written; --force accepts it with the failures as warnings. Measured (true
// mattes, fovy 30): yaw -16.3 / 0.0 / +19.4°, IoU 0.834 / 0.755 / 0.832 — five warnings.
TEST_CASE("texture --align silhouette: the ICT template on the lps_flat photos is refused - --force warns", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture and ICT-FaceKit mesh");
    if (!data) return;
    const Capture cap{*data};
    test::TempDir out;
    auto args = texture_args(cap, ict_mesh(cap), out.file("ict"));
    args.insert(args.end(), {"--align", "silhouette"});
    auto r = run_cli(args, 900);
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: error: camera check: view left: yaw -16.3\xC2\xB0 is not on the left side (expected <= "
                   "-22.5\xC2\xB0); camera check: view left: silhouette IoU 0.834 is below the limit 0.900 (--force "
                   "accepts the cameras, with warnings)\n");
    CHECK_FALSE(test::file_exists(out.file("ict")));
    args.push_back("--force");
    auto f = run_cli(args, 900);
    INFO(f.err);
    REQUIRE(f.exit_code == 0);
    const Json rep = report_of(out.file("ict"));
    INFO(figures_of(rep));
    CHECK(rep.find("job")->find("camera_checks")->as_string() == "warn");
    const Json* w = rep.find("alignment")->find("checks")->find("warnings");
    REQUIRE(w->size() == 5);
    CHECK((*w)[2].as_string() == "camera check: view front: silhouette IoU 0.755 is below the limit 0.900");
    CHECK((*w)[3].as_string() == "camera check: view right: yaw +19.4\xC2\xB0 is not on the right side (expected >= +22.5\xC2\xB0)");
    for (const Json& m : w->items()) CHECK(f.err.find("facetex: warning: " + m.as_string() + " (--force)") != std::string::npos);
}

// Part 2: with named pins (the pixels of the LPS map's points in the photos, resolved through the ICT map) the
// ICT head is accepted, one focal length shared by the views within 15% of the capture's, the per-view
// residual in report.json and on stderr. Measured: 45 / 51 / 45 pins, f 1830.3 px (-4.2% of 1910.8), yaws
// -41.8 / -1.3 / +42.5°, RMS 4.67 / 4.64 / 4.96 px (the shape difference, left for [generic] to remove).
// --focal per-view does not even start there (the left DLT's camera faces away).
TEST_CASE("texture --align landmarks: the ICT template with pins is accepted with one focal length", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture and ICT-FaceKit mesh");
    if (!data) return;
    const Capture cap{*data};
    const std::string ict_map = test::source_path("reference/landmarks/ict_facekit.ibug68.json");
    if (!test::file_exists(ict_map)) {
        WARN("SKIP: no " << ict_map << " (the ICT-FaceKit landmark map)");
        return;
    }
    test::TempDir out;
    const std::vector<int> counts = write_pins(cap, ict_map, out.file("pins.json"));
    INFO("pins per view: " << counts[0] << " " << counts[1] << " " << counts[2]);
    auto args = texture_args(cap, ict_mesh(cap), out.file("ict"));
    args.insert(args.end(), {"--align", "landmarks", "--landmarks", out.file("pins.json"), "--mesh-landmarks", ict_map});
    auto r = run_cli(args, 600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json rep = report_of(out.file("ict"));
    INFO(figures_of(rep));
    const Json* al = rep.find("alignment");
    const double f = al->find("focal")->find("focal_px")->as_number();
    CHECK(std::fabs(f / kTrueFocal - 1.0) <= 0.15);
    CHECK(al->find("checks")->find("warnings")->size() == 0);
    for (const Json& v : al->find("views")->items()) {
        CHECK(v.find("focal_px")->as_number() == f);
        CHECK(v.find("rms_px")->as_number() > 0.0);
        char b[64];
        std::snprintf(b, sizeof b, " %s %.2f px (", v.find("view")->as_string().c_str(), v.find("rms_px")->as_number());
        CHECK(r.err.find(b) != std::string::npos);
    }
    char b[64];
    std::snprintf(b, sizeof b, "cameras: shared focal length %.1f px; pin residual RMS", f);
    CHECK(r.err.find(b) != std::string::npos);
    // --focal per-view: the left photo's own DLT puts the template behind its camera (the inner face points
    // of another person's head, nearly in one plane); the shared fit starts that view at its nominal yaw.
    CHECK(al->find("views")->items()[0].find("dlt_focal_px")->as_number() == 0.0);
    for (std::size_t k = 0; k + 1 < args.size(); ++k)
        if (args[k] == "-o") args[k + 1] = out.file("per-view");
    args.insert(args.end(), {"--focal", "per-view"});
    auto pv = run_cli(args, 600);
    CHECK(pv.exit_code == 1);
    std::string behind;  // every pin of the left view, named
    auto pins_doc = load_json(out.file("pins.json"));
    REQUIRE(pins_doc.ok());
    for (const Json& p : pins_doc->find("views")->find("left")->items())
        behind += (behind.empty() ? "" : ", ") + p.find("name")->as_string();
    CHECK(pv.err == "facetex: " + out.file("pins.json") +
                        ": error: view \"left\": landmark fit: 45 of 45 points are behind the fitted camera: " + behind + "\n");
    CHECK_FALSE(test::file_exists(out.file("per-view")));
}

TEST_CASE("texture --focal: a word other than shared or per-view is a usage error", "[texture]") {
    test::TempDir out;
    auto r = run_cli({"texture", "--mesh", out.file("m.obj"), "--front", out.file("f.png"), "-o", out.file("o"),
                      "--align", "landmarks", "--focal", "free"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--focal: expected shared or per-view, got 'free'") != std::string::npos);
    CHECK_FALSE(test::file_exists(out.file("o")));
}

// The checks on a pin fit, without shared data: the procedural capture's exact projections (as the
// landmark test of test_job.cpp makes them) with the left and right photos' pins swapped — each fits
// exactly (RMS ~0), but the camera named left sits on the right: refused with the figure, nothing written;
// --force writes the outputs with both side views' warnings.
TEST_CASE("texture --align landmarks: pins of the right photo filed under left are refused - --force warns", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    test::TempDir out;
    auto mesh = load_obj(cap + "/mesh.obj");
    REQUIRE(mesh.ok());
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    Json views = Json::object();
    for (const Camera& c : *cams) {
        const PinholeCamera pc = pinhole_of(c);
        Json pts = Json::array();
        for (int k = 0; k < 24; ++k) {
            const std::size_t id = (static_cast<std::size_t>(k) * 337u + 11u) % mesh->positions.size();
            glm::dvec2 px;
            REQUIRE(pinhole_project(pc, glm::dvec3(mesh->positions[id]), &px));
            Json pt = Json::object();
            pt.set("vertex", Json::number(static_cast<double>(id)));
            pt.set("x", Json::number(px.x));
            pt.set("y", Json::number(px.y));
            pts.push(pt);
        }
        views.set(c.name == "left" ? "right" : (c.name == "right" ? "left" : c.name), pts);
    }
    Json doc = Json::object();
    doc.set("views", views);
    test::write_text(out.file("pins.json"), doc.dump());
    std::vector<std::string> args = {"texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                                     cap + "/front.png", "--right", cap + "/right.png", "--align", "landmarks",
                                     "--landmarks", out.file("pins.json"), "--texture-size", "128", "--turntable", "0",
                                     "--render-size", "32", "--no-figures", "-o", out.file("o")};
    auto r = run_cli(args);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: error: camera check: view left: yaw +45.0\xC2\xB0 is not on the left side (expected <= "
                   "-22.5\xC2\xB0) (--force accepts the cameras, with warnings)\n");
    CHECK_FALSE(test::file_exists(out.file("o")));
    args.push_back("--force");
    auto f = run_cli(args);
    INFO(f.err);
    REQUIRE(f.exit_code == 0);
    const Json rep = report_of(out.file("o"));
    const Json* w = rep.find("alignment")->find("checks")->find("warnings");
    REQUIRE(w->size() == 2);
    CHECK((*w)[0].as_string() == "camera check: view left: yaw +45.0\xC2\xB0 is not on the left side (expected <= -22.5\xC2\xB0)");
    CHECK((*w)[1].as_string() == "camera check: view right: yaw -45.0\xC2\xB0 is not on the right side (expected >= +22.5\xC2\xB0)");
    CHECK(f.err.find("facetex: warning: camera check: view right: yaw -45.0\xC2\xB0 is not on the right side (expected >= "
                     "+22.5\xC2\xB0) (--force)\n") != std::string::npos);
    CHECK(rep.find("alignment")->find("checks")->find("rms_max_px")->as_number() == std::sqrt(2.0 * 256.0 * 256.0) / 50.0);
    CHECK(rep.find("alignment")->find("focal")->find("rms_px")->as_number() < 1e-6);
}
