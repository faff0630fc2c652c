// The test support itself (tests/test_support.cpp): a temporary directory that cannot be created fails the
// test (it never falls back to an existing folder, which its destructor would delete).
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
