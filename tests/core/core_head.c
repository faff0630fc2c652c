/* The procedural head through the core without an OS, natively (tools/baremetal/head_demo.c; SPEC.md 8.8).
 *
 *   core_head [--size N] [--arena BYTES] [--expect RGBA_SHA256 DEPTH_SHA256]
 *
 * Prints the hashes, the covered pixels and the arena's figures; with --expect, exits 1 unless both hashes
 * are the given ones (the manifest's capi/example_c_head_128 rows at 128). */
#include "head_demo.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char** argv) {
    int size = 128, i;
    size_t arena_bytes = (size_t)64 << 20;
    const char* want_rgba = NULL;
    const char* want_depth = NULL;
    char msg[256];
    head_demo_result r;
    void* arena;
    uint8_t* work;
    size_t work_size;
    facetex_status s;

    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc) size = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--arena") && i + 1 < argc) arena_bytes = (size_t)strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--expect") && i + 2 < argc) {
            want_rgba = argv[++i];
            want_depth = argv[++i];
        } else {
            fprintf(stderr, "usage: core_head [--size N] [--arena BYTES] [--expect RGBA_SHA256 DEPTH_SHA256]\n");
            return 2;
        }
    }
    if (size < 1 || size > 16384) {
        fprintf(stderr, "core_head: --size must be 1..16384\n");
        return 2;
    }
    /* The caller's memory: the arena and the work buffer (OBJ text, RGBA, depth). */
    arena = malloc(arena_bytes);
    work_size = (size_t)1 << 20;
    work_size += (size_t)size * (size_t)size * 8;
    work = (uint8_t*)malloc(work_size);
    if (!arena || !work) {
        fprintf(stderr, "core_head: out of memory\n");
        return 1;
    }
    s = facetex_arena_init(arena, arena_bytes, msg, sizeof msg);
    if (s != FACETEX_OK) {
        fprintf(stderr, "core_head: facetex_arena_init: %s\n", msg);
        return 1;
    }
    s = head_demo_render(size, work, work_size, &r);
    if (s != FACETEX_OK) {
        fprintf(stderr, "core_head: %s: %s\n", facetex_status_name((int)s), r.message);
        return 1;
    }
    printf("facetex %s core, render %dx%d: %lu covered pixels\n", facetex_version(), size, size,
           (unsigned long)r.covered);
    printf("rgba sha256 %s\ndepth sha256 %s\n", r.rgba_sha256, r.depth_sha256);
    printf("arena peak %lu bytes (render call %lu), in use at the end %lu, OBJ %lu bytes\n",
           (unsigned long)r.arena_peak, (unsigned long)r.render_peak, (unsigned long)r.arena_in_use,
           (unsigned long)r.obj_bytes);
    if (want_rgba && (strcmp(want_rgba, r.rgba_sha256) != 0 || strcmp(want_depth, r.depth_sha256) != 0)) {
        fprintf(stderr, "core_head: the hashes differ from the expected\n  rgba  %s\n  depth %s\n", want_rgba,
                want_depth);
        return 1;
    }
    free(work);
    free(arena);
    return 0;
}
