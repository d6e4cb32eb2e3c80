/* The 500 Hz tick on SysTick (ARMv7-M ARM, B3.3) and the stack's high-water
 * mark. SysTick runs from the core clock: its 24-bit reload bounds the period
 * (0.67 s at 25 MHz, 78 ms at 216 MHz). The tick only paces; time is read from
 * the port clock (port_clock_now_ns), which a late tick never disturbs. */
#include <stdint.h>

#include "jaco/port/cortex_m/board.h"
#include "jaco/port/cortex_m/port_cortex_m.h"
#include "port_irq.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2) /* the processor clock, not the reference */
#define SYST_RELOAD_MAX 0x00FFFFFFu

/* Written by SysTick_Handler only. */
static volatile uint32_t g_ticks;
/* The tick port_tick_wait last returned for (thread mode). */
static uint32_t g_seen;

void SysTick_Handler(void) { g_ticks = g_ticks + 1u; }

port_status_t port_tick_start(int64_t period_ns)
{
  if (period_ns <= 0) {
    return PORT_ERR_ARG;
  }
  const uint64_t cycles = ((uint64_t)period_ns * port_board_core_hz() + 500000000u) / 1000000000u;
  if (cycles < 2u || cycles - 1u > SYST_RELOAD_MAX) {
    return PORT_ERR_ARG;
  }
  SYST_CSR = 0u;
  SYST_RVR = (uint32_t)(cycles - 1u);
  SYST_CVR = 0u;
  g_seen = g_ticks;
  SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
  return PORT_OK;
}

uint32_t port_tick_wait(void)
{
  if ((SYST_CSR & SYST_CSR_ENABLE) == 0u) {
    return 0u; /* not started: nothing to wait for */
  }
  /* Masked while testing, so a tick between the test and WFI is not slept
   * through: WFI wakes on the pending interrupt, which runs on unmasking. */
  for (;;) {
    const uint32_t m = port_irq_save();
    const uint32_t now = g_ticks;
    if (now != g_seen) {
      port_irq_restore(m);
      const uint32_t missed = now - g_seen - 1u;
      g_seen = now;
      return missed;
    }
    __asm__ volatile("wfi" ::: "memory");
    port_irq_restore(m);
  }
}

void port_tick_stop(void) { SYST_CSR = 0u; }

/* The linker script's stack region; the start-up code paints it with
 * PORT_STACK_PAINT from _sstack up to just below its own frame. */
extern uint32_t _sstack, _estack;

size_t port_stack_high_water(void)
{
  const uint32_t *p = &_sstack;
  const uint32_t *top = &_estack;
  while (p < top && *p == PORT_STACK_PAINT) {
    p++;
  }
  return (size_t)((uintptr_t)top - (uintptr_t)p);
}
