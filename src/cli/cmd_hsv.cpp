// facetex hsv IN -o OUT.png [--full] [--inverse]
#include "cli.hpp"

#include "facetex/color.hpp"
#include "facetex/image.hpp"

namespace facetex::cli {
namespace {

int run_hsv(Args& args, Context& ctx) {
    bool full = args.flag("--full");
    bool inverse = args.flag("--inverse");
    auto outp = args.option("-o");
    if (!outp) outp = args.option("--output");
    auto pos = args.positionals(1, 1);
    if (!outp) throw UsageError("missing -o OUT.png");
    auto img = load_image(pos[0]);
    if (!img) return report(img.error());
    if (img->channels < 3)
        return report(Error(pos[0], "expected an RGB or RGBA image, got " + std::to_string(img->channels) +
                                        " channel(s)"));
    const HueRange range = full ? HueRange::full256 : HueRange::deg180;
    Image out_img;
    if (inverse) {
        Image rgb3 = img->channels == 3 ? std::move(*img) : Image(img->width, img->height, 3);
        if (img->channels == 4)
            for (std::size_t i = 0; i < rgb3.data.size() / 3; ++i)
                for (int c = 0; c < 3; ++c) rgb3.data[3 * i + c] = img->data[4 * i + c];
        out_img = hsv_to_rgb(rgb3.view(), range, ctx.threads);
    } else {
        out_img = rgb_to_hsv(img->view(), range, ctx.threads);
    }
    auto st = save_png(*outp, out_img.view());
    if (!st) return report(st.error());
    ctx.info("wrote " + *outp + " (" + std::to_string(out_img.width) + "x" + std::to_string(out_img.height) +
             ", " + (inverse ? "RGB" : "H,S,V in R,G,B") + ", kernel " + hsv_kernel_name() + ")");
    return kExitOk;
}

RegisterCommand reg_hsv({"hsv", "convert RGB to OpenCV-exact 8-bit HSV (H,S,V bytes written into R,G,B)",
                     "usage: facetex hsv IN -o OUT.png [--full] [--inverse]\n\n"
                     "Writes H, S, V of every pixel into the R, G, B bytes of OUT.png, bit-exact with OpenCV 4.6\n"
                     "cv::cvtColor(COLOR_RGB2HSV): H = hue/2 in 0..179, S and V in 0..255. --full uses\n"
                     "COLOR_RGB2HSV_FULL (H = hue*256/360, 0..255). Alpha is dropped.\n"
                     "--inverse reads H,S,V from R,G,B and writes RGB (OpenCV's scalar, rounding definition of\n"
                     "COLOR_HSV2RGB; with --full, COLOR_HSV2RGB_FULL, where H 255 means 360 degrees).\n",
                     run_hsv});

}  // namespace
}  // namespace facetex::cli
