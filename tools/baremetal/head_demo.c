/* The procedural head through the C API into caller buffers (head_demo.h). */
#include "head_demo.h"

#include <string.h>

static facetex_status failed(head_demo_result* r, const char* what, facetex_status s, const char* msg) {
    size_t n = strlen(what);
    if (n > 100) n = 100;
    memcpy(r->message, what, n);
    r->message[n++] = ':';
    r->message[n++] = ' ';
    {
        size_t m = strlen(msg);
        if (m > sizeof r->message - n - 1) m = sizeof r->message - n - 1;
        memcpy(r->message + n, msg, m);
        r->message[n + m] = '\0';
    }
    return s;
}

static size_t align_up(size_t v, size_t a) { return (v + a - 1) / a * a; }

facetex_status head_demo_render(int size, uint8_t* work, size_t work_size, head_demo_result* r) {
    char msg[256];
    size_t needed = 0, off;
    facetex_status s;

    memset(r, 0, sizeof *r);
    s = facetex_procedural_head_obj(64, 32, NULL, 0, &needed, msg, sizeof msg);
    if (s != FACETEX_ERR_BUFFER_TOO_SMALL) return failed(r, "facetex_procedural_head_obj (size query)", s, msg);
    if (needed > work_size)
        return failed(r, "head_demo_render", FACETEX_ERR_BUFFER_TOO_SMALL, "work buffer too small");
    s = facetex_procedural_head_obj(64, 32, (char*)work, needed, NULL, msg, sizeof msg);
    if (s != FACETEX_OK) return failed(r, "facetex_procedural_head_obj", s, msg);
    off = align_up(needed, 16);
    if (off > work_size) return failed(r, "head_demo_render", FACETEX_ERR_BUFFER_TOO_SMALL, "work buffer too small");
    return head_demo_render_obj((const char*)work, needed, NULL, FACETEX_CULL_BACK, size, work + off,
                                work_size - off, r);
}

facetex_status head_demo_render_obj(const char* obj, size_t obj_size, const facetex_image* texture, int cull,
                                    int size, uint8_t* work, size_t work_size, head_demo_result* r) {
    char msg[256];
    size_t needed = 0, pixels, i, off_depth;
    size_t peak_before;
    facetex_mesh* mesh = NULL;
    facetex_texture* tex = NULL;
    facetex_mesh_info info;
    facetex_camera cam;
    facetex_render_state state;
    facetex_framebuffer fb;
    facetex_arena_stats st;
    facetex_status s;

    facetex_arena_get_stats(&st, 0);
    peak_before = st.peak;
    memset(r, 0, sizeof *r);
    r->obj_bytes = obj_size;
    r->arena_peak = peak_before;
    if (size < 1) return failed(r, "head_demo_render", FACETEX_ERR_INVALID_ARGUMENT, "size must be >= 1");
    pixels = (size_t)size * (size_t)size;
    off_depth = pixels * 4;
    if (off_depth + pixels * sizeof(float) > work_size)
        return failed(r, "head_demo_render", FACETEX_ERR_BUFFER_TOO_SMALL, "work buffer too small");

    s = facetex_mesh_parse_obj(obj, obj_size, "head.obj", 0u, &mesh, msg, sizeof msg);
    if (s != FACETEX_OK) return failed(r, "facetex_mesh_parse_obj", s, msg);
    s = facetex_mesh_get_info(mesh, &info, msg, sizeof msg);
    if (s != FACETEX_OK) { failed(r, "facetex_mesh_get_info", s, msg); goto done; }
    s = texture ? facetex_texture_create(texture, &tex, msg, sizeof msg)
                : facetex_texture_procedural_head(256, 1, &tex, msg, sizeof msg);
    if (s != FACETEX_OK) { failed(r, "facetex_texture", s, msg); goto done; }
    s = facetex_camera_orbit(info.bbox_min, info.bbox_max, 20.0, 10.0, 0.0, 30.0, size, size, &cam, msg, sizeof msg);
    if (s != FACETEX_OK) { failed(r, "facetex_camera_orbit", s, msg); goto done; }

    facetex_render_state_default(&state);
    state.cull = cull;
    state.clear_color[3] = 255;
    fb.width = size;
    fb.height = size;
    fb.rgba = work;
    fb.rgba_capacity = pixels * 4;
    fb.depth = (float*)(void*)(work + off_depth);
    fb.depth_capacity = pixels;
    fb.ids = NULL;
    fb.ids_capacity = 0;
    facetex_arena_get_stats(&st, 0);
    if (st.peak > r->arena_peak) r->arena_peak = st.peak;
    facetex_arena_get_stats(&st, 1);
    {
        const size_t before = st.in_use;
        s = facetex_render(mesh, tex, &cam, &state, &fb, &needed, msg, sizeof msg);
        facetex_arena_get_stats(&st, 0);
        r->render_peak = st.peak - before;
        if (st.peak > r->arena_peak) r->arena_peak = st.peak;
    }
    if (s != FACETEX_OK) { failed(r, "facetex_render", s, msg); goto done; }
    for (i = 0; i < pixels; ++i) r->covered += fb.depth[i] < 1.0f;
    s = facetex_sha256_hex(fb.rgba, fb.rgba_capacity, r->rgba_sha256, msg, sizeof msg);
    if (s != FACETEX_OK) { failed(r, "facetex_sha256_hex", s, msg); goto done; }
    s = facetex_sha256_hex(fb.depth, pixels * sizeof(float), r->depth_sha256, msg, sizeof msg);
    if (s != FACETEX_OK) { failed(r, "facetex_sha256_hex", s, msg); goto done; }
    facetex_arena_get_stats(&st, 0);
    r->arena_in_use = st.in_use;
    if (st.peak > r->arena_peak) r->arena_peak = st.peak;
done:
    facetex_texture_destroy(tex);
    facetex_mesh_destroy(mesh);
    return s;
}
