// Baking a texture atlas from calibrated photos (facetex/texture.hpp, SPEC.md §6.3–6.8): the two chains of
// steps. prepare_bake samples the photos into a BakeCache (bake_prepare.cpp); finish_bake decides gains
// (bake_gains.cpp), which views each texel takes (bake_assign.cpp, seam_mrf.cpp), blends them and fills
// the holes (bake_fuse.cpp), and measures the result (bake_report.cpp). bake_internal.hpp declares the steps.
// Every loop writes only its own row's outputs; sums are in fixed order; the result never depends on threads.
#include "bake_internal.hpp"

#include "facetex/progress.hpp"

#include <algorithm>

namespace facetex {

namespace {

// Progress units of the "bake" stage (SPEC.md §6.12): the texel rows count one each; the atlas, each view
// and the gains count as T/16 rows each, about what they cost.
std::int64_t bake_step_units(int T) { return std::max<std::int64_t>(1, T / 16); }

}  // namespace

std::vector<std::string> bake_progress_stages(const BakeOptions& o) {
    if (!o.thesis && o.assign == ViewAssign::best_view && o.seam_rule == SeamRule::mrf) return {"bake", "seams", "blend"};
    return {"bake", "blend"};
}

void BakeCacheDeleter::operator()(BakeCache* c) const { delete c; }

Result<BakeCachePtr> prepare_bake(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& o) {
    using namespace bake;
    if (Status st = check_bake_inputs(mesh, views, o); !st) return st.error();
    const std::int64_t step = bake_step_units(o.texture_size);
    if (o.progress) o.progress->begin("bake", (step * static_cast<std::int64_t>(views.size() + 2)) + o.texture_size);
    auto atlas = rasterize_atlas(mesh, o.texture_size, o.threads);  // A. §6.3
    if (!atlas) return atlas.error();
    progress_advance(o.progress, step);
    const double depth_tol = o.depth_tolerance * bounding_box_diagonal(mesh);
    std::vector<ViewData> vd;  // B. per view: z-buffer, usable-pixel distance, photo (§6.4–6.5)
    for (std::size_t v = 0; v < views.size(); ++v) {
        auto d = prepare_view(mesh, views[v], v, o, depth_tol);
        if (!d) return d.error();
        vd.push_back(std::move(*d));
        progress_advance(o.progress, step);
    }
    TexelSamples ts = sample_texels(mesh, *atlas, vd, o, depth_tol);  // C. per texel and view (§6.4–6.5)
    vd.clear();
    BakeCachePtr cache(new BakeCache);
    if (o.delight == DelightMode::automatic) {  // D. de-lighting (§6.17), in place on the samples
        DelightOutput dl = delight_samples(mesh, *atlas, o.texture_size, views.size(), ts.samples, o.reference_view, o.threads);
        cache->delight = std::move(dl.report);
        cache->view_shading = std::move(dl.view_shading);
        cache->shading = std::move(dl.shading);
    }
    cache->mesh = &mesh;
    for (const BakeView& v : views) cache->names.push_back(v.name);
    cache->prepared = o;
    cache->prepared.progress = nullptr;  // the cache outlives the job's Progress (the viewer re-bakes from it)
    cache->T = o.texture_size;
    cache->NV = views.size();
    cache->texels = static_cast<std::size_t>(o.texture_size) * static_cast<std::size_t>(o.texture_size);
    cache->texel_tri = std::move(atlas->texel_tri);
    cache->samples = std::move(ts.samples);
    cache->visible = std::move(ts.visible);
    cache->near_split = std::move(ts.near_split);
    cache->flows = std::move(ts.flows);
    return cache;
}

namespace bake {

// The sampling options are those prepare_bake ran with (texture.hpp: texture_size, kernel, registration,
// footprint_weight, grazing_cos, cos_power,
// feather_px, matte_min, depth_tolerance, thesis); every other option comes from `options`.
BakeOptions fusing_options(const BakeOptions& prepared, const BakeOptions& options) {
    BakeOptions o = options;
    o.texture_size = prepared.texture_size;
    o.kernel = prepared.kernel;
    o.registration = prepared.registration;
    o.footprint_weight = prepared.footprint_weight;
    o.grazing_cos = prepared.grazing_cos;
    o.cos_power = prepared.cos_power;
    o.feather_px = prepared.feather_px;
    o.matte_min = prepared.matte_min;
    o.depth_tolerance = prepared.depth_tolerance;
    o.thesis = prepared.thesis;
    o.delight = prepared.delight;
    // An unseen-view label takes its texels from that view's hole-filled layer; one blend level builds no
    // layers, so there a view may never take a triangle it does not see.
    if (options.blend_levels == 1) o.mrf_unseen_factor = 0;
    return o;
}

}  // namespace bake

Result<BakeResult> finish_bake(const BakeCache& cache, const BakeOptions& options) {
    using namespace bake;
    const BakeOptions o = fusing_options(cache.prepared, options);
    if (Status st = check_manual_gains(o.manual_gains.size(), cache.NV); !st) return st.error();
    BakeResult res;
    BakeReport& rep = res.report;
    measure_coverage(cache, res, o.threads);
    rep.delight = cache.delight;
    res.view_shading = cache.view_shading;
    res.shading = cache.shading;
    if (cache.prepared.registration == ViewRegistration::automatic && !cache.prepared.thesis)
        for (const ViewFlow& f : cache.flows)
            rep.registration.push_back(ViewRegistrationReport{f.a, f.points, f.iterations, f.rms_before, f.rms_after});
    auto gains = solve_view_gains(cache, o);  // D. §6.6
    if (!gains) return gains.error();
    rep.gains = gains->gains;
    const OverlapDeltaE de = overlap_delta_e(cache, gains->applied, o.threads);
    rep.seam_delta_e_before = de.before;
    rep.seam_delta_e_after = de.after;
    progress_advance(o.progress, bake_step_units(cache.T));  // the last units of "bake"
    const std::vector<std::uint16_t> weights = assign_view_weights(cache, o, gains->applied, rep);  // E. §6.7
    if (o.progress) o.progress->begin("blend", 3);
    auto fused = fuse_views(cache, weights, gains->applied, o);  // F. §6.7
    if (!fused) return fused.error();
    res.texture = std::move(fused->texture);
    rep.blend_levels = fused->levels;
    progress_advance(o.progress);
    draw_source_maps(cache, weights, res, o.threads);  // G. figures, seams, holes and gutters (§6.8)
    rep.seams = texel_seams(cache, weights, res.texture, o.threads);
    progress_advance(o.progress);
    fill_holes_and_gutters(res.texture, res.seen_mask, o.gutter_px, o.threads);
    count_filled_and_green(res, o.threads);
    progress_advance(o.progress);
    return res;
}

Result<BakeResult> bake_texture(const Mesh& mesh, const std::vector<BakeView>& views, const BakeOptions& options) {
    auto cache = prepare_bake(mesh, views, options);
    if (!cache) return cache.error();
    return finish_bake(**cache, options);
}

}  // namespace facetex
