// Scene files (SPEC.md §7.6): the world transform of a draw, loading a scene's meshes and textures, and the
// draw loop (the reader and writer are scene_file.cpp).
#include "scene.hpp"

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/obj.hpp"
#include "facetex/path.hpp"

#include <cmath>
#include <map>

namespace facetex::scene {

Mesh transform_mesh(const Mesh& m, const glm::mat4& model) {
    Mesh out = m;
    for (glm::vec3& p : out.positions) p = glm::vec3(mat_mul_vec(model, glm::vec4(p, 1.0f)));
    if (!out.normals.empty()) {
        // Normals by the cofactor matrix (det · M⁻ᵀ) of the 3×3 part, columns c0, c1, c2 of M:
        // n' = (n.x·(c1×c2) + n.y·(c2×c0)) + n.z·(c0×c1), negated when det = c0·(c1×c2) < 0, so n' points
        // like M⁻ᵀ·n; shading normalises it (§5.7), so the scale of det does not matter.
        const glm::vec3 c0(model[0]), c1(model[1]), c2(model[2]);
        auto cross = [](const glm::vec3& a, const glm::vec3& b) {
            return glm::vec3((a.y * b.z) - (a.z * b.y), (a.z * b.x) - (a.x * b.z), (a.x * b.y) - (a.y * b.x));
        };
        const glm::vec3 k0 = cross(c1, c2), k1 = cross(c2, c0), k2 = cross(c0, c1);
        const float det = ((c0.x * k0.x) + (c0.y * k0.y)) + (c0.z * k0.z);
        const float sign = det < 0.0f ? -1.0f : 1.0f;
        for (glm::vec3& n : out.normals) {
            glm::vec3 r;
            for (int k = 0; k < 3; ++k) r[k] = sign * (((n.x * k0[k]) + (n.y * k1[k])) + (n.z * k2[k]));
            n = r;
        }
    }
    return out;
}

RenderParams LoadedScene::part_params(std::size_t k, int threads) const {
    RenderParams rp = spec.params;
    rp.view = camera.view;
    rp.proj = camera.proj;
    rp.texture = parts[k].texture;
    rp.threads = threads;
    return rp;
}

namespace {

// The file name of a map_Kd statement's text: its last whitespace-separated word (the options, e.g.
// "-s 1 1 1", come first).
std::string map_file(const std::string& text) {
    std::size_t e = text.find_last_not_of(" \t\r");
    if (e == std::string::npos) return std::string();
    std::size_t b = text.find_last_of(" \t", e);
    return text.substr(b == std::string::npos ? 0 : b + 1, e - (b == std::string::npos ? 0 : b + 1) + 1);
}

}  // namespace

Result<LoadedScene> load_scene_resources(SceneSpec spec) {
    LoadedScene ls;
    std::map<std::string, const Texture*> by_path;  // each texture file loaded once (ordered map: no hash order)
    auto texture = [&](const std::string& path) -> Result<const Texture*> {
        auto it = by_path.find(path);
        if (it != by_path.end()) return it->second;
        auto img = load_image(path);
        if (!img) return img.error();
        ls.textures.push_back(make_texture(img->view()));
        by_path[path] = &ls.textures.back();
        return &ls.textures.back();
    };
    std::vector<glm::vec3> all;
    for (std::size_t d = 0; d < spec.draws.size(); ++d) {
        const DrawSpec& ds = spec.draws[d];
        auto mesh = load_obj(ds.mesh);
        if (!mesh) return mesh.error();
        Mesh world = ds.has_model ? transform_mesh(*mesh, ds.model) : std::move(*mesh);
        all.insert(all.end(), world.positions.begin(), world.positions.end());
        // Per-material parts when the draw names no texture and some material has a map_Kd: one part per
        // material in Mesh::materials order (−1, no material, first), its triangles in file order.
        bool any_map = false;
        for (const Material& m : world.materials) any_map = any_map || m.map("map_Kd");
        if (ds.texture || !any_map) {
            Part p;
            p.draw = d;
            if (ds.texture) {
                auto t = texture(*ds.texture);
                if (!t) return t.error();
                p.texture = *t;
                p.texture_path = *ds.texture;
            }
            p.mesh = std::move(world);
            ls.parts.push_back(std::move(p));
            continue;
        }
        for (int mat = -1; mat < int(world.materials.size()); ++mat) {
            Part p;
            p.draw = d;
            p.mesh = world;
            p.mesh.triangles.clear();
            p.mesh.lines.clear();
            p.mesh.points.clear();
            for (const Triangle& t : world.triangles)
                if (t.material == mat) p.mesh.triangles.push_back(t);
            if (p.mesh.triangles.empty()) continue;
            const std::string* map = mat >= 0 ? world.materials[std::size_t(mat)].map("map_Kd") : nullptr;
            if (map) {
                const std::string path = join_path(dir_name(ds.mesh), map_file(*map));
                auto t = texture(path);
                if (!t) return t.error();
                p.texture = *t;
                p.texture_path = path;
            }
            ls.parts.push_back(std::move(p));
        }
    }
    if (spec.camera) {
        ls.camera = *spec.camera;
        if (spec.size) ls.camera.width = spec.size->first, ls.camera.height = spec.size->second;
    } else {
        auto c = scene_camera(all, std::string(), std::string(), spec.size, spec.orbit);
        if (!c) return Error(spec.file, c.error().message);
        ls.camera = *c;
    }
    ls.spec = std::move(spec);
    return Result<LoadedScene>(std::move(ls));
}

Result<LoadedScene> open_scene(const std::string& path) {
    auto s = load_scene(path);
    if (!s) return s.error();
    return load_scene_resources(std::move(*s));
}

Status render_scene(const LoadedScene& s, Framebuffer& fb, int threads, bool reference, SceneAttributes* attrs,
                    RenderStats* stats) {
    fb = Framebuffer(s.camera.width, s.camera.height, s.spec.background);
    if (attrs) {
        attrs->attrs.width = fb.width();
        attrs->attrs.height = fb.height();
        attrs->attrs.values.assign(std::size_t(fb.width()) * std::size_t(fb.height()) * AttributeExport::kChannels,
                                   std::nanf(""));
        attrs->part.assign(std::size_t(fb.width()) * std::size_t(fb.height()), SceneAttributes::kNoPart);
        attrs->triangle.assign(attrs->part.size(), kNoIndex);
        attrs->frag_pixel.clear(), attrs->frag_triangle.clear(), attrs->frag_part.clear(), attrs->frag_values.clear();
        attrs->prims.clear(), attrs->prim_part.clear();
    }
    Rasterizer rast;
    for (std::size_t k = 0; k < s.parts.size(); ++k) {
        const RenderParams rp = s.part_params(k, threads);
        RenderStats st1;
        Status st;
        if (attrs) {
            AttributeExport a;
            a.log_fragments = rp.blend == Blend::alpha;
            a.log_primitives = attrs->log_primitives;
            st = render_reference(s.parts[k].mesh, rp, fb, &st1, &a);
            attrs->prims.insert(attrs->prims.end(), a.primitives.begin(), a.primitives.end());
            attrs->prim_part.resize(attrs->prims.size(), std::uint32_t(k));
            attrs->frag_pixel.insert(attrs->frag_pixel.end(), a.fragment_pixel.begin(), a.fragment_pixel.end());
            attrs->frag_triangle.insert(attrs->frag_triangle.end(), a.fragment_triangle.begin(), a.fragment_triangle.end());
            attrs->frag_part.resize(attrs->frag_pixel.size(), std::uint32_t(k));
            attrs->frag_values.insert(attrs->frag_values.end(), a.fragment_values.begin(), a.fragment_values.end());
            // The last writer wins: part k's non-NaN pixels replace what earlier parts left (parts run in order).
            for (std::size_t i = 0; i < attrs->part.size(); ++i) {
                const float* src = &a.values[i * AttributeExport::kChannels];
                if (std::isnan(src[0])) continue;
                std::copy(src, src + AttributeExport::kChannels, &attrs->attrs.values[i * AttributeExport::kChannels]);
                attrs->part[i] = std::uint32_t(k);
                attrs->triangle[i] = fb.triangle_id[i];
            }
        } else if (reference) {
            st = render_reference(s.parts[k].mesh, rp, fb, &st1);
        } else {
            st = rast.draw(s.parts[k].mesh, rp, fb, &st1);
        }
        if (!st) return Error(s.spec.draws[s.parts[k].draw].mesh, st.error().file + ": " + st.error().message);
        if (stats) {
            stats->triangles_in += st1.triangles_in;
            stats->triangles_clipped += st1.triangles_clipped;
            stats->triangles_setup += st1.triangles_setup;
            stats->triangles_culled += st1.triangles_culled;
        }
    }
    return Status::success();
}

}  // namespace facetex::scene
