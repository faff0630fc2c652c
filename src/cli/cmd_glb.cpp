// facetex glb MESH.obj --texture T.png -o OUT.glb — a textured OBJ as one glTF 2.0 binary (facetex/gltf.hpp).
#include "cli.hpp"

#include "facetex/gltf.hpp"
#include "facetex/obj.hpp"

namespace facetex::cli {
namespace {

int run_glb(Args& args, Context& ctx) {
    const auto texture = args.option("--texture");
    const auto out_path = args.option("-o");
    const std::string mesh_path = args.positionals(1, 1)[0];
    if (!texture) throw UsageError("missing --texture T.png");
    if (!out_path) throw UsageError("missing -o OUT.glb");
    ObjOptions opt;
    opt.threads = ctx.threads;
    auto mesh = load_obj(mesh_path, opt);
    if (!mesh) return report(mesh.error());
    if (Status st = write_glb(*out_path, *mesh, *texture, mesh_path); !st) return report(st.error());
    ctx.info("wrote " + *out_path);
    return kExitOk;
}

RegisterCommand reg_glb({"glb", "write a textured OBJ as a glTF 2.0 binary (.glb) with the texture embedded",
                     "usage: facetex glb MESH.obj --texture T.png -o OUT.glb [--threads N]\n\n"
                     "Writes OUT.glb (atomically): MESH.obj's triangles de-indexed into glTF vertices (POSITION,\n"
                     "NORMAL, TEXCOORD_0 with v flipped to glTF's top-left origin), T.png embedded (another\n"
                     "image format facetex reads is re-encoded as PNG) and one unlit material\n"
                     "(KHR_materials_unlit) showing it: what facetex texture writes as OUTDIR/model.glb.\n"
                     "The normals are the OBJ's vn when every corner has one, else the bake's vertex normals.\n"
                     "Lines, points and the OBJ's own materials are not written. SPEC.md section 1.8.\n"
                     "Errors (exit 1, nothing written): a missing or undecodable texture, a mesh without\n"
                     "triangles or without any texture coordinates (vt), NaN or infinite coordinates.\n"
                     "Exit 0 ok, 1 data error, 2 usage error.\n",
                     run_glb});

}  // namespace
}  // namespace facetex::cli
