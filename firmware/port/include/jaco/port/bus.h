/* Port contract: the RS-485 bus as a raw byte stream, and the core's jc_bus
 * seam over it.
 *
 * A bus is an opaque handle into a fixed pool the port owns (no allocation):
 * on Linux a serial device or hostsim's pty, raw 8N1, or, for a name
 * "sim:PATH", the simulation link to jaco-hostsim --link sim:PATH (a Unix
 * socket, same bytes, no tty: jaco/port/posix/simlink.h); on an MCU a UART. All
 * deadlines are absolute times of port_clock_now_ns. One thread uses a bus at
 * a time: the start-up thread opens it, the cycle thread exchanges on it, the
 * start-up thread closes it after the cycle has ended. */
#ifndef JACO_PORT_BUS_H
#define JACO_PORT_BUS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/actuator.h"
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct port_bus port_bus;

/* Counters of one open bus, never reset while it is open. */
typedef struct {
  uint64_t bytes_tx;
  uint64_t bytes_rx;
  uint64_t writes;
  uint64_t reads;
  uint64_t read_timeouts;     /* port_bus_read_until returned with fewer bytes than asked */
  uint64_t write_timeouts;
  uint64_t io_errors;
} port_bus_counters_t;

/* Opens the bus named name (Linux: a device path) at baud_bps (bits/s, > 0)
 * and stores the handle in *bus. On failure *bus is NULL, nothing was written
 * to the line, and why (if not NULL) holds the system's reason as one line of
 * text. Start-up thread; may block briefly and touch the file system. */
port_status_t port_bus_open(port_bus **bus, const char *name, uint32_t baud_bps, char *why,
                            size_t why_cap);

/* Closes the bus and returns its slot to the pool (drains nothing: the caller
 * has finished its stop sequence). NULL is ignored. Start-up thread. */
void port_bus_close(port_bus *bus);

/* Discards bytes received but not read (stale replies before start-up).
 * Never blocks. */
port_status_t port_bus_flush_input(port_bus *bus);

/* Writes all n bytes, waiting for room until deadline_ns. PORT_ERR_TIMEOUT if
 * the line could not take them in time (*written, if not NULL, says how many
 * went out). Cycle thread; blocks up to the deadline. */
port_status_t port_bus_write_until(port_bus *bus, const uint8_t *buf, size_t n, int64_t deadline_ns,
                                   size_t *written);

/* Reads up to cap bytes, returning as soon as at least min bytes arrived or
 * deadline_ns passed; a deadline in the past still collects what is already
 * there. *got is the number read; PORT_ERR_TIMEOUT when *got < min at the
 * deadline (not an error of the line: the caller counts missing replies).
 * Cycle thread; blocks up to the deadline. */
port_status_t port_bus_read_until(port_bus *bus, uint8_t *buf, size_t cap, size_t min,
                                  int64_t deadline_ns, size_t *got);

/* A copy of the counters. Any thread that owns the bus; never blocks. */
port_bus_counters_t port_bus_counters(const port_bus *bus);

/* One line describing what open found and did (rate, latency settings), for
 * the start-up log. Start-up thread. */
void port_bus_describe(const port_bus *bus, char *out, size_t cap);

/* True when the line may hold received bytes back for longer than a cycle
 * (Linux: a UART without low-latency mode, whose adapter flushes every 16 ms);
 * false on a line without that buffering (a pty, an MCU UART). */
bool port_bus_latency_warning(const port_bus *bus);

/* The bus as the core sees it: port_bus_seam() fills a jc_bus whose write
 * finishes within write_timeout_ns of the call and whose read returns as soon
 * as one byte is there. Errors are counted here (the core only sees < 0). */
typedef struct port_bus_link {
  port_bus *bus;              /* NULL until opened: the seam then fails every call */
  int64_t write_timeout_ns;   /* > 0 */
  uint64_t write_errors;
  uint64_t read_errors;
  port_status_t last_error;
} port_bus_link;

/* link must outlive the returned seam; link->bus may be set after the call. */
jc_bus port_bus_seam(port_bus_link *link);

#ifdef __cplusplus
}
#endif
#endif
