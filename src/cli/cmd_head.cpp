// facetex head -o DIR [--texture-size N] [--seed S] [--columns N] [--rows N] [--checker N]
#include "cli.hpp"

#include "facetex/head.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/sha256.hpp"

namespace facetex::cli {
namespace {

// A DIR written by facetex head before output markers existed: head.json says so and names its files.
std::optional<std::vector<std::string>> unmarked_head_output(const std::string& dir) {
    auto j = load_json(dir + "/head.json");
    if (!j) return std::nullopt;
    const Json* g = j->find("generator");
    if (!g || !g->is_string() || g->as_string() != "facetex head") return std::nullopt;
    std::vector<std::string> files = {"head.json", "texture.png"};
    if (j->find("checker")) files.push_back("checker.png");
    return files;
}

int run_head(Args& args, Context& ctx) {
    auto dir = args.option("-o");
    if (!dir) dir = args.option("--output");
    HeadParams hp;
    hp.texture_size = static_cast<int>(args.option_int("--texture-size", 16, 8192).value_or(1024));
    hp.seed = static_cast<std::uint32_t>(args.option_int("--seed", 0, 4294967295ll).value_or(1));
    hp.columns = static_cast<int>(args.option_int("--columns", 8, 4096).value_or(128));
    hp.rows = static_cast<int>(args.option_int("--rows", 8, 4096).value_or(64));
    const auto checker = args.option_int("--checker", 1, 4096);
    const bool force = args.flag("--force");
    args.positionals(0, 0);
    if (!dir) throw UsageError("missing -o DIR");
    if (hp.columns % 4 != 0) throw UsageError("--columns must be a multiple of 4");
    if (hp.rows % 2 != 0) throw UsageError("--rows must be even");
    if (checker && *checker > hp.texture_size) throw UsageError("--checker must be at most --texture-size");

    // DIR first, before any work (io.hpp OutputDir: replaced whole, never deleting what facetex did not write).
    OutputDirOptions oo;
    oo.generator = "facetex head";
    oo.force = force;
    oo.create_parents = true;
    oo.unmarked_files = unmarked_head_output;
    OutputDir output(*dir, oo);
    if (auto s = output.check(); !s) return report(s.error());

    const Mesh mesh = procedural_head_mesh(hp);
    const ProceduralHeadStats st = mesh_topology_stats(mesh);
    const Image tex = procedural_head_texture(hp);
    if (auto s = output.stage(); !s) return report(s.error());
    if (auto s = save_png(output.path("texture.png"), tex.view()); !s) return report(s.error());
    Json j = Json::object();
    j.set("generator", Json::string("facetex head"));
    j.set("columns", Json::number(hp.columns));
    j.set("rows", Json::number(hp.rows));
    j.set("seed", Json::number(hp.seed));
    j.set("vertices", Json::number(static_cast<double>(st.vertices)));
    j.set("triangles", Json::number(static_cast<double>(st.triangles)));
    j.set("texcoords", Json::number(static_cast<double>(st.texcoords)));
    j.set("boundary_edges", Json::number(static_cast<double>(st.boundary_edges)));
    j.set("nonmanifold_edges", Json::number(static_cast<double>(st.nonmanifold_edges)));
    j.set("inconsistent_edges", Json::number(static_cast<double>(st.inconsistent_edges)));
    j.set("closed", Json::boolean(st.boundary_edges == 0 && st.nonmanifold_edges == 0));
    j.set("volume", Json::number(st.volume));
    Json lo = Json::array(), hi = Json::array();
    for (int k = 0; k < 3; ++k) {
        lo.push(Json::number(st.bbox_min[k]));
        hi.push(Json::number(st.bbox_max[k]));
    }
    j.set("bbox_min", lo);
    j.set("bbox_max", hi);
    Json t = Json::object();
    t.set("file", Json::string("texture.png"));
    t.set("width", Json::number(tex.width));
    t.set("height", Json::number(tex.height));
    t.set("sha256_pixels", Json::string(sha256_hex(tex.data.data(), tex.data.size())));
    j.set("texture", t);
    if (checker) {
        const std::uint8_t a[3] = {235, 235, 235}, b[3] = {40, 40, 40}, line[3] = {220, 30, 30};
        const int cells = static_cast<int>(*checker);
        const Image ck = procedural_checker_texture(hp.texture_size, hp.texture_size, cells, cells, a, b, line);
        if (auto s = save_png(output.path("checker.png"), ck.view()); !s) return report(s.error());
        Json c = Json::object();
        c.set("file", Json::string("checker.png"));
        c.set("cells", Json::number(cells));
        c.set("sha256_pixels", Json::string(sha256_hex(ck.data.data(), ck.data.size())));
        j.set("checker", c);
    }
    const std::string text = j.dump() + "\n";
    if (auto s = write_file_atomic(output.path("head.json"), text); !s) return report(s.error());
    if (auto s = output.commit(); !s) return report(s.error());
    report_output_dir(ctx, output.outcome(), *dir);
    if (ctx.json) out(text);
    else ctx.info("wrote " + *dir + "/texture.png and " + *dir + "/head.json (" + std::to_string(st.triangles) +
                  " triangles, closed: " + (st.boundary_edges == 0 ? "yes" : "no") + ")");
    return kExitOk;
}

RegisterCommand reg_head({"head", "write the procedural head's texture and mesh statistics",
                     "usage: facetex head -o DIR [--texture-size N] [--seed S] [--columns N] [--rows N] "
                     "[--checker CELLS] [--force]\n\n"
                     "Generates the built-in procedural head (SPEC.md 3.5: a closed, counter-clockwise, +Z-facing,\n"
                     "+Y-up head sized like the Lee Perry-Smith scan, no external files) and writes\n"
                     "  DIR/texture.png  its skin texture (RGB, N x N, default 1024; --seed changes the noise)\n"
                     "  DIR/head.json    vertex/triangle/texcoord counts, edge-manifold checks, signed volume,\n"
                     "                   bounding box and the SHA-256 of the texture's pixel bytes\n"
                     "  DIR/checker.png  with --checker CELLS: a CELLS x CELLS checkerboard of the same size\n"
                     "--columns (multiple of 4, default 128) and --rows (even, default 64) set the mesh grid:\n"
                     "triangles = 2 * columns * (rows - 1). DIR is written whole (a staging directory beside\n"
                     "it, renamed into place when complete): an existing DIR is replaced only when empty or an\n"
                     "earlier facetex head output (other entries in it are carried over); any other is refused\n"
                     "before any work, unless --force, which moves it aside to DIR.old-N.\n",
                     run_head});

}  // namespace
}  // namespace facetex::cli
