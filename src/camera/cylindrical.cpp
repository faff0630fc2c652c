// Cylindrical UV unwrap (facetex/project.hpp, SPEC.md §3.4, `--uv cylindrical`). Binary64 in the order written
// (builds use -ffp-contract=off), stored as float.
#include "facetex/project.hpp"

#include "facetex/detmath.hpp"

#include "camera_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace facetex {

using camera_detail::fmt;
using camera_detail::to_d;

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
