// libFuzzer target for the OBJ reader and writer. For every input:
//  * the single-chunk reference parse, 7-byte-chunk parses on two threads (prescan and pass 2) and on one (the
//    one-pass path), and the one-pass path in one chunk must agree exactly (mesh, warnings or error);
//  * a returned mesh has every index in range;
//  * when the parse gave no warning, write -> parse gives the same mesh.
// Any disagreement aborts (a finding), like a sanitizer report.
#include "facetex/obj.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

using namespace facetex;

namespace {
[[noreturn]] void finding(const char* what, const std::string& detail) {
    std::fprintf(stderr, "fuzz_obj finding: %s: %s\n", what, detail.c_str());
    std::abort();
}

void check_indices(const Mesh& m) {
    for (const auto& t : m.triangles)
        for (int j = 0; j < 3; ++j) {
            if (t.p[j] >= m.positions.size()) finding("index", "position out of range");
            if (t.t[j] != kNoIndex && t.t[j] >= m.texcoords.size()) finding("index", "texcoord out of range");
            if (t.n[j] != kNoIndex && t.n[j] >= m.normals.size()) finding("index", "normal out of range");
        }
    for (const auto& l : m.lines)
        for (int j = 0; j < 2; ++j)
            if (l.p[j] >= m.positions.size()) finding("index", "line position out of range");
    for (const auto& p : m.points)
        if (p.p >= m.positions.size()) finding("index", "point position out of range");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    ObjOptions o;
    o.load_mtl = false;
    o.threads = 1;
    o.max_warnings = 8;
    auto a = parse_obj_reference(text, "fuzz.obj", o);
    auto whole = parse_obj(text, "fuzz.obj", o);  // one thread, one chunk: the one-pass path
    o.chunk_bytes = 7;
    auto one = parse_obj(text, "fuzz.obj", o);  // the one-pass path in 7-byte chunks
    o.threads = 2;
    auto two = parse_obj(text, "fuzz.obj", o);  // prescan and pass 2 in 7-byte chunks
    o.threads = 1;
    // The prescan and the parse disagreeing is always a bug (the prescan's 64-byte fast path never runs on the
    // 7-byte chunks, so this compares it with the general path).
    for (const auto* r : {&a, &whole, &one, &two})
        if (!r->ok() && r->error().message.find("internal error") != std::string::npos) finding("internal", r->error().to_string());
    for (const auto* b : {&whole, &one, &two}) {
        if (a.ok() != b->ok()) finding("chunked", "one parse failed, the other did not");
        if (!a) {
            if (a.error().to_string() != b->error().to_string())
                finding("chunked error", a.error().to_string() + " vs " + b->error().to_string());
            continue;
        }
        const std::string d = mesh_difference(a->mesh, (*b)->mesh);
        if (!d.empty()) finding("chunked mesh", d);
        if (a->warning_count != (*b)->warning_count) finding("chunked", "warning counts differ");
        for (std::size_t i = 0; i < a->warnings.size() && i < (*b)->warnings.size(); ++i)
            if (a->warnings[i].to_string() != (*b)->warnings[i].to_string()) finding("chunked", "warnings differ");
    }
    if (!a) return 0;
    check_indices(a->mesh);
    if (a->warning_count == 0) {
        auto c = parse_obj_reference(encode_obj(a->mesh, ""), "rt.obj", o);
        if (!c) finding("round trip", c.error().to_string());
        const std::string rd = mesh_difference(a->mesh, c->mesh);
        if (!rd.empty()) finding("round trip", rd);
    }
    return 0;
}
