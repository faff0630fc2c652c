// Projections: thesis parametrization, landmark camera fit, cylindrical unwrap. Formulas: SPEC.md §3. The
// pinhole camera itself is in pinhole.cpp (facetex/camera.hpp).
//
// Every floating-point expression below is binary64 and written with explicit parentheses in the order it is
// evaluated (builds use -ffp-contract=off, so no FMA contraction). Sums over points/rows run in index order.
#include "facetex/project.hpp"

#include "facetex/detmath.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace facetex {
namespace {

std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

double dot3(const glm::dvec3& a, const glm::dvec3& b) { return ((a.x * b.x) + (a.y * b.y)) + (a.z * b.z); }

double norm3(const glm::dvec3& a) { return std::sqrt(dot3(a, a)); }

glm::dvec3 to_d(const glm::vec3& v) {
    return glm::dvec3(static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z));
}

}  // namespace

// =========================================================================================================
// Thesis parametrization
// =========================================================================================================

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

Result<ThesisResult> thesis_parametrize(const Mesh& mesh, const ThesisParams& q) {
    if (mesh.triangles.empty()) return Error("thesis: the mesh has no triangles");
    const std::size_t nv = mesh.positions.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (mesh.triangles[t].p[k] >= nv)
                return Error("thesis: triangle " + std::to_string(t) + " corner " + std::to_string(k) +
                             ": position index " + std::to_string(mesh.triangles[t].p[k]) +
                             " out of range (mesh has " + std::to_string(nv) + " positions)");
        }
    }
    {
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
    }
    if (!(q.zvp < q.zprp))
        return Error("thesis: zvp (" + fmt(q.zvp) + ") must be less than zprp (" + fmt(q.zprp) + ")");

    // Bounding box of the used vertices (input coordinates, binary64 of the stored floats).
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

    ThesisResult r;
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

    // Step 1: assignment by centroid x.
    r.triangle_part.resize(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Triangle& tr = mesh.triangles[t];
        r.triangle_part[t] = thesis_assign(static_cast<double>(mesh.positions[tr.p[0]].x),
                                           static_cast<double>(mesh.positions[tr.p[1]].x),
                                           static_cast<double>(mesh.positions[tr.p[2]].x), r.face_min, r.face_max);
        r.triangle_count[static_cast<int>(r.triangle_part[t])] += 1;
    }

    std::vector<Index> local(nv, kNoIndex);
    for (int pi = 0; pi < 3; ++pi) {
        const ThesisPart part = static_cast<ThesisPart>(pi);
        ThesisPartMesh& pm = r.parts[pi];
        pm.part = part;
        // Vertex set in increasing mesh order, so local indices do not depend on triangle order.
        std::vector<std::uint8_t> in_part(nv, 0);
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            if (r.triangle_part[t] != part) continue;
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
        if (pm.vertices.empty()) continue;

        // Steps 2-4.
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

        // Step 5.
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
        const ThesisViewMap& m = q.map[pi];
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

Error json_error(const std::string& file, const Json& at, const std::string& msg) {
    return Error(file, at.line, at.column, msg);
}

// A finite number, or an Error naming `what`.
Result<double> json_finite(const Json& v, const std::string& file, const std::string& what) {
    if (!v.is_number() || !std::isfinite(v.as_number())) return json_error(file, v, what + ": expected a finite number");
    return v.as_number();
}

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

// =========================================================================================================
// Linear algebra (fixed order, no pivoting decisions that depend on anything but the values)
// =========================================================================================================

void jacobi_eigen_symmetric(int n, const double* a_in, double* values, double* vectors) {
    assert(n >= 1 && n <= 16);
    double a[16][16];
    double v[16][16];
    double frob = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            a[i][j] = a_in[i * n + j];
            v[i][j] = (i == j) ? 1.0 : 0.0;
            frob = frob + (a[i][j] * a[i][j]);
        }
    // Cyclic sweeps over (p, q), p < q, row by row. Stop when the off-diagonal mass is below 1e-40 of the
    // Frobenius mass (i.e. off-diagonal entries ~1e-20 relative: converged to the last bit) or after 60 sweeps.
    for (int sweep = 0; sweep < 60; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < n; ++p)
            for (int q = p + 1; q < n; ++q) off = off + (a[p][q] * a[p][q]);
        if (!(off > 1e-40 * frob)) break;
        for (int p = 0; p < n; ++p) {
            for (int q = p + 1; q < n; ++q) {
                const double apq = a[p][q];
                if (apq == 0.0) continue;
                const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                double t;
                if (std::fabs(theta) > 1e150) {
                    t = 0.5 / theta;  // theta^2 would overflow; tan of the rotation angle -> 1 / (2 theta)
                } else {
                    t = 1.0 / (std::fabs(theta) + std::sqrt((theta * theta) + 1.0));
                    if (theta < 0.0) t = -t;
                }
                const double c = 1.0 / std::sqrt((t * t) + 1.0);
                const double s = t * c;
                for (int k = 0; k < n; ++k) {  // columns p, q of A P
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = (c * akp) - (s * akq);
                    a[k][q] = (s * akp) + (c * akq);
                }
                for (int k = 0; k < n; ++k) {  // rows p, q of P^T (A P)
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = (c * apk) - (s * aqk);
                    a[q][k] = (s * apk) + (c * aqk);
                }
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for (int k = 0; k < n; ++k) {  // V P
                    const double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = (c * vkp) - (s * vkq);
                    v[k][q] = (s * vkp) + (c * vkq);
                }
            }
        }
    }
    // Ascending order; insertion sort is stable (equal values keep index order).
    int order[16];
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = 1; i < n; ++i) {
        const int o = order[i];
        int j = i;
        while (j > 0 && a[order[j - 1]][order[j - 1]] > a[o][o]) {
            order[j] = order[j - 1];
            --j;
        }
        order[j] = o;
    }
    for (int k = 0; k < n; ++k) {
        values[k] = a[order[k]][order[k]];
        for (int i = 0; i < n; ++i) vectors[k * n + i] = v[i][order[k]];
    }
}

namespace {

// Cholesky solve of the SPD system A x = b (n x n row-major, n <= 16), no pivoting; false when a pivot is not
// positive.
bool cholesky_solve(int n, const double* A, const double* b, double* x) {
    double L[16][16] = {};
    for (int j = 0; j < n; ++j) {
        double d = A[j * n + j];
        for (int k = 0; k < j; ++k) d = d - (L[j][k] * L[j][k]);
        if (!(d > 0.0) || !std::isfinite(d)) return false;
        L[j][j] = std::sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double s = A[i * n + j];
            for (int k = 0; k < j; ++k) s = s - (L[i][k] * L[j][k]);
            L[i][j] = s / L[j][j];
        }
    }
    double y[16];
    for (int i = 0; i < n; ++i) {
        double s = b[i];
        for (int k = 0; k < i; ++k) s = s - (L[i][k] * y[k]);
        y[i] = s / L[i][i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = y[i];
        for (int k = i + 1; k < n; ++k) s = s - (L[k][i] * x[k]);
        x[i] = s / L[i][i];
    }
    return true;
}

double det3(const double m[3][3]) {
    return ((m[0][0] * ((m[1][1] * m[2][2]) - (m[1][2] * m[2][1]))) -
            (m[0][1] * ((m[1][0] * m[2][2]) - (m[1][2] * m[2][0])))) +
           (m[0][2] * ((m[1][0] * m[2][1]) - (m[1][1] * m[2][0])));
}

// Hartley normalisation of k-dimensional points (k = 2 or 3): centroid m, mean distance to it d,
// scale sqrt(k) / d. Returns false when d == 0 (all points coincide).
template <int K>
bool hartley(const std::vector<glm::dvec3>& pts, double* mean, double* scale) {
    const std::size_t n = pts.size();
    for (int k = 0; k < K; ++k) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s = s + pts[i][k];
        mean[k] = s / static_cast<double>(n);
    }
    double dsum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        double r2 = 0.0;
        for (int k = 0; k < K; ++k) {
            const double d = pts[i][k] - mean[k];
            r2 = r2 + (d * d);
        }
        dsum = dsum + std::sqrt(r2);
    }
    const double dmean = dsum / static_cast<double>(n);
    if (!(dmean > 0.0)) return false;
    *scale = std::sqrt(static_cast<double>(K)) / dmean;
    return true;
}

// Eigenvalues (ascending) of the covariance sum(q q^T) / n of normalised points q = s (p - m).
template <int K>
void covariance_eigenvalues(const std::vector<glm::dvec3>& pts, const double* mean, double scale, double* ev) {
    double c[K * K] = {};
    for (const glm::dvec3& p : pts) {
        double q[K];
        for (int k = 0; k < K; ++k) q[k] = scale * (p[k] - mean[k]);
        for (int i = 0; i < K; ++i)
            for (int j = 0; j < K; ++j) c[i * K + j] = c[i * K + j] + (q[i] * q[j]);
    }
    for (int i = 0; i < K * K; ++i) c[i] = c[i] / static_cast<double>(pts.size());
    double vec[K * K];
    jacobi_eigen_symmetric(K, c, ev, vec);
}

constexpr double kDegenerateRatio = 1e-10;

struct LmState {
    double R[3][3];
    double t[3];
    double fx, fy, cx, cy;
};

// Sum of squared residuals; +inf when a point is not in front or a focal length is not positive.
double lm_cost(const LmState& s, const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image) {
    if (!(s.fx > 0.0) || !(s.fy > 0.0)) return std::numeric_limits<double>::infinity();
    PinholeCamera c;
    c.fx = s.fx;
    c.fy = s.fy;
    c.cx = s.cx;
    c.cy = s.cy;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) c.R[i][k] = s.R[i][k];
        c.t[i] = s.t[i];
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < world.size(); ++i) {
        glm::dvec2 px;
        if (!pinhole_project(c, world[i], &px)) return std::numeric_limits<double>::infinity();
        const double dx = px.x - image[i].x;
        const double dy = px.y - image[i].y;
        sum = sum + ((dx * dx) + (dy * dy));
    }
    return sum;
}

PinholeCamera to_camera(const LmState& s, const LandmarkFitOptions& o) {
    PinholeCamera c;
    c.width = o.width;
    c.height = o.height;
    c.fx = s.fx;
    c.fy = s.fy;
    c.cx = s.cx;
    c.cy = s.cy;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) c.R[i][k] = s.R[i][k];
        c.t[i] = s.t[i];
    }
    return c;
}

}  // namespace

Result<LandmarkFit> fit_camera_points(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image,
                                      const LandmarkFitOptions& o) {
    if (world.size() != image.size())
        return Error("landmark fit: 2D and 3D point counts differ (" + std::to_string(image.size()) + " vs " +
                     std::to_string(world.size()) + ")");
    const std::size_t n = world.size();
    if (n < 6) return Error("landmark fit: need at least 6 point correspondences, got " + std::to_string(n));
    if (o.width <= 0 || o.height <= 0)
        return Error("landmark fit: image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " must be positive");
    if (!o.fit_principal_point && o.has_principal_point && (!std::isfinite(o.cx) || !std::isfinite(o.cy)))
        return Error("landmark fit: the fixed principal point is not finite");
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(world[i].x) || !std::isfinite(world[i].y) || !std::isfinite(world[i].z) ||
            !std::isfinite(image[i].x) || !std::isfinite(image[i].y))
            return Error("landmark fit: point " + std::to_string(i) + " is not finite");
    }

    // 1. Normalisation and degeneracy checks.
    double m3[3], s3 = 0.0, m2[3] = {0, 0, 0}, s2 = 0.0;
    std::vector<glm::dvec3> img3(n);
    for (std::size_t i = 0; i < n; ++i) img3[i] = glm::dvec3(image[i].x, image[i].y, 0.0);
    const char* kCollinear3 = "landmark fit: the 3D points are collinear (or coincident); a camera needs points spanning 3D";
    if (!hartley<3>(world, m3, &s3)) return Error(kCollinear3);
    {
        double ev[3];
        covariance_eigenvalues<3>(world, m3, s3, ev);
        if (!(ev[1] > kDegenerateRatio * ev[2])) return Error(kCollinear3);
        if (!(ev[0] > kDegenerateRatio * ev[2]))
            return Error("landmark fit: the 3D points are coplanar; the DLT needs points that are not all in one plane");
    }
    const char* kCollinear2 = "landmark fit: the 2D points are collinear (or coincident)";
    if (!hartley<2>(img3, m2, &s2)) return Error(kCollinear2);
    {
        double ev[2];
        covariance_eigenvalues<2>(img3, m2, s2, ev);
        if (!(ev[0] > kDegenerateRatio * ev[1])) return Error(kCollinear2);
    }

    // 2. DLT on normalised points: A^T A accumulated row by row, point by point.
    double ata[144] = {};
    for (std::size_t i = 0; i < n; ++i) {
        const double X[4] = {s3 * (world[i].x - m3[0]), s3 * (world[i].y - m3[1]), s3 * (world[i].z - m3[2]), 1.0};
        const double u = s2 * (image[i].x - m2[0]);
        const double v = s2 * (image[i].y - m2[1]);
        double row[2][12];
        for (int k = 0; k < 4; ++k) {
            row[0][k] = X[k];
            row[0][4 + k] = 0.0;
            row[0][8 + k] = -(u * X[k]);
            row[1][k] = 0.0;
            row[1][4 + k] = X[k];
            row[1][8 + k] = -(v * X[k]);
        }
        for (int r = 0; r < 2; ++r)
            for (int a = 0; a < 12; ++a)
                for (int b = 0; b < 12; ++b) ata[a * 12 + b] = ata[a * 12 + b] + (row[r][a] * row[r][b]);
    }
    double ev[12], evec[144];
    jacobi_eigen_symmetric(12, ata, ev, evec);
    if (!(ev[1] > 1e-12 * ev[11]))
        return Error("landmark fit: the correspondences do not determine a camera (rank-deficient DLT system)");
    double Pn[3][4];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) Pn[r][k] = evec[r * 4 + k];
    // Denormalise: P = T2^-1 * Pn * T3 with T2^-1 = [[1/s2,0,m2x],[0,1/s2,m2y],[0,0,1]],
    // T3 = [[s3,0,0,-s3 m3x],[0,s3,0,-s3 m3y],[0,0,s3,-s3 m3z],[0,0,0,1]].
    double T2i[3][3] = {{1.0 / s2, 0.0, m2[0]}, {0.0, 1.0 / s2, m2[1]}, {0.0, 0.0, 1.0}};
    double T3[4][4] = {{s3, 0.0, 0.0, -(s3 * m3[0])},
                       {0.0, s3, 0.0, -(s3 * m3[1])},
                       {0.0, 0.0, s3, -(s3 * m3[2])},
                       {0.0, 0.0, 0.0, 1.0}};
    double Q[3][4], P[3][4];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) {
            double s = 0.0;
            for (int j = 0; j < 3; ++j) s = s + (T2i[r][j] * Pn[j][k]);
            Q[r][k] = s;
        }
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) {
            double s = 0.0;
            for (int j = 0; j < 4; ++j) s = s + (Q[r][j] * T3[j][k]);
            P[r][k] = s;
        }

    // RQ decomposition (computer-vision convention: K = [[fx,sk,cx],[0,fy,cy],[0,0,1]], camera looks down +z,
    // y down), by Gram–Schmidt from the third row.
    double M[3][3];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) M[r][k] = P[r][k];
    double dm = det3(M);
    const double rn0 = norm3({M[0][0], M[0][1], M[0][2]}), rn1 = norm3({M[1][0], M[1][1], M[1][2]}),
                 rn2 = norm3({M[2][0], M[2][1], M[2][2]});
    if (!(std::fabs(dm) > 1e-12 * ((rn0 * rn1) * rn2))) return Error("landmark fit: the DLT camera is singular");
    if (dm < 0.0)
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) P[r][k] = -P[r][k];
    const double lam = rn2;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) P[r][k] = P[r][k] / lam;
    const glm::dvec3 p1(P[0][0], P[0][1], P[0][2]), p2(P[1][0], P[1][1], P[1][2]), r3(P[2][0], P[2][1], P[2][2]);
    const double cy0 = dot3(p2, r3);
    const glm::dvec3 p2o = p2 - (cy0 * r3);
    const double fy0 = norm3(p2o);
    const glm::dvec3 r2 = p2o / fy0;
    const double cx0 = dot3(p1, r3);
    const double sk0 = dot3(p1, r2);
    const glm::dvec3 p1o = (p1 - (cx0 * r3)) - (sk0 * r2);
    const double fx0 = norm3(p1o);
    const glm::dvec3 r1 = p1o / fx0;
    const double tz = P[2][3];
    const double ty = (P[1][3] - (cy0 * tz)) / fy0;
    const double tx = ((P[0][3] - (sk0 * ty)) - (cx0 * tz)) / fx0;

    LmState st;
    // OpenGL camera = F * CV camera with F = diag(1, -1, -1).
    for (int k = 0; k < 3; ++k) {
        st.R[0][k] = r1[k];
        st.R[1][k] = -r2[k];
        st.R[2][k] = -r3[k];
    }
    st.t[0] = tx;
    st.t[1] = -ty;
    st.t[2] = -tz;
    if (o.square_pixels) {
        st.fx = (fx0 + fy0) * 0.5;
        st.fy = st.fx;
    } else {
        st.fx = fx0;
        st.fy = fy0;
    }
    if (o.fit_principal_point) {
        st.cx = cx0;
        st.cy = cy0;
    } else if (o.has_principal_point) {
        st.cx = o.cx;
        st.cy = o.cy;
    } else {
        st.cx = static_cast<double>(o.width) * 0.5;
        st.cy = static_cast<double>(o.height) * 0.5;
    }
    {
        std::size_t behind = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double z = (((st.R[2][0] * world[i].x) + (st.R[2][1] * world[i].y)) + (st.R[2][2] * world[i].z)) + st.t[2];
            if (!(z < 0.0)) ++behind;
        }
        if (behind)
            return Error("landmark fit: " + std::to_string(behind) + " of " + std::to_string(n) +
                         " points are behind the fitted camera");
    }
    // The DLT camera with its own principal point and focal lengths (skew dropped), for the report.
    LmState dlt = st;
    dlt.fx = fx0;
    dlt.fy = fy0;
    dlt.cx = cx0;
    dlt.cy = cy0;

    LandmarkFit fit;
    fit.dlt_rms_px = std::sqrt(lm_cost(dlt, world, image) / static_cast<double>(n));

    // 3. Levenberg–Marquardt. Parameters: [w0 w1 w2 | t0 t1 t2 | f (or fx fy) | cx cy (optional)].
    const int nf = o.square_pixels ? 1 : 2;
    const int np = 6 + nf + (o.fit_principal_point ? 2 : 0);
    double cost = lm_cost(st, world, image);
    double lambda = 1e-3;
    int it = 0;
    while (it < o.max_iterations && cost > 0.0 && std::isfinite(cost)) {
        ++it;
        double H[100] = {}, g[10] = {};
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3& p = world[i];
            glm::dvec3 q;
            for (int r = 0; r < 3; ++r) q[r] = ((st.R[r][0] * p.x) + (st.R[r][1] * p.y)) + (st.R[r][2] * p.z);
            const glm::dvec3 X(q.x + st.t[0], q.y + st.t[1], q.z + st.t[2]);
            const double w = -X.z;
            const double res[2] = {(st.cx + ((st.fx * X.x) / w)) - image[i].x,
                                   (st.cy - ((st.fy * X.y) / w)) - image[i].y};
            // d(u, v) / d(X, Y, Z).
            const double du[3] = {st.fx / w, 0.0, (st.fx * X.x) / (w * w)};
            const double dv[3] = {0.0, -(st.fy / w), -((st.fy * X.y) / (w * w))};
            // dX / dw = -[q]x: rows (0, q3, -q2), (-q3, 0, q1), (q2, -q1, 0).
            const double dX[3][3] = {{0.0, q.z, -q.y}, {-q.z, 0.0, q.x}, {q.y, -q.x, 0.0}};
            double J[2][10] = {};
            const double* d[2] = {du, dv};
            for (int r = 0; r < 2; ++r) {
                for (int k = 0; k < 3; ++k)
                    J[r][k] = ((d[r][0] * dX[0][k]) + (d[r][1] * dX[1][k])) + (d[r][2] * dX[2][k]);
                for (int k = 0; k < 3; ++k) J[r][3 + k] = d[r][k];
            }
            if (o.square_pixels) {
                J[0][6] = X.x / w;
                J[1][6] = -(X.y / w);
            } else {
                J[0][6] = X.x / w;
                J[1][7] = -(X.y / w);
            }
            if (o.fit_principal_point) {
                J[0][6 + nf] = 1.0;
                J[1][7 + nf] = 1.0;
            }
            for (int r = 0; r < 2; ++r)
                for (int a = 0; a < np; ++a) {
                    g[a] = g[a] + (J[r][a] * res[r]);
                    for (int b = 0; b < np; ++b) H[a * np + b] = H[a * np + b] + (J[r][a] * J[r][b]);
                }
        }
        double A[100], rhs[10], delta[10];
        for (int a = 0; a < np; ++a) {
            for (int b = 0; b < np; ++b) A[a * np + b] = H[a * np + b];
            A[a * np + a] = H[a * np + a] * (1.0 + lambda);
            rhs[a] = -g[a];
        }
        bool accepted = false;
        double new_cost = std::numeric_limits<double>::infinity();
        LmState cand = st;
        if (cholesky_solve(np, A, rhs, delta)) {
            // Rotation update R <- C(delta_w) R, C the Cayley transform of a = delta_w / 2:
            // C = I + (2 / (1 + |a|^2)) ([a]x + [a]x^2).
            const double ax = delta[0] * 0.5, ay = delta[1] * 0.5, az = delta[2] * 0.5;
            const double K[3][3] = {{0.0, -az, ay}, {az, 0.0, -ax}, {-ay, ax, 0.0}};
            const double k = 2.0 / (1.0 + (((ax * ax) + (ay * ay)) + (az * az)));
            double C[3][3];
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) {
                    const double k2 = ((K[r][0] * K[0][c]) + (K[r][1] * K[1][c])) + (K[r][2] * K[2][c]);
                    C[r][c] = ((r == c) ? 1.0 : 0.0) + (k * (K[r][c] + k2));
                }
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    cand.R[r][c] = ((C[r][0] * st.R[0][c]) + (C[r][1] * st.R[1][c])) + (C[r][2] * st.R[2][c]);
            for (int r = 0; r < 3; ++r) cand.t[r] = st.t[r] + delta[3 + r];
            if (o.square_pixels) {
                cand.fx = st.fx + delta[6];
                cand.fy = cand.fx;
            } else {
                cand.fx = st.fx + delta[6];
                cand.fy = st.fy + delta[7];
            }
            if (o.fit_principal_point) {
                cand.cx = st.cx + delta[6 + nf];
                cand.cy = st.cy + delta[7 + nf];
            }
            new_cost = lm_cost(cand, world, image);
            accepted = new_cost < cost;
        }
        if (accepted) {
            const double decrease = cost - new_cost;
            st = cand;
            cost = new_cost;
            lambda = std::max(lambda * 0.1, 1e-12);
            if (!(decrease > 1e-12 * cost)) break;  // converged: relative decrease below 1e-12
        } else {
            lambda = lambda * 10.0;
            if (lambda > 1e16) break;  // no descent direction left
        }
    }
    fit.camera = to_camera(st, o);
    fit.iterations = it;
    fit.rms_px = std::sqrt(cost / static_cast<double>(n));
    return fit;
}

Result<std::vector<LandmarkView>> landmarks_from_json(const Json& j, const std::string& file) {
    if (!j.is_object()) return json_error(file, j, "landmarks: expected an object with \"views\"");
    const Json* views = nullptr;
    for (const auto& [key, v] : j.members()) {
        if (key == "views") views = &v;
        else return json_error(file, v, "landmarks: unknown member '" + key + "' (expected views)");
    }
    if (!views) return Error(file, j.line, j.column, "landmarks: missing \"views\"");
    if (!views->is_object()) return json_error(file, *views, "landmarks: \"views\" must be an object");
    std::vector<LandmarkView> out;
    for (const auto& [name, arr] : views->members()) {
        if (!arr.is_array()) return json_error(file, arr, "landmarks: view '" + name + "': expected an array of points");
        LandmarkView lv;
        lv.name = name;
        for (std::size_t i = 0; i < arr.size(); ++i) {
            const Json& pt = arr[i];
            const std::string where = "landmarks: view '" + name + "' point " + std::to_string(i);
            if (!pt.is_object()) return json_error(file, pt, where + ": expected {\"vertex\", \"x\", \"y\"}");
            Landmark l;
            bool hv = false, hx = false, hy = false;
            for (const auto& [k, v] : pt.members()) {
                if (k == "vertex") {
                    const double d = v.is_number() ? v.as_number() : -1.0;
                    if (!(d >= 0.0 && d < 4294967295.0) || d != std::floor(d))
                        return json_error(file, v, where + ": vertex must be a non-negative integer id");
                    l.vertex = static_cast<Index>(d);
                    hv = true;
                } else if (k == "x" || k == "y") {
                    auto x = json_finite(v, file, where + ": " + k);
                    if (!x) return x.error();
                    (k == "x" ? l.x : l.y) = *x;
                    (k == "x" ? hx : hy) = true;
                } else {
                    return json_error(file, v, where + ": unknown member '" + k + "' (expected vertex, x, y)");
                }
            }
            if (!hv || !hx || !hy) return json_error(file, pt, where + ": needs vertex, x and y");
            lv.points.push_back(l);
        }
        out.push_back(std::move(lv));
    }
    return out;
}

Result<LandmarkFit> fit_camera_landmarks(const Mesh& mesh, const std::vector<Landmark>& landmarks,
                                         const LandmarkFitOptions& options) {
    std::vector<glm::dvec3> world;
    std::vector<glm::dvec2> image;
    world.reserve(landmarks.size());
    image.reserve(landmarks.size());
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
        const Landmark& l = landmarks[i];
        if (l.vertex >= mesh.positions.size())
            return Error("landmark fit: landmark " + std::to_string(i) + ": vertex id " + std::to_string(l.vertex) +
                         " out of range (mesh has " + std::to_string(mesh.positions.size()) + " vertices)");
        world.push_back(to_d(mesh.positions[l.vertex]));
        image.push_back(glm::dvec2(l.x, l.y));
    }
    return fit_camera_points(world, image, options);
}

// =========================================================================================================
// Cylindrical UV unwrap
// =========================================================================================================

Result<CylindricalUvStats> cylindrical_unwrap(Mesh& mesh, const CylindricalUvParams& params) {
    if (mesh.triangles.empty()) return Error("cylindrical uv: the mesh has no triangles");
    const std::size_t nv = mesh.positions.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (mesh.triangles[t].p[k] >= nv)
                return Error("cylindrical uv: triangle " + std::to_string(t) + " corner " + std::to_string(k) +
                             ": position index " + std::to_string(mesh.triangles[t].p[k]) +
                             " out of range (mesh has " + std::to_string(nv) + " positions)");
    std::vector<std::uint8_t> used(nv, 0);
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) used[t.p[k]] = 1;
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::dvec3 p = to_d(mesh.positions[i]);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return Error("cylindrical uv: vertex " + std::to_string(i) + " is not finite");
        if (!used[i]) continue;
        lo = glm::dvec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
        hi = glm::dvec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    }
    CylindricalUvStats st;
    st.axis_x = params.has_axis ? params.axis_x : ((lo.x + hi.x) * 0.5);
    st.axis_z = params.has_axis ? params.axis_z : ((lo.z + hi.z) * 0.5);
    st.y_min = params.has_y_range ? params.y_min : lo.y;
    st.y_max = params.has_y_range ? params.y_max : hi.y;
    if (!std::isfinite(st.axis_x) || !std::isfinite(st.axis_z) || !std::isfinite(st.y_min) || !std::isfinite(st.y_max))
        return Error("cylindrical uv: parameters are not finite");
    if (!(st.y_max > st.y_min))
        return Error("cylindrical uv: y range [" + fmt(st.y_min) + ", " + fmt(st.y_max) + "] is empty");
    const double two_pi = 2.0 * kPi;
    const double yr = st.y_max - st.y_min;
    std::vector<double> u(nv);
    mesh.texcoords.assign(nv, glm::vec3(0.0f));
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::dvec3 p = to_d(mesh.positions[i]);
        u[i] = 0.5 + (det_atan2(p.x - st.axis_x, p.z - st.axis_z) / two_pi);
        const double v = (p.y - st.y_min) / yr;
        mesh.texcoords[i] = glm::vec3(static_cast<float>(u[i]), static_cast<float>(v), 0.0f);
    }
    // Per triangle, the shortest arc of the circle covering its three u values: with the corners sorted
    // a <= b <= c (stable by corner), the spans are s0 = c - a (no shift), s1 = (a + 1) - b (shift a),
    // s2 = (b + 1) - c (shift a and b); the smallest wins, ties to the lower index.
    std::vector<Index> dup(nv, kNoIndex);
    for (Triangle& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) t.t[k] = t.p[k];
        int ord[3] = {0, 1, 2};
        for (int i = 1; i < 3; ++i)
            for (int j = i; j > 0 && u[t.p[ord[j - 1]]] > u[t.p[ord[j]]]; --j) std::swap(ord[j - 1], ord[j]);
        const double a = u[t.p[ord[0]]], b = u[t.p[ord[1]]], c = u[t.p[ord[2]]];
        const double s0 = c - a, s1 = (a + 1.0) - b, s2 = (b + 1.0) - c;
        int shifted = 0;
        if (s1 < s0 && !(s2 < s1)) shifted = 1;
        else if (s2 < s0 && s2 < s1) shifted = 2;
        if (shifted == 0) continue;
        ++st.seam_triangles;
        for (int r = 0; r < shifted; ++r) {
            const int k = ord[r];
            const Index p = t.p[k];
            if (dup[p] == kNoIndex) {
                dup[p] = static_cast<Index>(mesh.texcoords.size());
                const glm::vec3 base = mesh.texcoords[p];
                mesh.texcoords.push_back(glm::vec3(static_cast<float>(u[p] + 1.0), base.y, 0.0f));
                ++st.duplicated_texcoords;
            }
            t.t[k] = dup[p];
        }
    }
    return st;
}

}  // namespace facetex
