// Multi-band blending and gains: streaming == reference, exactness properties, order and thread independence,
// gain recovery, OpenCV GainCompensator agreement, errors.
#include "test_support.hpp"

#include "facetex/blend.hpp"
#include "facetex/io.hpp"
#include "facetex/pyramid.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#ifdef FACETEX_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/stitching/detail/exposure_compensate.hpp>
#endif

using namespace facetex;

namespace {

struct Rng {
    std::uint32_t s;
    explicit Rng(std::uint32_t seed) : s(seed * 2654435761u + 7u) {}
    std::uint32_t next() {
        s = s * 1664525u + 1013904223u;
        return s >> 8;
    }
    int range(int n) { return static_cast<int>(next() % static_cast<std::uint32_t>(n)); }
};

Image noise(int w, int h, int c, std::uint32_t seed) {
    Image img(w, h, c);
    Rng r(seed);
    for (auto& v : img.data) v = static_cast<std::uint8_t>(r.range(256));
    return img;
}

// A smooth-ish picture (so that blends are meaningful) with a little noise.
Image picture(int w, int h, int c, std::uint32_t seed) {
    Image img(w, h, c);
    Rng r(seed);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.pixel(x, y)[k] = static_cast<std::uint8_t>((x * (3 + k) + y * (5 - k) + r.range(24)) % 256);
    return img;
}

// Soft mask: a random mix of 0, 255 and ramps.
Image random_mask(int w, int h, std::uint32_t seed) {
    Image m(w, h, 1);
    Rng r(seed);
    const int mode = r.range(3);
    const int cx = r.range(std::max(1, w)), cy = r.range(std::max(1, h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int v = 0;
            if (mode == 0) v = r.range(4) == 0 ? 0 : r.range(256);
            if (mode == 1) v = std::clamp(128 + (x - cx) * 9 + (y - cy) * 3, 0, 255);
            if (mode == 2) v = (x + y) % 7 == 0 ? 0 : 255;
            m.pixel(x, y)[0] = static_cast<std::uint8_t>(v);
        }
    return m;
}

BlendLayer layer(const Image& img, const Image& mask, int x = 0, int y = 0) {
    BlendLayer l;
    l.image = img.view();
    l.mask8 = mask.view();
    l.x = x;
    l.y = y;
    return l;
}

bool same(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels && a.data == b.data;
}

}  // namespace

TEST_CASE("default_blend_levels", "[blend]") {
    CHECK(default_blend_levels(1, 1) == 1);
    CHECK(default_blend_levels(16, 100) == 1);
    CHECK(default_blend_levels(17, 17) == 2);
    CHECK(default_blend_levels(37, 23) == 2);
    CHECK(default_blend_levels(2048, 2048) == 8);
    CHECK(default_blend_levels(5120, 2048) == 8);
}

TEST_CASE("gains: quantisation and application - a manual gain of 1.0 is the identity", "[blend][gain]") {
    CHECK(quantize_gain(1.0) == 65536u);
    CHECK(quantize_gain(0.5) == 32768u);
    CHECK(quantize_gain(-3.0) == 0u);
    CHECK(quantize_gain(100.0) == 16u * 65536u);
    CHECK(quantize_gain(1.0 / 65536.0 * 0.5) == 1u);  // 0.5 rounds up
    for (int v = 0; v < 256; ++v) REQUIRE(apply_gain(static_cast<std::uint8_t>(v), 65536u) == v);
    CHECK(apply_gain(100, quantize_gain(1.2)) == 120);
    CHECK(apply_gain(250, quantize_gain(1.2)) == 255);
    CHECK(apply_gain(101, 32768u) == 51);  // 50.5 rounds half up
    const Image img = noise(7, 5, 4, 3);
    LayerGain g;
    CHECK(same(apply_gains(img.view(), g), img));
    g.q = {quantize_gain(0.5), quantize_gain(1.0), quantize_gain(2.0), quantize_gain(0.0)};
    const Image out = apply_gains(img.view(), g);
    for (std::size_t i = 0; i < img.data.size(); i += 4) {
        CHECK(out.data[i] == apply_gain(img.data[i], 32768u));
        CHECK(out.data[i + 1] == img.data[i + 1]);
        CHECK(out.data[i + 3] == img.data[i + 3]);  // alpha is never scaled
    }
    // Through the blender: gain 1.0 changes nothing.
    const Image a = picture(37, 23, 3, 1), m = random_mask(37, 23, 2);
    BlendOptions o;
    o.levels = 3;
    auto plain = blend_multiband({layer(a, m)}, o);
    o.gains = {LayerGain{}};
    auto gained = blend_multiband({layer(a, m)}, o);
    REQUIRE((plain && gained));
    CHECK(same(plain->image, gained->image));
}

TEST_CASE("streaming blend equals the reference blend byte for byte", "[blend]") {
    Rng r(2024);
    int cases = 0;
    for (int iter = 0; iter < 60; ++iter) {
        const int cw = 1 + r.range(70), ch = 1 + r.range(50);
        const int cns[4] = {1, 3, 4, 2};
        const int cn = cns[r.range(4)];
        const int n = 1 + r.range(3);
        std::vector<Image> imgs, masks;
        std::vector<ImageU16> masks16;
        std::vector<BlendLayer> layers;
        imgs.reserve(3);
        masks.reserve(3);
        masks16.reserve(3);
        for (int i = 0; i < n; ++i) {
            const int w = 1 + r.range(cw), h = 1 + r.range(ch);
            imgs.push_back(picture(w, h, cn, static_cast<std::uint32_t>(iter * 10 + i)));
            masks.push_back(random_mask(w, h, static_cast<std::uint32_t>(iter * 10 + i + 5)));
            BlendLayer l = layer(imgs.back(), masks.back(), r.range(cw - w + 1), r.range(ch - h + 1));
            if (r.range(3) == 0) {  // 16-bit mask
                ImageU16 m16(w, h, 1);
                for (std::size_t e = 0; e < m16.data.size(); ++e)
                    m16.data[e] = static_cast<std::uint16_t>(masks.back().data[e] * 200 + r.range(200));
                masks16.push_back(std::move(m16));
                l.mask8 = {};
                l.mask16 = masks16.back().view();
            }
            layers.push_back(l);
        }
        BlendOptions o;
        o.canvas_width = cw;
        o.canvas_height = ch;
        o.levels = 1 + r.range(6);
        Image valid;
        if (r.range(3) == 0) {
            valid = random_mask(cw, ch, static_cast<std::uint32_t>(iter + 99));
            o.valid = valid.view();
        }
        if (r.range(2) == 0)
            for (int i = 0; i < n; ++i) {
                LayerGain g;
                for (int c = 0; c < 4; ++c) g.q[static_cast<std::size_t>(c)] = quantize_gain(0.7 + 0.1 * r.range(7));
                o.gains.push_back(g);
            }
        auto fast = blend_multiband(layers, o);
        auto ref = blend_multiband_reference(layers, o);
        REQUIRE((fast && ref));
        INFO("iter " << iter << " canvas " << cw << "x" << ch << "x" << cn << " layers " << n << " levels " << o.levels);
        REQUIRE(same(fast->image, ref->image));
        REQUIRE(same(fast->uncovered, ref->uncovered));
        REQUIRE(fast->uncovered_count == ref->uncovered_count);
        ++cases;
    }
    CHECK(cases == 60);
}

TEST_CASE("one layer with a full mask returns the image exactly", "[blend]") {
    const int sizes[][2] = {{37, 23}, {1, 1}, {2, 5}, {513, 257}};
    for (const auto& sz : sizes)
        for (int c : {1, 3, 4}) {
            if (sz[0] > 100 && c != 3) continue;
            const Image img = noise(sz[0], sz[1], c, static_cast<std::uint32_t>(sz[0] + c));
            const Image full(sz[0], sz[1], 1, 255);
            for (int levels : {0, 1, 2, 4, 9}) {
                BlendOptions o;
                o.levels = levels;
                auto r = blend_multiband({layer(img, full)}, o);
                REQUIRE(r);
                INFO(sz[0] << "x" << sz[1] << "x" << c << " levels " << levels);
                REQUIRE(same(r->image, img));
                CHECK(r->uncovered_count == 0);
                CHECK(std::all_of(r->uncovered.data.begin(), r->uncovered.data.end(), [](std::uint8_t v) { return v == 0; }));
            }
        }
}

TEST_CASE("identical layers with any masks return the image on every covered pixel", "[blend]") {
    const int sizes[][2] = {{37, 23}, {2, 5}, {1, 1}, {513, 257}};
    for (const auto& sz : sizes) {
        const int w = sz[0], h = sz[1];
        const Image img = noise(w, h, 3, 17);
        std::vector<Image> masks;
        for (int i = 0; i < 3; ++i) masks.push_back(random_mask(w, h, static_cast<std::uint32_t>(w + i)));
        // Make some pixels uncovered by every layer.
        for (int x = 0; x < w; x += 3)
            for (auto& m : masks) m.pixel(x, h / 2)[0] = 0;
        std::vector<BlendLayer> layers;
        for (const auto& m : masks) layers.push_back(layer(img, m));
        for (int levels : {1, 3, 6}) {
            BlendOptions o;
            o.levels = levels;
            auto r = blend_multiband(layers, o);
            REQUIRE(r);
            std::uint64_t uncovered = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const bool covered = masks[0].pixel(x, y)[0] || masks[1].pixel(x, y)[0] || masks[2].pixel(x, y)[0];
                    if (!covered) {
                        ++uncovered;
                        REQUIRE(r->uncovered.pixel(x, y)[0] == 255);
                        REQUIRE(r->image.pixel(x, y)[0] == 0);
                        continue;
                    }
                    REQUIRE(r->uncovered.pixel(x, y)[0] == 0);
                    INFO(w << "x" << h << " levels " << levels << " at " << x << "," << y);
                    REQUIRE(std::memcmp(r->image.pixel(x, y), img.pixel(x, y), 3) == 0);
                }
            CHECK(r->uncovered_count == uncovered);
            CHECK(uncovered > 0);
        }
    }
}

TEST_CASE("a hard mask with one level is a hard cut", "[blend]") {
    const Image a = noise(37, 23, 3, 1), b = noise(37, 23, 3, 2);
    Image ma(37, 23, 1), mb(37, 23, 1);
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x) {
            const bool left = x * 23 < y * 37 + 5;  // a slanted cut
            ma.pixel(x, y)[0] = left ? 255 : 0;
            mb.pixel(x, y)[0] = left ? 0 : 255;
        }
    BlendOptions o;
    o.levels = 1;
    auto r = blend_multiband({layer(a, ma), layer(b, mb)}, o);
    REQUIRE(r);
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x)
            REQUIRE(std::memcmp(r->image.pixel(x, y), (ma.pixel(x, y)[0] ? a : b).pixel(x, y), 3) == 0);
    // With more levels the seam is blended: some pixels differ from both sources.
    o.levels = 4;
    auto s = blend_multiband({layer(a, ma), layer(b, mb)}, o);
    REQUIRE(s);
    CHECK_FALSE(same(s->image, r->image));
}

TEST_CASE("blend results do not depend on layer order or thread count", "[blend]") {
    const int w = 131, h = 77;
    std::vector<Image> imgs, masks;
    for (int i = 0; i < 3; ++i) {
        imgs.push_back(picture(w - 20 * i, h - 9 * i, 3, static_cast<std::uint32_t>(i)));
        masks.push_back(random_mask(w - 20 * i, h - 9 * i, static_cast<std::uint32_t>(40 + i)));
    }
    std::vector<BlendLayer> layers;
    for (int i = 0; i < 3; ++i) layers.push_back(layer(imgs[static_cast<std::size_t>(i)], masks[static_cast<std::size_t>(i)], 7 * i, 3 * i));
    BlendOptions o;
    o.canvas_width = w + 5;
    o.canvas_height = h + 2;
    o.levels = 5;
    o.threads = 1;
    auto base = blend_multiband(layers, o);
    REQUIRE(base);
    const int perms[5][3] = {{0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (const auto& p : perms) {
        std::vector<BlendLayer> pl = {layers[static_cast<std::size_t>(p[0])], layers[static_cast<std::size_t>(p[1])],
                                      layers[static_cast<std::size_t>(p[2])]};
        auto r = blend_multiband(pl, o);
        REQUIRE(r);
        CHECK(same(r->image, base->image));
    }
    for (int t : {2, 3, 7}) {
        o.threads = t;
        auto r = blend_multiband(layers, o);
        REQUIRE(r);
        CHECK(same(r->image, base->image));
        CHECK(same(r->uncovered, base->uncovered));
    }
}

TEST_CASE("blend errors name the layer and what was expected", "[blend]") {
    const Image a = noise(8, 6, 3, 1), m(8, 6, 1, 255), bad(7, 6, 1, 255), g1 = noise(8, 6, 1, 2);
    BlendOptions o;
    auto r = blend_multiband({}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "error: blend: no layers (expected at least one image with a mask)");
    r = blend_multiband({layer(a, bad)}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "blend layer 0: error: mask is 7x6x1, expected 8x6x1 (the image size, 1 channel)");
    r = blend_multiband({layer(a, m), layer(g1, m)}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "blend layer 1: error: has 1 channels, layer 0 has 3");
    o.canvas_width = 10;
    o.canvas_height = 6;
    r = blend_multiband({layer(a, m, 3, 0)}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "blend layer 0: error: image 8x6 at (3,0) does not lie inside the 10x6 canvas");
    o.levels = 17;
    r = blend_multiband({layer(a, m)}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "error: blend: levels 17 out of range 1..16");
    o.levels = 2;
    o.gains.resize(2);
    r = blend_multiband({layer(a, m)}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "error: blend: 2 gains given for 1 layers");
    BlendLayer none = layer(a, m);
    none.mask8 = {};
    o.gains.clear();
    r = blend_multiband({none}, o);
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == "blend layer 0: error: needs exactly one weight mask (8-bit or 16-bit)");
}

namespace {
// Three crops 64x64 at x = 0, 48, 96 of one picture at exposures 1.0 / 0.8 / 1.2 (the shared OpenCV set when
// present, else the same construction from our own picture).
struct Crops {
    std::vector<Image> imgs;
    Image full{64, 64, 1, 255};
    std::vector<BlendLayer> layers() const {
        std::vector<BlendLayer> l;
        for (int i = 0; i < 3; ++i) l.push_back(layer(imgs[static_cast<std::size_t>(i)], full, 48 * i, 0));
        return l;
    }
};

Crops synthetic_crops() {
    Crops c;
    const Image base = picture(160, 64, 3, 11);
    const double exposure[3] = {1.0, 0.8, 1.2};
    for (int i = 0; i < 3; ++i) {
        Image img(64, 64, 3);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                for (int k = 0; k < 3; ++k) {
                    // Keep values below 255 / 1.2 so that no exposure clips.
                    const double v = 20.0 + 0.75 * base.pixel(48 * i + x, y)[k];
                    img.pixel(x, y)[k] = static_cast<std::uint8_t>(std::lround(v * exposure[i]));
                }
        c.imgs.push_back(std::move(img));
    }
    return c;
}

std::optional<Crops> shared_crops() {
    auto root = test::shared_data();
    if (!root) return std::nullopt;
    Crops c;
    for (int i = 0; i < 3; ++i) {
        auto bytes = read_file(*root + "/opencv-reference/gain_img" + std::to_string(i) + "_64x64_c3.raw");
        if (!bytes || bytes->size() != 64 * 64 * 3) return std::nullopt;
        Image img(64, 64, 3);
        std::memcpy(img.data.data(), bytes->data(), bytes->size());
        c.imgs.push_back(std::move(img));
    }
    return c;
}
}  // namespace

TEST_CASE("gain solve recovers exposure ratios 1.0/0.8/1.2 within 1%", "[blend][gain]") {
    std::vector<Crops> sets = {synthetic_crops()};
    if (auto s = shared_crops()) sets.push_back(*s);
    for (const Crops& c : sets) {
        BlendOptions o;
        o.canvas_width = 160;
        o.canvas_height = 64;
        auto stats = overlap_stats(c.layers(), o);
        REQUIRE(stats);
        REQUIRE(stats->size() == 5);  // (0,0) (0,1) (1,1) (1,2) (2,2); 0 and 2 do not overlap
        CHECK((*stats)[1].count == 16 * 64);
        for (bool per_channel : {false, true}) {
            GainSolveOptions so;
            so.per_channel = per_channel;
            auto g = solve_gains(3, 3, *stats, so);
            REQUIRE(g);
            for (int k = 0; k < 3; ++k) {
                const double g0 = (*g)[0][static_cast<std::size_t>(k)];
                const double r1 = (*g)[1][static_cast<std::size_t>(k)] / g0, r2 = (*g)[2][static_cast<std::size_t>(k)] / g0;
                INFO("per_channel " << per_channel << " channel " << k << " ratios " << r1 << " " << r2);
                CHECK(std::fabs(r1 / 1.25 - 1.0) < 0.01);
                CHECK(std::fabs(r2 / (1.0 / 1.2) - 1.0) < 0.01);
            }
            CHECK((*g)[0][3] == 1.0);
        }
    }
}

TEST_CASE("GainModel::opencv reproduces cv::detail::GainCompensator", "[blend][gain]") {
    auto c = shared_crops();
    if (!c) {
        test::shared_data_or_skip("opencv-reference gain vectors");
        return;
    }
    BlendOptions o;
    o.canvas_width = 160;
    o.canvas_height = 64;
    auto stats = overlap_stats(c->layers(), o);
    REQUIRE(stats);
    GainSolveOptions so;
    so.model = GainModel::opencv;
    auto g = solve_gains(3, 3, *stats, so);
    REQUIRE(g);
    // gain_compensator.txt (Eigen float LLT in OpenCV, hence the tolerance).
    CHECK(std::fabs((*g)[0][0] - 0.940351903) < 1e-5);
    CHECK(std::fabs((*g)[1][0] - 1.138828754) < 1e-5);
    CHECK(std::fabs((*g)[2][0] - 0.821717083) < 1e-5);
#ifdef FACETEX_HAVE_OPENCV
    std::vector<cv::Point> corners = {{0, 0}, {48, 0}, {96, 0}};
    std::vector<cv::UMat> imgs(3);
    std::vector<std::pair<cv::UMat, uchar>> masks(3);
    for (int i = 0; i < 3; ++i) {
        cv::Mat m(64, 64, CV_8UC3, c->imgs[static_cast<std::size_t>(i)].data.data());
        m.copyTo(imgs[static_cast<std::size_t>(i)]);
        cv::Mat(64, 64, CV_8U, cv::Scalar(255)).copyTo(masks[static_cast<std::size_t>(i)].first);
        masks[static_cast<std::size_t>(i)].second = 255;
    }
    cv::detail::GainCompensator comp;
    comp.feed(corners, imgs, masks);
    const std::vector<double> cg = comp.gains();
    REQUIRE(cg.size() == 3);
    for (int i = 0; i < 3; ++i) CHECK(std::fabs((*g)[static_cast<std::size_t>(i)][0] - cg[static_cast<std::size_t>(i)]) < 1e-5);
#endif
}

TEST_CASE("gain solve: isolated layers keep gain 1 and errors are reported", "[blend][gain]") {
    OverlapStat st;
    st.i = 0;
    st.j = 2;
    st.count = 100;
    st.mean_i = {100, 100, 100, 0};
    st.mean_j = {50, 50, 50, 0};
    auto g = solve_gains(3, 3, {st});
    REQUIRE(g);
    CHECK((*g)[1][0] == 1.0);
    CHECK(std::fabs((*g)[2][0] / (*g)[0][0] - 2.0) < 1e-3);
    st.j = 3;
    auto bad = solve_gains(3, 3, {st});
    REQUIRE_FALSE(bad);
    CHECK(bad.error().to_string() == "error: gain solve: overlap statistic 0 (0,3): layer index out of 0..2");
    st.j = 1;
    st.count = -1;
    bad = solve_gains(3, 3, {st});
    REQUIRE_FALSE(bad);
    CHECK(bad.error().to_string() == "error: gain solve: overlap statistic 0 (0,1): negative count");
}

TEST_CASE("blend stays close to cv::detail::MultiBandBlender on the shared 72x40 vectors", "[blend]") {
    auto root = test::shared_data_or_skip("opencv-reference MultiBandBlender vectors");
    if (!root) return;
    const std::string dir = *root + "/opencv-reference/";
    auto a = read_file(dir + "mbb_imgA_48x40_c3.raw"), b = read_file(dir + "mbb_imgB_48x40_c3.raw");
    auto ma = read_file(dir + "mbb_maskA_48x40.raw"), mb = read_file(dir + "mbb_maskB_48x40.raw");
    auto out = read_file(dir + "mbb_out_72x40_s16c3_w32f.raw"), om = read_file(dir + "mbb_outmask_72x40_w32f.raw");
    REQUIRE((a && b && ma && mb && out && om));
    Image ia(48, 40, 3), ib(48, 40, 3), ima(48, 40, 1), imb(48, 40, 1);
    std::memcpy(ia.data.data(), a->data(), ia.data.size());
    std::memcpy(ib.data.data(), b->data(), ib.data.size());
    std::memcpy(ima.data.data(), ma->data(), ima.data.size());
    std::memcpy(imb.data.data(), mb->data(), imb.data.size());
    BlendOptions o;
    o.canvas_width = 72;
    o.canvas_height = 40;
    o.levels = 4;  // MultiBandBlender(num_bands = 3): 3 pyrDowns, 4 bands
    auto r = blend_multiband({layer(ia, ima, 0, 0), layer(ib, imb, 24, 0)}, o);
    REQUIRE(r);
    CHECK(r->uncovered_count == 0);
    // Not the same arithmetic (OpenCV: float weights, reflect-padded feeds, a -1 bias on flat images), so only
    // close: mean |difference| over OpenCV's mask about 2 levels.
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 72 * 40 * 3; ++i) {
        if ((*om)[static_cast<std::size_t>(i / 3)] == 0) continue;
        const int v = static_cast<std::int16_t>(static_cast<std::uint16_t>((*out)[2 * static_cast<std::size_t>(i)] |
                                                                          ((*out)[2 * static_cast<std::size_t>(i) + 1] << 8)));
        sum += std::abs(v - int(r->image.data[static_cast<std::size_t>(i)]));
        ++n;
    }
    CHECK(n == 72 * 40 * 3);
    CHECK(sum / n < 2.5);
}
