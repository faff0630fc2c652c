// facetex/fit.hpp — the non-rigid fit of a template head to the person in the photos (`--deform mesh`,
// SPEC.md §6.15): the template's vertices move by a smooth displacement field, carried by control nodes, so
// that each pin's template point reprojects onto its pixel in every photo; the cameras are refined together
// with the shape. The template's topology, UVs and triangles are kept: only positions change.
//
// Code: src/fit/nodes.cpp (the control nodes, the vertices' weights, the node graph),
//       src/fit/template_fit.cpp (the energy and its Levenberg–Marquardt solve).
//
// Every expression that decides an output is binary64 in the order SPEC.md §6.15 states (builds use
// -ffp-contract=off); no threads, no unordered containers.
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/mesh.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace facetex {

// ---- the deformation basis (src/fit/nodes.cpp) ----

// K control nodes on the template by farthest-point sampling: node 0 is the lowest pinned vertex (vertex 0
// without pins), node k+1 the vertex farthest (squared binary64 distance, the lowest index on ties) from nodes
// 0..k — among the pinned vertices while k + 1 < pinned_nodes (the data's detail where the data is), then among
// all. Each vertex moves by Σ_m weight[m]·D[node[m]] over
// its kNodeInfluence nearest nodes (SPEC.md §6.15 "Basis"); nodes j < k are neighbours (edges, ascending
// (j, k)) when some vertex has both among its nearest.
constexpr int kNodeInfluence = 4;
struct DeformBasis {
    std::vector<Index> node_vertex;                                   // per node: its vertex
    std::vector<std::array<Index, kNodeInfluence>> node;              // per vertex: its nearest nodes, nearest first
    std::vector<std::array<double, kNodeInfluence>> weight;           // per vertex: their weights, sum 1
    std::vector<std::array<Index, 2>> edges;                          // node graph, (j < k) ascending
    std::vector<std::vector<Index>> neighbours;                       // per node: its neighbours, ascending
};
// `pinned`: vertex ids (any order, repeats allowed), each < positions.size().
// Contract: positions non-empty, nodes >= 1. Uses min(nodes, number of distinct positions) nodes (farthest
// point sampling stops when the farthest vertex is at distance 0 of the nodes); with fewer nodes than
// kNodeInfluence, the missing slots have weight 0 and node 0.
DeformBasis make_deform_basis(const std::vector<glm::vec3>& positions, int nodes,
                              const std::vector<Index>& pinned = {}, int pinned_nodes = 0);

// ---- the fit (src/fit/template_fit.cpp) ----

// A pin: the template point Σ_m bary[m]·position[vertex[m]] (m = 0..2 in order; a vertex pin has
// vertex = {V, V, V} with bary = {1, 0, 0}) seen at `pixel` (continuous, y down).
struct FitPin {
    std::array<Index, 3> vertex{{0, 0, 0}};
    std::array<double, 3> bary{{1.0, 0.0, 0.0}};
    glm::dvec2 pixel{0.0};
};
// A view's matte outline for the contour term: the signed distance to it in pixels (> 0 outside the matte,
// < 0 inside) at the pixel centres (i + ½, j + ½), row-major, row 0 = top.
struct ContourMap {
    int width = 0, height = 0;
    std::vector<float> sdf;
};
// The map of a matte (inside: ≥ 128): 3-4 chamfer distances (two raster scans) to the nearest pixel of the
// other side, over 3, less ½ (the outline runs between pixels), negated inside.
ContourMap contour_map(const std::uint8_t* matte, int width, int height);

struct FitView {
    std::string name;
    PinholeCamera camera;      // the rigid fit's camera: the start
    std::vector<FitPin> pins;  // may be empty (the view then only keeps its camera)
    const ContourMap* contour = nullptr;  // the matte's outline (contour term), or none
};
struct TemplateFitOptions {
    int nodes = 160;                 // control nodes (make_deform_basis)
    int pinned_nodes = 96;           // of them, first, farthest-point samples of the pinned vertices
    double smooth_weight = 0.01;     // λ_L: the Laplacian term (SPEC.md §6.15)
    double rest_weight = 1e-3;       // λ_0: the displacement term (fixes the shape/camera gauge)
    int max_iterations = 30;         // LM iterations (accepted steps)
    int max_rejections = 12;         // consecutive rejected steps that end the fit
    double skip_rms_px = 1e-3;       // no fit when every view's pin RMS is at most this (an exact template)
    bool fit_cameras = true;         // refine each view's pose and the focal length(s) with the shape
    bool shared_focal = true;        // one focal length for all views (else one per view); fx = fy
    double f_min = 0.0, f_max = 0.0; // the focal range (0, 0 = unbounded); a step leaving it is clamped
    // The contour term (views with a ContourMap): λ_c Σ sdf(π(P_i))² over the template's outline vertices in
    // each view, chosen again at every iteration: vertices with a front- and a back-facing triangle whose
    // projection lies within contour_band_px of the matte's outline. Needs `faces`; 0 = off.
    double contour_weight = 0.0;
    double contour_band_px = 6.0;
    const std::vector<std::array<Index, 3>>* faces = nullptr;
    int threads = 1;                 // the contour term's coverage renders (the same bytes for any count)
};
struct TemplateFit {
    std::vector<glm::dvec3> positions;     // the fitted shape, one per template vertex (binary64)
    std::vector<PinholeCamera> cameras;    // one per view
    std::vector<double> rms_before_px;     // per view: pin RMS at the start (the rigid fit)
    std::vector<double> rms_after_px;      // per view: after the fit
    double max_displacement = 0.0;         // max over vertices of |positions − template| (model units)
    Index max_displacement_vertex = 0;
    double pixels_per_unit = 0.0;          // s: the scale that makes the displacement terms pixels
    // E = E_pins + E_smooth + E_rest (+ E_contour) (px²), at the start and at the end.
    double energy_pins_before = 0.0, energy_smooth_before = 0.0, energy_rest_before = 0.0;
    double energy_pins = 0.0, energy_smooth = 0.0, energy_rest = 0.0;
    // The contour term (0 when off): at the start (its first outline) and at the end (the outline there), and
    // per view the outline vertices at the end.
    double energy_contour_before = 0.0, energy_contour = 0.0;
    std::vector<int> outline_vertices;
    int iterations = 0;                    // accepted LM steps
    int rejected = 0;                      // rejected LM steps
    int nodes = 0;                         // control nodes used
    bool skipped = false;                  // every view's RMS <= skip_rms_px: positions and cameras as given
};
// Errors: "template fit: no pins" (no view has a pin); "template fit: a pin of view \"NAME\" is behind
// its camera" (at the start). Contract: every pin's vertex < positions.size(), positions non-empty.
Result<TemplateFit> fit_template(const std::vector<glm::vec3>& positions, const std::vector<FitView>& views,
                                 const TemplateFitOptions& options);

}  // namespace facetex
