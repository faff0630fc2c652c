// Wavefront OBJ/MTL writer and mesh comparison (facetex/obj.hpp, SPEC.md section 1.7).
//
// Round trip: parse(encode(mesh)) == mesh. Floats are written with std::to_chars (shortest text that reads back
// to the same float). Polygons are rebuilt from their triangles by undoing the triangulation (every triangle is
// (prev, ear, next) of the ring at the time it was cut, the last one the final 3-ring) and written as one 'f'
// when re-triangulating the rebuilt ring gives the same triangles; otherwise each triangle is written alone.
#include "facetex/charconv.hpp"
#include "facetex/obj.hpp"

#include "facetex/io.hpp"
#include "facetex/path.hpp"

#include "obj_internal.hpp"

#include <charconv>
#include <cstring>
#include <functional>

namespace facetex {

namespace {

void put_float(std::string& s, float f) {
    char buf[40];
    auto r = facetex::real_to_chars(buf, buf + sizeof buf, f);
    s.append(buf, r.ptr);
}

void put_uint(std::string& s, std::uint64_t v) {
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
}

void put_vec(std::string& s, const char* kw, const float* v, int n) {
    s += kw;
    for (int i = 0; i < n; ++i) {
        s += ' ';
        put_float(s, v[i]);
    }
}

struct CornerKey {
    Index p, t, n;
    bool operator==(const CornerKey& o) const { return p == o.p && t == o.t && n == o.n; }
};

inline CornerKey corner(const Triangle& t, int j) { return CornerKey{t.p[j], t.t[j], t.n[j]}; }

void put_corner(std::string& s, const CornerKey& k) {
    put_uint(s, std::uint64_t(k.p) + 1);
    if (k.t != kNoIndex || k.n != kNoIndex) {
        s += '/';
        if (k.t != kNoIndex) put_uint(s, std::uint64_t(k.t) + 1);
        if (k.n != kNoIndex) {
            s += '/';
            put_uint(s, std::uint64_t(k.n) + 1);
        }
    }
}

// A name ending in '\' would read back as a continuation; a following comment token keeps it intact.
inline std::string name_text(const std::string& n) { return !n.empty() && n.back() == '\\' ? n + " #" : n; }

inline std::uint32_t bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

}  // namespace

namespace {

// The rotation of `ring` whose triangulation gives exactly tris[0..k-1]; empty when none does.
// Rotations starting at the first triangle's first corner are tried first (always right for fans).
std::vector<CornerKey> matching_rotation(const Mesh& m, const Triangle* tris, std::size_t k,
                                         const std::vector<CornerKey>& ring) {
    const std::size_t n = ring.size();
    std::vector<glm::vec3> pos(n);
    std::vector<int> out, rem;
    std::vector<obj_detail::P2> pts;
    std::vector<CornerKey> rot(n);
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t r = 0; r < n; ++r) {
            const bool starts = ring[r] == corner(tris[0], 0);
            if (starts != (pass == 0)) continue;
            for (std::size_t i = 0; i < n; ++i) {
                rot[i] = ring[(r + i) % n];
                pos[i] = m.positions[rot[i].p];
            }
            obj_detail::triangulate(pos.data(), static_cast<int>(n), out, pts, rem);
            bool same = out.size() == 3 * k;
            for (std::size_t i = 0; i < k && same; ++i)
                for (int j = 0; j < 3 && same; ++j)
                    same = rot[static_cast<std::size_t>(out[3 * i + static_cast<std::size_t>(j)])] == corner(tris[i], j);
            if (same) return rot;
        }
    }
    return {};
}

// Rebuilds the ring of the polygon whose triangles are tris[0..k-1]; empty when the triangles are not the
// output of the triangulator for any rotation of a ring. Each ear (a, e, b), last first, puts e back between
// an adjacent a, b of the ring: one place when no corner repeats, so a single pass (any polygon size). A
// polygon with repeated corners can offer several places; when the single pass (first place each time)
// fails, small polygons (≤ kMaxSearchTriangles triangles, so the recursion stays shallow) try them all in
// ring order, depth first, up to kMaxRings complete rings. A polygon not rebuilt is written as separate
// triangles, which keeps the geometry but not the polygon id.
std::vector<CornerKey> rebuild_ring(const Mesh& m, const Triangle* tris, std::size_t k) {
    constexpr std::size_t kMaxSearchTriangles = 256;
    constexpr int kMaxRings = 256;
    const std::vector<CornerKey> start = {corner(tris[k - 1], 0), corner(tris[k - 1], 1), corner(tris[k - 1], 2)};
    std::vector<CornerKey> ring = start;
    bool placed = true;
    for (std::size_t i = k - 1; i-- > 0 && placed;) {
        const CornerKey a = corner(tris[i], 0), e = corner(tris[i], 1), b = corner(tris[i], 2);
        placed = false;
        for (std::size_t j = 0; j < ring.size() && !placed; ++j)
            if (ring[j] == a && ring[(j + 1) % ring.size()] == b) {
                ring.insert(ring.begin() + static_cast<std::ptrdiff_t>(j + 1), e);
                placed = true;
            }
    }
    std::vector<CornerKey> found;
    if (placed) found = matching_rotation(m, tris, k, ring);
    if (!found.empty() || k > kMaxSearchTriangles) return found;
    ring = start;
    int rings_left = kMaxRings;
    // place(i): put back the ears of tris[0..i-1], then check the finished ring.
    std::function<bool(std::size_t)> place = [&](std::size_t i) -> bool {
        if (i == 0) {
            found = matching_rotation(m, tris, k, ring);
            return !found.empty() || --rings_left <= 0;
        }
        const CornerKey a = corner(tris[i - 1], 0), e = corner(tris[i - 1], 1), b = corner(tris[i - 1], 2);
        for (std::size_t j = 0; j < ring.size(); ++j) {
            if (!(ring[j] == a && ring[(j + 1) % ring.size()] == b)) continue;
            ring.insert(ring.begin() + static_cast<std::ptrdiff_t>(j + 1), e);
            if (place(i - 1)) return true;
            ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(j + 1));
        }
        return false;
    };
    place(k - 1);
    return found;
}

struct StateWriter {
    const Mesh& m;
    std::string& s;
    std::string default_mtl;
    bool first = true;
    std::int32_t obj = 0, grp = 0, mtl = 0;
    std::uint32_t smooth = 0;

    void set(std::int32_t o, std::int32_t g, std::int32_t mt, const std::uint32_t* sm) {
        if (first || o != obj) {
            s += o < 0 ? std::string("o\n") : "o " + name_text(m.objects[static_cast<std::size_t>(o)]) + "\n";
            obj = o;
        }
        if (first || g != grp) {
            s += g < 0 ? std::string("g\n") : "g " + name_text(m.groups[static_cast<std::size_t>(g)]) + "\n";
            grp = g;
        }
        if ((first && mt >= 0) || (!first && mt != mtl)) {
            s += "usemtl " + name_text(mt < 0 ? default_mtl : m.materials[static_cast<std::size_t>(mt)].name) + "\n";
        }
        mtl = mt;
        if (sm && (first || *sm != smooth)) {
            if (*sm == 0) s += "s off\n";
            else {
                s += "s ";
                put_uint(s, *sm);
                s += '\n';
            }
            smooth = *sm;
        }
        first = false;
    }
};

}  // namespace

std::string encode_mtl(const std::vector<Material>& materials) {
    std::string s = "# facetex MTL\n";
    for (const Material& mt : materials) {
        s += "newmtl " + name_text(mt.name) + "\n";
        auto col = [&](bool has, const char* kw, const glm::vec3& v) {
            if (!has) return;
            const float f[3] = {v.x, v.y, v.z};
            put_vec(s, kw, f, 3);
            s += '\n';
        };
        auto sc = [&](bool has, const char* kw, float v) {
            if (!has) return;
            put_vec(s, kw, &v, 1);
            s += '\n';
        };
        col(mt.has_Ka, "Ka", mt.Ka);
        col(mt.has_Kd, "Kd", mt.Kd);
        col(mt.has_Ks, "Ks", mt.Ks);
        col(mt.has_Ke, "Ke", mt.Ke);
        col(mt.has_Tf, "Tf", mt.Tf);
        sc(mt.has_Ns, "Ns", mt.Ns);
        sc(mt.has_Ni, "Ni", mt.Ni);
        sc(mt.has_d, "d", mt.d);
        sc(mt.has_Tr, "Tr", mt.Tr);
        if (mt.illum >= 0) s += "illum " + std::to_string(mt.illum) + "\n";
        for (const auto& kv : mt.maps) s += kv.first + " " + name_text(kv.second) + "\n";
        for (const auto& kv : mt.other) s += kv.first + " " + name_text(kv.second) + "\n";
    }
    return s;
}

std::string encode_obj(const Mesh& m, const std::string& mtl_name) {
    std::string s = "# facetex OBJ\n";
    s.reserve(m.positions.size() * 40 + m.triangles.size() * 40 + 64);
    if (!m.materials.empty() && !mtl_name.empty()) s += "mtllib " + mtl_name + "\n";
    // Declaring every object and group first fixes their ids (first appearance order).
    for (const auto& o : m.objects) s += "o " + name_text(o) + "\n";
    for (const auto& g : m.groups) s += "g " + name_text(g) + "\n";
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        float v[7];
        int n = 0;
        v[n++] = m.positions[i].x;
        v[n++] = m.positions[i].y;
        v[n++] = m.positions[i].z;
        if (!m.position_w.empty()) v[n++] = m.position_w[i];
        if (!m.colors.empty()) {
            v[n++] = m.colors[i].x;
            v[n++] = m.colors[i].y;
            v[n++] = m.colors[i].z;
        }
        put_vec(s, "v", v, n);
        s += '\n';
    }
    for (const auto& t : m.texcoords) {
        const float v[3] = {t.x, t.y, t.z};
        put_vec(s, "vt", v, bits(t.z) != 0 ? 3 : 2);
        s += '\n';
    }
    for (const auto& nv : m.normals) {
        const float v[3] = {nv.x, nv.y, nv.z};
        put_vec(s, "vn", v, 3);
        s += '\n';
    }
    StateWriter st{m, s, "", true, 0, 0, 0, 0};
    st.default_mtl = "facetex-default-material";
    for (bool clash = true; clash;) {
        clash = false;
        for (const auto& mt : m.materials)
            if (mt.name == st.default_mtl) clash = true;
        if (clash) st.default_mtl += "_";
    }
    for (std::size_t i = 0; i < m.triangles.size();) {
        std::size_t j = i + 1;
        while (j < m.triangles.size() && m.triangles[j].polygon == m.triangles[i].polygon) ++j;
        const Triangle& t0 = m.triangles[i];
        st.set(t0.object, t0.group, t0.material, &t0.smoothing);
        std::vector<CornerKey> ring;
        if (j - i > 1) ring = rebuild_ring(m, m.triangles.data() + i, j - i);
        if (j - i == 1) ring = {corner(t0, 0), corner(t0, 1), corner(t0, 2)};
        if (!ring.empty()) {
            s += 'f';
            for (const auto& k : ring) {
                s += ' ';
                put_corner(s, k);
            }
            s += '\n';
        } else {
            for (std::size_t k = i; k < j; ++k) {
                s += 'f';
                for (int c = 0; c < 3; ++c) {
                    s += ' ';
                    put_corner(s, corner(m.triangles[k], c));
                }
                s += '\n';
            }
        }
        i = j;
    }
    for (std::size_t i = 0; i < m.lines.size();) {
        const LineSegment& l0 = m.lines[i];
        st.set(l0.object, l0.group, l0.material, nullptr);
        s += "l ";
        put_corner(s, CornerKey{l0.p[0], l0.t[0], kNoIndex});
        std::size_t j = i;
        do {
            s += ' ';
            put_corner(s, CornerKey{m.lines[j].p[1], m.lines[j].t[1], kNoIndex});
            ++j;
        } while (j < m.lines.size() && m.lines[j].element == l0.element && m.lines[j].p[0] == m.lines[j - 1].p[1] &&
                 m.lines[j].t[0] == m.lines[j - 1].t[1]);
        s += '\n';
        i = j;
    }
    for (std::size_t i = 0; i < m.points.size();) {
        const Point& p0 = m.points[i];
        st.set(p0.object, p0.group, p0.material, nullptr);
        s += 'p';
        std::size_t j = i;
        while (j < m.points.size() && m.points[j].element == p0.element) {
            s += ' ';
            put_uint(s, std::uint64_t(m.points[j].p) + 1);
            ++j;
        }
        s += '\n';
        i = j;
    }
    return s;
}

#if !defined(FACETEX_CORE_ONLY)  // files: not in the core without an OS (SPEC.md §8.8)
Status write_obj(const std::string& path, const Mesh& mesh, const ObjWriteOptions& options) {
    std::string mtl = options.mtl_name;
    if (mtl.empty() && !mesh.materials.empty()) {
        std::string base = base_name(path);
        const auto dot = base.find_last_of('.');
        if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
        mtl = base + ".mtl";
    }
    if (!mesh.materials.empty()) {
        // Beside the OBJ: its folder ("" for a bare name) joined with the MTL name unless that is absolute.
        const auto slash = path.find_last_of('/');
        const std::string mtl_path = join_path(slash == std::string::npos ? std::string() : path.substr(0, slash + 1), mtl);
        auto st = write_file_atomic(mtl_path, encode_mtl(mesh.materials));
        if (!st) return st;
    }
    return write_file_atomic(path, encode_obj(mesh, mtl));
}
#endif

namespace {

bool same_f(float a, float b) { return bits(a) == bits(b); }
bool same_v(const glm::vec3& a, const glm::vec3& b) { return same_f(a.x, b.x) && same_f(a.y, b.y) && same_f(a.z, b.z); }

template <class T, class Eq>
std::string cmp(const char* what, const std::vector<T>& a, const std::vector<T>& b, Eq eq) {
    if (a.size() != b.size())
        return std::string(what) + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " entries";
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!eq(a[i], b[i])) return std::string(what) + "[" + std::to_string(i) + "] differs";
    return "";
}

}  // namespace

std::string mesh_difference(const Mesh& a, const Mesh& b) {
    std::string d;
    if (!(d = cmp("positions", a.positions, b.positions, same_v)).empty()) return d;
    if (!(d = cmp("position_w", a.position_w, b.position_w, same_f)).empty()) return d;
    if (!(d = cmp("colors", a.colors, b.colors, same_v)).empty()) return d;
    if (!(d = cmp("texcoords", a.texcoords, b.texcoords, same_v)).empty()) return d;
    if (!(d = cmp("normals", a.normals, b.normals, same_v)).empty()) return d;
    if (!(d = cmp("triangles", a.triangles, b.triangles, [](const Triangle& x, const Triangle& y) {
             for (int j = 0; j < 3; ++j)
                 if (x.p[j] != y.p[j] || x.t[j] != y.t[j] || x.n[j] != y.n[j]) return false;
             return x.material == y.material && x.polygon == y.polygon && x.group == y.group &&
                    x.object == y.object && x.smoothing == y.smoothing;
         })).empty())
        return d;
    if (!(d = cmp("lines", a.lines, b.lines, [](const LineSegment& x, const LineSegment& y) {
             return x.p[0] == y.p[0] && x.p[1] == y.p[1] && x.t[0] == y.t[0] && x.t[1] == y.t[1] &&
                    x.element == y.element && x.material == y.material && x.group == y.group && x.object == y.object;
         })).empty())
        return d;
    if (!(d = cmp("points", a.points, b.points, [](const Point& x, const Point& y) {
             return x.p == y.p && x.element == y.element && x.material == y.material && x.group == y.group &&
                    x.object == y.object;
         })).empty())
        return d;
    if (!(d = cmp("groups", a.groups, b.groups, [](const std::string& x, const std::string& y) { return x == y; })).empty())
        return d;
    if (!(d = cmp("objects", a.objects, b.objects, [](const std::string& x, const std::string& y) { return x == y; })).empty())
        return d;
    return cmp("materials", a.materials, b.materials, [](const Material& x, const Material& y) {
        return x.name == y.name && same_v(x.Ka, y.Ka) && same_v(x.Kd, y.Kd) && same_v(x.Ks, y.Ks) &&
               same_v(x.Ke, y.Ke) && same_v(x.Tf, y.Tf) && same_f(x.Ns, y.Ns) && same_f(x.Ni, y.Ni) &&
               same_f(x.d, y.d) && same_f(x.Tr, y.Tr) && x.illum == y.illum && x.has_Ka == y.has_Ka &&
               x.has_Kd == y.has_Kd && x.has_Ks == y.has_Ks && x.has_Ke == y.has_Ke && x.has_Tf == y.has_Tf &&
               x.has_Ns == y.has_Ns && x.has_Ni == y.has_Ni && x.has_d == y.has_d && x.has_Tr == y.has_Tr &&
               x.maps == y.maps && x.other == y.other;
    });
}

}  // namespace facetex
