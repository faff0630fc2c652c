// The texturing pipeline end to end: synth --procedural → texture, determinism, golden hashes, bad inputs,
// and the captures of the independent OpenGL renderer when ../shared/data is present.
#include "test_support.hpp"

#include "facetex/camera.hpp"
#include "facetex/head.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/synth.hpp"
#include "facetex/texture.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <sys/stat.h>

using namespace facetex;
using facetex::test::run_cli;

namespace {

// One small procedural capture per test process (256² photos), shared by the tests below.
const test::TempDir& capture() {
    static test::TempDir dir;
    static bool made = false;
    if (!made) {
        auto r = run_cli({"--quiet", "synth", "--procedural", "--size", "256", "-o", dir.path()});
        REQUIRE(r.exit_code == 0);
        made = true;
    }
    return dir;
}

std::vector<std::string> texture_args(const std::string& cap, const std::string& out) {
    return {"texture",     "--mesh",   cap + "/mesh.obj", "--left",  cap + "/left.png", "--front",
            cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
            "--texture-size", "512", "--turntable", "2", "--render-size", "96", "-o", out};
}

Json report_of(const std::string& dir) {
    auto j = load_json(dir + "/report.json");
    REQUIRE(j.ok());
    return *j;
}

bool exists(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

TEST_CASE("synth --procedural then texture: outputs - gains - coverage - no green", "[texture]") {
    const std::string cap = capture().path();
    for (const char* f : {"left.png", "front.png", "right.png", "cameras.json", "mesh.obj", "texture.png",
                          "matte/left.png", "truth/truth_cameras.json", "truth/truth_0.png", "truth/truth_mask_0.png"})
        CHECK(exists(cap + "/" + f));
    test::TempDir out;
    auto args = texture_args(cap, out.file("res"));
    args.insert(args.end(), {"--truth", cap + "/truth", "--truth-texture", cap + "/texture.png"});
    args.insert(args.begin(), {"--quiet", "--threads", "2"});
    auto r = run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    for (const char* f : {"model.obj", "model.mtl", "texture.png", "report.json", "renders/view_left.png",
                          "renders/turntable_01.png", "figures/sheet.png", "figures/4.1_front_matte.png",
                          "figures/5.1_mesh_parts.png", "figures/5.2_left_projected_mesh.png",
                          "figures/5.3_before_blending.png", "figures/5.4_textured_model.png",
                          "figures/source_view_map.png", "figures/weight_map.png"})
        CHECK(exists(out.file("res") + "/" + f));
    CHECK(test::read_text(out.file("res") + "/model.mtl").find("map_Kd texture.png") != std::string::npos);
    Json rep = report_of(out.file("res"));
    // Exposures 0.85 / 1 / 1.15 recovered within 1% (front is the reference view).
    const double want[3] = {0.85, 1.0, 1.15};
    const Json* views = rep.find("views");
    REQUIRE(views);
    REQUIRE(views->size() == 3);
    for (std::size_t v = 0; v < 3; ++v) {
        const double e = (*views)[v].find("estimated_exposure")->as_number();
        CHECK(std::fabs(e / want[v] - 1.0) < 0.01);
    }
    const Json* cov = rep.find("coverage");
    CHECK(cov->find("coverage")->as_number() >= 0.995);
    CHECK(cov->find("green_texels")->as_number() == 0);
    const Json* seams = rep.find("seams");
    CHECK(seams->find("delta_e76_after_gains")->as_number() < seams->find("delta_e76_before_gains")->as_number() / 3);
    // Two seams (left|front, front|right); blending and gains flatten the colour step across each.
    REQUIRE(seams->find("per_seam")->size() == 2);
    for (const Json& sm : seams->find("per_seam")->items()) {
        CHECK(sm.find("texel_edges")->as_number() > 100);
        CHECK(sm.find("delta_e76_final")->as_number() < sm.find("delta_e76_hard_cut_raw")->as_number() / 3);
    }
    const Json* truth = rep.find("truth");
    REQUIRE(truth);
    const double psnr = truth->find("pooled_psnr_db_yaw_pm30")->as_number();
    const double bound = truth->find("upper_bound_pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR " << psnr << " dB, upper bound " << bound << " dB");
    CHECK(psnr > 28.0);
    CHECK(psnr <= bound + 0.5);
    CHECK(bound - psnr < 1.5);
}

TEST_CASE("texture: --threads 1 and 2 write the same bytes - golden hashes", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir out;
    for (const char* t : {"1", "2"}) {
        auto args = texture_args(cap, out.file(std::string("t") + t));
        args.insert(args.begin(), {"--quiet", "--threads", t});
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    for (const char* f : {"texture.png", "renders/view_front.png", "renders/turntable_00.png", "figures/sheet.png"})
        CHECK(test::read_text(out.file("t1") + "/" + f) == test::read_text(out.file("t2") + "/" + f));
    CHECK(test::read_text(out.file("t1") + "/model.obj") == test::read_text(out.file("t2") + "/model.obj"));
    auto tex = load_image(out.file("t1") + "/texture.png");
    REQUIRE(tex.ok());
    CHECK(test::check_reference("texture/procedural_256_texture", *tex,
                                "facetex synth --procedural --size 256; facetex texture ... --texture-size 512") == "");
    auto front = load_image(out.file("t1") + "/renders/view_front.png");
    REQUIRE(front.ok());
    CHECK(test::check_reference("texture/procedural_256_render_front", *front,
                                "renders/view_front.png of the case above") == "");
    auto photo = load_image(cap + "/left.png");
    REQUIRE(photo.ok());
    CHECK(test::check_reference("texture/synth_procedural_256_left", *photo, "facetex synth --procedural --size 256") == "");
}

TEST_CASE("texture: bad inputs are clear errors and leave nothing in OUTDIR", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    auto expect_error = [&](std::vector<std::string> args, const std::string& message) {
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find(message) != std::string::npos);
        CHECK_FALSE(exists(out));
        CHECK(tmp.list().size() <= 4);  // only the fixtures this test wrote, no staging leftovers
    };
    SECTION("missing photo") {
        auto a = texture_args(cap, out);
        a[4] = cap + "/nope.png";
        expect_error(a, cap + "/nope.png: error: cannot open");
    }
    SECTION("photo with no green background") {
        Image grey(256, 256, 3, 128);
        REQUIRE(save_png(tmp.file("grey.png"), grey.view()).ok());
        auto a = texture_args(cap, out);
        a[4] = tmp.file("grey.png");
        expect_error(a, tmp.file("grey.png") + ": error: no green background detected");
    }
    SECTION("mesh without faces") {
        test::write_text(tmp.file("empty.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
        auto a = texture_args(cap, out);
        a[2] = tmp.file("empty.obj");
        expect_error(a, tmp.file("empty.obj") + ": error: mesh has no faces");
    }
    SECTION("photos of different sizes") {
        Image small(200, 256, 3, 90);
        REQUIRE(save_png(tmp.file("small.png"), small.view()).ok());
        auto a = texture_args(cap, out);
        a[8] = tmp.file("small.png");
        expect_error(a, tmp.file("small.png") + ": error: photo is 200x256 but");
    }
    SECTION("camera JSON with a singular matrix") {
        auto text = test::read_text(cap + "/cameras.json");
        auto doc = parse_json(text);
        REQUIRE(doc.ok());
        // Replace the front camera's view matrix by zeros.
        std::string s = text;
        auto pos = s.find("\"name\": \"front\"");
        REQUIRE(pos != std::string::npos);
        auto v = s.find("\"view\": [", pos);
        auto e = s.find(']', v);
        s = s.substr(0, v) + "\"view\": [0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0" + s.substr(e);
        test::write_text(tmp.file("cams.json"), s);
        auto a = texture_args(cap, out);
        a[10] = tmp.file("cams.json");
        expect_error(a, tmp.file("cams.json") + ": error: camera \"front\" has a singular view or projection matrix");
    }
}

TEST_CASE("texture on the independent OpenGL captures (lps_flat): PSNR and gains", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    const std::string d = *data;
    test::TempDir out;
    auto r = run_cli({"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
                      d + "/captures/lps_flat/photos/left.png", "--front", d + "/captures/lps_flat/photos/front.png",
                      "--right", d + "/captures/lps_flat/photos/right.png", "--cameras",
                      d + "/captures/lps_flat/photos/cameras.json", "--truth", d + "/captures/lps_lit/truth",
                      "--no-figures", "--turntable", "0", "-o", out.file("lps")}, 600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    Json rep = report_of(out.file("lps"));
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR over yaw -30..30: " << psnr << " dB");
    CHECK(psnr >= 43.5);
    const double want[3] = {0.85, 1.0, 1.15};
    for (std::size_t v = 0; v < 3; ++v)
        CHECK(std::fabs((*rep.find("views"))[v].find("estimated_exposure")->as_number() / want[v] - 1.0) < 0.01);
    CHECK(rep.find("coverage")->find("coverage")->as_number() >= 0.995);
    CHECK(rep.find("coverage")->find("green_texels")->as_number() == 0);
}

TEST_CASE("texture --method thesis and --uv cylindrical run and report", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir out;
    {
        auto args = texture_args(cap, out.file("thesis"));
        args.insert(args.end(), {"--method", "thesis"});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file("thesis"));
        const Json* par = rep.find("parametrization");
        REQUIRE(par);
        CHECK(par->find("method")->as_string() == "thesis");
        REQUIRE(par->find("parts")->size() == 3);
        double tris = 0;
        for (const Json& p : par->find("parts")->items()) tris += p.find("triangles")->as_number();
        CHECK(tris == rep.find("inputs")->find("mesh_triangles")->as_number());
        CHECK(exists(out.file("thesis") + "/figures/5.2_middle_planar_mesh.png"));
    }
    {
        auto args = texture_args(cap, out.file("cyl"));
        args.insert(args.end(), {"--uv", "cylindrical"});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file("cyl"));
        CHECK(rep.find("parametrization")->find("uv")->as_string() == "cylindrical");
        CHECK(rep.find("coverage")->find("coverage")->as_number() >= 0.995);
    }
    {
        test::write_text(out.file("bad.json"), "{\"degreeL\": \"forty\"}");
        auto args = texture_args(cap, out.file("bad"));
        args.insert(args.end(), {"--method", "thesis", "--config", out.file("bad.json")});
        auto r = run_cli(args);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find(out.file("bad.json") + ":1:13: error: ") != std::string::npos);
    }
}


namespace {

// Bakes `mesh` (own UVs) from a synthetic capture of itself textured with a checkerboard, and returns the
// largest shift (in texels, Chebyshev) that best aligns the baked texture with the checker around the
// seams — texels whose 5×5 neighbourhood takes colour from more than one view. 0 = perfectly aligned.
int seam_misalignment(const Mesh& mesh, int tex_size, int photo_size, std::string& info) {
    const std::uint8_t a[3] = {230, 230, 230}, b[3] = {40, 40, 160}, line[3] = {200, 30, 30};
    Image checker = procedural_checker_texture(tex_size, tex_size, 16, 16, a, b, line);
    test::TempDir dir;
    SynthOptions so;
    so.size = photo_size;
    so.truth_yaws.clear();
    REQUIRE(synthesize_capture(mesh, checker, so, dir.path()).ok());
    auto cams = load_cameras(dir.file("cameras.json"));
    REQUIRE(cams.ok());
    std::vector<BakeView> views;
    for (std::size_t i = 0; i < 3; ++i) {
        BakeView v;
        v.name = so.names[i];
        auto p = load_image(dir.file(v.name + ".png"), 3);
        auto m = load_image(dir.file("matte/" + v.name + ".png"), 1);
        REQUIRE(p.ok());
        REQUIRE(m.ok());
        v.photo = std::move(*p);
        v.matte = std::move(*m);
        v.camera = (*cams)[i];
        views.push_back(std::move(v));
    }
    BakeOptions bo;
    bo.texture_size = tex_size;
    bo.reference_view = 1;
    auto res = bake_texture(mesh, views, bo);
    REQUIRE(res.ok());
    const Image& got = res->texture;
    const Image& src = res->source_map;
    const int T = tex_size;
    // Seam texels: seen, with two different source views within ±2 texels.
    std::vector<std::pair<int, int>> seam;
    for (int y = 4; y < T - 4; ++y)
        for (int x = 4; x < T - 4; ++x) {
            if (!res->seen_mask.pixel(x, y)[0]) continue;
            bool mixed = false;
            for (int dy = -2; dy <= 2 && !mixed; ++dy)
                for (int dx = -2; dx <= 2 && !mixed; ++dx) {
                    const std::uint8_t* q = src.pixel(x + dx, y + dy);
                    const std::uint8_t* c = src.pixel(x, y);
                    if ((q[0] | q[1] | q[2]) && (q[0] != c[0] || q[1] != c[1] || q[2] != c[2])) mixed = true;
                }
            if (mixed) seam.push_back({x, y});
        }
    REQUIRE(seam.size() > 100);
    // The shift s in [-3, 3]² minimising Σ |got(x) − checker(x + s)| over the seam texels.
    int best = -1, bx = 0, by = 0;
    std::uint64_t best_err = ~0ull, err0 = 0;
    for (int sy = -3; sy <= 3; ++sy)
        for (int sx = -3; sx <= 3; ++sx) {
            std::uint64_t e = 0;
            for (auto [x, y] : seam)
                for (int k = 0; k < 3; ++k)
                    e += static_cast<std::uint64_t>(std::abs(int(got.pixel(x, y)[k]) - int(checker.pixel(x + sx, y + sy)[k])));
            if (sx == 0 && sy == 0) err0 = e;
            if (e < best_err) {
                best_err = e;
                bx = sx;
                by = sy;
                best = std::max(std::abs(sx), std::abs(sy));
            }
        }
    info = std::to_string(seam.size()) + " seam texels, best shift (" + std::to_string(bx) + "," + std::to_string(by) +
           "), mean abs error at shift 0: " + std::to_string(static_cast<double>(err0) / (3.0 * static_cast<double>(seam.size())));
    return best;
}

}  // namespace

TEST_CASE("checker lines stay aligned across seams: procedural head", "[texture]") {
    std::string info;
    Mesh head = procedural_head_mesh();
    const int m = seam_misalignment(head, 512, 384, info);
    INFO(info);
    CHECK(m <= 1);
}

TEST_CASE("checker lines stay aligned across seams: ICT head and MediaPipe face", "[texture]") {
    auto data = test::shared_data_or_skip("ICT / MediaPipe meshes");
    if (!data) return;
    for (const char* rel : {"/meshes/ict_facekit_neutral/ict_face_head_tri.obj", "/meshes/mediapipe_canonical_face/canonical_face_model.obj"}) {
        auto mesh = load_obj(*data + rel);
        REQUIRE(mesh.ok());
        std::string info;
        const int m = seam_misalignment(*mesh, 512, 384, info);
        INFO(rel << ": " << info);
        CHECK(m <= 1);
    }
}

TEST_CASE("texture --align landmarks recovers the cameras from 2D-3D points", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir out;
    auto mesh = load_obj(cap + "/mesh.obj");
    REQUIRE(mesh.ok());
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    // 24 vertices spread over the mesh, projected exactly by the true cameras.
    Json views = Json::object();
    for (const Camera& c : *cams) {
        Json pts = Json::array();
        const glm::dmat4 V(c.view), P(c.proj);
        for (int k = 0; k < 24; ++k) {
            const std::size_t id = (static_cast<std::size_t>(k) * 337u + 11u) % mesh->positions.size();
            const glm::dvec3 p(mesh->positions[id]);
            glm::dvec4 e, q;
            for (int r = 0; r < 4; ++r) e[r] = (((V[0][r] * p.x) + (V[1][r] * p.y)) + (V[2][r] * p.z)) + V[3][r];
            for (int r = 0; r < 4; ++r) q[r] = (((P[0][r] * e.x) + (P[1][r] * e.y)) + (P[2][r] * e.z)) + (P[3][r] * e.w);
            Json pt = Json::object();
            pt.set("vertex", Json::number(static_cast<double>(id)));
            pt.set("x", Json::number((((q.x / q.w) + 1.0) * 0.5) * c.width));
            pt.set("y", Json::number(((1.0 - (q.y / q.w)) * 0.5) * c.height));
            pts.push(pt);
        }
        views.set(c.name, pts);
    }
    Json doc = Json::object();
    doc.set("views", views);
    test::write_text(out.file("landmarks.json"), doc.dump());
    std::vector<double> psnr;
    for (int mode = 0; mode < 2; ++mode) {
        auto args = texture_args(cap, out.file(mode ? "lm" : "cams"));
        if (mode) {
            args.erase(args.begin() + 9, args.begin() + 11);  // no --cameras
            args.insert(args.end(), {"--align", "landmarks", "--landmarks", out.file("landmarks.json")});
        }
        args.insert(args.end(), {"--truth", cap + "/truth", "--no-figures"});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file(mode ? "lm" : "cams"));
        psnr.push_back(rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number());
        if (mode) {
            for (const Json& v : rep.find("alignment")->find("views")->items()) CHECK(v.find("rms_px")->as_number() < 0.01);
        }
    }
    INFO("PSNR with true cameras " << psnr[0] << " dB, with landmark-fitted cameras " << psnr[1] << " dB");
    CHECK(std::fabs(psnr[0] - psnr[1]) < 0.2);
    // Too few landmarks: a clear error naming the file.
    Json few = Json::object();
    Json fv = Json::object();
    for (const char* n : {"left", "front", "right"}) {
        Json pts = Json::array();
        for (int k = 0; k < 4; ++k) {
            Json pt = Json::object();
            pt.set("vertex", Json::number(k));
            pt.set("x", Json::number(10 + k));
            pt.set("y", Json::number(20 + k * k));
            pts.push(pt);
        }
        fv.set(n, pts);
    }
    few.set("views", fv);
    test::write_text(out.file("few.json"), few.dump());
    auto args = texture_args(cap, out.file("few"));
    args.erase(args.begin() + 9, args.begin() + 11);
    args.insert(args.end(), {"--align", "landmarks", "--landmarks", out.file("few.json")});
    auto r = run_cli(args);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(out.file("few.json") + ": error: view \"left\": landmark fit:") != std::string::npos);
}

TEST_CASE("texture --align silhouette finds the cameras without any given", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir out;
    std::vector<double> psnr;
    for (int mode = 0; mode < 2; ++mode) {
        auto args = texture_args(cap, out.file(mode ? "sil" : "cams"));
        if (mode) {
            args.erase(args.begin() + 9, args.begin() + 11);  // no --cameras
            args.insert(args.end(), {"--align", "silhouette"});
        }
        args.insert(args.end(), {"--truth", cap + "/truth", "--no-figures"});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file(mode ? "sil" : "cams"));
        psnr.push_back(rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number());
        if (mode)
            for (const Json& v : rep.find("alignment")->find("views")->items()) CHECK(v.find("iou")->as_number() > 0.99);
    }
    // The procedural head is nearly an ellipsoid: its silhouette matches to IoU > 0.99 but leaves the front
    // camera's pitch (against the target height) loosely determined, so the bake is only roughly right here;
    // the LPS bust, whose shoulders and profile pin the pose, is held to 38 dB in the next test.
    INFO("PSNR with true cameras " << psnr[0] << " dB, with silhouette-fitted cameras " << psnr[1] << " dB");
    CHECK(psnr[1] > 15.0);
}

// Not compiled under AddressSanitizer (the LPS silhouette search takes minutes there): the release legs run
// it, and the sanitizer leg has no such test instead of one that passes on a skip.
#if !defined(__SANITIZE_ADDRESS__)
TEST_CASE("texture --align silhouette --search-fov on lps_flat reaches 38 dB", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    const std::string d = *data;
    test::TempDir out;
    auto r = run_cli({"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
                      d + "/captures/lps_flat/photos/left.png", "--front", d + "/captures/lps_flat/photos/front.png",
                      "--right", d + "/captures/lps_flat/photos/right.png", "--align", "silhouette", "--search-fov",
                      "--fovy", "36", "--truth", d + "/captures/lps_lit/truth", "--no-figures", "--turntable", "0",
                      "-o", out.file("lps")}, 900);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    Json rep = report_of(out.file("lps"));
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR over yaw -30..30 with silhouette-fitted cameras: " << psnr << " dB");
    CHECK(psnr >= 38.0);
    // Started from a wrong field of view (36°), the search finds the capture's 30°.
    for (const Json& v : rep.find("alignment")->find("views")->items()) {
        CHECK(v.find("iou")->as_number() > 0.995);
        CHECK(std::fabs(v.find("fovy_deg")->as_number() - 30.0) < 0.5);
    }
}
#endif

TEST_CASE("texture through synth on the LPS head (lps_flat scale): within 1.5 dB of the upper bound", "[texture]") {
    auto data = test::shared_data_or_skip("LPS mesh and texture");
    if (!data) return;
    const std::string d = *data, mesh = d + "/meshes/lee_perry_smith/LeePerrySmith.obj",
                      tex = d + "/meshes/lee_perry_smith/Map-COL.jpg";
    test::TempDir out;
    auto s = run_cli({"--quiet", "synth", "--mesh", mesh, "--texture", tex, "-o", out.file("cap")}, 600);
    INFO(s.err);
    REQUIRE(s.exit_code == 0);
    const std::string cap = out.file("cap");
    auto r = run_cli({"--quiet", "texture", "--mesh", mesh, "--left", cap + "/left.png", "--front", cap + "/front.png",
                      "--right", cap + "/right.png", "--cameras", cap + "/cameras.json", "--truth", cap + "/truth",
                      "--truth-texture", tex, "--no-figures", "--turntable", "0", "-o", out.file("res")}, 600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    Json rep = report_of(out.file("res"));
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    const double bound = rep.find("truth")->find("upper_bound_pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR " << psnr << " dB, upper bound " << bound << " dB");
    CHECK(bound - psnr <= 1.5);
    CHECK(rep.find("coverage")->find("green_texels")->as_number() == 0);
}

// Eye and mouth regions of the LPS head (report only; the labelling never sees them), defined once.
// On the surface, as rectangles in the mesh's own texture coordinates (u0, v0, u1, v1): in LPS's texture
// Map-COL.jpg (viewed at 512², `facetex pyr down`, row 0 = top = v 1) the lips cover pixels x 227..285,
// y 230..248, the subject's right eye with its brow x 190..245, y 122..168 and the left one x 267..320,
// y 122..168; each rectangle below is that box grown by about 3 px, u = x/512, v = 1 − y/512. The glabella
// between the brows (x 246..266) is neither.
// Also, as first tried, boxes in mesh coordinates (x0, y0, z0, x1, y1, z1): the LPS vertices that the exact
// front camera of captures/lps_flat projects into the lips' and eyes' pixel boxes of front.png (x 450..578,
// y 500..550; x 410..500 and 512..610, y 562..665), keeping those within 1 unit of the frontmost, grown by
// 0.1. They are reported but not asserted: this scan's texture lands on the curved nose and cheeks, so the
// boxes must be deep and also enclose surface that shows neither eyes nor mouth, and the padded eye boxes
// meet across the glabella, where any left|right seam must pass.
const char* const kLpsSeamRegions =
    "mouth=0.4375,0.5098,0.5625,0.5566;"
    "eye_r=0.3652,0.666,0.4844,0.7676;"
    "eye_l=0.5156,0.666,0.6309,0.7676;"
    "mouth_box=-0.739,-0.493,1.235,0.766,0.219,2.376;"
    "eye_r_box=-0.813,-1.103,0.895,-0.044,-0.41,2.07;"
    "eye_l_box=-0.065,-1.122,0.88,0.639,-0.413,2.048";

TEST_CASE("best-view on lps_flat: the MRF seam avoids eyes and mouth - majority smoothing crosses them", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    const std::string d = *data;
    test::TempDir out;
    struct Run {
        double length = 0, in_regions = 0, in_boxes = 0, psnr = 0;
        std::vector<double> triangles;
    };
    auto run = [&](const std::string& rule) {
        auto r = run_cli({"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
                          d + "/captures/lps_flat/photos/left.png", "--front", d + "/captures/lps_flat/photos/front.png",
                          "--right", d + "/captures/lps_flat/photos/right.png", "--cameras",
                          d + "/captures/lps_flat/photos/cameras.json", "--truth", d + "/captures/lps_lit/truth",
                          "--assign", "best-view", "--seam", rule, "--seam-regions", kLpsSeamRegions, "--no-figures",
                          "--turntable", "0", "-o", out.file(rule)}, 600);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file(rule));
        const Json* ms = rep.find("seams")->find("mesh_seam");
        REQUIRE(ms);
        CHECK(ms->find("rule")->as_string() == rule);
        Run res;
        res.length = ms->find("length")->as_number();
        const Json* regs = ms->find("length_in_regions");
        REQUIRE(regs->size() == 6);
        for (std::size_t i = 0; i < 6; ++i) (i < 3 ? res.in_regions : res.in_boxes) += (*regs)[i].find("length")->as_number();
        res.psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
        for (std::size_t v = 0; v < 3; ++v) res.triangles.push_back((*rep.find("views"))[v].find("triangles")->as_number());
        return res;
    };
    const Run maj = run("majority"), mrf = run("mrf");
    INFO("majority: seam " << maj.length << ", in eyes/mouth " << maj.in_regions << " (3D boxes " << maj.in_boxes
                           << "), PSNR " << maj.psnr);
    INFO("mrf:      seam " << mrf.length << ", in eyes/mouth " << mrf.in_regions << " (3D boxes " << mrf.in_boxes
                           << "), PSNR " << mrf.psnr);
    // Measured (2026-12-13, mesh units): majority seam 70.04, 2.362 in eyes/mouth, 43.258 dB; mrf 31.23, 0.055
    // (a corner of the lips' rectangle), 43.197 dB.
    CHECK(maj.in_regions > 1.0);
    CHECK(mrf.in_regions < 0.1);
    CHECK(mrf.length < 0.6 * maj.length);
    CHECK(mrf.psnr > maj.psnr - 0.1);
    CHECK(mrf.psnr >= 43.0);
    for (std::size_t v = 0; v < 3; ++v) CHECK(mrf.triangles[v] > 1000);
}

TEST_CASE("texture --assign best-view: MRF seams - same bytes for --threads 1 and 2 - seam in report", "[texture]") {
    const std::string cap = capture().path();
    test::TempDir out;
    for (const char* t : {"1", "2"}) {
        auto args = texture_args(cap, out.file(std::string("t") + t));
        args.insert(args.end(), {"--assign", "best-view", "--no-figures", "--seam-regions", "all=-9,-9,-9,9,9,9;all_uv=-1,-1,2,2;none_uv=2,2,3,3"});
        args.insert(args.begin(), {"--quiet", "--threads", t});
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    CHECK(test::read_text(out.file("t1") + "/texture.png") == test::read_text(out.file("t2") + "/texture.png"));
    Json rep = report_of(out.file("t1"));
    const Json* ms = rep.find("seams")->find("mesh_seam");
    REQUIRE(ms);
    CHECK(ms->find("rule")->as_string() == "mrf");
    CHECK(ms->find("edges")->as_number() > 0);
    CHECK(ms->find("mrf_energy_final")->as_number() <= ms->find("mrf_energy_initial")->as_number());
    // A box around the whole head, and a texture rectangle around the whole atlas, hold the whole seam.
    const Json& regs = *ms->find("length_in_regions");
    REQUIRE(regs.size() == 3);
    CHECK(regs[0].find("length")->as_number() == Approx(ms->find("length")->as_number()));
    CHECK(regs[1].find("length")->as_number() == Approx(ms->find("length")->as_number()));
    CHECK(regs[2].find("length")->as_number() == 0.0);
    double tris = 0;
    for (std::size_t v = 0; v < 3; ++v) tris += (*rep.find("views"))[v].find("triangles")->as_number();
    CHECK(tris > 0);
}
