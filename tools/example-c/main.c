/* The C API example (include/facetex/facetex.h): the library writes its procedural head as OBJ text into a
 * buffer, the C API parses that buffer back into a mesh, renders it into caller-owned RGBA8 and depth buffers and
 * prints their SHA-256. Built against the INSTALLED package by .ci/run (CMake and pkg-config), C99, warning-free.
 *
 *   example-c [SIZE]     (SIZE: the square render's side, 1..16384, default 128)
 */
#include <facetex/facetex.h>

#include <stdio.h>
#include <stdlib.h>

static int fail(const char* what, facetex_status s, const char* msg) {
    fprintf(stderr, "example-c: %s: %s: %s\n", what, facetex_status_name((int)s), msg);
    return 1;
}

int main(int argc, char** argv) {
    char msg[256];
    size_t needed = 0;
    char* obj = NULL;
    facetex_mesh* mesh = NULL;
    facetex_texture* tex = NULL;
    facetex_mesh_info info;
    facetex_camera cam;
    facetex_render_state state;
    facetex_framebuffer fb;
    char hex[65];
    size_t i, covered = 0;
    int rc = 1, size = 128;
    facetex_status s;

    if (argc > 2 || (argc == 2 && (size = atoi(argv[1])) < 1)) {
        fprintf(stderr, "usage: example-c [SIZE]\n");
        return 2;
    }
    printf("facetex %s, C API %d\n", facetex_version(), FACETEX_C_API_VERSION);

    /* A size query (NULL buffer, capacity 0), then the text itself: a 64 x 32 grid head. */
    s = facetex_procedural_head_obj(64, 32, NULL, 0, &needed, msg, sizeof msg);
    if (s != FACETEX_ERR_BUFFER_TOO_SMALL) return fail("procedural_head_obj (size query)", s, msg);
    obj = (char*)malloc(needed);
    if (!obj) return fail("malloc", FACETEX_ERR_NO_MEMORY, "out of memory");
    s = facetex_procedural_head_obj(64, 32, obj, needed, NULL, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("procedural_head_obj", s, msg); goto done; }

    s = facetex_mesh_parse_obj(obj, needed, "head.obj", 0u, &mesh, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("mesh_parse_obj", s, msg); goto done; }
    s = facetex_mesh_get_info(mesh, &info, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("mesh_get_info", s, msg); goto done; }
    printf("OBJ %lu bytes: %lu positions, %lu texcoords, %lu triangles\n", (unsigned long)needed,
           (unsigned long)info.positions, (unsigned long)info.texcoords, (unsigned long)info.triangles);

    s = facetex_texture_procedural_head(256, 1, &tex, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("texture_procedural_head", s, msg); goto done; }
    s = facetex_camera_orbit(info.bbox_min, info.bbox_max, 20.0, 10.0, 0.0, 30.0, size, size, &cam, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("camera_orbit", s, msg); goto done; }

    facetex_render_state_default(&state);
    state.cull = FACETEX_CULL_BACK;
    state.clear_color[3] = 255;
    fb.width = size;
    fb.height = size;
    fb.rgba_capacity = (size_t)size * (size_t)size * 4;
    fb.depth_capacity = (size_t)size * (size_t)size;
    fb.ids = NULL;
    fb.ids_capacity = 0;
    fb.rgba = (uint8_t*)malloc(fb.rgba_capacity);
    fb.depth = (float*)malloc(fb.depth_capacity * sizeof(float));
    if (!fb.rgba || !fb.depth) { rc = fail("malloc", FACETEX_ERR_NO_MEMORY, "out of memory"); goto free_fb; }
    s = facetex_render(mesh, tex, &cam, &state, &fb, &needed, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("render", s, msg); goto free_fb; }

    for (i = 0; i < fb.depth_capacity; ++i) covered += fb.depth[i] < 1.0f;
    s = facetex_sha256_hex(fb.rgba, fb.rgba_capacity, hex, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("sha256_hex", s, msg); goto free_fb; }
    printf("render %dx%d: %lu covered pixels\nrgba sha256 %s\n", size, size, (unsigned long)covered, hex);
    s = facetex_sha256_hex(fb.depth, fb.depth_capacity * sizeof(float), hex, msg, sizeof msg);
    if (s != FACETEX_OK) { rc = fail("sha256_hex", s, msg); goto free_fb; }
    printf("depth sha256 %s\n", hex);
    rc = 0;
free_fb:
    free(fb.rgba);
    free(fb.depth);
done:
    facetex_texture_destroy(tex);
    facetex_mesh_destroy(mesh);
    free(obj);
    return rc;
}
