/* The caller's arena of the core without an OS (SPEC.md 8.8): calls before facetex_arena_init, bad arguments,
 * exhaustion in every call of the head render (each must be FACETEX_ERR_NO_MEMORY with the arena left as
 * before the call, never a crash), and the C API's error paths inside an arena. Exits 1 on the first failure. */
#include "head_demo.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                            \
    do {                                                                       \
        if (!(cond)) {                                                         \
            fprintf(stderr, "core_arena.c:%d: CHECK(%s) failed\n", __LINE__, #cond); \
            ++failures;                                                        \
        }                                                                      \
    } while (0)

static size_t in_use(void) {
    facetex_arena_stats st;
    facetex_arena_get_stats(&st, 0);
    return st.in_use;
}

static int starts_with(const char* s, const char* prefix) { return strncmp(s, prefix, strlen(prefix)) == 0; }

static const char kForward[] = "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
static const char kTriangle[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

int main(void) {
    static unsigned char arena[1 << 22];
    static unsigned char work[1 << 20];
    char msg[256];
    facetex_mesh* mesh = NULL;
    facetex_texture* tex = NULL;
    facetex_mesh_info info;
    facetex_arena_stats st;
    head_demo_result full, r;
    size_t size, before;
    int ok_runs = 0, oom_runs = 0;

    /* Before any arena: every allocating call says so. */
    CHECK(facetex_mesh_parse_obj(kTriangle, sizeof kTriangle - 1, NULL, 0u, &mesh, msg, sizeof msg) ==
          FACETEX_ERR_NO_MEMORY);
    CHECK(mesh == NULL);
    CHECK(strcmp(msg, "facetex_mesh_parse_obj: no arena: call facetex_arena_init first") == 0);

    /* Bad arguments. */
    CHECK(facetex_arena_init(NULL, 4096, msg, sizeof msg) == FACETEX_ERR_NULL_ARGUMENT);
    CHECK(strcmp(msg, "facetex_arena_init: buffer is NULL") == 0);
    CHECK(facetex_arena_init(arena, 31, msg, sizeof msg) == FACETEX_ERR_INVALID_ARGUMENT);
    CHECK(facetex_arena_get_stats(NULL, 0) == FACETEX_ERR_NULL_ARGUMENT);

    /* The whole render in a large arena: the reference figures. */
    CHECK(facetex_arena_init(arena, sizeof arena, msg, sizeof msg) == FACETEX_OK);
    CHECK(head_demo_render(32, work, sizeof work, &full) == FACETEX_OK);
    CHECK(in_use() == 0);
    facetex_arena_get_stats(&st, 0);
    CHECK(st.blocks == 1); /* everything freed and merged back into one block */

    /* Exhaustion everywhere: arenas from 4 KiB up to past the peak, in steps that land in every call (OBJ
     * text, parse, texture, render), then on until one fits (fragmentation: first fit needs more than the
     * peak in use). Each run either succeeds with the same bytes or fails with FACETEX_ERR_NO_MEMORY and an
     * arena with nothing left in use (the failed call freed its blocks). */
    for (size = 4096; size <= 4 * full.arena_peak && (ok_runs == 0 || size <= full.arena_peak); size += 7919) {
        facetex_status s;
        CHECK(facetex_arena_init(arena, size, msg, sizeof msg) == FACETEX_OK);
        s = head_demo_render(32, work, sizeof work, &r);
        if (s == FACETEX_OK) {
            ++ok_runs;
            CHECK(strcmp(r.rgba_sha256, full.rgba_sha256) == 0);
            CHECK(strcmp(r.depth_sha256, full.depth_sha256) == 0);
        } else {
            if (s != FACETEX_ERR_NO_MEMORY) fprintf(stderr, "arena %lu: %s\n", (unsigned long)size, r.message);
            ++oom_runs;
            CHECK(s == FACETEX_ERR_NO_MEMORY);
            CHECK(strstr(r.message, ": out of memory: the arena of ") != NULL);
        }
        CHECK(in_use() == 0);
        facetex_arena_get_stats(&st, 0);
        CHECK(st.blocks == 1);
    }
    if (ok_runs == 0) fprintf(stderr, "last failure (arena %lu, peak %lu): %s\n", (unsigned long)size,
                              (unsigned long)full.arena_peak, r.message);
    CHECK(ok_runs > 0);
    CHECK(oom_runs > 10);

    /* A failed call leaves earlier handles intact and usable. */
    CHECK(facetex_arena_init(arena, 65536, msg, sizeof msg) == FACETEX_OK);
    CHECK(facetex_mesh_parse_obj(kTriangle, sizeof kTriangle - 1, "t.obj", 0u, &mesh, msg, sizeof msg) == FACETEX_OK);
    before = in_use();
    CHECK(before > 0);
    CHECK(facetex_texture_procedural_head(1024, 1, &tex, msg, sizeof msg) == FACETEX_ERR_NO_MEMORY);
    CHECK(tex == NULL);
    CHECK(starts_with(msg, "facetex_texture_procedural_head: out of memory: the arena of 65536 bytes has no free block for "));
    CHECK(in_use() == before);
    CHECK(facetex_mesh_get_info(mesh, &info, msg, sizeof msg) == FACETEX_OK);
    CHECK(info.positions == 3 && info.texcoords == 3 && info.triangles == 1);
    facetex_mesh_destroy(mesh);
    mesh = NULL;
    CHECK(in_use() == 0);

    /* Bad input inside an arena: the C API's own errors, nothing left allocated. */
    /* A truncated buffer: the face refers to a vertex that was cut off. */
    CHECK(facetex_mesh_parse_obj(kForward, sizeof kForward - 9, "cut.obj", 0u, &mesh, msg, sizeof msg) ==
          FACETEX_ERR_PARSE);
    CHECK(mesh == NULL);
    CHECK(starts_with(msg, "facetex_mesh_parse_obj: cut.obj:1:"));
    CHECK(facetex_mesh_parse_obj(NULL, 0, NULL, 0u, &mesh, msg, sizeof msg) == FACETEX_ERR_NULL_ARGUMENT);
    CHECK(facetex_texture_procedural_head(8, 1, &tex, msg, sizeof msg) == FACETEX_ERR_INVALID_ARGUMENT);
    CHECK(in_use() == 0);

    if (failures) {
        fprintf(stderr, "core_arena: %d checks failed\n", failures);
        return 1;
    }
    printf("core_arena: all checks passed (%d runs exhausted the arena, %d fitted; peak %lu bytes at 32x32)\n",
           oom_runs, ok_runs, (unsigned long)full.arena_peak);
    return 0;
}
