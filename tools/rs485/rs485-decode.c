/* rs485-decode: capture on stdin -> one line (or JSON object) per message. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-decode";

static void usage(void) {
  printf("usage: %s [--input hex|bin|capture] [--framing raw|framed] [--json] [--reply-flag-word none|1]\n"
         "       [--strict] [--idle-ms N]\n"
         "Reads a bus capture on stdin and prints one line per valid message in the\n"
         "rs485 text format (docs/text-format.md), then a summary of bad bytes.\n"
         "  --input hex     hex digits, any whitespace, '#' comments (default)\n"
         "  --input bin     raw bytes, e.g. from a USB-RS485 dongle in listen-only mode\n"
         "  --input capture rs485-sniff --capture file: timed reads; each message gets its\n"
         "                  time as rs485-sniff prints it, the summary adds pairs and reply\n"
         "                  gaps; the capture's framing line applies unless --framing is given\n"
         "  --idle-ms N     capture: a pause of N ms between reads realigns (default 20; 0 off)\n"
         "  --framing F     raw (default: bare 20-byte messages) or framed (sync+len+CRC)\n"
         "  --json          one {\"msg\":{...}} line per message (docs/text-format.md),\n"
         "                  then {\"summary\":{...}}\n"
         "  --reply-flag-word W  0x14 reply-count flag word: none (default) or 1\n"
         "  --strict        exit 1 if any byte was skipped\n"
         "Exit: 0 ok, 1 bad input (or skipped bytes with --strict), 2 bad arguments,\n"
         "3 stdout could not be written (the decode stops there).\n",
         kProg);
}

/* Exit code when emitting failed: the stdout write error, or 1 (a message that
 * cannot be formatted, already reported). */
static int emit_failed(void) {
  if (!ferror(stdout)) return 1;
  (void)rs_tool_close_stdout(kProg);
  return RS_TOOL_EXIT_WRITE;
}

/* One message: its text line, or with --json the log line {"msg":<JSON object>}
 * (docs/text-format.md; a tool with a clock adds "t" to the same envelope). */
static bool emit(const rs_msg_t *m, const rs_codec_cfg_t *cfg, bool json) {
  char line[RS_TEXT_JSON_MAX > RS_TEXT_LINE_MAX ? RS_TEXT_JSON_MAX : RS_TEXT_LINE_MAX];
  const rs_status_t st = json ? rs_text_json(m, cfg, line, sizeof line, NULL)
                              : rs_text_line(m, cfg, true, line, sizeof line, NULL);
  if (st != RS_OK) {
    fprintf(stderr, "%s: cannot format a message: %s\n", kProg, rs_status_name(st));
    return false;
  }
  if (json) {
    printf("{\"msg\":%s}\n", line);
  } else {
    puts(line);
  }
  return !ferror(stdout);
}

static bool feed(rs_stream_t *s, const uint8_t *p, size_t n, const rs_codec_cfg_t *cfg, bool json) {
  rs_msg_t out[16];
  while (n > 0) {
    size_t used = 0, k = 0;
    if (rs_stream_feed(s, p, n, out, 16, &used, &k) != RS_OK) return true;
    for (size_t i = 0; i < k; ++i)
      if (!emit(&out[i], cfg, json)) return false;
    p += used;
    n -= used;
  }
  return true;
}

/* A message of a capture: prefixed by its read() time as rs485-sniff prints it. */
static bool emit_timed(const rs_msg_t *m, const rs_codec_cfg_t *cfg, bool json, uint64_t t_us) {
  char line[RS_TEXT_JSON_MAX > RS_TEXT_LINE_MAX ? RS_TEXT_JSON_MAX : RS_TEXT_LINE_MAX];
  const rs_status_t st = json ? rs_text_json(m, cfg, line, sizeof line, NULL)
                              : rs_text_line(m, cfg, true, line, sizeof line, NULL);
  if (st != RS_OK) {
    fprintf(stderr, "%s: cannot format a message: %s\n", kProg, rs_status_name(st));
    return false;
  }
  if (json) printf("{\"t_us\":%" PRIu64 ",\"msg\":%s}\n", t_us, line);
  else printf("(%" PRIu64 ".%06" PRIu64 ") %s\n", t_us / 1000000u, t_us % 1000000u, line);
  return !ferror(stdout);
}

/* --input capture: timed reads from rs485-sniff --capture. The same idle
 * rule and pairing as the live sniffer, so both print the same lines. */
static int decode_capture(rs_framing_t framing, bool framing_given, const rs_codec_cfg_t *cfg, bool json,
                          uint32_t idle_ms, bool strict) {
  static char line[RS_CAPTURE_LINE_MAX + 2];
  static rs_capture_rec_t rec;
  static rs_sniff_t z;
  rs_sniff_init(&z);
  rs_stream_t s;
  (void)rs_stream_init(&s, framing);
  size_t lineno = 0;
  uint64_t last = 0, chunk = 0;
  bool data_seen = false;
  while (fgets(line, sizeof line, stdin) != NULL) {
    ++lineno;
    const size_t len = strlen(line);
    if (len == sizeof line - 1 && line[len - 1] != '\n') {
      fprintf(stderr, "%s: line %zu: longer than %u characters\n", kProg, lineno, RS_CAPTURE_LINE_MAX);
      return 1;
    }
    if (lineno == 1) {
      if (!rs_capture_is_magic(line)) {
        fprintf(stderr, "%s: not a capture: the first line must be '%s'\n", kProg, RS_CAPTURE_MAGIC);
        return 1;
      }
      continue;
    }
    char err[160];
    if (rs_capture_parse_line(line, lineno, &rec, err, sizeof err) < 0) {
      fprintf(stderr, "%s: %s\n", kProg, err);
      return 1;
    }
    if (rec.kind == RS_CAPTURE_FRAMING) {
      if (data_seen) {
        fprintf(stderr, "%s: line %zu: the framing changes after data\n", kProg, lineno);
        return 1;
      }
      if (!framing_given) (void)rs_stream_init(&s, rec.framing);
    } else if (rec.kind == RS_CAPTURE_BAUD) {
      rs_stream_idle(&s); /* bytes at another rate do not continue a message */
    } else if (rec.kind == RS_CAPTURE_DATA) {
      data_seen = true;
      ++chunk;
      if (idle_ms && last && rec.t_us > last && rec.t_us - last > (uint64_t)idle_ms * 1000u) rs_stream_idle(&s);
      last = rec.t_us;
      for (size_t i = 0; i < rec.n; ++i) {
        rs_msg_t m;
        if (!rs_stream_push(&s, rec.bytes[i], &m)) continue;
        if (!emit_timed(&m, cfg, json, rec.t_us)) return emit_failed();
        rs_sniff_msg(&z, &m, rec.t_us, chunk);
      }
    }
  }
  if (ferror(stdin)) {
    fprintf(stderr, "%s: read error on stdin\n", kProg);
    return 1;
  }
  if (lineno == 0) {
    fprintf(stderr, "%s: empty input: not a capture\n", kProg);
    return 1;
  }
  rs_stream_finish(&s);
  rs_sniff_close(&z);
  rs_sniff_summary(stdout, rs_stream_get_stats(&s), &z, last, json);
  if (!rs_tool_close_stdout(kProg)) return RS_TOOL_EXIT_WRITE;
  return strict && s.stats.bytes_skipped > 0 ? 1 : 0;
}

int main(int argc, char **argv) {
  bool hex = true, json = false, strict = false, capture = false, framing_given = false;
  uint32_t idle_ms = 20;
  rs_framing_t framing = RS_FRAMING_RAW;
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return rs_tool_close_stdout(kProg) ? 0 : RS_TOOL_EXIT_WRITE;
    } else if (strcmp(a, "--input") == 0) {
      capture = v != NULL && strcmp(v, "capture") == 0;
      if (!capture && !rs_opt_hexbin(kProg, a, v, &hex)) return 2;
      ++i;
    } else if (strcmp(a, "--framing") == 0) {
      if (!rs_opt_framing(kProg, a, v, &framing)) return 2;
      framing_given = true;
      ++i;
    } else if (strcmp(a, "--idle-ms") == 0) {
      if (!rs_opt_u32(kProg, a, v, 0, 60000, &idle_ms)) return 2;
      ++i;
    } else if (strcmp(a, "--reply-flag-word") == 0) {
      if (v == NULL) return rs_usage_error(kProg, "missing value (none or 1)", a);
      if (strcmp(v, "none") == 0) cfg.reply_flag_word = RS_REPLY_FLAG_NONE;
      else if (strcmp(v, "1") == 0) cfg.reply_flag_word = 1;
      else return rs_usage_error(kProg, "value must be none or 1", a);
      ++i;
    } else if (strcmp(a, "--json") == 0) {
      json = true;
    } else if (strcmp(a, "--strict") == 0) {
      strict = true;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
  }

  if (capture) return decode_capture(framing, framing_given, &cfg, json, idle_ms, strict);

  rs_stream_t s;
  (void)rs_stream_init(&s, framing);
  rs_hexin_t hx;
  rs_hexin_init(&hx);
  char in[4096];
  uint8_t bytes[4096];
  size_t n;
  while ((n = fread(in, 1, sizeof in, stdin)) > 0) {
    if (hex) {
      char err[128];
      const long nb = rs_hexin_feed(&hx, in, n, bytes, err, sizeof err);
      if (nb < 0) {
        fprintf(stderr, "%s: %s\n", kProg, err);
        return 1;
      }
      if (!feed(&s, bytes, (size_t)nb, &cfg, json)) return emit_failed();
    } else if (!feed(&s, (const uint8_t *)in, n, &cfg, json)) {
      return emit_failed();
    }
  }
  if (ferror(stdin)) {
    fprintf(stderr, "%s: read error on stdin\n", kProg);
    return 1;
  }
  if (hex) {
    char err[128];
    if (rs_hexin_end(&hx, err, sizeof err) < 0) {
      fprintf(stderr, "%s: %s\n", kProg, err);
      return 1;
    }
  }
  rs_stream_finish(&s);
  rs_tool_summary(stdout, rs_stream_get_stats(&s), json);
  if (!rs_tool_close_stdout(kProg)) return RS_TOOL_EXIT_WRITE;
  return strict && s.stats.bytes_skipped > 0 ? 1 : 0;
}
