// Image load/save and comparison (facetex/image.hpp). Decoding and encoding are done by stb_image /
// stb_image_write from Debian's libstb-dev (the PNG's zlib stream by libdeflate: png_deflate.hpp); their
// implementations are compiled into this translation unit only, with every decoder's limits checked by us
// from the header before any pixel is decoded.
#include "facetex/image.hpp"

#include "facetex/detmath.hpp"
#include "facetex/io.hpp"

#include "png_deflate.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wsign-compare"
#ifdef __clang__
#pragma GCC diagnostic ignored "-Wunknown-warning-option"
#pragma GCC diagnostic ignored "-Wshorten-64-to-32"
#endif
#endif
#define STBI_NO_STDIO
#define STBI_FAILURE_USERMSG
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#define STBI_WRITE_NO_STDIO
#ifndef FACETEX_PNG_ZLIB_STB  // (FACETEX_PNG_ZLIB=stb: targets without libdeflate, whose PNGs use stb's zlib)
#define STBIW_ZLIB_COMPRESS facetex::png_deflate::zlib_compress  // SPEC.md §0.6: libdeflate, not stb's zlib
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace facetex {

Image to_image(ConstImageView v) {
    Image out(v.width, v.height, v.channels);
    const std::size_t row_bytes = static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.channels);
    for (int y = 0; y < v.height; ++y)
        if (row_bytes) std::memcpy(out.row(y), v.row(y), row_bytes);
    return out;
}

namespace {

std::string detect_format(const std::uint8_t* p, std::size_t n) {
    if (n >= 8 && std::memcmp(p, "\x89PNG\r\n\x1a\n", 8) == 0) return "png";
    if (n >= 3 && p[0] == 0xFF && p[1] == 0xD8 && p[2] == 0xFF) return "jpeg";
    if (n >= 2 && p[0] == 'B' && p[1] == 'M') return "bmp";
    if (n >= 4 && std::memcmp(p, "GIF8", 4) == 0) return "gif";
    if (n >= 4 && std::memcmp(p, "8BPS", 4) == 0) return "psd";
    if (n >= 2 && p[0] == 'P' && (p[1] == '5' || p[1] == '6')) return "pnm";
    if (n >= 11 && std::memcmp(p, "#?RADIANCE", 10) == 0) return "hdr";
    return "tga";  // TGA has no magic number; stb_image tries it last
}

std::uint32_t be32(const std::uint8_t* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// Width and height straight from a PNG IHDR, a JPEG SOFn segment or a BMP header; false when not found.
bool header_size(const std::uint8_t* p, std::size_t n, const std::string& format, long long& w, long long& h) {
    if (format == "png" && n >= 24 && std::memcmp(p + 12, "IHDR", 4) == 0) {
        w = be32(p + 16);
        h = be32(p + 20);
        return true;
    }
    if (format == "bmp" && n >= 26) {
        auto le32 = [&](std::size_t o) {
            return static_cast<std::int32_t>(std::uint32_t(p[o]) | (std::uint32_t(p[o + 1]) << 8) |
                                             (std::uint32_t(p[o + 2]) << 16) | (std::uint32_t(p[o + 3]) << 24));
        };
        w = std::llabs(le32(18));
        h = std::llabs(le32(22));
        return true;
    }
    if (format == "jpeg") {
        std::size_t i = 2;
        while (i + 9 < n) {
            if (p[i] != 0xFF) return false;
            std::uint8_t m = p[i + 1];
            if (m == 0xFF) { ++i; continue; }
            std::size_t len = (std::size_t(p[i + 2]) << 8) | p[i + 3];
            if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
                h = (static_cast<long long>(p[i + 5]) << 8) | p[i + 6];
                w = (static_cast<long long>(p[i + 7]) << 8) | p[i + 8];
                return true;
            }
            i += 2 + len;
        }
    }
    return false;
}

// stb_image's terse failure strings (STBI_FAILURE_USERMSG) turned into a sentence. A decode that fails
// after a valid header almost always means a truncated or damaged file, so that is what the message says
// first; the decoder's own words follow for the rare other cases.
std::string explain_failure(const char* reason, const std::string& format) {
    std::string r = reason ? reason : "unknown reason";
    if (r == "Out of memory" || r == "outofmem") return "out of memory while decoding " + format;
    std::string up = format;
    for (auto& ch : up) ch = static_cast<char>(ch >= 'a' && ch <= 'z' ? ch - 32 : ch);
    return "truncated or corrupt " + up + " data (decoder: " + r + ")";
}

Result<ImageInfo> probe_memory(const std::uint8_t* p, std::size_t n, const std::string& name,
                               const ImageLimits& limits) {
    if (n == 0) return Error(name, "empty file, expected an image");
    if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        return Error(name, "file larger than 2 GiB is not supported");
    ImageInfo info;
    info.format = detect_format(p, n);
    // Dimension check from the header itself first: stb_image's info call tries every decoder in turn and
    // keeps only the last one's reason, which would hide "too large" behind "unknown type".
    long long hw = 0, hh = 0;
    if (header_size(p, n, info.format, hw, hh) && (hw > limits.max_width || hh > limits.max_height))
        return Error(name, "image is " + std::to_string(hw) + "x" + std::to_string(hh) + ", over the limit of " +
                               std::to_string(limits.max_width) + "x" + std::to_string(limits.max_height));
    int w = 0, h = 0, c = 0;
    if (!stbi_info_from_memory(p, static_cast<int>(n), &w, &h, &c)) {
        if (info.format == "tga")
            return Error(name, "not a recognised image (expected PNG, JPEG, TGA, BMP, GIF, PSD or PNM)");
        return Error(name, "truncated or corrupt " + info.format + " file (cannot read its header)");
    }
    if (info.format == "hdr") return Error(name, "HDR (Radiance) images are not supported, expected 8-bit");
    if (w <= 0 || h <= 0) return Error(name, "image has zero width or height");
    if (w > limits.max_width || h > limits.max_height)
        return Error(name, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", over the limit of " +
                               std::to_string(limits.max_width) + "x" + std::to_string(limits.max_height));
    info.width = w;
    info.height = h;
    info.channels = c;
    info.bit_depth = stbi_is_16_bit_from_memory(p, static_cast<int>(n)) ? 16 : 8;
    return info;
}

}  // namespace

Result<ImageInfo> probe_image(const std::string& path, const ImageLimits& limits) {
    auto bytes = read_file(path);
    if (!bytes) return bytes.error();
    return probe_memory(bytes->data(), bytes->size(), path, limits);
}

Result<Image> load_image_from_memory(const void* data, std::size_t size, const std::string& name,
                                     int desired_channels, const ImageLimits& limits) {
    assert(desired_channels >= 0 && desired_channels <= 4);
    const auto* p = static_cast<const std::uint8_t*>(data);
    auto info = probe_memory(p, size, name, limits);
    if (!info) return info.error();
    const int channels = desired_channels ? desired_channels : info->channels;
    const std::uint64_t total = static_cast<std::uint64_t>(info->width) * static_cast<std::uint64_t>(info->height) *
                                static_cast<std::uint64_t>(channels);
    if (total > limits.max_bytes)
        return Error(name, "decoded image would take " + std::to_string(total) + " bytes, over the limit of " +
                               std::to_string(limits.max_bytes));
    int w = 0, h = 0, c = 0;
    stbi_uc* pixels = stbi_load_from_memory(p, static_cast<int>(size), &w, &h, &c, channels);
    if (!pixels) return Error(name, explain_failure(stbi_failure_reason(), info->format));
    if (w != info->width || h != info->height) {
        stbi_image_free(pixels);
        return Error(name, "decoder disagreed with the header about the image size");
    }
    Image img(w, h, channels);
    std::memcpy(img.data.data(), pixels, img.data.size());
    stbi_image_free(pixels);
    return img;
}

Result<Image> load_image(const std::string& path, int desired_channels, const ImageLimits& limits) {
    auto bytes = read_file(path);
    if (!bytes) return bytes.error();
    return load_image_from_memory(bytes->data(), bytes->size(), path, desired_channels, limits);
}

namespace {
void append_bytes(void* ctx, void* data, int size) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(ctx);
    const auto* p = static_cast<const std::uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}
}  // namespace

std::vector<std::uint8_t> encode_png(ConstImageView img) {
    assert(img.channels >= 1 && img.channels <= 4 && img.width > 0 && img.height > 0);
    std::vector<std::uint8_t> out;
    const int stride_bytes = static_cast<int>(img.stride);
    stbi_write_png_to_func(append_bytes, &out, img.width, img.height, img.channels, img.data, stride_bytes);
    return out;
}

Status save_png(const std::string& path, ConstImageView img) {
    if (img.width <= 0 || img.height <= 0) return Error(path, "cannot write an empty image");
    auto bytes = encode_png(img);
    if (bytes.empty()) return Error(path, "PNG encoding failed");
    return write_file_atomic(path, bytes.data(), bytes.size());
}

ImageDiff compare_images(ConstImageView a, ConstImageView b) {
    ImageDiff d;
    d.same_shape = a.width == b.width && a.height == b.height && a.channels == b.channels;
    if (!d.same_shape) return d;
    d.pixels_total = static_cast<std::uint64_t>(a.width) * static_cast<std::uint64_t>(a.height);
    std::uint64_t sq = 0;
    for (int y = 0; y < a.height; ++y) {
        const std::uint8_t* pa = a.row(y);
        const std::uint8_t* pb = b.row(y);
        for (int x = 0; x < a.width; ++x) {
            int m = 0;
            for (int c = 0; c < a.channels; ++c) {
                int diff = std::abs(int(pa[x * a.channels + c]) - int(pb[x * a.channels + c]));
                sq += static_cast<std::uint64_t>(diff * diff);
                if (diff > m) m = diff;
            }
            if (m == 0) continue;
            if (d.pixels_differing == 0) {
                d.first_x = x;
                d.first_y = y;
                d.bbox_x0 = d.bbox_x1 = x;
                d.bbox_y0 = d.bbox_y1 = y;
            }
            ++d.pixels_differing;
            if (m > d.max_abs_diff) d.max_abs_diff = m;
            if (x < d.bbox_x0) d.bbox_x0 = x;
            if (x > d.bbox_x1) d.bbox_x1 = x;
            if (y < d.bbox_y0) d.bbox_y0 = y;
            if (y > d.bbox_y1) d.bbox_y1 = y;
        }
    }
    const double n = static_cast<double>(d.pixels_total) * a.channels;
    d.mse = n > 0 ? static_cast<double>(sq) / n : 0.0;
    d.psnr = psnr_from_mse(d.mse);
    return d;
}

double psnr_from_mse(double mse) {
    if (mse == 0.0) return std::numeric_limits<double>::infinity();
    return 10.0 * (det_log((255.0 * 255.0) / mse) / det_log(10.0));
}

Image diff_heatmap(ConstImageView a, ConstImageView b, int full_scale) {
    assert(a.width == b.width && a.height == b.height && a.channels == b.channels && full_scale >= 1);
    Image out(a.width, a.height, 3);
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            int m = 0;
            for (int c = 0; c < a.channels; ++c) {
                int diff = std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c]));
                if (diff > m) m = diff;
            }
            std::uint8_t* o = out.pixel(x, y);
            if (m == 0) continue;  // black
            // t in 1..1024: blue (t small) -> green -> yellow -> red (t = 1024), integer ramp.
            int t = m >= full_scale ? 1024 : 1 + (m * 1023) / full_scale;
            int r, g, bl;
            if (t < 342) { r = 0; g = (t * 255) / 341; bl = 255 - g; }
            else if (t < 683) { r = ((t - 341) * 255) / 341; g = 255; bl = 0; }
            else { r = 255; g = 255 - ((t - 682) * 255) / 342; bl = 0; }
            o[0] = static_cast<std::uint8_t>(r);
            o[1] = static_cast<std::uint8_t>(g);
            o[2] = static_cast<std::uint8_t>(bl);
        }
    }
    return out;
}

}  // namespace facetex
