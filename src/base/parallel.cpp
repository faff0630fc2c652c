// Deterministic parallel loops (facetex/parallel.hpp), on a persistent pool of worker threads.
//
// Why a pool: creating and joining threads for every loop costs tens of microseconds here, and a freshly
// created thread may start much later than its creator (a sleeping virtual CPU has to be woken), so a
// short loop such as one rasterizer stage ran on one thread while the other arrived after the work was
// gone. Pool workers spin for a short while after each loop (kSpinNs) before sleeping, so the stages of a
// frame and consecutive frames find them awake.
//
// Only who computes an item depends on this file; what an item computes never does (the determinism rule
// of parallel.hpp), so the pool changes no output byte.
#include "facetex/parallel.hpp"

#include <atomic>
#include <cassert>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <algorithm>
#include <exception>
#include <memory>
#include <mutex>
#include <system_error>
#include <pthread.h>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FACETEX_PAUSE() _mm_pause()
#elif defined(__aarch64__)
#define FACETEX_PAUSE() __asm__ __volatile__("yield")
#else
#define FACETEX_PAUSE() ((void)0)
#endif

namespace facetex {

namespace {
std::atomic<int> g_default_threads{0};
// Set once a thread could not be created (wasm32 without pthreads fails every time, and each try costs an
// exception): from then on every loop runs on the pool's existing workers or, nested, on the caller alone.
std::atomic<bool> g_no_threads{false};

constexpr std::int64_t kSpinNs = 300000;  // a worker spins this long after its last item before sleeping

// The slot of the calling thread in the innermost loop running on it (parallel_slot).
thread_local int t_slot = 0;

// One loop in flight: the items, how they are handed out, and the first exception.
// Dynamic loops (parallel_for): one counter, each thread takes the next item.
// Blocked loops (parallel_for_blocked): blocks[k] packs block k's remaining items [front, back) as
// front | back << 32; the thread in slot k takes from the front of block k, and when it is empty takes
// from the back of the other blocks, one at a time (compare-and-swap), so every item runs exactly once.
struct Job {
    const std::function<void(std::int64_t)>* fn = nullptr;
    std::int64_t count = 0;
    std::atomic<std::int64_t> next{0};
    const std::vector<std::int64_t>* cost = nullptr;  // blocked loops: per-item cost, or null for equal items
    bool blocked = false;
    int nblocks = 0;
    std::unique_ptr<std::atomic<std::uint64_t>[]> blocks;
    std::atomic<bool> stop{false};
    std::mutex error_mutex;
    std::exception_ptr first_error;

    // Blocked loops: n contiguous blocks of (about) equal cost, before any thread runs.
    void split(int n) {
        if (!blocked) return;
        nblocks = n;
        blocks.reset(new std::atomic<std::uint64_t>[std::size_t(n)]);
        std::int64_t total = 0;
        if (cost)
            for (std::int64_t c : *cost) total += c;
        std::int64_t b = 0, acc = 0;
        for (int k = 0; k < n; ++k) {
            std::int64_t e = b;
            if (k + 1 == n) e = count;
            else if (!cost) e = count * (k + 1) / n;
            else
                while (e < count && acc * n < total * (k + 1)) acc += (*cost)[std::size_t(e++)];
            blocks[std::size_t(k)].store(std::uint64_t(b) | (std::uint64_t(e) << 32), std::memory_order_relaxed);
            b = e;
        }
    }

    // The next item for the thread in `slot`, or −1 when none is left.
    std::int64_t take(int slot) {
        if (!blocked) {
            const std::int64_t i = next.fetch_add(1, std::memory_order_relaxed);
            return i < count ? i : -1;
        }
        for (int j = 0; j < nblocks; ++j) {
            const int k = (slot + j) % nblocks;
            std::atomic<std::uint64_t>& r = blocks[std::size_t(k)];
            std::uint64_t v = r.load(std::memory_order_relaxed);
            for (;;) {
                const std::uint64_t front = v & 0xffffffffu, back = v >> 32;
                if (front >= back) break;
                const bool own = j == 0;
                const std::uint64_t nv = own ? v + 1 : (front | ((back - 1) << 32));
                if (r.compare_exchange_weak(v, nv, std::memory_order_relaxed)) return std::int64_t(own ? front : back - 1);
            }
        }
        return -1;
    }

    void run(int slot) {
        const int outer = t_slot;
        t_slot = slot;
        for (;;) {
            if (stop.load(std::memory_order_relaxed)) break;
            const std::int64_t i = take(slot);
            if (i < 0) break;
            try {
                (*fn)(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (!first_error) first_error = std::current_exception();
                stop.store(true);
                break;
            }
        }
        t_slot = outer;
    }
};

// Worker w runs the job whenever its ticket changes: the caller publishes the job, then bumps the tickets
// of exactly the workers it wants, so a worker that is not asked never touches the job, and the
// job is not reused before `pending` (workers still inside it) is back to zero (acquire). The ticket bump
// and a sleeping worker's sleepers_ count are both seq_cst, so either the caller sees the sleeper and
// notifies, or the sleeper sees the new ticket before it waits.
class Pool {
public:
    // Runs job on the caller plus `helpers` workers (fewer when no more threads can be created). The caller
    // holds busy_.
    void run(Job& job, int helpers) {
        helpers = grow(helpers);
        job.split(helpers + 1);
        spin_ns_.store(helpers + 1 <= hardware_threads() ? kSpinNs : 0, std::memory_order_relaxed);
        job_ = &job;
        pending_.store(helpers, std::memory_order_relaxed);
        for (int w = 0; w < helpers; ++w) workers_[std::size_t(w)]->ticket.fetch_add(1, std::memory_order_seq_cst);
        if (sleepers_.load(std::memory_order_seq_cst) > 0) {
            std::lock_guard<std::mutex> lock(sleep_mutex_);
            sleep_cv_.notify_all();
        }
        job.run(0);
        for (unsigned spins = 0; pending_.load(std::memory_order_acquire) != 0; ++spins) {
            if (spins < 4096) FACETEX_PAUSE();
            else std::this_thread::yield();
        }
        job_ = nullptr;
    }

    std::mutex busy_;

private:
    struct Worker {
        std::atomic<std::uint64_t> ticket{0};
        int slot = 0;  // 1 + its index: the caller is slot 0
        std::thread thread;
    };

    // At least n workers when the system lets us create them; returns min(n, workers). After one failure
    // it stops asking (g_no_threads).
    int grow(int n) {
        while (int(workers_.size()) < n && !g_no_threads.load(std::memory_order_relaxed)) {
            auto w = std::make_unique<Worker>();
            Worker* wp = w.get();
            wp->slot = int(workers_.size()) + 1;
            try {
                w->thread = std::thread([this, wp] { loop(*wp); });
            } catch (const std::system_error&) {
                g_no_threads.store(true);  // no more threads: the loop runs on those there are
                break;
            }
            workers_.push_back(std::move(w));
        }
        return std::min(n, int(workers_.size()));
    }

    void loop(Worker& w) {
        std::uint64_t seen = 0;
        for (;;) {
            // Spin (the next loop usually follows within microseconds), then sleep until the ticket moves.
            auto t0 = std::chrono::steady_clock::now();
            for (unsigned spins = 0; w.ticket.load(std::memory_order_acquire) == seen; ++spins) {
                FACETEX_PAUSE();
                if ((spins & 1023u) != 1023u) continue;
                // Give the core to any runnable thread now and then; and with more threads than cores,
                // spinning only steals time from the threads that work, so sleep at once.
                std::this_thread::yield();
                if (std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count() <
                    spin_ns_.load(std::memory_order_relaxed))
                    continue;
                std::unique_lock<std::mutex> lock(sleep_mutex_);
                sleepers_.fetch_add(1, std::memory_order_seq_cst);
                sleep_cv_.wait(lock, [&] { return w.ticket.load(std::memory_order_seq_cst) != seen; });
                sleepers_.fetch_sub(1, std::memory_order_seq_cst);
                t0 = std::chrono::steady_clock::now();
            }
            seen = w.ticket.load(std::memory_order_acquire);
            job_->run(w.slot);
            pending_.fetch_sub(1, std::memory_order_release);
        }
    }

    std::vector<std::unique_ptr<Worker>> workers_;
    Job* job_ = nullptr;
    std::atomic<int> pending_{0};
    std::atomic<int> sleepers_{0};
    std::atomic<std::int64_t> spin_ns_{kSpinNs};
    std::mutex sleep_mutex_;
    std::condition_variable sleep_cv_;
};

// The pool is created on first use and never destroyed: its workers sleep (or spin briefly) until the
// process ends, so exit never waits on them. A child made by fork() has none of the parent's threads, so
// the child forgets the parent's pool (leaked, never touched again) and makes its own when it needs one.
std::mutex g_pool_mutex;
Pool* g_pool = nullptr;

void atfork_prepare() { g_pool_mutex.lock(); }
void atfork_parent() { g_pool_mutex.unlock(); }
void atfork_child() {
    g_pool = nullptr;
    g_pool_mutex.unlock();
}

Pool& pool() {
    std::lock_guard<std::mutex> lock(g_pool_mutex);
    if (!g_pool) {
        static const bool registered = (pthread_atfork(atfork_prepare, atfork_parent, atfork_child), true);
        (void)registered;
        g_pool = new Pool;
    }
    return *g_pool;
}

// Threads of their own for a loop started while the pool is busy (a parallel_for inside another one, or
// two caller threads at once): the behaviour before the pool, correct for any nesting.
void run_spawned(Job& job, int threads) {
    std::vector<std::thread> extra;
    extra.reserve(std::size_t(threads - 1));
    job.split(threads);  // before any thread starts; a block whose thread is never made is taken by the others
    try {
        for (int t = 1; t < threads && !g_no_threads.load(std::memory_order_relaxed); ++t)
            extra.emplace_back([&job, t] { job.run(t); });
    } catch (const std::system_error&) {
        g_no_threads.store(true);  // fewer threads than asked: the caller and those there are share the items
    }
    job.run(0);
    for (auto& t : extra) t.join();
}
}  // namespace

int hardware_threads() {
    // Asked once: glibc answers by reading /sys, and every parallel loop asks.
    static const int n = [] {
        const unsigned c = std::thread::hardware_concurrency();
        return c == 0 ? 1 : static_cast<int>(c);
    }();
    return n;
}

int default_threads() {
    int n = g_default_threads.load();
    if (n > 0) return n;
    // FACETEX_THREADS lets the determinism matrix run whole test suites at a given thread count.
    if (const char* env = std::getenv("FACETEX_THREADS")) {
        int v = std::atoi(env);
        if (v > 0 && v <= 1024) return v;
    }
    return hardware_threads();
}

int set_default_threads(int n) { return g_default_threads.exchange(n > 0 ? n : 0); }

namespace {
void run_loop(std::int64_t count, int threads, const std::function<void(std::int64_t)>& fn, bool blocked,
              const std::vector<std::int64_t>* cost) {
    if (count <= 0) return;
    if (threads <= 0) threads = default_threads();
    if (threads > count) threads = static_cast<int>(count);
    if (threads <= 1) {
        for (std::int64_t i = 0; i < count; ++i) fn(i);
        return;
    }
    Job job;
    job.fn = &fn;
    job.count = count;
    job.blocked = blocked && count < (std::int64_t(1) << 32);  // the packed ranges hold 32-bit indices
    job.cost = cost;
    Pool& p = pool();
    std::unique_lock<std::mutex> busy(p.busy_, std::try_to_lock);
    if (busy.owns_lock()) p.run(job, threads - 1);
    else run_spawned(job, threads);
    if (job.first_error) std::rethrow_exception(job.first_error);
}
}  // namespace

void parallel_for(std::int64_t count, int threads, const std::function<void(std::int64_t)>& fn) {
    run_loop(count, threads, fn, false, nullptr);
}

void parallel_for_blocked(std::int64_t count, int threads, const std::function<void(std::int64_t)>& fn,
                          const std::vector<std::int64_t>* cost) {
    assert(!cost || std::int64_t(cost->size()) == count);
    run_loop(count, threads, fn, true, cost);
}

int parallel_slot() { return t_slot; }

}  // namespace facetex
