/* Reset, vector table, semihosting and the few system calls newlib needs, for QEMU's mps2-an500 (Cortex-M7,
 * FPv5-D16). No OS, no interrupts: the program runs from reset to a semihosting exit. */
#include "baremetal.h"

#include <errno.h>
#include <stdint.h>

extern uint32_t __bss_start__, __bss_end__, __stack_bottom__, __stack_top__, __heap_start__, __heap_end__;
extern void __libc_init_array(void);
extern int main(void);

void Reset_Handler(void);
void start_c(void);
static void fault(void);

/* The initial stack pointer and the handlers: reset, NMI, hard fault, and the configurable faults. */
__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top__, Reset_Handler, fault, fault, fault, fault, fault, 0, 0, 0, 0,
    fault, fault, 0, fault, fault};

#define STACK_PAINT 0x5AA5C33Cu

/* Enables the FPU (CPACR: CP10 and CP11 full access) before any floating-point instruction can run. */
__attribute__((naked, noreturn)) void Reset_Handler(void) {
    __asm volatile(
        "ldr r0, =0xE000ED88\n"
        "ldr r1, [r0]\n"
        "orr r1, r1, #(0xF << 20)\n"
        "str r1, [r0]\n"
        "dsb\n"
        "isb\n"
        "b start_c\n");
}

static int semihost(int op, const void* arg) {
    register int r0 __asm("r0") = op;
    register const void* r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void bm_write(const char* text) { semihost(0x04, text); /* SYS_WRITE0 */ }

void bm_write_uint(unsigned long long v) {
    char buf[24];
    int n = 23;
    buf[n] = '\0';
    do {
        buf[--n] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    bm_write(buf + n);
}

void bm_exit(int success) {
    /* SYS_EXIT with ADP_Stopped_ApplicationExit (QEMU exits 0) or ADP_Stopped_RunTimeErrorUnknown (exits 1). */
    semihost(0x18, (const void*)(uintptr_t)(success ? 0x20026u : 0x20023u));
    for (;;) {
    }
}

static void fault(void) {
    bm_write("facetex baremetal: fault exception\n");
    bm_exit(0);
}

__attribute__((noinline)) static void paint_stack(void) {
    /* From the stack's bottom up to 256 bytes below this frame. */
    uint32_t here;
    uint32_t* p = &__stack_bottom__;
    uint32_t* lim = (uint32_t*)(void*)((uintptr_t)&here - 256u);
    while (p < lim) *p++ = STACK_PAINT;
}

size_t bm_stack_size(void) { return (size_t)((uintptr_t)&__stack_top__ - (uintptr_t)&__stack_bottom__); }

size_t bm_stack_high_water(void) {
    const uint32_t* p = &__stack_bottom__;
    while (p < &__stack_top__ && *p == STACK_PAINT) ++p;
    return (size_t)((uintptr_t)&__stack_top__ - (uintptr_t)p);
}

void start_c(void) {
    uint32_t* p;
    for (p = &__bss_start__; p < &__bss_end__; ++p) *p = 0;
    paint_stack();
    __libc_init_array();
    bm_exit(main() == 0);
}

/* crti/crtn are not linked (-nostartfiles): __libc_init_array calls these. */
void _init(void) {}
void _fini(void) {}

/* newlib's heap (its printf may ask for one), counted so the program can report it: the core never calls it. */
static uintptr_t brk_now;
static size_t brk_total;
void* _sbrk(ptrdiff_t incr) {
    uintptr_t old;
    if (!brk_now) brk_now = (uintptr_t)&__heap_start__;
    if (incr < 0 || (uintptr_t)incr > (uintptr_t)&__heap_end__ - brk_now) {
        errno = ENOMEM;
        return (void*)-1;
    }
    old = brk_now;
    brk_now += (uintptr_t)incr;
    brk_total += (size_t)incr;
    return (void*)old;
}
size_t bm_sbrk_bytes(void) { return brk_total; }

void _exit(int status) { bm_exit(status == 0); }

/* crtbegin.o is not linked either: the handle __cxa_atexit records static destructors under (never run). */
void* __dso_handle = 0;
