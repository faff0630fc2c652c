// The test support itself (tests/test_support.cpp): a temporary directory that cannot be created fails the
// test (it never falls back to an existing folder, which its destructor would delete), and a missing
// component is a skip on a workstation but a failure in CI.
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

using namespace facetex;

namespace {

// Sets an environment variable for the lifetime of the object, then restores it.
struct ScopedEnv {
    std::string name, old;
    bool had = false;
    ScopedEnv(const std::string& n, const std::string& value) : name(n) {
        const char* v = std::getenv(n.c_str());
        had = v != nullptr;
        if (had) old = v;
        ::setenv(n.c_str(), value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (had) ::setenv(name.c_str(), old.c_str(), 1);
        else ::unsetenv(name.c_str());
    }
};

const char* const kProbe = "support: a check that needs the shared data (hidden - run by the CI test below)";

}  // namespace

TEST_CASE("TempDir: a directory that cannot be created fails the test and deletes nothing", "[cli][support]") {
    std::string made;
    {
        test::TempDir ok;
        made = ok.path();
        CHECK(made.find("/facetex-test-") != std::string::npos);
        CHECK(test::file_exists(made));
    }
    CHECK_FALSE(test::file_exists(made));
    {
        ScopedEnv tmp("TMPDIR", "/nonexistent-facetex-tmpdir");
        CHECK_THROWS_WITH([] { test::TempDir d; }(),
                          "TempDir: cannot create a directory from /nonexistent-facetex-tmpdir/facetex-test-XXXXXX: "
                          "No such file or directory");
    }
    CHECK(test::file_exists("/tmp"));
}

TEST_CASE(kProbe, "[.][support]") {
    auto data = test::shared_data_or_skip("support probe");
    if (!data) return;
    CHECK(test::file_exists(*data + "/README.md"));
}

TEST_CASE("missing shared data: SKIP on a workstation - a failure under CI=true", "[cli][support]") {
    auto probe = [](const std::string& ci) {
        return test::run_self({kProbe, "-w", "NoTests", "-r", "compact"},
                              {"FACETEX_SHARED_DATA=/nonexistent-facetex-data", "CI=" + ci});
    };
    test::CliResult r = probe("");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("SKIP: support probe: shared data not found") != std::string::npos);
    CHECK(probe("false").exit_code == 0);
    r = probe("true");
    INFO(r.out << r.err);
    CHECK(r.exit_code != 0);
    CHECK(r.out.find("required component missing in CI (CI is set, so this is a failure, not a skip): support probe: "
                     "shared data not found") != std::string::npos);
    CHECK(r.out.find("SKIP") == std::string::npos);
    // A filter that matches no case fails under -w NoTests (how every CTest test is run).
    r = test::run_self({"no such test case", "-w", "NoTests", "-r", "compact"}, {});
    CHECK(r.exit_code != 0);
    CHECK(r.out.find("No test cases matched 'no such test case'") != std::string::npos);
}
