// Texture-stage building blocks: hole filling, gutters, erosion, metrics, figures.
#include "test_support.hpp"

#include "facetex/texture.hpp"

#include <catch2/catch.hpp>

using namespace facetex;

TEST_CASE("dilate_gutter extends valid colours by rounded means", "[texture]") {
    Image img(5, 3, 3), mask(5, 3, 1);
    img.pixel(1, 1)[0] = 10;
    img.pixel(2, 1)[0] = 21;
    mask.pixel(1, 1)[0] = mask.pixel(2, 1)[0] = 255;
    dilate_gutter(img, mask, 1);
    CHECK(img.pixel(0, 0)[0] == 10);          // only (1,1) is a neighbour
    CHECK(img.pixel(1, 0)[0] == 16);          // (10 + 21 + 1) / 2
    CHECK(img.pixel(3, 2)[0] == 21);
    CHECK(img.pixel(4, 1)[0] == 0);           // two away: untouched after one pass
    CHECK(mask.pixel(4, 1)[0] == 0);
    dilate_gutter(img, mask, 5);
    CHECK(mask.pixel(4, 1)[0] == 255);
    CHECK(img.pixel(4, 1)[0] == 21);
}

TEST_CASE("push_pull_fill fills every hole and keeps valid texels", "[texture]") {
    Image img(37, 23, 3), mask(37, 23, 1);
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x)
            if ((x * 7 + y * 3) % 11 == 0 || (x > 20 && y < 5)) {
                mask.pixel(x, y)[0] = 255;
                for (int k = 0; k < 3; ++k) img.pixel(x, y)[k] = static_cast<std::uint8_t>(x * 5 + y * 3 + k * 40);
            }
    Image orig = img;
    REQUIRE(push_pull_fill(img, mask));
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x) {
            if (mask.pixel(x, y)[0]) {
                for (int k = 0; k < 3; ++k) CHECK(img.pixel(x, y)[k] == orig.pixel(x, y)[k]);
            } else {
                // A smooth ramp is filled with values close to the ramp.
                const int want = x * 5 + y * 3;
                CHECK(std::abs(int(img.pixel(x, y)[0]) - want) < 40);
            }
        }
    Image empty(4, 4, 3), none(4, 4, 1);
    CHECK_FALSE(push_pull_fill(empty, none));
    // A constant colour fills to exactly that colour.
    Image c(9, 7, 3, 0), m(9, 7, 1, 0);
    c.pixel(4, 3)[0] = 200;
    c.pixel(4, 3)[1] = 100;
    c.pixel(4, 3)[2] = 50;
    m.pixel(4, 3)[0] = 255;
    REQUIRE(push_pull_fill(c, m));
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) {
            CHECK(c.pixel(x, y)[0] == 200);
            CHECK(c.pixel(x, y)[2] == 50);
        }
}

TEST_CASE("erode_mask removes the border ring", "[texture]") {
    Image m(7, 5, 1, 255);
    Image e = erode_mask(m, 1);
    int on = 0;
    for (auto v : e.data) on += v ? 1 : 0;
    CHECK(on == 5 * 3);
    CHECK(e.pixel(0, 0)[0] == 0);
    CHECK(e.pixel(1, 1)[0] == 255);
    CHECK(erode_mask(m, 3).data == std::vector<std::uint8_t>(35, 0));
}

TEST_CASE("error_stats and PSNR", "[texture]") {
    Image a(4, 3, 3, 100), b(4, 3, 3, 100), mask(4, 3, 1, 255);
    b.pixel(2, 1)[0] = 110;
    b.pixel(3, 2)[1] = 89;
    auto s = error_stats(a.view(), b.view(), mask.view(), 3);
    CHECK(s.pixels == 12);
    CHECK(s.sum_sq == 100 + 121);
    CHECK(s.off_by_10 == 1);
    CHECK(s.psnr(3) == Approx(10 * std::log10(255.0 * 255.0 / (221.0 / 36.0))).epsilon(1e-12));
    mask.pixel(3, 2)[0] = 0;
    CHECK(error_stats(a.view(), b.view(), mask.view(), 3).sum_sq == 100);
}

TEST_CASE("CIE76 delta E of known colours", "[texture]") {
    const std::uint8_t white[3] = {255, 255, 255}, black[3] = {0, 0, 0}, red[3] = {255, 0, 0};
    double lab[3];
    srgb_to_lab(white, lab);
    CHECK(lab[0] == Approx(100.0).margin(1e-4));
    CHECK(lab[1] == Approx(0.0).margin(1e-3));
    srgb_to_lab(red, lab);
    CHECK(lab[0] == Approx(53.24).margin(0.01));
    CHECK(lab[1] == Approx(80.09).margin(0.01));
    CHECK(lab[2] == Approx(67.20).margin(0.01));
    CHECK(delta_e76(white, black) == Approx(100.0).margin(1e-4));
}

TEST_CASE("contact sheet draws panels and labels", "[texture]") {
    std::vector<SheetPanel> panels(3);
    panels[0] = {"red", Image(40, 20, 3, 0)};
    for (int i = 0; i < 40 * 20; ++i) panels[0].image.data[static_cast<std::size_t>(i) * 3] = 255;
    panels[1] = {"grey alpha", Image(10, 30, 2, 128)};
    panels[2] = {"empty", Image()};
    Image sheet = contact_sheet(panels, 2, 64, 48);
    CHECK(sheet.width == 8 + 2 * 72);
    CHECK(sheet.height == 8 + 2 * (48 + text_height("Ag", 2) + 6 + 8));
    // The red panel is scaled to 64x32 and centred in its cell.
    CHECK(sheet.pixel(8 + 32, 8 + 24)[0] == 255);
    CHECK(sheet.pixel(8 + 32, 8 + 24)[1] == 0);
    CHECK(sheet.pixel(8 + 32, 8 + 4)[0] == 40);  // background above it
    // Labels put light pixels under the cells.
    int lit = 0;
    for (int y = 8 + 48; y < 8 + 48 + 30; ++y)
        for (int x = 8; x < 8 + 64; ++x) lit += sheet.pixel(x, y)[0] == 235 ? 1 : 0;
    CHECK(lit > 20);
    CHECK(text_width("abc", 2) > 0);
}

TEST_CASE("contact sheet of the panels' thumbnails is the same sheet byte for byte", "[texture]") {
    // Shrunk (box), enlarged (nearest), wide, tall and exactly fitting panels; grey, grey+alpha, RGB, RGBA.
    const int sizes[][3] = {{200, 90, 3}, {10, 30, 2}, {64, 48, 4}, {7, 300, 1}, {333, 41, 3}, {1, 1, 4}};
    std::vector<SheetPanel> panels, thumbs;
    std::uint32_t seed = 12345;
    for (const auto& sz : sizes) {
        Image img(sz[0], sz[1], sz[2]);
        for (auto& b : img.data) {
            seed = seed * 1664525u + 1013904223u;
            b = static_cast<std::uint8_t>(seed >> 24);
        }
        Image t = sheet_thumbnail(img.view(), 64, 48);
        CHECK((t.width == 64 || t.height == 48));
        CHECK(sheet_thumbnail(t.view(), 64, 48).data == t.data);  // a thumbnail is its own thumbnail
        panels.push_back({"p", std::move(img)});
        thumbs.push_back({"p", std::move(t)});
    }
    CHECK(contact_sheet(panels, 4, 64, 48).data == contact_sheet(thumbs, 4, 64, 48).data);
}

namespace {

// A 71×45 RGB fixture (a fixed LCG) whose mask has scattered points and a few solid blocks, so gutters meet.
void gutter_fixture(Image& img, Image& mask) {
    img = Image(71, 45, 3);
    mask = Image(71, 45, 1);
    std::uint32_t s = 987654321u;
    auto next = [&]() {
        s = s * 1664525u + 1013904223u;
        return s >> 8;
    };
    for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<std::uint8_t>(next() & 255u);
    for (int y = 0; y < 45; ++y)
        for (int x = 0; x < 71; ++x) {
            const bool block = (x > 5 && x < 19 && y > 3 && y < 15) || (x > 40 && x < 44 && y > 20);
            if (block || next() % 97 == 0) mask.pixel(x, y)[0] = 255;
        }
}

// SPEC.md §6.8's dilation as written: pass by pass, each reading a snapshot of the previous pass.
void dilate_by_passes(Image& img, Image& mask, int passes) {
    for (int p = 0; p < passes; ++p) {
        const Image snap = img, snap_mask = mask;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                if (snap_mask.pixel(x, y)[0]) continue;
                int sum[3] = {0, 0, 0}, n = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= img.width || yy >= img.height ||
                            !snap_mask.pixel(xx, yy)[0])
                            continue;
                        for (int k = 0; k < 3; ++k) sum[k] += snap.pixel(xx, yy)[k];
                        ++n;
                    }
                if (!n) continue;
                for (int k = 0; k < 3; ++k) img.pixel(x, y)[k] = static_cast<std::uint8_t>((sum[k] + n / 2) / n);
                mask.pixel(x, y)[0] = 255;
            }
    }
}

}  // namespace

TEST_CASE("dilate_gutter by rows equals the pass-by-pass definition - for any thread count", "[texture]") {
    Image img0, mask0;
    gutter_fixture(img0, mask0);
    for (int passes : {1, 2, 3, 8, 40}) {
        Image ref = img0, ref_mask = mask0;
        dilate_by_passes(ref, ref_mask, passes);
        for (int threads : {1, 2, 3}) {
            INFO("passes " << passes << ", threads " << threads);
            Image img = img0, mask = mask0;
            dilate_gutter(img, mask, passes, threads);
            CHECK(img.data == ref.data);
            CHECK(mask.data == ref_mask.data);
        }
    }
}

TEST_CASE("push_pull_fill gives the same bytes on 1 - 2 - 3 threads", "[texture]") {
    Image img0, mask0;
    gutter_fixture(img0, mask0);
    Image one = img0;
    REQUIRE(push_pull_fill(one, mask0, 1));
    for (std::size_t i = 0; i < mask0.data.size(); ++i)
        if (mask0.data[i])
            for (int k = 0; k < 3; ++k) REQUIRE(one.data[i * 3 + k] == img0.data[i * 3 + k]);  // valid texels kept
    for (int threads : {2, 3}) {
        Image img = img0;
        REQUIRE(push_pull_fill(img, mask0, threads));
        CHECK(img.data == one.data);
    }
}
