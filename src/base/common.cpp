// Errors and version (facetex/common.hpp).
#include "facetex/common.hpp"

namespace facetex {

std::string Error::to_string() const {
    std::string s;
    if (!file.empty()) {
        s += file;
        if (line > 0) {
            s += ':' + std::to_string(line);
            if (column > 0) s += ':' + std::to_string(column);
        }
        s += ": ";
    }
    s += "error: ";
    s += message;
    return s;
}

const char* version() { return FACETEX_VERSION; }

}  // namespace facetex
