/* The STM32F405 as QEMU 7.2 maps it: the chip's flash and SRAM, but no CCM at
   0x10000000 (an access there is a bus fault) and 192 KiB of SRAM where the
   chip has 128. So the CCM's 64 KiB stand in at 0x20020000, the SRAM QEMU
   has beyond the chip's: every region keeps the chip's size, so an image that
   links here fits the chip, and only the CCM's base differs from the image
   netduinoplus2.ld links (JACO_NETDUINOPLUS2_MAP=chip). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x20020000, LENGTH = 64K
}
INCLUDE netduinoplus2-sections.ld
