// The bake's view assignment (SPEC.md §6.7): which views a texel's colour comes from, with what weight.
// weighted: every view that sees the texel, at its sample weight; best_view: one view per triangle (the
// argmax of summed weights, then the seam-aware MRF of seam_mrf.cpp or neighbour-majority smoothing);
// the thesis' method: the view of the triangle's part.
#include "bake_internal.hpp"

#include "facetex/parallel.hpp"
#include "facetex/prefault.hpp"

#include <algorithm>
#include <cmath>

namespace facetex {
namespace bake {

namespace {

// Thesis method: a texel takes its part's view where that view has a sample; view_triangles counts every
// triangle for its part's view.
std::vector<std::uint16_t> thesis_weights(const BakeCache& cache, const ThesisBake& th, BakeReport& rep) {
    const std::size_t NV = cache.NV;
    const Mesh& mesh = *cache.mesh;
    std::vector<std::uint16_t> weights(cache.texels * NV, 0);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        const std::uint32_t tri = cache.texel_tri[i];
        if (tri == kNoIndex) continue;
        const int part = static_cast<int>(th.result.triangle_part[tri]);
        const int c = th.view_of_part[static_cast<std::size_t>(part)];
        if (c >= 0 && cache.samples[i * NV + static_cast<std::size_t>(c)].w) weights[i * NV + static_cast<std::size_t>(c)] = kWeightOne;
    }
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const int c = th.view_of_part[static_cast<std::size_t>(th.result.triangle_part[t])];
        if (c >= 0) ++rep.view_triangles[static_cast<std::size_t>(c)];
    }
    return weights;
}

// S(t, v) = Σ w over the texels of triangle t (ntri × NV, integer sums).
std::vector<std::uint64_t> triangle_scores(const BakeCache& cache) {
    const std::size_t NV = cache.NV;
    std::vector<std::uint64_t> score(cache.mesh->triangles.size() * NV, 0);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        const std::uint32_t tri = cache.texel_tri[i];
        if (tri == kNoIndex) continue;
        for (std::size_t v = 0; v < NV; ++v) score[tri * NV + v] += cache.samples[i * NV + v].w;
    }
    return score;
}

// Per triangle the view with the largest score (ties: lowest index); −1 where every score is 0.
std::vector<std::int32_t> best_scoring_views(const std::vector<std::uint64_t>& score, std::size_t ntri, std::size_t NV) {
    std::vector<std::int32_t> choice(ntri, -1);
    for (std::size_t t = 0; t < ntri; ++t) {
        std::uint64_t best = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (score[t * NV + v] > best) {
                best = score[t * NV + v];
                choice[t] = static_cast<std::int32_t>(v);
            }
    }
    return choice;
}

struct TriangleAdjacency {
    std::vector<std::vector<std::uint32_t>> neighbours;  // per triangle, in shared-edge order
    std::vector<MeshEdge> shared;                        // in sorted order
};

// Triangle adjacency through shared position edges, sorted so the result has no hash order: the sorted list
// of (min vertex, max vertex, triangle) over all triangle edges; every pair of entries i < j with the same
// two vertices is one shared edge.
TriangleAdjacency triangle_adjacency(const Mesh& mesh) {
    const std::size_t ntri = mesh.triangles.size();
    std::vector<std::array<std::uint32_t, 3>> edges;  // (min vertex, max vertex, triangle)
    edges.reserve(ntri * 3);
    for (std::size_t t = 0; t < ntri; ++t)
        for (int k = 0; k < 3; ++k) {
            std::uint32_t a = mesh.triangles[t].p[k], b = mesh.triangles[t].p[(k + 1) % 3];
            if (a > b) std::swap(a, b);
            edges.push_back({a, b, static_cast<std::uint32_t>(t)});
        }
    std::sort(edges.begin(), edges.end());
    TriangleAdjacency out;
    out.neighbours.resize(ntri);
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
        std::size_t j = i + 1;
        while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) {
            out.neighbours[edges[i][2]].push_back(edges[j][2]);
            out.neighbours[edges[j][2]].push_back(edges[i][2]);
            out.shared.push_back(MeshEdge{edges[i][0], edges[i][1], edges[i][2], edges[j][2]});
            ++j;
        }
    }
    return out;
}

// Smoothing: a triangle takes the view most of its neighbours use when that view sees it at least
// half as well as its own choice (shorter, straighter seams). Synchronous passes (snapshot).
void smooth_by_majority(const std::vector<std::vector<std::uint32_t>>& adj, const std::vector<std::uint64_t>& score,
                        std::size_t NV, int passes, std::vector<std::int32_t>& choice) {
    const std::size_t ntri = choice.size();
    for (int pass = 0; pass < passes; ++pass) {
        const std::vector<std::int32_t> prev = choice;
        for (std::size_t t = 0; t < ntri; ++t) {
            if (prev[t] < 0) continue;
            std::vector<int> votes(NV, 0);
            for (std::uint32_t nb : adj[t])
                if (prev[nb] >= 0) ++votes[static_cast<std::size_t>(prev[nb])];
            std::size_t top = static_cast<std::size_t>(prev[t]);
            for (std::size_t v = 0; v < NV; ++v)
                if (votes[v] > votes[top]) top = v;
            if (top != static_cast<std::size_t>(prev[t]) && 2 * score[t * NV + top] >= score[t * NV + static_cast<std::size_t>(prev[t])])
                choice[t] = static_cast<std::int32_t>(top);
        }
    }
}

double edge_length(const Mesh& mesh, const MeshEdge& e) {
    const glm::dvec3 d = glm::dvec3(mesh.positions[e.vb]) - glm::dvec3(mesh.positions[e.va]);
    return std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z));
}

// A texture rectangle: the share of the edge's UV segment inside it (the larger of its two triangles' UVs).
double uv_share_in_region(const Mesh& mesh, const MeshEdge& e, const SeamRegion& sr) {
    double share = 0.0;
    for (std::uint32_t t : {e.ta, e.tb}) {
        const Triangle& tr = mesh.triangles[t];
        glm::dvec3 ua(0.0), ub(0.0);
        bool fa = false, fb = false;
        for (int c = 0; c < 3; ++c) {
            if (tr.t[c] == kNoIndex) continue;
            const glm::dvec3 uvc(mesh.texcoords[tr.t[c]].x, mesh.texcoords[tr.t[c]].y, 0.0);
            if (tr.p[c] == e.va) { ua = uvc; fa = true; }
            if (tr.p[c] == e.vb) { ub = uvc; fb = true; }
        }
        if (!fa || !fb) continue;
        const glm::dvec3 d = ub - ua;
        const double l = std::sqrt((d.x * d.x) + (d.y * d.y));
        if (l == 0.0) continue;
        const glm::dvec3 lo(sr.lo.x, sr.lo.y, -1.0), hi(sr.hi.x, sr.hi.y, 1.0);
        share = std::max(share, segment_length_in_box(ua, ub, lo, hi) / l);
    }
    return share;
}

// The seam on the mesh: shared edges between two chosen, different views (edge order): their count, their 3D
// length, and per seam region the length inside it (a box: the clipped 3D segment; a texture rectangle: the
// UV share times the 3D length). Report only.
void measure_mesh_seam(const Mesh& mesh, const std::vector<MeshEdge>& shared, const std::vector<std::int32_t>& choice,
                       const std::vector<SeamRegion>& regions, BakeReport& rep) {
    rep.seam_length_in_region.assign(regions.size(), 0.0);
    for (const MeshEdge& e : shared) {
        if (choice[e.ta] < 0 || choice[e.tb] < 0 || choice[e.ta] == choice[e.tb]) continue;
        ++rep.seam_mesh_edges;
        rep.seam_length += edge_length(mesh, e);
        for (std::size_t r = 0; r < regions.size(); ++r) {
            const SeamRegion& sr = regions[r];
            if (!sr.uv) {
                rep.seam_length_in_region[r] += segment_length_in_box(glm::dvec3(mesh.positions[e.va]), glm::dvec3(mesh.positions[e.vb]), sr.lo, sr.hi);
                continue;
            }
            rep.seam_length_in_region[r] += uv_share_in_region(mesh, e, sr) * edge_length(mesh, e);
        }
    }
}

// Texel weights of a per-triangle choice: kWeightOne for the chosen view, or the samples' weights where the
// chosen view misses a texel of a triangle it does see.
std::vector<std::uint16_t> chosen_view_weights(const BakeCache& cache, const std::vector<std::int32_t>& choice,
                                               const std::vector<std::uint64_t>& score) {
    const std::size_t NV = cache.NV;
    std::vector<std::uint16_t> weights(cache.texels * NV, 0);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        const std::uint32_t tri = cache.texel_tri[i];
        if (tri == kNoIndex || choice[tri] < 0) continue;
        const std::size_t c = static_cast<std::size_t>(choice[tri]);
        if (cache.samples[i * NV + c].w || !score[static_cast<std::size_t>(tri) * NV + c]) {
            // Seen by the chosen view, or a triangle the chosen view sees nowhere (mrf_unseen_factor):
            // that view's layer, hole-filled there, owns the texel.
            weights[i * NV + c] = kWeightOne;
        } else {
            // The chosen view misses this texel (edge of its visibility): fall back to the others' weights.
            for (std::size_t v = 0; v < NV; ++v) weights[i * NV + v] = cache.samples[i * NV + v].w;
        }
    }
    return weights;
}

// best_view: scores → argmax → MRF or majority → report → texel weights.
std::vector<std::uint16_t> best_view_weights(const BakeCache& cache, const BakeOptions& o,
                                             const std::vector<LayerGain>& applied, BakeReport& rep) {
    const Mesh& mesh = *cache.mesh;
    const std::size_t NV = cache.NV, ntri = mesh.triangles.size();
    const std::vector<std::uint64_t> score = triangle_scores(cache);
    std::vector<std::int32_t> choice = best_scoring_views(score, ntri, NV);
    const TriangleAdjacency adj = triangle_adjacency(mesh);
    if (o.seam_rule == SeamRule::mrf) label_seam_mrf(cache, applied, score, adj.shared, o, choice, rep);
    if (o.seam_rule == SeamRule::majority) smooth_by_majority(adj.neighbours, score, NV, o.smoothing_passes, choice);
    for (std::size_t t = 0; t < ntri; ++t)
        if (choice[t] >= 0) ++rep.view_triangles[static_cast<std::size_t>(choice[t])];
    measure_mesh_seam(mesh, adj.shared, choice, o.seam_regions, rep);
    rep.triangle_view = choice;
    return chosen_view_weights(cache, choice, score);
}

}  // namespace

std::vector<std::uint16_t> assign_view_weights(const BakeCache& cache, const BakeOptions& o,
                                               const std::vector<LayerGain>& applied, BakeReport& rep) {
    rep.view_triangles.assign(cache.NV, 0);
    if (o.thesis) return thesis_weights(cache, *o.thesis, rep);
    if (o.assign == ViewAssign::weighted) {
        std::vector<std::uint16_t> weights;
        assign_prefaulted(weights, cache.texels * cache.NV, std::uint16_t(0), o.threads);  // prefault.hpp
        const std::size_t row = static_cast<std::size_t>(cache.T) * cache.NV;  // one texel row's weights
        parallel_for(cache.T, o.threads, [&](std::int64_t y) {
            for (std::size_t i = static_cast<std::size_t>(y) * row; i < static_cast<std::size_t>(y + 1) * row; ++i)
                weights[i] = cache.samples[i].w;
        });
        return weights;
    }
    return best_view_weights(cache, o, applied, rep);
}

}  // namespace bake
}  // namespace facetex
