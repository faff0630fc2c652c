// The steps of green-screen keying shared by the fast and the reference path (segment_internal.hpp,
// SPEC.md 2.5): key colour, threshold, soft ramp and counts, cut-out; plus the public building blocks that
// have one definition (border_median, the enum names).
#include "segment_internal.hpp"

#include "facetex/parallel.hpp"
#include "rgb_simd.hpp"

#include <cassert>
#include <cstring>

namespace facetex {

namespace segment_detail {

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

namespace {

int dominant_channel(const std::array<std::uint8_t, 3>& k) {
    if (k[1] >= k[0] && k[1] >= k[2]) return 1;
    if (k[2] >= k[0]) return 2;
    return 0;
}

}  // namespace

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

Status check_input(ConstImageView img, const SegmentOptions& o) {
    assert(img.channels == 3 || img.channels == 4);
    if (img.empty()) return Error("invalid segment input: the image is empty");
    return validate(o);
}

namespace {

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

}  // namespace

Result<Measure> choose_key(ConstImageView img, const SegmentOptions& o, SegmentReport& rep) {
    const int w = img.width, h = img.height;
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
    return m;
}

Histogram256 sum_band_histograms(const std::vector<Histogram256>& band_hist) {
    Histogram256 hist{};
    for (const auto& bh : band_hist)
        for (int i = 0; i < 256; ++i) hist[static_cast<std::size_t>(i)] += bh[static_cast<std::size_t>(i)];
    return hist;
}

Status choose_threshold(const Histogram256& hist, const Measure& m, const SegmentOptions& o, SegmentReport& rep) {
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
    return Status::success();
}

Image binarize(const Image& dist, std::uint8_t t, int threads) {
    const int w = dist.width, h = dist.height;
    Image bin(w, h, 1);
    for_bands(h, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* d = dist.row(y);
            std::uint8_t* b = bin.row(y);
            for (int x = 0; x < w; ++x) b[x] = d[x] > t ? 255 : 0;
        }
    });
    return bin;
}

void set_ramp(const SegmentOptions& o, SegmentReport& rep) {
    const int sw = o.soft_width;
    rep.ramp_lo = std::max(0, rep.threshold + 1 - sw);
    rep.ramp_hi = std::min(255, rep.threshold + 1 + sw);
}

std::vector<std::uint64_t> count_foreground(const Image& matte, int threads) {
    const int w = matte.width, h = matte.height;
    std::vector<std::uint64_t> band_fg(static_cast<std::size_t>(band_count(h)), 0);
    for_bands(h, threads, [&](int y0, int y1) {
        std::uint64_t cnt = 0;
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* a = matte.row(y);
            for (int x = 0; x < w; ++x) cnt += a[x] >> 7;
        }
        band_fg[static_cast<std::size_t>(y0 / kBand)] = cnt;
    });
    return band_fg;
}

void sum_counts(const std::vector<std::uint64_t>& band_soft, const std::vector<std::uint64_t>& band_fg, int w, int h,
                SegmentReport& rep) {
    for (std::uint64_t v : band_soft) rep.soft_pixels += v;
    for (std::uint64_t v : band_fg) rep.foreground_pixels += v;
    rep.foreground_fraction =
        static_cast<double>(rep.foreground_pixels) / (static_cast<double>(w) * static_cast<double>(h));
}

void cut_out(ConstImageView img, const SegmentOptions& o, const Measure& m, int threads, bool simd,
             SegmentResult& res) {
    const int w = img.width, h = img.height;

    // 6. Cut-out.
    if (o.make_cutout) {
        ensure_image(res.cutout, w, h, 4);
        const bool despill = o.despill && m.kind != KeyMeasure::distance;
        const int dc = m.dominant;
        for_bands(h, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                cutout_row(img.row(y), img.channels, res.matte.row(y), res.cutout.row(y), w, despill ? dc : -1,
                           simd);
        });
    } else {
        res.cutout = Image();
    }
}

}  // namespace segment_detail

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

}  // namespace facetex
