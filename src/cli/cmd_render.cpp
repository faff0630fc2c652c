// facetex render MESH.obj [options] -o OUT.png — render a mesh with the reference rasterizer (SPEC.md §5).
#include "cli.hpp"
#include "scene_words.hpp"

#include "facetex/camera.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/mesh.hpp"
#include "facetex/obj.hpp"
#include "facetex/raster.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>

namespace facetex::cli {
namespace {

// The mesh is read by the obj stage's parser (OBJ/MTL, polygons triangulated, indices validated).
Result<Mesh> load_mesh_for_render(const std::string& path) { return load_obj(path); }

Rgba8 parse_rgba(const std::string& opt, const std::string& s, bool alpha_default_255) {
    auto v = parse_double_list(s);
    if (!v || (v->size() != 3 && v->size() != 4)) throw UsageError("option " + opt + ": expected R,G,B[,A] (0..255)");
    for (double d : *v)
        if (!(d >= 0 && d <= 255 && d == std::floor(d))) throw UsageError("option " + opt + ": components must be integers 0..255");
    Rgba8 c;
    c.r = static_cast<std::uint8_t>((*v)[0]);
    c.g = static_cast<std::uint8_t>((*v)[1]);
    c.b = static_cast<std::uint8_t>((*v)[2]);
    c.a = v->size() == 4 ? static_cast<std::uint8_t>((*v)[3]) : std::uint8_t(alpha_default_255 ? 255 : 0);
    return c;
}

int run(Args& args, Context& ctx) {
    const auto texture_path = args.option("--texture");
    const auto camera_spec = args.option("--camera");
    const auto camera_json = args.option("--camera-json");
    const std::string view_name = args.option_or("--view", "");
    const auto size = args.option("--size");
    const std::string filter = args.option_or("--filter", "bilinear");
    const std::string wrap = args.option_or("--wrap", "repeat");
    const std::string cull = args.option_or("--cull", "none");
    const std::string shade = args.option_or("--shade", "unlit");
    const auto light = args.option("--light");
    const bool wireframe = args.flag("--wireframe");
    const auto background = args.option("--background");
    const auto flat_color = args.option("--color");
    const auto depth_path = args.option("--depth");
    const bool lequal = args.flag("--lequal");
    const auto attributes_path = args.option("--attributes");
    const bool reference = args.flag("--reference") || bool(attributes_path);
    const auto out_path = args.option("-o");
    const auto pos = args.positionals(1, 1);
    if (!out_path) throw UsageError("missing -o OUT.png");
    if (camera_spec && camera_json) throw UsageError("give either --camera or --camera-json, not both");
    if (!view_name.empty() && !camera_json) throw UsageError("--view needs --camera-json");

    RenderParams rp;
    if (Status w = apply_scene_words(SceneWords{filter, wrap, cull, shade}, rp); !w)
        throw UsageError("option " + w.error().file + ": " + w.error().message);
    if (light) {
        auto v = parse_double_list(*light);
        if (!v || v->size() != 3) throw UsageError("option --light: expected x,y,z");
        rp.light_dir = glm::vec3(static_cast<float>((*v)[0]), static_cast<float>((*v)[1]), static_cast<float>((*v)[2]));
    }
    rp.wireframe = wireframe;
    if (lequal) rp.depth_func = DepthFunc::lequal;
    if (flat_color) rp.flat_color = parse_rgba("--color", *flat_color, true);
    const Rgba8 bg = background ? parse_rgba("--background", *background, true) : Rgba8{0, 0, 0, 0};
    OrbitSpec orbit;
    if (camera_spec) {
        auto o = parse_orbit_spec(*camera_spec);
        if (!o) throw UsageError("option --camera: " + o.error().message);
        orbit = *o;
    }
    std::optional<std::pair<int, int>> wh;
    if (size) {
        auto sz = parse_target_size(*size);
        if (!sz) throw UsageError("option --size: " + sz.error().message);
        wh = *sz;
    }

    auto mesh = load_mesh_for_render(pos[0]);
    if (!mesh) return report(mesh.error());
    Texture tex;
    if (texture_path) {
        auto img = load_image(*texture_path);
        if (!img) return report(img.error());
        tex = make_texture(img->view());
        rp.texture = &tex;
    }
    auto camr = scene_camera(mesh->positions, camera_json ? *camera_json : std::string(), view_name, wh, orbit);
    if (!camr) return report(camr.error());
    const Camera& cam = *camr;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.threads = ctx.threads;
    Framebuffer fb(cam.width, cam.height, bg);
    RenderStats stats;
    AttributeExport attrs;
    Status st = reference ? render_reference(*mesh, rp, fb, &stats, attributes_path ? &attrs : nullptr)
                          : render(*mesh, rp, fb, &stats);
    if (!st) return report(Error(pos[0], st.error().file + ": " + st.error().message));
    st = save_png(*out_path, fb.color.view());
    if (!st) return report(st.error());
    if (depth_path) {
        const auto pfm = encode_depth_pfm(fb);
        st = write_file_atomic(*depth_path, pfm.data(), pfm.size());
        if (!st) return report(st.error());
    }
    if (attributes_path) {
        const auto bin = encode_attributes(attrs);
        st = write_file_atomic(*attributes_path, bin.data(), bin.size());
        if (!st) return report(st.error());
    }
    std::uint64_t covered = 0;
    for (std::uint32_t id : fb.triangle_id) covered += id != kNoIndex;
    if (ctx.json) {
        Json j = Json::object();
        j.set("output", Json::string(*out_path));
        j.set("width", Json::number(cam.width));
        j.set("height", Json::number(cam.height));
        j.set("triangles", Json::number(double(stats.triangles_in)));
        j.set("triangles_clipped", Json::number(double(stats.triangles_clipped)));
        j.set("triangles_setup", Json::number(double(stats.triangles_setup)));
        j.set("triangles_culled", Json::number(double(stats.triangles_culled)));
        j.set("pixels_covered", Json::number(double(covered)));
        out(j.dump() + "\n");
    } else {
        ctx.info("rendered " + std::to_string(stats.triangles_in) + " triangles, " + std::to_string(covered) +
                 " pixels covered -> " + *out_path);
    }
    return kExitOk;
}

RegisterCommand reg({"render", "render a mesh with the bit-exact reference rasterizer",
                     "usage: facetex render MESH.obj [--texture T.png] [--camera yaw=DEG,pitch=DEG,dist=D,fov=DEG]\n"
                     "       [--camera-json C.json [--view NAME]] [--size WxH] [--filter nearest|bilinear]\n"
                     "       [--wrap repeat|clamp|mirror] [--cull none|back|front] [--shade unlit|color|flat|lambert]\n"
                     "       [--light x,y,z] [--color R,G,B] [--wireframe] [--background R,G,B[,A]] [--lequal]\n"
                     "       [--depth D.pfm] [--attributes A.bin] [--reference] [--threads N] -o OUT.png\n\n"
                     "Rasterizes MESH.obj by the rules of SPEC.md section 5 (8 sub-pixel bits, top-left fill rule,\n"
                     "homogeneous clipping, perspective-correct attributes, 8-bit bilinear weights) into an RGBA8\n"
                     "PNG whose alpha is coverage. The bytes are identical for any --threads and for --reference\n"
                     "(the slow per-pixel path).\n\n"
                     "  --camera       orbit camera around the mesh's bounding-box centre: eye = target +\n"
                     "                 dist*(cos(pitch)*sin(yaw), sin(pitch), cos(pitch)*cos(yaw)); defaults yaw=0,\n"
                     "                 pitch=0, fov=30 (vertical, degrees), dist = bounding radius / sin(fov/2)\n"
                     "  --camera-json  camera file (one camera, or a \"views\" array as in captures/*/cameras.json;\n"
                     "                 --view NAME picks one, default the first); its width/height are the image\n"
                     "                 size unless --size is given\n"
                     "  --size         image size (default 512x512)\n"
                     "  --shade        unlit: texture colour (default; --color without a texture); color: vertex\n"
                     "                 colours; flat: --color everywhere; lambert: (texture or --color) times\n"
                     "                 (0.3 + 0.7*max(n.l, 0)) with --light the world direction toward the light\n"
                     "                 (default 0,0,1)\n"
                     "  --color        flat colour (default 200,200,200)\n"
                     "  --wireframe    overlay mesh edges (1 px, black) on the visible surface\n"
                     "  --background   clear colour (default 0,0,0,0: transparent black)\n"
                     "  --lequal       depth test LEQUAL instead of LESS\n"
                     "  --depth        also write the depth buffer as PFM (binary32 window depth, 1 = far)\n"
                     "  --reference    use the slow reference rasterizer (same bytes, for cross-checking)\n"
                     "  --attributes   also write each written fragment's interpolated attributes (u, v, colour or\n"
                     "                 normal) and their per-pixel derivatives (facetex-attributes format, raster.hpp\n"
                     "                 AttributeExport; implies --reference; the PNG and depth bytes are unchanged)\n",
                     run});

}  // namespace
}  // namespace facetex::cli
