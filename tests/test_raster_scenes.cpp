// Rasterizer scenes: golden hashes (procedural always, shared meshes when present), the camera format
// (including the capture files), the `render` CLI, and a differential check against Mesa llvmpipe's renders.
#include "facetex/camera.hpp"
#include "facetex/color.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

using namespace facetex;
using facetex::test::check_reference;
using facetex::test::check_reference_bytes;

namespace {

// Meshes are read with the obj stage's parser, as `facetex render` does.
Mesh test_read_obj(const std::string& path) {
    auto m = load_obj(path);
    REQUIRE(m.ok());
    return std::move(*m);
}

using test::same_fb;

// Renders with the fast path at 1 and 3 threads and with the reference path; requires identical planes.
Framebuffer render_checked(const Mesh& m, RenderParams p, int W, int H, Rgba8 bg = {0, 0, 0, 0}) {
    Framebuffer ref(W, H, bg);
    REQUIRE(render_reference(m, p, ref).ok());
    for (int threads : {1, 3}) {
        p.threads = threads;
        Framebuffer fb(W, H, bg);
        REQUIRE(render(m, p, fb).ok());
        INFO("threads " << threads);
        REQUIRE(same_fb(fb, ref));
    }
    return ref;
}

void check_planes(const std::string& name, const Framebuffer& fb, const std::string& cmd) {
    CHECK(check_reference(name, fb.color, cmd) == "");
    CHECK(check_reference_bytes(name + "#depth", fb.width(), fb.height(), 1, fb.depth.data(), fb.depth.size() * 4,
                                cmd + " (depth plane: binary32 little-endian, row 0 = top)") == "");
    CHECK(check_reference_bytes(name + "#ids", fb.width(), fb.height(), 1, fb.triangle_id.data(),
                                fb.triangle_id.size() * 4, cmd + " (triangle ids: uint32 little-endian, row 0 = top)") == "");
}

}  // namespace

TEST_CASE("golden: procedural scenes", "[raster][golden]") {
    const Texture checker =
        make_texture(make_checkerboard(64, 32, 4, Rgba8{240, 200, 40, 255}, Rgba8{30, 60, 170, 255}).view());
    const Texture grad = make_texture(make_gradient_texture(97, 61).view());
    const Mesh sphere = make_uv_sphere(64, 48, 1.0f);
    const Camera cam = orbit_camera({-1, -1, -1}, {1, 1, 1}, 30.0, 20.0, 3.2, 40.0, 203, 157);
    {
        RenderParams p;
        p.view = cam.view;
        p.proj = cam.proj;
        p.texture = &checker;
        Framebuffer fb = render_checked(sphere, p, 203, 157);
        check_planes("raster/sphere_checker", fb,
                     "make_uv_sphere(64,48,1), 64x32 checkerboard cell 4, orbit yaw 30 pitch 20 dist 3.2 fov 40, "
                     "203x157, unlit bilinear repeat");
    }
    {
        RenderParams p;
        p.view = cam.view;
        p.proj = cam.proj;
        p.shade = Shade::lambert;
        p.cull = Cull::back;
        p.wireframe = true;
        p.light_dir = glm::vec3(-0.4f, 0.6f, 1.0f);
        p.texture = &grad;
        p.sampler = Sampler{Filter::nearest, Wrap::mirror};
        Framebuffer fb = render_checked(sphere, p, 203, 157, Rgba8{20, 90, 30, 255});
        check_planes("raster/sphere_lambert_wire", fb,
                     "as raster/sphere_checker with 97x61 gradient texture, lambert light (-0.4,0.6,1), cull back, "
                     "wireframe, nearest mirror, background 20,90,30,255");
    }
    {
        Mesh s = sphere;
        for (const glm::vec3& n : s.positions) s.colors.push_back(glm::vec3(n.x * 0.5f + 0.5f, n.y * 0.5f + 0.5f, n.z * 0.5f + 0.5f));
        RenderParams p;
        p.view = cam.view;
        p.proj = cam.proj;
        p.shade = Shade::color;
        p.viewport = Viewport{11, 7, 150, 120};
        Framebuffer fb = render_checked(s, p, 203, 157);
        check_planes("raster/sphere_vertex_color_viewport", fb,
                     "as raster/sphere_checker, vertex colours (position*0.5+0.5), viewport 11,7,150x120");
    }
    {
        // A checkerboard floor 200 × 200 units seen from 1 unit above it: crosses the near plane and the guard
        // band; perspective-correct texture with repeat; far plane cuts the horizon.
        Mesh floor = make_quad({-100, 0, 100}, {200, 0, 0}, {0, 0, -200});
        for (glm::vec3& t : floor.texcoords) t *= 50.0f;
        const Camera c = make_camera({0.3, 1.0, 2.0}, {0.0, 0.2, -3.0}, {0.0, 1.0, 0.0}, 60.0, 0.5, 60.0, 191, 133);
        RenderParams p;
        p.view = c.view;
        p.proj = c.proj;
        p.texture = &checker;
        p.sampler.wrap = Wrap::repeat;
        RenderStats st;
        Framebuffer fb = render_checked(floor, p, 191, 133, Rgba8{0, 0, 0, 255});
        Framebuffer tmp(191, 133);
        REQUIRE(render(floor, p, tmp, &st).ok());
        CHECK(st.triangles_clipped == 2);
        check_planes("raster/floor_near_far_clip", fb,
                     "make_quad 200x200 floor, uv x50, 64x32 checker cell 4, eye (0.3,1,2) target (0,0.2,-3) fov 60 "
                     "near 0.5 far 60, 191x133, unlit bilinear repeat, background 0,0,0,255");
    }
}

TEST_CASE("golden: spot cow and Lee Perry-Smith head", "[raster][golden][shared]") {
    auto data = facetex::test::shared_data_or_skip("raster mesh goldens");
    if (!data) return;
    const std::string spot = *data + "/meshes/spot/spot.obj";
    const std::string lps = *data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
    if (!facetex::test::file_exists(spot) || !facetex::test::file_exists(lps)) {
        facetex::test::skip_unless_ci("spot or Lee Perry-Smith mesh missing in the shared data");
        return;
    }
    facetex::test::TempDir tmp;
    {
        const Mesh m = test_read_obj(spot);
        REQUIRE(m.triangles.size() == 5856);
        auto img = load_image(*data + "/meshes/spot/spot_texture_1024.png");
        REQUIRE(img.ok());
        const Texture tex = make_texture(img->view());
        glm::vec3 lo = m.positions[0], hi = m.positions[0];
        for (const glm::vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        const Camera cam = orbit_camera(lo, hi, 150.0, 15.0, 0.0, 30.0, 320, 240);
        RenderParams p;
        p.view = cam.view;
        p.proj = cam.proj;
        p.texture = &tex;
        Framebuffer fb = render_checked(m, p, 320, 240);
        const std::string cmd = "facetex render spot/spot.obj --texture spot/spot_texture_1024.png --camera yaw=150,pitch=15 --size 320x240";
        check_planes("raster/spot_yaw150", fb, cmd);
        // The CLI gives the same bytes.
        auto r = facetex::test::run_cli({"render", spot, "--texture", *data + "/meshes/spot/spot_texture_1024.png",
                                         "--camera", "yaw=150,pitch=15", "--size", "320x240", "--threads", "2", "-o",
                                         tmp.file("spot.png")});
        REQUIRE(r.exit_code == 0);
        auto out = load_image(tmp.file("spot.png"));
        REQUIRE(out.ok());
        CHECK(out->data == fb.color.data);
        // Lambert with wireframe (thesis figures 5.1/5.2 style), through the CLI only.
        r = facetex::test::run_cli({"render", spot, "--shade", "lambert", "--wireframe", "--camera",
                                    "yaw=150,pitch=15", "--size", "320x240", "--light", "0.5,1,-1", "--background",
                                    "255,255,255", "-o", tmp.file("spot_wire.png"), "--reference"});
        REQUIRE(r.exit_code == 0);
        auto wire = load_image(tmp.file("spot_wire.png"));
        REQUIRE(wire.ok());
        CHECK(check_reference("raster/spot_lambert_wire", *wire,
                              "facetex render spot/spot.obj --shade lambert --wireframe --camera yaw=150,pitch=15 "
                              "--size 320x240 --light 0.5,1,-1 --background 255,255,255") == "");
    }
    {
        const Mesh m = test_read_obj(lps);
        REQUIRE(m.triangles.size() == 17684);
        auto img = load_image(*data + "/meshes/lee_perry_smith/Map-COL.jpg");
        REQUIRE(img.ok());
        const Texture tex = make_texture(img->view());
        const std::string cams = *data + "/captures/lps_lit/photos/cameras.json";
        auto cam = load_camera(cams, "front");
        REQUIRE(cam.ok());
        RenderParams p;
        p.view = cam->view;
        p.proj = cam->proj;
        p.texture = &tex;
        Framebuffer fb = render_checked(m, p, cam->width, cam->height);
        check_planes("raster/lps_front", fb,
                     "facetex render lee_perry_smith/LeePerrySmith.obj --texture Map-COL.jpg --camera-json "
                     "captures/lps_lit/photos/cameras.json --view front");
        auto r = facetex::test::run_cli({"render", lps, "--texture", *data + "/meshes/lee_perry_smith/Map-COL.jpg",
                                         "--camera-json", cams, "--view", "front", "-o", tmp.file("lps.png"),
                                         "--depth", tmp.file("lps.pfm")});
        REQUIRE(r.exit_code == 0);
        auto out = load_image(tmp.file("lps.png"));
        REQUIRE(out.ok());
        CHECK(out->data == fb.color.data);
        auto pfm = read_file(tmp.file("lps.pfm"));
        REQUIRE(pfm.ok());
        const auto want = encode_depth_pfm(fb);
        CHECK(*pfm == want);
    }
}

// Where the LPS head's features land in a front render: the centroid row of its lips (saturated pinkish red:
// OpenCV hue ≤ 2 or ≥ 176 of 180, S ≥ 100, V ≥ 110; the brows' brown has hue ~5) and of its brows and lashes
// (the 2000 darkest pixels), against the row of the nose tip (the vertex nearest the camera, the head looking
// along +Z). Rows grow downwards.
struct FaceRows {
    double nose = 0, lips = 0, dark = 0;
};
FaceRows face_rows(const Mesh& m, const Camera& cam, const Framebuffer& fb) {
    FaceRows r;
    std::size_t tip = 0;
    for (std::size_t i = 1; i < m.positions.size(); ++i)
        if (m.positions[i].z > m.positions[tip].z) tip = i;
    const glm::vec4 c = cam.proj * (cam.view * glm::vec4(m.positions[tip], 1.0f));
    r.nose = (1.0 - (static_cast<double>(c.y) / static_cast<double>(c.w))) * 0.5 * cam.height;
    struct Px {
        int key;
        int y;
    };
    std::vector<Px> red, dark;
    const int W = fb.width(), H = fb.height();
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * W + x;
            if (fb.triangle_id[i] == kNoIndex) continue;
            const std::uint8_t* p = &fb.color.data[i * 4];
            const Hsv8 h = rgb_to_hsv8(p[0], p[1], p[2]);
            if ((h.h <= 2 || h.h >= 176) && h.s >= 100 && h.v >= 110) red.push_back(Px{0, y});
            dark.push_back(Px{static_cast<int>(h.v), y});
        }
    auto centroid = [](std::vector<Px>& v, std::size_t n) {
        std::stable_sort(v.begin(), v.end(), [](const Px& a, const Px& b) { return a.key < b.key; });
        n = std::min(n, v.size());
        double sum = 0;
        for (std::size_t k = 0; k < n; ++k) sum += v[k].y;
        return n ? sum / static_cast<double>(n) : -1.0;
    };
    r.lips = centroid(red, red.size());
    r.dark = centroid(dark, 2000);
    return r;
}

TEST_CASE("LPS head: lips below the nose tip and brows above it in a front render (texture v not flipped)", "[raster][shared]") {
    auto data = facetex::test::shared_data_or_skip("Lee Perry-Smith mesh");
    if (!data) return;
    Mesh m = test_read_obj(*data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    auto img = load_image(*data + "/meshes/lee_perry_smith/Map-COL.jpg");
    REQUIRE(img.ok());
    const Texture tex = make_texture(img->view());
    auto cam = load_camera(*data + "/captures/lps_flat/photos/cameras.json", "front");
    REQUIRE(cam.ok());
    RenderParams p;
    p.view = cam->view;
    p.proj = cam->proj;
    p.texture = &tex;
    const FaceRows ok = face_rows(m, *cam, render_checked(m, p, cam->width, cam->height));
    INFO("nose tip row " << ok.nose << ", lips " << ok.lips << ", darkest pixels " << ok.dark);
    // Measured 2026-12-20 on the corrected file: nose tip 398.7, lips 465.0, darkest 2000 pixels 375.5 (of 1024
    // rows); on the flipped file lips 524, darkest pixels 573.
    CHECK(ok.lips > ok.nose);
    CHECK(ok.lips < ok.nose + 0.1 * cam->height);
    CHECK(ok.dark < ok.nose);
    // The file as it was before 2026-12-20 (v = 1 − v): the same check must fail, lips on the chin and brows
    // on the neck.
    for (glm::vec3& t : m.texcoords) t.y = 1.0f - t.y;
    const FaceRows bad = face_rows(m, *cam, render_checked(m, p, cam->width, cam->height));
    INFO("flipped: lips " << bad.lips << ", darkest pixels " << bad.dark);
    CHECK_FALSE((bad.lips > bad.nose && bad.lips < bad.nose + 0.1 * cam->height && bad.dark < bad.nose));
    CHECK(bad.lips > bad.nose + 0.1 * cam->height);
    CHECK(bad.dark > bad.nose);
}

TEST_CASE("llvmpipe differential: LPS truth renders match in coverage and colour", "[raster][shared][gl]") {
    // captures/lps_lit/truth: the textured head rendered unlit by Mesa llvmpipe (no MSAA, bilinear, repeat)
    // from 7 cameras, with coverage masks. Same rules (8 sub-pixel bits, top-left fill, pixel-centre sampling)
    // give the same coverage; the two-stage 8-bit bilinear rounding is llvmpipe's, so colours differ only where
    // its float attribute interpolation lands on the other side of a 1/256-texel rounding step.
    auto data = facetex::test::shared_data_or_skip("llvmpipe truth renders");
    if (!data) return;
    const std::string dir = *data + "/captures/lps_lit/truth";
    if (!facetex::test::file_exists(dir + "/truth_cameras.json")) {
        facetex::test::skip_unless_ci(dir + " missing");
        return;
    }
    const Mesh m = test_read_obj(*data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    auto img = load_image(*data + "/meshes/lee_perry_smith/Map-COL.jpg");
    REQUIRE(img.ok());
    const Texture tex = make_texture(img->view());
    auto cams = load_cameras(dir + "/truth_cameras.json");
    REQUIRE(cams.ok());
    REQUIRE(cams->size() == 7);
    for (const Camera& cam : *cams) {
        RenderParams p;
        p.view = cam.view;
        p.proj = cam.proj;
        p.texture = &tex;
        p.threads = 2;
        Framebuffer fb(cam.width, cam.height, Rgba8{0, 0, 0, 255});
        REQUIRE(render(m, p, fb).ok());
        auto truth = load_image(dir + "/truth_" + cam.name + ".png", 3);
        auto mask = load_image(dir + "/truth_mask_" + cam.name + ".png", 1);
        REQUIRE(truth.ok());
        REQUIRE(mask.ok());
        REQUIRE(truth->width == cam.width);
        std::uint64_t ours = 0, theirs = 0, mask_diff = 0, both = 0, colour_off = 0;
        int max_diff = 0;
        double sum_abs = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const bool a = fb.triangle_id[std::size_t(y) * std::size_t(cam.width) + std::size_t(x)] != kNoIndex;
                const bool b = mask->pixel(x, y)[0] >= 128;
                ours += a;
                theirs += b;
                mask_diff += a != b;
                if (a && b) {
                    ++both;
                    int d = 0;
                    for (int c = 0; c < 3; ++c) {
                        const int dc = std::abs(int(fb.color.pixel(x, y)[c]) - int(truth->pixel(x, y)[c]));
                        d = std::max(d, dc);
                        sum_abs += dc;
                    }
                    max_diff = std::max(max_diff, d);
                    colour_off += d > 2;
                }
            }
        INFO("view " << cam.name << ": ours " << ours << " llvmpipe " << theirs << " mask differs " << mask_diff
                     << " colour >2 off " << colour_off << " of " << both << " max " << max_diff << " mean "
                     << sum_abs / (3.0 * double(both)));
        // Measured: identical coverage on all 7 views (1.84 M pixels); 99.6% of colour channels identical,
        // the rest within 2.
        CHECK(ours == theirs);
        CHECK(mask_diff == 0);
        CHECK(max_diff <= 2);
        CHECK(sum_abs <= 0.01 * 3.0 * double(both));
    }
}

TEST_CASE("camera: capture files load with their exact matrices and poses", "[raster][camera][shared]") {
    auto data = facetex::test::shared_data_or_skip("capture cameras");
    if (!data) return;
    const std::string path = *data + "/captures/lps_flat/photos/cameras.json";
    if (!facetex::test::file_exists(path)) {
        facetex::test::skip_unless_ci(path + " missing");
        return;
    }
    auto cams = load_cameras(path);
    REQUIRE(cams.ok());
    REQUIRE(cams->size() == 3);
    CHECK((*cams)[0].name == "left");
    CHECK((*cams)[1].name == "front");
    CHECK((*cams)[2].name == "right");
    const Camera& f = (*cams)[1];
    CHECK(f.width == 1024);
    CHECK(f.height == 1024);
    CHECK(f.view[3][2] == -21.1065897f);  // "view"[14]
    CHECK(f.proj[0][0] == 3.73205081f);
    CHECK(f.proj[2][3] == -1.0f);
    CHECK(f.proj[3][2] == -18.8068295f);
    // Our lookAt/perspective from the pose reproduce the file's matrices to float rounding, and orbit_eye
    // reproduces the eye from yaw/pitch/distance.
    for (const Camera& c : *cams) {
        REQUIRE(c.has_pose);
        const Camera posed = make_camera(c.eye, c.target, c.up, c.fovy_deg, c.near, c.far, c.width, c.height);
        for (int i = 0; i < 16; ++i) {
            CHECK(std::fabs(posed.view[i / 4][i % 4] - c.view[i / 4][i % 4]) <= 2e-6f * 22.0f);
            CHECK(std::fabs(posed.proj[i / 4][i % 4] - c.proj[i / 4][i % 4]) <= 2e-6f * 19.0f);
        }
    }
    const double yaw[3] = {-45, 0, 45};
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 e = orbit_eye((*cams)[std::size_t(k)].target, 21.1065997, yaw[k], 0.0);
        CHECK(std::fabs(e.x - (*cams)[std::size_t(k)].eye.x) < 1e-4);
        CHECK(std::fabs(e.z - (*cams)[std::size_t(k)].eye.z) < 1e-4);
    }
    auto right = load_camera(path, "right");
    REQUIRE(right.ok());
    CHECK(right->eye.x > 0);  // yaw > 0 puts the camera on the +X side
    auto missing = load_camera(path, "top");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().to_string() == path + ": error: no camera named \"top\" (available: left, front, right)");
    auto truth = load_cameras(*data + "/captures/lps_lit/truth/truth_cameras.json");
    REQUIRE(truth.ok());
    CHECK(truth->size() == 7);
    CHECK((*truth)[0].name == "-60");
}

TEST_CASE("camera: JSON round trip is bit exact - errors carry line and column", "[raster][camera]") {
    const Camera c = make_camera({0.25, 1.5, 7.0}, {0.0, 0.1, 0.0}, {0.0, 1.0, 0.0}, 33.0, 0.7, 19.0, 301, 217);
    auto doc = parse_json(camera_to_json(c));
    REQUIRE(doc.ok());
    auto back = parse_cameras(*doc, "<mem>");
    REQUIRE(back.ok());
    REQUIRE(back->size() == 1);
    CHECK(std::memcmp(&(*back)[0].view, &c.view, sizeof c.view) == 0);
    CHECK(std::memcmp(&(*back)[0].proj, &c.proj, sizeof c.proj) == 0);
    CHECK((*back)[0].width == 301);
    // Pose only (no matrices): derived with our lookAt/perspective.
    auto pose = parse_json("{\"width\": 64, \"height\": 32, \"eye\": [0, 0, 5], \"target\": [0, 0, 0], "
                           "\"fovy_deg\": 90, \"near\": 1, \"far\": 10}");
    REQUIRE(pose.ok());
    auto pc = parse_cameras(*pose, "p.json");
    REQUIRE(pc.ok());
    CHECK((*pc)[0].proj[1][1] == 1.0f);   // 1 / tan 45° exactly (det_tan_deg)
    CHECK((*pc)[0].proj[0][0] == 0.5f);   // aspect 2
    CHECK((*pc)[0].view[3][2] == -5.0f);
    struct Bad {
        const char* text;
        const char* msg;
    } bad[] = {
        {"{\"width\": 64}", "b.json:1:1: error: camera: missing \"height\" (a number)"},
        {"{\"width\": 64, \"height\": 0.5}", "b.json:1:25: error: camera: \"height\" must be an integer in 1..16384"},
        {"{\"width\": 64, \"height\": 32,\n \"view\": [1, 2]}",
         "b.json:2:10: error: camera: \"view\" must be an array of 16 numbers"},
        {"{\"width\": 64, \"height\": 32, \"eye\": [0, 0, 5], \"target\": [0, 0, 5], \"fovy_deg\": 30, \"near\": 1, \"far\": 2}",
         "b.json:1:36: error: camera: \"eye\" equals \"target\""},
        {"{\"width\": 64, \"height\": 32, \"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"fovy_deg\": 30, \"near\": 3, \"far\": 2}",
         "b.json:1:102: error: camera: need 0 < near < far"},
        {"{\"views\": []}", "b.json:1:11: error: camera file: \"views\" must be a non-empty array of camera objects"},
        {"{\"width\": 64, \"height\": 32}",
         "b.json:1:1: error: camera: missing \"eye\" (3 numbers) or \"view\"/\"proj\" matrices"},
    };
    for (const Bad& b : bad) {
        auto j = parse_json(b.text, "b.json");
        REQUIRE(j.ok());
        auto r = parse_cameras(*j, "b.json");
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().to_string() == b.msg);
    }
}

TEST_CASE("render CLI: usage and data errors", "[raster][cli]") {
    facetex::test::TempDir tmp;
    facetex::test::write_text(tmp.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    facetex::test::write_text(tmp.file("bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    auto r = facetex::test::run_cli({"render", tmp.file("tri.obj")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("missing -o OUT.png") != std::string::npos);
    r = facetex::test::run_cli({"render", tmp.file("tri.obj"), "--shade", "toon", "-o", tmp.file("o.png")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("option --shade: expected unlit, color, flat or lambert") != std::string::npos);
    r = facetex::test::run_cli({"render", tmp.file("tri.obj"), "--camera", "yaw=10,roll=3", "-o", tmp.file("o.png")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("unknown key 'roll'") != std::string::npos);
    r = facetex::test::run_cli({"render", tmp.file("bad.obj"), "-o", tmp.file("o.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(tmp.file("bad.obj") + ":3:7: error: position index 7 is out of range: the file defines 2 positions") != std::string::npos);
    CHECK_FALSE(facetex::test::file_exists(tmp.file("o.png")));
    r = facetex::test::run_cli({"render", tmp.file("tri.obj"), "--camera-json", tmp.file("none.json"), "-o", tmp.file("o.png")});
    CHECK(r.exit_code == 1);
    CHECK_FALSE(facetex::test::file_exists(tmp.file("o.png")));
    r = facetex::test::run_cli({"render", tmp.file("tri.obj"), "--size", "33x17", "--shade", "flat", "--background",
                                "1,2,3", "--json", "-o", tmp.file("o.png")});
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("\"triangles\": 1") != std::string::npos);
    auto img = load_image(tmp.file("o.png"));
    REQUIRE(img.ok());
    CHECK(img->width == 33);
    CHECK(img->height == 17);
    CHECK(img->channels == 4);
    CHECK(int(img->pixel(0, 0)[2]) == 3);
    CHECK(int(img->pixel(0, 0)[3]) == 255);
    CHECK(tmp.list() == std::vector<std::string>{"bad.obj", "o.png", "tri.obj"});  // no temporaries left
}
