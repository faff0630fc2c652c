// Fresh memory faulted in on several threads (facetex/prefault.hpp, which says why).
#include "facetex/prefault.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#include <sys/mman.h>
#include <unistd.h>
#include <cstdint>

namespace facetex {

void prefault_for_write(void* p, std::size_t bytes, int threads) {
#if defined(__linux__)
    constexpr int kPopulateWrite = 23;                          // MADV_POPULATE_WRITE (Linux 5.14)
    constexpr std::uintptr_t kPiece = std::uintptr_t(8) << 20;  // 8 MiB: four 2 MiB pages
    if (bytes < (std::size_t(4) << 20)) return;                 // small: not worth a loop
    const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
    const std::uintptr_t hi = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
    if (hi <= lo) return;
    const std::int64_t pieces = static_cast<std::int64_t>((hi - lo + kPiece - 1) / kPiece);
    parallel_for(pieces, threads, [&](std::int64_t i) {
        const std::uintptr_t a = lo + static_cast<std::uintptr_t>(i) * kPiece;
        const std::uintptr_t b = std::min(hi, a + kPiece);
        ::madvise(reinterpret_cast<void*>(a), b - a, kPopulateWrite);  // failure: the first write faults instead
    });
#else
    (void)p;
    (void)bytes;
    (void)threads;
#endif
}

}  // namespace facetex
