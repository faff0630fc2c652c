// De-lighting (SPEC.md §6.17): `facetex synth --light` captures de-lit to near their unlit twin, `--delight
// none` and unlit photos keep the bytes of the bake without the stage, a golden de-lit atlas, and the lps_lit
// capture (an independent renderer's Lambert-lit photos) against its unlit truth.
#include "test_support.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"

#include <catch2/catch.hpp>

#include <regex>
#include <string>
#include <vector>

using namespace facetex;

namespace {

Json report_of(const std::string& dir) {
    auto doc = parse_json(test::read_text(dir + "/report.json"));
    REQUIRE(doc.ok());
    return *doc;
}

// A procedural capture of 256² photos, lit (synth --light) or not, made once per test process.
const std::string& procedural(bool lit) {
    static test::TempDir dir;
    static std::string made[2];
    std::string& p = made[lit ? 1 : 0];
    if (p.empty()) {
        p = dir.file(lit ? "lit" : "flat");
        std::vector<std::string> a = {"--quiet", "synth", "--procedural", "--size", "256", "-o", p};
        if (lit) a.push_back("--light");
        auto r = test::run_cli(a);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    return p;
}

// facetex texture on a capture at a 512² atlas; returns the output directory.
std::string bake(const std::string& cap, const std::string& out, const std::string& delight,
                 const std::vector<std::string>& extra = {}) {
    std::vector<std::string> a = {"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png",
                                  "--front", cap + "/front.png", "--right", cap + "/right.png", "--cameras",
                                  cap + "/cameras.json", "--truth", cap + "/truth", "--texture-size", "512",
                                  "--delight", delight, "--no-figures", "--turntable", "0", "-o", out};
    a.insert(a.end(), extra.begin(), extra.end());
    auto r = test::run_cli(a, 300);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return out;
}

double psnr_of(const std::string& dir) {
    return report_of(dir).find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
}

}  // namespace

// Measured at 256² photos and a 512² atlas with the bicubic photo kernel (§6.5): unlit 30.38 dB, lit de-lit
// 29.87 dB (the true lights: 30.48), lit --delight none 15.41 dB. Before the 5×5 cells and the reweighted prior
// the de-lit capture was 25.42 dB with the lights 5-8 degrees off; the issue's bar is 2 dB.
TEST_CASE("delight: synth --light of the procedural head is de-lit to within 2 dB of the unlit capture", "[texture]") {
    test::TempDir out;
    const double flat = psnr_of(bake(procedural(false), out.file("flat"), "auto"));
    const std::string lit_dir = bake(procedural(true), out.file("lit"), "auto");
    const double lit = psnr_of(lit_dir);
    const double lit_none = psnr_of(bake(procedural(true), out.file("lit_none"), "none"));
    INFO("unlit " << flat << " dB, lit de-lit " << lit << " dB, lit --delight none " << lit_none << " dB");
    CHECK(lit >= flat - 2.0);
    CHECK(lit_none < flat - 8.0);
    const Json rep = report_of(lit_dir);
    const Json* d = rep.find("delight");
    REQUIRE(d);
    CHECK(d->find("applied")->as_bool());
    CHECK(d->find("mode")->as_string() == "automatic");
    REQUIRE(d->find("views")->size() == 3);
    // The lights synth used, in world coordinates (cameras.json states them; the bake never reads them):
    // the fitted directions are within 3 degrees (measured 1.4-2.2).
    auto cams = parse_json(test::read_text(procedural(true) + "/cameras.json"));
    REQUIRE(cams.ok());
    for (std::size_t v = 0; v < 3; ++v) {
        const Json& fv = (*d->find("views"))[v];
        const Json& cv = (*cams->find("views"))[v];
        double dot = 0.0, l2 = 0.0;
        for (std::size_t k = 0; k < 3; ++k) {
            const double t = (*cv.find("light_dir_world"))[k].as_number();
            dot += t * (*fv.find("coefficients"))[2 + k].as_number();
            l2 += t * t;
        }
        INFO("view " << v << ": cos between the fitted and the true light " << dot / std::sqrt(l2));
        CHECK(dot / std::sqrt(l2) > std::cos(3.0 * 3.14159265358979 / 180.0));
        CHECK(fv.find("shading_max")->as_number() <= 1.01);  // 1 at the brightest fit-grid normal
    }
    CHECK(d->find("clamped_fraction")->as_number() < 0.02);
}

TEST_CASE("delight: unlit photos and --delight none keep the bytes of the bake without the stage", "[texture]") {
    test::TempDir out;
    const std::string a = bake(procedural(false), out.file("auto"), "auto");
    const std::string n = bake(procedural(false), out.file("none"), "none");
    CHECK(test::read_text(a + "/texture.png") == test::read_text(n + "/texture.png"));
    const Json rep = report_of(a);
    CHECK_FALSE(rep.find("delight")->find("applied")->as_bool());
    CHECK(rep.find("delight")->find("skipped")->as_string().rfind("no light", 0) == 0);
    CHECK(report_of(n).find("delight")->find("mode")->as_string() == "none");
    // On lit photos the stage changes them.
    const std::string la = bake(procedural(true), out.file("lauto"), "auto");
    const std::string ln = bake(procedural(true), out.file("lnone"), "none");
    CHECK(test::read_text(la + "/texture.png") != test::read_text(ln + "/texture.png"));
    auto bad = test::run_cli({"texture", "--delight", "sometimes"});
    CHECK(bad.exit_code == 2);
    CHECK(bad.err.find("--delight: expected auto or none, got 'sometimes'") != std::string::npos);
}

// The thesis' split (§3.5) on unlit photos: its views disagree for reasons of their own (ratio cost 0.25), and
// before the plausibility guard (§6.17 step 5) the fit "found" lights from below with 2 % ambient that clamped
// 90 % of the samples. Now the stage is skipped, the bytes are --delight none's, and auto is the CLI's default.
TEST_CASE("delight auto is the default - an implausible light (the thesis split on unlit photos) is not applied",
          "[texture]") {
    test::TempDir out;
    const std::vector<std::string> thesis = {"--method", "thesis"};
    const std::string a = bake(procedural(false), out.file("auto"), "auto", thesis);
    const std::string n = bake(procedural(false), out.file("none"), "none", thesis);
    CHECK(test::read_text(a + "/texture.png") == test::read_text(n + "/texture.png"));
    const Json rep = report_of(a);  // kept alive: d points into it
    const Json* d = rep.find("delight");
    CHECK_FALSE(d->find("applied")->as_bool());
    INFO(d->find("skipped")->as_string());
    CHECK(d->find("skipped")->as_string().rfind("implausible light: view 0's ambient is ", 0) == 0);
    // No --delight at all: the default is auto.
    const std::string cap = procedural(true);
    auto r = test::run_cli({"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                            cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
                            "--texture-size", "512", "--no-figures", "--turntable", "0", "-o", out.file("default")},
                           300);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json def = report_of(out.file("default"));
    CHECK(def.find("delight")->find("mode")->as_string() == "automatic");
    CHECK(def.find("delight")->find("applied")->as_bool());
}

TEST_CASE("delight: golden de-lit atlas of the lit procedural capture", "[texture]") {
    test::TempDir out;
    const std::string d = bake(procedural(true), out.file("lit"), "auto");
    auto img = load_image(d + "/texture.png");
    REQUIRE(img.ok());
    CHECK(test::check_reference("delight_procedural_lit_256_t512", *img,
                                "facetex synth --procedural --size 256 --light; facetex texture --texture-size 512") == "");
}

TEST_CASE("delight on the lit OpenGL captures (lps_lit) with the light fields removed reaches 36 dB", "[texture]") {
    auto data = test::shared_data_or_skip("lps_lit capture");
    if (!data) return;
    const std::string d = *data;
    test::TempDir out;
    // The captures' cameras.json states each light; a real camera has none: a copy without them.
    std::string cams = test::read_text(d + "/captures/lps_lit/photos/cameras.json");
    cams = std::regex_replace(
        cams, std::regex(R"re(,\s*"(light_dir_world|light_dir_camera|ambient|diffuse)"\s*:\s*(\[[^\]]*\]|[-+0-9.eE]+))re"), "");
    REQUIRE(cams.find("\"light_dir_world\"") == std::string::npos);
    REQUIRE(cams.find("\"ambient\"") == std::string::npos);
    REQUIRE(parse_json(cams).ok());
    test::write_text(out.file("cameras.json"), cams);
    auto r = test::run_cli({"--quiet", "texture", "--mesh", d + "/meshes/lee_perry_smith/LeePerrySmith.obj", "--left",
                            d + "/captures/lps_lit/photos/left.png", "--front", d + "/captures/lps_lit/photos/front.png",
                            "--right", d + "/captures/lps_lit/photos/right.png", "--cameras", out.file("cameras.json"),
                            "--truth", d + "/captures/lps_lit/truth", "--delight", "auto", "--no-figures", "--turntable",
                            "0", "-o", out.file("lps")},
                           600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json rep = report_of(out.file("lps"));
    const double psnr = rep.find("truth")->find("pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR over yaw -30..30, lit photos de-lit: " << psnr << " dB (16.9 without de-lighting)");
    CHECK(psnr >= 36.0);
    const Json* dl = rep.find("delight");
    CHECK(dl->find("applied")->as_bool());
    // The capture's ambient is 0.3 of the full light in every view.
    for (const Json& v : dl->find("views")->items()) CHECK(std::fabs(v.find("coefficients")->items()[0].as_number() - 0.3) < 0.02);
    // Dividing by the shading brightens the green spill of a few edge samples (measured 59 texels; 0 without).
    CHECK(rep.find("coverage")->find("green_texels")->as_number() <= 100);
}

TEST_CASE("delight auto: the upper bound's ideal photos are baked without it - the bound stays above the result",
          "[texture]") {
    // The upper bound (--truth-texture) bakes photos rendered unlit from the true texture; de-lighting them once
    // "found" a light there and put the bound at 8 dB under a 30 dB result (job_truth.cpp bakes them with none).
    test::TempDir out;
    const std::string cap = procedural(false);
    auto r = test::run_cli({"--quiet", "texture", "--mesh", cap + "/mesh.obj", "--left", cap + "/left.png", "--front",
                            cap + "/front.png", "--right", cap + "/right.png", "--cameras", cap + "/cameras.json",
                            "--truth", cap + "/truth", "--truth-texture", cap + "/texture.png", "--texture-size", "512",
                            "--delight", "auto", "--no-figures", "--turntable", "0", "-o", out.file("ub")},
                           300);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const Json rep = report_of(out.file("ub"));
    const Json* truth = rep.find("truth");
    REQUIRE(truth);
    const double psnr = truth->find("pooled_psnr_db_yaw_pm30")->as_number();
    const double bound = truth->find("upper_bound_pooled_psnr_db_yaw_pm30")->as_number();
    INFO("pooled PSNR " << psnr << " dB, upper bound " << bound << " dB");
    CHECK(psnr <= bound + 0.5);
    CHECK(bound - psnr < 1.5);
}
