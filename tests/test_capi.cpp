// The C API (include/facetex/facetex.h, SPEC.md §8): every bad input gets its status and exact message and never
// crashes (null pointers per argument, buffers one element too small, truncated OBJ buffers, sizes over the
// limits, unknown enum values); the message buffer rules; the same bytes as the C++ calls (a golden render
// against its manifest rows, the image stages against their C++ functions); a C99 caller (capi_c_compile.c).
#include "facetex/facetex.h"

#include "facetex/blend.hpp"
#include "facetex/camera.hpp"
#include "facetex/color.hpp"
#include "facetex/head.hpp"
#include "facetex/obj.hpp"
#include "facetex/pyramid.hpp"
#include "facetex/raster.hpp"
#include "facetex/segment.hpp"
#include "facetex/sha256.hpp"
#include "facetex/shapes.hpp"

#include "../src/capi/capi_internal.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

extern "C" int facetex_capi_c_smoke(char* hex_out, size_t hex_size);

using namespace facetex;

namespace {

// A small textured OBJ with normals: 4 positions, 4 texcoords, 2 normals, 2 triangles (odd values on purpose).
const char kQuadObj[] =
    "v -1 -1 0.25\nv 1.5 -1 0\nv 1 1 -0.5\nv -1 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\nvn 0 0.6 0.8\n"
    "f 1/1/1 2/2/1 3/3/2\nf 1/1/1 3/3/2 4/4/2\n";

facetex_mesh* parse(const char* text, std::size_t size, unsigned flags = 0) {
    facetex_mesh* m = nullptr;
    char msg[256];
    const facetex_status s = facetex_mesh_parse_obj(text, size, "quad.obj", flags, &m, msg, sizeof msg);
    INFO(msg);
    REQUIRE(s == FACETEX_OK);
    REQUIRE(m != nullptr);
    return m;
}

struct Mesh_ {
    facetex_mesh* m;
    explicit Mesh_(facetex_mesh* p) : m(p) {}
    ~Mesh_() { facetex_mesh_destroy(m); }
    Mesh_(const Mesh_&) = delete;
    Mesh_& operator=(const Mesh_&) = delete;
};

// An odd-sized asymmetric RGB(A) test image: a green backdrop with a skin-coloured off-centre ellipse.
std::vector<std::uint8_t> green_screen(int w, int h, int c) {
    std::vector<std::uint8_t> px(std::size_t(w) * std::size_t(h) * std::size_t(c));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* p = &px[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(c)];
            const double dx = (x - 0.4 * w) / (0.25 * w), dy = (y - 0.55 * h) / (0.3 * h);
            const bool fg = dx * dx + dy * dy < 1.0;
            const int n = (x * 7 + y * 13) % 9;
            p[0] = std::uint8_t(fg ? 200 + n : 30 + n);
            p[1] = std::uint8_t(fg ? 150 - n : 180 + n);
            p[2] = std::uint8_t(fg ? 120 + n : 40 + n);
            if (c == 4) p[3] = 255;
        }
    return px;
}

facetex_image image_of(const std::vector<std::uint8_t>& px, int w, int h, int c) {
    return facetex_image{px.data(), w, h, c, 0};
}

// status and message of one call
struct Got {
    facetex_status status;
    std::string msg;
};

template <class F>
Got call(F&& f) {
    char msg[512];
    std::memset(msg, 'x', sizeof msg);
    const facetex_status s = f(msg, sizeof msg);
    REQUIRE(std::memchr(msg, '\0', sizeof msg) != nullptr);
    return Got{s, msg};
}

#define CHECK_GOT(expr, want_status, want_msg)                                                   \
    do {                                                                                         \
        const Got g_ = call([&](char* msg, size_t msg_size) { return (expr); });                 \
        INFO("call: " #expr);                                                                    \
        CHECK(facetex_status_name(g_.status) == std::string(facetex_status_name(want_status)));  \
        CHECK(g_.msg == std::string(want_msg));                                                  \
    } while (0)

}  // namespace

TEST_CASE("capi: version and status names", "[capi]") {
    CHECK(std::string(facetex_version()) == std::string(facetex::version()));
    CHECK(std::string(facetex_status_name(FACETEX_OK)) == "FACETEX_OK");
    CHECK(std::string(facetex_status_name(FACETEX_ERR_BUFFER_TOO_SMALL)) == "FACETEX_ERR_BUFFER_TOO_SMALL");
    CHECK(std::string(facetex_status_name(FACETEX_ERR_INTERNAL)) == "FACETEX_ERR_INTERNAL");
    CHECK(std::string(facetex_status_name(9)) == "FACETEX_STATUS_UNKNOWN");
    CHECK(std::string(facetex_status_name(-1)) == "FACETEX_STATUS_UNKNOWN");
}

TEST_CASE("capi: the message buffer is always NUL-terminated and truncation ends in three dots", "[capi]") {
    facetex_mesh* m = reinterpret_cast<facetex_mesh*>(1);
    const std::string full = "facetex_mesh_parse_obj: text is NULL";
    // NULL buffer: no message, the status alone.
    CHECK(facetex_mesh_parse_obj(nullptr, 0, nullptr, 0, &m, nullptr, 100) == FACETEX_ERR_NULL_ARGUMENT);
    CHECK(m == nullptr);  // *out is NULL on error
    char buf[80];
    // Size 0: nothing written.
    std::memset(buf, 'x', sizeof buf);
    CHECK(facetex_mesh_parse_obj(nullptr, 0, nullptr, 0, &m, buf, 0) == FACETEX_ERR_NULL_ARGUMENT);
    CHECK(buf[0] == 'x');
    const struct {
        std::size_t size;
        std::string text;
    } cases[] = {{1, ""}, {2, "f"}, {3, "fa"}, {4, "..."}, {5, "f..."}, {12, "facetex_..."},
                 {full.size(), full.substr(0, full.size() - 4) + "..."}, {full.size() + 1, full}, {64, full}};
    for (const auto& c : cases) {
        std::memset(buf, 'x', sizeof buf);
        CHECK(facetex_mesh_parse_obj(nullptr, 0, nullptr, 0, &m, buf, c.size) == FACETEX_ERR_NULL_ARGUMENT);
        INFO("msg_size " << c.size);
        CHECK(std::string(buf) == c.text);
        CHECK(std::strlen(buf) == c.text.size());
        CHECK(buf[c.size] == 'x');  // nothing beyond msg_size
    }
    // Success writes "".
    std::memset(buf, 'x', sizeof buf);
    Mesh_ q(nullptr);
    CHECK(facetex_mesh_parse_obj(kQuadObj, sizeof kQuadObj - 1, nullptr, 0, &q.m, buf, sizeof buf) == FACETEX_OK);
    CHECK(std::string(buf) == "");
}

TEST_CASE("capi: no exception crosses the boundary", "[capi]") {
    using facetex::capi::Call;
    using facetex::capi::guarded;
    char msg[128];
    CHECK(guarded("f", msg, sizeof msg, [](const Call&) -> facetex_status { throw std::bad_alloc(); }) ==
          FACETEX_ERR_NO_MEMORY);
    CHECK(std::string(msg) == "f: out of memory");
    CHECK(guarded("f", msg, sizeof msg, [](const Call&) -> facetex_status { throw std::runtime_error("boom"); }) ==
          FACETEX_ERR_INTERNAL);
    CHECK(std::string(msg) == "f: internal error: boom");
    CHECK(guarded("f", msg, sizeof msg, [](const Call&) -> facetex_status { throw 42; }) == FACETEX_ERR_INTERNAL);
    CHECK(std::string(msg) == "f: internal error: unknown exception");
    CHECK(guarded("f", msg, sizeof msg, [](const Call&) -> facetex_status {
              std::vector<int> v;
              v.reserve(v.max_size() + 1);  // std::length_error
              return FACETEX_OK;
          }) == FACETEX_ERR_NO_MEMORY);
    CHECK(std::string(msg) == "f: out of memory (length error)");
}

TEST_CASE("capi: OBJ from memory and the copy-out of its arrays", "[capi]") {
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    facetex_mesh_info info;
    CHECK_GOT(facetex_mesh_get_info(q.m, &info, msg, msg_size), FACETEX_OK, "");
    CHECK(info.positions == 4);
    CHECK(info.texcoords == 4);
    CHECK(info.normals == 2);
    CHECK(info.triangles == 2);
    CHECK(info.has_colors == 0);
    CHECK(info.warnings == 0);
    CHECK(info.bbox_min[0] == -1.0f);
    CHECK(info.bbox_min[1] == -1.0f);
    CHECK(info.bbox_min[2] == -0.5f);
    CHECK(info.bbox_max[0] == 1.5f);
    CHECK(info.bbox_max[1] == 1.0f);
    CHECK(info.bbox_max[2] == 0.25f);

    std::vector<float> f(12);
    CHECK_GOT(facetex_mesh_copy_positions(q.m, f.data(), 12, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(f == std::vector<float>{-1, -1, 0.25f, 1.5f, -1, 0, 1, 1, -0.5f, -1, 1, 0});
    std::vector<float> t(8);
    CHECK_GOT(facetex_mesh_copy_texcoords(q.m, t.data(), 8, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(t == std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1});
    std::vector<float> n(6);
    CHECK_GOT(facetex_mesh_copy_normals(q.m, n.data(), 6, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(n == std::vector<float>{0, 0, 1, 0, 0.6f, 0.8f});
    std::vector<std::uint32_t> ix(6);
    CHECK_GOT(facetex_mesh_copy_indices(q.m, FACETEX_INDEX_POSITION, ix.data(), 6, nullptr, msg, msg_size), FACETEX_OK,
              "");
    CHECK(ix == std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
    CHECK_GOT(facetex_mesh_copy_indices(q.m, FACETEX_INDEX_NORMAL, ix.data(), 6, nullptr, msg, msg_size), FACETEX_OK,
              "");
    CHECK(ix == std::vector<std::uint32_t>{0, 0, 1, 0, 1, 1});
    // Absent texcoords are FACETEX_NO_INDEX.
    const char tri[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    Mesh_ m(parse(tri, sizeof tri - 1));
    std::uint32_t ti[3] = {0, 0, 0};
    CHECK_GOT(facetex_mesh_copy_indices(m.m, FACETEX_INDEX_TEXCOORD, ti, 3, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(ti[0] == FACETEX_NO_INDEX);
    CHECK(ti[2] == FACETEX_NO_INDEX);
    // Empty arrays: a NULL buffer with capacity 0 is fine when nothing is needed.
    CHECK_GOT(facetex_mesh_copy_texcoords(m.m, nullptr, 0, nullptr, msg, msg_size), FACETEX_OK, "");
    // An empty buffer is an empty mesh.
    Mesh_ e(parse("", 0));
    CHECK_GOT(facetex_mesh_get_info(e.m, &info, msg, msg_size), FACETEX_OK, "");
    CHECK(info.positions == 0);
    CHECK(info.bbox_max[0] == 0.0f);
    // A lenient-mode warning is counted; strict mode makes it an error.
    const char warn[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 1 2 3\n";
    Mesh_ w(parse(warn, sizeof warn - 1));
    CHECK_GOT(facetex_mesh_get_info(w.m, &info, msg, msg_size), FACETEX_OK, "");
    CHECK(info.warnings == 1);
    CHECK(info.triangles == 1);
    facetex_mesh* s = nullptr;
    CHECK_GOT(facetex_mesh_parse_obj(warn, sizeof warn - 1, "w.obj", FACETEX_OBJ_STRICT, &s, msg, msg_size),
              FACETEX_ERR_PARSE, "facetex_mesh_parse_obj: w.obj:4:1: error: face with 2 corners (at least 3 needed) (strict mode)");
    CHECK(s == nullptr);
}

TEST_CASE("capi: truncated OBJ buffers", "[capi]") {
    const std::string text(kQuadObj);
    // Every cut in both modes: a mesh or FACETEX_ERR_PARSE with the parser's located message, never a crash (the
    // bytes after the cut are not part of the buffer: it is a copy of exactly `cut` bytes, so ASan sees a read
    // past the end).
    int parse_errors = 0;
    for (unsigned flags : {0u, unsigned(FACETEX_OBJ_STRICT)})
        for (std::size_t cut = 0; cut <= text.size(); ++cut) {
            const std::unique_ptr<char[]> buf(new char[cut]);  // never NULL, exactly `cut` bytes
            if (cut) std::memcpy(buf.get(), text.data(), cut);
            facetex_mesh* m = nullptr;
            char msg[256];
            const facetex_status s = facetex_mesh_parse_obj(buf.get(), cut, "cut.obj", flags, &m, msg, sizeof msg);
            INFO("cut " << cut << " flags " << flags << ": " << msg);
            REQUIRE((s == FACETEX_OK || s == FACETEX_ERR_PARSE));
            CHECK((s == FACETEX_OK) == (m != nullptr));
            if (s == FACETEX_ERR_PARSE) {
                ++parse_errors;
                CHECK(std::string(msg).rfind("facetex_mesh_parse_obj: cut.obj:", 0) == 0);
            }
            facetex_mesh_destroy(m);
        }
    CHECK(parse_errors > 0);
    // Some cuts, exactly.
    auto cut_at = [&](const std::string& marker, std::size_t extra) {
        const std::size_t p = text.find(marker);
        REQUIRE(p != std::string::npos);
        return text.substr(0, p + extra);
    };
    facetex_mesh* m = nullptr;
    {
        const std::string c = cut_at("f 1/1/1 3/3/2", 0);  // the second face cut off: one triangle
        Mesh_ ok(parse(c.data(), c.size()));
        facetex_mesh_info info;
        CHECK_GOT(facetex_mesh_get_info(ok.m, &info, msg, msg_size), FACETEX_OK, "");
        CHECK(info.triangles == 1);
    }
    {
        const std::string c = cut_at("vt 0 0", 0);  // the texcoords and normals cut off: the faces never came
        Mesh_ ok(parse(c.data(), c.size()));
        facetex_mesh_info info;
        CHECK_GOT(facetex_mesh_get_info(ok.m, &info, msg, msg_size), FACETEX_OK, "");
        CHECK(info.triangles == 0);
    }
    const std::string c1 = cut_at("f 1/1/1 2/2/1 3/3/2", 8);  // "f 1/1/1 " : one corner
    CHECK_GOT(facetex_mesh_parse_obj(c1.data(), c1.size(), "cut.obj", FACETEX_OBJ_STRICT, &m, msg, msg_size),
              FACETEX_ERR_PARSE, "facetex_mesh_parse_obj: cut.obj:11:1: error: face with 1 corner (at least 3 needed) (strict mode)");
    const std::string c2 = cut_at("f 1/1/1 2/2/1 3/3/2", 17);  // "f 1/1/1 2/2/1 3/" : an empty normal index
    CHECK_GOT(facetex_mesh_parse_obj(c2.data(), c2.size(), "cut.obj", FACETEX_OBJ_STRICT, &m, msg, msg_size),
              FACETEX_ERR_PARSE, "facetex_mesh_parse_obj: cut.obj:11:15: error: 'f' mixes index forms (v, v/vt, v//vn, v/vt/vn) (strict mode)");
    const std::string c3 = cut_at("v 1 1 -0.5", 8);  // "v 1 1 -0" then nothing: a valid number
    const std::string c4 = cut_at("v 1 1 -0.5", 7);  // "v 1 1 -": a sign without digits
    CHECK_GOT(facetex_mesh_parse_obj(c4.data(), c4.size(), "cut.obj", 0, &m, msg, msg_size), FACETEX_ERR_PARSE,
              "facetex_mesh_parse_obj: cut.obj:3:7: error: malformed number '-': expected a decimal number");
    const std::string c5 = cut_at("v 1 1 -0.5", 5);  // "v 1 1" : a missing z
    CHECK_GOT(facetex_mesh_parse_obj(c5.data(), c5.size(), "cut.obj", 0, &m, msg, msg_size), FACETEX_ERR_PARSE,
              "facetex_mesh_parse_obj: cut.obj:3:6: error: expected 3 (x y z), 4 (x y z w), 6 (x y z r g b) or 7 (x y z w r g b) "
              "numbers after 'v', found 2");
    // Faces before the vertices they use (legal OBJ), the vertices cut off: an index out of range.
    const std::string fwd = "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    const std::string c6 = fwd.substr(0, fwd.find("v 0 1 0"));
    CHECK_GOT(facetex_mesh_parse_obj(c6.data(), c6.size(), "cut.obj", 0, &m, msg, msg_size), FACETEX_ERR_PARSE,
              "facetex_mesh_parse_obj: cut.obj:1:7: error: position index 3 is out of range: the file defines 2 positions");
    CHECK(m == nullptr);
    {
        Mesh_ ok(parse(c3.data(), c3.size()));  // "v 1 1 -0" is a whole vertex: 3 positions, the faces cut off
        facetex_mesh_info info;
        CHECK_GOT(facetex_mesh_get_info(ok.m, &info, msg, msg_size), FACETEX_OK, "");
        CHECK(info.positions == 3);
        CHECK(info.bbox_min[2] == 0.0f);
    }
}

TEST_CASE("capi: null pointers", "[capi]") {
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    facetex_mesh* out = nullptr;
    facetex_mesh_info info;
    float f[64];
    std::uint32_t u[64];
    std::uint8_t px[7 * 5 * 4] = {};
    const facetex_image img{px, 7, 5, 3, 0};
    const facetex_image img_null{nullptr, 7, 5, 3, 0};

    CHECK_GOT(facetex_mesh_parse_obj(nullptr, 3, nullptr, 0, &out, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_parse_obj: text is NULL");
    CHECK_GOT(facetex_mesh_parse_obj("v 0 0 0\n", 8, nullptr, 0, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_parse_obj: out is NULL");
    CHECK_GOT(facetex_mesh_get_info(nullptr, &info, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_get_info: mesh is NULL");
    CHECK_GOT(facetex_mesh_get_info(q.m, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_get_info: info is NULL");
    CHECK_GOT(facetex_mesh_copy_positions(nullptr, f, 64, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_positions: mesh is NULL");
    CHECK_GOT(facetex_mesh_copy_positions(q.m, nullptr, 12, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_positions: dst is NULL with capacity 12");
    CHECK_GOT(facetex_mesh_copy_texcoords(nullptr, f, 64, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_texcoords: mesh is NULL");
    CHECK_GOT(facetex_mesh_copy_texcoords(q.m, nullptr, 8, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_texcoords: dst is NULL with capacity 8");
    CHECK_GOT(facetex_mesh_copy_normals(nullptr, f, 64, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_normals: mesh is NULL");
    CHECK_GOT(facetex_mesh_copy_normals(q.m, nullptr, 6, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_normals: dst is NULL with capacity 6");
    CHECK_GOT(facetex_mesh_copy_indices(nullptr, 0, u, 64, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_indices: mesh is NULL");
    CHECK_GOT(facetex_mesh_copy_indices(q.m, 0, nullptr, 6, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_mesh_copy_indices: dst is NULL with capacity 6");
    CHECK_GOT(facetex_procedural_head_obj(8, 8, nullptr, 5, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_procedural_head_obj: dst is NULL with capacity 5");

    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_texture_create(nullptr, &tex, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_texture_create: image is NULL");
    CHECK_GOT(facetex_texture_create(&img_null, &tex, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_texture_create: image->data is NULL");
    CHECK_GOT(facetex_texture_create(&img, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_texture_create: out is NULL");
    CHECK_GOT(facetex_texture_procedural_head(16, 1, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_texture_procedural_head: out is NULL");

    const double e[3] = {0, 0, 3}, t[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    facetex_camera cam;
    CHECK_GOT(facetex_camera_look_at(nullptr, t, up, 60, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_camera_look_at: eye is NULL");
    CHECK_GOT(facetex_camera_look_at(e, nullptr, up, 60, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_camera_look_at: target is NULL");
    CHECK_GOT(facetex_camera_look_at(e, t, nullptr, 60, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_camera_look_at: up is NULL");
    CHECK_GOT(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 7, 5, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_camera_look_at: out is NULL");
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    CHECK_GOT(facetex_camera_orbit(nullptr, hi, 0, 0, 0, 30, 7, 5, &cam, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_camera_orbit: bmin is NULL");
    CHECK_GOT(facetex_camera_orbit(lo, nullptr, 0, 0, 0, 30, 7, 5, &cam, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_camera_orbit: bmax is NULL");
    CHECK_GOT(facetex_camera_orbit(lo, hi, 0, 0, 0, 30, 7, 5, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_camera_orbit: out is NULL");

    REQUIRE(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 7, 5, &cam, nullptr, 0) == FACETEX_OK);
    facetex_render_state st;
    facetex_render_state_default(&st);
    facetex_framebuffer fb{7, 5, px, sizeof px, f, 35, u, 35};
    facetex_framebuffer fb_no_rgba{7, 5, nullptr, sizeof px, nullptr, 0, nullptr, 0};
    CHECK_GOT(facetex_render(nullptr, nullptr, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: mesh is NULL");
    CHECK_GOT(facetex_render(q.m, nullptr, nullptr, &st, &fb, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: camera is NULL");
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, nullptr, &fb, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: state is NULL");
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, nullptr, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: fb is NULL");
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb_no_rgba, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_render: fb->rgba is NULL");
    facetex_framebuffer fb_depth = fb;
    fb_depth.depth = nullptr;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb_depth, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: fb->depth is NULL with capacity 35");
    facetex_framebuffer fb_ids = fb;
    fb_ids.ids = nullptr;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb_ids, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_render: fb->ids is NULL with capacity 35");
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_OK, "");

    std::uint8_t dst[7 * 5 * 4];
    CHECK_GOT(facetex_rgb_to_hsv(nullptr, 0, 0, dst, sizeof dst, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_rgb_to_hsv: src is NULL");
    CHECK_GOT(facetex_rgb_to_hsv(&img_null, 0, 0, dst, sizeof dst, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_rgb_to_hsv: src->data is NULL");
    CHECK_GOT(facetex_rgb_to_hsv(&img, 0, 0, nullptr, 105, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_rgb_to_hsv: dst is NULL with capacity 105");

    CHECK_GOT(facetex_segment_green_screen(nullptr, nullptr, dst, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_segment_green_screen: src is NULL");
    CHECK_GOT(
        facetex_segment_green_screen(&img_null, nullptr, dst, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
        FACETEX_ERR_NULL_ARGUMENT, "facetex_segment_green_screen: src->data is NULL");
    CHECK_GOT(facetex_segment_green_screen(&img, nullptr, nullptr, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_segment_green_screen: matte is NULL");
    CHECK_GOT(facetex_segment_green_screen(&img, nullptr, dst, 35, nullptr, 140, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_segment_green_screen: cutout is NULL with capacity 140");

    CHECK_GOT(facetex_pyr_down(nullptr, 0, 0, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_down: src is NULL");
    CHECK_GOT(facetex_pyr_down(&img_null, 0, 0, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_down: src->data is NULL");
    CHECK_GOT(facetex_pyr_down(&img, 0, 0, 0, nullptr, 36, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_down: dst is NULL with capacity 36");
    std::vector<std::uint8_t> big(14 * 10 * 3);
    CHECK_GOT(facetex_pyr_up(nullptr, 0, 0, 0, big.data(), big.size(), nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_up: src is NULL");
    CHECK_GOT(facetex_pyr_up(&img_null, 0, 0, 0, big.data(), big.size(), nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_up: src->data is NULL");
    CHECK_GOT(facetex_pyr_up(&img, 0, 0, 0, nullptr, 420, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_pyr_up: dst is NULL with capacity 420");

    const std::uint8_t mask[35] = {};
    facetex_blend_layer layer{img, mask, nullptr, 0, 0, 0};
    facetex_blend_layer layer_null = layer;
    layer_null.image.data = nullptr;
    facetex_blend_layer layer_nomask = layer;
    layer_nomask.mask8 = nullptr;
    CHECK_GOT(facetex_blend_multiband(nullptr, 1, 0, 0, 1, 0, dst, sizeof dst, nullptr, 0, nullptr, nullptr, nullptr,
                                      msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_blend_multiband: layers is NULL");
    CHECK_GOT(facetex_blend_multiband(&layer_null, 1, 0, 0, 1, 0, dst, sizeof dst, nullptr, 0, nullptr, nullptr,
                                      nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_blend_multiband: layers[0].image->data is NULL");
    CHECK_GOT(facetex_blend_multiband(&layer_nomask, 1, 0, 0, 1, 0, dst, sizeof dst, nullptr, 0, nullptr, nullptr,
                                      nullptr, msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT,
              "facetex_blend_multiband: layers[0]: exactly one of mask8 and mask16 must be set (both are NULL)");
    CHECK_GOT(facetex_blend_multiband(&layer, 1, 0, 0, 1, 0, nullptr, 105, nullptr, 0, nullptr, nullptr, nullptr, msg,
                                      msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_blend_multiband: dst is NULL with capacity 105");
    CHECK_GOT(facetex_blend_multiband(&layer, 1, 0, 0, 1, 0, dst, sizeof dst, nullptr, 35, nullptr, nullptr, nullptr,
                                      msg, msg_size),
              FACETEX_ERR_NULL_ARGUMENT, "facetex_blend_multiband: uncovered is NULL with capacity 35");

    char hex[65];
    CHECK_GOT(facetex_sha256_hex(px, 3, nullptr, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_sha256_hex: hex is NULL");
    CHECK_GOT(facetex_sha256_hex(nullptr, 3, hex, msg, msg_size), FACETEX_ERR_NULL_ARGUMENT,
              "facetex_sha256_hex: data is NULL with size 3");
    CHECK_GOT(facetex_sha256_hex(nullptr, 0, hex, msg, msg_size), FACETEX_OK, "");
    CHECK(std::string(hex) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    // The destroy functions and the default fillers accept NULL.
    facetex_mesh_destroy(nullptr);
    facetex_texture_destroy(nullptr);
    facetex_render_state_default(nullptr);
    facetex_segment_options_default(nullptr);
}

TEST_CASE("capi: buffers one element too small", "[capi]") {
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    std::vector<float> f(64, -7.0f);
    std::vector<std::uint32_t> u(64, 77u);
    std::size_t needed = 0;
    // Nothing is written on error: the sentinel values stay.
    CHECK_GOT(facetex_mesh_copy_positions(q.m, f.data(), 11, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_mesh_copy_positions: dst buffer too small: 12 floats needed, 11 given");
    CHECK(needed == 12);
    CHECK(f[0] == -7.0f);
    CHECK_GOT(facetex_mesh_copy_positions(q.m, nullptr, 0, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_mesh_copy_positions: dst buffer too small: 12 floats needed, 0 given");  // a size query
    CHECK_GOT(facetex_mesh_copy_texcoords(q.m, f.data(), 7, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_mesh_copy_texcoords: dst buffer too small: 8 floats needed, 7 given");
    CHECK(needed == 8);
    CHECK_GOT(facetex_mesh_copy_normals(q.m, f.data(), 5, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_mesh_copy_normals: dst buffer too small: 6 floats needed, 5 given");
    CHECK(needed == 6);
    CHECK_GOT(facetex_mesh_copy_indices(q.m, 1, u.data(), 5, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_mesh_copy_indices: dst buffer too small: 6 indices needed, 5 given");
    CHECK(needed == 6);
    CHECK(f[0] == -7.0f);
    CHECK(u[0] == 77u);

    // The procedural head's OBJ text: query, one byte short, exact.
    CHECK_GOT(facetex_procedural_head_obj(8, 8, nullptr, 0, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_procedural_head_obj: dst buffer too small: " + std::to_string(needed) + " bytes needed, 0 given");
    const std::size_t obj_bytes = needed;
    HeadParams hp;
    hp.columns = 8;
    hp.rows = 8;
    const std::string want = encode_obj(procedural_head_mesh(hp), "");
    CHECK(obj_bytes == want.size());
    std::string text(obj_bytes, '#');
    CHECK_GOT(facetex_procedural_head_obj(8, 8, &text[0], obj_bytes - 1, &needed, msg, msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_procedural_head_obj: dst buffer too small: " + std::to_string(obj_bytes) + " bytes needed, " +
                  std::to_string(obj_bytes - 1) + " given");
    CHECK(text[0] == '#');
    CHECK_GOT(facetex_procedural_head_obj(8, 8, &text[0], obj_bytes, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(text == want);

    // Render: rgba, then depth, then ids.
    const double e[3] = {0, 0, 3}, t[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    facetex_camera cam;
    REQUIRE(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 7, 5, &cam, nullptr, 0) == FACETEX_OK);
    facetex_render_state st;
    facetex_render_state_default(&st);
    std::vector<std::uint8_t> px(7 * 5 * 4, 9);
    facetex_framebuffer fb{7, 5, px.data(), 139, f.data(), 35, u.data(), 35};
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_render: fb->rgba buffer too small: 140 bytes needed, 139 given");
    CHECK(needed == 140);
    fb.rgba_capacity = 140;
    fb.depth_capacity = 34;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_render: fb->depth buffer too small: 35 floats needed, 34 given");
    CHECK(needed == 35);
    fb.depth_capacity = 35;
    fb.ids_capacity = 34;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_render: fb->ids buffer too small: 35 indices needed, 34 given");
    CHECK(needed == 35);
    CHECK(px[0] == 9);
    CHECK(f[0] == -7.0f);
    CHECK(u[0] == 77u);

    // The image stages on a 7x5 RGB image.
    const std::vector<std::uint8_t> src = green_screen(7, 5, 3);
    const facetex_image img = image_of(src, 7, 5, 3);
    std::vector<std::uint8_t> dst(7 * 5 * 4 + 16, 5);
    CHECK_GOT(facetex_rgb_to_hsv(&img, 0, 0, dst.data(), 104, &needed, msg, msg_size), FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_rgb_to_hsv: dst buffer too small: 105 bytes needed, 104 given");
    CHECK(needed == 105);
    CHECK_GOT(facetex_segment_green_screen(&img, nullptr, dst.data(), 34, nullptr, 0, nullptr, &needed, msg,
                                           msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL, "facetex_segment_green_screen: matte buffer too small: 35 bytes needed, 34 given");
    CHECK(needed == 35);
    std::vector<std::uint8_t> cut(140, 5);
    CHECK_GOT(facetex_segment_green_screen(&img, nullptr, dst.data(), 35, cut.data(), 139, nullptr, &needed, msg,
                                           msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_segment_green_screen: cutout buffer too small: 140 bytes needed, 139 given");
    CHECK(needed == 140);
    int ow = 0, oh = 0;
    CHECK_GOT(facetex_pyr_down(&img, 0, 0, 0, dst.data(), 35, &needed, &ow, &oh, msg, msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL, "facetex_pyr_down: dst buffer too small: 36 bytes needed, 35 given");
    CHECK(needed == 36);
    CHECK(ow == 4);
    CHECK(oh == 3);
    std::vector<std::uint8_t> up2(15 * 9 * 3);
    CHECK_GOT(facetex_pyr_up(&img, 15, 9, 0, up2.data(), up2.size() - 1, &needed, &ow, &oh, msg, msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL, "facetex_pyr_up: dst buffer too small: 405 bytes needed, 404 given");
    CHECK(needed == 405);
    CHECK(ow == 15);
    CHECK(oh == 9);
    const std::vector<std::uint8_t> mask(35, 255);
    const facetex_blend_layer layer{img, mask.data(), nullptr, 0, 2, 1};
    CHECK_GOT(facetex_blend_multiband(&layer, 1, 11, 6, 1, 0, dst.data(), 197, nullptr, 0, &needed, &ow, &oh, msg,
                                      msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL, "facetex_blend_multiband: dst buffer too small: 198 bytes needed, 197 given");
    CHECK(needed == 198);
    CHECK(ow == 11);
    std::vector<std::uint8_t> canvas(198), unc(66);
    CHECK_GOT(facetex_blend_multiband(&layer, 1, 11, 6, 1, 0, canvas.data(), 198, unc.data(), 65, &needed, &ow, &oh,
                                      msg, msg_size),
              FACETEX_ERR_BUFFER_TOO_SMALL,
              "facetex_blend_multiband: uncovered buffer too small: 66 bytes needed, 65 given");
    CHECK(needed == 66);
    CHECK(dst[0] == 5);
}

TEST_CASE("capi: sizes over the limits", "[capi]") {
    static std::uint8_t tiny[64];
    std::uint8_t dst[64];
    std::size_t needed = 0;
    const facetex_image wide{tiny, 16385, 1, 3, 0}, tall{tiny, 1, 16385, 4, 0};
    CHECK_GOT(facetex_rgb_to_hsv(&wide, 0, 0, dst, sizeof dst, &needed, msg, msg_size), FACETEX_ERR_LIMIT,
              "facetex_rgb_to_hsv: src 16385x1x3 is over the limits (16384 pixels per side, 1073741824 bytes)");
    CHECK_GOT(facetex_segment_green_screen(&tall, nullptr, dst, sizeof dst, nullptr, 0, nullptr, &needed, msg,
                                           msg_size),
              FACETEX_ERR_LIMIT,
              "facetex_segment_green_screen: src 1x16385x4 is over the limits (16384 pixels per side, 1073741824 "
              "bytes)");
    CHECK_GOT(facetex_pyr_down(&wide, 0, 0, 0, dst, sizeof dst, &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_LIMIT,
              "facetex_pyr_down: src 16385x1x3 is over the limits (16384 pixels per side, 1073741824 bytes)");
    // pyr_up of a legal source whose output would be over the limits.
    const facetex_image half{tiny, 8193, 1, 1, 0};
    CHECK_GOT(facetex_pyr_up(&half, 0, 0, 0, dst, sizeof dst, &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_LIMIT,
              "facetex_pyr_up: output 16386x2x1 is over the limits (16384 pixels per side, 1073741824 bytes)");
    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_texture_create(&wide, &tex, msg, msg_size), FACETEX_ERR_LIMIT,
              "facetex_texture_create: image 16385x1x3 is over the limits (16384 pixels per side, 1073741824 bytes)");
    CHECK(tex == nullptr);

    // Render targets and cameras over 16384 pixels per side.
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    const double e[3] = {0, 0, 3}, t[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    facetex_camera cam;
    CHECK_GOT(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 16385, 5, &cam, msg, msg_size), FACETEX_ERR_LIMIT,
              "facetex_camera_look_at: size 16385x5 is over the limit of 16384 pixels per side");
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    CHECK_GOT(facetex_camera_orbit(lo, hi, 0, 0, 0, 30, 5, 16385, &cam, msg, msg_size), FACETEX_ERR_LIMIT,
              "facetex_camera_orbit: size 5x16385 is over the limit of 16384 pixels per side");
    REQUIRE(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 7, 5, &cam, nullptr, 0) == FACETEX_OK);
    facetex_render_state st;
    facetex_render_state_default(&st);
    facetex_framebuffer fb{16385, 16385, dst, sizeof dst, nullptr, 0, nullptr, 0};
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_LIMIT,
              "facetex_render: fb size 16385x16385 is over the limit of 16384 pixels per side");
    fb.width = 0;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_render: fb size 0x16385: width and height must be >= 1");
    // The rasterizer's own check of the viewport.
    fb.width = 7;
    fb.height = 5;
    fb.rgba_capacity = 140;
    std::vector<std::uint8_t> px(140);
    fb.rgba = px.data();
    st.viewport[0] = 16000;
    st.viewport[2] = 1000;
    st.viewport[3] = 5;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_render: viewport: error: must satisfy 0 <= x, 0 <= y, 1 <= width, 1 <= height, x + width <= "
              "16384, y + height <= 16384");
    facetex_render_state_default(&st);
    st.wire_width = 0.0f;
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, &needed, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_render: wire_width: error: must be in (0, 1024] pixels");

    // Blending: layer count and levels.
    const std::vector<std::uint8_t> src = green_screen(7, 5, 3), mask(35, 255);
    std::vector<facetex_blend_layer> layers(65, facetex_blend_layer{image_of(src, 7, 5, 3), mask.data(), nullptr, 0, 0, 0});
    std::vector<std::uint8_t> canvas(105);
    CHECK_GOT(facetex_blend_multiband(layers.data(), 65, 0, 0, 1, 0, canvas.data(), canvas.size(), nullptr, 0,
                                      &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_LIMIT, "facetex_blend_multiband: count is 65, over the limit of 64 layers");
    CHECK_GOT(facetex_blend_multiband(layers.data(), 2, 0, 0, 17, 0, canvas.data(), canvas.size(), nullptr, 0,
                                      &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_LIMIT, "facetex_blend_multiband: levels is 17, over the limit of 16");
    CHECK_GOT(facetex_blend_multiband(layers.data(), 0, 0, 0, 1, 0, canvas.data(), canvas.size(), nullptr, 0,
                                      &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_blend_multiband: count is 0 (expected 1..64)");
    CHECK_GOT(facetex_blend_multiband(layers.data(), 1, 16385, 3, 1, 0, canvas.data(), canvas.size(), nullptr, 0,
                                      &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_LIMIT,
              "facetex_blend_multiband: canvas 16385x3x3 is over the limits (16384 pixels per side, 1073741824 bytes)");
    layers[1].x = 3;  // outside the 7x5 canvas: the library's own check
    CHECK_GOT(facetex_blend_multiband(layers.data(), 2, 0, 0, 1, 0, canvas.data(), canvas.size(), nullptr, 0,
                                      &needed, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_blend_multiband: blend layer 1: error: image 7x5 at (3,0) does not lie inside the 7x5 canvas");
}

TEST_CASE("capi: other invalid arguments", "[capi]") {
    std::uint8_t px[7 * 5 * 4] = {};
    std::uint8_t dst[7 * 5 * 4];
    facetex_image img{px, 7, 5, 2, 0};
    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_rgb_to_hsv(&img, 0, 0, dst, sizeof dst, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_rgb_to_hsv: src->channels is 2 (expected 3 or 4)");
    img.channels = 5;
    CHECK_GOT(facetex_texture_create(&img, &tex, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_texture_create: image->channels is 5 (expected 1..4)");
    img.channels = 3;
    img.stride = 20;
    CHECK_GOT(facetex_pyr_down(&img, 0, 0, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_pyr_down: src->stride 20 is less than width * channels = 21");
    img.stride = 0;
    img.width = 0;
    CHECK_GOT(facetex_pyr_down(&img, 0, 0, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_pyr_down: src size 0x5: width and height must be >= 1");
    img.width = 7;
    CHECK_GOT(facetex_pyr_down(&img, 2, 3, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_pyr_down: output size 2x3 for a 7x5 source (expected 0x0, or |2w - W| <= 2 and |2h - H| <= 2 "
              "with w, h >= 1)");
    CHECK_GOT(facetex_pyr_up(&img, 12, 10, 0, dst, sizeof dst, nullptr, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_pyr_up: output size 12x10 for a 7x5 source (expected 0 or 2W-1..2W+1 per side)");
    CHECK_GOT(facetex_rgb_to_hsv(&img, 0, -1, dst, sizeof dst, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_rgb_to_hsv: threads is -1 (expected >= 0)");
    CHECK_GOT(facetex_procedural_head_obj(10, 8, nullptr, 0, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_procedural_head_obj: grid 10x8 (expected 0x0, or columns 8..1024 a multiple of 4 and rows "
              "8..1024 even)");
    CHECK_GOT(facetex_texture_procedural_head(15, 1, &tex, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_texture_procedural_head: size is 15 (expected 0 or 16..4096)");
    facetex_mesh* m = nullptr;
    CHECK_GOT(facetex_mesh_parse_obj("", 0, nullptr, 2u, &m, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_mesh_parse_obj: flags 2 has unknown bits (expected 0 or FACETEX_OBJ_STRICT)");

    const double e[3] = {0, 0, 3}, up[3] = {0, 1, 0}, zero[3] = {0, 0, 0}, nan3[3] = {0, NAN, 0};
    const double along[3] = {0, 0, -1};
    facetex_camera cam;
    CHECK_GOT(facetex_camera_look_at(e, e, up, 60, 0.5, 10, 7, 5, &cam, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_camera_look_at: eye equals target");
    CHECK_GOT(facetex_camera_look_at(e, zero, along, 60, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_camera_look_at: up is zero or parallel to the view direction");
    CHECK_GOT(facetex_camera_look_at(e, nan3, up, 60, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_camera_look_at: eye, target and up must be finite");
    CHECK_GOT(facetex_camera_look_at(e, zero, up, 180, 0.5, 10, 7, 5, &cam, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT, "facetex_camera_look_at: fovy_deg is 180 (expected in (0, 180))");
    CHECK_GOT(facetex_camera_look_at(e, zero, up, 60, 2, 1, 7, 5, &cam, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_camera_look_at: near 2, far 1 (expected 0 < near < far, finite)");
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, -2, 1};
    CHECK_GOT(facetex_camera_orbit(lo, hi, 0, 0, 0, 30, 7, 5, &cam, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_camera_orbit: the box must be finite with bmin <= bmax (component 1)");
    CHECK_GOT(facetex_camera_orbit(lo, lo, 0, 90, 0, 30, 7, 5, &cam, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_camera_orbit: pitch_deg is 90 (expected in [-89.9, 89.9])");
    // A camera matrix that is not finite never reaches the rasterizer.
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    REQUIRE(facetex_camera_look_at(e, zero, up, 60, 0.5, 10, 7, 5, &cam, nullptr, 0) == FACETEX_OK);
    cam.proj[5] = INFINITY;
    facetex_render_state st;
    facetex_render_state_default(&st);
    std::vector<std::uint8_t> out(140);
    facetex_framebuffer fb{7, 5, out.data(), out.size(), nullptr, 0, nullptr, 0};
    CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_render: camera->proj[5] is not finite");
    // Segmentation: the library's checks and its failures.
    const std::vector<std::uint8_t> grey(7 * 5 * 3, 128);
    const facetex_image gimg{grey.data(), 7, 5, 3, 0};
    CHECK_GOT(facetex_segment_green_screen(&gimg, nullptr, dst, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_FAILED, "facetex_segment_green_screen: no green background detected: border pixels are not saturated green "
              "(median border colour R,G,B = 128,128,128, HSV = 0,0,128)");
    facetex_segment_options so;
    facetex_segment_options_default(&so);
    so.connectivity = 6;
    CHECK_GOT(facetex_segment_green_screen(&gimg, &so, dst, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
              FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_segment_green_screen: invalid segment options: connectivity must be 4 or 8");
}

TEST_CASE("capi: unknown enum values", "[capi]") {
    Mesh_ q(parse(kQuadObj, sizeof kQuadObj - 1));
    const double e[3] = {0, 0, 3}, t[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    facetex_camera cam;
    REQUIRE(facetex_camera_look_at(e, t, up, 60, 0.5, 10, 7, 5, &cam, nullptr, 0) == FACETEX_OK);
    std::vector<std::uint8_t> px(140);
    facetex_framebuffer fb{7, 5, px.data(), px.size(), nullptr, 0, nullptr, 0};
    struct Field {
        int facetex_render_state::*field;
        int bad;
        const char* message;
    };
    const Field fields[] = {
        {&facetex_render_state::cull, 3, "facetex_render: state->cull is 3 (expected 0..2)"},
        {&facetex_render_state::depth_func, -1, "facetex_render: state->depth_func is -1 (expected 0..2)"},
        {&facetex_render_state::depth_write, 2, "facetex_render: state->depth_write is 2 (expected 0..1)"},
        {&facetex_render_state::shade, 4, "facetex_render: state->shade is 4 (expected 0..3)"},
        {&facetex_render_state::filter, 2, "facetex_render: state->filter is 2 (expected 0..1)"},
        {&facetex_render_state::wrap, 3, "facetex_render: state->wrap is 3 (expected 0..2)"},
        {&facetex_render_state::wireframe, 7, "facetex_render: state->wireframe is 7 (expected 0..1)"},
        {&facetex_render_state::clear, -2, "facetex_render: state->clear is -2 (expected 0..1)"},
        {&facetex_render_state::threads, -1, "facetex_render: state->threads is -1 (expected >= 0)"},
    };
    for (const Field& f : fields) {
        facetex_render_state st;
        facetex_render_state_default(&st);
        st.*f.field = f.bad;
        CHECK_GOT(facetex_render(q.m, nullptr, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
                  f.message);
    }
    std::uint32_t ix[6];
    CHECK_GOT(facetex_mesh_copy_indices(q.m, 3, ix, 6, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_mesh_copy_indices: kind is 3 (expected 0..2)");
    const std::vector<std::uint8_t> src = green_screen(7, 5, 3);
    const facetex_image img = image_of(src, 7, 5, 3);
    std::uint8_t dst[140];
    CHECK_GOT(facetex_rgb_to_hsv(&img, 2, 0, dst, sizeof dst, nullptr, msg, msg_size), FACETEX_ERR_INVALID_ARGUMENT,
              "facetex_rgb_to_hsv: hue_range is 2 (expected 0..1)");
    struct SegField {
        int facetex_segment_options::*field;
        int bad;
        const char* message;
    };
    const SegField seg[] = {
        {&facetex_segment_options::has_key, 2, "facetex_segment_green_screen: options->has_key is 2 (expected 0..1)"},
        {&facetex_segment_options::measure, 3, "facetex_segment_green_screen: options->measure is 3 (expected 0..2)"},
        {&facetex_segment_options::method, -1, "facetex_segment_green_screen: options->method is -1 (expected 0..2)"},
        {&facetex_segment_options::keep_largest, 2,
         "facetex_segment_green_screen: options->keep_largest is 2 (expected 0..1)"},
        {&facetex_segment_options::fill_holes, 2,
         "facetex_segment_green_screen: options->fill_holes is 2 (expected 0..1)"},
        {&facetex_segment_options::despill, 9, "facetex_segment_green_screen: options->despill is 9 (expected 0..1)"},
        {&facetex_segment_options::threads, -3,
         "facetex_segment_green_screen: options->threads is -3 (expected >= 0)"},
    };
    for (const SegField& f : seg) {
        facetex_segment_options so;
        facetex_segment_options_default(&so);
        so.*f.field = f.bad;
        CHECK_GOT(facetex_segment_green_screen(&img, &so, dst, 35, nullptr, 0, nullptr, nullptr, msg, msg_size),
                  FACETEX_ERR_INVALID_ARGUMENT, f.message);
    }
}

TEST_CASE("capi: the golden sphere render gives the manifest's bytes", "[capi][golden]") {
    // raster/sphere_checker (tests/test_raster_scenes.cpp) through the C API: the mesh as OBJ text parsed from
    // memory, the checkerboard as a caller image, the orbit camera, default state.
    const Mesh sphere = make_uv_sphere(64, 48, 1.0f);
    const std::string obj = encode_obj(sphere, "");
    Mesh_ m(parse(obj.data(), obj.size()));
    const Image checker = make_checkerboard(64, 32, 4, Rgba8{240, 200, 40, 255}, Rgba8{30, 60, 170, 255});
    const facetex_image timg{checker.data.data(), checker.width, checker.height, checker.channels, 0};
    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_texture_create(&timg, &tex, msg, msg_size), FACETEX_OK, "");
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    facetex_camera cam;
    CHECK_GOT(facetex_camera_orbit(lo, hi, 30.0, 20.0, 3.2, 40.0, 203, 157, &cam, msg, msg_size), FACETEX_OK, "");
    facetex_render_state st;
    facetex_render_state_default(&st);
    const int W = 203, H = 157;
    std::vector<std::uint8_t> rgba(std::size_t(W) * H * 4);
    std::vector<float> depth(std::size_t(W) * H);
    std::vector<std::uint32_t> ids(std::size_t(W) * H);
    for (int threads : {1, 3}) {
        st.threads = threads;
        facetex_framebuffer fb{W, H, rgba.data(), rgba.size(), depth.data(), depth.size(), ids.data(), ids.size()};
        CHECK_GOT(facetex_render(m.m, tex, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_OK, "");
        const std::string cmd =
            "make_uv_sphere(64,48,1), 64x32 checkerboard cell 4, orbit yaw 30 pitch 20 dist 3.2 fov 40, 203x157, "
            "unlit bilinear repeat";
        Image img(W, H, 4);
        img.data = rgba;
        CHECK(test::check_reference("raster/sphere_checker", img, cmd) == "");
        CHECK(test::check_reference_bytes("raster/sphere_checker#depth", W, H, 1, depth.data(), depth.size() * 4,
                                          cmd + " (depth plane: binary32 little-endian, row 0 = top)") == "");
        CHECK(test::check_reference_bytes("raster/sphere_checker#ids", W, H, 1, ids.data(), ids.size() * 4,
                                          cmd + " (triangle ids: uint32 little-endian, row 0 = top)") == "");
    }
    // clear = 0 draws over the caller's planes, as render() does over a Framebuffer.
    {
        const Camera c = orbit_camera({-1, -1, -1}, {1, 1, 1}, 30.0, 20.0, 3.2, 40.0, W, H);
        RenderParams p;
        p.view = c.view;
        p.proj = c.proj;
        const Texture t = make_texture(checker.view());
        p.texture = &t;
        Framebuffer ref(W, H, Rgba8{10, 20, 30, 40});
        const Mesh quad = make_quad({-3, -3, -0.5f}, {6, 0, 0}, {0, 6, 0});
        REQUIRE(render(quad, p, ref).ok());
        const std::vector<std::uint8_t> before = ref.color.data;
        const std::vector<float> before_depth = ref.depth;
        REQUIRE(render(sphere, p, ref).ok());
        std::vector<std::uint8_t> c2 = before;
        std::vector<float> d2 = before_depth;
        st.clear = 0;
        st.threads = 2;
        facetex_framebuffer fb{W, H, c2.data(), c2.size(), d2.data(), d2.size(), nullptr, 0};
        CHECK_GOT(facetex_render(m.m, tex, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_OK, "");
        CHECK(c2 == ref.color.data);
        CHECK(std::memcmp(d2.data(), ref.depth.data(), d2.size() * 4) == 0);
    }
    facetex_texture_destroy(tex);
}

TEST_CASE("capi: lambert and the procedural head give the C++ render's bytes", "[capi]") {
    HeadParams hp;
    hp.columns = 32;
    hp.rows = 16;
    hp.texture_size = 64;
    hp.seed = 3;
    std::size_t needed = 0;
    REQUIRE(facetex_procedural_head_obj(32, 16, nullptr, 0, &needed, nullptr, 0) == FACETEX_ERR_BUFFER_TOO_SMALL);
    std::string text(needed, '\0');
    REQUIRE(facetex_procedural_head_obj(32, 16, &text[0], needed, nullptr, nullptr, 0) == FACETEX_OK);
    Mesh_ m(parse(text.data(), text.size()));
    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_texture_procedural_head(64, 3, &tex, msg, msg_size), FACETEX_OK, "");
    const Mesh head = procedural_head_mesh(hp);
    const Texture t = make_texture(procedural_head_texture(hp).view());
    const double eye[3] = {1.0, 2.0, 9.0}, target[3] = {0.0, 1.2, 0.0}, up[3] = {0.0, 1.0, 0.0};
    facetex_camera cam;
    CHECK_GOT(facetex_camera_look_at(eye, target, up, 35.0, 1.0, 30.0, 61, 47, &cam, msg, msg_size), FACETEX_OK, "");
    const Camera c = make_camera({1.0, 2.0, 9.0}, {0.0, 1.2, 0.0}, {0.0, 1.0, 0.0}, 35.0, 1.0, 30.0, 61, 47);
    facetex_render_state st;
    facetex_render_state_default(&st);
    st.shade = FACETEX_SHADE_LAMBERT;
    st.cull = FACETEX_CULL_BACK;
    st.filter = FACETEX_FILTER_NEAREST;
    st.wrap = FACETEX_WRAP_CLAMP;
    st.wireframe = 1;
    st.wire_width = 1.5f;
    st.light_dir[0] = -0.3f;
    st.clear_color[0] = 7;
    st.clear_color[3] = 255;
    st.viewport[0] = 3;
    st.viewport[1] = 2;
    st.viewport[2] = 50;
    st.viewport[3] = 40;
    RenderParams p;
    p.view = c.view;
    p.proj = c.proj;
    p.shade = Shade::lambert;
    p.cull = Cull::back;
    p.sampler = Sampler{Filter::nearest, Wrap::clamp};
    p.wireframe = true;
    p.wire_width = 1.5f;
    p.light_dir = glm::vec3(-0.3f, 0.0f, 1.0f);
    p.viewport = Viewport{3, 2, 50, 40};
    p.texture = &t;
    Framebuffer ref(61, 47, Rgba8{7, 0, 0, 255});
    REQUIRE(render(head, p, ref).ok());
    std::vector<std::uint8_t> rgba(61 * 47 * 4);
    std::vector<std::uint32_t> ids(61 * 47);
    facetex_framebuffer fb{61, 47, rgba.data(), rgba.size(), nullptr, 0, ids.data(), ids.size()};
    CHECK_GOT(facetex_render(m.m, tex, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_OK, "");
    CHECK(rgba == ref.color.data);
    CHECK(ids == ref.triangle_id);
    std::size_t drawn = 0;
    for (std::uint32_t id : ids) drawn += id != FACETEX_NO_INDEX;
    CHECK(drawn > 300);
    facetex_texture_destroy(tex);
}

TEST_CASE("capi: the image stages give the C++ bytes", "[capi]") {
    const int W = 61, H = 47;
    for (int ch : {3, 4}) {
        INFO("channels " << ch);
        // A view with padding at the end of each row: stride W*ch + 5.
        const std::vector<std::uint8_t> packed = green_screen(W, H, ch);
        const std::size_t stride = std::size_t(W) * std::size_t(ch) + 5;
        std::vector<std::uint8_t> padded(stride * std::size_t(H), 0xEE);
        for (int y = 0; y < H; ++y)
            std::memcpy(&padded[std::size_t(y) * stride], &packed[std::size_t(y) * std::size_t(W) * std::size_t(ch)],
                        std::size_t(W) * std::size_t(ch));
        const facetex_image img{padded.data(), W, H, ch, stride};
        Image cpp(W, H, ch);
        cpp.data = packed;

        std::vector<std::uint8_t> hsv(std::size_t(W) * H * 3);
        for (int range : {0, 1}) {
            CHECK_GOT(facetex_rgb_to_hsv(&img, range, 2, hsv.data(), hsv.size(), nullptr, msg, msg_size), FACETEX_OK,
                      "");
            CHECK(hsv == rgb_to_hsv(cpp.view(), range ? HueRange::full256 : HueRange::deg180, 1).data);
        }

        std::vector<std::uint8_t> matte(std::size_t(W) * H), cut(std::size_t(W) * H * 4);
        facetex_segment_report rep;
        CHECK_GOT(facetex_segment_green_screen(&img, nullptr, matte.data(), matte.size(), cut.data(), cut.size(), &rep,
                                               nullptr, msg, msg_size),
                  FACETEX_OK, "");
        auto ref = segment_green_screen(cpp.view());
        REQUIRE(ref.ok());
        CHECK(matte == ref->matte.data);
        CHECK(cut == ref->cutout.data);
        CHECK(rep.threshold == ref->report.threshold);
        CHECK(rep.foreground_pixels == ref->report.foreground_pixels);
        CHECK(rep.key_estimated == 1);
        CHECK(rep.foreground_pixels > 500);
        // A given key, hue measure, despill, no cut-out.
        facetex_segment_options so;
        facetex_segment_options_default(&so);
        so.has_key = 1;
        so.key[0] = 33;
        so.key[1] = 183;
        so.key[2] = 43;
        so.measure = FACETEX_KEY_HUE;
        so.despill = 1;
        so.threads = 3;
        CHECK_GOT(facetex_segment_green_screen(&img, &so, matte.data(), matte.size(), nullptr, 0, nullptr, nullptr, msg,
                                               msg_size),
                  FACETEX_OK, "");
        SegmentOptions o;
        o.key = std::array<std::uint8_t, 3>{33, 183, 43};
        o.measure = KeyMeasure::hue;
        o.despill = true;
        auto ref2 = segment_green_screen(cpp.view(), o);
        REQUIRE(ref2.ok());
        CHECK(matte == ref2->matte.data);

        int ow = 0, oh = 0;
        std::vector<std::uint8_t> down(std::size_t(31) * 24 * std::size_t(ch));
        CHECK_GOT(facetex_pyr_down(&img, 0, 0, 2, down.data(), down.size(), nullptr, &ow, &oh, msg, msg_size),
                  FACETEX_OK, "");
        CHECK(ow == 31);
        CHECK(oh == 24);
        CHECK(down == pyr_down(cpp.view(), 1).data);
        std::vector<std::uint8_t> down2(std::size_t(30) * 23 * std::size_t(ch));
        CHECK_GOT(facetex_pyr_down(&img, 30, 23, 0, down2.data(), down2.size(), nullptr, &ow, &oh, msg, msg_size),
                  FACETEX_OK, "");
        CHECK(down2 == pyr_down(cpp.view(), 30, 23, 1).data);
        std::vector<std::uint8_t> up(std::size_t(121) * 95 * std::size_t(ch));
        CHECK_GOT(facetex_pyr_up(&img, 121, 95, 0, up.data(), up.size(), nullptr, &ow, &oh, msg, msg_size), FACETEX_OK,
                  "");
        CHECK(up == pyr_up(cpp.view(), 121, 95, 1).data);

        // Two overlapping layers on a wider canvas, 8- and 16-bit masks, 3 levels.
        std::vector<std::uint8_t> m8(std::size_t(W) * H);
        std::vector<std::uint16_t> m16(std::size_t(W) * H);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                m8[std::size_t(y) * W + x] = std::uint8_t(255 - (x * 4) % 256);
                m16[std::size_t(y) * W + x] = std::uint16_t(1000 + x * 900 + y * 17);
            }
        const Image other = pyr_up(pyr_down(cpp.view(), 1).view(), W, H, 1);
        const facetex_image oimg{other.data.data(), W, H, ch, 0};
        const facetex_blend_layer layers[2] = {{img, m8.data(), nullptr, 0, 0, 2}, {oimg, nullptr, m16.data(), 0, 13, 0}};
        const int CW = 80, CH = 50;
        std::vector<std::uint8_t> canvas(std::size_t(CW) * CH * std::size_t(ch)), unc(std::size_t(CW) * CH);
        CHECK_GOT(facetex_blend_multiband(layers, 2, CW, CH, 3, 2, canvas.data(), canvas.size(), unc.data(), unc.size(),
                                          nullptr, &ow, &oh, msg, msg_size),
                  FACETEX_OK, "");
        CHECK(ow == CW);
        std::vector<BlendLayer> bl(2);
        bl[0].image = cpp.view();
        bl[0].mask8 = ImageViewT<const std::uint8_t>{m8.data(), W, H, 1, W};
        bl[0].y = 2;
        bl[1].image = other.view();
        bl[1].mask16 = ImageViewT<const std::uint16_t>{m16.data(), W, H, 1, W};
        bl[1].x = 13;
        BlendOptions bo;
        bo.canvas_width = CW;
        bo.canvas_height = CH;
        bo.levels = 3;
        bo.threads = 1;
        auto br = blend_multiband(bl, bo);
        REQUIRE(br.ok());
        CHECK(canvas == br->image.data);
        CHECK(unc == br->uncovered.data);
    }
}

TEST_CASE("capi: a C99 caller", "[capi]") {
    char hex[65] = {};
    REQUIRE(facetex_capi_c_smoke(hex, sizeof hex) == FACETEX_OK);
    // The same draw in C++.
    auto m = parse_obj("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n");
    REQUIRE(m.ok());
    const Camera c = make_camera({0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 60.0, 0.5, 10.0, 7, 5);
    RenderParams p;
    p.view = c.view;
    p.proj = c.proj;
    p.shade = Shade::flat;
    Framebuffer fb(7, 5);
    REQUIRE(render(m->mesh, p, fb).ok());
    CHECK(std::string(hex) == sha256_hex(fb.color.data.data(), fb.color.data.size()));
    std::size_t lit = 0;
    for (std::size_t i = 0; i < fb.color.data.size(); i += 4) lit += fb.color.data[i] == 200;
    CHECK(lit > 4);
}

TEST_CASE("capi: the C example's head render is a golden case", "[capi][golden]") {
    // tools/example-c/main.c step by step (the procedural head on a 64x32 grid written as OBJ text and parsed
    // back, its 256^2 texture with seed 1, orbit yaw 20 pitch 10 framing the box, fov 30, back-face culling,
    // background 0,0,0,255, 128x128): .ci/run compares the example's printed hash with this row.
    std::size_t needed = 0;
    REQUIRE(facetex_procedural_head_obj(64, 32, nullptr, 0, &needed, nullptr, 0) == FACETEX_ERR_BUFFER_TOO_SMALL);
    std::string text(needed, '\0');
    REQUIRE(facetex_procedural_head_obj(64, 32, &text[0], needed, nullptr, nullptr, 0) == FACETEX_OK);
    Mesh_ m(parse(text.data(), text.size()));
    facetex_mesh_info info;
    CHECK_GOT(facetex_mesh_get_info(m.m, &info, msg, msg_size), FACETEX_OK, "");
    CHECK(info.triangles == 3968);
    facetex_texture* tex = nullptr;
    CHECK_GOT(facetex_texture_procedural_head(256, 1, &tex, msg, msg_size), FACETEX_OK, "");
    facetex_camera cam;
    CHECK_GOT(facetex_camera_orbit(info.bbox_min, info.bbox_max, 20.0, 10.0, 0.0, 30.0, 128, 128, &cam, msg, msg_size),
              FACETEX_OK, "");
    facetex_render_state st;
    facetex_render_state_default(&st);
    st.cull = FACETEX_CULL_BACK;
    st.clear_color[3] = 255;
    std::vector<std::uint8_t> rgba(128 * 128 * 4);
    std::vector<float> depth(128 * 128);
    facetex_framebuffer fb{128, 128, rgba.data(), rgba.size(), depth.data(), depth.size(), nullptr, 0};
    CHECK_GOT(facetex_render(m.m, tex, &cam, &st, &fb, nullptr, msg, msg_size), FACETEX_OK, "");
    facetex_texture_destroy(tex);
    Image img(128, 128, 4);
    img.data = rgba;
    const std::string cmd =
        "tools/example-c: procedural head 64x32 grid via OBJ text, texture 256 seed 1, orbit yaw 20 pitch 10 fov 30, "
        "cull back, background 0,0,0,255, 128x128";
    CHECK(test::check_reference("capi/example_c_head_128", img, cmd) == "");
    CHECK(test::check_reference_bytes("capi/example_c_head_128#depth", 128, 128, 1, depth.data(), depth.size() * 4,
                                      cmd + " (depth plane: binary32 little-endian, row 0 = top)") == "");
    // The same draw in C++ from the generated mesh itself (no OBJ round trip).
    HeadParams hp;
    hp.columns = 64;
    hp.rows = 32;
    hp.texture_size = 256;
    const Mesh head = procedural_head_mesh(hp);
    const Texture t = make_texture(procedural_head_texture(hp).view());
    glm::vec3 lo = head.positions[0], hi = head.positions[0];
    for (const glm::vec3& p : head.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const Camera c = orbit_camera(lo, hi, 20.0, 10.0, 0.0, 30.0, 128, 128);
    RenderParams p;
    p.view = c.view;
    p.proj = c.proj;
    p.cull = Cull::back;
    p.texture = &t;
    Framebuffer ref(128, 128, Rgba8{0, 0, 0, 255});
    REQUIRE(render(head, p, ref).ok());
    CHECK(rgba == ref.color.data);
    std::size_t covered = 0;
    for (float d : depth) covered += d < 1.0f;
    CHECK(covered == 3326);  // tools/example-c prints it
}
