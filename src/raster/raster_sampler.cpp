// Textures and the renderer's sampler, exported (raster.hpp) so texture baking samples photos with the exact
// rule rendered pixels use (SPEC.md §5.8). The fixed-point core is inline in raster_sampler.hpp, shared with the
// fast path's kernels; the reference path has its own (raster_ref.cpp).
#include "raster_sampler.hpp"

#include <cassert>

namespace facetex {

using namespace raster_detail;

Texture make_texture(ConstImageView img) {
    assert(img.width >= 1 && img.height >= 1 && img.channels >= 1 && img.channels <= 4);
    Texture t;
    t.width = img.width;
    t.height = img.height;
    t.texels.resize(std::size_t(img.width) * std::size_t(img.height));
    for (int y = 0; y < img.height; ++y) {
        const std::uint8_t* s = img.row(y);
        std::uint32_t* d = t.texels.data() + std::size_t(y) * std::size_t(img.width);
        for (int x = 0; x < img.width; ++x, s += img.channels) {
            std::uint32_t r, g, b, a = 255;
            if (img.channels <= 2) {
                r = g = b = s[0];
                if (img.channels == 2) a = s[1];
            } else {
                r = s[0];
                g = s[1];
                b = s[2];
                if (img.channels == 4) a = s[3];
            }
            d[x] = r | (g << 8) | (b << 16) | (a << 24);
        }
    }
    return t;
}

std::uint32_t sample_fixed(const Texture& tex, std::int32_t s_fixed, std::int32_t t_fixed, bool flip_rows,
                           const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    return sample_fixed_inline(tex, s_fixed, t_fixed, flip_rows, s);
}

std::uint32_t sample_texture(const Texture& tex, float u, float v, const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    return sample_uv(tex, u, v, s);
}

std::uint32_t sample_image(const Texture& tex, float x, float y, const Sampler& s) {
    assert(tex.width >= 1 && tex.height >= 1);
    const std::int32_t S = texel_fixed(x * 256.0f, s.filter);
    const std::int32_t T = texel_fixed(y * 256.0f, s.filter);
    return sample_fixed_inline(tex, S, T, false, s);
}
}  // namespace facetex
