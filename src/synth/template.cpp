// Template test data (facetex/synth.hpp, SPEC.md §6.14): the anchors, the deformation field, the template
// mesh and its pin vertices. binary64 throughout, every sum in the order written (no FMA: the build has
// -ffp-contract=off), only +, −, ·, / and sqrt: the same bytes everywhere.
#include "facetex/head.hpp"
#include "facetex/synth.hpp"

#include <cmath>
#include <string>

namespace facetex {

namespace {

double dot(const glm::dvec3& a, const glm::dvec3& b) { return ((a.x * b.x) + (a.y * b.y)) + (a.z * b.z); }
double length(const glm::dvec3& a) { return std::sqrt(dot(a, a)); }
glm::dvec3 cross(const glm::dvec3& a, const glm::dvec3& b) {
    return glm::dvec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
}

// Wendland's C2 bump ψ(r) = (1 − r)^4·(4r + 1) for 0 <= r < 1, else 0: ψ(0) = 1, ψ'(0) = ψ(1) = ψ'(1) = 0,
// max |ψ'| = 20·(1/4)·(3/4)^3 ≈ 2.11 (at r = 1/4).
double wendland(double r) {
    if (!(r < 1.0)) return 0.0;
    const double u = 1.0 - r, u2 = u * u;
    return (u2 * u2) * ((4.0 * r) + 1.0);
}

glm::dvec3 mean_points(const Mesh& mesh, const MeshLandmarkMap& map, int first, int last) {
    glm::dvec3 s(0.0);
    for (int i = first; i <= last; ++i) s = s + mesh_point_position(mesh, *find_mesh_point(map, "ibug_" + std::to_string(i)));
    const double n = static_cast<double>(last - first + 1);
    return glm::dvec3(s.x / n, s.y / n, s.z / n);
}

void box_of(const Mesh& mesh, glm::dvec3& lo, glm::dvec3& hi) {
    lo = glm::dvec3(mesh.positions.empty() ? 0.0 : static_cast<double>(mesh.positions[0].x),
                    mesh.positions.empty() ? 0.0 : static_cast<double>(mesh.positions[0].y),
                    mesh.positions.empty() ? 0.0 : static_cast<double>(mesh.positions[0].z));
    hi = lo;
    for (const glm::vec3& p : mesh.positions)
        for (int k = 0; k < 3; ++k) {
            const double v = static_cast<double>(p[k]);
            if (v < lo[k]) lo[k] = v;
            if (v > hi[k]) hi[k] = v;
        }
}

}  // namespace

std::string check_face_anchors(const FaceAnchors& a, const Mesh& mesh) {
    const glm::dvec3 d = a.eye_l - a.eye_r;
    if (!(length(d) > 0.0)) return "template anchors: the eye centres coincide";
    const double oy = (a.eye_r.y + a.eye_l.y) * 0.5;
    if (!(a.mouth.y < oy)) return "template anchors: the mouth is not below the eyes";
    if (!(a.chin.y < a.mouth.y)) return "template anchors: the chin is not below the mouth";
    if (!(length(a.nose_tip - a.nose_root) > 0.0)) return "template anchors: the nose tip coincides with its root";
    glm::dvec3 lo, hi;
    box_of(mesh, lo, hi);
    if (!(a.brow_y < hi.y)) return "template anchors: the brows are not below the top of the head";
    return "";
}

Result<FaceAnchors> face_anchors_from_map(const Mesh& mesh, const MeshLandmarkMap& map) {
    if (map.scheme != "ibug68")
        return Error("template anchors: the landmark map's scheme is '" + map.scheme + "', expected ibug68");
    for (int i = 9; i <= 68; i = i == 9 ? 18 : i + 1)
        if (!find_mesh_point(map, "ibug_" + std::to_string(i)))
            return Error("template anchors: the map has no ibug_" + std::to_string(i) +
                         " (the template needs ibug_9 and ibug_18 … ibug_68)");
    FaceAnchors a;
    a.eye_r = mean_points(mesh, map, 37, 42);
    a.eye_l = mean_points(mesh, map, 43, 48);
    a.nose_root = mesh_point_position(mesh, *find_mesh_point(map, "ibug_28"));
    a.nose_tip = mesh_point_position(mesh, *find_mesh_point(map, "ibug_31"));
    a.mouth = mean_points(mesh, map, 49, 68);
    a.chin = mesh_point_position(mesh, *find_mesh_point(map, "ibug_9"));
    a.brow_y = mean_points(mesh, map, 18, 27).y;
    const std::string bad = check_face_anchors(a, mesh);
    if (!bad.empty()) return Error(bad);
    return a;
}

FaceAnchors procedural_head_anchors() {
    // The construction's angles (head.cpp): eye sockets and painted eyes at θ = ±17°, φ = 87°; the nose bump's
    // tip at φ = 106°; the mouth groove at φ = 119°; the chin bump at φ = 134°; the brow ridge at φ = 76°.
    FaceAnchors a;
    a.eye_r = procedural_head_point(-17.0, 87.0);
    a.eye_l = procedural_head_point(17.0, 87.0);
    a.nose_root = procedural_head_point(0.0, 87.0);
    a.nose_tip = procedural_head_point(0.0, 106.0);
    a.mouth = procedural_head_point(0.0, 119.0);
    a.chin = procedural_head_point(0.0, 134.0);
    a.brow_y = procedural_head_point(0.0, 76.0).y;
    return a;
}

glm::dvec3 template_deform_point(const glm::dvec3& p, const FaceAnchors& a, const glm::dvec3& lo,
                                 const glm::dvec3& hi, double S, const TemplateDeformMagnitudes& m) {
    const glm::dvec3 o((a.eye_r.x + a.eye_l.x) * 0.5, (a.eye_r.y + a.eye_l.y) * 0.5, (a.eye_r.z + a.eye_l.z) * 0.5);
    const double iod = length(a.eye_l - a.eye_r);
    glm::dvec3 d(0.0);
    // 1. Jaw width: x about o.x times 1 + S·jaw_width from the mouth down to the chin, h = 1; fading to 0 with
    //    smoothstep h = t²(3 − 2t) up to the eyes, t = (o.y − y)/(o.y − mouth.y), and as far below the chin
    //    (the neck, a bust's shoulders stay), t = (y − (chin.y − L))/L, L = o.y − mouth.y.
    {
        const double L = o.y - a.mouth.y, bottom = a.chin.y - L;
        double h = 0.0;
        if (p.y <= a.mouth.y && p.y >= a.chin.y) h = 1.0;
        else if (p.y > a.mouth.y && p.y < o.y) {
            const double t = (o.y - p.y) / L;
            h = (t * t) * (3.0 - (2.0 * t));
        } else if (p.y < a.chin.y && p.y > bottom) {
            const double t = (p.y - bottom) / L;
            h = (t * t) * (3.0 - (2.0 * t));
        }
        d.x = d.x + (((S * m.jaw_width) * (p.x - o.x)) * h);
    }
    // 2. Eye distance: each eye's neighbourhood (radius 0.45·iod) moved along x by S·eye_distance·(e.x − o.x)
    //    times ψ(|p − e|/R): the eye centres move apart by S·eye_distance of their x separation.
    {
        const double R = 0.45 * iod;
        for (const glm::dvec3& e : {a.eye_r, a.eye_l}) {
            const double w = wendland(length(p - e) / R);
            d.x = d.x + (((S * m.eye_distance) * (e.x - o.x)) * w);
        }
    }
    // 3. Nose length: the nose's neighbourhood (radius |tip − root| about the tip, so the root stays) moved by
    //    S·nose_length·(tip − root)·ψ(|p − tip|/R).
    {
        const glm::dvec3 v = a.nose_tip - a.nose_root;
        const double w = wendland(length(p - a.nose_tip) / length(v));
        const double k = S * m.nose_length;
        d.x = d.x + ((k * v.x) * w);
        d.y = d.y + ((k * v.y) * w);
        d.z = d.z + ((k * v.z) * w);
    }
    // 4. Skull height: above the brow line y up by S·skull_height·H·q(t), H = top − brow_y,
    //    t = (y − brow_y)/H, q = 0 (t <= 0), t² (t <= 1), 2t − 1 (t > 1): C1, monotone, the top moves by
    //    S·skull_height·H.
    {
        const double H = hi.y - a.brow_y;
        const double t = (p.y - a.brow_y) / H;
        const double q = t <= 0.0 ? 0.0 : (t <= 1.0 ? t * t : (2.0 * t) - 1.0);
        d.y = d.y + (((S * m.skull_height) * H) * q);
    }
    // 5. Overall scale about the box centre c: p' = q + (S·(scale − 1))·(q − c), q = p + d.
    const glm::dvec3 c((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, (lo.z + hi.z) * 0.5);
    const double s1 = S * (m.scale - 1.0);
    const glm::dvec3 q(p.x + d.x, p.y + d.y, p.z + d.z);
    return glm::dvec3(q.x + (s1 * (q.x - c.x)), q.y + (s1 * (q.y - c.y)), q.z + (s1 * (q.z - c.z)));
}

Mesh deform_template(const Mesh& mesh, const FaceAnchors& a, double S, const TemplateDeformMagnitudes& m) {
    Mesh t = mesh;
    if (S == 0.0) return t;
    glm::dvec3 lo, hi;
    box_of(mesh, lo, hi);
    for (std::size_t i = 0; i < mesh.positions.size(); ++i)
        t.positions[i] = glm::vec3(template_deform_point(glm::dvec3(mesh.positions[i]), a, lo, hi, S, m));
    bool own = !t.normals.empty();
    for (const Triangle& tr : t.triangles)
        for (int k = 0; k < 3; ++k)
            if (tr.n[k] == kNoIndex || tr.n[k] >= t.normals.size()) own = false;
    if (own) {
        std::vector<glm::dvec3> acc(t.normals.size(), glm::dvec3(0.0));
        for (const Triangle& tr : t.triangles) {
            const glm::dvec3 p0(t.positions[tr.p[0]]), p1(t.positions[tr.p[1]]), p2(t.positions[tr.p[2]]);
            const glm::dvec3 n = cross(p1 - p0, p2 - p0);
            for (int k = 0; k < 3; ++k) acc[tr.n[k]] = acc[tr.n[k]] + n;
        }
        for (std::size_t i = 0; i < acc.size(); ++i) {
            const double len = length(acc[i]);
            t.normals[i] = len > 0.0 ? glm::vec3(acc[i] / len) : glm::vec3(0.0f, 1.0f, 0.0f);
        }
    }
    return t;
}

std::vector<Index> template_pin_vertices(const Mesh& mesh, const FaceAnchors& a) {
    glm::dvec3 lo, hi;
    box_of(mesh, lo, hi);
    const double ox = (a.eye_r.x + a.eye_l.x) * 0.5, oy = (a.eye_r.y + a.eye_l.y) * 0.5;
    const double iod = length(a.eye_l - a.eye_r);
    const double z0 = hi.z + 1.0, depth = (hi.z - lo.z) + 2.0;
    std::vector<Index> out;
    std::vector<std::uint8_t> taken(mesh.positions.size(), 0);
    for (int j = 0; j <= 13; ++j)
        for (int i = 0; i <= 12; ++i) {
            const double ga = static_cast<double>(i - 6) / 4.0, gb = 1.0 - (static_cast<double>(j) / 4.0);
            const glm::dvec3 origin(ox + (ga * iod), oy + (gb * iod), z0);
            const auto hit = cast_ray(mesh, origin, glm::dvec3(0.0, 0.0, -depth), true);
            if (!hit) continue;
            int best = 0;
            for (int k = 1; k < 3; ++k)
                if (hit->bary[static_cast<std::size_t>(k)] > hit->bary[static_cast<std::size_t>(best)]) best = k;
            const Index v = mesh.triangles[hit->triangle].p[best];
            if (taken[v]) continue;
            taken[v] = 1;
            out.push_back(v);
        }
    return out;
}

}  // namespace facetex
