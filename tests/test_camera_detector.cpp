// facetex landmarks (dlib, optional; SPEC.md §3.6): no face, several faces, per-point confidence, the user's
// pins overriding detected points, and the output staying a plain pin file. Each test that needs dlib skips
// with a warning when facetex is built without it.
#include "facetex/image.hpp"
#include "facetex/json.hpp"

#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

using namespace facetex;

namespace {

bool without_dlib(const test::CliResult& r) {
    if (r.exit_code == 1 && r.err.find("built without dlib") != std::string::npos) {
        WARN("SKIPPED: facetex was built without dlib (FACETEX_DLIB=1 tools/setup installs it)");
        return true;
    }
    return false;
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

double median_confidence(const Json& points) {
    std::vector<double> c;
    for (const Json& p : points.items()) c.push_back(p.find("confidence")->as_number());
    std::sort(c.begin(), c.end());
    return c.size() % 2 ? c[c.size() / 2] : 0.5 * (c[c.size() / 2 - 1] + c[c.size() / 2]);
}

}  // namespace

TEST_CASE("facetex landmarks: no face is an error naming the photo - nothing written", "[camera]") {
    test::TempDir out;
    Image grey(300, 200, 3);
    std::fill(grey.data.begin(), grey.data.end(), std::uint8_t(128));
    REQUIRE(save_png(out.file("grey.png"), grey.view()));
    auto r = test::run_cli({"landmarks", out.file("grey.png"), "-o", out.file("l.json"), "--report", out.file("r.json")});
    if (without_dlib(r)) return;
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + out.file("grey.png") +
                       ": error: no face found (dlib's HOG detector at threshold -0.5; a lower --threshold finds "
                       "faces turned further away)\n");
    CHECK_FALSE(test::file_exists(out.file("l.json")));
    CHECK_FALSE(test::file_exists(out.file("r.json")));
}

TEST_CASE("facetex landmarks: the lps_flat photos - a pin file with confidences and the report beside it", "[camera]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const std::string P = *data + "/captures/lps_flat/photos";
    auto r = test::run_cli({"--quiet", "landmarks", P + "/front.png", P + "/left.png", P + "/right.png", "-o",
                            out.file("l.json"), "--report", out.file("r.json")}, 300);
    if (without_dlib(r)) return;
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto pins = load_json(out.file("l.json"));
    REQUIRE(pins);
    // A plain pin file: scheme and views only, each point name, x, y, confidence.
    REQUIRE(pins->members().size() == 2);
    CHECK(pins->find("scheme")->as_string() == "ibug68");
    for (const char* v : {"front", "left", "right"}) {
        INFO(v);
        const Json* pts = pins->find("views")->find(v);
        REQUIRE(pts);
        REQUIRE(pts->size() == 68);
        for (std::size_t i = 0; i < 68; ++i) {
            const Json& p = (*pts)[i];
            CHECK(p.members().size() == 4);
            CHECK(p.find("name")->as_string() == "ibug_" + std::to_string(i + 1));
            const double c = p.find("confidence")->as_number();
            CHECK((c > 0.0 && c <= 1.0));
            CHECK(std::fabs(c * 1000.0 - std::floor(c * 1000.0 + 0.5)) < 1e-9);  // rounded to 1/1000
        }
    }
    // The front view is trusted more than the 45-degree views (measured 2026-12-21: median 0.502 against
    // 0.230 and 0.210: the detection score and the spread both say so).
    const double front = median_confidence(*pins->find("views")->find("front"));
    CHECK(front > 0.4);
    CHECK(median_confidence(*pins->find("views")->find("left")) < 0.5 * front);
    CHECK(median_confidence(*pins->find("views")->find("right")) < 0.5 * front);
    auto rep = load_json(out.file("r.json"));
    REQUIRE(rep);
    const Json* d = rep->find("detections")->find("front");
    CHECK(d->find("faces")->as_number() == 1);
    CHECK(d->find("chosen")->as_string() == "the only one");
    CHECK(d->find("spread_px")->size() == 68);
}

TEST_CASE("facetex landmarks --min-confidence: unsure points left out and counted - the user's pins kept", "[camera]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const std::string P = *data + "/captures/lps_flat/photos";
    write_text(out.file("user.json"), R"({"views": {"left": [{"name": "ibug_9", "x": 500.5, "y": 700.5}]}})");
    auto r = test::run_cli({"--quiet", "landmarks", P + "/front.png", P + "/left.png", P + "/right.png", "-o",
                            out.file("l.json"), "--report", out.file("r.json"), "--min-confidence", "0.22", "--pins",
                            out.file("user.json")}, 300);
    if (without_dlib(r)) return;
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto pins = load_json(out.file("l.json"));
    auto rep = load_json(out.file("r.json"));
    REQUIRE(pins);
    REQUIRE(rep);
    for (const char* v : {"front", "left", "right"}) {
        INFO(v);
        const Json* pts = pins->find("views")->find(v);
        const double left_out = rep->find("detections")->find(v)->find("below_min_confidence")->as_number();
        // Left: the user's ibug_9 replaces the detected one, so every view still accounts for 68 points.
        CHECK(double(pts->size()) + left_out == 68.0);
        for (const Json& p : pts->items())
            if (!p.find("confidence")) CHECK(p.find("name")->as_string() == "ibug_9");
            else CHECK(p.find("confidence")->as_number() >= 0.22);
    }
    // The 45-degree views lose about half their points, the front nearly none (measured: 30, 36 and 0).
    CHECK(rep->find("detections")->find("front")->find("below_min_confidence")->as_number() <= 2);
    CHECK(rep->find("detections")->find("left")->find("below_min_confidence")->as_number() >= 20);
    CHECK(rep->find("detections")->find("right")->find("below_min_confidence")->as_number() >= 20);
    CHECK((*pins->find("views")->find("left"))[0].find("name")->as_string() == "ibug_9");
    CHECK(test::run_cli({"landmarks", P + "/front.png", "-o", out.file("x.json"), "--min-confidence", "2"}).exit_code == 2);
}

TEST_CASE("facetex landmarks: several faces - the largest is taken and the report says so", "[camera]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    // The front photo (1024²) beside a copy of itself at half size (2×2 box filter): two faces.
    auto front = load_image(*data + "/captures/lps_flat/photos/front.png", 3);
    REQUIRE(front);
    Image two(1536, 1024, 3);
    std::fill(two.data.begin(), two.data.end(), std::uint8_t(128));
    for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 1024; ++x)
            for (int c = 0; c < 3; ++c)
                two.data[(static_cast<std::size_t>(y) * 1536 + static_cast<std::size_t>(x)) * 3 + static_cast<std::size_t>(c)] =
                    front->data[(static_cast<std::size_t>(y) * 1024 + static_cast<std::size_t>(x)) * 3 + static_cast<std::size_t>(c)];
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x)
            for (int c = 0; c < 3; ++c) {
                unsigned s = 0;
                for (int k = 0; k < 4; ++k)
                    s += front->data[(static_cast<std::size_t>(2 * y + k / 2) * 1024 + static_cast<std::size_t>(2 * x + k % 2)) * 3 +
                                     static_cast<std::size_t>(c)];
                two.data[(static_cast<std::size_t>(y + 256) * 1536 + static_cast<std::size_t>(x + 1024)) * 3 + static_cast<std::size_t>(c)] =
                    static_cast<std::uint8_t>((s + 2) / 4);
            }
    REQUIRE(save_png(out.file("two.png"), two.view()));
    auto r = test::run_cli({"landmarks", out.file("two.png"), "-o", out.file("l.json"), "--report", out.file("r.json")}, 300);
    if (without_dlib(r)) return;
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.find("two.png: 2 face(s), the largest taken") != std::string::npos);
    auto rep = load_json(out.file("r.json"));
    REQUIRE(rep);
    const Json* d = rep->find("detections")->find("two");
    CHECK(d->find("faces")->as_number() == 2);
    CHECK(d->find("chosen")->as_string() == "the largest of 2");
    // The full-size face's box (that of front.png alone: left 336, right 646).
    CHECK(d->find("box")->items()[0].as_number() < 1024.0);
    CHECK(d->find("box")->items()[2].as_number() - d->find("box")->items()[0].as_number() > 250.0);
}

TEST_CASE("facetex landmarks: the user's pins override detected points - views only the user has are kept", "[camera]") {
    auto data = test::shared_data_or_skip("lps_flat capture");
    if (!data) return;
    test::TempDir out;
    const std::string P = *data + "/captures/lps_flat/photos";
    write_text(out.file("user.json"),
               "{\"scheme\": \"ibug68\", \"views\": {\n"
               "  \"front\": [{\"name\": \"ibug_31\", \"x\": 500.25, \"y\": 480.75},\n"
               "             {\"vertex\": 1234, \"x\": 400, \"y\": 300, \"confidence\": 0.9}],\n"
               "  \"back\": [{\"vertex\": 7, \"x\": 10, \"y\": 20}]}}\n");
    auto r = test::run_cli({"--quiet", "landmarks", P + "/front.png", "--pins", out.file("user.json"), "-o",
                            out.file("l.json"), "--report", out.file("r.json")}, 300);
    if (without_dlib(r)) return;
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    auto pins = load_json(out.file("l.json"));
    REQUIRE(pins);
    const Json* front = pins->find("views")->find("front");
    REQUIRE(front->size() == 69);  // the user's 2, then the 67 detected points the user did not name
    CHECK((*front)[0].dump(-1) == "{\"name\":\"ibug_31\",\"x\":500.25,\"y\":480.75}");
    CHECK((*front)[1].dump(-1) == "{\"vertex\":1234,\"x\":400,\"y\":300,\"confidence\":0.9}");
    int named31 = 0;
    for (const Json& p : front->items())
        if (p.find("name") && p.find("name")->as_string() == "ibug_31") ++named31;
    CHECK(named31 == 1);
    CHECK((*front)[2].find("name")->as_string() == "ibug_1");
    CHECK((*front)[32].find("name")->as_string() == "ibug_32");
    REQUIRE(pins->find("views")->find("back"));
    CHECK(pins->find("views")->find("back")->dump(-1) == "[{\"vertex\":7,\"x\":10,\"y\":20}]");
    auto rep = load_json(out.file("r.json"));
    REQUIRE(rep);
    CHECK(rep->find("detections")->find("front")->find("user_pins")->as_number() == 2);
    CHECK(rep->find("detections")->find("front")->find("detected_points_overridden")->as_number() == 1);

    // A bad user file: an error at its line and column, nothing written.
    const std::pair<const char*, const char*> bad[] = {
        {"{\"views\": {\"front\": [{\"name\": \"ibug_69\", \"x\": 1, \"y\": 2}]}}",
         ":1:31: error: pins: view 'front' point 0: name must be ibug_1 ... ibug_68"},
        {"{\"views\": {\"front\": [{\"name\": \"ibug_3\", \"x\": \"1\", \"y\": 2}]}}",
         ":1:46: error: pins: view 'front' point 0: x: expected a finite number"},
        {"{\"views\": {\"front\": [{\"name\": \"ibug_3\", \"vertex\": 4, \"x\": 1, \"y\": 2}]}}",
         ":1:22: error: pins: view 'front' point 0: needs a name or a vertex (not both)"},
        {"{\"views\": {\"front\": [{\"name\": \"ibug_3\", \"x\": 1, \"y\": 2}, {\"name\": \"ibug_3\", \"x\": 1, \"y\": 2}]}}",
         ":1:67: error: pins: view 'front' point 1: ibug_3 pinned twice"},
        {"{\"scheme\": \"mp468\", \"views\": {}}", ":1:12: error: pins: scheme must be \"ibug68\""},
        {"{\"views\": {\"front\": [{\"name\": \"ibug_3\", \"x\": 1, \"y\": 2, \"confidence\": 2}]}}",
         ":1:71: error: pins: view 'front' point 0: confidence must be a number in [0, 1]"},
    };
    for (const auto& [text, message] : bad) {
        INFO(text);
        write_text(out.file("bad.json"), text);
        r = test::run_cli({"landmarks", P + "/front.png", "--pins", out.file("bad.json"), "-o", out.file("m.json")});
        CHECK(r.exit_code == 1);
        CHECK(r.err == "facetex: " + out.file("bad.json") + message + "\n");
        CHECK_FALSE(test::file_exists(out.file("m.json")));
    }
}
