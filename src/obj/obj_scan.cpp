// Pass 1 of the OBJ reader (SPEC.md 1.1, 1.2): statement boundaries (where chunks may be cut) and the prescan,
// which counts per chunk the physical lines and every element kind with the same grammar as the parser, so
// that pass 2 knows each chunk's global line number and offsets and every array is allocated once.
#include "obj_scan_plain.hpp"

#include <cassert>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace facetex::obj_detail {

// First statement boundary at or after p: the byte after a terminator that is not a continuation.
const char* find_boundary(const char* begin, const char* p, const char* end) {
    while (p < end) {
        if (is_term(*p)) {
            const bool cont = continued(begin, p);
            p = skip_term(p, end);
            if (!cont) return p;
        } else {
            ++p;
        }
    }
    return end;
}

namespace {

// Skips the arguments of a statement: tokens, separators and continuations (counted in lines), up to the
// terminator (not consumed) or a comment token, which is skipped to its terminator (a backslash in a comment is
// not a continuation).
const char* skip_args(const char* p, const char* end, std::int64_t& lines) {
    while (p < end) {
        const unsigned k = cls(p);
        if (k == 1) { ++p; continue; }
        if (k == 2) return p;
        if (k == 3 && p + 1 < end && is_term(p[1])) { p = skip_term(p + 1, end); ++lines; continue; }
        if (k == 4) {
            while (p < end && !is_term(*p)) ++p;
            return p;
        }
        p = skip_token(p, end);
    }
    return p;
}

inline Masks64 masks64(const char* b) {
    Masks64 m{0, 0, 0, 0};
#if defined(__SSE2__)
    for (int k = 0; k < 4; ++k) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + 16 * k));
        const auto nl = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8('\n'))));
        const auto ws = static_cast<std::uint32_t>(_mm_movemask_epi8(
            _mm_or_si128(_mm_cmpeq_epi8(v, _mm_set1_epi8(' ')), _mm_cmpeq_epi8(v, _mm_set1_epi8('\t')))));
        const auto cr = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8('\r'))));
        const auto spc = static_cast<std::uint32_t>(_mm_movemask_epi8(
            _mm_or_si128(_mm_cmpeq_epi8(v, _mm_set1_epi8('\\')), _mm_cmpeq_epi8(v, _mm_set1_epi8('#')))));
        m.nl |= std::uint64_t(nl) << (16 * k);
        m.ws |= std::uint64_t(ws) << (16 * k);
        m.cr |= std::uint64_t(cr) << (16 * k);
        m.spc |= std::uint64_t(spc) << (16 * k);
    }
#else
    for (int k = 0; k < 64; ++k) {
        const char ch = b[k];
        const std::uint64_t bit = std::uint64_t(1) << k;
        if (ch == '\n') m.nl |= bit;
        else if (ch == ' ' || ch == '\t') m.ws |= bit;
        else if (ch == '\r') m.cr |= bit;
        else if (ch == '\\' || ch == '#') m.spc |= bit;
    }
#endif
    return m;
}

inline int popcount64(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ull);
    x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

const char* prescan_plain(const char* p, const char* end, Counts& c, bool avx2) {
    return avx2 ? prescan_plain_avx2(p, end, c) : prescan_plain_t<masks64, popcount64>(p, end, c);
}

}  // namespace

Counts prescan(const char* p, const char* end, ScanIsa isa) {
    static const bool cpu_avx2 = have_avx2();
    assert(isa != ScanIsa::Avx2 || cpu_avx2);
    const bool avx2 = isa == ScanIsa::Avx2 || (isa == ScanIsa::Auto && cpu_avx2);
    Counts c;
    while (p < end) {
        if (end - p >= 64) {
            const char* q = prescan_plain(p, end, c, avx2);
            if (q != p) {
                p = q;
                continue;
            }
        }
        // Leading separators.
        while (p < end) {
            if (is_sep(*p)) ++p;
            else if (at_continuation(p, end)) { p = skip_term(p + 1, end); ++c.lines; }
            else break;
        }
        if (p >= end) break;
        if (is_term(*p)) { p = skip_term(p, end); ++c.lines; continue; }
        if (*p == '#') {
            while (p < end && !is_term(*p)) ++p;
            continue;
        }
        const char* ks = p;
        p = skip_token(p, end);
        const std::size_t klen = static_cast<std::size_t>(p - ks);
        LineKind kind = LineKind::Other;
        if (klen == 1) {
            switch (*ks) {
                case 'v': ++c.v; break;
                case 'f': kind = LineKind::Face; break;
                case 'l': kind = LineKind::Line; break;
                case 'p': kind = LineKind::Point; break;
                default: break;
            }
        } else if (klen == 2 && ks[0] == 'v') {
            if (ks[1] == 't') ++c.vt;
            else if (ks[1] == 'n') ++c.vn;
        }
        if (kind == LineKind::Other) {
            p = skip_args(p, end, c.lines);
            continue;
        }
        // Count tokens up to the end of the statement or a comment.
        std::int64_t tokens = 0;
        while (p < end) {
            const unsigned k = cls(p);
            if (k == 1) { ++p; continue; }
            if (k == 2) break;
            if (k == 3 && p + 1 < end && is_term(p[1])) { p = skip_term(p + 1, end); ++c.lines; continue; }
            if (*p == '#') {
                while (p < end && !is_term(*p)) ++p;
                break;
            }
            ++tokens;
            p = skip_token(p, end);
        }
        count_corners(kind, tokens + 1, c);
    }
    return c;
}

}  // namespace facetex::obj_detail
