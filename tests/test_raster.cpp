// Rasterizer rules (SPEC.md §5): fill rule, sub-pixel snapping, clipping, texture sampling, determinism.
#include "facetex/camera.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include "test_support.hpp"
#include "../src/cli/scene_words.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <cstdlib>
#include <random>

using namespace facetex;

namespace {

using facetex::test::window_mesh;

RenderParams flat_params() {
    RenderParams p;
    p.shade = Shade::flat;
    p.threads = 1;
    return p;
}

// Coverage census: renders with LESS at equal depth (first triangle wins) and with ALWAYS (last wins). A pixel
// covered by two or more triangles has first ≠ last; a pixel covered exactly once has first == last ≠ none.
struct Census {
    int uncovered = 0, once = 0, multiple = 0;
    std::vector<std::uint32_t> first;
};
Census census(const Mesh& m, int W, int H) {
    RenderParams p = flat_params();
    Framebuffer a(W, H), b(W, H);
    REQUIRE(render(m, p, a).ok());
    p.depth_func = DepthFunc::always;
    REQUIRE(render(m, p, b).ok());
    Census c;
    c.first = a.triangle_id;
    for (std::size_t i = 0; i < a.triangle_id.size(); ++i) {
        if (a.triangle_id[i] == kNoIndex) ++c.uncovered;
        else if (a.triangle_id[i] == b.triangle_id[i]) ++c.once;
        else ++c.multiple;
    }
    return c;
}

// Window pixel (x, y) → index in the framebuffer planes (row 0 = top).
using test::at;

using test::same_fb;

// Independent coverage rule for the sub-pixel test: exact integer edge functions with the top-left rule,
// written from SPEC.md §5.5 without the library's helpers.
bool covers(const std::array<std::int64_t, 6>& v, int px, int py) {
    const std::int64_t cx = 256 * std::int64_t(px) + 128, cy = 256 * std::int64_t(py) + 128;
    std::int64_t X[3] = {v[0], v[2], v[4]}, Y[3] = {v[1], v[3], v[5]};
    std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0) return false;
    if (area < 0) {
        std::swap(X[1], X[2]);
        std::swap(Y[1], Y[2]);
    }
    for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        const std::int64_t dx = X[b] - X[a], dy = Y[b] - Y[a];
        const std::int64_t e = dx * (cy - Y[a]) - dy * (cx - X[a]);
        const bool tl = dy < 0 || (dy == 0 && dx < 0);
        if (e < 0 || (e == 0 && !tl)) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("fill rule: a 1x1-pixel triangle grid tiles the screen exactly once", "[raster][fill]") {
    // Odd-sized target; vertices on pixel corners (diagonals pass through every pixel centre) and, second
    // pass, on pixel centres (horizontal and vertical edges pass through centres).
    for (float off : {0.0f, 0.5f}) {
        const int W = 64, H = 64, gw = 37, gh = 23;
        std::vector<glm::vec2> pts;
        std::vector<std::array<Index, 3>> tris;
        for (int j = 0; j <= gh; ++j)
            for (int i = 0; i <= gw; ++i) pts.emplace_back(float(i) + off + 3.0f, float(j) + off + 5.0f);
        for (int j = 0; j < gh; ++j)
            for (int i = 0; i < gw; ++i) {
                const Index a = Index(j * (gw + 1) + i), b = a + 1, c = a + Index(gw + 1), d = c + 1;
                if ((i + j) % 2) {  // alternate the diagonal direction
                    tris.push_back({a, b, d});
                    tris.push_back({a, d, c});
                } else {
                    tris.push_back({a, b, c});
                    tris.push_back({b, d, c});
                }
            }
        Census c = census(window_mesh(pts, tris, W, H), W, H);
        INFO("offset " << off);
        CHECK(c.multiple == 0);
        CHECK(c.once == gw * gh);  // exactly the pixels of the covered rectangle
        CHECK(c.uncovered == W * H - gw * gh);
    }
}

TEST_CASE("fill rule: two triangles sharing an edge in every orientation cover each pixel once", "[raster][fill]") {
    const int W = 64, H = 64;
    int checked = 0;
    for (int deg = 0; deg < 360; deg += 5) {
        // Shared edge through (32 + 1/4, 30 + 1/2) at angle deg; quad corners at exact 1/256 positions.
        const double r = deg * 3.14159265358979323846 / 180.0;
        auto q = [](double v) { return float(std::round(v * 256.0) / 256.0); };
        const double cx = 32.25, cy = 30.5;
        const glm::vec2 p0(q(cx + 20 * std::cos(r)), q(cy + 20 * std::sin(r)));
        const glm::vec2 p1(q(cx - 20 * std::cos(r)), q(cy - 20 * std::sin(r)));
        const glm::vec2 s0(q(cx - 15 * std::sin(r)), q(cy + 15 * std::cos(r)));
        const glm::vec2 s1(q(cx + 13 * std::sin(r)), q(cy - 13 * std::cos(r)));
        for (bool flip : {false, true}) {  // both windings of both triangles
            std::vector<std::array<Index, 3>> tris = flip ? std::vector<std::array<Index, 3>>{{0, 2, 1}, {1, 3, 0}}
                                                          : std::vector<std::array<Index, 3>>{{0, 1, 2}, {0, 3, 1}};
            Mesh m = window_mesh({p0, p1, s0, s1}, tris, W, H);
            Census c = census(m, W, H);
            INFO("angle " << deg << " flip " << flip);
            CHECK(c.multiple == 0);
            // No gaps: every centre strictly inside the quad (tested in double, away from its outline) is covered.
            std::array<glm::dvec2, 4> poly = {glm::dvec2(p0), glm::dvec2(s0), glm::dvec2(p1), glm::dvec2(s1)};
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const glm::dvec2 pc(x + 0.5, y + 0.5);
                    double mn = 1e9, mx = -1e9;
                    for (int k = 0; k < 4; ++k) {
                        const glm::dvec2 a = poly[std::size_t(k)], b = poly[std::size_t((k + 1) % 4)];
                        const glm::dvec2 d = b - a;
                        const double e = (d.x * (pc.y - a.y) - d.y * (pc.x - a.x)) / std::sqrt(d.x * d.x + d.y * d.y);
                        mn = std::min(mn, e);
                        mx = std::max(mx, e);
                    }
                    if (mn > 1e-3 || mx < -1e-3) {
                        CHECK(c.first[at(W, H, x, y)] != kNoIndex);
                        ++checked;
                    }
                }
        }
    }
    CHECK(checked > 50000);
}

TEST_CASE("fill rule: a fan of 16 triangles around a pixel centre covers the centre exactly once", "[raster][fill]") {
    const int W = 64, H = 64;
    for (double cx : {31.5, 31.75, 32.0}) {
        std::vector<glm::vec2> pts = {glm::vec2(float(cx), 30.5f)};
        for (int k = 0; k < 16; ++k) {
            const double a = k * 22.5 * 3.14159265358979323846 / 180.0;
            pts.emplace_back(float(std::round((cx + 18 * std::cos(a)) * 256) / 256),
                             float(std::round((30.5 + 18 * std::sin(a)) * 256) / 256));
        }
        std::vector<std::array<Index, 3>> tris;
        for (Index k = 0; k < 16; ++k) tris.push_back({0, Index(1 + k), Index(1 + (k + 1) % 16)});
        Census c = census(window_mesh(pts, tris, W, H), W, H);
        INFO("centre x " << cx);
        CHECK(c.multiple == 0);
        if (cx == 31.5) CHECK(c.first[at(W, H, 31, 30)] != kNoIndex);  // the shared vertex's own pixel
        // Every pixel within 16 px of the centre lies inside the 16-gon (inradius 18·cos 11.25° ≈ 17.65).
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (std::hypot(x + 0.5 - cx, y + 0.5 - 30.5) < 16.5) CHECK(c.first[at(W, H, x, y)] != kNoIndex);
    }
}

TEST_CASE("sub-pixel: moving a triangle by 1/256 px changes coverage exactly as the integer rule predicts",
          "[raster][subpixel]") {
    const int W = 32, H = 32;
    // A slanted triangle with a vertical left edge at x = 10.5 (through pixel centres) and a horizontal top
    // edge at y = 20.5; moved right in steps of 1/256 px over one pixel.
    const std::array<std::int64_t, 6> base = {10 * 256 + 128, 20 * 256 + 128, 10 * 256 + 128, 3 * 256 + 77,
                                              25 * 256 + 31, 20 * 256 + 128};
    int changes = 0;
    std::vector<std::uint32_t> prev;
    for (int step = 0; step <= 256; ++step) {
        std::array<std::int64_t, 6> v = base;
        v[0] += step;
        v[2] += step;
        v[4] += step;
        std::vector<glm::vec2> pts;
        for (int k = 0; k < 3; ++k) pts.emplace_back(float(v[std::size_t(2 * k)]) / 256.0f, float(v[std::size_t(2 * k + 1)]) / 256.0f);
        Framebuffer fb(W, H);
        REQUIRE(render(window_mesh(pts, {{0, 1, 2}}, W, H), flat_params(), fb).ok());
        int mismatches = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                mismatches += (fb.triangle_id[at(W, H, x, y)] == 0) != covers(v, x, y);
        INFO("step " << step);
        CHECK(mismatches == 0);
        if (!prev.empty() && prev != fb.triangle_id) ++changes;
        prev = fb.triangle_id;
        // The left edge (top-left rule: inclusive) at x = 10.5 exactly covers column 10; 1/256 px further it
        // does not. The top edge y = 20.5 is inclusive: row 20 is covered at x = 15.
        if (step == 0) {
            CHECK(fb.triangle_id[at(W, H, 10, 10)] == 0);
            CHECK(fb.triangle_id[at(W, H, 15, 20)] == 0);
        }
        if (step == 1) CHECK(fb.triangle_id[at(W, H, 10, 10)] == kNoIndex);
    }
    CHECK(changes > 2);
}

TEST_CASE("sub-pixel: snapping rounds window x times 256 to nearest - ties to even", "[raster][subpixel]") {
    // A vertical left edge at x = 10.5 + 0.5/256 (a tie) snaps to 10.5 (even 2688); at 10.5 + 1.5/256 it snaps
    // to 10.5 + 2/256 (even 2690). Column 10 (centre 10.5) is covered only in the first case.
    const int W = 32, H = 32;
    for (int k = 0; k < 2; ++k) {
        const float x = 10.5f + (k == 0 ? 0.5f : 1.5f) / 256.0f;
        Framebuffer fb(W, H);
        REQUIRE(render(window_mesh({{x, 2.0f}, {20.0f, 16.0f}, {x, 30.0f}}, {{0, 1, 2}}, W, H), flat_params(), fb).ok());
        CHECK((fb.triangle_id[at(W, H, 10, 16)] == 0) == (k == 0));
        CHECK(fb.triangle_id[at(W, H, 11, 16)] == 0);
    }
}

TEST_CASE("culling: GL winding - counter-clockwise is front", "[raster]") {
    const int W = 16, H = 16;
    Mesh ccw = window_mesh({{2, 2}, {14, 2}, {2, 14}}, {{0, 1, 2}}, W, H);
    Mesh cw = window_mesh({{2, 2}, {14, 2}, {2, 14}}, {{0, 2, 1}}, W, H);
    for (Cull cull : {Cull::none, Cull::back, Cull::front}) {
        RenderParams p = flat_params();
        p.cull = cull;
        Framebuffer a(W, H), b(W, H);
        RenderStats sa, sb;
        REQUIRE(render(ccw, p, a, &sa).ok());
        REQUIRE(render(cw, p, b, &sb).ok());
        const bool a_drawn = a.triangle_id[at(W, H, 4, 4)] == 0, b_drawn = b.triangle_id[at(W, H, 4, 4)] == 0;
        CHECK(a_drawn == (cull != Cull::front));
        CHECK(b_drawn == (cull != Cull::back));
        CHECK(sa.triangles_culled == (cull == Cull::front ? 1u : 0u));
        CHECK(sb.triangles_culled == (cull == Cull::back ? 1u : 0u));
    }
}

namespace {
// Perspective with near = 1, far = 3 (exact small integers): z_c = −2·z_e − 3, w = −z_e.
glm::mat4 exact_proj() {
    glm::mat4 m(0.0f);
    m[0][0] = 1.0f;
    m[1][1] = 1.0f;
    m[2][2] = -2.0f;
    m[2][3] = -1.0f;
    m[3][2] = -3.0f;
    return m;
}
}  // namespace

TEST_CASE("clipping: a triangle crossing the near plane renders as its pre-clipped halves", "[raster][clip]") {
    const int W = 64, H = 48;
    Texture tex = make_texture(make_gradient_texture(37, 29).view());
    // A and B at z_e = −2 (near distance z+w = 3), C at z_e = 0 (w = 0, distance −3): t = 1/2 exactly.
    const glm::vec3 A(-1.5f, -1.0f, -2.0f), B(1.25f, -1.5f, -2.0f), C(0.25f, 1.0f, 0.0f);
    const glm::vec3 tA(0.0f, 0.0f, 0), tB(1.0f, 0.25f, 0), tC(0.5f, 1.0f, 0);
    Mesh whole;
    whole.positions = {A, B, C};
    whole.texcoords = {tA, tB, tC};
    Triangle t;
    t.p[0] = 0, t.p[1] = 1, t.p[2] = 2;
    t.t[0] = 0, t.t[1] = 1, t.t[2] = 2;
    whole.triangles = {t};
    // Sutherland–Hodgman output A, B, mid(B,C), mid(C,A); fan (A, B, Mbc), (A, Mbc, Mca).
    Mesh halves;
    const glm::vec3 Mbc = (B + C) * 0.5f, Mca = (C + A) * 0.5f;
    halves.positions = {A, B, Mbc, Mca};
    halves.texcoords = {tA, tB, (tB + tC) * 0.5f, (tC + tA) * 0.5f};
    Triangle h0, h1;
    h0.p[0] = h0.t[0] = 0, h0.p[1] = h0.t[1] = 1, h0.p[2] = h0.t[2] = 2;
    h1.p[0] = h1.t[0] = 0, h1.p[1] = h1.t[1] = 2, h1.p[2] = h1.t[2] = 3;
    halves.triangles = {h0, h1};
    RenderParams p;
    p.proj = exact_proj();
    p.texture = &tex;
    p.threads = 1;
    Framebuffer a(W, H), b(W, H);
    RenderStats sa, sb;
    REQUIRE(render(whole, p, a, &sa).ok());
    REQUIRE(render(halves, p, b, &sb).ok());
    CHECK(sa.triangles_clipped == 1);
    CHECK(sb.triangles_clipped == 0);
    CHECK(sa.triangles_setup == 2);
    CHECK(a.color.data == b.color.data);
    CHECK(std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * 4) == 0);
    int covered = 0;
    for (std::uint32_t id : a.triangle_id) covered += id == 0;
    CHECK(covered > 500);
    Framebuffer r(W, H);
    REQUIRE(render_reference(whole, p, r).ok());
    CHECK(same_fb(a, r));
}

TEST_CASE("clipping: vertices at w = 0 / w ~ 0 / behind the eye produce no garbage", "[raster][clip]") {
    const int W = 64, H = 48;
    for (float zc : {0.0f, 1e-30f, -1e-30f, 1e-7f, 0.5f, 5.0f, 1e30f}) {
        Mesh m;
        m.positions = {{-1.5f, -1.0f, -2.0f}, {1.25f, -1.5f, -2.0f}, {0.25f, 1.0f, zc}};
        m.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        Triangle t;
        t.p[0] = 0, t.p[1] = 1, t.p[2] = 2;
        m.triangles = {t};
        RenderParams p;
        p.proj = exact_proj();
        p.shade = Shade::color;
        p.threads = 1;
        Framebuffer a(W, H), r(W, H);
        REQUIRE(render(m, p, a).ok());
        REQUIRE(render_reference(m, p, r).ok());
        INFO("z_e of C = " << zc);
        CHECK(same_fb(a, r));
        // The visible part is the near-clipped quad; its window extent lies in x ∈ [−W, 2W] etc., but every
        // pixel written must have a finite depth in [0, 1] and a colour mixed from the three corners only.
        int covered = 0;
        for (std::size_t i = 0; i < a.depth.size(); ++i) {
            if (a.triangle_id[i] == kNoIndex) continue;
            ++covered;
            CHECK(a.triangle_id[i] == 0);
            CHECK(std::isfinite(a.depth[i]));
            CHECK(a.depth[i] >= 0.0f);
            CHECK(a.depth[i] <= 1.0f);
            const std::uint8_t* c = &a.color.data[4 * i];
            CHECK(int(c[0]) + int(c[1]) + int(c[2]) >= 250);  // a convex mix of pure R, G, B
            CHECK(int(c[0]) + int(c[1]) + int(c[2]) <= 258);
        }
        CHECK(covered > 300);
    }
}

TEST_CASE("clipping: guard band — a huge triangle equals its screen-sized part", "[raster][clip]") {
    // A triangle reaching 10^6 NDC units off screen (far outside the guard band of 32) is clipped to the
    // guard band; covered pixels must equal those predicted by the integer rule on a double-precision
    // straight edge that crosses the screen.
    const int W = 64, H = 64;
    Mesh m = window_mesh({{-3e7f, -10.0f}, {3e7f, -10.0f}, {32.0f, 3e7f}}, {{0, 1, 2}}, W, H);
    Framebuffer a(W, H), r(W, H);
    RenderStats st;
    REQUIRE(render(m, flat_params(), a, &st).ok());
    REQUIRE(render_reference(m, flat_params(), r).ok());
    CHECK(st.triangles_clipped == 1);
    CHECK(same_fb(a, r));
    int covered = 0;
    for (std::uint32_t id : a.triangle_id) covered += id == 0;
    CHECK(covered == W * H);  // the whole screen lies deep inside
}

TEST_CASE("texture sampler: hand-computed bytes for nearest and bilinear in every wrap mode", "[raster][texture]") {
    // 3×2 texture, R channel: row 0 (top) = 10 20 30, row 1 = 40 50 60; G = 255 − R; B = 7; A = 255.
    Image img(3, 2, 4);
    const int vals[2][3] = {{10, 20, 30}, {40, 50, 60}};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) {
            std::uint8_t* p = img.pixel(x, y);
            p[0] = std::uint8_t(vals[y][x]);
            p[1] = std::uint8_t(255 - vals[y][x]);
            p[2] = 7;
            p[3] = 255;
        }
    const Texture tex = make_texture(img.view());
    auto R = [](std::uint32_t c) { return int(c & 255u); };
    auto G = [](std::uint32_t c) { return int((c >> 8) & 255u); };
    Sampler lin{Filter::bilinear, Wrap::repeat}, nea{Filter::nearest, Wrap::repeat};
    // Image coordinates (row 0 top).
    CHECK(R(sample_image(tex, 0.5f, 0.5f, lin)) == 10);
    CHECK(R(sample_image(tex, 1.0f, 0.5f, lin)) == 15);       // (10 + 20) / 2
    CHECK(R(sample_image(tex, 1.25f, 1.0f, lin)) == 33);      // 32.5 rounds half up
    CHECK(G(sample_image(tex, 1.25f, 1.0f, lin)) == 223);     // 255 − 32.5 = 222.5 rounds half up
    CHECK(R(sample_image(tex, 2.9f, 1.9f, nea)) == 60);
    for (Wrap w : {Wrap::repeat, Wrap::clamp, Wrap::mirror}) {
        Sampler s{Filter::bilinear, w};
        Sampler n{Filter::nearest, w};
        INFO("wrap " << int(w));
        const int left = R(sample_image(tex, 0.0f, 0.5f, s));   // texels −1 and 0, half each
        const int far = R(sample_image(tex, 7.0f, 0.5f, s));    // texels 6 and 7
        const int far_n = R(sample_image(tex, 3.5f, 0.5f, n));  // texel 3
        const int below = R(sample_image(tex, 0.5f, 2.5f, s));  // rows 2 (and 3, weight 0)
        if (w == Wrap::repeat) {
            CHECK(left == 20);   // (30 + 10) / 2
            CHECK(far == 15);    // texels 0, 1
            CHECK(far_n == 10);
            CHECK(below == 10);  // row 2 → row 0
        } else if (w == Wrap::clamp) {
            CHECK(left == 10);
            CHECK(far == 30);
            CHECK(far_n == 30);
            CHECK(below == 40);
        } else {
            CHECK(left == 10);   // texel −1 mirrors to 0
            CHECK(far == 15);    // 6 → 0, 7 → 1 (period 6)
            CHECK(far_n == 30);  // 3 → 2
            CHECK(below == 40);  // row 2 → row 1
        }
    }
    // OBJ texcoords: v = 0 is the bottom row. u = 0.25 → 0.75 texel → x0 = 0, fx = 64; v = 0.75 → row 1
    // from the bottom = image row 0, fy = 0: (10·192 + 20·64 + 2^15·…) → 12.5 → 13.
    CHECK(R(sample_texture(tex, 0.25f, 0.75f, lin)) == 13);
    CHECK(R(sample_texture(tex, 0.1f, 0.9f, nea)) == 10);     // top-left texel
    CHECK(R(sample_texture(tex, 0.1f, 0.1f, nea)) == 40);     // bottom-left texel
    CHECK(R(sample_texture(tex, 1.2f, 0.1f, Sampler{Filter::nearest, Wrap::repeat})) == 40);
    CHECK(R(sample_texture(tex, 1.2f, 0.1f, Sampler{Filter::nearest, Wrap::clamp})) == 60);
    CHECK(R(sample_texture(tex, 1.2f, 0.1f, Sampler{Filter::nearest, Wrap::mirror})) == 60);
    CHECK(R(sample_texture(tex, -0.1f, 0.1f, Sampler{Filter::nearest, Wrap::mirror})) == 40);
    CHECK(R(sample_texture(tex, std::nanf(""), 0.1f, lin)) == R(sample_texture(tex, -1e30f, 0.1f, lin)));
    // The fixed-point entry point: S = T = 0 is the centre of texel (0, 0).
    CHECK(R(sample_fixed(tex, 0, 0, false, lin)) == 10);
    CHECK(R(sample_fixed(tex, 0, 0, true, lin)) == 40);
    CHECK(R(sample_fixed(tex, 64, 128, false, lin)) == 28);  // (3200·128 + 10880·128 + 2^15) >> 16: 27.5 → 28
}

TEST_CASE("texture: a full-screen checkerboard quad reproduces the texels exactly", "[raster][texture]") {
    const int W = 32, H = 32;
    Image checker = make_checkerboard(8, 8, 1, Rgba8{255, 0, 0, 255}, Rgba8{0, 0, 255, 255});
    checker.pixel(3, 1)[1] = 99;  // an asymmetric mark: texel (3, 1) counted from the top
    const Texture tex = make_texture(checker.view());
    Mesh quad = make_quad({-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
    RenderParams p;
    p.texture = &tex;
    p.sampler.filter = Filter::nearest;
    for (int threads : {1, 2}) {
        p.threads = threads;
        Framebuffer fb(W, H);
        REQUIRE(render(quad, p, fb).ok());
        int bad = 0;
        for (int r = 0; r < H; ++r)
            for (int x = 0; x < W; ++x) {
                const std::uint8_t* t = checker.pixel(x / 4, r / 4);
                const std::uint8_t* c = fb.color.pixel(x, r);
                bad += c[0] != t[0] || c[1] != t[1] || c[2] != t[2] || c[3] != 255;
            }
        CHECK(bad == 0);
    }
}

namespace {

// Random scenes: slivers, huge triangles, vertices behind the camera, shared edges (a random grid), zero-area
// triangles, repeated vertices; all shading modes.
Mesh random_scene(std::uint32_t seed, int n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    Mesh m;
    auto add = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const Index base = Index(m.positions.size());
        for (const glm::vec3& p : {a, b, c}) {
            m.positions.push_back(p);
            m.texcoords.emplace_back(U(rng) * 2.0f, U(rng) * 2.0f, 0.0f);
            m.normals.emplace_back(U(rng), U(rng), U(rng));
            m.colors.emplace_back(U(rng) * 0.5f + 0.5f, U(rng) * 0.5f + 0.5f, U(rng) * 0.5f + 0.5f);
        }
        Triangle t;
        for (int k = 0; k < 3; ++k) t.p[k] = t.t[k] = t.n[k] = base + Index(k);
        m.triangles.push_back(t);
    };
    auto P = [&](float spread) { return glm::vec3(U(rng) * spread, U(rng) * spread, -3.0f + U(rng) * 2.5f); };
    for (int i = 0; i < n; ++i) {
        const int kind = int(rng() % 6);
        if (kind == 0) {  // small
            glm::vec3 a = P(1.5f);
            add(a, a + glm::vec3(U(rng), U(rng), U(rng)) * 0.2f, a + glm::vec3(U(rng), U(rng), U(rng)) * 0.2f);
        } else if (kind == 1) {  // sliver
            glm::vec3 a = P(1.5f), b = P(1.5f);
            add(a, b, a + (b - a) * 0.5f + glm::vec3(U(rng), U(rng), 0.0f) * 0.003f);
        } else if (kind == 2) {  // huge
            add(P(60.0f), P(60.0f), P(60.0f));
        } else if (kind == 3) {  // crossing the near plane / behind the eye
            glm::vec3 a = P(2.0f), b = P(2.0f), c = P(2.0f);
            c.z = 0.5f + U(rng) * 2.0f;
            add(a, b, c);
        } else if (kind == 4) {  // degenerate: collinear or repeated vertex
            glm::vec3 a = P(1.5f), b = P(1.5f);
            if (rng() % 2) add(a, b, a + (b - a) * 0.25f);
            else add(a, a, b);
        } else {
            add(P(2.0f), P(2.0f), P(2.0f));
        }
    }
    // A shared-edge grid on a tilted plane (indexed, so edges are bitwise shared).
    const Index base = Index(m.positions.size());
    const int g = 9;
    for (int j = 0; j <= g; ++j)
        for (int i = 0; i <= g; ++i) {
            m.positions.emplace_back(-0.9f + 1.8f * float(i) / g + U(rng) * 0.05f, -0.9f + 1.8f * float(j) / g,
                                     -1.2f - 0.3f * float(i) / g);
            m.texcoords.emplace_back(float(i) / g, float(j) / g, 0.0f);
            m.normals.emplace_back(0.0f, 0.3f, 1.0f);
            m.colors.emplace_back(float(i) / g, float(j) / g, 0.5f);
        }
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            const Index a = base + Index(j * (g + 1) + i), b = a + 1, c = a + Index(g + 1), d = c + 1;
            for (const auto& tri : {std::array<Index, 3>{a, b, d}, std::array<Index, 3>{a, d, c}}) {
                Triangle t;
                for (int k = 0; k < 3; ++k) t.p[k] = t.t[k] = t.n[k] = tri[std::size_t(k)];
                m.triangles.push_back(t);
            }
        }
    return m;
}

glm::mat4 test_perspective(float aspect) {
    // gluPerspective(60°, aspect, 0.5, 20) with exact-enough constants written out.
    const float f = 1.7320508f;
    glm::mat4 m(0.0f);
    m[0][0] = f / aspect;
    m[1][1] = f;
    m[2][2] = -(20.0f + 0.5f) / (20.0f - 0.5f);
    m[2][3] = -1.0f;
    m[3][2] = -(2.0f * 20.0f * 0.5f) / (20.0f - 0.5f);
    return m;
}

// The test perspective from (0, 0, distance) looking down −z, sampling tex.
RenderParams textured_view(float aspect, float distance, const Texture& tex) {
    RenderParams p;
    p.proj = test_perspective(aspect);
    p.view = glm::mat4(1.0f);
    p.view[3][2] = -distance;
    p.texture = &tex;
    return p;
}

}  // namespace

TEST_CASE("determinism: fast path equals the reference path and any thread count on random scenes",
          "[raster][determinism]") {
    const Texture tex = make_texture(make_gradient_texture(61, 43).view());
    int scenes = 0;
    for (std::uint32_t seed = 1; seed <= 24; ++seed) {
        const Mesh m = random_scene(seed, 60);
        const int W = 150 + int(seed * 7 % 61), H = 97 + int(seed * 13 % 71);
        RenderParams p;
        p.proj = test_perspective(float(W) / float(H));
        p.texture = &tex;
        p.shade = static_cast<Shade>(seed % 4);
        p.sampler.filter = seed % 3 == 0 ? Filter::nearest : Filter::bilinear;
        p.sampler.wrap = static_cast<Wrap>(seed % 3);
        p.cull = static_cast<Cull>((seed / 2) % 3);
        p.depth_func = seed % 5 == 0 ? DepthFunc::lequal : DepthFunc::less;
        p.wireframe = seed % 4 == 1;
        p.light_dir = glm::vec3(0.3f, 0.5f, 1.0f);
        if (seed % 6 == 5) p.viewport = Viewport{7, 5, W - 20, H - 11};
        if (seed % 7 == 3) {  // clear before drawing (the fast path clears per tile)
            p.clear = true;
            p.clear_color = Rgba8{9, 8, 7, 6};
        }
        Framebuffer ref(W, H, Rgba8{1, 2, 3, 4});
        RenderStats rs;
        REQUIRE(render_reference(m, p, ref, &rs).ok());
        for (int threads : {1, 2, 7}) {
            p.threads = threads;
            Framebuffer fb(W, H, Rgba8{1, 2, 3, 4});
            RenderStats fs;
            REQUIRE(render(m, p, fb, &fs).ok());
            INFO("seed " << seed << " threads " << threads);
            CHECK(same_fb(fb, ref));
            CHECK(fs.triangles_in == rs.triangles_in);
            CHECK(fs.triangles_clipped == rs.triangles_clipped);
            CHECK(fs.triangles_setup == rs.triangles_setup);
            CHECK(fs.triangles_culled == rs.triangles_culled);
        }
        ++scenes;
    }
    CHECK(scenes == 24);
}

TEST_CASE("determinism: a large tiled scene is identical for threads 1 / 2 / 7 / 64", "[raster][determinism]") {
    const Mesh sphere = make_uv_sphere(96, 64, 1.0f);
    const Texture tex = make_texture(make_checkerboard(64, 32, 4, Rgba8{250, 240, 10, 255}, Rgba8{10, 20, 200, 255}).view());
    RenderParams p = textured_view(517.0f / 389.0f, 2.6f, tex);
    Framebuffer ref(517, 389);
    REQUIRE(render_reference(sphere, p, ref).ok());
    for (int threads : {1, 2, 7, 64}) {
        p.threads = threads;
        Framebuffer fb(517, 389);
        REQUIRE(render(sphere, p, fb).ok());
        INFO("threads " << threads);
        CHECK(same_fb(fb, ref));
    }
}

// The binning order guarantee (SPEC.md §5.5): every tile applies exactly its triangles in submission order,
// across the fast path's set-up chunks (1024 triangles each) and for any thread count. 1300 rectangles
// [0, w_i) × [0, 128), w_i = 1 + (37·i mod 256), as triangles 2i and 2i + 1 — 2600 triangles in three chunks,
// every tile of the 256×128 target (4×2 tiles) seeing a different subsequence. Under ALWAYS the last
// rectangle drawn over a pixel stays, so column x must show rectangle max { i : w_i > x }: any reordering
// between or within chunks or tiles shows.
TEST_CASE("determinism: tiles apply their triangles in submission order across set-up chunks at any thread count",
          "[raster][determinism]") {
    const int W = 256, H = 128, N = 1300;
    std::vector<glm::vec2> pts;
    std::vector<std::array<Index, 3>> tris;
    std::vector<int> expect(W, -1);  // the last rectangle covering column x
    for (int i = 0; i < N; ++i) {
        const int w = 1 + (37 * i) % 256;
        for (int x = 0; x < w; ++x) expect[std::size_t(x)] = i;
        const Index b = Index(pts.size());
        pts.insert(pts.end(), {{0.0f, 0.0f}, {float(w), 0.0f}, {float(w), float(H)}, {0.0f, float(H)}});
        tris.push_back({b, b + 1, b + 2});
        tris.push_back({b, b + 2, b + 3});
    }
    const Mesh m = window_mesh(pts, tris, W, H);
    REQUIRE(m.triangles.size() == 2600);
    RenderParams p = flat_params();
    p.depth_func = DepthFunc::always;
    Framebuffer ref(W, H);
    REQUIRE(render_reference(m, p, ref).ok());
    for (int threads : {1, 2, 3, 7}) {
        p.threads = threads;
        Framebuffer fb(W, H);
        RenderStats st;
        REQUIRE(render(m, p, fb, &st).ok());
        INFO("threads " << threads);
        CHECK(st.triangles_setup == 2600);
        int wrong = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) wrong += int(fb.triangle_id[at(W, H, x, y)] / 2) != expect[std::size_t(x)];
        CHECK(wrong == 0);
        CHECK(same_fb(fb, ref));
    }
}

// The textured-unlit kernels (scalar, SSE2 with int32 or binary64 edge lanes, AVX2 likewise, plus AVX2
// 4×2 blocks for narrow rectangles) chosen by
// FACETEX_SIMD must all give the reference path's bytes: small triangles (int32 lanes), tile-sized and
// screen-sized ones (binary64 lanes), texcoords far outside [0, 1] (wrapping lanes), both filters, every
// wrap, odd and 1-texel-wide textures, LESS/LEQUAL, depth writes on and off.
TEST_CASE("determinism: every SIMD kernel level gives the reference bytes", "[raster][determinism]") {
    Mesh sphere = make_uv_sphere(71, 37, 1.0f);
    for (auto& t : sphere.texcoords) t = glm::vec3(t.x * 3.0f - 1.1f, t.y * 2.0f - 0.6f, 0.0f);
    const Mesh quad = make_quad({-2.3f, -1.7f, -0.4f}, {4.1f, 0.3f, 0.0f}, {0.2f, 3.7f, 0.0f});
    const Texture odd = make_texture(make_gradient_texture(61, 43).view());
    const Texture thin = make_texture(make_checkerboard(1, 37, 1, Rgba8{250, 3, 90, 255}, Rgba8{7, 200, 30, 255}).view());
    const Texture checker = make_texture(make_checkerboard(33, 17, 3, Rgba8{255, 255, 255, 255}, Rgba8{0, 0, 0, 255}).view());
    const char* levels[] = {"scalar", "sse2", "avx2"};
    // The cap is obeyed, and on x86-64 the SIMD kernels really run (else this test would compare the scalar
    // kernel with itself three times).
    int expect_max = 0;
    for (int i = 0; i < 3; ++i) {
        ::setenv("FACETEX_SIMD", levels[i], 1);
        const int level = raster_simd_level();
        INFO("FACETEX_SIMD=" << levels[i] << " gives level " << level);
        CHECK(level <= i);
        CHECK(level >= expect_max);
        expect_max = level;
    }
    ::unsetenv("FACETEX_SIMD");
#if defined(__x86_64__)
    CHECK(raster_simd_level() >= 1);
#endif
    int cases = 0;
    for (int variant = 0; variant < 12; ++variant) {
        const int W = 211 + 17 * variant, H = 133 + 11 * variant;
        RenderParams p;
        p.proj = test_perspective(float(W) / float(H));
        p.view = glm::mat4(1.0f);
        // Distance 1.4: the sphere overflows the target, so small triangles cross every border and row.
        p.view[3][2] = variant % 4 == 2 ? -1.4f : (variant % 2 ? -2.2f : -4.5f);
        p.texture = variant % 3 == 0 ? &odd : (variant % 3 == 1 ? &checker : &thin);
        p.sampler.filter = variant % 4 == 3 ? Filter::nearest : Filter::bilinear;
        p.sampler.wrap = static_cast<Wrap>(variant % 3);
        p.depth_func = variant % 5 == 2 ? DepthFunc::lequal : DepthFunc::less;
        p.depth_write = variant % 7 != 4;
        p.clear = true;
        const Mesh& m = variant % 6 == 5 ? quad : sphere;
        Framebuffer ref(W, H);
        REQUIRE(render_reference(m, p, ref).ok());
        for (const char* level : levels) {
            ::setenv("FACETEX_SIMD", level, 1);
            for (int threads : {1, 3}) {
                p.threads = threads;
                Framebuffer fb(W, H);
                REQUIRE(render(m, p, fb).ok());
                INFO("variant " << variant << " level " << level << " threads " << threads);
                CHECK(same_fb(fb, ref));
                ++cases;
            }
        }
        ::unsetenv("FACETEX_SIMD");
    }
    CHECK(cases == 12 * 3 * 2);
}

TEST_CASE("depth: LESS keeps the first of equal depths and LEQUAL the last - depth export is PFM", "[raster]") {
    const int W = 16, H = 8;
    Mesh m = window_mesh({{0, 0}, {16, 0}, {0, 8}, {16, 8}}, {{0, 1, 2}, {2, 1, 3}, {0, 1, 3}}, W, H, 0.5f);
    RenderParams p = flat_params();
    Framebuffer a(W, H), b(W, H);
    REQUIRE(render(m, p, a).ok());
    p.depth_func = DepthFunc::lequal;
    REQUIRE(render(m, p, b).ok());
    CHECK(a.triangle_id[at(W, H, 12, 2)] == 1);  // covered by triangles 1 and 2
    CHECK(b.triangle_id[at(W, H, 12, 2)] == 2);
    CHECK(a.depth[at(W, H, 12, 2)] == 0.75f);    // z_ndc 0.5 → window 0.75
    const auto pfm = encode_depth_pfm(a);
    const std::string header = "Pf\n16 8\n-1.0\n";
    REQUIRE(pfm.size() == header.size() + 16 * 8 * 4);
    CHECK(std::string(pfm.begin(), pfm.begin() + std::ptrdiff_t(header.size())) == header);
    float first;  // PFM row 0 is the bottom row: window (0, 0)
    std::memcpy(&first, &pfm[header.size()], 4);
    CHECK(first == a.depth[at(W, H, 0, 0)]);
}

TEST_CASE("scene options: the parser shared by facetex render and facetex-gl", "[raster][errors]") {
    auto o = parse_orbit_spec("fov=45,yaw=-30.5,dist=2.5");
    REQUIRE(o.ok());
    CHECK(o->yaw == -30.5);
    CHECK(o->pitch == 0.0);
    CHECK(o->dist == 2.5);
    CHECK(o->fov == 45.0);
    CHECK(parse_orbit_spec("yaw=1,roll=2").error().message == "unknown key 'roll' (yaw, pitch, dist, fov)");
    CHECK(parse_orbit_spec("yaw=").error().message == "expected KEY=NUMBER items, got 'yaw='");
    CHECK(parse_orbit_spec("yaw=1x").error().message == "expected KEY=NUMBER items, got 'yaw=1x'");
    CHECK(parse_orbit_spec("yaw=inf").error().message == "expected KEY=NUMBER items, got 'yaw=inf'");
    CHECK(parse_orbit_spec("pitch=90").error().message == "pitch must be in [-89.9, 89.9]");
    CHECK(parse_orbit_spec("dist=0").error().message == "dist must be > 0");
    CHECK(parse_orbit_spec("fov=180").error().message == "fov must be in (0, 180)");

    auto sz = parse_target_size("211x97");
    REQUIRE(sz.ok());
    CHECK(sz->first == 211);
    CHECK(sz->second == 97);
    for (const char* bad : {"", "x", "211x", "x97", "0x5", "5x16385", "211X97", "21 1x97", "211x97x3"})
        CHECK(parse_target_size(bad).error().message == "expected WxH, each 1..16384");

    RenderParams rp;
    REQUIRE(cli::apply_scene_words(cli::SceneWords{"nearest", "mirror", "back", "lambert"}, rp).ok());
    CHECK(rp.sampler.filter == Filter::nearest);
    CHECK(rp.sampler.wrap == Wrap::mirror);
    CHECK(rp.cull == Cull::back);
    CHECK(rp.shade == Shade::lambert);
    const Status bad_wrap = cli::apply_scene_words(cli::SceneWords{"bilinear", "tile", "none", "unlit"}, rp);
    CHECK(bad_wrap.error().file == "--wrap");
    CHECK(bad_wrap.error().message == "expected repeat, clamp or mirror");
    CHECK(cli::apply_scene_words(cli::SceneWords{"cubic", "repeat", "none", "unlit"}, rp).error().file == "--filter");
    CHECK(cli::apply_scene_words(cli::SceneWords{"nearest", "repeat", "all", "unlit"}, rp).error().file == "--cull");
    CHECK(cli::apply_scene_words(cli::SceneWords{"nearest", "repeat", "none", "phong"}, rp).error().file == "--shade");

    // Orbit framing when no camera file is given (default 512x512), the file's camera with --size otherwise.
    const std::vector<glm::vec3> pts = {{-1, -2, 0}, {3, 1, 0.5f}};
    auto cam = scene_camera(pts, "", "", std::nullopt, OrbitSpec{});
    REQUIRE(cam.ok());
    CHECK(cam->width == 512);
    CHECK(cam->height == 512);
    const Camera expect = orbit_camera({-1, -2, 0}, {3, 1, 0.5f}, 0.0, 0.0, 0.0, 30.0, 512, 512);
    CHECK(std::memcmp(&cam->view, &expect.view, sizeof expect.view) == 0);
    CHECK(std::memcmp(&cam->proj, &expect.proj, sizeof expect.proj) == 0);
    auto missing = scene_camera(pts, "/nonexistent/cameras.json", "", std::make_pair(64, 32), OrbitSpec{});
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().file == "/nonexistent/cameras.json");
}

TEST_CASE("errors: bad meshes / framebuffers / parameters give exact messages", "[raster][errors]") {
    Mesh m = window_mesh({{0, 0}, {16, 0}, {0, 8}}, {{0, 1, 2}}, 16, 16);
    m.triangles[0].p[2] = 7;
    Framebuffer fb(16, 16);
    Status st = render(m, flat_params(), fb);
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().to_string() == "mesh: error: triangle 0 corner 2: position index 7 out of range (3 positions)");
    Status st2 = render_reference(m, flat_params(), fb);
    CHECK(st2.error().to_string() == st.error().to_string());
    m.triangles[0].p[2] = 2;
    m.triangles[0].t[1] = 0;
    CHECK(render(m, flat_params(), fb).error().to_string() ==
          "mesh: error: triangle 0 corner 1: texcoord index 0 out of range (0 texcoords)");
    m.triangles[0].t[1] = kNoIndex;
    RenderParams p = flat_params();
    p.viewport = Viewport{-1, 0, 10, 10};
    CHECK(render(m, p, fb).error().to_string() ==
          "viewport: error: must satisfy 0 <= x, 0 <= y, 1 <= width, 1 <= height, x + width <= 16384, y + height <= 16384");
    p = flat_params();
    p.wire_width = 0.0f;
    CHECK(render(m, p, fb).error().to_string() == "wire_width: error: must be in (0, 1024] pixels");
    Framebuffer empty;
    CHECK(render(m, flat_params(), empty).error().to_string() ==
          "framebuffer: error: must be allocated RGBA8 + depth + ids, 1..16384 pixels per side (got 0x0)");
    // NaN / infinite positions draw nothing and do not crash.
    m.positions[1] = glm::vec3(std::nanf(""), 0.0f, 0.0f);
    Framebuffer fb2(16, 16);
    REQUIRE(render(m, flat_params(), fb2).ok());
    for (std::uint32_t id : fb2.triangle_id) CHECK(id == kNoIndex);
}

TEST_CASE("clipping: a grid crossing the near plane and the guard band stays watertight", "[raster][clip][fill]") {
    // A 24×24 grid on the plane y = 0 (200 × 200 units), seen from 1 unit above: many shared edges are cut by
    // the near plane and the guard band. Census with ALWAYS in forward and in reverse submission order: a pixel
    // covered by two triangles ends with different ids. The clipped floor is convex, so each image row must be
    // one unbroken run of covered pixels (no cracks).
    Mesh grid;
    const int g = 24;
    for (int j = 0; j <= g; ++j)
        for (int i = 0; i <= g; ++i)
            grid.positions.emplace_back(-100.0f + 200.0f * float(i) / g, 0.0f, 100.0f - 200.0f * float(j) / g);
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            const Index a = Index(j * (g + 1) + i), b = a + 1, c = a + Index(g + 1), d = c + 1;
            for (const auto& tri : {std::array<Index, 3>{a, b, d}, std::array<Index, 3>{a, d, c}}) {
                Triangle t;
                for (int k = 0; k < 3; ++k) t.p[k] = tri[std::size_t(k)];
                grid.triangles.push_back(t);
            }
        }
    Mesh rev = grid;
    std::reverse(rev.triangles.begin(), rev.triangles.end());
    const int W = 173, H = 119;
    RenderParams p;
    p.shade = Shade::flat;
    p.depth_func = DepthFunc::always;
    p.proj = test_perspective(float(W) / float(H));
    p.view = glm::mat4(1.0f);
    p.view[3][1] = -1.0f;  // eye 1 unit above the plane, looking along −Z
    Framebuffer a(W, H), b(W, H);
    RenderStats st;
    REQUIRE(render(grid, p, a, &st).ok());
    REQUIRE(render(rev, p, b).ok());
    CHECK(st.triangles_clipped >= 10);
    const std::uint32_t n = std::uint32_t(grid.triangles.size());
    int multiple = 0, covered = 0;
    for (std::size_t i = 0; i < a.triangle_id.size(); ++i) {
        if (a.triangle_id[i] == kNoIndex) {
            CHECK(b.triangle_id[i] == kNoIndex);
            continue;
        }
        ++covered;
        multiple += a.triangle_id[i] != n - 1 - b.triangle_id[i];
    }
    CHECK(multiple == 0);
    CHECK(covered > W * H / 3);
    for (int r = 0; r < H; ++r) {
        int runs = 0;
        for (int x = 0; x < W; ++x) {
            const bool c = a.triangle_id[std::size_t(r) * W + std::size_t(x)] != kNoIndex;
            const bool prev = x > 0 && a.triangle_id[std::size_t(r) * W + std::size_t(x) - 1] != kNoIndex;
            runs += c && !prev;
        }
        INFO("row " << r);
        CHECK(runs <= 1);
    }
}

TEST_CASE("attribute export: off by default - same planes - the sampler's own (u v) - exact derivatives", "[raster]") {
    const Mesh sphere = make_uv_sphere(24, 16, 1.0f);
    const Texture tex = make_texture(make_checkerboard(37, 29, 3, Rgba8{250, 240, 10, 255}, Rgba8{10, 20, 200, 255}).view());
    RenderParams p = textured_view(131.0f / 97.0f, 2.4f, tex);
    p.threads = 1;
    for (Filter f : {Filter::nearest, Filter::bilinear}) {
        p.sampler.filter = f;
        Framebuffer plain(131, 97), with(131, 97);
        REQUIRE(render_reference(sphere, p, plain).ok());
        AttributeExport ax;
        REQUIRE(render_reference(sphere, p, with, nullptr, &ax).ok());
        CHECK(same_fb(plain, with));  // the export changes no byte of the planes
        REQUIRE(ax.width == 131);
        REQUIRE(ax.height == 97);
        REQUIRE(ax.values.size() == std::size_t(131 * 97 * AttributeExport::kChannels));
        int covered = 0, bad_sample = 0, bad_nan = 0, bad_deriv = 0, checked = 0;
        for (std::size_t i = 0; i < with.triangle_id.size(); ++i) {
            const float* a = &ax.values[i * AttributeExport::kChannels];
            const bool cov = with.triangle_id[i] != kNoIndex;
            covered += cov;
            bad_nan += cov == std::isnan(a[0]);
            if (!cov) continue;
            const std::uint8_t* c = &with.color.data[i * 4];
            const std::uint32_t s = sample_texture(tex, a[0], a[1], p.sampler);
            bad_sample += (s & 0xffffffu) != (std::uint32_t(c[0]) | std::uint32_t(c[1]) << 8 | std::uint32_t(c[2]) << 16);
            // Derivatives against a central difference of the same triangle's values one pixel apart (the
            // image row index grows downward, window y upward).
            const std::size_t x = i % 131;
            if (x == 0 || x + 1 == 131) continue;
            if (with.triangle_id[i - 1] != with.triangle_id[i] || with.triangle_id[i + 1] != with.triangle_id[i]) continue;
            for (int j = 0; j < 2; ++j) {
                const double fd = 0.5 * (double(ax.values[(i + 1) * 15 + std::size_t(j)]) - double(ax.values[(i - 1) * 15 + std::size_t(j)]));
                const double d = a[5 + j];
                ++checked;
                // 5e-3: the central difference's own error where u curves fastest (towards the silhouette).
                bad_deriv += std::fabs(fd - d) > 5e-3 * std::fabs(d) + 1e-6;
            }
        }
        CHECK(covered > 4000);
        CHECK(bad_nan == 0);
        CHECK(bad_sample == 0);
        CHECK(checked > 5000);
        CHECK(bad_deriv == 0);
        // The file form round-trips bit for bit (NaN included).
        auto back = decode_attributes(encode_attributes(ax));
        REQUIRE(back.ok());
        CHECK(back->width == 131);
        CHECK(std::memcmp(back->values.data(), ax.values.data(), ax.values.size() * 4) == 0);
    }
    CHECK(!decode_attributes(std::vector<std::uint8_t>{'x'}).ok());
}
