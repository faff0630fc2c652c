// Fusing the views into the texture (SPEC.md §6.7–6.8): the per-view layers (gain-corrected, holes
// pushed-pulled) and their blend, then the holes and gutters of the result.
#include "bake_internal.hpp"

#include "facetex/parallel.hpp"
#include "facetex/prefault.hpp"

namespace facetex {
namespace bake {

namespace {

// Weighted views with exact cameras need no band splitting (their weights are already smooth; measured
// best on captures/lps_flat); one view per triangle leaves hard seams that multi-band blending hides.
// 0 = blend_multiband's default for the texture size.
int blend_level_count(const BakeOptions& o) {
    return o.blend_levels != 0 ? o.blend_levels : (o.assign == ViewAssign::weighted && !o.thesis ? 1 : 0);
}

// One level is a per-texel weighted mean, computed directly: texel = (Σ w_v·c_v + W/2) / W with
// c_v = apply_gain(sample, q_v) and W = Σ w_v (integers, exact). Black where W = 0.
Image weighted_mean(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                    const std::vector<LayerGain>& applied, int threads) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    Image texture;
    texture.width = T;
    texture.height = T;
    texture.channels = 3;
    assign_prefaulted(texture.data, static_cast<std::size_t>(T) * static_cast<std::size_t>(T) * 3, std::uint8_t(0),
                      threads);  // prefault.hpp
    parallel_for(T, threads, [&](std::int64_t row) {
        const std::size_t r0 = static_cast<std::size_t>(row) * static_cast<std::size_t>(T);
        for (std::size_t i = r0; i < r0 + static_cast<std::size_t>(T); ++i) {
            std::uint64_t W = 0, acc[3] = {0, 0, 0};
            for (std::size_t v = 0; v < NV; ++v) {
                const std::uint64_t w = weights[i * NV + v];
                if (!w) continue;
                const Sample& sm = cache.samples[i * NV + v];
                for (int k = 0; k < 3; ++k)
                    acc[k] += w * apply_gain(sm.rgb[k], applied[v].q[static_cast<std::size_t>(k)]);
                W += w;
            }
            if (!W) continue;
            for (int k = 0; k < 3; ++k) texture.data[i * 3 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>((acc[k] + W / 2) / W);
        }
    });
    return texture;
}

// View v's layer: its gain-corrected samples, push-pull filled elsewhere; and its weights as a 16-bit mask.
struct ViewLayer {
    Image image;
    ImageT<std::uint16_t> mask;
};
ViewLayer view_layer(const BakeCache& cache, const std::vector<std::uint16_t>& weights, const LayerGain& gain,
                     std::size_t v, int threads) {
    const int T = cache.T;
    const std::size_t NV = cache.NV;
    Image L(T, T, 3), valid(T, T, 1);
    ImageT<std::uint16_t> M(T, T, 1);
    for (std::size_t i = 0; i < cache.texels; ++i) {
        const Sample& sm = cache.samples[i * NV + v];
        M.data[i] = weights[i * NV + v];  // also where the layer is hole-filled (unseen-view labels)
        if (!sm.w) continue;
        for (int k = 0; k < 3; ++k) L.data[i * 3 + static_cast<std::size_t>(k)] = apply_gain(sm.rgb[k], gain.q[static_cast<std::size_t>(k)]);
        valid.data[i] = 255;
    }
    // Low bands of a layer reach beyond where it has data: fill those texels smoothly so they do not
    // bleed black into the blend.
    push_pull_fill(L, valid, threads);
    return ViewLayer{std::move(L), std::move(M)};
}

Result<FusedTexture> blend_view_layers(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                       const std::vector<LayerGain>& applied, int levels, int threads) {
    const std::size_t NV = cache.NV;
    std::vector<ViewLayer> layers;
    layers.reserve(NV);
    for (std::size_t v = 0; v < NV; ++v) layers.push_back(view_layer(cache, weights, applied[v], v, threads));
    std::vector<BlendLayer> bl(NV);
    for (std::size_t v = 0; v < NV; ++v) {
        bl[v].image = layers[v].image.view();
        bl[v].mask16 = layers[v].mask.view();
    }
    BlendOptions bo;
    bo.levels = levels;
    bo.threads = threads;
    auto blended = blend_multiband(bl, bo);
    if (!blended) return blended.error();
    FusedTexture out;
    out.levels = blended->levels;
    out.texture = std::move(blended->image);
    return out;
}

}  // namespace

Result<FusedTexture> fuse_views(const BakeCache& cache, const std::vector<std::uint16_t>& weights,
                                const std::vector<LayerGain>& applied, const BakeOptions& o) {
    const int levels = blend_level_count(o);
    if (levels != 1) return blend_view_layers(cache, weights, applied, levels, o.threads);
    FusedTexture out;
    out.texture = weighted_mean(cache, weights, applied, o.threads);
    out.levels = 1;
    return out;
}

void fill_holes_and_gutters(Image& texture, const Image& seen_mask, int gutter_px, int threads) {
    const int T = seen_mask.height;
    const std::size_t W = static_cast<std::size_t>(seen_mask.width);
    Image filled = seen_mask;
    parallel_for(T, threads, [&](std::int64_t row) {
        for (std::size_t i = static_cast<std::size_t>(row) * W; i < static_cast<std::size_t>(row + 1) * W; ++i)
            if (!filled.data[i]) texture.data[i * 3] = texture.data[i * 3 + 1] = texture.data[i * 3 + 2] = 0;
    });
    dilate_gutter(texture, filled, gutter_px, threads);
    push_pull_fill(texture, filled, threads);
}

}  // namespace bake
}  // namespace facetex
