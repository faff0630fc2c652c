// The thread scaling table of `facetex bench raster` (bench_raster_scaling.hpp). Set-up + binning is timed
// through the fast path's own stage functions (src/raster/raster_tile.hpp), so it is the very code the draw
// runs, without the vertex stage before it or the tiles after it.
#include "bench_raster_scaling.hpp"

#include "bench.hpp"
#include "raster_tile.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace facetex::bench {

namespace {

double median_of(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// One stage's figures over the rounds: per-round medians at 1 and 2 threads.
struct StageTimes {
    std::vector<double> t1, t2;
    void print(const char* label) const {
        std::vector<double> ratios;
        std::string by_round;
        for (std::size_t r = 0; r < t1.size(); ++r) {
            ratios.push_back(t1[r] / t2[r]);
            by_round += (by_round.empty() ? "" : " ") + fmt(t1[r] / t2[r], 2);
        }
        row(label, {fmt(median_of(t1), 3) + " ms", fmt(median_of(t2), 3) + " ms", fmt(median_of(ratios), 2) + "x",
                    by_round});
    }
};

}  // namespace

bool measure_raster_scaling(const RasterScenes& rs, int size, int rounds, int reps) {
    using namespace raster_detail;
    RenderParams p = raster_scene_params(rs, 0);
    p.clear = true;
    Framebuffer fb(size, size);
    DrawState ds;
    if (!prepare_draw(rs.sphere, p, fb, ds)) return false;
    const TileGrid grid = tile_grid(ds);
    VertexBuffers vb;
    transform_vertices(rs.sphere, ds, 1, vb);
    std::vector<Chunk> chunks;
    Rasterizer rast;
    bool ok = true;
    StageTimes setup, draw;
    for (int round = 0; round < rounds; ++round) {
        for (int threads : {1, 2}) {
            const double ms = median_ms([&]() { (void)setup_and_bin(rs.sphere, ds, vb, grid, threads, chunks); }, reps, 1);
            (threads == 1 ? setup.t1 : setup.t2).push_back(ms);
        }
        for (int threads : {1, 2}) {
            p.threads = threads;
            const double ms = median_ms([&]() { ok = rast.draw(rs.sphere, p, fb).ok() && ok; }, reps, 1);
            (threads == 1 ? draw.t1 : draw.t2).push_back(ms);
        }
    }
    if (!ok) return false;
    std::printf("\nThread scaling, sphere case: %d alternating rounds (1 thread, then 2), median of %d calls each;\n"
                "ratio = 1-thread time / 2-thread time (the issue's bar: >= 1.7 for the whole draw).\n",
                rounds, reps);
    row("stage", {"1 thread", "2 threads", "ratio", "ratios by round"});
    setup.print("(a) set-up + binning");
    draw.print("(a) whole draw (clear + draw)");
    return true;
}

}  // namespace facetex::bench
