// The viewer's headless logic (facetex/viewer.hpp): key bindings, gains.json, the job record in report.json,
// and the equivalence the viewer promises: its saved texture.png is the bytes `facetex texture --gains-file`
// writes, and its frames are the CPU rasterizer's.
#include "facetex/camera.hpp"
#include "facetex/detmath.hpp"
#include "facetex/io.hpp"
#include "facetex/viewer.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <sys/stat.h>

using namespace facetex;
using facetex::test::run_cli;
using facetex::test::TempDir;

namespace {

ViewerState three_views() {
    ViewerState s;
    s.view_names = {"left", "front", "right"};
    s.gains = {1.0, 1.0, 1.0};
    return s;
}

// One procedural capture and one `facetex texture` run per test binary (small: 256² photos, 512² atlas).
struct Capture {
    TempDir dir;
    std::vector<std::string> texture_args;  // facetex texture arguments without -o
    bool ok = false;
    Capture() {
        auto r = run_cli({"synth", "--procedural", "--size", "256", "-o", dir.file("cap")});
        REQUIRE(r.exit_code == 0);
        texture_args = {"--threads", "2", "texture", "--mesh", dir.file("cap/mesh.obj"),
                        "--left", dir.file("cap/left.png"), "--front", dir.file("cap/front.png"),
                        "--right", dir.file("cap/right.png"), "--cameras", dir.file("cap/cameras.json"),
                        "--texture-size", "512", "--no-figures", "--turntable", "0"};
        ok = true;
    }
    // Runs facetex texture with extra arguments into OUT.
    void texture(const std::vector<std::string>& extra, const std::string& out) const {
        std::vector<std::string> a = texture_args;
        a.insert(a.end(), extra.begin(), extra.end());
        a.push_back("-o");
        a.push_back(out);
        auto r = run_cli(a);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
};

const Capture& capture() {
    static Capture c;
    return c;
}

std::vector<std::uint8_t> bytes_of(const std::string& path) {
    auto r = read_file(path);
    REQUIRE(r);
    return *r;
}

}  // namespace

TEST_CASE("viewer: gain keys step by exactly 1/32 and clamp to 1/32..16", "[viewer]") {
    ViewerState s = three_views();
    CHECK(viewer_key(s, '1') == kViewerRedraw);
    CHECK(s.part == 0);
    CHECK(viewer_key(s, '+') == (kViewerRebake | kViewerRedraw));
    CHECK(viewer_key(s, '=') == (kViewerRebake | kViewerRedraw));
    CHECK(s.gains == std::vector<double>{1.0625, 1.0, 1.0});
    viewer_key(s, '3');
    viewer_key(s, '-');
    viewer_key(s, '_');
    viewer_key(s, '-');
    CHECK(s.gains == std::vector<double>{1.0625, 1.0, 0.90625});
    // a gain off the 1/32 grid snaps to it (round half away from zero of 32·g) before the step
    s.gains[1] = 1.1;  // 32 · 1.1 = 35.2 → 35 → 36 / 32
    viewer_key(s, '2');
    viewer_key(s, '+');
    CHECK(s.gains[1] == 1.125);
    s.gains[1] = 16.0;
    CHECK(viewer_key(s, '+') == kViewerRedraw);  // at the limit: nothing to re-bake
    CHECK(s.gains[1] == 16.0);
    s.gains[1] = 1.0 / 32.0;
    viewer_key(s, '-');
    CHECK(s.gains[1] == 1.0 / 32.0);
    CHECK(viewer_key(s, '0') == (kViewerRebake | kViewerRedraw));
    CHECK(s.gains == std::vector<double>{1.0, 1.0, 1.0});
    CHECK(viewer_key(s, '0') == kViewerRedraw);
}

TEST_CASE("viewer: toggles - save - quit and unbound keys", "[viewer]") {
    ViewerState s = three_views();
    CHECK(viewer_key(s, 'a') == (kViewerRebake | kViewerRedraw));
    CHECK_FALSE(s.automatic);
    CHECK(viewer_key(s, 'b') == (kViewerRebake | kViewerRedraw));
    CHECK_FALSE(s.blend);
    CHECK(viewer_key(s, 'm') == kViewerRedraw);
    CHECK(s.source_map);
    CHECK(viewer_key(s, 'w') == kViewerRedraw);
    CHECK(s.wireframe);
    CHECK(viewer_key(s, 'l') == kViewerRedraw);
    CHECK(s.shading);
    CHECK(viewer_key(s, 's') == (kViewerSave | kViewerRedraw));
    CHECK(viewer_key(s, 'x') == kViewerNone);
    CHECK(viewer_key(s, 'q') == kViewerQuit);
    CHECK(s.quit);
    ViewerState t = three_views();
    CHECK(viewer_key(t, 27) == kViewerQuit);
}

TEST_CASE("viewer: parts map to views by name - else by order of three", "[viewer]") {
    ViewerState s;
    s.view_names = {"right", "front", "left"};
    s.gains = {1, 1, 1};
    CHECK(viewer_part_view(s, 0) == 2);
    CHECK(viewer_part_view(s, 1) == 1);
    CHECK(viewer_part_view(s, 2) == 0);
    s.view_names = {"a", "b", "c"};
    CHECK(viewer_part_view(s, 2) == 2);
    s.view_names = {"front", "side"};
    s.gains = {1, 1};
    CHECK(viewer_part_view(s, 0) == -1);
    s.part = 0;
    CHECK(viewer_key(s, '+') == kViewerNone);  // no view for the selected part
    CHECK(viewer_part_view(s, 3) == -1);
}

TEST_CASE("viewer: mouse drag and wheel", "[viewer]") {
    ViewerState s = three_views();
    CHECK(viewer_drag(s, 0, 0) == kViewerNone);
    CHECK(viewer_drag(s, 20, -10) == kViewerRedraw);
    CHECK(s.yaw_deg == -10.0);
    CHECK(s.pitch_deg == -5.0);
    viewer_drag(s, 0, 1000);
    CHECK(s.pitch_deg == 85.0);
    viewer_drag(s, -360, 0);  // +180 → wraps into (−180, 180]
    CHECK(s.yaw_deg == 170.0);
    CHECK(viewer_wheel(s, 2) == kViewerRedraw);
    CHECK(s.zoom == 1.125 * 1.125);
    viewer_wheel(s, -100);
    CHECK(s.zoom == 0.25);
    CHECK(viewer_wheel(s, 0) == kViewerNone);
}

TEST_CASE("viewer: gains.json text - round trip and errors", "[viewer]") {
    ViewerState s = three_views();
    s.gains = {1.0625, 1.0, 0.90625};
    s.automatic = false;
    const std::string text = viewer_gains_json(s);
    CHECK(text == "{\n  \"gains\": {\n    \"left\": 1.0625,\n    \"front\": 1,\n    \"right\": 0.90625\n  },\n"
                  "  \"automatic\": false\n}\n");
    TempDir d;
    facetex::test::write_text(d.file("g.json"), text);
    ViewerState t = three_views();
    REQUIRE(viewer_load_gains(d.file("g.json"), t));
    CHECK(t.gains == s.gains);
    CHECK_FALSE(t.automatic);

    facetex::test::write_text(d.file("bad.json"), "{\"gains\": {\"left\": 1,\n  \"top\": 2}}");
    Status st = viewer_load_gains(d.file("bad.json"), t);
    REQUIRE_FALSE(st);
    CHECK(st.error().to_string() == d.file("bad.json") + ":2:10: error: unknown view \"top\"");
    facetex::test::write_text(d.file("bad2.json"), "{\"gains\": {\"left\": 0}}");
    st = viewer_load_gains(d.file("bad2.json"), t);
    REQUIRE_FALSE(st);
    CHECK(st.error().to_string() == d.file("bad2.json") + ":1:20: error: gain must be a number in (0, 16]");
    facetex::test::write_text(d.file("bad3.json"), "{\"automatic\": 1, \"gains\": {}}");
    st = viewer_load_gains(d.file("bad3.json"), t);
    REQUIRE_FALSE(st);
    CHECK(st.error().to_string() == d.file("bad3.json") + ":1:15: error: \"automatic\" must be true or false");
    CHECK(t.gains == s.gains);  // failed loads change nothing
}

TEST_CASE("viewer: status line", "[viewer]") {
    ViewerState s = three_views();
    s.gains[0] = 1.0625;
    s.part = 0;
    CHECK(viewer_status_line(s, 61.25) ==
          "part 1 left | gains left 1.0625 front 1 right 1 | auto on | blend on | 61.2 fps");
    s.automatic = false;
    s.blend = false;
    s.source_map = true;
    s.part = 1;
    CHECK(viewer_status_line(s, 0.0) ==
          "part 2 middle | gains left 1.0625 front 1 right 1 | auto off | blend off | source map | 0.0 fps");
    s.source_map = false;
    s.shading = true;
    CHECK(viewer_status_line(s, 0.0) ==
          "part 2 middle | gains left 1.0625 front 1 right 1 | auto off | blend off | shading on | 0.0 fps");
}

TEST_CASE("viewer: the job record in report.json round-trips and is strict", "[viewer]") {
    TextureJob j;
    j.mesh_path = "/m.obj";
    j.view_names = {"left", "front"};
    j.photo_paths = {"/l.png", "/f.png"};
    j.cameras_path = "/c.json";
    j.method = ProjectionMethod::thesis;
    j.uv = UvAtlas::charts;
    j.despill = false;
    j.bake.texture_size = 1000;
    j.bake.assign = ViewAssign::best_view;
    j.bake.gains = GainMode::none;
    j.bake.manual_gains = {1.5, 0.75};
    j.bake.blend_levels = 3;
    j.bake.grazing_cos = 0.1;
    j.align = AlignMode::silhouette;
    j.fovy_deg = 27.5;
    j.search_fov = true;
    j.landmarks_path = "/pins.json";
    j.figures = FigureMode::sheet;
    j.focal = FocalMode::per_view;
    j.camera_checks = CameraChecks::warn;
    const std::string a = texture_job_to_json(j).dump();
    auto doc = parse_json(a);
    REQUIRE(doc);
    auto back = texture_job_from_json(*doc, "r.json");
    REQUIRE(back);
    CHECK(texture_job_to_json(*back).dump() == a);
    CHECK(back->bake.manual_gains == j.bake.manual_gains);
    CHECK(back->bake.grazing_cos == 0.1);
    // The cameras' source is in the record: `facetex view` on a landmark or silhouette job fits them again.
    CHECK(back->align == AlignMode::silhouette);
    CHECK(back->fovy_deg == 27.5);
    CHECK(back->search_fov);
    CHECK(back->landmarks_path == "/pins.json");
    CHECK(back->figures == FigureMode::sheet);
    CHECK(texture_job_to_json(j).find("figures")->as_string() == "sheet");
    // The focal-length mode and what the camera checks do (--force) are in the record too.
    CHECK(back->focal == FocalMode::per_view);
    CHECK(back->camera_checks == CameraChecks::warn);
    CHECK(texture_job_to_json(j).find("focal")->as_string() == "per-view");
    CHECK(texture_job_to_json(j).find("camera_checks")->as_string() == "warn");
    CHECK(texture_job_to_json(TextureJob{}).find("focal")->as_string() == "shared");
    CHECK(texture_job_to_json(TextureJob{}).find("camera_checks")->as_string() == "error");
    // A record written before the figure modes said true or false: all or none.
    for (const auto& [text, want] : {std::pair<const char*, FigureMode>{"{\"mesh\": \"/m.obj\", \"views\": [\"f\"], \"photos\": [\"/f.png\"], \"figures\": true}", FigureMode::all},
                                     {"{\"mesh\": \"/m.obj\", \"views\": [\"f\"], \"photos\": [\"/f.png\"], \"figures\": false}", FigureMode::none},
                                     {"{\"mesh\": \"/m.obj\", \"views\": [\"f\"], \"photos\": [\"/f.png\"], \"figures\": \"none\"}", FigureMode::none},
                                     {"{\"mesh\": \"/m.obj\", \"views\": [\"f\"], \"photos\": [\"/f.png\"], \"figures\": \"all\"}", FigureMode::all}}) {
        auto d = parse_json(text);
        REQUIRE(d);
        auto fj = texture_job_from_json(*d, "r.json");
        REQUIRE(fj);
        CHECK(fj->figures == want);
    }
    auto bad_align = parse_json("{\"mesh\": \"/m.obj\", \"align\": \"pins\"}");
    REQUIRE(bad_align);
    auto ea = texture_job_from_json(*bad_align, "r.json");
    REQUIRE_FALSE(ea);
    CHECK(ea.error().to_string() == "r.json:1:29: error: \"align\" must be \"none\", \"landmarks\" or \"silhouette\"");
    const std::pair<const char*, const char*> bad_members[] = {
        {"{\"fovy_deg\": 0}", "r.json:1:14: error: \"fovy_deg\" must be a number in 1..170"},
        {"{\"fovy_deg\": 171}", "r.json:1:14: error: \"fovy_deg\" must be a number in 1..170"},
        {"{\"method\": \"ortho\"}", "r.json:1:12: error: \"method\" must be \"pinhole\" or \"thesis\""},
        {"{\"uv\": \"box\"}", "r.json:1:8: error: \"uv\" must be \"mesh\", \"cylindrical\" or \"charts\""},
        {"{\"figures\": \"some\"}", "r.json:1:13: error: \"figures\" must be \"none\", \"sheet\" or \"all\""},
        {"{\"focal\": \"free\"}", "r.json:1:11: error: \"focal\" must be \"shared\" or \"per-view\""},
        {"{\"camera_checks\": \"off\"}", "r.json:1:19: error: \"camera_checks\" must be \"error\" or \"warn\""},
        {"{\"mesh\": \"/m.obj\",\n  \"figures\": 1}", "r.json:2:14: error: \"figures\" must be a string"},
    };
    for (const auto& [text, want] : bad_members) {
        auto d = parse_json(text);
        REQUIRE(d);
        auto eb = texture_job_from_json(*d, "r.json");
        REQUIRE_FALSE(eb);
        CHECK(eb.error().to_string() == want);
    }

    auto bad = parse_json("{\"mesh\": \"/m.obj\",\n \"bake\": {\"texture_size\": 9000}}");
    REQUIRE(bad);
    auto e = texture_job_from_json(*bad, "r.json");
    REQUIRE_FALSE(e);
    CHECK(e.error().to_string() == "r.json:2:27: error: \"texture_size\" must be an integer in 16..8192");
    auto unk = parse_json("{\"colour\": 1}");
    REQUIRE(unk);
    e = texture_job_from_json(*unk, "r.json");
    REQUIRE_FALSE(e);
    CHECK(e.error().to_string() == "r.json:1:12: error: unknown job member \"colour\"");
}

TEST_CASE("view --mesh -o: a directory holding a user's file is refused and --force is passed on", "[viewer]") {
    if (facetex::test::cli_under_emulator()) {
        // Not a missing component: view --mesh re-executes facetex for the texture job, which qemu-user does not
        // follow. The OUTDIR rule itself runs on this leg in test_job_outdir.cpp.
        WARN("not run under qemu-user: view --mesh re-executes facetex");
        return;
    }
    const Capture& c = capture();
    TempDir d;
    const std::string mine = d.file("mine");
    REQUIRE(::mkdir(mine.c_str(), 0755) == 0);
    facetex::test::write_text(mine + "/thesis.txt", "draft\n");
    std::vector<std::string> a = {"view"};
    a.insert(a.end(), c.texture_args.begin() + 3, c.texture_args.end());  // without "--threads 2 texture"
    a.insert(a.end(), {"-o", mine});
    auto r = run_cli(a);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "facetex: " + mine + ": error: exists and holds files facetex did not write: thesis.txt; use "
                   "--force to replace it (the old directory is then kept as " + mine + ".old-1)\n");
    CHECK(d.list() == std::vector<std::string>{"mine"});
    CHECK(facetex::test::list_dir(mine) == std::vector<std::string>{"thesis.txt"});
    // With --force texture runs (the window then fails without a display, or is not built: not tested here).
    const char* display = std::getenv("DISPLAY");
    const std::string saved = display ? display : "";
    ::unsetenv("DISPLAY");
    a.push_back("--force");
    r = run_cli(a);
    if (display) ::setenv("DISPLAY", saved.c_str(), 1);
    INFO(r.err);
    CHECK(facetex::test::read_text(mine + ".old-1/thesis.txt") == "draft\n");
    CHECK(facetex::test::file_exists(mine + "/model.obj"));
    CHECK(facetex::test::file_exists(mine + "/.facetex"));
}

TEST_CASE("viewer: opening a directory without a usable report.json", "[viewer]") {
    TempDir d;
    auto r = viewer_job_from_outdir(d.path());
    REQUIRE_FALSE(r);
    CHECK(r.error().file == d.file("report.json"));
    facetex::test::write_text(d.file("report.json"), "{\"inputs\": {}}\n");
    r = viewer_job_from_outdir(d.path());
    REQUIRE_FALSE(r);
    CHECK(r.error().to_string() == d.file("report.json") +
                                       ":1:1: error: no \"job\" member (made by an older facetex texture): run facetex texture again");
    auto cli = run_cli({"view"});
    CHECK(cli.exit_code == 2);
    const std::string cli_path = FACETEX_CLI_PATH;
    if (facetex::test::file_exists(cli_path.substr(0, cli_path.find_last_of('/')) + "/facetex-viewer")) {
        // reported before any display is needed
        cli = run_cli({"view", d.path()});
        CHECK(cli.exit_code == 1);
        CHECK(cli.err == "facetex-viewer: " + d.file("report.json") +
                             ":1:1: error: no \"job\" member (made by an older facetex texture): run facetex texture again\n");
    }
}

TEST_CASE("viewer: 1 + + s saves gains.json and the texture facetex texture --gains-file writes", "[viewer]") {
    const Capture& c = capture();
    TempDir d;
    const std::string out = d.file("out"), again = d.file("again");
    c.texture({}, out);
    const auto original = bytes_of(out + "/texture.png");

    Status st = with_viewer_session(out, 2, [&](ViewerSession& s) -> Status {
        CHECK(s.state().gains == std::vector<double>{1.0, 1.0, 1.0});
        for (int k : {'1', '+', '+'}) s.key(k);
        s.wait();
        // what is shown is what will be saved
        const Image shown = s.baked().texture;
        CHECK(s.key('s') == (kViewerSave | kViewerRedraw));
        CHECK(s.message() == "saved " + out + "/gains.json and " + out + "/texture.png");
        auto saved = load_image(out + "/texture.png");
        REQUIRE(saved);
        CHECK(saved->data == shown.data);
        return Status::success();
    });
    REQUIRE(st);
    CHECK(facetex::test::read_text(out + "/gains.json") ==
          "{\n  \"gains\": {\n    \"left\": 1.0625,\n    \"front\": 1,\n    \"right\": 1\n  },\n  \"automatic\": true\n}\n");
    const auto saved = bytes_of(out + "/texture.png");
    CHECK(saved != original);

    c.texture({"--gains-file", out + "/gains.json"}, again);
    CHECK(bytes_of(again + "/texture.png") == saved);
    // and --gain-adjust, the other headless spelling
    c.texture({"--gain-adjust", "left=1.0625"}, again);
    CHECK(bytes_of(again + "/texture.png") == saved);

    // reopening starts from the saved gains
    st = with_viewer_session(out, 1, [&](ViewerSession& s) -> Status {
        CHECK(s.state().gains == std::vector<double>{1.0625, 1.0, 1.0});
        CHECK(s.baked().texture.data == load_image(out + "/texture.png")->data);
        return Status::success();
    });
    REQUIRE(st);
}

TEST_CASE("viewer: automatic off - blending display toggle and the saved texture", "[viewer]") {
    const Capture& c = capture();
    TempDir d;
    const std::string out = d.file("out"), again = d.file("again");
    c.texture({"--blend-levels", "3"}, out);
    Status st = with_viewer_session(out, 2, [&](ViewerSession& s) -> Status {
        for (int k : {'a', '3', '-', 'b'}) s.key(k);
        s.wait();
        CHECK_FALSE(s.state().blend);
        const Image unblended = s.baked().texture;
        s.key('s');
        s.wait();
        // 'b' only changes the display: the saved texture has the job's 3 levels
        auto saved = load_image(out + "/texture.png");
        REQUIRE(saved);
        CHECK(saved->data != unblended.data);
        return Status::success();
    });
    REQUIRE(st);
    CHECK(facetex::test::read_text(out + "/gains.json") ==
          "{\n  \"gains\": {\n    \"left\": 1,\n    \"front\": 1,\n    \"right\": 0.96875\n  },\n  \"automatic\": false\n}\n");
    c.texture({"--blend-levels", "3", "--gains-file", out + "/gains.json"}, again);
    CHECK(bytes_of(again + "/texture.png") == bytes_of(out + "/texture.png"));
    c.texture({"--blend-levels", "3", "--gain", "left=1,front=1,right=0.96875"}, again);
    CHECK(bytes_of(again + "/texture.png") == bytes_of(out + "/texture.png"));
}

TEST_CASE("viewer: frames are the rasterizer's pixels with the status band below", "[viewer]") {
    const Capture& c = capture();
    TempDir d;
    const std::string out = d.file("out");
    c.texture({}, out);
    Status st = with_viewer_session(out, 2, [&](ViewerSession& s) -> Status {
        const int w = 201, h = 163;
        Framebuffer model, frame;
        REQUIRE(s.render_model(model, w, h));
        // the same draw done directly: orbit camera at the job's framing, unlit, bilinear, repeat
        const Mesh& mesh = s.mesh();
        glm::vec3 bmin(1e30f), bmax(-1e30f);
        for (const auto& p : mesh.positions) {
            bmin = glm::min(bmin, p);
            bmax = glm::max(bmax, p);
        }
        const glm::dvec3 lo(bmin), hi(bmax);
        const double r = 0.5 * std::sqrt(((hi.x - lo.x) * (hi.x - lo.x) + (hi.y - lo.y) * (hi.y - lo.y)) + (hi.z - lo.z) * (hi.z - lo.z));
        const Camera cam = orbit_camera(bmin, bmax, 0.0, 0.0, r / det_sin_deg(15.0), 30.0, w, h);
        const Texture tex = make_texture(load_image(out + "/texture.png")->view());
        Framebuffer direct(w, h, kViewerBackground);
        RenderParams rp;
        rp.view = cam.view;
        rp.proj = cam.proj;
        rp.texture = &tex;
        rp.threads = 1;
        REQUIRE(render_reference(mesh, rp, direct));
        CHECK(model.color.data == direct.color.data);
        // centre: the model; corner: the background
        const std::uint8_t* centre = model.color.pixel(w / 2, h / 2);
        CHECK((centre[0] != kViewerBackground.r || centre[1] != kViewerBackground.g || centre[2] != kViewerBackground.b));
        const std::uint8_t* corner = model.color.pixel(0, 0);
        CHECK((corner[0] == kViewerBackground.r && corner[1] == kViewerBackground.g && corner[2] == kViewerBackground.b));

        REQUIRE(s.render(frame, w, h, 30.0));
        // above the band the frame is the model; the band's bottom-left pixel is darkened background
        const int band_top = h - (text_height("X", 1) + 4) - 4;
        std::size_t differ = 0;
        for (int y = 0; y < band_top; ++y)
            for (int x = 0; x < w; ++x)
                for (int k = 0; k < 4; ++k) differ += frame.color.pixel(x, y)[k] != model.color.pixel(x, y)[k];
        CHECK(differ == 0);
        CHECK(frame.color.pixel(w - 1, h - 1)[0] == kViewerBackground.r / 4);
        // the headless equivalent printed by 'p' draws the same model pixels (camera moved, zoomed, wireframe)
        for (int zoomed = 0; zoomed < 2; ++zoomed) {
            viewer_drag(s.state(), -40, 20);
            if (zoomed) viewer_wheel(s.state(), 1);
            s.state().wireframe = zoomed == 1;
            const std::string cmd = viewer_render_command(s.mesh(), s.state(), out, w, h);
            const std::string head = "facetex render " + out + "/model.obj --texture " + out + "/texture.png --camera yaw=";
            if (zoomed) {
                // dist = (bounding radius / sin 15°) / 1.125, shortest round-trip digits
                CHECK(cmd.rfind(head + "40,pitch=20,dist=13.3596302877738", 0) == 0);
                CHECK(cmd.find(" --size 201x163 --background 40,44,52,255 --wireframe -o view.png") != std::string::npos);
            } else {
                CHECK(cmd == head + "20,pitch=10 --size 201x163 --background 40,44,52,255 -o view.png");
            }
            Framebuffer mine;
            REQUIRE(s.render_model(mine, w, h));
            std::vector<std::string> args = {"render", out + "/model.obj", "--texture", out + "/texture.png", "--camera"};
            const std::string cam_arg = cmd.substr(cmd.find("--camera ") + 9, cmd.find(" --size") - cmd.find("--camera ") - 9);
            args.insert(args.end(), {cam_arg, "--size", "201x163", "--background", "40,44,52,255"});
            if (zoomed) args.push_back("--wireframe");
            args.insert(args.end(), {"-o", d.file("view.png")});
            auto rr = run_cli(args);
            INFO(rr.err);
            REQUIRE(rr.exit_code == 0);
            auto png = load_image(d.file("view.png"));
            REQUIRE(png);
            CHECK(png->data == mine.color.data);
        }
        s.state().yaw_deg = s.state().pitch_deg = 0.0;
        s.state().zoom = 1.0;
        s.state().wireframe = false;
        CHECK(s.key('p') == (kViewerPrint | kViewerRedraw));
        CHECK(s.message().find("--gains-file " + out + "/gains.json") != std::string::npos);
        CHECK(s.message().find("\nfacetex render " + out + "/model.obj") != std::string::npos);
        // 'w' and 'm' change the pixels, and back
        s.key('w');
        Framebuffer wire;
        REQUIRE(s.render_model(wire, w, h));
        CHECK(wire.color.data != model.color.data);
        s.key('w');
        s.key('m');
        Framebuffer map;
        REQUIRE(s.render_model(map, w, h));
        CHECK(map.color.data != model.color.data);
        return Status::success();
    });
    REQUIRE(st);
}

// 'l' (issue 17): on de-lit photos the model is drawn with the atlas times the removed shading (shaded_atlas,
// the figure delight_shaded_atlas.png's rule); on unlit photos nothing was removed and the pixels stay.
TEST_CASE("viewer: l shows the shading de-lighting removed - and says so when none was", "[viewer]") {
    TempDir d;
    auto r = run_cli({"--quiet", "synth", "--procedural", "--size", "256", "--light", "-o", d.file("lit")});
    REQUIRE(r.exit_code == 0);
    const std::string lit = d.file("lit");
    r = run_cli({"--quiet", "--threads", "2", "texture", "--mesh", lit + "/mesh.obj", "--left", lit + "/left.png",
                 "--front", lit + "/front.png", "--right", lit + "/right.png", "--cameras", lit + "/cameras.json",
                 "--texture-size", "512", "--figures", "all", "--turntable", "0", "-o", d.file("out")});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const int w = 97, h = 89;
    Status st = with_viewer_session(d.file("out"), 2, [&](ViewerSession& s) -> Status {
        Framebuffer plain, shaded, back;
        REQUIRE(s.render_model(plain, w, h));
        CHECK(s.key('l') == kViewerRedraw);
        REQUIRE(s.render_model(shaded, w, h));
        CHECK(shaded.color.data != plain.color.data);
        // the same pixels as the figure's atlas drawn directly
        auto fig = load_image(d.file("out") + "/figures/delight_shaded_atlas.png");
        REQUIRE(fig);
        const Texture tex = make_texture(fig->view());
        const Camera cam = s.camera(w, h);
        Framebuffer direct(w, h, kViewerBackground);
        RenderParams rp;
        rp.view = cam.view;
        rp.proj = cam.proj;
        rp.texture = &tex;
        rp.threads = 1;
        REQUIRE(render_reference(s.mesh(), rp, direct));
        CHECK(shaded.color.data == direct.color.data);
        s.key('l');
        REQUIRE(s.render_model(back, w, h));
        CHECK(back.color.data == plain.color.data);
        return Status::success();
    });
    REQUIRE(st);
    const Capture& c = capture();
    c.texture({}, d.file("flat"));
    st = with_viewer_session(d.file("flat"), 2, [&](ViewerSession& s) -> Status {
        Framebuffer plain, shaded;
        REQUIRE(s.render_model(plain, w, h));
        s.key('l');
        REQUIRE(s.render_model(shaded, w, h));
        CHECK(shaded.color.data == plain.color.data);
        CHECK(s.message() == "no de-lighting was applied: the texture holds the photos' light as it is");
        return Status::success();
    });
    REQUIRE(st);
}

TEST_CASE("viewer: the thesis method (--method thesis --uv charts) saves what facetex texture writes", "[viewer]") {
    const Capture& c = capture();
    TempDir d;
    const std::string out = d.file("out"), again = d.file("again");
    const std::vector<std::string> opts = {"--method", "thesis", "--uv", "charts", "--texture-size", "256"};
    c.texture(opts, out);
    const auto original = bytes_of(out + "/texture.png");
    Status st = with_viewer_session(out, 1, [&](ViewerSession& s) -> Status {
        // the parts map to their views: middle = front
        CHECK(viewer_part_view(s.state(), 1) == 1);
        CHECK(s.baked().texture.data == load_image(out + "/texture.png")->data);
        for (int k : {'2', '-', '-', '-', 's'}) s.key(k);
        return Status::success();
    });
    REQUIRE(st);
    CHECK(bytes_of(out + "/texture.png") != original);
    std::vector<std::string> a = opts;
    a.insert(a.end(), {"--gains-file", out + "/gains.json"});
    c.texture(a, again);
    CHECK(bytes_of(again + "/texture.png") == bytes_of(out + "/texture.png"));
}
