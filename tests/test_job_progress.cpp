// `facetex texture --progress` (SPEC.md §6.12): JSON lines in pipeline order with fractions rising to 1 and
// the outputs unchanged; nothing unasked on a pipe; the in-place line on a terminal; a bad word refused; the
// silhouette search's units.
#include "test_support.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/progress.hpp"
#include "facetex/shapes.hpp"
#include "facetex/texture.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>
#include <sys/stat.h>

using namespace facetex;
using facetex::test::run_cli;

namespace {

std::vector<std::string> small_job(const std::string& cap, const std::string& out, const std::string& size) {
    return {"texture",       "--mesh",    cap + "/mesh.obj",  "--left",    cap + "/left.png",
            "--front",       cap + "/front.png", "--right", cap + "/right.png", "--cameras",
            cap + "/cameras.json", "--texture-size", size, "--turntable", "1", "--render-size", "64", "-o", out};
}

// The arguments with -o DIR instead.
std::vector<std::string> with_out(std::vector<std::string> args, const std::string& dir) {
    *(std::find(args.begin(), args.end(), "-o") + 1) = dir;
    return args;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// Every file under dir (relative paths, sorted, directories walked).
std::vector<std::string> files_under(const std::string& dir, const std::string& prefix = "") {
    std::vector<std::string> out;
    for (const std::string& n : test::list_dir(dir + "/" + prefix)) {
        const std::string rel = prefix.empty() ? n : prefix + "/" + n;
        struct stat st {};
        REQUIRE(::stat((dir + "/" + rel).c_str(), &st) == 0);
        if (S_ISDIR(st.st_mode)) {
            for (const std::string& f : files_under(dir, rel)) out.push_back(f);
        } else {
            out.push_back(rel);
        }
    }
    return out;
}

// report.json without the members that vary between runs.
std::string stable_report(const std::string& dir) {
    auto j = load_json(dir + "/report.json");
    REQUIRE(j.ok());
    Json out = Json::object();
    for (const auto& [k, v] : j->members())
        if (k != "timings" && k != "peak_rss_bytes") out.set(k, v);
    return out.dump();
}

struct Line {
    std::string stage;
    int stage_index = 0, stages = 0;
    std::int64_t done = 0, total = 0;
    double fraction = 0, overall = 0;
};

// One JSON progress line: exactly the members of SPEC.md §6.12, in order.
Line parse_line(const std::string& text) {
    auto doc = parse_json(text);
    INFO(text);
    REQUIRE(doc.ok());
    REQUIRE(doc->is_object());
    std::vector<std::string> keys;
    for (const auto& m : doc->members()) keys.push_back(m.first);
    REQUIRE(keys == std::vector<std::string>{"stage", "stage_index", "stages", "done", "total", "fraction", "overall",
                                             "elapsed_s"});
    Line l;
    l.stage = doc->find("stage")->as_string();
    l.stage_index = static_cast<int>(doc->find("stage_index")->as_number());
    l.stages = static_cast<int>(doc->find("stages")->as_number());
    l.done = static_cast<std::int64_t>(doc->find("done")->as_number());
    l.total = static_cast<std::int64_t>(doc->find("total")->as_number());
    l.fraction = doc->find("fraction")->as_number();
    l.overall = doc->find("overall")->as_number();
    CHECK(doc->find("elapsed_s")->as_number() >= 0.0);
    return l;
}

}  // namespace

TEST_CASE("texture --progress json: stages in order - fractions rise to 1 - outputs as without it", "[job]") {
    const std::string cap = test::procedural_capture(128);
    test::TempDir out;
    auto job = small_job(cap, out.file("plain"), "128");
    job.insert(job.end(), {"--assign", "best-view", "--truth", cap + "/truth", "--truth-texture", cap + "/texture.png"});
    // Without the flag, stderr a pipe: the closing messages only, no progress at all.
    std::vector<std::string> plain = job;
    plain.insert(plain.begin(), {"--threads", "2"});
    auto p = run_cli(plain);
    INFO(p.err);
    REQUIRE(p.exit_code == 0);
    CHECK(p.err.find('\r') == std::string::npos);
    CHECK(p.err.find('{') == std::string::npos);
    CHECK(p.err.rfind("wrote " + out.file("plain") + "/model.obj", 0) == 0);

    std::vector<std::string> json = with_out(job, out.file("json"));
    json.insert(json.begin(), {"--quiet", "--threads", "1"});
    json.insert(json.end(), {"--progress", "json"});
    auto r = run_cli(json);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.empty());

    // Every stderr line is one progress object (--quiet leaves no other line); stages in pipeline order.
    const std::vector<std::string> want = {"load", "segment", "bake", "seams", "blend", "renders", "truth", "figures"};
    std::vector<Line> ls;
    for (const std::string& t : lines_of(r.err)) ls.push_back(parse_line(t));
    REQUIRE(!ls.empty());
    std::vector<std::string> order;
    double overall = 0.0;
    for (std::size_t i = 0; i < ls.size(); ++i) {
        const Line& l = ls[i];
        if (order.empty() || order.back() != l.stage) {
            order.push_back(l.stage);
            CHECK(l.done == 0);  // each stage opens at 0
        } else {
            CHECK(l.done > ls[i - 1].done);  // and rises strictly
            CHECK(l.total == ls[i - 1].total);
        }
        CHECK(l.stages == static_cast<int>(want.size()));
        REQUIRE(order.size() <= want.size());
        CHECK(l.stage_index == static_cast<int>(order.size()) - 1);
        CHECK(l.fraction == static_cast<double>(l.done) / static_cast<double>(l.total));
        CHECK(l.overall >= overall);
        overall = l.overall;
        if (i + 1 == ls.size() || ls[i + 1].stage != l.stage) CHECK(l.fraction == 1.0);  // each ends at 1
    }
    CHECK(order == want);
    CHECK(overall == 1.0);
    // Stages whose units are all counted (no loop stops early) reach their total by counting: every count of
    // a total <= 100 is a percent step, so they report 0, 1, ..., total.
    for (const char* s : {"load", "segment", "blend", "renders", "truth", "figures"}) {
        std::vector<std::int64_t> dones, counted;
        for (const Line& l : ls)
            if (l.stage == s) dones.push_back(l.done);
        REQUIRE(!dones.empty());
        for (std::int64_t c = 0; c <= dones.back(); ++c) counted.push_back(c);
        INFO(s);
        CHECK(dones == counted);
    }
    // The bake's rows, views, atlas and gains: every percent step, the last one at the total.
    std::vector<std::int64_t> bake, steps = {0};
    std::int64_t bake_total = 0;
    for (const Line& l : ls)
        if (l.stage == "bake") {
            bake.push_back(l.done);
            bake_total = l.total;
        }
    CHECK(bake_total == 3 * 8 + 2 * 8 + 128);  // T/16 for the atlas, each view and the gains; T rows
    for (std::int64_t pct = 1; pct <= 100; ++pct) {
        const std::int64_t c = (pct * bake_total + 99) / 100;
        if (c != steps.back()) steps.push_back(c);
    }
    CHECK(bake == steps);

    // The outputs, byte for byte (report.json but its timings and peak RSS).
    const std::vector<std::string> files = files_under(out.file("plain"));
    CHECK(files == files_under(out.file("json")));
    CHECK(files.size() > 25);
    for (const std::string& f : files) {
        INFO(f);
        if (f == "report.json") CHECK(stable_report(out.file("plain")) == stable_report(out.file("json")));
        else CHECK(test::read_text(out.file("plain") + "/" + f) == test::read_text(out.file("json") + "/" + f));
    }
}

TEST_CASE("texture on a terminal: one line rewritten with CR - quiet or none show nothing", "[job]") {
    const std::string cap = test::procedural_capture(96);
    test::TempDir out;
    auto job = small_job(cap, out.file("tty"), "128");
    job.push_back("--no-figures");
    auto r = test::run_cli_on_terminal(job);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // The default assign (weighted), no truth, no figures: five stages, each shown at least at 0 and 100%.
    for (const char* s : {"load", "segment", "bake", "blend", "renders"}) {
        CHECK(r.err.find(std::string("\rfacetex texture: ") + s + " 0% [") != std::string::npos);
        CHECK(r.err.find(std::string("\rfacetex texture: ") + s + " 100% [") != std::string::npos);
    }
    CHECK(r.err.rfind("\rfacetex texture: load 0% [1/5] overall 0%", 0) == 0);
    CHECK(r.err.find("\rfacetex texture: renders 100% [5/5] overall 100%") != std::string::npos);
    // The line is ended once, after "done in S s" (the terminal turns '\n' into "\r\n"), before the messages.
    const std::size_t done = r.err.find("\rfacetex texture: done in ");
    REQUIRE(done != std::string::npos);
    const std::size_t end = r.err.find("\r\n", done);
    REQUIRE(end != std::string::npos);
    CHECK(r.err.find('\n') == end + 1);
    CHECK(r.err.compare(end + 2, 6, "wrote ") == 0);
    std::size_t rewrites = 0;
    for (std::size_t i = 0; i < end; ++i) rewrites += r.err[i] == '\r' ? 1 : 0;
    CHECK(rewrites >= 11);
    CHECK(r.err.find('{') == std::string::npos);

    // --quiet and --progress none: nothing on the terminal (--quiet: nothing at all); json: JSON lines.
    auto none = with_out(job, out.file("none"));
    none.insert(none.end(), {"--progress", "none"});
    auto n = test::run_cli_on_terminal(none);
    REQUIRE(n.exit_code == 0);
    CHECK(n.err.find("facetex texture:") == std::string::npos);
    CHECK(n.err.rfind("wrote ", 0) == 0);
    auto quiet = with_out(job, out.file("quiet"));
    quiet.insert(quiet.begin(), "--quiet");
    auto q = test::run_cli_on_terminal(quiet);
    REQUIRE(q.exit_code == 0);
    CHECK(q.err.empty());
    auto json = with_out(quiet, out.file("json"));
    json.insert(json.end(), {"--progress", "json"});
    auto j = test::run_cli_on_terminal(json);
    REQUIRE(j.exit_code == 0);
    CHECK(j.err.rfind("{\"stage\":\"load\",\"stage_index\":0,\"stages\":5,\"done\":0,\"total\":3,", 0) == 0);
    CHECK(j.err.find("facetex texture:") == std::string::npos);

    // A job that fails mid-stage: the line is blanked and the error starts at its beginning.
    auto broken = with_out(job, out.file("broken"));
    *(std::find(broken.begin(), broken.end(), "--front") + 1) = cap + "/absent.png";
    auto b = test::run_cli_on_terminal(broken);
    INFO(b.err);
    CHECK(b.exit_code == 1);
    CHECK(b.err.rfind("\rfacetex texture: load 0% [1/5] overall 0%", 0) == 0);
    const std::size_t msg = b.err.find("\rfacetex: " + cap + "/absent.png: error: ");
    REQUIRE(msg != std::string::npos);
    // Before it: the last text shown overwritten by spaces, after a '\r', on the one line.
    const std::size_t blank = b.err.find_last_not_of(' ', msg - 1);
    REQUIRE(blank != std::string::npos);
    CHECK(b.err[blank] == '\r');
    CHECK(msg - blank - 1 >= std::string("facetex texture: load 0% [1/5] overall 0%").size());
    CHECK(b.err.find('\n') > msg);
    CHECK(b.err.find("done in") == std::string::npos);
}

TEST_CASE("texture --progress with an unknown word: usage error naming it and the choices", "[job]") {
    for (const char* w : {"fast", "JSON", ""}) {
        auto r = run_cli({"texture", "--progress", w, "--mesh", "m.obj", "--front", "f.png", "-o", "out"});
        INFO(r.err);
        CHECK(r.exit_code == 2);
        CHECK(r.err.find(std::string("--progress: expected auto, json or none, got '") + w + "'") != std::string::npos);
    }
    auto r = run_cli({"texture", "--progress"});
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("option --progress needs a value") != std::string::npos);
}

TEST_CASE("align_silhouette advances its progress by exactly silhouette_progress_units", "[job]") {
    // A small sphere and a disc matte: the search's units do not depend on what it fits.
    const Mesh mesh = make_uv_sphere(16, 8, 1.0f);
    Image matte(64, 64, 1);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) matte.pixel(x, y)[0] = (x - 32) * (x - 32) + (y - 32) * (y - 32) < 400 ? 255 : 0;
    std::vector<std::int64_t> dones;
    Progress p({"align"}, [&](const ProgressEvent& e) { dones.push_back(e.done); });
    SilhouetteOptions so;
    so.progress = &p;
    const std::int64_t total = silhouette_progress_units(so);
    CHECK(total == 85 * 4);
    p.begin("align", total);
    auto fit = align_silhouette(mesh, matte, so);
    REQUIRE(fit.ok());
    const std::size_t counted = dones.size();
    p.end();
    CHECK(dones.size() == counted);  // the search itself reached the total: end() had nothing to add
    REQUIRE(dones.size() >= 3);
    CHECK(dones[0] == 0);
    // The coarsest level (64 / 8 < 16 pixels) is skipped: its 4 halvings at once; steps at ⌈p·3.4⌉.
    CHECK(dones[1] == 4);
    CHECK(dones.back() == total);
}

TEST_CASE("texture --deform warp --progress json: a warp stage after segment - one unit per view - same outputs", "[job][fit]") {
    test::TempDir dir;
    const std::string cap = dir.file("cap");
    auto s = run_cli({"--quiet", "synth", "--procedural", "--size", "128", "--supersample", "1", "--template-deform",
                      "1", "-o", cap});
    INFO(s.err);
    REQUIRE(s.exit_code == 0);
    auto job = [&](const std::string& out) {
        return std::vector<std::string>{"texture", "--mesh", cap + "/template.obj", "--left", cap + "/left.png",
                                        "--front", cap + "/front.png", "--right", cap + "/right.png", "--align",
                                        "landmarks", "--landmarks", cap + "/template_pins.json", "--texture-size",
                                        "128", "--figures", "none", "--turntable", "0", "--render-size", "64",
                                        "--deform", "warp", "-o", out};
    };
    std::vector<std::string> plain = job(dir.file("plain"));
    plain.insert(plain.begin(), {"--quiet", "--threads", "1"});
    auto p = run_cli(plain, 600);
    INFO(p.err);
    REQUIRE(p.exit_code == 0);
    CHECK(p.err.find('{') == std::string::npos);  // no progress unasked

    std::vector<std::string> json = job(dir.file("json"));
    json.insert(json.begin(), {"--quiet", "--threads", "2"});
    json.insert(json.end(), {"--progress", "json"});
    auto r = run_cli(json, 600);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    std::vector<std::string> order;
    std::vector<std::int64_t> warp_dones;
    for (const std::string& t : lines_of(r.err)) {
        const Line l = parse_line(t);
        if (order.empty() || order.back() != l.stage) order.push_back(l.stage);
        if (l.stage == "warp") {
            CHECK(l.total == 3);
            warp_dones.push_back(l.done);
        }
    }
    CHECK(order == std::vector<std::string>{"load", "segment", "warp", "bake", "blend", "renders"});
    CHECK(warp_dones == std::vector<std::int64_t>{0, 1, 2, 3});
    // Progress and the thread count change no output byte.
    const std::vector<std::string> files = files_under(dir.file("plain"));
    CHECK(files == files_under(dir.file("json")));
    for (const std::string& f : files) {
        INFO(f);
        if (f == "report.json") CHECK(stable_report(dir.file("plain")) == stable_report(dir.file("json")));
        else CHECK(test::read_text(dir.file("plain") + "/" + f) == test::read_text(dir.file("json") + "/" + f));
    }
}
