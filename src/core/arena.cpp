// The caller's arena (arena.hpp, SPEC.md §8.8): a first-fit allocator with boundary tags over one buffer, the
// global operator new/delete of a core build, and facetex_arena_init / facetex_arena_get_stats.
//
// Layout: the buffer (start rounded up to 16 bytes) is a sequence of blocks, each a 16-byte header followed by
// its payload; sizes are in units of 16 bytes, so every payload is 16-byte aligned (alignof(max_align_t) on the
// targets: x86-64 and arm-none-eabi). A block's header holds its size, its predecessor's size (to merge a freed
// block with a free predecessor in O(1)), the epoch of the call that allocated it and whether it is in use.
// Allocation takes the first free block large enough, at or after `hint_` (no free block lies below it),
// splitting off the rest when that is at least 2 units; a free merges with free neighbours. Deterministic: the
// same calls give the same addresses — not that any output byte depends on an address.
#include "arena.hpp"

#include "facetex/facetex.h"

#include <cfloat>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

// The core's bytes assume IEEE binary32/binary64 arithmetic evaluated in its own type (SPEC.md §8.8): a target
// with excess precision (x87: FLT_EVAL_METHOD 2) fails here, loudly, instead of drifting.
static_assert(FLT_EVAL_METHOD == 0, "facetex core: float expressions must be evaluated in their own type (FLT_EVAL_METHOD 0)");

namespace facetex::core {
namespace {

struct Header {
    std::uint32_t units;       // this block, header included, in 16-byte units
    std::uint32_t prev_units;  // the block before it (0 for the first)
    std::uint32_t epoch;       // the C API call that allocated it (0: outside any call)
    std::uint32_t used;        // 1 in use, 0 free
};
static_assert(sizeof(Header) == 16, "the header is one unit");
constexpr std::size_t kUnit = 16;
constexpr int kSlots = 32;

struct Arena {
    Header* base = nullptr;  // first block
    Header* end = nullptr;   // one past the last block
    Header* hint = nullptr;  // no free block lies below it
    std::size_t capacity = 0, in_use = 0, peak = 0, blocks = 0, failed = 0;
    std::uint32_t epoch = 0, next_epoch = 1;
    int depth = 0;
    std::jmp_buf* target = nullptr;
    void* slot[kSlots] = {};
    std::size_t slot_bytes[kSlots] = {};
};
Arena g;

Header* next_of(Header* b) { return b + b->units; }
Header* prev_of(Header* b) { return b - b->prev_units; }

[[noreturn]] void exhausted(std::size_t bytes) {
    g.failed = bytes;
    // Inside a C API call: back to its guarded(), which reports FACETEX_ERR_NO_MEMORY (arena.hpp says why).
    if (g.target) std::longjmp(*g.target, 1);
    // Outside any call (a caller's own new in a core program, or before facetex_arena_init): nothing to return to.
    std::abort();
}

// The free block b (already marked free, counted out) merged with free neighbours; returns the merged block.
Header* merge(Header* b) {
    Header* n = next_of(b);
    if (n < g.end && !n->used) {
        b->units += n->units;
        --g.blocks;
        if (next_of(b) < g.end) next_of(b)->prev_units = b->units;
    }
    if (b != g.base) {
        Header* p = prev_of(b);
        if (!p->used) {
            p->units += b->units;
            --g.blocks;
            if (next_of(p) < g.end) next_of(p)->prev_units = p->units;
            b = p;
        }
    }
    if (b < g.hint) g.hint = b;
    return b;
}

Header* release(Header* b) {
    b->used = 0;
    g.in_use -= std::size_t(b->units) * kUnit;
    return merge(b);
}

void* allocate(std::size_t bytes, bool may_fail) {
    if (!g.base) {
        if (may_fail) return nullptr;
        exhausted(bytes);
    }
    if (bytes == 0) bytes = 1;
    // Units needed: the payload rounded up, plus the header; refused above the arena's own size.
    if (bytes > g.capacity) {
        if (may_fail) return nullptr;
        exhausted(bytes);
    }
    const std::uint32_t need = static_cast<std::uint32_t>((bytes + kUnit - 1) / kUnit + 1);
    for (Header* b = g.hint; b < g.end; b = next_of(b)) {
        if (b->used || b->units < need) continue;
        if (b->units - need >= 2) {  // split: the rest stays free
            Header* rest = b + need;
            rest->units = b->units - need;
            rest->prev_units = need;
            rest->epoch = 0;
            rest->used = 0;
            if (next_of(rest) < g.end) next_of(rest)->prev_units = rest->units;
            b->units = need;
            ++g.blocks;
        }
        b->used = 1;
        b->epoch = g.epoch;
        g.in_use += std::size_t(b->units) * kUnit;
        if (g.in_use > g.peak) g.peak = g.in_use;
        // The hint may move past b only when no free block lay between it and b.
        if (b == g.hint) g.hint = next_of(b);
        return b + 1;
    }
    if (may_fail) return nullptr;
    exhausted(bytes);
}

void deallocate(void* p) {
    if (!p) return;
    release(static_cast<Header*>(p) - 1);
}

// Alignments above 16: over-allocate, keep the block's payload address in the word before the aligned pointer.
void* allocate_aligned(std::size_t bytes, std::size_t align, bool may_fail) {
    if (align <= kUnit) return allocate(bytes, may_fail);
    void* raw = allocate(bytes + align + sizeof(void*), may_fail);
    if (!raw) return nullptr;
    std::uintptr_t a = reinterpret_cast<std::uintptr_t>(raw) + sizeof(void*);
    a = (a + align - 1) / align * align;
    reinterpret_cast<void**>(a)[-1] = raw;
    return reinterpret_cast<void*>(a);
}
void deallocate_aligned(void* p, std::size_t align) {
    if (!p) return;
    if (align <= kUnit) return deallocate(p);
    deallocate(static_cast<void**>(p)[-1]);
}

void release_slots() {
    for (int i = 0; i < kSlots; ++i) {
        deallocate(g.slot[i]);
        g.slot[i] = nullptr;
        g.slot_bytes[i] = 0;
    }
}

}  // namespace

bool arena_ready() { return g.base != nullptr; }

bool call_begin(std::jmp_buf* env) {
    if (g.depth++ > 0) return false;
    g.epoch = g.next_epoch++;
    if (g.next_epoch == 0) g.next_epoch = 1;  // 0 is "outside any call"
    g.target = env;
    return true;
}

void call_end(bool outermost) {
    if (!outermost) {
        --g.depth;
        return;
    }
    release_slots();
    g.target = nullptr;
    g.epoch = 0;
    g.depth = 0;
}

void call_abandon() {
    // Every block of the failed call, the scratch slots among them, in address order; a merge may move the
    // walk back to a free predecessor, from which it goes on.
    for (Header* b = g.base; b < g.end; b = next_of(b))
        if (b->used && b->epoch == g.epoch) b = release(b);
    for (int i = 0; i < kSlots; ++i) {
        g.slot[i] = nullptr;
        g.slot_bytes[i] = 0;
    }
    g.target = nullptr;
    g.epoch = 0;
    g.depth = 0;
}

std::size_t failed_request() { return g.failed; }

void* call_scratch(int slot, std::size_t bytes) {
    if (bytes > g.slot_bytes[slot]) {
        deallocate(g.slot[slot]);
        g.slot[slot] = nullptr;
        g.slot_bytes[slot] = 0;
        g.slot[slot] = allocate(bytes, false);
        g.slot_bytes[slot] = bytes;
    }
    return g.slot[slot];
}

}  // namespace facetex::core

using namespace facetex::core;

// The global allocation functions of a core build: all of them, so that nothing reaches malloc.
void* operator new(std::size_t n) { return allocate(n, false); }
void* operator new[](std::size_t n) { return allocate(n, false); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocate(n, true); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocate(n, true); }
void* operator new(std::size_t n, std::align_val_t a) { return allocate_aligned(n, std::size_t(a), false); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocate_aligned(n, std::size_t(a), false); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return allocate_aligned(n, std::size_t(a), true);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return allocate_aligned(n, std::size_t(a), true);
}
void operator delete(void* p) noexcept { deallocate(p); }
void operator delete[](void* p) noexcept { deallocate(p); }
void operator delete(void* p, std::size_t) noexcept { deallocate(p); }
void operator delete[](void* p, std::size_t) noexcept { deallocate(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { deallocate(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { deallocate(p); }
void operator delete(void* p, std::align_val_t a) noexcept { deallocate_aligned(p, std::size_t(a)); }
void operator delete[](void* p, std::align_val_t a) noexcept { deallocate_aligned(p, std::size_t(a)); }
void operator delete(void* p, std::size_t, std::align_val_t a) noexcept { deallocate_aligned(p, std::size_t(a)); }
void operator delete[](void* p, std::size_t, std::align_val_t a) noexcept { deallocate_aligned(p, std::size_t(a)); }
void operator delete(void* p, std::align_val_t a, const std::nothrow_t&) noexcept { deallocate_aligned(p, std::size_t(a)); }
void operator delete[](void* p, std::align_val_t a, const std::nothrow_t&) noexcept {
    deallocate_aligned(p, std::size_t(a));
}

extern "C" {

facetex_status facetex_arena_init(void* buffer, size_t size, char* msg, size_t msg_size) {
    auto say = [&](const char* text) {
        if (msg && msg_size > 0) {
            std::size_t n = std::strlen(text);
            if (n >= msg_size) n = msg_size - 1;
            std::memcpy(msg, text, n);
            msg[n] = '\0';
        }
    };
    if (g.depth > 0) {
        say("facetex_arena_init: called inside a C API call");
        return FACETEX_ERR_INVALID_ARGUMENT;
    }
    if (!buffer) {
        say("facetex_arena_init: buffer is NULL");
        return FACETEX_ERR_NULL_ARGUMENT;
    }
    const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(buffer) + kUnit - 1) / kUnit * kUnit;
    const std::uintptr_t hi = reinterpret_cast<std::uintptr_t>(buffer) + size;
    const std::uint64_t units = hi > lo ? (hi - lo) / kUnit : 0;
    if (units < 2 || size < hi - reinterpret_cast<std::uintptr_t>(buffer) || units > 0xFFFFFFFFu) {
        say(units < 2 ? "facetex_arena_init: size is less than 32 bytes after alignment"
                      : "facetex_arena_init: size is over 64 GiB");
        return units < 2 ? FACETEX_ERR_INVALID_ARGUMENT : FACETEX_ERR_LIMIT;
    }
    g = Arena{};
    g.base = reinterpret_cast<Header*>(lo);
    g.end = g.base + units;
    g.hint = g.base;
    g.capacity = std::size_t(units) * kUnit;
    g.blocks = 1;
    g.base->units = static_cast<std::uint32_t>(units);
    g.base->prev_units = 0;
    g.base->epoch = 0;
    g.base->used = 0;
    say("");
    return FACETEX_OK;
}

facetex_status facetex_arena_get_stats(facetex_arena_stats* stats, int reset_peak) {
    if (!stats) return FACETEX_ERR_NULL_ARGUMENT;
    stats->capacity = g.capacity;
    stats->in_use = g.in_use;
    stats->peak = g.peak;
    stats->blocks = g.blocks;
    if (reset_peak) g.peak = g.in_use;
    return FACETEX_OK;
}

}  // extern "C"
