/* jaco-uart-bridge: the MCU's telemetry UART (framed LCM messages,
 * jaco/port/telem_frame.h) republished on LCM unchanged, so jaco-lcm-spy,
 * jaco-plot and the log tools read the MCU's telemetry as they read
 * jaco-fw's; SIGINT/SIGTERM sends the MCU one stop request (its controlled
 * stop). docs/mcu-telemetry.md. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rs485/rs_link.h"
#include "uart_bridge.h"

static const char *const kProg = "jaco-uart-bridge";

enum {
  EXIT_DONE = 0,   /* the stream ended, --duration or --stop-timeout passed, or a second signal */
  EXIT_LINE = 1,   /* the line failed while bridging */
  EXIT_USAGE = 2,  /* bad arguments */
  EXIT_SETUP = 3,  /* the device or the LCM output cannot be opened: nothing was read */
  EXIT_OUTPUT = 4  /* the summary could not be written to stdout (a full disk) */
};

typedef struct {
  const char *device, *lcm_url;
  uint32_t baud;
  double duration_s, stop_timeout_s, connect_timeout_s;
} opts_t;

static volatile sig_atomic_t g_signals = 0;
static void on_signal(int sig)
{
  (void)sig;
  if (g_signals < 2) {
    g_signals++;
  }
}

static void usage(void)
{
  printf("usage: %s --device PATH|unix:PATH [--baud N] [--lcm-url URL] [--duration S]\n"
         "                        [--stop-timeout S] [--connect-timeout S]\n"
         "Reads the MCU's telemetry UART (framed LCM messages: sync, kind, lengths, sequence number,\n"
         "channel, payload, CRC-32; docs/mcu-telemetry.md) and republishes every good frame on LCM\n"
         "with its channel and payload bytes unchanged. Bad frames are skipped and counted; frames\n"
         "lost on the line are counted from the MCU's sequence numbers.\n"
         "  --device PATH          a tty (USB serial adapter, or the pty of qemu -serial pty), raw 8N1\n"
         "  --device unix:PATH     a Unix stream socket, as qemu's -chardev socket,path=PATH,server=on\n"
         "                         makes: connecting is retried until --connect-timeout\n"
         "  --baud N               tty rate, bit/s, 1200 .. 12000000 (default 921600; not applicable to a\n"
         "                         pty or socket)\n"
         "  --lcm-url URL          where to publish (default: LCM's default, $LCM_DEFAULT_URL or\n"
         "                         udpm); file://LOG?mode=w writes an LCM log; none: count only\n"
         "  --duration S           stop bridging after S seconds (default 0: until the stream ends)\n"
         "  --stop-timeout S       after a stop request, keep bridging at most S seconds for the\n"
         "                         MCU's controlled stop (default 10; 0: until the stream ends)\n"
         "  --connect-timeout S    how long to retry connecting to unix:PATH (default 10; 0: once)\n"
         "Stopping the MCU's controller: send SIGINT (Ctrl-C) or SIGTERM. The bridge writes one stop\n"
         "frame to the MCU, which runs its controlled stop, and keeps bridging (so the stop is in the\n"
         "log) until the stream ends or --stop-timeout passes. A second signal ends at once.\n"
         "At the end a summary goes to stdout (\"jaco-uart-bridge summary\": frames published, CRC\n"
         "errors, bad headers, skipped bytes, frames lost by sequence gaps, publish errors, stop\n"
         "requests sent, ...).\n"
         "Exit: 0 the stream ended, --duration or --stop-timeout passed, or a second signal;\n"
         "1 the line failed while bridging; 2 bad arguments; 3 set-up: the device cannot be opened\n"
         "or connected, LCM cannot be created, or a file:// log's directory is missing or not\n"
         "writable (checked before anything is read); 4 stdout could not be written (the summary is\n"
         "lost; the bridging itself ran).\n",
         kProg);
}

/* Flushes and closes stdout; false with a message when a write to it failed. */
static bool close_stdout(void)
{
  errno = 0;
  const bool ok = fflush(stdout) == 0 && !ferror(stdout);
  const int e = errno;
  if (fclose(stdout) != 0 || !ok) {
    fprintf(stderr, "%s: cannot write stdout: %s\n", kProg, strerror(ok ? errno : e));
    return false;
  }
  return true;
}

static int usage_error(const char *opt, const char *msg)
{
  fprintf(stderr, "%s: %s: %s (see --help)\n", kProg, opt, msg);
  return EXIT_USAGE;
}

static bool parse_seconds(const char *v, double *out)
{
  if (!v || !v[0]) {
    return false;
  }
  char *end = NULL;
  errno = 0;
  const double d = strtod(v, &end);
  if (*end != '\0' || errno != 0 || !isfinite(d) || d < 0.0 || d > 1e6) {
    return false;
  }
  *out = d;
  return true;
}

static bool parse_baud(const char *v, uint32_t *out)
{
  if (!v || !v[0] || v[0] == '-') {
    return false;
  }
  char *end = NULL;
  errno = 0;
  const unsigned long long b = strtoull(v, &end, 10);
  if (*end != '\0' || errno != 0 || b < RS_BAUD_MIN || b > RS_BAUD_MAX) {
    return false;
  }
  *out = (uint32_t)b;
  return true;
}

/* -1 when the options are good, else the exit code. */
static int parse_args(int argc, char **argv, opts_t *o)
{
  memset(o, 0, sizeof *o);
  o->baud = 921600;
  o->stop_timeout_s = 10.0;
  o->connect_timeout_s = 10.0;
  o->lcm_url = "";  /* lcm_create's default */
  bool lcm_given = false;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return close_stdout() ? EXIT_DONE : EXIT_OUTPUT;
    }
    if (strcmp(a, "--device") == 0) {
      if (!v || !v[0]) return usage_error(a, "missing path");
      o->device = v;
    } else if (strcmp(a, "--baud") == 0) {
      if (!parse_baud(v, &o->baud)) {
        fprintf(stderr, "%s: %s: not an integer rate in [%u, %u] (see --help)\n", kProg, a, RS_BAUD_MIN, RS_BAUD_MAX);
        return EXIT_USAGE;
      }
    } else if (strcmp(a, "--lcm-url") == 0) {
      if (!v || !v[0]) return usage_error(a, "missing URL");
      o->lcm_url = v;
      lcm_given = true;
    } else if (strcmp(a, "--duration") == 0) {
      if (!parse_seconds(v, &o->duration_s)) return usage_error(a, "not a number of seconds in [0, 1e6]");
    } else if (strcmp(a, "--stop-timeout") == 0) {
      if (!parse_seconds(v, &o->stop_timeout_s)) return usage_error(a, "not a number of seconds in [0, 1e6]");
    } else if (strcmp(a, "--connect-timeout") == 0) {
      if (!parse_seconds(v, &o->connect_timeout_s)) return usage_error(a, "not a number of seconds in [0, 1e6]");
    } else {
      return usage_error(a, "unknown option");
    }
    i++;
  }
  if (!o->device) {
    return usage_error("--device", "required");
  }
  if (lcm_given) {
    const int rc = ub_lcm_check_url(o->lcm_url);  /* 2 or 3, message printed */
    if (rc != 0) {
      return rc;
    }
  }
  return -1;
}

/* Blocks SIGINT/SIGTERM except while waiting on the line (wait_mask). */
static void install_signals(sigset_t *wait_mask)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);
  sigset_t block;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, wait_mask);
  sigdelset(wait_mask, SIGINT);
  sigdelset(wait_mask, SIGTERM);
}

/* Writes one stop request; false with *rc set when the line failed. */
static bool send_stop(ub_bridge *b, ub_line *line, int *rc, const char **ended)
{
  uint8_t frame[TELEM_FRAME_HEADER + TELEM_FRAME_CRC];
  const uint16_t seq = b->tx_seq;
  const size_t n = ub_bridge_stop_frame(b, frame, sizeof frame);
  const ub_line_status st = ub_line_write(line, frame, n, ub_now_ns() + 1000000000LL);
  if (st == UB_LINE_OK) {
    b->stops_sent++;
    fprintf(stderr, "%s: stop request sent (seq %u); bridging until the stream ends or the stop timeout\n", kProg,
            (unsigned)seq);
    return true;
  }
  if (st == UB_LINE_END) {
    fprintf(stderr, "%s: the line is closed: stop request not sent\n", kProg);
    *ended = "end of stream";
    *rc = EXIT_DONE;
  } else {
    fprintf(stderr, "%s: the line did not take the stop request%s\n", kProg,
            st == UB_LINE_TIMEOUT ? " within 1 s" : "");
    *ended = "line error";
    *rc = EXIT_LINE;
  }
  return false;
}

static int64_t earliest(int64_t a, int64_t b)
{
  if (a <= 0) return b;
  if (b <= 0) return a;
  return a < b ? a : b;
}

/* Bridges until the stream ends, a deadline passes or a second signal. */
static int run(ub_bridge *b, ub_line *line, const opts_t *o, const sigset_t *wait_mask, const char **ended)
{
  const int64_t t0 = ub_now_ns();
  const int64_t end_ns = o->duration_s > 0.0 ? t0 + (int64_t)(o->duration_s * 1e9) : 0;
  int64_t stop_end_ns = 0;
  uint8_t buf[4096];
  for (;;) {
    if (g_signals >= 2) {
      *ended = "second signal";
      return EXIT_DONE;
    }
    if (g_signals == 1 && b->stops_sent == 0) {
      int rc = EXIT_DONE;
      if (!send_stop(b, line, &rc, ended)) {
        return rc;
      }
      stop_end_ns = o->stop_timeout_s > 0.0 ? ub_now_ns() + (int64_t)(o->stop_timeout_s * 1e9) : 0;
    }
    size_t got = 0;
    switch (ub_line_read(line, buf, sizeof buf, earliest(end_ns, stop_end_ns), wait_mask, &got)) {
    case UB_LINE_OK:
      ub_bridge_feed(b, buf, got);
      break;
    case UB_LINE_SIGNAL:
      break;
    case UB_LINE_END:
      *ended = "end of stream";
      return EXIT_DONE;
    case UB_LINE_TIMEOUT:
      *ended = (end_ns > 0 && ub_now_ns() >= end_ns) ? "duration" : "stop timeout";
      return EXIT_DONE;
    default:
      *ended = "line error";
      return EXIT_LINE;
    }
  }
}

int main(int argc, char **argv)
{
  opts_t o;
  const int prc = parse_args(argc, argv, &o);
  if (prc >= 0) {
    return prc;
  }
  sigset_t wait_mask;
  install_signals(&wait_mask);

  void *lcm = NULL;
  if (strcmp(o.lcm_url, "none") != 0) {
    lcm = ub_lcm_open(o.lcm_url[0] ? o.lcm_url : NULL);
    if (!lcm) {
      return EXIT_SETUP;
    }
  }
  ub_line line;
  const ub_line_status ost = ub_line_open(&line, o.device, o.baud, o.connect_timeout_s, &wait_mask, &g_signals);
  if (ost != UB_LINE_OK) {
    if (ost == UB_LINE_ERR_INTERRUPTED) {
      fprintf(stderr, "%s: interrupted before %s was open\n", kProg, o.device);
    }
    ub_lcm_close(lcm);
    return EXIT_SETUP;
  }
  fprintf(stderr, "%s: bridging %s to %s\n", kProg, o.device,
          lcm ? (o.lcm_url[0] ? o.lcm_url : "LCM's default URL") : "nothing (--lcm-url none: count only)");

  ub_bridge b;
  ub_bridge_init(&b, lcm ? ub_lcm_publish : NULL, lcm);
  const int64_t t0 = ub_now_ns();
  const char *ended = "?";
  const int rc = run(&b, &line, &o, &wait_mask, &ended);
  ub_bridge_finish(&b);
  ub_bridge_summary(&b, stdout, ended, (double)(ub_now_ns() - t0) * 1e-9);
  ub_line_close(&line);
  ub_lcm_close(lcm);
  if (!close_stdout() && rc == EXIT_DONE) {
    return EXIT_OUTPUT;
  }
  return rc;
}
