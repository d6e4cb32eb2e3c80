/* rs_codec.c - typed payload codecs (layouts documented in rs_codec.h). */
#include "rs485/rs_codec.h"

#include <string.h>

#define ALL_WORDS 0x0Fu

/* Word accessors for indices that are constants 0..3: the status of
 * rs_msg_get/set is RS_OK by construction, so these helpers drop it. */
static uint32_t get_u32(const rs_msg_t *m, unsigned w) {
  uint32_t v = 0;
  (void)rs_msg_get_u32(m, w, &v);
  return v;
}
static float get_f32(const rs_msg_t *m, unsigned w) { return rs_f32_from_bits(get_u32(m, w)); }
static void set_u32(rs_msg_t *m, unsigned w, uint32_t v) { (void)rs_msg_set_u32(m, w, v); }
static void set_f32(rs_msg_t *m, unsigned w, float v) { (void)rs_msg_set_u32(m, w, rs_f32_to_bits(v)); }
static int16_t get_i16(const rs_msg_t *m, unsigned h) {
  int16_t v = 0;
  (void)rs_msg_get_i16(m, h, &v);
  return v;
}
static void set_i16(rs_msg_t *m, unsigned h, int16_t v) { (void)rs_msg_set_i16(m, h, v); }

/* Start a request (host -> dst) or reply (src -> host) with zero data. */
static rs_status_t start_req(rs_msg_t *m, uint16_t cmd, uint8_t dst) {
  return rs_msg_init(m, cmd, RS_ADDR_HOST, dst);
}
static rs_status_t start_rep(rs_msg_t *m, uint16_t cmd, uint8_t src) {
  return rs_msg_init(m, cmd, src, RS_ADDR_HOST);
}

static rs_status_t check_dec(const rs_msg_t *m, const void *out, uint16_t cmd) {
  if (m == NULL || out == NULL) return RS_ERR_NULL;
  return m->cmd == cmd ? RS_OK : RS_ERR_CMD_MISMATCH;
}

/* Encode four floats into words 0..3 of a request or reply. */
static rs_status_t enc_f4(rs_msg_t *m, uint16_t cmd, uint8_t addr, bool request,
                          float a, float b, float c, float d) {
  rs_status_t st = request ? start_req(m, cmd, addr) : start_rep(m, cmd, addr);
  if (st != RS_OK) return st;
  set_f32(m, 0, a);
  set_f32(m, 1, b);
  set_f32(m, 2, c);
  set_f32(m, 3, d);
  return rs_msg_validate(m);
}

/* --------------------------------------------------------- configuration */
void rs_codec_cfg_default(rs_codec_cfg_t *cfg) {
  if (cfg == NULL) return;
  cfg->reply_flag_word = RS_REPLY_FLAG_DEFAULT_WORD;
  cfg->reply_flag_extended = 1u;
  cfg->reply_flag_short = 0u;
}

rs_status_t rs_codec_cfg_check(const rs_codec_cfg_t *cfg) {
  if (cfg == NULL) return RS_ERR_NULL;
  if (cfg->reply_flag_word == RS_REPLY_FLAG_NONE) return RS_OK;
  /* Words 0, 2, 3 carry position, torque and Kp/mode/damping. */
  if (cfg->reply_flag_word != 1u) return RS_ERR_CONFIG;
  if (cfg->reply_flag_extended == cfg->reply_flag_short) return RS_ERR_CONFIG;
  return RS_OK;
}

/* ------------------------------------------------------------- generic */
rs_status_t rs_enc_request(rs_msg_t *msg, uint16_t cmd, uint8_t dst) {
  rs_status_t st = start_req(msg, cmd, dst);
  return st != RS_OK ? st : rs_msg_validate(msg);
}

rs_status_t rs_enc_raw(rs_msg_t *msg, uint16_t cmd, uint8_t src, uint8_t dst,
                       const rs_raw_payload_t *p) {
  if (p == NULL) return RS_ERR_NULL;
  rs_status_t st = rs_msg_init(msg, cmd, src, dst);
  if (st != RS_OK) return st;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) set_u32(msg, w, p->word_raw[w]);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_raw(const rs_msg_t *msg, rs_raw_payload_t *out) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) out->word_raw[w] = get_u32(msg, w);
  return RS_OK;
}

/* ------------------------------------------------ 0x01 / 0x02 / 0x15 */
rs_status_t rs_enc_get_actual_position(rs_msg_t *msg, uint8_t dst) {
  return rs_enc_request(msg, RS_CMD_GET_ACTUALPOSITION, dst);
}

static rs_status_t enc_motion(rs_msg_t *m, uint16_t cmd, uint8_t src, const rs_motion_state_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(m, cmd, src, false, v->current_A, v->position_deg, v->velocity_degps, v->torque_Nm);
}

static rs_status_t dec_motion(const rs_msg_t *m, uint16_t cmd, rs_motion_state_t *out) {
  rs_status_t st = check_dec(m, out, cmd);
  if (st != RS_OK) return st;
  out->current_A = get_f32(m, 0);
  out->position_deg = get_f32(m, 1);
  out->velocity_degps = get_f32(m, 2);
  out->torque_Nm = get_f32(m, 3);
  out->nonfinite_mask = rs_msg_nonfinite_mask(m, ALL_WORDS);
  return RS_OK;
}

rs_status_t rs_enc_actual_position(rs_msg_t *msg, uint8_t src, const rs_motion_state_t *v) {
  return enc_motion(msg, RS_CMD_SEND_ACTUALPOSITION, src, v);
}
rs_status_t rs_dec_actual_position(const rs_msg_t *msg, rs_motion_state_t *out) {
  return dec_motion(msg, RS_CMD_SEND_ACTUALPOSITION, out);
}
rs_status_t rs_enc_all_values_1(rs_msg_t *msg, uint8_t src, const rs_motion_state_t *v) {
  return enc_motion(msg, RS_CMD_SEND_ALL_VALUES_1, src, v);
}
rs_status_t rs_dec_all_values_1(const rs_msg_t *msg, rs_motion_state_t *out) {
  return dec_motion(msg, RS_CMD_SEND_ALL_VALUES_1, out);
}

/* ------------------------------------------------ 0x10 / 0x11 */
rs_status_t rs_enc_position_cmd(rs_msg_t *msg, uint8_t dst, const rs_position_cmd_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_GET_POSITION_COMMAND, dst, true, v->position_deg, v->position_deg, 0.0f,
                0.0f);
}

rs_status_t rs_dec_position_cmd(const rs_msg_t *msg, rs_position_cmd_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_GET_POSITION_COMMAND);
  if (st != RS_OK) return st;
  out->position_deg = get_f32(msg, 0);
  out->words_equal = get_u32(msg, 0) == get_u32(msg, 1);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x03u);
  return RS_OK;
}

rs_status_t rs_enc_position_current(rs_msg_t *msg, uint8_t src, const rs_position_current_t *v) {
  return enc_motion(msg, RS_CMD_SEND_POSITION_CURRENT, src, v);
}

rs_status_t rs_dec_position_current(const rs_msg_t *msg, rs_position_current_t *out) {
  return dec_motion(msg, RS_CMD_SEND_POSITION_CURRENT, out);
}

/* ------------------------------------------------ 0x14 position and torque */
static rs_status_t resolve_cfg(const rs_codec_cfg_t *cfg, rs_codec_cfg_t *use) {
  if (cfg == NULL) {
    rs_codec_cfg_default(use);
    return RS_OK;
  }
  *use = *cfg;
  return rs_codec_cfg_check(use);
}

rs_status_t rs_enc_pos_torque_cmd(rs_msg_t *msg, uint16_t cmd, uint8_t dst,
                                  const rs_pos_torque_cmd_t *v, const rs_codec_cfg_t *cfg) {
  if (msg == NULL || v == NULL) return RS_ERR_NULL;
  if (cmd != RS_CMD_GET_POSITION_COMMAND_ALL_VALUES && cmd != RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND)
    return RS_ERR_ARG;
  rs_codec_cfg_t c;
  rs_status_t st = resolve_cfg(cfg, &c);
  if (st != RS_OK) return st;
  st = start_req(msg, cmd, dst);
  if (st != RS_OK) return st;
  set_f32(msg, 0, v->position_deg);
  if (cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
    set_u32(msg, 1, v->word1_raw);
  } else if (c.reply_flag_word != RS_REPLY_FLAG_NONE) {
    set_u32(msg, c.reply_flag_word, v->extended_reply ? c.reply_flag_extended : c.reply_flag_short);
  }
  set_f32(msg, 2, v->torque_Nm);
  set_u32(msg, 3,
          ((uint32_t)v->torque_kp << 16) | ((uint32_t)v->control_mode << 8) | (uint32_t)v->damping);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_pos_torque_cmd(const rs_msg_t *msg, rs_pos_torque_cmd_t *out,
                                  const rs_codec_cfg_t *cfg) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  if (msg->cmd != RS_CMD_GET_POSITION_COMMAND_ALL_VALUES &&
      msg->cmd != RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND)
    return RS_ERR_CMD_MISMATCH;
  rs_codec_cfg_t c;
  rs_status_t st = resolve_cfg(cfg, &c);
  if (st != RS_OK) return st;
  out->position_deg = get_f32(msg, 0);
  out->word1_raw = get_u32(msg, 1);
  out->torque_Nm = get_f32(msg, 2);
  const uint32_t w3 = get_u32(msg, 3);
  out->torque_kp = (uint16_t)(w3 >> 16);
  out->control_mode = (uint8_t)((w3 >> 8) & 0xFFu);
  out->damping = (uint8_t)(w3 & 0xFFu);
  out->extended_reply = false;
  out->reply_flag_known = false;
  if (c.reply_flag_word != RS_REPLY_FLAG_NONE && msg->cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES) {
    const uint32_t f = get_u32(msg, c.reply_flag_word);
    if (f == c.reply_flag_extended) {
      out->extended_reply = true;
      out->reply_flag_known = true;
    } else if (f == c.reply_flag_short) {
      out->reply_flag_known = true;
    }
  }
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x05u);
  return RS_OK;
}

rs_status_t rs_enc_pos_all_values_cmd(rs_msg_t *msg, uint8_t dst, const rs_pos_all_values_cmd_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_req(msg, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, dst);
  if (st != RS_OK) return st;
  set_f32(msg, 0, v->position_deg);
  set_f32(msg, 1, v->position_deg);
  set_u32(msg, 2, v->extended_reply ? 1u : 0u);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_pos_all_values_cmd(const rs_msg_t *msg, rs_pos_all_values_cmd_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
  if (st != RS_OK) return st;
  out->position_deg = get_f32(msg, 0);
  out->words_equal = get_u32(msg, 0) == get_u32(msg, 1);
  out->word2_raw = get_u32(msg, 2);
  out->word3_raw = get_u32(msg, 3);
  out->extended_reply = out->word2_raw != 0u;
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x03u);
  return RS_OK;
}

/* ------------------------------------------------ 0x16 / 0x17 */
rs_status_t rs_enc_all_values_2(rs_msg_t *msg, uint8_t src, const rs_all_values_2_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_rep(msg, RS_CMD_SEND_ALL_VALUES_2, src);
  if (st != RS_OK) return st;
  set_f32(msg, 0, v->pwm_raw);
  set_f32(msg, 1, v->optical_position_deg);
  set_i16(msg, 4, v->accel_raw[0]);
  set_i16(msg, 5, v->accel_raw[1]);
  set_i16(msg, 6, v->accel_raw[2]);
  set_i16(msg, 7, v->temperature_raw);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_all_values_2(const rs_msg_t *msg, rs_all_values_2_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_ALL_VALUES_2);
  if (st != RS_OK) return st;
  out->pwm_raw = get_f32(msg, 0);
  out->optical_position_deg = get_f32(msg, 1);
  for (unsigned i = 0; i < 3u; ++i) {
    out->accel_raw[i] = get_i16(msg, 4u + i);
    out->accel_scaled[i] = (float)out->accel_raw[i] * 0.001f;
  }
  out->temperature_raw = get_i16(msg, 7);
  out->temperature_degC = (float)out->temperature_raw * 0.01f;
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x03u);
  return RS_OK;
}

rs_status_t rs_enc_all_values_3(rs_msg_t *msg, uint8_t src, const rs_all_values_3_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_rep(msg, RS_CMD_SEND_ALL_VALUES_3, src);
  if (st != RS_OK) return st;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) set_u32(msg, w, v->word_raw[w]);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_all_values_3(const rs_msg_t *msg, rs_all_values_3_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_ALL_VALUES_3);
  if (st != RS_OK) return st;
  for (unsigned w = 0; w < RS_MSG_WORDS; ++w) {
    out->word_raw[w] = get_u32(msg, w);
    out->word_f32[w] = rs_f32_from_bits(out->word_raw[w]);
  }
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, ALL_WORDS);
  return RS_OK;
}

/* ------------------------------------------------ ACK / NACK */
rs_status_t rs_enc_ack(rs_msg_t *msg, uint16_t cmd, uint8_t src, const rs_ack_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  if (cmd != RS_CMD_ACK && cmd != RS_CMD_NACK) return RS_ERR_ARG;
  rs_status_t st = start_rep(msg, cmd, src);
  if (st != RS_OK) return st;
  set_u32(msg, 0, v->acked_cmd);
  for (unsigned w = 1; w < RS_MSG_WORDS; ++w) set_u32(msg, w, v->word_raw[w - 1u]);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_ack(const rs_msg_t *msg, rs_ack_t *out, bool *is_ack_out) {
  if (msg == NULL || out == NULL) return RS_ERR_NULL;
  if (msg->cmd != RS_CMD_ACK && msg->cmd != RS_CMD_NACK) return RS_ERR_CMD_MISMATCH;
  out->acked_cmd = get_u32(msg, 0);
  for (unsigned w = 1; w < RS_MSG_WORDS; ++w) out->word_raw[w - 1u] = get_u32(msg, w);
  if (is_ack_out != NULL) *is_ack_out = msg->cmd == RS_CMD_ACK;
  return RS_OK;
}

/* ------------------------------------------------ torque-mode handshake */
rs_status_t rs_enc_torque_safety(rs_msg_t *msg, uint8_t dst, const rs_torque_safety_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_SEND_TORQUE_CONFIG_SAFETY, dst, true, v->max_torque_Nm, v->safety_factor,
                0.0f, 0.0f);
}

rs_status_t rs_dec_torque_safety(const rs_msg_t *msg, rs_torque_safety_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONFIG_SAFETY);
  if (st != RS_OK) return st;
  out->max_torque_Nm = get_f32(msg, 0);
  out->safety_factor = get_f32(msg, 1);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x03u);
  return RS_OK;
}

rs_status_t rs_enc_torque_validation_request(rs_msg_t *msg, uint8_t dst) {
  return rs_enc_request(msg, RS_CMD_GET_TORQUE_VALIDATION_REQUEST, dst);
}

rs_status_t rs_enc_torque_validation(rs_msg_t *msg, uint8_t src, const rs_torque_validation_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_rep(msg, RS_CMD_SEND_TORQUE_VALIDATION, src);
  if (st != RS_OK) return st;
  set_u32(msg, 0, v->value_raw);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_torque_validation(const rs_msg_t *msg, rs_torque_validation_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_VALIDATION);
  if (st != RS_OK) return st;
  out->value_raw = get_u32(msg, 0);
  out->valid = out->value_raw == RS_TORQUE_VALID;
  return RS_OK;
}

rs_status_t rs_enc_switch_mode_request(rs_msg_t *msg, uint8_t dst, rs_ctrl_mode_t mode) {
  if (mode != RS_CTRL_MODE_POSITION && mode != RS_CTRL_MODE_TORQUE) return RS_ERR_ARG;
  rs_status_t st = start_req(msg, RS_CMD_SWITCH_CONTROL_MODE_REQUEST, dst);
  if (st != RS_OK) return st;
  /* abr_jaco2 builds word 0 as U24 (zero) | U8 mode. */
  set_u32(msg, 0, (uint32_t)mode);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_switch_mode_request(const rs_msg_t *msg, uint32_t *mode_raw_out, bool *known_out) {
  rs_status_t st = check_dec(msg, mode_raw_out, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
  if (st != RS_OK) return st;
  *mode_raw_out = get_u32(msg, 0);
  if (known_out != NULL) {
    *known_out = *mode_raw_out == (uint32_t)RS_CTRL_MODE_POSITION ||
                 *mode_raw_out == (uint32_t)RS_CTRL_MODE_TORQUE;
  }
  return RS_OK;
}

rs_status_t rs_enc_switch_mode_reply(rs_msg_t *msg, uint8_t src, uint32_t value_raw) {
  rs_status_t st = start_rep(msg, RS_CMD_SWITCH_CONTROL_MODE_REPLY, src);
  if (st != RS_OK) return st;
  set_u32(msg, 0, value_raw);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_switch_mode_reply(const rs_msg_t *msg, rs_switch_mode_reply_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
  if (st != RS_OK) return st;
  out->value_raw = get_u32(msg, 0);
  out->known = out->value_raw == (uint32_t)RS_MODE_REPLY_NONE ||
               out->value_raw == (uint32_t)RS_MODE_REPLY_POSITION ||
               out->value_raw == (uint32_t)RS_MODE_REPLY_TORQUE;
  return RS_OK;
}

/* ------------------------------------------------ errors */
static const char *const k_error_names[RS_ERROR_TYPE_COUNT] = {
    "NONE",          "TEMPERATURE",       "TEMPERATURE",       "VELOCITY", "POSITION_LIMITATION",
    "ABSOLUTE_POSITION", "RELATIVE_POSITION", "COMMAND", "CURRENT",  "TORQUE"};

const char *rs_error_type_name(uint32_t error_type) {
  return error_type < RS_ERROR_TYPE_COUNT ? k_error_names[error_type] : "UNKNOWN";
}

rs_status_t rs_enc_error_report(rs_msg_t *msg, uint8_t src, const rs_error_report_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_rep(msg, RS_CMD_REPORT_ERROR, src);
  if (st != RS_OK) return st;
  set_u32(msg, 0, v->word0_raw);
  set_u32(msg, 1, v->error_type);
  set_u32(msg, 2, v->word2_raw);
  set_u32(msg, 3, v->word3_raw);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_error_report(const rs_msg_t *msg, rs_error_report_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_REPORT_ERROR);
  if (st != RS_OK) return st;
  out->word0_raw = get_u32(msg, 0);
  out->error_type = get_u32(msg, 1);
  out->word2_raw = get_u32(msg, 2);
  out->word3_raw = get_u32(msg, 3);
  out->known = out->error_type < RS_ERROR_TYPE_COUNT;
  return RS_OK;
}

rs_status_t rs_enc_clear_fault(rs_msg_t *msg, uint8_t dst, uint32_t error_type) {
  rs_status_t st = start_req(msg, RS_CMD_CLEAR_FAULT_FLAG, dst);
  if (st != RS_OK) return st;
  set_u32(msg, 1, error_type);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_clear_fault(const rs_msg_t *msg, uint32_t *error_type_out) {
  rs_status_t st = check_dec(msg, error_type_out, RS_CMD_CLEAR_FAULT_FLAG);
  if (st != RS_OK) return st;
  *error_type_out = get_u32(msg, 1);
  return RS_OK;
}

/* ------------------------------------------------ torque tuning */
rs_status_t rs_enc_torque_filters(rs_msg_t *msg, uint8_t dst, const rs_torque_filters_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_SEND_TORQUE_CONFIG_FILTERS, dst, true, v->velocity_filter,
                v->torque_measured_filter, v->torque_error_filter, v->control_effort_filter);
}

rs_status_t rs_dec_torque_filters(const rs_msg_t *msg, rs_torque_filters_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONFIG_FILTERS);
  if (st != RS_OK) return st;
  out->velocity_filter = get_f32(msg, 0);
  out->torque_measured_filter = get_f32(msg, 1);
  out->torque_error_filter = get_f32(msg, 2);
  out->control_effort_filter = get_f32(msg, 3);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, ALL_WORDS);
  return RS_OK;
}

rs_status_t rs_enc_torque_limits(rs_msg_t *msg, uint8_t dst, const rs_torque_limits_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  rs_status_t st = start_req(msg, RS_CMD_SEND_TORQUE_CONTROL_LIMITS, dst);
  if (st != RS_OK) return st;
  set_f32(msg, 0, v->control_gain_max);
  set_f32(msg, 1, v->torque_error_rate_Nm);
  return rs_msg_validate(msg);
}

rs_status_t rs_dec_torque_limits(const rs_msg_t *msg, rs_torque_limits_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONTROL_LIMITS);
  if (st != RS_OK) return st;
  out->control_gain_max = get_f32(msg, 0);
  out->torque_error_rate_Nm = get_f32(msg, 1);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, 0x03u);
  return RS_OK;
}

rs_status_t rs_enc_torque_feedforward(rs_msg_t *msg, uint8_t dst, const rs_torque_feedforward_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED, dst, true,
                v->velocity_under_gain, v->current_voltage_conversion, v->static_friction,
                v->max_static_friction);
}

rs_status_t rs_dec_torque_feedforward(const rs_msg_t *msg, rs_torque_feedforward_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED);
  if (st != RS_OK) return st;
  out->velocity_under_gain = get_f32(msg, 0);
  out->current_voltage_conversion = get_f32(msg, 1);
  out->static_friction = get_f32(msg, 2);
  out->max_static_friction = get_f32(msg, 3);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, ALL_WORDS);
  return RS_OK;
}

rs_status_t rs_enc_torque_params1(rs_msg_t *msg, uint8_t dst, const rs_torque_params1_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1, dst, true, v->velocity_limit_filter,
                v->feedforward_filter, v->inactivity_time_ms, v->error_resend_time_ms);
}

rs_status_t rs_dec_torque_params1(const rs_msg_t *msg, rs_torque_params1_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1);
  if (st != RS_OK) return st;
  out->velocity_limit_filter = get_f32(msg, 0);
  out->feedforward_filter = get_f32(msg, 1);
  out->inactivity_time_ms = get_f32(msg, 2);
  out->error_resend_time_ms = get_f32(msg, 3);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, ALL_WORDS);
  return RS_OK;
}

rs_status_t rs_enc_torque_params2(rs_msg_t *msg, uint8_t dst, const rs_torque_params2_t *v) {
  if (v == NULL) return RS_ERR_NULL;
  return enc_f4(msg, RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2, dst, true, v->switch_threshold,
                v->position_limit_distance, v->error_deadband, v->torque_brake);
}

rs_status_t rs_dec_torque_params2(const rs_msg_t *msg, rs_torque_params2_t *out) {
  rs_status_t st = check_dec(msg, out, RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2);
  if (st != RS_OK) return st;
  out->switch_threshold = get_f32(msg, 0);
  out->position_limit_distance = get_f32(msg, 1);
  out->error_deadband = get_f32(msg, 2);
  out->torque_brake = get_f32(msg, 3);
  out->nonfinite_mask = rs_msg_nonfinite_mask(msg, ALL_WORDS);
  return RS_OK;
}

/* ------------------------------------------------ calibration */
static rs_status_t enc_calib(rs_msg_t *msg, uint16_t cmd, uint8_t dst, const rs_raw_payload_t *p) {
  if (p != NULL) return rs_enc_raw(msg, cmd, RS_ADDR_HOST, dst, p);
  return rs_enc_request(msg, cmd, dst);
}

rs_status_t rs_enc_program_joint_zero(rs_msg_t *msg, uint8_t dst, const rs_raw_payload_t *p) {
  return enc_calib(msg, RS_CMD_PROGRAM_JOINT_ZERO, dst, p);
}

rs_status_t rs_enc_set_zero_torque_sensor(rs_msg_t *msg, uint8_t dst, const rs_raw_payload_t *p) {
  return enc_calib(msg, RS_CMD_SET_ZERO_TORQUESENSOR, dst, p);
}
