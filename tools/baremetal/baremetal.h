/* The bare-metal program's platform (startup.c): semihosting output and exit, the stack high-water mark and the
 * bytes newlib took through _sbrk (the C library's own heap; the core itself allocates only from its arena). */
#ifndef FACETEX_BAREMETAL_H
#define FACETEX_BAREMETAL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

void bm_write(const char* text);                 /* semihosting SYS_WRITE0 */
void bm_write_uint(unsigned long long v);        /* decimal */
void bm_exit(int success) __attribute__((noreturn)); /* semihosting SYS_EXIT: QEMU exits 0 or 1 */
size_t bm_stack_high_water(void);                /* bytes of the stack ever used (painted at reset) */
size_t bm_stack_size(void);
size_t bm_sbrk_bytes(void);                      /* bytes handed out by _sbrk */

#ifdef __cplusplus
}
#endif

#endif
