// rs_codec: golden vectors for every typed message, round trips, errors.
//
// Every vector below was written by hand from the layout in rs_codec.h:
// header = cmd (LE int16), src, dst; float32 values are their IEEE-754 bit
// patterns stored little-endian, e.g. 90.0f = 0x42B40000 -> "00 00 b4 42".
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rs_test_util.h"

using rs_test::msg_from_hex;
using rs_test::msg_hex;
using rs_test::norm;

static const char *kZero16 = "00000000 00000000 00000000 00000000";

// ---------------------------------------------------------------- 0x01/0x02
TEST(RsCodec, GetActualPosition) {
  rs_msg_t m;
  ASSERT_EQ(rs_enc_get_actual_position(&m, 0x10), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(std::string("01 00 00 10") + kZero16));
  EXPECT_EQ(rs_enc_get_actual_position(&m, 0x00), RS_ERR_ROUTE);  // to the host itself
  EXPECT_EQ(rs_enc_get_actual_position(&m, 0x20), RS_ERR_ADDR_DST);
}

// 0x02 from 0x10: current 0.5 A = 3f000000, position -45.25 deg = c2350000,
// velocity 10 deg/s = 41200000, torque -2 Nm = c0000000.
static const char *kActualPos = "02 00 10 00  00 00 00 3f  00 00 35 c2  00 00 20 41  00 00 00 c0";
// Same values from 0x12 as 0x15 SEND_ALL_VALUES_1.
static const char *kAllValues1 = "15 00 12 00  00 00 00 3f  00 00 35 c2  00 00 20 41  00 00 00 c0";

TEST(RsCodec, MotionStateGolden) {
  rs_motion_state_t v{0.5f, -45.25f, 10.0f, -2.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_actual_position(&m, 0x10, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kActualPos));
  ASSERT_EQ(rs_enc_all_values_1(&m, 0x12, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kAllValues1));

  rs_motion_state_t d{};
  rs_msg_t in = msg_from_hex(kAllValues1);
  ASSERT_EQ(rs_dec_all_values_1(&in, &d), RS_OK);
  EXPECT_EQ(d.current_A, 0.5f);
  EXPECT_EQ(d.position_deg, -45.25f);
  EXPECT_EQ(d.velocity_degps, 10.0f);
  EXPECT_EQ(d.torque_Nm, -2.0f);
  EXPECT_EQ(d.nonfinite_mask, 0);
  EXPECT_EQ(rs_dec_actual_position(&in, &d), RS_ERR_CMD_MISMATCH);
  in = msg_from_hex(kActualPos);
  ASSERT_EQ(rs_dec_actual_position(&in, &d), RS_OK);
  EXPECT_EQ(d.position_deg, -45.25f);
  // A reply must come from an actuator.
  EXPECT_EQ(rs_enc_all_values_1(&m, 0x00, &v), RS_ERR_ROUTE);
}

TEST(RsCodec, MotionStateNonFiniteReportedNotRejected) {
  rs_msg_t in = msg_from_hex("15 00 12 00  00 00 c0 7f  00 00 80 7f  00 00 20 41  00 00 80 ff");
  rs_motion_state_t d{};
  ASSERT_EQ(rs_dec_all_values_1(&in, &d), RS_OK);
  EXPECT_EQ(d.nonfinite_mask, 0x0B);  // words 0 (NaN), 1 (+inf), 3 (-inf)
  EXPECT_TRUE(std::isnan(d.current_A));
  EXPECT_TRUE(std::isinf(d.position_deg));
  EXPECT_EQ(d.velocity_degps, 10.0f);
  EXPECT_TRUE(std::isinf(d.torque_Nm) && d.torque_Nm < 0);
}

TEST(RsCodec, WrappedAnglesPassThrough) {
  // Actuators report unwrapped angles (kinova-ros #422): 440.8 deg stays.
  rs_motion_state_t v{0.0f, 440.8f, 0.0f, 0.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_all_values_1(&m, 0x11, &v), RS_OK);
  rs_motion_state_t d{};
  ASSERT_EQ(rs_dec_all_values_1(&m, &d), RS_OK);
  EXPECT_EQ(d.position_deg, 440.8f);
}

// ---------------------------------------------------------------- 0x10/0x11
// 0x10 to finger 0x16, 12.5 deg = 41480000 in words 0 and 1.
static const char *kPosCmd = "10 00 00 16  00 00 48 41  00 00 48 41  00 00 00 00  00 00 00 00";

TEST(RsCodec, PositionCommandGolden) {
  rs_position_cmd_t v{12.5f, false, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_position_cmd(&m, 0x16, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kPosCmd));
  rs_position_cmd_t d{};
  ASSERT_EQ(rs_dec_position_cmd(&m, &d), RS_OK);
  EXPECT_EQ(d.position_deg, 12.5f);
  EXPECT_TRUE(d.words_equal);
  rs_msg_t bad = msg_from_hex("10 00 00 16  00 00 48 41  00 00 49 41  00 00 00 00  00 00 00 00");
  ASSERT_EQ(rs_dec_position_cmd(&bad, &d), RS_OK);
  EXPECT_FALSE(d.words_equal);  // reported, the firmware decides
}

// 0x11 from 0x10, read like 0x02: current 0.5 (3f000000), position 2.0 deg
// (40000000), velocity -1.0 (bf800000), torque 3.5 Nm (40600000).
TEST(RsCodec, PositionCurrentGoldenIsThe0x02Layout) {
  rs_position_current_t v{0.5f, 2.0f, -1.0f, 3.5f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_position_current(&m, 0x10, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("11 00 10 00  00 00 00 3f  00 00 00 40  00 00 80 bf  00 00 60 40"));
  rs_position_current_t d{};
  ASSERT_EQ(rs_dec_position_current(&m, &d), RS_OK);
  EXPECT_EQ(d.position_deg, 2.0f);  // f32[1], as abr_jaco2 reads it
  EXPECT_EQ(d.torque_Nm, 3.5f);     // f32[3]
  EXPECT_EQ(d.current_A, 0.5f);
  EXPECT_EQ(d.velocity_degps, -1.0f);
  EXPECT_EQ(d.nonfinite_mask, 0u);
  // The same words as a 0x02 decode to the same fields.
  rs_msg_t m2 = m;
  m2.cmd = RS_CMD_SEND_ACTUALPOSITION;
  rs_motion_state_t a{};
  ASSERT_EQ(rs_dec_actual_position(&m2, &a), RS_OK);
  EXPECT_EQ(a.position_deg, d.position_deg);
  EXPECT_EQ(a.torque_Nm, d.torque_Nm);
  EXPECT_EQ(rs_dec_position_current(&m2, &d), RS_ERR_CMD_MISMATCH);
}

// ---------------------------------------------------------------- 0x14
// To 0x10: position 90 deg = 42b40000, word 1 = 0, torque 1.5 Nm = 3fc00000,
// word 3 = (1750 = 0x06d6) << 16 | mode 1 << 8 | damping 0 = 0x06d60100.
static const char *kPosTorque = "14 00 00 10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06";

TEST(RsCodec, PosTorqueGoldenDefaultConfig) {
  rs_pos_torque_cmd_t v{};
  v.position_deg = 90.0f;
  v.torque_Nm = 1.5f;
  v.torque_kp = 1750;
  v.control_mode = 1;
  v.damping = 0;
  v.extended_reply = true;  // no flag word by default: not written
  rs_msg_t m;
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, 0x10, &v, nullptr), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kPosTorque));

  rs_pos_torque_cmd_t d{};
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, nullptr), RS_OK);
  EXPECT_EQ(d.position_deg, 90.0f);
  EXPECT_EQ(d.torque_Nm, 1.5f);
  EXPECT_EQ(d.torque_kp, 1750);
  EXPECT_EQ(d.control_mode, 1);
  EXPECT_EQ(d.damping, 0);
  EXPECT_EQ(d.word1_raw, 0u);
  EXPECT_FALSE(d.reply_flag_known);
}

TEST(RsCodec, PosTorqueFieldPacking) {
  // Kp 0xABCD, mode 0x12, damping 0x34 -> word 3 = 0xABCD1234 -> "34 12 cd ab";
  // to 0x15 with 0x200, position 0, torque -2 = c0000000.
  rs_pos_torque_cmd_t v{};
  v.torque_Nm = -2.0f;
  v.torque_kp = 0xABCD;
  v.control_mode = 0x12;
  v.damping = 0x34;
  rs_msg_t m;
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND, 0x15, &v, nullptr), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("00 02 00 15  00 00 00 00  00 00 00 00  00 00 00 c0  34 12 cd ab"));
  rs_pos_torque_cmd_t d{};
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, nullptr), RS_OK);
  EXPECT_EQ(d.torque_kp, 0xABCD);
  EXPECT_EQ(d.control_mode, 0x12);
  EXPECT_EQ(d.damping, 0x34);
  EXPECT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_GET_POSITION_COMMAND, 0x15, &v, nullptr), RS_ERR_ARG);
}

// 0x200 (abr_jaco2 2019) to 0x11: joint 2's Kp 1500 = 0x05dc, mode 1, damping 0
// -> word 3 = 0x05dc0100; word 1 is the caller's (here 3, the integer measured
// torque of a start-up test torque), never the 0x14 reply flag.
TEST(RsCodec, Cmd0x200WordOneIsRawNeverTheReplyFlag) {
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  cfg.reply_flag_word = 1;
  rs_pos_torque_cmd_t v{};
  v.position_deg = 180.0f;  // 43340000
  v.torque_Nm = 0.0f;
  v.torque_kp = 1500;
  v.control_mode = 1;
  v.extended_reply = true;
  v.word1_raw = 3;
  rs_msg_t m;
  const rs_codec_cfg_t *cfgs[] = {nullptr, &cfg};
  for (const rs_codec_cfg_t *c : cfgs) {
    ASSERT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND, 0x11, &v, c), RS_OK);
    EXPECT_EQ(msg_hex(m), norm("00 02 00 11  00 00 34 43  03 00 00 00  00 00 00 00  00 01 dc 05"));
    rs_pos_torque_cmd_t d{};
    ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, c), RS_OK);
    EXPECT_EQ(d.word1_raw, 3u);
    EXPECT_EQ(d.torque_kp, 1500);
    EXPECT_EQ(d.control_mode, 1);
    EXPECT_FALSE(d.reply_flag_known);
  }
  // The same value in 0x14 is ignored there: word 1 is the flag (or 0).
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, 0x11, &v, nullptr), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("14 00 00 11  00 00 34 43  00 00 00 00  00 00 00 00  00 01 dc 05"));
}

TEST(RsCodec, PosTorqueReplyFlagWord) {
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  EXPECT_EQ(cfg.reply_flag_word, RS_REPLY_FLAG_NONE);
  cfg.reply_flag_word = 1;
  ASSERT_EQ(rs_codec_cfg_check(&cfg), RS_OK);
  rs_pos_torque_cmd_t v{};
  v.position_deg = 90.0f;
  v.torque_Nm = 1.5f;
  v.torque_kp = 1750;
  v.control_mode = 1;
  v.extended_reply = true;
  rs_msg_t m;
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, 0x10, &v, &cfg), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("14 00 00 10  00 00 b4 42  01 00 00 00  00 00 c0 3f  00 01 d6 06"));
  rs_pos_torque_cmd_t d{};
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, &cfg), RS_OK);
  EXPECT_TRUE(d.reply_flag_known);
  EXPECT_TRUE(d.extended_reply);
  v.extended_reply = false;
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, 0x10, &v, &cfg), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kPosTorque));
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, &cfg), RS_OK);
  EXPECT_TRUE(d.reply_flag_known);
  EXPECT_FALSE(d.extended_reply);
  // A value that is neither configured value is reported as unknown.
  ASSERT_EQ(rs_msg_set_u32(&m, 1, 7), RS_OK);
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, &cfg), RS_OK);
  EXPECT_FALSE(d.reply_flag_known);
  EXPECT_EQ(d.word1_raw, 7u);
}

TEST(RsCodec, ConfigRejectsCollidingWords) {
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  for (uint8_t w : {0, 2, 3, 4}) {
    cfg.reply_flag_word = w;
    EXPECT_EQ(rs_codec_cfg_check(&cfg), RS_ERR_CONFIG) << int(w);
    rs_pos_torque_cmd_t v{};
    rs_msg_t m = msg_from_hex(kPosTorque);
    EXPECT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, 0x10, &v, &cfg), RS_ERR_CONFIG);
    EXPECT_EQ(rs_dec_pos_torque_cmd(&m, &v, &cfg), RS_ERR_CONFIG);
  }
  cfg.reply_flag_word = 1;
  cfg.reply_flag_extended = cfg.reply_flag_short = 1;
  EXPECT_EQ(rs_codec_cfg_check(&cfg), RS_ERR_CONFIG);
}

TEST(RsCodec, PosTorqueNonFinite) {
  rs_pos_torque_cmd_t v{};
  v.position_deg = 0.0f;
  v.torque_Nm = std::numeric_limits<float>::quiet_NaN();
  rs_msg_t m;
  // The encoder passes NaN through: the firmware's safety layer owns that.
  ASSERT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, 0x10, &v, nullptr), RS_OK);
  rs_pos_torque_cmd_t d{};
  ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &d, nullptr), RS_OK);
  EXPECT_EQ(d.nonfinite_mask, 0x04);
}

TEST(RsCodec, PosAllValuesPositionUseGolden) {
  // 0x14 position use to 0x11: 90 deg = 42b40000 in words 0 and 1, word 2 = 1
  // (abr_jaco2 ApplyQ), word 3 = 0.
  rs_pos_all_values_cmd_t v{};
  v.position_deg = 90.0f;
  v.extended_reply = true;
  rs_msg_t m;
  ASSERT_EQ(rs_enc_pos_all_values_cmd(&m, 0x11, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("14 00 00 11  00 00 b4 42  00 00 b4 42  01 00 00 00  00 00 00 00"));
  rs_pos_all_values_cmd_t d{};
  ASSERT_EQ(rs_dec_pos_all_values_cmd(&m, &d), RS_OK);
  EXPECT_EQ(d.position_deg, 90.0f);
  EXPECT_TRUE(d.words_equal);
  EXPECT_TRUE(d.extended_reply);
  EXPECT_EQ(d.word2_raw, 1u);
  v.extended_reply = false;
  ASSERT_EQ(rs_enc_pos_all_values_cmd(&m, 0x11, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("14 00 00 11  00 00 b4 42  00 00 b4 42  00 00 00 00  00 00 00 00"));
  rs_msg_t other = msg_from_hex(kPosCmd);
  EXPECT_EQ(rs_dec_pos_all_values_cmd(&other, &d), RS_ERR_CMD_MISMATCH);
}

// ---------------------------------------------------------------- 0x16/0x17
// 0x16 from 0x15: PWM 0.25 = 3e800000, optical 180 deg = 43340000,
// accel x 1000 = 03e8 -> "e8 03", y -1000 = fc18 -> "18 fc", z 0,
// temperature 3550 = 0dde -> "de 0d" (35.50 degC).
static const char *kAllValues2 = "16 00 15 00  00 00 80 3e  00 00 34 43  e8 03 18 fc  00 00 de 0d";

TEST(RsCodec, AllValues2Golden) {
  rs_all_values_2_t v{};
  v.pwm_raw = 0.25f;
  v.optical_position_deg = 180.0f;
  v.accel_raw[0] = 1000;
  v.accel_raw[1] = -1000;
  v.accel_raw[2] = 0;
  v.temperature_raw = 3550;
  rs_msg_t m;
  ASSERT_EQ(rs_enc_all_values_2(&m, 0x15, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kAllValues2));
  rs_all_values_2_t d{};
  rs_msg_t in = msg_from_hex(kAllValues2);
  ASSERT_EQ(rs_dec_all_values_2(&in, &d), RS_OK);
  EXPECT_EQ(d.pwm_raw, 0.25f);
  EXPECT_EQ(d.optical_position_deg, 180.0f);
  EXPECT_EQ(d.accel_raw[0], 1000);
  EXPECT_EQ(d.accel_raw[1], -1000);
  EXPECT_EQ(d.accel_raw[2], 0);
  EXPECT_EQ(d.temperature_raw, 3550);
  EXPECT_NEAR(d.accel_scaled[0], 1.0f, 1e-6f);
  EXPECT_NEAR(d.accel_scaled[1], -1.0f, 1e-6f);
  EXPECT_NEAR(d.temperature_degC, 35.5f, 1e-4f);
}

TEST(RsCodec, AllValues3Raw) {
  rs_all_values_3_t v{{0x11223344u, 0x3F800000u, 0u, 0xFFFFFFFFu}, {}, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_all_values_3(&m, 0x10, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("17 00 10 00  44 33 22 11  00 00 80 3f  00 00 00 00  ff ff ff ff"));
  rs_all_values_3_t d{};
  ASSERT_EQ(rs_dec_all_values_3(&m, &d), RS_OK);
  EXPECT_EQ(d.word_raw[0], 0x11223344u);
  EXPECT_EQ(d.word_f32[1], 1.0f);
  EXPECT_EQ(d.nonfinite_mask, 0x08);  // 0xFFFFFFFF is a NaN pattern
}

// ---------------------------------------------------------------- ACK/NACK
TEST(RsCodec, AckNackGolden) {
  rs_ack_t v{0x208, {0, 0, 0}};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_ack(&m, RS_CMD_ACK, 0x13, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("3f 00 13 00  08 02 00 00  00 00 00 00  00 00 00 00  00 00 00 00"));
  rs_ack_t d{};
  bool is_ack = false;
  ASSERT_EQ(rs_dec_ack(&m, &d, &is_ack), RS_OK);
  EXPECT_TRUE(is_ack);
  EXPECT_EQ(d.acked_cmd, 0x208u);
  v.acked_cmd = 0x14;
  ASSERT_EQ(rs_enc_ack(&m, RS_CMD_NACK, 0x12, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("3e 00 12 00  14 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00"));
  ASSERT_EQ(rs_dec_ack(&m, &d, &is_ack), RS_OK);
  EXPECT_FALSE(is_ack);
  EXPECT_EQ(rs_enc_ack(&m, 0x15, 0x12, &v), RS_ERR_ARG);
  rs_msg_t other = msg_from_hex(kAllValues1);
  EXPECT_EQ(rs_dec_ack(&other, &d, nullptr), RS_ERR_CMD_MISMATCH);
}

// ---------------------------------------------------------------- handshake
TEST(RsCodec, TorqueSafetyGolden) {
  // To 0x13: max 20 Nm = 41a00000, factor 1.0 = 3f800000.
  rs_torque_safety_t v{20.0f, 1.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_safety(&m, 0x13, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("08 02 00 13  00 00 a0 41  00 00 80 3f  00 00 00 00  00 00 00 00"));
  rs_torque_safety_t d{};
  ASSERT_EQ(rs_dec_torque_safety(&m, &d), RS_OK);
  EXPECT_EQ(d.max_torque_Nm, 20.0f);
  EXPECT_EQ(d.safety_factor, 1.0f);
}

TEST(RsCodec, TorqueValidationGolden) {
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_validation_request(&m, 0x10), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(std::string("01 02 00 10") + kZero16));
  rs_torque_validation_t v{1, false};
  ASSERT_EQ(rs_enc_torque_validation(&m, 0x10, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("02 02 10 00  01 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00"));
  rs_torque_validation_t d{};
  ASSERT_EQ(rs_dec_torque_validation(&m, &d), RS_OK);
  EXPECT_TRUE(d.valid);
  rs_msg_t no = msg_from_hex(std::string("02 02 10 00") + kZero16);
  ASSERT_EQ(rs_dec_torque_validation(&no, &d), RS_OK);
  EXPECT_FALSE(d.valid);
  EXPECT_EQ(d.value_raw, 0u);
}

TEST(RsCodec, SwitchModeGolden) {
  rs_msg_t m;
  ASSERT_EQ(rs_enc_switch_mode_request(&m, 0x14, RS_CTRL_MODE_TORQUE), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("03 02 00 14  01 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00"));
  uint32_t mode = 9;
  bool known = false;
  ASSERT_EQ(rs_dec_switch_mode_request(&m, &mode, &known), RS_OK);
  EXPECT_EQ(mode, 1u);
  EXPECT_TRUE(known);
  ASSERT_EQ(rs_enc_switch_mode_request(&m, 0x14, RS_CTRL_MODE_POSITION), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(std::string("03 02 00 14") + kZero16));
  EXPECT_EQ(rs_enc_switch_mode_request(&m, 0x14, static_cast<rs_ctrl_mode_t>(2)), RS_ERR_ARG);

  // Reply 257 = 0x101 -> "01 01 00 00": torque mode active.
  ASSERT_EQ(rs_enc_switch_mode_reply(&m, 0x14, RS_MODE_REPLY_TORQUE), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("04 02 14 00  01 01 00 00  00 00 00 00  00 00 00 00  00 00 00 00"));
  rs_switch_mode_reply_t r{};
  ASSERT_EQ(rs_dec_switch_mode_reply(&m, &r), RS_OK);
  EXPECT_EQ(r.value_raw, 257u);
  EXPECT_TRUE(r.known);
  for (uint32_t val : {0u, 1u}) {
    ASSERT_EQ(rs_enc_switch_mode_reply(&m, 0x14, val), RS_OK);
    ASSERT_EQ(rs_dec_switch_mode_reply(&m, &r), RS_OK);
    EXPECT_EQ(r.value_raw, val);
    EXPECT_TRUE(r.known);
  }
  ASSERT_EQ(rs_enc_switch_mode_reply(&m, 0x14, 256), RS_OK);
  ASSERT_EQ(rs_dec_switch_mode_reply(&m, &r), RS_OK);
  EXPECT_FALSE(r.known);
}

// ---------------------------------------------------------------- errors
TEST(RsCodec, ErrorReportGolden) {
  rs_error_report_t v{};
  v.error_type = RS_ERROR_TORQUE;
  rs_msg_t m;
  ASSERT_EQ(rs_enc_error_report(&m, 0x11, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("30 00 11 00  00 00 00 00  09 00 00 00  00 00 00 00  00 00 00 00"));
  rs_error_report_t d{};
  ASSERT_EQ(rs_dec_error_report(&m, &d), RS_OK);
  EXPECT_EQ(d.error_type, 9u);
  EXPECT_TRUE(d.known);
  EXPECT_STREQ(rs_error_type_name(d.error_type), "TORQUE");
  rs_msg_t unk = msg_from_hex("30 00 11 00  aa 00 00 00  0a 00 00 00  00 00 00 00  00 00 00 00");
  ASSERT_EQ(rs_dec_error_report(&unk, &d), RS_OK);
  EXPECT_EQ(d.error_type, 10u);
  EXPECT_FALSE(d.known);
  EXPECT_EQ(d.word0_raw, 0xAAu);
  EXPECT_STREQ(rs_error_type_name(10), "UNKNOWN");
}

TEST(RsCodec, ErrorTypeNames) {
  const char *expect[] = {"NONE",     "TEMPERATURE",       "TEMPERATURE",       "VELOCITY",
                          "POSITION_LIMITATION", "ABSOLUTE_POSITION", "RELATIVE_POSITION",
                          "COMMAND",  "CURRENT",           "TORQUE"};
  for (uint32_t i = 0; i < RS_ERROR_TYPE_COUNT; ++i) EXPECT_STREQ(rs_error_type_name(i), expect[i]);
  EXPECT_STREQ(rs_error_type_name(0xFFFFFFFFu), "UNKNOWN");
}

TEST(RsCodec, ClearFaultGolden) {
  rs_msg_t m;
  ASSERT_EQ(rs_enc_clear_fault(&m, 0x11, RS_ERROR_TORQUE), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("33 00 00 11  00 00 00 00  09 00 00 00  00 00 00 00  00 00 00 00"));
  uint32_t e = 0;
  ASSERT_EQ(rs_dec_clear_fault(&m, &e), RS_OK);
  EXPECT_EQ(e, 9u);
}

// ---------------------------------------------------------------- tuning
TEST(RsCodec, TorqueFiltersGolden) {
  // 100 = 42c80000, 400 = 43c80000, 2.5 = 40200000, 50 = 42480000.
  rs_torque_filters_t v{100.0f, 400.0f, 2.5f, 50.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_filters(&m, 0x10, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("09 02 00 10  00 00 c8 42  00 00 c8 43  00 00 20 40  00 00 48 42"));
  rs_torque_filters_t d{};
  ASSERT_EQ(rs_dec_torque_filters(&m, &d), RS_OK);
  EXPECT_EQ(d.velocity_filter, 100.0f);
  EXPECT_EQ(d.torque_measured_filter, 400.0f);
  EXPECT_EQ(d.torque_error_filter, 2.5f);
  EXPECT_EQ(d.control_effort_filter, 50.0f);
}

TEST(RsCodec, TorqueLimitsGolden) {
  // 4.0 = 40800000, 0.02f = 3ca3d70a.
  rs_torque_limits_t v{4.0f, 0.02f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_limits(&m, 0x11, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("12 02 00 11  00 00 80 40  0a d7 a3 3c  00 00 00 00  00 00 00 00"));
  rs_torque_limits_t d{};
  ASSERT_EQ(rs_dec_torque_limits(&m, &d), RS_OK);
  EXPECT_EQ(d.control_gain_max, 4.0f);
  EXPECT_EQ(d.torque_error_rate_Nm, 0.02f);
}

TEST(RsCodec, TorqueFeedforwardGolden) {
  // 0.8f = 3f4ccccd, 125 = 42fa0000, 2 = 40000000.
  rs_torque_feedforward_t v{0.8f, 125.0f, 2.0f, 2.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_feedforward(&m, 0x12, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("13 02 00 12  cd cc 4c 3f  00 00 fa 42  00 00 00 40  00 00 00 40"));
  rs_torque_feedforward_t d{};
  ASSERT_EQ(rs_dec_torque_feedforward(&m, &d), RS_OK);
  EXPECT_EQ(d.velocity_under_gain, 0.8f);
  EXPECT_EQ(d.current_voltage_conversion, 125.0f);
  EXPECT_EQ(d.static_friction, 2.0f);
  EXPECT_EQ(d.max_static_friction, 2.0f);
}

TEST(RsCodec, TorqueParams1Golden) {
  // 50 = 42480000, 1 = 3f800000, inactivity 501 ms = 43fa8000, 200 = 43480000.
  rs_torque_params1_t v{50.0f, 1.0f, 501.0f, 200.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_params1(&m, 0x13, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("14 02 00 13  00 00 48 42  00 00 80 3f  00 80 fa 43  00 00 48 43"));
  rs_torque_params1_t d{};
  ASSERT_EQ(rs_dec_torque_params1(&m, &d), RS_OK);
  EXPECT_EQ(d.inactivity_time_ms, 501.0f);
  EXPECT_EQ(d.error_resend_time_ms, 200.0f);
  EXPECT_EQ(d.velocity_limit_filter, 50.0f);
  EXPECT_EQ(d.feedforward_filter, 1.0f);
}

TEST(RsCodec, TorqueParams2Golden) {
  // 4 = 40800000, 5 = 40a00000, 1 = 3f800000, 0.
  rs_torque_params2_t v{4.0f, 5.0f, 1.0f, 0.0f, 0};
  rs_msg_t m;
  ASSERT_EQ(rs_enc_torque_params2(&m, 0x14, &v), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("15 02 00 14  00 00 80 40  00 00 a0 40  00 00 80 3f  00 00 00 00"));
  rs_torque_params2_t d{};
  ASSERT_EQ(rs_dec_torque_params2(&m, &d), RS_OK);
  EXPECT_EQ(d.switch_threshold, 4.0f);
  EXPECT_EQ(d.position_limit_distance, 5.0f);
  EXPECT_EQ(d.error_deadband, 1.0f);
  EXPECT_EQ(d.torque_brake, 0.0f);
}

TEST(RsCodec, CalibrationCommands) {
  rs_msg_t m;
  ASSERT_EQ(rs_enc_program_joint_zero(&m, 0x15, nullptr), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(std::string("26 00 00 15") + kZero16));
  ASSERT_EQ(rs_enc_set_zero_torque_sensor(&m, 0x15, nullptr), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(std::string("41 00 00 15") + kZero16));
  rs_raw_payload_t p{{1, 0, 0, 0x80000000u}};
  ASSERT_EQ(rs_enc_program_joint_zero(&m, 0x15, &p), RS_OK);
  EXPECT_EQ(msg_hex(m), norm("26 00 00 15  01 00 00 00  00 00 00 00  00 00 00 00  00 00 00 80"));
  rs_raw_payload_t d{};
  ASSERT_EQ(rs_dec_raw(&m, &d), RS_OK);
  EXPECT_EQ(d.word_raw[3], 0x80000000u);
  EXPECT_EQ(rs_enc_set_zero_torque_sensor(&m, 0x00, nullptr), RS_ERR_ROUTE);
}

// ---------------------------------------------------------------- generic
TEST(RsCodec, EncodersRefuseImplausibleAddresses) {
  rs_msg_t m;
  rs_torque_safety_t s{1.0f, 1.0f, 0};
  EXPECT_EQ(rs_enc_torque_safety(&m, 0x19, &s), RS_ERR_ADDR_DST);
  EXPECT_EQ(rs_enc_torque_safety(&m, 0x00, &s), RS_ERR_ROUTE);
  rs_motion_state_t v{};
  EXPECT_EQ(rs_enc_all_values_1(&m, 0x0F, &v), RS_ERR_ADDR_SRC);
  EXPECT_EQ(rs_enc_request(&m, 0x15, 0x10), RS_ERR_DIRECTION);  // a reply as a request
  EXPECT_EQ(rs_enc_request(&m, 0x12, 0x10), RS_ERR_CMD_UNKNOWN);
  EXPECT_EQ(rs_enc_torque_safety(&m, 0x10, nullptr), RS_ERR_NULL);
  EXPECT_EQ(rs_dec_torque_safety(&m, nullptr), RS_ERR_NULL);
}

TEST(RsCodec, DecodersCheckCommand) {
  rs_msg_t m = msg_from_hex(kPosTorque);
  rs_torque_safety_t a;
  rs_torque_filters_t b;
  rs_torque_params1_t c;
  rs_torque_params2_t d;
  rs_error_report_t e;
  rs_all_values_2_t f;
  rs_pos_torque_cmd_t g;
  EXPECT_EQ(rs_dec_torque_safety(&m, &a), RS_ERR_CMD_MISMATCH);
  EXPECT_EQ(rs_dec_torque_filters(&m, &b), RS_ERR_CMD_MISMATCH);
  EXPECT_EQ(rs_dec_torque_params1(&m, &c), RS_ERR_CMD_MISMATCH);
  EXPECT_EQ(rs_dec_torque_params2(&m, &d), RS_ERR_CMD_MISMATCH);
  EXPECT_EQ(rs_dec_error_report(&m, &e), RS_ERR_CMD_MISMATCH);
  EXPECT_EQ(rs_dec_all_values_2(&m, &f), RS_ERR_CMD_MISMATCH);
  rs_msg_t r = msg_from_hex(kAllValues2);
  EXPECT_EQ(rs_dec_pos_torque_cmd(&r, &g, nullptr), RS_ERR_CMD_MISMATCH);
}

// Seeded property: random field values survive encode -> bytes -> decode.
TEST(RsCodec, RoundTripProperty) {
  rs_test::Rng rng(42);
  for (int i = 0; i < 20000; ++i) {
    rs_pos_torque_cmd_t v{};
    v.position_deg = rs_f32_from_bits(static_cast<uint32_t>(rng.next()));
    v.torque_Nm = rs_f32_from_bits(static_cast<uint32_t>(rng.next()));
    v.torque_kp = static_cast<uint16_t>(rng.next());
    v.control_mode = rng.byte();
    v.damping = rng.byte();
    const uint8_t dst = static_cast<uint8_t>(0x10 + rng.below(9));
    rs_msg_t m;
    ASSERT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, dst, &v, nullptr), RS_OK);
    uint8_t bytes[RS_MSG_SIZE];
    ASSERT_EQ(rs_msg_encode(&m, bytes, sizeof bytes), RS_OK);
    rs_msg_t back;
    ASSERT_EQ(rs_msg_decode(bytes, sizeof bytes, &back), RS_OK);
    ASSERT_EQ(rs_msg_validate(&back), RS_OK);
    rs_pos_torque_cmd_t d{};
    ASSERT_EQ(rs_dec_pos_torque_cmd(&back, &d, nullptr), RS_OK);
    ASSERT_EQ(rs_f32_to_bits(d.position_deg), rs_f32_to_bits(v.position_deg));
    ASSERT_EQ(rs_f32_to_bits(d.torque_Nm), rs_f32_to_bits(v.torque_Nm));
    ASSERT_EQ(d.torque_kp, v.torque_kp);
    ASSERT_EQ(d.control_mode, v.control_mode);
    ASSERT_EQ(d.damping, v.damping);
    ASSERT_EQ(d.nonfinite_mask,
              (rs_f32_is_finite(v.position_deg) ? 0 : 1) | (rs_f32_is_finite(v.torque_Nm) ? 0 : 4));
  }
}
