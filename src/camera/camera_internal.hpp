// Private to the camera stage (src/camera/*.cpp): the binary64 vector operations every camera formula is
// written with, the look-at basis shared by the GL camera (camera.cpp look_at) and the pinhole camera
// (pinhole.cpp pinhole_look_at), and the small dense solvers of the landmark fit (linalg.cpp).
//
// Each operation is one IEEE binary64 operation in the order written (builds use -ffp-contract=off, so
// inlining these changes no byte). SPEC.md §3.2 and §5.10 state the same formulas.
#pragma once

#include "facetex/common.hpp"
#include "facetex/json.hpp"

#include <glm/vec3.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace facetex::camera_detail {

// ((a.x·b.x) + (a.y·b.y)) + (a.z·b.z).
inline double dot3(const glm::dvec3& a, const glm::dvec3& b) { return ((a.x * b.x) + (a.y * b.y)) + (a.z * b.z); }

// (a.y·b.z − a.z·b.y, a.z·b.x − a.x·b.z, a.x·b.y − a.y·b.x).
inline glm::dvec3 cross3(const glm::dvec3& a, const glm::dvec3& b) {
    return glm::dvec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
}

// sqrt(dot3(a, a)), correctly rounded.
inline double norm3(const glm::dvec3& a) { return std::sqrt(dot3(a, a)); }

// The binary64 of a stored float, exactly.
inline glm::dvec3 to_d(const glm::vec3& v) {
    return glm::dvec3(static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z));
}

// gluLookAt's orthonormal basis, binary64:
//   f = d / |d| with d = target − eye,  s = sx / |sx| with sx = f × up,  u = s × f
// (each component divided by the norm). The norms are returned so a caller can reject eye == target
// (!(dn > 0)) or up parallel to the view direction (!(sn > 0)); f, s and u are then not finite.
// The GL view matrix (look_at) and the pinhole rotation (pinhole_look_at) both have rows s, u, −f; their
// translations are written separately, see there.
struct LookAtBasis {
    glm::dvec3 f, s, u;
    double dn = 0.0;  // |target − eye|
    double sn = 0.0;  // |f × up|
};
inline LookAtBasis look_at_basis(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up) {
    LookAtBasis b;
    const glm::dvec3 d = target - eye;
    b.dn = norm3(d);
    b.f = glm::dvec3(d.x / b.dn, d.y / b.dn, d.z / b.dn);
    const glm::dvec3 sx = cross3(b.f, up);
    b.sn = norm3(sx);
    b.s = glm::dvec3(sx.x / b.sn, sx.y / b.sn, sx.z / b.sn);
    b.u = cross3(b.s, b.f);
    return b;
}

// A number in error messages: %.9g.
inline std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// An Error at the line and column of `at` in `file`.
inline Error json_error(const std::string& file, const Json& at, const std::string& msg) {
    return Error(file, at.line, at.column, msg);
}

// A finite number, or an Error naming `what`.
inline Result<double> json_finite(const Json& v, const std::string& file, const std::string& what) {
    if (!v.is_number() || !std::isfinite(v.as_number())) return json_error(file, v, what + ": expected a finite number");
    return v.as_number();
}

// linalg.cpp. Cholesky solve of the SPD system A x = b (n x n row-major, any n >= 1), no pivoting; false when a
// pivot is not positive (or not finite), x then partly written.
bool cholesky_solve(int n, const double* A, const double* b, double* x);
// Determinant of a 3 x 3 matrix by the first row: m00 (m11 m22 − m12 m21) − m01 (m10 m22 − m12 m20) + m02 (…).
double det3(const double m[3][3]);

// SPEC §3.3's Cayley step on a pose: R' = C(ω)·R with ω = (delta[0], delta[1], delta[2]), a = ω/2,
// C = I + k·(K + K²), K = [a]×, k = 2 / (1 + |a|²); t' = t + (delta[3], delta[4], delta[5]). binary64, sums
// left to right. The result keeps st's intrinsics (the caller steps those).
PinholeCamera cayley_pose_step(const PinholeCamera& st, const double* delta);

// One point's reprojection residual and first derivatives, shared by the per-view and the joint fit (SPEC §3.3):
// q = R·p, X = q + t, w = −X_z; res = (cx + fx·X_x/w − x, cy − fy·X_y/w − y). pose[r][0..2] = d res_r / dω for
// the Cayley step (dX/dω = −[q]×), pose[r][3..5] = d res_r / dt; dfx = X_x/w (row 0), dfy = −X_y/w (row 1);
// d/dcx = (1, 0), d/dcy = (0, 1). binary64, the written order.
struct PointJacobian {
    double res[2];
    double pose[2][6];
    double dfx, dfy;
};
inline PointJacobian point_jacobian(const PinholeCamera& st, const glm::dvec3& p, const glm::dvec2& px) {
    PointJacobian o;
    glm::dvec3 q;
    for (int r = 0; r < 3; ++r) q[r] = ((st.R[r][0] * p.x) + (st.R[r][1] * p.y)) + (st.R[r][2] * p.z);
    const glm::dvec3 X(q.x + st.t[0], q.y + st.t[1], q.z + st.t[2]);
    const double w = -X.z;
    o.res[0] = (st.cx + ((st.fx * X.x) / w)) - px.x;
    o.res[1] = (st.cy - ((st.fy * X.y) / w)) - px.y;
    // d(u, v) / d(X, Y, Z).
    const double du[3] = {st.fx / w, 0.0, (st.fx * X.x) / (w * w)};
    const double dv[3] = {0.0, -(st.fy / w), -((st.fy * X.y) / (w * w))};
    // dX / dω = −[q]×: rows (0, q3, −q2), (−q3, 0, q1), (q2, −q1, 0).
    const double dX[3][3] = {{0.0, q.z, -q.y}, {-q.z, 0.0, q.x}, {q.y, -q.x, 0.0}};
    const double* d[2] = {du, dv};
    for (int r = 0; r < 2; ++r) {
        for (int k = 0; k < 3; ++k)
            o.pose[r][k] = ((d[r][0] * dX[0][k]) + (d[r][1] * dX[1][k])) + (d[r][2] * dX[2][k]);
        for (int k = 0; k < 3; ++k) o.pose[r][3 + k] = d[r][k];
    }
    o.dfx = X.x / w;
    o.dfy = -(X.y / w);
    return o;
}

}  // namespace facetex::camera_detail
