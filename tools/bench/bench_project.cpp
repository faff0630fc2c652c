// facetex bench project [--reps N]: landmark camera fit (peer: OpenCV solvePnP), thesis parametrization,
// cylindrical unwrap and procedural head generation.
#include "bench.hpp"

#include "facetex/camera.hpp"
#include "facetex/head.hpp"
#include "facetex/project.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#endif

namespace facetex::bench {
namespace {

int run_project(const std::vector<std::string>& args) {
    const int reps = std::max(1, std::atoi(arg(args, "--reps", "20").c_str()));
    const Mesh head = procedural_head_mesh();
    OrbitCamera o;
    o.yaw_deg = -30.0;
    o.pitch_deg = 10.0;
    o.distance = 21.0;
    o.target = glm::dvec3(0.0, 1.4, 0.0);
    o.width = 1024;
    o.height = 768;
    const PinholeCamera truth = pinhole_orbit(o).value();
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    std::uint64_t s = 1;
    for (Index id = 37; id < head.positions.size() && world.size() < 68; id += 113) {
        glm::dvec2 px;
        if (!pinhole_project(truth, glm::dvec3(head.positions[id]), &px)) continue;
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        const double dx = (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5);
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        const double dy = (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5);
        world.push_back(glm::dvec3(head.positions[id]));
        image.push_back(px + glm::dvec2(dx, dy));
    }
    LandmarkFitOptions fo;
    fo.width = 1024;
    fo.height = 768;
    LandmarkFit fit;
    const double t_fit = median_ms([&] { fit = fit_camera_points(world, image, fo).value(); }, reps);
    std::printf("landmark fit: %zu points (noise +-0.5 px), %d reps, median wall time\n", world.size(), reps);
    row("facetex fit_camera_points (DLT + LM, pose + focal)",
        {fmt(t_fit, 3) + " ms", "rms " + fmt(fit.rms_px, 4) + " px", std::to_string(fit.iterations) + " it"});
#ifdef FACETEX_HAVE_OPENCV
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (std::size_t i = 0; i < world.size(); ++i) {
        obj.emplace_back(world[i].x, world[i].y, world[i].z);
        img.emplace_back(image[i].x, image[i].y);
    }
    cv::Mat K = (cv::Mat_<double>(3, 3) << truth.fx, 0, truth.cx, 0, truth.fy, truth.cy, 0, 0, 1);
    cv::Mat rvec, tvec;
    const double t_cv = median_ms([&] { cv::solvePnP(obj, img, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE); }, reps);
    row("OpenCV solvePnP ITERATIVE (pose only, K known)", {fmt(t_cv, 3) + " ms", "ratio facetex/OpenCV " + fmt(t_fit / t_cv, 2)});
#else
    row("OpenCV solvePnP", {"not built (no OpenCV)"});
#endif
    const double t_mesh = median_ms([&] { (void)procedural_head_mesh(); }, reps);
    const double t_tex = median_ms([&] { (void)procedural_head_texture(); }, std::max(1, reps / 4));
    double t_thesis = 0.0, t_cyl = 0.0;
    t_thesis = median_ms([&] { (void)thesis_parametrize(head, {}); }, reps);
    t_cyl = median_ms([&] {
        Mesh m = head;
        (void)cylindrical_unwrap(m);
    }, reps);
    std::printf("procedural head (%zu triangles) and parametrizations, single thread, no peer\n", head.triangles.size());
    row("procedural_head_mesh", {fmt(t_mesh, 2) + " ms"});
    row("procedural_head_texture 1024^2", {fmt(t_tex, 2) + " ms"});
    row("thesis_parametrize", {fmt(t_thesis, 2) + " ms"});
    row("cylindrical_unwrap (incl. mesh copy)", {fmt(t_cyl, 2) + " ms"});
    return 0;
}

RegisterBenchmark reg_project({"project", "landmark camera fit vs OpenCV solvePnP; thesis/cylindrical parametrization; procedural head", run_project});

}  // namespace
}  // namespace facetex::bench
