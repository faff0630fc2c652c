/* The bare-metal program (tools/baremetal, SPEC.md 8.8): the procedural head rendered through the C API of the
 * core without an OS into static buffers, its SHA-256 printed over semihosting, for each size of HEAD_SIZES
 * (a compile-time list; the first, 128, is the manifest's capi/example_c_head_128). Also prints the footprint
 * figures tools/footprint reads: the arena's peak, the stack high-water mark, newlib's heap. Exit status 0 when
 * every render succeeded. */
#include "baremetal.h"
#include "head_demo.h"

#include <stdint.h>

#ifndef HEAD_SIZES
#define HEAD_SIZES 128
#endif

#define ARENA_BYTES ((size_t)25 << 19) /* 12.5 MiB */
#define WORK_BYTES ((size_t)5 << 19)   /* 2.5 MiB: a 512 x 512 render and the head's OBJ text */

/* The caller's memory: the arena in the board's 16 MiB RAM, the work buffer (OBJ text, RGBA8, depth) in SSRAM2/3
 * (section .ramwork: not zeroed, and apart from the program's static data). */
static uint8_t arena[ARENA_BYTES] __attribute__((section(".bigram"), aligned(16)));
static uint8_t work[WORK_BYTES] __attribute__((section(".ramwork"), aligned(16)));

#if defined(HAVE_LPS)
/* tools/footprint: the Lee Perry-Smith head embedded by lps_blob.S. */
extern const char lps_obj[], lps_obj_end[];
extern const uint8_t lps_texture[];
static const int lps_texture_size[3] = {LPS_TEXTURE_SIZE};
#endif

static void line(const char* a, unsigned long long v, const char* b) {
    bm_write(a);
    bm_write_uint(v);
    bm_write(b);
}

int main(void) {
    static const int sizes[] = {HEAD_SIZES};
    char msg[160];
    head_demo_result r;
    unsigned i;
    int ok = 1;

    bm_write("facetex ");
    bm_write(facetex_version());
    bm_write(" core on bare metal (mps2-an500, Cortex-M7)\n");
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        facetex_status s = facetex_arena_init(arena, sizeof arena, msg, sizeof msg);
        if (s != FACETEX_OK) {
            bm_write(msg);
            bm_write("\n");
            return 1;
        }
        s = head_demo_render(sizes[i], work, sizeof work, &r);
        if (s != FACETEX_OK) {
            bm_write(facetex_status_name((int)s));
            bm_write(": ");
            bm_write(r.message);
            bm_write("\n");
            ok = 0;
            continue;
        }
        line("render ", (unsigned long long)sizes[i], "x");
        line("", (unsigned long long)sizes[i], ": ");
        line("", r.covered, " covered pixels\n");
        bm_write("rgba sha256 ");
        bm_write(r.rgba_sha256);
        bm_write("\ndepth sha256 ");
        bm_write(r.depth_sha256);
        line("\narena peak ", r.arena_peak, " bytes");
        line(" (render call ", r.render_peak, ")\n");
    }
#if defined(HAVE_LPS)
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; ++i) {
        facetex_image tex;
        facetex_status s = facetex_arena_init(arena, sizeof arena, msg, sizeof msg);
        if (s != FACETEX_OK) return 1;
        tex.data = lps_texture;
        tex.width = lps_texture_size[0];
        tex.height = lps_texture_size[1];
        tex.channels = lps_texture_size[2];
        tex.stride = 0;
        s = head_demo_render_obj(lps_obj, (size_t)(lps_obj_end - lps_obj), &tex, FACETEX_CULL_NONE, sizes[i], work,
                                 sizeof work, &r);
        if (s != FACETEX_OK) {
            bm_write("lps: ");
            bm_write(facetex_status_name((int)s));
            bm_write(": ");
            bm_write(r.message);
            bm_write("\n");
            ok = 0;
            continue;
        }
        line("lps render ", (unsigned long long)sizes[i], "x");
        line("", (unsigned long long)sizes[i], ": ");
        line("", r.covered, " covered pixels\n");
        bm_write("lps rgba sha256 ");
        bm_write(r.rgba_sha256);
        bm_write("\nlps depth sha256 ");
        bm_write(r.depth_sha256);
        line("\nlps arena peak ", r.arena_peak, " bytes");
        line(" (render call ", r.render_peak, ")\n");
    }
#endif
    line("stack high-water ", bm_stack_high_water(), " bytes of ");
    line("", bm_stack_size(), "\n");
    line("newlib heap (sbrk) ", bm_sbrk_bytes(), " bytes\n");
    return ok ? 0 : 1;
}
