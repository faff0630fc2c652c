// The texturing job (facetex/texture_job.hpp): OUTDIR and inputs validated first, everything written into a
// staging directory, which replaces OUTDIR only when complete (io.hpp OutputDir). run_texture_job is the
// pipeline, one named step per stage (job_steps.hpp); the steps live in the job_*.cpp files beside it.
#include "facetex/texture_job.hpp"

#include "job_progress.hpp"
#include "job_steps.hpp"

namespace facetex {

using namespace job_steps;

Result<Json> run_texture_job(const TextureJob& job, OutputDirOutcome* outcome) {
    const auto t_start = Clock::now();
    Timings timings;
    if (Status s = check_job(job); !s) return s.error();
    OutputDir stage(job.out_dir, texture_output_options(job));
    // OUTDIR first, before any work: refused, nothing is read. A job with on_prepared (the viewer) may
    // write nothing; commit() inspects OUTDIR again in any case.
    if (!job.on_prepared)
        if (Status s = stage.check(); !s) return s.error();

    // Progress (job_progress.hpp): stage boundaries here, units inside the steps; null without on_progress.
    const std::unique_ptr<Progress> progress_owner = make_job_progress(job);
    Progress* const progress = progress_owner.get();

    // ---- inputs (all validated before anything is written) ----
    timings.start();
    if (progress) progress->begin("load", kLoadUnits);
    auto mesh = load_job_mesh(job);
    if (!mesh) return mesh.error();
    progress_advance(progress);
    timings.stop("load_mesh_s");
    timings.start();
    auto views = load_photos(job);
    if (!views) return views.error();
    auto cameras = set_cameras(job, *mesh, *views);
    if (!cameras) return cameras.error();
    progress_advance(progress);
    auto truth = load_truth_inputs(job);
    if (!truth) return truth.error();
    progress_advance(progress);
    timings.stop("load_photos_s");

    // ---- 1. segmentation, then (--align silhouette) the cameras from the mattes ----
    timings.start();
    auto seg = segment_views(job, *views, progress);
    if (!seg) return seg.error();
    timings.stop("segment_s");
    if (job.align == AlignMode::silhouette) {
        timings.start();
        if (Status s = align_silhouettes(job, *mesh, *views, cameras->alignment, progress); !s) return s.error();
        timings.stop("align_s");
    }

    // ---- 1b. (--deform mesh) the template fitted to the pins, the cameras refined with it ----
    timings.start();
    auto fit = fit_template_step(job, *mesh, *views, *cameras);
    if (!fit) return fit.error();
    const bool fitted = fit->mode == DeformMode::mesh;
    if (fitted) timings.stop("fit_s");
    // The bake's shape: the fitted template, else the template itself.
    Mesh& shape = fitted ? fit->fitted : *mesh;

    // ---- 1c. (--deform warp) the photos and mattes warped onto the template's projection ----
    JobWarp warp;
    const bool warped = fit->mode == DeformMode::warp;
    if (warped) {
        timings.start();
        auto w = warp_views(job, *mesh, *views, progress);
        if (!w) return w.error();
        warp = std::move(*w);
        timings.stop("warp_s");
    }

    // ---- 2. parametrization: the mesh's UVs, a cylindrical unwrap or charts; cameras or the thesis' ----
    timings.start();
    auto param = parametrize(job, shape, *views);
    if (!param) return param.error();
    timings.stop("parametrize_s");
    // --deform mesh: the template carries the atlas the fitted shape was baked into (same triangles).
    if (fitted) {
        std::vector<glm::vec3> own = mesh->positions;
        *mesh = shape;
        mesh->positions = std::move(own);
    }

    // ---- 3-8. bake ----
    timings.start();
    auto bake = bake_views(job, shape, *views, param->thesis, progress);
    if (!bake) return bake.error();
    if (bake->stopped) return Json::null();
    timings.stop("bake_s");

    // ---- outputs into the staging directory, truth evaluation, figures ----
    timings.start();
    auto out = write_outputs(job, stage, *mesh, *views, bake->result, progress, fitted ? &shape : nullptr);
    if (!out) return out.error();
    timings.stop("renders_s");
    timings.start();
    if (progress && progress->planned("truth")) progress->begin("truth", truth_progress_units(*truth));
    // --deform mesh: the truth (the template's renders) is compared with the template; the fitted shape
    // with its own UVs is param's source mesh, the template's is the same with the template's positions.
    Mesh template_source;
    if (fitted) {
        template_source = param->source_mesh;
        template_source.positions = mesh->positions;
    }
    auto truth_json = evaluate_against_truth(job, *truth, *mesh, fitted ? template_source : param->source_mesh,
                                             out->texture, *views, bake->options, progress,
                                             fitted ? &shape : nullptr, fitted ? &param->source_mesh : nullptr);
    if (!truth_json) return truth_json.error();
    timings.stop("truth_s");
    timings.start();
    auto figures = write_figures(job, stage, shape, *views, *seg, *param, *bake, *out, progress,
                                 fitted ? &*fit : nullptr, fitted ? &*mesh : nullptr);
    if (!figures) return figures.error();
    if (warped && job.figures == FigureMode::all)
        if (Status s = write_warp_figures(stage, *views, warp); !s) return s.error();
    timings.stop("figures_s");

    // ---- report, then OUTDIR replaced by the staging directory ----
    Json rep = make_report(job, *mesh, *views, *cameras, *seg, *param, *bake, *truth_json, *out, *figures, fit->json);
    if (warped) rep.set("warp", warp.json);
    finish_report(rep, timings, t_start);
    if (Status s = write_file_atomic(stage.path("report.json"), rep.dump() + "\n"); !s) return s.error();
    if (Status s = stage.commit(); !s) return s.error();
    if (progress) progress->end();
    if (outcome) *outcome = stage.outcome();
    return rep;
}

}  // namespace facetex
