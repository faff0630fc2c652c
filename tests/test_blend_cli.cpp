// CLI: facetex pyr and facetex blend — outputs, JSON report, golden hashes, errors and exit codes.
#include "test_support.hpp"

#include "facetex/blend.hpp"
#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/pyramid.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>

using namespace facetex;

namespace {

// Deterministic fixtures (no shared data needed): a 61x43 RGB picture and two crops/exposures of it.
Image base_picture(int w, int h) {
    Image img(w, h, 3);
    std::uint32_t s = 4242;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            s = s * 1664525u + 1013904223u;
            for (int c = 0; c < 3; ++c)
                img.pixel(x, y)[c] = static_cast<std::uint8_t>(30 + ((x * (3 + c) + y * 2) % 160) + ((s >> (26 + c)) & 7));
        }
    return img;
}

Image scaled(const Image& img, double g) {
    LayerGain q;
    for (int c = 0; c < 3; ++c) q.q[static_cast<std::size_t>(c)] = quantize_gain(g);
    return apply_gains(img.view(), q);
}

Image ramp(int w, int h, bool rising) {
    Image m(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int v = std::clamp((x - w / 3) * 255 / std::max(1, w / 3), 0, 255);
            m.pixel(x, y)[0] = static_cast<std::uint8_t>(rising ? v : 255 - v);
        }
    return m;
}

void save(const std::string& path, const Image& img) { REQUIRE(save_png(path, img.view()).ok()); }

double num(const Json& j, const char* key) {
    const Json* v = j.find(key);
    REQUIRE(v);
    REQUIRE(v->is_number());
    return v->as_number();
}

}  // namespace

TEST_CASE("facetex pyr down|up writes the OpenCV-exact pyramid step - golden hash", "[blend][cli]") {
    test::TempDir dir;
    const Image img = base_picture(37, 23);
    save(dir.file("in.png"), img);
    auto r = test::run_cli({"pyr", "down", dir.file("in.png"), "-o", dir.file("d2.png"), "--levels", "2", "--json"});
    REQUIRE(r.exit_code == 0);
    auto j = parse_json(r.out);
    REQUIRE(j);
    CHECK(j->dump(-1) == "{\"direction\":\"down\",\"levels\":2,\"width\":10,\"height\":6,\"channels\":3,\"output\":\"" +
                             dir.file("d2.png") + "\"}");
    auto d2 = load_image(dir.file("d2.png"));
    REQUIRE(d2);
    CHECK(d2->data == pyr_down(pyr_down(img.view()).view()).data);
    r = test::run_cli({"pyr", "up", dir.file("in.png"), "-o", dir.file("u.png")});
    REQUIRE(r.exit_code == 0);
    auto u = load_image(dir.file("u.png"));
    REQUIRE(u);
    CHECK(u->width == 74);
    CHECK(u->data == pyr_up(img.view()).data);
    CHECK(test::check_reference("blend/pyr_up_37x23", *u, "facetex pyr up base37x23.png -o OUT") == "");
    // Usage and data errors.
    r = test::run_cli({"pyr", "sideways", dir.file("in.png"), "-o", dir.file("x.png")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("expected 'down' or 'up', got 'sideways'") != std::string::npos);
    r = test::run_cli({"pyr", "down", dir.file("missing.png"), "-o", dir.file("x.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("missing.png")) != std::string::npos);
    CHECK_FALSE(test::file_exists(dir.file("x.png")));
}

TEST_CASE("facetex blend: two exposures with auto gains - JSON report and golden hash", "[blend][cli]") {
    test::TempDir dir;
    const Image base = base_picture(61, 43);
    save(dir.file("a.png"), base);
    save(dir.file("b.png"), scaled(base, 0.8));
    save(dir.file("ma.png"), ramp(61, 43, false));
    save(dir.file("mb.png"), ramp(61, 43, true));
    auto r = test::run_cli({"blend", "--image", dir.file("a.png"), "--mask", dir.file("ma.png"), "--image",
                            dir.file("b.png"), "--mask", dir.file("mb.png"), "--levels", "4", "--gain", "auto", "-o",
                            dir.file("out.png"), "--uncovered", dir.file("unc.png"), "--json"});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto j = parse_json(r.out);
    REQUIRE(j);
    CHECK(num(*j, "levels") == 4);
    CHECK(num(*j, "uncovered_pixels") == 0);
    CHECK(num(*j, "images") == 2);
    auto out = load_image(dir.file("out.png"));
    REQUIRE(out);
    CHECK(test::check_reference("blend/two_exposures_gain_auto_L4", *out,
                                "facetex blend --image A --mask MA --image B --mask MB --levels 4 --gain auto -o OUT") == "");
    // The same through the library.
    std::vector<Image> keep = {base, scaled(base, 0.8), ramp(61, 43, false), ramp(61, 43, true)};
    std::vector<BlendLayer> layers(2);
    layers[0].image = keep[0].view();
    layers[0].mask8 = keep[2].view();
    layers[1].image = keep[1].view();
    layers[1].mask8 = keep[3].view();
    auto stats = overlap_stats(layers, {});
    REQUIRE(stats);
    auto g = solve_gains(2, 3, *stats);
    REQUIRE(g);
    CHECK(std::abs((*g)[1][0] / (*g)[0][0] - 1.25) < 0.0125);
    BlendOptions o;
    o.levels = 4;
    for (const auto& gi : *g) {
        LayerGain q;
        for (int c = 0; c < 3; ++c) q.q[static_cast<std::size_t>(c)] = quantize_gain(gi[static_cast<std::size_t>(c)]);
        o.gains.push_back(q);
    }
    auto lib = blend_multiband(layers, o);
    REQUIRE(lib);
    CHECK(lib->image.data == out->data);
    auto unc = load_image(dir.file("unc.png"));
    REQUIRE(unc);
    CHECK(unc->channels == 1);
}

TEST_CASE("facetex blend: offsets on a canvas - manual gains - uncovered pixels - thread independence - golden hash", "[blend][cli]") {
    test::TempDir dir;
    const Image base = base_picture(61, 43);
    Image a(40, 43, 3), b(40, 43, 3);
    for (int y = 0; y < 43; ++y)
        for (int x = 0; x < 40; ++x)
            for (int c = 0; c < 3; ++c) {
                a.pixel(x, y)[c] = base.pixel(x, y)[c];
                b.pixel(x, y)[c] = base.pixel(x + 21, y)[c];
            }
    save(dir.file("a.png"), a);
    save(dir.file("b.png"), b);
    Image m(40, 43, 1, 255);
    for (int x = 0; x < 40; ++x) m.pixel(x, 20)[0] = 0;  // row 20 of the non-overlapping parts is uncovered
    save(dir.file("m.png"), m);
    std::vector<std::string> args = {"blend", "--image", dir.file("a.png"), "--mask", dir.file("m.png"), "--offset", "0,0",
                                     "--image", dir.file("b.png"), "--mask", dir.file("m.png"), "--offset", "21,0",
                                     "--canvas", "64x43", "--gain", "1.0,1.0", "-o", dir.file("o1.png"), "--json"};
    auto r = test::run_cli(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // Uncovered: row 20 where both masks are 0 (all 61 columns), plus columns 61..63 of the canvas (43 rows).
    auto j = parse_json(r.out);
    REQUIRE(j);
    CHECK(num(*j, "uncovered_pixels") == 61 + 3 * 43);
    REQUIRE(j->find("gains"));
    CHECK(j->find("gains")->dump(-1) == "[[1,1,1],[1,1,1]]");
    args[args.size() - 2] = dir.file("o2.png");
    args.insert(args.begin(), {"--threads", "3"});
    r = test::run_cli(args);
    REQUIRE(r.exit_code == 0);
    auto o1 = load_image(dir.file("o1.png")), o2 = load_image(dir.file("o2.png"));
    REQUIRE((o1 && o2));
    CHECK(o1->data == o2->data);
    CHECK(test::check_reference("blend/offsets_canvas_64x43", *o1,
                                "facetex blend --image A --mask M --offset 0,0 --image B --mask M --offset 21,0 "
                                "--canvas 64x43 --gain 1.0,1.0 -o OUT") == "");
    // Columns 0..7 are far enough from B's frame (which starts at column 20, alignment 4) that no level of B
    // reaches them: there A alone is blended, and one layer returns its image exactly on covered pixels. (Nearer
    // B the result is not the picture: B's frame repeats its first column at column 20, which moves B's bands
    // near its left edge; SPEC.md section 4.2, frames.)
    int max_diff = 0;
    for (int y = 0; y < 43; ++y)
        for (int x = 0; x < 8; ++x)
            for (int c = 0; c < 3; ++c)
                if (y != 20) max_diff = std::max(max_diff, std::abs(int(o1->pixel(x, y)[c]) - int(base.pixel(x, y)[c])));
    CHECK(max_diff == 0);
}

TEST_CASE("facetex blend: usage and data errors", "[blend][cli]") {
    test::TempDir dir;
    save(dir.file("a.png"), base_picture(8, 6));
    save(dir.file("m.png"), Image(8, 6, 1, 255));
    save(dir.file("m7.png"), Image(7, 6, 1, 255));
    auto r = test::run_cli({"blend", "--image", dir.file("a.png"), "-o", dir.file("o.png")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("1 --image but 0 --mask") != std::string::npos);
    r = test::run_cli({"blend", "--image", dir.file("a.png"), "--mask", dir.file("m7.png"), "-o", dir.file("o.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(dir.file("m7.png") + ": error: mask is 7x6, image " + dir.file("a.png") + " is 8x6") != std::string::npos);
    r = test::run_cli({"blend", "--image", dir.file("a.png"), "--mask", dir.file("m.png"), "--gain", "1,2", "-o", dir.file("o.png")});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("expected auto or 1 comma-separated gains") != std::string::npos);
    r = test::run_cli({"blend", "--image", dir.file("a.png"), "--mask", dir.file("m.png"), "--offset", "5,0", "--canvas",
                       "10x6", "-o", dir.file("o.png")});
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("blend layer 0: error: image 8x6 at (5,0) does not lie inside the 10x6 canvas") != std::string::npos);
    r = test::run_cli({"blend", "--image", dir.file("a.png"), "--mask", dir.file("m.png"), "--levels", "0", "-o", dir.file("o.png")});
    CHECK(r.exit_code == 2);
    CHECK_FALSE(test::file_exists(dir.file("o.png")));
}
