// RGB -> HSV 8-bit, the reference path (facetex/color.hpp, SPEC.md 2.1): the scalar integer formula of
// OpenCV 4.6 (color_internal.hpp) pixel by pixel, rows in order on one thread. The AVX2 kernel of color.cpp
// gives the same bytes (tested on all 2^24 colours); rgb_to_hsv_row uses this row where the CPU lacks AVX2.
#include "facetex/color.hpp"

#include "color_internal.hpp"

#include <cassert>

namespace facetex {

using namespace color_detail;

void rgb_to_hsv_row_reference(const std::uint8_t* src, int src_channels, std::uint8_t* dst, int n, HueRange range) {
    const int scn = src_channels;
    const HsvTables& t = tables();
    const std::int32_t* hdiv = range == HueRange::deg180 ? t.hdiv180 : t.hdiv256;
    const int hr = hue_range_value(range);
    for (int i = 0; i < n; ++i, src += scn, dst += 3) hsv8_scalar(src[0], src[1], src[2], t.sdiv, hdiv, hr, dst);
}

void rgb_to_hsv_reference(ConstImageView src, ImageView dst, HueRange range) {
    assert(src.channels == 3 || src.channels == 4);
    assert(dst.channels == 3 && dst.width == src.width && dst.height == src.height);
    for (int y = 0; y < src.height; ++y)
        rgb_to_hsv_row_reference(src.row(y), src.channels, dst.row(y), src.width, range);
}

Image rgb_to_hsv_reference(ConstImageView src, HueRange range) {
    Image out(src.width, src.height, 3);
    rgb_to_hsv_reference(src, out.view(), range);
    return out;
}

}  // namespace facetex
