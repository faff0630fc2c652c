// The pin editor (facetex/pin_editor.hpp, SPEC.md §6.13) headless: the snapping rule on the procedural head
// (hidden vertices are never snapped to), place / drag / remove / undo, the saved file's bytes, named points
// kept, and the file accepted by landmarks_from_json and `facetex texture --align landmarks`.
#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/pin_editor.hpp"
#include "facetex/project.hpp"
#include "facetex/viewer.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>

using namespace facetex;
using facetex::test::read_text;
using facetex::test::run_cli;
using facetex::test::TempDir;
using facetex::test::write_text;

namespace {

// `facetex synth --procedural` once per binary: mesh, three photos and their (true) cameras.
struct Head {
    TempDir dir;
    Mesh mesh;
    std::vector<PinPhoto> photos;
    Head() {
        auto r = run_cli({"synth", "--procedural", "--size", "256", "-o", dir.file("cap")});
        REQUIRE(r.exit_code == 0);
        auto m = load_obj(dir.file("cap/mesh.obj"));
        REQUIRE(m);
        mesh = std::move(*m);
        auto cams = load_cameras(dir.file("cap/cameras.json"));
        REQUIRE(cams);
        for (const char* name : {"left", "front", "right"}) {
            PinPhoto p;
            p.name = name;
            for (const Camera& c : *cams)
                if (c.name == name) p.camera = c;
            auto img = load_image(dir.file(std::string("cap/") + name + ".png"));
            REQUIRE(img);
            p.photo = std::move(*img);
            photos.push_back(std::move(p));
        }
    }
    std::string file(const std::string& f) const { return dir.file(f); }
};

const Head& head() {
    static Head h;
    return h;
}

std::unique_ptr<PinEditor> open_editor(const std::string& path, const std::string& start_from = "") {
    auto e = PinEditor::open(head().mesh, head().photos, path, 2, start_from);
    INFO((e ? std::string() : e.error().to_string()));
    REQUIRE(e);
    return std::move(*e);
}

// The snapping rule written out again (every vertex, the strict order (d², id)) to check pin_snap.
Index snap_brute(const PinViewGeometry& g, double x, double y, double r) {
    Index best = kNoIndex;
    double bd = 0.0;
    for (std::size_t v = 0; v < g.visible.size(); ++v) {
        if (!g.visible[v]) continue;
        const double d = ((g.pixel[v].x - x) * (g.pixel[v].x - x)) + ((g.pixel[v].y - y) * (g.pixel[v].y - y));
        if (d <= r * r && (best == kNoIndex || d < bd)) {
            best = static_cast<Index>(v);
            bd = d;
        }
    }
    return best;
}

}  // namespace

TEST_CASE("pins: the snapping rule - nearest visible vertex within R - ties to the lowest id", "[viewer]") {
    PinViewGeometry g;
    g.width = g.height = 100;
    g.pixel = {{10, 10}, {13, 14}, {7, 6}, {10, 12}, {10, 8}, {50, 50}};
    g.visible = {1, 1, 1, 0, 1, 1};
    CHECK(pin_snap(g, 10, 10, 5) == 0);
    // (10, 11): vertex 3 is nearest (1 px) but hidden; vertices 0 and ... at 1 and 3: 0 wins
    CHECK(pin_snap(g, 10, 11, 5) == 0);
    // (10, 9): vertices 0 and 4 both at distance 1: the lower id
    CHECK(pin_snap(g, 10, 9, 5) == 0);
    g.visible[0] = 0;
    CHECK(pin_snap(g, 10, 9, 5) == 4);
    // the radius is inclusive: vertex 1 is exactly 5 px from (10, 10)
    g.visible = {0, 1, 0, 0, 0, 0};
    CHECK(pin_snap(g, 10, 10, 5) == 1);
    CHECK(pin_snap(g, 10, 10, 4.999) == kNoIndex);
    CHECK(pin_snap(g, 90, 90, 5) == kNoIndex);
}

TEST_CASE("pins: vertex visibility on the procedural head - hidden vertices are never snapped to", "[viewer]") {
    const Head& h = head();
    // the front-most vertex (largest z: the nose tip) is seen from the front, the back-most one is not
    std::size_t front = 0, back = 0;
    for (std::size_t v = 0; v < h.mesh.positions.size(); ++v) {
        if (h.mesh.positions[v].z > h.mesh.positions[front].z) front = v;
        if (h.mesh.positions[v].z < h.mesh.positions[back].z) back = v;
    }
    auto g = pin_view_geometry(h.mesh, h.photos[1].camera, 2);
    REQUIRE(g);
    CHECK(g->visible[front] == 1);
    CHECK(g->visible[back] == 0);
    std::size_t seen = 0;
    for (auto b : g->visible) seen += b;
    CHECK(seen == 2697);
    // the thread count never changes it
    auto g1 = pin_view_geometry(h.mesh, h.photos[1].camera, 1);
    REQUIRE(g1);
    CHECK(g1->visible == g->visible);

    // Click exactly where hidden vertices project (inside the photo): the snap is a visible vertex, the one
    // the rule names; for the back-most vertex that is vertex 4033.
    const glm::dvec2 at = g->pixel[back];
    REQUIRE(at.x > 0.0);
    REQUIRE(at.x < 256.0);
    const Index s = pin_snap(*g, at.x, at.y, 8.0);
    CHECK(s == 4033);
    CHECK(g->visible[s] == 1);
    std::size_t hidden_tried = 0;
    for (std::size_t v = 0; v < g->visible.size() && hidden_tried < 200; v += 7) {
        if (g->visible[v] || !(g->pixel[v].x >= 0.0 && g->pixel[v].x < 256.0 && g->pixel[v].y >= 0 && g->pixel[v].y < 256.0))
            continue;
        ++hidden_tried;
        const Index k = pin_snap(*g, g->pixel[v].x, g->pixel[v].y, 8.0);
        CHECK(k != v);
        CHECK(k == snap_brute(*g, g->pixel[v].x, g->pixel[v].y, 8.0));
        if (k != kNoIndex) CHECK(g->visible[k] == 1);
    }
    CHECK(hidden_tried == 200);
    // the nose tip's own projection snaps to it
    CHECK(pin_snap(*g, g->pixel[front].x, g->pixel[front].y, 8.0) == front);
}

TEST_CASE("pins: display mapping - the photo fitted above the status band - points quantised to 1/16 px", "[viewer]") {
    CHECK(pin_band_height(400, 400) == 36);
    CHECK(pin_band_height(800, 800) == 2 * (24 + 8) + 4);
    const PinDisplay d = pin_display(256, 256, 400, 400, 36);
    CHECK(d.scale == 364.0 / 256.0);
    CHECK(d.ox == 18.0);
    CHECK(d.oy == 0.0);
    bool inside = false;
    // window (18, 0) is the photo's top-left pixel: centre 0.5 / 1.421875 = 0.3516 → 0.375
    CHECK(d.photo_point(18, 0, &inside) == glm::dvec2(0.375, 0.375));
    CHECK(inside);
    d.photo_point(17, 0, &inside);
    CHECK_FALSE(inside);
    d.photo_point(381, 363, &inside);
    CHECK(inside);
    d.photo_point(382, 10, &inside);
    CHECK_FALSE(inside);
    CHECK(d.window_pixel(glm::dvec2(128.0, 128.0)) == std::pair<int, int>(200, 182));
}

TEST_CASE("pins: pin file - named points and other views kept - strict vertex entries", "[viewer]") {
    TempDir d;
    const std::string text =
        "{\"views\": {\"front\": [{\"name\": \"ibug_31\", \"x\": 5, \"y\": 6, \"confidence\": 0.5},\n"
        "  {\"vertex\": 7, \"x\": 1.5, \"y\": 2}], \"top\": [{\"vertex\": 1, \"x\": 0, \"y\": 0}]},\n"
        " \"note\": \"mine\"}";
    auto doc = parse_json(text);
    REQUIRE(doc);
    auto f = pin_file_from_json(*doc, "p.json", 100);
    REQUIRE(f);
    REQUIRE(f->views.size() == 2);
    CHECK(f->views[0].pins.size() == 1);
    CHECK(f->views[0].kept.size() == 1);
    CHECK(pin_file_json(*f) ==
          "{\n  \"views\": {\n    \"front\": [\n      {\n        \"vertex\": 7,\n        \"x\": 1.5,\n        \"y\": 2\n"
          "      },\n      {\n        \"name\": \"ibug_31\",\n        \"x\": 5,\n        \"y\": 6,\n        \"confidence\": 0.5\n"
          "      }\n    ],\n    \"top\": [\n      {\n        \"vertex\": 1,\n        \"x\": 0,\n        \"y\": 0\n      }\n"
          "    ]\n  },\n  \"note\": \"mine\"\n}\n");
    const std::pair<const char*, const char*> bad[] = {
        {"{\"views\": {\"left\": [{\"vertex\": 100, \"x\": 1, \"y\": 2}]}}",
         "p.json:1:32: error: pins: view 'left' point 0: vertex 100 out of range (the mesh has 100 vertices)"},
        {"{\"views\": {\"left\": [{\"vertex\": 3, \"x\": 1, \"y\": 2},\n {\"vertex\": 3, \"x\": 4, \"y\": 5}]}}",
         "p.json:2:2: error: pins: view 'left' point 1: vertex 3 is pinned twice in this view"},
        {"{\"views\": {\"left\": [{\"vertex\": 3, \"x\": \"1\", \"y\": 2}]}}",
         "p.json:1:40: error: pins: view 'left' point 0: x: expected a finite number"},
        {"{\"views\": {\"left\": [{\"vertex\": 3, \"x\": 1, \"z\": 2}]}}",
         "p.json:1:48: error: pins: view 'left' point 0: unknown member 'z' (expected vertex, x, y)"},
        {"{\"views\": {\"left\": [{\"vertex\": 3.5, \"x\": 1, \"y\": 2}]}}",
         "p.json:1:32: error: pins: view 'left' point 0: vertex must be a non-negative integer id"},
        {"{\"views\": {\"left\": {}}}", "p.json:1:20: error: pins: view 'left': expected an array of points"},
        {"{\"pins\": {}}", "p.json:1:1: error: pins: missing \"views\""},
    };
    for (const auto& [t, want] : bad) {
        auto j = parse_json(t);
        REQUIRE(j);
        auto e = pin_file_from_json(*j, "p.json", 100);
        REQUIRE_FALSE(e);
        CHECK(e.error().to_string() == want);
    }
    // a bad file given to the editor: nothing opened, nothing written
    const std::string big = "{\"views\": {\"left\": [{\"vertex\": 9000, \"x\": 1, \"y\": 2}]}}";
    write_text(d.file("bad.json"), big);
    auto ed = PinEditor::open(head().mesh, head().photos, d.file("bad.json"), 1);
    REQUIRE_FALSE(ed);
    CHECK(ed.error().to_string() == d.file("bad.json") + ":1:32: error: pins: view 'left' point 0: vertex 9000 out "
                                                         "of range (the mesh has 8066 vertices)");
    CHECK(read_text(d.file("bad.json")) == big);
    CHECK(d.list() == std::vector<std::string>{"bad.json"});
}

TEST_CASE("pins: click places - drag moves - x removes - u undoes - w saves the exact file", "[viewer]") {
    const Head& h = head();
    TempDir d;
    const std::string path = d.file("landmarks.json");
    auto ed = open_editor(path);
    CHECK(ed->message() == "no pins yet (" + path + ")");
    ed->set_window(400, 400);
    CHECK(ed->key('2', 0, 0) == kPinRedraw);
    REQUIRE(ed->view() == 1);
    const PinDisplay disp = ed->display();
    const PinViewGeometry& g = ed->geometry(1);

    // a click where the nose tip projects pins the vertex the rule snaps that point to, at that point
    std::size_t nose = 0;
    for (std::size_t v = 0; v < h.mesh.positions.size(); ++v)
        if (h.mesh.positions[v].z > h.mesh.positions[nose].z) nose = v;
    const auto [NX, NY] = disp.window_pixel(g.pixel[nose]);
    CHECK(NX == 200);
    CHECK(NY == 197);
    const glm::dvec2 np = disp.photo_point(NX, NY);
    CHECK(np == glm::dvec2(128.375, 138.875));
    CHECK(ed->press(NX, NY) == kPinRedraw);
    CHECK(ed->grabbing());
    CHECK(ed->release(NX, NY) == kPinRedraw);
    REQUIRE(ed->pins(1).size() == 1);
    const Index snapped = pin_snap(g, np.x, np.y, kPinRadiusPx / disp.scale);
    CHECK(ed->pins(1)[0].vertex == snapped);
    CHECK(ed->pins(1)[0].x == np.x);
    CHECK(ed->pins(1)[0].y == np.y);
    CHECK(ed->message() == "pinned vertex " + std::to_string(snapped) + " at 128.375, 138.875 in front");

    // a second pin 40 window px to the left; then drag it down-right by (12, 7)
    CHECK(ed->press(NX - 40, NY) == kPinRedraw);
    ed->release(NX - 40, NY);
    REQUIRE(ed->pins(1).size() == 2);
    const Index second = ed->pins(1)[1].vertex;
    CHECK(second == pin_snap(g, disp.photo_point(NX - 40, NY).x, disp.photo_point(NX - 40, NY).y, kPinRadiusPx / disp.scale));
    CHECK(ed->press(NX - 40, NY) == kPinRedraw);  // grabs the pin there (it is nearer than any other)
    CHECK(ed->motion(NX - 34, NY + 3) == kPinRedraw);
    CHECK(ed->motion(NX - 28, NY + 7) == kPinRedraw);
    ed->release(NX - 28, NY + 7);
    CHECK(ed->pins(1)[1].vertex == second);  // a drag moves the pin, never its vertex
    CHECK(ed->pins(1)[1].x == disp.photo_point(NX - 28, NY + 7).x);
    CHECK(ed->pins(1)[1].y == disp.photo_point(NX - 28, NY + 7).y);
    // a click on a pin without moving changes nothing (and leaves no undo step)
    const auto before = ed->pins(1);
    ed->press(NX - 28, NY + 7);
    ed->release(NX - 28, NY + 7);
    CHECK(ed->pins(1)[1].x == before[1].x);
    // undo the drag, redo it by hand
    CHECK(ed->key('u', 0, 0) == kPinRedraw);
    CHECK(ed->pins(1)[1].x == disp.photo_point(NX - 40, NY).x);
    ed->press(NX - 40, NY);
    ed->release(NX - 28, NY + 7);  // release elsewhere: the pin goes there
    CHECK(ed->pins(1)[1].x == before[1].x);
    CHECK(ed->pins(1)[1].y == before[1].y);
    // outside the photo: nothing
    CHECK(ed->press(5, 5) == kPinNone);
    // 'x' far from every pin removes nothing; on the nose pin it removes that one
    CHECK(ed->key('x', 300, 40) == kPinRedraw);
    CHECK(ed->message() == "no pin within 10 px");
    CHECK(ed->pins(1).size() == 2);
    ed->press(NX, NY + 60);  // a third pin, then Delete on the nose pin
    ed->release(NX, NY + 60);
    REQUIRE(ed->pins(1).size() == 3);
    CHECK(ed->key(127, NX + 2, NY - 1) == kPinRedraw);
    CHECK(ed->message() == "removed the pin of vertex " + std::to_string(snapped) + " in front");
    REQUIRE(ed->pins(1).size() == 2);
    CHECK(ed->pins(1)[0].vertex == second);
    // Tab: the next view; a pin there
    CHECK(ed->key(9, 0, 0) == kPinRedraw);
    CHECK(ed->view() == 2);
    ed->press(NX + 20, NY);
    ed->release(NX + 20, NY);
    REQUIRE(ed->pins(2).size() == 1);
    CHECK(ed->status_line() == "pins | right (3/3) | 1 pins here, 3 in all | modified");
    CHECK(ed->modified());

    CHECK(ed->key('w', 0, 0) == (kPinSaved | kPinRedraw));
    CHECK(ed->message() == "saved " + path + " (3 vertex pins)");
    CHECK_FALSE(ed->modified());
    CHECK(ed->status_line() == "pins | right (3/3) | 1 pins here, 3 in all | saved");
    const std::string saved = read_text(path);
    CHECK(saved == pin_file_json(ed->file()));
    CHECK(saved == "{\n  \"views\": {\n    \"front\": [\n      {\n        \"vertex\": 4408,\n        \"x\": 108.6875,\n"
                   "        \"y\": 143.8125\n      },\n      {\n        \"vertex\": 5825,\n        \"x\": 128.375,\n"
                   "        \"y\": 181.125\n      }\n    ],\n    \"right\": [\n      {\n        \"vertex\": 4437,\n"
                   "        \"x\": 142.4375,\n        \"y\": 138.875\n      }\n    ]\n  }\n}\n");
    // the project's reader takes it
    auto doc = parse_json(saved);
    REQUIRE(doc);
    auto lv = landmarks_from_json(*doc, path);
    REQUIRE(lv);
    REQUIRE(lv->size() == 2);
    CHECK((*lv)[0].name == "front");
    CHECK((*lv)[0].points[1].vertex == ed->pins(1)[1].vertex);
    CHECK((*lv)[0].points[1].y == 181.125);

    // reopening reads the file back: same pins, "saved"
    auto again = open_editor(path);
    CHECK(again->file().views.size() == 2);
    CHECK(pin_file_json(again->file()) == saved);
    CHECK(again->status_line() == "pins | left (1/3) | 0 pins here, 3 in all | saved");
}

TEST_CASE("pins: a file with named points - they are kept unchanged on save", "[viewer]") {
    TempDir d;
    const std::string path = d.file("landmarks.json");
    write_text(path, "{\"views\": {\"front\": [{\"name\": \"ibug_31\", \"x\": 128.25, \"y\": 150}],\n"
                     "           \"top\": [{\"name\": \"ibug_9\", \"x\": 1, \"y\": 2}]}}\n");
    auto ed = open_editor(path);
    ed->set_window(400, 400);
    ed->key('2', 0, 0);
    ed->press(200, 196);
    ed->release(200, 196);
    REQUIRE(ed->save());
    CHECK(read_text(path) == "{\n  \"views\": {\n    \"front\": [\n      {\n        \"vertex\": 4417,\n        \"x\": 128.375,\n"
                             "        \"y\": 138.1875\n      },\n      {\n        \"name\": \"ibug_31\",\n        \"x\": 128.25,\n"
                             "        \"y\": 150\n      }\n    ],\n    \"top\": [\n      {\n        \"name\": \"ibug_9\",\n"
                             "        \"x\": 1,\n        \"y\": 2\n      }\n    ]\n  }\n}\n");
    // named points are drawn (grey '+'), not edited
    Framebuffer fb;
    REQUIRE(ed->render(fb, 400, 400));
    const auto [GX, GY] = ed->display().window_pixel(glm::dvec2(128.25, 150.0));
    CHECK(fb.color.pixel(GX - 3, GY)[0] == 200);
    CHECK(fb.color.pixel(GX, GY + 3)[1] == 200);
    // the start file (the job's --landmarks) is read when the pin file does not exist yet; saves go to the pin file
    auto other = open_editor(d.file("new.json"), path);
    CHECK(other->message() == "pins from " + path);
    CHECK(other->pins(1).size() == 1);
    CHECK_FALSE(facetex::test::file_exists(d.file("new.json")));
}

TEST_CASE("pins: the frame - photo pixels - vertex dots - pin markers", "[viewer]") {
    const Head& h = head();
    TempDir d;
    auto ed = open_editor(d.file("p.json"));
    ed->key('2', 0, 0);
    Framebuffer fb;
    REQUIRE(ed->render(fb, 400, 400));
    const PinDisplay disp = ed->display();
    const Image& photo = h.photos[1].photo;
    // a corner pixel of the photo (no vertex there) is the photo's own pixel, nearest sampled
    const std::uint8_t* a = fb.color.pixel(20, 2);
    const std::uint8_t* b = photo.pixel(static_cast<int>((20.5 - disp.ox) / disp.scale), static_cast<int>((2.5 - disp.oy) / disp.scale));
    CHECK((a[0] == b[0] && a[1] == b[1] && a[2] == b[2]));
    // outside the photo and the band rows: background
    CHECK(fb.color.pixel(2, 200)[0] == kViewerBackground.r);
    CHECK(fb.color.pixel(200, 399)[2] == kViewerBackground.b);
    // a visible vertex is a dot
    const auto [DX, DY] = disp.window_pixel(ed->geometry(1).pixel[4442]);
    CHECK(fb.color.pixel(DX, DY)[0] == 60);
    CHECK(fb.color.pixel(DX, DY)[2] == 255);
    // 'v' hides the dots; a pin is a 9 x 9 square outline
    ed->key('v', 0, 0);
    ed->press(200, 196);
    ed->release(200, 196);
    Framebuffer fb2;
    REQUIRE(ed->render(fb2, 400, 400));
    const auto [PX, PY] = disp.window_pixel(glm::dvec2(ed->pins(1)[0].x, ed->pins(1)[0].y));
    const std::uint8_t* c = fb2.color.pixel(PX - 4, PY - 4);
    CHECK((c[0] == 255 && c[1] == 220 && c[2] == 80));
    CHECK(fb2.color.pixel(PX + 4, PY + 2)[1] == 220);
    // the same state renders the same bytes
    Framebuffer fb3;
    REQUIRE(ed->render(fb3, 400, 400));
    CHECK(fb3.color.data == fb2.color.data);
}

TEST_CASE("pins: six pins per view fit cameras - facetex texture --align landmarks accepts the saved file", "[viewer]") {
    const Head& h = head();
    TempDir d;
    const std::string path = d.file("landmarks.json");
    auto ed = open_editor(path);
    ed->set_window(400, 400);
    for (int v = 0; v < 3; ++v) {
        ed->key('1' + v, 0, 0);
        const PinDisplay disp = ed->display();
        const PinViewGeometry& g = ed->geometry(v);
        // the box of the visible vertices' projections; a 3 × 3 grid inside its middle; each grid point's snapped
        // vertex is clicked where it projects
        double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
        for (std::size_t k = 0; k < g.visible.size(); ++k)
            if (g.visible[k]) {
                x0 = std::min(x0, g.pixel[k].x);
                x1 = std::max(x1, g.pixel[k].x);
                y0 = std::min(y0, g.pixel[k].y);
                y1 = std::max(y1, g.pixel[k].y);
            }
        for (int gy = 1; gy <= 3; ++gy)
            for (int gx = 1; gx <= 3; ++gx) {
                const double px = x0 + (x1 - x0) * gx / 4.0, py = y0 + (y1 - y0) * gy / 4.0;
                const Index target = pin_snap(g, px, py, 20.0);
                if (target == kNoIndex) continue;
                const auto [X, Y] = disp.window_pixel(g.pixel[target]);
                ed->press(X, Y);
                ed->release(X, Y);
            }
        INFO("view " << v);
        CHECK(ed->pins(v).size() >= 6);
        for (const VertexPin& p : ed->pins(v)) CHECK(g.visible[p.vertex] == 1);
    }
    REQUIRE(ed->save());
    const std::string out = d.file("out");
    auto r = run_cli({"--threads", "2", "texture", "--mesh", h.file("cap/mesh.obj"), "--left", h.file("cap/left.png"),
                      "--front", h.file("cap/front.png"), "--right", h.file("cap/right.png"), "--align", "landmarks",
                      "--landmarks", path, "--texture-size", "256", "--no-figures", "--turntable", "0", "-o", out});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string report = read_text(out + "/report.json");
    CHECK(report.find("\"rms_px\"") != std::string::npos);
}

TEST_CASE("pins: the session - e switches to the editor - keys and clicks reach it - band shows its status", "[viewer]") {
    const Head& h = head();
    TempDir d;
    const std::string out = d.file("out");
    auto r = run_cli({"--threads", "2", "texture", "--mesh", h.file("cap/mesh.obj"), "--left", h.file("cap/left.png"),
                      "--front", h.file("cap/front.png"), "--right", h.file("cap/right.png"), "--cameras",
                      h.file("cap/cameras.json"), "--texture-size", "256", "--no-figures", "--turntable", "0", "-o", out});
    REQUIRE(r.exit_code == 0);
    // without --pins: the editor is there (key e), saving to OUTDIR/landmarks.json
    Status st = with_viewer_session(out, 2, ViewerPinOptions{}, [&](ViewerSession& s) -> Status {
        REQUIRE(s.pins() != nullptr);
        CHECK_FALSE(s.state().pin_mode);
        CHECK(s.pins()->path() == out + "/landmarks.json");
        // in the model, a drag orbits
        s.mouse(true, 100, 100);
        CHECK(s.motion(120, 100) == kViewerRedraw);
        s.mouse(false, 120, 100);
        CHECK(s.state().yaw_deg == -10.0);
        CHECK(s.key('e') == kViewerRedraw);
        CHECK(s.state().pin_mode);
        CHECK(s.key('2', 0, 0) == kViewerRedraw);
        Framebuffer fb;
        REQUIRE(s.render(fb, 400, 400, 0.0));
        CHECK(s.mouse(true, 200, 196) == kViewerRedraw);
        s.mouse(false, 200, 196);
        CHECK(s.message() == "pinned vertex 4417 at 128.375, 138.1875 in front");
        CHECK(s.key('w', 0, 0) == (kViewerSave | kViewerRedraw));
        CHECK(s.message() == "saved " + out + "/landmarks.json (1 vertex pins)");
        // the frame: the editor's pixels above the band, its status line in the band
        Framebuffer mine, editor;
        REQUIRE(s.render(mine, 400, 400, 0.0));
        REQUIRE(s.pins()->render(editor, 400, 400));
        std::size_t differ = 0;
        for (int y = 0; y < 400 - pin_band_height(400, 400); ++y)
            for (int x = 0; x < 400; ++x)
                for (int k = 0; k < 4; ++k) differ += mine.color.pixel(x, y)[k] != editor.color.pixel(x, y)[k];
        CHECK(differ == 0);
        CHECK(mine.color.data != editor.color.data);  // the band has text
        // gains keys do not reach the model in the editor; 'e' goes back
        CHECK(s.key('+', 0, 0) == kViewerNone);
        CHECK(s.state().gains == std::vector<double>{1.0, 1.0, 1.0});
        CHECK(s.key('e') == kViewerRedraw);
        CHECK_FALSE(s.state().pin_mode);
        CHECK(s.key('q') == kViewerQuit);
        return Status::success();
    });
    REQUIRE(st);
    CHECK(read_text(out + "/landmarks.json").find("\"vertex\": 4417") != std::string::npos);

    // --pins FILE starts in the editor on that file; --cameras another camera file (here: the same cameras
    // without names, matched by order)
    write_text(d.file("mine.json"), "{\"views\": {\"left\": [{\"vertex\": 12, \"x\": 3, \"y\": 4}]}}");
    ViewerPinOptions po;
    po.pins_path = d.file("mine.json");
    st = with_viewer_session(out, 1, po, [&](ViewerSession& s) -> Status {
        CHECK(s.state().pin_mode);
        CHECK(s.message() == "pins from " + d.file("mine.json"));
        CHECK(s.pins()->pins(0).size() == 1);
        return Status::success();
    });
    REQUIRE(st);
    po.cameras_path = d.file("nocams.json");
    write_text(po.cameras_path, "{\"views\": [{\"name\": \"top\", \"width\": 256, \"height\": 256, \"eye\": [0, 0, 10], "
                                "\"target\": [0, 0, 0], \"fovy_deg\": 30, \"near\": 1, \"far\": 100}]}");
    st = with_viewer_session(out, 1, po, [&](ViewerSession&) { return Status::success(); });
    REQUIRE_FALSE(st);
    CHECK(st.error().to_string() == po.cameras_path + ": error: no camera named \"left\"");
    // `facetex view OUTDIR --pins BAD`: the file's error before any display is needed, exit 1, nothing written
    const std::string cli_path = FACETEX_CLI_PATH;
    if (facetex::test::file_exists(cli_path.substr(0, cli_path.find_last_of('/')) + "/facetex-viewer")) {
        write_text(d.file("bad.json"), "{\"views\": {\"front\": [{\"vertex\": -1, \"x\": 1, \"y\": 2}]}}");
        const char* display = std::getenv("DISPLAY");
        const std::string keep = display ? display : "";
        ::unsetenv("DISPLAY");
        auto bad = run_cli({"view", out, "--pins", d.file("bad.json")});
        auto badcam = run_cli({"view", out, "--cameras", d.file("none.json")});
        if (display) ::setenv("DISPLAY", keep.c_str(), 1);
        CHECK(bad.exit_code == 1);
        CHECK(bad.err == "facetex-viewer: " + d.file("bad.json") +
                             ":1:33: error: pins: view 'front' point 0: vertex must be a non-negative integer id\n");
        CHECK(badcam.exit_code == 1);
        CHECK(badcam.err.rfind("facetex-viewer: " + d.file("none.json") + ": error: ", 0) == 0);
    }
    // a session opened without pin options has no editor
    st = with_viewer_session(out, 1, [&](ViewerSession& s) -> Status {
        CHECK(s.pins() == nullptr);
        CHECK(s.key('e') == kViewerRedraw);
        CHECK(s.message() == "no pin editor open");
        CHECK_FALSE(s.state().pin_mode);
        return Status::success();
    });
    REQUIRE(st);
}
