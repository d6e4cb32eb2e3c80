/* Linux port: telemetry hand-off from the cycle thread to a publisher thread.
 *
 * A lock-free single-producer single-consumer ring of fixed-size records in a
 * buffer the caller provides (allocated once at start-up): the cycle copies one
 * record in and never waits; if the ring is full the record is dropped and
 * counted. A non-real-time thread pops records and hands each to a callback
 * (which encodes and publishes LCM), polling at about the cycle rate.
 */
#ifndef JACO_PORT_TELEM_H
#define JACO_PORT_TELEM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <pthread.h>
#include "jaco/port/status.h"

/* The same lock-free atomics seen from C and from C++ (tests): identical size
 * and alignment on GCC and Clang. */
#ifdef __cplusplus
#include <atomic>
#define PORT_ATOMIC(T) std::atomic<T>
extern "C" {
#else
#include <stdatomic.h>
#define PORT_ATOMIC(T) _Atomic T
#endif

typedef struct {
  uint8_t *slots;          /* capacity * record_size bytes */
  size_t record_size;
  size_t capacity;         /* power of two */
  PORT_ATOMIC(size_t) head;     /* next slot to write; written by the producer only */
  PORT_ATOMIC(size_t) tail;     /* next slot to read; written by the consumer only */
  PORT_ATOMIC(uint64_t) pushed;
  PORT_ATOMIC(uint64_t) dropped;
} port_ring_t;

/* buf must hold capacity * record_size bytes; capacity a power of two >= 2. */
port_status_t port_ring_init(port_ring_t *r, void *buf, size_t record_size, size_t capacity);

/* Producer: copies one record in. False (and dropped += 1) if full. Wait-free. */
bool port_ring_push(port_ring_t *r, const void *rec);

/* Consumer: copies the oldest record out. False if empty. Wait-free. */
bool port_ring_pop(port_ring_t *r, void *rec);

/* Records dropped so far (either thread). */
uint64_t port_ring_dropped(const port_ring_t *r);

/* Called on the publisher thread for every record, in order. Returns 0 on
 * success; a non-zero return counts as a publish failure. */
typedef int (*port_telem_sink_fn)(void *ctx, const void *rec);

typedef struct {
  port_ring_t *ring;
  port_telem_sink_fn sink;
  void *sink_ctx;
  void *scratch;            /* one record, owned by the publisher thread */
  long poll_period_ns;      /* sleep when the ring is empty (cycle period) */
  pthread_t thread;
  bool started;
  PORT_ATOMIC(bool) stop;
  PORT_ATOMIC(uint64_t) published;
  PORT_ATOMIC(uint64_t) publish_failures;
} port_telem_t;

/* Starts the publisher thread (SCHED_OTHER, whatever the caller runs at).
 * scratch holds one record. */
port_status_t port_telem_start(port_telem_t *t, port_ring_t *ring, port_telem_sink_fn sink,
                               void *sink_ctx, void *scratch, long poll_period_ns);

/* Drains what is left in the ring, then joins the thread. */
void port_telem_stop(port_telem_t *t);

#ifdef __cplusplus
}
#endif
#endif
