// Texture-space hole filling, gutter dilation and mask erosion (facetex/texture.hpp, SPEC.md §6.8).
// All integer arithmetic; every pass reads a snapshot of the previous state, so the result does not depend
// on traversal order or threads.
#include "facetex/texture.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>

namespace facetex {

// Pass k of the definition (SPEC.md §6.8) gives a value to exactly the texels at 8-neighbour (Chebyshev)
// distance k from the valid set, from their neighbours at distance k − 1 (final since pass k − 1). So the
// distance is computed once (two raster scans with unit steps give it exactly) and the rings are filled in
// order: the same bytes as the pass-by-pass definition without copying the image per pass.
void dilate_gutter(Image& img, Image& mask, int iterations) {
    assert(img.width == mask.width && img.height == mask.height && mask.channels == 1);
    if (iterations <= 0) return;
    const int w = img.width, h = img.height, c = img.channels;
    const std::uint16_t far = static_cast<std::uint16_t>(std::min(iterations + 1, 65535));
    std::vector<std::uint16_t> d(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = mask.data[i] ? 0 : far;
    auto at = [&](int x, int y) -> std::uint16_t& { return d[static_cast<std::size_t>(y) * w + x]; };
    auto relax = [&](int x, int y, int nx, int ny) {
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
        const int v = at(nx, ny) + 1;
        if (v < at(x, y)) at(x, y) = static_cast<std::uint16_t>(v);
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            relax(x, y, x - 1, y);
            relax(x, y, x - 1, y - 1);
            relax(x, y, x, y - 1);
            relax(x, y, x + 1, y - 1);
        }
    for (int y = h - 1; y >= 0; --y)
        for (int x = w - 1; x >= 0; --x) {
            relax(x, y, x + 1, y);
            relax(x, y, x + 1, y + 1);
            relax(x, y, x, y + 1);
            relax(x, y, x - 1, y + 1);
        }
    std::vector<std::vector<std::uint32_t>> rings(static_cast<std::size_t>(far));
    for (std::size_t i = 0; i < d.size(); ++i)
        if (d[i] >= 1 && d[i] < far) rings[d[i]].push_back(static_cast<std::uint32_t>(i));
    for (int k = 1; k < far; ++k) {
        for (std::uint32_t i : rings[static_cast<std::size_t>(k)]) {
            const int x = static_cast<int>(i % static_cast<std::uint32_t>(w)), y = static_cast<int>(i / static_cast<std::uint32_t>(w));
            int sum[4] = {0, 0, 0, 0}, count = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h || at(xx, yy) != k - 1) continue;
                    const std::uint8_t* p = img.pixel(xx, yy);
                    for (int q = 0; q < c; ++q) sum[q] += p[q];
                    ++count;
                }
            std::uint8_t* o = img.pixel(x, y);
            for (int q = 0; q < c; ++q) o[q] = static_cast<std::uint8_t>((sum[q] + count / 2) / count);
            mask.data[i] = 255;
        }
    }
}

namespace {
struct Level {
    int w = 0, h = 0, c = 0;
    std::vector<std::uint8_t> rgb;    // w*h*c
    std::vector<std::uint8_t> valid;  // w*h, 0/1
};
}  // namespace

bool push_pull_fill(Image& img, const Image& mask) {
    assert(img.width == mask.width && img.height == mask.height && mask.channels == 1);
    const int c = img.channels;
    std::vector<Level> levels(1);
    levels[0].w = img.width;
    levels[0].h = img.height;
    levels[0].c = c;
    levels[0].rgb = img.data;
    levels[0].valid.resize(static_cast<std::size_t>(img.width) * img.height);
    bool any = false, all = true;
    for (std::size_t i = 0; i < levels[0].valid.size(); ++i) {
        levels[0].valid[i] = mask.data[i] ? 1 : 0;
        any = any || mask.data[i];
        all = all && mask.data[i];
    }
    if (!any) return false;
    if (all) return true;
    // Push: each coarser texel is the rounded mean of its valid children (2×2, clipped at odd edges).
    while (levels.back().w > 1 || levels.back().h > 1) {
        const Level& f = levels.back();
        Level g;
        g.w = (f.w + 1) / 2;
        g.h = (f.h + 1) / 2;
        g.c = c;
        g.rgb.assign(static_cast<std::size_t>(g.w) * g.h * c, 0);
        g.valid.assign(static_cast<std::size_t>(g.w) * g.h, 0);
        bool g_all = true;
        for (int y = 0; y < g.h; ++y)
            for (int x = 0; x < g.w; ++x) {
                int sum[4] = {0, 0, 0, 0}, n = 0;
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int fx = 2 * x + dx, fy = 2 * y + dy;
                        if (fx >= f.w || fy >= f.h) continue;
                        const std::size_t fi = static_cast<std::size_t>(fy) * f.w + fx;
                        if (!f.valid[fi]) continue;
                        for (int k = 0; k < c; ++k) sum[k] += f.rgb[fi * c + k];
                        ++n;
                    }
                const std::size_t gi = static_cast<std::size_t>(y) * g.w + x;
                if (n) {
                    g.valid[gi] = 1;
                    for (int k = 0; k < c; ++k) g.rgb[gi * c + k] = static_cast<std::uint8_t>((sum[k] + n / 2) / n);
                } else {
                    g_all = false;
                }
            }
        levels.push_back(std::move(g));
        if (g_all) break;
    }
    // Pull: from coarse to fine, an invalid texel takes the bilinear interpolation of the coarser level at
    // its centre: the nearest coarse texel weighs 9, the two side neighbours 3, the diagonal 1 (÷16,
    // rounded), neighbours clamped to the level. The coarser level is complete at that point.
    for (int l = static_cast<int>(levels.size()) - 2; l >= 0; --l) {
        Level& f = levels[static_cast<std::size_t>(l)];
        const Level& g = levels[static_cast<std::size_t>(l) + 1];
        for (int y = 0; y < f.h; ++y)
            for (int x = 0; x < f.w; ++x) {
                const std::size_t fi = static_cast<std::size_t>(y) * f.w + x;
                if (f.valid[fi]) continue;
                const int gx = x / 2, gy = y / 2;
                // Fine texel centre sits a quarter coarse texel left/up of the coarse centre when even.
                int nx = (x & 1) ? gx + 1 : gx - 1;
                int ny = (y & 1) ? gy + 1 : gy - 1;
                if (nx < 0) nx = 0;
                if (nx >= g.w) nx = g.w - 1;
                if (ny < 0) ny = 0;
                if (ny >= g.h) ny = g.h - 1;
                auto at = [&](int xx, int yy, int k) {
                    return static_cast<int>(g.rgb[(static_cast<std::size_t>(yy) * g.w + xx) * c + k]);
                };
                for (int k = 0; k < c; ++k) {
                    const int v = 9 * at(gx, gy, k) + 3 * at(nx, gy, k) + 3 * at(gx, ny, k) + at(nx, ny, k);
                    f.rgb[fi * c + k] = static_cast<std::uint8_t>((v + 8) >> 4);
                }
                f.valid[fi] = 1;
            }
    }
    img.data = std::move(levels[0].rgb);
    return true;
}

Image erode_mask(const Image& mask, int radius) {
    assert(mask.channels == 1);
    Image cur = mask;
    for (int r = 0; r < radius; ++r) {
        Image next(cur.width, cur.height, 1);
        for (int y = 0; y < cur.height; ++y)
            for (int x = 0; x < cur.width; ++x) {
                bool on = true;
                for (int dy = -1; dy <= 1 && on; ++dy)
                    for (int dx = -1; dx <= 1 && on; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if (xx < 0 || yy < 0 || xx >= cur.width || yy >= cur.height || !cur.pixel(xx, yy)[0])
                            on = false;
                    }
                next.pixel(x, y)[0] = on ? 255 : 0;
            }
        cur = std::move(next);
    }
    return cur;
}

}  // namespace facetex
