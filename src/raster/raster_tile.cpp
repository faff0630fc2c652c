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

// The most prims one triangle sets up: a clipped polygon has at most 3 + 6 corners, so 7 fan triangles.
constexpr std::size_t kMaxPrimsPerTriangle = 7;

// Room in ch.prims / ch.attrs for the prims of one more triangle. The arrays only grow (doubling), so a
// reused chunk reaches its size within a draw or two and then neither reallocates nor re-initialises.
inline void reserve_triangle(Chunk& ch) {
    if (ch.nprims + kMaxPrimsPerTriangle <= ch.prims.size()) return;
    ch.prims.resize(2 * (ch.nprims + kMaxPrimsPerTriangle));
    ch.attrs.resize(ch.prims.size() * 3 * kAttrs);
}

// The slot of the next prim and of its corner attributes (3 · ds.prim_attrs floats).
inline Prim& next_prim(Chunk& ch) { return ch.prims[ch.nprims]; }
inline float* next_attrs(const DrawState& ds, Chunk& ch) {
    return ch.attrs.data() + ch.nprims * 3 * std::size_t(ds.prim_attrs);
}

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
    // Set up straight into the next slots; they only count (nprims) when the triangle is kept.
    bool culled = false;
    if (setup_prim(ds, pv[0], pv[1], pv[2], 7u, tri, next_prim(ch), next_attrs(ds, ch), &culled)) ++ch.nprims;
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
    auto emit = [&](const Prim& pr, const float* attrs) {
        next_prim(ch) = pr;
        std::copy(attrs, attrs + 3 * ds.prim_attrs, next_attrs(ds, ch));
        ++ch.nprims;
    };
    ++ch.stats.triangles_clipped;
    ch.stats.triangles_culled += std::uint64_t(clip_and_emit(ds, cv, planes, tri, emit));
}

// Triangles [b, e) of the mesh into ch.prims[0 .. nprims), in order: dropped when a corner has no position
// (kBad) or all corners are outside one frustum plane, else clipped or not by their outcodes.
void setup_chunk(const Mesh& mesh, const DrawState& ds, const VertexBuffers& vb, std::size_t b, std::size_t e,
                 Chunk& ch) {
    ch.nprims = 0;
    ch.stats = RenderStats{};
    for (std::size_t i = b; i < e; ++i) {
        reserve_triangle(ch);
        const Triangle& t = mesh.triangles[i];
        const std::uint32_t o0 = vb.oc[t.p[0]], o1 = vb.oc[t.p[1]], o2 = vb.oc[t.p[2]];
        if ((o0 | o1 | o2) & kBad) continue;
        if (o0 & o1 & o2 & kRejectMask) continue;
        const std::uint32_t tri = static_cast<std::uint32_t>(i);
        if ((o0 | o1 | o2) & kClipMask) setup_clipped(mesh, ds, vb, t, (o0 | o1 | o2) & kClipMask, tri, ch);
        else setup_unclipped(mesh, ds, vb, t, tri, ch);
    }
    ch.stats.triangles_in = e - b;
    ch.stats.triangles_setup = ch.nprims;
}

// Bin: counting sort of (tile, prim) pairs by tile, stable in prim order. Fills ch.offsets (prefix sums,
// ntiles + 1) and ch.items. Both passes take a prim's tiles from its bounding box (tile = pixel >> kTileLog2):
// recomputing the shifts costs less than storing them beside the prims. Most prims lie in one tile, which
// each pass handles without the loops.
void bin_chunk(const TileGrid& grid, Chunk& ch) {
    const std::size_t tiles_x = std::size_t(grid.tiles_x);
    const std::size_t ntiles = grid.ntiles;
    ch.offsets.assign(ntiles + 1, 0);
    std::uint32_t* const count = ch.offsets.data() + 1;
    const Prim* const prims = ch.prims.data();
    for (std::size_t k = 0; k < ch.nprims; ++k) {
        const Prim& pr = prims[k];
        const unsigned tx0 = pr.bx0 >> kTileLog2, tx1 = pr.bx1 >> kTileLog2;
        const unsigned ty0 = pr.by0 >> kTileLog2, ty1 = pr.by1 >> kTileLog2;
        if ((tx0 ^ tx1) == 0 && (ty0 ^ ty1) == 0) {
            ++count[ty0 * tiles_x + tx0];
            continue;
        }
        for (unsigned ty = ty0; ty <= ty1; ++ty)
            for (unsigned tx = tx0; tx <= tx1; ++tx) ++count[ty * tiles_x + tx];
    }
    for (std::size_t t = 0; t < ntiles; ++t) ch.offsets[t + 1] += ch.offsets[t];
    ch.items.resize(ch.offsets[ntiles]);
    ch.cursor.assign(ch.offsets.begin(), ch.offsets.end() - 1);
    std::uint32_t* const cursor = ch.cursor.data();
    std::uint32_t* const items = ch.items.data();
    for (std::size_t k = 0; k < ch.nprims; ++k) {
        const Prim& pr = prims[k];
        const unsigned tx0 = pr.bx0 >> kTileLog2, tx1 = pr.bx1 >> kTileLog2;
        const unsigned ty0 = pr.by0 >> kTileLog2, ty1 = pr.by1 >> kTileLog2;
        const std::uint32_t item = static_cast<std::uint32_t>(k);
        if ((tx0 ^ tx1) == 0 && (ty0 ^ ty1) == 0) {
            items[cursor[ty0 * tiles_x + tx0]++] = item;
            continue;
        }
        for (unsigned ty = ty0; ty <= ty1; ++ty)
            for (unsigned tx = tx0; tx <= tx1; ++tx) items[cursor[ty * tiles_x + tx]++] = item;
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
    const std::size_t stride = 3 * std::size_t(ds.prim_attrs);
    for (std::size_t c = 0; c < nchunks; ++c) {
        const Chunk& ch = chunks[c];
        for (std::uint32_t i = ch.offsets[t]; i < ch.offsets[t + 1]; ++i) {
            const std::uint32_t k = ch.items[i];
            raster_in_rect(ds, ch.prims[k], ch.attrs.data() + k * stride, x0, y0, x1, y1, fb.color, fb.depth, fb.ids);
        }
    }
}

// Which thread rasterizes which tile: scheduling only, never a byte (a tile's pixels depend on its prims
// alone). Measured on this project's 2-core machine (a virtual one, where a cache line that moves between the
// cores costs as much as a miss to memory): with tiles handed out in any order, each thread reads about half
// of its prims from the other core's set-up (and set-up rewrites prims the other core read last frame), and
// two threads drew the 100k-triangle sphere of `facetex bench raster` 1.45× faster than one; with set-up and
// the vertex stage blocked and each tile drawn by the thread that set up most of its prims, 1.92× (set-up
// 2.7 → 1.1 ms and the tiles 8.9 → 7.4 ms at two threads; the full-screen quad 1.36× → 1.80×). The tiles,
// sorted by the mean set-up slot of their prims (stable: ties keep the item order), are split into blocks of
// equal estimated cost for parallel_for_blocked, whose block k runs on slot k.
struct TileSchedule {
    std::vector<std::int64_t> item;  // work items of rasterize_tile (column-major tile numbers), in order
    std::vector<std::int64_t> cost;  // estimated cost of each, in prim draws
};
// Relative costs on the fast path (measured: the sphere and full-screen quad of `facetex bench raster`): a
// tile's clear ≈ 40 prim draws, its visit of every chunk's offsets ≈ 8.
constexpr std::int64_t kClearCost = 40, kTileCost = 8;

TileSchedule schedule_tiles(const RenderParams& p, const TileGrid& grid, const std::vector<Chunk>& chunks,
                            std::size_t nchunks) {
    const std::size_t nt = grid.ntiles;
    std::vector<std::int64_t> refs(nt, 0), slot_sum(nt, 0);
    for (std::size_t c = 0; c < nchunks; ++c) {
        const std::uint32_t* off = chunks[c].offsets.data();
        const std::int64_t slot = chunks[c].slot;
        for (std::size_t t = 0; t < nt; ++t) {
            const std::int64_t n = std::int64_t(off[t + 1] - off[t]);
            refs[t] += n;
            slot_sum[t] += n * slot;
        }
    }
    // Item j is tile (tx, ty) = (j / tiles_y, j % tiles_y), number ty·tiles_x + tx (rasterize_tile).
    TileSchedule s;
    s.item.resize(nt);
    for (std::size_t j = 0; j < nt; ++j) s.item[j] = std::int64_t(j);
    auto tile_of = [&](std::int64_t j) {
        return std::size_t(j) % std::size_t(grid.tiles_y) * std::size_t(grid.tiles_x) + std::size_t(j) / std::size_t(grid.tiles_y);
    };
    // By mean slot (a tile without prims counts as slot 0); binary64 is exact enough for an order that only
    // decides who draws a tile.
    std::vector<double> mean(nt, 0.0);
    for (std::size_t t = 0; t < nt; ++t)
        if (refs[t] > 0) mean[t] = double(slot_sum[t]) / double(refs[t]);
    std::stable_sort(s.item.begin(), s.item.end(),
                     [&](std::int64_t a, std::int64_t b) { return mean[tile_of(a)] < mean[tile_of(b)]; });
    s.cost.resize(nt);
    for (std::size_t j = 0; j < nt; ++j)
        s.cost[j] = kTileCost + (p.clear ? kClearCost : 0) + refs[tile_of(s.item[j])];
    return s;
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
    // Blocked, as set-up (below): each thread writes the vertices its set-up chunks mostly read.
    parallel_for_blocked(std::int64_t((nv + kVertexChunk - 1) / kVertexChunk), threads, [&](std::int64_t c) {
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
    // Blocked: a thread sets up the same chunks every draw, so it rewrites prims that only it wrote before,
    // and the tiles it rasterizes are chosen by where their prims were made (rasterize_tiles).
    parallel_for_blocked(std::int64_t(nchunks), threads, [&](std::int64_t c) {
        Chunk& ch = chunks[std::size_t(c)];
        ch.slot = parallel_slot();
        const std::size_t b = std::size_t(c) * kTriChunk, e = std::min(ntri, b + kTriChunk);
        setup_chunk(mesh, ds, vb, b, e, ch);
        bin_chunk(grid, ch);
    });
    return nchunks;
}

void rasterize_tiles(const DrawState& ds, const RenderParams& p, const TileGrid& grid, const std::vector<Chunk>& chunks,
                     std::size_t nchunks, int threads, Framebuffer& fb) {
    const Planes planes{fb.color.data.data(), fb.depth.data(), fb.triangle_id.data()};
    if (threads <= 0) threads = default_threads();
    if (threads <= 1) {
        for (std::int64_t item = 0; item < std::int64_t(grid.ntiles); ++item)
            rasterize_tile(ds, p, grid, chunks, nchunks, item, planes);
        return;
    }
    const TileSchedule sched = schedule_tiles(p, grid, chunks, nchunks);
    parallel_for_blocked(std::int64_t(grid.ntiles), threads, [&](std::int64_t j) {
        rasterize_tile(ds, p, grid, chunks, nchunks, sched.item[std::size_t(j)], planes);
    }, &sched.cost);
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
