// Cursor helpers of the OBJ and MTL readers (obj_internal.hpp): skipping a statement, quoting a token for a
// message, reading names and the rest of a statement.
#include "obj_internal.hpp"

#include <cstdio>

namespace facetex::obj_detail {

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

}  // namespace facetex::obj_detail
