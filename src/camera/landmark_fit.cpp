// Landmark camera fit (facetex/project.hpp, SPEC.md §3.3): >= 6 2D ↔ 3D correspondences → a PinholeCamera, by
//   checks -> Hartley normalisation and degeneracy checks -> normalised DLT -> RQ decomposition -> start camera
//   (OpenGL convention, the intrinsics policy of the options) -> in-front check -> Levenberg–Marquardt;
// and the landmark file reader.
//
// Every floating-point expression below is binary64 and written with explicit parentheses in the order it is
// evaluated (builds use -ffp-contract=off, so no FMA contraction). Sums over points/rows run in index order.
#include "facetex/project.hpp"

#include "camera_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace facetex::camera_detail {

PinholeCamera cayley_pose_step(const PinholeCamera& st, const double* delta) {
    PinholeCamera out = st;
    const double ax = delta[0] * 0.5, ay = delta[1] * 0.5, az = delta[2] * 0.5;
    const double K[3][3] = {{0.0, -az, ay}, {az, 0.0, -ax}, {-ay, ax, 0.0}};
    const double k = 2.0 / (1.0 + (((ax * ax) + (ay * ay)) + (az * az)));
    double C[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            const double k2 = ((K[r][0] * K[0][c]) + (K[r][1] * K[1][c])) + (K[r][2] * K[2][c]);
            C[r][c] = ((r == c) ? 1.0 : 0.0) + (k * (K[r][c] + k2));
        }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            out.R[r][c] = ((C[r][0] * st.R[0][c]) + (C[r][1] * st.R[1][c])) + (C[r][2] * st.R[2][c]);
    for (int r = 0; r < 3; ++r) out.t[r] = st.t[r] + delta[3 + r];
    return out;
}

}  // namespace facetex::camera_detail

namespace facetex {

using camera_detail::cayley_pose_step;
using camera_detail::cholesky_solve;
using camera_detail::det3;
using camera_detail::dot3;
using camera_detail::json_error;
using camera_detail::json_finite;
using camera_detail::norm3;
using camera_detail::to_d;

namespace {

// Hartley normalisation of k-dimensional points (k = 2 or 3): centroid m, mean distance to it d,
// scale sqrt(k) / d. Returns false when d == 0 (all points coincide).
template <int K>
bool hartley(const std::vector<glm::dvec3>& pts, double* mean, double* scale) {
    const std::size_t n = pts.size();
    for (int k = 0; k < K; ++k) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s = s + pts[i][k];
        mean[k] = s / static_cast<double>(n);
    }
    double dsum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        double r2 = 0.0;
        for (int k = 0; k < K; ++k) {
            const double d = pts[i][k] - mean[k];
            r2 = r2 + (d * d);
        }
        dsum = dsum + std::sqrt(r2);
    }
    const double dmean = dsum / static_cast<double>(n);
    if (!(dmean > 0.0)) return false;
    *scale = std::sqrt(static_cast<double>(K)) / dmean;
    return true;
}

// Eigenvalues (ascending) of the covariance sum(q q^T) / n of normalised points q = s (p - m).
template <int K>
void covariance_eigenvalues(const std::vector<glm::dvec3>& pts, const double* mean, double scale, double* ev) {
    double c[K * K] = {};
    for (const glm::dvec3& p : pts) {
        double q[K];
        for (int k = 0; k < K; ++k) q[k] = scale * (p[k] - mean[k]);
        for (int i = 0; i < K; ++i)
            for (int j = 0; j < K; ++j) c[i * K + j] = c[i * K + j] + (q[i] * q[j]);
    }
    for (int i = 0; i < K * K; ++i) c[i] = c[i] / static_cast<double>(pts.size());
    double vec[K * K];
    jacobi_eigen_symmetric(K, c, ev, vec);
}

constexpr double kDegenerateRatio = 1e-10;

struct LmState {
    double R[3][3];
    double t[3];
    double fx, fy, cx, cy;
};
// The LM cost: the sum of squared residuals (pinhole_squared_error); +inf when a focal length is not positive or
// a point is not in front.
double lm_cost(const PinholeCamera& c, const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image) {
    if (!(c.fx > 0.0) || !(c.fy > 0.0)) return std::numeric_limits<double>::infinity();
    return pinhole_squared_error(c, world, image);
}

// The input checks, in the order of SPEC §3.3 step 1 (the messages are in project.hpp).
Status fit_check_inputs(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image,
                        const LandmarkFitOptions& o) {
    if (world.size() != image.size())
        return Error("landmark fit: 2D and 3D point counts differ (" + std::to_string(image.size()) + " vs " +
                     std::to_string(world.size()) + ")");
    const std::size_t n = world.size();
    if (n < 6) return Error("landmark fit: need at least 6 point correspondences, got " + std::to_string(n));
    if (o.width <= 0 || o.height <= 0)
        return Error("landmark fit: image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " must be positive");
    if (!o.fit_principal_point && o.has_principal_point && (!std::isfinite(o.cx) || !std::isfinite(o.cy)))
        return Error("landmark fit: the fixed principal point is not finite");
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(world[i].x) || !std::isfinite(world[i].y) || !std::isfinite(world[i].z) ||
            !std::isfinite(image[i].x) || !std::isfinite(image[i].y))
            return Error("landmark fit: point " + std::to_string(i) +
                         (o.labels.size() == n ? " (" + o.labels[i] + ")" : std::string()) + " is not finite");
    }
    return Status::success();
}

// Hartley normalisations q3 = s3 (p - m3) of the 3D points and q2 = s2 (x - m2) of the 2D points.
struct Normalisation {
    double m3[3] = {0, 0, 0}, s3 = 0.0;
    double m2[3] = {0, 0, 0}, s2 = 0.0;  // m2[2] unused (the 2D points as (x, y, 0))
};

// Step 1: the normalisations, and the degeneracy checks on the eigenvalues of their covariances (3D points
// collinear, then coplanar; 2D points collinear).
Result<Normalisation> fit_normalise(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image) {
    const std::size_t n = world.size();
    Normalisation nm;
    std::vector<glm::dvec3> img3(n);
    for (std::size_t i = 0; i < n; ++i) img3[i] = glm::dvec3(image[i].x, image[i].y, 0.0);
    const char* kCollinear3 = "landmark fit: the 3D points are collinear (or coincident); a camera needs points spanning 3D";
    if (!hartley<3>(world, nm.m3, &nm.s3)) return Error(kCollinear3);
    {
        double ev[3];
        covariance_eigenvalues<3>(world, nm.m3, nm.s3, ev);
        if (!(ev[1] > kDegenerateRatio * ev[2])) return Error(kCollinear3);
        if (!(ev[0] > kDegenerateRatio * ev[2]))
            return Error("landmark fit: the 3D points are coplanar; the DLT needs points that are not all in one plane");
    }
    const char* kCollinear2 = "landmark fit: the 2D points are collinear (or coincident)";
    if (!hartley<2>(img3, nm.m2, &nm.s2)) return Error(kCollinear2);
    {
        double ev[2];
        covariance_eigenvalues<2>(img3, nm.m2, nm.s2, ev);
        if (!(ev[0] > kDegenerateRatio * ev[1])) return Error(kCollinear2);
    }
    return nm;
}

// A 3 x 4 projection matrix P (x ~ P [X, 1]), computer-vision convention (looking down +z, y down).
struct Projection34 {
    double P[3][4];
};

// Step 2: the normalised DLT. A^T A accumulated row by row, point by point; its eigenvector of the smallest
// eigenvalue (Jacobi) is the normalised camera Pn; denormalised P = T2^-1 * Pn * T3. Error when the system is
// rank-deficient (!(e1 > 1e-12 e11)).
Result<Projection34> fit_dlt(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image,
                             const Normalisation& nm) {
    const std::size_t n = world.size();
    const double* m3 = nm.m3;
    const double* m2 = nm.m2;
    const double s3 = nm.s3, s2 = nm.s2;
    double ata[144] = {};
    for (std::size_t i = 0; i < n; ++i) {
        const double X[4] = {s3 * (world[i].x - m3[0]), s3 * (world[i].y - m3[1]), s3 * (world[i].z - m3[2]), 1.0};
        const double u = s2 * (image[i].x - m2[0]);
        const double v = s2 * (image[i].y - m2[1]);
        double row[2][12];
        for (int k = 0; k < 4; ++k) {
            row[0][k] = X[k];
            row[0][4 + k] = 0.0;
            row[0][8 + k] = -(u * X[k]);
            row[1][k] = 0.0;
            row[1][4 + k] = X[k];
            row[1][8 + k] = -(v * X[k]);
        }
        for (int r = 0; r < 2; ++r)
            for (int a = 0; a < 12; ++a)
                for (int b = 0; b < 12; ++b) ata[a * 12 + b] = ata[a * 12 + b] + (row[r][a] * row[r][b]);
    }
    double ev[12], evec[144];
    jacobi_eigen_symmetric(12, ata, ev, evec);
    if (!(ev[1] > 1e-12 * ev[11]))
        return Error("landmark fit: the correspondences do not determine a camera (rank-deficient DLT system)");
    double Pn[3][4];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) Pn[r][k] = evec[r * 4 + k];
    // Denormalise: P = T2^-1 * Pn * T3 with T2^-1 = [[1/s2,0,m2x],[0,1/s2,m2y],[0,0,1]],
    // T3 = [[s3,0,0,-s3 m3x],[0,s3,0,-s3 m3y],[0,0,s3,-s3 m3z],[0,0,0,1]].
    double T2i[3][3] = {{1.0 / s2, 0.0, m2[0]}, {0.0, 1.0 / s2, m2[1]}, {0.0, 0.0, 1.0}};
    double T3[4][4] = {{s3, 0.0, 0.0, -(s3 * m3[0])},
                       {0.0, s3, 0.0, -(s3 * m3[1])},
                       {0.0, 0.0, s3, -(s3 * m3[2])},
                       {0.0, 0.0, 0.0, 1.0}};
    double Q[3][4];
    Projection34 out;
    double (&P)[3][4] = out.P;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) {
            double s = 0.0;
            for (int j = 0; j < 3; ++j) s = s + (T2i[r][j] * Pn[j][k]);
            Q[r][k] = s;
        }
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) {
            double s = 0.0;
            for (int j = 0; j < 4; ++j) s = s + (Q[r][j] * T3[j][k]);
            P[r][k] = s;
        }
    return out;
}

// P = K [R | t] in the computer-vision convention, K = [[fx0, sk0, cx0], [0, fy0, cy0], [0, 0, 1]] (the skew is
// not kept: the fit has none), rows r1, r2, r3 of R, t = (tx, ty, tz).
struct DltCamera {
    double fx0, fy0, cx0, cy0;
    glm::dvec3 r1, r2, r3;
    double tx, ty, tz;
};

// RQ decomposition (computer-vision convention: K = [[fx,sk,cx],[0,fy,cy],[0,0,1]], camera looks down +z,
// y down), by Gram–Schmidt from the third row: P's sign made det(M) > 0, P scaled by 1 / |row 3 of M|.
// Error when M (the left 3 x 3 of P) is singular: !(|det M| > 1e-12 |m0| |m1| |m2|).
Result<DltCamera> fit_rq(Projection34 proj) {
    double (&P)[3][4] = proj.P;
    double M[3][3];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) M[r][k] = P[r][k];
    double dm = det3(M);
    const double rn0 = norm3({M[0][0], M[0][1], M[0][2]}), rn1 = norm3({M[1][0], M[1][1], M[1][2]}),
                 rn2 = norm3({M[2][0], M[2][1], M[2][2]});
    if (!(std::fabs(dm) > 1e-12 * ((rn0 * rn1) * rn2))) return Error("landmark fit: the DLT camera is singular");
    if (dm < 0.0)
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) P[r][k] = -P[r][k];
    const double lam = rn2;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) P[r][k] = P[r][k] / lam;
    const glm::dvec3 p1(P[0][0], P[0][1], P[0][2]), p2(P[1][0], P[1][1], P[1][2]), r3(P[2][0], P[2][1], P[2][2]);
    const double cy0 = dot3(p2, r3);
    const glm::dvec3 p2o = p2 - (cy0 * r3);
    const double fy0 = norm3(p2o);
    const glm::dvec3 r2 = p2o / fy0;
    const double cx0 = dot3(p1, r3);
    const double sk0 = dot3(p1, r2);
    const glm::dvec3 p1o = (p1 - (cx0 * r3)) - (sk0 * r2);
    const double fx0 = norm3(p1o);
    const glm::dvec3 r1 = p1o / fx0;
    const double tz = P[2][3];
    const double ty = (P[1][3] - (cy0 * tz)) / fy0;
    const double tx = ((P[0][3] - (sk0 * ty)) - (cx0 * tz)) / fx0;
    return DltCamera{fx0, fy0, cx0, cy0, r1, r2, r3, tx, ty, tz};
}

// The LM start: the DLT pose in OpenGL convention (camera = F * CV camera with F = diag(1, -1, -1)), focal
// length(s) by the options ((fx0 + fy0) / 2 for square pixels), principal point by the options (the DLT's when
// fitted, else the fixed one, else the image centre).
PinholeCamera fit_start_camera(const DltCamera& d, const LandmarkFitOptions& o) {
    PinholeCamera st;
    st.width = o.width;
    st.height = o.height;
    for (int k = 0; k < 3; ++k) {
        st.R[0][k] = d.r1[k];
        st.R[1][k] = -d.r2[k];
        st.R[2][k] = -d.r3[k];
    }
    st.t[0] = d.tx;
    st.t[1] = -d.ty;
    st.t[2] = -d.tz;
    if (o.square_pixels) {
        st.fx = (d.fx0 + d.fy0) * 0.5;
        st.fy = st.fx;
    } else {
        st.fx = d.fx0;
        st.fy = d.fy0;
    }
    if (o.fit_principal_point) {
        st.cx = d.cx0;
        st.cy = d.cy0;
    } else if (o.has_principal_point) {
        st.cx = o.cx;
        st.cy = o.cy;
    } else {
        st.cx = static_cast<double>(o.width) * 0.5;
        st.cy = static_cast<double>(o.height) * 0.5;
    }
    return st;
}

// Error unless every point is in front of the camera (camera-space Z < 0).
// With labels, the message lists the points behind (in index order).
Status fit_check_in_front(const PinholeCamera& c, const std::vector<glm::dvec3>& world,
                          const std::vector<std::string>& labels) {
    const std::size_t n = world.size();
    std::size_t behind = 0;
    std::string which;
    for (std::size_t i = 0; i < n; ++i) {
        const double z = (((c.R[2][0] * world[i].x) + (c.R[2][1] * world[i].y)) + (c.R[2][2] * world[i].z)) + c.t[2];
        if (!(z < 0.0)) {
            ++behind;
            if (labels.size() == n) which += (which.empty() ? ": " : ", ") + labels[i];
        }
    }
    if (behind)
        return Error("landmark fit: " + std::to_string(behind) + " of " + std::to_string(n) +
                     " points are behind the fitted camera" + which);
    return Status::success();
}

// LM parameter layout: [w0 w1 w2 | t0 t1 t2 | f (or fx fy) | cx cy (optional)], np <= 10.
struct LmLayout {
    int nf = 1;  // focal parameters: 1 (square pixels) or 2
    int np = 7;  // all parameters
};
LmLayout lm_layout(const LandmarkFitOptions& o) {
    LmLayout l;
    l.nf = o.square_pixels ? 1 : 2;
    l.np = 6 + l.nf + (o.fit_principal_point ? 2 : 0);
    return l;
}

// Gauss–Newton normal equations at `st`: H = sum J^T J, g = sum J^T r over the points in order, residual
// r = projection - image, rotation increments about the camera axes (dX/dw = -[q]x with q = R p).
struct NormalEquations {
    double H[100] = {};
    double g[10] = {};
};
NormalEquations lm_normal_equations(const PinholeCamera& st, const std::vector<glm::dvec3>& world,
                                    const std::vector<glm::dvec2>& image, const LandmarkFitOptions& o,
                                    const LmLayout& lay) {
    const int nf = lay.nf, np = lay.np;
    NormalEquations ne;
    double* H = ne.H;
    double* g = ne.g;
    for (std::size_t i = 0; i < world.size(); ++i) {
        const camera_detail::PointJacobian pj = camera_detail::point_jacobian(st, world[i], image[i]);
        const double* res = pj.res;
        double J[2][10] = {};
        for (int r = 0; r < 2; ++r)
            for (int k = 0; k < 6; ++k) J[r][k] = pj.pose[r][k];
        J[0][6] = pj.dfx;
        J[1][o.square_pixels ? 6 : 7] = pj.dfy;
        if (o.fit_principal_point) {
            J[0][6 + nf] = 1.0;
            J[1][7 + nf] = 1.0;
        }
        for (int r = 0; r < 2; ++r)
            for (int a = 0; a < np; ++a) {
                g[a] = g[a] + (J[r][a] * res[r]);
                for (int b = 0; b < np; ++b) H[a * np + b] = H[a * np + b] + (J[r][a] * J[r][b]);
            }
    }
    return ne;
}

// The camera after a step `delta` from `st`: rotation R <- C(delta_w) R, C the Cayley transform of
// a = delta_w / 2, C = I + (2 / (1 + |a|^2)) ([a]x + [a]x^2); t, the focal length(s) and the principal point
// (when fitted) plus their increments.
PinholeCamera lm_apply_step(const PinholeCamera& st, const double* delta, const LandmarkFitOptions& o,
                            const LmLayout& lay) {
    const int nf = lay.nf;
    PinholeCamera cand = cayley_pose_step(st, delta);
    if (o.square_pixels) {
        cand.fx = st.fx + delta[6];
        cand.fy = cand.fx;
    } else {
        cand.fx = st.fx + delta[6];
        cand.fy = st.fy + delta[7];
    }
    if (o.fit_principal_point) {
        cand.cx = st.cx + delta[6 + nf];
        cand.cy = st.cy + delta[7 + nf];
    }
    return cand;
}

struct LmResult {
    PinholeCamera camera;
    double cost = 0.0;  // lm_cost of camera
    int iterations = 0;
};

// Step 3: Levenberg–Marquardt from `st`. Each iteration solves (H + lambda diag H) delta = -g (Cholesky); the
// step is accepted when it lowers the cost (lambda / 10, at least 1e-12; stop when the relative decrease is
// below 1e-12), else rejected (lambda * 10; stop above 1e16). At most o.max_iterations iterations, none when
// the cost is 0 or not finite.
LmResult levenberg_marquardt(PinholeCamera st, const std::vector<glm::dvec3>& world,
                             const std::vector<glm::dvec2>& image, const LandmarkFitOptions& o) {
    const LmLayout lay = lm_layout(o);
    const int np = lay.np;
    double cost = lm_cost(st, world, image);
    double lambda = 1e-3;
    int it = 0;
    while (it < o.max_iterations && cost > 0.0 && std::isfinite(cost)) {
        ++it;
        const NormalEquations ne = lm_normal_equations(st, world, image, o, lay);
        double A[100], rhs[10], delta[10];
        for (int a = 0; a < np; ++a) {
            for (int b = 0; b < np; ++b) A[a * np + b] = ne.H[a * np + b];
            A[a * np + a] = ne.H[a * np + a] * (1.0 + lambda);
            rhs[a] = -ne.g[a];
        }
        bool accepted = false;
        double new_cost = std::numeric_limits<double>::infinity();
        PinholeCamera cand = st;
        if (cholesky_solve(np, A, rhs, delta)) {
            cand = lm_apply_step(st, delta, o, lay);
            new_cost = lm_cost(cand, world, image);
            accepted = new_cost < cost;
        }
        if (accepted) {
            const double decrease = cost - new_cost;
            st = cand;
            cost = new_cost;
            lambda = std::max(lambda * 0.1, 1e-12);
            if (!(decrease > 1e-12 * cost)) break;  // converged: relative decrease below 1e-12
        } else {
            lambda = lambda * 10.0;
            if (lambda > 1e16) break;  // no descent direction left
        }
    }
    return LmResult{st, cost, it};
}

}  // namespace

Result<LandmarkFit> fit_camera_points(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image,
                                      const LandmarkFitOptions& o) {
    if (Status st = fit_check_inputs(world, image, o); !st) return st.error();
    const double n = static_cast<double>(world.size());
    auto norm = fit_normalise(world, image);
    if (!norm) return norm.error();
    auto proj = fit_dlt(world, image, *norm);
    if (!proj) return proj.error();
    auto dlt = fit_rq(*proj);
    if (!dlt) return dlt.error();
    const PinholeCamera start = fit_start_camera(*dlt, o);
    if (Status st = fit_check_in_front(start, world, o.labels); !st) return st.error();

    LandmarkFit fit;
    // The DLT camera with its own principal point and focal lengths (skew dropped), for the report.
    PinholeCamera dlt_camera = start;
    dlt_camera.fx = dlt->fx0;
    dlt_camera.fy = dlt->fy0;
    dlt_camera.cx = dlt->cx0;
    dlt_camera.cy = dlt->cy0;
    fit.dlt_rms_px = std::sqrt(lm_cost(dlt_camera, world, image) / n);

    const LmResult lm = levenberg_marquardt(start, world, image, o);
    fit.camera = lm.camera;
    fit.iterations = lm.iterations;
    fit.rms_px = std::sqrt(lm.cost / n);
    return fit;
}

namespace {

// One pin of a view (project.hpp PinEntry); `where` names it in messages.
Result<PinEntry> pin_from_json(const Json& pt, const std::string& file, const std::string& where) {
    if (!pt.is_object())
        return json_error(file, pt, where + ": expected {\"vertex\" or \"name\", \"x\", \"y\"}");
    PinEntry p;
    p.line = pt.line;
    p.column = pt.column;
    bool hx = false, hy = false, hname = false;
    for (const auto& [k, v] : pt.members()) {
        if (k == "vertex") {
            const double d = v.is_number() ? v.as_number() : -1.0;
            if (!(d >= 0.0 && d < 4294967295.0) || d != std::floor(d))
                return json_error(file, v, where + ": vertex must be a non-negative integer id");
            p.vertex = static_cast<Index>(d);
        } else if (k == "name") {
            if (!v.is_string() || v.as_string().empty())
                return json_error(file, v, where + ": name must be a non-empty string");
            p.name = v.as_string();
            hname = true;
        } else if (k == "x" || k == "y") {
            auto x = json_finite(v, file, where + ": " + k);
            if (!x) return x.error();
            (k == "x" ? p.x : p.y) = *x;
            (k == "x" ? hx : hy) = true;
        } else if (k == "confidence") {
            if (!v.is_number() || !(v.as_number() >= 0.0 && v.as_number() <= 1.0))
                return json_error(file, v, where + ": confidence must be a number in [0, 1]");
            p.confidence = v.as_number();
        } else if (k == "spread_px") {
            if (!v.is_number() || !(v.as_number() >= 0.0) || !std::isfinite(v.as_number()))
                return json_error(file, v, where + ": spread_px must be a finite number >= 0");
            p.spread_px = v.as_number();
        } else {
            return json_error(file, v, where + ": unknown member '" + k +
                                           "' (expected vertex, name, x, y, confidence, spread_px)");
        }
    }
    if ((p.vertex == kNoIndex && !hname) || !hx || !hy)
        return json_error(file, pt, where + ": needs vertex or name, and x and y");
    return p;
}

// "L:C" of a pin, for "first at" in the duplicate messages.
std::string at_text(const PinEntry& p) { return std::to_string(p.line) + ":" + std::to_string(p.column); }

// The duplicate rule of a view (project.hpp): an Error at the second pin, or success.
Status check_duplicates(const LandmarkView& lv, const std::string& file) {
    for (std::size_t i = 0; i < lv.pins.size(); ++i)
        for (std::size_t k = 0; k < i; ++k) {
            const PinEntry& a = lv.pins[k];
            const PinEntry& b = lv.pins[i];
            const bool av = a.vertex != kNoIndex, bv = b.vertex != kNoIndex;
            std::string what;
            if (av && bv && a.vertex == b.vertex) what = "vertex " + std::to_string(b.vertex);
            else if (av == bv && !b.name.empty() && a.name == b.name) what = "'" + b.name + "'";
            if (what.empty()) continue;
            return Error(file, b.line, b.column,
                         "landmarks: view '" + lv.name + "' pin " + std::to_string(i) + ": " + what +
                             " is pinned twice (first at " + at_text(a) + ")");
        }
    return Status::success();
}

}  // namespace

Result<LandmarkFile> landmark_file_from_json(const Json& j, const std::string& file) {
    if (!j.is_object()) return json_error(file, j, "landmarks: expected an object with \"views\"");
    LandmarkFile out;
    const Json* views = nullptr;
    for (const auto& [key, v] : j.members()) {
        if (key == "views") {
            views = &v;
        } else if (key == "scheme" || key == "detector") {
            if (!v.is_string()) return json_error(file, v, "landmarks: \"" + key + "\" must be a string");
            if (key == "scheme") {
                out.scheme = v.as_string();
                out.scheme_line = v.line;
                out.scheme_column = v.column;
            }
        } else if (key == "detections" || key == "compare_map") {
            if (!v.is_object()) return json_error(file, v, "landmarks: \"" + key + "\" must be an object");
        } else {
            return json_error(file, v, "landmarks: unknown member '" + key +
                                           "' (expected views, scheme, detector, detections, compare_map)");
        }
    }
    if (!views) return Error(file, j.line, j.column, "landmarks: missing \"views\"");
    if (!views->is_object()) return json_error(file, *views, "landmarks: \"views\" must be an object");
    for (const auto& [name, arr] : views->members()) {
        if (!arr.is_array()) return json_error(file, arr, "landmarks: view '" + name + "': expected an array of points");
        LandmarkView lv;
        lv.name = name;
        lv.line = arr.line;
        lv.column = arr.column;
        for (std::size_t i = 0; i < arr.size(); ++i) {
            auto p = pin_from_json(arr[i], file, "landmarks: view '" + name + "' point " + std::to_string(i));
            if (!p) return p.error();
            if (p->vertex != kNoIndex) lv.points.push_back(Landmark{p->x, p->y, p->vertex});
            lv.pins.push_back(std::move(*p));
        }
        if (Status s = check_duplicates(lv, file); !s) return s.error();
        out.views.push_back(std::move(lv));
    }
    return out;
}

Result<std::vector<LandmarkView>> landmarks_from_json(const Json& j, const std::string& file) {
    auto pf = landmark_file_from_json(j, file);
    if (!pf) return pf.error();
    return std::move(pf->views);
}

Json landmark_file_to_json(const LandmarkFile& pins) {
    Json j = Json::object();
    if (!pins.scheme.empty()) j.set("scheme", Json::string(pins.scheme));
    Json views = Json::object();
    for (const LandmarkView& lv : pins.views) {
        Json arr = Json::array();
        for (const PinEntry& p : lv.pins) {
            Json o = Json::object();
            if (p.vertex != kNoIndex) o.set("vertex", Json::number(static_cast<double>(p.vertex)));
            if (!p.name.empty()) o.set("name", Json::string(p.name));
            o.set("x", Json::number(p.x));
            o.set("y", Json::number(p.y));
            if (p.confidence >= 0.0) o.set("confidence", Json::number(p.confidence));
            if (p.spread_px >= 0.0) o.set("spread_px", Json::number(p.spread_px));
            arr.push(std::move(o));
        }
        views.set(lv.name, std::move(arr));
    }
    j.set("views", std::move(views));
    return j;
}

Result<LandmarkFit> fit_camera_landmarks(const Mesh& mesh, const std::vector<Landmark>& landmarks,
                                         const LandmarkFitOptions& options) {
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    world.reserve(landmarks.size());
    image.reserve(landmarks.size());
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
        const Landmark& l = landmarks[i];
        if (l.vertex >= mesh.positions.size())
            return Error("landmark fit: landmark " + std::to_string(i) + ": vertex id " + std::to_string(l.vertex) +
                         " out of range (mesh has " + std::to_string(mesh.positions.size()) + " vertices)");
        world.push_back(to_d(mesh.positions[l.vertex]));
        image.push_back(glm::dvec2(l.x, l.y));
    }
    return fit_camera_points(world, image, options);
}

}  // namespace facetex
