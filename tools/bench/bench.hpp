// facetex-bench: benchmarks, each in its own tools/bench/bench_*.cpp, registered like CLI commands.
// Run as `facetex bench NAME [options]` (which executes this binary) or `facetex-bench NAME`.
// Peers (OpenCV when FACETEX_HAVE_OPENCV, tinyobjloader when FACETEX_HAVE_TINYOBJ) run in the same process
// so ratios compare like with like. Timings never go into tests.
#pragma once

#include "facetex/texture.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace facetex::bench {

struct Benchmark {
    std::string name;
    std::string summary;
    // args: the arguments after the benchmark's name. Returns an exit code.
    std::function<int(const std::vector<std::string>& args)> run;
};

struct RegisterBenchmark {
    explicit RegisterBenchmark(Benchmark b);
};

const std::vector<Benchmark>& benchmarks();

// Median wall time in milliseconds of `reps` calls of fn after `warmup` untimed calls.
double median_ms(const std::function<void()>& fn, int reps, int warmup = 1);

// Peak resident set size of this process so far (VmHWM), in bytes; 0 when unknown.
std::uint64_t peak_rss_bytes();
// Resets the peak counter where the kernel allows it (writes 5 to /proc/self/clear_refs); returns success.
bool reset_peak_rss();

// How many cores this run really gets: a fixed arithmetic loop timed on one thread, then on `threads`
// threads at once (each doing the same loop); returns threads × t1 / tN (≈ threads on a quiet machine,
// ≈ 1 when another job holds the other cores). Benchmarks print it so a 2-thread figure can be read.
double available_parallelism(int threads);

// /proc/loadavg's line ("1.88 1.83 2.04 3/412 12345\n"), or "unknown\n": benchmarks print it beside timings
// measured on a shared machine.
std::string load_average();

// Prints one aligned table row: label, then the columns.
void row(const std::string& label, const std::vector<std::string>& cols);
std::string fmt(double v, int decimals = 2);

// The lps_flat case of bench texture (bench_texture.cpp): the LPS head and the three photos of
// DATA/captures/lps_flat with their cameras, as facetex texture loads them; false when DATA lacks them.
bool load_lps_flat(const std::string& data, Mesh& mesh, std::vector<BakeView>& views);
// The same for captures/SET (lps_flat or lps_lit).
bool load_lps_capture(const std::string& data, const std::string& set, Mesh& mesh, std::vector<BakeView>& views);

// Each view's matte from its photo (segment_green_screen with despill, as facetex texture keys them).
Status segment_for_bake(std::vector<BakeView>& views, int threads);

// facetex bench texture --cli (bench_texture_cli.cpp): the whole `facetex texture` job, spawned, against the
// in-process bake; `data` is the shared data folder. Returns an exit code.
int run_texture_cli(const std::vector<std::string>& args, const std::string& data);

// Value of "--name V" in args, or def.
std::string arg(const std::vector<std::string>& args, const std::string& name, const std::string& def);

}  // namespace facetex::bench
