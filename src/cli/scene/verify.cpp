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
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "facetex/io.hpp"

namespace facetex::verify {

const char* const kNativeTolerance =
    "native: coverage mismatches 0; every covered pixel within +-1 of the oracle's lookups over its texcoord "
    "neighbourhood (position 2^-9 px x oracle derivatives, 2^-20 relative, 2^-8 texel; SPEC.md 7.4)";

Shading shading_for(const RenderParams& rp, const Mesh& mesh) {
    Shading s;
    s.base[0] = float(rp.flat_color.r), s.base[1] = float(rp.flat_color.g), s.base[2] = float(rp.flat_color.b);
    s.lx = rp.light_dir.x, s.ly = rp.light_dir.y, s.lz = rp.light_dir.z;
    const float len = std::sqrt(((s.lx * s.lx) + (s.ly * s.ly)) + (s.lz * s.lz));
    if (len > 0.0f) s.lx /= len, s.ly /= len, s.lz /= len;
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
    return s;
}

namespace {

std::uint8_t sat8r(double x) {  // SPEC.md §5.7's sat8r on a wider value
    const double y = x + 0.5;
    if (!(y >= 0.0)) return 0;
    if (y >= 255.0) return 255;
    return static_cast<std::uint8_t>(y);
}

// Half-width of the neighbourhood of attribute j (channels j, 5 + j, 10 + j of an AttributeExport pixel) in
// the attribute's own units: eps·(|∂a/∂x| + |∂a/∂y|) + 2^-kCoordBits·max(|a|, 1).
double attr_delta(const float* a, int j, double eps) {
    return eps * (std::fabs(double(a[5 + j])) + std::fabs(double(a[10 + j]))) +
           std::ldexp(std::max(std::fabs(double(a[j])), 1.0), -kCoordBits);
}

// Per-channel [lo, hi] of the oracle's lookups at every fixed-point texel coordinate within ±dS, ±dT (1/256
// texel) of the oracle's own (u, v). Nearest visits each texel of the range once; bilinear visits every
// fixed-point coordinate, or — when the box holds more than 2^16 of them — takes the texels its footprint
// touches (a bilinear result lies between its four texels, so this only widens the interval).
void lookup_interval(const Texture& tex, const Sampler& smp, float u, float v, double dS, double dT, int lo[3],
                     int hi[3]) {
    const double sS = double(u * static_cast<float>(tex.width * 256)), sT = double(v * static_cast<float>(tex.height * 256));
    const double lim = 1073741824.0;
    auto cl = [&](double x) { return std::min(std::max(x, -lim), lim); };
    const std::int64_t S0 = std::int64_t(std::floor(cl(sS - dS))) - 128, S1 = std::int64_t(std::ceil(cl(sS + dS))) - 128;
    const std::int64_t T0 = std::int64_t(std::floor(cl(sT - dT))) - 128, T1 = std::int64_t(std::ceil(cl(sT + dT))) - 128;
    for (int c = 0; c < 3; ++c) lo[c] = 255, hi[c] = 0;
    auto take = [&](std::uint32_t px) {
        for (int c = 0; c < 3; ++c) {
            const int x = int((px >> (8 * c)) & 255u);
            lo[c] = std::min(lo[c], x);
            hi[c] = std::max(hi[c], x);
        }
    };
    auto fdiv = [](std::int64_t x) { return x >= 0 ? x / 256 : -((-x + 255) / 256); };
    Sampler nearest = smp;
    nearest.filter = Filter::nearest;
    auto texels = [&](std::int64_t i0, std::int64_t i1, std::int64_t j0, std::int64_t j1) {
        // Beyond one period every texel is reachable: cap the loops at the texture's size.
        i1 = std::min(i1, i0 + 2 * tex.width);
        j1 = std::min(j1, j0 + 2 * tex.height);
        for (std::int64_t j = j0; j <= j1; ++j)
            for (std::int64_t i = i0; i <= i1; ++i)
                take(sample_fixed(tex, std::int32_t(i * 256), std::int32_t(j * 256), true, nearest));
    };
    if (smp.filter == Filter::nearest) {
        texels(fdiv(S0 + 128), fdiv(S1 + 128), fdiv(T0 + 128), fdiv(T1 + 128));
    } else if ((S1 - S0 + 1) * (T1 - T0 + 1) <= 65536) {
        for (std::int64_t T = T0; T <= T1; ++T)
            for (std::int64_t S = S0; S <= S1; ++S) take(sample_fixed(tex, std::int32_t(S), std::int32_t(T), true, smp));
    } else {
        texels(fdiv(S0), fdiv(S1) + 1, fdiv(T0), fdiv(T1) + 1);
    }
}

}  // namespace

bool within_interval(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got, double eps,
                     bool lookups, double* delta, int* lo_out, int* hi_out) {
    int lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = want[c];
    *delta = 0.0;
    if (s.kind == Shading::texture || s.kind == Shading::lambert_texture) {
        const double dS = 256.0 * s.tex->width * attr_delta(a, 0, eps) + kUvwSteps;
        const double dT = 256.0 * s.tex->height * attr_delta(a, 1, eps) + kUvwSteps;
        *delta = std::max(dS, dT) / 256.0;
        if (lookups) lookup_interval(*s.tex, s.sampler, a[0], a[1], dS, dT, lo, hi);
    } else if (s.kind == Shading::lambert_flat) {
        for (int c = 0; c < 3; ++c) lo[c] = hi[c] = int(s.base[c]);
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
            lo[c] = sat8r(double(lo[c]) * fmin);
            hi[c] = sat8r(double(hi[c]) * fmax);
        }
    } else if (s.kind == Shading::color) {
        for (int c = 0; c < 3; ++c) {
            const double d = 255.0 * attr_delta(a, 2 + c, eps), x = double(a[2 + c]) * 255.0;
            *delta = std::max(*delta, d);
            lo[c] = std::min(lo[c], int(sat8r(x - d)));
            hi[c] = std::max(hi[c], int(sat8r(x + d)));
        }
    }
    if (lo_out)
        for (int c = 0; c < 3; ++c) lo_out[c] = lo[c], hi_out[c] = hi[c];
    for (int c = 0; c < 3; ++c)
        if (int(got[c]) < lo[c] - 1 || int(got[c]) > hi[c] + 1) return false;
    return true;
}

double eps_needed(const Shading& s, const float* a, const std::uint8_t* want, const std::uint8_t* got) {
    constexpr double kEpsSearchMax = 1.0 / 16.0;
    double d = 0.0;
    if (within_interval(s, a, want, got, 0.0, true, &d)) return 0.0;
    if (!within_interval(s, a, want, got, kEpsSearchMax, true, &d)) return HUGE_VAL;
    double lo = 0.0, hi = kEpsSearchMax;
    for (int i = 0; i < 20; ++i) {
        const double mid = 0.5 * (lo + hi);
        (within_interval(s, a, want, got, mid, true, &d) ? hi : lo) = mid;
    }
    return hi;
}

Report verify_native(const Inputs& in) {
    const Image& A = *in.oracle;
    const Image& B = *in.port;
    assert(A.channels == 4 && B.channels == 4 && A.width == B.width && A.height == B.height);
    const int W = A.width, H = A.height;
    Report r;
    r.width = W, r.height = H;
    r.has_depth = in.oracle_depth && in.port_depth;
    bool texel = false, colour = false;
    if (!in.exact)
        for (const Shading& s : *in.shadings) {
            texel = texel || s.kind == Shading::texture || s.kind == Shading::lambert_texture;
            colour = colour || s.kind == Shading::color;
        }
    r.delta_unit = in.exact ? "" : (texel ? "tx" : (colour ? "u8" : ""));
    if (in.heat) r.heat = Image(W, H, 4);
    r.bbox[0] = W, r.bbox[1] = H;
    auto fail = [&](int x, int y, bool coverage, const std::uint8_t* a, const std::uint8_t* b, const int* lo, const int* hi) {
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
    };
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(W) + std::size_t(x);
            const std::uint8_t* a = &A.data[i * 4];
            const std::uint8_t* b = &B.data[i * 4];
            std::uint8_t* h = in.heat ? &r.heat.data[i * 4] : nullptr;
            if (h) h[3] = 255;
            const bool ca = a[3] != 0, cb = b[3] != 0;
            r.covered += ca;
            if (ca != cb) {
                ++r.coverage_mismatch;
                if (h) h[0] = 255, h[2] = 255;  // magenta: covered in one image only
                fail(x, y, true, a, b, nullptr, nullptr);
                continue;
            }
            if (!ca) continue;  // black: covered in neither
            int pd = 0;
            for (int c = 0; c < 3; ++c) pd = std::max(pd, std::abs(int(a[c]) - int(b[c])));
            r.max_diff_covered = std::max(r.max_diff_covered, pd);
            r.covered_over_1 += pd > 1;
            if (r.has_depth)
                r.depth_max_diff = std::max(r.depth_max_diff, std::fabs(double((*in.oracle_depth)[i]) - double((*in.port_depth)[i])));
            if (h) h[0] = h[1] = h[2] = 64;  // dark grey: within ±1 of the oracle
            if (in.exact) continue;
            const float* at = &in.attrs->values[i * AttributeExport::kChannels];
            // A pixel no part wrote (only reachable with a background alpha ≠ 0): the oracle's value ± 1.
            static const Shading kBackground;
            const std::uint32_t k = in.part ? (*in.part)[i] : 0;
            const Shading& s = k < in.shadings->size() ? (*in.shadings)[k] : kBackground;
            double d = 0.0;
            int lo[3], hi[3];
            // Within ±1 of the oracle's own value: its lookup is one of the interval's (dEQP's fast path).
            const bool ok = pd <= 1 || within_interval(s, at, a, b, kPosEps, true, &d, lo, hi);
            if (pd <= 1) within_interval(s, at, a, b, kPosEps, false, &d);
            r.delta_max = std::max(r.delta_max, d);
            if (!ok) {
                ++r.outside_interval;
                int excess = 0;
                for (int c = 0; c < 3; ++c) excess = std::max({excess, lo[c] - 1 - int(b[c]), int(b[c]) - hi[c] - 1});
                if (h) h[0] = std::uint8_t(std::min(255, 128 + 4 * excess)), h[1] = h[2] = 0;  // red: outside
                fail(x, y, false, a, b, lo, hi);
            } else if (pd > 1 && h) {
                h[0] = 0, h[1] = 160, h[2] = 0;  // green: beyond ±1, inside the interval
            }
            if (pd > 1) {
                r.delta_over_1 = std::max(r.delta_over_1, d);
                r.eps_needed_px = std::max(r.eps_needed_px, eps_needed(s, at, a, b));
            }
        }
    if (r.failing == 0) r.bbox[0] = 0, r.bbox[1] = 0;
    return r;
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
