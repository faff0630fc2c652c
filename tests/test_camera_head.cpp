// Tests of the procedural head, the checkerboard texture and the cylindrical unwrap (SPEC.md §3.4, §3.5).
#include "facetex/head.hpp"
#include "facetex/project.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace facetex;
using facetex::test::check_reference;
using facetex::test::check_reference_bytes;

namespace {

// Float32 arrays as little-endian bytes (the byte order the reference hashes are defined on).
std::vector<std::uint8_t> le_bytes(const std::vector<glm::vec3>& v) {
    std::vector<std::uint8_t> out;
    out.reserve(v.size() * 12);
    for (const glm::vec3& p : v)
        for (int k = 0; k < 3; ++k) {
            std::uint32_t u;
            const float f = p[k];
            std::memcpy(&u, &f, 4);
            for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>((u >> (8 * b)) & 0xffu));
        }
    return out;
}

}  // namespace

TEST_CASE("procedural head: closed - consistently wound - outward - head-sized", "[project]") {
    const Mesh m = procedural_head_mesh();
    const ProceduralHeadStats s = mesh_topology_stats(m);
    CHECK(s.vertices == 128 * 63 + 2);
    CHECK(s.triangles == 2 * 128 * 63);
    CHECK(s.texcoords == 63 * 129 + 2 * 128);
    CHECK(m.normals.size() == m.positions.size());
    CHECK(s.boundary_edges == 0);      // every edge shared by exactly two triangles
    CHECK(s.nonmanifold_edges == 0);
    CHECK(s.inconsistent_edges == 0);  // the two triangles traverse each edge in opposite directions
    CHECK(s.volume > 0.0);             // counter-clockwise seen from outside
    // Sized like the Lee Perry-Smith skull: x about +-1.9, y -1.1 .. 3.97, nose tip near z = 2.5.
    CHECK(s.bbox_min[0] == -s.bbox_max[0]);
    CHECK(s.bbox_max[0] > 1.7);
    CHECK(s.bbox_max[0] < 2.2);
    CHECK(s.bbox_min[1] == Approx(-1.05).margin(1e-6));
    CHECK(s.bbox_max[1] == Approx(3.8).margin(1e-6));
    CHECK(s.bbox_max[2] > 2.3);
    CHECK(s.bbox_max[2] < 2.7);
    CHECK(s.bbox_min[2] < -2.0);
    // The frontmost vertex is on the nose (x = 0, below the eyes), and its normal faces +Z.
    std::size_t tip = 0;
    for (std::size_t i = 0; i < m.positions.size(); ++i)
        if (m.positions[i].z > m.positions[tip].z) tip = i;
    CHECK(m.positions[tip].x == 0.0f);
    CHECK(m.positions[tip].y > 0.8f);
    CHECK(m.positions[tip].y < 1.6f);
    CHECK(m.normals[tip].z > 0.9f);
    for (const glm::vec3& n : m.normals) CHECK(std::fabs((n.x * n.x + n.y * n.y + n.z * n.z) - 1.0f) < 1e-5f);
    // Texcoords: inside [0, 1], no triangle spans more than one column step in u (the seam is duplicated).
    for (const Triangle& t : m.triangles) {
        float lo = 2.0f, hi = -1.0f;
        for (int k = 0; k < 3; ++k) {
            REQUIRE(t.t[k] < m.texcoords.size());
            const glm::vec3 uv = m.texcoords[t.t[k]];
            CHECK(uv.x >= 0.0f);
            CHECK(uv.x <= 1.0f);
            CHECK(uv.y >= 0.0f);
            CHECK(uv.y <= 1.0f);
            lo = std::min(lo, uv.x);
            hi = std::max(hi, uv.x);
        }
        CHECK(hi - lo <= 1.0f / 128.0f + 1e-6f);
    }
}

TEST_CASE("procedural head: golden hashes and determinism", "[project]") {
    const Mesh m = procedural_head_mesh();
    const Mesh m2 = procedural_head_mesh();
    CHECK(le_bytes(m.positions) == le_bytes(m2.positions));
    const auto pos = le_bytes(m.positions);
    const std::string e1 = check_reference_bytes("project/head_positions", static_cast<int>(m.positions.size()), 1, 3,
                                                 pos.data(), pos.size(), "procedural_head_mesh() positions, float32 LE");
    CHECK(e1 == "");
    const auto nrm = le_bytes(m.normals);
    const std::string e2 = check_reference_bytes("project/head_normals", static_cast<int>(m.normals.size()), 1, 3,
                                                 nrm.data(), nrm.size(), "procedural_head_mesh() normals, float32 LE");
    CHECK(e2 == "");
    const Image tex = procedural_head_texture();
    CHECK(tex.width == 1024);
    CHECK(tex.height == 1024);
    CHECK(tex.channels == 3);
    const std::string e3 = check_reference("project/head_texture", tex, "facetex head -o DIR (texture.png)");
    CHECK(e3 == "");
    // Features where the geometry has them: the pupil centre of the subject's left eye (theta 17, phi 87) is
    // dark, the lips (theta 0, phi 121) red, the crown (phi 10) hair-brown, a cheek skin-coloured.
    auto at = [&](double theta, double phi) {
        const int x = static_cast<int>((theta + 180.0) / 360.0 * 1024.0), y = static_cast<int>(phi / 180.0 * 1024.0);
        return tex.pixel(x, y);
    };
    CHECK(at(17.0, 87.0)[0] < 40);
    CHECK(at(0.0, 121.0)[0] > at(0.0, 121.0)[1] + 60);
    CHECK(at(0.0, 10.0)[0] < 110);
    CHECK(at(40.0, 112.0)[0] > 180);
    // A smaller texture is a different, still deterministic, picture.
    HeadParams small;
    small.texture_size = 64;
    CHECK(procedural_head_texture(small).data == procedural_head_texture(small).data);
}

TEST_CASE("checkerboard texture: cells - lines - odd sizes - golden hash", "[project]") {
    const std::uint8_t a[3] = {250, 250, 250}, b[3] = {30, 30, 30}, line[3] = {255, 0, 0};
    const Image img = procedural_checker_texture(13, 7, 3, 2, a, b, line);
    REQUIRE(img.width == 13);
    REQUIRE(img.height == 7);
    // Column cells: x * 3 / 13 -> 0 for x 0..4, 1 for 5..8, 2 for 9..12; first columns 0, 5, 9.
    // Row cells: y * 2 / 7 -> 0 for y 0..3, 1 for 4..6; first rows 0, 4.
    auto is = [&](int x, int y, const std::uint8_t* c) {
        const std::uint8_t* p = img.pixel(x, y);
        return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
    };
    CHECK(is(0, 2, line));
    CHECK(is(5, 2, line));
    CHECK(is(9, 1, line));
    CHECK(is(3, 0, line));
    CHECK(is(3, 4, line));
    CHECK(is(3, 2, a));   // cell (0, 0)
    CHECK(is(7, 2, b));   // cell (1, 0)
    CHECK(is(12, 2, a));  // cell (2, 0)
    CHECK(is(3, 6, b));   // cell (0, 1)
    CHECK(is(7, 5, a));   // cell (1, 1)
    const Image big = procedural_checker_texture(256, 256, 16, 16, a, b, line);
    CHECK(check_reference("project/checker_256", big, "procedural_checker_texture(256, 256, 16, 16)") == "");
}

TEST_CASE("cylindrical unwrap: exact u at the cardinal directions - seam duplicates", "[project]") {
    // An asymmetric octagonal prism around the y axis: ring vertices at angles 0, 45, ... from +Z toward +X.
    Mesh m;
    const float r = 1.0f, h = 0.70710678f;
    const glm::vec3 dirs[8] = {{0, 0, r}, {h, 0, h}, {r, 0, 0}, {h, 0, -h}, {0, 0, -r}, {-h, 0, -h}, {-r, 0, 0}, {-h, 0, h}};
    for (int k = 0; k < 2; ++k)
        for (const auto& d : dirs) m.positions.push_back(d + glm::vec3(0.0f, k ? 3.0f : -1.0f, 0.0f));
    for (Index i = 0; i < 8; ++i) {
        const Index j = (i + 1) % 8;
        Triangle t1, t2;
        t1.p[0] = i; t1.p[1] = j; t1.p[2] = 8 + j;
        t2.p[0] = i; t2.p[1] = 8 + j; t2.p[2] = 8 + i;
        m.triangles.push_back(t1);
        m.triangles.push_back(t2);
    }
    auto st = cylindrical_unwrap(m);
    REQUIRE(st.ok());
    CHECK(st->axis_x == 0.0);
    CHECK(st->axis_z == 0.0);
    CHECK(st->y_min == -1.0);
    CHECK(st->y_max == 3.0);
    CHECK(m.texcoords[0].x == 0.5f);   // front
    CHECK(m.texcoords[2].x == 0.75f);  // +X
    CHECK(m.texcoords[6].x == 0.25f);  // -X
    CHECK(m.texcoords[4].x == 1.0f);   // the back: det_atan2(0, -1) = pi
    CHECK(m.texcoords[0].y == 0.0f);
    CHECK(m.texcoords[8].y == 1.0f);
    // Quads 3-4 and 4-5 touch the back: only 4-5 (u 1.0 .. 0.125) crosses; its vertices 5 and 13 get u + 1.
    CHECK(st->seam_triangles == 2);
    CHECK(st->duplicated_texcoords == 2);
    CHECK(m.texcoords.size() == 18);
    CHECK(m.texcoords[16].x == 1.125f);
    for (const Triangle& t : m.triangles) {
        float lo = 9.0f, hi = -9.0f;
        for (int k = 0; k < 3; ++k) {
            lo = std::min(lo, m.texcoords[t.t[k]].x);
            hi = std::max(hi, m.texcoords[t.t[k]].x);
        }
        CHECK(hi - lo <= 0.125f);
    }
    Mesh none;
    CHECK(cylindrical_unwrap(none).error().message == "cylindrical uv: the mesh has no triangles");
    Mesh flat = m;
    for (auto& p : flat.positions) p.y = 2.0f;
    CHECK(cylindrical_unwrap(flat).error().message == "cylindrical uv: y range [2, 2] is empty");
}

TEST_CASE("cylindrical unwrap of the procedural head", "[project]") {
    Mesh m = procedural_head_mesh();
    // The axis through the poles, so the pole fans are the only singular triangles.
    CylindricalUvParams p;
    p.has_axis = true;
    p.axis_x = 0.0;
    p.axis_z = static_cast<double>(m.positions[0].z);
    auto st = cylindrical_unwrap(m, p);
    REQUIRE(st.ok());
    // The back column (theta = -180) lies on the seam (u = 1): the 63 quads between it and column 1 cross it.
    CHECK(st->seam_triangles == 2 * 62 + 2);
    const Index bottom = static_cast<Index>(m.positions.size() - 1);
    for (const Triangle& t : m.triangles) {
        float lo = 9.0f, hi = -9.0f;
        bool pole = false;
        for (int k = 0; k < 3; ++k) {
            lo = std::min(lo, m.texcoords[t.t[k]].x);
            hi = std::max(hi, m.texcoords[t.t[k]].x);
            pole = pole || t.p[k] == 0 || t.p[k] == bottom;
        }
        CHECK(hi - lo <= (pole ? 0.5f : 0.02f));
    }
    // The default axis (bounding-box centre) also works.
    Mesh d = procedural_head_mesh();
    auto sd = cylindrical_unwrap(d);
    REQUIRE(sd.ok());
    CHECK(sd->axis_x == 0.0);
}

TEST_CASE("facetex head CLI writes the texture and the mesh statistics", "[project]") {
    facetex::test::TempDir tmp;
    const std::string dir = tmp.file("out");
    auto r = facetex::test::run_cli({"head", "-o", dir, "--texture-size", "64", "--checker", "8", "--quiet"});
    REQUIRE(r.exit_code == 0);
    CHECK(r.err == "");
    auto tex = load_image(dir + "/texture.png");
    REQUIRE(tex.ok());
    HeadParams hp;
    hp.texture_size = 64;
    CHECK(tex->data == procedural_head_texture(hp).data);
    auto ck = load_image(dir + "/checker.png");
    REQUIRE(ck.ok());
    CHECK(ck->width == 64);
    const std::string js = facetex::test::read_text(dir + "/head.json");
    CHECK(js.find("\"triangles\": 16128") != std::string::npos);
    CHECK(js.find("\"closed\": true") != std::string::npos);
    CHECK(js.find("\"boundary_edges\": 0") != std::string::npos);

    auto u = facetex::test::run_cli({"head"});
    CHECK(u.exit_code == 2);
    CHECK(u.err.find("missing -o DIR") != std::string::npos);
    auto u2 = facetex::test::run_cli({"head", "-o", dir, "--columns", "30"});
    CHECK(u2.exit_code == 2);
    // An output "directory" that is a file: a data error, exit 1.
    facetex::test::write_text(tmp.file("afile"), "x");
    auto e = facetex::test::run_cli({"head", "-o", tmp.file("afile"), "--texture-size", "16"});
    CHECK(e.exit_code == 1);
    CHECK(e.err.find("afile") != std::string::npos);
}
