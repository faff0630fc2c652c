// Foundation: images, PNG round trip, limits, errors, atomic writes, compare, JSON, SHA-256.
#include "test_support.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/parallel.hpp"
#include "facetex/sha256.hpp"

#include <catch2/catch.hpp>

#include <atomic>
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
