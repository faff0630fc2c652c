#include "test_support.hpp"

#include "facetex/sha256.hpp"

#include <catch2/catch.hpp>

#ifdef FACETEX_CLI_IN_PROCESS
#include "cli.hpp"  // facetex::cli::run_main (src/cli/cli.hpp), linked from the CLI's objects
#endif

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <memory>
#include <signal.h>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace facetex::test {

bool file_exists(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

std::optional<std::string> shared_data() {
    const char* env = std::getenv("FACETEX_SHARED_DATA");
    std::string p = env && *env ? env : FACETEX_SHARED_DATA_DEFAULT;
    if (file_exists(p + "/README.md")) return p;
    return std::nullopt;
}

bool in_ci() {
    const char* ci = std::getenv("CI");
    return ci && *ci && std::strcmp(ci, "0") != 0 && std::strcmp(ci, "false") != 0;
}

void skip_unless_ci(const std::string& what) {
    if (in_ci()) FAIL("required component missing in CI (CI is set, so this is a failure, not a skip): " << what);
    WARN("SKIP: " << what);
}

std::optional<std::string> shared_data_or_skip(const std::string& what) {
    auto p = shared_data();
    if (!p)
        skip_unless_ci(what + ": shared data not found (set FACETEX_SHARED_DATA or -DFACETEX_SHARED_DATA to "
                              "../shared/data)");
    return p;
}

std::string source_path(const std::string& rel) { return std::string(FACETEX_SOURCE_DIR) + "/" + rel; }

std::string read_text(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
}

std::string check_reference_bytes(const std::string& case_name, int w, int h, int c, const void* bytes,
                                  std::size_t size, const std::string& command) {
    // tools/determinism-matrix --golden-only runs only the tests whose names contain "golden" (ctest -R golden):
    // a golden case checked by any other test would be missing from such a leg, so it is refused here, in every
    // build, before any leg can miss it.
    const std::string test_name = Catch::getResultCapture().getCurrentTestName();
    if (test_name.find("golden") == std::string::npos)
        return "golden case " + case_name + " is checked by the test '" + test_name +
               "', whose name lacks the word golden (tools/determinism-matrix --golden-only runs ctest -R golden)";
    const std::string actual = sha256_hex(bytes, size);
    const char* upd = std::getenv("FACETEX_UPDATE_REFERENCE");
    if (upd && *upd) {
        std::ofstream f(upd, std::ios::app);
        f << case_name << '\t' << w << '\t' << h << '\t' << c << '\t' << actual << '\t' << command << '\n';
    }
    std::ifstream m(source_path("reference/manifest.tsv"));
    std::string line;
    while (std::getline(m, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> f;
        std::size_t s = 0;
        for (;;) {
            auto t = line.find('\t', s);
            f.push_back(line.substr(s, t == std::string::npos ? std::string::npos : t - s));
            if (t == std::string::npos) break;
            s = t + 1;
        }
        if (f.size() < 5 || f[0] != case_name) continue;
        std::string got = std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c);
        std::string want = f[1] + "x" + f[2] + "x" + f[3];
        if (got != want) return "reference case '" + case_name + "': shape " + got + ", manifest says " + want;
        if (f[4] != actual)
            return "reference case '" + case_name + "': SHA-256 " + actual + ", manifest says " + f[4] +
                   " (if the change is intended: tools/update-reference --reason \"...\")";
        return "";
    }
    return "reference case '" + case_name + "' is not in reference/manifest.tsv (actual " + actual +
           "; add it with tools/update-reference --reason \"...\")";
}

std::string check_reference(const std::string& case_name, const Image& img, const std::string& command) {
    return check_reference_bytes(case_name, img.width, img.height, img.channels, img.data.data(), img.data.size(),
                                 command);
}

bool under_emulator() {
#ifdef FACETEX_CLI_EMULATOR
    return true;
#else
    return false;
#endif
}

namespace {
// exe and args, behind the emulator's words in cross builds: qemu-user does not follow exec(), so the
// emulator command comes from FACETEX_CLI_EMULATOR (space-separated, defined by tests/CMakeLists.txt).
std::vector<std::string> emulated_argv(const std::string& exe, const std::vector<std::string>& args) {
    std::vector<std::string> a;
#ifdef FACETEX_CLI_EMULATOR
    {
        std::istringstream words(FACETEX_CLI_EMULATOR);
        std::string w;
        while (words >> w) a.push_back(w);
    }
#endif
    a.push_back(exe);
    a.insert(a.end(), args.begin(), args.end());
    return a;
}

// A child's command line and environment, built in the parent before fork(): the test process has threads (the
// library's pool), and after fork() in a threaded process the child may only make async-signal-safe calls until
// it execs — an allocation there can deadlock on a lock another thread held (seen under qemu-i386: the child
// spun forever before its exec).
struct ChildCommand {
    std::vector<std::string> args, env;  // argv (behind the emulator) and NAME=VALUE entries
    std::vector<char*> argv, envp;       // null-terminated pointer arrays into args and env
};
extern "C" char** environ;
// exe with args, and this process's environment with the entries NAME=VALUE set (NAME= with an empty value unsets).
ChildCommand child_command(const std::string& exe, const std::vector<std::string>& args,
                           const std::vector<std::string>& env_changes) {
    ChildCommand c;
    c.args = emulated_argv(exe, args);
    for (char** e = environ; e && *e; ++e) {
        const std::string entry = *e;
        const std::string name = entry.substr(0, entry.find('='));
        bool changed = false;
        for (const std::string& ch : env_changes) changed = changed || ch.substr(0, ch.find('=')) == name;
        if (!changed) c.env.push_back(entry);
    }
    for (const std::string& ch : env_changes)
        if (ch.find('=') != std::string::npos && ch.find('=') + 1 < ch.size()) c.env.push_back(ch);
    for (auto& a : c.args) c.argv.push_back(a.data());
    c.argv.push_back(nullptr);
    for (auto& e : c.env) c.envp.push_back(e.data());
    c.envp.push_back(nullptr);
    return c;
}

// In a forked child: stdin from /dev/null, SIGALRM after timeout_seconds, then the command; async-signal-safe
// calls only (see ChildCommand); never returns (exit 127 when the exec fails).
[[noreturn]] void exec_child(const ChildCommand& c, int timeout_seconds) {
    const int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    ::alarm(static_cast<unsigned>(timeout_seconds));
    ::execvpe(c.argv[0], c.argv.data(), c.envp.data());
    ::_exit(127);
}

// Waits for pid: its exit status, or 128 + the signal that ended it.
int wait_exit_code(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

// Runs exe (through the emulator of a cross build when `emulate`) with args, no shell, stdin /dev/null,
// capturing stdout and stderr; env entries NAME=VALUE are set (NAME= with an empty value unsets) in the
// child only.
CliResult run_process(const std::string& exe, const std::vector<std::string>& args,
                      const std::vector<std::string>& env, int timeout_seconds) {
    CliResult r;
    char out_tmpl[] = "/tmp/facetex-cli-out-XXXXXX";
    char err_tmpl[] = "/tmp/facetex-cli-err-XXXXXX";
    int out_fd = ::mkstemp(out_tmpl);
    int err_fd = ::mkstemp(err_tmpl);
    if (out_fd < 0 || err_fd < 0)
        throw std::runtime_error(std::string("run_cli: cannot create a capture file in /tmp: ") + std::strerror(errno));
    const ChildCommand cmd = child_command(exe, args, env);
    pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(out_fd, 1);
        ::dup2(err_fd, 2);
        exec_child(cmd, timeout_seconds);
    }
    r.exit_code = wait_exit_code(pid);
    ::close(out_fd);
    ::close(err_fd);
    r.out = read_text(out_tmpl);
    r.err = read_text(err_tmpl);
    ::unlink(out_tmpl);
    ::unlink(err_tmpl);
    return r;
}
}  // namespace

#ifdef FACETEX_CLI_IN_PROCESS
namespace {
// A capture file in /tmp for one in-process CLI call, open for run_main to write; text() closes it and returns
// what it holds; the destructor removes it.
class CaptureFile {
public:
    CaptureFile() {
        const int fd = ::mkstemp(path_);
        if (fd >= 0) file_ = ::fdopen(fd, "wb");
        if (!file_)
            throw std::runtime_error(std::string("run_cli: cannot create a capture file in /tmp: ") +
                                     std::strerror(errno));
    }
    ~CaptureFile() {
        if (file_) std::fclose(file_);
        ::unlink(path_);
    }
    CaptureFile(const CaptureFile&) = delete;
    CaptureFile& operator=(const CaptureFile&) = delete;
    std::FILE* file() const { return file_; }
    std::string text() {
        if (file_) std::fclose(file_);
        file_ = nullptr;
        return read_text(path_);
    }

private:
    char path_[32] = "/tmp/facetex-cli-out-XXXXXX";
    std::FILE* file_ = nullptr;
};
}  // namespace
#endif

CliResult run_cli(const std::vector<std::string>& args, int timeout_seconds) {
#ifdef FACETEX_CLI_IN_PROCESS
    // The CLI's run_main in this process (FACETEX_TEST_CLI_IN_PROCESS, tests/CMakeLists.txt): what `facetex ARGS`
    // prints (run_main writes to the capture files it is given, not to the test's stdout and stderr: a wasm
    // program under node cannot dup its standard streams) and returns, without fork or exec. No time limit
    // (nothing can interrupt it safely here: the leg's CTest --timeout is the limit); stdin stays the test's.
    (void)timeout_seconds;
    std::vector<std::string> argv = {FACETEX_CLI_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    CliResult r;
    CaptureFile out, err;
    r.exit_code = facetex::cli::run_main(argv, out.file(), err.file());
    r.out = out.text();
    r.err = err.text();
    return r;
#else
    return run_process(FACETEX_CLI_PATH, args, {}, timeout_seconds);
#endif
}

CliResult run_cli_on_terminal(const std::vector<std::string>& args, int timeout_seconds) {
    CliResult r;
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0)
        throw std::runtime_error(std::string("run_cli_on_terminal: no pseudo-terminal: ") + std::strerror(errno));
    const std::string slave_name = ::ptsname(master);
    char out_tmpl[] = "/tmp/facetex-cli-out-XXXXXX";
    const int out_fd = ::mkstemp(out_tmpl);
    if (out_fd < 0) throw std::runtime_error(std::string("run_cli_on_terminal: no capture file: ") + std::strerror(errno));
    const ChildCommand cmd = child_command(FACETEX_CLI_PATH, args, {});
    const pid_t pid = ::fork();
    if (pid == 0) {
        // A session of its own whose controlling terminal is the pseudo-terminal: stderr only.
        ::setsid();
        const int slave = ::open(slave_name.c_str(), O_RDWR);
        if (slave < 0) ::_exit(126);
        ::dup2(slave, 2);
        ::close(slave);
        ::close(master);
        ::dup2(out_fd, 1);
        exec_child(cmd, timeout_seconds);
    }
    // Read until the last holder of the slave side (the child) is gone: read() then fails with EIO.
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n > 0) r.err.append(buf, static_cast<std::size_t>(n));
        else if (n < 0 && errno == EINTR) continue;
        else break;
    }
    r.exit_code = wait_exit_code(pid);
    ::close(master);
    ::close(out_fd);
    r.out = read_text(out_tmpl);
    ::unlink(out_tmpl);
    return r;
}

CliResult run_self(const std::vector<std::string>& args, const std::vector<std::string>& env, int timeout_seconds) {
    char buf[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) throw std::runtime_error("run_self: cannot read /proc/self/exe");
    return run_process(std::string(buf, static_cast<std::size_t>(n)), args, env, timeout_seconds);
}

namespace {
void remove_tree(const std::string& path) {
    DIR* d = ::opendir(path.c_str());
    if (d) {
        while (dirent* e = ::readdir(d)) {
            std::string n = e->d_name;
            if (n == "." || n == "..") continue;
            std::string p = path + "/" + n;
            struct stat st {};
            if (::lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) remove_tree(p);
            else ::unlink(p.c_str());
        }
        ::closedir(d);
    }
    ::rmdir(path.c_str());
}
}  // namespace

TempDir::TempDir() {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl = std::string(t && *t ? t : "/tmp") + "/facetex-test-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back(0);
    // Never fall back to another path: the destructor deletes path_ recursively.
    char* p = ::mkdtemp(buf.data());
    if (!p) throw std::runtime_error("TempDir: cannot create a directory from " + tmpl + ": " + std::strerror(errno));
    path_ = p;
}

TempDir::~TempDir() {
    if (!path_.empty()) remove_tree(path_);
}

std::vector<std::string> TempDir::list() const { return list_dir(path_); }

bool same_fb(const Framebuffer& a, const Framebuffer& b) {
    return a.color.data == b.color.data && a.triangle_id == b.triangle_id &&
           std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * 4) == 0;
}

Json report_of(const std::string& dir) {
    auto j = load_json(dir + "/report.json");
    REQUIRE(j.ok());
    return *j;
}

std::vector<std::string> list_dir(const std::string& path) {
    std::vector<std::string> names;
    DIR* d = ::opendir(path.c_str());
    if (!d) return names;
    while (dirent* e = ::readdir(d)) {
        std::string n = e->d_name;
        if (n != "." && n != "..") names.push_back(n);
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());
    return names;
}

bool cli_under_emulator() {
#if defined(FACETEX_CLI_EMULATOR) || defined(FACETEX_CLI_IN_PROCESS)
    return true;
#else
    return false;
#endif
}

Mesh window_mesh(const std::vector<glm::vec2>& pts, const std::vector<std::array<Index, 3>>& tris, int W, int H,
                 float z) {
    Mesh m;
    for (const glm::vec2& p : pts)
        m.positions.emplace_back((p.x - float(W) / 2) / (float(W) / 2), (p.y - float(H) / 2) / (float(H) / 2), z);
    for (const auto& t : tris) {
        Triangle tr;
        for (int k = 0; k < 3; ++k) tr.p[k] = t[std::size_t(k)];
        m.triangles.push_back(tr);
    }
    return m;
}

const std::string& procedural_capture(int size) {
    static std::map<int, std::pair<std::unique_ptr<TempDir>, std::string>> made;
    auto it = made.find(size);
    if (it == made.end()) {
        auto dir = std::make_unique<TempDir>();
        const std::string path = dir->file("cap");
        auto r = run_cli({"--quiet", "synth", "--procedural", "--size", std::to_string(size), "-o", path});
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        it = made.emplace(size, std::make_pair(std::move(dir), path)).first;
    }
    return it->second.second;
}

}  // namespace facetex::test
