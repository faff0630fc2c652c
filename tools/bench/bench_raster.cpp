// facetex bench raster — the rasterizer benchmark (not a test):
//   (a) UV sphere 256 slices × 196 stacks = 100,352 triangles, radius 1, eye at distance 3 (fovy 45°, so the
//       sphere fills ~87% of the height), perspective, depth test LESS, no culling, 1024² RGBA8 texture,
//       bilinear, repeat, 1024² target;
//   (b) one full-screen textured quad (identity matrices), bilinear, repeat, 1024² target.
// Each frame = clear + draw. Median of --frames frames after 3 warm-up frames, for 1 and 2 threads (or
// --threads N only). The Mesa llvmpipe figures of the issue (same machine, GL harness to come) are printed
// beside ours for reference; they were not measured in this run.
#include "bench.hpp"
#include "bench_raster_gl.hpp"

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

int run(const std::vector<std::string>& args) {
    const int frames = std::stoi(arg(args, "--frames", "30"));
    const std::string only = arg(args, "--threads", "");
    const std::string scenes = arg(args, "--scene", "ab");  // "a", "b" or "ab"
    const int size = std::stoi(arg(args, "--size", "1024"));  // target side (the issue: 1024)
    const Mesh sphere = make_uv_sphere(256, 196, 1.0f);
    const Mesh quad = make_quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
    const Texture tex = make_texture(make_gradient_texture(1024, 1024).view());
    const Camera cam = make_camera({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 45.0, 1.0, 10.0, size, size);
    std::vector<int> thread_counts = {1, 2};
    if (!only.empty()) thread_counts = {std::stoi(only)};
    std::printf("facetex bench raster: %d frames (median after 3 warm-up), %dx%d target, 1024^2 texture\n", frames,
                size, size);
    // Wall time is what the issue asks for; CPU time (all threads, median per frame) is printed too because the
    // machine's 2 cores are shared with other jobs: with 1 thread, CPU ms is close to the uncontended wall time.
    row("case", {"threads", "wall ms/frame", "cpu ms/frame", "Mtri/s", "Mpixel/s", "fragments"});
    Framebuffer fb(size, size);
    Rasterizer rast;
    std::vector<RasterTiming> timings;  // for --vs-gl
    for (int scene = 0; scene < 2; ++scene) {
        if (scenes.find(scene == 0 ? 'a' : 'b') == std::string::npos) continue;
        const Mesh& mesh = scene == 0 ? sphere : quad;
        RenderParams p;
        p.texture = &tex;
        p.sampler = Sampler{Filter::bilinear, Wrap::repeat};
        if (scene == 0) {
            p.view = cam.view;
            p.proj = cam.proj;
        }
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
                {std::to_string(threads), fmt(ms, 2), fmt(cms, 2), fmt(tris / ms / 1e3, 2), fmt(double(covered) / ms / 1e3, 1),
                 std::to_string(covered)});
            timings.push_back({scene == 0 ? 'a' : 'b', threads, ms, cms, covered});
        }
    }
    std::printf("cores available to this run (2 threads of fixed arithmetic): %.2f of 2\n", available_parallelism(2));
    if (std::find(args.begin(), args.end(), "--vs-gl") != args.end()) return raster_vs_gl(args, size, timings);
    std::printf("\nMesa llvmpipe (issue figures, this machine, not measured in this run):\n"
                "  (a) 2 threads: 25.8 ms/frame with tuned glibc malloc, 87.8 ms untuned\n"
                "  (b) 185-212 Mpixel/s\n"
                "targets: (a) <= 12.9 ms at 2 threads; (b) >= 212 Mpixel/s\n");
    return 0;
}

RegisterBenchmark reg({"raster", "rasterizer: 100k-triangle textured sphere and full-screen quad, 1 and 2 threads", run});

}  // namespace
