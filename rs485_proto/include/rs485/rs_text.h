/*
 * rs_text.h - the one text format of a bus message, shared by every program
 * that prints, logs or replays messages (hostsim's command record, rs485-decode,
 * a bus sniffer, a replayer). The format is a versioned contract, described
 * field by field in docs/text-format.md; RS_TEXT_VERSION names the version.
 *
 * Two forms of one message:
 *   - the text line (rs_text_line), which rs485-encode parses back:
 *       0014 00>10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06  # NAME key=value ...
 *   - the JSON object (rs_text_json), one object without a newline:
 *       {"v":1,"cmd":20,"name":"...","src":0,"dst":16,"words":[...],"fields":{...}}
 *
 * Freestanding C11 like the rest of the library: no printf, no malloc, no
 * globals; every formatter writes into a caller-provided buffer of cap bytes,
 * never past it, always NUL-terminated when cap > 0, and returns a status.
 * On RS_ERR_BUF_TOO_SMALL the buffer holds the NUL-terminated prefix that fit.
 */
#ifndef RS485_RS_TEXT_H
#define RS485_RS_TEXT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rs485/rs_codec.h"
#include "rs485/rs_msg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Version of the format in docs/text-format.md; the JSON object carries it as "v". */
#define RS_TEXT_VERSION 1

/* Buffer sizes that hold every message's text line / JSON object (NUL included). */
#define RS_TEXT_LINE_MAX 512
#define RS_TEXT_JSON_MAX 1024
/* Buffer size that holds any number formatted by rs_text_f32/u32/i32/hex. */
#define RS_TEXT_NUM_MAX 24

/* ------------------------------------------------------------- fields */
/* One decoded field of a message; its key carries the unit (position_deg). */
typedef enum rs_field_kind { RS_FIELD_F32, RS_FIELD_U32, RS_FIELD_I32, RS_FIELD_BOOL, RS_FIELD_STR } rs_field_kind_t;
typedef struct rs_field {
  const char *key;      /* static string, [a-z0-9_A-Z] only */
  rs_field_kind_t kind; /* which of the values below is meant */
  float f;
  uint32_t u;
  int32_t i;
  bool b;
  const char *s; /* static string, [a-z0-9_A-Z] only */
} rs_field_t;

/* Most fields any message decodes to. */
#define RS_TEXT_MAX_FIELDS 16

/* Decoded fields of msg per its command, in a fixed order (none for commands
 * without a typed codec or whose decoder refuses the data). cfg: the 0x14
 * reply-flag word; NULL = rs_codec_cfg_default. Returns the number of fields
 * written (<= cap; 0 when msg or out is NULL). */
size_t rs_text_fields(const rs_msg_t *msg, const rs_codec_cfg_t *cfg, rs_field_t *out, size_t cap);

/* ------------------------------------------------------------- messages */
/* The text line "CCCC SS>DD  b0 b1 b2 b3  b4 ..  b15" (lower-case hex, the
 * 16 data bytes in four word groups), and with with_fields the comment
 * "  # NAME key=value ..." (floats as rs_text_f32, booleans true/false).
 * *len_out (optional) receives the characters written, NUL excluded.
 * RS_ERR_NULL if msg or buf is NULL; RS_ERR_BUF_TOO_SMALL if it did not fit. */
rs_status_t rs_text_line(const rs_msg_t *msg, const rs_codec_cfg_t *cfg, bool with_fields, char *buf, size_t cap,
                         size_t *len_out);

/* The JSON object of docs/text-format.md: "v", "cmd", "name", "src", "dst",
 * "words" (the four little-endian data words as unsigned integers), "fields"
 * (rs_text_fields; non-finite floats as null) and, when a float field is not
 * finite, "nonfinite_words". No newline. Same status and length rules as
 * rs_text_line. */
rs_status_t rs_text_json(const rs_msg_t *msg, const rs_codec_cfg_t *cfg, char *buf, size_t cap, size_t *len_out);

/* ------------------------------------------------------------- numbers */
/* float32 as C's "%.9g" prints it (correctly rounded, ties to even): nine
 * significant digits, which read back (strtof) to the same float. NaN prints
 * "nan", infinities "inf" and "-inf". */
rs_status_t rs_text_f32(float value, char *buf, size_t cap, size_t *len_out);
/* Decimal integers ("%u", "%d"). */
rs_status_t rs_text_u32(uint32_t value, char *buf, size_t cap, size_t *len_out);
rs_status_t rs_text_i32(int32_t value, char *buf, size_t cap, size_t *len_out);
/* Lower-case hex, zero-padded to at least min_digits (1..8), no prefix ("%0*x"). */
rs_status_t rs_text_hex(uint32_t value, unsigned min_digits, char *buf, size_t cap, size_t *len_out);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_TEXT_H */
