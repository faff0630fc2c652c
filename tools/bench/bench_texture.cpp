// facetex bench texture: the texturing pipeline's stages on the LPS head (17,684 triangles) with the three
// 1024² lps_flat photos and a 2048² atlas, 1 and 2 threads, with peak RSS; then a large case (a 100k-triangle
// procedural head, 12-megapixel synthetic photos, 4096² atlas) when --large is given; with --cli, the whole
// CLI job instead (bench_texture_cli.cpp).
#include "bench.hpp"

#include "facetex/camera.hpp"
#include "facetex/head.hpp"
#include "facetex/image.hpp"
#include "facetex/obj.hpp"
#include "facetex/parallel.hpp"
#include "facetex/segment.hpp"
#include "facetex/synth.hpp"
#include "facetex/texture.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

namespace facetex::bench {
namespace {

double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Inputs {
    Mesh mesh;
    std::vector<BakeView> views;
};

int run_case(const Inputs& in, int texture_size, const std::string& label, DelightMode delight = DelightMode::none) {
    row(label + " (ms)", {"segment", "prepare", "finish", "total", "peak RSS MB"});
    for (int threads : {1, 2}) {
        set_default_threads(threads);
        reset_peak_rss();
        const double t0 = now_ms();
        std::vector<BakeView> views = in.views;
        if (Status s = segment_for_bake(views, threads); !s) {
            std::fprintf(stderr, "segment: %s\n", s.error().message.c_str());
            return 1;
        }
        const double t1 = now_ms();
        BakeOptions bo;
        bo.texture_size = texture_size;
        bo.threads = threads;
        bo.reference_view = 1;
        bo.delight = delight;
        auto cache = prepare_bake(in.mesh, views, bo);
        if (!cache) {
            std::fprintf(stderr, "prepare: %s\n", cache.error().message.c_str());
            return 1;
        }
        const double t2 = now_ms();
        auto res = finish_bake(**cache, bo);
        if (!res) {
            std::fprintf(stderr, "finish: %s\n", res.error().message.c_str());
            return 1;
        }
        const double t3 = now_ms();
        row("  threads " + std::to_string(threads),
            {fmt(t1 - t0, 1), fmt(t2 - t1, 1), fmt(t3 - t2, 1), fmt(t3 - t0, 1), fmt(static_cast<double>(peak_rss_bytes()) / 1e6, 0)});
    }
    return 0;
}

}  // namespace

Status segment_for_bake(std::vector<BakeView>& views, int threads) {
    for (auto& v : views) {
        SegmentOptions so;
        so.despill = true;
        so.threads = threads;
        auto s = segment_green_screen(v.photo.view(), so);
        if (!s) return s.error();
        v.matte = std::move(s->matte);
    }
    return Status::success();
}

bool load_lps_flat(const std::string& data, Mesh& mesh, std::vector<BakeView>& views) {
    return load_lps_capture(data, "lps_flat", mesh, views);
}

bool load_lps_capture(const std::string& data, const std::string& set, Mesh& mesh, std::vector<BakeView>& views) {
    auto m = load_obj(data + "/meshes/lee_perry_smith/LeePerrySmith.obj");
    // The cameras (the bake never reads a capture's light fields).
    auto cams = load_cameras(data + "/captures/" + set + "/photos/cameras.json");
    if (!m || !cams) return false;
    mesh = std::move(*m);
    views.clear();
    for (const char* n : {"left", "front", "right"}) {
        BakeView v;
        v.name = n;
        auto img = load_image(data + "/captures/" + set + "/photos/" + n + ".png", 3);
        if (!img) return false;
        v.photo = std::move(*img);
        for (const auto& c : *cams)
            if (c.name == n) v.camera = c;
        views.push_back(std::move(v));
    }
    return true;
}

namespace {

int run_texture(const std::vector<std::string>& args) {
    const char* env = std::getenv("FACETEX_SHARED_DATA");
    const std::string data = arg(args, "--data", env && *env ? env : "../shared/data");
    const bool large = std::find(args.begin(), args.end(), "--large") != args.end();
    if (std::find(args.begin(), args.end(), "--cli") != args.end()) return run_texture_cli(args, data);
    {
        Inputs in;
        if (!load_lps_flat(data, in.mesh, in.views)) {
            std::fprintf(stderr, "facetex bench texture: needs %s (captures/lps_flat, meshes/lee_perry_smith); --data DIR\n", data.c_str());
            return 1;
        }
        std::printf("facetex bench texture: LPS head %zu triangles, three 1024x1024 photos, 2048x2048 atlas\n",
                    in.mesh.triangles.size());
        std::printf("(peak RSS is the process high-water mark, including the loaded inputs)\n");
        // --case lps_flat|lps_lit|lps_flat_delight runs one case alone, first in its process (the first bake of
        // a process pays the first touch of its memory: a comparison between builds runs the same case first).
        const std::string only = arg(args, "--case", "");
        if (!only.empty() && only != "lps_flat" && only != "lps_lit" && only != "lps_flat_delight") {
            std::fprintf(stderr, "facetex bench texture: --case must be lps_flat, lps_lit or lps_flat_delight\n");
            return 2;
        }
        if ((only.empty() || only == "lps_flat") && run_case(in, 2048, "lps_flat") != 0) return 1;
        // Issue 17: the bake with de-lighting on the lit capture, where the stage is applied (on lps_flat it is
        // skipped after its unlit test), and on lps_flat (the cost of that test).
        if (only.empty() || only == "lps_lit") {
            Inputs lit;
            if (!load_lps_capture(data, "lps_lit", lit.mesh, lit.views)) {
                std::fprintf(stderr, "facetex bench texture: needs %s/captures/lps_lit; --data DIR\n", data.c_str());
                return 1;
            }
            if (run_case(lit, 2048, "lps_lit --delight auto", DelightMode::automatic) != 0) return 1;
        }
        if ((only.empty() || only == "lps_flat_delight") &&
            run_case(in, 2048, "lps_flat --delight auto", DelightMode::automatic) != 0)
            return 1;
    }
    if (large) {
        HeadParams hp;
        hp.columns = 256;
        hp.rows = 196;
        Inputs in;
        in.mesh = procedural_head_mesh(hp);
        Image tex = procedural_head_texture(hp);
        SynthOptions so;
        so.size = 3464;  // 12.0 megapixels
        so.supersample = 1;
        so.truth_yaws.clear();
        char tmpl[] = "/tmp/facetex-bench-texture-XXXXXX";
        const char* dir = ::mkdtemp(tmpl);
        if (!dir) return 1;
        Status st = synthesize_capture(in.mesh, tex, so, dir);
        if (!st) {
            std::fprintf(stderr, "synth: %s\n", st.error().to_string().c_str());
            return 1;
        }
        auto cams = load_cameras(std::string(dir) + "/cameras.json");
        if (!cams) return 1;
        for (std::size_t i = 0; i < so.names.size(); ++i) {
            BakeView v;
            v.name = so.names[i];
            auto img = load_image(std::string(dir) + "/" + v.name + ".png", 3);
            if (!img) return 1;
            v.photo = std::move(*img);
            v.camera = (*cams)[i];
            in.views.push_back(std::move(v));
        }
        std::printf("\nlarge: procedural head %zu triangles, three %dx%d photos, 4096x4096 atlas\n", in.mesh.triangles.size(),
                    so.size, so.size);
        if (run_case(in, 4096, "large") != 0) return 1;
        std::string cmd = std::string("rm -rf ") + dir;
        if (std::system(cmd.c_str()) != 0) return 1;
    }
    return 0;
}

RegisterBenchmark reg_texture({"texture", "texturing pipeline stages on the LPS head (1 and 2 threads, peak RSS); --case NAME: one "
                                  "case alone (lps_flat, lps_lit, lps_flat_delight); --large: 100k tris, "
                                  "12 MP, 4096²; --cli [--rounds N]: the whole facetex texture job (figures or not, 1 and 2 "
                                  "threads) beside the in-process bake, with the ratios of issue 20",
                       run_texture});

}  // namespace
}  // namespace facetex::bench
