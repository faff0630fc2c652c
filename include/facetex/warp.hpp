// facetex/warp.hpp — the photo warp of `facetex texture --deform warp` (SPEC.md §6.16): per photo a smooth 2D
// map, a thin-plate spline through the pin residuals left by the rigid camera fit and anchored on the matte's
// contour, so that sampling the photo through it puts the person's features at the template's pixels; the
// bake then reads the warped photos. Code: src/fit/warp.cpp; the job step: src/job/job_warp.cpp.
//
// Frames: every position is in continuous pixel coordinates (x right, y down, pixel (i, j)'s centre at
// (i + 0.5, j + 0.5), SPEC.md §0.2). The warp maps a position x of the *output* frame (where the template
// projects) to the photo position x + d(x); d is the displacement the spline interpolates.
// Arithmetic: binary64, every sum in the order written, no FMA (the build's -ffp-contract=off), the logarithm
// through det_log (detmath.hpp); samples in 8-bit fixed point as the renderer's sampler (SPEC.md §5.8).
#pragma once

#include "facetex/common.hpp"
#include "facetex/image.hpp"

#include <glm/vec2.hpp>

#include <cstdint>
#include <vector>

namespace facetex {

// How the contour anchors move (SPEC.md §6.16).
enum class ContourRule {
    fixed,    // the thesis' anchoring: at the matte's contour, displacement 0 (the outline stays)
    matched,  // at the template's silhouette, pulled along the scan line to the matte's contour
};

// The constants of §6.16 (what decides bytes).
struct WarpParams {
    ContourRule contour = ContourRule::matched;  // the job's rule (warp_photo takes the silhouette or nullptr)
    double lambda = 1e-4;          // TPS regularisation, in the normalised frame (positions / max(W, H))
    int contour_lines = 32;        // rows and columns scanned for contour anchors
    double anchor_pin_gap = 1.0 / 32.0;    // anchors closer than this · max(W, H) to a pin are dropped
    double anchor_anchor_gap = 1.0 / 64.0; // ... or closer than this · max(W, H) to an anchor kept before
    int grid_cells = 64;           // the spline is evaluated on a grid of max(1, ⌊max(W, H) / grid_cells⌋) px
                                   // cells (8 px at 512²), bilinear in between
    double identity_px = 1.0 / 1024.0;     // every pin residual component within this: no warp (the identity)
};

// ---- the thin-plate spline ----

// f(u) = a0 + a1·u.x + a2·u.y + Σ_j w_j·φ(|u − c_j|²), φ(s) = s·ln s (φ(0) = 0), per component of a 2D value,
// over centres c_j in a frame scaled by 1/scale (u = x / scale for a pixel position x).
struct ThinPlateSpline {
    double scale = 1.0;                 // u = x / scale
    std::vector<glm::dvec2> centres;    // c_j, normalised (x / scale), in control-point order
    std::vector<glm::dvec2> weights;    // w_j (value units: pixels)
    glm::dvec2 a0{0.0}, a1{0.0}, a2{0.0};
};

// φ(s) = s·det_log(s) for s > 0, else 0.
double tps_kernel(double s);

// Solves A·X = B in place by Gaussian elimination with partial pivoting: in column k the row r ≥ k of the
// largest |A[r][k]| (ties: the lowest r) is swapped with row k; rows below are reduced as
// A[i][j] −= m·A[k][j], m = A[i][k]/A[k][k], j ascending; then back substitution x_i = (B_i − Σ_{j>i, ascending}
// A[i][j]·x_j) / A[i][i], i descending. A is n×n row-major, B n×nrhs row-major; on success B holds X.
// Returns false when a pivot is 0 or not finite (singular). Contract: a.size() == n·n, b.size() == n·nrhs.
bool solve_dense(int n, std::vector<double>& a, std::vector<double>& b, int nrhs);

// The spline through values[i] at points[i] (pixels; values in pixels), regularised: the (n+3)² system
//   [K + λI  P] [w]   [v]       K_ij = φ(|c_i − c_j|²) (c = point / scale), P_i = (1, c_i.x, c_i.y),
//   [Pᵀ      0] [a] = [0],
// rows and columns in point order then a0, a1, a2, both components as two right-hand sides of solve_dense.
// At a control point f(c_i) = v_i − λ·w_i (the interpolation residual is λ·|w_i|; λ = 0 interpolates).
// Errors: fewer than 3 points, or a singular system (collinear points with λ = 0, coincident points).
// Contract: points.size() == values.size(), scale > 0, lambda >= 0.
Result<ThinPlateSpline> fit_tps(const std::vector<glm::dvec2>& points, const std::vector<glm::dvec2>& values,
                                double lambda, double scale);
// f at pixel position x: ((a0 + a1·u.x) + a2·u.y) then + w_j·φ_j for j ascending, u = x / scale, per component,
// |u − c_j|² = dx·dx + dy·dy.
glm::dvec2 eval_tps(const ThinPlateSpline& tps, const glm::dvec2& x);

// ---- contour anchors ----

// A control point: at `at` (output frame) the displacement `value`.
struct WarpControl {
    glm::dvec2 at{0.0};
    glm::dvec2 value{0.0};
};

// The extremes of a mask's foreground (value ≥ 128) along scan lines, in this order: for k = 0 .. lines−1 the
// row y = ⌊(2k + 1)·H / (2·lines)⌋: its leftmost then its rightmost foreground pixel; then for each column
// x = ⌊(2k + 1)·W / (2·lines)⌋ its topmost then its bottommost; each as the pixel's centre. found[i] = false
// (and the position 0) where the line has no foreground. 4·lines entries. Contract: one channel.
void scan_extremes(const Image& mask, int lines, std::vector<glm::dvec2>& pos, std::vector<bool>& found);

// The contour anchors. fixed (silhouette == nullptr): at each found extreme c of the matte, value 0. matched:
// where both the template's silhouette mask and the matte have the extreme, at the silhouette's extreme t with
// value (m − t) (a row's: (m.x − t.x, 0); a column's: (0, m.y − t.y)). A candidate is kept unless it is within
// (strictly less than) pin_gap of one of `avoid` or anchor_gap of an anchor kept before it (Euclidean on its
// position, binary64). Contract: matte (and silhouette) one channel, the same size.
std::vector<WarpControl> contour_anchors(const Image& matte, const Image* silhouette, int lines, double pin_gap,
                                         double anchor_gap, const std::vector<glm::dvec2>& avoid);

// ---- the displacement grid and the warped image ----

// d at the nodes (C·gx, C·gy), gx = 0 .. nx−1, gy = 0 .. ny−1, nx = ⌈W/C⌉ + 1, ny = ⌈H/C⌉ + 1, row-major.
struct DisplacementGrid {
    int cell = 8;
    int nx = 0, ny = 0;
    std::vector<glm::dvec2> d;
};
// eval_tps at every node. Contract: cell ≥ 1, W, H ≥ 1.
DisplacementGrid tps_grid(const ThinPlateSpline& tps, int width, int height, int cell);
// The bilinear displacement at x: gx = clamp(⌊x.x / C⌋, 0, nx − 2), tx = (x.x − C·gx) / C (likewise y), per
// component top = d00·(1 − tx) + d10·tx, bottom = d01·(1 − tx) + d11·tx, d = top·(1 − ty) + bottom·ty.
glm::dvec2 grid_displacement(const DisplacementGrid& g, const glm::dvec2& x);
// out(i, j) = img sampled at s = p + grid_displacement(p), p = (i + 0.5, j + 0.5): S = rne(clamp(s.x·256,
// ±2^30)) − 128 (likewise T), then SPEC.md §5.8's bilinear on every channel, wrap clamp. Same size and channels.
Image warp_image(const Image& img, const DisplacementGrid& g);
// warp_image in two parts: the fixed-point sample positions (S, T) of every output pixel of a W×H image, row-major,
// interleaved; and the bilinear resampling of an image (W×H, any channel count) at them.
std::vector<std::int32_t> warp_coords(const DisplacementGrid& g, int width, int height);
Image resample(const Image& img, const std::vector<std::int32_t>& st);

// ---- one photo ----

struct PhotoWarpResult {
    bool warped = false;             // false: the identity (every residual within identity_px), images untouched
    int pins = 0, anchors = 0;       // control points: pins (duplicates of an earlier position left out) + anchors
    double rms_before_px = 0.0;      // sqrt(mean |photo_i − template_i|²)
    double rms_after_px = 0.0;       // sqrt(mean |template_i + grid_displacement(template_i) − photo_i|²)
    int grid_cell_px = 0;            // the grid's cell (0 without a warp)
    DisplacementGrid grid;           // the displacement applied (empty without a warp)
    double max_displacement_px = 0.0;  // the largest |d| over the nodes on the matte (0 without a warp):
                                       // nodes whose pixel (position clamped to the image) has matte ≥ 128
};
// Warps photo and matte (both photo-sized) so that photo_px[i] comes to template_px[i]: control points the pins
// at template_px[i] with value photo_px[i] − template_px[i] (a pin at the position of an earlier one is left
// out) and contour_anchors(matte, silhouette, ..., template_px of the kept pins) (silhouette: the template's
// coverage mask, nullptr = the fixed rule); fit_tps with p.lambda and
// scale max(W, H); tps_grid with cell max(1, ⌊max(W, H) / p.grid_cells⌋); warp_image of photo and matte. When every pin's residual has
// |dx|, |dy| ≤ p.identity_px nothing is fitted and both images stay as they are (warped = false).
// Errors: those of fit_tps. Contract: template_px.size() == photo_px.size(), photo and matte the same size.
// Whether every pin's residual has |dx|, |dy| ≤ p.identity_px (dx = photo_px.x − template_px.x, binary64): then
// warp_photo changes nothing. Contract: the sizes are equal.
bool warp_is_identity(const std::vector<glm::dvec2>& template_px, const std::vector<glm::dvec2>& photo_px,
                      const WarpParams& p = WarpParams());
Result<PhotoWarpResult> warp_photo(Image& photo, Image& matte, const Image* silhouette,
                                   const std::vector<glm::dvec2>& template_px, const std::vector<glm::dvec2>& photo_px,
                                   const WarpParams& p = WarpParams());

}  // namespace facetex
