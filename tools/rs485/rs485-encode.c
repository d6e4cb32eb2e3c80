/* rs485-encode: rs485 text syntax on stdin -> capture bytes on stdout. */
#include <stdio.h>
#include <string.h>

#include "jaco/arm.h"
#include "rs_tool.h"

static const char *const kProg = "rs485-encode";

static void usage(void) {
  printf("usage: %s [--output hex|bin] [--framing raw|framed] [--allow-implausible]\n"
         "                    [--raw]\n"
         "Reads messages in the rs485 text format (docs/text-format.md) on stdin, one per\n"
         "line, and writes them as a capture: hex (one frame per line, default) or bin.\n"
         "  line: CMD SRC>DST [DATA...]   e.g. 0014 00>10 f:90 u:0 f:1.5 u:0x06d60100\n"
         "  DATA: 2 hex digits | f:<float32> | u:<uint32> | h:<int16>; '#' starts a comment\n"
         "Each line's values are checked before it is written (docs/text-format.md,\n"
         "\"Value checks\"): no f:nan or f:inf anywhere, no NaN/inf in a command's float\n"
         "fields, and for the joints 0x10..0x15 positions within +-%.0f deg (+-%.1f turns)\n"
         "and torque commands within the joint's peak (%.1f Nm joints 1-3, %.1f Nm joints\n"
         "4-6; jaco/arm.h).\n"
         "  --allow-implausible  write messages that fail validation (for test captures)\n"
         "  --raw                write anything (bad values and implausible messages) with a\n"
         "                       warning on stderr for each\n"
         "Exit: 0 ok, 1 bad line (syntax or implausible message; line number on stderr),\n"
         "2 bad arguments or a value out of range (line and field on stderr; nothing after\n"
         "it is written), 3 stdout could not be written.\n",
         kProg, JC_ARM_TURN_LIMIT_DEG, JC_ARM_TURN_LIMIT, JC_ARM_PEAK_TORQUE_BIG_NM, JC_ARM_PEAK_TORQUE_SMALL_NM);
}

int main(int argc, char **argv) {
  bool hex = true, allow = false, raw = false;
  rs_framing_t framing = RS_FRAMING_RAW;
  for (int i = 1; i < argc; ++i) {
    const char *a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage();
      return rs_tool_close_stdout(kProg) ? 0 : RS_TOOL_EXIT_WRITE;
    } else if (strcmp(a, "--output") == 0) {
      if (!rs_opt_hexbin(kProg, a, v, &hex)) return 2;
      ++i;
    } else if (strcmp(a, "--framing") == 0) {
      if (!rs_opt_framing(kProg, a, v, &framing)) return 2;
      ++i;
    } else if (strcmp(a, "--allow-implausible") == 0) {
      allow = true;
    } else if (strcmp(a, "--raw") == 0) {
      raw = true;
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
    rs_tool_parse_info_t info;
    char err[200];
    const int r = rs_tool_parse_line_info(line, &m, &info, err, sizeof err);
    if (r < 0) {
      fprintf(stderr, "%s: line %zu: %s\n", kProg, lineno, err);
      return 1;
    }
    if (r == 0) continue;
    const rs_status_t st = rs_msg_validate(&m);
    if (st != RS_OK && raw) {
      fprintf(stderr, "%s: line %zu: warning: implausible message (%s) written (--raw)\n", kProg, lineno,
              rs_status_name(st));
    } else if (st != RS_OK && !allow) {
      fprintf(stderr, "%s: line %zu: implausible message (%s); use --allow-implausible to write it\n", kProg,
              lineno, rs_status_name(st));
      return 1;
    }
    if (!rs_tool_check_values(&m, &info, err, sizeof err)) {
      if (!raw) {
        fprintf(stderr, "%s: line %zu: %s; use --raw to write it anyway\n", kProg, lineno, err);
        return 2;
      }
      fprintf(stderr, "%s: line %zu: warning: %s; written (--raw)\n", kProg, lineno, err);
    }
    uint8_t frame[RS_FRAME_MAX];
    size_t n = 0;
    (void)rs_frame_encode(framing, &m, frame, sizeof frame, &n);
    if (hex) {
      for (size_t i = 0; i < n; ++i) printf(i ? " %02x" : "%02x", frame[i]);
      putchar('\n');
    } else {
      (void)fwrite(frame, 1, n, stdout);
    }
    /* A write that failed (buffered or not) stops the run: later lines would be lost too. */
    if (ferror(stdout)) {
      (void)rs_tool_close_stdout(kProg);
      return RS_TOOL_EXIT_WRITE;
    }
  }
  if (ferror(stdin)) {
    fprintf(stderr, "%s: read error on stdin\n", kProg);
    return 1;
  }
  return rs_tool_close_stdout(kProg) ? 0 : RS_TOOL_EXIT_WRITE;
}
