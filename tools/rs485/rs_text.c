/* rs_text.c - shared text syntax, fields, JSON and option helpers. */
#include "rs_text.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------- fields */
typedef struct fields {
  rs_field_t *out;
  size_t cap;
  size_t n;
} fields_t;

static void add(fields_t *fs, rs_field_t f) {
  if (fs->n < fs->cap) fs->out[fs->n++] = f;
}
static void add_f(fields_t *fs, const char *k, float v) {
  rs_field_t f = {k, RS_FIELD_F32, v, 0, 0, false, NULL};
  add(fs, f);
}
static void add_u(fields_t *fs, const char *k, uint32_t v) {
  rs_field_t f = {k, RS_FIELD_U32, 0.0f, v, 0, false, NULL};
  add(fs, f);
}
static void add_i(fields_t *fs, const char *k, int32_t v) {
  rs_field_t f = {k, RS_FIELD_I32, 0.0f, 0, v, false, NULL};
  add(fs, f);
}
static void add_b(fields_t *fs, const char *k, bool v) {
  rs_field_t f = {k, RS_FIELD_BOOL, 0.0f, 0, 0, v, NULL};
  add(fs, f);
}
static void add_s(fields_t *fs, const char *k, const char *v) {
  rs_field_t f = {k, RS_FIELD_STR, 0.0f, 0, 0, false, v};
  add(fs, f);
}

static const char *mode_reply_name(uint32_t v) {
  switch (v) {
    case RS_MODE_REPLY_TORQUE: return "torque";
    case RS_MODE_REPLY_POSITION: return "position";
    case RS_MODE_REPLY_NONE: return "none";
    default: return "unknown";
  }
}

size_t rs_text_fields(const rs_msg_t *m, const rs_codec_cfg_t *cfg, rs_field_t *out, size_t cap) {
  fields_t fs = {out, cap, 0};
  if (m == NULL || out == NULL) return 0;
  switch (m->cmd) {
    case RS_CMD_SEND_ACTUALPOSITION:
    case RS_CMD_SEND_ALL_VALUES_1: {
      rs_motion_state_t v;
      if (m->cmd == RS_CMD_SEND_ACTUALPOSITION ? rs_dec_actual_position(m, &v) != RS_OK
                                               : rs_dec_all_values_1(m, &v) != RS_OK)
        break;
      add_f(&fs, "current_A", v.current_A);
      add_f(&fs, "position_deg", v.position_deg);
      add_f(&fs, "velocity_degps", v.velocity_degps);
      add_f(&fs, "torque_Nm", v.torque_Nm);
      break;
    }
    case RS_CMD_GET_POSITION_COMMAND: {
      rs_position_cmd_t v;
      if (rs_dec_position_cmd(m, &v) != RS_OK) break;
      add_f(&fs, "position_deg", v.position_deg);
      add_b(&fs, "words_equal", v.words_equal);
      break;
    }
    case RS_CMD_SEND_POSITION_CURRENT: {
      rs_position_current_t v;
      if (rs_dec_position_current(m, &v) != RS_OK) break;
      add_f(&fs, "word0_f32", v.word_f32[0]);
      add_f(&fs, "word1_f32", v.word_f32[1]);
      add_f(&fs, "word2_f32", v.word_f32[2]);
      add_f(&fs, "word3_f32", v.word_f32[3]);
      break;
    }
    case RS_CMD_GET_POSITION_COMMAND_ALL_VALUES:
    case RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND: {
      rs_pos_torque_cmd_t v;
      if (rs_dec_pos_torque_cmd(m, &v, cfg) != RS_OK) break;
      add_f(&fs, "position_deg", v.position_deg);
      add_f(&fs, "torque_Nm", v.torque_Nm);
      add_u(&fs, "torque_kp", v.torque_kp);
      add_u(&fs, "control_mode", v.control_mode);
      add_u(&fs, "damping", v.damping);
      add_u(&fs, "word1_raw", v.word1_raw);
      if (v.reply_flag_known) add_b(&fs, "extended_reply", v.extended_reply);
      break;
    }
    case RS_CMD_SEND_ALL_VALUES_2: {
      rs_all_values_2_t v;
      if (rs_dec_all_values_2(m, &v) != RS_OK) break;
      add_f(&fs, "pwm_raw", v.pwm_raw);
      add_f(&fs, "optical_position_deg", v.optical_position_deg);
      add_i(&fs, "accel_x_raw", v.accel_raw[0]);
      add_i(&fs, "accel_y_raw", v.accel_raw[1]);
      add_i(&fs, "accel_z_raw", v.accel_raw[2]);
      add_f(&fs, "accel_x_scaled", v.accel_scaled[0]);
      add_f(&fs, "accel_y_scaled", v.accel_scaled[1]);
      add_f(&fs, "accel_z_scaled", v.accel_scaled[2]);
      add_i(&fs, "temperature_raw", v.temperature_raw);
      add_f(&fs, "temperature_degC", v.temperature_degC);
      break;
    }
    case RS_CMD_SEND_ALL_VALUES_3: {
      rs_all_values_3_t v;
      if (rs_dec_all_values_3(m, &v) != RS_OK) break;
      add_u(&fs, "word0_raw", v.word_raw[0]);
      add_u(&fs, "word1_raw", v.word_raw[1]);
      add_u(&fs, "word2_raw", v.word_raw[2]);
      add_u(&fs, "word3_raw", v.word_raw[3]);
      break;
    }
    case RS_CMD_ACK:
    case RS_CMD_NACK: {
      rs_ack_t v;
      if (rs_dec_ack(m, &v, NULL) != RS_OK) break;
      add_u(&fs, "acked_cmd", v.acked_cmd);
      add_s(&fs, "acked_name", v.acked_cmd <= 0xFFFFu ? rs_cmd_name((uint16_t)v.acked_cmd) : "UNKNOWN");
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_SAFETY: {
      rs_torque_safety_t v;
      if (rs_dec_torque_safety(m, &v) != RS_OK) break;
      add_f(&fs, "max_torque_Nm", v.max_torque_Nm);
      add_f(&fs, "safety_factor", v.safety_factor);
      break;
    }
    case RS_CMD_SEND_TORQUE_VALIDATION: {
      rs_torque_validation_t v;
      if (rs_dec_torque_validation(m, &v) != RS_OK) break;
      add_u(&fs, "value", v.value_raw);
      add_b(&fs, "valid", v.valid);
      break;
    }
    case RS_CMD_SWITCH_CONTROL_MODE_REQUEST: {
      uint32_t mode = 0;
      bool known = false;
      if (rs_dec_switch_mode_request(m, &mode, &known) != RS_OK) break;
      add_u(&fs, "mode", mode);
      add_s(&fs, "mode_name", !known ? "unknown" : mode == RS_CTRL_MODE_TORQUE ? "torque" : "position");
      break;
    }
    case RS_CMD_SWITCH_CONTROL_MODE_REPLY: {
      rs_switch_mode_reply_t v;
      if (rs_dec_switch_mode_reply(m, &v) != RS_OK) break;
      add_u(&fs, "value", v.value_raw);
      add_s(&fs, "state", mode_reply_name(v.value_raw));
      break;
    }
    case RS_CMD_REPORT_ERROR: {
      rs_error_report_t v;
      if (rs_dec_error_report(m, &v) != RS_OK) break;
      add_u(&fs, "error_type", v.error_type);
      add_s(&fs, "error_name", rs_error_type_name(v.error_type));
      add_u(&fs, "word0_raw", v.word0_raw);
      break;
    }
    case RS_CMD_CLEAR_FAULT_FLAG: {
      uint32_t e = 0;
      if (rs_dec_clear_fault(m, &e) != RS_OK) break;
      add_u(&fs, "error_type", e);
      add_s(&fs, "error_name", rs_error_type_name(e));
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_FILTERS: {
      rs_torque_filters_t v;
      if (rs_dec_torque_filters(m, &v) != RS_OK) break;
      add_f(&fs, "velocity_filter", v.velocity_filter);
      add_f(&fs, "torque_measured_filter", v.torque_measured_filter);
      add_f(&fs, "torque_error_filter", v.torque_error_filter);
      add_f(&fs, "control_effort_filter", v.control_effort_filter);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONTROL_LIMITS: {
      rs_torque_limits_t v;
      if (rs_dec_torque_limits(m, &v) != RS_OK) break;
      add_f(&fs, "control_gain_max", v.control_gain_max);
      add_f(&fs, "torque_error_rate_Nm", v.torque_error_rate_Nm);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED: {
      rs_torque_feedforward_t v;
      if (rs_dec_torque_feedforward(m, &v) != RS_OK) break;
      add_f(&fs, "velocity_under_gain", v.velocity_under_gain);
      add_f(&fs, "current_voltage_conversion", v.current_voltage_conversion);
      add_f(&fs, "static_friction", v.static_friction);
      add_f(&fs, "max_static_friction", v.max_static_friction);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1: {
      rs_torque_params1_t v;
      if (rs_dec_torque_params1(m, &v) != RS_OK) break;
      add_f(&fs, "velocity_limit_filter", v.velocity_limit_filter);
      add_f(&fs, "feedforward_filter", v.feedforward_filter);
      add_f(&fs, "inactivity_time_ms", v.inactivity_time_ms);
      add_f(&fs, "error_resend_time_ms", v.error_resend_time_ms);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2: {
      rs_torque_params2_t v;
      if (rs_dec_torque_params2(m, &v) != RS_OK) break;
      add_f(&fs, "switch_threshold", v.switch_threshold);
      add_f(&fs, "position_limit_distance", v.position_limit_distance);
      add_f(&fs, "error_deadband", v.error_deadband);
      add_f(&fs, "torque_brake", v.torque_brake);
      break;
    }
    default:
      break;
  }
  return fs.n;
}

/* ------------------------------------------------------------- output */
/* Append with bounds: never writes past cap, always NUL-terminated. */
static void app(char *buf, size_t cap, size_t *pos, const char *fmt, ...) {
  if (*pos >= cap) return;
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf + *pos, cap - *pos, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  *pos += (size_t)n;
  if (*pos >= cap) *pos = cap - 1u;
}

static void fmt_value(char *buf, size_t cap, size_t *pos, const rs_field_t *f, bool json) {
  switch (f->kind) {
    case RS_FIELD_F32:
      if (!rs_f32_is_finite(f->f)) {
        app(buf, cap, pos, json ? "null" : (f->f != f->f ? "nan" : (f->f > 0 ? "inf" : "-inf")));
      } else {
        app(buf, cap, pos, "%.9g", (double)f->f);
      }
      break;
    case RS_FIELD_U32: app(buf, cap, pos, "%" PRIu32, f->u); break;
    case RS_FIELD_I32: app(buf, cap, pos, "%" PRId32, f->i); break;
    case RS_FIELD_BOOL: app(buf, cap, pos, "%s", f->b ? "true" : "false"); break;
    case RS_FIELD_STR: app(buf, cap, pos, json ? "\"%s\"" : "%s", f->s); break;
  }
}

void rs_text_format(const rs_msg_t *m, const rs_codec_cfg_t *cfg, bool with_fields, char *buf, size_t cap) {
  size_t pos = 0;
  if (buf == NULL || cap == 0) return;
  buf[0] = '\0';
  if (m == NULL) return;
  app(buf, cap, &pos, "%04x %02x>%02x", m->cmd, m->src, m->dst);
  for (size_t i = 0; i < RS_MSG_DATA_SIZE; ++i) app(buf, cap, &pos, (i % 4u == 0u) ? "  %02x" : " %02x", m->data[i]);
  if (!with_fields) return;
  app(buf, cap, &pos, "  # %s", rs_cmd_name(m->cmd));
  rs_field_t fs[RS_TEXT_MAX_FIELDS];
  const size_t n = rs_text_fields(m, cfg, fs, RS_TEXT_MAX_FIELDS);
  for (size_t i = 0; i < n; ++i) {
    app(buf, cap, &pos, " %s=", fs[i].key);
    fmt_value(buf, cap, &pos, &fs[i], false);
  }
}

void rs_text_json(FILE *f, const rs_msg_t *m, const rs_codec_cfg_t *cfg) {
  char buf[2048];
  size_t pos = 0;
  if (f == NULL || m == NULL) return;
  app(buf, sizeof buf, &pos, "{\"cmd\":%u,\"cmd_hex\":\"0x%04x\",\"name\":\"%s\",\"src\":%u,\"dst\":%u,\"data\":\"",
      (unsigned)m->cmd, (unsigned)m->cmd, rs_cmd_name(m->cmd), (unsigned)m->src, (unsigned)m->dst);
  for (size_t i = 0; i < RS_MSG_DATA_SIZE; ++i) app(buf, sizeof buf, &pos, "%02x", m->data[i]);
  app(buf, sizeof buf, &pos, "\"");
  rs_field_t fs[RS_TEXT_MAX_FIELDS];
  const size_t n = rs_text_fields(m, cfg, fs, RS_TEXT_MAX_FIELDS);
  bool any_nonfinite = false;
  for (size_t i = 0; i < n; ++i) {
    app(buf, sizeof buf, &pos, ",\"%s\":", fs[i].key);
    fmt_value(buf, sizeof buf, &pos, &fs[i], true);
    if (fs[i].kind == RS_FIELD_F32 && !rs_f32_is_finite(fs[i].f)) any_nonfinite = true;
  }
  if (any_nonfinite) {
    const uint8_t mask = rs_msg_nonfinite_mask(m, 0x0Fu);
    app(buf, sizeof buf, &pos, ",\"nonfinite_words\":[");
    bool first = true;
    for (unsigned w = 0; w < RS_MSG_WORDS; ++w) {
      if ((mask & (1u << w)) == 0u) continue;
      app(buf, sizeof buf, &pos, first ? "%u" : ",%u", w);
      first = false;
    }
    app(buf, sizeof buf, &pos, "]");
  }
  app(buf, sizeof buf, &pos, "}");
  fputs(buf, f);
}

void rs_text_summary(FILE *f, const rs_stream_stats_t *st, bool json) {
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

int rs_text_parse(const char *line_in, rs_msg_t *msg, char *err, size_t errcap) {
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
