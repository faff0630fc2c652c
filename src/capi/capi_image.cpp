// The C API's image stages (facetex.h, SPEC.md §8.5): RGB → HSV, green-screen segmentation, pyr_down / pyr_up and
// multi-band blending, each the C++ function on a view of the caller's pixels, its result copied out.
#include "capi_internal.hpp"

#include "facetex/blend.hpp"
#include "facetex/color.hpp"
#include "facetex/pyramid.hpp"
#include "facetex/segment.hpp"

#include <cstdlib>
#include <cstring>
#include <vector>

using namespace facetex::capi;

namespace {

void copy_image(const facetex::Image& img, uint8_t* dst) {
    if (!img.data.empty()) std::memcpy(dst, img.data.data(), img.data.size());
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

facetex_status check_flag(const Call& call, int v, const char* what) { return check_enum(call, v, 2, what); }

}  // namespace

extern "C" {

facetex_status facetex_rgb_to_hsv(const facetex_image* src, int hue_range, int threads, uint8_t* dst,
                                  size_t capacity, size_t* needed, char* msg, size_t msg_size) {
    return guarded("facetex_rgb_to_hsv", msg, msg_size, [&](const Call& call) {
        facetex::ConstImageView v;
        if (facetex_status e = check_image(call, src, "src", 3, 4, &v)) return e;
        if (facetex_status e = check_enum(call, hue_range, 2, "hue_range")) return e;
        if (facetex_status e = check_threads(call, threads, "threads")) return e;
        const std::size_t need = std::size_t(v.width) * std::size_t(v.height) * 3;
        if (facetex_status e = check_buffer(call, dst, capacity, need, needed, "dst", "bytes")) return e;
        const facetex::ImageView out{dst, v.width, v.height, 3, static_cast<std::ptrdiff_t>(v.width) * 3};
        facetex::rgb_to_hsv(v, out, hue_range == FACETEX_HUE_256 ? facetex::HueRange::full256
                                                                 : facetex::HueRange::deg180,
                            threads);
        return call.ok();
    });
}

void facetex_segment_options_default(facetex_segment_options* options) {
    if (!options) return;
    const facetex::SegmentOptions d;
    std::memset(options, 0, sizeof *options);
    options->has_key = 0;
    options->border = d.border;
    options->measure = static_cast<int>(d.measure);
    options->method = static_cast<int>(d.method);
    options->threshold = d.threshold;
    options->min_key_margin = d.min_key_margin;
    options->min_saturation = d.min_saturation;
    options->min_value = d.min_value;
    options->min_key_saturation = d.min_key_saturation;
    options->min_border_key_permille = d.min_border_key_permille;
    options->connectivity = d.connectivity;
    options->keep_largest = d.keep_largest ? 1 : 0;
    options->fill_holes = d.fill_holes ? 1 : 0;
    options->open_radius = d.open_radius;
    options->close_radius = d.close_radius;
    options->soft_radius = d.soft_radius;
    options->soft_width = d.soft_width;
    options->despill = d.despill ? 1 : 0;
    options->threads = 0;
}

facetex_status facetex_segment_green_screen(const facetex_image* src, const facetex_segment_options* options,
                                            uint8_t* matte, size_t matte_capacity, uint8_t* cutout,
                                            size_t cutout_capacity, facetex_segment_report* report, size_t* needed,
                                            char* msg, size_t msg_size) {
    return guarded("facetex_segment_green_screen", msg, msg_size, [&](const Call& call) {
        facetex::ConstImageView v;
        if (facetex_status e = check_image(call, src, "src", 3, 4, &v)) return e;
        facetex_segment_options o;
        facetex_segment_options_default(&o);
        if (options) o = *options;
        if (facetex_status e = check_flag(call, o.has_key, "options->has_key")) return e;
        if (facetex_status e = check_enum(call, o.measure, 3, "options->measure")) return e;
        if (facetex_status e = check_enum(call, o.method, 3, "options->method")) return e;
        if (facetex_status e = check_flag(call, o.keep_largest, "options->keep_largest")) return e;
        if (facetex_status e = check_flag(call, o.fill_holes, "options->fill_holes")) return e;
        if (facetex_status e = check_flag(call, o.despill, "options->despill")) return e;
        if (facetex_status e = check_threads(call, o.threads, "options->threads")) return e;
        if (!matte) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "matte is NULL");
        const std::size_t n = std::size_t(v.width) * std::size_t(v.height);
        if (facetex_status e = check_buffer(call, matte, matte_capacity, n, needed, "matte", "bytes")) return e;
        if (cutout || cutout_capacity)
            if (facetex_status e = check_buffer(call, cutout, cutout_capacity, n * 4, needed, "cutout", "bytes"))
                return e;

        facetex::SegmentOptions so;
        if (o.has_key) so.key = std::array<std::uint8_t, 3>{o.key[0], o.key[1], o.key[2]};
        so.border = o.border;
        so.measure = static_cast<facetex::KeyMeasure>(o.measure);
        so.method = static_cast<facetex::ThresholdMethod>(o.method);
        so.threshold = o.threshold;
        so.min_key_margin = o.min_key_margin;
        so.min_saturation = o.min_saturation;
        so.min_value = o.min_value;
        so.min_key_saturation = o.min_key_saturation;
        so.min_border_key_permille = o.min_border_key_permille;
        so.connectivity = o.connectivity;
        so.keep_largest = o.keep_largest != 0;
        so.fill_holes = o.fill_holes != 0;
        so.open_radius = o.open_radius;
        so.close_radius = o.close_radius;
        so.soft_radius = o.soft_radius;
        so.soft_width = o.soft_width;
        so.despill = o.despill != 0;
        so.make_cutout = cutout != nullptr;
        so.threads = o.threads;
        auto r = facetex::segment_green_screen(v, so);
        if (!r) {
            const std::string& m = r.error().message;
            const bool invalid = m.rfind("invalid segment", 0) == 0;
            return call.fail(invalid ? FACETEX_ERR_INVALID_ARGUMENT : FACETEX_ERR_FAILED, error_text(r.error()));
        }
        copy_image(r->matte, matte);
        if (cutout) copy_image(r->cutout, cutout);
        if (report) {
            const facetex::SegmentReport& sr = r->report;
            facetex_segment_report out;
            std::memset(&out, 0, sizeof out);
            for (int k = 0; k < 3; ++k) out.key[k] = sr.key[std::size_t(k)];
            out.key_estimated = sr.key_estimated ? 1 : 0;
            out.measure = static_cast<int>(sr.measure);
            out.threshold = sr.threshold;
            out.components = sr.components;
            out.holes_filled = sr.holes_filled;
            out.foreground_pixels = sr.foreground_pixels;
            out.soft_pixels = sr.soft_pixels;
            *report = out;
        }
        return call.ok();
    });
}

facetex_status facetex_pyr_down(const facetex_image* src, int dst_w, int dst_h, int threads, uint8_t* dst,
                                size_t capacity, size_t* needed, int* out_w, int* out_h, char* msg, size_t msg_size) {
    return guarded("facetex_pyr_down", msg, msg_size, [&](const Call& call) {
        facetex::ConstImageView v;
        if (facetex_status e = check_image(call, src, "src", 1, 4, &v)) return e;
        if (facetex_status e = check_threads(call, threads, "threads")) return e;
        int w = dst_w, h = dst_h;
        if (w == 0 && h == 0) {
            w = (v.width + 1) / 2;
            h = (v.height + 1) / 2;
        } else if (w < 1 || h < 1 || std::abs(2 * w - v.width) > 2 || std::abs(2 * h - v.height) > 2) {
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                             "output size " + size_text(dst_w, dst_h) + " for a " + size_text(v.width, v.height) +
                                 " source (expected 0x0, or |2w - W| <= 2 and |2h - H| <= 2 with w, h >= 1)");
        }
        if (out_w) *out_w = w;
        if (out_h) *out_h = h;
        const std::size_t need = std::size_t(w) * std::size_t(h) * std::size_t(v.channels);
        if (facetex_status e = check_buffer(call, dst, capacity, need, needed, "dst", "bytes")) return e;
        copy_image(facetex::pyr_down(v, w, h, threads), dst);
        return call.ok();
    });
}

facetex_status facetex_pyr_up(const facetex_image* src, int dst_w, int dst_h, int threads, uint8_t* dst,
                              size_t capacity, size_t* needed, int* out_w, int* out_h, char* msg, size_t msg_size) {
    return guarded("facetex_pyr_up", msg, msg_size, [&](const Call& call) {
        facetex::ConstImageView v;
        if (facetex_status e = check_image(call, src, "src", 1, 4, &v)) return e;
        if (facetex_status e = check_threads(call, threads, "threads")) return e;
        const int w = dst_w == 0 ? 2 * v.width : dst_w, h = dst_h == 0 ? 2 * v.height : dst_h;
        if (std::abs(w - 2 * v.width) > 1 || std::abs(h - 2 * v.height) > 1)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                             "output size " + size_text(dst_w, dst_h) + " for a " + size_text(v.width, v.height) +
                                 " source (expected 0 or 2W-1..2W+1 per side)");
        if (facetex_status e = check_output_size(call, w, h, v.channels, "output")) return e;
        if (out_w) *out_w = w;
        if (out_h) *out_h = h;
        const std::size_t need = std::size_t(w) * std::size_t(h) * std::size_t(v.channels);
        if (facetex_status e = check_buffer(call, dst, capacity, need, needed, "dst", "bytes")) return e;
        copy_image(facetex::pyr_up(v, w, h, threads), dst);
        return call.ok();
    });
}

facetex_status facetex_blend_multiband(const facetex_blend_layer* layers, int count, int canvas_w, int canvas_h,
                                       int levels, int threads, uint8_t* dst, size_t capacity, uint8_t* uncovered,
                                       size_t uncovered_capacity, size_t* needed, int* out_w, int* out_h, char* msg,
                                       size_t msg_size) {
    return guarded("facetex_blend_multiband", msg, msg_size, [&](const Call& call) {
        if (!layers) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "layers is NULL");
        if (count < 1) return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "count is " + std::to_string(count) +
                                                                          " (expected 1.." +
                                                                          std::to_string(FACETEX_MAX_BLEND_LAYERS) + ")");
        if (count > FACETEX_MAX_BLEND_LAYERS)
            return call.fail(FACETEX_ERR_LIMIT, "count is " + std::to_string(count) + ", over the limit of " +
                                                    std::to_string(FACETEX_MAX_BLEND_LAYERS) + " layers");
        if (levels < 0) return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                                         "levels is " + std::to_string(levels) + " (expected 0..16)");
        if (levels > FACETEX_MAX_BLEND_LEVELS)
            return call.fail(FACETEX_ERR_LIMIT, "levels is " + std::to_string(levels) + ", over the limit of " +
                                                    std::to_string(FACETEX_MAX_BLEND_LEVELS));
        if (facetex_status e = check_threads(call, threads, "threads")) return e;
        std::vector<facetex::BlendLayer> bl(static_cast<std::size_t>(count));
        for (int i = 0; i < count; ++i) {
            const facetex_blend_layer& L = layers[i];
            const std::string what = "layers[" + std::to_string(i) + "].image";
            facetex::ConstImageView v;
            if (facetex_status e = check_image(call, &L.image, what.c_str(), 1, 4, &v)) return e;
            const std::string lw = "layers[" + std::to_string(i) + "]";
            if ((L.mask8 != nullptr) == (L.mask16 != nullptr))
                return call.fail(L.mask8 ? FACETEX_ERR_INVALID_ARGUMENT : FACETEX_ERR_NULL_ARGUMENT,
                                 lw + ": exactly one of mask8 and mask16 must be set (" +
                                     (L.mask8 ? "both are" : "both are NULL") + ")");
            if (L.mask_stride != 0 && L.mask_stride < std::size_t(v.width))
                return call.fail(FACETEX_ERR_INVALID_ARGUMENT, lw + ".mask_stride " + std::to_string(L.mask_stride) +
                                                                   " is less than the width " +
                                                                   std::to_string(v.width));
            const auto ms = static_cast<std::ptrdiff_t>(L.mask_stride ? L.mask_stride : std::size_t(v.width));
            bl[std::size_t(i)].image = v;
            if (L.mask8)
                bl[std::size_t(i)].mask8 = facetex::ImageViewT<const std::uint8_t>{L.mask8, v.width, v.height, 1, ms};
            else
                bl[std::size_t(i)].mask16 =
                    facetex::ImageViewT<const std::uint16_t>{L.mask16, v.width, v.height, 1, ms};
            bl[std::size_t(i)].x = L.x;
            bl[std::size_t(i)].y = L.y;
        }
        if ((canvas_w == 0) != (canvas_h == 0) || canvas_w < 0 || canvas_h < 0)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "canvas size " + size_text(canvas_w, canvas_h) +
                                                               " (expected 0x0 or both >= 1)");
        const int cw = canvas_w ? canvas_w : layers[0].image.width, chh = canvas_h ? canvas_h : layers[0].image.height;
        const int channels = layers[0].image.channels;
        if (facetex_status e = check_output_size(call, cw, chh, channels, "canvas")) return e;
        if (out_w) *out_w = cw;
        if (out_h) *out_h = chh;
        const std::size_t n = std::size_t(cw) * std::size_t(chh);
        if (facetex_status e = check_buffer(call, dst, capacity, n * std::size_t(channels), needed, "dst", "bytes"))
            return e;
        if (uncovered || uncovered_capacity)
            if (facetex_status e = check_buffer(call, uncovered, uncovered_capacity, n, needed, "uncovered", "bytes"))
                return e;
        facetex::BlendOptions bo;
        bo.canvas_width = cw;
        bo.canvas_height = chh;
        bo.levels = levels;
        bo.threads = threads;
        auto r = facetex::blend_multiband(bl, bo);
        if (!r) return call.fail(FACETEX_ERR_INVALID_ARGUMENT, error_text(r.error()));
        copy_image(r->image, dst);
        if (uncovered) copy_image(r->uncovered, uncovered);
        return call.ok();
    });
}

}  // extern "C"
