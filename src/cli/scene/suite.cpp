// The oracle's scene suite (suite.hpp), moved from tools/gl/oracle_main.cpp so `facetex scenes export`
// writes the same scenes the harness runs.
#include "suite.hpp"

#include "facetex/camera.hpp"
#include "facetex/detmath.hpp"
#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/shapes.hpp"

#include <sys/stat.h>

#include <cstdint>

namespace facetex::scene {
namespace {

// Deterministic jitter in [−1, 1) (a 32-bit LCG; no <random>, whose distributions are not portable).
struct Lcg {
    std::uint32_t s;
    float next() {
        s = s * 1664525u + 1013904223u;
        return static_cast<float>(static_cast<double>(s >> 8) / 8388608.0 - 1.0);
    }
};


Mesh grid_mesh(int nx, int ny, float jitter, std::uint32_t seed) {
    Mesh m;
    Lcg r{seed};
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            const bool border = i == 0 || j == 0 || i == nx || j == ny;
            const float jx = border ? 0.0f : jitter * r.next(), jy = border ? 0.0f : jitter * r.next();
            const float x = -1.0f + 2.0f * (float(i) + jx) / float(nx), y = -1.0f + 2.0f * (float(j) + jy) / float(ny);
            m.positions.emplace_back(x, y, 0.15f * r.next());
            m.texcoords.emplace_back((x + 1.0f) * 0.5f, (y + 1.0f) * 0.5f, 0.0f);
        }
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Index a = Index(j * (nx + 1) + i), b = a + 1, c = a + Index(nx + 1) + 1, d = a + Index(nx + 1);
            const bool flip = ((i + j) & 1) != 0;  // alternate diagonals
            const Index t0[3] = {a, b, flip ? d : c}, t1[3] = {flip ? b : a, c, d};
            for (const Index* t : {t0, t1}) {
                Triangle tri;
                for (int k = 0; k < 3; ++k) tri.p[k] = tri.t[k] = t[k];
                m.triangles.push_back(tri);
            }
        }
    return m;
}

void set_quad_uv(Mesh& q, float u0, float v0, float u1, float v1) {
    q.texcoords = {{u0, v0, 0.0f}, {u1, v0, 0.0f}, {u1, v1, 0.0f}, {u0, v1, 0.0f}};
}


}  // namespace

Status write_suite(const std::string& dir, std::vector<SuiteScene>& suite, const std::string& data) {
    Status st;
    auto file = [&](const std::string& n) { return dir + "/" + n; };
    // Textures (odd sizes).
    if (!(st = save_png(file("grad37x29.png"), make_gradient_texture(37, 29).view()))) return st;
    if (!(st = save_png(file("grad64x48.png"), make_gradient_texture(64, 48).view()))) return st;
    if (!(st = save_png(file("checker64.png"), make_checkerboard(64, 64, 4, {230, 40, 30, 255}, {20, 60, 220, 255}).view()))) return st;
    if (!(st = save_png(file("checker509x383.png"), make_checkerboard(509, 383, 1, {255, 255, 255, 255}, {0, 0, 0, 255}).view()))) return st;
    {
        Image t(5, 3, 4);  // strong contrasts for magnification
        const std::uint8_t px[15][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}, {0, 255, 255},
                                        {255, 0, 255}, {255, 255, 255}, {0, 0, 0}, {128, 64, 32}, {32, 64, 128},
                                        {10, 200, 90}, {250, 130, 7}, {77, 77, 77}, {190, 20, 160}, {5, 250, 250}};
        for (int i = 0; i < 15; ++i) {
            for (int c = 0; c < 3; ++c) t.data[std::size_t(i) * 4 + std::size_t(c)] = px[i][c];
            t.data[std::size_t(i) * 4 + 3] = 255;
        }
        if (!(st = save_png(file("rgb5x3.png"), t.view()))) return st;
    }
    {
        Image t(13, 11, 4);
        Lcg r{7};
        for (auto& b : t.data) b = static_cast<std::uint8_t>((r.next() + 1.0f) * 127.9f);
        for (std::size_t i = 3; i < t.data.size(); i += 4) t.data[i] = 255;
        if (!(st = save_png(file("noise13x11.png"), t.view()))) return st;
    }
    // Meshes.
    if (!(st = write_obj(file("grid.obj"), grid_mesh(9, 7, 0.35f, 11)))) return st;
    {
        // Slivers: a fan around the centre whose angular steps shrink geometrically (down to ~0.01°), plus
        // needles one sub-pixel wide; vertex colours.
        Mesh m;
        m.positions.emplace_back(0.0f, 0.0f, 0.0f);
        m.colors.emplace_back(1.0f, 1.0f, 1.0f);
        double ang = 0.0, step = 40.0;
        const int n = 48;
        for (int i = 0; i <= n; ++i) {
            m.positions.emplace_back(static_cast<float>(0.95 * det_cos_deg(ang)), static_cast<float>(0.95 * det_sin_deg(ang)), 0.0f);
            m.colors.emplace_back(float(i % 3 == 0), float(i % 3 == 1), float(i % 3 == 2) * 0.5f + 0.25f);
            ang += step;
            step *= 0.82;
        }
        for (int i = 1; i <= n; ++i) {
            Triangle t;
            t.p[0] = 0;
            t.p[1] = Index(i);
            t.p[2] = Index(i + 1);
            m.triangles.push_back(t);
        }
        for (int k = 0; k < 6; ++k) {  // needles
            const Index b = Index(m.positions.size());
            const float y = -0.9f + 0.07f * float(k), w = 0.0005f * float(k + 1);
            m.positions.emplace_back(-0.95f, y, 0.0f);
            m.positions.emplace_back(0.95f, y + w, 0.0f);
            m.positions.emplace_back(0.95f, y + 2.0f * w + 0.004f, 0.0f);
            for (int c = 0; c < 3; ++c) m.colors.emplace_back(0.9f, 0.5f, float(c) * 0.4f);
            Triangle t;
            t.p[0] = b;
            t.p[1] = b + 1;
            t.p[2] = b + 2;
            m.triangles.push_back(t);
        }
        if (!(st = write_obj(file("slivers.obj"), m))) return st;
    }
    {
        // Ground plane 20 × 20 around and behind the camera: many triangles cross the near plane.
        Mesh g = grid_mesh(8, 8, 0.0f, 3);
        for (auto& p : g.positions) p = glm::vec3(p.x * 10.0f, 0.0f, -p.y * 10.0f);
        for (auto& t : g.texcoords) t = glm::vec3(t.x * 8.0f, t.y * 8.0f, 0.0f);
        if (!(st = write_obj(file("ground.obj"), g))) return st;
        if (!(st = save_camera(file("near.json"), make_camera({0.3, 0.6, 2.0}, {0.0, 0.0, -6.0}, {0.0, 1.0, 0.0},
                                                              70.0, 0.25, 40.0, 160, 120))))
            return st;
    }
    {
        // Guard band: triangles reaching ~200 view widths outside the frustum on every side.
        Mesh m;
        m.positions = {{-400.0f, -3.0f, 0.0f}, {400.0f, -2.0f, 0.0f}, {0.2f, 500.0f, 0.0f},
                       {-0.5f, -0.5f, 0.1f}, {300.0f, 0.4f, 0.1f}, {-0.3f, -350.0f, 0.1f}};
        m.texcoords = {{0.0f, 0.0f, 0.0f}, {40.0f, 0.0f, 0.0f}, {20.0f, 50.0f, 0.0f},
                       {0.4f, 0.4f, 0.0f}, {30.0f, 0.5f, 0.0f}, {0.45f, -35.0f, 0.0f}};
        for (Index b : {Index(0), Index(3)}) {
            Triangle t;
            for (int k = 0; k < 3; ++k) t.p[k] = t.t[k] = b + Index(k);
            m.triangles.push_back(t);
        }
        if (!(st = write_obj(file("guard.obj"), m))) return st;
        if (!(st = save_camera(file("front.json"), make_camera({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0},
                                                               40.0, 0.5, 20.0, 117, 91))))
            return st;
    }
    {
        Mesh q = make_quad({-1.0f, -1.0f, 0.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f});
        if (!(st = write_obj(file("quad.obj"), q))) return st;
        set_quad_uv(q, -1.25f, -0.6f, 2.75f, 1.9f);
        if (!(st = write_obj(file("quad_wrap.obj"), q))) return st;
    }
    {
        Mesh s = make_uv_sphere(48, 32, 1.0f);
        if (!(st = write_obj(file("sphere.obj"), s))) return st;
        // Two interpenetrating tilted quads (depth test along the intersection line), vertex colours.
        Mesh a = make_quad({-1.0f, -0.8f, -0.5f}, {2.0f, 0.0f, 1.0f}, {0.0f, 1.6f, 0.0f});
        Mesh b = make_quad({-1.0f, -0.7f, 0.45f}, {2.0f, 0.0f, -0.9f}, {0.0f, 1.5f, 0.1f});
        a.colors = {{1, 0, 0}, {1, 1, 0}, {1, 0.5f, 0}, {0.5f, 0, 0}};
        b.colors = {{0, 0, 1}, {0, 1, 1}, {0, 0.5f, 1}, {0, 0, 0.5f}};
        append_mesh(a, b);
        if (!(st = write_obj(file("crossing.obj"), a))) return st;
    }

    // The features of SPEC.md §5.11-5.13: a floor receding to 190 units (minified far away: every mip level
    // is sampled; magnified near the camera), an RGB texture of odd size, two RGBA textures for blending
    // (alpha 70..250, so a blended pixel's alpha over a background alpha of 0 stays ≥ 19: coverage).
    {
        Mesh floor = make_quad({-20.0f, 0.0f, 10.0f}, {40.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -200.0f});
        for (glm::vec3& t : floor.texcoords) t = glm::vec3(t.x * 10.0f, t.y * 50.0f, 0.0f);
        if (!(st = write_obj(file("floor.obj"), floor))) return st;
        if (!(st = save_camera(file("floor_cam.json"), make_camera({0.3, 1.0, 2.0}, {0.0, 0.1, -3.0}, {0.0, 1.0, 0.0},
                                                                   50.0, 0.5, 250.0, 79, 55))))
            return st;
        Image t(37, 23, 4);
        for (int j = 0; j < 23; ++j)
            for (int i = 0; i < 37; ++i) {
                std::uint8_t* p = &t.data[(std::size_t(j) * 37 + std::size_t(i)) * 4];
                p[0] = std::uint8_t((i * 7 + j * 3) % 256);
                p[1] = std::uint8_t((i * i + 5 * j) % 256);
                p[2] = std::uint8_t((255 - i * 6) & 255);
                p[3] = 255;
            }
        if (!(st = save_png(file("rgb37x23.png"), t.view()))) return st;
        for (int k = 0; k < 2; ++k) {
            const int w = k ? 11 : 19, h = k ? 17 : 13;
            Image a(w, h, 4);
            Lcg r{31u + std::uint32_t(k)};
            for (std::size_t i = 0; i < a.data.size(); i += 4) {
                for (int c = 0; c < 3; ++c) a.data[i + std::size_t(c)] = std::uint8_t((r.next() + 1.0f) * 127.9f);
                a.data[i + 3] = std::uint8_t(70 + int((r.next() + 1.0f) * 90.0f));
            }
            if (!(st = save_png(file(k ? "rgba11x17.png" : "rgba19x13.png"), a.view()))) return st;
        }
        // The floor in three materials by x: rgb37x23, noise13x11 (map_Kd), and one without a map.
        Mesh g = grid_mesh(6, 6, 0.0f, 9);
        for (auto& p : g.positions) p = glm::vec3(p.x * 20.0f, 0.0f, 10.0f - (p.y + 1.0f) * 100.0f);
        for (auto& tc : g.texcoords) tc = glm::vec3(tc.x * 10.0f, tc.y * 50.0f, 0.0f);
        for (const char* n : {"rgb", "noise", "plain"}) {
            Material m;
            m.name = n;
            g.materials.push_back(m);
        }
        g.materials[0].maps.emplace_back("map_Kd", "rgb37x23.png");
        g.materials[1].maps.emplace_back("map_Kd", "noise13x11.png");
        for (Triangle& tr : g.triangles) {
            const float cx = (g.positions[tr.p[0]].x + g.positions[tr.p[1]].x + g.positions[tr.p[2]].x) / 3.0f;
            tr.material = cx < -7.0f ? 0 : (cx < 7.0f ? 1 : 2);
        }
        ObjWriteOptions wo;
        wo.mtl_name = "floor_materials.mtl";
        if (!(st = write_obj(file("floor_materials.obj"), g, wo))) return st;
    }

    auto add = [&](SuiteScene s) { suite.push_back(std::move(s)); };
    add({"grid_shared_edges", {file("grid.obj"), "--texture", file("grad37x29.png"), "--camera", "yaw=23,pitch=-17",
                               "--size", "131x97"}});
    add({"slivers", {file("slivers.obj"), "--shade", "color", "--camera", "yaw=0,pitch=0", "--size", "123x89"}});
    add({"near_plane", {file("ground.obj"), "--texture", file("checker64.png"), "--filter", "nearest",
                        "--camera-json", file("near.json")}});
    add({"near_plane_bilinear", {file("ground.obj"), "--texture", file("checker64.png"), "--camera-json",
                                 file("near.json"), "--size", "97x131"}});
    add({"guard_band", {file("guard.obj"), "--texture", file("grad64x48.png"), "--camera-json", file("front.json")}});
    add({"magnify", {file("quad.obj"), "--texture", file("rgb5x3.png"), "--wrap", "clamp", "--camera",
                     "yaw=0,pitch=0,fov=40", "--size", "141x117"}});
    add({"magnify_nearest", {file("quad.obj"), "--texture", file("rgb5x3.png"), "--filter", "nearest", "--camera",
                             "yaw=9,pitch=4,fov=40", "--size", "141x117"}});
    add({"minify", {file("quad.obj"), "--texture", file("checker509x383.png"), "--camera", "yaw=31,pitch=12",
                     "--size", "67x53"}});
    for (const char* w : {"repeat", "clamp", "mirror"})
        for (const char* f : {"nearest", "bilinear"})
            add({std::string("wrap_") + w + "_" + f, {file("quad_wrap.obj"), "--texture", file("noise13x11.png"),
                                                       "--wrap", w, "--filter", f, "--camera", "yaw=-13,pitch=7",
                                                       "--size", "109x83"}});
    add({"sphere_cull_back", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--cull", "back", "--camera",
                              "yaw=30,pitch=20", "--size", "151x113"}});
    add({"sphere_cull_front_lequal", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--cull", "front",
                                      "--lequal", "--camera", "yaw=-50,pitch=-35", "--size", "113x151"}});
    add({"depth_crossing", {file("crossing.obj"), "--shade", "color", "--background", "10,20,30,0", "--camera",
                            "yaw=20,pitch=10", "--size", "127x101"}});
    add({"flat_color", {file("grid.obj"), "--shade", "flat", "--color", "90,180,45", "--camera", "yaw=-40,pitch=30",
                        "--size", "64x64"}});
    SuiteScene wire{"wireframe", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--wireframe", "--camera",
                             "yaw=10,pitch=15", "--size", "160x120"}};
    wire.native = false;  // the native pipeline has no wireframe overlay
    add(wire);
    SuiteScene lam{"sphere_lambert", {file("sphere.obj"), "--texture", file("grad64x48.png"), "--shade", "lambert",
                                 "--light", "1,1,2", "--camera", "yaw=30,pitch=20", "--size", "151x113"}};
    add(lam);
    add({"lambert_face_normals", {file("grid.obj"), "--shade", "lambert", "--color", "250,120,40", "--light",
                                  "-0.3,0.5,1", "--cull", "back", "--camera", "yaw=-25,pitch=35", "--size", "89x71"}});
    // Mipmaps (every mip filter, LOD bias and clamp) and sRGB (texture, target, both) on the receding floor.
    {
        const std::vector<std::string> fl = {file("floor.obj"), "--texture", file("rgb37x23.png"), "--camera-json",
                                             file("floor_cam.json")};
        struct FeatureScene {
            const char* name;
            std::vector<std::string> opts;
        };
        const FeatureScene fs[] = {
            {"mip_trilinear", {"--filter", "trilinear"}},
            {"mip_nearest_nearest", {"--filter", "nearest-mipmap-nearest", "--wrap", "mirror"}},
            {"mip_linear_nearest_bias", {"--filter", "linear-mipmap-nearest", "--lod-bias", "-0.75"}},
            {"mip_nearest_linear_clamp", {"--filter", "nearest-mipmap-linear", "--min-lod", "0.5", "--max-lod", "3.25"}},
            {"mip_trilinear_bias", {"--filter", "trilinear", "--lod-bias", "0.5"}},
            {"srgb_texture", {"--filter", "trilinear", "--srgb", "texture"}},
            {"srgb_target", {"--srgb", "target"}},
            {"srgb_both_lambert", {"--filter", "trilinear", "--srgb", "both", "--shade", "lambert", "--light", "0.3,1,0.2"}},
        };
        for (const FeatureScene& f : fs) {
            SuiteScene sc{f.name, fl};
            sc.args.insert(sc.args.end(), f.opts.begin(), f.opts.end());
            add(sc);
        }
    }
    // Scene files (SPEC.md §7.6): several draws with model matrices, per-material textures.
    {
        // A 9×7 grid in three materials: the left third samples grad37x29 (map_Kd), the middle noise13x11, the
        // right third has a material without a map (the flat colour).
        Mesh g = grid_mesh(9, 7, 0.2f, 5);
        for (const char* n : {"left", "middle", "plain"}) {
            Material m;
            m.name = n;
            g.materials.push_back(m);
        }
        g.materials[0].maps.emplace_back("map_Kd", "grad37x29.png");
        g.materials[1].maps.emplace_back("map_Kd", "-clamp on noise13x11.png");
        for (Triangle& t : g.triangles) {
            const float cx = (g.positions[t.p[0]].x + g.positions[t.p[1]].x + g.positions[t.p[2]].x) / 3.0f;
            t.material = cx < -0.33f ? 0 : (cx < 0.33f ? 1 : 2);
        }
        ObjWriteOptions wo;
        wo.mtl_name = "materials.mtl";
        if (!(st = write_obj(file("materials.obj"), g, wo))) return st;
    }
    const std::string scene_files[][2] = {
        {"draws_models",
         "{\n  \"draws\": [\n"
         "    {\"mesh\": \"sphere.obj\", \"texture\": \"grad64x48.png\",\n"
         "     \"model\": [0.6, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 0.6, 0, -0.5, 0.1, 0, 1]},\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgb5x3.png\",\n"
         "     \"model\": [0.8, 0.3, 0, 0, -0.3, 0.8, 0, 0, 0, 0, 1, 0, 0.4, -0.2, -0.3, 1]},\n"
         "    {\"mesh\": \"crossing.obj\"}\n  ],\n"
         "  \"orbit\": {\"yaw\": 20, \"pitch\": 10, \"fov\": 40},\n  \"size\": [123, 97],\n"
         "  \"wrap\": \"clamp\",\n  \"depth_test\": \"lequal\",\n  \"background\": [10, 20, 30, 0]\n}\n"},
        {"draws_materials",
         "{\n  \"draws\": [\n"
         "    {\"mesh\": \"materials.obj\", \"model\": [1, 0, 0, 0, 0, 0.8, -0.3, 0, 0, 0.3, 0.8, 0, 0, 0, 0, 1]},\n"
         "    {\"mesh\": \"materials.obj\", \"model\": [-0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0.3, 0.2, 0.4, 1]}\n"
         "  ],\n  \"orbit\": {\"yaw\": -15, \"pitch\": 12},\n  \"size\": [111, 87],\n  \"filter\": \"nearest\",\n"
         "  \"color\": [90, 180, 45]\n}\n"},
        {"draws_lambert_model",
         "{\n  \"mesh\": \"sphere.obj\",\n  \"texture\": \"grad64x48.png\",\n"
         "  \"model\": [1.2, 0.3, 0, 0, -0.2, 0.7, 0.1, 0, 0, 0, 0.9, 0, 0.1, 0, 0, 1],\n"
         "  \"orbit\": {\"yaw\": 35, \"pitch\": -20},\n  \"size\": [97, 89],\n  \"shade\": \"lambert\",\n"
         "  \"cull\": \"back\",\n  \"light\": [1, 0.5, 2]\n}\n"},
        // Alpha blending (SPEC.md §5.13): three textured quads with alpha, each nearer than the last, drawn
        // in order (the order matters: drawn the other way the depth test keeps only the nearest).
        {"blend_draws",
         "{\n  \"draws\": [\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgba19x13.png\",\n"
         "     \"model\": [0.8, 0, 0, 0, 0, 0.8, 0, 0, 0, 0, 1, 0, -0.3, -0.2, 0, 1]},\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgba11x17.png\",\n"
         "     \"model\": [0.7, 0.2, 0, 0, -0.2, 0.7, 0, 0, 0, 0, 1, 0, 0.25, 0.15, 0.1, 1]},\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgba19x13.png\",\n"
         "     \"model\": [0.5, 0, 0, 0, 0, 0.9, 0, 0, 0, 0, 1, 0, 0.1, -0.1, 0.2, 1]}\n  ],\n"
         "  \"orbit\": {\"yaw\": 8, \"pitch\": 5, \"fov\": 40},\n  \"size\": [97, 73],\n  \"blend\": \"alpha\"\n}\n"},
        {"blend_draws_srgb",
         "{\n  \"draws\": [\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgba11x17.png\",\n"
         "     \"model\": [0.9, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 1, 0, 0, -0.3, 0, 1]},\n"
         "    {\"mesh\": \"quad.obj\", \"texture\": \"rgba19x13.png\",\n"
         "     \"model\": [0.6, -0.3, 0, 0, 0.3, 0.6, 0, 0, 0, 0, 1, 0, 0.2, 0.2, 0.15, 1]}\n  ],\n"
         "  \"orbit\": {\"yaw\": -10, \"pitch\": 8, \"fov\": 40},\n  \"size\": [83, 67],\n  \"filter\": \"trilinear\",\n"
         "  \"srgb\": \"both\",\n  \"blend\": \"alpha\"\n}\n"},
        // Several usemtl with per-material maps, mipmapped and sRGB.
        {"materials_mip_srgb",
         "{\n  \"mesh\": \"floor_materials.obj\",\n  \"camera\": {\"width\": 79, \"height\": 55, \"eye\": [0.3, 1, 2],"
         " \"target\": [0, 0.1, -3], \"fovy_deg\": 50, \"near\": 0.5, \"far\": 250},\n"
         "  \"filter\": \"trilinear\",\n  \"srgb\": \"texture\"\n}\n"},
    };
    for (const auto& sf : scene_files) {
        const std::string path = file(sf[0] + ".json");
        if (!(st = write_file_atomic(path, sf[1]))) return st;
        add({sf[0], {"--scene", path}});
    }
    if (!data.empty()) {
        struct stat sb;
        const std::string cow = data + "/meshes/spot/spot.obj";
        if (stat(cow.c_str(), &sb) == 0)
            add({"spot_cow", {cow, "--texture", data + "/meshes/spot/spot_texture_1024.png", "--cull", "back",
                              "--camera", "yaw=150,pitch=15", "--size", "256x256"}});
        const std::string lps = data + "/meshes/lee_perry_smith/LeePerrySmith.obj";
        const std::string cams = data + "/captures/lps_lit/truth/truth_cameras.json";
        if (stat(lps.c_str(), &sb) == 0 && stat(cams.c_str(), &sb) == 0)
            add({"lps_head", {lps, "--texture", data + "/meshes/lee_perry_smith/Map-COL.jpg", "--camera-json", cams,
                              "--view", "30", "--size", "384x384"}});
    }
    return Status::success();
}


}  // namespace facetex::scene
