// Gain compensation solve (include/facetex/blend.hpp, SPEC.md §4.3): normal equations of a least-squares fit
// over overlap means with a prior pulling gains to 1, solved by Cholesky in binary64 with a fixed loop order.
#include "facetex/blend.hpp"

#include <cmath>
#include <string>

namespace facetex {

namespace {

// Solves A g = b (A symmetric positive definite, n x n, row-major) by Cholesky A = L L^T. Fixed order of every
// sum: k ascending. Returns false when a pivot is not positive.
bool cholesky_solve(std::vector<double>& a, std::vector<double>& b, int n) {
    auto at = [&](int r, int c) -> double& { return a[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)]; };
    for (int j = 0; j < n; ++j) {
        double d = at(j, j);
        for (int k = 0; k < j; ++k) d -= at(j, k) * at(j, k);
        if (!(d > 0.0)) return false;
        const double ljj = std::sqrt(d);
        at(j, j) = ljj;
        for (int i = j + 1; i < n; ++i) {
            double s = at(i, j);
            for (int k = 0; k < j; ++k) s -= at(i, k) * at(j, k);
            at(i, j) = s / ljj;
        }
    }
    for (int i = 0; i < n; ++i) {  // L y = b
        double s = b[static_cast<std::size_t>(i)];
        for (int k = 0; k < i; ++k) s -= at(i, k) * b[static_cast<std::size_t>(k)];
        b[static_cast<std::size_t>(i)] = s / at(i, i);
    }
    for (int i = n - 1; i >= 0; --i) {  // L^T g = y
        double s = b[static_cast<std::size_t>(i)];
        for (int k = i + 1; k < n; ++k) s -= at(k, i) * b[static_cast<std::size_t>(k)];
        b[static_cast<std::size_t>(i)] = s / at(i, i);
    }
    return true;
}

// Intensity of a layer in an overlap for channel group `c` (c < 0: the whole layer).
double intensity(const std::array<double, 4>& mean, double norm_mean, int channels, int c, GainModel model) {
    if (model == GainModel::opencv) return norm_mean;
    if (c >= 0) return mean[static_cast<std::size_t>(c)];
    const int cc = channels < 3 ? 1 : 3;
    double s = 0;
    for (int k = 0; k < cc; ++k) s += mean[static_cast<std::size_t>(k)];
    return s / cc;
}

}  // namespace

Result<std::vector<std::array<double, 4>>> solve_gains(int layer_count, int channels,
                                                       const std::vector<OverlapStat>& stats,
                                                       const GainSolveOptions& options) {
    const int n = layer_count;
    if (n < 1) return Error("gain solve: no layers");
    if (channels < 1 || channels > 4) return Error("gain solve: channels " + std::to_string(channels) + " out of 1..4");
    if (!(options.sigma_n > 0.0) || !(options.sigma_g > 0.0) || !std::isfinite(options.sigma_n) ||
        !std::isfinite(options.sigma_g))
        return Error("gain solve: sigma_n and sigma_g must be finite and > 0");
    for (std::size_t s = 0; s < stats.size(); ++s) {
        const OverlapStat& st = stats[s];
        const std::string where = "gain solve: overlap statistic " + std::to_string(s) + " (" +
                                  std::to_string(st.i) + "," + std::to_string(st.j) + ")";
        if (st.i < 0 || st.j < 0 || st.i >= n || st.j >= n) return Error(where + ": layer index out of 0.." + std::to_string(n - 1));
        bool finite = std::isfinite(st.count) && std::isfinite(st.norm_mean_i) && std::isfinite(st.norm_mean_j);
        for (int c = 0; c < 4; ++c)
            finite = finite && std::isfinite(st.mean_i[static_cast<std::size_t>(c)]) &&
                     std::isfinite(st.mean_j[static_cast<std::size_t>(c)]);
        if (!finite) return Error(where + ": non-finite value");
        if (st.count < 0) return Error(where + ": negative count");
    }
    const int cc = std::min(channels, 3);
    const bool per_channel = options.per_channel && options.model == GainModel::facetex && cc > 1;
    std::vector<std::array<double, 4>> gains(static_cast<std::size_t>(n), std::array<double, 4>{{1.0, 1.0, 1.0, 1.0}});
    const int groups = per_channel ? cc : 1;
    for (int grp = 0; grp < groups; ++grp) {
        const int c = per_channel ? grp : -1;
        std::vector<double> a(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
        std::vector<double> b(static_cast<std::size_t>(n), 0.0);
        std::vector<bool> linked(static_cast<std::size_t>(n), false);
        auto A = [&](int r, int col) -> double& { return a[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)]; };
        for (const OverlapStat& st : stats) {
            if (st.count <= 0) continue;
            if (st.i == st.j) {
                if (options.model == GainModel::opencv) {  // beta * N_ii on both sides (GainCompensator)
                    A(st.i, st.i) += 100.0 * st.count;
                    b[static_cast<std::size_t>(st.i)] += 100.0 * st.count;
                }
                continue;
            }
            const double ii = intensity(st.mean_i, st.norm_mean_i, channels, c, options.model);
            const double ij = intensity(st.mean_j, st.norm_mean_j, channels, c, options.model);
            // Both orientations (i, j) and (j, i) of the pair, as the sum over ordered pairs in SPEC.md §4.3.
            for (int side = 0; side < 2; ++side) {
                const int p = side == 0 ? st.i : st.j, q = side == 0 ? st.j : st.i;
                const double ip = side == 0 ? ii : ij, iq = side == 0 ? ij : ii;
                double wd = 0, wp = 0;
                if (options.model == GainModel::opencv) {
                    wd = 2.0 * 0.01 * st.count;
                    wp = 100.0 * st.count;
                } else {
                    const double m = (ii + ij) / 2.0;
                    if (!(m > 0.0)) continue;  // both black: no information about the ratio
                    wd = st.count / ((options.sigma_n * m) * (options.sigma_n * m));
                    wp = st.count / (options.sigma_g * options.sigma_g);
                }
                A(p, p) += (wd * ip) * ip + wp;
                A(p, q) -= (wd * ip) * iq;
                b[static_cast<std::size_t>(p)] += wp;
                linked[static_cast<std::size_t>(p)] = true;
            }
        }
        // Layers without overlaps keep gain 1: their row and column become the identity.
        for (int i = 0; i < n; ++i) {
            if (linked[static_cast<std::size_t>(i)]) continue;
            for (int j = 0; j < n; ++j) A(i, j) = A(j, i) = 0.0;
            A(i, i) = 1.0;
            b[static_cast<std::size_t>(i)] = 1.0;
        }
        if (!cholesky_solve(a, b, n)) return Error("gain solve: the normal equations are singular");
        for (int i = 0; i < n; ++i) {
            const double gi = b[static_cast<std::size_t>(i)];
            if (!std::isfinite(gi)) return Error("gain solve: non-finite gain for layer " + std::to_string(i));
            for (int k = 0; k < cc; ++k)
                if (!per_channel || k == grp) gains[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = gi;
        }
    }
    return gains;
}

}  // namespace facetex
