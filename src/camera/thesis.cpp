// The thesis' split-and-project parametrization (facetex/project.hpp, SPEC.md §3.1): the assignment of the
// triangles to three parts, the rotation of the side parts, the perspective projection (3.5), the unit square
// and photo maps, the least-squares view map, the charts atlas and the parameter file.
//
// Every floating-point expression below is binary64 and written with explicit parentheses in the order it is
// evaluated (builds use -ffp-contract=off, so no FMA contraction). Sums over points/rows run in index order.
#include "facetex/project.hpp"

#include "facetex/detmath.hpp"

#include "camera_internal.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

namespace facetex {

using camera_detail::fmt;
using camera_detail::json_error;
using camera_detail::json_finite;
using camera_detail::to_d;

const char* thesis_part_name(ThesisPart part) {
    switch (part) {
        case ThesisPart::Left: return "left";
        case ThesisPart::Middle: return "middle";
        case ThesisPart::Right: return "right";
    }
    return "?";
}

ThesisPart thesis_assign(double x0, double x1, double x2, double face_min, double face_max) {
    const double c = ((x0 + x1) + x2) / 3.0;
    if (c < face_min) return ThesisPart::Left;
    if (c > face_max) return ThesisPart::Right;
    return ThesisPart::Middle;
}

glm::dvec3 thesis_rotate_y(const glm::dvec3& p, double degrees, double center_x, double center_z) {
    const double c = det_cos_deg(degrees);
    const double s = det_sin_deg(degrees);
    const double dx = p.x - center_x;
    const double dz = p.z - center_z;
    return glm::dvec3(center_x + ((dx * c) + (dz * s)), p.y, center_z + ((dz * c) - (dx * s)));
}

bool thesis_perspective(const glm::dvec3& p, const ThesisParams& q, glm::dvec2* out) {
    if (!(p.z < q.zprp)) return false;
    const double d = q.zprp - p.z;            // > 0
    const double a = q.zprp - q.zvp;          // > 0 by the parameter check
    const double b = q.zvp - p.z;
    const double xp = ((p.x * a) / d) + ((q.xprp * b) / d);
    const double yp = ((p.y * a) / d) + ((q.yprp * b) / d);
    *out = glm::dvec2(xp, yp);
    return true;
}

namespace {

// The checks before any arithmetic, in this order: every corner's position index in range, every parameter
// finite (the split planes only when given), zvp < zprp.
Status thesis_check_inputs(const Mesh& mesh, const ThesisParams& q) {
    const std::size_t nv = mesh.positions.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (mesh.triangles[t].p[k] >= nv)
                return Error("thesis: triangle " + std::to_string(t) + " corner " + std::to_string(k) +
                             ": position index " + std::to_string(mesh.triangles[t].p[k]) +
                             " out of range (mesh has " + std::to_string(nv) + " positions)");
        }
    }
    const std::pair<const char*, double> named[] = {
        {"face_min", q.has_face_min ? q.face_min : 0.0}, {"face_max", q.has_face_max ? q.face_max : 0.0},
        {"face_min_fraction", q.face_min_fraction},      {"face_max_fraction", q.face_max_fraction},
        {"degreeL", q.degreeL},                          {"degreeR", q.degreeR},
        {"centerL_x", q.centerL_x},                      {"centerL_z", q.centerL_z},
        {"centerR_x", q.centerR_x},                      {"centerR_z", q.centerR_z},
        {"xprp", q.xprp},                                {"yprp", q.yprp},
        {"zprp", q.zprp},                                {"zvp", q.zvp}};
    for (const auto& [name, v] : named)
        if (!std::isfinite(v)) return Error(std::string("thesis: parameter ") + name + " is not finite");
    for (int i = 0; i < 3; ++i) {
        const ThesisViewMap& m = q.map[i];
        if (!std::isfinite(m.scale_x) || !std::isfinite(m.scale_y) || !std::isfinite(m.offset_x) ||
            !std::isfinite(m.offset_y))
            return Error(std::string("thesis: the view map of the ") + thesis_part_name(static_cast<ThesisPart>(i)) +
                         " part is not finite");
    }
    if (!(q.zvp < q.zprp))
        return Error("thesis: zvp (" + fmt(q.zvp) + ") must be less than zprp (" + fmt(q.zprp) + ")");
    return Status::success();
}

// Bounding box of the vertices the triangles use (input coordinates, binary64 of the stored floats).
struct UsedBounds {
    glm::dvec3 lo, hi;
};
Result<UsedBounds> thesis_used_bounds(const Mesh& mesh) {
    const std::size_t nv = mesh.positions.size();
    std::vector<std::uint8_t> used(nv, 0);
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) used[t.p[k]] = 1;
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < nv; ++i) {
        if (!used[i]) continue;
        const glm::dvec3 p = to_d(mesh.positions[i]);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return Error("thesis: vertex " + std::to_string(i) + " is not finite");
        lo = glm::dvec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
        hi = glm::dvec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    return UsedBounds{lo, hi};
}

// The split planes actually used (given, or xmin + (xmax - xmin) * fraction) and step 2's frame
// p_n = (p - center) / half_extent (the box centre and its largest half extent; identity when not normalising).
// Sets r.face_min, r.face_max, r.center, r.half_extent.
Status thesis_planes_and_frame(const UsedBounds& b, const ThesisParams& q, ThesisResult& r) {
    const glm::dvec3& lo = b.lo;
    const glm::dvec3& hi = b.hi;
    r.face_min = q.has_face_min ? q.face_min : (lo.x + ((hi.x - lo.x) * q.face_min_fraction));
    r.face_max = q.has_face_max ? q.face_max : (lo.x + ((hi.x - lo.x) * q.face_max_fraction));
    if (r.face_min > r.face_max)
        return Error("thesis: face_min (" + fmt(r.face_min) + ") is greater than face_max (" + fmt(r.face_max) + ")");
    if (q.normalize_mesh) {
        r.center = glm::dvec3((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, (lo.z + hi.z) * 0.5);
        r.half_extent = std::max(std::max((hi.x - lo.x) * 0.5, (hi.y - lo.y) * 0.5), (hi.z - lo.z) * 0.5);
        if (!(r.half_extent > 0.0)) return Error("thesis: the mesh is degenerate (all its vertices coincide)");
    } else {
        r.center = glm::dvec3(0.0);
        r.half_extent = 1.0;
    }
    return Status::success();
}

// Step 1: every triangle's part by its centroid x (thesis_assign); sets r.triangle_part and r.triangle_count.
void thesis_assign_triangles(const Mesh& mesh, ThesisResult& r) {
    r.triangle_part.resize(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Triangle& tr = mesh.triangles[t];
        r.triangle_part[t] = thesis_assign(static_cast<double>(mesh.positions[tr.p[0]].x),
                                           static_cast<double>(mesh.positions[tr.p[1]].x),
                                           static_cast<double>(mesh.positions[tr.p[2]].x), r.face_min, r.face_max);
        r.triangle_count[static_cast<int>(r.triangle_part[t])] += 1;
    }
}

// One part's submesh: its triangles (increasing), its vertex set in increasing mesh order (so local indices do
// not depend on triangle order) and its faces in local indices. `local` (one slot per mesh position) is scratch:
// only the slots of this part's vertices are written and read.
void thesis_part_submesh(const Mesh& mesh, const std::vector<ThesisPart>& triangle_part, ThesisPart part,
                         std::vector<Index>& local, ThesisPartMesh& pm) {
    const std::size_t nv = mesh.positions.size();
    pm.part = part;
    std::vector<std::uint8_t> in_part(nv, 0);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (triangle_part[t] != part) continue;
        pm.triangles.push_back(static_cast<Index>(t));
        for (int k = 0; k < 3; ++k) in_part[mesh.triangles[t].p[k]] = 1;
    }
    for (std::size_t i = 0; i < nv; ++i) {
        if (!in_part[i]) continue;
        local[i] = static_cast<Index>(pm.vertices.size());
        pm.vertices.push_back(static_cast<Index>(i));
    }
    for (Index t : pm.triangles) {
        const Triangle& tr = mesh.triangles[t];
        pm.faces.push_back({local[tr.p[0]], local[tr.p[1]], local[tr.p[2]]});
    }
}

// Steps 2-4 for one part's vertices: normalise with r's frame, rotate the side parts about y, project (3.5).
// Fills pm.rotated and pm.planar; error for a vertex at or behind the projection reference point.
Status thesis_project_part(const Mesh& mesh, const ThesisResult& r, const ThesisParams& q, ThesisPartMesh& pm) {
    const ThesisPart part = pm.part;
    pm.rotated.reserve(pm.vertices.size());
    pm.planar.reserve(pm.vertices.size());
    for (Index v : pm.vertices) {
        const glm::dvec3 p = to_d(mesh.positions[v]);
        glm::dvec3 n((p.x - r.center.x) / r.half_extent, (p.y - r.center.y) / r.half_extent,
                     (p.z - r.center.z) / r.half_extent);
        if (part == ThesisPart::Left) n = thesis_rotate_y(n, q.degreeL, q.centerL_x, q.centerL_z);
        if (part == ThesisPart::Right) n = thesis_rotate_y(n, q.degreeR, q.centerR_x, q.centerR_z);
        glm::dvec2 xy;
        if (!thesis_perspective(n, q, &xy))
            return Error("thesis: vertex " + std::to_string(v) + " of the " + thesis_part_name(part) +
                         " part is at or behind the projection reference point (z = " + fmt(n.z) +
                         " >= zprp = " + fmt(q.zprp) + ")");
        pm.rotated.push_back(n);
        pm.planar.push_back(xy);
    }
    return Status::success();
}

// Steps 5-6 for one non-empty part: the planar bounding box, the unit square (aspect kept: one scale s =
// max(w, h), the shorter side centred; else u and v stretched separately), then the photo pixels through the
// part's view map. Fills pm.planar_min/max, pm.unit, pm.pixels; error when the part projects to a point (or, with
// keep_aspect off, to a line).
Status thesis_unit_and_pixels(const ThesisParams& q, ThesisPartMesh& pm) {
    const ThesisPart part = pm.part;
    double mn[2] = {pm.planar[0].x, pm.planar[0].y}, mx[2] = {pm.planar[0].x, pm.planar[0].y};
    for (const glm::dvec2& xy : pm.planar) {
        mn[0] = std::min(mn[0], xy.x);
        mn[1] = std::min(mn[1], xy.y);
        mx[0] = std::max(mx[0], xy.x);
        mx[1] = std::max(mx[1], xy.y);
    }
    for (int k = 0; k < 2; ++k) {
        pm.planar_min[k] = mn[k];
        pm.planar_max[k] = mx[k];
    }
    const double w = mx[0] - mn[0];
    const double h = mx[1] - mn[1];
    const double s = std::max(w, h);
    if (q.keep_aspect ? !(s > 0.0) : !(w > 0.0 && h > 0.0))
        return Error(std::string("thesis: the ") + thesis_part_name(part) + " part projects to " +
                     (s > 0.0 ? "a line (zero width or height; keep_aspect handles that)" : "a single point"));
    const ThesisViewMap& m = q.map[static_cast<int>(part)];
    pm.unit.reserve(pm.planar.size());
    pm.pixels.reserve(pm.planar.size());
    for (const glm::dvec2& xy : pm.planar) {
        glm::dvec2 uv;
        if (q.keep_aspect) {
            uv.x = ((xy.x - mn[0]) + ((s - w) * 0.5)) / s;
            uv.y = ((xy.y - mn[1]) + ((s - h) * 0.5)) / s;
        } else {
            uv.x = (xy.x - mn[0]) / w;
            uv.y = (xy.y - mn[1]) / h;
        }
        pm.unit.push_back(uv);
        // Step 6.
        pm.pixels.push_back(glm::dvec2(m.offset_x + (uv.x * m.scale_x), m.offset_y + ((1.0 - uv.y) * m.scale_y)));
    }
    return Status::success();
}

}  // namespace

// checks -> bounds -> planes and frame -> step 1 -> per part (in part order): submesh, steps 2-4, steps 5-6.
// The first error met in that order is the one returned.
Result<ThesisResult> thesis_parametrize(const Mesh& mesh, const ThesisParams& q) {
    if (mesh.triangles.empty()) return Error("thesis: the mesh has no triangles");
    if (Status st = thesis_check_inputs(mesh, q); !st) return st.error();
    auto bounds = thesis_used_bounds(mesh);
    if (!bounds) return bounds.error();
    ThesisResult r;
    if (Status st = thesis_planes_and_frame(*bounds, q, r); !st) return st.error();
    thesis_assign_triangles(mesh, r);
    std::vector<Index> local(mesh.positions.size(), kNoIndex);
    for (int pi = 0; pi < 3; ++pi) {
        ThesisPartMesh& pm = r.parts[pi];
        thesis_part_submesh(mesh, r.triangle_part, static_cast<ThesisPart>(pi), local, pm);
        if (pm.vertices.empty()) continue;
        if (Status st = thesis_project_part(mesh, r, q, pm); !st) return st.error();
        if (Status st = thesis_unit_and_pixels(q, pm); !st) return st.error();
    }
    return r;
}

Result<ThesisViewMap> thesis_fit_view_map(const std::vector<glm::dvec2>& unit, const std::vector<glm::dvec2>& pixels) {
    if (unit.size() != pixels.size())
        return Error("thesis view map: point counts differ (" + std::to_string(unit.size()) + " vs " +
                     std::to_string(pixels.size()) + ")");
    const std::size_t n = unit.size();
    if (n < 2) return Error("thesis view map: need at least 2 points, got " + std::to_string(n));
    // One axis: scale = sum((a - ma)(b - mb)) / sum((a - ma)^2), offset = mb - scale * ma.
    auto fit = [&](bool y_axis, double* scale, double* offset) {
        double sa = 0.0, sb = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            sa = sa + (y_axis ? (1.0 - unit[i].y) : unit[i].x);
            sb = sb + (y_axis ? pixels[i].y : pixels[i].x);
        }
        const double ma = sa / static_cast<double>(n), mb = sb / static_cast<double>(n);
        double cab = 0.0, caa = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double da = (y_axis ? (1.0 - unit[i].y) : unit[i].x) - ma;
            const double db = (y_axis ? pixels[i].y : pixels[i].x) - mb;
            cab = cab + (da * db);
            caa = caa + (da * da);
        }
        if (!(caa > 0.0)) return false;
        *scale = cab / caa;
        *offset = mb - (*scale * ma);
        return std::isfinite(*scale) && std::isfinite(*offset);
    };
    ThesisViewMap m;
    if (!fit(false, &m.scale_x, &m.offset_x)) return Error("thesis view map: all points have the same u (or are not finite)");
    if (!fit(true, &m.scale_y, &m.offset_y)) return Error("thesis view map: all points have the same v (or are not finite)");
    return m;
}

void thesis_chart_uvs(const ThesisResult& r, Mesh& mesh, double margin) {
    assert(margin >= 0.0 && margin < 0.25);
    assert(r.triangle_part.size() == mesh.triangles.size());
    const double span = 0.5 - (2.0 * margin);
    const double cell_u[3] = {0.0, 0.5, 0.0};
    const double cell_v[3] = {0.5, 0.5, 0.0};
    mesh.texcoords.clear();
    for (int pi = 0; pi < 3; ++pi) {
        const ThesisPartMesh& pm = r.parts[pi];
        const Index base = static_cast<Index>(mesh.texcoords.size());
        for (const glm::dvec2& uv : pm.unit)
            mesh.texcoords.push_back(glm::vec3(static_cast<float>(cell_u[pi] + (margin + (uv.x * span))),
                                               static_cast<float>(cell_v[pi] + (margin + (uv.y * span))), 0.0f));
        for (std::size_t f = 0; f < pm.triangles.size(); ++f) {
            Triangle& t = mesh.triangles[pm.triangles[f]];
            for (int k = 0; k < 3; ++k) t.t[k] = base + pm.faces[f][k];
        }
    }
}

namespace {

// [a, b] of finite numbers.
Status json_pair(const Json& v, const std::string& file, const std::string& what, double* a, double* b) {
    if (!v.is_array() || v.size() != 2) return json_error(file, v, what + ": expected an array of 2 numbers");
    auto x = json_finite(v[0], file, what + "[0]");
    if (!x) return x.error();
    auto y = json_finite(v[1], file, what + "[1]");
    if (!y) return y.error();
    *a = *x;
    *b = *y;
    return Status::success();
}

}  // namespace

Result<ThesisParams> thesis_params_from_json(const Json& j, const std::string& file, const ThesisParams& defaults) {
    if (!j.is_object()) return json_error(file, j, "thesis parameters: expected an object");
    ThesisParams p = defaults;
    struct Num {
        const char* key;
        double* dst;
        bool* has;
    };
    const Num nums[] = {{"face_min", &p.face_min, &p.has_face_min}, {"face_max", &p.face_max, &p.has_face_max},
                        {"face_min_fraction", &p.face_min_fraction, nullptr},
                        {"face_max_fraction", &p.face_max_fraction, nullptr},
                        {"degreeL", &p.degreeL, nullptr}, {"degreeR", &p.degreeR, nullptr},
                        {"xprp", &p.xprp, nullptr}, {"yprp", &p.yprp, nullptr}, {"zprp", &p.zprp, nullptr},
                        {"zvp", &p.zvp, nullptr}};
    for (const auto& [key, v] : j.members()) {
        bool done = false;
        for (const Num& n : nums) {
            if (key != n.key) continue;
            auto x = json_finite(v, file, key);
            if (!x) return x.error();
            *n.dst = *x;
            if (n.has) *n.has = true;
            done = true;
        }
        if (done) continue;
        if (key == "normalize_mesh" || key == "keep_aspect") {
            if (!v.is_bool()) return json_error(file, v, key + ": expected true or false");
            (key == "normalize_mesh" ? p.normalize_mesh : p.keep_aspect) = v.as_bool();
        } else if (key == "centerL" || key == "centerR") {
            const bool l = key == "centerL";
            if (auto st = json_pair(v, file, key, l ? &p.centerL_x : &p.centerR_x, l ? &p.centerL_z : &p.centerR_z); !st)
                return st.error();
        } else if (key == "method") {
            if (!v.is_string() || v.as_string() != "thesis")
                return json_error(file, v, "method: expected \"thesis\" in a thesis parameter file");
        } else if (key == "views") {
            if (!v.is_object()) return json_error(file, v, "views: expected an object with left/front/right");
            for (const auto& [name, vv] : v.members()) {
                int part = -1;
                if (name == "left") part = 0;
                else if (name == "front") part = 1;
                else if (name == "right") part = 2;
                if (part < 0) return json_error(file, vv, "views: unknown view '" + name + "' (expected left, front or right)");
                if (!vv.is_object()) return json_error(file, vv, "views." + name + ": expected an object");
                ThesisViewMap& m = p.map[part];
                for (const auto& [k2, x] : vv.members()) {
                    Status st;
                    if (k2 == "scale") st = json_pair(x, file, "views." + name + ".scale", &m.scale_x, &m.scale_y);
                    else if (k2 == "offset") st = json_pair(x, file, "views." + name + ".offset", &m.offset_x, &m.offset_y);
                    else return json_error(file, x, "views." + name + ": unknown member '" + k2 + "' (expected scale, offset)");
                    if (!st) return st.error();
                }
            }
        } else {
            return json_error(file, v, "thesis parameters: unknown member '" + key + "'");
        }
    }
    return p;
}

}  // namespace facetex
