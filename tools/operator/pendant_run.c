/* jaco-pendant's loop: the periodic frames at --period-ms, the script (or the
 * keys / space mouse) applied at period ticks, so an action's time is the time
 * its first frame went out, and the controller's frames printed as they change
 * (pendant_run.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pendant_run.h"

static const char *const kProg = "jaco-pendant";

static volatile sig_atomic_t g_signal = 0;
static void on_signal(int sig) { g_signal = sig; }

static int64_t clock_ns(clockid_t c)
{
  struct timespec ts;
  clock_gettime(c, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

bool pd_script_load(const char *path, pd_script *s)
{
  memset(s, 0, sizeof *s);
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "%s: %s: cannot open the script: %s\n", kProg, path, strerror(errno));
    return false;
  }
  size_t cap = 0;
  char line[1024];
  int lineno = 0;
  bool ok = true;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    if (!strchr(line, '\n') && !feof(f)) {
      fprintf(stderr, "%s:%d: line too long\n", path, lineno);
      ok = false;
      break;
    }
    pd_action a;
    char why[160];
    pd_parse r = pd_parse_line(line, &a, why, sizeof why);
    if (r == PD_PARSE_EMPTY) continue;
    if (r == PD_PARSE_ERROR) {
      fprintf(stderr, "%s:%d: %s\n", path, lineno, why);
      ok = false;
      break;
    }
    if (s->n == cap) {
      cap = cap ? 2 * cap : 32;
      pd_action *na = realloc(s->actions, cap * sizeof *na);
      int *nl = realloc(s->lines, cap * sizeof *nl);
      if (na) s->actions = na;
      if (nl) s->lines = nl;
      if (!na || !nl) {
        fprintf(stderr, "%s: %s: out of memory\n", kProg, path);
        ok = false;
        break;
      }
    }
    s->actions[s->n] = a;
    s->lines[s->n] = lineno;
    s->n++;
  }
  if (ok && ferror(f)) {
    fprintf(stderr, "%s: %s: read error\n", kProg, path);
    ok = false;
  }
  fclose(f);
  if (ok && s->n == 0) {
    fprintf(stderr, "%s:%d: the script has no action\n", path, lineno);
    ok = false;
  }
  if (!ok) pd_script_free(s);
  return ok;
}

void pd_script_free(pd_script *s)
{
  free(s->actions);
  free(s->lines);
  memset(s, 0, sizeof *s);
}

/* ---------------------------------------------------------------- the run */

typedef struct run {
  const pd_opts *o;
  const pd_script *s;
  pd_tx tx;
  int can_fd, spnav_fd;
  FILE *log;
  const char *ifname;
  int64_t t0;
  uint64_t sent, tx_errors, received, bad_rx;
  /* what the controller said last */
  bool have_status, have_hb;
  jc_op_ctrl_status status;
  uint8_t ctrl_nmt;
  int64_t status_t;
  /* the script */
  size_t idx;
  int64_t due;            /* when line idx may run */
  bool waiting;
  int64_t wait_start, wait_deadline;
  bool done;
  int rc;
  /* reaction of the controller's status to the last action */
  bool react_pending;
  jc_op_ctrl_status react_before;
  int64_t react_t;
  char react_what[96];
} run;

static double rel_s(const run *r, int64_t t) { return (double)(t - r->t0) * 1e-9; }

static void say(const run *r, int64_t t, const char *fmt, const char *text)
{
  if (r->o->quiet) return;
  printf("t=%.3f ", rel_s(r, t));
  printf(fmt, text);
  putchar('\n');
  fflush(stdout);
}

static void log_frame(run *r, const jc_can_frame *f)
{
  char line[96];
  size_t n = pd_candump_line(line, sizeof line, clock_ns(CLOCK_REALTIME), r->ifname, f);
  if (r->log && n) fputs(line, r->log);
  if (r->o->dry_run && n) fputs(line, stdout);
}

static bool status_same(const jc_op_ctrl_status *a, const jc_op_ctrl_status *b)
{
  return a->state == b->state && a->fault == b->fault && a->op_state == b->op_state &&
         a->op_reason == b->op_reason && a->flags == b->flags && a->fault_joint == b->fault_joint;
}

static void react_none(run *r, int64_t t)
{
  if (r->react_pending) say(r, t, "reaction %s: no status change seen", r->react_what);
  r->react_pending = false;
}

static void did(run *r, int64_t t, const char *what)
{
  react_none(r, t);
  say(r, t, "sent %s", what);
  /* A reaction needs a status to change from: the first status ever heard is no reaction. */
  r->react_pending = r->have_status;
  r->react_before = r->status;
  r->react_t = t;
  snprintf(r->react_what, sizeof r->react_what, "%s", what);
}

static void apply(run *r, const pd_action *a)
{
  switch (a->kind) {
    case PD_ENABLE: r->tx.safety.enable = (uint8_t)a->value; break;
    case PD_ESTOP: r->tx.safety.estop = (uint8_t)a->value; break;
    case PD_BUTTONS: r->tx.safety.buttons = (uint16_t)a->value; break;
    case PD_AXES: memcpy(r->tx.axes, a->axes, sizeof r->tx.axes); break;
    case PD_HEARTBEAT: r->tx.silent = a->value == 0; break;
    case PD_NMT: r->tx.nmt = (uint8_t)a->value; break;
    case PD_CORRUPT:
      if (a->value == PD_CORRUPT_CRC) r->tx.bad_crc = a->count;
      if (a->value == PD_CORRUPT_COUNTER) r->tx.bad_counter = a->count;
      if (a->value == PD_CORRUPT_DLC) r->tx.bad_dlc = a->count;
      break;
    default: break;
  }
}

/* Runs the script lines due at tick t (a wait stops there until a frame or its timeout). */
static void script_step(run *r, int64_t t)
{
  while (!r->done && !r->waiting && r->idx < r->s->n && t >= r->due) {
    const pd_action *a = &r->s->actions[r->idx];
    char text[96];
    pd_action_text(a, text, sizeof text);
    if (a->kind == PD_END) {
      react_none(r, t);
      say(r, t, "%s", text);
      r->done = true;
      return;
    }
    if (a->kind == PD_WAIT_STATE || a->kind == PD_WAIT_OP || a->kind == PD_WAIT_EMCY) {
      say(r, t, "%s ...", text);
      r->waiting = true;
      r->wait_start = t;
      r->wait_deadline = t + (int64_t)(a->timeout_s * 1e9);
      return;
    }
    apply(r, a);
    did(r, t, text);
    r->idx++;
    if (r->idx < r->s->n) r->due = t + (int64_t)(r->s->actions[r->idx].delay_s * 1e9);
  }
  if (r->idx >= r->s->n && !r->waiting) {
    react_none(r, t);
    r->done = true;
  }
}

static void wait_done(run *r, int64_t t)
{
  char text[96];
  pd_action_text(&r->s->actions[r->idx], text, sizeof text);
  if (!r->o->quiet) {
    printf("t=%.3f %s: seen after %.1f ms\n", rel_s(r, t), text, (double)(t - r->wait_start) * 1e-6);
    fflush(stdout);
  }
  r->waiting = false;
  r->idx++;
  if (r->idx < r->s->n) r->due = t + (int64_t)(r->s->actions[r->idx].delay_s * 1e9);
}

static void on_frame(run *r, const jc_can_frame *f, int64_t t)
{
  r->received++;
  log_frame(r, f);
  pd_rx_msg m;
  char text[160];
  const pd_action *w = r->waiting ? &r->s->actions[r->idx] : NULL;
  switch (pd_rx_decode(r->o->controller_node, f, &m)) {
    case PD_RX_STATUS:
      if (!r->have_status || !status_same(&r->status, &m.status)) {
        pd_status_text(&m.status, text, sizeof text);
        say(r, t, "controller %s", text);
      }
      if (r->react_pending && !status_same(&r->react_before, &m.status)) {
        if (!r->o->quiet) {
          printf("t=%.3f reaction %s: %.1f ms\n", rel_s(r, t), r->react_what, (double)(t - r->react_t) * 1e-6);
        }
        r->react_pending = false;
      }
      r->have_status = true;
      r->status = m.status;
      r->status_t = t;
      if (w && ((w->kind == PD_WAIT_STATE && m.status.state == (uint8_t)w->value) ||
                (w->kind == PD_WAIT_OP && m.status.op_state == (uint8_t)w->value))) {
        wait_done(r, t);
      }
      break;
    case PD_RX_EMCY:
      snprintf(text, sizeof text, "controller emcy code=0x%04X reason=%s joint=%u state=%s", (unsigned)m.emcy_code,
               jc_reason_name((jc_reason)m.emcy_reason), (unsigned)m.emcy_joint,
               jc_state_name((jc_state)m.emcy_state));
      say(r, t, "%s", text);
      if (w && w->kind == PD_WAIT_EMCY && m.emcy_reason == (uint8_t)w->value) wait_done(r, t);
      break;
    case PD_RX_HEARTBEAT:
      if (!r->have_hb || r->ctrl_nmt != m.nmt) {
        snprintf(text, sizeof text, "controller heartbeat nmt=0x%02X", (unsigned)m.nmt);
        say(r, t, "%s", text);
      }
      r->have_hb = true;
      r->ctrl_nmt = m.nmt;
      break;
    case PD_RX_BAD:
      r->bad_rx++;
      snprintf(text, sizeof text, "controller frame 0x%03X with a bad length or CRC (ignored)", (unsigned)f->id);
      say(r, t, "%s", text);
      break;
    default: break;
  }
}

static void send_period(run *r)
{
  jc_can_frame fr[4];
  size_t n = pd_tx_period(&r->tx, fr);
  for (size_t i = 0; i < n; i++) {
    if (!r->o->dry_run) {
      int e = pd_can_send(r->can_fd, &fr[i]);
      if (e != 0) {
        if (r->tx_errors++ % 1000u == 0u) {
          fprintf(stderr, "%s: %s refused frame 0x%03X: %s (%llu so far)\n", kProg, r->ifname, (unsigned)fr[i].id,
                  strerror(e), (unsigned long long)r->tx_errors);
        }
        continue;
      }
    }
    r->sent++;
    log_frame(r, &fr[i]);
  }
  if (r->log) fflush(r->log);
  if (r->o->dry_run) fflush(stdout);
}

static void on_key(run *r, int c, int64_t t)
{
  pd_action a;
  memset(&a, 0, sizeof a);
  switch (c) {
    case 'e': a.kind = PD_ENABLE; a.value = JC_OP_SWITCH_ENABLED; break;
    case 'r': a.kind = PD_ENABLE; a.value = JC_OP_SWITCH_RELEASED; break;
    case 'p': a.kind = PD_ENABLE; a.value = JC_OP_SWITCH_PANIC; break;
    case 's': a.kind = PD_ESTOP; a.value = r->tx.safety.estop ? 0 : 1; break;
    case 'h': a.kind = PD_HEARTBEAT; a.value = r->tx.silent ? 1 : 0; break;
    case 'q': r->done = true; return;
    default: return;
  }
  char text[96];
  pd_action_text(&a, text, sizeof text);
  apply(r, &a);
  did(r, t, text);
}

static int setup(run *r, char *why, size_t n)
{
  const pd_opts *o = r->o;
  if (o->log_path) {
    r->log = fopen(o->log_path, "w");
    if (!r->log) {
      snprintf(why, n, "--log %s: cannot open for writing: %s", o->log_path, strerror(errno));
      return PD_EXIT_SETUP;
    }
  }
  if (!o->dry_run) {
    const uint32_t ids[3] = {JC_OP_ID_PDO1 + o->controller_node, JC_OP_ID_EMCY + o->controller_node,
                             JC_OP_ID_HEARTBEAT + o->controller_node};
    r->can_fd = pd_can_open(o->interface, ids, 3, why, n);
    if (r->can_fd < 0) return PD_EXIT_SETUP;
  }
  if (o->mode == PD_MODE_SPACEMOUSE) {
    r->spnav_fd = pd_spnav_open(why, n);
    if (r->spnav_fd < 0) return PD_EXIT_SETUP;
  }
  return PD_EXIT_DONE;
}

/* A lost log or lost dry-run frames make the run worthless as a record: stop at the first
 * failed write (stdio keeps the error flag until the stream is closed). */
static bool outputs_ok(run *r)
{
  if (ferror(stdout)) {
    fprintf(stderr, "%s: cannot write stdout: %s\n", kProg, strerror(errno));
    r->rc = PD_EXIT_OUTPUT;
    return false;
  }
  if (r->log && ferror(r->log)) {
    fprintf(stderr, "%s: --log %s: write error: %s\n", kProg, r->o->log_path, strerror(errno));
    r->rc = PD_EXIT_OUTPUT;
    return false;
  }
  return true;
}

static void teardown(run *r)
{
  pd_keys_restore();
  if (r->spnav_fd >= 0) pd_spnav_close();
  if (r->can_fd >= 0) close(r->can_fd);
  if (r->log && fclose(r->log) != 0) {
    fprintf(stderr, "%s: --log %s: write error: %s\n", kProg, r->o->log_path, strerror(errno));
    if (r->rc == PD_EXIT_DONE) r->rc = PD_EXIT_OUTPUT;
  }
  r->log = NULL;
}

static int64_t min64(int64_t a, int64_t b) { return a < b ? a : b; }

int pd_run(const pd_opts *o, const pd_script *s)
{
  run r;
  memset(&r, 0, sizeof r);
  r.o = o;
  r.s = s;
  r.can_fd = r.spnav_fd = -1;
  r.ifname = o->interface ? o->interface : "dry";
  r.rc = PD_EXIT_DONE;
  pd_tx_init(&r.tx, o->node);

  char why[256];
  int rc = setup(&r, why, sizeof why);
  if (rc != PD_EXIT_DONE) {
    fprintf(stderr, "%s: %s\n", kProg, why);
    teardown(&r);
    return rc;
  }

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigset_t block, wait_mask;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, &wait_mask);
  sigdelset(&wait_mask, SIGINT);
  sigdelset(&wait_mask, SIGTERM);

  const bool keys = o->mode == PD_MODE_KEYBOARD || o->mode == PD_MODE_SPACEMOUSE;
  bool stdin_open = keys;
  if (keys) {
    pd_keys_raw();
    if (!o->quiet) {
      printf("keys: e enable, r release, p panic, s e-stop on/off, h heartbeat on/off, q quit\n");
      fflush(stdout);
    }
  }

  const int64_t period = (int64_t)o->period_ms * 1000000LL;
  r.t0 = clock_ns(CLOCK_MONOTONIC);
  const int64_t t_end = o->duration_s > 0.0 ? r.t0 + (int64_t)(o->duration_s * 1e9) : INT64_MAX;
  int64_t next_tick = r.t0;
  if (s && s->n) r.due = r.t0 + (int64_t)(s->actions[0].delay_s * 1e9);

  while (!r.done) {
    int64_t now = clock_ns(CLOCK_MONOTONIC);
    if (g_signal) {
      fprintf(stderr, "%s: %s: stopping\n", kProg, g_signal == SIGINT ? "SIGINT" : "SIGTERM");
      if (o->mode == PD_MODE_SCRIPT) r.rc = PD_EXIT_RUN;
      break;
    }
    if (now >= t_end) break;
    if (r.waiting && now >= r.wait_deadline) {
      char text[96], last[160];
      pd_action_text(&s->actions[r.idx], text, sizeof text);
      if (r.have_status) {
        pd_status_text(&r.status, last, sizeof last);
      } else {
        snprintf(last, sizeof last, "no controller status frame");
      }
      fprintf(stderr, "%s:%d: %s timed out after %.1f s; last seen: %s\n", o->script_path, s->lines[r.idx], text,
              s->actions[r.idx].timeout_s, last);
      r.rc = PD_EXIT_TIMEOUT;
      break;
    }
    if (now >= next_tick) {
      if (o->mode == PD_MODE_SCRIPT) script_step(&r, next_tick);
      if (r.done) break;
      send_period(&r);
      if (!outputs_ok(&r)) break;
      next_tick += period;
      if (next_tick <= now) next_tick = now + period;  /* late (a stalled host): no burst to catch up */
      continue;
    }
    int64_t deadline = min64(next_tick, t_end);
    if (r.waiting) deadline = min64(deadline, r.wait_deadline);
    struct pollfd pfd[3];
    int nfd = 0, i_can = -1, i_in = -1, i_sp = -1;
    if (r.can_fd >= 0) {
      pfd[nfd] = (struct pollfd){.fd = r.can_fd, .events = POLLIN};
      i_can = nfd++;
    }
    if (stdin_open) {
      pfd[nfd] = (struct pollfd){.fd = STDIN_FILENO, .events = POLLIN};
      i_in = nfd++;
    }
    if (r.spnav_fd >= 0) {
      pfd[nfd] = (struct pollfd){.fd = r.spnav_fd, .events = POLLIN};
      i_sp = nfd++;
    }
    int64_t wait_ns = deadline - now;
    struct timespec ts = {.tv_sec = (time_t)(wait_ns / 1000000000LL), .tv_nsec = (long)(wait_ns % 1000000000LL)};
    int pr = ppoll(pfd, (nfds_t)nfd, &ts, &wait_mask);
    if (pr < 0) {
      if (errno == EINTR) continue;
      fprintf(stderr, "%s: poll failed: %s\n", kProg, strerror(errno));
      r.rc = PD_EXIT_RUN;
      break;
    }
    now = clock_ns(CLOCK_MONOTONIC);
    if (i_can >= 0 && (pfd[i_can].revents & (POLLIN | POLLERR))) {
      jc_can_frame f;
      int got;
      while ((got = pd_can_recv(r.can_fd, &f)) == 1) on_frame(&r, &f, now);
      if (got < 0) {
        fprintf(stderr, "%s: reading %s failed: %s\n", kProg, r.ifname, strerror(errno));
        r.rc = PD_EXIT_RUN;
        break;
      }
    }
    if (i_in >= 0 && (pfd[i_in].revents & (POLLIN | POLLHUP))) {
      char buf[64];
      ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        stdin_open = false;  /* end of input: the frames go on until q, --duration or a signal */
      } else {
        for (ssize_t k = 0; k < n && !r.done; k++) on_key(&r, buf[k], now);
      }
    }
    if (i_sp >= 0 && (pfd[i_sp].revents & (POLLIN | POLLHUP | POLLERR))) {
      int16_t axes[6];
      memcpy(axes, r.tx.axes, sizeof axes);
      uint16_t buttons = r.tx.safety.buttons;
      int ch = pd_spnav_read(axes, &buttons);
      if (ch < 0) {
        /* No device, no motion: zero axes rather than the last deflection held forever. */
        memset(r.tx.axes, 0, sizeof r.tx.axes);
        r.tx.safety.buttons = 0;
        pd_spnav_close();
        r.spnav_fd = -1;
        fprintf(stderr, "%s: spacenavd closed the connection: axes and buttons zero\n", kProg);
      } else if (ch > 0) {
        memcpy(r.tx.axes, axes, sizeof axes);
        r.tx.safety.buttons = buttons;
        if (!o->quiet) {
          printf("t=%.3f spacemouse axes=%d,%d,%d,%d,%d,%d buttons=0x%04X\n", rel_s(&r, now), axes[0], axes[1],
                 axes[2], axes[3], axes[4], axes[5], (unsigned)buttons);
          fflush(stdout);
        }
      }
    }
  }

  if (!o->quiet) {
    printf("%s: %llu frames sent, %llu received (%llu bad), %llu send errors\n", kProg, (unsigned long long)r.sent,
           (unsigned long long)r.received, (unsigned long long)r.bad_rx, (unsigned long long)r.tx_errors);
  }
  if ((fflush(stdout) != 0 || ferror(stdout)) && r.rc != PD_EXIT_OUTPUT) {
    fprintf(stderr, "%s: cannot write stdout: %s\n", kProg, strerror(errno));
    if (r.rc == PD_EXIT_DONE) r.rc = PD_EXIT_OUTPUT;
  }
  teardown(&r);
  return r.rc;
}
