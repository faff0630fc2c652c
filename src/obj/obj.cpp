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
// is the plain reference path. On one thread parse_obj/load_obj_file take the one-pass path instead
// (parse_one_pass: no prescan, the same pass-2 code; any error falls back to the passes above).
// obj_internal.hpp lists the file of each step.
#include "facetex/obj.hpp"

#include "obj_internal.hpp"

#include "facetex/io.hpp"
#include "facetex/parallel.hpp"
#include "facetex/path.hpp"

#include <cassert>
#include <cerrno>
#include <optional>
#if !defined(FACETEX_CORE_ONLY)
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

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

namespace {

// After pass 2 (or the one pass): merging in chunk order, the materials, pass 3.
Result<ObjResult> finish(std::vector<ChunkResult>& chunks, const Counts& totals, const std::string& name,
                         const ObjOptions& opt, int threads, ObjResult& res) {
    NameMerge names = merge_names(chunks, res);
    collect_warnings(chunks, name, opt, res);
    if (Status st = check_is_obj(chunks, name); !st) return st.error();
    if (Status st = resolve_materials(chunks, name, opt, names, res); !st) return st.error();
    fix_up_chunks(chunks, names.maps, res.mesh, threads);
    merge_vertex_attributes(chunks, totals, name, opt, res);
    res.polygons = static_cast<std::uint64_t>(totals.faces);
    res.line_elements = static_cast<std::uint64_t>(totals.lelems);
    res.point_elements = static_cast<std::uint64_t>(totals.pelems);
    return std::move(res);
}

// The one-pass path (one thread): no prescan. The chunks are parsed in file order, each with the counts of
// those before it as its base (known by then), into arrays reserved from estimate_counts; every index is
// bounded only by kMaxCount while parsing and checked against the final counts after it (the per-chunk
// maxima). Everything else is pass 2's code, so a text that passes gives what the two-pass path gives. On
// an error in any chunk, an index past the final counts or a count over kMaxCount, nullopt: the caller
// runs the two-pass path, which reports the first error with its line and column exactly as it always does
// (a parse error after an out-of-range index, for example, must not be the one reported).
std::optional<Result<ObjResult>> parse_one_pass(const TextSource& src, const std::string& name,
                                                const ObjOptions& opt, std::size_t start,
                                                std::vector<ChunkResult>& chunks) {
    Counts estimate;
    if (!estimate_counts(src, start, estimate)) return Result<ObjResult>(Error(name, std::string("read failed: ") + std::strerror(errno)));
    ObjResult res;
    reserve_mesh(res.mesh, estimate);
    ChunkRunner runner(src, chunks, 1, name);
    Counts base;
    bool failed = false;
    if (Status st = runner.each([&](ChunkResult& ch) {
            if (failed) return;
            ch.base = base;
            parse_chunk_appending(ch, res.mesh, opt);
            failed = ch.failed;
            base.add(ch.count);
        });
        !st)
        return Result<ObjResult>(st.error());
    if (failed) return std::nullopt;
    auto counted = sum_counts(chunks, name);  // the same bases; the kMaxCount limits
    if (!counted) return std::nullopt;
    const Counts totals = *counted;
    for (const ChunkResult& ch : chunks)
        if (ch.max_index[0] > std::uint64_t(totals.v) || ch.max_index[1] > std::uint64_t(totals.vt) ||
            ch.max_index[2] > std::uint64_t(totals.vn))
            return std::nullopt;
    // The arrays ran ahead of the writes (parse_chunk_appending): trimmed to the counts (no element moves).
    Mesh& m = res.mesh;
    m.positions.resize(static_cast<std::size_t>(totals.v));
    m.texcoords.resize(static_cast<std::size_t>(totals.vt));
    m.normals.resize(static_cast<std::size_t>(totals.vn));
    m.triangles.resize(static_cast<std::size_t>(totals.tris));
    m.lines.resize(static_cast<std::size_t>(totals.segs));
    m.points.resize(static_cast<std::size_t>(totals.points));
    return finish(chunks, totals, name, opt, 1, res);
}

}  // namespace

Result<ObjResult> parse_buffer(const TextSource& src, const std::string& name, const ObjOptions& opt,
                               const ChunkPlan& plan) {
    auto start = check_text_header(src, name);
    if (!start) return start.error();
    auto cut = cut_chunks(src, *start, plan.chunk_bytes, name);
    if (!cut) return cut.error();
    std::vector<ChunkResult>& chunks = *cut;
    if (plan.one_pass) {
        if (auto r = parse_one_pass(src, name, opt, *start, chunks)) return std::move(*r);
        for (ChunkResult& ch : chunks) {  // the two-pass path starts from fresh chunks
            ChunkResult fresh;
            fresh.off = ch.off;
            fresh.off_end = ch.off_end;
            ch = std::move(fresh);
        }
    }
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

    return finish(chunks, totals, name, opt, plan.threads, res);
}

#if !defined(FACETEX_CORE_ONLY)  // files: not in the core without an OS (SPEC.md §8.8)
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
#endif

namespace {

// The fast path's plan: ObjOptions' chunk size and threads. chunk_bytes 0 once meant "one chunk"; that path
// is parse_obj_reference now, and a 0 here would cut a chunk per statement, so it is refused by name.
Result<ChunkPlan> chunked_plan(const std::string& name, const ObjOptions& options) {
    if (options.chunk_bytes == 0)
        return Error(name, "ObjOptions::chunk_bytes must be > 0 (the one-chunk path is parse_obj_reference)");
    ChunkPlan plan{options.chunk_bytes, options.threads};
    // One thread: the one-pass path (pass 1's counts only serve to split the work between threads).
    plan.one_pass = (options.threads > 0 ? options.threads : default_threads()) == 1;
    return plan;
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

#if !defined(FACETEX_CORE_ONLY)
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
#endif

}  // namespace facetex
