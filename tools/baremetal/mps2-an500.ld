/* Memory of QEMU's mps2-an500 (Cortex-M7): code and constants in ZBT SSRAM1 (4 MiB at 0, where the vector
 * table is read at reset), data, bss, the work buffer (.ramwork: OBJ text and framebuffers) and the stack in ZBT SSRAM2/3
 * (4 MiB at 0x20000000), the caller's arena in the 16 MiB RAM at 0x60000000 (section .bigram, not loaded, not
 * zeroed; tools/footprint's embedded texture, .bigdata, before it). QEMU loads the
 * ELF's segments where they belong, so .data needs no copy at startup. */
MEMORY {
    CODE (rx)   : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
    BIG  (rw)   : ORIGIN = 0x60000000, LENGTH = 16M
}
ENTRY(Reset_Handler)
STACK_SIZE = 256K;
SECTIONS {
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        KEEP(*(.init)) KEEP(*(.fini))
        *(.rodata .rodata.*)
        . = ALIGN(4);
        __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
        __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
        __fini_array_start = .; KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) __fini_array_end = .;
    } > CODE
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > CODE
    .data : { . = ALIGN(8); __data_start__ = .; *(.data .data.*) . = ALIGN(8); __data_end__ = .; } > RAM
    .bss (NOLOAD) : { . = ALIGN(8); __bss_start__ = .; *(.bss .bss.* COMMON) . = ALIGN(8); __bss_end__ = .; } > RAM
    .ramwork (NOLOAD) : { . = ALIGN(16); *(.ramwork .ramwork.*) } > RAM
    .heap (NOLOAD) : { . = ALIGN(8); __heap_start__ = .; . += 64K; __heap_end__ = .; } > RAM
    .stack (NOLOAD) : { . = ALIGN(8); __stack_bottom__ = .; . += STACK_SIZE; __stack_top__ = .; } > RAM
    .bigdata : { . = ALIGN(16); *(.bigdata .bigdata.*) } > BIG
    .bigram (NOLOAD) : { . = ALIGN(16); *(.bigram .bigram.*) } > BIG
    end = __heap_start__;
}
