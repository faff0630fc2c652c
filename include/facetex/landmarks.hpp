// facetex/landmarks.hpp — named points on a template mesh (landmark maps), rays cast into a mesh, and the face
// core that a map defines (SPEC.md §3.6).
//
// A landmark map names points of one mesh (same vertex and triangle ids):
//   {"scheme": "ibug68", "origin": "how the map was made (free text)",
//    "points": {"ibug_31": {"vertex": 123}, "ibug_37": {"triangle": 4567, "bary": [0.2, 0.3, 0.5]}, ...}}
// "scheme" is required ("ibug68": the 68 points of iBUG 300-W, ibug_1 … ibug_68, 1-based as in the iBUG
// annotation: 1–17 jaw, 18–27 brows, 28–36 nose, 37–42 the subject's right eye, 43–48 the left eye, 49–68
// mouth); "origin" is optional; any other member, a point that is neither a vertex nor a triangle with three
// finite barycentric weights, or a duplicate name is an error at its line:column. The map's ids are checked
// against a mesh by check_mesh_landmarks (a map is made for one mesh; loading it needs none).
//
// Code: src/camera/mesh_landmarks.cpp (map, rays), src/camera/face_core.cpp (face core).
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/json.hpp"
#include "facetex/mesh.hpp"
#include "facetex/project.hpp"

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace facetex {

// One named point: a vertex (vertex != kNoIndex) or a point of a triangle, bary the weights of its corners
// p[0], p[1], p[2] (binary64, as written in the file; not renormalised).
struct MeshPoint {
    std::string name;
    Index vertex = kNoIndex;
    Index triangle = kNoIndex;
    std::array<double, 3> bary{{0.0, 0.0, 0.0}};
};

struct MeshLandmarkMap {
    std::string scheme;          // "ibug68"
    std::string origin;          // how it was made ("" when the file has none)
    std::vector<MeshPoint> points;  // in file order
};

// Reads a map (format above). Errors: "landmark map: ..." at the offending value's line:column.
Result<MeshLandmarkMap> mesh_landmarks_from_json(const Json& j, const std::string& file);
Result<MeshLandmarkMap> load_mesh_landmarks(const std::string& path);
// The map as JSON (points in the map's order; numbers shortest round-trip), the inverse of the reader.
Json mesh_landmarks_to_json(const MeshLandmarkMap& map);
// Every id in range for `mesh` (vertex < positions, triangle < triangles); else an Error naming the point.
Status check_mesh_landmarks(const MeshLandmarkMap& map, const Mesh& mesh, const std::string& file);
// The point named `name`, or nullptr.
const MeshPoint* find_mesh_point(const MeshLandmarkMap& map, std::string_view name);
// Its position: the vertex, or Σ bary[k]·positions[p[k]] (k = 0, 1, 2 in order, binary64). Contract: in range.
glm::dvec3 mesh_point_position(const Mesh& mesh, const MeshPoint& p);

// ---------------------------------------------------------------------------------------------------------
// Pins resolved to template points (SPEC.md §3.3.1): a view of a pin file (project.hpp landmark_file_from_json) →
// one 3D point, pixel and label per pin, for fit_camera_points. Rules, in this order:
//   * a vertex pin is the mesh position of its vertex; a named pin NAME is the map's point NAME
//     (mesh_point_position: the vertex, or the triangle's barycentric point);
//   * a vertex pin overrides a named pin NAME of its view (the named pin is left out, its name listed in
//     `overridden`) when it carries the same name, or when the map's NAME is {"vertex": V} and the vertex pin
//     pins V: a pin placed by hand on a template vertex beats a detected one, wherever it is in the file;
//   * the map's points that the view does not name are simply not pinned (fewer pins, no error);
//   * labels: "vertex V" (unnamed vertex pin), "NAME (vertex V)" (named vertex pin), "NAME" (named pin).
// Errors, at the pin's line:column in `file`, "landmarks: view 'V' pin K (LABEL): " followed by
//   "vertex id V out of range (the mesh has N vertices)"
//   "a named pin needs the template's landmark map (--mesh-landmarks M.json)"
//   "'NAME' is not in the landmark map MAP_FILE"
//   "pixel (X, Y) is outside the WxH photo"      (a pin must lie in [0, W] x [0, H]; every pin is checked)
// and, at the file's "scheme" (when a view has a named pin and the file states one):
//   "landmarks: the pins' scheme is 'S' but the landmark map MAP_FILE is 'T'".
// Contract: `map` (when given) checked against `mesh` (check_mesh_landmarks); width, height > 0.
struct ResolvedPin {
    std::string label;
    Index vertex = kNoIndex;   // the vertex pin's vertex; kNoIndex for a named pin
    glm::dvec3 world{0.0};     // the template point, binary64
    glm::dvec2 pixel{0.0};     // continuous pixel coordinates
    double confidence = -1.0;  // as in the file (-1: none)
    std::int64_t line = 0, column = 0;  // the pin in the file
};
struct ResolvedView {
    std::string name;
    std::vector<ResolvedPin> pins;        // file order, overridden named pins left out
    std::size_t vertex_pins = 0;          // of pins: vertex pins
    std::size_t named_pins = 0;           // of pins: named pins (through the map)
    std::vector<std::string> overridden;  // the named pins a vertex pin replaced, file order
};
Result<ResolvedView> resolve_pins(const LandmarkFile& pins, const LandmarkView& view, const Mesh& mesh,
                                  const MeshLandmarkMap* map, const std::string& file, const std::string& map_file,
                                  int width, int height);
// Whether any view of the file has a named pin (one that needs a map).
bool pins_need_map(const LandmarkFile& pins);

// The ray through the centre of pixel (px, py) (image rows down, pixel (0, 0)'s centre at (0.5, 0.5)) of a
// camera: the points of NDC (x, y, −1) and (x, y, 1), x = 2·px/W − 1, y = 1 − 2·py/H, mapped back by the inverse
// of proj·view (binary64, the matrices widened from binary32); origin = the near point, dir = far − near.
void camera_pixel_ray(const Camera& cam, double px, double py, glm::dvec3& origin, glm::dvec3& dir);

// The nearest triangle a ray hits (Möller–Trumbore in binary64, t > 0; on equal t the lower triangle index),
// or nullopt. bary = (1 − u − v, u, v) for corners p[0], p[1], p[2]. front_only: only triangles whose
// counter-clockwise side faces the ray's origin (det = e1·(dir × e2) > 0), so a ray through a hole in a
// surface (an eye slit) does not stop on the inside of the head.
struct RayHit {
    Index triangle = kNoIndex;
    double t = 0.0;
    std::array<double, 3> bary{{0.0, 0.0, 0.0}};
};
std::optional<RayHit> cast_ray(const Mesh& mesh, const glm::dvec3& origin, const glm::dvec3& dir, bool front_only = false);

// ---------------------------------------------------------------------------------------------------------
// The face core (SPEC.md §3.6): the triangles of the face between and around brows, eyes, nose and mouth,
// found from an ibug68 map in the face's own frame. From the named points P_i (i = 18 … 68):
//   e_r = mean P_37..42, e_l = mean P_43..48, m = mean P_49..68 (sums in index order, then / count);
//   o = (e_r + e_l)·0.5; IOD = |e_l − e_r|; x̂ = (e_l − e_r)/IOD; w = o − m; ŷ = normalize(w − (w·x̂)·x̂);
//   ẑ = x̂ × ŷ (out of the face for a right-handed mesh);
//   each point's face coordinates a_i = (P_i − o)·x̂ / IOD, b_i = (P_i − o)·ŷ / IOD, d_i = (P_i − o)·ẑ / IOD;
//   H = the convex hull of the (a_i, b_i) (monotone chain, counter-clockwise, collinear points dropped).
// A triangle is in the core when its centroid c = ((p0 + p1) + p2)/3 has d_c ≥ min_i d_i − depth and (a_c, b_c)
// lies in H or within `margin` of it (Euclidean distance to H's boundary, in IOD units).
struct FaceCoreOptions {
    double margin = 0.375;  // IOD units around the hull: brows to forehead, eye corners to temples
    double depth = 1.0;    // IOD units behind the deepest point: the back of the head is not the face
};
struct FaceCore {
    std::vector<std::uint8_t> in_core;  // per triangle: 1 in the core
    std::size_t triangles = 0;          // how many are
    double iod = 0.0;                   // mesh units
    glm::dvec3 origin{0.0}, x{0.0}, y{0.0}, z{0.0};
};
// Errors: "face core: the landmark map's scheme is 'S', expected ibug68", "face core: the map has no
// ibug_N (the face core needs ibug_18 … ibug_68: brows, nose, eyes, mouth)", "face core: the eye centres
// coincide", "face core: the mouth is on the line through the eyes". Contract: the map checked against mesh.
Result<FaceCore> face_core(const Mesh& mesh, const MeshLandmarkMap& map, const FaceCoreOptions& options = {});

}  // namespace facetex
