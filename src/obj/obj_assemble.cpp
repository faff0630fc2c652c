// Assembling the Mesh from the chunks of the OBJ reader (SPEC.md 1.2-1.4): allocation at the final sizes,
// the name tables merged in chunk order (= file order, so ids are by first appearance in the file), the state
// crossing chunk boundaries, pass 3 (state fix-up and triangulation) and the per-vertex attributes.
#include "obj_internal.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#if !defined(FACETEX_CORE_ONLY)
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace facetex::obj_detail {

namespace {

// Pass 3 for one polygon: rebuild the ring from the provisional fan and triangulate it for real.
struct Pass3Scratch {
    std::vector<glm::vec3> pos;
    std::vector<int> tri, rem;
    std::vector<P2> pts;
    std::vector<Triangle> ring;  // corner k in ring[k].p[0]/t[0]/n[0]
};

void finish_polygon(Mesh& m, const PendingPolygon& pp, Pass3Scratch& s) {
    Triangle* t = m.triangles.data() + pp.first_tri;
    const int n = static_cast<int>(pp.corners);
    s.ring.resize(static_cast<std::size_t>(n));
    s.pos.resize(static_cast<std::size_t>(n));
    auto set = [&](int k, const Triangle& tr, int j) {
        Triangle& r = s.ring[static_cast<std::size_t>(k)];
        r.p[0] = tr.p[j];
        r.t[0] = tr.t[j];
        r.n[0] = tr.n[j];
    };
    set(0, t[0], 0);
    set(1, t[0], 1);
    for (int i = 0; i + 2 < n; ++i) set(i + 2, t[i], 2);
    for (int i = 0; i < n; ++i) s.pos[static_cast<std::size_t>(i)] = m.positions[s.ring[static_cast<std::size_t>(i)].p[0]];
    triangulate(s.pos.data(), n, s.tri, s.pts, s.rem);
    for (int i = 0; i + 2 < n; ++i) {
        for (int j = 0; j < 3; ++j) {
            const Triangle& r = s.ring[static_cast<std::size_t>(s.tri[static_cast<std::size_t>(3 * i + j)])];
            t[i].p[j] = r.p[0];
            t[i].t[j] = r.t[0];
            t[i].n[j] = r.n[0];
        }
    }
}

inline std::int32_t map_id(std::int32_t local, const std::vector<std::int32_t>& table, std::int32_t start) {
    if (local == kInherit) return start;
    if (local < 0) return local;
    return table[static_cast<std::size_t>(local)];
}

#if !defined(FACETEX_CORE_ONLY)
// Which pages the large arrays get: MADV_NOHUGEPAGE or MADV_HUGEPAGE, decided once per process. Neither wins
// everywhere, measured on the two kinds of virtual machine facetex is benchmarked on, for the 155 MB of a
// 216 MB mesh: on one, zeroing fresh 2 MiB pages cost 3 to 5 times what zeroing recycled 4 KiB pages did
// (130-270 ms against 40-55 ms of kernel time: a new huge page comes from memory the host has not backed yet);
// on a paravirtualised (PVM) one, every 4 KiB page costs a hypervisor fault at its first user access (117 MB:
// 300 ms on first touch, 6 ms the second time) and huge pages take 512 times fewer (184 ms fresh, 12 ms
// recycled). So the process times the first touch of one 2 MiB huge page against 512 small ones (a few ms)
// and keeps the cheaper. FACETEX_HUGE_PAGES=0 or 1 skips the probe. Pages never change a byte: only the time.
int large_array_advice() {
    static const int advice = [] {
        if (const char* e = std::getenv("FACETEX_HUGE_PAGES")) {
            if (std::strcmp(e, "0") == 0) return MADV_NOHUGEPAGE;
            if (std::strcmp(e, "1") == 0) return MADV_HUGEPAGE;
        }
        constexpr std::size_t kHuge = std::size_t(2) << 20;
        void* m = ::mmap(nullptr, 3 * kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED) return MADV_NOHUGEPAGE;
        const auto base = (reinterpret_cast<std::uintptr_t>(m) + kHuge - 1) & ~(std::uintptr_t(kHuge) - 1);
        auto* huge = reinterpret_cast<unsigned char*>(base);
        unsigned char* small = huge + kHuge;
        ::madvise(huge, kHuge, MADV_HUGEPAGE);
        ::madvise(small, kHuge, MADV_NOHUGEPAGE);
        const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
        auto touch = [&](unsigned char* p) {
            const auto t0 = std::chrono::steady_clock::now();
            for (std::size_t o = 0; o < kHuge; o += page) *reinterpret_cast<volatile unsigned char*>(p + o) = 1;
            return std::chrono::steady_clock::now() - t0;
        };
        const auto t_small = touch(small);
        const auto t_huge = touch(huge);
        ::munmap(m, 3 * kHuge);
        return t_huge < t_small ? MADV_HUGEPAGE : MADV_NOHUGEPAGE;
    }();
    return advice;
}
#endif

// Reserves exactly n elements. Large arrays get the pages of large_array_advice (MADV_NOHUGEPAGE also keeps
// glibc.malloc.hugetlb=1, which the CLI sets, from asking for huge pages) and their page range is added to
// `ranges` so the caller can have them faulted in (zeroed) on several threads before the (single-threaded)
// resize writes them.
template <class T>
void reserve_exact(std::vector<T>& v, std::int64_t n, std::vector<std::pair<std::uintptr_t, std::uintptr_t>>& ranges) {
    const std::size_t count = static_cast<std::size_t>(n);
    v.reserve(count);
#if defined(FACETEX_CORE_ONLY)
    (void)ranges;  // no pages, no kernel: the core without an OS (SPEC.md §8.8)
#else
    const std::size_t bytes = count * sizeof(T);
    if (bytes >= (std::size_t(4) << 20)) {
        const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
        const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(v.data()) + page - 1) & ~(page - 1);
        const std::uintptr_t hi = (reinterpret_cast<std::uintptr_t>(v.data()) + bytes) & ~(page - 1);
        if (hi > lo) {
            ::madvise(reinterpret_cast<void*>(lo), hi - lo, large_array_advice());
            ranges.emplace_back(lo, hi);
        }
    }
#endif
}

// Faults in the given page ranges for writing, in pieces of 8 MiB on up to `threads` threads
// (MADV_POPULATE_WRITE, Linux 5.14; elsewhere, or if it fails, the pages are faulted by the first write as
// before). Only the kernel touches the memory: no C++ object is accessed.
void populate(const std::vector<std::pair<std::uintptr_t, std::uintptr_t>>& ranges, int threads) {
#if defined(__linux__) && !defined(FACETEX_CORE_ONLY)
    constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE, possibly missing from older headers
    constexpr std::uintptr_t kPiece = std::uintptr_t(8) << 20;
    std::vector<std::pair<std::uintptr_t, std::uintptr_t>> pieces;
    for (const auto& r : ranges)
        for (std::uintptr_t a = r.first; a < r.second; a += kPiece) pieces.emplace_back(a, std::min(r.second, a + kPiece));
    const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    parallel_for(static_cast<std::int64_t>(pieces.size()), threads, [&](std::int64_t i) {
        const auto& pc = pieces[static_cast<std::size_t>(i)];
        ::madvise(reinterpret_cast<void*>(pc.first), pc.second - pc.first, kPopulateWrite);
        // And one store of 0 per page from this thread (the page is zero already: nothing changes). On a
        // paravirtualised guest the hypervisor maps a page for user mode only at the first user access
        // (measured on the PVM machines: 117 MB populated by the kernel still took 150 ms at the first user
        // memset, 6 ms at the second), so without this the single-threaded resize below pays that for every
        // page; elsewhere it is one store per 4 KiB. The storage is the vector's reserved capacity: raw memory
        // no object lives in yet.
        for (std::uintptr_t a = pc.first; a < pc.second; a += page) *reinterpret_cast<volatile unsigned char*>(a) = 0;
    });
#else
    (void)ranges;
    (void)threads;
#endif
}

}  // namespace

Result<Counts> sum_counts(std::vector<ChunkResult>& chunks, const std::string& name) {
    Counts totals;
    for (auto& ch : chunks) {
        ch.base = totals;
        totals.add(ch.count);
    }
    struct Lim {
        std::int64_t n;
        const char* what;
    };
    for (const Lim& l : {Lim{totals.v, "positions"}, Lim{totals.vt, "texcoords"}, Lim{totals.vn, "normals"},
                         Lim{totals.tris, "triangles"}, Lim{totals.faces, "polygons"}, Lim{totals.segs, "line segments"},
                         Lim{totals.points, "points"}})
        if (l.n > kMaxCount)
            return Error(name, std::string("more than ") + std::to_string(kMaxCount) + " " + l.what +
                                   ": not representable with 32-bit indices");
    return totals;
}

Sinks allocate_mesh(Mesh& m, const Counts& totals, int threads) {
    std::vector<std::pair<std::uintptr_t, std::uintptr_t>> ranges;
    reserve_exact(m.positions, totals.v, ranges);
    reserve_exact(m.texcoords, totals.vt, ranges);
    reserve_exact(m.normals, totals.vn, ranges);
    reserve_exact(m.triangles, totals.tris, ranges);
    reserve_exact(m.lines, totals.segs, ranges);
    reserve_exact(m.points, totals.points, ranges);
    populate(ranges, threads);
    // The resizes write every element's default (value-initialisation: one pass over ~120 MB for the 216 MB
    // mesh, a third of a two-thread load, measured) and each is single-threaded; two threads take the
    // triangles and the rest side by side — different vectors, so no element is shared. Same contents either way.
    parallel_for(2, threads, [&](std::int64_t k) {
        if (k == 0) {
            m.triangles.resize(static_cast<std::size_t>(totals.tris));
            return;
        }
        m.positions.resize(static_cast<std::size_t>(totals.v));
        m.texcoords.resize(static_cast<std::size_t>(totals.vt));
        m.normals.resize(static_cast<std::size_t>(totals.vn));
        m.lines.resize(static_cast<std::size_t>(totals.segs));
        m.points.resize(static_cast<std::size_t>(totals.points));
    });
    return Sinks{m.positions.data(), m.texcoords.data(), m.normals.data(),
                 m.triangles.data(), m.lines.data(),     m.points.data()};
}

namespace {

// Reserves est + est / 4 + 64 elements; large arrays on 4 KiB pages (as reserve_exact) with the pages of
// the first `est` elements added to `ranges` (faulted in by populate: the ones the parse is expected to write).
template <class T>
void reserve_estimate(std::vector<T>& v, std::int64_t est,
                      std::vector<std::pair<std::uintptr_t, std::uintptr_t>>& ranges) {
    const std::size_t e = static_cast<std::size_t>(std::min<std::int64_t>(std::max<std::int64_t>(est, 0), kMaxCount));
    const std::size_t count = e + e / 4 + 64;
    v.reserve(count);
#if defined(FACETEX_CORE_ONLY)
    (void)ranges;
#else
    const std::size_t bytes = count * sizeof(T);
    if (bytes >= (std::size_t(4) << 20)) {
        const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
        const auto base = reinterpret_cast<std::uintptr_t>(v.data());
        const std::uintptr_t lo = (base + page - 1) & ~(page - 1);
        const std::uintptr_t hi = (base + bytes) & ~(page - 1);
        const std::uintptr_t used = (base + e * sizeof(T)) & ~(page - 1);
        if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, large_array_advice());
        if (used > lo) ranges.emplace_back(lo, used);
    }
#endif
}

}  // namespace

void reserve_mesh(Mesh& m, const Counts& estimate) {
    std::vector<std::pair<std::uintptr_t, std::uintptr_t>> ranges;
    reserve_estimate(m.positions, estimate.v, ranges);
    reserve_estimate(m.texcoords, estimate.vt, ranges);
    reserve_estimate(m.normals, estimate.vn, ranges);
    reserve_estimate(m.triangles, estimate.tris, ranges);
    reserve_estimate(m.lines, estimate.segs, ranges);
    reserve_estimate(m.points, estimate.points, ranges);
    populate(ranges, 1);
}

Status first_chunk_error(const std::vector<ChunkResult>& chunks, const std::string& name) {
    for (auto& ch : chunks)
        if (ch.failed) return Error(name, ch.error.line, ch.error.column, ch.error.message);
    return Status::success();
}

NameMerge merge_names(const std::vector<ChunkResult>& chunks, ObjResult& res) {
    Mesh& m = res.mesh;
    NameMerge out;
    std::vector<Mapping>& maps = out.maps;
    maps.resize(chunks.size());
    std::unordered_map<std::string, std::int32_t> obj_ids, grp_ids, mtl_ids;
    std::vector<std::string>& mtl_names = out.mtl_names;
    std::vector<std::pair<std::int64_t, std::int64_t>>& mtl_first = out.mtl_first;
    auto intern = [](std::vector<std::string>& names, std::unordered_map<std::string, std::int32_t>& ids,
                     const std::string& s) {
        auto it = ids.find(s);
        if (it != ids.end()) return it->second;
        const auto id = static_cast<std::int32_t>(names.size());
        names.push_back(s);
        ids.emplace(s, id);
        return id;
    };
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        const ChunkResult& ch = chunks[i];
        Mapping& mp = maps[i];
        for (auto& s : ch.objects) mp.obj.push_back(intern(m.objects, obj_ids, s));
        for (auto& s : ch.groups) mp.grp.push_back(intern(m.groups, grp_ids, s));
        for (std::size_t j = 0; j < ch.mtls.size(); ++j) {
            const std::size_t before = mtl_names.size();
            mp.mtl.push_back(intern(mtl_names, mtl_ids, ch.mtls[j]));
            if (mtl_names.size() != before) mtl_first.push_back(ch.mtl_pos[j]);
        }
        if (i > 0) {
            const Mapping& pm = maps[i - 1];
            const ChunkResult& pc = chunks[i - 1];
            mp.start_obj = map_id(pc.end_obj, pm.obj, pm.start_obj);
            mp.start_grp = map_id(pc.end_grp, pm.grp, pm.start_grp);
            mp.start_mtl = map_id(pc.end_mtl, pm.mtl, pm.start_mtl);
            mp.start_s = pc.end_s == kInheritS ? pm.start_s : pc.end_s;
        }
        for (auto& l : ch.mtllibs) res.mtllibs.push_back(l.first);
    }
    return out;
}

void collect_warnings(std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                      ObjResult& res) {
    for (auto& ch : chunks) {
        res.warning_count += ch.warning_count;
        for (auto& w : ch.warnings) {
            if (res.warnings.size() >= opt.max_warnings) break;
            w.file = name;
            res.warnings.push_back(std::move(w));
        }
    }
}

Status check_is_obj(const std::vector<ChunkResult>& chunks, const std::string& name) {
    std::int64_t recognized = 0, unknown = 0;
    for (auto& ch : chunks) {
        recognized += ch.recognized;
        unknown += ch.unknown;
    }
    if (recognized == 0 && unknown > 0) {
        for (auto& ch : chunks)
            if (ch.first_unknown_line)
                return Error(name, ch.first_unknown_line, 1,
                             "not an OBJ file: no OBJ statement found (first statement " + ch.first_unknown + ")");
    }
    return Status::success();
}

Status resolve_materials(const std::vector<ChunkResult>& chunks, const std::string& name, const ObjOptions& opt,
                         NameMerge& names, ObjResult& res) {
    std::vector<Mapping>& maps = names.maps;
    if (opt.load_mtl) {
        std::unordered_map<std::string, std::int32_t> mat_ids;
#if defined(FACETEX_CORE_ONLY)
        // No file system in the core (SPEC.md §8.8): MTL libraries are never read (the C API sets load_mtl off).
        return Error(name, "ObjOptions::load_mtl needs a file system (not in the core build)");
#else
        if (Status st = load_mtl_libraries(chunks, name, opt, mat_ids, res); !st) return st;
#endif
        // usemtl names → material indices.
        const std::vector<std::string>& mtl_names = names.mtl_names;
        std::vector<std::int32_t> resolved(mtl_names.size(), -1);
        for (std::size_t i = 0; i < mtl_names.size(); ++i) {
            auto it = mat_ids.find(mtl_names[i]);
            if (it != mat_ids.end()) {
                resolved[i] = it->second;
            } else {
                add_warning(res, opt.max_warnings,
                            ObjWarning{name, names.mtl_first[i].first, names.mtl_first[i].second,
                                       "unknown material '" + mtl_names[i] + "': the default material is used"});
            }
        }
        for (auto& mp : maps)
            for (auto& id : mp.mtl) id = resolved[static_cast<std::size_t>(id)];
    } else {
        for (auto& mp : maps)
            for (auto& id : mp.mtl) id = -1;
    }
    for (std::size_t i = 1; i < maps.size(); ++i) {  // start states were mapped through unresolved names
        const Mapping& pm = maps[i - 1];
        const ChunkResult& pc = chunks[i - 1];
        maps[i].start_mtl = map_id(pc.end_mtl, pm.mtl, pm.start_mtl);
    }
    return Status::success();
}

void fix_up_chunks(const std::vector<ChunkResult>& chunks, const std::vector<Mapping>& maps, Mesh& m, int threads) {
    parallel_for(static_cast<std::int64_t>(chunks.size()), threads, [&](std::int64_t i) {
        const ChunkResult& ch = chunks[static_cast<std::size_t>(i)];
        const Mapping& mp = maps[static_cast<std::size_t>(i)];
        // The stateless prefix holds the defaults (-1, -1, -1, 0): rewritten only when the start state is not.
        const bool keep_prefix = mp.start_mtl == -1 && mp.start_grp == -1 && mp.start_obj == -1 && mp.start_s == 0;
        auto fill = [&](auto* e, std::int64_t n) {
            for (std::int64_t k = 0; k < n; ++k, ++e) {
                e->material = mp.start_mtl;
                e->group = mp.start_grp;
                e->object = mp.start_obj;
            }
        };
        auto map = [&](auto* e, std::int64_t n) {
            for (std::int64_t k = 0; k < n; ++k, ++e) {
                e->material = map_id(e->material, mp.mtl, mp.start_mtl);
                e->group = map_id(e->group, mp.grp, mp.start_grp);
                e->object = map_id(e->object, mp.obj, mp.start_obj);
            }
        };
        Triangle* t = m.triangles.data() + ch.base.tris;
        if (!keep_prefix) {
            fill(t, ch.prefix_tris);
            for (std::int64_t k = 0; k < ch.prefix_tris; ++k) t[k].smoothing = mp.start_s;
        }
        map(t + ch.prefix_tris, ch.count.tris - ch.prefix_tris);
        for (std::int64_t k = ch.prefix_tris; k < ch.count.tris; ++k)
            if (t[k].smoothing == kInheritS) t[k].smoothing = mp.start_s;
        LineSegment* s = m.lines.data() + ch.base.segs;
        if (!keep_prefix) fill(s, ch.prefix_segs);
        map(s + ch.prefix_segs, ch.count.segs - ch.prefix_segs);
        Point* q = m.points.data() + ch.base.points;
        if (!keep_prefix) fill(q, ch.prefix_points);
        map(q + ch.prefix_points, ch.count.points - ch.prefix_points);
        Pass3Scratch scratch;
        for (const PendingPolygon& pp : ch.pending) finish_polygon(m, pp, scratch);
    });
}

void merge_vertex_attributes(const std::vector<ChunkResult>& chunks, const Counts& totals, const std::string& name,
                             const ObjOptions& opt, ObjResult& res) {
    Mesh& m = res.mesh;
    std::int64_t colored = 0, weighted = 0;
    for (auto& ch : chunks) {
        colored += ch.colored;
        weighted += ch.weighted;
    }
    if (colored > 0) {
        m.colors.assign(m.positions.size(), glm::vec3(1.0f));
        for (auto& ch : chunks)
            if (!ch.colors.empty()) std::copy(ch.colors.begin(), ch.colors.end(), m.colors.begin() + static_cast<std::ptrdiff_t>(ch.base.v));
        if (colored < totals.v)
            add_warning(res, opt.max_warnings,
                        ObjWarning{name, 0, 0, std::to_string(totals.v - colored) + " of " + std::to_string(totals.v) +
                                                   " vertices have no colour; they get (1, 1, 1)"});
    }
    if (weighted > 0) {
        m.position_w.assign(m.positions.size(), 1.0f);
        for (auto& ch : chunks)
            if (!ch.w.empty()) std::copy(ch.w.begin(), ch.w.end(), m.position_w.begin() + static_cast<std::ptrdiff_t>(ch.base.v));
    }
}

}  // namespace facetex::obj_detail
