// Matrix helpers with the operation order of SPEC.md §5.1 (raster.hpp): every sum left to right, one IEEE
// rounding per operation (the build has no FMA contraction), never GLM's operator*.
#include "facetex/raster.hpp"

namespace facetex {

glm::mat4 mat_mul(const glm::mat4& a, const glm::mat4& b) {
    glm::mat4 r(0.0f);
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
            r[c][k] = (((a[0][k] * b[c][0]) + (a[1][k] * b[c][1])) + (a[2][k] * b[c][2])) + (a[3][k] * b[c][3]);
    return r;
}

glm::vec4 mat_mul_vec(const glm::mat4& m, const glm::vec4& v) {
    glm::vec4 r;
    for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * v.x) + (m[1][k] * v.y)) + (m[2][k] * v.z)) + (m[3][k] * v.w);
    return r;
}
}  // namespace facetex
