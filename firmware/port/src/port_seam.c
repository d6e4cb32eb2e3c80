/* The parts of the port contract written once for every port: the status
 * names and the core's seams (jc_bus, jc_clock) over the contract's own bus
 * and clock calls. Plain C11, no OS. */
#include <stddef.h>
#include <stdint.h>

#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/status.h"

const char *port_status_str(port_status_t s)
{
  switch (s) {
  case PORT_OK: return "ok";
  case PORT_ERR_ARG: return "bad argument";
  case PORT_ERR_OPEN: return "open failed";
  case PORT_ERR_NOT_TTY: return "not a terminal device";
  case PORT_ERR_LINE_SETUP: return "terminal settings rejected";
  case PORT_ERR_BAUD: return "baud rate not supported";
  case PORT_ERR_IO: return "I/O error";
  case PORT_ERR_TIMEOUT: return "timeout";
  case PORT_ERR_CLOSED: return "peer closed the line";
  case PORT_ERR_PERM: return "not permitted";
  case PORT_ERR_THREAD: return "thread creation failed";
  case PORT_ERR_CONFIG: return "configuration error";
  case PORT_ERR_BUSY: return "no free instance";
  case PORT_ERR_NOT_SUPPORTED: return "not supported on this port";
  }
  return "unknown status";
}

static int32_t seam_write(void *ctx, const uint8_t *buf, size_t len)
{
  port_bus_link *b = (port_bus_link *)ctx;
  size_t n = 0;
  port_status_t st = b->bus ? port_bus_write_until(b->bus, buf, len, port_clock_now_ns() + b->write_timeout_ns, &n)
                            : PORT_ERR_ARG;
  if (st != PORT_OK || n != len) {
    b->write_errors++;
    b->last_error = st;
    return -1;
  }
  return (int32_t)len;
}

static int32_t seam_read(void *ctx, uint8_t *buf, size_t cap, int64_t deadline_ns)
{
  port_bus_link *b = (port_bus_link *)ctx;
  size_t got = 0;
  if (cap > INT32_MAX) {
    cap = INT32_MAX;
  }
  port_status_t st = b->bus ? port_bus_read_until(b->bus, buf, cap, 1, deadline_ns, &got) : PORT_ERR_ARG;
  if (st == PORT_OK || st == PORT_ERR_TIMEOUT) {
    return (int32_t)got;
  }
  b->read_errors++;
  b->last_error = st;
  return -1;
}

jc_bus port_bus_seam(port_bus_link *link)
{
  jc_bus b = {link, seam_write, seam_read};
  return b;
}

static int64_t seam_now(void *ctx)
{
  (void)ctx;
  return port_clock_now_ns();
}

jc_clock port_clock_seam(void)
{
  jc_clock c = {NULL, seam_now};
  return c;
}
