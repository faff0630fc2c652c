// src/texture/register.hpp — sub-pixel registration of the bake's views to its reference view (SPEC.md
// §6.18). Not installed.
#pragma once

#include "facetex/raster.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace facetex {
namespace bake {

// Where one view sees one registration point (a texel of the sparse grid): photo position and base weight.
struct RegHit {
    double px = 0.0, py = 0.0;
    std::uint32_t w = 0;  // 0 = not seen; else the quantised cos^p · feather weight (1..65535)
};

// A view's flow: the photo is read at p + d(p), d = (a0 + a1·x̂ + a2·ŷ, a3 + a4·x̂ + a5·ŷ),
// x̂ = (px − W/2)/(W/2), ŷ = (py − H/2)/(H/2).
struct ViewFlow {
    std::array<double, 6> a{};
    std::uint64_t points = 0;       // overlap points the solve used (0: not registered, d = 0)
    int iterations = 0;
    double rms_before = 0.0, rms_after = 0.0;  // RMS colour residual (0..255 units, gain-corrected) over them
    bool identity() const { return a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0 && a[3] == 0.0 && a[4] == 0.0 && a[5] == 0.0; }
};

// d(p) of a flow for a W × H photo (binary64, the order written above).
inline void flow_at(const ViewFlow& f, int W, int H, double px, double py, double& dx, double& dy) {
    const double hw = 0.5 * static_cast<double>(W), hh = 0.5 * static_cast<double>(H);
    const double xh = (px - hw) / hw, yh = (py - hh) / hh;
    dx = (f.a[0] + (f.a[1] * xh)) + (f.a[2] * yh);
    dy = (f.a[3] + (f.a[4] * xh)) + (f.a[5] * yh);
}

// §6.18: per view, the flow that best maps its photo onto the reference view's at the points both see with
// weight ≥ 65535/8 (hits: points × NV, point-major), with one gain per channel as a nuisance; Gauss-Newton
// in fixed order, bounded |a0|, |a3| ≤ 2 px, |a1|, |a2|, |a4|, |a5| ≤ 1 px. The reference's flow and that of a
// view with fewer than 256 such points is 0. reference: a view index, or −1 = the view seen at most points
// (lowest index on ties).
std::vector<ViewFlow> register_views(const std::vector<const Texture*>& photos, const std::vector<RegHit>& hits,
                                     int reference);

}  // namespace bake
}  // namespace facetex
