// facetex/progress.hpp — progress of a long job (SPEC.md §6.12): named stages in a fixed plan, each
// counting units of work done out of a total known when it begins; events go to one callback, which the CLI
// renders as one terminal line rewritten in place or as JSON lines (`facetex texture --progress`).
//
// Progress never changes an output byte and never changes how work is split: a parallel loop only adds to an
// atomic counter; an event is made (under a lock, one at a time) only when the count crosses a whole percent,
// and which counts are reported depends only on the total, never on threads or timing.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace facetex {

// One report: a stage's units done out of its total.
struct ProgressEvent {
    std::string stage;        // the stage's name (one of the plan's)
    int stage_index = 0;      // its position in the plan, 0-based
    int stages = 1;           // stages in the plan
    std::int64_t done = 0;    // 0..total
    std::int64_t total = 1;   // >= 1
    double fraction = 0.0;    // done / total (binary64)
    double overall = 0.0;     // (stage_index + fraction) / stages
    double elapsed_s = 0.0;   // seconds since the Progress was made (steady clock): the only member that varies
};

using ProgressCallback = std::function<void(const ProgressEvent&)>;

// The stages of one job and the counter of the current one.
//
// Events, in order, for each stage begun: done = 0 (begin), then each count c = 1..total at which
// ⌊100·c/total⌋ first exceeds ⌊100·(c−1)/total⌋ (at most 100), and done = total (by advance or end). So within
// a stage `fraction` rises strictly from 0 to 1 and `overall` never falls across stages. The callback is called
// with a lock held (never two at once), from the thread whose advance crossed the step (any thread).
class Progress {
public:
    // plan: the stage names in the order they begin (unique, non-empty). callback may be empty (no events).
    Progress(std::vector<std::string> plan, ProgressCallback callback);
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Ends the current stage (as end()) and begins `stage` with `total` units (>= 1). Contract: stage is in
    // the plan after the current one (a planned stage may be skipped: it reports nothing).
    void begin(const std::string& stage, std::int64_t total);
    // n >= 0 more units of the current stage done; safe from any thread (an atomic add; the lock only when a
    // percent step is crossed). Contract: a stage has begun and the units of the stage sum to at most total
    // (more is clamped).
    void advance(std::int64_t n = 1);
    // The current stage complete: an event at done = total unless one was made (a loop that stopped early).
    void end();

    bool planned(const std::string& stage) const;  // stage is in the plan
    const std::vector<std::string>& plan() const { return plan_; }

private:
    void emit_locked(std::int64_t done);  // one event at `done`
    void emit_steps_locked(std::int64_t upto);  // events at the percent steps in (emitted_, upto]

    std::vector<std::string> plan_;
    ProgressCallback callback_;
    std::chrono::steady_clock::time_point start_;
    std::mutex mutex_;
    int index_ = -1;                   // current stage's plan index; -1 before the first begin
    std::int64_t total_ = 1;           // current stage's total
    std::atomic<std::int64_t> done_{0};
    std::int64_t emitted_ = 0;         // last count an event was made at (under mutex_)
};

// For library code whose options carry an optional Progress*: nothing when p is null.
inline void progress_advance(Progress* p, std::int64_t n = 1) {
    if (p) p->advance(n);
}

// ---- rendering (src/base/progress_render.cpp) ------------------------------------------------------------

// --progress: how the CLI shows a job's progress on stderr. Parsed once at the edge (the CLI).
enum class ProgressMode {
    automatic,  // "auto": the terminal line when stderr is a terminal (isatty), else nothing (the default)
    json,       // "json": one JSON object per event and line, terminal or not
    none,       // "none": nothing
};
const char* to_string(ProgressMode m);
std::optional<ProgressMode> parse_progress_mode(const std::string& word);  // nullopt for any other word
constexpr const char* kProgressModeWords = "auto, json or none";

// An event as one JSON line (SPEC.md §6.12), members in this order, numbers as Json::dump writes them:
// {"stage":"bake","stage_index":3,"stages":7,"done":12,"total":40,"fraction":0.3,"overall":0.47,"elapsed_s":1.234}
// elapsed_s is rounded to milliseconds. Ends with '\n'.
std::string progress_json_line(const ProgressEvent& e);
// An event as the terminal line shows it: "LABEL: STAGE PCT% [K/N] overall PCT%", the percentages
// ⌊100·fraction⌋ and ⌊100·overall⌋ (so 100% only when complete).
std::string progress_terminal_text(const std::string& label, const ProgressEvent& e);

// Renders a job's events on `out` (stderr in the CLI) as its mode says. Give callback() to the job, then
// call finish() once when it returns.
//  * terminal line: each shown text written as '\r' + text, padded with spaces over a longer previous one;
//    shown at a stage's begin and end and otherwise at most every min_interval_s; finish(true) shows
//    "LABEL: done in S.S s" (the last event's elapsed_s) and ends the line with '\n', finish(false) blanks it and returns to its start (an error message
//    follows on a clean line). Nothing at all when no event came.
//  * json: progress_json_line per event, flushed at once; finish writes nothing.
class ProgressRenderer {
public:
    // automatic becomes the terminal line when isatty(fileno(out)), else nothing.
    ProgressRenderer(ProgressMode mode, std::FILE* out, std::string label, double min_interval_s = 0.1);
    // A terminal line whatever `out` is (what automatic picks on a terminal).
    static ProgressRenderer terminal(std::FILE* out, std::string label, double min_interval_s = 0.1);
    ProgressRenderer(const ProgressRenderer&) = delete;  // callback() holds this object's address
    ProgressRenderer& operator=(const ProgressRenderer&) = delete;

    bool active() const { return kind_ != Kind::none; }
    // The callback for the job: empty when nothing is shown (the job then makes no events at all).
    ProgressCallback callback();
    void finish(bool ok);

private:
    enum class Kind { none, terminal, json };
    ProgressRenderer(Kind kind, std::FILE* out, std::string label, double min_interval_s);
    void on_event(const ProgressEvent& e);
    void show(const std::string& text);

    Kind kind_;
    std::FILE* out_;
    std::string label_;
    double min_interval_s_;
    std::optional<ProgressEvent> last_;  // the latest event (terminal), shown or not
    double shown_at_s_ = -1.0;           // elapsed_s of the last shown line; < 0: none yet
    std::size_t shown_width_ = 0;        // characters of the line now on the terminal
    bool finished_ = false;
};

}  // namespace facetex
