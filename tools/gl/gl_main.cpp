// facetex-gl — the GL variant's command line: the same scene options as `facetex render`, plus --mode.
//   facetex-gl MESH.obj [render options] [--mode native|exact] -o OUT.png [--depth D.pfm]
// Exit 0 on success, 1 on a data or GL error (message "FILE:LINE:COL: error: ..." or "gl: ..."), 2 on a usage
// error, 3 when no EGL display / GL 4.5 context can be created (so harnesses can skip).
#include "gl_renderer.hpp"
#include "scene.hpp"        // src/cli/scene: scene files (--scene), shared with `facetex render`
#include "scene_words.hpp"  // src/cli: the scene words shared with `facetex render`

#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace facetex;

constexpr const char* kUsage =
    "usage: facetex-gl MESH.obj [--texture T.png] [--camera yaw=DEG,pitch=DEG,dist=D,fov=DEG]\n"
    "       [--camera-json C.json [--view NAME]] [--size WxH] [--filter nearest|bilinear|trilinear|...]\n"
    "       [--srgb none|texture|target|both] [--blend none|alpha] [--lod-bias B] [--min-lod L] [--max-lod L]\n"
    "       [--wrap repeat|clamp|mirror] [--cull none|back|front] [--shade unlit|color|flat|lambert]\n"
    "       [--light x,y,z] [--color R,G,B] [--wireframe] [--background R,G,B[,A]] [--lequal]\n"
    "       [--mode native|exact] [--depth D.pfm] [--info] -o OUT.png\n"
    "       facetex-gl --scene S.json [--mode native|exact] [--depth D.pfm] [--info] -o OUT.png\n"
    "       facetex-gl --self-test\n\n"
    "Renders MESH.obj like `facetex render` (same options, same camera, same output layout: RGBA8 PNG,\n"
    "row 0 = top, alpha = coverage; --depth writes binary32 window depth as PFM) through OpenGL 4.5 on a\n"
    "headless EGL context (surfaceless; Mesa llvmpipe or a GPU driver).\n"
    "  --mode native  the ordinary GL pipeline and hardware texture filtering (default)\n"
    "  --mode exact   shaders that reproduce SPEC.md section 5 bit for bit (SPEC.md section 7);\n"
    "                 (every --shade mode and --wireframe)\n"
    "  --scene        a scene file (SPEC.md section 7.6) instead of MESH.obj and the scene options; its draws\n"
    "                 (and per-material parts) go in order into one target (GPU depth test and blending)\n"
    "  --info         print GL_RENDERER and GL_VERSION to stdout\n"
    "  --self-test    check the exact shaders' int64->float, 1/x, a/b and sqrt (round to nearest even) against\n"
    "                 the CPU on ~200,000 inputs in a compute shader; exit 1 on any wrong bit\n"
    "Exit: 0 ok, 1 data or GL error, 2 usage error, 3 no EGL display or GL 4.5 core context.\n";

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::optional<double> to_double(const std::string& s) {
    double v = 0;
    const char* b = s.data();
    const char* e = b + s.size();
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
    return v;
}

std::vector<double> to_list(const std::string& opt, const std::string& s) {
    std::vector<double> v;
    std::size_t pos = 0;
    for (;;) {
        const std::size_t c = s.find(',', pos);
        auto d = to_double(s.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
        if (!d) throw UsageError("option " + opt + ": expected comma-separated numbers");
        v.push_back(*d);
        if (c == std::string::npos) break;
        pos = c + 1;
    }
    return v;
}

Rgba8 to_rgba(const std::string& opt, const std::string& s, bool alpha255) {
    const auto v = to_list(opt, s);
    if (v.size() != 3 && v.size() != 4) throw UsageError("option " + opt + ": expected R,G,B[,A] (0..255)");
    for (double d : v)
        if (!(d >= 0 && d <= 255 && d == std::floor(d))) throw UsageError("option " + opt + ": components must be integers 0..255");
    Rgba8 c;
    c.r = static_cast<std::uint8_t>(v[0]);
    c.g = static_cast<std::uint8_t>(v[1]);
    c.b = static_cast<std::uint8_t>(v[2]);
    c.a = v.size() == 4 ? static_cast<std::uint8_t>(v[3]) : std::uint8_t(alpha255 ? 255 : 0);
    return c;
}

int fail(const Error& e) {
    std::fprintf(stderr, "%s\n", e.to_string().c_str());
    return 1;
}

Status write_depth(const std::string& path, int w, int h, const std::vector<float>& depth) {
    Framebuffer fb(w, h);
    fb.depth = depth;
    const auto pfm = encode_depth_pfm(fb);
    return write_file_atomic(path, pfm.data(), pfm.size());
}

// --scene S.json (SPEC.md §7.6): the scene's parts (one per draw, or per material with a map_Kd) drawn in
// order into one cleared target through the multi-draw gl::render, so depth test and blending happen on the
// GPU in submission order, as in `facetex render`.
int run_scene(std::map<std::string, std::string>& opt, bool info) {
    for (const auto& [k, v] : opt)
        if (k != "--scene" && k != "--mode" && k != "--depth" && k != "-o" && k != "--threads")
            throw UsageError(k + " cannot be given with --scene (the scene file holds it)");
    if (!opt.count("-o")) throw UsageError("missing -o OUT.png");
    const std::string mode_s = opt.count("--mode") ? opt["--mode"] : "native";
    if (mode_s != "native" && mode_s != "exact") throw UsageError("option --mode: expected native or exact");
    const gl::Mode mode = mode_s == "exact" ? gl::Mode::exact : gl::Mode::native;
    auto ctx = gl::Context::create();
    if (!ctx) {
        std::fprintf(stderr, "facetex-gl: %s\n", ctx.error().to_string().c_str());
        return ctx.error().file == "egl" ? 3 : 1;
    }
    if (info) std::printf("GL_RENDERER=%s\nGL_VERSION=%s\n", (*ctx)->renderer().c_str(), (*ctx)->version().c_str());
    auto ls = scene::open_scene(opt["--scene"]);
    if (!ls) return fail(ls.error());
    const int W = ls->camera.width, H = ls->camera.height;
    const Rgba8 bg = ls->spec.background;
    // Every part (one raster call each) as one draw of gl::render, in order into one target: GL's own depth
    // test and, with blending, its blending in submission order (SPEC.md §5.13, §7.6).
    std::vector<gl::Draw> draws;
    for (std::size_t k = 0; k < ls->parts.size(); ++k) draws.push_back(gl::Draw{&ls->parts[k].mesh, ls->part_params(k, 0)});
    gl::GlImage img;
    if (Status st = gl::render(**ctx, draws, W, H, bg, mode, img); !st)
        return fail(Error(opt["--scene"], st.error().file + ": " + st.error().message));
    Status st = save_png(opt["-o"], img.color.view());
    if (!st) return fail(st.error());
    if (opt.count("--depth") && !(st = write_depth(opt["--depth"], W, H, img.depth))) return fail(st.error());
    return 0;
}

int run(int argc, char** argv) {
    std::map<std::string, std::string> opt;
    std::vector<std::string> flags, pos;
    const std::vector<std::string> valued = {"--texture", "--camera", "--camera-json", "--view", "--size", "--filter",
                                             "--wrap", "--cull", "--shade", "--light", "--color", "--background",
                                             "--mode", "--depth", "-o", "--threads", "--scene", "--srgb", "--blend",
                                             "--lod-bias", "--min-lod", "--max-lod"};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        }
        bool is_valued = false;
        for (const auto& v : valued) is_valued = is_valued || a == v;
        if (is_valued) {
            if (i + 1 >= argc) throw UsageError("option " + a + " needs a value");
            opt[a] = argv[++i];
        } else if (a == "--wireframe" || a == "--lequal" || a == "--info" || a == "--reference" || a == "--self-test") {
            flags.push_back(a);
        } else if (!a.empty() && a[0] == '-') {
            throw UsageError("unknown option " + a);
        } else {
            pos.push_back(a);
        }
    }
    auto has = [&](const char* f) {
        for (const auto& x : flags)
            if (x == f) return true;
        return false;
    };
    auto get = [&](const char* k, const char* def) { return opt.count(k) ? opt[k] : std::string(def); };
    if (has("--self-test")) {
        if (!pos.empty() || !opt.empty()) throw UsageError("--self-test takes no other arguments");
        auto c = gl::Context::create();
        if (!c) {
            std::fprintf(stderr, "facetex-gl: %s\n", c.error().to_string().c_str());
            return c.error().file == "egl" ? 3 : 1;
        }
        auto rep = gl::self_test(**c, 200000);
        if (!rep) return fail(rep.error());
        std::printf("%s | %s | %s\n", rep->c_str(), (*c)->renderer().c_str(), (*c)->version().c_str());
        return 0;
    }
    if (opt.count("--scene")) {
        if (!pos.empty()) throw UsageError("give either MESH.obj or --scene S.json, not both");
        for (const auto& f : flags)
            if (f != "--info") throw UsageError(f + " cannot be given with --scene (the scene file holds it)");
        return run_scene(opt, has("--info"));
    }
    if (pos.size() != 1) throw UsageError("expected exactly one MESH.obj");
    if (!opt.count("-o")) throw UsageError("missing -o OUT.png");
    if (opt.count("--camera") && opt.count("--camera-json")) throw UsageError("give either --camera or --camera-json, not both");
    if (opt.count("--view") && !opt.count("--camera-json")) throw UsageError("--view needs --camera-json");
    const std::string mode_s = get("--mode", "native");
    if (mode_s != "native" && mode_s != "exact") throw UsageError("option --mode: expected native or exact");
    RenderParams rp;
    const std::string filter = get("--filter", "bilinear"), wrap = get("--wrap", "repeat"), cull = get("--cull", "none"),
                      shade = get("--shade", "unlit");
    const cli::SceneWords words{filter, wrap, cull, shade, get("--srgb", "none"), get("--blend", "none"),
                                get("--lod-bias", "0"), get("--min-lod", "-1000"), get("--max-lod", "1000")};
    if (Status w = cli::apply_scene_words(words, rp); !w)
        throw UsageError("option " + w.error().file + ": " + w.error().message);
    if (opt.count("--light")) {
        const auto v = to_list("--light", opt["--light"]);
        if (v.size() != 3) throw UsageError("option --light: expected x,y,z");
        rp.light_dir = glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    }
    rp.wireframe = has("--wireframe");
    if (has("--lequal")) rp.depth_func = DepthFunc::lequal;
    if (opt.count("--color")) rp.flat_color = to_rgba("--color", opt["--color"], true);
    const Rgba8 bg = opt.count("--background") ? to_rgba("--background", opt["--background"], true) : Rgba8{0, 0, 0, 0};
    OrbitSpec orbit;
    if (opt.count("--camera")) {
        auto o = parse_orbit_spec(opt["--camera"]);
        if (!o) throw UsageError("option --camera: " + o.error().message);
        orbit = *o;
    }
    std::optional<std::pair<int, int>> wh;
    if (opt.count("--size")) {
        auto sz = parse_target_size(opt["--size"]);
        if (!sz) throw UsageError("option --size: " + sz.error().message);
        wh = *sz;
    }

    auto ctx = gl::Context::create();
    if (!ctx) {
        std::fprintf(stderr, "facetex-gl: %s\n", ctx.error().to_string().c_str());
        return ctx.error().file == "egl" ? 3 : 1;  // no display/context: 3 (skip); a shader error is a failure
    }
    if (has("--info")) std::printf("GL_RENDERER=%s\nGL_VERSION=%s\n", (*ctx)->renderer().c_str(), (*ctx)->version().c_str());

    auto mesh = load_obj(pos[0]);
    if (!mesh) return fail(mesh.error());
    Texture tex;
    if (opt.count("--texture")) {
        auto img = load_image(opt["--texture"]);
        if (!img) return fail(img.error());
        tex = make_texture(img->view());
        rp.texture = &tex;
    }
    auto camr = scene_camera(mesh->positions, opt.count("--camera-json") ? opt["--camera-json"] : std::string(),
                             get("--view", ""), wh, orbit);
    if (!camr) return fail(camr.error());
    const Camera& cam = *camr;
    rp.view = cam.view;
    rp.proj = cam.proj;
    gl::GlImage img;
    Status st = gl::render(**ctx, *mesh, rp, cam.width, cam.height, bg, mode_s == "exact" ? gl::Mode::exact : gl::Mode::native, img);
    if (!st) return fail(Error(pos[0], st.error().file + ": " + st.error().message));
    st = save_png(opt["-o"], img.color.view());
    if (!st) return fail(st.error());
    if (opt.count("--depth")) {
        Framebuffer fb(cam.width, cam.height);
        fb.depth = img.depth;
        const auto pfm = encode_depth_pfm(fb);
        st = write_file_atomic(opt["--depth"], pfm.data(), pfm.size());
        if (!st) return fail(st.error());
    }
    return 0;
}

}  // namespace

// Under AddressSanitizer: no leak check for this process. Mesa's EGL/GL driver keeps a few allocations until
// exit, made from a dlopen'ed module that is gone when LeakSanitizer runs (frames "<unknown module>", which a
// suppression cannot name). Memory errors are still reported. Unused in builds without the sanitizer.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "facetex-gl: %s\n\n%s", e.what(), kUsage);
        return 2;
    }
}
