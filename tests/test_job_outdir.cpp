// facetex texture's OUTDIR (io.hpp OutputDir): a directory holding files facetex did not write is refused
// before any work, --force moves it aside, a facetex output is replaced keeping what else is in it, and
// kill -9 at any write or rename never loses OUTDIR.
#include "test_support.hpp"

#include "facetex/io.hpp"
#include "facetex/json.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

using namespace facetex;
using facetex::test::run_cli;

namespace {


// A fast job: 64² atlas, no turntable, no figures.
std::vector<std::string> small_job(const std::string& out, std::vector<std::string> extra = {}) {
    const std::string cap = test::procedural_capture(128);
    std::vector<std::string> a = {"texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                                  cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
                                  "--texture-size", "64", "--turntable", "0", "--render-size", "16", "--no-figures"};
    a.insert(a.end(), extra.begin(), extra.end());
    a.insert(a.end(), {"-o", out});
    return a;
}

bool entry_exists(const std::string& p) {
    struct stat st {};
    return ::lstat(p.c_str(), &st) == 0;
}

std::vector<std::uint8_t> bytes_of(const std::string& path) {
    auto r = read_file(path);
    REQUIRE(r.ok());
    return *r;
}

std::size_t staging_dirs(const std::string& dir) {
    std::size_t n = 0;
    for (const std::string& e : test::list_dir(dir)) n += e.find(".facetex-staging-") != std::string::npos;
    return n;
}

// Every file OUTDIR's marker lists is there.
void check_complete_output(const std::string& out) {
    auto m = load_json(out + "/.facetex");
    REQUIRE(m.ok());
    CHECK(m->find("generator")->as_string() == "facetex texture");
    const Json* files = m->find("files");
    REQUIRE(files);
    CHECK(files->size() > 5);
    for (const Json& f : files->items()) CHECK(entry_exists(out + "/" + f.as_string()));
}

}  // namespace

TEST_CASE("texture -o DIR holding a user's file: refused before any work and --force keeps it as DIR.old-1", "[texture]") {
    test::TempDir tmp;
    const std::string mine = tmp.file("mine");
    REQUIRE(::mkdir(mine.c_str(), 0755) == 0);
    test::write_text(mine + "/thesis.txt", "draft\n");
    auto r = run_cli(small_job(mine));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + mine + ": error: exists and holds files facetex did not write: thesis.txt; use "
                   "--force to replace it (the old directory is then kept as " + mine + ".old-1)\n");
    CHECK(tmp.list() == std::vector<std::string>{"mine"});
    CHECK(test::list_dir(mine) == std::vector<std::string>{"thesis.txt"});
    // Before any work: even a missing mesh is not reached.
    auto bad = small_job(mine);
    bad[2] = tmp.file("nope.obj");
    r = run_cli(bad);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(mine + ": error: exists and holds files facetex did not write") != std::string::npos);

    r = run_cli(small_job(mine, {"--force"}));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.find("the old " + mine + " is now " + mine + ".old-1 (--force)\n") == 0);
    CHECK(test::read_text(mine + ".old-1/thesis.txt") == "draft\n");
    CHECK(test::list_dir(mine + ".old-1") == std::vector<std::string>{"thesis.txt"});
    CHECK_FALSE(entry_exists(mine + "/thesis.txt"));
    check_complete_output(mine);
    CHECK(tmp.list() == std::vector<std::string>{"mine", "mine.old-1"});
}

TEST_CASE("texture into its own output: replaced as before and a user's files in it carried over", "[texture]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    auto r = run_cli(small_job(out, {"--turntable", "2"}));
    REQUIRE(r.exit_code == 0);
    const auto texture = bytes_of(out + "/texture.png");
    CHECK(entry_exists(out + "/renders/turntable_01.png"));
    test::write_text(out + "/notes.txt", "my notes\n");
    test::write_text(out + "/gains.json", "{\"gains\": {\"left\": 1, \"front\": 1, \"right\": 1}}\n");
    test::write_text(out + "/renders/mine.png", "not a png");
    // --gains-file from inside OUTDIR, as after the viewer's 's'.
    r = run_cli(small_job(out, {"--gains-file", out + "/gains.json"}));
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.find("kept in " + out + " (not written by facetex): gains.json, notes.txt, renders/mine.png\n") == 0);
    check_complete_output(out);
    CHECK(bytes_of(out + "/texture.png") == texture);
    CHECK_FALSE(entry_exists(out + "/renders/turntable_01.png"));  // facetex's, not written this time
    CHECK(test::read_text(out + "/notes.txt") == "my notes\n");
    CHECK(test::read_text(out + "/renders/mine.png") == "not a png");
    CHECK(entry_exists(out + "/gains.json"));
    CHECK(tmp.list() == std::vector<std::string>{"out"});
    // An output of an older facetex (no marker) is recognised by its report.json.
    REQUIRE(::unlink((out + "/.facetex").c_str()) == 0);
    r = run_cli(small_job(out, {"--quiet"}));
    REQUIRE(r.exit_code == 0);
    check_complete_output(out);
    CHECK(test::read_text(out + "/notes.txt") == "my notes\n");
    // A directory of another facetex command's output (here the capture itself) is refused.
    const std::string cap = test::procedural_capture(128);
    r = run_cli(small_job(cap));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("facetex: " + cap + ": error: exists and holds the output of facetex synth (cameras.json, "
                     "front.png, left.png, matte/, mesh.mtl, mesh.obj, ... (3 more)), not of facetex texture; use "
                     "--force to replace it") == 0);
}

TEST_CASE("texture: an OUTDIR that is a symlink or a file and -o . are clear errors", "[texture]") {
    test::TempDir tmp;
    REQUIRE(::mkdir(tmp.file("real").c_str(), 0755) == 0);
    REQUIRE(::symlink("real", tmp.file("link").c_str()) == 0);
    auto r = run_cli(small_job(tmp.file("link"), {"--force"}));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + tmp.file("link") + ": error: is a symbolic link (to real); facetex replaces OUTDIR "
                   "whole and does not follow links: give the directory itself or a new path\n");
    test::write_text(tmp.file("file"), "x");
    r = run_cli(small_job(tmp.file("file"), {"--force"}));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + tmp.file("file") + ": error: exists and is not a directory\n");
    r = run_cli(small_job(tmp.file("real/.")));
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(": error: cannot be replaced (facetex writes OUTDIR whole and renames it into place)") !=
          std::string::npos);
    CHECK(tmp.list() == std::vector<std::string>{"file", "link", "real"});
    CHECK(test::list_dir(tmp.file("real")).empty());
    CHECK(test::read_text(tmp.file("file")) == "x");
}

TEST_CASE("texture: kill -9 at every write and rename keeps OUTDIR whole and at most one staging directory", "[texture]") {
    test::TempDir tmp;
    const std::string out = tmp.file("out");
    auto r = run_cli(small_job(out, {"--quiet"}));
    REQUIRE(r.exit_code == 0);
    const auto texture = bytes_of(out + "/texture.png");
    test::write_text(out + "/notes.txt", "my notes\n");
    struct Env {
        explicit Env(const std::string& v) { ::setenv("FACETEX_TEST_CRASH_AT", v.c_str(), 1); }
        ~Env() { ::unsetenv("FACETEX_TEST_CRASH_AT"); }
    };
    // The job's crash points: each file written, each step of putting OUTDIR in place.
    std::size_t points = 0;
    {
        Env e("0");
        r = run_cli(small_job(out, {"--quiet"}));
    }
    REQUIRE(r.exit_code == 0);
    for (std::size_t p = r.err.find("facetex: crash point "); p != std::string::npos; p = r.err.find("facetex: crash point ", p + 1))
        ++points;
    INFO(r.err);
    REQUIRE(points >= 12);
    CHECK(r.err.find("exchanged ") != std::string::npos);
    for (std::size_t k = 1; k <= points; ++k) {
        {
            Env e(std::to_string(k));
            r = run_cli(small_job(out, {"--quiet"}));
        }
        INFO("killed at crash point " << k);
        CHECK(r.exit_code == 128 + 9);
        check_complete_output(out);
        CHECK(bytes_of(out + "/texture.png") == texture);
        CHECK(test::read_text(out + "/notes.txt") == "my notes\n");
        // The leftover of the kill before was removed by this run.
        CHECK(staging_dirs(tmp.path()) <= 1);
        CHECK(tmp.list().size() <= 2);
    }
    // The next run removes what the last kill left.
    r = run_cli(small_job(tmp.file("out") + "/"));
    REQUIRE(r.exit_code == 0);
    CHECK(tmp.list() == std::vector<std::string>{"out"});
    check_complete_output(out);
    CHECK(test::read_text(out + "/notes.txt") == "my notes\n");
}
