// facetex/texture.hpp — the texturing stage: building blocks (hole filling, gutters, masks, metrics,
// labelled figures). The pipeline itself (facetex texture) is assembled from these and the other stages.
//
// Images follow image.hpp: row 0 = top, RGB(A) interleaved, 8-bit. Masks are 1-channel 8-bit, 0 = off,
// anything else = on (255 by convention).
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/mesh.hpp"
#include "facetex/project.hpp"
#include "facetex/raster.hpp"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace facetex {

class Progress;  // progress.hpp

// ---- hole filling and gutters (SPEC.md §6.8) -----------------------------------------------------------

// Gutter dilation: `iterations` passes; in each pass every texel with mask == 0 that has at least one
// 8-neighbour with mask != 0 (as of the start of the pass) takes the rounded mean of those neighbours'
// colours, per channel: (sum + count/2) / count, and becomes valid. Edits img and mask in place.
// Contract: img and mask same size, mask 1 channel. Rows on up to `threads` threads (0 = default_threads());
// the same bytes for any count.
void dilate_gutter(Image& img, Image& mask, int iterations, int threads = 1);

// Push-pull fill: every texel with mask == 0 gets a value interpolated from the valid texels around it
// (pyramid of rounded means of valid 2×2 children, then bilinear pull with weights 9/3/3/1 over 16 from the
// coarser level). Valid texels are never changed. When the mask has no valid texel the image is left as is
// and false is returned. Rows of each level on up to `threads` threads (0 = default_threads()); the same
// bytes for any count.
bool push_pull_fill(Image& img, const Image& mask, int threads = 1);

// 3×3 (8-neighbour) binary erosion, `radius` times; pixels outside the image count as off.
Image erode_mask(const Image& mask, int radius);

// ---- metrics --------------------------------------------------------------------------------------------

// Squared-error statistics of a against b over the pixels where mask != 0 (mask may be empty = all),
// first `channels` channels (RGB when 3). Combine several views by adding the fields.
struct ErrorStats {
    std::uint64_t pixels = 0;
    std::uint64_t sum_sq = 0;       // over channels
    std::uint64_t sum_abs = 0;      // over channels
    std::uint64_t off_by_10 = 0;    // pixels with any channel |diff| > 10
    void add(const ErrorStats& o) { pixels += o.pixels; sum_sq += o.sum_sq; sum_abs += o.sum_abs; off_by_10 += o.off_by_10; }
    double mse(int channels) const;
    double psnr(int channels) const;  // dB, MAX = 255; +inf when identical
    double mae(int channels) const;
};
ErrorStats error_stats(ConstImageView a, ConstImageView b, ConstImageView mask, int channels);

// CIE L*a*b* (D65) of an 8-bit sRGB colour, computed with detmath only (no libm). L in 0..100.
void srgb_to_lab(const std::uint8_t rgb[3], double lab[3]);
// CIE76 colour difference.
double delta_e76(const std::uint8_t a[3], const std::uint8_t b[3]);

// ---- figures --------------------------------------------------------------------------------------------

// Draws ASCII text (stb_easy_font's glyphs: 6 units per character, 12 per line) at integer scale into an
// RGB(A) image, top-left corner (x, y), clipped to the image.
void draw_text(Image& img, int x, int y, const std::string& text, const std::uint8_t rgb[3], int scale = 2);
// Width/height in pixels of text drawn at `scale`.
int text_width(const std::string& text, int scale = 2);
int text_height(const std::string& text, int scale = 2);

// A labelled contact sheet: panels scaled (box filter down, nearest up) to fit cells of cell_w×cell_h,
// laid out `columns` per row, each with its label under it, on a dark grey background. RGB output.
struct SheetPanel {
    std::string label;
    Image image;  // 1, 3 or 4 channels (alpha composited over the background)
};
Image contact_sheet(const std::vector<SheetPanel>& panels, int columns, int cell_w, int cell_h);
// A panel as contact_sheet scales it into a cell_w×cell_h cell: the largest size inside the cell with the
// image's aspect (integer division), by resize_fit. A thumbnail is its own thumbnail (resizing to the same
// size copies), so a sheet of thumbnails is the sheet of the images, byte for byte: the job makes each
// panel's thumbnail beside its figure and frees the figure before the sheet.
Image sheet_thumbnail(ConstImageView img, int cell_w, int cell_h);

// Nearest/box resampling of an 8-bit image to w×h (box average when shrinking by an integer-or-more factor
// on an axis, nearest when enlarging), integer arithmetic, rounding (sum + n/2) / n.
Image resize_fit(ConstImageView img, int w, int h);

// ---- baking a texture atlas from photos (SPEC.md §6.3–6.7) -------------------------------------------------

// One input photo with its matte and camera.
struct BakeView {
    std::string name;   // "left", "front", "right", ...
    Image photo;        // RGB (3 channels), camera.width × camera.height
    Image matte;        // 1 channel, photo size: 0 = background … 255 = foreground
    Camera camera;
};

enum class ViewAssign {
    weighted,   // every visible view contributes with its per-texel weight (multi-band blended)
    best_view,  // per triangle the view with the highest summed weight, smoothed, seams multi-band blended
};

enum class GainMode { none, automatic };

// De-lighting (SPEC.md §6.17): none = the samples as the photos give them; automatic = per view a smooth
// shading in the surface normal estimated jointly from all views and divided out of that view's samples.
enum class DelightMode { none, automatic };

// best_view: how the per-triangle choice is regularised (SPEC.md §6.7).
enum class SeamRule {
    mrf,       // seam-aware labelling (Lempitsky & Ivanov 2007): alpha-expansion over an integer MRF
    majority,  // the older rule: smoothing_passes neighbour-majority passes
};

// A box in mesh coordinates, or (uv = true) a rectangle [lo.x, hi.x] × [lo.y, hi.y] in the mesh's texture
// coordinates; the report gives the seam length inside it (measurement only, never a cost).
struct SeamRegion {
    std::string name;
    glm::dvec3 lo{0.0}, hi{0.0};
    bool uv = false;
};

// The thesis' method (SPEC.md §6.4): parts by the x split, each taken only from its own photo through the
// thesis' projection (3.5) followed by a per-part affine map to photo pixels; no z-buffer, no view angle.
struct ThesisBake {
    ThesisParams params;
    ThesisResult result;                            // thesis_parametrize(mesh, params)
    // Per part: px = a[0]·xp + a[1], py = a[2]·yp + a[3] (xp, yp from (3.5)); fitted to the cameras or
    // derived from params.map.
    std::array<std::array<double, 4>, 3> affine{};
    std::array<int, 3> view_of_part{{0, 1, 2}};     // view index per ThesisPart (left, middle, right)
    double seam_band = 0.08;                        // gains use texels within this share of the x extent of a split
};

// How a texel's colour is read from a photo (SPEC.md §6.5): the renderer's bilinear sampler (the rule before
// 2026-12-21), or a separable 4×4 Catmull-Rom / 6×6 Lanczos-3 kernel in fixed point.
enum class PhotoKernel { bilinear, bicubic, lanczos3 };
// Sub-pixel registration of the views to the reference view before sampling (SPEC.md §6.18).
enum class ViewRegistration { none, automatic };

struct BakeOptions {
    int texture_size = 2048;                 // square atlas, 16..8192
    PhotoKernel kernel = PhotoKernel::bicubic;         // photo reconstruction kernel (§6.5)
    ViewRegistration registration = ViewRegistration::none;  // per-view affine flow (§6.18; automatic measured
                                                             // worse with fitted cameras)
    bool footprint_weight = false;           // weight × the texel's projected area relative to the view that
                                             // sees it largest (§6.5; measured no better on lps_flat)
    ViewAssign assign = ViewAssign::weighted;
    double grazing_cos = 0.15;               // a view is not used where cos(view angle) < this (≈ 81°)
    int cos_power = 2;                       // weight ∝ cos^p
    int feather_px = 8;                      // weight ramps over this distance from matte / occlusion edges
    int matte_min = 250;                     // photo pixels with matte < this are background or mixed
    double depth_tolerance = 0.004;          // visibility: relative to the mesh bounding-box diagonal
    GainMode gains = GainMode::automatic;
    int reference_view = -1;                 // automatic gains are divided by this view's (its gain = 1);
                                             // -1 = none (the solver's prior keeps the mean gain near 1)
    std::vector<double> manual_gains;        // empty, or one multiplier per view on top of the automatic gain
                                             // (the thesis' illumination buttons; 1 = unchanged, > 1 brighter)
    int blend_levels = 0;                    // 0 = 1 for weighted (a per-texel weighted mean), else
                                             // default_blend_levels(texture_size); 1..16 as given
    SeamRule seam_rule = SeamRule::mrf;      // best_view: seam-aware MRF (default) or neighbour majority;
                                             // mrf holds 20·(T+1)² bytes of summed-area tables per view in turn
    int smoothing_passes = 2;                // best_view, majority: neighbour-majority passes over triangle adjacency
    int mrf_cycles = 4;                      // best_view, mrf: at most this many expansion cycles over the views
    int mrf_data_weight = 8388608;           // mrf: data cost of a mean-area triangle seen at weight 0 vs 1
    int mrf_feature_weight = 512;            // mrf: photo-structure term per unit of colour difference
    int mrf_feature_floor = 0;               // mrf: structure below this (per point) costs nothing
    int mrf_unseen_factor = 4;               // mrf: a view that sees none of a triangle may take it at this
                                             // many times a weight-0 view's data cost (0 = it cannot); its
                                             // texels then come from that view's hole-filled layer
                                             // (0 is used with blend_levels = 1, which has no layers)
    std::vector<SeamRegion> seam_regions;    // report only: seam length inside each box
    std::vector<std::uint8_t> face_core;     // mrf: per triangle 1 in the face core (landmarks.hpp face_core,
                                             // from --mesh-landmarks), empty = none: the view that sees the
                                             // core most takes every core triangle it sees (SPEC.md §6.7)
    int gutter_px = 8;                       // dilation of chart borders before the push-pull fill
    int threads = 0;                         // never changes a byte
    const ThesisBake* thesis = nullptr;      // set: the thesis' method instead of pinhole cameras
    DelightMode delight = DelightMode::none;  // sampling option: prepare_bake de-lights the samples
    Progress* progress = nullptr;            // optional, never changes a byte: the stages of
                                             // bake_progress_stages (prepare_bake and finish_bake in turn)
};

// One seam: adjacent texels whose dominant views are view_a and view_b.
struct SeamReport {
    int view_a = 0, view_b = 0;
    std::uint64_t edges = 0;        // adjacent texel pairs across the seam
    double delta_e_before = 0.0;    // mean CIE76 ΔE across it in the hard cut of raw samples
    double delta_e_after = 0.0;     // ... in the final texture (gains + blending)
};

// What de-lighting did (SPEC.md §6.17).
struct DelightReport {
    bool applied = false;                          // the samples were divided by the shadings
    std::string skipped;                           // automatic but not applied: why ("" otherwise)
    int degree = 0;                                // polynomial degree D of the basis ((D + 1)² functions)
    std::string basis;                             // the model in words
    std::vector<std::vector<double>> coefficients; // per view: ambient A, diffuse B, light l (x, y, z):
                                                   // s(n) = A + B·max(n·l, 0), max over seen normals = 1
    std::vector<double> shading_min, shading_max;  // per view over the texels it has a sample for
    std::vector<double> exposure;                  // per view: exposure × light strength / the reference's
    std::uint64_t fit_texels = 0;                  // texels of the fit grid with a usable sample
    std::uint64_t samples = 0;                     // samples divided
    std::uint64_t floored = 0;                     // ... whose shading was raised to the floor
    std::uint64_t clamped = 0;                     // ... with a channel above 255 after the division
    double clamped_fraction = 0.0;                 // clamped / samples
    double ratio_cost_constant = 0.0;              // the ratio equations' cost with constant shadings
    double ratio_cost_lit = 0.0;                   // ... with the lights found (applied when < 0.5 × constant)
};

// One view's registration (SPEC.md §6.18): the photo is read at p + d(p), d affine in the normalised pixel
// coordinates x̂ = (px − W/2)/(W/2), ŷ likewise: d = (a0 + a1·x̂ + a2·ŷ, a3 + a4·x̂ + a5·ŷ).
struct ViewRegistrationReport {
    std::array<double, 6> flow{};
    std::uint64_t points = 0;                  // overlap points with the reference (0: not registered)
    int iterations = 0;
    double rms_before = 0.0, rms_after = 0.0;  // RMS residual (0..255) over them, before and after
};

struct BakeReport {
    std::vector<ViewRegistrationReport> registration;  // per view (empty without registration)
    // Gains applied per view and channel: texture value = photo value × gain (so a view photographed at
    // exposure e gets gain ≈ 1/e); automatic gains times the manual ones.
    std::vector<std::array<double, 4>> gains;
    std::vector<std::uint64_t> view_texels;    // texels whose largest weight came from each view
    std::vector<std::uint64_t> view_triangles; // best_view: triangles assigned to each view
    std::uint64_t atlas_texels = 0;            // texels covered by a mesh triangle in UV space
    std::uint64_t visible_texels = 0;          // ... front-facing and unoccluded inside some photo
    std::uint64_t seen_texels = 0;             // ... that got a colour from some view (weight > 0)
    std::uint64_t filled_texels = 0;           // atlas texels filled by gutter dilation / push-pull
    std::uint64_t green_texels = 0;            // atlas texels with G > max(R, B) + 8 (key colour leaking in)
    double coverage = 0.0;                     // seen / visible: share of the visible surface textured
    double seam_delta_e_before = 0.0;          // mean CIE76 ΔE between views over texels two views see (raw)
    double seam_delta_e_after = 0.0;           // ... after gain compensation
    std::vector<SeamReport> seams;             // per pair of views: the colour step across their seam
    // best_view: per triangle the chosen view (-1: no view sees it), and the seam on the mesh: edges shared
    // by two triangles with different views (both chosen), their total 3D length, and the length of those
    // edges clipped to each of BakeOptions::seam_regions.
    std::vector<std::int32_t> triangle_view;
    std::uint64_t seam_mesh_edges = 0;
    double seam_length = 0.0;
    std::vector<double> seam_length_in_region;
    std::int64_t mrf_energy_initial = 0, mrf_energy_final = 0;  // mrf: energy of the argmax and the result
    int mrf_cycles_run = 0;
    std::uint64_t mrf_unseen_triangles = 0;  // mrf: triangles labelled with a view that sees none of them
    int face_core_view = -1;                 // mrf with a face core: the view that owns it (-1: none)
    std::uint64_t face_core_triangles = 0;   // ... core triangles some view sees (MRF nodes)
    std::uint64_t face_core_owned = 0;       // ... of those, the ones the owner sees: fixed to it
    int blend_levels = 0;
    DelightReport delight;
};

struct BakeResult {
    Image texture;       // RGB, texture_size², row 0 = top (v = 1)
    Image atlas_mask;    // 1 channel: 255 where a triangle covers the texel centre in UV space
    Image seen_mask;     // 1 channel: 255 where at least one view contributes
    Image source_map;    // RGB: per texel, the colour of the view with the largest weight (figure)
    Image weight_map;    // 1 channel: the largest weight, 0..255 (figure)
    // De-lighting applied (report.delight.applied), else empty: per view its shading s_v at every atlas texel
    // with a triangle (⌊255·s + 0.5⌋ clamped, 255 elsewhere), and the samples' weighted mean shading per
    // texel (255 where no view has a sample): texture × shading / 255 is the atlas with the light left in.
    std::vector<Image> view_shading;
    Image shading;
    BakeReport report;
};

// The atlas with the light left in: per texel and colour channel `(c·s + 127) / 255` (integers), c the
// texture's channel, s the BakeResult::shading byte (alpha, if any, as it is). `shading` must be 1 channel and
// the texture's size. The figure delight_shaded_atlas.png and the viewer's 'l' key show it.
Image shaded_atlas(const Image& texture, const Image& shading);

// Two phases, so gains and blending can be changed without sampling the photos again (the viewer's
// illumination buttons, figure 5.3): prepare_bake() rasterizes the atlas and samples every view (sampling
// options: texture_size, kernel, registration, footprint_weight, grazing_cos, cos_power, feather_px,
// matte_min, depth_tolerance, thesis, delight);
// finish_bake() solves and applies gains, assigns views, blends and fills (the other options). The cache
// refers to `mesh`, which must outlive it. bake_texture() = finish_bake(prepare_bake()).
struct BakeCache;
struct BakeCacheDeleter {
    void operator()(BakeCache* c) const;
};
using BakeCachePtr = std::unique_ptr<BakeCache, BakeCacheDeleter>;
Result<BakeCachePtr> prepare_bake(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& options);
Result<BakeResult> finish_bake(const BakeCache& cache, const BakeOptions& options);

// The progress stages (progress.hpp, SPEC.md §6.12) the bake reports when options.progress is set, in order:
// "bake" (prepare_bake begins it: the atlas, each view, the texel rows; finish_bake's gains complete it),
// "seams" (best_view with SeamRule::mrf and no thesis: the MRF's costs, then each expansion) and "blend"
// (finish_bake: blend, figures' maps and seams, fill). Pass the same Progress to prepare_bake and then to
// finish_bake; the cache keeps no Progress.
std::vector<std::string> bake_progress_stages(const BakeOptions& options);

// Bakes the mesh's own UV atlas (every triangle needs texcoords) from the views. Errors: no views, a photo
// or matte of the wrong size or channel count, a mesh without textured triangles, out-of-range indices,
// manual_gains of the wrong count, options out of range.
Result<BakeResult> bake_texture(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& options);

// ---- seam-aware view labelling (SPEC.md §6.7) --------------------------------------------------------------
// Minimises E(l) = Σ_p data[p·labels + l_p] + Σ_e pairwise(e, l_a, l_b) over labellings l of n nodes with
// `labels` labels by alpha-expansion: cycles of one expansion per label in order 0..labels−1, each an exact
// s-t minimum cut (Dinic's max-flow, integer capacities; the source side is the set reachable from the source
// in the final residual graph, which every maximum flow shares), a move kept only when it lowers E; stops
// after a cycle without a change or after max_cycles. pairwise(e, a, a) must be 0 and pairwise(e, ·, ·) a
// metric (triangle inequality) for every edge; data ≥ 0, kMrfInfinity = cannot take that label. `label`
// holds the start labelling (finite data cost) and receives the result. Returns the final energy.
// progress (optional): advanced by one per expansion, at most max_cycles·labels in all.
constexpr std::int64_t kMrfInfinity = 10000000000000LL;  // 1e13
struct MrfStats {
    std::int64_t energy_initial = 0, energy_final = 0;
    int cycles = 0;
};
MrfStats alpha_expansion(std::size_t n, int labels, const std::vector<std::int64_t>& data,
                         const std::vector<std::array<std::uint32_t, 2>>& edges,
                         const std::function<std::int64_t(std::size_t edge, int a, int b)>& pairwise,
                         std::vector<std::int32_t>& label, int max_cycles, Progress* progress = nullptr);

// Length of the segment a–b inside the box (Liang–Barsky clipping, binary64).
double segment_length_in_box(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& lo, const glm::dvec3& hi);

// ---- camera from the silhouette (`--align silhouette`, SPEC.md §6.2) ------------------------------------
// An orbit camera around the mesh's bounding-box centre (yaw, pitch, roll, distance, target x and y, and
// with search_fov the vertical field of view) searched so the mesh's silhouette matches the matte: the objective is
// Σ |coverage − matte| with coverage rendered 2×2 supersampled by the facetex rasterizer, on the matte box-
// filtered by 8, 4, 2, 1; coordinate descent in a fixed parameter order, first improving step taken, all
// steps halved after a sweep without improvement, halvings_per_level times per level. Deterministic.
struct SilhouetteOptions {
    double yaw_deg = 0.0;     // start (e.g. -45 / 0 / 45 for left / front / right)
    double pitch_deg = 0.0;
    double fovy_deg = 30.0;   // start (or the value, when search_fov is false)
    bool search_fov = false;  // also search the field of view (silhouettes separate it poorly from distance)
    int halvings_per_level = 4;
    int threads = 0;
    Progress* progress = nullptr;  // optional: advanced by silhouette_progress_units(options) in all
};
struct SilhouetteFit {
    Camera camera;
    double yaw_deg = 0, pitch_deg = 0, roll_deg = 0, distance = 0, fovy_deg = 0;
    double cost = 0.0;        // final mean |coverage − matte| / 255 at the finest level
    double iou = 0.0;         // coverage at pixel centres vs matte >= 128, full resolution
    int evaluations = 0;
};
Result<SilhouetteFit> align_silhouette(const Mesh& mesh, const Image& matte, const SilhouetteOptions& options);
// The progress units one align_silhouette reports: per level k (8, 4, 2, 1) (8/k)² per step halving (the
// level's pixels relative to the coarsest), halvings_per_level halvings: 85·halvings_per_level.
std::int64_t silhouette_progress_units(const SilhouetteOptions& options);

// The RenderParams draw_textured draws with (unlit, bilinear, GL_REPEAT, no culling, depth LESS, `tex` and the
// camera's matrices): a caller that changes a setting (synth's lit photos: Lambert) starts from them.
// Contract: tex outlives the parameters.
RenderParams textured_params(const Texture& tex, const Camera& cam, int threads = 0);

// The textured mesh drawn the way OBJ viewers show it — unlit, bilinear, GL_REPEAT, no culling, depth LESS —
// into fb (not cleared) with the camera's matrices: the renders, figures, truth evaluation and synth use it.
Status draw_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, Framebuffer& fb, int threads = 0,
                     bool wireframe = false);

// Per-vertex unit normals: the mesh's own when every triangle has normal indices, else area-weighted face
// normals accumulated in triangle order (binary64), normalised. Indexed like positions.
std::vector<glm::dvec3> vertex_normals(const Mesh& mesh);

}  // namespace facetex
