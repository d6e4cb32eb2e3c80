/* Port contract: the operator bus (CAN), docs/can-profile.md.
 *
 * The port owns the CAN controller and a thread (Linux: a SCHED_OTHER thread on a
 * raw SocketCAN socket) that receives frames into a fixed single-producer ring and
 * sends the frames the cycle queued in another. The cycle only copies frames in and
 * out of those rings: no system call, no lock, no wait. Receive filters admit the
 * profile's identifiers only; the controller's error reports (Linux: error frames,
 * CAN_RAW_ERR_FILTER) become the bus state. */
#ifndef JACO_PORT_OPBUS_H
#define JACO_PORT_OPBUS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct port_can_frame {
  uint32_t id;      /* 11-bit identifier, no flags */
  uint8_t len;      /* 0..8 */
  uint8_t data[8];
  int64_t t_ns;     /* received: port clock when the port read it; sent: ignored */
} port_can_frame;

/* The port's CAN controller (values as jc_op_bus_state). */
typedef enum port_can_state {
  PORT_CAN_ACTIVE = 0,
  PORT_CAN_WARNING = 1,
  PORT_CAN_PASSIVE = 2,
  PORT_CAN_BUS_OFF = 3
} port_can_state;

typedef struct port_opbus_counters {
  uint64_t rx_frames;      /* profile frames received */
  uint64_t rx_dropped;     /* received while the receive ring was full */
  uint64_t tx_frames;      /* frames written to the bus */
  uint64_t tx_dropped;     /* queued while the send ring was full */
  uint64_t tx_errors;      /* writes the bus refused (ENOBUFS, ENETDOWN...) */
  uint64_t error_frames;   /* error reports of the controller */
  uint64_t bus_off;        /* entries into bus-off */
  uint64_t log_errors;     /* lines the candump log could not write */
} port_opbus_counters;

typedef struct port_opbus port_opbus;

typedef struct port_opbus_config {
  const char *interface;    /* "vcan0", "can0" */
  const uint32_t *rx_ids;   /* identifiers admitted (exact match), 1..16 */
  size_t n_rx_ids;
  const char *log_path;     /* candump -l format log of every frame in and out; NULL: none.
                               Opened (and checked) by port_opbus_open */
} port_opbus_config;

/* Opens the interface, sets the filters, starts the thread. On failure *b is NULL
 * and why names the cause (no such interface, no AF_CAN in the kernel, log path).
 * Start-up thread, before the real-time set-up. */
port_status_t port_opbus_open(port_opbus **b, const port_opbus_config *cfg, char *why, size_t why_len);

/* Copies up to max received frames out, oldest first; returns how many. Cycle
 * thread (the only consumer); wait-free, no system call. */
size_t port_opbus_receive(port_opbus *b, port_can_frame *out, size_t max);

/* Queues one frame for the thread to send. False (and one more tx_dropped) if the
 * send ring is full. Cycle thread (the only producer); wait-free, no system call. */
bool port_opbus_send(port_opbus *b, const port_can_frame *f);

/* The controller's state as the last error report left it, and when it changed (port
 * clock; 0 before any report). Any thread; never blocks. */
port_can_state port_opbus_state(const port_opbus *b, int64_t *changed_t_ns);

/* Counters so far. Any thread; never blocks. */
port_opbus_counters port_opbus_counters_get(const port_opbus *b);

/* Sends what is queued, stops the thread, closes the socket and the log. NULL is
 * ignored. Start-up thread, after the cycle has ended. */
void port_opbus_close(port_opbus *b);

#ifdef __cplusplus
}
#endif
#endif
