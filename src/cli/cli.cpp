// Command registry, argument parsing and main() of the facetex CLI (src/cli/cli.hpp).
#include "cli.hpp"

#include "facetex/charconv.hpp"
#include "facetex/io.hpp"
#include "facetex/parallel.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <unistd.h>

namespace facetex::cli {

namespace {
// The streams of the run_main call in progress (nullptr: stdout, stderr), set and put back by run_main.
std::FILE* g_out = nullptr;
std::FILE* g_err = nullptr;

std::vector<Command>& registry() {
    static std::vector<Command> r;
    return r;
}
}  // namespace

RegisterCommand::RegisterCommand(Command c) { registry().push_back(std::move(c)); }

std::FILE* out_file() { return g_out ? g_out : stdout; }
std::FILE* err_file() { return g_err ? g_err : stderr; }

const std::vector<Command>& commands() {
    auto& r = registry();
    std::sort(r.begin(), r.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
    return r;
}

void Context::progress(const std::string& msg) const {
    if (quiet || !::isatty(::fileno(err_file()))) return;
    std::fprintf(err_file(), "\r\033[Kfacetex %s: %s", command.c_str(), msg.c_str());
    std::fflush(err_file());
}

void Context::info(const std::string& msg) const {
    if (quiet) return;
    std::fprintf(err_file(), "%s\n", msg.c_str());
}

void report_output_dir(const Context& ctx, const OutputDirOutcome& o, const std::string& out_dir) {
    for (const std::string& p : o.removed_leftovers) ctx.info("removed " + p + ", left by an interrupted run");
    if (!o.moved_aside.empty()) ctx.info("the old " + out_dir + " is now " + o.moved_aside + " (--force)");
    if (!o.carried_over.empty()) {
        std::string s;
        for (const std::string& c : o.carried_over) s += (s.empty() ? "" : ", ") + c;
        ctx.info("kept in " + out_dir + " (not written by facetex): " + s);
    }
}

int report(const Error& e) {
    std::fprintf(err_file(), "facetex: %s\n", e.to_string().c_str());
    return kExitData;
}

std::string executable_dir() {
    char self[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return "";
    self[n] = 0;
    const std::string path(self);
    return path.substr(0, path.find_last_of('/'));
}

void exec_program(const std::string& path, const std::vector<std::string>& args) {
    std::vector<std::string> v = {path};
    v.insert(v.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : v) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(path.c_str(), argv.data());
}

void out(const std::string& text) { std::fwrite(text.data(), 1, text.size(), out_file()); }

std::optional<long long> parse_int(const std::string& s) {
    long long v = 0;
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (s.empty() || r.ec != std::errc() || r.ptr != e) return std::nullopt;
    return v;
}

std::optional<double> parse_double(const std::string& s) {
    double v = 0;
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;
    auto r = facetex::real_from_chars(b, e, v);
    if (s.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return std::nullopt;
    return v;
}

std::optional<std::vector<double>> parse_double_list(const std::string& s) {
    std::vector<double> out;
    std::size_t start = 0;
    for (;;) {
        std::size_t comma = s.find(',', start);
        auto v = parse_double(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (!v) return std::nullopt;
        out.push_back(*v);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

std::optional<std::pair<int, int>> parse_size(const std::string& s) {
    auto x = s.find('x');
    if (x == std::string::npos) return std::nullopt;
    auto w = parse_int(s.substr(0, x));
    auto h = parse_int(s.substr(x + 1));
    if (!w || !h || *w < 1 || *h < 1 || *w > 65536 || *h > 65536) return std::nullopt;
    return std::make_pair(static_cast<int>(*w), static_cast<int>(*h));
}

bool Args::flag(const std::string& name) {
    bool found = false;
    for (std::size_t i = 0; i < args_.size(); ++i)
        if (!used_[i] && args_[i] == name) {
            used_[i] = true;
            found = true;
        }
    return found;
}

std::vector<std::string> Args::options(const std::string& name) {
    std::vector<std::string> vals;
    const std::string eq = name + "=";
    for (std::size_t i = 0; i < args_.size(); ++i) {
        if (used_[i]) continue;
        if (args_[i] == name) {
            if (i + 1 >= args_.size() || used_[i + 1]) throw UsageError("option " + name + " needs a value");
            used_[i] = used_[i + 1] = true;
            vals.push_back(args_[i + 1]);
            ++i;
        } else if (args_[i].compare(0, eq.size(), eq) == 0) {
            used_[i] = true;
            vals.push_back(args_[i].substr(eq.size()));
        }
    }
    return vals;
}

std::optional<std::string> Args::option(const std::string& name) {
    auto v = options(name);
    if (v.empty()) return std::nullopt;
    return v.back();
}

std::string Args::option_or(const std::string& name, const std::string& def) {
    auto v = option(name);
    return v ? *v : def;
}

std::optional<long long> Args::option_int(const std::string& name, long long lo, long long hi) {
    auto s = option(name);
    if (!s) return std::nullopt;
    auto v = parse_int(*s);
    if (!v) throw UsageError("option " + name + ": expected an integer, got '" + *s + "'");
    if (*v < lo || *v > hi)
        throw UsageError("option " + name + ": " + *s + " is outside " + std::to_string(lo) + ".." +
                         std::to_string(hi));
    return v;
}

std::optional<double> Args::option_double(const std::string& name, double lo, double hi) {
    auto s = option(name);
    if (!s) return std::nullopt;
    auto v = parse_double(*s);
    if (!v) throw UsageError("option " + name + ": expected a number, got '" + *s + "'");
    if (*v < lo || *v > hi) throw UsageError("option " + name + ": " + *s + " is out of range");
    return v;
}

std::vector<std::string> Args::positionals(std::size_t min_count, std::size_t max_count) {
    std::vector<std::string> pos;
    for (std::size_t i = 0; i < args_.size(); ++i) {
        if (used_[i]) continue;
        const std::string& a = args_[i];
        if (a.size() > 1 && a[0] == '-' && !parse_double(a)) throw UsageError("unknown option '" + a + "'");
        pos.push_back(a);
        used_[i] = true;
    }
    if (pos.size() < min_count) throw UsageError("missing argument");
    if (pos.size() > max_count) throw UsageError("unexpected argument '" + pos[max_count] + "'");
    return pos;
}

std::vector<std::string> Args::rest() {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < args_.size(); ++i) {
        if (used_[i]) continue;
        out.push_back(args_[i]);
        used_[i] = true;
    }
    return out;
}

}  // namespace facetex::cli

namespace {

using namespace facetex::cli;

void print_tool_help() {
    std::string s =
        "usage: facetex [--threads N] [--quiet] [--json] <command> [options]\n"
        "       facetex <command> --help\n"
        "       facetex --version\n\n"
        "Reference implementation: texture a 3D face mesh from three green-screen photos, bit-exact.\n\n"
        "commands:\n";
    for (const auto& c : commands()) {
        s += "  " + c.name;
        s.append(c.name.size() < 14 ? 14 - c.name.size() : 1, ' ');
        s += c.summary + "\n";
    }
    s += "\nglobal options:\n"
         "  --threads N   worker threads (default: hardware threads); outputs are identical for any N\n"
         "  --quiet       no progress or informational messages on stderr\n"
         "  --json        commands that report print one JSON document on stdout\n"
         "\nexit status: 0 ok, 1 data error, 2 usage error\n";
    out(s);
}

}  // namespace

namespace facetex::cli {

namespace {
// What one run_main call changes of the process, put back however it returns: the thread default that
// --threads sets, and the output streams (flushed first, so their bytes are all there when the caller reads them).
struct RunGuard {
    int previous_threads = -1;  // -1: not changed
    std::FILE* previous_out;
    std::FILE* previous_err;
    RunGuard(std::FILE* out, std::FILE* err) : previous_out(g_out), previous_err(g_err) {
        g_out = out;
        g_err = err;
    }
    ~RunGuard() {
        std::fflush(out_file());
        std::fflush(err_file());
        g_out = previous_out;
        g_err = previous_err;
        if (previous_threads >= 0) facetex::set_default_threads(previous_threads);
    }
    RunGuard(const RunGuard&) = delete;
    RunGuard& operator=(const RunGuard&) = delete;
};
}  // namespace

int run_main(const std::vector<std::string>& argv, std::FILE* out_stream, std::FILE* err_stream) {
    std::vector<std::string> rest;
    Context ctx;
    RunGuard guard(out_stream, err_stream);
    const int argc = int(argv.size());
    try {
        // Global options may stand anywhere; they are removed before the command sees its arguments.
        for (int i = 1; i < argc; ++i) {
            std::string a = argv[std::size_t(i)];
            if (a == "--quiet" || a == "-q") {
                ctx.quiet = true;
            } else if (a == "--json") {
                ctx.json = true;
            } else if (a == "--threads" || a.rfind("--threads=", 0) == 0) {
                std::string v;
                if (a == "--threads") {
                    if (i + 1 >= argc) throw UsageError("option --threads needs a value");
                    v = argv[std::size_t(++i)];
                } else {
                    v = a.substr(10);
                }
                auto n = parse_int(v);
                if (!n || *n < 1 || *n > 1024) throw UsageError("option --threads: expected 1..1024, got '" + v + "'");
                ctx.threads = static_cast<int>(*n);
            } else {
                rest.push_back(std::move(a));
            }
        }
    } catch (const UsageError& e) {
        std::fprintf(err_file(), "facetex: error: %s\n", e.what());
        return kExitUsage;
    }
    if (ctx.threads > 0) guard.previous_threads = facetex::set_default_threads(ctx.threads);

    if (rest.empty()) {
        print_tool_help();
        return kExitUsage;
    }
    if (rest[0] == "--help" || rest[0] == "-h" || rest[0] == "help") {
        if (rest.size() > 1) {
            rest = {rest[1], "--help"};
        } else {
            print_tool_help();
            return kExitOk;
        }
    }
    if (rest[0] == "--version" || rest[0] == "-V") {
        out(std::string("facetex ") + facetex::version() + "\n");
        return kExitOk;
    }
    const Command* cmd = nullptr;
    for (const auto& c : commands())
        if (c.name == rest[0]) cmd = &c;
    if (!cmd) {
        std::fprintf(err_file(), "facetex: error: unknown command '%s' (see 'facetex --help')\n", rest[0].c_str());
        return kExitUsage;
    }
    ctx.command = cmd->name;
    std::vector<std::string> cargs(rest.begin() + 1, rest.end());
    for (const auto& a : cargs)
        if (a == "--help" || a == "-h") {
            out(cmd->help);
            return kExitOk;
        }
    Args args(std::move(cargs));
    try {
        return cmd->run(args, ctx);
    } catch (const UsageError& e) {
        std::fprintf(err_file(), "facetex %s: error: %s\n%s", cmd->name.c_str(), e.what(),
                     ("try 'facetex " + cmd->name + " --help'\n").c_str());
        return kExitUsage;
    } catch (const std::bad_alloc&) {
        std::fprintf(err_file(), "facetex %s: error: out of memory\n", cmd->name.c_str());
        return kExitData;
    } catch (const std::exception& e) {
        std::fprintf(err_file(), "facetex %s: error: %s\n", cmd->name.c_str(), e.what());
        return kExitData;
    }
}

}  // namespace facetex::cli
