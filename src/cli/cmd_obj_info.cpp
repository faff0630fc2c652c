// facetex obj-info FILE.obj [--json] [--strict] [--warnings N]
#include "cli.hpp"

#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/sha256.hpp"

namespace facetex::cli {
namespace {

// SHA-256 of the mesh's canonical OBJ text (encode_obj): equal hashes mean equal meshes, field by field.
std::string mesh_hash(const Mesh& m) {
    const std::string text = encode_obj(m, m.materials.empty() ? "" : "m.mtl") + encode_mtl(m.materials);
    return sha256_hex(text.data(), text.size());
}

int run_obj_info(Args& args, Context& ctx) {
    const bool json = args.flag("--json") || ctx.json;
    ObjOptions opt;
    opt.strict = args.flag("--strict");
    const bool hash = args.flag("--hash");
    const long long shown = args.option_int("--warnings", 0, 1000000).value_or(10);
    opt.max_warnings = static_cast<std::size_t>(shown);
    opt.threads = ctx.threads;
    auto pos = args.positionals(1, 1);
    auto r = load_obj_file(pos[0], opt);
    if (!r) return report(r.error());
    const Mesh& m = r->mesh;
    struct Count {
        const char* name;
        std::uint64_t n;
    };
    const Count counts[] = {{"vertices", m.positions.size()},   {"texcoords", m.texcoords.size()},
                            {"normals", m.normals.size()},      {"colors", m.colors.size()},
                            {"triangles", m.triangles.size()},  {"polygons", r->polygons},
                            {"lines", r->line_elements},        {"line_segments", m.lines.size()},
                            {"points", m.points.size()},        {"objects", m.objects.size()},
                            {"groups", m.groups.size()},        {"materials", m.materials.size()},
                            {"warnings", r->warning_count}};
    if (json) {
        Json j = Json::object();
        j.set("file", Json::string(pos[0]));
        j.set("strict", Json::boolean(opt.strict));
        for (const Count& c : counts) j.set(c.name, Json::number(static_cast<double>(c.n)));
        Json w = Json::array();
        for (const auto& x : r->warnings) {
            Json e = Json::object();
            e.set("file", Json::string(x.file));
            e.set("line", Json::number(static_cast<double>(x.line)));
            e.set("column", Json::number(static_cast<double>(x.column)));
            e.set("message", Json::string(x.message));
            w.push(e);
        }
        j.set("first_warnings", w);
        if (hash) j.set("mesh_sha256", Json::string(mesh_hash(m)));
        out(j.dump() + "\n");
    } else {
        std::string s = "file: " + pos[0] + "\n";
        for (const Count& c : counts) s += std::string(c.name) + ": " + std::to_string(c.n) + "\n";
        if (hash) s += "mesh_sha256: " + mesh_hash(m) + "\n";
        for (const auto& x : r->warnings) s += "  " + x.to_string() + "\n";
        if (r->warning_count > r->warnings.size())
            s += "  ... " + std::to_string(r->warning_count - r->warnings.size()) + " more warnings\n";
        out(s);
    }
    return kExitOk;
}

RegisterCommand reg_obj_info({"obj-info", "parse an OBJ (and its MTL files) and print element counts and warnings",
                     "usage: facetex obj-info FILE.obj [--json] [--strict] [--warnings N] [--hash] [--threads N]\n\n"
                     "Parses FILE.obj like every facetex command that reads a mesh and prints the counts:\n"
                     "vertices, texcoords, normals, colors, triangles (after triangulation), polygons ('f'),\n"
                     "lines ('l' statements), line_segments, points, objects, groups, materials, warnings,\n"
                     "then the first N warnings (default 10) with FILE:LINE:COL.\n"
                     "--hash adds mesh_sha256, the SHA-256 of the mesh written back as OBJ+MTL text (equal\n"
                     "hashes = identical meshes, for comparing builds, machines and thread counts).\n"
                     "--strict rejects anything outside the OBJ specification (see SPEC.md section 1).\n"
                     "Exit 0 ok, 1 data error (FILE:LINE:COL: error: ...), 2 usage error.\n",
                     run_obj_info});

}  // namespace
}  // namespace facetex::cli
