// Helpers shared by all facetex tests: shared data location, reference manifest, CLI runner, temp dirs.
#pragma once

#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#include <array>

#include <optional>
#include <string>
#include <vector>

namespace facetex::test {

// True when the suite runs in CI: the environment variable CI is set (CI=true), and not to 0 or false.
bool in_ci();
// A component the test needs is missing (shared data, facetex-gl or an EGL context, Xvfb, ...). In CI the
// test fails here (Catch2 FAIL, which ends the test case); elsewhere it warns "SKIP: what" and returns, and
// the caller returns. So CI can never pass on a skipped check.
void skip_unless_ci(const std::string& what);

// True in cross builds whose tests run the CLI under qemu-user (FACETEX_CLI_EMULATOR), or inside the test
// process (FACETEX_TEST_CLI_IN_PROCESS): a command that re-executes facetex itself (view --mesh runs facetex
// texture) cannot run there, since qemu-user does not follow exec() and in-process there is no facetex to exec.
bool cli_under_emulator();

// ../shared/data (or $FACETEX_SHARED_DATA) when it exists, else nullopt. Tests that need it call
// shared_data_or_skip(), which calls skip_unless_ci() and returns nullopt when the data is absent.
std::optional<std::string> shared_data();
std::optional<std::string> shared_data_or_skip(const std::string& what);
bool file_exists(const std::string& path);

// Path inside the source tree.
std::string source_path(const std::string& rel);

// Reference manifest (reference/manifest.tsv): case → width, height, channels, SHA-256 of the decoded pixel
// bytes (row 0 = top, channels interleaved, no padding), command. check_reference() returns an empty string
// when `img` matches the case, else a message. With FACETEX_UPDATE_REFERENCE=FILE set it also appends the
// actual row to FILE (tools/update-reference merges those rows into the manifest). Only a test whose name holds
// the word "golden" may check a case (else the message says so): tools/determinism-matrix --golden-only runs those.
std::string check_reference(const std::string& case_name, const Image& img, const std::string& command);
std::string check_reference_bytes(const std::string& case_name, int w, int h, int c, const void* bytes,
                                  std::size_t size, const std::string& command);

struct CliResult {
    int exit_code = -1;
    std::string out;
    std::string err;
};
// Runs the facetex CLI built with the tests, with the given arguments (no shell), capturing stdout/stderr:
// a child process (fork + exec of the built facetex, killed after timeout_seconds), or with
// FACETEX_TEST_CLI_IN_PROCESS (wasm32 and the matrix's other golden-only cross legs) the CLI's run_main in this
// process, its stdout and stderr into capture files, no time limit. Either way: the same bytes out, the same status.
CliResult run_cli(const std::vector<std::string>& args, int timeout_seconds = 120);
// run_cli with stderr a pseudo-terminal (isatty(2) is true in the CLI): r.err is what the terminal received
// (its line discipline turns '\n' into "\r\n"); stdout is captured as in run_cli.
CliResult run_cli_on_terminal(const std::vector<std::string>& args, int timeout_seconds = 120);
// Runs this test executable itself (through the emulator in cross builds) with args and environment
// changes NAME=VALUE (NAME= unsets), e.g. one hidden test case under CI=true.
CliResult run_self(const std::vector<std::string>& args, const std::vector<std::string>& env,
                   int timeout_seconds = 120);

// True in cross builds whose tests run under an emulator (qemu-user, FACETEX_CLI_EMULATOR): it does not
// follow exec() and cannot fork() a process that has other threads reliably.
bool under_emulator();

// A fresh directory under $TMPDIR (default /tmp), removed (recursively) on destruction. When it cannot be
// created the constructor throws std::runtime_error (the test fails with the reason); it never uses an
// existing directory.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    std::vector<std::string> list() const;  // names of the entries, sorted

private:
    std::string path_;
};

// A mesh whose vertices are given in WINDOW coordinates (pixels, origin bottom-left) of a W×H target when
// rendered with identity view and proj: x_ndc = (x − W/2)/(W/2) is exact for W a power of two and x a multiple
// of 1/512, so the snapped coordinate is exactly rne(256·x).
Mesh window_mesh(const std::vector<glm::vec2>& pts, const std::vector<std::array<Index, 3>>& tris, int W, int H,
                 float z = 0.0f);

// The directory of a `facetex synth --procedural --size SIZE` capture, made once per test process and size.
const std::string& procedural_capture(int size);

// Names of the entries of any directory, sorted (empty when it cannot be read).
std::vector<std::string> list_dir(const std::string& path);

// Whether two framebuffers are identical in every plane (colour, triangle ids, depth bits).
bool same_fb(const Framebuffer& a, const Framebuffer& b);
// The index of pixel (x, y), y counted upwards from the bottom row, in a W x H plane stored top row first.
inline std::size_t at(int W, int H, int x, int y) { return std::size_t(H - 1 - y) * std::size_t(W) + std::size_t(x); }
// DIR/report.json, parsed (REQUIREs that it parses).
Json report_of(const std::string& dir);

std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);

}  // namespace facetex::test
