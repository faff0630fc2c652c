// The pinhole camera (facetex/camera.hpp, SPEC.md §3.2): projection, reprojection error, the GL view matrix
// conversions, look-at and orbit. Every expression is binary64 with explicit parentheses in the order it is
// evaluated (builds use -ffp-contract=off); sums over points run in index order.
#include "facetex/camera.hpp"

#include "facetex/detmath.hpp"

#include "camera_internal.hpp"

#include <cassert>
#include <cmath>
#include <limits>
#include <string>

namespace facetex {

using camera_detail::fmt;

glm::dvec3 pinhole_camera_from_world(const PinholeCamera& c, const glm::dvec3& p) {
    glm::dvec3 x;
    for (int i = 0; i < 3; ++i) x[i] = (((c.R[i][0] * p.x) + (c.R[i][1] * p.y)) + (c.R[i][2] * p.z)) + c.t[i];
    return x;
}

bool pinhole_project(const PinholeCamera& c, const glm::dvec3& world, glm::dvec2* px) {
    const glm::dvec3 x = pinhole_camera_from_world(c, world);
    const double w = -x.z;
    if (!(w > 0.0)) return false;
    *px = glm::dvec2(c.cx + ((c.fx * x.x) / w), c.cy - ((c.fy * x.y) / w));
    return true;
}

double pinhole_squared_error(const PinholeCamera& cam, const std::vector<glm::dvec3>& world,
                             const std::vector<glm::dvec2>& image) {
    assert(world.size() == image.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < world.size(); ++i) {
        glm::dvec2 px;
        if (!pinhole_project(cam, world[i], &px)) return std::numeric_limits<double>::infinity();
        const double dx = px.x - image[i].x;
        const double dy = px.y - image[i].y;
        sum = sum + ((dx * dx) + (dy * dy));
    }
    return sum;
}

double pinhole_rms_error(const PinholeCamera& cam, const std::vector<glm::dvec3>& world,
                         const std::vector<glm::dvec2>& image) {
    assert(world.size() == image.size());
    if (world.empty()) return 0.0;
    // sqrt(+inf / n) = +inf: a point behind the camera stays +infinity.
    return std::sqrt(pinhole_squared_error(cam, world, image) / static_cast<double>(world.size()));
}

PinholeCamera pinhole_from_gl_view(const double view[16], double fx, double fy, double cx, double cy, int width,
                                   int height) {
    PinholeCamera c;
    c.width = width;
    c.height = height;
    c.fx = fx;
    c.fy = fy;
    c.cx = cx;
    c.cy = cy;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) c.R[r][k] = view[k * 4 + r];
        c.t[r] = view[12 + r];
    }
    return c;
}

void pinhole_to_gl_view(const PinholeCamera& c, double view[16]) {
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) view[k * 4 + r] = c.R[r][k];
        view[12 + r] = c.t[r];
        view[r * 4 + 3] = 0.0;
    }
    view[15] = 1.0;
}

Result<PinholeCamera> pinhole_look_at(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                                      double fovy_deg, int width, int height) {
    if (width <= 0 || height <= 0)
        return Error("look-at: image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " must be positive");
    if (!(fovy_deg > 0.0 && fovy_deg < 180.0)) return Error("look-at: fovy_deg must be in (0, 180), got " + fmt(fovy_deg));
    const camera_detail::LookAtBasis b = camera_detail::look_at_basis(eye, target, up);
    if (!(b.dn > 0.0)) return Error("look-at: eye and target coincide");
    if (!(b.sn > 0.0)) return Error("look-at: up is parallel to the view direction");
    PinholeCamera c;
    c.width = width;
    c.height = height;
    for (int k = 0; k < 3; ++k) {
        c.R[0][k] = b.s[k];
        c.R[1][k] = b.u[k];
        c.R[2][k] = -b.f[k];
    }
    // t = −(R · eye), row by row (so t[2] is −((−f)·eye), not look_at's f·eye: equal but for the sign of a zero).
    for (int r = 0; r < 3; ++r) c.t[r] = -(((c.R[r][0] * eye.x) + (c.R[r][1] * eye.y)) + (c.R[r][2] * eye.z));
    c.fy = (static_cast<double>(height) * 0.5) / det_tan_deg(fovy_deg * 0.5);
    c.fx = c.fy;
    c.cx = static_cast<double>(width) * 0.5;
    c.cy = static_cast<double>(height) * 0.5;
    return c;
}

Result<PinholeCamera> pinhole_orbit(const OrbitCamera& o) {
    if (!(o.pitch_deg > -90.0 && o.pitch_deg < 90.0))
        return Error("orbit camera: pitch_deg must be in (-90, 90), got " + fmt(o.pitch_deg));
    if (!(o.distance > 0.0) || !std::isfinite(o.distance))
        return Error("orbit camera: distance must be positive, got " + fmt(o.distance));
    if (!std::isfinite(o.yaw_deg) || !std::isfinite(o.roll_deg))
        return Error("orbit camera: yaw_deg and roll_deg must be finite");
    const glm::dvec3 eye = orbit_eye(o.target, o.distance, o.yaw_deg, o.pitch_deg);
    auto cam = pinhole_look_at(eye, o.target, glm::dvec3(0.0, 1.0, 0.0), o.fovy_deg, o.width, o.height);
    if (!cam) return cam.error();
    PinholeCamera c = *cam;
    // Roll: R <- Rz R, t <- Rz t, Rz = [[c, s, 0], [-s, c, 0], [0, 0, 1]].
    const double cr = det_cos_deg(o.roll_deg), sr = det_sin_deg(o.roll_deg);
    for (int k = 0; k < 3; ++k) {
        const double r0 = c.R[0][k], r1 = c.R[1][k];
        c.R[0][k] = (cr * r0) + (sr * r1);
        c.R[1][k] = (cr * r1) - (sr * r0);
    }
    const double t0 = c.t[0], t1 = c.t[1];
    c.t[0] = (cr * t0) + (sr * t1);
    c.t[1] = (cr * t1) - (sr * t0);
    return c;
}

}  // namespace facetex
