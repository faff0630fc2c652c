// facetex scenes export DIR | facetex scenes list — the oracle's scene suite (src/cli/scene/suite.hpp) as
// self-contained scene folders a port can render and check with `facetex verify` (SPEC.md §7.6, §7.7).
#include "cli.hpp"
#include "scene.hpp"  // src/cli/scene
#include "suite.hpp"  // src/cli/scene

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/path.hpp"

#include <dirent.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace facetex::cli {
namespace {

constexpr const char* kReadme = R"(# facetex oracle scenes

Each folder is one scene of the facetex oracle suite (SPEC.md section 7.5), written by
`facetex scenes export`. A GPU port (Vulkan, WebGL, CUDA, embedded, ...) renders `scene.json` and checks its
image with `facetex verify`.

Per folder:
- `scene.json` — the scene file (SPEC.md section 7.6): meshes, textures, camera or orbit, size, filter, wrap,
  cull, shade, light, flat colour, background, depth test, draws with model matrices (16 numbers,
  column-major m[col*4 + row], as the camera files' matrices). Paths are relative to the folder.
- `mesh*.obj` (+ `.mtl`), `texture*.png`, `map*_*.png` — the inputs (OBJ v = 0 is the bottom texture row).
- `<texture stem>.mip<k>.png` (k = 1 ... down to the 1x1 level), beside each texture of a scene whose
  `"filter"` mipmaps (trilinear, `*-mipmap-*`) — the oracle's mip chain (SPEC.md section 5.11: 2x2 box,
  (sum + 2) >> 2 per channel, the stored bytes averaged for sRGB textures too); level 0 is the texture
  itself. **Upload these as levels 1..q** (`glTexStorage2D` with q + 1 levels, `GL_TEXTURE_MAX_LEVEL` = q;
  Vulkan/WebGPU: copy each level): do not call `glGenerateMipmap`, whose filter is implementation-defined,
  so its levels are not the oracle's and `facetex verify` may fail on them.
- `"srgb"`: `texture` = upload as SRGB8_ALPHA8 (decoded before filtering), `target` = render into an sRGB
  target with GL_FRAMEBUFFER_SRGB (clear it with the background decoded to linear), `both`. `"blend":
  "alpha"` = glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA) on every channel, draws in the order given.
  `"lod_bias"`, `"min_lod"`, `"max_lod"` = GL_TEXTURE_LOD_BIAS, GL_TEXTURE_MIN_LOD, GL_TEXTURE_MAX_LOD.
- `oracle.png` — the oracle's image: RGBA8, row 0 = top, alpha = coverage (255 covered, else the
  background's alpha, 0 in every scene `verify` accepts).
- `depth.pfm` — the oracle's depth: PFM "Pf", little-endian binary32 window depth in [0, 1] (1 = far), rows
  bottom to top as PFM stores them.
- `attributes.bin` — per pixel, the attributes of the fragment last written there and their derivatives
  (SPEC.md sections 5.9 and 7.6): the text header "facetex-attributes 1\nW H 15\n", then W*H*15 little-endian
  binary32, row 0 = top, per pixel u, v, a2, a3, a4 (colour for shade color, normal for lambert, else 0),
  then d/dx of the five (window x, right), then d/dy (window y, up); NaN where nothing was drawn.

A port's loop:

    for d in */; do
      my_renderer "$d/scene.json" -o "$d/mine.png"                 # RGBA8, alpha = coverage
      facetex verify "$d/scene.json" "$d/mine.png" --diff "$d/heat.png" || echo "FAIL $d"
    done

`facetex verify` passes (exit 0) when coverage is identical and every covered pixel lies within +-1 of the
oracle's own texture lookups over the coordinate neighbourhood of SPEC.md section 7.4 (2^-9 px of position
times the oracle's derivatives, 2^-20 relative, 2^-8 texel; mipmaps: every level GL's allowed LOD
approximations select; sRGB: the decode's 2^-12 and the encode's rounding; blending: the interval carried
through the draws in order, +-1 per blend); it lists the failing pixels otherwise (exit 1).
An exact port (SPEC.md section 7.2) must reproduce `oracle.png` and `depth.pfm` byte for byte. Scenes with
`"wireframe": true` are exact-only (an ordinary pipeline has no wireframe overlay).
)";

// Removes the files of a flat folder, then the folder (the suite's scratch folder: files only).
void remove_flat_dir(const std::string& dir) {
    if (DIR* d = opendir(dir.c_str())) {
        std::vector<std::string> names;
        while (dirent* e = readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
        closedir(d);
        for (const auto& n : names) unlink((dir + "/" + n).c_str());
    }
    rmdir(dir.c_str());
}

struct Scratch {
    std::string dir;
    ~Scratch() {
        if (!dir.empty()) remove_flat_dir(dir);
    }
};

Status make_scratch(Scratch& s) {
    const char* t = std::getenv("TMPDIR");
    std::string tmpl = std::string(t && *t ? t : "/tmp") + "/facetex-scenes-XXXXXX";
    if (!mkdtemp(tmpl.data())) return Error(tmpl, "cannot create a scratch folder");
    s.dir = tmpl;
    return Status::success();
}

// A mipmapped scene's texture `name` (written in `out`) gets its levels 1..q of the oracle's chain (SPEC.md
// §5.11, make_mip_chain) beside it as `<stem>.mip<k>.png`, level 0 being the texture itself: a port uploads
// them, since glGenerateMipmap's filter is implementation-defined.
Status write_mip_levels(const std::string& out, const std::string& name, ConstImageView img) {
    const std::string stem = name.substr(0, name.rfind('.'));
    const std::vector<Texture> levels = make_mip_chain(make_texture(img));
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const Texture& t = levels[k];
        Image im(t.width, t.height, 4);
        for (std::size_t i = 0; i < t.texels.size(); ++i)
            for (int c = 0; c < 4; ++c) im.data[i * 4 + std::size_t(c)] = std::uint8_t(t.texels[i] >> (8 * c));
        if (Status st = save_png(out + "/" + stem + ".mip" + std::to_string(k + 1) + ".png", im.view()); !st) return st;
    }
    return Status::success();
}

// One scene into OUT/NAME (`out` = the staging path of NAME): inputs copied under fixed names, the scene
// file rewritten to them, then the oracle's outputs rendered from that scene file itself.
Status export_scene(const scene::SuiteScene& sc, const std::string& out, int threads) {
    auto specr = scene::scene_from_args(sc.args);
    if (!specr) return specr.error();
    const scene::SceneSpec& spec = *specr;
    if (Status st = make_directories(out); !st) return st;
    std::vector<std::string> meshes, textures;
    const bool one = spec.draws.size() == 1;
    const bool mip = spec.params.sampler.mip != MipFilter::none;
    for (std::size_t d = 0; d < spec.draws.size(); ++d) {
        const std::string tag = one ? std::string() : std::to_string(d);
        auto mesh = load_obj(spec.draws[d].mesh);
        if (!mesh) return mesh.error();
        // Per-material maps: copied as PNG (decoded pixels) under new names, the MTL rewritten to them.
        for (std::size_t m = 0; m < mesh->materials.size(); ++m)
            for (auto& [key, text] : mesh->materials[m].maps) {
                if (key != "map_Kd") continue;
                const std::size_t b = text.find_last_of(" \t");
                const std::string file = b == std::string::npos ? text : text.substr(b + 1);
                auto img = load_image(join_path(dir_name(spec.draws[d].mesh), file));
                if (!img) return img.error();
                const std::string name = "map" + tag + "_" + std::to_string(m) + ".png";
                if (Status st = save_png(out + "/" + name, img->view()); !st) return st;
                if (mip)
                    if (Status st = write_mip_levels(out, name, img->view()); !st) return st;
                text = (b == std::string::npos ? std::string() : text.substr(0, b + 1)) + name;
            }
        ObjWriteOptions wo;
        wo.mtl_name = "mesh" + tag + ".mtl";
        meshes.push_back("mesh" + tag + ".obj");
        if (Status st = write_obj(out + "/" + meshes.back(), *mesh, wo); !st) return st;
        textures.emplace_back();
        if (spec.draws[d].texture) {
            auto img = load_image(*spec.draws[d].texture);
            if (!img) return img.error();
            textures.back() = "texture" + tag + ".png";
            if (Status st = save_png(out + "/" + textures.back(), img->view()); !st) return st;
            if (mip)
                if (Status st = write_mip_levels(out, textures.back(), img->view()); !st) return st;
        }
    }
    const std::string scene_file = out + "/scene.json";
    if (Status st = write_file_atomic(scene_file, scene::scene_to_json(spec, meshes, textures)); !st) return st;
    auto ls = scene::open_scene(scene_file);
    if (!ls) return ls.error();
    Framebuffer fb, ref;
    scene::SceneAttributes attrs;
    if (Status st = scene::render_scene(*ls, fb, threads, false); !st) return st;
    if (Status st = scene::render_scene(*ls, ref, threads, true, &attrs); !st) return st;
    if (ref.color.data != fb.color.data || ref.depth != fb.depth)
        return Error(scene_file, "the reference path's image differs from the fast path's (a rasterizer bug)");
    if (Status st = save_png(out + "/oracle.png", fb.color.view()); !st) return st;
    const auto pfm = encode_depth_pfm(fb);
    if (Status st = write_file_atomic(out + "/depth.pfm", pfm.data(), pfm.size()); !st) return st;
    const auto bin = encode_attributes(attrs.attrs);
    return write_file_atomic(out + "/attributes.bin", bin.data(), bin.size());
}

int run_scenes(Args& args, Context& ctx) {
    const auto data = args.option("--data");
    const auto only = args.options("--scene");
    const bool force = args.flag("--force");
    const auto pos = args.positionals(1, 2);
    const std::string& verb = pos[0];
    if (verb != "export" && verb != "list") throw UsageError("expected export DIR or list, got '" + verb + "'");
    if (verb == "export" && pos.size() != 2) throw UsageError("scenes export: missing DIR");
    if (verb == "list" && pos.size() != 1) throw UsageError("scenes list takes no DIR");

    OutputDirOptions oo;
    oo.generator = "facetex scenes export";
    oo.force = force;
    oo.create_parents = true;
    std::optional<OutputDir> outdir;
    if (verb == "export") {
        outdir.emplace(pos[1], oo);
        if (Status st = outdir->check(); !st) return report(st.error());
    }
    Scratch scratch;
    if (Status st = make_scratch(scratch); !st) return report(st.error());
    std::vector<scene::SuiteScene> suite;
    if (Status st = scene::write_suite(scratch.dir, suite, data ? *data : std::string()); !st) return report(st.error());
    for (const std::string& n : only) {
        bool found = false;
        for (const auto& s : suite) found = found || s.name == n;
        if (!found) throw UsageError("--scene: no scene named '" + n + "' (see facetex scenes list)");
    }
    if (verb == "list") {
        std::string t;
        for (const auto& s : suite) t += s.name + (s.native ? "" : "\t(exact only)") + "\n";
        out(t);
        return kExitOk;
    }
    if (Status st = outdir->stage(); !st) return report(st.error());
    std::size_t n = 0;
    for (const auto& sc : suite) {
        bool want = only.empty();
        for (const std::string& o : only) want = want || o == sc.name;
        if (!want) continue;
        ctx.progress("scene " + sc.name);
        if (Status st = export_scene(sc, outdir->path(sc.name), ctx.threads); !st) return report(st.error());
        ++n;
    }
    if (Status st = write_file_atomic(outdir->path("README.md"), kReadme); !st) return report(st.error());
    if (Status st = outdir->commit(); !st) return report(st.error());
    report_output_dir(ctx, outdir->outcome(), pos[1]);
    ctx.info("wrote " + std::to_string(n) + " scenes and README.md -> " + pos[1]);
    return kExitOk;
}

RegisterCommand reg_scenes({"scenes", "write the oracle's scene suite as scene folders for GPU ports (SPEC.md 7.6)",
                     "usage: facetex scenes export DIR [--data DATA] [--scene NAME]... [--force]\n"
                     "       facetex scenes list [--data DATA]\n\n"
                     "export writes every scene of the oracle suite (SPEC.md section 7.5: the harness's procedural\n"
                     "scenes and the scene-file scenes with several draws) as DIR/NAME/{scene.json, mesh*.obj,\n"
                     "texture*.png, mip levels *.mip<k>.png of mipmapped scenes' textures, oracle.png, depth.pfm,\n"
                     "attributes.bin} and DIR/README.md, which says how a\n"
                     "port renders each scene.json and checks it with `facetex verify`. The same bytes on every\n"
                     "run; DIR is replaced whole, atomically.\n\n"
                     "  --data   the shared data folder: adds the spot cow and the Lee Perry-Smith head when it\n"
                     "           holds them\n"
                     "  --scene  only this scene (repeatable; names from `facetex scenes list`)\n"
                     "  --force  move a DIR that was not written by this command aside (DIR.old-N)\n",
                     run_scenes});

}  // namespace
}  // namespace facetex::cli
