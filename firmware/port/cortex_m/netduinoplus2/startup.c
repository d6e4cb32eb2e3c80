/*
 * Start-up of the STM32F405 (QEMU netduinoplus2): vector table, reset handler
 * (FPU on, .data copied, .bss and the CCM's .bss zeroed, the stack painted,
 * semihosting opened) and a fault handler that ends the program with exit
 * code 1 through semihosting, so a crash fails the test instead of hanging
 * QEMU. Every exception and interrupt nobody handles is such a fault.
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "board.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sccm_bss, _eccm_bss, _sstack, _estack;
extern char end, __HeapLimit;
extern void initialise_monitor_handles(void);
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);
/* The port defines these (port_clock.c, the UART handlers); a program without
 * the port never enables them, and a stray interrupt ends it like a fault. */
void TIM5_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void USART1_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void USART2_IRQHandler(void) __attribute__((weak, alias("Fault_Handler")));
void SysTick_Handler(void) __attribute__((weak, alias("Fault_Handler")));
void _init(void);
void _fini(void);

/* newlib's exit() calls these; nothing to construct here. */
void _init(void) {}
void _fini(void) {}

void Fault_Handler(void) { exit(1); }

/* newlib's heap, for semihosting's stdio buffers only. libgloss's own _sbrk
 * refuses any heap above the stack pointer, and here the stack is in CCM,
 * below SRAM: this one hands out SRAM from the end of .bss to its top. */
void *_sbrk(ptrdiff_t incr);
void *_sbrk(ptrdiff_t incr)
{
  static char *brk = &end;
  if (incr < 0 || &__HeapLimit - brk < incr) {
    errno = ENOMEM;
    return (void *)-1;
  }
  char *const prev = brk;
  brk += incr;
  return prev;
}

/* The stack's paint (port_stack_high_water looks for the first word that lost
 * it). */
#define STACK_PAINT 0x5A5A5A5Au
/* Left unpainted below the reset handler's SP: its own frame and calls. */
#define STACK_PAINT_MARGIN 64u

void Reset_Handler(void)
{
  /* CPACR: full access to CP10/CP11 (the FPU), then wait for it to take effect. */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  uint32_t *src = &_sidata, *dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  for (dst = &_sccm_bss; dst < &_eccm_bss;) *dst++ = 0u;
  uintptr_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  /* volatile: a plain loop may become a memset call, whose frame is the
   * margin's to take, not the loop's business. */
  for (volatile uint32_t *p = &_sstack; (uintptr_t)p < sp - STACK_PAINT_MARGIN;) *p++ = STACK_PAINT;
  initialise_monitor_handles();
  exit(main());
}

typedef void (*vector_t)(void);

/* Initial SP, reset, then NMI, HardFault, MemManage, BusFault, UsageFault,
 * four reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick (the generic
 * port's 500 Hz tick); then the STM32F405's 82 external interrupts, of which
 * this port uses USART1 (37), USART2 (38) and TIM5 (50). */
#define F_ Fault_Handler
#define F4_ F_, F_, F_, F_
#define F8_ F4_, F4_
_Static_assert(PORT_BOARD_USART1_IRQ == 37u && PORT_BOARD_USART2_IRQ == 38u && PORT_BOARD_TIM5_IRQ == 50u &&
                   PORT_BOARD_N_IRQ == 82u,
               "the table below");
__attribute__((section(".isr_vector"), used)) static const vector_t k_vectors[] = {
    (vector_t)(uintptr_t)&_estack, Reset_Handler, F_, F_, F_, F_, F_, 0, 0, 0, 0, F_, F_, 0, F_, SysTick_Handler,
    F8_, F8_, F8_, F8_, F4_,    /* 0..36 */
    F_,
    USART1_IRQHandler,          /* 37 */
    USART2_IRQHandler,          /* 38 */
    F8_, F_, F_, F_,            /* 39..49 */
    TIM5_IRQHandler,            /* 50 */
    F8_, F8_, F8_, F4_, F_, F_, F_}; /* 51..81 */
_Static_assert(sizeof k_vectors == (16u + PORT_BOARD_N_IRQ) * sizeof(vector_t), "one vector each");
#undef F8_
#undef F4_
#undef F_
