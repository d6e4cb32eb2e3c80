/* The generic interrupt-driven UART driver (jaco/port/cortex_m/uart.h) over a
 * board's registers (jaco/port/cortex_m/board.h).
 *
 * Rings are taken by port_uart_open from a pool of PORT_UART_RINGS (the bus
 * and the telemetry are the two UARTs a firmware opens), so the RAM they cost
 * does not grow with the UARTs a board has. Indices run freely and are masked
 * on use; each index has one writer (receive head: the interrupt; receive
 * tail: thread mode; transmit the other way round). */
#include "jaco/port/cortex_m/uart.h"

#include <stdbool.h>
#include <string.h>

#include "jaco/port/cortex_m/board.h"
#include "port_irq.h"

#define PORT_UART_RINGS 2u

_Static_assert((PORT_UART_RX_RING & (PORT_UART_RX_RING - 1u)) == 0u, "receive ring: a power of two");
_Static_assert((PORT_UART_TX_RING & (PORT_UART_TX_RING - 1u)) == 0u, "transmit ring: a power of two");

typedef struct {
  uint8_t rx[PORT_UART_RX_RING];
  uint8_t tx[PORT_UART_TX_RING];
  volatile uint32_t rx_head;
  volatile uint32_t rx_tail;
  volatile uint32_t tx_head;
  volatile uint32_t tx_tail;
} uart_rings;

static uart_rings g_rings[PORT_UART_RINGS];
static bool g_ring_used[PORT_UART_RINGS];
/* The ring of each UART plus one, 0 while closed (so .bss starts closed):
 * read by its interrupt. */
static volatile uint8_t g_ring_of[PORT_UART_MAX];
/* Written by the interrupt (and by thread mode with interrupts masked). */
static port_uart_counters_t g_counters[PORT_UART_MAX];

static bool valid(unsigned idx)
{
  return idx < PORT_UART_MAX && idx < port_board_uart_count();
}

static uart_rings *rings_of(unsigned idx)
{
  if (!valid(idx)) {
    return NULL;
  }
  const uint8_t r = g_ring_of[idx];
  return r == 0u ? NULL : &g_rings[r - 1u];
}

port_status_t port_uart_open(unsigned idx, uint32_t baud_bps)
{
  if (!valid(idx) || baud_bps == 0u) {
    return PORT_ERR_ARG;
  }
  if (g_ring_of[idx] != 0u) {
    return PORT_ERR_BUSY;
  }
  unsigned r = 0;
  while (r < PORT_UART_RINGS && g_ring_used[r]) {
    r++;
  }
  if (r == PORT_UART_RINGS) {
    return PORT_ERR_BUSY;
  }
  uart_rings *u = &g_rings[r];
  const uint32_t m = port_irq_save();
  u->rx_head = u->rx_tail = 0u;
  u->tx_head = u->tx_tail = 0u;
  memset(&g_counters[idx], 0, sizeof g_counters[idx]);
  g_ring_used[r] = true;
  g_ring_of[idx] = (uint8_t)(r + 1u);
  port_irq_restore(m);
  /* The ring is in place before the receive interrupt can fire. */
  const port_status_t st = port_board_uart_setup(idx, baud_bps);
  if (st != PORT_OK) {
    port_uart_close(idx);
  }
  return st;
}

void port_uart_close(unsigned idx)
{
  if (!valid(idx) || g_ring_of[idx] == 0u) {
    return;
  }
  const uint32_t m = port_irq_save();
  port_board_uart_tx_irq(idx, false);
  g_ring_used[g_ring_of[idx] - 1u] = false;
  g_ring_of[idx] = 0u;
  port_irq_restore(m);
}

/* Moves queued bytes into the UART while it takes them; the transmit
 * interrupt stays on only while bytes wait (a level-triggered "ready"
 * interrupt would otherwise fire forever). Interrupt, or interrupts masked. */
static void tx_pump(unsigned idx, uart_rings *u)
{
  uint32_t tail = u->tx_tail;
  const uint32_t head = u->tx_head;
  while (tail != head && port_board_uart_tx_ready(idx)) {
    port_board_uart_put(idx, u->tx[tail & (PORT_UART_TX_RING - 1u)]);
    tail++;
    g_counters[idx].tx_bytes++;
  }
  u->tx_tail = tail;
  if (tail == head) {
    port_board_uart_tx_irq(idx, false);
  }
}

size_t port_uart_write(unsigned idx, const uint8_t *buf, size_t n)
{
  uart_rings *u = rings_of(idx);
  if (!u || !buf || n == 0) {
    return 0;
  }
  const uint32_t head = u->tx_head;
  const size_t room = PORT_UART_TX_RING - (size_t)(head - u->tx_tail);
  const size_t k = n < room ? n : room;
  const size_t at = head & (PORT_UART_TX_RING - 1u);
  const size_t first = k < PORT_UART_TX_RING - at ? k : PORT_UART_TX_RING - at;
  memcpy(&u->tx[at], buf, first);
  memcpy(&u->tx[0], buf + first, k - first);
  port_compiler_fence();
  u->tx_head = head + (uint32_t)k;
  /* Interrupt on first, then one byte if the UART is idle: a CMSDK UART
   * interrupts only when its holding register empties, so an idle one needs
   * this first byte; its interrupt sends the rest. */
  const uint32_t m = port_irq_save();
  port_board_uart_tx_irq(idx, true);
  if (u->tx_tail != u->tx_head && port_board_uart_tx_ready(idx)) {
    port_board_uart_put(idx, u->tx[u->tx_tail & (PORT_UART_TX_RING - 1u)]);
    u->tx_tail = u->tx_tail + 1u;
    g_counters[idx].tx_bytes++;
  }
  port_irq_restore(m);
  return k;
}

size_t port_uart_tx_room(unsigned idx)
{
  const uart_rings *u = rings_of(idx);
  return u ? PORT_UART_TX_RING - (size_t)(u->tx_head - u->tx_tail) : 0u;
}

int port_uart_tx_idle(unsigned idx)
{
  const uart_rings *u = rings_of(idx);
  return !u || u->tx_head == u->tx_tail;
}

size_t port_uart_read(unsigned idx, uint8_t *buf, size_t cap)
{
  uart_rings *u = rings_of(idx);
  if (!u || !buf || cap == 0) {
    return 0;
  }
  const uint32_t tail = u->rx_tail;
  const size_t avail = (size_t)(u->rx_head - tail);
  port_compiler_fence();
  const size_t k = cap < avail ? cap : avail;
  const size_t at = tail & (PORT_UART_RX_RING - 1u);
  const size_t first = k < PORT_UART_RX_RING - at ? k : PORT_UART_RX_RING - at;
  memcpy(buf, &u->rx[at], first);
  memcpy(buf + first, &u->rx[0], k - first);
  port_compiler_fence();
  u->rx_tail = tail + (uint32_t)k;
  return k;
}

size_t port_uart_rx_avail(unsigned idx)
{
  const uart_rings *u = rings_of(idx);
  return u ? (size_t)(u->rx_head - u->rx_tail) : 0u;
}

void port_uart_rx_flush(unsigned idx)
{
  uart_rings *u = rings_of(idx);
  if (u) {
    u->rx_tail = u->rx_head;
  }
}

port_uart_counters_t port_uart_counters(unsigned idx)
{
  port_uart_counters_t c;
  memset(&c, 0, sizeof c);
  if (valid(idx)) {
    /* 64-bit counters the interrupt writes: one consistent copy. */
    const uint32_t m = port_irq_save();
    c = g_counters[idx];
    port_irq_restore(m);
  }
  return c;
}

void port_uart_irq(unsigned idx)
{
  if (!valid(idx)) {
    return;
  }
  uart_rings *u = rings_of(idx);
  port_uart_counters_t *c = &g_counters[idx];
  for (;;) {
    while (port_board_uart_rx_ready(idx)) {
      const uint8_t b = port_board_uart_get(idx);
      if (!u) {
        continue; /* closed: read to keep the line moving, then dropped */
      }
      const uint32_t head = u->rx_head;
      if (head - u->rx_tail >= PORT_UART_RX_RING) {
        c->rx_overflow++;
        continue;
      }
      u->rx[head & (PORT_UART_RX_RING - 1u)] = b;
      port_compiler_fence();
      u->rx_head = head + 1u;
      c->rx_bytes++;
    }
    if (u) {
      tx_pump(idx, u);
    } else {
      port_board_uart_tx_irq(idx, false);
    }
    if (port_board_uart_irq_ack(idx) && u) {
      c->hw_overrun++;
    }
    /* What the acknowledgement may have cleared unseen: a byte that arrived,
     * or room that opened while bytes wait. */
    const bool more_tx = u && u->tx_tail != u->tx_head && port_board_uart_tx_ready(idx);
    if (!port_board_uart_rx_ready(idx) && !more_tx) {
      break;
    }
  }
}
