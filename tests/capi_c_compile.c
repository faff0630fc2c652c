/* The C API header compiled as C99 (-std=c99 -Wall -Wextra -Werror -pedantic, tests/CMakeLists.txt): with the
 * test's C compiler into test_capi, and by gcc and clang on their own (CTest tests capi_header_c99_gcc/_clang).
 * facetex_capi_c_smoke() is called by tests/test_capi.cpp, so the calling side of the API is C code too. */
#include "facetex/facetex.h"

#include <string.h>

/* The fixed values of the enumerations (SPEC.md 8.3), checked at compile time. */
#define FACETEX_C_CHECK(name, cond) typedef char facetex_c_check_##name[(cond) ? 1 : -1]
FACETEX_C_CHECK(ok, FACETEX_OK == 0);
FACETEX_C_CHECK(internal, FACETEX_ERR_INTERNAL == 8);
FACETEX_C_CHECK(cull, FACETEX_CULL_NONE == 0 && FACETEX_CULL_BACK == 1 && FACETEX_CULL_FRONT == 2);
FACETEX_C_CHECK(depth, FACETEX_DEPTH_LESS == 0 && FACETEX_DEPTH_LEQUAL == 1 && FACETEX_DEPTH_ALWAYS == 2);
FACETEX_C_CHECK(shade, FACETEX_SHADE_UNLIT == 0 && FACETEX_SHADE_COLOR == 1 && FACETEX_SHADE_FLAT == 2 &&
                           FACETEX_SHADE_LAMBERT == 3);
FACETEX_C_CHECK(filter, FACETEX_FILTER_NEAREST == 0 && FACETEX_FILTER_BILINEAR == 1);
FACETEX_C_CHECK(wrap, FACETEX_WRAP_REPEAT == 0 && FACETEX_WRAP_CLAMP == 1 && FACETEX_WRAP_MIRROR == 2);
FACETEX_C_CHECK(hue, FACETEX_HUE_180 == 0 && FACETEX_HUE_256 == 1);
FACETEX_C_CHECK(index, FACETEX_INDEX_POSITION == 0 && FACETEX_INDEX_TEXCOORD == 1 && FACETEX_INDEX_NORMAL == 2);

int facetex_capi_c_smoke(char* hex_out, size_t hex_size);

/* A triangle parsed from a literal, drawn flat at 7x5 into a C array; the RGBA bytes' SHA-256 into hex_out
 * (65 bytes). Returns the first failing status, or FACETEX_OK. */
int facetex_capi_c_smoke(char* hex_out, size_t hex_size) {
    static const char obj[] = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";
    static const double eye[3] = {0.0, 0.0, 3.0}, target[3] = {0.0, 0.0, 0.0}, up[3] = {0.0, 1.0, 0.0};
    uint8_t rgba[7 * 5 * 4];
    char msg[128];
    facetex_mesh* mesh = NULL;
    facetex_camera cam;
    facetex_render_state st;
    facetex_framebuffer fb;
    facetex_status s;
    if (hex_size < 65) return FACETEX_ERR_BUFFER_TOO_SMALL;
    s = facetex_mesh_parse_obj(obj, sizeof obj - 1, "triangle.obj", 0u, &mesh, msg, sizeof msg);
    if (s != FACETEX_OK) return (int)s;
    s = facetex_camera_look_at(eye, target, up, 60.0, 0.5, 10.0, 7, 5, &cam, msg, sizeof msg);
    if (s == FACETEX_OK) {
        facetex_render_state_default(&st);
        st.shade = FACETEX_SHADE_FLAT;
        memset(&fb, 0, sizeof fb);
        fb.width = 7;
        fb.height = 5;
        fb.rgba = rgba;
        fb.rgba_capacity = sizeof rgba;
        s = facetex_render(mesh, NULL, &cam, &st, &fb, NULL, msg, sizeof msg);
    }
    if (s == FACETEX_OK) s = facetex_sha256_hex(rgba, sizeof rgba, hex_out, msg, sizeof msg);
    facetex_mesh_destroy(mesh);
    return (int)s;
}
