// The framebuffer planes (colour, depth, triangle id; row 0 = top) and the depth plane's PFM export.
#include "facetex/raster.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <string>

namespace facetex {

Framebuffer::Framebuffer(int w, int h, Rgba8 background) : color(w, h, 4) {
    assert(w >= 1 && h >= 1 && w <= raster_limits::kMaxTarget && h <= raster_limits::kMaxTarget);
    depth.resize(std::size_t(w) * std::size_t(h));
    triangle_id.resize(std::size_t(w) * std::size_t(h));
    clear(background);
}

void Framebuffer::clear(Rgba8 background, float depth_value) {
    std::uint8_t* c = color.data.data();
    const std::size_t n = depth.size();
    for (std::size_t i = 0; i < n; ++i) {
        c[4 * i + 0] = background.r;
        c[4 * i + 1] = background.g;
        c[4 * i + 2] = background.b;
        c[4 * i + 3] = background.a;
    }
    std::fill(depth.begin(), depth.end(), depth_value);
    std::fill(triangle_id.begin(), triangle_id.end(), kNoIndex);
}

std::vector<std::uint8_t> encode_depth_pfm(const Framebuffer& fb) {
    const std::string header =
        "Pf\n" + std::to_string(fb.width()) + " " + std::to_string(fb.height()) + "\n-1.0\n";
    std::vector<std::uint8_t> out(header.begin(), header.end());
    const std::size_t w = std::size_t(fb.width());
    out.reserve(out.size() + fb.depth.size() * 4);
    for (int y = fb.height() - 1; y >= 0; --y) {  // PFM stores the bottom row first
        for (std::size_t x = 0; x < w; ++x) {
            std::uint32_t bits;
            std::memcpy(&bits, &fb.depth[std::size_t(y) * w + x], 4);
            for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));  // little-endian
        }
    }
    return out;
}
}  // namespace facetex
