// tools/bench/bench_raster_gl.hpp — `facetex bench raster --vs-gl`: the raster benchmark's scenes through the
// GL variant's native pipeline on Mesa llvmpipe, measured in the same run, with the ratio printed.
#pragma once

#include "facetex/camera.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace facetex::bench {

// The benchmark's scenes, built the same way for facetex and for the GL child: the UV sphere (256 slices ×
// 196 stacks, radius 1), the full-screen quad, the 1024² gradient texture, the camera at distance 3 (fovy 45°).
struct RasterScenes {
    Mesh sphere, quad;
    Texture tex;
    Camera cam;
};
RasterScenes make_raster_scenes(int size);
// Scene 0 (sphere, through the camera) or 1 (quad, identity matrices): bilinear, repeat, the texture.
RenderParams raster_scene_params(const RasterScenes& s, int scene);

// One measured case of `bench raster`: scene 'a' (sphere) or 'b' (quad), thread count, medians per frame.
struct RasterTiming {
    char scene;
    int threads;
    double wall_ms;
    double cpu_ms;
    std::uint64_t fragments;
};

// Runs the same scenes through llvmpipe, one child process per thread count (`facetex-bench raster-gl` with
// LP_NUM_THREADS = threads and the tuned glibc malloc of the raster issue,
// GLIBC_TUNABLES=glibc.malloc.mmap_threshold=268435456:glibc.malloc.trim_threshold=1073741824, because
// llvmpipe reads both at start-up). Appends one timing per (scene, thread count) to `out` and sets
// `renderer` to the driver's GL_RENDERER | GL_VERSION; false when the GL variant is not built or fails.
bool measure_gl(const std::vector<std::string>& args, int size, const std::vector<int>& threads,
                std::vector<RasterTiming>& out, std::string& renderer);

}  // namespace facetex::bench
