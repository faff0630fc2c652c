// facetex/camera.hpp — the camera unit: both camera models, their conversions and the camera JSON format,
// shared by `render`, `synth`, the fits (project.hpp) and the texturing pipeline.
//   Camera         OpenGL view + projection matrices in binary32, what the rasterizer draws with (SPEC.md §5.10);
//   PinholeCamera  binary64 intrinsics and pose in pixels, what the fits produce and project with (SPEC.md §3.2).
// One look-at basis and one orbit formula serve both (src/camera/camera_internal.hpp, orbit_eye).
// Code: src/camera/camera.cpp (Camera, JSON, the CLI's scene camera), src/camera/pinhole.cpp (PinholeCamera).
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
#include <glm/vec2.hpp>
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
// eye = target + d·(cos p·sin y, sin p, cos p·cos y) with det_sin_deg/det_cos_deg (binary64), per component
// target.x + (d·(cp·sy)), target.y + (d·sp), target.z + (d·(cp·cy)). The one orbit formula: orbit_camera,
// pinhole_orbit and the silhouette search all place their eye with it (binary64 throughout; only the GL
// matrices built from the pose are rounded to binary32, by look_at).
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

// ---------------------------------------------------------------------------------------------------------
// Pinhole camera (SPEC §3.2), binary64. Camera space is OpenGL's: X right, Y up, the camera looks down -Z, so a
// point in front has Z < 0 and depth w = -Z > 0. Projection (the convention of captures/*/cameras.json):
//   (X, Y, Z) = R * p + t;   x_px = cx + (fx * X) / w;   y_px = cy - (fy * Y) / w.
// Pixel convention (SPEC §0.2): continuous image coordinates, x to the right, y DOWN, row 0 = top, the centre of
// pixel (i, j) is (i + 0.5, j + 0.5).
// ---------------------------------------------------------------------------------------------------------
struct PinholeCamera {
    int width = 0;
    int height = 0;
    double fx = 1.0, fy = 1.0;     // focal lengths in pixels
    double cx = 0.0, cy = 0.0;     // principal point in pixels (continuous coordinates, y down)
    double R[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // world → camera rotation, R[row][col]
    double t[3] = {0, 0, 0};                            // world → camera translation
};

// X_i = ((R[i][0] * x + R[i][1] * y) + R[i][2] * z) + t[i].
glm::dvec3 pinhole_camera_from_world(const PinholeCamera& cam, const glm::dvec3& world);
// Pixel position of a world point; false (and *px untouched) when depth w = -Z <= 0.
bool pinhole_project(const PinholeCamera& cam, const glm::dvec3& world, glm::dvec2* px);
// Sum over the points, in index order, of (dx * dx) + (dy * dy) with (dx, dy) = projection - image[i];
// +infinity as soon as a point is behind the camera. Contract: world.size() == image.size().
double pinhole_squared_error(const PinholeCamera& cam, const std::vector<glm::dvec3>& world,
                             const std::vector<glm::dvec2>& image);
// RMS reprojection error sqrt(pinhole_squared_error / n) (points behind the camera count as +infinity; 0 for
// no points). Contract: world.size() == image.size().
double pinhole_rms_error(const PinholeCamera& cam, const std::vector<glm::dvec3>& world,
                         const std::vector<glm::dvec2>& image);

// Camera ↔ PinholeCamera, the view part. From an OpenGL view matrix, column-major (m[col * 4 + row]):
// R[r][c] = m[c * 4 + r], t[r] = m[12 + r] (Camera::view widened to binary64 is such a matrix).
PinholeCamera pinhole_from_gl_view(const double view[16], double fx, double fy, double cx, double cy, int width,
                                   int height);
// The inverse of pinhole_from_gl_view (the bottom row is 0, 0, 0, 1).
void pinhole_to_gl_view(const PinholeCamera& cam, double view[16]);
// gluLookAt's rotation and translation: f = normalize(target - eye), s = normalize(f x up), u = s x f,
// rows of R = s, u, -f; t = -R * eye. Intrinsics fy = (height / 2) / det_tan_deg(fovy_deg / 2), fx = fy,
// cx = width / 2, cy = height / 2. Error when eye == target, up is parallel to the view direction, or fovy is
// outside (0, 180). The rotation equals look_at's before its rounding to binary32; the translation is written
// as -(R * eye), whose third entry may differ from look_at's f·eye in the sign of a zero.
Result<PinholeCamera> pinhole_look_at(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                                      double fovy_deg, int width, int height);

// A camera on an orbit around `target`, the convention of captures/*/cameras.json and `facetex synth`:
//   eye = orbit_eye(target, distance, yaw_deg, pitch_deg)
// i.e. yaw > 0 puts the camera on the +X side, pitch > 0 above; then pinhole_look_at(eye, target, (0, 1, 0),
// fovy_deg, width, height); then roll: R <- Rz * R, t <- Rz * t with Rz = [[c, s, 0], [-s, c, 0], [0, 0, 1]],
// c = det_cos_deg(roll_deg), s = det_sin_deg(roll_deg) (the camera turns counter-clockwise about its viewing
// direction, so the picture turns clockwise; roll 90 puts world up at image right). Errors: |pitch| >= 90,
// distance <= 0, and those of pinhole_look_at.
struct OrbitCamera {
    double yaw_deg = 0.0;
    double pitch_deg = 0.0;
    double roll_deg = 0.0;
    double distance = 1.0;
    glm::dvec3 target{0.0};
    double fovy_deg = 30.0;
    int width = 0;
    int height = 0;
};
Result<PinholeCamera> pinhole_orbit(const OrbitCamera& orbit);

// ---------------------------------------------------------------------------------------------------------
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

// ---- conversions used by the job, the bake and the silhouette fit

struct RenderParams;  // raster.hpp

// What a camera sees of a mesh as coverage and depth: view/proj from `cam`, unlit with a 1 × 1 white texture
// (nearest; the colour plane is white where covered), no culling, every other member of RenderParams at its
// default (depth test LESS, full viewport). The bake's visibility, the
// silhouette fit and its final IoU render with exactly these.
RenderParams coverage_render_params(const Camera& cam, int threads);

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
