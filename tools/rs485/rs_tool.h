/*
 * rs_tool.h - the hosted half of the rs485-* tools: the parser of the text
 * line (the other way of rs_text_line in rs485_proto, docs/text-format.md),
 * hex capture input, the summary line and option helpers. Hosted C.
 *
 *   line := [ CMD SP SRC '>' DST { SP DATA } ] [ '#' comment ]
 *   CMD  := 1..4 hex digits (0014) or a command name (ACK, SEND_ALL_VALUES_1)
 *   SRC, DST := 1..2 hex digits
 *   DATA := 2 hex digits (one byte) | f:<float32> | u:<uint32> | h:<int16>
 *           (little-endian, at most 16 bytes in total; missing bytes are 0)
 * rs485-decode prints rs_text_line's "0014 00>10 <16 bytes in 4 groups>  # NAME
 * key=value ...", which parses back to the same message.
 */
#ifndef RS485_TOOLS_RS_TOOL_H
#define RS485_TOOLS_RS_TOOL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "rs485/rs485.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Parse one text line (at most RS_TEXT_LINE_MAX - 1 characters). Returns 1
 * with *msg filled, 0 for a blank/comment line, -1 with a reason in err. No plausibility check (see rs_msg_validate). */
int rs_tool_parse_line(const char *line, rs_msg_t *msg, char *err, size_t errcap);

/* Streaming hex capture parser: hex digit pairs with any whitespace between
 * bytes; '#' starts a comment to the end of the line. */
typedef struct rs_hexin {
  int hi;        /* pending high nibble or -1 */
  bool comment;  /* inside a comment */
  size_t line;   /* 1-based line number for errors */
} rs_hexin_t;
void rs_hexin_init(rs_hexin_t *h);
/* Convert text to bytes (out must hold len/2 + 1). Returns bytes written or
 * -1 on a bad character (err says which, with its line). */
long rs_hexin_feed(rs_hexin_t *h, const char *text, size_t len, uint8_t *out, char *err, size_t errcap);
/* At end of input: -1 (with err) if a lone hex digit is pending. */
int rs_hexin_end(const rs_hexin_t *h, char *err, size_t errcap);

/* Option helpers: on failure print "<prog>: <opt>: <why>" to stderr and
 * return false; tools then exit 2. */
bool rs_opt_u32(const char *prog, const char *opt, const char *val, uint32_t min, uint32_t max, uint32_t *out);
bool rs_opt_framing(const char *prog, const char *opt, const char *val, rs_framing_t *out);
/* Parses "hex" or "bin" (--input / --output); *hex is true for hex. */
bool rs_opt_hexbin(const char *prog, const char *opt, const char *val, bool *hex);
/* Print "<prog>: <msg>" and a hint to use --help; returns 2 (exit code). */
int rs_usage_error(const char *prog, const char *msg, const char *opt);

/* Stats summary line "# summary: bytes N messages N skipped N ...". */
void rs_tool_summary(FILE *f, const rs_stream_stats_t *st, bool json);

#ifdef __cplusplus
}
#endif

#endif /* RS485_TOOLS_RS_TOOL_H */
