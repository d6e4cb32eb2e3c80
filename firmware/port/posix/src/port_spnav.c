/* A space mouse through spacenavd on a background thread (jaco/port/posix/spnav.h). */
#define _GNU_SOURCE
#include "jaco/port/posix/spnav.h"

#include <errno.h>
#include <poll.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <time.h>

#include <spnav.h>

#include "jaco/port/clock.h"
#include "jaco/port/posix/thread.h"

/* The cycle reads these without a lock: they must be plain loads. */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "atomic int must be lock-free");
_Static_assert(ATOMIC_LLONG_LOCK_FREE == 2, "atomic long long must be lock-free");

#define SPNAV_READ_RETRIES 8
#define SPNAV_POLL_MS 100         /* how often the thread looks at its stop flag and the age */
#define SPNAV_RETRY_DEFAULT_NS 500000000LL

/* The published sample as atomics (a seqlock: seq odd while the writer is inside). */
typedef struct spnav_slot {
  atomic_uint seq;
  atomic_int axis[PORT_SPNAV_NAXES];
  atomic_uint presses[PORT_SPNAV_NBUTTONS];
  atomic_uint buttons;
  atomic_llong t_ns;
  atomic_bool connected;
} spnav_slot;

/* Counters the thread writes and anyone reads. */
typedef struct spnav_atomic_counters {
  atomic_ullong motion, press, release, ignored, connects, disconnects, record_errors, stalls;
} spnav_atomic_counters;

struct port_spnav {
  port_spnav_config cfg;
  pthread_t thread;
  bool thread_started;
  atomic_bool stop;
  spnav_slot slot;
  spnav_atomic_counters n;
  atomic_ullong read_misses;
  /* Thread-only state. */
  port_spnav_sample cur;
  FILE *rec;
  bool rec_t0_set;
  int64_t rec_t0_ns;
  bool stalled;                /* the current hold has aged past the limit */
  bool warned;                 /* the warning was printed (once per run) */
  int fd;
};

static void publish(port_spnav *s)
{
  spnav_slot *w = &s->slot;
  const unsigned q = atomic_load_explicit(&w->seq, memory_order_relaxed);
  atomic_store_explicit(&w->seq, q + 1u, memory_order_relaxed);
  atomic_thread_fence(memory_order_release);
  for (unsigned i = 0; i < PORT_SPNAV_NAXES; i++)
    atomic_store_explicit(&w->axis[i], s->cur.axis[i], memory_order_relaxed);
  for (unsigned b = 0; b < PORT_SPNAV_NBUTTONS; b++)
    atomic_store_explicit(&w->presses[b], s->cur.presses[b], memory_order_relaxed);
  atomic_store_explicit(&w->buttons, s->cur.buttons, memory_order_relaxed);
  atomic_store_explicit(&w->t_ns, (long long)s->cur.t_ns, memory_order_relaxed);
  atomic_store_explicit(&w->connected, s->cur.connected, memory_order_relaxed);
  atomic_store_explicit(&w->seq, q + 2u, memory_order_release);
}

bool port_spnav_read(port_spnav *s, port_spnav_sample *out)
{
  spnav_slot *w = &s->slot;
  for (int attempt = 0; attempt < SPNAV_READ_RETRIES; attempt++) {
    const unsigned q0 = atomic_load_explicit(&w->seq, memory_order_acquire);
    if (q0 & 1u) continue;
    port_spnav_sample t;
    for (unsigned i = 0; i < PORT_SPNAV_NAXES; i++)
      t.axis[i] = (int32_t)atomic_load_explicit(&w->axis[i], memory_order_relaxed);
    for (unsigned b = 0; b < PORT_SPNAV_NBUTTONS; b++)
      t.presses[b] = (uint32_t)atomic_load_explicit(&w->presses[b], memory_order_relaxed);
    t.buttons = (uint32_t)atomic_load_explicit(&w->buttons, memory_order_relaxed);
    t.t_ns = (int64_t)atomic_load_explicit(&w->t_ns, memory_order_relaxed);
    t.connected = atomic_load_explicit(&w->connected, memory_order_relaxed);
    atomic_thread_fence(memory_order_acquire);
    if (atomic_load_explicit(&w->seq, memory_order_relaxed) == q0) {
      *out = t;
      return true;
    }
  }
  atomic_fetch_add_explicit(&s->read_misses, 1u, memory_order_relaxed);
  return false;
}

uint64_t port_spnav_read_misses(const port_spnav *s)
{
  return (uint64_t)atomic_load_explicit(&((port_spnav *)s)->read_misses, memory_order_relaxed);
}

port_spnav_counters port_spnav_counters_get(const port_spnav *cs)
{
  port_spnav *s = (port_spnav *)cs;
  port_spnav_counters c;
  c.motion = atomic_load(&s->n.motion);
  c.press = atomic_load(&s->n.press);
  c.release = atomic_load(&s->n.release);
  c.ignored = atomic_load(&s->n.ignored);
  c.connects = atomic_load(&s->n.connects);
  c.disconnects = atomic_load(&s->n.disconnects);
  c.record_errors = atomic_load(&s->n.record_errors);
  c.stalls = atomic_load(&s->n.stalls);
  return c;
}

/* ------------------------------------------------------------------ the thread */

static void record(port_spnav *s, int64_t now, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static void record(port_spnav *s, int64_t now, const char *fmt, ...)
{
  if (!s->rec) return;
  if (!s->rec_t0_set) {
    s->rec_t0_set = true;
    s->rec_t0_ns = now;
  }
  va_list ap;
  va_start(ap, fmt);
  int ok = fprintf(s->rec, "%.6f ", (double)(now - s->rec_t0_ns) * 1e-9) > 0;
  ok = vfprintf(s->rec, fmt, ap) > 0 && ok;
  va_end(ap);
  /* Flushed per event (a few tens a second): a crash keeps the session up to it. */
  ok = fflush(s->rec) == 0 && ok;
  if (!ok) atomic_fetch_add(&s->n.record_errors, 1u);
}

static void handle_event(port_spnav *s, const spnav_event *ev, int64_t now)
{
  if (ev->type == SPNAV_EVENT_MOTION) {
    const int v[PORT_SPNAV_NAXES] = {ev->motion.x, ev->motion.y, ev->motion.z,
                                     ev->motion.rx, ev->motion.ry, ev->motion.rz};
    for (unsigned i = 0; i < PORT_SPNAV_NAXES; i++) s->cur.axis[i] = (int32_t)v[i];
    s->cur.t_ns = now;
    atomic_fetch_add(&s->n.motion, 1u);
    s->stalled = false; /* a new event ends a stall */
    publish(s);
    record(s, now, "motion %d %d %d %d %d %d\n", v[0], v[1], v[2], v[3], v[4], v[5]);
    return;
  }
  if (ev->type == SPNAV_EVENT_BUTTON && ev->button.bnum >= 0 && ev->button.bnum < (int)PORT_SPNAV_NBUTTONS) {
    const unsigned b = (unsigned)ev->button.bnum;
    const uint32_t bit = 1u << b;
    if (ev->button.press) {
      s->cur.presses[b]++;
      s->cur.buttons |= bit;
      atomic_fetch_add(&s->n.press, 1u);
    } else {
      s->cur.buttons &= ~bit;
      atomic_fetch_add(&s->n.release, 1u);
    }
    s->cur.t_ns = now;
    publish(s);
    record(s, now, "%s %u\n", ev->button.press ? "press" : "release", b);
    return;
  }
  atomic_fetch_add(&s->n.ignored, 1u);
}

static void set_connected(port_spnav *s, bool connected, int64_t now)
{
  s->cur.connected = connected;
  memset(s->cur.axis, 0, sizeof s->cur.axis);
  s->cur.buttons = 0u; /* press counters stay: they only ever grow */
  s->cur.t_ns = now;
  publish(s);
}

static void disconnect(port_spnav *s, int64_t now)
{
  spnav_close();
  s->fd = -1;
  atomic_fetch_add(&s->n.disconnects, 1u);
  set_connected(s, false, now);
  port_status_print("jaco-fw: spacenavd went away: the teleoperation input reads zero, reconnecting\n");
}

/* Readable with no event: libspnav reports the daemon's hang-up as "no event". */
static bool peer_gone(int fd)
{
  char c;
  const ssize_t r = recv(fd, &c, 1, MSG_PEEK | MSG_DONTWAIT);
  return r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
}

static void sleep_ns(int64_t ns)
{
  struct timespec ts = {(time_t)(ns / 1000000000LL), (long)(ns % 1000000000LL)};
  (void)nanosleep(&ts, NULL);
}

static void check_age(port_spnav *s, int64_t now)
{
  bool held = false;
  for (unsigned i = 0; i < PORT_SPNAV_NAXES; i++) held = held || s->cur.axis[i] != 0;
  if (!held || s->stalled || s->cfg.max_age_ns <= 0 || now - s->cur.t_ns <= s->cfg.max_age_ns) return;
  s->stalled = true;
  atomic_fetch_add(&s->n.stalls, 1u);
  /* Once per run: a daemon without repeats stalls on every hold. */
  if (s->warned) return;
  s->warned = true;
  port_status_print("jaco-fw: WARNING: the space mouse is held but spacenavd sent no event for %.0f ms: it sends "
                    "motion only on change, so the held input now reads as zero. Set spacenavd's repeat interval "
                    "(repeat-interval in /etc/spnavrc, below teleop.input_max_age_ms; docs/teleop.md)\n",
                    (double)s->cfg.max_age_ns / 1e6);
}

static void *spnav_thread(void *arg)
{
  port_spnav *s = (port_spnav *)arg;
  prctl(PR_SET_NAME, "jaco-fw-spnav", 0, 0, 0);
  const int64_t retry = s->cfg.retry_ns > 0 ? s->cfg.retry_ns : SPNAV_RETRY_DEFAULT_NS;
  int64_t next_try = 0;
  bool said_absent = false;
  while (!atomic_load(&s->stop)) {
    int64_t now = port_clock_now_ns();
    if (s->fd < 0) {
      if (now < next_try) {
        const int64_t wait = next_try - now;
        sleep_ns(wait < SPNAV_POLL_MS * 1000000LL ? wait : SPNAV_POLL_MS * 1000000LL);
        continue;
      }
      if (spnav_open() == 0) {
        s->fd = spnav_fd();
        atomic_fetch_add(&s->n.connects, 1u);
        set_connected(s, true, port_clock_now_ns());
        port_status_print("jaco-fw: spacenavd connected\n");
        said_absent = false;
      } else {
        if (!said_absent) {
          const char *path = getenv("SPNAV_SOCKET");
          port_status_print("jaco-fw: spacenavd not reachable (%s): retrying every %.1f s\n",
                            path ? path : "/var/run/spnav.sock", (double)retry / 1e9);
          said_absent = true;
        }
        next_try = now + retry;
      }
      continue;
    }
    struct pollfd p = {s->fd, POLLIN, 0};
    const int r = poll(&p, 1, SPNAV_POLL_MS);
    now = port_clock_now_ns();
    if (r > 0) {
      int got = 0;
      spnav_event ev;
      while (spnav_poll_event(&ev) != 0) {
        got++;
        handle_event(s, &ev, port_clock_now_ns());
      }
      if (got == 0 && ((p.revents & (POLLHUP | POLLERR)) != 0 || peer_gone(s->fd))) {
        disconnect(s, now);
        next_try = now + retry;
        continue;
      }
    } else if (r < 0 && errno != EINTR) {
      disconnect(s, now);
      next_try = now + retry;
      continue;
    }
    check_age(s, now);
  }
  return NULL;
}

port_status_t port_spnav_start(port_spnav **out, const port_spnav_config *cfg, char *why, size_t why_cap)
{
  *out = NULL;
  if (cfg == NULL) {
    snprintf(why, why_cap, "no configuration");
    return PORT_ERR_ARG;
  }
  port_spnav *s = calloc(1, sizeof *s);
  if (s == NULL) {
    snprintf(why, why_cap, "out of memory");
    return PORT_ERR_ARG;
  }
  s->cfg = *cfg;
  s->fd = -1;
  if (cfg->socket && cfg->socket[0] && setenv("SPNAV_SOCKET", cfg->socket, 1) != 0) {
    snprintf(why, why_cap, "cannot set SPNAV_SOCKET: %s", strerror(errno));
    free(s);
    return PORT_ERR_ARG;
  }
  if (cfg->record_path && cfg->record_path[0]) {
    s->rec = fopen(cfg->record_path, "w");
    if (!s->rec) {
      snprintf(why, why_cap, "cannot create the session record %s: %s", cfg->record_path, strerror(errno));
      free(s);
      return PORT_ERR_OPEN;
    }
    if (fprintf(s->rec, "%s\n", PORT_SPNAV_SESSION_HEADER) < 0 || fflush(s->rec) != 0) {
      snprintf(why, why_cap, "cannot write the session record %s: %s", cfg->record_path, strerror(errno));
      fclose(s->rec);
      free(s);
      return PORT_ERR_IO;
    }
  }
  publish(s); /* disconnected, zeros, t_ns 0 */
  const int e = port_thread_start_background(&s->thread, spnav_thread, s);
  if (e != 0) {
    snprintf(why, why_cap, "cannot start the spacenavd reader thread: %s", strerror(e));
    if (s->rec) fclose(s->rec);
    free(s);
    return PORT_ERR_THREAD;
  }
  s->thread_started = true;
  *out = s;
  return PORT_OK;
}

void port_spnav_stop(port_spnav *s)
{
  if (s == NULL) return;
  atomic_store(&s->stop, true);
  if (s->thread_started) pthread_join(s->thread, NULL);
  if (s->fd >= 0) spnav_close();
  if (s->rec) fclose(s->rec);
  free(s);
}
