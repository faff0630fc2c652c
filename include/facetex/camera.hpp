// facetex/camera.hpp — the camera model and its JSON format, shared by `render`, `synth` and the texturing
// pipeline (SPEC.md §5.10).
//
// Conventions (the capture files' own, see ../shared/data/README.md): world = mesh coordinates, +Y up, the
// face looks toward +Z. OpenGL view (world → eye, looking down −Z) and projection (eye → clip, NDC z in
// [−1, 1]) matrices, column-major as GLM. Orbit cameras: eye = target + d·(cos p·sin y, sin p, cos p·cos y),
// so yaw 0 looks along −Z at the face and yaw > 0 puts the camera on the +X side.
//
// JSON: one camera object, or an object with a "views" array of camera objects (the capture format of
// captures/*/photos/cameras.json and truth/truth_cameras.json). A camera object has
//   "width", "height"                          integers 1..16384 (required)
//   "view", "proj"                             16 numbers each, column-major (m[col*4+row])   — or —
//   "eye", "target", ["up" = [0,1,0]], "fovy_deg", "near", "far"
//   "name" (optional string)
// When both are present the explicit matrices win (they are what the capture renderer used); numbers are read
// as binary64 and each matrix element is rounded once to binary32. Other members are ignored.
#pragma once

#include "facetex/common.hpp"
#include "facetex/json.hpp"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace facetex {

struct Camera {
    std::string name;
    int width = 0, height = 0;
    glm::mat4 view{1.0f};
    glm::mat4 proj{1.0f};
    // The pose the matrices came from, when known (has_pose); informative only.
    bool has_pose = false;
    glm::dvec3 eye{0.0}, target{0.0}, up{0.0, 1.0, 0.0};
    double fovy_deg = 0.0, near = 0.0, far = 0.0;
};

// OpenGL lookAt (right-handed) evaluated in binary64, each element then rounded to binary32:
//   f = normalize(target − eye), s = normalize(f × up), u = s × f,
//   rows of the rotation: s, u, −f; translation (−s·eye, −u·eye, f·eye).
glm::mat4 look_at(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up);
// OpenGL perspective (gluPerspective, NDC z in [−1, 1]) in binary64 with t = det_tan_deg(fovy/2):
//   [0][0] = 1/(t·aspect), [1][1] = 1/t, [2][2] = −(far+near)/(far−near), [2][3] = −1,
//   [3][2] = −(2·far·near)/(far−near); then rounded to binary32.
glm::mat4 perspective(double fovy_deg, double aspect, double near, double far);
// eye = target + d·(cos p·sin y, sin p, cos p·cos y) with det_sin_deg/det_cos_deg (binary64).
glm::dvec3 orbit_eye(const glm::dvec3& target, double distance, double yaw_deg, double pitch_deg);

// Camera from a pose. Contract: eye ≠ target, up not parallel to the view direction, 0 < fovy < 180,
// 0 < near < far, width/height ≥ 1.
Camera make_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up, double fovy_deg,
                   double near, double far, int width, int height);

// An orbit camera framing the axis-aligned box [bmin, bmax]: target = box centre, r = half its diagonal;
// distance (when ≤ 0) = r / sin(fovy/2) so the bounding sphere touches the top and bottom of the view;
// near = max(d − 1.01·r, d/1000), far = d + 1.01·r; up = +Y (pitch clamped to ±89.9° by contract).
Camera orbit_camera(const glm::vec3& bmin, const glm::vec3& bmax, double yaw_deg, double pitch_deg,
                    double distance, double fovy_deg, int width, int height);

// The scene camera of `facetex render` and of the GL variant (tools/gl), one rule so both draw the same view.
// `--camera yaw=DEG,pitch=DEG,dist=D,fov=DEG` (any subset, any order; defaults 0, 0, 0 = frame the mesh, 30):
// pitch in [−89.9, 89.9], dist > 0, fov in (0, 180). Errors name the offending item.
struct OrbitSpec {
    double yaw = 0.0, pitch = 0.0, dist = 0.0, fov = 30.0;
};
Result<OrbitSpec> parse_orbit_spec(const std::string& text);
// "WxH", each 1..16384 (the rasterizer's target limit).
Result<std::pair<int, int>> parse_target_size(const std::string& text);
// The named camera of camera_json (when not empty; its size replaced by `size` when given), else the orbit
// camera of `orbit` framing the bounding box of `positions` (size default 512×512).
Result<Camera> scene_camera(const std::vector<glm::vec3>& positions, const std::string& camera_json,
                            const std::string& view, const std::optional<std::pair<int, int>>& size,
                            const OrbitSpec& orbit);

// Parses a camera file (see above). Errors carry the file, line and column of the offending value.
Result<std::vector<Camera>> parse_cameras(const Json& doc, const std::string& file);
Result<std::vector<Camera>> load_cameras(const std::string& path);
// The camera named `name` (or the only/first one when name is empty). Error lists the names available.
Result<Camera> load_camera(const std::string& path, const std::string& name = "");

// Serialises one camera object (matrices with the shortest binary32 round-trip digits, so reading it back
// gives the same matrices bit for bit).
std::string camera_to_json(const Camera& cam);
Status save_camera(const std::string& path, const Camera& cam);

// conversions used by the job and the silhouette fit
// (appended by the job refactor of issue 14: the intrinsics -> GL camera the job built inline, and the mesh
// bounding sphere it and align_silhouette each computed.)

struct PinholeCamera;  // project.hpp

// The sphere around the axis-aligned bounding box of `positions`, in binary64: lo/hi the per-axis min/max of
// the positions widened to binary64, centre = (lo + hi)·0.5, half = (hi − lo)·0.5 (the box's half extents),
// radius = √((half.x² + half.y²) + half.z²) (half the box diagonal). Contract: positions not empty.
struct BoundingSphere {
    glm::dvec3 centre{0.0}, half{0.0};
    double radius = 0.0;
};
BoundingSphere bounding_sphere(const std::vector<glm::vec3>& positions);

// The OpenGL camera of a pinhole camera (SPEC.md §6.2, --align landmarks): view = pinhole_to_gl_view rounded
// to binary32 per element; projection (binary64, then rounded) with W, H the image size,
//   P[0][0] = 2fx/W, P[1][1] = 2fy/H, P[2][0] = 1 − 2cx/W, P[2][1] = 2cy/H − 1, P[2][3] = −1,
//   P[2][2] = −(f+n)/(f−n), P[3][2] = −2fn/(f−n),
// near/far from the sphere (centre, radius) of what it looks at: z_c = the centre's depth along the optical
// axis, n = max(z_c − 1.5r, z_c/100), f = z_c + 1.5r. The name is left empty, has_pose false.
Camera camera_from_pinhole(const PinholeCamera& pc, const glm::dvec3& centre, double radius);

}  // namespace facetex
