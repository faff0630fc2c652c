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
    if (found.empty()) return Error(file, "no face found (detector threshold " + std::to_string(threshold) + ")");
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

// --compare-map: where the map's points project through the photo's camera, against the detection.
Result<Json> compare_with_map(const Detection& d, const std::string& view, const Mesh& mesh,
                              const MeshLandmarkMap& map, const std::string& cameras, int w, int h) {
    auto cam = scene_camera(mesh.positions, cameras, view, std::make_pair(w, h), OrbitSpec{});
    if (!cam) return cam.error();
    Json out = Json::object(), per_point = Json::array();
    std::vector<double> inner;
    for (const Region& rg : kRegions) {
        std::vector<double> res;
        for (int i = rg.first; i <= rg.last; ++i) {
            const MeshPoint* p = find_mesh_point(map, "ibug_" + std::to_string(i));
            double x, y;
            if (!p || !project_px(*cam, mesh_point_position(mesh, *p), x, y)) continue;
            const glm::dvec2 r = d.pts[static_cast<std::size_t>(i - 1)] - glm::dvec2(x, y);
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
    out.set("points", std::move(per_point));  // detected − projected, pixels
    return out;
}

int run_landmarks(Args& args, Context& ctx) {
    const auto out_path = args.option("-o");
    const auto map_path = args.option("--compare-map");
    const auto mesh_path = args.option("--mesh");
    const auto cameras = args.option("--cameras");
    const double threshold = args.option_double("--threshold", -2.0, 2.0).value_or(-0.5);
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
    Json views = Json::object(), dets = Json::object(), cmp = Json::object();
    for (const std::string& photo : photos) {
        auto img = load_image(photo);
        if (!img) return report(img.error());
        auto d = detect(*img, photo, threshold);
        if (!d) return report(d.error());
        std::string view = base_name(photo);
        if (const auto dot = view.rfind('.'); dot != std::string::npos && dot > 0) view.resize(dot);
        if (views.find(view)) return report(Error(photo, "two photos named '" + view + "'"));
        Json pts = Json::array();
        for (std::size_t i = 0; i < d->pts.size(); ++i) {
            Json p = Json::object();
            p.set("name", Json::string("ibug_" + std::to_string(i + 1)));
            p.set("x", Json::number(d->pts[i].x));
            p.set("y", Json::number(d->pts[i].y));
            p.set("spread_px", Json::number(d->spread[i]));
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
        dets.set(view, std::move(dj));
        if (map_path) {
            auto c = compare_with_map(*d, view, mesh, map, *cameras, img->width, img->height);
            if (!c) return report(c.error());
            cmp.set(view, std::move(*c));
        }
        ctx.info(photo + ": " + std::to_string(d->faces) + " face(s), score " + json_number(d->score));
    }
    Json doc = Json::object();
    doc.set("scheme", Json::string("ibug68"));
    doc.set("detector", Json::string("dlib " + std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION) +
                                     " HOG face detector + shape_predictor_68_face_landmarks"));
    doc.set("views", std::move(views));
    doc.set("detections", std::move(dets));
    if (map_path) doc.set("compare_map", std::move(cmp));
    if (out_path)
        if (Status s = write_file_atomic(*out_path, doc.dump() + "\n"); !s) return report(s.error());
    if (json) out(doc.dump() + "\n");
    return kExitOk;
}

// Where a detected point is on the surface, seen through a camera: the front-facing hit of the ray through
// it — unless that ray passes through a hole (eye and lip slits are holes in many scans; behind them the
// ray meets the inside of the socket): then the point lies on the surface spanning the hole. Measured with
// 8 rays on a ring of 6 pixels around it: when the centre's hit is farther than the ring's median distance
// (mean of the middle two, over the rays that hit) by more than 1 % of it, or misses, the point is taken at
// the ring's median distance along the centre ray. Returns false when neither gives a point.
bool surface_point(const Mesh& mesh, const Camera& cam, const glm::dvec2& px, glm::dvec3& point, bool& on_hole,
                   std::optional<RayHit>& hit) {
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

int run_landmark_map(Args& args, Context& ctx) {
    const auto tex_path = args.option("--texture");
    const auto out_path = args.option("-o");
    const auto yaw_text = args.option_or("--yaws", "-10,0,10");
    const double pitch = args.option_double("--pitch", -45.0, 45.0).value_or(0.0);
    const int size = static_cast<int>(args.option_int("--size", 256, 4096).value_or(1024));
    const double threshold = args.option_double("--threshold", -2.0, 2.0).value_or(-0.5);
    auto pos = args.positionals(1, 1);
    if (!tex_path) throw UsageError("give --texture T.png (the template's own texture: the detector needs a face)");
    if (!out_path) throw UsageError("give -o MAP.json");
    auto yaws = parse_double_list(yaw_text);
    if (!yaws || yaws->empty()) throw UsageError("option --yaws: expected degrees a,b,c");
    auto mesh = load_obj(pos[0]);
    if (!mesh) return report(mesh.error());
    auto img = load_image(*tex_path);
    if (!img) return report(img.error());
    const Texture tex = make_texture(img->view());
    // The reference camera: the yaw nearest 0 (first on ties); the averaged points are snapped along its rays.
    std::size_t ref = 0;
    for (std::size_t k = 1; k < yaws->size(); ++k)
        if (std::fabs((*yaws)[k]) < std::fabs((*yaws)[ref])) ref = k;
    std::vector<glm::dvec3> sum(68, glm::dvec3(0.0));
    std::vector<int> count(68, 0);
    std::vector<Camera> cams;
    for (double yaw : *yaws) {
        OrbitSpec o;
        o.yaw = yaw;
        o.pitch = pitch;
        auto cam = scene_camera(mesh->positions, std::string(), std::string(), std::make_pair(size, size), o);
        if (!cam) return report(cam.error());
        cams.push_back(*cam);
        RenderParams rp;
        rp.view = cam->view;
        rp.proj = cam->proj;
        rp.texture = &tex;
        rp.threads = ctx.threads;
        Framebuffer fb(size, size, Rgba8{128, 128, 128, 255});
        if (Status st = render(*mesh, rp, fb, nullptr); !st) return report(st.error());
        auto d = detect(fb.color, pos[0] + " (render at yaw " + json_number(yaw) + ")", threshold);
        if (!d) return report(d.error());
        for (std::size_t i = 0; i < d->pts.size() && i < 68; ++i) {
            glm::dvec3 p;
            bool on_hole = false;
            std::optional<RayHit> hit;
            if (!surface_point(*mesh, *cam, d->pts[i], p, on_hole, hit)) continue;
            sum[i] = sum[i] + p;
            ++count[i];
        }
        ctx.info("yaw " + json_number(yaw) + ": " + std::to_string(d->faces) + " face(s), score " + json_number(d->score));
    }
    MeshLandmarkMap map;
    map.scheme = "ibug68";
    map.origin = "facetex landmark-map " + base_name(pos[0]) + " --texture " + base_name(*tex_path) + " --yaws " + yaw_text +
                 " --pitch " + json_number(pitch) + " --size " + std::to_string(size) +
                 ": dlib's 68 points on facetex renders (unlit, bilinear), each cast into the mesh, the hits averaged in 3D "
                 "and snapped along the ray of the yaw nearest 0 (over an eye or lip slit: the nearest vertex)";
    for (std::size_t i = 0; i < 68; ++i) {
        if (count[i] == 0) continue;
        const glm::dvec3 mean = sum[i] / static_cast<double>(count[i]);
        double x, y;
        if (!project_px(cams[ref], mean, x, y)) continue;
        glm::dvec3 at;
        bool on_hole = false;
        std::optional<RayHit> hit;
        if (!surface_point(*mesh, cams[ref], glm::dvec2(x, y), at, on_hole, hit)) continue;
        MeshPoint p;
        p.name = "ibug_" + std::to_string(i + 1);
        if (on_hole) {
            p.vertex = nearest_vertex(*mesh, mean);  // over a hole: the rim vertex nearest the point
        } else {
            p.triangle = hit->triangle;
            p.bary = hit->bary;
        }
        map.points.push_back(p);
    }
    if (Status s = write_file_atomic(*out_path, mesh_landmarks_to_json(map).dump() + "\n"); !s) return report(s.error());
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

RegisterCommand reg({"landmarks", "68 face points per photo with dlib (optional build)",
                     "usage: facetex landmarks PHOTO... -o L.json [--json] [--threshold T]\n"
                     "       [--compare-map MAP.json --mesh M.obj --cameras C.json]\n\n"
                     "Finds the largest face in each photo (dlib's HOG detector; --threshold, default -0.5, lower\n"
                     "finds faces turned further away) and its 68 iBUG points (dlib's shape_predictor_68_face_landmarks,\n"
                     "trained on iBUG 300-W: non-commercial research use only upstream). Writes\n"
                     "{\"scheme\": \"ibug68\", \"views\": {STEM: [{\"name\": \"ibug_N\", \"x\", \"y\", \"spread_px\"}, ...]},\n"
                     " \"detections\": {STEM: {faces, chosen, score, box}}}: views named by the photo's file stem,\n"
                     "x/y continuous pixel coordinates (pixel centres at +0.5), spread_px how far the point moves when\n"
                     "the face box is shifted or scaled by 4 % (a confidence: large = unsure; side views move most).\n"
                     "--compare-map: per region (jaw, brows, nose, eyes, mouth, inner 18-68) the median and largest\n"
                     "distance between each point and where the map's point projects through the photo's camera\n"
                     "in C.json (matched by the stem), and per point the offset dx, dy (detected - projected). No face: exit 1 naming the photo. Needs dlib (exit 1 without).\n",
                     run_landmarks});
RegisterCommand reg_map({"landmark-map", "an ibug68 landmark map of a template mesh, from dlib on renders of it",
                         "usage: facetex landmark-map MESH.obj --texture T.png -o MAP.json [--yaws -10,0,10]\n"
                         "       [--pitch 0] [--size 1024] [--threshold T]\n\n"
                         "Renders the textured mesh (unlit, bilinear, orbit cameras at each yaw, fov 30, grey\n"
                         "background), finds the 68 points in each render (as facetex landmarks), casts each into\n"
                         "the mesh, averages the hits in 3D and snaps the mean along the ray of the yaw nearest 0\n"
                         "(a point over a hole - an eye or lip slit - is taken on the surface spanning it, and\n"
                         "stored as the nearest vertex):\n"
                         "{\"scheme\": \"ibug68\", \"origin\": ..., \"points\": {\"ibug_N\": {\"triangle\", \"bary\"}}}\n"
                         "(SPEC.md §3.6). Check a map on photos it was not made from with facetex landmarks\n"
                         "--compare-map. Needs dlib (exit 1 without).\n",
                         run_landmark_map});

}  // namespace
}  // namespace facetex::cli
