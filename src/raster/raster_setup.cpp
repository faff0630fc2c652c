// The fast path's per-draw constants (SPEC.md §5.1–5.7, raster_setup.hpp; the per-triangle set-up is inline
// there): shared by the tiled fast path and the GL variant's exact mode (tools/gl), never by the reference path
// (raster_ref.cpp writes the same paragraphs a second time, SPEC.md §5.5 "Implementation paths").
#include "raster_setup.hpp"

#include "raster_validate.hpp"

#include <algorithm>

namespace facetex::raster_detail {

Status prepare_draw(const Mesh& mesh, const RenderParams& p, const Framebuffer& fb, DrawState& ds) {
    Status st = validate_draw(mesh, p, fb);
    if (!st) return st;
    const int W = fb.width(), H = fb.height();
    Viewport vp = p.viewport;
    if (vp.width == 0 && vp.height == 0) vp = Viewport{0, 0, W, H};
    ds.mvp = mat_mul(p.proj, p.view);
    ds.vp_half_w = static_cast<float>(vp.width) * 0.5f;
    ds.vp_half_h = static_cast<float>(vp.height) * 0.5f;
    ds.vp_ox = static_cast<float>(vp.x) + ds.vp_half_w;
    ds.vp_oy = static_cast<float>(vp.y) + ds.vp_half_h;
    ds.scissor = Rect{vp.x, vp.y, std::min(vp.x + vp.width, W), std::min(vp.y + vp.height, H)};
    ds.cull = p.cull;
    ds.depth_func = p.depth_func;
    ds.depth_write = p.depth_write;
    ds.shade = p.shade;
    ds.prim_attrs = (p.shade == Shade::color || p.shade == Shade::lambert) ? kAttrs : 2;
    ds.texture = (p.texture && !mesh.texcoords.empty() && (p.shade == Shade::unlit || p.shade == Shade::lambert))
                     ? p.texture
                     : nullptr;
    ds.sampler = p.sampler;
    ds.flat = pack(p.flat_color) | 0xff000000u;
    const float len = std::sqrt(((p.light_dir.x * p.light_dir.x) + (p.light_dir.y * p.light_dir.y)) +
                                (p.light_dir.z * p.light_dir.z));
    if (len > 0.0f && std::isfinite(len)) {
        ds.lx = p.light_dir.x / len;
        ds.ly = p.light_dir.y / len;
        ds.lz = p.light_dir.z / len;
    } else {
        ds.lx = ds.ly = ds.lz = 0.0f;
    }
    ds.ambient = p.ambient;
    ds.diffuse = p.diffuse;
    ds.wireframe = p.wireframe;
    ds.wire = pack(p.wire_color) | 0xff000000u;
    ds.wire_half = static_cast<double>(p.wire_width) * 0.5;
    ds.fb_w = W;
    ds.fb_h = H;
    // SPEC.md §5.11–5.13.
    ds.flat_alpha = p.flat_color.a;
    ds.wire_alpha = p.wire_color.a;
    ds.srgb_texture = p.srgb_texture && ds.texture;
    ds.srgb_target = p.srgb_target;
    ds.blend = p.blend;
    ds.mip = ds.texture ? p.sampler.mip : MipFilter::none;
    ds.lod_bias_f = static_cast<std::int32_t>(std::nearbyint(p.sampler.lod_bias * 256.0f));
    ds.min_lod_f = static_cast<std::int32_t>(std::nearbyint(p.sampler.min_lod * 256.0f));
    ds.max_lod_f = static_cast<std::int32_t>(std::nearbyint(p.sampler.max_lod * 256.0f));
    ds.levels.clear();
    ds.own_levels.clear();
    if (ds.mip != MipFilter::none) {
        if (!p.mip_levels) ds.own_levels = make_mip_chain(*ds.texture);
        const std::vector<Texture>& lv = p.mip_levels ? *p.mip_levels : ds.own_levels;
        ds.levels.push_back(ds.texture);
        for (const Texture& t : lv) ds.levels.push_back(&t);
    }
    ds.extended = ds.mip != MipFilter::none || ds.srgb_texture || ds.srgb_target || ds.blend != Blend::none;
    return Status::success();
}

}  // namespace facetex::raster_detail
