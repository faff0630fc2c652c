// `facetex bench raster --vs-gl` and its child benchmark `raster-gl` (see bench_raster_gl.hpp).
#include "bench.hpp"
#include "bench_raster_gl.hpp"

#include "facetex/camera.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#if defined(FACETEX_HAVE_GL)
#include "gl_renderer.hpp"
#endif

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

namespace facetex::bench {

namespace {

constexpr const char* kTunedMalloc = "glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=1073741824";

#if defined(FACETEX_HAVE_GL)
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}
#endif

// Child: `facetex-bench raster-gl --frames N --scene ab --size S` prints "gl SCENE WALL_MS CPU_MS" lines:
// the same scenes as bench_raster.cpp (UV sphere 256×196, full-screen quad, 1024² gradient texture, bilinear,
// repeat, perspective camera at distance 3, fovy 45°), median over frames after 3 warm-up frames, each frame
// = clear + draw + glFinish. CPU time (median per frame) is the whole process (llvmpipe's threads included).
int run_child(const std::vector<std::string>& args) {
#if defined(FACETEX_HAVE_GL)
    const int frames = std::stoi(arg(args, "--frames", "30"));
    const std::string scenes = arg(args, "--scene", "ab");
    const int size = std::stoi(arg(args, "--size", "1024"));
    auto ctx = gl::Context::create();
    if (!ctx) {
        std::fprintf(stderr, "raster-gl: %s\n", ctx.error().to_string().c_str());
        return 3;
    }
    std::printf("renderer %s | %s\n", (*ctx)->renderer().c_str(), (*ctx)->version().c_str());
    const RasterScenes rs = make_raster_scenes(size);
    const Mesh& sphere = rs.sphere;
    const Mesh& quad = rs.quad;
    for (int scene = 0; scene < 2; ++scene) {
        if (scenes.find(scene == 0 ? 'a' : 'b') == std::string::npos) continue;
        const RenderParams p = raster_scene_params(rs, scene);
        // One upload, then frames × (clear + draw + glFinish); the first 3 frames are warm-up.
        std::vector<double> cpu;
        auto ms = gl::time_native(**ctx, scene == 0 ? sphere : quad, p, size, size, frames + 3, &cpu);
        if (!ms) {
            std::fprintf(stderr, "raster-gl: %s\n", ms.error().to_string().c_str());
            return 1;
        }
        const std::vector<double> wall(ms->begin() + 3, ms->end()), cpuf(cpu.begin() + 3, cpu.end());
        std::printf("gl %c %.4f %.4f\n", scene == 0 ? 'a' : 'b', median(wall), median(cpuf));
    }
    return 0;
#else
    (void)args;
    std::fprintf(stderr, "raster-gl: facetex-bench was built without EGL/OpenGL (tools/gl not built)\n");
    return 1;
#endif
}

RegisterBenchmark reg_raster_gl({"raster-gl", "(child of raster --vs-gl) the raster scenes through GL on this process's driver", run_child});

}  // namespace

RasterScenes make_raster_scenes(int size) {
    RasterScenes s;
    s.sphere = make_uv_sphere(256, 196, 1.0f);
    s.quad = make_quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
    s.tex = make_texture(make_gradient_texture(1024, 1024).view());
    s.cam = make_camera({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 45.0, 1.0, 10.0, size, size);
    return s;
}

RenderParams raster_scene_params(const RasterScenes& s, int scene) {
    RenderParams p;
    p.texture = &s.tex;
    p.sampler = Sampler{Filter::bilinear, Wrap::repeat};
    if (scene == 0) {
        p.view = s.cam.view;
        p.proj = s.cam.proj;
    }
    return p;
}

bool measure_gl(const std::vector<std::string>& args, int size, const std::vector<int>& threads,
                std::vector<RasterTiming>& out, std::string& renderer) {
#if !defined(FACETEX_HAVE_GL)
    (void)args, (void)size, (void)threads, (void)out, (void)renderer;
    std::fprintf(stderr, "bench raster --vs-gl: facetex-bench was built without EGL/OpenGL (tools/gl not built)\n");
    return false;
#else
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return false;
    self[n] = '\0';
    const std::string frames = arg(args, "--frames", "30"), scenes = arg(args, "--scene", "ab");
    for (int t : threads) {
        const std::string cmd = "LP_NUM_THREADS=" + std::to_string(t) + " GLIBC_TUNABLES=" + kTunedMalloc + " '" + self +
                                "' raster-gl --frames " + frames + " --scene " + scenes + " --size " + std::to_string(size);
        FILE* p = popen(cmd.c_str(), "r");
        if (!p) return false;
        char line[512];
        while (std::fgets(line, sizeof line, p)) {
            char sc = 0;
            double wall = 0, cpu = 0;
            if (std::sscanf(line, "gl %c %lf %lf", &sc, &wall, &cpu) == 3) out.push_back({sc, t, wall, cpu, 0});
            else if (std::string(line).rfind("renderer ", 0) == 0) renderer = std::string(line + 9, std::strcspn(line + 9, "\n"));
        }
        const int st = pclose(p);
        if (st != 0) {
            std::fprintf(stderr, "bench raster --vs-gl: the GL child failed (status %d)\n", st);
            return false;
        }
    }
    return true;
#endif
}

}  // namespace facetex::bench
