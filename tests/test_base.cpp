// Foundation: images, PNG round trip, limits, errors, atomic writes, compare, JSON, SHA-256.
#include "test_support.hpp"

#include "facetex/charconv.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/parallel.hpp"
#include "facetex/sha256.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <stdexcept>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>
#include <cstring>

using namespace facetex;

namespace {
// 37x23 RGBA with no symmetry.
Image fixture(int w = 37, int h = 23, int c = 4) {
    Image img(w, h, c);
    std::uint32_t s = 12345;
    for (auto& v : img.data) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<std::uint8_t>(s >> 24);
    }
    return img;
}
}  // namespace

TEST_CASE("sha256 matches FIPS 180-4 test vectors", "[image]") {
    CHECK(sha256_hex("", 0) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(sha256_hex("abc", 3) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    const char* two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    CHECK(sha256_hex(two, std::strlen(two)) == "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    std::string million(1000000, 'a');
    Sha256 h;
    for (std::size_t i = 0; i < million.size(); i += 997) h.update(million.data() + i, std::min<std::size_t>(997, million.size() - i));
    CHECK(h.finish_hex() == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("PNG save/load round-trips every channel count", "[image]") {
    test::TempDir dir;
    for (int c = 1; c <= 4; ++c) {
        Image img = fixture(37, 23, c);
        std::string p = dir.file("img" + std::to_string(c) + ".png");
        REQUIRE(save_png(p, img.view()).ok());
        auto back = load_image(p);
        REQUIRE(back.ok());
        CHECK(back->width == 37);
        CHECK(back->height == 23);
        CHECK(back->channels == c);
        CHECK(back->data == img.data);
        auto info = probe_image(p);
        REQUIRE(info.ok());
        CHECK(info->format == "png");
        CHECK(info->bit_depth == 8);
    }
    // No temporary files are left behind.
    CHECK(dir.list() == std::vector<std::string>{"img1.png", "img2.png", "img3.png", "img4.png"});
}

TEST_CASE("views: crop and stride", "[image]") {
    Image img = fixture(11, 7, 3);
    auto v = img.view().crop(2, 3, 5, 4);
    CHECK(v.stride == 33);
    CHECK(v.pixel(0, 0) == img.pixel(2, 3));
    Image c = to_image(v);
    CHECK(c.width == 5);
    CHECK(c.height == 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x)
            for (int k = 0; k < 3; ++k) CHECK(c.pixel(x, y)[k] == img.pixel(x + 2, y + 3)[k]);
}

TEST_CASE("bad image files give clear errors", "[image]") {
    test::TempDir dir;
    Image img = fixture(64, 48, 3);
    auto png = encode_png(img.view());

    SECTION("missing file") {
        auto r = load_image(dir.file("nope.png"));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().file == dir.file("nope.png"));
        CHECK(r.error().message.find("cannot open") != std::string::npos);
    }
    SECTION("directory") {
        auto r = load_image(dir.path());
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message.find("directory") != std::string::npos);
    }
    SECTION("empty file") {
        test::write_text(dir.file("e.png"), "");
        auto r = load_image(dir.file("e.png"));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message.find("empty") != std::string::npos);
    }
    SECTION("text file named .png") {
        test::write_text(dir.file("t.png"), "hello, I am not a picture\n");
        auto r = load_image(dir.file("t.png"));
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message.find("not a recognised image") != std::string::npos);
    }
    SECTION("every truncation of a PNG fails cleanly or decodes") {
        for (std::size_t n = 1; n < png.size(); n += 7) {
            auto r = load_image_from_memory(png.data(), n, "trunc.png");
            CHECK_FALSE(r.ok());
        }
    }
    SECTION("header claiming 100000x100000") {
        auto big = png;
        // IHDR width/height are big-endian at bytes 16..23; the CRC no longer matches, which stb ignores.
        const std::uint32_t d = 100000;
        for (int k = 0; k < 2; ++k)
            for (int i = 0; i < 4; ++i) big[16 + 4 * k + i] = static_cast<std::uint8_t>(d >> (24 - 8 * i));
        auto r = load_image_from_memory(big.data(), big.size(), "big.png");
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message.find("over the limit") != std::string::npos);
    }
    SECTION("byte budget") {
        ImageLimits lim;
        lim.max_bytes = 64 * 48 * 3 - 1;
        auto r = load_image_from_memory(png.data(), png.size(), "x.png", 0, lim);
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().message.find("over the limit") != std::string::npos);
    }
}

TEST_CASE("compare reports exactly one differing pixel", "[image]") {
    Image a = fixture(37, 23, 3);
    Image b = a;
    b.pixel(29, 17)[1] = static_cast<std::uint8_t>(b.pixel(29, 17)[1] ^ 0x10);
    ImageDiff d = compare_images(a.view(), b.view());
    REQUIRE(d.same_shape);
    CHECK(d.pixels_differing == 1);
    CHECK(d.max_abs_diff == 16);
    CHECK(d.bbox_x0 == 29);
    CHECK(d.bbox_x1 == 29);
    CHECK(d.bbox_y0 == 17);
    CHECK(d.bbox_y1 == 17);
    CHECK(d.first_x == 29);
    CHECK(d.first_y == 17);
    CHECK(d.mse == Approx(256.0 / (37 * 23 * 3)));
    ImageDiff same = compare_images(a.view(), a.view());
    CHECK(same.pixels_differing == 0);
    CHECK(std::isinf(same.psnr));
    Image heat = diff_heatmap(a.view(), b.view());
    for (int y = 0; y < heat.height; ++y)
        for (int x = 0; x < heat.width; ++x) {
            bool lit = heat.pixel(x, y)[0] || heat.pixel(x, y)[1] || heat.pixel(x, y)[2];
            CHECK(lit == (x == 29 && y == 17));
        }
}

TEST_CASE("atomic write replaces or leaves the old file", "[image]") {
    test::TempDir dir;
    std::string p = dir.file("f.txt");
    REQUIRE(write_file_atomic(p, std::string_view("old")).ok());
    REQUIRE(write_file_atomic(p, std::string_view("new contents")).ok());
    CHECK(test::read_text(p) == "new contents");
    CHECK(dir.list() == std::vector<std::string>{"f.txt"});
    // Writing into a directory that does not exist fails and creates nothing.
    auto st = write_file_atomic(dir.file("no/such/dir/x"), std::string_view("x"));
    CHECK_FALSE(st.ok());
    CHECK(dir.list() == std::vector<std::string>{"f.txt"});
}

TEST_CASE("JSON parse and dump", "[image]") {
    auto j = parse_json(R"({"a": [1, 2.5, -3e2, true, null], "b": {"c": "x\u00e9\n"}, "d": 0.1})");
    REQUIRE(j.ok());
    CHECK(j->find("a")->items().size() == 5);
    CHECK(j->find("a")->items()[2].as_number() == -300.0);
    CHECK(j->find("b")->find("c")->as_string() == "x\xc3\xa9\n");
    CHECK(j->dump(-1) == R"({"a":[1,2.5,-300,true,null],"b":{"c":"x)" "\xc3\xa9" R"(\n"},"d":0.1})");
    auto bad = parse_json("{\n  \"a\": [1, 2,]\n}", "cam.json");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().to_string() == "cam.json:2:14: error: expected a value");
    auto dup = parse_json("{\"a\":1,\"a\":2}", "d.json");
    REQUIRE_FALSE(dup.ok());
    CHECK(dup.error().message == "duplicate key \"a\"");
    CHECK_FALSE(parse_json("01").ok());
    CHECK_FALSE(parse_json("[1] x").ok());
    CHECK_FALSE(parse_json("\"abc").ok());
}

TEST_CASE("parallel_for visits every item once for any thread count", "[image]") {
    for (int t : {1, 2, 7, 64}) {
        std::vector<std::atomic<int>> hits(1000);
        parallel_for(1000, t, [&](std::int64_t i) { hits[static_cast<std::size_t>(i)]++; });
        for (auto& h : hits) CHECK(h.load() == 1);
    }
}

TEST_CASE("parallel_for_blocked visits every item once with and without costs and reports slots", "[image]") {
    for (int t : {1, 2, 7, 64}) {
        for (int with_cost = 0; with_cost < 3; ++with_cost) {
            // Costs: none, uneven (one heavy item at the end), all zero (the last block takes everything).
            std::vector<std::int64_t> cost(1001, with_cost == 2 ? 0 : 1);
            if (with_cost == 1) cost.back() = 5000;
            std::vector<std::atomic<int>> hits(1001);
            std::vector<std::atomic<int>> slot_of(1001);
            parallel_for_blocked(1001, t, [&](std::int64_t i) {
                hits[std::size_t(i)]++;
                slot_of[std::size_t(i)] = parallel_slot();
            }, with_cost ? &cost : nullptr);
            INFO("threads " << t << " costs " << with_cost);
            for (auto& h : hits) CHECK(h.load() == 1);
            for (auto& s : slot_of) CHECK((s.load() >= 0 && s.load() < std::max(t, 1)));
        }
    }
    CHECK(parallel_slot() == 0);  // outside any loop, and restored after one
    // One thread: in item order on the caller.
    std::vector<std::int64_t> order;
    parallel_for_blocked(5, 1, [&](std::int64_t i) { order.push_back(i); });
    CHECK(order == std::vector<std::int64_t>{0, 1, 2, 3, 4});
    // Nested inside a dynamic loop (own threads), and the first exception rethrown.
    std::vector<std::atomic<int>> nested(12 * 17);
    parallel_for(12, 3, [&](std::int64_t i) {
        parallel_for_blocked(17, 2, [&](std::int64_t j) { nested[std::size_t(i * 17 + j)]++; });
    });
    for (auto& h : nested) CHECK(h.load() == 1);
    CHECK_THROWS_WITH(parallel_for_blocked(300, 2, [&](std::int64_t i) {
                          if (i == 7) throw std::runtime_error("item 7");
                      }),
                      "item 7");
}

TEST_CASE("parallel_for: nested loops + loops from several threads + exceptions + fork all work on the pool",
          "[image]") {
    // Nested: the inner loop finds the pool busy and uses threads of its own.
    std::vector<std::atomic<int>> hits(40 * 30);
    parallel_for(40, 4, [&](std::int64_t i) {
        parallel_for(30, 3, [&](std::int64_t j) { hits[std::size_t(i * 30 + j)]++; });
    });
    for (auto& h : hits) CHECK(h.load() == 1);
    // Two caller threads at once.
    std::atomic<std::int64_t> sum{0};
    std::thread other([&] {
        for (int r = 0; r < 50; ++r) parallel_for(100, 2, [&](std::int64_t i) { sum += i; });
    });
    for (int r = 0; r < 50; ++r) parallel_for(100, 3, [&](std::int64_t i) { sum += i; });
    other.join();
    CHECK(sum.load() == 100 * 4950);
    // The first exception is rethrown once every thread has stopped; the pool works afterwards.
    CHECK_THROWS_WITH(parallel_for(1000, 2, [&](std::int64_t i) {
                          if (i == 500) throw std::runtime_error("item 500");
                      }),
                      "item 500");
    std::atomic<int> n{0};
    parallel_for(64, 2, [&](std::int64_t) { ++n; });
    CHECK(n.load() == 64);
    // A forked child (which has none of the parent's pool threads) runs parallel loops of its own.
    if (test::under_emulator()) {
        WARN("SKIP: fork of a multi-threaded process under qemu-user (unreliable in the emulator itself)");
        return;
    }
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        ::alarm(20);
        std::atomic<int> c{0};
        parallel_for(256, 2, [&](std::int64_t) { ++c; });
        ::_exit(c.load() == 256 ? 0 : 1);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("check_reference refuses a case checked by a test whose name lacks the word", "[base]") {
    // tools/determinism-matrix --golden-only runs ctest -R golden: a case checked elsewhere would be missing there.
    const std::uint8_t byte = 7;
    const std::string e = facetex::test::check_reference_bytes("base/not_a_case", 1, 1, 1, &byte, 1, "none");
    CHECK(e == "golden case base/not_a_case is checked by the test 'check_reference refuses a case checked by a test "
               "whose name lacks the word', whose name lacks the word golden (tools/determinism-matrix --golden-only "
               "runs ctest -R golden)");
}

#if FACETEX_STD_FP_CHARCONV  // the reference: the standard functions (absent under emscripten)
// facetex/charconv.hpp: the portable conversions (used where the C++ library lacks the floating-point
// std::to_chars/from_chars: emscripten's libc++) give exactly the standard library's text and values: random bit
// patterns of both types, powers of two and ten, decimal-looking values, and every input shape of from_chars
// (signs, inf/nan spellings, missing digits, exponents without digits, overflow and underflow).
TEST_CASE("charconv: the portable to_chars and from_chars equal the standard ones", "[base]") {
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    auto next = [&]() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        return state;
    };
    auto text_std = [](auto v) {
        char b[400];
        auto r = std::to_chars(b, b + sizeof b, v);
        return std::string(b, r.ptr);
    };
    auto text_portable = [](auto v) {
        char b[400];
        auto r = facetex::portable::to_chars(b, b + sizeof b, v);
        return std::string(b, r.ptr);
    };
    std::size_t checked = 0;
    auto check_to = [&](auto v) {
        ++checked;
        const std::string a = text_std(v), b = text_portable(v);
        if (a != b) FAIL_CHECK("to_chars of " << a << ": portable '" << b << "'");
    };
    for (int i = 0; i < 40000; ++i) {
        const std::uint64_t u = next();
        double d;
        std::memcpy(&d, &u, sizeof d);
        const auto w = static_cast<std::uint32_t>(u >> 16);
        float f;
        std::memcpy(&f, &w, sizeof f);
        check_to(d);
        check_to(f);
        check_to(static_cast<double>(u % 100000000000ull) / 1000.0);
        check_to(static_cast<float>(u % 10000000ull) / 100.0f);
    }
    for (int e = -1080; e <= 1030; ++e) {
        check_to(std::ldexp(1.0, e));
        check_to(std::ldexp(1.0f, e / 7));
    }
    for (int e = -330; e <= 310; ++e) check_to(std::strtod(("1e" + std::to_string(e)).c_str(), nullptr));
    for (double v : {0.0, -0.0, 1e22, 1e21, 123456789012345680000.0, 1e-7, 5e-324, 1.7976931348623157e308, 0.001,
                     0.0001, 1e16, 12345678901234567.0, std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                     -std::numeric_limits<double>::quiet_NaN()})
        check_to(v);
    for (float v : {0.0f, -0.0f, 1e10f, 16777216.0f, 3.4028235e38f, 1e-45f, 0.3f, std::numeric_limits<float>::infinity()})
        check_to(v);
    CHECK(checked > 160000);

    auto check_from = [&](const std::string& s) {
        double d1 = 42, d2 = 42;
        float f1 = 42, f2 = 42;
        const char* b = s.data();
        const char* e = b + s.size();
        const auto r1 = std::from_chars(b, e, d1, std::chars_format::general);
        const auto r2 = facetex::portable::from_chars(b, e, d2);
        const auto q1 = std::from_chars(b, e, f1, std::chars_format::general);
        const auto q2 = facetex::portable::from_chars(b, e, f2);
        const bool dsame = std::memcmp(&d1, &d2, sizeof d1) == 0 || (std::isnan(d1) && std::isnan(d2) && std::signbit(d1) == std::signbit(d2));
        const bool fsame = std::memcmp(&f1, &f2, sizeof f1) == 0 || (std::isnan(f1) && std::isnan(f2) && std::signbit(f1) == std::signbit(f2));
        if (r1.ec != r2.ec || r1.ptr != r2.ptr || !dsame) FAIL_CHECK("from_chars<double> of '" << s << "'");
        if (q1.ec != q2.ec || q1.ptr != q2.ptr || !fsame) FAIL_CHECK("from_chars<float> of '" << s << "'");
    };
    for (const char* s : {"1e-400", "1e400", "4e-324", "2e-324", "3e-324", "2.4703282292062328e-324", "1e-310", "-1e-400",
                          "1e39", "1e-46", "1.4e-45", "0.7e-45", "inf", "-INFINITY", "infin", "InFiNiTy", "nan", "nan(abc)",
                          "nan(", "nan(a b)", "-nan", "NaN", "1e", "1e+", "1e-", ".5", "5.", ".", "-", "+1", " 1", "0x10",
                          "1.5e3x", "00012", "1E5", "-0", "0", "-0.0e0", "0e999999", "1e99999999999999999999",
                          "123456789012345678901234567890", "3.4028235e38", "3.4028236e38", "1.7976931348623159e308",
                          "-.e1", "e5", "--1", "1..2", "12.e3", "12.3.4", ""})
        check_from(s);
    for (int i = 0; i < 12000; ++i) {
        const std::uint64_t u = next();
        double d;
        std::memcpy(&d, &u, sizeof d);
        check_from(text_std(d));
        char c[64];
        std::snprintf(c, sizeof c, "%.*e", static_cast<int>(next() % 25), d);
        check_from(c);
        std::snprintf(c, sizeof c, "%.*f", static_cast<int>(next() % 8),
                      std::ldexp(static_cast<double>(next() % 1000000), static_cast<int>(next() % 60) - 40));
        check_from(c);
    }
}
#endif
