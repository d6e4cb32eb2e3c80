/* The board's own functions under QEMU. The UARTs (jaco/port/cortex_m/
 * board.h), each on a host socket (tests/cross): the divider's range checks;
 * then per
 * UART, polled: a hello line out, 64 bytes in, each sent back XOR 0xFF; then
 * through the board's interrupt (its vector, its NVIC enable, its TX
 * interrupt switch): 64 bytes in, sent back XOR 0x55. Waits are bounded by
 * the port's clock. Then the clock across two wraps of its 32-bit counter
 * with nobody reading it but its own interrupt: it must agree with QEMU's
 * clock (semihosting SYS_ELAPSED) within 1 %. Prints through semihosting;
 * exit code 0 when every check held.
 *
 * The interrupt half needs a port_uart_irq; the generic driver has the real
 * one, this file a minimal one of its own (weak, so an image with the driver
 * keeps the driver's). */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "jaco/port/clock.h"
#include "jaco/port/cortex_m/board.h"
#include "selftest_semihost.h"

#define BLOCK 64u
/* Two wraps of the counter at 1 GHz (2^32 ns each) and a half. */
#define WRAP_WAIT_NS 10000000000LL
#define WAIT_NS 5000000000LL /* per block: the host answers at once */

static int g_failures;

static void check(bool ok, const char *what, unsigned idx)
{
  if (!ok) {
    g_failures++;
    printf("uart FAIL %s (uart %u)\n", what, idx);
  }
}

/* The interrupt half: what this handler received, and what it still has to
 * send. Written by the handler, read by main after the handler is done. */
static volatile uint8_t g_rx[BLOCK];
static volatile unsigned g_rx_n;
static volatile uint8_t g_tx[BLOCK];
static volatile unsigned g_tx_pos, g_tx_n;
static volatile unsigned g_irqs[2];

void port_uart_irq(unsigned idx) __attribute__((weak));
void port_uart_irq(unsigned idx)
{
  g_irqs[idx & 1u]++;
  while (port_board_uart_rx_ready(idx)) {
    const uint8_t b = port_board_uart_get(idx);
    if (g_rx_n < BLOCK) {
      g_rx[g_rx_n++] = b;
    }
  }
  while (g_tx_pos < g_tx_n && port_board_uart_tx_ready(idx)) {
    port_board_uart_put(idx, g_tx[g_tx_pos++]);
  }
  if (g_tx_pos >= g_tx_n) {
    port_board_uart_tx_irq(idx, false);
  }
  (void)port_board_uart_irq_ack(idx);
}

/* NVIC clear-enable, IRQ 32..63: the polled half runs with the UART's
 * interrupt off (setup turns it on). */
#define NVIC_ICER1 (*(volatile uint32_t *)0xE000E184u)
#define NVIC_ISER1 (*(volatile uint32_t *)0xE000E104u)
static const uint32_t k_irq[2] = {37u, 38u};

static bool put_polled(unsigned idx, uint8_t b, int64_t deadline)
{
  while (!port_board_uart_tx_ready(idx)) {
    if (port_clock_now_ns() > deadline) return false;
  }
  port_board_uart_put(idx, b);
  return true;
}

static void run_uart(unsigned idx)
{
  check(port_board_uart_setup(idx, 3000000u) == PORT_OK, "setup 3 Mbit/s", idx);
  NVIC_ICER1 = 1u << (k_irq[idx] - 32u);

  /* Polled. */
  int64_t deadline = port_clock_now_ns() + WAIT_NS;
  const char hello[4] = {'U', (char)('0' + idx), '\n', 0};
  for (unsigned i = 0; hello[i] != 0; ++i) {
    check(put_polled(idx, (uint8_t)hello[i], deadline), "hello sent", idx);
  }
  unsigned got = 0;
  while (got < BLOCK && port_clock_now_ns() < deadline) {
    if (port_board_uart_rx_ready(idx)) {
      const uint8_t b = port_board_uart_get(idx);
      check(put_polled(idx, (uint8_t)(b ^ 0xFFu), deadline), "polled echo", idx);
      got++;
    }
  }
  check(got == BLOCK, "polled block received", idx);
  check(!port_board_uart_irq_ack(idx), "no overrun", idx);

  /* Interrupt driven: receive the block, then send it back from the TX
   * interrupt. */
  g_rx_n = 0;
  g_tx_pos = 0;
  g_tx_n = 0;
  const unsigned irqs0 = g_irqs[idx];
  NVIC_ISER1 = 1u << (k_irq[idx] - 32u);
  deadline = port_clock_now_ns() + WAIT_NS;
  while (g_rx_n < BLOCK && port_clock_now_ns() < deadline) {
  }
  check(g_rx_n == BLOCK, "interrupt block received", idx);
  NVIC_ICER1 = 1u << (k_irq[idx] - 32u);
  for (unsigned i = 0; i < BLOCK; ++i) {
    g_tx[i] = (uint8_t)(g_rx[i] ^ 0x55u);
  }
  g_tx_n = BLOCK;
  port_board_uart_tx_irq(idx, true);
  NVIC_ISER1 = 1u << (k_irq[idx] - 32u);
  while (g_tx_pos < g_tx_n && port_clock_now_ns() < deadline) {
  }
  check(g_tx_pos == BLOCK, "interrupt block sent", idx);
  check(g_irqs[idx] - irqs0 >= 2u, "the UART's own vector ran", idx);
  NVIC_ICER1 = 1u << (k_irq[idx] - 32u);
  printf("uart %u polled %u irq_rx %u irq_tx %u interrupts %u\n", idx, got, g_rx_n, g_tx_pos,
         g_irqs[idx] - irqs0);
}

int main(void)
{
  check(port_clock_init() == PORT_OK, "clock", 0u);
  check(port_board_init() == PORT_OK, "board init", 0u);
  check(port_board_uart_count() == 2u, "two UARTs", 0u);
  check(port_board_bus_uart() == 0u && port_board_telem_uart() == 1u, "bus USART1, telemetry USART2", 0u);
  check(port_board_core_hz() == 168000000u, "168 MHz core", 0u);
  /* The divider: 0 and past the UARTs are arguments; too fast (USARTDIV < 1
   * at 8x) and too slow (BRR past 16 bits) are rates. */
  check(port_board_uart_setup(0u, 0u) == PORT_ERR_ARG, "baud 0", 0u);
  check(port_board_uart_setup(2u, 115200u) == PORT_ERR_ARG, "uart index 2", 2u);
  check(port_board_uart_setup(1u, 50000000u) == PORT_ERR_BAUD, "50 Mbit/s on APB1", 1u);
  check(port_board_uart_setup(0u, 100u) == PORT_ERR_BAUD, "100 bit/s on APB2", 0u);
  check(port_board_uart_setup(1u, 115200u) == PORT_OK, "115200 on APB1", 1u);
  check(port_board_uart_setup(0u, 7000000u) == PORT_OK, "7 Mbit/s on APB2 (8x oversampling)", 0u);
  check(port_board_uart_setup(1u, 3600000u) == PORT_ERR_BAUD, "3.6 Mbit/s on APB1 (divider 12: 2.8 % off)", 1u);
  run_uart(0u);
  run_uart(1u);

  /* The clock's wraps: the wait is timed by QEMU's clock alone. */
  const int64_t p0 = port_clock_now_ns();
  const int64_t h0 = selftest_host_elapsed_ns();
  int64_t h1 = h0;
  while (h0 >= 0 && h1 - h0 < WRAP_WAIT_NS) {
    h1 = selftest_host_elapsed_ns();
  }
  const int64_t p1 = port_clock_now_ns();
  const int64_t dp = p1 - p0, dh = h1 - h0;
  check(h0 >= 0, "semihosting SYS_ELAPSED answers", 0u);
  check(dp > dh - dh / 100 && dp < dh + dh / 100, "clock across two wraps within 1 % of QEMU's", 0u);
  printf("clock wraps port_ns %lld qemu_ns %lld\n", (long long)dp, (long long)dh);
  printf("uart %s (%d failures) on %s\n", g_failures == 0 ? "ok" : "FAILED", g_failures, port_board_name());
  fflush(stdout);
  return g_failures == 0 ? 0 : 1;
}
