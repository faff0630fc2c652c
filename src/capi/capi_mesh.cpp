// The C API's meshes, textures and cameras (facetex.h, SPEC.md §8): OBJ text from memory through parse_obj, copy-out
// of the arrays, the procedural head, textures from caller images, look-at and orbit cameras.
#include "capi_internal.hpp"

#include "facetex/camera.hpp"
#include "facetex/head.hpp"
#include "facetex/obj.hpp"

#include <cmath>
#include <cstring>
#include <string_view>

using namespace facetex::capi;

namespace {

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

void store_camera(const facetex::Camera& c, facetex_camera* out) {
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            out->view[col * 4 + row] = c.view[col][row];
            out->proj[col * 4 + row] = c.proj[col][row];
        }
}

facetex_status check_camera_common(const Call& call, double fovy_deg, int width, int height) {
    if (!(std::isfinite(fovy_deg) && fovy_deg > 0.0 && fovy_deg < 180.0))
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "fovy_deg is " + num(fovy_deg) + " (expected in (0, 180))");
    if (width < 1 || height < 1)
        return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "size " + std::to_string(width) + "x" + std::to_string(height) +
                                                           ": width and height must be >= 1");
    if (width > kMaxSide || height > kMaxSide)
        return call.fail(FACETEX_ERR_LIMIT, "size " + std::to_string(width) + "x" + std::to_string(height) +
                                                " is over the limit of " + std::to_string(kMaxSide) +
                                                " pixels per side");
    return FACETEX_OK;
}

// Copy-out of n items of k elements each.
template <class T, class F>
facetex_status copy_out(const Call& call, const facetex_mesh* mesh, std::size_t n, int k, T* dst, std::size_t capacity,
                        std::size_t* needed, const char* units, F&& item) {
    if (!mesh) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "mesh is NULL");
    const std::size_t need = n * std::size_t(k);
    if (const facetex_status s = check_buffer(call, dst, capacity, need, needed, "dst", units)) return s;
    for (std::size_t i = 0; i < n; ++i) item(i, dst + i * std::size_t(k));
    return call.ok();
}

}  // namespace

extern "C" {

facetex_status facetex_mesh_parse_obj(const char* text, size_t size, const char* name, unsigned flags,
                                      facetex_mesh** out, char* msg, size_t msg_size) {
    if (out) *out = nullptr;
    return guarded("facetex_mesh_parse_obj", msg, msg_size, [&](const Call& call) {
        if (!text) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "text is NULL");
        if (!out) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "out is NULL");
        if (flags & ~FACETEX_OBJ_STRICT)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "flags " + std::to_string(flags) +
                                                               " has unknown bits (expected 0 or FACETEX_OBJ_STRICT)");
        facetex::ObjOptions o;
        o.strict = (flags & FACETEX_OBJ_STRICT) != 0;
        o.load_mtl = false;
        auto r = facetex::parse_obj(std::string_view(text, size), name ? std::string(name) : "<memory>", o);
        if (!r) return call.fail(FACETEX_ERR_PARSE, error_text(r.error()));
        auto* m = new facetex_mesh;
        m->mesh = std::move(r->mesh);
        m->warnings = r->warning_count;
        *out = m;
        return call.ok();
    });
}

void facetex_mesh_destroy(facetex_mesh* mesh) { delete mesh; }

facetex_status facetex_mesh_get_info(const facetex_mesh* mesh, facetex_mesh_info* info, char* msg, size_t msg_size) {
    return guarded("facetex_mesh_get_info", msg, msg_size, [&](const Call& call) {
        if (!mesh) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "mesh is NULL");
        if (!info) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "info is NULL");
        const facetex::Mesh& m = mesh->mesh;
        facetex_mesh_info r;
        std::memset(&r, 0, sizeof r);
        r.positions = m.positions.size();
        r.texcoords = m.texcoords.size();
        r.normals = m.normals.size();
        r.triangles = m.triangles.size();
        r.has_colors = m.colors.empty() ? 0 : 1;
        r.warnings = mesh->warnings;
        if (!m.positions.empty()) {
            glm::vec3 lo = m.positions[0], hi = m.positions[0];
            for (const glm::vec3& p : m.positions)
                for (int k = 0; k < 3; ++k) {
                    lo[k] = std::fmin(lo[k], p[k]);
                    hi[k] = std::fmax(hi[k], p[k]);
                }
            for (int k = 0; k < 3; ++k) {
                r.bbox_min[k] = lo[k];
                r.bbox_max[k] = hi[k];
            }
        }
        *info = r;
        return call.ok();
    });
}

facetex_status facetex_mesh_copy_positions(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size) {
    return guarded("facetex_mesh_copy_positions", msg, msg_size, [&](const Call& call) {
        return copy_out(call, mesh, mesh ? mesh->mesh.positions.size() : 0, 3, dst, capacity, needed, "floats",
                        [&](std::size_t i, float* d) {
                            const glm::vec3& p = mesh->mesh.positions[i];
                            d[0] = p.x, d[1] = p.y, d[2] = p.z;
                        });
    });
}

facetex_status facetex_mesh_copy_texcoords(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size) {
    return guarded("facetex_mesh_copy_texcoords", msg, msg_size, [&](const Call& call) {
        return copy_out(call, mesh, mesh ? mesh->mesh.texcoords.size() : 0, 2, dst, capacity, needed, "floats",
                        [&](std::size_t i, float* d) {
                            const glm::vec3& t = mesh->mesh.texcoords[i];
                            d[0] = t.x, d[1] = t.y;
                        });
    });
}

facetex_status facetex_mesh_copy_normals(const facetex_mesh* mesh, float* dst, size_t capacity, size_t* needed,
                                         char* msg, size_t msg_size) {
    return guarded("facetex_mesh_copy_normals", msg, msg_size, [&](const Call& call) {
        return copy_out(call, mesh, mesh ? mesh->mesh.normals.size() : 0, 3, dst, capacity, needed, "floats",
                        [&](std::size_t i, float* d) {
                            const glm::vec3& n = mesh->mesh.normals[i];
                            d[0] = n.x, d[1] = n.y, d[2] = n.z;
                        });
    });
}

facetex_status facetex_mesh_copy_indices(const facetex_mesh* mesh, int kind, uint32_t* dst, size_t capacity,
                                         size_t* needed, char* msg, size_t msg_size) {
    return guarded("facetex_mesh_copy_indices", msg, msg_size, [&](const Call& call) {
        if (!mesh) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "mesh is NULL");
        if (const facetex_status s = check_enum(call, kind, 3, "kind")) return s;
        return copy_out(call, mesh, mesh->mesh.triangles.size(), 3, dst, capacity, needed, "indices",
                        [&](std::size_t i, uint32_t* d) {
                            const facetex::Triangle& t = mesh->mesh.triangles[i];
                            const facetex::Index* src = kind == FACETEX_INDEX_POSITION   ? t.p
                                                        : kind == FACETEX_INDEX_TEXCOORD ? t.t
                                                                                         : t.n;
                            d[0] = src[0], d[1] = src[1], d[2] = src[2];
                        });
    });
}

facetex_status facetex_procedural_head_obj(int columns, int rows, char* dst, size_t capacity, size_t* needed,
                                           char* msg, size_t msg_size) {
    return guarded("facetex_procedural_head_obj", msg, msg_size, [&](const Call& call) {
        facetex::HeadParams hp;
        if (columns != 0 || rows != 0) {
            if (columns < 8 || columns > 1024 || columns % 4 != 0 || rows < 8 || rows > 1024 || rows % 2 != 0)
                return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                                 "grid " + std::to_string(columns) + "x" + std::to_string(rows) +
                                     " (expected 0x0, or columns 8..1024 a multiple of 4 and rows 8..1024 even)");
            hp.columns = columns;
            hp.rows = rows;
        }
        const std::string text = facetex::encode_obj(facetex::procedural_head_mesh(hp), "");
        if (const facetex_status s = check_buffer(call, dst, capacity, text.size(), needed, "dst", "bytes")) return s;
        if (!text.empty()) std::memcpy(dst, text.data(), text.size());
        return call.ok();
    });
}

facetex_status facetex_texture_create(const facetex_image* image, facetex_texture** out, char* msg, size_t msg_size) {
    if (out) *out = nullptr;
    return guarded("facetex_texture_create", msg, msg_size, [&](const Call& call) {
        facetex::ConstImageView v;
        if (const facetex_status s = check_image(call, image, "image", 1, 4, &v)) return s;
        if (!out) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "out is NULL");
        auto* t = new facetex_texture;
        t->texture = facetex::make_texture(v);
        *out = t;
        return call.ok();
    });
}

facetex_status facetex_texture_procedural_head(int size, uint32_t seed, facetex_texture** out, char* msg,
                                               size_t msg_size) {
    if (out) *out = nullptr;
    return guarded("facetex_texture_procedural_head", msg, msg_size, [&](const Call& call) {
        if (!out) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "out is NULL");
        if (size != 0 && (size < 16 || size > 4096))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                             "size is " + std::to_string(size) + " (expected 0 or 16..4096)");
        facetex::HeadParams hp;
        if (size != 0) hp.texture_size = size;
        hp.seed = seed;
        const facetex::Image img = facetex::procedural_head_texture(hp);
        auto* t = new facetex_texture;
        t->texture = facetex::make_texture(img.view());
        *out = t;
        return call.ok();
    });
}

void facetex_texture_destroy(facetex_texture* texture) { delete texture; }

facetex_status facetex_camera_look_at(const double eye[3], const double target[3], const double up[3],
                                      double fovy_deg, double near_plane, double far_plane, int width, int height,
                                      facetex_camera* out, char* msg, size_t msg_size) {
    return guarded("facetex_camera_look_at", msg, msg_size, [&](const Call& call) {
        if (!eye) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "eye is NULL");
        if (!target) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "target is NULL");
        if (!up) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "up is NULL");
        if (!out) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "out is NULL");
        if (!finite3(eye) || !finite3(target) || !finite3(up))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "eye, target and up must be finite");
        const glm::dvec3 e(eye[0], eye[1], eye[2]), t(target[0], target[1], target[2]), u(up[0], up[1], up[2]);
        const glm::dvec3 f = t - e;
        if (f.x == 0.0 && f.y == 0.0 && f.z == 0.0)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "eye equals target");
        const glm::dvec3 s(f.y * u.z - f.z * u.y, f.z * u.x - f.x * u.z, f.x * u.y - f.y * u.x);
        if (s.x == 0.0 && s.y == 0.0 && s.z == 0.0)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "up is zero or parallel to the view direction");
        if (const facetex_status st = check_camera_common(call, fovy_deg, width, height)) return st;
        if (!(std::isfinite(near_plane) && std::isfinite(far_plane) && near_plane > 0.0 && near_plane < far_plane))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "near " + num(near_plane) + ", far " + num(far_plane) +
                                                               " (expected 0 < near < far, finite)");
        store_camera(facetex::make_camera(e, t, u, fovy_deg, near_plane, far_plane, width, height), out);
        return call.ok();
    });
}

facetex_status facetex_camera_orbit(const float bmin[3], const float bmax[3], double yaw_deg, double pitch_deg,
                                    double distance, double fovy_deg, int width, int height, facetex_camera* out,
                                    char* msg, size_t msg_size) {
    return guarded("facetex_camera_orbit", msg, msg_size, [&](const Call& call) {
        if (!bmin) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "bmin is NULL");
        if (!bmax) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "bmax is NULL");
        if (!out) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "out is NULL");
        for (int k = 0; k < 3; ++k)
            if (!(std::isfinite(bmin[k]) && std::isfinite(bmax[k]) && bmin[k] <= bmax[k]))
                return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                                 "the box must be finite with bmin <= bmax (component " + std::to_string(k) + ")");
        if (!(std::isfinite(yaw_deg) && std::isfinite(distance)))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "yaw_deg and distance must be finite");
        if (!(pitch_deg >= -89.9 && pitch_deg <= 89.9))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                             "pitch_deg is " + num(pitch_deg) + " (expected in [-89.9, 89.9])");
        if (const facetex_status st = check_camera_common(call, fovy_deg, width, height)) return st;
        store_camera(facetex::orbit_camera(glm::vec3(bmin[0], bmin[1], bmin[2]), glm::vec3(bmax[0], bmax[1], bmax[2]),
                                           yaw_deg, pitch_deg, distance, fovy_deg, width, height),
                     out);
        return call.ok();
    });
}

}  // extern "C"
