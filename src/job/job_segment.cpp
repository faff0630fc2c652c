// The job's segmentation (job_steps.hpp, SPEC.md §2.5, §6.1): each photo's matte given or keyed, and the
// despilled cut-out sampled instead of the photo.
#include "job_steps.hpp"

#include "facetex/progress.hpp"
#include "facetex/segment.hpp"

#include <algorithm>

namespace facetex::job_steps {

namespace {

// One view: its matte (and cut-out, and the photo it replaces); its report.json "segmentation" entry.
Result<Json> segment_view(const TextureJob& job, std::size_t v, BakeView& view, Image& cutout, Image& original) {
    Json sj = Json::object();
    sj.set("view", Json::string(view.name));
    if (!job.matte_paths.empty()) {
        auto m = load_image(job.matte_paths[v], 1);
        if (!m) return m.error();
        if (m->width != view.photo.width || m->height != view.photo.height)
            return Error(job.matte_paths[v], "matte size differs from its photo");
        view.matte = std::move(*m);
        sj.set("matte", Json::string("given: " + job.matte_paths[v]));
        return sj;
    }
    SegmentOptions so;
    so.despill = job.despill;
    so.threads = job.threads;
    auto s = segment_green_screen(view.photo.view(), so);
    if (!s) return Error(job.photo_paths[v], s.error().message);
    view.matte = std::move(s->matte);
    if (job.despill && !s->cutout.empty()) {
        // Sample the despilled colours (the cut-out's RGB) so no key colour reaches the texture.
        original = std::move(view.photo);
        view.photo = rgba_to_rgb(s->cutout);
    }
    cutout = std::move(s->cutout);
    const SegmentReport& r = s->report;
    Json key = Json::array();
    for (int k = 0; k < 3; ++k) key.push(num(r.key[static_cast<std::size_t>(k)]));
    sj.set("key_rgb", key);
    sj.set("method", Json::string(to_string(r.method)));
    sj.set("measure", Json::string(to_string(r.measure)));
    sj.set("threshold", num(r.threshold));
    sj.set("foreground_fraction", num(r.foreground_fraction));
    sj.set("components", num(r.components));
    return sj;
}

}  // namespace

Result<Segmentation> segment_views(const TextureJob& job, std::vector<BakeView>& views, Progress* progress) {
    const std::size_t NV = views.size();
    Segmentation out;
    out.json = Json::array();
    out.cutouts.resize(NV);
    out.originals.resize(NV);
    if (progress) progress->begin("segment", std::max<std::int64_t>(1, static_cast<std::int64_t>(NV)));
    for (std::size_t v = 0; v < NV; ++v) {
        auto sj = segment_view(job, v, views[v], out.cutouts[v], out.originals[v]);
        if (!sj) return sj.error();
        out.json.push(*sj);
        progress_advance(progress);
    }
    return out;
}

}  // namespace facetex::job_steps
