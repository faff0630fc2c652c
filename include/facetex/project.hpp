// facetex/project.hpp — mesh → photo projections: the thesis' split-and-project parametrization (with its
// charts atlas and parameter file), a landmark camera fit (normalised DLT + Levenberg–Marquardt, landmark files)
// and the cylindrical UV unwrap. The camera models themselves (PinholeCamera, look-at, orbit, the GL view
// conversions, the reprojection error) are in camera.hpp. SPEC.md §3 states every formula; this header states
// the contracts.
//
// Everything here is binary64 with the operation order written in the code and SPEC.md §3 (builds use
// -ffp-contract=off). The only elementary functions are sqrt and facetex's own det_sin_deg/det_cos_deg/
// det_tan_deg/det_atan2 (detmath.hpp), so results are bit-identical on every conforming platform.
// Code: src/camera/thesis.cpp (§3.1), src/camera/landmark_fit.cpp and linalg.cpp (§3.3),
// src/camera/cylindrical.cpp (§3.4).
//
// Pixel convention (SPEC §0.2): continuous image coordinates, x to the right, y DOWN, row 0 = top, the centre of
// pixel (i, j) is (i + 0.5, j + 0.5).
#pragma once

#include "facetex/camera.hpp"
#include "facetex/common.hpp"
#include "facetex/json.hpp"
#include "facetex/mesh.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace facetex {

// ---------------------------------------------------------------------------------------------------------
// Thesis parametrization (SPEC §3.1). Order of operations:
//   1. split: every triangle goes to Left / Middle / Right by its centroid x against face_min / face_max
//      (input mesh coordinates);
//   2. normalise: the whole mesh is centred on its bounding-box centre and divided by its largest half extent
//      (so it fits [-1, 1]^3, the range the thesis' perspective defaults are made for);
//   3. rotate: Left about the y axis by degreeL, Right by degreeR (rotation centre (center*_x, center*_z));
//   4. project: the perspective equations (3.5) with (xprp, yprp, zprp) and the view plane z = zvp;
//   5. unit square: each part's planar bounding box → [0, 1]^2 (aspect kept by default, centred);
//   6. photo: pixel = offset + unit * scale per part (v up in the unit square, rows down in the photo).
// ---------------------------------------------------------------------------------------------------------
enum class ThesisPart : std::uint8_t { Left = 0, Middle = 1, Right = 2 };
// "left", "middle", "right".
const char* thesis_part_name(ThesisPart part);

// Unit square → photo pixels for one part: x_px = offset_x + u * scale_x, y_px = offset_y + (1 - v) * scale_y.
struct ThesisViewMap {
    double scale_x = 1.0;
    double scale_y = 1.0;
    double offset_x = 0.0;
    double offset_y = 0.0;
};

struct ThesisParams {
    // Split planes in INPUT mesh x. When has_face_min (has_face_max) is false the plane is derived from the
    // x-extent [xmin, xmax] of the vertices the triangles use: face_min = xmin + (xmax - xmin) * face_min_fraction.
    bool has_face_min = false;
    bool has_face_max = false;
    double face_min = 0.0;
    double face_max = 0.0;
    double face_min_fraction = 1.0 / 3.0;   // the binary64 nearest 1/3
    double face_max_fraction = 2.0 / 3.0;   // the binary64 nearest 2/3
    // Step 2 on/off. Off: the thesis' equations see raw mesh coordinates (the thesis' own mesh was in these
    // units already); the perspective defaults then need |z| < zprp in mesh units.
    bool normalize_mesh = true;
    // Rotation of the side parts about the y axis, degrees, right-handed R_y: x' = cx + dx cos + dz sin,
    // z' = cz - dx sin + dz cos. degreeL = +45 turns the surface a camera at yaw -45° sees toward +Z.
    double degreeL = 45.0;
    double degreeR = -45.0;
    double centerL_x = 0.0, centerL_z = 0.0;   // rotation centre of the left part (normalised coordinates)
    double centerR_x = 0.0, centerR_z = 0.0;   // rotation centre of the right part
    // Perspective (3.5): projection reference point (xprp, yprp, zprp), view plane z = zvp. Needs zvp < zprp.
    double xprp = -1.2;
    double yprp = -0.2;
    double zprp = 2.0;
    double zvp = 0.1;
    // Step 5: true = one scale for u and v (the longer side spans [0, 1], the shorter is centred);
    // false = u and v stretched independently to [0, 1].
    bool keep_aspect = true;
    ThesisViewMap map[3];  // indexed by ThesisPart
};

// One part: its own vertex set (vertices on the split are duplicated into every part that uses them, so each
// part is a complete submesh with no dangling edges), in increasing mesh-index order.
struct ThesisPartMesh {
    ThesisPart part = ThesisPart::Middle;
    std::vector<Index> vertices;               // mesh position ids, increasing
    std::vector<Index> triangles;              // mesh triangle ids, increasing
    std::vector<std::array<Index, 3>> faces;   // corners as indices into `vertices`, source winding
    std::vector<glm::dvec3> rotated;           // after steps 2-3, one per vertex
    std::vector<glm::dvec2> planar;            // (xp, yp) of step 4
    std::vector<glm::dvec2> unit;              // step 5, in [0, 1]^2
    std::vector<glm::dvec2> pixels;            // step 6
    double planar_min[2] = {0.0, 0.0};         // planar bounding box (empty part: zeros)
    double planar_max[2] = {0.0, 0.0};
};

struct ThesisResult {
    double face_min = 0.0;                     // the planes actually used (input x)
    double face_max = 0.0;
    glm::dvec3 center{0.0};                    // step 2: p_n = (p - center) / half_extent
    double half_extent = 1.0;
    std::vector<ThesisPart> triangle_part;     // one per mesh triangle
    std::array<ThesisPartMesh, 3> parts;       // indexed by ThesisPart
    std::array<std::size_t, 3> triangle_count{};
};

// Runs steps 1-6. Errors (messages exact, see tests): a mesh with no triangles; a triangle with a position
// index out of range; a non-finite parameter; face_min > face_max; zvp >= zprp; a degenerate (flat) mesh;
// a vertex with z >= zprp after rotation ("...is at or behind the projection reference point..."); a part whose
// projection has zero width and height. An empty part is not an error (its arrays are empty).
Result<ThesisResult> thesis_parametrize(const Mesh& mesh, const ThesisParams& params);

// Least-squares per-view map from correspondences unit[i] (a part's [0, 1]^2 coordinates, e.g. of landmark
// vertices) → pixels[i]: x and y are fitted separately, scale_x = cov(u, x) / var(u), offset_x = mean(x) -
// scale_x * mean(u), the same with w = 1 - v for y (SPEC §3.1 step 6). Errors: fewer than 2 points, different
// counts, or all u (or all v) equal.
Result<ThesisViewMap> thesis_fit_view_map(const std::vector<glm::dvec2>& unit, const std::vector<glm::dvec2>& pixels);

// Building blocks, exposed for tests and ports.
// Step 1 rule: c = ((x0 + x1) + x2) / 3; Left if c < face_min, Right if c > face_max, else Middle.
ThesisPart thesis_assign(double x0, double x1, double x2, double face_min, double face_max);
// Step 3 for one point.
glm::dvec3 thesis_rotate_y(const glm::dvec3& p, double degrees, double center_x, double center_z);
// Step 4 for one point; false (and *out untouched) when z >= zprp.
bool thesis_perspective(const glm::dvec3& p, const ThesisParams& params, glm::dvec2* out);

// `--uv charts`: the three parts' unit squares packed into one atlas, a 2 x 2 grid of cells of side 0.5 seen
// from the top-left of the texture image: Left in the top-left cell, Middle (front) top-right, Right bottom-left
// (the bottom-right cell stays empty). Inside its cell a chart keeps `margin` (UV units) on every side:
//   u_atlas = cx + (margin + (u * (0.5 - 2 margin)))          cx = 0 or 0.5
//   v_atlas = vy + (margin + (v * (0.5 - 2 margin)))          vy = 0.5 for the top row, 0 for the bottom row
// (OBJ v, 0 = bottom). Replaces mesh.texcoords with one entry per (part, part vertex), parts in order and
// vertices in the part's order (vertices on a cut get one texcoord per part), and sets every Triangle::t.
// `result` must come from thesis_parametrize(mesh, ...). Contract: 0 <= margin < 0.25.
void thesis_chart_uvs(const ThesisResult& result, Mesh& mesh, double margin = 1.0 / 128.0);

// The thesis parameter file (`--config P.json`, SPEC §3.1): an object whose members are all optional —
//   "face_min", "face_max", "face_min_fraction", "face_max_fraction", "degreeL", "degreeR", "xprp", "yprp",
//   "zprp", "zvp" (numbers), "normalize_mesh", "keep_aspect" (booleans), "centerL", "centerR" ([x, z]),
//   "views": {"left" | "front" | "right": {"scale": [sx, sy], "offset": [ox, oy]}}  ("front" = the middle part),
//   "method": "thesis" (if present it must say "thesis").
// Members not named here are errors (a typo must not silently fall back to a default). Errors carry the file
// name and the line/column of the offending value. Starts from `defaults`.
Result<ThesisParams> thesis_params_from_json(const Json& j, const std::string& file, const ThesisParams& defaults = {});

// ---------------------------------------------------------------------------------------------------------
// Landmark camera fit (SPEC §3.3): >= 6 2D points (continuous pixel coordinates) ↔ 3D points.
//   1. degeneracy checks (count, finite values, 3D points not collinear/coplanar, 2D points not collinear);
//   2. normalised DLT (Hartley): the 3x4 matrix is the eigenvector of the smallest eigenvalue of A^T A, found
//      by cyclic Jacobi (fixed sweep order); RQ decomposition by Gram–Schmidt gives K, R, t;
//   3. Levenberg–Marquardt on the reprojection error over rotation (Cayley-parametrised increments),
//      translation and the free intrinsics, at most max_iterations iterations, stopping rule in SPEC §3.3.
// ---------------------------------------------------------------------------------------------------------
struct LandmarkFitOptions {
    int width = 0;                    // image size, stored in the camera; also the default principal point
    int height = 0;
    bool square_pixels = true;        // fit one focal length (fx == fy), else fx and fy separately
    bool fit_principal_point = false; // false: the principal point is fixed (below)
    bool has_principal_point = false; // fixed principal point: (cx, cy) if set, else (width / 2, height / 2);
    double cx = 0.0, cy = 0.0;        // with fit_principal_point, ignored (the DLT's is the start)
    int max_iterations = 100;         // LM iterations (accepted or rejected steps), >= 0
    // Optional: one label per point (a pin's, resolve_pins), named in the messages about single points
    // ("point K (LABEL) is not finite", "N of M points are behind the fitted camera: LABEL, LABEL"); empty or
    // of another size: points by index only.
    std::vector<std::string> labels;
};

struct LandmarkFit {
    PinholeCamera camera;
    double rms_px = 0.0;       // sqrt(sum((dx^2 + dy^2)) / n) over the points, after refinement
    double dlt_rms_px = 0.0;   // the same for the DLT camera (before refinement, skew dropped)
    int iterations = 0;        // LM iterations run
};

struct Landmark {
    double x = 0.0;            // pixel coordinates (continuous, y down)
    double y = 0.0;
    Index vertex = 0;          // mesh position id
};

// 3D points given directly. Errors (exact messages, see tests):
//   "landmark fit: need at least 6 point correspondences, got N"
//   "landmark fit: 2D and 3D point counts differ (A vs B)"
//   "landmark fit: point K is not finite"
//   "landmark fit: the 3D points are collinear (or coincident); a camera needs points spanning 3D"
//   "landmark fit: the 3D points are coplanar; the DLT needs points that are not all in one plane"
//   "landmark fit: the 2D points are collinear (or coincident)"
//   "landmark fit: the correspondences do not determine a camera (rank-deficient DLT system)"
//   "landmark fit: the DLT camera is singular"
//   "landmark fit: N of M points are behind the fitted camera"  (with labels: ": LABEL, LABEL, ...")
//   "landmark fit: image size WxH must be positive"
Result<LandmarkFit> fit_camera_points(const std::vector<glm::dvec3>& world, const std::vector<glm::dvec2>& image,
                                      const LandmarkFitOptions& options);
// Mesh vertex ids → positions, then fit_camera_points. Extra error:
//   "landmark fit: landmark K: vertex id V out of range (mesh has N vertices)"
Result<LandmarkFit> fit_camera_landmarks(const Mesh& mesh, const std::vector<Landmark>& landmarks,
                                         const LandmarkFitOptions& options);

// ---------------------------------------------------------------------------------------------------------
// One camera for all photos (SPEC §3.3 "Shared focal length", `--focal shared`, the default of --align
// landmarks): the photos come from one camera, so ONE focal length f (square pixels) and one principal point
// serve every view, each view keeping its own pose. A free per-view focal length absorbs the shape difference
// between a template and the person photographed (2282 vs 6278 px for two photos of one capture); shared and
// bounded, that difference stays visible as pin residual.
//   1. per view: the checks and the DLT of fit_camera_points (square pixels, the principal-point policy of the
//      options; no refinement): a pose and a focal f_v = (fx0 + fy0) / 2;
//      A view whose DLT gives no camera (points behind it, singular, rank-deficient, coplanar points) and that
//      has a start yaw starts instead from an orbit camera at that yaw (pitch 0) looking at its points'
//      centroid from distance f0 * s_world / s_image (the RMS spreads of the points and of the pixels);
//   2. start: f0 = the median of the f_v inside [f_min, f_max] (mean of the middle two for an even count;
//      binary64 sort ascending), sqrt(f_min * f_max) when none is; each DLT view's translation moved along its
//      optical axis so that its points' centroid keeps its image size: t_z <- t_z - ((f0 / f_v - 1) * w_c),
//      w_c = the centroid's depth;
//      a fitted principal point starts at the mean of the views' DLT principal points (view order);
//   3. Levenberg–Marquardt over [view 0: w (3), t (3) | view 1: ... | f | (cx, cy)] on the sum of all views'
//      squared residuals, §3.3's rules (Cayley rotation increments, lambda schedule, stopping rule), f kept in
//      [f_min, f_max]: a step's f is clamped to the range, and while f sits on a bound with the gradient
//      pointing out of the range, f is held (its row and column of the system replaced by the identity's).
struct SharedFitView {
    std::string name;                 // for error messages: 'view "NAME": ...'
    std::vector<glm::dvec3> world;    // >= 6 points (a template's vertices or named points)
    std::vector<glm::dvec2> image;    // their pixels (continuous, y down)
    std::vector<std::string> labels;  // optional, one per point: the pins named in the DLT's errors
    // The nominal yaw of the view (left -45, front 0, right +45): the start when its DLT gives no camera.
    bool has_start_yaw = false;
    double start_yaw_deg = 0.0;
};

struct SharedFitOptions {
    int width = 0;                    // every photo's size (SPEC §6.1: one size)
    int height = 0;
    bool fit_principal_point = false; // false: fixed at (cx, cy) if has_principal_point, else the image centre
    bool has_principal_point = false;
    double cx = 0.0, cy = 0.0;
    double f_min = 0.0;               // the focal range, 0 < f_min <= f_max (e.g. plausible_focal_range)
    double f_max = 0.0;
    int max_iterations = 200;         // LM iterations (accepted or rejected steps), >= 0
};

struct SharedFit {
    std::vector<PinholeCamera> cameras;   // one per view, fx = fy = focal_px, one principal point
    double focal_px = 0.0;                // the shared focal length
    double start_focal_px = 0.0;          // f0 of step 2
    bool focal_at_bound = false;          // focal_px == f_min or == f_max
    std::vector<double> dlt_focal_px;     // f_v of step 1, per view (f0 for a view started from its yaw)
    std::vector<bool> started_from_yaw;   // per view: its DLT gave no camera, the orbit start was used
    std::vector<double> rms_px;           // per view: sqrt(sum((dx^2 + dy^2)) / n_v), after refinement
    double rms_px_all = 0.0;              // the same over every point of every view
    int iterations = 0;
};

// Errors: "landmark fit: no views"; "landmark fit: the focal range [A, B] px is not 0 < min <= max";
// a view's own fit_camera_points error as 'view "NAME": landmark fit: ...'; and
// 'view "NAME": landmark fit: N of M points are behind the camera at the shared start focal length'.
Result<SharedFit> fit_shared_camera_points(const std::vector<SharedFitView>& views, const SharedFitOptions& options);

// ---------------------------------------------------------------------------------------------------------
// Plausible cameras (SPEC §3.7): the limits a fitted camera is held to, and its figures.
// Focal length: the field of view across the image's longer side L = max(width, height) between 10° and 90°,
//   f in [L / (2 tan 45°), L / (2 tan 5°)] = [0.5 L, 5.715 L] (det_tan_deg): a 35 mm-equivalent lens of
//   18 to 206 mm, wider than any phone's main camera and longer than any portrait lens.
// Yaw (camera_yaw_deg, the captures' convention: yaw > 0 = camera on the +X side): a view named "front" has
//   |yaw| <= 22.5°, "left" yaw <= -22.5°, "right" yaw >= +22.5° (22.5° = half of the thesis' 45° between
//   the front and a side view: a side camera nearer the front than its nominal side is not a side view);
//   other names have no yaw limit.
// Pin residual: per view RMS <= 1/50 of the image diagonal (29.0 px at 1024x1024).
// Silhouette: IoU >= 0.9.
struct CameraLimits {
    double focal_min_px = 0.0, focal_max_px = 0.0;
    double side_yaw_min_deg = 22.5;   // |yaw| of a left/right view at least this, on its side
    double front_yaw_max_deg = 22.5;  // |yaw| of a front view at most this
    double rms_max_px = 0.0;          // diagonal / 50
    double iou_min = 0.9;
};
CameraLimits camera_limits(int width, int height);

// A camera's yaw: the direction from what it looks at toward the camera is row 2 of R (camera +Z in world
// coordinates), yaw = det_atan2(R[2][0], R[2][2]) in degrees, (-180, 180] (an orbit camera's yaw).
double camera_yaw_deg(const PinholeCamera& camera);

// One fitted view's figures. has_rms: a pin fit; has_iou: a silhouette fit.
struct CameraFigures {
    std::string view;
    double focal_px = 0.0;
    double yaw_deg = 0.0;
    bool has_rms = false;
    double rms_px = 0.0;
    bool has_iou = false;
    double iou = 0.0;
};

// Each limit the view breaks, in the order focal, yaw, residual, IoU, one message each (exact, see tests):
//   "camera check: view V: focal length F px is outside the plausible range A..B px (field of view 10..90° across the longer image side)"
//   "camera check: view V: yaw Y° is not on the left side (expected <= -22.5°)"   (right: ">= +22.5°")
//   "camera check: view V: yaw Y° is not frontal (expected |yaw| <= 22.5°)"
//   "camera check: view V: pin residual R px RMS is above the limit L px (1/50 of the image diagonal)"
//   "camera check: view V: silhouette IoU I is below the limit 0.900"
// Numbers: px and degrees with one decimal, IoU with three (printf %.1f / %.3f), the sign always written for
// yaws. Empty: plausible.
std::vector<std::string> camera_check_failures(const CameraLimits& limits, const CameraFigures& figures);

// Pin files (`--align landmarks --landmarks L.json`, SPEC.md §3.3.1): which template point is where in each photo.
//   {"scheme": "ibug68",                                   (optional: the scheme of the named pins)
//    "views": {"front": [{"vertex": 123, "x": X, "y": Y},   (a vertex pin: template vertex 123 at pixel X, Y)
//                        {"name": "ibug_31", "x": X, "y": Y, "confidence": 0.9},   (a named pin, via the map)
//                        {"vertex": 456, "name": "ibug_9", "x": X, "y": Y}, ...],  (a vertex pin for a name)
//              ...}}
// X, Y are continuous pixel coordinates (x right, y down, pixel centres at +0.5). A pin's members: "vertex" (a
// non-negative integer id) and/or "name" (a non-empty string) — at least one —, "x" and "y" (finite numbers),
// optional "confidence" (a number in [0, 1]) and "spread_px" (a number >= 0, what `facetex landmarks` writes);
// neither of the last two changes the fit (both are kept in PinEntry and written back, the confidence also in
// ResolvedPin). The file's other members: "scheme" (a string), and the informational members `facetex
// landmarks` writes, "detector" (a string), "detections" and "compare_map" (objects, not read further), so its
// output is a pin file as it is. Unknown
// members are errors. Checked here, at the offending value's line:column: two vertex pins of one vertex, or two
// pins of one name of the same kind (both vertex pins, or both named) in a view ("... is pinned twice (first at
// L:C)"). A vertex pin and a named pin of the same name are not a duplicate: the vertex pin overrides the named
// one (resolve_pins, landmarks.hpp). Vertex ids, names and pixels are checked against a mesh, a map and a photo
// later, by resolve_pins.
struct PinEntry {
    Index vertex = kNoIndex;   // kNoIndex: a named pin (its point comes from the template's map)
    std::string name;          // "" for an unnamed vertex pin
    double x = 0.0;            // pixel coordinates (continuous, y down)
    double y = 0.0;
    double confidence = -1.0;  // in [0, 1] when the file gives one, else -1
    double spread_px = -1.0;   // >= 0 when the file gives one, else -1
    std::int64_t line = 0, column = 0;  // the pin's object in the file
};
struct LandmarkView {
    std::string name;
    std::vector<Landmark> points;  // the vertex pins (vertex, x, y), in file order
    std::vector<PinEntry> pins;    // every pin, vertex and named, in file order
    std::int64_t line = 0, column = 0;  // the view's array in the file
};
struct LandmarkFile {
    std::string scheme;            // "" when the file has none
    std::int64_t scheme_line = 0, scheme_column = 0;
    std::vector<LandmarkView> views;  // in file order
};
Result<LandmarkFile> landmark_file_from_json(const Json& j, const std::string& file);
// The views of landmark_file_from_json (the pre-named-pin entry point).
Result<std::vector<LandmarkView>> landmarks_from_json(const Json& j, const std::string& file);
// The pin file as JSON, the inverse of landmark_file_from_json: "scheme" when not empty, then "views", each pin
// {"vertex"?, "name"?, "x", "y", "confidence"?, "spread_px"?} (numbers shortest round-trip).
Json landmark_file_to_json(const LandmarkFile& pins);

// Symmetric eigen-decomposition by cyclic Jacobi, fixed order (exposed for tests). `a` is n x n row-major,
// symmetric, n <= 16. On return `values` holds the eigenvalues in ascending order (stable by index) and
// vectors[k * n + i] is component i of the unit eigenvector of values[k].
void jacobi_eigen_symmetric(int n, const double* a, double* values, double* vectors);

// ---------------------------------------------------------------------------------------------------------
// Cylindrical UV unwrap (SPEC §3.4, `--uv cylindrical`): around the vertical axis through (axis_x, axis_z),
//   u = 0.5 + det_atan2(x - axis_x, z - axis_z) / (2 pi)   (front, +Z, at u = 0.5; seam at the back, u = 0 | 1)
//   v = (y - y_min) / (y_max - y_min)                       (v = 0 at the bottom, OBJ convention)
// computed in binary64 and stored as float. Each triangle covers the shortest arc of the circle through its
// three u values: the corners before the wrap use a duplicate texcoord (u + 1, v) (SPEC §3.4 gives the rule),
// so a seam-crossing triangle never spans the texture (sample with GL_REPEAT). A vertex on the axis gets
// u = 0.5 (det_atan2(0, 0) = 0); triangles around such a pole are singular in any cylindrical map.
// ---------------------------------------------------------------------------------------------------------
struct CylindricalUvParams {
    bool has_axis = false;     // false: the axis passes through the x/z bounding-box centre of the used vertices
    double axis_x = 0.0;
    double axis_z = 0.0;
    bool has_y_range = false;  // false: [y_min, y_max] = the y extent of the used vertices
    double y_min = 0.0;
    double y_max = 1.0;
};

struct CylindricalUvStats {
    double axis_x = 0.0, axis_z = 0.0, y_min = 0.0, y_max = 0.0;  // what was used
    std::size_t seam_triangles = 0;       // triangles that got shifted corners
    std::size_t duplicated_texcoords = 0; // texcoords appended for them (one per vertex at most)
};

// Replaces mesh.texcoords with one texcoord per position (index = position id) followed by the seam duplicates
// (appended in triangle order, corner order), and sets every Triangle::t. Errors: no triangles, a position index
// out of range, a non-finite vertex, y_max <= y_min.
Result<CylindricalUvStats> cylindrical_unwrap(Mesh& mesh, const CylindricalUvParams& params = {});

}  // namespace facetex
