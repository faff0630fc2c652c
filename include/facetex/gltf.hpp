// facetex/gltf.hpp — glTF 2.0 binary output (model.glb): the textured mesh in one file (SPEC.md §1.8).
//
// What a .glb written here holds (glTF 2.0, https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html):
//   * one scene, one node, one mesh with one TRIANGLES primitive: attributes POSITION (VEC3 FLOAT, with min and
//     max), NORMAL (VEC3 FLOAT, unit length), TEXCOORD_0 (VEC2 FLOAT) and indices (SCALAR, UNSIGNED_SHORT when
//     every index is < 65535, else UNSIGNED_INT; UNSIGNED_BYTE is not used: Direct3D and WebGPU have no 8-bit
//     index buffers, so viewers widen them anyway). The largest value of the type is never an index (it is
//     the primitive-restart value, which glTF forbids).
//   * one material: pbrMetallicRoughness {baseColorTexture {index 0}, metallicFactor 0, roughnessFactor 1},
//     doubleSided true (facetex renders without culling), extension KHR_materials_unlit {} (the baked colour
//     is the colour shown, no lighting), listed in extensionsUsed (not extensionsRequired: a viewer without
//     the extension falls back to the PBR material, which shows the same texture).
//   * one texture {sampler 0, source 0}; one sampler: magFilter/minFilter LINEAR (9729), wrapS/wrapT REPEAT
//     (10497): the renderer's bilinear GL_REPEAT sampling (SPEC §5), no mipmaps; one image {bufferView,
//     mimeType "image/png"}: the PNG's bytes.
//   * asset {"version": "2.0", "generator": "facetex <version()>"}.
//   * one buffer (the BIN chunk) and five bufferViews, in this order, each starting at a multiple of 4:
//     POSITION (target 34962 ARRAY_BUFFER), NORMAL (34962), TEXCOORD_0 (34962), indices (34963
//     ELEMENT_ARRAY_BUFFER), the PNG (no target); the gaps between them are zero bytes. Accessors have no
//     byteOffset (each fills its own view); no byteStride (tightly packed).
//
// GLB container (glTF 2.0 §4.4), every integer a little-endian uint32:
//   bytes 0..11   header: magic 0x46546C67 ("glTF"), version 2, total length of the file;
//   then          JSON chunk: length L (a multiple of 4), type 0x4E4F534A ("JSON"), the JSON text (UTF-8, no
//                 BOM) padded with spaces (0x20) to L;
//   then          BIN chunk: length B (a multiple of 4), type 0x004E4942 ("BIN\0"), the buffer padded with
//                 zero bytes to B. buffers[0].byteLength is the unpadded size (B − byteLength < 4).
// The JSON is Json::dump(-1) (one line, members in the order above, numbers by json_number: shortest
// round-trip doubles; a binary32 min/max is written as its exact double, so it reads back equal in any
// parser). So the file's bytes depend only on the mesh and the PNG bytes.
//
// Vertices (gltf_vertices): glTF has one index per vertex, OBJ one per attribute, so the triangles' corners
// (position, texcoord, normal index triples) are de-indexed: triangle by triangle, corner 0, 1, 2, a corner
// equal to an earlier one (same three indices) reuses its vertex, else it gets the next vertex number (first
// occurrence order; nothing depends on a hash). Attributes:
//   * POSITION: the OBJ position (w and vertex colours are not written).
//   * TEXCOORD_0: (u, v') with v' = 1 − v as one binary32 subtraction (round to nearest even): OBJ's v counts
//     up from the image's bottom row, glTF's down from its top row. A corner without texcoord gets (0, 0)
//     before the flip, as the renderer samples it (SPEC §5), so (0, 1) in the file.
//   * NORMAL: when every corner of every triangle has a normal index, the corner's own vn, else
//     vertex_normals(mesh) (texture.hpp: area-weighted face normals in triangle order, the bake's normals) at
//     the corner's position, and the normal index is then not part of a corner's identity. Each is
//     normalised in binary64, n / sqrt((x² + y²) + z²) rounded to binary32; a zero or non-finite length gives
//     (0, 0, 1), the rule of vertex_normals.
// Lines, points, groups, objects and the OBJ's materials are not written: every triangle uses the one material.
#pragma once

#include "facetex/common.hpp"
#include "facetex/mesh.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace facetex {

// The de-indexed vertices of a mesh, in glTF's conventions (see above). Every array has one entry per vertex
// (3 floats for positions and normals, 2 for texcoords), indices three per triangle in triangle order.
struct GltfVertices {
    std::vector<float> positions, normals, texcoords;
    std::vector<std::uint32_t> indices;
    float min[3] = {0, 0, 0}, max[3] = {0, 0, 0};  // POSITION's bounds
    std::size_t count() const { return positions.size() / 3; }
};

// Errors (bad data; `name` starts each message): no triangles; no triangle with texture coordinates (the
// message points to facetex texture --uv cylindrical); a position or texcoord that is not finite (glTF
// forbids NaN and infinities); more than 2^32 − 1 vertices (numbers 0 .. 2^32 − 2). Indices out of range
// are a contract violation (asserted): every Mesh from the OBJ reader is valid.
Result<GltfVertices> gltf_vertices(const Mesh& mesh, const std::string& name);

// The texture as PNG bytes for the .glb: a PNG file's bytes verbatim; any other image load_image decodes
// (JPEG, TGA, BMP, ...) encoded by encode_png. Every file is decoded once so a truncated or corrupt image is
// an error here (naming the file), never an invalid .glb.
Result<std::vector<std::uint8_t>> gltf_texture_png(const std::string& texture_path);

// The whole .glb (see above). `png` must be a PNG file's bytes (not checked here; gltf_texture_png checks
// files). Errors: those of gltf_vertices; a file over 2^32 − 1 bytes (GLB lengths are 32-bit).
Result<std::vector<std::uint8_t>> encode_glb(const Mesh& mesh, const std::vector<std::uint8_t>& png,
                                             const std::string& name);

// encode_glb, then write_file_atomic(path): no partial file on any error. `png` as for encode_glb (the
// texture job passes the bytes it wrote as texture.png). `name` (the mesh's file, for messages) defaults to
// path.
Status write_glb(const std::string& path, const Mesh& mesh, const std::vector<std::uint8_t>& png,
                 const std::string& name = "");
// The same with gltf_texture_png(texture_path) (facetex glb): a texture that is missing, not an image or
// corrupt is an error naming it, before anything is written.
Status write_glb(const std::string& path, const Mesh& mesh, const std::string& texture_path,
                 const std::string& name = "");

}  // namespace facetex
