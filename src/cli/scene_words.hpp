// The scene words of the render command lines (`facetex render` and the GL variant `facetex-gl`, which take
// the same options): each option word parsed once, here at the edge, into the renderer's enum classes
// (facetex/raster.hpp), so the library never sees a string mode.
//
// Header-only on purpose: facetex-gl (tools/gl) and the raster tests use it without linking the CLI's
// executable sources (src/cli/*.cpp build only the `facetex` program), and it is only the table below.
#pragma once

#include "facetex/common.hpp"
#include "facetex/raster.hpp"

#include <cstdlib>
#include <string>

namespace facetex::cli {

// The words as given: filter nearest|bilinear|trilinear|nearest-mipmap-nearest|linear-mipmap-nearest|
// nearest-mipmap-linear|linear-mipmap-linear (trilinear = linear-mipmap-linear), wrap repeat|clamp|mirror,
// cull none|back|front, shade unlit|color|flat|lambert, srgb none|texture|target|both, blend none|alpha,
// lod_bias / min_lod / max_lod decimal numbers (levels; the defaults are RenderParams' defaults).
struct SceneWords {
    std::string filter = "bilinear", wrap = "repeat", cull = "none", shade = "unlit";
    std::string srgb = "none", blend = "none", lod_bias = "0", min_lod = "-1000", max_lod = "1000";
};

// A decimal number for a scene word: the whole string, finite, within [lo, hi].
inline bool parse_scene_number(const std::string& s, double lo, double hi, float& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !(v >= lo && v <= hi)) return false;
    out = static_cast<float>(v);
    return true;
}

// Sets rp.sampler (filter, wrap, mip filter, LOD bias and clamp), rp.cull, rp.shade, rp.srgb_texture,
// rp.srgb_target and rp.blend from the words. On an unknown word the error's file is the option ("--filter",
// ...), its message what was expected; rp may then be partly set.
inline Status apply_scene_words(const SceneWords& w, RenderParams& rp) {
    struct FilterWord {
        const char* word;
        Filter filter;
        MipFilter mip;
    };
    static const FilterWord filters[] = {
        {"nearest", Filter::nearest, MipFilter::none},
        {"bilinear", Filter::bilinear, MipFilter::none},
        {"trilinear", Filter::bilinear, MipFilter::linear},
        {"nearest-mipmap-nearest", Filter::nearest, MipFilter::nearest},
        {"linear-mipmap-nearest", Filter::bilinear, MipFilter::nearest},
        {"nearest-mipmap-linear", Filter::nearest, MipFilter::linear},
        {"linear-mipmap-linear", Filter::bilinear, MipFilter::linear},
    };
    bool found = false;
    for (const FilterWord& f : filters)
        if (w.filter == f.word) {
            rp.sampler.filter = f.filter;
            rp.sampler.mip = f.mip;
            found = true;
        }
    if (!found)
        return Error("--filter", "expected nearest, bilinear, trilinear, nearest-mipmap-nearest, linear-mipmap-nearest, "
                                 "nearest-mipmap-linear or linear-mipmap-linear");
    if (w.wrap == "repeat") rp.sampler.wrap = Wrap::repeat;
    else if (w.wrap == "clamp") rp.sampler.wrap = Wrap::clamp;
    else if (w.wrap == "mirror") rp.sampler.wrap = Wrap::mirror;
    else return Error("--wrap", "expected repeat, clamp or mirror");
    if (w.cull == "none") rp.cull = Cull::none;
    else if (w.cull == "back") rp.cull = Cull::back;
    else if (w.cull == "front") rp.cull = Cull::front;
    else return Error("--cull", "expected none, back or front");
    if (w.shade == "unlit") rp.shade = Shade::unlit;
    else if (w.shade == "color") rp.shade = Shade::color;
    else if (w.shade == "flat") rp.shade = Shade::flat;
    else if (w.shade == "lambert") rp.shade = Shade::lambert;
    else return Error("--shade", "expected unlit, color, flat or lambert");
    if (w.srgb == "none" || w.srgb == "texture" || w.srgb == "target" || w.srgb == "both") {
        rp.srgb_texture = w.srgb == "texture" || w.srgb == "both";
        rp.srgb_target = w.srgb == "target" || w.srgb == "both";
    } else {
        return Error("--srgb", "expected none, texture, target or both");
    }
    if (w.blend == "none") rp.blend = Blend::none;
    else if (w.blend == "alpha") rp.blend = Blend::alpha;
    else return Error("--blend", "expected none or alpha");
    if (!parse_scene_number(w.lod_bias, -16.0, 16.0, rp.sampler.lod_bias))
        return Error("--lod-bias", "expected a number of levels in [-16, 16]");
    if (!parse_scene_number(w.min_lod, -1000.0, 1000.0, rp.sampler.min_lod))
        return Error("--min-lod", "expected a number of levels in [-1000, 1000]");
    if (!parse_scene_number(w.max_lod, -1000.0, 1000.0, rp.sampler.max_lod))
        return Error("--max-lod", "expected a number of levels in [-1000, 1000]");
    if (!(rp.sampler.min_lod <= rp.sampler.max_lod)) return Error("--max-lod", "must not be below --min-lod");
    return Status::success();
}

}  // namespace facetex::cli
