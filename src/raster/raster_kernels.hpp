// The fast path's fragment kernels (SPEC.md §5.5–5.9 per covered pixel of one rectangle) and the choice
// between them (raster_in_rect below, one dispatch for every draw). Every kernel writes the same bytes:
//   rect_general       raster_scalar.cpp  every shade mode and the wireframe overlay, pixel by pixel
//   rect_unlit_scalar  raster_scalar.cpp  textured unlit (the texture-evaluation mode), scalar
//   rect_unlit_sse2    raster_sse2.cpp    the same, four pixels of a row at a time
//   rect_unlit_avx2    raster_avx2.cpp    the same, eight pixels (8×1 groups or 4×2 blocks)
// Common contract: [x0, x1] × [y0, y1] (window pixels, inclusive, non-empty) lies inside the prim's bounding box,
// the scissor and one tile; fc = make_frag_consts(ds, prim); color, depth and ids are the framebuffer planes
// (row 0 = top, so window row y is image row fb_h − 1 − y). The unlit kernels need ds.shade == Shade::unlit,
// ds.texture != null and no wireframe. Only pixels of the rectangle are read or written, so tiles drawn by
// different threads never touch the same pixel.
#pragma once

#include "raster_setup.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// AVX2 kernels are compiled per function (target attribute, in raster_avx2.cpp) and chosen at run time, so the
// library still runs on any x86-64 and no AVX2 code can leak into shared inline functions through the linker.
#define FACETEX_HAVE_AVX2_KERNEL 1
#define FACETEX_AVX2 __attribute__((target("avx2")))
#endif

namespace facetex::raster_detail {

void rect_general(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                  float* depth, std::uint32_t* ids);

// Every shade mode with the GPU features of SPEC.md §5.11–5.13 (mipmaps, sRGB, blending), pixel by pixel:
// draws with ds.extended take only this kernel (raster_extended.cpp), never the SIMD ones.
void rect_extended(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1, std::uint8_t* color,
                   float* depth, std::uint32_t* ids);

void rect_unlit_scalar(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                       std::uint8_t* color, float* depth, std::uint32_t* ids);

#if defined(__SSE2__)
// ext_x, ext_y: the prim's snapped extent (maxX − minX, maxY − minY in 1/256 px), which decides the exact lane
// type. Returns false (nothing drawn) when the extent is past what the SSE2 lanes hold exactly (2^20).
bool rect_unlit_sse2(const DrawState& ds, const FragConsts& fc, std::int32_t ext_x, std::int32_t ext_y, int x0,
                     int y0, int x1, int y1, std::uint8_t* color, float* depth, std::uint32_t* ids);
#endif

#if defined(FACETEX_HAVE_AVX2_KERNEL)
// As rect_unlit_sse2 (false past 2^20). Contract: the CPU has AVX2 and the texture has fewer than 2^31 texels
// (texel indices are formed in 32-bit lanes).
bool rect_unlit_avx2(const DrawState& ds, const FragConsts& fc, std::int32_t ext_x, std::int32_t ext_y, int x0,
                     int y0, int x1, int y1, std::uint8_t* color, float* depth, std::uint32_t* ids);
#endif

// The textured-unlit kernel of prim p at ds.simd_level: AVX2, then SSE2, each only when its exact edge lanes
// hold the prim's extent, else the scalar kernel.
inline void raster_unlit_rect(const DrawState& ds, const Prim& p, const FragConsts& fc, int x0, int y0, int x1,
                              int y1, std::uint8_t* color, float* depth, std::uint32_t* ids) {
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

// Rasterizes prim p, whose corner attributes setup_prim wrote to attrs, inside the tile rectangle
// [x0, x1] × [y0, y1] (window pixels, inclusive; intersected with the prim's bounding box here) with the kernel
// for ds's shade mode and SIMD level: the one dispatch of every draw, inline because the tile loop
// (raster_tile.cpp) calls it once per (prim, tile).
inline void raster_in_rect(const DrawState& ds, const Prim& p, const float* attrs, int x0, int y0, int x1, int y1,
                           std::uint8_t* color, float* depth, std::uint32_t* ids) {
    x0 = std::max(x0, int(p.bx0));
    x1 = std::min(x1, int(p.bx1));
    y0 = std::max(y0, int(p.by0));
    y1 = std::min(y1, int(p.by1));
    if (x0 > x1 || y0 > y1) return;
    FragConsts fc;
    make_frag_consts(ds, p, attrs, fc);
    if (ds.extended) rect_extended(ds, fc, x0, y0, x1, y1, color, depth, ids);
    else if (ds.shade == Shade::unlit && ds.texture && !ds.wireframe) raster_unlit_rect(ds, p, fc, x0, y0, x1, y1, color, depth, ids);
    else rect_general(ds, fc, x0, y0, x1, y1, color, depth, ids);
}

}  // namespace facetex::raster_detail
