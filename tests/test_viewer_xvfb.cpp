// The real window under a virtual X server: Xvfb (Debian xvfb), keys sent with xdotool, the window read
// back with xwd (x11-apps). When those tools or the facetex-viewer binary are missing or the server cannot
// start it warns SKIP and returns, except in CI (CI=true), where that is a failure (test::skip_unless_ci).
// Built only with FACETEX_BUILD_TOOLS (tests/CMakeLists.txt), which builds facetex-viewer where GLUT is found.
#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/pin_editor.hpp"
#include "facetex/project.hpp"
#include "facetex/viewer.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <sys/types.h>
#include <thread>
#include <unistd.h>

using namespace facetex;
using facetex::test::read_text;
using facetex::test::run_cli;
using facetex::test::TempDir;

namespace {

bool have_tool(const std::string& name) { return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0; }

std::string sh_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
}

// Waits up to `seconds` for pred().
template <class F>
bool wait_for(double seconds, F pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return pred();
}

// Kills (by the pid it recorded) a process this test started.
struct Killer {
    pid_t pid = 0;
    ~Killer() {
        if (pid > 0) ::kill(pid, SIGTERM);
    }
};

// XWD (X Window Dump, version 7) ZPixmap of a TrueColor window → RGB rows. Header: 25 big-endian uint32
// (header_size, version, format, depth, width, height, xoffset, byte_order, bitmap_unit, bit_order,
// bitmap_pad, bits_per_pixel, bytes_per_line, visual_class, red/green/blue masks, bits_per_rgb,
// colormap_entries, ncolors, ...), the window name up to header_size, ncolors × 12-byte colour entries,
// then the pixels.
bool decode_xwd(const std::vector<std::uint8_t>& d, Image& out) {
    if (d.size() < 100) return false;
    auto u32 = [&](std::size_t i) {
        return (std::uint32_t(d[i * 4]) << 24) | (std::uint32_t(d[i * 4 + 1]) << 16) | (std::uint32_t(d[i * 4 + 2]) << 8) | d[i * 4 + 3];
    };
    const std::uint32_t header = u32(0), version = u32(1), format = u32(2), w = u32(4), h = u32(5);
    const std::uint32_t byte_order = u32(7), bpp = u32(11), bpl = u32(12), rmask = u32(14), gmask = u32(15),
                        bmask = u32(16), ncolors = u32(19);
    if (version != 7 || format != 2 || (bpp != 24 && bpp != 32) || w == 0 || h == 0 || w > 16384 || h > 16384) return false;
    const std::size_t off = header + std::size_t(ncolors) * 12, step = bpp / 8;
    if (d.size() < off + std::size_t(bpl) * h) return false;
    auto shift_of = [](std::uint32_t m) {
        int s = 0;
        while (m && !(m & 1u)) {
            m >>= 1;
            ++s;
        }
        return s;
    };
    out = Image(static_cast<int>(w), static_cast<int>(h), 3);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            const std::uint8_t* p = &d[off + std::size_t(y) * bpl + std::size_t(x) * step];
            std::uint32_t v = 0;
            for (std::size_t k = 0; k < step; ++k)
                v |= std::uint32_t(p[byte_order == 0 ? k : step - 1 - k]) << (8 * k);
            std::uint8_t* o = out.pixel(static_cast<int>(x), static_cast<int>(y));
            o[0] = static_cast<std::uint8_t>((v & rmask) >> shift_of(rmask));
            o[1] = static_cast<std::uint8_t>((v & gmask) >> shift_of(gmask));
            o[2] = static_cast<std::uint8_t>((v & bmask) >> shift_of(bmask));
        }
    return true;
}

}  // namespace

TEST_CASE("viewer window under Xvfb: keys 1 + + s q save the gains and the screen shows the rasterizer's model", "[viewer]") {
    for (const char* tool : {"Xvfb", "xdotool", "xwd"})
        if (!have_tool(tool)) {
            facetex::test::skip_unless_ci(std::string(tool) + " not found (apt-get install xvfb xdotool x11-apps)");
            return;
        }
    const std::string cli = FACETEX_CLI_PATH;
    const std::string viewer = cli.substr(0, cli.find_last_of('/')) + "/facetex-viewer";
    if (!facetex::test::file_exists(viewer)) {
        facetex::test::skip_unless_ci(viewer + " was not built (needs OpenGL and GLUT: apt-get install freeglut3-dev)");
        return;
    }
    TempDir d;
    // Xvfb picks a free display itself (-displayfd) and writes its number; its pid comes from the shell.
    const std::string xcmd = "Xvfb -displayfd 3 -screen 0 640x640x24 -nolisten tcp 3>" + sh_quote(d.file("display")) +
                             " >" + sh_quote(d.file("xvfb.log")) + " 2>&1 & echo $! >" + sh_quote(d.file("xvfb.pid"));
    REQUIRE(std::system(xcmd.c_str()) == 0);
    Killer xvfb;
    wait_for(5, [&] { return !trim(read_text(d.file("xvfb.pid"))).empty(); });
    xvfb.pid = static_cast<pid_t>(std::atol(read_text(d.file("xvfb.pid")).c_str()));
    if (!wait_for(20, [&] { return !trim(read_text(d.file("display"))).empty(); })) {
        facetex::test::skip_unless_ci("Xvfb did not start: " + read_text(d.file("xvfb.log")));
        return;
    }
    const std::string display = "DISPLAY=:" + trim(read_text(d.file("display"))) + " ";

    auto r = run_cli({"synth", "--procedural", "--size", "256", "-o", d.file("cap")});
    REQUIRE(r.exit_code == 0);
    const std::string out = d.file("out");
    r = run_cli({"--threads", "2", "texture", "--mesh", d.file("cap/mesh.obj"), "--left", d.file("cap/left.png"),
                 "--front", d.file("cap/front.png"), "--right", d.file("cap/right.png"), "--cameras",
                 d.file("cap/cameras.json"), "--texture-size", "512", "--no-figures", "--turntable", "0", "-o", out});
    REQUIRE(r.exit_code == 0);

    // the viewer through `facetex view` (which execs facetex-viewer), in the background
    const std::string vcmd = "(" + display + sh_quote(cli) + " --threads 2 view " + sh_quote(out) + " --size 400 >" +
                             sh_quote(d.file("viewer.log")) + " 2>&1; echo $? >" + sh_quote(d.file("viewer.rc")) +
                             ") & echo $! >" + sh_quote(d.file("viewer.pid"));
    REQUIRE(std::system(vcmd.c_str()) == 0);
    Killer viewer_proc;
    wait_for(5, [&] { return !trim(read_text(d.file("viewer.pid"))).empty(); });
    viewer_proc.pid = static_cast<pid_t>(std::atol(read_text(d.file("viewer.pid")).c_str()));
    const bool ready = wait_for(60, [&] { return read_text(d.file("viewer.log")).find("ready") != std::string::npos; });
    INFO(read_text(d.file("viewer.log")));
    REQUIRE(ready);

    const std::string xdo = display + "xdotool ";
    REQUIRE(std::system((xdo + "search --sync --name 'facetex view' >" + sh_quote(d.file("wid"))).c_str()) == 0);
    const std::string wid = trim(read_text(d.file("wid"))).substr(0, trim(read_text(d.file("wid"))).find('\n'));
    REQUIRE(std::system((xdo + "windowfocus --sync " + wid).c_str()) == 0);
    REQUIRE(std::system((xdo + "key 1 plus plus s").c_str()) == 0);
    const std::string expected =
        "{\n  \"gains\": {\n    \"left\": 1.0625,\n    \"front\": 1,\n    \"right\": 1\n  },\n  \"automatic\": true\n}\n";
    REQUIRE(wait_for(60, [&] { return read_text(out + "/gains.json") == expected; }));
    REQUIRE(wait_for(30, [&] { return read_text(d.file("viewer.log")).find("saved ") != std::string::npos; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the redraw after the save

    REQUIRE(std::system((display + "xwd -silent -id " + wid + " >" + sh_quote(d.file("shot.xwd"))).c_str()) == 0);
    auto bytes = read_file(d.file("shot.xwd"));
    REQUIRE(bytes);
    Image shot;
    REQUIRE(decode_xwd(*bytes, shot));
    REQUIRE(shot.width == 400);
    REQUIRE(shot.height == 400);

    REQUIRE(std::system((xdo + "key q").c_str()) == 0);
    REQUIRE(wait_for(30, [&] { return !trim(read_text(d.file("viewer.rc"))).empty(); }));
    CHECK(trim(read_text(d.file("viewer.rc"))) == "0");
    viewer_proc.pid = 0;

    // The centre shows the model (not the background) and the screen is exactly the rasterizer's frame:
    // the same session state rendered headless matches every pixel above the status band.
    const std::uint8_t* c = shot.pixel(200, 200);
    CHECK((c[0] != kViewerBackground.r || c[1] != kViewerBackground.g || c[2] != kViewerBackground.b));
    Status st = with_viewer_session(out, 2, [&](ViewerSession& s) -> Status {
        CHECK(s.state().gains == std::vector<double>{1.0625, 1.0, 1.0});
        Framebuffer fb;
        Status rs = s.render_model(fb, 400, 400);
        if (!rs) return rs;
        std::size_t differ = 0;
        for (int y = 0; y < 330; ++y)
            for (int x = 0; x < 400; ++x)
                for (int k = 0; k < 3; ++k) differ += shot.pixel(x, y)[k] != fb.color.pixel(x, y)[k];
        CHECK(differ == 0);
        return Status::success();
    });
    REQUIRE(st);

    // `facetex view --mesh ...` runs facetex texture first (same options), then opens its OUTDIR
    const std::string out2 = d.file("out2");
    const std::string pcmd = display + sh_quote(cli) + " --threads 2 view --mesh " + sh_quote(d.file("cap/mesh.obj")) +
                             " --left " + sh_quote(d.file("cap/left.png")) + " --front " + sh_quote(d.file("cap/front.png")) +
                             " --right " + sh_quote(d.file("cap/right.png")) + " --cameras " + sh_quote(d.file("cap/cameras.json")) +
                             " --texture-size 256 --no-figures --turntable 0 -o " + sh_quote(out2) +
                             " --size 160 --bench-frames 4 >" + sh_quote(d.file("bench.txt")) + " 2>&1";
    CHECK(std::system(pcmd.c_str()) == 0);
    INFO(read_text(d.file("bench.txt")));
    CHECK(read_text(d.file("bench.txt")).find("frames 4 at 160x160: ") != std::string::npos);
    CHECK(facetex::test::file_exists(out2 + "/texture.png"));
    CHECK(read_text(out2 + "/report.json").find("\"texture_size\": 256") != std::string::npos);
}

TEST_CASE("viewer window under Xvfb: the pin editor - clicks - a drag and x place pins - w saves landmarks.json", "[viewer]") {
    for (const char* tool : {"Xvfb", "xdotool", "xwd"})
        if (!have_tool(tool)) {
            facetex::test::skip_unless_ci(std::string(tool) + " not found (apt-get install xvfb xdotool x11-apps)");
            return;
        }
    const std::string cli = FACETEX_CLI_PATH;
    const std::string viewer = cli.substr(0, cli.find_last_of('/')) + "/facetex-viewer";
    if (!facetex::test::file_exists(viewer)) {
        facetex::test::skip_unless_ci(viewer + " was not built (needs OpenGL and GLUT: apt-get install freeglut3-dev)");
        return;
    }
    TempDir d;
    const std::string xcmd = "Xvfb -displayfd 3 -screen 0 640x640x24 -nolisten tcp 3>" + sh_quote(d.file("display")) +
                             " >" + sh_quote(d.file("xvfb.log")) + " 2>&1 & echo $! >" + sh_quote(d.file("xvfb.pid"));
    REQUIRE(std::system(xcmd.c_str()) == 0);
    Killer xvfb;
    wait_for(5, [&] { return !trim(read_text(d.file("xvfb.pid"))).empty(); });
    xvfb.pid = static_cast<pid_t>(std::atol(read_text(d.file("xvfb.pid")).c_str()));
    if (!wait_for(20, [&] { return !trim(read_text(d.file("display"))).empty(); })) {
        facetex::test::skip_unless_ci("Xvfb did not start: " + read_text(d.file("xvfb.log")));
        return;
    }
    const std::string display = "DISPLAY=:" + trim(read_text(d.file("display"))) + " ";

    auto r = run_cli({"synth", "--procedural", "--size", "256", "-o", d.file("cap")});
    REQUIRE(r.exit_code == 0);
    const std::string out = d.file("out"), pins = d.file("pins.json");
    r = run_cli({"--threads", "2", "texture", "--mesh", d.file("cap/mesh.obj"), "--left", d.file("cap/left.png"),
                 "--front", d.file("cap/front.png"), "--right", d.file("cap/right.png"), "--cameras",
                 d.file("cap/cameras.json"), "--texture-size", "256", "--no-figures", "--turntable", "0", "-o", out});
    REQUIRE(r.exit_code == 0);

    // `facetex view OUTDIR --pins FILE` opens in the pin editor
    const std::string vcmd = "(" + display + sh_quote(cli) + " --threads 2 view " + sh_quote(out) + " --size 400 --pins " +
                             sh_quote(pins) + " >" + sh_quote(d.file("viewer.log")) + " 2>&1; echo $? >" +
                             sh_quote(d.file("viewer.rc")) + ") & echo $! >" + sh_quote(d.file("viewer.pid"));
    REQUIRE(std::system(vcmd.c_str()) == 0);
    Killer viewer_proc;
    wait_for(5, [&] { return !trim(read_text(d.file("viewer.pid"))).empty(); });
    viewer_proc.pid = static_cast<pid_t>(std::atol(read_text(d.file("viewer.pid")).c_str()));
    const bool ready = wait_for(60, [&] { return read_text(d.file("viewer.log")).find("ready") != std::string::npos; });
    INFO(read_text(d.file("viewer.log")));
    REQUIRE(ready);

    const std::string xdo = display + "xdotool ";
    REQUIRE(std::system((xdo + "search --sync --name 'facetex view' >" + sh_quote(d.file("wid"))).c_str()) == 0);
    const std::string wid = trim(read_text(d.file("wid"))).substr(0, trim(read_text(d.file("wid"))).find('\n'));
    REQUIRE(std::system((xdo + "windowfocus --sync " + wid).c_str()) == 0);
    // The front photo; a pin on the nose, one 40 px left of it dragged by (12, 7), one below; x on the nose pin
    // removes it; w saves. The same events replayed on a headless session give the file's bytes.
    const std::string at = "mousemove --window " + wid + " ";
    const std::string script = "key 2 " + at + "200 197 click 1 " + at + "160 197 click 1 " + at + "160 197 mousedown 1 " +
                               at + "166 200 " + at + "172 204 mouseup 1 " + at + "200 257 click 1 " + at +
                               "202 196 key x key w";
    REQUIRE(std::system((xdo + script).c_str()) == 0);
    REQUIRE(wait_for(60, [&] { return read_text(d.file("viewer.log")).find("saved " + pins) != std::string::npos; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the redraw after the save
    REQUIRE(std::system((display + "xwd -silent -id " + wid + " >" + sh_quote(d.file("shot.xwd"))).c_str()) == 0);
    auto bytes = read_file(d.file("shot.xwd"));
    REQUIRE(bytes);
    Image shot;
    REQUIRE(decode_xwd(*bytes, shot));
    REQUIRE(shot.width == 400);
    REQUIRE(shot.height == 400);
    REQUIRE(std::system((xdo + "key q").c_str()) == 0);
    REQUIRE(wait_for(30, [&] { return !trim(read_text(d.file("viewer.rc"))).empty(); }));
    CHECK(trim(read_text(d.file("viewer.rc"))) == "0");
    viewer_proc.pid = 0;

    const std::string saved = read_text(pins);
    CHECK(saved == "{\n  \"views\": {\n    \"front\": [\n      {\n        \"vertex\": 4408,\n        \"x\": 108.6875,\n"
                   "        \"y\": 143.8125\n      },\n      {\n        \"vertex\": 5825,\n        \"x\": 128.375,\n"
                   "        \"y\": 181.125\n      }\n    ]\n  }\n}\n");
    ViewerPinOptions po;
    po.pins_path = d.file("replay.json");
    Status st = with_viewer_session(out, 2, po, [&](ViewerSession& s) -> Status {
        Framebuffer fb;
        Status rs = s.render(fb, 400, 400, 0.0);
        if (!rs) return rs;
        s.key('2', 0, 0);
        s.mouse(true, 200, 197);
        s.mouse(false, 200, 197);
        s.mouse(true, 160, 197);
        s.mouse(false, 160, 197);
        s.mouse(true, 160, 197);
        s.motion(166, 200);
        s.motion(172, 204);
        s.mouse(false, 172, 204);
        s.mouse(true, 200, 257);
        s.mouse(false, 200, 257);
        s.key('x', 202, 196);
        CHECK(pin_file_json(s.pins()->file()) == saved);
        // the screen above the status band is the editor's frame
        Framebuffer mine;
        rs = s.render(mine, 400, 400, 0.0);
        if (!rs) return rs;
        std::size_t differ = 0;
        for (int y = 0; y < 400 - pin_band_height(400, 400); ++y)
            for (int x = 0; x < 400; ++x)
                for (int k = 0; k < 3; ++k) differ += shot.pixel(x, y)[k] != mine.color.pixel(x, y)[k];
        CHECK(differ == 0);
        return Status::success();
    });
    REQUIRE(st);
    // the project's reader takes the file (test_viewer_pins.cpp fits cameras to one with six pins a view)
    auto doc = parse_json(saved);
    REQUIRE(doc);
    CHECK(landmarks_from_json(*doc, pins).ok());
}
