// Colour conversions: OpenCV-exact 8-bit HSV (exhaustive hash, CSV, differential), float HSV, HSV -> RGB.
#include "test_support.hpp"

#include "facetex/color.hpp"
#include "facetex/sha256.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

using namespace facetex;

namespace {

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
    std::vector<std::vector<std::string>> rows;
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) cells.push_back(cell);
        rows.push_back(cells);
    }
    return rows;
}

// The 4096x4096 image holding every colour once: pixel i = (i >> 16, (i >> 8) & 255, i & 255).
Image all_colours() {
    Image img(4096, 4096, 3);
    for (std::uint32_t i = 0; i < (1u << 24); ++i) {
        img.data[3 * i] = static_cast<std::uint8_t>(i >> 16);
        img.data[3 * i + 1] = static_cast<std::uint8_t>(i >> 8);
        img.data[3 * i + 2] = static_cast<std::uint8_t>(i);
    }
    return img;
}

Image lcg_image(int w, int h, int c, std::uint32_t seed) {
    Image img(w, h, c);
    for (auto& v : img.data) {
        seed = seed * 1664525u + 1013904223u;
        v = static_cast<std::uint8_t>(seed >> 24);
    }
    return img;
}

}  // namespace

TEST_CASE("hsv tables: integer rounding equals OpenCV's double rounding - no ties", "[segment][color]") {
    const std::int32_t* sdiv = hsv_sdiv_table();
    const std::int32_t* h180 = hsv_hdiv_table(HueRange::deg180);
    const std::int32_t* h256 = hsv_hdiv_table(HueRange::full256);
    CHECK(sdiv[0] == 0);
    CHECK(h180[0] == 0);
    CHECK(h256[0] == 0);
    for (int i = 1; i < 256; ++i) {
        double a = (255 << 12) / (1. * i), b = (180 << 12) / (6. * i), c = (256 << 12) / (6. * i);
        CHECK(sdiv[i] == std::lrint(a));
        CHECK(h180[i] == std::lrint(b));
        CHECK(h256[i] == std::lrint(c));
        // No exact halves, so round-half-up / half-even / the SIMD float path all agree.
        CHECK(a - std::floor(a) != 0.5);
        CHECK(b - std::floor(b) != 0.5);
        CHECK(c - std::floor(c) != 0.5);
        // The AVX2 kernel's float quotient rounds to the same integer.
        CHECK(std::lrint(static_cast<float>(255 << 12) / static_cast<float>(i)) == sdiv[i]);
        CHECK(std::lrint(static_cast<float>(180 << 12) / static_cast<float>(6 * i)) == h180[i]);
        CHECK(std::lrint(static_cast<float>(256 << 12) / static_cast<float>(6 * i)) == h256[i]);
    }
    CHECK(sdiv[1] == 1044480);
    CHECK(sdiv[255] == 4096);
    CHECK(h180[1] == 122880);
    CHECK(h256[3] == 58254);
}

TEST_CASE("rgb->hsv 8-bit: all 2^24 colours hash to OpenCV 4.6 (both kernels and both ranges)", "[segment][color]") {
    Image img = all_colours();
    CHECK(sha256_hex(img.data.data(), img.data.size()) ==
          "95eeb80877c99cdcb38755b9bb5ed29066bf70e870ea6eff9ee30285bd4cd5b7");
    const char* want180 = "a5b38b214f65aed9d382cc07bf40311aff2e3e324c98da86df77bef285f224eb";
    const char* want256 = "979c0120c354e3bbd70c2b8b8979f05fdd13acfe78cdf86b680dba82f22b8c8b";
    Image fast180 = rgb_to_hsv(img.view(), HueRange::deg180, 0);
    CHECK(sha256_hex(fast180.data.data(), fast180.data.size()) == want180);
    Image fast256 = rgb_to_hsv(img.view(), HueRange::full256, 0);
    CHECK(sha256_hex(fast256.data.data(), fast256.data.size()) == want256);
    // The scalar reference over all colours too; compared byte for byte (cheaper than a second hash).
    Image ref180 = rgb_to_hsv_reference(img.view(), HueRange::deg180);
    CHECK(ref180.data == fast180.data);
    Image ref256 = rgb_to_hsv_reference(img.view(), HueRange::full256);
    CHECK(ref256.data == fast256.data);
    INFO("kernel: " << hsv_kernel_name());
}

TEST_CASE("rgb->hsv 8-bit: RGBA input - odd widths and row tails match the reference", "[segment][color]") {
    for (int w : {1, 15, 16, 17, 37, 63}) {
        for (int c : {3, 4}) {
            Image img = lcg_image(w, 5, c, static_cast<std::uint32_t>(w * 7 + c));
            for (HueRange r : {HueRange::deg180, HueRange::full256}) {
                Image fast = rgb_to_hsv(img.view(), r, 2);
                Image ref = rgb_to_hsv_reference(img.view(), r);
                REQUIRE(fast.data == ref.data);
                for (int y = 0; y < 5; ++y)
                    for (int x = 0; x < w; ++x) {
                        const std::uint8_t* p = img.pixel(x, y);
                        Hsv8 h = rgb_to_hsv8(p[0], p[1], p[2], r);
                        REQUIRE(ref.pixel(x, y)[0] == h.h);
                        REQUIRE(ref.pixel(x, y)[1] == h.s);
                        REQUIRE(ref.pixel(x, y)[2] == h.v);
                    }
            }
        }
    }
    // A cropped view (stride > width * channels).
    Image big = lcg_image(40, 9, 3, 99);
    ConstImageView crop = ConstImageView(big.view()).crop(3, 2, 33, 6);
    Image a = rgb_to_hsv(crop);
    Image packed = to_image(crop);
    Image b = rgb_to_hsv_reference(packed.view(), HueRange::deg180);
    CHECK(a.data == b.data);
}

TEST_CASE("rgb->hsv: the 10k OpenCV CSV (8-bit both ranges - float within 2e-5)", "[segment][color]") {
    auto root = test::shared_data_or_skip("opencv-reference/rgb2hsv_10k.csv");
    if (!root) return;
    auto rows = read_csv(*root + "/opencv-reference/rgb2hsv_10k.csv");
    REQUIRE(rows.size() == 10000);
    int bad8 = 0, badf = 0;
    for (const auto& r : rows) {
        REQUIRE(r.size() == 10);
        auto R = static_cast<std::uint8_t>(std::stoi(r[0])), G = static_cast<std::uint8_t>(std::stoi(r[1])),
             B = static_cast<std::uint8_t>(std::stoi(r[2]));
        Hsv8 a = rgb_to_hsv8(R, G, B, HueRange::deg180);
        Hsv8 f = rgb_to_hsv8(R, G, B, HueRange::full256);
        if (a.h != std::stoi(r[3]) || a.s != std::stoi(r[4]) || a.v != std::stoi(r[5]) || f.h != std::stoi(r[6]))
            ++bad8;
        HsvF hf = rgb_to_hsv_f(R / 255.0f, G / 255.0f, B / 255.0f);
        if (std::fabs(hf.h - std::stof(r[7])) > 2e-3f || std::fabs(hf.s - std::stof(r[8])) > 2e-5f ||
            std::fabs(hf.v - std::stof(r[9])) > 2e-5f)
            ++badf;
    }
    CHECK(bad8 == 0);
    CHECK(badf == 0);
}

namespace {
// OpenCV's scalar tail as compiled into its AVX2/FMA-dispatched function: GCC contracts 1 - s*h into one fused
// multiply-add there. facetex's definition has no contraction; this variant only explains the differences.
void hsv8_to_rgb_fma(Hsv8 hsv, std::uint8_t out[3], float hrange = 180.f) {
    static const int sector_data[6][3] = {{1, 3, 0}, {1, 0, 2}, {3, 0, 1}, {0, 2, 1}, {0, 1, 3}, {2, 1, 0}};
    float h = hsv.h * (6.f / hrange), s = hsv.s * (1.f / 255.f), v = hsv.v * (1.f / 255.f);
    float rgb[3] = {v, v, v};
    if (s != 0.f) {
        int sector = static_cast<int>(std::floor(h));
        h -= static_cast<float>(sector);
        if (sector >= 6) {
            sector = 0;
            h = 0.f;
        }
        float tab[4] = {v, v * (1.f - s), v * std::fma(-s, h, 1.f), v * std::fma(-s, 1.f - h, 1.f)};
        rgb[2] = tab[sector_data[sector][0]];
        rgb[1] = tab[sector_data[sector][1]];
        rgb[0] = tab[sector_data[sector][2]];
    }
    for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(std::lrint(rgb[c] * 255.f));
}
}  // namespace

TEST_CASE("hsv->rgb 8-bit: OpenCV's scalar (rounding) definition on the 10k CSV", "[segment][color]") {
    auto root = test::shared_data_or_skip("opencv-reference/hsv2rgb_10k.csv");
    if (!root) return;
    auto rows = read_csv(*root + "/opencv-reference/hsv2rgb_10k.csv");
    REQUIRE(rows.size() == 10000);
    int bad_tail = 0, bad_tail_fma = 0, simd_diff = 0, simd_far = 0;
    std::vector<std::string> differing;
    for (const auto& r : rows) {
        REQUIRE(r.size() == 9);
        Hsv8 h{static_cast<std::uint8_t>(std::stoi(r[0])), static_cast<std::uint8_t>(std::stoi(r[1])),
               static_cast<std::uint8_t>(std::stoi(r[2]))};
        std::uint8_t rgb[3], fma[3];
        hsv8_to_rgb(h, rgb);
        hsv8_to_rgb_fma(h, fma);
        bool differs = false;
        for (int c = 0; c < 3; ++c) {
            if (rgb[c] != std::stoi(r[6 + c])) differs = true;
            if (fma[c] != std::stoi(r[6 + c])) ++bad_tail_fma;
            int d = std::abs(rgb[c] - std::stoi(r[3 + c]));
            if (d) ++simd_diff;
            if (d > 1) ++simd_far;
        }
        if (differs) {
            ++bad_tail;
            differing.push_back(r[0] + "," + r[1] + "," + r[2]);
        }
    }
    // Exactly two triples differ from OpenCV's tail, both explained by its fused multiply-add (the CSV was
    // produced on an FMA machine); with the fused variant every row matches.
    CHECK(bad_tail == 2);
    CHECK(differing == std::vector<std::string>{"45,85,153", "105,51,255"});
    CHECK(bad_tail_fma == 0);
    CHECK(simd_far == 0);  // OpenCV's truncating SIMD body is within 1
    CHECK(simd_diff > 0);  // and does differ: the position dependence the header documents
}

TEST_CASE("float hsv round trip and known colours", "[segment][color]") {
    HsvF red = rgb_to_hsv_f(1, 0, 0), green = rgb_to_hsv_f(0, 1, 0), blue = rgb_to_hsv_f(0, 0, 1);
    CHECK(red.h == 0.f);
    CHECK(std::fabs(green.h - 120.f) < 1e-3f);
    CHECK(std::fabs(blue.h - 240.f) < 1e-3f);
    CHECK(std::fabs(green.s - 1.f) < 1e-6f);
    ImageF32 img(7, 3, 3);
    std::uint32_t s = 7;
    for (auto& v : img.data) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<float>(s >> 8) / 16777216.0f;
    }
    ImageF32 back = hsv_to_rgb_f32(rgb_to_hsv_f32(img));
    for (std::size_t i = 0; i < img.data.size(); ++i) CHECK(std::fabs(back.data[i] - img.data[i]) < 1e-5f);
    Hsv8 k{60, 200, 180};
    std::uint8_t rgb[3];
    hsv8_to_rgb(k, rgb);
    CHECK(int(rgb[0]) == 39);
    CHECK(int(rgb[1]) == 180);
    CHECK(int(rgb[2]) == 39);
}

#ifdef FACETEX_HAVE_OPENCV
TEST_CASE("differential: cv::cvtColor RGB2HSV(_FULL) and HSV2RGB on random images", "[segment][color][opencv]") {
    cv::setNumThreads(1);
    for (int trial = 0; trial < 4; ++trial) {
        int w = 61 + trial * 17, h = 13 + trial;
        Image img = lcg_image(w, h, 3, 1234u + static_cast<std::uint32_t>(trial));
        cv::Mat src(h, w, CV_8UC3, img.data.data());
        for (HueRange r : {HueRange::deg180, HueRange::full256}) {
            cv::Mat dst;
            cv::cvtColor(src, dst, r == HueRange::deg180 ? cv::COLOR_RGB2HSV : cv::COLOR_RGB2HSV_FULL);
            Image ours = rgb_to_hsv(img.view(), r);
            REQUIRE(std::memcmp(dst.data, ours.data.data(), ours.data.size()) == 0);
            // HSV -> RGB: OpenCV is within 1 of the rounding definition at every position.
            cv::Mat back;
            cv::cvtColor(dst, back, r == HueRange::deg180 ? cv::COLOR_HSV2RGB : cv::COLOR_HSV2RGB_FULL);
            Image ob = hsv_to_rgb(ours.view(), r);
            int far = 0;
            for (std::size_t i = 0; i < ob.data.size(); ++i)
                if (std::abs(int(ob.data[i]) - int(back.data[i])) > 1) ++far;
            CHECK(far == 0);
        }
    }
}
#endif

TEST_CASE("reference/segment/hsv_ref.csv: forward exact - inverse = scalar (made by tools/gen/gen_segment_ref with OpenCV)",
          "[segment][color]") {
    auto rows = read_csv(test::source_path("reference/segment/hsv_ref.csv"));
    REQUIRE(rows.size() == 4097);  // the '#' provenance line is skipped as the header; the column header is row 0
    rows.erase(rows.begin());
    int fwd_bad = 0, inv_same = 0, inv_fma_only = 0, inv_bad = 0;
    for (const auto& r : rows) {
        REQUIRE(r.size() == 13);
        int v[13];
        for (int i = 0; i < 13; ++i) v[i] = std::stoi(r[static_cast<std::size_t>(i)]);
        auto R = static_cast<std::uint8_t>(v[0]), G = static_cast<std::uint8_t>(v[1]), B = static_cast<std::uint8_t>(v[2]);
        Hsv8 a = rgb_to_hsv8(R, G, B), f = rgb_to_hsv8(R, G, B, HueRange::full256);
        if (a.h != v[3] || a.s != v[4] || a.v != v[5] || f.h != v[6]) ++fwd_bad;
        for (int full = 0; full < 2; ++full) {
            Hsv8 in = full ? Hsv8{static_cast<std::uint8_t>(v[6]), static_cast<std::uint8_t>(v[4]), static_cast<std::uint8_t>(v[5])}
                           : Hsv8{static_cast<std::uint8_t>(v[3]), static_cast<std::uint8_t>(v[4]), static_cast<std::uint8_t>(v[5])};
            std::uint8_t ours[3], fused[3];
            hsv8_to_rgb(in, ours, full ? HueRange::full256 : HueRange::deg180);
            hsv8_to_rgb_fma(in, fused, full ? 255.f : 180.f);
            const int* want = v + (full ? 10 : 7);
            bool same = ours[0] == want[0] && ours[1] == want[1] && ours[2] == want[2];
            bool fma_same = fused[0] == want[0] && fused[1] == want[1] && fused[2] == want[2];
            if (same) ++inv_same;
            else if (fma_same) ++inv_fma_only;
            else ++inv_bad;
        }
    }
    CHECK(fwd_bad == 0);
    CHECK(inv_bad == 0);  // every inverse equals the scalar definition, or its fused variant where OpenCV's
    CHECK(inv_same >= 8000);  // build contracted 1 - s*h (an FMA machine); those rare cases are counted here
    INFO("inverse: " << inv_same << " identical, " << inv_fma_only << " differ only by OpenCV's FMA contraction");
    CHECK(inv_fma_only < 40);
}
