// Seam-aware view labelling (SPEC.md §6.7): alpha-expansion over an integer MRF with a small Dinic max-flow.
// Written for this library; the construction of each expansion move follows Kolmogorov & Zabih (2004),
// the labelling model Lempitsky & Ivanov (2007).
#include "facetex/texture.hpp"

#include "facetex/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace facetex {

namespace {

// Dinic's algorithm on a fixed graph with int64 capacities. Arcs are stored in pairs (arc, reverse arc).
class MaxFlow {
public:
    explicit MaxFlow(std::size_t nodes) : head_(nodes, -1), level_(nodes, -1), cur_(nodes, -1) {}

    void add_edge(std::uint32_t a, std::uint32_t b, std::int64_t cap_ab, std::int64_t cap_ba) {
        push_arc(a, b, cap_ab);
        push_arc(b, a, cap_ba);
    }

    std::int64_t run(std::uint32_t s, std::uint32_t t) {
        std::int64_t flow = 0;
        while (bfs(s, t)) {
            cur_ = head_;
            for (;;) {
                const std::int64_t f = dfs(s, t, kMrfInfinity * 4);
                if (f == 0) break;
                flow += f;
            }
        }
        return flow;
    }

    // After run(): nodes reachable from s through arcs with residual capacity.
    std::vector<std::uint8_t> source_side(std::uint32_t s) const {
        std::vector<std::uint8_t> seen(head_.size(), 0);
        std::vector<std::uint32_t> queue{s};
        seen[s] = 1;
        for (std::size_t q = 0; q < queue.size(); ++q)
            for (std::int32_t a = head_[queue[q]]; a >= 0; a = next_[static_cast<std::size_t>(a)]) {
                const std::uint32_t to = to_[static_cast<std::size_t>(a)];
                if (cap_[static_cast<std::size_t>(a)] > 0 && !seen[to]) {
                    seen[to] = 1;
                    queue.push_back(to);
                }
            }
        return seen;
    }

private:
    void push_arc(std::uint32_t a, std::uint32_t b, std::int64_t cap) {
        to_.push_back(b);
        cap_.push_back(cap);
        next_.push_back(head_[a]);
        head_[a] = static_cast<std::int32_t>(to_.size() - 1);
    }

    bool bfs(std::uint32_t s, std::uint32_t t) {
        std::fill(level_.begin(), level_.end(), -1);
        std::vector<std::uint32_t> queue{s};
        level_[s] = 0;
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const std::uint32_t u = queue[q];
            for (std::int32_t a = head_[u]; a >= 0; a = next_[static_cast<std::size_t>(a)]) {
                const std::uint32_t to = to_[static_cast<std::size_t>(a)];
                if (cap_[static_cast<std::size_t>(a)] > 0 && level_[to] < 0) {
                    level_[to] = level_[u] + 1;
                    queue.push_back(to);
                }
            }
        }
        return level_[t] >= 0;
    }

    // One augmenting path in the level graph (depth ≤ the BFS distance to t).
    std::int64_t dfs(std::uint32_t u, std::uint32_t t, std::int64_t limit) {
        if (u == t) return limit;
        for (std::int32_t& a = cur_[u]; a >= 0; a = next_[static_cast<std::size_t>(a)]) {
            const std::size_t ai = static_cast<std::size_t>(a);
            const std::uint32_t to = to_[ai];
            if (cap_[ai] <= 0 || level_[to] != level_[u] + 1) continue;
            const std::int64_t f = dfs(to, t, std::min(limit, cap_[ai]));
            if (f > 0) {
                cap_[ai] -= f;
                cap_[ai ^ 1u] += f;
                return f;
            }
        }
        return 0;
    }

    std::vector<std::int32_t> head_, level_, cur_, next_;
    std::vector<std::uint32_t> to_;
    std::vector<std::int64_t> cap_;
};

std::int64_t energy_of(std::size_t n, int labels, const std::vector<std::int64_t>& data,
                       const std::vector<std::array<std::uint32_t, 2>>& edges,
                       const std::function<std::int64_t(std::size_t, int, int)>& pairwise,
                       const std::vector<std::int32_t>& label) {
    std::int64_t e = 0;
    for (std::size_t p = 0; p < n; ++p) e += data[p * static_cast<std::size_t>(labels) + static_cast<std::size_t>(label[p])];
    for (std::size_t k = 0; k < edges.size(); ++k) {
        const int a = label[edges[k][0]], b = label[edges[k][1]];
        if (a != b) e += pairwise(k, a, b);
    }
    return e;
}

}  // namespace

MrfStats alpha_expansion(std::size_t n, int labels, const std::vector<std::int64_t>& data,
                         const std::vector<std::array<std::uint32_t, 2>>& edges,
                         const std::function<std::int64_t(std::size_t edge, int a, int b)>& pairwise,
                         std::vector<std::int32_t>& label, int max_cycles, Progress* progress) {
    MrfStats st;
    const std::size_t L = static_cast<std::size_t>(labels);
    std::int64_t energy = energy_of(n, labels, data, edges, pairwise, label);
    st.energy_initial = energy;
    const std::uint32_t S = static_cast<std::uint32_t>(n), T = static_cast<std::uint32_t>(n + 1);
    for (int cycle = 0; cycle < max_cycles; ++cycle) {
        bool changed = false;
        ++st.cycles;
        for (int alpha = 0; alpha < labels; ++alpha) {
            // x_p = 0 (source side): keep label[p]; x_p = 1 (sink side): take alpha.
            // Terminal capacities: cs[p] is paid when x_p = 1, ct[p] when x_p = 0.
            std::vector<std::int64_t> cs(n, 0), ct(n, 0);
            for (std::size_t p = 0; p < n; ++p) {
                const std::int64_t e0 = data[p * L + static_cast<std::size_t>(label[p])];
                const std::int64_t e1 = label[p] == alpha ? e0 : data[p * L + static_cast<std::size_t>(alpha)];
                if (e1 > e0) cs[p] += e1 - e0;
                else ct[p] += e0 - e1;
            }
            // Pairwise: A = V(lp, lq), B = V(lp, α), C = V(α, lq), D = V(α, α) = 0;
            // E = A + (C − A)·x_p − C·x_q + (B + C − A)·(1 − x_p)·x_q.
            std::vector<std::int64_t> pq(edges.size(), 0);
            for (std::size_t k = 0; k < edges.size(); ++k) {
                const std::uint32_t p = edges[k][0], q = edges[k][1];
                const int lp = label[p], lq = label[q];
                const std::int64_t A = lp == lq ? 0 : pairwise(k, lp, lq);
                const std::int64_t B = lp == alpha ? 0 : pairwise(k, lp, alpha);
                const std::int64_t C = lq == alpha ? 0 : pairwise(k, alpha, lq);
                if (C - A > 0) cs[p] += C - A;
                else ct[p] += A - C;
                ct[q] += C;
                pq[k] = std::max<std::int64_t>(0, (B + C) - A);  // ≥ 0 for a metric
            }
            MaxFlow g(n + 2);
            for (std::size_t p = 0; p < n; ++p) {
                const std::int64_t m = std::min(cs[p], ct[p]);
                if (cs[p] - m > 0) g.add_edge(S, static_cast<std::uint32_t>(p), cs[p] - m, 0);
                if (ct[p] - m > 0) g.add_edge(static_cast<std::uint32_t>(p), T, ct[p] - m, 0);
            }
            for (std::size_t k = 0; k < edges.size(); ++k)
                if (pq[k] > 0) g.add_edge(edges[k][0], edges[k][1], pq[k], 0);
            g.run(S, T);
            progress_advance(progress);  // the expansion's cut, its cost, is done
            const std::vector<std::uint8_t> src = g.source_side(S);
            std::vector<std::int32_t> next = label;
            bool any = false;
            for (std::size_t p = 0; p < n; ++p)
                if (!src[p] && next[p] != alpha) {
                    next[p] = alpha;
                    any = true;
                }
            if (!any) continue;
            const std::int64_t e = energy_of(n, labels, data, edges, pairwise, next);
            if (e < energy) {
                energy = e;
                label = std::move(next);
                changed = true;
            }
        }
        if (!changed) break;
    }
    st.energy_final = energy;
    return st;
}

double segment_length_in_box(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& lo, const glm::dvec3& hi) {
    double t0 = 0.0, t1 = 1.0;
    const glm::dvec3 d = b - a;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (a[k] < lo[k] || a[k] > hi[k]) return 0.0;
            continue;
        }
        double ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 >= t1) return 0.0;
    }
    const double len = std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z));
    return (t1 - t0) * len;
}

}  // namespace facetex
