// facetex/viewer.hpp — the interactive viewer's logic without a window (`facetex view`; the thesis' "button
// controller", figure 5.3): a textured model drawn by the facetex CPU rasterizer, per-part illumination
// gains changed by keys, the texture re-blended from the job's own sampled photos (finish_bake on the cache
// of run_texture_job), and a save that writes OUTDIR/gains.json and OUTDIR/texture.png.
//
// Exactness: the session is opened inside run_texture_job (TextureJob::on_prepared), so it bakes from the
// very mesh, views, options and cache `facetex texture` uses; a saved texture.png is the bytes
// `facetex texture <the job's options> --gains-file OUTDIR/gains.json` writes.
//
// Key 'e' switches to the pin editor (pin_editor.hpp, SPEC.md §6.13) on the job's photos and cameras: the
// session forwards keys and the mouse to it and draws its frame with the same status band.
//
// The window front end (tools/viewer/, optional) only translates events into the functions below and blits
// ViewerSession::render()'s RGBA8 frame (row 0 = top) to the screen; every shown pixel comes from here.
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/pin_editor.hpp"
#include "facetex/raster.hpp"
#include "facetex/texture.hpp"
#include "facetex/texture_job.hpp"

#include <functional>
#include <future>
#include <memory>
#include <string>
#include <vector>

namespace facetex {

// Gains move in steps of exactly 1/32 (≈ 3 % of the neutral gain), so every gain the keys reach is a
// dyadic rational printed exactly in gains.json: '+' sets g = (round(32·g) + 1) / 32, '-' sets
// g = (round(32·g) − 1) / 32 (round half away from zero), clamped to [kGainMin, kGainMax] (those of
// `facetex texture --gain`).
constexpr int kGainStepsPerUnit = 32;
constexpr double kGainMin = 1.0 / 32.0;
constexpr double kGainMax = 16.0;

// The viewer's state: what the keys and the mouse change. Pure data.
struct ViewerState {
    std::vector<std::string> view_names;  // the job's views, in job order
    std::vector<double> gains;            // manual multiplier per view (1 = as baked automatically)
    bool automatic = true;                // automatic gain compensation (GainMode) under the manual gains
    int part = 1;                         // selected part: 0 = left, 1 = middle (view "front"), 2 = right
    bool blend = true;                    // display: the job's multi-band blend (false = 1 level, no bands)
    bool source_map = false;              // display: the source-view map instead of the texture
    bool shading = false;                 // display ('l'): the atlas with the light left in (de-lighting applied)
    bool wireframe = false;               // display: mesh edges over the model
    double yaw_deg = 0.0;                 // orbit camera (camera.hpp orbit_eye), yaw 0 = facing the face
    double pitch_deg = 0.0;               // clamped to ±85
    double zoom = 1.0;                    // distance = framing distance / zoom; 0.25..8
    bool pin_mode = false;                // 'e': the pin editor (pin_editor.hpp) instead of the model
    bool quit = false;
};

// What a key or mouse event requires of the caller.
enum ViewerEffect : unsigned {
    kViewerNone = 0,
    kViewerRedraw = 1,   // re-render the frame (camera or display toggle changed)
    kViewerRebake = 2,   // gains, automatic or blend changed: finish_bake again, then redraw
    kViewerSave = 4,     // 's': save gains.json and texture.png
    kViewerQuit = 8,     // 'q' or Esc
    kViewerPrint = 16,   // 'p': show (and print) the headless equivalents of the current view
};

// View index (into state.view_names) of a part: "left", "front", "right" by name, else the part number when
// there are exactly three views; -1 when the part has no view.
int viewer_part_view(const ViewerState& s, int part);

// Key bindings (pure: changes `s`, returns the effect bits). '1' '2' '3' select the left/middle/right part;
// '+' '=' raise and '-' '_' lower its gain by one step; 'a' toggles automatic gains; '0' resets every manual
// gain to 1; 'b' toggles blending; 'm' the source-view map; 'w' the wireframe; 's' save; 'p' print the
// headless equivalents; 'q' or Esc (27) quit. Other keys: kViewerNone.
unsigned viewer_key(ViewerState& s, int key);
// Mouse drag by (dx, dy) window pixels (x right, y down): yaw −= 0.5°·dx, pitch += 0.5°·dy (clamped).
unsigned viewer_drag(ViewerState& s, int dx, int dy);
// Mouse wheel: steps > 0 zoom in (zoom × 1.125 per step), < 0 out, clamped to [0.25, 8].
unsigned viewer_wheel(ViewerState& s, int steps);

// The headless equivalent of a state's gains: the BakeOptions `facetex texture --gains-file` bakes with.
BakeOptions viewer_bake_options(const BakeOptions& job, const ViewerState& s, bool for_display);

// gains.json: {"gains": {"left": G, "front": G, "right": G}, "automatic": true|false} (view names in job
// order; numbers shortest round-trip). `facetex texture --gains-file` reads exactly this.
std::string viewer_gains_json(const ViewerState& s);
// Reads a gains.json into s.gains / s.automatic (views not named keep their gain). Errors at line:col.
Status viewer_load_gains(const std::string& path, ViewerState& s);

// The camera of a w×h frame: orbit_camera around the mesh's bounding box at the state's yaw and pitch,
// fovy 30°; at zoom 1 orbit_camera's own distance (bounding radius / sin 15°), else that divided by zoom,
// computed in the same operation order. So the model pixels equal those of viewer_render_command().
Camera viewer_camera(const Mesh& mesh, const ViewerState& s, int w, int h);
// "facetex render OUTDIR/model.obj --texture OUTDIR/texture.png --camera yaw=Y,pitch=P[,dist=D] --size WxH
// --background 40,44,52,255 [--wireframe] -o view.png": the headless equivalent of the model part of a frame
// (numbers shortest round-trip). Equal pixels once texture.png holds the shown texture (after 's').
std::string viewer_render_command(const Mesh& mesh, const ViewerState& s, const std::string& out_dir, int w, int h);

// The status line drawn at the bottom of every frame, e.g.
// "part 1 left | gains left 1.0625 front 1 right 1 | auto on | blend on | 61.2 fps".
std::string viewer_status_line(const ViewerState& s, double fps);

// A viewer on one prepared job. Not thread-safe: one thread calls everything; the re-bake runs on a
// background thread (finish_bake on the read-only cache) so frames keep coming while it works.
class ViewerSession {
public:
    // `out_dir` receives gains.json and texture.png on save. The initial state should come from
    // viewer_initial_state(). Bakes once (synchronously) before returning.
    ViewerSession(const PreparedBake& prepared, std::string out_dir, ViewerState initial, int threads);
    ~ViewerSession();
    ViewerSession(const ViewerSession&) = delete;
    ViewerSession& operator=(const ViewerSession&) = delete;

    // The status of the constructor's bake (and of the last finished re-bake).
    const Status& status() const { return status_; }
    const ViewerState& state() const { return state_; }
    ViewerState& state() { return state_; }

    // Applies a key through viewer_key and performs its effect: re-bake starts (asynchronously), save waits
    // for the pending bake and writes. Returns the effect bits. A failed save leaves the files as they were
    // and is reported by message() and the return Status of save().
    // 'e' switches between the model and the pin editor (when one is open, open_pins); in the pin editor keys
    // go to PinEditor::key with the pointer (x, y) in window pixels, except 'e' and 'q' / Esc (quit); its save
    // returns kViewerSave (landmarks saved, or not: message()).
    unsigned key(int k, int x = -1, int y = -1);
    // The left mouse button (down or up) and pointer motion, window pixels: in the model an orbit drag
    // (viewer_drag by the motion since the last event while the button is down); in the pin editor
    // PinEditor::press / release / motion.
    unsigned mouse(bool down, int x, int y);
    unsigned motion(int x, int y);

    // Opens the pin editor on these photos (PinEditor::open); pin_mode: start in it.
    Status open_pins(std::vector<PinPhoto> photos, std::string path, const std::string& start_from, bool pin_mode);
    PinEditor* pins() { return pins_.get(); }
    // Starts a re-bake for the current state (a newer request supersedes an unfinished one's result).
    void request_rebake();
    // True when a finished background bake was taken over (the caller should redraw).
    bool poll();
    // Blocks until no bake is pending (tests, save).
    void wait();
    bool baking() const { return pending_.valid(); }

    // Writes gains.json, then texture.png (the job's blending with the current gains), each atomically.
    Status save();

    // Renders the model at the state's camera into fb (resized to w×h when different), background
    // kViewerBackground, textured unlit (bilinear, repeat: as the job's renders), optional wireframe, then
    // the status line (and the last message) on a dark band at the bottom. fps is only printed.
    Status render(Framebuffer& fb, int w, int h, double fps);
    // Same without the status band (what the texture job's renders would show for this camera).
    Status render_model(Framebuffer& fb, int w, int h);
    // viewer_camera(mesh(), state(), w, h).
    Camera camera(int w, int h) const;
    // The 'p' text: the facetex texture and facetex render commands equivalent to the current view.
    std::string headless_commands(int w, int h) const;

    // The current display bake (texture, source map, report).
    const BakeResult& baked() const { return *shown_; }
    const std::string& message() const { return message_; }
    const Mesh& mesh() const { return prepared_.mesh; }

private:
    struct Job;
    void adopt(BakeResult r, const BakeOptions& used);
    const PreparedBake& prepared_;
    std::string out_dir_;
    ViewerState state_;
    int threads_;
    Status status_;
    std::unique_ptr<BakeResult> shown_;
    BakeOptions shown_options_;
    Texture texture_;      // of shown_->texture
    Texture source_tex_;   // of shown_->source_map
    Texture shaded_tex_;   // shaded_atlas(shown_->texture, shown_->shading); empty when not de-lit
    std::future<Result<BakeResult>> pending_;
    BakeOptions pending_options_;
    bool rebake_again_ = false;
    std::string message_;
    int last_w_ = 800, last_h_ = 800;  // size of the last rendered frame (for 'p')
    Rasterizer raster_;
    std::unique_ptr<PinEditor> pins_;
    bool dragging_ = false;
    int drag_x_ = 0, drag_y_ = 0;
    unsigned pin_effect(unsigned e);  // copies the editor's message
};

constexpr Rgba8 kViewerBackground{40, 44, 52, 255};

// The state a session starts in for a job: gains and automatic from the job (its manual gains, or 1),
// then OUTDIR/gains.json when it exists.
Result<ViewerState> viewer_initial_state(const TextureJob& job, const std::string& out_dir);

// Opens OUTDIR (a `facetex texture` output: its report.json "job" names the inputs), runs the job's
// preparation (segmentation, parametrization, photo sampling) and calls body with a session; nothing is
// written except by the session's save. threads = 0: default_threads(). Returns body's status, or the
// error that prevented opening.
Status with_viewer_session(const std::string& out_dir, int threads, const std::function<Status(ViewerSession&)>& body);

// How `facetex view` opens the pin editor (SPEC.md §6.13).
struct ViewerPinOptions {
    std::string pins_path;     // --pins FILE: read when it exists, saved by 'w'; "" = OUTDIR/landmarks.json
    std::string cameras_path;  // --cameras C: the editor's cameras (by view name, else by order); "" = the job's
};
// with_viewer_session, then the pin editor opened on the job's photos (the files its record names) and its
// cameras (given, fitted from landmarks or from the silhouettes: those of report.json) or `pins.cameras_path`'s.
// The pins start from pins_path (or OUTDIR/landmarks.json) when it exists, else from the job's --landmarks
// file when it aligned with landmarks. With pins.pins_path given the session starts in the editor.
Status with_viewer_session(const std::string& out_dir, int threads, const ViewerPinOptions& pins,
                           const std::function<Status(ViewerSession&)>& body);

// The job recorded in OUTDIR/report.json, with its output directory set to OUTDIR and truth evaluation off.
Result<TextureJob> viewer_job_from_outdir(const std::string& out_dir);

}  // namespace facetex
