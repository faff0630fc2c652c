// glTF 2.0 output (facetex/gltf.hpp, SPEC.md §1.8): the .glb parsed back byte by byte (container, JSON,
// accessors, de-indexing, v flip, normals), a golden SHA-256, bad inputs through `facetex glb`, the texture
// job's model.glb, and two outside checks when their tools are installed: the Khronos glTF-Validator (npm
// gltf-validator, found through FACETEX_GLTF_VALIDATOR) and f3d under Xvfb. Neither is installed in CI (npm
// is not reachable there, f3d is opt-in: README "glTF output"), so those two skip with a message even in CI.
#include "test_support.hpp"

#include "facetex/gltf.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/obj.hpp"
#include "facetex/sha256.hpp"
#include "facetex/texture.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace facetex;
using facetex::test::run_cli;
using facetex::test::TempDir;

namespace {

// A quad (two fan triangles) and a triangle above it whose corner at position 4 uses another texcoord (a UV
// seam: one position, two vertices); no two coordinates mirror each other, so a swapped axis or an unflipped
// v shows. Every corner has a normal (vn 1 is not unit length: it must come out normalised).
const char* kFixtureObj =
    "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 1 2 0.5\n"
    "vt 0 0\nvt 1 0\nvt 1 0.5\nvt 0 0.5\nvt 0.5 1\nvt 0.25 0.3\n"
    "vn 0 0 2\nvn 0 0.6 0.8\n"
    "f 1/1/1 2/2/1 3/3/1 4/4/1\nf 4/6/2 3/3/1 5/5/2\n";

Mesh fixture_mesh(const char* obj = kFixtureObj) {
    auto r = parse_obj(obj, "fixture.obj");
    REQUIRE(r.ok());
    return r->mesh;
}

// A 4×4 RGB texture, top two rows red, bottom two rows blue (row 0 = top), one green texel top-left.
std::vector<std::uint8_t> fixture_png() {
    Image img(4, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            std::uint8_t* p = img.pixel(x, y);
            p[0] = y < 2 ? 220 : 20;
            p[1] = (x == 0 && y == 0) ? 200 : 20;
            p[2] = y < 2 ? 20 : 220;
        }
    return encode_png(img.view());
}

std::uint32_t u32_at(const std::vector<std::uint8_t>& d, std::size_t i) {
    return std::uint32_t(d[i]) | (std::uint32_t(d[i + 1]) << 8) | (std::uint32_t(d[i + 2]) << 16) |
           (std::uint32_t(d[i + 3]) << 24);
}

// A .glb split as the header describes it, every length checked against the file.
struct Glb {
    std::string json_text;
    Json doc;
    std::vector<std::uint8_t> bin;
    std::size_t bin_chunk_length = 0;
};

Glb parse_glb(const std::vector<std::uint8_t>& f) {
    Glb g;
    REQUIRE(f.size() >= 28);
    CHECK(u32_at(f, 0) == 0x46546C67u);
    CHECK(u32_at(f, 4) == 2u);
    REQUIRE(u32_at(f, 8) == f.size());
    const std::uint32_t jl = u32_at(f, 12);
    CHECK(jl % 4 == 0);
    CHECK(u32_at(f, 16) == 0x4E4F534Au);
    REQUIRE(20 + std::size_t(jl) + 8 <= f.size());
    g.json_text.assign(reinterpret_cast<const char*>(&f[20]), jl);
    const std::size_t b = 20 + jl;
    g.bin_chunk_length = u32_at(f, b);
    CHECK(g.bin_chunk_length % 4 == 0);
    CHECK(u32_at(f, b + 4) == 0x004E4942u);
    REQUIRE(b + 8 + g.bin_chunk_length == f.size());
    g.bin.assign(f.begin() + static_cast<std::ptrdiff_t>(b + 8), f.end());
    auto doc = parse_json(g.json_text, "glb json");
    REQUIRE(doc.ok());
    g.doc = *doc;
    return g;
}

const Json& at(const Json& j, const char* key) {
    const Json* v = j.find(key);
    INFO(key);
    REQUIRE(v != nullptr);
    return *v;
}
std::size_t num_at(const Json& j, const char* key) { return static_cast<std::size_t>(at(j, key).as_number()); }

// The bytes of accessor i's bufferView (accessors here have no byteOffset and no byteStride).
std::vector<std::uint8_t> view_bytes(const Glb& g, std::size_t accessor) {
    const Json& a = at(g.doc, "accessors")[accessor];
    CHECK(a.find("byteOffset") == nullptr);
    const Json& v = at(g.doc, "bufferViews")[num_at(a, "bufferView")];
    const std::size_t off = num_at(v, "byteOffset"), len = num_at(v, "byteLength");
    REQUIRE(off + len <= g.bin.size());
    return std::vector<std::uint8_t>(g.bin.begin() + static_cast<std::ptrdiff_t>(off),
                                     g.bin.begin() + static_cast<std::ptrdiff_t>(off + len));
}

std::vector<float> floats_of(const Glb& g, std::size_t accessor) {
    const std::vector<std::uint8_t> b = view_bytes(g, accessor);
    std::vector<float> f(b.size() / 4);
    for (std::size_t i = 0; i < f.size(); ++i) {
        const std::uint32_t u = u32_at(b, 4 * i);
        std::memcpy(&f[i], &u, 4);
    }
    return f;
}

std::vector<std::uint32_t> indices_of(const Glb& g) {
    const std::vector<std::uint8_t> b = view_bytes(g, 3);
    const bool shorts = num_at(at(g.doc, "accessors")[3], "componentType") == 5123;
    std::vector<std::uint32_t> out;
    for (std::size_t i = 0; i < b.size(); i += shorts ? 2 : 4)
        out.push_back(shorts ? (std::uint32_t(b[i]) | (std::uint32_t(b[i + 1]) << 8)) : u32_at(b, i));
    return out;
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
    auto b = read_file(path);
    INFO(path);
    REQUIRE(b.ok());
    return *b;
}

std::string sh_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

bool have_tool(const std::string& name) {
    return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// The Khronos glTF-Validator's report on `glb` (tests/gltf_validate.js under node), or nullopt with a SKIP
// warning when the validator is not installed: $FACETEX_GLTF_VALIDATOR, else CMake's FACETEX_GLTF_VALIDATOR,
// names the package folder (npm install --prefix /tmp/facetex-node gltf-validator gives
// /tmp/facetex-node/node_modules/gltf-validator).
std::optional<Json> validator_report(const std::string& glb, const TempDir& d) {
    const char* env = std::getenv("FACETEX_GLTF_VALIDATOR");
    const std::string dir = env && *env ? env : FACETEX_GLTF_VALIDATOR_DEFAULT;
    if (dir.empty() || !test::file_exists(dir + "/package.json") || !have_tool("node")) {
        WARN("SKIP: the Khronos glTF-Validator is not installed (npm install --prefix /tmp/facetex-node "
             "gltf-validator, then FACETEX_GLTF_VALIDATOR=/tmp/facetex-node/node_modules/gltf-validator; needs "
             "node): " << (dir.empty() ? std::string("FACETEX_GLTF_VALIDATOR is not set") : dir));
        return std::nullopt;
    }
    const std::string rep = d.file("validator.json"), err = d.file("validator.err");
    const std::string cmd = "node " + sh_quote(test::source_path("tests/gltf_validate.js")) + " " + sh_quote(dir) +
                            " " + sh_quote(glb) + " >" + sh_quote(rep) + " 2>" + sh_quote(err);
    const int rc = std::system(cmd.c_str());
    INFO(test::read_text(err));
    REQUIRE(rc == 0);
    auto j = load_json(rep);
    REQUIRE(j.ok());
    return *j;
}

// 0 errors, 0 warnings; the infos and hints are printed (none are expected either: SPEC §1.8).
void check_valid(const Json& report, const std::string& what) {
    const Json& issues = at(report, "issues");
    INFO(what << ": " << issues.dump());
    CHECK(num_at(issues, "numErrors") == 0);
    CHECK(num_at(issues, "numWarnings") == 0);
    CHECK(num_at(issues, "numInfos") == 0);
    CHECK(num_at(issues, "numHints") == 0);
    CHECK(at(report, "validatorVersion").is_string());
}

}  // namespace

TEST_CASE("glb container: 12-byte header - JSON chunk space-padded - BIN chunk zero-padded - 4-aligned views", "[obj]") {
    const Mesh mesh = fixture_mesh();
    const std::vector<std::uint8_t> png = fixture_png();
    auto glb = encode_glb(mesh, png, "fixture.obj");
    REQUIRE(glb.ok());
    const Glb g = parse_glb(*glb);
    // The JSON is one line followed only by spaces up to the chunk's end.
    const std::size_t end = g.json_text.find_last_not_of(' ');
    CHECK(g.json_text[end] == '}');
    CHECK(g.json_text.size() - (end + 1) < 4);
    CHECK(g.json_text.find('\n') == std::string::npos);
    // One buffer, the BIN chunk, padded with zeros by fewer than 4 bytes.
    const std::size_t byte_length = num_at(at(g.doc, "buffers")[0], "byteLength");
    CHECK(at(g.doc, "buffers")[0].find("uri") == nullptr);
    CHECK(g.bin_chunk_length - byte_length < 4);
    for (std::size_t i = byte_length; i < g.bin.size(); ++i) CHECK(g.bin[i] == 0);
    // Five views: POSITION, NORMAL, TEXCOORD_0 (ARRAY_BUFFER), indices (ELEMENT_ARRAY_BUFFER), the PNG.
    const Json& views = at(g.doc, "bufferViews");
    REQUIRE(views.size() == 5);
    const int targets[5] = {34962, 34962, 34962, 34963, 0};
    std::size_t expect_offset = 0;
    for (std::size_t i = 0; i < 5; ++i) {
        const std::size_t off = num_at(views[i], "byteOffset"), len = num_at(views[i], "byteLength");
        CHECK(off % 4 == 0);
        CHECK(off == (expect_offset + 3) / 4 * 4);
        for (std::size_t k = expect_offset; k < off; ++k) CHECK(g.bin[k] == 0);
        expect_offset = off + len;
        if (targets[i]) CHECK(num_at(views[i], "target") == std::size_t(targets[i]));
        else CHECK(views[i].find("target") == nullptr);
    }
    CHECK(expect_offset == byte_length);
    // The image view holds the PNG's bytes verbatim.
    const std::size_t img_off = num_at(views[4], "byteOffset");
    CHECK(std::vector<std::uint8_t>(g.bin.begin() + static_cast<std::ptrdiff_t>(img_off),
                                    g.bin.begin() + static_cast<std::ptrdiff_t>(byte_length)) == png);
    // The document: asset, the unlit material, sampler, texture, image.
    CHECK(at(at(g.doc, "asset"), "version").as_string() == "2.0");
    CHECK(at(at(g.doc, "asset"), "generator").as_string() == std::string("facetex ") + version());
    CHECK(at(g.doc, "extensionsUsed").dump(-1) == "[\"KHR_materials_unlit\"]");
    CHECK(g.doc.find("extensionsRequired") == nullptr);
    const Json& mat = at(g.doc, "materials")[0];
    CHECK(at(mat, "pbrMetallicRoughness").dump(-1) ==
          "{\"baseColorTexture\":{\"index\":0},\"metallicFactor\":0,\"roughnessFactor\":1}");
    CHECK(at(mat, "extensions").dump(-1) == "{\"KHR_materials_unlit\":{}}");
    CHECK(at(mat, "doubleSided").as_bool());
    CHECK(at(g.doc, "samplers").dump(-1) == "[{\"magFilter\":9729,\"minFilter\":9729,\"wrapS\":10497,\"wrapT\":10497}]");
    CHECK(at(g.doc, "textures").dump(-1) == "[{\"sampler\":0,\"source\":0}]");
    CHECK(at(g.doc, "images").dump(-1) == "[{\"bufferView\":4,\"mimeType\":\"image/png\"}]");
    CHECK(at(g.doc, "meshes").dump(-1) ==
          "[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TEXCOORD_0\":2},\"indices\":3,"
          "\"material\":0,\"mode\":4}]}]");
    CHECK(at(g.doc, "scenes").dump(-1) == "[{\"nodes\":[0]}]");
    CHECK(at(g.doc, "nodes").dump(-1) == "[{\"mesh\":0}]");
}

TEST_CASE("glb vertices: corners de-indexed in first-occurrence order - v flipped - min and max exact", "[obj]") {
    const Mesh mesh = fixture_mesh();
    auto glb = encode_glb(mesh, fixture_png(), "fixture.obj");
    REQUIRE(glb.ok());
    const Glb g = parse_glb(*glb);
    const Json& acc = at(g.doc, "accessors");
    REQUIRE(acc.size() == 4);
    // Triangles (1 2 3) (1 3 4) (4' 3 5): corner 4/6 differs from 4/4 by its texcoord, so 6 vertices.
    CHECK(indices_of(g) == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 4, 2, 5});
    for (std::size_t i = 0; i < 3; ++i) CHECK(num_at(acc[i], "count") == 6);
    CHECK(num_at(acc[3], "count") == 9);
    CHECK(num_at(acc[3], "componentType") == 5123);  // UNSIGNED_SHORT
    CHECK(at(acc[0], "type").as_string() == "VEC3");
    CHECK(at(acc[2], "type").as_string() == "VEC2");
    CHECK(floats_of(g, 0) == std::vector<float>{0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0, 0, 1, 0, 1, 2, 0.5f});
    CHECK(at(acc[0], "min").dump(-1) == "[0,0,0]");
    CHECK(at(acc[0], "max").dump(-1) == "[2,2,0.5]");
    // v' = 1 − v in binary32: 0 → 1, 0.5 → 0.5, 1 → 0, 0.3f → 0.7f (0x3F333333, exactly 1 − 0.3f).
    const std::vector<float> uv = floats_of(g, 2);
    CHECK(uv == std::vector<float>{0, 1, 1, 1, 1, 0.5f, 0, 0.5f, 0.25f, 1.0f - 0.3f, 0.5f, 0});
    std::uint32_t bits = 0;
    std::memcpy(&bits, &uv[9], 4);
    CHECK(bits == 0x3F333333u);
    // The mesh's own normals, normalised: vn 1 (0 0 2) → (0 0 1), vn 2 (0 0.6 0.8) stays unit.
    const std::vector<float> n = floats_of(g, 1);
    const float n2y = static_cast<float>(0.6f / std::sqrt((0.6f * 0.6) + (0.8f * 0.8))),
                n2z = static_cast<float>(0.8f / std::sqrt((0.6f * 0.6) + (0.8f * 0.8)));
    CHECK(n == std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, n2y, n2z, 0, n2y, n2z});

    // A min or max that is not a short decimal is written as the binary32's exact double.
    Mesh m = mesh;
    m.positions[4].z = 0.1f;
    auto glb2 = encode_glb(m, fixture_png(), "fixture.obj");
    REQUIRE(glb2.ok());
    CHECK(at(at(parse_glb(*glb2).doc, "accessors")[0], "max").dump(-1) == "[2,2,0.10000000149011612]");
}

TEST_CASE("glb normals without vn: vertex_normals at each position - corners split only by texcoord", "[obj]") {
    const Mesh mesh = fixture_mesh("v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                   "vt 0.5 0.5\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 4/5 1/1 2/2\n");
    auto vx = gltf_vertices(mesh, "m.obj");
    REQUIRE(vx.ok());
    CHECK(vx->indices == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 4, 0, 1});
    const std::vector<glm::dvec3> vn = vertex_normals(mesh);
    const Index pos_of[5] = {0, 1, 2, 3, 3};
    REQUIRE(vx->normals.size() == 15);
    for (std::size_t v = 0; v < 5; ++v) {
        const glm::dvec3 d = vn[pos_of[v]];
        const double len = std::sqrt(((d.x * d.x) + (d.y * d.y)) + (d.z * d.z));
        CHECK(vx->normals[3 * v + 0] == static_cast<float>(d.x / len));
        CHECK(vx->normals[3 * v + 1] == static_cast<float>(d.y / len));
        CHECK(vx->normals[3 * v + 2] == static_cast<float>(d.z / len));
    }
    // Positions 4 and 4' (vertices 3 and 4) share their normal; a corner without vt samples (0, 0) → (0, 1).
    CHECK(vx->normals[9] == vx->normals[12]);
    const Mesh partial = fixture_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.5 0.5\nf 1 2 3\nf 2/1 4/1 3/1\n");
    auto vp = gltf_vertices(partial, "p.obj");
    REQUIRE(vp.ok());
    CHECK(vp->texcoords == std::vector<float>{0, 1, 0, 1, 0, 1, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f});
}

TEST_CASE("glb golden: the fixture's SHA-256 - the same bytes on every run", "[obj]") {
    auto a = encode_glb(fixture_mesh(), fixture_png(), "fixture.obj");
    auto b = encode_glb(fixture_mesh(), fixture_png(), "fixture.obj");
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(*a == *b);
    // Moves with facetex's version (asset.generator), with any rule of SPEC §1.8 and with the fixture PNG's
    // encoding (encode_png, SPEC §0.6: libdeflate level 4 since 2026-12-20; 1584 bytes with stb's zlib).
    CHECK(std::string(version()) == "0.1.0");
    CHECK(a->size() == 1588);
    CHECK(sha256_hex(a->data(), a->size()) == "2a836efc67b1bc30b5acf5e4f51cbe861c25f48c9607045f46c53913fddedea0");
}

TEST_CASE("facetex glb: bad inputs are errors naming the file - nothing written", "[obj]") {
    TempDir d;
    test::write_text(d.file("m.obj"), kFixtureObj);
    const std::vector<std::uint8_t> png = fixture_png();
    REQUIRE(write_file_atomic(d.file("t.png"), png.data(), png.size()).ok());
    const std::string out = d.file("o.glb");
    struct Case {
        std::vector<std::string> args;
        int exit;
        std::string err;
    };
    test::write_text(d.file("nouv.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    test::write_text(d.file("nan.obj"), "v 0 0 0\nv 1 0 nan\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n");
    test::write_text(d.file("lines.obj"), "v 0 0 0\nv 1 0 0\nl 1 2\n");
    test::write_text(d.file("bad.png"), "\x89PNG\r\n\x1a\n truncated");
    const Case cases[] = {
        {{"glb", d.file("m.obj"), "-o", out}, 2, "missing --texture T.png"},
        {{"glb", d.file("m.obj"), "--texture", d.file("t.png")}, 2, "missing -o OUT.glb"},
        {{"glb", d.file("m.obj"), "--texture", d.file("none.png"), "-o", out}, 1, d.file("none.png") + ": error: "},
        {{"glb", d.file("m.obj"), "--texture", d.file("bad.png"), "-o", out}, 1, d.file("bad.png") + ": error: "},
        {{"glb", d.file("none.obj"), "--texture", d.file("t.png"), "-o", out}, 1, d.file("none.obj") + ": error: "},
        {{"glb", d.file("nouv.obj"), "--texture", d.file("t.png"), "-o", out}, 1,
         d.file("nouv.obj") + ": error: mesh has no triangles with texture coordinates (vt): the texture cannot be "
                              "mapped (facetex texture --uv cylindrical makes an atlas)"},
        {{"glb", d.file("nan.obj"), "--texture", d.file("t.png"), "-o", out}, 1,
         d.file("nan.obj") + ": error: position 2 is not finite: glTF allows no NaN or infinity"},
        {{"glb", d.file("lines.obj"), "--texture", d.file("t.png"), "-o", out}, 1,
         d.file("lines.obj") + ": error: mesh has no triangles: a glTF mesh needs at least one"},
    };
    for (const Case& c : cases) {
        auto r = run_cli(c.args);
        INFO(c.args[1] << " " << r.err);
        CHECK(r.exit_code == c.exit);
        CHECK(r.err.find(c.err) != std::string::npos);
        CHECK_FALSE(test::file_exists(out));
    }
    CHECK(test::list_dir(d.path()) ==
          std::vector<std::string>{"bad.png", "lines.obj", "m.obj", "nan.obj", "nouv.obj", "t.png"});
    // The good case: the file is the library's bytes.
    auto r = run_cli({"--quiet", "glb", d.file("m.obj"), "--texture", d.file("t.png"), "-o", out});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto lib = encode_glb(fixture_mesh(), png, "x");
    REQUIRE(lib.ok());
    CHECK(read_bytes(out) == *lib);

    // Another format (a 2×2 24-bit BMP: rows bottom-up, BGR, padded to 4 bytes) is embedded re-encoded as
    // PNG, the same pixels.
    const std::uint8_t px[2][2][3] = {{{10, 20, 30}, {40, 50, 60}}, {{70, 80, 90}, {100, 110, 120}}};  // [y][x] RGB
    std::vector<std::uint8_t> bmp = {'B', 'M', 70, 0, 0, 0, 0, 0, 0, 0, 54, 0, 0, 0, 40, 0, 0, 0, 2, 0, 0, 0, 2, 0,
                                     0, 0, 1, 0, 24, 0, 0, 0, 0, 0, 16, 0, 0, 0, 0x13, 0x0B, 0, 0, 0x13, 0x0B, 0, 0};
    bmp.resize(54, 0);
    for (int y = 1; y >= 0; --y) {
        for (int x = 0; x < 2; ++x) bmp.insert(bmp.end(), {px[y][x][2], px[y][x][1], px[y][x][0]});
        bmp.insert(bmp.end(), {0, 0});
    }
    REQUIRE(write_file_atomic(d.file("t.bmp"), bmp.data(), bmp.size()).ok());
    auto embedded = gltf_texture_png(d.file("t.bmp"));
    REQUIRE(embedded.ok());
    REQUIRE(embedded->size() > 8);
    CHECK(std::memcmp(embedded->data(), "\x89PNG\r\n\x1a\n", 8) == 0);
    auto back = load_image_from_memory(embedded->data(), embedded->size(), "png", 3);
    REQUIRE(back.ok());
    REQUIRE(back->width == 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
            for (int c = 0; c < 3; ++c) CHECK(back->pixel(x, y)[c] == px[y][x][c]);
}

TEST_CASE("facetex glb on LeePerrySmith: byte-identical for 1 and 7 threads - UNSIGNED_SHORT indices", "[obj]") {
    auto data = test::shared_data_or_skip("LeePerrySmith mesh");
    if (!data) return;
    const std::string obj = *data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
    const std::string tex = *data + "/captures/lps_flat/photos/front.png";
    TempDir d;
    for (const char* t : {"1", "7"}) {
        auto r = run_cli({"--quiet", "--threads", t, "glb", obj, "--texture", tex, "-o", d.file(std::string(t) + ".glb")});
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    const std::vector<std::uint8_t> a = read_bytes(d.file("1.glb")), b = read_bytes(d.file("7.glb"));
    CHECK(a == b);
    const Glb g = parse_glb(a);
    const Json& acc = at(g.doc, "accessors");
    CHECK(num_at(acc[0], "count") == 9279);
    CHECK(num_at(acc[3], "count") == 17684 * 3);
    CHECK(num_at(acc[3], "componentType") == 5123);
    if (auto rep = validator_report(d.file("1.glb"), d)) check_valid(*rep, "LeePerrySmith.glb");
}

TEST_CASE("texture job: model.glb beside model.obj - listed in .facetex - texture.png embedded - valid", "[obj]") {
    const std::string cap = test::procedural_capture(256);
    TempDir d;
    auto r = run_cli({"--quiet", "--threads", "3", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png",
                      "--front", cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
                      "--texture-size", "256", "--no-figures", "--turntable", "0", "--render-size", "64", "-o",
                      d.file("out1")});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string glb = d.file("out1/model.glb");
    const std::vector<std::uint8_t> bytes = read_bytes(glb);
    auto marker = load_json(d.file("out1/.facetex"));
    REQUIRE(marker.ok());
    CHECK(at(*marker, "files").dump(-1).find("\"model.glb\",\"model.mtl\",\"model.obj\"") != std::string::npos);
    const Glb g = parse_glb(bytes);
    const Json& views = at(g.doc, "bufferViews");
    const std::size_t off = num_at(views[4], "byteOffset"), len = num_at(views[4], "byteLength");
    CHECK(std::vector<std::uint8_t>(g.bin.begin() + static_cast<std::ptrdiff_t>(off),
                                    g.bin.begin() + static_cast<std::ptrdiff_t>(off + len)) ==
          read_bytes(d.file("out1/texture.png")));
    // model.glb is a function of model.obj and texture.png (whose bytes test_job checks for every thread
    // count): `facetex glb` on them, with another thread count, gives the same bytes.
    r = run_cli({"--quiet", "--threads", "1", "glb", d.file("out1/model.obj"), "--texture", d.file("out1/texture.png"),
                 "-o", d.file("again.glb")});
    REQUIRE(r.exit_code == 0);
    CHECK(read_bytes(d.file("again.glb")) == bytes);
    if (auto rep = validator_report(glb, d)) check_valid(*rep, "the job's model.glb");
    auto fixture = encode_glb(fixture_mesh(), fixture_png(), "fixture.obj");
    REQUIRE(fixture.ok());
    REQUIRE(write_file_atomic(d.file("fixture.glb"), fixture->data(), fixture->size()).ok());
    if (auto rep = validator_report(d.file("fixture.glb"), d)) check_valid(*rep, "the fixture");
}

namespace {

// f3d's screenshot of `glb` (black background) under a virtual X server (xvfb-run picks a free display), or an
// empty image with a failed check when f3d fails.
Image f3d_render(const std::string& glb, const TempDir& d, const std::string& name) {
    const std::string png = d.file(name + ".png"), log = d.file(name + ".log");
    const std::string cmd = "xvfb-run -a -s '-screen 0 640x480x24 -nolisten tcp' f3d --output=" + sh_quote(png) +
                            " --resolution=200,200 --bg-color=0,0,0 " + sh_quote(glb) + " >" + sh_quote(log) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    INFO(test::read_text(log));
    CHECK(rc == 0);
    auto img = load_image(png, 3);
    CHECK(img.ok());
    return img ? *img : Image();
}

// Pixels with any channel above 30 (the object on f3d's black background).
std::vector<const std::uint8_t*> object_pixels(const Image& img, int y0, int y1) {
    std::vector<const std::uint8_t*> out;
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < img.width; ++x)
            if (const std::uint8_t* p = img.pixel(x, y); p[0] > 30 || p[1] > 30 || p[2] > 30) out.push_back(p);
    return out;
}

// The .glb with KHR_materials_unlit blanked out (the same number of spaces, so every offset stays): f3d 1.3.1
// (VTK 9.1) switches lighting off for an unlit material and then draws its base colour without the texture.
std::vector<std::uint8_t> lit_variant(std::vector<std::uint8_t> glb) {
    const std::size_t jl = u32_at(glb, 12);
    std::string json(reinterpret_cast<const char*>(&glb[20]), jl);
    for (const char* s : {"\"extensionsUsed\":[\"KHR_materials_unlit\"],", ",\"extensions\":{\"KHR_materials_unlit\":{}}"}) {
        const std::size_t at_ = json.find(s);
        REQUIRE(at_ != std::string::npos);
        json.replace(at_, std::strlen(s), std::string(std::strlen(s), ' '));
    }
    std::memcpy(&glb[20], json.data(), jl);
    return glb;
}

}  // namespace

TEST_CASE("f3d under Xvfb: the job's model.glb renders - the fixture's texture is upright", "[obj]") {
    if (!have_tool("f3d") || !have_tool("xvfb-run")) {
        WARN("SKIP: f3d or xvfb-run not installed (apt-get install f3d xvfb: optional, README \"glTF output\")");
        return;
    }
    const std::string cap = test::procedural_capture(256);
    TempDir d;
    auto r = run_cli({"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                      cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
                      "--texture-size", "256", "--no-figures", "--turntable", "0", "--render-size", "64", "-o",
                      d.file("out")});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // f3d frames the whole model: the head covers a good part of the 200×200 picture.
    const Image head = f3d_render(d.file("out/model.glb"), d, "head");
    REQUIRE(head.width == 200);
    CHECK(object_pixels(head, 0, 200).size() > 200 * 200 / 10);

    // The fixture without the unlit extension, so f3d shows the texture: the quad samples the texture's bottom
    // half (blue; v 0..0.5 in OBJ terms), the apex its top row (red). Without the v flip both would swap.
    auto glb = encode_glb(fixture_mesh(), fixture_png(), "fixture.obj");
    REQUIRE(glb.ok());
    const std::vector<std::uint8_t> lit = lit_variant(*glb);
    REQUIRE(write_file_atomic(d.file("fixture.glb"), lit.data(), lit.size()).ok());
    const Image fx = f3d_render(d.file("fixture.glb"), d, "fixture");
    REQUIRE(fx.height == 200);
    int top = -1, bottom = -1;
    for (int y = 0; y < 200; ++y)
        if (!object_pixels(fx, y, y + 1).empty()) {
            if (top < 0) top = y;
            bottom = y;
        }
    REQUIRE(bottom - top > 40);
    int blue = 0, red = 0;
    const auto low = object_pixels(fx, bottom - 10, bottom), high = object_pixels(fx, top, top + 6);
    for (const std::uint8_t* p : low) blue += p[2] > p[0] ? 1 : 0;
    for (const std::uint8_t* p : high) red += p[0] > p[2] ? 1 : 0;
    INFO("rows " << top << ".." << bottom << ": " << blue << " of " << low.size() << " blue at the bottom, " << red
                 << " of " << high.size() << " red at the top");
    CHECK(blue * 10 >= static_cast<int>(low.size()) * 9);
    CHECK(red * 10 >= static_cast<int>(high.size()) * 9);
    CHECK(!low.empty());
    CHECK(!high.empty());
}

TEST_CASE("glb indices: UNSIGNED_SHORT up to 65535 vertices - UNSIGNED_INT from 65536", "[obj]") {
    for (const std::size_t nv : {std::size_t(65535), std::size_t(65536)}) {
        // nv distinct positions met in order by the corners (triangles (i, i+1, i+2), the last one clamped to
        // position nv − 1), so nv vertices; one texcoord for all.
        Mesh m;
        for (std::size_t i = 0; i < nv; ++i)
            m.positions.emplace_back(static_cast<float>(i % 256), static_cast<float>(i / 256), 0.0f);
        m.texcoords.emplace_back(0.25f, 0.5f, 0.0f);
        for (std::size_t i = 0; i < nv; i += 3) {
            Triangle t;
            for (int k = 0; k < 3; ++k) {
                t.p[k] = static_cast<Index>(std::min(i + k, nv - 1));
                t.t[k] = 0;
            }
            m.triangles.push_back(t);
        }
        auto glb = encode_glb(m, fixture_png(), "strip");
        REQUIRE(glb.ok());
        const Glb g = parse_glb(*glb);
        const Json& acc = at(g.doc, "accessors");
        INFO(nv << " vertices");
        CHECK(num_at(acc[0], "count") == nv);
        CHECK(num_at(acc[3], "componentType") == (nv <= 65535 ? 5123u : 5125u));
        const std::vector<std::uint32_t> idx = indices_of(g);
        REQUIRE(idx.size() == m.triangles.size() * 3);
        // Positions are met in order, so vertex v is position v and index i is min(i, nv − 1).
        bool ok = true;
        for (std::size_t i = 0; i < idx.size(); ++i) ok = ok && idx[i] == std::min<std::size_t>(i, nv - 1);
        CHECK(ok);
        CHECK(at(acc[0], "max").dump(-1) == "[255,255,0]");
    }
}
