// facetex compare A.png B.png [--tolerance N] [--diff DIFF.png] [--json]
#include "cli.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"

#include <cmath>

namespace facetex::cli {
namespace {

int run_compare(Args& args, Context& ctx) {
    bool json = args.flag("--json") || ctx.json;
    long long tolerance = args.option_int("--tolerance", 0, 255).value_or(0);
    auto diff_path = args.option("--diff");
    long long scale = args.option_int("--diff-scale", 1, 255).value_or(32);
    auto pos = args.positionals(2, 2);
    auto a = load_image(pos[0]);
    if (!a) return report(a.error());
    auto b = load_image(pos[1]);
    if (!b) return report(b.error());
    ImageDiff d = compare_images(a->view(), b->view());
    if (!d.same_shape) {
        return report(Error(pos[1], "shape " + std::to_string(b->width) + "x" + std::to_string(b->height) + "x" +
                                        std::to_string(b->channels) + " differs from " + pos[0] + " (" +
                                        std::to_string(a->width) + "x" + std::to_string(a->height) + "x" +
                                        std::to_string(a->channels) + ")"));
    }
    if (diff_path) {
        Image heat = diff_heatmap(a->view(), b->view(), static_cast<int>(scale));
        auto st = save_png(*diff_path, heat.view());
        if (!st) return report(st.error());
    }
    const bool pass = d.max_abs_diff <= tolerance;
    if (json) {
        Json j = Json::object();
        j.set("a", Json::string(pos[0]));
        j.set("b", Json::string(pos[1]));
        j.set("width", Json::number(a->width));
        j.set("height", Json::number(a->height));
        j.set("channels", Json::number(a->channels));
        j.set("pixels", Json::number(static_cast<double>(d.pixels_total)));
        j.set("pixels_differing", Json::number(static_cast<double>(d.pixels_differing)));
        j.set("max_abs_diff", Json::number(d.max_abs_diff));
        j.set("mse", Json::number(d.mse));
        j.set("psnr", std::isfinite(d.psnr) ? Json::number(d.psnr) : Json::string("inf"));
        if (d.pixels_differing) {
            Json bb = Json::array();
            for (int v : {d.bbox_x0, d.bbox_y0, d.bbox_x1, d.bbox_y1}) bb.push(Json::number(v));
            j.set("bbox", bb);
            Json first = Json::array();
            first.push(Json::number(d.first_x));
            first.push(Json::number(d.first_y));
            j.set("first", first);
        } else {
            j.set("bbox", Json::null());
        }
        j.set("tolerance", Json::number(static_cast<double>(tolerance)));
        j.set("pass", Json::boolean(pass));
        out(j.dump() + "\n");
    } else {
        std::string s = "size: " + std::to_string(a->width) + "x" + std::to_string(a->height) + "x" +
                        std::to_string(a->channels) + "\npixels differing: " + std::to_string(d.pixels_differing) +
                        " of " + std::to_string(d.pixels_total) + "\nmax abs diff: " +
                        std::to_string(d.max_abs_diff) + "\npsnr: ";
        if (std::isfinite(d.psnr)) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.3f dB", d.psnr);
            s += buf;
        } else {
            s += "inf";
        }
        s += "\n";
        if (d.pixels_differing)
            s += "bbox: x " + std::to_string(d.bbox_x0) + ".." + std::to_string(d.bbox_x1) + ", y " +
                 std::to_string(d.bbox_y0) + ".." + std::to_string(d.bbox_y1) + " (first at " +
                 std::to_string(d.first_x) + "," + std::to_string(d.first_y) + ")\n";
        s += pass ? "result: pass\n" : "result: FAIL (max diff " + std::to_string(d.max_abs_diff) + " > tolerance " +
                                           std::to_string(tolerance) + ")\n";
        out(s);
    }
    return pass ? kExitOk : kExitData;
}

RegisterCommand reg_compare({"compare", "compare two images pixel by pixel (oracle vs GPU output)",
                     "usage: facetex compare A.png B.png [--tolerance N] [--diff DIFF.png] [--diff-scale S] [--json]\n\n"
                     "Reports the number of differing pixels, the maximum absolute channel difference, MSE,\n"
                     "PSNR (MAX=255) and the bounding box (inclusive, row 0 = top) of the differences.\n"
                     "--diff writes a heat-map: black = equal, blue..red = |A-B| up to S (default 32).\n"
                     "Exit 0 when the max difference <= tolerance (default 0), 1 otherwise or on a size mismatch.\n",
                     run_compare});

}  // namespace
}  // namespace facetex::cli
