/* The STM32F405's sections over FLASH, SRAM and CCM (the MEMORY of
   netduinoplus2.ld for the chip, netduinoplus2-qemu.ld for QEMU 7.2).
   CCM holds the main stack (its own region, _sstack.._estack, painted at
   reset) and every object a program puts in a section named .bss.ccm.*
   (zeroed at reset; other boards' scripts take those as plain .bss). All else
   is in SRAM. An image that does not fit a region fails to link. */

/* The main stack, bytes: the deepest path (the model under a controller,
   with interrupts on top) measured by port_stack_high_water. */
_stack_size = DEFINED(_stack_size) ? _stack_size : 16K;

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

  /* CCM: the stack first, at its bottom, so on the chip an overflow runs off
     the region's start into unmapped memory (a bus fault) instead of into
     data; in the QEMU map it runs into the top of SRAM, where the heap ends
     that only semihosting's stdio uses. */
  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    _sstack = .;
    . += _stack_size;
    . = ALIGN(8);
    _estack = .;
  } > CCM

  .ccm_bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sccm_bss = .;
    *(.bss.ccm*)
    . = ALIGN(4);
    _eccm_bss = .;
  } > CCM

  _sidata = LOADADDR(.data);
  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data*)
    . = ALIGN(4);
    _edata = .;
  } > SRAM AT > FLASH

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
  } > SRAM

  /* newlib's heap (semihosting's stdio buffers) from here to the end of SRAM;
     the firmware itself allocates nothing. */
  . = ALIGN(8);
  PROVIDE(end = .);
  PROVIDE(__end__ = .);
  PROVIDE(_end = .);
  __HeapLimit = ORIGIN(SRAM) + LENGTH(SRAM);
}
