/* Port contract: telemetry out, from the cycle thread to a publisher.
 *
 * The cycle copies one fixed-size record into a ring the caller provides
 * (allocated once at start-up) and never waits; if the ring is full the record
 * is dropped and counted. A publisher outside the cycle (Linux: a SCHED_OTHER
 * thread polling at about the cycle rate) pops the records in order and hands
 * each to the sink, which encodes and sends it (LCM on Linux). A telemetry
 * channel is an opaque handle into a fixed pool the port owns. */
#ifndef JACO_PORT_TELEM_H
#define JACO_PORT_TELEM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct port_telem port_telem;

/* Called on the publisher for every record, in order. Returns 0 on success; a
 * non-zero return counts as a publish failure. May block (it is not the
 * cycle). */
typedef int (*port_telem_sink_fn)(void *ctx, const void *rec);

typedef struct {
  void *ring_buf;           /* capacity * record_size bytes, outlives the channel */
  size_t record_size;       /* bytes, > 0 */
  size_t capacity;          /* records, a power of two >= 2 */
  port_telem_sink_fn sink;
  void *sink_ctx;
  void *scratch;            /* one record, owned by the publisher */
  int64_t poll_period_ns;   /* publisher's wait when the ring is empty, in (0, 1 s) */
} port_telem_config_t;

/* Starts a channel and its publisher. On failure *t is NULL. Start-up thread,
 * before real-time set-up (so the publisher does not inherit it). */
port_status_t port_telem_start(port_telem **t, const port_telem_config_t *cfg);

/* Copies one record in. False (and one more drop) if the ring is full.
 * Cycle thread (the only producer); wait-free, no system call. */
bool port_telem_push(port_telem *t, const void *rec);

/* Records dropped so far. Any thread; never blocks. */
uint64_t port_telem_dropped(const port_telem *t);

/* Records the sink accepted, and the ones it failed. Any thread; never
 * blocks; final once port_telem_stop returned. */
uint64_t port_telem_published(const port_telem *t);
uint64_t port_telem_publish_failures(const port_telem *t);

/* Hands what is left in the ring to the sink, then ends the publisher. The
 * counters stay readable until a later port_telem_start reuses the slot. NULL
 * is ignored. Start-up thread, after the cycle has ended; blocks until drained. */
void port_telem_stop(port_telem *t);

#ifdef __cplusplus
}
#endif
#endif
