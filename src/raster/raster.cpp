// The rasterizer's fast path (SPEC.md §5): Rasterizer::draw as the chain prepare_draw (raster_setup.cpp) →
// transform_vertices → setup_and_bin → rasterize_tiles (raster_tile.cpp), and the one dispatch that picks the
// fragment kernel of a rectangle by shade mode and SIMD level (raster_kernels.hpp). Bytes never depend on the
// thread count or the SIMD level.
#include "raster_kernels.hpp"
#include "raster_tile.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

namespace facetex {

using namespace raster_detail;

namespace {

#if defined(FACETEX_HAVE_AVX2_KERNEL)
// The kernel level: FACETEX_SIMD=scalar|sse2|avx2 caps it (for tests and for porters comparing paths);
// by default the best the CPU has.
int simd_level() {
    static const int cpu = __builtin_cpu_supports("avx2") ? 2 : 1;
    const char* env = std::getenv("FACETEX_SIMD");
    if (!env) return cpu;
    const std::string v(env);
    const int want = v == "scalar" ? 0 : (v == "sse2" ? 1 : 2);  // "avx2" or anything else: no cap
    return want < cpu ? want : cpu;
}
#else
int simd_level() {
    const char* env = std::getenv("FACETEX_SIMD");
#if defined(__SSE2__)
    return env && std::string(env) == "scalar" ? 0 : 1;
#else
    (void)env;
    return 0;
#endif
}
#endif

// The textured-unlit kernel of prim p at ds.simd_level: AVX2, then SSE2, each only when its exact edge lanes
// hold the prim's extent, else the scalar kernel (raster_kernels.hpp).
void raster_unlit_rect(const DrawState& ds, const Prim& p, const FragConsts& fc, int x0, int y0, int x1, int y1,
                       std::uint8_t* color, float* depth, std::uint32_t* ids) {
#if defined(__SSE2__)
    const int level = ds.simd_level;
    const std::int32_t minX = std::min({p.v[0].X, p.v[1].X, p.v[2].X}), maxX = std::max({p.v[0].X, p.v[1].X, p.v[2].X});
    const std::int32_t minY = std::min({p.v[0].Y, p.v[1].Y, p.v[2].Y}), maxY = std::max({p.v[0].Y, p.v[1].Y, p.v[2].Y});
#if defined(FACETEX_HAVE_AVX2_KERNEL)
    if (level >= 2 && ds.texture->texels.size() < (std::size_t(1) << 31) &&
        rect_unlit_avx2(ds, fc, maxX - minX, maxY - minY, x0, y0, x1, y1, color, depth, ids))
        return;
#endif
    if (level >= 1 && rect_unlit_sse2(ds, fc, maxX - minX, maxY - minY, x0, y0, x1, y1, color, depth, ids)) return;
#else
    (void)p;
#endif
    rect_unlit_scalar(ds, fc, x0, y0, x1, y1, color, depth, ids);
}

}  // namespace

namespace raster_detail {

void raster_in_rect(const DrawState& ds, const Prim& p, int x0, int y0, int x1, int y1, std::uint8_t* color,
                    float* depth, std::uint32_t* ids) {
    x0 = std::max(x0, p.bx0);
    x1 = std::min(x1, p.bx1);
    y0 = std::max(y0, p.by0);
    y1 = std::min(y1, p.by1);
    if (x0 > x1 || y0 > y1) return;
    FragConsts fc;
    make_frag_consts(ds, p, fc);
    if (ds.shade == Shade::unlit && ds.texture && !ds.wireframe) raster_unlit_rect(ds, p, fc, x0, y0, x1, y1, color, depth, ids);
    else rect_general(ds, fc, x0, y0, x1, y1, color, depth, ids);
}

}  // namespace raster_detail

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
