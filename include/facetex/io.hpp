// facetex/io.hpp — whole-file reads, atomic writes, and output directories replaced whole (OutputDir).
//
// Every file facetex writes goes through write_file_atomic: the bytes go to a temporary file in the target's
// directory ("NAME.tmp-PID-N"), are flushed and fsync'ed, then renamed over the target. rename(2) within one
// file system is atomic, so a reader (or a crash, or kill -9) sees either the old file or the complete new
// one, never a prefix. The temporary is removed on every error path.
#pragma once

#include "facetex/common.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facetex {

// Reads a whole regular file. Errors name the file: missing, a directory, unreadable, larger than max_bytes.
Result<std::vector<std::uint8_t>> read_file(const std::string& path, std::uint64_t max_bytes = 1ull << 34);

// Atomically replaces `path` with `bytes` (see above).
Status write_file_atomic(const std::string& path, const void* bytes, std::size_t size);
inline Status write_file_atomic(const std::string& path, std::string_view text) {
    return write_file_atomic(path, text.data(), text.size());
}

// For executables, first thing in main(): page faults on 4 KiB pages dominate facetex's run time on
// virtual machines (48 MiB of fresh image memory costs ~0.4 s there, ~0.03 s with 2 MiB pages). glibc
// (2.35+) backs malloc with transparent huge pages when GLIBC_TUNABLES has glibc.malloc.hugetlb=1, which
// must be set before the process starts: this re-executes /proc/self/exe with it added, once. It returns
// (and the program continues unchanged) when the variable is already there, when FACETEX_NO_REEXEC is set,
// or when the exec fails. Never changes an output byte.
void reexec_with_huge_pages(int argc, char** argv);

// Creates a directory and its parents (like mkdir -p). Ok when it exists.
Status make_directories(const std::string& path);

// ---- Output directories: written whole, never deleting what facetex did not write ----
//
// A command that writes a directory (texture, synth, head) writes everything into a staging directory
// beside it, "OUTDIR.facetex-staging-PID-N" holding the staging marker OUTDIR.facetex-staging-PID-N/.facetex,
// and puts it in place only when complete. The finished OUTDIR keeps the marker, rewritten as
//     {"generator": "facetex texture", "facetex_version": "...", "files": ["figures/", "model.obj", ...]}
// (every entry the command wrote, directories with a trailing '/', sorted; the marker itself not listed).
// An existing OUTDIR is replaced only when that is safe:
//   * absent, or an empty directory: the staging directory is renamed into place;
//   * the output of the same generator (its marker, or `unmarked_files` recognising an older output): the
//     files its marker lists are replaced; every other entry in it (a user's notes, the viewer's gains.json)
//     is carried over into the new OUTDIR unchanged (hard links made before the swap, so the same inodes
//     and bytes; they stay unlisted, so they are carried again next time), then the two directories are
//     exchanged atomically (renameat2 RENAME_EXCHANGE) and the old one removed (a file system without
//     RENAME_EXCHANGE: the old one is renamed to OUTDIR.old-N first, which a kill there leaves behind, whole);
//   * anything else (entries facetex did not write, another generator's output): refused before any work
//     with "exists and holds files facetex did not write: a, b, ...; use --force to replace it (...)";
//     with `force` the old directory is renamed aside to OUTDIR.old-N (the first free N >= 1), never deleted.
// A symbolic link, a regular file or anything else that is not a directory at OUTDIR is an error, as are
// "." and ".." (and paths ending in them) and "/", which cannot be renamed.
//
// Crash safety: killed at any instant (kill -9), a run leaves the previous OUTDIR (or, with --force, the
// previous one at OUTDIR.old-N) or the complete new one, plus at most one staging directory beside it.
// The next run into the same OUTDIR (check()) removes staging directories of that OUTDIR whose writer is
// gone: named OUTDIR.facetex-staging-*, a directory, empty or holding the marker file, and not locked
// (the writer holds flock(LOCK_EX) on its staging directory while it lives). Nothing else is removed.
//
// Test hook: with FACETEX_TEST_CRASH_AT=K set, the process kills itself with SIGKILL at its K-th crash point
// (each completed write_file_atomic, and each step of stage() and commit()); with K = 0 it prints
// "facetex: crash point N: WHAT" on stderr at each instead. Never set outside tests.
inline constexpr const char* kOutputMarker = ".facetex";

struct OutputDirOptions {
    std::string generator;        // e.g. "facetex texture": written into the marker; must match to replace
    bool force = false;           // move a directory that would be refused aside to OUTDIR.old-N
    bool create_parents = false;  // create missing parent directories (at stage()); else a missing parent
                                  // is an error
    // Optional: recognises an output of this generator written before markers existed: given OUTDIR, the
    // entries (relative paths, as in a marker's "files") it wrote, or nullopt when it is not one.
    std::function<std::optional<std::vector<std::string>>(const std::string& dir)> unmarked_files;
};

// What commit() did besides writing OUTDIR, for the command's informational messages.
struct OutputDirOutcome {
    std::string moved_aside;                    // OUTDIR.old-N when force moved the old directory there
    std::vector<std::string> carried_over;      // entries (relative, '/' for directories) carried over
    std::vector<std::string> removed_leftovers; // staging directories of killed runs that check() removed
};

class OutputDir {
public:
    // Nothing happens on disk until check() or stage(). Trailing slashes of `path` are ignored.
    OutputDir(std::string path, OutputDirOptions options);
    // Removes the staging directory (and everything in it) unless commit() succeeded.
    ~OutputDir();
    OutputDir(const OutputDir&) = delete;
    OutputDir& operator=(const OutputDir&) = delete;

    // Before any work: rejects an OUTDIR that cannot or may not be replaced (see above; errors name
    // OUTDIR), removes dead staging leftovers of this OUTDIR. Calling it again re-inspects.
    Status check();
    // Runs check() if it has not run, then creates the staging directory (locked, with its marker) and,
    // with create_parents, OUTDIR's missing parents. Idempotent once it succeeded.
    Status stage();
    // The staging directory (valid after stage()) and a path inside it: every output file goes there.
    const std::string& staging_dir() const { return staging_; }
    std::string path(const std::string& rel) const { return staging_ + "/" + rel; }
    // Puts the staging directory in place as OUTDIR: re-inspects OUTDIR (it may have changed while the
    // command ran) and applies the rules above; writes the final marker first. On error OUTDIR is as it
    // was and the staging directory is removed by the destructor. A foreign entry whose name the new
    // output also uses is an error, or with force the old directory is moved aside whole.
    Status commit();
    const OutputDirOutcome& outcome() const { return outcome_; }
    const std::string& target() const { return out_; }

private:
    std::string out_, staging_;
    OutputDirOptions opt_;
    OutputDirOutcome outcome_;
    bool checked_ = false, committed_ = false;
    int lock_fd_ = -1;
};

}  // namespace facetex
