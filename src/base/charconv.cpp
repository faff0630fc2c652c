// The portable floating-point text conversions of facetex/charconv.hpp: the same results as libstdc++'s
// std::to_chars / std::from_chars for float and double, from C's correctly rounded snprintf and strtod/strtof
// (glibc, musl). Used where the C++ library lacks those overloads (emscripten's libc++); natively only by the
// test that compares them with the standard ones.
#include "facetex/charconv.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace facetex {
namespace portable {

namespace {

template <class T>
T parse_c(const char* s);
template <>
double parse_c<double>(const char* s) {
    return std::strtod(s, nullptr);
}
template <>
float parse_c<float>(const char* s) {
    return std::strtof(s, nullptr);
}

template <class T>
constexpr int kMaxDigits = std::numeric_limits<T>::max_digits10;  // 17 for double, 9 for float

std::uint64_t pow10u(int n) {
    std::uint64_t p = 1;
    for (int i = 0; i < n; ++i) p *= 10;
    return p;
}

// The decimal D · 10^(E − p + 1) (D of p digits) as C text "d.ddde±E", parsed as T.
template <class T>
T decimal_value(std::uint64_t D, int p, int E) {
    char digits[24];
    std::snprintf(digits, sizeof digits, "%0*llu", p, static_cast<unsigned long long>(D));
    std::string s(1, digits[0]);
    if (p > 1) {
        s += '.';
        s.append(digits + 1);
    }
    s += 'e';
    s += std::to_string(E);
    return parse_c<T>(s.c_str());
}

// The shortest digits of a (finite, > 0): D (n digits, no trailing zero) and the exponent E of its first digit.
template <class T>
void shortest_digits(T a, std::string& ds, int& E) {
    std::uint64_t D = 0;
    int p = 1, used = kMaxDigits<T>;
    for (; p <= kMaxDigits<T>; ++p) {
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.*e", p - 1, static_cast<double>(a));
        // buf = d[.ddd]e±XX
        D = 0;
        const char* q = buf;
        for (; *q && *q != 'e'; ++q)
            if (*q >= '0' && *q <= '9') D = D * 10 + static_cast<std::uint64_t>(*q - '0');
        E = std::atoi(q + 1);
        const T c = decimal_value<T>(D, p, E);
        if (c == a) {
            used = p;
            break;
        }
        // The round-trip interval is asymmetric at a power of two: the nearest p-digit decimal may fall outside
        // on the narrow side while its neighbour on the other side of a is inside.
        std::uint64_t D2 = c < a ? D + 1 : D - 1;
        int E2 = E;
        if (D2 == pow10u(p)) {
            D2 = pow10u(p - 1);
            E2 = E + 1;
        } else if (D2 < pow10u(p - 1)) {
            D2 = pow10u(p) - 1;
            E2 = E - 1;
        }
        if (decimal_value<T>(D2, p, E2) == a) {
            D = D2;
            E = E2;
            used = p;
            break;
        }
    }
    char digits[24];
    std::snprintf(digits, sizeof digits, "%0*llu", used, static_cast<unsigned long long>(D));
    ds = digits;
    while (ds.size() > 1 && ds.back() == '0') ds.pop_back();
}

template <class T>
std::string shortest_text(T v) {
    if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    if (v == 0) return std::signbit(v) ? "-0" : "0";
    const bool neg = v < 0;
    const T a = neg ? -v : v;
    std::string ds;
    int E = 0;
    shortest_digits(a, ds, E);
    const int n = static_cast<int>(ds.size());
    std::string sci(1, ds[0]);
    if (n > 1) sci += "." + ds.substr(1);
    sci += E < 0 ? "e-" : "e+";
    const int ae = E < 0 ? -E : E;
    if (ae < 10) sci += '0';
    sci += std::to_string(ae);
    std::string fixed;
    if (E >= n - 1) {
        // An integer with more digits than the shortest: its exact value, as libstdc++ writes it.
        char buf[400];
        std::snprintf(buf, sizeof buf, "%.0f", static_cast<double>(a));
        fixed = buf;
    } else if (E >= 0) {
        fixed = ds.substr(0, static_cast<std::size_t>(E) + 1) + "." + ds.substr(static_cast<std::size_t>(E) + 1);
    } else {
        fixed = "0." + std::string(static_cast<std::size_t>(-E - 1), '0') + ds;
    }
    std::string s = fixed.size() <= sci.size() ? fixed : sci;
    return neg ? "-" + s : s;
}

template <class T>
std::to_chars_result to_chars_impl(char* first, char* last, T v) {
    const std::string s = shortest_text(v);
    if (s.size() > static_cast<std::size_t>(last - first)) return {last, std::errc::value_too_large};
    std::memcpy(first, s.data(), s.size());
    return {first + s.size(), std::errc()};
}

char lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Does [q, last) start with the lowercase word w, case-insensitively?
bool starts_with_word(const char* q, const char* last, const char* w) {
    for (; *w; ++w, ++q)
        if (q >= last || lower(*q) != *w) return false;
    return true;
}

template <class T>
std::from_chars_result from_chars_impl(const char* first, const char* last, T& value) {
    const char* p = first;
    const bool neg = p < last && *p == '-';
    if (neg) ++p;
    if (p < last && lower(*p) == 'i') {
        const char* q = starts_with_word(p, last, "infinity") ? p + 8 : starts_with_word(p, last, "inf") ? p + 3 : nullptr;
        if (!q) return {first, std::errc::invalid_argument};
        value = neg ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::infinity();
        return {q, std::errc()};
    }
    if (p < last && lower(*p) == 'n') {
        if (!starts_with_word(p, last, "nan")) return {first, std::errc::invalid_argument};
        const char* q = p + 3;
        if (q < last && *q == '(') {
            const char* r = q + 1;
            while (r < last && (is_digit(*r) || (lower(*r) >= 'a' && lower(*r) <= 'z') || *r == '_')) ++r;
            if (r < last && *r == ')') q = r + 1;
        }
        value = neg ? -std::numeric_limits<T>::quiet_NaN() : std::numeric_limits<T>::quiet_NaN();
        return {q, std::errc()};
    }
    const char* q = p;
    int digits = 0;
    bool nonzero = false;
    for (; q < last && is_digit(*q); ++q, ++digits) nonzero = nonzero || *q != '0';
    if (q < last && *q == '.') {
        ++q;
        for (; q < last && is_digit(*q); ++q, ++digits) nonzero = nonzero || *q != '0';
    }
    if (digits == 0) return {first, std::errc::invalid_argument};
    if (q < last && (*q == 'e' || *q == 'E')) {
        const char* r = q + 1;
        if (r < last && (*r == '+' || *r == '-')) ++r;
        if (r < last && is_digit(*r)) {
            while (r < last && is_digit(*r)) ++r;
            q = r;
        }
    }
    const std::string text(first, q);
    const T r = parse_c<T>(text.c_str());
    if (std::isinf(r) || (r == 0 && nonzero)) return {q, std::errc::result_out_of_range};
    value = r;
    return {q, std::errc()};
}

}  // namespace

std::to_chars_result to_chars(char* first, char* last, double v) { return to_chars_impl(first, last, v); }
std::to_chars_result to_chars(char* first, char* last, float v) { return to_chars_impl(first, last, v); }
std::from_chars_result from_chars(const char* first, const char* last, double& v) {
    return from_chars_impl(first, last, v);
}
std::from_chars_result from_chars(const char* first, const char* last, float& v) {
    return from_chars_impl(first, last, v);
}

}  // namespace portable
}  // namespace facetex
