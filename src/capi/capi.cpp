// The C API's shared part (facetex.h, SPEC.md §8): messages, argument checks, version, status names, SHA-256.
#include "capi_internal.hpp"

#include "facetex/common.hpp"
#include "facetex/sha256.hpp"

#include <cstring>

namespace facetex::capi {

void write_message(char* msg, std::size_t msg_size, const char* a, const char* b, const char* c, const char* d) {
    if (!msg || msg_size == 0) return;
    const char* parts[4] = {a, b, c, d};
    std::size_t n = 0;
    bool cut = false;
    for (const char* p : parts) {
        for (; p && *p; ++p) {
            if (n + 1 >= msg_size) {
                cut = true;
                break;
            }
            msg[n++] = *p;
        }
        if (cut) break;
    }
    msg[n] = '\0';
    // Truncation is stated: the last three bytes before the NUL become "...".
    if (cut && msg_size >= 4) std::memcpy(msg + msg_size - 4, "...", 3);
}

#if defined(FACETEX_CORE_ONLY)
namespace {
// Decimal digits of v at p, without allocating; returns the end.
char* put_decimal(char* p, std::uint64_t v) {
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = static_cast<char>('0' + v % 10);
        v /= 10;
    } while (v);
    while (n) *p++ = tmp[--n];
    return p;
}
}  // namespace

facetex_status out_of_memory(const Call& call) {
    facetex_arena_stats st;
    facetex_arena_get_stats(&st, 0);
    char text[128];
    char* p = text;
    const auto put = [&p](const char* s) {
        while (*s) *p++ = *s++;
    };
    put("out of memory: the arena of ");
    p = put_decimal(p, st.capacity);
    put(" bytes has no free block for ");
    p = put_decimal(p, core::failed_request());
    put(" more bytes");
    *p = '\0';
    return call.fail_noalloc(FACETEX_ERR_NO_MEMORY, text);
}
#endif

facetex_status check_buffer(const Call& call, const void* p, std::size_t capacity, std::size_t need,
                            std::size_t* needed, const char* what, const char* units) {
    if (!p && capacity > 0)
        return call.fail(FACETEX_ERR_NULL_ARGUMENT,
                         std::string(what) + " is NULL with capacity " + std::to_string(capacity));
    if (capacity < need) {
        if (needed) *needed = need;
        return call.fail(FACETEX_ERR_BUFFER_TOO_SMALL, std::string(what) + " buffer too small: " +
                                                           std::to_string(need) + " " + units + " needed, " +
                                                           std::to_string(capacity) + " given");
    }
    return FACETEX_OK;
}

facetex_status check_output_size(const Call& call, int w, int h, int c, const char* what) {
    if (w > kMaxSide || h > kMaxSide ||
        std::uint64_t(w) * std::uint64_t(h) * std::uint64_t(c) > kMaxBytes)
        return call.fail(FACETEX_ERR_LIMIT, std::string(what) + " " + std::to_string(w) + "x" + std::to_string(h) +
                                                "x" + std::to_string(c) + " is over the limits (" +
                                                std::to_string(kMaxSide) + " pixels per side, " +
                                                std::to_string(kMaxBytes) + " bytes)");
    return FACETEX_OK;
}

facetex_status check_image(const Call& call, const facetex_image* img, const char* what, int min_c, int max_c,
                           ConstImageView* view) {
    const std::string w(what);
    if (!img) return call.fail(FACETEX_ERR_NULL_ARGUMENT, w + " is NULL");
    if (!img->data) return call.fail(FACETEX_ERR_NULL_ARGUMENT, w + "->data is NULL");
    if (img->width < 1 || img->height < 1)
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, w + " size " + std::to_string(img->width) + "x" +
                                                           std::to_string(img->height) +
                                                           ": width and height must be >= 1");
    if (img->channels < min_c || img->channels > max_c) {
        const std::string expected =
            min_c == max_c ? std::to_string(min_c)
                           : (max_c == min_c + 1 ? std::to_string(min_c) + " or " + std::to_string(max_c)
                                                 : std::to_string(min_c) + ".." + std::to_string(max_c));
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, w + "->channels is " + std::to_string(img->channels) +
                                                           " (expected " + expected + ")");
    }
    if (const facetex_status s = check_output_size(call, img->width, img->height, img->channels, what)) return s;
    const std::size_t row = std::size_t(img->width) * std::size_t(img->channels);
    if (img->stride != 0 && img->stride < row)
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, w + "->stride " + std::to_string(img->stride) +
                                                           " is less than width * channels = " + std::to_string(row));
    const std::size_t stride = img->stride ? img->stride : row;
    *view = ConstImageView{img->data, img->width, img->height, img->channels, static_cast<std::ptrdiff_t>(stride)};
    return FACETEX_OK;
}

facetex_status check_enum(const Call& call, int value, int count, const char* what) {
    if (value < 0 || value >= count)
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, std::string(what) + " is " + std::to_string(value) +
                                                           " (expected 0.." + std::to_string(count - 1) + ")");
    return FACETEX_OK;
}

facetex_status check_threads(const Call& call, int threads, const char* what) {
    if (threads < 0)
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                         std::string(what) + " is " + std::to_string(threads) + " (expected >= 0)");
    return FACETEX_OK;
}

}  // namespace facetex::capi

using namespace facetex::capi;

extern "C" {

const char* facetex_version(void) { return facetex::version(); }

const char* facetex_status_name(int status) {
    switch (status) {
        case FACETEX_OK: return "FACETEX_OK";
        case FACETEX_ERR_NULL_ARGUMENT: return "FACETEX_ERR_NULL_ARGUMENT";
        case FACETEX_ERR_INVALID_ARGUMENT: return "FACETEX_ERR_INVALID_ARGUMENT";
        case FACETEX_ERR_LIMIT: return "FACETEX_ERR_LIMIT";
        case FACETEX_ERR_BUFFER_TOO_SMALL: return "FACETEX_ERR_BUFFER_TOO_SMALL";
        case FACETEX_ERR_PARSE: return "FACETEX_ERR_PARSE";
        case FACETEX_ERR_FAILED: return "FACETEX_ERR_FAILED";
        case FACETEX_ERR_NO_MEMORY: return "FACETEX_ERR_NO_MEMORY";
        case FACETEX_ERR_INTERNAL: return "FACETEX_ERR_INTERNAL";
        default: return "FACETEX_STATUS_UNKNOWN";
    }
}

facetex_status facetex_sha256_hex(const void* data, size_t size, char hex[65], char* msg, size_t msg_size) {
    return guarded("facetex_sha256_hex", msg, msg_size, [&](const Call& call) {
        if (!hex) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "hex is NULL");
        if (!data && size > 0)
            return call.fail(FACETEX_ERR_NULL_ARGUMENT, "data is NULL with size " + std::to_string(size));
        facetex::Sha256 h;
        if (size > 0) h.update(data, size);
        const std::string s = h.finish_hex();
        std::memcpy(hex, s.c_str(), 65);
        return call.ok();
    });
}

}  // extern "C"
