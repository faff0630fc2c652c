// MTL reader (SPEC.md 1.5) and the loading of an OBJ file's material libraries.
#include "obj_internal.hpp"

#include "facetex/charconv.hpp"
#include "facetex/io.hpp"
#include "facetex/path.hpp"

#include <algorithm>
#include <charconv>

namespace facetex {

using namespace obj_detail;

namespace {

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

// How one MTL statement ended: read, malformed (pe says why; the caller warns or fails by mode), or an Error
// that ends the file (strict mode).
enum class StatementResult { ok, malformed, fatal };

// One statement of the current material m after its keyword k (at line:col): colours (Ka Kd Ks Ke Tf: 1 or 3
// numbers, or spectral/xyz text kept), scalars (Ns Ni d Tr), illum, texture maps, anything else kept as text.
StatementResult material_statement(Cursor& c, const std::string& k, std::int64_t line, std::int64_t col, Material& m,
                                   const std::string& name, bool strict, std::vector<ObjWarning>* warnings,
                                   std::string& rest, ParseError& pe, Error& fatal) {
    auto warn = [&](std::int64_t l, std::int64_t cl, std::string msg) {
        if (warnings) warnings->push_back(ObjWarning{name, l, cl, std::move(msg)});
    };
    bool ok = true;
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
                if (strict) {
                    fatal = Error(name, line, col, "unknown MTL statement '" + k + "' (strict mode)");
                    return StatementResult::fatal;
                }
                warn(line, col, "unknown MTL statement '" + k + "' kept as text");
            }
        }
    }
    return ok ? StatementResult::ok : StatementResult::malformed;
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
            Error fatal;
            const StatementResult r =
                material_statement(c, k, line, col, mats.back(), name, strict, warnings, rest, pe, fatal);
            if (r == StatementResult::fatal) return fatal;
            ok = r == StatementResult::ok;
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
                auto r = facetex::real_from_chars(tok[t].data(), tok[t].data() + tok[t].size(), f);
                if (r.ec != std::errc() || r.ptr != tok[t].data() + tok[t].size()) break;
            }
            ++t;
        }
    }
    if (t >= tok.size()) return "";
    return text.substr(starts[t]);
}

namespace obj_detail {

namespace {

// The files one 'mtllib' statement names: the whole text when it names a file, else its blank-separated names
// ("\ " is a blank inside a name).
std::vector<std::string> mtllib_files(const std::string& t, const std::string& mtl_dir) {
    std::vector<std::string> files;
    if (file_exists(join_path(mtl_dir, t))) {
        files.push_back(t);
        return files;
    }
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
    return files;
}

}  // namespace

Status load_mtl_libraries(const std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                          std::unordered_map<std::string, std::int32_t>& mat_ids, ObjResult& res) {
    Mesh& m = res.mesh;
    auto warn = [&](ObjWarning w) { add_warning(res, opt.max_warnings, std::move(w)); };
    std::vector<std::string> loaded;
    for (auto& ch : chunks)
        for (auto& lib : ch.mtllibs) {
            for (auto& f : mtllib_files(lib.first, opt.mtl_dir)) {
                const std::string path = join_path(opt.mtl_dir, f);
                if (std::find(loaded.begin(), loaded.end(), path) != loaded.end()) continue;
                loaded.push_back(path);
                if (!file_exists(path)) {
                    warn(ObjWarning{name, lib.second, 0, "material library '" + f + "' not found (" + path +
                                                             "); its materials are missing"});
                    continue;
                }
                auto bytes = read_file(path);
                if (!bytes) {
                    warn(ObjWarning{name, lib.second, 0, "material library: " + bytes.error().to_string()});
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
    return Status::success();
}

}  // namespace obj_detail

}  // namespace facetex
