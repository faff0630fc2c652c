// The fast path against the independent reference path (SPEC.md §5.5, "Implementation paths") on scenes aimed
// at one rule each, where random scenes and goldens rarely land: exact snapping ties, equal depths under LESS
// and LEQUAL in every kernel, triangles just past the int32 edge-lane bound, a pixel exactly at the wireframe
// threshold. Each was added because tools/mutation-check found a mistake in the fast path that no other test
// noticed; each also checks the rule itself, so it does not rest on the reference alone.
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace facetex;

namespace {

using facetex::test::window_mesh;

// Window pixel (x, y) → index in the framebuffer planes (row 0 = top).
using test::at;

using test::same_fb;

// Draws m with the reference path, then with the fast path at every SIMD level and 1 and 3 threads; counts
// the fast draws that differ from the reference in any plane. Returns the reference framebuffer.
Framebuffer fast_vs_reference(const Mesh& m, RenderParams p, int W, int H, int* differing) {
    Framebuffer ref(W, H, Rgba8{5, 6, 7, 8});
    REQUIRE(render_reference(m, p, ref).ok());
    *differing = 0;
    for (const char* level : {"scalar", "sse2", "avx2"}) {
        ::setenv("FACETEX_SIMD", level, 1);
        for (int threads : {1, 3}) {
            p.threads = threads;
            Framebuffer fb(W, H, Rgba8{5, 6, 7, 8});
            REQUIRE(render(m, p, fb).ok());
            UNSCOPED_INFO("level " << level << " threads " << threads << (same_fb(fb, ref) ? " same" : " DIFFERS"));
            *differing += !same_fb(fb, ref);
        }
    }
    ::unsetenv("FACETEX_SIMD");
    return ref;
}

}  // namespace

TEST_CASE("reference: snapping ties round to even in x and y on both paths", "[raster][reference][subpixel]") {
    // A fan of slanted triangles whose vertices all lie on exact ties (odd multiples of 1/512 px) in x and
    // in y, drawn with vertex colours: a path that rounds a tie the other way moves an edge by 1/256 px, which
    // changes the depth and colour bits of every pixel of the triangle (and coverage of some).
    const int W = 64, H = 64;
    std::vector<glm::vec2> pts = {{32.0f + 1.0f / 512, 32.0f + 3.0f / 512}};
    for (int k = 0; k < 12; ++k) {
        const float dx = float((k * 37) % 23) - 11.0f, dy = float((k * 53) % 19) - 9.0f;
        pts.emplace_back(32.0f + 2.5f * dx + float(2 * k + 1) / 512, 32.0f + 3.0f * dy + float(4 * k + 3) / 512);
    }
    std::vector<std::array<Index, 3>> tris;
    for (Index k = 0; k < 12; ++k) tris.push_back({0, Index(1 + k), Index(1 + (k + 1) % 12)});
    Mesh m = window_mesh(pts, tris, W, H, 0.25f);
    for (std::size_t i = 0; i < m.positions.size(); ++i)
        m.colors.emplace_back(float(i % 3) * 0.45f, float(i % 5) * 0.2f, float(i % 2) * 0.7f + 0.1f);
    for (glm::vec3& p : m.positions) p.z = p.x * 0.3f - p.y * 0.2f;  // a tilted plane: depth varies per pixel
    RenderParams p;
    p.shade = Shade::color;
    int differing = -1;
    const Framebuffer ref = fast_vs_reference(m, p, W, H, &differing);
    CHECK(differing == 0);
    // The rule itself. The left edge T→B (inclusive: it runs downward) with T = (14.5, 21.5 + 0.5/256) and
    // B = (16.5, 19.5 + 0.5/256): 256·y are the ties 5504.5 and 4992.5, which round to the even 5504 and 4992,
    // so the edge passes exactly through the centre (3968, 5248) of pixel (15, 20), which is covered. Rounded
    // half up (5505, 4993), the edge would move 1/256 px to the right of that centre and leave it out.
    const glm::vec2 T(14.5f, 21.5f + 0.5f / 256.0f), B(16.5f, 19.5f + 0.5f / 256.0f), R(34.5f, 20.5f);
    Mesh tie = window_mesh({T, B, R}, {{0, 1, 2}}, W, H);
    RenderParams flat;
    flat.shade = Shade::flat;
    int diff = -1;
    const Framebuffer fb = fast_vs_reference(tie, flat, W, H, &diff);
    CHECK(diff == 0);
    CHECK(fb.triangle_id[at(W, H, 15, 20)] == 0);
    CHECK(fb.triangle_id[at(W, H, 14, 20)] == kNoIndex);
}

TEST_CASE("reference: equal depths keep the first triangle under LESS and the last under LEQUAL in every kernel",
          "[raster][reference][depth]") {
    // The sphere drawn twice in one mesh (the second copy's triangles repeat the first's corners, so every
    // fragment has bitwise the same depth): LESS keeps the first copy's ids and colours, LEQUAL the second's.
    // Textured unlit runs the SIMD kernels (and the scalar one under FACETEX_SIMD=scalar), flat and lambert the
    // general fragment path.
    Mesh m = make_uv_sphere(40, 24, 1.0f);
    const std::size_t n = m.triangles.size();
    for (std::size_t i = 0; i < n; ++i) {
        Triangle t = m.triangles[i];
        for (int k = 0; k < 3; ++k)
            if (t.t[k] != kNoIndex) t.t[k] = Index(m.texcoords.size() - 1 - t.t[k]);  // other texels
        m.triangles.push_back(t);
    }
    const Texture tex = make_texture(make_gradient_texture(61, 43).view());
    const int W = 173, H = 131;
    int cases = 0;
    for (Shade shade : {Shade::unlit, Shade::flat, Shade::lambert}) {
        for (DepthFunc func : {DepthFunc::less, DepthFunc::lequal}) {
            for (Filter filter : {Filter::bilinear, Filter::nearest}) {
                RenderParams p;
                p.proj = glm::mat4(1.0f);
                p.proj[0][0] = float(H) / float(W);
                p.view = glm::mat4(1.0f);
                p.view[3][2] = 0.5f;  // z in [−0.5, 1.5] before the far clip: the sphere's back is cut
                p.texture = &tex;
                p.shade = shade;
                p.depth_func = func;
                p.sampler.filter = filter;
                int differing = -1;
                const Framebuffer ref = fast_vs_reference(m, p, W, H, &differing);
                INFO("shade " << int(shade) << " depth func " << int(func) << " filter " << int(filter));
                CHECK(differing == 0);
                int covered = 0, first = 0;
                for (std::uint32_t id : ref.triangle_id) {
                    if (id == kNoIndex) continue;
                    ++covered;
                    first += id < n;
                }
                CHECK(covered > 5000);
                CHECK(first == (func == DepthFunc::less ? covered : 0));
                ++cases;
            }
        }
    }
    CHECK(cases == 12);
}

TEST_CASE("reference: triangles past the int32 edge-lane bound give the reference bytes", "[raster][reference][simd]") {
    // SIMD kernels hold edge values in int32 lanes only for snapped extents ≤ 2^14 sub-pixel units (64 px)
    // on both axes, where |e| < 2^30; beyond that (here right triangles of 60 to 255 px, doubled areas up to
    // 2^32) they must switch to binary64 lanes. A kernel that kept int32 lanes would wrap edge values
    // near the right-angle corner and the edges. Both filters, textured unlit (the SIMD kernels' mode).
    const int W = 256, H = 256;
    const Texture tex = make_texture(make_checkerboard(29, 23, 3, Rgba8{240, 30, 20, 255}, Rgba8{20, 40, 230, 255}).view());
    std::vector<glm::vec2> pts;
    std::vector<std::array<Index, 3>> tris;
    const float legs[] = {60.25f, 64.0f, 64.5f, 97.75f, 128.0f, 180.5f, 255.5f};
    for (float leg : legs) {
        const Index b = Index(pts.size());
        pts.emplace_back(0.25f, 0.25f);
        pts.emplace_back(0.25f + leg, 0.25f);
        pts.emplace_back(0.25f, 0.25f + leg);
        pts.emplace_back(0.25f + leg, 0.25f + leg);
        tris.push_back({b, Index(b + 1), Index(b + 2)});      // counter-clockwise
        tris.push_back({Index(b + 3), Index(b + 2), Index(b + 1)});
    }
    Mesh m = window_mesh(pts, tris, W, H);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const float u = float(i % 4 == 1 || i % 4 == 3) * 2.3f, v = float(i % 4 >= 2) * 1.7f;
        m.texcoords.emplace_back(u, v, 0.0f);
    }
    for (Triangle& t : m.triangles)
        for (int k = 0; k < 3; ++k) t.t[k] = t.p[k];
    // Each triangle on its own: later ones would hide the smaller ones' pixels.
    int draws = 0;
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
        Mesh one = m;
        one.triangles = {m.triangles[i]};
        for (Filter f : {Filter::bilinear, Filter::nearest}) {
            RenderParams p;
            p.texture = &tex;
            p.sampler.filter = f;
            int differing = -1;
            const Framebuffer ref = fast_vs_reference(one, p, W, H, &differing);
            INFO("triangle " << i << " filter " << int(f));
            CHECK(differing == 0);
            int covered = 0;
            for (std::uint32_t id : ref.triangle_id) covered += id == 0;
            const double leg = double(legs[i / 2]);
            CHECK(covered > int(0.45 * leg * leg));  // about leg²/2 pixels
            ++draws;
        }
    }
    CHECK(draws == 28);
}

TEST_CASE("reference: the wireframe threshold is rounded up", "[raster][reference][wire]") {
    // An edge a→b with (dx, dy) = (10000, 10) sub-pixel units and the pixel centre P = a + (5000, 133): its edge
    // value is e = dx·133 − dy·5000 = 1280000 and the threshold for the default 1-px wire is
    // ceil(128·|d|) = ceil(1280000.64) = 1280001, so P (0.49999998 px from the edge) is on the wire; a threshold
    // rounded down (1280000) would leave it out. The other two edges are several pixels away from P.
    const int W = 64, H = 64;
    const float Px = 30.5f, Py = 20.5f;
    const glm::vec2 a(Px - 5000.0f / 256, Py - 133.0f / 256), b = a + glm::vec2(10000.0f / 256, 10.0f / 256);
    const glm::vec2 c = a + glm::vec2(5000.0f / 256, 20.0f);
    Mesh m = window_mesh({a, b, c}, {{0, 1, 2}}, W, H);
    RenderParams p;
    p.shade = Shade::flat;
    p.wireframe = true;
    p.wire_color = Rgba8{1, 2, 3, 255};
    int differing = -1;
    const Framebuffer ref = fast_vs_reference(m, p, W, H, &differing);
    CHECK(differing == 0);
    const std::uint8_t* px = &ref.color.data[at(W, H, 30, 20) * 4];
    CHECK(ref.triangle_id[at(W, H, 30, 20)] == 0);
    CHECK(int(px[0]) == 1);
    CHECK(int(px[1]) == 2);
    CHECK(int(px[2]) == 3);
    const std::uint8_t* inside = &ref.color.data[at(W, H, 30, 24) * 4];  // 4 px above: flat colour
    CHECK(int(inside[0]) == 200);
    Framebuffer fast(W, H);
    p.threads = 1;
    REQUIRE(render(m, p, fast).ok());
    CHECK(int(fast.color.data[at(W, H, 30, 20) * 4]) == 1);
}

TEST_CASE("reference: the SIMD kernels stay inside the viewport under every depth function", "[raster][reference][simd]") {
    // Textured unlit (the SIMD kernels) with viewports smaller than the target, of odd sizes at odd offsets,
    // and the sphere overflowing them: a kernel whose lanes or 4×2 blocks run past the rectangle it was given
    // writes pixels outside the scissor. Under LESS and LEQUAL such lanes also meet the stored depth; under
    // ALWAYS nothing else stops them, so all three are drawn.
    Mesh sphere = make_uv_sphere(45, 29, 1.0f);
    for (auto& t : sphere.texcoords) t = glm::vec3(t.x * 2.0f - 0.3f, t.y * 1.5f, 0.0f);
    const Texture tex = make_texture(make_gradient_texture(37, 29).view());
    const int W = 203, H = 161;
    const Viewport viewports[] = {{7, 5, 150, 121}, {31, 64, 101, 63}, {0, 0, 201, 129}, {64, 1, 139, 159}};
    int draws = 0;
    for (const Viewport& vp : viewports) {
        for (DepthFunc func : {DepthFunc::less, DepthFunc::lequal, DepthFunc::always}) {
            RenderParams p;
            p.proj = glm::mat4(1.0f);
            p.proj[0][0] = 2.0f * float(vp.height) / float(vp.width);  // the sphere's outline at 1.6 NDC units
            p.proj[1][1] = 2.0f;
            p.proj[2][3] = -1.0f;  // w = −z_eye: a perspective with the sphere 1.6 units away, overflowing
            p.proj[3][3] = 0.0f;
            p.proj[2][2] = -1.0f;
            p.proj[3][2] = -0.2f;
            p.view = glm::mat4(1.0f);
            p.view[3][2] = -1.6f;
            p.viewport = vp;
            p.texture = &tex;
            p.depth_func = func;
            p.sampler.filter = draws % 2 ? Filter::nearest : Filter::bilinear;
            int differing = -1;
            const Framebuffer ref = fast_vs_reference(sphere, p, W, H, &differing);
            INFO("viewport " << vp.x << "," << vp.y << " " << vp.width << "x" << vp.height << " depth func " << int(func));
            CHECK(differing == 0);
            int inside = 0, outside = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const bool in = x >= vp.x && x < vp.x + vp.width && y >= vp.y && y < vp.y + vp.height;
                    const bool drawn = ref.triangle_id[at(W, H, x, y)] != kNoIndex;
                    inside += in && drawn;
                    outside += !in && drawn;
                }
            CHECK(outside == 0);
            CHECK(inside > vp.width * vp.height * 9 / 10);
            ++draws;
        }
    }
    CHECK(draws == 12);
}
