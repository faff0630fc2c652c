// src/texture/bake_internal.hpp — what the bake's files share (not installed; the API is facetex/texture.hpp).
//
// The bake is two chains of steps (bake.cpp reads them top to bottom):
//   prepare_bake: check_bake_inputs → rasterize_atlas (§6.3) → prepare_view per view (z-buffer, usable-pixel
//                 distance, §6.4–6.5) → sample_texels (§6.4–6.5) → BakeCache        [bake_prepare.cpp]
//   finish_bake:  fusing_options → measure_coverage → solve_view_gains, overlap_delta_e (§6.6) [bake_gains.cpp]
//                 → assign_view_weights (§6.7) [bake_assign.cpp, seam_mrf.cpp] → fuse_views (§6.7) →
//                 draw_source_maps, texel_seams [bake_report.cpp] → fill_holes_and_gutters (§6.8) [bake_fuse.cpp]
//                 → count_filled_and_green
// Texel i of the T × T atlas is row i / T (row 0 = top, v = 1), column i % T; per-texel, per-view arrays are
// indexed i · NV + v.
#pragma once

#include "facetex/blend.hpp"
#include "facetex/texture.hpp"
#include "register.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace facetex {

// A weight of 1 in the 16-bit fixed point of sample weights.
constexpr std::uint16_t kWeightOne = 65535;

// Everything the photos told about the atlas; gains, assignment and blending are decided from it.
struct BakeCache {
    struct Sample {
        std::uint8_t rgb[3];
        std::uint16_t w;
    };
    const Mesh* mesh = nullptr;
    std::vector<std::string> names;
    BakeOptions prepared;                       // the options prepare_bake ran with
    int T = 0;
    std::size_t NV = 0, texels = 0;
    std::vector<std::uint32_t> texel_tri;       // mesh triangle per texel or kNoIndex
    std::vector<Sample> samples;                // texels × NV
    std::vector<std::uint8_t> visible;          // texel seen by some view at a usable angle
    std::vector<std::uint8_t> near_split;       // thesis: texel near a split plane
    DelightReport delight;                      // what de-lighting did to `samples` (§6.17)
    std::vector<Image> view_shading;            // BakeResult's, filled by de-lighting
    Image shading;
    std::vector<bake::ViewFlow> flows;          // per view its registration flow (§6.18; identity = none)
};

namespace bake {

using Sample = BakeCache::Sample;

// ---- prepare_bake's steps (bake_prepare.cpp) --------------------------------------------------------------

// The checks of bake_texture's contract (texture.hpp: "Errors: ..."), in that order; the first failing one
// is returned.
Status check_bake_inputs(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& o);
// manual_gains is empty or has one entry per view.
Status check_manual_gains(std::size_t given, std::size_t views);

// One triangle of the mesh rasterized in UV space, shifted by (du, dv) whole textures (wrapped atlases).
struct UvCopy {
    std::uint32_t tri;
    float du, dv;  // shift added to the texcoords of this copy
};
struct UvAtlas {
    std::vector<UvCopy> copies;            // in submission order
    std::vector<std::uint32_t> texel_tri;  // per texel: mesh triangle or kNoIndex
    std::vector<std::uint32_t> texel_copy; // per texel: index into copies or kNoIndex
};
// §6.3: which triangle covers each texel centre. Errors: texcoords outside [-8, 9], a failed render.
Result<UvAtlas> rasterize_atlas(const Mesh& mesh, int T, int threads);

// Length of the diagonal of the mesh's bounding box (binary64, sums left to right).
double bounding_box_diagonal(const Mesh& mesh);

// What a view knows for sampling: its z-buffer and the distance of each pixel to an unusable one.
struct ViewData {
    glm::dmat4 view{1.0}, proj{1.0};
    glm::dvec3 eye{0.0};
    Framebuffer fb;
    std::vector<std::uint16_t> dist;  // chamfer distance (1/3 px) to matte < matte_min, no surface, or a depth step
    // A pixel is sampled only when dist ≥ min_dist = 4·reach + 1 (reach: the kernel's pixels beyond the one
    // the point falls in, photo_kernel.hpp): then no pixel the kernel reads is unusable (§6.5).
    std::uint16_t min_dist = 1;
    Texture photo;
    int part = -1;                    // thesis method: the part this view textures
};
// §6.4–6.5 for view number `index`: its z-buffer (none for the thesis method), the distance map of usable
// pixels capped at max(3·feather_px, min_dist), its photo as a texture. depth_tol = depth_tolerance × box diagonal.
// Errors: a failed render (message prefixed with the view's name).
Result<ViewData> prepare_view(const Mesh& mesh, const BakeView& in, std::size_t index, const BakeOptions& o,
                              double depth_tol);

// §6.5 footprint: the photo area (pixels², up to the texel's own 3D area, common to every view) of a small
// surface patch seen at cosine `cos` from distance `dist` (|eye − P|) and depth `depth` (along the optical
// axis) by a camera of focal lengths fx·fy = fxy (pixels²): cos·fxy·dist/depth³ (perspective: the solid
// angle cos/dist² times the image area per solid angle fxy·dist³/depth³), or cos·fxy (orthographic).
inline double projected_texel_area(double cos, double fxy, double dist, double depth, bool ortho) {
    return ortho ? cos * fxy : ((cos * fxy) * dist) / ((depth * depth) * depth);
}

struct TexelSamples {
    std::vector<Sample> samples;           // texels × NV; w = 0: the view has nothing for the texel
    std::vector<std::uint8_t> visible;     // front-facing and unoccluded in at least one photo
    std::vector<std::uint8_t> near_split;  // thesis: texel near a split plane (empty otherwise)
    std::vector<ViewFlow> flows;           // per view (§6.18; all identity without registration)
};
// §6.4: the clamped barycentrics (b0, b1, b2) of the centre of texel (x, y) — u = (x + 0.5)/T, v = 1 − (y + 0.5)/T,
// minus the copy's shift — in triangle t (b1 clamped to [0, 1], b2 to [0, 1 − b1], b0 = (1 − b1) − b2).
// False when the triangle's UV area is 0.
bool texel_barycentrics(const Mesh& mesh, const Triangle& t, const UvCopy& ut, int x, int y, double inv_T,
                        double& b0, double& b1, double& b2);

// §6.4–6.5: per texel and view a sample and its weight. Rows in parallel, each writing only its own texels.
TexelSamples sample_texels(const Mesh& mesh, const UvAtlas& atlas, const std::vector<ViewData>& views,
                           const BakeOptions& o, double depth_tol);

// delight.cpp: §6.17. Estimates per view a shading polynomial in the normal from `samples` (texels × NV, the
// atlas' texel_tri / texel_copy / copies give each texel's normal as §6.4 interpolates it) and divides every
// sample by its view's shading times its exposure relative to reference_view's (−1 or out of range: view
// NV / 2) (floor, rounding, weights: SPEC.md §6.17), in place. Rows in parallel, same
// bytes for any thread count. When the fit cannot be made (fewer than 2 views, too few usable samples,
// singular equations) the samples are left as they are and report.skipped says why.
struct DelightOutput {
    DelightReport report;
    std::vector<Image> view_shading;  // BakeResult::view_shading (empty when not applied)
    Image shading;                    // BakeResult::shading
};
DelightOutput delight_samples(const Mesh& mesh, const UvAtlas& atlas, int T, std::size_t NV,
                              std::vector<Sample>& samples, int reference_view, int threads);

// ---- finish_bake's steps --------------------------------------------------------------------------------

// bake.cpp: the options finish_bake works with (see there).
BakeOptions fusing_options(const BakeOptions& prepared, const BakeOptions& options);

// bake_report.cpp: res.atlas_mask and res.seen_mask, and the report's atlas_texels, visible_texels,
// seen_texels, view_texels (the view with the largest sample weight, lowest index on ties), coverage.
// Bands of texel rows on up to `threads` threads, counts added in band order (exact integers).
void measure_coverage(const BakeCache& cache, BakeResult& res, int threads);

// bake_gains.cpp
struct ViewGains {
    std::vector<std::array<double, 4>> gains;  // per view and channel: texture = photo × gain (the report's)
    std::vector<LayerGain> applied;            // the same quantized (quantize_gain): what is applied
};
// §6.6. Errors: solve_gains' errors, a reference view that does not exist, a gain outside (0, 16].
Result<ViewGains> solve_view_gains(const BakeCache& cache, const BakeOptions& o);
struct OverlapDeltaE {
    double before = 0.0, after = 0.0;  // the report's seam_delta_e_before / _after
};
// Seam colour difference: mean CIE76 ΔE between every two views that both see a texel well (w ≥ 65535/8),
// over a fixed subsample of the texels, before and after the gains (report only).
// The ΔE terms are computed in bands on up to `threads` threads and summed in texel order, as one thread would.
OverlapDeltaE overlap_delta_e(const BakeCache& cache, const std::vector<LayerGain>& applied, int threads);

// bake_assign.cpp
// §6.7: the weight of every view at every texel (texels × NV, 0 = unused): the thesis' parts, the samples'
// weights (weighted) or one view per triangle (best_view). Writes the report's view_triangles and, for
// best_view, triangle_view, the mesh seam (seam_mesh_edges, seam_length, seam_length_in_region) and the
// mrf fields.
std::vector<std::uint16_t> assign_view_weights(const BakeCache& cache, const BakeOptions& o,
                                               const std::vector<LayerGain>& applied, BakeReport& rep);

// An edge shared by two triangles (from the sorted edge list, SPEC.md §6.7).
struct MeshEdge {
    std::uint32_t va, vb, ta, tb;  // shared vertices (va < vb), triangles (ta < tb in sorted order)
};

// seam_mrf.cpp: the seam-aware labelling (see there). score: texels × NV summed weights per triangle
// (ntri × NV); choice: per triangle the start label (−1 = no view sees it), receives the result.
void label_seam_mrf(const BakeCache& cache, const std::vector<LayerGain>& applied,
                    const std::vector<std::uint64_t>& score, const std::vector<MeshEdge>& shared,
                    const BakeOptions& o, std::vector<std::int32_t>& choice, BakeReport& rep);

// bake_fuse.cpp
struct FusedTexture {
    Image texture;   // RGB T × T; black where no view has weight
    int levels = 0;  // blend levels used (the report's blend_levels)
};
// §6.7: the per-texel weighted mean (one level) or the multi-band blend of the gain-corrected, hole-filled
// view layers. Errors: blend_multiband's.
Result<FusedTexture> fuse_views(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                const std::vector<LayerGain>& applied, const BakeOptions& o);
// §6.8: texels outside seen_mask are cleared, then filled by gutter dilation and push-pull.
// Rows on up to `threads` threads (the same bytes for any count).
void fill_holes_and_gutters(Image& texture, const Image& seen_mask, int gutter_px, int threads);

// bake_report.cpp
// res.source_map (the palette colour of the view with the largest weight) and res.weight_map (that weight
// scaled to 0..255).
// Rows on up to `threads` threads.
void draw_source_maps(const BakeCache& cache, const std::vector<std::uint16_t>& weights, BakeResult& res,
                      int threads);
// The colour step across the seams between dominant views, before (raw samples) and in `texture`.
// The ΔE terms in bands of rows on up to `threads` threads, summed in texel order as one thread would.
std::vector<SeamReport> texel_seams(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                    const Image& texture, int threads);
// The report's filled_texels and green_texels, from the final texture.
// Bands on up to `threads` threads, counts added in band order.
void count_filled_and_green(BakeResult& res, int threads);

}  // namespace bake
}  // namespace facetex
