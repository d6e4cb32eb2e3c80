/* STM32F405RG as the real chip maps it (RM0090 section 2.3):
     1 MiB flash at 0x08000000 (aliased at 0, where the core reads SP and the
     reset vector), 128 KiB SRAM at 0x20000000 (SRAM1 + SRAM2, contiguous),
     64 KiB CCM at 0x10000000 (core data bus only: no DMA, no code, zero wait
     states). The sections: netduinoplus2-sections.ld. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}
INCLUDE netduinoplus2-sections.ld
