// The facetex command-line framework. Each command lives in its own src/cli/cmd_*.cpp and registers itself
// with a static RegisterCommand object, so adding a command never edits a central switch:
//
//   static facetex::cli::RegisterCommand reg({"image-info", "print an image's size and channels",
//       "usage: facetex image-info FILE [--json]\n...", run_image_info});
//
// Exit codes: 0 ok, 1 data error (bad input file, failed comparison), 2 usage error.
// Errors go to stderr as "facetex: FILE[:LINE[:COL]]: error: MESSAGE".
#pragma once

#include "facetex/common.hpp"
#include "facetex/io.hpp"

#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace facetex::cli {

constexpr int kExitOk = 0;
constexpr int kExitData = 1;
constexpr int kExitUsage = 2;

// Global options, parsed by main() wherever they appear on the command line.
struct Context {
    int threads = 0;     // --threads N (0 = hardware threads)
    bool quiet = false;  // --quiet: no progress, no informational output on stderr
    bool json = false;   // --json: commands that report print one JSON document on stdout
    std::string command;

    // Progress line on stderr, only when stderr is a terminal and not --quiet.
    void progress(const std::string& msg) const;
    // Informational message on stderr unless --quiet.
    void info(const std::string& msg) const;
};

// Thrown by argument parsing; main() prints it with the command's usage hint and exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Command-line arguments of one command. Options are consumed by name ("--name VALUE" or "--name=VALUE");
// finish() then rejects any option nobody asked for, and positionals() returns what is left.
class Args {
public:
    explicit Args(std::vector<std::string> args) : args_(std::move(args)), used_(args_.size(), false) {}

    bool flag(const std::string& name);                                  // --name
    std::optional<std::string> option(const std::string& name);          // --name V (last one wins)
    std::vector<std::string> options(const std::string& name);           // every --name V, in order
    std::string option_or(const std::string& name, const std::string& def);
    // Typed options; throw UsageError naming the option on malformed values or values out of [lo, hi].
    std::optional<long long> option_int(const std::string& name, long long lo, long long hi);
    std::optional<double> option_double(const std::string& name, double lo, double hi);

    // Remaining arguments after options were consumed; throws UsageError for an unknown --option or when
    // the count is outside [min_count, max_count].
    std::vector<std::string> positionals(std::size_t min_count, std::size_t max_count);
    // Every argument not consumed yet, options included, in order, unvalidated (for commands that forward
    // their arguments to another program, like `bench`).
    std::vector<std::string> rest();

private:
    std::vector<std::string> args_;
    std::vector<bool> used_;
};

// Strict number parsing for command-line values (whole string, std::from_chars).
std::optional<long long> parse_int(const std::string& s);
std::optional<double> parse_double(const std::string& s);
// "a,b,c" → doubles; nullopt on any malformed element.
std::optional<std::vector<double>> parse_double_list(const std::string& s);
// "WxH" → (W, H), each 1..65536.
std::optional<std::pair<int, int>> parse_size(const std::string& s);

struct Command {
    std::string name;
    std::string summary;  // one line for `facetex --help`
    std::string help;     // full text for `facetex NAME --help`, starting with "usage: "
    std::function<int(Args&, Context&)> run;
};

struct RegisterCommand {
    explicit RegisterCommand(Command c);
};

const std::vector<Command>& commands();

// Directory of the running facetex binary ("" when unknown): tools that live beside it (facetex-bench,
// facetex-viewer) are run from there.
std::string executable_dir();
// execv(path, [path, args...]); returns only when the exec failed (errno set).
void exec_program(const std::string& path, const std::vector<std::string>& args);

// Informational lines (unless --quiet) for what replacing an output directory did (io.hpp OutputDir):
// staging leftovers removed, the old directory moved aside by --force, foreign entries carried over.
void report_output_dir(const Context& ctx, const OutputDirOutcome& outcome, const std::string& out_dir);

// The whole command line, argv[0] first (its value is not used): global options, then the command, which
// runs here; returns the exit status (kExit*). What the CLI prints goes to `out_stream` and `err_stream`
// (nullptr: stdout, stderr), both flushed before it returns. Re-entrant, so a test program can call it many times in one process
// (tests/test_support.cpp with FACETEX_TEST_CLI_IN_PROCESS): it leaves no state behind (--threads and the
// streams are put back on return; the command registry is only read), catches every exception, and never
// exits the process. main() (src/cli/main.cpp) is this plus the huge-page re-exec.
int run_main(const std::vector<std::string>& argv, std::FILE* out_stream = nullptr,
             std::FILE* err_stream = nullptr);
// The streams of the run_main call in progress: stdout and stderr unless it was given others. Every command
// prints through these (out(), report(), Context), never to stdout or stderr by name.
std::FILE* out_file();
std::FILE* err_file();

// Prints "facetex: " + e.to_string() to stderr and returns kExitData.
int report(const Error& e);
// Writes text to stdout.
void out(const std::string& text);

}  // namespace facetex::cli
