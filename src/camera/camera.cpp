// Camera model and camera JSON (facetex/camera.hpp, SPEC.md §5.10).
#include "facetex/charconv.hpp"
#include "facetex/camera.hpp"

#include "facetex/detmath.hpp"
#include "facetex/io.hpp"
#include "facetex/raster.hpp"

#include "camera_internal.hpp"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <system_error>

namespace facetex {

namespace {

using camera_detail::cross3;
using camera_detail::dot3;

#if !defined(FACETEX_CORE_ONLY)  // camera JSON: not in the core without an OS (SPEC.md §8.8)
std::string fnum(float v) {
    char buf[32];
    auto r = facetex::real_to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}
std::string dnum(double v) { return json_number(v); }
#endif

}  // namespace

glm::mat4 look_at(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up) {
    // The basis pinhole_look_at uses too; the translation is written (−s·eye, −u·eye, f·eye) as SPEC §5.10 says.
    const camera_detail::LookAtBasis b = camera_detail::look_at_basis(eye, target, up);
    const glm::dvec3& f = b.f;
    const glm::dvec3& s = b.s;
    const glm::dvec3& u = b.u;
    glm::mat4 m(1.0f);
    for (int c = 0; c < 3; ++c) {
        m[c][0] = static_cast<float>(s[c]);
        m[c][1] = static_cast<float>(u[c]);
        m[c][2] = static_cast<float>(-f[c]);
        m[c][3] = 0.0f;
    }
    m[3][0] = static_cast<float>(-dot3(s, eye));
    m[3][1] = static_cast<float>(-dot3(u, eye));
    m[3][2] = static_cast<float>(dot3(f, eye));
    m[3][3] = 1.0f;
    return m;
}

glm::mat4 perspective(double fovy_deg, double aspect, double near, double far) {
    const double t = det_tan_deg(fovy_deg / 2.0);
    glm::mat4 m(0.0f);
    m[0][0] = static_cast<float>(1.0 / (t * aspect));
    m[1][1] = static_cast<float>(1.0 / t);
    m[2][2] = static_cast<float>(-(far + near) / (far - near));
    m[2][3] = -1.0f;
    m[3][2] = static_cast<float>(-((2.0 * far) * near) / (far - near));
    return m;
}

glm::dvec3 orbit_eye(const glm::dvec3& target, double distance, double yaw_deg, double pitch_deg) {
    const double cp = det_cos_deg(pitch_deg), sp = det_sin_deg(pitch_deg);
    const double cy = det_cos_deg(yaw_deg), sy = det_sin_deg(yaw_deg);
    return glm::dvec3(target.x + (distance * (cp * sy)), target.y + (distance * sp), target.z + (distance * (cp * cy)));
}

Camera make_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up, double fovy_deg,
                   double near, double far, int width, int height) {
    Camera c;
    c.width = width;
    c.height = height;
    c.view = look_at(eye, target, up);
    c.proj = perspective(fovy_deg, double(width) / double(height), near, far);
    c.has_pose = true;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.fovy_deg = fovy_deg;
    c.near = near;
    c.far = far;
    return c;
}

Camera orbit_camera(const glm::vec3& bmin, const glm::vec3& bmax, double yaw_deg, double pitch_deg,
                    double distance, double fovy_deg, int width, int height) {
    const glm::dvec3 lo(bmin), hi(bmax);
    const glm::dvec3 centre((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, (lo.z + hi.z) * 0.5);
    const glm::dvec3 half((hi.x - lo.x) * 0.5, (hi.y - lo.y) * 0.5, (hi.z - lo.z) * 0.5);
    double r = std::sqrt(dot3(half, half));
    if (!(r > 0.0)) r = 1.0;
    const double d = distance > 0.0 ? distance : r / det_sin_deg(fovy_deg / 2.0);
    const double near = std::fmax(d - (1.01 * r), d / 1000.0);
    const double far = d + (1.01 * r);
    return make_camera(orbit_eye(centre, d, yaw_deg, pitch_deg), centre, glm::dvec3(0.0, 1.0, 0.0), fovy_deg, near,
                       far, width, height);
}

#if !defined(FACETEX_CORE_ONLY)  // camera JSON, files, scene cameras: not in the core without an OS
namespace {

Error at(const std::string& file, const Json& j, const std::string& msg) { return Error(file, j.line, j.column, msg); }

Status get_number(const std::string& file, const Json& obj, const char* key, double& out, bool required) {
    const Json* v = obj.find(key);
    if (!v) {
        if (required) return at(file, obj, std::string("camera: missing \"") + key + "\" (a number)");
        return Status::success();
    }
    if (!v->is_number() || !std::isfinite(v->as_number()))
        return at(file, *v, std::string("camera: \"") + key + "\" must be a finite number");
    out = v->as_number();
    return Status::success();
}

Status get_vec(const std::string& file, const Json& obj, const char* key, std::size_t n, double* out, bool& present) {
    const Json* v = obj.find(key);
    present = v != nullptr;
    if (!v) return Status::success();
    if (!v->is_array() || v->size() != n)
        return at(file, *v, std::string("camera: \"") + key + "\" must be an array of " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) {
        const Json& e = (*v)[i];
        if (!e.is_number() || !std::isfinite(e.as_number()))
            return at(file, e, std::string("camera: \"") + key + "\"[" + std::to_string(i) + "] must be a finite number");
        out[i] = e.as_number();
    }
    return Status::success();
}

Result<Camera> parse_one(const Json& j, const std::string& file) {
    if (!j.is_object()) return at(file, j, "camera: expected an object");
    Camera c;
    if (const Json* n = j.find("name")) {
        if (!n->is_string()) return at(file, *n, "camera: \"name\" must be a string");
        c.name = n->as_string();
    }
    for (const char* key : {"width", "height"}) {
        double v = 0;
        Status st = get_number(file, j, key, v, true);
        if (!st) return st.error();
        if (!(v >= 1 && v <= 16384 && v == std::floor(v)))
            return at(file, *j.find(key), std::string("camera: \"") + key + "\" must be an integer in 1..16384");
        (key[0] == 'w' ? c.width : c.height) = static_cast<int>(v);
    }
    double view[16], proj[16];
    bool has_view = false, has_proj = false;
    Status st = get_vec(file, j, "view", 16, view, has_view);
    if (!st) return st.error();
    st = get_vec(file, j, "proj", 16, proj, has_proj);
    if (!st) return st.error();
    if (has_view != has_proj)
        return at(file, j, "camera: \"view\" and \"proj\" must be given together");
    double eye[3], target[3], up[3] = {0, 1, 0};
    bool has_eye = false, has_target = false, has_up = false;
    if (!(st = get_vec(file, j, "eye", 3, eye, has_eye))) return st.error();
    if (!(st = get_vec(file, j, "target", 3, target, has_target))) return st.error();
    if (!(st = get_vec(file, j, "up", 3, up, has_up))) return st.error();
    const bool pose_keys = has_eye || has_target || j.find("fovy_deg") || j.find("near") || j.find("far");
    if (pose_keys || !has_view) {
        if (!has_eye) return at(file, j, "camera: missing \"eye\" (3 numbers) or \"view\"/\"proj\" matrices");
        if (!has_target) return at(file, j, "camera: missing \"target\" (3 numbers)");
        double fovy = 0, near = 0, far = 0;
        if (!(st = get_number(file, j, "fovy_deg", fovy, true))) return st.error();
        if (!(st = get_number(file, j, "near", near, true))) return st.error();
        if (!(st = get_number(file, j, "far", far, true))) return st.error();
        if (!(fovy > 0 && fovy < 180)) return at(file, *j.find("fovy_deg"), "camera: \"fovy_deg\" must be in (0, 180)");
        if (!(near > 0 && far > near)) return at(file, *j.find("far"), "camera: need 0 < near < far");
        const glm::dvec3 e(eye[0], eye[1], eye[2]), t(target[0], target[1], target[2]), u(up[0], up[1], up[2]);
        const glm::dvec3 f = t - e;
        const glm::dvec3 s = cross3(f, u);
        if (!(dot3(f, f) > 0)) return at(file, *j.find("eye"), "camera: \"eye\" equals \"target\"");
        if (!(dot3(s, s) > 0)) return at(file, has_up ? *j.find("up") : j, "camera: \"up\" is parallel to the view direction");
        Camera posed = make_camera(e, t, u, fovy, near, far, c.width, c.height);
        posed.name = c.name;
        c = posed;
    }
    if (has_view) {
        for (int i = 0; i < 16; ++i) {
            c.view[i / 4][i % 4] = static_cast<float>(view[i]);
            c.proj[i / 4][i % 4] = static_cast<float>(proj[i]);
        }
    }
    // The matrices are binary32: an entry beyond its range (given, or made from an extreme pose) would be
    // infinite, and the camera could neither be used nor written back (fuzz_json finding).
    for (int i = 0; i < 16; ++i) {
        const bool view_bad = !std::isfinite(c.view[i / 4][i % 4]);
        if (view_bad || !std::isfinite(c.proj[i / 4][i % 4])) {
            const char* key = view_bad ? "view" : "proj";
            const Json* at_key = has_view ? j.find(key) : nullptr;
            return at(file, at_key ? (*at_key)[static_cast<std::size_t>(i)] : j,
                      std::string("camera: \"") + key + "\"[" + std::to_string(i) +
                          "] is not finite in binary32 (the matrices are stored as float)");
        }
    }
    return c;
}

}  // namespace

Result<std::vector<Camera>> parse_cameras(const Json& doc, const std::string& file) {
    std::vector<Camera> out;
    if (!doc.is_object()) return at(file, doc, "camera file: expected a JSON object");
    if (const Json* views = doc.find("views")) {
        if (!views->is_array() || views->size() == 0)
            return at(file, *views, "camera file: \"views\" must be a non-empty array of camera objects");
        for (const Json& v : views->items()) {
            auto c = parse_one(v, file);
            if (!c) return c.error();
            out.push_back(std::move(*c));
        }
        return out;
    }
    auto c = parse_one(doc, file);
    if (!c) return c.error();
    out.push_back(std::move(*c));
    return out;
}

Result<std::vector<Camera>> load_cameras(const std::string& path) {
    auto j = load_json(path);
    if (!j) return j.error();
    return parse_cameras(*j, path);
}

Result<Camera> load_camera(const std::string& path, const std::string& name) {
    auto cams = load_cameras(path);
    if (!cams) return cams.error();
    if (name.empty()) return (*cams)[0];
    std::string names;
    for (const Camera& c : *cams) {
        if (c.name == name) return c;
        names += (names.empty() ? "" : ", ") + c.name;
    }
    return Error(path, "no camera named \"" + name + "\" (available: " + names + ")");
}

std::string camera_to_json(const Camera& cam) {
    std::string s = "{\n";
    if (!cam.name.empty()) s += "  \"name\": " + json_quote(cam.name) + ",\n";
    s += "  \"width\": " + std::to_string(cam.width) + ",\n  \"height\": " + std::to_string(cam.height) + ",\n";
    if (cam.has_pose) {
        auto v3 = [](const glm::dvec3& v) { return "[" + dnum(v.x) + ", " + dnum(v.y) + ", " + dnum(v.z) + "]"; };
        s += "  \"eye\": " + v3(cam.eye) + ",\n  \"target\": " + v3(cam.target) + ",\n  \"up\": " + v3(cam.up) + ",\n";
        s += "  \"fovy_deg\": " + dnum(cam.fovy_deg) + ",\n  \"near\": " + dnum(cam.near) + ",\n  \"far\": " +
             dnum(cam.far) + ",\n";
    }
    auto m16 = [](const glm::mat4& m) {
        std::string r = "[";
        for (int i = 0; i < 16; ++i) r += (i ? ", " : "") + fnum(m[i / 4][i % 4]);
        return r + "]";
    };
    s += "  \"view\": " + m16(cam.view) + ",\n  \"proj\": " + m16(cam.proj) + "\n}\n";
    return s;
}

Status save_camera(const std::string& path, const Camera& cam) { return write_file_atomic(path, camera_to_json(cam)); }

Result<OrbitSpec> parse_orbit_spec(const std::string& text) {
    OrbitSpec o;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const std::size_t eq = item.find('=');
        const std::string key = item.substr(0, eq);
        double v = 0.0;
        const char* b = eq == std::string::npos ? nullptr : item.data() + eq + 1;
        const char* e = item.data() + item.size();
        const bool ok = b && b != e && facetex::real_from_chars(b, e, v).ptr == e && std::isfinite(v);
        if (!ok) return Error("expected KEY=NUMBER items, got '" + item + "'");
        if (key == "yaw") {
            o.yaw = v;
        } else if (key == "pitch") {
            if (!(v >= -89.9 && v <= 89.9)) return Error("pitch must be in [-89.9, 89.9]");
            o.pitch = v;
        } else if (key == "dist") {
            if (!(v > 0)) return Error("dist must be > 0");
            o.dist = v;
        } else if (key == "fov") {
            if (!(v > 0 && v < 180)) return Error("fov must be in (0, 180)");
            o.fov = v;
        } else {
            return Error("unknown key '" + key + "' (yaw, pitch, dist, fov)");
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return o;
}

Result<std::pair<int, int>> parse_target_size(const std::string& text) {
    const std::size_t x = text.find('x');
    int w = 0, h = 0;
    const char* end = text.data() + text.size();
    const bool ok = x != std::string::npos && x > 0 && std::from_chars(text.data(), text.data() + x, w).ptr == text.data() + x &&
                    x + 1 < text.size() && std::from_chars(text.data() + x + 1, end, h).ptr == end;
    if (!ok || w < 1 || h < 1 || w > raster_limits::kMaxTarget || h > raster_limits::kMaxTarget)
        return Error("expected WxH, each 1.." + std::to_string(raster_limits::kMaxTarget));
    return std::make_pair(w, h);
}

Result<Camera> scene_camera(const std::vector<glm::vec3>& positions, const std::string& camera_json,
                            const std::string& view, const std::optional<std::pair<int, int>>& size,
                            const OrbitSpec& orbit) {
    if (!camera_json.empty()) {
        auto c = load_camera(camera_json, view);
        if (!c) return c.error();
        if (size) {
            c->width = size->first;
            c->height = size->second;
        }
        return c;
    }
    glm::vec3 lo(0.0f), hi(0.0f);
    if (!positions.empty()) {
        lo = hi = positions[0];
        for (const glm::vec3& p : positions) {
            lo = glm::vec3(std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z));
            hi = glm::vec3(std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z));
        }
    }
    return orbit_camera(lo, hi, orbit.yaw, orbit.pitch, orbit.dist, orbit.fov, size ? size->first : 512,
                        size ? size->second : 512);
}
#endif  // !FACETEX_CORE_ONLY

// conversions used by the job and the silhouette fit (camera.hpp)

RenderParams coverage_render_params(const Camera& cam, int threads) {
    // Unlit with a 1 × 1 white texture, nearest: coverage, depth and ids are those of any shade mode (§5.5–5.6
    // decide them before shading), and this mode has the SIMD kernels (raster_kernels.hpp) where flat shading
    // takes the per-pixel general one — the bake's three view renders and the silhouette search's hundreds.
    // (The core without an OS keeps flat shading: a static texture would allocate outside the caller's arena.)
    RenderParams rp;
    rp.view = cam.view;
    rp.proj = cam.proj;
    rp.cull = Cull::none;
#if defined(FACETEX_CORE_ONLY)
    rp.shade = Shade::flat;
#else
    static const Texture white{1, 1, {0xffffffffu}};
    rp.shade = Shade::unlit;
    rp.texture = &white;
    rp.sampler.filter = Filter::nearest;
#endif
    rp.threads = threads;
    return rp;
}

BoundingSphere bounding_sphere(const std::vector<glm::vec3>& positions) {
    assert(!positions.empty());
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const auto& p : positions) {
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
    }
    BoundingSphere s;
    s.centre = (lo + hi) * 0.5;
    s.half = (hi - lo) * 0.5;
    s.radius = std::sqrt(((s.half.x * s.half.x) + (s.half.y * s.half.y)) + (s.half.z * s.half.z));
    return s;
}

#if !defined(FACETEX_CORE_ONLY)  // pinhole cameras (pinhole.cpp) are not in the core
Camera camera_from_pinhole(const PinholeCamera& pc, const glm::dvec3& centre, double radius) {
    Camera c;
    c.width = pc.width;
    c.height = pc.height;
    double vm[16];
    pinhole_to_gl_view(pc, vm);
    for (int i = 0; i < 16; ++i) c.view[i / 4][i % 4] = static_cast<float>(vm[i]);
    // Distance of the mesh centre along the optical axis bounds near and far.
    const double zc = -((((pc.R[2][0] * centre.x) + (pc.R[2][1] * centre.y)) + (pc.R[2][2] * centre.z)) + pc.t[2]);
    const double n = std::max(zc - (1.5 * radius), zc / 100.0), f = zc + (1.5 * radius);
    const double W = pc.width, H = pc.height;
    glm::dmat4 P(0.0);
    P[0][0] = (2.0 * pc.fx) / W;
    P[1][1] = (2.0 * pc.fy) / H;
    P[2][0] = 1.0 - ((2.0 * pc.cx) / W);
    P[2][1] = ((2.0 * pc.cy) / H) - 1.0;
    P[2][2] = -((f + n) / (f - n));
    P[2][3] = -1.0;
    P[3][2] = -((2.0 * f * n) / (f - n));
    c.proj = glm::mat4(P);
    return c;
}
#endif

}  // namespace facetex
