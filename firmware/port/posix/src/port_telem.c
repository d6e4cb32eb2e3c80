#define _GNU_SOURCE
#include "jaco/port/telem.h"

#include <sched.h>
#include <string.h>
#include <time.h>

static bool is_pow2(size_t n)
{
  return n >= 2u && (n & (n - 1u)) == 0u;
}

port_status_t port_ring_init(port_ring_t *r, void *buf, size_t record_size, size_t capacity)
{
  if (!r || !buf || record_size == 0 || !is_pow2(capacity)) {
    return PORT_ERR_ARG;
  }
  r->slots = (uint8_t *)buf;
  r->record_size = record_size;
  r->capacity = capacity;
  atomic_init(&r->head, 0);
  atomic_init(&r->tail, 0);
  atomic_init(&r->pushed, 0);
  atomic_init(&r->dropped, 0);
  return PORT_OK;
}

bool port_ring_push(port_ring_t *r, const void *rec)
{
  size_t head = atomic_load_explicit(&r->head, memory_order_relaxed);
  size_t tail = atomic_load_explicit(&r->tail, memory_order_acquire);
  if (head - tail >= r->capacity) {
    atomic_fetch_add_explicit(&r->dropped, 1, memory_order_relaxed);
    return false;
  }
  memcpy(r->slots + (head & (r->capacity - 1u)) * r->record_size, rec, r->record_size);
  /* Release: the consumer sees the record bytes before the new head. */
  atomic_store_explicit(&r->head, head + 1u, memory_order_release);
  atomic_fetch_add_explicit(&r->pushed, 1, memory_order_relaxed);
  return true;
}

bool port_ring_pop(port_ring_t *r, void *rec)
{
  size_t tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
  size_t head = atomic_load_explicit(&r->head, memory_order_acquire);
  if (head == tail) {
    return false;
  }
  memcpy(rec, r->slots + (tail & (r->capacity - 1u)) * r->record_size, r->record_size);
  /* Release: the producer reuses the slot only after the copy is done. */
  atomic_store_explicit(&r->tail, tail + 1u, memory_order_release);
  return true;
}

uint64_t port_ring_dropped(const port_ring_t *r)
{
  return atomic_load_explicit(&((port_ring_t *)r)->dropped, memory_order_relaxed);
}

static void drain(port_telem_t *t)
{
  while (port_ring_pop(t->ring, t->scratch)) {
    if (t->sink(t->sink_ctx, t->scratch) == 0) {
      atomic_fetch_add_explicit(&t->published, 1, memory_order_relaxed);
    } else {
      atomic_fetch_add_explicit(&t->publish_failures, 1, memory_order_relaxed);
    }
  }
}

static void *publisher_main(void *arg)
{
  port_telem_t *t = (port_telem_t *)arg;
  struct timespec ts = {0, t->poll_period_ns};
  while (!atomic_load_explicit(&t->stop, memory_order_acquire)) {
    drain(t);
    nanosleep(&ts, NULL);
  }
  drain(t);
  return NULL;
}

port_status_t port_telem_start(port_telem_t *t, port_ring_t *ring, port_telem_sink_fn sink,
                               void *sink_ctx, void *scratch, long poll_period_ns)
{
  if (!t || !ring || !sink || !scratch || poll_period_ns <= 0 || poll_period_ns >= 1000000000L) {
    return PORT_ERR_ARG;
  }
  memset(t, 0, sizeof *t);
  t->ring = ring;
  t->sink = sink;
  t->sink_ctx = sink_ctx;
  t->scratch = scratch;
  t->poll_period_ns = poll_period_ns;
  atomic_init(&t->stop, false);
  atomic_init(&t->published, 0);
  atomic_init(&t->publish_failures, 0);
  /* Explicit SCHED_OTHER: whatever the creating thread runs at, the
   * publisher must never compete with the cycle. */
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
  struct sched_param sp;
  memset(&sp, 0, sizeof sp);
  pthread_attr_setschedparam(&attr, &sp);
  /* A small stack: under mlockall every byte of it stays resident. */
  pthread_attr_setstacksize(&attr, 256u * 1024u);
  int e = pthread_create(&t->thread, &attr, publisher_main, t);
  pthread_attr_destroy(&attr);
  if (e != 0) {
    return PORT_ERR_THREAD;
  }
  t->started = true;
  return PORT_OK;
}

void port_telem_stop(port_telem_t *t)
{
  if (!t || !t->started) {
    return;
  }
  atomic_store_explicit(&t->stop, true, memory_order_release);
  pthread_join(t->thread, NULL);
  t->started = false;
}
