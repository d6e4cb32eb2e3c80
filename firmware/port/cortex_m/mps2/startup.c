/*
 * Cortex-M start-up for the QEMU MPS2 boards: vector table, reset handler (FPU on, .data
 * copied, .bss zeroed, semihosting opened) and fault handlers that end the program with exit
 * code 1 through semihosting, so a crash fails the test instead of hanging QEMU. Every
 * exception and interrupt nobody handles is such a fault.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void initialise_monitor_handles(void);
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);
/* The port's clock (port_clock.c) defines it; a program without the port never
 * enables the timer, and a stray interrupt ends it like a fault. */
void TIMER0_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void _init(void);
void _fini(void);

/* newlib's exit() calls these; nothing to construct here. */
void _init(void) {}
void _fini(void) {}

void Fault_Handler(void) { exit(1); }

void Reset_Handler(void) {
  /* CPACR: full access to CP10/CP11 (the FPU), then wait for it to take effect. */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  uint32_t *src = &_sidata, *dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  initialise_monitor_handles();
  exit(main());
}

typedef void (*vector_t)(void);

/* Initial SP, reset, then NMI, HardFault, MemManage, BusFault, UsageFault, four
 * reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick; then the board's
 * external interrupts (0-7 UARTs and GPIO, 8 TIMER0, 9 and up the rest). */
#define F_ Fault_Handler
_Static_assert(PORT_BOARD_TIMER0_IRQ == 8u && PORT_BOARD_N_IRQ == 32u, "the table below");
__attribute__((section(".isr_vector"), used)) static const vector_t k_vectors[16 + PORT_BOARD_N_IRQ] = {
    (vector_t)(uintptr_t)&_estack, Reset_Handler, F_, F_, F_, F_, F_, 0, 0, 0, 0, F_, F_, 0, F_, F_,
    F_, F_, F_, F_, F_, F_, F_, F_,
    TIMER0_IRQHandler,
    F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_};
#undef F_
