// De-lighting (SPEC.md §6.17, bake_internal.hpp delight_samples): per view a smooth shading s_v(n), a
// polynomial in the surface normal n, estimated jointly from all views' samples, then every view's samples
// divided by it before gains and fusion.
//
// Model: the sample of texel t in view v is Y_tv ≈ a_t · s_v(n_t) (a_t: the texel's albedo times nothing
// view-dependent; the photo's exposure and the light's strength are in s_v). Two kinds of equations, linear in
// the shading coefficients c_v (s_v(n) = Σ_k c_vk m_k(n), m_k the monomials of §6.17):
//  * ratios: a texel seen by views v and w gives Y_tw · s_v(n_t) − Y_tv · s_w(n_t) = 0 (a_t cancels): these fix
//    how the views' shadings differ, whatever the albedo;
//  * a weak prior, every seen sample: s_v(n_t) ≈ Y_tv / Ȳ (the albedo taken as constant): it fixes the part
//    every view shares, which the ratios cannot see (a common factor f(n) of all s_v), and the scale.
// One weighted least-squares problem over a fixed sub-grid of texels, normal equations summed in texel order,
// Cholesky in index order; then each s_v is divided by its largest value over the normals it sees (the
// brightest-lit surface shows the albedo at the photo's exposure; unlit photos have s ≈ 1).
// All arithmetic binary64 with every operation in the written order (-ffp-contract=off, no FMA).
#include "bake_internal.hpp"

#include "facetex/detmath.hpp"
#include "facetex/parallel.hpp"

#include <algorithm>
#include <cmath>

namespace facetex {
namespace bake {

namespace {

constexpr int kMaxBasis = 25;
constexpr std::size_t kMaxViews = 8;

// The constants of SPEC.md §6.17.
constexpr int kDelightDegree = 2;           // stage 1's polynomial degree (9 functions)
constexpr double kDelightPrior = 0.001;     // λ: the albedo prior's weight against the ratios
constexpr double kDelightFloor = 0.2;       // shading floor of the division
constexpr double kDelightLitRatio = 0.5;    // lit when the model's ratio cost < this × the constant model's
constexpr double kDelightNoise = 0.03;      // unlit when the constant model's RMS relative ratio residual < this
constexpr int kDelightGrid = 128;           // the fit grid's step is T / kDelightGrid texels

// The basis of degree D: monomials x^a·y^b·z^c with c ∈ {0, 1} and a + b + c ≤ D ((D + 1)² of them: on the
// unit sphere z² = 1 − x² − y², so these span exactly the polynomials of degree ≤ D there, the span of the
// spherical harmonics of bands 0..D). Order: degree d = 0..D; within d, c = 0 before c = 1; within those
// a from d − c down to 0, b = d − c − a.
struct Basis {
    int D = 0, K = 0;
    int a[kMaxBasis], b[kMaxBasis], c[kMaxBasis];
    explicit Basis(int degree) : D(degree) {
        for (int d = 0; d <= D; ++d)
            for (int cz = 0; cz <= 1 && cz <= d; ++cz)
                for (int ax = d - cz; ax >= 0; --ax) {
                    a[K] = ax;
                    b[K] = d - cz - ax;
                    c[K] = cz;
                    ++K;
                }
    }
    // m_k(n) for k = 0..K−1: powers by repeated multiplication (x^0 = 1, x^(i+1) = x^i · x).
    void eval(const glm::dvec3& n, double* m) const {
        double px[5], py[5];
        px[0] = 1.0;
        py[0] = 1.0;
        for (int i = 1; i <= D; ++i) {
            px[i] = px[i - 1] * n.x;
            py[i] = py[i - 1] * n.y;
        }
        for (int k = 0; k < K; ++k) {
            const double xy = px[a[k]] * py[b[k]];
            m[k] = c[k] ? xy * n.z : xy;
        }
    }
};

// Σ_k c_k m_k in k order.
double dot_basis(const double* c, const double* m, int K) {
    double s = 0.0;
    for (int k = 0; k < K; ++k) s = s + (c[k] * m[k]);
    return s;
}

// §6.4's texel point, normal only: the interpolated vertex normal of triangle t at the centre of texel (x, y)
// of the UV copy ut, normalised. False when the triangle's UV area or the normal is 0.
bool texel_normal(const Mesh& mesh, const std::vector<glm::dvec3>& normals, const Triangle& t, const UvCopy& ut,
                  int x, int y, double inv_T, glm::dvec3& out) {
    double b0 = 0.0, b1 = 0.0, b2 = 0.0;
    if (!texel_barycentrics(mesh, t, ut, x, y, inv_T, b0, b1, b2)) return false;
    const glm::dvec3 N = ((normals[t.p[0]] * b0) + (normals[t.p[1]] * b1)) + (normals[t.p[2]] * b2);
    const double nl = std::sqrt(((N.x * N.x) + (N.y * N.y)) + (N.z * N.z));
    if (nl == 0.0) return false;
    out = glm::dvec3(N.x / nl, N.y / nl, N.z / nl);
    return true;
}

// A sample used by the fit: not saturated (every channel ≤ 250), not dark (R + G + B ≥ 30), weight ≥ 1/16.
bool fit_usable(const Sample& s) {
    return s.w >= kWeightOne / 16 && s.rgb[0] <= 250 && s.rgb[1] <= 250 && s.rgb[2] <= 250 &&
           static_cast<int>(s.rgb[0]) + s.rgb[1] + s.rgb[2] >= 30;
}

// One texel of the fit grid: its basis values and, per view, luminance Y = R + G + B and weight w / 65535
// (0 = not usable).
struct FitTexel {
    double m[kMaxBasis];
    double Y[kMaxViews], w[kMaxViews];
    double pw = 1.0;  // the prior's weight factor
    double M[kMaxViews][kMaxViews];  // the texel's coefficient matrix (step 2)
    double t[kMaxViews];             // λ p w_v (Y_v/Ȳ)
    glm::dvec3 n{0.0};
};

// Solves A·x = b in place (A symmetric positive definite, n × n row-major): Cholesky A = L·Lᵀ column by
// column (sums in index order), then the two triangular solves. False when a pivot is not positive.
bool cholesky_solve(std::vector<double>& A, std::vector<double>& b, std::size_t n) {
    for (std::size_t j = 0; j < n; ++j) {
        double d = A[j * n + j];
        for (std::size_t k = 0; k < j; ++k) d = d - (A[j * n + k] * A[j * n + k]);
        if (!(d > 0.0)) return false;
        const double l = std::sqrt(d);
        A[j * n + j] = l;
        for (std::size_t i = j + 1; i < n; ++i) {
            double s = A[i * n + j];
            for (std::size_t k = 0; k < j; ++k) s = s - (A[i * n + k] * A[j * n + k]);
            A[i * n + j] = s / l;
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        double s = b[i];
        for (std::size_t k = 0; k < i; ++k) s = s - (A[i * n + k] * b[k]);
        b[i] = s / A[i * n + i];
    }
    for (std::size_t i = n; i-- > 0;) {
        double s = b[i];
        for (std::size_t k = i + 1; k < n; ++k) s = s - (A[k * n + i] * b[k]);
        b[i] = s / A[i * n + i];
    }
    return true;
}

// ⌊255·s + 0.5⌋ clamped to 0..255 (truncation is the floor of the non-negative values kept).
std::uint8_t unit_to_byte(double s) {
    const double q = (s * 255.0) + 0.5;
    if (!(q >= 0.0)) return 0;
    if (q >= 255.0) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(q));
}

}  // namespace

DelightOutput delight_samples(const Mesh& mesh, const UvAtlas& atlas, int T, std::size_t NV,
                              std::vector<Sample>& samples, int reference_view, int threads) {
    DelightOutput out;
    DelightReport& rep = out.report;
    const Basis basis(kDelightDegree);
    const int K = basis.K;
    rep.degree = basis.D;
    rep.basis = "ambient + directional Lambert per view: s(n) = A + B max(n.l, 0), coefficients [A, B, lx, ly, lz] "
                "(world normals; start: polynomial of degree 2)";
    if (NV < 2 || NV > kMaxViews) {
        rep.skipped = "needs 2.." + std::to_string(kMaxViews) + " views";
        return out;
    }
    const std::vector<glm::dvec3> normals = vertex_normals(mesh);
    const double inv_T = 1.0 / static_cast<double>(T);
    auto normal_at = [&](int x, int y, glm::dvec3& n) {
        const std::size_t ti = static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
        const std::uint32_t tri = atlas.texel_tri[ti];
        if (tri == kNoIndex) return false;
        return texel_normal(mesh, normals, mesh.triangles[tri], atlas.copies[atlas.texel_copy[ti]], x, y, inv_T, n);
    };

    // 1. The fit grid: texels (x, y) with x ≡ y ≡ G/2 (mod G), G = max(1, T / 256), rows top to bottom,
    //    columns left to right; kept when some view's sample is usable.
    const int G = std::max(1, T / kDelightGrid);
    std::vector<FitTexel> fit;
    fit.reserve(static_cast<std::size_t>(T / G + 1) * static_cast<std::size_t>(T / G + 1));
    double sumY = 0.0, sumW = 0.0;  // Ȳ = Σ w·Y / Σ w over the kept samples, in grid order
    for (int y = G / 2; y < T; y += G)
        for (int x = G / 2; x < T; x += G) {
            glm::dvec3 n;
            if (!normal_at(x, y, n)) continue;
            const Sample* s = &samples[(static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x)) * NV];
            FitTexel f;
            bool any = false;
            for (std::size_t v = 0; v < NV; ++v) {
                f.Y[v] = 0.0;
                f.w[v] = 0.0;
                if (!fit_usable(s[v])) continue;
                f.Y[v] = static_cast<double>(static_cast<int>(s[v].rgb[0]) + s[v].rgb[1] + s[v].rgb[2]);
                f.w[v] = static_cast<double>(s[v].w) / static_cast<double>(kWeightOne);
                sumY = sumY + (f.w[v] * f.Y[v]);
                sumW = sumW + f.w[v];
                any = true;
            }
            if (!any) continue;
            basis.eval(n, f.m);
            f.n = n;
            fit.push_back(f);
        }
    rep.fit_texels = fit.size();
    if (fit.size() < static_cast<std::size_t>(4 * K) || !(sumW > 0.0)) {
        rep.skipped = "too few usable samples";
        return out;
    }
    const double Ybar = sumY / sumW;
    for (FitTexel& f : fit) {
        for (std::size_t v = 0; v < NV; ++v)
            for (std::size_t w = 0; w < NV; ++w) f.M[v][w] = 0.0;
        for (std::size_t v = 0; v < NV; ++v)
            for (std::size_t w = v + 1; w < NV; ++w) {
                if (f.w[v] == 0.0 || f.w[w] == 0.0) continue;
                const double om = std::min(f.w[v], f.w[w]);
                const double rho = 2.0 / (f.Y[v] + f.Y[w]);
                const double q = om * (rho * rho);
                f.M[v][v] = f.M[v][v] + (q * (f.Y[w] * f.Y[w]));
                f.M[w][w] = f.M[w][w] + (q * (f.Y[v] * f.Y[v]));
                f.M[v][w] = f.M[v][w] - (q * (f.Y[v] * f.Y[w]));
                f.M[w][v] = f.M[v][w];
            }
        for (std::size_t v = 0; v < NV; ++v) {
            f.t[v] = 0.0;
            if (f.w[v] == 0.0) continue;
            const double lw = (kDelightPrior * f.pw) * f.w[v];
            f.M[v][v] = f.M[v][v] + lw;
            f.t[v] = lw * (f.Y[v] / Ybar);
        }
    }

    // 2. The linear least squares for a basis φ_vk(n) per view (k < K):
    //      Σ_t Σ_{v<w} ω (ρ·(Y_w·s_v − Y_v·s_w))²  +  λ Σ_t Σ_v p_t w_v (s_v − Y_v/Ȳ)²,   s_v = Σ_k c_vk φ_vk
    //    with ω = min(w_v, w_w), ρ = 2 / (Y_v + Y_w), λ = kDelightPrior, p_t the texel's prior weight. Unknown
    //    index v·K + k. Per texel the NV × NV coefficient matrix M (M_vv += ω ρ² Y_w², M_ww += ω ρ² Y_v²,
    //    M_vw = M_wv −= ω ρ² Y_v Y_w over the pairs v < w in order, then M_vv += λ p w_v) times φ_v·φ_wᵀ is
    //    added to A; b_v += λ p w_v (Y_v/Ȳ) φ_v. Texels in grid order. Returns the cost at the solution
    //    (−bᵀx, see below), or kSingular when the equations are singular.
    constexpr double kSingular = 1e300;  // solve_linear's answer for singular equations
    auto solve_linear = [&](int nb, const auto& phi,
                            std::vector<double>& x, double* ratio_cost) -> double {
        const std::size_t n = NV * static_cast<std::size_t>(nb);
        std::vector<double> A(n * n, 0.0);
        x.assign(n, 0.0);
        double ph[kMaxViews][kMaxBasis];
        for (const FitTexel& f : fit) {
            const auto& M = f.M;
            for (std::size_t v = 0; v < NV; ++v) {
                if (f.w[v] == 0.0) continue;
                phi(v, f, ph[v]);
                for (int k = 0; k < nb; ++k) x[v * nb + k] = x[v * nb + k] + (f.t[v] * ph[v][k]);
            }
            for (std::size_t v = 0; v < NV; ++v)
                for (std::size_t w = 0; w < NV; ++w) {
                    const double c = M[v][w];
                    if (c == 0.0) continue;
                    for (int k = 0; k < nb; ++k) {
                        const double ck = c * ph[v][k];
                        double* row = &A[(v * nb + k) * n + w * nb];
                        for (int l = 0; l < nb; ++l) row[l] = row[l] + (ck * ph[w][l]);
                    }
                }
        }
        // A small ridge keeps directions no normal reaches solvable: 1e-9 times the mean diagonal (summed in
        // index order) on every diagonal entry.
        double tr = 0.0;
        for (std::size_t i = 0; i < n; ++i) tr = tr + A[i * n + i];
        const double ridge = (tr / static_cast<double>(n)) * 1e-9;
        for (std::size_t i = 0; i < n; ++i) A[i * n + i] = A[i * n + i] + ridge;
        const std::vector<double> b = x;
        if (!cholesky_solve(A, x, n)) return kSingular;
        // At the minimum the cost is c0 − bᵀx (c0 = Σ λ p w (Y/Ȳ)², the same for every basis), summed in index
        // order; the descent compares −bᵀx.
        double btx = 0.0;
        for (std::size_t i = 0; i < n; ++i) btx = btx + (b[i] * x[i]);
        if (!ratio_cost) return -btx;
        double rcost = 0.0, ss = 0.0, sw = 0.0, pw = 0.0;
        for (const FitTexel& f : fit) {
            double sv[kMaxViews];
            for (std::size_t v = 0; v < NV; ++v) {
                sv[v] = 0.0;
                if (f.w[v] == 0.0) continue;
                phi(v, f, ph[v]);
                sv[v] = dot_basis(&x[v * nb], ph[v], nb);
            }
            for (std::size_t v = 0; v < NV; ++v) {
                if (f.w[v] == 0.0) continue;
                for (std::size_t w = v + 1; w < NV; ++w) {
                    if (f.w[w] == 0.0) continue;
                    const double rho = 2.0 / (f.Y[v] + f.Y[w]);
                    const double r = rho * ((f.Y[w] * sv[v]) - (f.Y[v] * sv[w]));
                    rcost = rcost + (std::min(f.w[v], f.w[w]) * (r * r));
                    pw = pw + std::min(f.w[v], f.w[w]);
                }
                ss = ss + (f.w[v] * (sv[v] * sv[v]));
                sw = sw + f.w[v];
            }
        }
        // The ratio terms are homogeneous in the shadings: relative to their mean square (Σ w s² / Σ w) they
        // compare between models; divided by the pairs' weight Σ min(w_v, w_w) (the same for every model) the
        // cost is the mean square relative residual of the views' ratios.
        if (ratio_cost) *ratio_cost = (ss > 0.0 && pw > 0.0) ? rcost / ((ss / sw) * pw) : 0.0;
        return -btx;
    };

    // 3. Model. Stage 1, a polynomial of degree D in the normal (the basis above): its linear terms give each
    //    view's start light direction. Stage 2 (kDelightModel directional): s_v(n) = A_v + B_v·max(n·l_v, 0),
    //    l_v = (cos φ sin θ, sin φ, cos φ cos θ); for given angles A, B are the linear solve's (basis
    //    {1, max(n·l_v, 0)}), and the angles are searched by coordinate descent on its cost.
    std::vector<double> poly;
    if (solve_linear(K, [&](std::size_t, const FitTexel& f, double* o) { for (int k = 0; k < K; ++k) o[k] = f.m[k]; }, poly, nullptr) == kSingular) {
        rep.skipped = "singular normal equations";
        return out;
    }
    // Unlit photos: the views' ratios are as well explained by constant shadings (the exposures) as by any
    // smooth shading; what a light shared by all views would explain is the albedo's to keep. Tested first
    // with the polynomial (cheap), then with the lights found.
    std::vector<double> cst;
    double const_ratio = 0.0, poly_ratio = 0.0;
    solve_linear(1, [](std::size_t, const FitTexel&, double* o) { o[0] = 1.0; }, cst, &const_ratio);
    {
        std::vector<double> tmp;
        solve_linear(K, [&](std::size_t, const FitTexel& f, double* o) { for (int k = 0; k < K; ++k) o[k] = f.m[k]; }, tmp, &poly_ratio);
    }
    rep.ratio_cost_constant = const_ratio;
    rep.ratio_cost_lit = poly_ratio;
    // Photos that agree within resampling noise (RMS relative residual of the ratios under constant shadings
    // below kDelightNoise) carry no light to remove: a relative test alone would fit noise there (ideal photos
    // rendered unlit gave a "light" that wrecked the bake).
    if (!(const_ratio >= kDelightNoise * kDelightNoise)) {
        rep.skipped = "no light: the views agree within noise";
        return out;
    }
    if (!(poly_ratio < kDelightLitRatio * const_ratio)) {
        rep.skipped = "no light: the views' ratios are explained as well without one";
        return out;
    }
    std::vector<double> ang(2 * NV, 0.0), lin;
    std::vector<glm::dvec3> L(NV);
    auto set_lights = [&]() {
        for (std::size_t v = 0; v < NV; ++v) {
            const double th = ang[2 * v], ph = ang[2 * v + 1];
            L[v] = glm::dvec3(det_cos_deg(ph) * det_sin_deg(th), det_sin_deg(ph), det_cos_deg(ph) * det_cos_deg(th));
        }
    };
    auto dir_phi = [&](std::size_t v, const FitTexel& f, double* o) {
        o[0] = 1.0;
        o[1] = std::max(0.0, ((f.n.x * L[v].x) + (f.n.y * L[v].y)) + (f.n.z * L[v].z));
    };
    {
        for (std::size_t v = 0; v < NV; ++v) {
            // Linear terms x, y, z are basis entries 1, 2, 3.
            const double gx = poly[v * K + 1], gy = poly[v * K + 2], gz = poly[v * K + 3];
            ang[2 * v] = det_atan2(gx, gz);
            ang[2 * v + 1] = det_atan2(gy, std::sqrt((gx * gx) + (gz * gz)));
            ang[2 * v] = ang[2 * v] * (180.0 / 3.14159265358979323846);
            ang[2 * v + 1] = ang[2 * v + 1] * (180.0 / 3.14159265358979323846);
        }
        set_lights();
        double best_ratio = 0.0, best = solve_linear(2, dir_phi, lin, &best_ratio);
        int evals = 1;
        for (double step = 4.0; step >= 0.125 && evals < 400; step = step * 0.5) {
            bool improved = true;
            while (improved && evals < 400) {
                improved = false;
                for (std::size_t p = 0; p < 2 * NV; ++p)
                    for (int sgn = 0; sgn < 2; ++sgn) {
                        const double keep = ang[p];
                        ang[p] = keep + (sgn == 0 ? step : -step);
                        set_lights();
                        std::vector<double> x;
                        double cr = 0.0;
                        const double c = solve_linear(2, dir_phi, x, &cr);
                        ++evals;
                        if (c < best) {
                            best = c;
                            best_ratio = cr;
                            lin = x;
                            improved = true;
                            break;
                        }
                        ang[p] = keep;
                        set_lights();
                    }
            }
        }
        set_lights();
        rep.ratio_cost_lit = best_ratio;
            if (!(best_ratio < kDelightLitRatio * const_ratio)) {
            rep.skipped = "no light: the views' ratios are explained as well without one";
            return out;
        }
    }
    auto shade_raw = [&](std::size_t v, const glm::dvec3& nn) {
        const double d = std::max(0.0, ((nn.x * L[v].x) + (nn.y * L[v].y)) + (nn.z * L[v].z));
        return lin[2 * v] + (lin[2 * v + 1] * d);
    };

    // 4. Scale: s_v divided by its largest value over the fit texels whose sample in v is usable.
    std::vector<double> scale(NV, 1.0);
    for (std::size_t v = 0; v < NV; ++v) {
        double mx = 0.0;
        for (const FitTexel& f : fit)
            if (f.w[v] > 0.0) mx = std::max(mx, shade_raw(v, f.n));
        if (!(mx > 0.0)) {
            rep.skipped = "view " + std::to_string(v) + " has no positive shading";
            return out;
        }
        scale[v] = mx;
    }
    // The division keeps the reference view's exposure: view v's samples are divided by s_v·e_v with
    // e_v = scale_v / scale_ref (its exposure and light strength relative to the reference view's, as the
    // ratios measured them), so the de-lit samples of every view are at the reference's exposure and stay
    // inside 0..255 where its photo does; the gains (§6.6) then find ≈ 1.
    const std::size_t ref = reference_view >= 0 && static_cast<std::size_t>(reference_view) < NV ? static_cast<std::size_t>(reference_view) : NV / 2;
    std::vector<double> expo(NV, 1.0);
    for (std::size_t v = 0; v < NV; ++v) expo[v] = scale[v] / scale[ref];
    rep.exposure = expo;
    auto shade = [&](std::size_t v, const glm::dvec3& nn) { return shade_raw(v, nn) / scale[v]; };
    std::vector<std::vector<double>> coef(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        coef[v] = {lin[2 * v] / scale[v], lin[2 * v + 1] / scale[v], L[v].x, L[v].y, L[v].z};
    }

    // 4. Every texel: s = max(s_v(n), floor); RGB ← ⌊RGB / s + 0.5⌋ clamped to 255, weight ← ⌊w·min(s, 1) + 0.5⌋
    //    (at least 1). Rows in parallel; counts per row, summed in row order.
    out.view_shading.assign(NV, Image(T, T, 1, 255));
    out.shading = Image(T, T, 1, 255);
    struct RowStats {
        std::uint64_t samples = 0, clamped = 0, floored = 0;
        double lo[kMaxViews], hi[kMaxViews];
    };
    std::vector<RowStats> rows(static_cast<std::size_t>(T));
    parallel_for(T, threads, [&](std::int64_t row) {
        const int y = static_cast<int>(row);
        RowStats& rs = rows[static_cast<std::size_t>(y)];
        for (std::size_t v = 0; v < NV; ++v) {
            rs.lo[v] = 1e300;
            rs.hi[v] = -1e300;
        }
        for (int x = 0; x < T; ++x) {
            glm::dvec3 nn;
            const Sample* s0 = &samples[(static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x)) * NV];
            bool any = false;
            for (std::size_t v = 0; v < NV; ++v) any = any || s0[v].w != 0;
            if (!any || !normal_at(x, y, nn)) continue;
            const std::size_t ti = static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
            Sample* s = &samples[ti * NV];
            double sw = 0.0, sws = 0.0;
            for (std::size_t v = 0; v < NV; ++v) {
                const double sv = shade(v, nn);
                out.view_shading[v].data[ti] = unit_to_byte(sv);
                if (s[v].w == 0) continue;
                ++rs.samples;
                rs.lo[v] = std::min(rs.lo[v], sv);
                rs.hi[v] = std::max(rs.hi[v], sv);
                double se = sv;
                if (!(se >= kDelightFloor)) {
                    se = kDelightFloor;
                    ++rs.floored;
                }
                bool clamped = false;
                const double div = se * expo[v];
                for (int k = 0; k < 3; ++k) {
                    // c / div + 0.5 > 0: truncation is the floor; ⌊·⌋ > 255 exactly when the value is ≥ 256.
                    const double q = (static_cast<double>(s[v].rgb[k]) / div) + 0.5;
                    if (q >= 256.0) clamped = true;
                    s[v].rgb[k] = static_cast<std::uint8_t>(q >= 256.0 ? 255 : static_cast<int>(q));
                }
                if (clamped) ++rs.clamped;
                const int wn = static_cast<int>((static_cast<double>(s[v].w) * std::min(se, 1.0)) + 0.5);
                s[v].w = static_cast<std::uint16_t>(std::max(1, wn));
                const double wd = static_cast<double>(s[v].w);
                sw = sw + wd;
                sws = sws + (wd * se);
            }
            out.shading.data[ti] = sw > 0.0 ? unit_to_byte(sws / sw) : 255;
        }
    });
    rep.shading_min.assign(NV, 0.0);
    rep.shading_max.assign(NV, 0.0);
    std::vector<double> lo(NV, 1e300), hi(NV, -1e300);
    for (const RowStats& rs : rows) {
        rep.samples += rs.samples;
        rep.clamped += rs.clamped;
        rep.floored += rs.floored;
        for (std::size_t v = 0; v < NV; ++v) {
            lo[v] = std::min(lo[v], rs.lo[v]);
            hi[v] = std::max(hi[v], rs.hi[v]);
        }
    }
    for (std::size_t v = 0; v < NV; ++v) {
        rep.shading_min[v] = lo[v] <= hi[v] ? lo[v] : 0.0;
        rep.shading_max[v] = lo[v] <= hi[v] ? hi[v] : 0.0;
    }
    rep.clamped_fraction = rep.samples ? static_cast<double>(rep.clamped) / static_cast<double>(rep.samples) : 0.0;
    rep.coefficients = std::move(coef);
    rep.applied = true;
    return out;
}

}  // namespace bake
}  // namespace facetex
