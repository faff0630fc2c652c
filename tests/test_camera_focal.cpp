// One camera for all photos (SPEC.md §3.3 "Shared focal length"): the joint fit recovers a known shared focal
// length and the poses from noise-free points, keeps f inside its range, and names the view in its errors;
// the plausibility limits and their exact messages (SPEC.md §3.7).
#include "facetex/project.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace facetex;

namespace {

// 40 points spread through a 2 x 2.4 x 1.6 box around the origin (a head-sized cloud), not coplanar.
std::vector<glm::dvec3> cloud() {
    std::vector<glm::dvec3> p;
    for (int k = 0; k < 40; ++k) {
        const double a = static_cast<double>((k * 37) % 41) / 41.0, b = static_cast<double>((k * 53) % 43) / 43.0,
                     c = static_cast<double>((k * 29) % 47) / 47.0;
        p.push_back(glm::dvec3((a - 0.5) * 2.0, (b - 0.5) * 2.4, (c - 0.5) * 1.6));
    }
    return p;
}

PinholeCamera orbit(double yaw, double pitch, double fovy, double dist) {
    OrbitCamera o;
    o.yaw_deg = yaw;
    o.pitch_deg = pitch;
    o.distance = dist;
    o.fovy_deg = fovy;
    o.width = 1024;
    o.height = 768;
    auto c = pinhole_orbit(o);
    REQUIRE(c.ok());
    return *c;
}

// The three thesis views (yaw −45 / 0 / +45) of one lens, and the cloud's exact projections.
std::vector<SharedFitView> views_of(const std::vector<PinholeCamera>& cams) {
    const char* names[3] = {"left", "front", "right"};
    std::vector<SharedFitView> out;
    for (std::size_t v = 0; v < cams.size(); ++v) {
        SharedFitView sv;
        sv.name = names[v % 3];
        for (const glm::dvec3& p : cloud()) {
            glm::dvec2 px;
            REQUIRE(pinhole_project(cams[v], p, &px));
            sv.world.push_back(p);
            sv.image.push_back(px);
        }
        out.push_back(sv);
    }
    return out;
}

SharedFitOptions options_1024x768() {
    SharedFitOptions o;
    o.width = 1024;
    o.height = 768;
    const CameraLimits l = camera_limits(1024, 768);
    o.f_min = l.focal_min_px;
    o.f_max = l.focal_max_px;
    return o;
}

}  // namespace

TEST_CASE("shared focal fit: recovers one known focal length and every pose from noise-free points", "[camera]") {
    const std::vector<PinholeCamera> truth = {orbit(-45.0, 3.0, 24.0, 9.0), orbit(0.0, -2.0, 24.0, 8.0),
                                              orbit(45.0, 1.0, 24.0, 10.0)};
    const double f_true = truth[0].fy;  // (768 / 2) / tan 12°
    const auto views = views_of(truth);
    auto fit = fit_shared_camera_points(views, options_1024x768());
    REQUIRE(fit.ok());
    INFO("f " << fit->focal_px << " true " << f_true << " start " << fit->start_focal_px << " iterations " << fit->iterations);
    CHECK(std::fabs(fit->focal_px - f_true) <= 1e-9 * f_true);
    CHECK_FALSE(fit->focal_at_bound);
    REQUIRE(fit->cameras.size() == 3);
    for (std::size_t v = 0; v < 3; ++v) {
        INFO("view " << v);
        CHECK(fit->rms_px[v] < 1e-9);
        CHECK(fit->cameras[v].fx == fit->focal_px);
        CHECK(fit->cameras[v].fy == fit->focal_px);
        CHECK(fit->cameras[v].cx == 512.0);
        CHECK(fit->cameras[v].cy == 384.0);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) CHECK(std::fabs(fit->cameras[v].R[r][c] - truth[v].R[r][c]) < 1e-9);
            CHECK(std::fabs(fit->cameras[v].t[r] - truth[v].t[r]) < 1e-8);
        }
        // The DLT of exact points already has the true focal length (to rounding).
        CHECK(std::fabs(fit->dlt_focal_px[v] - f_true) < 1e-6 * f_true);
    }
    CHECK(std::fabs(camera_yaw_deg(fit->cameras[0]) - (-45.0)) < 1e-9);
    CHECK(std::fabs(camera_yaw_deg(fit->cameras[1])) < 1e-9);
    CHECK(std::fabs(camera_yaw_deg(fit->cameras[2]) - 45.0) < 1e-9);
    // Deterministic: the same inputs, the same bits.
    auto again = fit_shared_camera_points(views, options_1024x768());
    REQUIRE(again.ok());
    CHECK(again->focal_px == fit->focal_px);
    CHECK(again->iterations == fit->iterations);
    // With the principal point fitted too, the same camera.
    SharedFitOptions pp = options_1024x768();
    pp.fit_principal_point = true;
    auto fpp = fit_shared_camera_points(views, pp);
    REQUIRE(fpp.ok());
    CHECK(std::fabs(fpp->focal_px - f_true) <= 1e-9 * f_true);
    CHECK(std::fabs(fpp->cameras[0].cx - 512.0) < 1e-7);
    CHECK(std::fabs(fpp->cameras[2].cy - 384.0) < 1e-7);
}

TEST_CASE("shared focal fit: one view's points disagreeing - the focal length stays shared and bounded", "[camera]") {
    // The right photo taken with a much longer lens: per view the DLT finds it, shared there is one f.
    const std::vector<PinholeCamera> truth = {orbit(-45.0, 0.0, 30.0, 9.0), orbit(0.0, 0.0, 30.0, 9.0),
                                              orbit(45.0, 0.0, 10.0, 27.0)};
    const auto views = views_of(truth);
    auto fit = fit_shared_camera_points(views, options_1024x768());
    REQUIRE(fit.ok());
    CHECK(fit->cameras[0].fx == fit->cameras[2].fx);
    CHECK(std::fabs(fit->dlt_focal_px[2] - truth[2].fy) < 1e-6 * truth[2].fy);
    CHECK(std::fabs(fit->start_focal_px - truth[0].fy) < 1e-6 * truth[0].fy);  // the median of the three
    // The difference shows as residual, in the right view most.
    CHECK(fit->rms_px[2] > 1.0);
    // A range that excludes the truth: f ends on its bound.
    SharedFitOptions narrow = options_1024x768();
    narrow.f_min = 2000.0;
    narrow.f_max = 2500.0;
    auto fb = fit_shared_camera_points(views_of({truth[0], truth[1], truth[0]}), narrow);
    REQUIRE(fb.ok());
    CHECK(fb->focal_px == 2000.0);  // the truth, 1433 px, lies below the range
    CHECK(fb->focal_at_bound);
    CHECK(fb->rms_px_all > 0.0);
}

TEST_CASE("shared focal fit: errors name the view", "[camera]") {
    const std::vector<PinholeCamera> truth = {orbit(-45.0, 0.0, 30.0, 9.0), orbit(0.0, 0.0, 30.0, 9.0)};
    auto views = views_of(truth);
    CHECK(fit_shared_camera_points({}, options_1024x768()).error().message == "landmark fit: no views");
    SharedFitOptions bad = options_1024x768();
    bad.f_min = 0.0;
    CHECK(fit_shared_camera_points(views, bad).error().message ==
          "landmark fit: the focal range [0, 5852.19] px is not 0 < min <= max");
    views[1].world.resize(5);
    views[1].image.resize(5);
    CHECK(fit_shared_camera_points(views, options_1024x768()).error().message ==
          "view \"front\": landmark fit: need at least 6 point correspondences, got 5");
}

TEST_CASE("camera checks: the limits - the yaw of a camera - exact messages", "[camera]") {
    const CameraLimits l = camera_limits(1024, 1024);
    CHECK(l.focal_min_px == 512.0);
    CHECK(std::fabs(l.focal_max_px - 5852.2) < 0.05);
    CHECK(std::fabs(l.rms_max_px - 28.963) < 0.001);
    CHECK(l.side_yaw_min_deg == 22.5);
    CHECK(l.front_yaw_max_deg == 22.5);
    CHECK(l.iou_min == 0.9);
    // Portrait photos: the longer side decides the focal range.
    CHECK(camera_limits(712, 1068).focal_min_px == 534.0);
    // Yaw: the orbit convention (yaw > 0 = camera on the +X side).
    CHECK(std::fabs(camera_yaw_deg(orbit(-45.0, 10.0, 30.0, 5.0)) - (-45.0)) < 1e-9);
    CHECK(std::fabs(camera_yaw_deg(orbit(30.0, -5.0, 30.0, 5.0)) - 30.0) < 1e-9);

    CameraFigures ok;
    ok.view = "left";
    ok.focal_px = 1910.8;
    ok.yaw_deg = -44.0;
    ok.has_rms = true;
    ok.rms_px = 3.0;
    CHECK(camera_check_failures(l, ok).empty());
    CameraFigures f = ok;
    f.focal_px = 6278.2;
    f.yaw_deg = -16.6;
    f.rms_px = 31.25;
    const std::vector<std::string> want = {
        "camera check: view left: focal length 6278.2 px is outside the plausible range 512.0..5852.2 px (field of "
        "view 10..90\xC2\xB0 across the longer image side)",
        "camera check: view left: yaw -16.6\xC2\xB0 is not on the left side (expected <= -22.5\xC2\xB0)",
        "camera check: view left: pin residual 31.2 px RMS is above the limit 29.0 px (1/50 of the image diagonal)"};
    CHECK(camera_check_failures(l, f) == want);
    CameraFigures r;
    r.view = "right";
    r.focal_px = 1910.8;
    r.yaw_deg = 19.8;
    r.has_iou = true;
    r.iou = 0.763;
    CHECK(camera_check_failures(l, r) ==
          std::vector<std::string>{"camera check: view right: yaw +19.8\xC2\xB0 is not on the right side (expected >= +22.5\xC2\xB0)",
                                   "camera check: view right: silhouette IoU 0.763 is below the limit 0.900"});
    CameraFigures fr;
    fr.view = "front";
    fr.focal_px = 1910.8;
    fr.yaw_deg = -23.0;
    CHECK(camera_check_failures(l, fr) ==
          std::vector<std::string>{"camera check: view front: yaw -23.0\xC2\xB0 is not frontal (expected |yaw| <= 22.5\xC2\xB0)"});
    fr.yaw_deg = 22.5;
    CHECK(camera_check_failures(l, fr).empty());
    // Names other than left/front/right have no yaw limit.
    fr.view = "top";
    fr.yaw_deg = 170.0;
    CHECK(camera_check_failures(l, fr).empty());
}
