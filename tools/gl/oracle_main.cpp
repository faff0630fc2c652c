// facetex-oracle — the oracle harness (SPEC.md §7): renders a suite of scenes with the CPU oracle
// (`facetex render`) and the GL variant (`facetex-gl --mode exact|native`), compares them and prints a table.
//
//   facetex-oracle [--facetex PATH] [--gl PATH] [--data DIR] [--work DIR] [--modes exact,native]
//                  [--scene NAME]... [--gl-arg ARG]... [--table OUT.tsv] [--expect REF.tsv [--require-match]]
//                  [--list]
//
// Per scene and mode: coverage mismatches (pixels covered — alpha ≠ 0 — in one image and not the other),
// max channel difference over pixels covered by both, pixels beyond ±1, pixels outside the precision
// interval, the interval's largest half-width and the smallest position precision that would pass, pixels
// differing and PSNR (from `facetex compare --json`, over all pixels), depth max difference over pixels
// covered by both. Verdict:
//   exact  — the PNG files and the PFM depth files must be identical byte for byte;
//   native — coverage mismatches 0, and 0 covered pixels outside ±1 of the oracle's own texture lookups
//            (or interpolated colour) over the coordinate neighbourhood its stated precision allows
//            (kNativeTolerance, SPEC.md §7.4).
// Before the scenes (exact mode) it runs `facetex-gl --self-test` (the shader arithmetic, bit for bit).
// --expect REF.tsv compares the rows with a reference table made with the same GL_RENDERER and GL_VERSION;
// with another driver it says "not compared", which --require-match (used by CTest) makes a failure, as it
// does a row without a reference row, a reference row the full suite did not produce, and a machine where
// the GL variant cannot run.
// Exit: 0 all pass, 1 a comparison failed or a tool failed, 2 usage error, 77 no EGL display / GL 4.5 context
// (the CTest skip code; the message says why; 1 under --require-match).
#include "facetex/camera.hpp"
#include "facetex/detmath.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <vector>

extern char** environ;

namespace {

using namespace facetex;

constexpr const char* kUsage =
    "usage: facetex-oracle [--facetex PATH] [--gl PATH] [--data DIR] [--work DIR] [--modes exact,native]\n"
    "                      [--scene NAME]... [--gl-arg ARG]... [--table OUT.tsv] [--expect REF.tsv [--require-match]]\n"
    "                      [--list]\n\n"
    "Renders every scene of the suite with `facetex render` (the CPU oracle) and `facetex-gl` (the GL variant,\n"
    "--mode exact and --mode native), compares them and prints one row per scene and mode. Procedural scenes\n"
    "(shared edges, slivers, near-plane crossings, guard band, magnified and minified textures, every wrap mode\n"
    "with both filters, culling, depth, vertex colour, wireframe, Lambert) are written into --work (default a\n"
    "fresh folder under $TMPDIR); the spot cow and the Lee Perry-Smith head are added when --data (default\n"
    "$FACETEX_SHARED_DATA) holds them.\n"
    "  --facetex, --gl  the two executables (default: next to facetex-oracle)\n"
    "  --table          also write the table as TSV, headed by the GL renderer and version\n"
    "  --expect         compare the rows with REF.tsv (reference/gl-llvmpipe.tsv) when it names the same\n"
    "                   GL_RENDERER and GL_VERSION; any differing row fails; with another driver the rows are\n"
    "                   \"not compared\" (a note, exit status unchanged)\n"
    "  --require-match  with --expect: fail unless the rows were compared: another GL_RENDERER or GL_VERSION, a\n"
    "                   row missing on either side (the reference's rows only for the full suite) or no GL\n"
    "                   context (instead of exit 77) fail\n"
    "  --gl-arg         one more argument for facetex-gl in native mode, after the scene's (repeatable; the\n"
    "                   last value of an option wins): checks that the verdict catches a port that renders\n"
    "                   something else, e.g. --gl-arg --wrap --gl-arg clamp\n"
    "Verdicts: `facetex-gl --self-test` must pass; exact must give identical PNG and depth bytes; native must\n"
    "have 0 coverage mismatches and 0 covered pixels outside +-1 of the interval of the oracle's own texture\n"
    "lookups over the texel neighbourhood the stated coordinate precision allows: per axis 2^-9 px times the\n"
    "oracle's derivatives, 2^-20 relative and 2^-8 texel (vertex colour and Lambert likewise; SPEC.md section\n"
    "7.4). Exit 0 all pass, 1 any failure, 2 usage, 77 no EGL display or GL 4.5 context (skip; 1 under\n"
    "--require-match).\n";

struct Scene {
    std::string name;
    std::vector<std::string> args;  // render options after MESH.obj, without -o/--depth
    bool exact = true, native = true;
};

// ---------------------------------------------------------------------------------------------------------
// The native verdict (SPEC.md §7.4), in the manner of dEQP's texture-lookup verifier (tcuTexLookupVerifier:
// a result is valid when some lookup at a coordinate within the stated coordinate precision explains it).
//
// A port's fragment stage sees texture coordinates that differ from the oracle's for two reasons:
//  (1) position: the oracle interpolates from vertices snapped to 1/256 px, an ordinary pipeline from its own
//      (llvmpipe: unsnapped binary32) window positions. Inside a triangle covered by both, the port's
//      attribute at p is the oracle's at a point p' with |p' − p| ≤ eps per axis (the affine map between the
//      two triangles moves every interior point by a convex combination of the vertex moves), so an
//      attribute a moves by at most eps·(|∂a/∂x| + |∂a/∂y|), with the oracle's exact derivatives;
//      eps = kPosEps = 2^-9 px, half a snapping step (a snapped vertex is within 2^-9 px of the float one);
//  (2) arithmetic: binary32 plane equations and the division by the interpolated 1/w: kCoordBits = 20
//      accurate bits of the coordinate (relative 2^-20 of max(|a|, 1); dEQP's coordBits for interpolated
//      texture coordinates), plus kUvwSteps = 1 step of the 8 fractional texel bits (2^-8 texel: rounding the
//      texel coordinate to the weight grid flips one step for any tiny difference; dEQP's uvwBits).
// Per axis, in units of 1/256 texel: delta = 256·size·(eps·(|∂u/∂x| + |∂u/∂y|) + 2^-20·max(|u|, 1)) + 1.
// The oracle's own lookups (sample_fixed: same wrap, filter, 8-bit weights) over every fixed-point texel
// coordinate of [S − delta, S + delta] × [T − delta, T + delta] give per channel an interval [lo, hi]; the
// native value must lie in [lo − 1, hi + 1] (±1: the port's float filter and its float → UNORM8 rounding).
// Lambert multiplies by a factor whose normal moves by the same rule (|Δ(n̂·l)| ≤ |Δn| / |n|); vertex
// colour: the interpolated colour ± its own delta (×255); flat colour: ±1. Coverage: exactly equal.
constexpr double kPosEps = 1.0 / 512.0;
constexpr int kCoordBits = 20;
constexpr int kUvwSteps = 1;
constexpr const char* kNativeTolerance =
    "native: coverage mismatches 0; every covered pixel within +-1 of the oracle's lookups over its texcoord "
    "neighbourhood (position 2^-9 px x oracle derivatives, 2^-20 relative, 2^-8 texel; SPEC.md 7.4)";

// Deterministic jitter in [−1, 1) (a 32-bit LCG; no <random>, whose distributions are not portable).
struct Lcg {
    std::uint32_t s;
    float next() {
        s = s * 1664525u + 1013904223u;
        return static_cast<float>(static_cast<double>(s >> 8) / 8388608.0 - 1.0);
    }
};

bool must(const Status& st) {
    if (!st) std::fprintf(stderr, "facetex-oracle: %s\n", st.error().to_string().c_str());
    return bool(st);
}

Mesh grid_mesh(int nx, int ny, float jitter, std::uint32_t seed) {
    Mesh m;
    Lcg r{seed};
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            const bool border = i == 0 || j == 0 || i == nx || j == ny;
            const float jx = border ? 0.0f : jitter * r.next(), jy = border ? 0.0f : jitter * r.next();
            const float x = -1.0f + 2.0f * (float(i) + jx) / float(nx), y = -1.0f + 2.0f * (float(j) + jy) / float(ny);
            m.positions.emplace_back(x, y, 0.15f * r.next());
            m.texcoords.emplace_back((x + 1.0f) * 0.5f, (y + 1.0f) * 0.5f, 0.0f);
        }
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Index a = Index(j * (nx + 1) + i), b = a + 1, c = a + Index(nx + 1) + 1, d = a + Index(nx + 1);
            const bool flip = ((i + j) & 1) != 0;  // alternate diagonals
            const Index t0[3] = {a, b, flip ? d : c}, t1[3] = {flip ? b : a, c, d};
            for (const Index* t : {t0, t1}) {
                Triangle tri;
                for (int k = 0; k < 3; ++k) tri.p[k] = tri.t[k] = t[k];
                m.triangles.push_back(tri);
            }
        }
    return m;
}

void set_quad_uv(Mesh& q, float u0, float v0, float u1, float v1) {
    q.texcoords = {{u0, v0, 0.0f}, {u1, v0, 0.0f}, {u1, v1, 0.0f}, {u0, v1, 0.0f}};
}

Status write_scene_files(const std::string& dir, std::vector<Scene>& suite, const std::string& data) {
    Status st;
    auto file = [&](const std::string& n) { return dir + "/" + n; };
    // Textures (odd sizes).
    if (!(st = save_png(file("grad37x29.png"), make_gradient_texture(37, 29).view()))) return st;
    if (!(st = save_png(file("grad64x48.png"), make_gradient_texture(64, 48).view()))) return st;
    if (!(st = save_png(file("checker64.png"), make_checkerboard(64, 64, 4, {230, 40, 30, 255}, {20, 60, 220, 255}).view()))) return st;
    if (!(st = save_png(file("checker509x383.png"), make_checkerboard(509, 383, 1, {255, 255, 255, 255}, {0, 0, 0, 255}).view()))) return st;
    {
        Image t(5, 3, 4);  // strong contrasts for magnification
        const std::uint8_t px[15][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}, {0, 255, 255},
                                        {255, 0, 255}, {255, 255, 255}, {0, 0, 0}, {128, 64, 32}, {32, 64, 128},
                                        {10, 200, 90}, {250, 130, 7}, {77, 77, 77}, {190, 20, 160}, {5, 250, 250}};
        for (int i = 0; i < 15; ++i) {
            for (int c = 0; c < 3; ++c) t.data[std::size_t(i) * 4 + std::size_t(c)] = px[i][c];
            t.data[std::size_t(i) * 4 + 3] = 255;
        }
        if (!(st = save_png(file("rgb5x3.png"), t.view()))) return st;
    }
    {
        Image t(13, 11, 4);
        Lcg r{7};
        for (auto& b : t.data) b = static_cast<std::uint8_t>((r.next() + 1.0f) * 127.9f);
        for (std::size_t i = 3; i < t.data.size(); i += 4) t.data[i] = 255;
        if (!(st = save_png(file("noise13x11.png"), t.view()))) return st;
    }
    // Meshes.
    if (!(st = write_obj(file("grid.obj"), grid_mesh(9, 7, 0.35f, 11)))) return st;
    {
        // Slivers: a fan around the centre whose angular steps shrink geometrically (down to ~0.01°), plus
        // needles one sub-pixel wide; vertex colours.
        Mesh m;
        m.positions.emplace_back(0.0f, 0.0f, 0.0f);
        m.colors.emplace_back(1.0f, 1.0f, 1.0f);
        double ang = 0.0, step = 40.0;
        const int n = 48;
        for (int i = 0; i <= n; ++i) {
            m.positions.emplace_back(static_cast<float>(0.95 * det_cos_deg(ang)), static_cast<float>(0.95 * det_sin_deg(ang)), 0.0f);
            m.colors.emplace_back(float(i % 3 == 0), float(i % 3 == 1), float(i % 3 == 2) * 0.5f + 0.25f);
            ang += step;
            step *= 0.82;
        }
        for (int i = 1; i <= n; ++i) {
            Triangle t;
            t.p[0] = 0;
            t.p[1] = Index(i);
            t.p[2] = Index(i + 1);
            m.triangles.push_back(t);
        }
        for (int k = 0; k < 6; ++k) {  // needles
            const Index b = Index(m.positions.size());
            const float y = -0.9f + 0.07f * float(k), w = 0.0005f * float(k + 1);
            m.positions.emplace_back(-0.95f, y, 0.0f);
            m.positions.emplace_back(0.95f, y + w, 0.0f);
            m.positions.emplace_back(0.95f, y + 2.0f * w + 0.004f, 0.0f);
            for (int c = 0; c < 3; ++c) m.colors.emplace_back(0.9f, 0.5f, float(c) * 0.4f);
            Triangle t;
            t.p[0] = b;
            t.p[1] = b + 1;
            t.p[2] = b + 2;
            m.triangles.push_back(t);
        }
        if (!(st = write_obj(file("slivers.obj"), m))) return st;
    }
    {
        // Ground plane 20 × 20 around and behind the camera: many triangles cross the near plane.
        Mesh g = grid_mesh(8, 8, 0.0f, 3);
        for (auto& p : g.positions) p = glm::vec3(p.x * 10.0f, 0.0f, -p.y * 10.0f);
        for (auto& t : g.texcoords) t = glm::vec3(t.x * 8.0f, t.y * 8.0f, 0.0f);
        if (!(st = write_obj(file("ground.obj"), g))) return st;
        if (!(st = save_camera(file("near.json"), make_camera({0.3, 0.6, 2.0}, {0.0, 0.0, -6.0}, {0.0, 1.0, 0.0},
                                                              70.0, 0.25, 40.0, 160, 120))))
            return st;
    }
    {
        // Guard band: triangles reaching ~200 view widths outside the frustum on every side.
        Mesh m;
        m.positions = {{-400.0f, -3.0f, 0.0f}, {400.0f, -2.0f, 0.0f}, {0.2f, 500.0f, 0.0f},
                       {-0.5f, -0.5f, 0.1f}, {300.0f, 0.4f, 0.1f}, {-0.3f, -350.0f, 0.1f}};
        m.texcoords = {{0.0f, 0.0f, 0.0f}, {40.0f, 0.0f, 0.0f}, {20.0f, 50.0f, 0.0f},
                       {0.4f, 0.4f, 0.0f}, {30.0f, 0.5f, 0.0f}, {0.45f, -35.0f, 0.0f}};
        for (Index b : {Index(0), Index(3)}) {
            Triangle t;
            for (int k = 0; k < 3; ++k) t.p[k] = t.t[k] = b + Index(k);
            m.triangles.push_back(t);
        }
        if (!(st = write_obj(file("guard.obj"), m))) return st;
        if (!(st = save_camera(file("front.json"), make_camera({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0},
                                                               40.0, 0.5, 20.0, 117, 91))))
            return st;
    }
    {
        Mesh q = make_quad({-1.0f, -1.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f});
        if (!(st = write_obj(file("quad.obj"), q))) return st;
        set_quad_uv(q, -1.25f, -0.6f, 2.75f, 1.9f);
        if (!(st = write_obj(file("quad_wrap.obj"), q))) return st;
    }
    {
        Mesh s = make_uv_sphere(48, 32, 1.0f);
        if (!(st = write_obj(file("sphere.obj"), s))) return st;
        // Two interpenetrating tilted quads (depth test along the intersection line), vertex colours.
        Mesh a = make_quad({-1.0f, -0.8f, -0.5f}, {2.0f, 0.0f, 1.0f}, {0.0f, 1.6f, 0.0f});
        Mesh b = make_quad({-1.0f, -0.7f, 0.45f}, {2.0f, 0.0f, -0.9f}, {0.0f, 1.5f, 0.1f});
        a.colors = {{1, 0, 0}, {1, 1, 0}, {1, 0.5f, 0}, {0.5f, 0, 0}};
        b.colors = {{0, 0, 1}, {0, 1, 1}, {0, 0.5f, 1}, {0, 0, 0.5f}};
        append_mesh(a, b);
        if (!(st = write_obj(file("crossing.obj"), a))) return st;
    }

    auto add = [&](Scene s) { suite.push_back(std::move(s)); };
    add({"grid_shared_edges", {file("grid.obj"), "--texture", file("grad37x29.png"), "--camera", "yaw=23,pitch=-17",
                               "--size", "131x97"}});
    add({"slivers", {file("slivers.obj"), "--shade", "color", "--camera", "yaw=0,pitch=0", "--size", "123x89"}});
    add({"near_plane", {file("ground.obj"), "--texture", file("checker64.png"), "--filter", "nearest",
                        "--camera-json", file("near.json")}});
    add({"near_plane_bilinear", {file("ground.obj"), "--texture", file("checker64.png"), "--camera-json",
                                 file("near.json"), "--size", "97x131"}});
    add({"guard_band", {file("guard.obj"), "--texture", file("grad64x48.png"), "--camera-json", file("front.json")}});
    add({"magnify", {file("quad.obj"), "--texture", file("rgb5x3.png"), "--wrap", "clamp", "--camera",
                     "yaw=0,pitch=0,fov=40", "--size", "141x117"}});
    add({"magnify_nearest", {file("quad.obj"), "--texture", file("rgb5x3.png"), "--filter", "nearest", "--camera",
                             "yaw=9,pitch=4,fov=40", "--size", "141x117"}});
    add({"minify", {file("quad.obj"), "--texture", file("checker509x383.png"), "--camera", "yaw=31,pitch=12",
                     "--size", "67x53"}});
    for (const char* w : {"repeat", "clamp", "mirror"})
        for (const char* f : {"nearest", "bilinear"})
            add({std::string("wrap_") + w + "_" + f, {file("quad_wrap.obj"), "--texture", file("noise13x11.png"),
                                                       "--wrap", w, "--filter", f, "--camera", "yaw=-13,pitch=7",
                                                       "--size", "109x83"}});
    add({"sphere_cull_back", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--cull", "back", "--camera",
                              "yaw=30,pitch=20", "--size", "151x113"}});
    add({"sphere_cull_front_lequal", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--cull", "front",
                                      "--lequal", "--camera", "yaw=-50,pitch=-35", "--size", "113x151"}});
    add({"depth_crossing", {file("crossing.obj"), "--shade", "color", "--background", "10,20,30,0", "--camera",
                            "yaw=20,pitch=10", "--size", "127x101"}});
    add({"flat_color", {file("grid.obj"), "--shade", "flat", "--color", "90,180,45", "--camera", "yaw=-40,pitch=30",
                        "--size", "64x64"}});
    Scene wire{"wireframe", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--wireframe", "--camera",
                             "yaw=10,pitch=15", "--size", "160x120"}};
    wire.native = false;  // the native pipeline has no wireframe overlay
    add(wire);
    Scene lam{"sphere_lambert", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--shade", "lambert",
                                 "--light", "1,1,2", "--camera", "yaw=30,pitch=20", "--size", "151x113"}};
    add(lam);
    add({"lambert_face_normals", {file("grid.obj"), "--shade", "lambert", "--color", "250,120,40", "--light",
                                  "-0.3,0.5,1", "--cull", "back", "--camera", "yaw=-25,pitch=35", "--size", "89x71"}});
    if (!data.empty()) {
        struct stat sb;
        const std::string cow = data + "/meshes/spot/spot.obj";
        if (stat(cow.c_str(), &sb) == 0)
            add({"spot_cow", {cow, "--texture", data + "/meshes/spot/spot_texture_1024.png", "--cull", "back",
                              "--camera", "yaw=150,pitch=15", "--size", "256x256"}});
        const std::string lps = data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
        const std::string cams = data + "/captures/lps_lit/truth/truth_cameras.json";
        if (stat(lps.c_str(), &sb) == 0 && stat(cams.c_str(), &sb) == 0)
            add({"lps_head", {lps, "--texture", data + "/meshes/lee_perry_smith/Map-COL.jpg", "--camera-json", cams,
                              "--view", "30", "--size", "384x384"}});
    }
    return Status::success();
}

// Runs argv with stdout and stderr sent to `log`; returns the exit code (−1 when it could not run).
int run_tool(const std::vector<std::string>& argv, const std::string& log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, a[0], &fa, nullptr, a.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
    auto b = read_file(path);
    return b ? std::string(b->begin(), b->end()) : std::string();
}

// PFM (as encode_depth_pfm writes it: "Pf\nW H\n-1\n", rows bottom to top) → depth with row 0 = top.
bool read_pfm(const std::string& path, int W, int H, std::vector<float>& out) {
    const std::string s = slurp(path);
    std::size_t pos = 0;
    int lines = 0;
    while (pos < s.size() && lines < 3)
        if (s[pos++] == '\n') ++lines;
    if (lines < 3 || s.size() - pos != std::size_t(W) * std::size_t(H) * 4) return false;
    out.resize(std::size_t(W) * std::size_t(H));
    for (int r = 0; r < H; ++r)
        std::memcpy(&out[std::size_t(H - 1 - r) * std::size_t(W)], s.data() + pos + std::size_t(r) * std::size_t(W) * 4,
                    std::size_t(W) * 4);
    return true;
}

std::vector<std::string> lines_of(const std::string& s) {
    std::vector<std::string> out;
    for (std::size_t p = 0; p < s.size();) {
        std::size_t e = s.find('\n', p);
        if (e == std::string::npos) e = s.size();
        out.push_back(s.substr(p, e - p));
        p = e + 1;
    }
    return out;
}

// --expect FILE: when FILE was made with the same GL_RENDERER and GL_VERSION, every row present in both
// tables (keyed by scene and mode) must be identical; with another driver it prints "not compared". With
// `require` (--require-match) "not compared" is a failure, and so is a row of this run that FILE lacks and,
// when the whole suite ran (`full_suite`), a row of FILE this run lacks. Returns the number of failures.
int check_expected(const std::string& path, const std::string& tsv, bool require, bool full_suite) {
    const std::string ref = slurp(path);
    if (ref.empty()) {
        std::fprintf(stderr, "facetex-oracle: --expect %s: cannot read it\n", path.c_str());
        return 1;
    }
    const auto a = lines_of(ref), b = lines_of(tsv);
    auto header = [](const std::vector<std::string>& l, const char* key) {
        for (const auto& x : l)
            if (x.rfind(key, 0) == 0) return x.substr(std::min(x.size(), std::strlen(key) + 1));
        return std::string();
    };
    const std::string ra = header(a, "# GL_RENDERER"), rb = header(b, "# GL_RENDERER");
    const std::string va = header(a, "# GL_VERSION"), vb = header(b, "# GL_VERSION");
    if (ra != rb || va != vb) {
        std::printf("facetex-oracle: not compared: %s was made with GL_RENDERER '%s', GL_VERSION '%s'; this run has "
                    "'%s', '%s'%s\n",
                    path.c_str(), ra.c_str(), va.c_str(), rb.c_str(), vb.c_str(),
                    require ? " (--require-match: FAIL)" : " (note only; --require-match would fail)");
        return require ? 1 : 0;
    }
    auto key = [](const std::string& l) {
        const std::size_t t1 = l.find('\t');
        return t1 == std::string::npos ? l : l.substr(0, l.find('\t', t1 + 1));
    };
    auto is_row = [](const std::string& l) { return !l.empty() && l[0] != '#' && l.rfind("scene\t", 0) != 0; };
    int bad = 0, compared = 0, only_run = 0, only_ref = 0;
    for (const auto& lb : b) {
        if (!is_row(lb)) continue;
        bool found = false;
        for (const auto& la : a)
            if (is_row(la) && key(la) == key(lb)) {
                found = true;
                ++compared;
                if (la != lb) {
                    std::printf("facetex-oracle: %s: row differs\n  expected: %s\n  got:      %s\n", path.c_str(),
                                la.c_str(), lb.c_str());
                    ++bad;
                }
            }
        if (!found) {
            ++only_run;
            std::printf("facetex-oracle: %s: no reference row for %s\n", path.c_str(), key(lb).c_str());
        }
    }
    for (const auto& la : a) {
        if (!is_row(la)) continue;
        bool found = false;
        for (const auto& lb : b) found = found || (is_row(lb) && key(la) == key(lb));
        if (!found) {
            ++only_ref;
            if (full_suite) std::printf("facetex-oracle: %s: reference row %s not produced\n", path.c_str(), key(la).c_str());
        }
    }
    std::printf("facetex-oracle: %d rows compared with %s, %d differ, %d without a reference row, %d reference rows "
                "not run\n",
                compared, path.c_str(), bad, only_run, only_ref);
    if (require) {
        bad += only_run + (full_suite ? only_ref : 0);
        if (compared == 0) bad += 1;
    }
    return bad;
}

std::string fmt(double v, int d) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", d, v);
    return b;
}

// ---------------------------------------------------------------------------------------------------------
// The precision-interval verifier (kNativeTolerance).
// ---------------------------------------------------------------------------------------------------------

// The value of option `opt` in a scene's render arguments, or `def`.
std::string scene_option(const Scene& sc, const char* opt, const std::string& def) {
    for (std::size_t i = 0; i + 1 < sc.args.size(); ++i)
        if (sc.args[i] == opt) return sc.args[i + 1];
    return def;
}

// How the oracle shades a scene's pixels, read from the same options `facetex render` parses.
struct ShadeSetup {
    enum Kind { flat, texture, color, lambert_texture, lambert_flat } kind = flat;
    Texture tex;
    Sampler sampler;
    float base[3] = {200.0f, 200.0f, 200.0f};  // flat colour (--color)
    float lx = 0.0f, ly = 0.0f, lz = 1.0f;     // normalised light, as prepare_draw does
    float ambient = 0.3f, diffuse = 0.7f;
};

Result<ShadeSetup> shade_setup(const Scene& sc) {
    ShadeSetup s;
    const std::string shade = scene_option(sc, "--shade", "unlit"), texture = scene_option(sc, "--texture", "");
    const std::string col = scene_option(sc, "--color", ""), light = scene_option(sc, "--light", "");
    if (!col.empty()) {
        int r = 0, g = 0, b = 0;
        if (std::sscanf(col.c_str(), "%d,%d,%d", &r, &g, &b) != 3) return Error(sc.name + ": --color " + col);
        s.base[0] = float(r), s.base[1] = float(g), s.base[2] = float(b);
    }
    if (!light.empty()) {
        double x = 0, y = 0, z = 0;
        if (std::sscanf(light.c_str(), "%lf,%lf,%lf", &x, &y, &z) != 3) return Error(sc.name + ": --light " + light);
        s.lx = float(x), s.ly = float(y), s.lz = float(z);
    }
    const float len = std::sqrt(((s.lx * s.lx) + (s.ly * s.ly)) + (s.lz * s.lz));
    if (len > 0.0f) s.lx /= len, s.ly /= len, s.lz /= len;
    s.sampler.filter = scene_option(sc, "--filter", "bilinear") == "nearest" ? Filter::nearest : Filter::bilinear;
    const std::string w = scene_option(sc, "--wrap", "repeat");
    s.sampler.wrap = w == "clamp" ? Wrap::clamp : (w == "mirror" ? Wrap::mirror : Wrap::repeat);
    if (!texture.empty() && (shade == "unlit" || shade == "lambert")) {
        auto img = load_image(texture);
        if (!img) return img.error();
        s.tex = make_texture(img->view());
    }
    if (shade == "color") s.kind = ShadeSetup::color;
    else if (shade == "lambert") s.kind = texture.empty() ? ShadeSetup::lambert_flat : ShadeSetup::lambert_texture;
    else if (shade == "unlit" && !texture.empty()) s.kind = ShadeSetup::texture;
    else s.kind = ShadeSetup::flat;
    return s;
}

std::uint8_t sat8r(double x) {  // SPEC.md §5.7's sat8r on a wider value
    const double y = x + 0.5;
    if (!(y >= 0.0)) return 0;
    if (y >= 255.0) return 255;
    return static_cast<std::uint8_t>(y);
}

// Half-width of the neighbourhood of attribute j (channels j, 5 + j, 10 + j of an AttributeExport pixel) in
// the attribute's own units: eps·(|∂a/∂x| + |∂a/∂y|) + 2^-kCoordBits·max(|a|, 1).
double attr_delta(const float* a, int j, double eps) {
    return eps * (std::fabs(double(a[5 + j])) + std::fabs(double(a[10 + j]))) +
           std::ldexp(std::max(std::fabs(double(a[j])), 1.0), -kCoordBits);
}

// Per-channel [lo, hi] of the oracle's lookups at every fixed-point texel coordinate within ±dS, ±dT (1/256
// texel) of the oracle's own (u, v). Nearest visits each texel of the range once; bilinear visits every
// fixed-point coordinate, or — when the box holds more than 2^16 of them — takes the texels its footprint
// touches (a bilinear result lies between its four texels, so this only widens the interval).
void lookup_interval(const Texture& tex, const Sampler& smp, float u, float v, double dS, double dT, int lo[3],
                     int hi[3]) {
    const double sS = double(u * static_cast<float>(tex.width * 256)), sT = double(v * static_cast<float>(tex.height * 256));
    const double lim = 1073741824.0;
    auto cl = [&](double x) { return std::min(std::max(x, -lim), lim); };
    const std::int64_t S0 = std::int64_t(std::floor(cl(sS - dS))) - 128, S1 = std::int64_t(std::ceil(cl(sS + dS))) - 128;
    const std::int64_t T0 = std::int64_t(std::floor(cl(sT - dT))) - 128, T1 = std::int64_t(std::ceil(cl(sT + dT))) - 128;
    for (int c = 0; c < 3; ++c) lo[c] = 255, hi[c] = 0;
    auto take = [&](std::uint32_t px) {
        for (int c = 0; c < 3; ++c) {
            const int x = int((px >> (8 * c)) & 255u);
            lo[c] = std::min(lo[c], x);
            hi[c] = std::max(hi[c], x);
        }
    };
    auto fdiv = [](std::int64_t x) { return x >= 0 ? x / 256 : -((-x + 255) / 256); };
    Sampler nearest = smp;
    nearest.filter = Filter::nearest;
    auto texels = [&](std::int64_t i0, std::int64_t i1, std::int64_t j0, std::int64_t j1) {
        // Beyond one period every texel is reachable: cap the loops at the texture's size.
        i1 = std::min(i1, i0 + 2 * tex.width);
        j1 = std::min(j1, j0 + 2 * tex.height);
        for (std::int64_t j = j0; j <= j1; ++j)
            for (std::int64_t i = i0; i <= i1; ++i)
                take(sample_fixed(tex, std::int32_t(i * 256), std::int32_t(j * 256), true, nearest));
    };
    if (smp.filter == Filter::nearest) {
        texels(fdiv(S0 + 128), fdiv(S1 + 128), fdiv(T0 + 128), fdiv(T1 + 128));
    } else if ((S1 - S0 + 1) * (T1 - T0 + 1) <= 65536) {
        for (std::int64_t T = T0; T <= T1; ++T)
            for (std::int64_t S = S0; S <= S1; ++S) take(sample_fixed(tex, std::int32_t(S), std::int32_t(T), true, smp));
    } else {
        texels(fdiv(S0), fdiv(S1) + 1, fdiv(T0), fdiv(T1) + 1);
    }
}

// Whether the native pixel `got` lies within ±1 of the oracle's interval at position precision `eps`
// (kNativeTolerance). `a`: the oracle's AttributeExport pixel; `want`: the oracle's colour. *delta: the
// neighbourhood's half-width (texels for textured shading, 8-bit units for vertex colour, 0 for flat).
bool within_interval(const ShadeSetup& s, const float* a, const std::uint8_t* want, const std::uint8_t* got, double eps,
                     bool lookups, double* delta) {
    int lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = want[c];
    *delta = 0.0;
    if (s.kind == ShadeSetup::texture || s.kind == ShadeSetup::lambert_texture) {
        const double dS = 256.0 * s.tex.width * attr_delta(a, 0, eps) + kUvwSteps;
        const double dT = 256.0 * s.tex.height * attr_delta(a, 1, eps) + kUvwSteps;
        *delta = std::max(dS, dT) / 256.0;
        if (lookups) lookup_interval(s.tex, s.sampler, a[0], a[1], dS, dT, lo, hi);
    } else if (s.kind == ShadeSetup::lambert_flat) {
        for (int c = 0; c < 3; ++c) lo[c] = hi[c] = int(s.base[c]);
    }
    if (s.kind == ShadeSetup::lambert_texture || s.kind == ShadeSetup::lambert_flat) {
        const float nx = a[2], ny = a[3], nz = a[4];
        const float len2 = ((nx * nx) + (ny * ny)) + (nz * nz);
        double fmin = s.ambient, fmax = s.ambient;
        if (len2 > 0.0f) {
            const double nl = double((((nx * s.lx) + (ny * s.ly)) + (nz * s.lz)) / std::sqrt(len2));
            double dn2 = 0.0;
            for (int j = 2; j < 5; ++j) dn2 += attr_delta(a, j, eps) * attr_delta(a, j, eps);
            const double dnl = std::sqrt(dn2) / std::sqrt(double(len2));  // |Δ(n̂·l)| ≤ |Δn| / |n| (first order)
            fmin = s.ambient + s.diffuse * std::max(nl - dnl, 0.0);
            fmax = s.ambient + s.diffuse * std::max(nl + dnl, 0.0);
        }
        for (int c = 0; c < 3; ++c) {
            lo[c] = sat8r(double(lo[c]) * fmin);
            hi[c] = sat8r(double(hi[c]) * fmax);
        }
    } else if (s.kind == ShadeSetup::color) {
        for (int c = 0; c < 3; ++c) {
            const double d = 255.0 * attr_delta(a, 2 + c, eps), x = double(a[2 + c]) * 255.0;
            *delta = std::max(*delta, d);
            lo[c] = std::min(lo[c], int(sat8r(x - d)));
            hi[c] = std::max(hi[c], int(sat8r(x + d)));
        }
    }
    for (int c = 0; c < 3; ++c)
        if (int(got[c]) < lo[c] - 1 || int(got[c]) > hi[c] + 1) return false;
    return true;
}

// The smallest position precision that would make the pixel pass ("eps_needed" column): 0 when the
// constant terms suffice, otherwise bisected (20 steps) in (0, kEpsSearchMax]; +inf beyond it.
constexpr double kEpsSearchMax = 1.0 / 16.0;
double eps_needed(const ShadeSetup& s, const float* a, const std::uint8_t* want, const std::uint8_t* got) {
    double d = 0.0;
    if (within_interval(s, a, want, got, 0.0, true, &d)) return 0.0;
    if (!within_interval(s, a, want, got, kEpsSearchMax, true, &d)) return HUGE_VAL;
    double lo = 0.0, hi = kEpsSearchMax;
    for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (within_interval(s, a, want, got, mid, true, &d) ? hi : lo) = mid;
    }
    return hi;
}

std::string exe_dir() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    std::string p(buf, std::size_t(n));
    const std::size_t s = p.rfind('/');
    return s == std::string::npos ? "." : p.substr(0, s);
}

int run(int argc, char** argv) {
    std::string facetex = exe_dir() + "/facetex", glbin = exe_dir() + "/facetex-gl", work, table;
    std::string data = std::getenv("FACETEX_SHARED_DATA") ? std::getenv("FACETEX_SHARED_DATA") : "";
    std::string modes = "exact,native", expect;
    std::vector<std::string> only, gl_extra;
    bool list = false, require_match = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "facetex-oracle: option %s needs a value\n\n%s", a.c_str(), kUsage);
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--facetex") facetex = val();
        else if (a == "--gl") glbin = val();
        else if (a == "--data") data = val();
        else if (a == "--work") work = val();
        else if (a == "--modes") modes = val();
        else if (a == "--scene") only.push_back(val());
        else if (a == "--gl-arg") gl_extra.push_back(val());
        else if (a == "--table") table = val();
        else if (a == "--expect") expect = val();
        else if (a == "--require-match") require_match = true;
        else if (a == "--list") list = true;
        else if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else {
            std::fprintf(stderr, "facetex-oracle: unknown argument %s\n\n%s", a.c_str(), kUsage);
            return 2;
        }
    }
    if (require_match && expect.empty()) {
        std::fprintf(stderr, "facetex-oracle: --require-match needs --expect REF.tsv\n");
        return 2;
    }
    if (modes != "exact,native" && modes != "native,exact" && modes != "exact" && modes != "native") {
        std::fprintf(stderr, "facetex-oracle: --modes: expected exact, native or exact,native\n");
        return 2;
    }
    if (work.empty()) {
        const char* t = std::getenv("TMPDIR");
        std::string tmpl = std::string(t && *t ? t : "/tmp") + "/facetex-oracle-XXXXXX";
        if (!mkdtemp(tmpl.data())) {
            std::fprintf(stderr, "facetex-oracle: cannot create a work folder under %s\n", t && *t ? t : "/tmp");
            return 1;
        }
        work = tmpl;
    } else if (!must(make_directories(work))) {
        return 1;
    }
    std::vector<Scene> suite;
    if (!must(write_scene_files(work, suite, data))) return 1;
    if (list) {
        for (const Scene& s : suite) std::printf("%s\n", s.name.c_str());
        return 0;
    }
    for (const std::string& n : only) {
        bool found = false;
        for (const Scene& s : suite) found = found || s.name == n;
        if (!found) {
            std::fprintf(stderr, "facetex-oracle: unknown scene '%s' (see --list)\n", n.c_str());
            return 2;
        }
    }
    // GL availability first, so a machine without EGL skips with one clear message.
    const std::string info_log = work + "/gl-info.log";
    const int irc = run_tool({glbin, suite[0].args[0], "--info", "--size", "1x1", "-o", work + "/probe.png"}, info_log);
    const std::string info = slurp(info_log);
    if (irc == 3 || irc == -1) {
        std::fprintf(stderr, "facetex-oracle: %s: the GL variant cannot run here (%s): %s",
                     require_match ? "FAIL (--require-match: nothing compared)" : "SKIP", glbin.c_str(),
                     irc == -1 ? "cannot execute\n" : info.c_str());
        return require_match ? 1 : 77;
    }
    if (irc != 0) {
        std::fprintf(stderr, "facetex-oracle: facetex-gl --info failed (exit %d): %s", irc, info.c_str());
        return 1;
    }
    std::string renderer, version;
    for (std::size_t p = 0; p < info.size();) {
        std::size_t e = info.find('\n', p);
        if (e == std::string::npos) e = info.size();
        const std::string line = info.substr(p, e - p);
        if (line.rfind("GL_RENDERER=", 0) == 0) renderer = line.substr(12);
        if (line.rfind("GL_VERSION=", 0) == 0) version = line.substr(11);
        p = e + 1;
    }
    std::printf("facetex-oracle: %s; exact: identical PNG and PFM bytes\n", kNativeTolerance);
    std::printf("facetex-oracle: GL_RENDERER %s | GL_VERSION %s | work %s\n", renderer.c_str(), version.c_str(),
                work.c_str());
    const std::vector<std::string> cols = {"scene", "mode", "covered", "coverage_mismatch", "max_diff_covered",
                                           "covered_over_1", "outside_interval", "delta_max", "delta_over_1",
                                           "eps_needed_px",
                                           "pixels_differing", "psnr_db", "depth_max_diff", "result"};
    std::string tsv = "# facetex-oracle: CPU oracle (facetex render) vs GL variant (facetex-gl)\n# " +
                      std::string(kNativeTolerance) + "; exact: identical PNG and PFM bytes\n# GL_RENDERER\t" +
                      renderer + "\n# GL_VERSION\t" + version + "\n";
    for (std::size_t i = 0; i < cols.size(); ++i) tsv += cols[i] + (i + 1 < cols.size() ? "\t" : "\n");
    std::printf("%-26s %-6s %8s %9s %7s %6s %7s %10s %10s %9s %9s %8s %10s  %s\n", "scene", "mode", "covered",
                "cov.mism", "maxdiff", ">+-1", "outside", "delta.max", "delta.>1", "eps.need", "differing", "PSNR",
                "depth.max", "result");
    int failures = 0;
    // The exact shaders' arithmetic first: int64 → float, 1/x, a/b, sqrt against the CPU, bit for bit.
    if (modes.find("exact") != std::string::npos) {
        const int src = run_tool({glbin, "--self-test"}, work + "/self-test.log");
        std::printf("facetex-oracle: %s", slurp(work + "/self-test.log").c_str());
        if (src != 0) ++failures;
    }
    for (const Scene& sc : suite) {
        if (!only.empty()) {
            bool want = false;
            for (const auto& n : only) want = want || n == sc.name;
            if (!want) continue;
        }
        const std::string base = work + "/" + sc.name;
        std::vector<std::string> cmd = {facetex, "render"};
        cmd.insert(cmd.end(), sc.args.begin(), sc.args.end());
        cmd.insert(cmd.end(), {"-o", base + ".cpu.png", "--depth", base + ".cpu.pfm"});
        if (run_tool(cmd, base + ".cpu.log") != 0) {
            std::printf("%-26s %-6s  facetex render failed: %s", sc.name.c_str(), "-", slurp(base + ".cpu.log").c_str());
            ++failures;
            continue;
        }
        auto cpu_img = load_image(base + ".cpu.png");
        if (!cpu_img) {
            std::fprintf(stderr, "facetex-oracle: %s\n", cpu_img.error().to_string().c_str());
            return 1;
        }
        const int W = cpu_img->width, H = cpu_img->height;
        std::vector<float> cpu_depth;
        if (!read_pfm(base + ".cpu.pfm", W, H, cpu_depth)) {
            std::fprintf(stderr, "facetex-oracle: %s.cpu.pfm: not a %dx%d PFM\n", base.c_str(), W, H);
            return 1;
        }
        // Native needs the oracle's per-pixel attributes: the same render through the reference path with
        // --attributes (its PNG must be the fast path's, byte for byte).
        AttributeExport attrs;
        ShadeSetup setup;
        if (modes.find("native") != std::string::npos && sc.native) {
            std::vector<std::string> rc = {facetex, "render"};
            rc.insert(rc.end(), sc.args.begin(), sc.args.end());
            rc.insert(rc.end(), {"--attributes", base + ".cpu.attr", "-o", base + ".ref.png"});
            if (run_tool(rc, base + ".ref.log") != 0) {
                std::printf("%-26s %-6s  facetex render --attributes failed: %s", sc.name.c_str(), "-",
                            slurp(base + ".ref.log").c_str());
                ++failures;
                continue;
            }
            auto bytes = read_file(base + ".cpu.attr");
            auto dec = bytes ? decode_attributes(*bytes) : Result<AttributeExport>(bytes.error());
            auto su = shade_setup(sc);
            if (!dec || dec->width != W || dec->height != H || !su) {
                std::fprintf(stderr, "facetex-oracle: %s: %s\n", sc.name.c_str(),
                             !dec ? dec.error().to_string().c_str() : (!su ? su.error().to_string().c_str() : "attribute export size"));
                return 1;
            }
            if (slurp(base + ".ref.png") != slurp(base + ".cpu.png")) {
                std::printf("%-26s %-6s  the reference path's PNG differs from the fast path's\n", sc.name.c_str(), "-");
                ++failures;
                continue;
            }
            attrs = std::move(*dec);
            setup = std::move(*su);
        }
        for (const char* mode : {"exact", "native"}) {
            if (modes.find(mode) == std::string::npos) continue;
            const bool exact = std::strcmp(mode, "exact") == 0;
            if ((exact && !sc.exact) || (!exact && !sc.native)) continue;
            const std::string gb = base + ".gl-" + mode;
            std::vector<std::string> g = {glbin};
            g.insert(g.end(), sc.args.begin(), sc.args.end());
            if (!exact) g.insert(g.end(), gl_extra.begin(), gl_extra.end());
            g.insert(g.end(), {"--mode", mode, "-o", gb + ".png", "--depth", gb + ".pfm"});
            const int grc = run_tool(g, gb + ".log");
            if (grc != 0) {
                std::printf("%-26s %-6s  facetex-gl failed (exit %d): %s", sc.name.c_str(), mode, grc, slurp(gb + ".log").c_str());
                ++failures;
                continue;
            }
            // facetex compare --json: pixels differing, PSNR (all pixels, all channels).
            const int crc = run_tool({facetex, "compare", base + ".cpu.png", gb + ".png", "--json", "--tolerance", "255"},
                                     gb + ".compare.json");
            auto cj = parse_json(slurp(gb + ".compare.json"), gb + ".compare.json");
            if (crc != 0 || !cj || !cj->find("pixels_differing")) {
                std::printf("%-26s %-6s  facetex compare failed (exit %d)\n", sc.name.c_str(), mode, crc);
                ++failures;
                continue;
            }
            const double differing = cj->find("pixels_differing")->as_number();
            const Json* pj = cj->find("psnr");
            const std::string psnr = pj->is_number() ? fmt(pj->as_number(), 2) : "inf";
            auto gl_img = load_image(gb + ".png");
            std::vector<float> gl_depth;
            if (!gl_img || gl_img->width != W || gl_img->height != H || gl_img->channels != 4 || cpu_img->channels != 4 ||
                !read_pfm(gb + ".pfm", W, H, gl_depth)) {
                std::printf("%-26s %-6s  output shape mismatch\n", sc.name.c_str(), mode);
                ++failures;
                continue;
            }
            std::uint64_t covered = 0, cov_mismatch = 0, over1 = 0, outside = 0;
            int maxdiff = 0;
            double dmax = 0.0, delta_max = 0.0, delta_over1 = -1.0, need = 0.0;
            for (std::size_t i = 0; i < std::size_t(W) * std::size_t(H); ++i) {
                const std::uint8_t* a = &cpu_img->data[i * 4];
                const std::uint8_t* b = &gl_img->data[i * 4];
                const bool ca = a[3] != 0, cb = b[3] != 0;
                covered += ca;
                if (ca != cb) {
                    ++cov_mismatch;
                    continue;
                }
                if (!ca) continue;
                int pd = 0;
                for (int c = 0; c < 3; ++c) pd = std::max(pd, std::abs(int(a[c]) - int(b[c])));
                maxdiff = std::max(maxdiff, pd);
                over1 += pd > 1;
                dmax = std::max(dmax, std::fabs(double(cpu_depth[i]) - double(gl_depth[i])));
                if (exact) continue;
                const float* at = &attrs.values[i * AttributeExport::kChannels];
                double d = 0.0;
                // Within ±1 of the oracle's own value: its lookup is one of the interval's (dEQP's fast path).
                const bool ok = pd <= 1 || within_interval(setup, at, a, b, kPosEps, true, &d);
                if (pd <= 1) within_interval(setup, at, a, b, kPosEps, false, &d);
                delta_max = std::max(delta_max, d);
                outside += !ok;
                if (pd > 1) {
                    delta_over1 = std::max(delta_over1, d);
                    need = std::max(need, eps_needed(setup, at, a, b));
                }
            }
            bool pass;
            if (exact) {
                pass = slurp(base + ".cpu.png") == slurp(gb + ".png") && slurp(base + ".cpu.pfm") == slurp(gb + ".pfm");
            } else {
                pass = cov_mismatch == 0 && outside == 0;
            }
            failures += !pass;
            const std::string verdict = pass ? "pass" : "FAIL";
            char dm[32];
            std::snprintf(dm, sizeof dm, "%.3g", dmax);
            const bool texel = setup.kind == ShadeSetup::texture || setup.kind == ShadeSetup::lambert_texture;
            const bool has_delta = !exact && (texel || setup.kind == ShadeSetup::color);
            auto delta_s = [&](double v) {
                char b[32];
                if (!has_delta || v < 0.0) return std::string("-");
                std::snprintf(b, sizeof b, "%.3g%s", v, texel ? "tx" : "u8");
                return std::string(b);
            };
            const std::string dl = delta_s(delta_max), d1 = delta_s(delta_over1);
            std::string need_s = "-";
            if (!exact) {
                char b[32];
                std::snprintf(b, sizeof b, "%.3g", need);
                need_s = std::isinf(need) ? ">1/16" : b;
            }
            const std::string out_s = exact ? "-" : std::to_string(outside);
            std::printf("%-26s %-6s %8llu %9llu %7d %6llu %7s %10s %10s %9s %9.0f %8s %10s  %s\n", sc.name.c_str(), mode,
                        static_cast<unsigned long long>(covered), static_cast<unsigned long long>(cov_mismatch), maxdiff,
                        static_cast<unsigned long long>(over1), out_s.c_str(), dl.c_str(), d1.c_str(), need_s.c_str(),
                        differing, psnr.c_str(), dm, verdict.c_str());
            tsv += sc.name + "\t" + mode + "\t" + std::to_string(covered) + "\t" + std::to_string(cov_mismatch) + "\t" +
                   std::to_string(maxdiff) + "\t" + std::to_string(over1) + "\t" + out_s + "\t" + dl + "\t" + d1 + "\t" +
                   need_s + "\t" + fmt(differing, 0) + "\t" + psnr + "\t" + dm + "\t" + verdict + "\n";
        }
    }
    if (!table.empty() && !must(write_file_atomic(table, tsv.data(), tsv.size()))) return 1;
    if (!expect.empty())
        failures += check_expected(expect, tsv, require_match, only.empty() && modes.find(',') != std::string::npos);
    std::printf("facetex-oracle: %s (%d failing)\n", failures ? "FAIL" : "all scenes pass", failures);
    return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) { return run(argc, argv); }
