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


std::vector<std::string> texture_args(const std::string& cap, const std::string& out) {
    return {"texture",     "--mesh",   cap + "/mesh.obj", "--left",  cap + "/left.png", "--front",
            cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
            "--texture-size", "512", "--turntable", "2", "--render-size", "96", "-o", out};
}

using test::report_of;


}  // namespace

TEST_CASE("synth --procedural then texture: outputs - gains - coverage - no green", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    for (const char* f : {"left.png", "front.png", "right.png", "cameras.json", "mesh.obj", "texture.png",
                          "matte/left.png", "truth/truth_cameras.json", "truth/truth_0.png", "truth/truth_mask_0.png"})
        CHECK(test::file_exists(cap + "/" + f));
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
        CHECK(test::file_exists(out.file("res") + "/" + f));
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

TEST_CASE("texture: --threads 1 and 3 write the same bytes in every file - figures included - golden hashes",
          "[texture]") {
    const std::string cap = test::procedural_capture(256);
    test::TempDir out;
    for (const char* t : {"1", "3"}) {
        auto args = texture_args(cap, out.file(std::string("t") + t));
        args.insert(args.begin(), {"--quiet", "--threads", t});
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    // The renders, figures and PNG encodes run as parallel tasks: every file the same bytes (PNG files
    // included, so their decoded pixels too), report.json but for its timings and peak memory.
    std::vector<std::string> files;
    for (const std::string& sub : {std::string(), std::string("renders/"), std::string("figures/")})
        for (const std::string& n : test::list_dir(out.file("t1/" + sub)))
            if (n != "renders" && n != "figures" && n != "report.json") files.push_back(sub + n);
    CHECK(test::list_dir(out.file("t1/renders")).size() == 3 + 2);  // the views, --turntable 2
    CHECK(test::list_dir(out.file("t1/figures")).size() == 20);     // 4.1 (keyed: 3 per view), 5.1-5.4, maps, sheet
    CHECK(test::list_dir(out.file("t1/figures")) == test::list_dir(out.file("t3/figures")));
    CHECK(test::list_dir(out.file("t1/renders")) == test::list_dir(out.file("t3/renders")));
    for (const std::string& f : files) {
        INFO(f);
        CHECK(test::read_text(out.file("t1/" + f)) == test::read_text(out.file("t3/" + f)));
    }
    Json rep1 = report_of(out.file("t1")), rep3 = report_of(out.file("t3"));
    for (Json* r : {&rep1, &rep3}) {
        r->set("timings", Json::null());
        r->set("peak_rss_bytes", Json::null());
    }
    CHECK(rep1.dump() == rep3.dump());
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

TEST_CASE("texture: --figures sheet writes only the sheet - none and --no-figures none - bad words", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    test::TempDir out;
    auto run = [&](const std::string& name, const std::vector<std::string>& extra) {
        auto args = texture_args(cap, out.file(name));
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.begin(), {"--quiet", "--threads", "2"});
        return run_cli(args);
    };
    auto r = run("sheet", {"--figures", "sheet"});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(test::list_dir(out.file("sheet/figures")) == std::vector<std::string>{"sheet.png"});
    Json rep = report_of(out.file("sheet"));
    CHECK(rep.find("figures")->dump(-1) == "[\"figures/sheet.png\"]");
    CHECK(rep.find("job")->find("figures")->as_string() == "sheet");
    r = run("all", {"--figures", "all"});
    REQUIRE(r.exit_code == 0);
    // The sheet of --figures sheet is the sheet of --figures all, byte for byte.
    CHECK(test::read_text(out.file("sheet/figures/sheet.png")) == test::read_text(out.file("all/figures/sheet.png")));
    CHECK(test::list_dir(out.file("all/figures")).size() == 20);
    for (const auto& [name, extra] : {std::pair<std::string, std::vector<std::string>>{"none", {"--figures", "none"}},
                                      {"nofig", {"--no-figures"}}}) {
        r = run(name, extra);
        REQUIRE(r.exit_code == 0);
        CHECK(test::list_dir(out.file(name + "/figures")).empty());
        Json rn = report_of(out.file(name));
        CHECK(rn.find("figures")->dump(-1) == "[]");
        CHECK(rn.find("job")->find("figures")->as_string() == "none");
    }
    r = run("bad", {"--figures", "some"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--figures: expected none, sheet or all, got 'some'") != std::string::npos);
    r = run("both", {"--no-figures", "--figures", "sheet"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--no-figures contradicts --figures sheet") != std::string::npos);
    CHECK_FALSE(test::file_exists(out.file("bad")));
    CHECK_FALSE(test::file_exists(out.file("both")));
}

TEST_CASE("texture: bad inputs are clear errors and leave nothing in OUTDIR", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    auto expect_error = [&](std::vector<std::string> args, const std::string& message) {
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find(message) != std::string::npos);
        CHECK_FALSE(test::file_exists(out));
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
    // 44.863 dB with the Catmull-Rom kernel and the kernel-reach rule for usable pixels (SPEC.md §6.5; 44.341
    // before that rule, 43.947 with --kernel bilinear before both). Issue 17's bar: 44.5.
    CHECK(psnr >= 44.5);
    const double want[3] = {0.85, 1.0, 1.15};
    for (std::size_t v = 0; v < 3; ++v)
        CHECK(std::fabs((*rep.find("views"))[v].find("estimated_exposure")->as_number() / want[v] - 1.0) < 0.01);
    CHECK(rep.find("coverage")->find("coverage")->as_number() >= 0.995);
    CHECK(rep.find("coverage")->find("green_texels")->as_number() == 0);
}

TEST_CASE("texture: texcoords in two UV tiles are packed side by side into one atlas - wrapped charts are not", "[texture]") {
    // ICT-FaceKit's head (and game heads) put the face in [0, 1]² and the back of the head in [1, 2] × [0, 1].
    // The atlas wraps texcoords into one unit square (SPEC.md §6.3), so unpacked the tiles would land on each
    // other. The procedural head with the triangles of its atlas' right half moved one tile to the right (each
    // corner its own texcoord) must bake exactly as the same layout packed by hand, (u, v) / 2.
    const std::string cap = test::procedural_capture(256);
    test::TempDir out;
    auto head = load_obj(cap + "/mesh.obj");
    REQUIRE(head);
    Mesh tiled = *head, packed = *head, shifted = *head;
    tiled.texcoords.clear(), packed.texcoords.clear(), shifted.texcoords.clear();
    for (Triangle& t : tiled.triangles) {
        double cu = 0.0;
        for (int k = 0; k < 3; ++k) cu += head->texcoords[t.t[k]].x / 3.0;
        const float tile = cu >= 0.5 ? 1.0f : 0.0f;
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 c = head->texcoords[t.t[k]];
            tiled.texcoords.push_back({c.x + tile, c.y, 0.0f});
            t.t[k] = static_cast<Index>(tiled.texcoords.size() - 1);
        }
    }
    packed.triangles = tiled.triangles;
    for (const glm::vec3& c : tiled.texcoords)
        packed.texcoords.push_back({static_cast<float>(double(c.x) / 2.0), static_cast<float>(double(c.y) / 2.0), 0.0f});
    shifted.triangles = tiled.triangles;  // every texcoord + 0.9 in u: some triangles straddle u = 1 (a wrapped chart)
    for (const glm::vec3& c : packed.texcoords) shifted.texcoords.push_back({c.x + 0.9f, c.y, 0.0f});
    int straddling = 0;
    for (const Triangle& t : shifted.triangles) {
        float lo = 9.0f, hi = -9.0f;
        for (int k = 0; k < 3; ++k) lo = std::min(lo, shifted.texcoords[t.t[k]].x), hi = std::max(hi, shifted.texcoords[t.t[k]].x);
        straddling += lo < 1.0f && hi > 1.0f;
    }
    REQUIRE(straddling > 0);
    REQUIRE(write_obj(out.file("tiled.obj"), tiled));
    REQUIRE(write_obj(out.file("packed.obj"), packed));
    REQUIRE(write_obj(out.file("shifted.obj"), shifted));
    auto run = [&](const std::string& mesh, const std::string& name) {
        auto args = texture_args(cap, out.file(name));
        args[2] = out.file(mesh);
        args.insert(args.end(), {"--figures", "none"});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        return report_of(out.file(name));
    };
    const Json rt = run("tiled.obj", "tiled"), rp = run("packed.obj", "packed"), rs = run("shifted.obj", "shifted");
    const Json* tiles = rt.find("parametrization")->find("uv_tiles");
    REQUIRE(tiles);
    CHECK(tiles->find("grid")->as_number() == 2);
    CHECK(tiles->find("tiles")->size() == 2);
    CHECK(rp.find("parametrization")->find("uv_tiles") == nullptr);
    CHECK(rs.find("parametrization")->find("uv_tiles") == nullptr);
    CHECK(test::read_text(out.file("tiled") + "/texture.png") == test::read_text(out.file("packed") + "/texture.png"));
    CHECK(rt.find("coverage")->find("coverage")->as_number() == rp.find("coverage")->find("coverage")->as_number());
    // model.obj carries the packed texcoords: it reads back as the hand-packed layout.
    auto model = load_obj(out.file("tiled") + "/model.obj");
    REQUIRE(model);
    REQUIRE(model->texcoords.size() == packed.texcoords.size());
    bool same = true;
    for (std::size_t i = 0; i < packed.texcoords.size(); ++i)
        same = same && model->texcoords[i].x == packed.texcoords[i].x && model->texcoords[i].y == packed.texcoords[i].y;
    CHECK(same);
}

TEST_CASE("texture --method thesis and --uv cylindrical run and report", "[texture]") {
    const std::string cap = test::procedural_capture(256);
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
        CHECK(test::file_exists(out.file("thesis") + "/figures/5.2_middle_planar_mesh.png"));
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
    const std::string cap = test::procedural_capture(256);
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

namespace {

// Pooled PSNR (yaw −30…30, against the capture's truth renders) of `facetex texture` on the procedural
// capture with the given photo and camera arguments (--left L --front F --right R, then --cameras C or
// --align ...); the report is left in `out`.
double procedural_bake_psnr(const std::string& cap, const std::string& out, const std::vector<std::string>& inputs) {
    std::vector<std::string> args = {"--quiet", "--threads", "2", "texture", "--mesh", cap + "/mesh.obj"};
    args.insert(args.end(), inputs.begin(), inputs.end());
    args.insert(args.end(), {"--texture-size", "512", "--turntable", "0", "--render-size", "96", "--truth",
                             cap + "/truth", "--no-figures", "-o", out});
    auto r = run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return report_of(out).find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
}

std::vector<std::string> photos(const std::string& cap, bool swapped = false) {
    return {"--left", cap + (swapped ? "/right.png" : "/left.png"), "--front", cap + "/front.png", "--right",
            cap + (swapped ? "/left.png" : "/right.png")};
}

// The capture's true cameras with camera `view` turned by `deg` of yaw about its target (eye on the same
// circle, same up, lens and clip planes), written as a camera file.
std::string cameras_with_yaw_error(const std::string& cap, std::size_t view, double deg, const std::string& path) {
    auto cams = load_cameras(cap + "/cameras.json");
    REQUIRE(cams.ok());
    REQUIRE(view < cams->size());
    std::string doc = "{\"views\": [";
    for (std::size_t v = 0; v < cams->size(); ++v) {
        Camera c = (*cams)[v];
        REQUIRE(c.has_pose);
        if (v == view) {
            const double a = deg * 3.14159265358979323846 / 180.0;
            const glm::dvec3 d = c.eye - c.target;
            const glm::dvec3 eye(c.target.x + d.x * std::cos(a) + d.z * std::sin(a), c.eye.y,
                                 c.target.z - d.x * std::sin(a) + d.z * std::cos(a));
            const std::string name = c.name;
            c = make_camera(eye, c.target, c.up, c.fovy_deg, c.near, c.far, c.width, c.height);
            c.name = name;
        }
        doc += (v ? ", " : "") + camera_to_json(c);
    }
    test::write_text(path, doc + "]}\n");
    return path;
}

// The bar for cameras found without any given, relative to the independent truth: the bake within 1 dB of
// the bake with the true cameras, and at least 26 dB. On the procedural capture a yaw error of 0.5° on any
// one camera costs at most 0.53 dB, 1° 0.7–1.6 dB, 2° 1.6–3.0 dB; photos of the left and right swapped 9.3 dB.
bool near_true_cameras(double psnr, double psnr_true) { return psnr >= psnr_true - 1.0 && psnr >= 26.0; }

// The bake with the true cameras and the one with --align silhouette, each made once per test process.
const std::string& bake_dir(bool silhouette) {
    static test::TempDir dir;
    static bool made[2] = {false, false};
    const std::string cap = test::procedural_capture(256);
    if (!made[silhouette]) {
        auto a = photos(cap);
        if (silhouette) a.insert(a.end(), {"--align", "silhouette"});
        else a.insert(a.end(), {"--cameras", cap + "/cameras.json"});
        procedural_bake_psnr(cap, dir.file(silhouette ? "sil" : "true"), a);
        made[silhouette] = true;
    }
    static const std::string paths[2] = {dir.file("true"), dir.file("sil")};
    return paths[silhouette];
}
double bake_psnr(bool silhouette) {
    return report_of(bake_dir(silhouette)).find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
}

}  // namespace

// The bar itself must fail on broken inputs and pass on the true ones: swapped photos, and a 2° yaw error on
// each camera in turn, fail it; a 0.5° error passes it.
TEST_CASE("texture camera bar: within 1 dB of the true cameras - swapped photos and a 2 degree yaw error fail it",
          "[texture]") {
    const std::string cap = test::procedural_capture(256);
    test::TempDir out;
    const double p_true = bake_psnr(false);
    INFO("true cameras: " << p_true << " dB");
    CHECK(p_true >= 28.0);
    CHECK(near_true_cameras(p_true, p_true));
    auto a = photos(cap, true);
    a.insert(a.end(), {"--cameras", cap + "/cameras.json"});
    const double p_swap = procedural_bake_psnr(cap, out.file("swap"), a);
    INFO("left and right photos swapped: " << p_swap << " dB");
    CHECK_FALSE(near_true_cameras(p_swap, p_true));
    // 2° on each camera in turn fails; 0.5° on the front camera (the most sensitive) passes.
    const std::pair<std::size_t, double> errors[] = {{0, 2.0}, {1, 2.0}, {2, 2.0}, {1, 0.5}};
    for (const auto& [v, deg] : errors) {
        const std::string name = "yaw" + std::to_string(v) + "_" + std::to_string(int(deg * 10));
        auto b = photos(cap);
        b.insert(b.end(), {"--cameras", cameras_with_yaw_error(cap, v, deg, out.file(name + ".json"))});
        const double p = procedural_bake_psnr(cap, out.file(name), b);
        INFO("camera " << v << " yaw error " << deg << " deg: " << p << " dB");
        CHECK(near_true_cameras(p, p_true) == (deg < 1.0));
    }
}

// The silhouette fit held to the same bar, and its cameras to the true ones. On the procedural head the fit
// finds the left and right cameras (yaw within 0.94°, pitch within 1.6°) but not the front one: it ends at
// pitch 13.2° (true 0°) with IoU 0.9938, where the true pose has IoU 0.9961 — the search stops short of the
// truth, and the bake is 19.1 dB against 29.8 dB. This case states the requirement and is expected to fail
// ([!shouldfail]) until the search finds the front camera; then CTest reports it failing and the tag goes.
TEST_CASE("texture --align silhouette: within 1 dB of the true cameras without any given (known defect - the front pitch)",
          "[texture][!shouldfail]") {
    const double p_true = bake_psnr(false), p_fit = bake_psnr(true);
    INFO("PSNR with true cameras " << p_true << " dB, with silhouette-fitted cameras " << p_fit << " dB");
    CHECK(near_true_cameras(p_fit, p_true));
    const Json rep = report_of(bake_dir(true));  // keeps the report alive for `views`
    const Json* views = rep.find("alignment")->find("views");
    REQUIRE(views->size() == 3);
    CHECK(std::fabs((*views)[1].find("pitch_deg")->as_number()) <= 2.0);
}

// What the fit does find, against the true cameras (yaw −45 / 0 / 45, pitch 0, distance r / sin 15°):
// every silhouette to IoU > 0.99, every yaw within 1.5° (a 2° error fails), the left and right pitch within
// 2° and every distance within 1% (measured: yaw 0.94 / 0.72 / 0.48° off, side pitch 0.28 / 1.56°,
// distance +0.39 / −0.15 / +0.30%).
TEST_CASE("texture --align silhouette: yaw - distance and the side views' pitch match the true cameras", "[texture]") {
    auto cams = load_cameras(test::procedural_capture(256) + "/cameras.json");
    REQUIRE(cams.ok());
    const Json rep = report_of(bake_dir(true));  // keeps the report alive for `views`
    const Json* views = rep.find("alignment")->find("views");
    REQUIRE(views->size() == 3);
    const double want_yaw[3] = {-45.0, 0.0, 45.0};
    for (std::size_t v = 0; v < 3; ++v) {
        const Json& f = (*views)[v];
        const glm::dvec3 d = (*cams)[v].eye - (*cams)[v].target;
        const double dist = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        INFO(f.find("view")->as_string() << ": yaw " << f.find("yaw_deg")->as_number() << " pitch "
                                         << f.find("pitch_deg")->as_number() << " distance "
                                         << f.find("distance")->as_number() << " (true " << dist << ")");
        CHECK(f.find("iou")->as_number() > 0.99);
        CHECK(std::fabs(f.find("yaw_deg")->as_number() - want_yaw[v]) <= 1.5);
        CHECK(std::fabs(f.find("distance")->as_number() / dist - 1.0) <= 0.01);
        if (v != 1) CHECK(std::fabs(f.find("pitch_deg")->as_number()) <= 2.0);
    }
}

// Not compiled under AddressSanitizer (the LPS silhouette search takes minutes there): the release legs run
// it, and the sanitizer leg has no such test instead of one that passes on a skip.
#if !defined(__SANITIZE_ADDRESS__)
namespace {
// facetex texture --align silhouette on the lps_flat photos (no camera given) with `extra`, against
// lps_lit/truth; the report (the test fails when the job does).
Json lps_silhouette_report(const std::string& d, const std::string& out, const std::vector<std::string>& extra) {
    std::vector<std::string> a = {"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj",
                                  "--left", d + "/captures/lps_flat/photos/left.png", "--front",
                                  d + "/captures/lps_flat/photos/front.png", "--right",
                                  d + "/captures/lps_flat/photos/right.png", "--align", "silhouette", "--truth",
                                  d + "/captures/lps_lit/truth", "--no-figures", "--turntable", "0", "-o", out};
    a.insert(a.end(), extra.begin(), extra.end());
    auto r = run_cli(a, 900);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return report_of(out);
}
}  // namespace

TEST_CASE("texture --align silhouette on lps_flat reaches 43.5 dB", "[texture]") {
    // Issue 17's bar for silhouette-fitted cameras (no camera given). 43.688 dB measured (2026-12-21; 43.25
    // before the kernel-reach rule of SPEC.md §6.5).
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const Json rep = lps_silhouette_report(*data, out.file("lps"), {});
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR over yaw -30..30 with silhouette-fitted cameras: " << psnr << " dB");
    CHECK(psnr >= 43.5);
}

TEST_CASE("texture --align silhouette --search-fov on lps_flat reaches 38 dB", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    Json rep = lps_silhouette_report(*data, out.file("lps"), {"--search-fov", "--fovy", "36"});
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

// Held to the independent truth, the truth renders of the true texture: at least 42 dB (44.5 measured), and
// within 3 dB of the upper bound (ideal photos baked the same way; 1.3 dB measured). Both limits sit between
// the real capture and the broken ones that the test also bakes: the left and right photos swapped (28.4 dB,
// 17.4 dB below the bound) and a 2° yaw error on the right camera (39.9 dB, 5.9 dB below its bound).
TEST_CASE("texture through synth on the LPS head (lps_flat scale): 42 dB - within 3 dB of the upper bound - broken inputs fail",
          "[texture]") {
    auto data = test::shared_data_or_skip("LPS mesh and texture");
    if (!data) return;
    const std::string d = *data, mesh = d + "/meshes/lee_perry_smith/LeePerrySmith.obj",
                      tex = d + "/meshes/lee_perry_smith/Map-COL.jpg";
    test::TempDir out;
    auto s = run_cli({"--quiet", "synth", "--mesh", mesh, "--texture", tex, "-o", out.file("cap")}, 600);
    INFO(s.err);
    REQUIRE(s.exit_code == 0);
    const std::string cap = out.file("cap");
    struct Bake {
        double psnr, bound;
        bool pass;
    };
    auto bake = [&](const std::string& name, bool swapped, const std::string& cameras) {
        std::vector<std::string> a = {"--quiet", "texture", "--mesh", mesh};
        for (const std::string& x : photos(cap, swapped)) a.push_back(x);
        a.insert(a.end(), {"--cameras", cameras, "--truth", cap + "/truth", "--truth-texture", tex, "--no-figures",
                           "--turntable", "0", "-o", out.file(name)});
        auto r = run_cli(a, 600);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        Json rep = report_of(out.file(name));
        const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
        const double bound = rep.find("truth")->find("upper_bound_pooled_psnr_db_yaw_pm30")->as_number();
        CHECK(rep.find("coverage")->find("green_texels")->as_number() == 0);
        return Bake{psnr, bound, psnr >= 42.0 && bound - psnr <= 3.0};
    };
    const Bake real = bake("res", false, cap + "/cameras.json");
    INFO("pooled PSNR " << real.psnr << " dB, upper bound " << real.bound << " dB");
    CHECK(real.psnr >= 42.0);
    CHECK(real.bound - real.psnr <= 3.0);
    const Bake swapped = bake("swapped", true, cap + "/cameras.json");
    INFO("photos swapped: " << swapped.psnr << " dB, upper bound " << swapped.bound << " dB");
    CHECK_FALSE(swapped.pass);
    const Bake yaw = bake("yaw2", false, cameras_with_yaw_error(cap, 2, 2.0, out.file("yaw2.json")));
    INFO("right camera 2 deg off: " << yaw.psnr << " dB, upper bound " << yaw.bound << " dB");
    CHECK_FALSE(yaw.pass);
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
// meet across the glabella, where any left|right seam must pass. Those pixel boxes were read off the photos
// of before 2026-12-20, whose texture was upside down: on the corrected capture the boxes lie on the chin and
// neck, not on the lips and eyes (only the texture rectangles above are asserted).
const char* const kLpsSeamRegions =
    "mouth=0.4375,0.5098,0.5625,0.5566;"
    "eye_r=0.3652,0.666,0.4844,0.7676;"
    "eye_l=0.5156,0.666,0.6309,0.7676;"
    "mouth_box=-0.739,-0.493,1.235,0.766,0.219,2.376;"
    "eye_r_box=-0.813,-1.103,0.895,-0.044,-0.41,2.07;"
    "eye_l_box=-0.065,-1.122,0.88,0.639,-0.413,2.048";

TEST_CASE("best-view on lps_flat: the MRF seam avoids eyes and mouth where majority smoothing crosses them", "[texture]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    const std::string d = *data;
    test::TempDir out;
    struct Run {
        double length = 0, in_regions = 0, in_boxes = 0, psnr = 0;
        std::vector<double> triangles;
    };
    const std::string map = test::source_path("reference/landmarks/lee_perry_smith.ibug68.json");
    auto run = [&](const std::string& rule) {
        std::vector<std::string> args = {
            "--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
            d + "/captures/lps_flat/photos/left.png", "--front", d + "/captures/lps_flat/photos/front.png", "--right",
            d + "/captures/lps_flat/photos/right.png", "--cameras", d + "/captures/lps_flat/photos/cameras.json",
            "--truth", d + "/captures/lps_lit/truth", "--assign", "best-view", "--seam", rule, "--seam-regions",
            kLpsSeamRegions, "--no-figures", "--turntable", "0", "-o", out.file(rule)};
        // The face core is the MRF's (majority smoothing has no face term and refuses a map).
        if (rule == "mrf") args.insert(args.end(), {"--mesh-landmarks", map});
        auto r = run_cli(args, 600);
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
        if (rule == "mrf") {
            CHECK(ms->find("unseen_view_triangles")->as_number() > 0);
            // The face core (SPEC.md §3.6) goes to the front photo, all of it.
            const Json* fc = ms->find("face_core");
            REQUIRE(fc);
            CHECK(fc->find("view")->as_number() == 1);
            CHECK(fc->find("owned")->as_number() == fc->find("triangles")->as_number());
        }
        for (std::size_t v = 0; v < 3; ++v) res.triangles.push_back((*rep.find("views"))[v].find("triangles")->as_number());
        return res;
    };
    const Run maj = run("majority"), mrf = run("mrf");
    INFO("majority: seam " << maj.length << ", in eyes/mouth " << maj.in_regions << " (3D boxes " << maj.in_boxes
                           << "), PSNR " << maj.psnr);
    INFO("mrf:      seam " << mrf.length << ", in eyes/mouth " << mrf.in_regions << " (3D boxes " << mrf.in_boxes
                           << "), PSNR " << mrf.psnr);
    // Measured on the corrected capture (2026-12-20, mesh units): majority seam 70.05, 9.379 in eyes/mouth,
    // 43.533 dB. mrf without the face core 27.06, 0.240 (the left|right seam between the brows touched the
    // eye rectangles' inner edges), 43.596 dB; with the core of the reference/landmarks map 32.78, 0.000,
    // 43.488 dB (the front photo takes brows, eyes, nose and lips; the seams run on the temples and cheeks).
    // Before the unseen-view rule (SPEC.md §6.7, mrf_unseen_factor 0) mrf gave 2.558 here, nearly all of it
    // forced seams inside the eye and lip slits. (On the flipped file of before 2026-12-20 these rectangles
    // lay on the chin and neck, which is why 0.055 was measured then.)
    CHECK(maj.in_regions > 1.0);
    CHECK(mrf.in_regions < 0.1);
    // With one blend level there are no hole-filled layers, so no view takes a triangle it does not see (the
    // default run above takes some: checked in run()).
    auto r1 = run_cli({"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
                       d + "/captures/lps_flat/photos/left.png", "--front", d + "/captures/lps_flat/photos/front.png",
                       "--right", d + "/captures/lps_flat/photos/right.png", "--cameras",
                       d + "/captures/lps_flat/photos/cameras.json", "--assign", "best-view", "--blend-levels", "1",
                       "--no-figures", "--turntable", "0", "-o", out.file("one_level")}, 600);
    INFO(r1.err);
    REQUIRE(r1.exit_code == 0);
    CHECK(report_of(out.file("one_level")).find("seams")->find("mesh_seam")->find("unseen_view_triangles")->as_number() == 0);
    CHECK(mrf.length < 0.6 * maj.length);
    // Keeping seams out of eyes and mouth costs the MRF some PSNR against majority smoothing: its triangles taken
    // from a view that sees none of them (the unseen-view rule) are that view's hole-filled layer. Measured
    // (2026-12-21, after the kernel-reach rule of SPEC.md §6.5, which made more rim triangles unseen): majority
    // 43.987 dB, mrf 43.663 (354 unseen-view triangles), mrf with --seam-unseen-factor 0 43.983 but 2.39 of seam
    // inside eyes and mouth; before the rule 43.600 / 43.508 / 43.703.
    CHECK(mrf.psnr > maj.psnr - 0.4);
    CHECK(mrf.psnr >= 43.5);
    for (std::size_t v = 0; v < 3; ++v) CHECK(mrf.triangles[v] > 1000);
}

TEST_CASE("texture --mesh-landmarks: the front photo owns the face core - a bad map fails before anything is written", "[texture]") {
    const std::string cap = test::procedural_capture(256);
    const std::string map = test::source_path("reference/landmarks/procedural_head.ibug68.json");
    test::TempDir out;
    // Eye and mouth rectangles drawn on the procedural head's texture (facetex head).
    const std::string regions = "mouth=0.44,0.32,0.56,0.37;eye_r=0.40,0.49,0.495,0.60;eye_l=0.505,0.49,0.60,0.60";
    auto run = [&](const std::string& name, bool with_map) {
        auto args = texture_args(cap, out.file(name));
        args.insert(args.end(), {"--assign", "best-view", "--no-figures", "--seam-regions", regions});
        if (with_map) args.insert(args.end(), {"--mesh-landmarks", map});
        args.insert(args.begin(), "--quiet");
        auto r = run_cli(args);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        return report_of(out.file(name));
    };
    auto in_regions = [](const Json& rep) {
        double s = 0;
        for (const Json& g : rep.find("seams")->find("mesh_seam")->find("length_in_regions")->items()) s += g.find("length")->as_number();
        return s;
    };
    const Json plain = run("plain", false), core = run("core", true);
    CHECK_FALSE(plain.find("seams")->find("mesh_seam")->find("face_core"));
    const Json* fc = core.find("seams")->find("mesh_seam")->find("face_core");
    REQUIRE(fc);
    CHECK(fc->find("view")->as_number() == 1);
    CHECK(fc->find("triangles")->as_number() > 500);
    CHECK(fc->find("owned")->as_number() == fc->find("triangles")->as_number());
    INFO("in eyes/mouth: plain " << in_regions(plain) << ", core " << in_regions(core));
    CHECK(in_regions(plain) > 0.3);  // 0.454 measured (2026-12-20)
    CHECK(in_regions(core) == 0.0);
    CHECK(core.find("job")->find("mesh_landmarks")->as_string() == map);
    // Bad maps: exit 1 naming the file; OUTDIR not created.
    test::write_text(out.file("bad.json"), "{\"scheme\": \"ibug68\",\n \"points\": {\"ibug_1\": {\"vertex\": 99999}}}\n");
    test::write_text(out.file("few.json"), "{\"scheme\": \"ibug68\", \"points\": {\"ibug_1\": {\"vertex\": 3}}}\n");
    test::write_text(out.file("syntax.json"), "{\"scheme\": \"ibug68\", \"points\": {\"ibug_1\": {\"vertex\": 3,}}}\n");
    const std::pair<const char*, const char*> bad[] = {
        {"bad.json", "bad.json: error: landmark map: point 'ibug_1': vertex 99999 out of range (the mesh has 8066 vertices)"},
        {"few.json", "few.json: error: face core: the map has no ibug_18 (the face core needs ibug_18 ... ibug_68: brows, nose, eyes, mouth)"},
        {"syntax.json", "syntax.json:1:56: error: expected a string key"}};
    // A map with a rule that has no face term is refused, not ignored.
    for (const std::vector<std::string>& extra : {std::vector<std::string>{"--assign", "weighted"},
                                                  std::vector<std::string>{"--assign", "best-view", "--seam", "majority"}}) {
        auto args = texture_args(cap, out.file("o_rule"));
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.end(), {"--no-figures", "--mesh-landmarks", map});
        auto r = run_cli(args);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find("error: --mesh-landmarks is used by --assign best-view with --seam mrf (pinhole cameras), for the "
                         "face core, and by --align landmarks, for named pins, only") != std::string::npos);
        CHECK_FALSE(test::file_exists(out.file("o_rule")));
    }
    for (const auto& [file, msg] : bad) {
        auto args = texture_args(cap, out.file(std::string("o_") + file));
        args.insert(args.end(), {"--assign", "best-view", "--no-figures", "--mesh-landmarks", out.file(file)});
        auto r = run_cli(args);
        INFO(r.err);
        CHECK(r.exit_code == 1);
        CHECK(r.err.find(msg) != std::string::npos);
        CHECK_FALSE(test::file_exists(out.file(std::string("o_") + file)));
    }
}

TEST_CASE("texture --assign best-view: MRF seams - same bytes for --threads 1 and 2 - seam in report", "[texture]") {
    const std::string cap = test::procedural_capture(256);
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
