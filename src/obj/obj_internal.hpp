// Internal to the OBJ reader and writer: the triangulator (SPEC.md 1.4), shared so the writer can undo it, and
// the reader's fast number path (exposed for its test).
#pragma once

#include <glm/vec3.hpp>

#include <vector>

namespace facetex::obj_detail {

struct P2 {
    double x, y;
};

// Triangulates the ring of n corners with positions pos[0..n-1]. out receives n - 2 triples of corner numbers,
// each (prev, ear, next) of the ring at the time the ear was cut, the last one the final 3-ring; pts and rem
// are scratch. Returns true when the polygon was concave but over the ear-clipping limit (fanned instead).
bool triangulate(const glm::vec3* pos, int n, std::vector<int>& out, std::vector<P2>& pts, std::vector<int>& rem);

// The fast path of the reader's numbers: [-]digits[.digits][(e|E)[+-]digits] (at least one digit, at most 19
// significant-or-not digits before the exponent) whose value is provably the float std::from_chars gives
// (Clinger's conditions in float or in double, the latter unless the double lands exactly halfway between two
// floats). On true, out is that float and stop the byte after the number; false means "use from_chars" and is
// no judgement on the text. Reads only [p, end).
bool fast_float(const char* p, const char* end, float& out, const char*& stop);

}  // namespace facetex::obj_detail
