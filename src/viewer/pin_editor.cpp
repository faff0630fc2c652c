// The pin editor (facetex/pin_editor.hpp, SPEC.md §6.13): vertex visibility from the rasterizer's z-buffer,
// the snapping rule, the pin file that keeps what it does not edit, the display mapping, and the events.
#include "facetex/pin_editor.hpp"

#include "facetex/io.hpp"
#include "facetex/texture.hpp"
#include "facetex/viewer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sys/stat.h>

namespace facetex {

// ---- geometry -------------------------------------------------------------------------------------------

Result<PinViewGeometry> pin_view_geometry(const Mesh& mesh, const Camera& cam, int threads) {
    PinViewGeometry g;
    g.width = cam.width;
    g.height = cam.height;
    const std::size_t n = mesh.positions.size();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    g.pixel.assign(n, glm::dvec2(nan, nan));
    g.visible.assign(n, 0);
    if (cam.width < 1 || cam.height < 1) return Error("pins: camera \"" + cam.name + "\" has no size");
    Framebuffer fb(cam.width, cam.height);
    Rasterizer raster;
    if (Status st = raster.draw(mesh, coverage_render_params(cam, threads), fb); !st) return st.error();

    // Vertices no triangle uses are never visible (nothing to pin on); a used one is tested against the
    // triangle its pixel holds (is it one of its corners?) or that triangle's depth.
    std::vector<std::uint8_t> used(n, 0);
    for (const Triangle& t : mesh.triangles)
        for (Index k : t.p)
            if (k < n) used[k] = 1;
    glm::dvec3 bmin(1e300), bmax(-1e300);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, glm::dvec3(p));
        bmax = glm::max(bmax, glm::dvec3(p));
    }
    const glm::dvec3 ext = bmax - bmin;
    const double tol = 0.004 * std::sqrt(((ext.x * ext.x) + (ext.y * ext.y)) + (ext.z * ext.z));
    const glm::dmat4 V(cam.view), P(cam.proj);
    auto mul = [](const glm::dmat4& m, const glm::dvec4& v) {
        glm::dvec4 r;
        for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * v.x) + (m[1][k] * v.y)) + (m[2][k] * v.z)) + (m[3][k] * v.w);
        return r;
    };
    const int W = cam.width, H = cam.height;
    for (std::size_t v = 0; v < n; ++v) {
        const glm::dvec4 c = mul(P, mul(V, glm::dvec4(glm::dvec3(mesh.positions[v]), 1.0)));
        if (!(c.w > 0.0)) continue;
        const double px = (((c.x / c.w) + 1.0) * 0.5) * W;
        const double py = ((1.0 - (c.y / c.w)) * 0.5) * H;
        g.pixel[v] = glm::dvec2(px, py);
        if (!used[v] || !(px >= 0.0 && py >= 0.0 && px < W && py < H)) continue;
        const std::size_t pi = static_cast<std::size_t>(static_cast<int>(py)) * W + static_cast<std::size_t>(static_cast<int>(px));
        const std::uint32_t seen = fb.triangle_id[pi];
        if (seen == kNoIndex) continue;
        const Triangle& t = mesh.triangles[seen];
        bool vis = t.p[0] == v || t.p[1] == v || t.p[2] == v;
        if (!vis) {
            const double zn = (2.0 * static_cast<double>(fb.depth[pi])) - 1.0;
            const double zb = P[3][2] / (zn + P[2][2]);
            vis = c.w <= zb + tol;
        }
        g.visible[v] = vis ? 1 : 0;
    }
    return g;
}

Index pin_snap(const PinViewGeometry& g, double x, double y, double radius) {
    Index best = kNoIndex;
    double best_d2 = radius * radius;
    for (std::size_t v = 0; v < g.visible.size(); ++v) {
        if (!g.visible[v]) continue;
        const double dx = g.pixel[v].x - x, dy = g.pixel[v].y - y;
        const double d2 = (dx * dx) + (dy * dy);
        // ascending ids: only a strictly smaller distance replaces the best (ties keep the lower id)
        if (d2 < best_d2 || (best == kNoIndex && d2 == best_d2)) {
            best = static_cast<Index>(v);
            best_d2 = d2;
        }
    }
    return best;
}

// ---- the pin file ---------------------------------------------------------------------------------------

namespace {

Error at(const std::string& file, const Json& j, const std::string& msg) { return Error(file, j.line, j.column, msg); }

}  // namespace

Result<PinFile> pin_file_from_json(const Json& doc, const std::string& file, std::size_t vertex_count) {
    if (!doc.is_object()) return at(file, doc, "pins: expected an object with \"views\"");
    PinFile out;
    const Json* views = nullptr;
    for (const auto& [key, v] : doc.members()) {
        if (key == "views") views = &v;
        else out.other.emplace_back(key, v);
    }
    if (!views) return Error(file, doc.line, doc.column, "pins: missing \"views\"");
    if (!views->is_object()) return at(file, *views, "pins: \"views\" must be an object");
    for (const auto& [name, arr] : views->members()) {
        if (!arr.is_array()) return at(file, arr, "pins: view '" + name + "': expected an array of points");
        PinFileView fv;
        fv.name = name;
        for (std::size_t i = 0; i < arr.size(); ++i) {
            const Json& pt = arr[i];
            const std::string where = "pins: view '" + name + "' point " + std::to_string(i);
            if (!pt.is_object()) return at(file, pt, where + ": expected {\"vertex\", \"x\", \"y\"}");
            if (pt.find("name")) {
                fv.kept.push_back(pt);  // a named point: not the editor's to check or change
                continue;
            }
            VertexPin p;
            bool hv = false, hx = false, hy = false;
            for (const auto& [k, v] : pt.members()) {
                if (k == "vertex") {
                    const double d = v.is_number() ? v.as_number() : -1.0;
                    if (!(d >= 0.0 && d < 4294967295.0) || d != std::floor(d))
                        return at(file, v, where + ": vertex must be a non-negative integer id");
                    if (d >= static_cast<double>(vertex_count))
                        return at(file, v, where + ": vertex " + json_number(d) + " out of range (the mesh has " +
                                               std::to_string(vertex_count) + " vertices)");
                    p.vertex = static_cast<Index>(d);
                    hv = true;
                } else if (k == "x" || k == "y") {
                    if (!v.is_number() || !std::isfinite(v.as_number()))
                        return at(file, v, where + ": " + k + ": expected a finite number");
                    (k == "x" ? p.x : p.y) = v.as_number();
                    (k == "x" ? hx : hy) = true;
                } else {
                    return at(file, v, where + ": unknown member '" + k + "' (expected vertex, x, y)");
                }
            }
            if (!hv || !hx || !hy) return at(file, pt, where + ": needs vertex, x and y");
            for (std::size_t e = 0; e < fv.pins.size(); ++e)
                if (fv.pins[e].vertex == p.vertex)
                    return at(file, pt, where + ": vertex " + std::to_string(p.vertex) + " is pinned twice in this view");
            fv.pins.push_back(p);
        }
        out.views.push_back(std::move(fv));
    }
    return out;
}

Result<PinFile> load_pin_file(const std::string& path, std::size_t vertex_count) {
    auto doc = load_json(path);
    if (!doc) return doc.error();
    return pin_file_from_json(*doc, path, vertex_count);
}

std::string pin_file_json(const PinFile& f) {
    Json views = Json::object();
    for (const PinFileView& fv : f.views) {
        Json arr = Json::array();
        for (const VertexPin& p : fv.pins) {
            Json e = Json::object();
            e.set("vertex", Json::number(static_cast<double>(p.vertex)));
            e.set("x", Json::number(p.x));
            e.set("y", Json::number(p.y));
            arr.push(std::move(e));
        }
        for (const Json& k : fv.kept) arr.push(k);
        views.set(fv.name, std::move(arr));
    }
    Json doc = Json::object();
    doc.set("views", std::move(views));
    for (const auto& [k, v] : f.other) doc.set(k, v);
    return doc.dump() + "\n";
}

// ---- display mapping ------------------------------------------------------------------------------------

PinDisplay pin_display(int pw, int ph, int w, int h, int band) {
    PinDisplay d;
    d.pw = pw;
    d.ph = ph;
    const double ah = std::max(1, h - band);
    d.scale = std::min(static_cast<double>(w) / pw, ah / ph);
    d.ox = (static_cast<double>(w) - (d.scale * pw)) * 0.5;
    d.oy = (ah - (d.scale * ph)) * 0.5;
    return d;
}

int pin_band_height(int w, int h) {
    const int scale = w >= 640 ? 2 : 1;
    const int line_h = text_height("X", scale) + 4 * scale;
    return std::min(h, 2 * line_h + 4);
}

glm::dvec2 PinDisplay::photo_point(int X, int Y, bool* inside) const {
    const double x = ((X + 0.5) - ox) / scale, y = ((Y + 0.5) - oy) / scale;
    if (inside) *inside = x >= 0.0 && y >= 0.0 && x < pw && y < ph;
    auto q = [](double v, int lim) {
        const double r = std::floor((v * kPinQuantum) + 0.5) / kPinQuantum;
        return std::min(static_cast<double>(lim), std::max(0.0, r));
    };
    return glm::dvec2(q(x, pw), q(y, ph));
}

std::pair<int, int> PinDisplay::window_pixel(const glm::dvec2& p) const {
    // far outside any window (a vertex just in front of the camera plane): clamped so the cast is defined
    auto px = [](double v) { return static_cast<int>(std::floor(std::min(1e9, std::max(-1e9, v)))); };
    return {px(ox + (scale * p.x)), px(oy + (scale * p.y))};
}

// ---- the editor -----------------------------------------------------------------------------------------

PinEditor::PinEditor(std::vector<PinPhoto> photos, std::string path)
    : photos_(std::move(photos)), path_(std::move(path)) {}

Result<std::unique_ptr<PinEditor>> PinEditor::open(const Mesh& mesh, std::vector<PinPhoto> photos, std::string path,
                                                   int threads, const std::string& start_from) {
    if (photos.empty()) return Error(path, "pins: no photos to pin");
    for (const PinPhoto& p : photos)
        if (p.photo.width != p.camera.width || p.photo.height != p.camera.height)
            return Error("pins: view \"" + p.name + "\": the photo is " + std::to_string(p.photo.width) + "x" +
                         std::to_string(p.photo.height) + " but its camera is " + std::to_string(p.camera.width) +
                         "x" + std::to_string(p.camera.height));
    std::unique_ptr<PinEditor> e(new PinEditor(std::move(photos), std::move(path)));
    for (const PinPhoto& p : e->photos_) {
        auto g = pin_view_geometry(mesh, p.camera, threads);
        if (!g) return g.error();
        e->geometry_.push_back(std::move(*g));
    }
    struct stat st {};
    std::string from;
    if (::stat(e->path_.c_str(), &st) == 0) from = e->path_;
    else if (!start_from.empty() && ::stat(start_from.c_str(), &st) == 0) from = start_from;
    if (!from.empty()) {
        auto f = load_pin_file(from, mesh.positions.size());
        if (!f) return f.error();
        e->file_ = std::move(*f);
        e->saved_once_ = from == e->path_;
        e->message_ = "pins from " + from;
    } else {
        e->message_ = "no pins yet (" + e->path_ + ")";
    }
    return e;
}

int PinEditor::file_view(int view) const {
    const std::string& name = photos_[static_cast<std::size_t>(view)].name;
    for (std::size_t i = 0; i < file_.views.size(); ++i)
        if (file_.views[i].name == name) return static_cast<int>(i);
    return -1;
}

const std::vector<VertexPin>& PinEditor::pins(int view) const {
    static const std::vector<VertexPin> none;
    const int i = file_view(view);
    return i < 0 ? none : file_.views[static_cast<std::size_t>(i)].pins;
}

std::vector<VertexPin>& PinEditor::pins_mut(int view) {
    int i = file_view(view);
    if (i < 0) {
        PinFileView fv;
        fv.name = photos_[static_cast<std::size_t>(view)].name;
        file_.views.push_back(std::move(fv));
        i = static_cast<int>(file_.views.size()) - 1;
    }
    return file_.views[static_cast<std::size_t>(i)].pins;
}

int PinEditor::nearest_pin(int view, const glm::dvec2& p, double radius) const {
    const auto& ps = pins(view);
    int best = -1;
    double best_d2 = radius * radius;
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const double dx = ps[i].x - p.x, dy = ps[i].y - p.y;
        const double d2 = (dx * dx) + (dy * dy);
        if (d2 > best_d2) continue;
        if (best < 0 || d2 < best_d2 || ps[i].vertex < ps[static_cast<std::size_t>(best)].vertex) {
            best = static_cast<int>(i);
            best_d2 = d2;
        }
    }
    return best;
}

void PinEditor::push_undo() {
    if (undo_.size() == kPinUndoDepth) undo_.erase(undo_.begin());
    undo_.push_back(file_);
}

void PinEditor::select_view(int v) {
    if (v < 0 || v >= view_count() || v == view_) return;
    view_ = v;
    grabbed_ = kNoIndex;
}

void PinEditor::set_window(int w, int h) {
    win_w_ = std::max(1, w);
    win_h_ = std::max(1, h);
}

PinDisplay PinEditor::display() const {
    const PinPhoto& p = photos_[static_cast<std::size_t>(view_)];
    return pin_display(p.photo.width, p.photo.height, win_w_, win_h_, pin_band_height(win_w_, win_h_));
}

unsigned PinEditor::key(int k, int x, int y) {
    switch (k) {
    case '1': case '2': case '3': {
        ViewerState names;
        for (const PinPhoto& p : photos_) names.view_names.push_back(p.name);
        const int v = viewer_part_view(names, k - '1');
        if (v < 0) {
            message_ = "no view for part " + std::string(1, static_cast<char>(k));
            return kPinRedraw;
        }
        select_view(v);
        return kPinRedraw;
    }
    case 9:
        select_view((view_ + 1) % view_count());
        return kPinRedraw;
    case 'x': case 127: case 8: {
        const PinDisplay d = display();
        const int i = nearest_pin(view_, d.photo_point(x, y), kPinRadiusPx / d.scale);
        if (i < 0) {
            message_ = "no pin within " + json_number(kPinRadiusPx) + " px";
            return kPinRedraw;
        }
        push_undo();
        auto& ps = pins_mut(view_);
        message_ = "removed the pin of vertex " + std::to_string(ps[static_cast<std::size_t>(i)].vertex) + " in " +
                   photos_[static_cast<std::size_t>(view_)].name;
        if (grabbed_ == ps[static_cast<std::size_t>(i)].vertex) grabbed_ = kNoIndex;
        ps.erase(ps.begin() + i);
        modified_ = true;
        return kPinRedraw;
    }
    case 'u':
        if (undo_.empty()) {
            message_ = "nothing to undo";
            return kPinRedraw;
        }
        file_ = std::move(undo_.back());
        undo_.pop_back();
        grabbed_ = kNoIndex;
        modified_ = true;
        message_ = "undone";
        return kPinRedraw;
    case 'v':
        show_vertices_ = !show_vertices_;
        return kPinRedraw;
    case 'w': case 's':
        (void)save();
        return kPinSaved | kPinRedraw;
    default:
        return kPinNone;
    }
}

unsigned PinEditor::press(int x, int y) {
    const PinDisplay d = display();
    bool inside = false;
    const glm::dvec2 p = d.photo_point(x, y, &inside);
    if (!inside) return kPinNone;
    const double radius = kPinRadiusPx / d.scale;
    const std::string& name = photos_[static_cast<std::size_t>(view_)].name;
    press_x_ = x;
    press_y_ = y;
    moved_ = false;
    if (const int i = nearest_pin(view_, p, radius); i >= 0) {
        push_undo();  // dropped at release when the pin did not move
        grabbed_ = pins(view_)[static_cast<std::size_t>(i)].vertex;
        message_ = "vertex " + std::to_string(grabbed_) + " in " + name;
        return kPinRedraw;
    }
    const Index v = pin_snap(geometry_[static_cast<std::size_t>(view_)], p.x, p.y, radius);
    if (v == kNoIndex) {
        message_ = "no visible vertex within " + json_number(kPinRadiusPx) + " px";
        return kPinRedraw;
    }
    push_undo();
    auto& ps = pins_mut(view_);
    auto it = std::find_if(ps.begin(), ps.end(), [&](const VertexPin& q) { return q.vertex == v; });
    if (it == ps.end()) ps.push_back(VertexPin{v, p.x, p.y});
    else *it = VertexPin{v, p.x, p.y};
    grabbed_ = v;
    moved_ = true;  // a change already: kept in the undo history
    modified_ = true;
    message_ = "pinned vertex " + std::to_string(v) + " at " + json_number(p.x) + ", " + json_number(p.y) + " in " + name;
    return kPinRedraw;
}

unsigned PinEditor::motion(int x, int y) {
    if (grabbed_ == kNoIndex) return kPinNone;
    if (x == press_x_ && y == press_y_ && !moved_) return kPinNone;
    const glm::dvec2 p = display().photo_point(x, y);
    auto& ps = pins_mut(view_);
    for (VertexPin& q : ps)
        if (q.vertex == grabbed_) {
            if (q.x == p.x && q.y == p.y) return kPinNone;
            q.x = p.x;
            q.y = p.y;
        }
    moved_ = true;
    modified_ = true;
    message_ = "vertex " + std::to_string(grabbed_) + " at " + json_number(p.x) + ", " + json_number(p.y);
    return kPinRedraw;
}

unsigned PinEditor::release(int x, int y) {
    if (grabbed_ == kNoIndex) return kPinNone;
    if (x != press_x_ || y != press_y_) (void)motion(x, y);
    if (!moved_ && !undo_.empty()) undo_.pop_back();  // a click on a pin changed nothing
    grabbed_ = kNoIndex;
    return kPinRedraw;
}

Status PinEditor::save() {
    Status st = write_file_atomic(path_, pin_file_json(file_));
    if (!st) {
        message_ = "save failed: " + st.error().to_string();
        return st;
    }
    modified_ = false;
    saved_once_ = true;
    std::size_t n = 0;
    for (const PinFileView& fv : file_.views) n += fv.pins.size();
    message_ = "saved " + path_ + " (" + std::to_string(n) + " vertex pins)";
    return Status::success();
}

std::string PinEditor::status_line() const {
    std::size_t all = 0;
    for (const PinFileView& fv : file_.views) all += fv.pins.size();
    return "pins | " + photos_[static_cast<std::size_t>(view_)].name + " (" + std::to_string(view_ + 1) + "/" +
           std::to_string(view_count()) + ") | " + std::to_string(pins(view_).size()) + " pins here, " +
           std::to_string(all) + " in all | " + (modified_ ? "modified" : (saved_once_ ? "saved" : "not saved yet"));
}

namespace {

void put(Image& img, int x, int y, const std::uint8_t c[3]) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::uint8_t* p = img.pixel(x, y);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
    p[3] = 255;
}

// Integer Bresenham from (x0, y0) to (x1, y1), both ends drawn.
void line(Image& img, int x0, int y0, int x1, int y1, const std::uint8_t c[3]) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (int guard = 0; guard < 1 << 16; ++guard) {
        put(img, x0, y0, c);
        if (x0 == x1 && y0 == y1) break;
        const int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            x0 += sx;
        }
        if (e2 <= dx) {
            err += dx;
            y0 += sy;
        }
    }
}

}  // namespace

Status PinEditor::render(Framebuffer& fb, int w, int h) {
    set_window(w, h);
    if (fb.width() != w || fb.height() != h) fb = Framebuffer(w, h, kViewerBackground);
    else fb.clear(kViewerBackground);
    const PinPhoto& ph = photos_[static_cast<std::size_t>(view_)];
    const PinDisplay d = display();
    const int area_h = std::max(1, h - pin_band_height(w, h));
    Image& img = fb.color;
    const int ch = ph.photo.channels;
    for (int Y = 0; Y < area_h; ++Y) {
        const double fy = ((Y + 0.5) - d.oy) / d.scale;
        if (!(fy >= 0.0 && fy < ph.photo.height)) continue;
        const int j = static_cast<int>(fy);
        for (int X = 0; X < w; ++X) {
            const double fx = ((X + 0.5) - d.ox) / d.scale;
            if (!(fx >= 0.0 && fx < ph.photo.width)) continue;
            const std::uint8_t* s = ph.photo.pixel(static_cast<int>(fx), j);
            std::uint8_t* o = img.pixel(X, Y);
            o[0] = s[0];
            o[1] = ch >= 3 ? s[1] : s[0];
            o[2] = ch >= 3 ? s[2] : s[0];
            o[3] = 255;
        }
    }
    const PinViewGeometry& g = geometry_[static_cast<std::size_t>(view_)];
    static const std::uint8_t dot[3] = {60, 200, 255}, pin[3] = {255, 220, 80}, held[3] = {255, 70, 70},
                              ray[3] = {255, 140, 40};
    if (show_vertices_)
        for (std::size_t v = 0; v < g.visible.size(); ++v)
            if (g.visible[v]) {
                const auto [X, Y] = d.window_pixel(g.pixel[v]);
                if (Y < area_h) put(img, X, Y, dot);
            }
    // Named points of the file (kept, not edited): a grey '+' with the name.
    static const std::uint8_t named[3] = {200, 200, 200};
    if (const int fv = file_view(view_); fv >= 0)
        for (const Json& k : file_.views[static_cast<std::size_t>(fv)].kept) {
            const Json *jx = k.find("x"), *jy = k.find("y"), *jn = k.find("name");
            if (!jx || !jy || !jx->is_number() || !jy->is_number() || !std::isfinite(jx->as_number()) ||
                !std::isfinite(jy->as_number()))
                continue;
            const auto [X, Y] = d.window_pixel(glm::dvec2(jx->as_number(), jy->as_number()));
            for (int t = -3; t <= 3; ++t) {
                put(img, X + t, Y, named);
                put(img, X, Y + t, named);
            }
            if (jn && jn->is_string()) draw_text(img, X + 5, Y + 2, jn->as_string(), named, 1);
        }
    for (const VertexPin& p : pins(view_)) {
        const auto [X, Y] = d.window_pixel(glm::dvec2(p.x, p.y));
        const glm::dvec2 at_v = g.pixel[p.vertex];
        if (std::isfinite(at_v.x) && std::isfinite(at_v.y)) {
            const auto [VX, VY] = d.window_pixel(at_v);
            if (std::abs(VX - X) < 1 << 15 && std::abs(VY - Y) < 1 << 15) line(img, X, Y, VX, VY, ray);
        }
        const std::uint8_t* c = p.vertex == grabbed_ ? held : pin;
        for (int k = -4; k <= 4; ++k) {
            put(img, X + k, Y - 4, c);
            put(img, X + k, Y + 4, c);
            put(img, X - 4, Y + k, c);
            put(img, X + 4, Y + k, c);
        }
        put(img, X, Y, c);
        draw_text(img, X + 7, Y - 4, std::to_string(p.vertex), c, 1);
    }
    // the band rows stay background: the session writes its status there
    for (int Y = area_h; Y < h; ++Y)
        for (int X = 0; X < w; ++X) {
            std::uint8_t* o = img.pixel(X, Y);
            o[0] = kViewerBackground.r;
            o[1] = kViewerBackground.g;
            o[2] = kViewerBackground.b;
            o[3] = 255;
        }
    return Status::success();
}

}  // namespace facetex
