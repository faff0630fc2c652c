// The deformation basis of the template fit (facetex/fit.hpp make_deform_basis, SPEC.md §6.15 "Basis"):
// control nodes by farthest-point sampling, each vertex carried by its nearest nodes with embedded-deformation
// weights (1 − d/d_next)², and the node graph those shared influences define.
//
// Why a basis: a pin is on a few vertices of tens of thousands; solving for every vertex would need a large
// sparse solve. A few hundred nodes carry any smooth field the pins can determine, and the dense normal
// equations of 3 K + 7 unknowns solve in milliseconds.
#include "facetex/fit.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace facetex {

namespace {

// |a − b|², ((dx·dx) + (dy·dy)) + (dz·dz), binary64 from the binary32 positions.
double dist2(const glm::vec3& a, const glm::vec3& b) {
    const double dx = static_cast<double>(a.x) - static_cast<double>(b.x);
    const double dy = static_cast<double>(a.y) - static_cast<double>(b.y);
    const double dz = static_cast<double>(a.z) - static_cast<double>(b.z);
    return ((dx * dx) + (dy * dy)) + (dz * dz);
}

}  // namespace

DeformBasis make_deform_basis(const std::vector<glm::vec3>& positions, int nodes, const std::vector<Index>& pinned,
                              int pinned_nodes) {
    assert(!positions.empty() && nodes >= 1);
    std::vector<char> is_pinned(positions.size(), 0);
    for (Index v : pinned) is_pinned[v] = 1;
    if (pinned.empty()) pinned_nodes = 0;
    DeformBasis b;
    const std::size_t N = positions.size();
    // Farthest-point sampling from vertex 0.
    std::vector<double> d(N, std::numeric_limits<double>::infinity());
    // The first node: the lowest pinned vertex (vertex 0 without pins); the first pinned_nodes nodes are the
    // farthest pinned vertex, the rest the farthest vertex of all.
    Index next = 0;
    if (pinned_nodes > 0)
        for (std::size_t i = 0; i < N; ++i)
            if (is_pinned[i]) {
                next = static_cast<Index>(i);
                break;
            }
    for (int k = 0; k < nodes; ++k) {
        b.node_vertex.push_back(next);
        const glm::vec3& pn = positions[next];
        const bool among_pinned = k + 1 < pinned_nodes;
        double best = -1.0;
        Index arg = 0;
        for (std::size_t i = 0; i < N; ++i) {
            const double e = dist2(positions[i], pn);
            if (e < d[i]) d[i] = e;
            if (among_pinned && !is_pinned[i]) continue;
            if (d[i] > best) {
                best = d[i];
                arg = static_cast<Index>(i);
            }
        }
        if (!(best > 0.0) && among_pinned) {
            // Every pinned vertex is on a node: the farthest of all vertices instead, from here on.
            pinned_nodes = 0;
            for (std::size_t i = 0; i < N; ++i)
                if (d[i] > best) {
                    best = d[i];
                    arg = static_cast<Index>(i);
                }
        }
        if (!(best > 0.0)) break;  // every vertex is on a node
        next = arg;
    }
    const std::size_t K = b.node_vertex.size();
    // Each vertex's kNodeInfluence + 1 nearest nodes (ascending squared distance, the lower node on ties: a
    // node replaces a kept one only when strictly nearer); the last one's distance scales the weights.
    constexpr int M = kNodeInfluence + 1;
    b.node.resize(N);
    b.weight.resize(N);
    std::vector<std::vector<char>> adjacent(K, std::vector<char>(K, 0));
    for (std::size_t i = 0; i < N; ++i) {
        Index idx[M];
        double dd[M];
        int n = 0;
        for (std::size_t k = 0; k < K; ++k) {
            const double e = dist2(positions[i], positions[b.node_vertex[k]]);
            if (n == M && !(e < dd[M - 1])) continue;
            int j = n < M ? n++ : M - 1;
            while (j > 0 && e < dd[j - 1]) {
                dd[j] = dd[j - 1];
                idx[j] = idx[j - 1];
                --j;
            }
            dd[j] = e;
            idx[j] = static_cast<Index>(k);
        }
        // d_next: the (kNodeInfluence+1)-th nearest node's distance; with too few nodes, twice the farthest.
        const double dnext = n == M ? std::sqrt(dd[M - 1]) : 2.0 * std::sqrt(dd[n - 1]);
        double w[kNodeInfluence];
        double sum = 0.0;
        for (int m = 0; m < kNodeInfluence; ++m) {
            if (m < n && m < kNodeInfluence) {
                const double r = dnext > 0.0 ? 1.0 - (std::sqrt(dd[m]) / dnext) : 1.0;
                w[m] = r * r;
            } else {
                w[m] = 0.0;
            }
            sum = sum + w[m];
        }
        for (int m = 0; m < kNodeInfluence; ++m) {
            const bool used = m < n;
            b.node[i][static_cast<std::size_t>(m)] = used ? idx[m] : 0;
            // sum == 0 only when the nearest nodes are all as far as d_next: the nearest one carries the vertex.
            b.weight[i][static_cast<std::size_t>(m)] = sum > 0.0 ? (w[m] / sum) : (m == 0 ? 1.0 : 0.0);
        }
        const int used = n < kNodeInfluence ? n : kNodeInfluence;
        for (int a = 0; a < used; ++a)
            for (int c = a + 1; c < used; ++c) {
                const Index p = idx[a] < idx[c] ? idx[a] : idx[c], q = idx[a] < idx[c] ? idx[c] : idx[a];
                adjacent[p][q] = 1;
            }
    }
    b.neighbours.resize(K);
    for (std::size_t p = 0; p < K; ++p)
        for (std::size_t q = p + 1; q < K; ++q)
            if (adjacent[p][q]) {
                b.edges.push_back({static_cast<Index>(p), static_cast<Index>(q)});
                b.neighbours[p].push_back(static_cast<Index>(q));
                b.neighbours[q].push_back(static_cast<Index>(p));
            }
    for (auto& nb : b.neighbours) std::stable_sort(nb.begin(), nb.end());
    return b;
}

}  // namespace facetex
