// Floating-point text conversions: exactly std::to_chars(first, last, v) (no format: the shortest text that
// reads back to v, fixed or scientific, whichever is shorter, fixed on a tie) and std::from_chars(first, last, v)
// (chars_format::general) for float and double — and a portable implementation of both for C++ libraries that
// lack the floating-point overloads (the libc++ of Debian's emscripten 3.1.6: the wasm32 leg of the determinism
// matrix, SPEC.md §0.7). Every number facetex writes (JSON, OBJ, cameras, scene files) or reads goes through
// these, so a target without them gives the same bytes.
//
// FACETEX_PORTABLE_CHARCONV (set for emscripten, or by hand) makes real_to_chars/real_from_chars the portable
// ones; otherwise they are the standard library's. tests/test_base.cpp checks the portable ones against the
// standard ones natively (random and edge values of both types, every input shape of from_chars).
#pragma once

#include <charconv>

namespace facetex {

namespace portable {
// The portable implementations (C's snprintf "%.*e"/"%.0f" and strtod/strtof in the "C" locale, which are
// correctly rounded in glibc and musl):
//  * to_chars: the first precision p = 1, 2, … (17 for double, 9 for float) whose correctly rounded p-digit
//    decimal reads back to v — or, when it does not, its neighbour on the other side of v does (the round-trip
//    interval is asymmetric at powers of two) — trailing zeros removed; then the fixed form (an integer part
//    of more digits than the shortest is written exactly, "%.0f", as libstdc++ does) or the scientific one
//    (d.ddde±XX, at least two exponent digits), the shorter, fixed on a tie; "inf", "nan", "-0" as the standard.
//  * from_chars: the longest prefix of the form [-](digits[.digits]|.digits)[(e|E)[+|-]digits], or
//    [-]inf[inity], or [-]nan[(chars)] (case-insensitive), else invalid_argument with ptr = first.
std::to_chars_result to_chars(char* first, char* last, double v);
std::to_chars_result to_chars(char* first, char* last, float v);
std::from_chars_result from_chars(const char* first, const char* last, double& v);
std::from_chars_result from_chars(const char* first, const char* last, float& v);
}  // namespace portable

// std::to_chars(first, last, v): the shortest round-trip text ([charconv.to.chars] of C++17).
// std::from_chars(first, last, v, std::chars_format::general), with libstdc++'s out-of-range rule: a finite
// input that rounds to infinity, or a non-zero one that rounds to zero, gives result_out_of_range and leaves v
// unchanged. Inline: the OBJ reader calls them for every number.
// FACETEX_STD_FP_CHARCONV: 1 where the C++ library has the floating-point std::to_chars/from_chars (what the
// portable ones are tested against), 0 under emscripten.
#if defined(__EMSCRIPTEN__)
#define FACETEX_STD_FP_CHARCONV 0
#else
#define FACETEX_STD_FP_CHARCONV 1
#endif
#if defined(FACETEX_PORTABLE_CHARCONV) || !FACETEX_STD_FP_CHARCONV
inline std::to_chars_result real_to_chars(char* first, char* last, double v) { return portable::to_chars(first, last, v); }
inline std::to_chars_result real_to_chars(char* first, char* last, float v) { return portable::to_chars(first, last, v); }
inline std::from_chars_result real_from_chars(const char* first, const char* last, double& v) {
    return portable::from_chars(first, last, v);
}
inline std::from_chars_result real_from_chars(const char* first, const char* last, float& v) {
    return portable::from_chars(first, last, v);
}
#else
inline std::to_chars_result real_to_chars(char* first, char* last, double v) { return std::to_chars(first, last, v); }
inline std::to_chars_result real_to_chars(char* first, char* last, float v) { return std::to_chars(first, last, v); }
inline std::from_chars_result real_from_chars(const char* first, const char* last, double& v) {
    return std::from_chars(first, last, v, std::chars_format::general);
}
inline std::from_chars_result real_from_chars(const char* first, const char* last, float& v) {
    return std::from_chars(first, last, v, std::chars_format::general);
}
#endif


}  // namespace facetex
