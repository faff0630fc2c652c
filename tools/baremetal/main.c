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

#define ARENA_BYTES ((size_t)10 << 20)
#define WORK_BYTES ((size_t)5 << 20)

/* The caller's memory: the arena and the work buffer (OBJ text, RGBA8, depth) in the board's 16 MiB RAM. */
static uint8_t arena[ARENA_BYTES] __attribute__((section(".bigram"), aligned(16)));
static uint8_t work[WORK_BYTES] __attribute__((section(".bigram"), aligned(16)));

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
    line("stack high-water ", bm_stack_high_water(), " bytes of ");
    line("", bm_stack_size(), "\n");
    line("newlib heap (sbrk) ", bm_sbrk_bytes(), " bytes\n");
    return ok ? 0 : 1;
}
