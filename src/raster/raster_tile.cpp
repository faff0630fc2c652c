// The fast path's vertex stage, set-up with binning into 64×64 tiles, and tile rasterization (raster_tile.hpp).
#include "raster_tile.hpp"

#include "raster_kernels.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace facetex::raster_detail {
namespace {

// The corners of a triangle with no vertex outside a clip plane, from the vertex stage's snapped vertices.
void setup_unclipped(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, const Triangle& t,
                     std::uint32_t tri, Chunk& ch) {
    PrimVert pv[3];
    for (int k = 0; k < 3; ++k) {
        const WinVert& w = vb.win[t.p[k]];
        pv[k].X = w.X;
        pv[k].Y = w.Y;
        pv[k].z = w.z;
        pv[k].q = w.q;
        corner_attrs(mesh, t, k, ds, pv[k].a);
    }
    Prim pr;
    bool culled = false;
    if (setup_prim(ds, pv[0], pv[1], pv[2], 7u, tri, pr, &culled)) ch.prims.push_back(pr);
    if (culled) ++ch.stats.triangles_culled;
}

// A triangle with a vertex outside clip planes `planes`: clipped in clip space, the fan set up (clip_and_emit).
void setup_clipped(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, const Triangle& t,
                   std::uint32_t planes, std::uint32_t tri, Chunk& ch) {
    ClipVert cv[3];
    for (int k = 0; k < 3; ++k) {
        const glm::vec4& cl = vb.clip[t.p[k]];
        cv[k].c[0] = cl.x;
        cv[k].c[1] = cl.y;
        cv[k].c[2] = cl.z;
        cv[k].c[3] = cl.w;
        corner_attrs(mesh, t, k, ds, cv[k].a);
    }
    auto emit = [&](const Prim& pr) { ch.prims.push_back(pr); };
    ++ch.stats.triangles_clipped;
    ch.stats.triangles_culled += std::uint64_t(clip_and_emit(ds, cv, planes, tri, emit));
}

// Triangles [b, e) of the mesh into ch.prims, in order: dropped when a corner has no position (kBad) or all
// corners are outside one frustum plane, else clipped or not by their outcodes.
void setup_chunk(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, std::size_t b, std::size_t e,
                 Chunk& ch) {
    ch.prims.clear();
    ch.tile_range.clear();
    ch.stats = RenderStats{};
    for (std::size_t i = b; i < e; ++i) {
        const Triangle& t = mesh.triangles[i];
        const std::uint32_t o0 = vb.oc[t.p[0]], o1 = vb.oc[t.p[1]], o2 = vb.oc[t.p[2]];
        if ((o0 | o1 | o2) & kBad) continue;
        if (o0 & o1 & o2 & kRejectMask) continue;
        const std::uint32_t tri = static_cast<std::uint32_t>(i);
        if ((o0 | o1 | o2) & kClipMask) setup_clipped(mesh, ds, vb, t, (o0 | o1 | o2) & kClipMask, tri, ch);
        else setup_unclipped(mesh, ds, vb, t, tri, ch);
    }
    ch.stats.triangles_in = e - b;
    ch.stats.triangles_setup = ch.prims.size();
}

// Bin: counting sort of (tile, prim) pairs by tile, stable in prim order. Fills ch.tile_range, ch.offsets
// (prefix sums, ntiles + 1) and ch.items.
void bin_chunk(const TileGrid& grid, Chunk& ch) {
    const int tiles_x = grid.tiles_x;
    const std::size_t ntiles = grid.ntiles;
    ch.offsets.assign(ntiles + 1, 0);
    ch.tile_range.resize(ch.prims.size() * 4);
    for (std::size_t k = 0; k < ch.prims.size(); ++k) {
        const Prim& pr = ch.prims[k];
        const std::uint32_t tx0 = std::uint32_t(pr.bx0) >> kTileLog2, tx1 = std::uint32_t(pr.bx1) >> kTileLog2;
        const std::uint32_t ty0 = std::uint32_t(pr.by0) >> kTileLog2, ty1 = std::uint32_t(pr.by1) >> kTileLog2;
        std::uint32_t* tr = &ch.tile_range[4 * k];
        tr[0] = tx0;
        tr[1] = ty0;
        tr[2] = tx1;
        tr[3] = ty1;
        for (std::uint32_t ty = ty0; ty <= ty1; ++ty)
            for (std::uint32_t tx = tx0; tx <= tx1; ++tx) ++ch.offsets[std::size_t(ty) * tiles_x + tx + 1];
    }
    for (std::size_t t = 0; t < ntiles; ++t) ch.offsets[t + 1] += ch.offsets[t];
    ch.items.resize(ch.offsets[ntiles]);
    ch.cursor.assign(ch.offsets.begin(), ch.offsets.end() - 1);
    for (std::size_t k = 0; k < ch.prims.size(); ++k) {
        const std::uint32_t* tr = &ch.tile_range[4 * k];
        for (std::uint32_t ty = tr[1]; ty <= tr[3]; ++ty)
            for (std::uint32_t tx = tr[0]; tx <= tr[2]; ++tx)
                ch.items[ch.cursor[std::size_t(ty) * tiles_x + tx]++] = static_cast<std::uint32_t>(k);
    }
}

// The framebuffer planes, row 0 = top.
struct Planes {
    std::uint8_t* color;
    float* depth;
    std::uint32_t* ids;
};

// Clears the tile's pixels [x0, x1] × [y0, y1] like glClear: colour bg, depth 1, ids kNoIndex.
void clear_tile(const DrawState& ds, std::uint32_t bg, int x0, int y0, int x1, int y1, const Planes& fb) {
    std::uint8_t* color = fb.color;
    float* depth = fb.depth;
    std::uint32_t* ids = fb.ids;
    for (int y = y0; y <= y1; ++y) {
        const std::size_t base = std::size_t(ds.fb_h - 1 - y) * std::size_t(ds.fb_w);
        int x = x0;
#if defined(__SSE2__)
        const __m128i bg4 = _mm_set1_epi32(std::int32_t(bg)), one4 = _mm_castps_si128(_mm_set1_ps(1.0f));
        const __m128i none4 = _mm_set1_epi32(-1);
        static_assert(kNoIndex == 0xffffffffu, "the cleared id is all ones");
        for (; x + 3 <= x1; x += 4) {
            const std::size_t i = base + std::size_t(x);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(color + i * 4), bg4);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(depth + i), one4);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + i), none4);
        }
#endif
        for (; x <= x1; ++x) {
            store_rgba(color + (base + std::size_t(x)) * 4, bg);
            depth[base + std::size_t(x)] = 1.0f;
            ids[base + std::size_t(x)] = kNoIndex;
        }
    }
}

// Work item `item` of rasterize_tiles: the tile it stands for, cleared when asked, then its prims.
void rasterize_tile(const DrawState& ds, const RenderParams& p, const TileGrid& grid, const std::vector<Chunk>& chunks,
                    std::size_t nchunks, std::int64_t item, const Planes& fb) {
    const int tiles_x = grid.tiles_x, tiles_y = grid.tiles_y;
    const int tx = int(std::size_t(item) / std::size_t(tiles_y)), ty = int(std::size_t(item) % std::size_t(tiles_y));
    const std::size_t t = std::size_t(ty) * std::size_t(tiles_x) + std::size_t(tx);
    const int x0 = tx * kTileSize, y0 = ty * kTileSize;
    const int x1 = std::min(x0 + kTileSize, ds.fb_w) - 1, y1 = std::min(y0 + kTileSize, ds.fb_h) - 1;
    if (p.clear) clear_tile(ds, pack(p.clear_color), x0, y0, x1, y1, fb);
    for (std::size_t c = 0; c < nchunks; ++c) {
        const Chunk& ch = chunks[c];
        for (std::uint32_t i = ch.offsets[std::size_t(t)]; i < ch.offsets[std::size_t(t) + 1]; ++i)
            raster_in_rect(ds, ch.prims[ch.items[i]], x0, y0, x1, y1, fb.color, fb.depth, fb.ids);
    }
}

}  // namespace

TileGrid tile_grid(const DrawState& ds) {
    const int tiles_x = (ds.fb_w + kTileSize - 1) / kTileSize, tiles_y = (ds.fb_h + kTileSize - 1) / kTileSize;
    return TileGrid{tiles_x, tiles_y, std::size_t(tiles_x) * std::size_t(tiles_y)};
}

void transform_vertices(const Mesh& mesh, const DrawState& ds, int threads, VertexBuffers& vb) {
    const std::size_t nv = mesh.positions.size();
    vb.clip.resize(nv);
    vb.oc.resize(nv);
    vb.win.resize(nv);
    parallel_for(std::int64_t((nv + kVertexChunk - 1) / kVertexChunk), threads, [&](std::int64_t c) {
        const std::size_t b = std::size_t(c) * kVertexChunk, e = std::min(nv, b + kVertexChunk);
        for (std::size_t i = b; i < e; ++i) {
            const glm::vec3& p = mesh.positions[i];
            const glm::vec4 cl = transform(ds.mvp, p);
            vb.clip[i] = cl;
            const float cc[4] = {cl.x, cl.y, cl.z, cl.w};
            const std::uint32_t o = outcode(cc);
            vb.oc[i] = o;
            if ((o & (kClipMask | kBad)) == 0) {
                PrimVert pv;
                to_window(ds, cc, nullptr, pv);
                vb.win[i] = WinVert{pv.X, pv.Y, pv.z, pv.q};
            }
        }
    });
}

std::size_t setup_and_bin(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, const TileGrid& grid,
                          int threads, std::vector<Chunk>& chunks) {
    const std::size_t ntri = mesh.triangles.size();
    const std::size_t nchunks = (ntri + kTriChunk - 1) / kTriChunk;
    if (chunks.size() < nchunks) chunks.resize(nchunks);
    parallel_for(std::int64_t(nchunks), threads, [&](std::int64_t c) {
        Chunk& ch = chunks[std::size_t(c)];
        const std::size_t b = std::size_t(c) * kTriChunk, e = std::min(ntri, b + kTriChunk);
        setup_chunk(mesh, ds, vb, b, e, ch);
        bin_chunk(grid, ch);
    });
    return nchunks;
}

void rasterize_tiles(const DrawState& ds, const RenderParams& p, const TileGrid& grid, const std::vector<Chunk>& chunks,
                     std::size_t nchunks, int threads, Framebuffer& fb) {
    const Planes planes{fb.color.data.data(), fb.depth.data(), fb.triangle_id.data()};
    // Tiles are handed out column by column: consecutive items, which two threads usually hold at the same
    // time, are vertically adjacent and share no cache line of the framebuffer (horizontally adjacent tiles
    // do, at their left and right ends, because rows are not 64-byte aligned).
    parallel_for(std::int64_t(grid.ntiles), threads, [&](std::int64_t item) {
        rasterize_tile(ds, p, grid, chunks, nchunks, item, planes);
    });
}

RenderStats sum_stats(const std::vector<Chunk>& chunks, std::size_t nchunks) {
    RenderStats s{};
    for (std::size_t c = 0; c < nchunks; ++c) {
        s.triangles_in += chunks[c].stats.triangles_in;
        s.triangles_clipped += chunks[c].stats.triangles_clipped;
        s.triangles_setup += chunks[c].stats.triangles_setup;
        s.triangles_culled += chunks[c].stats.triangles_culled;
    }
    return s;
}

}  // namespace facetex::raster_detail
