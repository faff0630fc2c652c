// The photo warp of --deform warp (facetex/warp.hpp, SPEC.md §6.16): the thin-plate spline interpolates (up to
// λ·|w|) and reproduces affine maps, the solver pivots, the contour anchors, the resampling, a golden warped
// photo, and the job: S = 0 gives --deform none's bytes, bad words are usage errors.
#include "test_support.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/warp.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

using namespace facetex;
using facetex::test::run_cli;

namespace {

// Deterministic points in [0, W) × [0, H) (a fixed LCG) and values of a few pixels.
void fixture_points(int n, double W, double H, std::vector<glm::dvec2>& pts, std::vector<glm::dvec2>& vals) {
    std::uint32_t s = 12345u;
    auto next = [&]() {
        s = s * 1103515245u + 12345u;
        return double((s >> 8) & 0xffffu) / 65536.0;
    };
    for (int i = 0; i < n; ++i) {
        pts.push_back(glm::dvec2(next() * W, next() * H));
        vals.push_back(glm::dvec2((next() - 0.5) * 8.0, (next() - 0.5) * 6.0));
    }
}

// A 67×53 RGB pattern (every pixel different in some channel) and an elliptic matte.
void fixture_images(Image& photo, Image& matte) {
    const int W = 67, H = 53;
    photo = Image(W, H, 3);
    matte = Image(W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            std::uint8_t* p = &photo.data[(std::size_t(y) * W + x) * 3];
            p[0] = static_cast<std::uint8_t>((x * 255) / (W - 1));
            p[1] = static_cast<std::uint8_t>((y * 255) / (H - 1));
            p[2] = static_cast<std::uint8_t>(((x / 4 + y / 4) % 2) * 200 + 20);
            const double dx = (x + 0.5 - 33.0) / 25.0, dy = (y + 0.5 - 27.0) / 22.0;
            matte.data[std::size_t(y) * W + x] = (dx * dx) + (dy * dy) <= 1.0 ? 255 : 0;
        }
}

}  // namespace

TEST_CASE("TPS: interpolates its control points - the residual is lambda times the weight - affine exactly", "[fit]") {
    std::vector<glm::dvec2> pts, vals;
    fixture_points(23, 97.0, 61.0, pts, vals);
    auto t0 = fit_tps(pts, vals, 0.0, 97.0);
    REQUIRE(t0.ok());
    double worst0 = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const glm::dvec2 f = eval_tps(*t0, pts[i]);
        worst0 = std::max(worst0, std::max(std::fabs(f.x - vals[i].x), std::fabs(f.y - vals[i].y)));
    }
    CHECK(worst0 < 1e-9);
    // λ > 0: f(c_i) = v_i − λ·w_i, so the residual is within λ·max|w| and not zero.
    const double lambda = 1e-3;
    auto t1 = fit_tps(pts, vals, lambda, 97.0);
    REQUIRE(t1.ok());
    double worst1 = 0.0, dev = 0.0, wmax = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const glm::dvec2 f = eval_tps(*t1, pts[i]), w = t1->weights[i];
        dev = std::max(dev, std::fabs(f.x - (vals[i].x - lambda * w.x)) + std::fabs(f.y - (vals[i].y - lambda * w.y)));
        worst1 = std::max(worst1, std::max(std::fabs(f.x - vals[i].x), std::fabs(f.y - vals[i].y)));
        wmax = std::max(wmax, std::max(std::fabs(w.x), std::fabs(w.y)));
    }
    CHECK(dev < 1e-9);
    CHECK(worst1 <= lambda * wmax + 1e-9);
    CHECK(worst1 > 1e-6);
    // Affine values: no bending (w = 0), the map itself everywhere.
    std::vector<glm::dvec2> aff;
    for (const glm::dvec2& p : pts) aff.push_back(glm::dvec2(1.5 + 0.02 * p.x - 0.01 * p.y, -2.0 + 0.03 * p.y));
    auto ta = fit_tps(pts, aff, 1e-4, 97.0);
    REQUIRE(ta.ok());
    for (const glm::dvec2& w : ta->weights) CHECK(std::fabs(w.x) + std::fabs(w.y) < 1e-9);
    const glm::dvec2 q(13.25, 40.5), f = eval_tps(*ta, q);
    CHECK(std::fabs(f.x - (1.5 + 0.02 * q.x - 0.01 * q.y)) < 1e-9);
    CHECK(std::fabs(f.y - (-2.0 + 0.03 * q.y)) < 1e-9);
    // Too few points, coincident points without regularisation.
    CHECK_FALSE(fit_tps({pts[0], pts[1]}, {vals[0], vals[1]}, 0.0, 97.0).ok());
    CHECK_FALSE(fit_tps({pts[0], pts[1], pts[2], pts[0]}, {vals[0], vals[1], vals[2], vals[3]}, 0.0, 97.0).ok());
}

TEST_CASE("solve_dense: partial pivoting past a zero pivot - singular systems refused", "[fit]") {
    // 2y + z = 5, x + y + z = 6, 2x + y + 3z = 13: A[0][0] = 0, so row 2 (the largest |A[r][0]|) pivots first.
    std::vector<double> a = {0, 2, 1, 1, 1, 1, 2, 1, 3}, b = {5, 6, 13};
    REQUIRE(solve_dense(3, a, b, 1));
    const double x = b[0], y = b[1], z = b[2];  // (7/3, 4/3, 7/3)
    CHECK(std::fabs(2 * y + z - 5) < 1e-12);
    CHECK(std::fabs(x + y + z - 6) < 1e-12);
    CHECK(std::fabs(2 * x + y + 3 * z - 13) < 1e-12);
    CHECK(std::fabs(y - 4.0 / 3.0) < 1e-12);
    std::vector<double> s = {1, 2, 2, 4}, sb = {1, 2};
    CHECK_FALSE(solve_dense(2, s, sb, 1));
}

TEST_CASE("contour anchors: rows then columns of the matte - matched to a silhouette - kept apart", "[fit]") {
    Image photo, matte;
    fixture_images(photo, matte);
    const auto all = contour_anchors(matte, nullptr, 4, 0.0, 0.0, {});
    // Rows y = 6, 19, 33, 46 and columns x = 8, 25, 41, 58; column 58 misses the ellipse (x ≤ 58.0): 14.
    REQUIRE(all.size() == 14);
    CHECK(all[0].at.y == 6.5);
    CHECK(all[0].at.x < 33.0);
    CHECK(all[1].at.x > 33.0);
    CHECK(all[8].at.x == 8.5);
    CHECK(all[8].at.y < all[9].at.y);
    for (const WarpControl& a : all) {
        CHECK(a.value == glm::dvec2(0.0));
        CHECK(matte.data[std::size_t(a.at.y) * 67 + std::size_t(a.at.x)] == 255);
    }
    // A pin at the first anchor removes it; a large anchor gap leaves the first only.
    CHECK(contour_anchors(matte, nullptr, 4, 1.0, 0.0, {all[0].at}).size() == 13);
    CHECK(contour_anchors(matte, nullptr, 4, 0.0, 100.0, {}).size() == 1);
    // Matched: a silhouette 2 px to the right of the matte: each row's anchor at the silhouette, pulled 2 px left.
    Image sil(67, 53, 1);
    for (int y = 0; y < 53; ++y)
        for (int x = 2; x < 67; ++x) sil.data[std::size_t(y) * 67 + x] = matte.data[std::size_t(y) * 67 + x - 2];
    const auto m = contour_anchors(matte, &sil, 4, 0.0, 0.0, {});
    REQUIRE(m.size() >= 8);
    for (std::size_t i = 0; i < 8; ++i) {
        CHECK(m[i].at.x == all[i].at.x + 2.0);
        CHECK(m[i].value == glm::dvec2(-2.0, 0.0));
    }
}

TEST_CASE("warp_image: a constant integer displacement moves the pixels - clamped at the edges", "[fit]") {
    Image photo, matte;
    fixture_images(photo, matte);
    DisplacementGrid g;
    g.cell = 8;
    g.nx = (67 + 7) / 8 + 1;
    g.ny = (53 + 7) / 8 + 1;
    g.d.assign(std::size_t(g.nx) * g.ny, glm::dvec2(3.0, -2.0));
    const Image out = warp_image(photo, g);
    REQUIRE(out.width == 67);
    bool same = true;
    for (int y = 0; y < 53; ++y)
        for (int x = 0; x < 67; ++x)
            for (int c = 0; c < 3; ++c) {
                const int sx = std::min(66, x + 3), sy = std::max(0, y - 2);
                same = same && out.data[(std::size_t(y) * 67 + x) * 3 + c] == photo.data[(std::size_t(sy) * 67 + sx) * 3 + c];
            }
    CHECK(same);
}

TEST_CASE("warp_photo: zero residuals are the identity - a golden warped photo - the pins come to the template", "[fit]") {
    Image photo, matte;
    fixture_images(photo, matte);
    const std::vector<glm::dvec2> tpl = {{24.5, 20.25}, {42.0, 20.5}, {33.5, 30.0}, {27.0, 38.5},
                                         {39.5, 38.0},  {33.0, 14.0}, {20.0, 29.5}};
    // Residuals of 1/2048 px: within identity_px, nothing is fitted, both images untouched.
    {
        Image p2 = photo, m2 = matte;
        std::vector<glm::dvec2> ph;
        for (const glm::dvec2& q : tpl) ph.push_back(q + glm::dvec2(1.0 / 2048.0, -1.0 / 2048.0));
        auto r = warp_photo(p2, m2, nullptr, tpl, ph);
        REQUIRE(r.ok());
        CHECK_FALSE(r->warped);
        CHECK(p2.data == photo.data);
        CHECK(m2.data == matte.data);
    }
    // The features of the person sit a few pixels away from the template's: eyes wider, mouth lower.
    const std::vector<glm::dvec2> ph = {{22.5, 20.0}, {44.25, 20.75}, {33.5, 31.5}, {26.0, 40.5},
                                        {40.5, 40.0}, {33.0, 13.0},   {19.5, 29.0}};
    // The template's silhouette: an ellipse a little smaller and lower than the person's matte (the matched rule).
    Image sil(67, 53, 1);
    for (int y = 0; y < 53; ++y)
        for (int x = 0; x < 67; ++x) {
            const double dx = (x + 0.5 - 33.0) / 23.0, dy = (y + 0.5 - 28.5) / 20.5;
            sil.data[std::size_t(y) * 67 + x] = (dx * dx) + (dy * dy) <= 1.0 ? 255 : 0;
        }
    Image p2 = photo, m2 = matte;
    auto r = warp_photo(p2, m2, &sil, tpl, ph);
    REQUIRE(r.ok());
    CHECK(r->warped);
    CHECK(r->pins == 7);
    CHECK(r->anchors > 8);
    CHECK(r->rms_before_px > 1.0);
    CHECK(r->rms_after_px < 0.5 * r->rms_before_px);  // 8 px grid cells and anchors near pins on a 67 px photo
    CHECK(r->max_displacement_px > 2.0);
    CHECK(r->max_displacement_px < 10.0);
    CHECK(test::check_reference("fit/warp_photo_67x53", p2, "warp_photo(fixture 67x53, 7 pins, matched contour), tests/test_fit_warp.cpp") == "");
    CHECK(test::check_reference("fit/warp_matte_67x53", m2, "warp_photo(fixture 67x53, 7 pins, matched contour) matte, tests/test_fit_warp.cpp") == "");
}

TEST_CASE("texture --deform: bad words and warp without pins are errors - nothing written", "[fit][cli]") {
    test::TempDir dir;
    const std::string cap = test::procedural_capture(64);
    const std::string out = dir.file("out");
    std::vector<std::string> base = {"texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                                     cap + "/front.png", "--right", cap + "/right.png", "--cameras",
                                     cap + "/cameras.json", "--texture-size", "64", "--turntable", "0",
                                     "--figures", "none", "-o", out};
    auto bad = base;
    bad.insert(bad.end(), {"--deform", "bend"});
    auto r = run_cli(bad);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--deform: expected mesh, warp or none, got 'bend'") != std::string::npos);
    auto nopins = base;
    nopins.insert(nopins.end(), {"--deform", "warp"});
    r = run_cli(nopins);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("--deform warp needs pins: --align landmarks --landmarks L.json") != std::string::npos);
    CHECK_FALSE(test::file_exists(out));
}

TEST_CASE("texture --deform warp: S = 0 gives --deform none's bytes - at S = 1 the pins come to the template", "[fit]") {
    test::TempDir dir;
    auto synth = [&](const std::string& name, const std::string& S, const std::string& size) {
        const std::string cap = dir.file(name);
        auto r = run_cli({"--quiet", "synth", "--procedural", "--size", size, "--supersample", "1",
                          "--template-deform", S, "-o", cap});
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        return cap;
    };
    auto texture = [&](const std::string& cap, const std::string& mode, const std::string& out) {
        auto r = run_cli({"--quiet", "texture", "--mesh", cap + "/template.obj", "--left", cap + "/left.png",
                          "--front", cap + "/front.png", "--right", cap + "/right.png", "--align", "landmarks",
                          "--landmarks", cap + "/template_pins.json", "--truth", cap + "/template_truth",
                          "--texture-size", "256", "--figures", "none", "--turntable", "0", "--render-size", "64",
                          "--deform", mode, "-o", out},
                         600);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        auto j = load_json(out + "/report.json");
        REQUIRE(j.ok());
        return *j;
    };
    const std::string c0 = synth("s0", "0", "128");
    const Json w0 = texture(c0, "warp", dir.file("w0"));
    texture(c0, "none", dir.file("n0"));
    CHECK(test::read_text(dir.file("w0/texture.png")) == test::read_text(dir.file("n0/texture.png")));
    const Json* v0 = w0.find("warp")->find("views");
    REQUIRE(v0->size() == 3);
    for (const Json& v : v0->items()) CHECK_FALSE(v.find("warped")->as_bool());

    // 256² photos: at 128² the contour's pixel steps (4 px at 512²) cost what the pins gain (measured −0.1 dB).
    const std::string c1 = synth("s1", "1", "256");
    const Json w1 = texture(c1, "warp", dir.file("w1"));
    const Json n1 = texture(c1, "none", dir.file("n1"));
    for (const Json& v : w1.find("warp")->find("views")->items()) {
        INFO(v.dump());
        CHECK(v.find("warped")->as_bool());
        CHECK(v.find("pin_rms_before_px")->as_number() > 0.5);
        CHECK(v.find("pin_rms_after_px")->as_number() < 0.25 * v.find("pin_rms_before_px")->as_number());
        // The warped matte sits on the template's silhouette better than the photo's did (the matched
        // contour anchors pull the outline there).
        CHECK(v.find("silhouette_iou_after")->as_number() > v.find("silhouette_iou_before")->as_number());
    }
    // S = 0: nothing warped, so the matte is the photo's before and after.
    for (const Json& v : v0->items())
        CHECK(v.find("silhouette_iou_after")->as_number() == v.find("silhouette_iou_before")->as_number());
    const double pw = w1.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    const double pn = n1.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    INFO("S = 1: warp " << pw << " dB, none " << pn << " dB");
    CHECK(pw > pn);
}
