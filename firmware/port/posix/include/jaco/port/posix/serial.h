/* Linux port, private: the serial line behind port_bus (jaco/port/bus.h).
 * Posix-only: it speaks in file descriptors and errno. Code that should run
 * on every port uses the contract's port_bus_*; this header is for the Linux
 * port itself and for tests of what it does to the device.
 *
 * The RS-485 dongle (or hostsim's pty) as a raw byte stream.
 * Opened non-blocking, raw (no echo, no line discipline, no flow control,
 * 8N1), exclusive (TIOCEXCL). The rate goes through termios2/BOTHER so any
 * integer rate the UART can reach is possible (RS-485 masters often run at
 * 1-3 Mbit/s, which B* constants do not cover); where BOTHER is rejected
 * (a pty) the port falls back to the nearest standard constant or, on a pty,
 * records that the rate is not applicable. FTDI adapters get ASYNC_LOW_LATENCY
 * (TIOCSSERIAL), and the driver's latency_timer is read back from sysfs: its
 * 16 ms default would swallow a 2 ms cycle (config/udev/99-jaco-ftdi.rules).
 * Every step is reported in port_serial_info_t: nothing is silently ignored.
 */
#ifndef JACO_PORT_POSIX_SERIAL_H
#define JACO_PORT_POSIX_SERIAL_H

#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What open found and did, for the start-up report. */
typedef struct {
  bool is_pty;                /* Unix98 pty slave (hostsim): rates do not apply */
  bool baud_bother;           /* the rate was set through termios2/BOTHER */
  bool baud_standard;         /* the rate was set through a standard B* constant */
  uint32_t baud_actual;       /* rate read back from the driver (0: unknown / pty) */
  bool low_latency;           /* ASYNC_LOW_LATENCY is set */
  int low_latency_errno;      /* why it could not be set (0: it was) */
  int latency_timer_ms;       /* FTDI sysfs latency_timer, -1 where there is none */
} port_serial_info_t;

/* Counters of one open port, never reset while it is open. */
typedef struct {
  uint64_t bytes_tx;
  uint64_t bytes_rx;
  uint64_t writes;
  uint64_t reads;
  uint64_t read_timeouts;     /* port_serial_read_until returned with fewer bytes than asked */
  uint64_t write_timeouts;
  uint64_t io_errors;
} port_serial_counters_t;

typedef struct {
  int fd;                     /* -1 when closed */
  port_serial_info_t info;
  port_serial_counters_t counters;
  int last_errno;             /* errno of the last failing call */
} port_serial_t;

/* Opens path at baud (bits/s, > 0) and reports into s->info. On failure s->fd
 * stays -1, s->last_errno says why, and nothing was written to the line. */
port_status_t port_serial_open(port_serial_t *s, const char *path, uint32_t baud);

/* Changes the rate of an open port (same rules as port_serial_open: BOTHER,
 * read back within 2 %) and discards what arrived at the old rate. For a
 * listener that tries candidate rates (rs485-sniff --baud auto) without
 * re-opening, which would drop the exclusive lock and toggle modem lines.
 * Nothing is written to the line. */
port_status_t port_serial_set_baud(port_serial_t *s, uint32_t baud);

/* Closes the port (drains nothing: the caller has finished its stop sequence). */
void port_serial_close(port_serial_t *s);

/* Discards bytes received but not read (stale replies before start-up). */
port_status_t port_serial_flush_input(port_serial_t *s);

/* Writes all n bytes, waiting for room until the absolute deadline_ns
 * (port_clock_now_ns, CLOCK_MONOTONIC). PORT_ERR_TIMEOUT if the line could not take them in time
 * (*written says how many went out). */
port_status_t port_serial_write_until(port_serial_t *s, const uint8_t *buf, size_t n,
                                      int64_t deadline_ns, size_t *written);

/* Reads up to cap bytes, returning as soon as at least min bytes arrived or
 * the absolute deadline_ns passed (ppoll on the remaining CLOCK_MONOTONIC
 * time). *got is the number read; PORT_ERR_TIMEOUT when *got < min at the
 * deadline (not an error of the line: the caller counts missing replies). */
port_status_t port_serial_read_until(port_serial_t *s, uint8_t *buf, size_t cap, size_t min,
                                     int64_t deadline_ns, size_t *got);

/* One line describing s->info, e.g. for the start-up log. */
void port_serial_describe(const port_serial_t *s, char *out, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
