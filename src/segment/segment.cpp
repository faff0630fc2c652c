// Green-screen keying, the fast path (include/facetex/segment.hpp, SPEC.md section 2.5).
//
// Bands of kBand rows are the parallel items (fixed by the image size); connected components are found on
// horizontal runs (union-find over runs, roots = smallest run index = first in raster order), so the cost is
// one pass over the pixels plus work proportional to the number of runs. The reference path (segment_ref.cpp:
// per-pixel flood fills and per-pixel windows, the obvious definitions) produces the same bytes; the tests
// compare them. The steps both share are in segment_steps.cpp.
#include "segment_internal.hpp"

#include "facetex/parallel.hpp"
#include "rgb_simd.hpp"

#include <cassert>
#include <cstring>
#include <numeric>

namespace facetex {

using namespace segment_detail;

namespace {

// ---------------------------------------------------------------------------------------------------------
// Key distance D (SPEC.md 2.5.2), fast rows
// ---------------------------------------------------------------------------------------------------------
#ifdef FACETEX_RGB_SIMD
// 16 pixels per step: D = (max(o1, o2) + 255 - p[c]) >> 1 = 255 - pavgb(255 - max(o1, o2), p[c]), because
// pavgb(a, b) = (a + b + 1) >> 1 and 255 - ceil(z / 2) = floor((510 - z) / 2).
__attribute__((target("ssse3"))) int chroma_row_ssse3(const std::uint8_t* src, int dominant, std::uint8_t* d, int w) {
    const __m128i ones = _mm_set1_epi8(-1);
    int x = 0;
    for (; x + 16 <= w; x += 16) {
        __m128i ch[3];
        detail::deinterleave3(src + 3 * x, ch[0], ch[1], ch[2]);
        const __m128i c = ch[dominant], o1 = ch[dominant == 0 ? 1 : 0], o2 = ch[dominant == 2 ? 1 : 2];
        const __m128i mx = _mm_max_epu8(o1, o2);
        const __m128i v = _mm_xor_si128(_mm_avg_epu8(_mm_xor_si128(mx, ones), c), ones);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(d + x), v);
    }
    return x;
}
#endif

// Same bytes as chroma_value() per pixel.
void chroma_row(const std::uint8_t* src, int channels, int dominant, std::uint8_t* d, int w) {
    int x = 0;
#ifdef FACETEX_RGB_SIMD
    if (channels == 3 && detail::cpu_has_ssse3()) x = chroma_row_ssse3(src, dominant, d, w);
#endif
    const int o1 = dominant == 0 ? 1 : 0, o2 = dominant == 2 ? 1 : 2;
    for (; x < w; ++x) {
        const std::uint8_t* p = src + static_cast<std::ptrdiff_t>(x) * channels;
        int e = p[dominant] - std::max(p[o1], p[o2]);
        d[x] = static_cast<std::uint8_t>((255 - e) >> 1);
    }
}

// Four interleaved sub-histograms break the store-to-load dependency of runs of equal values.
void histogram_add(const std::uint8_t* d, int w, Histogram256& hist) {
    std::uint32_t sub[4][256] = {};
    int x = 0;
    for (; x + 4 <= w; x += 4) {
        ++sub[0][d[x]];
        ++sub[1][d[x + 1]];
        ++sub[2][d[x + 2]];
        ++sub[3][d[x + 3]];
    }
    for (; x < w; ++x) ++sub[0][d[x]];
    for (int i = 0; i < 256; ++i)
        hist[static_cast<std::size_t>(i)] += std::uint64_t(sub[0][i]) + sub[1][i] + sub[2][i] + sub[3][i];
}

// Writes D for rows [y0, y1) into dist and adds their histogram into hist.
void distance_rows(ConstImageView img, const Measure& m, int y0, int y1, Image& dist, Histogram256& hist) {
    std::vector<std::uint8_t> hsv;
    if (m.kind == KeyMeasure::hue) hsv.resize(static_cast<std::size_t>(img.width) * 3);
    for (int y = y0; y < y1; ++y) {
        const std::uint8_t* src = img.row(y);
        std::uint8_t* d = dist.row(y);
        const int w = img.width, c = img.channels;
        if (m.kind == KeyMeasure::hue) {
            rgb_to_hsv_row(src, c, hsv.data(), w, HueRange::deg180);
            for (int x = 0; x < w; ++x) d[x] = hue_distance_value(hsv[3 * x], hsv[3 * x + 1], hsv[3 * x + 2], m);
        } else if (m.kind == KeyMeasure::chroma) {
            chroma_row(src, c, m.dominant, d, w);
        } else {
            for (int x = 0; x < w; ++x) d[x] = rgb_distance_value(src + static_cast<std::ptrdiff_t>(x) * c, m);
        }
        histogram_add(d, w, hist);
    }
}

// ---------------------------------------------------------------------------------------------------------
// Morphology: square windows clipped at the border, separable.
// ---------------------------------------------------------------------------------------------------------
template <bool kMax>
Image square_filter(ConstImageView img, int r, int threads) {
    assert(img.channels == 1 && r >= 0);
    const int w = img.width, h = img.height;
    Image horiz(w, h, 1), out(w, h, 1);
    auto pick = [](std::uint8_t a, std::uint8_t b) { return kMax ? std::max(a, b) : std::min(a, b); };
    for_bands(h, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* s = img.row(y);
            std::uint8_t* d = horiz.row(y);
            for (int x = 0; x < w; ++x) d[x] = s[x];
            for (int k = 1; k <= r; ++k) {
                // d[x] combines s[x-k] and s[x+k] where they exist.
                for (int x = k; x < w; ++x) d[x] = pick(d[x], s[x - k]);
                for (int x = 0; x + k < w; ++x) d[x] = pick(d[x], s[x + k]);
            }
        }
    });
    for_bands(h, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            std::uint8_t* d = out.row(y);
            std::memcpy(d, horiz.row(y), static_cast<std::size_t>(w));
            for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
                const std::uint8_t* s = horiz.row(yy);
                for (int x = 0; x < w; ++x) d[x] = pick(d[x], s[x]);
            }
        }
    });
    return out;
}

// ---------------------------------------------------------------------------------------------------------
// Connected components on runs (fast path)
// ---------------------------------------------------------------------------------------------------------
struct Run {
    int y, x0, x1;  // [x0, x1) on row y
};

struct Runs {
    std::vector<Run> run;
    std::vector<std::size_t> row;  // runs of row y are run[row[y] .. row[y + 1])
};

void index_rows(Runs& r, int h) {
    r.row.assign(static_cast<std::size_t>(h) + 1, 0);
    for (const Run& q : r.run) ++r.row[static_cast<std::size_t>(q.y) + 1];
    for (int y = 0; y < h; ++y) r.row[static_cast<std::size_t>(y) + 1] += r.row[static_cast<std::size_t>(y)];
}

// Runs of the pixels where inside(value) holds, in raster order (bands in parallel, merged in band order).
template <class Inside>
Runs runs_where(ConstImageView img, int threads, Inside inside) {
    const int h = img.height, w = img.width, bands = band_count(h);
    std::vector<std::vector<Run>> local(static_cast<std::size_t>(bands));
    for_bands(h, threads, [&](int y0, int y1) {
        std::vector<Run>& out = local[static_cast<std::size_t>(y0 / kBand)];
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* s = img.row(y);
            int x = 0;
            while (x < w) {
                while (x < w && !inside(s[x])) ++x;
                if (x == w) break;
                int x0 = x;
                while (x < w && inside(s[x])) ++x;
                out.push_back(Run{y, x0, x});
            }
        }
    });
    Runs r;
    std::size_t total = 0;
    for (const auto& l : local) total += l.size();
    r.run.reserve(total);
    for (const auto& l : local) r.run.insert(r.run.end(), l.begin(), l.end());
    index_rows(r, h);
    return r;
}

// Runs of pixels with (value != 0) == want.
Runs extract_runs(ConstImageView bin, bool want, int threads) {
    return runs_where(bin, threads, [want](std::uint8_t v) { return (v != 0) == want; });
}

int uf_find(std::vector<int>& p, int i) {
    while (p[static_cast<std::size_t>(i)] != i) {
        p[static_cast<std::size_t>(i)] = p[static_cast<std::size_t>(p[static_cast<std::size_t>(i)])];
        i = p[static_cast<std::size_t>(i)];
    }
    return i;
}

// Root of each run's component; the root is the component's smallest run index (first in raster order).
std::vector<int> label_runs(const Runs& r, int height, int connectivity) {
    const std::size_t n = r.run.size();
    std::vector<int> p(n);
    std::iota(p.begin(), p.end(), 0);
    const int d = connectivity == 8 ? 1 : 0;
    for (int y = 1; y < height; ++y) {
        std::size_t i = r.row[static_cast<std::size_t>(y) - 1], ie = r.row[static_cast<std::size_t>(y)];
        std::size_t j = ie, je = r.row[static_cast<std::size_t>(y) + 1];
        while (i < ie && j < je) {
            const Run& a = r.run[i];
            const Run& b = r.run[j];
            if (a.x0 < b.x1 + d && b.x0 < a.x1 + d) {
                int ra = uf_find(p, static_cast<int>(i)), rb = uf_find(p, static_cast<int>(j));
                if (ra != rb) p[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
            }
            if (a.x1 < b.x1)
                ++i;
            else
                ++j;
        }
    }
    for (std::size_t i = 0; i < n; ++i) p[i] = uf_find(p, static_cast<int>(i));
    return p;
}

// Runs of D > t, straight from the distance image (no binary image needed).
Runs runs_above(ConstImageView dist, std::uint8_t t, int threads) {
    return runs_where(dist, threads, [t](std::uint8_t v) { return v > t; });
}

// The background runs of a row-sorted set of foreground runs: the gaps, including both image edges.
Runs complement_runs(const Runs& fg, int w, int h) {
    Runs bg;
    bg.run.reserve(fg.run.size() + static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        int x = 0;
        for (std::size_t i = fg.row[static_cast<std::size_t>(y)]; i < fg.row[static_cast<std::size_t>(y) + 1]; ++i) {
            if (fg.run[i].x0 > x) bg.run.push_back(Run{y, x, fg.run[i].x0});
            x = fg.run[i].x1;
        }
        if (x < w) bg.run.push_back(Run{y, x, w});
    }
    index_rows(bg, h);
    return bg;
}

struct CleanupCounts {
    int components = 0;
    int holes = 0;
};

// Keeps the largest component and fills holes on runs; paints the hard matte (0/255) into `matte`.
CleanupCounts cleanup_fast(const Runs& fg, int w, int h, const SegmentOptions& o, ImageView matte, int threads) {
    std::vector<int> root = label_runs(fg, h, o.connectivity);
    CleanupCounts c;
    std::vector<std::uint64_t> area(fg.run.size(), 0);
    for (std::size_t i = 0; i < fg.run.size(); ++i) {
        area[static_cast<std::size_t>(root[i])] += static_cast<std::uint64_t>(fg.run[i].x1 - fg.run[i].x0);
        if (root[i] == static_cast<int>(i)) ++c.components;
    }
    int best = -1;
    std::uint64_t best_area = 0;
    for (std::size_t i = 0; i < fg.run.size(); ++i)
        if (root[i] == static_cast<int>(i) && area[i] > best_area) {
            best_area = area[i];
            best = static_cast<int>(i);
        }
    Runs kept;
    kept.run.reserve(fg.run.size());
    for (std::size_t i = 0; i < fg.run.size(); ++i)
        if (!o.keep_largest || root[i] == best) kept.run.push_back(fg.run[i]);
    index_rows(kept, h);
    std::vector<Run> holes;
    if (o.fill_holes) {
        Runs bg = complement_runs(kept, w, h);
        std::vector<int> broot = label_runs(bg, h, o.connectivity == 8 ? 4 : 8);
        std::vector<char> touches(bg.run.size(), 0);
        for (std::size_t i = 0; i < bg.run.size(); ++i) {
            const Run& q = bg.run[i];
            if (q.y == 0 || q.y == h - 1 || q.x0 == 0 || q.x1 == w) touches[static_cast<std::size_t>(broot[i])] = 1;
        }
        for (std::size_t i = 0; i < bg.run.size(); ++i) {
            if (touches[static_cast<std::size_t>(broot[i])]) continue;
            if (broot[i] == static_cast<int>(i)) ++c.holes;
            holes.push_back(bg.run[i]);
        }
    }
    Runs hole_runs;
    hole_runs.run = std::move(holes);
    index_rows(hole_runs, h);
    for_bands(h, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            std::uint8_t* row = matte.row(y);
            std::memset(row, 0, static_cast<std::size_t>(w));
            for (const Runs* r : {&kept, &hole_runs})
                for (std::size_t i = r->row[static_cast<std::size_t>(y)]; i < r->row[static_cast<std::size_t>(y) + 1]; ++i)
                    std::memset(row + r->run[i].x0, 255, static_cast<std::size_t>(r->run[i].x1 - r->run[i].x0));
        }
    });
    return c;
}

// ---------------------------------------------------------------------------------------------------------
// Soft band, banded
// ---------------------------------------------------------------------------------------------------------
// out[x] = max (kMax) or min of s[x-r .. x+r] clipped to the row. Restrict pointers so the loops vectorise
// (uint8_t pointers may otherwise alias each other).
template <bool kMax>
void hfilter_row(const std::uint8_t* __restrict s, std::uint8_t* __restrict out, int w, int r) {
    std::memcpy(out, s, static_cast<std::size_t>(w));
    for (int k = 1; k <= r; ++k) {
        for (int x = k; x < w; ++x) out[x] = kMax ? std::max(out[x], s[x - k]) : std::min(out[x], s[x - k]);
        for (int x = 0; x + k < w; ++x) out[x] = kMax ? std::max(out[x], s[x + k]) : std::min(out[x], s[x + k]);
    }
}

void vminmax_accumulate(std::uint8_t* __restrict vmax, std::uint8_t* __restrict vmin, const std::uint8_t* __restrict s,
                        int w) {
    for (int x = 0; x < w; ++x) {
        vmax[x] = std::max(vmax[x], s[x]);
        vmin[x] = std::min(vmin[x], s[x]);
    }
}

// ---------------------------------------------------------------------------------------------------------
// The fast steps 2, 4 and 5.
// ---------------------------------------------------------------------------------------------------------
// Step 2: D into dist and its histogram (per band, summed in band order).
Histogram256 key_distance(ConstImageView img, const Measure& m, int threads, Image& dist) {
    const int h = img.height;
    ensure_image(dist, img.width, h, 1);
    std::vector<Histogram256> band_hist(static_cast<std::size_t>(band_count(h)), Histogram256{});
    for_bands(h, threads, [&](int y0, int y1) {
        distance_rows(img, m, y0, y1, dist, band_hist[static_cast<std::size_t>(y0 / kBand)]);
    });
    return sum_band_histograms(band_hist);
}

// Step 4: cleanup on runs. A binary image only when a morphological step needs one; otherwise the runs come
// from D. With a soft band the hard matte goes to scratch and step 5 writes the final matte from it. No
// component left is "no foreground found: ...".
Status clean_up(const SegmentOptions& o, std::uint8_t t, int threads, SegmentResult& res) {
    SegmentReport& rep = res.report;
    const int w = res.distance.width, h = res.distance.height;
    ensure_image(res.matte, w, h, 1);
    const bool morph = o.open_radius > 0 || o.close_radius > 0;
    Image bin;
    if (morph) {
        bin = binarize(res.distance, t, threads);
        if (o.open_radius > 0)
            bin = square_filter<true>(square_filter<false>(bin.view(), o.open_radius, threads).view(), o.open_radius,
                                      threads);
        if (o.close_radius > 0)
            bin = square_filter<false>(square_filter<true>(bin.view(), o.close_radius, threads).view(),
                                       o.close_radius, threads);
    }
    Runs fg = morph ? extract_runs(bin.view(), true, threads) : runs_above(res.distance.view(), t, threads);
    ImageView hard = res.matte.view();
    if (o.soft_radius > 0) {
        res.scratch.a.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
        hard = ImageView{res.scratch.a.data(), w, h, 1, w};
    }
    CleanupCounts c = cleanup_fast(fg, w, h, o, hard, threads);
    rep.components = c.components;
    rep.holes_filled = c.holes;
    if (rep.components == 0) return Error("no foreground found: the opening removed every foreground pixel");
    return Status::success();
}

// Step 5: soft alpha in the band (pixels whose clipped (2r+1)^2 window holds both classes of the hard matte)
// and the counts. Per output row: vertical max/min of the hard matte over rows y - sr .. y + sr (clipped),
// then the horizontal max/min of those two rows; the pixel is soft where they differ. (Max and min are
// separable in either order, so this is the same set as dilate != erode.)
void soft_alpha(const SegmentOptions& o, int threads, SegmentResult& res) {
    SegmentReport& rep = res.report;
    const int w = res.matte.width, h = res.matte.height;
    set_ramp(o, rep);
    const int sr = o.soft_radius, sw = o.soft_width;
    std::vector<std::uint64_t> band_soft(static_cast<std::size_t>(band_count(h)), 0),
        band_fg(static_cast<std::size_t>(band_count(h)), 0);
    if (sr > 0) {
        const std::uint8_t* hard = res.scratch.a.data();
        for_bands(h, threads, [&](int y0, int y1) {
            const std::size_t ws = static_cast<std::size_t>(w);
            std::vector<std::uint8_t> buf(4 * ws);
            std::uint8_t *vmax = buf.data(), *vmin = vmax + ws, *hmx = vmin + ws, *hmn = hmx + ws;
            std::uint64_t cnt = 0, fgc = 0;
            for (int y = y0; y < y1; ++y) {
                const int ya = std::max(0, y - sr), yb = std::min(h - 1, y + sr);
                std::memcpy(vmax, hard + static_cast<std::size_t>(ya) * ws, ws);
                std::memcpy(vmin, hard + static_cast<std::size_t>(ya) * ws, ws);
                for (int yy = ya + 1; yy <= yb; ++yy) vminmax_accumulate(vmax, vmin, hard + static_cast<std::size_t>(yy) * ws, w);
                hfilter_row<true>(vmax, hmx, w, sr);
                hfilter_row<false>(vmin, hmn, w, sr);
                const std::uint8_t* hr = hard + static_cast<std::size_t>(y) * ws;
                const std::uint8_t* d = res.distance.row(y);
                std::uint8_t* a = res.matte.row(y);
                std::memcpy(a, hr, ws);
                for (int x = 0; x < w; ++x) {
                    if (hmx[x] == hmn[x]) continue;
                    ++cnt;
                    soften(a[x], d[x], rep.threshold, sw);
                }
                for (int x = 0; x < w; ++x) fgc += a[x] >> 7;
            }
            band_soft[static_cast<std::size_t>(y0 / kBand)] = cnt;
            band_fg[static_cast<std::size_t>(y0 / kBand)] = fgc;
        });
    } else {
        band_fg = count_foreground(res.matte, threads);
    }
    sum_counts(band_soft, band_fg, w, h, rep);
}

}  // namespace

Image erode_square(ConstImageView img, int radius, int threads) { return square_filter<false>(img, radius, threads); }
Image dilate_square(ConstImageView img, int radius, int threads) { return square_filter<true>(img, radius, threads); }

Result<SegmentResult> segment_green_screen(ConstImageView img, const SegmentOptions& o) {
    SegmentResult res;
    Status st = segment_green_screen(img, o, res);
    if (!st) return st.error();
    return res;
}

// The pipeline of segment.hpp: key (1), distance (2), threshold (3), cleanup (4), soft alpha (5), cut-out (6).
Status segment_green_screen(ConstImageView img, const SegmentOptions& o, SegmentResult& res) {
    if (Status st = check_input(img, o); !st) return st;
    const int threads = o.threads;
    res.report = SegmentReport{};
    auto m = choose_key(img, o, res.report);
    if (!m) return m.error();
    const Histogram256 hist = key_distance(img, *m, threads, res.distance);
    if (Status st = choose_threshold(hist, *m, o, res.report); !st) return st;
    const std::uint8_t t = static_cast<std::uint8_t>(res.report.threshold);
    if (Status st = clean_up(o, t, threads, res); !st) return st;
    soft_alpha(o, threads, res);
    cut_out(img, o, *m, threads, true, res);
    return Status::success();
}

}  // namespace facetex
