// facetex/raster.hpp — the bit-exact z-buffered textured triangle rasterizer (SPEC.md §5).
//
// Rules (GL/D3D11 style, each stated with its arithmetic in SPEC.md §5):
//   * vertex stage in binary32: clip = proj · (view · [x y z 1]) with the operation order of mat_mul_vec;
//   * homogeneous clipping against near (z ≥ −w), far (z ≤ w) and, only when a vertex leaves it, a guard band
//     |x|, |y| ≤ kGuardBandNdc · w; intersections are always computed from the inside vertex toward the
//     outside one, so an edge shared by two triangles is cut identically in both;
//   * viewport: OpenGL window coordinates (origin bottom-left, pixel centres at +0.5), depth range [0, 1];
//     window y is flipped to image rows once, when a fragment is written (row = height − 1 − y);
//   * snapping: window x, y × 256 rounded to nearest, ties to even (8 sub-pixel bits);
//   * coverage: 64-bit integer edge functions at pixel centres, top-left fill rule (top = horizontal edge with
//     the interior below it in the output image; left = interior to its right) → watertight, no double hits;
//   * depth: binary32, screen-linear from the integer edge values, clamped to [0, 1]; LESS (default) or LEQUAL;
//   * attributes: perspective-correct from the integer edge values in a fixed binary32 operation order;
//   * texturing: texel centres at u·W − 0.5, coordinates rounded to 8 fractional bits, integer bilinear lerp
//     with 8-bit weights rounded after each direction ((a·(256−f) + b·f + 128) >> 8, llvmpipe's rule); wrap
//     repeat / clamp-to-edge / mirrored repeat; OBJ v = 0 is the bottom row (flipped in the sampler only).
// Two implementations produce the same bytes: render() (binned into 64×64 tiles, one thread per tile,
// triangles in submission order within each tile) and render_reference() (per-pixel edge tests over each
// triangle's bounding box, one thread, no binning, written separately from SPEC.md §5 and sharing none of the
// fast path's byte-deciding code) — tests check they agree, and tools/mutation-check that they would notice a
// small mistake in the fast path.
#pragma once

#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/mesh.hpp"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace facetex {

// ---------------------------------------------------------------------------------------------------------
// Fixed-point budget (llvmpipe lp_rast.h style: every limit derived, every derivation static_assert'ed).
// ---------------------------------------------------------------------------------------------------------
namespace raster_limits {

constexpr int kSubpixelBits = 8;                       // window x, y snapped to 1/256 pixel
constexpr std::int32_t kSubpixelScale = 1 << kSubpixelBits;
constexpr int kMaxTargetLog2 = 14;                     // framebuffer and viewport extents ≤ 16384
constexpr int kMaxTarget = 1 << kMaxTargetLog2;
constexpr int kGuardBandNdcLog2 = 5;                   // guard band |x|,|y| ≤ 32·w in clip space
constexpr float kGuardBandNdc = static_cast<float>(1 << kGuardBandNdcLog2);
// After guard-band clipping |x_ndc| ≤ 32 (up to float rounding), so |x_window| ≤ 32·(W/2) + (x0 + W/2) ≤
// 2^(5+13) + 2^14 < 2^19 pixels for any viewport inside the maximum target. One more bit absorbs the
// rounding of the clipped coordinates; snapped coordinates are also clamped to ±kMaxFixed (never active for
// a correctly clipped vertex, it only guarantees the integer budget below for any input).
constexpr int kWindowLog2 = 20;
constexpr int kFixedLog2 = kWindowLog2 + kSubpixelBits;           // |X|, |Y| ≤ 2^28 in 1/256 px
constexpr std::int32_t kMaxFixed = std::int32_t(1) << kFixedLog2;
// Edge deltas and pixel-to-vertex offsets are differences of two such values: |d| ≤ 2^29. An edge function
// E = dx·py − dy·px is a difference of two products: |E| ≤ 2·2^29·2^29 = 2^59. The doubled triangle area
// A = e0 + e1 + e2 obeys the same bound. Stepping E by one pixel adds |256·d| ≤ 2^37 and never leaves the
// bounding box of the triangle, so every intermediate stays within 2^60 < 2^63.
constexpr int kDeltaLog2 = kFixedLog2 + 1;
constexpr int kEdgeLog2 = 2 * kDeltaLog2 + 1;

static_assert(kSubpixelBits == 8, "SPEC.md §5 fixes 8 sub-pixel bits");
static_assert(kGuardBandNdcLog2 + (kMaxTargetLog2 - 1) < kWindowLog2 - 1,
              "guard band in pixels plus viewport offset must leave one bit of margin");
static_assert(kMaxTargetLog2 < kWindowLog2, "the target must lie inside the window budget");
static_assert(kDeltaLog2 <= 30, "edge deltas must fit int32 (stored per triangle)");
static_assert(kEdgeLog2 + 1 <= 62, "edge functions and steps must fit int64 with a sign bit to spare");
// The window coordinate is computed in binary32; at 2^20 px its ulp is 2^-3 px, still an integer number of
// sub-pixel units, so rounding to 1/256 px is exact there (only the float input is coarser).
static_assert(kFixedLog2 < 31, "clamped snapped coordinates must convert from float to int32 without overflow");

constexpr int kTileLog2 = 6;                            // 64×64-pixel tiles for binning
constexpr int kTileSize = 1 << kTileLog2;

}  // namespace raster_limits

// ---------------------------------------------------------------------------------------------------------
// Textures and the sampler (the exact rule the renderer uses; exported so texture baking samples photos the
// same way).
// ---------------------------------------------------------------------------------------------------------

// RGBA8 texels packed as R | G << 8 | B << 16 | A << 24; row 0 = top row of the image; tightly packed.
struct Texture {
    int width = 0;
    int height = 0;
    std::vector<std::uint32_t> texels;  // width * height
};

// Converts an 8-bit image of 1–4 channels (grey, grey+alpha, RGB, RGBA) to a Texture: grey is replicated to
// R, G, B; missing alpha is 255. Contract: width, height ≥ 1.
Texture make_texture(ConstImageView img);

enum class Filter { nearest, bilinear };
enum class Wrap { repeat, clamp, mirror };
// Mipmapping (SPEC.md §5.11): none = level 0 only (GL_NEAREST / GL_LINEAR); nearest = the one level the LOD
// rounds to (GL_*_MIPMAP_NEAREST); linear = the two levels around it, lerped with the LOD's 8-bit fraction
// (GL_*_MIPMAP_LINEAR). `filter` is the filter within a level and the magnification filter, so
// {bilinear, linear} = trilinear (GL_LINEAR_MIPMAP_LINEAR), {nearest, nearest} = GL_NEAREST_MIPMAP_NEAREST.
enum class MipFilter { none, nearest, linear };

struct Sampler {
    Filter filter = Filter::bilinear;
    Wrap wrap = Wrap::repeat;
    MipFilter mip = MipFilter::none;
    // GL_TEXTURE_LOD_BIAS, GL_TEXTURE_MIN_LOD, GL_TEXTURE_MAX_LOD; each rounded once to 1/256 of a level
    // (SPEC.md §5.11). Contract-checked by render(): |lod_bias| ≤ 16, min_lod ≤ max_lod, all finite.
    float lod_bias = 0.0f;
    float min_lod = -1000.0f;
    float max_lod = 1000.0f;
};

// The oracle's own mip chain (SPEC.md §5.11): levels 1..q of `base` (level 0 is base itself),
// q = floor(log2(max(W, H))); level d+1 is max(1, W_d >> 1) × max(1, H_d >> 1), texel (i, j) the 2×2 box of
// level d's texels (min(2i + a, W_d − 1), min(2j + b, H_d − 1)), a, b ∈ {0, 1}, per channel (sum + 2) >> 2
// (an odd level's last column / row is not read unless the level is 1 wide / high). Every channel alike,
// sRGB textures included (the stored bytes are averaged). Ports upload these levels (glGenerateMipmap is
// implementation-defined). Contract: base is 1..65536 per side.
std::vector<Texture> make_mip_chain(const Texture& base);

// sRGB (SPEC.md §5.12). decode: the 8-bit sRGB value c to 16-bit linear, round(65535·L(c/255)) with L the
// sRGB EOTF (c/255 ≤ 0.04045: /12.92, else ((s + 0.055)/1.055)^2.4), as a 256-entry table.
// encode: 16-bit linear x to the 8-bit sRGB value nearest to 255·L⁻¹(x/65535) = the number of c in 1..255
// with x ≥ threshold[c], threshold[c] = ceil(65535·L((c − 0.5)/255)) (threshold[0] = 0, unused).
// log2 table (SPEC.md §5.11): t[i] = ceil(2^23 · 2^(i/128)), i = 0..127 (t[0] = 2^23).
// No entry of any table is within 10^-4 of a rounding tie (checked at 60 digits when they were made).
const std::uint32_t* srgb_decode16_table();      // 256 entries, 0..65535
const std::uint32_t* srgb_encode16_thresholds();  // 256 entries
const std::uint32_t* lod_log2_thresholds();       // 128 entries
std::uint32_t srgb_decode16(std::uint32_t c8);    // table lookup; contract c8 ≤ 255
std::uint32_t srgb_encode16(std::uint32_t x16);   // binary search of the thresholds; contract x16 ≤ 65535
// floor(128·log2(x)) for a positive finite binary32 x (= floor(256·log2 ρ) for x = ρ²), exact: x = M·2^(e−23)
// with M the 24-bit significand (subnormals normalised), result 128·e + #{i ∈ 1..127 : M ≥ t[i]}.
std::int32_t lod_log2_fixed(float x);

// Samples at OBJ texture coordinates (u to the right, v = 0 at the BOTTOM row): SPEC.md §5.8. Returns the
// packed RGBA8 texel value (alpha filtered like the colour channels). This is the renderer's own sampler, so
// texture baking that samples photos through it matches rendered pixels exactly.
// Contract (all three samplers): 1 ≤ width, height ≤ 65536 and texels.size() == width · height.
std::uint32_t sample_texture(const Texture& tex, float u, float v, const Sampler& s);

// Samples at image coordinates in pixels (row 0 = top, pixel (i, j) covers [i, i+1) × [j, j+1), centre at
// +0.5): the same integer rule with S = rne(x·256) − 128 (bilinear) or floor(x·256) − 128 (nearest) and no
// row flip. For sampling photos at projected positions.
std::uint32_t sample_image(const Texture& tex, float x, float y, const Sampler& s);

// The fixed-point core shared by both: s_fixed, t_fixed are texel coordinates with 8 fractional bits whose
// integer part 0 is the centre of texel column 0 / texel row 0 counted from the TOP (flip_rows = false) or
// from the BOTTOM (flip_rows = true). Nearest uses s_fixed + 128 >> 8 (texel containing the point).
std::uint32_t sample_fixed(const Texture& tex, std::int32_t s_fixed, std::int32_t t_fixed, bool flip_rows,
                           const Sampler& s);

// ---------------------------------------------------------------------------------------------------------
// Framebuffer
// ---------------------------------------------------------------------------------------------------------

struct Rgba8 {
    std::uint8_t r = 0, g = 0, b = 0, a = 0;
};

// Colour, depth and triangle-id planes of the same size; all three row 0 = TOP (window row y is stored at
// image row height − 1 − y).
struct Framebuffer {
    Image color;                            // RGBA8, width × height × 4
    std::vector<float> depth;               // width * height, binary32 window depth in [0, 1]
    std::vector<std::uint32_t> triangle_id; // width * height, index into Mesh::triangles, kNoIndex = none

    Framebuffer() = default;
    // Allocates and clears (colour = background, depth = 1, ids = kNoIndex). Contract: 1 ≤ w, h ≤ kMaxTarget.
    Framebuffer(int w, int h, Rgba8 background = {0, 0, 0, 0});
    int width() const { return color.width; }
    int height() const { return color.height; }
    void clear(Rgba8 background, float depth_value = 1.0f);
};

// ---------------------------------------------------------------------------------------------------------
// Render state
// ---------------------------------------------------------------------------------------------------------

enum class Cull { none, back, front };            // front = counter-clockwise in window coordinates (GL)
enum class DepthFunc { less, lequal, always };
enum class Blend { none, alpha };                 // alpha = glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)
enum class Shade {
    unlit,    // texture colour (flat_color when there is no texture or the mesh has no texcoords)
    color,    // interpolated vertex colour (Mesh::colors; white when absent)
    flat,     // flat_color everywhere
    lambert,  // (texture or flat_color) × (ambient + diffuse · max(n·l, 0)), n = normalised interpolated normal
};

// Viewport in window coordinates (origin bottom-left, GL glViewport). width = height = 0 means the whole
// framebuffer. Fragments outside the viewport or the framebuffer are discarded (scissor = viewport).
struct Viewport {
    int x = 0, y = 0, width = 0, height = 0;
};

struct RenderParams {
    glm::mat4 view{1.0f};         // world (= mesh coordinates) → eye; column-major (GLM)
    glm::mat4 proj{1.0f};         // eye → clip
    Viewport viewport;
    Cull cull = Cull::none;
    DepthFunc depth_func = DepthFunc::less;
    bool depth_write = true;
    Shade shade = Shade::unlit;
    const Texture* texture = nullptr;  // not owned
    Sampler sampler;
    Rgba8 flat_color{200, 200, 200, 255};
    glm::vec3 light_dir{0.0f, 0.0f, 1.0f};  // world-space direction TOWARD the light; normalised at use
    float ambient = 0.3f;
    float diffuse = 0.7f;
    bool wireframe = false;        // overlay: fragments within wire_width/2 px of a mesh edge get wire_color
    Rgba8 wire_color{0, 0, 0, 255};
    float wire_width = 1.0f;       // pixels, > 0
    int threads = 0;               // 0 = default_threads(); never changes the bytes
    // Clear the framebuffer (colour = clear_color, depth = 1, ids = kNoIndex) before drawing, like glClear
    // followed by the draw; the fast path clears each tile in the thread that draws it.
    bool clear = false;
    Rgba8 clear_color{0, 0, 0, 0};
    // GPU features ports differ in (SPEC.md §5.11–5.13; all off by default, and off they change no byte):
    // sampler.mip above; the texture's mip levels 1..q as make_mip_chain(*texture) gives them (null: the draw
    // makes them; when given they must have those sizes); the texture stored as sRGB (SRGB8_ALPHA8: RGB
    // decoded to 16-bit linear before filtering); the colour target stored as sRGB (GL_FRAMEBUFFER_SRGB:
    // written through the encode rule, read back through decode for blending); alpha blending
    // (glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA) on every channel, alpha included).
    const std::vector<Texture>* mip_levels = nullptr;  // not owned
    bool srgb_texture = false;
    bool srgb_target = false;
    Blend blend = Blend::none;
};

// Counters of one draw (identical for both implementations).
struct RenderStats {
    std::uint64_t triangles_in = 0;       // mesh triangles submitted
    std::uint64_t triangles_clipped = 0;  // triangles that went through the clipper
    std::uint64_t triangles_setup = 0;    // triangles (after clipping) with area ≠ 0, not culled, overlapping the scissor
    std::uint64_t triangles_culled = 0;   // removed by face culling
};

// Draws `mesh` into `fb` (which is not cleared: draws accumulate as in GL). Errors (fb unchanged): index out
// of range in mesh.triangles, viewport or framebuffer outside the limits, wire_width ≤ 0.
Status render(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats = nullptr);

// The SIMD level of the fast path's textured-unlit kernels for a draw started now: 0 scalar, 1 SSE2,
// 2 AVX2 — the best this CPU has, capped by $FACETEX_SIMD (scalar | sse2 | avx2; any other value: no cap).
// Every level gives the same bytes; this only tells which one runs (benchmarks print it).
int raster_simd_level();

// Optional per-pixel attribute export of the reference path (off by default; it never changes the colour,
// depth or id planes): for the fragment that was last written to each pixel (depth test passed), the
// interpolated attributes exactly as the fragment stage used them (§5.7 — the same binary32 arithmetic, so
// sample_texture(u, v) reproduces an unlit pixel) and their analytic derivatives per window pixel, computed
// in binary64 from the same snapped edge functions (∂e_k/∂x = −256·dy_k, ∂e_k/∂y = 256·dx_k). Used by the
// GL harness (SPEC.md §7.4) to bound how far a port's own interpolation may move a texture coordinate.
struct AttributeExport {
    // Channels per pixel, in this order (row 0 = top, like the framebuffer planes):
    //   0..4   a0..a4: u, v, then colour (Shade::color, 0..1) or normal (Shade::lambert), 0 otherwise
    //   5..9   ∂a/∂x  (window x, to the right)
    //   10..14 ∂a/∂y  (window y, upward)
    // NaN in every channel where no fragment was written by this draw.
    static constexpr int kChannels = 15;
    int width = 0, height = 0;
    std::vector<float> values;  // width * height * kChannels
    // Optional fragment log (set log_fragments before the draw; not part of the file format): every fragment
    // that passed the depth test, in the order it was written (submission order), with its pixel (image
    // index y·width + x, row 0 = top), its mesh triangle and its 15 channels as above. A blending verdict
    // needs every fragment a pixel received, not only the last (SPEC.md §7.4).
    bool log_fragments = false;
    std::vector<std::uint32_t> fragment_pixel, fragment_triangle;
    std::vector<float> fragment_values;  // fragment_pixel.size() * kChannels
    // Optional primitive log (set log_primitives before the draw; not part of the file format): every fan
    // triangle the clipper makes (§5.2), in submission order, whether the set-up then keeps, culls or drops it
    // (zero area, no pixel centre): its mesh triangle and, per corner in the fan's order (before the set-up's
    // counter-clockwise reordering), the binary32 window position before snapping (§5.3: x = xn·W/2 + ox,
    // y = yn·H/2 + oy, window y up), depth z, q = 1/w and the 5 attributes. A verdict for a rasterizer that
    // snaps to fewer sub-pixel bits needs the triangles themselves, not only the pixels the oracle covered
    // (SPEC.md §7.4 "Fewer sub-pixel bits").
    struct Primitive {
        std::uint32_t triangle = 0;
        float x[3] = {}, y[3] = {}, z[3] = {}, q[3] = {};
        float a[3][5] = {};
    };
    bool log_primitives = false;
    std::vector<Primitive> primitives;
};

// The slow, obvious path (SPEC.md §5 read literally, src/raster/raster_ref.cpp): for every triangle in order, every
// pixel of its bounding box is tested with freshly computed edge functions. Its vertex stage, clipper, set-up,
// sampler and shading are its own (only the input checks are shared with render()), so comparing the two
// tests each against the other. Same bytes as render(). With `attrs`, also fills it (resized to the
// framebuffer, NaN where nothing is written) — see AttributeExport.
Status render_reference(const Mesh& mesh, const RenderParams& params, Framebuffer& fb,
                        RenderStats* stats = nullptr, AttributeExport* attrs = nullptr);

// AttributeExport as a file: the text header "facetex-attributes 1\nW H 15\n" followed by W·H·15
// little-endian binary32 values, row 0 = top, channels interleaved per pixel.
std::vector<std::uint8_t> encode_attributes(const AttributeExport& a);
Result<AttributeExport> decode_attributes(const std::vector<std::uint8_t>& bytes);

// A reusable renderer: keeps its scratch memory between draws (no allocation per frame in steady state).
// One draw at a time per Rasterizer (use one per thread to draw concurrently into different framebuffers).
class Rasterizer {
public:
    Rasterizer();
    ~Rasterizer();
    Rasterizer(const Rasterizer&) = delete;
    Rasterizer& operator=(const Rasterizer&) = delete;
    Status draw(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats = nullptr);

private:
    struct Scratch;
    Scratch* scratch_;
};

// ---------------------------------------------------------------------------------------------------------
// Matrix helpers with the operation order of SPEC.md §5.1 (never GLM's operator*, whose order is not ours to
// fix).
// ---------------------------------------------------------------------------------------------------------

// r[c][k] = ((a[0][k]·b[c][0] + a[1][k]·b[c][1]) + a[2][k]·b[c][2]) + a[3][k]·b[c][3]   (binary32)
glm::mat4 mat_mul(const glm::mat4& a, const glm::mat4& b);
// r[k] = ((m[0][k]·v.x + m[1][k]·v.y) + m[2][k]·v.z) + m[3][k]·v.w                       (binary32)
glm::vec4 mat_mul_vec(const glm::mat4& m, const glm::vec4& v);

// Depth plane export: PFM ("Pf", little-endian, rows BOTTOM to top as the PFM format stores them).
std::vector<std::uint8_t> encode_depth_pfm(const Framebuffer& fb);

}  // namespace facetex
