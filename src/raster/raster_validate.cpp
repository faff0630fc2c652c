// The input checks of a draw, shared by both rasterizer paths (raster_validate.hpp says why).
#include "raster_validate.hpp"

#include <algorithm>
#include <string>

namespace facetex::raster_detail {

using namespace raster_limits;

Status validate_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb) {
    const int W = fb.width(), H = fb.height();
    if (W < 1 || H < 1 || W > kMaxTarget || H > kMaxTarget || fb.color.channels != 4 ||
        fb.depth.size() != std::size_t(W) * std::size_t(H) || fb.triangle_id.size() != fb.depth.size())
        return Error("framebuffer", "must be allocated RGBA8 + depth + ids, 1.." + std::to_string(kMaxTarget) +
                                        " pixels per side (got " + std::to_string(W) + "x" + std::to_string(H) + ")");
    Viewport vp = p.viewport;
    if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
    if (vp.width < 1 || vp.height < 1 || vp.x < 0 || vp.y < 0 || vp.x + vp.width > kMaxTarget ||
        vp.y + vp.height > kMaxTarget)
        return Error("viewport", "must satisfy 0 <= x, 0 <= y, 1 <= width, 1 <= height, x + width <= " +
                                     std::to_string(kMaxTarget) + ", y + height <= " + std::to_string(kMaxTarget));
    if (!(p.wire_width > 0.0f && p.wire_width <= 1024.0f))
        return Error("wire_width", "must be in (0, 1024] pixels");
    const std::size_t np = mesh.positions.size(), nt = mesh.texcoords.size(), nn = mesh.normals.size();
    if (!mesh.colors.empty() && mesh.colors.size() != np)
        return Error("mesh", "has " + std::to_string(mesh.colors.size()) + " colours for " + std::to_string(np) +
                                 " positions (expected none or one per position)");
    // Fast check first (every draw pays it, on one thread): one pass of maxima, where an absent texcoord or
    // normal (kNoIndex) wraps to 0 after + 1. Only a failing mesh takes the loop below for its message.
    std::uint32_t max_p = 0, max_t1 = 0, max_n1 = 0;
    for (const Triangle& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            max_p = std::max(max_p, std::uint32_t(t.p[k]));
            max_t1 = std::max(max_t1, std::uint32_t(t.t[k] + 1u));
            max_n1 = std::max(max_n1, std::uint32_t(t.n[k] + 1u));
        }
    const bool indices_ok = mesh.triangles.empty() || (max_p < np && max_t1 <= nt && max_n1 <= nn);
    for (std::size_t i = 0; !indices_ok && i < mesh.triangles.size(); ++i) {
        const Triangle& t = mesh.triangles[i];
        for (int k = 0; k < 3; ++k) {
            const char* what = nullptr;
            std::size_t idx = 0, lim = 0;
            if (t.p[k] >= np) what = "position", idx = t.p[k], lim = np;
            else if (t.t[k] != kNoIndex && t.t[k] >= nt) what = "texcoord", idx = t.t[k], lim = nt;
            else if (t.n[k] != kNoIndex && t.n[k] >= nn) what = "normal", idx = t.n[k], lim = nn;
            if (what)
                return Error("mesh", "triangle " + std::to_string(i) + " corner " + std::to_string(k) + ": " + what +
                                         " index " + std::to_string(idx) + " out of range (" + std::to_string(lim) +
                                         " " + what + "s)");
        }
    }
    if (p.texture && (p.texture->width < 1 || p.texture->height < 1 || p.texture->width > 65536 ||
                      p.texture->height > 65536 ||
                      p.texture->texels.size() != std::size_t(p.texture->width) * std::size_t(p.texture->height)))
        return Error("texture", "must be 1..65536 texels per side with width*height texels");
    const Sampler& s = p.sampler;
    if (!(s.lod_bias >= -16.0f && s.lod_bias <= 16.0f))
        return Error("sampler", "lod_bias must be in [-16, 16] levels");
    if (!(s.min_lod >= -1000.0f && s.min_lod <= 1000.0f && s.max_lod >= -1000.0f && s.max_lod <= 1000.0f &&
          s.min_lod <= s.max_lod))
        return Error("sampler", "min_lod and max_lod must be in [-1000, 1000] with min_lod <= max_lod");
    if (p.texture && p.mip_levels && s.mip != MipFilter::none) {
        // The levels must have make_mip_chain's sizes (their texels are the caller's: ports may upload them).
        int w = p.texture->width, h = p.texture->height;
        std::size_t d = 0;
        for (; w > 1 || h > 1; ++d) {
            w = w > 1 ? w >> 1 : 1;
            h = h > 1 ? h >> 1 : 1;
            if (d >= p.mip_levels->size() || (*p.mip_levels)[d].width != w || (*p.mip_levels)[d].height != h ||
                (*p.mip_levels)[d].texels.size() != std::size_t(w) * std::size_t(h))
                return Error("mip_levels", "level " + std::to_string(d + 1) + " must be " + std::to_string(w) + "x" +
                                               std::to_string(h) + " texels (make_mip_chain's sizes)");
        }
        if (p.mip_levels->size() != d)
            return Error("mip_levels", "must hold " + std::to_string(d) + " levels (1.." + std::to_string(d) + "), got " +
                                           std::to_string(p.mip_levels->size()));
    }
    return Status::success();
}

}  // namespace facetex::raster_detail
