// facetex image-info FILE [--json]
#include "cli.hpp"

#include "facetex/image.hpp"
#include "facetex/json.hpp"

namespace facetex::cli {
namespace {

int run_image_info(Args& args, Context& ctx) {
    bool json = args.flag("--json") || ctx.json;
    auto pos = args.positionals(1, 1);
    auto info = probe_image(pos[0]);
    if (!info) return report(info.error());
    // The header alone does not prove the file is usable: decode it fully so a truncated or corrupt file is
    // reported here rather than by whichever stage reads it later.
    auto pixels = load_image(pos[0]);
    if (!pixels) return report(pixels.error());
    if (json) {
        Json j = Json::object();
        j.set("file", Json::string(pos[0]));
        j.set("format", Json::string(info->format));
        j.set("width", Json::number(info->width));
        j.set("height", Json::number(info->height));
        j.set("channels", Json::number(info->channels));
        j.set("bit_depth", Json::number(info->bit_depth));
        out(j.dump() + "\n");
    } else {
        out("file: " + pos[0] + "\nformat: " + info->format + "\nwidth: " + std::to_string(info->width) +
            "\nheight: " + std::to_string(info->height) + "\nchannels: " + std::to_string(info->channels) +
            "\nbit_depth: " + std::to_string(info->bit_depth) + "\n");
    }
    return kExitOk;
}

RegisterCommand reg_image_info({"image-info", "print an image file's width, height, channels and bit depth",
                     "usage: facetex image-info FILE [--json]\n\n"
                     "Decodes the whole file to validate it. Exit 1 with a message naming the file when it is missing,\n"
                     "a directory, empty, truncated, not an image, or over the size limit (16384x16384).\n",
                     run_image_info});

}  // namespace
}  // namespace facetex::cli
