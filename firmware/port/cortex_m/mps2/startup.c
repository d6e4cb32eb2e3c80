/*
 * Cortex-M start-up for the QEMU MPS2 boards: vector table, reset handler (FPU on, stack
 * painted, .data copied, .bss zeroed, semihosting opened where stdio is linked) and fault
 * handlers that end the program with exit code 1 through semihosting, so a crash fails the
 * test instead of hanging QEMU. Every exception and interrupt nobody handles is such a fault.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;
/* Weak: only a program that uses stdio links newlib's semihosting
 * syscalls (and with them its allocator); one that does not stays without. */
extern void initialise_monitor_handles(void) __attribute__((weak));
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);
void _exit(int code) __attribute__((noreturn));
/* The port defines these (its clock, its tick, the board's UART handlers); a
 * program without them never enables their interrupts, and a stray one ends
 * it like a fault. */
void TIMER0_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Fault_Handler")));
void UART0_RX_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void UART0_TX_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void UART1_RX_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void UART1_TX_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void _init(void);
void _fini(void);

/* newlib's exit() calls these; nothing to construct here. */
void _init(void) {}
void _fini(void) {}

void Fault_Handler(void) { exit(1); }

/* newlib's exit() ends here: semihosting SYS_EXIT_EXTENDED (0x20) with
 * ADP_Stopped_ApplicationExit and the code, which QEMU makes its own exit
 * code. Defined here rather than taken from rdimon, whose _exit pulls in its
 * stdio set-up. */
void _exit(int code)
{
  const uint32_t block[2] = {0x20026u, (uint32_t)code};
  register uint32_t r0 __asm__("r0") = 0x20u;
  register const uint32_t *r1 __asm__("r1") = block;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  for (;;) {
  }
}

/* The stack's paint (port_stack_high_water reads it): the whole stack region
 * below this frame, with a margin for the frame itself. */
#define STACK_PAINT 0x5A5A5A5Au
#define STACK_PAINT_MARGIN 64u

void Reset_Handler(void) {
  /* CPACR: full access to CP10/CP11 (the FPU), then wait for it to take effect. */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  uintptr_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t *p = &_sstack; (uintptr_t)p < sp - STACK_PAINT_MARGIN;) *p++ = STACK_PAINT;
  uint32_t *src = &_sidata, *dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  if (initialise_monitor_handles) initialise_monitor_handles();
  exit(main());
}

typedef void (*vector_t)(void);

/* Initial SP, reset, then NMI, HardFault, MemManage, BusFault, UsageFault, four
 * reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick; then the board's
 * external interrupts (0/1 UART0 RX/TX, 2/3 UART1 RX/TX, 4-7 UART2 and GPIO,
 * 8 TIMER0, 9 and up the rest). */
#define F_ Fault_Handler
_Static_assert(PORT_BOARD_TIMER0_IRQ == 8u && PORT_BOARD_N_IRQ == 32u, "the table below");
_Static_assert(PORT_BOARD_UART_RX_IRQ(0u) == 0u && PORT_BOARD_UART_TX_IRQ(1u) == 3u, "the table below");
__attribute__((section(".isr_vector"), used)) static const vector_t k_vectors[16 + PORT_BOARD_N_IRQ] = {
    (vector_t)(uintptr_t)&_estack, Reset_Handler, F_, F_, F_, F_, F_, 0, 0, 0, 0, F_, F_, 0, F_, SysTick_Handler,
    UART0_RX_IRQHandler, UART0_TX_IRQHandler, UART1_RX_IRQHandler, UART1_TX_IRQHandler, F_, F_, F_, F_,
    TIMER0_IRQHandler,
    F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_, F_};
#undef F_
