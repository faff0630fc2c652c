// facetex synth (--mesh M.obj --texture T.png | --procedural) -o DIR [options]
#include "cli.hpp"

#include "facetex/head.hpp"
#include "facetex/io.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/synth.hpp"

namespace facetex::cli {
namespace {

int run_synth(Args& args, Context& ctx) {
    const bool procedural = args.flag("--procedural");
    auto mesh_path = args.option("--mesh");
    auto tex_path = args.option("--texture");
    const std::string dir = args.option_or("-o", args.option_or("--output", ""));
    const bool force = args.flag("--force");
    SynthOptions o;
    if (auto y = args.option("--yaw")) {
        auto v = parse_double_list(*y);
        if (!v) throw UsageError("--yaw: expected comma-separated degrees");
        o.yaws = *v;
        if (o.yaws.size() != 3) {
            o.names.clear();
            for (std::size_t i = 0; i < o.yaws.size(); ++i) o.names.push_back("view" + std::to_string(i));
        }
        o.gains.assign(o.yaws.size(), 1.0);
        if (o.yaws.size() == 3) o.gains = {0.85, 1.0, 1.15};
    }
    if (auto g = args.option("--gains")) {
        auto v = parse_double_list(*g);
        if (!v || v->size() != o.yaws.size()) throw UsageError("--gains: expected one gain per yaw");
        o.gains = *v;
    }
    o.size = static_cast<int>(args.option_int("--size", 16, 8192).value_or(1024));
    o.light = args.flag("--light");
    o.seed = static_cast<std::uint32_t>(args.option_int("--seed", 0, 0xFFFFFFFFll).value_or(1));
    o.supersample = static_cast<int>(args.option_int("--supersample", 1, 4).value_or(2));
    std::optional<double> strength;
    if (auto t = args.option("--template-deform")) {
        strength = parse_double(*t);
        if (!strength || !(*strength >= 0.0 && *strength <= 1.0))
            throw UsageError("--template-deform: expected a strength in [0, 1], got '" + *t + "'");
    }
    const auto tpl_map = args.option("--template-landmarks");
    args.positionals(0, 0);
    if (dir.empty()) throw UsageError("missing -o DIR");
    if (procedural == (mesh_path.has_value())) throw UsageError("give either --procedural or --mesh M.obj --texture T.png");
    if (mesh_path && !tex_path) throw UsageError("--mesh needs --texture T.png");
    if (tpl_map && !strength) throw UsageError("--template-landmarks needs --template-deform S");
    if (strength && mesh_path && !tpl_map)
        throw UsageError("--template-deform with --mesh needs --template-landmarks MAP.json (the mesh's ibug68 "
                         "landmark map, e.g. reference/landmarks/lee_perry_smith.ibug68.json)");
    o.threads = ctx.threads;

    // DIR first, before any work (io.hpp OutputDir: replaced whole, never deleting what facetex did not write).
    OutputDirOptions oo;
    oo.generator = "facetex synth";
    oo.force = force;
    oo.create_parents = true;
    OutputDir out(dir, oo);
    if (Status st = out.check(); !st) return report(st.error());

    Mesh mesh;
    Image tex;
    if (procedural) {
        mesh = procedural_head_mesh();
        tex = procedural_head_texture();
        Status st = out.stage();
        if (!st) return report(st.error());
        // The procedural subject is written too, so `facetex texture --mesh DIR/mesh.obj` can use it.
        Material m;
        m.name = "skin";
        m.Kd = glm::vec3(1.0f);
        m.has_Kd = true;
        m.maps.emplace_back("map_Kd", "texture.png");
        Mesh subject = mesh;
        subject.materials = {m};
        for (auto& t : subject.triangles) t.material = 0;
        ObjWriteOptions wo;
        wo.mtl_name = "mesh.mtl";
        st = write_obj(out.path("mesh.obj"), subject, wo);
        if (!st) return report(st.error());
        st = save_png(out.path("texture.png"), tex.view());
        if (!st) return report(st.error());
    } else {
        auto m = load_obj(*mesh_path);
        if (!m) return report(m.error());
        mesh = std::move(*m);
        auto t = load_image(*tex_path, 3);
        if (!t) return report(t.error());
        tex = std::move(*t);
    }
    if (strength) {
        TemplateOptions to;
        to.strength = *strength;
        to.texture_file = "texture.png";
        if (tpl_map) {
            auto map = load_mesh_landmarks(*tpl_map);
            if (!map) return report(map.error());
            if (Status st = check_mesh_landmarks(*map, mesh, *tpl_map); !st) return report(st.error());
            auto a = face_anchors_from_map(mesh, *map);
            if (!a) return report(Error(*tpl_map, a.error().message));
            to.anchors = *a;
        } else {
            to.anchors = procedural_head_anchors();
        }
        o.template_deform = to;
    }
    ctx.progress("rendering");
    Status st = out.stage();
    // The template's MTL names the original texture inside DIR: --procedural writes it above; with --mesh it
    // is written here, as decoded (the pixels the photos and truth renders were drawn with).
    if (st && strength && !procedural) st = save_png(out.path("texture.png"), tex.view());
    if (st) st = synthesize_capture(mesh, tex, o, out.staging_dir());
    if (st) st = out.commit();
    if (!st) return report(st.error());
    report_output_dir(ctx, out.outcome(), dir);
    ctx.info("wrote " + dir + "/{" + [&] {
        std::string s;
        for (std::size_t i = 0; i < o.names.size(); ++i) s += (i ? "," : "") + o.names[i];
        return s;
    }() + "}.png, matte/, cameras.json, truth/" + (procedural ? ", mesh.obj, texture.png" : "") +
              (strength ? std::string(procedural ? "" : ", texture.png") +
                              ", template.obj, template.mtl, template_pins.json, template_truth/"
                        : std::string()));
    return kExitOk;
}

RegisterCommand reg_synth({"synth", "render a synthetic three-view green-screen capture with exact cameras and truth",
                     "usage: facetex synth (--mesh M.obj --texture T.png | --procedural) -o DIR\n"
                     "                     [--yaw -45,0,45] [--gains 0.85,1,1.15] [--size 1024] [--seed S]\n"
                     "                     [--supersample K] [--light] [--force]\n"
                     "                     [--template-deform S [--template-landmarks MAP.json]]\n\n"
                     "Renders the textured mesh with the facetex rasterizer (K×K supersampled, default 2) onto an\n"
                     "uneven green backdrop (gradient, noise, soft shadow, green spill on edge pixels), one exposure\n"
                     "gain per view. Writes DIR/left.png, front.png, right.png, matte/ (true alpha), cameras.json,\n"
                     "and truth/ (unlit gain-1 renders from yaw -60..60 with masks and truth_cameras.json).\n"
                     "--light lights each photo by its own directional light (Lambert, ambient 0.3, diffuse 0.7;\n"
                     "in camera coordinates left (-0.45,0.50,0.74), front (0.30,0.35,0.89), right (0.55,0.15,0.82),\n"
                     "like captures/lps_lit); the truth stays unlit. cameras.json states each light.\n"
                     "--procedural uses the built-in procedural head and also writes DIR/mesh.obj, texture.png.\n"
                     "--template-deform S (0..1) also writes a template: the head deformed smoothly into another\n"
                     "person of the same topology (jaw +12 %, eye distance +8 %, nose +20 %, skull +10 %, scale\n"
                     "0.93, each times S; S = 0: the head itself) as DIR/template.obj + template.mtl (on\n"
                     "DIR/texture.png, the original texture), its pins in the photos (template_pins.json, for\n"
                     "facetex texture --align landmarks --landmarks) and template_truth/ (the truth views of the\n"
                     "template with the original texture). The features are found from --template-landmarks\n"
                     "(the mesh's ibug68 map; required with --mesh), or the procedural head's own (SPEC.md 6.14).\n"
                     "DIR is written whole (a staging directory beside it, renamed into place when complete): an\n"
                     "existing DIR is replaced only when empty or an earlier facetex synth output (other entries\n"
                     "in it are carried over); any other is refused before any work, unless --force, which\n"
                     "moves it aside to DIR.old-N.\n",
                     run_synth});

}  // namespace
}  // namespace facetex::cli
