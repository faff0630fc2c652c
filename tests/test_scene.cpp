// Scene files (SPEC.md §7.6), the draw loop, `facetex render --scene`, `facetex verify` (§7.7), `facetex scenes
// export`, and the verdict's power (issue 18 item 6): a render with a typical port mistake fails verify while
// a correct render made another way (model matrix folded into the view, as a GPU's vertex shader does) passes.
#include <catch2/catch.hpp>

#include "test_support.hpp"

#include "scene.hpp"
#include "suite.hpp"
#include "verify.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/shapes.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace facetex;

namespace {

std::string scene_error(const std::string& text) {
    auto j = parse_json(text, "s.json");
    REQUIRE(j);
    auto s = scene::parse_scene(*j, "s.json");
    REQUIRE(!s);
    return s.error().to_string();
}

// A small asymmetric fixture: a quad whose texcoords run over [-1.25, 2.75] × [-0.6, 1.9] (every wrap mode
// matters), a 13×11 noise texture, a sphere, and a scene file with a model matrix (rotation + translation).
struct Fixture {
    test::TempDir dir;
    std::string scene;
    Fixture() {
        Mesh q = make_quad({-1.0f, -1.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f});
        q.texcoords = {{-1.25f, -0.6f, 0.0f}, {2.75f, -0.6f, 0.0f}, {2.75f, 1.9f, 0.0f}, {-1.25f, 1.9f, 0.0f}};
        REQUIRE(write_obj(dir.file("tile.obj"), q));
        REQUIRE(write_obj(dir.file("ball.obj"), make_uv_sphere(24, 16, 0.45f)));
        Image t(13, 11, 4);
        std::uint32_t s = 7;
        for (auto& b : t.data) b = static_cast<std::uint8_t>((s = s * 1664525u + 1013904223u) >> 24);
        for (std::size_t i = 3; i < t.data.size(); i += 4) t.data[i] = 255;
        REQUIRE(save_png(dir.file("noise.png"), t.view()));
        REQUIRE(save_png(dir.file("grad.png"), make_gradient_texture(37, 29).view()));
        scene = dir.file("s.json");
        test::write_text(scene, R"({
  "draws": [
    {"mesh": "tile.obj", "texture": "noise.png",
     "model": [0.9, 0.25, 0, 0, -0.25, 0.9, 0, 0, 0, 0, 1, 0, 0.15, -0.1, 0, 1]},
    {"mesh": "ball.obj", "texture": "grad.png",
     "model": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.35, 0.3, 0.2, 1]}
  ],
  "orbit": {"yaw": -13, "pitch": 7, "dist": 3.5, "fov": 40},
  "size": [71, 53]
})");
    }
};

// The port mistakes of issue 18 item 6, injected into a render made the way a GPU does it: each draw's
// untransformed mesh with view·model as the view (the vertex shader's proj·view·model), not the oracle's
// pre-transformed positions.
struct Mistake {
    bool v_flip = false, half_pixel = false, clamp = false, transposed = false;
    bool lod_bias_plus_1 = false, no_srgb_decode = false, reverse_draws = false;
    float shift_x = 0.0f, shift_y = 0.0f;  // every vertex moved by this many pixels (not a mistake below 2^-5)
};

Image native_like(const scene::LoadedScene& ls, const Mistake& m) {
    Framebuffer fb(ls.camera.width, ls.camera.height, ls.spec.background);
    for (std::size_t n = 0; n < ls.parts.size(); ++n) {
        const std::size_t k = m.reverse_draws ? ls.parts.size() - 1 - n : n;
        const scene::DrawSpec& d = ls.spec.draws[ls.parts[k].draw];
        auto mesh = load_obj(d.mesh);
        REQUIRE(mesh);
        RenderParams rp = ls.part_params(k, 1);
        const glm::mat4 model = m.transposed ? glm::transpose(d.model) : d.model;
        rp.view = mat_mul(rp.view, model);
        if (m.v_flip)
            for (auto& t : mesh->texcoords) t.y = 1.0f - t.y;
        if (m.half_pixel)  // every vertex half a pixel to the right: x_ndc += 1/W (·w in clip space)
            for (int c = 0; c < 4; ++c) rp.proj[c][0] += rp.proj[c][3] / float(ls.camera.width);
        if (m.shift_x != 0.0f || m.shift_y != 0.0f)  // x_ndc += 2·shift/W (·w in clip space)
            for (int c = 0; c < 4; ++c) {
                rp.proj[c][0] += rp.proj[c][3] * (2.0f * m.shift_x / float(ls.camera.width));
                rp.proj[c][1] += rp.proj[c][3] * (2.0f * m.shift_y / float(ls.camera.height));
            }
        if (m.clamp) rp.sampler.wrap = Wrap::clamp;
        if (m.lod_bias_plus_1) rp.sampler.lod_bias += 1.0f;
        if (m.no_srgb_decode) rp.srgb_texture = false;
        REQUIRE(render(*mesh, rp, fb));
    }
    return fb.color;
}

verify::Report verdict(const scene::LoadedScene& ls, const Image& port, int subpixel_bits = 8, int subtexel_bits = 8) {
    Framebuffer fb;
    scene::SceneAttributes attrs;
    attrs.log_primitives = subpixel_bits < 8;
    REQUIRE(scene::render_scene(ls, fb, 1, true, &attrs));
    const std::vector<verify::Shading> sh = verify::scene_shadings(ls, subtexel_bits);
    verify::Inputs in;
    in.oracle = &fb.color;
    in.port = &port;
    verify::set_scene_inputs(in, ls, attrs, sh);
    in.subpixel_bits = subpixel_bits;
    in.subtexel_bits = subtexel_bits;
    return verify::verify_native(in);
}

}  // namespace

TEST_CASE("scene file: the minimal scene is read as written with render's defaults", "[scene]") {
    // Issue 18's minimal scene, with "bilinear" until the trilinear word exists (see the next test).
    auto j = parse_json(R"({"mesh": "head.obj", "texture": "head.png", "orbit": {"yaw": 30, "pitch": 10, "dist": 3, "fov": 40},
                            "size": [640, 480], "filter": "bilinear"})");
    REQUIRE(j);
    auto s = scene::parse_scene(*j, "scenes/a.json");
    REQUIRE(s);
    REQUIRE(s->draws.size() == 1);
    CHECK(s->draws[0].mesh == "scenes/head.obj");
    CHECK(*s->draws[0].texture == "scenes/head.png");
    CHECK(!s->draws[0].has_model);
    CHECK(!s->camera);
    CHECK(s->orbit.yaw == 30.0);
    CHECK(s->orbit.pitch == 10.0);
    CHECK(s->orbit.dist == 3.0);
    CHECK(s->orbit.fov == 40.0);
    CHECK(*s->size == std::make_pair(640, 480));
    const RenderParams def;
    CHECK(s->params.sampler.filter == Filter::bilinear);
    CHECK(s->params.sampler.wrap == def.sampler.wrap);
    CHECK(s->params.cull == def.cull);
    CHECK(s->params.shade == def.shade);
    CHECK(s->params.depth_func == def.depth_func);
    CHECK(s->params.light_dir == def.light_dir);
    CHECK(s->params.flat_color.r == 200);
    CHECK(s->background.a == 0);
    CHECK(!s->params.wireframe);
}

TEST_CASE("scene file: the filter word comes from the scene words table", "[scene]") {
    // LEAD: issue 18's minimal scene says "filter": "trilinear". It is read through scene_words.hpp's table
    // (apply_scene_words), which gains the word with rfeat's merge; until then it is the table's error.
    RenderParams probe;
    const bool has_trilinear = bool(cli::apply_scene_words(cli::SceneWords{"trilinear", "repeat", "none", "unlit"}, probe));
    auto j = parse_json(R"({"mesh": "head.obj", "texture": "head.png", "orbit": {"yaw": 30, "pitch": 10, "dist": 3, "fov": 40},
                            "size": [640, 480], "filter": "trilinear"})");
    REQUIRE(j);
    auto s = scene::parse_scene(*j, "a.json");
    if (has_trilinear) {
        CHECK(s);
    } else {
        REQUIRE(!s);
        CHECK(s.error().to_string() == "a.json:2:59: error: scene: \"filter\": expected nearest or bilinear");
    }
}

TEST_CASE("scene file: unknown members and bad values are errors at their line and column", "[scene]") {
    CHECK(scene_error("{\"mesh\": \"m.obj\",\n \"textur\": \"t.png\"}") ==
          "s.json:2:12: error: scene: unknown member \"textur\" (expected mesh, texture, model, draws, camera, view, "
          "orbit, size, filter, wrap, cull, shade, srgb, blend, lod_bias, min_lod, max_lod, light, color, background, "
          "depth_test, wireframe)");
    CHECK(scene_error("{\"texture\": \"t.png\"}") == "s.json:1:1: error: scene: give \"mesh\" or \"draws\"");
    CHECK(scene_error("{\"mesh\": 3}") == "s.json:1:10: error: scene: \"mesh\" must be a non-empty string");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"draws\": [{\"mesh\": \"m.obj\"}]}") ==
          "s.json:1:10: error: scene: \"mesh\" belongs inside each draw when \"draws\" is given");
    CHECK(scene_error("{\"draws\": []}") ==
          "s.json:1:11: error: scene: \"draws\" must be a non-empty array of {mesh, texture, model}");
    CHECK(scene_error("{\"draws\": [{\"mesh\": \"m.obj\", \"cull\": \"back\"}]}") ==
          "s.json:1:38: error: scene: unknown member \"cull\" in a draw (expected mesh, texture, model)");
    CHECK(scene_error("{\"draws\": [{\"texture\": \"t.png\"}]}") == "s.json:1:12: error: scene: a draw needs \"mesh\"");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"model\": [1, 0, 0]}") ==
          "s.json:1:28: error: scene: \"model\" must be an array of 16 numbers (column-major, as the camera files' "
          "matrices)");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"model\": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]}") ==
          "s.json:1:28: error: scene: \"model\": the last row (entries 3, 7, 11, 15) must be 0 0 0 1 (an affine "
          "transform)");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"model\": [1,0,0,0, 0,1,0,0, 0,0,1e39,0, 0,0,0,1]}") ==
          "s.json:1:51: error: scene: \"model\"[10] is not finite in binary32");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"size\": [640, 0]}") ==
          "s.json:1:27: error: scene: \"size\" must be [width, height], integers 1..16384");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"size\": [64.5, 48]}") ==
          "s.json:1:27: error: scene: \"size\" must be [width, height], integers 1..16384");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"orbit\": {\"pitch\": 95}}") ==
          "s.json:1:38: error: scene: \"orbit\".\"pitch\" must be in [-89.9, 89.9]");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"orbit\": {\"dist\": 0}}") ==
          "s.json:1:37: error: scene: \"orbit\".\"dist\" must be > 0 (leave it out to frame the meshes)");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"orbit\": {\"roll\": 5}}") ==
          "s.json:1:37: error: scene: unknown member \"orbit\".\"roll\" (expected yaw, pitch, dist, fov)");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"orbit\": {}, \"camera\": {\"width\": 4, \"height\": 4}}") ==
          "s.json:1:28: error: scene: give either \"camera\" or \"orbit\", not both");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"camera\": {\"width\": 4}}") ==
          "s.json:1:29: error: camera: missing \"height\" (a number)");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"view\": \"v1\"}") ==
          "s.json:1:27: error: scene: \"view\" needs \"camera\" (a {\"views\": [...]} object)");
    CHECK(scene_error("{\"mesh\": \"m.obj\",\n  \"wrap\": \"border\"}") ==
          "s.json:2:11: error: scene: \"wrap\": expected repeat, clamp or mirror");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"shade\": 2}") == "s.json:1:28: error: scene: \"shade\" must be a string");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"light\": [0, 1]}") ==
          "s.json:1:28: error: scene: \"light\" must be [x, y, z], the world direction toward the light");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"color\": [0, 1, 2, 3]}") ==
          "s.json:1:28: error: scene: \"color\" must be [R, G, B], integers 0..255");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"background\": [0, 1, 256]}") ==
          "s.json:1:40: error: scene: \"background\" must be [R, G, B[, A]], integers 0..255");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"depth_test\": \"greater\"}") ==
          "s.json:1:33: error: scene: \"depth_test\": expected less, lequal or always");
    CHECK(scene_error("{\"mesh\": \"m.obj\", \"wireframe\": 1}") ==
          "s.json:1:32: error: scene: \"wireframe\" must be true or false");
    CHECK(scene_error("[1]") == "s.json:1:1: error: scene: expected a JSON object");
}

TEST_CASE("scene file: a draw's model matrix moves positions and turns normals by the cofactor matrix", "[scene]") {
    Mesh m = make_quad({0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
    m.normals = {{0.0f, 0.0f, 1.0f}};
    glm::mat4 model(1.0f);
    model[0] = {2.0f, 0.0f, 0.0f, 0.0f};   // x scaled by 2
    model[1] = {0.0f, 0.0f, 1.0f, 0.0f};   // y → z
    model[2] = {0.0f, -1.0f, 0.0f, 0.0f};  // z → −y (a rotation about x)
    model[3] = {0.5f, 0.25f, -1.0f, 1.0f};
    const Mesh w = scene::transform_mesh(m, model);
    CHECK(w.positions[1] == glm::vec3(2.5f, 0.25f, -1.0f));
    CHECK(w.positions[3] == glm::vec3(0.5f, 0.25f, 0.0f));
    CHECK(w.normals[0] == glm::vec3(0.0f, -2.0f, 0.0f));  // det·M⁻ᵀ·n = 2·(0, −1, 0)
    model[0].x = -2.0f;                                   // a mirror: det < 0, the normal keeps its side
    CHECK(scene::transform_mesh(m, model).normals[0] == glm::vec3(0.0f, -2.0f, 0.0f));
}

TEST_CASE("scene file: several draws land in one framebuffer in order and per-material maps make parts", "[scene]") {
    Fixture f;
    auto ls = scene::open_scene(f.scene);
    REQUIRE(ls);
    REQUIRE(ls->parts.size() == 2);
    CHECK(ls->textures.size() == 2);
    // The same as drawing the two transformed meshes one after the other by hand.
    Framebuffer a, b(71, 53);
    REQUIRE(scene::render_scene(*ls, a, 0, false));
    for (std::size_t k = 0; k < 2; ++k) REQUIRE(render(ls->parts[k].mesh, ls->part_params(k, 0), b));
    CHECK(a.color.data == b.color.data);
    CHECK(a.depth == b.depth);
    std::size_t ball = 0;
    for (std::uint32_t id : a.triangle_id) ball += id != kNoIndex && id > 1;
    CHECK(ball > 200);  // the sphere's triangles (ids > 1) are in front of the tile in part of the image

    // One OBJ with three materials: two with a map_Kd (options before the name), one without.
    Mesh g = make_quad({-1.0f, -1.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f});
    append_mesh(g, make_quad({-0.5f, -0.5f, 0.5f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}));
    append_mesh(g, make_quad({0.2f, -0.9f, 0.3f}, {0.6f, 0.0f, 0.0f}, {0.0f, 0.5f, 0.0f}));
    for (const char* n : {"a", "b", "c"}) {
        Material mat;
        mat.name = n;
        g.materials.push_back(mat);
    }
    g.materials[0].maps.emplace_back("map_Kd", "grad.png");
    g.materials[2].maps.emplace_back("map_Kd", "-s 1 1 1 noise.png");
    // Materials per quad: c, a, b.
    for (std::size_t t = 0; t < g.triangles.size(); ++t) {
        g.triangles[t].material = t < 2 ? 2 : (t < 4 ? 0 : 1);
        g.triangles[t].polygon = std::uint32_t(t);  // one OBJ face per triangle, so the writer keeps each usemtl
    }
    REQUIRE(write_obj(f.dir.file("mats.obj"), g));
    test::write_text(f.dir.file("m.json"), R"({"mesh": "mats.obj", "size": [45, 37]})");
    auto lm = scene::open_scene(f.dir.file("m.json"));
    REQUIRE(lm);
    REQUIRE(lm->parts.size() == 3);  // material order: a (map), b (no map), c (map)
    CHECK(lm->parts[0].texture_path == f.dir.file("grad.png"));
    CHECK(lm->parts[0].mesh.triangles.size() == 2);
    CHECK(lm->parts[1].texture == nullptr);
    CHECK(lm->parts[2].texture_path == f.dir.file("noise.png"));
    CHECK(lm->parts[2].mesh.triangles.size() == 2);
}

TEST_CASE("facetex render --scene: the same bytes as the options it holds", "[scene]") {
    Fixture f;
    test::write_text(f.dir.file("one.json"), R"({"mesh": "tile.obj", "texture": "noise.png", "orbit": {"yaw": 9, "pitch": -4},
      "size": [57, 43], "filter": "nearest", "wrap": "mirror", "cull": "back", "background": [1, 2, 3, 0]})");
    auto a = test::run_cli({"render", "--scene", f.dir.file("one.json"), "-o", f.dir.file("a.png"), "--depth", f.dir.file("a.pfm")});
    auto b = test::run_cli({"render", f.dir.file("tile.obj"), "--texture", f.dir.file("noise.png"), "--camera", "yaw=9,pitch=-4",
                            "--size", "57x43", "--filter", "nearest", "--wrap", "mirror", "--cull", "back",
                            "--background", "1,2,3,0", "-o", f.dir.file("b.png"), "--depth", f.dir.file("b.pfm")});
    REQUIRE(a.exit_code == 0);
    REQUIRE(b.exit_code == 0);
    CHECK(test::read_text(f.dir.file("a.png")) == test::read_text(f.dir.file("b.png")));
    CHECK(test::read_text(f.dir.file("a.pfm")) == test::read_text(f.dir.file("b.pfm")));
    auto u = test::run_cli({"render", "--scene", f.dir.file("one.json"), "--wrap", "clamp", "-o", f.dir.file("c.png")});
    CHECK(u.exit_code == 2);
    CHECK(u.err.find("--wrap cannot be given with --scene (the scene file holds it)") != std::string::npos);
    auto e = test::run_cli({"render", "--scene", f.dir.file("missing.json"), "-o", f.dir.file("c.png")});
    CHECK(e.exit_code == 1);
    CHECK(!test::file_exists(f.dir.file("c.png")));
}

TEST_CASE("facetex verify: the oracle's own image passes and a broken one fails with its pixels", "[scene]") {
    Fixture f;
    REQUIRE(test::run_cli({"render", "--scene", f.scene, "-o", f.dir.file("o.png"), "--depth", f.dir.file("o.pfm")}).exit_code == 0);
    auto ok = test::run_cli({"verify", f.scene, f.dir.file("o.png"), "--depth", f.dir.file("o.pfm"), "--json"});
    REQUIRE(ok.exit_code == 0);
    auto j = parse_json(ok.out);
    REQUIRE(j);
    CHECK(j->find("result")->as_string() == "pass");
    CHECK(j->find("failing")->as_number() == 0);
    CHECK(j->find("max_diff_covered")->as_number() == 0);
    CHECK(j->find("depth_max_diff")->as_number() == 0);
    CHECK(j->find("failing_bbox")->is_null());
    const double covered = j->find("covered")->as_number();
    CHECK(covered > 1300);

    // Three pixels changed: one uncovered, one recoloured by 40, one by 1 (within ±1: not failing).
    auto img = load_image(f.dir.file("o.png"));
    REQUIRE(img);
    std::vector<std::size_t> cov;
    for (std::size_t i = 0; i < std::size_t(71 * 53); ++i)
        if (img->data[i * 4 + 3]) cov.push_back(i);
    const std::size_t p0 = cov[100], p1 = cov[900], p2 = cov[1200];
    img->data[p0 * 4 + 3] = 0;
    img->data[p1 * 4 + 1] = std::uint8_t(img->data[p1 * 4 + 1] < 128 ? img->data[p1 * 4 + 1] + 40 : img->data[p1 * 4 + 1] - 40);
    img->data[p2 * 4] = std::uint8_t(img->data[p2 * 4] < 255 ? img->data[p2 * 4] + 1 : 254);
    REQUIRE(save_png(f.dir.file("bad.png"), img->view()));
    auto bad = test::run_cli({"verify", f.scene, f.dir.file("bad.png"), "--json", "--diff", f.dir.file("heat.png")});
    CHECK(bad.exit_code == 1);
    auto jb = parse_json(bad.out);
    REQUIRE(jb);
    CHECK(jb->find("result")->as_string() == "fail");
    CHECK(jb->find("coverage_mismatch")->as_number() == 1);
    CHECK(jb->find("outside_interval")->as_number() == 1);
    CHECK(jb->find("failing")->as_number() == 2);
    const Json& first = *jb->find("first_failing");
    REQUIRE(first.size() == 2);
    CHECK(first[0].find("kind")->as_string() == "coverage");
    CHECK(first[0].find("x")->as_number() == double(p0 % 71));
    CHECK(first[0].find("y")->as_number() == double(p0 / 71));
    CHECK(first[1].find("kind")->as_string() == "interval");
    const Json& bb = *jb->find("failing_bbox");
    CHECK(bb[0].as_number() == double(std::min(p0 % 71, p1 % 71)));
    CHECK(bb[3].as_number() == double(p1 / 71));
    auto heat = load_image(f.dir.file("heat.png"));
    REQUIRE(heat);
    CHECK(heat->data[p0 * 4] == 255);  // magenta: covered in one image only
    CHECK(heat->data[p0 * 4 + 2] == 255);
    CHECK(heat->data[p1 * 4 + 1] == 0);  // red: outside the interval
    CHECK(heat->data[p1 * 4] >= 128);
    CHECK(heat->data[p2 * 4] == 64);  // within ±1: dark grey
    auto text = test::run_cli({"verify", f.scene, f.dir.file("bad.png")});
    CHECK(text.exit_code == 1);
    CHECK(text.out.find(": FAIL\n") != std::string::npos);
    CHECK(text.out.find("  (" + std::to_string(p0 % 71) + ", " + std::to_string(p0 / 71) +
                        ") coverage: oracle covered, image empty\n") != std::string::npos);

    CHECK(test::run_cli({"verify", f.scene}).exit_code == 2);
    Image small(70, 53, 4);
    REQUIRE(save_png(f.dir.file("small.png"), small.view()));
    auto sz = test::run_cli({"verify", f.scene, f.dir.file("small.png")});
    CHECK(sz.exit_code == 1);
    CHECK(sz.err.find("the image is 70x53, the scene 71x53") != std::string::npos);
}

TEST_CASE("facetex verify: each port mistake fails while a correct render made another way passes", "[scene]") {
    // Issue 18 item 6 without a GPU: the render a GPU makes (mesh untransformed, view·model in the vertex
    // stage) passes; texture v flipped, half a pixel of offset, clamp instead of repeat and a transposed
    // model matrix each fail. tests/test_oracle.cpp does the same with facetex-gl's native mode on llvmpipe.
    // LEAD: LOD bias +1, a missing sRGB decode and blending in the wrong order join with rfeat's features.
    Fixture f;
    auto ls = scene::open_scene(f.scene);
    REQUIRE(ls);
    const verify::Report good = verdict(*ls, native_like(*ls, {}));
    CHECK(good.failing == 0);
    CHECK(good.coverage_mismatch == 0);
    CHECK(good.max_diff_covered <= 2);  // float rounding of the combined matrix only
    Mistake vflip, half, clamp, transposed;
    vflip.v_flip = true;
    half.half_pixel = true;
    clamp.clamp = true;
    transposed.transposed = true;
    const verify::Report rv = verdict(*ls, native_like(*ls, vflip));
    const verify::Report rh = verdict(*ls, native_like(*ls, half));
    const verify::Report rc = verdict(*ls, native_like(*ls, clamp));
    const verify::Report rt = verdict(*ls, native_like(*ls, transposed));
    INFO("failing: v flip " << rv.failing << ", half pixel " << rh.failing << " (coverage " << rh.coverage_mismatch
                            << "), clamp " << rc.failing << ", transposed " << rt.failing);
    CHECK(rv.outside_interval > 500);
    CHECK(rh.coverage_mismatch > 20);
    CHECK(rc.outside_interval > 500);
    CHECK(rt.coverage_mismatch > 500);
    // And through the command line: the v-flipped render fails, the correct one passes.
    REQUIRE(save_png(f.dir.file("good.png"), native_like(*ls, {}).view()));
    REQUIRE(save_png(f.dir.file("vflip.png"), native_like(*ls, vflip).view()));
    CHECK(test::run_cli({"verify", f.scene, f.dir.file("good.png")}).exit_code == 0);
    CHECK(test::run_cli({"verify", f.scene, f.dir.file("vflip.png")}).exit_code == 1);
}

TEST_CASE("facetex scenes export: every suite scene as a folder whose oracle.png verify accepts", "[scene]") {
    test::TempDir d;
    const std::string out = d.file("suite");
    auto r = test::run_cli({"scenes", "export", out, "--scene", "draws_materials", "--scene", "wrap_mirror_nearest"});
    REQUIRE(r.exit_code == 0);
    CHECK(test::list_dir(out) == std::vector<std::string>{".facetex", "README.md", "draws_materials", "wrap_mirror_nearest"});
    CHECK(test::list_dir(out + "/wrap_mirror_nearest") ==
          std::vector<std::string>{"attributes.bin", "depth.pfm", "mesh.obj", "oracle.png", "scene.json", "texture.png"});
    CHECK(test::list_dir(out + "/draws_materials").size() == 12);  // 2 meshes + MTLs, 4 maps, the 4 outputs
    const std::string once = test::read_text(out + "/draws_materials/oracle.png");
    for (const char* n : {"draws_materials", "wrap_mirror_nearest"}) {
        const std::string s = out + "/" + n;
        CHECK(test::run_cli({"verify", s + "/scene.json", s + "/oracle.png"}).exit_code == 0);
        auto att = read_file(s + "/attributes.bin");
        REQUIRE(att);
        CHECK(decode_attributes(*att));
    }
    // Deterministic: a second export gives the same bytes; an unknown name is a usage error.
    REQUIRE(test::run_cli({"scenes", "export", out, "--scene", "draws_materials"}).exit_code == 0);
    CHECK(test::read_text(out + "/draws_materials/oracle.png") == once);
    auto u = test::run_cli({"scenes", "export", d.file("x"), "--scene", "nope"});
    CHECK(u.exit_code == 2);
    CHECK(u.err.find("--scene: no scene named 'nope' (see facetex scenes list)") != std::string::npos);
    CHECK(!test::file_exists(d.file("x")));
    auto l = test::run_cli({"scenes", "list"});
    CHECK(l.out.find("draws_models\n") != std::string::npos);
    CHECK(l.out.find("wireframe\t(exact only)\n") != std::string::npos);
}

TEST_CASE("facetex verify: LOD bias +1 - a missing sRGB decode - blending in the wrong order fail", "[scene]") {
    // Issue 18 item 6's mistakes of the GPU features (SPEC.md §5.11-5.13), through the CPU renderer drawn the
    // way a GPU does it (native_like): the suite's receding floor with trilinear filtering, with an sRGB
    // texture, and three textured quads with alpha blended in order. The correct render passes each verdict
    // (its intervals of §7.4: levels, decode, the blend chain); the mistaken one fails.
    test::TempDir d;
    std::vector<scene::SuiteScene> suite;
    REQUIRE(scene::write_suite(d.path(), suite, ""));
    auto load = [&](const std::string& name) {
        for (const auto& sc : suite)
            if (sc.name == name) {
                auto spec = scene::scene_from_args(sc.args);
                REQUIRE(spec);
                auto ls = scene::load_scene_resources(std::move(*spec));
                REQUIRE(ls);
                return std::move(*ls);
            }
        FAIL("no suite scene " << name);
        return scene::LoadedScene();
    };
    struct Case {
        const char* scene;
        Mistake mistake;
        std::uint64_t min_failing;
    };
    Mistake bias, decode, order;
    bias.lod_bias_plus_1 = true;
    decode.no_srgb_decode = true;
    order.reverse_draws = true;
    for (const Case& c : {Case{"mip_trilinear", bias, 150}, Case{"mip_nearest_nearest", bias, 150},
                          Case{"srgb_texture", decode, 1000}, Case{"blend_draws", order, 500}}) {
        const scene::LoadedScene ls = load(c.scene);
        const verify::Report good = verdict(ls, native_like(ls, {}));
        const verify::Report bad = verdict(ls, native_like(ls, c.mistake));
        INFO(c.scene << ": correct render failing " << good.failing << ", mistaken " << bad.failing << " (coverage "
                     << bad.coverage_mismatch << ") of " << bad.covered);
        CHECK(good.failing == 0);
        CHECK(bad.failing >= c.min_failing);
    }
}

TEST_CASE("facetex scenes export: a mipmapped scene's textures come with the oracle's mip levels", "[scene]") {
    // Issue 18 item 2: <texture stem>.mip<k>.png beside each texture (k = 1 .. the 1x1 level; level 0 is the
    // texture), the bytes of make_mip_chain (SPEC.md §5.11), and a README that tells ports to upload them.
    test::TempDir d;
    const std::string out = d.file("suite");
    REQUIRE(test::run_cli({"scenes", "export", out, "--scene", "mip_trilinear", "--scene", "materials_mip_srgb",
                           "--scene", "srgb_target"}).exit_code == 0);
    CHECK(test::list_dir(out + "/mip_trilinear") ==
          std::vector<std::string>{"attributes.bin", "depth.pfm", "mesh.obj", "oracle.png", "scene.json",
                                   "texture.mip1.png", "texture.mip2.png", "texture.mip3.png", "texture.mip4.png",
                                   "texture.mip5.png", "texture.png"});
    // Not mipmapped: no levels.
    CHECK(test::list_dir(out + "/srgb_target") ==
          std::vector<std::string>{"attributes.bin", "depth.pfm", "mesh.obj", "oracle.png", "scene.json", "texture.png"});
    auto check_levels = [&](const std::string& dir, const std::string& stem, const std::vector<std::pair<int, int>>& sizes) {
        auto base = load_image(dir + "/" + stem + ".png");
        REQUIRE(base);
        const std::vector<Texture> chain = make_mip_chain(make_texture(base->view()));
        REQUIRE(chain.size() == sizes.size());
        for (std::size_t k = 0; k < chain.size(); ++k) {
            auto lv = load_image(dir + "/" + stem + ".mip" + std::to_string(k + 1) + ".png");
            REQUIRE(lv);
            CHECK(lv->width == sizes[k].first);
            CHECK(lv->height == sizes[k].second);
            REQUIRE(lv->channels == 4);
            CHECK(make_texture(lv->view()).texels == chain[k].texels);
        }
        CHECK(!test::file_exists(dir + "/" + stem + ".mip" + std::to_string(chain.size() + 1) + ".png"));
    };
    check_levels(out + "/mip_trilinear", "texture", {{18, 11}, {9, 5}, {4, 2}, {2, 1}, {1, 1}});
    check_levels(out + "/materials_mip_srgb", "map_0", {{18, 11}, {9, 5}, {4, 2}, {2, 1}, {1, 1}});  // rgb37x23
    check_levels(out + "/materials_mip_srgb", "map_1", {{6, 5}, {3, 2}, {1, 1}});                    // noise13x11
    const std::string readme = test::read_text(out + "/README.md");
    CHECK(readme.find("`<texture stem>.mip<k>.png`") != std::string::npos);
    CHECK(readme.find("**Upload these as levels 1..q**") != std::string::npos);
    CHECK(readme.find("do not call `glGenerateMipmap`") != std::string::npos);
    for (const char* n : {"mip_trilinear", "materials_mip_srgb", "srgb_target"})
        CHECK(test::run_cli({"verify", out + "/" + n + "/scene.json", out + "/" + n + "/oracle.png"}).exit_code == 0);
}

TEST_CASE("facetex verify --subpixel-bits 4: a render moved by less than the snapping passes - each mistake still fails", "[scene]") {
    // SPEC.md §7.4 "Fewer sub-pixel bits": a port that snaps to 1/16 px (SwiftShader, the GL ES minimum) draws
    // every corner up to 2^-5 px away. A render with every vertex moved by (0.029, -0.021) px stands for it:
    // the 8-bit verdict fails it on coverage, the 4-bit one passes it (coverage may differ only along edges,
    // each pixel judged against the triangles that may have written it), and every port mistake of item 6
    // still fails at 4 sub-pixel and 4 sub-texel bits.
    Fixture f;
    auto ls = scene::open_scene(f.scene);
    REQUIRE(ls);
    Mistake moved;
    moved.shift_x = 0.029f, moved.shift_y = -0.021f;
    const Image img = native_like(*ls, moved);
    const verify::Report r8 = verdict(*ls, img);
    const verify::Report r4 = verdict(*ls, img, 4, 4);
    INFO("8 bits: coverage " << r8.coverage_mismatch << ", outside " << r8.outside_interval << "; 4 bits: coverage "
                             << r4.coverage_mismatch << ", outside " << r4.outside_interval << ", allowed "
                             << r4.coverage_allowed << ", by candidates " << r4.judged_by_candidates);
    CHECK(r8.coverage_mismatch > 0);
    CHECK(r4.failing == 0);
    CHECK(r4.coverage_allowed > 0);
    CHECK(r4.judged_by_candidates > r4.coverage_allowed);
    CHECK(verdict(*ls, native_like(*ls, {}), 4, 4).failing == 0);
    Mistake vflip, half, clamp, transposed;
    vflip.v_flip = true;
    half.half_pixel = true;
    clamp.clamp = true;
    transposed.transposed = true;
    const verify::Report rv = verdict(*ls, native_like(*ls, vflip), 4, 4);
    const verify::Report rh = verdict(*ls, native_like(*ls, half), 4, 4);
    const verify::Report rc = verdict(*ls, native_like(*ls, clamp), 4, 4);
    const verify::Report rt = verdict(*ls, native_like(*ls, transposed), 4, 4);
    INFO("failing at 4 bits: v flip " << rv.failing << ", half pixel " << rh.failing << " (coverage "
                                      << rh.coverage_mismatch << "), clamp " << rc.failing << ", transposed " << rt.failing);
    CHECK(rv.outside_interval > 500);
    CHECK(rh.coverage_mismatch > 20);
    CHECK(rc.outside_interval > 500);
    CHECK(rt.coverage_mismatch > 500);
    // The command line: the moved render passes with the port's bits and fails without; the JSON states them.
    REQUIRE(save_png(f.dir.file("moved.png"), img.view()));
    CHECK(test::run_cli({"verify", f.scene, f.dir.file("moved.png")}).exit_code == 1);
    auto j = test::run_cli({"verify", f.scene, f.dir.file("moved.png"), "--subpixel-bits", "4", "--subtexel-bits", "4", "--json"});
    CHECK(j.exit_code == 0);
    CHECK(j.out.find("\"subpixel_bits\": 4,\n") != std::string::npos);
    CHECK(j.out.find("\"position_eps_px\": 0.033203125,\n") != std::string::npos);  // 2^-5 + 2^-9
    CHECK(j.out.find("\"subtexel_bits\": 4,\n") != std::string::npos);
    for (const char* opt : {"--subpixel-bits", "--subtexel-bits"})
        for (const char* v : {"0", "9"}) {
            INFO(opt << " " << v);
            auto bad = test::run_cli({"verify", f.scene, f.dir.file("moved.png"), opt, v});
            CHECK(bad.exit_code == 2);
            CHECK(bad.err.find(opt) != std::string::npos);
        }
}

TEST_CASE("facetex verify --subpixel-bits 4: LOD bias +1 - a missing sRGB decode - blending in the wrong order fail", "[scene]") {
    test::TempDir d;
    std::vector<scene::SuiteScene> suite;
    REQUIRE(scene::write_suite(d.path(), suite, ""));
    Mistake bias, decode, order, moved;
    bias.lod_bias_plus_1 = true;
    decode.no_srgb_decode = true;
    order.reverse_draws = true;
    moved.shift_x = -0.027f, moved.shift_y = 0.024f;
    for (const auto& sc : suite) {
        const Mistake* m = sc.name == "mip_trilinear" || sc.name == "mip_nearest_nearest" ? &bias
                           : sc.name == "srgb_texture"                                    ? &decode
                           : sc.name == "blend_draws"                                     ? &order
                                                                                          : nullptr;
        if (!m) continue;
        auto spec = scene::scene_from_args(sc.args);
        REQUIRE(spec);
        auto ls = scene::load_scene_resources(std::move(*spec));
        REQUIRE(ls);
        const verify::Report good = verdict(*ls, native_like(*ls, moved), 4, 4);
        const verify::Report bad = verdict(*ls, native_like(*ls, *m), 4, 4);
        INFO(sc.name << ": moved render failing " << good.failing << ", mistaken " << bad.failing << " of " << bad.covered);
        CHECK(good.failing == 0);
        CHECK(bad.failing >= 100);
    }
}
