// The native verdict for a rasterizer with fewer sub-pixel bits (SPEC.md §7.4 "Fewer sub-pixel bits"), used by
// verify.cpp when Inputs::subpixel_bits < 8.
//
// Such a port snaps each window vertex to 1/2^N px: it draws every triangle with its corners moved by up to
// d = 2^-(N+1) + 2^-9 px per axis from the oracle's binary32 window positions (the primitive log,
// AttributeExport::Primitive). The affine map carrying a triangle T onto the moved T' moves every point of T
// by a convex combination of the corner moves, at most d per axis, so
//   * a pixel centre c inside T' is the image of a point of T within d of c: c lies within L∞ distance d of
//     T ("may cover": the box B(c, d) meets T), and the port's attributes (and depth) at c are T's at a point
//     of B(c, d) — the §7.4 interval with ε = d, T's own attribute function evaluated at c;
//   * a centre whose box lies inside T, or inside a patch of triangles drawn with one orientation whose only
//     edges crossing the box are shared by two of them (watertight: a shared corner is snapped once), stays
//     covered: the boundary of the moved patch stays more than 0 from c while the corners move (it moves by
//     ≤ d), so its winding number about c stays 1 ("must cover"; a triangle whose orientation the moves could
//     flip never counts here).
// Coverage may then differ only where may ≠ must; a covered pixel's colour is judged against every triangle
// that may be the last writer there (depth: T is excluded where another triangle that certainly covers c is
// certainly nearer), or, blending, through the chain with the uncertain fragments optional.
#pragma once

#include "verify.hpp"

#include <cstdint>
#include <vector>

namespace facetex::verify {

struct SnapIndex {
    // One primitive's window triangle in binary64 (exact from its binary32 corners).
    struct Geom {
        double x[3], y[3];     // corners in the log's order
        double cross = 0.0;    // (x1 − x0)(y2 − y0) − (x2 − x0)(y1 − y0): > 0 counter-clockwise (front, GL)
        bool robust = false;   // |cross| beyond what corner moves of d can change: the orientation is certain
        bool drawn = false;    // the port may draw it (cull passes for some orientation the moves allow)
        double z0 = 0.0, zx = 0.0, zy = 0.0;  // depth plane z = z0 + zx·(wx − x0) + zy·(wy − y0) (robust only)
    };
    struct Entry {
        std::uint32_t prim;
        bool inside;  // B(c, d) lies inside the triangle (and it is drawn, robust)
    };
    double d = 0.0;
    int width = 0, height = 0;
    // The scene's depth state, for snap_pixel's filter: every part depth-tested (less / lequal) with depth
    // writes, or every part with the test off.
    bool all_tested = false, all_off = false;
    std::vector<Geom> geom;
    std::vector<std::uint32_t> first;  // per pixel (row 0 = top), into entries; width·height + 1
    std::vector<Entry> entries;        // each pixel's in submission order
};

// Every drawn primitive whose triangle the box of half-width d about a pixel centre meets, per pixel.
// Contract: prims and prim_part of one size, every part index < shadings.size().
void build_snap_index(SnapIndex& x, const std::vector<AttributeExport::Primitive>& prims,
                      const std::vector<std::uint32_t>& prim_part, const std::vector<Shading>& shadings, int width,
                      int height, double d);

// What the snapping allows at one pixel.
struct SnapPixel {
    struct Cand {
        std::uint32_t part = 0, triangle = 0, prim = 0;  // one per (part, mesh triangle): its fan shares a plane
        bool inside = false;                              // certainly covers the centre (B(c, d) inside)
    };
    bool may = false;         // some triangle may cover the centre
    bool must = false;        // the centre is certainly covered (one triangle, or a watertight patch)
    std::vector<Cand> cands;  // possible last writers (blending: possible fragments), submission order
    std::vector<std::uint32_t> patch, front, back;  // scratch, kept between pixels
    std::vector<Cand> keep;
};
// Contract: pixel < width·height of the index.
void snap_pixel(const SnapIndex& x, const std::vector<AttributeExport::Primitive>& prims,
                const std::vector<std::uint32_t>& prim_part, std::size_t pixel, bool blending, SnapPixel& out);

// The depth range the port may give primitive `prim` at the centre of `pixel`: its plane over B(c, d), ±2^-20,
// clamped to [0, 1] ([0, 1] when its orientation is not certain).
void candidate_depth(const SnapIndex& x, std::uint32_t prim, std::size_t pixel, double* lo, double* hi);

// Primitive p's attribute function at window point (wx, wy), extrapolated outside the triangle, as the 15
// channels of AttributeExport (a, ∂a/∂x, ∂a/∂y; perspective-correct with the corners' q = 1/w, binary64
// rounded once to binary32). False where the interpolated 1/w is not positive (behind the eye).
bool primitive_attributes(const AttributeExport::Primitive& p, double wx, double wy, float out[15]);

}  // namespace facetex::verify
