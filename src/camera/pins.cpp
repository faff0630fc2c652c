// Pins of a pin file resolved to template points: facetex/landmarks.hpp resolve_pins, SPEC.md §3.3.1.
#include "facetex/landmarks.hpp"

#include "camera_internal.hpp"

namespace facetex {

using camera_detail::to_d;

namespace {

std::string pin_label(const PinEntry& p) {
    if (p.vertex == kNoIndex) return p.name;
    const std::string v = "vertex " + std::to_string(p.vertex);
    return p.name.empty() ? v : p.name + " (" + v + ")";
}

// The vertex pin of `view` that overrides the named pin `named`, or nullptr (the rule in landmarks.hpp).
const PinEntry* overriding_pin(const LandmarkView& view, const PinEntry& named, const MeshPoint* mp) {
    for (const PinEntry& q : view.pins) {
        if (q.vertex == kNoIndex) continue;
        if (q.name == named.name || (mp && mp->vertex != kNoIndex && mp->vertex == q.vertex)) return &q;
    }
    return nullptr;
}

}  // namespace

bool pins_need_map(const LandmarkFile& pins) {
    for (const LandmarkView& v : pins.views)
        for (const PinEntry& p : v.pins)
            if (p.vertex == kNoIndex) return true;
    return false;
}

Result<ResolvedView> resolve_pins(const LandmarkFile& pins, const LandmarkView& view, const Mesh& mesh,
                                  const MeshLandmarkMap* map, const std::string& file, const std::string& map_file,
                                  int width, int height) {
    ResolvedView out;
    out.name = view.name;
    bool named = false;
    for (const PinEntry& p : view.pins) named = named || p.vertex == kNoIndex;
    if (named && map && !pins.scheme.empty() && pins.scheme != map->scheme)
        return Error(file, pins.scheme_line, pins.scheme_column,
                     "landmarks: the pins' scheme is '" + pins.scheme + "' but the landmark map " + map_file + " is '" +
                         map->scheme + "'");
    for (std::size_t i = 0; i < view.pins.size(); ++i) {
        const PinEntry& p = view.pins[i];
        const std::string label = pin_label(p);
        auto fail = [&](const std::string& what) {
            return Error(file, p.line, p.column,
                         "landmarks: view '" + view.name + "' pin " + std::to_string(i) + " (" + label + "): " + what);
        };
        ResolvedPin r;
        r.label = label;
        r.vertex = p.vertex;
        r.pixel = glm::dvec2(p.x, p.y);
        r.confidence = p.confidence;
        r.line = p.line;
        r.column = p.column;
        const MeshPoint* mp = nullptr;
        if (p.vertex != kNoIndex) {
            if (p.vertex >= mesh.positions.size())
                return fail("vertex id " + std::to_string(p.vertex) + " out of range (the mesh has " +
                            std::to_string(mesh.positions.size()) + " vertices)");
            r.world = to_d(mesh.positions[p.vertex]);
        } else {
            if (!map) return fail("a named pin needs the template's landmark map (--mesh-landmarks M.json)");
            mp = find_mesh_point(*map, p.name);
            if (!mp) return fail("'" + p.name + "' is not in the landmark map " + map_file);
            r.world = mesh_point_position(mesh, *mp);
        }
        if (!(p.x >= 0.0 && p.x <= static_cast<double>(width) && p.y >= 0.0 && p.y <= static_cast<double>(height)))
            return fail("pixel (" + json_number(p.x) + ", " + json_number(p.y) + ") is outside the " +
                        std::to_string(width) + "x" + std::to_string(height) + " photo");
        if (p.vertex == kNoIndex && overriding_pin(view, p, mp)) {
            out.overridden.push_back(p.name);
            continue;
        }
        (p.vertex != kNoIndex ? out.vertex_pins : out.named_pins) += 1;
        out.pins.push_back(std::move(r));
    }
    return out;
}

}  // namespace facetex
