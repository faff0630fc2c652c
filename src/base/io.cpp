// Whole-file reads, atomic writes and output directories (facetex/io.hpp).
#include "facetex/io.hpp"

#include "facetex/json.hpp"
#include "facetex/path.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <set>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace facetex {

namespace {
std::string errno_text(int e) { return std::strerror(e); }

// The test hook of io.hpp (FACETEX_TEST_CRASH_AT): read on every call, so a forked child obeys its own.
void crash_point(const std::string& what) {
    const char* e = std::getenv("FACETEX_TEST_CRASH_AT");
    if (!e || !*e) return;
    static std::atomic<long> count{0};
    const long k = std::strtol(e, nullptr, 10);
    const long i = ++count;
    if (k == 0) std::fprintf(stderr, "facetex: crash point %ld: %s\n", i, what.c_str());
    else if (i == k) ::kill(::getpid(), SIGKILL);
}
}  // namespace

Result<std::vector<std::uint8_t>> read_file(const std::string& path, std::uint64_t max_bytes) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Error(path, "cannot open: " + errno_text(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        int e = errno;
        ::close(fd);
        return Error(path, "cannot stat: " + errno_text(e));
    }
    if (S_ISDIR(st.st_mode)) {
        ::close(fd);
        return Error(path, "is a directory, expected a file");
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        return Error(path, "is not a regular file");
    }
    if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
        ::close(fd);
        return Error(path, "file is " + std::to_string(st.st_size) + " bytes, over the limit of " +
                               std::to_string(max_bytes));
    }
    std::vector<std::uint8_t> out(static_cast<std::size_t>(st.st_size));
    std::size_t got = 0;
    while (got < out.size()) {
        ssize_t n = ::read(fd, out.data() + got, out.size() - got);
        if (n < 0) {
            if (errno == EINTR) continue;
            int e = errno;
            ::close(fd);
            return Error(path, "read failed: " + errno_text(e));
        }
        if (n == 0) break;  // file shrank while reading
        got += static_cast<std::size_t>(n);
    }
    ::close(fd);
    out.resize(got);
    return out;
}

namespace {
// Writes all bytes to fd, retrying on EINTR and short writes.
bool write_all(int fd, const std::uint8_t* p, std::size_t size, int& err) {
    std::size_t done = 0;
    while (done < size) {
        ssize_t n = ::write(fd, p + done, size - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            err = errno;
            return false;
        }
        done += static_cast<std::size_t>(n);
    }
    return true;
}
}  // namespace

// Two strategies, both ending in rename(2) over the target:
//  1. Linux O_TMPFILE: the data goes into an unnamed inode in the target's directory, so a crash or kill -9
//     while writing leaves nothing at all on disk. Once complete and fsync'ed, the inode is given a temporary
//     name (linkat through /proc/self/fd, no privileges needed) and renamed over the target.
//  2. Where O_TMPFILE is unsupported (some file systems): a named temporary "NAME.tmp-PID-N", removed on
//     every error path. A kill -9 during the write can then leave that temporary, never a partial target.
Status write_file_atomic(const std::string& path, const void* bytes, std::size_t size) {
    static std::atomic<unsigned> counter{0};
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        return Error(path, "is a directory, cannot write a file there");
    const std::string dir = dir_name(path);
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const auto* p = static_cast<const std::uint8_t*>(bytes);
    int err = 0;
    bool named = false;
    int fd = -1;
#ifdef O_TMPFILE
    fd = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
#endif
    if (fd < 0) {
        named = true;
        fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd < 0) return Error(path, "cannot create a file in " + dir + ": " + errno_text(errno));
    }
    auto fail = [&](const std::string& what, int e) -> Status {
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        return Error(path, what + ": " + errno_text(e));
    };
    if (!write_all(fd, p, size, err)) return fail("write failed", err);
    if (::fsync(fd) != 0) return fail("fsync failed", errno);
    if (!named) {
        // The umask applied at open; O_TMPFILE files get the same permissions as a normal create.
        const std::string proc = "/proc/self/fd/" + std::to_string(fd);
        if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, tmp.c_str(), AT_SYMLINK_FOLLOW) != 0)
            return fail("cannot link the temporary file", errno);
    }
    if (::close(fd) != 0) {
        fd = -1;
        return fail("close failed", errno);
    }
    fd = -1;
    if (::rename(tmp.c_str(), path.c_str()) != 0) return fail("rename failed", errno);
    crash_point("wrote " + path);
    return Status::success();
}

void reexec_with_huge_pages(int argc, char** argv) {
    (void)argc;
    if (std::getenv("FACETEX_NO_REEXEC")) return;
    const char* cur = std::getenv("GLIBC_TUNABLES");
    std::string t = cur ? cur : "";
    if (t.find("glibc.malloc.hugetlb") != std::string::npos) return;
    t = t.empty() ? "glibc.malloc.hugetlb=1" : t + ":glibc.malloc.hugetlb=1";
    if (::setenv("GLIBC_TUNABLES", t.c_str(), 1) != 0) return;
    ::setenv("FACETEX_NO_REEXEC", "1", 1);  // whatever happens, only once
    ::execv("/proc/self/exe", argv);
    // exec failed (no /proc, an emulator): carry on as we are.
}

Status make_directories(const std::string& path) {
    if (path.empty()) return Status::success();
    std::string cur;
    std::size_t i = 0;
    while (i <= path.size()) {
        std::size_t next = path.find('/', i);
        if (next == std::string::npos) next = path.size();
        cur = path.substr(0, next);
        i = next + 1;
        if (cur.empty()) continue;  // leading '/'
        struct stat st {};
        if (::stat(cur.c_str(), &st) == 0) {
            if (!S_ISDIR(st.st_mode)) return Error(cur, "exists and is not a directory");
            continue;
        }
        if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
            return Error(cur, "cannot create directory: " + errno_text(errno));
    }
    return Status::success();
}


// ---- Output directories (io.hpp) ----

namespace {

// Entry names of a directory, sorted ("." and ".." left out); nullopt (errno set) when it cannot be read.
std::optional<std::vector<std::string>> list_dir(const std::string& dir) {
    DIR* d = ::opendir(dir.c_str());
    if (!d) return std::nullopt;
    std::vector<std::string> names;
    while (dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n != "." && n != "..") names.push_back(n);
    }
    ::closedir(d);
    std::sort(names.begin(), names.end());
    return names;
}

bool lstat_is(const std::string& path, mode_t type) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0 && (st.st_mode & S_IFMT) == type;
}

bool exists_l(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0;
}

// rm -r without following links. Best effort: whatever cannot be removed stays.
void remove_tree(const std::string& path) {
    if (auto names = list_dir(path)) {
        for (const std::string& n : *names) {
            const std::string p = path + "/" + n;
            if (lstat_is(p, S_IFDIR)) remove_tree(p);
            else ::unlink(p.c_str());
        }
    }
    ::rmdir(path.c_str());
}

// Removes a staging-named directory so that, killed half-way, it still carries its marker (and so is still
// recognised and removed by the next run): everything else first, the marker last.
void remove_marked_tree(const std::string& path) {
    if (auto names = list_dir(path)) {
        for (const std::string& n : *names) {
            if (n == kOutputMarker) continue;
            const std::string p = path + "/" + n;
            if (lstat_is(p, S_IFDIR)) remove_tree(p);
            else ::unlink(p.c_str());
        }
    }
    crash_point("emptied " + path + " but its marker");
    ::unlink((path + "/" + kOutputMarker).c_str());
    ::rmdir(path.c_str());
}

// Every entry under dir (relative paths, directories with a trailing '/'), sorted, the top marker left out.
void list_tree(const std::string& dir, const std::string& rel, std::vector<std::string>& out) {
    auto names = list_dir(rel.empty() ? dir : dir + "/" + rel);
    if (!names) return;
    for (const std::string& n : *names) {
        if (rel.empty() && n == kOutputMarker) continue;
        const std::string r = rel.empty() ? n : rel + "/" + n;
        if (lstat_is(dir + "/" + r, S_IFDIR)) {
            out.push_back(r + "/");
            list_tree(dir, r, out);
        } else {
            out.push_back(r);
        }
    }
}

// A marker's or recogniser's entry: relative, no empty, "." or ".." component.
bool safe_relative(const std::string& r) {
    if (r.empty() || r[0] == '/') return false;
    std::size_t i = 0;
    const std::string s = r.back() == '/' ? r.substr(0, r.size() - 1) : r;
    while (i <= s.size()) {
        std::size_t j = s.find('/', i);
        if (j == std::string::npos) j = s.size();
        const std::string c = s.substr(i, j - i);
        if (c.empty() || c == "." || c == "..") return false;
        i = j + 1;
    }
    return true;
}

struct Inspection {
    enum class Kind { absent, empty, same_output, refuse } kind = Kind::absent;
    std::vector<std::string> foreign;  // same_output: entries to carry over; refuse: what is in the way
    std::string other_generator;       // refuse: OUTDIR is another generator's output
};

// The top-level entries of a directory, directories with a trailing '/' (what a refusal names).
std::vector<std::string> top_entries(const std::string& dir, const std::vector<std::string>& names) {
    std::vector<std::string> out;
    for (const std::string& n : names) out.push_back(lstat_is(dir + "/" + n, S_IFDIR) ? n + "/" : n);
    return out;
}

// Entries under dir/rel that the listed output did not write (files not listed or not regular files,
// directories neither listed nor holding listed entries), each named once at its topmost level.
void find_foreign(const std::string& dir, const std::string& rel, const std::set<std::string>& files,
                  const std::set<std::string>& dirs, std::vector<std::string>& out) {
    auto names = list_dir(rel.empty() ? dir : dir + "/" + rel);
    if (!names) return;
    for (const std::string& n : *names) {
        if (rel.empty() && n == kOutputMarker) continue;
        const std::string r = rel.empty() ? n : rel + "/" + n;
        struct stat st {};
        if (::lstat((dir + "/" + r).c_str(), &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            if (dirs.count(r)) find_foreign(dir, r, files, dirs, out);
            else out.push_back(r + "/");
        } else if (!(S_ISREG(st.st_mode) && files.count(r))) {
            out.push_back(r);
        }
    }
}

Result<Inspection> inspect(const std::string& out, const OutputDirOptions& opt) {
    Inspection ins;
    struct stat st {};
    if (::lstat(out.c_str(), &st) != 0) {
        if (errno == ENOENT) return ins;
        return Error(out, "cannot inspect: " + errno_text(errno));
    }
    if (S_ISLNK(st.st_mode)) {
        char buf[4096];
        const ssize_t n = ::readlink(out.c_str(), buf, sizeof buf - 1);
        const std::string to = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
        return Error(out, "is a symbolic link (to " + to +
                              "); facetex replaces OUTDIR whole and does not follow links: give the directory "
                              "itself or a new path");
    }
    if (!S_ISDIR(st.st_mode)) return Error(out, "exists and is not a directory");
    auto names = list_dir(out);
    if (!names) return Error(out, "cannot list the directory: " + errno_text(errno));
    if (names->empty()) {
        ins.kind = Inspection::Kind::empty;
        return ins;
    }
    // Whose output is it? The marker, else an older output the command recognises.
    std::string generator;
    std::optional<std::vector<std::string>> listed;
    const std::string marker = out + "/" + kOutputMarker;
    if (lstat_is(marker, S_IFREG)) {
        if (auto bytes = read_file(marker, 1u << 24)) {
            auto doc = parse_json(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()), marker);
            const Json* g = doc ? doc->find("generator") : nullptr;
            const Json* f = doc ? doc->find("files") : nullptr;
            if (g && g->is_string() && f && f->is_array()) {
                std::vector<std::string> v;
                bool ok = true;
                for (const Json& e : f->items()) {
                    ok = ok && e.is_string() && safe_relative(e.as_string());
                    if (ok) v.push_back(e.as_string());
                }
                if (ok) {
                    generator = g->as_string();
                    listed = std::move(v);
                }
            }
        }
    }
    if (!listed && opt.unmarked_files) {
        if (auto v = opt.unmarked_files(out)) {
            bool ok = true;
            for (const std::string& e : *v) ok = ok && safe_relative(e);
            if (ok) {
                generator = opt.generator;
                listed = std::move(v);
            }
        }
    }
    if (!listed) {
        ins.kind = Inspection::Kind::refuse;
        ins.foreign = top_entries(out, *names);
        return ins;
    }
    if (generator != opt.generator) {
        ins.kind = Inspection::Kind::refuse;
        ins.other_generator = generator;
        std::vector<std::string> shown;
        for (const std::string& n : top_entries(out, *names))
            if (n != kOutputMarker) shown.push_back(n);
        ins.foreign = shown;
        return ins;
    }
    std::set<std::string> files, dirs;
    for (const std::string& e : *listed) {
        if (e.back() == '/') {
            dirs.insert(e.substr(0, e.size() - 1));
        } else {
            files.insert(e);
        }
        for (std::size_t p = e.find('/'); p != std::string::npos && p + 1 < e.size(); p = e.find('/', p + 1))
            dirs.insert(e.substr(0, p));
    }
    ins.kind = Inspection::Kind::same_output;
    find_foreign(out, "", files, dirs, ins.foreign);
    return ins;
}

std::string name_list(const std::vector<std::string>& names) {
    const std::size_t shown = std::min<std::size_t>(names.size(), 6);
    std::string s;
    for (std::size_t i = 0; i < shown; ++i) s += (i ? ", " : "") + names[i];
    if (names.size() > shown) s += ", ... (" + std::to_string(names.size() - shown) + " more)";
    return s;
}

// OUTDIR.old-N for the first N >= 1 that is free.
std::string free_old_name(const std::string& out) {
    for (unsigned n = 1;; ++n) {
        std::string p = out + ".old-" + std::to_string(n);
        if (!exists_l(p)) return p;
    }
}

// rename(2) that never replaces an existing target (RENAME_NOREPLACE; where the file system lacks it, an
// lstat first). EEXIST when the target exists.
int rename_noreplace(const std::string& from, const std::string& to) {
#ifdef RENAME_NOREPLACE
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) return -1;
#endif
    if (exists_l(to)) {
        errno = EEXIST;
        return -1;
    }
    return ::rename(from.c_str(), to.c_str());
}

// Hard-links `from` (any type but a directory) at `to`; a directory is re-created and filled with links.
Status carry_over(const std::string& from, const std::string& to, const std::string& out) {
    struct stat st {};
    if (::lstat(from.c_str(), &st) != 0) return Error(from, "cannot inspect: " + errno_text(errno));
    const std::string hint = "; move it out of " + out + " or use --force";
    if (S_ISDIR(st.st_mode)) {
        if (::mkdir(to.c_str(), 0700) != 0) return Error(from, "cannot carry it over: mkdir failed: " + errno_text(errno) + hint);
        auto names = list_dir(from);
        if (!names) return Error(from, "cannot carry it over: cannot list it: " + errno_text(errno) + hint);
        for (const std::string& n : *names) {
            Status s = carry_over(from + "/" + n, to + "/" + n, out);
            if (!s) return s;
        }
        ::chmod(to.c_str(), st.st_mode & 07777);
        return Status::success();
    }
    if (::linkat(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), 0) != 0)
        return Error(from, "cannot carry it over into the new output (hard link: " + errno_text(errno) + ")" + hint);
    return Status::success();
}

// A staging leftover of a killed run: staging-named (checked by the caller), a real directory, empty or
// holding the marker, and its writer gone (its flock free; where flock is unsupported, its PID dead).
bool dead_staging(const std::string& path, const std::string& name, const std::string& prefix, int& fd) {
    fd = -1;
    if (!lstat_is(path, S_IFDIR)) return false;
    auto names = list_dir(path);
    if (!names) return false;
    if (!names->empty() && !lstat_is(path + "/" + kOutputMarker, S_IFREG)) return false;
    fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return false;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return true;
    if (errno == EWOULDBLOCK) return false;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

OutputDir::OutputDir(std::string path, OutputDirOptions options) : out_(std::move(path)), opt_(std::move(options)) {
    while (out_.size() > 1 && out_.back() == '/') out_.pop_back();
}

OutputDir::~OutputDir() {
    if (!staging_.empty() && !committed_) remove_marked_tree(staging_);
    if (lock_fd_ >= 0) ::close(lock_fd_);
}

Status OutputDir::check() {
    checked_ = true;
    if (out_.empty()) return Error("no output directory given");
    const std::string base = base_name(out_);
    if (base == "." || base == ".." || out_ == "/")
        return Error(out_, "cannot be replaced (facetex writes OUTDIR whole and renames it into place): give the "
                           "directory by name, e.g. -o out");
    const std::string parent = dir_name(out_);
    struct stat st {};
    if (::stat(parent.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        if (!opt_.create_parents) return Error(out_, "parent directory " + parent + " does not exist");
        // Nothing beside OUTDIR to clean up; what is in the way of the parents shows at stage().
    } else if (auto names = list_dir(parent)) {
        const std::string prefix = base + ".facetex-staging-";
        for (const std::string& n : *names) {
            if (n.compare(0, prefix.size(), prefix) != 0) continue;
            const std::string p = out_ + n.substr(base.size());  // spelled as stage() spells its own
            if (p == staging_) continue;
            int fd = -1;
            if (dead_staging(p, n, prefix, fd)) {
                remove_marked_tree(p);
                outcome_.removed_leftovers.push_back(p);
            }
            if (fd >= 0) ::close(fd);
        }
    }
    auto ins = inspect(out_, opt_);
    if (!ins) return ins.error();
    if (ins->kind == Inspection::Kind::refuse && !opt_.force) {
        const std::string keep = "; use --force to replace it (the old directory is then kept as " + free_old_name(out_) + ")";
        if (!ins->other_generator.empty())
            return Error(out_, "exists and holds the output of " + ins->other_generator + " (" + name_list(ins->foreign) +
                                   "), not of " + opt_.generator + keep);
        return Error(out_, "exists and holds files facetex did not write: " + name_list(ins->foreign) + keep);
    }
    return Status::success();
}

Status OutputDir::stage() {
    if (!staging_.empty()) return Status::success();
    if (!checked_) {
        Status s = check();
        if (!s) return s;
    }
    if (opt_.create_parents) {
        Status s = make_directories(dir_name(out_));
        if (!s) return s;
    }
    static std::atomic<unsigned> counter{0};
    std::string dir;
    for (int tries = 0;; ++tries) {
        dir = out_ + ".facetex-staging-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
        if (::mkdir(dir.c_str(), 0755) == 0) break;
        if (errno != EEXIST || tries > 1000)
            return Error(out_, "cannot create the staging directory " + dir + ": " + errno_text(errno));
    }
    staging_ = dir;
    crash_point("created " + staging_);
    lock_fd_ = ::open(staging_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (lock_fd_ >= 0) (void)::flock(lock_fd_, LOCK_EX | LOCK_NB);  // unsupported: the PID in the name serves
    Json m = Json::object();
    m.set("generator", Json::string(opt_.generator));
    m.set("staging_for", Json::string(base_name(out_)));
    m.set("pid", Json::number(static_cast<double>(::getpid())));
    const std::string text = m.dump() + "\n";
    const std::string marker = staging_ + "/" + kOutputMarker;
    const int fd = ::open(marker.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    int err = fd < 0 ? errno : 0;
    if (fd >= 0) {
        if (!write_all(fd, reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), err)) err = err ? err : EIO;
        if (::close(fd) != 0 && !err) err = errno;
    }
    if (err) return Error(marker, "cannot write the staging marker: " + errno_text(err));
    crash_point("wrote the staging marker of " + staging_);
    return Status::success();
}

Status OutputDir::commit() {
    if (committed_) return Status::success();
    if (staging_.empty()) return Error(out_, "internal: commit() before stage()");
    auto ins = inspect(out_, opt_);
    if (!ins) return ins.error();
    using Kind = Inspection::Kind;
    bool move_aside = false;
    if (ins->kind == Kind::refuse) {
        if (!opt_.force) {
            checked_ = false;
            Status s = check();  // the refusal's message (OUTDIR changed while the command ran)
            return s ? Status(Error(out_, "changed while facetex ran; nothing was replaced")) : s;
        }
        move_aside = true;
    }
    // The final marker: every entry this command wrote (carried-over entries are added after, unlisted).
    std::vector<std::string> entries;
    list_tree(staging_, "", entries);
    Json files = Json::array();
    for (const std::string& e : entries) files.push(Json::string(e));
    Json m = Json::object();
    m.set("generator", Json::string(opt_.generator));
    m.set("facetex_version", Json::string(version()));
    m.set("files", files);
    Status st = write_file_atomic(staging_ + "/" + kOutputMarker, m.dump() + "\n");
    if (!st) return st;
    if (ins->kind == Kind::same_output) {
        std::vector<std::string> clash;
        for (const std::string& r : ins->foreign) {
            const std::string rr = r.back() == '/' ? r.substr(0, r.size() - 1) : r;
            if (exists_l(staging_ + "/" + rr)) clash.push_back(r);
        }
        if (!clash.empty()) {
            if (!opt_.force)
                return Error(out_, "holds files facetex did not write whose names the new output also uses: " +
                                       name_list(clash) + "; move them out of " + out_ +
                                       " or use --force to replace it (the old directory is then kept as " +
                                       free_old_name(out_) + ")");
            move_aside = true;
        }
    }
    if (move_aside) {
        std::string old;
        for (;;) {
            old = free_old_name(out_);
            if (rename_noreplace(out_, old) == 0) break;
            if (errno != EEXIST) return Error(out_, "cannot move the old directory aside to " + old + ": " + errno_text(errno));
        }
        outcome_.moved_aside = old;
        crash_point("moved " + out_ + " aside to " + old);
        if (::rename(staging_.c_str(), out_.c_str()) != 0) {
            const int e = errno;
            ::rename(old.c_str(), out_.c_str());
            outcome_.moved_aside.clear();
            return Error(out_, "cannot move the results into place: " + errno_text(e));
        }
        crash_point("renamed " + staging_ + " to " + out_);
    } else if (ins->kind == Kind::absent || ins->kind == Kind::empty) {
        // rename(2) replaces an empty directory atomically and fails on a non-empty one.
        if (::rename(staging_.c_str(), out_.c_str()) != 0) {
            if (errno == ENOTEMPTY || errno == EEXIST)
                return Error(out_, "changed while facetex ran (it is no longer empty); nothing was replaced");
            return Error(out_, "cannot move the results into place: " + errno_text(errno));
        }
        crash_point("renamed " + staging_ + " to " + out_);
    } else {
        for (const std::string& r : ins->foreign) {
            const std::string rr = r.back() == '/' ? r.substr(0, r.size() - 1) : r;
            const auto slash = rr.find_last_of('/');
            if (slash != std::string::npos) {
                st = make_directories(staging_ + "/" + rr.substr(0, slash));
                if (!st) return st;
            }
            st = carry_over(out_ + "/" + rr, staging_ + "/" + rr, out_);
            if (!st) return st;
            crash_point("carried " + r + " over into " + staging_);
        }
        bool exchanged = false;
#ifdef RENAME_EXCHANGE
        if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) == 0) exchanged = true;
        else if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
            return Error(out_, "cannot move the results into place: " + errno_text(errno));
#endif
        if (exchanged) {
            crash_point("exchanged " + staging_ + " and " + out_);
            committed_ = true;
            remove_marked_tree(staging_);  // now the old output; its foreign entries live on in OUTDIR
        } else {
            // No atomic exchange on this file system: the old output goes to OUTDIR.old-N first (a kill
            // between the two renames leaves it there, whole), is removed once the new one is in place.
            std::string old;
            for (;;) {
                old = free_old_name(out_);
                if (rename_noreplace(out_, old) == 0) break;
                if (errno != EEXIST) return Error(out_, "cannot move the old directory aside: " + errno_text(errno));
            }
            if (::rename(staging_.c_str(), out_.c_str()) != 0) {
                const int e = errno;
                ::rename(old.c_str(), out_.c_str());
                return Error(out_, "cannot move the results into place: " + errno_text(e));
            }
            committed_ = true;
            remove_tree(old);
        }
        for (const std::string& r : ins->foreign) outcome_.carried_over.push_back(r);
    }
    committed_ = true;
    if (lock_fd_ >= 0) {
        ::close(lock_fd_);
        lock_fd_ = -1;
    }
    crash_point("committed " + out_);
    return Status::success();
}

}  // namespace facetex
