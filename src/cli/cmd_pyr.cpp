// facetex pyr down|up IN -o OUT [--levels N]
#include "cli.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/pyramid.hpp"

namespace facetex::cli {
namespace {

int run_pyr(Args& args, Context& ctx) {
    const bool json = args.flag("--json") || ctx.json;
    const auto out_path = args.option("-o");
    const long long levels = args.option_int("--levels", 1, 16).value_or(1);
    auto pos = args.positionals(2, 2);
    if (pos[0] != "down" && pos[0] != "up") throw UsageError("expected 'down' or 'up', got '" + pos[0] + "'");
    if (!out_path) throw UsageError("missing -o OUT");
    auto img = load_image(pos[1]);
    if (!img) return report(img.error());
    Image cur = std::move(*img);
    for (long long k = 0; k < levels; ++k) {
        if (pos[0] == "down") {
            cur = pyr_down(cur.view(), ctx.threads);
        } else {
            if (cur.width > 8192 || cur.height > 8192)
                return report(Error(pos[1], "pyr up: " + std::to_string(cur.width) + "x" + std::to_string(cur.height) +
                                                " would exceed the 16384x16384 image limit"));
            cur = pyr_up(cur.view(), 0, 0, ctx.threads);
        }
    }
    auto st = save_png(*out_path, cur.view());
    if (!st) return report(st.error());
    if (json) {
        Json j = Json::object();
        j.set("direction", Json::string(pos[0]));
        j.set("levels", Json::number(static_cast<double>(levels)));
        j.set("width", Json::number(cur.width));
        j.set("height", Json::number(cur.height));
        j.set("channels", Json::number(cur.channels));
        j.set("output", Json::string(*out_path));
        out(j.dump() + "\n");
    } else {
        ctx.info("wrote " + *out_path + " (" + std::to_string(cur.width) + "x" + std::to_string(cur.height) + ")");
    }
    return kExitOk;
}

RegisterCommand reg_pyr({"pyr", "Gaussian pyramid step down (reduce) or up (expand), OpenCV 4.6 exact",
                     "usage: facetex pyr down|up IN -o OUT [--levels N] [--json]\n\n"
                     "down: N times pyrDown (5-tap binomial, BORDER_REFLECT_101, (S+128)>>8), size ((w+1)/2, (h+1)/2).\n"
                     "up:   N times pyrUp ((S+32)>>6), size (2w, 2h). N defaults to 1 (1..16).\n"
                     "Bytes equal cv::pyrDown / cv::pyrUp (SPEC.md section 4.1). The output is a PNG.\n",
                     run_pyr});

}  // namespace
}  // namespace facetex::cli
