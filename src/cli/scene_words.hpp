// The scene words of the render command lines (`facetex render` and the GL variant `facetex-gl`, which take
// the same options): each option word parsed once, here at the edge, into the renderer's enum classes
// (facetex/raster.hpp), so the library never sees a string mode.
//
// Header-only on purpose: facetex-gl (tools/gl) and the raster tests use it without linking the CLI's
// executable sources (src/cli/*.cpp build only the `facetex` program), and it is only the table below.
#pragma once

#include "facetex/common.hpp"
#include "facetex/raster.hpp"

#include <string>

namespace facetex::cli {

// The words as given: filter nearest|bilinear, wrap repeat|clamp|mirror, cull none|back|front,
// shade unlit|color|flat|lambert (the defaults are RenderParams' defaults).
struct SceneWords {
    std::string filter = "bilinear", wrap = "repeat", cull = "none", shade = "unlit";
};

// Sets rp.sampler.filter, rp.sampler.wrap, rp.cull and rp.shade from the words. On an unknown word the error's
// file is the option ("--filter", ...), its message what was expected; rp may then be partly set.
inline Status apply_scene_words(const SceneWords& w, RenderParams& rp) {
    if (w.filter == "nearest") rp.sampler.filter = Filter::nearest;
    else if (w.filter == "bilinear") rp.sampler.filter = Filter::bilinear;
    else return Error("--filter", "expected nearest or bilinear");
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
    return Status::success();
}

}  // namespace facetex::cli
