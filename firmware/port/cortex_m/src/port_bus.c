/* The contract's bus (jaco/port/bus.h) on a board UART: "bus" names the
 * board's bus UART (port_board_bus_uart), "uartN" any UART by the board's
 * index. Waits spin on the port clock: WFI would sleep past a deadline when
 * no interrupt is due before it. */
#include "jaco/port/bus.h"

#include <string.h>

#include "jaco/port/clock.h"
#include "jaco/port/cortex_m/board.h"
#include "jaco/port/cortex_m/uart.h"
#include "port_text.h"

/* jaco-fw opens one bus; a second handle serves a board with two. */
#define PORT_BUS_MAX 2u

struct port_bus {
  bool in_use;
  unsigned uart;
  uint32_t baud_bps;
  port_bus_counters_t c;
};

/* Taken and released by the start-up code only (open, close). */
static struct port_bus g_pool[PORT_BUS_MAX];

/* "bus" or "uart" and one or two digits; false for anything else. */
static bool parse_name(const char *name, unsigned *idx)
{
  if (strcmp(name, "bus") == 0) {
    *idx = port_board_bus_uart();
    return true;
  }
  if (strncmp(name, "uart", 4) != 0) {
    return false;
  }
  const char *d = name + 4;
  unsigned v = 0;
  size_t n = 0;
  while (d[n] >= '0' && d[n] <= '9' && n < 2u) {
    v = v * 10u + (unsigned)(d[n] - '0');
    n++;
  }
  if (n == 0 || d[n] != '\0') {
    return false;
  }
  *idx = v;
  return true;
}

port_status_t port_bus_open(port_bus **bus, const char *name, uint32_t baud_bps, char *why,
                            size_t why_cap)
{
  size_t wl = 0;
  if (why && why_cap > 0) {
    why[0] = '\0';
  }
  if (!bus) {
    return PORT_ERR_ARG;
  }
  *bus = NULL;
  if (!name || baud_bps == 0u) {
    port_text_put(why, why_cap, &wl, !name ? "no bus name" : "baud rate 0");
    return PORT_ERR_ARG;
  }
  unsigned idx = 0;
  if (!parse_name(name, &idx)) {
    port_text_put(why, why_cap, &wl, "unknown bus name (this port opens \"bus\" or uart0..uart");
    port_text_u32(why, why_cap, &wl, port_board_uart_count() - 1u);
    port_text_put(why, why_cap, &wl, ")");
    return PORT_ERR_OPEN;
  }
  if (idx >= port_board_uart_count() || idx >= PORT_UART_MAX) {
    port_text_put(why, why_cap, &wl, "the board has ");
    port_text_u32(why, why_cap, &wl, port_board_uart_count());
    port_text_put(why, why_cap, &wl, " UARTs (uart0..uart");
    port_text_u32(why, why_cap, &wl, port_board_uart_count() - 1u);
    port_text_put(why, why_cap, &wl, ")");
    return PORT_ERR_OPEN;
  }
  struct port_bus *b = NULL;
  for (size_t i = 0; i < PORT_BUS_MAX && !b; i++) {
    if (!g_pool[i].in_use) {
      b = &g_pool[i];
    }
  }
  if (!b) {
    port_text_put(why, why_cap, &wl, "every bus handle is in use");
    return PORT_ERR_BUSY;
  }
  const port_status_t st = port_uart_open(idx, baud_bps);
  if (st != PORT_OK) {
    port_text_put(why, why_cap, &wl, "uart");
    port_text_u32(why, why_cap, &wl, idx);
    port_text_put(why, why_cap, &wl,
                  st == PORT_ERR_BUSY  ? " is in use (the telemetry link or another bus)"
                  : st == PORT_ERR_BAUD ? ": its divider cannot reach the rate within 2 %"
                                        : ": set-up failed");
    return st;
  }
  memset(b, 0, sizeof *b);
  b->in_use = true;
  b->uart = idx;
  b->baud_bps = baud_bps;
  *bus = b;
  return PORT_OK;
}

void port_bus_close(port_bus *bus)
{
  if (bus && bus->in_use) {
    port_uart_close(bus->uart);
    bus->in_use = false;
  }
}

port_status_t port_bus_flush_input(port_bus *bus)
{
  if (!bus || !bus->in_use) {
    return PORT_ERR_ARG;
  }
  port_uart_rx_flush(bus->uart);
  return PORT_OK;
}

port_status_t port_bus_write_until(port_bus *bus, const uint8_t *buf, size_t n, int64_t deadline_ns,
                                   size_t *written)
{
  size_t done = 0;
  if (written) {
    *written = 0;
  }
  if (!bus || !bus->in_use || (!buf && n > 0)) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  while (done < n) {
    const size_t k = port_uart_write(bus->uart, buf + done, n - done);
    if (k > 0) {
      done += k;
      bus->c.writes++;
      continue;
    }
    if (port_clock_now_ns() >= deadline_ns) {
      bus->c.write_timeouts++;
      st = PORT_ERR_TIMEOUT;
      break;
    }
  }
  bus->c.bytes_tx += done;
  if (written) {
    *written = done;
  }
  return st;
}

port_status_t port_bus_read_until(port_bus *bus, uint8_t *buf, size_t cap, size_t min,
                                  int64_t deadline_ns, size_t *got)
{
  size_t done = 0;
  if (got) {
    *got = 0;
  }
  if (!bus || !bus->in_use || !buf || cap == 0 || min > cap) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  for (;;) {
    const size_t k = port_uart_read(bus->uart, buf + done, cap - done);
    if (k > 0) {
      done += k;
      bus->c.reads++;
    }
    if (done >= min || done == cap) {
      break;
    }
    if (port_clock_now_ns() >= deadline_ns) {
      bus->c.read_timeouts++;
      st = PORT_ERR_TIMEOUT;
      break;
    }
  }
  bus->c.bytes_rx += done;
  if (got) {
    *got = done;
  }
  return st;
}

port_bus_counters_t port_bus_counters(const port_bus *bus)
{
  port_bus_counters_t c;
  memset(&c, 0, sizeof c);
  if (bus && bus->in_use) {
    c = bus->c;
    /* Bytes the line lost (ring full, hardware overrun) are its I/O errors. */
    const port_uart_counters_t u = port_uart_counters(bus->uart);
    c.io_errors = u.rx_overflow + u.hw_overrun;
  }
  return c;
}

void port_bus_describe(const port_bus *bus, char *out, size_t cap)
{
  size_t n = 0;
  if (out && cap > 0) {
    out[0] = '\0';
  }
  if (!bus || !bus->in_use) {
    port_text_put(out, cap, &n, "not open");
    return;
  }
  port_text_put(out, cap, &n, port_board_name());
  port_text_put(out, cap, &n, " uart");
  port_text_u32(out, cap, &n, bus->uart);
  port_text_put(out, cap, &n, " at ");
  port_text_u32(out, cap, &n, bus->baud_bps);
  port_text_put(out, cap, &n, " bit/s 8N1, interrupt driven (rings: receive ");
  port_text_u32(out, cap, &n, PORT_UART_RX_RING);
  port_text_put(out, cap, &n, " B, transmit ");
  port_text_u32(out, cap, &n, PORT_UART_TX_RING);
  port_text_put(out, cap, &n, " B), no receive buffering beyond the interrupt");
}

bool port_bus_latency_warning(const port_bus *bus)
{
  (void)bus;
  return false;
}
