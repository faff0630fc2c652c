// The face core of an ibug68 landmark map (facetex/landmarks.hpp, SPEC.md §3.6): the triangles between and
// around brows, eyes, nose and mouth, in the face's own frame (eyes on x̂, up ŷ, out of the face ẑ), so the
// rule does not depend on how the mesh is placed or scaled. The best-view MRF gives them to one view
// (SPEC.md §6.7): seams then run around the features, never through them.
#include "facetex/landmarks.hpp"

#include "camera_internal.hpp"

#include <algorithm>
#include <cmath>

namespace facetex {

using camera_detail::cross3;
using camera_detail::dot3;
using camera_detail::norm3;

namespace {

using P2 = glm::dvec2;

double cross2(const P2& o, const P2& a, const P2& b) { return ((a.x - o.x) * (b.y - o.y)) - ((a.y - o.y) * (b.x - o.x)); }

// Andrew's monotone chain: counter-clockwise, collinear points dropped; points sorted by (x, y), exact ties
// are the same point (kept once).
std::vector<P2> convex_hull(std::vector<P2> pts) {
    std::sort(pts.begin(), pts.end(), [](const P2& a, const P2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    if (pts.size() < 3) return pts;
    std::vector<P2> h(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
        h[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross2(h[k - 2], h[k - 1], pts[i - 1]) <= 0.0) --k;
        h[k++] = pts[i - 1];
    }
    h.resize(k - 1);
    return h;
}

// Distance from q to the segment [a, b] (binary64; the clamped projection parameter).
double segment_distance(const P2& q, const P2& a, const P2& b) {
    const P2 ab = b - a, aq = q - a;
    const double len2 = (ab.x * ab.x) + (ab.y * ab.y);
    double s = len2 > 0.0 ? ((aq.x * ab.x) + (aq.y * ab.y)) / len2 : 0.0;
    s = std::min(1.0, std::max(0.0, s));
    const P2 d = aq - (s * ab);
    return std::sqrt((d.x * d.x) + (d.y * d.y));
}

// 2 when q is in the counter-clockwise hull h (boundary included), 1 when it is within `margin` of its
// boundary, else 0.
std::uint8_t hull_zone(const std::vector<P2>& h, const P2& q, double margin) {
    bool inside = h.size() >= 3;
    for (std::size_t i = 0; i < h.size() && inside; ++i)
        if (cross2(h[i], h[(i + 1) % h.size()], q) < 0.0) inside = false;
    if (inside) return 2;
    for (std::size_t i = 0; i < h.size(); ++i)
        if (segment_distance(q, h[i], h[(i + 1) % h.size()]) <= margin) return 1;
    return 0;
}

}  // namespace

Result<FaceCore> face_core(const Mesh& mesh, const MeshLandmarkMap& map, const FaceCoreOptions& options) {
    if (map.scheme != "ibug68")
        return Error("face core: the landmark map's scheme is '" + map.scheme + "', expected ibug68");
    std::vector<glm::dvec3> P(69, glm::dvec3(0.0));
    for (int i = 18; i <= 68; ++i) {
        const MeshPoint* p = find_mesh_point(map, "ibug_" + std::to_string(i));
        if (!p)
            return Error("face core: the map has no ibug_" + std::to_string(i) +
                         " (the face core needs ibug_18 ... ibug_68: brows, nose, eyes, mouth)");
        P[static_cast<std::size_t>(i)] = mesh_point_position(mesh, *p);
    }
    auto mean = [&](int a, int b) {
        glm::dvec3 s(0.0);
        for (int i = a; i <= b; ++i) s = s + P[static_cast<std::size_t>(i)];
        return s / static_cast<double>((b - a) + 1);
    };
    const glm::dvec3 er = mean(37, 42), el = mean(43, 48), m = mean(49, 68);
    FaceCore fc;
    fc.origin = (er + el) * 0.5;
    const glm::dvec3 a = el - er;
    fc.iod = norm3(a);
    if (!(fc.iod > 0.0)) return Error("face core: the eye centres coincide");
    fc.x = a / fc.iod;
    const glm::dvec3 w = fc.origin - m;
    const glm::dvec3 wp = w - (dot3(w, fc.x) * fc.x);
    if (!(dot3(wp, wp) > 0.0)) return Error("face core: the mouth is on the line through the eyes");
    fc.y = wp / norm3(wp);
    fc.z = cross3(fc.x, fc.y);
    auto face_coords = [&](const glm::dvec3& p, double& fa, double& fb, double& fd) {
        const glm::dvec3 r = p - fc.origin;
        fa = dot3(r, fc.x) / fc.iod;
        fb = dot3(r, fc.y) / fc.iod;
        fd = dot3(r, fc.z) / fc.iod;
    };
    std::vector<P2> pts;
    double dmin = 0.0;
    for (int i = 18; i <= 68; ++i) {
        double fa, fb, fd;
        face_coords(P[static_cast<std::size_t>(i)], fa, fb, fd);
        pts.push_back(P2(fa, fb));
        dmin = i == 18 ? fd : std::min(dmin, fd);
    }
    const std::vector<P2> hull = convex_hull(std::move(pts));
    fc.in_core.assign(mesh.triangles.size(), 0);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Triangle& tri = mesh.triangles[t];
        const glm::dvec3 c = ((glm::dvec3(mesh.positions[tri.p[0]]) + glm::dvec3(mesh.positions[tri.p[1]])) +
                              glm::dvec3(mesh.positions[tri.p[2]])) / 3.0;
        double fa, fb, fd;
        face_coords(c, fa, fb, fd);
        if (fd >= dmin - options.depth) fc.in_core[t] = hull_zone(hull, P2(fa, fb), options.margin);
        if (fc.in_core[t]) ++fc.triangles;
    }
    return fc;
}

}  // namespace facetex
