// facetex segment IN -o MATTE.png [--method bht|otsu|fixed] [--key R,G,B] [--threshold T] [--cutout OUT.png]
//                  [--despill] [--json] ...
#include "cli.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/segment.hpp"

#include <cstdio>

namespace facetex::cli {
namespace {

int run_segment(Args& args, Context& ctx) {
    bool json = args.flag("--json") || ctx.json;
    auto outp = args.option("-o");
    if (!outp) outp = args.option("--output");
    auto cut = args.option("--cutout");
    auto dist = args.option("--distance");
    SegmentOptions o;
    o.threads = ctx.threads;
    o.despill = args.flag("--despill");
    if (auto m = args.option("--method")) {
        if (*m == "otsu") o.method = ThresholdMethod::otsu;
        else if (*m == "bht") o.method = ThresholdMethod::bht;
        else if (*m == "fixed") o.method = ThresholdMethod::fixed;
        else throw UsageError("option --method: expected otsu, bht or fixed, got '" + *m + "'");
    }
    if (auto t = args.option_int("--threshold", 0, 254)) {
        if (args.option("--method") && o.method != ThresholdMethod::fixed)
            throw UsageError("option --threshold needs --method fixed (or no --method)");
        o.method = ThresholdMethod::fixed;
        o.threshold = static_cast<int>(*t);
    } else if (o.method == ThresholdMethod::fixed) {
        throw UsageError("--method fixed needs --threshold T");
    }
    if (auto m = args.option("--measure")) {
        if (*m == "hue") o.measure = KeyMeasure::hue;
        else if (*m == "chroma") o.measure = KeyMeasure::chroma;
        else if (*m == "distance") o.measure = KeyMeasure::distance;
        else throw UsageError("option --measure: expected hue, chroma or distance, got '" + *m + "'");
    }
    if (auto k = args.option("--key")) {
        auto v = parse_double_list(*k);
        if (!v || v->size() != 3) throw UsageError("option --key: expected R,G,B, got '" + *k + "'");
        std::array<std::uint8_t, 3> key{};
        for (int c = 0; c < 3; ++c) {
            double x = (*v)[static_cast<std::size_t>(c)];
            if (x < 0 || x > 255 || x != static_cast<double>(static_cast<int>(x)))
                throw UsageError("option --key: components must be integers 0..255, got '" + *k + "'");
            key[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(x);
        }
        o.key = key;
    }
    o.connectivity = static_cast<int>(args.option_int("--connectivity", 4, 8).value_or(8));
    if (o.connectivity != 4 && o.connectivity != 8) throw UsageError("option --connectivity: expected 4 or 8");
    o.border = static_cast<int>(args.option_int("--border", 0, 4096).value_or(0));
    o.open_radius = static_cast<int>(args.option_int("--open", 0, 64).value_or(0));
    o.close_radius = static_cast<int>(args.option_int("--close", 0, 64).value_or(0));
    o.soft_radius = static_cast<int>(args.option_int("--soft-radius", 0, 64).value_or(o.soft_radius));
    o.soft_width = static_cast<int>(args.option_int("--soft-width", 1, 255).value_or(o.soft_width));
    o.min_saturation = static_cast<int>(args.option_int("--min-saturation", 0, 255).value_or(o.min_saturation));
    o.min_value = static_cast<int>(args.option_int("--min-value", 0, 255).value_or(o.min_value));
    if (args.flag("--all-components")) o.keep_largest = false;
    if (args.flag("--no-fill-holes")) o.fill_holes = false;
    auto pos = args.positionals(1, 1);
    if (!outp) throw UsageError("missing -o MATTE.png");
    o.make_cutout = cut.has_value();

    auto img = load_image(pos[0]);
    if (!img) return report(img.error());
    if (img->channels < 3)
        return report(Error(pos[0], "expected an RGB or RGBA image, got " + std::to_string(img->channels) +
                                        " channel(s)"));
    auto r = segment_green_screen(img->view(), o);
    if (!r) return report(Error(pos[0], r.error().message));
    if (auto st = save_png(*outp, r->matte.view()); !st) return report(st.error());
    if (cut)
        if (auto st = save_png(*cut, r->cutout.view()); !st) return report(st.error());
    if (dist)
        if (auto st = save_png(*dist, r->distance.view()); !st) return report(st.error());
    const SegmentReport& rep = r->report;
    if (json) {
        Json j = Json::object();
        j.set("input", Json::string(pos[0]));
        j.set("width", Json::number(img->width));
        j.set("height", Json::number(img->height));
        Json key = Json::array();
        for (auto c : rep.key) key.push(Json::number(c));
        j.set("key", key);
        Json khsv = Json::array();
        for (int c : {int(rep.key_hsv.h), int(rep.key_hsv.s), int(rep.key_hsv.v)}) khsv.push(Json::number(c));
        j.set("key_hsv", khsv);
        j.set("key_estimated", Json::boolean(rep.key_estimated));
        if (rep.key_estimated) {
            j.set("border", Json::number(rep.border));
            j.set("border_key_fraction", Json::number(rep.border_key_fraction));
        }
        j.set("measure", Json::string(to_string(rep.measure)));
        j.set("method", Json::string(to_string(rep.method)));
        j.set("threshold", Json::number(rep.threshold));
        Json ramp = Json::array();
        ramp.push(Json::number(rep.ramp_lo));
        ramp.push(Json::number(rep.ramp_hi));
        j.set("soft_ramp", ramp);
        j.set("soft_pixels", Json::number(static_cast<double>(rep.soft_pixels)));
        j.set("components", Json::number(rep.components));
        j.set("holes_filled", Json::number(rep.holes_filled));
        j.set("foreground_pixels", Json::number(static_cast<double>(rep.foreground_pixels)));
        j.set("foreground_fraction", Json::number(rep.foreground_fraction));
        j.set("despill", Json::boolean(o.despill));
        j.set("matte", Json::string(*outp));
        j.set("cutout", cut ? Json::string(*cut) : Json::null());
        out(j.dump() + "\n");
    } else {
        char frac[32];
        std::snprintf(frac, sizeof frac, "%.6f", rep.foreground_fraction);
        out("key: " + std::to_string(rep.key[0]) + "," + std::to_string(rep.key[1]) + "," +
            std::to_string(rep.key[2]) + (rep.key_estimated ? " (estimated from the border)" : " (given)") +
            "\nkey hsv: " + std::to_string(rep.key_hsv.h) + "," + std::to_string(rep.key_hsv.s) + "," +
            std::to_string(rep.key_hsv.v) + "\nmeasure: " + to_string(rep.measure) + "\nthreshold: " +
            std::to_string(rep.threshold) + " (" + to_string(rep.method) + ")\nsoft ramp: " +
            std::to_string(rep.ramp_lo) + ".." + std::to_string(rep.ramp_hi) + "\ncomponents: " +
            std::to_string(rep.components) + "\nholes filled: " + std::to_string(rep.holes_filled) +
            "\nforeground: " + std::to_string(rep.foreground_pixels) + " pixels (" + frac + ")\n");
    }
    return kExitOk;
}

RegisterCommand reg_segment({"segment", "green-screen keying: matte, cut-out and report",
                     "usage: facetex segment IN -o MATTE.png [--method bht|otsu|fixed] [--key R,G,B] [--threshold T]\n"
                     "                       [--cutout OUT.png] [--despill] [--json]\n"
                     "                       [--measure hue|chroma|distance] [--border N] [--connectivity 4|8]\n"
                     "                       [--open R] [--close R] [--soft-radius R] [--soft-width W]\n"
                     "                       [--min-saturation S] [--min-value V] [--all-components]\n"
                     "                       [--no-fill-holes] [--distance D.png]\n\n"
                     "Writes an 8-bit matte (0 background .. 255 foreground) of IN (RGB or RGBA). The key colour\n"
                     "is the median of the image border unless --key is given; an estimated key must be\n"
                     "saturated green. Each pixel gets a key distance D (0..255, --distance writes it): chroma\n"
                     "(default: D = (255 - (G - max(R,B))) / 2 for a green key), hue (circular hue distance\n"
                     "with saturation/value gates), or, for a neutral key such as a dark backdrop, the largest\n"
                     "channel difference. Foreground is D > T, with T from Otsu (default), BHT, or --threshold\n"
                     "(implies --method fixed). Cleanup: optional open/close (square windows), keep the largest\n"
                     "component (8-connected by default), fill holes. A soft alpha ramp (default 2 px, D +-16)\n"
                     "covers the boundary. --cutout writes RGBA (alpha = matte); --despill limits the key's\n"
                     "channel: G <- min(G, max(R,B)). --json prints key, thresholds, foreground fraction and\n"
                     "component count. Exit 1 with \"no green background detected: ...\" or \"no foreground\n"
                     "found: ...\" when keying is impossible. Formulas: SPEC.md section 2.5.\n",
                     run_segment});

}  // namespace
}  // namespace facetex::cli
