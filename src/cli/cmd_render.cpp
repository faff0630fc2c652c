// facetex render MESH.obj [options] -o OUT.png — render a mesh with the reference rasterizer (SPEC.md §5).
#include "cli.hpp"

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
    if (filter == "nearest") rp.sampler.filter = Filter::nearest;
    else if (filter != "bilinear") throw UsageError("option --filter: expected nearest or bilinear");
    if (wrap == "clamp") rp.sampler.wrap = Wrap::clamp;
    else if (wrap == "mirror") rp.sampler.wrap = Wrap::mirror;
    else if (wrap != "repeat") throw UsageError("option --wrap: expected repeat, clamp or mirror");
    if (cull == "back") rp.cull = Cull::back;
    else if (cull == "front") rp.cull = Cull::front;
    else if (cull != "none") throw UsageError("option --cull: expected none, back or front");
    if (shade == "color") rp.shade = Shade::color;
    else if (shade == "flat") rp.shade = Shade::flat;
    else if (shade == "lambert") rp.shade = Shade::lambert;
    else if (shade != "unlit") throw UsageError("option --shade: expected unlit, color, flat or lambert");
    if (light) {
        auto v = parse_double_list(*light);
        if (!v || v->size() != 3) throw UsageError("option --light: expected x,y,z");
        rp.light_dir = glm::vec3(static_cast<float>((*v)[0]), static_cast<float>((*v)[1]), static_cast<float>((*v)[2]));
    }
    rp.wireframe = wireframe;
    if (lequal) rp.depth_func = DepthFunc::lequal;
    if (flat_color) rp.flat_color = parse_rgba("--color", *flat_color, true);
    const Rgba8 bg = background ? parse_rgba("--background", *background, true) : Rgba8{0, 0, 0, 0};
    double yaw = 0, pitch = 0, dist = 0, fov = 30;
    if (camera_spec) {
        std::string_view s = *camera_spec;
        while (!s.empty()) {
            const std::size_t comma = s.find(',');
            const std::string_view item = s.substr(0, comma);
            s = comma == std::string_view::npos ? std::string_view() : s.substr(comma + 1);
            const std::size_t eq = item.find('=');
            const std::string key(item.substr(0, eq));
            const auto val = eq == std::string_view::npos ? std::nullopt : parse_double(std::string(item.substr(eq + 1)));
            if (!val || !std::isfinite(*val)) throw UsageError("option --camera: expected KEY=NUMBER items, got '" + std::string(item) + "'");
            if (key == "yaw") yaw = *val;
            else if (key == "pitch") {
                if (!(*val >= -89.9 && *val <= 89.9)) throw UsageError("option --camera: pitch must be in [-89.9, 89.9]");
                pitch = *val;
            } else if (key == "dist") {
                if (!(*val > 0)) throw UsageError("option --camera: dist must be > 0");
                dist = *val;
            } else if (key == "fov") {
                if (!(*val > 0 && *val < 180)) throw UsageError("option --camera: fov must be in (0, 180)");
                fov = *val;
            } else {
                throw UsageError("option --camera: unknown key '" + key + "' (yaw, pitch, dist, fov)");
            }
        }
    }
    std::optional<std::pair<int, int>> wh;
    if (size) {
        wh = parse_size(*size);
        if (!wh || wh->first > raster_limits::kMaxTarget || wh->second > raster_limits::kMaxTarget)
            throw UsageError("option --size: expected WxH, each 1.." + std::to_string(raster_limits::kMaxTarget));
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
    Camera cam;
    if (camera_json) {
        auto c = load_camera(*camera_json, view_name);
        if (!c) return report(c.error());
        cam = *c;
        if (wh) {
            cam.width = wh->first;
            cam.height = wh->second;
        }
    } else {
        glm::vec3 lo(0.0f), hi(0.0f);
        if (!mesh->positions.empty()) {
            lo = hi = mesh->positions[0];
            for (const glm::vec3& p : mesh->positions) {
                lo = glm::vec3(std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z));
                hi = glm::vec3(std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z));
            }
        }
        const int w = wh ? wh->first : 512, h = wh ? wh->second : 512;
        cam = orbit_camera(lo, hi, yaw, pitch, dist, fov, w, h);
    }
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
