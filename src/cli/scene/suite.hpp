// The oracle's scene suite (SPEC.md §7.5): procedural meshes, textures and cameras written into a folder,
// each scene a `facetex render` argument list (MESH.obj then its options, or `--scene S.json` for the
// scenes that need scene files: several draws, model matrices, per-material textures). Used by
// facetex-oracle (which renders each with `facetex render` and `facetex-gl`) and `facetex scenes export`.
#pragma once

#include "facetex/common.hpp"

#include <string>
#include <vector>

namespace facetex::scene {

struct SuiteScene {
    std::string name;
    std::vector<std::string> args;  // render options after (and including) MESH.obj, without -o/--depth
    bool exact = true, native = true;
};

// Writes the suite's files into `dir` and appends its scenes to `suite`; the spot cow and the Lee
// Perry-Smith head are added when `data` (the shared data folder, may be empty) holds them.
Status write_suite(const std::string& dir, std::vector<SuiteScene>& suite, const std::string& data);

}  // namespace facetex::scene
