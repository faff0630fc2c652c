/* The procedural head (or any OBJ) through the core without an OS, natively (tools/baremetal/head_demo.c;
 * SPEC.md 8.8). The program, not the core, reads files and decodes the texture (stb_image).
 *
 *   core_head [--size N] [--arena BYTES] [--obj FILE.obj [--texture IMAGE [--dump-texture RAW]]]
 *             [--expect RGBA_SHA256 DEPTH_SHA256]
 *
 * Prints the hashes, the covered pixels and the figures tools/footprint reads (the arena's peak, the stack
 * high-water mark of the thread that ran the render, on a painted stack of its own); with --expect, exits 1
 * unless both hashes are the given ones (the manifest's capi/example_c_head_128 rows at 128). With --obj the
 * mesh is drawn with no culling from the same orbit camera, with the texture when given. */
#define _POSIX_C_SOURCE 200809L
#include "head_demo.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STB_IMAGE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#endif
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#define STACK_BYTES ((size_t)8 << 20)
#define STACK_PAINT 0x5Au

typedef struct job {
    int size;
    const char* obj_path;
    const char* tex_path;
    const char* dump_path;
    uint8_t* work;
    size_t work_size;
    head_demo_result result;
    facetex_status status;
} job;

static char* read_all(const char* path, size_t* n) {
    FILE* f = fopen(path, "rb");
    char* p = NULL;
    long len;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (len = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        p = (char*)malloc((size_t)len + 1);
        if (p && fread(p, 1, (size_t)len, f) != (size_t)len) {
            free(p);
            p = NULL;
        }
        *n = (size_t)len;
    }
    fclose(f);
    return p;
}

static void* run(void* arg) {
    job* j = (job*)arg;
    if (!j->obj_path) {
        j->status = head_demo_render(j->size, j->work, j->work_size, &j->result);
        return NULL;
    }
    {
        size_t n = 0;
        char* text = read_all(j->obj_path, &n);
        facetex_image img;
        unsigned char* pixels = NULL;
        int w = 0, h = 0, c = 0;
        if (!text) {
            fprintf(stderr, "core_head: cannot read %s\n", j->obj_path);
            j->status = FACETEX_ERR_FAILED;
            return NULL;
        }
        if (j->tex_path) {
            pixels = stbi_load(j->tex_path, &w, &h, &c, 0);
            if (!pixels) {
                fprintf(stderr, "core_head: cannot decode %s\n", j->tex_path);
                j->status = FACETEX_ERR_FAILED;
                free(text);
                return NULL;
            }
            if (j->dump_path) { /* the decoded texture as raw bytes, for tools/footprint's bare-metal run */
                FILE* f = fopen(j->dump_path, "wb");
                if (!f || fwrite(pixels, 1, (size_t)w * (size_t)h * (size_t)c, f) != (size_t)w * (size_t)h * (size_t)c ||
                    fclose(f) != 0) {
                    fprintf(stderr, "core_head: cannot write %s\n", j->dump_path);
                    j->status = FACETEX_ERR_FAILED;
                    return NULL;
                }
                printf("texture %dx%dx%d written to %s\n", w, h, c, j->dump_path);
            }
            img.data = pixels;
            img.width = w;
            img.height = h;
            img.channels = c;
            img.stride = 0;
        }
        j->status = head_demo_render_obj(text, n, pixels ? &img : NULL, FACETEX_CULL_NONE, j->size, j->work,
                                         j->work_size, &j->result);
        stbi_image_free(pixels);
        free(text);
    }
    return NULL;
}

int main(int argc, char** argv) {
    int i;
    size_t arena_bytes = (size_t)64 << 20, used;
    const char* want_rgba = NULL;
    const char* want_depth = NULL;
    char msg[256];
    void* arena;
    unsigned char* stack;
    pthread_attr_t attr;
    pthread_t thread;
    job j;
    facetex_status s;

    memset(&j, 0, sizeof j);
    j.size = 128;
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--size") && i + 1 < argc) j.size = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--arena") && i + 1 < argc) arena_bytes = (size_t)strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--obj") && i + 1 < argc) j.obj_path = argv[++i];
        else if (!strcmp(argv[i], "--texture") && i + 1 < argc) j.tex_path = argv[++i];
        else if (!strcmp(argv[i], "--dump-texture") && i + 1 < argc) j.dump_path = argv[++i];
        else if (!strcmp(argv[i], "--expect") && i + 2 < argc) {
            want_rgba = argv[++i];
            want_depth = argv[++i];
        } else {
            fprintf(stderr, "usage: core_head [--size N] [--arena BYTES] [--obj FILE.obj [--texture IMAGE]] "
                            "[--expect RGBA_SHA256 DEPTH_SHA256]\n");
            return 2;
        }
    }
    if (j.size < 1 || j.size > 16384) {
        fprintf(stderr, "core_head: --size must be 1..16384\n");
        return 2;
    }
    /* The caller's memory: the arena, the work buffer (OBJ text, RGBA, depth) and the render thread's stack. */
    arena = malloc(arena_bytes);
    j.work_size = ((size_t)1 << 20) + (size_t)j.size * (size_t)j.size * 8;
    j.work = (uint8_t*)malloc(j.work_size);
    stack = (unsigned char*)malloc(STACK_BYTES);
    if (!arena || !j.work || !stack) {
        fprintf(stderr, "core_head: out of memory\n");
        return 1;
    }
    memset(stack, STACK_PAINT, STACK_BYTES);
    s = facetex_arena_init(arena, arena_bytes, msg, sizeof msg);
    if (s != FACETEX_OK) {
        fprintf(stderr, "core_head: facetex_arena_init: %s\n", msg);
        return 1;
    }
    if (pthread_attr_init(&attr) != 0 || pthread_attr_setstack(&attr, stack, STACK_BYTES) != 0 ||
        pthread_create(&thread, &attr, run, &j) != 0 || pthread_join(thread, NULL) != 0) {
        fprintf(stderr, "core_head: cannot run the render thread\n");
        return 1;
    }
    /* The stack grows down: the lowest byte no longer painted marks the high-water. */
    for (used = 0; used < STACK_BYTES && stack[used] == STACK_PAINT; ++used) {
    }
    used = STACK_BYTES - used;
    if (j.status != FACETEX_OK) {
        fprintf(stderr, "core_head: %s: %s\n", facetex_status_name((int)j.status), j.result.message);
        return 1;
    }
    printf("facetex %s core, render %dx%d: %lu covered pixels\n", facetex_version(), j.size, j.size,
           (unsigned long)j.result.covered);
    printf("rgba sha256 %s\ndepth sha256 %s\n", j.result.rgba_sha256, j.result.depth_sha256);
    printf("arena peak %lu bytes (render call %lu), in use at the end %lu, OBJ %lu bytes\n",
           (unsigned long)j.result.arena_peak, (unsigned long)j.result.render_peak,
           (unsigned long)j.result.arena_in_use, (unsigned long)j.result.obj_bytes);
    printf("stack high-water %lu bytes\n", (unsigned long)used);
    if (want_rgba && (strcmp(want_rgba, j.result.rgba_sha256) != 0 || strcmp(want_depth, j.result.depth_sha256) != 0)) {
        fprintf(stderr, "core_head: the hashes differ from the expected\n  rgba  %s\n  depth %s\n", want_rgba,
                want_depth);
        return 1;
    }
    free(j.work);
    free(arena);
    free(stack);
    return 0;
}
