// The oracle's mip chain (SPEC.md §5.11, raster.hpp make_mip_chain): 2×2 box, (sum + 2) >> 2 per channel.
#include "facetex/raster.hpp"

#include <algorithm>
#include <cassert>

namespace facetex {

std::vector<Texture> make_mip_chain(const Texture& base) {
    assert(base.width >= 1 && base.height >= 1 && base.texels.size() == std::size_t(base.width) * std::size_t(base.height));
    std::vector<Texture> levels;
    for (;;) {
        const Texture* src = levels.empty() ? &base : &levels.back();  // re-read: push_back may reallocate
        if (src->width == 1 && src->height == 1) break;
        Texture d;
        d.width = src->width > 1 ? src->width >> 1 : 1;
        d.height = src->height > 1 ? src->height >> 1 : 1;
        d.texels.resize(std::size_t(d.width) * std::size_t(d.height));
        const int sw = src->width, sh = src->height;
        for (int j = 0; j < d.height; ++j) {
            const std::size_t r0 = std::size_t(std::min(2 * j, sh - 1)) * std::size_t(sw);
            const std::size_t r1 = std::size_t(std::min(2 * j + 1, sh - 1)) * std::size_t(sw);
            for (int i = 0; i < d.width; ++i) {
                const std::size_t c0 = std::size_t(std::min(2 * i, sw - 1)), c1 = std::size_t(std::min(2 * i + 1, sw - 1));
                const std::uint32_t t[4] = {src->texels[r0 + c0], src->texels[r0 + c1], src->texels[r1 + c0],
                                            src->texels[r1 + c1]};
                std::uint32_t out = 0;
                for (int sh8 = 0; sh8 < 32; sh8 += 8) {
                    std::uint32_t sum = 2;
                    for (std::uint32_t v : t) sum += (v >> sh8) & 255u;
                    out |= (sum >> 2) << sh8;
                }
                d.texels[std::size_t(j) * std::size_t(d.width) + std::size_t(i)] = out;
            }
        }
        levels.push_back(std::move(d));
    }
    return levels;
}

}  // namespace facetex
