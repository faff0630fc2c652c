// Dense linear algebra of the landmark fit (SPEC.md §3.3): the symmetric Jacobi eigen-decomposition
// (facetex/project.hpp), the Cholesky solve and the 3 x 3 determinant (camera_internal.hpp). Fixed order, no
// pivoting decisions that depend on anything but the values; binary64, -ffp-contract=off.
#include "facetex/project.hpp"

#include "camera_internal.hpp"

#include <cassert>
#include <cmath>
#include <vector>

namespace facetex {

void jacobi_eigen_symmetric(int n, const double* a_in, double* values, double* vectors) {
    assert(n >= 1 && n <= 16);
    double a[16][16];
    double v[16][16];
    double frob = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            a[i][j] = a_in[i * n + j];
            v[i][j] = (i == j) ? 1.0 : 0.0;
            frob = frob + (a[i][j] * a[i][j]);
        }
    // Cyclic sweeps over (p, q), p < q, row by row. Stop when the off-diagonal mass is below 1e-40 of the
    // Frobenius mass (i.e. off-diagonal entries ~1e-20 relative: converged to the last bit) or after 60 sweeps.
    for (int sweep = 0; sweep < 60; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < n; ++p)
            for (int q = p + 1; q < n; ++q) off = off + (a[p][q] * a[p][q]);
        if (!(off > 1e-40 * frob)) break;
        for (int p = 0; p < n; ++p) {
            for (int q = p + 1; q < n; ++q) {
                const double apq = a[p][q];
                if (apq == 0.0) continue;
                const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                double t;
                if (std::fabs(theta) > 1e150) {
                    t = 0.5 / theta;  // theta^2 would overflow; tan of the rotation angle -> 1 / (2 theta)
                } else {
                    t = 1.0 / (std::fabs(theta) + std::sqrt((theta * theta) + 1.0));
                    if (theta < 0.0) t = -t;
                }
                const double c = 1.0 / std::sqrt((t * t) + 1.0);
                const double s = t * c;
                for (int k = 0; k < n; ++k) {  // columns p, q of A P
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = (c * akp) - (s * akq);
                    a[k][q] = (s * akp) + (c * akq);
                }
                for (int k = 0; k < n; ++k) {  // rows p, q of P^T (A P)
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = (c * apk) - (s * aqk);
                    a[q][k] = (s * apk) + (c * aqk);
                }
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for (int k = 0; k < n; ++k) {  // V P
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = (c * vkp) - (s * vkq);
                    v[k][q] = (s * vkp) + (c * vkq);
                }
            }
        }
    }
    // Ascending order; insertion sort is stable (equal values keep index order).
    int order[16];
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = 1; i < n; ++i) {
        const int o = order[i];
        int j = i;
        while (j > 0 && a[order[j - 1]][order[j - 1]] > a[o][o]) {
            order[j] = order[j - 1];
            --j;
        }
        order[j] = o;
    }
    for (int k = 0; k < n; ++k) {
        values[k] = a[order[k]][order[k]];
        for (int i = 0; i < n; ++i) vectors[k * n + i] = v[i][order[k]];
    }
}

namespace camera_detail {

// Cholesky solve of the SPD system A x = b (n x n row-major, any n >= 1: the joint fit of several views has
// 6 per view + 3), no pivoting; false when a pivot is not positive.
bool cholesky_solve(int n, const double* A, const double* b, double* x) {
    const std::size_t N = static_cast<std::size_t>(n);
    std::vector<double> Ls(N * N, 0.0), y(N);
    auto L = [&](int r, int c) -> double& { return Ls[(static_cast<std::size_t>(r) * N) + static_cast<std::size_t>(c)]; };
    for (int j = 0; j < n; ++j) {
        double d = A[j * n + j];
        for (int k = 0; k < j; ++k) d = d - (L(j, k) * L(j, k));
        if (!(d > 0.0) || !std::isfinite(d)) return false;
        L(j, j) = std::sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double s = A[i * n + j];
            for (int k = 0; k < j; ++k) s = s - (L(i, k) * L(j, k));
            L(i, j) = s / L(j, j);
        }
    }
    for (int i = 0; i < n; ++i) {
        double s = b[i];
        for (int k = 0; k < i; ++k) s = s - (L(i, k) * y[static_cast<std::size_t>(k)]);
        y[static_cast<std::size_t>(i)] = s / L(i, i);
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = y[static_cast<std::size_t>(i)];
        for (int k = i + 1; k < n; ++k) s = s - (L(k, i) * x[k]);
        x[i] = s / L(i, i);
    }
    return true;
}

double det3(const double m[3][3]) {
    return ((m[0][0] * ((m[1][1] * m[2][2]) - (m[1][2] * m[2][1]))) -
            (m[0][1] * ((m[1][0] * m[2][2]) - (m[1][2] * m[2][0])))) +
           (m[0][2] * ((m[1][0] * m[2][1]) - (m[1][1] * m[2][0])));
}
}  // namespace camera_detail

}  // namespace facetex
