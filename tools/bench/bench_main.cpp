// facetex-bench entry point and helpers (tools/bench/bench.hpp).
#include "bench.hpp"

#include <chrono>
#include <thread>

#include "facetex/io.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace facetex::bench {

namespace {
std::vector<Benchmark>& registry() {
    static std::vector<Benchmark> r;
    return r;
}
}  // namespace

RegisterBenchmark::RegisterBenchmark(Benchmark b) { registry().push_back(std::move(b)); }

const std::vector<Benchmark>& benchmarks() {
    auto& r = registry();
    std::sort(r.begin(), r.end(), [](const Benchmark& a, const Benchmark& b) { return a.name < b.name; });
    return r;
}

double median_ms(const std::function<void()>& fn, int reps, int warmup) {
    for (int i = 0; i < warmup; ++i) fn();
    std::vector<double> t;
    for (int i = 0; i < reps; ++i) {
        auto a = std::chrono::steady_clock::now();
        fn();
        auto b = std::chrono::steady_clock::now();
        t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    }
    std::sort(t.begin(), t.end());
    return t.empty() ? 0.0 : t[t.size() / 2];
}

double available_parallelism(int threads) {
    auto spin = [] {
        volatile double sink = 0.0;
        double x = 1.0;
        for (int i = 0; i < 20000000; ++i) x = x * 1.0000001 + 1e-9;
        sink = x;
        (void)sink;
    };
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    spin();
    const auto t1 = clock::now();
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(spin);
    spin();
    for (auto& t : pool) t.join();
    const auto t2 = clock::now();
    const double one = std::chrono::duration<double>(t1 - t0).count(), all = std::chrono::duration<double>(t2 - t1).count();
    return all > 0.0 ? double(threads) * one / all : 0.0;
}

std::string load_average() {
    std::ifstream f("/proc/loadavg");
    std::string line;
    if (!std::getline(f, line)) return "unknown\n";
    return line + "\n";
}

std::uint64_t peak_rss_bytes() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024ull;
    return 0;
}

bool reset_peak_rss() {
    std::ofstream f("/proc/self/clear_refs");
    if (!f) return false;
    f << "5";
    return static_cast<bool>(f);
}

void row(const std::string& label, const std::vector<std::string>& cols) {
    std::printf("%-44s", label.c_str());
    for (const auto& c : cols) std::printf(" %14s", c.c_str());
    std::printf("\n");
    std::fflush(stdout);
}

std::string fmt(double v, int decimals) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

std::string arg(const std::vector<std::string>& args, const std::string& name, const std::string& def) {
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
        if (args[i] == name) return args[i + 1];
    return def;
}

}  // namespace facetex::bench

int main(int argc, char** argv) {
    facetex::reexec_with_huge_pages(argc, argv);
    using namespace facetex::bench;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::printf("usage: facetex bench NAME [options]\n\nbenchmarks:\n");
        for (const auto& b : benchmarks()) std::printf("  %-10s %s\n", b.name.c_str(), b.summary.c_str());
#ifdef FACETEX_HAVE_OPENCV
        std::printf("\npeers: OpenCV linked\n");
#else
        std::printf("\npeers: OpenCV not found at build time (install libopencv-dev for ratios)\n");
#endif
        return argc < 2 ? 2 : 0;
    }
    for (const auto& b : benchmarks())
        if (b.name == argv[1]) return b.run(std::vector<std::string>(argv + 2, argv + argc));
    std::fprintf(stderr, "facetex bench: error: unknown benchmark '%s'\n", argv[1]);
    return 2;
}
