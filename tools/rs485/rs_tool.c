/* rs_tool.c - the hosted half of the rs485 tools: text-line parser, hex
 * capture input, summary and option helpers. */
#include "rs_tool.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void rs_tool_summary(FILE *f, const rs_stream_stats_t *st, bool json) {
  if (f == NULL || st == NULL) return;
  if (json) {
    fprintf(f,
            "{\"summary\":{\"bytes\":%" PRIu32 ",\"messages\":%" PRIu32 ",\"skipped\":%" PRIu32
            ",\"resyncs\":%" PRIu32 ",\"implausible\":%" PRIu32 ",\"crc_failures\":%" PRIu32
            ",\"bad_length\":%" PRIu32 ",\"truncated\":%" PRIu32 "}}\n",
            st->bytes_in, st->msgs_ok, st->bytes_skipped, st->resyncs, st->implausible, st->crc_failures,
            st->bad_length, st->truncated);
  } else {
    fprintf(f,
            "# summary: bytes %" PRIu32 " messages %" PRIu32 " skipped %" PRIu32 " resyncs %" PRIu32
            " implausible %" PRIu32 " crc_failures %" PRIu32 " bad_length %" PRIu32 " truncated %" PRIu32 "\n",
            st->bytes_in, st->msgs_ok, st->bytes_skipped, st->resyncs, st->implausible, st->crc_failures,
            st->bad_length, st->truncated);
  }
}

/* -------------------------------------------------------------- output */
static bool stdout_failed(const char *prog) {
  fprintf(stderr, "%s: cannot write stdout: %s\n", prog, errno != 0 ? strerror(errno) : "write error");
  return false;
}

bool rs_tool_flush_stdout(const char *prog) {
  errno = 0;
  if (fflush(stdout) != 0 || ferror(stdout)) return stdout_failed(prog);
  return true;
}

bool rs_tool_close_stdout(const char *prog) {
  errno = 0;
  /* Buffered lines reach the file only at the flush: a full device shows up here. */
  const bool flushed = fflush(stdout) == 0 && !ferror(stdout);
  const int saved = errno;
  if (fclose(stdout) != 0 || !flushed) {
    if (!flushed) errno = saved;
    return stdout_failed(prog);
  }
  return true;
}

/* ------------------------------------------------------------- parsing */
static void set_err(char *err, size_t cap, const char *fmt, ...) {
  if (err == NULL || cap == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, cap, fmt, ap);
  va_end(ap);
}

static int hexval(int c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

static bool all_hex(const char *s, size_t n) {
  if (n == 0) return false;
  for (size_t i = 0; i < n; ++i)
    if (hexval((unsigned char)s[i]) < 0) return false;
  return true;
}

static unsigned long hex_number(const char *s, size_t n) {
  unsigned long v = 0;
  for (size_t i = 0; i < n; ++i) v = v * 16u + (unsigned long)hexval((unsigned char)s[i]);
  return v;
}

/* Next whitespace-separated token of line[*pos..]; returns its length. */
static size_t next_token(const char *line, size_t *pos, const char **tok) {
  while (line[*pos] != '\0' && isspace((unsigned char)line[*pos])) ++*pos;
  *tok = &line[*pos];
  size_t n = 0;
  while (line[*pos] != '\0' && !isspace((unsigned char)line[*pos])) {
    ++*pos;
    ++n;
  }
  return n;
}

int rs_tool_parse_line(const char *line_in, rs_msg_t *msg, char *err, size_t errcap) {
  return rs_tool_parse_line_info(line_in, msg, NULL, err, errcap);
}

int rs_tool_parse_line_info(const char *line_in, rs_msg_t *msg, rs_tool_parse_info_t *info, char *err,
                            size_t errcap) {
  if (info != NULL) {
    info->nonfinite_byte = -1;
    info->nonfinite_tok[0] = '\0';
  }
  if (line_in == NULL || msg == NULL) {
    set_err(err, errcap, "internal: NULL argument");
    return -1;
  }
  /* Work on a copy with the comment cut off. */
  char line[RS_TEXT_LINE_MAX];
  const size_t len = strlen(line_in);
  if (len >= sizeof line) {
    set_err(err, errcap, "line longer than %d characters", RS_TEXT_LINE_MAX - 1);
    return -1;
  }
  memcpy(line, line_in, len + 1u);
  char *hash = strchr(line, '#');
  if (hash != NULL) *hash = '\0';

  size_t pos = 0;
  /* rs485-sniff's "(SECONDS.MICROS) " prefix: the time is not part of the message. */
  while (line[pos] != '\0' && isspace((unsigned char)line[pos])) ++pos;
  if (line[pos] == '(') {
    const char *close = strchr(&line[pos], ')');
    if (close == NULL) {
      set_err(err, errcap, "'(' of a time prefix without ')'");
      return -1;
    }
    pos = (size_t)(close - line) + 1u;
  }
  const char *tok;
  size_t n = next_token(line, &pos, &tok);
  if (n == 0) return 0;

  /* CMD: hex number or name. */
  uint16_t cmd;
  if (n <= 4 && all_hex(tok, n)) {
    cmd = (uint16_t)hex_number(tok, n);
  } else {
    char name[64];
    if (n >= sizeof name) {
      set_err(err, errcap, "command '%.*s' is neither 1-4 hex digits nor a known name", (int)(n > 40 ? 40 : n), tok);
      return -1;
    }
    memcpy(name, tok, n);
    name[n] = '\0';
    if (rs_cmd_from_name(name, &cmd) != RS_OK) {
      set_err(err, errcap, "command '%s' is neither 1-4 hex digits nor a known name", name);
      return -1;
    }
  }

  /* SRC>DST */
  n = next_token(line, &pos, &tok);
  const char *gt = n > 0 ? memchr(tok, '>', n) : NULL;
  if (gt == NULL) {
    set_err(err, errcap, "expected SRC>DST (e.g. 00>10) after the command");
    return -1;
  }
  const size_t ns = (size_t)(gt - tok), nd = n - ns - 1u;
  if (ns < 1 || ns > 2 || nd < 1 || nd > 2 || !all_hex(tok, ns) || !all_hex(gt + 1, nd)) {
    set_err(err, errcap, "bad address pair '%.*s': want 1-2 hex digits each side of '>'", (int)(n > 20 ? 20 : n), tok);
    return -1;
  }
  (void)rs_msg_init(msg, cmd, (uint8_t)hex_number(tok, ns), (uint8_t)hex_number(gt + 1, nd));

  /* DATA */
  size_t at = 0;
  while ((n = next_token(line, &pos, &tok)) > 0) {
    uint8_t bytes[4];
    size_t nb;
    char val[64];
    if (n >= 2 && tok[1] == ':' && (tok[0] == 'f' || tok[0] == 'u' || tok[0] == 'h')) {
      if (n - 2 == 0 || n - 2 >= sizeof val) {
        set_err(err, errcap, "bad data token '%.*s'", (int)(n > 40 ? 40 : n), tok);
        return -1;
      }
      memcpy(val, tok + 2, n - 2);
      val[n - 2] = '\0';
      char *end = NULL;
      errno = 0;
      if (tok[0] == 'f') {
        const float f = strtof(val, &end);
        if (*end != '\0') {
          set_err(err, errcap, "'%.*s' is not a float32", (int)n, tok);
          return -1;
        }
        if (errno == ERANGE) {
          /* 1e40 would silently become inf: say so (write f:inf or bytes). */
          set_err(err, errcap, "'%.*s' is out of float32 range", (int)n, tok);
          return -1;
        }
        if (!rs_f32_is_finite(f) && info != NULL && info->nonfinite_byte < 0) {
          info->nonfinite_byte = (int)at;
          snprintf(info->nonfinite_tok, sizeof info->nonfinite_tok, "%.*s", (int)n, tok);
        }
        const uint32_t u = rs_f32_to_bits(f);
        for (unsigned k = 0; k < 4; ++k) bytes[k] = (uint8_t)(u >> (8 * k));
        nb = 4;
      } else if (tok[0] == 'u') {
        if (val[0] == '-') {
          set_err(err, errcap, "'%.*s' is not a uint32", (int)n, tok);
          return -1;
        }
        const unsigned long long v = strtoull(val, &end, 0);
        if (*end != '\0' || errno != 0 || v > 0xFFFFFFFFull) {
          set_err(err, errcap, "'%.*s' is not a uint32", (int)n, tok);
          return -1;
        }
        for (unsigned k = 0; k < 4; ++k) bytes[k] = (uint8_t)(v >> (8 * k));
        nb = 4;
      } else {
        const long v = strtol(val, &end, 0);
        if (*end != '\0' || errno != 0 || v < -32768 || v > 32767) {
          set_err(err, errcap, "'%.*s' is not an int16", (int)n, tok);
          return -1;
        }
        const uint16_t u = (uint16_t)(int16_t)v;
        bytes[0] = (uint8_t)(u & 0xFFu);
        bytes[1] = (uint8_t)(u >> 8);
        nb = 2;
      }
    } else if (n == 2 && all_hex(tok, 2)) {
      bytes[0] = (uint8_t)hex_number(tok, 2);
      nb = 1;
    } else {
      set_err(err, errcap, "bad data token '%.*s': want 2 hex digits, f:<float>, u:<uint32> or h:<int16>",
              (int)(n > 40 ? 40 : n), tok);
      return -1;
    }
    if (at + nb > RS_MSG_DATA_SIZE) {
      set_err(err, errcap, "more than %u data bytes", RS_MSG_DATA_SIZE);
      return -1;
    }
    memcpy(&msg->data[at], bytes, nb);
    at += nb;
  }
  return 1;
}

void rs_hexin_init(rs_hexin_t *h) {
  h->hi = -1;
  h->comment = false;
  h->line = 1;
}

long rs_hexin_feed(rs_hexin_t *h, const char *text, size_t len, uint8_t *out, char *err, size_t errcap) {
  long n = 0;
  for (size_t i = 0; i < len; ++i) {
    const int c = (unsigned char)text[i];
    if (c == '\n') {
      h->line++;
      h->comment = false;
      continue;
    }
    if (h->comment) continue;
    if (c == '#') {
      h->comment = true;
      continue;
    }
    if (isspace(c)) continue;
    const int v = hexval(c);
    if (v < 0) {
      set_err(err, errcap, "line %zu: '%c' is not a hex digit", h->line, isprint(c) ? c : '?');
      return -1;
    }
    if (h->hi < 0) {
      h->hi = v;
    } else {
      out[n++] = (uint8_t)(h->hi * 16 + v);
      h->hi = -1;
    }
  }
  return n;
}

int rs_hexin_end(const rs_hexin_t *h, char *err, size_t errcap) {
  if (h->hi >= 0) {
    set_err(err, errcap, "odd number of hex digits at end of input");
    return -1;
  }
  return 0;
}

/* ------------------------------------------------------------- options */
bool rs_opt_u32(const char *prog, const char *opt, const char *val, uint32_t min, uint32_t max, uint32_t *out) {
  if (val == NULL) {
    fprintf(stderr, "%s: %s: missing value\n", prog, opt);
    return false;
  }
  char *end = NULL;
  errno = 0;
  const unsigned long long v = strtoull(val, &end, 10);
  if (val[0] == '\0' || val[0] == '-' || *end != '\0' || errno != 0 || v < min || v > max) {
    fprintf(stderr, "%s: %s: '%s' is not an integer in [%" PRIu32 ", %" PRIu32 "]\n", prog, opt, val, min, max);
    return false;
  }
  *out = (uint32_t)v;
  return true;
}

bool rs_opt_framing(const char *prog, const char *opt, const char *val, rs_framing_t *out) {
  if (val == NULL || rs_framing_from_name(val, out) != RS_OK) {
    fprintf(stderr, "%s: %s: '%s' is not raw or framed\n", prog, opt, val ? val : "");
    return false;
  }
  return true;
}

bool rs_opt_hexbin(const char *prog, const char *opt, const char *val, bool *hex) {
  if (val != NULL && strcmp(val, "hex") == 0) {
    *hex = true;
  } else if (val != NULL && strcmp(val, "bin") == 0) {
    *hex = false;
  } else {
    fprintf(stderr, "%s: %s: '%s' is not hex or bin (see --help)\n", prog, opt, val ? val : "");
    return false;
  }
  return true;
}

int rs_usage_error(const char *prog, const char *msg, const char *opt) {
  if (opt != NULL) {
    fprintf(stderr, "%s: %s: %s (see --help)\n", prog, opt, msg);
  } else {
    fprintf(stderr, "%s: %s (see --help)\n", prog, msg);
  }
  return 2;
}
