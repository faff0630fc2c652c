// Private to the rasterizer: the input checks of a draw (SPEC.md §5.3 limits, mesh indices, texture size),
// shared by the fast path (raster.cpp) and the reference path (raster_ref.cpp) so that both reject exactly
// the same inputs with exactly the same message. Shared on purpose and on its own: it decides whether a draw
// happens, never a byte of one — every byte-deciding step is written twice, once per path.
#pragma once

#include "facetex/raster.hpp"

namespace facetex::raster_detail {

// Success, or the error of the first bad input (framebuffer, viewport, wire width, mesh colours, mesh
// indices in triangle order, texture). Contract of a success: 1 ≤ fb sides ≤ kMaxTarget and its planes are
// allocated; the viewport (or the whole framebuffer when it is 0 × 0) lies inside the maximum target; every
// index of mesh.triangles is in range (kNoIndex allowed for texcoords and normals); colours are absent or one
// per position; the texture, if any, has 1..65536 texels per side and width · height texels.
Status validate_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb);

}  // namespace facetex::raster_detail
