/* rs_text.c - one message as its text line and as its JSON object
 * (docs/text-format.md), and the decoded fields both show. */
#include "rs485/rs_text.h"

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
    case RS_CMD_SEND_POSITION_CURRENT: /* read like 0x02 (rs_codec.h) */
    case RS_CMD_SEND_ALL_VALUES_1: {
      rs_motion_state_t v;
      const rs_status_t st = m->cmd == RS_CMD_SEND_ACTUALPOSITION      ? rs_dec_actual_position(m, &v)
                             : m->cmd == RS_CMD_SEND_POSITION_CURRENT ? rs_dec_position_current(m, &v)
                                                                      : rs_dec_all_values_1(m, &v);
      if (st != RS_OK) break;
      if (m->cmd == RS_CMD_SEND_POSITION_CURRENT) {
        /* Version 1 first printed 0x11 as four raw floats: those keys stay, in front
         * (compatible), the 0x02 names follow. */
        add_f(&fs, "word0_f32", v.current_A);
        add_f(&fs, "word1_f32", v.position_deg);
        add_f(&fs, "word2_f32", v.velocity_degps);
        add_f(&fs, "word3_f32", v.torque_Nm);
      }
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
/* Bounded writer: copies what fits, remembers whether everything did. */
typedef struct writer {
  char *buf;
  size_t cap;
  size_t len;
  bool full;
} writer_t;

static void w_put(writer_t *w, const char *s) {
  for (; *s != '\0'; ++s) {
    if (w->len + 1u < w->cap) {
      w->buf[w->len++] = *s;
    } else {
      w->full = true;
      return;
    }
  }
}

/* Number formatters write into a scratch buffer that always holds them. */
static void w_f32(writer_t *w, float v) {
  char num[RS_TEXT_NUM_MAX];
  (void)rs_text_f32(v, num, sizeof num, NULL);
  w_put(w, num);
}
static void w_u32(writer_t *w, uint32_t v) {
  char num[RS_TEXT_NUM_MAX];
  (void)rs_text_u32(v, num, sizeof num, NULL);
  w_put(w, num);
}
static void w_i32(writer_t *w, int32_t v) {
  char num[RS_TEXT_NUM_MAX];
  (void)rs_text_i32(v, num, sizeof num, NULL);
  w_put(w, num);
}
static void w_hex(writer_t *w, uint32_t v, unsigned digits) {
  char num[RS_TEXT_NUM_MAX];
  (void)rs_text_hex(v, digits, num, sizeof num, NULL);
  w_put(w, num);
}

static rs_status_t w_start(writer_t *w, const rs_msg_t *m, char *buf, size_t cap) {
  w->buf = buf;
  w->cap = cap;
  w->len = 0;
  w->full = cap == 0u;
  if (buf == NULL || m == NULL) return RS_ERR_NULL;
  if (cap > 0u) buf[0] = '\0';
  return RS_OK;
}

static rs_status_t w_finish(writer_t *w, size_t *len_out) {
  if (w->cap > 0u) w->buf[w->len] = '\0';
  if (len_out != NULL) *len_out = w->len;
  return w->full ? RS_ERR_BUF_TOO_SMALL : RS_OK;
}

/* A field's value; JSON writes non-finite floats as null and quotes strings. */
static void w_value(writer_t *w, const rs_field_t *f, bool json) {
  switch (f->kind) {
    case RS_FIELD_F32:
      if (json && !rs_f32_is_finite(f->f)) {
        w_put(w, "null");
      } else {
        w_f32(w, f->f);
      }
      break;
    case RS_FIELD_U32: w_u32(w, f->u); break;
    case RS_FIELD_I32: w_i32(w, f->i); break;
    case RS_FIELD_BOOL: w_put(w, f->b ? "true" : "false"); break;
    case RS_FIELD_STR:
      if (json) w_put(w, "\"");
      w_put(w, f->s);
      if (json) w_put(w, "\"");
      break;
  }
}

rs_status_t rs_text_line(const rs_msg_t *m, const rs_codec_cfg_t *cfg, bool with_fields, char *buf, size_t cap,
                         size_t *len_out) {
  writer_t w;
  const rs_status_t st = w_start(&w, m, buf, cap);
  if (st != RS_OK) return st;
  w_hex(&w, m->cmd, 4);
  w_put(&w, " ");
  w_hex(&w, m->src, 2);
  w_put(&w, ">");
  w_hex(&w, m->dst, 2);
  for (unsigned i = 0; i < RS_MSG_DATA_SIZE; ++i) {
    w_put(&w, i % 4u == 0u ? "  " : " ");
    w_hex(&w, m->data[i], 2);
  }
  if (with_fields) {
    w_put(&w, "  # ");
    w_put(&w, rs_cmd_name(m->cmd));
    rs_field_t fs[RS_TEXT_MAX_FIELDS];
    const size_t n = rs_text_fields(m, cfg, fs, RS_TEXT_MAX_FIELDS);
    for (size_t i = 0; i < n; ++i) {
      w_put(&w, " ");
      w_put(&w, fs[i].key);
      w_put(&w, "=");
      w_value(&w, &fs[i], false);
    }
  }
  return w_finish(&w, len_out);
}

rs_status_t rs_text_json(const rs_msg_t *m, const rs_codec_cfg_t *cfg, char *buf, size_t cap, size_t *len_out) {
  writer_t w;
  const rs_status_t st = w_start(&w, m, buf, cap);
  if (st != RS_OK) return st;
  w_put(&w, "{\"v\":");
  w_u32(&w, RS_TEXT_VERSION);
  w_put(&w, ",\"cmd\":");
  w_u32(&w, m->cmd);
  w_put(&w, ",\"name\":\"");
  w_put(&w, rs_cmd_name(m->cmd));
  w_put(&w, "\",\"src\":");
  w_u32(&w, m->src);
  w_put(&w, ",\"dst\":");
  w_u32(&w, m->dst);
  w_put(&w, ",\"words\":[");
  for (unsigned k = 0; k < RS_MSG_WORDS; ++k) {
    uint32_t u = 0;
    (void)rs_msg_get_u32(m, k, &u);
    if (k > 0u) w_put(&w, ",");
    w_u32(&w, u);
  }
  w_put(&w, "],\"fields\":{");
  rs_field_t fs[RS_TEXT_MAX_FIELDS];
  const size_t n = rs_text_fields(m, cfg, fs, RS_TEXT_MAX_FIELDS);
  bool any_nonfinite = false;
  for (size_t i = 0; i < n; ++i) {
    w_put(&w, i > 0u ? ",\"" : "\"");
    w_put(&w, fs[i].key);
    w_put(&w, "\":");
    w_value(&w, &fs[i], true);
    if (fs[i].kind == RS_FIELD_F32 && !rs_f32_is_finite(fs[i].f)) any_nonfinite = true;
  }
  w_put(&w, "}");
  if (any_nonfinite) {
    /* null says "not a number"; the words say which, and the raw words keep the bits. */
    const uint8_t mask = rs_msg_nonfinite_mask(m, 0x0Fu);
    w_put(&w, ",\"nonfinite_words\":[");
    bool first = true;
    for (unsigned k = 0; k < RS_MSG_WORDS; ++k) {
      if ((mask & (1u << k)) == 0u) continue;
      if (!first) w_put(&w, ",");
      w_u32(&w, k);
      first = false;
    }
    w_put(&w, "]");
  }
  w_put(&w, "}");
  return w_finish(&w, len_out);
}
