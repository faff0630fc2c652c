// OBJ/MTL reader and writer: every syntax element, every error (message, line and column), round trips,
// serial == chunked/parallel.
#include "test_support.hpp"

#include "facetex/charconv.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"

#include "../src/obj/obj_internal.hpp"

#include <catch2/catch.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>

using namespace facetex;

namespace {

ObjOptions opts(bool strict = false) {
    ObjOptions o;
    o.strict = strict;
    o.load_mtl = false;
    o.threads = 1;
    return o;
}

ObjResult ok(const std::string& text, bool strict = false) {
    auto r = parse_obj_reference(text, "t.obj", opts(strict));
    INFO(text);
    if (!r) FAIL(r.error().to_string());
    // Every chunking must give the same mesh and warnings, on two threads (prescan and pass 2) and on one
    // (the one-pass path).
    for (std::size_t chunk : {std::size_t(1), std::size_t(5), std::size_t(17), std::size_t(8) << 20})
      for (int threads : {2, 1}) {
        ObjOptions o = opts(strict);
        o.chunk_bytes = chunk;
        o.threads = threads;
        INFO("chunk " << chunk << ", threads " << threads);
        auto r2 = parse_obj(text, "t.obj", o);
        REQUIRE(r2.ok());
        CHECK(mesh_difference(r->mesh, r2->mesh) == "");
        CHECK(r2->warning_count == r->warning_count);
        REQUIRE(r2->warnings.size() == r->warnings.size());
        for (std::size_t i = 0; i < r->warnings.size(); ++i) CHECK(r2->warnings[i].to_string() == r->warnings[i].to_string());
    }
    return std::move(r.value());
}

std::string err(const std::string& text, bool strict = false) {
    auto r = parse_obj_reference(text, "t.obj", opts(strict));
    INFO(text);
    REQUIRE_FALSE(r.ok());
    for (std::size_t chunk : {std::size_t(1), std::size_t(7), std::size_t(8) << 20})
      for (int threads : {2, 1}) {
        ObjOptions o = opts(strict);
        o.chunk_bytes = chunk;
        o.threads = threads;
        INFO("chunk " << chunk << ", threads " << threads);
        auto r2 = parse_obj(text, "t.obj", o);
        REQUIRE_FALSE(r2.ok());
        CHECK(r2.error().to_string() == r.error().to_string());
    }
    return r.error().to_string();
}

std::string warnings(const ObjResult& r) {
    std::string s;
    for (const auto& w : r.warnings) s += w.to_string() + "\n";
    return s;
}

const char* kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

}  // namespace

TEST_CASE("obj: v with 3 / 4 (w) / 6 (rgb) / 7 (w rgb) numbers", "[obj]") {
    auto r = ok("v 1 2 3\nv 4 5 6 0.5\n");
    REQUIRE(r.mesh.positions.size() == 2);
    CHECK(r.mesh.positions[1] == glm::vec3(4, 5, 6));
    CHECK(r.mesh.position_w == std::vector<float>{1.0f, 0.5f});
    CHECK(r.mesh.colors.empty());
    auto c = ok("v 1 2 3 0.25 0.5 1\nv 1 2 3 2 0.1 0.2 0.3\n");
    REQUIRE(c.mesh.colors.size() == 2);
    CHECK(c.mesh.colors[0] == glm::vec3(0.25f, 0.5f, 1.0f));
    CHECK(c.mesh.colors[1] == glm::vec3(0.1f, 0.2f, 0.3f));
    CHECK(c.mesh.position_w == std::vector<float>{1.0f, 2.0f});
    CHECK(err("v 1 2\n") == "t.obj:1:6: error: expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z w r g b) numbers after 'v', found 2");
    CHECK(err("v 1 2 3 4 5\n") == "t.obj:1:12: error: expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z w r g b) numbers after 'v', found 5");
    CHECK(err("v 1 2 3 4 5 6 7 8\n") == "t.obj:1:17: error: too many numbers after 'v': expected at most 7");
}

TEST_CASE("obj: colours on only some vertices get (1 1 1) with a warning", "[obj]") {
    auto r = ok("v 0 0 0 1 0 0\nv 1 0 0\n");
    REQUIRE(r.mesh.colors.size() == 2);
    CHECK(r.mesh.colors[1] == glm::vec3(1.0f));
    CHECK(warnings(r) == "t.obj: warning: 1 of 2 vertices have no colour; they get (1, 1, 1)\n");
}

TEST_CASE("obj: vt with 1 to 3 numbers and vn with 3", "[obj]") {
    auto r = ok("vt 0.5\nvt 0.25 0.75\nvt 1 2 3\nvn 0 0 1\n");
    REQUIRE(r.mesh.texcoords.size() == 3);
    CHECK(r.mesh.texcoords[0] == glm::vec3(0.5f, 0, 0));
    CHECK(r.mesh.texcoords[1] == glm::vec3(0.25f, 0.75f, 0));
    CHECK(r.mesh.texcoords[2] == glm::vec3(1, 2, 3));
    CHECK(r.mesh.normals.at(0) == glm::vec3(0, 0, 1));
    CHECK(err("vt\n") == "t.obj:1:3: error: expected 1 to 3 numbers (u [v [w]]) after 'vt', found 0");
    CHECK(err("vt 1 2 3 4\n") == "t.obj:1:10: error: too many numbers after 'vt': expected at most 3");
    CHECK(err("vn 1 2\n") == "t.obj:1:7: error: expected 3 numbers (x y z) after 'vn', found 2");
}

TEST_CASE("obj: numbers are correctly rounded - accept '+' - reject malformed ones with the column", "[obj]") {
    auto r = ok("v +1.5 -2.e1 .5e-1\nv 1e-50 -1e-50 3.4028235e38\nv 0.1 16777217 1E2\nv 1.00000005960464477539062500001 0 0\n");
    const auto& p = r.mesh.positions;
    CHECK(p[0] == glm::vec3(1.5f, -20.0f, 0.05f));
    CHECK(p[1].x == 0.0f);
    CHECK_FALSE(std::signbit(p[1].x));
    CHECK(std::signbit(p[1].y));
    CHECK(p[1].z == 3.4028235e38f);
    CHECK(p[2].x == 0.1f);
    CHECK(p[2].y == 16777216.0f);  // ties-to-even
    CHECK(p[2].z == 100.0f);
    CHECK(p[3].x == 1.0000001192092896f);  // just above the halfway point: rounds up
    CHECK(err("v 1,5 0 0\n") == "t.obj:1:3: error: malformed number '1,5': expected a decimal number");
    CHECK(err("v 0 --1 0\n") == "t.obj:1:5: error: malformed number '--1': expected a decimal number");
    CHECK(err("v 0 0 1e\n") == "t.obj:1:7: error: malformed number '1e': expected a decimal number");
    CHECK(err("v 0 0 +\n") == "t.obj:1:7: error: malformed number '+': expected a decimal number");
    CHECK(err("v 0x10 0 0\n") == "t.obj:1:3: error: malformed number '0x10': expected a decimal number");
    CHECK(err("v 0 0 0#c\n") == "t.obj:1:7: error: malformed number '0#c': expected a decimal number");
}

TEST_CASE("obj: inf and nan: warning in lenient mode - error in strict mode", "[obj]") {
    auto r = ok("v inf -nan 1e39\nv 1.#IND -1.#INF 0\n");
    CHECK(std::isinf(r.mesh.positions[0].x));
    CHECK(std::isnan(r.mesh.positions[0].y));
    CHECK(r.mesh.positions[0].z == std::numeric_limits<float>::infinity());
    CHECK(std::isnan(r.mesh.positions[1].x));
    CHECK(r.mesh.positions[1].y == -std::numeric_limits<float>::infinity());
    CHECK(warnings(r) ==
          "t.obj:1:3: warning: non-finite number 'inf'\n"
          "t.obj:1:7: warning: non-finite number '-nan'\n"
          "t.obj:1:12: warning: number '1e39' overflows float (read as infinity)\n"
          "t.obj:2:3: warning: non-finite number '1.#IND'\n"
          "t.obj:2:10: warning: non-finite number '-1.#INF'\n");
    CHECK(err("v 0 nan 0\n", true) == "t.obj:1:5: error: non-finite number 'nan' (strict mode)");
}

TEST_CASE("obj: the four face forms - negative indices - mixed forms", "[obj]") {
    const std::string attrs = std::string(kQuad) + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\n";
    auto r = ok(attrs + "f 1 2 3\nf 1/1 2/2 3/3\nf 1//1 2//2 3//1\nf 1/1/2 2/2/2 3/3/2\nf -4/-3/-2 -3/-2/-1 -2/-1/-1\n");
    const auto& t = r.mesh.triangles;
    REQUIRE(t.size() == 5);
    CHECK(t[0].p[2] == 2);
    CHECK(t[0].t[0] == kNoIndex);
    CHECK(t[0].n[0] == kNoIndex);
    CHECK(t[1].t[2] == 2);
    CHECK(t[1].n[2] == kNoIndex);
    CHECK(t[2].t[0] == kNoIndex);
    CHECK(t[2].n[1] == 1);
    CHECK(t[3].n[0] == 1);
    CHECK((t[4].p[0] == 0 && t[4].p[1] == 1 && t[4].p[2] == 2));
    CHECK((t[4].t[0] == 0 && t[4].t[1] == 1 && t[4].t[2] == 2));
    CHECK((t[4].n[0] == 0 && t[4].n[1] == 1 && t[4].n[2] == 1));
    for (std::uint32_t i = 0; i < 5; ++i) CHECK(t[i].polygon == i);
    auto mixed = ok(attrs + "f 1/1 2 3//1\n");
    CHECK(warnings(mixed) == "t.obj:10:7: warning: 'f' mixes index forms (v, v/vt, v//vn, v/vt/vn)\n");
    CHECK(mixed.mesh.triangles[0].t[0] == 0);
    CHECK(mixed.mesh.triangles[0].t[1] == kNoIndex);
    CHECK(err(attrs + "f 1/1 2 3//1\n", true) == "t.obj:10:7: error: 'f' mixes index forms (v, v/vt, v//vn, v/vt/vn) (strict mode)");
    auto trailing = ok(attrs + "f 1/1/ 2/2/ 3/3/\n");
    CHECK(trailing.warning_count == 3);
    CHECK(trailing.warnings[0].to_string() == "t.obj:10:7: warning: empty normal index after '/'");
    CHECK(err(attrs + "f 1/1/ 2/2/ 3/3/\n", true) == "t.obj:10:7: error: empty normal index after '/' (strict mode)");
    CHECK(err(attrs + "f 1/ 2/ 3/\n", true) == "t.obj:10:5: error: empty texcoord index after '/' (strict mode)");
}

TEST_CASE("obj: every bad index is an error with its line and column in both modes", "[obj]") {
    const std::string q = kQuad;
    for (bool strict : {false, true}) {
        CHECK(err(q + "f 1 2 0\n", strict) == "t.obj:5:7: error: position index 0 is invalid: OBJ indices start at 1 (negative ones count back)");
        CHECK(err(q + "f 1 2 5\n", strict) == "t.obj:5:7: error: position index 5 is out of range: the file defines 4 positions");
        CHECK(err(q + "f 1 -5 2\n", strict) == "t.obj:5:5: error: relative position index -5 refers before the first position (4 defined so far)");
        CHECK(err(q + "f 1 2 99999999999999999999\n", strict) == "t.obj:5:7: error: position index 99999999999999999999 is out of range: the file defines 4 positions");
        CHECK(err(q + "f 1 2 -99999999999999999999\n", strict) == "t.obj:5:7: error: relative position index -99999999999999999999 refers before the first position (4 defined so far)");
        CHECK(err(q + "vt 0 0\nf 1/1 2/2 3/3\n", strict) == "t.obj:6:9: error: texcoord index 2 is out of range: the file defines 1 texcoords");
        CHECK(err(q + "f 1//1 2//1 3//1\n", strict) == "t.obj:5:6: error: normal index 1 is out of range: the file defines 0 normals");
        CHECK(err(q + "f 1 2 x\n", strict) == "t.obj:5:7: error: malformed position index 'x': expected an integer");
        CHECK(err(q + "f 1 2 3x\n", strict) == "t.obj:5:8: error: unexpected 'x' in 'f' corner '3x': expected v, v/vt, v//vn or v/vt/vn");
        CHECK(err(q + "f 1 2 3/a\n", strict) == "t.obj:5:9: error: unexpected 'a' in 'f' corner '3/a': expected v, v/vt, v//vn or v/vt/vn");
    }
    // Relative indices count what is defined so far, absolute ones the whole file (forward references).
    auto fwd = ok("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    CHECK(fwd.mesh.triangles.size() == 1);
    CHECK(err("v 0 0 0\nf -1 -2 -1\n") == "t.obj:2:6: error: relative position index -2 refers before the first position (1 defined so far)");
}

TEST_CASE("obj: one pass (one thread) checks forward references after the last chunk like the two-pass path", "[obj]") {
    // The one-pass path accepts an index past the count so far (a forward reference) and checks it against the
    // final count at the end; past it, or any error at all, the two-pass path reports the file's first error.
    // err() and ok() compare every chunking on one and two threads with the reference.
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    CHECK(ok("f 4 2 3\n" + tri + "v 1 1 0\n").mesh.triangles[0].p[0] == 3);
    CHECK(ok("vt 0 0\nf 1/2 2/1 3/1\n" + tri + "vt 1 1\n").mesh.triangles[0].t[0] == 1);
    CHECK(err("f 4 2 3\n" + tri) == "t.obj:1:3: error: position index 4 is out of range: the file defines 3 positions");
    CHECK(err("f 1//2 2//1 3//1\n" + tri + "vn 0 0 1\n") ==
          "t.obj:1:6: error: normal index 2 is out of range: the file defines 1 normals");
    // A forward reference out of range before a malformed statement: the index is the first error.
    CHECK(err("f 1 2 5\n" + tri + "v 1 1 0\nf 1 2 x\n") ==
          "t.obj:1:7: error: position index 5 is out of range: the file defines 4 positions");
    // The normal index 'l' ignores is still checked; a face skipped for its 2 corners has its indices checked.
    CHECK(err(tri + "l 1//3 2\n") == "t.obj:4:6: error: normal index 3 is out of range: the file defines 0 normals");
    CHECK(err(tri + "f 1 7\n") == "t.obj:4:5: error: position index 7 is out of range: the file defines 3 positions");
    CHECK(err(tri + "p 9\n") == "t.obj:4:3: error: position index 9 is out of range: the file defines 3 positions");
}

TEST_CASE("obj: faces with fewer than 3 corners", "[obj]") {
    auto r = ok(std::string(kQuad) + "f\nf 1 2\nf 1 2 3\n");
    CHECK(r.mesh.triangles.size() == 1);
    CHECK(r.mesh.triangles[0].polygon == 0);
    CHECK(r.polygons == 1);
    CHECK(warnings(r) == "t.obj:5:1: warning: face with 0 corners (at least 3 needed) skipped\n"
                         "t.obj:6:1: warning: face with 2 corners (at least 3 needed) skipped\n");
    CHECK(err(std::string(kQuad) + "f 1 2\n", true) == "t.obj:5:1: error: face with 2 corners (at least 3 needed) (strict mode)");
}

TEST_CASE("obj: polygons: convex fan - concave ear clipping - polygon ids", "[obj]") {
    // Convex pentagon: a fan from corner 0.
    auto r = ok("v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n");
    REQUIRE(r.mesh.triangles.size() == 3);
    const Index fan[3][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) CHECK(r.mesh.triangles[i].p[j] == fan[i][j]);
    // Concave quad (dart): the reflex corner 2 must be a diagonal end; the fan 0-2 would leave the polygon.
    auto d = ok("v 0 0 0\nv 2 1 0\nv 0 0.5 0\nv -2 1 0\nf 1 2 3 4\n");
    REQUIRE(d.mesh.triangles.size() == 2);
    const Index dart[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) CHECK(d.mesh.triangles[i].p[j] == dart[i][j]);
    auto d2 = ok("v -2 1 0\nv 0 0 0\nv 2 1 0\nv 0 0.5 0\nf 1 2 3 4\n");  // same dart, rotated start
    const Index dart2[2][3] = {{3, 0, 1}, {1, 2, 3}};
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 3; ++j) CHECK(d2.mesh.triangles[i].p[j] == dart2[i][j]);
    // An L-shaped hexagon in the y-z plane, clockwise: n - 2 triangles, all inside, winding kept.
    auto l = ok("v 0 0 0\nv 0 0 2\nv 0 1 2\nv 0 1 1\nv 0 2 1\nv 0 2 0\nf 1 2 3 4 5 6\nf 1 2 3\n");
    REQUIRE(l.mesh.triangles.size() == 5);
    for (int i = 0; i < 4; ++i) CHECK(l.mesh.triangles[i].polygon == 0);
    CHECK(l.mesh.triangles[4].polygon == 1);
    const Index ell[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};  // (5,0,1) is no ear: 3 lies on its edge
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 3; ++j) CHECK(l.mesh.triangles[i].p[j] == ell[i][j]);
    // Degenerate polygons (repeated or collinear corners) still give n - 2 triangles.
    auto g = ok("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3 1 2 3\n");
    CHECK(g.mesh.triangles.size() == 4);
}

TEST_CASE("obj: l and p are kept as segments and points", "[obj]") {
    auto r = ok(std::string(kQuad) + "vt 0 0\nl 1 2 3\nl 1/1 4/1\np 1 2\np -1\nl 1\n");
    REQUIRE(r.mesh.lines.size() == 3);
    CHECK((r.mesh.lines[0].p[0] == 0 && r.mesh.lines[0].p[1] == 1 && r.mesh.lines[0].element == 0));
    CHECK((r.mesh.lines[1].p[0] == 1 && r.mesh.lines[1].p[1] == 2 && r.mesh.lines[1].element == 0));
    CHECK((r.mesh.lines[2].t[0] == 0 && r.mesh.lines[2].p[1] == 3 && r.mesh.lines[2].element == 1));
    REQUIRE(r.mesh.points.size() == 3);
    CHECK((r.mesh.points[2].p == 3 && r.mesh.points[2].element == 1));
    CHECK(r.line_elements == 2);
    CHECK(r.point_elements == 2);
    CHECK(warnings(r) == "t.obj:10:1: warning: line with 1 vertices (at least 2 needed) skipped\n");
    CHECK(err(std::string(kQuad) + "p 1/1\n") == "t.obj:5:4: error: unexpected '/' in 'p' corner '1/1': expected v, v/vt, v//vn or v/vt/vn");
}

TEST_CASE("obj: o / g (several names) / s / usemtl state per element", "[obj]") {
    auto r = ok(std::string(kQuad) +
                "f 1 2 3\no Head piece\ng a b\ns 2\nusemtl skin\nf 1 2 3\ng\ns off\nusemtl\nl 1 2\no Head piece\ng a  b\np 4\n");
    const auto& t = r.mesh.triangles;
    REQUIRE(t.size() == 2);
    CHECK((t[0].object == -1 && t[0].group == -1 && t[0].smoothing == 0 && t[0].material == -1));
    CHECK((t[1].object == 0 && t[1].group == 0 && t[1].smoothing == 2 && t[1].material == -1));
    CHECK(r.mesh.objects == std::vector<std::string>{"Head piece"});
    CHECK(r.mesh.groups == std::vector<std::string>{"a b"});
    CHECK((r.mesh.lines[0].group == -1 && r.mesh.lines[0].object == 0));
    CHECK((r.mesh.points[0].group == 0 && r.mesh.points[0].object == 0));
    CHECK(err("s x\n", true) == "t.obj:1:3: error: 's' expects 'off' or a group number below 4294967295 (strict mode)");
    CHECK(err("o\n", true) == "t.obj:1:2: error: 'o' without a name (strict mode)");
    CHECK(err("usemtl\n", true) == "t.obj:1:7: error: 'usemtl' without a material name (strict mode)");
}

TEST_CASE("obj: lexical details: comments / CRLF / CR / BOM / tabs / continuation / last line / long lines", "[obj]") {
    auto a = ok("\xEF\xBB\xBF# c\r\nv 0 0 0 # trailing\r\nv\t1\t0\t0\rv 0 \\\n 1 \\\r\n 0\n\n  f 1 2 3");
    REQUIRE(a.mesh.positions.size() == 3);
    CHECK(a.mesh.positions[2] == glm::vec3(0, 1, 0));
    CHECK(a.mesh.triangles.size() == 1);
    // Line numbers count every physical line (continuations too).
    CHECK(err("v 0 0 0\r\rv 0 \\\r\n 1 \\\n x\n") == "t.obj:5:2: error: malformed number 'x': expected a decimal number");
    // No line-length limit: a 200 000-corner polygon and a 1 MB comment.
    std::string big = "v 0 0 0\nv 1 0 0\nv 1 1 0\n#" + std::string(1 << 20, 'x') + "\nf";
    for (int i = 0; i < 200000; ++i) big += i % 3 == 0 ? " 1" : i % 3 == 1 ? " 2" : " 3";
    auto b = ok(big + "\n");
    CHECK(b.mesh.triangles.size() == 199998);
}

TEST_CASE("obj: unknown keywords are warnings naming the line", "[obj]") {
    auto r = ok("v 0 0 0\nvp 0.5\ncstype bezier\nvw 1 0 1\nB\n");
    CHECK(warnings(r) == "t.obj:2:1: warning: unsupported OBJ statement 'vp' skipped\n"
                         "t.obj:3:1: warning: unsupported OBJ statement 'cstype' skipped\n"
                         "t.obj:4:1: warning: unknown statement 'vw' skipped\n"
                         "t.obj:5:1: warning: unknown statement 'B' skipped\n");
    CHECK(err("v 0 0 0\nvw 1 0 1\n", true) == "t.obj:2:1: error: unknown statement 'vw' (strict mode)");
    auto s = ok("vp 0.5\n", true);
    CHECK(s.warning_count == 1);
}

TEST_CASE("obj: warnings are capped and counted", "[obj]") {
    std::string text;
    for (int i = 0; i < 250; ++i) text += "xx\n";
    ObjOptions o = opts();
    o.max_warnings = 7;
    text = "v 0 0 0\n" + text;
    auto r = parse_obj_reference(text, "t.obj", o);
    REQUIRE(r.ok());
    CHECK(r->warning_count == 250);
    REQUIRE(r->warnings.size() == 7);
    CHECK(r->warnings[6].to_string() == "t.obj:8:1: warning: unknown statement 'xx' skipped");
    o.chunk_bytes = 10;
    o.threads = 2;
    auto r2 = parse_obj(text, "t.obj", o);
    REQUIRE(r2.ok());
    CHECK(r2->warning_count == 250);
    CHECK(r2->warnings.size() == 7);
    CHECK(r2->warnings[6].to_string() == "t.obj:8:1: warning: unknown statement 'xx' skipped");
}

TEST_CASE("obj: chunk_bytes 0 is refused by name - the one-chunk path is parse_obj_reference", "[obj]") {
    ObjOptions o;
    o.chunk_bytes = 0;
    auto r = parse_obj("v 0 0 0\n", "t.obj", o);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().to_string() == "t.obj: error: ObjOptions::chunk_bytes must be > 0 (the one-chunk path is parse_obj_reference)");
    test::TempDir dir;
    const std::string f = dir.file("z.obj");
    REQUIRE(write_file_atomic(f, "v 0 0 0\n"));
    auto l = load_obj_file(f, o);
    REQUIRE_FALSE(l.ok());
    CHECK(l.error().to_string() == f + ": error: ObjOptions::chunk_bytes must be > 0 (the one-chunk path is parse_obj_reference)");
    CHECK(parse_obj_reference("v 0 0 0\n", "t.obj", o).ok());
}

TEST_CASE("obj: non-OBJ / binary / UTF-16 input are errors", "[obj]") {
    CHECK(err("hello world\nthis is text\n") == "t.obj:1:1: error: not an OBJ file: no OBJ statement found (first statement 'hello')");
    CHECK(err(std::string("\x89PNG\r\n\x1a\n\0\0", 10)) == "t.obj:2:1: error: byte 0x1a is not text: a binary file, not an OBJ file");
    CHECK(err(std::string("\xFF\xFEv\0 \0", 6)) == "t.obj:1:1: error: UTF-16 encoded file (byte order mark FF FE): OBJ must be UTF-8 or ASCII (convert with iconv -f UTF-16 -t UTF-8)");
    CHECK(err(std::string("v\0 \0""1\0", 6)) == "t.obj:1:2: error: NUL bytes between characters: a UTF-16 file without byte order mark? OBJ must be UTF-8 or ASCII");
    std::string late = "v 0 0 0\n" + std::string(5000, '#') + "\n";
    late += std::string("\x01x 1\n");
    CHECK(err(late) == "t.obj:3:1: error: unexpected control character '\\x01' (binary data? OBJ is a text format)");
    auto empty = ok("");
    CHECK(empty.mesh.positions.empty());
    auto comments = ok("# only a comment\n\n");
    CHECK(comments.warning_count == 0);
}

TEST_CASE("obj: mtllib and MTL materials - missing files and unknown materials", "[obj]") {
    test::TempDir dir;
    test::write_text(dir.file("a b.mtl"), "# x\nnewmtl skin\nKa 0.1 0.2 0.3\nKd 0.5\nKs 1 1 1\nNs 10\nd 0.5\nTr 0.25\nillum 2\n"
                                          "map_Kd -s 1 2 1 -clamp on face skin.png\nbump -bm 0.3 n.png\nPr 0.5\nnewmtl  eye \nKd 0 0 1\n");
    test::write_text(dir.file("c.mtl"), "newmtl skin\nKd 1 0 0\nnewmtl hair\nKd 0 1 0\nfoo 1\n");
    test::write_text(dir.file("m.obj"), std::string(kQuad) +
                                            "mtllib a b.mtl\nmtllib c.mtl missing.mtl\nusemtl eye\nf 1 2 3\nusemtl hair\nf 1 3 4\nusemtl nope\nf 2 3 4\n");
    ObjOptions o;
    auto r = load_obj_file(dir.file("m.obj"), o);
    REQUIRE(r.ok());
    const auto& mats = r->mesh.materials;
    REQUIRE(mats.size() == 3);
    CHECK(mats[0].name == "skin");
    CHECK(mats[0].Ka == glm::vec3(0.1f, 0.2f, 0.3f));
    CHECK(mats[0].Kd == glm::vec3(0.5f));
    CHECK((mats[0].Ns == 10.0f && mats[0].d == 0.5f && mats[0].Tr == 0.25f && mats[0].illum == 2));
    REQUIRE(mats[0].map("map_Kd"));
    CHECK(*mats[0].map("map_Kd") == "-s 1 2 1 -clamp on face skin.png");
    CHECK(map_file_name(*mats[0].map("map_Kd")) == "face skin.png");
    CHECK(map_file_name(*mats[0].map("bump")) == "n.png");
    CHECK(mats[0].other == std::vector<std::pair<std::string, std::string>>{{"Pr", "0.5"}});
    CHECK(mats[1].name == "eye");
    CHECK(mats[2].name == "hair");
    CHECK(r->mesh.triangles[0].material == 1);
    CHECK(r->mesh.triangles[1].material == 2);
    CHECK(r->mesh.triangles[2].material == -1);
    const std::string m = dir.file("m.obj");
    CHECK(warnings(*r) == dir.file("c.mtl") + ":5:1: warning: unknown MTL statement 'foo' kept as text\n" +
                              dir.file("c.mtl") + ": warning: material 'skin' defined again; the first definition is used\n" +
                              m + ":6: warning: material library 'missing.mtl' not found (" + dir.path() + "/missing.mtl); its materials are missing\n" +
                              m + ":11:8: warning: unknown material 'nope': the default material is used\n");
    // MTL errors: a warning in lenient mode, an error in strict mode.
    test::write_text(dir.file("bad.mtl"), "newmtl x\nKd 1 zz 0\n");
    test::write_text(dir.file("n.obj"), "mtllib bad.mtl\nv 0 0 0\n");
    auto lr = load_obj_file(dir.file("n.obj"));
    REQUIRE(lr.ok());
    CHECK(warnings(*lr) == dir.file("bad.mtl") + ":2:6: warning: malformed number 'zz': expected a decimal number; statement ignored\n");
    o.strict = true;
    auto sr = load_obj_file(dir.file("n.obj"), o);
    REQUIRE_FALSE(sr.ok());
    CHECK(sr.error().to_string() == dir.file("bad.mtl") + ":2:6: error: malformed number 'zz': expected a decimal number (strict mode)");
}

TEST_CASE("obj: writer round trip (parse -> write -> parse) is exact", "[obj]") {
    const std::string text =
        "mtllib m.mtl\no first\nv 0.1 0.2 0.3 1 0.5 0.25 0.125\nv 1e-40 -0 3.4028235e38\nv 1 1 0\nv -1 1 0\nv 0 0.5 0\n"
        "vt 0.5 0.25\nvt 0 1 0.5\nvn 0 0 1\ng a b\ns 3\nusemtl red\nf 1/1/1 2/2/1 3/1/1 5/2/1\nf 2 3 4 5\n"
        "usemtl none\nf 1//1 2//1 3//1\ng\no\nl 1/1 2/2 3/1\np 1 2\n";
    test::TempDir dir;
    test::write_text(dir.file("m.mtl"), "newmtl red\nKd 1 0 0\nmap_Kd -o 0.5 skin.png\n");
    test::write_text(dir.file("in.obj"), text);
    auto a = load_obj_file(dir.file("in.obj"));
    REQUIRE(a.ok());
    REQUIRE(write_obj(dir.file("out.obj"), a->mesh).ok());
    CHECK(test::file_exists(dir.file("out.mtl")));
    auto b = load_obj_file(dir.file("out.obj"));
    REQUIRE(b.ok());
    CHECK(mesh_difference(a->mesh, b->mesh) == "");
    // A second write is byte-identical.
    REQUIRE(write_obj(dir.file("out2.obj"), b->mesh, ObjWriteOptions{"out.mtl"}).ok());
    CHECK(test::read_text(dir.file("out.obj")) == test::read_text(dir.file("out2.obj")));
    CHECK(dir.list() == std::vector<std::string>{"in.obj", "m.mtl", "out.mtl", "out.obj", "out2.obj"});
}

TEST_CASE("obj: writer keeps names ending in a backslash (fuzzer finding)", "[obj]") {
    // A name can end in '\\' only before a comment or at the end of the file (else it is a continuation).
    auto a = ok("v 0 0 0\ng x\\ # c\np 1\no v 0 \\|\\0q\\");
    CHECK(a.mesh.objects == std::vector<std::string>{"v 0 \\|\\0q\\"});
    CHECK(a.mesh.groups == std::vector<std::string>{"x\\"});
    auto b = parse_obj_reference(encode_obj(a.mesh, ""), "rt.obj", opts());
    REQUIRE(b.ok());
    CHECK(mesh_difference(a.mesh, b->mesh) == "");
}

TEST_CASE("obj: writer keeps polygons with repeated corners as one polygon (fuzzer finding)", "[obj]") {
    // Ear clipping of "1 2 4 2 5 4" gives ears whose corners appear twice in the ring; putting the ears back
    // must try every place, else the polygon is written as separate triangles and its id is lost.
    auto a = ok("v 0 0 0\nv 2 2 0\nv 0 0.5 5\nv -2 1 0\nv 0 3 0\nf 1 2  -2 2 5 4\nf 1 2 5 4 4\n");
    REQUIRE(a.mesh.triangles.size() == 7);
    const std::string text = encode_obj(a.mesh, "");
    CHECK(text.find("f 1 2 4 2 5 4\n") != std::string::npos);
    CHECK(text.find("f 1 2 5 4 4\n") != std::string::npos);
    auto b = parse_obj_reference(text, "rt.obj", opts());
    REQUIRE(b.ok());
    CHECK(mesh_difference(a.mesh, b->mesh) == "");
}

TEST_CASE("obj: obj-info CLI", "[obj]") {
    test::TempDir dir;
    test::write_text(dir.file("q.obj"), std::string(kQuad) + "vt 0 0\nvn 0 0 1\no x\ng a\nf 1 2 3 4\nl 1 2 3\np 1\nvw 1\n");
    auto r = test::run_cli({"obj-info", dir.file("q.obj")});
    CHECK(r.exit_code == 0);
    CHECK(r.out == "file: " + dir.file("q.obj") +
                       "\nvertices: 4\ntexcoords: 1\nnormals: 1\ncolors: 0\ntriangles: 2\npolygons: 1\nlines: 1\n"
                       "line_segments: 2\npoints: 1\nobjects: 1\ngroups: 1\nmaterials: 0\nwarnings: 1\n  " +
                       dir.file("q.obj") + ":12:1: warning: unknown statement 'vw' skipped\n");
    auto j = test::run_cli({"obj-info", dir.file("q.obj"), "--json"});
    CHECK(j.exit_code == 0);
    CHECK(j.out.find("\"triangles\": 2") != std::string::npos);
    CHECK(j.out.find("\"line\": 12") != std::string::npos);
    auto s = test::run_cli({"obj-info", dir.file("q.obj"), "--strict"});
    CHECK(s.exit_code == 1);
    CHECK(s.err == "facetex: " + dir.file("q.obj") + ":12:1: error: unknown statement 'vw' (strict mode)\n");
    CHECK(test::run_cli({"obj-info"}).exit_code == 2);
    CHECK(test::run_cli({"obj-info", dir.file("q.obj"), "--bogus"}).exit_code == 2);
    auto h1 = test::run_cli({"obj-info", dir.file("q.obj"), "--hash", "--threads", "1"});
    auto h3 = test::run_cli({"obj-info", dir.file("q.obj"), "--hash", "--threads", "3"});
    CHECK(h1.exit_code == 0);
    CHECK(h1.out.find("mesh_sha256: ") != std::string::npos);
    CHECK(h1.out == h3.out);
    auto missing = test::run_cli({"obj-info", dir.file("none.obj")});
    CHECK(missing.exit_code == 1);
}

TEST_CASE("obj: load_obj_file reads chunks like parse_obj - also where a boundary search must widen its window", "[obj]") {
    // Chunk boundaries of a file are searched in windows read from the file (4 KiB, doubled as needed); lines
    // of 100 KiB and more, continuations, CRLF and lone CR around them must give the same chunks' content.
    std::string s = "\xEF\xBB\xBFv 0 0 0\r\nv 1 0 0\nv 1 1 0\rv 0 1 0\n";
    s += "# " + std::string(150000, 'x') + "\r\n";
    s += "g " + std::string(70000, 'a') + " \\\n" + std::string(70000, 'b') + "\n";
    for (int i = 0; i < 4000; ++i) {
        s += (i % 3 == 0) ? "f 1 2 3\r\n" : (i % 3 == 1) ? "f 1 2 \\\r\n 3 4\n" : "vt 0.5 0.25\rf -1 -2 -3\n";
        if (i % 997 == 0) s += "l 1 2 " + std::string(size_t(66000 + i), ' ') + "3\n";
    }
    s += "f 1 2 3";  // no final terminator
    test::TempDir tmp;
    const std::string path = tmp.file("windows.obj");
    test::write_text(path, s);
    auto ref = parse_obj_reference(s, path, opts());
    REQUIRE(ref.ok());
    for (std::size_t chunk : {std::size_t(0), std::size_t(1), std::size_t(1000), std::size_t(65536), std::size_t(65537),
                              std::size_t(140000), std::size_t(1) << 20}) {
        for (int threads : {1, 3}) {
            ObjOptions o = opts();
            o.chunk_bytes = chunk;
            o.threads = threads;
            auto r = chunk == 0 ? load_obj_file_reference(path, o) : load_obj_file(path, o);  // 0: the reference
            INFO("chunk " << chunk << ", threads " << threads);
            REQUIRE(r.ok());
            CHECK(mesh_difference(ref->mesh, r->mesh) == "");
            CHECK(r->warning_count == ref->warning_count);
            REQUIRE(r->warnings.size() == ref->warnings.size());
            for (std::size_t i = 0; i < r->warnings.size(); ++i)
                CHECK(r->warnings[i].to_string() == ref->warnings[i].to_string());
        }
    }
    // Chunks read with pread (where mapping fails) give the same result.
    for (int threads : {1, 3}) {
        auto r = obj_detail::load_file(path, opts(), obj_detail::ChunkPlan{4096, threads, false});
        INFO("pread, threads " << threads);
        REQUIRE(r.ok());
        CHECK(mesh_difference(ref->mesh, r->mesh) == "");
        CHECK(r->warning_count == ref->warning_count);
    }
    // An error late in the file keeps its line and column.
    test::write_text(path, s + "\nf 1 2 99\n");
    auto e0 = parse_obj_reference(s + "\nf 1 2 99\n", path, opts());
    REQUIRE_FALSE(e0.ok());
    for (std::size_t chunk : {std::size_t(0), std::size_t(4096)}) {
        ObjOptions o = opts();
        o.chunk_bytes = chunk;
        o.threads = 2;
        auto e = chunk == 0 ? load_obj_file_reference(path, o) : load_obj_file(path, o);
        REQUIRE_FALSE(e.ok());
        CHECK(e.error().to_string() == e0.error().to_string());
    }
}

TEST_CASE("obj: the index fast path (8 bytes at a time) equals a byte loop for every digit run and stop byte", "[obj]") {
    std::mt19937_64 rng(20);
    std::uint64_t swar = 0;
    for (int len = 0; len <= 12; ++len) {
        for (int stop = 0; stop < 256; ++stop) {
            for (int rep = 0; rep < 8; ++rep) {
                std::string t;
                for (int i = 0; i < len; ++i) t += static_cast<char>('0' + rng() % 10);
                t += static_cast<char>(stop);
                while (t.size() < 16) t += static_cast<char>(rng() % 256);
                std::uint64_t ref = 0;
                int nd = 0;
                while (nd < static_cast<int>(t.size()) && t[static_cast<std::size_t>(nd)] >= '0' &&
                       t[static_cast<std::size_t>(nd)] <= '9') {
                    if (nd < 19) ref = ref * 10 + static_cast<std::uint64_t>(t[static_cast<std::size_t>(nd)] - '0');
                    ++nd;
                }
                INFO("len " << len << " stop " << stop);
                int n = -1;
                const std::uint64_t v = obj_detail::swar_digits(t.data(), n);
                REQUIRE(n == std::min(nd, 8));
                if (n >= 1 && n <= 7) {
                    REQUIRE(v == ref);
                    ++swar;
                }
                // scan_index on the whole buffer and on an exact-size copy (< 8 bytes left: the byte loop).
                for (std::uint64_t total : {std::uint64_t(0), std::uint64_t(ref), std::uint64_t(ref ? ref - 1 : 0),
                                            std::uint64_t(1) << 40}) {
                    const bool want = nd >= 1 && nd <= 10 && ref >= 1 && ref <= total;
                    for (std::size_t size : {t.size(), static_cast<std::size_t>(len + 1)}) {
                        if (size < t.size() && nd > len) continue;  // a digit stop byte: the run goes on past the copy
                        std::vector<char> buf(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(size));
                        const char* q = buf.data();
                        Index out = 12345;
                        const bool got = obj_detail::scan_index(q, buf.data() + buf.size(), total, out);
                        REQUIRE(got == want);
                        if (got) {
                            REQUIRE(out == static_cast<Index>(ref - 1));
                            REQUIRE(q == buf.data() + nd);
                        } else {
                            REQUIRE(q == buf.data());
                        }
                    }
                }
            }
        }
    }
    CHECK(swar > 10000);
}

TEST_CASE("obj: the fast number path gives exactly std::from_chars<float> whenever it answers", "[obj]") {
    std::uint64_t answered = 0, asked = 0;
    auto check = [&](const std::string& t) {
        ++asked;
        // An exact-size copy, so reading past the end is an ASan finding.
        std::vector<char> buf(t.begin(), t.end());
        const char* b = buf.data();
        const char* e = b + buf.size();
        float fast = 0.0f;
        const char* stop = nullptr;
        const bool ok = obj_detail::fast_float(b, e, fast, stop);
        // The same number followed by a separator and more bytes (the digit runs then take the 8-bytes-at-a-
        // time path): the same answer, stop and bits.
        const std::string padded = t + " 12345678";
        float fast2 = 0.0f;
        const char* stop2 = nullptr;
        const bool ok2 = obj_detail::fast_float(padded.data(), padded.data() + padded.size(), fast2, stop2);
        INFO("'" << t << "'");
        REQUIRE(ok == ok2);
        if (!ok) return;
        REQUIRE(stop2 - padded.data() == stop - b);
        REQUIRE(std::memcmp(&fast, &fast2, 4) == 0);
        ++answered;
        float ref = 0.0f;
        const auto r = facetex::real_from_chars(b, e, ref);
        REQUIRE(r.ec == std::errc());
        REQUIRE(r.ptr == stop);
        std::uint32_t x, y;
        std::memcpy(&x, &fast, 4);
        std::memcpy(&y, &ref, 4);
        REQUIRE(x == y);
    };
    // Tricky strings: float halfway points (16777217 = 2^24 + 1 is halfway between 2^24 and 2^24 + 2; just above
    // or below it the double rounds onto the halfway point), 19 and 20 digits, leading zeros, exponent forms, the
    // limits of the exact ranges, denormals, signed zeros, numbers followed by other bytes.
    const char* tricky[] = {
        "0", "-0", "0.0", "-0.000000", "00000000000000000000", "0000000000000000001", "0000.5", "1", "-1", "0.1", "0.2",
        "0.3", "0.7", "1.5", "3.14159265", "0.123456", "-0.099749", "0.997495", "16777216", "16777217", "16777218",
        "16777219", "16777217.0", "16777217.000000001", "16777216.999999999", "1.6777217e7", "1.6777217000000001e7",
        "33554434", "33554435", "33554438", "8388609.5", "8388608.5", "0.500000029802322387695", "1.00000005960464477",
        "1.0000000596046448", "1.0000000596046447", "9007199254740992", "9007199254740993", "9007199254740991",
        "1234567890123456789", "12345678901234567890", "0.1234567890123456789", "0.12345678901234567890",
        "1e0", "1e1", "1E5", "1e+5", "1e-5", "1e10", "1e11", "1e22", "1e23", "1e-22", "1e-23", "9e22", "9.99e22",
        "1e-10", "1e-11", "3.4028235e38", "3.4028236e38", "1e38", "1e39", "1.17549435e-38", "1.4e-45", "1e-45", "1e-46",
        "7e-46", "0.000000000000000000001", "0e5", "0.0e-999", "5e-324", "1e", "1e+", "1e-", ".5", "5.", ".", "-", "-.5",
        "+1", "1.5x", "1.5 2", "1/2", "1.2.3", "--1", "1e5e5", "123456789", "1234567.8", "0.000001", "100000000000",
        "4294967296", "18446744073709551615", "18446744073709551616", "2.5e-10", "7.038531e-26", "4.7019774e-38",
        "1.1754942e-38", "6.0e-8", "5.9604645e-8", "16777217e-7", "16777217e-22", "9007199254740993e-22"};
    for (const char* t : tricky) check(t);
    std::mt19937_64 rng(20261213);
    auto digits = [&](int n) {
        std::string d;
        for (int i = 0; i < n; ++i) d += static_cast<char>('0' + rng() % 10);
        return d;
    };
    char buf[96];
    for (int i = 0; i < 200000; ++i) {
        std::string t;
        switch (i % 6) {
            case 0: {  // random digit strings of 1..21 digits, with and without a fraction and an exponent
                if (rng() % 2) t += '-';
                t += digits(1 + static_cast<int>(rng() % 10));
                if (rng() % 4) t += "." + digits(static_cast<int>(rng() % 12));
                if (rng() % 3 == 0) {  // one rng() call per statement: the same strings with every compiler
                    t += rng() % 2 ? "e" : "E";
                    t += rng() % 2 ? "-" : "";
                    t += std::to_string(rng() % 30);
                }
                break;
            }
            case 1: {  // printf shapes of random floats
                std::uint32_t u = static_cast<std::uint32_t>(rng());
                float f;
                std::memcpy(&f, &u, 4);
                if (!std::isfinite(f)) f = 1.0f;
                std::snprintf(buf, sizeof buf, (rng() % 2) ? "%.6f" : "%.9g", static_cast<double>(f));
                t = buf;
                break;
            }
            case 2: {  // shortest round-trip text of floats of moderate magnitude (what writers emit)
                const float mant = static_cast<float>(rng() % (1u << 24));
                const float f = std::ldexp(mant, static_cast<int>(rng() % 60) - 40);
                auto r = facetex::real_to_chars(buf, buf + sizeof buf, f);
                t.assign(buf, r.ptr);
                break;
            }
            case 3:
            case 4: {  // near a halfway point between two floats: its exact digits, cut to 16..20 digits, +-1
                const float frac = static_cast<float>(rng() % (1u << 23)) / 8388608.0f;
                const float f = std::ldexp(1.0f + frac, static_cast<int>(rng() % 80) - 40);
                const double h = (static_cast<double>(f) + static_cast<double>(std::nextafter(f, 2.0f * f + 1.0f))) / 2.0;
                std::snprintf(buf, sizeof buf, "%.*e", 15 + static_cast<int>(rng() % 5), h);
                t = buf;
                if (i % 6 == 4) {  // nudge the last mantissa digit
                    const std::size_t epos = t.find('e');
                    char& last = t[epos - 1];
                    last = static_cast<char>(last == '9' ? '8' : last + 1);
                }
                break;
            }
            default: {  // integers and fixed-point numbers of 17..20 digits around 2^53 and 2^24
                const std::uint64_t base = (rng() % 2) ? (std::uint64_t(1) << 53) : (std::uint64_t(1) << 24);
                const std::uint64_t v = base - 50 + rng() % 100;
                t = std::to_string(v);
                if (rng() % 2) t.insert(t.size() - static_cast<std::size_t>(rng() % 8) - 1, ".");
                break;
            }
        }
        check(t);
    }
    INFO(answered << " of " << asked << " answered by the fast path");
    CHECK(answered > asked / 2);
    // The common shapes must take it.
    for (const char* t : {"0.123456", "-0.099749", "1", "0.000000", "1.5e3", "0.123456789", "1234567.891"}) {
        float v;
        const char* stop;
        CHECK(obj_detail::fast_float(t, t + std::strlen(t), v, stop));
    }
}

namespace {

bool same_counts(const obj_detail::Counts& a, const obj_detail::Counts& b) {
    return a.lines == b.lines && a.v == b.v && a.vt == b.vt && a.vn == b.vn && a.tris == b.tris &&
           a.faces == b.faces && a.segs == b.segs && a.lelems == b.lelems && a.points == b.points &&
           a.pelems == b.pelems;
}

}  // namespace

TEST_CASE("obj: the prescan's SSE2 and AVX2 plain-line paths count the same", "[obj]") {
    // Lines of every shape the plain path takes or leaves to the general grammar, in random order and lengths,
    // so that terminators, CRLF pairs, tokens and special bytes fall on every position of the 64-byte blocks.
    const char* const pieces[] = {"v 1 2 3\n", "vt 0.5 0.25\n", "vn 0 0 1\n", "f 1 2 3\n", "f 1/1/1 2/2/2 3/3/3 4/4/4\n",
                                  "f\t1//1\t2//2  3//3 \n", "  v 1 2 3\n", "l 1 2 3\n", "p 1\n", "p\n", "f 1 2\n",
                                  "vx 1\n", "f1 2 3\n", "v 1 2 3\r\n", "f 1 2 3 4\r\n", "v 1 2\r3\n", "# c\n",
                                  "f 1 2 3 # 4 5\n", "f 1 2 \\\n 3 4\n", "g a#b\n", "\n", "\r\n", "\r", "vt 1\\\\\n",
                                  "f 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29\n"};
    std::mt19937 rng(7);
    for (int round = 0; round < 300; ++round) {
        std::string text;
        const int n = static_cast<int>(rng() % 200);
        for (int i = 0; i < n; ++i) text += pieces[rng() % (sizeof pieces / sizeof pieces[0])];
        if (rng() % 2 && !text.empty()) text.pop_back();  // no final terminator
        const std::vector<char> buf(text.begin(), text.end());  // exact size: reading past it is an ASan finding
        const char* b = buf.data();
        const char* e = b + buf.size();
        const obj_detail::Counts sse = obj_detail::prescan(b, e, obj_detail::ScanIsa::Sse2);
        INFO(text);
        // The general grammar alone (no 64-byte block ever complete) is the reference.
        obj_detail::Counts ref;
        for (const char* p = b; p < e;) {
            const char* q = obj_detail::find_boundary(b, p + 1 < e ? p + 1 : e, e);
            if (q <= p) q = e;
            ref.add(obj_detail::prescan(p, q, obj_detail::ScanIsa::Sse2));
            p = q;
        }
        CHECK(same_counts(sse, ref));
        if (obj_detail::have_avx2()) CHECK(same_counts(obj_detail::prescan(b, e, obj_detail::ScanIsa::Avx2), sse));
    }
    // A blank (or separators-only) line whose '\n' is the buffer's last byte, at the end of a full 64-byte
    // block: the keyword look-ahead must not read past it (the libFuzzer finding
    // tools/fuzz/corpus_obj/regress-blank-line-at-buffer-end.obj; the ASan leg of the matrix reads this too).
    for (const char* tail : {"\n", " \n", "\t \n", "\r\n"})
        for (std::size_t size : {64u, 128u, 192u}) {
            std::string text;
            while (text.size() + 8 + std::strlen(tail) <= size) text += "v 1 2 3\n";
            while (text.size() + std::strlen(tail) < size) text += "\n";
            text += tail;
            REQUIRE(text.size() == size);
            const std::vector<char> buf(text.begin(), text.end());
            const obj_detail::Counts c = obj_detail::prescan(buf.data(), buf.data() + buf.size(), obj_detail::ScanIsa::Sse2);
            CHECK(c.v == static_cast<std::int64_t>((size - std::strlen(tail)) / 8));
            if (obj_detail::have_avx2())
                CHECK(same_counts(obj_detail::prescan(buf.data(), buf.data() + buf.size(), obj_detail::ScanIsa::Avx2), c));
        }
}
