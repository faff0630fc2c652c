// Procedural shapes (facetex/shapes.hpp).
#include "facetex/shapes.hpp"

#include "facetex/detmath.hpp"

#include <cassert>
#include <array>
#include <cmath>

namespace facetex {

Mesh make_uv_sphere(int slices, int stacks, float radius) {
    assert(slices >= 3 && stacks >= 2 && radius > 0.0f);
    Mesh m;
    const std::size_t nv = std::size_t(slices + 1) * std::size_t(stacks + 1);
    m.positions.reserve(nv);
    m.normals.reserve(nv);
    m.texcoords.reserve(nv);
    for (int j = 0; j <= stacks; ++j) {
        const double phi = (180.0 * j) / stacks;
        const double sp = det_sin_deg(phi), cp = det_cos_deg(phi);
        for (int i = 0; i <= slices; ++i) {
            const double th = (360.0 * i) / slices;
            const double st = det_sin_deg(th), ct = det_cos_deg(th);
            const double nx = sp * st, ny = cp, nz = sp * ct;
            m.normals.emplace_back(static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz));
            m.positions.emplace_back(static_cast<float>(radius * nx), static_cast<float>(radius * ny),
                                     static_cast<float>(radius * nz));
            m.texcoords.emplace_back(static_cast<float>(double(i) / slices), static_cast<float>(1.0 - double(j) / stacks),
                                     0.0f);
        }
    }
    auto id = [&](int i, int j) { return static_cast<Index>(std::size_t(j) * std::size_t(slices + 1) + std::size_t(i)); };
    m.triangles.reserve(std::size_t(2) * std::size_t(slices) * std::size_t(stacks));
    std::uint32_t poly = 0;
    for (int j = 0; j < stacks; ++j) {
        for (int i = 0; i < slices; ++i, ++poly) {
            const Index a = id(i, j), b = id(i, j + 1), c = id(i + 1, j + 1), d = id(i + 1, j);
            for (const auto& tri : {std::array<Index, 3>{a, b, c}, std::array<Index, 3>{a, c, d}}) {
                Triangle t;
                for (int k = 0; k < 3; ++k) t.p[k] = t.t[k] = t.n[k] = tri[std::size_t(k)];
                t.polygon = poly;
                m.triangles.push_back(t);
            }
        }
    }
    return m;
}

Mesh make_quad(const glm::vec3& origin, const glm::vec3& du, const glm::vec3& dv) {
    Mesh m;
    m.positions = {origin, origin + du, origin + du + dv, origin + dv};
    m.texcoords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const glm::dvec3 a(du), b(dv);
    glm::dvec3 n((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
    const double l = std::sqrt(((n.x * n.x) + (n.y * n.y)) + (n.z * n.z));
    if (l > 0) n = glm::dvec3(n.x / l, n.y / l, n.z / l);
    m.normals = {glm::vec3(n)};
    const Index q[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto& tri : q) {
        Triangle t;
        for (int k = 0; k < 3; ++k) {
            t.p[k] = t.t[k] = tri[k];
            t.n[k] = 0;
        }
        m.triangles.push_back(t);
    }
    return m;
}

Image make_checkerboard(int width, int height, int cell, Rgba8 a, Rgba8 b) {
    assert(width >= 1 && height >= 1 && cell >= 1);
    Image img(width, height, 4);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const Rgba8 c = ((x / cell + y / cell) % 2 == 0) ? a : b;
            std::uint8_t* p = img.pixel(x, y);
            p[0] = c.r;
            p[1] = c.g;
            p[2] = c.b;
            p[3] = c.a;
        }
    return img;
}

Image make_gradient_texture(int width, int height) {
    Image img(width, height, 4);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            std::uint8_t* p = img.pixel(x, y);
            p[0] = static_cast<std::uint8_t>(x % 256);
            p[1] = static_cast<std::uint8_t>(y % 256);
            p[2] = static_cast<std::uint8_t>((x / 256 + 16 * (y / 256) + 37 * ((x ^ y) & 7)) % 256);
            p[3] = 255;
        }
    return img;
}

void append_mesh(Mesh& a, const Mesh& b) {
    const Index op = static_cast<Index>(a.positions.size()), ot = static_cast<Index>(a.texcoords.size()),
                on = static_cast<Index>(a.normals.size());
    const bool colors = a.colors.size() == a.positions.size() && b.colors.size() == b.positions.size() &&
                        !(a.colors.empty() && b.colors.empty());
    if (colors) a.colors.insert(a.colors.end(), b.colors.begin(), b.colors.end());
    else a.colors.clear();
    a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
    a.texcoords.insert(a.texcoords.end(), b.texcoords.begin(), b.texcoords.end());
    a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
    for (Triangle t : b.triangles) {
        for (int k = 0; k < 3; ++k) {
            t.p[k] += op;
            if (t.t[k] != kNoIndex) t.t[k] += ot;
            if (t.n[k] != kNoIndex) t.n[k] += on;
        }
        a.triangles.push_back(t);
    }
}

}  // namespace facetex
