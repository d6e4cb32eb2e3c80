/* Port self-test on a Cortex-M under QEMU: the contract's clock never goes
 * back, advances at the rate of QEMU's own clock (semihosting SYS_ELAPSED,
 * asked only here: a debugger trap, no clock for a firmware), waits for
 * absolute deadlines; the other services refuse what they must (names, a stop
 * input without its link). jaco-port-uart-selftest.elf exercises them. Prints
 * through port_status_print (semihosting); exit code 0 when every check held.
 * tests/cross also times the run against the host's clock. */
#include <stdint.h>

#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"
#include "selftest_semihost.h"

/* The wait the host times: long enough to dwarf QEMU's start-up. */
#define SELFTEST_WAIT_NS 1000000000LL

static int g_failures;

static void check(int ok, const char *what)
{
  if (!ok) {
    g_failures++;
    port_status_print("port FAIL %s\n", what);
  }
}

static int sink(void *ctx, const void *rec)
{
  (void)ctx;
  (void)rec;
  return 0;
}

int main(void)
{
  check(port_clock_init() == PORT_OK, "clock init");
  check(port_clock_init() == PORT_OK, "clock init twice");

  /* Monotonic over reads that cross many counter steps. */
  const int64_t t0 = port_clock_now_ns();
  int64_t prev = t0;
  uint32_t backwards = 0, steps = 0;
  while (prev - t0 < 50000000LL) { /* 50 ms */
    int64_t t = port_clock_now_ns();
    if (t < prev) {
      backwards++;
    } else if (t > prev) {
      steps++;
    }
    prev = t;
  }
  check(backwards == 0u, "clock never goes back");
  check(steps > 1000u, "clock advances in small steps");

  /* An absolute wait, against QEMU's clock, then one in the past. */
  const int64_t h0 = selftest_host_elapsed_ns();
  const int64_t w0 = port_clock_now_ns();
  check(port_clock_sleep_until_ns(w0 + SELFTEST_WAIT_NS) == PORT_OK, "sleep until");
  const int64_t w1 = port_clock_now_ns();
  const int64_t h1 = selftest_host_elapsed_ns();
  check(h0 >= 0 && h1 >= 0, "semihosting SYS_ELAPSED answers");
  check(w1 >= w0 + SELFTEST_WAIT_NS, "sleep reaches its deadline");
  check(port_clock_sleep_until_ns(w0) == PORT_OK, "sleep into the past");
  const jc_clock c = port_clock_seam();
  const int64_t s = c.now_ns(c.ctx);
  check(s >= w1, "the core's clock seam reads the same time base");

  /* The other services' refusals (no UART is connected in this run). */
  port_bus *bus = (port_bus *)&g_failures;
  char why[96];
  check(port_bus_open(&bus, "ttyS0", 1000000u, why, sizeof why) == PORT_ERR_OPEN && why[0] != '\0',
        "bus open refuses a name it does not know");
  check(bus == NULL, "no bus handle");
  check(port_bus_open(&bus, "uart7", 1000000u, why, sizeof why) == PORT_ERR_OPEN, "bus open refuses a UART the board lacks");
  /* 1 bit/s: beyond every board's divider. */
  check(port_bus_open(&bus, "bus", 1u, why, sizeof why) == PORT_ERR_BAUD, "bus open refuses a rate the divider cannot reach");
  port_bus_link link = {NULL, 1000000, 0, 0, PORT_OK};
  jc_bus seam = port_bus_seam(&link);
  const uint8_t b[2] = {1, 2};
  check(seam.write(seam.ctx, b, sizeof b) < 0 && link.write_errors == 1u, "bus seam fails without a bus");
  port_telem *t = (port_telem *)&g_failures;
  uint8_t ring[64], scratch[8];
  port_telem_config_t tc = {ring, 8, 6, sink, NULL, scratch, 2000000};
  check(port_telem_start(&t, &tc) == PORT_ERR_ARG && t == NULL, "telem start refuses a ring of 6");
  check(port_stop_install() == PORT_ERR_CLOSED, "stop install needs the telemetry link");
  check(port_stop_requested() == 0 && port_stop_count() == 0, "no stop request");

  port_status_print("port clock waited_ns %lld qemu_ns %lld backwards %lu steps %lu\n", (long long)(w1 - w0),
                    (long long)(h1 - h0), (unsigned long)backwards, (unsigned long)steps);
  port_status_print("port %s (%d failures)\n", g_failures == 0 ? "ok" : "FAILED", g_failures);
  return g_failures == 0 ? 0 : 1;
}
