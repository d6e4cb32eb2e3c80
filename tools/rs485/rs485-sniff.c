/* rs485-sniff: listen-only live decoder of the actuator bus on a USB-RS485
 * dongle. Never writes a byte to the line (there is no write call in this
 * program); timestamps each read, prints each message in the text format,
 * pairs commands with replies, and can find the baud and framing itself. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "jaco/port/clock.h"
#include "jaco/port/posix/serial.h"
#include "rs_tool.h"

static const char *const kProg = "rs485-sniff";

enum {
  EXIT_LOST = 1,      /* the device went away while listening */
  EXIT_USAGE = 2,     /* bad arguments */
  EXIT_DEVICE = 3,    /* the device could not be opened or set up */
  EXIT_CAPTURE = 4,   /* the capture file cannot be created or written */
  EXIT_DETECT = 5,    /* --baud/--framing auto: no candidate scored enough */
  EXIT_OUTPUT = 6     /* stdout could not be written (the decoded lines are lost) */
};

#define MAX_CANDIDATES 32
static const uint32_t kDefaultCandidates[] = {115200,  230400,  460800,  500000,  921600,  1000000, 1500000,
                                              2000000, 2500000, 3000000, 4000000, 6000000, 8000000, 12000000};

typedef struct {
  const char *device, *capture;
  bool baud_auto, framing_auto, json;
  uint32_t baud;
  rs_framing_t framing;
  uint32_t cand[MAX_CANDIDATES];
  size_t n_cand;
  uint32_t window_ms, min_score, summary_s, duration_s, idle_ms;
} opts_t;

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static void usage(void) {
  printf(
      "usage: %s --device PATH --baud N|auto [--framing raw|framed|auto] [options]\n"
      "Listens to the actuator bus through a USB-RS485 dongle and prints every message in the\n"
      "rs485 text format (docs/text-format.md), prefixed by its time \"(SECONDS.MICROS)\", then a\n"
      "summary every --summary-every seconds and at exit (SIGINT/SIGTERM). It never writes to the\n"
      "line (listen-only; wiring in docs/protocol.md, \"Sniffing the bus\").\n"
      "  --device PATH        tty of the dongle (/dev/ttyUSB0); opened raw 8N1, exclusive\n"
      "  --baud N|auto        bit/s, 1200 .. 12000000, through termios2/BOTHER (any integer rate the\n"
      "                       UART makes), or\n"
      "                       auto: listen --window-ms at each candidate and keep the best\n"
      "  --baud-candidates L  comma-separated rates for --baud auto (default 115200,230400,\n"
      "                       460800,500000,921600,1000000,1500000,2000000,2500000,3000000,\n"
      "                       4000000,6000000,8000000,12000000: common FTDI rates)\n"
      "  --framing F          raw (default), framed, or auto (score both)\n"
      "  --window-ms N        detection window per candidate (default 500)\n"
      "  --min-score P        least score (permille) a detection must reach (default 500)\n"
      "  --json               one {\"t_us\":T,\"msg\":{...}} line per message, summaries as JSON\n"
      "  --capture FILE       also write the raw bytes with their times (rs485-decode --input\n"
      "                       capture reads it; format in docs/text-format.md)\n"
      "  --summary-every S    seconds between rolling summaries (default 10; 0: only at exit)\n"
      "  --duration S         stop after S seconds (default 0: until SIGINT)\n"
      "  --idle-ms N          a pause of N ms between reads realigns the decoder (default 20; 0 off)\n"
      "Detection score: the share of received bytes that form valid messages (rs485_proto's\n"
      "stream decoder), per candidate baud and framing; all scores go to stderr.\n"
      "Time stamps: CLOCK_MONOTONIC when read() returned, in microseconds. A USB dongle delivers\n"
      "bytes in USB frames (1 ms at full speed, 125 us at high speed), and an FTDI chip sends\n"
      "them only when its latency timer expires or its buffer fills (16 ms by default, 1 ms\n"
      "with config/udev/99-jaco-ftdi.rules): gaps shorter than that are not seen, and replies\n"
      "read with their command count as \"same read\". Exact bus timing needs a logic analyser.\n"
      "Exit: 0 ok, 1 device lost while listening, 2 bad arguments, 3 device error (missing, not\n"
      "a tty, rate rejected), 4 capture file cannot be created or written, 5 detection found no\n"
      "candidate scoring --min-score, 6 stdout could not be written (listening stops there).\n",
      kProg);
}

static bool parse_candidates(const char *v, opts_t *o) {
  if (v == NULL) return false;
  char buf[512];
  if (strlen(v) >= sizeof buf) return false;
  strcpy(buf, v);
  o->n_cand = 0;
  for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (o->n_cand == MAX_CANDIDATES) return false;
    if (!rs_opt_u32(kProg, "--baud-candidates", tok, RS_BAUD_MIN, RS_BAUD_MAX, &o->cand[o->n_cand])) return false;
    o->n_cand++;
  }
  return o->n_cand > 0;
}

/* Returns -1 when the options are good, else the exit code. */
static int parse_args(int argc, char **argv, opts_t *o) {
  memset(o, 0, sizeof *o);
  o->framing = RS_FRAMING_RAW;
  o->window_ms = 500;
  o->min_score = 500;
  o->summary_s = 10;
  o->idle_ms = 20;
  o->n_cand = sizeof kDefaultCandidates / sizeof kDefaultCandidates[0];
  memcpy(o->cand, kDefaultCandidates, sizeof kDefaultCandidates);
  bool have_baud = false;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    bool ok = true, takes = true;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return rs_tool_close_stdout(kProg) ? 0 : EXIT_OUTPUT;
    } else if (strcmp(a, "--device") == 0) {
      if (v == NULL || v[0] == '\0') return rs_usage_error(kProg, "missing path", a);
      o->device = v;
    } else if (strcmp(a, "--baud") == 0) {
      if (v != NULL && strcmp(v, "auto") == 0) o->baud_auto = true;
      else ok = rs_opt_u32(kProg, a, v, RS_BAUD_MIN, RS_BAUD_MAX, &o->baud);
      have_baud = true;
    } else if (strcmp(a, "--baud-candidates") == 0) {
      if (!parse_candidates(v, o)) return rs_usage_error(kProg, "want a comma-separated list of 1..32 rates", a);
    } else if (strcmp(a, "--framing") == 0) {
      if (v != NULL && strcmp(v, "auto") == 0) o->framing_auto = true;
      else if (v == NULL || rs_framing_from_name(v, &o->framing) != RS_OK)
        return rs_usage_error(kProg, "want raw, framed or auto", a);
    } else if (strcmp(a, "--capture") == 0) {
      if (v == NULL || v[0] == '\0') return rs_usage_error(kProg, "missing file name", a);
      o->capture = v;
    } else if (strcmp(a, "--window-ms") == 0) {
      ok = rs_opt_u32(kProg, a, v, 10, 60000, &o->window_ms);
    } else if (strcmp(a, "--min-score") == 0) {
      ok = rs_opt_u32(kProg, a, v, 0, 1000, &o->min_score);
    } else if (strcmp(a, "--summary-every") == 0) {
      ok = rs_opt_u32(kProg, a, v, 0, 86400, &o->summary_s);
    } else if (strcmp(a, "--duration") == 0) {
      ok = rs_opt_u32(kProg, a, v, 0, 86400 * 365, &o->duration_s);
    } else if (strcmp(a, "--idle-ms") == 0) {
      ok = rs_opt_u32(kProg, a, v, 0, 60000, &o->idle_ms);
    } else if (strcmp(a, "--json") == 0) {
      o->json = true;
      takes = false;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
    if (!ok) return EXIT_USAGE;
    if (takes) ++i;
  }
  if (o->device == NULL) return rs_usage_error(kProg, "required (the dongle's tty)", "--device");
  if (!have_baud) return rs_usage_error(kProg, "required (a rate or auto)", "--baud");
  return -1;
}

/* The capture file must be creatable before the device is touched. */
static bool capture_path_ok(const char *path) {
  struct stat st;
  if (stat(path, &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      errno = EISDIR;
      return false;
    }
    return access(path, W_OK) == 0;
  }
  if (errno != ENOENT) return false;
  char dir[4096];
  if (strlen(path) >= sizeof dir) {
    errno = ENAMETOOLONG;
    return false;
  }
  strcpy(dir, path);
  char *slash = strrchr(dir, '/');
  if (slash == NULL) strcpy(dir, ".");
  else if (slash == dir) dir[1] = '\0';
  else *slash = '\0';
  return access(dir, W_OK | X_OK) == 0;
}

static uint64_t now_us(void) { return (uint64_t)port_clock_now_ns() / 1000u; }

/* Listens for window_ms at the port's current rate and scores each framing. */
static port_status_t score_window(port_serial_t *ser, const opts_t *o, rs_scorer_t sc[2]) {
  rs_scorer_init(&sc[0], RS_FRAMING_RAW);
  rs_scorer_init(&sc[1], RS_FRAMING_FRAMED);
  const int64_t end = port_clock_now_ns() + (int64_t)o->window_ms * 1000000LL;
  uint64_t last = 0;
  uint8_t buf[4096];
  while (!g_stop && port_clock_now_ns() < end) {
    size_t got = 0;
    const port_status_t st = port_serial_read_until(ser, buf, sizeof buf, 1, end, &got);
    const uint64_t t = now_us();
    if (got > 0) {
      for (int k = 0; k < 2; ++k) {
        if (o->idle_ms && last && t - last > (uint64_t)o->idle_ms * 1000u) rs_scorer_idle(&sc[k]);
        rs_scorer_feed(&sc[k], buf, got);
      }
      last = t;
    }
    if (st != PORT_OK && st != PORT_ERR_TIMEOUT) return st;
  }
  return PORT_OK;
}

/* --baud auto / --framing auto: scores every candidate, leaves the port at
 * the winner. Returns -1 when detected, else the exit code. */
static int detect(port_serial_t *ser, opts_t *o) {
  const uint32_t fixed[1] = {o->baud};
  const uint32_t *cand = o->baud_auto ? o->cand : fixed;
  const size_t n = o->baud_auto ? o->n_cand : 1;
  uint32_t best_pm = 0, second_pm = 0, best_baud = 0;
  rs_framing_t best_f = o->framing;
  bool any = false;
  for (size_t i = 0; i < n && !g_stop; ++i) {
    port_status_t st = port_serial_set_baud(ser, cand[i]);
    if (st != PORT_OK) {
      fprintf(stderr, "%s: score baud %" PRIu32 ": rate rejected (%s), skipped\n", kProg, cand[i],
              port_status_str(st));
      continue;
    }
    rs_scorer_t sc[2];
    st = score_window(ser, o, sc);
    if (st != PORT_OK) {
      fprintf(stderr, "%s: %s: %s while scoring\n", kProg, o->device, port_status_str(st));
      return EXIT_LOST;
    }
    const uint32_t pm[2] = {rs_scorer_permille(&sc[0]), rs_scorer_permille(&sc[1])};
    fprintf(stderr, "%s: score baud %" PRIu32 " bytes %" PRIu32 ":", kProg, cand[i], rs_scorer_bytes(&sc[0]));
    for (int k = 0; k < 2; ++k) {
      const rs_framing_t f = k ? RS_FRAMING_FRAMED : RS_FRAMING_RAW;
      if (!o->framing_auto && f != o->framing) continue;
      fprintf(stderr, " %s %" PRIu32 ".%01" PRIu32 " %%", rs_framing_name(f), pm[k] / 10u, pm[k] % 10u);
      /* Ties go to framed (a CRC is stronger evidence than a plausible header)
       * and then to the earlier candidate. */
      if (!any || pm[k] > best_pm || (pm[k] == best_pm && f == RS_FRAMING_FRAMED && best_f == RS_FRAMING_RAW)) {
        if (any) second_pm = best_pm;
        best_pm = pm[k];
        best_baud = cand[i];
        best_f = f;
        any = true;
      } else if (pm[k] > second_pm) {
        second_pm = pm[k];
      }
    }
    fputc('\n', stderr);
  }
  if (g_stop) return 0;
  if (!any || best_pm < o->min_score) {
    fprintf(stderr, "%s: no candidate reached %" PRIu32 " permille of bytes in valid messages: check wiring "
            "(A/B), power and the candidate list\n", kProg, o->min_score);
    return EXIT_DETECT;
  }
  fprintf(stderr, "%s: detected baud %" PRIu32 " framing %s (score %" PRIu32 " permille, runner-up %" PRIu32 ")\n",
          kProg, best_baud, rs_framing_name(best_f), best_pm, second_pm);
  o->baud = best_baud;
  o->framing = best_f;
  if (port_serial_set_baud(ser, best_baud) != PORT_OK) return EXIT_DEVICE;
  return -1;
}

static bool emit(const rs_msg_t *m, const rs_codec_cfg_t *cfg, uint64_t t_us, bool json) {
  char line[RS_TEXT_JSON_MAX > RS_TEXT_LINE_MAX ? RS_TEXT_JSON_MAX : RS_TEXT_LINE_MAX];
  const rs_status_t st = json ? rs_text_json(m, cfg, line, sizeof line, NULL)
                              : rs_text_line(m, cfg, true, line, sizeof line, NULL);
  if (st != RS_OK) return false;
  if (json) printf("{\"t_us\":%" PRIu64 ",\"msg\":%s}\n", t_us, line);
  else printf("(%" PRIu64 ".%06" PRIu64 ") %s\n", t_us / 1000000u, t_us % 1000000u, line);
  return true;
}

/* Decodes until a signal, --duration, or the device goes away. */
static int listen_bus(port_serial_t *ser, const opts_t *o, FILE *cap) {
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  rs_stream_t s;
  (void)rs_stream_init(&s, o->framing);
  static rs_sniff_t z; /* 8 KB of histogram: not on the stack */
  rs_sniff_init(&z);
  const int64_t t0 = port_clock_now_ns();
  const int64_t end = o->duration_s ? t0 + (int64_t)o->duration_s * 1000000000LL : INT64_MAX;
  int64_t next_summary = o->summary_s ? t0 + (int64_t)o->summary_s * 1000000000LL : INT64_MAX;
  uint64_t last = 0, chunk = 0;
  int rc = 0;
  uint8_t buf[4096];
  while (!g_stop && port_clock_now_ns() < end) {
    int64_t deadline = port_clock_now_ns() + 100000000LL;
    if (deadline > end) deadline = end;
    size_t got = 0;
    const port_status_t st = port_serial_read_until(ser, buf, sizeof buf, 1, deadline, &got);
    const uint64_t t = now_us();
    if (got > 0) {
      ++chunk;
      if (cap != NULL && !rs_capture_write_data(cap, t, buf, got)) {
        fprintf(stderr, "%s: %s: write failed: %s\n", kProg, o->capture, strerror(errno));
        rc = EXIT_CAPTURE;
        break;
      }
      if (o->idle_ms && last && t - last > (uint64_t)o->idle_ms * 1000u) rs_stream_idle(&s);
      last = t;
      for (size_t i = 0; i < got; ++i) {
        rs_msg_t m;
        if (!rs_stream_push(&s, buf[i], &m)) continue;
        (void)emit(&m, &cfg, t, o->json);
        rs_sniff_msg(&z, &m, t, chunk);
      }
      if (!rs_tool_flush_stdout(kProg)) {
        rc = EXIT_OUTPUT;
        break;
      }
    }
    if (st != PORT_OK && st != PORT_ERR_TIMEOUT) {
      fprintf(stderr, "%s: %s: %s\n", kProg, o->device, port_status_str(st));
      rc = EXIT_LOST;
      break;
    }
    if (port_clock_now_ns() >= next_summary) {
      rs_sniff_summary(stdout, rs_stream_get_stats(&s), &z, now_us(), o->json);
      if (!rs_tool_flush_stdout(kProg)) {
        rc = EXIT_OUTPUT;
        break;
      }
      next_summary += (int64_t)o->summary_s * 1000000000LL;
    }
  }
  rs_stream_finish(&s);
  rs_sniff_close(&z);
  if (rc != EXIT_OUTPUT) {
    rs_sniff_summary(stdout, rs_stream_get_stats(&s), &z, now_us(), o->json);
    if (!rs_tool_close_stdout(kProg) && rc == 0) rc = EXIT_OUTPUT;
  }
  return rc;
}

int main(int argc, char **argv) {
  opts_t o;
  const int prc = parse_args(argc, argv, &o);
  if (prc >= 0) return prc;
  if (o.capture != NULL && !capture_path_ok(o.capture)) {
    fprintf(stderr, "%s: --capture %s: cannot write: %s\n", kProg, o.capture, strerror(errno));
    return EXIT_CAPTURE;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  port_serial_t ser;
  const uint32_t open_baud = o.baud_auto ? o.cand[0] : o.baud;
  const port_status_t st = port_serial_open(&ser, o.device, open_baud);
  if (st != PORT_OK) {
    fprintf(stderr, "%s: %s: %s (%s)\n", kProg, o.device, port_status_str(st), strerror(ser.last_errno));
    return EXIT_DEVICE;
  }
  char desc[256];
  port_serial_describe(&ser, desc, sizeof desc);
  fprintf(stderr, "%s: listening on %s: %s\n", kProg, o.device, desc);
  if (o.baud_auto || o.framing_auto) {
    const int drc = detect(&ser, &o);
    if (drc >= 0) {
      port_serial_close(&ser);
      return drc;
    }
  }
  FILE *cap = NULL;
  if (o.capture != NULL) {
    cap = fopen(o.capture, "w");
    if (cap == NULL || !rs_capture_write_header(cap, o.device, o.baud, o.framing)) {
      fprintf(stderr, "%s: --capture %s: %s\n", kProg, o.capture, strerror(errno));
      port_serial_close(&ser);
      return EXIT_CAPTURE;
    }
  }
  int rc = listen_bus(&ser, &o, cap);
  if (cap != NULL && fclose(cap) != 0 && rc == 0) {
    fprintf(stderr, "%s: --capture %s: %s\n", kProg, o.capture, strerror(errno));
    rc = EXIT_CAPTURE;
  }
  port_serial_close(&ser);
  return rc;
}
