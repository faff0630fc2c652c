// Tests of the landmark camera fit and the Jacobi eigen-solver (SPEC.md §3.3).
#include "facetex/detmath.hpp"
#include "facetex/head.hpp"
#include "facetex/project.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

using namespace facetex;

namespace {

// 12 vertices of the procedural head spread over the face and sides (ids fixed, mesh is deterministic).
std::vector<Index> landmark_ids(const Mesh& m) {
    std::vector<Index> ids;
    for (Index i = 37; i < m.positions.size() && ids.size() < 40; i += 197) ids.push_back(i);
    return ids;
}

PinholeCamera test_camera() {
    // Yaw -30, pitch 10, distance 21 around (0, 1.4, 0); fovy 30 on 1024 x 768.
    const double yaw = -30.0, pitch = 10.0, d = 21.0;
    const glm::dvec3 target(0.0, 1.4, 0.0);
    const glm::dvec3 eye = target + d * glm::dvec3(std::cos(pitch * kPi / 180) * std::sin(yaw * kPi / 180),
                                                   std::sin(pitch * kPi / 180),
                                                   std::cos(pitch * kPi / 180) * std::cos(yaw * kPi / 180));
    return pinhole_look_at(eye, target, {0.0, 1.0, 0.0}, 30.0, 1024, 768).value();
}

// Deterministic uniform noise in [-a, a] (64-bit LCG, top 53 bits).
struct Lcg {
    std::uint64_t s;
    double next(double a) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return (static_cast<double>(s >> 11) / 9007199254740992.0 * 2.0 - 1.0) * a;
    }
};

glm::dvec3 camera_centre(const PinholeCamera& c) {
    // C = -R^T t.
    glm::dvec3 o;
    for (int k = 0; k < 3; ++k) o[k] = -(c.R[0][k] * c.t[0] + c.R[1][k] * c.t[1] + c.R[2][k] * c.t[2]);
    return o;
}

}  // namespace

TEST_CASE("jacobi eigen-decomposition of a small symmetric matrix", "[project]") {
    // [[2, 1, 0], [1, 2, 0], [0, 0, 5]]: eigenvalues 1, 3, 5.
    const double a[9] = {2, 1, 0, 1, 2, 0, 0, 0, 5};
    double v[3], e[9];
    jacobi_eigen_symmetric(3, a, v, e);
    CHECK(v[0] == Approx(1.0).epsilon(1e-15));
    CHECK(v[1] == Approx(3.0).epsilon(1e-15));
    CHECK(v[2] == 5.0);
    CHECK(std::fabs(e[0]) == Approx(std::sqrt(0.5)).epsilon(1e-15));
    CHECK(e[0] == Approx(-e[1]).epsilon(1e-15));
    CHECK(e[2] == 0.0);
    // Already diagonal with a tie: stable order by index.
    const double d[4] = {3, 0, 0, 3};
    double dv[2], de[4];
    jacobi_eigen_symmetric(2, d, dv, de);
    CHECK(dv[0] == 3.0);
    CHECK(de[0] == 1.0);
    CHECK(de[3] == 1.0);
}

TEST_CASE("landmark fit recovers a known camera from noiseless points", "[project]") {
    const Mesh head = procedural_head_mesh();
    const PinholeCamera truth = test_camera();
    std::vector<Landmark> lm;
    for (Index id : landmark_ids(head)) {
        glm::dvec2 px;
        REQUIRE(pinhole_project(truth, glm::dvec3(head.positions[id]), &px));
        lm.push_back({px.x, px.y, id});
    }
    REQUIRE(lm.size() == 40);
    LandmarkFitOptions o;
    o.width = 1024;
    o.height = 768;
    SECTION("square pixels and principal point at the centre (defaults)") {
        auto fit = fit_camera_landmarks(head, lm, o);
        REQUIRE(fit.ok());
        CHECK(fit->rms_px < 1e-6);
        CHECK(fit->dlt_rms_px < 1e-3);
        CHECK(fit->camera.width == 1024);
        CHECK(fit->camera.height == 768);
        CHECK(fit->camera.fx == Approx(truth.fx).epsilon(1e-9));
        CHECK(fit->camera.fy == fit->camera.fx);
        CHECK(fit->camera.cx == 512.0);
        CHECK(fit->camera.cy == 384.0);
        for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 3; ++k) CHECK(fit->camera.R[r][k] == Approx(truth.R[r][k]).margin(1e-9));
            CHECK(fit->camera.t[r] == Approx(truth.t[r]).margin(1e-7));
        }
        // Deterministic: the same input gives the same bits.
        auto again = fit_camera_landmarks(head, lm, o);
        REQUIRE(again.ok());
        CHECK(again->rms_px == fit->rms_px);
        CHECK(again->camera.fx == fit->camera.fx);
        CHECK(again->camera.t[2] == fit->camera.t[2]);
        CHECK(again->iterations == fit->iterations);
    }
    SECTION("exactly 6 points") {
        lm.resize(6);
        auto fit = fit_camera_landmarks(head, lm, o);
        REQUIRE(fit.ok());
        CHECK(fit->rms_px < 1e-6);
        CHECK(fit->camera.fx == Approx(truth.fx).epsilon(1e-6));
    }
}

TEST_CASE("landmark fit with free aspect and principal point", "[project]") {
    const Mesh head = procedural_head_mesh();
    PinholeCamera truth = test_camera();
    truth.fx = 2000.0;
    truth.fy = 1900.0;
    truth.cx = 530.25;
    truth.cy = 371.5;
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    for (Index id : landmark_ids(head)) {
        glm::dvec2 px;
        REQUIRE(pinhole_project(truth, glm::dvec3(head.positions[id]), &px));
        world.push_back(glm::dvec3(head.positions[id]));
        image.push_back(px);
    }
    LandmarkFitOptions o;
    o.width = 1024;
    o.height = 768;
    o.square_pixels = false;
    o.fit_principal_point = true;
    auto fit = fit_camera_points(world, image, o);
    REQUIRE(fit.ok());
    CHECK(fit->rms_px < 1e-6);
    CHECK(fit->camera.fx == Approx(2000.0).epsilon(1e-7));
    CHECK(fit->camera.fy == Approx(1900.0).epsilon(1e-7));
    CHECK(fit->camera.cx == Approx(530.25).margin(1e-5));
    CHECK(fit->camera.cy == Approx(371.5).margin(1e-5));
    CHECK(pinhole_rms_error(fit->camera, world, image) == Approx(fit->rms_px).margin(1e-12));
    // The same with the principal point given and held fixed.
    o.fit_principal_point = false;
    o.has_principal_point = true;
    o.cx = 530.25;
    o.cy = 371.5;
    auto fixed = fit_camera_points(world, image, o);
    REQUIRE(fixed.ok());
    CHECK(fixed->rms_px < 1e-6);
    CHECK(fixed->camera.cx == 530.25);
    CHECK(fixed->camera.fy == Approx(1900.0).epsilon(1e-7));
}

TEST_CASE("landmark fit on noisy points stays close", "[project]") {
    const Mesh head = procedural_head_mesh();
    const PinholeCamera truth = test_camera();
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    Lcg rng{12345};
    double noise2 = 0.0;
    for (Index id : landmark_ids(head)) {
        glm::dvec2 px;
        REQUIRE(pinhole_project(truth, glm::dvec3(head.positions[id]), &px));
        const double dx = rng.next(0.5), dy = rng.next(0.5);
        noise2 += dx * dx + dy * dy;
        world.push_back(glm::dvec3(head.positions[id]));
        image.push_back(px + glm::dvec2(dx, dy));
    }
    const double noise_rms = std::sqrt(noise2 / static_cast<double>(world.size()));
    LandmarkFitOptions o;
    o.width = 1024;
    o.height = 768;
    auto fit = fit_camera_points(world, image, o);
    REQUIRE(fit.ok());
    // The least-squares camera fits at least as well as the true one, and not much better (7 parameters).
    CHECK(fit->rms_px <= pinhole_rms_error(truth, world, image));
    CHECK(fit->rms_px > 0.7 * noise_rms);
    CHECK(fit->camera.fx == Approx(truth.fx).epsilon(0.02));
    const glm::dvec3 c0 = camera_centre(truth), c1 = camera_centre(fit->camera);
    const glm::dvec3 dc = c1 - c0;
    CHECK(std::sqrt(dc.x * dc.x + dc.y * dc.y + dc.z * dc.z) < 0.5);  // camera 21 units away
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) CHECK(fit->camera.R[r][k] == Approx(truth.R[r][k]).margin(5e-3));
}

TEST_CASE("landmark fit: degenerate inputs give clear errors", "[project]") {
    LandmarkFitOptions o;
    o.width = 640;
    o.height = 480;
    const PinholeCamera cam = test_camera();
    auto project_all = [&](const std::vector<glm::dvec3>& w) {
        std::vector<glm::dvec2> px;
        for (const auto& p : w) {
            glm::dvec2 q;
            REQUIRE(pinhole_project(cam, p, &q));
            px.push_back(q);
        }
        return px;
    };
    const std::vector<glm::dvec3> good = {{0.1, 0.2, 0.3}, {1.3, -0.4, 0.2}, {-0.9, 1.1, -0.5}, {0.4, 1.7, 0.9},
                                          {-1.2, -0.8, 0.6}, {0.7, 0.5, -1.1}, {-0.3, -1.3, -0.2}};
    SECTION("too few points") {
        std::vector<glm::dvec3> w(good.begin(), good.begin() + 5);
        CHECK(fit_camera_points(w, project_all(w), o).error().message ==
              "landmark fit: need at least 6 point correspondences, got 5");
    }
    SECTION("count mismatch") {
        auto px = project_all(good);
        px.pop_back();
        CHECK(fit_camera_points(good, px, o).error().message ==
              "landmark fit: 2D and 3D point counts differ (6 vs 7)");
    }
    SECTION("coplanar 3D points") {
        std::vector<glm::dvec3> w;
        for (const auto& p : good) w.push_back({p.x, p.y, 0.25 * p.x - 0.5 * p.y + 1.0});  // a tilted plane
        CHECK(fit_camera_points(w, project_all(w), o).error().message ==
              "landmark fit: the 3D points are coplanar; the DLT needs points that are not all in one plane");
    }
    SECTION("collinear and coincident 3D points") {
        std::vector<glm::dvec3> w;
        for (int i = 0; i < 8; ++i) w.push_back(glm::dvec3(0.5, 1.0, -0.25) * (0.3 * i - 1.0));
        const std::string msg =
            "landmark fit: the 3D points are collinear (or coincident); a camera needs points spanning 3D";
        CHECK(fit_camera_points(w, project_all(w), o).error().message == msg);
        std::vector<glm::dvec3> same(7, glm::dvec3(0.5, 0.5, 0.5));
        CHECK(fit_camera_points(same, project_all(same), o).error().message == msg);
    }
    SECTION("collinear 2D points") {
        std::vector<glm::dvec2> px;
        for (int i = 0; i < static_cast<int>(good.size()); ++i) px.push_back({100.0 + 10.0 * i, 50.0 + 7.5 * i});
        CHECK(fit_camera_points(good, px, o).error().message == "landmark fit: the 2D points are collinear (or coincident)");
    }
    SECTION("non-finite") {
        auto px = project_all(good);
        px[3].y = std::numeric_limits<double>::quiet_NaN();
        CHECK(fit_camera_points(good, px, o).error().message == "landmark fit: point 3 is not finite");
    }
    SECTION("bad image size") {
        LandmarkFitOptions z;
        CHECK(fit_camera_points(good, project_all(good), z).error().message ==
              "landmark fit: image size 0x0 must be positive");
    }
    SECTION("points on both sides of the camera") {
        // A camera at the origin looking down -Z; two points behind it (z > 0) still satisfy the projective
        // equations, so the DLT fits them exactly, but the result puts them behind the camera.
        PinholeCamera c;
        c.fx = c.fy = 500.0;
        c.cx = 320.0;
        c.cy = 240.0;
        std::vector<glm::dvec3> w = {{0.1, 0.2, -5.3}, {1.3, -0.4, -6.2}, {-0.9, 1.1, -4.5}, {0.4, 1.7, -5.9},
                                     {-1.2, -0.8, -4.4}, {0.7, 0.5, 5.1}, {-0.3, -1.3, 4.8}, {0.9, -1.1, -7.0}};
        std::vector<glm::dvec2> px;
        for (const auto& p : w) px.push_back({c.cx + c.fx * p.x / -p.z, c.cy - c.fy * p.y / -p.z});
        CHECK(fit_camera_points(w, px, o).error().message == "landmark fit: 2 of 8 points are behind the fitted camera");
    }
    SECTION("bad vertex id") {
        const Mesh head = procedural_head_mesh();
        std::vector<Landmark> lm = {{1, 2, 0}, {3, 4, 10}, {5, 6, 20}, {7, 8, 99999}, {9, 1, 30}, {2, 2, 40}};
        CHECK(fit_camera_landmarks(head, lm, o).error().message ==
              "landmark fit: landmark 3: vertex id 99999 out of range (mesh has 8066 vertices)");
    }
}

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/calib3d.hpp>

TEST_CASE("landmark fit: OpenCV solvePnP with our intrinsics finds the same pose and error", "[project]") {
    // At our optimum the pose is optimal for our focal length, so OpenCV's pose-only Levenberg–Marquardt with
    // the same K must land on the same pose (OpenCV's camera looks down +z with y down: R_cv = diag(1,-1,-1) R).
    const Mesh head = procedural_head_mesh();
    const PinholeCamera truth = test_camera();
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    Lcg rng{777};
    for (Index id : landmark_ids(head)) {
        glm::dvec2 px;
        REQUIRE(pinhole_project(truth, glm::dvec3(head.positions[id]), &px));
        px += glm::dvec2(rng.next(0.8), rng.next(0.8));
        world.push_back(glm::dvec3(head.positions[id]));
        image.push_back(px);
        obj.emplace_back(world.back().x, world.back().y, world.back().z);
        img.emplace_back(px.x, px.y);
    }
    LandmarkFitOptions o;
    o.width = 1024;
    o.height = 768;
    auto fit = fit_camera_points(world, image, o);
    REQUIRE(fit.ok());
    const PinholeCamera& c = fit->camera;
    cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    // Start OpenCV from the truth so it does not depend on its own initialisation.
    cv::Mat Rcv(3, 3, CV_64F), tcv(3, 1, CV_64F), rvec;
    for (int r = 0; r < 3; ++r) {
        const double s = r == 0 ? 1.0 : -1.0;
        for (int k = 0; k < 3; ++k) Rcv.at<double>(r, k) = s * truth.R[r][k];
        tcv.at<double>(r) = s * truth.t[r];
    }
    cv::Rodrigues(Rcv, rvec);
    REQUIRE(cv::solvePnP(obj, img, K, cv::noArray(), rvec, tcv, true, cv::SOLVEPNP_ITERATIVE));
    std::vector<cv::Point2d> proj;
    cv::projectPoints(obj, rvec, tcv, K, cv::noArray(), proj);
    double sum = 0.0;
    for (std::size_t i = 0; i < proj.size(); ++i) {
        const double dx = proj[i].x - img[i].x, dy = proj[i].y - img[i].y;
        sum += dx * dx + dy * dy;
    }
    const double cv_rms = std::sqrt(sum / static_cast<double>(proj.size()));
    CHECK(fit->rms_px == Approx(cv_rms).margin(1e-6));
    cv::Rodrigues(rvec, Rcv);
    for (int r = 0; r < 3; ++r) {
        const double s = r == 0 ? 1.0 : -1.0;
        for (int k = 0; k < 3; ++k) CHECK(s * Rcv.at<double>(r, k) == Approx(c.R[r][k]).margin(1e-6));
        CHECK(s * tcv.at<double>(r) == Approx(c.t[r]).margin(1e-4));
    }
}
#endif
