// facetex/prefault.hpp — fresh memory faulted in on several threads.
//
// The first write to a page of a new large allocation makes the kernel zero it, on the thread that writes:
// a std::vector filled on one thread zeroes all its pages on that thread. Measured on the loaded 2-core
// virtual machines of issue 20, this kernel zeroing was the largest single serial cost of `facetex texture`
// on 2 threads (the bake's arrays and images). Faulting the pages in first, in fixed pieces on the pool's
// threads, shares that work. Only the kernel touches the memory: no value changes, any thread count gives
// the same bytes.
#pragma once

#include <cstddef>
#include <vector>

namespace facetex {

// Faults the pages inside [p, p + bytes) in for writing, in pieces of 8 MiB on up to `threads` threads
// (parallel.hpp's pool; 0 = default_threads()). Linux MADV_POPULATE_WRITE; elsewhere, when it fails, or
// below 4 MiB: nothing (the first write faults them as usual). Use on memory reserved but not yet written.
void prefault_for_write(void* p, std::size_t bytes, int threads);

// v = n copies of value, in memory faulted in on up to `threads` threads before the (single-threaded)
// fill writes it. v's old contents are dropped.
template <class T>
void assign_prefaulted(std::vector<T>& v, std::size_t n, const T& value, int threads) {
    std::vector<T> fresh;
    fresh.reserve(n);
    prefault_for_write(fresh.data(), n * sizeof(T), threads);
    fresh.assign(n, value);
    v.swap(fresh);
}

}  // namespace facetex
