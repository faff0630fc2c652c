// Internal row kernels shared by pyramid.cpp and blend.cpp (not installed). The math is stated in
// include/facetex/pyramid.hpp; this file only arranges it into separable row passes:
//   pyr_down row: vertical 5-tap sum of five source rows into an accumulator row padded by 3 pixels on each side
//   (the padding filled by reflect101), then the horizontal 5-tap sum at even positions, then the rounding shift.
//   pyr_up row: vertical 1-6-1 (even output row) or 4-4 (odd output row) sum into an accumulator row padded by
//   one pixel on each side, then the horizontal 1-6-1 / 4-4 at each output column, then the rounding shift.
#pragma once

#include "facetex/pyramid.hpp"

#include <cstdint>
#include <type_traits>

// Hot integer row kernels are compiled twice on x86-64 with GCC/Clang (AVX2 and the baseline) and picked at
// load time (ifunc). They are integer-only, so both clones give the same bytes; only the speed differs.
#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__)) && !defined(FACETEX_NO_CLONES)
#define FACETEX_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FACETEX_CLONES
#endif

// Row kernels are force-inlined so that they are compiled with the target of the (cloned) caller.
#if defined(__GNUC__) || defined(__clang__)
#define FACETEX_INLINE inline __attribute__((always_inline))
#else
#define FACETEX_INLINE inline
#endif

namespace facetex::detail {

// Accumulator and rounding bias per element type. The bias is a multiple of 256 that makes every possible
// sum non-negative before the shift: |S| <= 256 * 2^15 = 2^23 for int16 (bias 2^23, total < 2^24 fits int32),
// |S| <= 256 * 2^31 = 2^39 for int32 (bias 2^39 in int64). Unsigned sums are already non-negative.
template <class T>
struct PyrTraits;
template <>
struct PyrTraits<std::uint8_t> {
    using Acc = std::int32_t;
    static constexpr Acc bias = 0;
};
template <>
struct PyrTraits<std::uint16_t> {
    using Acc = std::int32_t;  // 256 * 65535 + 255 < 2^31
    static constexpr Acc bias = 0;
};
template <>
struct PyrTraits<std::int16_t> {
    using Acc = std::int32_t;
    static constexpr Acc bias = Acc(1) << 23;
};
template <>
struct PyrTraits<std::int32_t> {
    using Acc = std::int64_t;
    static constexpr Acc bias = Acc(1) << 39;
};
static_assert(256 * 65535 + 255 < (1ll << 31), "u16 pyr_down sum must fit int32");
static_assert((1ll << 23) + 256 * 32768 + 255 < (1ll << 31), "biased int16 sum must fit int32");

// Vertical 5-tap of five rows (n elements each) into acc.
template <class T, class A>
FACETEX_INLINE void down_vertical(const T* r0, const T* r1, const T* r2, const T* r3, const T* r4, int n, A* acc) {
    for (int i = 0; i < n; ++i)
        acc[i] = static_cast<A>(A(r0[i]) + A(r4[i]) + A(4) * (A(r1[i]) + A(r3[i])) + A(6) * A(r2[i]));
}

// Fills the 3 pad pixels on each side of an accumulator row of `w` pixels (acc points at pixel 0).
template <class A>
FACETEX_INLINE void pad_reflect(A* acc, int w, int cn, int pad) {
    for (int p = 1; p <= pad; ++p) {
        const int l = reflect101(-p, w), r = reflect101(w - 1 + p, w);
        for (int c = 0; c < cn; ++c) {
            acc[-p * cn + c] = acc[l * cn + c];
            acc[(w - 1 + p) * cn + c] = acc[r * cn + c];
        }
    }
}

// Horizontal 5-tap at even positions with the rounding shift: out[dx] for dx in [0, dw).
template <int CN, class T, class A>
FACETEX_INLINE void down_horizontal(const A* acc, int dw, A add, T* out) {
    for (int dx = 0; dx < dw; ++dx) {
        const A* a = acc + 2 * dx * CN;
        for (int c = 0; c < CN; ++c) {
            const A s = a[c - 2 * CN] + a[c + 2 * CN] + A(4) * (a[c - CN] + a[c + CN]) + A(6) * a[c];
            out[dx * CN + c] = static_cast<T>(((s + add) >> 8) - (PyrTraits<T>::bias >> 8));
        }
    }
}

template <class T, class A>
FACETEX_INLINE void down_horizontal_cn(int cn, const A* acc, int dw, A add, T* out) {
    switch (cn) {
        case 1: down_horizontal<1>(acc, dw, add, out); break;
        case 2: down_horizontal<2>(acc, dw, add, out); break;
        case 3: down_horizontal<3>(acc, dw, add, out); break;
        default: down_horizontal<4>(acc, dw, add, out); break;
    }
}

// 8-bit pyr_down row in 16-bit arithmetic, laid out for SIMD: the vertical sum (<= 16 * 255 = 4080) and the
// horizontal sum at every position (<= 16 * 4080 = 65280, + 128 still < 2^16) are unsigned 16-bit, then every
// other pixel is kept. Same bytes as the generic path. vbuf holds (sw + 8) * cn elements, hbuf 2 * dw * cn + 4.
static_assert(16 * 16 * 255 + 128 < 65536, "8-bit pyr_down sums must fit 16 bits");
void down_row_u8(const std::uint8_t* const r[5], int sw, int cn, int dw, int add, std::uint16_t* vbuf,
                 std::uint8_t* hbuf, std::uint8_t* out);

// Vertical part of pyr_up for output row Y of a grid with source height h: even Y = 2y uses source rows
// R(Y-2)/2, y, R(Y+2)/2 with weights 1, 6, 1; odd Y uses R(Y-1)/2, R(Y+1)/2 with weights 4, 4 (R on 2h).
struct UpRows {
    int r0, r1, r2;  // source rows; for odd Y only r0, r1 are used
    bool odd;
};
FACETEX_INLINE UpRows up_rows(int Y, int h) {
    const int n = 2 * h;
    if ((Y & 1) == 0) return {reflect101(Y - 2, n) / 2, Y / 2, reflect101(Y + 2, n) / 2, false};
    return {reflect101(Y - 1, n) / 2, reflect101(Y + 1, n) / 2, 0, true};
}

template <class T, class A>
FACETEX_INLINE void up_vertical(const UpRows& r, const T* s0, const T* s1, const T* s2, int n, A* acc) {
    if (r.odd) {
        for (int i = 0; i < n; ++i) acc[i] = static_cast<A>(A(4) * (A(s0[i]) + A(s1[i])));
    } else {
        for (int i = 0; i < n; ++i) acc[i] = static_cast<A>(A(s0[i]) + A(s2[i]) + A(6) * A(s1[i]));
    }
}

// Pads of the pyr_up accumulator row (w source pixels): acc[-1] = acc[R(-2, 2w)/2], acc[w] = acc[w-1].
template <class A>
FACETEX_INLINE void up_pad(A* acc, int w, int cn) {
    const int l = reflect101(-2, 2 * w) / 2;
    for (int c = 0; c < cn; ++c) {
        acc[-cn + c] = acc[l * cn + c];
        acc[w * cn + c] = acc[(w - 1) * cn + c];
    }
}

// Horizontal part of pyr_up for output columns [0, dw) with dw <= 2w, plus the rounding shift (+32, >> 6).
template <int CN, class T, class A>
FACETEX_INLINE void up_horizontal(const A* acc, int dw, T* out) {
    constexpr A add = A(32) + PyrTraits<T>::bias;
    constexpr A unbias = PyrTraits<T>::bias >> 6;
    const int pairs = dw / 2;
    for (int x = 0; x < pairs; ++x) {
        const A* a = acc + x * CN;
        for (int c = 0; c < CN; ++c) {
            const A e = a[c - CN] + a[c + CN] + A(6) * a[c];
            const A o = A(4) * (a[c] + a[c + CN]);
            out[2 * x * CN + c] = static_cast<T>(((e + add) >> 6) - unbias);
            out[(2 * x + 1) * CN + c] = static_cast<T>(((o + add) >> 6) - unbias);
        }
    }
    if (dw & 1) {
        const A* a = acc + pairs * CN;
        for (int c = 0; c < CN; ++c) {
            const A e = a[c - CN] + a[c + CN] + A(6) * a[c];
            out[2 * pairs * CN + c] = static_cast<T>(((e + add) >> 6) - unbias);
        }
    }
}

template <class T, class A>
FACETEX_INLINE void up_horizontal_cn(int cn, const A* acc, int dw, T* out) {
    switch (cn) {
        case 1: up_horizontal<1>(acc, dw, out); break;
        case 2: up_horizontal<2>(acc, dw, out); break;
        case 3: up_horizontal<3>(acc, dw, out); break;
        default: up_horizontal<4>(acc, dw, out); break;
    }
}

}  // namespace facetex::detail
