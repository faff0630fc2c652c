// Internal to the OBJ reader and writer (facetex/obj.hpp, SPEC.md section 1): the statement grammar and the
// cursor shared by every pass and by the MTL reader, the number and index fast paths, the per-chunk records
// the passes hand on, and the steps parse_buffer (obj.cpp) chains. Files:
//   obj_scan.cpp       pass 1: statement boundaries and the prescan (counts per chunk)
//   obj_scan_plain.hpp the prescan's 64-bytes-at-a-time path for plain lines, compiled by obj_scan.cpp (SSE2)
//   obj_scan_avx2.cpp  and by this file for AVX2 (chosen at run time)
//   obj_lex.cpp        cursor helpers shared with the MTL reader (names, rest of line, quoting)
//   obj_float.cpp      correctly rounded numbers (fast path here, from_chars fallback there)
//   obj_chunk.cpp      pass 2: the chunk parser (statements into the preallocated arrays; or, in one pass,
//                      into arrays it grows, indices checked after the last chunk)
//   obj_source.cpp     where the text comes from (memory or mapped chunks) and the file-side boundary search
//   obj_assemble.cpp   allocation, merging chunks (names, crossing state), pass 3 (state fix-up, triangulation),
//                      per-vertex attributes
//   obj_triangulate.cpp  the triangulator (SPEC 1.4), shared with the writer so it can undo it
//   mtl.cpp            MTL text and the loading of a file's MTL libraries
//   obj.cpp            parse_buffer (the chain of those steps) and the public entry points
//   obj_ref.cpp        parse_obj_reference / load_obj_file_reference: the one-chunk sequential path
//
// The statement grammar shared by all passes (SPEC 1.1):
//   separator  = ' ' | '\t' | '\' followed by a line terminator (continuation)
//   terminator = "\r\n" | "\n" | "\r"
//   a token is a maximal run of other bytes; a token starting with '#' starts a comment to the terminator.
#pragma once

#include "facetex/mesh.hpp"
#include "facetex/obj.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace facetex::obj_detail {

// ---------------------------------------------------------------------------------------------------
// Constants and byte classes.
// ---------------------------------------------------------------------------------------------------
inline constexpr std::int32_t kInherit = -2;                                  // state set by an earlier chunk
inline constexpr std::uint32_t kInheritS = std::numeric_limits<std::uint32_t>::max();
inline constexpr std::int64_t kMaxCount = std::int64_t(kNoIndex) - 1;       // largest representable element count
inline constexpr int kEarClipMaxCorners = 256;                                // larger concave polygons are fanned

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
const char* find_boundary(const char* begin, const char* p, const char* end);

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
inline constexpr ByteClass kClass{};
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

// Pass 1 over [p, end): counts physical lines and every element kind with the parser's grammar (obj_scan.cpp).
// The plain-line fast path's instruction set: Auto = AVX2 where the CPU has it, else SSE2 (the counts are the
// same; the tests compare the two). Avx2 asserts that the CPU has it.
enum class ScanIsa { Auto, Sse2, Avx2 };
Counts prescan(const char* p, const char* end, ScanIsa isa = ScanIsa::Auto);
// Whether the CPU has AVX2 and POPCNT (obj_scan_avx2.cpp; false where that file could not use them).
bool have_avx2();

// ---------------------------------------------------------------------------------------------------
// Triangulation (SPEC 1.4).
// ---------------------------------------------------------------------------------------------------
struct P2 {
    double x, y;
};

// Triangulates the ring of n corners with positions pos[0..n-1]. out receives n - 2 triples of corner numbers,
// each (prev, ear, next) of the ring at the time the ear was cut, the last one the final 3-ring; pts and rem
// are scratch. Returns true when the polygon was concave but over the ear-clipping limit (fanned instead).
bool triangulate(const glm::vec3* pos, int n, std::vector<int>& out, std::vector<P2>& pts, std::vector<int>& rem);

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
[[gnu::always_inline]] inline void end_stmt(Cursor& c) {
    while (c.p < c.end && !is_term(*c.p)) ++c.p;
    if (c.p < c.end) {
        c.p = skip_term(c.p, c.end);
        ++c.line;
        c.line_start = c.p;
    }
}

// Skips the rest of the statement (skip_args rules, keeping line and line_start right) and its terminator.
void skip_rest(Cursor& c);

inline const char* token_end(const Cursor& c) {
    const char* q = c.p;
    while (q < c.end && !is_sep(*q) && !is_term(*q) && !(*q == '\\' && q + 1 < c.end && is_term(q[1]))) ++q;
    return q;
}

// The token [a, b) in quotes for a message: at most 40 bytes, control bytes as \xNN, "..." when cut.
std::string quote_token(const char* a, const char* b);

inline bool is_control(unsigned char ch) { return (ch < 0x20 && ch != '\t') || ch == 0x7f; }

enum class NumKind { Ok, NonFinite, Overflow };

// Parses one decimal number token at c.p (std::from_chars, correctly rounded to float; a leading '+' is
// accepted; underflow gives a signed zero). On success advances past it. Returns false with err set on a
// malformed token. The common shapes take fast_float first (obj_float.cpp).
bool parse_float(Cursor& c, float& out, NumKind& kind, ParseError& err);

// Splits the rest of the statement into whitespace-separated names (continuations joined); stops at a comment
// token. Control characters are an error.
bool read_names(Cursor& c, std::vector<std::string>& names, ParseError& err);

// The rest of the statement as one name: separators between tokens kept as written (a continuation becomes
// one space), leading and trailing separators dropped; stops at a comment token.
bool read_rest(Cursor& c, std::string& out, ParseError& err);

// ---------------------------------------------------------------------------------------------------
// Numbers: the index and float fast paths, inline because pass 2 calls them per number and index.
// ---------------------------------------------------------------------------------------------------
// Exact powers of ten: in float 10^0 .. 10^10, in double 10^0 .. 10^22.
inline constexpr float kPow10f[11] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
inline constexpr double kPow10d[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                       1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The fast path of the reader's indices: a positive decimal index of 1 to 10 digits at q that is at most
// `total`. On true, out is the 0-based index and q the byte after the digits; false (q unchanged) means "use
// the general path" (signs, 0, more digits, out of range: it reads them again and reports them). Reads only
// [q, end). Ten digits stay below 2^34, so the sum cannot wrap; a longer run may, and is refused.
// kTerminated: the caller knows that end[-1] is a terminator, which stops every digit run before end, so the
// loops need no bounds test (one compare and branch less per digit).
// The value of the leading decimal digits of the 8 bytes at q, eight at a time (SWAR, little-endian loads):
// their count in n (0 to 8) and, when 1 <= n <= 7, their value. d = x - '0' per byte; a byte is a digit when
// its d is at most 9, i.e. when neither d nor d + 0x76 has its high bit set (d <= 9 gives d + 0x76 <= 0x7F;
// 10 <= d <= 0x7F gives 0x80..0xF5; d >= 0x80 has it). Borrows of the subtraction and carries of the addition
// leave a byte only towards later bytes, and only from a non-digit, so the bytes up to the first non-digit
// are judged and converted exactly. The digits are shifted to the top (zeros in front, as leading zeros) and
// summed pairwise: 10 a + b per byte pair, 100 a + b per 16-bit pair, 10^4 a + b for the two 32-bit halves.
[[gnu::always_inline]] inline std::uint64_t swar_digits(const char* q, int& n) {
    std::uint64_t x;
    std::memcpy(&x, q, sizeof x);
    std::uint64_t d = x - 0x3030303030303030ull;
    const std::uint64_t bad = (d | (d + 0x7676767676767676ull)) & 0x8080808080808080ull;
    if (bad == 0) {
        n = 8;
        return 0;
    }
    n = __builtin_ctzll(bad) >> 3;
    if (n == 0) return 0;
    d <<= 64 - 8 * n;
    d = (d * 2561) >> 8;
    d = ((d & 0x00FF00FF00FF00FFull) * 6553601) >> 16;
    return ((d & 0x0000FFFF0000FFFFull) * 42949672960001ull) >> 32;
}

// Whether swar_digits may be used: a little-endian target (the byte order of its loads).
inline constexpr bool kSwarDigits = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

// The fast path of the reader's indices: a positive decimal index of 1 to 10 digits at q that is at most
// `total`. On true, out is the 0-based index and q the byte after the digits; false (q unchanged) means "use
// the general path" (signs, 0, more digits, out of range: it reads them again and reports them). Reads only
// [q, end). Ten digits stay below 2^34, so the sum cannot wrap; a longer run may, and is refused.
// Runs of at most 7 digits with 8 bytes left are read by swar_digits (no branch per digit: index lengths vary
// from statement to statement, so a byte loop's exit is mispredicted often), longer ones by the byte loop.
// kTerminated: the caller knows that end[-1] is a terminator, which stops every digit run before end, so the
// loops need no bounds test (one compare and branch less per digit).
template <bool kTerminated = false>
[[gnu::always_inline]] inline bool scan_index(const char*& q, const char* end, std::uint64_t total, Index& out) {
    if (kSwarDigits && end - q >= 8) {
        int n;
        const std::uint64_t v = swar_digits(q, n);
        if (n < 8) {
            if (n == 0 || v == 0 || v > total) return false;
            out = static_cast<Index>(v - 1);
            q += n;
            return true;
        }
    }
    const char* r = q;
    std::uint64_t v = 0;
    while ((kTerminated || r < end) && static_cast<unsigned char>(*r - '0') < 10u) {
        v = v * 10u + static_cast<unsigned char>(*r - '0');
        ++r;
    }
    if (r == q || r - q > 10 || v == 0 || v > total) return false;
    out = static_cast<Index>(v - 1);
    q = r;
    return true;
}

// m = m * 10^n + the n digits at p (the whole run), p advanced past them: runs of at most 7 digits with 8
// bytes left by swar_digits, others by a byte loop. Unsigned arithmetic: m wraps (defined) when the digits
// before it and these exceed 19, which the caller refuses. kTerminated: as for scan_index.
inline constexpr std::uint64_t kPow10u[8] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000};
template <bool kTerminated>
[[gnu::always_inline]] inline void digit_run(const char*& p, const char* end, std::uint64_t& m) {
    if (kSwarDigits && end - p >= 8) {
        int n;
        const std::uint64_t v = swar_digits(p, n);
        if (n < 8) {
            m = m * kPow10u[n] + v;
            p += n;
            return;
        }
    }
    while ((kTerminated || p < end) && static_cast<unsigned char>(*p - '0') < 10u) {
        m = m * 10u + static_cast<unsigned char>(*p - '0');
        ++p;
    }
}

// The fast path of the reader's numbers: [-]digits[.digits][(e|E)[+-]digits] (at least one digit, at most 19
// significant-or-not digits before the exponent) whose value is provably the float std::from_chars gives
// (Clinger's conditions in float or in double, the latter unless the double lands exactly halfway between two
// floats). On true, out is that float and stop the byte after the number; false means "use from_chars" and is
// no judgement on the text. Reads only [p, end). kTerminated: end[-1] is a terminator and p < end; then every
// byte the parse looks at before the terminator is not one, so no test against end is needed and stop < end.
template <bool kTerminated = false>
[[gnu::always_inline]] inline bool fast_float_impl(const char* p, const char* end, float& out, const char*& stop) {
    bool neg = false;
    if ((kTerminated || p < end) && *p == '-') {
        neg = true;
        ++p;
    }
    // More than 19 digits may wrap m; such numbers are refused below, so the wrapped m is never used.
    std::uint64_t m = 0;
    const char* ds = p;
    while ((kTerminated || p < end) && static_cast<unsigned char>(*p - '0') < 10u) {
        m = m * 10u + static_cast<unsigned char>(*p - '0');
        ++p;
    }
    int nd = static_cast<int>(std::min<std::ptrdiff_t>(p - ds, 1000)), scale = 0;
    if ((kTerminated || p < end) && *p == '.') {
        const char* fs = ++p;
        digit_run<kTerminated>(p, end, m);
        const int nf = static_cast<int>(std::min<std::ptrdiff_t>(p - fs, 1000));
        nd += nf;
        scale = -nf;
    }
    if (nd > 19) return false;
    if (nd == 0) return false;
    if ((kTerminated || p < end) && (*p == 'e' || *p == 'E')) {
        ++p;
        bool eneg = false;
        if ((kTerminated || p < end) && (*p == '+' || *p == '-')) {
            eneg = *p == '-';
            ++p;
        }
        int e = 0, ed = 0;
        while ((kTerminated || p < end) && static_cast<unsigned>(*p - '0') < 10u) {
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

// fast_float_impl, not inlined (exposed for its test).
bool fast_float(const char* p, const char* end, float& out, const char*& stop);

// ---------------------------------------------------------------------------------------------------
// Pass 2: the per-chunk record and the chunk parser (obj_chunk.cpp).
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
    // Elements before the chunk's first o/g/s/usemtl statement (all of them when it has none): pass 2 wrote
    // them with the Mesh defaults (-1, -1, -1, smoothing 0) instead of "inherit", so pass 3 rewrites them only
    // when the chunk's start state is not that default (the common files need no pass-3 sweep at all).
    std::int64_t prefix_tris = 0, prefix_segs = 0, prefix_points = 0;
    std::vector<glm::vec3> colors;  // empty, or one per vertex of this chunk
    std::vector<float> w;           // empty, or one per vertex of this chunk
    std::int64_t colored = 0, weighted = 0;
    std::vector<std::pair<std::string, std::int64_t>> mtllibs;  // (text, line)
    std::int64_t recognized = 0, unknown = 0;
    std::int64_t first_unknown_line = 0;
    std::string first_unknown;
    // One pass only: the largest 1-based position, texcoord and normal index read (0 for none), which the
    // caller checks against the final counts.
    std::uint64_t max_index[3] = {0, 0, 0};
};

// Pass 2 on one chunk: parses r.begin..r.end (statements of the global lines after r.base.lines) into the
// arrays of `sinks` at the offsets r.base, indices validated against `totals`. Sets r.failed and r.error on the
// first error; fills r's name tables, crossing state, warnings, colours and w.
void parse_chunk(ChunkResult& r, const Counts& totals, const Sinks& sinks, const ObjOptions& opt);

// Pass 2 without pass 1 (the one-pass path: one thread, chunks in file order, obj.cpp): as parse_chunk, with
// r.base set by the caller from the chunks before it, but every element appended to m's arrays (reserved
// from an estimate; they grow where it fell short) and every index bounded only by kMaxCount, its largest
// value per kind in r.max_index for the caller to check against the final counts (an index past them is
// not an error here: the two-pass path reports it, with its line and column). r.count is set to what the
// chunk holds (r.done, its lines).
void parse_chunk_appending(ChunkResult& r, Mesh& m, const ObjOptions& opt);

// ---------------------------------------------------------------------------------------------------
// The text source and the chunks (obj_source.cpp).
// ---------------------------------------------------------------------------------------------------
// Where the OBJ text comes from: memory (parse_obj) or an open file (load_obj_file), mapped chunk by chunk
// with MAP_POPULATE while a pass works on the chunk (pread into a reused buffer where mapping fails). Not one
// mapping of the whole file: its pages would stay resident and count in the process's memory, where chunk
// by chunk at most one chunk per thread is (peak memory = the Mesh + a chunk per thread). MAP_POPULATE because
// on virtual machines a fault per 4 KiB page of a mapping costs several times more than copying the page;
// populating maps them in one call, and mapping instead of copying (pread) saves a copy of the file per pass.
struct TextSource {
    const char* data = nullptr;  // the whole text, or nullptr: read from fd
    int fd = -1;
    std::size_t size = 0;
    bool map = true;  // a file source: map its chunks (else pread them)
};

// Reads [off, off + n) of the file; false with errno set on a read error or a file that got shorter.
bool read_at(int fd, char* dst, std::size_t n, std::size_t off);

#if defined(FACETEX_CORE_ONLY)
// The core without an OS (SPEC.md §8.8) runs one thread and reads no files (newlib's libstdc++ has no
// std::mutex either): the pool below needs no lock.
struct PoolMutex {
    void lock() {}
    void unlock() {}
};
template <class M>
struct PoolLock {
    explicit PoolLock(M&) {}
};
#else
using PoolMutex = std::mutex;
template <class M>
using PoolLock = std::lock_guard<M>;
#endif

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
            [[maybe_unused]] PoolLock<PoolMutex> lock(mutex_);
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
        [[maybe_unused]] PoolLock<PoolMutex> lock(mutex_);
        free_.push_back(std::move(b));
    }

private:
    PoolMutex mutex_;
    std::vector<Buffer> free_;
};

// The first statement boundary at or after offset `at` of a file source, the same as find_boundary on the
// whole text (begin = offset `start`). False with errno set on a read error.
bool find_boundary_in_file(int fd, std::size_t start, std::size_t at, std::size_t size, std::size_t& out);

// How the buffer is cut and worked on: chunks of nominal size chunk_bytes (kWholeText: one chunk) on up to
// `threads` threads (0 = default_threads()). parse_obj takes ObjOptions' values, the reference one chunk on
// one thread; the result never depends on them.
inline constexpr std::size_t kWholeText = std::numeric_limits<std::size_t>::max();
struct ChunkPlan {
    std::size_t chunk_bytes = kWholeText;
    int threads = 1;
    bool map_file = true;  // false: file chunks always read with pread (the tests reach that fallback so)
    // One pass instead of the prescan and pass 2 (obj.cpp, parse_one_pass): for one thread, where pass 1's
    // counts buy no parallelism. The result is the same; on any error the two-pass path gives it.
    bool one_pass = false;
};

// Where the statements start: the header checks (UTF-16 byte order marks, binary bytes in the first 4 KiB)
// pass, and a UTF-8 BOM is skipped. Errors name the file (and line:column of a binary byte).
Result<std::size_t> check_text_header(const TextSource& src, const std::string& name);

// The chunks [off, off_end) of the text from `start`: each nominal end start + chunk_bytes moved forward to
// the next statement boundary (SPEC 1.1).
// Estimated element counts of the text from `start` for the one-pass path's reservations: the prescan of
// the whole text when it fits in the windows, else of 32 windows of 4 to 32 KiB (about 1/64 of the text in
// all) spread evenly over it (each from the byte after its first LF to its last LF), scaled by the text's
// size over the bytes counted. Only an
// estimate: nothing but the arrays' capacity depends on it. False with errno set on a read error.
bool estimate_counts(const TextSource& src, std::size_t start, Counts& out);

Result<std::vector<ChunkResult>> cut_chunks(const TextSource& src, std::size_t start, std::size_t chunk_bytes,
                                            const std::string& name);

// Runs a pass on every chunk with ch.begin/ch.end pointing at its text (in a pooled buffer for a file
// source), chunks in parallel; a read error names the file.
class ChunkRunner {
public:
    ChunkRunner(const TextSource& src, std::vector<ChunkResult>& chunks, int threads, const std::string& name)
        : src_(src), chunks_(chunks), threads_(threads), name_(name), read_errno_(chunks.size(), 0) {}
    Status each(const std::function<void(ChunkResult&)>& fn);

private:
    const TextSource& src_;
    std::vector<ChunkResult>& chunks_;
    int threads_;
    const std::string& name_;
    BufferPool pool_;
    std::vector<int> read_errno_;
};

// ---------------------------------------------------------------------------------------------------
// Assembling the Mesh from the chunks (obj_assemble.cpp).
// ---------------------------------------------------------------------------------------------------
// Appends a warning: counted always, stored while fewer than max_warnings are.
inline void add_warning(ObjResult& res, std::size_t max_warnings, ObjWarning w) {
    ++res.warning_count;
    if (res.warnings.size() < max_warnings) res.warnings.push_back(std::move(w));
}

// After pass 1: sets each chunk's base (the counts before it) and returns the totals; more than kMaxCount
// elements of one kind is an Error (32-bit indices).
Result<Counts> sum_counts(std::vector<ChunkResult>& chunks, const std::string& name);

// Sizes every array of m to its final count, allocated once (large ones on 4 KiB pages, faulted in on
// `threads` threads), and returns the write pointers of pass 2.
Sinks allocate_mesh(Mesh& m, const Counts& totals, int threads);

// The one-pass path's arrays: each of m's (empty) arrays reserved for its estimated count plus a quarter
// and 64 elements (address space only: pages never written are not resident), large ones on 4 KiB pages
// as in allocate_mesh, and the pages of the estimated count itself faulted in beforehand.
void reserve_mesh(Mesh& m, const Counts& estimate);

// After pass 2: the first failed chunk's error (file order), or success.
Status first_chunk_error(const std::vector<ChunkResult>& chunks, const std::string& name);

// How one chunk's local ids map to global ones, and the state it starts with (set by the chunks before it).
struct Mapping {
    std::vector<std::int32_t> obj, grp, mtl;
    std::int32_t start_obj = -1, start_grp = -1, start_mtl = -1;
    std::uint32_t start_s = 0;
};

// The name tables merged in chunk order (= file order): objects and groups into the Mesh, usemtl names with
// the place of their first use (for the "unknown material" warning); mtllib names into res.mtllibs.
struct NameMerge {
    std::vector<Mapping> maps;
    std::vector<std::string> mtl_names;
    std::vector<std::pair<std::int64_t, std::int64_t>> mtl_first;
};
NameMerge merge_names(const std::vector<ChunkResult>& chunks, ObjResult& res);

// The OBJ text's warnings in file order into res (file names set), up to max_warnings; all counted.
void collect_warnings(std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                      ObjResult& res);

// "not an OBJ file": statements, but none of them OBJ. Else success.
Status check_is_obj(const std::vector<ChunkResult>& chunks, const std::string& name);

// Replaces the usemtl ids of `names.maps` by material indices (-1 when unknown or when MTL loading is off)
// and recomputes the chunks' start materials through them. Loads the MTL libraries (mtl.cpp) when
// opt.load_mtl; their materials go into res.mesh, their warnings into res.
Status resolve_materials(const std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                         NameMerge& names, ObjResult& res);

// Pass 3, per chunk in parallel: local ids and "inherit" states to global ones (the stateless prefix of a
// chunk only when its start state is not the default); polygons over 3 corners triangulated for real (their
// provisional fans rebuilt into rings).
void fix_up_chunks(const std::vector<ChunkResult>& chunks, const std::vector<Mapping>& maps, Mesh& m, int threads);

// The optional per-vertex colours and w values into the Mesh (a warning when only some vertices have a colour).
void merge_vertex_attributes(const std::vector<ChunkResult>& chunks, const Counts& totals, const std::string& name,
                             const ObjOptions& opt, ObjResult& res);

// ---------------------------------------------------------------------------------------------------
// MTL libraries (mtl.cpp).
// ---------------------------------------------------------------------------------------------------
// Loads the libraries of every 'mtllib' in file order, each resolved file read once, relative names against
// opt.mtl_dir; a name that is not a file is split at blanks ("\ " is a blank inside a name). Materials go to
// res.mesh.materials (a name defined again: warning, the first kept), their ids by name into mat_ids.
// A missing or unreadable library is a warning; an MTL Error (strict) is returned.
Status load_mtl_libraries(const std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                          std::unordered_map<std::string, std::int32_t>& mat_ids, ObjResult& res);

// ---------------------------------------------------------------------------------------------------
// The whole parse (obj.cpp).
// ---------------------------------------------------------------------------------------------------
Result<ObjResult> parse_buffer(const TextSource& src, const std::string& name, const ObjOptions& opt,
                               const ChunkPlan& plan);
// load_obj_file with a plan: opens PATH, reads it in chunks (plain read for empty or special files).
Result<ObjResult> load_file(const std::string& path, const ObjOptions& options, const ChunkPlan& plan);

}  // namespace facetex::obj_detail
