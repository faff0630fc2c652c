// The zlib stream inside facetex's PNG files (private to src/base/; SPEC.md §0.6): libdeflate (Debian's
// libdeflate-dev) at one fixed level, plugged into stb_image_write through its STBIW_ZLIB_COMPRESS hook, so
// stb_image_write still chooses the row filters and writes the chunks.
#pragma once

namespace facetex::png_deflate {

// The DEFLATE level every PNG is compressed at (libdeflate's scale, 1..12). Part of the file format's bytes,
// not of the pixels (SPEC.md §0.6 gives the sizes and times it was chosen by).
constexpr int kLevel = 4;

// stb_image_write's hook: the zlib stream (RFC 1950: header, DEFLATE at kLevel, Adler-32) of data[0, len),
// in memory from malloc() (stb_image_write frees it with free()), its size in *out_len; nullptr (and
// *out_len = 0) when memory runs out. `stb_quality` (stb's own level, 8) is ignored: the level is kLevel.
// Same input → same bytes: libdeflate's compressor is deterministic for a given version and level, and
// each call has a compressor of its own, so calls from several threads at once are safe.
unsigned char* zlib_compress(unsigned char* data, int len, int* out_len, int stb_quality);

}  // namespace facetex::png_deflate
