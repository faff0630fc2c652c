// The AVX2 copy of the prescan's plain-line fast path (obj_scan_plain.hpp): the 64-byte masks from two 32-byte
// compares per byte class instead of four 16-byte ones, and POPCNT for the token counts. Only this file's own
// code is compiled for AVX2 (the pragma follows the includes, so no inline function of a header, whose one copy
// the linker may pick for every caller, gets AVX2 instructions); prescan() calls it only where have_avx2().
#include "obj_internal.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

// clang knows neither GCC's push_options nor its target pragma (-Wunknown-pragmas): it gets its own.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,popcnt"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,popcnt")
#endif

#include "obj_scan_plain.hpp"

namespace facetex::obj_detail {
namespace {

inline std::uint64_t eq64(__m256i lo, __m256i hi, char ch) {
    const __m256i c = _mm256_set1_epi8(ch);
    const auto l = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(lo, c)));
    const auto h = static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(hi, c)));
    return std::uint64_t(l) | (std::uint64_t(h) << 32);
}

Masks64 masks64_avx2(const char* b) {
    const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b));
    const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + 32));
    return Masks64{eq64(lo, hi, '\n'), eq64(lo, hi, ' ') | eq64(lo, hi, '\t'), eq64(lo, hi, '\r'),
                   eq64(lo, hi, '\\') | eq64(lo, hi, '#')};
}

int popcount_hw(std::uint64_t x) { return __builtin_popcountll(x); }

}  // namespace

const char* prescan_plain_avx2(const char* p, const char* end, Counts& c) {
    return prescan_plain_t<masks64_avx2, popcount_hw>(p, end, c);
}

}  // namespace facetex::obj_detail

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace facetex::obj_detail {
bool have_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt"); }
}  // namespace facetex::obj_detail

#else

#include "obj_scan_plain.hpp"

namespace facetex::obj_detail {
const char* prescan_plain_avx2(const char*, const char*, Counts&) { return nullptr; }  // never called
bool have_avx2() { return false; }
}  // namespace facetex::obj_detail

#endif
