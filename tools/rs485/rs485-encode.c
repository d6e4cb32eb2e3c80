/* rs485-encode: rs485 text syntax on stdin -> capture bytes on stdout. */
#include <stdio.h>
#include <string.h>

#include "rs_tool.h"

static const char *const kProg = "rs485-encode";

static void usage(void) {
  printf("usage: %s [--output hex|bin] [--framing raw|framed] [--allow-implausible]\n"
         "Reads messages in the rs485 text format (docs/text-format.md) on stdin, one per\n"
         "line, and writes them as a capture: hex (one frame per line, default) or bin.\n"
         "  line: CMD SRC>DST [DATA...]   e.g. 0014 00>10 f:90 u:0 f:1.5 u:0x06d60100\n"
         "  DATA: 2 hex digits | f:<float32> | u:<uint32> | h:<int16>; '#' starts a comment\n"
         "  --allow-implausible  write messages that fail validation (for test captures)\n"
         "Exit: 0 ok, 1 bad line (line number on stderr), 2 bad arguments.\n",
         kProg);
}

int main(int argc, char **argv) {
  bool hex = true, allow = false;
  rs_framing_t framing = RS_FRAMING_RAW;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return 0;
    } else if (strcmp(a, "--output") == 0) {
      if (!rs_opt_hexbin(kProg, a, v, &hex)) return 2;
      ++i;
    } else if (strcmp(a, "--framing") == 0) {
      if (!rs_opt_framing(kProg, a, v, &framing)) return 2;
      ++i;
    } else if (strcmp(a, "--allow-implausible") == 0) {
      allow = true;
    } else {
      return rs_usage_error(kProg, "unknown option", a);
    }
  }

  char line[RS_TEXT_LINE_MAX + 2];
  size_t lineno = 0;
  while (fgets(line, sizeof line, stdin) != NULL) {
    ++lineno;
    const size_t len = strlen(line);
    if (len > 0 && line[len - 1] != '\n' && !feof(stdin)) {
      fprintf(stderr, "%s: line %zu: longer than %d characters\n", kProg, lineno, RS_TEXT_LINE_MAX);
      return 1;
    }
    rs_msg_t m;
    char err[160];
    const int r = rs_tool_parse_line(line, &m, err, sizeof err);
    if (r < 0) {
      fprintf(stderr, "%s: line %zu: %s\n", kProg, lineno, err);
      return 1;
    }
    if (r == 0) continue;
    const rs_status_t st = rs_msg_validate(&m);
    if (st != RS_OK && !allow) {
      fprintf(stderr, "%s: line %zu: implausible message (%s); use --allow-implausible to write it\n", kProg,
              lineno, rs_status_name(st));
      return 1;
    }
    uint8_t frame[RS_FRAME_MAX];
    size_t n = 0;
    (void)rs_frame_encode(framing, &m, frame, sizeof frame, &n);
    if (hex) {
      for (size_t i = 0; i < n; ++i) printf(i ? " %02x" : "%02x", frame[i]);
      putchar('\n');
    } else if (fwrite(frame, 1, n, stdout) != n) {
      fprintf(stderr, "%s: write error\n", kProg);
      return 1;
    }
  }
  if (ferror(stdin)) {
    fprintf(stderr, "%s: read error on stdin\n", kProg);
    return 1;
  }
  return fflush(stdout) == 0 ? 0 : 1;
}
