// facetex/texture_job.hpp — `facetex texture`: three photos + a face mesh → a textured model, renders,
// figures and a report, written atomically into one output directory (SPEC.md §6).
#pragma once

#include "facetex/common.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/texture.hpp"

#include <functional>
#include <string>
#include <vector>

namespace facetex {

// What finish_bake needs, as the job prepared it (the parametrized mesh, the views after segmentation, the
// job's bake options and the sampled cache). Valid only during TextureJob::on_prepared.
struct PreparedBake {
    const Mesh& mesh;
    const std::vector<BakeView>& views;
    const BakeOptions& options;
    const BakeCache& cache;
};

struct TextureJob {
    std::string mesh_path;                  // OBJ; needs texcoords (its own UV atlas)
    std::vector<std::string> view_names;    // e.g. {"left", "front", "right"}
    std::vector<std::string> photo_paths;   // one per view, all the same size
    std::vector<std::string> matte_paths;   // empty, or one per view (given mattes skip segmentation)
    std::string cameras_path;               // camera JSON (facetex format or captures' cameras.json)
    std::string align = "none";             // "none" (cameras_path), "landmarks" (landmarks_path), "silhouette"
    double fovy_deg = 30.0;                 // --align silhouette: the cameras' vertical field of view
    bool search_fov = false;                // --align silhouette: search it too, starting at fovy_deg
    std::string landmarks_path;             // {"views": {"left": [{"vertex": ID, "x": X, "y": Y}, ...], ...}}
    std::string truth_dir;                  // optional: truth_cameras.json + truth_*.png + truth_mask_*.png
    std::string truth_texture_path;         // optional: ground-truth texture for the upper bound
    std::string out_dir;                    // replaced whole, by the rules of io.hpp OutputDir
    bool force = false;                     // --force: an OUTDIR facetex may not replace is moved aside
    BakeOptions bake;
    std::string method = "pinhole";         // "pinhole" (cameras) or "thesis" (the thesis' projection)
    std::string config_path;                // thesis parameters (JSON, SPEC.md §6.4); optional
    std::string uv = "mesh";                // "mesh" (the OBJ's texcoords) or "cylindrical"
    std::string gain_reference;             // view whose gain is 1 ("" = "front" when present, "none")
    bool despill = true;                    // despill photos before sampling (segmentation path)
    int turntable = 8;                      // novel views in renders/ (0 = none)
    int render_size = 512;                  // turntable render size
    bool figures = true;
    int threads = 0;
    // Optional: called after prepare_bake, before anything is written. Returning false stops the job there
    // (OUTDIR untouched; run_texture_job returns Json null). `facetex view` re-bakes from exactly these inputs.
    std::function<bool(const PreparedBake&)> on_prepared;
};

// Runs the job; on success OUTDIR holds model.obj, model.mtl, texture.png, renders/, figures/, report.json
// (and the marker .facetex, io.hpp) and the report is returned. OUTDIR is checked before any work (io.hpp
// OutputDir::check: a directory holding files facetex did not write is refused unless job.force). On any
// error nothing is left in OUTDIR (an existing OUTDIR is untouched). `outcome`, when given, receives what
// replacing OUTDIR did (old directory moved aside, entries carried over, leftovers removed).
Result<Json> run_texture_job(const TextureJob& job, OutputDirOutcome* outcome = nullptr);

// The job's inputs and options as JSON (report.json "job"; src/job/texture_job_json.cpp): every TextureJob field
// except on_prepared, out_dir and force (where and how it is written, not what), relative paths made absolute against the current directory, so the job can be run
// again from any directory (`facetex view OUTDIR`). texture_job_from_json reads it back (errors carry
// file:line:col); texture_job_from_json(texture_job_to_json(j)) runs the same bake as j.
Json texture_job_to_json(const TextureJob& job);
Result<TextureJob> texture_job_from_json(const Json& doc, const std::string& file);

}  // namespace facetex
