// Foundation CLI: help, version, exit codes, image-info on bad files, compare, atomic writes under kill -9.
#include "test_support.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace facetex;
using facetex::test::run_cli;

namespace {
Image noise(int w, int h, int c, std::uint32_t seed) {
    Image img(w, h, c);
    for (auto& v : img.data) {
        seed = seed * 1664525u + 1013904223u;
        v = static_cast<std::uint8_t>(seed >> 24);
    }
    return img;
}

std::string png_with_size(std::uint32_t w, std::uint32_t h) {
    Image img = noise(8, 8, 3, 1);
    auto png = encode_png(img.view());
    for (int i = 0; i < 4; ++i) {
        png[16 + i] = static_cast<std::uint8_t>(w >> (24 - 8 * i));
        png[20 + i] = static_cast<std::uint8_t>(h >> (24 - 8 * i));
    }
    return std::string(png.begin(), png.end());
}
}  // namespace

TEST_CASE("facetex --help --version and exit codes", "[cli]") {
    auto h = run_cli({"--help"});
    CHECK(h.exit_code == 0);
    CHECK(h.out.find("usage: facetex") != std::string::npos);
    CHECK(h.out.find("image-info") != std::string::npos);
    CHECK(h.out.find("compare") != std::string::npos);
    auto v = run_cli({"--version"});
    CHECK(v.exit_code == 0);
    CHECK(v.out.rfind("facetex ", 0) == 0);
    auto none = run_cli({});
    CHECK(none.exit_code == 2);
    auto unk = run_cli({"frobnicate"});
    CHECK(unk.exit_code == 2);
    CHECK(unk.err == "facetex: error: unknown command 'frobnicate' (see 'facetex --help')\n");
    auto ch = run_cli({"compare", "--help"});
    CHECK(ch.exit_code == 0);
    CHECK(ch.out.rfind("usage: facetex compare", 0) == 0);
    auto bad_opt = run_cli({"image-info", "--bogus", "x.png"});
    CHECK(bad_opt.exit_code == 2);
    CHECK(bad_opt.err.find("unknown option '--bogus'") != std::string::npos);
    auto bad_threads = run_cli({"--threads", "zero", "image-info", "x.png"});
    CHECK(bad_threads.exit_code == 2);
    auto missing = run_cli({"image-info"});
    CHECK(missing.exit_code == 2);
    CHECK(missing.err.find("missing argument") != std::string::npos);
}

TEST_CASE("image-info reports a valid image as text and JSON", "[cli]") {
    test::TempDir dir;
    Image img = noise(37, 23, 4, 7);
    REQUIRE(save_png(dir.file("a.png"), img.view()).ok());
    auto r = run_cli({"image-info", dir.file("a.png")});
    CHECK(r.exit_code == 0);
    CHECK(r.out == "file: " + dir.file("a.png") + "\nformat: png\nwidth: 37\nheight: 23\nchannels: 4\nbit_depth: 8\n");
    auto j = run_cli({"image-info", "--json", dir.file("a.png")});
    CHECK(j.exit_code == 0);
    CHECK(j.out.find("\"width\": 37") != std::string::npos);
}

TEST_CASE("image-info on bad files exits 1 with a clear message quickly", "[cli]") {
    test::TempDir dir;
    Image img = noise(64, 40, 3, 3);
    auto png = encode_png(img.view());
    test::write_text(dir.file("trunc.png"), std::string(png.begin(), png.begin() + 40));
    test::write_text(dir.file("text.png"), "this is a text file\n");
    test::write_text(dir.file("empty.png"), "");
    test::write_text(dir.file("huge.png"), png_with_size(100000, 100000));
    struct Case {
        std::string path, message;
    };
    std::vector<Case> cases = {
        {dir.file("trunc.png"), "truncated or corrupt PNG data"},
        {dir.file("text.png"), "not a recognised image (expected PNG, JPEG, TGA, BMP, GIF, PSD or PNM)"},
        {dir.file("empty.png"), "empty file, expected an image"},
        {dir.file("huge.png"), "image is 100000x100000, over the limit of 16384x16384"},
        {dir.path(), "is a directory, expected a file"},
        {dir.file("missing.png"), "cannot open: No such file or directory"},
    };
    for (const auto& c : cases) {
        auto t0 = std::chrono::steady_clock::now();
        auto r = run_cli({"image-info", c.path});
        double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        INFO(c.path << " -> " << r.err);
        CHECK(r.exit_code == 1);
        CHECK(r.err.rfind("facetex: " + c.path + ": error: ", 0) == 0);
        CHECK(r.err.find(c.message) != std::string::npos);
        CHECK(r.out.empty());
        CHECK(secs < 5.0);  // generous bound against a hang, not a timing assertion
    }
}

TEST_CASE("compare reports exactly the one differing pixel", "[cli]") {
    test::TempDir dir;
    Image a = noise(37, 23, 3, 11);
    Image b = a;
    b.pixel(5, 19)[2] = static_cast<std::uint8_t>(b.pixel(5, 19)[2] + 3);
    REQUIRE(save_png(dir.file("a.png"), a.view()).ok());
    REQUIRE(save_png(dir.file("b.png"), b.view()).ok());
    auto same = run_cli({"compare", dir.file("a.png"), dir.file("a.png")});
    CHECK(same.exit_code == 0);
    CHECK(same.out.find("pixels differing: 0 of 851") != std::string::npos);
    auto r = run_cli({"compare", dir.file("a.png"), dir.file("b.png"), "--diff", dir.file("d.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.out.find("pixels differing: 1 of 851\nmax abs diff: 3\n") != std::string::npos);
    CHECK(r.out.find("bbox: x 5..5, y 19..19 (first at 5,19)") != std::string::npos);
    auto tol = run_cli({"compare", "--tolerance", "3", "--json", dir.file("a.png"), dir.file("b.png")});
    CHECK(tol.exit_code == 0);
    CHECK(tol.out.find("\"bbox\": [\n    5,\n    19,\n    5,\n    19\n  ]") != std::string::npos);
    CHECK(tol.out.find("\"pass\": true") != std::string::npos);
    auto heat = load_image(dir.file("d.png"));
    REQUIRE(heat.ok());
    int lit = 0;
    for (int y = 0; y < heat->height; ++y)
        for (int x = 0; x < heat->width; ++x)
            if (heat->pixel(x, y)[0] | heat->pixel(x, y)[1] | heat->pixel(x, y)[2]) ++lit;
    CHECK(lit == 1);
    Image c = noise(36, 23, 3, 11);
    REQUIRE(save_png(dir.file("c.png"), c.view()).ok());
    auto shape = run_cli({"compare", dir.file("a.png"), dir.file("c.png")});
    CHECK(shape.exit_code == 1);
    CHECK(shape.err.find("shape 36x23x3 differs") != std::string::npos);
}

TEST_CASE("kill -9 during a large save leaves the old file or the complete new one", "[cli]") {
    test::TempDir dir;
    const std::string target = dir.file("big.bin");
    const std::string old_text = "old contents";
    REQUIRE(write_file_atomic(target, std::string_view(old_text)).ok());
    std::vector<std::uint8_t> big(48u << 20);
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 13);
    int replaced = 0;
    for (int trial = 0; trial < 8; ++trial) {
        pid_t pid = ::fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            for (;;) (void)write_file_atomic(target, big.data(), big.size());
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(3 + 37 * trial));
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        auto now = read_file(target);
        REQUIRE(now.ok());
        bool is_old = now->size() == old_text.size() && std::equal(now->begin(), now->end(), old_text.begin());
        bool is_new = *now == big;
        CHECK((is_old || is_new));
        if (is_new) ++replaced;
        // With O_TMPFILE the data is invisible until complete; only a kill in the instant between giving
        // the complete inode its temporary name and the rename can leave that name behind — and then it
        // holds the complete new contents, never a prefix.
        for (const std::string& name : dir.list()) {
            if (name == "big.bin") continue;
            CHECK(name.rfind("big.bin.tmp-", 0) == 0);
            auto left = read_file(dir.file(name));
            REQUIRE(left.ok());
            CHECK(*left == big);
            ::unlink(dir.file(name).c_str());
        }
    }
    INFO("trials that completed a replacement before the kill: " << replaced);
    // A PNG save is atomic in the same way.
    Image img = noise(1500, 1100, 4, 5);
    pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        (void)save_png(dir.file("img.png"), img.view());
        ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    auto names = dir.list();
    bool has_png = std::find(names.begin(), names.end(), "img.png") != names.end();
    if (has_png) {
        auto back = load_image(dir.file("img.png"));
        REQUIRE(back.ok());
        CHECK(back->data == img.data);
    }
    CHECK(names.size() == (has_png ? 2u : 1u));
}

TEST_CASE("head and synth -o DIR: a user's file is refused or carried over and never lost", "[cli]") {
    const std::vector<std::vector<std::string>> commands = {
        {"head", "--texture-size", "16", "--columns", "8", "--rows", "8"},
        {"synth", "--procedural", "--size", "16", "--supersample", "1"}};
    for (const auto& cmd : commands) {
        INFO(cmd[0]);
        test::TempDir tmp;
        const std::string mine = tmp.file("mine");
        REQUIRE(::mkdir(mine.c_str(), 0755) == 0);
        test::write_text(mine + "/thesis.txt", "draft\n");
        auto with = [&](std::vector<std::string> extra) {
            std::vector<std::string> a = cmd;
            a.insert(a.end(), extra.begin(), extra.end());
            return a;
        };
        // Refused before any work, nothing written.
        auto r = run_cli(with({"-o", mine}));
        CHECK(r.exit_code == 1);
        CHECK(r.err == "facetex: " + mine + ": error: exists and holds files facetex did not write: thesis.txt; use "
                       "--force to replace it (the old directory is then kept as " + mine + ".old-1)\n");
        CHECK(tmp.list() == std::vector<std::string>{"mine"});
        CHECK(test::list_dir(mine) == std::vector<std::string>{"thesis.txt"});
        // --force: the old directory moved aside whole.
        r = run_cli(with({"-o", mine, "--force"}));
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        CHECK(r.err.find("the old " + mine + " is now " + mine + ".old-1 (--force)\n") == 0);
        CHECK(test::read_text(mine + ".old-1/thesis.txt") == "draft\n");
        CHECK(test::file_exists(mine + "/texture.png"));
        CHECK_FALSE(test::file_exists(mine + "/thesis.txt"));
        // Its own output again: replaced, with a user's file in it carried over.
        test::write_text(mine + "/notes.txt", "notes\n");
        r = run_cli(with({"-o", mine}));
        REQUIRE(r.exit_code == 0);
        CHECK(r.err.find("kept in " + mine + " (not written by facetex): notes.txt\n") == 0);
        CHECK(test::read_text(mine + "/notes.txt") == "notes\n");
        CHECK(tmp.list() == std::vector<std::string>{"mine", "mine.old-1"});
        // A symlink or a file at DIR: clear errors, even with --force.
        REQUIRE(::symlink("mine", tmp.file("link").c_str()) == 0);
        r = run_cli(with({"-o", tmp.file("link"), "--force"}));
        CHECK(r.exit_code == 1);
        CHECK(r.err == "facetex: " + tmp.file("link") + ": error: is a symbolic link (to mine); facetex replaces "
                       "OUTDIR whole and does not follow links: give the directory itself or a new path\n");
        test::write_text(tmp.file("file"), "x");
        r = run_cli(with({"-o", tmp.file("file"), "--force"}));
        CHECK(r.exit_code == 1);
        CHECK(r.err == "facetex: " + tmp.file("file") + ": error: exists and is not a directory\n");
        CHECK(test::read_text(tmp.file("file")) == "x");
    }
    // One command's output is not another's to replace.
    test::TempDir tmp;
    auto r = run_cli({"head", "--texture-size", "16", "-o", tmp.file("h")});
    REQUIRE(r.exit_code == 0);
    r = run_cli({"synth", "--procedural", "--size", "16", "-o", tmp.file("h")});
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + tmp.file("h") + ": error: exists and holds the output of facetex head (head.json, "
                   "texture.png), not of facetex synth; use --force to replace it (the old directory is then kept as " +
                   tmp.file("h") + ".old-1)\n");
    // A head output written before markers existed is recognised by its head.json.
    REQUIRE(::unlink(tmp.file("h/.facetex").c_str()) == 0);
    r = run_cli({"head", "--texture-size", "16", "--quiet", "-o", tmp.file("h")});
    CHECK(r.exit_code == 0);
    CHECK(test::file_exists(tmp.file("h/.facetex")));
}
