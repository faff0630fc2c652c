// The native verdict (SPEC.md §7.4), moved here from tools/gl/oracle_main.cpp so `facetex verify` and the
// oracle harness apply one rule.
//
// A port's fragment stage sees texture coordinates that differ from the oracle's for two reasons:
//  (1) position: the oracle interpolates from vertices snapped to 1/256 px, an ordinary pipeline from its own
//      (llvmpipe: unsnapped binary32) window positions. Inside a triangle covered by both, the port's
//      attribute at p is the oracle's at a point p' with |p' − p| ≤ eps per axis (the affine map between the
//      two triangles moves every interior point by a convex combination of the vertex moves), so an
//      attribute a moves by at most eps·(|∂a/∂x| + |∂a/∂y|), with the oracle's exact derivatives;
//      eps = kPosEps = 2^-9 px, half a snapping step (a snapped vertex is within 2^-9 px of the float one);
//  (2) arithmetic: binary32 plane equations and the division by the interpolated 1/w: kCoordBits = 20
//      accurate bits of the coordinate (relative 2^-20 of max(|a|, 1); dEQP's coordBits for interpolated
//      texture coordinates), plus kUvwSteps = 1 step of the 8 fractional texel bits (2^-8 texel: rounding the
//      texel coordinate to the weight grid flips one step for any tiny difference; dEQP's uvwBits).
// Per axis, in units of 1/256 texel: delta = 256·size·(eps·(|∂u/∂x| + |∂u/∂y|) + 2^-20·max(|u|, 1)) + 1.
// The oracle's own lookups (sample_fixed: same wrap, filter, 8-bit weights) over every fixed-point texel
// coordinate of [S − delta, S + delta] × [T − delta, T + delta] give per channel an interval [lo, hi]; the
// native value must lie in [lo − 1, hi + 1] (±1: the port's float filter and its float → UNORM8 rounding).
// Lambert multiplies by a factor whose normal moves by the same rule (|Δ(n̂·l)| ≤ |Δn| / |n|); vertex
// colour: the interpolated colour ± its own delta (×255); flat colour: ±1. Coverage: exactly equal.
#include "verify.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <climits>
#include <cstdint>
#include <cstring>

#include "facetex/io.hpp"
#include "verify_snap.hpp"

namespace facetex::verify {

int uvw_steps(int subtexel_bits) { return 1 << (kSubtexelBits - std::min(std::max(subtexel_bits, 1), kSubtexelBits)); }

double position_eps(int subpixel_bits) {
    return subpixel_bits >= kSubpixelBits ? kPosEps : std::ldexp(1.0, -(subpixel_bits + 1)) + kPosEps;
}

const char* const kNativeTolerance =
    "native: coverage mismatches 0; every covered pixel within +-1 of the oracle's lookups over its texcoord "
    "neighbourhood (position 2^-9 px x oracle derivatives, 2^-20 relative, 2^-8 texel; SPEC.md 7.4)";
const char* const kSnapTolerance =
    "native, N sub-pixel bits: coverage differs only where an edge moved by d = 2^-(N+1) + 2^-9 px per corner may "
    "cross the centre; every covered pixel within +-1 of the lookups of a triangle that may have written it, over "
    "its texcoord neighbourhood (position d x derivatives, 2^-20 relative, 2^-M texel for M sub-texel bits; "
    "SPEC.md 7.4)";

Shading shading_for(const RenderParams& rp, const Mesh& mesh) {
    Shading s;
    s.base[0] = float(rp.flat_color.r), s.base[1] = float(rp.flat_color.g), s.base[2] = float(rp.flat_color.b);
    s.base[3] = float(rp.flat_color.a);
    // The light as the draw normalises it (§5.7): the zero vector when its length is 0 or not finite.
    const float l0 = rp.light_dir.x, l1 = rp.light_dir.y, l2 = rp.light_dir.z;
    const float len = std::sqrt(((l0 * l0) + (l1 * l1)) + (l2 * l2));
    const bool usable = len > 0.0f && std::isfinite(len);
    s.lx = usable ? l0 / len : 0.0f, s.ly = usable ? l1 / len : 0.0f, s.lz = usable ? l2 / len : 0.0f;
    s.ambient = rp.ambient, s.diffuse = rp.diffuse;
    s.sampler = rp.sampler;
    s.wireframe = rp.wireframe;
    // §5.7: the base colour is the texture's when the draw has one and the mesh has texcoords.
    const bool textured = rp.texture && !mesh.texcoords.empty();
    if (textured) s.tex = rp.texture;
    if (rp.shade == Shade::color) s.kind = Shading::color;
    else if (rp.shade == Shade::lambert) s.kind = textured ? Shading::lambert_texture : Shading::lambert_flat;
    else if (rp.shade == Shade::unlit && textured) s.kind = Shading::texture;
    else s.kind = Shading::flat;
    const bool samples = s.kind == Shading::texture || s.kind == Shading::lambert_texture;
    if (!samples) s.tex = nullptr;
    // §5.12: 16-bit linear working precision when the draw samples an sRGB texture or writes an sRGB target.
    s.srgb_texture = rp.srgb_texture && samples;
    s.srgb_target = rp.srgb_target;
    s.p16 = s.srgb_texture || s.srgb_target;
    s.blend = rp.blend == Blend::alpha;
    s.cull = rp.cull, s.depth_func = rp.depth_func, s.depth_write = rp.depth_write;
    if (samples && rp.sampler.mip != MipFilter::none)
        s.levels = rp.mip_levels ? *rp.mip_levels : make_mip_chain(*rp.texture);
    return s;
}

namespace {

// The stated LOD precision (§7.4 "Mipmaps"): the port's log2 and λ arithmetic, 2^-6 of a level (dEQP's
// lodBits), in the 1/256-level units of §5.11.
constexpr std::int64_t kLodBitsUnits = 4;
// The port's sRGB decode: within 2^-12 of L(c/255) (the D3D / Vulkan conversion precision), 65535·2^-12 = 16
// units of the 16-bit working precision.
constexpr int kSrgbDecodeSlack = 16;

int work_max(const Shading& s) { return s.p16 ? 65535 : 255; }
int work_up(const Shading& s) { return s.p16 ? 257 : 1; }  // one 8-bit step in the working precision

int satr(double x, int M) {  // sat8r / sat16r (§5.12) on a wider value
    const double y = x + 0.5;
    if (!(y >= 0.0)) return 0;
    if (y >= double(M)) return M;
    return static_cast<int>(y);
}

// Half-width of the neighbourhood of attribute j (channels j, 5 + j, 10 + j of an AttributeExport pixel) in
// the attribute's own units: eps·(|∂a/∂x| + |∂a/∂y|) + 2^-kCoordBits·max(|a|, 1).
double attr_delta(const float* a, int j, double eps) {
    return eps * (std::fabs(double(a[5 + j])) + std::fabs(double(a[10 + j]))) +
           std::ldexp(std::max(std::fabs(double(a[j])), 1.0), -kCoordBits);
}

std::int64_t floor_div256(std::int64_t x) { return x >= 0 ? x / 256 : -((-x + 255) / 256); }

int wrap_index(std::int64_t i, int n, Wrap w) {  // §5.8
    if (i >= 0 && i < n) return int(i);
    if (w == Wrap::clamp) return i < 0 ? 0 : n - 1;
    if (w == Wrap::repeat) {
        const std::int64_t m = i % n;
        return int(m < 0 ? m + n : m);
    }
    std::int64_t m = i % (2 * std::int64_t(n));
    if (m < 0) m += 2 * std::int64_t(n);
    return int(m < n ? m : 2 * std::int64_t(n) - 1 - m);
}

// Channel ch of texel (i, j) (j counted from the bottom row, §5.8's flip) in the working precision (§5.12):
// the byte, or in 16-bit the sRGB decode table (R, G, B of an sRGB texture) or the byte times 257.
int texel_work(const Shading& s, const Texture& t, int i, int j, int ch) {
    const std::uint32_t px = t.texels[std::size_t(t.height - 1 - j) * std::size_t(t.width) + std::size_t(i)];
    const std::uint32_t c = (px >> (8 * ch)) & 255u;
    if (!s.p16) return int(c);
    if (s.srgb_texture && ch < 3) return int(srgb_decode16_table()[c]);
    return int(c * 257u);
}

// §5.8's lookup of one level at fixed texel coordinates (S, T), every channel in the working precision.
void sample_work(const Shading& s, const Texture& t, std::int64_t S, std::int64_t T, Filter f, int out[4]) {
    const Wrap w = s.sampler.wrap;
    if (f == Filter::nearest) {
        const int i = wrap_index(floor_div256(S + 128), t.width, w), j = wrap_index(floor_div256(T + 128), t.height, w);
        for (int ch = 0; ch < 4; ++ch) out[ch] = texel_work(s, t, i, j, ch);
        return;
    }
    const std::int64_t x0 = floor_div256(S), y0 = floor_div256(T);
    const int fx = int(S - 256 * x0), fy = int(T - 256 * y0);
    const int i0 = wrap_index(x0, t.width, w), i1 = wrap_index(x0 + 1, t.width, w);
    const int j0 = wrap_index(y0, t.height, w), j1 = wrap_index(y0 + 1, t.height, w);
    for (int ch = 0; ch < 4; ++ch) {
        const int top = (texel_work(s, t, i0, j0, ch) * (256 - fx) + texel_work(s, t, i1, j0, ch) * fx + 128) >> 8;
        const int bottom = (texel_work(s, t, i0, j1, ch) * (256 - fx) + texel_work(s, t, i1, j1, ch) * fx + 128) >> 8;
        out[ch] = (top * (256 - fy) + bottom * fy + 128) >> 8;
    }
}

// Merges into [lo, hi] (per channel R, G, B, A, working precision) the oracle's lookups of level t at every
// fixed-point texel coordinate within ±dS, ±dT (1/256 texel of t) of (u, v) scaled to t's size (§5.8: GL
// scales the coordinate by each level's size). Nearest visits each texel of the range once; bilinear visits
// every fixed-point coordinate, or — when the box holds more than 2^16 of them — takes the texels its
// footprint touches (a bilinear result lies between its four texels, so this only widens the interval).
void lookup_interval(const Shading& s, const Texture& t, float u, float v, double dS, double dT, int lo[4], int hi[4]) {
    const double sS = double(u * static_cast<float>(t.width * 256)), sT = double(v * static_cast<float>(t.height * 256));
    const double lim = 1073741824.0;
    auto cl = [&](double x) { return std::min(std::max(x, -lim), lim); };
    const std::int64_t S0 = std::int64_t(std::floor(cl(sS - dS))) - 128, S1 = std::int64_t(std::ceil(cl(sS + dS))) - 128;
    const std::int64_t T0 = std::int64_t(std::floor(cl(sT - dT))) - 128, T1 = std::int64_t(std::ceil(cl(sT + dT))) - 128;
    int px[4];
    auto take = [&]() {
        for (int c = 0; c < 4; ++c) lo[c] = std::min(lo[c], px[c]), hi[c] = std::max(hi[c], px[c]);
    };
    auto texels = [&](std::int64_t i0, std::int64_t i1, std::int64_t j0, std::int64_t j1) {
        // Beyond one period every texel is reachable: cap the loops at twice the level's size.
        i1 = std::min(i1, i0 + 2 * t.width);
        j1 = std::min(j1, j0 + 2 * t.height);
        for (std::int64_t j = j0; j <= j1; ++j)
            for (std::int64_t i = i0; i <= i1; ++i) {
                sample_work(s, t, i * 256, j * 256, Filter::nearest, px);
                take();
            }
    };
    if (s.sampler.filter == Filter::nearest) {
        texels(floor_div256(S0 + 128), floor_div256(S1 + 128), floor_div256(T0 + 128), floor_div256(T1 + 128));
    } else if ((S1 - S0 + 1) * (T1 - T0 + 1) <= 65536) {
        for (std::int64_t T = T0; T <= T1; ++T)
            for (std::int64_t S = S0; S <= S1; ++S) {
                sample_work(s, t, S, T, Filter::bilinear, px);
                take();
            }
    } else {
        texels(floor_div256(S0), floor_div256(S1) + 1, floor_div256(T0), floor_div256(T1) + 1);
    }
}

// The texture colour interval of one fragment (working precision, R, G, B, A): the union over the levels of
// `lod` of each level's lookup interval; +-1 8-bit step when the port may lerp between levels (its own
// lerp's rounding); +-kSrgbDecodeSlack on R, G, B of an sRGB texture (its decode's precision, before
// filtering: a filter is a convex combination, so widening its result is the same). *delta: the
// neighbourhood's half-width in level-0 texels.
void texture_interval(const Shading& s, const float* a, double eps, const LodRange& lod, int lo[4], int hi[4],
                      double* delta) {
    for (int c = 0; c < 4; ++c) lo[c] = INT32_MAX, hi[c] = INT32_MIN;
    const double du = attr_delta(a, 0, eps), dv = attr_delta(a, 1, eps);
    *delta = std::max(256.0 * s.tex->width * du + s.uvw_steps, 256.0 * s.tex->height * dv + s.uvw_steps) / 256.0;
    for (int d = lod.d0; d <= lod.d1; ++d) {
        const Texture& t = d == 0 ? *s.tex : s.levels[std::size_t(d - 1)];
        lookup_interval(s, t, a[0], a[1], 256.0 * t.width * du + s.uvw_steps, 256.0 * t.height * dv + s.uvw_steps, lo, hi);
    }
    const int M = work_max(s);
    for (int c = 0; c < 4; ++c) {
        const int w = (lod.lerp ? work_up(s) : 0) + (s.srgb_texture && c < 3 ? kSrgbDecodeSlack : 0);
        lo[c] = std::max(0, lo[c] - w), hi[c] = std::min(M, hi[c] + w);
    }
}

// The fragment's colour interval before the store (working precision, R, G, B, A), by shading kind (§7.4).
// Without lookups only *delta is computed.
void fragment_interval(const Shading& s, const float* a, double eps, bool lookups, const LodRange& lod, int lo[4],
                       int hi[4], double* delta) {
    const int M = work_max(s), up = work_up(s);
    *delta = 0.0;
    for (int c = 0; c < 4; ++c) lo[c] = hi[c] = int(s.base[c]) * up;  // the flat colour (flat, lambert_flat)
    if (s.kind == Shading::texture || s.kind == Shading::lambert_texture) {
        if (lookups) texture_interval(s, a, eps, lod, lo, hi, delta);
        else *delta = std::max(256.0 * s.tex->width * attr_delta(a, 0, eps) + s.uvw_steps,
                               256.0 * s.tex->height * attr_delta(a, 1, eps) + s.uvw_steps) / 256.0;
    }
    if (s.kind == Shading::lambert_texture || s.kind == Shading::lambert_flat) {
        const float nx = a[2], ny = a[3], nz = a[4];
        const float len2 = ((nx * nx) + (ny * ny)) + (nz * nz);
        double fmin = s.ambient, fmax = s.ambient;
        if (len2 > 0.0f) {
            const double nl = double((((nx * s.lx) + (ny * s.ly)) + (nz * s.lz)) / std::sqrt(len2));
            double dn2 = 0.0;
            for (int j = 2; j < 5; ++j) dn2 += attr_delta(a, j, eps) * attr_delta(a, j, eps);
            const double dnl = std::sqrt(dn2) / std::sqrt(double(len2));  // |Δ(n̂·l)| ≤ |Δn| / |n| (first order)
            fmin = s.ambient + s.diffuse * std::max(nl - dnl, 0.0);
            fmax = s.ambient + s.diffuse * std::max(nl + dnl, 0.0);
        }
        for (int c = 0; c < 3; ++c) {
            lo[c] = satr(double(lo[c]) * fmin, M);
            hi[c] = satr(double(hi[c]) * fmax, M);
        }
    } else if (s.kind == Shading::color) {
        for (int c = 0; c < 3; ++c) {
            const double d = attr_delta(a, 2 + c, eps), x = double(a[2 + c]);
            *delta = std::max(*delta, 255.0 * d);
            lo[c] = satr(double(M) * (x - d), M);
            hi[c] = satr(double(M) * (x + d), M);
        }
        lo[3] = hi[3] = M;
    }
}

// §5.12's store of working value x (channel ch) as the target's byte: itself in 8-bit; in 16-bit the sRGB
// encode (R, G, B of an sRGB target) or (x + 128) / 257. Monotone, so an interval maps to an interval.
int store8(const Shading& s, int ch, int x) {
    x = std::min(std::max(x, 0), work_max(s));
    if (!s.p16) return x;
    if (s.srgb_target && ch < 3) return int(srgb_encode16(std::uint32_t(x)));
    return (x + 128) / 257;
}

// The stored byte d of channel ch read back in the working precision (§5.13): decoded for R, G, B of an
// sRGB target, else d·257 in 16-bit.
int load_work(const Shading& s, int ch, int d) {
    if (!s.p16) return d;
    if (s.srgb_target && ch < 3) return int(srgb_decode16_table()[d]);
    return d * 257;
}

}  // namespace

LodRange lod_range(const Shading& s, const double (*deriv)[4], int n) {
    LodRange r;
    if (!s.tex || s.sampler.mip == MipFilter::none || s.levels.empty()) return r;
    const int q = int(s.levels.size());
    double lo[4], hi[4];
    for (int c = 0; c < 4; ++c) lo[c] = hi[c] = deriv[0][c];
    for (int k = 1; k < n; ++k)
        for (int c = 0; c < 4; ++c) lo[c] = std::min(lo[c], deriv[k][c]), hi[c] = std::max(hi[c], deriv[k][c]);
    for (int c = 0; c < 4; ++c)
        if (!std::isfinite(lo[c]) || !std::isfinite(hi[c])) {
            r.d0 = 0, r.d1 = q, r.lerp = s.sampler.mip == MipFilter::linear;
            return r;
        }
    // |component| over its range: 0 when the range straddles 0.
    double alo[4], ahi[4];
    for (int c = 0; c < 4; ++c) {
        alo[c] = lo[c] <= 0.0 && hi[c] >= 0.0 ? 0.0 : std::min(std::fabs(lo[c]), std::fabs(hi[c]));
        ahi[c] = std::max(std::fabs(lo[c]), std::fabs(hi[c]));
    }
    // (sx, tx, sy, ty): m_u = max(|sx|, |sy|), m_v = max(|tx|, |ty|); GL allows any scale factor in
    // [max(m_u, m_v), m_u + m_v].
    const double len_lo = std::max(std::max(alo[0], alo[2]), std::max(alo[1], alo[3]));
    const double len_hi = std::max(ahi[0], ahi[2]) + std::max(ahi[1], ahi[3]);
    // ⌊256·log2 len⌋ by §5.11's exact table on float(len²) (one rounding: < 10^-5 units), widened by one unit
    // each way for it and by one more upward for the ceiling.
    auto level_units = [](double len, bool upper) -> std::int64_t {
        if (!(len > 0.0)) return -32768;
        const float f = static_cast<float>(len * len);
        if (!(f > 0.0f)) return -32768;
        if (std::isinf(f)) return 16384;
        return std::int64_t(lod_log2_fixed(f)) + (upper ? 2 : -1);
    };
    const std::int64_t B = std::int64_t(std::nearbyint(s.sampler.lod_bias * 256.0f));
    const std::int64_t m0 = std::int64_t(std::nearbyint(s.sampler.min_lod * 256.0f));
    const std::int64_t m1 = std::int64_t(std::nearbyint(s.sampler.max_lod * 256.0f));
    auto clampl = [&](std::int64_t l) { return std::min(std::max(l, m0), m1); };
    const std::int64_t L0 = clampl(level_units(len_lo, false) - kLodBitsUnits + B);
    const std::int64_t L1 = clampl(level_units(len_hi, true) + kLodBitsUnits + B);
    if (s.sampler.mip == MipFilter::nearest) {
        auto sel = [&](std::int64_t l) { return l <= 0 ? 0 : int(std::min<std::int64_t>(q, (l + 127) >> 8)); };
        r.d0 = sel(L0), r.d1 = sel(L1);
    } else {
        r.d0 = L0 <= 0 ? 0 : int(std::min<std::int64_t>(q, L0 >> 8));
        r.d1 = L1 <= 0 ? 0 : int(std::min<std::int64_t>(q, (L1 >> 8) + 1));
        r.lerp = r.d1 > r.d0;
    }
    return r;
}

bool within_interval(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got, double eps,
                     bool lookups, double* delta, int* lo_out, int* hi_out, const LodRange* lod) {
    const LodRange none;
    int w_lo[4], w_hi[4];
    fragment_interval(s, a, eps, lookups, lod ? *lod : none, w_lo, w_hi, delta);
    // A linear 8-bit texture on an sRGB target: the port filters the bytes with its own 8-bit arithmetic
    // before the encode, so its filter's ±1 is one 8-bit step of the linear value (257 in 16-bit), taken
    // before the (non-linear) store; the ±1 after it is the encode's rounding.
    if (lookups && s.srgb_target && !s.srgb_texture && (s.kind == Shading::texture || s.kind == Shading::lambert_texture))
        for (int c = 0; c < 3; ++c) w_lo[c] = std::max(0, w_lo[c] - 257), w_hi[c] = std::min(65535, w_hi[c] + 257);
    int lo[3], hi[3];
    for (int c = 0; c < 3; ++c) {
        // The store is monotone; the oracle's own value is one of the interval's.
        lo[c] = store8(s, c, w_lo[c]), hi[c] = store8(s, c, w_hi[c]);
        if (want) lo[c] = std::min(lo[c], int(want[c])), hi[c] = std::max(hi[c], int(want[c]));
    }
    if (lo_out)
        for (int c = 0; c < 3; ++c) lo_out[c] = lo[c], hi_out[c] = hi[c];
    for (int c = 0; c < 3; ++c)
        if (int(got[c]) < lo[c] - 1 || int(got[c]) > hi[c] + 1) return false;
    return true;
}

double eps_needed(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got,
                  const LodRange* lod) {
    constexpr double kEpsSearchMax = 1.0 / 16.0;
    double d = 0.0;
    if (within_interval(s, a, want, got, 0.0, true, &d, nullptr, nullptr, lod)) return 0.0;
    if (!within_interval(s, a, want, got, kEpsSearchMax, true, &d, nullptr, nullptr, lod)) return HUGE_VAL;
    double lo = 0.0, hi = kEpsSearchMax;
    for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (within_interval(s, a, want, got, mid, true, &d, nullptr, nullptr, lod) ? hi : lo) = mid;
    }
    return hi;
}

namespace {

// One fragment of a chain: shading s, 15 channels a. `optional`: the port may or may not have drawn it (fewer
// sub-pixel bits): the interval becomes the hull of both outcomes — the blend is increasing in the destination,
// so the hull holds the result of every subset of optional fragments.
void blend_step(const Shading& s, const float* a, double eps, bool lookups, bool optional, int lo8[4], int hi8[4],
                double* delta) {
    double der[1][4] = {{double(a[5]) * (s.tex ? s.tex->width : 1), double(a[6]) * (s.tex ? s.tex->height : 1),
                         double(a[10]) * (s.tex ? s.tex->width : 1), double(a[11]) * (s.tex ? s.tex->height : 1)}};
    const LodRange lod = lod_range(s, der, 1);
    int slo[4], shi[4];
    double d = 0.0;
    fragment_interval(s, a, eps, lookups, lod, slo, shi, &d);
    *delta = std::max(*delta, d);
    const int M = work_max(s), up = s.kind == Shading::flat ? 0 : work_up(s);
    for (int c = 0; c < 4; ++c) slo[c] = std::max(0, slo[c] - up), shi[c] = std::min(M, shi[c] + up);
    int nlo[4], nhi[4];
    if (!s.blend) {
        for (int c = 0; c < 3; ++c)
            nlo[c] = std::max(0, store8(s, c, slo[c]) - 1), nhi[c] = std::min(255, store8(s, c, shi[c]) + 1);
        nlo[3] = nhi[3] = 255;
    } else {
        for (int c = 0; c < 4; ++c) {
            const std::int64_t dl = load_work(s, c, lo8[c]), dh = load_work(s, c, hi8[c]);
            std::int64_t vmin = INT64_MAX, vmax = INT64_MIN;
            for (std::int64_t sv : {std::int64_t(slo[c]), std::int64_t(shi[c])})
                for (std::int64_t al : {std::int64_t(slo[3]), std::int64_t(shi[3])})
                    for (std::int64_t dv : {dl, dh}) {
                        const std::int64_t v = (sv * al + dv * (M - al) + (M - 1) / 2) / M;
                        vmin = std::min(vmin, v), vmax = std::max(vmax, v);
                    }
            nlo[c] = std::max(0, store8(s, c, int(vmin)) - 1);
            nhi[c] = std::min(255, store8(s, c, int(vmax)) + 1);
        }
    }
    for (int c = 0; c < 4; ++c) {
        lo8[c] = optional ? std::min(lo8[c], nlo[c]) : nlo[c];
        hi8[c] = optional ? std::max(hi8[c], nhi[c]) : nhi[c];
    }
}

// A chain's fragments at one pixel: shading and channels, each optional or not (blend_step).
struct ChainFragment {
    const Shading* s;
    const float* a;
    bool optional;
};

// Blending (§7.4 "Blending"): the interval of the stored bytes (R, G, B, A) of one pixel carried through its
// fragments in submission order from the background. Per fragment: the source interval (working precision;
// +-1 8-bit step for the port's own filter / shading arithmetic unless the colour is flat), its alpha's
// interval, the destination's interval read back; s·α + d·(M − α) is increasing in s and d and linear in α,
// so its range over the box is the range of §5.13's rounded value at the 8 corners; stored (monotone), then
// +-1 for the port's blend and UNORM conversion. A fragment that does not blend replaces the interval (its
// store +-1, alpha 255).
struct BlendChain {
    const Inputs* in = nullptr;
    const std::vector<std::uint32_t>* first = nullptr;  // per pixel, the index of its first fragment in `order`
    const std::vector<std::uint32_t>* order = nullptr;  // fragment indices grouped by pixel, in submission order
    // Fewer sub-pixel bits: the pixel's fragments as the snapping allows them (verify_native fills it per pixel
    // before ok / run); empty: the oracle's fragments, none optional.
    std::vector<ChainFragment> snap;
    bool use_snap = false;

    void run(std::size_t pixel, double eps, bool lookups, int lo8[4], int hi8[4], double* delta) const {
        static const Shading kBackground;
        const Rgba8 bg = in->background;
        const int b[4] = {bg.r, bg.g, bg.b, bg.a};
        for (int c = 0; c < 4; ++c) lo8[c] = hi8[c] = b[c];
        *delta = 0.0;
        if (use_snap) {
            for (const ChainFragment& f : snap) blend_step(*f.s, f.a, eps, lookups, f.optional, lo8, hi8, delta);
            return;
        }
        for (std::uint32_t k = (*first)[pixel]; k < (*first)[pixel + 1]; ++k) {
            const std::uint32_t f = (*order)[k];
            const std::uint32_t part = (*in->frag_part)[f];
            const Shading& s = part < in->shadings->size() ? (*in->shadings)[part] : kBackground;
            blend_step(s, &(*in->frag_values)[std::size_t(f) * AttributeExport::kChannels], eps, lookups, false, lo8,
                       hi8, delta);
        }
    }
    bool ok(std::size_t pixel, const std::uint8_t* got, double eps, bool lookups, double* delta, int* lo, int* hi) const {
        int l[4], h[4];
        run(pixel, eps, lookups, l, h, delta);
        bool pass = true;
        for (int c = 0; c < 3; ++c) {
            // lo/hi as the other verdicts report them: the interval before a final +-1 (here already in it).
            if (lo) lo[c] = l[c] + 1, hi[c] = h[c] - 1;
            pass = pass && int(got[c]) >= l[c] && int(got[c]) <= h[c];
        }
        return pass;
    }
    double eps_needed(std::size_t pixel, const std::uint8_t* got) const {
        constexpr double kEpsSearchMax = 1.0 / 16.0;
        double d = 0.0;
        if (ok(pixel, got, 0.0, true, &d, nullptr, nullptr)) return 0.0;
        if (!ok(pixel, got, kEpsSearchMax, true, &d, nullptr, nullptr)) return HUGE_VAL;
        double lo = 0.0, hi = kEpsSearchMax;
        for (int i = 0; i < 20; ++i) {
            const double mid = 0.5 * (lo + hi);
            (ok(pixel, got, mid, true, &d, nullptr, nullptr) ? hi : lo) = mid;
        }
        return hi;
    }
};

}  // namespace

namespace {

// One verdict's state (verify_native): the inputs, the report being filled, the blending chain's fragment
// order and, with fewer sub-pixel bits, the candidate index and its per-pixel scratch. Each step below is one
// named part of §7.4's rule.
struct Judge {
    const Inputs& in;
    Report& r;
    int W, H;
    bool blending = false, snap = false;
    double eps = kPosEps;
    std::vector<std::uint32_t> first, order;  // blending: the fragments grouped by pixel, submission order
    BlendChain chain;
    SnapIndex sx;
    SnapPixel sp;
    std::vector<std::array<float, AttributeExport::kChannels>> extra;  // candidates' channels at one centre

    Judge(const Inputs& i, Report& rep) : in(i), r(rep), W(i.oracle->width), H(i.oracle->height) {}

    // Blending: the fragments grouped by pixel, each pixel's in submission order (a counting sort: stable).
    void order_fragments() {
        const std::size_t n = in.frag_pixel->size();
        first.assign(std::size_t(W) * std::size_t(H) + 1, 0);
        for (std::uint32_t p : *in.frag_pixel) ++first[p + 1];
        for (std::size_t i = 1; i < first.size(); ++i) first[i] += first[i - 1];
        order.resize(n);
        std::vector<std::uint32_t> next(first.begin(), first.end() - 1);
        for (std::size_t f = 0; f < n; ++f) order[next[(*in.frag_pixel)[f]]++] = std::uint32_t(f);
        chain.in = &in, chain.first = &first, chain.order = &order;
    }

    void fail(int x, int y, bool coverage, const std::uint8_t* a, const std::uint8_t* b, const int* lo, const int* hi) {
        ++r.failing;
        r.bbox[0] = std::min(r.bbox[0], x), r.bbox[1] = std::min(r.bbox[1], y);
        r.bbox[2] = std::max(r.bbox[2], x), r.bbox[3] = std::max(r.bbox[3], y);
        if (r.first.size() >= in.max_listed) return;
        FailingPixel f;
        f.x = x, f.y = y, f.coverage = coverage;
        for (int c = 0; c < 4; ++c) f.oracle[c] = a[c], f.got[c] = b[c];
        if (lo)
            for (int c = 0; c < 3; ++c) f.lo[c] = lo[c], f.hi[c] = hi[c];
        r.first.push_back(f);
    }

    // The LOD's derivative points (§7.4 "Mipmaps"): the pixel and its 8 neighbours drawn by the same triangle
    // of the same part (a port's 2×2 quad differences and per-quad LOD evaluate the derivative up to 1 px
    // away, in both directions); a neighbour outside the triangle (a helper invocation) by linear
    // extrapolation through the pixel from the opposite neighbour, when that one is inside.
    LodRange lod_at(const Shading& s, std::size_t i, int x, int y) const {
        double der[9][4];
        int n = 0;
        const double w = s.tex ? s.tex->width : 1, h = s.tex ? s.tex->height : 1;
        auto load = [&](std::size_t j, double* d) {
            const float* a = &in.attrs->values[j * AttributeExport::kChannels];
            d[0] = double(a[5]) * w, d[1] = double(a[6]) * h, d[2] = double(a[10]) * w, d[3] = double(a[11]) * h;
        };
        load(i, der[n++]);
        const std::uint32_t part = in.part ? (*in.part)[i] : 0;
        const std::uint32_t tri = in.triangle ? (*in.triangle)[i] : kNoIndex;
        auto same = [&](int xx, int yy) {
            if (!in.triangle || xx < 0 || yy < 0 || xx >= W || yy >= H) return false;
            const std::size_t j = std::size_t(yy) * std::size_t(W) + std::size_t(xx);
            return (in.part ? (*in.part)[j] : 0) == part && (*in.triangle)[j] == tri;
        };
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if (dx == 0 && dy == 0) continue;
                if (same(x + dx, y + dy)) {
                    load(std::size_t(y + dy) * std::size_t(W) + std::size_t(x + dx), der[n++]);
                } else if (same(x - dx, y - dy)) {
                    double o[4];
                    load(std::size_t(y - dy) * std::size_t(W) + std::size_t(x - dx), o);
                    for (int c = 0; c < 4; ++c) der[n][c] = 2.0 * der[0][c] - o[c];
                    ++n;
                }
            }
        return lod_range(s, der, n);
    }

    // A covered pixel judged against every candidate that may have written it last (each with its own
    // attribute function at the centre and, mipmapped, its derivatives there and at the 8 neighbours); the
    // oracle's own writer with its exported channels and value.
    bool judge_candidates(std::size_t i, int x, int y, const std::uint8_t* want, const std::uint8_t* got, double* delta,
                          int lo[3], int hi[3]) const {
        const double wx = x + 0.5, wy = (H - 1 - y) + 0.5;
        const std::uint32_t opart = want && in.part ? (*in.part)[i] : 0xFFFFFFFFu;
        const std::uint32_t otri = want && in.triangle ? (*in.triangle)[i] : kNoIndex;
        bool any = false;
        for (const SnapPixel::Cand& c : sp.cands) {
            const Shading& s = (*in.shadings)[c.part];
            const AttributeExport::Primitive& pr = (*in.prims)[c.prim];
            const bool own = want && c.part == opart && c.triangle == otri;
            float at[AttributeExport::kChannels];
            if (own) std::copy_n(&in.attrs->values[i * AttributeExport::kChannels], AttributeExport::kChannels, at);
            else if (!primitive_attributes(pr, wx, wy, at)) continue;
            LodRange lod;
            if (s.tex && s.sampler.mip != MipFilter::none) {
                // The fragment first, then its neighbours by the same attribute function (a port's quad
                // differences, helper pixels included, evaluate it up to 1 px away).
                double der[9][4];
                auto put = [&](const float* an, double* o) {
                    o[0] = double(an[5]) * s.tex->width, o[1] = double(an[6]) * s.tex->height;
                    o[2] = double(an[10]) * s.tex->width, o[3] = double(an[11]) * s.tex->height;
                };
                put(at, der[0]);
                int n = 1;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        float an[AttributeExport::kChannels];
                        if ((dx != 0 || dy != 0) && primitive_attributes(pr, wx + dx, wy + dy, an)) put(an, der[n++]);
                    }
                lod = lod_range(s, der, n);
            }
            double d = 0.0;
            const bool ok = within_interval(s, at, own ? want : nullptr, got, eps, true, &d, lo, hi, &lod);
            *delta = std::max(*delta, d);
            any = true;
            if (ok) return true;
        }
        if (!any)
            for (int c = 0; c < 3; ++c) lo[c] = 256, hi[c] = -2;  // no candidate: nothing explains the pixel
        return false;
    }

    // Blending: the pixel's chain as the snapping allows it — the oracle's fragments (certain where their
    // triangle certainly covers the centre and, depth-tested, no earlier candidate that writes depth may be
    // nearer, else optional) merged in submission order with the candidates the oracle did not draw there
    // (optional, their channels at the centre).
    void snap_chain(std::size_t i, int x, int y) {
        static const Shading kBackground;
        chain.snap.clear();
        extra.clear();
        extra.reserve(sp.cands.size());
        const double wx = x + 0.5, wy = (H - 1 - y) + 0.5;
        std::size_t c = 0;
        auto add_cand = [&](const SnapPixel::Cand& k) {
            std::array<float, AttributeExport::kChannels> at;
            if (!primitive_attributes((*in.prims)[k.prim], wx, wy, at.data())) return;
            extra.push_back(at);
            chain.snap.push_back(ChainFragment{&(*in.shadings)[k.part], extra.back().data(), true});
        };
        for (std::uint32_t k = first[i]; k < first[i + 1]; ++k) {
            const std::uint32_t f = order[k];
            const std::uint32_t part = (*in.frag_part)[f], tri = (*in.frag_triangle)[f];
            auto before = [&](const SnapPixel::Cand& q) { return q.part < part || (q.part == part && q.triangle < tri); };
            while (c < sp.cands.size() && before(sp.cands[c])) add_cand(sp.cands[c++]);
            bool certain = false;
            if (c < sp.cands.size() && sp.cands[c].part == part && sp.cands[c].triangle == tri) {
                certain = sp.cands[c].inside;
                if (certain && part < in.shadings->size() && (*in.shadings)[part].depth_func != DepthFunc::always) {
                    double lo, hi;
                    candidate_depth(sx, sp.cands[c].prim, i, &lo, &hi);
                    for (std::size_t e = 0; e < c && certain; ++e) {
                        double elo, ehi;
                        candidate_depth(sx, sp.cands[e].prim, i, &elo, &ehi);
                        certain = !(*in.shadings)[sp.cands[e].part].depth_write || elo > hi;
                    }
                }
                ++c;
            }
            const Shading& s = part < in.shadings->size() ? (*in.shadings)[part] : kBackground;
            chain.snap.push_back(ChainFragment{&s, &(*in.frag_values)[std::size_t(f) * AttributeExport::kChannels], !certain});
        }
        while (c < sp.cands.size()) add_cand(sp.cands[c++]);
        chain.use_snap = true;
    }

    // Coverage: identical, or with fewer sub-pixel bits: covered only where some triangle may reach the centre,
    // uncovered only where none certainly does (or the oracle too left it uncovered). False: a mismatch, listed.
    bool judge_coverage(std::size_t i, int x, int y, const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* h) {
        const bool ca = a[3] != 0, cb = b[3] != 0;
        if (snap) snap_pixel(sx, *in.prims, *in.prim_part, i, blending, sp);
        const bool ok = snap ? (cb ? sp.may : !(sp.must && ca)) : ca == cb;
        if (!ok) {
            ++r.coverage_mismatch;
            if (h) h[0] = 255, h[2] = 255;  // magenta: covered in one image only
            fail(x, y, true, a, b, nullptr, nullptr);
            return false;
        }
        if (ca != cb) {
            ++r.coverage_allowed;
            if (h) h[0] = 0, h[1] = 96, h[2] = 255;  // blue: coverage differs where the snapping allows it
        }
        return true;
    }

    // The colour of a pixel the port covers (pd: the largest channel difference to the oracle's, when it covers
    // it too): within the interval of the oracle's fragment(s), or of a candidate's (fewer sub-pixel bits).
    void judge_colour(std::size_t i, int x, int y, const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* h, int pd) {
        const bool ca = a[3] != 0;
        const float* at = &in.attrs->values[i * AttributeExport::kChannels];
        // A pixel no part wrote (only reachable with a background alpha ≠ 0): the oracle's value ± 1.
        static const Shading kBackground;
        const std::uint32_t k = in.part ? (*in.part)[i] : 0;
        const Shading& s = k < in.shadings->size() ? (*in.shadings)[k] : kBackground;
        // With fewer sub-pixel bits a pixel is judged against its candidates unless the only one is the
        // oracle's own last writer (then as with 8 bits, at the wider ε).
        bool by_candidates = false;
        if (snap && !blending) {
            by_candidates = !ca || !(sp.cands.size() == 1 && in.part && in.triangle && sp.cands[0].part == k &&
                                     sp.cands[0].triangle == (*in.triangle)[i]);
        } else if (snap) {
            snap_chain(i, x, y);
            by_candidates = !ca || chain.snap.size() != first[i + 1] - first[i];
            for (const ChainFragment& f : chain.snap) by_candidates = by_candidates || f.optional;
        }
        r.judged_by_candidates += by_candidates;
        double d = 0.0;
        int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        bool ok;
        LodRange lod;
        if (blending) {
            // Within ±1 of the oracle's own value: its lookups are the interval's (dEQP's fast path).
            ok = (ca && pd <= 1) || chain.ok(i, b, eps, true, &d, lo, hi);
            if (ca && pd <= 1) {
                int l4[4], h4[4];
                chain.run(i, eps, false, l4, h4, &d);
            }
        } else if (by_candidates) {
            ok = (ca && pd <= 1) || judge_candidates(i, x, y, ca ? a : nullptr, b, &d, lo, hi);
        } else {
            if (pd > 1 && s.tex && s.sampler.mip != MipFilter::none) lod = lod_at(s, i, x, y);
            ok = pd <= 1 || within_interval(s, at, a, b, eps, true, &d, lo, hi, &lod);
            if (pd <= 1) within_interval(s, at, a, b, eps, false, &d);
        }
        r.delta_max = std::max(r.delta_max, d);
        if (!ok) {
            ++r.outside_interval;
            int excess = 0;
            for (int c = 0; c < 3; ++c) excess = std::max({excess, lo[c] - 1 - int(b[c]), int(b[c]) - hi[c] - 1});
            if (h) h[0] = std::uint8_t(std::min(255, 128 + 4 * excess)), h[1] = h[2] = 0;  // red: outside
            fail(x, y, false, a, b, lo, hi);
        } else if (ca && pd > 1 && h) {
            h[0] = 0, h[1] = 160, h[2] = 0;  // green: beyond ±1, inside the interval
        }
        if (ca && pd > 1) {
            r.delta_over_1 = std::max(r.delta_over_1, d);
            // The smallest ε that admits the pixel against the oracle's own fragments (§7.4's figure; not for
            // a pixel judged against other triangles, where no single ε is the question).
            chain.use_snap = false;
            if (!by_candidates)
                r.eps_needed_px = std::max(r.eps_needed_px, blending ? chain.eps_needed(i, b) : eps_needed(s, at, a, b, &lod));
        }
    }

    void judge_pixel(int x, int y) {
        const std::size_t i = std::size_t(y) * std::size_t(W) + std::size_t(x);
        const std::uint8_t* a = &in.oracle->data[i * 4];
        const std::uint8_t* b = &in.port->data[i * 4];
        std::uint8_t* h = in.heat ? &r.heat.data[i * 4] : nullptr;
        if (h) h[3] = 255;
        const bool ca = a[3] != 0, cb = b[3] != 0;
        r.covered += ca;
        if (!judge_coverage(i, x, y, a, b, h) || !cb) return;  // black: covered in neither (or blue)
        int pd = 0;
        if (ca) {
            for (int c = 0; c < 3; ++c) pd = std::max(pd, std::abs(int(a[c]) - int(b[c])));
            r.max_diff_covered = std::max(r.max_diff_covered, pd);
            r.covered_over_1 += pd > 1;
            if (r.has_depth)
                r.depth_max_diff = std::max(r.depth_max_diff, std::fabs(double((*in.oracle_depth)[i]) - double((*in.port_depth)[i])));
            if (h) h[0] = h[1] = h[2] = 64;  // dark grey: within ±1 of the oracle
        }
        if (!in.exact) judge_colour(i, x, y, a, b, h, pd);
    }
};

}  // namespace

Report verify_native(const Inputs& in) {
    assert(in.oracle->channels == 4 && in.port->channels == 4 && in.oracle->width == in.port->width &&
           in.oracle->height == in.port->height);
    Report r;
    Judge j(in, r);
    r.width = j.W, r.height = j.H;
    r.has_depth = in.oracle_depth && in.port_depth;
    bool texel = false, colour = false, blending = false;
    if (!in.exact)
        for (const Shading& s : *in.shadings) {
            texel = texel || s.kind == Shading::texture || s.kind == Shading::lambert_texture;
            colour = colour || s.kind == Shading::color;
            blending = blending || s.blend;
        }
    j.blending = blending && in.frag_pixel && in.frag_triangle && in.frag_part && in.frag_values;
    r.delta_unit = in.exact ? "" : (texel ? "tx" : (colour ? "u8" : ""));
    if (j.blending) j.order_fragments();
    if (in.heat) r.heat = Image(j.W, j.H, 4);
    r.bbox[0] = j.W, r.bbox[1] = j.H;
    // Fewer sub-pixel bits (§7.4): the triangles near each centre decide what coverage and which fragments the
    // snapping allows (verify_snap.hpp).
    j.snap = !in.exact && in.subpixel_bits < kSubpixelBits && in.prims && in.prim_part;
    j.eps = position_eps(in.subpixel_bits);
    r.subpixel_bits = in.subpixel_bits;
    r.subtexel_bits = in.subtexel_bits;
    if (j.snap) build_snap_index(j.sx, *in.prims, *in.prim_part, *in.shadings, j.W, j.H, j.eps);
    for (int y = 0; y < j.H; ++y)
        for (int x = 0; x < j.W; ++x) j.judge_pixel(x, y);
    if (r.failing == 0) r.bbox[0] = 0, r.bbox[1] = 0;
    return r;
}

std::vector<Shading> scene_shadings(const scene::LoadedScene& ls, int subtexel_bits) {
    std::vector<Shading> sh;
    for (std::size_t k = 0; k < ls.parts.size(); ++k) {
        sh.push_back(shading_for(ls.part_params(k, 0), ls.parts[k].mesh));
        sh.back().uvw_steps = uvw_steps(subtexel_bits);
    }
    return sh;
}

void set_scene_inputs(Inputs& in, const scene::LoadedScene& ls, const scene::SceneAttributes& a,
                      const std::vector<Shading>& shadings) {
    in.attrs = &a.attrs;
    in.part = &a.part;
    in.triangle = &a.triangle;
    in.shadings = &shadings;
    in.frag_pixel = &a.frag_pixel;
    in.frag_triangle = &a.frag_triangle;
    in.frag_part = &a.frag_part;
    in.frag_values = &a.frag_values;
    in.prims = a.log_primitives ? &a.prims : nullptr;
    in.prim_part = a.log_primitives ? &a.prim_part : nullptr;
    in.background = ls.spec.background;
}

Result<std::vector<float>> read_depth_pfm(const std::string& path, int width, int height) {
    auto bytes = read_file(path);
    if (!bytes) return bytes.error();
    const std::string s(bytes->begin(), bytes->end());
    // Three header lines: "Pf", "W H", the scale.
    std::size_t pos = 0;
    std::string line[3];
    for (int l = 0; l < 3; ++l) {
        const std::size_t e = s.find('\n', pos);
        if (e == std::string::npos) return Error(path, "not a PFM depth file (expected \"Pf\", \"W H\", scale)");
        line[l] = s.substr(pos, e - pos);
        pos = e + 1;
    }
    if (line[0] != "Pf") return Error(path, "not a one-channel PFM (\"Pf\")");
    if (line[1] != std::to_string(width) + " " + std::to_string(height))
        return Error(path, "the depth is " + line[1] + ", the scene " + std::to_string(width) + " " + std::to_string(height));
    if (line[2].empty() || line[2][0] != '-') return Error(path, "big-endian PFM (scale > 0); expected little-endian");
    const std::size_t row = std::size_t(width) * 4;
    if (s.size() - pos != row * std::size_t(height)) return Error(path, "PFM data size differs from W x H x 4 bytes");
    std::vector<float> out(std::size_t(width) * std::size_t(height));
    for (int r = 0; r < height; ++r)
        for (int x = 0; x < width; ++x) {
            const unsigned char* b = reinterpret_cast<const unsigned char*>(s.data() + pos + std::size_t(r) * row + std::size_t(x) * 4);
            const std::uint32_t u = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
            float f;
            std::memcpy(&f, &u, 4);
            out[std::size_t(height - 1 - r) * std::size_t(width) + std::size_t(x)] = f;
        }
    return out;
}

}  // namespace facetex::verify
