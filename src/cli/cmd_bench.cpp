// facetex bench NAME [options] — runs the benchmark binary facetex-bench installed beside this one.
// Benchmarks live in tools/bench/ so that their peers (OpenCV, tinyobjloader) never link into facetex.
#include "cli.hpp"

#include "facetex/parallel.hpp"

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace facetex::cli {
namespace {

int run_bench(Args& args, Context& ctx) {
    auto pos = args.rest();  // NAME and its options go to facetex-bench as they are
    const std::string dir = executable_dir();
    if (dir.empty()) return report(Error("/proc/self/exe", "cannot locate the facetex binary"));
    const std::string bench = dir + "/facetex-bench";
    if (ctx.threads > 0) {
        pos.push_back("--threads");
        pos.push_back(std::to_string(ctx.threads));
    }
    exec_program(bench, pos);
    return report(Error(bench, std::string("cannot run the benchmark binary: ") + std::strerror(errno) +
                                   " (build with FACETEX_BUILD_TOOLS=ON)"));
}

RegisterCommand reg_bench({"bench", "run a benchmark (facetex bench --help lists them)",
                     "usage: facetex bench NAME [options]\n       facetex bench --help\n\n"
                     "Runs facetex-bench (tools/bench/) from the same directory; prints timings and ratios\n"
                     "against peers (OpenCV, tinyobjloader, Mesa llvmpipe) measured in the same run.\n",
                     run_bench});

}  // namespace
}  // namespace facetex::cli
