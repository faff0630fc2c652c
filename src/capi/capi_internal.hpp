// The C API's boundary (include/facetex/facetex.h, SPEC.md §8): the handles' definitions, the message writer,
// the argument checks shared by every function, and guarded(), which runs a function's body and turns every C++
// exception into a status so that none crosses into C.
#pragma once

#include "facetex/facetex.h"
#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#if defined(FACETEX_CORE_ONLY)
#include "../core/arena.hpp"
#include <csetjmp>
#endif

#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

struct facetex_mesh {
    facetex::Mesh mesh;
    std::uint64_t warnings = 0;
};

struct facetex_texture {
    facetex::Texture texture;
};

namespace facetex::capi {

// The library's image limits (ImageLimits' defaults, image.hpp) applied to every image crossing the C API.
constexpr int kMaxSide = 16384;
constexpr std::uint64_t kMaxBytes = std::uint64_t(1) << 30;

// Writes the concatenation of the parts into msg[0 .. msg_size) as the header states: always NUL-terminated
// when msg != NULL and msg_size > 0; a text that does not fit is cut to msg_size - 1 bytes whose last three are
// "..." (msg_size >= 4). Allocates nothing (it also reports std::bad_alloc).
void write_message(char* msg, std::size_t msg_size, const char* a, const char* b = "", const char* c = "",
                   const char* d = "");

// One call of the API: its function name (the messages' prefix) and the caller's message buffer.
class Call {
public:
    Call(const char* fn, char* msg, std::size_t msg_size) : fn_(fn), msg_(msg), msg_size_(msg_size) {
        write_message(msg_, msg_size_, "");
    }
    facetex_status ok() const { return FACETEX_OK; }
    // "FN: TEXT"
    facetex_status fail(facetex_status code, const std::string& text) const {
        write_message(msg_, msg_size_, fn_, ": ", text.c_str());
        return code;
    }
    facetex_status fail_noalloc(facetex_status code, const char* text, const char* detail = "") const {
        write_message(msg_, msg_size_, fn_, ": ", text, detail);
        return code;
    }

private:
    const char* fn_;
    char* msg_;
    std::size_t msg_size_;
};

// An Error as the messages carry it: Error::to_string() ("FILE:LINE:COL: error: MESSAGE") when it names an input,
// else the bare message (to_string() would give "error: MESSAGE" after the function's name).
inline std::string error_text(const Error& e) { return e.file.empty() ? e.message : e.to_string(); }

#if defined(FACETEX_CORE_ONLY)
// The core without an OS (SPEC.md §8.8): no exceptions. Runs body(call) inside a call scope of the caller's
// arena; operator new longjmps back here when the arena is exhausted (src/core/arena.hpp says why that is
// sound), and the failed call's blocks are freed. Writes the message without allocating.
facetex_status out_of_memory(const Call& call);

template <class F>
facetex_status guarded(const char* fn, char* msg, std::size_t msg_size, F&& body) noexcept {
    const Call call(fn, msg, msg_size);
    if (!core::arena_ready()) return call.fail_noalloc(FACETEX_ERR_NO_MEMORY, "no arena: call facetex_arena_init first");
    std::jmp_buf env;
    const bool outermost = core::call_begin(&env);
    if (outermost) {
        if (setjmp(env) != 0) {
            core::call_abandon();
            return out_of_memory(call);
        }
    }
    const facetex_status s = body(call);
    core::call_end(outermost);
    return s;
}
#else
// Runs body(call) and converts any exception into FACETEX_ERR_NO_MEMORY (std::bad_alloc, std::length_error) or
// FACETEX_ERR_INTERNAL (anything else), without allocating.
template <class F>
facetex_status guarded(const char* fn, char* msg, std::size_t msg_size, F&& body) noexcept {
    Call call(fn, msg, msg_size);
    try {
        return body(call);
    } catch (const std::bad_alloc&) {
        return call.fail_noalloc(FACETEX_ERR_NO_MEMORY, "out of memory");
    } catch (const std::length_error&) {
        return call.fail_noalloc(FACETEX_ERR_NO_MEMORY, "out of memory (length error)");
    } catch (const std::exception& e) {
        return call.fail_noalloc(FACETEX_ERR_INTERNAL, "internal error: ", e.what());
    } catch (...) {
        return call.fail_noalloc(FACETEX_ERR_INTERNAL, "internal error: unknown exception");
    }
}
#endif

// The buffer rules: p == NULL with capacity > 0 is FACETEX_ERR_NULL_ARGUMENT ("WHAT is NULL with capacity N");
// capacity < need is FACETEX_ERR_BUFFER_TOO_SMALL ("WHAT buffer too small: NEED UNITS needed, CAPACITY given"),
// *needed = need when needed is not NULL. FACETEX_OK otherwise (including p == NULL, capacity 0, need 0).
facetex_status check_buffer(const Call& call, const void* p, std::size_t capacity, std::size_t need,
                            std::size_t* needed, const char* what, const char* units);

// An input image: not NULL, data not NULL, 1..kMaxSide per side (LIMIT above), channels in [min_c, max_c],
// stride 0 or >= width * channels, width * height * channels <= kMaxBytes. On success *view is set.
facetex_status check_image(const Call& call, const facetex_image* img, const char* what, int min_c, int max_c,
                           ConstImageView* view);

// An output size: 1..kMaxSide per side and w * h * c <= kMaxBytes, else FACETEX_ERR_LIMIT naming WHAT.
facetex_status check_output_size(const Call& call, int w, int h, int c, const char* what);

// A 0/1 flag or an enumeration value in [0, count): FACETEX_ERR_INVALID_ARGUMENT naming WHAT otherwise.
facetex_status check_enum(const Call& call, int value, int count, const char* what);
facetex_status check_threads(const Call& call, int threads, const char* what);

}  // namespace facetex::capi
