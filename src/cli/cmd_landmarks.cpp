// facetex landmarks PHOTO... -o L.json           68 face points per photo (dlib, optional)
// facetex landmark-map MESH.obj --texture T -o M  a template's ibug68 map from renders of it (dlib, optional)
//
// Both need dlib (Debian libdlib-dev, and libdlib-data for /usr/share/dlib/shape_predictor_68_face_landmarks.dat);
// without it they are still listed and exit 1 saying so. The detector is never a dependency of the library:
// what it finds is written to files (photo points, template maps) that the rest of facetex reads.
// The 68-point model is trained on iBUG 300-W, whose licence excludes commercial use (README "Landmarks").
#include "cli.hpp"

#include "facetex/camera.hpp"
#include "facetex/image.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/path.hpp"
#include "facetex/raster.hpp"
#include "facetex/texture.hpp"

#include <algorithm>
#include <cmath>

#ifdef FACETEX_HAVE_DLIB
#include <dlib/image_processing.h>
#include <dlib/revision.h>
#include <dlib/image_processing/frontal_face_detector.h>
#endif

namespace facetex::cli {
namespace {

#ifdef FACETEX_HAVE_DLIB

constexpr const char* kModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

// The regions the reports group the 68 points by (1-based, inclusive).
struct Region {
    const char* name;
    int first, last;
};
constexpr Region kRegions[] = {{"jaw", 1, 17}, {"brows", 18, 27}, {"nose", 28, 36}, {"eyes", 37, 48}, {"mouth", 49, 68}};

// {"points": n, "median_px", "max_px"} of distances (median: the mean of the middle two for an even count).
Json residual_stats(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const double med = v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
    Json r = Json::object();
    r.set("points", Json::number(static_cast<double>(v.size())));
    r.set("median_px", Json::number(med));
    r.set("max_px", Json::number(v.empty() ? 0.0 : v.back()));
    return r;
}

// The pixel (§3.2 continuous coordinates) of a world point through a camera's GL matrices; false behind it.
bool project_px(const Camera& cam, const glm::dvec3& p, double& x, double& y) {
    const glm::dvec4 c = glm::dmat4(cam.proj) * (glm::dmat4(cam.view) * glm::dvec4(p, 1.0));
    if (!(c.w > 0.0)) return false;
    x = ((c.x / c.w) + 1.0) * 0.5 * static_cast<double>(cam.width);
    y = (1.0 - (c.y / c.w)) * 0.5 * static_cast<double>(cam.height);
    return true;
}

struct Detector {
    dlib::frontal_face_detector faces = dlib::get_frontal_face_detector();
    dlib::shape_predictor shape;
};

Result<Detector*> detector() {
    static Detector* d = nullptr;
    if (d) return d;
    if (!file_exists(kModel))
        return Error(kModel, "the 68-point model is missing: install Debian's libdlib-data (tools/setup does)");
    static Detector det;
    try {
        dlib::deserialize(kModel) >> det.shape;
    } catch (const std::exception& e) {
        return Error(kModel, std::string("cannot read the 68-point model: ") + e.what());
    }
    d = &det;
    return d;
}

// 68 points of the largest face in an RGB(A) image, continuous pixel coordinates (dlib's integer pixel + 0.5),
// and per point the spread: the largest distance from the point to where the model puts it when the face box
// is shifted by ±4 % of its size or scaled by ±4 % (8 boxes) — a point the model is unsure of moves.
struct Detection {
    int faces = 0;
    double score = 0.0;
    long box[4] = {0, 0, 0, 0};
    std::vector<glm::dvec2> pts;
    std::vector<double> spread;
};

Result<Detection> detect(const Image& img, const std::string& file, double threshold) {
    auto det = detector();
    if (!det) return det.error();
    dlib::array2d<dlib::rgb_pixel> a(img.height, img.width);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const std::uint8_t* p = &img.data[(static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * static_cast<std::size_t>(img.channels)];
            a[y][x] = img.channels >= 3 ? dlib::rgb_pixel(p[0], p[1], p[2]) : dlib::rgb_pixel(p[0], p[0], p[0]);
        }
    std::vector<std::pair<double, dlib::rectangle>> found;
    (*det)->faces(a, found, threshold);
    if (found.empty()) return Error(file, "no face found (dlib's HOG detector at threshold " + json_number(threshold) +
                                             "; a lower --threshold finds faces turned further away)");
    std::size_t best = 0;
    for (std::size_t i = 1; i < found.size(); ++i)
        if (found[i].second.area() > found[best].second.area()) best = i;
    const dlib::rectangle r = found[best].second;
    Detection d;
    d.faces = static_cast<int>(found.size());
    d.score = found[best].first;
    d.box[0] = r.left(), d.box[1] = r.top(), d.box[2] = r.right(), d.box[3] = r.bottom();
    const dlib::full_object_detection s = (*det)->shape(a, r);
    for (unsigned i = 0; i < s.num_parts(); ++i)
        d.pts.push_back(glm::dvec2(static_cast<double>(s.part(i).x()) + 0.5, static_cast<double>(s.part(i).y()) + 0.5));
    d.spread.assign(d.pts.size(), 0.0);
    const long w = r.width(), h = r.height(), sx = std::max(1L, w / 25), sy = std::max(1L, h / 25);
    const dlib::rectangle boxes[8] = {
        dlib::translate_rect(r, sx, 0), dlib::translate_rect(r, -sx, 0), dlib::translate_rect(r, 0, sy),
        dlib::translate_rect(r, 0, -sy), dlib::grow_rect(r, sx, sy), dlib::shrink_rect(r, sx, sy),
        dlib::translate_rect(r, sx, sy), dlib::translate_rect(r, -sx, -sy)};
    for (const dlib::rectangle& b : boxes) {
        const dlib::full_object_detection t = (*det)->shape(a, b);
        for (unsigned i = 0; i < t.num_parts() && i < d.pts.size(); ++i) {
            const glm::dvec2 q(static_cast<double>(t.part(i).x()) + 0.5, static_cast<double>(t.part(i).y()) + 0.5);
            d.spread[i] = std::max(d.spread[i], glm::length(q - d.pts[i]));
        }
    }
    return d;
}

// Where the map's points project through `cam`, against 68 detected points: per region the median and largest
// distance, and per point the offset (detected − projected, pixels). A point the map lacks or that projects
// behind the camera is left out (the region's "points" says how many were compared).
Json compare_points(const std::vector<glm::dvec2>& pts, const Mesh& mesh, const MeshLandmarkMap& map, const Camera& cam) {
    Json out = Json::object(), per_point = Json::array();
    std::vector<double> inner;
    for (const Region& rg : kRegions) {
        std::vector<double> res;
        for (int i = rg.first; i <= rg.last; ++i) {
            const MeshPoint* p = find_mesh_point(map, "ibug_" + std::to_string(i));
            double x, y;
            if (!p || static_cast<std::size_t>(i) > pts.size() || !project_px(cam, mesh_point_position(mesh, *p), x, y)) continue;
            const glm::dvec2 r = pts[static_cast<std::size_t>(i - 1)] - glm::dvec2(x, y);
            res.push_back(glm::length(r));
            if (i >= 18) inner.push_back(res.back());
            Json pj = Json::object();
            pj.set("name", Json::string(p->name));
            pj.set("dx", Json::number(r.x));
            pj.set("dy", Json::number(r.y));
            per_point.push(std::move(pj));
        }
        out.set(rg.name, residual_stats(std::move(res)));
    }
    out.set("inner_18_68", residual_stats(std::move(inner)));
    out.set("points", std::move(per_point));
    return out;
}

// A point's confidence in [0, 1] (SPEC.md §3.6): q_det · q_pt rounded to 1/1000, with
//   q_det = clamp((score + 1) / 2, 0, 1)   the HOG detection score (the lps_flat front 1.59, its ±45° views
//                                          0.20 and −0.14);
//   q_pt  = j / (j + spread)               j = max(1, ⌊w/25⌋) the box jitter of detect() (w the box width):
//                                          one half when the point moves by as much as the box did.
// A point the regressor pins to the image stays put when the box moves (q_pt → 1); one it only guesses from
// the box moves with it. On the lps_flat photos the spread ranks the true error with Spearman 0.6 (README).
double point_confidence(double score, double spread_px, long box_width) {
    const double q_det = std::min(1.0, std::max(0.0, (score + 1.0) * 0.5));
    const double j = static_cast<double>(std::max(1L, box_width / 25));
    const double q_pt = j / (j + spread_px);
    return std::floor(((q_det * q_pt) * 1000.0) + 0.5) / 1000.0;
}

// A user's pin file (--pins): {"scheme": "ibug68" (optional), "views": {VIEW: [{"name": "ibug_N" | "vertex": ID,
// "x": X, "y": Y, "confidence": C (optional, in [0, 1])}, ...]}}. Kept as parsed (the points are written back
// as they are); checked here so that a bad file is an error at its line:column before anything is written.
Status check_user_pins(const Json& j, const std::string& file) {
    auto err = [&](const Json& at, const std::string& m) { return Status(Error(file, at.line, at.column, "pins: " + m)); };
    if (!j.is_object()) return err(j, "expected an object with \"views\"");
    const Json* views = nullptr;
    for (const auto& [key, v] : j.members()) {
        if (key == "views") views = &v;
        else if (key == "scheme") {
            if (!v.is_string() || v.as_string() != "ibug68") return err(v, "scheme must be \"ibug68\"");
        } else return err(v, "unknown member '" + key + "' (expected scheme, views)");
    }
    if (!views) return err(j, "missing \"views\"");
    if (!views->is_object()) return err(*views, "\"views\" must be an object");
    for (const auto& [name, arr] : views->members()) {
        if (!arr.is_array()) return err(arr, "view '" + name + "': expected an array of points");
        std::vector<std::string> seen;
        for (std::size_t i = 0; i < arr.size(); ++i) {
            const Json& pt = arr[i];
            const std::string where = "view '" + name + "' point " + std::to_string(i);
            if (!pt.is_object()) return err(pt, where + ": expected {\"name\" or \"vertex\", \"x\", \"y\"}");
            bool named = false, vertex = false, hx = false, hy = false;
            for (const auto& [k, v] : pt.members()) {
                if (k == "name") {
                    const std::string n = v.is_string() ? v.as_string() : std::string();
                    const int id = n.size() > 5 && n.compare(0, 5, "ibug_") == 0 && n.size() <= 7 &&
                                           std::all_of(n.begin() + 5, n.end(), [](char c) { return c >= '0' && c <= '9'; }) && n[5] != '0'
                                       ? std::stoi(n.substr(5))
                                       : 0;
                    if (id < 1 || id > 68) return err(v, where + ": name must be ibug_1 ... ibug_68");
                    if (std::find(seen.begin(), seen.end(), n) != seen.end()) return err(v, where + ": " + n + " pinned twice");
                    seen.push_back(n);
                    named = true;
                } else if (k == "vertex") {
                    const double d = v.is_number() ? v.as_number() : -1.0;
                    if (!(d >= 0.0 && d < 4294967295.0) || d != std::floor(d))
                        return err(v, where + ": vertex must be a non-negative integer id");
                    vertex = true;
                } else if (k == "x" || k == "y") {
                    if (!v.is_number() || !std::isfinite(v.as_number())) return err(v, where + ": " + k + ": expected a finite number");
                    (k == "x" ? hx : hy) = true;
                } else if (k == "confidence") {
                    if (!v.is_number() || !(v.as_number() >= 0.0 && v.as_number() <= 1.0))
                        return err(v, where + ": confidence must be a number in [0, 1]");
                } else {
                    return err(v, where + ": unknown member '" + k + "' (expected name or vertex, x, y, confidence)");
                }
            }
            if (named == vertex) return err(pt, where + ": needs a name or a vertex (not both)");
            if (!hx || !hy) return err(pt, where + ": needs x and y");
        }
    }
    return {};
}

int run_landmarks(Args& args, Context& ctx) {
    const auto out_path = args.option("-o");
    const auto report_path = args.option("--report");
    const auto pins_path = args.option("--pins");
    const auto map_path = args.option("--compare-map");
    const auto mesh_path = args.option("--mesh");
    const auto cameras = args.option("--cameras");
    const double threshold = args.option_double("--threshold", -2.0, 2.0).value_or(-0.5);
    const double min_confidence = args.option_double("--min-confidence", 0.0, 1.0).value_or(0.0);
    const bool json = args.flag("--json") || ctx.json;
    auto photos = args.positionals(1, 64);
    if (!out_path && !json) throw UsageError("give -o L.json (or --json)");
    if (map_path && (!mesh_path || !cameras)) throw UsageError("--compare-map needs --mesh and --cameras");
    Mesh mesh;
    MeshLandmarkMap map;
    if (map_path) {
        auto m = load_obj(*mesh_path);
        if (!m) return report(m.error());
        mesh = std::move(*m);
        auto mp = load_mesh_landmarks(*map_path);
        if (!mp) return report(mp.error());
        if (Status s = check_mesh_landmarks(*mp, mesh, *map_path); !s) return report(s.error());
        map = std::move(*mp);
    }
    Json user;
    if (pins_path) {
        auto u = load_json(*pins_path);
        if (!u) return report(u.error());
        if (Status s = check_user_pins(*u, *pins_path); !s) return report(s.error());
        user = std::move(*u);
    }
    const Json* user_views = pins_path ? user.find("views") : nullptr;
    Json views = Json::object(), dets = Json::object(), cmp = Json::object();
    for (const std::string& photo : photos) {
        auto img = load_image(photo);
        if (!img) return report(img.error());
        auto d = detect(*img, photo, threshold);
        if (!d) return report(d.error());
        std::string view = base_name(photo);
        if (const auto dot = view.rfind('.'); dot != std::string::npos && dot > 0) view.resize(dot);
        if (views.find(view)) return report(Error(photo, "two photos named '" + view + "'"));
        // The user's pins of this view first, as they are; then each detected point the user did not pin.
        Json pts = Json::array();
        std::vector<std::string> pinned;
        const Json* mine = user_views ? user_views->find(view) : nullptr;
        if (mine)
            for (const Json& p : mine->items()) {
                if (const Json* n = p.find("name")) pinned.push_back(n->as_string());
                pts.push(p);
            }
        Json spread = Json::array();
        int overridden = 0, unsure = 0;
        for (std::size_t i = 0; i < d->pts.size(); ++i) {
            const std::string name = "ibug_" + std::to_string(i + 1);
            spread.push(Json::number(d->spread[i]));
            if (std::find(pinned.begin(), pinned.end(), name) != pinned.end()) {
                ++overridden;
                continue;
            }
            const double conf = point_confidence(d->score, d->spread[i], d->box[2] - d->box[0] + 1);
            if (conf < min_confidence) {  // --min-confidence: left out (the user's pins never are)
                ++unsure;
                continue;
            }
            Json p = Json::object();
            p.set("name", Json::string(name));
            p.set("x", Json::number(d->pts[i].x));
            p.set("y", Json::number(d->pts[i].y));
            p.set("confidence", Json::number(conf));
            pts.push(std::move(p));
        }
        views.set(view, std::move(pts));
        Json dj = Json::object();
        dj.set("file", Json::string(photo));
        dj.set("faces", Json::number(d->faces));
        dj.set("chosen", Json::string(d->faces > 1 ? "the largest of " + std::to_string(d->faces) : "the only one"));
        dj.set("score", Json::number(d->score));
        Json box = Json::array();
        for (long b : d->box) box.push(Json::number(static_cast<double>(b)));
        dj.set("box", std::move(box));
        dj.set("spread_px", std::move(spread));
        if (min_confidence > 0.0) dj.set("below_min_confidence", Json::number(unsure));
        if (mine) {
            dj.set("user_pins", Json::number(static_cast<double>(mine->size())));
            dj.set("detected_points_overridden", Json::number(overridden));
        }
        dets.set(view, std::move(dj));
        if (map_path) {
            auto cam = scene_camera(mesh.positions, *cameras, view, std::make_pair(img->width, img->height), OrbitSpec{});
            if (!cam) return report(cam.error());
            cmp.set(view, compare_points(d->pts, mesh, map, *cam));
        }
        ctx.info(photo + ": " + std::to_string(d->faces) + " face(s)" + (d->faces > 1 ? ", the largest taken" : "") +
                 ", score " + json_number(d->score));
    }
    // Views the user pinned but gave no photo of: carried over as they are (the output stays the union).
    if (user_views)
        for (const auto& [name, arr] : user_views->members())
            if (!views.find(name)) views.set(name, arr);
    Json pins = Json::object();
    pins.set("scheme", Json::string("ibug68"));
    pins.set("views", std::move(views));
    Json doc = Json::object();
    doc.set("scheme", Json::string("ibug68"));
    doc.set("detector", Json::string("dlib " + std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION) +
                                     " HOG face detector + shape_predictor_68_face_landmarks"));
    doc.set("detections", std::move(dets));
    if (pins_path) doc.set("user_pins", Json::string(*pins_path));
    if (map_path) doc.set("compare_map", std::move(cmp));
    if (out_path)
        if (Status s = write_file_atomic(*out_path, pins.dump() + "\n"); !s) return report(s.error());
    if (report_path)
        if (Status s = write_file_atomic(*report_path, doc.dump() + "\n"); !s) return report(s.error());
    if (json) {
        doc.set("pins", std::move(pins));
        out(doc.dump() + "\n");
    }
    return kExitOk;
}

// Where a detected point is on the surface, seen through a camera: the front-facing hit of the ray through
// it — unless that ray passes through a hole (eye and lip slits are holes in many scans; behind them the
// ray meets the inside of the socket): then the point lies on the surface spanning the hole. Measured with
// 8 rays on a ring of 6 pixels around it: when the centre's hit is farther than the ring's median distance
// (mean of the middle two, over the rays that hit) by more than 1 % of it, or misses, the point is taken at
// the ring's median distance along the centre ray. Returns false when neither gives a point.
bool surface_point(const Mesh& mesh, const Camera& cam, const glm::dvec2& px, glm::dvec3& point, bool& on_hole,
                   std::optional<RayHit>& hit, int* ring_misses = nullptr) {
    glm::dvec3 o3, dir;
    camera_pixel_ray(cam, px.x, px.y, o3, dir);
    hit = cast_ray(mesh, o3, dir, true);
    std::vector<double> ring;
    for (int k = 0; k < 8; ++k) {
        static const double c8[8] = {1.0, 0.70710678118654752, 0.0, -0.70710678118654752, -1.0, -0.70710678118654752, 0.0, 0.70710678118654752};
        glm::dvec3 ro, rd;
        camera_pixel_ray(cam, px.x + (6.0 * c8[k]), px.y + (6.0 * c8[(k + 2) % 8]), ro, rd);
        if (auto h = cast_ray(mesh, ro, rd, true)) ring.push_back(h->t);
    }
    if (ring_misses) *ring_misses = 8 - static_cast<int>(ring.size());
    std::sort(ring.begin(), ring.end());
    const double med = ring.empty() ? 0.0 : (ring.size() % 2 ? ring[ring.size() / 2] : 0.5 * (ring[ring.size() / 2 - 1] + ring[ring.size() / 2]));
    on_hole = !ring.empty() && (!hit || hit->t > med * 1.01);
    if (!on_hole && !hit) return false;
    point = o3 + ((on_hole ? med : hit->t) * dir);
    return true;
}

// The mesh vertex nearest to p (squared distance in binary64; the lowest id on ties).
Index nearest_vertex(const Mesh& mesh, const glm::dvec3& p) {
    Index best = 0;
    double bd = -1.0;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::dvec3 d = glm::dvec3(mesh.positions[v]) - p;
        const double d2 = ((d.x * d.x) + (d.y * d.y)) + (d.z * d.z);
        if (bd < 0.0 || d2 < bd) {
            bd = d2;
            best = static_cast<Index>(v);
        }
    }
    return best;
}

// How landmark-map draws the template for the detector (parsed once from --shade).
//   unlit:   the texture as it is (unlit, bilinear, repeat);
//   lambert: a headlight: the base colour (the texture when given, else grey 200) × (0.25 + 0.75·max(n·l, 0)),
//            n the smooth vertex normals (vertex_normals), l the direction from the target to the eye —
//            a face of any template without an albedo still shows eyes, nose and mouth by its shading.
enum class MapShade { unlit, lambert };

// One render of the template for the detector: grey 128 background, no culling, the camera's matrices.
Status draw_for_detector(const Mesh& mesh, MapShade shade, const Texture* tex, const Camera& cam, int threads, Framebuffer& fb) {
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.texture = tex;
    rp.threads = threads;
    if (shade == MapShade::lambert) {
        rp.shade = Shade::lambert;
        rp.flat_color = Rgba8{200, 200, 200, 255};
        rp.ambient = 0.25f;
        rp.diffuse = 0.75f;
        const glm::dvec3 l = cam.eye - cam.target;
        rp.light_dir = glm::vec3(static_cast<float>(l.x), static_cast<float>(l.y), static_cast<float>(l.z));
    }
    return render(mesh, rp, fb, nullptr);
}

// --points A-B,C,...: the ibug ids to write (1-based, inclusive ranges).
std::vector<bool> parse_point_ids(const std::string& text) {
    std::vector<bool> keep(68, false);
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        const std::string item = text.substr(at, comma - at);
        const std::size_t dash = item.find('-');
        const auto a = parse_int(item.substr(0, dash));
        const auto b = dash == std::string::npos ? a : parse_int(item.substr(dash + 1));
        if (!a || !b || *a < 1 || *b > 68 || *a > *b) throw UsageError("option --points: expected ibug ids 1..68 as A-B,C,...");
        for (long long k = *a; k <= *b; ++k) keep[static_cast<std::size_t>(k - 1)] = true;
        at = comma + 1;
    }
    return keep;
}

// What landmark-map works with once its options are read: the mesh, the mesh as drawn (with the smooth
// normals the shading uses; the cast rays use `mesh`, which ignores them), the texture, and the renders' frame.
struct MapInputs {
    Mesh mesh, drawn;
    Texture tex;
    const Texture* texp = nullptr;
    MapShade shade = MapShade::lambert;
    int size = 1024;
    double pitch = 0.0, threshold = -0.5;
    Result<Camera> orbit(double yaw) const {
        OrbitSpec o;
        o.yaw = yaw;
        o.pitch = pitch;
        return scene_camera(mesh.positions, std::string(), std::string(), std::make_pair(size, size), o);
    }
    // The render of the template through `cam` that dlib reads (grey 128 background).
    Result<Framebuffer> render_for_detector(const Camera& cam, int threads) const {
        Framebuffer fb(size, size, Rgba8{128, 128, 128, 255});
        if (Status st = draw_for_detector(drawn, shade, texp, cam, threads, fb); !st) return st.error();
        return fb;
    }
};

// Every yaw's render through dlib, each point cast into the mesh: per point the sum of the surface hits and
// their count; the report's "made_from".
Status detect_at_yaws(const MapInputs& mi, const std::string& name, const std::vector<double>& yaws, Context& ctx,
                      std::vector<Camera>& cams, std::vector<glm::dvec3>& sum, std::vector<int>& count, Json& made) {
    for (double yaw : yaws) {
        auto cam = mi.orbit(yaw);
        if (!cam) return cam.error();
        cams.push_back(*cam);
        auto fb = mi.render_for_detector(*cam, ctx.threads);
        if (!fb) return fb.error();
        auto d = detect(fb->color, name + " (render at yaw " + json_number(yaw) + ")", mi.threshold);
        if (!d) return d.error();
        int hits = 0;
        for (std::size_t i = 0; i < d->pts.size() && i < 68; ++i) {
            glm::dvec3 p;
            bool on_hole = false;
            std::optional<RayHit> hit;
            if (!surface_point(mi.mesh, *cam, d->pts[i], p, on_hole, hit)) continue;
            sum[i] = sum[i] + p;
            ++count[i];
            ++hits;
        }
        Json y = Json::object();
        y.set("yaw", Json::number(yaw));
        y.set("faces", Json::number(d->faces));
        y.set("score", Json::number(d->score));
        y.set("points_on_mesh", Json::number(hits));
        made.push(std::move(y));
        ctx.info("yaw " + json_number(yaw) + ": " + std::to_string(d->faces) + " face(s), score " + json_number(d->score) +
                 ", " + std::to_string(hits) + " of 68 points on the mesh");
    }
    return Status::success();
}

// Each point's mean hit snapped along the reference camera's ray onto the surface (over an eye or lip slit:
// the nearest vertex); points of no yaw, or not in `keep`, are left out. The report's "placed".
void place_points(const Mesh& mesh, const Camera& ref, const std::vector<glm::dvec3>& sum, const std::vector<int>& count,
                  const std::vector<bool>& keep, MeshLandmarkMap& map, Json& placed) {
    for (std::size_t i = 0; i < 68; ++i) {
        const std::string name = "ibug_" + std::to_string(i + 1);
        Json pj = Json::object();
        pj.set("name", Json::string(name));
        pj.set("yaws_on_mesh", Json::number(count[i]));
        const glm::dvec3 mean = count[i] ? sum[i] / static_cast<double>(count[i]) : glm::dvec3(0.0);
        double x = 0.0, y = 0.0;
        if (count[i] == 0 || !project_px(ref, mean, x, y)) {
            pj.set("kept", Json::boolean(false));
            placed.push(std::move(pj));
            continue;
        }
        glm::dvec3 at;
        bool on_hole = false;
        std::optional<RayHit> hit;
        int misses = 0;
        const bool ok = surface_point(mesh, ref, glm::dvec2(x, y), at, on_hole, hit, &misses);
        pj.set("ring_misses", Json::number(misses));
        pj.set("over_hole", Json::boolean(on_hole));
        // --points: the ids kept (a mask's jaw points sit on its border, not on a face contour: left out).
        const bool drop = ok && !keep[i];
        pj.set("kept", Json::boolean(ok && !drop));
        placed.push(std::move(pj));
        if (!ok || drop) continue;
        MeshPoint p;
        p.name = name;
        if (on_hole) {
            p.vertex = nearest_vertex(mesh, mean);  // over a hole: the rim vertex nearest the point
        } else {
            p.triangle = hit->triangle;
            p.bary = hit->bary;
        }
        map.points.push_back(p);
    }
}

// --check-yaws: dlib on renders at other yaws against where the new map's points project (report "checks").
Result<Json> check_map(const MapInputs& mi, const std::string& name, const std::vector<double>& yaws,
                       const MeshLandmarkMap& map, Context& ctx) {
    Json checks = Json::array();
    for (double yaw : yaws) {
        auto cam = mi.orbit(yaw);
        if (!cam) return cam.error();
        auto fb = mi.render_for_detector(*cam, ctx.threads);
        if (!fb) return fb.error();
        Json c = Json::object();
        c.set("yaw", Json::number(yaw));
        auto d = detect(fb->color, name + " (check render at yaw " + json_number(yaw) + ")", mi.threshold);
        if (!d) {
            c.set("faces", Json::number(0));
            ctx.info("check yaw " + json_number(yaw) + ": no face");
        } else {
            c.set("faces", Json::number(d->faces));
            c.set("score", Json::number(d->score));
            c.set("box_width_px", Json::number(static_cast<double>(d->box[2] - d->box[0] + 1)));
            Json r = compare_points(d->pts, mi.mesh, map, *cam);
            ctx.info("check yaw " + json_number(yaw) + ": inner 18-68 median " + json_number(r.find("inner_18_68")->find("median_px")->as_number()) +
                     " px, max " + json_number(r.find("inner_18_68")->find("max_px")->as_number()) + " px; jaw median " +
                     json_number(r.find("jaw")->find("median_px")->as_number()) + " px");
            c.set("compare", std::move(r));
        }
        checks.push(std::move(c));
    }
    return checks;
}

int run_landmark_map(Args& args, Context& ctx) {
    const auto tex_path = args.option("--texture");
    const auto out_path = args.option("-o");
    const auto report_path = args.option("--report");
    const auto shade_text = args.option("--shade");
    const auto yaw_text = args.option_or("--yaws", "-10,0,10");
    const auto check_text = args.option_or("--check-yaws", "");
    MapInputs mi;
    mi.pitch = args.option_double("--pitch", -45.0, 45.0).value_or(0.0);
    mi.size = static_cast<int>(args.option_int("--size", 256, 4096).value_or(1024));
    mi.threshold = args.option_double("--threshold", -2.0, 2.0).value_or(-0.5);
    const auto points_text = args.option_or("--points", "1-68");
    auto pos = args.positionals(1, 1);
    mi.shade = tex_path ? MapShade::unlit : MapShade::lambert;
    if (shade_text) {
        if (*shade_text == "unlit") mi.shade = MapShade::unlit;
        else if (*shade_text == "lambert") mi.shade = MapShade::lambert;
        else throw UsageError("option --shade: expected unlit or lambert");
    }
    if (mi.shade == MapShade::unlit && !tex_path)
        throw UsageError("--shade unlit needs --texture T.png (without a texture the template is drawn with --shade lambert)");
    if (!out_path) throw UsageError("give -o MAP.json");
    auto yaws = parse_double_list(yaw_text);
    if (!yaws || yaws->empty()) throw UsageError("option --yaws: expected degrees a,b,c");
    std::vector<double> check_yaws;
    if (!check_text.empty()) {
        auto c = parse_double_list(check_text);
        if (!c || c->empty()) throw UsageError("option --check-yaws: expected degrees a,b,c");
        check_yaws = *c;
    }
    const std::vector<bool> keep = parse_point_ids(points_text);
    auto loaded = load_obj(pos[0]);
    if (!loaded) return report(loaded.error());
    mi.mesh = std::move(*loaded);
    mi.drawn = mi.mesh;
    if (mi.shade == MapShade::lambert) {
        const std::vector<glm::dvec3> n = vertex_normals(mi.mesh);
        mi.drawn.normals.clear();
        for (const glm::dvec3& v : n) mi.drawn.normals.push_back(glm::vec3(static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)));
        for (Triangle& t : mi.drawn.triangles)
            for (int k = 0; k < 3; ++k) t.n[k] = t.p[k];
    }
    if (tex_path) {
        auto img = load_image(*tex_path);
        if (!img) return report(img.error());
        mi.tex = make_texture(img->view());
        mi.texp = &mi.tex;
    }
    // The reference camera: the yaw nearest 0 (first on ties); the averaged points are snapped along its rays.
    std::size_t ref = 0;
    for (std::size_t k = 1; k < yaws->size(); ++k)
        if (std::fabs((*yaws)[k]) < std::fabs((*yaws)[ref])) ref = k;
    std::vector<glm::dvec3> sum(68, glm::dvec3(0.0));
    std::vector<int> count(68, 0);
    std::vector<Camera> cams;
    Json made = Json::array();
    if (Status st = detect_at_yaws(mi, pos[0], *yaws, ctx, cams, sum, count, made); !st) return report(st.error());
    MeshLandmarkMap map;
    map.scheme = "ibug68";
    map.origin = "facetex landmark-map " + base_name(pos[0]) +
                 (tex_path ? " --texture " + base_name(*tex_path) : std::string()) +
                 (mi.shade == MapShade::lambert ? " --shade lambert" : std::string()) + " --yaws " + yaw_text +
                 " --pitch " + json_number(mi.pitch) + " --size " + std::to_string(mi.size) +
                 (points_text != "1-68" ? " --points " + points_text : std::string()) + ": dlib's 68 points on facetex renders (" +
                 (mi.shade == MapShade::lambert ? std::string(tex_path ? "textured, " : "grey, ") + "headlight Lambert"
                                                : std::string("unlit, bilinear")) +
                 "), each cast into the mesh, the hits averaged in 3D "
                 "and snapped along the ray of the yaw nearest 0 (over an eye or lip slit: the nearest vertex)";
    Json placed = Json::array();
    place_points(mi.mesh, cams[ref], sum, count, keep, map, placed);
    auto checks = check_map(mi, pos[0], check_yaws, map, ctx);
    if (!checks) return report(checks.error());
    if (Status s = write_file_atomic(*out_path, mesh_landmarks_to_json(map).dump() + "\n"); !s) return report(s.error());
    if (report_path) {
        Json rep = Json::object();
        rep.set("map", Json::string(*out_path));
        rep.set("points", Json::number(static_cast<double>(map.points.size())));
        rep.set("made_from", std::move(made));
        rep.set("placed", std::move(placed));
        rep.set("checks", std::move(*checks));
        if (Status s = write_file_atomic(*report_path, rep.dump() + "\n"); !s) return report(s.error());
    }
    ctx.info("wrote " + *out_path + ": " + std::to_string(map.points.size()) + " of 68 points");
    return kExitOk;
}

#else

int missing(Args&, Context&) {
    return report(Error("this facetex was built without dlib: install Debian's libdlib-dev and libdlib-data "
                        "(FACETEX_DLIB=1 tools/setup does) and rebuild"));
}
int run_landmarks(Args& a, Context& c) { return missing(a, c); }
int run_landmark_map(Args& a, Context& c) { return missing(a, c); }

#endif

RegisterCommand reg_landmarks({"landmarks", "68 face points per photo with dlib (optional build)",
                     "usage: facetex landmarks PHOTO... -o L.json [--report R.json] [--json] [--threshold T]\n"
                     "       [--min-confidence C] [--pins USER.json] [--compare-map MAP.json --mesh M.obj --cameras C.json]\n\n"
                     "Finds the largest face in each photo (dlib's HOG detector; --threshold, default -0.5, lower\n"
                     "finds faces turned further away) and its 68 iBUG points (dlib's shape_predictor_68_face_landmarks,\n"
                     "trained on iBUG 300-W: non-commercial research use only upstream). Writes a pin file\n"
                     "{\"scheme\": \"ibug68\", \"views\": {STEM: [{\"name\": \"ibug_N\", \"x\", \"y\", \"confidence\"}, ...]}}:\n"
                     "views named by the photo's file stem, x/y continuous pixel coordinates (pixel centres at +0.5),\n"
                     "confidence in [0, 1] from the detection score and how far the point moves when the face box is\n"
                     "shifted or scaled by 4 % (SPEC.md 3.6). --pins USER.json: the user's pins win: per view the\n"
                     "user's points come first as they are, then the detected points the user did not name; views\n"
                     "only the user has are kept. --min-confidence C (0..1, default 0): detected points below C are\n"
                     "left out (dlib misplaces the far side of a face turned 45 degrees; its confidence says so; the\n"
                     "user's pins are always kept; the report counts them: below_min_confidence).\n"
                     "--report: per photo {file, faces, chosen, score, box, spread_px}\n"
                     "(several faces: the largest is taken and \"chosen\" says so). --compare-map: per region (jaw,\n"
                     "brows, nose, eyes, mouth, inner 18-68) the median and largest distance between each point and\n"
                     "where the map's point projects through the photo's camera in C.json (matched by the stem), and\n"
                     "per point dx, dy (detected - projected), in the report. No face: exit 1 naming the photo.\n"
                     "Needs dlib (exit 1 without).\n",
                     run_landmarks});
RegisterCommand reg_map({"landmark-map", "an ibug68 landmark map of a template mesh, from dlib on renders of it",
                         "usage: facetex landmark-map MESH.obj [--texture T.png] [--shade unlit|lambert] -o MAP.json\n"
                         "       [--yaws -10,0,10] [--check-yaws Y,...] [--report R.json] [--points 1-68] [--pitch 0]\n"
                         "       [--size 1024] [--threshold T]\n\n"
                         "Renders the mesh (orbit cameras at each yaw, fov 30, grey background): --shade unlit, the\n"
                         "default with --texture, draws the texture as it is (bilinear); --shade lambert, the default\n"
                         "without one, lights it with a headlight (grey albedo or the texture, ambient 0.25, diffuse\n"
                         "0.75, smooth normals) so a template without a texture still shows a face. Finds the 68 points\n"
                         "in each render (as facetex landmarks), casts each into the mesh, averages the hits in 3D and\n"
                         "snaps the mean along the ray of the yaw nearest 0 (a point over a hole - an eye or lip slit -\n"
                         "is taken on the surface spanning it, and stored as the nearest vertex):\n"
                         "{\"scheme\": \"ibug68\", \"origin\": ..., \"points\": {\"ibug_N\": {\"triangle\", \"bary\"}}}\n"
                         "(SPEC.md 3.6). --check-yaws: dlib on renders at those yaws against the new map's projection,\n"
                         "per region, in the report (--report R.json; also made_from: faces and score per yaw). Check a\n"
                         "map on photos with facetex landmarks --compare-map. --points A-B,C: only those ibug ids go into the\n"
                         "map (a face mask's jaw points lie on its border, not on a contour: --points 18-68); the report's\n"
                         "\"placed\" gives per point the yaws it hit, its ring's misses and whether it was kept. Needs dlib\n"
                         "(exit 1 without).\n",
                         run_landmark_map});

}  // namespace
}  // namespace facetex::cli
