// The CLI's run_main (src/cli/cli.hpp) called inside the test process, as the in-process legs of the determinism
// matrix run every golden test (FACETEX_TEST_CLI_IN_PROCESS: wasm32 cannot fork, qemu-i386 hangs in a forked
// child): it must be re-entrant. Each call prints only to the streams it is given, returns the exit status
// instead of exiting, and leaves nothing behind that changes the next call: the same command twice writes the
// same bytes as the real facetex process, and --threads is put back.
#include "test_support.hpp"

#include "cli.hpp"
#include "facetex/parallel.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

using namespace facetex;

namespace {

// run_main with two temporary files as its stdout and stderr; what each received.
struct InProcess {
    int status = -1;
    std::string out, err;
};
InProcess run_in_process(const std::vector<std::string>& args) {
    std::FILE* o = std::tmpfile();
    std::FILE* e = std::tmpfile();
    REQUIRE(o);
    REQUIRE(e);
    std::vector<std::string> argv = {"facetex"};
    argv.insert(argv.end(), args.begin(), args.end());
    InProcess r;
    r.status = cli::run_main(argv, o, e);
    for (auto [f, s] : {std::make_pair(o, &r.out), std::make_pair(e, &r.err)}) {
        std::rewind(f);
        char buf[4096];
        for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s->append(buf, n);
        std::fclose(f);
    }
    return r;
}

}  // namespace

TEST_CASE("run_main in process: exit statuses and messages on its own streams - --threads put back", "[cli]") {
    const int before = set_default_threads(5);
    auto v = run_in_process({"--threads", "3", "--version"});
    CHECK(v.status == 0);
    CHECK(v.out.rfind("facetex ", 0) == 0);
    CHECK(v.err.empty());
    CHECK(default_threads() == 5);  // --threads 3 held for that call only
    auto u = run_in_process({"--threads", "2", "no-such-command"});
    CHECK(u.status == 2);
    CHECK(u.out.empty());
    CHECK(u.err == "facetex: error: unknown command 'no-such-command' (see 'facetex --help')\n");
    auto b = run_in_process({"--threads", "0", "head"});
    CHECK(b.status == 2);
    CHECK(b.err == "facetex: error: option --threads: expected 1..1024, got '0'\n");
    auto m = run_in_process({"image-info", "/nonexistent/x.png"});
    CHECK(m.status == 1);
    CHECK(m.err.find("facetex: /nonexistent/x.png: error: ") == 0);
    CHECK(default_threads() == 5);
    CHECK(set_default_threads(before) == 5);
}

TEST_CASE("run_main in process: the same command twice writes the real facetex's bytes", "[cli]") {
    test::TempDir d;
    const std::vector<std::string> head = {"--quiet", "head", "--texture-size", "64", "-o"};
    auto a = head, b = head, c = head;
    a.push_back(d.file("a"));
    b.push_back(d.file("b"));
    c.push_back(d.file("c"));
    auto ra = run_in_process(a);
    INFO(ra.err);
    REQUIRE(ra.status == 0);
    auto rb = run_in_process(b);
    REQUIRE(rb.status == 0);
    auto rc = test::run_cli(c);  // the real process (in-process legs: run_main again)
    INFO(rc.err);
    REQUIRE(rc.exit_code == 0);
    CHECK(ra.out == rb.out);
    CHECK(ra.out == rc.out);
    const auto names = test::list_dir(d.file("a"));
    REQUIRE(names == test::list_dir(d.file("b")));
    REQUIRE(names == test::list_dir(d.file("c")));
    CHECK(std::find(names.begin(), names.end(), "texture.png") != names.end());
    for (const std::string& n : names) {
        INFO(n);
        const std::string bytes = test::read_text(d.file("a/" + n));
        CHECK(!bytes.empty());
        CHECK(bytes == test::read_text(d.file("b/" + n)));
        CHECK(bytes == test::read_text(d.file("c/" + n)));
    }
}
