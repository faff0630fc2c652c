// The non-rigid template fit (facetex/fit.hpp, SPEC.md §6.15): the basis (nodes, weights, graph), the fit of the
// procedural head's template (synth --template-deform) to pins of the head itself — pin RMS down below 0.5 px,
// an exact template left as it is — a golden case of the fitted positions, and the job's --deform words.
#include "test_support.hpp"

#include "facetex/camera.hpp"
#include "facetex/fit.hpp"
#include "facetex/head.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/synth.hpp"
#include "facetex/texture_job.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace facetex;
using facetex::test::run_cli;

namespace {

// Three orbit cameras (yaw −45, 0, 45) of 191 x 173 px around the head's bounding sphere, and as pins every
// 17th vertex of `person` that faces the camera, at its projection: the clicks on photos of `person`.
std::vector<FitView> pinned_views(const Mesh& person) {
    const BoundingSphere bs = bounding_sphere(person.positions);
    std::vector<FitView> views;
    const char* names[3] = {"left", "front", "right"};
    for (int k = 0; k < 3; ++k) {
        OrbitCamera o;
        o.yaw_deg = -45.0 + 45.0 * k;
        o.distance = 3.5 * bs.radius;
        o.target = bs.centre;
        o.width = 191;
        o.height = 173;
        auto cam = pinhole_orbit(o);
        REQUIRE(cam.ok());
        FitView v;
        v.name = names[k];
        v.camera = *cam;
        const glm::dvec3 eye = orbit_eye(bs.centre, o.distance, o.yaw_deg, 0.0);
        for (Index i = 0; i < person.positions.size(); i += 17) {
            const glm::dvec3 p(person.positions[i]);
            const glm::dvec3 n(person.normals[i]);
            if (glm::dot(n, eye - p) <= 0.0) continue;
            FitPin pin;
            pin.vertex = {i, i, i};
            REQUIRE(pinhole_project(*cam, p, &pin.pixel));
            v.pins.push_back(pin);
        }
        views.push_back(v);
    }
    return views;
}

}  // namespace

TEST_CASE("deform basis: farthest-point nodes - weights sum to 1 - pinned vertices first - a symmetric graph", "[fit]") {
    const Mesh head = procedural_head_mesh();
    const DeformBasis b = make_deform_basis(head.positions, 40, {7, 300, 301, 900}, 3);
    REQUIRE(b.node_vertex.size() == 40);
    CHECK(b.node_vertex[0] == 7);  // the lowest pinned vertex
    CHECK((b.node_vertex[1] == 300 || b.node_vertex[1] == 301 || b.node_vertex[1] == 900));
    CHECK((b.node_vertex[2] == 300 || b.node_vertex[2] == 301 || b.node_vertex[2] == 900));
    for (std::size_t i = 0; i < head.positions.size(); ++i) {
        double s = 0.0;
        for (double w : b.weight[i]) {
            CHECK(w >= 0.0);
            s += w;
        }
        CHECK(std::fabs(s - 1.0) < 1e-12);
    }
    // A node's vertex is carried by the node alone (its nearest node at distance 0, weight (1 − 0)² first).
    CHECK(b.node[b.node_vertex[5]][0] == 5);
    for (std::size_t j = 0; j < b.neighbours.size(); ++j) {
        CHECK(!b.neighbours[j].empty());
        for (Index k : b.neighbours[j]) {
            const auto& nk = b.neighbours[k];
            CHECK(std::find(nk.begin(), nk.end(), static_cast<Index>(j)) != nk.end());
        }
    }
}

TEST_CASE("template fit: the S = 1 template onto pins of the head - RMS below 0.5 px - golden positions", "[fit]") {
    const Mesh head = procedural_head_mesh();
    const Mesh tpl = deform_template(head, procedural_head_anchors(), 1.0);
    const std::vector<FitView> views = pinned_views(head);
    TemplateFitOptions o;
    o.f_min = 50.0;
    o.f_max = 5000.0;
    auto fit = fit_template(tpl.positions, views, o);
    REQUIRE(fit.ok());
    INFO("iterations " << fit->iterations << ", rejected " << fit->rejected << ", max displacement "
                       << fit->max_displacement);
    REQUIRE(fit->rms_after_px.size() == 3);
    for (std::size_t v = 0; v < 3; ++v) {
        INFO(views[v].name << ": " << views[v].pins.size() << " pins, RMS " << fit->rms_before_px[v] << " -> "
                           << fit->rms_after_px[v] << " px");
        CHECK(fit->rms_before_px[v] > 1.0);
        CHECK(fit->rms_after_px[v] < 0.5);
    }
    CHECK(!fit->skipped);
    CHECK(fit->iterations > 0);
    CHECK(fit->energy_pins < fit->energy_pins_before);
    CHECK(fit->max_displacement > 0.0);
    CHECK(fit->positions.size() == tpl.positions.size());
    std::vector<float> xyz;
    for (const glm::dvec3& p : fit->positions)
        for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(p[k]));
    CHECK(test::check_reference_bytes("fit/procedural_s1_positions", static_cast<int>(fit->positions.size()), 1, 3,
                                      xyz.data(), xyz.size() * sizeof(float),
                                      "fit_template(deform_template(procedural head, 1.0), pins of every 17th facing "
                                      "vertex, orbit cameras 191x173) positions, float32 LE") == "");
}

TEST_CASE("template fit: an exact template is left as it is - skipped - or within 1e-9 when forced", "[fit]") {
    const Mesh head = procedural_head_mesh();
    const std::vector<FitView> views = pinned_views(head);
    auto fit = fit_template(head.positions, views, TemplateFitOptions{});
    REQUIRE(fit.ok());
    CHECK(fit->skipped);
    CHECK(fit->iterations == 0);
    for (std::size_t i = 0; i < head.positions.size(); ++i)
        CHECK((fit->positions[i] == glm::dvec3(head.positions[i])));
    // Forced (no skip): the pins are exact to rounding; the fit moves nothing by more than 1e-9 of the head.
    TemplateFitOptions forced;
    forced.skip_rms_px = -1.0;
    auto f2 = fit_template(head.positions, views, forced);
    REQUIRE(f2.ok());
    CHECK(!f2->skipped);
    const double r = bounding_sphere(head.positions).radius;
    CHECK(f2->max_displacement < 1e-9 * r);
    for (double v : f2->rms_after_px) CHECK(v < 1e-6);
}

TEST_CASE("template fit: no pins - a pin behind its camera - are errors", "[fit]") {
    const Mesh head = procedural_head_mesh();
    std::vector<FitView> views = pinned_views(head);
    std::vector<FitView> none = views;
    for (FitView& v : none) v.pins.clear();
    auto f = fit_template(head.positions, none, TemplateFitOptions{});
    REQUIRE(!f.ok());
    CHECK(f.error().message == "template fit: no pins");
    // The front camera turned around: every pin is behind it.
    for (int r = 0; r < 3; ++r) views[1].camera.R[2][r] = -views[1].camera.R[2][r];
    for (int r = 0; r < 3; ++r) views[1].camera.R[0][r] = -views[1].camera.R[0][r];
    views[1].camera.t[2] = -views[1].camera.t[2];
    auto g = fit_template(head.positions, views, TemplateFitOptions{});
    REQUIRE(!g.ok());
    CHECK(g.error().message == "template fit: a pin of view \"front\" is behind its camera");
}

TEST_CASE("texture --deform: mesh by default with pins - fitted.obj - model.obj is the template - none is the rigid fit",
          "[fit][texture]") {
    test::TempDir dir;
    const std::string cap = dir.file("cap");
    auto s = run_cli({"--quiet", "synth", "--procedural", "--size", "161", "--supersample", "1", "--template-deform",
                      "1", "-o", cap});
    INFO(s.err);
    REQUIRE(s.exit_code == 0);
    auto job = [&](const std::string& out, const std::vector<std::string>& extra) {
        std::vector<std::string> a = {"--quiet", "texture", "--mesh", cap + "/template.obj", "--left", cap + "/left.png",
                                      "--front", cap + "/front.png", "--right", cap + "/right.png", "--align",
                                      "landmarks", "--landmarks", cap + "/template_pins.json", "--texture-size", "128",
                                      "--figures", "none", "--turntable", "0", "-o", out};
        a.insert(a.end(), extra.begin(), extra.end());
        return run_cli(a, 300);
    };
    // The job into dir/NAME; its report.
    auto report = [&](const std::string& name, const std::vector<std::string>& extra) {
        auto r = job(dir.file(name), extra);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        auto rep = load_json(dir.file(name + "/report.json"));
        REQUIRE(rep.ok());
        return *rep;
    };
    const Json rep = report("mesh", {});
    const Json* d = rep.find("deform");
    REQUIRE(d);
    CHECK(d->find("mode")->as_string() == "mesh");
    for (const Json& v : d->find("views")->items()) {
        INFO(v.find("view")->as_string());
        CHECK(v.find("rms_after_px")->as_number() < 0.5);
        CHECK(v.find("rms_after_px")->as_number() < v.find("rms_before_px")->as_number());
        // The fitted shape's outline sits closer to the matte than the template's (measured, not fitted).
        const double ib = v.find("silhouette_iou_before")->as_number(), ia = v.find("silhouette_iou_after")->as_number();
        CHECK(ib > 0.5);
        CHECK(ia > ib);
        CHECK(ia <= 1.0);
    }
    CHECK(d->find("iterations")->as_number() > 0);
    CHECK(d->find("max_displacement")->as_number() > 0.0);
    CHECK(d->find("energy_after")->find("total_px2")->as_number() <
          d->find("energy_before")->find("total_px2")->as_number());
    // model.obj: the template's positions; fitted.obj: other positions, the same texture coordinates.
    auto tpl = load_obj(cap + "/template.obj");
    auto model = load_obj(dir.file("mesh/model.obj"));
    auto fitted = load_obj(dir.file("mesh/fitted.obj"));
    REQUIRE((tpl.ok() && model.ok() && fitted.ok()));
    CHECK(model->positions == tpl->positions);
    CHECK(fitted->positions != tpl->positions);
    CHECK(fitted->texcoords == model->texcoords);
    CHECK(fitted->positions.size() == tpl->positions.size());
    // --deform none: the rigid fit; no fitted.obj, no "deform" in the report; the job record says none.
    auto n = job(dir.file("none"), {"--deform", "none"});
    INFO(n.err);
    REQUIRE(n.exit_code == 0);
    CHECK(!test::file_exists(dir.file("none/fitted.obj")));
    auto nrep = load_json(dir.file("none/report.json"));
    REQUIRE(nrep.ok());
    CHECK(nrep->find("deform") == nullptr);
    CHECK(nrep->find("job")->find("deform")->as_string() == "none");
    // model.obj is the template in both (the same atlas, the template's own positions).
    CHECK(test::read_text(dir.file("none/model.obj")) == test::read_text(dir.file("mesh/model.obj")));
    // --contour-weight 0: pins only. The default's contour term brings every outline nearer its matte than pins
    // alone do, with outline vertices in every view, and leaves the pins within 0.5 px.
    const Json prep = report("pins_only", {"--contour-weight", "0"});
    const Json* pd = prep.find("deform");
    REQUIRE(pd);
    CHECK(pd->find("contour_weight")->as_number() == 0.0);
    CHECK(pd->find("energy_after")->find("contour_px2")->as_number() == 0.0);
    CHECK(d->find("contour_weight")->as_number() == 0.1);
    CHECK(d->find("energy_after")->find("contour_px2")->as_number() <
          d->find("energy_before")->find("contour_px2")->as_number());
    for (std::size_t v = 0; v < 3; ++v) {
        const Json& with = (*d->find("views"))[v];
        const Json& without = (*pd->find("views"))[v];
        INFO(with.find("view")->as_string());
        CHECK(with.find("outline_vertices")->as_number() > 10);
        CHECK(without.find("outline_vertices")->as_number() == 0);
        CHECK(with.find("silhouette_iou_after")->as_number() > without.find("silhouette_iou_after")->as_number());
        CHECK(with.find("rms_after_px")->as_number() < 0.5);
    }
    const auto bad = run_cli({"--quiet", "texture", "--contour-weight", "11"}, 60);
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("option --contour-weight: 11 is out of range") != std::string::npos);
}

TEST_CASE("contour map: signed 3-4 chamfer distances to a matte's outline on an odd fixture", "[fit]") {
    // 7 × 5 matte, a 3 × 2 block inside at x 2..4, y 1..2 (≥ 128), 127 counts as outside.
    std::vector<std::uint8_t> m(35, 0);
    for (int y = 1; y <= 2; ++y)
        for (int x = 2; x <= 4; ++x) m[static_cast<std::size_t>(y) * 7 + x] = 255;
    m[0] = 127;
    const ContourMap c = contour_map(m.data(), 7, 5);
    REQUIRE(c.width == 7);
    REQUIRE(c.height == 5);
    auto at = [&](int x, int y) { return c.sdf[static_cast<std::size_t>(y) * 7 + x]; };
    CHECK(at(3, 1) == -0.5f);         // inside, next to the outside (chamfer 3): −(1 − ½)
    CHECK(at(1, 1) == 0.5f);          // outside, next to the block
    CHECK(at(0, 1) == 1.5f);          // two axial steps
    CHECK(at(1, 0) == Approx(4.0 / 3.0 - 0.5));  // one diagonal step (4)
    CHECK(at(6, 4) == Approx(8.0 / 3.0 - 0.5));  // two diagonal steps from (4, 2)
    CHECK(at(0, 0) > 0.0f);           // 127 is outside
}

TEST_CASE("texture --deform: bad words - mesh without pins - warp not in this branch - the job record's word",
          "[fit][texture][cli]") {
    test::TempDir dir;
    const std::string& cap = test::procedural_capture(64);
    const std::vector<std::string> base = {"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png",
                                           "--front", cap + "/front.png", "--right", cap + "/right.png", "--cameras",
                                           cap + "/cameras.json", "--figures", "none", "--turntable", "0",
                                           "--texture-size", "64"};
    auto with = [&](const std::vector<std::string>& extra, const std::string& out) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        a.insert(a.end(), {"-o", dir.file(out)});
        return run_cli(a);
    };
    auto bad = with({"--deform", "rigid"}, "bad");
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("--deform: expected mesh, warp or none, got 'rigid'") != std::string::npos);
    CHECK(!test::file_exists(dir.file("bad")));
    auto nopins = with({"--deform", "mesh"}, "nopins");
    CHECK(nopins.exit_code == 1);
    CHECK(nopins.err.find("--deform mesh needs pins: --align landmarks --landmarks L.json") != std::string::npos);
    CHECK(!test::file_exists(dir.file("nopins")));
    auto warp = with({"--deform", "warp"}, "warp");
    CHECK(warp.exit_code == 1);
    CHECK(!test::file_exists(dir.file("warp")));
    // Given cameras: the default is none, and the job runs as before.
    auto ok = with({}, "ok");
    INFO(ok.err);
    CHECK(ok.exit_code == 0);
    CHECK(!test::file_exists(dir.file("ok/fitted.obj")));
    // The job record: "deform" read back; another word is an error at its line and column.
    Json doc = Json::object();
    doc.set("mesh", Json::string(cap + "/mesh.obj"));
    doc.set("deform", Json::string("mesh"));
    Json names = Json::array(), photos = Json::array();
    names.push(Json::string("front"));
    photos.push(Json::string(cap + "/front.png"));
    doc.set("views", names);
    doc.set("photos", photos);
    auto j = texture_job_from_json(doc, "job.json");
    INFO((j.ok() ? std::string() : j.error().to_string()));
    REQUIRE(j.ok());
    REQUIRE(j->deform.has_value());
    CHECK(*j->deform == DeformMode::mesh);
    CHECK(texture_job_to_json(*j).find("deform")->as_string() == "mesh");
    auto parsed = parse_json("{\"deform\": \"bend\"}", "job.json");
    REQUIRE(parsed.ok());
    auto e = texture_job_from_json(*parsed, "job.json");
    REQUIRE(!e.ok());
    CHECK(e.error().to_string().find("job.json:1:") != std::string::npos);
    CHECK(e.error().to_string().find("\"mesh\", \"warp\" or \"none\"") != std::string::npos);
    CHECK(!parse_deform_mode("Mesh").has_value());
    CHECK(std::string(to_string(DeformMode::warp)) == "warp");
}
