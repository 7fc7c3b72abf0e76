/* microbit.ld - the BBC micro:bit as QEMU models it (-M microbit: an nRF51822, Cortex-M0):
 * 256 KB of flash at 0, 16 KB of RAM at 0x20000000. The harness is built for it with small
 * buffers (reactc/embedded.py passes -DHX_LINE_MAX=2048 and the rest), and 4 KB of the RAM is
 * kept for the stack. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}

ENTRY(Reset_Handler)
_estack = ORIGIN(RAM) + LENGTH(RAM);
_stack_size = 0x1000; /* kept free for the stack below _estack */

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        . = ALIGN(4);
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : {
        . = ALIGN(4);
        _sbss = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM
    _heap_start = .;
    _heap_end = _estack - _stack_size;
    ASSERT(_heap_end >= _heap_start + 0x400, "microbit.ld: less than 1 KB left for the heap")
}
