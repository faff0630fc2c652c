// OBJ corpus (../shared/data/obj-corpus, 159 files by others): counts against tinyobjloader's rows of
// EXPECTED_COUNTS.tsv with every deliberate difference listed and explained; serial == parallel on every file;
// writer round trip on every file; every prefix of a few files parses or errors cleanly; a large generated mesh.
#include "test_support.hpp"

#include "facetex/obj.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <sstream>

using namespace facetex;

namespace {

// Where facetex deliberately differs from tinyobjloader (triangulate=true, vertex_color=false). The test
// fails on any difference not listed here, and on any listed one that no longer happens.
// diff: "; "-separated "field: tinyobj=X facetex=Y", or "error: MESSAGE" when facetex rejects the file.
struct Difference {
    const char* file;
    const char* diff;
    const char* reason;
};

const Difference kDifferences[] = {
    {"assimp/test/models/OBJ/box_UTF16BE.obj",
     "error: assimp/test/models/OBJ/box_UTF16BE.obj:1:1: UTF-16 encoded file (byte order mark FE FF): OBJ must be UTF-8 or ASCII (convert with iconv -f UTF-16 -t UTF-8)",
     "tinyobjloader silently returns an empty mesh for UTF-16; facetex names the encoding"},
    {"assimp/test/models/OBJ/box_longline.obj", "faces: tinyobj=244 facetex=944",
     "six degenerate polygons of 160 repeated corners: tinyobjloader's ear clipping gives up and drops triangles; "
     "facetex always emits n - 2 triangles per polygon (fan fallback), SPEC 1.4"},
    {"assimp/test/models/OBJ/concave_polygon.obj", "faces: tinyobj=44 facetex=64",
     "one 66-corner concave polygon: tinyobjloader drops 20 triangles; facetex ear-clips all n - 2"},
    {"assimp/test/models/OBJ/space_in_material_name.obj", "faces: tinyobj=44 facetex=64",
     "the same 66-corner concave polygon as concave_polygon.obj"},
    {"assimp/test/models/OBJ/number_formats.obj",
     "error: assimp/test/models/OBJ/number_formats.obj:11:14: malformed number '3.1+e2': expected a decimal number",
     "'3.1+e2' is not a number; tinyobjloader reads 3.1 and ignores the rest"},
    {"assimp/test/models/OBJ/only_a_part_of_vertexcolors.obj", "vc: tinyobj=0 facetex=5",
     "colours on some 'v' lines only: tinyobjloader drops all colours; facetex keeps them, gives the others (1,1,1) and warns"},
    {"assimp/test/unit/inline/invalid_normals_uvs.obj",
     "error: assimp/test/unit/inline/invalid_normals_uvs.obj:6:17: texcoord index 2 is out of range: the file defines 1 texcoords",
     "tinyobjloader keeps an out-of-range texcoord index; facetex never returns a mesh with a bad index"},
    {"assimp/test/unit/inline/no_vt_just_vns.obj",
     "error: assimp/test/unit/inline/no_vt_just_vns.obj:25:6: texcoord index 10 is out of range: the file defines 0 texcoords",
     "'f 10/10 ...' with no vt at all: an out-of-range texcoord index, kept by tinyobjloader"},
    {"pywavefront/tests/fixtures/simple_zero_indices.obj",
     "error: pywavefront/tests/fixtures/simple_zero_indices.obj:26:7: normal index 0 is invalid: OBJ indices start at 1 (negative ones count back)",
     "index 0 does not exist in OBJ; tinyobjloader accepts it for normals"},
    {"tinyobjloader/models/catmark_torus_creases0.obj",
     "error: tinyobjloader/models/catmark_torus_creases0.obj:62:7: normal index 1 is out of range: the file defines 0 normals",
     "faces name normals the file never defines; tinyobjloader keeps the bad indices"},
    {"tinyobjloader/models/smoothing-group-two-squares.obj",
     "error: tinyobjloader/models/smoothing-group-two-squares.obj:21:6: normal index 1 is out of range: the file defines 0 normals",
     "faces name normals the file never defines (its '# 6 normals' comment has no vn lines)"},
    {"tinyobjloader/fuzzer/regressions/clusterfuzz-testcase-minimized-fuzz_ParseFromString-4877060179886080",
     "error: tinyobjloader/fuzzer/regressions/clusterfuzz-testcase-minimized-fuzz_ParseFromString-4877060179886080:1:15: "
     "byte 0x00 is not text: a binary file, not an OBJ file",
     "a NUL byte ends the only line; facetex treats NUL as binary data, tinyobjloader as end of string"},
    {"tinyobjloader/models/issue-319-002.obj", "faces: tinyobj=8 facetex=14",
     "three MeshLab polygons (7, 8 and 5 corners): tinyobjloader's "
     "triangulation drops triangles, facetex emits n - 2 per polygon"},
    {"tobj/obj/invalid_index.obj",
     "error: tobj/obj/invalid_index.obj:12:7: position index 7 is out of range: the file defines 6 positions",
     "a position index past the end, kept by tinyobjloader"},
};

std::string corpus_dir() {
    auto d = test::shared_data();
    return d ? *d + "/obj-corpus" : std::string();
}

struct Row {
    std::string file;
    std::map<std::string, std::string> kv;
};

std::vector<Row> tinyobj_rows(const std::string& dir) {
    std::ifstream f(dir + "/EXPECTED_COUNTS.tsv");
    std::vector<Row> rows;
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> cols;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, '\t')) cols.push_back(c);
        if (cols.size() < 3 || cols[1] != "tinyobj") continue;
        Row r;
        r.file = cols[0];
        for (std::size_t i = 2; i < cols.size(); ++i) {
            auto eq = cols[i].find('=');
            if (eq != std::string::npos) r.kv[cols[i].substr(0, eq)] = cols[i].substr(eq + 1);
        }
        rows.push_back(r);
    }
    return rows;
}

ObjOptions serial_options() {
    ObjOptions o;
    o.threads = 1;
    return o;
}

std::vector<std::string> corpus_obj_files(const std::string& dir) {
    std::vector<std::string> files;
    for (const auto& r : tinyobj_rows(dir)) files.push_back(r.file);
    return files;
}

}  // namespace

TEST_CASE("obj corpus: counts match tinyobjloader except the listed and explained differences", "[obj]") {
    auto data = test::shared_data_or_skip("obj corpus");
    if (!data) return;
    const std::string dir = corpus_dir();
    auto rows = tinyobj_rows(dir);
    CHECK(rows.size() == 112);
    std::map<std::string, std::string> expected;
    for (const auto& d : kDifferences) expected[d.file] = d.diff;
    std::string unexplained;
    for (const auto& row : rows) {
        auto r = load_obj_file_reference(dir + "/" + row.file, serial_options());
        std::string diff;
        if (!r) {
            const Error& e = r.error();
            std::string msg = row.file + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": " + e.message;
            diff = "error: " + msg;
            if (row.kv.at("ok") == "0") diff = "";  // both reject it
        } else if (row.kv.at("ok") == "0") {
            diff = "result: tinyobj=error facetex=ok";
        } else {
            const Mesh& m = r->mesh;
            const std::pair<const char*, std::uint64_t> mine[] = {
                {"v", m.positions.size()},   {"vt", m.texcoords.size()}, {"vn", m.normals.size()},
                {"vc", m.colors.size()},     {"faces", m.triangles.size()}, {"lines", r->line_elements},
                {"points", m.points.size()}, {"materials", m.materials.size()}};
            for (const auto& kv : mine) {
                const std::string theirs = row.kv.at(kv.first);
                if (theirs != std::to_string(kv.second)) {
                    if (!diff.empty()) diff += "; ";
                    diff += std::string(kv.first) + ": tinyobj=" + theirs + " facetex=" + std::to_string(kv.second);
                }
            }
        }
        const auto it = expected.find(row.file);
        const std::string want = it == expected.end() ? "" : it->second;
        if (diff != want) unexplained += "    {\"" + row.file + "\", \"" + diff + "\", \"\"},\n";
        if (it != expected.end()) expected.erase(it);
    }
    INFO("differences not in kDifferences (or changed):\n" << unexplained);
    CHECK(unexplained.empty());
    std::string stale;
    for (const auto& kv : expected) stale += kv.first + " ";
    INFO("kDifferences entries for files not in the corpus: " << stale);
    CHECK(expected.empty());
}

TEST_CASE("obj corpus: chunked parallel parse == serial parse on every file - round trip is exact", "[obj]") {
    auto data = test::shared_data_or_skip("obj corpus");
    if (!data) return;
    const std::string dir = corpus_dir();
    int parsed = 0, rejected = 0;
    test::TempDir tmp;
    for (const auto& f : corpus_obj_files(dir)) {
        INFO(f);
        auto a = load_obj_file_reference(dir + "/" + f, serial_options());
        // Three threads: prescan and pass 2; one thread: the one-pass path (an 8 MiB chunk is the default).
        for (std::size_t chunk : {std::size_t(1), std::size_t(3), std::size_t(64), std::size_t(1000), std::size_t(8) << 20})
          for (int threads : {3, 1}) {
            ObjOptions o;
            o.chunk_bytes = chunk;
            o.threads = threads;
            INFO("chunk " << chunk << ", threads " << threads);
            auto b = load_obj_file(dir + "/" + f, o);
            REQUIRE(a.ok() == b.ok());
            if (!a) {
                CHECK(a.error().to_string() == b.error().to_string());
                continue;
            }
            CHECK(mesh_difference(a->mesh, b->mesh) == "");
            CHECK(a->warning_count == b->warning_count);
            REQUIRE(a->warnings.size() == b->warnings.size());
            for (std::size_t i = 0; i < a->warnings.size(); ++i) CHECK(a->warnings[i].to_string() == b->warnings[i].to_string());
        }
        if (!a) {
            ++rejected;
            continue;
        }
        ++parsed;
        REQUIRE(write_obj(tmp.file("rt.obj"), a->mesh).ok());
        auto c = load_obj_file_reference(tmp.file("rt.obj"), serial_options());
        REQUIRE(c.ok());
        CHECK(mesh_difference(a->mesh, c->mesh) == "");
    }
    CHECK(parsed == 98);
    CHECK(rejected == 14);
}

TEST_CASE("obj corpus: every prefix of a few files parses or errors cleanly", "[obj]") {
    auto data = test::shared_data_or_skip("obj corpus");
    if (!data) return;
    const std::string dir = corpus_dir();
    const char* files[] = {"tinyobjloader/models/cube.obj", "assimp/test/models/OBJ/concave_polygon.obj",
                           "assimp/test/unit/inline/import_with_line_continuations.obj",
                           "rapidobj/tests/data/primitives/primitives.obj", "pywavefront/tests/fixtures/simple_colors.obj",
                           "assimp/test/models/OBJ/cube_mtllib_after_g.obj"};
    for (const char* f : files) {
        const std::string text = test::read_text(dir + "/" + f);
        REQUIRE(!text.empty());
        int ok = 0, failed = 0;
        for (std::size_t n = 0; n <= text.size(); ++n) {
            ObjOptions o = serial_options();
            o.load_mtl = false;
            // A copy of exactly n bytes, so reading past the end is an ASan finding.
            std::vector<char> buf(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));
            auto r = parse_obj_reference(std::string_view(buf.data(), buf.size()), f, o);
            // The one-pass path (one thread) on the same exact-size buffer, in one chunk and in 7-byte ones:
            // the same mesh and warnings, or the same error.
            for (std::size_t chunk : {std::size_t(8) << 20, std::size_t(7)}) {
                ObjOptions o1 = o;
                o1.chunk_bytes = chunk;
                auto r1 = parse_obj(std::string_view(buf.data(), buf.size()), f, o1);
                INFO(f << " prefix " << n << " chunk " << chunk);
                REQUIRE(r1.ok() == r.ok());
                if (r) {
                    REQUIRE(mesh_difference(r->mesh, r1->mesh) == "");
                    REQUIRE(r1->warning_count == r->warning_count);
                } else {
                    REQUIRE(r1.error().to_string() == r.error().to_string());
                }
            }
            if (r) {
                ++ok;
                for (const auto& t : r->mesh.triangles)
                    for (int j = 0; j < 3; ++j) REQUIRE(t.p[j] < r->mesh.positions.size());
            } else {
                ++failed;
                REQUIRE(!r.error().message.empty());
            }
        }
        INFO(f);
        CHECK(ok + failed == static_cast<int>(text.size()) + 1);
        CHECK(ok > 0);
    }
}

TEST_CASE("obj: a large generated mesh parses identically serial and chunked on 1 / 2 / 4 threads", "[obj]") {
    // 160 x 120 grid: v with colour, vt, vn; faces alternate forms, relative and absolute indices, quads (some
    // concave), groups/materials switching, CRLF and continuation lines, so chunk boundaries hit everything.
    const int W = 160, H = 120;
    std::string s;
    s.reserve(8 << 20);
    char buf[160];
    for (int y = 0; y <= H; ++y)
        for (int x = 0; x <= W; ++x) {
            std::snprintf(buf, sizeof buf, "v %.6f %.6f %.7g 0.5 %.3f 1\nvt %.5f %.5f\nvn 0 0 1\n", x * 0.01,
                          y * 0.0125, 0.001 * ((x * 7 + y * 3) % 11), (x % 10) / 10.0, x / double(W), y / double(H));
            s += buf;
        }
    auto id = [&](int x, int y) { return y * (W + 1) + x + 1; };
    for (int y = 0; y < H; ++y) {
        std::snprintf(buf, sizeof buf, "g row%d\r\nusemtl m%d\ns %d\n", y, y % 3, y % 2);
        s += buf;
        for (int x = 0; x < W; ++x) {
            const int a = id(x, y), b = id(x + 1, y), c = id(x + 1, y + 1), d = id(x, y + 1);
            if ((x + y) % 5 == 0) {
                std::snprintf(buf, sizeof buf, "f %d/%d/%d %d/%d/%d \\\n %d/%d/%d %d/%d/%d\n", a, a, a, b, b, b, c, c, c, d, d, d);
            } else if ((x + y) % 5 == 1) {
                const int total = (W + 1) * (H + 1);
                std::snprintf(buf, sizeof buf, "f %d//%d %d//%d %d//%d\r\nf %d %d %d\n", a - total - 1, a, b, b - total - 1,
                              c, c, a, c, d);
            } else {
                std::snprintf(buf, sizeof buf, "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", a, a, b, b, c, c, a, a, c, c, d, d);
            }
            s += buf;
        }
    }
    ObjOptions o;
    o.load_mtl = false;
    o.threads = 1;
    auto ref = parse_obj_reference(s, "gen.obj", o);
    REQUIRE(ref.ok());
    CHECK(ref->mesh.positions.size() == std::size_t((W + 1) * (H + 1)));
    CHECK(ref->mesh.triangles.size() == std::size_t(2 * W * H));
    CHECK(ref->mesh.groups.size() == std::size_t(H));
    for (int threads : {1, 2, 4})
        for (std::size_t chunk : {std::size_t(4096), std::size_t(65536), std::size_t(1 << 20), std::size_t(8) << 20}) {
            o.threads = threads;
            o.chunk_bytes = chunk;
            auto r = parse_obj(s, "gen.obj", o);
            REQUIRE(r.ok());
            CHECK(mesh_difference(ref->mesh, r->mesh) == "");
            CHECK(r->warning_count == ref->warning_count);
        }
    // And through the writer.
    const std::string text = encode_obj(ref->mesh, "");
    o.chunk_bytes = 65536;
    o.threads = 2;
    auto back = parse_obj(text, "rt.obj", o);
    REQUIRE(back.ok());
    CHECK(mesh_difference(ref->mesh, back->mesh) == "");
}
