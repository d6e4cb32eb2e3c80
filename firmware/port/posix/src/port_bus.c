/* The contract's bus on Linux: a port_serial_t per handle, in a fixed pool:
 * a raw tty or pty, or for a "sim:PATH" name the simulation link
 * (jaco/port/posix/simlink.h): its shared-memory ring, or for "simsock:PATH"
 * its socket, which the serial line's read/write loops carry. */
#include "jaco/port/bus.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "jaco/port/posix/serial.h"
#include "jaco/port/posix/simlink.h"

/* Buses in one process: jaco-fw needs one; tests open a few at once. */
#define PORT_BUS_MAX 4

struct port_bus {
  port_serial_t ser;
  bool in_use;
  bool sim;                   /* the simulation link, not a tty */
  port_simring *ring;         /* its shared-memory ring ("sim:"), NULL on "simsock:" */
  int64_t spin_ns;            /* a ring read's spin before its futex sleep */
  char sim_path[PORT_SIMLINK_PATH_MAX + 1u];
};

/* Taken and released by the start-up thread only (open, close). */
static struct port_bus g_pool[PORT_BUS_MAX];

port_status_t port_bus_open(port_bus **bus, const char *name, uint32_t baud_bps, char *why,
                            size_t why_cap)
{
  if (why && why_cap > 0) {
    why[0] = '\0';
  }
  if (!bus) {
    return PORT_ERR_ARG;
  }
  *bus = NULL;
  struct port_bus *b = NULL;
  for (size_t i = 0; i < PORT_BUS_MAX && !b; i++) {
    if (!g_pool[i].in_use) {
      b = &g_pool[i];
    }
  }
  if (!b) {
    return PORT_ERR_BUSY;
  }
  if (port_simlink_is_name(name)) {
    /* The rate does not apply to a socket; it is still checked like a tty's. */
    if (baud_bps == 0) {
      return PORT_ERR_ARG;
    }
    port_status_t st = port_simlink_check_name(name, why, why_cap);
    if (st != PORT_OK) {
      return st;
    }
    st = port_simlink_open(&b->ser, name, &b->ring);
    if (st != PORT_OK) {
      if (why && why_cap > 0) {
        const int e = b->ser.last_errno;
        if (e == ECONNRESET || e == ETIMEDOUT) {
          snprintf(why, why_cap, "the simulator did not take the shared-memory ring: %s%s", strerror(e),
                   e == ECONNRESET ? " (another master has the link?)" : "");
        } else {
          snprintf(why, why_cap, "connect: %s%s", strerror(e),
                   (e == ENOENT || e == ECONNREFUSED) ? " (nobody listens there: start jaco-hostsim --link sim:PATH first)"
                                                      : "");
        }
      }
      return st;
    }
    b->sim = true;
    b->spin_ns = PORT_SIMRING_SPIN_NS_DEFAULT;
    snprintf(b->sim_path, sizeof b->sim_path, "%s", port_simlink_path(name));
  } else {
    port_status_t st = port_serial_open(&b->ser, name, baud_bps);
    if (st != PORT_OK) {
      if (why && why_cap > 0) {
        snprintf(why, why_cap, "%s", strerror(b->ser.last_errno));
      }
      return st;
    }
    b->sim = false;
    b->ring = NULL;
  }
  b->in_use = true;
  *bus = b;
  return PORT_OK;
}

void port_bus_close(port_bus *bus)
{
  if (bus && bus->in_use) {
    if (bus->sim) {
      port_simlink_close(&bus->ser, bus->ring);
      bus->ring = NULL;
    } else {
      port_serial_close(&bus->ser);
    }
    bus->in_use = false;
  }
}

port_status_t port_bus_flush_input(port_bus *bus)
{
  if (!bus) {
    return PORT_ERR_ARG;
  }
  return bus->sim ? port_simlink_flush_input(&bus->ser, bus->ring) : port_serial_flush_input(&bus->ser);
}

port_status_t port_bus_write_until(port_bus *bus, const uint8_t *buf, size_t n, int64_t deadline_ns,
                                   size_t *written)
{
  if (!bus) {
    if (written) {
      *written = 0;
    }
    return PORT_ERR_ARG;
  }
  if (bus->ring) {
    return port_simlink_ring_write_until(&bus->ser, bus->ring, buf, n, deadline_ns, written);
  }
  return port_serial_write_until(&bus->ser, buf, n, deadline_ns, written);
}

port_status_t port_bus_read_until(port_bus *bus, uint8_t *buf, size_t cap, size_t min,
                                  int64_t deadline_ns, size_t *got)
{
  if (!bus) {
    if (got) {
      *got = 0;
    }
    return PORT_ERR_ARG;
  }
  if (bus->ring) {
    return port_simlink_ring_read_until(&bus->ser, bus->ring, buf, cap, min, deadline_ns, bus->spin_ns, got);
  }
  return port_serial_read_until(&bus->ser, buf, cap, min, deadline_ns, got);
}

port_bus_counters_t port_bus_counters(const port_bus *bus)
{
  port_bus_counters_t c;
  memset(&c, 0, sizeof c);
  if (bus) {
    const port_serial_counters_t *s = &bus->ser.counters;
    c.bytes_tx = s->bytes_tx;
    c.bytes_rx = s->bytes_rx;
    c.writes = s->writes;
    c.reads = s->reads;
    c.read_timeouts = s->read_timeouts;
    c.write_timeouts = s->write_timeouts;
    c.io_errors = s->io_errors;
  }
  return c;
}

void port_bus_describe(const port_bus *bus, char *out, size_t cap)
{
  if (bus && bus->sim) {
    if (out && cap > 0) {
      if (bus->ring) {
        snprintf(out, cap, "simulation link (Unix socket %s, bytes in a shared-memory ring, spin %lld us; no tty, rate "
                 "not applicable)", bus->sim_path, (long long)(bus->spin_ns / 1000));
      } else {
        snprintf(out, cap, "simulation link (Unix socket %s, bytes on the socket; no tty, rate not applicable)",
                 bus->sim_path);
      }
    }
  } else if (bus) {
    port_serial_describe(&bus->ser, out, cap);
  } else if (out && cap > 0) {
    snprintf(out, cap, "not open");
  }
}

bool port_bus_latency_warning(const port_bus *bus)
{
  return bus && !bus->sim && !bus->ser.info.is_pty && !bus->ser.info.low_latency;
}

port_status_t port_bus_set_sim_spin_ns(port_bus *bus, int64_t ns)
{
  if (!bus || !bus->in_use || !bus->sim || ns < 0 || ns > PORT_SIMRING_SPIN_NS_MAX) {
    return PORT_ERR_ARG;
  }
  bus->spin_ns = ns;
  return PORT_OK;
}
