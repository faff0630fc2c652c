// facetex verify S.json GPU.png — the native verdict of SPEC.md §7.4 for any renderer's output of a scene
// file (§7.6, §7.7): coverage identical, every covered pixel within ±1 of the oracle's own lookups over the
// stated coordinate neighbourhood. Exit 0 pass, 1 fail (or a bad input), 2 usage.
#include "cli.hpp"
#include "scene.hpp"   // src/cli/scene
#include "verify.hpp"  // src/cli/scene

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace facetex::cli {
namespace {

std::string g3(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

std::string rgba(const std::uint8_t* c, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += (i ? "," : "") + std::to_string(c[i]);
    return s;
}

Json num_array(const int* v, int n) {
    Json a = Json::array();
    for (int i = 0; i < n; ++i) a.push(Json::number(v[i]));
    return a;
}

Json bytes_array(const std::uint8_t* v, int n) {
    Json a = Json::array();
    for (int i = 0; i < n; ++i) a.push(Json::number(v[i]));
    return a;
}

int run_verify(Args& args, Context& ctx) {
    const auto depth = args.option("--depth");
    const auto diff = args.option("--diff");
    const auto listed = args.option_int("--list", 0, 1000000);
    const auto bits = args.option_int("--subpixel-bits", 1, verify::kSubpixelBits);
    const auto tbits = args.option_int("--subtexel-bits", 1, verify::kSubtexelBits);
    const auto pos = args.positionals(2, 2);
    const std::string& scene_path = pos[0];
    const std::string& image_path = pos[1];

    auto ls = scene::open_scene(scene_path);
    if (!ls) return report(ls.error());
    if (ls->spec.params.wireframe)
        return report(Error(scene_path, "verify: a wireframe overlay has no native tolerance (SPEC.md 7.4)"));
    if (ls->spec.background.a != 0)
        return report(Error(scene_path, "verify: the background's alpha must be 0 (coverage is read from alpha, SPEC.md 7.7)"));
    auto port = load_image(image_path);
    if (!port) return report(port.error());
    const int W = ls->camera.width, H = ls->camera.height;
    if (port->channels != 4)
        return report(Error(image_path, "expected an RGBA PNG whose alpha is coverage (got " +
                                            std::to_string(port->channels) + " channels)"));
    if (port->width != W || port->height != H)
        return report(Error(image_path, "the image is " + std::to_string(port->width) + "x" + std::to_string(port->height) +
                                            ", the scene " + std::to_string(W) + "x" + std::to_string(H)));
    std::vector<float> port_depth;
    if (depth) {
        auto d = verify::read_depth_pfm(*depth, W, H);
        if (!d) return report(d.error());
        port_depth = std::move(*d);
    }
    Framebuffer fb;
    scene::SceneAttributes attrs;
    const int subpixel_bits = bits ? int(*bits) : verify::kSubpixelBits;
    attrs.log_primitives = subpixel_bits < verify::kSubpixelBits;
    if (Status st = scene::render_scene(*ls, fb, ctx.threads, true, &attrs); !st) return report(st.error());
    const int subtexel_bits = tbits ? int(*tbits) : verify::kSubtexelBits;
    const std::vector<verify::Shading> shadings = verify::scene_shadings(*ls, subtexel_bits);

    verify::Inputs in;
    in.oracle = &fb.color;
    in.port = &*port;
    verify::set_scene_inputs(in, *ls, attrs, shadings);
    if (depth) in.oracle_depth = &fb.depth, in.port_depth = &port_depth;
    in.subpixel_bits = subpixel_bits;
    in.subtexel_bits = subtexel_bits;
    in.heat = bool(diff);
    in.max_listed = listed ? std::size_t(*listed) : 20;
    const verify::Report r = verify::verify_native(in);
    if (diff)
        if (Status st = save_png(*diff, r.heat.view()); !st) return report(st.error());

    const std::string unit = r.delta_unit;
    auto delta = [&](double v) { return *r.delta_unit && v >= 0.0 ? g3(v) + unit : std::string("-"); };
    if (ctx.json) {
        Json j = Json::object();
        j.set("scene", Json::string(scene_path));
        j.set("image", Json::string(image_path));
        j.set("width", Json::number(W));
        j.set("height", Json::number(H));
        const bool snap = r.subpixel_bits < verify::kSubpixelBits;
        const bool stated = snap || r.subtexel_bits < verify::kSubtexelBits;
        j.set("tolerance", Json::string(stated ? verify::kSnapTolerance : verify::kNativeTolerance));
        j.set("subpixel_bits", Json::number(r.subpixel_bits));
        j.set("position_eps_px", Json::number(verify::position_eps(r.subpixel_bits)));
        j.set("subtexel_bits", Json::number(r.subtexel_bits));
        j.set("covered", Json::number(double(r.covered)));
        j.set("coverage_mismatch", Json::number(double(r.coverage_mismatch)));
        if (snap) {
            j.set("coverage_allowed", Json::number(double(r.coverage_allowed)));
            j.set("judged_by_candidates", Json::number(double(r.judged_by_candidates)));
        }
        j.set("max_diff_covered", Json::number(r.max_diff_covered));
        j.set("covered_over_1", Json::number(double(r.covered_over_1)));
        j.set("outside_interval", Json::number(double(r.outside_interval)));
        j.set("delta_unit", Json::string(unit));
        j.set("delta_max", Json::number(r.delta_max));
        j.set("delta_over_1", r.delta_over_1 >= 0.0 ? Json::number(r.delta_over_1) : Json::null());
        j.set("eps_needed_px", std::isinf(r.eps_needed_px) ? Json::string(">1/16") : Json::number(r.eps_needed_px));
        if (depth) j.set("depth_max_diff", Json::number(r.depth_max_diff));
        j.set("failing", Json::number(double(r.failing)));
        j.set("failing_bbox", r.failing ? num_array(r.bbox, 4) : Json::null());
        Json list = Json::array();
        for (const verify::FailingPixel& f : r.first) {
            Json p = Json::object();
            p.set("x", Json::number(f.x));
            p.set("y", Json::number(f.y));
            p.set("kind", Json::string(f.coverage ? "coverage" : "interval"));
            p.set("oracle", bytes_array(f.oracle, 4));
            p.set("got", bytes_array(f.got, 4));
            if (!f.coverage) {
                p.set("lo", num_array(f.lo, 3));
                p.set("hi", num_array(f.hi, 3));
            }
            list.push(std::move(p));
        }
        j.set("first_failing", std::move(list));
        j.set("result", Json::string(r.pass() ? "pass" : "fail"));
        out(j.dump() + "\n");
    } else {
        std::string t = "facetex verify: " + image_path + " against " + scene_path + ": " + (r.pass() ? "PASS" : "FAIL") + "\n";
        t += "  covered " + std::to_string(r.covered) + ", coverage mismatches " + std::to_string(r.coverage_mismatch) +
             ", max diff " + std::to_string(r.max_diff_covered) + ", beyond +-1 " + std::to_string(r.covered_over_1) +
             ", outside the interval " + std::to_string(r.outside_interval) + "\n";
        t += "  delta max " + delta(r.delta_max) + ", delta beyond +-1 " + delta(r.delta_over_1) + ", eps needed " +
             (std::isinf(r.eps_needed_px) ? std::string(">1/16") : g3(r.eps_needed_px)) + " px (stated " +
             (r.subpixel_bits < verify::kSubpixelBits
                  ? "2^-" + std::to_string(r.subpixel_bits + 1) + " + 2^-9 = " + g3(verify::position_eps(r.subpixel_bits))
                  : std::string("2^-9 = 0.00195")) +
             ")";
        if (depth) t += ", depth max diff " + g3(r.depth_max_diff);
        t += "\n";
        if (r.subtexel_bits < verify::kSubtexelBits)
            t += "  " + std::to_string(r.subtexel_bits) + " sub-texel bits: texel coordinates within 2^-" +
                 std::to_string(r.subtexel_bits) + " texel\n";
        if (r.subpixel_bits < verify::kSubpixelBits)
            t += "  " + std::to_string(r.subpixel_bits) + " sub-pixel bits: coverage differing where allowed " +
                 std::to_string(r.coverage_allowed) + ", pixels judged against candidate triangles " +
                 std::to_string(r.judged_by_candidates) + "\n";
        if (r.failing) {
            t += "  failing pixels " + std::to_string(r.failing) + ", bounding box x " + std::to_string(r.bbox[0]) + ".." +
                 std::to_string(r.bbox[2]) + ", y " + std::to_string(r.bbox[1]) + ".." + std::to_string(r.bbox[3]) +
                 " (row 0 = top)\n";
            for (const verify::FailingPixel& f : r.first) {
                t += "  (" + std::to_string(f.x) + ", " + std::to_string(f.y) + ") ";
                if (f.coverage) {
                    t += std::string("coverage: oracle ") + (f.oracle[3] ? "covered" : "empty") + ", image " +
                         (f.got[3] ? "covered" : "empty") + "\n";
                } else {
                    int lo[3], hi[3];
                    for (int c = 0; c < 3; ++c) lo[c] = f.lo[c] - 1, hi[c] = f.hi[c] + 1;
                    t += "colour " + rgba(f.got, 3) + " outside [" + std::to_string(lo[0]) + ".." + std::to_string(hi[0]) +
                         ", " + std::to_string(lo[1]) + ".." + std::to_string(hi[1]) + ", " + std::to_string(lo[2]) + ".." +
                         std::to_string(hi[2]) + "] (oracle " + rgba(f.oracle, 3) + ")\n";
                }
            }
            if (r.failing > r.first.size())
                t += "  ... " + std::to_string(r.failing - r.first.size()) + " more\n";
        }
        out(t);
    }
    return r.pass() ? kExitOk : kExitData;
}

RegisterCommand reg_verify({"verify", "check any renderer's image of a scene file against the oracle (SPEC.md 7.4)",
                     "usage: facetex verify S.json GPU.png [--depth GPU.pfm] [--subpixel-bits N] [--subtexel-bits M]\n"
                     "                      [--json] [--diff HEAT.png] [--list N]\n\n"
                     "Renders the scene file S.json (SPEC.md section 7.6) with the reference rasterizer and its\n"
                     "attribute export, then applies the native verdict of SPEC.md section 7.4 to GPU.png (RGBA,\n"
                     "alpha = coverage, row 0 = top, the scene's size): coverage identical (0 pixels covered in one\n"
                     "image only), and every covered pixel within +-1 of the interval of the oracle's own texture\n"
                     "lookups (vertex colour, Lambert factor) over the coordinate neighbourhood the stated\n"
                     "precision allows: per axis 2^-9 px times the oracle's derivatives, 2^-20 relative, 2^-8 texel;\n"
                     "mipmaps: every level GL's allowed LOD approximations select (scale factor between max and sum\n"
                     "of the axis lengths, quad derivatives, 2^-6 level of log2); sRGB: 2^-12 of decode, the encode's\n"
                     "rounding; blending: the interval carried through each pixel's fragments in draw order, +-1 per\n"
                     "blend (SPEC.md section 7.4).\n"
                     "Lists the failing pixels (the first N, default 20; their bounding box).\n\n"
                     "  --depth  the renderer's depth (PFM, as facetex render --depth writes it): reported as\n"
                     "           depth_max_diff over pixels covered by both (not part of the verdict)\n"
                     "  --subpixel-bits N  the renderer's sub-pixel bits (GL_SUBPIXEL_BITS, 1..8; default 8):\n"
                     "           below 8 each vertex may move 2^-(N+1) px more, so the position precision is\n"
                     "           2^-(N+1) + 2^-9 px, coverage may differ where an edge so moved can cross a pixel\n"
                     "           centre, and such pixels are judged against every triangle that may have written\n"
                     "           them (SPEC.md 7.4 \"Fewer sub-pixel bits\")\n"
                     "  --subtexel-bits M  the renderer's filter precision (Vulkan's subTexelPrecisionBits, 1..8;\n"
                     "           default 8): texel coordinates within 2^-M texel instead of 2^-8\n"
                     "  --diff   heat map (RGBA PNG): black = covered in neither, dark grey = within +-1,\n"
                     "           green = beyond +-1 inside the interval, red = outside it (brighter = further),\n"
                     "           magenta = covered in one image only, blue = coverage differs where the\n"
                     "           sub-pixel bits allow it\n"
                     "  --json   one JSON document on stdout (fields: SPEC.md section 7.7)\n"
                     "Exit: 0 pass, 1 fail or a bad input, 2 usage.\n",
                     run_verify});

}  // namespace
}  // namespace facetex::cli
