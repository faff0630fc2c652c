// tools/gl/gl_renderer.hpp — the GL variant of the rasterizer (SPEC.md §7): renders a facetex::Mesh with the
// same RenderParams as facetex::render(), through OpenGL 4.5 core on a headless EGL context (surfaceless
// platform, no window system; Mesa llvmpipe or any GPU driver). Not part of the library: the library never
// links GL.
//
// Two modes:
//   native — the ordinary GL pipeline: vertex shader = proj·view·position, fixed-function clipping,
//            rasterization, depth test (GL_DEPTH_COMPONENT32F, LESS/LEQUAL) and hardware texture filtering
//            (GL_LINEAR / GL_NEAREST, GL_REPEAT / GL_CLAMP_TO_EDGE / GL_MIRRORED_REPEAT). What a typical port
//            does; its bytes depend on the driver.
//   exact  — a byte-exact port of SPEC.md §5: the vertex stage, clipping, snapping and edge setup run on the
//            CPU with the library's own code (src/raster/raster_setup.hpp), the snapped integer edge equations
//            and per-triangle constants go to the GPU in a shader storage buffer, and the fragment shader does
//            coverage (64-bit edge functions from 32-bit pieces), depth, perspective-correct interpolation and
//            the 8-bit integer bilinear sampler per pixel, every float operation `precise` and correctly
//            rounded (reciprocal, division and square root by integer arithmetic). Same bytes as
//            facetex::render() in every shade mode.
//
// Output layout: colour RGBA8 tightly packed, row 0 = TOP (the GL read-back is flipped once); depth binary32
// window depth, one float per pixel, row 0 = TOP; both width × height of the framebuffer.
#pragma once

#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#include <memory>
#include <string>
#include <vector>

namespace facetex::gl {

enum class Mode { native, exact };

// A headless EGL display + OpenGL 4.5 core context, current on the calling thread for its lifetime.
class Context {
public:
    // Creates the context (EGL_PLATFORM_SURFACELESS_MESA when the client extension exists, else the default
    // display with a 1×1 pbuffer). Error when no EGL display or no GL 4.5 core context can be made.
    static Result<std::unique_ptr<Context>> create();
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    // GL_RENDERER, GL_VERSION (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile) Mesa 22.3.6").
    std::string renderer() const;
    std::string version() const;

    struct Impl;
    std::unique_ptr<Impl> impl;

private:
    Context();
};

struct GlImage {
    Image color;               // RGBA8, row 0 = top
    std::vector<float> depth;  // row 0 = top
};

// One draw of a scene: a mesh and its render state (its own texture, mip levels, model in params.view).
struct Draw {
    const Mesh* mesh = nullptr;  // not owned
    RenderParams params;
};

// Renders the draws in order into one cleared framebuffer of width × height (colour = background, depth = 1),
// as facetex::render() called once per draw on Framebuffer(width, height, background) (params.clear =
// false). Every draw must agree on params.srgb_target (the target's format). Blending (SPEC.md §5.13) in exact
// mode reads the target in the shader, one GL draw per primitive with glTextureBarrier between them.
Status render(Context& ctx, const std::vector<Draw>& draws, int width, int height, Rgba8 background, Mode mode,
              GlImage& out);

// Renders `mesh` with `params` into a cleared framebuffer of width × height (colour = background, depth = 1),
// as facetex::render() would into Framebuffer(width, height, background) with params.clear = false.
// Unsupported in native mode: wireframe. Errors for those and for everything render() rejects.
Status render(Context& ctx, const Mesh& mesh, const RenderParams& params, int width, int height, Rgba8 background,
              Mode mode, GlImage& out);

// For benchmarks: uploads once, then draws `frames` times (each frame = clear + draw + glFinish) and returns
// each frame's wall time in milliseconds (read-back not included); cpu_ms, when given, receives each frame's
// process CPU time (all threads: llvmpipe's rasterizer threads count). Native mode only.
Result<std::vector<double>> time_native(Context& ctx, const Mesh& mesh, const RenderParams& params, int width,
                                        int height, int frames, std::vector<double>* cpu_ms = nullptr);

// Checks the exact shader's arithmetic (int64 → float, 1/x, a/b, sqrt, all round to nearest even) against
// the CPU on about `count` inputs (edge patterns + a fixed pseudo-random set) in a compute shader. Returns a
// one-line report, or an Error naming the first wrong result.
Result<std::string> self_test(Context& ctx, int count);

}  // namespace facetex::gl
