// Progress (facetex/progress.hpp, SPEC.md §6.12): which counts make events, the same for any thread count;
// the JSON line and the terminal line byte for byte.
#include "test_support.hpp"

#include "facetex/json.hpp"
#include "facetex/parallel.hpp"
#include "facetex/progress.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

using namespace facetex;

namespace {

// The (stage, done) of every event.
struct Recorder {
    std::vector<std::pair<std::string, std::int64_t>> events;
    std::vector<ProgressEvent> full;
    ProgressCallback callback() {
        return [this](const ProgressEvent& e) {
            events.emplace_back(e.stage, e.done);
            full.push_back(e);
        };
    }
};

// What a renderer wrote into a temporary file.
std::string rendered(const std::function<void(ProgressRenderer&)>& body, bool terminal, double interval = 0.1) {
    std::FILE* f = std::tmpfile();
    REQUIRE(f);
    {
        if (terminal) {
            ProgressRenderer r = ProgressRenderer::terminal(f, "facetex texture", interval);
            body(r);
        } else {
            ProgressRenderer r(ProgressMode::json, f, "facetex texture", interval);
            body(r);
        }
    }
    std::string s;
    std::rewind(f);
    for (int c; (c = std::fgetc(f)) != EOF;) s.push_back(static_cast<char>(c));
    std::fclose(f);
    return s;
}

ProgressEvent event(const std::string& stage, int index, int stages, std::int64_t done, std::int64_t total,
                    double elapsed) {
    ProgressEvent e;
    e.stage = stage;
    e.stage_index = index;
    e.stages = stages;
    e.done = done;
    e.total = total;
    e.fraction = static_cast<double>(done) / static_cast<double>(total);
    e.overall = (index + e.fraction) / stages;
    e.elapsed_s = elapsed;
    return e;
}

}  // namespace

TEST_CASE("progress: events at begin - at each whole percent crossed - at the end", "[base]") {
    Recorder rec;
    Progress p({"load", "bake", "figures"}, rec.callback());
    p.begin("load", 3);
    p.advance();
    p.advance(2);
    p.begin("bake", 1000);
    for (int i = 0; i < 1000; ++i) p.advance();
    p.begin("figures", 250);
    p.advance(3);    // 1.2%: the step at 3 = ⌈2.5⌉ (1%)
    p.advance(100);  // to 41.2%: every step crossed, up to 103 = ⌈41·2.5⌉, as if counted one by one
    p.end();         // stopped early: jumps to 250
    std::vector<std::pair<std::string, std::int64_t>> want = {{"load", 0}, {"load", 1}, {"load", 2}, {"load", 3}};
    want.emplace_back("bake", 0);
    for (int c = 10; c <= 1000; c += 10) want.emplace_back("bake", c);
    want.emplace_back("figures", 0);
    for (int pct = 1; pct <= 41; ++pct) want.emplace_back("figures", (pct * 250 + 99) / 100);
    want.emplace_back("figures", 250);
    CHECK(rec.events == want);
    // fraction rises to exactly 1 in each stage; overall never falls and ends at 1.
    double last_overall = -1.0;
    for (const ProgressEvent& e : rec.full) {
        CHECK(e.stages == 3);
        CHECK(e.fraction == static_cast<double>(e.done) / static_cast<double>(e.total));
        CHECK(e.overall >= last_overall);
        last_overall = e.overall;
    }
    CHECK(rec.full.back().overall == 1.0);
    CHECK(p.planned("bake"));
    CHECK_FALSE(p.planned("seams"));
}

TEST_CASE("progress: a skipped stage reports nothing - end after a full count adds nothing", "[base]") {
    Recorder rec;
    Progress p({"segment", "align", "bake"}, rec.callback());
    p.begin("segment", 2);
    p.advance(2);
    p.end();
    p.begin("bake", 1);
    p.end();
    const std::vector<std::pair<std::string, std::int64_t>> want = {
        {"segment", 0}, {"segment", 1}, {"segment", 2}, {"bake", 0}, {"bake", 1}};
    CHECK(rec.events == want);
    CHECK(rec.full[3].stage_index == 2);
    CHECK(rec.full[3].overall == 2.0 / 3.0);
}

TEST_CASE("progress: advances from a parallel loop give the events of one thread", "[base]") {
    auto run = [](int threads) {
        Recorder rec;
        Progress p({"bake"}, rec.callback());
        p.begin("bake", 7919);  // a prime: the percent steps fall between items unevenly
        parallel_for(7919, threads, [&](std::int64_t) { p.advance(); });
        p.end();
        return rec.events;
    };
    const auto one = run(1);
    REQUIRE(one.size() == 101);  // 0, each of the 100 percent steps, nothing more at the end
    CHECK(one[1].second == 80);  // ⌈7919/100⌉
    CHECK(one.back().second == 7919);
    for (int threads : {2, 4, 8}) CHECK(run(threads) == one);
}

TEST_CASE("progress: no callback makes no events and costs no lock", "[base]") {
    Progress p({"bake"}, ProgressCallback());
    p.begin("bake", 10);
    p.advance(10);
    p.end();
    progress_advance(nullptr, 5);  // the library's null Progress
    SUCCEED();
}

TEST_CASE("progress: --progress words parse once - other words are refused", "[base]") {
    CHECK(parse_progress_mode("auto") == ProgressMode::automatic);
    CHECK(parse_progress_mode("json") == ProgressMode::json);
    CHECK(parse_progress_mode("none") == ProgressMode::none);
    CHECK_FALSE(parse_progress_mode("tty").has_value());
    CHECK_FALSE(parse_progress_mode("JSON").has_value());
    CHECK_FALSE(parse_progress_mode("").has_value());
    for (ProgressMode m : {ProgressMode::automatic, ProgressMode::json, ProgressMode::none})
        CHECK(parse_progress_mode(to_string(m)) == m);
}

TEST_CASE("progress: the JSON line byte for byte - one object per line", "[base]") {
    const ProgressEvent e = event("seams", 3, 8, 4, 13, 1.23456);
    const std::string line = progress_json_line(e);
    CHECK(line == "{\"stage\":\"seams\",\"stage_index\":3,\"stages\":8,\"done\":4,\"total\":13,"
                  "\"fraction\":0.3076923076923077,\"overall\":0.41346153846153844,\"elapsed_s\":1.235}\n");
    auto doc = parse_json(line);
    REQUIRE(doc.ok());
    CHECK(doc->find("done")->as_number() == 4);
    // The json renderer writes exactly these lines, flushed per event; finish adds nothing.
    const std::string s = rendered(
        [&](ProgressRenderer& r) {
            auto cb = r.callback();
            REQUIRE(cb);
            cb(event("load", 0, 2, 0, 1, 0.0));
            cb(e);
            r.finish(true);
        },
        false);
    CHECK(s == progress_json_line(event("load", 0, 2, 0, 1, 0.0)) + line);
}

TEST_CASE("progress: the terminal line is rewritten in place - throttled - ended or blanked", "[base]") {
    CHECK(progress_terminal_text("facetex texture", event("bake", 2, 6, 672, 672, 0.5)) ==
          "facetex texture: bake 100% [3/6] overall 50%");
    // 199/200 shows 99%, not a rounded 100%.
    CHECK(progress_terminal_text("x", event("bake", 0, 1, 199, 200, 0.5)) == "x: bake 99% [1/1] overall 99%");
    const std::string ok = rendered(
        [](ProgressRenderer& r) {
            auto cb = r.callback();
            cb(event("load", 0, 2, 0, 2, 0.0));     // a stage's begin: shown
            cb(event("load", 0, 2, 1, 2, 0.01));    // within the interval: not shown
            cb(event("load", 0, 2, 2, 2, 0.02));    // a stage's end: shown
            cb(event("bake", 1, 2, 0, 100, 0.03));  // shorter than the line before: padded over it
            cb(event("bake", 1, 2, 50, 100, 0.2));  // the interval passed: shown
            cb(event("bake", 1, 2, 100, 100, 2.26));
            r.finish(true);
            r.finish(true);  // once only
        },
        true);
    const std::string last = "facetex texture: bake 100% [2/2] overall 100%", done = "facetex texture: done in 2.3 s";
    CHECK(ok == "\rfacetex texture: load 0% [1/2] overall 0%"
                "\rfacetex texture: load 100% [1/2] overall 50%"
                "\rfacetex texture: bake 0% [2/2] overall 50%  "
                "\rfacetex texture: bake 50% [2/2] overall 75%"
                "\r" + last + "\r" + done + std::string(last.size() - done.size(), ' ') + "\n");
    const std::string failed = rendered(
        [](ProgressRenderer& r) {
            r.callback()(event("segment", 0, 3, 0, 3, 0.0));
            r.finish(false);
        },
        true);
    const std::string shown = "facetex texture: segment 0% [1/3] overall 0%";
    CHECK(failed == "\r" + shown + "\r" + std::string(shown.size(), ' ') + "\r");
    // No event, nothing written: not even a newline.
    CHECK(rendered([](ProgressRenderer& r) { r.finish(true); }, true).empty());
}

TEST_CASE("progress: auto on a file that is not a terminal renders nothing", "[base]") {
    std::FILE* f = std::tmpfile();
    REQUIRE(f);
    ProgressRenderer r(ProgressMode::automatic, f, "facetex texture");
    CHECK_FALSE(r.active());
    CHECK_FALSE(r.callback());
    r.finish(true);
    CHECK(std::ftell(f) == 0);
    ProgressRenderer none(ProgressMode::none, f, "facetex texture");
    CHECK_FALSE(none.callback());
    std::fclose(f);
}
