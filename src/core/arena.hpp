// The caller's arena of the core without an OS (FACETEX_CORE_ONLY, SPEC.md §8.8): the allocator behind the
// global operator new/delete of a core build, and the call scope that the C API's guarded() opens around each
// function body so that an exhausted arena becomes FACETEX_ERR_NO_MEMORY instead of a crash.
//
// Why setjmp/longjmp: with -fno-exceptions operator new can neither throw std::bad_alloc nor return NULL (every
// caller, std::vector included, assumes a valid pointer). So on exhaustion inside a C API call, operator new
// longjmps back to that call's guarded(), which returns FACETEX_ERR_NO_MEMORY. The frames it skips hold nothing
// but arena memory (the core has no files, locks or threads), and that memory is reclaimed exactly: every
// block records the call (epoch) that allocated it, and the failed call's blocks are freed in one sweep. No
// block of an earlier call can be freed by a failing one (handles are immutable; destroy never allocates), and
// no pointer into a swept block survives the call: the core keeps no allocation across calls except the
// handles, and its per-call scratch (call_scratch) is released at the end of every call.
#pragma once

#include <csetjmp>
#include <cstddef>

namespace facetex::core {

// True once facetex_arena_init has been given a buffer.
bool arena_ready();

// Opens a C API call. The outermost call (returns true) makes `env` the target of the longjmp on exhaustion;
// a nested call (false) shares the outer call's target and blocks.
bool call_begin(std::jmp_buf* env);
// Closes a call that returned normally: releases the call scratch (outermost call only).
void call_end(bool outermost);
// After the longjmp: frees every block the failed call allocated, releases the scratch, closes the call.
void call_abandon();
// The request that failed (bytes), for the message.
std::size_t failed_request();

// A scratch buffer of at least `bytes` bytes for slot 0..31, reused within one C API call and released at its
// end (the core's replacement for per-thread scratch that would outlive a call). Contents are unspecified.
void* call_scratch(int slot, std::size_t bytes);

}  // namespace facetex::core
