// facetex/parallel.hpp for the core without an OS (FACETEX_CORE_ONLY, SPEC.md §8.8): no threads, so every loop
// runs inline in item order on the caller's thread. The same bytes as the thread pool of src/base/parallel.cpp:
// its contract (parallel.hpp) makes every output independent of the thread count, and a count of 1 is what the
// pool itself does for threads <= 1. No exception can pass through (-fno-exceptions).
#include "facetex/parallel.hpp"

namespace facetex {

int hardware_threads() { return 1; }

int default_threads() { return 1; }

// Nothing to set: there is one thread. Returns 0 ("none was set"), as the pool does before any call.
int set_default_threads(int) { return 0; }

void parallel_for(std::int64_t count, int, const std::function<void(std::int64_t)>& fn) {
    for (std::int64_t i = 0; i < count; ++i) fn(i);
}

void parallel_for_blocked(std::int64_t count, int, const std::function<void(std::int64_t)>& fn,
                          const std::vector<std::int64_t>*) {
    for (std::int64_t i = 0; i < count; ++i) fn(i);
}

int parallel_slot() { return 0; }

}  // namespace facetex
