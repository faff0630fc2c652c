// Internal to the RGB -> HSV conversion (facetex/color.hpp, SPEC.md 2.1): the fixed-point tables and the
// scalar formula, shared by the fast file (color.cpp: the AVX2 kernel, the dispatch, the one-colour and float
// conversions) and the reference (color_ref.cpp: the scalar row and image conversions).
#pragma once

#include "facetex/color.hpp"

#include <algorithm>
#include <cstdint>

namespace facetex::color_detail {

inline constexpr int kHsvShift = 12;

struct HsvTables {
    std::int32_t sdiv[256];
    std::int32_t hdiv180[256];
    std::int32_t hdiv256[256];
    HsvTables() {
        sdiv[0] = hdiv180[0] = hdiv256[0] = 0;
        // round(N / D) for N, D > 0 and no ties = (2N + D) / (2D) in integers.
        for (int i = 1; i < 256; ++i) {
            sdiv[i] = (2 * (255 << kHsvShift) + i) / (2 * i);
            hdiv180[i] = (2 * (180 << kHsvShift) + 6 * i) / (12 * i);
            hdiv256[i] = (2 * (256 << kHsvShift) + 6 * i) / (12 * i);
        }
    }
};

inline const HsvTables& tables() {
    static const HsvTables t;
    return t;
}

inline int hue_range_value(HueRange r) { return r == HueRange::deg180 ? 180 : 256; }

// floor(x / 2^12) for x >= -2^25 without shifting a negative number: bias by 2^25 first.
inline int floor_shift12(int x) { return ((x + (1 << 25)) >> kHsvShift) - (1 << (25 - kHsvShift)); }

inline void hsv8_scalar(int r, int g, int b, const std::int32_t* sdiv, const std::int32_t* hdiv, int hr,
                        std::uint8_t* out) {
    int v = std::max(std::max(r, g), b);
    int m = std::min(std::min(r, g), b);
    int d = v - m;
    int s = (d * sdiv[v] + (1 << (kHsvShift - 1))) >> kHsvShift;
    int n = v == r ? g - b : v == g ? b - r + 2 * d : r - g + 4 * d;
    int h = floor_shift12(n * hdiv[d] + (1 << (kHsvShift - 1)));
    if (h < 0) h += hr;
    out[0] = static_cast<std::uint8_t>(std::min(h, 255));
    out[1] = static_cast<std::uint8_t>(s);
    out[2] = static_cast<std::uint8_t>(v);
}

}  // namespace facetex::color_detail
