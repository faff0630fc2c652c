// The GPU features ports differ in (SPEC.md §5.11 mipmaps and LOD, §5.12 sRGB, §5.13 alpha blending): the
// mip chain's exact bytes, the fixed tables against their formulas, the LOD's level selection, golden renders
// of a receding floor, blending order, and the fast path (every SIMD cap, 1 and 3 threads) against the
// independent reference path byte for byte on each feature.
#include "facetex/camera.hpp"
#include "facetex/raster.hpp"
#include "facetex/shapes.hpp"

#include "../src/cli/scene_words.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace facetex;

namespace {

using test::same_fb;

// The reference render of the draws (in order, into one framebuffer), required equal to the fast path at every
// SIMD cap and 1 and 3 threads.
struct DrawSpec {
    const Mesh* mesh;
    RenderParams params;
};
Framebuffer checked(const std::vector<DrawSpec>& draws, int W, int H, Rgba8 bg) {
    Framebuffer ref(W, H, bg);
    for (const DrawSpec& d : draws) REQUIRE(render_reference(*d.mesh, d.params, ref).ok());
    for (const char* level : {"scalar", "sse2", "avx2"}) {
        ::setenv("FACETEX_SIMD", level, 1);
        for (int threads : {1, 3}) {
            Framebuffer fb(W, H, bg);
            for (DrawSpec d : draws) {
                d.params.threads = threads;
                REQUIRE(render(*d.mesh, d.params, fb).ok());
            }
            INFO("level " << level << " threads " << threads);
            CHECK(same_fb(fb, ref));
        }
    }
    ::unsetenv("FACETEX_SIMD");
    return ref;
}

// A 37×23 texture with every channel different and alpha varying (an odd size on both axes).
Texture odd_texture() {
    Texture t;
    t.width = 37;
    t.height = 23;
    for (int j = 0; j < 23; ++j)
        for (int i = 0; i < 37; ++i) {
            const std::uint32_t r = std::uint32_t((i * 7 + j * 3) % 256), g = std::uint32_t((i * i + 5 * j) % 256);
            const std::uint32_t b = std::uint32_t((255 - i * 6) & 255), a = std::uint32_t(128 + ((i + j) % 2) * 127);
            t.texels.push_back(r | (g << 8) | (b << 16) | (a << 24));
        }
    return t;
}

std::uint32_t ch(std::uint32_t c, int k) { return (c >> (8 * k)) & 255u; }

// The floor of the golden cases: a 40 × 200 quad receding from the camera, texcoords ×(10, 50).
Mesh receding_floor() {
    Mesh floor = make_quad({-20, 0, 10}, {40, 0, 0}, {0, 0, -200});
    for (glm::vec3& t : floor.texcoords) {
        t.x *= 10.0f;
        t.y *= 50.0f;
    }
    return floor;
}

}  // namespace

TEST_CASE("mip chain: the 2x2 box levels of a 37x23 texture byte for byte - golden hash", "[raster][mip]") {
    const Texture t = odd_texture();
    const std::vector<Texture> lv = make_mip_chain(t);
    REQUIRE(lv.size() == 5);  // q = floor(log2 37) = 5
    const int sizes[5][2] = {{18, 11}, {9, 5}, {4, 2}, {2, 1}, {1, 1}};
    for (int d = 0; d < 5; ++d) {
        CHECK(lv[std::size_t(d)].width == sizes[d][0]);
        CHECK(lv[std::size_t(d)].height == sizes[d][1]);
    }
    // Level 1 texel (17, 10) reads level-0 columns 34, 35 and rows 20, 21 (column 36 and row 22 are never read).
    const auto at0 = [&](int i, int j) { return t.texels[std::size_t(j) * 37 + std::size_t(i)]; };
    for (int k = 0; k < 4; ++k) {
        const std::uint32_t sum = ch(at0(34, 20), k) + ch(at0(35, 20), k) + ch(at0(34, 21), k) + ch(at0(35, 21), k);
        CHECK(ch(lv[0].texels[10 * 18 + 17], k) == (sum + 2) / 4);
    }
    // Level 4 (2×1) to level 5 (1×1): the row index is clamped (H = 1), so each texel counts twice.
    for (int k = 0; k < 4; ++k) {
        const std::uint32_t sum = 2 * ch(lv[3].texels[0], k) + 2 * ch(lv[3].texels[1], k);
        CHECK(ch(lv[4].texels[0], k) == (sum + 2) / 4);
    }
    std::vector<std::uint32_t> all;
    for (const Texture& l : lv) all.insert(all.end(), l.texels.begin(), l.texels.end());
    CHECK(test::check_reference_bytes("raster/mip_chain_37x23", int(all.size()), 1, 4, all.data(), all.size() * 4,
                                      "make_mip_chain of the 37x23 test texture (r=(7i+3j)%256, g=(i*i+5j)%256, "
                                      "b=(255-6i)&255, a=128+127*((i+j)%2)): levels 1..5 concatenated, RGBA") == "");
}

TEST_CASE("LOD: floor(128 log2 x) from the exponent and the threshold table", "[raster][mip]") {
    const std::uint32_t* t = lod_log2_thresholds();
    CHECK(t[0] == 8388608u);
    for (int i = 1; i < 128; ++i) {
        // t[i] = ceil(2^23 · 2^(i/128)): the smallest integer at or above it (long double is exact enough here:
        // the nearest tie is 2e-5 away).
        const long double x = std::ldexp(std::pow(2.0L, (long double)i / 128.0L), 23);
        CHECK((long double)t[i] >= x);
        CHECK((long double)t[i] - 1.0L < x);
    }
    for (int e = -140; e <= 127; e += 7) CHECK(lod_log2_fixed(std::ldexp(1.0f, e)) == 128 * e);
    CHECK(lod_log2_fixed(0.0f) == -32768);
    CHECK(lod_log2_fixed(-1.0f) == -32768);
    CHECK(lod_log2_fixed(std::nanf("")) == -32768);
    CHECK(lod_log2_fixed(INFINITY) == 16384);
    std::uint32_t s = 12345;
    for (int n = 0; n < 2000; ++n) {
        s = s * 1664525u + 1013904223u;
        const float x = std::ldexp(1.0f + float(s >> 9) / 8388608.0f, int(s % 60) - 30);
        const double l = 128.0 * std::log2(double(x));
        if (std::fabs(l - std::round(l)) < 1e-6) continue;  // too close to a boundary for the double check
        CHECK(lod_log2_fixed(x) == std::int32_t(std::floor(l)));
    }
}

TEST_CASE("sRGB: the decode table and the encode thresholds against the formulas", "[raster][srgb]") {
    auto eotf = [](long double s) { return s <= 0.04045L ? s / 12.92L : std::pow((s + 0.055L) / 1.055L, 2.4L); };
    const std::uint32_t* dec = srgb_decode16_table();
    CHECK(dec[0] == 0u);
    CHECK(dec[255] == 65535u);
    CHECK(dec[1] == 20u);
    CHECK(dec[128] == 14146u);
    for (int c = 0; c < 256; ++c) {
        const long double x = 65535.0L * eotf((long double)c / 255.0L);
        CHECK(std::fabs((long double)dec[c] - x) < 0.5L);
        CHECK(srgb_encode16(dec[c]) == std::uint32_t(c));  // decode then encode is the identity
    }
    // Encode is the nearest 8-bit sRGB value: x lies between the decoded midpoints of its code.
    for (std::uint32_t x = 0; x <= 65535; x += 3) {
        const std::uint32_t c = srgb_encode16(x);
        const long double lo = c == 0 ? -1.0L : 65535.0L * eotf(((long double)c - 0.5L) / 255.0L);
        const long double hi = c == 255 ? 1e9L : 65535.0L * eotf(((long double)c + 0.5L) / 255.0L);
        INFO("x " << x << " -> " << c);
        CHECK((long double)x >= lo);
        CHECK((long double)x < hi);
    }
    CHECK(srgb_encode16(65535) == 255u);
    CHECK(srgb_encode16(128 * 257) == 188u);  // linear 0.502 → sRGB 0.737
}

TEST_CASE("mipmaps: a receding floor in every mip filter - golden and fast == reference", "[raster][mip][golden]") {
    const Texture checker =
        make_texture(make_checkerboard(64, 32, 4, Rgba8{240, 200, 40, 255}, Rgba8{30, 60, 170, 255}).view());
    const Mesh floor = receding_floor();
    const Camera c = make_camera({0.3, 1.0, 2.0}, {0.0, 0.1, -3.0}, {0.0, 1.0, 0.0}, 50.0, 0.5, 250.0, 97, 61);
    RenderParams p;
    p.view = c.view;
    p.proj = c.proj;
    p.texture = &checker;
    const Framebuffer plain = checked({{&floor, p}}, 97, 61, Rgba8{0, 0, 0, 255});
    struct Mode {
        const char* name;
        Filter f;
        MipFilter m;
        float bias;
    };
    const Mode modes[] = {{"trilinear", Filter::bilinear, MipFilter::linear, 0.0f},
                          {"nearest_mipmap_nearest", Filter::nearest, MipFilter::nearest, 0.0f},
                          {"linear_mipmap_nearest", Filter::bilinear, MipFilter::nearest, 0.0f},
                          {"nearest_mipmap_linear", Filter::nearest, MipFilter::linear, 0.0f},
                          {"trilinear_bias_1.5", Filter::bilinear, MipFilter::linear, 1.5f}};
    std::vector<std::vector<std::uint8_t>> seen;
    for (const Mode& m : modes) {
        RenderParams q = p;
        q.sampler.filter = m.f;
        q.sampler.mip = m.m;
        q.sampler.lod_bias = m.bias;
        INFO(m.name);
        const Framebuffer fb = checked({{&floor, q}}, 97, 61, Rgba8{0, 0, 0, 255});
        CHECK(fb.triangle_id == plain.triangle_id);  // coverage and depth do not depend on the sampler
        CHECK(fb.color.data != plain.color.data);
        for (const auto& s : seen) CHECK(s != fb.color.data);
        seen.push_back(fb.color.data);
        CHECK(test::check_reference(std::string("raster/floor_mip_") + m.name, fb.color,
                                    std::string("40x200 floor quad, uv x(10,50), 64x32 checker cell 4, eye (0.3,1,2) "
                                                "target (0,0.1,-3) fov 50 near 0.5 far 250, 97x61, --filter ") +
                                        m.name + ", background 0,0,0,255") == "");
    }
    // The mip levels given by the caller are used as given (a port uploads them); they must have the sizes.
    const std::vector<Texture> lv = make_mip_chain(checker);
    RenderParams q = p;
    q.sampler.mip = MipFilter::linear;
    q.mip_levels = &lv;
    Framebuffer given(97, 61, Rgba8{0, 0, 0, 255});
    REQUIRE(render(floor, q, given).ok());
    CHECK(given.color.data == seen[0]);
    std::vector<Texture> bad = lv;
    bad.pop_back();
    q.mip_levels = &bad;
    const Status st = render(floor, q, given);
    REQUIRE_FALSE(st.ok());
    CHECK(st.error().message == "level 6 must be 1x1 texels (make_mip_chain's sizes)");
    // max_lod 0 is level 0 only: the bilinear bytes; min_lod 20 is the 1×1 level everywhere.
    q.mip_levels = nullptr;
    q.sampler.max_lod = 0.0f;
    CHECK(checked({{&floor, q}}, 97, 61, Rgba8{0, 0, 0, 255}).color.data == plain.color.data);
    q.sampler.max_lod = 1000.0f;
    q.sampler.min_lod = 20.0f;
    const Framebuffer top = checked({{&floor, q}}, 97, 61, Rgba8{0, 0, 0, 255});
    const std::uint32_t c1 = lv.back().texels[0];
    for (std::size_t i = 0; i < top.triangle_id.size(); ++i)
        if (top.triangle_id[i] != kNoIndex)
            for (int k = 0; k < 3; ++k) REQUIRE(top.color.data[4 * i + std::size_t(k)] == ch(c1, k));
}

TEST_CASE("sRGB: decoded textures and an encoded target - fast == reference", "[raster][srgb]") {
    const Texture grad = make_texture(make_gradient_texture(23, 9).view());
    // Identity view and projection: the quad's positions are NDC; texcoords 0..1 magnify the 23×9 texture.
    const Mesh quad = make_quad({-0.93f, -0.8f, 0.0f}, {1.85f, 0.07f, 0.0f}, {0.02f, 1.7f, 0.0f});
    RenderParams p;
    p.texture = &grad;
    const Framebuffer plain = checked({{&quad, p}}, 64, 32, Rgba8{9, 8, 7, 255});
    for (int mode = 1; mode < 4; ++mode) {
        RenderParams q = p;
        q.srgb_texture = mode & 1;
        q.srgb_target = mode & 2;
        INFO("mode " << mode);
        const Framebuffer fb = checked({{&quad, q}}, 64, 32, Rgba8{9, 8, 7, 255});
        CHECK(fb.color.data != plain.color.data);
        CHECK(fb.color.data[std::size_t(0)] == 9);  // the background is stored bytes, not encoded
    }
    // Nearest on both: decode, no filter, encode is the identity (E(D[c]) = c), so the bytes are the plain ones.
    RenderParams n = p;
    n.sampler.filter = Filter::nearest;
    const Framebuffer plain_nearest = checked({{&quad, n}}, 64, 32, Rgba8{9, 8, 7, 255});
    n.srgb_texture = n.srgb_target = true;
    CHECK(checked({{&quad, n}}, 64, 32, Rgba8{9, 8, 7, 255}).color.data == plain_nearest.color.data);
    // A flat colour on an sRGB target is linear and encoded: 128 → 188; alpha is never encoded.
    RenderParams f;
    f.shade = Shade::flat;
    f.flat_color = Rgba8{128, 0, 255, 255};
    f.srgb_target = true;
    const Framebuffer fb = checked({{&quad, f}}, 64, 32, Rgba8{0, 0, 0, 0});
    const std::size_t mid = (std::size_t(31 - 16) * 64 + 30) * 4;
    CHECK(int(fb.color.data[mid]) == 188);
    CHECK(int(fb.color.data[mid + 1]) == 0);
    CHECK(int(fb.color.data[mid + 2]) == 255);
    CHECK(int(fb.color.data[mid + 3]) == 255);
}

TEST_CASE("blending: two overlapping draws in both orders - stated rounding - fast == reference - golden hash", "[raster][blend]") {
    const Mesh a = test::window_mesh({{3, 2}, {40, 2}, {40, 25}, {3, 25}}, {{0, 1, 2}, {0, 2, 3}}, 64, 32, 0.5f);
    const Mesh b = test::window_mesh({{20, 9}, {59, 9}, {59, 30}, {20, 30}}, {{0, 1, 2}, {0, 2, 3}}, 64, 32, 0.25f);
    RenderParams pa, pb;
    pa.shade = pb.shade = Shade::flat;
    pa.blend = pb.blend = Blend::alpha;
    pa.depth_func = pb.depth_func = DepthFunc::always;  // transparent surfaces: every fragment blends
    pa.flat_color = Rgba8{250, 10, 100, 100};
    pb.flat_color = Rgba8{20, 200, 60, 180};
    const Rgba8 bg{30, 40, 50, 255};
    const Framebuffer ab = checked({{&a, pa}, {&b, pb}}, 64, 32, bg);
    const Framebuffer ba = checked({{&b, pb}, {&a, pa}}, 64, 32, bg);
    CHECK(ab.color.data != ba.color.data);
    auto px = [](const Framebuffer& fb, int x, int y) { return &fb.color.data[(std::size_t(31 - y) * 64 + std::size_t(x)) * 4]; };
    auto over = [](int s, int d, int al) { return (s * al + d * (255 - al) + 127) / 255; };
    // Only A at (5, 5); both at (30, 15); only B at (50, 28).
    const int bgc[4] = {30, 40, 50, 255};
    const int ca[4] = {250, 10, 100, 100}, cb[4] = {20, 200, 60, 180};
    for (int k = 0; k < 4; ++k) {
        CHECK(int(px(ab, 5, 5)[k]) == over(ca[k], bgc[k], 100));
        CHECK(int(px(ab, 50, 28)[k]) == over(cb[k], bgc[k], 180));
        CHECK(int(px(ab, 30, 15)[k]) == over(cb[k], over(ca[k], bgc[k], 100), 180));
        CHECK(int(px(ba, 30, 15)[k]) == over(ca[k], over(cb[k], bgc[k], 180), 100));
    }
    CHECK(std::memcmp(px(ba, 30, 15), px(ab, 30, 15), 4) != 0);
    // On an sRGB target the destination is decoded, blended at 16 bits, encoded.
    pa.srgb_target = pb.srgb_target = true;
    const Framebuffer s = checked({{&a, pa}, {&b, pb}}, 64, 32, bg);
    const std::uint32_t d = srgb_decode16(30), sc = 250u * 257u, al = 100u * 257u;
    CHECK(std::uint32_t(px(s, 5, 5)[0]) == srgb_encode16((sc * al + d * (65535u - al) + 32767u) / 65535u));
    // Textured blending takes the texture's alpha; trilinear + sRGB + blend together.
    const Texture t = odd_texture();
    const Mesh floor = receding_floor();
    const Camera c = make_camera({0.3, 1.0, 2.0}, {0.0, 0.1, -3.0}, {0.0, 1.0, 0.0}, 50.0, 0.5, 250.0, 45, 31);
    RenderParams pt;
    pt.view = c.view;
    pt.proj = c.proj;
    pt.texture = &t;
    pt.sampler.mip = MipFilter::linear;
    pt.blend = Blend::alpha;
    pt.srgb_texture = true;
    pt.srgb_target = true;
    pt.shade = Shade::lambert;
    pt.light_dir = glm::vec3(0.3f, 1.0f, 0.2f);
    const Framebuffer all = checked({{&floor, pt}}, 45, 31, Rgba8{200, 10, 20, 77});
    CHECK(test::check_reference("raster/floor_trilinear_srgb_blend_lambert", all.color,
                                "as raster/floor_mip_trilinear with the 37x23 test texture (raster/mip_chain_37x23), "
                                "45x31, lambert light (0.3,1,0.2), --srgb both --blend alpha, background "
                                "200,10,20,77") == "");
}

TEST_CASE("scene words: filter - srgb - blend - LOD words and their errors", "[raster][cli]") {
    auto apply = [](cli::SceneWords w, RenderParams& rp) { return cli::apply_scene_words(w, rp); };
    RenderParams rp;
    cli::SceneWords w;
    w.filter = "trilinear";
    w.srgb = "both";
    w.blend = "alpha";
    w.lod_bias = "-0.75";
    w.min_lod = "0.5";
    w.max_lod = "3.25";
    REQUIRE(apply(w, rp).ok());
    CHECK(rp.sampler.filter == Filter::bilinear);
    CHECK(rp.sampler.mip == MipFilter::linear);
    CHECK(rp.srgb_texture);
    CHECK(rp.srgb_target);
    CHECK(rp.blend == Blend::alpha);
    CHECK(rp.sampler.lod_bias == -0.75f);
    CHECK(rp.sampler.min_lod == 0.5f);
    CHECK(rp.sampler.max_lod == 3.25f);
    const struct {
        const char* word;
        Filter f;
        MipFilter m;
    } filters[] = {{"nearest", Filter::nearest, MipFilter::none},
                   {"bilinear", Filter::bilinear, MipFilter::none},
                   {"nearest-mipmap-nearest", Filter::nearest, MipFilter::nearest},
                   {"linear-mipmap-nearest", Filter::bilinear, MipFilter::nearest},
                   {"nearest-mipmap-linear", Filter::nearest, MipFilter::linear},
                   {"linear-mipmap-linear", Filter::bilinear, MipFilter::linear}};
    for (const auto& f : filters) {
        cli::SceneWords v;
        v.filter = f.word;
        REQUIRE(apply(v, rp).ok());
        CHECK(rp.sampler.filter == f.f);
        CHECK(rp.sampler.mip == f.m);
        CHECK_FALSE(rp.srgb_texture);
        CHECK(rp.blend == Blend::none);
    }
    cli::SceneWords bad;
    bad.srgb = "linear";
    CHECK(apply(bad, rp).error().file == "--srgb");
    CHECK(apply(bad, rp).error().message == "expected none, texture, target or both");
    bad = cli::SceneWords{};
    bad.blend = "add";
    CHECK(apply(bad, rp).error().file == "--blend");
    for (const char* b : {"17", "x", "", "1e", "nan"}) {
        bad = cli::SceneWords{};
        bad.lod_bias = b;
        CHECK(apply(bad, rp).error().message == "expected a number of levels in [-16, 16]");
    }
    bad = cli::SceneWords{};
    bad.min_lod = "2";
    bad.max_lod = "1";
    CHECK(apply(bad, rp).error().file == "--max-lod");
    bad = cli::SceneWords{};
    bad.filter = "anisotropic";
    CHECK(apply(bad, rp).error().file == "--filter");
}
