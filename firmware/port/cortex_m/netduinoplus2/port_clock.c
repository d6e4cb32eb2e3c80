/* The contract's clock on the STM32F405: TIM2, 32-bit, free-running over its
 * full range (ARR 0xFFFFFFFF), extended to 64 bits in software; TIM5 a
 * heartbeat that reads it.
 *
 * Why the extension counts what it sees and not update interrupts: QEMU 7.2's
 * timer model (hw/timer/stm32f2xx_timer.c) counts CNT from reset on, never
 * resetting it at ARR, and schedules its update interrupt on its own: measured,
 * TIM2's comes 12 ms after the counter's wrap and then 0.24 ms later with
 * every period, so counting those interrupts gives a clock that jumps back
 * 4.29 s between a wrap and its interrupt. What QEMU and the chip agree on is
 * a 32-bit CNT that goes round modulo 2^32. So every read compares CNT with
 * the previous read, and a smaller value is one more wrap. That holds while
 * reads come less than one wrap apart (4.29 s at QEMU's 1 GHz, 51 s at the
 * chip's 84 MHz). TIM2's own interrupt, one per wrap and a little more, is
 * too rare for that; TIM5's, every PORT_BOARD_HEARTBEAT_TICKS, reads the
 * clock, so no caller has to. */
#include "jaco/port/clock.h"

#include <stdint.h>

#include "board.h"

/* TIMx registers (RM0090 18.4) and the clock enables (RCC_APB1ENR, 7.3.13). */
#define TIM_CR1(b) (*(volatile uint32_t *)((b) + 0x00u))
#define TIM_DIER(b) (*(volatile uint32_t *)((b) + 0x0Cu))
#define TIM_SR(b) (*(volatile uint32_t *)((b) + 0x10u))
#define TIM_CNT(b) (*(volatile uint32_t *)((b) + 0x24u))
#define TIM_ARR(b) (*(volatile uint32_t *)((b) + 0x2Cu))
#define TIM_CR1_CEN (1u << 0)
#define TIM_DIER_UIE (1u << 0)
#define TIM_SR_UIF (1u << 0)
#define RCC_APB1ENR (*(volatile uint32_t *)(PORT_BOARD_RCC_BASE + 0x40u))
#define RCC_APB1ENR_TIM2EN (1u << 0)
#define RCC_APB1ENR_TIM5EN (1u << 3)
/* NVIC set-enable, IRQ 32..63 (ARMv7-M ARM, B3.4). */
#define NVIC_ISER1 (*(volatile uint32_t *)0xE000E104u)

#define T2 PORT_BOARD_TIM2_BASE
#define T5 PORT_BOARD_TIM5_BASE

/* Both prescalers stay at their reset value 0. A rate that is not a whole
 * number of ns per tick (the chip's 84 MHz) needs one (83 for 1 MHz) and a
 * heartbeat period in the prescaled ticks. */
#define NS_PER_TICK (1000000000u / PORT_BOARD_TIM_HZ)
_Static_assert(1000000000u % PORT_BOARD_TIM_HZ == 0u, "whole ns per timer tick");
_Static_assert(PORT_BOARD_TIM5_IRQ >= 32u && PORT_BOARD_TIM5_IRQ < 64u, "TIM5 is in ISER1");
_Static_assert(PORT_BOARD_HEARTBEAT_TICKS > 0u && PORT_BOARD_HEARTBEAT_TICKS <= 0x80000000u,
               "a heartbeat well within one wrap of TIM2");

/* The last CNT read and the wraps counted, changed together with interrupts
 * masked (a 64-bit pair: no single store on ARMv7-M). */
static uint32_t g_last;
static uint32_t g_wraps;

void TIM5_IRQHandler(void)
{
  TIM_SR(T5) = ~TIM_SR_UIF; /* rc_w0: a 1 leaves the other flags alone */
  (void)port_clock_now_ns();
}

port_status_t port_clock_init(void)
{
  if ((TIM_CR1(T2) & TIM_CR1_CEN) != 0u) {
    return PORT_OK;
  }
  RCC_APB1ENR |= RCC_APB1ENR_TIM2EN | RCC_APB1ENR_TIM5EN;
  (void)RCC_APB1ENR; /* the enable takes two bus cycles on the chip (RM0090 7.3.13) */
  TIM_ARR(T2) = 0xFFFFFFFFu;
  TIM_CR1(T2) = TIM_CR1_CEN;
  /* The first read after the start: QEMU's CNT ran before CEN. */
  g_last = TIM_CNT(T2);
  TIM_ARR(T5) = PORT_BOARD_HEARTBEAT_TICKS - 1u;
  TIM_SR(T5) = ~TIM_SR_UIF;
  TIM_DIER(T5) = TIM_DIER_UIE;
  NVIC_ISER1 = 1u << (PORT_BOARD_TIM5_IRQ - 32u);
  TIM_CR1(T5) = TIM_CR1_CEN;
  return PORT_OK;
}

int64_t port_clock_now_ns(void)
{
  /* A few instructions with interrupts masked: a reader interrupted between
   * its CNT read and its update would count a wrap the interrupt already
   * counted, or lose one. PRIMASK restored as found (nesting in an ISR). */
  uint32_t primask;
  __asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  const uint32_t cnt = TIM_CNT(T2);
  if (cnt < g_last) {
    g_wraps += 1u;
  }
  g_last = cnt;
  const uint64_t ticks = ((uint64_t)g_wraps << 32) | cnt;
  __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
  return (int64_t)(ticks * NS_PER_TICK);
}

port_status_t port_clock_sleep_until_ns(int64_t t_ns)
{
  if ((TIM_CR1(T2) & TIM_CR1_CEN) == 0u) {
    return PORT_ERR_ARG; /* the clock is not running: the wait would never end */
  }
  while (port_clock_now_ns() < t_ns) {
  }
  return PORT_OK;
}
