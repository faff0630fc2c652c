// glTF's vertices from OBJ's corners (facetex/gltf.hpp, SPEC.md §1.8): de-indexing in first-occurrence order,
// v flipped to glTF's top-left origin, unit normals.
#include "facetex/gltf.hpp"

#include "facetex/texture.hpp"

#include <cassert>
#include <cmath>

namespace facetex {

namespace {

// Normalised in binary64 and rounded to binary32; a zero or non-finite length gives (0, 0, 1) (vertex_normals'
// rule), so every NORMAL is a unit vector as glTF requires.
void push_unit(std::vector<float>& out, double x, double y, double z) {
    const double len = std::sqrt(((x * x) + (y * y)) + (z * z));
    if (!(len > 0.0) || !std::isfinite(len)) {
        x = 0.0;
        y = 0.0;
        z = 1.0;
    } else {
        x /= len;
        y /= len;
        z /= len;
    }
    out.push_back(static_cast<float>(x));
    out.push_back(static_cast<float>(y));
    out.push_back(static_cast<float>(z));
}

bool every_corner_has_normal(const Mesh& mesh) {
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k)
            if (t.n[k] == kNoIndex) return false;
    return true;
}

// The vertex a corner (p, t, n) maps to. Vertices of one position form a chain (head[p], then next[v]):
// looking a corner up walks only the vertices of its own position (a few, at UV seams), and a new vertex
// takes the next number, so numbering is by first occurrence and never depends on a hash or on memory.
struct CornerTable {
    std::vector<std::uint32_t> head, next;
    std::vector<Index> tex, nrm;  // per vertex: the corner's texcoord and normal index (kNoIndex = none)
    std::vector<Index> pos;       // per vertex: its position index
    explicit CornerTable(std::size_t positions) : head(positions, kNoIndex) {}

    // The vertex of (p, t, n), kNoIndex when it is new and 2^32 − 1 vertices exist already (vertex numbers
    // stop at 2^32 − 2: UNSIGNED_INT's largest value is primitive restart, which glTF forbids as an index).
    std::uint32_t find_or_add(Index p, Index t, Index n) {
        for (std::uint32_t v = head[p]; v != kNoIndex; v = next[v])
            if (tex[v] == t && nrm[v] == n) return v;
        if (pos.size() == kNoIndex) return kNoIndex;
        const auto v = static_cast<std::uint32_t>(pos.size());
        pos.push_back(p);
        tex.push_back(t);
        nrm.push_back(n);
        next.push_back(head[p]);
        head[p] = v;
        return v;
    }
};

}  // namespace

Result<GltfVertices> gltf_vertices(const Mesh& mesh, const std::string& name) {
    if (mesh.triangles.empty()) return Error(name, "mesh has no triangles: a glTF mesh needs at least one");
    bool textured = false;
    for (const Triangle& t : mesh.triangles)
        textured = textured || (t.t[0] != kNoIndex && t.t[1] != kNoIndex && t.t[2] != kNoIndex);
    if (!textured)
        return Error(name, "mesh has no triangles with texture coordinates (vt): the texture cannot be mapped "
                           "(facetex texture --uv cylindrical makes an atlas)");
    const bool own_normals = every_corner_has_normal(mesh);
    // The derived normals are per position, so they do not split vertices.
    const std::vector<glm::dvec3> derived = own_normals ? std::vector<glm::dvec3>() : vertex_normals(mesh);

    CornerTable table(mesh.positions.size());
    GltfVertices out;
    out.indices.reserve(mesh.triangles.size() * 3);
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            assert(t.p[k] < mesh.positions.size());
            assert(t.t[k] == kNoIndex || t.t[k] < mesh.texcoords.size());
            assert(!own_normals || t.n[k] < mesh.normals.size());
            const std::uint32_t v = table.find_or_add(t.p[k], t.t[k], own_normals ? t.n[k] : kNoIndex);
            if (v == kNoIndex)
                return Error(name, "more than 4294967295 distinct vertices: glTF's 32-bit indices cannot address them");
            out.indices.push_back(v);
        }

    const std::size_t nv = table.pos.size();
    out.positions.reserve(nv * 3);
    out.normals.reserve(nv * 3);
    out.texcoords.reserve(nv * 2);
    for (std::size_t v = 0; v < nv; ++v) {
        const glm::vec3& p = mesh.positions[table.pos[v]];
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(p[a]))
                return Error(name, "position " + std::to_string(table.pos[v] + 1) +
                                       " is not finite: glTF allows no NaN or infinity");
            out.positions.push_back(p[a]);
            out.min[a] = v == 0 ? p[a] : std::fmin(out.min[a], p[a]);
            out.max[a] = v == 0 ? p[a] : std::fmax(out.max[a], p[a]);
        }
        // OBJ's v grows upwards from the image's bottom row, glTF's downwards from its top row.
        const glm::vec3 uv = table.tex[v] == kNoIndex ? glm::vec3(0.0f) : mesh.texcoords[table.tex[v]];
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
            return Error(name, "texture coordinate " + std::to_string(table.tex[v] + 1) +
                                   " is not finite: glTF allows no NaN or infinity");
        out.texcoords.push_back(uv.x);
        out.texcoords.push_back(1.0f - uv.y);
        if (own_normals) {
            const glm::vec3& n = mesh.normals[table.nrm[v]];
            push_unit(out.normals, n.x, n.y, n.z);
        } else {
            const glm::dvec3& n = derived[table.pos[v]];
            push_unit(out.normals, n.x, n.y, n.z);
        }
    }
    return out;
}

}  // namespace facetex
