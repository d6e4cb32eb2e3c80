/* The contract's stop input (jaco/port/stop.h) on a Cortex-M: a
 * TELEM_FRAME_STOP frame arriving on the telemetry UART (jaco-uart-bridge
 * sends one on SIGINT). port_stop_requested reads what the UART received
 * since the last poll through a 12-byte window that recognises exactly a
 * stop frame (sync, kind, zero lengths, CRC); everything else on that line is
 * discarded. The cycle polls it, so its cost is a few steps per byte waiting. */
#include "jaco/port/stop.h"

#include <stdbool.h>
#include <string.h>

#include "jaco/port/cortex_m/uart.h"
#include "jaco/port/telem_frame.h"
#include "port_link.h"

#define STOP_FRAME_SIZE (TELEM_FRAME_HEADER + TELEM_FRAME_CRC)
#define STOP_CHUNK 32u

static struct {
  bool installed;
  unsigned uart;
  int requested;
  int count;
  uint8_t win[STOP_FRAME_SIZE];
  size_t fill;
} g_stop;

port_status_t port_stop_install(void)
{
  unsigned idx = 0;
  if (!port_telem_link_uart(&idx)) {
    return PORT_ERR_CLOSED; /* the stop request arrives on the telemetry link */
  }
  g_stop.uart = idx;
  g_stop.fill = 0;
  g_stop.installed = true;
  return PORT_OK;
}

/* The window holds a stop frame. The header test comes first, so the CRC
 * (6 bytes) runs only on a candidate. */
static bool window_is_stop(const uint8_t *w)
{
  if (w[0] != TELEM_FRAME_SYNC0 || w[1] != TELEM_FRAME_SYNC1 || w[2] != (uint8_t)TELEM_FRAME_STOP || w[3] != 0u ||
      w[4] != 0u || w[5] != 0u) {
    return false;
  }
  const uint32_t crc = telem_frame_crc32(0, &w[2], TELEM_FRAME_HEADER - 2u);
  const uint32_t got = (uint32_t)w[8] | ((uint32_t)w[9] << 8) | ((uint32_t)w[10] << 16) | ((uint32_t)w[11] << 24);
  return crc == got;
}

static void take(uint8_t b)
{
  if (g_stop.fill < STOP_FRAME_SIZE) {
    g_stop.win[g_stop.fill++] = b;
  } else {
    memmove(&g_stop.win[0], &g_stop.win[1], STOP_FRAME_SIZE - 1u);
    g_stop.win[STOP_FRAME_SIZE - 1u] = b;
  }
  if (g_stop.fill == STOP_FRAME_SIZE && window_is_stop(g_stop.win)) {
    g_stop.count++;
    g_stop.requested = (int)TELEM_FRAME_STOP;
    g_stop.fill = 0; /* its bytes cannot start another one */
  }
}

int port_stop_requested(void)
{
  if (g_stop.installed) {
    uint8_t chunk[STOP_CHUNK];
    size_t k;
    while ((k = port_uart_read(g_stop.uart, chunk, sizeof chunk)) > 0) {
      for (size_t i = 0; i < k; i++) {
        take(chunk[i]);
      }
    }
  }
  return g_stop.requested;
}

int port_stop_count(void)
{
  (void)port_stop_requested();
  return g_stop.count;
}
