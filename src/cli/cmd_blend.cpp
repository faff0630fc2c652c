// facetex blend --image A --mask MA --image B --mask MB [...] [--levels N] [--gain auto|g1,g2,...] -o OUT [--json]
#include "cli.hpp"

#include "facetex/blend.hpp"
#include "facetex/image.hpp"
#include "facetex/json.hpp"

namespace facetex::cli {
namespace {

int run_blend(Args& args, Context& ctx) {
    const bool json = args.flag("--json") || ctx.json;
    const auto images = args.options("--image");
    const auto masks = args.options("--mask");
    const auto offsets = args.options("--offset");
    const auto out_path = args.option("-o");
    const auto uncovered_path = args.option("--uncovered");
    const auto valid_path = args.option("--valid");
    const auto canvas = args.option("--canvas");
    const auto gain = args.option("--gain");
    const std::string model = args.option_or("--gain-model", "facetex");
    const bool per_channel = args.flag("--per-channel");
    const long long levels = args.option_int("--levels", 1, kMaxBlendLevels).value_or(0);
    args.positionals(0, 0);
    if (images.empty()) throw UsageError("at least one --image is required");
    if (masks.size() != images.size())
        throw UsageError(std::to_string(images.size()) + " --image but " + std::to_string(masks.size()) +
                         " --mask (give one mask per image, in the same order)");
    if (!offsets.empty() && offsets.size() != images.size())
        throw UsageError("give --offset X,Y for every image or for none");
    if (images.size() > static_cast<std::size_t>(kMaxBlendLayers))
        throw UsageError("at most " + std::to_string(kMaxBlendLayers) + " images");
    if (!out_path) throw UsageError("missing -o OUT");
    if (model != "facetex" && model != "opencv") throw UsageError("--gain-model must be facetex or opencv");

    std::vector<Image> imgs, msks;
    imgs.reserve(images.size());
    msks.reserve(images.size());
    std::vector<BlendLayer> layers;
    for (std::size_t i = 0; i < images.size(); ++i) {
        auto img = load_image(images[i]);
        if (!img) return report(img.error());
        auto m = load_image(masks[i], 1);
        if (!m) return report(m.error());
        if (m->width != img->width || m->height != img->height)
            return report(Error(masks[i], "mask is " + std::to_string(m->width) + "x" + std::to_string(m->height) +
                                              ", image " + images[i] + " is " + std::to_string(img->width) + "x" +
                                              std::to_string(img->height)));
        if (!imgs.empty() && img->channels != imgs[0].channels)
            return report(Error(images[i], "has " + std::to_string(img->channels) + " channels, " + images[0] +
                                               " has " + std::to_string(imgs[0].channels)));
        imgs.push_back(std::move(*img));
        msks.push_back(std::move(*m));
        BlendLayer l;
        l.image = imgs.back().view();
        l.mask8 = msks.back().view();
        if (!offsets.empty()) {
            auto v = parse_double_list(offsets[i]);
            if (!v || v->size() != 2 || (*v)[0] != static_cast<int>((*v)[0]) || (*v)[1] != static_cast<int>((*v)[1]) ||
                (*v)[0] < 0 || (*v)[1] < 0)
                throw UsageError("--offset '" + offsets[i] + "': expected X,Y (non-negative integers)");
            l.x = static_cast<int>((*v)[0]);
            l.y = static_cast<int>((*v)[1]);
        }
        layers.push_back(l);
    }
    BlendOptions o;
    o.levels = static_cast<int>(levels);
    o.threads = ctx.threads;
    if (canvas) {
        auto sz = parse_size(*canvas);
        if (!sz) throw UsageError("--canvas '" + *canvas + "': expected WxH");
        o.canvas_width = sz->first;
        o.canvas_height = sz->second;
    } else if (!offsets.empty()) {
        for (const auto& l : layers) {
            o.canvas_width = std::max(o.canvas_width, l.x + l.image.width);
            o.canvas_height = std::max(o.canvas_height, l.y + l.image.height);
        }
    }
    Image valid;
    if (valid_path) {
        auto v = load_image(*valid_path, 1);
        if (!v) return report(v.error());
        valid = std::move(*v);
        o.valid = valid.view();
    }
    std::vector<std::array<double, 4>> gains;
    if (gain) {
        if (*gain == "auto") {
            auto stats = overlap_stats(layers, o);
            if (!stats) return report(stats.error());
            GainSolveOptions so;
            so.model = model == "opencv" ? GainModel::opencv : GainModel::facetex;
            so.per_channel = per_channel;
            auto g = solve_gains(static_cast<int>(layers.size()), imgs[0].channels, *stats, so);
            if (!g) return report(g.error());
            gains = *g;
        } else {
            auto v = parse_double_list(*gain);
            if (!v || v->size() != layers.size())
                throw UsageError("--gain '" + *gain + "': expected auto or " + std::to_string(layers.size()) +
                                 " comma-separated gains");
            for (double g : *v) {
                if (!(g >= 0.0 && g <= 16.0)) throw UsageError("--gain: each gain must be in [0, 16]");
                gains.push_back({g, g, g, 1.0});
            }
        }
        for (const auto& g : gains) {
            LayerGain q;
            for (int c = 0; c < 3; ++c) q.q[static_cast<std::size_t>(c)] = quantize_gain(g[static_cast<std::size_t>(c)]);
            o.gains.push_back(q);
        }
    }
    ctx.progress("blending " + std::to_string(layers.size()) + " images");
    auto r = blend_multiband(layers, o);
    if (!r) return report(r.error());
    auto st = save_png(*out_path, r->image.view());
    if (!st) return report(st.error());
    if (uncovered_path) {
        st = save_png(*uncovered_path, r->uncovered.view());
        if (!st) return report(st.error());
    }
    if (json) {
        Json j = Json::object();
        j.set("output", Json::string(*out_path));
        j.set("width", Json::number(r->image.width));
        j.set("height", Json::number(r->image.height));
        j.set("channels", Json::number(r->image.channels));
        j.set("images", Json::number(static_cast<double>(layers.size())));
        j.set("levels", Json::number(r->levels));
        Json ga = Json::array();
        for (std::size_t i = 0; i < layers.size(); ++i) {
            Json gi = Json::array();
            for (int c = 0; c < std::min(3, imgs[0].channels); ++c)
                gi.push(Json::number(gains.empty() ? 1.0 : o.gains[i].q[static_cast<std::size_t>(c)] / 65536.0));
            ga.push(gi);
        }
        j.set("gains", ga);
        j.set("uncovered_pixels", Json::number(static_cast<double>(r->uncovered_count)));
        out(j.dump() + "\n");
    } else {
        ctx.info("wrote " + *out_path + " (" + std::to_string(r->image.width) + "x" + std::to_string(r->image.height) +
                 ", " + std::to_string(r->levels) + " levels, " + std::to_string(r->uncovered_count) +
                 " uncovered pixels)");
    }
    return kExitOk;
}

RegisterCommand reg_blend({"blend", "multi-band (Laplacian pyramid) blend of images with weight masks, with gains",
                     "usage: facetex blend --image A --mask MA --image B --mask MB [...] [--levels N]\n"
                     "                     [--gain auto|g1,g2,...] [--gain-model facetex|opencv] [--per-channel]\n"
                     "                     [--offset X,Y ...] [--canvas WxH] [--valid V.png] [--uncovered U.png]\n"
                     "                     -o OUT [--json]\n\n"
                     "Blends N images (same channel count) with 8-bit weight masks (grey PNGs, image size) by\n"
                     "multi-band blending with integer Laplacian pyramids (SPEC.md section 4.2). --levels: bands\n"
                     "including the residual (1 = per-pixel weighted average; default from the canvas size).\n"
                     "--gain auto fits exposure gains over the overlaps (section 4.3; --gain-model opencv uses\n"
                     "cv::detail::GainCompensator's equations); --gain g1,g2,... applies manual gains (1.0 = identity).\n"
                     "--offset places each image on the canvas (default: all at 0,0; the canvas is the bounding box\n"
                     "unless --canvas is given). Pixels with zero total weight are 0 in OUT and 255 in --uncovered.\n"
                     "--json reports levels, gains and the number of uncovered pixels.\n",
                     run_blend});

}  // namespace
}  // namespace facetex::cli
