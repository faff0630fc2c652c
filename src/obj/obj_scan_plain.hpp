// The plain-line fast path of the prescan (obj_scan.cpp), in a header so that it is compiled twice: with
// SSE2 (obj_scan.cpp, every x86-64 CPU) and with AVX2 (obj_scan_avx2.cpp, chosen at run time where the CPU
// has it). Everything here has internal linkage: each translation unit keeps its own copy, compiled for its
// own instruction set, and the linker can never pick the AVX2 copy for the SSE2 caller. The counts do not
// depend on the instruction set: both copies compute the same bit masks.
#pragma once

#include "obj_internal.hpp"

namespace facetex::obj_detail {
namespace {

// Plain-line fast path of the prescan: 64 bytes at a time, bit masks of '\n', separators and the bytes that
// need the general grammar ('\\', '#', a '\r' not followed by '\n'). Only LF- or CRLF-terminated lines
// without any of those are counted here; for them the statement is the line and its tokens are the maximal
// runs of non-separator bytes, so a token start is a non-separator byte after a separator, a terminator or the
// line start. prescan_plain returns the start of the first line it did not count (one holding a special byte,
// or the tail of fewer than 64 bytes), always a statement boundary.
struct Masks64 {
    std::uint64_t nl, ws, cr, spc;  // ws: ' ' or '\t'; spc: '\\' or '#'
};

// The kind of one plain line [line, '\n'] (leading separators skipped) by its keyword: v, vt and vn lines are
// counted here; for f, l and p lines the caller counts the tokens (it needs them only for those).
enum class LineKind { Other, Face, Line, Point };

inline LineKind classify_plain_line(const char* line, Counts& c) {
    ++c.lines;
    const char* q = line;
    while (is_sep(*q)) ++q;  // stops at the '\n' at the latest
    const char k0 = *q;
    // A blank line: its '\n' may be the buffer's last byte, so nothing after it may be read.
    if (k0 == '\n') return LineKind::Other;
    const char k1 = q[1];  // q[0] is not the '\n', so q[1] is in the line or its '\n'
    const bool one = is_sep(k1) || is_term(k1);  // a '\r' here is the first byte of "\r\n"
    switch (k0) {
        case 'v':
            if (one) ++c.v;
            else if ((k1 == 't' || k1 == 'n') && (is_sep(q[2]) || is_term(q[2]))) ++(k1 == 't' ? c.vt : c.vn);
            return LineKind::Other;
        case 'f': return one ? LineKind::Face : LineKind::Other;
        case 'l': return one ? LineKind::Line : LineKind::Other;
        case 'p': return one ? LineKind::Point : LineKind::Other;
        default: return LineKind::Other;
    }
}

// Counts the elements of an f, l or p line with `tokens` tokens (keyword included).
inline void count_corners(LineKind kind, std::int64_t tokens, Counts& c) {
    const std::int64_t n = tokens - 1;  // corners
    if (kind == LineKind::Face && n >= 3) { c.tris += n - 2; ++c.faces; }
    else if (kind == LineKind::Line && n >= 2) { c.segs += n - 1; ++c.lelems; }
    else if (kind == LineKind::Point && n >= 1) { c.points += n; ++c.pelems; }
}

template <Masks64 (*masks64)(const char*), int (*popcount64)(std::uint64_t)>
const char* prescan_plain_t(const char* p, const char* end, Counts& c) {
    const char* line = p;
    std::int64_t tokens = 0;  // token starts of the current line in earlier blocks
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
            // Only f, l and p lines need their tokens counted (the popcount).
            const LineKind kind = classify_plain_line(line, c);
            if (kind != LineKind::Other) count_corners(kind, tokens + popcount64(starts & upto), c);
            starts &= ~upto;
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

// The AVX2 build of prescan_plain_t (obj_scan_avx2.cpp); call only where the CPU has AVX2 and POPCNT.
const char* prescan_plain_avx2(const char* p, const char* end, Counts& c);

}  // namespace facetex::obj_detail
