// The bake's photo kernels (SPEC.md §6.5), footprint weights and view registration (§6.18).
#include "../src/texture/photo_kernel.hpp"
#include "../src/texture/register.hpp"
#include "../src/texture/bake_internal.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/texture_job.hpp"
#include "facetex/raster.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace facetex;
using namespace facetex::bake;

TEST_CASE("photo kernels: fixed-point weights at phases 0 1/4 1/2 and every row sums to one", "[texture]") {
    const KernelTable& cr = kernel_table(PhotoKernel::bicubic);
    REQUIRE(cr.taps == 4);
    REQUIRE(cr.first == -1);
    CHECK(std::vector<int>(cr.row(0), cr.row(0) + 4) == std::vector<int>{0, 16384, 0, 0});
    // Catmull-Rom at t = 1/4: K(1.25), K(0.25), K(0.75), K(1.75) = −0.0703125, 0.8671875, 0.2265625, −0.0234375.
    CHECK(std::vector<int>(cr.row(64), cr.row(64) + 4) == std::vector<int>{-1152, 14208, 3712, -384});
    CHECK(std::vector<int>(cr.row(128), cr.row(128) + 4) == std::vector<int>{-1024, 9216, 9216, -1024});
    const KernelTable& l3 = kernel_table(PhotoKernel::lanczos3);
    REQUIRE(l3.taps == 6);
    REQUIRE(l3.first == -2);
    CHECK(std::vector<int>(l3.row(0), l3.row(0) + 6) == std::vector<int>{0, 0, 16384, 0, 0, 0});
    // Lanczos-3 at t = 1/2: L(2.5), L(1.5), L(0.5) = 0.02432, −0.13509, 0.60793 over their sum 0.99431.
    CHECK(std::vector<int>(l3.row(128), l3.row(128) + 6) == std::vector<int>{401, -2226, 10017, 10017, -2226, 401});
    for (const KernelTable* t : {&cr, &l3})
        for (int f = 0; f < 256; ++f) {
            int sum = 0;
            for (int j = 0; j < t->taps; ++j) sum += t->row(f)[j];
            INFO("phase " << f);
            CHECK(sum == kKernelOne);
        }
    // Mirror symmetry: phase f's weights reversed are phase 256 − f's, shifted by one tap.
    for (int f = 1; f < 256; ++f)
        for (int j = 0; j < 3; ++j) CHECK(cr.row(f)[j + 1] == cr.row(256 - f)[2 - j]);
}

TEST_CASE("photo kernels: the SSE2 sum equals the reference loops everywhere on an odd photo", "[texture]") {
    // 13 × 7 photo of pseudo-random bytes (alpha too: the fast path loads it and must ignore it); points on a
    // 1/37-pixel lattice from 2 pixels outside to 2 pixels past every edge, so every phase class, every clamped
    // row and column and both paths are met.
    Image img(13, 7, 4);
    std::uint32_t h = 12345u;
    for (std::uint8_t& b : img.data) {
        h = h * 1664525u + 1013904223u;
        b = static_cast<std::uint8_t>(h >> 24);
    }
    const Texture t = make_texture(img.view());
    for (PhotoKernel k : {PhotoKernel::bicubic, PhotoKernel::lanczos3}) {
        const KernelTable& kt = kernel_table(k);
        int n = 0;
        for (int j = -74; j <= 7 * 37 + 74; ++j)
            for (int i = -74; i <= 13 * 37 + 74; ++i) {
                const double px = static_cast<double>(i) / 37.0, py = static_cast<double>(j) / 37.0;
                std::int64_t a[3], b[3];
                kernel_sum_q28(t, kt, px, py, a);
                kernel_sum_q28_reference(t, kt, px, py, b);
                if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) {
                    INFO("kernel " << int(k) << " at " << px << ", " << py);
                    CHECK(a[0] == b[0]);
                    CHECK(a[1] == b[1]);
                    CHECK(a[2] == b[2]);
                    if (++n > 5) return;
                }
            }
        CHECK(n == 0);
    }
}

TEST_CASE("photo kernels: a ramp is reproduced exactly and a step is clamped to 0..255", "[texture]") {
    // 7 × 5 photo: R = 20·x + 3, G = 10·y, B = 255 at x ≥ 4 else 0 (a step).
    Image img(7, 5, 3);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            std::uint8_t* p = img.data.data() + (static_cast<std::size_t>(y) * 7 + x) * 3;
            p[0] = static_cast<std::uint8_t>(20 * x + 3);
            p[1] = static_cast<std::uint8_t>(10 * y);
            p[2] = x >= 4 ? 255 : 0;
        }
    const Texture t = make_texture(img.view());
    std::int64_t q[3];
    // (3.75, 2.25): pixel centres at i + 0.5, so x = 3.25 pixels past centre 0: R = 20·3.25 + 3 = 68 exactly
    // (Catmull-Rom reproduces linear functions); y = 1.75: G = 17.5 → 18 after rounding half up.
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), 3.75, 2.25, q);
    CHECK(q[0] == std::int64_t(68) << 28);
    CHECK(q[1] == std::int64_t(35) << 27);
    CHECK(q28_to_byte(q[1]) == 18);
    // The step (0 up to pixel 3, 255 from pixel 4): px 3.75 is 1/4 past centre 3, taps 2..5 weigh
    // −1152, 14208, 3712, −384: Σ = 255·(3712 − 384); px 4.25 is 3/4 past it: 255·(14208 − 1152).
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), 3.75, 2.5, q);
    CHECK(q[2] == std::int64_t(255) * 3328 * 16384);
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), 4.25, 2.5, q);
    CHECK(q[2] == std::int64_t(255) * 13056 * 16384);
    // Beyond the step the sum exceeds 255 and is clamped; before it, below 0 and clamped.
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), 5.25, 2.5, q);
    CHECK(q[2] > std::int64_t(255) << 28);
    CHECK(q28_to_byte(q[2]) == 255);
    kernel_sum_q28(t, kernel_table(PhotoKernel::bicubic), 2.75, 2.5, q);
    CHECK(q[2] == std::int64_t(255) * -384 * 16384);
    CHECK(q28_to_byte(q[2]) == 0);
    CHECK(q28_to_byte(-5) == 0);
    CHECK(q28_to_byte((std::int64_t(1) << 27) - 1) == 0);
    CHECK(q28_to_byte(std::int64_t(1) << 27) == 1);
}

TEST_CASE("footprint weight: projected texel area grows with cos and focal length and falls with distance", "[texture]") {
    const double a = projected_texel_area(0.8, 1e6, 2.0, 1.9, false);
    CHECK(projected_texel_area(0.9, 1e6, 2.0, 1.9, false) > a);
    CHECK(projected_texel_area(0.8, 2e6, 2.0, 1.9, false) > a);
    CHECK(projected_texel_area(0.8, 1e6, 2.2, 2.09, false) < a);
    // Off axis at the same distance the ray meets the image plane obliquely: dA·cos·f²·|e|/z³ grows.
    CHECK(projected_texel_area(0.8, 1e6, 2.0, 1.8, false) > a);
    CHECK(projected_texel_area(0.8, 1e6, 2.0, 1.9, true) == 0.8 * 1e6);
}

namespace {

// A smooth 8-bit pattern f(x, y) (sum of three sinusoids) sampled at pixel centres shifted by (sx, sy), times g.
Image pattern(int W, int H, double sx, double sy, double g) {
    Image img(W, H, 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double u = x + 0.5 + sx, v = y + 0.5 + sy;
            const double f = 128.0 + 50.0 * std::sin(0.31 * u + 0.17 * v) + 30.0 * std::cos(0.23 * v - 0.11 * u) +
                             20.0 * std::sin(0.41 * (u + v));
            for (int c = 0; c < 3; ++c) {
                const double val = g * (f * (1.0 - 0.1 * c) + 10.0 * c);
                img.data[(static_cast<std::size_t>(y) * W + x) * 3 + c] =
                    static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, std::floor(val + 0.5))));
            }
        }
    return img;
}

}  // namespace

TEST_CASE("registration recovers a known sub-pixel shift on a synthetic pair of odd size", "[texture]") {
    const int W = 97, H = 83;
    // View 1 sees f shifted by (0.37, -0.61) and at gain 0.9: reading it at p + d matches view 0 for
    // d = (-0.37, +0.61).
    const Texture ref = make_texture(pattern(W, H, 0.0, 0.0, 1.0).view());
    const Texture mov = make_texture(pattern(W, H, 0.37, -0.61, 0.9).view());
    std::vector<RegHit> hits;
    for (int y = 6; y < H - 6; y += 2)
        for (int x = 6; x < W - 6; x += 2) {
            const double px = x + 0.3, py = y + 0.7;
            hits.push_back(RegHit{px, py, 60000});
            hits.push_back(RegHit{px, py, 50000});
        }
    const std::vector<ViewFlow> flows = register_views({&ref, &mov}, hits, 0);
    REQUIRE(flows.size() == 2);
    CHECK(flows[0].identity());
    CHECK(flows[1].points == hits.size() / 2);
    INFO("a = " << flows[1].a[0] << " " << flows[1].a[1] << " " << flows[1].a[2] << " " << flows[1].a[3] << " "
                << flows[1].a[4] << " " << flows[1].a[5] << " rms " << flows[1].rms_before << " -> " << flows[1].rms_after);
    CHECK(std::fabs(flows[1].a[0] + 0.37) < 0.02);
    CHECK(std::fabs(flows[1].a[3] - 0.61) < 0.02);
    for (int j : {1, 2, 4, 5}) CHECK(std::fabs(flows[1].a[static_cast<std::size_t>(j)]) < 0.02);
    CHECK(flows[1].rms_after < 0.5 * flows[1].rms_before);
    // Too few overlap points (< 256): no registration.
    hits.resize(2 * 200);
    CHECK(register_views({&ref, &mov}, hits, 0)[1].identity());
    // Same inputs, same bytes of the flow.
    const std::vector<ViewFlow> again = register_views({&ref, &mov}, std::vector<RegHit>(hits), 0);
    CHECK(again[1].a == register_views({&ref, &mov}, hits, 0)[1].a);
}

TEST_CASE("the kernel registration and footprint options round-trip through the job record", "[texture]") {
    TextureJob j;
    j.mesh_path = "/m.obj";
    j.view_names = {"left", "front"};
    j.photo_paths = {"/l.png", "/f.png"};
    j.cameras_path = "/c.json";
    CHECK(j.bake.kernel == PhotoKernel::bicubic);
    CHECK(j.bake.registration == ViewRegistration::none);
    CHECK_FALSE(j.bake.footprint_weight);
    j.bake.kernel = PhotoKernel::lanczos3;
    j.bake.registration = ViewRegistration::automatic;
    j.bake.footprint_weight = true;
    const std::string a = texture_job_to_json(j).dump();
    CHECK(a.find("\"lanczos3\"") != std::string::npos);
    auto doc = parse_json(a);
    REQUIRE(doc);
    auto back = texture_job_from_json(*doc, "r.json");
    INFO((back ? std::string() : back.error().to_string()));
    REQUIRE(back);
    CHECK(texture_job_to_json(*back).dump() == a);
    CHECK(back->bake.kernel == PhotoKernel::lanczos3);
    CHECK(back->bake.registration == ViewRegistration::automatic);
    CHECK(back->bake.footprint_weight);
}
