// The seam-aware labelling of best_view (SPEC.md §6.7): the MRF's integer costs, minimised by
// alpha_expansion (seams.cpp). Nodes: triangles some view sees (score > 0); edges: shared mesh edges between
// two such triangles. Integer costs:
//   data(t, v)   = ⌊Kd · (area_t / mean area) · (1 − score_tv / (65535 · n_t)) + 0.5⌋ (n_t: texels of t;
//                  Kd = mrf_data_weight); when score_tv = 0 (v sees none of t) ⌊Kd · (area_t / mean area) · U
//                  + 0.5⌋ with U = mrf_unseen_factor, or kMrfInfinity when U = 0. Inside eye and lip slits and
//                  nostrils many triangles are seen by one view only; with "cannot" there, every such triangle
//                  forces a seam against its neighbours' view, right inside the feature. At U times the cost of
//                  a weight-0 sample, a view may take them instead, and their texels come from that view's
//                  hole-filled layer (bake_fuse.cpp): colours continued from its own neighbourhood, not another
//                  photo's. Both data costs are capped at kMrfInfinity / 16;
//   V_e(a, b)    = ⌊256 · len_e / mean len + 0.5⌋ · (Σ_k Σ_c |c_a,k − c_b,k| + λ · Σ_k g_k) for a ≠ b, over
//                  8 points k on the edge (4 on each side, in each triangle's own UVs), c = gain-applied samples
//                  of the texel there (765 for a point either view misses), g = the photo-structure feature
//                  (below) in the reference view of the edge (largest score_ta + score_tb, lowest index on
//                  ties), λ = mrf_feature_weight. V_e is a metric per edge, so every expansion move is an exact
//                  minimum cut.
//   face core (BakeOptions::face_core, from a landmark map): the owner f = the view with the largest score
//                  summed over the core's nodes inside the features' hull (lowest index on ties); at every
//                  core node f may take (its data cost below kMrfInfinity) data(t, v ≠ f) = the cap and the
//                  start label is f, so the labelling keeps brows, eyes, nose and mouth in one photo and the
//                  seams run around them, not through them.
// Start: the per-triangle argmax (f at the owned core nodes); then alpha_expansion with mrf_cycles.
#include "bake_internal.hpp"

#include "facetex/progress.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>

namespace facetex {
namespace bake {

namespace {

constexpr int kPts = 8;     // colour points per edge, 4 on each side
constexpr int kFeatR = 8;   // feature boxes are 17×17 texels
constexpr int kFeatW = 12;  // ... their steps averaged over 25×25 texels

// The gain-applied channel c of view v's sample at texel i.
int gained(const BakeCache& cache, const std::vector<LayerGain>& applied, std::size_t i, std::size_t v, int c) {
    return static_cast<int>(apply_gain(cache.samples[i * cache.NV + v].rgb[c], applied[v].q[static_cast<std::size_t>(c)]));
}

glm::dvec3 position(const Mesh& mesh, std::uint32_t v) { return glm::dvec3(mesh.positions[v]); }

// The MRF's nodes: the triangles with a start label, in triangle order.
struct MrfNodes {
    std::vector<std::uint32_t> node_of;  // per triangle: its node or kNoIndex
    std::vector<std::uint32_t> tri_of;   // per node: its triangle
};
MrfNodes mrf_nodes(const std::vector<std::int32_t>& choice) {
    MrfNodes out;
    out.node_of.assign(choice.size(), kNoIndex);
    for (std::size_t t = 0; t < choice.size(); ++t)
        if (choice[t] >= 0) {
            out.node_of[t] = static_cast<std::uint32_t>(out.tri_of.size());
            out.tri_of.push_back(static_cast<std::uint32_t>(t));
        }
    return out;
}

// data(t, v) per node and view (nodes × NV), as in the file comment; areas ½|cross| in binary64, their mean
// over the nodes.
std::vector<std::int64_t> mrf_data_costs(const BakeCache& cache, const MrfNodes& nodes,
                                         const std::vector<std::uint64_t>& score, const BakeOptions& o) {
    const Mesh& mesh = *cache.mesh;
    const std::size_t NV = cache.NV, n = nodes.tri_of.size();
    std::vector<std::uint64_t> ntex(mesh.triangles.size(), 0);
    for (std::size_t i = 0; i < cache.texels; ++i)
        if (cache.texel_tri[i] != kNoIndex) ++ntex[cache.texel_tri[i]];
    std::vector<double> area(n, 0.0);
    double area_sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        const Triangle& t = mesh.triangles[nodes.tri_of[k]];
        const glm::dvec3 a = position(mesh, t.p[1]) - position(mesh, t.p[0]), b = position(mesh, t.p[2]) - position(mesh, t.p[0]);
        const glm::dvec3 c((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
        area[k] = 0.5 * std::sqrt(((c.x * c.x) + (c.y * c.y)) + (c.z * c.z));
        area_sum += area[k];
    }
    const double mean_area = area_sum > 0.0 ? area_sum / static_cast<double>(n) : 1.0;
    std::vector<std::int64_t> data(n * NV, kMrfInfinity);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t t = nodes.tri_of[k];
        for (std::size_t v = 0; v < NV; ++v) {
            const std::uint64_t sc = score[t * NV + v];
            if (!sc && o.mrf_unseen_factor == 0) continue;
            const double q = static_cast<double>(sc) / (65535.0 * static_cast<double>(ntex[t]));
            const double c = (static_cast<double>(o.mrf_data_weight) * (area[k] / mean_area)) *
                             (sc ? 1.0 - std::min(1.0, q) : static_cast<double>(o.mrf_unseen_factor));
            data[k * NV + v] = std::min<std::int64_t>(kMrfInfinity / 16, static_cast<std::int64_t>(std::floor(c + 0.5)));
        }
    }
    return data;
}

// Whether the core's owner f takes triangle t (zone: face_core's 2 = in the hull, 1 = in the margin, 0 = out):
// in the core wherever f may take it (data_f finite: it sees it, or the unseen rule lets it take it from
// its hole-filled layer, as the lid folds of an eye slit that only a side camera sees).
bool owns(std::uint8_t zone, std::int64_t data_f) { return zone != 0 && data_f < kMrfInfinity; }

// The face core's owner (-1 without a core, or when no view sees any of it): the largest Σ score over the
// core's nodes inside the hull (zone 2: brows, eyes, nose, mouth, not the margin around them); then, at the core nodes it may take (its data cost is finite: it sees them, or the unseen
// rule lets it take them from its hole-filled layer: the lid folds of an eye slit that only a side camera
// sees), every other view's data cost raised to the cap. Returns the owner.
int own_face_core(const MrfNodes& nodes, const std::vector<std::uint64_t>& score, std::size_t NV,
                  const BakeOptions& o, std::vector<std::int64_t>& data, BakeReport& rep) {
    if (o.face_core.empty()) return -1;
    std::vector<std::uint64_t> total(NV, 0);
    for (std::size_t k = 0; k < nodes.tri_of.size(); ++k) {
        const std::size_t t = nodes.tri_of[k];
        if (!o.face_core[t]) continue;
        ++rep.face_core_triangles;
        if (o.face_core[t] != 2) continue;  // the owner is chosen on the features themselves, not the margin
        for (std::size_t v = 0; v < NV; ++v) total[v] += score[t * NV + v];
    }
    int f = -1;
    for (std::size_t v = 0; v < NV; ++v)
        if (total[v] > 0 && (f < 0 || total[v] > total[static_cast<std::size_t>(f)])) f = static_cast<int>(v);
    rep.face_core_view = f;
    if (f < 0) return f;
    for (std::size_t k = 0; k < nodes.tri_of.size(); ++k) {
        const std::size_t t = nodes.tri_of[k];
        if (!owns(o.face_core[t], data[k * NV + static_cast<std::size_t>(f)])) continue;
        ++rep.face_core_owned;
        for (std::size_t v = 0; v < NV; ++v)
            if (static_cast<int>(v) != f) data[k * NV + v] = kMrfInfinity / 16;
    }
    return f;
}

// The MRF's edges: the shared mesh edges between two nodes, in shared-edge order.
struct MrfEdges {
    std::vector<std::array<std::uint32_t, 2>> nodes;  // the two nodes (ta's, tb's)
    std::vector<std::size_t> shared;                  // index into the shared mesh edges
    std::vector<std::int64_t> length_weight;          // L_e = ⌊256 · len_e / mean len + 0.5⌋ (3D lengths)
};
MrfEdges mrf_edges(const Mesh& mesh, const std::vector<MeshEdge>& shared, const MrfNodes& nodes) {
    MrfEdges out;
    std::vector<double> lens;
    double len_sum = 0.0;
    for (std::size_t e = 0; e < shared.size(); ++e) {
        const MeshEdge& E = shared[e];
        if (nodes.node_of[E.ta] == kNoIndex || nodes.node_of[E.tb] == kNoIndex) continue;
        out.nodes.push_back({{nodes.node_of[E.ta], nodes.node_of[E.tb]}});
        out.shared.push_back(e);
        const glm::dvec3 d = position(mesh, E.vb) - position(mesh, E.va);
        lens.push_back(std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z)));
        len_sum += lens.back();
    }
    const double mean_len = len_sum > 0.0 ? len_sum / static_cast<double>(lens.size()) : 1.0;
    out.length_weight.resize(lens.size());
    for (std::size_t m = 0; m < lens.size(); ++m)
        out.length_weight[m] = static_cast<std::int64_t>(std::floor((256.0 * (lens[m] / mean_len)) + 0.5));
    return out;
}

// Texture wraps (GL_REPEAT atlases): texel column ⌊u·T⌋ mod T, row ⌊(1 − v)·T⌋ mod T.
std::size_t texel_at(int T, double u, double v) {
    long long x = static_cast<long long>(std::floor(u * static_cast<double>(T)));
    long long y = static_cast<long long>(std::floor((1.0 - v) * static_cast<double>(T)));
    x %= T;
    y %= T;
    if (x < 0) x += T;
    if (y < 0) y += T;
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(T) + static_cast<std::size_t>(x);
}

// A point of an edge where the feature is measured: the edge, the texel, the edge's reference view.
struct FeaturePoint {
    std::size_t edge, texel, view;
};
struct EdgeColours {
    std::vector<std::int16_t> desc;    // per edge: kPts × NV × 3 gain-applied colours, −1 = unseen
    std::vector<FeaturePoint> fpts;    // the points the reference view sees, in edge order
};
// Per MRF edge the colours of every view at its kPts points: on each side (ta then tb, in that triangle's own
// UVs) the points at (2s + 1)/8 along the edge from va, moved a fifth of the way towards the triangle's UV
// centroid; and the points its reference view (largest score_ta + score_tb, lowest index on ties) sees.
EdgeColours edge_colours(const BakeCache& cache, const std::vector<LayerGain>& applied,
                         const std::vector<std::uint64_t>& score, const std::vector<MeshEdge>& shared,
                         const MrfEdges& edges) {
    const Mesh& mesh = *cache.mesh;
    const std::size_t NV = cache.NV;
    EdgeColours out;
    out.desc.assign(edges.nodes.size() * kPts * NV * 3, -1);
    for (std::size_t m = 0; m < edges.nodes.size(); ++m) {
        const MeshEdge& E = shared[edges.shared[m]];
        std::size_t ref = 0;
        std::uint64_t best = 0;
        for (std::size_t v = 0; v < NV; ++v) {
            const std::uint64_t s2 = score[E.ta * NV + v] + score[E.tb * NV + v];
            if (s2 > best) {
                best = s2;
                ref = v;
            }
        }
        int pt = 0;
        for (int side = 0; side < 2; ++side) {
            const Triangle& t = mesh.triangles[side == 0 ? E.ta : E.tb];
            int ka = -1, kb = -1;
            for (int c = 0; c < 3; ++c) {
                if (t.p[c] == E.va) ka = c;
                if (t.p[c] == E.vb) kb = c;
            }
            const bool uv_ok = ka >= 0 && kb >= 0 && t.t[0] != kNoIndex && t.t[1] != kNoIndex && t.t[2] != kNoIndex;
            for (int s = 0; s < kPts / 2; ++s, ++pt) {
                if (!uv_ok) continue;
                const int kc = 3 - ka - kb;
                const glm::dvec3 A(mesh.texcoords[t.t[ka]]), B(mesh.texcoords[t.t[kb]]), C(mesh.texcoords[t.t[kc]]);
                // Point at (2s + 1)/8 along the edge, moved a fifth of the way towards the triangle's centroid.
                const double f = static_cast<double>((2 * s) + 1) / static_cast<double>(kPts);
                const double eu = A.x + ((B.x - A.x) * f), ev = A.y + ((B.y - A.y) * f);
                const double cu = ((A.x + B.x) + C.x) / 3.0, cv = ((A.y + B.y) + C.y) / 3.0;
                const double u = eu + ((cu - eu) * 0.2), v = ev + ((cv - ev) * 0.2);
                const std::size_t i = texel_at(cache.T, u, v);
                for (std::size_t w = 0; w < NV; ++w) {
                    if (!cache.samples[i * NV + w].w) continue;
                    for (int c = 0; c < 3; ++c)
                        out.desc[((m * kPts + static_cast<std::size_t>(pt)) * NV + w) * 3 + static_cast<std::size_t>(c)] =
                            static_cast<std::int16_t>(gained(cache, applied, i, w, c));
                }
                if (cache.samples[i * NV + ref].w) out.fpts.push_back(FeaturePoint{m, i, ref});
            }
        }
    }
    return out;
}

// Summed-area tables in modular 32-bit arithmetic (wrapping is defined for unsigned and exact for every
// rectangle whose true sum is below 2^32, as all queried ones are): (T+1)² entries, I[(y+1)(T+1) + x+1] =
// the sum over [0, x] × [0, y].
struct SummedAreas {
    std::size_t TT = 0, T1 = 0;
    std::vector<std::uint32_t> y[3], count;  // gain-applied R, G, B of the seen texels; the seen texels
};

// Sum over [x0, x1] × [y0, y1] clipped to the atlas.
std::int64_t rect_sum(const std::vector<std::uint32_t>& I, std::size_t TT, long long x0, long long y0, long long x1,
                      long long y1) {
    const std::size_t T1 = TT + 1;
    x0 = std::max(0LL, x0);
    y0 = std::max(0LL, y0);
    x1 = std::min(static_cast<long long>(TT) - 1, x1);
    y1 = std::min(static_cast<long long>(TT) - 1, y1);
    if (x0 > x1 || y0 > y1) return std::int64_t{0};
    const std::size_t X0 = static_cast<std::size_t>(x0), Y0 = static_cast<std::size_t>(y0);
    const std::size_t X1 = static_cast<std::size_t>(x1) + 1, Y1 = static_cast<std::size_t>(y1) + 1;
    return static_cast<std::int64_t>(static_cast<std::uint32_t>(((I[Y1 * T1 + X1] - I[Y0 * T1 + X1]) - I[Y1 * T1 + X0]) + I[Y0 * T1 + X0]));
}

SummedAreas seen_colour_sums(const BakeCache& cache, const std::vector<LayerGain>& applied, std::size_t v) {
    const std::size_t NV = cache.NV;
    SummedAreas s;
    s.TT = static_cast<std::size_t>(cache.T);
    s.T1 = s.TT + 1;
    const std::size_t TT = s.TT, T1 = s.T1;
    for (int c = 0; c < 3; ++c) s.y[c].assign(T1 * T1, 0);
    s.count.assign(T1 * T1, 0);
    for (std::size_t y = 0; y < TT; ++y)
        for (std::size_t x = 0; x < TT; ++x) {
            const std::size_t i = y * TT + x;
            const bool seen = cache.samples[i * NV + v].w != 0;
            for (int c = 0; c < 3; ++c) {
                std::vector<std::uint32_t>& I = s.y[c];
                I[(y + 1) * T1 + x + 1] = ((I[y * T1 + x + 1] + I[(y + 1) * T1 + x]) - I[y * T1 + x]) + (seen ? static_cast<std::uint32_t>(gained(cache, applied, i, v, c)) : 0u);
            }
            std::vector<std::uint32_t>& I = s.count;
            I[(y + 1) * T1 + x + 1] = ((I[y * T1 + x + 1] + I[(y + 1) * T1 + x]) - I[y * T1 + x]) + (seen ? 1u : 0u);
        }
    return s;
}

constexpr long long kR = kFeatR;
constexpr std::int64_t kBoxFull = ((2 * kR) + 1) * ((2 * kR) + 1);

// Per-channel rounded mean (sum + n/2)/n of the seen texels in the (2R+1)² box at (cx, cy); false when
// fewer than half of the box's texels are seen.
bool box_mean(const SummedAreas& s, long long cx, long long cy, std::array<std::int64_t, 3>& mean) {
    const std::int64_t cnt = rect_sum(s.count, s.TT, cx - kR, cy - kR, cx + kR, cy + kR);
    if (2 * cnt < kBoxFull) return false;
    for (int c = 0; c < 3; ++c) mean[static_cast<std::size_t>(c)] = (rect_sum(s.y[c], s.TT, cx - kR, cy - kR, cx + kR, cy + kR) + cnt / 2) / cnt;
    return true;
}

std::int64_t l1(const std::array<std::int64_t, 3>& p, const std::array<std::int64_t, 3>& q) {
    return (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1])) + std::abs(p[2] - q[2]);
}

// Summed-area table of G over the texels of view v: G(x, y) = |box(x+R+1, y) − box(x−R−1, y)| + |box(x, y+R+1) −
// box(x, y−R−1)| (an axis whose boxes are not both valid adds 0) at the texels v sees, 0 elsewhere.
std::vector<std::uint32_t> structure_sums(const BakeCache& cache, std::size_t v, const SummedAreas& s) {
    const std::size_t NV = cache.NV, TT = s.TT, T1 = s.T1;
    constexpr long long R = kR;
    std::vector<std::uint32_t> ig(T1 * T1, 0);
    for (std::size_t y = 0; y < TT; ++y)
        for (std::size_t x = 0; x < TT; ++x) {
            const std::size_t i = y * TT + x;
            std::int64_t g = 0;
            if (cache.samples[i * NV + v].w) {
                const long long X = static_cast<long long>(x), Y = static_cast<long long>(y);
                std::array<std::int64_t, 3> b0{}, b1{};
                if (box_mean(s, X - R - 1, Y, b0) && box_mean(s, X + R + 1, Y, b1)) g += l1(b1, b0);
                if (box_mean(s, X, Y - R - 1, b0) && box_mean(s, X, Y + R + 1, b1)) g += l1(b1, b0);
            }
            ig[(y + 1) * T1 + x + 1] = ((ig[y * T1 + x + 1] + ig[(y + 1) * T1 + x]) - ig[y * T1 + x]) + static_cast<std::uint32_t>(g);
        }
    return ig;
}

// Feature term: photo structure at the scale of eyes, brows and lips, not of stubble and noise. Per view,
// over the texels it sees: Y = R + G + B (gain-applied); box means over (2R+1)² (R = kFeatR) of the seen
// texels (a box needs half of them seen); G(x, y) = |box(x+R+1, y) − box(x−R−1, y)| + |box(x, y+R+1) −
// box(x, y−R−1)| (an axis whose boxes are not both valid adds 0); the feature at a point is the mean of G
// over the seen texels of the (2W+1)² window around it (W = kFeatW), rounded down. Integer sums.
// Per edge Σ max(0, feature − mrf_feature_floor) over its feature points, views in order. The tables hold
// 20·(T+1)² bytes for one view at a time.
// Progress units of each view's tables and sums below: on a 2048 atlas they take about as long as three
// expansions (SPEC.md §6.12).
constexpr std::int64_t kFeatureUnits = 3;

std::vector<std::int64_t> edge_features(const BakeCache& cache, const std::vector<LayerGain>& applied,
                                        const std::vector<FeaturePoint>& fpts, std::size_t nedges,
                                        const BakeOptions& o) {
    std::vector<std::int64_t> feat(nedges, 0);
    constexpr long long W = kFeatW;
    const std::int64_t floor_g = o.mrf_feature_floor;
    for (std::size_t v = 0; v < cache.NV; ++v) {
        bool any = false;
        for (const FeaturePoint& fp : fpts) any = any || fp.view == v;
        if (!any) {
            progress_advance(o.progress, kFeatureUnits);
            continue;
        }
        const SummedAreas s = seen_colour_sums(cache, applied, v);
        const std::vector<std::uint32_t> ig = structure_sums(cache, v, s);
        const std::size_t TT = s.TT;
        for (const FeaturePoint& fp : fpts) {
            if (fp.view != v) continue;
            const long long X = static_cast<long long>(fp.texel % TT), Y = static_cast<long long>(fp.texel / TT);
            const std::int64_t c = rect_sum(s.count, TT, X - W, Y - W, X + W, Y + W);
            if (c > 0) feat[fp.edge] += std::max<std::int64_t>(0, (rect_sum(ig, TT, X - W, Y - W, X + W, Y + W) / c) - floor_g);
        }
        progress_advance(o.progress, kFeatureUnits);
    }
    return feat;
}

}  // namespace

void label_seam_mrf(const BakeCache& cache, const std::vector<LayerGain>& applied,
                    const std::vector<std::uint64_t>& score, const std::vector<MeshEdge>& shared,
                    const BakeOptions& o, std::vector<std::int32_t>& choice, BakeReport& rep) {
    const std::size_t NV = cache.NV;
    // Progress "seams" (SPEC.md §6.12): 1 for the data costs, edges and colours, kFeatureUnits per view for the
    // edge features, then 1 per expansion.
    const std::int64_t views = static_cast<std::int64_t>(NV);
    if (o.progress) o.progress->begin("seams", 1 + (kFeatureUnits * views) + (std::max(0, o.mrf_cycles) * views));
    const MrfNodes nodes = mrf_nodes(choice);
    const std::size_t n = nodes.tri_of.size();
    if (n == 0) return;
    std::vector<std::int64_t> data = mrf_data_costs(cache, nodes, score, o);
    assert(o.face_core.empty() || o.face_core.size() == cache.mesh->triangles.size());
    const int owner = own_face_core(nodes, score, NV, o, data, rep);
    const MrfEdges edges = mrf_edges(*cache.mesh, shared, nodes);
    const EdgeColours colours = edge_colours(cache, applied, score, shared, edges);
    progress_advance(o.progress);
    const std::vector<std::int64_t> feat = edge_features(cache, applied, colours.fpts, edges.nodes.size(), o);
    const std::int64_t lambda = o.mrf_feature_weight;
    const std::vector<std::int16_t>& desc = colours.desc;
    auto pairwise = [&](std::size_t e, int a, int b) -> std::int64_t {
        std::int64_t dsum = 0;
        for (int k = 0; k < kPts; ++k) {
            const std::int16_t* ca = &desc[((e * kPts + static_cast<std::size_t>(k)) * NV + static_cast<std::size_t>(a)) * 3];
            const std::int16_t* cb = &desc[((e * kPts + static_cast<std::size_t>(k)) * NV + static_cast<std::size_t>(b)) * 3];
            if (ca[0] < 0 || cb[0] < 0) {
                dsum += 765;
                continue;
            }
            for (int c = 0; c < 3; ++c) dsum += std::abs(static_cast<int>(ca[c]) - static_cast<int>(cb[c]));
        }
        return edges.length_weight[e] * (dsum + (lambda * feat[e]));
    };
    std::vector<std::int32_t> label(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t t = nodes.tri_of[k];
        const bool owned = owner >= 0 && owns(o.face_core[t], data[k * NV + static_cast<std::size_t>(owner)]);
        label[k] = owned ? owner : choice[t];
    }
    const MrfStats st = alpha_expansion(n, static_cast<int>(NV), data, edges.nodes, pairwise, label, o.mrf_cycles,
                                        o.progress);
    for (std::size_t k = 0; k < n; ++k) {
        choice[nodes.tri_of[k]] = label[k];
        if (!score[nodes.tri_of[k] * NV + static_cast<std::size_t>(label[k])]) ++rep.mrf_unseen_triangles;
    }
    rep.mrf_energy_initial = st.energy_initial;
    rep.mrf_energy_final = st.energy_final;
    rep.mrf_cycles_run = st.cycles;
}

}  // namespace bake
}  // namespace facetex
