// Green-screen keying (include/facetex/segment.hpp, SPEC.md section 2.5).
//
// Fast path: bands of kBand rows are the parallel items (fixed by the image size); connected components are
// found on horizontal runs (union-find over runs, roots = smallest run index = first in raster order), so
// the cost is one pass over the pixels plus work proportional to the number of runs. Reference path
// (options.reference): per-pixel flood fills and per-pixel windows, the obvious definitions. Both produce the
// same bytes; the tests compare them.
#include "facetex/segment.hpp"

#include "facetex/parallel.hpp"
#include "facetex/threshold.hpp"
#include "rgb_simd.hpp"

#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <numeric>
#include <string>
#include <vector>

namespace facetex {
namespace {

constexpr int kBand = 64;

int band_count(int h) { return (h + kBand - 1) / kBand; }

void for_bands(int height, int threads, const std::function<void(int y0, int y1)>& fn) {
    const int bands = band_count(height);
    auto item = [&](std::int64_t b) {
        int y0 = static_cast<int>(b) * kBand;
        fn(y0, std::min(height, y0 + kBand));
    };
    if (threads == 1 || bands <= 1) {
        for (int b = 0; b < bands; ++b) item(b);
    } else {
        parallel_for(bands, threads, item);
    }
}

std::string rgb_text(const std::array<std::uint8_t, 3>& k) {
    return std::to_string(k[0]) + "," + std::to_string(k[1]) + "," + std::to_string(k[2]);
}

// ---------------------------------------------------------------------------------------------------------
// Key distance D (SPEC.md 2.5.2)
// ---------------------------------------------------------------------------------------------------------
struct Measure {
    KeyMeasure kind = KeyMeasure::hue;
    std::array<int, 3> key{};
    int key_hue = 0;
    int dominant = 1;  // channel index of the key's strongest channel (ties: G, then B, then R)
    int min_s = 48, min_v = 32;
};

// D = round(dh * 255 / 90) = (dh * 255 + 45) / 90 for the circular hue distance dh in 0..90.
inline std::uint8_t hue_distance_value(int h, int s, int v, const Measure& m) {
    if (s < m.min_s || v < m.min_v) return 255;
    int dh = std::abs(h - m.key_hue);
    if (dh > 90) dh = 180 - dh;
    return static_cast<std::uint8_t>((dh * 255 + 45) / 90);
}

inline std::uint8_t chroma_value(const std::uint8_t* p, const Measure& m) {
    const int c = m.dominant, o1 = c == 0 ? 1 : 0, o2 = c == 2 ? 1 : 2;
    int e = p[c] - std::max(p[o1], p[o2]);  // -255..255
    return static_cast<std::uint8_t>((255 - e) >> 1);
}

inline std::uint8_t rgb_distance_value(const std::uint8_t* p, const Measure& m) {
    int d = std::max(std::max(std::abs(p[0] - m.key[0]), std::abs(p[1] - m.key[1])), std::abs(p[2] - m.key[2]));
    return static_cast<std::uint8_t>(d);
}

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
void distance_rows(ConstImageView img, const Measure& m, bool reference, int y0, int y1, Image& dist,
                   Histogram256& hist) {
    std::vector<std::uint8_t> hsv;
    if (m.kind == KeyMeasure::hue) hsv.resize(static_cast<std::size_t>(img.width) * 3);
    for (int y = y0; y < y1; ++y) {
        const std::uint8_t* src = img.row(y);
        std::uint8_t* d = dist.row(y);
        const int w = img.width, c = img.channels;
        if (m.kind == KeyMeasure::hue) {
            rgb_to_hsv_row(src, c, hsv.data(), w, HueRange::deg180,
                           reference ? HsvKernel::scalar : HsvKernel::automatic);
            for (int x = 0; x < w; ++x) d[x] = hue_distance_value(hsv[3 * x], hsv[3 * x + 1], hsv[3 * x + 2], m);
        } else if (m.kind == KeyMeasure::chroma) {
            if (reference)
                for (int x = 0; x < w; ++x) d[x] = chroma_value(src + static_cast<std::ptrdiff_t>(x) * c, m);
            else
                chroma_row(src, c, m.dominant, d, w);
        } else {
            for (int x = 0; x < w; ++x) d[x] = rgb_distance_value(src + static_cast<std::ptrdiff_t>(x) * c, m);
        }
        if (reference)
            for (int x = 0; x < w; ++x) ++hist[d[x]];
        else
            histogram_add(d, w, hist);
    }
}

// ---------------------------------------------------------------------------------------------------------
// Morphology: square windows clipped at the border. Separable (fast) and per-window (reference).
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

Image erode_any(ConstImageView img, int r, int threads, bool reference) {
    return reference ? square_filter_reference<false>(img, r) : square_filter<false>(img, r, threads);
}
Image dilate_any(ConstImageView img, int r, int threads, bool reference) {
    return reference ? square_filter_reference<true>(img, r) : square_filter<true>(img, r, threads);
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

#ifdef FACETEX_RGB_SIMD
// 16 pixels per step of cutout_row for 3-channel input.
__attribute__((target("ssse3"))) int cutout_row_ssse3(const std::uint8_t* s, const std::uint8_t* a, std::uint8_t* d,
                                                      int w, int dom) {
    const __m128i zero = _mm_setzero_si128();
    int x = 0;
    for (; x + 16 <= w; x += 16) {
        __m128i ch[3];
        detail::deinterleave3(s + 3 * x, ch[0], ch[1], ch[2]);
        if (dom >= 0) {
            const int o1 = dom == 0 ? 1 : 0, o2 = dom == 2 ? 1 : 2;
            ch[dom] = _mm_min_epu8(ch[dom], _mm_max_epu8(ch[o1], ch[o2]));
        }
        const __m128i al = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + x));
        const __m128i drop = _mm_cmpeq_epi8(al, zero);
        for (auto& c : ch) c = _mm_andnot_si128(drop, c);
        const __m128i rg_lo = _mm_unpacklo_epi8(ch[0], ch[1]), rg_hi = _mm_unpackhi_epi8(ch[0], ch[1]);
        const __m128i ba_lo = _mm_unpacklo_epi8(ch[2], al), ba_hi = _mm_unpackhi_epi8(ch[2], al);
        __m128i* out = reinterpret_cast<__m128i*>(d + 4 * x);
        _mm_storeu_si128(out, _mm_unpacklo_epi16(rg_lo, ba_lo));
        _mm_storeu_si128(out + 1, _mm_unpackhi_epi16(rg_lo, ba_lo));
        _mm_storeu_si128(out + 2, _mm_unpacklo_epi16(rg_hi, ba_hi));
        _mm_storeu_si128(out + 3, _mm_unpackhi_epi16(rg_hi, ba_hi));
    }
    return x;
}
#endif

// One cut-out row: RGBA with alpha = matte, colour where alpha > 0 (else 0); the key's dominant channel dom
// is limited to max(other two) when dom >= 0.
void cutout_row(const std::uint8_t* s, int channels, const std::uint8_t* a, std::uint8_t* d, int w, int dom,
                bool simd) {
    int x = 0;
#ifdef FACETEX_RGB_SIMD
    if (simd && channels == 3 && detail::cpu_has_ssse3()) x = cutout_row_ssse3(s, a, d, w, dom);
#else
    (void)simd;
#endif
    for (; x < w; ++x) {
        const std::uint8_t* p = s + static_cast<std::ptrdiff_t>(x) * channels;
        std::uint8_t* q = d + 4 * static_cast<std::ptrdiff_t>(x);
        if (!a[x]) {
            q[0] = q[1] = q[2] = q[3] = 0;
            continue;
        }
        q[0] = p[0];
        q[1] = p[1];
        q[2] = p[2];
        if (dom >= 0) q[dom] = std::min(p[dom], std::max(p[dom == 0 ? 1 : 0], p[dom == 2 ? 1 : 2]));
        q[3] = a[x];
    }
}

// Band: pixels whose clipped (2r+1)^2 window holds both 0 and 255 in the hard matte.
Image soft_band(ConstImageView hard, int r, int threads, bool reference) {
    Image dil = dilate_any(hard, r, threads, reference), ero = erode_any(hard, r, threads, reference);
    Image band(hard.width, hard.height, 1);
    for (std::size_t i = 0; i < band.data.size(); ++i) band.data[i] = dil.data[i] != ero.data[i] ? 255 : 0;
    return band;
}

int dominant_channel(const std::array<std::uint8_t, 3>& k) {
    if (k[1] >= k[0] && k[1] >= k[2]) return 1;
    if (k[2] >= k[0]) return 2;
    return 0;
}

Status validate(const SegmentOptions& o) {
    auto bad = [](const std::string& what) { return Status(Error("invalid segment options: " + what)); };
    if (o.connectivity != 4 && o.connectivity != 8) return bad("connectivity must be 4 or 8");
    if (o.border < 0) return bad("border must be >= 0");
    if (o.open_radius < 0 || o.open_radius > 64 || o.close_radius < 0 || o.close_radius > 64)
        return bad("open/close radius must be in 0..64");
    if (o.soft_radius < 0 || o.soft_radius > 64) return bad("soft radius must be in 0..64");
    if (o.soft_width < 1 || o.soft_width > 255) return bad("soft width must be in 1..255");
    if (o.method == ThresholdMethod::fixed && (o.threshold < 0 || o.threshold > 254))
        return bad("threshold must be in 0..254");
    if (o.min_saturation < 0 || o.min_saturation > 255 || o.min_value < 0 || o.min_value > 255 ||
        o.min_key_saturation < 0 || o.min_key_saturation > 255)
        return bad("saturation/value gates must be in 0..255");
    if (o.min_key_margin < 0 || o.min_key_margin > 255) return bad("key margin must be in 0..255");
    if (o.min_border_key_permille < 0 || o.min_border_key_permille > 1000)
        return bad("border key fraction must be in 0..1000 per mille");
    return Status::success();
}

}  // namespace

const char* to_string(KeyMeasure m) {
    switch (m) {
        case KeyMeasure::hue: return "hue";
        case KeyMeasure::chroma: return "chroma";
        case KeyMeasure::distance: return "distance";
    }
    return "?";
}

const char* to_string(ThresholdMethod m) {
    switch (m) {
        case ThresholdMethod::otsu: return "otsu";
        case ThresholdMethod::bht: return "bht";
        case ThresholdMethod::fixed: return "fixed";
    }
    return "?";
}

std::array<std::uint8_t, 3> border_median(ConstImageView img, int border) {
    assert(img.channels >= 3 && border >= 1 && !img.empty());
    const int w = img.width, h = img.height;
    const int b = std::min(border, std::min((w + 1) / 2, (h + 1) / 2));
    std::array<Histogram256, 3> hist{};
    std::uint64_t n = 0;
    for (int y = 0; y < h; ++y) {
        const bool full_row = y < b || y >= h - b;
        const std::uint8_t* row = img.row(y);
        for (int x = 0; x < w; ++x) {
            if (!full_row && x == b && w - b > b) x = w - b;  // skip the interior of the row
            const std::uint8_t* p = row + static_cast<std::ptrdiff_t>(x) * img.channels;
            for (int c = 0; c < 3; ++c) ++hist[static_cast<std::size_t>(c)][p[c]];
            ++n;
        }
    }
    std::array<std::uint8_t, 3> k{};
    const std::uint64_t want = (n + 1) / 2;
    for (int c = 0; c < 3; ++c) {
        std::uint64_t cum = 0;
        for (int v = 0; v < 256; ++v) {
            cum += hist[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)];
            if (cum >= want) {
                k[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(v);
                break;
            }
        }
    }
    return k;
}

Image erode_square(ConstImageView img, int radius, int threads) { return square_filter<false>(img, radius, threads); }
Image dilate_square(ConstImageView img, int radius, int threads) { return square_filter<true>(img, radius, threads); }

namespace {
void ensure_image(Image& img, int w, int h, int c) {
    if (img.width == w && img.height == h && img.channels == c) return;
    img = Image(w, h, c);
}
}  // namespace

Result<SegmentResult> segment_green_screen(ConstImageView img, const SegmentOptions& o) {
    SegmentResult res;
    Status st = segment_green_screen(img, o, res);
    if (!st) return st.error();
    return res;
}

Status segment_green_screen(ConstImageView img, const SegmentOptions& o, SegmentResult& res) {
    assert(img.channels == 3 || img.channels == 4);
    if (img.empty()) return Error("invalid segment input: the image is empty");
    if (Status st = validate(o); !st) return st;
    const int w = img.width, h = img.height;
    const int threads = o.reference ? 1 : o.threads;
    res.report = SegmentReport{};
    SegmentReport& rep = res.report;

    // 1. Key colour.
    if (o.key) {
        rep.key = *o.key;
    } else {
        rep.key_estimated = true;
        rep.border = o.border > 0 ? o.border : std::min(16, std::max(1, std::min(w, h) / 64));
        rep.key = border_median(img, rep.border);
    }
    rep.key_hsv = rgb_to_hsv8(rep.key[0], rep.key[1], rep.key[2]);
    const bool chromatic = rep.key_hsv.s >= o.min_key_saturation && rep.key_hsv.v >= o.min_value;
    Measure m;
    m.key = {rep.key[0], rep.key[1], rep.key[2]};
    m.key_hue = rep.key_hsv.h;
    m.dominant = dominant_channel(rep.key);
    m.min_s = o.min_saturation;
    m.min_v = o.min_value;
    m.kind = chromatic ? o.measure : KeyMeasure::distance;
    rep.measure = m.kind;
    const std::string key_desc = "median border colour R,G,B = " + rgb_text(rep.key) + ", HSV = " +
                                 std::to_string(rep.key_hsv.h) + "," + std::to_string(rep.key_hsv.s) + "," +
                                 std::to_string(rep.key_hsv.v);
    if (rep.key_estimated) {
        if (!(chromatic && m.dominant == 1 && rep.key[1] > rep.key[0] && rep.key[1] > rep.key[2]))
            return Error("no green background detected: border pixels are not saturated green (" + key_desc + ")");
        // The border must mostly be near the key: within 15 hue steps and through the gates.
        Measure near = m;
        near.kind = KeyMeasure::hue;
        const int b = std::min(rep.border, std::min((w + 1) / 2, (h + 1) / 2));
        std::uint64_t n = 0, close = 0;
        for (int y = 0; y < h; ++y) {
            const bool full_row = y < b || y >= h - b;
            for (int x = 0; x < w; ++x) {
                if (!full_row && x == b && w - b > b) x = w - b;
                const std::uint8_t* p = img.pixel(x, y);
                Hsv8 q = rgb_to_hsv8(p[0], p[1], p[2]);
                if (hue_distance_value(q.h, q.s, q.v, near) <= (15 * 255 + 45) / 90) ++close;
                ++n;
            }
        }
        rep.border_key_fraction = static_cast<double>(close) / static_cast<double>(n);
        if (close * 1000 < static_cast<std::uint64_t>(o.min_border_key_permille) * n)
            return Error("no green background detected: only " + std::to_string(close * 100 / n) +
                         "% of border pixels are near the key colour (" + key_desc + ")");
    }

    // 2. Key distance and its histogram (per band, summed in band order).
    ensure_image(res.distance, w, h, 1);
    std::vector<Histogram256> band_hist(static_cast<std::size_t>(band_count(h)), Histogram256{});
    for_bands(h, threads, [&](int y0, int y1) {
        distance_rows(img, m, o.reference, y0, y1, res.distance, band_hist[static_cast<std::size_t>(y0 / kBand)]);
    });
    Histogram256 hist{};
    for (const auto& bh : band_hist)
        for (int i = 0; i < 256; ++i) hist[static_cast<std::size_t>(i)] += bh[static_cast<std::size_t>(i)];

    // 3. Threshold.
    rep.method = o.method;
    rep.threshold = o.method == ThresholdMethod::otsu  ? otsu_threshold(hist)
                    : o.method == ThresholdMethod::bht ? bht_threshold(hist)
                                                       : o.threshold;
    // An automatic threshold never lies inside the key's own noise: T >= D(K) + min_key_margin. Without this
    // a plain green frame (one mode only) would be split in two by Otsu or BHT.
    {
        const std::uint8_t kp[3] = {rep.key[0], rep.key[1], rep.key[2]};
        rep.key_distance = m.kind == KeyMeasure::chroma ? chroma_value(kp, m) : 0;
        if (o.method != ThresholdMethod::fixed)
            rep.threshold = std::min(255, std::max(rep.threshold, rep.key_distance + o.min_key_margin));
    }
    std::uint64_t above = 0;
    for (int i = rep.threshold + 1; i < 256; ++i) above += hist[static_cast<std::size_t>(i)];
    if (above == 0)
        return Error("no foreground found: no pixel is farther from the key colour " + rgb_text(rep.key) +
                     " than the threshold " + std::to_string(rep.threshold) + " (" + to_string(m.kind) +
                     " distance)");

    const std::uint8_t t = static_cast<std::uint8_t>(rep.threshold);

    // 4. Cleanup: binary image only when a morphological step needs one; otherwise runs come from D.
    ensure_image(res.matte, w, h, 1);
    const bool morph = o.open_radius > 0 || o.close_radius > 0;
    Image bin;
    if (morph || o.reference) {
        bin = Image(w, h, 1);
        for_bands(h, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const std::uint8_t* d = res.distance.row(y);
                std::uint8_t* b = bin.row(y);
                for (int x = 0; x < w; ++x) b[x] = d[x] > t ? 255 : 0;
            }
        });
        if (o.open_radius > 0)
            bin = dilate_any(erode_any(bin.view(), o.open_radius, threads, o.reference).view(), o.open_radius,
                             threads, o.reference);
        if (o.close_radius > 0)
            bin = erode_any(dilate_any(bin.view(), o.close_radius, threads, o.reference).view(), o.close_radius,
                            threads, o.reference);
    }
    if (o.reference) {
        Cleanup c = cleanup_reference(bin.view(), o);
        rep.components = c.components;
        rep.holes_filled = c.holes;
        res.matte = std::move(c.matte);
    } else {
        Runs fg = morph ? extract_runs(bin.view(), true, threads) : runs_above(res.distance.view(), t, threads);
        // With a soft band the hard matte goes to scratch and step 5 writes the final matte from it.
        ImageView hard = res.matte.view();
        if (o.soft_radius > 0) {
            res.scratch.a.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
            hard = ImageView{res.scratch.a.data(), w, h, 1, w};
        }
        CleanupCounts c = cleanup_fast(fg, w, h, o, hard, threads);
        rep.components = c.components;
        rep.holes_filled = c.holes;
    }
    if (rep.components == 0) return Error("no foreground found: the opening removed every foreground pixel");

    // 5. Soft alpha in the band: pixels whose clipped (2r+1)^2 window holds both classes of the hard matte.
    const int sw = o.soft_width;
    rep.ramp_lo = std::max(0, rep.threshold + 1 - sw);
    rep.ramp_hi = std::min(255, rep.threshold + 1 + sw);
    const int sr = o.soft_radius;
    auto soften = [&](std::uint8_t& a, std::uint8_t d) {
        // q = clamp(D - T - 1 + sw, 0, 2 sw); alpha = (255 q + sw) / (2 sw), kept on its side of 128.
        int q = std::min(std::max(d - rep.threshold - 1 + sw, 0), 2 * sw);
        int al = (255 * q + sw) / (2 * sw);
        a = static_cast<std::uint8_t>(a ? std::max(al, 128) : std::min(al, 127));
    };
    std::vector<std::uint64_t> band_soft(static_cast<std::size_t>(band_count(h)), 0),
        band_fg(static_cast<std::size_t>(band_count(h)), 0);
    if (sr > 0 && o.reference) {
        Image band = soft_band(res.matte.view(), sr, 1, true);
        for (std::size_t i = 0; i < band.data.size(); ++i)
            if (band.data[i]) {
                ++band_soft[0];
                soften(res.matte.data[i], res.distance.data[i]);
            }
    } else if (sr > 0) {
        // Per output row: vertical max/min of the hard matte over rows y - sr .. y + sr (clipped), then the
        // horizontal max/min of those two rows; the pixel is soft where they differ. (Max and min are separable
        // in either order, so this is the same set as dilate != erode.)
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
                    soften(a[x], d[x]);
                }
                for (int x = 0; x < w; ++x) fgc += a[x] >> 7;
            }
            band_soft[static_cast<std::size_t>(y0 / kBand)] = cnt;
            band_fg[static_cast<std::size_t>(y0 / kBand)] = fgc;
        });
    }
    for (std::uint64_t v : band_soft) rep.soft_pixels += v;
    if (sr == 0 || o.reference)
        for_bands(h, threads, [&](int y0, int y1) {
            std::uint64_t cnt = 0;
            for (int y = y0; y < y1; ++y) {
                const std::uint8_t* a = res.matte.row(y);
                for (int x = 0; x < w; ++x) cnt += a[x] >> 7;
            }
            band_fg[static_cast<std::size_t>(y0 / kBand)] = cnt;
        });
    for (std::uint64_t v : band_fg) rep.foreground_pixels += v;
    rep.foreground_fraction =
        static_cast<double>(rep.foreground_pixels) / (static_cast<double>(w) * static_cast<double>(h));

    // 6. Cut-out.
    if (o.make_cutout) {
        ensure_image(res.cutout, w, h, 4);
        const bool despill = o.despill && m.kind != KeyMeasure::distance;
        const int dc = m.dominant;
        for_bands(h, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                cutout_row(img.row(y), img.channels, res.matte.row(y), res.cutout.row(y), w, despill ? dc : -1,
                           !o.reference);
        });
    } else {
        res.cutout = Image();
    }
    return Status::success();
}

}  // namespace facetex
