// The setup of multi-band blending shared by the fast and the reference path (blend_internal.hpp): checked
// inputs, frames, gain tables; gain quantisation and the default level count (facetex/blend.hpp).
#include "blend_internal.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace facetex {

std::uint32_t quantize_gain(double g) {
    assert(std::isfinite(g));
    const double c = std::clamp(g, 0.0, 16.0);
    return static_cast<std::uint32_t>(std::floor((c * 65536.0) + 0.5));
}

Image apply_gains(ConstImageView img, const LayerGain& gain) {
    Image out = to_image(img);
    const int cc = std::min(out.channels, 3);
    for (std::size_t i = 0; i < out.data.size(); ++i) {
        const int c = static_cast<int>(i % static_cast<std::size_t>(out.channels));
        if (c < cc) out.data[i] = apply_gain(out.data[i], gain.q[static_cast<std::size_t>(c)]);
    }
    return out;
}

int default_blend_levels(int w, int h) {
    int m = std::min(w, h), levels = 1;
    while (m > 16 && levels < 8) {
        m = (m + 1) / 2;
        ++levels;
    }
    return levels;
}

namespace blend_detail {

namespace {

std::string layer_name(std::size_t i) { return "blend layer " + std::to_string(i); }

}  // namespace

Result<Setup> prepare(const std::vector<BlendLayer>& layers, const BlendOptions& o, bool use_levels) {
    Setup s;
    if (layers.empty()) return Error("blend: no layers (expected at least one image with a mask)");
    if (layers.size() > static_cast<std::size_t>(kMaxBlendLayers))
        return Error("blend: " + std::to_string(layers.size()) + " layers, at most " +
                     std::to_string(kMaxBlendLayers) + " are supported");
    s.cw = o.canvas_width;
    s.ch = o.canvas_height;
    if (s.cw == 0 && s.ch == 0) {
        s.cw = layers[0].image.width;
        s.ch = layers[0].image.height;
    }
    if (s.cw <= 0 || s.ch <= 0)
        return Error("blend: canvas " + std::to_string(s.cw) + "x" + std::to_string(s.ch) + " is empty");
    s.cn = layers[0].image.channels;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const BlendLayer& l = layers[i];
        if (l.image.empty() || l.image.data == nullptr) return Error(layer_name(i), "image is empty");
        if (l.image.channels != s.cn)
            return Error(layer_name(i), "has " + std::to_string(l.image.channels) + " channels, layer 0 has " +
                                            std::to_string(s.cn));
        const bool m8 = l.mask8.data != nullptr, m16 = l.mask16.data != nullptr;
        if (m8 == m16) return Error(layer_name(i), "needs exactly one weight mask (8-bit or 16-bit)");
        const int mw = m8 ? l.mask8.width : l.mask16.width, mh = m8 ? l.mask8.height : l.mask16.height;
        const int mc = m8 ? l.mask8.channels : l.mask16.channels;
        if (mw != l.image.width || mh != l.image.height || mc != 1)
            return Error(layer_name(i), "mask is " + std::to_string(mw) + "x" + std::to_string(mh) + "x" +
                                            std::to_string(mc) + ", expected " + std::to_string(l.image.width) +
                                            "x" + std::to_string(l.image.height) + "x1 (the image size, 1 channel)");
        if (l.x < 0 || l.y < 0 || l.x > s.cw - l.image.width || l.y > s.ch - l.image.height)
            return Error(layer_name(i), "image " + std::to_string(l.image.width) + "x" +
                                            std::to_string(l.image.height) + " at (" + std::to_string(l.x) + "," +
                                            std::to_string(l.y) + ") does not lie inside the " +
                                            std::to_string(s.cw) + "x" + std::to_string(s.ch) + " canvas");
    }
    if (o.valid.data != nullptr && (o.valid.width != s.cw || o.valid.height != s.ch || o.valid.channels != 1))
        return Error("blend: valid mask is " + std::to_string(o.valid.width) + "x" + std::to_string(o.valid.height) +
                     "x" + std::to_string(o.valid.channels) + ", expected the canvas size " + std::to_string(s.cw) +
                     "x" + std::to_string(s.ch) + "x1");
    if (use_levels) {
        s.levels = o.levels == 0 ? default_blend_levels(s.cw, s.ch) : o.levels;
        if (s.levels < 1 || s.levels > kMaxBlendLevels)
            return Error("blend: levels " + std::to_string(o.levels) + " out of range 1.." +
                         std::to_string(kMaxBlendLevels));
        if (!o.gains.empty() && o.gains.size() != layers.size())
            return Error("blend: " + std::to_string(o.gains.size()) + " gains given for " +
                         std::to_string(layers.size()) + " layers");
    }
    const int a = 1 << (s.levels - 1);
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const BlendLayer& l = layers[i];
        Frame f;
        f.x0 = (l.x / a) * a;
        f.y0 = (l.y / a) * a;
        const long long x1 = std::min<long long>(s.cw, (static_cast<long long>(l.x) + l.image.width + a - 1) / a * a);
        const long long y1 = std::min<long long>(s.ch, (static_cast<long long>(l.y) + l.image.height + a - 1) / a * a);
        f.w = static_cast<int>(x1 - f.x0);
        f.h = static_cast<int>(y1 - f.y0);
        s.frames.push_back(f);
        std::array<std::array<std::uint8_t, 256>, 4> lut{};
        for (int c = 0; c < 4; ++c)
            for (int v = 0; v < 256; ++v) {
                const bool scaled = use_levels && !o.gains.empty() && c < 3;
                lut[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)] =
                    scaled ? apply_gain(static_cast<std::uint8_t>(v), o.gains[i].q[static_cast<std::size_t>(c)])
                           : static_cast<std::uint8_t>(v);
            }
        bool ident = true;
        for (int c = 0; c < 4; ++c)
            for (int v = 0; v < 256; ++v) ident = ident && lut[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)] == v;
        s.lut.push_back(lut);
        s.identity.push_back(ident);
    }
    return s;
}

BlendResult make_result(int cw, int ch, int cn, int levels) {
    BlendResult r;
    r.image = Image(cw, ch, cn);
    r.uncovered = Image(cw, ch, 1);
    r.levels = levels;
    return r;
}

}  // namespace blend_detail

}  // namespace facetex
