// facetex/common.hpp — errors as values, shared by every stage.
//
// Contract violations (a caller passing a null view, a negative size) are programming errors and are
// checked with assert(). Bad *data* (a truncated file, a malformed number, an index out of range) is never
// asserted: the function returns an Error that names the input, the place in it and what was expected.
#pragma once

#include <cfloat>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

// Every float and double operation rounds to its own type (FLT_EVAL_METHOD 0): on 32-bit x86, x87 arithmetic
// keeps 80-bit intermediates and rounds twice, which moves output bytes. Such a build fails here, loudly, rather
// than drift: build 32-bit x86 with -msse2 -mfpmath=sse (tools/cmake/i686-linux-gnu.cmake does).
#if defined(__i386__) && !defined(__SSE2_MATH__)
#error "facetex on 32-bit x86 needs SSE2 floating point (-msse2 -mfpmath=sse): x87 arithmetic changes output bytes"
#endif
static_assert(FLT_EVAL_METHOD == 0, "facetex needs float/double evaluated in their own precision (FLT_EVAL_METHOD 0)");

namespace facetex {

// Where and why something failed. `file` may be empty (in-memory input); `line`/`column` are 1-based and 0
// means "not applicable". to_string() gives the CLI form "FILE[:LINE[:COL]]: error: MESSAGE".
struct Error {
    std::string file;
    std::int64_t line = 0;
    std::int64_t column = 0;
    std::string message;

    Error() = default;
    explicit Error(std::string msg) : message(std::move(msg)) {}
    Error(std::string f, std::string msg) : file(std::move(f)), message(std::move(msg)) {}
    Error(std::string f, std::int64_t l, std::int64_t c, std::string msg)
        : file(std::move(f)), line(l), column(c), message(std::move(msg)) {}

    // "FILE:LINE:COL: error: MESSAGE" with the absent parts left out.
    std::string to_string() const;
};

// A value or an Error. Deliberately small: ok(), value(), error(), and explicit construction from either.
template <class T>
class Result {
public:
    Result(T v) : value_(std::move(v)) {}                 // NOLINT(implicit): returning a value is success
    Result(Error e) : error_(std::move(e)) {}             // NOLINT(implicit): returning an Error is failure
    bool ok() const { return value_.has_value(); }
    explicit operator bool() const { return ok(); }
    T& value() & { return *value_; }
    const T& value() const& { return *value_; }
    T&& value() && { return std::move(*value_); }
    T* operator->() { return &*value_; }
    const T* operator->() const { return &*value_; }
    T& operator*() & { return *value_; }
    const T& operator*() const& { return *value_; }
    const Error& error() const { return error_; }

private:
    std::optional<T> value_;
    Error error_;
};

// Success or an Error.
class Status {
public:
    Status() = default;
    Status(Error e) : failed_(true), error_(std::move(e)) {}  // NOLINT(implicit)
    static Status success() { return Status(); }
    bool ok() const { return !failed_; }
    explicit operator bool() const { return ok(); }
    const Error& error() const { return error_; }

private:
    bool failed_ = false;
    Error error_;
};

// Library version, "MAJOR.MINOR.PATCH".
const char* version();

}  // namespace facetex
