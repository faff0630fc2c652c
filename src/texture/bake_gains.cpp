// The bake's gains (SPEC.md §6.6): exposure differences between the views, solved over texels two views see
// well, and the colour difference between views before and after them (report only).
#include "bake_internal.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>

namespace facetex {
namespace bake {

namespace {

// Only well-seen samples inform the gains and the overlap ΔE.
constexpr std::uint16_t kStrong = kWeightOne / 8;

// The texels of one parallel item (a fixed size: the split never depends on the thread count).
constexpr std::size_t kBandTexels = std::size_t(1) << 15;

// Per pair of views (a < b) the mean sample of each over the texels both see well: integer sums of both
// views' samples in texel order, then one division each. The thesis' projection has no visibility: there
// only texels near a split are seen by both neighbours.
std::vector<OverlapStat> overlap_means(const BakeCache& cache, const BakeOptions& o) {
    const std::size_t NV = cache.NV;
    struct PairSum {
        std::uint64_t n = 0;
        std::uint64_t si[3] = {0, 0, 0}, sj[3] = {0, 0, 0};
    };
    // Bands of texels on up to o.threads threads, each with its own sums, added in band order (integers:
    // exact, so the same for any thread count).
    const std::int64_t bands = static_cast<std::int64_t>((cache.texels + kBandTexels - 1) / kBandTexels);
    std::vector<std::vector<PairSum>> band_pairs(static_cast<std::size_t>(bands));
    parallel_for(bands, o.threads, [&](std::int64_t band) {
        std::vector<PairSum>& pairs = band_pairs[static_cast<std::size_t>(band)];
        pairs.assign(NV * NV, PairSum{});
        const std::size_t i0 = static_cast<std::size_t>(band) * kBandTexels;
        const std::size_t i1 = std::min(cache.texels, i0 + kBandTexels);
        for (std::size_t i = i0; i < i1; ++i) {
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
    });
    std::vector<PairSum> pairs(NV * NV);
    for (const std::vector<PairSum>& bp : band_pairs)
        for (std::size_t q = 0; q < NV * NV; ++q) {
            pairs[q].n += bp[q].n;
            for (int k = 0; k < 3; ++k) {
                pairs[q].si[k] += bp[q].si[k];
                pairs[q].sj[k] += bp[q].sj[k];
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

OverlapDeltaE overlap_delta_e(const BakeCache& cache, const std::vector<LayerGain>& applied, int threads) {
    const std::size_t NV = cache.NV;
    // Every 61st texel: a fixed subsample (report only). The ΔE terms per band of texels (in parallel), then
    // added in texel order on one thread: the same binary64 sums as one loop.
    constexpr std::size_t kStep = 61;
    const std::int64_t bands = static_cast<std::int64_t>((cache.texels + kBandTexels - 1) / kBandTexels);
    std::vector<std::vector<std::array<double, 2>>> terms(static_cast<std::size_t>(bands));
    parallel_for(bands, threads, [&](std::int64_t band) {
        std::vector<std::array<double, 2>>& out = terms[static_cast<std::size_t>(band)];
        const std::size_t i0 = static_cast<std::size_t>(band) * kBandTexels;
        const std::size_t i1 = std::min(cache.texels, i0 + kBandTexels);
        for (std::size_t i = ((i0 + kStep - 1) / kStep) * kStep; i < i1; i += kStep) {
            const Sample* s = &cache.samples[i * NV];
            for (std::size_t a = 0; a < NV; ++a)
                for (std::size_t b = a + 1; b < NV; ++b) {
                    if (s[a].w < kStrong || s[b].w < kStrong) continue;
                    std::uint8_t ca[3], cb[3];
                    for (int k = 0; k < 3; ++k) {
                        ca[k] = apply_gain(s[a].rgb[k], applied[a].q[static_cast<std::size_t>(k)]);
                        cb[k] = apply_gain(s[b].rgb[k], applied[b].q[static_cast<std::size_t>(k)]);
                    }
                    out.push_back({delta_e76(s[a].rgb, s[b].rgb), delta_e76(ca, cb)});
                }
        }
    });
    double before = 0.0, after = 0.0;
    std::uint64_t n = 0;
    for (const auto& band : terms)
        for (const auto& t : band) {
            before += t[0];
            after += t[1];
            ++n;
        }
    OverlapDeltaE out;
    out.before = n ? before / static_cast<double>(n) : 0.0;
    out.after = n ? after / static_cast<double>(n) : 0.0;
    return out;
}

}  // namespace bake
}  // namespace facetex
