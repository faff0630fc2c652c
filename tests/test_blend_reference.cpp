// facetex against the committed OpenCV 4.6 vectors of reference/blend/ (no OpenCV needed at test time).
#include "test_support.hpp"

#include "facetex/blend.hpp"
#include "facetex/io.hpp"
#include "facetex/pyramid.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <sstream>

using namespace facetex;

namespace {

std::string ref_path(const std::string& name) { return test::source_path("reference/blend/" + name); }

Image raw_u8(const std::string& name, int w, int h, int c) {
    auto bytes = read_file(ref_path(name));
    REQUIRE(bytes);
    Image img(w, h, c);
    REQUIRE(bytes->size() == img.data.size());
    std::memcpy(img.data.data(), bytes->data(), bytes->size());
    return img;
}

ImageS16 raw_s16(const std::string& name, int w, int h, int c) {
    auto bytes = read_file(ref_path(name));
    REQUIRE(bytes);
    ImageS16 img(w, h, c);
    REQUIRE(bytes->size() == img.size_bytes());
    for (std::size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>((*bytes)[2 * i] | ((*bytes)[2 * i + 1] << 8)));
    return img;
}

std::string sz(int w, int h, int c) { return std::to_string(w) + "x" + std::to_string(h) + "_c" + std::to_string(c); }

}  // namespace

TEST_CASE("pyr_down/pyr_up equal the committed OpenCV vectors (odd + tiny + thin sizes)", "[blend][pyramid]") {
    const int sizes[][3] = {{1, 1, 3}, {2, 5, 1}, {5, 2, 4}, {13, 7, 3}, {7, 13, 1}, {31, 17, 4}, {64, 3, 3}, {3, 64, 1}};
    int checked = 0;
    for (const auto& s : sizes) {
        const Image in = raw_u8("in_" + sz(s[0], s[1], s[2]) + ".raw", s[0], s[1], s[2]);
        const Image d = raw_u8("pyr_down_" + sz(s[0], s[1], s[2]) + ".raw", (s[0] + 1) / 2, (s[1] + 1) / 2, s[2]);
        const Image u = raw_u8("pyr_up_" + sz(s[0], s[1], s[2]) + ".raw", 2 * s[0], 2 * s[1], s[2]);
        INFO(sz(s[0], s[1], s[2]));
        CHECK(pyr_down(in.view()).data == d.data);
        CHECK(pyr_up(in.view()).data == u.data);
        CHECK(pyr_down_reference(in.view()).data == d.data);
        CHECK(pyr_up_reference(in.view()).data == u.data);
        checked += 4;
    }
    CHECK(checked == 32);
}

TEST_CASE("laplacian_pyramid equals the committed createLaplacePyr vectors", "[blend][pyramid]") {
    const Image in = raw_u8("lapin_40x24_c3.raw", 40, 24, 3);
    const LaplacianPyramid p = laplacian_pyramid(in.view(), 4);
    REQUIRE(p.bands.size() == 4);
    for (int k = 0; k < 4; ++k) {
        const ImageS16 want = raw_s16("lap_40x24_c3_L" + std::to_string(k) + ".raw", 40 >> k, 24 >> k, 3);
        CHECK(p.bands[static_cast<std::size_t>(k)].data == want.data);
    }
    CHECK(collapse(p).data == in.data);
}

TEST_CASE("GainModel::opencv equals the committed GainCompensator gains", "[blend][gain]") {
    std::vector<Image> imgs;
    for (int i = 0; i < 3; ++i) imgs.push_back(raw_u8("gain_img" + std::to_string(i) + "_24x32_c3.raw", 24, 32, 3));
    const Image full(24, 32, 1, 255);
    std::vector<BlendLayer> layers(3);
    for (int i = 0; i < 3; ++i) {
        layers[static_cast<std::size_t>(i)].image = imgs[static_cast<std::size_t>(i)].view();
        layers[static_cast<std::size_t>(i)].mask8 = full.view();
        layers[static_cast<std::size_t>(i)].x = 16 * i;
    }
    BlendOptions o;
    o.canvas_width = 56;
    o.canvas_height = 32;
    auto stats = overlap_stats(layers, o);
    REQUIRE(stats);
    GainSolveOptions so;
    so.model = GainModel::opencv;
    auto g = solve_gains(3, 3, *stats, so);
    REQUIRE(g);
    std::istringstream txt(test::read_text(ref_path("gains.txt")));
    std::string line;
    std::vector<double> want;
    while (std::getline(txt, line))
        if (line.rfind("gain[", 0) == 0) want.push_back(std::stod(line.substr(line.find('=') + 1)));
    REQUIRE(want.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) CHECK(std::fabs((*g)[i][0] - want[i]) < 1e-5);
    // The facetex model on the same data recovers the exposure ratios (1/0.8, 1/1.2) within 1%.
    auto f = solve_gains(3, 3, *stats);
    REQUIRE(f);
    CHECK(std::fabs((*f)[1][0] / (*f)[0][0] / 1.25 - 1.0) < 0.01);
    CHECK(std::fabs((*f)[2][0] / (*f)[0][0] * 1.2 - 1.0) < 0.01);
}
