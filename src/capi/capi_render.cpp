// The C API's render (facetex.h, SPEC.md §8.4): facetex_render_state → RenderParams, the caller's framebuffer in
// and out of a Framebuffer, facetex::render in between — so the bytes are render()'s.
#include "capi_internal.hpp"

#include "facetex/raster.hpp"

#include <cmath>
#include <cstring>

using namespace facetex::capi;

namespace {

facetex::Rgba8 rgba(const uint8_t c[4]) { return facetex::Rgba8{c[0], c[1], c[2], c[3]}; }

facetex_status check_finite(const Call& call, const float* v, int n, const char* what) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT,
                             std::string(what) + "[" + std::to_string(i) + "] is not finite");
    return FACETEX_OK;
}

}  // namespace

extern "C" {

void facetex_render_state_default(facetex_render_state* state) {
    if (!state) return;
    const facetex::RenderParams d;
    std::memset(state, 0, sizeof *state);
    state->viewport[0] = d.viewport.x;
    state->viewport[1] = d.viewport.y;
    state->viewport[2] = d.viewport.width;
    state->viewport[3] = d.viewport.height;
    state->cull = static_cast<int>(d.cull);
    state->depth_func = static_cast<int>(d.depth_func);
    state->depth_write = d.depth_write ? 1 : 0;
    state->shade = static_cast<int>(d.shade);
    state->filter = static_cast<int>(d.sampler.filter);
    state->wrap = static_cast<int>(d.sampler.wrap);
    const facetex::Rgba8 fc = d.flat_color, wc = d.wire_color, cc = d.clear_color;
    const uint8_t flat[4] = {fc.r, fc.g, fc.b, fc.a}, wire[4] = {wc.r, wc.g, wc.b, wc.a}, clr[4] = {cc.r, cc.g, cc.b, cc.a};
    std::memcpy(state->flat_color, flat, 4);
    std::memcpy(state->wire_color, wire, 4);
    std::memcpy(state->clear_color, clr, 4);
    for (int k = 0; k < 3; ++k) state->light_dir[k] = d.light_dir[k];
    state->ambient = d.ambient;
    state->diffuse = d.diffuse;
    state->wireframe = d.wireframe ? 1 : 0;
    state->wire_width = d.wire_width;
    state->threads = 0;
    state->clear = 1;  // a caller's fresh buffer holds anything: clearing is the safe default here
}

facetex_status facetex_render(const facetex_mesh* mesh, const facetex_texture* texture, const facetex_camera* camera,
                              const facetex_render_state* state, const facetex_framebuffer* fb, size_t* needed,
                              char* msg, size_t msg_size) {
    return guarded("facetex_render", msg, msg_size, [&](const Call& call) {
        if (!mesh) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "mesh is NULL");
        if (!camera) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "camera is NULL");
        if (!state) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "state is NULL");
        if (!fb) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "fb is NULL");
        if (!fb->rgba) return call.fail(FACETEX_ERR_NULL_ARGUMENT, "fb->rgba is NULL");
        const int W = fb->width, H = fb->height;
        if (W < 1 || H < 1)
            return call.fail(FACETEX_ERR_INVALID_ARGUMENT, "fb size " + std::to_string(W) + "x" + std::to_string(H) +
                                                               ": width and height must be >= 1");
        if (W > facetex::raster_limits::kMaxTarget || H > facetex::raster_limits::kMaxTarget)
            return call.fail(FACETEX_ERR_LIMIT, "fb size " + std::to_string(W) + "x" + std::to_string(H) +
                                                    " is over the limit of " +
                                                    std::to_string(facetex::raster_limits::kMaxTarget) +
                                                    " pixels per side");
        const facetex_render_state& s = *state;
        if (facetex_status e = check_enum(call, s.cull, 3, "state->cull")) return e;
        if (facetex_status e = check_enum(call, s.depth_func, 3, "state->depth_func")) return e;
        if (facetex_status e = check_enum(call, s.depth_write, 2, "state->depth_write")) return e;
        if (facetex_status e = check_enum(call, s.shade, 4, "state->shade")) return e;
        if (facetex_status e = check_enum(call, s.filter, 2, "state->filter")) return e;
        if (facetex_status e = check_enum(call, s.wrap, 3, "state->wrap")) return e;
        if (facetex_status e = check_enum(call, s.wireframe, 2, "state->wireframe")) return e;
        if (facetex_status e = check_enum(call, s.clear, 2, "state->clear")) return e;
        if (facetex_status e = check_threads(call, s.threads, "state->threads")) return e;
        if (facetex_status e = check_finite(call, camera->view, 16, "camera->view")) return e;
        if (facetex_status e = check_finite(call, camera->proj, 16, "camera->proj")) return e;
        if (facetex_status e = check_finite(call, s.light_dir, 3, "state->light_dir")) return e;
        if (facetex_status e = check_finite(call, &s.ambient, 1, "state->ambient")) return e;
        if (facetex_status e = check_finite(call, &s.diffuse, 1, "state->diffuse")) return e;
        const std::size_t n = std::size_t(W) * std::size_t(H);
        if (facetex_status e = check_buffer(call, fb->rgba, fb->rgba_capacity, n * 4, needed, "fb->rgba", "bytes"))
            return e;
        if (fb->depth || fb->depth_capacity)
            if (facetex_status e = check_buffer(call, fb->depth, fb->depth_capacity, n, needed, "fb->depth", "floats"))
                return e;
        if (fb->ids || fb->ids_capacity)
            if (facetex_status e = check_buffer(call, fb->ids, fb->ids_capacity, n, needed, "fb->ids", "indices"))
                return e;

        facetex::RenderParams p;
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) {
                p.view[col][row] = camera->view[col * 4 + row];
                p.proj[col][row] = camera->proj[col * 4 + row];
            }
        p.viewport = facetex::Viewport{s.viewport[0], s.viewport[1], s.viewport[2], s.viewport[3]};
        p.cull = static_cast<facetex::Cull>(s.cull);
        p.depth_func = static_cast<facetex::DepthFunc>(s.depth_func);
        p.depth_write = s.depth_write != 0;
        p.shade = static_cast<facetex::Shade>(s.shade);
        p.texture = texture ? &texture->texture : nullptr;
        p.sampler = facetex::Sampler{static_cast<facetex::Filter>(s.filter), static_cast<facetex::Wrap>(s.wrap)};
        p.flat_color = rgba(s.flat_color);
        p.light_dir = glm::vec3(s.light_dir[0], s.light_dir[1], s.light_dir[2]);
        p.ambient = s.ambient;
        p.diffuse = s.diffuse;
        p.wireframe = s.wireframe != 0;
        p.wire_color = rgba(s.wire_color);
        p.wire_width = s.wire_width;
        p.threads = s.threads;
        p.clear = false;  // the Framebuffer below starts cleared (or holds the caller's planes)

        // Framebuffer(W, H, background) is what a C++ caller draws into: colour = background, depth 1, no ids.
        facetex::Framebuffer out(W, H, s.clear ? rgba(s.clear_color) : facetex::Rgba8{0, 0, 0, 0});
        if (!s.clear) {
            std::memcpy(out.color.data.data(), fb->rgba, n * 4);
            if (fb->depth) std::memcpy(out.depth.data(), fb->depth, n * sizeof(float));
        }
        const facetex::Status st = facetex::render(mesh->mesh, p, out);
        if (!st) return call.fail(FACETEX_ERR_INVALID_ARGUMENT, error_text(st.error()));
        std::memcpy(fb->rgba, out.color.data.data(), n * 4);
        if (fb->depth) std::memcpy(fb->depth, out.depth.data(), n * sizeof(float));
        if (fb->ids) std::memcpy(fb->ids, out.triangle_id.data(), n * sizeof(uint32_t));
        return call.ok();
    });
}

}  // extern "C"
