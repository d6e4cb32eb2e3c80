/* The ARM MPS2 FPGA boards as QEMU models them (mps2-an386 Cortex-M4,
 * mps2-an500 Cortex-M7): the one place the Cortex-M port names a board.
 * Both clock the core and the APB peripherals from the 25 MHz SYSCLK and
 * share the CMSDK peripheral map below. */
#ifndef JACO_PORT_MPS2_BOARD_H
#define JACO_PORT_MPS2_BOARD_H

/* Processor and APB clock, Hz. */
#define PORT_BOARD_PCLK_HZ 25000000u

/* CMSDK APB TIMER0: 32-bit down counter at PCLK, with its interrupt. */
#define PORT_BOARD_TIMER0_BASE 0x40000000u
#define PORT_BOARD_TIMER0_IRQ 8u

/* External interrupts in the vector table (startup.c). */
#define PORT_BOARD_N_IRQ 32u

#endif
