// Numbers of the OBJ and MTL readers (SPEC.md 1.2): correctly rounded to float. The common shapes take
// fast_float_impl (obj_internal.hpp); everything else std::from_chars, with the spellings of non-finite
// values exporters write (inf, nan, MSVC's 1.#INF) flagged.
#include "facetex/charconv.hpp"
#include "obj_internal.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace facetex::obj_detail {

bool fast_float(const char* p, const char* end, float& out, const char*& stop) {
    return fast_float_impl(p, end, out, stop);
}

namespace {

inline bool ends_number(const char* p, const char* end) {
    return p == end || cls(p) == 1 || cls(p) == 2 || (*p == '\\' && p + 1 < end && is_term(p[1]));
}

}  // namespace

bool parse_float(Cursor& c, float& out, NumKind& kind, ParseError& err) {
    {
        const char* q = c.p;
        if (q < c.end && *q == '+') ++q;
        const char* stop = nullptr;
        if (fast_float_impl(q, c.end, out, stop) && ends_number(stop, c.end) && (q == c.p || *q != '-')) {
            kind = NumKind::Ok;
            c.p = stop;
            return true;
        }
    }
    {
        // Fast path: a number followed by a separator, terminator, continuation or the end.
        const char* q = c.p;
        if (q < c.end && *q == '+' && q + 1 < c.end && (is_digit(q[1]) || q[1] == '.')) ++q;
        if (q < c.end && *q != '+') {
            float v = 0.0f;
            auto r = facetex::real_from_chars(q, c.end, v);
            if (r.ec == std::errc() && r.ptr != q && (r.ptr == c.end || cls(r.ptr) == 1 || cls(r.ptr) == 2 ||
                                                       (*r.ptr == '\\' && r.ptr + 1 < c.end && is_term(r.ptr[1])))) {
                out = v;
                kind = std::isfinite(v) ? NumKind::Ok : NumKind::NonFinite;
                c.p = r.ptr;
                return true;
            }
        }
    }
    const char* s = c.p;
    const char* te = token_end(c);
    const char* q = s;
    bool neg = false;
    if (q < te && (*q == '+' || *q == '-')) {
        neg = *q == '-';
        if (q + 1 < te && (is_digit(q[1]) || q[1] == '.' || q[1] == 'i' ||
                           q[1] == 'I' || q[1] == 'n' || q[1] == 'N'))
            ++q;
        else
            q = te + 1;  // a lone or doubled sign: malformed
    }
    kind = NumKind::Ok;
    if (q <= te) {
        if (q < te && (*q == 'i' || *q == 'I' || *q == 'n' || *q == 'N')) {
            // inf, infinity, nan, nan(...): from_chars accepts them; they are flagged.
            float v = 0.0f;
            auto r = facetex::real_from_chars(q, te, v);
            if (r.ec == std::errc() && r.ptr == te) {
                out = neg ? -v : v;
                kind = NumKind::NonFinite;
                c.p = te;
                return true;
            }
        } else if (q < te) {
            float v = 0.0f;
            auto r = facetex::real_from_chars(q, te, v);
            if (r.ptr == te && r.ec == std::errc()) {
                out = neg ? -v : v;
                c.p = te;
                return true;
            }
            if (r.ptr == te && r.ec == std::errc::result_out_of_range) {
                // Tell underflow (rounds to a signed zero) from overflow (+-inf) by the exponent's sign.
                double d = 0.0;
                auto rd = facetex::real_from_chars(q, te, d);
                bool under;
                if (rd.ec == std::errc()) {
                    under = std::fabs(d) < 1.0;
                } else {
                    const char* e = q;
                    while (e < te && *e != 'e' && *e != 'E') ++e;
                    under = e + 1 < te && e[1] == '-';
                }
                if (under) {
                    out = neg ? -0.0f : 0.0f;
                } else {
                    out = neg ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
                    kind = NumKind::Overflow;
                }
                c.p = te;
                return true;
            }
        }
    }
    // MSVC's printf spellings of non-finite values: 1.#INF, -1.#IND, 1.#QNAN, 1.#SNAN (digits may follow).
    {
        const char* h = static_cast<const char*>(std::memchr(s, '#', static_cast<std::size_t>(te - s)));
        if (h && h > s + 1 && h[-1] == '.' && is_digit(h[-2])) {
            const std::string_view rest(h + 1, static_cast<std::size_t>(te - h - 1));
            for (const char* w : {"INF", "IND", "QNAN", "SNAN"}) {
                const std::size_t wl = std::strlen(w);
                if (rest.size() >= wl && rest.compare(0, wl, w) == 0 &&
                    std::all_of(rest.begin() + static_cast<std::ptrdiff_t>(wl), rest.end(),
                                [](char ch) { return ch >= '0' && ch <= '9'; })) {
                    const float v = w[0] == 'I' && w[2] == 'F' ? std::numeric_limits<float>::infinity()
                                                               : std::numeric_limits<float>::quiet_NaN();
                    out = neg ? -v : v;
                    kind = NumKind::NonFinite;
                    c.p = te;
                    return true;
                }
            }
        }
    }
    err = ParseError{c.line, col_of(c, s), "malformed number " + quote_token(s, te) + ": expected a decimal number"};
    return false;
}

}  // namespace facetex::obj_detail
