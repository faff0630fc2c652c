// JSON reader and writer (facetex/json.hpp).
#include "facetex/charconv.hpp"
#include "facetex/json.hpp"

#include "facetex/io.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

namespace facetex {

const Json* Json::find(std::string_view key) const {
    if (type_ != Type::Object) return nullptr;
    for (const auto& m : obj_)
        if (m.first == key) return &m.second;
    return nullptr;
}

Json& Json::push(Json v) {
    arr_.push_back(std::move(v));
    return arr_.back();
}

Json& Json::set(std::string key, Json v) {
    for (auto& m : obj_)
        if (m.first == key) {
            m.second = std::move(v);
            return m.second;
        }
    obj_.emplace_back(std::move(key), std::move(v));
    return obj_.back().second;
}

std::string json_number(double d) {
    if (!std::isfinite(d)) return "null";
    if (d == 0.0) return std::signbit(d) ? "-0" : "0";
    char buf[64];
    auto r = facetex::real_to_chars(buf, buf + sizeof buf, d);
    return std::string(buf, r.ptr);
}

std::string json_quote(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 2);
    out += '"';
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            default:
                if (c < 0x20) {
                    char b[8];
                    std::snprintf(b, sizeof b, "\\u%04x", c);
                    out += b;
                } else {
                    out += static_cast<char>(c);
                }
        }
    }
    out += '"';
    return out;
}

void Json::dump_to(std::string& out, int indent, int depth) const {
    auto newline = [&](int d) {
        if (indent < 0) return;
        out += '\n';
        out.append(static_cast<std::size_t>(indent * d), ' ');
    };
    switch (type_) {
        case Type::Null: out += "null"; break;
        case Type::Bool: out += bool_ ? "true" : "false"; break;
        case Type::Number: out += json_number(num_); break;
        case Type::String: out += json_quote(str_); break;
        case Type::Array:
            if (arr_.empty()) { out += "[]"; break; }
            out += '[';
            for (std::size_t i = 0; i < arr_.size(); ++i) {
                if (i) out += ',';
                newline(depth + 1);
                arr_[i].dump_to(out, indent, depth + 1);
            }
            newline(depth);
            out += ']';
            break;
        case Type::Object:
            if (obj_.empty()) { out += "{}"; break; }
            out += '{';
            for (std::size_t i = 0; i < obj_.size(); ++i) {
                if (i) out += ',';
                newline(depth + 1);
                out += json_quote(obj_[i].first);
                out += indent < 0 ? ":" : ": ";
                obj_[i].second.dump_to(out, indent, depth + 1);
            }
            newline(depth);
            out += '}';
            break;
    }
}

std::string Json::dump(int indent) const {
    std::string s;
    dump_to(s, indent, 0);
    return s;
}

namespace {

class Parser {
public:
    Parser(std::string_view t, const std::string& n) : text_(t), name_(n) {}

    Result<Json> run() {
        skip_ws();
        Json v;
        if (!value(v, 0)) return err_;
        skip_ws();
        if (pos_ != text_.size()) return fail("unexpected text after the JSON value");
        return v;
    }

private:
    std::string_view text_;
    const std::string& name_;
    std::size_t pos_ = 0;
    std::int64_t line_ = 1;
    std::size_t line_start_ = 0;
    Error err_;

    std::int64_t col() const { return static_cast<std::int64_t>(pos_ - line_start_) + 1; }

    Error fail(const std::string& msg) {
        err_ = Error(name_, line_, col(), msg);
        return err_;
    }

    void skip_ws() {
        while (pos_ < text_.size()) {
            char c = text_[pos_];
            if (c == '\n') {
                ++pos_;
                ++line_;
                line_start_ = pos_;
            } else if (c == ' ' || c == '\t' || c == '\r') {
                ++pos_;
            } else {
                break;
            }
        }
    }

    bool literal(const char* word) {
        std::size_t n = std::strlen(word);
        if (text_.substr(pos_, n) != word) {
            fail(std::string("expected '") + word + "'");
            return false;
        }
        pos_ += n;
        return true;
    }

    static void append_utf8(std::string& s, std::uint32_t cp) {
        if (cp < 0x80) {
            s += static_cast<char>(cp);
        } else if (cp < 0x800) {
            s += static_cast<char>(0xC0 | (cp >> 6));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            s += static_cast<char>(0xE0 | (cp >> 12));
            s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            s += static_cast<char>(0xF0 | (cp >> 18));
            s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
            s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        }
    }

    bool hex4(std::uint32_t& v) {
        if (pos_ + 4 > text_.size()) { fail("truncated \\u escape"); return false; }
        v = 0;
        for (int i = 0; i < 4; ++i) {
            char c = text_[pos_++];
            v <<= 4;
            if (c >= '0' && c <= '9') v |= std::uint32_t(c - '0');
            else if (c >= 'a' && c <= 'f') v |= std::uint32_t(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F') v |= std::uint32_t(c - 'A' + 10);
            else { --pos_; fail("expected a hex digit in \\u escape"); return false; }
        }
        return true;
    }

    bool string(std::string& out) {
        ++pos_;  // opening quote
        for (;;) {
            if (pos_ >= text_.size()) { fail("unterminated string"); return false; }
            char c = text_[pos_];
            if (c == '"') { ++pos_; return true; }
            if (static_cast<unsigned char>(c) < 0x20) { fail("control character in string"); return false; }
            if (c != '\\') { out += c; ++pos_; continue; }
            ++pos_;
            if (pos_ >= text_.size()) { fail("unterminated escape"); return false; }
            char e = text_[pos_++];
            switch (e) {
                case '"': out += '"'; break;
                case '\\': out += '\\'; break;
                case '/': out += '/'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'u': {
                    std::uint32_t cp;
                    if (!hex4(cp)) return false;
                    if (cp >= 0xD800 && cp < 0xDC00) {
                        std::uint32_t lo;
                        if (text_.substr(pos_, 2) != "\\u") { fail("unpaired surrogate"); return false; }
                        pos_ += 2;
                        if (!hex4(lo)) return false;
                        if (lo < 0xDC00 || lo >= 0xE000) { fail("invalid low surrogate"); return false; }
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    } else if (cp >= 0xDC00 && cp < 0xE000) {
                        fail("unpaired surrogate");
                        return false;
                    }
                    append_utf8(out, cp);
                    break;
                }
                default: --pos_; fail("invalid escape"); return false;
            }
        }
    }

    bool number(Json& out) {
        std::size_t start = pos_;
        if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
        auto digits = [&]() {
            std::size_t s = pos_;
            while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
            return pos_ - s;
        };
        std::size_t int_start = pos_;
        if (digits() == 0) { fail("expected a number"); return false; }
        if (text_[int_start] == '0' && pos_ - int_start > 1) {
            pos_ = int_start;
            fail("leading zeros are not allowed");
            return false;
        }
        if (pos_ < text_.size() && text_[pos_] == '.') {
            ++pos_;
            if (digits() == 0) { fail("expected digits after '.'"); return false; }
        }
        if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
            ++pos_;
            if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
            if (digits() == 0) { fail("expected digits in exponent"); return false; }
        }
        double d = 0;
        auto r = facetex::real_from_chars(text_.data() + start, text_.data() + pos_, d);
        if (r.ec != std::errc() || !std::isfinite(d)) {
            pos_ = start;
            fail("number out of range");
            return false;
        }
        out = Json::number(d);
        return true;
    }

    bool value(Json& out, int depth) {
        if (depth > 256) { fail("nesting deeper than 256"); return false; }
        if (pos_ >= text_.size()) { fail("unexpected end of input, expected a value"); return false; }
        std::int64_t l = line_, c = col();
        char ch = text_[pos_];
        bool ok = true;
        if (ch == '{') {
            out = Json::object();
            ++pos_;
            skip_ws();
            if (pos_ < text_.size() && text_[pos_] == '}') {
                ++pos_;
            } else {
                for (;;) {
                    skip_ws();
                    if (pos_ >= text_.size() || text_[pos_] != '"') { fail("expected a string key"); return false; }
                    std::string key;
                    std::int64_t kl = line_, kc = col();
                    if (!string(key)) return false;
                    if (out.find(key)) {
                        err_ = Error(name_, kl, kc, "duplicate key \"" + key + "\"");
                        return false;
                    }
                    skip_ws();
                    if (pos_ >= text_.size() || text_[pos_] != ':') { fail("expected ':'"); return false; }
                    ++pos_;
                    skip_ws();
                    Json v;
                    if (!value(v, depth + 1)) return false;
                    out.set(std::move(key), std::move(v));
                    skip_ws();
                    if (pos_ < text_.size() && text_[pos_] == ',') { ++pos_; continue; }
                    if (pos_ < text_.size() && text_[pos_] == '}') { ++pos_; break; }
                    fail("expected ',' or '}'");
                    return false;
                }
            }
        } else if (ch == '[') {
            out = Json::array();
            ++pos_;
            skip_ws();
            if (pos_ < text_.size() && text_[pos_] == ']') {
                ++pos_;
            } else {
                for (;;) {
                    skip_ws();
                    Json v;
                    if (!value(v, depth + 1)) return false;
                    out.push(std::move(v));
                    skip_ws();
                    if (pos_ < text_.size() && text_[pos_] == ',') { ++pos_; continue; }
                    if (pos_ < text_.size() && text_[pos_] == ']') { ++pos_; break; }
                    fail("expected ',' or ']'");
                    return false;
                }
            }
        } else if (ch == '"') {
            std::string s;
            ok = string(s);
            out = Json::string(std::move(s));
        } else if (ch == 't') {
            ok = literal("true");
            out = Json::boolean(true);
        } else if (ch == 'f') {
            ok = literal("false");
            out = Json::boolean(false);
        } else if (ch == 'n') {
            ok = literal("null");
            out = Json::null();
        } else if (ch == '-' || (ch >= '0' && ch <= '9')) {
            ok = number(out);
        } else {
            fail("expected a value");
            return false;
        }
        out.line = l;
        out.column = c;
        return ok;
    }
};

}  // namespace

Result<Json> parse_json(std::string_view text, const std::string& name) {
    if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
        static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
        text.remove_prefix(3);
    return Parser(text, name).run();
}

Result<Json> load_json(const std::string& path) {
    auto bytes = read_file(path, 1ull << 28);
    if (!bytes) return bytes.error();
    return parse_json(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()), path);
}

}  // namespace facetex
