// Pass 1 of the OBJ reader (SPEC.md 1.1, 1.2): statement boundaries (where chunks may be cut) and the prescan,
// which counts per chunk the physical lines and every element kind with the same grammar as the parser, so
// that pass 2 knows each chunk's global line number and offsets and every array is allocated once.
#include "obj_internal.hpp"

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

// Plain-line fast path of the prescan: 64 bytes at a time, bit masks of '\n', separators and the bytes that
// need the general grammar ('\\', '#', a '\r' not followed by '\n'). Only LF- or CRLF-terminated lines
// without any of those are counted here; for them the statement is the line and its tokens are the maximal
// runs of non-separator bytes, so a token start is a non-separator byte after a separator, a terminator or the
// line start. prescan_plain returns the start of the first line it did not count (one holding a special byte,
// or the tail of fewer than 64 bytes), always a statement boundary.
struct Masks64 {
    std::uint64_t nl, ws, cr, spc;  // ws: ' ' or '\t'; spc: '\\' or '#'
};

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

// Counts one plain line [line, '\n'] with `tokens` tokens (keyword included).
inline void count_plain_line(const char* line, std::int64_t tokens, Counts& c) {
    ++c.lines;
    const char* q = line;
    while (is_sep(*q)) ++q;  // stops at the '\n' at the latest
    const char k0 = *q;
    if (k0 != 'v' && k0 != 'f' && k0 != 'l' && k0 != 'p') return;
    const char k1 = q[1];  // q[0] is not the '\n', so q[1] is in the line or its '\n'
    const bool one = is_sep(k1) || is_term(k1);  // a '\r' here is the first byte of "\r\n"
    if (k0 == 'v') {
        if (one) ++c.v;
        else if ((k1 == 't' || k1 == 'n') && (is_sep(q[2]) || is_term(q[2]))) ++(k1 == 't' ? c.vt : c.vn);
        return;
    }
    if (!one) return;
    const std::int64_t n = tokens - 1;  // corners
    if (k0 == 'f' && n >= 3) { c.tris += n - 2; ++c.faces; }
    else if (k0 == 'l' && n >= 2) { c.segs += n - 1; ++c.lelems; }
    else if (k0 == 'p' && n >= 1) { c.points += n; ++c.pelems; }
}

const char* prescan_plain(const char* p, const char* end, Counts& c) {
    const char* line = p;
    std::int64_t tokens = 0;
    std::uint64_t carry = 1;  // the byte before the block was a separator or LF (or p is a line start)
    for (const char* b = p; end - b >= 64; b += 64) {
        const Masks64 m = masks64(b);
        const std::uint64_t crlf = m.cr & (m.nl >> 1);  // a CR in bit 63 is special (its LF is not in view)
        const std::uint64_t spc = m.spc | (m.cr & ~crlf);
        const std::uint64_t white = m.ws | m.nl | crlf;
        std::uint64_t starts = ~white & ((white << 1) | carry);
        carry = white >> 63;
        std::uint64_t nl = m.nl;
        if (spc) nl &= (spc & (0 - spc)) - 1;  // only the lines that end before the first special byte
        while (nl) {
            const int i = __builtin_ctzll(nl);
            const std::uint64_t upto = (std::uint64_t(2) << i) - 1;  // bits 0..i (all of them when i = 63)
            tokens += popcount64(starts & upto);
            starts &= ~upto;
            count_plain_line(line, tokens, c);
            line = b + i + 1;
            tokens = 0;
            nl &= nl - 1;
        }
        if (spc) return line;
        tokens += popcount64(starts);
    }
    return line;
}

}  // namespace

Counts prescan(const char* p, const char* end) {
    Counts c;
    while (p < end) {
        if (end - p >= 64) {
            const char* q = prescan_plain(p, end, c);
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
        int kind = 0;  // 1 f, 2 l, 3 p
        if (klen == 1) {
            switch (*ks) {
                case 'v': ++c.v; break;
                case 'f': kind = 1; break;
                case 'l': kind = 2; break;
                case 'p': kind = 3; break;
                default: break;
            }
        } else if (klen == 2 && ks[0] == 'v') {
            if (ks[1] == 't') ++c.vt;
            else if (ks[1] == 'n') ++c.vn;
        }
        if (kind == 0) {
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
        if (kind == 1 && tokens >= 3) { c.tris += tokens - 2; ++c.faces; }
        if (kind == 2 && tokens >= 2) { c.segs += tokens - 1; ++c.lelems; }
        if (kind == 3 && tokens >= 1) { c.points += tokens; ++c.pelems; }
    }
    return c;
}

}  // namespace facetex::obj_detail
