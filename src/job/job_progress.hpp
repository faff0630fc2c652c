// The texturing job's progress plan (SPEC.md §6.12): which stages run_texture_job reports, in order, and
// how many units each stage of the job's own counts. The bake's stages and units are the bake's
// (texture.hpp bake_progress_stages), the silhouette search's its own (silhouette_progress_units).
#pragma once

#include "job_steps.hpp"

#include "facetex/progress.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace facetex::job_steps {

// "load", "segment", "align" (--align silhouette), the bake's stages, "renders", "truth" (job.truth_dir
// given), "figures" (job.figures).
std::vector<std::string> job_progress_plan(const TextureJob& job);
// The job's Progress over job_progress_plan, calling job.on_progress; null when job.on_progress is empty.
std::unique_ptr<Progress> make_job_progress(const TextureJob& job);

// "load": the mesh; the photos and cameras; the truth inputs.
constexpr std::int64_t kLoadUnits = 3;
// "align": one silhouette search per view, twice with job.search_fov (the field of view first).
std::int64_t align_progress_units(const TextureJob& job, std::size_t views);
// "truth": the result's renders; with a ground-truth texture also its renders, the upper bound's bake and
// its renders.
std::int64_t truth_progress_units(const TruthInputs& truth);
// "renders" and "figures" are begun by write_outputs and write_figures themselves, with one unit per task of
// their task lists (and one for the sheet): counted where the tasks are made, never a second time.

}  // namespace facetex::job_steps
