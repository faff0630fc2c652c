// Green-screen keying, the reference path (segment_green_screen_reference, facetex/segment.hpp, SPEC.md 2.5):
// the obvious definitions, one thread: D per pixel through the scalar HSV kernel, per-window min/max, flood
// fills in raster order, the soft band as dilate != erode. Byte for byte the fast path's result (segment.cpp);
// the tests compare them. Steps 1, 3 and 6 are shared (segment_steps.cpp).
#include "segment_internal.hpp"

#include <cassert>
#include <deque>

namespace facetex {

using namespace segment_detail;

namespace {

// Step 2 for rows [y0, y1): D per pixel into dist, each counted into hist.
void distance_rows_reference(ConstImageView img, const Measure& m, int y0, int y1, Image& dist, Histogram256& hist) {
    std::vector<std::uint8_t> hsv;
    if (m.kind == KeyMeasure::hue) hsv.resize(static_cast<std::size_t>(img.width) * 3);
    for (int y = y0; y < y1; ++y) {
        const std::uint8_t* src = img.row(y);
        std::uint8_t* d = dist.row(y);
        const int w = img.width, c = img.channels;
        if (m.kind == KeyMeasure::hue) {
            rgb_to_hsv_row_reference(src, c, hsv.data(), w, HueRange::deg180);
            for (int x = 0; x < w; ++x) d[x] = hue_distance_value(hsv[3 * x], hsv[3 * x + 1], hsv[3 * x + 2], m);
        } else if (m.kind == KeyMeasure::chroma) {
            for (int x = 0; x < w; ++x) d[x] = chroma_value(src + static_cast<std::ptrdiff_t>(x) * c, m);
        } else {
            for (int x = 0; x < w; ++x) d[x] = rgb_distance_value(src + static_cast<std::ptrdiff_t>(x) * c, m);
        }
        for (int x = 0; x < w; ++x) ++hist[d[x]];
    }
}

// Square (2r+1)^2 max (kMax) or min per output pixel, the window clipped at the image border.
template <bool kMax>
Image square_filter_reference(ConstImageView img, int r) {
    Image out(img.width, img.height, 1);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            std::uint8_t v = img.row(y)[x];
            for (int yy = std::max(0, y - r); yy <= std::min(img.height - 1, y + r); ++yy)
                for (int xx = std::max(0, x - r); xx <= std::min(img.width - 1, x + r); ++xx)
                    v = kMax ? std::max(v, img.row(yy)[xx]) : std::min(v, img.row(yy)[xx]);
            out.row(y)[x] = v;
        }
    return out;
}

struct Cleanup {
    Image matte;  // hard 0/255
    int components = 0;
    int holes = 0;
};

// ---------------------------------------------------------------------------------------------------------
// Connected components by flood fill (reference path)
// ---------------------------------------------------------------------------------------------------------
// Labels pixels whose (value != 0) == want: label 1, 2, ... in raster order of each component's first pixel;
// 0 for other pixels. Returns the label count.
int flood_labels(ConstImageView bin, bool want, int connectivity, std::vector<int>& label) {
    const int w = bin.width, h = bin.height;
    label.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    int next = 0;
    std::deque<std::pair<int, int>> q;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
            if ((bin.row(y)[x] != 0) != want || label[at]) continue;
            label[at] = ++next;
            q.emplace_back(x, y);
            while (!q.empty()) {
                auto [cx, cy] = q.front();
                q.pop_front();
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        if ((dx == 0 && dy == 0) || (connectivity == 4 && dx != 0 && dy != 0)) continue;
                        int nx = cx + dx, ny = cy + dy;
                        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                        std::size_t n = static_cast<std::size_t>(ny) * static_cast<std::size_t>(w) + static_cast<std::size_t>(nx);
                        if ((bin.row(ny)[nx] != 0) != want || label[n]) continue;
                        label[n] = next;
                        q.emplace_back(nx, ny);
                    }
            }
        }
    return next;
}

Cleanup cleanup_reference(ConstImageView bin, const SegmentOptions& o) {
    const int w = bin.width, h = bin.height;
    std::vector<int> label;
    Cleanup c;
    c.components = flood_labels(bin, true, o.connectivity, label);
    std::vector<std::uint64_t> area(static_cast<std::size_t>(c.components) + 1, 0);
    for (int l : label) ++area[static_cast<std::size_t>(l)];
    int best = 0;
    for (int l = 1; l <= c.components; ++l)
        if (area[static_cast<std::size_t>(l)] > area[static_cast<std::size_t>(best)] || best == 0) best = l;
    c.matte = Image(w, h, 1);
    for (std::size_t i = 0; i < label.size(); ++i)
        if (label[i] && (!o.keep_largest || label[i] == best)) c.matte.data[i] = 255;
    if (o.fill_holes) {
        std::vector<int> bl;
        int n = flood_labels(c.matte.view(), false, o.connectivity == 8 ? 4 : 8, bl);
        std::vector<char> touches(static_cast<std::size_t>(n) + 1, 0);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (x == 0 || y == 0 || x == w - 1 || y == h - 1)
                    touches[static_cast<std::size_t>(bl[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)])] = 1;
        for (int l = 1; l <= n; ++l)
            if (!touches[static_cast<std::size_t>(l)]) ++c.holes;
        for (std::size_t i = 0; i < bl.size(); ++i)
            if (bl[i] && !touches[static_cast<std::size_t>(bl[i])]) c.matte.data[i] = 255;
    }
    return c;
}

// Band: pixels whose clipped (2r+1)^2 window holds both 0 and 255 in the hard matte.
Image soft_band(ConstImageView hard, int r) {
    Image dil = square_filter_reference<true>(hard, r), ero = square_filter_reference<false>(hard, r);
    Image band(hard.width, hard.height, 1);
    for (std::size_t i = 0; i < band.data.size(); ++i) band.data[i] = dil.data[i] != ero.data[i] ? 255 : 0;
    return band;
}

}  // namespace

Result<SegmentResult> segment_green_screen_reference(ConstImageView img, const SegmentOptions& o) {
    SegmentResult res;
    Status st = segment_green_screen_reference(img, o, res);
    if (!st) return st.error();
    return res;
}

// The steps of segment_green_screen with the reference kernels; every band loop on this thread.
Status segment_green_screen_reference(ConstImageView img, const SegmentOptions& o, SegmentResult& res) {
    if (Status st = check_input(img, o); !st) return st;
    const int w = img.width, h = img.height;
    const int threads = 1;
    res.report = SegmentReport{};
    SegmentReport& rep = res.report;

    // 1. Key colour.
    auto m = choose_key(img, o, rep);
    if (!m) return m.error();

    // 2. Key distance and its histogram (per band, summed in band order).
    ensure_image(res.distance, w, h, 1);
    std::vector<Histogram256> band_hist(static_cast<std::size_t>(band_count(h)), Histogram256{});
    for_bands(h, threads, [&](int y0, int y1) {
        distance_rows_reference(img, *m, y0, y1, res.distance, band_hist[static_cast<std::size_t>(y0 / kBand)]);
    });
    const Histogram256 hist = sum_band_histograms(band_hist);

    // 3. Threshold.
    if (Status st = choose_threshold(hist, *m, o, rep); !st) return st;
    const std::uint8_t t = static_cast<std::uint8_t>(rep.threshold);

    // 4. Cleanup: open, close, components by flood fill.
    ensure_image(res.matte, w, h, 1);
    Image bin = binarize(res.distance, t, threads);
    if (o.open_radius > 0)
        bin = square_filter_reference<true>(square_filter_reference<false>(bin.view(), o.open_radius).view(),
                                            o.open_radius);
    if (o.close_radius > 0)
        bin = square_filter_reference<false>(square_filter_reference<true>(bin.view(), o.close_radius).view(),
                                             o.close_radius);
    Cleanup c = cleanup_reference(bin.view(), o);
    rep.components = c.components;
    rep.holes_filled = c.holes;
    res.matte = std::move(c.matte);
    if (rep.components == 0) return Error("no foreground found: the opening removed every foreground pixel");

    // 5. Soft alpha in the band, then the counts.
    set_ramp(o, rep);
    std::vector<std::uint64_t> band_soft(static_cast<std::size_t>(band_count(h)), 0);
    if (o.soft_radius > 0) {
        Image band = soft_band(res.matte.view(), o.soft_radius);
        for (std::size_t i = 0; i < band.data.size(); ++i)
            if (band.data[i]) {
                ++band_soft[0];
                soften(res.matte.data[i], res.distance.data[i], rep.threshold, o.soft_width);
            }
    }
    sum_counts(band_soft, count_foreground(res.matte, threads), w, h, rep);

    // 6. Cut-out.
    cut_out(img, o, *m, threads, false, res);
    return Status::success();
}

}  // namespace facetex
