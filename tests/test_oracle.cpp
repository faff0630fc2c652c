// The GL variant (tools/gl: facetex-gl) and the oracle harness (facetex-oracle): command-line contracts and
// byte-exactness of --mode exact on small asymmetric scenes. GL work runs on Mesa llvmpipe
// (LIBGL_ALWAYS_SOFTWARE=1). When facetex-gl was not built (no EGL/OpenGL found) or no EGL display can be
// created the GL cases warn SKIP and return, except in CI (CI=true), where that is a failure
// (test::skip_unless_ci). Built only with FACETEX_BUILD_TOOLS (tests/CMakeLists.txt). The full suite is the
// CTest test oracle_llvmpipe (tools/gl/CMakeLists.txt).
#include <catch2/catch.hpp>

#include "test_support.hpp"

#include "scene.hpp"  // src/cli/scene (facetex_scene)

#include "facetex/camera.hpp"
#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace facetex;

namespace {

// The build folder: test executables are in build/tests, facetex-gl and facetex-oracle in build/.
std::string build_dir() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    std::string p = n > 0 ? std::string(buf, std::size_t(n)) : std::string("./x");
    p = p.substr(0, p.rfind('/'));
    return p.substr(0, p.rfind('/'));
}

struct Run {
    int code = -1;
    std::string out;  // stdout and stderr together
};

Run run(const std::string& exe, const std::vector<std::string>& args, const std::string& env = "") {
    std::string cmd = env + " LIBGL_ALWAYS_SOFTWARE=1 '" + build_dir() + "/" + exe + "'";
    for (const auto& a : args) cmd += " '" + a + "'";
    cmd += " 2>&1";
    Run r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = pclose(p);
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

bool gl_built() { return test::file_exists(build_dir() + "/facetex-gl"); }

// True when facetex-gl can create its context; otherwise test::skip_unless_ci (a failure in CI).
bool gl_or_skip(const test::TempDir& dir) {
    if (!gl_built()) {
        test::skip_unless_ci("facetex-gl not built (EGL/OpenGL not found: apt-get install libegl-dev libopengl-dev)");
        return false;
    }
    REQUIRE(write_obj(dir.path() + "/probe.obj", make_quad({0, 0, 0}, {1, 0, 0}, {0, 1, 0})).ok());
    const Run r = run("facetex-gl", {dir.path() + "/probe.obj", "--size", "3x2", "-o", dir.path() + "/probe.png"});
    if (r.code == 3) {
        test::skip_unless_ci("no EGL display / GL 4.5 core context: " + r.out);
        return false;
    }
    REQUIRE(r.code == 0);
    return true;
}

std::string slurp(const std::string& path) {
    auto b = read_file(path);
    REQUIRE(b);
    return std::string(b->begin(), b->end());
}

}  // namespace

TEST_CASE("facetex-gl: usage errors exit 2 with the reason", "[oracle]") {
    if (!gl_built()) {
        test::skip_unless_ci("facetex-gl not built (EGL/OpenGL not found)");
        return;
    }
    Run r = run("facetex-gl", {"mesh.obj"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: missing -o OUT.png") == 0);
    r = run("facetex-gl", {"--scene", "s.json", "--wrap", "clamp", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: --wrap cannot be given with --scene (the scene file holds it)") == 0);
    r = run("facetex-gl", {"mesh.obj", "--scene", "s.json", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: give either MESH.obj or --scene S.json, not both") == 0);
    r = run("facetex-gl", {"--scene", "s.json", "--lequal", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: --lequal cannot be given with --scene (the scene file holds it)") == 0);
    r = run("facetex-gl", {"mesh.obj", "--mode", "fast", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: option --mode: expected native or exact") == 0);
    r = run("facetex-gl", {"mesh.obj", "--size", "0x5", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: option --size: expected WxH, each 1..16384") == 0);
    r = run("facetex-gl", {"mesh.obj", "--bogus", "-o", "x.png"});
    CHECK(r.code == 2);
    CHECK(r.out.find("facetex-gl: unknown option --bogus") == 0);
}

TEST_CASE("facetex-gl: no EGL display exits 3 with a message", "[oracle]") {
    if (!gl_built()) {
        test::skip_unless_ci("facetex-gl not built (EGL/OpenGL not found)");
        return;
    }
    // glvnd finds no vendor library: eglInitialize fails whatever the machine has.
    const Run r = run("facetex-gl", {"m.obj", "-o", "x.png"}, "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json");
    CHECK(r.code == 3);
    CHECK(r.out.find("facetex-gl: egl: error: ") == 0);
}

TEST_CASE("facetex-gl: data errors exit 1 with file and reason", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    Run r = run("facetex-gl", {dir.path() + "/missing.obj", "-o", dir.path() + "/o.png"});
    CHECK(r.code == 1);
    CHECK(r.out.find(dir.path() + "/missing.obj") != std::string::npos);
    CHECK_FALSE(test::file_exists(dir.path() + "/o.png"));
    r = run("facetex-gl", {dir.path() + "/probe.obj", "--wireframe", "-o", dir.path() + "/o.png"});
    CHECK(r.code == 1);
    CHECK(r.out == dir.path() + "/probe.obj: error: gl: --mode native does not implement --wireframe\n");
    CHECK_FALSE(test::file_exists(dir.path() + "/o.png"));
}

TEST_CASE("facetex-gl --mode exact: same PNG and depth bytes as facetex render", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const std::string d = dir.path();
    Mesh s = make_uv_sphere(13, 9, 1.0f);  // odd tessellation: slivers at the poles, a seam
    append_mesh(s, make_quad({-1.5f, -1.2f, -0.4f}, {3.1f, 0.2f, 0.9f}, {0.1f, 2.3f, 0.0f}));
    REQUIRE(write_obj(d + "/s.obj", s).ok());
    REQUIRE(save_png(d + "/t.png", make_gradient_texture(19, 7).view()).ok());
    struct Case {
        std::vector<std::string> opts;
    };
    const std::vector<Case> cases = {
        {{"--filter", "bilinear", "--wrap", "mirror", "--camera", "yaw=21,pitch=-33", "--size", "37x23"}},
        {{"--filter", "nearest", "--wrap", "clamp", "--cull", "back", "--camera", "yaw=-70,pitch=12,fov=50", "--size", "29x41"}},
        {{"--shade", "color", "--lequal", "--background", "1,2,3,4", "--camera", "yaw=5,pitch=80,dist=1.3", "--size", "31x31"}},
        {{"--wireframe", "--cull", "front", "--camera", "yaw=140,pitch=-5", "--size", "43x27"}},
        {{"--shade", "lambert", "--light", "0.2,-1,0.7", "--camera", "yaw=33,pitch=-21", "--size", "35x47"}},
    };
    for (const Case& c : cases) {
        std::vector<std::string> a = {d + "/s.obj", "--texture", d + "/t.png"};
        a.insert(a.end(), c.opts.begin(), c.opts.end());
        std::vector<std::string> cpu = a, gl = a;
        cpu.insert(cpu.begin(), "render");
        cpu.insert(cpu.end(), {"-o", d + "/cpu.png", "--depth", d + "/cpu.pfm"});
        gl.insert(gl.end(), {"--mode", "exact", "-o", d + "/gl.png", "--depth", d + "/gl.pfm"});
        const Run rc = run("facetex", cpu);
        REQUIRE(rc.code == 0);
        const Run rg = run("facetex-gl", gl);
        INFO(rg.out);
        REQUIRE(rg.code == 0);
        CHECK(slurp(d + "/cpu.png") == slurp(d + "/gl.png"));
        CHECK(slurp(d + "/cpu.pfm") == slurp(d + "/gl.pfm"));
    }
}

TEST_CASE("facetex-gl --mode exact: mipmaps - sRGB - blending give facetex render's bytes", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const std::string d = dir.path();
    // A receding floor (minified far away: every mip level used), and two overlapping quads of one mesh for
    // blending in triangle order; a 37x23 texture with alpha.
    Mesh floor = make_quad({-20, 0, 10}, {40, 0, 0}, {0, 0, -200});
    for (glm::vec3& t : floor.texcoords) {
        t.x *= 10.0f;
        t.y *= 50.0f;
    }
    REQUIRE(write_obj(d + "/floor.obj", floor).ok());
    Mesh quads = make_quad({-1.0f, -0.8f, 0.0f}, {1.5f, 0.1f, 0.0f}, {0.0f, 1.3f, 0.0f});
    append_mesh(quads, make_quad({-0.4f, -0.3f, 0.2f}, {1.4f, 0.0f, 0.1f}, {0.2f, 1.2f, 0.0f}));
    REQUIRE(write_obj(d + "/quads.obj", quads).ok());
    Image tex(37, 23, 4);
    for (int j = 0; j < 23; ++j)
        for (int i = 0; i < 37; ++i) {
            std::uint8_t* p = &tex.data[(std::size_t(j) * 37 + std::size_t(i)) * 4];
            p[0] = std::uint8_t((i * 7 + j * 3) % 256);
            p[1] = std::uint8_t((i * i + 5 * j) % 256);
            p[2] = std::uint8_t((255 - i * 6) & 255);
            p[3] = std::uint8_t(90 + ((i + j) % 3) * 70);
        }
    REQUIRE(save_png(d + "/t.png", tex.view()).ok());
    const std::string cam = "--camera-json";
    REQUIRE(write_file_atomic(d + "/cam.json",
                              std::string("{\"width\": 53, \"height\": 37, \"eye\": [0.3, 1, 2], \"target\": [0, 0.1, -3], "
                                          "\"fovy_deg\": 50, \"near\": 0.5, \"far\": 250}")).ok());
    const std::vector<std::vector<std::string>> cases = {
        {"floor.obj", "--filter", "trilinear", cam, d + "/cam.json"},
        {"floor.obj", "--filter", "nearest-mipmap-nearest", "--wrap", "mirror", cam, d + "/cam.json"},
        {"floor.obj", "--filter", "linear-mipmap-nearest", "--lod-bias", "-0.75", cam, d + "/cam.json"},
        {"floor.obj", "--filter", "nearest-mipmap-linear", "--min-lod", "0.5", "--max-lod", "3.25", cam, d + "/cam.json"},
        {"floor.obj", "--filter", "trilinear", "--srgb", "both", "--shade", "lambert", "--light", "0.3,1,0.2", cam,
         d + "/cam.json"},
        {"floor.obj", "--srgb", "texture", cam, d + "/cam.json"},
        {"quads.obj", "--blend", "alpha", "--background", "30,40,50,255", "--size", "41x29", "--camera", "yaw=10,pitch=5"},
        {"quads.obj", "--blend", "alpha", "--srgb", "target", "--shade", "flat", "--color", "250,10,100,120", "--lequal",
         "--size", "41x29", "--camera", "yaw=-20,pitch=5"},
    };
    for (const auto& c : cases) {
        std::vector<std::string> a = {d + "/" + c[0], "--texture", d + "/t.png"};
        a.insert(a.end(), c.begin() + 1, c.end());
        std::vector<std::string> cpu = a, gl = a;
        cpu.insert(cpu.begin(), "render");
        cpu.insert(cpu.end(), {"-o", d + "/cpu.png", "--depth", d + "/cpu.pfm"});
        gl.insert(gl.end(), {"--mode", "exact", "-o", d + "/gl.png", "--depth", d + "/gl.pfm"});
        const Run rc = run("facetex", cpu);
        INFO(rc.out);
        REQUIRE(rc.code == 0);
        const Run rg = run("facetex-gl", gl);
        INFO(rg.out);
        REQUIRE(rg.code == 0);
        CHECK(slurp(d + "/cpu.png") == slurp(d + "/gl.png"));
        CHECK(slurp(d + "/cpu.pfm") == slurp(d + "/gl.pfm"));
    }
}

TEST_CASE("facetex-gl --self-test: the exact shaders' int64->float / 1/x / a/b / sqrt are correctly rounded", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const Run r = run("facetex-gl", {"--self-test"});
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("self-test: 200000 inputs; int64->float 0 wrong; 1/x 0 wrong; a/b 0 wrong; sqrt 0 wrong; | ") == 0);
    CHECK(run("facetex-gl", {"--self-test", "x.obj"}).code == 2);
}

TEST_CASE("facetex-oracle: scene list - usage errors - skip code", "[oracle]") {
    if (!test::file_exists(build_dir() + "/facetex-oracle")) {
        test::skip_unless_ci("facetex-oracle not built (EGL/OpenGL not found)");
        return;
    }
    test::TempDir dir;
    Run r = run("facetex-oracle", {"--work", dir.path(), "--data", dir.path() + "/none", "--list"});
    CHECK(r.code == 0);
    CHECK(r.out ==
          "grid_shared_edges\nslivers\nnear_plane\nnear_plane_bilinear\nguard_band\nmagnify\nmagnify_nearest\nminify\n"
          "wrap_repeat_nearest\nwrap_repeat_bilinear\nwrap_clamp_nearest\nwrap_clamp_bilinear\nwrap_mirror_nearest\n"
          "wrap_mirror_bilinear\nsphere_cull_back\nsphere_cull_front_lequal\ndepth_crossing\nflat_color\nwireframe\n"
          "sphere_lambert\nlambert_face_normals\nmip_trilinear\nmip_nearest_nearest\nmip_linear_nearest_bias\n"
          "mip_nearest_linear_clamp\nmip_trilinear_bias\nsrgb_texture\nsrgb_target\nsrgb_both_lambert\ndraws_models\n"
          "draws_materials\ndraws_lambert_model\nblend_draws\nblend_draws_srgb\nmaterials_mip_srgb\n");
    r = run("facetex-oracle", {"--work", dir.path(), "--scene", "nope"});
    CHECK(r.code == 2);
    CHECK(r.out == "facetex-oracle: unknown scene 'nope' (see --list)\n");
    r = run("facetex-oracle", {"--modes", "both"});
    CHECK(r.code == 2);
    r = run("facetex-oracle", {"--work", dir.path(), "--gl", "/nonexistent/facetex-gl"});
    CHECK(r.code == 77);
    CHECK(r.out.find("facetex-oracle: SKIP: the GL variant cannot run here (/nonexistent/facetex-gl)") == 0);
}

TEST_CASE("facetex-oracle: one scene - both modes - table written", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const std::string t = dir.path() + "/t.tsv";
    const Run r = run("facetex-oracle", {"--work", dir.path() + "/w", "--scene", "wrap_mirror_bilinear", "--table", t});
    INFO(r.out);
    CHECK(r.code == 0);
    const std::string tsv = slurp(t);
    CHECK(tsv.find("\nwrap_mirror_bilinear\texact\t3125\t0\t0\t0\t-\t-\t-\t-\t0\tinf\t0\tpass\n") != std::string::npos);
    CHECK(tsv.find("\nwrap_mirror_bilinear\tnative\t3125\t0\t") != std::string::npos);
    CHECK(tsv.find("\tpass\n", tsv.find("\nwrap_mirror_bilinear\tnative\t")) != std::string::npos);
}

// The precision interval must not be a blanket: a native port that samples with another wrap mode, another
// filter or a slightly different light has pixels outside it; one that differs only below the 8-bit
// resolution does not.
TEST_CASE("facetex-oracle: the native verdict catches a port that renders something else", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    struct Case {
        const char* scene;
        std::vector<std::string> gl;
        bool pass;
    };
    const std::vector<Case> cases = {
        {"wrap_repeat_bilinear", {"--wrap", "mirror"}, false},
        {"wrap_repeat_nearest", {"--wrap", "clamp"}, false},
        {"magnify", {"--filter", "nearest"}, false},
        {"sphere_lambert", {"--light", "1,1,2.1"}, false},
        {"slivers", {"--shade", "flat"}, false},
        {"sphere_lambert", {"--light", "1,1,2.02"}, true},  // |Δfactor| < 0.7·0.006: below one 8-bit step
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = {"--work", dir.path() + "/w", "--modes", "native", "--scene", c.scene,
                                         "--table", dir.path() + "/t.tsv"};
        for (const auto& g : c.gl) args.insert(args.end(), {"--gl-arg", g});
        const Run r = run("facetex-oracle", args);
        INFO(c.scene << " " << c.gl[0] << " " << c.gl[1] << "\n" << r.out);
        CHECK(r.code == (c.pass ? 0 : 1));
        // The row: scene, mode, covered, coverage_mismatch, max_diff, over_1, outside_interval, ...
        const std::string tsv = slurp(dir.path() + "/t.tsv");
        const std::size_t row = tsv.find(std::string("\n") + c.scene + "\tnative\t");
        REQUIRE(row != std::string::npos);
        std::vector<std::string> f;
        for (std::size_t p = row + 1, e; f.size() < 14; p = e + 1) {
            e = tsv.find_first_of("\t\n", p);
            f.push_back(tsv.substr(p, e - p));
        }
        CHECK(f[3] == "0");  // same geometry: coverage still identical
        CHECK((f[6] == "0") == c.pass);
        CHECK(f[13] == (c.pass ? "pass" : "FAIL"));
    }
}

// --expect against a table of another driver compares nothing: a note without --require-match, a failure
// with it (as CTest's oracle_llvmpipe runs it); against its own table it passes, and a changed row fails.
TEST_CASE("facetex-oracle --expect: another GL_RENDERER is not compared - a failure under --require-match", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const std::string t = dir.path() + "/t.tsv";
    const std::vector<std::string> base = {"--work", dir.path() + "/w", "--scene", "wrap_mirror_bilinear"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        return run("facetex-oracle", a);
    };
    Run r = with({"--table", t});
    REQUIRE(r.code == 0);
    const std::string own = slurp(t);
    r = with({"--expect", t, "--require-match"});
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("facetex-oracle: 2 rows compared with " + t + ", 0 differ, 0 with other native statistics "
                     "only, 0 without a reference row, 0 reference rows not run\n") != std::string::npos);
    // Another renderer: the same rows, but not comparable.
    std::string other = own;
    const std::size_t g = other.find("# GL_RENDERER\t");
    REQUIRE(g != std::string::npos);
    other.replace(g, other.find('\n', g) - g, "# GL_RENDERER\tSome GPU 1.0");
    test::write_text(dir.path() + "/other.tsv", other);
    r = with({"--expect", dir.path() + "/other.tsv"});
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("facetex-oracle: not compared: " + dir.path() + "/other.tsv was made with GL_RENDERER 'Some GPU "
                     "1.0'") != std::string::npos);
    r = with({"--expect", dir.path() + "/other.tsv", "--require-match"});
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("(--require-match: FAIL)") != std::string::npos);
    // The same renderer, one value changed: the row differs.
    std::string changed = own;
    const std::size_t row = changed.find("\nwrap_mirror_bilinear\texact\t3125\t");
    REQUIRE(row != std::string::npos);
    changed.replace(row, std::strlen("\nwrap_mirror_bilinear\texact\t3125\t"), "\nwrap_mirror_bilinear\texact\t3126\t");
    test::write_text(dir.path() + "/changed.tsv", changed);
    r = with({"--expect", dir.path() + "/changed.tsv", "--require-match"});
    CHECK(r.code == 1);
    CHECK(r.out.find("row differs") != std::string::npos);
    // A native row's statistics (here psnr_db, column 12) may differ with a note: llvmpipe's JIT emits other code
    // for another host CPU. Its verdict columns may not (here outside_interval, column 7).
    auto native_field = [&](int column, const std::string& value) {
        std::string x = own;
        const std::size_t at = x.find("\nwrap_mirror_bilinear\tnative\t");
        REQUIRE(at != std::string::npos);
        std::size_t p = at + 1;
        for (int c = 1; c < column; ++c) p = x.find('\t', p) + 1;
        x.replace(p, x.find_first_of("\t\n", p) - p, value);
        return x;
    };
    test::write_text(dir.path() + "/stats.tsv", native_field(12, "12.34"));
    r = with({"--expect", dir.path() + "/stats.tsv", "--require-match"});
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("native statistics differ (note: this host's driver code; the verdict columns are equal)") !=
          std::string::npos);
    CHECK(r.out.find(", 0 differ, 1 with other native statistics only,") != std::string::npos);
    test::write_text(dir.path() + "/verdict.tsv", native_field(7, "5"));
    r = with({"--expect", dir.path() + "/verdict.tsv", "--require-match"});
    CHECK(r.code == 1);
    CHECK(r.out.find("row differs") != std::string::npos);
    // A reference without this run's rows compares nothing.
    test::write_text(dir.path() + "/empty.tsv", own.substr(0, own.find("\nwrap_mirror_bilinear\t") + 1));
    r = with({"--expect", dir.path() + "/empty.tsv"});
    CHECK(r.code == 0);
    r = with({"--expect", dir.path() + "/empty.tsv", "--require-match"});
    CHECK(r.code == 1);
    CHECK(r.out.find("no reference row for wrap_mirror_bilinear\texact") != std::string::npos);
    // --require-match needs --expect; with no GL context it fails instead of exiting 77.
    CHECK(run("facetex-oracle", {"--work", dir.path() + "/w", "--require-match"}).code == 2);
    r = run("facetex-oracle", {"--work", dir.path() + "/w", "--gl", "/nonexistent/facetex-gl", "--expect", t,
                               "--require-match"});
    CHECK(r.code == 1);
    CHECK(r.out.find("facetex-oracle: FAIL (--require-match: nothing compared): the GL variant cannot run here") == 0);
}

// Issue 18 item 6 on a real pipeline: facetex-gl's native mode (llvmpipe's own vertex stage, clipping,
// interpolation and texture units) renders scene files with a typical port mistake each, and `facetex verify`
// against the correct scene must fail on every one, while the correct scene and the same scene drawn in GPU
// order (model matrix folded into the view, mesh untransformed) pass. tests/test_scene.cpp injects the same
// mistakes through the CPU renderer, so the check also runs without EGL.
// The mistakes of the GPU features (LOD bias +1, a missing sRGB decode, blending in the wrong order) are the
// next test case.
TEST_CASE("facetex verify: facetex-gl native with each port mistake fails and without passes", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    Mesh q = make_quad({-1.0f, -1.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f});
    q.texcoords = {{-1.25f, -0.6f, 0.0f}, {2.75f, -0.6f, 0.0f}, {2.75f, 1.9f, 0.0f}, {-1.25f, 1.9f, 0.0f}};
    REQUIRE(write_obj(dir.path() + "/tile.obj", q));
    for (auto& t : q.texcoords) t.y = 1.0f - t.y;
    REQUIRE(write_obj(dir.path() + "/tile_vflip.obj", q));
    Image t(13, 11, 4);
    std::uint32_t s = 7;
    for (auto& b : t.data) b = static_cast<std::uint8_t>((s = s * 1664525u + 1013904223u) >> 24);
    for (std::size_t i = 3; i < t.data.size(); i += 4) t.data[i] = 255;
    REQUIRE(save_png(dir.path() + "/noise.png", t.view()));
    const std::string model = "[0.9, 0.25, 0, 0, -0.25, 0.9, 0, 0, 0, 0, 1, 0, 0.15, -0.1, 0, 1]";
    auto scene_text = [&](const std::string& mesh, const std::string& extra) {
        return "{\"mesh\": \"" + mesh + "\", \"texture\": \"noise.png\", " + extra + "\"size\": [73, 55]}";
    };
    const std::string good = dir.path() + "/good.json";
    test::write_text(good, scene_text("tile.obj", "\"model\": " + model + ", \"orbit\": {\"yaw\": -13, \"pitch\": 7, \"dist\": 3.5}, "));
    auto ls = scene::open_scene(good);
    REQUIRE(ls);
    // Cameras for the GPU-order render, the half-pixel offset and the transposed model (the mesh untransformed).
    auto camera_scene = [&](const std::string& name, const glm::mat4& view, const glm::mat4& proj) {
        Camera c = ls->camera;
        c.has_pose = false;
        c.view = view;
        c.proj = proj;
        test::write_text(dir.path() + "/" + name, scene_text("tile.obj", "\"camera\": " + camera_to_json(c) + ", "));
    };
    const glm::mat4 M = ls->spec.draws[0].model;
    camera_scene("gpu_order.json", mat_mul(ls->camera.view, M), ls->camera.proj);
    camera_scene("transposed.json", mat_mul(ls->camera.view, glm::transpose(M)), ls->camera.proj);
    glm::mat4 half = ls->camera.proj;
    for (int c = 0; c < 4; ++c) half[c][0] += half[c][3] / 73.0f;  // half a pixel to the right
    camera_scene("half_pixel.json", mat_mul(ls->camera.view, M), half);
    test::write_text(dir.path() + "/vflip.json", scene_text("tile_vflip.obj", "\"model\": " + model +
                                                            ", \"orbit\": {\"yaw\": -13, \"pitch\": 7, \"dist\": 3.5}, "));
    test::write_text(dir.path() + "/clamp.json", scene_text("tile.obj", "\"model\": " + model +
                                                            ", \"orbit\": {\"yaw\": -13, \"pitch\": 7, \"dist\": 3.5}, \"wrap\": \"clamp\", "));
    struct Case {
        const char* scene;
        bool pass;
    };
    for (const Case& c : {Case{"good.json", true}, Case{"gpu_order.json", true}, Case{"vflip.json", false},
                          Case{"half_pixel.json", false}, Case{"clamp.json", false}, Case{"transposed.json", false}}) {
        const std::string png = dir.path() + "/" + c.scene + ".png";
        const Run g = run("facetex-gl", {"--scene", dir.path() + "/" + c.scene, "--mode", "native", "-o", png});
        INFO(c.scene << ": " << g.out);
        REQUIRE(g.code == 0);
        const auto v = test::run_cli({"verify", good, png, "--json"});
        INFO(v.out << v.err);
        CHECK(v.exit_code == (c.pass ? 0 : 1));
        auto j = parse_json(v.out);
        REQUIRE(j);
        CHECK((j->find("failing")->as_number() == 0) == c.pass);
    }
}

// Issue 18 item 6, the GPU features (SPEC.md §5.11-5.13) on llvmpipe: the exported suite scenes rendered by
// facetex-gl's native mode pass `facetex verify`; the same scene files with LOD bias +1 (mip_trilinear), the
// sRGB texture read as linear (srgb_texture: "srgb" none) and the draws blended in reverse order
// (blend_draws) each fail it.
TEST_CASE("facetex verify: facetex-gl native with LOD bias +1 - no sRGB decode - reversed blending fails", "[oracle]") {
    test::TempDir dir;
    if (!gl_or_skip(dir)) return;
    const std::string out = dir.path() + "/s";
    REQUIRE(test::run_cli({"scenes", "export", out, "--scene", "mip_trilinear", "--scene", "srgb_texture", "--scene",
                           "blend_draws"}).exit_code == 0);
    auto edit = [&](const std::string& name, const std::string& from, const std::string& to) {
        std::string t = slurp(out + "/" + name + "/scene.json");
        const std::size_t p = t.find(from);
        REQUIRE(p != std::string::npos);
        t.replace(p, from.size(), to);
        test::write_text(out + "/" + name + "/mistake.json", t);
    };
    edit("mip_trilinear", "\"filter\": \"trilinear\",", "\"filter\": \"trilinear\",\n  \"lod_bias\": 1,");
    edit("srgb_texture", "\"srgb\": \"texture\",", "\"srgb\": \"none\",");
    {
        auto spec = scene::load_scene(out + "/blend_draws/scene.json");
        REQUIRE(spec);
        std::reverse(spec->draws.begin(), spec->draws.end());
        std::vector<std::string> meshes, textures;
        for (const auto& dr : spec->draws) {
            meshes.push_back(dr.mesh.substr(dr.mesh.rfind('/') + 1));
            textures.push_back(dr.texture->substr(dr.texture->rfind('/') + 1));
        }
        test::write_text(out + "/blend_draws/mistake.json", scene::scene_to_json(*spec, meshes, textures));
    }
    for (const char* name : {"mip_trilinear", "srgb_texture", "blend_draws"}) {
        const std::string sd = out + "/" + name;
        for (const char* file : {"scene.json", "mistake.json"}) {
            const bool good = std::strcmp(file, "scene.json") == 0;
            const Run g = run("facetex-gl", {"--scene", sd + "/" + file, "--mode", "native", "-o", sd + "/gl.png"});
            INFO(name << " " << file << ": " << g.out);
            REQUIRE(g.code == 0);
            const auto v = test::run_cli({"verify", sd + "/scene.json", sd + "/gl.png", "--json"});
            INFO(v.out << v.err);
            CHECK(v.exit_code == (good ? 0 : 1));
            auto j = parse_json(v.out);
            REQUIRE(j);
            if (good) CHECK(j->find("failing")->as_number() == 0);
            else CHECK(j->find("failing")->as_number() > 100);
        }
    }
}
