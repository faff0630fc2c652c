// Synthetic captures (facetex/synth.hpp). Integer arithmetic after the rasterizer; noise from a fixed
// integer hash of (x, y, seed), never from a random-number library, so the bytes are the same everywhere.
#include "facetex/synth.hpp"

#include "facetex/camera.hpp"
#include "facetex/io.hpp"
#include "facetex/json.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/obj.hpp"
#include "facetex/raster.hpp"
#include "facetex/texture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/mat4x4.hpp>

namespace facetex {

namespace {

// The capture noise hash (SPEC §6.11 "a fixed integer hash of (x, y, seed)"). Not head.cpp's hash3 (SPEC §3.5,
// lowbias32's mix32 nested three times): the inputs are combined by multiply-xor and finalised with other
// constants, so the two are different functions that only share the xorshift-multiply shape; each one's bytes are
// in the golden captures / textures, so neither can serve for the other.
std::uint32_t noise_hash3(std::uint32_t x, std::uint32_t y, std::uint32_t s) {
    std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ s * 0xcb1ab31fu;
    h ^= h >> 15;
    h *= 0x2c1b3c6du;
    h ^= h >> 12;
    h *= 0x297a2d39u;
    h ^= h >> 15;
    return h;
}

// Integer noise in [-a, a] (a small), triangular-ish: sum of two uniform draws.
int noise(std::uint32_t x, std::uint32_t y, std::uint32_t s, int a) {
    if (a <= 0) return 0;
    const std::uint32_t h = noise_hash3(x, y, s);
    const int u = static_cast<int>(h & 0xFFFFu) % (a + 1), v = static_cast<int>(h >> 16) % (a + 1);
    return u - v;
}

std::uint8_t sat(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

Json camera_json(const Camera& c) {
    auto j = parse_json(camera_to_json(c));
    return j ? *j : Json::object();
}

// clip = proj·(view·[p 1]) in binary64, sums left to right (the bake's projection, SPEC §6.4).
glm::dvec4 project_point(const glm::dmat4& view, const glm::dmat4& proj, const glm::dvec3& p) {
    auto mul = [](const glm::dmat4& m, const glm::dvec4& v) {
        glm::dvec4 r;
        for (int k = 0; k < 4; ++k) r[k] = (((m[0][k] * v.x) + (m[1][k] * v.y)) + (m[2][k] * v.z)) + (m[3][k] * v.w);
        return r;
    };
    return mul(proj, mul(view, glm::dvec4(p, 1.0)));
}

// The truth views (SPEC §6.11) of `mesh` into `dir`: truth_YAW.png, truth_mask_YAW.png, truth_cameras.json;
// the cameras frame the box [bmin, bmax] (the synthesised mesh's, for the template too).
Status write_truth(const Mesh& mesh, const Texture& tex, const SynthOptions& o, const glm::vec3& bmin,
                   const glm::vec3& bmax, const std::string& dir) {
    const int S = o.size;
    Status st;
    Json tv = Json::array();
    for (double yaw : o.truth_yaws) {
        Camera cam = orbit_camera(bmin, bmax, yaw, 0.0, 0.0, o.fovy_deg, S, S);
        char name[32];
        std::snprintf(name, sizeof name, "%g", yaw);
        cam.name = name;
        Framebuffer fb(S, S, Rgba8{0, 0, 0, 0});
        st = draw_textured(mesh, tex, cam, fb, o.threads);
        if (!st) return st;
        Image rgb(S, S, 3), mask(S, S, 1);
        for (std::size_t i = 0, m = static_cast<std::size_t>(S) * S; i < m; ++i) {
            for (int k = 0; k < 3; ++k) rgb.data[i * 3 + static_cast<std::size_t>(k)] = fb.color.data[i * 4 + static_cast<std::size_t>(k)];
            mask.data[i] = fb.color.data[i * 4 + 3] ? 255 : 0;
        }
        const std::string f = std::string("truth_") + name + ".png", mf = std::string("truth_mask_") + name + ".png";
        st = save_png(dir + "/" + f, rgb.view());
        if (!st) return st;
        st = save_png(dir + "/" + mf, mask.view());
        if (!st) return st;
        Json j = camera_json(cam);
        j.set("file", Json::string(f));
        j.set("mask", Json::string(mf));
        j.set("yaw_deg", Json::number(yaw));
        tv.push(j);
    }
    Json td = Json::object();
    td.set("generator", Json::string(std::string("facetex synth ") + version()));
    td.set("views", tv);
    return write_file_atomic(dir + "/truth_cameras.json", td.dump() + "\n");
}

// Area-weighted vertex directions of `mesh` (binary64): per position the sum, in triangle order, of
// (p1 − p0) × (p2 − p0) of the triangles having it as a corner (not normalised).
std::vector<glm::dvec3> position_normals(const Mesh& mesh) {
    std::vector<glm::dvec3> acc(mesh.positions.size(), glm::dvec3(0.0));
    for (const Triangle& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.p[0]]), b(mesh.positions[t.p[1]]), c(mesh.positions[t.p[2]]);
        const glm::dvec3 e1 = b - a, e2 = c - a;
        const glm::dvec3 n((e1.y * e2.z) - (e1.z * e2.y), (e1.z * e2.x) - (e1.x * e2.z), (e1.x * e2.y) - (e1.y * e2.x));
        for (int k = 0; k < 3; ++k) acc[t.p[k]] = acc[t.p[k]] + n;
    }
    return acc;
}

double dot3d(const glm::dvec3& a, const glm::dvec3& b) { return ((a.x * b.x) + (a.y * b.y)) + (a.z * b.z); }

// SPEC §6.14: the template (mesh, material), its pins in every photo and its truth views.
Status write_template(const Mesh& mesh, const Texture& tex, const SynthOptions& o, const glm::vec3& bmin,
                      const glm::vec3& bmax, const std::vector<Camera>& photo_cams, const std::string& dir) {
    const TemplateOptions& to = *o.template_deform;
    Mesh tpl = deform_template(mesh, to.anchors, to.strength);
    Material mat;
    mat.name = "skin";
    mat.Kd = glm::vec3(1.0f);
    mat.has_Kd = true;
    mat.maps.emplace_back("map_Kd", to.texture_file);
    tpl.materials = {mat};
    for (auto& t : tpl.triangles) t.material = 0;
    ObjWriteOptions wo;
    wo.mtl_name = "template.mtl";
    Status st = write_obj(dir + "/template.obj", tpl, wo);
    if (!st) return st;
    // Pins: each pin vertex of the original mesh (the person) where it projects in each photo, when it is in
    // the photo, faces the camera (n·(eye − P) >= 0.25·|n|·|eye − P|) and nothing lies before it on the ray
    // from the eye (cast_ray, both sides; a hit at t < 1 − 2^-20 on a triangle without it as a corner).
    const std::vector<Index> pins = template_pin_vertices(mesh, to.anchors);
    const std::vector<glm::dvec3> normals = position_normals(mesh);
    Json views = Json::object();
    for (const Camera& cam : photo_cams) {
        const glm::dmat4 view(cam.view), proj(cam.proj);
        Json arr = Json::array();
        for (Index v : pins) {
            const glm::dvec3 P(mesh.positions[v]);
            const glm::dvec3 e = cam.eye - P;
            const double el = std::sqrt(dot3d(e, e)), nl = std::sqrt(dot3d(normals[v], normals[v]));
            if (!(dot3d(normals[v], e) >= (0.25 * nl) * el)) continue;
            const glm::dvec4 c = project_point(view, proj, P);
            if (!(c.w > 0.0)) continue;
            const double px = (((c.x / c.w) + 1.0) * 0.5) * static_cast<double>(cam.width);
            const double py = ((1.0 - (c.y / c.w)) * 0.5) * static_cast<double>(cam.height);
            if (!(px >= 0.0 && py >= 0.0 && px < cam.width && py < cam.height)) continue;
            const auto hit = cast_ray(mesh, cam.eye, P - cam.eye, false);
            if (hit && hit->t < 1.0 - 0x1p-20) {
                const Triangle& t = mesh.triangles[hit->triangle];
                if (t.p[0] != v && t.p[1] != v && t.p[2] != v) continue;
            }
            Json pin = Json::object();
            pin.set("vertex", Json::number(static_cast<double>(v)));
            pin.set("x", Json::number(px));
            pin.set("y", Json::number(py));
            arr.push(pin);
        }
        views.set(cam.name, arr);
    }
    Json doc = Json::object();
    doc.set("views", views);
    st = write_file_atomic(dir + "/template_pins.json", doc.dump() + "\n");
    if (!st) return st;
    st = make_directories(dir + "/template_truth");
    if (!st) return st;
    return write_truth(tpl, tex, o, bmin, bmax, dir + "/template_truth");
}

// The options' checks, each error naming what is wrong (SPEC §6.11).
Status check_synth_options(const Mesh& mesh, const Image& texture, const SynthOptions& o) {
    const std::size_t n = o.yaws.size();
    if (n == 0 || o.names.size() != n || o.gains.size() != n)
        return Error("synth: yaws, names and gains must have the same, non-zero count");
    if (o.size < 16 || o.size > 8192 || o.supersample < 1 || o.supersample > 4 || o.size * o.supersample > 16384)
        return Error("synth: size must be 16..8192 and supersample 1..4");
    bool textured = false;
    for (const Triangle& t : mesh.triangles)
        if (t.t[0] != kNoIndex && t.t[1] != kNoIndex && t.t[2] != kNoIndex) textured = true;
    if (!textured || texture.empty()) return Error("synth: the mesh needs texture coordinates and a texture");
    for (double g : o.gains)
        if (!(g > 0.0) || g > 4.0) return Error("synth: gains must be in (0, 4]");
    if (o.light && (o.light_dirs.empty() || !(o.ambient >= 0.0 && o.ambient <= 1.0) || !(o.diffuse >= 0.0 && o.diffuse <= 1.0)))
        return Error("synth: the light needs a direction and ambient, diffuse in [0, 1]");
    if (o.template_deform) {
        const double ts = o.template_deform->strength;
        if (!(ts >= 0.0 && ts <= 1.0)) return Error("synth: the template strength must be in [0, 1], got " + json_number(ts));
        const std::string bad = check_face_anchors(o.template_deform->anchors, mesh);
        if (!bad.empty()) return Error("synth: " + bad);
        if (o.template_deform->texture_file.empty()) return Error("synth: the template needs the texture's file name");
    }
    return Status::success();
}

// View v at K× the photo size: unlit and textured, or (o.light) Lambert with the view's camera-frame light
// turned into the world: l_world = Rᵀ·l_cam, R the view matrix' rotation (R_ik = view[k][i], column-major),
// sums in i order, binary64 (rounded to binary32 for the draw); *light_world receives it.
Status render_view(const Mesh& mesh, const Texture& tex, const SynthOptions& o, std::size_t v, const Camera& hi,
                   Framebuffer& fb, glm::dvec3* light_world) {
    *light_world = glm::dvec3(0.0);
    if (!o.light) return draw_textured(mesh, tex, hi, fb, o.threads);
    const glm::dvec3& lc = o.light_dirs[v % o.light_dirs.size()];
    const glm::dmat4 V(hi.view);
    for (int k = 0; k < 3; ++k) (*light_world)[k] = ((V[k][0] * lc.x) + (V[k][1] * lc.y)) + (V[k][2] * lc.z);
    RenderParams rp = textured_params(tex, hi, o.threads);
    rp.shade = Shade::lambert;
    rp.light_dir = glm::vec3(*light_world);
    rp.ambient = static_cast<float>(o.ambient);
    rp.diffuse = static_cast<float>(o.diffuse);
    return render(mesh, rp, fb);
}

// Box-filter the K×K samples of each photo pixel: colour = mean of the covered samples, alpha = covered share.
void box_filter(const Framebuffer& fb, int S, int K, Image& fg, Image& alpha) {
    fg = Image(S, S, 3), alpha = Image(S, S, 1);
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
            int sum[3] = {0, 0, 0}, cov = 0;
            for (int dy = 0; dy < K; ++dy)
                for (int dx = 0; dx < K; ++dx) {
                    const std::uint8_t* c = fb.color.pixel(x * K + dx, y * K + dy);
                    if (!c[3]) continue;
                    for (int k = 0; k < 3; ++k) sum[k] += c[k];
                    ++cov;
                }
            if (cov) for (int k = 0; k < 3; ++k) fg.pixel(x, y)[k] = static_cast<std::uint8_t>((sum[k] + cov / 2) / cov);
            alpha.pixel(x, y)[0] = static_cast<std::uint8_t>((cov * 255 + (K * K) / 2) / (K * K));
        }
}

// The soft shadow's darkening: the alpha box-blurred with radius r (columns, then rows; sums of integers).
std::vector<int> blurred_alpha(const Image& alpha, int S, int r) {
    std::vector<int> col(static_cast<std::size_t>(S) * S, 0), blur(static_cast<std::size_t>(S) * S, 0);
    for (int x = 0; x < S; ++x) {
        int acc = 0;
        for (int y = -r; y < S + r; ++y) {
            const int add = y + r < S && y + r >= 0 ? alpha.pixel(x, y + r)[0] : 0;
            const int sub = y - r - 1 >= 0 && y - r - 1 < S ? alpha.pixel(x, y - r - 1)[0] : 0;
            acc += add - sub;
            if (y >= 0 && y < S) col[static_cast<std::size_t>(y) * S + x] = acc;
        }
    }
    for (int y = 0; y < S; ++y) {
        int acc = 0;
        for (int x = -r; x < S + r; ++x) {
            const int add = x + r < S && x + r >= 0 ? col[static_cast<std::size_t>(y) * S + x + r] : 0;
            const int sub = x - r - 1 >= 0 && x - r - 1 < S ? col[static_cast<std::size_t>(y) * S + x - r - 1] : 0;
            acc += add - sub;
            if (x >= 0 && x < S) blur[static_cast<std::size_t>(y) * S + x] = acc / ((2 * r + 1) * (2 * r + 1));
        }
    }
    return blur;
}

// The photo: the foreground times the view's exposure over the green backdrop (vertical gradient (70,200,80)
// at the top to (40,170,60) at the bottom, luma noise ±3, darkened by the shadow: the blurred alpha shifted
// right-down by S/40), green spill on partly covered pixels, sensor noise ±1.
Image compose_photo(const Image& fg, const Image& alpha, const std::vector<int>& blur, int S, double gain, std::uint32_t seed) {
    const int off = std::max(1, S / 40);
    const int gq = static_cast<int>(std::floor(gain * 256.0 + 0.5));  // exposure in 1/256
    Image photo(S, S, 3);
    for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) {
            const int t = (y * 256) / S;
            int bg[3] = {70 - (30 * t) / 256, 200 - (30 * t) / 256, 80 - (20 * t) / 256};
            const int sx = x - off, sy = y - off;
            const int sh = (sx >= 0 && sy >= 0) ? blur[static_cast<std::size_t>(sy) * S + sx] : 0;  // 0..255
            const int nl = noise(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), seed, 3);
            for (int k = 0; k < 3; ++k) bg[k] = ((bg[k] * (256 - (sh * 90) / 255)) >> 8) + nl;
            const int a = alpha.pixel(x, y)[0];
            const std::uint8_t* f = fg.pixel(x, y);
            for (int k = 0; k < 3; ++k) {
                int c = (f[k] * gq + 128) >> 8;
                // Green spill on partly covered pixels: the foreground takes 30% of the backdrop's green excess.
                if (k == 1 && a < 255 && a > 0) c = c + ((bg[1] - std::max(bg[0], bg[2])) * 3) / 10;
                const int sn = noise(static_cast<std::uint32_t>(x) * 3u + static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(y), seed + 7u, 1);
                photo.pixel(x, y)[k] = sat(((sat(c) * a + bg[k] * (255 - a) + 127) / 255) + sn);
            }
        }
    return photo;
}

// cameras.json's entry for one view.
Json view_json(const Camera& cam, const SynthOptions& o, std::size_t v, const std::string& file, const glm::dvec3& light_world) {
    Json j = camera_json(cam);
    j.set("file", Json::string(file));
    j.set("matte", Json::string("matte/" + file));
    j.set("yaw_deg", Json::number(o.yaws[v]));
    j.set("gain", Json::number(o.gains[v]));
    if (o.light) {  // stated like the lps_lit captures' (the bake never reads them)
        Json lw = Json::array();
        for (int k = 0; k < 3; ++k) lw.push(Json::number(static_cast<double>(static_cast<float>(light_world[k]))));
        j.set("light_dir_world", lw);
        j.set("ambient", Json::number(o.ambient));
        j.set("diffuse", Json::number(o.diffuse));
    }
    return j;
}

}  // namespace

Status synthesize_capture(const Mesh& mesh, const Image& texture, const SynthOptions& o, const std::string& dir) {
    if (Status st = check_synth_options(mesh, texture, o); !st) return st;
    for (const char* sub : {"", "/matte", "/truth"}) {
        Status s = make_directories(dir + sub);
        if (!s) return s;
    }
    glm::vec3 bmin(1e30f), bmax(-1e30f);
    for (const auto& p : mesh.positions) {
        bmin = glm::min(bmin, p);
        bmax = glm::max(bmax, p);
    }
    const Texture tex = make_texture(texture.view());
    const int S = o.size, K = o.supersample, SK = S * K;
    Json views = Json::array();
    std::vector<Camera> photo_cams;
    for (std::size_t v = 0; v < o.yaws.size(); ++v) {
        const Camera hi = orbit_camera(bmin, bmax, o.yaws[v], 0.0, 0.0, o.fovy_deg, SK, SK);
        Camera cam = orbit_camera(bmin, bmax, o.yaws[v], 0.0, 0.0, o.fovy_deg, S, S);
        cam.name = o.names[v];
        photo_cams.push_back(cam);
        Framebuffer fb(SK, SK, Rgba8{0, 0, 0, 0});
        glm::dvec3 light_world(0.0);
        if (Status st = render_view(mesh, tex, o, v, hi, fb, &light_world); !st) return st;
        Image fg, alpha;
        box_filter(fb, S, K, fg, alpha);
        const Image photo = compose_photo(fg, alpha, blurred_alpha(alpha, S, std::max(1, S / 64)), S, o.gains[v], o.seed);
        const std::string file = o.names[v] + ".png";
        if (Status st = save_png(dir + "/" + file, photo.view()); !st) return st;
        if (Status st = save_png(dir + "/matte/" + file, alpha.view()); !st) return st;
        views.push(view_json(cam, o, v, file, light_world));
    }
    Json doc = Json::object();
    doc.set("generator", Json::string(std::string("facetex synth ") + version()));
    doc.set("conventions", Json::string("facetex camera JSON (README): OpenGL view/proj, column-major; row 0 = top"));
    doc.set("views", views);
    Status st = write_file_atomic(dir + "/cameras.json", doc.dump() + "\n");
    if (!st) return st;
    // Ground truth: unlit, gain 1, black background, no supersampling; mask = pixel centre covered.
    st = write_truth(mesh, tex, o, bmin, bmax, dir + "/truth");
    if (!st || !o.template_deform) return st;
    return write_template(mesh, tex, o, bmin, bmax, photo_cams, dir);
}

}  // namespace facetex
