// Wavefront OBJ reader (facetex/obj.hpp, SPEC.md section 1): the chain of passes and the public entry points.
//
// Structure (after fast_obj/rapidobj): the buffer is cut into chunks at statement boundaries (chunk size fixed
// by ObjOptions::chunk_bytes, never by the thread count). Pass 1 (prescan) counts, per chunk, physical lines
// and every element kind, so pass 2 knows each chunk's global line number, the number of positions/texcoords/
// normals defined before it (relative indices resolve exactly) and the final totals (every index is validated
// as it is read), and writes straight into arrays allocated once at their final size. State that crosses
// chunks (usemtl/g/o/s) is recorded as "inherit" and fixed up in chunk order by pass 3. Names are resolved to
// global ids by first appearance in chunk order, which equals first appearance in the file. Hence the result
// is identical for any chunking and thread count; parse_obj_reference (obj_ref.cpp, one chunk, one thread)
// is the plain reference path. obj_internal.hpp lists the file of each step.
#include "facetex/obj.hpp"

#include "obj_internal.hpp"

#include "facetex/io.hpp"
#include "facetex/path.hpp"

#include <cassert>
#include <cerrno>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace facetex {

std::string ObjWarning::to_string() const {
    std::string s = file.empty() ? std::string("<memory>") : file;
    if (line > 0) {
        s += ":" + std::to_string(line);
        if (column > 0) s += ":" + std::to_string(column);
    }
    return s + ": warning: " + message;
}

namespace obj_detail {

Result<ObjResult> parse_buffer(const TextSource& src, const std::string& name, const ObjOptions& opt,
                               const ChunkPlan& plan) {
    auto start = check_text_header(src, name);
    if (!start) return start.error();
    auto cut = cut_chunks(src, *start, plan.chunk_bytes, name);
    if (!cut) return cut.error();
    std::vector<ChunkResult>& chunks = *cut;
    ChunkRunner runner(src, chunks, plan.threads, name);

    // Pass 1: counts, bases, totals.
    if (Status st = runner.each([](ChunkResult& ch) { ch.count = prescan(ch.begin, ch.end); }); !st) return st.error();
    auto counted = sum_counts(chunks, name);
    if (!counted) return counted.error();
    const Counts totals = *counted;

    // Pass 2: every chunk into the arrays at their final size.
    ObjResult res;
    const Sinks sinks = allocate_mesh(res.mesh, totals, plan.threads);
    if (Status st = runner.each([&](ChunkResult& ch) { parse_chunk(ch, totals, sinks, opt); }); !st) return st.error();
    if (Status st = first_chunk_error(chunks, name); !st) return st.error();

    // Merging in chunk order, the materials, pass 3.
    NameMerge names = merge_names(chunks, res);
    collect_warnings(chunks, name, opt, res);
    if (Status st = check_is_obj(chunks, name); !st) return st.error();
    if (Status st = resolve_materials(chunks, name, opt, names, res); !st) return st.error();
    fix_up_chunks(chunks, names.maps, res.mesh, plan.threads);
    merge_vertex_attributes(chunks, totals, name, opt, res);
    res.polygons = static_cast<std::uint64_t>(totals.faces);
    res.line_elements = static_cast<std::uint64_t>(totals.lelems);
    res.point_elements = static_cast<std::uint64_t>(totals.pelems);
    return res;
}

Result<ObjResult> load_file(const std::string& path, const ObjOptions& options, const ChunkPlan& plan) {
    ObjOptions opt = options;
    if (opt.mtl_dir.empty()) opt.mtl_dir = dir_name(path);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Error(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0) {
        ::close(fd);
        if (S_ISDIR(st.st_mode)) return Error(path, "is a directory, expected an OBJ file");
        auto bytes = read_file(path);  // empty or special files: plain read
        if (!bytes) return bytes.error();
        TextSource mem;
        mem.data = reinterpret_cast<const char*>(bytes->data());
        mem.size = bytes->size();
        return parse_buffer(mem, path, opt, plan);
    }
    TextSource src;
    src.fd = fd;
    src.size = static_cast<std::size_t>(st.st_size);
    src.map = plan.map_file;
#if defined(POSIX_FADV_SEQUENTIAL)
    ::posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);  // a hint for the read-ahead of a file not yet cached
#endif
    auto r = parse_buffer(src, path, opt, plan);
    ::close(fd);
    return r;
}

namespace {

// The fast path's plan: ObjOptions' chunk size and threads. chunk_bytes 0 once meant "one chunk"; that path
// is parse_obj_reference now, and a 0 here would cut a chunk per statement, so it is refused by name.
Result<ChunkPlan> chunked_plan(const std::string& name, const ObjOptions& options) {
    if (options.chunk_bytes == 0)
        return Error(name, "ObjOptions::chunk_bytes must be > 0 (the one-chunk path is parse_obj_reference)");
    return ChunkPlan{options.chunk_bytes, options.threads};
}

}  // namespace

}  // namespace obj_detail

Result<ObjResult> parse_obj(std::string_view text, const std::string& name, const ObjOptions& options) {
    obj_detail::TextSource src;
    src.data = text.data();
    src.size = text.size();
    auto plan = obj_detail::chunked_plan(name, options);
    if (!plan) return plan.error();
    return obj_detail::parse_buffer(src, name, options, *plan);
}

Result<ObjResult> load_obj_file(const std::string& path, const ObjOptions& options) {
    auto plan = obj_detail::chunked_plan(path, options);
    if (!plan) return plan.error();
    return obj_detail::load_file(path, options, *plan);
}

Result<Mesh> load_obj(const std::string& path, const ObjOptions& options) {
    auto r = load_obj_file(path, options);
    if (!r) return r.error();
    return std::move(r->mesh);
}

}  // namespace facetex
