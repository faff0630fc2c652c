// Scene files (SPEC.md §7.6): one JSON document holding everything `facetex render` takes — meshes and
// textures (paths relative to the file), camera or orbit, size, the scene words, light, depth test,
// background — plus several draws, each a mesh with a model matrix and its own texture or its MTL's map_Kd
// per material, drawn in order into one framebuffer. Read by `facetex render --scene`, `facetex verify`,
// `facetex scenes export`, `facetex-gl --scene` and `facetex-oracle` (target facetex_scene: these sources
// build once and link into each program; the library itself never sees a scene word, SPEC's "modes parsed
// once at the edge").
#pragma once

#include "scene_words.hpp"

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/json.hpp"
#include "facetex/mesh.hpp"
#include "facetex/raster.hpp"

#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace facetex::scene {

// One entry of "draws" (or the top-level "mesh"/"texture"/"model" of a one-draw scene). Paths are resolved
// against the scene file's folder.
struct DrawSpec {
    std::string mesh;
    std::optional<std::string> texture;  // absent: each material's map_Kd (relative to the OBJ's folder)
    glm::mat4 model{1.0f};               // column-major m[col][row]; last row 0 0 0 1 (checked)
    bool has_model = false;
};

// A scene file as read: every member checked (types, ranges, words), nothing loaded yet.
struct SceneSpec {
    std::string file;  // the scene file's path as given ("<memory>" for parse_scene without one)
    std::vector<DrawSpec> draws;
    std::optional<Camera> camera;  // "camera": an explicit camera object (its size replaced by "size")
    OrbitSpec orbit;               // "orbit" (defaults: yaw 0, pitch 0, dist 0 = frame, fov 30)
    std::optional<std::pair<int, int>> size;
    cli::SceneWords words;  // filter, wrap, cull, shade as written (defaults: render's)
    RenderParams params;    // the words applied, light, flat colour, depth test, wireframe; no camera/texture
    Rgba8 background{0, 0, 0, 0};
};

// Parses a scene document. `file` names the document in errors and its folder resolves relative paths.
// Errors (file:line:column of the offending value, messages in SPEC.md §7.6): unknown members, wrong types,
// values out of range, unknown words, both "mesh" and "draws" or neither, both "camera" and "orbit".
Result<SceneSpec> parse_scene(const Json& doc, const std::string& file);
Result<SceneSpec> load_scene(const std::string& path);

// One raster call of a loaded scene: the triangles of one draw that share a texture (one per material with
// a map_Kd when the draw names no texture), positions and normals already in world coordinates.
struct Part {
    Mesh mesh;
    const Texture* texture = nullptr;  // into LoadedScene::textures, or none
    std::string texture_path;          // the file it came from ("" for none)
    std::size_t draw = 0;              // index into SceneSpec::draws
};

struct LoadedScene {
    // Move-only: Part::texture points into `textures`, which a move keeps in place and a copy would not.
    LoadedScene() = default;
    LoadedScene(LoadedScene&&) = default;
    LoadedScene& operator=(LoadedScene&&) = default;
    LoadedScene(const LoadedScene&) = delete;
    LoadedScene& operator=(const LoadedScene&) = delete;

    SceneSpec spec;
    Camera camera;  // view, proj, width, height
    std::vector<Part> parts;
    std::deque<Texture> textures;  // stable addresses (Part::texture points here)
    // The RenderParams of part k: spec.params with the camera's view/proj and the part's texture.
    RenderParams part_params(std::size_t k, int threads) const;
};

// Loads the meshes and textures, applies the model matrices (§7.6: positions mat_mul_vec(model, [p 1]),
// normals by the cofactor matrix of the model's 3×3 times the sign of its determinant) and makes the camera
// (an orbit frames the bounding box of every draw's world positions). Errors name the file.
Result<LoadedScene> load_scene_resources(SceneSpec spec);
Result<LoadedScene> open_scene(const std::string& path);

// The attribute export of a whole scene: per pixel, the attributes of the last fragment written by any
// part (§5.9, the part that wrote it last), and that part's index (kNoPart where nothing was written).
struct SceneAttributes {
    static constexpr std::uint32_t kNoPart = 0xFFFFFFFFu;
    AttributeExport attrs;
    std::vector<std::uint32_t> part;      // width * height
    std::vector<std::uint32_t> triangle;  // width * height: the last writer's triangle (within its part), kNoIndex
    // With blending (SPEC.md §5.13) every fragment matters, not only the last: the fragment log of every part
    // in order (AttributeExport's log: pixel, triangle, 15 channels) and each fragment's part. Empty otherwise.
    std::vector<std::uint32_t> frag_pixel, frag_triangle, frag_part;
    std::vector<float> frag_values;
    // Set before render_scene: also the primitive log of every part in order (AttributeExport::primitives)
    // and each primitive's part — what `facetex verify --subpixel-bits N` (N < 8) judges with.
    bool log_primitives = false;
    std::vector<AttributeExport::Primitive> prims;
    std::vector<std::uint32_t> prim_part;
};

// Draws every part in order into a framebuffer cleared to the background (the fast path, or the reference
// path with `attrs` filled when given). Bytes are identical either way (SPEC.md §5).
Status render_scene(const LoadedScene& s, Framebuffer& fb, int threads, bool reference, SceneAttributes* attrs = nullptr,
                    RenderStats* stats = nullptr);

// The world transform of one draw (§7.6), exposed for tests and mistake injection.
Mesh transform_mesh(const Mesh& m, const glm::mat4& model);

// The scene of a `facetex render` argument list (MESH.obj then its options: --texture, --camera,
// --camera-json [--view], --size, --filter, --wrap, --cull, --shade, --light, --color, --background,
// --lequal, --wireframe), or of `--scene S.json` alone: what the oracle harness's scenes become in scene
// files. Paths are kept as given. Errors name the option.
Result<SceneSpec> scene_from_args(const std::vector<std::string>& args);

// A scene file's text (SPEC.md §7.6), members in a fixed order, every word written out, matrices with the
// shortest binary32 round-trip digits. mesh_names[d] / texture_names[d] ("" = none) replace the draws'
// paths (the exporter writes names relative to the scene's folder).
std::string scene_to_json(const SceneSpec& s, const std::vector<std::string>& mesh_names,
                          const std::vector<std::string>& texture_names);

}  // namespace facetex::scene
