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
#include "scene.hpp"
#include "suite.hpp"
#include "verify.hpp"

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
#include <optional>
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
    "with both filters, culling, depth, vertex colour, wireframe, Lambert) and scene files (several draws with\n"
    "model matrices, per-material textures; rendered with --scene) are written into --work (default a\n"
    "fresh folder under $TMPDIR; the suite is src/cli/scene/suite.cpp, also `facetex scenes export`); the spot cow and the Lee Perry-Smith head are added when --data (default\n"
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

using Scene = scene::SuiteScene;
using verify::kNativeTolerance;

bool must(const Status& st) {
    if (!st) std::fprintf(stderr, "facetex-oracle: %s\n", st.error().to_string().c_str());
    return bool(st);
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

// The columns of a table row that are its verdict (scene, mode, covered, coverage_mismatch, outside_interval,
// result): the same for any host a driver runs on. A native row's other columns are statistics of the driver's
// output (max_diff_covered, covered_over_1, delta_max, delta_over_1, eps_needed_px, pixels_differing, psnr_db,
// depth_max_diff), and llvmpipe's JIT emits other code for other host CPUs (measured: an AVX-512 host moves the
// sRGB scenes' pixels_differing by 3 to 13 against the table's AVX2 host, same GL_RENDERER string). An exact row
// must be identical in every column (its statistics are zeros).
bool same_verdict(const std::string& a, const std::string& b) {
    auto fields = [](const std::string& l) {
        std::vector<std::string> f;
        for (std::size_t p = 0;;) {
            const std::size_t t = l.find('\t', p);
            f.push_back(l.substr(p, t == std::string::npos ? std::string::npos : t - p));
            if (t == std::string::npos) return f;
            p = t + 1;
        }
    };
    const auto fa = fields(a), fb = fields(b);
    if (fa.size() != 14 || fb.size() != 14 || fa[1] != "native" || fb[1] != "native") return false;
    for (int c : {0, 1, 2, 3, 6, 13})
        if (fa[std::size_t(c)] != fb[std::size_t(c)]) return false;
    return true;
}

// --expect FILE: when FILE was made with the same GL_RENDERER and GL_VERSION, every row present in both
// tables (keyed by scene and mode) must be identical, except a native row's statistics (same_verdict: printed
// as a note); with another driver it prints "not compared". With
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
    int bad = 0, compared = 0, only_run = 0, only_ref = 0, noted = 0;
    for (const auto& lb : b) {
        if (!is_row(lb)) continue;
        bool found = false;
        for (const auto& la : a)
            if (is_row(la) && key(la) == key(lb)) {
                found = true;
                ++compared;
                if (la != lb) {
                    const bool verdict_same = same_verdict(la, lb);
                    std::printf("facetex-oracle: %s: %s\n  expected: %s\n  got:      %s\n", path.c_str(),
                                verdict_same ? "native statistics differ (note: this host's driver code; the verdict "
                                               "columns are equal)"
                                             : "row differs",
                                la.c_str(), lb.c_str());
                    if (verdict_same) ++noted;
                    else ++bad;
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
    std::printf("facetex-oracle: %d rows compared with %s, %d differ, %d with other native statistics only, %d "
                "without a reference row, %d reference rows not run\n",
                compared, path.c_str(), bad, noted, only_run, only_ref);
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
    if (!must(scene::write_suite(work, suite, data))) return 1;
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
        // Native needs the oracle's per-pixel attributes: the same scene drawn here through the reference path
        // with the attribute export (scene.hpp render_scene; its colour must be the fast path's, byte for byte).
        scene::SceneAttributes attrs;
        std::vector<verify::Shading> shadings;
        std::optional<scene::LoadedScene> loaded;
        if (modes.find("native") != std::string::npos && sc.native) {
            auto spec = scene::scene_from_args(sc.args);
            auto ls = spec ? scene::load_scene_resources(std::move(*spec)) : Result<scene::LoadedScene>(spec.error());
            if (!ls) {
                std::fprintf(stderr, "facetex-oracle: %s: %s\n", sc.name.c_str(), ls.error().to_string().c_str());
                return 1;
            }
            loaded.emplace(std::move(*ls));
            Framebuffer rfb;
            Status rs = scene::render_scene(*loaded, rfb, 0, true, &attrs);
            if (!rs || rfb.width() != W || rfb.height() != H) {
                std::fprintf(stderr, "facetex-oracle: %s: %s\n", sc.name.c_str(),
                             !rs ? rs.error().to_string().c_str() : "the reference render's size differs");
                return 1;
            }
            if (rfb.color.data != cpu_img->data) {
                std::printf("%-26s %-6s  the reference path's PNG differs from the fast path's\n", sc.name.c_str(), "-");
                ++failures;
                continue;
            }
            shadings = verify::scene_shadings(*loaded);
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
            verify::Inputs vin;
            vin.oracle = &*cpu_img;
            vin.port = &*gl_img;
            if (loaded) verify::set_scene_inputs(vin, *loaded, attrs, shadings);
            vin.oracle_depth = &cpu_depth;
            vin.port_depth = &gl_depth;
            vin.exact = exact;
            const verify::Report rep = verify::verify_native(vin);
            const std::uint64_t covered = rep.covered, cov_mismatch = rep.coverage_mismatch, over1 = rep.covered_over_1,
                                outside = rep.outside_interval;
            const int maxdiff = rep.max_diff_covered;
            const double dmax = rep.depth_max_diff, delta_max = rep.delta_max, delta_over1 = rep.delta_over_1,
                         need = rep.eps_needed_px;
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
            auto delta_s = [&](double v) {
                char b[32];
                if (!*rep.delta_unit || v < 0.0) return std::string("-");
                std::snprintf(b, sizeof b, "%.3g%s", v, rep.delta_unit);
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
