// facetex bench texture --cli: the whole `facetex texture` job as a user runs it (the built facetex binary
// spawned on lps_flat: load, segment, bake, renders, PNG encodes, figures), with figures and with
// --no-figures, on 1 and 2 threads, beside the in-process bake (prepare_bake + finish_bake) of the same
// inputs. Rounds alternate the configurations so a load change on the machine hits them all alike; the
// medians and their ratios are printed (issue 20's acceptance: figures / no-figures at 2 threads <= 2,
// 1 thread / 2 threads with figures >= 1.6).
#include "bench.hpp"

#include "facetex/parallel.hpp"
#include "facetex/texture.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace facetex::bench {
namespace {

double seconds_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// The facetex binary beside this one (facetex-bench is built and installed next to it).
std::string facetex_binary() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return "";
    std::string p(buf, static_cast<std::size_t>(n));
    return p.substr(0, p.rfind('/') + 1) + "facetex";
}

struct Timed {
    double wall = -1.0;  // seconds; negative: it could not run or exited non-zero
    double cpu = 0.0;    // user + system seconds of the process (all its threads)
};

// Runs argv to completion (stdout and stderr as they are).
Timed time_process(const std::vector<std::string>& argv) {
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    Timed t;
    const double t0 = seconds_now();
    pid_t pid = 0;
    if (posix_spawn(&pid, a[0], nullptr, nullptr, a.data(), environ) != 0) return t;
    int status = 0;
    struct rusage ru {};
    if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return t;
    t.wall = seconds_now() - t0;
    t.cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    return t;
}

struct Config {
    std::string label;
    bool figures;
    int threads;
    std::vector<double> seconds, cpu;
};

// The in-process bake of the job's inputs: photos decoded, segmented (despill), prepare + finish.
struct BakeInputs {
    Mesh mesh;
    std::vector<BakeView> views;
};

double time_bake(const BakeInputs& in, int threads) {
    set_default_threads(threads);
    const double t0 = seconds_now();
    std::vector<BakeView> views = in.views;
    if (!segment_for_bake(views, threads)) return -1.0;
    BakeOptions bo;
    bo.texture_size = 2048;  // the CLI's default atlas
    bo.threads = threads;
    bo.reference_view = 1;   // "front", as the job picks it
    auto cache = prepare_bake(in.mesh, views, bo);
    if (!cache) return -1.0;
    auto res = finish_bake(**cache, bo);
    if (!res) return -1.0;
    return seconds_now() - t0;
}

}  // namespace

int run_texture_cli(const std::vector<std::string>& args, const std::string& data) {
    const int rounds = std::max(1, std::atoi(arg(args, "--rounds", "3").c_str()));
    const std::string exe = facetex_binary();
    const std::string mesh = data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
    const std::string photos = data + "/captures/lps_flat/photos";
    BakeInputs in;
    if (exe.empty() || !load_lps_flat(data, in.mesh, in.views)) {
        std::fprintf(stderr, "facetex bench texture --cli: needs the facetex binary beside facetex-bench and %s "
                             "(captures/lps_flat, meshes/lee_perry_smith); --data DIR\n", data.c_str());
        return 1;
    }
    char tmpl[] = "/tmp/facetex-bench-texture-cli-XXXXXX";
    const char* dir = ::mkdtemp(tmpl);
    if (!dir) return 1;

    std::vector<Config> cli = {{"facetex texture, figures, 1 thread", true, 1, {}, {}},
                               {"facetex texture, figures, 2 threads", true, 2, {}, {}},
                               {"facetex texture --no-figures, 1 thread", false, 1, {}, {}},
                               {"facetex texture --no-figures, 2 threads", false, 2, {}, {}}};
    std::vector<Config> bake = {{"in-process segment + bake, 1 thread", true, 1, {}, {}},
                                {"in-process segment + bake, 2 threads", true, 2, {}, {}}};
    std::printf("facetex bench texture --cli: %s texture on lps_flat (LPS head, three 1024² photos, 2048² atlas),\n"
                "%d alternating rounds, medians; available parallelism on 2 threads: %.2f\n",
                exe.c_str(), rounds, available_parallelism(2));
    for (int r = 0; r < rounds; ++r) {
        for (Config& c : cli) {
            std::vector<std::string> argv = {exe, "--quiet", "--threads", std::to_string(c.threads), "texture",
                                             "--mesh", mesh, "--left", photos + "/left.png", "--front",
                                             photos + "/front.png", "--right", photos + "/right.png", "--cameras",
                                             photos + "/cameras.json", "-o", std::string(dir) + "/out"};
            if (!c.figures) argv.push_back("--no-figures");
            const Timed t = time_process(argv);
            if (t.wall < 0.0) {
                std::fprintf(stderr, "facetex bench texture --cli: '%s' failed\n", c.label.c_str());
                return 1;
            }
            c.seconds.push_back(t.wall);
            c.cpu.push_back(t.cpu);
        }
        for (Config& c : bake) {
            const double s = time_bake(in, c.threads);
            if (s < 0.0) return 1;
            c.seconds.push_back(s);
        }
    }
    // CPU seconds (the process's user + system) say how much work each job is even on a loaded machine.
    row("configuration", {"median s", "CPU s"});
    for (const Config& c : cli) row("  " + c.label, {fmt(median(c.seconds), 2), fmt(median(c.cpu), 2)});
    for (const Config& c : bake) row("  " + c.label, {fmt(median(c.seconds), 2), "-"});
    const double fig1 = median(cli[0].seconds), fig2 = median(cli[1].seconds), nofig1 = median(cli[2].seconds),
                 nofig2 = median(cli[3].seconds), bake2 = median(bake[1].seconds);
    std::printf("ratios (same run):\n");
    row("  figures / --no-figures, 2 threads (target <= 2)", {fmt(fig2 / nofig2, 2)});
    row("  1 thread / 2 threads, with figures (target >= 1.6)", {fmt(fig1 / fig2, 2)});
    row("  1 thread / 2 threads, --no-figures", {fmt(nofig1 / nofig2, 2)});
    row("  whole job / in-process bake, 2 threads, figures", {fmt(fig2 / bake2, 2)});
    row("  whole job / in-process bake, 2 threads, --no-figures", {fmt(nofig2 / bake2, 2)});
    row("  CPU: figures / --no-figures, 1 thread", {fmt(median(cli[0].cpu) / median(cli[2].cpu), 2)});
    // CPU seconds on 2 threads over 1 thread: above 1 is work added by threading (spinning, faults on the
    // second thread), which the wall-clock ratio above cannot show on a loaded machine.
    row("  CPU: 2 threads / 1 thread, with figures", {fmt(median(cli[1].cpu) / median(cli[0].cpu), 2)});
    std::printf("load average at the end: %s", load_average().c_str());
    const std::string cmd = std::string("rm -rf ") + dir;
    return std::system(cmd.c_str()) == 0 ? 0 : 1;
}

}  // namespace facetex::bench
