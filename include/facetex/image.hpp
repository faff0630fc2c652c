// facetex/image.hpp — 8-bit, 16-bit signed and float images; PNG/JPEG/TGA/BMP load, PNG save.
//
// Memory layout (every image type in facetex):
//   * row-major; row 0 is the TOP row of the picture (as in PNG files); x grows to the right;
//   * channels interleaved per pixel; channel order is R, G, B, A for 3/4 channels, grey for 1, grey + alpha
//     for 2 (the order PNG stores them in; no BGR anywhere);
//   * 8-bit values 0..255 (0 = black / transparent, 255 = white / opaque); int16 and float carry whatever the
//     producing stage documents (e.g. signed Laplacian bands);
//   * an owning image (ImageT) is tightly packed: stride = width * channels elements;
//   * a view (ImageViewT) has an explicit stride in ELEMENTS (not bytes) between the starts of two rows, so a
//     crop of a larger image is a view without a copy.
// Sizes are int: width, height >= 0, channels 1..4. Total element counts are checked for overflow against
// the load limits before any allocation.
#pragma once

#include "facetex/common.hpp"

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace facetex {

template <class T>
struct ImageViewT {
    T* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t stride = 0;  // elements between rows; >= width * channels

    T* row(int y) const {
        assert(y >= 0 && y < height);
        return data + static_cast<std::ptrdiff_t>(y) * stride;
    }
    T* pixel(int x, int y) const {
        assert(x >= 0 && x < width);
        return row(y) + static_cast<std::ptrdiff_t>(x) * channels;
    }
    bool empty() const { return width == 0 || height == 0; }
    // Sub-rectangle [x, x+w) x [y, y+h); must lie inside the view.
    ImageViewT crop(int x, int y, int w, int h) const {
        assert(x >= 0 && y >= 0 && w >= 0 && h >= 0 && x + w <= width && y + h <= height);
        return ImageViewT{data + static_cast<std::ptrdiff_t>(y) * stride + static_cast<std::ptrdiff_t>(x) * channels,
                          w, h, channels, stride};
    }
    operator ImageViewT<const T>() const { return ImageViewT<const T>{data, width, height, channels, stride}; }
};

template <class T>
struct ImageT {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<T> data;  // width * height * channels elements, row 0 = top

    ImageT() = default;
    // Zero-filled image. Contract: w, h >= 0, 1 <= c <= 4, and the product fits in memory.
    ImageT(int w, int h, int c, T fill = T(0))
        : width(w), height(h), channels(c),
          data(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(c), fill) {
        assert(w >= 0 && h >= 0 && c >= 1 && c <= 4);
    }
    std::ptrdiff_t stride() const { return static_cast<std::ptrdiff_t>(width) * channels; }
    T* row(int y) { return data.data() + static_cast<std::ptrdiff_t>(y) * stride(); }
    const T* row(int y) const { return data.data() + static_cast<std::ptrdiff_t>(y) * stride(); }
    T* pixel(int x, int y) { return row(y) + static_cast<std::ptrdiff_t>(x) * channels; }
    const T* pixel(int x, int y) const { return row(y) + static_cast<std::ptrdiff_t>(x) * channels; }
    bool empty() const { return width == 0 || height == 0; }
    ImageViewT<T> view() { return ImageViewT<T>{data.data(), width, height, channels, stride()}; }
    ImageViewT<const T> view() const { return ImageViewT<const T>{data.data(), width, height, channels, stride()}; }
    std::size_t size_bytes() const { return data.size() * sizeof(T); }
};

using Image = ImageT<std::uint8_t>;
using ImageS16 = ImageT<std::int16_t>;
using ImageF32 = ImageT<float>;
using ImageView = ImageViewT<std::uint8_t>;
using ConstImageView = ImageViewT<const std::uint8_t>;

// Copy a view into a tightly packed owning image.
Image to_image(ConstImageView v);

// Limits enforced while decoding, before any pixel memory is allocated.
struct ImageLimits {
    int max_width = 16384;
    int max_height = 16384;
    std::uint64_t max_bytes = 1ull << 30;  // decoded width*height*channels
};

// Information from a file's header (no pixel decode).
struct ImageInfo {
    int width = 0;
    int height = 0;
    int channels = 0;   // channels stored in the file (1..4)
    int bit_depth = 8;  // 8 or 16 (16-bit PNGs are decoded to 8 bits by load_image)
    std::string format; // "png", "jpeg", "tga", "bmp", ...
};

// Reads only the header. Errors: missing/unreadable file, a directory, not an image, over the limits.
Result<ImageInfo> probe_image(const std::string& path, const ImageLimits& limits = {});

// Decodes PNG, JPEG (baseline and progressive), TGA, BMP, GIF (first frame), PSD, PNM to 8 bits per channel.
// desired_channels = 0 keeps the file's channel count; 1..4 converts (grey <-> RGB by stb_image's rules).
Result<Image> load_image(const std::string& path, int desired_channels = 0, const ImageLimits& limits = {});
Result<Image> load_image_from_memory(const void* bytes, std::size_t size, const std::string& name,
                                     int desired_channels = 0, const ImageLimits& limits = {});

// Encodes a PNG into memory: stb_image_write's row filters and chunks, the zlib stream by libdeflate at
// level 4 (SPEC.md §0.6). Deterministic, so the same pixels give the same file bytes; safe to call from
// several threads at once. An empty vector when memory runs out.
std::vector<std::uint8_t> encode_png(ConstImageView img);

// Writes a PNG atomically: temp file in the target directory, fsync, rename. On failure no partial file is
// left and the old file (if any) is untouched.
Status save_png(const std::string& path, ConstImageView img);

// Result of comparing two images of the same size and channel count.
struct ImageDiff {
    bool same_shape = false;       // sizes and channel counts equal; the rest is only valid when true
    std::uint64_t pixels_total = 0;
    std::uint64_t pixels_differing = 0;  // pixels with any channel differing
    int max_abs_diff = 0;                // over all channels
    double mse = 0.0;                    // mean squared channel difference
    double psnr = 0.0;                   // dB, +infinity when identical (MAX = 255)
    int bbox_x0 = 0, bbox_y0 = 0, bbox_x1 = -1, bbox_y1 = -1;  // inclusive bounding box of differing pixels
    int first_x = -1, first_y = -1;      // first differing pixel in row-major order
};

ImageDiff compare_images(ConstImageView a, ConstImageView b);

// 10·log10(255² / mse) in dB through the deterministic logarithm (detmath.hpp), so a reported PSNR is the
// same number on every machine; +infinity when mse == 0.
double psnr_from_mse(double mse);

// Heat-map of |a-b| (max over channels) as RGB: black = equal, then blue→green→yellow→red with the
// difference scaled so that `full_scale` maps to red (full_scale >= 1). Shapes must match.
Image diff_heatmap(ConstImageView a, ConstImageView b, int full_scale = 32);

}  // namespace facetex
