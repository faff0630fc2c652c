// One camera for all photos (facetex/project.hpp fit_shared_camera_points, SPEC.md §3.3 "Shared focal
// length"): per-view DLT poses, one focal length (and principal point) shared by every view, bounded, refined
// by one Levenberg–Marquardt over all views; and the plausibility limits of a fitted camera (SPEC.md §3.7).
//
// Every floating-point expression is binary64 with its evaluation order written out (builds use
// -ffp-contract=off). Sums run over views in order, then points in order, u row before v row.
#include "facetex/project.hpp"

#include "camera_internal.hpp"

#include "facetex/detmath.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace facetex {

using camera_detail::cholesky_solve;

namespace {

// The state of the joint fit: each view's pose, the shared intrinsics.
struct JointState {
    std::vector<PinholeCamera> cams;  // R, t per view; fx = fy = f, cx, cy the same in every view
    double f = 0.0, cx = 0.0, cy = 0.0;
};

void set_intrinsics(JointState& s) {
    for (PinholeCamera& c : s.cams) {
        c.fx = s.f;
        c.fy = s.f;
        c.cx = s.cx;
        c.cy = s.cy;
    }
}

// Sum over views (in order) of pinhole_squared_error; +inf when f is not positive or a point is not in front.
double joint_cost(const JointState& s, const std::vector<SharedFitView>& views) {
    if (!(s.f > 0.0)) return std::numeric_limits<double>::infinity();
    double cost = 0.0;
    for (std::size_t v = 0; v < views.size(); ++v) cost = cost + pinhole_squared_error(s.cams[v], views[v].world, views[v].image);
    return cost;
}

// Gauss–Newton normal equations H = sum J^T J, g = sum J^T r at `s`; parameter layout
// [view v: w (3), t (3) at 6 v | f at 6 V | cx, cy at 6 V + 1, 6 V + 2]. Per point only its view's 6 pose
// parameters and the intrinsics are non-zero; the products of zeros are not added (adding +0 changes no sum).
void joint_normal_equations(const JointState& s, const std::vector<SharedFitView>& views, bool fit_pp, int np,
                            std::vector<double>& H, std::vector<double>& g) {
    const int V = static_cast<int>(views.size());
    H.assign(static_cast<std::size_t>(np) * static_cast<std::size_t>(np), 0.0);
    g.assign(static_cast<std::size_t>(np), 0.0);
    const int nl = fit_pp ? 9 : 7;  // local parameters per point: pose (6), f, (cx, cy)
    for (int v = 0; v < V; ++v) {
        const PinholeCamera& st = s.cams[static_cast<std::size_t>(v)];
        int idx[9];
        for (int k = 0; k < 6; ++k) idx[k] = (6 * v) + k;
        idx[6] = 6 * V;
        idx[7] = (6 * V) + 1;
        idx[8] = (6 * V) + 2;
        const std::vector<glm::dvec3>& world = views[static_cast<std::size_t>(v)].world;
        const std::vector<glm::dvec2>& image = views[static_cast<std::size_t>(v)].image;
        for (std::size_t i = 0; i < world.size(); ++i) {
            const camera_detail::PointJacobian pj = camera_detail::point_jacobian(st, world[i], image[i]);
            const double* res = pj.res;
            double J[2][9] = {};
            for (int r = 0; r < 2; ++r)
                for (int k = 0; k < 6; ++k) J[r][k] = pj.pose[r][k];
            J[0][6] = pj.dfx;
            J[1][6] = pj.dfy;
            if (fit_pp) {
                J[0][7] = 1.0;
                J[1][8] = 1.0;
            }
            for (int r = 0; r < 2; ++r)
                for (int a = 0; a < nl; ++a) {
                    g[static_cast<std::size_t>(idx[a])] = g[static_cast<std::size_t>(idx[a])] + (J[r][a] * res[r]);
                    for (int b = 0; b < nl; ++b) {
                        const std::size_t h = (static_cast<std::size_t>(idx[a]) * static_cast<std::size_t>(np)) +
                                              static_cast<std::size_t>(idx[b]);
                        H[h] = H[h] + (J[r][a] * J[r][b]);
                    }
                }
        }
    }
}

double median_of(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return (n % 2) ? v[n / 2] : ((v[(n / 2) - 1] + v[n / 2]) * 0.5);
}

std::string fmt_printf(const char* f, double x) {
    char b[64];
    std::snprintf(b, sizeof b, f, x);
    return b;
}

// Step 1: each view's DLT (no refinement). A DLT that gives no camera (nearly coplanar face points, a
// template of another shape) is marked for the nominal orbit start when the view has one; input errors stay
// errors. out.dlt_focal_px gets each view's DLT focal length (0 for an orbit start); *in_range those in range.
Status dlt_starts(const std::vector<SharedFitView>& views, const SharedFitOptions& o, SharedFit& out, JointState& s,
                  std::vector<bool>& from_yaw, std::vector<double>* in_range) {
    LandmarkFitOptions lo;
    lo.width = o.width;
    lo.height = o.height;
    lo.square_pixels = true;
    lo.fit_principal_point = o.fit_principal_point;
    lo.has_principal_point = o.has_principal_point;
    lo.cx = o.cx;
    lo.cy = o.cy;
    lo.max_iterations = 0;
    for (const SharedFitView& view : views) {
        lo.labels = view.labels;
        auto fit = fit_camera_points(view.world, view.image, lo);
        if (!fit) {
            const std::string& m = fit.error().message;
            const bool dlt_failed = m.find("behind the fitted camera") != std::string::npos ||
                                    m.find("singular") != std::string::npos || m.find("rank-deficient") != std::string::npos ||
                                    m.find("coplanar") != std::string::npos;
            if (!view.has_start_yaw || !dlt_failed) return Error("view \"" + view.name + "\": " + m);
            from_yaw[s.cams.size()] = true;
            s.cams.push_back(PinholeCamera{});
            out.dlt_focal_px.push_back(0.0);
            continue;
        }
        s.cams.push_back(fit->camera);
        out.dlt_focal_px.push_back(fit->camera.fx);
        if (fit->camera.fx >= o.f_min && fit->camera.fx <= o.f_max) in_range->push_back(fit->camera.fx);
    }
    return Status::success();
}

// The orbit start of a view without a DLT camera: yaw start_yaw_deg, pitch 0, looking at the points'
// centroid from the distance at which their RMS spread about it, s_w, appears as the pixels' RMS spread about
// theirs, s_i: d = f0 s_w / s_i.
Result<PinholeCamera> orbit_start(const SharedFitView& view, double f0, int width, int height) {
    const std::vector<glm::dvec3>& world = view.world;
    const std::vector<glm::dvec2>& image = view.image;
    const double n = static_cast<double>(world.size());
    glm::dvec3 m(0.0);
    glm::dvec2 mi(0.0);
    for (std::size_t i = 0; i < world.size(); ++i) {
        m = glm::dvec3(m.x + world[i].x, m.y + world[i].y, m.z + world[i].z);
        mi = glm::dvec2(mi.x + image[i].x, mi.y + image[i].y);
    }
    m = glm::dvec3(m.x / n, m.y / n, m.z / n);
    mi = glm::dvec2(mi.x / n, mi.y / n);
    double sw = 0.0, si = 0.0;
    for (std::size_t i = 0; i < world.size(); ++i) {
        const glm::dvec3 d(world[i].x - m.x, world[i].y - m.y, world[i].z - m.z);
        const glm::dvec2 e(image[i].x - mi.x, image[i].y - mi.y);
        sw = sw + (((d.x * d.x) + (d.y * d.y)) + (d.z * d.z));
        si = si + ((e.x * e.x) + (e.y * e.y));
    }
    OrbitCamera oc;
    oc.yaw_deg = view.start_yaw_deg;
    oc.target = m;
    oc.distance = si > 0.0 ? (f0 * std::sqrt(sw / n)) / std::sqrt(si / n) : 1.0;
    oc.width = width;
    oc.height = height;
    auto pc = pinhole_orbit(oc);
    if (!pc) return Error("view \"" + view.name + "\": landmark fit: " + pc.error().message);
    return *pc;
}

// Step 2's rest: the shared principal point (the views' mean, or the first's), and each view moved along its
// axis so its points keep their image size at the shared focal length; every point must stay in front.
Status shared_start(const std::vector<SharedFitView>& views, const SharedFitOptions& o, const SharedFit& out, JointState& s) {
    const std::size_t V = views.size();
    if (o.fit_principal_point) {
        double sx = 0.0, sy = 0.0;
        for (const PinholeCamera& c : s.cams) {
            sx = sx + c.cx;
            sy = sy + c.cy;
        }
        s.cx = sx / static_cast<double>(V);
        s.cy = sy / static_cast<double>(V);
    } else {
        s.cx = s.cams[0].cx;
        s.cy = s.cams[0].cy;
    }
    for (std::size_t v = 0; v < V; ++v) {
        PinholeCamera& c = s.cams[v];
        const std::vector<glm::dvec3>& world = views[v].world;
        double m[3] = {0.0, 0.0, 0.0};
        for (const glm::dvec3& p : world)
            for (int k = 0; k < 3; ++k) m[k] = m[k] + p[k];
        for (int k = 0; k < 3; ++k) m[k] = m[k] / static_cast<double>(world.size());
        const double wc = -((((c.R[2][0] * m[0]) + (c.R[2][1] * m[1])) + (c.R[2][2] * m[2])) + c.t[2]);
        c.t[2] = c.t[2] - (((s.f / out.dlt_focal_px[v]) - 1.0) * wc);
        std::size_t behind = 0;
        for (const glm::dvec3& p : world) {
            const double z = (((c.R[2][0] * p.x) + (c.R[2][1] * p.y)) + (c.R[2][2] * p.z)) + c.t[2];
            if (!(z < 0.0)) ++behind;
        }
        if (behind)
            return Error("view \"" + views[v].name + "\": landmark fit: " + std::to_string(behind) + " of " +
                         std::to_string(world.size()) + " points are behind the camera at the shared start focal length");
    }
    set_intrinsics(s);
    return Status::success();
}

// Step 3: Levenberg–Marquardt over every view at once (poses, the shared f, optionally the principal point);
// f held on a bound while the descent points out of the range. Returns the iterations.
int refine_jointly(const std::vector<SharedFitView>& views, const SharedFitOptions& o, JointState& s) {
    const std::size_t V = views.size();
    const int np = (6 * static_cast<int>(V)) + 1 + (o.fit_principal_point ? 2 : 0);
    const int jf = 6 * static_cast<int>(V);
    double cost = joint_cost(s, views);
    double lambda = 1e-3;
    int it = 0;
    std::vector<double> H, g, A(static_cast<std::size_t>(np) * static_cast<std::size_t>(np)), rhs(static_cast<std::size_t>(np)),
        delta(static_cast<std::size_t>(np));
    while (it < o.max_iterations && cost > 0.0 && std::isfinite(cost)) {
        ++it;
        joint_normal_equations(s, views, o.fit_principal_point, np, H, g);
        for (int a = 0; a < np; ++a) {
            for (int b = 0; b < np; ++b) A[static_cast<std::size_t>((a * np) + b)] = H[static_cast<std::size_t>((a * np) + b)];
            A[static_cast<std::size_t>((a * np) + a)] = H[static_cast<std::size_t>((a * np) + a)] * (1.0 + lambda);
            rhs[static_cast<std::size_t>(a)] = -g[static_cast<std::size_t>(a)];
        }
        const double gf = g[static_cast<std::size_t>(jf)];
        if ((s.f == o.f_min && gf > 0.0) || (s.f == o.f_max && gf < 0.0)) {
            for (int k = 0; k < np; ++k) {
                A[static_cast<std::size_t>((jf * np) + k)] = 0.0;
                A[static_cast<std::size_t>((k * np) + jf)] = 0.0;
            }
            A[static_cast<std::size_t>((jf * np) + jf)] = 1.0;
            rhs[static_cast<std::size_t>(jf)] = 0.0;
        }
        bool accepted = false;
        double new_cost = std::numeric_limits<double>::infinity();
        JointState cand = s;
        if (cholesky_solve(np, A.data(), rhs.data(), delta.data())) {
            for (std::size_t v = 0; v < V; ++v) cand.cams[v] = camera_detail::cayley_pose_step(cand.cams[v], &delta[6 * v]);
            cand.f = std::min(std::max(s.f + delta[static_cast<std::size_t>(jf)], o.f_min), o.f_max);
            if (o.fit_principal_point) {
                cand.cx = s.cx + delta[static_cast<std::size_t>(jf + 1)];
                cand.cy = s.cy + delta[static_cast<std::size_t>(jf + 2)];
            }
            set_intrinsics(cand);
            new_cost = joint_cost(cand, views);
            accepted = new_cost < cost;
        }
        if (accepted) {
            const double decrease = cost - new_cost;
            s = cand;
            cost = new_cost;
            lambda = std::max(lambda * 0.1, 1e-12);
            if (!(decrease > 1e-12 * cost)) break;
        } else {
            lambda = lambda * 10.0;
            if (lambda > 1e16) break;
        }
    }
    return it;
}

}  // namespace

Result<SharedFit> fit_shared_camera_points(const std::vector<SharedFitView>& views, const SharedFitOptions& o) {
    if (views.empty()) return Error("landmark fit: no views");
    if (!(o.f_min > 0.0) || !(o.f_min <= o.f_max) || !std::isfinite(o.f_max))
        return Error("landmark fit: the focal range [" + fmt_printf("%g", o.f_min) + ", " + fmt_printf("%g", o.f_max) +
                     "] px is not 0 < min <= max");
    const std::size_t V = views.size();
    SharedFit out;
    JointState s;
    std::vector<double> dlt_ok;  // the DLT focal lengths in range, for the median
    std::vector<bool> from_yaw(V, false);
    if (Status st = dlt_starts(views, o, out, s, from_yaw, &dlt_ok); !st) return st.error();
    // Step 2: the shared start.
    s.f = dlt_ok.empty() ? std::sqrt(o.f_min * o.f_max) : median_of(dlt_ok);
    out.start_focal_px = s.f;
    for (std::size_t v = 0; v < V; ++v) {
        if (!from_yaw[v]) continue;
        auto pc = orbit_start(views[v], s.f, o.width, o.height);
        if (!pc) return pc.error();
        s.cams[v] = *pc;
        out.dlt_focal_px[v] = s.f;  // no DLT focal: the start's, so step 2's axis move is none
    }
    if (Status st = shared_start(views, o, out, s); !st) return st.error();
    const int it = refine_jointly(views, o, s);
    out.cameras = s.cams;
    out.started_from_yaw = from_yaw;
    out.focal_px = s.f;
    out.focal_at_bound = s.f == o.f_min || s.f == o.f_max;
    out.iterations = it;
    std::size_t n_all = 0;
    double sum_all = 0.0;
    for (std::size_t v = 0; v < V; ++v) {
        const double e = pinhole_squared_error(s.cams[v], views[v].world, views[v].image);
        out.rms_px.push_back(std::sqrt(e / static_cast<double>(views[v].world.size())));
        sum_all = sum_all + e;
        n_all += views[v].world.size();
    }
    out.rms_px_all = std::sqrt(sum_all / static_cast<double>(n_all));
    return out;
}

// ---- plausibility (SPEC.md §3.7) ----

CameraLimits camera_limits(int width, int height) {
    CameraLimits l;
    const double L = static_cast<double>(std::max(width, height));
    l.focal_min_px = L * 0.5;  // L / (2 tan 45°), tan 45° = 1 exactly
    l.focal_max_px = L / (2.0 * det_tan_deg(5.0));
    const double w = static_cast<double>(width), h = static_cast<double>(height);
    l.rms_max_px = std::sqrt((w * w) + (h * h)) / 50.0;
    return l;
}

double camera_yaw_deg(const PinholeCamera& c) {
    return det_atan2(c.R[2][0], c.R[2][2]) * (180.0 / 3.14159265358979323846);
}

std::vector<std::string> camera_check_failures(const CameraLimits& l, const CameraFigures& f) {
    std::vector<std::string> out;
    const std::string head = "camera check: view " + f.view + ": ";
    if (!(f.focal_px >= l.focal_min_px && f.focal_px <= l.focal_max_px))
        out.push_back(head + "focal length " + fmt_printf("%.1f", f.focal_px) + " px is outside the plausible range " +
                      fmt_printf("%.1f", l.focal_min_px) + ".." + fmt_printf("%.1f", l.focal_max_px) +
                      " px (field of view 10..90\xC2\xB0 across the longer image side)");
    const std::string yaw = "yaw " + fmt_printf("%+.1f", f.yaw_deg) + "\xC2\xB0";
    if (f.view == "left" && !(f.yaw_deg <= -l.side_yaw_min_deg))
        out.push_back(head + yaw + " is not on the left side (expected <= " + fmt_printf("%+.1f", -l.side_yaw_min_deg) + "\xC2\xB0)");
    else if (f.view == "right" && !(f.yaw_deg >= l.side_yaw_min_deg))
        out.push_back(head + yaw + " is not on the right side (expected >= " + fmt_printf("%+.1f", l.side_yaw_min_deg) + "\xC2\xB0)");
    else if (f.view == "front" && !(std::fabs(f.yaw_deg) <= l.front_yaw_max_deg))
        out.push_back(head + yaw + " is not frontal (expected |yaw| <= " + fmt_printf("%.1f", l.front_yaw_max_deg) + "\xC2\xB0)");
    if (f.has_rms && !(f.rms_px <= l.rms_max_px))
        out.push_back(head + "pin residual " + fmt_printf("%.1f", f.rms_px) + " px RMS is above the limit " +
                      fmt_printf("%.1f", l.rms_max_px) + " px (1/50 of the image diagonal)");
    if (f.has_iou && !(f.iou >= l.iou_min))
        out.push_back(head + "silhouette IoU " + fmt_printf("%.3f", f.iou) + " is below the limit " + fmt_printf("%.3f", l.iou_min));
    return out;
}

}  // namespace facetex
