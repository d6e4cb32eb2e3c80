/* rs485-decode: capture on stdin -> one line (or JSON object) per message. */
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-decode";

static void usage(void) {
  printf("usage: %s [--input hex|bin] [--framing raw|framed] [--json] [--reply-flag-word none|1] [--strict]\n"
         "Reads a bus capture on stdin and prints one line per valid message in the\n"
         "rs485 text format (docs/text-format.md), then a summary of bad bytes.\n"
         "  --input hex     hex digits, any whitespace, '#' comments (default)\n"
         "  --input bin     raw bytes, e.g. from a USB-RS485 dongle in listen-only mode\n"
         "  --framing F     raw (default: bare 20-byte messages) or framed (sync+len+CRC)\n"
         "  --json          one {\"msg\":{...}} line per message (docs/text-format.md),\n"
         "                  then {\"summary\":{...}}\n"
         "  --reply-flag-word W  0x14 reply-count flag word: none (default) or 1\n"
         "  --strict        exit 1 if any byte was skipped\n"
         "Exit: 0 ok, 1 bad input (or skipped bytes with --strict), 2 bad arguments.\n",
         kProg);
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
  return true;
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

int main(int argc, char **argv) {
  bool hex = true, json = false, strict = false;
  rs_framing_t framing = RS_FRAMING_RAW;
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return 0;
    } else if (strcmp(a, "--input") == 0) {
      if (!rs_opt_hexbin(kProg, a, v, &hex)) return 2;
      ++i;
    } else if (strcmp(a, "--framing") == 0) {
      if (!rs_opt_framing(kProg, a, v, &framing)) return 2;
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
      if (!feed(&s, bytes, (size_t)nb, &cfg, json)) return 1;
    } else if (!feed(&s, (const uint8_t *)in, n, &cfg, json)) {
      return 1;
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
  return strict && s.stats.bytes_skipped > 0 ? 1 : 0;
}
