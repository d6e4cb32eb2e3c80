/* The services the Cortex-M port does not implement yet (see
 * port_cortex_m.h): every entry says so with PORT_ERR_NOT_SUPPORTED, or
 * reads the neutral value, and does nothing else. */
#include <stddef.h>
#include <string.h>

#include "jaco/port/bus.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"

/* Copies text into out[cap], always terminated. */
static void put_text(char *out, size_t cap, const char *text)
{
  if (!out || cap == 0) {
    return;
  }
  size_t n = strlen(text);
  if (n > cap - 1u) {
    n = cap - 1u;
  }
  memcpy(out, text, n);
  out[n] = '\0';
}

port_status_t port_bus_open(port_bus **bus, const char *name, uint32_t baud_bps, char *why,
                            size_t why_cap)
{
  (void)name;
  (void)baud_bps;
  put_text(why, why_cap, "no UART driver in this port yet");
  if (!bus) {
    return PORT_ERR_ARG;
  }
  *bus = NULL;
  return PORT_ERR_NOT_SUPPORTED;
}

/* No bus can be open: every call is the not-open case of the contract. */
void port_bus_close(port_bus *bus) { (void)bus; }

port_status_t port_bus_flush_input(port_bus *bus)
{
  (void)bus;
  return PORT_ERR_ARG;
}

port_status_t port_bus_write_until(port_bus *bus, const uint8_t *buf, size_t n, int64_t deadline_ns,
                                   size_t *written)
{
  (void)bus;
  (void)buf;
  (void)n;
  (void)deadline_ns;
  if (written) {
    *written = 0;
  }
  return PORT_ERR_ARG;
}

port_status_t port_bus_read_until(port_bus *bus, uint8_t *buf, size_t cap, size_t min,
                                  int64_t deadline_ns, size_t *got)
{
  (void)bus;
  (void)buf;
  (void)cap;
  (void)min;
  (void)deadline_ns;
  if (got) {
    *got = 0;
  }
  return PORT_ERR_ARG;
}

port_bus_counters_t port_bus_counters(const port_bus *bus)
{
  (void)bus;
  port_bus_counters_t c;
  memset(&c, 0, sizeof c);
  return c;
}

void port_bus_describe(const port_bus *bus, char *out, size_t cap)
{
  (void)bus;
  put_text(out, cap, "not open");
}

bool port_bus_latency_warning(const port_bus *bus)
{
  (void)bus;
  return false;
}

port_status_t port_telem_start(port_telem **t, const port_telem_config_t *cfg)
{
  (void)cfg;
  if (!t) {
    return PORT_ERR_ARG;
  }
  *t = NULL;
  return PORT_ERR_NOT_SUPPORTED;
}

bool port_telem_push(port_telem *t, const void *rec)
{
  (void)t;
  (void)rec;
  return false;
}

uint64_t port_telem_dropped(const port_telem *t)
{
  (void)t;
  return 0u;
}

uint64_t port_telem_published(const port_telem *t)
{
  (void)t;
  return 0u;
}

uint64_t port_telem_publish_failures(const port_telem *t)
{
  (void)t;
  return 0u;
}

void port_telem_stop(port_telem *t) { (void)t; }

port_status_t port_stop_install(void) { return PORT_ERR_NOT_SUPPORTED; }

int port_stop_requested(void) { return 0; }

int port_stop_count(void) { return 0; }
