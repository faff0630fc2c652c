// The sampler's fixed-point core (SPEC.md §5.8), inline for the fragment kernels: wrap modes, the 8-bit
// lerp, the texel fetch and filter, and the texture-coordinate → fixed texel-coordinate rounding. Private to
// the fast path (raster_sampler.cpp exports it as sample_fixed / sample_texture / sample_image; the scalar,
// SSE2 and AVX2 kernels call it per lane). The reference path has its own sampler (raster_ref.cpp ref_sample,
// SPEC.md §5.5 "Implementation paths").
#pragma once

#include "raster_setup.hpp"  // floor_div256

#include <cstddef>
#include <cstdint>

namespace facetex::raster_detail {

// floor(x) as int32 for x clamped to [−2^30, 2^30]; NaN → −2^30 (SPEC.md §5.8).
inline std::int32_t floor_clamped(float x) {
    const float lim = 1073741824.0f;
    if (!(x > -lim)) x = -lim;
    if (x > lim) x = lim;
    std::int32_t i = static_cast<std::int32_t>(x);  // truncation toward zero
    return static_cast<float>(i) > x ? i - 1 : i;
}

// Texel index i wrapped into [0, n) by mode w (SPEC.md §5.8): repeat = i mod n, clamp to the edge texel,
// mirrored repeat = reflection in the period 2n. Contract: n ≥ 1.
inline int wrap_coord(std::int32_t i, int n, Wrap w) {
    if (i >= 0 && i < n) return i;
    switch (w) {
        case Wrap::repeat: {
            int m = i % n;
            return m < 0 ? m + n : m;
        }
        case Wrap::clamp: return i < 0 ? 0 : n - 1;
        default: {
            const int p = 2 * n;
            int m = i % p;
            if (m < 0) m += p;
            return m < n ? m : p - 1 - m;
        }
    }
}

// One lerp step on two 8-bit channels packed in the 16-bit lanes of a word (bits 0–7 and 16–23):
// per lane (a·(256 − w) + b·w + 128) >> 8, exact: each lane stays ≤ 255·256 + 128 < 2^16.
inline std::uint32_t lerp2x8(std::uint32_t a, std::uint32_t b, std::uint32_t w) {
    return ((a * (256u - w) + b * w + 0x00800080u) >> 8) & 0x00ff00ffu;
}

// The texel fetch and filter of SPEC.md §5.8 on fixed-point texel coordinates (8 fractional bits, integer
// part 0 = centre of texel 0). Bilinear: horizontal lerp of each row, rounded to 8 bits, then the vertical
// lerp, rounded (the two-stage rounding of llvmpipe's 8-bit texture path).
inline std::uint32_t sample_fixed_inline(const Texture& tex, std::int32_t S, std::int32_t T, bool flip,
                                         const Sampler& s) {
    const int W = tex.width, H = tex.height;
    const std::uint32_t* tx = tex.texels.data();
    if (s.filter == Filter::nearest) {
        const int i = wrap_coord(floor_div256(std::int64_t(S) + 128), W, s.wrap);
        int j = wrap_coord(floor_div256(std::int64_t(T) + 128), H, s.wrap);
        if (flip) j = H - 1 - j;
        return tx[std::size_t(j) * std::size_t(W) + std::size_t(i)];
    }
    const std::int32_t x0 = floor_div256(S), y0 = floor_div256(T);
    const std::uint32_t fx = std::uint32_t(S - x0 * 256), fy = std::uint32_t(T - y0 * 256);
    const int i0 = wrap_coord(x0, W, s.wrap), i1 = wrap_coord(x0 + 1, W, s.wrap);
    int j0 = wrap_coord(y0, H, s.wrap), j1 = wrap_coord(y0 + 1, H, s.wrap);
    if (flip) {
        j0 = H - 1 - j0;
        j1 = H - 1 - j1;
    }
    const std::uint32_t* r0 = tx + std::size_t(j0) * std::size_t(W);
    const std::uint32_t* r1 = tx + std::size_t(j1) * std::size_t(W);
    const std::uint32_t c00 = r0[i0], c10 = r0[i1], c01 = r1[i0], c11 = r1[i1];
    const std::uint32_t m = 0x00ff00ffu;
    const std::uint32_t rb = lerp2x8(lerp2x8(c00 & m, c10 & m, fx), lerp2x8(c01 & m, c11 & m, fx), fy);
    const std::uint32_t ga = lerp2x8(lerp2x8((c00 >> 8) & m, (c10 >> 8) & m, fx),
                                     lerp2x8((c01 >> 8) & m, (c11 >> 8) & m, fx), fy);
    return rb | (ga << 8);
}

// rne(x) as int32 for x clamped to [−2^30, 2^30]; NaN → −2^30.
inline std::int32_t round_clamped(float x) {
    const float lim = 1073741824.0f;
    if (!(x > -lim)) x = -lim;
    if (x > lim) x = lim;
    return static_cast<std::int32_t>(std::nearbyint(x));  // default rounding mode: to nearest, ties to even
}

// Texel coordinate × 256 of a texture coordinate scaled by size·256: floor for nearest (the texel that
// contains the point, as GL), round-to-nearest-even for bilinear; then − 128 so that 0 is a texel centre.
inline std::int32_t texel_fixed(float scaled, Filter f) {
    return (f == Filter::nearest ? floor_clamped(scaled) : round_clamped(scaled)) - 128;
}

// OBJ texcoords → fixed texel coordinates (v counted from the bottom row; the flip happens in the sampler).
inline std::uint32_t sample_uv(const Texture& tex, float u, float v, const Sampler& s) {
    const std::int32_t S = texel_fixed(u * static_cast<float>(tex.width * 256), s.filter);
    const std::int32_t T = texel_fixed(v * static_cast<float>(tex.height * 256), s.filter);
    return sample_fixed_inline(tex, S, T, true, s);
}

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

}  // namespace facetex::raster_detail
