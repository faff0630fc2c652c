// Template test data (`facetex synth --template-deform S`, SPEC.md §6.14): the deformation field, the template
// (identity at S = 0, no flipped triangle at S = 1), its pins, its truth renders, a texture job on it, golden
// hashes, bad strengths and maps.
#include "test_support.hpp"

#include "facetex/camera.hpp"
#include "facetex/head.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/project.hpp"
#include "facetex/synth.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include <glm/glm.hpp>

using namespace facetex;
using facetex::test::run_cli;

namespace {

double dot(const glm::dvec3& a, const glm::dvec3& b) { return ((a.x * b.x) + (a.y * b.y)) + (a.z * b.z); }
glm::dvec3 face_normal(const Mesh& m, const Triangle& t) {
    const glm::dvec3 a(m.positions[t.p[0]]), b(m.positions[t.p[1]]), c(m.positions[t.p[2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a;
    return glm::dvec3((e1.y * e2.z) - (e1.z * e2.y), (e1.z * e2.x) - (e1.x * e2.z), (e1.x * e2.y) - (e1.y * e2.x));
}

// Triangles whose normal turned by 90° or more against the original (n·n' <= 0; flipped or degenerate), and
// the smallest cosine between the two normals over the triangles of non-zero area.
struct Flips {
    std::size_t flipped = 0;
    double min_cos = 1.0;
};
Flips count_flips(const Mesh& a, const Mesh& b) {
    Flips f;
    for (std::size_t i = 0; i < a.triangles.size(); ++i) {
        const glm::dvec3 n0 = face_normal(a, a.triangles[i]), n1 = face_normal(b, b.triangles[i]);
        const double d = dot(n0, n1), l = std::sqrt(dot(n0, n0) * dot(n1, n1));
        if (!(d > 0.0)) ++f.flipped;
        if (l > 0.0) f.min_cos = std::min(f.min_cos, d / l);
    }
    return f;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

// `facetex synth --procedural --size SIZE --supersample 1 --template-deform S` into dir/name.
std::string procedural_template(const test::TempDir& dir, const std::string& name, const std::string& S,
                                int size = 128) {
    const std::string cap = dir.file(name);
    auto r = run_cli({"--quiet", "synth", "--procedural", "--size", std::to_string(size), "--supersample", "1",
                      "--template-deform", S, "-o", cap});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return cap;
}

std::vector<LandmarkView> load_pins(const std::string& path) {
    auto j = load_json(path);
    REQUIRE(j.ok());
    auto lv = landmarks_from_json(*j, path);
    REQUIRE(lv.ok());
    return *lv;
}

// Runs `facetex texture` on the template with its pins (--align landmarks) against the template's truth.
Json texture_on_template(const std::string& cap, const std::string& out, const std::string& mesh = "") {
    auto r = run_cli({"--quiet", "texture", "--mesh", mesh.empty() ? cap + "/template.obj" : mesh, "--left",
                      cap + "/left.png", "--front", cap + "/front.png", "--right", cap + "/right.png", "--align",
                      "landmarks", "--landmarks", cap + "/template_pins.json", "--truth", cap + "/template_truth",
                      "--truth-texture", cap + "/texture.png", "--texture-size", "256", "--figures", "none",
                      "--turntable", "0", "--render-size", "64", "-o", out},
                     600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto j = load_json(out + "/report.json");
    REQUIRE(j.ok());
    return *j;
}

}  // namespace

TEST_CASE("template field: S = 0 is the identity - the stated magnitudes at S = 1 - C1 pieces", "[synth]") {
    const Mesh head = procedural_head_mesh();
    const FaceAnchors a = procedural_head_anchors();
    CHECK(check_face_anchors(a, head) == "");
    CHECK(mesh_difference(deform_template(head, a, 0.0), head) == "");
    glm::dvec3 lo(1e30), hi(-1e30);
    for (const glm::vec3& p : head.positions)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], static_cast<double>(p[k]));
            hi[k] = std::max(hi[k], static_cast<double>(p[k]));
        }
    for (const glm::vec3& p : head.positions) {
        const glm::dvec3 q = template_deform_point(glm::dvec3(p), a, lo, hi, 0.0);
        CHECK((q.x == p.x && q.y == p.y && q.z == p.z));
    }
    auto f = [&](const glm::dvec3& p) { return template_deform_point(p, a, lo, hi, 1.0); };
    const double s = 0.93;
    // Eyes: x separation ×1.08, then the overall scale.
    const double e0 = a.eye_l.x - a.eye_r.x, e1 = f(a.eye_l).x - f(a.eye_r).x;
    CHECK(std::fabs(e1 / e0 - 1.08 * s) < 1e-12);
    // Nose: root to tip ×1.2 (the root stays), then the scale.
    const glm::dvec3 n0 = a.nose_tip - a.nose_root, n1 = f(a.nose_tip) - f(a.nose_root);
    CHECK(std::fabs(std::sqrt(dot(n1, n1) / dot(n0, n0)) - 1.2 * s) < 1e-12);
    // Skull: the top pole rises by 10 % of top − brow line, then the scale about the box centre.
    const glm::dvec3 top(head.positions[0]);
    const double cy = (lo.y + hi.y) * 0.5, want_top = cy + s * ((top.y + 0.1 * (hi.y - a.brow_y)) - cy);
    CHECK(std::fabs(f(top).y - want_top) < 1e-12);
    // Jaw: below the mouth (and away from the nose) x about o.x ×1.12.
    const double ox = (a.eye_r.x + a.eye_l.x) * 0.5;
    const double jy = (a.mouth.y + a.chin.y) * 0.5;
    const glm::dvec3 pl(ox - 1.0, jy, 0.0), pr(ox + 1.0, jy, 0.0);
    CHECK(std::fabs((f(pr).x - f(pl).x) / 2.0 - 1.12 * s) < 1e-12);
    // Continuity across the pieces' boundaries (jaw fade at the mouth and eye heights, skull at the brow line,
    // bump rims): the field moves by O(step) across each.
    const double L = (a.eye_r.y + a.eye_l.y) * 0.5 - a.mouth.y;
    for (const double y : {a.mouth.y, (a.eye_r.y + a.eye_l.y) * 0.5, a.brow_y, a.chin.y, a.chin.y - L}) {
        const glm::dvec3 below(0.7, y - 1e-9, 1.0), above(0.7, y + 1e-9, 1.0);
        CHECK(glm::length(f(above) - f(below)) < 1e-8);
    }
    const double rim = glm::length(a.nose_tip - a.nose_root);
    const glm::dvec3 in = a.nose_tip + glm::dvec3(0.0, 0.0, rim - 1e-9), out = a.nose_tip + glm::dvec3(0.0, 0.0, rim + 1e-9);
    CHECK(glm::length(f(in) - f(out)) < 1e-8);
}

TEST_CASE("template of the procedural head: no flipped triangle up to S = 1 - same ids and texcoords - golden positions", "[synth]") {
    const Mesh head = procedural_head_mesh();
    const FaceAnchors a = procedural_head_anchors();
    for (const double S : {0.25, 0.5, 0.75, 1.0}) {
        const Mesh t = deform_template(head, a, S);
        REQUIRE(t.positions.size() == head.positions.size());
        REQUIRE(t.triangles.size() == head.triangles.size());
        CHECK(t.texcoords == head.texcoords);
        bool same_tris = true;
        for (std::size_t i = 0; i < t.triangles.size(); ++i)
            for (int k = 0; k < 3; ++k)
                same_tris = same_tris && t.triangles[i].p[k] == head.triangles[i].p[k] &&
                            t.triangles[i].t[k] == head.triangles[i].t[k];
        CHECK(same_tris);
        const Flips fl = count_flips(head, t);
        INFO("S = " << S << ": smallest cosine between a triangle's normals " << fl.min_cos);
        CHECK(fl.flipped == 0);
        CHECK(fl.min_cos > 0.5);
        const ProceduralHeadStats st = mesh_topology_stats(t);
        CHECK(st.boundary_edges == 0);
        CHECK(st.inconsistent_edges == 0);
        CHECK(st.volume > 0.0);
        // The normals are recomputed as the head computes its own: unit length.
        for (const glm::vec3& n : t.normals) CHECK(std::fabs((n.x * n.x + n.y * n.y + n.z * n.z) - 1.0f) < 1e-5f);
        if (S == 1.0) {
            const std::string e = test::check_reference_bytes(
                "synth/template_procedural_s1_positions", static_cast<int>(t.positions.size()), 1, 3,
                t.positions.data(), t.positions.size() * sizeof(glm::vec3),
                "deform_template(procedural_head_mesh(), procedural_head_anchors(), 1.0) positions, float32 LE");
            CHECK(e == "");
        }
    }
}

TEST_CASE("synth --template-deform 0: the template is the head byte for byte - its truth is the truth", "[synth]") {
    test::TempDir dir;
    const std::string cap = procedural_template(dir, "s0", "0");
    const std::string mesh = test::read_text(cap + "/mesh.obj"), tpl = test::read_text(cap + "/template.obj");
    REQUIRE(!mesh.empty());
    CHECK(replace_once(tpl, "mtllib template.mtl\n", "mtllib mesh.mtl\n") == mesh);
    CHECK(test::read_text(cap + "/template.mtl") == test::read_text(cap + "/mesh.mtl"));
    CHECK(test::read_text(cap + "/template.mtl").find("map_Kd texture.png") != std::string::npos);
    for (const std::string& f : test::list_dir(cap + "/truth")) {
        INFO(f);
        CHECK(test::read_text(cap + "/template_truth/" + f) == test::read_text(cap + "/truth/" + f));
    }
    CHECK(test::list_dir(cap + "/template_truth") == test::list_dir(cap + "/truth"));
    // The output directory's marker lists the new files.
    const std::string marker = test::read_text(cap + "/.facetex");
    for (const char* f : {"template.obj", "template.mtl", "template_pins.json", "template_truth"})
        CHECK(marker.find(std::string("\"") + f) != std::string::npos);
    // Without --template-deform none of them is written.
    auto r = run_cli({"--quiet", "synth", "--procedural", "--size", "32", "--supersample", "1", "-o", dir.file("plain")});
    REQUIRE(r.exit_code == 0);
    for (const char* f : {"template.obj", "template.mtl", "template_pins.json", "template_truth"})
        CHECK_FALSE(test::file_exists(dir.file("plain/") + f));
}

TEST_CASE("template pins: in the photo - on the subject - where the vertex projects - the same for every S - golden bytes",
          "[synth]") {
    test::TempDir dir;
    const std::string cap = procedural_template(dir, "s1", "1");
    const std::string cap0 = procedural_template(dir, "s0", "0");
    // The pins are the person's (the original head's) points: they do not depend on S.
    CHECK(test::read_text(cap + "/template_pins.json") == test::read_text(cap0 + "/template_pins.json"));
    const auto views = load_pins(cap + "/template_pins.json");
    REQUIRE(views.size() == 3);
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    auto mesh = load_obj(cap + "/mesh.obj");
    REQUIRE(mesh.ok());
    const std::vector<Index> pins = template_pin_vertices(*mesh, procedural_head_anchors());
    CHECK(pins.size() == 176);
    std::map<std::string, std::size_t> counts;
    for (std::size_t v = 0; v < 3; ++v) {
        const LandmarkView& lv = views[v];
        const Camera& cam = (*cams)[v];
        REQUIRE(lv.name == cam.name);
        counts[lv.name] = lv.points.size();
        auto matte = load_image(cap + "/matte/" + lv.name + ".png", 1);
        REQUIRE(matte.ok());
        const glm::dmat4 P = glm::dmat4(cam.proj) * glm::dmat4(cam.view);
        std::size_t pos = 0;
        for (const Landmark& l : lv.points) {
            INFO(lv.name << " vertex " << l.vertex);
            // In the order of the pin set, each vertex once.
            while (pos < pins.size() && pins[pos] != l.vertex) ++pos;
            CHECK(pos < pins.size());
            CHECK(l.x >= 0.0);
            CHECK(l.y >= 0.0);
            CHECK(l.x < cam.width);
            CHECK(l.y < cam.height);
            // On the subject: the matte covers its pixel or, for a point on the contour (an ear's rim), a
            // neighbour of it.
            int cover = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int x = std::min(cam.width - 1, std::max(0, int(l.x) + dx));
                    const int y = std::min(cam.height - 1, std::max(0, int(l.y) + dy));
                    cover = std::max(cover, int(matte->pixel(x, y)[0]));
                }
            CHECK(cover == 255);
            // Where the vertex projects through the photo's camera (cameras.json).
            const glm::dvec4 c = P * glm::dvec4(glm::dvec3(mesh->positions[l.vertex]), 1.0);
            CHECK(std::fabs((c.x / c.w + 1.0) * 0.5 * cam.width - l.x) < 1e-9);
            CHECK(std::fabs((1.0 - c.y / c.w) * 0.5 * cam.height - l.y) < 1e-9);
        }
    }
    INFO("pins: left " << counts["left"] << ", front " << counts["front"] << ", right " << counts["right"]);
    CHECK(counts["front"] == 168);
    CHECK(counts["left"] == 107);
    CHECK(counts["right"] == 107);
    // Hidden or turned-away points are dropped: the side views see fewer; the far cheek's grid points go.
    auto bytes = test::read_text(cap + "/template_pins.json");
    CHECK(test::check_reference_bytes("synth/template_procedural_pins_128", static_cast<int>(bytes.size()), 1, 1,
                                      bytes.data(), bytes.size(),
                                      "facetex synth --procedural --size 128 --supersample 1 --template-deform 1 "
                                      "(template_pins.json bytes)") == "");
}

TEST_CASE("synth --template-deform 1: golden hashes of the template and its truth renders", "[synth]") {
    test::TempDir dir;
    const std::string cap = procedural_template(dir, "s1", "1");
    const std::string cmd = "facetex synth --procedural --size 128 --supersample 1 --template-deform 1";
    const std::string obj = test::read_text(cap + "/template.obj");
    CHECK(test::check_reference_bytes("synth/template_procedural_obj", static_cast<int>(obj.size()), 1, 1, obj.data(),
                                      obj.size(), cmd + " (template.obj bytes)") == "");
    for (const char* yaw : {"0", "-30", "60"}) {
        auto img = load_image(cap + "/template_truth/truth_" + yaw + ".png");
        REQUIRE(img.ok());
        CHECK(test::check_reference(std::string("synth/template_procedural_128_truth_") + yaw, *img,
                                    cmd + " (template_truth/truth_" + yaw + ".png)") == "");
    }
    // The template differs from the head where the features moved: its front truth is not the head's.
    CHECK(test::read_text(cap + "/template_truth/truth_0.png") != test::read_text(cap + "/truth/truth_0.png"));
    auto reread = load_obj(cap + "/template.obj");
    REQUIRE(reread.ok());
    CHECK(mesh_difference(*reread, [&] {
              Mesh t = deform_template(procedural_head_mesh(), procedural_head_anchors(), 1.0);
              t.materials = reread->materials;
              for (auto& tr : t.triangles) tr.material = 0;
              return t;
          }()) == "");
}

TEST_CASE("texture on the template with its pins: runs - reports the fit and the truth PSNR", "[synth]") {
    test::TempDir dir;
    const std::string c0 = procedural_template(dir, "s0", "0"), c1 = procedural_template(dir, "s1", "1");
    const Json r0 = texture_on_template(c0, dir.file("t0")), r1 = texture_on_template(c1, dir.file("t1"));
    auto fit = [](const Json& r) {
        const Json* views = r.find("alignment")->find("views");
        REQUIRE(views);
        REQUIRE(views->size() == 3);
        double worst = 0.0;
        for (const Json& v : views->items()) worst = std::max(worst, v.find("rms_px")->as_number());
        return worst;
    };
    auto psnr = [](const Json& r) { return r.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number(); };
    const double rms0 = fit(r0), rms1 = fit(r1), p0 = psnr(r0), p1 = psnr(r1);
    INFO("S = 0: pin RMS " << rms0 << " px, PSNR " << p0 << " dB; S = 1: pin RMS " << rms1 << " px, PSNR " << p1 << " dB");
    WARN("template texture job: S = 0: pin RMS " << rms0 << " px, PSNR " << p0 << " dB; S = 1: pin RMS " << rms1
                                                  << " px, PSNR " << p1 << " dB");
    // S = 0: the pins are exact projections of the template's own vertices.
    CHECK(rms0 < 0.01);
    CHECK(p0 > 25.0);
    // S = 1: the template is another person: the pins no longer fit one camera exactly, and the texture is worse.
    CHECK(rms1 > 10 * rms0);
    CHECK(p1 < p0);
}

TEST_CASE("synth --template-deform: bad strengths - a map without --template-deform - --mesh without a map",
          "[synth][cli]") {
    test::TempDir dir;
    const std::string out = dir.file("cap");
    for (const char* bad : {"1.5", "-0.1", "nan", "inf", "abc", ""}) {
        INFO(bad);
        auto r = run_cli({"synth", "--procedural", "--size", "32", "--template-deform", bad, "-o", out});
        CHECK(r.exit_code == 2);
        CHECK(r.err.find(std::string("--template-deform: expected a strength in [0, 1], got '") + bad + "'") !=
              std::string::npos);
    }
    auto r = run_cli({"synth", "--procedural", "--size", "32", "--template-landmarks", "m.json", "-o", out});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--template-landmarks needs --template-deform S") != std::string::npos);
    r = run_cli({"synth", "--mesh", "m.obj", "--texture", "t.png", "--template-deform", "1", "-o", out});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--template-deform with --mesh needs --template-landmarks MAP.json") != std::string::npos);
    CHECK_FALSE(test::file_exists(out));
}

TEST_CASE("synth --template-landmarks: bad maps are errors at their line - nothing written", "[synth][cli]") {
    test::TempDir dir;
    const std::string out = dir.file("cap");
    test::write_text(dir.file("scheme.json"), "{\"scheme\": \"mp468\", \"points\": {}}\n");
    auto r = run_cli({"synth", "--procedural", "--size", "32", "--template-deform", "1", "--template-landmarks",
                      dir.file("scheme.json"), "-o", out});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("scheme.json") + ": error: template anchors: the landmark map's scheme is 'mp468', "
                                               "expected ibug68") != std::string::npos);
    test::write_text(dir.file("few.json"), "{\"scheme\": \"ibug68\", \"points\": {\"ibug_9\": {\"vertex\": 5}, \"ibug_18\": {\"vertex\": 5}}}\n");
    r = run_cli({"synth", "--procedural", "--size", "32", "--template-deform", "1", "--template-landmarks",
                 dir.file("few.json"), "-o", out});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("few.json") + ": error: template anchors: the map has no ibug_19 (the template needs "
                                            "ibug_9 and ibug_18 … ibug_68)") != std::string::npos);
    test::write_text(dir.file("range.json"),
                     "{\"scheme\": \"ibug68\",\n \"points\": {\"ibug_18\": {\"vertex\": 99999999}}}\n");
    r = run_cli({"synth", "--procedural", "--size", "32", "--template-deform", "1", "--template-landmarks",
                 dir.file("range.json"), "-o", out});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("range.json") + ": error: landmark map: point 'ibug_18': vertex 99999999 out of range "
                                              "(the mesh has 8066 vertices)") != std::string::npos);
    test::write_text(dir.file("syntax.json"), "{\"scheme\": \"ibug68\",\n \"points\": {\"ibug_18\": {\"vertex\": x}}}\n");
    r = run_cli({"synth", "--procedural", "--size", "32", "--template-deform", "1", "--template-landmarks",
                 dir.file("syntax.json"), "-o", out});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("syntax.json") + ":2:35: error: expected a value") != std::string::npos);
    CHECK_FALSE(test::file_exists(out));
    CHECK(test::list_dir(dir.path()) == std::vector<std::string>{"few.json", "range.json", "scheme.json", "syntax.json"});
}

TEST_CASE("template of the LPS head: no flipped triangle at S = 1 - pins - a texture job reports", "[synth]") {
    auto data = test::shared_data_or_skip("LPS mesh and texture");
    if (!data) return;
    const std::string mesh_path = *data + "/meshes/lee_perry_smith/LeePerrySmith.obj",
                      tex = *data + "/meshes/lee_perry_smith/Map-COL.jpg",
                      map_path = test::source_path("reference/landmarks/lee_perry_smith.ibug68.json");
    auto mesh = load_obj(mesh_path);
    REQUIRE(mesh.ok());
    auto map = load_mesh_landmarks(map_path);
    REQUIRE(map.ok());
    auto a = face_anchors_from_map(*mesh, *map);
    REQUIRE(a.ok());
    CHECK(mesh_difference(deform_template(*mesh, *a, 0.0), *mesh) == "");
    for (const double S : {0.5, 1.0}) {
        const Mesh t = deform_template(*mesh, *a, S);
        const Flips fl = count_flips(*mesh, t);
        INFO("S = " << S << ": smallest cosine between a triangle's normals " << fl.min_cos);
        CHECK(fl.flipped == 0);
        CHECK(fl.min_cos > 0.5);
    }
    test::TempDir dir;
    const std::string cap = dir.file("cap");
    auto r = run_cli({"--quiet", "synth", "--mesh", mesh_path, "--texture", tex, "--template-deform", "1",
                      "--template-landmarks", map_path, "--size", "256", "-o", cap},
                     600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(test::read_text(cap + "/template.mtl").find("map_Kd texture.png") != std::string::npos);
    const auto views = load_pins(cap + "/template_pins.json");
    REQUIRE(views.size() == 3);
    std::string counts;
    for (const LandmarkView& v : views) {
        counts += " " + v.name + " " + std::to_string(v.points.size());
        CHECK(v.points.size() >= 40);
    }
    const Json rep = texture_on_template(cap, dir.file("tex"), cap + "/template.obj");
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    WARN("LPS template, S = 1, 256 px photos: pins" << counts << "; texture PSNR " << psnr << " dB");
    CHECK(psnr > 15.0);
}

TEST_CASE("synthesize_capture with a template: strength and anchors checked first - nothing written", "[synth]") {
    HeadParams hp;
    hp.columns = 16;
    hp.rows = 8;
    hp.texture_size = 16;
    const Mesh head = procedural_head_mesh(hp);
    const Image tex = procedural_head_texture(hp);
    SynthOptions o;
    o.size = 16;
    o.supersample = 1;
    TemplateOptions to;
    to.anchors = procedural_head_anchors();
    to.texture_file = "texture.png";
    test::TempDir dir;
    auto fails = [&](const TemplateOptions& t) {
        o.template_deform = t;
        const Status st = synthesize_capture(head, tex, o, dir.file("cap"));
        CHECK_FALSE(test::file_exists(dir.file("cap")));
        return st ? std::string() : st.error().message;
    };
    for (const double bad : {-0.5, 1.0000001, std::nan("")}) {
        to.strength = bad;
        CHECK(fails(to).rfind("synth: the template strength must be in [0, 1], got ", 0) == 0);
    }
    to.strength = 1.0;
    TemplateOptions t2 = to;
    t2.anchors.mouth.y = t2.anchors.eye_l.y + 1.0;
    CHECK(fails(t2) == "synth: template anchors: the mouth is not below the eyes");
    t2 = to;
    t2.anchors.eye_l = t2.anchors.eye_r;
    CHECK(fails(t2) == "synth: template anchors: the eye centres coincide");
    t2 = to;
    t2.anchors.chin.y = t2.anchors.mouth.y;
    CHECK(fails(t2) == "synth: template anchors: the chin is not below the mouth");
    t2 = to;
    t2.anchors.nose_tip = t2.anchors.nose_root;
    CHECK(fails(t2) == "synth: template anchors: the nose tip coincides with its root");
    t2 = to;
    t2.anchors.brow_y = 100.0;
    CHECK(fails(t2) == "synth: template anchors: the brows are not below the top of the head");
    t2 = to;
    t2.texture_file.clear();
    CHECK(fails(t2) == "synth: the template needs the texture's file name");
    // A small head's template is written whole.
    o.template_deform = to;
    REQUIRE(synthesize_capture(head, tex, o, dir.file("cap")).ok());
    for (const char* f : {"template.obj", "template.mtl", "template_pins.json", "template_truth/truth_0.png",
                          "template_truth/truth_mask_0.png", "template_truth/truth_cameras.json"})
        CHECK(test::file_exists(dir.file("cap/") + f));
}
