// facetex view OUTDIR [--pins FILE] [--cameras C] | facetex view --mesh M --left L --front F --right R --cameras C
//   -o OUTDIR [texture options] [--pins FILE]
// The window lives in facetex-viewer (tools/viewer/, built only when OpenGL + GLUT are found) beside this
// binary, so the library and the CLI never link a window system. With pipeline options, `facetex texture`
// runs first (the same binary, the same arguments) and the viewer opens its OUTDIR.
#include "cli.hpp"

#include <cerrno>
#include <climits>
#include <cstring>
#include <optional>
#include <sys/wait.h>
#include <unistd.h>

namespace facetex::cli {
namespace {

int run_view(Args& args, Context& ctx) {
    const std::string dir = executable_dir();
    if (dir.empty()) return report(Error("/proc/self/exe", "cannot locate the facetex binary"));
    // Viewer options (consumed here); everything else with --mesh goes to `facetex texture`.
    auto size = args.option("--size");
    auto bench = args.option("--bench-frames");
    auto pins = args.option("--pins");
    auto mesh = args.option("--mesh");
    std::optional<std::string> pin_cameras;
    std::vector<std::string> rest;
    std::string out_dir;
    if (mesh) {
        // Pass the remaining arguments on verbatim: re-collect them by asking Args for what texture takes.
        std::vector<std::string> texture_argv = {dir + "/facetex", "texture", "--mesh", *mesh};
        static const char* valued[] = {"--left", "--front", "--right", "--cameras", "--mattes", "--config",
                                       "--truth", "--truth-texture", "--texture-size", "--assign", "--gain",
                                       "--gain-adjust", "--gains-file", "--blend-levels", "--turntable",
                                       "--render-size", "--feather", "--method", "--uv", "--align",
                                       "--progress", "--figures", "--mesh-landmarks", "--landmarks", "--seam",
                                       "--fovy", "--focal"};
        for (const char* o : valued)
            for (const auto& v : args.options(o)) {
                texture_argv.push_back(o);
                texture_argv.push_back(v);
            }
        for (const char* f : {"--no-figures", "--no-despill", "--force"})
            if (args.flag(f)) texture_argv.push_back(f);
        out_dir = args.option_or("-o", args.option_or("--output", ""));
        if (out_dir.empty()) throw UsageError("with --mesh, give -o OUTDIR (the texture job's output, then viewed)");
        texture_argv.push_back("-o");
        texture_argv.push_back(out_dir);
        if (ctx.threads > 0) {
            texture_argv.push_back("--threads");
            texture_argv.push_back(std::to_string(ctx.threads));
        }
        args.positionals(0, 0);
        const pid_t pid = ::fork();
        if (pid < 0) return report(Error(std::string("cannot start facetex texture: ") + std::strerror(errno)));
        if (pid == 0) {
            exec_program(texture_argv[0], std::vector<std::string>(texture_argv.begin() + 1, texture_argv.end()));
            _exit(127);
        }
        int wst = 0;
        while (::waitpid(pid, &wst, 0) < 0 && errno == EINTR) {}
        if (!WIFEXITED(wst) || WEXITSTATUS(wst) != 0) return WIFEXITED(wst) ? WEXITSTATUS(wst) : kExitData;
    } else {
        pin_cameras = args.option("--cameras");  // the pin editor's cameras (with --mesh: the job's)
        auto pos = args.positionals(1, 1);
        out_dir = pos[0];
    }
    const std::string viewer = dir + "/facetex-viewer";
    std::vector<std::string> v = {out_dir};
    if (size) {
        v.push_back("--size");
        v.push_back(*size);
    }
    if (bench) {
        v.push_back("--bench-frames");
        v.push_back(*bench);
    }
    if (pins) {
        v.push_back("--pins");
        v.push_back(*pins);
    }
    if (pin_cameras) {
        v.push_back("--cameras");
        v.push_back(*pin_cameras);
    }
    if (ctx.threads > 0) {
        v.push_back("--threads");
        v.push_back(std::to_string(ctx.threads));
    }
    exec_program(viewer, v);
    return report(Error(viewer, std::string("cannot run the viewer: ") + std::strerror(errno) +
                                    " (it is built only when OpenGL and GLUT are found: apt-get install freeglut3-dev)"));
}

RegisterCommand reg_view({"view", "interactive viewer: per-part illumination gains on a textured model",
                     "usage: facetex view OUTDIR [--size N] [--bench-frames N] [--pins FILE] [--cameras C.json]\n"
                     "       facetex view --mesh M.obj --left L --front F --right R --cameras C.json -o OUTDIR\n"
                     "                    [facetex texture options] [--size N] [--pins FILE]\n\n"
                     "Opens a window on OUTDIR (the output of facetex texture; with --mesh, facetex texture runs\n"
                     "first with the same options, --force included, and the same rules for an existing OUTDIR).\n"
                     "The model is drawn by the facetex CPU rasterizer and blitted;\n"
                     "the texture is re-blended from the job's own sampled photos whenever a gain changes.\n\n"
                     "mouse: drag = rotate, wheel = zoom\n"
                     "keys:  1 2 3  select the left / middle / right part\n"
                     "       + -    raise / lower its gain by 1/32 (gains are multiples of 1/32 in [1/32, 16])\n"
                     "       a      automatic gain compensation on/off     0  every manual gain back to 1\n"
                     "       b      multi-band blending on/off (display)   m  source-view map (display)\n"
                     "       w      wireframe (display)                    l  shading: the light de-lighting removed, back in (display)\n"
                     "       s      save OUTDIR/gains.json and re-bake OUTDIR/texture.png (atomically)\n"
                     "       p      print the headless equivalents (facetex texture / facetex render commands)\n"
                     "       e      the pin editor (below) / back to the model\n"
                     "       q Esc  quit\n"
                     "The saved texture.png is byte-identical to: facetex texture <the same options>\n"
                     "--gains-file OUTDIR/gains.json. OUTDIR/gains.json, when present, is the starting state.\n"
                     "Headless equivalents: gains = --gains-file or --gain-adjust left=G,front=G,right=G; 'a' off =\n"
                     "--gain none; 'b' off = --blend-levels 1; 'm' = figures/source_view_map.png; the view itself =\n"
                     "facetex render OUTDIR/model.obj --texture OUTDIR/texture.png --camera yaw=Y,pitch=P[,dist=D]\n"
                     "--background 40,44,52,255 [--wireframe] (same pixels; 'p' prints it).\n"
                     "\nPin editor (e, or --pins): a photo with the template's visible vertices projected by the view's\n"
                     "camera (the job's, or --cameras C.json's); pins are template vertices pinned to photo pixels,\n"
                     "the landmarks facetex texture --align landmarks --landmarks FILE fits its cameras to.\n"
                     "mouse: click = pin the nearest visible vertex within 10 px to that point (or grab the pin\n"
                     "       there); drag = move the pin (its vertex stays; a line shows where the vertex projects)\n"
                     "keys:  1 2 3 Tab  left / middle / right / next photo      v  vertices shown / hidden\n"
                     "       x Del      remove the pin under the pointer        u  undo\n"
                     "       w s        save the pin file atomically (--pins FILE, default OUTDIR/landmarks.json)\n"
                     "The pins start from that file when it exists (else from the job's --landmarks file); named\n"
                     "points ({\"name\": ...}) and views without a photo in it are kept unchanged. The editor's\n"
                     "headless equivalent is that file (SPEC.md 6.13 states the snapping rule).\n\n"
                     "options:\n"
                     "  --size N            window N x N pixels (default 800)\n"
                     "  --pins FILE         the pin file to edit (read when it exists); starts in the pin editor\n"
                     "  --cameras C.json    (with OUTDIR) the pin editor's cameras instead of the job's\n"
                     "  --bench-frames N    draw N frames turning 3 degrees each, print frames/s, then the same\n"
                     "                      frames drawn by the window's OpenGL driver (the peer), exit\n",
                     run_view});

}  // namespace
}  // namespace facetex::cli
