/* The operator bus on Linux (jaco/port/opbus.h): a raw SocketCAN socket, one
 * SCHED_OTHER thread ("jaco-fw-can") that reads it into a receive ring and
 * drains a send ring into it, and the candump -l log written by that thread.
 * The cycle thread only copies frames through the SPSC rings (port_ring.c).
 *
 * Policies the contract leaves to the port:
 * - a full receive ring keeps the oldest frames: the new one is dropped and
 *   counted (rx_dropped; rx_frames counts every frame read, dropped or not).
 *   The SPSC ring cannot drop its oldest without the consumer; 256 frames are
 *   fifteen 2 ms cycles of a saturated bus, so a full ring means a stalled cycle.
 * - a frame the bus refuses is counted (tx_errors) and not retried.
 * - error frames go to the log (as candump -e logs them), not to the ring. */
#define _GNU_SOURCE
#include "jaco/port/opbus.h"

#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "jaco/port/clock.h"
#include "jaco/port/posix/ring.h"
#include "jaco/port/posix/thread.h"

/* Frames per ring: 256 is ~30 ms of a saturated 1 Mbit/s bus, fifteen cycles. */
#define OPBUS_RING_LEN 256u
#define OPBUS_MAX_RX_IDS 16u
/* Buses in one process: jaco-fw needs one; tests open a few in turn. */
#define OPBUS_POOL 2u
/* The thread's wait for a frame: the latency of a frame the cycle queued. */
#define OPBUS_POLL_MS 1

/* The error classes that become the bus state. Bus errors, protocol errors,
 * lost arbitration and missing ACKs are left out: on a bad wire or a lone node
 * they arrive at the bit rate and would flood the thread, and the controller
 * condenses them into the warning / passive / bus-off transitions (CAN_ERR_CRTL,
 * CAN_ERR_BUSOFF) that are kept. */
#define OPBUS_ERR_MASK ((can_err_mask_t)(CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED))

struct port_opbus {
  int fd;
  FILE *log;                   /* NULL: no log */
  char ifname[IF_NAMESIZE];
  port_ring_t rx;
  port_ring_t tx;
  port_can_frame rx_buf[OPBUS_RING_LEN];
  port_can_frame tx_buf[OPBUS_RING_LEN];
  pthread_t thread;
  bool in_use;
  atomic_bool stop;
  /* State and the time it changed in one word (t_ns << 2 | state), so a reader
   * on another thread never sees one without the other. */
  _Atomic uint64_t state_word;
  _Atomic uint64_t rx_frames;
  _Atomic uint64_t rx_dropped;
  _Atomic uint64_t tx_frames;
  _Atomic uint64_t tx_errors;
  _Atomic uint64_t error_frames;
  _Atomic uint64_t bus_off;
  _Atomic uint64_t log_errors;
};

/* Taken and released by the start-up thread only (open, close). */
static struct port_opbus g_pool[OPBUS_POOL];

static void bump(_Atomic uint64_t *c)
{
  atomic_fetch_add_explicit(c, 1, memory_order_relaxed);
}

static void say(char *why, size_t why_len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static void say(char *why, size_t why_len, const char *fmt, ...)
{
  if (why && why_len > 0) {
    va_list ap;
    va_start(ap, fmt);
    (void)vsnprintf(why, why_len, fmt, ap);
    va_end(ap);
  }
}

/* One candump -l line: "(sec.usec) ifname ID#DATA", the id in three hex
 * digits, or eight with the flags for an error frame (as candump prints it),
 * wall-clock time so canplayer and logs of other tools line up. */
static void log_frame(struct port_opbus *b, const struct can_frame *cf)
{
  if (!b->log) {
    return;
  }
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  char text[64];
  int n;
  if (cf->can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) {
    n = snprintf(text, sizeof text, "%08X#", (unsigned)(cf->can_id & (CAN_ERR_MASK | CAN_ERR_FLAG)));
  } else {
    n = snprintf(text, sizeof text, "%03X#", (unsigned)(cf->can_id & CAN_SFF_MASK));
  }
  static const char hex[] = "0123456789ABCDEF";
  size_t len = cf->len <= CAN_MAX_DLEN ? cf->len : CAN_MAX_DLEN;
  if (cf->can_id & CAN_RTR_FLAG) {
    len = 0;   /* candump's "ID#R": a remote frame carries no data */
    text[n++] = 'R';
  }
  for (size_t i = 0; i < len; i++) {
    text[(size_t)n + 2u * i] = hex[cf->data[i] >> 4];
    text[(size_t)n + 2u * i + 1u] = hex[cf->data[i] & 0xFu];
  }
  text[(size_t)n + 2u * len] = '\0';
  if (fprintf(b->log, "(%010lld.%06ld) %s %s\n", (long long)ts.tv_sec, ts.tv_nsec / 1000L, b->ifname, text) < 0) {
    bump(&b->log_errors);
  }
}

static void set_state(struct port_opbus *b, port_can_state s, int64_t now_ns)
{
  uint64_t old = atomic_load_explicit(&b->state_word, memory_order_relaxed);
  if ((port_can_state)(old & 3u) == s) {
    return;
  }
  if (s == PORT_CAN_BUS_OFF) {
    bump(&b->bus_off);
  }
  atomic_store_explicit(&b->state_word, ((uint64_t)now_ns << 2) | (uint64_t)s, memory_order_release);
}

/* The controller's report, most severe class first: one frame can carry several. */
static void on_error_frame(struct port_opbus *b, const struct can_frame *cf, int64_t now_ns)
{
  bump(&b->error_frames);
  canid_t cls = cf->can_id & CAN_ERR_MASK;
  uint8_t crtl = cf->len > 1 ? cf->data[1] : 0;
  if (cls & CAN_ERR_BUSOFF) {
    set_state(b, PORT_CAN_BUS_OFF, now_ns);
  } else if ((cls & CAN_ERR_CRTL) && (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))) {
    set_state(b, PORT_CAN_PASSIVE, now_ns);
  } else if ((cls & CAN_ERR_CRTL) && (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))) {
    set_state(b, PORT_CAN_WARNING, now_ns);
  } else if (cls & CAN_ERR_RESTARTED) {
    set_state(b, PORT_CAN_ACTIVE, now_ns);
#ifdef CAN_ERR_CRTL_ACTIVE
  } else if ((cls & CAN_ERR_CRTL) && (crtl & CAN_ERR_CRTL_ACTIVE)) {
    set_state(b, PORT_CAN_ACTIVE, now_ns);
#endif
  }
}

static void read_all(struct port_opbus *b)
{
  struct can_frame cf;
  for (;;) {
    ssize_t n = read(b->fd, &cf, sizeof cf);
    if (n < 0) {
      /* EAGAIN: drained. Anything else (ENETDOWN when the interface goes down)
       * is a one-shot socket error the read has now cleared; the writes count
       * what the bus refuses. */
      return;
    }
    if ((size_t)n != sizeof cf) {
      continue;
    }
    int64_t now_ns = port_clock_now_ns();
    log_frame(b, &cf);
    if (cf.can_id & CAN_ERR_FLAG) {
      on_error_frame(b, &cf, now_ns);
      continue;
    }
    port_can_frame f;
    memset(&f, 0, sizeof f);
    f.id = cf.can_id & CAN_SFF_MASK;
    f.len = cf.len <= CAN_MAX_DLEN ? cf.len : CAN_MAX_DLEN;
    memcpy(f.data, cf.data, f.len);
    f.t_ns = now_ns;
    bump(&b->rx_frames);
    if (!port_ring_push(&b->rx, &f)) {
      bump(&b->rx_dropped);
    }
  }
}

static void send_all(struct port_opbus *b)
{
  port_can_frame f;
  while (port_ring_pop(&b->tx, &f)) {
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f.id & CAN_SFF_MASK;
    cf.len = f.len <= CAN_MAX_DLEN ? f.len : CAN_MAX_DLEN;
    memcpy(cf.data, f.data, cf.len);
    /* A refused frame (ENOBUFS: queue full; ENETDOWN: interface down) is
     * counted and dropped, not retried: the next cycle's frame supersedes it. */
    if (write(b->fd, &cf, sizeof cf) == (ssize_t)sizeof cf) {
      bump(&b->tx_frames);
      log_frame(b, &cf);
    } else {
      bump(&b->tx_errors);
    }
  }
}

static void *opbus_main(void *arg)
{
  struct port_opbus *b = (struct port_opbus *)arg;
  struct pollfd p = {b->fd, POLLIN, 0};
  while (!atomic_load_explicit(&b->stop, memory_order_acquire)) {
    p.revents = 0;
    if (poll(&p, 1, OPBUS_POLL_MS) > 0) {
      read_all(b);
    }
    send_all(b);
    if (b->log && fflush(b->log) != 0) {
      bump(&b->log_errors);
    }
  }
  send_all(b);
  return NULL;
}

static port_status_t fail(struct port_opbus *b, port_status_t st)
{
  if (b->fd >= 0) {
    close(b->fd);
  }
  if (b->log) {
    fclose(b->log);
  }
  b->fd = -1;
  b->log = NULL;
  b->in_use = false;
  return st;
}

static port_status_t open_socket(struct port_opbus *b, const port_opbus_config *cfg, char *why, size_t why_len)
{
  b->fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (b->fd < 0) {
    if (errno == EAFNOSUPPORT) {
      say(why, why_len, "this kernel has no AF_CAN: modprobe can-raw, or a kernel with CONFIG_CAN");
    } else if (errno == EPROTONOSUPPORT) {
      say(why, why_len, "this kernel has AF_CAN but no raw CAN sockets: modprobe can-raw");
    } else {
      say(why, why_len, "CAN socket: %s", strerror(errno));
    }
    return PORT_ERR_NOT_SUPPORTED;
  }
  unsigned idx = if_nametoindex(cfg->interface);
  if (idx == 0) {
    say(why, why_len,
        "no network interface \"%s\" (a virtual bus: ip link add dev %s type vcan && ip link set up %s;"
        " an adapter: load its driver)",
        cfg->interface, cfg->interface, cfg->interface);
    return PORT_ERR_OPEN;
  }
  /* Exact matches on the 11-bit id: the flags in the mask keep extended and
   * remote frames with the same low bits out. */
  struct can_filter flt[OPBUS_MAX_RX_IDS];
  for (size_t i = 0; i < cfg->n_rx_ids; i++) {
    flt[i].can_id = cfg->rx_ids[i];
    flt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  can_err_mask_t err_mask = OPBUS_ERR_MASK;
  /* Other sockets on this host (candump, a second controller) see what we
   * send; we do not read our own frames back. */
  int loopback = 1;
  int own = 0;
  if (setsockopt(b->fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(cfg->n_rx_ids * sizeof flt[0])) != 0 ||
      setsockopt(b->fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0 ||
      setsockopt(b->fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof loopback) != 0 ||
      setsockopt(b->fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) != 0) {
    say(why, why_len, "CAN socket options on %s: %s", cfg->interface, strerror(errno));
    return PORT_ERR_LINE_SETUP;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = (int)idx;
  if (bind(b->fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
    if (errno == ENODEV) {
      say(why, why_len, "%s is not a CAN interface", cfg->interface);
    } else {
      say(why, why_len, "CAN bind to %s: %s", cfg->interface, strerror(errno));
    }
    return PORT_ERR_OPEN;
  }
  return PORT_OK;
}

port_status_t port_opbus_open(port_opbus **out, const port_opbus_config *cfg, char *why, size_t why_len)
{
  if (why && why_len > 0) {
    why[0] = '\0';
  }
  if (out) {
    *out = NULL;
  }
  if (!out || !cfg || !cfg->interface || !cfg->rx_ids || cfg->n_rx_ids == 0 || cfg->n_rx_ids > OPBUS_MAX_RX_IDS) {
    say(why, why_len, "bad operator bus configuration (interface, 1..16 ids)");
    return PORT_ERR_ARG;
  }
  size_t name_len = strlen(cfg->interface);
  if (name_len == 0 || name_len >= IF_NAMESIZE) {
    say(why, why_len, "bad CAN interface name \"%s\"", cfg->interface);
    return PORT_ERR_ARG;
  }
  for (size_t i = 0; i < cfg->n_rx_ids; i++) {
    if (cfg->rx_ids[i] > CAN_SFF_MASK) {
      say(why, why_len, "a receive id is not an 11-bit identifier");
      return PORT_ERR_ARG;
    }
  }
  struct port_opbus *b = NULL;
  for (size_t i = 0; i < OPBUS_POOL; i++) {
    if (!g_pool[i].in_use) {
      b = &g_pool[i];
      break;
    }
  }
  if (!b) {
    say(why, why_len, "every operator bus instance is open");
    return PORT_ERR_BUSY;
  }
  memset(b, 0, sizeof *b);
  b->in_use = true;
  b->fd = -1;
  memcpy(b->ifname, cfg->interface, name_len + 1u);
  (void)port_ring_init(&b->rx, b->rx_buf, sizeof b->rx_buf[0], OPBUS_RING_LEN);
  (void)port_ring_init(&b->tx, b->tx_buf, sizeof b->tx_buf[0], OPBUS_RING_LEN);
  atomic_init(&b->stop, false);
  atomic_init(&b->state_word, (uint64_t)PORT_CAN_ACTIVE);

  port_status_t st = open_socket(b, cfg, why, why_len);
  if (st != PORT_OK) {
    return fail(b, st);
  }
  /* The log before the thread: nothing is sent or read unlogged. */
  if (cfg->log_path) {
    b->log = fopen(cfg->log_path, "we");
    if (!b->log) {
      say(why, why_len, "cannot write the CAN log %s: %s", cfg->log_path, strerror(errno));
      return fail(b, PORT_ERR_OPEN);
    }
  }
  int e = port_thread_start_background(&b->thread, opbus_main, b);
  if (e != 0) {
    say(why, why_len, "CAN thread: %s", strerror(e));
    return fail(b, PORT_ERR_THREAD);
  }
  (void)pthread_setname_np(b->thread, "jaco-fw-can");
  *out = b;
  return PORT_OK;
}

size_t port_opbus_receive(port_opbus *b, port_can_frame *out, size_t max)
{
  size_t n = 0;
  while (n < max && port_ring_pop(&b->rx, &out[n])) {
    n++;
  }
  return n;
}

bool port_opbus_send(port_opbus *b, const port_can_frame *f)
{
  return port_ring_push(&b->tx, f);
}

port_can_state port_opbus_state(const port_opbus *b, int64_t *changed_t_ns)
{
  uint64_t w = atomic_load_explicit(&((port_opbus *)b)->state_word, memory_order_acquire);
  if (changed_t_ns) {
    *changed_t_ns = (int64_t)(w >> 2);
  }
  return (port_can_state)(w & 3u);
}

port_opbus_counters port_opbus_counters_get(const port_opbus *cb)
{
  port_opbus *b = (port_opbus *)cb;
  port_opbus_counters c;
  c.rx_frames = atomic_load_explicit(&b->rx_frames, memory_order_relaxed);
  c.rx_dropped = atomic_load_explicit(&b->rx_dropped, memory_order_relaxed);
  c.tx_frames = atomic_load_explicit(&b->tx_frames, memory_order_relaxed);
  c.tx_dropped = port_ring_dropped(&b->tx);
  c.tx_errors = atomic_load_explicit(&b->tx_errors, memory_order_relaxed);
  c.error_frames = atomic_load_explicit(&b->error_frames, memory_order_relaxed);
  c.bus_off = atomic_load_explicit(&b->bus_off, memory_order_relaxed);
  c.log_errors = atomic_load_explicit(&b->log_errors, memory_order_relaxed);
  return c;
}

void port_opbus_close(port_opbus *b)
{
  if (!b || !b->in_use) {
    return;
  }
  atomic_store_explicit(&b->stop, true, memory_order_release);
  pthread_join(b->thread, NULL);
  if (b->log && fclose(b->log) != 0) {
    bump(&b->log_errors);
  }
  b->log = NULL;
  close(b->fd);
  b->fd = -1;
  b->in_use = false;
}
