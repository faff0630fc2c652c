// The bake's masks, figures and measurements (BakeResult, BakeReport): what was covered and seen, which view
// each texel came from, and the colour steps across the seams between views. Report only: nothing here
// changes the texture.
//
// Threads: every loop runs over bands of kBandRows texel rows (fixed by the atlas size, never by the thread
// count). Counts are integers kept per band and added in band order; the ΔE sums are binary64, so each band
// records its terms in texel order and one thread adds them band after band: the same additions in the same
// order as the loop on one thread, hence the same report bytes for any thread count.
#include "bake_internal.hpp"

#include "facetex/parallel.hpp"
#include "facetex/prefault.hpp"

#include <algorithm>

namespace facetex {
namespace bake {

namespace {

constexpr int kBandRows = 16;

// A zero T × T image of c channels, its pages faulted in on up to `threads` threads (prefault.hpp).
Image blank(int T, int c, int threads) {
    Image img;
    img.width = T;
    img.height = T;
    img.channels = c;
    assign_prefaulted(img.data, static_cast<std::size_t>(T) * static_cast<std::size_t>(T) * static_cast<std::size_t>(c),
                      std::uint8_t(0), threads);
    return img;
}

std::int64_t band_count(int T) { return (T + kBandRows - 1) / kBandRows; }

// The texel index range [i0, i1) of band b.
void band_range(std::int64_t b, int T, std::size_t& i0, std::size_t& i1) {
    const std::size_t row0 = static_cast<std::size_t>(b) * kBandRows;
    const std::size_t row1 = std::min<std::size_t>(row0 + kBandRows, static_cast<std::size_t>(T));
    i0 = row0 * static_cast<std::size_t>(T);
    i1 = row1 * static_cast<std::size_t>(T);
}

}  // namespace

void measure_coverage(const BakeCache& cache, BakeResult& res, int threads) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    BakeReport& rep = res.report;
    rep.view_texels.assign(NV, 0);
    res.atlas_mask = blank(T, 1, threads);
    res.seen_mask = blank(T, 1, threads);
    struct Counts {
        std::uint64_t atlas = 0, visible = 0, seen = 0;
        std::vector<std::uint64_t> view;
    };
    const std::int64_t bands = band_count(T);
    std::vector<Counts> counts(static_cast<std::size_t>(bands));
    parallel_for(bands, threads, [&](std::int64_t b) {
        Counts& c = counts[static_cast<std::size_t>(b)];
        c.view.assign(NV, 0);
        std::size_t i0 = 0, i1 = 0;
        band_range(b, T, i0, i1);
        for (std::size_t i = i0; i < i1; ++i) {
            if (cache.texel_tri[i] == kNoIndex) continue;
            res.atlas_mask.data[i] = 255;
            ++c.atlas;
            std::uint16_t best = 0;
            std::size_t bv = 0;
            for (std::size_t v = 0; v < NV; ++v)
                if (cache.samples[i * NV + v].w > best) {
                    best = cache.samples[i * NV + v].w;
                    bv = v;
                }
            if (cache.visible[i]) ++c.visible;
            if (best) {
                res.seen_mask.data[i] = 255;
                ++c.seen;
                ++c.view[bv];
            }
        }
    });
    for (const Counts& c : counts) {
        rep.atlas_texels += c.atlas;
        rep.visible_texels += c.visible;
        rep.seen_texels += c.seen;
        for (std::size_t v = 0; v < NV; ++v) rep.view_texels[v] += c.view[v];
    }
    rep.coverage = rep.visible_texels ? static_cast<double>(rep.seen_texels) / static_cast<double>(rep.visible_texels) : 0.0;
}

void draw_source_maps(const BakeCache& cache, const std::vector<std::uint16_t>& weights, BakeResult& res,
                      int threads) {
    static const std::uint8_t palette[6][3] = {{230, 80, 60}, {80, 200, 90}, {70, 120, 230}, {230, 200, 60}, {200, 90, 210}, {60, 200, 210}};
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    res.source_map = blank(T, 3, threads);
    res.weight_map = blank(T, 1, threads);
    parallel_for(band_count(T), threads, [&](std::int64_t b) {
        std::size_t i0 = 0, i1 = 0;
        band_range(b, T, i0, i1);
        for (std::size_t i = i0; i < i1; ++i) {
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
    });
}

// Seams: texel pairs (right and lower neighbours) whose dominant views differ. The step across each is
// measured as CIE76 ΔE between the two texels, "before" in the hard cut of raw samples (each texel its
// dominant view's photo value: what the thesis had without buttons or blending), "after" in the final
// texture. Mean per view pair (report only; binary64 sums in texel order: per texel the right neighbour,
// then the lower one).
std::vector<SeamReport> texel_seams(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                    const Image& texture, int threads) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    const std::vector<Sample>& samples = cache.samples;
    const std::int64_t bands = band_count(T);
    // The dominant view: the largest weight among the views with a sample (lowest index on ties), 0xFF: none.
    std::vector<std::uint8_t> dom;
    assign_prefaulted(dom, cache.texels, std::uint8_t(0xFF), threads);
    parallel_for(bands, threads, [&](std::int64_t b) {
        std::size_t i0 = 0, i1 = 0;
        band_range(b, T, i0, i1);
        for (std::size_t i = i0; i < i1; ++i) {
            std::uint16_t best = 0;
            for (std::size_t v = 0; v < NV; ++v)
                if (weights[i * NV + v] > best && samples[i * NV + v].w) {
                    best = weights[i * NV + v];
                    dom[i] = static_cast<std::uint8_t>(v);
                }
        }
    });
    // Per band, its seam edges in texel order: the view pair and the two ΔE terms.
    struct Term {
        std::size_t pair;
        double before, after;
    };
    std::vector<std::vector<Term>> terms(static_cast<std::size_t>(bands));
    parallel_for(bands, threads, [&](std::int64_t b) {
        std::vector<Term>& out = terms[static_cast<std::size_t>(b)];
        const int y0 = static_cast<int>(b) * kBandRows, y1 = std::min(y0 + kBandRows, T);
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < T; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * T + x;
                if (dom[i] == 0xFF) continue;
                for (int d = 0; d < 2; ++d) {
                    if ((d == 0 && x + 1 >= T) || (d == 1 && y + 1 >= T)) continue;
                    const std::size_t j = d == 0 ? i + 1 : i + static_cast<std::size_t>(T);
                    if (dom[j] == 0xFF || dom[j] == dom[i]) continue;
                    const std::size_t a = std::min(dom[i], dom[j]), bb = std::max(dom[i], dom[j]);
                    out.push_back(Term{a * NV + bb, delta_e76(samples[i * NV + dom[i]].rgb, samples[j * NV + dom[j]].rgb),
                                       delta_e76(&texture.data[i * 3], &texture.data[j * 3])});
                }
            }
    });
    std::vector<double> sb(NV * NV, 0.0), sa(NV * NV, 0.0);
    std::vector<std::uint64_t> sn(NV * NV, 0);
    for (const std::vector<Term>& band : terms)
        for (const Term& t : band) {
            sb[t.pair] += t.before;
            sa[t.pair] += t.after;
            ++sn[t.pair];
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

void count_filled_and_green(BakeResult& res, int threads) {
    BakeReport& rep = res.report;
    const int T = res.atlas_mask.height;
    if (res.atlas_mask.width != T) {  // not an atlas of the bake (T × T): one band
        for (std::size_t i = 0; i < res.atlas_mask.data.size(); ++i) {
            if (!res.atlas_mask.data[i]) continue;
            if (!res.seen_mask.data[i]) ++rep.filled_texels;
            const std::uint8_t* c = &res.texture.data[i * 3];
            if (int(c[1]) > std::max(int(c[0]), int(c[2])) + 8) ++rep.green_texels;
        }
        return;
    }
    const std::int64_t bands = band_count(T);
    std::vector<std::uint64_t> filled(static_cast<std::size_t>(bands), 0), green(static_cast<std::size_t>(bands), 0);
    parallel_for(bands, threads, [&](std::int64_t b) {
        std::size_t i0 = 0, i1 = 0;
        band_range(b, T, i0, i1);
        for (std::size_t i = i0; i < i1; ++i) {
            if (!res.atlas_mask.data[i]) continue;
            if (!res.seen_mask.data[i]) ++filled[static_cast<std::size_t>(b)];
            const std::uint8_t* c = &res.texture.data[i * 3];
            if (int(c[1]) > std::max(int(c[0]), int(c[2])) + 8) ++green[static_cast<std::size_t>(b)];
        }
    });
    for (std::size_t b = 0; b < filled.size(); ++b) {
        rep.filled_texels += filled[b];
        rep.green_texels += green[b];
    }
}

}  // namespace bake
}  // namespace facetex
