// Internal: SSSE3 helpers shared by the segment kernels (x86 only). Not installed.
//
// deinterleave3 splits 16 packed RGB pixels (48 bytes) into three 16-byte registers R, G, B with pshufb: byte
// k of channel c comes from source byte 3k + c, i.e. register (3k + c) / 16 at offset (3k + c) % 16; the
// masks below are that formula written out (-1 = zero the byte).
#pragma once

#if defined(__x86_64__) || defined(__i386__)
#define FACETEX_RGB_SIMD 1
#include <immintrin.h>

#include <cstdint>

namespace facetex::detail {

inline bool cpu_has_ssse3() {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("ssse3") != 0;
    }();
    return has;
}

__attribute__((target("ssse3"))) inline void deinterleave3(const std::uint8_t* src, __m128i& r, __m128i& g,
                                                           __m128i& b) {
    const __m128i a0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
    const __m128i a1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 16));
    const __m128i a2 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 32));
    r = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                  _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1))),
                     _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13)));
    g = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                  _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1))),
                     _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14)));
    b = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(a0, _mm_setr_epi8(2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1)),
                                  _mm_shuffle_epi8(a1, _mm_setr_epi8(-1, -1, -1, -1, -1, 1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1))),
                     _mm_shuffle_epi8(a2, _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15)));
}

}  // namespace facetex::detail
#endif
