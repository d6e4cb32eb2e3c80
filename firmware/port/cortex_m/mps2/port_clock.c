/* The contract's clock on the MPS2 boards: CMSDK APB TIMER0 free-running at
 * PCLK over its full 32-bit range (one wrap every 172 s), its wrap interrupt
 * extending it to 64 bits.
 *
 * Why not SysTick: its 24-bit counter wraps within 0.67 s at 25 MHz, so time
 * has to be counted in tick interrupts (one per ms), and every tick that
 * comes late is time lost: under QEMU on a loaded host that lost close to
 * half of the time. With one wrap per 172 s a late interrupt costs nothing: the count is
 * read from the counter, and a wrap not yet counted is seen in INTSTATUS. */
#include "jaco/port/clock.h"

#include <stdint.h>

#include "board.h"
#include "jaco/port/cortex_m/port_cortex_m.h"

/* CMSDK APB timer registers (ARM DDI 0479, 4.3). */
#define TIMER_CTRL (*(volatile uint32_t *)(PORT_BOARD_TIMER0_BASE + 0x00u))
#define TIMER_VALUE (*(volatile uint32_t *)(PORT_BOARD_TIMER0_BASE + 0x04u))
#define TIMER_RELOAD (*(volatile uint32_t *)(PORT_BOARD_TIMER0_BASE + 0x08u))
#define TIMER_INT (*(volatile uint32_t *)(PORT_BOARD_TIMER0_BASE + 0x0Cu)) /* status / clear */
#define TIMER_CTRL_ENABLE (1u << 0)
#define TIMER_CTRL_INTEN (1u << 3)
/* NVIC set-enable (ARMv7-M ARM, B3.4). */
#define NVIC_ISER0 (*(volatile uint32_t *)0xE000E100u)

#define NS_PER_CYCLE (1000000000u / PORT_BOARD_PCLK_HZ)
_Static_assert(1000000000u % PORT_BOARD_PCLK_HZ == 0u, "whole ns per timer cycle");
_Static_assert(PORT_BOARD_TIMER0_IRQ < 32u, "TIMER0 is in ISER0");

/* Written by the wrap interrupt only. g_gen changes with every wrap, so a
 * reader can tell that g_wraps moved under it (64-bit loads are not atomic
 * on ARMv7-M). */
static volatile uint32_t g_wraps;
static volatile uint32_t g_gen;

void TIMER0_IRQHandler(void)
{
  TIMER_INT = 1u;
  g_wraps = g_wraps + 1u;
  g_gen = g_gen + 1u;
}

port_status_t port_clock_init(void)
{
  if ((TIMER_CTRL & TIMER_CTRL_ENABLE) != 0u) {
    return PORT_OK;
  }
  TIMER_RELOAD = 0xFFFFFFFFu;
  TIMER_VALUE = 0xFFFFFFFFu;
  TIMER_INT = 1u;
  NVIC_ISER0 = 1u << PORT_BOARD_TIMER0_IRQ;
  TIMER_CTRL = TIMER_CTRL_ENABLE | TIMER_CTRL_INTEN;
  return PORT_OK;
}

int64_t port_clock_now_ns(void)
{
  uint32_t g1, g2, wraps, value, pend;
  do {
    g1 = g_gen;
    wraps = g_wraps;
    value = TIMER_VALUE;
    pend = TIMER_INT & 1u;
    g2 = g_gen;
  } while (g1 != g2);
  if (pend != 0u) {
    /* Wrapped, not counted yet (the caller runs at or above the timer's
     * priority): the counter read again is after the wrap. */
    value = TIMER_VALUE;
    wraps += 1u;
  }
  /* The counter counts down from 0xFFFFFFFF: one wrap is 2^32 cycles. */
  const uint64_t cycles = ((uint64_t)wraps << 32) + (uint64_t)(0xFFFFFFFFu - value);
  return (int64_t)(cycles * NS_PER_CYCLE);
}

port_status_t port_clock_sleep_until_ns(int64_t t_ns)
{
  if ((TIMER_CTRL & TIMER_CTRL_ENABLE) == 0u) {
    return PORT_ERR_ARG; /* the clock is not running: the wait would never end */
  }
  while (port_clock_now_ns() < t_ns) {
  }
  return PORT_OK;
}
