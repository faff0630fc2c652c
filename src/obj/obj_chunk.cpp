// Pass 2 of the OBJ reader (SPEC.md 1.2, 1.3): one chunk's statements into the arrays allocated at their final
// size. Indices are validated as they are read (the totals are known from pass 1); state set by an earlier
// chunk (usemtl/g/o/s) is recorded as "inherit" and names as chunk-local ids, both fixed up in pass 3.
// Polygons are stored as provisional fans and triangulated in pass 3, when every position is known.
// ChunkParser<true> is the one-pass variant (parse_chunk_appending, SPEC 1.5): the same statements into arrays
// whose sizes it keeps ahead of the writes, indices bounded by the counts so far on the fast path and by
// kMaxCount on the general one (its maxima are checked by the caller after the last chunk).
#include "obj_internal.hpp"

#include <charconv>

namespace facetex::obj_detail {

namespace {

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

// The id of name s in a chunk's table (names in first-appearance order); *added says whether it is new.
std::int32_t intern(std::vector<std::string>& names, std::unordered_map<std::string, std::int32_t>& ids,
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

template <bool kOnePass>
class ChunkParser {
public:
    // kOnePass false: pass 2 into the arrays at their final size (sinks). kOnePass true: into mesh's arrays,
    // whose sizes are kept ahead of what is written (room()), indices bounded by `totals` (kMaxCount each)
    // and their maxima noted in r.max_index.
    ChunkParser(ChunkResult& r, const Counts& totals, const Sinks& sinks, const ObjOptions& opt, Mesh* mesh = nullptr)
        : r_(r), totals_(totals), out_(sinks), opt_(opt), mesh_(mesh) {
        if constexpr (kOnePass) {
            out_ = Sinks{mesh->positions.data(), mesh->texcoords.data(), mesh->normals.data(),
                         mesh->triangles.data(), mesh->lines.data(), mesh->points.data()};
            size_ = Counts{};
            size_.v = static_cast<std::int64_t>(mesh->positions.size());
            size_.vt = static_cast<std::int64_t>(mesh->texcoords.size());
            size_.vn = static_cast<std::int64_t>(mesh->normals.size());
            size_.tris = static_cast<std::int64_t>(mesh->triangles.size());
            size_.segs = static_cast<std::int64_t>(mesh->lines.size());
            size_.points = static_cast<std::int64_t>(mesh->points.size());
        }
    }

    // Statement by statement to the chunk's end; the first error stops the chunk (r_.failed, r_.error), and
    // counts that differ from the prescan's are an internal error.
    void run();

private:
    // One statement at c_.p (not blank, not a comment): its keyword and the handler of that keyword.
    // (Inlined into run(): out of line, its call and the cursor kept in memory cost ~9M instructions on an
    // 18.5 MB mesh.)
    [[gnu::always_inline]] inline bool statement();
    // Pass 2 found exactly the elements and lines pass 1 counted?
    bool counts_agree() const;
    bool fail(std::int64_t line, std::int64_t col, std::string msg);
    bool fail(const ParseError& e);
    void warn(std::int64_t line, std::int64_t col, std::string msg);
    // Something real exporters emit but the specification does not allow: a warning, or an Error in strict.
    // `consequence` is appended to the warning ("skipped"); strict mode appends "(strict mode)" instead.
    bool tolerate(std::int64_t line, std::int64_t col, std::string msg, const char* consequence = "");
    void skip_statement() { skip_rest(c_); }

    // The common case of numbers(): separators and numbers that fast_float answers, up to a terminator on the
    // same line. Returns the count with c_.p at the terminator, or -1 (nothing changed) for anything else
    // (continuations, comments, '+', inf/nan, more than `max` numbers, ...), which numbers() then reads.
    // kTerminated: the chunk's last byte is a terminator (terminated_), so digit loops need no bounds test.
    // Inlined into numbers() (saves its call per v/vt/vn line: ~3M instructions on an 18.5 MB mesh).
    template <bool kTerminated>
    [[gnu::always_inline]] inline int fast_numbers(float* vals, int max);

    // Numbers after a keyword: at most `max` of them into vals; returns the count or -1 on error.
    int numbers(float* vals, int max, const char* kw);

    [[gnu::always_inline]] inline bool vertex();
    [[gnu::always_inline]] inline bool texcoord();
    [[gnu::always_inline]] inline bool normal();

    // kind: 0 position, 1 texcoord, 2 normal.
    // One index at c.p. Fast path: scan_index (obj_internal.hpp).
    bool index(int kind, Index& out);

    [[gnu::noinline]] bool index_general(int kind, Index& out);

    // At a separator, terminator, continuation or the end (where a corner must stop)?
    bool at_corner_end() const;
    struct Corner {
        Index p, t, n;
    };

    // The common case of 'f' (face() tries it before corners()): corners of one form (v, v/vt, v//vn or v/vt/vn) with positive
    // in-range indices, separators, a terminator on the same line. Fills fast_ and leaves c_.p at the
    // terminator; false (c_ unchanged) for anything else, which the general loop then reads, warnings included.
    // Returns the number of corners, in fast_[], or -1; at most kFastCorners (more take the general path).
    template <bool kTerminated>
    // Inlined into face(), its only caller (one call less per 'f' line).
    [[gnu::always_inline]] inline int fast_corners();
    static constexpr int kFastCorners = 32;
    Corner fast_[kFastCorners];

    // The corners of an f/l/p statement into corners_ (the general path, warnings included). Forms: bit 1 =
    // has vt, bit 2 = has vn; allow_t/allow_n say which fields the keyword takes.
    bool corners(const char* kw, bool allow_t, bool allow_n);
    // One corner at c_.p (general path: signs, relative indices, empty fields, warnings) into k; form gets
    // bit 1 for a texcoord, bit 2 for a normal. The corner must end at a separator, terminator or the end.
    bool corner(const char* kw, bool allow_t, bool allow_n, Corner& k, int& form);

    // The state fields of an element. Until the chunk's first state statement they are the Mesh defaults
    // (-1, no smoothing), and pass 3 fills that prefix only where the chunk's start state differs from them.
    void stamp(std::int32_t& m, std::int32_t& g, std::int32_t& o) const;
    // Called by every o/g/s/usemtl statement before it changes the state: ends the chunk's stateless prefix.
    void state_statement();

    [[gnu::always_inline]] inline bool face(const char* ks);

    bool line(const char* ks);
    bool point(const char* ks);

    // The argument of o/usemtl/mtllib: the rest of the statement as one name into name_, its place in
    // line:col (a recognized statement).
    bool name_statement(std::int64_t& line, std::int64_t& col);
    bool object();
    bool group();
    bool smoothing();
    bool usemtl();
    bool mtllib();
    bool unknown(const char* ks, const char* ke);

    ChunkResult& r_;
    const Counts& totals_;
    Sinks out_;
    const ObjOptions& opt_;
    Mesh* mesh_;  // kOnePass: the arrays written
    Counts size_;  // kOnePass: their sizes (v, vt, vn, tris, segs, points)

    // kOnePass: makes array v (size `size`, written through `out`) hold at least `need` elements: resized
    // to max(need, size + about 256 KiB of elements), so the default values resize writes are overwritten
    // soon after, while still in cache; out follows when the array moved (its capacity, reserved from the
    // estimate, fell short). The caller trims the arrays to the final counts after the last chunk.
    template <class T>
    [[gnu::noinline]] static void grow(std::vector<T>& v, T*& out, std::int64_t& size, std::int64_t need) {
#if defined(FACETEX_CORE_ONLY)
        // The core without an OS (SPEC.md §8.8) counts bytes, not cache misses: first up to the capacity reserved
        // from the estimate (no move), then by half again. The elements written, hence the mesh, are the same.
        const auto cap = static_cast<std::int64_t>(v.capacity());
        size = std::max(need, cap > size ? cap : size + size / 2 + 64);
#else
        const std::int64_t step = std::max<std::int64_t>(std::int64_t(256 << 10) / std::int64_t(sizeof(T)), 1);
        size = std::max(need, size + step);
#endif
        v.resize(static_cast<std::size_t>(size));
        out = v.data();
    }
    Cursor c_{};
    std::int32_t mtl_ = kInherit, grp_ = kInherit, obj_ = kInherit;
    std::uint32_t s_ = kInheritS;
    bool stateful_ = false;   // a state statement was seen in this chunk (stamp() writes mtl_/grp_/obj_/s_)
    bool terminated_ = false;  // the chunk ends with a terminator (every chunk but possibly the text's last)
    std::vector<Corner> corners_;
    std::vector<std::string> names_;
    std::string name_;
    std::unordered_map<std::string, std::int32_t> obj_ids_, grp_ids_, mtl_ids_;
};

template <bool kOnePass>
void ChunkParser<kOnePass>::run() {
    Cursor& c = c_;
    c = Cursor{r_.begin, r_.end, r_.begin, r_.base.lines + 1};
    terminated_ = r_.end > r_.begin && is_term(r_.end[-1]);
    while (c.p < c.end) {
        skip_seps(c);
        if (c.p >= c.end) break;
        const char ch = *c.p;
        if (is_term(ch) || ch == '#') {
            end_stmt(c);
            continue;
        }
        if (!statement()) {
            r_.failed = true;
            return;
        }
    }
    if (!stateful_) {
        r_.prefix_tris = r_.done.tris;
        r_.prefix_segs = r_.done.segs;
        r_.prefix_points = r_.done.points;
    }
    if (kOnePass) {
        r_.count = r_.done;
        r_.count.lines = c.line - r_.base.lines - 1;
    } else if (!counts_agree()) {
        fail(c.line, 0, "internal error: prescan and parse disagree (please report this file)");
        r_.failed = true;
    }
}

template <bool kOnePass>
inline bool ChunkParser<kOnePass>::statement() {
    Cursor& c = c_;
    const char* ks = c.p;
    // The keywords of nearly every line, told by their first two or three bytes (a separator after them ends
    // the token, as token_end would find).
    if (c.end - ks >= 3) {
        if (ks[0] == 'v') {
            if (is_sep(ks[1])) {
                c.p = ks + 1;
                return vertex();
            }
            if (is_sep(ks[2]) && (ks[1] == 't' || ks[1] == 'n')) {
                c.p = ks + 2;
                return ks[1] == 't' ? texcoord() : normal();
            }
        } else if (ks[0] == 'f' && is_sep(ks[1])) {
            c.p = ks + 1;
            return face(ks);
        }
    }
    const char* ke = token_end(c);
    c.p = ke;
    const std::string_view k(ks, static_cast<std::size_t>(ke - ks));
    if (k == "v") return vertex();
    if (k == "vt") return texcoord();
    if (k == "vn") return normal();
    if (k == "f") return face(ks);
    if (k == "l") return line(ks);
    if (k == "p") return point(ks);
    if (k == "o") return object();
    if (k == "g") return group();
    if (k == "s") return smoothing();
    if (k == "usemtl") return usemtl();
    if (k == "mtllib") return mtllib();
    return unknown(ks, ke);
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::counts_agree() const {
    return !(r_.done.tris != r_.count.tris || r_.done.v != r_.count.v || r_.done.vt != r_.count.vt ||
             r_.done.vn != r_.count.vn || r_.done.segs != r_.count.segs || r_.done.points != r_.count.points ||
             c_.line != r_.base.lines + r_.count.lines + 1);
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::fail(std::int64_t line, std::int64_t col, std::string msg) {
    r_.error = ParseError{line, col, std::move(msg)};
    return false;
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::fail(const ParseError& e) {
    r_.error = e;
    return false;
}

template <bool kOnePass>
void ChunkParser<kOnePass>::warn(std::int64_t line, std::int64_t col, std::string msg) {
    ++r_.warning_count;
    if (r_.warnings.size() < opt_.max_warnings) r_.warnings.push_back(ObjWarning{"", line, col, std::move(msg)});
}

// Something real exporters emit but the specification does not allow: a warning, or an Error in strict.
// `consequence` is appended to the warning ("skipped"); strict mode appends "(strict mode)" instead.
template <bool kOnePass>
bool ChunkParser<kOnePass>::tolerate(std::int64_t line, std::int64_t col, std::string msg, const char* consequence) {
    if (opt_.strict) return fail(line, col, std::move(msg) + " (strict mode)");
    warn(line, col, std::move(msg) + consequence);
    return true;
}

// The common case of numbers(): separators and numbers that fast_float answers, up to a terminator on the
// same line. Returns the count with c_.p at the terminator, or -1 (nothing changed) for anything else
// (continuations, comments, '+', inf/nan, more than `max` numbers, ...), which numbers() then reads.
template <bool kOnePass>
template <bool kTerminated>
inline int ChunkParser<kOnePass>::fast_numbers(float* vals, int max) {
    const char* q = c_.p;
    const char* e = c_.end;
    int n = 0;
    for (;;) {
        while ((kTerminated || q < e) && is_sep(*q)) ++q;
        if (!kTerminated && q >= e) return -1;
        if (is_term(*q)) break;
        if (n == max) return -1;
        const char* stop = nullptr;
        if (!fast_float_impl<kTerminated>(q, e, vals[n], stop) || (!kTerminated && stop >= e) ||
            !(is_sep(*stop) || is_term(*stop)))
            return -1;
        ++n;
        q = stop;
    }
    c_.p = q;
    return n;
}

// Numbers after a keyword: at most `max` of them into vals; returns the count or -1 on error.
template <bool kOnePass>
int ChunkParser<kOnePass>::numbers(float* vals, int max, const char* kw) {
    if (const int fast = terminated_ ? fast_numbers<true>(vals, max) : fast_numbers<false>(vals, max); fast >= 0)
        return fast;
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

template <bool kOnePass>
inline bool ChunkParser<kOnePass>::vertex() {
    float v[7];
    const std::int64_t line = c_.line;
    const int n = numbers(v, 7, "v");
    if (n < 0) return false;
    if (n != 3 && n != 4 && n != 6 && n != 7)
        return fail(line, col_of(c_, c_.p), "expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z w r g b) numbers after 'v', found " + std::to_string(n));
    const std::int64_t i = r_.done.v++;
    if (kOnePass && r_.base.v + i >= size_.v) grow(mesh_->positions, out_.pos, size_.v, r_.base.v + i + 1);
    out_.pos[r_.base.v + i] = glm::vec3(v[0], v[1], v[2]);
    const bool has_w = n == 4 || n == 7;
    const bool has_c = n >= 6;
    if (has_w) {
        // (One pass: the chunk's vertex count is not known yet; the vector grows, and the entries past its
        // end are the default 1 that merge_vertex_attributes gives them.)
        if (kOnePass && r_.w.size() <= static_cast<std::size_t>(i)) r_.w.resize(static_cast<std::size_t>(i) + 1, 1.0f);
        if (!kOnePass && r_.w.empty()) r_.w.assign(static_cast<std::size_t>(r_.count.v), 1.0f);
        r_.w[static_cast<std::size_t>(i)] = v[3];
        ++r_.weighted;
    }
    if (has_c) {
        if (kOnePass && r_.colors.size() <= static_cast<std::size_t>(i))
            r_.colors.resize(static_cast<std::size_t>(i) + 1, glm::vec3(1.0f));
        if (!kOnePass && r_.colors.empty()) r_.colors.assign(static_cast<std::size_t>(r_.count.v), glm::vec3(1.0f));
        const int o = has_w ? 4 : 3;
        r_.colors[static_cast<std::size_t>(i)] = glm::vec3(v[o], v[o + 1], v[o + 2]);
        ++r_.colored;
    }
    ++r_.recognized;
    end_stmt(c_);
    return true;
}

template <bool kOnePass>
inline bool ChunkParser<kOnePass>::texcoord() {
    float v[3] = {0.0f, 0.0f, 0.0f};
    const std::int64_t line = c_.line;
    const int n = numbers(v, 3, "vt");
    if (n < 0) return false;
    if (n < 1) return fail(line, col_of(c_, c_.p), "expected 1 to 3 numbers (u [v [w]]) after 'vt', found 0");
    const std::int64_t at = r_.base.vt + r_.done.vt++;
    if (kOnePass && at >= size_.vt) grow(mesh_->texcoords, out_.tex, size_.vt, at + 1);
    out_.tex[at] = glm::vec3(v[0], n > 1 ? v[1] : 0.0f, n > 2 ? v[2] : 0.0f);
    ++r_.recognized;
    end_stmt(c_);
    return true;
}

template <bool kOnePass>
inline bool ChunkParser<kOnePass>::normal() {
    float v[3];
    const std::int64_t line = c_.line;
    const int n = numbers(v, 3, "vn");
    if (n < 0) return false;
    if (n != 3) return fail(line, col_of(c_, c_.p), "expected 3 numbers (x y z) after 'vn', found " + std::to_string(n));
    const std::int64_t at = r_.base.vn + r_.done.vn++;
    if (kOnePass && at >= size_.vn) grow(mesh_->normals, out_.nrm, size_.vn, at + 1);
    out_.nrm[at] = glm::vec3(v[0], v[1], v[2]);
    ++r_.recognized;
    end_stmt(c_);
    return true;
}

// kind: 0 position, 1 texcoord, 2 normal.
// One index at c.p. Fast path: scan_index (obj_internal.hpp).
template <bool kOnePass>
bool ChunkParser<kOnePass>::index(int kind, Index& out) {
    const std::int64_t total = kind == 0 ? totals_.v : kind == 1 ? totals_.vt : totals_.vn;
    if (!scan_index(c_.p, c_.end, static_cast<std::uint64_t>(total), out) && !index_general(kind, out)) return false;
    if (kOnePass) r_.max_index[kind] = std::max(r_.max_index[kind], std::uint64_t(out) + 1);
    return true;
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::index_general(int kind, Index& out) {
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
template <bool kOnePass>
bool ChunkParser<kOnePass>::at_corner_end() const {
    return c_.p >= c_.end || is_sep(*c_.p) || is_term(*c_.p) || at_continuation(c_.p, c_.end);
}

// The common case of corners() for 'f': corners of one form (v, v/vt, v//vn or v/vt/vn) with positive
// in-range indices, separators, a terminator on the same line. Fills fast_ and leaves c_.p at the
// terminator; false (c_ unchanged) for anything else, which the general loop then reads, warnings included.
template <bool kOnePass>
template <bool kTerminated>
inline int ChunkParser<kOnePass>::fast_corners() {
    int nc = 0;
    const char* q = c_.p;
    const char* const e = c_.end;
    // The bounds: the final counts, or in one pass the counts so far (every one of those indices is valid
    // whatever follows; a forward reference takes the general path, which notes the index for the check
    // after the last chunk).
    const auto tv = static_cast<std::uint64_t>(kOnePass ? r_.base.v + r_.done.v : totals_.v),
               tt = static_cast<std::uint64_t>(kOnePass ? r_.base.vt + r_.done.vt : totals_.vt),
               tn = static_cast<std::uint64_t>(kOnePass ? r_.base.vn + r_.done.vn : totals_.vn);
    int first_form = -1;
    for (;;) {
        while ((kTerminated || q < e) && is_sep(*q)) ++q;
        if (!kTerminated && q >= e) return -1;
        if (is_term(*q)) break;
        if (nc == kFastCorners) return -1;
        Corner& k = fast_[nc];
        k.t = kNoIndex;
        k.n = kNoIndex;
        int form = 0;
        if (!scan_index<kTerminated>(q, e, tv, k.p)) return -1;
        if ((kTerminated || q < e) && *q == '/') {
            ++q;
            if ((kTerminated || q < e) && *q != '/') {
                if (!scan_index<kTerminated>(q, e, tt, k.t)) return -1;
                form = 1;
            }
            if ((kTerminated || q < e) && *q == '/') {
                ++q;
                if (!scan_index<kTerminated>(q, e, tn, k.n)) return -1;
                form |= 2;
            }
        }
        if ((!kTerminated && q >= e) || !(is_sep(*q) || is_term(*q))) return -1;
        if (form != first_form) {
            if (first_form >= 0) return -1;
            first_form = form;
        }
        ++nc;
    }
    c_.p = q;
    return nc;
}

// The corners of an f/l/p statement into corners_. Forms: bit 1 = has vt, bit 2 = has vn; allow_t/allow_n
// say which fields the keyword takes.
template <bool kOnePass>
bool ChunkParser<kOnePass>::corners(const char* kw, bool allow_t, bool allow_n) {
    corners_.clear();
    int first_form = -1;
    bool mixed_warned = false;
    for (;;) {
        skip_seps(c_);
        if (at_stmt_end(c_)) return true;
        const char* cs = c_.p;
        Corner k{0, kNoIndex, kNoIndex};
        int form = 0;
        if (!corner(kw, allow_t, allow_n, k, form)) return false;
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::corner(const char* kw, bool allow_t, bool allow_n, Corner& k, int& form) {
    const char* cs = c_.p;
    if (!index(0, k.p)) return false;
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
    return true;
}

template <bool kOnePass>
void ChunkParser<kOnePass>::stamp(std::int32_t& m, std::int32_t& g, std::int32_t& o) const {
    m = stateful_ ? mtl_ : -1;
    g = stateful_ ? grp_ : -1;
    o = stateful_ ? obj_ : -1;
}

template <bool kOnePass>
void ChunkParser<kOnePass>::state_statement() {
    if (stateful_) return;
    stateful_ = true;
    r_.prefix_tris = r_.done.tris;
    r_.prefix_segs = r_.done.segs;
    r_.prefix_points = r_.done.points;
}

template <bool kOnePass>
inline bool ChunkParser<kOnePass>::face(const char* ks) {
    const std::int64_t line = c_.line, col = col_of(c_, ks);
    const int nf = terminated_ ? fast_corners<true>() : fast_corners<false>();
    if (nf < 0 && !corners("f", true, true)) return false;
    const Corner* const cs = nf >= 0 ? fast_ : corners_.data();
    ++r_.recognized;
    const std::size_t n = nf >= 0 ? static_cast<std::size_t>(nf) : corners_.size();
    if (n < 3) {
        if (!tolerate(line, col, "face with " + std::to_string(n) + " corner" + (n == 1 ? "" : "s") +
                                     " (at least 3 needed)", " skipped"))
            return false;
        end_stmt(c_);
        return true;
    }
    if (!kOnePass && r_.done.tris + std::int64_t(n - 2) > r_.count.tris)
        return fail(line, col, "internal error: prescan and parse disagree (please report this file)");
    const std::uint32_t poly = static_cast<std::uint32_t>(r_.base.faces + r_.done.faces++);
    if (kOnePass && r_.base.tris + r_.done.tris + std::int64_t(n - 2) > size_.tris)
        grow(mesh_->triangles, out_.tris, size_.tris, r_.base.tris + r_.done.tris + std::int64_t(n - 2));
    Triangle* t = out_.tris + r_.base.tris + r_.done.tris;
    auto put = [&](int a, int b, int cc) {
        const Corner* k[3] = {cs + a, cs + b, cs + cc};
        for (int j = 0; j < 3; ++j) {
            t->p[j] = k[j]->p;
            t->t[j] = k[j]->t;
            t->n[j] = k[j]->n;
        }
        stamp(t->material, t->group, t->object);
        t->polygon = poly;
        t->smoothing = stateful_ ? s_ : 0u;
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::line(const char* ks) {
    const std::int64_t lno = c_.line, col = col_of(c_, ks);
    if (!corners("l", true, false)) return false;
    ++r_.recognized;
    const std::size_t n = corners_.size();
    if (n < 2) {
        if (!tolerate(lno, col, "line with " + std::to_string(n) + " vertices (at least 2 needed)", " skipped")) return false;
        end_stmt(c_);
        return true;
    }
    if (!kOnePass && r_.done.segs + std::int64_t(n - 1) > r_.count.segs)
        return fail(lno, col, "internal error: prescan and parse disagree (please report this file)");
    const std::uint32_t el = static_cast<std::uint32_t>(r_.base.lelems + r_.done.lelems++);
    if (kOnePass && r_.base.segs + r_.done.segs + std::int64_t(n - 1) > size_.segs)
        grow(mesh_->lines, out_.segs, size_.segs, r_.base.segs + r_.done.segs + std::int64_t(n - 1));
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::point(const char* ks) {
    const std::int64_t lno = c_.line, col = col_of(c_, ks);
    if (!corners("p", false, false)) return false;
    ++r_.recognized;
    const std::size_t n = corners_.size();
    if (n < 1) {
        if (!tolerate(lno, col, "point statement without vertices", " skipped")) return false;
        end_stmt(c_);
        return true;
    }
    if (!kOnePass && r_.done.points + std::int64_t(n) > r_.count.points)
        return fail(lno, col, "internal error: prescan and parse disagree (please report this file)");
    const std::uint32_t el = static_cast<std::uint32_t>(r_.base.pelems + r_.done.pelems++);
    if (kOnePass && r_.base.points + r_.done.points + std::int64_t(n) > size_.points)
        grow(mesh_->points, out_.pts, size_.points, r_.base.points + r_.done.points + std::int64_t(n));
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::name_statement(std::int64_t& line, std::int64_t& col) {
    skip_seps(c_);
    line = c_.line;
    col = col_of(c_, c_.p);
    ParseError e;
    if (!read_rest(c_, name_, e)) return fail(e);
    ++r_.recognized;
    return true;
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::object() {
    state_statement();
    std::int64_t line = 0, col = 0;
    if (!name_statement(line, col)) return false;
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::group() {
    state_statement();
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::smoothing() {
    state_statement();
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

template <bool kOnePass>
bool ChunkParser<kOnePass>::usemtl() {
    state_statement();
    std::int64_t line = 0, col = 0;
    if (!name_statement(line, col)) return false;
    if (name_.empty() && opt_.strict) return fail(line, col, "'usemtl' without a material name (strict mode)");
    bool added = false;
    mtl_ = intern(r_.mtls, mtl_ids_, name_, &added);
    if (added) r_.mtl_pos.emplace_back(line, col);
    r_.end_mtl = mtl_;
    end_stmt(c_);
    return true;
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::mtllib() {
    std::int64_t line = 0, col = 0;
    if (!name_statement(line, col)) return false;
    if (name_.empty()) {
        if (!tolerate(line, col, "'mtllib' without a file name", " ignored")) return false;
    } else {
        r_.mtllibs.emplace_back(name_, line);
    }
    end_stmt(c_);
    return true;
}

template <bool kOnePass>
bool ChunkParser<kOnePass>::unknown(const char* ks, const char* ke) {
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

}  // namespace

void parse_chunk(ChunkResult& r, const Counts& totals, const Sinks& sinks, const ObjOptions& opt) {
    ChunkParser<false>(r, totals, sinks, opt).run();
}

void parse_chunk_appending(ChunkResult& r, Mesh& m, const ObjOptions& opt) {
    Counts bound;
    bound.v = bound.vt = bound.vn = kMaxCount;
    ChunkParser<true>(r, bound, Sinks{}, opt, &m).run();
}

}  // namespace facetex::obj_detail
