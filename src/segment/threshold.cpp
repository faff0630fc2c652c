// Otsu and balanced histogram thresholds (include/facetex/threshold.hpp, SPEC.md section 2.4).
#include "facetex/threshold.hpp"

#include <algorithm>
#include <cassert>
#include <cfloat>

namespace facetex {

Histogram256 channel_histogram(ConstImageView img, int channel, ConstImageView mask) {
    assert(channel >= 0 && channel < img.channels);
    assert(mask.data == nullptr || (mask.width == img.width && mask.height == img.height && mask.channels == 1));
    Histogram256 h{};
    for (int y = 0; y < img.height; ++y) {
        const std::uint8_t* p = img.row(y) + channel;
        const std::uint8_t* m = mask.data ? mask.row(y) : nullptr;
        for (int x = 0; x < img.width; ++x, p += img.channels)
            if (!m || m[x]) ++h[*p];
    }
    return h;
}

int otsu_threshold(const Histogram256& hist) {
    std::uint64_t total = 0;
    for (std::uint64_t c : hist) total += c;
    if (total == 0) return 0;
    // Every step is one binary64 operation in OpenCV's order; FLT_EPSILON is the float constant widened.
    const double scale = 1.0 / static_cast<double>(total);
    double mu = 0.0;
    for (int i = 0; i < 256; ++i) mu = mu + (static_cast<double>(i) * static_cast<double>(hist[i]));
    mu = mu * scale;
    double mu1 = 0.0, q1 = 0.0, max_sigma = 0.0;
    int max_val = 0;
    const double eps = static_cast<double>(FLT_EPSILON);
    for (int i = 0; i < 256; ++i) {
        double p_i = static_cast<double>(hist[i]) * scale;
        mu1 = mu1 * q1;
        q1 = q1 + p_i;
        double q2 = 1.0 - q1;
        if (std::min(q1, q2) < eps || std::max(q1, q2) > 1.0 - eps) continue;
        mu1 = (mu1 + (static_cast<double>(i) * p_i)) / q1;
        double mu2 = (mu - (q1 * mu1)) / q2;
        double sigma = ((q1 * q2) * (mu1 - mu2)) * (mu1 - mu2);
        if (sigma > max_sigma) {
            max_sigma = sigma;
            max_val = i;
        }
    }
    return max_val;
}

int bht_threshold(const Histogram256& hist, std::uint64_t min_count) {
    assert(min_count >= 1);
    int s = 0, e = 255;
    while (s <= 255 && hist[s] < min_count) ++s;
    if (s > 255) return 0;
    while (hist[e] < min_count) --e;
    // Invariant: m = floor((s + e) / 2), wl = sum hist[s..m], wr = sum hist[m+1..e].
    int m = (s + e) / 2;
    std::uint64_t wl = 0, wr = 0;
    for (int i = s; i <= m; ++i) wl += hist[i];
    for (int i = m + 1; i <= e; ++i) wr += hist[i];
    // Ties (wl == wr) alternate, starting with the left end, so an empty valley between two modes is closed
    // from both sides and the result lands in its middle.
    bool tie_left = true;
    while (s < e) {
        bool drop_left = wl > wr;
        if (wl == wr) {
            drop_left = tie_left;
            tie_left = !tie_left;
        }
        if (drop_left) {
            wl -= hist[s];
            ++s;
        } else {
            wr -= hist[e];
            --e;
        }
        const int mm = (s + e) / 2;
        while (m < mm) {
            ++m;
            wl += hist[m];
            wr -= hist[m];
        }
        while (m > mm) {
            wl -= hist[m];
            wr += hist[m];
            --m;
        }
    }
    return m;
}

}  // namespace facetex
