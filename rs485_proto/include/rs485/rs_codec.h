/*
 * rs_codec.h - typed payload codecs for the JACO2 actuator messages.
 *
 * Conventions (all codecs):
 *  - Requests (host -> actuator) are encoded with rs_enc_<x>(msg, dst, ...):
 *    src is RS_ADDR_HOST. Replies (actuator -> host) with rs_enc_<x>(msg, src,
 *    ...): dst is RS_ADDR_HOST. Every encoder fills all 20 bytes (unused data
 *    words are zero) and returns rs_msg_validate()'s verdict, so an encoder
 *    never produces an implausible message; on error *msg is unspecified.
 *  - Encoders copy values bit-exactly: a NaN or inf goes on the wire as given.
 *    Whether such a value may be sent is the caller's (firmware's) decision.
 *  - rs_dec_<x>(msg, out) checks only the command ID (RS_ERR_CMD_MISMATCH
 *    otherwise); addresses are the job of rs_msg_validate(), which the stream
 *    decoder (rs_link.h) has already applied to everything it yields.
 *    Decoders never reject a float: out->nonfinite_mask has bit i set when
 *    data word i (as float32) is NaN or inf, and the values are passed through.
 *  - Fields whose meaning is not established by a public source stay raw and
 *    are named so (word_raw[], *_raw); units that are assumed say so here.
 *
 * Layout sources: Kinova API header (0x00..0x45), abr_jaco2 jaco2_rs485.cpp
 * (0x14 torque use, 0x2xx handshake and tuning), armms-ros kinovadrv.cpp
 * (0x02/0x15 word order, ACK word 0), Kinova's SDK example (0x16 scales).
 */
#ifndef RS485_RS_CODEC_H
#define RS485_RS_CODEC_H

#include <stdbool.h>
#include <stdint.h>

#include "rs485/rs_msg.h"

#ifdef __cplusplus
extern "C" {
#endif

/* --------------------------------------------------------- configuration */
/* Word of 0x14 that carries the reply-count flag: not established. */
#define RS_REPLY_FLAG_NONE 0xFFu
/* Default: NONE. abr_jaco2, the public code that runs 0x14 torque mode on
 * real arms, leaves word 1 at 0 and reads three replies (0x15, 0x16, 0x17),
 * so the flag is not written and word 1 is 0. Set reply_flag_word = 1 (the
 * only word the torque layout leaves free) to test the armms-ros / Kinova
 * example reading (flag 1 = "extended answer" with 0x17, 0 = two replies). */
#define RS_REPLY_FLAG_DEFAULT_WORD RS_REPLY_FLAG_NONE

typedef struct rs_codec_cfg {
  uint8_t reply_flag_word;      /* 0..3 or RS_REPLY_FLAG_NONE; must not be a
                                   word used by another 0x14 field (0, 2, 3) */
  uint32_t reply_flag_extended; /* value written for three replies (1) */
  uint32_t reply_flag_short;    /* value written for two replies (0) */
} rs_codec_cfg_t;

/* Fill the documented defaults. */
void rs_codec_cfg_default(rs_codec_cfg_t *cfg);
/* RS_OK or RS_ERR_CONFIG (flag word collides, or both values equal). */
rs_status_t rs_codec_cfg_check(const rs_codec_cfg_t *cfg);

/* ------------------------------------------------ generic / empty payload */
/* Any request whose data is all zero (0x01 GET_ACTUALPOSITION, 0x03, 0x04,
 * 0x27, 0x29, 0x2E, 0x201, ...). Layout of data for these is not public;
 * abr_jaco2 and armms-ros send zeros. */
rs_status_t rs_enc_request(rs_msg_t *msg, uint16_t cmd, uint8_t dst);

/* Raw payload for commands whose layout is not established. */
typedef struct rs_raw_payload {
  uint32_t word_raw[RS_MSG_WORDS];
} rs_raw_payload_t;
/* Encode cmd with raw words; src/dst are given explicitly. */
rs_status_t rs_enc_raw(rs_msg_t *msg, uint16_t cmd, uint8_t src, uint8_t dst,
                       const rs_raw_payload_t *p);
rs_status_t rs_dec_raw(const rs_msg_t *msg, rs_raw_payload_t *out);

/* ------------------------------------------------ 0x01 / 0x02 / 0x15 */
/* 0x01 GET_ACTUALPOSITION: request, data zero. */
rs_status_t rs_enc_get_actual_position(rs_msg_t *msg, uint8_t dst);

/* Motion state: 0x02 SEND_ACTUALPOSITION and 0x15 SEND_ALL_VALUES_1 share it:
 * float32[0] current (A, assumed), [1] position (deg, not wrapped: 440.8 deg
 * is a valid reading), [2] velocity (deg/s), [3] torque (Nm, sensor sign as
 * the actuator reports it; per-joint sign is the firmware's configuration). */
typedef struct rs_motion_state {
  float current_A;
  float position_deg;
  float velocity_degps;
  float torque_Nm;
  uint8_t nonfinite_mask; /* decode only */
} rs_motion_state_t;
rs_status_t rs_enc_actual_position(rs_msg_t *msg, uint8_t src, const rs_motion_state_t *v);
rs_status_t rs_dec_actual_position(const rs_msg_t *msg, rs_motion_state_t *out);
rs_status_t rs_enc_all_values_1(rs_msg_t *msg, uint8_t src, const rs_motion_state_t *v);
rs_status_t rs_dec_all_values_1(const rs_msg_t *msg, rs_motion_state_t *out);

/* ------------------------------------------------ 0x10 / 0x11 */
/* 0x10 GET_POSITION_COMMAND: float32[0] = float32[1] = position (deg); the
 * API header says both words must be equal. Words 2, 3 zero. */
typedef struct rs_position_cmd {
  float position_deg;
  bool words_equal;       /* decode only: word 1 bit-equal to word 0 */
  uint8_t nonfinite_mask; /* decode only */
} rs_position_cmd_t;
rs_status_t rs_enc_position_cmd(rs_msg_t *msg, uint8_t dst, const rs_position_cmd_t *v);
rs_status_t rs_dec_position_cmd(const rs_msg_t *msg, rs_position_cmd_t *out);

/* 0x11 SEND_POSITION_CURRENT, the answer to 0x10: read exactly like 0x02
 * (abr_jaco2 at its 2019 head, whose position moves converge on real arms only
 * so): float32[1] position (deg), [3] torque (Nm). Words 0 and 2 are taken as
 * 0x02's current and velocity; abr_jaco2 does not read them. */
typedef rs_motion_state_t rs_position_current_t;
rs_status_t rs_enc_position_current(rs_msg_t *msg, uint8_t src, const rs_position_current_t *v);
rs_status_t rs_dec_position_current(const rs_msg_t *msg, rs_position_current_t *out);

/* ------------------------------------------------ 0x14 position and torque */
/* 0x14 used as position-and-torque command (abr_jaco2), and 0x200
 * SEND_POSITION_AND_TORQUE_COMMAND (abr_jaco2 2019: "alternative to 0x14,
 * fewer return messages": one reply, 0x15) in the same layout:
 *   float32[0] position (deg, the actuator's current position),
 *   float32[2] torque command (Nm),
 *   uint32[3]  (torque Kp U16 << 16) | (control mode U8 << 8) | damping U8,
 *   word 1     0x14: 0, or the reply-count flag if cfg->reply_flag_word == 1;
 *              0x200: word1_raw as given (0 in the cycle; abr_jaco2's entry
 *              test torques put the measured torque there as an integer).
 *              0x200 has one reply whatever the flag: it never carries it.
 * Units of Kp and damping are unknown (abr_jaco2 uses Kp 1000..1750 as
 * "1.75 * 1000"; with 0x200 per joint 1000, 1500, 1000, 1750, 1750, 1750,
 * mode 0x01, damping 0). */
typedef struct rs_pos_torque_cmd {
  float position_deg;
  float torque_Nm;
  uint16_t torque_kp;
  uint8_t control_mode;
  uint8_t damping;
  bool extended_reply;     /* encode: wanted 3 replies; decode: flag says 3
                              (only meaningful when the flag word is set) */
  bool reply_flag_known;   /* decode only: flag word configured and its value
                              matched one of the two configured values */
  uint32_t word1_raw;      /* decode: raw word 1; encode: word 1 of 0x200
                              (ignored for 0x14) */
  uint8_t nonfinite_mask;  /* decode only (words 0 and 2 checked) */
} rs_pos_torque_cmd_t;
/* cfg may be NULL for the defaults. cmd is 0x14 or 0x200. */
rs_status_t rs_enc_pos_torque_cmd(rs_msg_t *msg, uint16_t cmd, uint8_t dst,
                                  const rs_pos_torque_cmd_t *v, const rs_codec_cfg_t *cfg);
rs_status_t rs_dec_pos_torque_cmd(const rs_msg_t *msg, rs_pos_torque_cmd_t *out,
                                  const rs_codec_cfg_t *cfg);

/* 0x14 in position use (abr_jaco2 ApplyQ, armms-ros): float32[0] = float32[1]
 * = position command (deg), uint32[2] = 1 in abr_jaco2 (which then reads
 * three replies) and 0 in armms-ros (whose notes expect two): likely the
 * reply-count flag of this use; uint32[3] = 0. The firmware knows which use
 * it is in; the same bytes decode either way. */
typedef struct rs_pos_all_values_cmd {
  float position_deg;
  bool extended_reply;    /* encode: u32[2] = 1 (else 0); decode: u32[2] != 0 */
  bool words_equal;       /* decode only: word 1 bit-equal to word 0 */
  uint32_t word2_raw;     /* decode only */
  uint32_t word3_raw;     /* decode only */
  uint8_t nonfinite_mask; /* decode only (words 0 and 1 checked) */
} rs_pos_all_values_cmd_t;
rs_status_t rs_enc_pos_all_values_cmd(rs_msg_t *msg, uint8_t dst, const rs_pos_all_values_cmd_t *v);
rs_status_t rs_dec_pos_all_values_cmd(const rs_msg_t *msg, rs_pos_all_values_cmd_t *out);

/* ------------------------------------------------ 0x16 / 0x17 replies */
/* 0x16 SEND_ALL_VALUES_2: float32[0] PWM (unit unknown), float32[1] optical
 * position (deg), int16[4..6] acceleration x, y, z (raw), int16[7]
 * temperature (raw). Kinova's example scales acceleration by 0.001 and
 * temperature by 0.01 (degC); the scaled fields are decode outputs. */
typedef struct rs_all_values_2 {
  float pwm_raw;
  float optical_position_deg;
  int16_t accel_raw[3];
  int16_t temperature_raw;
  float accel_scaled[3];   /* decode only: raw * 0.001 (unit presumably g) */
  float temperature_degC;  /* decode only: raw * 0.01 */
  uint8_t nonfinite_mask;  /* decode only (words 0 and 1 checked) */
} rs_all_values_2_t;
rs_status_t rs_enc_all_values_2(rs_msg_t *msg, uint8_t src, const rs_all_values_2_t *v);
rs_status_t rs_dec_all_values_2(const rs_msg_t *msg, rs_all_values_2_t *out);

/* 0x17 SEND_ALL_VALUES_3: carries motor current and absolute position
 * (armms-ros), word order not established: raw words plus float views. */
typedef struct rs_all_values_3 {
  uint32_t word_raw[RS_MSG_WORDS];
  float word_f32[RS_MSG_WORDS]; /* decode only: the same bits as float32 */
  uint8_t nonfinite_mask;       /* decode only */
} rs_all_values_3_t;
rs_status_t rs_enc_all_values_3(rs_msg_t *msg, uint8_t src, const rs_all_values_3_t *v);
rs_status_t rs_dec_all_values_3(const rs_msg_t *msg, rs_all_values_3_t *out);

/* ------------------------------------------------ ACK / NACK */
/* 0x3F ACK, 0x3E NACK (actuator -> host). armms-ros reads uint32[0] as the
 * acknowledged command ID; not confirmed, so the other words stay raw. */
typedef struct rs_ack {
  uint32_t acked_cmd;     /* word 0 */
  uint32_t word_raw[3];   /* words 1..3 */
} rs_ack_t;
/* cmd is RS_CMD_ACK or RS_CMD_NACK. */
rs_status_t rs_enc_ack(rs_msg_t *msg, uint16_t cmd, uint8_t src, const rs_ack_t *v);
/* Accepts 0x3F and 0x3E; *is_ack_out (may be NULL) tells which. */
rs_status_t rs_dec_ack(const rs_msg_t *msg, rs_ack_t *out, bool *is_ack_out);

/* ------------------------------------------------ torque-mode handshake */
/* 0x208 SEND_TORQUE_CONFIG_SAFETY: float32[0] max torque (Nm), float32[1]
 * safety factor (1.0 = off). Answered with 0x3F ACK. */
typedef struct rs_torque_safety {
  float max_torque_Nm;
  float safety_factor;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_safety_t;
rs_status_t rs_enc_torque_safety(rs_msg_t *msg, uint8_t dst, const rs_torque_safety_t *v);
rs_status_t rs_dec_torque_safety(const rs_msg_t *msg, rs_torque_safety_t *out);

/* 0x201 GET_TORQUE_VALIDATION_REQUEST: request, data zero. */
rs_status_t rs_enc_torque_validation_request(rs_msg_t *msg, uint8_t dst);

/* 0x202 SEND_TORQUE_VALIDATION: uint32[0] == 1 means the torque check passed. */
#define RS_TORQUE_VALID 1u
typedef struct rs_torque_validation {
  uint32_t value_raw; /* word 0 */
  bool valid;         /* decode only: value_raw == RS_TORQUE_VALID */
} rs_torque_validation_t;
rs_status_t rs_enc_torque_validation(rs_msg_t *msg, uint8_t src, const rs_torque_validation_t *v);
rs_status_t rs_dec_torque_validation(const rs_msg_t *msg, rs_torque_validation_t *out);

/* 0x203 SWITCH_CONTROL_MODE_REQUEST: uint32[0] = 1 torque, 0 position. */
typedef enum rs_ctrl_mode {
  RS_CTRL_MODE_POSITION = 0,
  RS_CTRL_MODE_TORQUE = 1
} rs_ctrl_mode_t;
rs_status_t rs_enc_switch_mode_request(rs_msg_t *msg, uint8_t dst, rs_ctrl_mode_t mode);
/* *mode_raw_out gets word 0; RS_OK even for values other than 0/1 (reported
 * faithfully; *known_out, may be NULL, says whether it is 0 or 1). */
rs_status_t rs_dec_switch_mode_request(const rs_msg_t *msg, uint32_t *mode_raw_out, bool *known_out);

/* 0x204 SWITCH_CONTROL_MODE_REPLY: uint32[0] 257 = torque mode active,
 * 1 = position mode, 0 = no mode reported (switch not performed). */
typedef enum rs_mode_reply {
  RS_MODE_REPLY_NONE = 0,
  RS_MODE_REPLY_POSITION = 1,
  RS_MODE_REPLY_TORQUE = 257
} rs_mode_reply_t;
typedef struct rs_switch_mode_reply {
  uint32_t value_raw;  /* word 0 */
  bool known;          /* decode only: value_raw is one of rs_mode_reply_t */
} rs_switch_mode_reply_t;
rs_status_t rs_enc_switch_mode_reply(rs_msg_t *msg, uint8_t src, uint32_t value_raw);
rs_status_t rs_dec_switch_mode_reply(const rs_msg_t *msg, rs_switch_mode_reply_t *out);

/* ------------------------------------------------ errors */
/* 0x30 REPORT_ERROR: uint32[1] is the error type (abr_jaco2's table). */
typedef enum rs_error_type {
  RS_ERROR_NONE = 0,
  RS_ERROR_TEMPERATURE_1 = 1,
  RS_ERROR_TEMPERATURE_2 = 2,
  RS_ERROR_VELOCITY = 3,
  RS_ERROR_POSITION_LIMITATION = 4,
  RS_ERROR_ABSOLUTE_POSITION = 5,
  RS_ERROR_RELATIVE_POSITION = 6,
  RS_ERROR_COMMAND = 7,
  RS_ERROR_CURRENT = 8,
  RS_ERROR_TORQUE = 9
} rs_error_type_t;
#define RS_ERROR_TYPE_COUNT 10u
/* "NONE", "TEMPERATURE", ... ; "UNKNOWN" for values >= RS_ERROR_TYPE_COUNT. */
const char *rs_error_type_name(uint32_t error_type);

typedef struct rs_error_report {
  uint32_t error_type;  /* word 1, raw (may exceed the known table) */
  bool known;           /* decode only: error_type < RS_ERROR_TYPE_COUNT */
  uint32_t word0_raw;   /* meaning not established */
  uint32_t word2_raw;
  uint32_t word3_raw;
} rs_error_report_t;
rs_status_t rs_enc_error_report(rs_msg_t *msg, uint8_t src, const rs_error_report_t *v);
rs_status_t rs_dec_error_report(const rs_msg_t *msg, rs_error_report_t *out);

/* 0x33 CLEAR_FAULT_FLAG: uint32[1] = the error to clear (abr_jaco2: 0 clears
 * all). Other words zero. */
rs_status_t rs_enc_clear_fault(rs_msg_t *msg, uint8_t dst, uint32_t error_type);
rs_status_t rs_dec_clear_fault(const rs_msg_t *msg, uint32_t *error_type_out);

/* ------------------------------------------------ torque tuning (abr_jaco2) */
/* 0x209 SEND_TORQUE_CONFIG_FILTERS: four filter settings (unit not public;
 * abr_jaco2 uses 100, 400, 2.5, 50). */
typedef struct rs_torque_filters {
  float velocity_filter;
  float torque_measured_filter;
  float torque_error_filter;
  float control_effort_filter;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_filters_t;
rs_status_t rs_enc_torque_filters(rs_msg_t *msg, uint8_t dst, const rs_torque_filters_t *v);
rs_status_t rs_dec_torque_filters(const rs_msg_t *msg, rs_torque_filters_t *out);

/* 0x212 SEND_TORQUE_CONTROL_LIMITS: float32[0] control gain max, float32[1]
 * torque error rate limiter (Nm, per step as abr_jaco2 assumes); words 2, 3
 * unused (zero). */
typedef struct rs_torque_limits {
  float control_gain_max;
  float torque_error_rate_Nm;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_limits_t;
rs_status_t rs_enc_torque_limits(rs_msg_t *msg, uint8_t dst, const rs_torque_limits_t *v);
rs_status_t rs_dec_torque_limits(const rs_msg_t *msg, rs_torque_limits_t *out);

/* 0x213 SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED. */
typedef struct rs_torque_feedforward {
  float velocity_under_gain;
  float current_voltage_conversion;
  float static_friction;
  float max_static_friction;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_feedforward_t;
rs_status_t rs_enc_torque_feedforward(rs_msg_t *msg, uint8_t dst, const rs_torque_feedforward_t *v);
rs_status_t rs_dec_torque_feedforward(const rs_msg_t *msg, rs_torque_feedforward_t *out);

/* 0x214 SEND_TORQUE_CONFIG_CONTROL_PARAM_1: float32[0] velocity safety limit
 * filter, [1] feed-forward filter, [2] torque inactivity time (ms, sent as a
 * float; abr_jaco2 raised it from 201 to 501 to stop spurious torque-mode
 * exits), [3] error resend time (ms). */
typedef struct rs_torque_params1 {
  float velocity_limit_filter;
  float feedforward_filter;
  float inactivity_time_ms;
  float error_resend_time_ms;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_params1_t;
rs_status_t rs_enc_torque_params1(rs_msg_t *msg, uint8_t dst, const rs_torque_params1_t *v);
rs_status_t rs_dec_torque_params1(const rs_msg_t *msg, rs_torque_params1_t *out);

/* 0x215 SEND_TORQUE_CONFIG_CONTROL_PARAM_2: float32[0] switch threshold,
 * [1] position limit distance, [2] error deadband, [3] torque brake. */
typedef struct rs_torque_params2 {
  float switch_threshold;
  float position_limit_distance;
  float error_deadband;
  float torque_brake;
  uint8_t nonfinite_mask; /* decode only */
} rs_torque_params2_t;
rs_status_t rs_enc_torque_params2(rs_msg_t *msg, uint8_t dst, const rs_torque_params2_t *v);
rs_status_t rs_dec_torque_params2(const rs_msg_t *msg, rs_torque_params2_t *out);

/* ------------------------------------------------ calibration commands */
/* 0x26 PROGRAM_JOINT_ZERO and 0x41 SET_ZERO_TORQUESENSOR: requests whose data
 * layout is not public; sent with the raw words of p, or all zero when p is
 * NULL. Both change the actuator's calibration permanently (Kinova: "do not
 * use if you are not familiar with the procedure"): the firmware must gate them. */
rs_status_t rs_enc_program_joint_zero(rs_msg_t *msg, uint8_t dst, const rs_raw_payload_t *p);
rs_status_t rs_enc_set_zero_torque_sensor(rs_msg_t *msg, uint8_t dst, const rs_raw_payload_t *p);

#ifdef __cplusplus
}
#endif

#endif /* RS485_RS_CODEC_H */
