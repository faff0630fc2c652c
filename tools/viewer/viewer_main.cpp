// facetex-viewer OUTDIR [--size N] [--threads N] [--bench-frames N] [--pins FILE] [--cameras C] — the window of
// `facetex view`.
//
// A thin freeglut front end over facetex::ViewerSession (facetex/viewer.hpp): GLUT events become
// ViewerSession::key / mouse / motion and viewer_wheel calls (the model's orbit or the pin editor's clicks and
// drags, facetex/pin_editor.hpp: the session decides), and every frame is the session's RGBA8 image (the facetex
// CPU rasterizer's pixels plus the status band) copied to the window with glDrawPixels — no GL shading,
// no filtering, one window pixel per framebuffer pixel. Frames are drawn only when something changed.
#include "facetex/parallel.hpp"
#include "facetex/viewer.hpp"

#include <GL/freeglut.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sys/stat.h>
#include <string>
#include <vector>

// Sanitizer builds: the OpenGL driver (Mesa, dlopen'ed and unloaded at exit) leaves allocations that
// LeakSanitizer reports from unknown modules and exits 1. The session logic this binary runs is leak-checked
// headless by test_viewer; only this window front end turns leak detection off (ASan itself stays on).
#if defined(__SANITIZE_ADDRESS__)
#define FACETEX_VIEWER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FACETEX_VIEWER_ASAN 1
#endif
#endif
#ifdef FACETEX_VIEWER_ASAN
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

namespace {

using clock_type = std::chrono::steady_clock;

struct App {
    facetex::ViewerSession* session = nullptr;
    facetex::Framebuffer fb;
    std::vector<std::uint8_t> flipped;  // fb.color with rows bottom-to-top, as glDrawPixels reads them
    int width = 800, height = 800;
    int window = 0;
    double frame_ms = 0.0;              // smoothed time of render + blit
    bool ready_printed = false;
    bool polling = false;
    int bench_frames = 0;               // > 0: benchmark mode
    int bench_done = 0;
    clock_type::time_point bench_t0;
    double bench_render_s = 0.0;        // sum of last_render_s over the benchmark's frames
    double last_render_s = 0.0;         // the last display()'s rasterizer + status band time
    facetex::Status failure = facetex::Status::success();
};

App app;

void quit_loop() {
    if (app.window) glutDestroyWindow(app.window);
    app.window = 0;
    glutLeaveMainLoop();
}

void display() {
    const auto t0 = clock_type::now();
    const double fps = app.frame_ms > 0.0 ? 1000.0 / app.frame_ms : 0.0;
    facetex::Status st = app.session->render(app.fb, app.width, app.height, fps);
    if (!st) {
        app.failure = st;
        quit_loop();
        return;
    }
    const auto t1 = clock_type::now();
    const std::size_t row = static_cast<std::size_t>(app.width) * 4;
    app.flipped.resize(row * static_cast<std::size_t>(app.height));
    // Bottom-to-top rows and B, G, R, A order: the layout of the usual 32-bit window visual, which lets
    // Mesa copy instead of converting (byte values are unchanged).
    for (int y = 0; y < app.height; ++y) {
        const std::uint8_t* src = app.fb.color.pixel(0, y);
        std::uint8_t* dst = &app.flipped[static_cast<std::size_t>(app.height - 1 - y) * row];
        for (int x = 0; x < app.width; ++x, src += 4, dst += 4) {
            dst[0] = src[2];
            dst[1] = src[1];
            dst[2] = src[0];
            dst[3] = src[3];
        }
    }
    glViewport(0, 0, app.width, app.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_DITHER);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelZoom(1.0f, 1.0f);
    glRasterPos2i(-1, -1);
    glDrawPixels(app.width, app.height, GL_BGRA, GL_UNSIGNED_BYTE, app.flipped.data());
    glutSwapBuffers();
    const auto t2 = clock_type::now();
    const double ms = std::chrono::duration<double, std::milli>(t2 - t0).count();
    app.frame_ms = app.frame_ms > 0.0 ? (0.8 * app.frame_ms) + (0.2 * ms) : ms;
    app.last_render_s = std::chrono::duration<double>(t1 - t0).count();
    if (!app.ready_printed) {
        app.ready_printed = true;
        std::fprintf(stderr, "facetex-viewer: ready (%dx%d)\n", app.width, app.height);
    }
}

void poll_bake(int) {
    app.polling = false;
    if (!app.window) return;
    if (app.session->poll()) glutPostRedisplay();
    if (app.session->baking()) {
        app.polling = true;
        glutTimerFunc(15, poll_bake, 0);
    }
}

void after_effect(unsigned e) {
    if (e & facetex::kViewerQuit) {
        quit_loop();
        return;
    }
    if (e & (facetex::kViewerSave | facetex::kViewerPrint))
        std::fprintf(stderr, "facetex-viewer: %s\n", app.session->message().c_str());
    if (e & facetex::kViewerRedraw) glutPostRedisplay();
    if ((e & facetex::kViewerRebake) && !app.polling) {
        app.polling = true;
        glutTimerFunc(15, poll_bake, 0);
    }
}

// Tab, Backspace and Delete arrive here as 9, 8 and 127 (freeglut); the pointer position goes along for the
// pin editor's 'x' (remove the pin under it).
void keyboard(unsigned char key, int x, int y) { after_effect(app.session->key(key, x, y)); }

void mouse(int button, int state, int x, int y) {
    if (button == GLUT_LEFT_BUTTON) {
        after_effect(app.session->mouse(state == GLUT_DOWN, x, y));
    } else if ((button == 3 || button == 4) && state == GLUT_DOWN && !app.session->state().pin_mode) {
        after_effect(facetex::viewer_wheel(app.session->state(), button == 3 ? 1 : -1));
    }
}

void wheel(int, int dir, int, int) {
    if (app.session->state().pin_mode) return;
    after_effect(facetex::viewer_wheel(app.session->state(), dir > 0 ? 1 : -1));
}

void motion(int x, int y) { after_effect(app.session->motion(x, y)); }

void reshape(int w, int h) {
    app.width = w > 0 ? w : 1;
    app.height = h > 0 ? h : 1;
    glutPostRedisplay();
}

// The peer of the benchmark: the same mesh, texture (bilinear, repeat) and cameras drawn by the window's
// own OpenGL driver (fixed function, depth test, unlit), each frame finished with glFinish + swap. Only
// timed, never shown as the viewer's output. Returns frames/s.
double bench_gl_peer(int frames) {
    const facetex::Mesh& mesh = app.session->mesh();
    const facetex::Image& tex = app.session->baked().texture;
    std::vector<float> xyz, uv;
    for (const facetex::Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = mesh.positions[t.p[k]];
            xyz.insert(xyz.end(), {p.x, p.y, p.z});
            const glm::vec3 c = t.t[k] == facetex::kNoIndex ? glm::vec3(0.0f) : mesh.texcoords[t.t[k]];
            uv.insert(uv.end(), {c.x, c.y});
        }
    // OBJ v = 0 is the bottom row; GL's texture row 0 is v = 0, so upload the image bottom row first.
    std::vector<std::uint8_t> rows(tex.data.size());
    const std::size_t row = static_cast<std::size_t>(tex.width) * 3;
    for (int y = 0; y < tex.height; ++y)
        std::memcpy(&rows[static_cast<std::size_t>(tex.height - 1 - y) * row], tex.pixel(0, y), row);
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, tex.width, tex.height, 0, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glEnable(GL_TEXTURE_2D);
    glEnable(GL_DEPTH_TEST);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, xyz.data());
    glTexCoordPointer(2, GL_FLOAT, 0, uv.data());
    const auto bg = facetex::kViewerBackground;
    glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1.0f);
    glViewport(0, 0, app.width, app.height);
    auto draw = [&](int i) {
        app.session->state().yaw_deg = -90.0 + 3.0 * (i % 60);
        const facetex::Camera cam = app.session->camera(app.width, app.height);
        glMatrixMode(GL_PROJECTION);
        glLoadMatrixf(&cam.proj[0][0]);
        glMatrixMode(GL_MODELVIEW);
        glLoadMatrixf(&cam.view[0][0]);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(xyz.size() / 3));
        glFinish();
        glutSwapBuffers();
    };
    draw(0);  // warm-up: texture upload and shader compilation are not frames
    const auto t0 = clock_type::now();
    for (int i = 0; i < frames; ++i) draw(i);
    const double s = std::chrono::duration<double>(clock_type::now() - t0).count();
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_DEPTH_TEST);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDeleteTextures(1, &id);
    return frames / s;
}

// Benchmark: every frame turns the model 3° and is drawn at once (render + blit + swap), no event waits;
// then the GL peer draws the same frames.
void bench_idle() {
    if (app.bench_done == 0) app.bench_t0 = clock_type::now();
    if (app.bench_done == app.bench_frames) {
        const double s = std::chrono::duration<double>(clock_type::now() - app.bench_t0).count();
        const double fps = app.bench_frames / s;
        std::printf("frames %d at %dx%d: %.1f frames/s (%.2f ms/frame; rasterizer + status band %.2f ms/frame)\n",
                    app.bench_frames, app.width, app.height, fps, 1000.0 * s / app.bench_frames,
                    1000.0 * app.bench_render_s / app.bench_frames);
        const double peer = bench_gl_peer(app.bench_frames);
        std::printf("peer: OpenGL (%s) drawing the same frames: %.1f frames/s; viewer / peer = %.2f\n",
                    reinterpret_cast<const char*>(glGetString(GL_RENDERER)), peer, fps / peer);
        std::fflush(stdout);
        quit_loop();
        return;
    }
    app.session->state().yaw_deg = -90.0 + 3.0 * (app.bench_done % 60);
    display();
    app.bench_render_s += app.last_render_s;
    ++app.bench_done;
}

int usage(const char* msg) {
    std::fprintf(stderr, "facetex-viewer: error: %s\nusage: facetex-viewer OUTDIR [--size N] [--threads N] [--bench-frames N] [--pins FILE] [--cameras C]\n", msg);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    std::string out_dir;
    int threads = 0;
    facetex::ViewerPinOptions pins;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&](int lo, int hi, int& out) {
            if (i + 1 >= argc) return false;
            char* end = nullptr;
            const long v = std::strtol(argv[++i], &end, 10);
            if (*end != 0 || v < lo || v > hi) return false;
            out = static_cast<int>(v);
            return true;
        };
        if (a == "--size") {
            int n = 0;
            if (!value(64, 4096, n)) return usage("--size: expected 64..4096");
            app.width = app.height = n;
        } else if (a == "--threads") {
            if (!value(0, 1024, threads)) return usage("--threads: expected 0..1024");
        } else if (a == "--bench-frames") {
            if (!value(1, 100000, app.bench_frames)) return usage("--bench-frames: expected 1..100000");
        } else if (a == "--pins" || a == "--cameras") {
            if (i + 1 >= argc) return usage((a + ": expected a file").c_str());
            (a == "--pins" ? pins.pins_path : pins.cameras_path) = argv[++i];
        } else if (!a.empty() && a[0] == '-') {
            return usage(("unknown option " + a).c_str());
        } else if (out_dir.empty()) {
            out_dir = a;
        } else {
            return usage("one OUTDIR expected");
        }
    }
    if (out_dir.empty()) return usage("missing OUTDIR");
    // A bad OUTDIR is reported before any window system is touched (and without a display).
    if (auto job = facetex::viewer_job_from_outdir(out_dir); !job) {
        std::fprintf(stderr, "facetex-viewer: %s\n", job.error().to_string().c_str());
        return 1;
    }
    // So are a pin file or a camera file that does not parse (vertex ids are checked against the mesh later).
    struct stat pin_st {};
    if (!pins.pins_path.empty() && ::stat(pins.pins_path.c_str(), &pin_st) == 0)
        if (auto f = facetex::load_pin_file(pins.pins_path, std::numeric_limits<std::size_t>::max()); !f) {
            std::fprintf(stderr, "facetex-viewer: %s\n", f.error().to_string().c_str());
            return 1;
        }
    if (!pins.cameras_path.empty())
        if (auto c = facetex::load_cameras(pins.cameras_path); !c) {
            std::fprintf(stderr, "facetex-viewer: %s\n", c.error().to_string().c_str());
            return 1;
        }
    glutInit(&argc, argv);  // exits with a message when no display can be opened
    if (threads == 0) threads = facetex::default_threads();
    std::fprintf(stderr, "facetex-viewer: preparing %s (segmentation, photo sampling)...\n", out_dir.c_str());

    facetex::Status st = facetex::with_viewer_session(out_dir, threads, pins, [&](facetex::ViewerSession& s) {
        app.session = &s;
        glutSetOption(GLUT_ACTION_ON_WINDOW_CLOSE, GLUT_ACTION_GLUTMAINLOOP_RETURNS);
        glutInitDisplayMode(GLUT_RGBA | GLUT_DOUBLE | GLUT_DEPTH);
        glutInitWindowPosition(0, 0);
        glutInitWindowSize(app.width, app.height);
        app.window = glutCreateWindow(("facetex view " + out_dir).c_str());
        glutDisplayFunc(display);
        glutReshapeFunc(reshape);
        if (app.bench_frames > 0) {
            glutIdleFunc(bench_idle);
        } else {
            glutKeyboardFunc(keyboard);
            glutMouseFunc(mouse);
            glutMouseWheelFunc(wheel);
            glutMotionFunc(motion);
        }
        glutMainLoop();
        app.session = nullptr;
        return app.failure;
    });
    if (!st) {
        std::fprintf(stderr, "facetex-viewer: %s\n", st.error().to_string().c_str());
        return 1;
    }
    return 0;
}
