// The fast path's three stages (raster_tile.cpp), chained by Rasterizer::draw (raster.cpp) in the manner of
// llvmpipe's lp_setup_tri.c → lp_rast_tri.c:
//   transform_vertices  §5.1–5.4 once per mesh position: clip coordinates, outcode, snapped window position
//   setup_and_bin       §5.2–5.5 per triangle, in fixed chunks of submission order: clipping, set-up, culling,
//                       then a stable counting sort of the chunk's prims into 64×64 tiles
//   rasterize_tiles     one tile per work item: optional clear, then every chunk's prims of the tile in
//                       submission order through raster_in_rect (raster_kernels.hpp); with threads, each
//                       tile on the thread that set up most of its prims (schedule_tiles, scheduling only)
// Bytes never depend on the thread count: a tile is owned by one thread and sees its triangles in submission
// order (chunk order, then order within the chunk).
#pragma once

#include "raster_setup.hpp"

#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace facetex::raster_detail {

constexpr std::size_t kVertexChunk = 4096;  // positions per work item of the vertex stage
constexpr std::size_t kTriChunk = 1024;     // triangles per chunk of set-up and binning

// A snapped vertex inside every clip plane (PrimVert without attributes, which are per corner).
struct WinVert {
    std::int32_t X, Y;
    float z, q;
};

// The vertex stage's result, one entry per mesh position: clip coordinates, outcode (kNear ... kBad) and, when
// the outcode has no clip plane and no kBad bit, the snapped window vertex (otherwise win[i] is unset).
struct VertexBuffers {
    std::vector<glm::vec4> clip;
    std::vector<std::uint32_t> oc;
    std::vector<WinVert> win;
};

// One per chunk of kTriChunk triangles, filled by whichever thread takes the chunk. Cache-line aligned so
// two threads filling neighbouring chunks never write the same line (nprims, the counters and the vectors'
// pointers live here).
// prims[0 .. nprims) are this draw's set-up prims in submission order (triangle order, then fan order) and
// attrs[3·prim_attrs·k ...] the corner attributes of prims[k] as setup_prim writes them. Both arrays only grow
// (attrs holds 3 · kAttrs floats per entry of prims, room for any shade mode); entries past nprims are stale.
struct alignas(64) Chunk {
    std::vector<Prim> prims;
    std::vector<float> attrs;
    std::size_t nprims = 0;
    std::vector<std::uint32_t> offsets; // ntiles + 1
    std::vector<std::uint32_t> items;   // prim indices grouped by tile, in prim order within a tile
    std::vector<std::uint32_t> cursor;  // fill position per tile while binning
    RenderStats stats;
    int slot = 0;  // parallel_slot() of the thread that set it up this draw (scheduling only)
};

// The 64×64 tiles covering the framebuffer; tile (tx, ty) is number ty·tiles_x + tx.
struct TileGrid {
    int tiles_x, tiles_y;
    std::size_t ntiles;
};
TileGrid tile_grid(const DrawState& ds);

// Vertex stage of every mesh position into vb (resized to the mesh), in parallel.
void transform_vertices(const Mesh& mesh, const DrawState& ds, int threads, VertexBuffers& vb);

// Clipping, set-up and binning of every triangle, chunk c of kTriChunk triangles into chunks[c] (grown to the
// chunk count, never shrunk: the extra entries of a reused scratch are stale and ignored). Returns the number
// of chunks of this draw.
std::size_t setup_and_bin(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, const TileGrid& grid,
                          int threads, std::vector<Chunk>& chunks);

// Every tile of the grid: cleared first when p.clear (colour = p.clear_color, depth = 1, ids = kNoIndex), then
// the prims of chunks[0 .. nchunks) binned to it, in order.
void rasterize_tiles(const DrawState& ds, const RenderParams& p, const TileGrid& grid, const std::vector<Chunk>& chunks,
                     std::size_t nchunks, int threads, Framebuffer& fb);

// The sum of the per-chunk counters of chunks[0 .. nchunks).
RenderStats sum_stats(const std::vector<Chunk>& chunks, std::size_t nchunks);

}  // namespace facetex::raster_detail
