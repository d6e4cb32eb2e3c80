/* rs_tool_capture.c - the capture file of rs485-sniff, read back by
 * rs485-decode --input capture (docs/text-format.md, "Capture file"). Lines,
 * not a binary record, so a capture can be read, cut and diffed like a log. */
#include "rs_tool.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static void cap_err(char *err, size_t cap, const char *fmt, ...) {
  if (err == NULL || cap == 0) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, cap, fmt, ap);
  va_end(ap);
}

/* Length without the trailing newline / carriage return. */
static size_t trimmed_len(const char *line) {
  size_t n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) --n;
  return n;
}

bool rs_capture_is_magic(const char *line) {
  const size_t m = strlen(RS_CAPTURE_MAGIC);
  return line != NULL && trimmed_len(line) == m && strncmp(line, RS_CAPTURE_MAGIC, m) == 0;
}

static int nibble(int c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

int rs_capture_parse_line(const char *line, size_t lineno, rs_capture_rec_t *rec, char *err, size_t errcap) {
  rec->kind = RS_CAPTURE_NOTHING;
  rec->n = 0;
  const size_t len = trimmed_len(line);
  size_t i = 0;
  while (i < len && isspace((unsigned char)line[i])) ++i;
  if (i == len || line[i] == '#') return 0;

  const char *p = &line[i];
  const size_t rest = len - i;
  if (rest > 5 && strncmp(p, "baud ", 5) == 0) {
    char buf[16];
    const size_t nv = rest - 5;
    if (nv == 0 || nv >= sizeof buf) {
      cap_err(err, errcap, "line %zu: bad baud line", lineno);
      return -1;
    }
    memcpy(buf, p + 5, nv);
    buf[nv] = '\0';
    char *end = NULL;
    errno = 0;
    const unsigned long long v = strtoull(buf, &end, 10);
    if (buf[0] == '-' || *end != '\0' || errno != 0 || v < RS_BAUD_MIN || v > RS_BAUD_MAX) {
      cap_err(err, errcap, "line %zu: '%s' is not a baud rate in [%u, %u]", lineno, buf, RS_BAUD_MIN, RS_BAUD_MAX);
      return -1;
    }
    rec->kind = RS_CAPTURE_BAUD;
    rec->baud = (uint32_t)v;
    return 0;
  }
  if (rest > 8 && strncmp(p, "framing ", 8) == 0) {
    char buf[16];
    const size_t nv = rest - 8;
    if (nv >= sizeof buf) {
      cap_err(err, errcap, "line %zu: bad framing line", lineno);
      return -1;
    }
    memcpy(buf, p + 8, nv);
    buf[nv] = '\0';
    if (rs_framing_from_name(buf, &rec->framing) != RS_OK) {
      cap_err(err, errcap, "line %zu: framing '%s' is not raw or framed", lineno, buf);
      return -1;
    }
    rec->kind = RS_CAPTURE_FRAMING;
    return 0;
  }

  /* T_US HEX */
  uint64_t t = 0;
  size_t k = 0;
  while (k < rest && isdigit((unsigned char)p[k])) {
    const uint64_t d = (uint64_t)(p[k] - '0');
    if (t > (UINT64_MAX - d) / 10u) {
      cap_err(err, errcap, "line %zu: time out of range", lineno);
      return -1;
    }
    t = t * 10u + d;
    ++k;
  }
  if (k == 0 || k == rest || p[k] != ' ') {
    cap_err(err, errcap, "line %zu: expected 'T_US HEX', 'baud N', 'framing F' or a '#' comment", lineno);
    return -1;
  }
  ++k;
  const size_t nh = rest - k;
  if (nh == 0 || nh % 2u != 0 || nh / 2u > RS_CAPTURE_CHUNK_MAX) {
    cap_err(err, errcap, "line %zu: want 2..%u hex digits (an even number) after the time", lineno,
            2u * RS_CAPTURE_CHUNK_MAX);
    return -1;
  }
  for (size_t j = 0; j < nh; j += 2) {
    const int hi = nibble((unsigned char)p[k + j]), lo = nibble((unsigned char)p[k + j + 1]);
    if (hi < 0 || lo < 0) {
      cap_err(err, errcap, "line %zu: '%c' is not a hex digit", lineno, hi < 0 ? p[k + j] : p[k + j + 1]);
      return -1;
    }
    rec->bytes[j / 2u] = (uint8_t)(hi * 16 + lo);
  }
  rec->kind = RS_CAPTURE_DATA;
  rec->t_us = t;
  rec->n = nh / 2u;
  return 0;
}

bool rs_capture_write_header(FILE *f, const char *device, uint32_t baud, rs_framing_t framing) {
  return fprintf(f,
                 "%s\n# device %s; T_US = CLOCK_MONOTONIC microseconds when read() returned the bytes\n"
                 "baud %" PRIu32 "\nframing %s\n",
                 RS_CAPTURE_MAGIC, device, baud, rs_framing_name(framing)) > 0;
}

bool rs_capture_write_data(FILE *f, uint64_t t_us, const uint8_t *p, size_t n) {
  static const char kHex[] = "0123456789abcdef";
  char line[RS_CAPTURE_LINE_MAX];
  while (n > 0) {
    const size_t k = n < RS_CAPTURE_CHUNK_MAX ? n : RS_CAPTURE_CHUNK_MAX;
    int at = snprintf(line, sizeof line, "%" PRIu64 " ", t_us);
    if (at < 0) return false;
    size_t pos = (size_t)at;
    for (size_t i = 0; i < k; ++i) {
      line[pos++] = kHex[p[i] >> 4];
      line[pos++] = kHex[p[i] & 15u];
    }
    line[pos++] = '\n';
    if (fwrite(line, 1, pos, f) != pos) return false;
    p += k;
    n -= k;
  }
  return true;
}
