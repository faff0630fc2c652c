// Texture-space hole filling, gutter dilation and mask erosion (facetex/texture.hpp, SPEC.md §6.8).
// All integer arithmetic; every pass reads a snapshot of the previous state, so the result does not depend
// on traversal order or threads: the parallel loops below run over rows (items fixed by the image, never by
// the thread count) and each row writes only its own texels.
#include "facetex/texture.hpp"

#include "facetex/parallel.hpp"
#include "facetex/prefault.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>

namespace facetex {

// Pass k of the definition (SPEC.md §6.8) gives a value to exactly the texels at 8-neighbour (Chebyshev)
// distance k from the valid set, from their neighbours at distance k − 1 (final since pass k − 1). So the
// distance is computed once and the rings are filled in order: the same bytes as the pass-by-pass
// definition without copying the image per pass.
//
// The distance, capped at far = iterations + 1, is separable: with h(x, y) = min |x − x'| over the valid
// texels (x', y) of row y (capped at far), the Chebyshev distance is d(x, y) = min over |dy| < far of
// max(|dy|, h(x, y + dy)). Both steps are row-local (the second reads h of other rows only), so rows run in
// parallel; so does each ring: a ring-k texel reads only ring-(k − 1) texels, final before ring k starts.
namespace {
// best[x] = min(best[x], max(dd, o[x])) over a row; separate arrays (restrict), so the loop vectorises.
void min_max_row(const std::uint16_t* __restrict o, std::uint16_t dd, int w, std::uint16_t* __restrict best) {
    for (int x = 0; x < w; ++x) {
        const std::uint16_t m = o[x] > dd ? o[x] : dd;
        best[x] = m < best[x] ? m : best[x];
    }
}
}  // namespace

void dilate_gutter(Image& img, Image& mask, int iterations, int threads) {
    assert(img.width == mask.width && img.height == mask.height && mask.channels == 1);
    if (iterations <= 0) return;
    const int w = img.width, h = img.height, c = img.channels;
    const int far = std::min(iterations + 1, 65535);
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    std::vector<std::uint16_t> hd, d;
    assign_prefaulted(hd, n, std::uint16_t(0), threads);  // prefault.hpp
    assign_prefaulted(d, n, std::uint16_t(0), threads);
    // h: a forward and a backward sweep per row.
    parallel_for(h, threads, [&](std::int64_t yy) {
        const std::size_t r = static_cast<std::size_t>(yy) * static_cast<std::size_t>(w);
        int run = far;
        for (int x = 0; x < w; ++x) {
            run = mask.data[r + x] ? 0 : std::min(run + 1, far);
            hd[r + x] = static_cast<std::uint16_t>(run);
        }
        run = far;
        for (int x = w - 1; x >= 0; --x) {
            run = mask.data[r + x] ? 0 : std::min(run + 1, far);
            if (run < hd[r + x]) hd[r + x] = static_cast<std::uint16_t>(run);
        }
    });
    // d: the nearest row within the cap; per row, the texels of the rings (1 <= d < far), left to right.
    std::vector<std::vector<int>> ring_x(static_cast<std::size_t>(h));
    // Row against row (dy outer, x inner): contiguous loads the compiler vectorises, instead of a column walk
    // per texel; min and max are exact, so the order changes nothing. A row at distance dy can lower only the
    // texels whose best is still above dy: the walk stops once none is.
    parallel_for(h, threads, [&](std::int64_t yy) {
        const int y = static_cast<int>(yy);
        const std::size_t r = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        std::uint16_t* best = d.data() + r;
        std::uint16_t top = 0;
        for (int x = 0; x < w; ++x) {
            best[x] = hd[r + x];
            top = std::max(top, best[x]);
        }
        for (int dy = 1; dy < far && dy < top; ++dy) {
            const std::uint16_t dd = static_cast<std::uint16_t>(dy);
            for (int side = 0; side < 2; ++side) {
                const int ny = side == 0 ? y - dy : y + dy;
                if (ny < 0 || ny >= h) continue;
                min_max_row(hd.data() + static_cast<std::size_t>(ny) * static_cast<std::size_t>(w), dd, w, best);
            }
            top = 0;
            for (int x = 0; x < w; ++x) top = std::max(top, best[x]);
        }
        for (int x = 0; x < w; ++x)
            if (best[x] >= 1 && best[x] < far) ring_x[static_cast<std::size_t>(y)].push_back(x);
    });
    auto at = [&](int x, int y) { return d[static_cast<std::size_t>(y) * w + x]; };
    for (int k = 1; k < far; ++k) {
        parallel_for(h, threads, [&](std::int64_t yy) {
            const int y = static_cast<int>(yy);
            for (const int x : ring_x[static_cast<std::size_t>(y)]) {
                if (at(x, y) != k) continue;
                int sum[4] = {0, 0, 0, 0}, count = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = x + dx, ny = y + dy;
                        if ((dx == 0 && dy == 0) || xx < 0 || ny < 0 || xx >= w || ny >= h || at(xx, ny) != k - 1) continue;
                        const std::uint8_t* p = img.pixel(xx, ny);
                        for (int q = 0; q < c; ++q) sum[q] += p[q];
                        ++count;
                    }
                std::uint8_t* o = img.pixel(x, y);
                for (int q = 0; q < c; ++q) o[q] = static_cast<std::uint8_t>((sum[q] + count / 2) / count);
                mask.data[static_cast<std::size_t>(y) * w + x] = 255;
            }
        });
    }
}

namespace {
struct Level {
    int w = 0, h = 0, c = 0;
    std::vector<std::uint8_t> rgb;    // w*h*c
    std::vector<std::uint8_t> valid;  // w*h, 0/1
};
}  // namespace

bool push_pull_fill(Image& img, const Image& mask, int threads) {
    assert(img.width == mask.width && img.height == mask.height && mask.channels == 1);
    const int c = img.channels;
    std::vector<Level> levels(1);
    levels[0].w = img.width;
    levels[0].h = img.height;
    levels[0].c = c;
    levels[0].rgb = std::move(img.data);  // given back below (or restored when nothing is filled)
    levels[0].valid.resize(static_cast<std::size_t>(img.width) * img.height);
    bool any = false, all = true;
    for (std::size_t i = 0; i < levels[0].valid.size(); ++i) {
        levels[0].valid[i] = mask.data[i] ? 1 : 0;
        any = any || mask.data[i];
        all = all && mask.data[i];
    }
    if (!any || all) {
        img.data = std::move(levels[0].rgb);
        return any;
    }
    // Push: each coarser texel is the rounded mean of its valid children (2×2, clipped at odd edges).
    // Rows of the coarser level in parallel; whether a row is complete is kept per row.
    while (levels.back().w > 1 || levels.back().h > 1) {
        const Level& f = levels.back();
        Level g;
        g.w = (f.w + 1) / 2;
        g.h = (f.h + 1) / 2;
        g.c = c;
        g.rgb.assign(static_cast<std::size_t>(g.w) * g.h * c, 0);
        g.valid.assign(static_cast<std::size_t>(g.w) * g.h, 0);
        std::vector<std::uint8_t> row_all(static_cast<std::size_t>(g.h), 1);
        parallel_for(g.h, threads, [&](std::int64_t yy) {
            const int y = static_cast<int>(yy);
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
                    row_all[static_cast<std::size_t>(y)] = 0;
                }
            }
        });
        const bool g_all = std::all_of(row_all.begin(), row_all.end(), [](std::uint8_t a) { return a != 0; });
        levels.push_back(std::move(g));
        if (g_all) break;
    }
    // Pull: from coarse to fine, an invalid texel takes the bilinear interpolation of the coarser level at
    // its centre: the nearest coarse texel weighs 9, the two side neighbours 3, the diagonal 1 (÷16,
    // rounded), neighbours clamped to the level. The coarser level is complete at that point; rows of the
    // finer level in parallel (each reads only the coarser level and writes its own texels).
    for (int l = static_cast<int>(levels.size()) - 2; l >= 0; --l) {
        Level& f = levels[static_cast<std::size_t>(l)];
        const Level& g = levels[static_cast<std::size_t>(l) + 1];
        parallel_for(f.h, threads, [&](std::int64_t yy) {
            const int y = static_cast<int>(yy);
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
                auto at = [&](int xx, int yy2, int k) {
                    return static_cast<int>(g.rgb[(static_cast<std::size_t>(yy2) * g.w + xx) * c + k]);
                };
                for (int k = 0; k < c; ++k) {
                    const int v = 9 * at(gx, gy, k) + 3 * at(nx, gy, k) + 3 * at(gx, ny, k) + at(nx, ny, k);
                    f.rgb[fi * c + k] = static_cast<std::uint8_t>((v + 8) >> 4);
                }
                f.valid[fi] = 1;
            }
        });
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
