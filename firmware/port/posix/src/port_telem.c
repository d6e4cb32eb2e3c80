/* The contract's telemetry out on Linux: the SPSC ring (port_ring.c) and a
 * SCHED_OTHER publisher thread that drains it into the sink. */
#define _GNU_SOURCE
#include "jaco/port/telem.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#include "jaco/port/posix/ring.h"
#include "jaco/port/posix/thread.h"

/* Channels in one process: jaco-fw needs one; tests start a few in turn. */
#define PORT_TELEM_MAX 4

struct port_telem {
  port_ring_t ring;
  port_telem_sink_fn sink;
  void *sink_ctx;
  void *scratch;            /* one record, owned by the publisher thread */
  long poll_period_ns;      /* sleep when the ring is empty (cycle period) */
  pthread_t thread;
  bool started;
  atomic_bool stop;
  _Atomic uint64_t published;
  _Atomic uint64_t publish_failures;
};

/* Taken and released by the start-up thread only (start, stop). */
static struct port_telem g_pool[PORT_TELEM_MAX];

static void drain(struct port_telem *t)
{
  while (port_ring_pop(&t->ring, t->scratch)) {
    if (t->sink(t->sink_ctx, t->scratch) == 0) {
      atomic_fetch_add_explicit(&t->published, 1, memory_order_relaxed);
    } else {
      atomic_fetch_add_explicit(&t->publish_failures, 1, memory_order_relaxed);
    }
  }
}

static void *publisher_main(void *arg)
{
  struct port_telem *t = (struct port_telem *)arg;
  struct timespec ts = {0, t->poll_period_ns};
  while (!atomic_load_explicit(&t->stop, memory_order_acquire)) {
    drain(t);
    nanosleep(&ts, NULL);
  }
  drain(t);
  return NULL;
}

static struct port_telem *take_slot(void)
{
  /* A free slot: never started, or stopped (its counters are then lost). */
  for (size_t i = 0; i < PORT_TELEM_MAX; i++) {
    if (!g_pool[i].started) {
      return &g_pool[i];
    }
  }
  return NULL;
}

port_status_t port_telem_start(port_telem **out, const port_telem_config_t *cfg)
{
  if (out) {
    *out = NULL;
  }
  if (!out || !cfg || !cfg->sink || !cfg->scratch || cfg->poll_period_ns <= 0 ||
      cfg->poll_period_ns >= 1000000000L) {
    return PORT_ERR_ARG;
  }
  struct port_telem *t = take_slot();
  if (!t) {
    return PORT_ERR_BUSY;
  }
  memset(t, 0, sizeof *t);
  port_status_t st = port_ring_init(&t->ring, cfg->ring_buf, cfg->record_size, cfg->capacity);
  if (st != PORT_OK) {
    return st;
  }
  t->sink = cfg->sink;
  t->sink_ctx = cfg->sink_ctx;
  t->scratch = cfg->scratch;
  t->poll_period_ns = (long)cfg->poll_period_ns;
  atomic_init(&t->stop, false);
  atomic_init(&t->published, 0);
  atomic_init(&t->publish_failures, 0);
  int e = port_thread_start_background(&t->thread, publisher_main, t);
  if (e != 0) {
    return PORT_ERR_THREAD;
  }
  t->started = true;
  *out = t;
  return PORT_OK;
}

bool port_telem_push(port_telem *t, const void *rec)
{
  return port_ring_push(&t->ring, rec);
}

uint64_t port_telem_dropped(const port_telem *t)
{
  return t ? port_ring_dropped(&t->ring) : 0u;
}

uint64_t port_telem_published(const port_telem *t)
{
  return t ? atomic_load_explicit(&((struct port_telem *)t)->published, memory_order_relaxed) : 0u;
}

uint64_t port_telem_publish_failures(const port_telem *t)
{
  return t ? atomic_load_explicit(&((struct port_telem *)t)->publish_failures, memory_order_relaxed) : 0u;
}

void port_telem_stop(port_telem *t)
{
  if (!t || !t->started) {
    return;
  }
  atomic_store_explicit(&t->stop, true, memory_order_release);
  pthread_join(t->thread, NULL);
  t->started = false;
}
