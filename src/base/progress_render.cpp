// Rendering a job's progress on stderr (facetex/progress.hpp, SPEC.md §6.12): one terminal line rewritten
// in place, or JSON lines for scripts.
#include "facetex/progress.hpp"

#include "facetex/json.hpp"

#include <cmath>
#include <unistd.h>

namespace facetex {

const char* to_string(ProgressMode m) {
    switch (m) {
        case ProgressMode::automatic: return "auto";
        case ProgressMode::json: return "json";
        case ProgressMode::none: return "none";
    }
    return "auto";
}

std::optional<ProgressMode> parse_progress_mode(const std::string& word) {
    for (ProgressMode m : {ProgressMode::automatic, ProgressMode::json, ProgressMode::none})
        if (word == to_string(m)) return m;
    return std::nullopt;
}

std::string progress_json_line(const ProgressEvent& e) {
    // Milliseconds: finer is noise, and a short number keeps the lines short.
    const double elapsed = std::floor((e.elapsed_s * 1000.0) + 0.5) / 1000.0;
    std::string s = "{\"stage\":" + json_quote(e.stage);
    s += ",\"stage_index\":" + std::to_string(e.stage_index);
    s += ",\"stages\":" + std::to_string(e.stages);
    s += ",\"done\":" + std::to_string(e.done);
    s += ",\"total\":" + std::to_string(e.total);
    s += ",\"fraction\":" + json_number(e.fraction);
    s += ",\"overall\":" + json_number(e.overall);
    s += ",\"elapsed_s\":" + json_number(elapsed) + "}\n";
    return s;
}

std::string progress_terminal_text(const std::string& label, const ProgressEvent& e) {
    const int pct = static_cast<int>(std::floor(e.fraction * 100.0));
    const int all = static_cast<int>(std::floor(e.overall * 100.0));
    return label + ": " + e.stage + " " + std::to_string(pct) + "% [" + std::to_string(e.stage_index + 1) + "/" +
           std::to_string(e.stages) + "] overall " + std::to_string(all) + "%";
}

ProgressRenderer::ProgressRenderer(Kind kind, std::FILE* out, std::string label, double min_interval_s)
    : kind_(kind), out_(out), label_(std::move(label)), min_interval_s_(min_interval_s) {}

ProgressRenderer::ProgressRenderer(ProgressMode mode, std::FILE* out, std::string label, double min_interval_s)
    : ProgressRenderer(mode == ProgressMode::json ? Kind::json
                       : mode == ProgressMode::automatic && ::isatty(::fileno(out)) ? Kind::terminal
                                                                                    : Kind::none,
                       out, std::move(label), min_interval_s) {}

ProgressRenderer ProgressRenderer::terminal(std::FILE* out, std::string label, double min_interval_s) {
    return ProgressRenderer(Kind::terminal, out, std::move(label), min_interval_s);
}

ProgressCallback ProgressRenderer::callback() {
    if (kind_ == Kind::none) return {};
    return [this](const ProgressEvent& e) { on_event(e); };
}

void ProgressRenderer::on_event(const ProgressEvent& e) {
    if (kind_ == Kind::json) {
        const std::string line = progress_json_line(e);
        std::fwrite(line.data(), 1, line.size(), out_);
        std::fflush(out_);
        return;
    }
    // A stage's first and last events are always shown, so every stage appears however fast it is.
    const bool edge = e.done == 0 || e.done == e.total;
    last_ = e;
    if (edge || shown_at_s_ < 0.0 || e.elapsed_s - shown_at_s_ >= min_interval_s_) {
        show(progress_terminal_text(label_, e));
        shown_at_s_ = e.elapsed_s;
    }
}

void ProgressRenderer::show(const std::string& text) {
    std::string line = "\r" + text;
    if (text.size() < shown_width_) line.append(shown_width_ - text.size(), ' ');
    shown_width_ = text.size();
    std::fwrite(line.data(), 1, line.size(), out_);
    std::fflush(out_);
}

void ProgressRenderer::finish(bool ok) {
    if (finished_ || kind_ != Kind::terminal || !last_) return;
    finished_ = true;
    if (ok) {
        char secs[32];
        std::snprintf(secs, sizeof secs, "%.1f", last_->elapsed_s);
        show(label_ + ": done in " + secs + " s");
        std::fputc('\n', out_);
    } else {
        const std::size_t w = shown_width_;
        show("");
        if (w) std::fputc('\r', out_);
    }
    std::fflush(out_);
}

}  // namespace facetex
