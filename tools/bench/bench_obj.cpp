// facetex bench obj [--file F.obj] [--mb 200] [--reps 3] [--keep] [--no-peer]
//                   [--peer-fast-obj BIN] [--rounds 7] [--facetex BIN] [--processes-only]
//
// Parses a large dense mesh ("f a/a/a b/b/b c/c/c", like a scanned face) with facetex on 1 and 2 threads and,
// when built with libtinyobjloader-dev, with tinyobjloader (LoadObj, triangulate) in the same process, and
// reports MB/s, triangles/s, the ratio to tinyobjloader and facetex's peak memory against the parsed mesh's
// size. Without --file the mesh is generated (about --mb MB) in $TMPDIR and deleted afterwards.
//
// Whole processes against fast_obj (what users compare: the load of a file by a program): with
// --peer-fast-obj BIN (default: facetex-peer-fast-obj when CMake was given -DFACETEX_PEER_FAST_OBJ=DIR), each
// of --rounds rounds runs `facetex obj-info --threads 1 F`, `... --threads 2 F` and `BIN F`, in alternating
// order (forward, then backward), and reports per contender the median wall time and peak RSS (wait4's
// ru_maxrss), the ratio fast_obj / facetex of the medians and the worst round's ratio. --processes-only
// skips the in-process part.
#include "bench.hpp"

#include "facetex/obj.hpp"

#include <algorithm>
#include <chrono>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <ctime>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#ifdef FACETEX_HAVE_TINYOBJ
#include <tiny_obj_loader.h>
#endif

namespace facetex::bench {
namespace {

double cpu_ms_now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) / 1e6;
}

std::uint64_t current_rss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024ull;
    return 0;
}

void put(std::string& s, double v) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
    s.append(buf, r.ptr);
}

// A (n+1) x (n+1) grid bent into a half cylinder, with vt and vn per vertex; n chosen for ~mb megabytes.
bool generate(const std::string& path, double mb) {
    const double per_vertex = 82.0 + 2.0 * 62.0;  // v + vt + vn + two faces, bytes
    const int n = std::max(8, static_cast<int>(std::sqrt(mb * 1e6 / per_vertex)));
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    std::string s;
    s.reserve(1 << 22);
    auto flush = [&] {
        std::fwrite(s.data(), 1, s.size(), f);
        s.clear();
    };
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            const double u = double(x) / n, v = double(y) / n;
            const double a = 3.0 * (u - 0.5);
            s += "v ";
            put(s, 0.1 * std::sin(a));
            s += ' ';
            put(s, 0.2 * v - 0.1);
            s += ' ';
            put(s, 0.1 * std::cos(a));
            s += "\nvt ";
            put(s, u);
            s += ' ';
            put(s, v);
            s += "\nvn ";
            put(s, std::sin(a));
            s += " 0.000000 ";
            put(s, std::cos(a));
            s += '\n';
            if (s.size() > (1u << 22) - 256) flush();
        }
    char buf[256];  // two face lines of up to 3 x 3 ten-digit indices
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int i = y * (n + 1) + x + 1, j = i + 1, k = i + n + 2, l = i + n + 1;
            int len = std::snprintf(buf, sizeof buf, "f %d/%d/%d %d/%d/%d %d/%d/%d\nf %d/%d/%d %d/%d/%d %d/%d/%d\n", i, i,
                                    i, j, j, j, k, k, k, i, i, i, k, k, k, l, l, l);
            s.append(buf, static_cast<std::size_t>(len));
            if (s.size() > (1u << 22) - 256) flush();
        }
    flush();
    return std::fclose(f) == 0;
}

std::uint64_t mesh_bytes(const Mesh& m) {
    return m.positions.size() * sizeof(glm::vec3) + m.texcoords.size() * sizeof(glm::vec3) +
           m.normals.size() * sizeof(glm::vec3) + m.colors.size() * sizeof(glm::vec3) +
           m.position_w.size() * sizeof(float) + m.triangles.size() * sizeof(Triangle) +
           m.lines.size() * sizeof(LineSegment) + m.points.size() * sizeof(Point);
}

// The environment the user started the bench with: facetex re-executes itself once with
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1 and FACETEX_NO_REEXEC=1 (src/base/io.cpp), and a child would inherit
// both — so fast_obj would run with facetex's malloc tuning, which it does not have when a user runs it
// (measured on a PVM machine: 0.34 s with it, 0.49 s without). Every contender starts from this one; facetex
// then re-executes itself as it always does.
std::vector<std::string> user_environment() {
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
        std::string v = *e;
        if (v.rfind("FACETEX_NO_REEXEC=", 0) == 0) continue;
        if (v.rfind("GLIBC_TUNABLES=", 0) == 0) {
            std::string t = v.substr(15), kept;
            for (std::size_t p = 0; p <= t.size();) {
                std::size_t q = t.find(':', p);
                if (q == std::string::npos) q = t.size();
                const std::string item = t.substr(p, q - p);
                if (!item.empty() && item != "glibc.malloc.hugetlb=1") kept += (kept.empty() ? "" : ":") + item;
                p = q + 1;
            }
            if (kept.empty()) continue;
            v = "GLIBC_TUNABLES=" + kept;
        }
        env.push_back(v);
    }
    return env;
}

// One whole process: argv[0] run with stdout to `out_path` (stderr kept); wall seconds and peak RSS.
struct ProcessRun {
    double wall_s = 0.0;
    double peak_mib = 0.0;
    bool ok = false;
};

ProcessRun run_process(const std::vector<std::string>& argv, const std::string& out_path,
                       const std::vector<std::string>& env) {
    ProcessRun r;
    std::vector<char*> av, ev;
    std::vector<std::string> copy = argv, env_copy = env;
    for (auto& a : copy) av.push_back(a.data());
    av.push_back(nullptr);
    for (auto& e : env_copy) ev.push_back(e.data());
    ev.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) return r;
    if (pid == 0) {
        const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            ::dup2(fd, 1);
            ::close(fd);
        }
        ::execve(av[0], av.data(), ev.data());
        ::_exit(127);
    }
    int status = 0;
    rusage ru{};
    if (::wait4(pid, &status, 0, &ru) != pid) return r;
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peak_mib = double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
    r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    return r;
}

// The "name: N" lines of a process's output that both obj-info and the fast_obj driver print.
std::string common_counts(const std::string& path) {
    std::ifstream f(path);
    std::string line, out;
    while (std::getline(f, line))
        for (const char* k : {"vertices: ", "texcoords: ", "normals: ", "polygons: "})
            if (line.rfind(k, 0) == 0) out += line + "\n";
    return out;
}

double median_of(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// facetex obj-info on 1 and 2 threads against the fast_obj driver, whole processes, alternating rounds.
int run_whole_process(const std::string& file, const std::string& facetex, const std::string& peer, int rounds) {
    const char* tmp = std::getenv("TMPDIR");
    const std::string out = std::string(tmp && *tmp ? tmp : "/tmp") + "/facetex-bench-obj-out-" +
                            std::to_string(::getpid()) + ".txt";
    struct Contender {
        std::string label;
        std::vector<std::string> argv;
        std::vector<double> wall, peak;
        std::vector<std::string> env;
    };
    const std::vector<std::string> user = user_environment();
    std::vector<std::string> tuned = user;  // fast_obj with the malloc tuning facetex gives itself, for comparison
    {
        bool set = false;
        for (auto& e : tuned)
            if (e.rfind("GLIBC_TUNABLES=", 0) == 0) e += ":glibc.malloc.hugetlb=1", set = true;
        if (!set) tuned.push_back("GLIBC_TUNABLES=glibc.malloc.hugetlb=1");
    }
    std::vector<Contender> cs = {{"facetex obj-info, 1 thread", {facetex, "obj-info", "--threads", "1", file}, {}, {}, user},
                                 {"facetex obj-info, 2 threads", {facetex, "obj-info", "--threads", "2", file}, {}, {}, user},
                                 {"fast_obj (fast_obj_read)", {peer, file}, {}, {}, user},
                                 {"fast_obj, glibc.malloc.hugetlb=1", {peer, file}, {}, {}, tuned}};
    const int n_cs = static_cast<int>(cs.size());
    // Both parsers must see the same file: the counts they both print agree.
    std::string counts[2];
    double triangles = 0.0;
    for (int k : {0, 2}) {
        if (!run_process(cs[static_cast<std::size_t>(k)].argv, out, user).ok) {
            std::fprintf(stderr, "facetex bench obj: %s failed on %s\n", cs[static_cast<std::size_t>(k)].argv[0].c_str(),
                         file.c_str());
            ::unlink(out.c_str());
            return 1;
        }
        counts[k / 2] = common_counts(out);
        if (k == 0) {  // the triangle count, for the peak-RSS allowance of the acceptance line
            std::ifstream f(out);
            for (std::string line; std::getline(f, line);)
                if (line.rfind("triangles: ", 0) == 0) triangles = std::strtod(line.c_str() + 11, nullptr);
        }
    }
    if (counts[0] != counts[1]) {
        std::fprintf(stderr, "facetex bench obj: facetex and fast_obj disagree on the counts:\n%s--\n%s", counts[0].c_str(),
                     counts[1].c_str());
        ::unlink(out.c_str());
        return 1;
    }
    std::vector<double> worst(2, 1e300);
    for (int r = 0; r < rounds; ++r) {
        double wall[4] = {0, 0, 0, 0};
        for (int j = 0; j < n_cs; ++j) {
            const int k = r % 2 == 0 ? j : n_cs - 1 - j;
            Contender& c = cs[static_cast<std::size_t>(k)];
            const ProcessRun pr = run_process(c.argv, out, c.env);
            if (!pr.ok) {
                std::fprintf(stderr, "facetex bench obj: %s failed\n", c.label.c_str());
                ::unlink(out.c_str());
                return 1;
            }
            c.wall.push_back(pr.wall_s);
            c.peak.push_back(pr.peak_mib);
            wall[k] = pr.wall_s;
        }
        for (int k = 0; k < 2; ++k) worst[static_cast<std::size_t>(k)] = std::min(worst[static_cast<std::size_t>(k)], wall[2] / wall[k]);
    }
    ::unlink(out.c_str());
    const double fo = median_of(cs[2].wall);
    const double fo_tuned = median_of(cs[3].wall);
    std::printf("whole processes, %d alternating rounds, each from the environment the bench was started with\n"
                "(medians; x fast_obj = fast_obj time / this time; the last row is fast_obj with the malloc tuning\n"
                "facetex gives itself, and x tuned the ratio to it):\n", rounds);
    row("process", {"wall s", "peak MiB", "x fast_obj", "worst round", "x tuned"});
    for (std::size_t k = 0; k < cs.size(); ++k) {
        const double w = median_of(cs[k].wall);
        row(cs[k].label, {fmt(w, 3), fmt(median_of(cs[k].peak), 1), fmt(fo / w, 2),
                          k < 2 ? fmt(worst[k], 2) : std::string("-"), fmt(fo_tuned / w, 2)});
    }
    std::printf("available parallelism on 2 threads: %.2f (2 on a quiet machine)\n", available_parallelism(2));
    // Issue 20's acceptance lines, from the medians above: x fast_obj on 1 thread >= 1.0, on 2 threads >= 1.6,
    // and the peak RSS at most fast_obj's plus the triangle index array: read as the p, t, n indices of each
    // triangle's 3 corners (9 x 32 bits, what Mesh::triangles holds beyond fast_obj's per-corner indices'
    // equivalent); the tighter reading, 3 position indices per triangle, is printed too.
    const double mib = 1024.0 * 1024.0;
    const double allowance_mib = (triangles * 36.0) / mib, tight_mib = (triangles * 12.0) / mib;
    const double peak1 = median_of(cs[0].peak), peak_fo = median_of(cs[2].peak);
    std::printf("acceptance (issue 20):\n");
    row("  obj-info 1 thread x fast_obj (target >= 1.0)", {fmt(fo / median_of(cs[0].wall), 2)});
    row("  obj-info 2 threads x fast_obj 1 thread (target >= 1.6)", {fmt(fo / median_of(cs[1].wall), 2)});
    row("  peak MiB 1 thread; limit fast_obj + 36 B/triangle", {fmt(peak1, 1), fmt(peak_fo + allowance_mib, 1)});
    row("  peak MiB 1 thread; limit fast_obj + 12 B/triangle", {fmt(peak1, 1), fmt(peak_fo + tight_mib, 1)});
    std::printf("load average at the end: %s", load_average().c_str());
    return 0;
}

std::string sibling_facetex() {
    char self[4096];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return "facetex";
    self[n] = 0;
    std::string p(self);
    return p.substr(0, p.find_last_of('/') + 1) + "facetex";
}

int run_obj(const std::vector<std::string>& args) {
    std::string file = arg(args, "--file", "");
    const double mb = std::atof(arg(args, "--mb", "200").c_str());
    const int reps = std::max(1, std::atoi(arg(args, "--reps", "3").c_str()));
    bool keep = false, peer = true, processes_only = false;
    for (const auto& a : args) {
        if (a == "--keep") keep = true;
        if (a == "--no-peer") peer = false;
        if (a == "--processes-only") processes_only = true;
    }
#ifdef FACETEX_PEER_FAST_OBJ_BIN
    std::string fast_obj = arg(args, "--peer-fast-obj", peer ? FACETEX_PEER_FAST_OBJ_BIN : "");
#else
    std::string fast_obj = arg(args, "--peer-fast-obj", "");
#endif
    const int rounds = std::max(1, std::atoi(arg(args, "--rounds", "7").c_str()));
    const std::string facetex = arg(args, "--facetex", sibling_facetex());
    bool generated = false;
    if (file.empty()) {
        const char* tmp = std::getenv("TMPDIR");
        file = std::string(tmp && *tmp ? tmp : "/tmp") + "/facetex-bench-obj-" + std::to_string(::getpid()) + ".obj";
        std::printf("generating %s (~%.0f MB)...\n", file.c_str(), mb);
        std::fflush(stdout);
        if (!generate(file, mb)) {
            std::fprintf(stderr, "facetex bench obj: error: cannot write %s\n", file.c_str());
            return 1;
        }
        generated = true;
    }
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) {
        std::fprintf(stderr, "facetex bench obj: error: %s: cannot stat\n", file.c_str());
        return 1;
    }
    const double size_mb = double(st.st_size) / 1e6;
    int rc = 0;
    {
        // Warm the page cache so every parser reads from memory.
        std::ifstream warm(file, std::ios::binary);
        std::vector<char> buf(1 << 20);
        while (warm.read(buf.data(), static_cast<std::streamsize>(buf.size())) || warm.gcount() > 0) {}
    }
    std::printf("file: %s, %.1f MB\n", file.c_str(), size_mb);
    if (processes_only) {
        if (fast_obj.empty()) {
            std::fprintf(stderr, "facetex bench obj: --processes-only needs the fast_obj peer (--peer-fast-obj BIN)\n");
            rc = 1;
        } else {
            rc = run_whole_process(file, facetex, fast_obj, rounds);
        }
        if (generated && !keep) ::unlink(file.c_str());
        return rc;
    }
    // facetex first, so its peak-memory figure is not flattered by memory tinyobjloader left in the heap.
    struct Run {
        std::string label;
        double ms = 0.0;
        std::size_t tris = 0;
        std::uint64_t mbytes = 0, peak = 0;
        double cpu_ms = 0.0;  // process CPU time of the last repetition (all threads)
    };
    std::vector<Run> runs;
    for (int threads : {1, 2}) {
        ObjOptions o;
        o.threads = threads;
        Run run;
        run.label = "facetex load_obj_file, " + std::to_string(threads) + " thread" + (threads > 1 ? "s" : "");
        bool ok = true;
        std::string error;
        run.ms = median_ms(
            [&] {
                const std::uint64_t before = current_rss();
                const bool reset = reset_peak_rss();
                const double c0 = cpu_ms_now();
                auto r = load_obj_file(file, o);
                run.cpu_ms = cpu_ms_now() - c0;
                const std::uint64_t hwm = peak_rss_bytes();
                if (!r) {
                    ok = false;
                    error = r.error().to_string();
                    return;
                }
                run.tris = r->mesh.triangles.size();
                run.mbytes = mesh_bytes(r->mesh);
                run.peak = reset && hwm > before ? hwm - before : 0;
            },
            reps, 1);
        if (!ok) {
            std::fprintf(stderr, "facetex bench obj: %s\n", error.c_str());
            rc = 1;
            break;
        }
        runs.push_back(run);
    }
    double tiny_ms = 0.0, tiny_cpu = 0.0;
    std::size_t tiny_tris = 0;
#ifdef FACETEX_HAVE_TINYOBJ
    if (peer && rc == 0) {
        tiny_ms = median_ms(
            [&] {
                tinyobj::attrib_t attrib;
                std::vector<tinyobj::shape_t> shapes;
                std::vector<tinyobj::material_t> materials;
                std::string warn, err;
                const double c0 = cpu_ms_now();
                tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, file.c_str(), nullptr, true);
                tiny_cpu = cpu_ms_now() - c0;
                tiny_tris = 0;
                for (const auto& sh : shapes) tiny_tris += sh.mesh.num_face_vertices.size();
            },
            1, 0);
    }
#else
    (void)peer;
    std::printf("(tinyobjloader not found at build time: install libtinyobjloader-dev for the ratio)\n");
#endif
    // Wall-clock figures suffer when other processes share the CPUs; "cpu ms" (process CPU time, all threads)
    // and "MB/cpu-s" show the work itself.
    row("parser", {"ms (median)", "MB/s", "Mtri/s", "x tinyobj", "cpu ms", "MB/cpu-s", "peak/mesh"});
    if (tiny_ms > 0)
        row("tinyobjloader (LoadObj, triangulate)",
            {fmt(tiny_ms, 1), fmt(size_mb / (tiny_ms / 1000.0), 1), fmt(double(tiny_tris) / 1e6 / (tiny_ms / 1000.0), 2),
             "1.00", fmt(tiny_cpu, 1), fmt(size_mb / (tiny_cpu / 1000.0), 1), "-"});
    for (const Run& r : runs)
        row(r.label, {fmt(r.ms, 1), fmt(size_mb / (r.ms / 1000.0), 1), fmt(double(r.tris) / 1e6 / (r.ms / 1000.0), 2),
                      tiny_ms > 0 ? fmt(tiny_ms / r.ms, 2) : "-", fmt(r.cpu_ms, 1), fmt(size_mb / (r.cpu_ms / 1000.0), 1),
                      r.peak ? fmt(double(r.peak) / double(r.mbytes), 2) : "n/a"});
    if (!runs.empty())
        std::printf("mesh: %zu triangles, %.1f MB parsed size; peak = VmHWM growth during the parse\n", runs[0].tris,
                    double(runs[0].mbytes) / 1e6);
    if (rc == 0 && !fast_obj.empty()) {
        std::printf("\n");
        rc = run_whole_process(file, facetex, fast_obj, rounds);
    } else if (fast_obj.empty()) {
        std::printf("(no fast_obj peer: configure with -DFACETEX_PEER_FAST_OBJ=DIR or pass --peer-fast-obj BIN)\n");
    }
    if (generated && !keep) ::unlink(file.c_str());
    return rc;
}

RegisterBenchmark reg_obj({"obj", "OBJ parsing MB/s and triangles/s, 1 and 2 threads, vs tinyobjloader", run_obj});

}  // namespace
}  // namespace facetex::bench
