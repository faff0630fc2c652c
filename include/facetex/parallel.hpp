// facetex/parallel.hpp — deterministic parallel loops.
//
// Determinism rule: work is split into a fixed set of items (rows, tiles, chunks) decided by the problem,
// never by the thread count, and every item writes only its own output. Threads only decide who computes an
// item, not what it computes, so outputs are byte-identical for any thread count. Reductions that must be
// combined are stored per item and combined afterwards in item order by the caller.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace facetex {

// Hardware threads (>= 1).
int hardware_threads();

// Process-wide default thread count used when a function is given threads = 0: the value given to
// set_default_threads (the CLI's --threads), else $FACETEX_THREADS (1..1024), else hardware_threads().
int default_threads();
// Sets that value (n <= 0: none, back to $FACETEX_THREADS or the hardware) and returns the previous one (0 when
// none was set), so a caller can put it back (the CLI's run_main does after --threads: src/cli/cli.hpp).
int set_default_threads(int n);

// Calls fn(i) for every i in [0, count) using up to `threads` threads (0 = default_threads()). Items are
// handed out dynamically (an atomic counter) — fine because items are independent. Returns after all are
// done. If fn throws, the first exception is rethrown after all threads stop. The threads come from a
// persistent process-wide pool (created on first use, spinning briefly after each loop before sleeping);
// a call made while the pool is busy (nested, or from another thread) uses threads of its own. Where a
// thread cannot be created (a wasm build without pthreads, a process at its thread limit) the loop runs on
// the threads it has, down to the caller alone: the same items, so the same bytes.
void parallel_for(std::int64_t count, int threads, const std::function<void(std::int64_t)>& fn);

// As parallel_for, but the items are split into one contiguous block per thread taking part, of about equal
// total cost (cost[i] ≥ 0 per item; null: equal items), and block k is started by the thread in slot k
// (parallel_slot: the caller is 0, the pool's k-th worker k). A thread that finishes its block takes the
// others' remaining items from their ends. Why: the same pool thread gets the same block in every call, so
// data that a loop's item writes and the next loop (or the next frame's) reads again stays in that thread's
// caches; on machines where a cache line moving between cores is expensive (the rasterizer's stages,
// src/raster/raster_tile.cpp) that is most of what two threads gain. Only who computes an item changes, never
// what: the same bytes as parallel_for.
void parallel_for_blocked(std::int64_t count, int threads, const std::function<void(std::int64_t)>& fn,
                          const std::vector<std::int64_t>* cost = nullptr);

// The slot of the calling thread in the innermost parallel loop running it: 0 for the caller (and outside
// any loop), 1 + k for the pool's k-th worker (or the k-th thread a nested loop makes). Scheduling
// information only: no output may depend on it.
int parallel_slot();

}  // namespace facetex
