// The steps of the texturing job (private to src/job/): run_texture_job (texture_job.cpp) calls them top to
// bottom, each a function from its inputs to its result, the result holding its part of report.json.
//
//   check_job, load_job_mesh, load_photos           job_inputs.cpp
//   set_cameras (given / landmarks / silhouette start), align_silhouettes          job_cameras.cpp
//   load_truth_inputs, evaluate_against_truth       job_truth.cpp
//   segment_views                                   job_segment.cpp
//   warp_views (--deform warp)                      job_warp.cpp
//   fit_template_step (--deform mesh)               job_fit.cpp
//   parametrize (uv atlas, the thesis' parts)       job_parametrize.cpp
//   bake_views (prepare_bake, on_prepared, finish_bake), write_outputs            job_outputs.cpp
//   write_figures                                   job_figures.cpp
//   make_report, finish_report                      job_report.cpp
//
// Errors are returned as they come (the first one wins); nothing reaches OUTDIR before write_outputs, and
// only OutputDir::commit() makes it visible.
#pragma once

#include "facetex/camera.hpp"
#include "facetex/fit.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/raster.hpp"
#include "facetex/texture.hpp"
#include "facetex/texture_job.hpp"
#include "facetex/warp.hpp"

#include <glm/vec3.hpp>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace facetex::job_steps {

// ---- shared helpers (job_inputs.cpp, job_tasks.cpp, texture_job_json.cpp) ----

using Clock = std::chrono::steady_clock;

// report.json "timings": each step's seconds under its key, in the order the steps ran.
struct Timings {
    Json json = Json::object();
    Clock::time_point t0 = Clock::now();
    void start() { t0 = Clock::now(); }
    void stop(const char* key);  // json[key] = seconds since start()
};
double seconds_since(Clock::time_point t0);

Json num(double v);
Json vec_json(const std::vector<double>& v);
// A PSNR as report.json writes it: the number, or "inf" for identical images.
Json psnr_json(const ErrorStats& s);

// The words of the bake's modes in the job record and report.json (texture_job_json.cpp).
const char* assign_word(ViewAssign a);   // "weighted", "best-view"
const char* seam_rule_word(SeamRule r);  // "mrf", "majority"
const char* kernel_word(PhotoKernel k);  // "bilinear", "bicubic", "lanczos3"
std::optional<PhotoKernel> parse_kernel(const std::string& s);
const char* registration_word(ViewRegistration r);  // "auto", "none"
std::optional<ViewRegistration> parse_registration(const std::string& s);
const char* gain_mode_word(GainMode g);  // "automatic", "none"
const char* delight_mode_word(DelightMode m);  // "automatic", "none"

// Runs every task, up to `threads` at once (parallel.hpp's pool; 0 = default_threads()), in list order as
// threads come free, and returns the first failed status in list order: every task runs, so neither the
// outputs nor the error reported depend on the thread count (job_tasks.cpp). Tasks must be independent
// (each writes only its own outputs) and call the library with threads = 1: a parallel loop inside a task
// would start threads of its own. Put the longest tasks first: that is all the order decides.
Status run_tasks(const std::vector<std::function<Status()>>& tasks, int threads);

// The RGB channels of an RGBA image.
Image rgba_to_rgb(const Image& img);
// A fresh transparent framebuffer of the camera's size with the mesh drawn by draw_textured().
Result<Framebuffer> render_textured(const Mesh& mesh, const Texture& tex, const Camera& cam, int threads,
                                    bool wireframe = false);

// ---- 1. inputs (job_inputs.cpp) ----

// The checks that need no file: photos given, one name per photo, a matte per photo or none, an OUTDIR.
Status check_job(const TextureJob& job);
// Whether the job's bake has a face term (--assign best-view --seam mrf, pinhole cameras): only then does
// --mesh-landmarks give the face core (SPEC.md §3.6); otherwise a map serves named pins only.
bool face_core_rule(const TextureJob& job);
// OutputDir's rules for OUTDIR (generator "facetex texture", job.force, outputs written before markers).
OutputDirOptions texture_output_options(const TextureJob& job);
// The mesh; an error when it has no faces.
Result<Mesh> load_job_mesh(const TextureJob& job);
// One view per photo (name, RGB photo); every photo must have the first one's size.
Result<std::vector<BakeView>> load_photos(const TextureJob& job);

// ---- 2. cameras (job_cameras.cpp) ----

struct JobCameras {
    Json alignment;                 // report.json "alignment": "mode" (+ landmarks: "views"; a map: "mesh_landmarks")
    bool map_for_pins = false;      // --align landmarks resolved named pins through --mesh-landmarks
    std::vector<double> file_gain;  // per view: the exposure ("gain") the cameras file states, 0 = none
    // --align landmarks: the fitted pinhole cameras and each view's pins as template points (for job_fit.cpp).
    std::vector<PinholeCamera> pinhole;
    std::vector<std::vector<FitPin>> fit_pins;
};
// Sets views[v].camera: from job.cameras_path (matched by name, else by order), fitted to the landmarks,
// or (silhouette) a placeholder of the photo's size until align_silhouettes. Every camera is checked
// (non-singular matrices, the photo's size).
Result<JobCameras> set_cameras(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views);
// --align silhouette, after segmentation: each view's camera searched against its matte (with
// job.search_fov first the shared field of view); appends "fovy_per_photo_search" and "views" to alignment.
// progress: begins "align" (job_progress.hpp align_progress_units).
Status align_silhouettes(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views, Json& alignment,
                         Progress* progress);

// ---- template fit (job_fit.cpp) ----

// --deform as the job runs it: job.deform, or (unset) mesh with --align landmarks, else none.
DeformMode deform_mode(const TextureJob& job);

struct JobFit {
    DeformMode mode = DeformMode::none;
    Json json;                                // report.json "deform" (null with none)
    Mesh fitted;                              // mesh: the template with the fitted positions (same UVs, triangles)
    TemplateFit fit;                          // mesh: the fit's figures
    std::vector<PinholeCamera> start;         // mesh: the rigid fit's cameras, per view
    std::vector<std::vector<FitPin>> pins;    // mesh: per view, the pins fitted
};
// --deform mesh: the template fitted to the pins (fit_template, SPEC.md §6.15) and views[v].camera set to the
// refined cameras (camera_from_pinhole around the fitted shape's bounding sphere). none, warp: nothing (the
// mode returned; warp is job_warp.cpp's). Error: mesh without pins ("--deform mesh needs pins: --align
// landmarks --landmarks L.json").
Result<JobFit> fit_template_step(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views,
                                 const JobCameras& cameras);

// ---- truth (job_truth.cpp) ----

struct TruthView {
    std::string name, file, mask;
    double yaw = 0.0;
    Camera camera;
};
struct TruthInputs {
    std::vector<TruthView> views;  // job.truth_dir's truth_cameras.json (empty: no truth)
    Texture texture;               // job.truth_texture_path (empty texels: none)
};
Result<TruthInputs> load_truth_inputs(const TextureJob& job);

// ---- 3. segmentation (job_segment.cpp) ----

struct Segmentation {
    Json json;                     // report.json "segmentation"
    std::vector<Image> cutouts;    // per view: the RGBA cut-out (empty with given mattes)
    std::vector<Image> originals;  // per view: the photo as loaded when the despilled one replaced it, else empty
};
// Sets views[v].matte (given or keyed) and, with despill, views[v].photo = the cut-out's RGB.
// progress: one unit per view of the current stage ("segment").
Result<Segmentation> segment_views(const TextureJob& job, std::vector<BakeView>& views, Progress* progress);

// ---- --deform warp (job_warp.cpp) ----

// Replaces each view's photo and matte by its warp (facetex/warp.hpp warp_photo, SPEC.md §6.16): control points
// the view's pins (resolved as the camera fit resolves them) at their template points' projection through the
// view's camera, pulled to their photo pixels, and the matte's contour anchors. Returns report.json "warp".
// Errors: no pins (--align landmarks), a singular spline (the view named). One task per view (run_tasks).
// progress: begins "warp", one unit per view warped (job_progress.hpp).
// The mesh's silhouette through the camera (its coverage, §5; 255 = covered, 0 = not), at the camera's size.
Result<Image> mesh_silhouette(const Mesh& mesh, const Camera& camera, int threads);
// |matte ∩ silhouette| / |matte ∪ silhouette| over the pixels (matte ≥ 128, silhouette ≠ 0; integer counts,
// one division); 1 when both are empty. How well the photo's outline sits on the mesh's (report only).
double silhouette_iou(const Image& matte, const Image& sil);

struct JobWarp {
    Json json;                                   // report.json "warp"
    std::vector<Image> before;                   // per view: the photo before the warp
    std::vector<PhotoWarpResult> views;          // per view: the warp (grid empty when not warped)
    std::vector<std::vector<glm::dvec2>> template_px, photo_px;  // per view: the pins' two positions
    // Per view: the template's silhouette through the camera (255 = covered) and the matte before the warp,
    // for the matte figure and report.json's silhouette_iou_before / _after.
    std::vector<Image> silhouette, matte_before;
};
Result<JobWarp> warp_views(const TextureJob& job, const Mesh& mesh, std::vector<BakeView>& views,
                           Progress* progress);
// --figures all: figures/warp_<view>.png per view (the photo before the warp, the warp's image of a 32 px grid
// of the template's frame in yellow, each pin's template position green joined to its photo pixel red) and
// figures/warp_matte_<view>.png (the matte before | after the warp against the template's silhouette: white
// both, red the template only, cyan the matte only); appends their names to warp.json "figures".
// Measurement only: no other output depends on them.
Status write_warp_figures(const OutputDir& stage, const std::vector<BakeView>& views, JobWarp& warp);

// ---- 4. parametrization (job_parametrize.cpp) ----

struct Parametrization {
    Json json;          // report.json "parametrization"
    Mesh source_mesh;   // the mesh with its own UVs (the ground-truth texture's), before any unwrap
    ThesisBake thesis;  // --method thesis / --uv charts: the parts, their views and affine maps
};
// The atlas (mesh UVs, cylindrical unwrap or the thesis' charts: mesh's texcoords replaced) and, with
// --method thesis, each part's map into its photo (given by job.config_path or fitted to the cameras).
Result<Parametrization> parametrize(const TextureJob& job, Mesh& mesh, const std::vector<BakeView>& views);

// ---- 5. bake and outputs (job_outputs.cpp) ----

struct JobBake {
    BakeOptions options;   // job.bake with threads, the gain reference view and (thesis) the parts
    BakeCachePtr cache;
    BakeResult result;
    bool stopped = false;  // job.on_prepared returned false: nothing baked, nothing to write
};
// prepare_bake, job.on_prepared, finish_bake. `thesis` must outlive the result (options.thesis points to it).
// progress: the bake's stages (bake_progress_stages); the result's options carry no Progress.
Result<JobBake> bake_views(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                           const ThesisBake& thesis, Progress* progress);

struct Outputs {
    Texture texture;            // the baked texture, as the renders sample it
    Json renders;               // report.json "renders"
    glm::vec3 bmin{0.0f}, bmax{0.0f};  // the mesh's binary32 bounding box (turntable and novel-view cameras)
};
// Stages OUTDIR and writes texture.png, model.obj + model.mtl, model.glb and renders/ (each camera, the turntable),
// each file a task of its own (run_tasks). progress: begins the "renders" stage, one unit per task.
// With `fitted` (--deform mesh): fitted.obj too (the fitted positions, mesh's UVs and triangles, the same
// material), and each camera's render is of the fitted shape (what the photo saw); model.obj, model.glb and
// the turntable are `mesh`, the template.
Result<Outputs> write_outputs(const TextureJob& job, OutputDir& stage, const Mesh& mesh,
                              const std::vector<BakeView>& views, const BakeResult& baked, Progress* progress,
                              const Mesh* fitted = nullptr);

// ---- 6. truth evaluation (job_truth.cpp) ----

// report.json "truth" (null without truth views): PSNR of the result's renders against the truth views and,
// with a ground-truth texture, of that texture and of the upper bound (ideal photos, the same bake).
Result<Json> evaluate_against_truth(const TextureJob& job, const TruthInputs& truth, const Mesh& mesh,
                                    const Mesh& source_mesh, const Texture& texture,
                                    const std::vector<BakeView>& views, const BakeOptions& options,
                                    Progress* progress,  // "truth" units (job_progress.hpp)
                                    // --deform mesh: the baked (fitted) shape, with the atlas and with its own
                                    // UVs; the upper bound's ideal photos are of it, baked on it (null: mesh)
                                    const Mesh* shape = nullptr, const Mesh* shape_source = nullptr);

// ---- 7. figures (job_figures.cpp) ----

// figures/*.png (FigureMode::all) and figures/sheet.png (all, sheet; nothing with none), as parallel tasks
// (run_tasks); report.json "figures". `mesh` is the baked shape (the fitted one with --deform mesh); with
// fit.mode == mesh the template fit's figures too (pins before/after, fitted shape beside the template, the
// texture on `template_mesh` from a novel view).
Result<Json> write_figures(const TextureJob& job, const OutputDir& stage, const Mesh& mesh,
                           const std::vector<BakeView>& views, const Segmentation& seg,
                           const Parametrization& param, const JobBake& bake, const Outputs& out,
                           Progress* progress,  // begins "figures": one unit per figure task and the sheet
                           const JobFit* fit = nullptr, const Mesh* template_mesh = nullptr);

// ---- 8. report (job_report.cpp) ----

// report.json up to "figures", members in their fixed order.
Json make_report(const TextureJob& job, const Mesh& mesh, const std::vector<BakeView>& views,
                 const JobCameras& cameras, const Segmentation& seg, const Parametrization& param,
                 const JobBake& bake, const Json& truth, const Outputs& out, const Json& figures,
                 const Json& deform = Json::null());  // "deform" after "alignment" when not null
// Adds "timings" (with total_s since t_start) and "peak_rss_bytes".
void finish_report(Json& report, Timings& timings, Clock::time_point t_start);

}  // namespace facetex::job_steps
