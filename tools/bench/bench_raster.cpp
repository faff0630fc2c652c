// facetex bench raster — the rasterizer benchmark (not a test):
//   (a) UV sphere 256 slices × 196 stacks = 100,352 triangles, radius 1, eye at distance 3 (fovy 45°, so the
//       sphere fills ~87% of the height), perspective, depth test LESS, no culling, 1024² RGBA8 texture,
//       bilinear, repeat, 1024² target;
//   (b) one full-screen textured quad (identity matrices), bilinear, repeat, 1024² target.
// Each frame = clear + draw. Median of --frames frames after 3 warm-up frames, for 1 and 2 threads (or
// --threads N only). With --vs-gl [--rounds R] (default 3 rounds), each round measures facetex and then the
// same scenes through Mesa llvmpipe (the GL variant), and the table gives per-round ratios and their median.
// Without it the llvmpipe figures are printed for reference (not measured in that run).
// Then (unless --threads N or --scaling-rounds 0) the thread scaling of the sphere case: set-up + binning alone
// and the whole draw, 1 thread vs 2 in --scaling-rounds R alternating rounds (default 5), as ratios
// (bench_raster_scaling.cpp).
#include "bench.hpp"
#include "bench_raster_gl.hpp"
#include "bench_raster_scaling.hpp"

#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"
#include "facetex/camera.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <string>

namespace {

using namespace facetex;
using namespace facetex::bench;

double cpu_ms() {
    timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) / 1e6;
}

int run_raster(const std::vector<std::string>& args) {
    const int frames = std::stoi(arg(args, "--frames", "30"));
    const std::string only = arg(args, "--threads", "");
    const std::string scenes = arg(args, "--scene", "ab");  // "a", "b" or "ab"
    const int size = std::stoi(arg(args, "--size", "1024"));  // target side (the issue: 1024)
    const RasterScenes rs = make_raster_scenes(size);
    std::vector<int> thread_counts = {1, 2};
    if (!only.empty()) thread_counts = {std::stoi(only)};
    std::printf("facetex bench raster: %d frames (median after 3 warm-up), %dx%d target, 1024^2 texture\n", frames,
                size, size);
    // Wall time is what the issue asks for; CPU time (all threads, median per frame) is printed too because the
    // machine's 2 cores are shared with other jobs: with 1 thread, CPU ms is close to the uncontended wall time.
    const bool vs_gl = std::find(args.begin(), args.end(), "--vs-gl") != args.end();
    // With --vs-gl, rounds of (facetex, then llvmpipe): this machine's speed drifts by tens of percent over
    // seconds, so each ratio compares measurements taken moments apart and the table gives their median.
    const int rounds = vs_gl ? std::max(1, std::stoi(arg(args, "--rounds", "3"))) : 1;
    Framebuffer fb(size, size);
    Rasterizer rast;
    std::vector<std::vector<RasterTiming>> ours(static_cast<std::size_t>(rounds)), gl(static_cast<std::size_t>(rounds));
    std::string renderer;
    for (int round = 0; round < rounds; ++round) {
        if (rounds > 1) std::printf("round %d of %d\n", round + 1, rounds);
        row("case", {"threads", "wall ms/frame", "cpu ms/frame", "Mtri/s", "Mpixel/s", "fragments"});
        for (int scene = 0; scene < 2; ++scene) {
            if (scenes.find(scene == 0 ? 'a' : 'b') == std::string::npos) continue;
            const Mesh& mesh = scene == 0 ? rs.sphere : rs.quad;
            RenderParams p = raster_scene_params(rs, scene);
            for (int threads : thread_counts) {
                p.threads = threads;
                p.clear = true;  // glClear + draw: each tile is cleared by the thread that draws it
                bool ok = true;
                auto frame = [&]() { ok = rast.draw(mesh, p, fb).ok() && ok; };
                std::vector<double> cpu;
                const double ms = median_ms([&]() {
                    const double c0 = cpu_ms();
                    frame();
                    cpu.push_back(cpu_ms() - c0);
                }, frames, 3);
                if (!ok) {
                    std::fprintf(stderr, "bench raster: draw failed\n");
                    return 1;
                }
                std::sort(cpu.begin(), cpu.end());
                const double cms = cpu[cpu.size() / 2];
                std::uint64_t covered = 0;
                for (std::uint32_t id : fb.triangle_id) covered += id != kNoIndex;
                const double tris = double(mesh.triangles.size());
                row(scene == 0 ? "(a) sphere 100,352 tris, bilinear" : "(b) full-screen quad, bilinear",
                    {std::to_string(threads), fmt(ms, 2), fmt(cms, 2), fmt(tris / ms / 1e3, 2),
                     fmt(double(covered) / ms / 1e3, 1), std::to_string(covered)});
                ours[std::size_t(round)].push_back({scene == 0 ? 'a' : 'b', threads, ms, cms, covered});
            }
        }
        if (vs_gl && !measure_gl(args, size, thread_counts, gl[std::size_t(round)], renderer)) return 1;
    }
    const int scaling_rounds = std::stoi(arg(args, "--scaling-rounds", "5"));
    if (only.empty() && scaling_rounds > 0 && scenes.find('a') != std::string::npos &&
        !measure_raster_scaling(rs, size, scaling_rounds, frames)) {
        std::fprintf(stderr, "bench raster: draw failed\n");
        return 1;
    }
    std::printf("cores available to this run (2 threads of fixed arithmetic): %.2f of 2; kernels: %s\n",
                available_parallelism(2), raster_simd_level() == 2 ? "AVX2" : (raster_simd_level() == 1 ? "SSE2" : "scalar"));
    if (!vs_gl) {
        std::printf("\nMesa llvmpipe (issue figures, this machine, not measured in this run):\n"
                    "  (a) 2 threads: 25.8 ms/frame with tuned glibc malloc, 87.8 ms untuned\n"
                    "  (b) 185-212 Mpixel/s\n"
                    "targets: (a) <= 12.9 ms at 2 threads; (b) >= 212 Mpixel/s (run with --vs-gl to measure llvmpipe now)\n");
        return 0;
    }
    std::printf("\nMesa llvmpipe through the GL variant (native mode), same scenes, measured in each round right\n"
                "after facetex (%s), LP_NUM_THREADS = threads,\n"
                "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=1073741824.\n"
                "Medians over %d rounds; ratio = llvmpipe time / facetex time (> 1: facetex is faster), by round and\n"
                "its median.\n",
                renderer.c_str(), rounds);
    row("case", {"threads", "llvmpipe wall", "facetex wall", "wall ratio", "ratios by round", "cpu ratio"});
    auto med = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v.empty() ? 0.0 : v[v.size() / 2];
    };
    for (const RasterTiming& o : ours[0]) {
        std::vector<double> lw, fw, wr, cr;
        std::string by_round;
        for (int r = 0; r < rounds; ++r)
            for (const RasterTiming& g : gl[std::size_t(r)])
                for (const RasterTiming& f : ours[std::size_t(r)])
                    if (g.scene == o.scene && g.threads == o.threads && f.scene == o.scene && f.threads == o.threads) {
                        lw.push_back(g.wall_ms);
                        fw.push_back(f.wall_ms);
                        wr.push_back(g.wall_ms / f.wall_ms);
                        cr.push_back(g.cpu_ms / f.cpu_ms);
                        by_round += (by_round.empty() ? "" : " ") + fmt(g.wall_ms / f.wall_ms, 2);
                    }
        if (wr.empty()) continue;
        row(o.scene == 'a' ? "(a) sphere 100,352 tris" : "(b) full-screen quad",
            {std::to_string(o.threads), fmt(med(lw), 2) + " ms", fmt(med(fw), 2) + " ms", fmt(med(wr), 2) + "x", by_round,
             fmt(med(cr), 2) + "x"});
    }
    std::printf("llvmpipe runs vertex processing and binning on the calling thread besides its LP_NUM_THREADS\n"
                "rasterizer threads. Targets: (a) wall ratio >= 2 at each thread count; (b) facetex Mpixel/s >= llvmpipe's.\n");
    return 0;
}

RegisterBenchmark reg_raster({"raster", "rasterizer: 100k-triangle textured sphere and full-screen quad, 1 and 2 threads", run_raster});

}  // namespace
