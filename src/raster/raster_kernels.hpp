// The fast path's fragment kernels (SPEC.md §5.5–5.9 per covered pixel of one rectangle) and the choice
// between them (raster.cpp raster_in_rect, one dispatch for every draw). Every kernel writes the same bytes:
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

// Rasterizes prim p inside the tile rectangle [x0, x1] × [y0, y1] (window pixels, inclusive; intersected with
// the prim's bounding box here) with the kernel for ds's shade mode and SIMD level (raster.cpp).
void raster_in_rect(const DrawState& ds, const Prim& p, int x0, int y0, int x1, int y1, std::uint8_t* color,
                    float* depth, std::uint32_t* ids);

}  // namespace facetex::raster_detail
