// The rasterizer's shared arithmetic (SPEC.md §5) and its fast path: vertices transformed once, triangles set
// up and binned into 64×64 tiles in fixed chunks of submission order, tiles rasterized in parallel with
// incremental integer edge stepping. Bytes never depend on the thread count: a tile is owned by one thread
// and sees its triangles in submission order (chunk order, then order within the chunk).
#include "raster_internal.hpp"
#include "raster_validate.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
// AVX2 kernels are compiled per function (target attribute) and chosen at run time, so the library still
// runs on any x86-64 and no AVX2 code can leak into shared inline functions through the linker.
#define FACETEX_HAVE_AVX2_KERNEL 1
#define FACETEX_AVX2 __attribute__((target("avx2")))
#endif
#include <cassert>
#include <cstdlib>
#include <cstring>
#include <string>

namespace facetex {

using namespace raster_detail;

// ---------------------------------------------------------------------------------------------------------
// Matrices
// ---------------------------------------------------------------------------------------------------------
glm::mat4 mat_mul(const glm::mat4& a, const glm::mat4& b) {
    glm::mat4 r(0.0f);
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
            r[c][k] = (((a[0][k] * b[c][0]) + (a[1][k] * b[c][1])) + (a[2][k] * b[c][2])) + (a[3][k] * b[c][3]);
    return r;
}

glm::vec4 mat_mul_vec(const glm::mat4& m, const glm::vec4& v) {
    glm::vec4 r;
    for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * v.x) + (m[1][k] * v.y)) + (m[2][k] * v.z)) + (m[3][k] * v.w);
    return r;
}

// ---------------------------------------------------------------------------------------------------------
// Textures
// ---------------------------------------------------------------------------------------------------------
Texture make_texture(ConstImageView img) {
    assert(img.width >= 1 && img.height >= 1 && img.channels >= 1 && img.channels <= 4);
    Texture t;
    t.width = img.width;
    t.height = img.height;
    t.texels.resize(std::size_t(img.width) * std::size_t(img.height));
    for (int y = 0; y < img.height; ++y) {
        const std::uint8_t* s = img.row(y);
        std::uint32_t* d = t.texels.data() + std::size_t(y) * std::size_t(img.width);
        for (int x = 0; x < img.width; ++x, s += img.channels) {
            std::uint32_t r, g, b, a = 255;
            if (img.channels <= 2) {
                r = g = b = s[0];
                if (img.channels == 2) a = s[1];
            } else {
                r = s[0];
                g = s[1];
                b = s[2];
                if (img.channels == 4) a = s[3];
            }
            d[x] = r | (g << 8) | (b << 16) | (a << 24);
        }
    }
    return t;
}

std::uint32_t sample_fixed(const Texture& tex, std::int32_t s_fixed, std::int32_t t_fixed, bool flip_rows,
                           const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    return sample_fixed_inline(tex, s_fixed, t_fixed, flip_rows, s);
}

std::uint32_t sample_texture(const Texture& tex, float u, float v, const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    return sample_uv(tex, u, v, s);
}

std::uint32_t sample_image(const Texture& tex, float x, float y, const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    const std::int32_t S = texel_fixed(x * 256.0f, s.filter);
    const std::int32_t T = texel_fixed(y * 256.0f, s.filter);
    return sample_fixed_inline(tex, S, T, false, s);
}

// ---------------------------------------------------------------------------------------------------------
// Framebuffer
// ---------------------------------------------------------------------------------------------------------
Framebuffer::Framebuffer(int w, int h, Rgba8 background) : color(w, h, 4) {
    assert(w >= 1 && h >= 1 && w <= raster_limits::kMaxTarget && h <= raster_limits::kMaxTarget);
    depth.resize(std::size_t(w) * std::size_t(h));
    triangle_id.resize(std::size_t(w) * std::size_t(h));
    clear(background);
}

void Framebuffer::clear(Rgba8 background, float depth_value) {
    std::uint8_t* c = color.data.data();
    const std::size_t n = depth.size();
    for (std::size_t i = 0; i < n; ++i) {
        c[4 * i + 0] = background.r;
        c[4 * i + 1] = background.g;
        c[4 * i + 2] = background.b;
        c[4 * i + 3] = background.a;
    }
    std::fill(depth.begin(), depth.end(), depth_value);
    std::fill(triangle_id.begin(), triangle_id.end(), kNoIndex);
}

std::vector<std::uint8_t> encode_depth_pfm(const Framebuffer& fb) {
    const std::string header =
        "Pf\n" + std::to_string(fb.width()) + " " + std::to_string(fb.height()) + "\n-1.0\n";
    std::vector<std::uint8_t> out(header.begin(), header.end());
    const std::size_t w = std::size_t(fb.width());
    out.reserve(out.size() + fb.depth.size() * 4);
    for (int y = fb.height() - 1; y >= 0; --y) {  // PFM stores the bottom row first
        for (std::size_t x = 0; x < w; ++x) {
            std::uint32_t bits;
            std::memcpy(&bits, &fb.depth[std::size_t(y) * w + x], 4);
            for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));  // little-endian
        }
    }
    return out;
}

// ---------------------------------------------------------------------------------------------------------
// Shared arithmetic
// ---------------------------------------------------------------------------------------------------------
namespace raster_detail {

Status prepare_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb, DrawState& ds) {
    Status st = validate_draw(mesh, p, fb);
    if (!st) return st;
    const int W = fb.width(), H = fb.height();
    Viewport vp = p.viewport;
    if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
    ds.mvp = mat_mul(p.proj, p.view);
    ds.vp_half_w = static_cast<float>(vp.width) * 0.5f;
    ds.vp_half_h = static_cast<float>(vp.height) * 0.5f;
    ds.vp_ox = static_cast<float>(vp.x) + ds.vp_half_w;
    ds.vp_oy = static_cast<float>(vp.y) + ds.vp_half_h;
    ds.scissor = Rect{vp.x, vp.y, std::min(vp.x + vp.width, W), std::min(vp.y + vp.height, H)};
    ds.cull = p.cull;
    ds.depth_func = p.depth_func;
    ds.depth_write = p.depth_write;
    ds.shade = p.shade;
    ds.texture = (p.texture && !mesh.texcoords.empty() && (p.shade == Shade::unlit || p.shade == Shade::lambert))
                     ? p.texture
                     : nullptr;
    ds.sampler = p.sampler;
    ds.flat = pack(p.flat_color) | 0xff000000u;
    const float len = std::sqrt(((p.light_dir.x * p.light_dir.x) + (p.light_dir.y * p.light_dir.y)) +
                                (p.light_dir.z * p.light_dir.z));
    if (len > 0.0f && std::isfinite(len)) {
        ds.lx = p.light_dir.x / len;
        ds.ly = p.light_dir.y / len;
        ds.lz = p.light_dir.z / len;
    } else {
        ds.lx = ds.ly = ds.lz = 0.0f;
    }
    ds.ambient = p.ambient;
    ds.diffuse = p.diffuse;
    ds.wireframe = p.wireframe;
    ds.wire = pack(p.wire_color) | 0xff000000u;
    ds.wire_half = static_cast<double>(p.wire_width) * 0.5;
    ds.fb_w = W;
    ds.fb_h = H;
    return Status::success();
}

void corner_attrs(const Mesh& mesh, const Triangle& t, int k, const DrawState& ds, float out[kAttrs]) {
    if (t.t[k] != kNoIndex) {
        out[0] = mesh.texcoords[t.t[k]].x;
        out[1] = mesh.texcoords[t.t[k]].y;
    } else {
        out[0] = out[1] = 0.0f;
    }
    out[2] = out[3] = out[4] = 0.0f;
    if (ds.shade == Shade::color) {
        const glm::vec3 c = mesh.colors.empty() ? glm::vec3(1.0f) : mesh.colors[t.p[k]];
        out[2] = c.x;
        out[3] = c.y;
        out[4] = c.z;
    } else if (ds.shade == Shade::lambert) {
        glm::vec3 n;
        if (t.n[k] != kNoIndex) {
            n = mesh.normals[t.n[k]];
        } else {
            const glm::vec3 p0 = mesh.positions[t.p[0]], p1 = mesh.positions[t.p[1]], p2 = mesh.positions[t.p[2]];
            const glm::vec3 a(p1.x - p0.x, p1.y - p0.y, p1.z - p0.z), b(p2.x - p0.x, p2.y - p0.y, p2.z - p0.z);
            n = glm::vec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
        }
        out[2] = n.x;
        out[3] = n.y;
        out[4] = n.z;
    }
}

bool setup_prim(const DrawState& ds, const PrimVert& v0, const PrimVert& v1, const PrimVert& v2,
                std::uint32_t edge_real, std::uint32_t tri, Prim& out, bool* culled) {
    *culled = false;
    const std::int64_t A = std::int64_t(v1.X - v0.X) * std::int64_t(v2.Y - v0.Y) -
                           std::int64_t(v2.X - v0.X) * std::int64_t(v1.Y - v0.Y);
    if (A == 0) return false;
    const bool front = A > 0;  // counter-clockwise in window coordinates (y up) = GL front face
    if ((ds.cull == Cull::back && !front) || (ds.cull == Cull::front && front)) {
        *culled = true;
        return false;
    }
    const std::int32_t minX = std::min({v0.X, v1.X, v2.X}), maxX = std::max({v0.X, v1.X, v2.X});
    const std::int32_t minY = std::min({v0.Y, v1.Y, v2.Y}), maxY = std::max({v0.Y, v1.Y, v2.Y});
    out.bx0 = std::max(first_centre(minX), ds.scissor.x0);
    out.bx1 = std::min(last_centre(maxX), ds.scissor.x1 - 1);
    out.by0 = std::max(first_centre(minY), ds.scissor.y0);
    out.by1 = std::min(last_centre(maxY), ds.scissor.y1 - 1);
    if (out.bx0 > out.bx1 || out.by0 > out.by1) return false;
    out.v[0] = v0;
    if (front) {
        out.v[1] = v1;
        out.v[2] = v2;
        out.edge_real = edge_real;
        out.area = A;
    } else {
        // Make it counter-clockwise: (v0, v2, v1). Edge 0 (v2→v1) is old edge 0 reversed; edge 1 (v1→v0) is
        // old edge 2; edge 2 (v0→v2) is old edge 1.
        out.v[1] = v2;
        out.v[2] = v1;
        out.edge_real = (edge_real & 1u) | ((edge_real >> 1) & 2u) | ((edge_real << 1) & 4u);
        out.area = -A;
    }
    out.tri = tri;
    return true;
}

void make_frag_consts(const DrawState& ds, const Prim& p, FragConsts& fc) {
    const float fA = static_cast<float>(p.area);
    for (int k = 0; k < 3; ++k) {
        const PrimVert& a = p.v[k == 2 ? 0 : k + 1];
        const PrimVert& b = p.v[k == 0 ? 2 : (k == 1 ? 0 : 1)];
        EdgeEq& e = fc.edge[k];
        e.dx = b.X - a.X;
        e.dy = b.Y - a.Y;
        e.ax = a.X;
        e.ay = a.Y;
        // Top-left rule in window coordinates (y up, CCW): a left edge runs downward (dy < 0), a top edge is
        // horizontal running toward −x (interior below it).
        const bool top_left = e.dy < 0 || (e.dy == 0 && e.dx < 0);
        e.bias = top_left ? 0 : -1;
        fc.zc[k] = p.v[k].z / fA;
        fc.q[k] = p.v[k].q;
        for (int j = 0; j < kAttrs; ++j) fc.a[k][j] = p.v[k].a[j];
        fc.wire_thr[k] = 0;
        if (ds.wireframe && ((p.edge_real >> k) & 1u)) {
            const double dx = e.dx, dy = e.dy;
            fc.wire_thr[k] = static_cast<std::int64_t>(std::ceil((ds.wire_half * 256.0) * std::sqrt((dx * dx) + (dy * dy))));
        }
    }
    fc.tri = p.tri;
}

}  // namespace raster_detail

// ---------------------------------------------------------------------------------------------------------
// Fast path
// ---------------------------------------------------------------------------------------------------------
namespace {

constexpr std::size_t kVertexChunk = 4096;
constexpr std::size_t kTriChunk = 1024;

struct WinVert {
    std::int32_t X, Y;
    float z, q;
};

// One per chunk of kTriChunk triangles, filled by whichever thread takes the chunk. Cache-line aligned so
// two threads appending to neighbouring chunks never write the same line (push_back moves the vector's end
// pointer, which lives here).
struct alignas(64) Chunk {
    std::vector<Prim> prims;
    std::vector<std::uint32_t> tile_range;  // 4 per prim: tx0, ty0, tx1, ty1 (inclusive)
    std::vector<std::uint32_t> offsets;     // ntiles + 1
    std::vector<std::uint32_t> items;       // prim indices grouped by tile, in prim order within a tile
    std::vector<std::uint32_t> cursor;      // fill position per tile while binning
    RenderStats stats;
};

// Specialised kernel for the texture-evaluation mode (Shade::unlit with a texture, no wireframe): the
// arithmetic of shade_fragment's textured path with every constant held in a local, so the byte stores into
// the framebuffer (which may alias anything) do not force reloads.
template <bool Nearest>
void raster_unlit_tex(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                      std::uint8_t* color, float* depth, std::uint32_t* ids) {
    std::int64_t row0 = edge_at(fc.edge[0], x0, y0) + fc.edge[0].bias;
    std::int64_t row1 = edge_at(fc.edge[1], x0, y0) + fc.edge[1].bias;
    std::int64_t row2 = edge_at(fc.edge[2], x0, y0) + fc.edge[2].bias;
    const std::int64_t sx0 = -std::int64_t(fc.edge[0].dy) * kSubpixelScale, sy0 = std::int64_t(fc.edge[0].dx) * kSubpixelScale;
    const std::int64_t sx1 = -std::int64_t(fc.edge[1].dy) * kSubpixelScale, sy1 = std::int64_t(fc.edge[1].dx) * kSubpixelScale;
    const std::int64_t sx2 = -std::int64_t(fc.edge[2].dy) * kSubpixelScale, sy2 = std::int64_t(fc.edge[2].dx) * kSubpixelScale;
    const std::int64_t b0 = fc.edge[0].bias, b1 = fc.edge[1].bias, b2 = fc.edge[2].bias;
    const float zc0 = fc.zc[0], zc1 = fc.zc[1], zc2 = fc.zc[2];
    const float q0 = fc.q[0], q1 = fc.q[1], q2 = fc.q[2];
    const float u0 = fc.a[0][0], u1 = fc.a[1][0], u2 = fc.a[2][0];
    const float v0 = fc.a[0][1], v1 = fc.a[1][1], v2 = fc.a[2][1];
    const std::uint32_t tri = fc.tri;
    const bool lequal = ds.depth_func == DepthFunc::lequal, always = ds.depth_func == DepthFunc::always;
    const bool write_depth = ds.depth_write;
    const Texture& tex = *ds.texture;
    const float sw = static_cast<float>(tex.width * 256), sh = static_cast<float>(tex.height * 256);
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    for (int y = y0; y <= y1; ++y) {
        std::int64_t e0 = row0, e1 = row1, e2 = row2;
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        for (int x = x0; x <= x1; ++x, e0 += sx0, e1 += sx1, e2 += sx2) {
            if ((e0 | e1 | e2) < 0) continue;
            const float f0 = static_cast<float>(e0 - b0), f1 = static_cast<float>(e1 - b1), f2 = static_cast<float>(e2 - b2);
            float z = ((f0 * zc0) + (f1 * zc1)) + (f2 * zc2);
            z = z < 0.0f ? 0.0f : (z > 1.0f ? 1.0f : z);
            const std::size_t idx = rowbase + std::size_t(x);
            const float zb = depth[idx];
            if (!(always || z < zb || (lequal && z == zb))) continue;
            const float w0 = f0 * q0, w1 = f1 * q1, w2 = f2 * q2;
            const float r = 1.0f / ((w0 + w1) + w2);
            const float l0 = w0 * r, l1 = w1 * r, l2 = w2 * r;
            const float u = ((l0 * u0) + (l1 * u1)) + (l2 * u2);
            const float v = ((l0 * v0) + (l1 * v1)) + (l2 * v2);
            const std::int32_t S = texel_fixed(u * sw, smp.filter), T = texel_fixed(v * sh, smp.filter);
            const std::uint32_t c = sample_fixed_inline(tex, S, T, true, smp);
            store_rgba(color + idx * 4, c | 0xff000000u);
            if (write_depth) depth[idx] = z;
            ids[idx] = tri;
        }
        row0 += sy0;
        row1 += sy1;
        row2 += sy2;
    }
}

#if defined(__SSE2__)
// SSE2 version of raster_unlit_tex, four pixels of a row at a time. The edge values travel in one of two
// exact lane types (the Edges template argument):
// - EdgesI32, for triangles whose snapped extent is at most 2^14 sub-pixel units (64 px) on both axes:
//   every edge value of a pixel centre inside the bounding box — and of the up to three lanes past its
//   right end — satisfies |e| ≤ 2·2^14·(2^14 + 3·2^8) < 2^30, so int32 lanes hold it exactly (the lanes
//   beyond the last row may wrap; SSE2 integer adds are modular and those values are never used);
// - EdgesF64, for extents up to 2^20 (4096 px): |e| ≤ 2·2^20·(2^20 + 2^10) < 2^42, exact in binary64 lanes.
// Either way converting a lane to binary32 (cvtdq2ps / cvtpd2ps, round to nearest even) gives the same
// float as the scalar int64 → float conversion, and every later operation is the same IEEE operation in
// the same order on each lane (mulps/addps/divps, min/max clamps that agree with the scalar ternaries for
// non-NaN values and send NaN to the same bound, cvtps2dq rounding to nearest even like nearbyint).
struct EdgesI32 {
    __m128i row[3], step4[3], sy[3], nb[3], e[3];
    EdgesI32(const FragConsts& fc, int x0, int y0) {
        for (int k = 0; k < 3; ++k) {
            const std::int32_t sx = -fc.edge[k].dy * kSubpixelScale;
            const std::int32_t e00 = static_cast<std::int32_t>(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias);
            row[k] = _mm_add_epi32(_mm_set1_epi32(e00), _mm_setr_epi32(0, sx, 2 * sx, 3 * sx));
            step4[k] = _mm_set1_epi32(4 * sx);
            sy[k] = _mm_set1_epi32(fc.edge[k].dx * kSubpixelScale);
            nb[k] = _mm_set1_epi32(-static_cast<std::int32_t>(fc.edge[k].bias));
        }
    }
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 14) && ext_y <= (1 << 14); }
    void begin_row() {
        for (int k = 0; k < 3; ++k) e[k] = row[k];
    }
    int mask() const {  // lanes with e0, e1, e2 all ≥ 0: the sign bit of e0 | e1 | e2 is clear
        const __m128i o = _mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]);
        return ~_mm_movemask_ps(_mm_castsi128_ps(o)) & 15;
    }
    __m128 f(int k) const { return _mm_cvtepi32_ps(_mm_add_epi32(e[k], nb[k])); }
    void step() {
        for (int k = 0; k < 3; ++k) e[k] = _mm_add_epi32(e[k], step4[k]);
    }
    void next_row() {
        for (int k = 0; k < 3; ++k) row[k] = _mm_add_epi32(row[k], sy[k]);
    }
};

struct EdgesF64 {
    __m128d row[3], step4[3], off01[3], off23[3], sy[3], nb[3], ea[3], eb[3];
    EdgesF64(const FragConsts& fc, int x0, int y0) {
        for (int k = 0; k < 3; ++k) {
            const double sx = -double(fc.edge[k].dy) * kSubpixelScale;
            row[k] = _mm_set1_pd(double(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias));
            off01[k] = _mm_set_pd(sx, 0.0);
            off23[k] = _mm_set_pd(3.0 * sx, 2.0 * sx);
            step4[k] = _mm_set1_pd(4.0 * sx);
            sy[k] = _mm_set1_pd(double(fc.edge[k].dx) * kSubpixelScale);
            nb[k] = _mm_set1_pd(-double(fc.edge[k].bias));
        }
    }
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 20) && ext_y <= (1 << 20); }
    void begin_row() {
        for (int k = 0; k < 3; ++k) {
            ea[k] = _mm_add_pd(row[k], off01[k]);
            eb[k] = _mm_add_pd(row[k], off23[k]);
        }
    }
    int mask() const {
        const __m128d z = _mm_setzero_pd();
        const int ma = _mm_movemask_pd(_mm_and_pd(_mm_and_pd(_mm_cmpge_pd(ea[0], z), _mm_cmpge_pd(ea[1], z)),
                                                  _mm_cmpge_pd(ea[2], z)));
        const int mb = _mm_movemask_pd(_mm_and_pd(_mm_and_pd(_mm_cmpge_pd(eb[0], z), _mm_cmpge_pd(eb[1], z)),
                                                  _mm_cmpge_pd(eb[2], z)));
        return ma | (mb << 2);
    }
    __m128 f(int k) const {
        return _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(ea[k], nb[k])), _mm_cvtpd_ps(_mm_add_pd(eb[k], nb[k])));
    }
    void step() {
        for (int k = 0; k < 3; ++k) {
            ea[k] = _mm_add_pd(ea[k], step4[k]);
            eb[k] = _mm_add_pd(eb[k], step4[k]);
        }
    }
    void next_row() {
        for (int k = 0; k < 3; ++k) row[k] = _mm_add_pd(row[k], sy[k]);
    }
};

// The 2×2 bilinear footprints of the written lanes (bit i of mask) through the wrap mode: c[0..3][i] =
// texels (x0, y0), (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1), with texel row y stored at H − 1 − y.
template <int N>
void wrapped_footprints(const Texture& tex, Wrap wrap, const std::int32_t* X0, const std::int32_t* Y0, int mask,
                        std::uint32_t (*c)[N]) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    for (int i = 0; i < N; ++i) {
        if (!(mask & (1 << i))) continue;
        const std::size_t r0 = std::size_t(H - 1 - wrap_coord(Y0[i], H, wrap)) * std::size_t(W);
        const std::size_t r1 = std::size_t(H - 1 - wrap_coord(Y0[i] + 1, H, wrap)) * std::size_t(W);
        const std::size_t i0 = std::size_t(wrap_coord(X0[i], W, wrap));
        const std::size_t i1 = std::size_t(wrap_coord(X0[i] + 1, W, wrap));
        c[0][i] = tx[r0 + i0];
        c[1][i] = tx[r0 + i1];
        c[2][i] = tx[r1 + i0];
        c[3][i] = tx[r1 + i1];
    }
}

// Four 32-bit values from four scalars, in registers (building the vector through memory would stall on
// store forwarding).
inline __m128i gather4(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    const __m128i ab = _mm_unpacklo_epi32(_mm_cvtsi32_si128(std::int32_t(a)), _mm_cvtsi32_si128(std::int32_t(b)));
    const __m128i cd = _mm_unpacklo_epi32(_mm_cvtsi32_si128(std::int32_t(c)), _mm_cvtsi32_si128(std::int32_t(d)));
    return _mm_unpacklo_epi64(ab, cd);
}

// Bilinear samples of four lanes at once: the texel addressing of sample_fixed_inline per written lane, then
// both lerp stages on 16-bit lanes — per channel (a·(256 − w) + b·w + 128) >> 8 < 2^16, so mullo/add/srli
// are exact — giving the same bytes as sample_fixed_inline.
inline __m128i bilinear4(const Texture& tex, Wrap wrap, __m128i Sv, __m128i Tv, int mask) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    // floor(S / 256) without shifting a negative value: (S + 2^31 as unsigned) >> 8, minus 2^23; the
    // fraction is S − 256·floor(S / 256) = S & 255.
    const __m128i bias = _mm_set1_epi32(std::int32_t(0x80000000u)), b23 = _mm_set1_epi32(1 << 23);
    const __m128i c255 = _mm_set1_epi32(255);
    // Lanes nobody writes get coordinate 0, so their (possibly far out of range) addressing is never used.
    const __m128i lanes = _mm_cmpgt_epi32(_mm_and_si128(_mm_set1_epi32(mask), _mm_setr_epi32(1, 2, 4, 8)),
                                          _mm_setzero_si128());
    const __m128i x0v = _mm_and_si128(_mm_sub_epi32(_mm_srli_epi32(_mm_add_epi32(Sv, bias), 8), b23), lanes);
    const __m128i y0v = _mm_and_si128(_mm_sub_epi32(_mm_srli_epi32(_mm_add_epi32(Tv, bias), 8), b23), lanes);
    const __m128i fxv = _mm_and_si128(Sv, c255), fyv = _mm_and_si128(Tv, c255);
    // Interior fast path: every written lane has its 2×2 footprint inside the texture (no wrapping). Then
    // W ≥ 2 and H ≥ 2, so the zeroed lanes address texels (0..1, 0..1), inside too.
    const __m128i out_x = _mm_or_si128(_mm_cmpgt_epi32(x0v, _mm_set1_epi32(W - 2)), _mm_cmplt_epi32(x0v, _mm_setzero_si128()));
    const __m128i out_y = _mm_or_si128(_mm_cmpgt_epi32(y0v, _mm_set1_epi32(H - 2)), _mm_cmplt_epi32(y0v, _mm_setzero_si128()));
    const int outside = _mm_movemask_ps(_mm_castsi128_ps(_mm_or_si128(out_x, out_y))) & mask;
    alignas(16) std::int32_t X0[4], Y0[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(X0), x0v);
    _mm_store_si128(reinterpret_cast<__m128i*>(Y0), y0v);
    __m128i A, B, C, D;  // c00, c10, c01, c11 of the four lanes
    if (!outside) {
        // Each lane's two texels of a row are adjacent: one 64-bit load per row and lane, then
        // [c00 c10 | c00' c10'] pairs are split into A/B (and C/D) with shufps.
        const std::size_t top = std::size_t(H - 1) * std::size_t(W);
        __m128i p0[4], p1[4];
        for (int i = 0; i < 4; ++i) {
            const std::uint32_t* r0 = tx + (top - std::size_t(Y0[i]) * std::size_t(W) + std::size_t(X0[i]));
            p0[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0));
            p1[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(r0 - W));
        }
        const __m128 t01 = _mm_castsi128_ps(_mm_unpacklo_epi64(p0[0], p0[1]));
        const __m128 t23 = _mm_castsi128_ps(_mm_unpacklo_epi64(p0[2], p0[3]));
        const __m128 b01 = _mm_castsi128_ps(_mm_unpacklo_epi64(p1[0], p1[1]));
        const __m128 b23v = _mm_castsi128_ps(_mm_unpacklo_epi64(p1[2], p1[3]));
        A = _mm_castps_si128(_mm_shuffle_ps(t01, t23, _MM_SHUFFLE(2, 0, 2, 0)));
        B = _mm_castps_si128(_mm_shuffle_ps(t01, t23, _MM_SHUFFLE(3, 1, 3, 1)));
        C = _mm_castps_si128(_mm_shuffle_ps(b01, b23v, _MM_SHUFFLE(2, 0, 2, 0)));
        D = _mm_castps_si128(_mm_shuffle_ps(b01, b23v, _MM_SHUFFLE(3, 1, 3, 1)));
    } else {
        std::uint32_t c[4][4] = {};
        wrapped_footprints<4>(tex, wrap, X0, Y0, mask, c);
        A = gather4(c[0][0], c[0][1], c[0][2], c[0][3]);
        B = gather4(c[1][0], c[1][1], c[1][2], c[1][3]);
        C = gather4(c[2][0], c[2][1], c[2][2], c[2][3]);
        D = gather4(c[3][0], c[3][1], c[3][2], c[3][3]);
    }
    const __m128i z = _mm_setzero_si128(), c256 = _mm_set1_epi16(256), c128 = _mm_set1_epi16(128);
    auto lerp = [&](__m128i a, __m128i b, __m128i w) {
        const __m128i sum = _mm_add_epi16(_mm_mullo_epi16(a, _mm_sub_epi16(c256, w)), _mm_mullo_epi16(b, w));
        return _mm_srli_epi16(_mm_add_epi16(sum, c128), 8);
    };
    // Weights per lane broadcast to its four channels: [w0 w0 w0 w0 w1 w1 w1 w1] and [w2 ×4, w3 ×4].
    const __m128i fx16 = _mm_packs_epi32(fxv, fxv), fy16 = _mm_packs_epi32(fyv, fyv);
    const __m128i fx2 = _mm_unpacklo_epi16(fx16, fx16), fy2 = _mm_unpacklo_epi16(fy16, fy16);
    const __m128i wx_lo = _mm_unpacklo_epi32(fx2, fx2), wx_hi = _mm_unpackhi_epi32(fx2, fx2);
    const __m128i wy_lo = _mm_unpacklo_epi32(fy2, fy2), wy_hi = _mm_unpackhi_epi32(fy2, fy2);
    const __m128i top_lo = lerp(_mm_unpacklo_epi8(A, z), _mm_unpacklo_epi8(B, z), wx_lo);
    const __m128i top_hi = lerp(_mm_unpackhi_epi8(A, z), _mm_unpackhi_epi8(B, z), wx_hi);
    const __m128i bot_lo = lerp(_mm_unpacklo_epi8(C, z), _mm_unpacklo_epi8(D, z), wx_lo);
    const __m128i bot_hi = lerp(_mm_unpackhi_epi8(C, z), _mm_unpackhi_epi8(D, z), wx_hi);
    return _mm_packus_epi16(lerp(top_lo, bot_lo, wy_lo), lerp(top_hi, bot_hi, wy_hi));
}

template <bool Nearest, class Edges>
void raster_unlit_tex_sse2(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                           std::uint8_t* color, float* depth, std::uint32_t* ids) {
    Edges E(fc, x0, y0);
    const __m128 zc0 = _mm_set1_ps(fc.zc[0]), zc1 = _mm_set1_ps(fc.zc[1]), zc2 = _mm_set1_ps(fc.zc[2]);
    const __m128 q0 = _mm_set1_ps(fc.q[0]), q1 = _mm_set1_ps(fc.q[1]), q2 = _mm_set1_ps(fc.q[2]);
    const __m128 u0 = _mm_set1_ps(fc.a[0][0]), u1 = _mm_set1_ps(fc.a[1][0]), u2 = _mm_set1_ps(fc.a[2][0]);
    const __m128 v0 = _mm_set1_ps(fc.a[0][1]), v1 = _mm_set1_ps(fc.a[1][1]), v2 = _mm_set1_ps(fc.a[2][1]);
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
    const __m128 lim = _mm_set1_ps(1073741824.0f), nlim = _mm_set1_ps(-1073741824.0f);
    const Texture& tex = *ds.texture;
    const __m128 sw = _mm_set1_ps(static_cast<float>(tex.width * 256));
    const __m128 sh = _mm_set1_ps(static_cast<float>(tex.height * 256));
    const __m128i c128 = _mm_set1_epi32(128);
    const __m128i alpha = _mm_set1_epi32(std::int32_t(0xff000000u));
    const __m128i triv = _mm_set1_epi32(std::int32_t(fc.tri));
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const std::uint32_t tri = fc.tri;
    const int func = ds.depth_func == DepthFunc::less ? 0 : (ds.depth_func == DepthFunc::lequal ? 1 : 2);
    const bool write_depth = ds.depth_write;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    auto floor_or_round = [&](__m128 x) {
        x = _mm_min_ps(_mm_max_ps(x, nlim), lim);  // NaN → −2^30 (maxps returns its second operand)
        if (Nearest) {
            const __m128i t = _mm_cvttps_epi32(x);
            const __m128 gt = _mm_cmpgt_ps(_mm_cvtepi32_ps(t), x);  // truncation went up: subtract 1
            return _mm_sub_epi32(_mm_add_epi32(t, _mm_castps_si128(gt)), c128);
        }
        return _mm_sub_epi32(_mm_cvtps_epi32(x), c128);
    };
    for (int y = y0; y <= y1; ++y, E.next_row()) {
        E.begin_row();
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        for (int x = x0; x <= x1; x += 4, E.step()) {
            const int n_in = x1 - x + 1;  // lanes inside the rectangle (≥ 1)
            int mask = E.mask() & (n_in >= 4 ? 15 : (1 << n_in) - 1);
            if (!mask) continue;
            const __m128 f0 = E.f(0), f1 = E.f(1), f2 = E.f(2);
            __m128 z = _mm_add_ps(_mm_add_ps(_mm_mul_ps(f0, zc0), _mm_mul_ps(f1, zc1)), _mm_mul_ps(f2, zc2));
            z = _mm_min_ps(_mm_max_ps(z, zero), one);
            const std::size_t idx = rowbase + std::size_t(x);
            // Stored depths of the lanes inside this rectangle (never a neighbour tile's pixels, which another
            // thread may be writing); lanes past x1 read as 0 and are masked off anyway.
            const float* dp = depth + idx;
            const __m128 zbv = n_in >= 4 ? _mm_loadu_ps(dp)
                                         : _mm_setr_ps(dp[0], n_in > 1 ? dp[1] : 0.0f, n_in > 2 ? dp[2] : 0.0f, 0.0f);
            if (func == 0) mask &= _mm_movemask_ps(_mm_cmplt_ps(z, zbv));
            else if (func == 1) mask &= _mm_movemask_ps(_mm_cmple_ps(z, zbv));
            if (!mask) continue;
            const __m128 w0 = _mm_mul_ps(f0, q0), w1 = _mm_mul_ps(f1, q1), w2 = _mm_mul_ps(f2, q2);
            const __m128 r = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(w0, w1), w2));
            const __m128 l0 = _mm_mul_ps(w0, r), l1 = _mm_mul_ps(w1, r), l2 = _mm_mul_ps(w2, r);
            const __m128 u = _mm_add_ps(_mm_add_ps(_mm_mul_ps(l0, u0), _mm_mul_ps(l1, u1)), _mm_mul_ps(l2, u2));
            const __m128 v = _mm_add_ps(_mm_add_ps(_mm_mul_ps(l0, v0), _mm_mul_ps(l1, v1)), _mm_mul_ps(l2, v2));
            const __m128i Sv = floor_or_round(_mm_mul_ps(u, sw)), Tv = floor_or_round(_mm_mul_ps(v, sh));
            __m128i texel;
            if (Nearest) {
                alignas(16) std::int32_t S[4], T[4];
                _mm_store_si128(reinterpret_cast<__m128i*>(S), Sv);
                _mm_store_si128(reinterpret_cast<__m128i*>(T), Tv);
                std::uint32_t t4[4] = {};
                for (int i = 0; i < 4; ++i)
                    if (mask & (1 << i)) t4[i] = sample_fixed_inline(tex, S[i], T[i], true, smp);
                texel = gather4(t4[0], t4[1], t4[2], t4[3]);
            } else {
                texel = bilinear4(tex, smp.wrap, Sv, Tv, mask);
            }
            texel = _mm_or_si128(texel, alpha);
            if (mask == 15) {  // the whole group: three vector stores
                _mm_storeu_si128(reinterpret_cast<__m128i*>(color + idx * 4), texel);
                if (write_depth) _mm_storeu_ps(depth + idx, z);
                _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + idx), triv);
                continue;
            }
            alignas(16) float zs[4];
            alignas(16) std::uint32_t cs[4];
            _mm_store_ps(zs, z);
            _mm_store_si128(reinterpret_cast<__m128i*>(cs), texel);
            for (int i = 0; i < 4; ++i) {
                if (!(mask & (1 << i))) continue;
                const std::size_t j = idx + std::size_t(i);
                store_rgba(color + j * 4, cs[i]);
                if (write_depth) depth[j] = zs[i];
                ids[j] = tri;
            }
        }
    }
}
#endif

#if defined(FACETEX_HAVE_AVX2_KERNEL)
// AVX2 version of raster_unlit_tex_sse2: eight pixels of a row at a time, the same IEEE operations in the
// same order per lane, so the same bytes (tested against the SSE2, scalar and reference paths). Edge lanes:
// int32 for extents ≤ 2^14 sub-pixel units (|e| ≤ 2·2^14·(2^14 + 7·2^8) < 2^30, lanes past x1 included),
// binary64 (two registers of four) for extents ≤ 2^20 (|e| < 2^42). Texel indices are computed in 32-bit
// lanes, so the kernel is used only for textures of fewer than 2^31 texels.
struct Avx2EdgesF64 {
    static constexpr int kRows = 1, kCols = 8;
    __m256d row[3], step8[3], off_lo[3], off_hi[3], sy[3], nb[3], ea[3], eb[3];
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 20) && ext_y <= (1 << 20); }
};

// int32 edge lanes in one of two layouts: Rows = 1, lane i = pixel (x + i, y) (8×1 groups); Rows = 2,
// lane i = pixel (x + (i & 3), y + (i >> 2)) (4×2 blocks, for narrow triangles: a dense mesh has rows of
// 2–4 pixels, which would leave most of an 8×1 group empty). The lanes reach at most 7 pixels right (or 3
// right and 1 up) of the rectangle, inside the bound above.
template <int Rows>
struct Avx2EdgesI32 {
    static constexpr int kRows = Rows, kCols = 8 / Rows;
    __m256i row[3], step[3], rowstep[3], nb[3], e[3];
    static bool fits(std::int32_t ext_x, std::int32_t ext_y) { return ext_x <= (1 << 14) && ext_y <= (1 << 14); }
};
template <int Rows>
FACETEX_AVX2 inline void edges_init(Avx2EdgesI32<Rows>& E, const FragConsts& fc, int x0, int y0) {
    constexpr int C = Avx2EdgesI32<Rows>::kCols;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i dx = _mm256_and_si256(lane, _mm256_set1_epi32(C - 1));
    const __m256i dy = _mm256_srli_epi32(lane, C == 8 ? 3 : 2);
    for (int k = 0; k < 3; ++k) {
        const std::int32_t sx = -fc.edge[k].dy * kSubpixelScale, sy = fc.edge[k].dx * kSubpixelScale;
        const std::int32_t e00 = static_cast<std::int32_t>(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias);
        const __m256i off = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_set1_epi32(sx), dx),
                                             _mm256_mullo_epi32(_mm256_set1_epi32(sy), dy));
        E.row[k] = _mm256_add_epi32(_mm256_set1_epi32(e00), off);
        E.step[k] = _mm256_set1_epi32(C * sx);
        E.rowstep[k] = _mm256_set1_epi32(Rows * sy);
        E.nb[k] = _mm256_set1_epi32(-static_cast<std::int32_t>(fc.edge[k].bias));
    }
}
template <int Rows>
FACETEX_AVX2 inline void edges_begin_row(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.e[k] = E.row[k];
}
template <int Rows>
FACETEX_AVX2 inline int edges_mask(const Avx2EdgesI32<Rows>& E) {
    const __m256i o = _mm256_or_si256(_mm256_or_si256(E.e[0], E.e[1]), E.e[2]);
    return ~_mm256_movemask_ps(_mm256_castsi256_ps(o)) & 255;
}
template <int Rows>
FACETEX_AVX2 inline __m256 edges_f(const Avx2EdgesI32<Rows>& E, int k) {
    return _mm256_cvtepi32_ps(_mm256_add_epi32(E.e[k], E.nb[k]));
}
template <int Rows>
FACETEX_AVX2 inline void edges_step(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.e[k] = _mm256_add_epi32(E.e[k], E.step[k]);
}
template <int Rows>
FACETEX_AVX2 inline void edges_next_row(Avx2EdgesI32<Rows>& E) {
    for (int k = 0; k < 3; ++k) E.row[k] = _mm256_add_epi32(E.row[k], E.rowstep[k]);
}

// Stores four lanes of one row: all four at once, or those of m4 (bit i = lane i).
FACETEX_AVX2 inline void store_row4(std::uint8_t* color, float* depth, std::uint32_t* ids, int m4, __m128i c4, __m128 z4,
                                    __m128i t4, bool write_depth) {
    if (m4 == 15) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(color), c4);
        if (write_depth) _mm_storeu_ps(depth, z4);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ids), t4);
        return;
    }
    const __m128i l4 = _mm_cmpgt_epi32(_mm_and_si128(_mm_set1_epi32(m4), _mm_setr_epi32(1, 2, 4, 8)), _mm_setzero_si128());
    _mm_maskstore_epi32(reinterpret_cast<int*>(color), l4, c4);
    if (write_depth) _mm_maskstore_ps(depth, l4, z4);
    _mm_maskstore_epi32(reinterpret_cast<int*>(ids), l4, t4);
}

FACETEX_AVX2 inline void edges_init(Avx2EdgesF64& E, const FragConsts& fc, int x0, int y0) {
    for (int k = 0; k < 3; ++k) {
        const double sx = -double(fc.edge[k].dy) * kSubpixelScale;
        E.row[k] = _mm256_set1_pd(double(edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias));
        E.off_lo[k] = _mm256_setr_pd(0.0, sx, 2.0 * sx, 3.0 * sx);
        E.off_hi[k] = _mm256_setr_pd(4.0 * sx, 5.0 * sx, 6.0 * sx, 7.0 * sx);
        E.step8[k] = _mm256_set1_pd(8.0 * sx);
        E.sy[k] = _mm256_set1_pd(double(fc.edge[k].dx) * kSubpixelScale);
        E.nb[k] = _mm256_set1_pd(-double(fc.edge[k].bias));
    }
}
FACETEX_AVX2 inline void edges_begin_row(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) {
        E.ea[k] = _mm256_add_pd(E.row[k], E.off_lo[k]);
        E.eb[k] = _mm256_add_pd(E.row[k], E.off_hi[k]);
    }
}
FACETEX_AVX2 inline int edges_mask(const Avx2EdgesF64& E) {
    // Sign bits: e ≥ 0 exactly when the sign bit is clear (the values are integers, never −0).
    const int ma = _mm256_movemask_pd(_mm256_or_pd(_mm256_or_pd(E.ea[0], E.ea[1]), E.ea[2]));
    const int mb = _mm256_movemask_pd(_mm256_or_pd(_mm256_or_pd(E.eb[0], E.eb[1]), E.eb[2]));
    return ~(ma | (mb << 4)) & 255;
}
FACETEX_AVX2 inline __m256 edges_f(const Avx2EdgesF64& E, int k) {
    const __m128 lo = _mm256_cvtpd_ps(_mm256_add_pd(E.ea[k], E.nb[k]));
    const __m128 hi = _mm256_cvtpd_ps(_mm256_add_pd(E.eb[k], E.nb[k]));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
}
FACETEX_AVX2 inline void edges_step(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) {
        E.ea[k] = _mm256_add_pd(E.ea[k], E.step8[k]);
        E.eb[k] = _mm256_add_pd(E.eb[k], E.step8[k]);
    }
}
FACETEX_AVX2 inline void edges_next_row(Avx2EdgesF64& E) {
    for (int k = 0; k < 3; ++k) E.row[k] = _mm256_add_pd(E.row[k], E.sy[k]);
}

FACETEX_AVX2 inline __m256i lerp16_avx2(__m256i a, __m256i b, __m256i w) {
    const __m256i sum = _mm256_add_epi16(_mm256_mullo_epi16(a, _mm256_sub_epi16(_mm256_set1_epi16(256), w)),
                                         _mm256_mullo_epi16(b, w));
    return _mm256_srli_epi16(_mm256_add_epi16(sum, _mm256_set1_epi16(128)), 8);
}

// Bilinear samples of eight lanes (the arithmetic of bilinear4). `lanes`: −1 in the lanes that are written.
FACETEX_AVX2 inline __m256i bilinear8(const Texture& tex, Wrap wrap, __m256i Sv, __m256i Tv, __m256i lanes, int mask) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    const __m256i bias = _mm256_set1_epi32(std::int32_t(0x80000000u)), b23 = _mm256_set1_epi32(1 << 23);
    const __m256i c255 = _mm256_set1_epi32(255);
    const __m256i x0v = _mm256_and_si256(_mm256_sub_epi32(_mm256_srli_epi32(_mm256_add_epi32(Sv, bias), 8), b23), lanes);
    const __m256i y0v = _mm256_and_si256(_mm256_sub_epi32(_mm256_srli_epi32(_mm256_add_epi32(Tv, bias), 8), b23), lanes);
    const __m256i fxv = _mm256_and_si256(Sv, c255), fyv = _mm256_and_si256(Tv, c255);
    const __m256i zero = _mm256_setzero_si256();
    const __m256i out_x = _mm256_or_si256(_mm256_cmpgt_epi32(x0v, _mm256_set1_epi32(W - 2)), _mm256_cmpgt_epi32(zero, x0v));
    const __m256i out_y = _mm256_or_si256(_mm256_cmpgt_epi32(y0v, _mm256_set1_epi32(H - 2)), _mm256_cmpgt_epi32(zero, y0v));
    const int outside = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(out_x, out_y))) & mask;
    __m256i A, B, C, D;
    if (!outside) {
        // Index of texel (x0, y0) in the row-0-at-top array: (H − 1 − y0)·W + x0 < 2^31 (checked by the caller).
        const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(_mm256_set1_epi32(H - 1), y0v),
                                                                _mm256_set1_epi32(W)), x0v);
        // A lane's two texels of a row are adjacent: one 64-bit load per row and lane (hardware gathers are
        // several times slower here), then [c00 c10 | c00' c10'] pairs are split into A/B and C/D with
        // in-lane shufps, halves 0–3 | 4–7.
        alignas(32) std::int32_t I[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(I), idx);
        const std::uint32_t* t1 = tx - W;  // the row above in memory = texel row y0 + 1
        __m128i p0[8], p1[8];
        for (int i = 0; i < 8; ++i) {
            p0[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(tx + I[i]));
            p1[i] = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(t1 + I[i]));
        }
        const __m256 T0 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p0[0], p0[1])), _mm_unpacklo_epi64(p0[4], p0[5]), 1));
        const __m256 T1 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p0[2], p0[3])), _mm_unpacklo_epi64(p0[6], p0[7]), 1));
        const __m256 B0 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p1[0], p1[1])), _mm_unpacklo_epi64(p1[4], p1[5]), 1));
        const __m256 B1 = _mm256_castsi256_ps(_mm256_inserti128_si256(
            _mm256_castsi128_si256(_mm_unpacklo_epi64(p1[2], p1[3])), _mm_unpacklo_epi64(p1[6], p1[7]), 1));
        A = _mm256_castps_si256(_mm256_shuffle_ps(T0, T1, _MM_SHUFFLE(2, 0, 2, 0)));
        B = _mm256_castps_si256(_mm256_shuffle_ps(T0, T1, _MM_SHUFFLE(3, 1, 3, 1)));
        C = _mm256_castps_si256(_mm256_shuffle_ps(B0, B1, _MM_SHUFFLE(2, 0, 2, 0)));
        D = _mm256_castps_si256(_mm256_shuffle_ps(B0, B1, _MM_SHUFFLE(3, 1, 3, 1)));
    } else {
        alignas(32) std::int32_t X0[8], Y0[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(X0), x0v);
        _mm256_store_si256(reinterpret_cast<__m256i*>(Y0), y0v);
        alignas(32) std::uint32_t c[4][8] = {};
        wrapped_footprints<8>(tex, wrap, X0, Y0, mask, c);
        A = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[0]));
        B = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[1]));
        C = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[2]));
        D = _mm256_load_si256(reinterpret_cast<const __m256i*>(c[3]));
    }
    // Unpacks work within each 128-bit half, for texels and weights alike, so lane i's weight meets lane i's
    // channels: [w0 ×4, w1 ×4 | w4 ×4, w5 ×4] (lo) and [w2, w3 | w6, w7] (hi).
    const __m256i fx16 = _mm256_packs_epi32(fxv, fxv), fy16 = _mm256_packs_epi32(fyv, fyv);
    const __m256i fx2 = _mm256_unpacklo_epi16(fx16, fx16), fy2 = _mm256_unpacklo_epi16(fy16, fy16);
    const __m256i wx_lo = _mm256_unpacklo_epi32(fx2, fx2), wx_hi = _mm256_unpackhi_epi32(fx2, fx2);
    const __m256i wy_lo = _mm256_unpacklo_epi32(fy2, fy2), wy_hi = _mm256_unpackhi_epi32(fy2, fy2);
    const __m256i top_lo = lerp16_avx2(_mm256_unpacklo_epi8(A, zero), _mm256_unpacklo_epi8(B, zero), wx_lo);
    const __m256i top_hi = lerp16_avx2(_mm256_unpackhi_epi8(A, zero), _mm256_unpackhi_epi8(B, zero), wx_hi);
    const __m256i bot_lo = lerp16_avx2(_mm256_unpacklo_epi8(C, zero), _mm256_unpacklo_epi8(D, zero), wx_lo);
    const __m256i bot_hi = lerp16_avx2(_mm256_unpackhi_epi8(C, zero), _mm256_unpackhi_epi8(D, zero), wx_hi);
    return _mm256_packus_epi16(lerp16_avx2(top_lo, bot_lo, wy_lo), lerp16_avx2(top_hi, bot_hi, wy_hi));
}

FACETEX_AVX2 inline __m256i floor_or_round8(__m256 x, bool nearest) {
    x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-1073741824.0f)), _mm256_set1_ps(1073741824.0f));
    const __m256i c128 = _mm256_set1_epi32(128);
    if (nearest) {
        const __m256i t = _mm256_cvttps_epi32(x);
        const __m256 gt = _mm256_cmp_ps(_mm256_cvtepi32_ps(t), x, _CMP_GT_OQ);  // truncation went up: subtract 1
        return _mm256_sub_epi32(_mm256_add_epi32(t, _mm256_castps_si256(gt)), c128);
    }
    return _mm256_sub_epi32(_mm256_cvtps_epi32(x), c128);  // MXCSR default: round to nearest even
}

template <bool Nearest, class Edges>
FACETEX_AVX2 void raster_unlit_tex_avx2(const DrawState& ds, const FragConsts& fc, int x0, int y0, int x1, int y1,
                                        std::uint8_t* color, float* depth, std::uint32_t* ids) {
    Edges E;
    edges_init(E, fc, x0, y0);
    const __m256 zc0 = _mm256_set1_ps(fc.zc[0]), zc1 = _mm256_set1_ps(fc.zc[1]), zc2 = _mm256_set1_ps(fc.zc[2]);
    const __m256 q0 = _mm256_set1_ps(fc.q[0]), q1 = _mm256_set1_ps(fc.q[1]), q2 = _mm256_set1_ps(fc.q[2]);
    const __m256 u0 = _mm256_set1_ps(fc.a[0][0]), u1 = _mm256_set1_ps(fc.a[1][0]), u2 = _mm256_set1_ps(fc.a[2][0]);
    const __m256 v0 = _mm256_set1_ps(fc.a[0][1]), v1 = _mm256_set1_ps(fc.a[1][1]), v2 = _mm256_set1_ps(fc.a[2][1]);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
    const Texture& tex = *ds.texture;
    const __m256 sw = _mm256_set1_ps(static_cast<float>(tex.width * 256));
    const __m256 sh = _mm256_set1_ps(static_cast<float>(tex.height * 256));
    const __m256i alpha = _mm256_set1_epi32(std::int32_t(0xff000000u));
    const __m256i triv = _mm256_set1_epi32(std::int32_t(fc.tri));
    const __m256i lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    Sampler smp = ds.sampler;
    smp.filter = Nearest ? Filter::nearest : Filter::bilinear;
    const int func = ds.depth_func == DepthFunc::less ? 0 : (ds.depth_func == DepthFunc::lequal ? 1 : 2);
    const bool write_depth = ds.depth_write;
    const int fb_w = ds.fb_w, fb_h = ds.fb_h;
    constexpr int kRows = Edges::kRows, kCols = Edges::kCols;
    for (int y = y0; y <= y1; y += kRows, edges_next_row(E)) {
        edges_begin_row(E);
        const std::size_t rowbase = std::size_t(fb_h - 1 - y) * std::size_t(fb_w);
        const bool row2 = kRows == 2 && y + 1 <= y1;  // the block's upper row is inside the rectangle
        for (int x = x0; x <= x1; x += kCols, edges_step(E)) {
            const int n_in = x1 - x + 1;  // columns inside the rectangle (≥ 1)
            int valid;
            if (kRows == 1) {
                valid = n_in >= 8 ? 255 : (1 << n_in) - 1;
            } else {
                const int r4 = n_in >= 4 ? 15 : (1 << n_in) - 1;
                valid = r4 | (row2 ? r4 << 4 : 0);
            }
            int mask = edges_mask(E) & valid;
            if (!mask) continue;
            const __m256 f0 = edges_f(E, 0), f1 = edges_f(E, 1), f2 = edges_f(E, 2);
            __m256 z = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f0, zc0), _mm256_mul_ps(f1, zc1)), _mm256_mul_ps(f2, zc2));
            z = _mm256_min_ps(_mm256_max_ps(z, zero), one);
            const std::size_t idx = rowbase + std::size_t(x);
            // Masked load: lanes past x1 (a neighbour tile's pixels, which another thread may be writing) are
            // not read at all.
            __m256 zbv;
            if (kRows == 1) {
                const __m256i inside = _mm256_cmpgt_epi32(_mm256_set1_epi32(n_in), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
                zbv = n_in >= 8 ? _mm256_loadu_ps(depth + idx) : _mm256_maskload_ps(depth + idx, inside);
            } else {
                // Window row y + 1 is the image row above (row 0 = top): index − fb_w, formed only when inside.
                const __m128i in4 = _mm_cmpgt_epi32(_mm_set1_epi32(n_in), _mm_setr_epi32(0, 1, 2, 3));
                const __m128 lo = n_in >= 4 ? _mm_loadu_ps(depth + idx) : _mm_maskload_ps(depth + idx, in4);
                const __m128 hi = !row2 ? _mm_setzero_ps()
                                        : (n_in >= 4 ? _mm_loadu_ps(depth + (idx - std::size_t(fb_w)))
                                                     : _mm_maskload_ps(depth + (idx - std::size_t(fb_w)), in4));
                zbv = _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
            }
            if (func == 0) mask &= _mm256_movemask_ps(_mm256_cmp_ps(z, zbv, _CMP_LT_OQ));
            else if (func == 1) mask &= _mm256_movemask_ps(_mm256_cmp_ps(z, zbv, _CMP_LE_OQ));
            if (!mask) continue;
            const __m256 w0 = _mm256_mul_ps(f0, q0), w1 = _mm256_mul_ps(f1, q1), w2 = _mm256_mul_ps(f2, q2);
            const __m256 r = _mm256_div_ps(one, _mm256_add_ps(_mm256_add_ps(w0, w1), w2));
            const __m256 l0 = _mm256_mul_ps(w0, r), l1 = _mm256_mul_ps(w1, r), l2 = _mm256_mul_ps(w2, r);
            const __m256 u = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(l0, u0), _mm256_mul_ps(l1, u1)), _mm256_mul_ps(l2, u2));
            const __m256 v = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(l0, v0), _mm256_mul_ps(l1, v1)), _mm256_mul_ps(l2, v2));
            const __m256i Sv = floor_or_round8(_mm256_mul_ps(u, sw), Nearest);
            const __m256i Tv = floor_or_round8(_mm256_mul_ps(v, sh), Nearest);
            const __m256i lanes = _mm256_cmpgt_epi32(_mm256_and_si256(_mm256_set1_epi32(mask), lane_bits), _mm256_setzero_si256());
            __m256i texel;
            if (Nearest) {
                alignas(32) std::int32_t S[8], T[8];
                alignas(32) std::uint32_t t8[8] = {};
                _mm256_store_si256(reinterpret_cast<__m256i*>(S), Sv);
                _mm256_store_si256(reinterpret_cast<__m256i*>(T), Tv);
                for (int i = 0; i < 8; ++i)
                    if (mask & (1 << i)) t8[i] = sample_fixed_inline(tex, S[i], T[i], true, smp);
                texel = _mm256_load_si256(reinterpret_cast<const __m256i*>(t8));
            } else {
                texel = bilinear8(tex, smp.wrap, Sv, Tv, lanes, mask);
            }
            texel = _mm256_or_si256(texel, alpha);
            if (kRows == 2) {
                store_row4(color + idx * 4, depth + idx, ids + idx, mask & 15, _mm256_castsi256_si128(texel),
                           _mm256_castps256_ps128(z), _mm256_castsi256_si128(triv), write_depth);
                if (mask >> 4) {
                    const std::size_t up = idx - std::size_t(fb_w);
                    store_row4(color + up * 4, depth + up, ids + up, mask >> 4, _mm256_extracti128_si256(texel, 1),
                               _mm256_extractf128_ps(z, 1), _mm256_castsi256_si128(triv), write_depth);
                }
            } else if (mask == 255) {
                _mm256_storeu_si256(reinterpret_cast<__m256i*>(color + idx * 4), texel);
                if (write_depth) _mm256_storeu_ps(depth + idx, z);
                _mm256_storeu_si256(reinterpret_cast<__m256i*>(ids + idx), triv);
            } else {
                _mm256_maskstore_epi32(reinterpret_cast<int*>(color + idx * 4), lanes, texel);
                if (write_depth) _mm256_maskstore_ps(depth + idx, lanes, z);
                _mm256_maskstore_epi32(reinterpret_cast<int*>(ids + idx), lanes, triv);
            }
        }
    }
}

// Rectangles narrower than this use the 4×2 blocks: on the dense-sphere benchmark (rows of ~3 pixels,
// 2.8 of 8 lanes used in 8×1 groups) widths below 16 gave the fewest instructions (callgrind: −3 % of the
// whole run, ~−6 % of the frame) and the best times.
constexpr int kBlockMaxWidth = 16;

// The kernel level: FACETEX_SIMD=scalar|sse2|avx2 caps it (for tests and for porters comparing paths);
// by default the best the CPU has.
int simd_level() {
    static const int cpu = __builtin_cpu_supports("avx2") ? 2 : 1;
    const char* env = std::getenv("FACETEX_SIMD");
    if (!env) return cpu;
    const std::string v(env);
    const int want = v == "scalar" ? 0 : (v == "sse2" ? 1 : 2);  // "avx2" or anything else: no cap
    return want < cpu ? want : cpu;
}
#else
int simd_level() {
    const char* env = std::getenv("FACETEX_SIMD");
#if defined(__SSE2__)
    return env && std::string(env) == "scalar" ? 0 : 1;
#else
    (void)env;
    return 0;
#endif
}
#endif

// Rasterizes prim p inside the tile rectangle [x0, x1] × [y0, y1] (window pixels, inclusive).
void raster_in_rect(const DrawState& ds, const Prim& p, int x0, int y0, int x1, int y1, std::uint8_t* color,
                    float* depth, std::uint32_t* ids) {
    x0 = std::max(x0, p.bx0);
    x1 = std::min(x1, p.bx1);
    y0 = std::max(y0, p.by0);
    y1 = std::min(y1, p.by1);
    if (x0 > x1 || y0 > y1) return;
    FragConsts fc;
    make_frag_consts(ds, p, fc);
    if (ds.shade == Shade::unlit && ds.texture && !ds.wireframe) {
#if defined(__SSE2__)
        const int level = ds.simd_level;
        const std::int32_t minX = std::min({p.v[0].X, p.v[1].X, p.v[2].X}), maxX = std::max({p.v[0].X, p.v[1].X, p.v[2].X});
        const std::int32_t minY = std::min({p.v[0].Y, p.v[1].Y, p.v[2].Y}), maxY = std::max({p.v[0].Y, p.v[1].Y, p.v[2].Y});
        const bool nearest = ds.sampler.filter == Filter::nearest;
#if defined(FACETEX_HAVE_AVX2_KERNEL)
        if (level >= 2 && ds.texture->texels.size() < (std::size_t(1) << 31)) {
            if (Avx2EdgesI32<2>::fits(maxX - minX, maxY - minY) && x1 - x0 < kBlockMaxWidth) {
                if (nearest) raster_unlit_tex_avx2<true, Avx2EdgesI32<2>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                else raster_unlit_tex_avx2<false, Avx2EdgesI32<2>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                return;
            }
            if (Avx2EdgesI32<1>::fits(maxX - minX, maxY - minY)) {
                if (nearest) raster_unlit_tex_avx2<true, Avx2EdgesI32<1>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                else raster_unlit_tex_avx2<false, Avx2EdgesI32<1>>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                return;
            }
            if (Avx2EdgesF64::fits(maxX - minX, maxY - minY)) {
                if (nearest) raster_unlit_tex_avx2<true, Avx2EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                else raster_unlit_tex_avx2<false, Avx2EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
                return;
            }
        }
#endif
        if (level >= 1 && EdgesI32::fits(maxX - minX, maxY - minY)) {
            if (nearest) raster_unlit_tex_sse2<true, EdgesI32>(ds, fc, x0, y0, x1, y1, color, depth, ids);
            else raster_unlit_tex_sse2<false, EdgesI32>(ds, fc, x0, y0, x1, y1, color, depth, ids);
            return;
        }
        if (level >= 1 && EdgesF64::fits(maxX - minX, maxY - minY)) {
            if (nearest) raster_unlit_tex_sse2<true, EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
            else raster_unlit_tex_sse2<false, EdgesF64>(ds, fc, x0, y0, x1, y1, color, depth, ids);
            return;
        }
#endif
        if (ds.sampler.filter == Filter::nearest) raster_unlit_tex<true>(ds, fc, x0, y0, x1, y1, color, depth, ids);
        else raster_unlit_tex<false>(ds, fc, x0, y0, x1, y1, color, depth, ids);
        return;
    }
    std::int64_t row[3], sx[3], sy[3], bias[3];
    for (int k = 0; k < 3; ++k) {
        row[k] = edge_at(fc.edge[k], x0, y0) + fc.edge[k].bias;
        sx[k] = -std::int64_t(fc.edge[k].dy) * kSubpixelScale;
        sy[k] = std::int64_t(fc.edge[k].dx) * kSubpixelScale;
        bias[k] = fc.edge[k].bias;
    }
    for (int y = y0; y <= y1; ++y) {
        std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
        for (int x = x0; x <= x1; ++x) {
            if ((e0 | e1 | e2) >= 0)
                shade_fragment(ds, fc, e0 - bias[0], e1 - bias[1], e2 - bias[2], x, y, color, depth, ids);
            e0 += sx[0];
            e1 += sx[1];
            e2 += sx[2];
        }
        row[0] += sy[0];
        row[1] += sy[1];
        row[2] += sy[2];
    }
}

}  // namespace

struct Rasterizer::Scratch {
    std::vector<glm::vec4> clip;
    std::vector<std::uint32_t> oc;
    std::vector<WinVert> win;
    std::vector<Chunk> chunks;
};

Rasterizer::Rasterizer() : scratch_(new Scratch) {}
Rasterizer::~Rasterizer() { delete scratch_; }

Status Rasterizer::draw(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats) {
    DrawState ds;
    Status st = prepare_draw(mesh, params, fb, ds);
    if (!st) return st;
    ds.simd_level = simd_level();
    Scratch& S = *scratch_;
    const int threads = params.threads;

    // 1. Vertex stage, once per position.
    const std::size_t nv = mesh.positions.size();
    S.clip.resize(nv);
    S.oc.resize(nv);
    S.win.resize(nv);
    parallel_for(std::int64_t((nv + kVertexChunk - 1) / kVertexChunk), threads, [&](std::int64_t c) {
        const std::size_t b = std::size_t(c) * kVertexChunk, e = std::min(nv, b + kVertexChunk);
        for (std::size_t i = b; i < e; ++i) {
            const glm::vec3& p = mesh.positions[i];
            const glm::vec4 cl = transform(ds.mvp, p);
            S.clip[i] = cl;
            const float cc[4] = {cl.x, cl.y, cl.z, cl.w};
            const std::uint32_t o = outcode(cc);
            S.oc[i] = o;
            if ((o & (kClipMask | kBad)) == 0) {
                PrimVert pv;
                to_window(ds, cc, nullptr, pv);
                S.win[i] = WinVert{pv.X, pv.Y, pv.z, pv.q};
            }
        }
    });

    // 2. Clipping, setup and binning, in fixed chunks of submission order.
    const int tiles_x = (ds.fb_w + kTileSize - 1) / kTileSize, tiles_y = (ds.fb_h + kTileSize - 1) / kTileSize;
    const std::size_t ntiles = std::size_t(tiles_x) * std::size_t(tiles_y);
    const std::size_t ntri = mesh.triangles.size();
    const std::size_t nchunks = (ntri + kTriChunk - 1) / kTriChunk;
    if (S.chunks.size() < nchunks) S.chunks.resize(nchunks);
    parallel_for(std::int64_t(nchunks), threads, [&](std::int64_t c) {
        Chunk& ch = S.chunks[std::size_t(c)];
        ch.prims.clear();
        ch.tile_range.clear();
        ch.stats = RenderStats{};
        const std::size_t b = std::size_t(c) * kTriChunk, e = std::min(ntri, b + kTriChunk);
        auto emit = [&](const Prim& pr) { ch.prims.push_back(pr); };
        for (std::size_t i = b; i < e; ++i) {
            const Triangle& t = mesh.triangles[i];
            const std::uint32_t o0 = S.oc[t.p[0]], o1 = S.oc[t.p[1]], o2 = S.oc[t.p[2]];
            if ((o0 | o1 | o2) & kBad) continue;
            if (o0 & o1 & o2 & kRejectMask) continue;
            const std::uint32_t tri = static_cast<std::uint32_t>(i);
            if ((o0 | o1 | o2) & kClipMask) {
                ClipVert cv[3];
                for (int k = 0; k < 3; ++k) {
                    const glm::vec4& cl = S.clip[t.p[k]];
                    cv[k].c[0] = cl.x;
                    cv[k].c[1] = cl.y;
                    cv[k].c[2] = cl.z;
                    cv[k].c[3] = cl.w;
                    corner_attrs(mesh, t, k, ds, cv[k].a);
                }
                ++ch.stats.triangles_clipped;
                ch.stats.triangles_culled += std::uint64_t(clip_and_emit(ds, cv, (o0 | o1 | o2) & kClipMask, tri, emit));
            } else {
                PrimVert pv[3];
                for (int k = 0; k < 3; ++k) {
                    const WinVert& w = S.win[t.p[k]];
                    pv[k].X = w.X;
                    pv[k].Y = w.Y;
                    pv[k].z = w.z;
                    pv[k].q = w.q;
                    corner_attrs(mesh, t, k, ds, pv[k].a);
                }
                Prim pr;
                bool culled = false;
                if (setup_prim(ds, pv[0], pv[1], pv[2], 7u, tri, pr, &culled)) emit(pr);
                if (culled) ++ch.stats.triangles_culled;
            }
        }
        ch.stats.triangles_in = e - b;
        ch.stats.triangles_setup = ch.prims.size();
        // Bin: counting sort of (tile, prim) pairs by tile, stable in prim order.
        ch.offsets.assign(ntiles + 1, 0);
        ch.tile_range.resize(ch.prims.size() * 4);
        for (std::size_t k = 0; k < ch.prims.size(); ++k) {
            const Prim& pr = ch.prims[k];
            const std::uint32_t tx0 = std::uint32_t(pr.bx0) >> kTileLog2, tx1 = std::uint32_t(pr.bx1) >> kTileLog2;
            const std::uint32_t ty0 = std::uint32_t(pr.by0) >> kTileLog2, ty1 = std::uint32_t(pr.by1) >> kTileLog2;
            std::uint32_t* tr = &ch.tile_range[4 * k];
            tr[0] = tx0;
            tr[1] = ty0;
            tr[2] = tx1;
            tr[3] = ty1;
            for (std::uint32_t ty = ty0; ty <= ty1; ++ty)
                for (std::uint32_t tx = tx0; tx <= tx1; ++tx) ++ch.offsets[std::size_t(ty) * tiles_x + tx + 1];
        }
        for (std::size_t t = 0; t < ntiles; ++t) ch.offsets[t + 1] += ch.offsets[t];
        ch.items.resize(ch.offsets[ntiles]);
        ch.cursor.assign(ch.offsets.begin(), ch.offsets.end() - 1);
        for (std::size_t k = 0; k < ch.prims.size(); ++k) {
            const std::uint32_t* tr = &ch.tile_range[4 * k];
            for (std::uint32_t ty = tr[1]; ty <= tr[3]; ++ty)
                for (std::uint32_t tx = tr[0]; tx <= tr[2]; ++tx)
                    ch.items[ch.cursor[std::size_t(ty) * tiles_x + tx]++] = static_cast<std::uint32_t>(k);
        }
    });

    // 3. Rasterization: one item per tile; within a tile, chunks in order, prims in order.
    std::uint8_t* color = fb.color.data.data();
    float* depth = fb.depth.data();
    std::uint32_t* ids = fb.triangle_id.data();
    // Tiles are handed out column by column: consecutive items, which two threads usually hold at the same
    // time, are vertically adjacent and share no cache line of the framebuffer (horizontally adjacent tiles
    // do, at their left and right ends, because rows are not 64-byte aligned).
    parallel_for(std::int64_t(ntiles), threads, [&](std::int64_t item) {
        const int tx = int(std::size_t(item) / std::size_t(tiles_y)), ty = int(std::size_t(item) % std::size_t(tiles_y));
        const std::size_t t = std::size_t(ty) * std::size_t(tiles_x) + std::size_t(tx);
        const int x0 = tx * kTileSize, y0 = ty * kTileSize;
        const int x1 = std::min(x0 + kTileSize, ds.fb_w) - 1, y1 = std::min(y0 + kTileSize, ds.fb_h) - 1;
        if (params.clear) {
            const std::uint32_t bg = pack(params.clear_color);
            for (int y = y0; y <= y1; ++y) {
                const std::size_t base = std::size_t(ds.fb_h - 1 - y) * std::size_t(ds.fb_w);
                int x = x0;
#if defined(__SSE2__)
                const __m128i bg4 = _mm_set1_epi32(std::int32_t(bg)), one4 = _mm_castps_si128(_mm_set1_ps(1.0f));
                const __m128i none4 = _mm_set1_epi32(-1);
                static_assert(kNoIndex == 0xffffffffu, "the cleared id is all ones");
                for (; x + 3 <= x1; x += 4) {
                    const std::size_t i = base + std::size_t(x);
                    _mm_storeu_si128(reinterpret_cast<__m128i*>(color + i * 4), bg4);
                    _mm_storeu_si128(reinterpret_cast<__m128i*>(depth + i), one4);
                    _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + i), none4);
                }
#endif
                for (; x <= x1; ++x) {
                    store_rgba(color + (base + std::size_t(x)) * 4, bg);
                    depth[base + std::size_t(x)] = 1.0f;
                    ids[base + std::size_t(x)] = kNoIndex;
                }
            }
        }
        for (std::size_t c = 0; c < nchunks; ++c) {
            const Chunk& ch = S.chunks[c];
            for (std::uint32_t i = ch.offsets[std::size_t(t)]; i < ch.offsets[std::size_t(t) + 1]; ++i)
                raster_in_rect(ds, ch.prims[ch.items[i]], x0, y0, x1, y1, color, depth, ids);
        }
    });

    if (stats) {
        *stats = RenderStats{};
        for (std::size_t c = 0; c < nchunks; ++c) {
            stats->triangles_in += S.chunks[c].stats.triangles_in;
            stats->triangles_clipped += S.chunks[c].stats.triangles_clipped;
            stats->triangles_setup += S.chunks[c].stats.triangles_setup;
            stats->triangles_culled += S.chunks[c].stats.triangles_culled;
        }
    }
    return Status::success();
}

Status render(const Mesh& mesh, const RenderParams& params, Framebuffer& fb, RenderStats* stats) {
    Rasterizer r;
    return r.draw(mesh, params, fb, stats);
}

int raster_simd_level() { return simd_level(); }

}  // namespace facetex
