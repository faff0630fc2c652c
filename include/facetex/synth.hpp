// facetex/synth.hpp — synthetic three-view green-screen captures with exact cameras and ground truth
// (`facetex synth`), rendered by the facetex rasterizer (SPEC.md §6.11).
#pragma once

#include "facetex/common.hpp"
#include "facetex/image.hpp"
#include "facetex/landmarks.hpp"
#include "facetex/mesh.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace facetex {

// ---------------------------------------------------------------------------------------------------------
// Template test data (`facetex synth --template-deform S`, SPEC.md §6.14): the synthesised head ("the person")
// deformed smoothly into "a different person" of the same topology, the template a user would texture.
//
// Anchors: where the features are on the head, in mesh coordinates (binary64). From an ibug68 landmark map:
//   eye_r = mean P_37..42, eye_l = mean P_43..48 (sums in index order, then / 6), nose_root = P_28,
//   nose_tip = P_31, mouth = mean P_49..68 (/ 20), chin = P_9, brow_y = (mean P_18..27).y (/ 10);
// for the procedural head (head.hpp) the construction's own angles, p(θ, φ) = procedural_head_point:
//   eye_r = p(−17, 87), eye_l = p(17, 87), nose_root = p(0, 87), nose_tip = p(0, 106), mouth = p(0, 119),
//   chin = p(0, 134), brow_y = p(0, 76).y.
// Derived: o = (eye_r + eye_l)·0.5, iod = |eye_l − eye_r|; box = the positions' bounding box (binary64 of
// the binary32 coordinates): centre c = (lo + hi)·0.5, top = hi.y.
struct FaceAnchors {
    glm::dvec3 eye_r{0.0}, eye_l{0.0}, nose_root{0.0}, nose_tip{0.0}, mouth{0.0}, chin{0.0};
    double brow_y = 0.0;
};
// Errors: "template anchors: the landmark map's scheme is 'S', expected ibug68", "template anchors: the map
// has no ibug_N (the template needs ibug_9 and ibug_18 … ibug_68)", "template anchors: the eye centres
// coincide", "template anchors: the mouth is not below the eyes", "template anchors: the chin is not below the
// mouth", "template anchors: the nose tip coincides with its
// root", "template anchors: the brows are not below the top of the head". Contract: map checked against mesh.
Result<FaceAnchors> face_anchors_from_map(const Mesh& mesh, const MeshLandmarkMap& map);
FaceAnchors procedural_head_anchors();
// The same checks for any anchors (the map's reader calls it too): "" when usable, else the message.
std::string check_face_anchors(const FaceAnchors& a, const Mesh& mesh);

// The five components and their magnitudes at S = 1 (each scales linearly with S; SPEC.md §6.14):
struct TemplateDeformMagnitudes {
    double jaw_width = 0.12;     // x about o.x ×1.12 from the mouth to the chin, fading out at the eyes and the neck
    double eye_distance = 0.08;  // the eye centres' x separation +8 %
    double nose_length = 0.20;   // nose tip moved by 0.20·(tip − root): root-to-tip +20 %
    double skull_height = 0.10;  // brow line to the top of the head +10 %
    double scale = 0.93;         // overall, about the box centre
};
// The field at one point p (binary64, the order of SPEC.md §6.14), strength S in [0, 1]: p + D(p), exactly p
// when S = 0. Contract: anchors checked, 0 <= S <= 1.
glm::dvec3 template_deform_point(const glm::dvec3& p, const FaceAnchors& a, const glm::dvec3& box_lo,
                                 const glm::dvec3& box_hi, double S, const TemplateDeformMagnitudes& m = {});
// The template: `mesh` with every position moved by the field (rounded to binary32); ids, texcoords,
// triangles, materials unchanged. Normals: kept as they are when S = 0 (the template is then `mesh` itself,
// field for field); else, when the mesh has normals and every corner names one, each normal index gets the
// normalised sum of the cross products (p1 − p0) × (p2 − p0) (binary64, triangle order) of the triangles whose
// corners name it (zero sum: (0, 1, 0)), as procedural_head_mesh computes its own. Contract: as above.
Mesh deform_template(const Mesh& mesh, const FaceAnchors& a, double S, const TemplateDeformMagnitudes& m = {});

// The pin vertices (SPEC.md §6.14): a 13 × 14 grid in the face's plane, g(i, j) = (o.x + a_i·iod, o.y + b_j·iod)
// with a_i = (i − 6)/4 (i = 0 … 12, −1.5 … 1.5) and b_j = 1 − j/4 (j = 0 … 13, 1 … −2.25), j outer, i inner;
// each cast from z = hi.z + 1 toward −z (cast_ray, front_only) into `mesh`: the hit triangle's corner of the
// largest barycentric weight (ties: the lower corner) is the pin; misses are skipped, repeats kept once (first).
std::vector<Index> template_pin_vertices(const Mesh& mesh, const FaceAnchors& a);

struct TemplateOptions {
    double strength = 0.0;          // S in [0, 1]
    FaceAnchors anchors;            // of the synthesised mesh
    std::string texture_file;       // the original texture's file name inside the output directory (the MTL's map_Kd)
};

struct SynthOptions {
    std::vector<double> yaws{-45.0, 0.0, 45.0};     // one photo per yaw (degrees; > 0 = camera on +X)
    std::vector<std::string> names{"left", "front", "right"};
    std::vector<double> gains{0.85, 1.0, 1.15};     // exposure per photo
    int size = 1024;                                // photos are size × size
    double fovy_deg = 30.0;
    std::uint32_t seed = 1;
    int supersample = 2;                            // photos rendered at size·k and box-filtered (soft edges)
    std::vector<double> truth_yaws{-60.0, -30.0, -15.0, 0.0, 15.0, 30.0, 60.0};
    int threads = 0;
    std::optional<TemplateOptions> template_deform;  // also write the template (below)
    // --light (SPEC.md §6.11): each photo lit by its own directional light, Lambert with an ambient term (the
    // rasterizer's Shade::lambert, §5.7: texture × (ambient + diffuse·max(n·l, 0))), before the exposure gain.
    // View v's light, in its camera's frame (x right, y up, z toward the camera), is light_dirs[v mod count];
    // the truth stays unlit.
    bool light = false;
    double ambient = 0.3, diffuse = 0.7;
    std::vector<glm::dvec3> light_dirs{{-0.45, 0.50, 0.74}, {0.30, 0.35, 0.89}, {0.55, 0.15, 0.82}};
};

// Writes into `dir` (created; files replaced atomically one by one): NAME.png per photo, matte/NAME.png (true
// alpha), cameras.json ("views" array: name, file, matte, yaw_deg, gain and the camera), and truth/:
// truth_cameras.json, truth_YAW.png (unlit, gain 1, black background) and truth_mask_YAW.png (255 where the
// mesh covers the pixel centre). Errors: mesh without textured triangles, option counts that differ, sizes
// out of range.
// With template_deform, also (SPEC.md §6.14): template.obj + template.mtl (deform_template, one material "skin"
// with map_Kd texture_file on every triangle), template_pins.json ({"views": {NAME: [{"vertex", "x", "y"}]}},
// the pin vertices where the ORIGINAL mesh's vertex projects in each photo, kept when visible and facing the
// camera), and template_truth/ (truth renders of the template with the original texture from the truth
// cameras, laid out as truth/).
Status synthesize_capture(const Mesh& mesh, const Image& texture, const SynthOptions& options, const std::string& dir);

}  // namespace facetex
