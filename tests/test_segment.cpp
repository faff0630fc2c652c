// Green-screen segmentation: synthetic scenes with known masks, the shared OpenGL captures, the real skull
// photos (dark background), reference path vs fast path, thread invariance, CLI outputs and errors.
#include "test_support.hpp"

#include "facetex/json.hpp"
#include "facetex/segment.hpp"
#include "facetex/threshold.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>

using namespace facetex;

namespace {

struct Scene {
    Image rgb;
    Image truth;  // 255 where coverage >= 1/2
};

// A bust on a green screen, all integer arithmetic (so the PNG bytes are the same everywhere): head ellipse
// plus neck rectangle reaching the bottom edge, 4x4 supersampled coverage, gradient green backdrop with a
// shadow and sensor noise, dark "hair" on top, green spill on the outer 2 px of the subject, a key-green
// patch inside the face (a hole the cleanup must fill) and three dust specks on the backdrop (removed).
Scene synthetic_scene(int w, int h, std::uint32_t seed) {
    Scene s{Image(w, h, 3), Image(w, h, 1)};
    std::vector<int> cov(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    // Geometry in 1/8 pixel units; samples at 8x + 2i + 1, i = 0..3.
    const long long cx = 8LL * w / 2, cy = 8LL * h * 42 / 100, rx = 8LL * w * 22 / 100, ry = 8LL * h * 28 / 100;
    const long long nx0 = 8LL * w * 42 / 100, nx1 = 8LL * w * 58 / 100, ny0 = 8LL * h * 60 / 100;
    auto inside = [&](long long X, long long Y) {
        long long dx = X - cx, dy = Y - cy;
        if (dx * dx * ry * ry + dy * dy * rx * rx <= rx * rx * ry * ry) return true;
        return X >= nx0 && X < nx1 && Y >= ny0;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int c = 0;
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) c += inside(8LL * x + 2 * i + 1, 8LL * y + 2 * j + 1) ? 1 : 0;
            cov[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = c;
            s.truth.pixel(x, y)[0] = c >= 8 ? 255 : 0;
        }
    auto covat = [&](int x, int y) {
        return cov[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
    };
    auto noise = [&] {
        seed = seed * 1664525u + 1013904223u;
        return static_cast<int>((seed >> 24) % 11) - 5;
    };
    auto sat = [](int v) { return static_cast<std::uint8_t>(std::min(255, std::max(0, v))); };
    const int patch_x = w / 2, patch_y = h * 45 / 100, patch_r = std::max(2, w * 3 / 100);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Backdrop: gradient, shadow to the right of the subject, noise.
            int br = 40 + 20 * y / h, bg = 150 + 50 * x / w, bb = 60 + 15 * x / w;
            if (x >= w * 72 / 100 && x < w * 90 / 100 && y >= h * 30 / 100 && y < h * 90 / 100) {
                br = br * 3 / 5;
                bg = bg * 3 / 5;
                bb = bb * 3 / 5;
            }
            // Subject: skin, dark hair on the top quarter of the head.
            int fr = 190 - 30 * y / h, fg = 130 - 20 * y / h, fb = 110;
            if (y < h * 42 / 100 - h * 28 / 100 / 2) {
                fr = 60;
                fg = 45;
                fb = 35;
            }
            int c = covat(x, y);
            if (c == 16) {
                bool near_edge = false;
                for (int dy = -2; dy <= 2; ++dy)
                    for (int dx = -2; dx <= 2; ++dx) {
                        int xx = x + dx, yy = y + dy;
                        if (xx >= 0 && yy >= 0 && xx < w && yy < h && covat(xx, yy) < 16) near_edge = true;
                    }
                if (near_edge) fg += 30;  // green spill
                int px = x - patch_x, py = y - patch_y;
                if (px * px + py * py <= patch_r * patch_r) {
                    fr = 50;
                    fg = 170;
                    fb = 60;
                }
            }
            int r = (c * fr + (16 - c) * br + 8) / 16, g = (c * fg + (16 - c) * bg + 8) / 16,
                b = (c * fb + (16 - c) * bb + 8) / 16;
            std::uint8_t* p = s.rgb.pixel(x, y);
            p[0] = sat(r + noise());
            p[1] = sat(g + noise());
            p[2] = sat(b + noise());
        }
    // Dust specks on the backdrop (2x2, brown), not part of the truth.
    for (int k = 0; k < 3; ++k) {
        static const int fx[3] = {8, 88, 12}, fy[3] = {85, 15, 20};
        int x0 = w * fx[k] / 100, y0 = h * fy[k] / 100;
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                std::uint8_t* p = s.rgb.pixel(x0 + dx, y0 + dy);
                p[0] = 120;
                p[1] = 80;
                p[2] = 60;
            }
    }
    return s;
}

struct Scores {
    double iou = 0;
    int max_boundary_distance = 0;  // Chebyshev distance of the worst misclassified pixel to the true boundary
    std::uint64_t wrong = 0;
};

// Compares matte >= 128 with truth >= 128.
Scores score(const Image& matte, const Image& truth) {
    const int w = truth.width, h = truth.height;
    Scores sc;
    std::uint64_t inter = 0, uni = 0;
    for (std::size_t i = 0; i < truth.data.size(); ++i) {
        bool a = matte.data[i] >= 128, b = truth.data[i] >= 128;
        inter += a && b;
        uni += a || b;
    }
    sc.iou = static_cast<double>(inter) / static_cast<double>(uni);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool a = matte.pixel(x, y)[0] >= 128, b = truth.pixel(x, y)[0] >= 128;
            if (a == b) continue;
            ++sc.wrong;
            // Distance to the nearest pixel of the other true class, up to 8.
            int best = 9;
            for (int dy = -8; dy <= 8; ++dy)
                for (int dx = -8; dx <= 8; ++dx) {
                    int xx = x + dx, yy = y + dy;
                    if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
                    if ((truth.pixel(xx, yy)[0] >= 128) != b) best = std::min(best, std::max(std::abs(dx), std::abs(dy)));
                }
            sc.max_boundary_distance = std::max(sc.max_boundary_distance, best);
        }
    return sc;
}

// Pixels of the cut-out with alpha > 0, within `r` px of the matte's edge, whose G exceeds max(R,B) + tol.
std::uint64_t spill_pixels(const Image& cutout, const Image& matte, int r, int tol) {
    Image dil = dilate_square(matte.view(), r), ero = erode_square(matte.view(), r);
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < matte.data.size(); ++i) {
        if (dil.data[i] == ero.data[i]) continue;
        const std::uint8_t* p = &cutout.data[4 * i];
        if (p[3] && p[1] > std::max(p[0], p[2]) + tol) ++n;
    }
    return n;
}

}  // namespace

TEST_CASE("segment synthetic: IoU >= 0.99 - boundary error <= 1 px - hole filled - dust removed - despilled",
          "[segment]") {
    for (auto [w, h, seed] : {std::tuple<int, int, std::uint32_t>{301, 223, 1u}, {257, 311, 7u}, {160, 121, 3u}}) {
        Scene s = synthetic_scene(w, h, seed);
        SegmentOptions o;
        o.despill = true;
        auto r = segment_green_screen(s.rgb.view(), o);
        REQUIRE(r.ok());
        Scores sc = score(r->matte, s.truth);
        INFO(w << "x" << h << " threshold " << r->report.threshold << " wrong " << sc.wrong);
        CHECK(sc.iou >= 0.99);
        CHECK(sc.max_boundary_distance <= 1);
        CHECK(r->report.key_estimated);
        CHECK(r->report.measure == KeyMeasure::chroma);
        CHECK(r->report.components == 4);  // subject + 3 dust specks
        CHECK(r->report.holes_filled == 1);  // the key-green patch
        // Spill: before despill the subject's edge has G > max(R,B) (dark hair + green spill); after, none.
        Image raw(w, h, 4);
        for (std::size_t i = 0; i < r->matte.data.size(); ++i) {
            if (!r->matte.data[i]) continue;
            for (int c = 0; c < 3; ++c) raw.data[4 * i + c] = s.rgb.data[3 * i + c];
            raw.data[4 * i + 3] = r->matte.data[i];
        }
        CHECK(spill_pixels(raw, r->matte, 3, 2) > 50);
        CHECK(spill_pixels(r->cutout, r->matte, 3, 0) == 0);
    }
}

TEST_CASE("segment synthetic: every method and measure separates the subject", "[segment]") {
    Scene s = synthetic_scene(301, 223, 1u);
    for (KeyMeasure m : {KeyMeasure::chroma, KeyMeasure::hue})
        for (ThresholdMethod t : {ThresholdMethod::otsu, ThresholdMethod::bht}) {
            SegmentOptions o;
            o.measure = m;
            o.method = t;
            auto r = segment_green_screen(s.rgb.view(), o);
            REQUIRE(r.ok());
            Scores sc = score(r->matte, s.truth);
            INFO(to_string(m) << "/" << to_string(t) << " T=" << r->report.threshold);
            // The hue measure loses spilled dark hair (its hue moves toward the key): why chroma is the default.
            CHECK(sc.iou >= (m == KeyMeasure::chroma ? 0.99 : 0.95));
        }
}

TEST_CASE("segment: fast path equals the reference path byte for byte at any thread count", "[segment]") {
    Scene s = synthetic_scene(157, 133, 5u);
    // RGBA input too: alpha must be ignored.
    Image rgba(s.rgb.width, s.rgb.height, 4);
    for (std::size_t i = 0; i < s.rgb.data.size() / 3; ++i) {
        for (int c = 0; c < 3; ++c) rgba.data[4 * i + c] = s.rgb.data[3 * i + c];
        rgba.data[4 * i + 3] = static_cast<std::uint8_t>(i * 37);
    }
    struct Variant {
        KeyMeasure m;
        int conn, open, close, soft;
        bool largest, holes;
    };
    for (Variant v : {Variant{KeyMeasure::chroma, 8, 0, 0, 2, true, true}, Variant{KeyMeasure::hue, 4, 1, 2, 3, true, true},
                      Variant{KeyMeasure::chroma, 4, 0, 1, 1, false, true}, Variant{KeyMeasure::hue, 8, 2, 0, 0, true, false}}) {
        SegmentOptions o;
        o.measure = v.m;
        o.connectivity = v.conn;
        o.open_radius = v.open;
        o.close_radius = v.close;
        o.soft_radius = v.soft;
        o.keep_largest = v.largest;
        o.fill_holes = v.holes;
        o.despill = true;
        auto ref = segment_green_screen_reference(s.rgb.view(), o);
        REQUIRE(ref.ok());
        for (int threads : {1, 2, 3}) {
            o.threads = threads;
            auto fast = segment_green_screen(threads == 3 ? ConstImageView(rgba.view()) : ConstImageView(s.rgb.view()), o);
            REQUIRE(fast.ok());
            INFO(to_string(v.m) << " conn " << v.conn << " open " << v.open << " close " << v.close << " threads " << threads);
            CHECK(fast->matte.data == ref->matte.data);
            CHECK(fast->cutout.data == ref->cutout.data);
            CHECK(fast->distance.data == ref->distance.data);
            CHECK(fast->report.components == ref->report.components);
            CHECK(fast->report.holes_filled == ref->report.holes_filled);
            CHECK(fast->report.soft_pixels == ref->report.soft_pixels);
        }
    }
}

TEST_CASE("segment: soft band formula - key given - fixed threshold", "[segment]") {
    // 9x7 image: key green everywhere, a 3x3 grey square in the middle.
    Image img(9, 7, 3);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) {
            std::uint8_t* p = img.pixel(x, y);
            bool in = x >= 3 && x <= 5 && y >= 2 && y <= 4;
            p[0] = in ? 128 : 40;
            p[1] = in ? 128 : 200;
            p[2] = in ? 128 : 50;
        }
    SegmentOptions o;
    o.key = std::array<std::uint8_t, 3>{40, 200, 50};
    o.method = ThresholdMethod::fixed;
    o.threshold = 100;
    o.soft_radius = 1;
    o.soft_width = 16;
    auto r = segment_green_screen(img.view(), o);
    REQUIRE(r.ok());
    // D(background) = (255 - (200 - 50)) >> 1 = 52; D(grey) = 255 >> 1 = 127.
    CHECK(r->distance.pixel(0, 0)[0] == 52);
    CHECK(r->distance.pixel(4, 3)[0] == 127);
    // Band pixels: q = clamp(D - T - 1 + 16, 0, 32): background q = 0 -> 0; grey q = 32 -> 255.
    // Only pixels with both classes in the 3x3 window are soft, and their ramp values saturate here.
    CHECK(r->matte.pixel(4, 3)[0] == 255);
    CHECK(r->matte.pixel(3, 2)[0] == 255);
    CHECK(r->matte.pixel(2, 2)[0] == 0);
    CHECK(r->report.soft_pixels == 5 * 5 - 1);
    CHECK(r->report.foreground_pixels == 9);
    CHECK(r->report.components == 1);
    CHECK(r->report.ramp_lo == 85);
    CHECK(r->report.ramp_hi == 117);
    // A ramp value inside: threshold 120 puts the grey at q = 127 - 121 + 16 = 22 -> (255*22 + 16) / 32 = 175.
    o.threshold = 120;
    r = segment_green_screen(img.view(), o);
    REQUIRE(r.ok());
    CHECK(int(r->matte.pixel(3, 2)[0]) == 175);
    CHECK(int(r->matte.pixel(4, 3)[0]) == 255);  // the centre's 3x3 window is all foreground: not soft
    // A background pixel of the band below the threshold stays < 128: T = 51 puts the backdrop at
    // D = 52 > T, i.e. no background: foreground everywhere, one component, no band.
    o.threshold = 51;
    r = segment_green_screen(img.view(), o);
    REQUIRE(r.ok());
    CHECK(r->report.foreground_pixels == 63);
    CHECK(r->report.soft_pixels == 0);
}

TEST_CASE("segment errors: not a green screen - no foreground - bad options", "[segment]") {
    Image grey(31, 17, 3, 90);
    auto r = segment_green_screen(grey.view());
    REQUIRE(!r.ok());
    CHECK(r.error().message ==
          "no green background detected: border pixels are not saturated green (median border colour R,G,B = "
          "90,90,90, HSV = 0,0,90)");
    Image green(31, 17, 3);
    for (std::size_t i = 0; i < green.data.size(); i += 3) {
        green.data[i] = 30;
        green.data[i + 1] = 190;
        green.data[i + 2] = 40;
    }
    r = segment_green_screen(green.view());
    REQUIRE(!r.ok());
    CHECK(r.error().message ==
          "no foreground found: no pixel is farther from the key colour 30,190,40 than the threshold 60 (chroma "
          "distance)");
    // Green on the left border only: the median is green but most of the border is not.
    Image half(40, 40, 3, 200);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x)
            if (x < 20 || y < 20) {
                std::uint8_t* p = half.pixel(x, y);
                p[0] = 30;
                p[1] = 190;
                p[2] = 40;
            }
    SegmentOptions strict;
    strict.min_border_key_permille = 900;
    r = segment_green_screen(half.view(), strict);
    REQUIRE(!r.ok());
    CHECK(r.error().message ==
          "no green background detected: only 75% of border pixels are near the key colour (median border colour "
          "R,G,B = 30,190,40, HSV = 62,215,190)");
    SegmentOptions bad;
    bad.connectivity = 6;
    r = segment_green_screen(green.view(), bad);
    REQUIRE(!r.ok());
    CHECK(r.error().message == "invalid segment options: connectivity must be 4 or 8");
}

TEST_CASE("segment border_median and morphology building blocks", "[segment]") {
    Image img(5, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            std::uint8_t* p = img.pixel(x, y);
            p[0] = static_cast<std::uint8_t>(x * 10 + y);
            p[1] = 100;
            p[2] = static_cast<std::uint8_t>(255 - x);
        }
    // Border of width 1: all but the 3x2 interior = 14 pixels; lower median = 7th smallest.
    auto k = border_median(img.view(), 1);
    // R values on the border: rows 0 and 3 (x*10, x*10+3) and columns 0, 4 of rows 1, 2: 1, 2, 41, 42.
    // Sorted: 0 1 2 3 10 13 20 23 30 33 40 41 42 43 -> 7th = 20.
    CHECK(int(k[0]) == 20);
    CHECK(int(k[1]) == 100);
    CHECK(int(k[2]) == 253);
    Image m(7, 5, 1);
    m.pixel(3, 2)[0] = 255;
    Image d = dilate_square(m.view(), 1);
    int on = 0;
    for (auto v : d.data) on += v ? 1 : 0;
    CHECK(on == 9);
    CHECK(d.pixel(2, 1)[0] == 255);
    CHECK(d.pixel(1, 1)[0] == 0);
    Image e = erode_square(d.view(), 1);
    on = 0;
    for (auto v : e.data) on += v ? 1 : 0;
    CHECK(on == 1);
    // Clipped windows: a full image stays full under erosion.
    Image full(6, 3, 1, 255);
    CHECK(erode_square(full.view(), 2).data == full.data);
}

TEST_CASE("segment captures (OpenGL renders): IoU >= 0.99 with the true matte - no spill near the edge",
          "[segment][captures]") {
    auto root = test::shared_data_or_skip("captures/lps_flat/photos");
    if (!root) return;
    for (const char* set : {"lps_flat", "lps_lit"})
        for (const char* view : {"left", "front", "right"}) {
            std::string base = *root + "/captures/" + set + "/photos/";
            auto img = load_image(base + view + ".png", 3);
            auto truth = load_image(base + "matte/" + view + ".png", 1);
            REQUIRE(img.ok());
            REQUIRE(truth.ok());
            SegmentOptions o;
            o.despill = true;
            auto r = segment_green_screen(img->view(), o);
            REQUIRE(r.ok());
            Scores sc = score(r->matte, *truth);
            // Mean absolute alpha error over the boundary band (pixels within 2 px of the true edge).
            Image dil = dilate_square(truth->view(), 2), ero = erode_square(truth->view(), 2);
            std::uint64_t band = 0, err = 0;
            for (std::size_t i = 0; i < truth->data.size(); ++i) {
                bool a = dil.data[i] >= 128, b = ero.data[i] >= 128;
                if (a == b) continue;
                ++band;
                err += static_cast<std::uint64_t>(std::abs(int(truth->data[i]) - int(r->matte.data[i])));
            }
            char line[200];
            std::snprintf(line, sizeof line, "%s/%s: T=%d IoU=%.5f boundary band %llu px, mean |alpha error| %.2f",
                          set, view, r->report.threshold, sc.iou, static_cast<unsigned long long>(band),
                          static_cast<double>(err) / static_cast<double>(band));
            WARN(line);
            CHECK(sc.iou >= 0.99);
            CHECK(r->report.components == 1);
            CHECK(spill_pixels(r->cutout, r->matte, 3, 8) == 0);
        }
}

TEST_CASE("segment skull photos (dark not green): auto key fails clearly - a given dark key segments",
          "[segment][photos]") {
    auto root = test::shared_data_or_skip("photos/skull_ccby");
    if (!root) return;
    struct Expect {
        const char* name;
        int threshold, components;
        std::uint64_t fg;
    };
    for (const char* name : {"skull_17", "skull_19", "skull_20", "skull_32", "skull_33"}) {
        auto img = load_image(*root + "/photos/skull_ccby/" + name + ".jpg", 3);
        REQUIRE(img.ok());
        auto r = segment_green_screen(img->view());
        REQUIRE(!r.ok());
        CHECK(r.error().message.rfind("no green background detected: border pixels are not saturated green (", 0) == 0);
        SegmentOptions o;
        o.key = std::array<std::uint8_t, 3>{0, 0, 0};
        auto d = segment_green_screen(img->view(), o);
        REQUIRE(d.ok());
        INFO(name << ": T=" << d->report.threshold << " fg " << d->report.foreground_fraction);
        CHECK(d->report.measure == KeyMeasure::distance);
        CHECK(d->report.foreground_fraction > 0.10);
        CHECK(d->report.foreground_fraction < 0.45);
        // The subject is central: the border is background.
        CHECK(d->matte.pixel(0, 0)[0] == 0);
        CHECK(d->matte.pixel(img->width / 2, img->height / 2)[0] == 255);
    }
}

TEST_CASE("segment CLI: golden hashes on the synthetic scene - JSON report - errors", "[segment][cli]") {
    test::TempDir dir;
    Scene s = synthetic_scene(301, 223, 1u);
    const std::string in = dir.file("synth.png");
    REQUIRE(save_png(in, s.rgb.view()).ok());
    CHECK(test::check_reference("segment/synth_input", s.rgb, "synthetic_scene(301, 223, 1) in tests/test_segment.cpp") == "");

    auto r = test::run_cli({"segment", in, "-o", dir.file("m.png"), "--cutout", dir.file("c.png"), "--despill", "--json"});
    REQUIRE(r.exit_code == 0);
    auto m = load_image(dir.file("m.png"));
    auto c = load_image(dir.file("c.png"));
    REQUIRE(m.ok());
    REQUIRE(c.ok());
    CHECK(m->channels == 1);
    CHECK(c->channels == 4);
    CHECK(test::check_reference("segment/synth_matte", *m, "facetex segment synth.png -o m.png --cutout c.png --despill") == "");
    CHECK(test::check_reference("segment/synth_cutout_despill", *c, "facetex segment synth.png -o m.png --cutout c.png --despill") == "");
    auto j = parse_json(r.out);
    REQUIRE(j.ok());
    CHECK(j->find("method")->as_string() == "otsu");
    CHECK(j->find("measure")->as_string() == "chroma");
    CHECK(j->find("components")->as_number() == 4);
    CHECK(j->find("holes_filled")->as_number() == 1);
    CHECK(j->find("key")->size() == 3);
    CHECK(j->find("foreground_fraction")->as_number() > 0.2);

    r = test::run_cli({"segment", in, "-o", dir.file("b.png"), "--method", "bht", "--measure", "hue", "--connectivity", "4"});
    REQUIRE(r.exit_code == 0);
    auto b = load_image(dir.file("b.png"));
    REQUIRE(b.ok());
    CHECK(test::check_reference("segment/synth_matte_bht_hue", *b, "facetex segment synth.png -o b.png --method bht --measure hue --connectivity 4") == "");

    r = test::run_cli({"segment", in, "-o", dir.file("f.png"), "--threshold", "110", "--key", "60,180,70", "--open", "1", "--close", "1"});
    REQUIRE(r.exit_code == 0);
    auto f = load_image(dir.file("f.png"));
    REQUIRE(f.ok());
    CHECK(test::check_reference("segment/synth_matte_fixed", *f, "facetex segment synth.png -o f.png --threshold 110 --key 60,180,70 --open 1 --close 1") == "");

    r = test::run_cli({"hsv", in, "-o", dir.file("h.png")});
    REQUIRE(r.exit_code == 0);
    auto hsv = load_image(dir.file("h.png"));
    REQUIRE(hsv.ok());
    CHECK(test::check_reference("segment/synth_hsv", *hsv, "facetex hsv synth.png -o h.png") == "");
    r = test::run_cli({"hsv", in, "-o", dir.file("hf.png"), "--full"});
    REQUIRE(r.exit_code == 0);
    auto hsvf = load_image(dir.file("hf.png"));
    REQUIRE(hsvf.ok());
    CHECK(test::check_reference("segment/synth_hsv_full", *hsvf, "facetex hsv synth.png -o hf.png --full") == "");

    // Errors: data errors exit 1 with the message, usage errors exit 2, no partial outputs.
    Image grey(31, 17, 3, 90);
    REQUIRE(save_png(dir.file("grey.png"), grey.view()).ok());
    r = test::run_cli({"segment", dir.file("grey.png"), "-o", dir.file("g.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + dir.file("grey.png") +
                       ": error: no green background detected: border pixels are not saturated green (median border "
                       "colour R,G,B = 90,90,90, HSV = 0,0,90)\n");
    CHECK(!test::file_exists(dir.file("g.png")));
    r = test::run_cli({"segment", in, "-o", dir.file("x.png"), "--method", "kmeans"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("option --method: expected otsu, bht or fixed, got 'kmeans'") != std::string::npos);
    r = test::run_cli({"segment", in, "-o", dir.file("x.png"), "--key", "1,2"});
    CHECK(r.exit_code == 2);
    r = test::run_cli({"segment", dir.file("missing.png"), "-o", dir.file("x.png")});
    CHECK(r.exit_code == 1);
    CHECK(!test::file_exists(dir.file("x.png")));
}

TEST_CASE("segment: tiny and degenerate images - fast == reference - never a crash", "[segment]") {
    std::uint32_t seed = 99;
    auto next = [&] {
        seed = seed * 1664525u + 1013904223u;
        return static_cast<std::uint8_t>(seed >> 24);
    };
    int ok = 0, errors = 0;
    for (auto [w, h] : {std::pair<int, int>{1, 1}, {1, 7}, {9, 1}, {2, 2}, {3, 5}, {17, 3}, {33, 65}}) {
        for (int pattern = 0; pattern < 3; ++pattern) {
            Image img(w, h, 3);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    std::uint8_t* p = img.pixel(x, y);
                    bool subject = pattern == 1 ? (x + y) % 3 == 0 : pattern == 2 ? next() < 100 : (x == w / 2 && y == h / 2);
                    p[0] = static_cast<std::uint8_t>(subject ? 180 : 40 + next() % 8);
                    p[1] = static_cast<std::uint8_t>(subject ? 120 : 190 + next() % 8);
                    p[2] = static_cast<std::uint8_t>(subject ? 100 : 50 + next() % 8);
                }
            for (int soft : {0, 1, 3}) {
                SegmentOptions o;
                o.soft_radius = soft;
                o.open_radius = pattern == 2 ? 1 : 0;
                o.despill = true;
                auto ref = segment_green_screen_reference(img.view(), o);
                o.threads = 2;
                auto fast = segment_green_screen(img.view(), o);
                INFO(w << "x" << h << " pattern " << pattern << " soft " << soft);
                REQUIRE(ref.ok() == fast.ok());
                if (!ref.ok()) {
                    CHECK(ref.error().message == fast.error().message);
                    ++errors;
                    continue;
                }
                ++ok;
                CHECK(ref->matte.data == fast->matte.data);
                CHECK(ref->cutout.data == fast->cutout.data);
                CHECK(ref->report.components == fast->report.components);
                CHECK(ref->report.holes_filled == fast->report.holes_filled);
            }
        }
    }
    CHECK(ok > 20);
    CHECK(errors > 0);  // e.g. the 1x1 image: its border is the subject, not green
}
