// The native verdict (SPEC.md §7.4): is a port's image one the oracle's rules allow, given the oracle's own
// image and its per-pixel attributes? Coverage identical, and every covered pixel within ±1 of the oracle's
// own texture lookups (or interpolated colour, or Lambert factor) over the coordinate neighbourhood a stated
// precision allows — in the manner of dEQP's texture-lookup verifier (tcuTexLookupVerifier: a result is
// valid when some lookup at a coordinate within the stated LookupPrecision explains it).
//
// Used by `facetex verify` (any renderer's PNG against a scene file) and `facetex-oracle` (facetex-gl's native
// mode against `facetex render`).
#pragma once

#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"
#include "scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace facetex::verify {

// The stated precision (§7.4): position 2^-9 px × the oracle's derivatives, 2^-20 relative (coordBits), one
// step of the 8 fractional texel bits (uvwBits).
constexpr double kPosEps = 1.0 / 512.0;
// A rasterizer that snaps window positions to N < 8 sub-pixel bits (GL_SUBPIXEL_BITS; GL ES allows 4):
// each vertex moves by up to 2^-(N+1) px per axis more, so the position precision is 2^-(N+1) + 2^-9 px
// and coverage is judged per pixel from the triangles themselves (§7.4 "Fewer sub-pixel bits").
constexpr int kSubpixelBits = 8;
double position_eps(int subpixel_bits);
constexpr int kCoordBits = 20;
constexpr int kUvwSteps = 1;
// A port whose filter divides a texel into 2^M < 2^8 steps (Vulkan's subTexelPrecisionBits, at least 4; dEQP's
// uvwBits) rounds the texel coordinate to 2^-M texel: kUvwSteps becomes 2^(8−M) steps of 2^-8 (§7.4).
constexpr int kSubtexelBits = 8;
int uvw_steps(int subtexel_bits);
extern const char* const kNativeTolerance;
extern const char* const kSnapTolerance;  // the same for fewer sub-pixel bits

// How the oracle shades the pixels of one draw (one raster call), from its RenderParams (§5.7, §5.11–5.13).
struct Shading {
    enum Kind { flat, texture, color, lambert_texture, lambert_flat } kind = flat;
    const Texture* tex = nullptr;  // not owned; set for texture and lambert_texture
    std::vector<Texture> levels;   // mip levels 1..q (make_mip_chain) when sampler.mip ≠ none
    Sampler sampler;
    float base[4] = {200.0f, 200.0f, 200.0f, 255.0f};  // the flat colour (R, G, B, A)
    float lx = 0.0f, ly = 0.0f, lz = 1.0f;     // the light, normalised as the draw does
    float ambient = 0.3f, diffuse = 0.7f;
    bool srgb_texture = false, srgb_target = false;  // §5.12 (srgb_texture only when the draw samples)
    bool p16 = false;    // the working precision is 16-bit linear (M = 65535; §5.12), else 8-bit (M = 255)
    bool blend = false;  // §5.13 alpha blending
    bool wireframe = false;                    // no native tolerance: verify refuses such scenes
    Cull cull = Cull::none;                    // the draw's depth and cull state (fewer sub-pixel bits, §7.4)
    DepthFunc depth_func = DepthFunc::less;
    bool depth_write = true;
    int uvw_steps = kUvwSteps;                 // the port's texel-coordinate step in 2^-8 texel (uvw_steps)
};
// Contract: rp.texture (when set) outlives the Shading.
Shading shading_for(const RenderParams& rp, const Mesh& mesh);

// The mip levels a port may sample for one fragment (§7.4 "Mipmaps"): d0..d1 (0 = the texture itself), and
// whether it may lerp between two of them.
struct LodRange {
    int d0 = 0, d1 = 0;
    bool lerp = false;
};
// From the exact level-0 derivatives (sx, tx, sy, ty) = (∂u/∂x·W, ∂v/∂x·H, ∂u/∂y·W, ∂v/∂y·H) at the fragment
// and at the points a port's quad differences may evaluate them (`n` quadruples, the fragment's first).
LodRange lod_range(const Shading& s, const double (*deriv)[4], int n);

// Whether the port's pixel `got` (RGB) lies within ±1 of the oracle's interval at position precision `eps`.
// `a`: the oracle's AttributeExport pixel (15 channels); `want`: the oracle's colour (nullptr: none, for a
// fragment the oracle did not write there). *delta: the
// neighbourhood's half-width (texels for textured shading, 8-bit units for vertex colour, 0 for flat).
// lo/hi (optional): the interval before the ±1. `lod`: the fragment's levels (mipmapped shadings only).
bool within_interval(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got, double eps,
                     bool lookups, double* delta, int* lo_out = nullptr, int* hi_out = nullptr,
                     const LodRange* lod = nullptr);
// The smallest position precision that would admit the pixel: 0 when the constant terms suffice, bisected
// (20 steps) in (0, 1/16], +inf beyond.
double eps_needed(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got,
                  const LodRange* lod = nullptr);

// One pixel that fails the verdict (image coordinates, row 0 = top).
struct FailingPixel {
    int x = 0, y = 0;
    bool coverage = false;  // covered in one image only; else outside the interval
    std::uint8_t oracle[4] = {0, 0, 0, 0}, got[4] = {0, 0, 0, 0};
    int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // the interval before ±1 (interval failures)
};
// A verdict for fewer sub-pixel bits (src/cli/scene/verify_snap.cpp) keeps its per-pixel candidates here.
struct SnapIndex;

struct Report {
    int width = 0, height = 0;
    std::uint64_t covered = 0, coverage_mismatch = 0, covered_over_1 = 0, outside_interval = 0;
    int max_diff_covered = 0;
    double delta_max = 0.0, delta_over_1 = -1.0, eps_needed_px = 0.0;  // -1: no pixel beyond ±1
    int subpixel_bits = kSubpixelBits, subtexel_bits = kSubtexelBits;
    // Fewer sub-pixel bits only: pixels whose coverage differs where the snapping allows it (an edge within
    // the position precision of the centre), and covered pixels judged against another triangle than the
    // oracle's last writer (one whose moved edges may reach the centre).
    std::uint64_t coverage_allowed = 0, judged_by_candidates = 0;
    const char* delta_unit = "";  // "tx" (texels), "u8" (8-bit units) or "" (no neighbourhood)
    bool has_depth = false;
    double depth_max_diff = 0.0;  // over pixels covered by both, when depth planes were given
    std::uint64_t failing = 0;    // coverage_mismatch + outside_interval
    int bbox[4] = {0, 0, -1, -1}; // x0, y0, x1, y1 (inclusive) of the failing pixels; x1 < x0 when none
    std::vector<FailingPixel> first;  // the first `max_listed` failing pixels in row order
    Image heat;                       // RGBA8 heat map (SPEC.md §7.7), when asked
    bool pass() const { return failing == 0; }
};

struct Inputs {
    const Image* oracle = nullptr;                 // RGBA8, alpha ≠ 0 = covered
    const Image* port = nullptr;                   // RGBA8 of the same size
    const AttributeExport* attrs = nullptr;        // the oracle's (render_reference), same size
    const std::vector<std::uint32_t>* part = nullptr;  // per pixel, index into shadings (nullptr: all 0)
    const std::vector<Shading>* shadings = nullptr;
    const std::vector<std::uint32_t>* triangle = nullptr;  // per pixel, the last writer's triangle (mip κ)
    // Blending: every fragment in submission order (pixel, triangle, part, 15 channels each): scene.hpp
    // SceneAttributes' log. Needed when a shading blends; each pixel's interval is carried through its
    // fragments from the background (`background`).
    const std::vector<std::uint32_t>* frag_pixel = nullptr;
    const std::vector<std::uint32_t>* frag_triangle = nullptr;
    const std::vector<std::uint32_t>* frag_part = nullptr;
    const std::vector<float>* frag_values = nullptr;
    Rgba8 background{0, 0, 0, 0};
    const std::vector<float>* oracle_depth = nullptr;  // optional, row 0 = top
    const std::vector<float>* port_depth = nullptr;
    // The port's sub-pixel bits: 8 (the default) is §7.4's rule (coverage identical); N in 1..7 needs the
    // scene's primitive log (SceneAttributes::prims with log_primitives, and each one's part).
    int subpixel_bits = kSubpixelBits;
    int subtexel_bits = kSubtexelBits;  // reported only: the shadings carry it (scene_shadings)
    const std::vector<AttributeExport::Primitive>* prims = nullptr;
    const std::vector<std::uint32_t>* prim_part = nullptr;
    bool exact = false;          // only coverage, differences and depth (the harness's exact rows)
    bool heat = false;           // fill Report::heat
    std::size_t max_listed = 20;
};

// Contract: the images are RGBA8 of the same size, attrs (unless exact) and part of that size.
Report verify_native(const Inputs& in);

// The shading of every part of a loaded scene, in order (shading_for of part_params).
std::vector<Shading> scene_shadings(const scene::LoadedScene& ls, int subtexel_bits = kSubtexelBits);
// Points `in` at a scene's reference render (scene.hpp render_scene with attributes): its attributes, parts,
// triangles, fragment log, and the scene's background; `shadings` = scene_shadings. Both must outlive `in`.
void set_scene_inputs(Inputs& in, const scene::LoadedScene& ls, const scene::SceneAttributes& a,
                      const std::vector<Shading>& shadings);

// A depth PFM as encode_depth_pfm writes it ("Pf", W H, a negative scale = little-endian, rows bottom to
// top) as depth with row 0 = top. Errors name the file: not a PFM, another size, big-endian, short.
Result<std::vector<float>> read_depth_pfm(const std::string& path, int width, int height);

}  // namespace facetex::verify
