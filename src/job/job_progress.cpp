// The texturing job's progress plan and units (job_progress.hpp, SPEC.md §6.12).
#include "job_progress.hpp"

#include <algorithm>

namespace facetex::job_steps {

std::vector<std::string> job_progress_plan(const TextureJob& job) {
    std::vector<std::string> plan = {"load", "segment"};
    if (job.align == AlignMode::silhouette) plan.push_back("align");
    if (deform_mode(job) == DeformMode::warp) plan.push_back("warp");
    // The bake's options as bake_views sets them, as far as its stages depend on them.
    BakeOptions bo = job.bake;
    const ThesisBake thesis;
    if (job.method == ProjectionMethod::thesis) bo.thesis = &thesis;
    for (const std::string& s : bake_progress_stages(bo)) plan.push_back(s);
    plan.push_back("renders");
    if (!job.truth_dir.empty()) plan.push_back("truth");
    if (job.figures != FigureMode::none) plan.push_back("figures");
    return plan;
}

std::unique_ptr<Progress> make_job_progress(const TextureJob& job) {
    if (!job.on_progress) return nullptr;
    return std::make_unique<Progress>(job_progress_plan(job), job.on_progress);
}

std::int64_t align_progress_units(const TextureJob& job, std::size_t views) {
    SilhouetteOptions so;  // the units depend on halvings_per_level only, which the job leaves as it is
    const std::int64_t searches = job.search_fov ? 2 : 1;
    return std::max<std::int64_t>(1, searches * static_cast<std::int64_t>(views) * silhouette_progress_units(so));
}


std::int64_t truth_progress_units(const TruthInputs& truth) { return truth.texture.texels.empty() ? 1 : 4; }


}  // namespace facetex::job_steps
