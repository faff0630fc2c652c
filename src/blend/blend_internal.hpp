// Internal to multi-band blending (facetex/blend.hpp, SPEC.md 4.2): the checked setup both paths and the
// overlap statistics share. Files:
//   blend_setup.cpp  inputs checked, frames, gain tables (prepare), the result images, gain quantisation
//   blend.cpp        the streaming fast path (blend_multiband)
//   blend_ref.cpp    the reference: full pyramids per layer through the public pyramid functions
//   overlap.cpp      overlap statistics for gain compensation
//   gain.cpp         the gain solve
#pragma once

#include "facetex/blend.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace facetex::blend_detail {

// A layer's frame on the level-0 canvas: its rectangle widened to multiples of the alignment, clipped.
struct Frame {
    int x0 = 0, y0 = 0, w = 0, h = 0;
};

struct Setup {
    int cw = 0, ch = 0, cn = 0, levels = 1;
    std::vector<Frame> frames;
    std::vector<std::array<std::array<std::uint8_t, 256>, 4>> lut;  // per layer, per channel (gains)
    std::vector<bool> identity;                                      // per layer: lut is the identity
};

// Checks the layers and options (errors as blend.hpp lists them) and computes the canvas, the level count
// (use_levels; else 1, and gains are not checked), every layer's frame and its gain tables.
Result<Setup> prepare(const std::vector<BlendLayer>& layers, const BlendOptions& o, bool use_levels);

// A layer's weight at image pixel (ix, iy): the 16-bit mask, or the 8-bit mask x 257.
inline std::uint16_t mask_weight(const BlendLayer& l, int ix, int iy) {
    if (l.mask8.data) return static_cast<std::uint16_t>(l.mask8.row(iy)[ix] * 257);
    return l.mask16.row(iy)[ix];
}

// The result images of a cw x ch canvas (cn channels), zeroed.
BlendResult make_result(int cw, int ch, int cn, int levels);

}  // namespace facetex::blend_detail
