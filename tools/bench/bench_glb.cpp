// facetex bench glb [--data DIR] [--texture T.png] [--reps 15]
//
// What model.glb adds to the job's outputs, on the LPS head (or --data's): in one run, alternating rounds,
// the median of each of
//   obj      encode_obj + encode_mtl of the mesh (the OBJ writer: the peer, the model.obj the job writes anyway)
//   glb      encode_glb of the mesh with the texture's PNG bytes (de-indexing, normals, buffer, JSON, container)
//   png in   gltf_texture_png: reading the PNG and decoding it once (the check that rejects a corrupt file;
//            `facetex glb` pays it, the texture job does not: it passes the bytes it wrote as texture.png)
// and the ratios glb / obj (the job's cost) and (glb + png in) / obj (facetex glb's). No file is written.
#include "bench.hpp"

#include "facetex/gltf.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace facetex::bench {
namespace {

int run_glb(const std::vector<std::string>& args) {
    const char* env = std::getenv("FACETEX_SHARED_DATA");
    const std::string data = arg(args, "--data", env && *env ? env : "../shared/data");
    const std::string tex = arg(args, "--texture", data + "/captures/lps_flat/photos/front.png");
    const int reps = std::max(1, std::atoi(arg(args, "--reps", "15").c_str()));
    auto mesh = load_obj(data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    auto png = gltf_texture_png(tex);
    if (!mesh || !png) {
        std::fprintf(stderr, "facetex bench glb: needs %s/meshes/lee_perry_smith and %s; --data DIR, --texture T\n",
                     data.c_str(), tex.c_str());
        return 1;
    }
    std::size_t sink = 0;
    auto obj = [&] { sink += encode_obj(*mesh, "model.mtl").size() + encode_mtl(mesh->materials).size(); };
    auto glb = [&] { sink += encode_glb(*mesh, *png, "bench")->size(); };
    auto png_in = [&] { sink += gltf_texture_png(tex)->size(); };
    // Rounds alternate the three so a load change on the machine hits each alike; medians over rounds.
    std::vector<double> t_obj, t_glb, t_png;
    for (int r = 0; r < reps; ++r) {
        t_obj.push_back(median_ms(obj, 1, r == 0 ? 1 : 0));
        t_glb.push_back(median_ms(glb, 1, r == 0 ? 1 : 0));
        t_png.push_back(median_ms(png_in, 1, r == 0 ? 1 : 0));
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    const double mo = median(t_obj), mg = median(t_glb), mp = median(t_png);
    std::printf("facetex bench glb: %zu triangles, %zu-byte PNG, %d rounds (medians, ms)\n", mesh->triangles.size(),
                png->size(), reps);
    row("obj (encode_obj + encode_mtl)", {fmt(mo, 2)});
    row("glb (encode_glb)", {fmt(mg, 2)});
    row("png in (read + decode check)", {fmt(mp, 2)});
    row("ratio glb / obj", {fmt(mg / mo, 3)});
    row("ratio (glb + png in) / obj", {fmt((mg + mp) / mo, 3)});
    return sink == 0 ? 1 : 0;
}

RegisterBenchmark reg_glb({"glb", "model.glb's cost: encode_glb and the texture check vs the OBJ writer, same run", run_glb});

}  // namespace
}  // namespace facetex::bench
