// Multi-band blending, the reference path (blend_multiband_reference, facetex/blend.hpp, SPEC.md 4.2): the
// obvious way, full Laplacian and weight pyramids per layer through the public pyramid functions, the blended
// bands per pixel with the integer division, then the collapse. The streaming blend_multiband (blend.cpp) is
// tested against it byte for byte.
#include "blend_internal.hpp"

#include "facetex/pyramid.hpp"

#include <algorithm>

namespace facetex {

using namespace blend_detail;

namespace {

// The integer definition, used by the reference path.
inline int div_round_int(std::int64_t num, std::int64_t den) {
    const std::int64_t a = num < 0 ? -num : num;
    const std::int64_t q = (2 * a + den) / (2 * den);
    return static_cast<int>(num < 0 ? -q : q);
}

}  // namespace

Result<BlendResult> blend_multiband_reference(const std::vector<BlendLayer>& layers, const BlendOptions& options) {
    auto setup = prepare(layers, options, true);
    if (!setup) return setup.error();
    const Setup& s = *setup;
    const int L = s.levels, cn = s.cn, n = static_cast<int>(layers.size());

    // Per layer: the level-0 frame (clamped image with gains; weights inside the image and valid mask), its
    // Laplacian pyramid and its weight pyramid.
    std::vector<LaplacianPyramid> bands;
    std::vector<std::vector<ImageU16>> weights;
    for (int i = 0; i < n; ++i) {
        const BlendLayer& l = layers[static_cast<std::size_t>(i)];
        const Frame& f = s.frames[static_cast<std::size_t>(i)];
        Image g0(f.w, f.h, cn);
        ImageU16 w0(f.w, f.h, 1);
        for (int v = 0; v < f.h; ++v)
            for (int u = 0; u < f.w; ++u) {
                const int ix = std::clamp(f.x0 + u - l.x, 0, l.image.width - 1);
                const int iy = std::clamp(f.y0 + v - l.y, 0, l.image.height - 1);
                for (int c = 0; c < cn; ++c)
                    g0.pixel(u, v)[c] = s.lut[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)]
                                             [l.image.pixel(ix, iy)[c]];
                const int cx = f.x0 + u, cy = f.y0 + v;
                const bool inside = cx >= l.x && cx < l.x + l.image.width && cy >= l.y && cy < l.y + l.image.height;
                const bool valid = options.valid.data == nullptr || options.valid.pixel(cx, cy)[0] != 0;
                w0.pixel(u, v)[0] = inside && valid ? mask_weight(l, cx - l.x, cy - l.y) : std::uint16_t(0);
            }
        bands.push_back(laplacian_pyramid(g0.view(), L, 1));
        std::vector<ImageU16> wp;
        wp.push_back(std::move(w0));
        for (int k = 1; k < L; ++k) wp.push_back(pyr_down_reference(wp.back().view(), 0, 0, PyrRound::ceil));
        weights.push_back(std::move(wp));
    }

    // Blended canvas bands, then the collapse.
    LaplacianPyramid canvas;
    Image den0(s.cw, s.ch, 1);
    for (int k = 0; k < L; ++k) {
        int kw = 0, kh = 0;
        pyramid_level_size(s.cw, s.ch, k, &kw, &kh);
        ImageS16 b(kw, kh, cn);
        for (int y = 0; y < kh; ++y)
            for (int x = 0; x < kw; ++x) {
                std::int64_t den = 0, num[4] = {0, 0, 0, 0};
                for (int i = 0; i < n; ++i) {
                    const Frame& f = s.frames[static_cast<std::size_t>(i)];
                    const ImageS16& band = bands[static_cast<std::size_t>(i)].bands[static_cast<std::size_t>(k)];
                    const int u = x - (f.x0 >> k), v = y - (f.y0 >> k);
                    if (u < 0 || v < 0 || u >= band.width || v >= band.height) continue;
                    const std::int64_t wt = weights[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].pixel(u, v)[0];
                    den += wt;
                    for (int c = 0; c < cn; ++c) num[c] += wt * band.pixel(u, v)[c];
                }
                for (int c = 0; c < cn; ++c)
                    b.pixel(x, y)[c] = static_cast<std::int16_t>(den > 0 ? div_round_int(num[c], den) : 0);
                if (k == 0) den0.pixel(x, y)[0] = den > 0 ? 1 : 0;
            }
        canvas.bands.push_back(std::move(b));
    }
    BlendResult res = make_result(s.cw, s.ch, cn, L);
    ImageS16 r = canvas.bands.back();
    for (int k = L - 2; k >= 0; --k) {
        const ImageS16& b = canvas.bands[static_cast<std::size_t>(k)];
        ImageS16 up = pyr_up_reference(r.view(), b.width, b.height);
        for (std::size_t e = 0; e < up.data.size(); ++e)
            up.data[e] = static_cast<std::int16_t>(up.data[e] + b.data[e]);
        r = std::move(up);
    }
    for (int y = 0; y < s.ch; ++y)
        for (int x = 0; x < s.cw; ++x) {
            const bool valid = options.valid.data == nullptr || options.valid.pixel(x, y)[0] != 0;
            const bool covered = den0.pixel(x, y)[0] != 0;
            res.uncovered.pixel(x, y)[0] = valid && !covered ? 255 : 0;
            if (valid && !covered) ++res.uncovered_count;
            for (int c = 0; c < cn; ++c)
                res.image.pixel(x, y)[c] =
                    valid && covered ? static_cast<std::uint8_t>(std::clamp<int>(r.pixel(x, y)[c], 0, 255)) : 0;
        }
    return res;
}

}  // namespace facetex
