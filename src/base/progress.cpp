// The progress counter of a job (facetex/progress.hpp, SPEC.md §6.12).
//
// Which counts make an event depends only on the total: with T units, the count c is a step when
// ⌊100c/T⌋ > ⌊100(c−1)/T⌋; the first step after a count e is c = ⌈p·T/100⌉ with p = ⌊100e/T⌋ + 1 (the
// smallest c with 100c ≥ pT). Threads add to one atomic counter in any order; the thread whose add crosses
// a step takes the lock and makes every event not made yet up to its own count, so the events are the
// same sequence for any thread count, and a worker never waits except for that lock.
#include "facetex/progress.hpp"

#include <algorithm>
#include <cassert>

namespace facetex {

namespace {

constexpr std::int64_t kMaxTotal = std::int64_t(1) << 48;  // 100·total stays far inside int64

std::int64_t percent_of(std::int64_t done, std::int64_t total) { return (100 * done) / total; }

}  // namespace

Progress::Progress(std::vector<std::string> plan, ProgressCallback callback)
    : plan_(std::move(plan)), callback_(std::move(callback)), start_(std::chrono::steady_clock::now()) {
    for (std::size_t i = 0; i < plan_.size(); ++i) {
        assert(!plan_[i].empty());
        for (std::size_t j = 0; j < i; ++j) assert(plan_[j] != plan_[i]);
    }
}

bool Progress::planned(const std::string& stage) const {
    return std::find(plan_.begin(), plan_.end(), stage) != plan_.end();
}

void Progress::begin(const std::string& stage, std::int64_t total) {
    assert(total >= 1 && total <= kMaxTotal);
    const auto it = std::find(plan_.begin(), plan_.end(), stage);
    assert(it != plan_.end());
    const int index = static_cast<int>(it - plan_.begin());
    end();
    std::lock_guard<std::mutex> lock(mutex_);
    assert(index > index_);
    index_ = index;
    total_ = std::max<std::int64_t>(1, std::min(total, kMaxTotal));
    done_.store(0, std::memory_order_relaxed);
    emitted_ = 0;
    emit_locked(0);
}

void Progress::advance(std::int64_t n) {
    if (n <= 0) return;
    assert(index_ >= 0);
    const std::int64_t before = done_.fetch_add(n, std::memory_order_relaxed);
    const std::int64_t total = total_;  // written by begin() only, before the stage's loops start
    assert(before + n <= total);
    const std::int64_t after = std::min(before + n, total);
    if (before >= total || percent_of(after, total) == percent_of(before, total)) return;
    std::lock_guard<std::mutex> lock(mutex_);
    emit_steps_locked(after);
}

void Progress::end() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (index_ < 0 || emitted_ >= total_) return;
    done_.store(total_, std::memory_order_relaxed);
    emitted_ = total_;
    emit_locked(total_);
}

void Progress::emit_steps_locked(std::int64_t upto) {
    while (emitted_ < total_) {
        const std::int64_t p = percent_of(emitted_, total_) + 1;
        const std::int64_t next = ((p * total_) + 99) / 100;  // ⌈p·T/100⌉
        if (next > upto) return;
        emitted_ = next;
        emit_locked(next);
    }
}

void Progress::emit_locked(std::int64_t done) {
    if (!callback_) return;
    ProgressEvent e;
    e.stage = plan_[static_cast<std::size_t>(index_)];
    e.stage_index = index_;
    e.stages = static_cast<int>(plan_.size());
    e.done = done;
    e.total = total_;
    e.fraction = static_cast<double>(done) / static_cast<double>(total_);
    e.overall = (static_cast<double>(index_) + e.fraction) / static_cast<double>(plan_.size());
    e.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    callback_(e);
}

}  // namespace facetex
