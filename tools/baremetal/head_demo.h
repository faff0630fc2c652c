/* The procedural head rendered through the C API of the core without an OS (SPEC.md 8.8), shared by the
 * bare-metal program (tools/baremetal/main.c) and the native core checks (tests/core/core_head.c): the steps of
 * tools/example-c (the head on a 64 x 32 grid written as OBJ text and parsed back, its 256-texel texture of
 * seed 1, orbit yaw 20 pitch 10 fov 30, back faces culled, background 0,0,0,255), whose 128 x 128 render is the
 * manifest's capi/example_c_head_128 (rgba) and capi/example_c_head_128#depth.
 * C99, no heap: every buffer is the caller's. */
#ifndef FACETEX_HEAD_DEMO_H
#define FACETEX_HEAD_DEMO_H

#include <facetex/facetex.h>

#include <stddef.h>
#include <stdint.h>

typedef struct head_demo_result {
    char rgba_sha256[65];
    char depth_sha256[65];
    size_t covered;        /* pixels with depth < 1 */
    size_t obj_bytes;      /* the OBJ text */
    size_t arena_peak;     /* the arena's peak over the whole run (from facetex_arena_init's state) */
    size_t render_peak;    /* the peak during facetex_render above what was in use before it */
    size_t arena_in_use;   /* in use at the end, before the handles are destroyed */
    char message[256];     /* the failing call and its message when the result is not FACETEX_OK */
} head_demo_result;

/* Renders the head at size x size into the caller's work buffer (obj text, then RGBA8, then depth: size_t
 * alignment is kept) with the arena already initialised. Returns FACETEX_OK or the first failing call's status
 * (its name and message in result->message); work too small is FACETEX_ERR_BUFFER_TOO_SMALL. */
facetex_status head_demo_render(int size, uint8_t* work, size_t work_size, head_demo_result* result);

/* The same for any OBJ text (obj[0 .. obj_size), e.g. a file the caller read) and a texture image (NULL = the
 * procedural head's, 256 texels, seed 1), cull = facetex_cull; work holds RGBA8 then depth. */
facetex_status head_demo_render_obj(const char* obj, size_t obj_size, const facetex_image* texture, int cull,
                                    int size, uint8_t* work, size_t work_size, head_demo_result* result);

#endif
