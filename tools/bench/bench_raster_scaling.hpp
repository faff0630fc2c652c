// tools/bench/bench_raster_scaling.hpp — the thread scaling part of `facetex bench raster`: the sphere case's
// set-up + binning stage alone and the whole draw, each at 1 and at 2 threads, in alternating rounds.
#pragma once

#include "bench_raster_gl.hpp"

namespace facetex::bench {

// Measures `rounds` rounds; in each, the median of `reps` calls (after one warm-up call) of set-up + binning
// (raster_tile.hpp setup_and_bin, on the vertex stage's output computed once) at 1 thread, then at 2
// threads, then the same for the whole draw (clear + draw, Rasterizer::draw). Prints each stage's medians,
// the per-round ratios t(1 thread) / t(2 threads) and their median (≥ 1.7 is the bar for the whole
// draw). Returns false when the draw fails.
bool measure_raster_scaling(const RasterScenes& rs, int size, int rounds, int reps);

}  // namespace facetex::bench
