/* ARM MPS2 boards under QEMU (mps2-an386 Cortex-M4, mps2-an500 Cortex-M7):
   4 MiB code memory at 0x0 (QEMU reads SP and the reset vector from address 0),
   4 MiB SRAM at 0x20000000, of which the top 32 KiB are the main stack's own
   region: .data and .bss overflowing into it is a link error, not a silent
   overwrite (the start-up code paints it for port_stack_high_water). */
STACK_SIZE = 32K;
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M - 32K
  STACK (rw)  : ORIGIN = 0x20000000 + 4M - 32K, LENGTH = 32K
}

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text*)
    *(.rodata*)
    KEEP(*(.init))
    KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .preinit_array : { PROVIDE_HIDDEN(__preinit_array_start = .); KEEP(*(.preinit_array*)); PROVIDE_HIDDEN(__preinit_array_end = .); } > FLASH
  .init_array : { PROVIDE_HIDDEN(__init_array_start = .); KEEP(*(SORT(.init_array.*))); KEEP(*(.init_array*)); PROVIDE_HIDDEN(__init_array_end = .); } > FLASH
  .fini_array : { PROVIDE_HIDDEN(__fini_array_start = .); KEEP(*(SORT(.fini_array.*))); KEEP(*(.fini_array*)); PROVIDE_HIDDEN(__fini_array_end = .); } > FLASH

  _sidata = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sbss = .;
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
    __bss_end__ = .;
  } > RAM

  /* newlib's heap (linked only with stdio) starts here; rdimon's sbrk bounds
     it by the stack pointer, not by this region: the port never allocates */
  . = ALIGN(8);
  PROVIDE(end = .);
  PROVIDE(__end__ = .);
  PROVIDE(_end = .);

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _sstack = .;
    . = . + STACK_SIZE;
    _estack = .;
  } > STACK
}
ASSERT(_estack == ORIGIN(STACK) + LENGTH(STACK), "the stack region ends at the top of RAM")
