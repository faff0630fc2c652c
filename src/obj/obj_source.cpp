// Where the OBJ text comes from and how it is cut (SPEC.md 1.1): memory or a file mapped chunk by chunk
// (obj_internal.hpp says why chunk by chunk), the header checks, the chunk boundaries, and running a pass
// over every chunk in parallel.
#include "obj_internal.hpp"

#include "facetex/parallel.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#if !defined(FACETEX_CORE_ONLY)
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

namespace facetex::obj_detail {

bool read_at(int fd, char* dst, std::size_t n, std::size_t off) {
#if defined(FACETEX_CORE_ONLY)
    // No file system in the core (SPEC.md §8.8): a source is always memory (parse_obj), never a descriptor.
    (void)fd, (void)dst, (void)n, (void)off;
    errno = EBADF;
    return false;
#else
    while (n > 0) {
        const ssize_t r = ::pread(fd, dst, n, static_cast<off_t>(off));
        if (r < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        if (r == 0) {
            errno = EIO;
            return false;
        }
        dst += r;
        off += static_cast<std::size_t>(r);
        n -= static_cast<std::size_t>(r);
    }
    return true;
#endif
}

// Reads a window from 2 bytes before `at` (the look-back of continued()), 4 KiB first, and doubles it until the
// answer does not depend on the bytes past the window.
bool find_boundary_in_file(int fd, std::size_t start, std::size_t at, std::size_t size, std::size_t& out) {
    const std::size_t wb = at >= start + 2 ? at - 2 : start;
    std::vector<char> w;
    for (std::size_t len = std::size_t(4) << 10;; len *= 2) {
        const std::size_t we = std::min(size, wb + len);
        w.resize(we - wb);
        if (!read_at(fd, w.data(), w.size(), wb)) return false;
        const char* r = find_boundary(w.data(), w.data() + (at - wb), w.data() + w.size());
        if (r < w.data() + w.size() || we == size) {
            out = wb + static_cast<std::size_t>(r - w.data());
            return true;
        }
    }
}

Result<std::size_t> check_text_header(const TextSource& src, const std::string& name) {
    const std::string& fname = name;
    const std::size_t size = src.size;
    // The header checks look at the first 4 KiB (after a BOM); a file source reads just those bytes here.
    std::vector<char> head;
    const char* data = src.data;
    if (!data) {
        head.resize(std::min(size, std::size_t(4096 + 3)));
        if (!read_at(src.fd, head.data(), head.size(), 0))
            return Error(fname, std::string("read failed: ") + std::strerror(errno));
        data = head.data();
    }
    const char* begin = data;
    const char* end = data + (src.data ? size : head.size());
    if (size >= 2 && ((begin[0] == '\xFF' && begin[1] == '\xFE') || (begin[0] == '\xFE' && begin[1] == '\xFF')))
        return Error(fname, 1, 1, std::string("UTF-16 encoded file (byte order mark ") +
                                      (begin[0] == '\xFF' ? "FF FE" : "FE FF") +
                                      "): OBJ must be UTF-8 or ASCII (convert with iconv -f UTF-16 -t UTF-8)");
    if (size >= 3 && std::memcmp(begin, "\xEF\xBB\xBF", 3) == 0) begin += 3;
    // Binary / UTF-16 without BOM: control bytes in the first 4 KiB.
    {
        // begin + min(length, 4096), not min(end, begin + 4096): an empty file has begin == end == nullptr,
        // and a non-zero offset on a null pointer is undefined (clang's UBSan reports it).
        const char* lim = begin + std::min<std::size_t>(static_cast<std::size_t>(end - begin), 4096);
        std::int64_t line = 1;
        const char* ls = begin;
        for (const char* q = begin; q < lim; ++q) {
            const unsigned char ch = static_cast<unsigned char>(*q);
            if (ch == '\n') { ++line; ls = q + 1; continue; }
            if (ch == '\r' || ch == '\t' || ch == '\f' || ch == '\v') continue;
            if (ch < 0x20 || ch == 0x7f) {
                const bool utf16 = ch == 0 && ((q > begin && q[-1] != 0 && q + 2 < lim && q[2] == 0) ||
                                               (q + 1 < lim && q[1] != 0 && q + 3 < lim && q[3] == 0 && q == begin));
                char buf[8];
                std::snprintf(buf, sizeof buf, "0x%02x", ch);
                return Error(fname, line, static_cast<std::int64_t>(q - ls) + 1,
                             utf16 ? std::string("NUL bytes between characters: a UTF-16 file without byte order mark? "
                                                 "OBJ must be UTF-8 or ASCII")
                                   : std::string("byte ") + buf + " is not text: a binary file, not an OBJ file");
            }
        }
    }

    // Chunks, as byte offsets [off, off_end) of the text.
    std::vector<ChunkResult> chunks;
    return static_cast<std::size_t>(begin - data);
}

bool estimate_counts(const TextSource& src, std::size_t start, Counts& out) {
    constexpr std::size_t kWindows = 32;
    const std::size_t bytes = src.size - start;
    // About 1/64 of the text in all (under 2 % of the time of a prescan of the whole text), windows of 4 to
    // 32 KiB.
    const std::size_t kWindow = std::clamp<std::size_t>(bytes / (64 * kWindows), std::size_t(4) << 10, std::size_t(32) << 10);
    out = Counts{};
    if (bytes == 0) return true;
    std::vector<char> buf;
    auto text = [&](std::size_t off, std::size_t n) -> const char* {
        if (src.data) return src.data + off;
        buf.resize(n);
        return read_at(src.fd, buf.data(), n, off) ? buf.data() : nullptr;
    };
    if (bytes <= kWindow * kWindows) {
        const char* t = text(start, bytes);
        if (!t) return false;
        out = prescan(t, t + bytes);
        return true;
    }
    Counts sum;
    std::size_t sampled = 0;
    for (std::size_t k = 0; k < kWindows; ++k) {
        const std::size_t off = start + (bytes - kWindow) / (kWindows - 1) * k;
        const char* t = text(off, kWindow);
        if (!t) return false;
        const char* b = k == 0 ? t : static_cast<const char*>(std::memchr(t, '\n', kWindow));
        const char* e = t + kWindow;
        while (e > t && e[-1] != '\n') --e;
        if (!b || e <= b + 1) continue;  // no whole line in the window
        if (k != 0) ++b;
        const Counts c = prescan(b, e);
        sum.add(c);
        sampled += static_cast<std::size_t>(e - b);
    }
    if (sampled == 0) return true;
    // n * bytes / sampled as q * n + r * n / sampled (bytes = q * sampled + r): n and r are below
    // sampled <= 1 MiB, so nothing overflows 64 bits.
    const std::uint64_t q = bytes / sampled, r = bytes % sampled;
    auto est = [&](std::int64_t n) {
        const auto u = static_cast<std::uint64_t>(n);
        return static_cast<std::int64_t>(q * u + r * u / sampled);
    };
    out.v = est(sum.v);
    out.vt = est(sum.vt);
    out.vn = est(sum.vn);
    out.tris = est(sum.tris);
    out.segs = est(sum.segs);
    out.points = est(sum.points);
    return true;
}

Result<std::vector<ChunkResult>> cut_chunks(const TextSource& src, std::size_t start, std::size_t chunk_bytes,
                                            const std::string& name) {
    std::vector<ChunkResult> chunks;
    const std::size_t size = src.size;
    std::size_t p = start;
    while (p < size) {
        std::size_t q = size;
        if (size - p > chunk_bytes) {
            if (src.data) {
                q = static_cast<std::size_t>(
                    find_boundary(src.data + start, src.data + p + chunk_bytes, src.data + size) - src.data);
            } else if (!find_boundary_in_file(src.fd, start, p + chunk_bytes, size, q)) {
                return Error(name, std::string("read failed: ") + std::strerror(errno));
            }
        }
        chunks.emplace_back();
        chunks.back().off = p;
        chunks.back().off_end = q;
        p = q;
    }
    return chunks;
}

// A file chunk's text: mapped with MAP_POPULATE (the page-cache pages themselves: no copy, and no fault per
// page), or, where mapping fails or the file got shorter, read into a pooled buffer (whose read reports the
// shorter file). Either way about one chunk per running thread is resident at a time.
Status ChunkRunner::each(const std::function<void(ChunkResult&)>& fn) {
#if defined(FACETEX_CORE_ONLY)
    // Memory only (read_at above): every chunk is a slice of the caller's text.
    (void)name_;  // only read errors name the source
    parallel_for(static_cast<std::int64_t>(chunks_.size()), threads_, [&](std::int64_t i) {
        ChunkResult& ch = chunks_[static_cast<std::size_t>(i)];
        ch.begin = src_.data + ch.off;
        ch.end = ch.begin + (ch.off_end - ch.off);
        fn(ch);
    });
    return Status::success();
#else
    static const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    parallel_for(static_cast<std::int64_t>(chunks_.size()), threads_, [&](std::int64_t i) {
        ChunkResult& ch = chunks_[static_cast<std::size_t>(i)];
        const std::size_t n = ch.off_end - ch.off;
        if (src_.data) {
            ch.begin = src_.data + ch.off;
            ch.end = ch.begin + n;
            fn(ch);
            return;
        }
        const std::size_t at = ch.off & ~(page - 1), len = ch.off_end - at;
        void* m = src_.map ? ::mmap(nullptr, len, PROT_READ, MAP_PRIVATE | MAP_POPULATE, src_.fd, static_cast<off_t>(at))
                           : MAP_FAILED;
        struct stat st {};
        if (m != MAP_FAILED && (::fstat(src_.fd, &st) != 0 || static_cast<std::size_t>(st.st_size) < ch.off_end)) {
            // The file got shorter since it was opened: touching the pages past its end would raise SIGBUS, so
            // pread below reports it as a read error instead.
            ::munmap(m, len);
            m = MAP_FAILED;
        }
        if (m != MAP_FAILED) {
            ch.begin = static_cast<const char*>(m) + (ch.off - at);
            ch.end = ch.begin + n;
            fn(ch);
            ::munmap(m, len);
            ch.begin = ch.end = nullptr;
            return;
        }
        BufferPool::Buffer b = pool_.acquire(n);
        if (!read_at(src_.fd, b.data.get(), n, ch.off)) {
            read_errno_[static_cast<std::size_t>(i)] = errno ? errno : EIO;
        } else {
            ch.begin = b.data.get();
            ch.end = ch.begin + n;
            fn(ch);
        }
        ch.begin = ch.end = nullptr;
        pool_.release(std::move(b));
    });
    for (int e : read_errno_)
        if (e) return Error(name_, std::string("read failed: ") + std::strerror(e));
    return Status::success();
#endif
}

}  // namespace facetex::obj_detail
