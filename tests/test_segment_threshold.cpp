// Thresholds: Otsu bit-exact with OpenCV's THRESH_OTSU, BHT on hand-computed histograms, masks.
#include "test_support.hpp"

#include "facetex/threshold.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <fstream>
#include <sstream>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

using namespace facetex;

TEST_CASE("otsu: OpenCV's thresholds on the 6 reference histograms", "[segment][threshold]") {
    auto root = test::shared_data_or_skip("opencv-reference/otsu_cases.csv");
    if (!root) return;
    std::ifstream f(*root + "/opencv-reference/otsu_cases.csv");
    std::string line;
    std::getline(f, line);
    int cases = 0;
    while (std::getline(f, line)) {
        std::stringstream ss(line);
        std::string cell;
        std::vector<long long> v;
        while (std::getline(ss, cell, ',')) v.push_back(std::stoll(cell));
        REQUIRE(v.size() == 258);
        Histogram256 h{};
        std::uint64_t total = 0;
        for (int i = 0; i < 256; ++i) total += h[i] = static_cast<std::uint64_t>(v[2 + i]);
        CHECK(total == 64 * 64);
        INFO("case " << v[0]);
        CHECK(otsu_threshold(h) == v[1]);
        ++cases;
    }
    CHECK(cases == 6);
}

TEST_CASE("otsu: hand-computed cases and ties to the smallest t", "[segment][threshold]") {
    Histogram256 h{};
    CHECK(otsu_threshold(h) == 0);  // empty
    h[77] = 5;
    CHECK(otsu_threshold(h) == 0);  // one bin: never two classes
    h = {};
    h[0] = 1;
    h[255] = 1;
    CHECK(otsu_threshold(h) == 0);  // every t in 0..254 splits equally well; the smallest wins
    h = {};
    h[10] = 30;
    h[11] = 30;
    h[100] = 10;
    h[101] = 10;
    CHECK(otsu_threshold(h) == 11);
}

TEST_CASE("bht: hand-computed histograms", "[segment][threshold]") {
    Histogram256 h{};
    CHECK(bht_threshold(h) == 0);
    // Two spikes: the empty valley is closed from both sides (alternating ties) and ends in its middle.
    h[10] = 3;
    h[200] = 1;
    CHECK(bht_threshold(h) == 105);
    // Uniform over 0..3: s=0 e=3 m=1 wl=2 wr=2 -> tie, drop left -> m=2 wl=2 wr=1 -> drop left -> wl=wr=1
    // -> tie, drop right -> s=e=2.
    h = {};
    h[0] = h[1] = h[2] = h[3] = 1;
    CHECK(bht_threshold(h) == 2);
    // Heavy low mode: 5..7 weigh 12, 250 weighs 4; after both sides empty, alternation meets at 129.
    h = {};
    h[5] = 10;
    h[6] = 1;
    h[7] = 1;
    h[250] = 4;
    CHECK(bht_threshold(h) == 129);
    // min_count 5 trims the range to 5..5 (h[250] = 4 < 5).
    CHECK(bht_threshold(h, 5) == 5);
    h = {};
    h[40] = 1;
    h[50] = 9;
    h[51] = 9;
    h[60] = 1;
    // min_count 2: range 50..51, m = 50, wl = wr = 9 -> tie drops the left end -> s = e = 51.
    CHECK(bht_threshold(h, 2) == 51);
    // min_count 1: range 40..60, m = 50, wl = wr = 10 -> tie, drop 40 -> wr > wl, drop 60 -> tie, drop 59:
    // m falls to 49 moving bin 50 right (wl 0, wr 18) -> drop right down to e = 49 -> zero-weight ties
    // alternate from (41, 49): (42,49) (42,48) (43,48) (43,47) (44,47) (44,46) (45,46) (45,45).
    CHECK(bht_threshold(h, 1) == 45);
}

#ifdef FACETEX_HAVE_OPENCV
TEST_CASE("differential: cv::threshold THRESH_OTSU on random and bimodal images", "[segment][threshold][opencv]") {
    std::uint32_t seed = 42;
    auto next = [&] {
        seed = seed * 1664525u + 1013904223u;
        return seed >> 8;
    };
    for (int trial = 0; trial < 40; ++trial) {
        int w = 17 + trial * 3, h = 9 + trial % 7;
        cv::Mat img(h, w, CV_8UC1);
        int c0 = static_cast<int>(next() % 256), c1 = static_cast<int>(next() % 256), spread = 1 + trial % 40;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                int c = (next() & 1) ? c0 : c1;
                int v = trial % 5 == 0 ? static_cast<int>(next() % 256) : c + static_cast<int>(next() % spread) - spread / 2;
                img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::min(255, std::max(0, v)));
            }
        cv::Mat dst;
        double t = cv::threshold(img, dst, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
        Image ours(w, h, 1);
        std::memcpy(ours.data.data(), img.data, ours.data.size());
        INFO("trial " << trial);
        CHECK(otsu_threshold(channel_histogram(ours.view(), 0)) == static_cast<int>(t));
    }
}
#endif

TEST_CASE("channel_histogram with a mask counts only masked pixels", "[segment][threshold]") {
    Image img(5, 3, 3);
    Image mask(5, 3, 1);
    for (int i = 0; i < 15; ++i) {
        img.data[3 * i + 1] = static_cast<std::uint8_t>(i * 10);
        mask.data[i] = static_cast<std::uint8_t>(i % 2 ? 255 : 0);
    }
    Histogram256 all = channel_histogram(img.view(), 1);
    Histogram256 masked = channel_histogram(img.view(), 1, mask.view());
    std::uint64_t na = 0, nm = 0;
    for (int i = 0; i < 256; ++i) {
        na += all[i];
        nm += masked[i];
    }
    CHECK(na == 15);
    CHECK(nm == 7);
    CHECK(masked[10] == 1);
    CHECK(masked[20] == 0);
    CHECK(all[0] == 1);
}

TEST_CASE("reference/segment/otsu_ref.csv: 48 Otsu thresholds (made by tools/gen/gen_segment_ref with OpenCV)", "[segment][threshold]") {
    std::ifstream f(test::source_path("reference/segment/otsu_ref.csv"));
    REQUIRE(f.good());
    std::string line;
    int cases = 0;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'c') continue;
        std::stringstream ss(line);
        std::string cell;
        std::vector<long long> v;
        while (std::getline(ss, cell, ',')) v.push_back(std::stoll(cell));
        REQUIRE(v.size() == 4 + 256);
        Histogram256 h{};
        long long total = 0;
        for (int i = 0; i < 256; ++i) total += static_cast<long long>(h[static_cast<std::size_t>(i)] = static_cast<std::uint64_t>(v[4 + static_cast<std::size_t>(i)]));
        CHECK(total == v[1] * v[2]);
        INFO("case " << v[0]);
        CHECK(otsu_threshold(h) == v[3]);
        ++cases;
    }
    CHECK(cases == 48);
}
