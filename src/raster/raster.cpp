// The rasterizer's fast path (SPEC.md §5): Rasterizer::draw as the chain prepare_draw (raster_setup.cpp) →
// transform_vertices → setup_and_bin → rasterize_tiles (raster_tile.cpp), and the SIMD level that the one
// dispatch of the fragment kernels (raster_kernels.hpp raster_in_rect) reads. Bytes never depend on the thread
// count or the SIMD level.
#include "raster_kernels.hpp"
#include "raster_tile.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

namespace facetex {

using namespace raster_detail;

namespace {

// $FACETEX_SIMD; the core without an OS (FACETEX_CORE_ONLY) has no environment: the best level, always.
const char* simd_env() {
#if defined(FACETEX_CORE_ONLY)
    return nullptr;
#else
    return std::getenv("FACETEX_SIMD");
#endif
}

#if defined(FACETEX_HAVE_AVX2_KERNEL)
// The kernel level: FACETEX_SIMD=scalar|sse2|avx2 caps it (for tests and for porters comparing paths);
// by default the best the CPU has.
int simd_level() {
    static const int cpu = __builtin_cpu_supports("avx2") ? 2 : 1;
    const char* env = simd_env();
    if (!env) return cpu;
    const std::string v(env);
    const int want = v == "scalar" ? 0 : (v == "sse2" ? 1 : 2);  // "avx2" or anything else: no cap
    return want < cpu ? want : cpu;
}
#else
int simd_level() {
    const char* env = simd_env();
#if defined(__SSE2__)
    return env && std::string(env) == "scalar" ? 0 : 1;
#else
    (void)env;
    return 0;
#endif
}
#endif

}  // namespace

// Scratch memory kept between draws: the vertex stage's buffers and the chunks of set-up and binning.
struct Rasterizer::Scratch {
    VertexBuffers verts;
    std::vector<Chunk> chunks;
};

Rasterizer::Rasterizer() : scratch_(new Scratch) {}
Rasterizer::~Rasterizer() { delete scratch_; }

Status Rasterizer::draw(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats) {
    DrawState ds;
    Status st = prepare_draw(mesh, params, fb, ds);
    if (!st) return st;
    ds.simd_level = simd_level();
    Scratch& S = *scratch_;
    const TileGrid grid = tile_grid(ds);
    transform_vertices(mesh, ds, params.threads, S.verts);                                      // 1. vertices
    const std::size_t nchunks = setup_and_bin(mesh, ds, S.verts, grid, params.threads, S.chunks);  // 2. set-up, bin
    rasterize_tiles(ds, params, grid, S.chunks, nchunks, params.threads, fb);                   // 3. tiles
    if (stats) *stats = sum_stats(S.chunks, nchunks);
    return Status::success();
}

Status render(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats) {
    Rasterizer r;
    return r.draw(mesh, params, fb, stats);
}

int raster_simd_level() { return simd_level(); }

}  // namespace facetex
