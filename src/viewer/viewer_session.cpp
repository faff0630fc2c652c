// The viewer's headless logic (facetex/viewer.hpp): key bindings as pure functions, the session that
// re-bakes with finish_bake on the texture job's own cache, renders frames with the CPU rasterizer and saves.
#include "facetex/viewer.hpp"

#include "facetex/camera.hpp"
#include "facetex/detmath.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sys/stat.h>

namespace facetex {

// ---- pure state functions ----------------------------------------------------------------------------------

int viewer_part_view(const ViewerState& s, int part) {
    static const char* names[3] = {"left", "front", "right"};
    if (part < 0 || part > 2) return -1;
    for (std::size_t i = 0; i < s.view_names.size(); ++i)
        if (s.view_names[i] == names[part]) return static_cast<int>(i);
    return s.view_names.size() == 3 ? part : -1;
}

namespace {

double step_gain(double g, int dir) {
    // round half away from zero of 32·g (g > 0, so floor(x + 0.5)), then one step; exact in binary64.
    const double n = std::floor((g * kGainStepsPerUnit) + 0.5) + dir;
    return std::min(kGainMax, std::max(kGainMin, n / kGainStepsPerUnit));
}

}  // namespace

unsigned viewer_key(ViewerState& s, int key) {
    switch (key) {
    case '1': case '2': case '3':
        s.part = key - '1';
        return kViewerRedraw;
    case '+': case '=': case '-': case '_': {
        const int v = viewer_part_view(s, s.part);
        if (v < 0) return kViewerNone;
        const double before = s.gains[static_cast<std::size_t>(v)];
        s.gains[static_cast<std::size_t>(v)] = step_gain(before, (key == '+' || key == '=') ? 1 : -1);
        return s.gains[static_cast<std::size_t>(v)] == before ? kViewerRedraw : (kViewerRebake | kViewerRedraw);
    }
    case 'a':
        s.automatic = !s.automatic;
        return kViewerRebake | kViewerRedraw;
    case '0': {
        bool changed = false;
        for (double& g : s.gains) {
            changed = changed || g != 1.0;
            g = 1.0;
        }
        return changed ? (kViewerRebake | kViewerRedraw) : kViewerRedraw;
    }
    case 'b':
        s.blend = !s.blend;
        return kViewerRebake | kViewerRedraw;
    case 'm':
        s.source_map = !s.source_map;
        return kViewerRedraw;
    case 'w':
        s.wireframe = !s.wireframe;
        return kViewerRedraw;
    case 'l':
        s.shading = !s.shading;
        return kViewerRedraw;
    case 's':
        return kViewerSave | kViewerRedraw;
    case 'p':
        return kViewerPrint | kViewerRedraw;
    case 'q': case 27:
        s.quit = true;
        return kViewerQuit;
    default:
        return kViewerNone;
    }
}

unsigned viewer_drag(ViewerState& s, int dx, int dy) {
    if (dx == 0 && dy == 0) return kViewerNone;
    s.yaw_deg -= 0.5 * dx;
    // keep yaw in (−180, 180] so the value stays small however long one drags
    while (s.yaw_deg > 180.0) s.yaw_deg -= 360.0;
    while (s.yaw_deg <= -180.0) s.yaw_deg += 360.0;
    s.pitch_deg = std::min(85.0, std::max(-85.0, s.pitch_deg + 0.5 * dy));
    return kViewerRedraw;
}

unsigned viewer_wheel(ViewerState& s, int steps) {
    if (steps == 0) return kViewerNone;
    for (int i = 0; i < std::abs(steps); ++i) s.zoom = steps > 0 ? s.zoom * 1.125 : s.zoom / 1.125;
    s.zoom = std::min(8.0, std::max(0.25, s.zoom));
    return kViewerRedraw;
}

BakeOptions viewer_bake_options(const BakeOptions& job, const ViewerState& s, bool for_display) {
    BakeOptions o = job;
    o.manual_gains = s.gains;
    o.gains = s.automatic ? GainMode::automatic : GainMode::none;
    if (for_display && !s.blend) o.blend_levels = 1;
    return o;
}

std::string viewer_gains_json(const ViewerState& s) {
    Json g = Json::object();
    for (std::size_t i = 0; i < s.view_names.size(); ++i) g.set(s.view_names[i], Json::number(s.gains[i]));
    Json doc = Json::object();
    doc.set("gains", g);
    doc.set("automatic", Json::boolean(s.automatic));
    return doc.dump() + "\n";
}

Status viewer_load_gains(const std::string& path, ViewerState& s) {
    auto doc = load_json(path);
    if (!doc) return doc.error();
    if (!doc->is_object()) return Error(path, doc->line, doc->column, "expected {\"gains\": {\"left\": G, ...}}");
    ViewerState t = s;
    bool have_gains = false;
    for (const auto& [k, v] : doc->members()) {
        if (k == "gains") {
            if (!v.is_object()) return Error(path, v.line, v.column, "expected {\"gains\": {\"left\": G, ...}}");
            have_gains = true;
            for (const auto& [name, val] : v.members()) {
                std::size_t i = 0;
                while (i < t.view_names.size() && t.view_names[i] != name) ++i;
                if (i == t.view_names.size()) return Error(path, val.line, val.column, "unknown view \"" + name + "\"");
                if (!val.is_number() || !(val.as_number() > 0.0) || val.as_number() > kGainMax)
                    return Error(path, val.line, val.column, "gain must be a number in (0, 16]");
                t.gains[i] = val.as_number();
            }
        } else if (k == "automatic") {
            if (!v.is_bool()) return Error(path, v.line, v.column, "\"automatic\" must be true or false");
            t.automatic = v.as_bool();
        }
    }
    if (!have_gains) return Error(path, 1, 1, "expected {\"gains\": {\"left\": G, ...}}");
    s = t;
    return Status::success();
}

std::string viewer_status_line(const ViewerState& s, double fps) {
    static const char* part_names[3] = {"left", "middle", "right"};
    std::string line = "part " + std::to_string(s.part + 1) + " " + part_names[s.part < 0 || s.part > 2 ? 1 : s.part];
    line += " | gains";
    for (std::size_t i = 0; i < s.view_names.size(); ++i) line += " " + s.view_names[i] + " " + json_number(s.gains[i]);
    line += s.automatic ? " | auto on" : " | auto off";
    line += s.blend ? " | blend on" : " | blend off";
    if (s.source_map) line += " | source map";
    if (s.shading) line += " | shading on";
    char b[32];
    std::snprintf(b, sizeof b, " | %.1f fps", fps);
    return line + b;
}

namespace {

// The bounding radius and framing distance exactly as orbit_camera computes them (camera.cpp).
double framing_distance(const Mesh& mesh, double zoom, glm::vec3& bmin, glm::vec3& bmax) {
    bmin = bmax = mesh.positions.empty() ? glm::vec3(0.0f) : mesh.positions[0];
    for (const auto& p : mesh.positions) {
        bmin = glm::vec3(std::fmin(bmin.x, p.x), std::fmin(bmin.y, p.y), std::fmin(bmin.z, p.z));
        bmax = glm::vec3(std::fmax(bmax.x, p.x), std::fmax(bmax.y, p.y), std::fmax(bmax.z, p.z));
    }
    if (zoom == 1.0) return 0.0;  // orbit_camera's own default distance
    const glm::dvec3 lo(bmin), hi(bmax);
    const glm::dvec3 half((hi.x - lo.x) * 0.5, (hi.y - lo.y) * 0.5, (hi.z - lo.z) * 0.5);
    double r = std::sqrt(((half.x * half.x) + (half.y * half.y)) + (half.z * half.z));
    if (!(r > 0.0)) r = 1.0;
    return (r / det_sin_deg(15.0)) / zoom;
}

}  // namespace

Camera viewer_camera(const Mesh& mesh, const ViewerState& s, int w, int h) {
    glm::vec3 bmin, bmax;
    const double d = framing_distance(mesh, s.zoom, bmin, bmax);
    return orbit_camera(bmin, bmax, s.yaw_deg, s.pitch_deg, d, 30.0, w, h);
}

std::string viewer_render_command(const Mesh& mesh, const ViewerState& s, const std::string& out_dir, int w, int h) {
    glm::vec3 bmin, bmax;
    const double d = framing_distance(mesh, s.zoom, bmin, bmax);
    std::string c = "facetex render " + out_dir + "/model.obj --texture " + out_dir + "/texture.png --camera yaw=" +
                    json_number(s.yaw_deg) + ",pitch=" + json_number(s.pitch_deg);
    if (d > 0.0) c += ",dist=" + json_number(d);
    c += " --size " + std::to_string(w) + "x" + std::to_string(h) + " --background " +
         std::to_string(kViewerBackground.r) + "," + std::to_string(kViewerBackground.g) + "," +
         std::to_string(kViewerBackground.b) + ",255";
    if (s.wireframe) c += " --wireframe";
    return c + " -o view.png";
}

// ---- session ---------------------------------------------------------------------------------------------

ViewerSession::ViewerSession(const PreparedBake& prepared, std::string out_dir, ViewerState initial, int threads)
    : prepared_(prepared), out_dir_(std::move(out_dir)), state_(std::move(initial)), threads_(threads) {
    BakeOptions o = viewer_bake_options(prepared_.options, state_, true);
    o.threads = threads_;
    auto r = finish_bake(prepared_.cache, o);
    if (!r) {
        status_ = r.error();
        return;
    }
    adopt(std::move(*r), o);
}

ViewerSession::~ViewerSession() { wait(); }

void ViewerSession::adopt(BakeResult r, const BakeOptions& used) {
    shown_ = std::make_unique<BakeResult>(std::move(r));
    shown_options_ = used;
    texture_ = make_texture(shown_->texture.view());
    source_tex_ = make_texture(shown_->source_map.view());
    shaded_tex_ = shown_->shading.empty() ? Texture() : make_texture(shaded_atlas(shown_->texture, shown_->shading).view());
}

void ViewerSession::request_rebake() {
    if (pending_.valid()) {
        // One bake at a time; the newest state is baked when this one ends (intermediate states are skipped).
        rebake_again_ = true;
        return;
    }
    pending_options_ = viewer_bake_options(prepared_.options, state_, true);
    pending_options_.threads = threads_;
    const BakeCache* cache = &prepared_.cache;
    const BakeOptions opts = pending_options_;
    pending_ = std::async(std::launch::async, [cache, opts]() { return finish_bake(*cache, opts); });
}

bool ViewerSession::poll() {
    if (!pending_.valid() || pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
    auto r = pending_.get();
    if (r) {
        adopt(std::move(*r), pending_options_);
        status_ = Status::success();
    } else {
        status_ = r.error();
        message_ = "bake failed: " + r.error().to_string();
    }
    if (rebake_again_) {
        rebake_again_ = false;
        request_rebake();
    }
    return true;
}

void ViewerSession::wait() {
    while (pending_.valid()) {
        pending_.wait();
        poll();
    }
}

unsigned ViewerSession::pin_effect(unsigned e) {
    message_ = pins_->message();
    return e;
}

unsigned ViewerSession::key(int k, int x, int y) {
    if (k == 'e') {
        if (!pins_) {
            message_ = "no pin editor open";
            return kViewerRedraw;
        }
        state_.pin_mode = !state_.pin_mode;
        dragging_ = false;
        message_ = state_.pin_mode ? pins_->message() : std::string();
        return kViewerRedraw;
    }
    if (state_.pin_mode && pins_ && k != 'q' && k != 27) return pin_effect(pins_->key(k, x, y));
    const unsigned e = viewer_key(state_, k);
    if (k == 'l' && shown_ && shown_->shading.empty())
        message_ = "no de-lighting was applied: the texture holds the photos' light as it is";
    if (e & kViewerRebake) request_rebake();
    if (e & kViewerSave) (void)save();
    if (e & kViewerPrint) message_ = headless_commands(last_w_, last_h_);
    return e;
}

unsigned ViewerSession::mouse(bool down, int x, int y) {
    if (state_.pin_mode && pins_) return pin_effect(down ? pins_->press(x, y) : pins_->release(x, y));
    dragging_ = down;
    drag_x_ = x;
    drag_y_ = y;
    return kViewerNone;
}

unsigned ViewerSession::motion(int x, int y) {
    if (state_.pin_mode && pins_) {
        const unsigned e = pins_->motion(x, y);
        return e ? pin_effect(e) : e;
    }
    if (!dragging_) return kViewerNone;
    const unsigned e = viewer_drag(state_, x - drag_x_, y - drag_y_);
    drag_x_ = x;
    drag_y_ = y;
    return e;
}

Status ViewerSession::open_pins(std::vector<PinPhoto> photos, std::string path, const std::string& start_from,
                                bool pin_mode) {
    auto e = PinEditor::open(prepared_.mesh, std::move(photos), std::move(path), threads_, start_from);
    if (!e) return e.error();
    pins_ = std::move(*e);
    state_.pin_mode = pin_mode;
    if (pin_mode) message_ = pins_->message();
    return Status::success();
}

std::string ViewerSession::headless_commands(int w, int h) const {
    return "facetex texture <the options of " + out_dir_ + "/report.json \"job\"> --gains-file " + out_dir_ +
           "/gains.json -o " + out_dir_ + "   (after 's')\n" + viewer_render_command(prepared_.mesh, state_, out_dir_, w, h);
}

Status ViewerSession::save() {
    wait();
    // The saved texture always uses the job's blending (the 'b' toggle only changes the display), so it is
    // what `facetex texture ... --gains-file gains.json` writes.
    BakeOptions o = viewer_bake_options(prepared_.options, state_, false);
    o.threads = threads_;
    Result<BakeResult> fresh = Error("");
    const BakeResult* r = shown_.get();
    if (!r || o.blend_levels != shown_options_.blend_levels || o.gains != shown_options_.gains ||
        o.manual_gains != shown_options_.manual_gains) {
        fresh = finish_bake(prepared_.cache, o);
        if (!fresh) {
            message_ = "save failed: " + fresh.error().to_string();
            return fresh.error();
        }
        r = &*fresh;
    }
    const std::string gpath = out_dir_ + "/gains.json", tpath = out_dir_ + "/texture.png";
    Status st = write_file_atomic(gpath, viewer_gains_json(state_));
    if (st) st = save_png(tpath, r->texture.view());
    if (!st) {
        message_ = "save failed: " + st.error().to_string();
        return st;
    }
    message_ = "saved " + gpath + " and " + tpath;
    return Status::success();
}

Camera ViewerSession::camera(int w, int h) const {
    return viewer_camera(prepared_.mesh, state_, w, h);
}

Status ViewerSession::render_model(Framebuffer& fb, int w, int h) {
    if (!shown_) return status_;
    if (fb.width() != w || fb.height() != h) fb = Framebuffer(w, h, kViewerBackground);
    else fb.clear(kViewerBackground);
    const Mesh& mesh = prepared_.mesh;
    const Camera cam = camera(w, h);
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.cull = Cull::none;
    rp.shade = Shade::unlit;
    // 'l' shows the light left in where de-lighting was applied; otherwise the texture (the status line says so).
    const bool shaded = state_.shading && !shown_->shading.empty();
    rp.texture = state_.source_map ? &source_tex_ : (shaded ? &shaded_tex_ : &texture_);
    rp.sampler.filter = Filter::bilinear;
    rp.sampler.wrap = Wrap::repeat;
    rp.wireframe = state_.wireframe;  // 1 px black edges, as facetex render --wireframe
    rp.threads = threads_;
    return raster_.draw(mesh, rp, fb);
}

Status ViewerSession::render(Framebuffer& fb, int w, int h, double fps) {
    last_w_ = w;
    last_h_ = h;
    const bool pin_mode = state_.pin_mode && pins_;
    Status st = pin_mode ? pins_->render(fb, w, h) : render_model(fb, w, h);
    if (!st) return st;
    // Status band: the bottom rows darkened to a quarter, then the text (scale 2 = 12 px per line, 24 rows).
    const int scale = w >= 640 ? 2 : 1;
    const int line_h = text_height("X", scale) + 4 * scale;
    std::vector<std::string> msg;
    for (std::size_t a = 0; !message_.empty() && a <= message_.size();) {
        const std::size_t b = std::min(message_.find('\n', a), message_.size());
        msg.push_back(message_.substr(a, b - a));
        a = b + 1;
    }
    // In the pin editor the band is pin_band_height() (one message line, the status) and shows no bake.
    if (pin_mode && msg.size() > 1) msg.resize(1);
    const bool show_baking = baking() && !pin_mode;
    const int lines = static_cast<int>(msg.size()) + 1 + (show_baking ? 1 : 0);
    const int band = std::min(h, lines * line_h + 4);
    for (int y = h - band; y < h; ++y) {
        std::uint8_t* p = fb.color.pixel(0, y);
        for (int x = 0; x < w; ++x, p += 4) {
            p[0] = static_cast<std::uint8_t>(p[0] / 4);
            p[1] = static_cast<std::uint8_t>(p[1] / 4);
            p[2] = static_cast<std::uint8_t>(p[2] / 4);
            p[3] = 255;
        }
    }
    static const std::uint8_t white[3] = {240, 240, 240}, yellow[3] = {255, 220, 80};
    int y = h - band + 4;
    if (show_baking) {
        draw_text(fb.color, 6, y, "baking...", yellow, scale);
        y += line_h;
    }
    for (const std::string& m : msg) {
        draw_text(fb.color, 6, y, m, yellow, scale);
        y += line_h;
    }
    draw_text(fb.color, 6, y, pin_mode ? pins_->status_line() : viewer_status_line(state_, fps), white, scale);
    return Status::success();
}

// ---- opening an output directory -------------------------------------------------------------------------

Result<TextureJob> viewer_job_from_outdir(const std::string& out_dir) {
    const std::string path = out_dir + "/report.json";
    auto doc = load_json(path);
    if (!doc) return doc.error();
    const Json* j = doc->find("job");
    if (!j)
        return Error(path, doc->line, doc->column,
                     "no \"job\" member (made by an older facetex texture): run facetex texture again");
    auto job = texture_job_from_json(*j, path);
    if (!job) return job.error();
    job->out_dir = out_dir;
    job->truth_dir.clear();
    job->truth_texture_path.clear();
    job->figures = FigureMode::none;
    job->turntable = 0;
    return job;
}

Result<ViewerState> viewer_initial_state(const TextureJob& job, const std::string& out_dir) {
    ViewerState s;
    s.view_names = job.view_names;
    s.gains = job.bake.manual_gains.empty() ? std::vector<double>(job.view_names.size(), 1.0) : job.bake.manual_gains;
    if (s.gains.size() != s.view_names.size()) return Error("job: manual gains and views differ in count");
    s.automatic = job.bake.gains == GainMode::automatic;
    const std::string g = out_dir + "/gains.json";
    struct stat st {};
    if (::stat(g.c_str(), &st) == 0) {
        Status ls = viewer_load_gains(g, s);
        if (!ls) return ls.error();
    }
    if (viewer_part_view(s, 1) < 0) s.part = 0;
    return s;
}

namespace {

// The editor's photos: the job's photo files, each with its view's camera (the job's, or the --cameras file's
// of the same name, else at the same index when the file has as many cameras as there are views).
Result<std::vector<PinPhoto>> pin_photos(const TextureJob& job, const PreparedBake& p, const std::string& cameras_path) {
    std::vector<Camera> given;
    if (!cameras_path.empty()) {
        auto c = load_cameras(cameras_path);
        if (!c) return c.error();
        given = std::move(*c);
    }
    std::vector<PinPhoto> out;
    for (std::size_t v = 0; v < p.views.size(); ++v) {
        PinPhoto ph;
        ph.name = p.views[v].name;
        ph.camera = p.views[v].camera;
        if (!cameras_path.empty()) {
            const Camera* found = nullptr;
            for (const Camera& c : given)
                if (c.name == ph.name) found = &c;
            if (!found && given.size() == p.views.size()) found = &given[v];
            if (!found) return Error(cameras_path, "no camera named \"" + ph.name + "\"");
            ph.camera = *found;
        }
        const std::string path = v < job.photo_paths.size() ? job.photo_paths[v] : std::string();
        auto img = load_image(path);
        if (!img) return img.error();
        ph.photo = std::move(*img);
        out.push_back(std::move(ph));
    }
    return out;
}

Status open_session(const std::string& out_dir, int threads, const ViewerPinOptions& pins,
                    const std::function<Status(ViewerSession&)>& body, bool open_pins) {
    auto job = viewer_job_from_outdir(out_dir);
    if (!job) return job.error();
    auto init = viewer_initial_state(*job, out_dir);
    if (!init) return init.error();
    job->threads = threads;
    Status result = Status::success();
    bool ran = false;
    job->on_prepared = [&](const PreparedBake& p) {
        ran = true;
        ViewerSession session(p, out_dir, *init, threads);
        result = session.status();
        if (result && open_pins) {
            auto photos = pin_photos(*job, p, pins.cameras_path);
            if (!photos) result = photos.error();
            else
                result = session.open_pins(std::move(*photos),
                                           pins.pins_path.empty() ? out_dir + "/landmarks.json" : pins.pins_path,
                                           job->align == AlignMode::landmarks ? job->landmarks_path : std::string(),
                                           !pins.pins_path.empty());
        }
        if (result) result = body(session);
        return false;  // stop the job: the viewer writes only what its save writes
    };
    auto r = run_texture_job(*job);
    if (!r) return r.error();
    if (!ran) return Error(out_dir, "internal: the texture job did not reach the bake");
    return result;
}

}  // namespace

Status with_viewer_session(const std::string& out_dir, int threads, const std::function<Status(ViewerSession&)>& body) {
    return open_session(out_dir, threads, ViewerPinOptions{}, body, false);
}

Status with_viewer_session(const std::string& out_dir, int threads, const ViewerPinOptions& pins,
                           const std::function<Status(ViewerSession&)>& body) {
    return open_session(out_dir, threads, pins, body, true);
}

}  // namespace facetex
