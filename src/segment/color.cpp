// RGB <-> HSV (include/facetex/color.hpp, SPEC.md section 2.1-2.3).
//
// Two forward 8-bit kernels with identical bytes, chosen in rgb_to_hsv_row:
//   * scalar (the reference, color_ref.cpp): the integer formula of OpenCV 4.6 with the tables sdiv/hdiv
//     built by exact integer rounding (color_internal.hpp);
//   * AVX2 (x86 only, selected at run time): 16 pixels per step. The table entries are recomputed in-register
//     as rne(float(N) / float(D)) instead of being looked up (the per-lane table lookups are what limit
//     OpenCV): N = 255 * 2^12 with D = v for sdiv, N = HR * 2^12 with D = 6d for hdiv (HR = 180 or 256).
//     Why this is exact: no entry round(N / D) is a tie (a tie needs 2D to divide 2N with an odd quotient,
//     impossible for D <= 1530 given N = 2^12 * 3 * 5 * 17, 2^14 * 45 or 2^20; the tests check every entry).
//     A non-tie N/D with D = v is at least 1/(2v) from a half-integer (1/(12d) for D = 6d), while one binary32
//     rounding of the quotient errs by at most (N/D) * 2^-24 <= 0.063/v (<= 0.011/d) — always less. So
//     rounding the float quotient to the nearest integer gives the table entry.
#include "facetex/color.hpp"

#include "color_internal.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#define FACETEX_X86 1
#include <immintrin.h>
#endif

namespace facetex {

using namespace color_detail;

namespace {

#ifdef FACETEX_X86
// pshufb masks, built once: deinterleave (scn = 3 or 4) and re-interleave to H,S,V.
struct ShuffleMasks {
    alignas(16) std::uint8_t de3[3][3][16];  // [channel][source register][byte]
    alignas(16) std::uint8_t de4[3][4][16];
    alignas(16) std::uint8_t il[3][3][16];   // [output register][channel][byte]
    ShuffleMasks() {
        for (int c = 0; c < 3; ++c) {
            for (int reg = 0; reg < 3; ++reg)
                for (int k = 0; k < 16; ++k) {
                    int q = 3 * k + c;
                    de3[c][reg][k] = static_cast<std::uint8_t>(q / 16 == reg ? q % 16 : 0x80);
                }
            for (int reg = 0; reg < 4; ++reg)
                for (int k = 0; k < 16; ++k) {
                    int q = 4 * k + c;
                    de4[c][reg][k] = static_cast<std::uint8_t>(q / 16 == reg ? q % 16 : 0x80);
                }
        }
        for (int o = 0; o < 3; ++o)
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < 16; ++j) {
                    int q = 16 * o + j;
                    il[o][c][j] = static_cast<std::uint8_t>(q % 3 == c ? q / 3 : 0x80);
                }
    }
};

const ShuffleMasks& masks() {
    static const ShuffleMasks m;
    return m;
}

bool cpu_has_avx2() {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
    }();
    return has;
}

__attribute__((target("avx2"))) inline __m128i shuf(const std::uint8_t* mask, __m128i x) {
    return _mm_shuffle_epi8(x, _mm_load_si128(reinterpret_cast<const __m128i*>(mask)));
}

// 8 lanes: round(N / max(x, 1)) as int32, see the file comment for why this equals the table entry.
__attribute__((target("avx2"))) inline __m256i recip_table(__m256 num, __m256i x) {
    __m256 q = _mm256_div_ps(num, _mm256_cvtepi32_ps(_mm256_max_epi32(x, _mm256_set1_epi32(1))));
    return _mm256_cvttps_epi32(_mm256_round_ps(q, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
}

__attribute__((target("avx2"))) void hsv_row_avx2(const std::uint8_t* src, int scn, std::uint8_t* dst, int n,
                                                  HueRange range) {
    const ShuffleMasks& mk = masks();
    const bool full = range == HueRange::full256;
    // Hue tables: round(HR * 2^12 / (6 d)); the divisor is 6d (exact in float) with numerator HR * 2^12.
    const __m256 sdiv_num = _mm256_set1_ps(static_cast<float>(255 << kHsvShift));
    const __m256 hdiv_num = _mm256_set1_ps(static_cast<float>((full ? 256 : 180) << kHsvShift));
    const __m256i six = _mm256_set1_epi32(6);
    const __m256i half = _mm256_set1_epi32(1 << (kHsvShift - 1));
    const __m256i hr = _mm256_set1_epi32(full ? 256 : 180);
    int i = 0;
    for (; i + 16 <= n; i += 16, src += 16 * scn, dst += 48) {
        __m128i r8, g8, b8;
        if (scn == 3) {
            __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
            __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 16));
            __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 32));
            r8 = _mm_or_si128(_mm_or_si128(shuf(mk.de3[0][0], a), shuf(mk.de3[0][1], b)), shuf(mk.de3[0][2], c));
            g8 = _mm_or_si128(_mm_or_si128(shuf(mk.de3[1][0], a), shuf(mk.de3[1][1], b)), shuf(mk.de3[1][2], c));
            b8 = _mm_or_si128(_mm_or_si128(shuf(mk.de3[2][0], a), shuf(mk.de3[2][1], b)), shuf(mk.de3[2][2], c));
        } else {
            __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
            __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 16));
            __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 32));
            __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 48));
            __m128i ch[3];
            for (int k = 0; k < 3; ++k)
                ch[k] = _mm_or_si128(_mm_or_si128(shuf(mk.de4[k][0], a), shuf(mk.de4[k][1], b)),
                                     _mm_or_si128(shuf(mk.de4[k][2], c), shuf(mk.de4[k][3], d)));
            r8 = ch[0];
            g8 = ch[1];
            b8 = ch[2];
        }
        __m128i v8 = _mm_max_epu8(_mm_max_epu8(r8, g8), b8);
        __m128i m8 = _mm_min_epu8(_mm_min_epu8(r8, g8), b8);
        __m128i d8 = _mm_sub_epi8(v8, m8);
        // 16 lanes of int16: hue numerator n in [-255, 1020], R tested before G.
        __m256i r = _mm256_cvtepu8_epi16(r8), g = _mm256_cvtepu8_epi16(g8), b = _mm256_cvtepu8_epi16(b8);
        __m256i d = _mm256_cvtepu8_epi16(d8);
        __m256i isr = _mm256_cvtepi8_epi16(_mm_cmpeq_epi8(v8, r8));
        __m256i isg = _mm256_cvtepi8_epi16(_mm_cmpeq_epi8(v8, g8));
        __m256i n_r = _mm256_sub_epi16(g, b);
        __m256i n_g = _mm256_add_epi16(_mm256_sub_epi16(b, r), _mm256_add_epi16(d, d));
        __m256i n_b = _mm256_add_epi16(_mm256_sub_epi16(r, g), _mm256_slli_epi16(d, 2));
        __m256i num = _mm256_blendv_epi8(_mm256_blendv_epi8(n_b, n_g, isg), n_r, isr);
        __m256i s32[2], h32[2];
        for (int half_i = 0; half_i < 2; ++half_i) {
            __m256i v = _mm256_cvtepu8_epi32(half_i ? _mm_srli_si128(v8, 8) : v8);
            __m256i dd = _mm256_cvtepu8_epi32(half_i ? _mm_srli_si128(d8, 8) : d8);
            __m256i nn = _mm256_cvtepi16_epi32(half_i ? _mm256_extracti128_si256(num, 1) : _mm256_castsi256_si128(num));
            __m256i sdiv = recip_table(sdiv_num, v);
            __m256i hdiv = recip_table(hdiv_num, _mm256_mullo_epi32(_mm256_max_epi32(dd, _mm256_set1_epi32(1)), six));
            // d = 0 gives n = 0 (all channels equal), so the hdiv value there does not matter.
            s32[half_i] = _mm256_srli_epi32(_mm256_add_epi32(_mm256_mullo_epi32(dd, sdiv), half), kHsvShift);
            __m256i h = _mm256_srai_epi32(_mm256_add_epi32(_mm256_mullo_epi32(nn, hdiv), half), kHsvShift);
            h32[half_i] = _mm256_add_epi32(h, _mm256_and_si256(_mm256_cmpgt_epi32(_mm256_setzero_si256(), h), hr));
        }
        __m256i s16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(s32[0], s32[1]), 0xD8);
        __m256i h16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(h32[0], h32[1]), 0xD8);
        __m128i s8 = _mm_packus_epi16(_mm256_castsi256_si128(s16), _mm256_extracti128_si256(s16, 1));
        __m128i h8 = _mm_packus_epi16(_mm256_castsi256_si128(h16), _mm256_extracti128_si256(h16, 1));
        for (int o = 0; o < 3; ++o) {
            __m128i x = _mm_or_si128(_mm_or_si128(shuf(mk.il[o][0], h8), shuf(mk.il[o][1], s8)), shuf(mk.il[o][2], v8));
            _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 16 * o), x);
        }
    }
    if (i < n) rgb_to_hsv_row_reference(src, scn, dst, n - i, range);
}
#endif

// OpenCV's HSV2RGB_native (scalar), hscale = 6 / hue range. Inputs: h in hue units, s and v in [0, 1].
// Output order R, G, B.
inline void hsv_native(float h, float s, float v, float hscale, float* rgb) {
    float r, g, b;
    if (s == 0.f) {
        r = g = b = v;
    } else {
        static const int sector_data[6][3] = {{1, 3, 0}, {1, 0, 2}, {3, 0, 1}, {0, 2, 1}, {0, 1, 3}, {2, 1, 0}};
        h = h * hscale;
        if (h < 0.f) {
            do h = h + 6.f;
            while (h < 0.f);
        } else if (h >= 6.f) {
            do h = h - 6.f;
            while (h >= 6.f);
        }
        int sector = static_cast<int>(std::floor(h));
        h = h - static_cast<float>(sector);
        if (static_cast<unsigned>(sector) >= 6u) {
            sector = 0;
            h = 0.f;
        }
        float tab[4];
        tab[0] = v;
        tab[1] = v * (1.f - s);
        tab[2] = v * (1.f - (s * h));
        tab[3] = v * (1.f - (s * (1.f - h)));
        b = tab[sector_data[sector][0]];
        g = tab[sector_data[sector][1]];
        r = tab[sector_data[sector][2]];
    }
    rgb[0] = r;
    rgb[1] = g;
    rgb[2] = b;
}

// cvRound + saturate to 0..255 (round to nearest, ties to even).
inline std::uint8_t sat_round_u8(float x) {
    long k = std::lrint(x);
    return static_cast<std::uint8_t>(std::min<long>(std::max<long>(k, 0), 255));
}

}  // namespace

const std::int32_t* hsv_sdiv_table() { return tables().sdiv; }
const std::int32_t* hsv_hdiv_table(HueRange range) {
    return range == HueRange::deg180 ? tables().hdiv180 : tables().hdiv256;
}

Hsv8 rgb_to_hsv8(std::uint8_t r, std::uint8_t g, std::uint8_t b, HueRange range) {
    std::uint8_t out[3];
    const HsvTables& t = tables();
    hsv8_scalar(r, g, b, t.sdiv, range == HueRange::deg180 ? t.hdiv180 : t.hdiv256, hue_range_value(range), out);
    return Hsv8{out[0], out[1], out[2]};
}

void hsv8_to_rgb(Hsv8 hsv, std::uint8_t out[3], HueRange range) {
    // OpenCV 4.6 uses hrange 255 (not 256) for the 8-bit FULL inverse: H = 255 maps to 360 degrees.
    const float hscale = 6.0f / (range == HueRange::deg180 ? 180.0f : 255.0f);
    float rgb[3];
    hsv_native(static_cast<float>(hsv.h), static_cast<float>(hsv.s) * (1.0f / 255.0f),
               static_cast<float>(hsv.v) * (1.0f / 255.0f), hscale, rgb);
    for (int c = 0; c < 3; ++c) out[c] = sat_round_u8(rgb[c] * 255.0f);
}

const char* hsv_kernel_name() {
#ifdef FACETEX_X86
    if (cpu_has_avx2()) return "avx2";
#endif
    return "scalar";
}

// The dispatch: the AVX2 kernel where the CPU has it, else the scalar reference row.
void rgb_to_hsv_row(const std::uint8_t* src, int src_channels, std::uint8_t* dst, int n, HueRange range) {
    assert(src_channels == 3 || src_channels == 4);
    assert(n >= 0);
#ifdef FACETEX_X86
    if (cpu_has_avx2()) {
        hsv_row_avx2(src, src_channels, dst, n, range);
        return;
    }
#endif
    rgb_to_hsv_row_reference(src, src_channels, dst, n, range);
}

void rgb_to_hsv(ConstImageView src, ImageView dst, HueRange range, int threads) {
    assert(src.channels == 3 || src.channels == 4);
    assert(dst.channels == 3 && dst.width == src.width && dst.height == src.height);
    if (src.empty()) return;
    // Items: bands of 16 rows, fixed by the image size.
    constexpr int kBand = 16;
    const int bands = (src.height + kBand - 1) / kBand;
    auto work = [&](std::int64_t item) {
        int y0 = static_cast<int>(item) * kBand, y1 = std::min(src.height, y0 + kBand);
        for (int y = y0; y < y1; ++y) rgb_to_hsv_row(src.row(y), src.channels, dst.row(y), src.width, range);
    };
    if (threads == 1 || bands == 1) {
        for (int b = 0; b < bands; ++b) work(b);
    } else {
        parallel_for(bands, threads, work);
    }
}

Image rgb_to_hsv(ConstImageView src, HueRange range, int threads) {
    Image out(src.width, src.height, 3);
    rgb_to_hsv(src, out.view(), range, threads);
    return out;
}

Image hsv_to_rgb(ConstImageView src, HueRange range, int threads) {
    assert(src.channels == 3);
    Image out(src.width, src.height, 3);
    if (src.empty()) return out;
    parallel_for(src.height, threads, [&](std::int64_t yy) {
        int y = static_cast<int>(yy);
        const std::uint8_t* s = src.row(y);
        std::uint8_t* d = out.row(y);
        for (int x = 0; x < src.width; ++x, s += 3, d += 3) hsv8_to_rgb(Hsv8{s[0], s[1], s[2]}, d, range);
    });
    return out;
}

HsvF rgb_to_hsv_f(float r, float g, float b) {
    float v = r, vmin = r;
    if (v < g) v = g;
    if (v < b) v = b;
    if (vmin > g) vmin = g;
    if (vmin > b) vmin = b;
    float diff = v - vmin;
    float s = diff / (std::fabs(v) + FLT_EPSILON);
    diff = static_cast<float>(60.0 / static_cast<double>(diff + FLT_EPSILON));
    float h;
    if (v == r)
        h = (g - b) * diff;
    else if (v == g)
        h = ((b - r) * diff) + 120.f;
    else
        h = ((r - g) * diff) + 240.f;
    if (h < 0.f) h = h + 360.f;
    return HsvF{h, s, v};
}

void hsv_f_to_rgb(HsvF hsv, float out[3]) { hsv_native(hsv.h, hsv.s, hsv.v, 6.0f / 360.0f, out); }

ImageF32 rgb_to_hsv_f32(const ImageF32& src) {
    assert(src.channels == 3 || src.channels == 4);
    ImageF32 out(src.width, src.height, 3);
    const std::size_t n = static_cast<std::size_t>(src.width) * static_cast<std::size_t>(src.height);
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = src.data.data() + i * static_cast<std::size_t>(src.channels);
        HsvF h = rgb_to_hsv_f(p[0], p[1], p[2]);
        out.data[3 * i] = h.h;
        out.data[3 * i + 1] = h.s;
        out.data[3 * i + 2] = h.v;
    }
    return out;
}

ImageF32 hsv_to_rgb_f32(const ImageF32& src) {
    assert(src.channels == 3);
    ImageF32 out(src.width, src.height, 3);
    const std::size_t n = static_cast<std::size_t>(src.width) * static_cast<std::size_t>(src.height);
    for (std::size_t i = 0; i < n; ++i)
        hsv_f_to_rgb(HsvF{src.data[3 * i], src.data[3 * i + 1], src.data[3 * i + 2]}, out.data.data() + 3 * i);
    return out;
}

}  // namespace facetex
