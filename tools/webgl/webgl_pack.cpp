// facetex-webgl-pack — the CPU half of the WebGL2 backend (SPEC.md §7.8). The browser page
// (tools/webgl/page.js) is a pure GPU executor: everything that decides a byte before the fragment stage is
// done here with the oracle's own code, as the GL variant does (SPEC.md §7.2 step 1), and the page's pixels
// come back here to be written with facetex's own PNG and PFM writers (so exact mode gives the oracle's
// files byte for byte, not just its pixels).
//
//   facetex-webgl-pack pack S.json --mode exact|native -o JOB.bin
//       Loads the scene (§7.6), prepares every part's draw (prepare_draw: the same validation as
//       facetex render), and writes one job file (format below). exact: every primitive that reaches the
//       fragment stage (§5.1–5.5 through src/raster/raster_setup.hpp), as the 240-byte record of §7.2;
//       native: the world-space corners with their attributes and the draw's MVP. A mipmapped part needs the
//       exported levels `<texture stem>.mip<k>.png` beside its texture (facetex scenes export writes them);
//       when one is missing the scene is skipped: message on stderr, exit 77, nothing written.
//   facetex-webgl-pack write RESULT.bin -o OUT.png [--depth OUT.pfm] [--against DIR] [--json]
//       RESULT.bin is what the page sent back (format below). Writes the PNG (RGBA8, row 0 = top) and the
//       depth PFM (§5.9). With --against DIR (a scene folder of `facetex scenes export`): compares with
//       DIR/oracle.png and DIR/depth.pfm and prints one JSON line (covered, coverage_mismatch,
//       max_diff_covered, covered_over_1, pixels_differing, psnr_db, depth_max_diff, png_identical,
//       pfm_identical).
//   facetex-webgl-pack selftest -o JOB.bin [--count N] / selftest-check RESULT.bin [--count N]
//       The page's arithmetic self-test (§7.8, as facetex-gl --self-test): a job of N input pairs, and the
//       check of the page's results against the CPU's IEEE operations (one report line; exit 1 on a wrong one).
//   facetex-webgl-pack mips TEXTURE.png
//       Writes TEXTURE's levels 1..q as `<stem>.mip<k>.png` beside it with the library's make_mip_chain
//       (§5.11): for test setups of scene folders made before the exporter wrote the levels.
//
// Job file: "FTWJ", uint32 LE n, n bytes of JSON header, then the binary area (offsets in the header are
// from its start, 16-byte aligned). Result file: "FTWR", uint32 W, uint32 H, then W·H·4 colour bytes and
// W·H uint32 depth bits, both in GL row order (row 0 = bottom).
#include "raster_setup.hpp"  // src/raster: the fast path's set-up code (§5.1–5.5), as tools/gl uses it
#include "scene.hpp"         // src/cli/scene: scene files

#include "facetex/image.hpp"
#include "facetex/io.hpp"
#include "facetex/path.hpp"
#include "facetex/raster.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace facetex;
using namespace facetex::raster_detail;

namespace {

std::uint32_t bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

// One primitive for the exact fragment shader: the record of SPEC.md §7.2 step 1 (the layout of
// tools/gl's GpuPrim), read by page.js as 15 RGBA32UI texels.
struct WebglPrim {
    std::int32_t e[3][4];
    std::int32_t bias_tri[4];
    std::int32_t bbox[4];
    std::int32_t wire[3][2];
    std::int32_t pad[2];
    float zc[4];
    float q[4];
    float a[16];
    float gx[4];
    float gy[4];
};
static_assert(sizeof(WebglPrim) == 240, "15 texels of RGBA32UI");

void fill_prim(const Prim& p, const FragConsts& fc, WebglPrim& g) {
    std::memset(&g, 0, sizeof g);
    for (int k = 0; k < 3; ++k) {
        g.e[k][0] = fc.edge[k].dx;
        g.e[k][1] = fc.edge[k].dy;
        g.e[k][2] = fc.edge[k].ax;
        g.e[k][3] = fc.edge[k].ay;
        g.bias_tri[k] = static_cast<std::int32_t>(fc.edge[k].bias);
        const std::uint64_t t = static_cast<std::uint64_t>(fc.wire_thr[k]);
        g.wire[k][0] = static_cast<std::int32_t>(static_cast<std::uint32_t>(t >> 32));
        g.wire[k][1] = static_cast<std::int32_t>(static_cast<std::uint32_t>(t));
        g.zc[k] = fc.zc[k];
        g.q[k] = fc.q[k];
        for (int j = 0; j < kAttrs; ++j) g.a[k * kAttrs + j] = fc.a[k][j];
        g.gx[k] = fc.gx[k];
        g.gy[k] = fc.gy[k];
    }
    g.bias_tri[3] = static_cast<std::int32_t>(fc.tri);
    g.bbox[0] = p.bx0;
    g.bbox[1] = p.by0;
    g.bbox[2] = p.bx1;
    g.bbox[3] = p.by1;
}

// §5.1–5.5 with the library's own code, every primitive that reaches the fragment stage in submission order
// (the loop of the fast path's set-up and of tools/gl's setup_on_cpu: vertex stage, outcodes, trivial
// rejection, clipping and fan set-up).
std::vector<WebglPrim> setup_prims(const Mesh& mesh, const DrawState& ds) {
    std::vector<WebglPrim> out;
    out.reserve(mesh.triangles.size());
    auto emit = [&](const Prim& p, const float* attrs) {
        FragConsts fc{};
        make_frag_consts(ds, p, attrs, fc);
        out.emplace_back();
        fill_prim(p, fc, out.back());
    };
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const Triangle& t = mesh.triangles[i];
        ClipVert cv[3];
        std::uint32_t o[3];
        for (int k = 0; k < 3; ++k) {
            const glm::vec3& p = mesh.positions[t.p[k]];
            const glm::vec4 cl = mat_mul_vec(ds.mvp, glm::vec4(p.x, p.y, p.z, 1.0f));
            for (int c = 0; c < 4; ++c) cv[k].c[c] = cl[c];
            corner_attrs(mesh, t, k, ds, cv[k].a);
            o[k] = outcode(cv[k].c);
        }
        if ((o[0] | o[1] | o[2]) & kBad) continue;
        if (o[0] & o[1] & o[2] & kRejectMask) continue;
        (void)clip_and_emit(ds, cv, (o[0] | o[1] | o[2]) & kClipMask, static_cast<std::uint32_t>(i), emit);
    }
    return out;
}

// The job's binary area and its JSON header, built side by side.
struct Job {
    std::vector<std::uint8_t> bin;
    std::string json;
    // Appends bytes (16-byte aligned) and returns their offset.
    std::size_t add(const void* p, std::size_t n) {
        while (bin.size() % 16) bin.push_back(0);
        const std::size_t off = bin.size();
        const auto* b = static_cast<const std::uint8_t*>(p);
        bin.insert(bin.end(), b, b + n);
        return off;
    }
};

std::string num(long long v) { return std::to_string(v); }
std::string json_str(const std::string& s) {
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        if (static_cast<unsigned char>(c) < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            o += b;
            continue;
        }
        o += c;
    }
    return o + "\"";
}
std::string rgba(std::uint32_t packed) {
    return "[" + num(packed & 255u) + "," + num((packed >> 8) & 255u) + "," + num((packed >> 16) & 255u) + "," +
           num(packed >> 24) + "]";
}

// A texture level's RGBA8 bytes; bottom_first: GL's row order for native uploads (t = OBJ v), else row 0 = top
// (the exact shader flips rows itself, §7.2 step 8).
std::vector<std::uint8_t> level_bytes(const Texture& t, bool bottom_first) {
    std::vector<std::uint8_t> b(std::size_t(t.width) * std::size_t(t.height) * 4);
    for (int j = 0; j < t.height; ++j) {
        const int src = bottom_first ? t.height - 1 - j : j;
        for (int i = 0; i < t.width; ++i)
            store_rgba(&b[(std::size_t(j) * std::size_t(t.width) + std::size_t(i)) * 4],
                       t.texels[std::size_t(src) * std::size_t(t.width) + std::size_t(i)]);
    }
    return b;
}

// "<dir>/<stem>.mip<k>.png" for the texture file `path`.
std::string level_path(const std::string& path, int k) {
    std::string stem = path;
    const std::size_t slash = stem.find_last_of('/');
    const std::size_t dot = stem.find_last_of('.');
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem = stem.substr(0, dot);
    return stem + ".mip" + std::to_string(k) + ".png";
}

int levels_after_zero(int w, int h) {
    int q = 0;
    while (w > 1 || h > 1) {
        w = std::max(1, w >> 1);
        h = std::max(1, h >> 1);
        ++q;
    }
    return q;
}

struct Skip {
    std::string message;
};

int cmd_pack(const std::string& scene_path, const std::string& mode, const std::string& out) {
    const bool exact = mode == "exact";
    auto ls = scene::open_scene(scene_path);
    if (!ls) {
        std::fprintf(stderr, "facetex-webgl-pack: %s\n", ls.error().to_string().c_str());
        return 1;
    }
    const int W = ls->camera.width, H = ls->camera.height;
    Job job;
    std::vector<std::uint32_t> tables;
    tables.insert(tables.end(), srgb_decode16_table(), srgb_decode16_table() + 256);
    tables.insert(tables.end(), srgb_encode16_thresholds(), srgb_encode16_thresholds() + 256);
    tables.insert(tables.end(), lod_log2_thresholds(), lod_log2_thresholds() + 128);
    tables.resize(768, 0u);  // three rows of 256 for the page's R32UI table texture
    const std::size_t tables_off = job.add(tables.data(), tables.size() * 4);
    const Rgba8 bg = ls->spec.background;
    std::string draws;
    bool srgb_target = false;
    std::deque<std::vector<Texture>> level_store;  // loaded mip levels (stable addresses for mip_levels)
    for (std::size_t k = 0; k < ls->parts.size(); ++k) {
        const scene::Part& part = ls->parts[k];
        RenderParams rp = ls->part_params(k, 1);
        // Mipmapped and sampling: the exported levels beside the texture (never computed here).
        if (rp.sampler.mip != MipFilter::none && rp.texture && !part.mesh.texcoords.empty()) {
            const int q = levels_after_zero(rp.texture->width, rp.texture->height);
            std::vector<Texture> lv;
            for (int d = 1; d <= q; ++d) {
                const std::string p = level_path(part.texture_path, d);
                if (!file_exists(p)) {
                    std::fprintf(stderr,
                                 "facetex-webgl-pack: %s: skipped: mip level file %s is missing (facetex scenes export "
                                 "writes the levels <texture stem>.mip<k>.png; WebGL never calls generateMipmap)\n",
                                 scene_path.c_str(), p.c_str());
                    return 77;
                }
                auto img = load_image(p);
                if (!img) {
                    std::fprintf(stderr, "facetex-webgl-pack: %s\n", img.error().to_string().c_str());
                    return 1;
                }
                lv.push_back(make_texture(img->view()));
            }
            level_store.push_back(std::move(lv));
            rp.mip_levels = &level_store.back();
        }
        const Framebuffer probe(W, H);
        DrawState ds;
        Status st = prepare_draw(part.mesh, rp, probe, ds);
        if (!st) {
            std::fprintf(stderr, "facetex-webgl-pack: %s: %s\n", scene_path.c_str(), st.error().to_string().c_str());
            return 1;
        }
        if (!exact && ds.wireframe) {
            std::fprintf(stderr, "facetex-webgl-pack: %s: --mode native does not implement the wireframe overlay "
                                 "(exact only, as the GL variant)\n", scene_path.c_str());
            return 2;
        }
        if (k == 0) srgb_target = ds.srgb_target;
        int shade = 0;  // 0 texture (unlit), 1 vertex colour, 2 flat, 3 lambert on texture, 4 lambert on flat
        switch (ds.shade) {
            case Shade::unlit: shade = ds.texture ? 0 : 2; break;
            case Shade::color: shade = 1; break;
            case Shade::flat: shade = 2; break;
            case Shade::lambert: shade = ds.texture ? 3 : 4; break;
        }
        std::string d = "{";
        d += "\"shade\":" + num(shade);
        d += ",\"flat\":" + rgba((ds.flat & 0xFFFFFFu) | (ds.flat_alpha << 24));
        d += ",\"wire\":" + std::string(ds.wireframe ? "true" : "false");
        d += ",\"wire_color\":" + rgba((ds.wire & 0xFFFFFFu) | (ds.wire_alpha << 24));
        d += ",\"filter\":" + num(ds.sampler.filter == Filter::nearest ? 0 : 1);
        d += ",\"wrap\":" + num(ds.sampler.wrap == Wrap::repeat ? 0 : (ds.sampler.wrap == Wrap::clamp ? 1 : 2));
        d += ",\"mip\":" + num(ds.mip == MipFilter::none ? 0 : (ds.mip == MipFilter::nearest ? 1 : 2));
        d += ",\"lod\":[" + num(ds.lod_bias_f) + "," + num(ds.min_lod_f) + "," + num(ds.max_lod_f) + "]";
        d += ",\"lod_bits\":[" + num(bits(rp.sampler.lod_bias)) + "," + num(bits(rp.sampler.min_lod)) + "," +
             num(bits(rp.sampler.max_lod)) + "]";
        d += ",\"srgb_texture\":" + std::string(ds.srgb_texture ? "true" : "false");
        d += ",\"blend\":" + std::string(ds.blend == Blend::alpha ? "true" : "false");
        d += ",\"depth_func\":" + num(ds.depth_func == DepthFunc::less ? 0 : (ds.depth_func == DepthFunc::lequal ? 1 : 2));
        d += ",\"depth_write\":" + std::string(ds.depth_write ? "true" : "false");
        d += ",\"light_bits\":[" + num(bits(ds.lx)) + "," + num(bits(ds.ly)) + "," + num(bits(ds.lz)) + "]";
        d += ",\"ambient_bits\":" + num(bits(ds.ambient)) + ",\"diffuse_bits\":" + num(bits(ds.diffuse));
        d += ",\"cull\":" + num(rp.cull == Cull::none ? 0 : (rp.cull == Cull::back ? 1 : 2));
        Viewport vp = rp.viewport;
        if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
        d += ",\"viewport\":[" + num(vp.x) + "," + num(vp.y) + "," + num(vp.width) + "," + num(vp.height) + "]";
        d += ",\"mvp_bits\":[";
        for (int c = 0; c < 16; ++c) d += (c ? "," : "") + num(bits(ds.mvp[c / 4][c % 4]));
        d += "]";
        if (ds.texture) {
            d += ",\"texture\":[";
            const std::size_t nlev = ds.levels.empty() ? 1 : ds.levels.size();
            for (std::size_t l = 0; l < nlev; ++l) {
                const Texture& t = l == 0 ? *ds.texture : *ds.levels[l];
                const auto b = level_bytes(t, !exact);
                const std::size_t off = job.add(b.data(), b.size());
                d += (l ? "," : "") + std::string("{\"w\":") + num(t.width) + ",\"h\":" + num(t.height) +
                     ",\"offset\":" + num(static_cast<long long>(off)) + "}";
            }
            d += "]";
        } else {
            d += ",\"texture\":null";
        }
        if (exact) {
            const std::vector<WebglPrim> prims = setup_prims(part.mesh, ds);
            const std::size_t off = prims.empty() ? 0 : job.add(prims.data(), prims.size() * sizeof(WebglPrim));
            d += ",\"prims\":{\"offset\":" + num(static_cast<long long>(off)) + ",\"count\":" +
                 num(static_cast<long long>(prims.size())) + "}";
        } else {
            std::vector<float> v;
            v.reserve(part.mesh.triangles.size() * 24);
            for (const Triangle& t : part.mesh.triangles)
                for (int c = 0; c < 3; ++c) {
                    float a[kAttrs];
                    corner_attrs(part.mesh, t, c, ds, a);
                    const glm::vec3& p = part.mesh.positions[t.p[c]];
                    const float vals[8] = {p.x, p.y, p.z, a[0], a[1], a[2], a[3], a[4]};
                    v.insert(v.end(), vals, vals + 8);
                }
            const std::size_t off = v.empty() ? 0 : job.add(v.data(), v.size() * 4);
            d += ",\"verts\":{\"offset\":" + num(static_cast<long long>(off)) + ",\"count\":" +
                 num(static_cast<long long>(v.size() / 8)) + "}";
        }
        d += "}";
        draws += (k ? ",\n" : "") + d;
    }
    const std::uint32_t bgp = pack(bg);
    std::string hdr = "{\"scene\":" + json_str(scene_path) + ",\"mode\":" + json_str(mode) + ",\"width\":" + num(W) +
                      ",\"height\":" + num(H) + ",\"background\":" + rgba(bgp) +
                      ",\"srgb_target\":" + (srgb_target ? "true" : "false") +
                      ",\"tables\":" + num(static_cast<long long>(tables_off)) + ",\"draws\":[\n" + draws + "]}";
    while ((8 + hdr.size()) % 16) hdr += ' ';
    std::vector<std::uint8_t> file(8);
    std::memcpy(file.data(), "FTWJ", 4);
    const std::uint32_t n = static_cast<std::uint32_t>(hdr.size());
    for (int i = 0; i < 4; ++i) file[std::size_t(4 + i)] = static_cast<std::uint8_t>(n >> (8 * i));
    file.insert(file.end(), hdr.begin(), hdr.end());
    file.insert(file.end(), job.bin.begin(), job.bin.end());
    Status st = write_file_atomic(out, file.data(), file.size());
    if (!st) {
        std::fprintf(stderr, "facetex-webgl-pack: %s\n", st.error().to_string().c_str());
        return 1;
    }
    return 0;
}

std::uint32_t rd32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

// Reads a PFM written by encode_depth_pfm (§5.9: "Pf", W H, -1.0, rows bottom to top) into row 0 = top.
bool read_pfm(const std::string& path, int W, int H, std::vector<float>& out) {
    auto f = read_file(path);
    if (!f) return false;
    const std::string head = "Pf\n" + std::to_string(W) + " " + std::to_string(H) + "\n-1.0\n";
    if (f->size() != head.size() + std::size_t(W) * std::size_t(H) * 4 || std::memcmp(f->data(), head.data(), head.size()))
        return false;
    out.assign(std::size_t(W) * std::size_t(H), 0.0f);
    const std::uint8_t* p = f->data() + head.size();
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::uint32_t b = rd32(p + (std::size_t(y) * std::size_t(W) + std::size_t(x)) * 4);
            float v;
            std::memcpy(&v, &b, 4);
            out[std::size_t(H - 1 - y) * std::size_t(W) + std::size_t(x)] = v;
        }
    return true;
}

int cmd_write(const std::string& in, const std::string& out, const std::string& depth, const std::string& against) {
    auto f = read_file(in);
    if (!f || f->size() < 12 || std::memcmp(f->data(), "FTWR", 4)) {
        std::fprintf(stderr, "facetex-webgl-pack: %s: error: not a result file of the WebGL page\n", in.c_str());
        return 1;
    }
    const std::uint32_t W = rd32(f->data() + 4), H = rd32(f->data() + 8);
    if (W < 1 || H < 1 || W > 16384 || H > 16384 || f->size() != 12 + std::size_t(W) * H * 8) {
        std::fprintf(stderr, "facetex-webgl-pack: %s: error: result size does not match %ux%u\n", in.c_str(), W, H);
        return 1;
    }
    Framebuffer fb{static_cast<int>(W), static_cast<int>(H)};
    const std::uint8_t* c = f->data() + 12;
    const std::uint8_t* z = c + std::size_t(W) * H * 4;
    const std::size_t row = std::size_t(W) * 4;
    for (std::uint32_t y = 0; y < H; ++y) {  // GL row y (bottom-up) → image row H − 1 − y
        std::memcpy(&fb.color.data[std::size_t(H - 1 - y) * row], c + std::size_t(y) * row, row);
        for (std::uint32_t x = 0; x < W; ++x) {
            const std::uint32_t b = rd32(z + (std::size_t(y) * W + x) * 4);
            float v;
            std::memcpy(&v, &b, 4);
            fb.depth[std::size_t(H - 1 - y) * W + x] = v;
        }
    }
    Status st = save_png(out, fb.color.view());
    if (st && !depth.empty()) {
        const auto pfm = encode_depth_pfm(fb);
        st = write_file_atomic(depth, pfm.data(), pfm.size());
    }
    if (!st) {
        std::fprintf(stderr, "facetex-webgl-pack: %s\n", st.error().to_string().c_str());
        return 1;
    }
    if (against.empty()) return 0;
    auto oracle = load_image(against + "/oracle.png", 4);
    std::vector<float> od;
    if (!oracle || oracle->width != int(W) || oracle->height != int(H) ||
        !read_pfm(against + "/depth.pfm", int(W), int(H), od)) {
        std::fprintf(stderr, "facetex-webgl-pack: %s: error: no oracle.png / depth.pfm of %ux%u there\n",
                     against.c_str(), W, H);
        return 1;
    }
    std::uint64_t covered = 0, mismatch = 0, over1 = 0, differing = 0;
    int maxd = 0;
    double sse = 0.0, dmax = 0.0;
    for (std::size_t i = 0; i < std::size_t(W) * H; ++i) {
        const std::uint8_t* a = &oracle->data[i * 4];
        const std::uint8_t* b = &fb.color.data[i * 4];
        const bool ca = a[3] != 0, cb = b[3] != 0;
        covered += ca;
        mismatch += ca != cb;
        int m = 0;
        for (int k = 0; k < 4; ++k) {
            const int e = std::abs(int(a[k]) - int(b[k]));
            m = std::max(m, e);
            sse += double(e) * double(e);
        }
        differing += m != 0;
        if (ca && cb) {
            maxd = std::max(maxd, m);
            over1 += m > 1;
            dmax = std::max(dmax, double(std::fabs(od[i] - fb.depth[i])));
        }
    }
    const double mse = sse / (double(W) * double(H) * 4.0);
    char psnr[32];
    if (mse == 0.0) std::snprintf(psnr, sizeof psnr, "\"inf\"");
    else std::snprintf(psnr, sizeof psnr, "%.2f", 10.0 * std::log10(255.0 * 255.0 / mse));
    auto png_a = read_file(against + "/oracle.png");
    auto png_b = read_file(out);
    auto pfm_a = read_file(against + "/depth.pfm");
    const bool png_same = png_a && png_b && *png_a == *png_b;
    bool pfm_same = false;
    if (!depth.empty()) {
        auto pfm_b = read_file(depth);
        pfm_same = pfm_a && pfm_b && *pfm_a == *pfm_b;
    }
    std::printf("{\"covered\": %llu, \"coverage_mismatch\": %llu, \"max_diff_covered\": %d, \"covered_over_1\": %llu, "
                "\"pixels_differing\": %llu, \"psnr_db\": %s, \"depth_max_diff\": %.3g, \"png_identical\": %s, "
                "\"pfm_identical\": %s}\n",
                static_cast<unsigned long long>(covered), static_cast<unsigned long long>(mismatch), maxd,
                static_cast<unsigned long long>(over1), static_cast<unsigned long long>(differing), psnr, dmax,
                png_same ? "true" : "false", pfm_same ? "true" : "false");
    return 0;
}

int cmd_mips(const std::string& path) {
    auto img = load_image(path);
    if (!img) {
        std::fprintf(stderr, "facetex-webgl-pack: %s\n", img.error().to_string().c_str());
        return 1;
    }
    const std::vector<Texture> chain = make_mip_chain(make_texture(img->view()));
    for (std::size_t k = 0; k < chain.size(); ++k) {
        const Texture& t = chain[k];
        Image out(t.width, t.height, 4);
        for (std::size_t i = 0; i < t.texels.size(); ++i) store_rgba(&out.data[i * 4], t.texels[i]);
        Status st = save_png(level_path(path, int(k) + 1), out.view());
        if (!st) {
            std::fprintf(stderr, "facetex-webgl-pack: %s\n", st.error().to_string().c_str());
            return 1;
        }
    }
    return 0;
}


// ---- the arithmetic self-test (the counterpart of facetex-gl --self-test, SPEC.md §7.8) -------------------
// Inputs (a, b) as bit patterns: the u64 check reads them as the 64-bit value a·2^32 + b (checked when
// a < 2^30: edge values are below 2^60), rcp and sqrt read a as a positive float, div reads a / b. Edge
// patterns first (powers of two, all-ones significands, 64-bit values halfway between two floats, both ways
// of ties to even, 2^k − 1), then a fixed pseudo-random set (a 64-bit LCG), as many as `count`.
struct SelfTestItem {
    std::uint32_t a, b;
    unsigned mask;  // bit f: result f is checked (0 u64→float, 1 rcp, 2 div, 3 sqrt)
};

std::uint32_t lcg_float(std::uint64_t& s, int lo, int hi, bool sign) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const std::uint32_t r = static_cast<std::uint32_t>(s >> 32);
    const std::uint32_t e = static_cast<std::uint32_t>(lo) + (r >> 8) % static_cast<std::uint32_t>(hi - lo + 1);
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const std::uint32_t m = static_cast<std::uint32_t>(s >> 41);
    return (sign && (r & 1u) ? 0x80000000u : 0u) | (e << 23) | m;
}

std::vector<SelfTestItem> self_test_items(int count) {
    std::vector<SelfTestItem> v;
    auto push = [&](std::uint32_t a, std::uint32_t b, unsigned m) { v.push_back({a, b, m | (a < (1u << 30) ? 1u : 0u)}); };
    for (std::uint32_t e = 1; e < 230; e += 7) {
        push(e << 23, 127u << 23, 14u);
        push((e << 23) | 0x7FFFFFu, (126u << 23) | 0x7FFFFFu, 14u);
    }
    for (int k = 0; k < 36; ++k) {
        const std::uint64_t half = ((std::uint64_t(0x1000001) << 1) | 1u) << k;
        const std::uint64_t tie = std::uint64_t(0x1000001) << (k + 1);
        const std::uint64_t tie3 = std::uint64_t(0x1000003) << (k + 1);
        for (std::uint64_t x : {half, tie, tie3, (std::uint64_t(1) << (k + 24)) - 1})
            if (x < (std::uint64_t(1) << 62)) push(static_cast<std::uint32_t>(x >> 32), static_cast<std::uint32_t>(x), 0u);
    }
    std::uint64_t s = 0x0123456789abcdefull;
    while (v.size() < std::size_t(count)) {
        const std::uint32_t a = lcg_float(s, 27, 227, false), b = lcg_float(s, 27, 227, false);
        push(a, b, 10u);
        const std::uint32_t c = lcg_float(s, 60, 190, true), d = lcg_float(s, 60, 190, false);
        push(c, d, 4u);
    }
    return v;
}

float as_float(std::uint32_t u) {
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

int cmd_selftest(const std::string& out, int count) {
    const std::vector<SelfTestItem> items = self_test_items(count);
    const int W = 512, H = int((items.size() + W - 1) / W);
    std::vector<std::uint32_t> texels(std::size_t(W) * std::size_t(H) * 4, 0u);
    for (std::size_t i = 0; i < items.size(); ++i) {
        texels[i * 4] = items[i].a;
        texels[i * 4 + 1] = items[i].b;
    }
    Job job;
    const std::size_t off = job.add(texels.data(), texels.size() * 4);
    std::string hdr = "{\"mode\":\"selftest\",\"width\":" + num(W) + ",\"height\":" + num(H) + ",\"count\":" +
                      num(static_cast<long long>(items.size())) + ",\"items\":" + num(static_cast<long long>(off)) + "}";
    while ((8 + hdr.size()) % 16) hdr += ' ';
    std::vector<std::uint8_t> file(8);
    std::memcpy(file.data(), "FTWJ", 4);
    const std::uint32_t n = static_cast<std::uint32_t>(hdr.size());
    for (int i = 0; i < 4; ++i) file[std::size_t(4 + i)] = static_cast<std::uint8_t>(n >> (8 * i));
    file.insert(file.end(), hdr.begin(), hdr.end());
    file.insert(file.end(), job.bin.begin(), job.bin.end());
    Status st = write_file_atomic(out, file.data(), file.size());
    if (!st) {
        std::fprintf(stderr, "facetex-webgl-pack: %s\n", st.error().to_string().c_str());
        return 1;
    }
    return 0;
}

// Compares the page's results ("FTWT", uint32 n, n × 4 uint32) with the CPU's IEEE binary32 operations.
int cmd_selftest_check(const std::string& in, int count) {
    const std::vector<SelfTestItem> items = self_test_items(count);
    auto f = read_file(in);
    if (!f || f->size() != 8 + items.size() * 16 || std::memcmp(f->data(), "FTWT", 4) || rd32(f->data() + 4) != items.size()) {
        std::fprintf(stderr, "facetex-webgl-pack: %s: error: not the page's self-test result for %zu inputs\n", in.c_str(),
                     items.size());
        return 1;
    }
    static const char* names[4] = {"int64->float", "1/x", "a/b", "sqrt"};
    std::uint64_t bad[4] = {0, 0, 0, 0};
    std::string first;
    for (std::size_t i = 0; i < items.size(); ++i) {
        const SelfTestItem& it = items[i];
        const float a = as_float(it.a), b = as_float(it.b);
        const std::uint32_t ref[4] = {
            bits(static_cast<float>(static_cast<std::int64_t>((std::uint64_t(it.a) << 32) | it.b))), bits(1.0f / a),
            bits(a / b), bits(std::sqrt(a))};
        for (int k = 0; k < 4; ++k) {
            if (!((it.mask >> k) & 1u)) continue;
            if (k == 2) {  // division only where the quotient is normal
                const std::uint32_t e = (ref[2] >> 23) & 255u;
                if (e == 0 || e == 255) continue;
            }
            const std::uint32_t got = rd32(f->data() + 8 + (i * 4 + std::size_t(k)) * 4);
            if (got != ref[k] && bad[k]++ == 0 && first.empty()) {
                char buf[160];
                std::snprintf(buf, sizeof buf, "%s(0x%08x, 0x%08x): GPU 0x%08x, CPU 0x%08x", names[k], it.a, it.b, got, ref[k]);
                first = buf;
            }
        }
    }
    std::printf("self-test: %zu inputs;", items.size());
    for (int k = 0; k < 4; ++k) std::printf(" %s %llu wrong;", names[k], static_cast<unsigned long long>(bad[k]));
    if (!first.empty()) std::printf(" first: %s", first.c_str());
    std::printf("\n");
    return bad[0] + bad[1] + bad[2] + bad[3] ? 1 : 0;
}

int usage() {
    std::fprintf(stderr,
                 "usage: facetex-webgl-pack pack S.json --mode exact|native -o JOB.bin\n"
                 "       facetex-webgl-pack write RESULT.bin -o OUT.png [--depth OUT.pfm] [--against SCENE_DIR]\n"
                 "       facetex-webgl-pack mips TEXTURE.png\n"
                 "       facetex-webgl-pack selftest -o JOB.bin [--count N]\n"
                 "       facetex-webgl-pack selftest-check RESULT.bin [--count N]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage();
    const std::string cmd = argv[1];
    const bool no_input = cmd == "selftest";  // selftest takes no input file
    if (argc < (no_input ? 2 : 3)) return usage();
    const std::string in = no_input ? std::string() : argv[2];
    std::string mode, out, depth, against;
    int count = 200000;
    for (int i = no_input ? 2 : 3; i < argc; ++i) {
        const std::string a = argv[i];
        if (i + 1 >= argc) return usage();
        const std::string v = argv[++i];
        if (a == "--mode") mode = v;
        else if (a == "-o") out = v;
        else if (a == "--depth") depth = v;
        else if (a == "--against") against = v;
        else if (a == "--count") count = std::atoi(v.c_str());
        else return usage();
    }
    if (cmd == "pack") {
        if ((mode != "exact" && mode != "native") || out.empty()) return usage();
        return cmd_pack(in, mode, out);
    }
    if (cmd == "write") {
        if (out.empty()) return usage();
        return cmd_write(in, out, depth, against);
    }
    if (cmd == "mips") return argc == 3 ? cmd_mips(in) : usage();
    if (count < 1 || count > 4000000) return usage();
    if (cmd == "selftest") return out.empty() ? usage() : cmd_selftest(out, count);
    if (cmd == "selftest-check") return cmd_selftest_check(in, count);
    return usage();
}
