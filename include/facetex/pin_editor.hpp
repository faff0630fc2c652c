// facetex/pin_editor.hpp — the pin editor of `facetex view` (key 'e', or --pins FILE): a photo with the
// template's projected vertices over it, where a click pins the nearest visible template vertex to the photo
// pixel under the pointer, a drag moves a pin, 'x' removes one and 'w' saves the pin file — the landmarks
// `facetex texture --align landmarks --landmarks FILE` fits its cameras to (SPEC.md §6.13).
//
// Everything here is headless and deterministic: the window (tools/viewer/) only forwards events in window
// pixels and blits render()'s frame. Tests drive the same functions.
//
// The pin file (project.hpp landmarks_from_json): {"views": {"left": [{"vertex": ID, "x": X, "y": Y}, ...], ...}},
// X, Y continuous photo pixels (y down, pixel centres at +0.5). The editor places vertex pins only; entries
// with a "name" member (named points, {"name": "ibug_31", "x": .., "y": ..}) and views or root members it has
// no photo for are kept unchanged, in their file order, and written back on save.
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#include <glm/vec2.hpp>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace facetex {

// Snap and pick radius in WINDOW pixels (kPinRadiusPx / display scale in photo pixels).
constexpr double kPinRadiusPx = 10.0;
// Pin coordinates are multiples of 1/kPinQuantum photo pixel: x = ⌊16·x + 0.5⌋ / 16 (short, exact decimals).
constexpr int kPinQuantum = 16;
// Undo keeps this many steps.
constexpr std::size_t kPinUndoDepth = 256;

// ---- geometry: what a view's camera sees of the template's vertices --------------------------------------

// Per mesh position (index = vertex id):
//   pixel   = the projected photo position: clip = proj·(view·[p 1]) in binary64 (the matrices and p widened,
//             sums left to right), px = ((x/w + 1)·0.5)·W, py = ((1 − y/w)·0.5)·H; (NaN, NaN) when w ≤ 0;
//   visible = 1 when the vertex is used by a triangle, w > 0, (px, py) ∈ [0, W) × [0, H), and the view's
//             z-buffer (coverage_render_params: no culling, W × H) holds at pixel (⌊px⌋, ⌊py⌋) a triangle that
//             has the vertex as a corner, or another whose eye distance B/(2d − 1 + A) (A = proj[2][2],
//             B = proj[3][2], d the stored depth) is ≥ w − tol, tol = 0.004 × the mesh's bounding-box diagonal
//             (the bake's visibility rule, SPEC.md §6.4, applied to a vertex).
struct PinViewGeometry {
    int width = 0, height = 0;
    std::vector<glm::dvec2> pixel;
    std::vector<std::uint8_t> visible;
};
Result<PinViewGeometry> pin_view_geometry(const Mesh& mesh, const Camera& cam, int threads);

// The snapping rule: the visible vertex v minimising d² = (px_v − x)² + (py_v − y)² (binary64,
// (dx·dx) + (dy·dy)) among those with d² ≤ radius²; ties to the lowest id; kNoIndex when there is none.
Index pin_snap(const PinViewGeometry& g, double x, double y, double radius);

// ---- the pin file --------------------------------------------------------------------------------------

struct VertexPin {
    Index vertex = 0;
    double x = 0.0, y = 0.0;
};
struct PinFileView {
    std::string name;
    std::vector<VertexPin> pins;  // the vertex pins, in file order, then as placed
    std::vector<Json> kept;       // entries with a "name" member, unchanged, in file order
};
struct PinFile {
    std::vector<PinFileView> views;                   // file order, then views pinned first in the editor
    std::vector<std::pair<std::string, Json>> other;  // root members other than "views", unchanged
};

// Reads a pin file. Vertex entries are checked as landmarks_from_json checks them (vertex a non-negative
// integer, x and y finite, nothing else) and further: vertex < vertex_count, each vertex at most once per view.
// Errors at FILE:LINE:COL with the view and the entry named, e.g.
//   "pins: view 'left' point 2: vertex 9999 out of range (the mesh has 1234 vertices)".
Result<PinFile> pin_file_from_json(const Json& doc, const std::string& file, std::size_t vertex_count);
Result<PinFile> load_pin_file(const std::string& path, std::size_t vertex_count);
// The bytes saved: {"views": {NAME: [vertex pins {"vertex", "x", "y"} in order, then the kept entries]}, then
// the other root members}, Json::dump (2-space indent, shortest round-trip numbers), a final newline.
std::string pin_file_json(const PinFile& f);

// ---- the display mapping -------------------------------------------------------------------------------

// A photo of pw × ph shown in a window of w × h whose bottom `band` rows hold the status text: scale
// s = min(w / pw, (h − band) / ph), offset ox = (w − s·pw)·0.5, oy = ((h − band) − s·ph)·0.5 (binary64). Window
// pixel (X, Y) (row 0 = top) shows photo pixel (⌊((X + 0.5) − ox) / s⌋, ⌊((Y + 0.5) − oy) / s⌋) when that is
// inside the photo; a photo point (x, y) is drawn at window pixel (⌊ox + s·x⌋, ⌊oy + s·y⌋).
struct PinDisplay {
    double scale = 1.0, ox = 0.0, oy = 0.0;
    int pw = 0, ph = 0;
    // The photo point of window pixel (X, Y)'s centre, quantised to 1/kPinQuantum; `inside` = in [0, pw) × [0, ph)
    // before quantising.
    glm::dvec2 photo_point(int X, int Y, bool* inside = nullptr) const;
    // The window pixel drawing photo point p.
    std::pair<int, int> window_pixel(const glm::dvec2& p) const;
};
PinDisplay pin_display(int pw, int ph, int w, int h, int band);
// The status band's height for a window w × h (two text lines: message, status): the rows not used for the photo.
int pin_band_height(int w, int h);

// ---- the editor ----------------------------------------------------------------------------------------

struct PinPhoto {
    std::string name;  // view name: the pin file's key
    Image photo;       // 8-bit RGB or RGBA, camera.width × camera.height
    Camera camera;     // the view's current camera (the job's, or a --cameras file's)
};

// What an editor event requires of the caller (the values of viewer.hpp's ViewerEffect).
enum PinEffect : unsigned {
    kPinNone = 0,
    kPinRedraw = 1,
    kPinSaved = 4,  // a save was attempted: message() says how it went
};

class PinEditor {
public:
    // Projects the mesh into each photo (pin_view_geometry), then reads `path` when it exists (else starts
    // empty, or from `start_from` when that is given and exists); saves go to `path`. Errors: a photo whose
    // size differs from its camera's, the pin file's errors.
    static Result<std::unique_ptr<PinEditor>> open(const Mesh& mesh, std::vector<PinPhoto> photos, std::string path,
                                                   int threads, const std::string& start_from = "");

    // Keys (pin mode; (x, y) = the pointer in window pixels):
    //   '1' '2' '3'  the left / middle / right view ("left", "front", "right" by name, else by order of three)
    //   Tab (9)      the next view (job order, cyclic)
    //   'x', Delete (127), Backspace (8)  remove the pin nearest the pointer within kPinRadiusPx (ties: lowest vertex id)
    //   'u'          undo the last change (place, move, remove)
    //   'v'          the projected vertices shown / hidden
    //   'w', 's'     save the pin file (atomically)
    // Other keys: kPinNone.
    unsigned key(int k, int x, int y);
    // Left button. Press: the pin of this view nearest the pointer within the radius is grabbed (ties: lowest
    // vertex id); else the snapped vertex (pin_snap at the pointer's photo point, radius kPinRadiusPx / s) gets a
    // pin at that point (its existing pin in this view moves there), grabbed. Nothing outside the photo.
    // Motion with a pin grabbed, and release elsewhere than the press, move it to the pointer's photo point
    // (clamped to [0, pw] × [0, ph]); release drops it.
    unsigned press(int x, int y);
    unsigned motion(int x, int y);
    unsigned release(int x, int y);

    // The window size events are mapped with (render() sets it too). Default 800 × 800.
    void set_window(int w, int h);
    PinDisplay display() const;

    // Photo (nearest) with the visible vertices as dots, the file's named points as grey '+' with their names,
    // each pin as a square with its vertex id and a line to where its vertex projects now, on kViewerBackground; the band rows are left background (the session
    // draws its status there).
    Status render(Framebuffer& fb, int w, int h);
    // "pins | left (1/3) | 6 pins here, 18 in all | saved" (or "modified", "not saved yet").
    std::string status_line() const;

    Status save();
    const std::string& message() const { return message_; }
    const std::string& path() const { return path_; }
    const PinFile& file() const { return file_; }
    // This editor view's vertex pins (empty when it has none).
    const std::vector<VertexPin>& pins(int view) const;
    int view() const { return view_; }
    void select_view(int v);
    int view_count() const { return static_cast<int>(photos_.size()); }
    const PinPhoto& photo(int v) const { return photos_[static_cast<std::size_t>(v)]; }
    const PinViewGeometry& geometry(int v) const { return geometry_[static_cast<std::size_t>(v)]; }
    bool modified() const { return modified_; }
    bool grabbing() const { return grabbed_ != kNoIndex; }
    bool show_vertices() const { return show_vertices_; }

private:
    PinEditor(std::vector<PinPhoto> photos, std::string path);
    std::vector<VertexPin>& pins_mut(int view);  // creates the file view on first use
    int file_view(int view) const;                // index into file_.views, -1 when absent
    int nearest_pin(int view, const glm::dvec2& p, double radius) const;
    void push_undo();

    std::vector<PinPhoto> photos_;
    std::vector<PinViewGeometry> geometry_;
    std::string path_;
    PinFile file_;
    int view_ = 0;
    int win_w_ = 800, win_h_ = 800;
    Index grabbed_ = kNoIndex;  // vertex of the grabbed pin (in view_)
    int press_x_ = 0, press_y_ = 0;
    bool moved_ = false;
    bool modified_ = false, saved_once_ = false, show_vertices_ = true;
    std::vector<PinFile> undo_;
    std::string message_;
};

}  // namespace facetex
