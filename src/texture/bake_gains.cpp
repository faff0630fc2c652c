// The bake's gains (SPEC.md §6.6): exposure differences between the views, solved over texels two views see
// well, and the colour difference between views before and after them (report only).
#include "bake_internal.hpp"

namespace facetex {
namespace bake {

namespace {

// Only well-seen samples inform the gains and the overlap ΔE.
constexpr std::uint16_t kStrong = kWeightOne / 8;

// Per pair of views (a < b) the mean sample of each over the texels both see well: integer sums of both
// views' samples in texel order, then one division each. The thesis' projection has no visibility: there
// only texels near a split are seen by both neighbours.
std::vector<OverlapStat> overlap_means(const BakeCache& cache, const BakeOptions& o) {
    const std::size_t NV = cache.NV;
    struct PairSum {
        std::uint64_t n = 0;
        std::uint64_t si[3] = {0, 0, 0}, sj[3] = {0, 0, 0};
    };
    std::vector<PairSum> pairs(NV * NV);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        if (o.thesis && !cache.near_split[i]) continue;
        const Sample* s = &cache.samples[i * NV];
        for (std::size_t a = 0; a < NV; ++a) {
            if (s[a].w < kStrong) continue;
            for (std::size_t b = a + 1; b < NV; ++b) {
                if (s[b].w < kStrong) continue;
                PairSum& p = pairs[a * NV + b];
                ++p.n;
                for (int k = 0; k < 3; ++k) {
                    p.si[k] += s[a].rgb[k];
                    p.sj[k] += s[b].rgb[k];
                }
            }
        }
    }
    std::vector<OverlapStat> stats;
    for (std::size_t a = 0; a < NV; ++a)
        for (std::size_t b = a + 1; b < NV; ++b) {
            const PairSum& p = pairs[a * NV + b];
            if (!p.n) continue;
            OverlapStat st;
            st.i = static_cast<int>(a);
            st.j = static_cast<int>(b);
            st.count = static_cast<double>(p.n);
            for (int k = 0; k < 3; ++k) {
                st.mean_i[k] = static_cast<double>(p.si[k]) / st.count;
                st.mean_j[k] = static_cast<double>(p.sj[k]) / st.count;
            }
            stats.push_back(st);
        }
    return stats;
}

}  // namespace

Result<ViewGains> solve_view_gains(const BakeCache& cache, const BakeOptions& o) {
    const std::size_t NV = cache.NV;
    ViewGains out;
    std::vector<std::array<double, 4>>& gains = out.gains;
    gains.assign(NV, std::array<double, 4>{{1.0, 1.0, 1.0, 1.0}});
    const std::vector<OverlapStat> stats = overlap_means(cache, o);
    if (o.gains == GainMode::automatic && !stats.empty()) {
        GainSolveOptions go;
        auto g = solve_gains(static_cast<int>(NV), 3, stats, go);
        if (!g) return g.error();
        gains = *g;
    }
    // The solve fixes gains only up to a common factor (its prior pulls their mean to 1). The reference
    // view's exposure is taken as correct, as the thesis matched the side parts to the front photo.
    if (o.gains == GainMode::automatic && o.reference_view >= 0) {
        const std::size_t r = static_cast<std::size_t>(o.reference_view);
        if (r >= NV) return Error("gain reference view " + std::to_string(r) + " does not exist");
        const std::array<double, 4> ref = gains[r];
        for (std::size_t v = 0; v < NV; ++v)
            for (int k = 0; k < 3; ++k) gains[v][static_cast<std::size_t>(k)] /= ref[static_cast<std::size_t>(k)];
    }
    for (std::size_t v = 0; v < o.manual_gains.size(); ++v)
        for (int k = 0; k < 3; ++k) gains[v][static_cast<std::size_t>(k)] *= o.manual_gains[v];
    out.applied.resize(NV);  // the quantized gains actually applied
    for (std::size_t v = 0; v < NV; ++v)
        for (int k = 0; k < 3; ++k) {
            // solve_gains returns compensation factors: layer values are MULTIPLIED by them.
            const double g = gains[v][static_cast<std::size_t>(k)];
            if (!(g > 0.0) || g > 16.0) return Error(cache.names[v], "gain must be in (0, 16]");
            out.applied[v].q[static_cast<std::size_t>(k)] = quantize_gain(g);
        }
    return out;
}

OverlapDeltaE overlap_delta_e(const BakeCache& cache, const std::vector<LayerGain>& applied) {
    const std::size_t NV = cache.NV;
    double before = 0.0, after = 0.0;
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < cache.texels; i += 61) {  // every 61st texel: a fixed subsample (report only)
        const Sample* s = &cache.samples[i * NV];
        for (std::size_t a = 0; a < NV; ++a)
            for (std::size_t b = a + 1; b < NV; ++b) {
                if (s[a].w < kStrong || s[b].w < kStrong) continue;
                before += delta_e76(s[a].rgb, s[b].rgb);
                std::uint8_t ca[3], cb[3];
                for (int k = 0; k < 3; ++k) {
                    ca[k] = apply_gain(s[a].rgb[k], applied[a].q[static_cast<std::size_t>(k)]);
                    cb[k] = apply_gain(s[b].rgb[k], applied[b].q[static_cast<std::size_t>(k)]);
                }
                after += delta_e76(ca, cb);
                ++n;
            }
    }
    OverlapDeltaE out;
    out.before = n ? before / static_cast<double>(n) : 0.0;
    out.after = n ? after / static_cast<double>(n) : 0.0;
    return out;
}

}  // namespace bake
}  // namespace facetex
