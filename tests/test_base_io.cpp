// Output directories (io.hpp OutputDir): replaced whole, only when empty or facetex's own output; foreign
// entries carried over or the replacement refused; --force moves aside; staging leftovers of killed runs.
#include "test_support.hpp"

#include "facetex/io.hpp"
#include "facetex/json.hpp"

#include <catch2/catch.hpp>

#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace facetex;
using test::list_dir;
using test::read_text;
using test::write_text;

namespace {

bool exists(const std::string& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0;
}

ino_t inode(const std::string& p) {
    struct stat st {};
    REQUIRE(::lstat(p.c_str(), &st) == 0);
    return st.st_ino;
}

std::vector<std::string> staging_dirs(const std::string& dir) {
    std::vector<std::string> v;
    for (const std::string& n : list_dir(dir))
        if (n.find(".facetex-staging-") != std::string::npos) v.push_back(n);
    return v;
}

OutputDirOptions gen(bool force = false) {
    OutputDirOptions o;
    o.generator = "facetex test";
    o.force = force;
    return o;
}

// One whole transaction: a.txt and sub/b.txt with `text`, plus `extra` files.
Status write_output(const std::string& out, const std::string& text, OutputDirOptions o,
                    const std::vector<std::string>& extra = {}, OutputDirOutcome* outcome = nullptr) {
    OutputDir d(out, std::move(o));
    Status s = d.check();
    if (s) s = d.stage();
    if (s) s = make_directories(d.path("sub"));
    if (s) s = write_file_atomic(d.path("a.txt"), text);
    if (s) s = write_file_atomic(d.path("sub/b.txt"), text);
    for (const std::string& e : extra)
        if (s) s = write_file_atomic(d.path(e), text);
    if (s) s = d.commit();
    if (s && outcome) *outcome = d.outcome();
    return s;
}

std::vector<std::string> marker_files(const std::string& out) {
    auto j = load_json(out + "/.facetex");
    REQUIRE(j.ok());
    std::vector<std::string> v;
    for (const Json& f : j->find("files")->items()) v.push_back(f.as_string());
    return v;
}

}  // namespace

TEST_CASE("output dir: a new OUTDIR gets the files and a marker listing them", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    REQUIRE(write_output(out, "one", gen(), {"c.txt"}).ok());
    CHECK(read_text(out + "/a.txt") == "one");
    CHECK(read_text(out + "/sub/b.txt") == "one");
    CHECK(tmp.list() == std::vector<std::string>{"out"});
    auto j = load_json(out + "/.facetex");
    REQUIRE(j.ok());
    CHECK(j->find("generator")->as_string() == "facetex test");
    CHECK(marker_files(out) == std::vector<std::string>{"a.txt", "c.txt", "sub/", "sub/b.txt"});
    // An empty directory is replaced too; trailing slashes are ignored.
    REQUIRE(::mkdir(tmp.file("empty").c_str(), 0755) == 0);
    REQUIRE(write_output(tmp.file("empty") + "//", "two", gen()).ok());
    CHECK(read_text(tmp.file("empty/a.txt")) == "two");
    CHECK(tmp.list() == std::vector<std::string>{"empty", "out"});
}

TEST_CASE("output dir: a directory with foreign files is refused before anything is written", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("mine");
    REQUIRE(::mkdir(out.c_str(), 0755) == 0);
    write_text(out + "/thesis.txt", "draft");
    REQUIRE(::mkdir((out + "/notes").c_str(), 0755) == 0);
    OutputDir d(out, gen());
    Status s = d.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == out + ": error: exists and holds files facetex did not write: notes/, thesis.txt; "
                                         "use --force to replace it (the old directory is then kept as " + out + ".old-1)");
    CHECK(tmp.list() == std::vector<std::string>{"mine"});
    CHECK(list_dir(out) == std::vector<std::string>{"notes", "thesis.txt"});
    // Many names: six shown, then a count.
    for (int i = 0; i < 7; ++i) write_text(out + "/f" + std::to_string(i), "x");
    s = d.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().message.find("f0, f1, f2, f3, f4, f5, ... (3 more); use --force") != std::string::npos);
}

TEST_CASE("output dir: --force moves the old directory aside to OUTDIR.old-N and deletes nothing", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("mine");
    REQUIRE(::mkdir(out.c_str(), 0755) == 0);
    write_text(out + "/thesis.txt", "draft");
    OutputDirOutcome o;
    REQUIRE(write_output(out, "new", gen(true), {}, &o).ok());
    CHECK(o.moved_aside == out + ".old-1");
    CHECK(read_text(out + ".old-1/thesis.txt") == "draft");
    CHECK(read_text(out + "/a.txt") == "new");
    CHECK_FALSE(exists(out + "/thesis.txt"));
    // A second forced run into a foreign directory (an output whose marker is gone) takes the next free N.
    write_text(out + "/thesis.txt", "draft 2");
    REQUIRE(::unlink((out + "/.facetex").c_str()) == 0);
    REQUIRE(::mkdir((out + ".old-2").c_str(), 0755) == 0);  // taken (even empty: never replaced)
    REQUIRE(write_output(out, "newer", gen(true), {}, &o).ok());
    CHECK(o.moved_aside == out + ".old-3");
    CHECK(read_text(out + ".old-3/thesis.txt") == "draft 2");
    CHECK(read_text(out + ".old-3/a.txt") == "new");
    CHECK(list_dir(out + ".old-2").empty());
    // --force changes nothing where no refusal would happen: facetex's own output is replaced as usual.
    REQUIRE(write_output(out, "newest", gen(true), {}, &o).ok());
    CHECK(o.moved_aside == "");
    CHECK(tmp.list() == std::vector<std::string>{"mine", "mine.old-1", "mine.old-2", "mine.old-3"});
}

TEST_CASE("output dir: facetex's own output is replaced and everything else in it carried over", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    REQUIRE(write_output(out, "old", gen(), {"stale.txt"}).ok());
    write_text(out + "/notes.txt", "my notes");
    write_text(out + "/sub/mine.txt", "inside a facetex directory");
    REQUIRE(::mkdir((out + "/extra").c_str(), 0750) == 0);
    write_text(out + "/extra/x.txt", "x");
    REQUIRE(::symlink("a.txt", (out + "/link").c_str()) == 0);
    const ino_t notes = inode(out + "/notes.txt");
    OutputDirOutcome o;
    REQUIRE(write_output(out, "new", gen(), {}, &o).ok());
    CHECK(o.carried_over == std::vector<std::string>{"extra/", "link", "notes.txt", "sub/mine.txt"});
    CHECK(read_text(out + "/a.txt") == "new");
    CHECK_FALSE(exists(out + "/stale.txt"));  // facetex wrote it last time, not this time
    CHECK(read_text(out + "/notes.txt") == "my notes");
    CHECK(inode(out + "/notes.txt") == notes);  // the same file, not a copy
    CHECK(read_text(out + "/sub/mine.txt") == "inside a facetex directory");
    CHECK(read_text(out + "/extra/x.txt") == "x");
    struct stat st {};
    REQUIRE(::stat((out + "/extra").c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0750);
    char buf[16] = {};
    CHECK(::readlink((out + "/link").c_str(), buf, sizeof buf - 1) == 5);
    CHECK(std::string(buf) == "a.txt");
    // Carried entries stay unlisted: they are carried again next time, never replaced.
    CHECK(marker_files(out) == std::vector<std::string>{"a.txt", "sub/", "sub/b.txt"});
    CHECK(tmp.list() == std::vector<std::string>{"out"});
    // A listed name that is no longer a regular file is not facetex's either.
    REQUIRE(::unlink((out + "/a.txt").c_str()) == 0);
    REQUIRE(::mkdir((out + "/a.txt").c_str(), 0755) == 0);
    OutputDir d(out, gen());
    REQUIRE(d.check().ok());
    REQUIRE(d.stage().ok());
    REQUIRE(write_file_atomic(d.path("a.txt"), std::string_view("again")).ok());
    Status s = d.commit();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == out + ": error: holds files facetex did not write whose names the new output also "
                                         "uses: a.txt/; move them out of " + out + " or use --force to replace it "
                                         "(the old directory is then kept as " + out + ".old-1)");
    CHECK(read_text(out + "/notes.txt") == "my notes");
}

TEST_CASE("output dir: another generator's output or a symlink or a file or . is a clear error", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("cap");
    REQUIRE(write_output(out, "x", gen()).ok());
    OutputDirOptions other;
    other.generator = "facetex other";
    OutputDir d(out, other);
    Status s = d.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == out + ": error: exists and holds the output of facetex test (a.txt, sub/), not of "
                                         "facetex other; use --force to replace it (the old directory is then kept as " +
                                         out + ".old-1)");
    REQUIRE(::symlink("cap", tmp.file("link").c_str()) == 0);
    OutputDir l(tmp.file("link"), gen(true));
    s = l.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == tmp.file("link") + ": error: is a symbolic link (to cap); facetex replaces OUTDIR "
                                                      "whole and does not follow links: give the directory itself or a new path");
    write_text(tmp.file("file"), "x");
    OutputDir f(tmp.file("file"), gen(true));
    s = f.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == tmp.file("file") + ": error: exists and is not a directory");
    for (const std::string& p : {std::string("."), tmp.file("cap/.."), std::string("/")}) {
        OutputDir dot(p, gen(true));
        s = dot.check();
        REQUIRE_FALSE(s.ok());
        CHECK(s.error().message.find("cannot be replaced") == 0);
    }
    OutputDir orphan(tmp.file("no/such"), gen());
    s = orphan.check();
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().to_string() == tmp.file("no/such") + ": error: parent directory " + tmp.file("no") + " does not exist");
    OutputDirOptions parents = gen();
    parents.create_parents = true;
    REQUIRE(write_output(tmp.file("no/such"), "p", parents).ok());
    CHECK(read_text(tmp.file("no/such/a.txt")) == "p");
    CHECK(tmp.list() == std::vector<std::string>{"cap", "file", "link", "no"});
}

TEST_CASE("output dir: an error before commit leaves OUTDIR untouched and no staging directory", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    REQUIRE(write_output(out, "old", gen()).ok());
    {
        OutputDir d(out, gen());
        REQUIRE(d.stage().ok());
        REQUIRE(write_file_atomic(d.path("a.txt"), std::string_view("half")).ok());
        CHECK(staging_dirs(tmp.path()).size() == 1);
    }  // no commit
    CHECK(tmp.list() == std::vector<std::string>{"out"});
    CHECK(read_text(out + "/a.txt") == "old");
}

TEST_CASE("output dir: the next run removes staging leftovers of dead runs and nothing else", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    auto mk = [&](const std::string& name, bool marker, bool other) {
        REQUIRE(::mkdir(tmp.file(name).c_str(), 0755) == 0);
        if (marker) write_text(tmp.file(name + "/.facetex"), "{}");
        if (other) write_text(tmp.file(name + "/data.png"), "d");
    };
    mk("out.facetex-staging-999999-0", true, true);    // a dead run's: removed
    mk("out.facetex-staging-999999-1", false, false);  // killed before its marker: empty, removed
    mk("out.facetex-staging-999999-2", false, true);   // no marker: not facetex's, kept
    mk("out.facetex-staging-999999-3", true, true);    // its writer alive (holds the lock): kept
    mk("other.facetex-staging-999999-0", true, true);  // another OUTDIR's: kept
    const int fd = ::open(tmp.file("out.facetex-staging-999999-3").c_str(), O_RDONLY | O_DIRECTORY);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX) == 0);
    OutputDirOutcome o;
    REQUIRE(write_output(out, "new", gen(), {}, &o).ok());
    ::close(fd);
    CHECK(o.removed_leftovers == std::vector<std::string>{out + ".facetex-staging-999999-0", out + ".facetex-staging-999999-1"});
    CHECK(tmp.list() == std::vector<std::string>{"other.facetex-staging-999999-0", "out", "out.facetex-staging-999999-2",
                                                 "out.facetex-staging-999999-3"});
    // Once its writer is gone the locked one goes too; a symlink named like a leftover is never followed.
    REQUIRE(::symlink("out", tmp.file("out.facetex-staging-999999-4").c_str()) == 0);
    REQUIRE(write_output(out, "again", gen(), {}, &o).ok());
    CHECK(o.removed_leftovers == std::vector<std::string>{out + ".facetex-staging-999999-3"});
    CHECK(exists(tmp.file("out.facetex-staging-999999-4")));
    CHECK(read_text(out + "/a.txt") == "again");
}

TEST_CASE("output dir: kill -9 at every step never loses OUTDIR and leaves at most one staging directory", "[io]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    // The previous output, with a user's file and directory in it.
    REQUIRE(write_output(out, "old", gen(), {"stale.txt"}).ok());
    write_text(out + "/notes.txt", "my notes");
    REQUIRE(::mkdir((out + "/mine").c_str(), 0755) == 0);
    write_text(out + "/mine/x.txt", "x");
    int points = 0, saw_old = 0, saw_new = 0;
    for (int k = 1; k < 200; ++k) {
        const pid_t pid = ::fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            ::setenv("FACETEX_TEST_CRASH_AT", std::to_string(k).c_str(), 1);
            ::_exit(write_output(out, "new", gen(), {"c.txt", "d.txt"}).ok() ? 0 : 1);
        }
        int status = 0;
        REQUIRE(::waitpid(pid, &status, 0) == pid);
        INFO("crash point " << k);
        // Whatever the step, OUTDIR is one whole output (the old or the new), the user's files in it.
        const std::string a = read_text(out + "/a.txt");
        CHECK((a == "old" || a == "new"));
        CHECK(read_text(out + "/sub/b.txt") == a);
        CHECK(exists(out + "/stale.txt") == (a == "old"));
        CHECK(exists(out + "/c.txt") == (a == "new"));
        for (const std::string& f : marker_files(out)) CHECK(exists(out + "/" + f));
        CHECK(read_text(out + "/notes.txt") == "my notes");
        CHECK(read_text(out + "/mine/x.txt") == "x");
        CHECK(staging_dirs(tmp.path()).size() <= 1);
        CHECK(tmp.list().size() <= 2);
        if (WIFEXITED(status)) {
            CHECK(WEXITSTATUS(status) == 0);
            CHECK(a == "new");
            break;
        }
        REQUIRE(WIFSIGNALED(status));
        CHECK(WTERMSIG(status) == SIGKILL);
        ++points;
        (a == "old" ? saw_old : saw_new)++;
        // The next run (here only its check) removes the leftover; back to the old output for the next k.
        OutputDir next(out, gen());
        REQUIRE(next.check().ok());
        CHECK(staging_dirs(tmp.path()).empty());
        if (a == "new") {
            REQUIRE(write_output(out, "old", gen(), {"stale.txt"}).ok());
            CHECK_FALSE(exists(out + "/c.txt"));
        }
    }
    // Staging created, its marker, 4 files, the final marker, 2 entries carried over (old OUTDIR so far),
    // exchanged, old output emptied, committed (new OUTDIR).
    CHECK(points == 12);
    CHECK(saw_old == 9);
    CHECK(saw_new == 3);
}
