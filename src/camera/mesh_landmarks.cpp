// Landmark maps (named points of a template mesh) and rays into a mesh: facetex/landmarks.hpp, SPEC.md §3.6.
#include "facetex/landmarks.hpp"

#include "camera_internal.hpp"

#include <cmath>

namespace facetex {

using camera_detail::cross3;
using camera_detail::dot3;
using camera_detail::json_error;
using camera_detail::json_finite;

namespace {

// A non-negative integer id below 2^32 − 1, else an Error naming `what`.
Result<Index> json_id(const Json& v, const std::string& file, const std::string& what) {
    const double d = v.is_number() ? v.as_number() : -1.0;
    if (!(d >= 0.0 && d < 4294967295.0) || d != std::floor(d))
        return json_error(file, v, what + ": expected a non-negative integer id");
    return static_cast<Index>(d);
}

Result<MeshPoint> mesh_point_from_json(const std::string& name, const Json& p, const std::string& file) {
    const std::string where = "landmark map: point '" + name + "'";
    if (!p.is_object()) return json_error(file, p, where + ": expected {\"vertex\": ID} or {\"triangle\": T, \"bary\": [a, b, c]}");
    MeshPoint mp;
    mp.name = name;
    const Json* bary = nullptr;
    for (const auto& [k, v] : p.members()) {
        if (k == "vertex" || k == "triangle") {
            auto id = json_id(v, file, where + ": " + k);
            if (!id) return id.error();
            (k == "vertex" ? mp.vertex : mp.triangle) = *id;
        } else if (k == "bary") {
            bary = &v;
        } else {
            return json_error(file, v, where + ": unknown member '" + k + "' (expected vertex, or triangle and bary)");
        }
    }
    const bool has_v = mp.vertex != kNoIndex, has_t = mp.triangle != kNoIndex;
    if (has_v == has_t || (has_v && bary) || (has_t && !bary))
        return json_error(file, p, where + ": give either \"vertex\" or \"triangle\" with \"bary\"");
    if (bary) {
        if (!bary->is_array() || bary->size() != 3)
            return json_error(file, *bary, where + ": bary must be an array of three numbers");
        for (std::size_t k = 0; k < 3; ++k) {
            auto w = json_finite((*bary)[k], file, where + ": bary[" + std::to_string(k) + "]");
            if (!w) return w.error();
            mp.bary[k] = *w;
        }
    }
    return mp;
}

}  // namespace

Result<MeshLandmarkMap> mesh_landmarks_from_json(const Json& j, const std::string& file) {
    if (!j.is_object()) return json_error(file, j, "landmark map: expected an object with \"scheme\" and \"points\"");
    MeshLandmarkMap map;
    const Json* points = nullptr;
    bool has_scheme = false;
    for (const auto& [key, v] : j.members()) {
        if (key == "scheme" || key == "origin") {
            if (!v.is_string()) return json_error(file, v, "landmark map: \"" + key + "\" must be a string");
            (key == "scheme" ? map.scheme : map.origin) = v.as_string();
            has_scheme = has_scheme || key == "scheme";
        } else if (key == "points") {
            points = &v;
        } else {
            return json_error(file, v, "landmark map: unknown member '" + key + "' (expected scheme, origin, points)");
        }
    }
    if (!has_scheme) return json_error(file, j, "landmark map: missing \"scheme\"");
    if (!points) return json_error(file, j, "landmark map: missing \"points\"");
    if (!points->is_object()) return json_error(file, *points, "landmark map: \"points\" must be an object");
    for (const auto& [name, p] : points->members()) {
        auto mp = mesh_point_from_json(name, p, file);
        if (!mp) return mp.error();
        map.points.push_back(std::move(*mp));
    }
    return map;
}

Result<MeshLandmarkMap> load_mesh_landmarks(const std::string& path) {
    auto doc = load_json(path);
    if (!doc) return doc.error();
    return mesh_landmarks_from_json(*doc, path);
}

Json mesh_landmarks_to_json(const MeshLandmarkMap& map) {
    Json j = Json::object();
    j.set("scheme", Json::string(map.scheme));
    if (!map.origin.empty()) j.set("origin", Json::string(map.origin));
    Json pts = Json::object();
    for (const MeshPoint& p : map.points) {
        Json o = Json::object();
        if (p.vertex != kNoIndex) {
            o.set("vertex", Json::number(static_cast<double>(p.vertex)));
        } else {
            o.set("triangle", Json::number(static_cast<double>(p.triangle)));
            Json b = Json::array();
            for (double w : p.bary) b.push(Json::number(w));
            o.set("bary", std::move(b));
        }
        pts.set(p.name, std::move(o));
    }
    j.set("points", std::move(pts));
    return j;
}

Status check_mesh_landmarks(const MeshLandmarkMap& map, const Mesh& mesh, const std::string& file) {
    for (const MeshPoint& p : map.points) {
        if (p.vertex != kNoIndex && p.vertex >= mesh.positions.size())
            return Error(file, "landmark map: point '" + p.name + "': vertex " + std::to_string(p.vertex) +
                                   " out of range (the mesh has " + std::to_string(mesh.positions.size()) + " vertices)");
        if (p.triangle != kNoIndex && p.triangle >= mesh.triangles.size())
            return Error(file, "landmark map: point '" + p.name + "': triangle " + std::to_string(p.triangle) +
                                   " out of range (the mesh has " + std::to_string(mesh.triangles.size()) + " triangles)");
    }
    return Status::success();
}

const MeshPoint* find_mesh_point(const MeshLandmarkMap& map, std::string_view name) {
    for (const MeshPoint& p : map.points)
        if (p.name == name) return &p;
    return nullptr;
}

glm::dvec3 mesh_point_position(const Mesh& mesh, const MeshPoint& p) {
    if (p.vertex != kNoIndex) return glm::dvec3(mesh.positions[p.vertex]);
    const Triangle& t = mesh.triangles[p.triangle];
    glm::dvec3 r(0.0);
    for (int k = 0; k < 3; ++k) r = r + (p.bary[static_cast<std::size_t>(k)] * glm::dvec3(mesh.positions[t.p[k]]));
    return r;
}

void camera_pixel_ray(const Camera& cam, double px, double py, glm::dvec3& origin, glm::dvec3& dir) {
    const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.proj) * glm::dmat4(cam.view));
    const double x = ((2.0 * px) / static_cast<double>(cam.width)) - 1.0;
    const double y = 1.0 - ((2.0 * py) / static_cast<double>(cam.height));
    const glm::dvec4 n = inv * glm::dvec4(x, y, -1.0, 1.0), f = inv * glm::dvec4(x, y, 1.0, 1.0);
    origin = glm::dvec3(n) / n.w;
    dir = (glm::dvec3(f) / f.w) - origin;
}

std::optional<RayHit> cast_ray(const Mesh& mesh, const glm::dvec3& origin, const glm::dvec3& dir, bool front_only) {
    std::optional<RayHit> best;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const Triangle& tri = mesh.triangles[i];
        const glm::dvec3 p0(mesh.positions[tri.p[0]]), p1(mesh.positions[tri.p[1]]), p2(mesh.positions[tri.p[2]]);
        const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
        const glm::dvec3 h = cross3(dir, e2);
        const double a = dot3(e1, h);
        if (a == 0.0 || (front_only && !(a > 0.0))) continue;  // parallel (or degenerate), or facing away
        const double f = 1.0 / a;
        const glm::dvec3 s = origin - p0;
        const double u = f * dot3(s, h);
        if (u < 0.0 || u > 1.0) continue;
        const glm::dvec3 q = cross3(s, e1);
        const double v = f * dot3(dir, q);
        if (v < 0.0 || u + v > 1.0) continue;
        const double t = f * dot3(e2, q);
        if (!(t > 0.0)) continue;
        if (!best || t < best->t) best = RayHit{static_cast<Index>(i), t, {{(1.0 - u) - v, u, v}}};
    }
    return best;
}

}  // namespace facetex
