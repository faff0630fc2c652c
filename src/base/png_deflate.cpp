// The zlib stream of facetex's PNG files through libdeflate (png_deflate.hpp, SPEC.md §0.6).
//
// Why libdeflate and not stb_image_write's built-in zlib: stb's compressor (level 8: a hash chain with
// 2^quality-limited searches, one fixed Huffman block) took about two thirds of `facetex texture`'s time; libdeflate
// (a small, maintained Debian library) with dynamic Huffman blocks is several times faster at this level
// and gives smaller files. The bytes stay deterministic: one compressor per call, fixed level.
#include "png_deflate.hpp"

#include <libdeflate.h>

#include <cassert>
#include <cstdlib>

namespace facetex::png_deflate {

unsigned char* zlib_compress(unsigned char* data, int len, int* out_len, int /*stb_quality*/) {
    assert(data != nullptr && len >= 0 && out_len != nullptr);
    *out_len = 0;
    libdeflate_compressor* c = libdeflate_alloc_compressor(kLevel);
    if (!c) return nullptr;
    const std::size_t n = static_cast<std::size_t>(len);
    const std::size_t bound = libdeflate_zlib_compress_bound(c, n);
    auto* out = static_cast<unsigned char*>(std::malloc(bound));
    std::size_t size = 0;
    if (out) size = libdeflate_zlib_compress(c, data, n, out, bound);
    libdeflate_free_compressor(c);
    // The bound is libdeflate's worst case, so size 0 (no room) cannot happen; treated as a failure anyway.
    if (out && size == 0) {
        std::free(out);
        out = nullptr;
    }
    if (out) *out_len = static_cast<int>(size);
    return out;
}

}  // namespace facetex::png_deflate
