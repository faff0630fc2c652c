// facetex render MESH.obj [options] -o OUT.png — render a mesh with the reference rasterizer (SPEC.md §5).
#include "cli.hpp"
#include "scene.hpp"  // src/cli/scene: scene files (--scene)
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
#include <optional>
#include <string>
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

// The options of one `facetex render`, as given. Read all at once, before positionals() (which rejects any
// option nobody asked for), in the order of the usage errors they can raise.
struct RenderOptions {
    std::optional<std::string> texture, camera, camera_json, size, light, background, color, depth, attributes, out, scene;
    std::string view, filter, wrap, cull, shade, srgb, blend, lod_bias, min_lod, max_lod, mesh;
    bool wireframe = false, lequal = false, reference = false;
};

RenderOptions read_options(Args& args) {
    RenderOptions o;
    o.texture = args.option("--texture");
    o.camera = args.option("--camera");
    o.camera_json = args.option("--camera-json");
    o.view = args.option_or("--view", "");
    o.size = args.option("--size");
    o.filter = args.option_or("--filter", "bilinear");
    o.wrap = args.option_or("--wrap", "repeat");
    o.cull = args.option_or("--cull", "none");
    o.shade = args.option_or("--shade", "unlit");
    o.srgb = args.option_or("--srgb", "none");
    o.blend = args.option_or("--blend", "none");
    o.lod_bias = args.option_or("--lod-bias", "0");
    o.min_lod = args.option_or("--min-lod", "-1000");
    o.max_lod = args.option_or("--max-lod", "1000");
    o.light = args.option("--light");
    o.wireframe = args.flag("--wireframe");
    o.background = args.option("--background");
    o.color = args.option("--color");
    o.depth = args.option("--depth");
    o.lequal = args.flag("--lequal");
    o.attributes = args.option("--attributes");
    o.reference = args.flag("--reference") || bool(o.attributes);
    o.out = args.option("-o");
    o.scene = args.option("--scene");
    if (o.scene) {
        // The scene file holds everything but the outputs and the path choice (SPEC.md §7.6).
        const std::pair<const char*, bool> given[] = {
            {"--texture", bool(o.texture)}, {"--camera", bool(o.camera)}, {"--camera-json", bool(o.camera_json)},
            {"--view", !o.view.empty()}, {"--size", bool(o.size)}, {"--filter", o.filter != "bilinear"},
            {"--wrap", o.wrap != "repeat"}, {"--cull", o.cull != "none"}, {"--shade", o.shade != "unlit"},
            {"--light", bool(o.light)}, {"--wireframe", o.wireframe}, {"--background", bool(o.background)},
            {"--color", bool(o.color)}, {"--lequal", o.lequal}, {"--srgb", o.srgb != "none"},
            {"--blend", o.blend != "none"}, {"--lod-bias", o.lod_bias != "0"}, {"--min-lod", o.min_lod != "-1000"},
            {"--max-lod", o.max_lod != "1000"}};
        for (const auto& [name, on] : given)
            if (on) throw UsageError(std::string(name) + " cannot be given with --scene (the scene file holds it)");
        args.positionals(0, 0);
    } else {
        o.mesh = args.positionals(1, 1)[0];
    }
    if (!o.out) throw UsageError("missing -o OUT.png");
    if (o.camera && o.camera_json) throw UsageError("give either --camera or --camera-json, not both");
    if (!o.view.empty() && !o.camera_json) throw UsageError("--view needs --camera-json");
    return o;
}

// The render state of the options (scene words, light, wireframe, depth test, flat colour); throws UsageError.
// The camera, the texture and the thread count are set by the caller.
RenderParams render_params(const RenderOptions& o) {
    RenderParams rp;
    if (Status w = apply_scene_words(SceneWords{o.filter, o.wrap, o.cull, o.shade, o.srgb, o.blend, o.lod_bias, o.min_lod, o.max_lod}, rp); !w)
        throw UsageError("option " + w.error().file + ": " + w.error().message);
    if (o.light) {
        auto v = parse_double_list(*o.light);
        if (!v || v->size() != 3) throw UsageError("option --light: expected x,y,z");
        rp.light_dir = glm::vec3(static_cast<float>((*v)[0]), static_cast<float>((*v)[1]), static_cast<float>((*v)[2]));
    }
    rp.wireframe = o.wireframe;
    if (o.lequal) rp.depth_func = DepthFunc::lequal;
    if (o.color) rp.flat_color = parse_rgba("--color", *o.color, true);
    return rp;
}

// --camera and --size, parsed (throws UsageError); the camera itself needs the mesh (scene_camera).
struct CameraOptions {
    OrbitSpec orbit;
    std::optional<std::pair<int, int>> size;
};

CameraOptions camera_options(const RenderOptions& o) {
    CameraOptions c;
    if (o.camera) {
        auto orbit = parse_orbit_spec(*o.camera);
        if (!orbit) throw UsageError("option --camera: " + orbit.error().message);
        c.orbit = *orbit;
    }
    if (o.size) {
        auto sz = parse_target_size(*o.size);
        if (!sz) throw UsageError("option --size: " + sz.error().message);
        c.size = *sz;
    }
    return c;
}

// The PNG, then the depth PFM and the attribute file when asked; the first error stops.
Status write_outputs(const RenderOptions& o, const Framebuffer& fb, const AttributeExport& attrs) {
    Status st = save_png(*o.out, fb.color.view());
    if (!st) return st;
    if (o.depth) {
        const auto pfm = encode_depth_pfm(fb);
        st = write_file_atomic(*o.depth, pfm.data(), pfm.size());
        if (!st) return st;
    }
    if (o.attributes) {
        const auto bin = encode_attributes(attrs);
        st = write_file_atomic(*o.attributes, bin.data(), bin.size());
        if (!st) return st;
    }
    return Status::success();
}

// The draw's counters: one JSON document on stdout with --json, else one line on stderr.
void print_summary(const Context& ctx, const RenderOptions& o, const Camera& cam, const RenderStats& stats,
                   const Framebuffer& fb) {
    std::uint64_t covered = 0;
    for (std::uint32_t id : fb.triangle_id) covered += id != kNoIndex;
    if (ctx.json) {
        Json j = Json::object();
        j.set("output", Json::string(*o.out));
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
                 " pixels covered -> " + *o.out);
    }
}

// --scene S.json: every draw of the scene file in order into one framebuffer (scene.hpp render_scene).
int run_scene(const RenderOptions& o, Context& ctx) {
    auto ls = scene::open_scene(*o.scene);
    if (!ls) return report(ls.error());
    Framebuffer fb;
    RenderStats stats;
    scene::SceneAttributes attrs;
    Status st = scene::render_scene(*ls, fb, ctx.threads, o.reference, o.attributes ? &attrs : nullptr, &stats);
    if (!st) return report(st.error());
    st = write_outputs(o, fb, attrs.attrs);
    if (!st) return report(st.error());
    print_summary(ctx, o, ls->camera, stats, fb);
    return kExitOk;
}

int run_render(Args& args, Context& ctx) {
    const RenderOptions o = read_options(args);
    if (o.scene) return run_scene(o, ctx);
    RenderParams rp = render_params(o);
    const Rgba8 bg = o.background ? parse_rgba("--background", *o.background, true) : Rgba8{0, 0, 0, 0};
    const CameraOptions co = camera_options(o);

    auto mesh = load_mesh_for_render(o.mesh);
    if (!mesh) return report(mesh.error());
    Texture tex;
    if (o.texture) {
        auto img = load_image(*o.texture);
        if (!img) return report(img.error());
        tex = make_texture(img->view());
        rp.texture = &tex;
    }
    auto camr = scene_camera(mesh->positions, o.camera_json ? *o.camera_json : std::string(), o.view, co.size, co.orbit);
    if (!camr) return report(camr.error());
    const Camera& cam = *camr;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.threads = ctx.threads;
    Framebuffer fb(cam.width, cam.height, bg);
    RenderStats stats;
    AttributeExport attrs;
    Status st = o.reference ? render_reference(*mesh, rp, fb, &stats, o.attributes ? &attrs : nullptr)
                            : render(*mesh, rp, fb, &stats);
    if (!st) return report(Error(o.mesh, st.error().file + ": " + st.error().message));
    st = write_outputs(o, fb, attrs);
    if (!st) return report(st.error());
    print_summary(ctx, o, cam, stats, fb);
    return kExitOk;
}

RegisterCommand reg_render({"render", "render a mesh with the bit-exact reference rasterizer",
                     "usage: facetex render MESH.obj [--texture T.png] [--camera yaw=DEG,pitch=DEG,dist=D,fov=DEG]\n"
                     "       [--camera-json C.json [--view NAME]] [--size WxH] [--filter nearest|bilinear|trilinear|...]\n"
                     "       [--srgb none|texture|target|both] [--blend none|alpha] [--lod-bias B] [--min-lod L] [--max-lod L]\n"
                     "       [--wrap repeat|clamp|mirror] [--cull none|back|front] [--shade unlit|color|flat|lambert]\n"
                     "       [--light x,y,z] [--color R,G,B] [--wireframe] [--background R,G,B[,A]] [--lequal]\n"
                     "       [--depth D.pfm] [--attributes A.bin] [--reference] [--threads N] -o OUT.png\n"
                     "       facetex render --scene S.json [--depth D.pfm] [--attributes A.bin] [--reference] -o OUT.png\n\n"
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
                     "  --scene        a scene file (SPEC.md section 7.6): meshes, textures, camera, size and every\n"
                     "                 option above in one JSON document, several draws with model matrices\n"
                     "  --size         image size (default 512x512)\n"
                     "  --shade        unlit: texture colour (default; --color without a texture); color: vertex\n"
                     "                 colours; flat: --color everywhere; lambert: (texture or --color) times\n"
                     "                 (0.3 + 0.7*max(n.l, 0)) with --light the world direction toward the light\n"
                     "                 (default 0,0,1)\n"
                     "  --filter       nearest, bilinear (default), trilinear (= linear-mipmap-linear),\n"
                     "                 nearest-mipmap-nearest, linear-mipmap-nearest, nearest-mipmap-linear: the\n"
                     "                 oracle's own 2x2-box mip chain and the LOD of the exact derivatives (SPEC 5.11)\n"
                     "  --lod-bias     added to the LOD (levels, -16..16); --min-lod / --max-lod clamp it\n"
                     "  --srgb         texture: decode the texture as sRGB before filtering; target: encode the\n"
                     "                 output as sRGB; both (SPEC 5.12)\n"
                     "  --blend        alpha: source*alpha + destination*(1-alpha) over the background, the\n"
                     "                 alpha of the texture or of --color R,G,B,A (SPEC 5.13)\n"
                     "  --color        flat colour (default 200,200,200)\n"
                     "  --wireframe    overlay mesh edges (1 px, black) on the visible surface\n"
                     "  --background   clear colour (default 0,0,0,0: transparent black)\n"
                     "  --lequal       depth test LEQUAL instead of LESS\n"
                     "  --depth        also write the depth buffer as PFM (binary32 window depth, 1 = far)\n"
                     "  --reference    use the slow reference rasterizer (same bytes, for cross-checking)\n"
                     "  --attributes   also write each written fragment's interpolated attributes (u, v, colour or\n"
                     "                 normal) and their per-pixel derivatives (facetex-attributes format, raster.hpp\n"
                     "                 AttributeExport; implies --reference; the PNG and depth bytes are unchanged)\n",
                     run_render});

}  // namespace
}  // namespace facetex::cli
