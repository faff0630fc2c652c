// View registration (SPEC.md §6.18): a smooth, bounded, per-view affine flow in photo pixels that lines each
// view's photo up with the reference view's where both see the surface, so the weighted mean of the views
// does not blur features that the cameras place a fraction of a pixel apart.
//
// Model at overlap point k (both views see it at weight ≥ 65535/8): g_c · I_v,c(p_k + d(p_k)) = I_r,c(q_k),
// c = R, G, B, with d affine in the view's normalised pixel coordinates and g_c a per-channel gain (the
// exposures differ; §6.6 solves the real gains later). Gauss-Newton: linearise I_v at the current flow with
// central differences of step 1 px, solve the 9 × 9 normal equations (6 flow steps, 3 gains), weights
// min(w_v, w_r)/65535, a ridge on the flow (slopes 1/100 of the shift terms' mean curvature, shifts 10⁻⁶) so
// a narrow overlap strip leaves the unconstrained slope near 0. All sums binary64 in point order, one thread.
#include "register.hpp"

#include "photo_kernel.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace facetex {
namespace bake {

namespace {

constexpr int kUnknowns = 9;
constexpr int kIterations = 6;
constexpr std::uint32_t kMinWeight = 65535 / 8;
constexpr std::uint64_t kMinPoints = 256;
constexpr double kMaxShift = 2.0, kMaxSlope = 1.0;

// I(px, py) per channel in 0..255 units (Catmull-Rom, unrounded: Q28 / 2^28 is exact in binary64).
void read(const Texture& t, double px, double py, double out[3]) {
    std::int64_t q[3];
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), px, py, q);
    for (int c = 0; c < 3; ++c) out[c] = static_cast<double>(q[c]) / 268435456.0;
}

// Solves A·x = b (n × n, row-major) by Gaussian elimination with partial pivoting (the first row of largest
// |pivot|). False when singular.
bool solve_linear(std::array<double, kUnknowns * kUnknowns> A, std::array<double, kUnknowns> b,
                  std::array<double, kUnknowns>& x) {
    const int n = kUnknowns;
    for (int col = 0; col < n; ++col) {
        int piv = col;
        for (int r = col + 1; r < n; ++r)
            if (std::fabs(A[r * n + col]) > std::fabs(A[piv * n + col])) piv = r;
        if (!(std::fabs(A[piv * n + col]) > 0.0)) return false;
        if (piv != col) {
            for (int k = 0; k < n; ++k) std::swap(A[col * n + k], A[piv * n + k]);
            std::swap(b[col], b[piv]);
        }
        for (int r = col + 1; r < n; ++r) {
            const double m = A[r * n + col] / A[col * n + col];
            for (int k = col; k < n; ++k) A[r * n + k] = A[r * n + k] - (m * A[col * n + k]);
            b[r] = b[r] - (m * b[col]);
        }
    }
    for (int r = n - 1; r >= 0; --r) {
        double s = b[r];
        for (int k = r + 1; k < n; ++k) s = s - (A[r * n + k] * x[k]);
        x[r] = s / A[r * n + r];
    }
    return true;
}

ViewFlow register_one(const Texture& pv, const std::vector<double>& ref_rgb, const std::vector<RegHit>& hits,
                      const std::vector<std::uint32_t>& pts, std::size_t NV, std::size_t v, std::size_t r) {
    ViewFlow f;
    const int W = pv.width, H = pv.height;
    const double hw = 0.5 * static_cast<double>(W), hh = 0.5 * static_cast<double>(H);
    double g[3] = {1.0, 1.0, 1.0};
    std::vector<std::uint8_t> use(pts.size(), 1);
    double prev_mean = 0.0;
    for (int it = 0; it < kIterations; ++it) {
        std::array<double, kUnknowns * kUnknowns> N{};
        std::array<double, kUnknowns> rhs{};
        double err_sum = 0.0, sq_sum = 0.0, wsum = 0.0;
        for (std::size_t k = 0; k < pts.size(); ++k) {
            const std::size_t p = pts[k];
            const RegHit& hv = hits[p * NV + v];
            const RegHit& hr = hits[p * NV + r];
            const double xh = (hv.px - hw) / hw, yh = (hv.py - hh) / hh;
            double dx, dy;
            flow_at(f, W, H, hv.px, hv.py, dx, dy);
            const double qx = hv.px + dx, qy = hv.py + dy;
            double I[3], xp[3], xm[3], yp[3], ym[3];
            read(pv, qx, qy, I);
            read(pv, qx + 1.0, qy, xp);
            read(pv, qx - 1.0, qy, xm);
            read(pv, qx, qy + 1.0, yp);
            read(pv, qx, qy - 1.0, ym);
            const double* R = &ref_rgb[k * 3];
            double e = 0.0, sq = 0.0;
            for (int c = 0; c < 3; ++c) {
                const double res = (g[c] * I[c]) - R[c];
                e += std::fabs(res);
                sq += res * res;
            }
            // Outliers (specular spots, occlusion the z-buffers missed): after the first pass a point whose
            // residual exceeds 3× the previous pass's mean is left out of this pass.
            if (it > 0) use[k] = e <= 3.0 * prev_mean ? 1 : 0;
            const double w = static_cast<double>(std::min(hv.w, hr.w)) / 65535.0;
            err_sum += w * e;
            sq_sum += w * sq;
            wsum += w;
            if (!use[k]) continue;
            const double basis[3] = {1.0, xh, yh};
            for (int c = 0; c < 3; ++c) {
                const double gx = 0.5 * (xp[c] - xm[c]), gy = 0.5 * (yp[c] - ym[c]);
                double row[kUnknowns] = {};
                for (int j = 0; j < 3; ++j) {
                    row[j] = (g[c] * gx) * basis[j];
                    row[3 + j] = (g[c] * gy) * basis[j];
                }
                row[6 + c] = I[c];
                // Target: g_c·I_c + g_c·∇I_c·δd = R_c, with g_c the new gain (linear in the unknowns).
                for (int a = 0; a < kUnknowns; ++a) {
                    if (row[a] == 0.0) continue;
                    const double wa = w * row[a];
                    for (int b = 0; b < kUnknowns; ++b) N[a * kUnknowns + b] += wa * row[b];
                    rhs[a] += wa * R[c];
                }
            }
        }
        prev_mean = wsum > 0.0 ? err_sum / wsum : 0.0;
        const double rms = wsum > 0.0 ? std::sqrt(sq_sum / (3.0 * wsum)) : 0.0;
        if (it == 0) f.rms_before = rms;
        f.rms_after = rms;
        // Ridge towards d = 0 on the total flow a + δ: (N + Λ)·δ = rhs − Λ·a.
        const double shift_curv = 0.5 * (N[0 * kUnknowns + 0] + N[3 * kUnknowns + 3]);
        const double lam[6] = {1e-6 * shift_curv, 1e-2 * shift_curv, 1e-2 * shift_curv,
                               1e-6 * shift_curv, 1e-2 * shift_curv, 1e-2 * shift_curv};
        for (int j = 0; j < 6; ++j) {
            N[j * kUnknowns + j] += lam[j];
            rhs[j] -= lam[j] * f.a[static_cast<std::size_t>(j)];
        }
        std::array<double, kUnknowns> x{};
        if (!solve_linear(N, rhs, x)) break;
        double step = 0.0;
        for (int j = 0; j < 6; ++j) {
            const double lim = (j == 0 || j == 3) ? kMaxShift : kMaxSlope;
            const double na = std::min(lim, std::max(-lim, f.a[static_cast<std::size_t>(j)] + x[static_cast<std::size_t>(j)]));
            step = std::max(step, std::fabs(na - f.a[static_cast<std::size_t>(j)]));
            f.a[static_cast<std::size_t>(j)] = na;
        }
        for (int c = 0; c < 3; ++c) g[c] = x[static_cast<std::size_t>(6 + c)];
        f.iterations = it + 1;
        if (step < 1e-3) break;
    }
    f.points = pts.size();
    return f;
}

}  // namespace

std::vector<ViewFlow> register_views(const std::vector<const Texture*>& photos, const std::vector<RegHit>& hits,
                                     int reference) {
    const std::size_t NV = photos.size();
    std::vector<ViewFlow> flows(NV);
    if (NV < 2) return flows;
    assert(hits.size() % NV == 0);
    const std::size_t npts = hits.size() / NV;
    std::size_t r = 0;
    if (reference >= 0 && static_cast<std::size_t>(reference) < NV) {
        r = static_cast<std::size_t>(reference);
    } else {
        std::uint64_t best = 0;
        for (std::size_t v = 0; v < NV; ++v) {
            std::uint64_t n = 0;
            for (std::size_t p = 0; p < npts; ++p) n += hits[p * NV + v].w ? 1 : 0;
            if (n > best) best = n, r = v;
        }
    }
    for (std::size_t v = 0; v < NV; ++v) {
        if (v == r) continue;
        std::vector<std::uint32_t> pts;
        for (std::size_t p = 0; p < npts; ++p)
            if (hits[p * NV + v].w >= kMinWeight && hits[p * NV + r].w >= kMinWeight) pts.push_back(static_cast<std::uint32_t>(p));
        if (pts.size() < kMinPoints) continue;
        std::vector<double> ref_rgb(pts.size() * 3);
        for (std::size_t k = 0; k < pts.size(); ++k) {
            const RegHit& hr = hits[static_cast<std::size_t>(pts[k]) * NV + r];
            read(*photos[r], hr.px, hr.py, &ref_rgb[k * 3]);
        }
        flows[v] = register_one(*photos[v], ref_rgb, hits, pts, NV, v, r);
    }
    return flows;
}

}  // namespace bake
}  // namespace facetex
