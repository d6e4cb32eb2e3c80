/* The contract's telemetry (jaco/port/telem.h) without a thread: the cycle
 * pushes records into the caller's ring, the main loop's idle time runs the
 * publisher (port_telem_service). The sink's way out is the telemetry link:
 * LCM messages framed (jaco/port/telem_frame.h) into the telemetry UART's
 * transmit ring, which its interrupt drains. */
#include "jaco/port/telem.h"

#include <string.h>

#include "jaco/port/clock.h"
#include "jaco/port/cortex_m/board.h"
#include "jaco/port/cortex_m/port_cortex_m.h"
#include "jaco/port/cortex_m/uart.h"
#include "jaco/port/telem_frame.h"
#include "port_irq.h"
#include "port_link.h"

/* jaco-fw needs one channel; a second lets a test start one while another
 * keeps its counters. */
#define PORT_TELEM_MAX 2u

struct port_telem {
  bool started;
  uint8_t *slots;
  size_t record_size;
  size_t capacity;
  volatile uint32_t head;   /* written by the producer (the cycle) */
  volatile uint32_t tail;   /* written by the publisher */
  uint64_t dropped;
  uint64_t published;
  uint64_t publish_failures;
  port_telem_sink_fn sink;
  void *sink_ctx;
  void *scratch;
};

static struct port_telem g_pool[PORT_TELEM_MAX];

port_status_t port_telem_start(port_telem **out, const port_telem_config_t *cfg)
{
  if (out) {
    *out = NULL;
  }
  if (!out || !cfg || !cfg->ring_buf || cfg->record_size == 0 || cfg->capacity < 2u ||
      (cfg->capacity & (cfg->capacity - 1u)) != 0u || cfg->capacity > UINT32_MAX / 2u || !cfg->sink ||
      !cfg->scratch || cfg->poll_period_ns <= 0 || cfg->poll_period_ns >= 1000000000LL) {
    return PORT_ERR_ARG;
  }
  struct port_telem *t = NULL;
  for (size_t i = 0; i < PORT_TELEM_MAX && !t; i++) {
    if (!g_pool[i].started) {
      t = &g_pool[i];
    }
  }
  if (!t) {
    return PORT_ERR_BUSY;
  }
  memset(t, 0, sizeof *t);
  t->slots = (uint8_t *)cfg->ring_buf;
  t->record_size = cfg->record_size;
  t->capacity = cfg->capacity;
  t->sink = cfg->sink;
  t->sink_ctx = cfg->sink_ctx;
  t->scratch = cfg->scratch;
  t->started = true;
  *out = t;
  return PORT_OK;
}

bool port_telem_push(port_telem *t, const void *rec)
{
  if (!t || !t->started || !rec) {
    return false;
  }
  const uint32_t head = t->head;
  if ((size_t)(head - t->tail) >= t->capacity) {
    t->dropped++;
    return false;
  }
  memcpy(t->slots + (head & (t->capacity - 1u)) * t->record_size, rec, t->record_size);
  port_compiler_fence();
  t->head = head + 1u;
  return true;
}

size_t port_telem_service(port_telem *t, int64_t until_ns)
{
  size_t n = 0;
  if (!t || !t->started) {
    return 0;
  }
  for (;;) {
    const uint32_t tail = t->tail;
    if (tail == t->head) {
      break;
    }
    if (until_ns > 0 && port_clock_now_ns() >= until_ns) {
      break;
    }
    port_compiler_fence();
    memcpy(t->scratch, t->slots + (tail & (t->capacity - 1u)) * t->record_size, t->record_size);
    port_compiler_fence();
    t->tail = tail + 1u;
    if (t->sink(t->sink_ctx, t->scratch) == 0) {
      t->published++;
    } else {
      t->publish_failures++;
    }
    n++;
  }
  return n;
}

uint64_t port_telem_dropped(const port_telem *t) { return t ? t->dropped : 0u; }

uint64_t port_telem_published(const port_telem *t) { return t ? t->published : 0u; }

uint64_t port_telem_publish_failures(const port_telem *t) { return t ? t->publish_failures : 0u; }

void port_telem_stop(port_telem *t)
{
  if (!t || !t->started) {
    return;
  }
  (void)port_telem_service(t, 0);
  t->started = false;
}

/* ---- The telemetry link ---- */

static struct {
  bool open;
  unsigned uart;
  uint16_t seq;
  uint64_t sent;
  uint64_t dropped;
  uint8_t frame[TELEM_FRAME_MAX]; /* one frame being encoded: thread mode only */
} g_link;

port_status_t port_telem_link_open(uint32_t baud_bps)
{
  if (g_link.open) {
    return PORT_ERR_BUSY;
  }
  const unsigned idx = port_board_telem_uart();
  const port_status_t st = port_uart_open(idx, baud_bps);
  if (st != PORT_OK) {
    return st;
  }
  g_link.uart = idx;
  g_link.seq = 0;
  g_link.sent = 0;
  g_link.dropped = 0;
  g_link.open = true;
  return PORT_OK;
}

bool port_telem_link_uart(unsigned *idx)
{
  if (g_link.open && idx) {
    *idx = g_link.uart;
  }
  return g_link.open;
}

port_status_t port_telem_send_lcm(const char *channel, const uint8_t *msg, size_t n)
{
  if (!g_link.open) {
    return PORT_ERR_CLOSED;
  }
  if (!channel || (!msg && n > 0) || n > TELEM_FRAME_PAYLOAD_MAX) {
    return PORT_ERR_ARG;
  }
  size_t clen = 0;
  while (clen <= TELEM_FRAME_CHANNEL_MAX && channel[clen] != '\0') {
    clen++;
  }
  if (clen > TELEM_FRAME_CHANNEL_MAX) {
    return PORT_ERR_ARG;
  }
  /* The whole frame or nothing: a partial frame would cost the bridge a
   * resynchronisation and the frames it overlaps. */
  if (port_uart_tx_room(g_link.uart) < telem_frame_size(clen, n)) {
    g_link.dropped++;
    return PORT_ERR_BUSY;
  }
  size_t len = 0;
  if (telem_frame_encode(g_link.frame, sizeof g_link.frame, &len, TELEM_FRAME_LCM, g_link.seq, channel, clen, msg,
                         n) != TELEM_FRAME_OK) {
    return PORT_ERR_ARG;
  }
  /* Thread mode is the ring's only producer: the room checked is still there. */
  (void)port_uart_write(g_link.uart, g_link.frame, len);
  g_link.seq = (uint16_t)(g_link.seq + 1u);
  g_link.sent++;
  return PORT_OK;
}

uint64_t port_telem_link_sent(void) { return g_link.sent; }

uint64_t port_telem_link_dropped(void) { return g_link.dropped; }

port_status_t port_telem_link_drain(int64_t deadline_ns)
{
  if (!g_link.open) {
    return PORT_ERR_CLOSED;
  }
  while (!port_uart_tx_idle(g_link.uart)) {
    if (port_clock_now_ns() >= deadline_ns) {
      return PORT_ERR_TIMEOUT;
    }
  }
  return PORT_OK;
}
