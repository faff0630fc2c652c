// Wavefront OBJ/MTL reader (facetex/obj.hpp, SPEC.md section 1).
//
// Structure (after fast_obj/rapidobj): the buffer is cut into chunks at statement boundaries (chunk size fixed
// by ObjOptions::chunk_bytes, never by the thread count). Pass 1 (prescan) counts, per chunk, physical lines
// and every element kind, so pass 2 knows each chunk's global line number, the number of positions/texcoords/
// normals defined before it (relative indices resolve exactly) and the final totals (every index is validated
// as it is read), and writes straight into arrays allocated once at their final size. State that crosses
// chunks (usemtl/g/o/s) is recorded as "inherit" and fixed up in chunk order by pass 3. Names are resolved to
// global ids by first appearance in chunk order, which equals first appearance in the file. Hence the result
// is identical for any chunking and thread count; chunk_bytes = 0 (one chunk) is the plain reference path.
//
// The statement grammar shared by all passes (SPEC 1.1):
//   separator  = ' ' | '\t' | '\' followed by a line terminator (continuation)
//   terminator = "\r\n" | "\n" | "\r"
//   a token is a maximal run of other bytes; a token starting with '#' starts a comment to the terminator.
#include "facetex/obj.hpp"

#include "obj_internal.hpp"

#include "facetex/io.hpp"
#include "facetex/parallel.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <functional>
#include <memory>
#include <mutex>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <unordered_map>

namespace facetex {

std::string ObjWarning::to_string() const {
    std::string s = file.empty() ? std::string("<memory>") : file;
    if (line > 0) {
        s += ":" + std::to_string(line);
        if (column > 0) s += ":" + std::to_string(column);
    }
    return s + ": warning: " + message;
}

namespace {

constexpr std::int32_t kInherit = -2;                                  // state set by an earlier chunk
constexpr std::uint32_t kInheritS = std::numeric_limits<std::uint32_t>::max();
constexpr std::int64_t kMaxCount = std::int64_t(kNoIndex) - 1;       // largest representable element count
constexpr int kEarClipMaxCorners = 256;                                // larger concave polygons are fanned

inline bool is_sep(char c) { return c == ' ' || c == '\t'; }
inline bool is_digit(char c) { return static_cast<unsigned>(c - '0') < 10u; }
inline bool is_term(char c) { return c == '\n' || c == '\r'; }

// Counts of one chunk (prescan) or of everything before it (base).
struct Counts {
    std::int64_t lines = 0, v = 0, vt = 0, vn = 0;
    std::int64_t tris = 0, faces = 0, segs = 0, lelems = 0, points = 0, pelems = 0;
    void add(const Counts& o) {
        lines += o.lines; v += o.v; vt += o.vt; vn += o.vn; tris += o.tris; faces += o.faces;
        segs += o.segs; lelems += o.lelems; points += o.points; pelems += o.pelems;
    }
};

// Is the terminator at t (t[0] is '\n' or '\r') preceded by a continuation backslash?
inline bool continued(const char* begin, const char* t) {
    const char* q = t;
    if (*q == '\n' && q > begin && q[-1] == '\r') --q;
    return q > begin && q[-1] == '\\';
}

// Skips one terminator at p (p < end, is_term(*p)); returns the byte after it.
inline const char* skip_term(const char* p, const char* end) {
    if (*p == '\r' && p + 1 < end && p[1] == '\n') return p + 2;
    return p + 1;
}

// Is p at a continuation ('\' then a terminator)?
inline bool at_continuation(const char* p, const char* end) { return *p == '\\' && p + 1 < end && is_term(p[1]); }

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

// ---------------------------------------------------------------------------------------------------
// Pass 1: prescan. Walks statements with the same grammar as the parser and counts.
// ---------------------------------------------------------------------------------------------------
// Byte classes: 0 token byte, 1 separator, 2 terminator, 3 backslash (a continuation when a terminator follows),
// 4 '#' (a comment when it starts a token, else a token byte).
struct ByteClass {
    unsigned char c[256];
    constexpr ByteClass() : c() {
        c[static_cast<unsigned char>(' ')] = 1;
        c[static_cast<unsigned char>('\t')] = 1;
        c[static_cast<unsigned char>('\n')] = 2;
        c[static_cast<unsigned char>('\r')] = 2;
        c[static_cast<unsigned char>('\\')] = 3;
        c[static_cast<unsigned char>('#')] = 4;
    }
};
constexpr ByteClass kClass{};
inline unsigned cls(const char* p) { return kClass.c[static_cast<unsigned char>(*p)]; }

// Skips token bytes; stops at a separator, a terminator, a continuation or end.
inline const char* skip_token(const char* p, const char* end) {
    for (;;) {
        while (p < end && (cls(p) == 0 || cls(p) == 4)) ++p;
        if (p < end && *p == '\\' && !(p + 1 < end && is_term(p[1]))) {
            ++p;  // a backslash inside a token
            continue;
        }
        return p;
    }
}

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

// ---------------------------------------------------------------------------------------------------
// Triangulation (SPEC 1.4). Emits triangles as (prev, ear, next) of the current ring so the writer can undo it.
// ---------------------------------------------------------------------------------------------------
using obj_detail::P2;

inline double cross3(const P2& a, const P2& b, const P2& c) {
    return ((b.x - a.x) * (c.y - b.y)) - ((b.y - a.y) * (c.x - b.x));
}

}  // namespace

namespace obj_detail {

bool triangulate(const glm::vec3* pos, int n, std::vector<int>& out, std::vector<P2>& pts, std::vector<int>& rem) {
    out.clear();
    if (n == 3) {
        out.insert(out.end(), {0, 1, 2});
        return false;
    }
    // Newell normal in double, corners in order.
    double nx = 0.0, ny = 0.0, nz = 0.0;
    for (int i = 0; i < n; ++i) {
        const glm::vec3& a = pos[i];
        const glm::vec3& b = pos[(i + 1) % n];
        const double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
        nx = nx + ((ay - by) * (az + bz));
        ny = ny + ((az - bz) * (ax + bx));
        nz = nz + ((ax - bx) * (ay + by));
    }
    const double anx = std::fabs(nx), any = std::fabs(ny), anz = std::fabs(nz);
    auto fan = [&](const std::vector<int>& r) {
        for (std::size_t i = 1; i + 1 < r.size(); ++i) out.insert(out.end(), {r[0], r[i], r[i + 1]});
    };
    rem.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) rem[static_cast<std::size_t>(i)] = i;
    if (!(anx > 0.0 || any > 0.0 || anz > 0.0)) {  // degenerate (zero area) or NaN: fan
        fan(rem);
        return false;
    }
    int axis = 2;  // the dropped axis: largest |N| component, ties to the lower axis
    double nd = nz;
    if (anx >= any && anx >= anz) { axis = 0; nd = nx; }
    else if (any >= anz) { axis = 1; nd = ny; }
    const double s = nd < 0.0 ? -1.0 : 1.0;  // orientation sign: s * cross > 0 is a left (convex) turn
    pts.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const glm::vec3& a = pos[i];
        P2 q{};
        if (axis == 0) q = P2{a.y, a.z};
        else if (axis == 1) q = P2{a.z, a.x};
        else q = P2{a.x, a.y};
        pts[static_cast<std::size_t>(i)] = q;
    }
    // Convex: no right turn, and the edge directions' x and y signs change at most twice each.
    bool convex = true;
    int xchanges = 0, ychanges = 0, lastx = 0, lasty = 0, firstx = 0, firsty = 0;
    for (int i = 0; i < n && convex; ++i) {
        const P2& a = pts[static_cast<std::size_t>((i + n - 1) % n)];
        const P2& b = pts[static_cast<std::size_t>(i)];
        const P2& c = pts[static_cast<std::size_t>((i + 1) % n)];
        if (s * cross3(a, b, c) < 0.0) convex = false;
        const double dx = c.x - b.x, dy = c.y - b.y;
        const int sx = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0), sy = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
        if (sx != 0) {
            if (lastx != 0 && sx != lastx) ++xchanges;
            if (firstx == 0) firstx = sx;
            lastx = sx;
        }
        if (sy != 0) {
            if (lasty != 0 && sy != lasty) ++ychanges;
            if (firsty == 0) firsty = sy;
            lasty = sy;
        }
    }
    if (convex) {
        if (lastx != 0 && firstx != lastx) ++xchanges;  // cyclic wrap
        if (lasty != 0 && firsty != lasty) ++ychanges;
        if (xchanges <= 2 && ychanges <= 2) {
            fan(rem);
            return false;
        }
    }
    if (n > kEarClipMaxCorners) {
        fan(rem);
        return true;
    }
    // Ear clipping: the first ear at or after position k (cyclically) is clipped; the search resumes there.
    std::size_t k = 0;
    while (rem.size() > 3) {
        const std::size_t m = rem.size();
        bool found = false;
        for (std::size_t step = 0; step < m; ++step) {
            const std::size_t ki = (k + step) % m;
            const int ip = rem[(ki + m - 1) % m], ie = rem[ki], in = rem[(ki + 1) % m];
            const P2 &a = pts[static_cast<std::size_t>(ip)], &b = pts[static_cast<std::size_t>(ie)],
                     &c = pts[static_cast<std::size_t>(in)];
            if (!(s * cross3(a, b, c) > 0.0)) continue;
            bool empty = true;
            for (std::size_t j = 0; j < m && empty; ++j) {
                const int iq = rem[j];
                if (iq == ip || iq == ie || iq == in) continue;
                const P2& q = pts[static_cast<std::size_t>(iq)];
                if ((q.x == a.x && q.y == a.y) || (q.x == b.x && q.y == b.y) || (q.x == c.x && q.y == c.y)) continue;
                if (s * cross3(a, b, q) >= 0.0 && s * cross3(b, c, q) >= 0.0 && s * cross3(c, a, q) >= 0.0)
                    empty = false;
            }
            if (!empty) continue;
            out.insert(out.end(), {ip, ie, in});
            rem.erase(rem.begin() + static_cast<std::ptrdiff_t>(ki));
            k = ki % rem.size();
            found = true;
            break;
        }
        if (!found) {  // no ear (self-intersecting or degenerate ring): fan the rest
            fan(rem);
            return false;
        }
    }
    out.insert(out.end(), {rem[0], rem[1], rem[2]});
    return false;
}

}  // namespace obj_detail

namespace {

using obj_detail::triangulate;

// ---------------------------------------------------------------------------------------------------
// Shared cursor and lexical helpers for OBJ and MTL.
// ---------------------------------------------------------------------------------------------------
struct Cursor {
    const char* p;
    const char* end;
    const char* line_start;
    std::int64_t line;
};

struct ParseError {
    std::int64_t line, column;
    std::string message;
};

inline std::int64_t col_of(const Cursor& c, const char* at) { return static_cast<std::int64_t>(at - c.line_start) + 1; }

// Skips separators (continuations advance the line).
inline void skip_seps(Cursor& c) {
    while (c.p < c.end) {
        const char ch = *c.p;
        if (ch == ' ' || ch == '\t') {
            ++c.p;
        } else if (ch == '\\' && c.p + 1 < c.end && is_term(c.p[1])) {
            c.p = skip_term(c.p + 1, c.end);
            ++c.line;
            c.line_start = c.p;
        } else {
            break;
        }
    }
}

// At the end of the statement's arguments (terminator, EOF or a comment token)? Call after skip_seps.
inline bool at_stmt_end(const Cursor& c) { return c.p >= c.end || is_term(*c.p) || *c.p == '#'; }

// Skips a comment (if any) and one terminator.
inline void end_stmt(Cursor& c) {
    while (c.p < c.end && !is_term(*c.p)) ++c.p;
    if (c.p < c.end) {
        c.p = skip_term(c.p, c.end);
        ++c.line;
        c.line_start = c.p;
    }
}

// Skips the rest of the statement (skip_args rules, keeping line and line_start right) and its terminator.
void skip_rest(Cursor& c) {
    while (c.p < c.end) {
        const unsigned k = cls(c.p);
        if (k == 1) { ++c.p; continue; }
        if (k == 2) break;
        if (k == 3 && c.p + 1 < c.end && is_term(c.p[1])) {
            c.p = skip_term(c.p + 1, c.end);
            ++c.line;
            c.line_start = c.p;
            continue;
        }
        if (k == 4) break;  // end_stmt skips the comment
        c.p = skip_token(c.p, c.end);
    }
    end_stmt(c);
}

inline const char* token_end(const Cursor& c) {
    const char* q = c.p;
    while (q < c.end && !is_sep(*q) && !is_term(*q) && !(*q == '\\' && q + 1 < c.end && is_term(q[1]))) ++q;
    return q;
}

std::string quote_token(const char* a, const char* b) {
    std::string s;
    const std::size_t n = static_cast<std::size_t>(b - a);
    for (std::size_t i = 0; i < n && i < 40; ++i) {
        const unsigned char ch = static_cast<unsigned char>(a[i]);
        if (ch < 0x20 || ch == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", ch);
            s += buf;
        } else {
            s += static_cast<char>(ch);
        }
    }
    if (n > 40) s += "...";
    return "'" + s + "'";
}

inline bool is_control(unsigned char ch) { return (ch < 0x20 && ch != '\t') || ch == 0x7f; }

enum class NumKind { Ok, NonFinite, Overflow };

// Parses one decimal number token at c.p (std::from_chars, correctly rounded to float; a leading '+' is
// accepted; underflow gives a signed zero). On success advances past it. Returns false with err set on a
// malformed token. The common shapes take obj_detail::fast_float first.

}  // namespace

namespace obj_detail {

namespace {

// Exact powers of ten: in float 10^0 .. 10^10, in double 10^0 .. 10^22, as integers 10^0 .. 10^8.
constexpr float kPow10f[11] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
constexpr double kPow10d[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr std::uint64_t kPow10u[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};

// Appends the run of decimal digits at p to m (m = m * 10^n + digits), counting them in nd. Returns the end of
// the run, or nullptr once nd would exceed 19 (m could overflow; the caller falls back). Eight bytes at a time
// (SWAR) where eight bytes are left and the byte order is little-endian.
inline const char* digit_run(const char* p, const char* end, std::uint64_t& m, int& nd) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    while (end - p >= 8) {
        std::uint64_t v;
        std::memcpy(&v, p, 8);
        // A byte is a digit iff its high nibble is 3 and adding 6 keeps it 3. A carry out of a byte >= 0xFA only
        // reaches later bytes, after the first non-digit, which are not used.
        const std::uint64_t bad = ((v & 0xF0F0F0F0F0F0F0F0ull) ^ 0x3030303030303030ull) |
                                  (((v + 0x0606060606060606ull) & 0xF0F0F0F0F0F0F0F0ull) ^ 0x3030303030303030ull);
        const int n = bad ? __builtin_ctzll(bad) >> 3 : 8;
        if (n == 0) return p;
        if (nd + n > 19) return nullptr;
        // Digit values; a borrow out of a non-digit byte only reaches later bytes, which the shift drops. The
        // shift puts the n digits last, behind 8 - n zero digits.
        std::uint64_t d = (v - 0x3030303030303030ull) << (8 * (8 - n));
        d = (d * 10) + (d >> 8);
        d = (((d & 0x000000FF000000FFull) * (100 + (1000000ull << 32))) +
             (((d >> 16) & 0x000000FF000000FFull) * (1 + (10000ull << 32)))) >> 32;
        m = m * kPow10u[n] + (d & 0xFFFFFFFFull);
        nd += n;
        p += n;
        if (n < 8) return p;
    }
#endif
    while (p < end && static_cast<unsigned>(*p - '0') < 10u) {
        if (nd == 19) return nullptr;
        m = m * 10u + static_cast<std::uint64_t>(*p - '0');
        ++nd;
        ++p;
    }
    return p;
}

}  // namespace

[[gnu::always_inline]] inline bool fast_float_impl(const char* p, const char* end, float& out, const char*& stop) {
    bool neg = false;
    if (p < end && *p == '-') {
        neg = true;
        ++p;
    }
    std::uint64_t m = 0;
    int nd = 0, scale = 0;
    p = digit_run(p, end, m, nd);
    if (!p) return false;
    if (p < end && *p == '.') {
        const int before = nd;
        p = digit_run(p + 1, end, m, nd);
        if (!p) return false;
        scale = before - nd;
    }
    if (nd == 0) return false;
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        bool eneg = false;
        if (p < end && (*p == '+' || *p == '-')) {
            eneg = *p == '-';
            ++p;
        }
        int e = 0, ed = 0;
        while (p < end && static_cast<unsigned>(*p - '0') < 10u) {
            if (e < 1000) e = e * 10 + (*p - '0');
            ++ed;
            ++p;
        }
        if (ed == 0) return false;
        scale += eneg ? -e : e;
    }
    float v;
    if (m <= (std::uint64_t(1) << 24) && scale >= -10 && scale <= 10) {
        // Clinger in float: m and 10^|scale| are exact floats, so one IEEE operation rounds correctly.
        v = static_cast<float>(m);
        v = scale < 0 ? v / kPow10f[-scale] : v * kPow10f[scale];
    } else if (m <= (std::uint64_t(1) << 53) && scale >= -22 && scale <= 22) {
        // Clinger in double: d = round_double(x) for the exact value x. Every point halfway between two
        // adjacent floats is a double, and rounding is monotonic, so x and d lie on the same side of each such
        // point unless d is one; then round_float(d) = round_float(x). |x| is in [1e-22, 2^53 * 1e22] or 0,
        // inside the normal float range, so the halfway points are those with the low 29 of the 52 fraction
        // bits equal to 1000...0. Those (rare) cases are left to from_chars.
        double d = static_cast<double>(m);
        d = scale < 0 ? d / kPow10d[-scale] : d * kPow10d[scale];
        std::uint64_t bits;
        std::memcpy(&bits, &d, sizeof bits);
        if ((bits & 0x1FFFFFFFull) == 0x10000000ull) return false;
        v = static_cast<float>(d);
    } else {
        return false;
    }
    out = neg ? -v : v;
    stop = p;
    return true;
}

bool fast_float(const char* p, const char* end, float& out, const char*& stop) {
    return fast_float_impl(p, end, out, stop);
}

}  // namespace obj_detail

namespace {

using obj_detail::fast_float_impl;

inline bool ends_number(const char* p, const char* end) {
    return p == end || cls(p) == 1 || cls(p) == 2 || (*p == '\\' && p + 1 < end && is_term(p[1]));
}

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
            auto r = std::from_chars(q, c.end, v, std::chars_format::general);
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
            auto r = std::from_chars(q, te, v);
            if (r.ec == std::errc() && r.ptr == te) {
                out = neg ? -v : v;
                kind = NumKind::NonFinite;
                c.p = te;
                return true;
            }
        } else if (q < te) {
            float v = 0.0f;
            auto r = std::from_chars(q, te, v, std::chars_format::general);
            if (r.ptr == te && r.ec == std::errc()) {
                out = neg ? -v : v;
                c.p = te;
                return true;
            }
            if (r.ptr == te && r.ec == std::errc::result_out_of_range) {
                // Tell underflow (rounds to a signed zero) from overflow (+-inf) by the exponent's sign.
                double d = 0.0;
                auto rd = std::from_chars(q, te, d, std::chars_format::general);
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

// Splits the rest of the statement into whitespace-separated names (continuations joined); stops at a comment
// token. Control characters are an error.
bool read_names(Cursor& c, std::vector<std::string>& names, ParseError& err) {
    names.clear();
    for (;;) {
        skip_seps(c);
        if (at_stmt_end(c)) return true;
        const char* te = token_end(c);
        for (const char* q = c.p; q < te; ++q)
            if (is_control(static_cast<unsigned char>(*q))) {
                err = ParseError{c.line, col_of(c, q), "unexpected control character " + quote_token(q, q + 1) +
                                                           " (binary data?)"};
                return false;
            }
        names.emplace_back(c.p, te);
        c.p = te;
    }
}

// The rest of the statement as one name: separators between tokens kept as written (a continuation becomes
// one space), leading and trailing separators dropped; stops at a comment token.
bool read_rest(Cursor& c, std::string& out, ParseError& err) {
    out.clear();
    skip_seps(c);
    std::string pending;
    while (c.p < c.end && !is_term(*c.p)) {
        const char ch = *c.p;
        if (ch == ' ' || ch == '\t') {
            pending += ch;
            ++c.p;
            continue;
        }
        if (ch == '\\' && c.p + 1 < c.end && is_term(c.p[1])) {
            c.p = skip_term(c.p + 1, c.end);
            ++c.line;
            c.line_start = c.p;
            pending += ' ';
            continue;
        }
        if (ch == '#' && (out.empty() || !pending.empty())) break;  // a comment token
        if (is_control(static_cast<unsigned char>(ch))) {
            err = ParseError{c.line, col_of(c, c.p), "unexpected control character " + quote_token(c.p, c.p + 1) +
                                                         " (binary data?)"};
            return false;
        }
        out += pending;
        pending.clear();
        out += ch;
        ++c.p;
    }
    return true;
}

// OBJ keywords of the specification that facetex does not use (free-form geometry, display attributes).
bool is_spec_keyword(std::string_view k) {
    static const char* const kw[] = {"vp",   "cstype", "deg",       "bmat",      "step",     "curv",
                                     "curv2", "surf",  "parm",      "trim",      "hole",     "scrv",
                                     "sp",   "end",    "con",       "mg",        "bevel",    "c_interp",
                                     "d_interp", "lod", "usemap",   "maplib",    "shadow_obj", "trace_obj",
                                     "ctech", "stech", "call",      "csh",       "res"};
    for (const char* w : kw)
        if (k == w) return true;
    return false;
}


// ---------------------------------------------------------------------------------------------------
// Pass 2: the chunk parser.
// ---------------------------------------------------------------------------------------------------
struct Sinks {
    glm::vec3* pos;
    glm::vec3* tex;
    glm::vec3* nrm;
    Triangle* tris;
    LineSegment* segs;
    Point* pts;
};

struct PendingPolygon {
    std::int64_t first_tri;  // global index of its first (provisional fan) triangle
    std::uint32_t corners;
};

struct ChunkResult {
    std::vector<PendingPolygon> pending;
    std::size_t off = 0, off_end = 0;  // the chunk's bytes in the text
    const char* begin = nullptr;       // its text while a pass works on it
    const char* end = nullptr;
    Counts base, count, done;
    bool failed = false;
    ParseError error;
    std::vector<ObjWarning> warnings;
    std::uint64_t warning_count = 0;
    // Chunk-local name tables; element state fields hold local ids until pass 3.
    std::vector<std::string> objects, groups, mtls;
    std::vector<std::pair<std::int64_t, std::int64_t>> mtl_pos;  // first usemtl of each name (line, column)
    std::int32_t end_obj = kInherit, end_grp = kInherit, end_mtl = kInherit;
    std::uint32_t end_s = kInheritS;
    std::vector<glm::vec3> colors;  // empty, or one per vertex of this chunk
    std::vector<float> w;           // empty, or one per vertex of this chunk
    std::int64_t colored = 0, weighted = 0;
    std::vector<std::pair<std::string, std::int64_t>> mtllibs;  // (text, line)
    std::int64_t recognized = 0, unknown = 0;
    std::int64_t first_unknown_line = 0;
    std::string first_unknown;
};

class ChunkParser {
public:
    ChunkParser(ChunkResult& r, const Counts& totals, const Sinks& sinks, const ObjOptions& opt)
        : r_(r), totals_(totals), out_(sinks), opt_(opt) {}

    void run() {
        Cursor& c = c_;
        c = Cursor{r_.begin, r_.end, r_.begin, r_.base.lines + 1};
        while (c.p < c.end) {
            skip_seps(c);
            if (c.p >= c.end) break;
            const char ch = *c.p;
            if (is_term(ch) || ch == '#') {
                end_stmt(c);
                continue;
            }
            const char* ks = c.p;
            const char* ke = token_end(c);
            c.p = ke;
            const std::string_view k(ks, static_cast<std::size_t>(ke - ks));
            bool ok = true;
            if (k == "v") ok = vertex();
            else if (k == "vt") ok = texcoord();
            else if (k == "vn") ok = normal();
            else if (k == "f") ok = face(ks);
            else if (k == "l") ok = line(ks);
            else if (k == "p") ok = point(ks);
            else if (k == "o") ok = object();
            else if (k == "g") ok = group();
            else if (k == "s") ok = smoothing();
            else if (k == "usemtl") ok = usemtl();
            else if (k == "mtllib") ok = mtllib();
            else ok = unknown(ks, ke);
            if (!ok) {
                r_.failed = true;
                return;
            }
        }
        if (r_.done.tris != r_.count.tris || r_.done.v != r_.count.v || r_.done.vt != r_.count.vt ||
            r_.done.vn != r_.count.vn || r_.done.segs != r_.count.segs || r_.done.points != r_.count.points ||
            c.line != r_.base.lines + r_.count.lines + 1) {
            fail(c.line, 0, "internal error: prescan and parse disagree (please report this file)");
            r_.failed = true;
        }
    }

private:
    bool fail(std::int64_t line, std::int64_t col, std::string msg) {
        r_.error = ParseError{line, col, std::move(msg)};
        return false;
    }
    bool fail(const ParseError& e) {
        r_.error = e;
        return false;
    }
    void warn(std::int64_t line, std::int64_t col, std::string msg) {
        ++r_.warning_count;
        if (r_.warnings.size() < opt_.max_warnings) r_.warnings.push_back(ObjWarning{"", line, col, std::move(msg)});
    }
    // Something real exporters emit but the specification does not allow: a warning, or an Error in strict.
    // `consequence` is appended to the warning ("skipped"); strict mode appends "(strict mode)" instead.
    bool tolerate(std::int64_t line, std::int64_t col, std::string msg, const char* consequence = "") {
        if (opt_.strict) return fail(line, col, std::move(msg) + " (strict mode)");
        warn(line, col, std::move(msg) + consequence);
        return true;
    }
    // After the arguments: only separators and a comment may follow.
    bool finish(const char* what) {
        skip_seps(c_);
        if (!at_stmt_end(c_))
            return fail(c_.line, col_of(c_, c_.p),
                        "unexpected " + quote_token(c_.p, token_end(c_)) + " after " + what + ": expected end of line");
        end_stmt(c_);
        return true;
    }
    void skip_statement() { skip_rest(c_); }

    // The common case of numbers(): separators and numbers that fast_float answers, up to a terminator on the
    // same line. Returns the count with c_.p at the terminator, or -1 (nothing changed) for anything else
    // (continuations, comments, '+', inf/nan, more than `max` numbers, ...), which numbers() then reads.
    int fast_numbers(float* vals, int max) {
        const char* q = c_.p;
        const char* e = c_.end;
        int n = 0;
        for (;;) {
            while (q < e && is_sep(*q)) ++q;
            if (q >= e) return -1;
            if (is_term(*q)) break;
            if (n == max) return -1;
            const char* stop = nullptr;
            if (!fast_float_impl(q, e, vals[n], stop) || stop >= e || !(is_sep(*stop) || is_term(*stop))) return -1;
            ++n;
            q = stop;
        }
        c_.p = q;
        return n;
    }

    // Numbers after a keyword: at most `max` of them into vals; returns the count or -1 on error.
    int numbers(float* vals, int max, const char* kw) {
        if (const int fast = fast_numbers(vals, max); fast >= 0) return fast;
        int n = 0;
        for (;;) {
            skip_seps(c_);
            if (at_stmt_end(c_)) return n;
            if (n == max) {
                fail(c_.line, col_of(c_, c_.p),
                     "too many numbers after '" + std::string(kw) + "': expected at most " + std::to_string(max));
                return -1;
            }
            const char* s = c_.p;
            const std::int64_t line = c_.line, col = col_of(c_, s);
            NumKind kind;
            if (!parse_float(c_, vals[n], kind, r_.error)) return -1;  // r_.error is the chunk's error slot
            if (kind != NumKind::Ok) {
                const std::string t = quote_token(s, c_.p);
                if (!tolerate(line, col, kind == NumKind::Overflow ? "number " + t + " overflows float (read as infinity)"
                                                                   : "non-finite number " + t)) return -1;
            }
            ++n;
        }
    }

    bool vertex() {
        float v[7];
        const std::int64_t line = c_.line;
        const int n = numbers(v, 7, "v");
        if (n < 0) return false;
        if (n != 3 && n != 4 && n != 6 && n != 7)
            return fail(line, col_of(c_, c_.p), "expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z w r g b) numbers after 'v', found " + std::to_string(n));
        const std::int64_t i = r_.done.v++;
        out_.pos[r_.base.v + i] = glm::vec3(v[0], v[1], v[2]);
        const bool has_w = n == 4 || n == 7;
        const bool has_c = n >= 6;
        if (has_w) {
            if (r_.w.empty()) r_.w.assign(static_cast<std::size_t>(r_.count.v), 1.0f);
            r_.w[static_cast<std::size_t>(i)] = v[3];
            ++r_.weighted;
        }
        if (has_c) {
            if (r_.colors.empty()) r_.colors.assign(static_cast<std::size_t>(r_.count.v), glm::vec3(1.0f));
            const int o = has_w ? 4 : 3;
            r_.colors[static_cast<std::size_t>(i)] = glm::vec3(v[o], v[o + 1], v[o + 2]);
            ++r_.colored;
        }
        ++r_.recognized;
        end_stmt(c_);
        return true;
    }
    bool texcoord() {
        float v[3] = {0.0f, 0.0f, 0.0f};
        const std::int64_t line = c_.line;
        const int n = numbers(v, 3, "vt");
        if (n < 0) return false;
        if (n < 1) return fail(line, col_of(c_, c_.p), "expected 1 to 3 numbers (u [v [w]]) after 'vt', found 0");
        out_.tex[r_.base.vt + r_.done.vt++] = glm::vec3(v[0], n > 1 ? v[1] : 0.0f, n > 2 ? v[2] : 0.0f);
        ++r_.recognized;
        end_stmt(c_);
        return true;
    }
    bool normal() {
        float v[3];
        const std::int64_t line = c_.line;
        const int n = numbers(v, 3, "vn");
        if (n < 0) return false;
        if (n != 3) return fail(line, col_of(c_, c_.p), "expected 3 numbers (x y z) after 'vn', found " + std::to_string(n));
        out_.nrm[r_.base.vn + r_.done.vn++] = glm::vec3(v[0], v[1], v[2]);
        ++r_.recognized;
        end_stmt(c_);
        return true;
    }

    // kind: 0 position, 1 texcoord, 2 normal.
    // One index at c.p. Fast path: a positive index of at most 11 digits within the file's count.
    bool index(int kind, Index& out) {
        std::uint64_t val = 0;
        int n = 0;
        const char* q = obj_detail::digit_run(c_.p, c_.end, val, n);
        const std::int64_t total = kind == 0 ? totals_.v : kind == 1 ? totals_.vt : totals_.vn;
        if (q && n > 0 && n < 12 && val != 0 && val <= std::uint64_t(total)) {
            out = static_cast<Index>(val - 1);
            c_.p = q;
            return true;
        }
        return index_general(kind, out);
    }

    [[gnu::noinline]] bool index_general(int kind, Index& out) {
        static const char* const names[] = {"position", "texcoord", "normal"};
        static const char* const plural[] = {"positions", "texcoords", "normals"};
        const std::int64_t so_far = kind == 0 ? r_.base.v + r_.done.v : kind == 1 ? r_.base.vt + r_.done.vt : r_.base.vn + r_.done.vn;
        const std::int64_t total = kind == 0 ? totals_.v : kind == 1 ? totals_.vt : totals_.vn;
        const char* s = c_.p;
        const char* q = s;
        bool neg = false;
        if (q < c_.end && (*q == '-' || *q == '+')) {
            neg = *q == '-';
            ++q;
        }
        std::uint64_t val = 0;
        const char* ds = q;
        while (q < c_.end && *q >= '0' && *q <= '9') {
            if (val < (std::uint64_t(1) << 40)) val = val * 10 + static_cast<std::uint64_t>(*q - '0');
            ++q;
        }
        if (q == ds) {
            const char* te = q;
            while (te < c_.end && !is_sep(*te) && !is_term(*te) && *te != '/') ++te;
            return fail(c_.line, col_of(c_, s), "malformed " + std::string(names[kind]) + " index " +
                                                   quote_token(s, te == s ? s + 1 : te) + ": expected an integer");
        }
        auto text = [&] { return std::string(s, static_cast<std::size_t>(q - s)); };
        if (val == 0)
            return fail(c_.line, col_of(c_, s), std::string(names[kind]) + " index " + text() +
                                                   " is invalid: OBJ indices start at 1 (negative ones count back)");
        std::int64_t res;
        if (neg) {
            res = val > std::uint64_t(so_far) ? -1 : so_far - static_cast<std::int64_t>(val);
            if (res < 0)
                return fail(c_.line, col_of(c_, s), "relative " + std::string(names[kind]) + " index " + text() +
                                                       " refers before the first " + names[kind] + " (" +
                                                       std::to_string(so_far) + " defined so far)");
        } else {
            if (val > std::uint64_t(total))
                return fail(c_.line, col_of(c_, s), std::string(names[kind]) + " index " + text() +
                                                       " is out of range: the file defines " + std::to_string(total) +
                                                       " " + plural[kind]);
            res = static_cast<std::int64_t>(val) - 1;
        }
        out = static_cast<Index>(res);
        c_.p = q;
        return true;
    }

    // At a separator, terminator, continuation or the end (where a corner must stop)?
    bool at_corner_end() const {
        return c_.p >= c_.end || is_sep(*c_.p) || is_term(*c_.p) || at_continuation(c_.p, c_.end);
    }
    struct Corner {
        Index p, t, n;
    };
    // A positive index of at most 11 digits within the file's count at q (the fast path of index()).
    bool fast_index(const char*& q, std::int64_t total, Index& out) const {
        std::uint64_t val = 0;
        int n = 0;
        const char* r = obj_detail::digit_run(q, c_.end, val, n);
        if (!r || n == 0 || n >= 12 || val == 0 || val > std::uint64_t(total)) return false;
        out = static_cast<Index>(val - 1);
        q = r;
        return true;
    }

    // The common case of corners() for 'f': corners of one form (v, v/vt, v//vn or v/vt/vn) with positive
    // in-range indices, separators, a terminator on the same line. Fills corners_ and leaves c_.p at the
    // terminator; false (c_ unchanged) for anything else, which the general loop then reads, warnings included.
    bool fast_corners() {
        corners_.clear();
        const char* q = c_.p;
        const char* e = c_.end;
        int first_form = -1;
        for (;;) {
            while (q < e && is_sep(*q)) ++q;
            if (q >= e) return false;
            if (is_term(*q)) break;
            Corner k{0, kNoIndex, kNoIndex};
            int form = 0;
            if (!fast_index(q, totals_.v, k.p)) return false;
            if (q < e && *q == '/') {
                ++q;
                if (q < e && *q != '/') {
                    if (!fast_index(q, totals_.vt, k.t)) return false;
                    form |= 1;
                }
                if (q < e && *q == '/') {
                    ++q;
                    if (!fast_index(q, totals_.vn, k.n)) return false;
                    form |= 2;
                }
            }
            if (q >= e || !(is_sep(*q) || is_term(*q))) return false;
            if (first_form < 0) first_form = form;
            else if (form != first_form) return false;
            corners_.push_back(k);
        }
        c_.p = q;
        return true;
    }

    // The corners of an f/l/p statement into corners_. Forms: bit 1 = has vt, bit 2 = has vn; allow_t/allow_n
    // say which fields the keyword takes.
    bool corners(const char* kw, bool allow_t, bool allow_n) {
        if (allow_t && allow_n && fast_corners()) return true;
        corners_.clear();
        int first_form = -1;
        bool mixed_warned = false;
        for (;;) {
            skip_seps(c_);
            if (at_stmt_end(c_)) return true;
            const char* cs = c_.p;
            Corner k{0, kNoIndex, kNoIndex};
            if (!index(0, k.p)) return false;
            int form = 0;
            if (c_.p < c_.end && *c_.p == '/' && (allow_t || allow_n)) {
                ++c_.p;
                const bool tdigit = c_.p < c_.end && (is_digit(*c_.p) || *c_.p == '-' || *c_.p == '+');
                if (tdigit) {
                    if (!allow_t) return fail(c_.line, col_of(c_, c_.p), std::string("'") + kw + "' takes no texcoord index");
                    if (!index(1, k.t)) return false;
                    form |= 1;
                }
                if (c_.p < c_.end && *c_.p == '/') {
                    ++c_.p;
                    const bool ndigit = c_.p < c_.end && (is_digit(*c_.p) || *c_.p == '-' || *c_.p == '+');
                    if (ndigit) {
                        if (!allow_n) {
                            Index dummy;
                            if (!index(2, dummy)) return false;
                            if (!tolerate(c_.line, col_of(c_, cs), std::string("normal index in '") + kw + "' ignored")) return false;
                        } else {
                            if (!index(2, k.n)) return false;
                            form |= 2;
                        }
                    } else if (at_corner_end() && !tolerate(c_.line, col_of(c_, c_.p), "empty normal index after '/'")) {
                        return false;
                    }
                } else if (!tdigit && at_corner_end()) {
                    if (!tolerate(c_.line, col_of(c_, c_.p), "empty texcoord index after '/'")) return false;
                }
            }
            if (c_.p < c_.end && !is_sep(*c_.p) && !is_term(*c_.p) && !at_continuation(c_.p, c_.end))
                return fail(c_.line, col_of(c_, c_.p), "unexpected " + quote_token(c_.p, c_.p + 1) + " in '" + kw +
                                                          "' corner " + quote_token(cs, token_end(c_)) +
                                                          ": expected v, v/vt, v//vn or v/vt/vn");
            if (first_form < 0) {
                first_form = form;
            } else if (form != first_form && !mixed_warned) {
                mixed_warned = true;
                if (!tolerate(c_.line, col_of(c_, cs), std::string("'") + kw + "' mixes index forms (v, v/vt, v//vn, v/vt/vn)"))
                    return false;
            }
            corners_.push_back(k);
        }
    }

    void stamp(std::int32_t& m, std::int32_t& g, std::int32_t& o) const {
        m = mtl_;
        g = grp_;
        o = obj_;
    }

    bool face(const char* ks) {
        const std::int64_t line = c_.line, col = col_of(c_, ks);
        if (!corners("f", true, true)) return false;
        ++r_.recognized;
        const std::size_t n = corners_.size();
        if (n < 3) {
            if (!tolerate(line, col, "face with " + std::to_string(n) + " corner" + (n == 1 ? "" : "s") +
                                         " (at least 3 needed)", " skipped"))
                return false;
            end_stmt(c_);
            return true;
        }
        if (r_.done.tris + std::int64_t(n - 2) > r_.count.tris)
            return fail(line, col, "internal error: prescan and parse disagree (please report this file)");
        const std::uint32_t poly = static_cast<std::uint32_t>(r_.base.faces + r_.done.faces++);
        Triangle* t = out_.tris + r_.base.tris + r_.done.tris;
        auto put = [&](int a, int b, int cc) {
            const Corner* k[3] = {&corners_[static_cast<std::size_t>(a)], &corners_[static_cast<std::size_t>(b)],
                                  &corners_[static_cast<std::size_t>(cc)]};
            for (int j = 0; j < 3; ++j) {
                t->p[j] = k[j]->p;
                t->t[j] = k[j]->t;
                t->n[j] = k[j]->n;
            }
            stamp(t->material, t->group, t->object);
            t->polygon = poly;
            t->smoothing = s_;
            ++t;
        };
        if (n > std::size_t(kEarClipMaxCorners))
            warn(line, col, "polygon with " + std::to_string(n) + " corners (over " + std::to_string(kEarClipMaxCorners) +
                                "): if concave it is fan-triangulated, not ear-clipped");
        // A fan for now; polygons with more than 3 corners are triangulated in pass 3, when every position
        // (including those of later chunks and forward references) is known.
        if (n > 3) r_.pending.push_back(PendingPolygon{r_.base.tris + r_.done.tris, static_cast<std::uint32_t>(n)});
        for (std::size_t i = 1; i + 1 < n; ++i) put(0, static_cast<int>(i), static_cast<int>(i + 1));
        r_.done.tris += std::int64_t(n - 2);
        end_stmt(c_);
        return true;
    }

    bool line(const char* ks) {
        const std::int64_t lno = c_.line, col = col_of(c_, ks);
        if (!corners("l", true, false)) return false;
        ++r_.recognized;
        const std::size_t n = corners_.size();
        if (n < 2) {
            if (!tolerate(lno, col, "line with " + std::to_string(n) + " vertices (at least 2 needed)", " skipped")) return false;
            end_stmt(c_);
            return true;
        }
        if (r_.done.segs + std::int64_t(n - 1) > r_.count.segs)
            return fail(lno, col, "internal error: prescan and parse disagree (please report this file)");
        const std::uint32_t el = static_cast<std::uint32_t>(r_.base.lelems + r_.done.lelems++);
        LineSegment* s = out_.segs + r_.base.segs + r_.done.segs;
        for (std::size_t i = 0; i + 1 < n; ++i, ++s) {
            s->p[0] = corners_[i].p;
            s->p[1] = corners_[i + 1].p;
            s->t[0] = corners_[i].t;
            s->t[1] = corners_[i + 1].t;
            s->element = el;
            stamp(s->material, s->group, s->object);
        }
        r_.done.segs += std::int64_t(n - 1);
        end_stmt(c_);
        return true;
    }
    bool point(const char* ks) {
        const std::int64_t lno = c_.line, col = col_of(c_, ks);
        if (!corners("p", false, false)) return false;
        ++r_.recognized;
        const std::size_t n = corners_.size();
        if (n < 1) {
            if (!tolerate(lno, col, "point statement without vertices", " skipped")) return false;
            end_stmt(c_);
            return true;
        }
        if (r_.done.points + std::int64_t(n) > r_.count.points)
            return fail(lno, col, "internal error: prescan and parse disagree (please report this file)");
        const std::uint32_t el = static_cast<std::uint32_t>(r_.base.pelems + r_.done.pelems++);
        Point* q = out_.pts + r_.base.points + r_.done.points;
        for (std::size_t i = 0; i < n; ++i, ++q) {
            q->p = corners_[i].p;
            q->element = el;
            stamp(q->material, q->group, q->object);
        }
        r_.done.points += std::int64_t(n);
        end_stmt(c_);
        return true;
    }

    static std::int32_t intern(std::vector<std::string>& names, std::unordered_map<std::string, std::int32_t>& ids,
                               const std::string& s, bool* added = nullptr) {
        auto it = ids.find(s);
        if (it != ids.end()) {
            if (added) *added = false;
            return it->second;
        }
        const auto id = static_cast<std::int32_t>(names.size());
        names.push_back(s);
        ids.emplace(s, id);
        if (added) *added = true;
        return id;
    }

    bool object() {
        skip_seps(c_);
        const std::int64_t line = c_.line, col = col_of(c_, c_.p);
        ParseError e;
        if (!read_rest(c_, name_, e)) return fail(e);
        ++r_.recognized;
        if (name_.empty()) {
            if (!tolerate(line, col, "'o' without a name", ": elements get no object")) return false;
            obj_ = -1;
        } else {
            obj_ = intern(r_.objects, obj_ids_, name_);
        }
        r_.end_obj = obj_;
        end_stmt(c_);
        return true;
    }
    bool group() {
        ParseError e;
        if (!read_names(c_, names_, e)) return fail(e);
        ++r_.recognized;
        if (names_.empty()) {
            grp_ = -1;
        } else {
            name_.clear();
            for (std::size_t i = 0; i < names_.size(); ++i) {
                if (i) name_ += ' ';
                name_ += names_[i];
            }
            grp_ = intern(r_.groups, grp_ids_, name_);
        }
        r_.end_grp = grp_;
        end_stmt(c_);
        return true;
    }
    bool smoothing() {
        skip_seps(c_);
        const std::int64_t line = c_.line, col = col_of(c_, c_.p);
        ParseError e;
        if (!read_names(c_, names_, e)) return fail(e);
        ++r_.recognized;
        std::uint32_t v = 0;
        bool ok = names_.size() == 1;
        if (ok) {
            const std::string& t = names_[0];
            if (t == "off") {
                v = 0;
            } else {
                std::uint64_t x = 0;
                auto res = std::from_chars(t.data(), t.data() + t.size(), x);
                ok = res.ec == std::errc() && res.ptr == t.data() + t.size() && x < kInheritS;
                v = static_cast<std::uint32_t>(x);
                if (!ok && t == "on") {
                    if (!tolerate(line, col, "'s on' read as smoothing group 1")) return false;
                    ok = true;
                    v = 1;
                }
            }
        }
        if (!ok) {
            if (!tolerate(line, col, "'s' expects 'off' or a group number below 4294967295", "; statement ignored"))
                return false;
        } else {
            s_ = v;
            r_.end_s = v;
        }
        end_stmt(c_);
        return true;
    }
    bool usemtl() {
        skip_seps(c_);
        const std::int64_t line = c_.line, col = col_of(c_, c_.p);
        ParseError e;
        if (!read_rest(c_, name_, e)) return fail(e);
        ++r_.recognized;
        if (name_.empty() && opt_.strict) return fail(line, col, "'usemtl' without a material name (strict mode)");
        bool added = false;
        mtl_ = intern(r_.mtls, mtl_ids_, name_, &added);
        if (added) r_.mtl_pos.emplace_back(line, col);
        r_.end_mtl = mtl_;
        end_stmt(c_);
        return true;
    }
    bool mtllib() {
        skip_seps(c_);
        const std::int64_t line = c_.line, col = col_of(c_, c_.p);
        ParseError e;
        if (!read_rest(c_, name_, e)) return fail(e);
        ++r_.recognized;
        if (name_.empty()) {
            if (!tolerate(line, col, "'mtllib' without a file name", " ignored")) return false;
        } else {
            r_.mtllibs.emplace_back(name_, line);
        }
        end_stmt(c_);
        return true;
    }
    bool unknown(const char* ks, const char* ke) {
        const std::int64_t line = c_.line, col = col_of(c_, ks);
        for (const char* q = ks; q < ke; ++q)
            if (is_control(static_cast<unsigned char>(*q)))
                return fail(line, col_of(c_, q), "unexpected control character " + quote_token(q, q + 1) +
                                                    " (binary data? OBJ is a text format)");
        const std::string_view k(ks, static_cast<std::size_t>(ke - ks));
        if (is_spec_keyword(k)) {
            ++r_.recognized;
            warn(line, col, "unsupported OBJ statement " + quote_token(ks, ke) + " skipped");
        } else {
            ++r_.unknown;
            if (r_.first_unknown_line == 0) {
                r_.first_unknown_line = line;
                r_.first_unknown = quote_token(ks, ke);
            }
            if (!tolerate(line, col, "unknown statement " + quote_token(ks, ke), " skipped")) return false;
        }
        skip_statement();
        return true;
    }

    ChunkResult& r_;
    const Counts& totals_;
    Sinks out_;
    const ObjOptions& opt_;
    Cursor c_{};
    std::int32_t mtl_ = kInherit, grp_ = kInherit, obj_ = kInherit;
    std::uint32_t s_ = kInheritS;
    std::vector<Corner> corners_;
    std::vector<std::string> names_;
    std::string name_;
    std::unordered_map<std::string, std::int32_t> obj_ids_, grp_ids_, mtl_ids_;
};

// ---------------------------------------------------------------------------------------------------
// MTL
// ---------------------------------------------------------------------------------------------------
bool is_map_keyword(std::string_view k) {
    return k.rfind("map_", 0) == 0 || k == "bump" || k == "disp" || k == "decal" || k == "refl" || k == "norm";
}

bool is_mtl_extension(std::string_view k) {
    static const char* const kw[] = {"Pr", "Pm", "Ps", "Pc", "Pcr", "aniso", "anisor", "sharpness", "Km", "Tt"};
    for (const char* w : kw)
        if (k == w) return true;
    return false;
}

// Statement-level result: true = ok, false = error in e (caller decides warn/fail by mode).
bool mtl_numbers(Cursor& c, float* vals, int min, int max, const char* kw, int& n, ParseError& e, bool strict,
                 std::vector<ObjWarning>* warnings, const std::string& name) {
    n = 0;
    for (;;) {
        skip_seps(c);
        if (at_stmt_end(c)) break;
        if (n == max) {
            e = ParseError{c.line, col_of(c, c.p), "too many numbers after '" + std::string(kw) + "': expected at most " +
                                                      std::to_string(max)};
            return false;
        }
        const char* s = c.p;
        NumKind kind;
        if (!parse_float(c, vals[n], kind, e)) return false;
        if (kind != NumKind::Ok) {
            if (strict) {
                e = ParseError{c.line, col_of(c, s), "non-finite number " + quote_token(s, c.p) + " (strict mode)"};
                return false;
            }
            if (warnings) warnings->push_back(ObjWarning{name, c.line, col_of(c, s), "non-finite number " + quote_token(s, c.p)});
        }
        ++n;
    }
    if (n < min) {
        e = ParseError{c.line, col_of(c, c.p), "expected " + std::to_string(min) + (min == max ? "" : " to " + std::to_string(max)) +
                                                  " numbers after '" + kw + "', found " + std::to_string(n)};
        return false;
    }
    return true;
}


}  // namespace

Result<std::vector<Material>> parse_mtl(std::string_view text, const std::string& name, bool strict,
                                        std::vector<ObjWarning>* warnings) {
    std::vector<Material> mats;
    const char* b = text.data();
    const char* e = b + text.size();
    if (text.size() >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;
    if (e - b >= 2 && ((b[0] == '\xFF' && b[1] == '\xFE') || (b[0] == '\xFE' && b[1] == '\xFF')))
        return Error(name, 1, 1, "UTF-16 encoded file: MTL must be UTF-8 or ASCII (convert with iconv -f UTF-16 -t UTF-8)");
    Cursor c{b, e, b, 1};
    std::string rest;
    auto warn = [&](std::int64_t l, std::int64_t col, std::string m) {
        if (warnings) warnings->push_back(ObjWarning{name, l, col, std::move(m)});
    };
    while (c.p < c.end) {
        skip_seps(c);
        if (c.p >= c.end) break;
        if (is_term(*c.p) || *c.p == '#') {
            end_stmt(c);
            continue;
        }
        const char* ks = c.p;
        const char* ke = token_end(c);
        c.p = ke;
        const std::string k(ks, ke);
        const std::int64_t line = c.line, col = col_of(c, ks);
        ParseError pe;
        bool ok = true;
        for (const char* q = ks; q < ke && ok; ++q)
            if (is_control(static_cast<unsigned char>(*q))) {
                pe = ParseError{line, col_of(c, q), "unexpected control character " + quote_token(q, q + 1) + " (binary data?)"};
                ok = false;
            }
        if (ok && k == "newmtl") {
            ok = read_rest(c, rest, pe);
            if (ok) {
                mats.emplace_back();
                mats.back().name = rest;
            }
        } else if (ok && mats.empty()) {
            if (strict) return Error(name, line, col, "'" + k + "' before the first 'newmtl' (strict mode)");
            warn(line, col, "'" + k + "' before the first 'newmtl' ignored");
            skip_rest(c);
            continue;
        } else if (ok) {
            Material& m = mats.back();
            float v[3] = {0, 0, 0};
            int n = 0;
            glm::vec3* color = nullptr;
            bool* has = nullptr;
            if (k == "Ka") { color = &m.Ka; has = &m.has_Ka; }
            else if (k == "Kd") { color = &m.Kd; has = &m.has_Kd; }
            else if (k == "Ks") { color = &m.Ks; has = &m.has_Ks; }
            else if (k == "Ke") { color = &m.Ke; has = &m.has_Ke; }
            else if (k == "Tf") { color = &m.Tf; has = &m.has_Tf; }
            float* scalar = nullptr;
            if (k == "Ns") { scalar = &m.Ns; has = &m.has_Ns; }
            else if (k == "Ni") { scalar = &m.Ni; has = &m.has_Ni; }
            else if (k == "d") { scalar = &m.d; has = &m.has_d; }
            else if (k == "Tr") { scalar = &m.Tr; has = &m.has_Tr; }
            if (color) {
                skip_seps(c);
                if (c.p < c.end && (*c.p == 's' || *c.p == 'x')) {  // "Ka spectral file.rfl", "Ka xyz x y z"
                    ok = read_rest(c, rest, pe);
                    if (ok) {
                        m.other.emplace_back(k, rest);
                        warn(line, col, "'" + k + " " + rest + "' (spectral/CIE XYZ colour) kept as text, not converted");
                    }
                } else if ((ok = mtl_numbers(c, v, 1, 3, k.c_str(), n, pe, strict, warnings, name))) {
                    if (n == 2) {
                        pe = ParseError{line, col, "expected 1 or 3 numbers after '" + k + "', found 2"};
                        ok = false;
                    } else {
                        *color = n == 1 ? glm::vec3(v[0]) : glm::vec3(v[0], v[1], v[2]);
                        *has = true;
                    }
                }
            } else if (scalar) {
                skip_seps(c);
                if (k == "d" && c.end - c.p >= 5 && std::memcmp(c.p, "-halo", 5) == 0) {
                    c.p += 5;
                    warn(line, col, "'d -halo' read as plain dissolve");
                }
                if ((ok = mtl_numbers(c, v, 1, 1, k.c_str(), n, pe, strict, warnings, name))) {
                    *scalar = v[0];
                    *has = true;
                }
            } else if (k == "illum") {
                skip_seps(c);
                const char* s = c.p;
                const char* te = token_end(c);
                int x = 0;
                auto r = std::from_chars(s, te, x);
                if (r.ec != std::errc() || r.ptr != te || x < 0) {
                    pe = ParseError{line, col_of(c, s), "malformed illumination model " + quote_token(s, te) + ": expected an integer 0..10"};
                    ok = false;
                } else {
                    c.p = te;
                    m.illum = x;
                }
            } else if (is_map_keyword(k)) {
                if ((ok = read_rest(c, rest, pe))) {
                    if (rest.empty()) {
                        pe = ParseError{line, col_of(c, c.p), "'" + k + "' without a file name"};
                        ok = false;
                    } else {
                        m.maps.emplace_back(k, rest);
                    }
                }
            } else {
                if ((ok = read_rest(c, rest, pe))) {
                    m.other.emplace_back(k, rest);
                    if (!is_mtl_extension(k)) {
                        if (strict) return Error(name, line, col, "unknown MTL statement '" + k + "' (strict mode)");
                        warn(line, col, "unknown MTL statement '" + k + "' kept as text");
                    }
                }
            }
        }
        if (ok) {
            skip_seps(c);
            if (!at_stmt_end(c)) {
                pe = ParseError{c.line, col_of(c, c.p), "unexpected " + quote_token(c.p, token_end(c)) + " after '" + k +
                                                            "': expected end of line"};
                ok = false;
            }
        }
        if (!ok) {
            if (strict) return Error(name, pe.line, pe.column, pe.message + " (strict mode)");
            warn(pe.line, pe.column, pe.message + "; statement ignored");
            skip_rest(c);
            continue;
        }
        end_stmt(c);
    }
    return mats;
}

std::string map_file_name(const std::string& text) {
    // Options and how many arguments each takes at most (numbers are consumed greedily up to that count).
    struct Opt {
        const char* name;
        int args;
        bool numeric;
    };
    static const Opt opts[] = {{"-blendu", 1, false}, {"-blendv", 1, false}, {"-bm", 1, true},   {"-boost", 1, true},
                               {"-cc", 1, false},     {"-clamp", 1, false},  {"-imfchan", 1, false}, {"-mm", 2, true},
                               {"-o", 3, true},       {"-s", 3, true},       {"-t", 3, true},    {"-texres", 1, true},
                               {"-type", 1, false},   {"-colorspace", 1, false}};
    std::vector<std::string> tok;
    std::vector<std::size_t> starts;
    for (std::size_t i = 0; i < text.size();) {
        while (i < text.size() && is_sep(text[i])) ++i;
        if (i >= text.size()) break;
        std::size_t j = i;
        while (j < text.size() && !is_sep(text[j])) ++j;
        tok.push_back(text.substr(i, j - i));
        starts.push_back(i);
        i = j;
    }
    std::size_t t = 0;
    while (t < tok.size()) {
        const Opt* o = nullptr;
        for (const Opt& x : opts)
            if (tok[t] == x.name) o = &x;
        if (!o) break;
        ++t;
        for (int a = 0; a < o->args && t < tok.size(); ++a) {
            if (o->numeric) {
                float f;
                auto r = std::from_chars(tok[t].data(), tok[t].data() + tok[t].size(), f);
                if (r.ec != std::errc() || r.ptr != tok[t].data() + tok[t].size()) break;
            }
            ++t;
        }
    }
    if (t >= tok.size()) return "";
    return text.substr(starts[t]);
}

namespace {

// Where the OBJ text comes from: memory (parse_obj) or an open file read with pread (load_obj_file). A file is
// read chunk by chunk into reused buffers, not memory-mapped: on virtual machines a fault per 4 KiB page of a
// mapping costs several times more than copying the page out of the page cache, and the copy leaves no file
// pages resident in the process (peak memory = the Mesh + one buffer per thread).
struct TextSource {
    const char* data = nullptr;  // the whole text, or nullptr: read from fd
    int fd = -1;
    std::size_t size = 0;
};

// Reads [off, off + n) of the file; false with errno set on a read error or a file that got shorter.
bool read_at(int fd, char* dst, std::size_t n, std::size_t off) {
    while (n > 0) {
        const ssize_t r = ::pread(fd, dst, n, static_cast<off_t>(off));
        if (r < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        if (r == 0) {
            errno = EIO;
            return false;
        }
        dst += r;
        off += static_cast<std::size_t>(r);
        n -= static_cast<std::size_t>(r);
    }
    return true;
}

// Chunk buffers for file sources, reused across chunks and passes (at most one per running thread).
class BufferPool {
public:
    struct Buffer {
        std::unique_ptr<char[]> data;
        std::size_t capacity = 0;
    };
    Buffer acquire(std::size_t n) {
        Buffer b;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!free_.empty()) {
                b = std::move(free_.back());
                free_.pop_back();
            }
        }
        if (b.capacity < n) {
            b.data.reset(new char[n]);
            b.capacity = n;
        }
        return b;
    }
    void release(Buffer b) {
        std::lock_guard<std::mutex> lock(mutex_);
        free_.push_back(std::move(b));
    }

private:
    std::mutex mutex_;
    std::vector<Buffer> free_;
};

// The first statement boundary at or after offset `at` of a file source, the same as find_boundary on the
// whole text (begin = offset `start`): it reads a window from 2 bytes before `at` (the look-back of continued()),
// 4 KiB first, and doubles it until the answer does not depend on the bytes past the window.
bool find_boundary_in_file(int fd, std::size_t start, std::size_t at, std::size_t size, std::size_t& out) {
    const std::size_t wb = at >= start + 2 ? at - 2 : start;
    std::vector<char> w;
    for (std::size_t len = std::size_t(4) << 10;; len *= 2) {
        const std::size_t we = std::min(size, wb + len);
        w.resize(we - wb);
        if (!read_at(fd, w.data(), w.size(), wb)) return false;
        const char* r = find_boundary(w.data(), w.data() + (at - wb), w.data() + w.size());
        if (r < w.data() + w.size() || we == size) {
            out = wb + static_cast<std::size_t>(r - w.data());
            return true;
        }
    }
}

bool file_exists(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string join_path(const std::string& dir, const std::string& name) {
    if (name.empty() || name[0] == '/' || dir.empty()) return name;
    return dir.back() == '/' ? dir + name : dir + "/" + name;
}

// Pass 3 for one polygon: rebuild the ring from the provisional fan and triangulate it for real.
struct Pass3Scratch {
    std::vector<glm::vec3> pos;
    std::vector<int> tri, rem;
    std::vector<P2> pts;
    std::vector<Triangle> ring;  // corner k in ring[k].p[0]/t[0]/n[0]
};

void finish_polygon(Mesh& m, const PendingPolygon& pp, Pass3Scratch& s) {
    Triangle* t = m.triangles.data() + pp.first_tri;
    const int n = static_cast<int>(pp.corners);
    s.ring.resize(static_cast<std::size_t>(n));
    s.pos.resize(static_cast<std::size_t>(n));
    auto set = [&](int k, const Triangle& tr, int j) {
        Triangle& r = s.ring[static_cast<std::size_t>(k)];
        r.p[0] = tr.p[j];
        r.t[0] = tr.t[j];
        r.n[0] = tr.n[j];
    };
    set(0, t[0], 0);
    set(1, t[0], 1);
    for (int i = 0; i + 2 < n; ++i) set(i + 2, t[i], 2);
    for (int i = 0; i < n; ++i) s.pos[static_cast<std::size_t>(i)] = m.positions[s.ring[static_cast<std::size_t>(i)].p[0]];
    triangulate(s.pos.data(), n, s.tri, s.pts, s.rem);
    for (int i = 0; i + 2 < n; ++i) {
        for (int j = 0; j < 3; ++j) {
            const Triangle& r = s.ring[static_cast<std::size_t>(s.tri[static_cast<std::size_t>(3 * i + j)])];
            t[i].p[j] = r.p[0];
            t[i].t[j] = r.t[0];
            t[i].n[j] = r.n[0];
        }
    }
}

struct Mapping {
    std::vector<std::int32_t> obj, grp, mtl;
    std::int32_t start_obj = -1, start_grp = -1, start_mtl = -1;
    std::uint32_t start_s = 0;
};

inline std::int32_t map_id(std::int32_t local, const std::vector<std::int32_t>& table, std::int32_t start) {
    if (local == kInherit) return start;
    if (local < 0) return local;
    return table[static_cast<std::size_t>(local)];
}

// Reserves exactly n elements. Large arrays are marked for transparent huge pages, so the first touch costs
// one fault per 2 MiB instead of per 4 KiB (a hint; the kernel may ignore it), and their page range is added
// to `ranges` so the caller can have the kernel fault them in (zero them) on several threads before the
// (single-threaded) resize writes them.
template <class T>
void reserve_exact(std::vector<T>& v, std::int64_t n, std::vector<std::pair<std::uintptr_t, std::uintptr_t>>& ranges) {
    const std::size_t count = static_cast<std::size_t>(n);
    v.reserve(count);
    const std::size_t bytes = count * sizeof(T);
    if (bytes >= (std::size_t(4) << 20)) {
        const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
        const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(v.data()) + page - 1) & ~(page - 1);
        const std::uintptr_t hi = (reinterpret_cast<std::uintptr_t>(v.data()) + bytes) & ~(page - 1);
        if (hi > lo) {
            ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
            ranges.emplace_back(lo, hi);
        }
    }
}

// Faults in the given page ranges for writing, in pieces of 8 MiB on up to `threads` threads
// (MADV_POPULATE_WRITE, Linux 5.14; elsewhere, or if it fails, the pages are faulted by the first write as
// before). Only the kernel touches the memory: no C++ object is accessed.
void populate(const std::vector<std::pair<std::uintptr_t, std::uintptr_t>>& ranges, int threads) {
#if defined(__linux__)
    constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE, possibly missing from older headers
    constexpr std::uintptr_t kPiece = std::uintptr_t(8) << 20;
    std::vector<std::pair<std::uintptr_t, std::uintptr_t>> pieces;
    for (const auto& r : ranges)
        for (std::uintptr_t a = r.first; a < r.second; a += kPiece) pieces.emplace_back(a, std::min(r.second, a + kPiece));
    parallel_for(static_cast<std::int64_t>(pieces.size()), threads, [&](std::int64_t i) {
        const auto& pc = pieces[static_cast<std::size_t>(i)];
        ::madvise(reinterpret_cast<void*>(pc.first), pc.second - pc.first, kPopulateWrite);
    });
#else
    (void)ranges;
    (void)threads;
#endif
}

Result<ObjResult> parse_buffer(const TextSource& src, const std::string& name, const ObjOptions& opt) {
    const std::string fname = name;
    const std::size_t size = src.size;
    // The header checks look at the first 4 KiB (after a BOM); a file source reads just those bytes here.
    std::vector<char> head;
    const char* data = src.data;
    if (!data) {
        head.resize(std::min(size, std::size_t(4096 + 3)));
        if (!read_at(src.fd, head.data(), head.size(), 0))
            return Error(fname, std::string("read failed: ") + std::strerror(errno));
        data = head.data();
    }
    const char* begin = data;
    const char* end = data + (src.data ? size : head.size());
    if (size >= 2 && ((begin[0] == '\xFF' && begin[1] == '\xFE') || (begin[0] == '\xFE' && begin[1] == '\xFF')))
        return Error(fname, 1, 1, std::string("UTF-16 encoded file (byte order mark ") +
                                      (begin[0] == '\xFF' ? "FF FE" : "FE FF") +
                                      "): OBJ must be UTF-8 or ASCII (convert with iconv -f UTF-16 -t UTF-8)");
    if (size >= 3 && std::memcmp(begin, "\xEF\xBB\xBF", 3) == 0) begin += 3;
    // Binary / UTF-16 without BOM: control bytes in the first 4 KiB.
    {
        const char* lim = std::min(end, begin + 4096);
        std::int64_t line = 1;
        const char* ls = begin;
        for (const char* q = begin; q < lim; ++q) {
            const unsigned char ch = static_cast<unsigned char>(*q);
            if (ch == '\n') { ++line; ls = q + 1; continue; }
            if (ch == '\r' || ch == '\t' || ch == '\f' || ch == '\v') continue;
            if (ch < 0x20 || ch == 0x7f) {
                const bool utf16 = ch == 0 && ((q > begin && q[-1] != 0 && q + 2 < lim && q[2] == 0) ||
                                               (q + 1 < lim && q[1] != 0 && q + 3 < lim && q[3] == 0 && q == begin));
                char buf[8];
                std::snprintf(buf, sizeof buf, "0x%02x", ch);
                return Error(fname, line, static_cast<std::int64_t>(q - ls) + 1,
                             utf16 ? std::string("NUL bytes between characters: a UTF-16 file without byte order mark? "
                                                 "OBJ must be UTF-8 or ASCII")
                                   : std::string("byte ") + buf + " is not text: a binary file, not an OBJ file");
            }
        }
    }

    // Chunks, as byte offsets [off, off_end) of the text.
    std::vector<ChunkResult> chunks;
    const std::size_t start = static_cast<std::size_t>(begin - data);
    {
        std::size_t p = start;
        while (p < size) {
            std::size_t q = size;
            if (opt.chunk_bytes > 0 && size - p > opt.chunk_bytes) {
                if (src.data) {
                    q = static_cast<std::size_t>(
                        find_boundary(src.data + start, src.data + p + opt.chunk_bytes, src.data + size) - src.data);
                } else if (!find_boundary_in_file(src.fd, start, p + opt.chunk_bytes, size, q)) {
                    return Error(fname, std::string("read failed: ") + std::strerror(errno));
                }
            }
            chunks.emplace_back();
            chunks.back().off = p;
            chunks.back().off_end = q;
            p = q;
        }
    }
    const auto nchunks = static_cast<std::int64_t>(chunks.size());
    const int threads = opt.threads;
    // Runs fn on every chunk with ch.begin/ch.end pointing at its text (in a pooled buffer for a file source).
    BufferPool pool;
    std::vector<int> read_errno(chunks.size(), 0);
    auto over_chunks = [&](const std::function<void(ChunkResult&)>& fn) -> Status {
        parallel_for(nchunks, threads, [&](std::int64_t i) {
            ChunkResult& ch = chunks[static_cast<std::size_t>(i)];
            const std::size_t n = ch.off_end - ch.off;
            if (src.data) {
                ch.begin = src.data + ch.off;
                ch.end = ch.begin + n;
                fn(ch);
                return;
            }
            BufferPool::Buffer b = pool.acquire(n);
            if (!read_at(src.fd, b.data.get(), n, ch.off)) {
                read_errno[static_cast<std::size_t>(i)] = errno ? errno : EIO;
            } else {
                ch.begin = b.data.get();
                ch.end = ch.begin + n;
                fn(ch);
            }
            ch.begin = ch.end = nullptr;
            pool.release(std::move(b));
        });
        for (int e : read_errno)
            if (e) return Error(fname, std::string("read failed: ") + std::strerror(e));
        return Status::success();
    };
    if (Status st = over_chunks([](ChunkResult& ch) { ch.count = prescan(ch.begin, ch.end); }); !st) return st.error();
    Counts totals;
    for (auto& ch : chunks) {
        ch.base = totals;
        totals.add(ch.count);
    }
    struct Lim {
        std::int64_t n;
        const char* what;
    };
    for (const Lim& l : {Lim{totals.v, "positions"}, Lim{totals.vt, "texcoords"}, Lim{totals.vn, "normals"},
                         Lim{totals.tris, "triangles"}, Lim{totals.faces, "polygons"}, Lim{totals.segs, "line segments"},
                         Lim{totals.points, "points"}})
        if (l.n > kMaxCount)
            return Error(fname, std::string("more than ") + std::to_string(kMaxCount) + " " + l.what +
                                    ": not representable with 32-bit indices");

    ObjResult res;
    Mesh& m = res.mesh;
    {
        std::vector<std::pair<std::uintptr_t, std::uintptr_t>> ranges;
        reserve_exact(m.positions, totals.v, ranges);
        reserve_exact(m.texcoords, totals.vt, ranges);
        reserve_exact(m.normals, totals.vn, ranges);
        reserve_exact(m.triangles, totals.tris, ranges);
        reserve_exact(m.lines, totals.segs, ranges);
        reserve_exact(m.points, totals.points, ranges);
        populate(ranges, threads);
        m.positions.resize(static_cast<std::size_t>(totals.v));
        m.texcoords.resize(static_cast<std::size_t>(totals.vt));
        m.normals.resize(static_cast<std::size_t>(totals.vn));
        m.triangles.resize(static_cast<std::size_t>(totals.tris));
        m.lines.resize(static_cast<std::size_t>(totals.segs));
        m.points.resize(static_cast<std::size_t>(totals.points));
    }
    const Sinks sinks{m.positions.data(), m.texcoords.data(), m.normals.data(),
                      m.triangles.data(), m.lines.data(),     m.points.data()};
    if (Status st = over_chunks([&](ChunkResult& ch) { ChunkParser(ch, totals, sinks, opt).run(); }); !st)
        return st.error();
    for (auto& ch : chunks)
        if (ch.failed) return Error(fname, ch.error.line, ch.error.column, ch.error.message);

    // Merge name tables in chunk order (= file order) and the state crossing chunk boundaries.
    std::vector<Mapping> maps(chunks.size());
    std::unordered_map<std::string, std::int32_t> obj_ids, grp_ids, mtl_ids;
    std::vector<std::string> mtl_names;
    std::vector<std::pair<std::int64_t, std::int64_t>> mtl_first;
    auto intern = [](std::vector<std::string>& names, std::unordered_map<std::string, std::int32_t>& ids,
                     const std::string& s) {
        auto it = ids.find(s);
        if (it != ids.end()) return it->second;
        const auto id = static_cast<std::int32_t>(names.size());
        names.push_back(s);
        ids.emplace(s, id);
        return id;
    };
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        ChunkResult& ch = chunks[i];
        Mapping& mp = maps[i];
        for (auto& s : ch.objects) mp.obj.push_back(intern(m.objects, obj_ids, s));
        for (auto& s : ch.groups) mp.grp.push_back(intern(m.groups, grp_ids, s));
        for (std::size_t j = 0; j < ch.mtls.size(); ++j) {
            const std::size_t before = mtl_names.size();
            mp.mtl.push_back(intern(mtl_names, mtl_ids, ch.mtls[j]));
            if (mtl_names.size() != before) mtl_first.push_back(ch.mtl_pos[j]);
        }
        if (i > 0) {
            const Mapping& pm = maps[i - 1];
            const ChunkResult& pc = chunks[i - 1];
            mp.start_obj = map_id(pc.end_obj, pm.obj, pm.start_obj);
            mp.start_grp = map_id(pc.end_grp, pm.grp, pm.start_grp);
            mp.start_mtl = map_id(pc.end_mtl, pm.mtl, pm.start_mtl);
            mp.start_s = pc.end_s == kInheritS ? pm.start_s : pc.end_s;
        }
        for (auto& l : ch.mtllibs) res.mtllibs.push_back(l.first);
    }

    // Warnings of the OBJ text, in file order.
    for (auto& ch : chunks) {
        res.warning_count += ch.warning_count;
        for (auto& w : ch.warnings) {
            if (res.warnings.size() >= opt.max_warnings) break;
            w.file = fname;
            res.warnings.push_back(std::move(w));
        }
    }
    auto warn = [&](ObjWarning w) {
        ++res.warning_count;
        if (res.warnings.size() < opt.max_warnings) res.warnings.push_back(std::move(w));
    };

    // Not an OBJ file at all: statements, but none of them OBJ.
    std::int64_t recognized = 0, unknown = 0;
    for (auto& ch : chunks) {
        recognized += ch.recognized;
        unknown += ch.unknown;
    }
    if (recognized == 0 && unknown > 0) {
        for (auto& ch : chunks)
            if (ch.first_unknown_line)
                return Error(fname, ch.first_unknown_line, 1,
                             "not an OBJ file: no OBJ statement found (first statement " + ch.first_unknown + ")");
    }

    // MTL libraries, in 'mtllib' order; each resolved file is read once.
    if (opt.load_mtl) {
        std::vector<std::string> loaded;
        std::unordered_map<std::string, std::int32_t> mat_ids;
        for (auto& ch : chunks)
            for (auto& lib : ch.mtllibs) {
                std::vector<std::string> files;
                if (file_exists(join_path(opt.mtl_dir, lib.first))) {
                    files.push_back(lib.first);
                } else {
                    // Several names separated by blanks; "\ " is a blank inside a name.
                    const std::string& t = lib.first;
                    std::string cur;
                    for (std::size_t i = 0; i <= t.size(); ++i) {
                        if (i == t.size() || is_sep(t[i])) {
                            if (!cur.empty()) files.push_back(cur);
                            cur.clear();
                        } else if (t[i] == '\\' && i + 1 < t.size() && is_sep(t[i + 1])) {
                            cur += t[++i];
                        } else {
                            cur += t[i];
                        }
                    }
                }
                for (auto& f : files) {
                    const std::string path = join_path(opt.mtl_dir, f);
                    if (std::find(loaded.begin(), loaded.end(), path) != loaded.end()) continue;
                    loaded.push_back(path);
                    if (!file_exists(path)) {
                        warn(ObjWarning{fname, lib.second, 0, "material library '" + f + "' not found (" + path +
                                                                  "); its materials are missing"});
                        continue;
                    }
                    auto bytes = read_file(path);
                    if (!bytes) {
                        warn(ObjWarning{fname, lib.second, 0, "material library: " + bytes.error().to_string()});
                        continue;
                    }
                    std::vector<ObjWarning> mw;
                    auto mats = parse_mtl(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()),
                                          path, opt.strict, &mw);
                    if (!mats) return mats.error();
                    for (auto& w : mw) warn(std::move(w));
                    for (auto& mat : *mats) {
                        if (mat_ids.count(mat.name)) {
                            warn(ObjWarning{path, 0, 0, "material '" + mat.name + "' defined again; the first definition is used"});
                            continue;
                        }
                        mat_ids.emplace(mat.name, static_cast<std::int32_t>(m.materials.size()));
                        m.materials.push_back(std::move(mat));
                    }
                }
            }
        // usemtl names → material indices.
        std::vector<std::int32_t> resolved(mtl_names.size(), -1);
        for (std::size_t i = 0; i < mtl_names.size(); ++i) {
            auto it = mat_ids.find(mtl_names[i]);
            if (it != mat_ids.end()) {
                resolved[i] = it->second;
            } else {
                warn(ObjWarning{fname, mtl_first[i].first, mtl_first[i].second,
                                "unknown material '" + mtl_names[i] + "': the default material is used"});
            }
        }
        for (auto& mp : maps)
            for (auto& id : mp.mtl) id = resolved[static_cast<std::size_t>(id)];
    } else {
        for (auto& mp : maps)
            for (auto& id : mp.mtl) id = -1;
    }
    for (std::size_t i = 1; i < maps.size(); ++i) {  // start states were mapped through unresolved names
        const Mapping& pm = maps[i - 1];
        const ChunkResult& pc = chunks[i - 1];
        maps[i].start_mtl = map_id(pc.end_mtl, pm.mtl, pm.start_mtl);
    }

    // Pass 3: state fix-up and triangulation of polygons, per chunk.
    parallel_for(nchunks, threads, [&](std::int64_t i) {
        const ChunkResult& ch = chunks[static_cast<std::size_t>(i)];
        const Mapping& mp = maps[static_cast<std::size_t>(i)];
        Triangle* t = m.triangles.data() + ch.base.tris;
        for (std::int64_t k = 0; k < ch.count.tris; ++k, ++t) {
            t->material = map_id(t->material, mp.mtl, mp.start_mtl);
            t->group = map_id(t->group, mp.grp, mp.start_grp);
            t->object = map_id(t->object, mp.obj, mp.start_obj);
            if (t->smoothing == kInheritS) t->smoothing = mp.start_s;
        }
        LineSegment* s = m.lines.data() + ch.base.segs;
        for (std::int64_t k = 0; k < ch.count.segs; ++k, ++s) {
            s->material = map_id(s->material, mp.mtl, mp.start_mtl);
            s->group = map_id(s->group, mp.grp, mp.start_grp);
            s->object = map_id(s->object, mp.obj, mp.start_obj);
        }
        Point* q = m.points.data() + ch.base.points;
        for (std::int64_t k = 0; k < ch.count.points; ++k, ++q) {
            q->material = map_id(q->material, mp.mtl, mp.start_mtl);
            q->group = map_id(q->group, mp.grp, mp.start_grp);
            q->object = map_id(q->object, mp.obj, mp.start_obj);
        }
        Pass3Scratch scratch;
        for (const PendingPolygon& pp : ch.pending) finish_polygon(m, pp, scratch);
    });

    // Optional per-vertex attributes.
    std::int64_t colored = 0, weighted = 0;
    for (auto& ch : chunks) {
        colored += ch.colored;
        weighted += ch.weighted;
    }
    if (colored > 0) {
        m.colors.assign(m.positions.size(), glm::vec3(1.0f));
        for (auto& ch : chunks)
            if (!ch.colors.empty()) std::copy(ch.colors.begin(), ch.colors.end(), m.colors.begin() + ch.base.v);
        if (colored < totals.v)
            warn(ObjWarning{fname, 0, 0, std::to_string(totals.v - colored) + " of " + std::to_string(totals.v) +
                                             " vertices have no colour; they get (1, 1, 1)"});
    }
    if (weighted > 0) {
        m.position_w.assign(m.positions.size(), 1.0f);
        for (auto& ch : chunks)
            if (!ch.w.empty()) std::copy(ch.w.begin(), ch.w.end(), m.position_w.begin() + ch.base.v);
    }
    res.polygons = static_cast<std::uint64_t>(totals.faces);
    res.line_elements = static_cast<std::uint64_t>(totals.lelems);
    res.point_elements = static_cast<std::uint64_t>(totals.pelems);
    return res;
}

std::string dir_name(const std::string& path) {
    const auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

}  // namespace

Result<ObjResult> parse_obj(std::string_view text, const std::string& name, const ObjOptions& options) {
    TextSource src;
    src.data = text.data();
    src.size = text.size();
    return parse_buffer(src, name, options);
}

Result<ObjResult> load_obj_file(const std::string& path, const ObjOptions& options) {
    ObjOptions opt = options;
    if (opt.mtl_dir.empty()) opt.mtl_dir = dir_name(path);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Error(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0) {
        ::close(fd);
        if (S_ISDIR(st.st_mode)) return Error(path, "is a directory, expected an OBJ file");
        auto bytes = read_file(path);  // empty or special files: plain read
        if (!bytes) return bytes.error();
        TextSource mem;
        mem.data = reinterpret_cast<const char*>(bytes->data());
        mem.size = bytes->size();
        return parse_buffer(mem, path, opt);
    }
    TextSource src;
    src.fd = fd;
    src.size = static_cast<std::size_t>(st.st_size);
#if defined(POSIX_FADV_SEQUENTIAL)
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);  // a hint for the read-ahead of a file not yet cached
#endif
    auto r = parse_buffer(src, path, opt);
    ::close(fd);
    return r;
}

Result<Mesh> load_obj(const std::string& path, const ObjOptions& options) {
    auto r = load_obj_file(path, options);
    if (!r) return r.error();
    return std::move(r->mesh);
}

}  // namespace facetex
