// De-lighting (SPEC.md §6.17, bake_internal.hpp delight_samples): per view a shading s_v(n) — an ambient term and
// one directional light — estimated jointly from all views' samples, then every view's samples divided by it
// before gains and fusion.
//
// Model: the sample of texel t in view v is Y_tv ≈ a_t · s_v(n_t) (a_t: the texel's albedo; the photo's exposure
// and the light's strength are in s_v). Two kinds of equations, linear in the shading coefficients:
//  * ratios: a texel seen by views v and w gives Y_tw · s_v(n_t) − Y_tv · s_w(n_t) = 0 (a_t cancels): these fix
//    how the views' shadings differ, whatever the albedo;
//  * a weak prior, every seen sample: s_v(n_t) ≈ Y_tv / Ȳ (the albedo taken as constant): it fixes the scale and
//    the little the ratios leave free. Robust: points whose albedo is far from the typical one (hair, brows,
//    lips) lose their prior weight (iteratively reweighted), or they would tilt every light towards them.
// The fit points are 5×5-texel means on a fixed sub-grid (a point sample's ratio carries the resampling noise
// of the texture's detail, which the views do not share). Weighted least squares, normal equations summed in
// point order, Cholesky in index order; the light angles by coordinate descent; then each s_v is divided by its
// largest value over the normals it sees (the brightest-lit surface shows the albedo at the photo's exposure).
// All arithmetic binary64 with every operation in the written order (-ffp-contract=off, no FMA).
#include "bake_internal.hpp"

#include "facetex/detmath.hpp"
#include "facetex/parallel.hpp"

#include <algorithm>
#include <cassert>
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
constexpr int kDelightCell = 2;             // a fit point is the mean over (2·cell + 1)² texels around it
constexpr int kDelightRobustRounds = 3;     // reweighted prior rounds after the first light search
constexpr double kDelightRobustTau = 0.25;  // the prior weight 1 / (1 + (u/τ)²), u the albedo's relative distance
constexpr double kDelightMinAmbient = 0.05;  // plausible: every view's ambient ≥ this × its brightest shading
constexpr double kDelightMaxDark = 0.05;     // plausible: at most this share of the fit's samples below the floor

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

// One point of the fit grid: its texel's normal and basis values and, per view, luminance Y (the mean R + G + B
// over the point's cell) and weight w / 65535 (0 = not usable).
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

// The normal of texel (x, y) (texel_normal through the atlas); false where no triangle covers it.
struct TexelNormals {
    const Mesh& mesh;
    const UvAtlas& atlas;
    int T;
    std::vector<glm::dvec3> normals;
    double inv_T;
    TexelNormals(const Mesh& m, const UvAtlas& a, int size)
        : mesh(m), atlas(a), T(size), normals(vertex_normals(m)), inv_T(1.0 / static_cast<double>(size)) {}
    bool at(int x, int y, glm::dvec3& n) const {
        const std::size_t ti = static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
        const std::uint32_t tri = atlas.texel_tri[ti];
        if (tri == kNoIndex) return false;
        return texel_normal(mesh, normals, mesh.triangles[tri], atlas.copies[atlas.texel_copy[ti]], x, y, inv_T, n);
    }
};

std::size_t texel_index(int x, int y, int T) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
}

// The fit points: texels (x, y) with x ≡ y ≡ ⌊G/2⌋ (mod G), G = max(1, ⌊T / kDelightGrid⌋), rows top to bottom,
// columns left to right, kept when they have a normal and some usable sample. The views usable at the point
// are its views; Y_v is the mean of R + G + B over the texels of the point's cell (|dx|, |dy| ≤ kDelightCell,
// inside the atlas) at which every one of its views is usable (the point itself is one; summed in row-major
// order, then divided by the count); w_v the point's own sample weight. Ȳ = Σ w·Y / Σ w over the points' views
// in point order. False when too few points are kept.
bool build_fit_points(const TexelNormals& tn, std::size_t NV, const std::vector<Sample>& samples, int min_points,
                      std::vector<FitTexel>& fit, double& Ybar) {
    const int T = tn.T;
    const int G = std::max(1, T / kDelightGrid);
    fit.clear();
    fit.reserve(static_cast<std::size_t>(T / G + 1) * static_cast<std::size_t>(T / G + 1));
    double sumY = 0.0, sumW = 0.0;
    for (int y = G / 2; y < T; y += G)
        for (int x = G / 2; x < T; x += G) {
            glm::dvec3 n;
            if (!tn.at(x, y, n)) continue;
            const Sample* s = &samples[texel_index(x, y, T) * NV];
            bool use[kMaxViews], any = false;
            for (std::size_t v = 0; v < NV; ++v) {
                use[v] = fit_usable(s[v]);
                any = any || use[v];
            }
            if (!any) continue;
            double acc[kMaxViews] = {};
            int count = 0;
            for (int yy = std::max(0, y - kDelightCell); yy <= std::min(T - 1, y + kDelightCell); ++yy)
                for (int xx = std::max(0, x - kDelightCell); xx <= std::min(T - 1, x + kDelightCell); ++xx) {
                    const Sample* q = &samples[texel_index(xx, yy, T) * NV];
                    bool all = true;
                    for (std::size_t v = 0; v < NV; ++v) all = all && (!use[v] || fit_usable(q[v]));
                    if (!all) continue;
                    for (std::size_t v = 0; v < NV; ++v)
                        if (use[v]) acc[v] = acc[v] + static_cast<double>(static_cast<int>(q[v].rgb[0]) + q[v].rgb[1] + q[v].rgb[2]);
                    ++count;
                }
            FitTexel f;
            for (std::size_t v = 0; v < NV; ++v) {
                f.Y[v] = use[v] ? acc[v] / static_cast<double>(count) : 0.0;
                f.w[v] = use[v] ? static_cast<double>(s[v].w) / static_cast<double>(kWeightOne) : 0.0;
                if (!use[v]) continue;
                sumY = sumY + (f.w[v] * f.Y[v]);
                sumW = sumW + f.w[v];
            }
            f.n = n;
            fit.push_back(f);
        }
    if (fit.size() < static_cast<std::size_t>(min_points) || !(sumW > 0.0)) return false;
    Ybar = sumY / sumW;
    return true;
}

// Per point the coefficient matrix M and the prior's right-hand side t (with the point's prior weight pw):
// over the pairs v < w in order q = ω·ρ², M_vv += q·Y_w², M_ww += q·Y_v², M_vw = M_wv −= q·Y_v·Y_w; then per view
// M_vv += λ·pw·w_v, t_v = λ·pw·w_v·(Y_v/Ȳ).
void build_equations(std::vector<FitTexel>& fit, std::size_t NV, double Ybar) {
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
}

constexpr double kSingular = 1e300;  // solve_linear's answer for singular equations

// The last steps of solve_linear on its normal equations A·x = b (A n × n row-major, overwritten): a small
// ridge keeps directions no normal reaches solvable — 1e-9 times the mean diagonal (summed in index order) on
// every diagonal entry —, Cholesky, and the cost at the minimum c0 − bᵀx (c0 = Σ λ p w (Y/Ȳ)², the same for
// every basis; bᵀx summed in index order), returned as −bᵀx; kSingular when a pivot is not positive.
double solve_normal_equations(std::vector<double>& A, const std::vector<double>& b, std::size_t n,
                              std::vector<double>& x) {
    double tr = 0.0;
    for (std::size_t i = 0; i < n; ++i) tr = tr + A[i * n + i];
    const double ridge = (tr / static_cast<double>(n)) * 1e-9;
    for (std::size_t i = 0; i < n; ++i) A[i * n + i] = A[i * n + i] + ridge;
    x = b;
    if (!cholesky_solve(A, x, n)) return kSingular;
    double btx = 0.0;
    for (std::size_t i = 0; i < n; ++i) btx = btx + (b[i] * x[i]);
    return -btx;
}

// The linear least squares for a basis φ_vk(n) per view (k < nb):
//   Σ_t Σ_{v<w} ω (ρ·(Y_w·s_v − Y_v·s_w))²  +  λ Σ_t Σ_v p_t w_v (s_v − Y_v/Ȳ)²,   s_v = Σ_k c_vk φ_vk
// Unknown index v·nb + k; per point M_vw·φ_v·φ_wᵀ added to A, b_v += t_v·φ_v, points in order. Returns the cost
// at the solution up to a constant shared by all bases (−bᵀx), or kSingular; with ratio_cost, also the mean
// square relative residual of the views' ratios there. phi(v, f, out) writes φ_v at point f.
template <class Phi>
double solve_linear(const std::vector<FitTexel>& fit, std::size_t NV, int nb, const Phi& phi, std::vector<double>& x,
                    double* ratio_cost) {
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
    const std::vector<double> b = x;
    const double cost = solve_normal_equations(A, b, n, x);
    if (cost == kSingular || !ratio_cost) return cost;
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
    // The ratio terms are homogeneous in the shadings: relative to their mean square (Σ w s² / Σ w) and divided
    // by the pairs' weight Σ min(w_v, w_w) they compare between models.
    *ratio_cost = (ss > 0.0 && pw > 0.0) ? rcost / ((ss / sw) * pw) : 0.0;
    return cost;
}

// One directional light per view, l_v = (cos φ sin θ, sin φ, cos φ cos θ) from the angles (degrees, detmath).
struct Lights {
    std::vector<double> ang;  // θ_0, φ_0, θ_1, …
    std::vector<glm::dvec3> L;
    explicit Lights(std::size_t NV) : ang(2 * NV, 0.0), L(NV) {}
    void update() {
        for (std::size_t v = 0; v < L.size(); ++v) {
            const double th = ang[2 * v], ph = ang[2 * v + 1];
            L[v] = glm::dvec3(det_cos_deg(ph) * det_sin_deg(th), det_sin_deg(ph), det_cos_deg(ph) * det_cos_deg(th));
        }
    }
    double lambert(std::size_t v, const glm::dvec3& n) const {
        return std::max(0.0, ((n.x * L[v].x) + (n.y * L[v].y)) + (n.z * L[v].z));
    }
    // Stage 2's basis {1, max(n·l_v, 0)}.
    void phi(std::size_t v, const FitTexel& f, double* o) const {
        o[0] = 1.0;
        o[1] = lambert(v, f.n);
    }
};

// Stage 1's start: each view's light from the linear terms (x, y, z: basis entries 1, 2, 3) of its degree-2
// polynomial shading, θ = atan2(g_x, g_z), φ = atan2(g_y, √(g_x² + g_z²)) in degrees.
void start_lights(const std::vector<double>& poly, int K, Lights& lights) {
    for (std::size_t v = 0; v < lights.L.size(); ++v) {
        const double gx = poly[v * K + 1], gy = poly[v * K + 2], gz = poly[v * K + 3];
        lights.ang[2 * v] = det_atan2(gx, gz) * (180.0 / 3.14159265358979323846);
        lights.ang[2 * v + 1] = det_atan2(gy, std::sqrt((gx * gx) + (gz * gz))) * (180.0 / 3.14159265358979323846);
    }
    lights.update();
}

// Stage 2's normal equations (solve_linear with the basis {1, max(n·l_v, 0)}, nb = 2), kept between the
// descent's trials. Entry (v·2 + k, w·2 + l) of A is Σ_points M_vw·φ_vk·φ_wl and rhs entry v·2 + k is
// Σ t_v·φ_vk — sums over the points in order, each involving only the lights of views v and w. A trial
// changes one view u's light, so only the entries of u's blocks are summed again (from zero, points in order,
// the same terms as solve_linear): every entry has the bits solve_linear would give it. The points' data the
// sums read (normal, usable views, M, t) is copied once into compact arrays: a FitTexel is ~1 KB, and the
// descent's ~10³ solves each walked all of them.
struct LightSystem {
    std::size_t NV = 0, n = 0, P = 0;
    std::vector<glm::dvec3> normal;       // per point
    std::vector<double> M, t, w;          // per point: M_vw (NV²), t_v (NV), w_v (NV)
    std::vector<std::vector<double>> ph;  // per view: φ_v0, φ_v1 at each point (set where w_v ≠ 0)
    std::vector<std::vector<std::size_t>> usable;  // per view: the points where w_v ≠ 0, ascending
    std::vector<double> A, rhs;

    LightSystem(const std::vector<FitTexel>& fit, std::size_t views) : NV(views), n(2 * views), P(fit.size()) {
        normal.resize(P);
        M.resize(P * NV * NV);
        t.resize(P * NV);
        w.resize(P * NV);
        for (std::size_t i = 0; i < P; ++i) {
            normal[i] = fit[i].n;
            for (std::size_t v = 0; v < NV; ++v) {
                t[i * NV + v] = fit[i].t[v];
                w[i * NV + v] = fit[i].w[v];
                for (std::size_t u = 0; u < NV; ++u) M[(i * NV + v) * NV + u] = fit[i].M[v][u];
            }
        }
        usable.resize(NV);
        for (std::size_t i = 0; i < P; ++i)
            for (std::size_t v = 0; v < NV; ++v)
                if (w[i * NV + v] != 0.0) usable[v].push_back(i);
        A.assign(n * n, 0.0);
        rhs.assign(n, 0.0);
    }

    // φ_v at every point where v is usable (Lights::phi).
    std::vector<double> phi(const Lights& lights, std::size_t v) const {
        std::vector<double> out(2 * P, 0.0);
        for (const std::size_t i : usable[v]) {
            out[2 * i] = 1.0;
            out[2 * i + 1] = lights.lambert(v, normal[i]);
        }
        return out;
    }

    // Sums again, from zero, the entries of a and r that involve a view with touch[view] (φ_v from phs[v]).
    void accumulate(const bool* touch, const std::vector<const std::vector<double>*>& phs, std::vector<double>& a,
                    std::vector<double>& r) const {
        for (std::size_t v = 0; v < NV; ++v)
            for (std::size_t u = 0; u < NV; ++u) {
                if (!touch[v] && !touch[u]) continue;
                for (int k = 0; k < 2; ++k)
                    for (int l = 0; l < 2; ++l) a[(v * 2 + k) * n + u * 2 + l] = 0.0;
            }
        for (std::size_t v = 0; v < NV; ++v)
            if (touch[v]) r[2 * v] = r[2 * v + 1] = 0.0;
        // With one view u touched, only the points where u is usable add to its entries (elsewhere every
        // term is skipped): the same sums over fewer points.
        std::size_t one = NV, touched = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (touch[v]) {
                one = v;
                ++touched;
            }
        const std::size_t count = touched == 1 ? usable[one].size() : P;
        for (std::size_t j = 0; j < count; ++j) {
            const std::size_t i = touched == 1 ? usable[one][j] : j;
            for (std::size_t v = 0; v < NV; ++v) {
                if (w[i * NV + v] == 0.0 || !touch[v]) continue;
                const double* pv = &(*phs[v])[2 * i];
                const double tv = t[i * NV + v];
                for (int k = 0; k < 2; ++k) r[v * 2 + k] = r[v * 2 + k] + (tv * pv[k]);
            }
            const double* Mi = &M[i * NV * NV];
            for (std::size_t v = 0; v < NV; ++v)
                for (std::size_t u = 0; u < NV; ++u) {
                    if (!touch[v] && !touch[u]) continue;
                    const double c = Mi[v * NV + u];
                    if (c == 0.0) continue;  // M_vu ≠ 0 only where both views are usable: φ_v, φ_u are set
                    const double* pv = &(*phs[v])[2 * i];
                    const double* pu = &(*phs[u])[2 * i];
                    for (int k = 0; k < 2; ++k) {
                        const double ck = c * pv[k];
                        double* row = &a[(v * 2 + k) * n + u * 2];
                        for (int l = 0; l < 2; ++l) row[l] = row[l] + (ck * pu[l]);
                    }
                }
        }
    }
};

// Coordinate descent on the 2·NV angles from their current values: step `step0` degrees, halved after a sweep
// without improvement down to 0.125°; a sweep tries each angle in order at +step then −step and takes the first
// strictly lower cost of the two (then the next angle); sweeps repeat at a step while one improved; at most
// kMaxSolves linear solves. On return `lights` and `lin` (A_v, B_v) are the best found; the result is its
// ratio cost (computed once, for the best: the descent compares costs only). Every solve's equations are
// solve_linear's (LightSystem), bit for bit.
double search_lights(const std::vector<FitTexel>& fit, std::size_t NV, double step0, Lights& lights,
                     std::vector<double>& lin) {
    constexpr int kMaxSolves = 400;
    auto phi = [&](std::size_t v, const FitTexel& f, double* o) { lights.phi(v, f, o); };
    lights.update();
    LightSystem base(fit, NV);
    std::vector<const std::vector<double>*> phs(NV);
    bool touch[kMaxViews] = {};
    for (std::size_t v = 0; v < NV; ++v) base.ph.push_back(base.phi(lights, v));
    for (std::size_t v = 0; v < NV; ++v) {
        phs[v] = &base.ph[v];
        touch[v] = true;
    }
    base.accumulate(touch, phs, base.A, base.rhs);
    std::vector<double> A = base.A;
    double best = solve_normal_equations(A, base.rhs, base.n, lin);
    int evals = 1;
    std::vector<double> At, rt, x;
    for (double step = step0; step >= 0.125 && evals < kMaxSolves; step = step * 0.5) {
        bool improved = true;
        while (improved && evals < kMaxSolves) {
            improved = false;
            for (std::size_t p = 0; p < 2 * NV; ++p)
                for (int sgn = 0; sgn < 2; ++sgn) {
                    const double keep = lights.ang[p];
                    lights.ang[p] = keep + (sgn == 0 ? step : -step);
                    lights.update();
                    const std::size_t u = p / 2;
                    std::vector<double> ph_u = base.phi(lights, u);
                    for (std::size_t v = 0; v < NV; ++v) {
                        phs[v] = v == u ? &ph_u : &base.ph[v];
                        touch[v] = v == u;
                    }
                    At = base.A;
                    rt = base.rhs;
                    base.accumulate(touch, phs, At, rt);
                    A = At;
                    const double c = solve_normal_equations(A, rt, base.n, x);
                    ++evals;
                    if (c < best) {
                        best = c;
                        lin = x;
                        base.ph[u] = std::move(ph_u);
                        base.A = At;
                        base.rhs = rt;
                        improved = true;
                        break;
                    }
                    lights.ang[p] = keep;
                    lights.update();
                }
        }
    }
    lights.update();
    // The ratio cost of the best (the same solve again: the descent compares costs only).
    double best_ratio = 0.0;
    solve_linear(fit, NV, 2, phi, x, &best_ratio);
    return best_ratio;
}

// The robust prior's weights: per point its albedo estimate r = Σ_v w_v (Y_v/Ȳ) / Σ_v w_v s_v (views in order;
// 0 when the denominator is not positive), m the weighted median of r (weights Σ_v w_v; sorted by (r, weight)
// ascending, the first whose running weight reaches half the total), u = (r − m) / min(r, m) (the relative
// distance, symmetric in the ratio; r = 0 counts as far), pw = 1 / (1 + (u/τ)²). False (weights unchanged)
// when m is not positive.
bool robust_prior_weights(std::vector<FitTexel>& fit, std::size_t NV, double Ybar, const Lights& lights,
                          const std::vector<double>& lin) {
    std::vector<double> r(fit.size(), 0.0);
    std::vector<std::pair<double, double>> order;
    order.reserve(fit.size());
    for (std::size_t i = 0; i < fit.size(); ++i) {
        const FitTexel& f = fit[i];
        double num = 0.0, den = 0.0, wsum = 0.0;
        for (std::size_t v = 0; v < NV; ++v) {
            if (f.w[v] == 0.0) continue;
            const double sv = lin[2 * v] + (lin[2 * v + 1] * lights.lambert(v, f.n));
            num = num + (f.w[v] * (f.Y[v] / Ybar));
            den = den + (f.w[v] * sv);
            wsum = wsum + f.w[v];
        }
        r[i] = den > 0.0 ? num / den : 0.0;
        order.emplace_back(r[i], wsum);
    }
    std::sort(order.begin(), order.end());
    double total = 0.0;
    for (const auto& e : order) total = total + e.second;
    double acc = 0.0, m = 0.0;
    for (const auto& e : order) {
        acc = acc + e.second;
        if (acc >= 0.5 * total) {
            m = e.first;
            break;
        }
    }
    if (!(m > 0.0)) return false;
    for (std::size_t i = 0; i < fit.size(); ++i) {
        const double u = r[i] > 0.0 ? (r[i] - m) / std::min(r[i], m) : 1e6;
        const double z = u / kDelightRobustTau;
        fit[i].pw = 1.0 / (1.0 + (z * z));
    }
    return true;
}

// Step 5 of §6.17: every texel with a normal and a sample divided by its views' shadings (shade(v, n), already
// scaled to 1 at the brightest) and exposures; out's shading images and the report's counts and ranges filled.
template <class Shade>
void divide_by_shading(const TexelNormals& tn, std::size_t NV, const Shade& shade, const std::vector<double>& expo,
                       int threads, std::vector<Sample>& samples, DelightOutput& out) {
    const int T = tn.T;
    DelightReport& rep = out.report;
    // Every texel: s = max(s_v(n), floor); RGB ← ⌊RGB / (s·e_v) + 0.5⌋ clamped to 255, weight ←
    //    ⌊w·min(s, 1) + 0.5⌋ (at least 1). Rows in parallel; counts per row, summed in row order.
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
            const std::size_t ti = texel_index(x, y, T);
            Sample* s = &samples[ti * NV];
            bool any = false;
            for (std::size_t v = 0; v < NV; ++v) any = any || s[v].w != 0;
            if (!any || !tn.at(x, y, nn)) continue;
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
    const TexelNormals tn(mesh, atlas, T);

    // 1. The fit points and their equations.
    std::vector<FitTexel> fit;
    double Ybar = 0.0;
    const bool enough = build_fit_points(tn, NV, samples, 4 * K, fit, Ybar);
    rep.fit_texels = fit.size();
    if (!enough) {
        rep.skipped = "too few usable samples";
        return out;
    }
    for (FitTexel& f : fit) basis.eval(f.n, f.m);
    build_equations(fit, NV, Ybar);

    // 2. Stage 1 (the polynomial of degree 2) and the unlit test: the views' ratios under constant shadings (the
    //    exposures) and under the polynomial.
    auto poly_phi = [&](std::size_t, const FitTexel& f, double* o) { for (int k = 0; k < K; ++k) o[k] = f.m[k]; };
    auto const_phi = [](std::size_t, const FitTexel&, double* o) { o[0] = 1.0; };
    std::vector<double> poly, cst;
    double const_ratio = 0.0, poly_ratio = 0.0;
    if (solve_linear(fit, NV, K, poly_phi, poly, &poly_ratio) == kSingular) {
        rep.skipped = "singular normal equations";
        return out;
    }
    solve_linear(fit, NV, 1, const_phi, cst, &const_ratio);
    rep.ratio_cost_constant = const_ratio;
    rep.ratio_cost_lit = poly_ratio;
    // Photos that agree within resampling noise carry no light to remove: a relative test alone would fit noise
    // there (ideal photos rendered unlit gave a "light" that wrecked the bake).
    if (!(const_ratio >= kDelightNoise * kDelightNoise)) {
        rep.skipped = "no light: the views agree within noise";
        return out;
    }
    if (!(poly_ratio < kDelightLitRatio * const_ratio)) {
        rep.skipped = "no light: the views' ratios are explained as well without one";
        return out;
    }

    // 3. Stage 2: one light per view, searched from stage 1's directions; then kDelightRobustRounds rounds of the
    //    robust prior, each searching again from the lights found (step 1°).
    Lights lights(NV);
    std::vector<double> lin;
    start_lights(poly, K, lights);
    double lit_ratio = search_lights(fit, NV, 4.0, lights, lin);
    for (int round = 0; round < kDelightRobustRounds; ++round) {
        if (!robust_prior_weights(fit, NV, Ybar, lights, lin)) break;
        build_equations(fit, NV, Ybar);
        lit_ratio = search_lights(fit, NV, 1.0, lights, lin);
    }
    rep.ratio_cost_lit = lit_ratio;
    if (!(lit_ratio < kDelightLitRatio * const_ratio)) {
        rep.skipped = "no light: the views' ratios are explained as well without one";
        return out;
    }
    auto shade_raw = [&](std::size_t v, const glm::dvec3& nn) { return lin[2 * v] + (lin[2 * v + 1] * lights.lambert(v, nn)); };

    // 4. Scale: s_v divided by its largest value over the fit points whose sample in v is usable. The division
    //    keeps the reference view's exposure: view v's samples are divided by s_v·e_v with e_v = scale_v /
    //    scale_ref (its exposure and light strength relative to the reference view's, as the ratios measured
    //    them), so the de-lit samples of every view are at the reference's exposure; the gains (§6.6) find ≈ 1.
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
    const std::size_t ref = reference_view >= 0 && static_cast<std::size_t>(reference_view) < NV ? static_cast<std::size_t>(reference_view) : NV / 2;
    std::vector<double> expo(NV, 1.0);
    for (std::size_t v = 0; v < NV; ++v) expo[v] = scale[v] / scale[ref];
    rep.exposure = expo;
    auto shade = [&](std::size_t v, const glm::dvec3& nn) { return shade_raw(v, nn) / scale[v]; };
    std::vector<std::vector<double>> coef(NV);
    for (std::size_t v = 0; v < NV; ++v)
        coef[v] = {lin[2 * v] / scale[v], lin[2 * v + 1] / scale[v], lights.L[v].x, lights.L[v].y, lights.L[v].z};
    // Plausibility: a photo's shadowed side is never black (ambient, fill and interreflections), and a light
    // that leaves many of the fit points' samples under the floor explains the views' disagreement by something
    // other than light (views that do not see the same surface: wrong cameras, the thesis' split). Such a fit
    // would divide the photos by nonsense: skipped, the samples unchanged.
    std::size_t seen = 0, dark = 0;
    for (const FitTexel& f : fit)
        for (std::size_t v = 0; v < NV; ++v) {
            if (f.w[v] == 0.0) continue;
            ++seen;
            if (!(shade_raw(v, f.n) / scale[v] >= kDelightFloor)) ++dark;
        }
    for (std::size_t v = 0; v < NV; ++v)
        if (!(coef[v][0] >= kDelightMinAmbient) || !(coef[v][1] >= 0.0)) {
            rep.coefficients = coef;
            rep.skipped = "implausible light: view " + std::to_string(v) + "'s ambient is " +
                          std::to_string(coef[v][0]) + " of its brightest (at least " +
                          std::to_string(kDelightMinAmbient) + " expected) or its diffuse term negative";
            return out;
        }
    if (static_cast<double>(dark) > kDelightMaxDark * static_cast<double>(seen)) {
        rep.coefficients = coef;
        rep.skipped = "implausible light: " + std::to_string(dark) + " of the fit's " + std::to_string(seen) +
                      " samples shaded below the floor";
        return out;
    }

    // 5. The division (§6.17 step 6).
    divide_by_shading(tn, NV, shade, expo, threads, samples, out);
    rep.coefficients = std::move(coef);
    rep.applied = true;
    return out;
}

}  // namespace bake

Image shaded_atlas(const Image& texture, const Image& shading) {
    assert(shading.channels == 1 && shading.width == texture.width && shading.height == texture.height);
    Image out = texture;
    const int ch = out.channels;
    for (std::size_t i = 0; i < shading.data.size(); ++i)
        for (int k = 0; k < ch && k < 3; ++k) {
            std::uint8_t& c = out.data[i * static_cast<std::size_t>(ch) + static_cast<std::size_t>(k)];
            c = static_cast<std::uint8_t>((c * shading.data[i] + 127) / 255);
        }
    return out;
}

}  // namespace facetex
