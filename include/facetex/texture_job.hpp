// facetex/texture_job.hpp — `facetex texture`: three photos + a face mesh → a textured model, renders,
// figures and a report, written atomically into one output directory (SPEC.md §6).
#pragma once

#include "facetex/common.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/progress.hpp"
#include "facetex/texture.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace facetex {

// ---- the job's modes: parsed once where the job is read (the CLI, texture_job_from_json), written back as
// the same words by texture_job_to_json and report.json. parse_*() returns nullopt for any other word (the
// caller words the error: a usage error in the CLI, file:line:col in the JSON reader).

// --align: where the cameras come from (SPEC.md §6.2).
enum class AlignMode {
    none,        // "none": given, --cameras C.json (the default)
    landmarks,   // "landmarks": fitted per photo to >= 6 2D-3D landmarks, --landmarks L.json (SPEC.md §3.3)
    silhouette,  // "silhouette": per photo the orbit camera whose mesh silhouette matches its matte
};
const char* to_string(AlignMode m);
std::optional<AlignMode> parse_align_mode(const std::string& word);

// --focal: the focal length of --align landmarks (SPEC.md §3.3).
enum class FocalMode {
    shared,    // "shared": one focal length for every photo, bounded to the plausible range (the default)
    per_view,  // "per-view": each photo its own, unbounded (the fit before shared focal lengths)
};
const char* to_string(FocalMode m);
std::optional<FocalMode> parse_focal_mode(const std::string& word);

// --deform: how the template is brought onto the person in the photos (SPEC.md §6.15). The default (TextureJob
// deform unset) is mesh when there are pins (--align landmarks), else none.
enum class DeformMode {
    none,  // "none": the template as it is, the rigid camera fit only
    mesh,  // "mesh": the template's vertices fitted to the pins (src/fit/, SPEC.md §6.15); bake on the fitted shape
    warp,  // "warp": each photo warped onto the template's projection (the thesis' 2D thin-plate spline)
};
const char* to_string(DeformMode m);
std::optional<DeformMode> parse_deform_mode(const std::string& word);

// What a fitted camera outside the plausible limits (SPEC.md §3.7) does to the job.
enum class CameraChecks {
    error,  // "error": the job fails, naming the view and the figure, nothing written (the default)
    warn,   // "warn": (--force) the job goes on; each failure is a warning in report.json and on stderr
};
const char* to_string(CameraChecks m);
std::optional<CameraChecks> parse_camera_checks(const std::string& word);

// --method: how a texel finds its photo pixel.
enum class ProjectionMethod {
    pinhole,  // "pinhole": through the cameras (the default)
    thesis,   // "thesis": the thesis' split into three parts and its projection (SPEC.md §3.1)
};
const char* to_string(ProjectionMethod m);
std::optional<ProjectionMethod> parse_projection_method(const std::string& word);

// --uv: the atlas the texture is baked into.
enum class UvAtlas {
    mesh,         // "mesh": the OBJ's own texture coordinates (the default)
    cylindrical,  // "cylindrical": a cylindrical unwrap (SPEC.md §3.4)
    charts,       // "charts": the thesis' three planar charts packed in one atlas
};
const char* to_string(UvAtlas m);
std::optional<UvAtlas> parse_uv_atlas(const std::string& word);

// --figures: which files of figures/ the job writes (SPEC.md §6.10).
enum class FigureMode {
    none,   // "none": no figures (--no-figures)
    sheet,  // "sheet": only figures/sheet.png, every figure labelled on it
    all,    // "all": each figure as figures/NAME.png, and the sheet (the default)
};
const char* to_string(FigureMode m);
std::optional<FigureMode> parse_figure_mode(const std::string& word);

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
    AlignMode align = AlignMode::none;      // none (cameras_path), landmarks (landmarks_path), silhouette
    FocalMode focal = FocalMode::shared;    // --align landmarks: --focal shared|per-view
    std::optional<DeformMode> deform;       // --deform; unset: mesh with --align landmarks, else none
    double contour_weight = 0.1;            // --contour-weight: --deform mesh's contour term λ_c (0 = off, §6.15)
    CameraChecks camera_checks = CameraChecks::error;  // after every camera fit; --force: warn
    double fovy_deg = 30.0;                 // --align silhouette: the cameras' vertical field of view
    bool search_fov = false;                // --align silhouette: search it too, starting at fovy_deg
    std::string landmarks_path;             // {"views": {"left": [{"vertex": ID, "x": X, "y": Y}, ...], ...}}
    std::string mesh_landmarks_path;        // optional: the mesh's ibug68 landmark map (landmarks.hpp); with
                                            // --assign best-view --seam mrf its face core is kept in one view
    std::string truth_dir;                  // optional: truth_cameras.json + truth_*.png + truth_mask_*.png
    std::string truth_texture_path;         // optional: ground-truth texture for the upper bound
    std::string out_dir;                    // replaced whole, by the rules of io.hpp OutputDir
    bool force = false;                     // --force: an OUTDIR facetex may not replace is moved aside
    BakeOptions bake;
    ProjectionMethod method = ProjectionMethod::pinhole;
    std::string config_path;                // thesis parameters (JSON, SPEC.md §6.4); optional
    UvAtlas uv = UvAtlas::mesh;
    // Not a mode but a view name: the view whose gain is 1 ("" = "front" when present; "none" = no view).
    std::string gain_reference;
    bool despill = true;                    // despill photos before sampling (segmentation path)
    int turntable = 8;                      // novel views in renders/ (0 = none)
    int render_size = 512;                  // turntable render size
    FigureMode figures = FigureMode::all;
    int threads = 0;
    // Optional: called after prepare_bake, before anything is written. Returning false stops the job there
    // (OUTDIR untouched; run_texture_job returns Json null). `facetex view` re-bakes from exactly these inputs.
    std::function<bool(const PreparedBake&)> on_prepared;
    // Optional: the job's progress (progress.hpp, SPEC.md §6.12): its stages "load", "segment", "align"
    // (silhouette), "bake", "seams" (best-view MRF), "blend", "renders", "truth" (truth_dir), "figures"
    // (figures), the events of each in order, one at a time, from whichever thread completed the work.
    // Never changes an output byte; empty = no events (nothing is counted).
    ProgressCallback on_progress;
};

// Runs the job; on success OUTDIR holds model.obj, model.mtl, model.glb, texture.png, renders/, figures/,
// report.json (and the marker .facetex, io.hpp) and the report is returned. OUTDIR is checked before any work (io.hpp
// OutputDir::check: a directory holding files facetex did not write is refused unless job.force). On any
// error nothing is left in OUTDIR (an existing OUTDIR is untouched). `outcome`, when given, receives what
// replacing OUTDIR did (old directory moved aside, entries carried over, leftovers removed).
Result<Json> run_texture_job(const TextureJob& job, OutputDirOutcome* outcome = nullptr);

// The job's inputs and options as JSON (report.json "job"; src/job/texture_job_json.cpp), the modes by the
// words of to_string() above: every TextureJob field except on_prepared, on_progress, out_dir and force (where and how it
// is written, not what) and threads (speed only); relative paths made absolute against the current directory,
// so the job can be run again from any directory (`facetex view OUTDIR`: a landmark or silhouette job fits its
// cameras again, to the same bytes). texture_job_from_json reads it back (errors carry file:line:col; members
// left out keep TextureJob's defaults, so a record written before "align" existed reads as align none);
// texture_job_from_json(texture_job_to_json(j)) runs the same bake as j.
Json texture_job_to_json(const TextureJob& job);
Result<TextureJob> texture_job_from_json(const Json& doc, const std::string& file);

}  // namespace facetex
