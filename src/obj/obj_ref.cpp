// The reference path of the OBJ reader: the whole text as one chunk on one thread, the same passes in their
// plainest order (no chunk boundaries, no crossing state). parse_obj must give the same Mesh, warnings and
// errors for every chunk size and thread count; the tests and the fuzzer compare the two.
#include "facetex/obj.hpp"

#include "obj_internal.hpp"

namespace facetex {

Result<ObjResult> parse_obj_reference(std::string_view text, const std::string& name, const ObjOptions& options) {
    obj_detail::TextSource src;
    src.data = text.data();
    src.size = text.size();
    return obj_detail::parse_buffer(src, name, options, obj_detail::ChunkPlan{obj_detail::kWholeText, 1});
}

Result<ObjResult> load_obj_file_reference(const std::string& path, const ObjOptions& options) {
    return obj_detail::load_file(path, options, obj_detail::ChunkPlan{obj_detail::kWholeText, 1});
}

}  // namespace facetex
