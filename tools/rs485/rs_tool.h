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
 * key=value ...", which parses back to the same message. A leading time
 * "(SECONDS.MICROS) " as rs485-sniff prints it is skipped.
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

/* What the text said beyond the bytes: the first f: token whose value is NaN
 * or +-inf (a float32 written as such is never a value the arm can use). */
typedef struct rs_tool_parse_info {
  int nonfinite_byte;    /* data byte offset of that token, -1 if none */
  char nonfinite_tok[24]; /* the token as written, e.g. "f:nan" */
} rs_tool_parse_info_t;
/* rs_tool_parse_line that also fills *info (may be NULL). */
int rs_tool_parse_line_info(const char *line, rs_msg_t *msg, rs_tool_parse_info_t *info, char *err, size_t errcap);

/* ------------------------------------------------------ value checks
 * rs_tool_values.c: the physical range of what a message asks of the arm,
 * for rs485-encode (docs/text-format.md, "Value checks"):
 *  - no NaN or inf: not in an f: token, nor in a float field of a command to
 *    an actuator (0x10, 0x14, 0x200, 0x208, 0x209, 0x212 .. 0x215);
 *  - joints (0x10 .. 0x15): position_deg within the actuators' range after
 *    start-up, +-JC_ARM_TURN_LIMIT_DEG (positions are not wrapped), and a
 *    torque command (0x14 / 0x200 word 2) within the joint's peak torque
 *    JC_ARM_PEAK_TORQUE_NM (jaco/arm.h, docs/arm.md).
 * Replies (actuator -> host) carry measurements and are checked for the f:
 * tokens only; 0x208's max torque is a limit the actuator clamps to its own
 * peak, so it is not range-checked. */
/* True when m is within range; false with the field, its value and the
 * limit in err. info may be NULL. */
bool rs_tool_check_values(const rs_msg_t *m, const rs_tool_parse_info_t *info, char *err, size_t errcap);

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

/* Exit code of rs485-encode, -decode, -budget and -roundtrip when stdout
 * cannot be written (a full disk, /dev/full, an I/O error): their output is
 * lost, which must not look like success. */
#define RS_TOOL_EXIT_WRITE 3
/* Flushes and closes stdout. False, with "<prog>: cannot write stdout: why"
 * on stderr, when that or any earlier write to it failed. */
bool rs_tool_close_stdout(const char *prog);
/* Flushes stdout; false with the same message when a write failed so far
 * (for tools that go on writing, to stop at the first failure). */
bool rs_tool_flush_stdout(const char *prog);

/* Stats summary line "# summary: bytes N messages N skipped N ...". */
void rs_tool_summary(FILE *f, const rs_stream_stats_t *st, bool json);

/* ------------------------------------------------------ capture files
 * rs_tool_capture.c. The capture file of rs485-sniff --capture, read by
 * rs485-decode --input capture (docs/text-format.md, "Capture file"):
 *   # rs485-capture 1          first line, exactly (format and version)
 *   # any comment
 *   baud 3000000               the rate the bytes were received at
 *   framing raw                the framing the sniffer decoded them with
 *   T_US HEX                   one read(): CLOCK_MONOTONIC microseconds when
 *                              read() returned, then its bytes as an even
 *                              number of lower-case hex digits (no spaces)
 */
#define RS_CAPTURE_MAGIC "# rs485-capture 1"
#define RS_CAPTURE_CHUNK_MAX 1024u /* bytes per data line (longer reads split) */
#define RS_CAPTURE_LINE_MAX (2u * RS_CAPTURE_CHUNK_MAX + 64u)

typedef enum rs_capture_kind {
  RS_CAPTURE_NOTHING = 0, /* blank line or comment */
  RS_CAPTURE_BAUD,
  RS_CAPTURE_FRAMING,
  RS_CAPTURE_DATA
} rs_capture_kind_t;

typedef struct rs_capture_rec {
  rs_capture_kind_t kind;
  uint64_t t_us;        /* DATA */
  uint32_t baud;        /* BAUD */
  rs_framing_t framing; /* FRAMING */
  size_t n;             /* DATA: bytes */
  uint8_t bytes[RS_CAPTURE_CHUNK_MAX];
} rs_capture_rec_t;

/* True if line (with or without its newline) is the first line of a capture. */
bool rs_capture_is_magic(const char *line);
/* Parses one line after the first. Returns 0 with rec->kind set, or -1 with
 * a reason naming the line in err. */
int rs_capture_parse_line(const char *line, size_t lineno, rs_capture_rec_t *rec, char *err, size_t errcap);
/* Writes the magic, a comment naming the device, and the baud and framing
 * lines. Returns false on a write error. */
bool rs_capture_write_header(FILE *f, const char *device, uint32_t baud, rs_framing_t framing);
/* Writes n bytes read at t_us as data lines of at most RS_CAPTURE_CHUNK_MAX
 * bytes each. Returns false on a write error. */
bool rs_capture_write_data(FILE *f, uint64_t t_us, const uint8_t *p, size_t n);

/* ------------------------------------------------------ bus listening
 * rs_tool_sniff.c: what rs485-sniff (and rs485-decode on a capture) count
 * about a bus it only listens to: messages per command ID, commands paired
 * with the replies docs/protocol.md says they get, and the time from a
 * command's read() to its first reply's read(). */

/* Replies a command is known to get from the addressed actuator, in order:
 * n_out gets how many are listed, *n_required how many must come (0x14:
 * 0x15 0x16 and optionally 0x17). A NACK (0x3E) answers any of them.
 * Returns false when the sources say nothing about the command's reply. */
bool rs_sniff_expected(uint16_t cmd, uint16_t out[RS_PLAN_MAX_REPLIES], size_t *n_out, size_t *n_required);

#define RS_SNIFF_MAX_IDS 64u     /* distinct command IDs counted by name */
#define RS_SNIFF_GAP_BIN_US 10u  /* reply-gap histogram bin */
#define RS_SNIFF_GAP_BINS 2000u  /* 0 .. 20 ms; later gaps go in the last bin */
#define RS_SNIFF_ADDRS (RS_ADDR_FINGER_LAST - RS_ADDR_JOINT_FIRST + 1u)

typedef struct rs_sniff_pending {
  bool active;        /* a command is waiting for replies */
  bool known;         /* its replies are known (rs_sniff_expected) */
  uint16_t cmd;
  uint64_t t_us;      /* read() time of the command */
  uint64_t chunk;     /* read() sequence number of the command */
  uint8_t next;       /* replies seen so far */
  uint8_t n_exp, n_req;
  uint16_t exp[RS_PLAN_MAX_REPLIES];
} rs_sniff_pending_t;

typedef struct rs_sniff {
  uint16_t id[RS_SNIFF_MAX_IDS];
  uint32_t id_count[RS_SNIFF_MAX_IDS];
  size_t n_ids;
  uint32_t other_ids;          /* messages whose ID did not fit the table */
  uint32_t commands;           /* host -> actuator */
  uint32_t replies;            /* actuator -> host */
  uint32_t answered;           /* commands that got every required reply */
  uint32_t unanswered;         /* commands whose replies were still missing
                                  when the next command to that actuator came
                                  (or at rs_sniff_close) */
  uint32_t no_known_reply;     /* commands whose reply is not documented */
  uint32_t replies_matched;    /* replies expected by the pending command */
  uint32_t replies_unmatched;  /* replies no pending command expected */
  uint32_t nacks;              /* 0x3E answering a pending command */
  uint32_t gap_same_read;      /* first replies read with their command: the
                                  gap is below what the reads resolve */
  uint32_t gap_n;              /* first replies in a later read */
  uint64_t gap_min_us, gap_max_us, gap_sum_us;
  uint32_t gap_hist[RS_SNIFF_GAP_BINS];
  rs_sniff_pending_t pend[RS_SNIFF_ADDRS];
} rs_sniff_t;

void rs_sniff_init(rs_sniff_t *z);
/* One decoded message, read at t_us by read() number chunk. */
void rs_sniff_msg(rs_sniff_t *z, const rs_msg_t *m, uint64_t t_us, uint64_t chunk);
/* End of listening: commands still missing replies count as unanswered. */
void rs_sniff_close(rs_sniff_t *z);
/* Reply-gap percentile (0..100) in us from the histogram (bin upper edge);
 * 0 when no gap was resolved. */
uint64_t rs_sniff_gap_percentile_us(const rs_sniff_t *z, unsigned pct);
/* The summary: rs_tool_summary's line (text) or object members (JSON), then
 * IDs, pairs and reply gaps. t_us is the time of the summary. */
void rs_sniff_summary(FILE *f, const rs_stream_stats_t *st, const rs_sniff_t *z, uint64_t t_us, bool json);

/* Detection score: the share of received bytes that form valid messages
 * (decoded by the rs485_proto stream decoder in one framing), in permille. */
typedef struct rs_scorer {
  rs_stream_t s;
} rs_scorer_t;
void rs_scorer_init(rs_scorer_t *sc, rs_framing_t framing);
void rs_scorer_feed(rs_scorer_t *sc, const uint8_t *p, size_t n);
/* The line was idle (see rs_stream_idle). */
void rs_scorer_idle(rs_scorer_t *sc);
uint32_t rs_scorer_bytes(const rs_scorer_t *sc);
/* msgs_ok * frame size * 1000 / bytes_in; 0 with no bytes. */
uint32_t rs_scorer_permille(const rs_scorer_t *sc);

#ifdef __cplusplus
}
#endif

#endif /* RS485_TOOLS_RS_TOOL_H */
