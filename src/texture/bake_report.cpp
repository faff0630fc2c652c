// The bake's masks, figures and measurements (BakeResult, BakeReport): what was covered and seen, which view
// each texel came from, and the colour steps across the seams between views. Report only: nothing here
// changes the texture.
#include "bake_internal.hpp"

#include <algorithm>

namespace facetex {
namespace bake {

void measure_coverage(const BakeCache& cache, BakeResult& res) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    BakeReport& rep = res.report;
    rep.view_texels.assign(NV, 0);
    res.atlas_mask = Image(T, T, 1);
    res.seen_mask = Image(T, T, 1);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        if (cache.texel_tri[i] == kNoIndex) continue;
        res.atlas_mask.data[i] = 255;
        ++rep.atlas_texels;
        std::uint16_t best = 0;
        std::size_t bv = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (cache.samples[i * NV + v].w > best) {
                best = cache.samples[i * NV + v].w;
                bv = v;
            }
        if (cache.visible[i]) ++rep.visible_texels;
        if (best) {
            res.seen_mask.data[i] = 255;
            ++rep.seen_texels;
            ++rep.view_texels[bv];
        }
    }
    rep.coverage = rep.visible_texels ? static_cast<double>(rep.seen_texels) / static_cast<double>(rep.visible_texels) : 0.0;
}

void draw_source_maps(const BakeCache& cache, const std::vector<std::uint16_t>& weights, BakeResult& res) {
    static const std::uint8_t palette[6][3] = {{230, 80, 60}, {80, 200, 90}, {70, 120, 230}, {230, 200, 60}, {200, 90, 210}, {60, 200, 210}};
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    res.source_map = Image(T, T, 3);
    res.weight_map = Image(T, T, 1);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        std::uint16_t best = 0;
        std::size_t bv = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (weights[i * NV + v] > best) {
                best = weights[i * NV + v];
                bv = v;
            }
        if (!best) continue;
        for (int k = 0; k < 3; ++k) res.source_map.data[i * 3 + static_cast<std::size_t>(k)] = palette[bv % 6][k];
        res.weight_map.data[i] = static_cast<std::uint8_t>((best * 255u + 32767u) / 65535u);
    }
}

// Seams: texel pairs (right and lower neighbours) whose dominant views differ. The step across each is
// measured as CIE76 ΔE between the two texels, "before" in the hard cut of raw samples (each texel its
// dominant view's photo value: what the thesis had without buttons or blending), "after" in the final
// texture. Mean per view pair (report only; binary64 sums in texel order).
std::vector<SeamReport> texel_seams(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                    const Image& texture) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    const std::vector<Sample>& samples = cache.samples;
    // The dominant view: the largest weight among the views with a sample (lowest index on ties), 0xFF: none.
    std::vector<std::uint8_t> dom(cache.texels, 0xFF);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        std::uint16_t best = 0;
        for (std::size_t v = 0; v < NV; ++v)
            if (weights[i * NV + v] > best && samples[i * NV + v].w) {
                best = weights[i * NV + v];
                dom[i] = static_cast<std::uint8_t>(v);
            }
    }
    std::vector<double> sb(NV * NV, 0.0), sa(NV * NV, 0.0);
    std::vector<std::uint64_t> sn(NV * NV, 0);
    for (int y = 0; y < T; ++y)
        for (int x = 0; x < T; ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * T + x;
            if (dom[i] == 0xFF) continue;
            for (int d = 0; d < 2; ++d) {
                if ((d == 0 && x + 1 >= T) || (d == 1 && y + 1 >= T)) continue;
                const std::size_t j = d == 0 ? i + 1 : i + static_cast<std::size_t>(T);
                if (dom[j] == 0xFF || dom[j] == dom[i]) continue;
                const std::size_t a = std::min(dom[i], dom[j]), b = std::max(dom[i], dom[j]);
                sb[a * NV + b] += delta_e76(samples[i * NV + dom[i]].rgb, samples[j * NV + dom[j]].rgb);
                sa[a * NV + b] += delta_e76(&texture.data[i * 3], &texture.data[j * 3]);
                ++sn[a * NV + b];
            }
        }
    std::vector<SeamReport> seams;
    for (std::size_t a = 0; a < NV; ++a)
        for (std::size_t b = a + 1; b < NV; ++b) {
            if (!sn[a * NV + b]) continue;
            SeamReport sr;
            sr.view_a = static_cast<int>(a);
            sr.view_b = static_cast<int>(b);
            sr.edges = sn[a * NV + b];
            sr.delta_e_before = sb[a * NV + b] / static_cast<double>(sn[a * NV + b]);
            sr.delta_e_after = sa[a * NV + b] / static_cast<double>(sn[a * NV + b]);
            seams.push_back(sr);
        }
    return seams;
}

void count_filled_and_green(BakeResult& res) {
    BakeReport& rep = res.report;
    for (std::size_t i = 0; i < res.atlas_mask.data.size(); ++i) {
        if (!res.atlas_mask.data[i]) continue;
        if (!res.seen_mask.data[i]) ++rep.filled_texels;
        const std::uint8_t* c = &res.texture.data[i * 3];
        if (int(c[1]) > std::max(int(c[0]), int(c[2])) + 8) ++rep.green_texels;
    }
}

}  // namespace bake
}  // namespace facetex
