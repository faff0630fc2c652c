// facetex/obj.hpp — Wavefront OBJ/MTL reader and writer (SPEC.md section 1).
//
// Reading fills a Mesh (mesh.hpp): positions (+ optional w and RGB colours), texcoords, normals, triangles with
// per-corner indices, line segments, points, materials from the referenced MTL libraries, groups and objects.
// Polygons are triangulated (fan when convex, ear clipping otherwise; SPEC 1.4) and every triangle keeps the id
// of its source 'f' statement. A polygon with n corners always gives exactly n - 2 triangles.
//
// Contract:
//  * A Mesh is returned only when every index is valid: 0-based, < the final count of its kind. Bad indices,
//    malformed numbers and malformed statements are Errors "FILE:LINE:COL: error: MESSAGE" in both modes.
//    Line and column are 1-based; columns count bytes of the physical line; a UTF-8 BOM is not part of line 1.
//  * Lenient mode (default) tolerates what exporters emit (mixed face index forms, "1/2/" trailing slashes,
//    faces with fewer than 3 corners, inf/nan numbers, unknown keywords, malformed MTL statements) and reports
//    each as a warning with its line. Strict mode turns those into Errors. In both modes unsupported keywords of
//    the OBJ specification itself (curves, surfaces: vp, cstype, curv, surf, ...), a missing MTL file and an
//    unknown material are warnings (the default material, -1, is used).
//  * Counts are 64-bit internally; a file with more than 2^32 - 2 elements of one kind is an Error because
//    Mesh indices are 32-bit (kNoIndex = 2^32 - 1).
//  * Parsing is deterministic: the same bytes give the same Mesh (bit for bit) for any thread count and any
//    chunk size; `threads`/`chunk_bytes` only change speed.
//
// Memory: the file is mapped (mmap, MAP_POPULATE) chunk by chunk, chunks split at statement boundaries, each
// unmapped when a pass is done with it (pread into a reused buffer where mapping fails); on several threads a
// first pass counts every kind of element so each array is allocated once at its final size (no growth, no
// per-line allocation); on one thread there is one pass, into arrays reserved from a sampled estimate (a
// quarter more; untouched capacity is address space, not memory), grown only where the estimate fell short.
// Peak memory is therefore about the size of the Mesh plus the chunks in flight.
#pragma once

#include "facetex/common.hpp"
#include "facetex/mesh.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace facetex {

struct ObjOptions {
    bool strict = false;
    // Load the MTL libraries named by 'mtllib'. Relative names resolve against mtl_dir; load_obj() uses the
    // OBJ file's folder when mtl_dir is empty, parse_obj() uses the current folder.
    bool load_mtl = true;
    std::string mtl_dir;
    // Threads for the chunked parse (0 = default_threads()). Results never depend on it.
    int threads = 0;
    // Nominal chunk size in bytes, > 0 (chunks end at the first statement boundary at or after it). Results
    // never depend on it. The whole buffer as one chunk is parse_obj_reference.
    std::size_t chunk_bytes = std::size_t(8) << 20;
    // At most this many warnings are stored; all are counted.
    std::size_t max_warnings = 100;
};

struct ObjWarning {
    std::string file;
    std::int64_t line = 0;
    std::int64_t column = 0;
    std::string message;
    // "FILE:LINE:COL: warning: MESSAGE"
    std::string to_string() const;
};

struct ObjResult {
    Mesh mesh;
    std::vector<ObjWarning> warnings;     // the first max_warnings, in file order (OBJ lines, then MTL files)
    std::uint64_t warning_count = 0;      // all of them
    std::uint64_t polygons = 0;           // 'f' statements that produced triangles
    std::uint64_t line_elements = 0;      // 'l' statements that produced segments
    std::uint64_t point_elements = 0;     // 'p' statements that produced points
    std::vector<std::string> mtllibs;     // MTL file names as written, in order
};

// Parses OBJ text. `name` is used in messages. MTL libraries load per ObjOptions.
Result<ObjResult> parse_obj(std::string_view text, const std::string& name = "<memory>", const ObjOptions& options = {});
// Reads and parses a file (chunk by chunk; see Memory above).
Result<ObjResult> load_obj_file(const std::string& path, const ObjOptions& options = {});
// Convenience for the other stages: the Mesh only (warnings dropped).
Result<Mesh> load_obj(const std::string& path, const ObjOptions& options = {});

// The reference path (obj_ref.cpp): the whole text as one chunk on one thread (chunk_bytes and threads
// ignored). parse_obj / load_obj_file give the same result, warnings and errors, byte for byte.
Result<ObjResult> parse_obj_reference(std::string_view text, const std::string& name = "<memory>",
                                      const ObjOptions& options = {});
Result<ObjResult> load_obj_file_reference(const std::string& path, const ObjOptions& options = {});

// Parses MTL text into materials, appending warnings (lenient) or returning the first Error (strict).
Result<std::vector<Material>> parse_mtl(std::string_view text, const std::string& name, bool strict,
                                        std::vector<ObjWarning>* warnings);

// The file name part of a map statement's text: the options (-blendu on, -s 1 1 1, -mm 0 1, ...) removed.
std::string map_file_name(const std::string& map_text);

struct ObjWriteOptions {
    // Name written on the 'mtllib' line and used for the .mtl file next to the OBJ; empty = OBJ name with
    // ".mtl". No MTL file is written when the mesh has no materials.
    std::string mtl_name;
};

// Serialises a mesh as OBJ text (and MTL text, when it has materials): floats in the shortest form that reads
// back to the same float (std::to_chars), every array in order, state statements (o, g, usemtl, s) only where
// they change. Reading the result back gives the same Mesh (SPEC 1.7 states the exact rules).
std::string encode_obj(const Mesh& mesh, const std::string& mtl_name);
std::string encode_mtl(const std::vector<Material>& materials);
// Writes PATH (and its MTL next to it) atomically.
Status write_obj(const std::string& path, const Mesh& mesh, const ObjWriteOptions& options = {});

// Field-by-field equality of two meshes; floats compare by bits (so -0 != +0, and NaNs are equal only when
// their bits are). Returns "" when equal, else a description of the first difference.
std::string mesh_difference(const Mesh& a, const Mesh& b);

}  // namespace facetex
