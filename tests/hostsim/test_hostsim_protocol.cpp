// Protocol conformance of jaco-hostsim, driven over the pty as a firmware would: discovery,
// the torque-mode handshake (accepted and refused), the watchdog fallback and its report,
// error reports and clearing, calibration messages, position commands, framing and pacing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "client.hpp"

using namespace hstest;

namespace {

constexpr uint8_t kJ0 = RS_ADDR_JOINT_FIRST;

class Protocol : public ::testing::Test {
 protected:
  void start(hostsim::SimOptions o = {}) {
    o.mode = hostsim::SimMode::kLockstep;
    runner_.reset(new SimRunner(o));
    std::string err;
    ASSERT_TRUE(runner_->start(&err)) << err;
    ASSERT_TRUE(client_.open(runner_->link(), static_cast<rs_framing_t>(o.framing)));
  }
  void TearDown() override {
    client_.close_port();
    if (runner_) runner_->stop();
  }
  // One lockstep cycle of 0x01 to all joints; returns every reply (errors included).
  std::vector<rs_msg_t> cycle01() {
    std::vector<rs_msg_t> v;
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
    return round(v);
  }
  // One cycle of 0x14 with the given torques (robot sign) at the given positions.
  std::vector<rs_msg_t> cycle14(const std::array<float, 6>& pos, const std::array<float, 6>& tau) {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) v.push_back(pos_torque(static_cast<uint8_t>(kJ0 + j), pos[j], tau[j]));
    return round(v);
  }
  // Sends the commands plus a finger 0x01 as a marker: the finger is outside the cycle set,
  // so its reply comes right after everything the cycle produced (the pty keeps order).
  // Returns the replies before the marker.
  std::vector<rs_msg_t> round(std::vector<rs_msg_t> v) {
    v.push_back(req(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_FINGER_FIRST));
    EXPECT_TRUE(client_.send_all(v));
    std::vector<rs_msg_t> out;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 3.0) {
      for (const rs_msg_t& m : client_.recv(1, 0.05)) {
        if (m.src == RS_ADDR_FINGER_FIRST) return out;
        out.push_back(m);
      }
    }
    ADD_FAILURE() << "no marker reply";
    return out;
  }
  rs_msg_t one(const rs_msg_t& m) {
    EXPECT_TRUE(client_.send(m));
    std::vector<rs_msg_t> r = client_.recv(1, 2.0);
    EXPECT_EQ(r.size(), 1u);
    return r.empty() ? rs_msg_t{} : r[0];
  }
  std::array<float, 6> positions(const std::vector<rs_msg_t>& replies, uint16_t cmd) {
    std::array<float, 6> p{};
    for (const rs_msg_t& m : of_cmd(replies, cmd)) p[m.src - kJ0] = f32(m, 1);
    return p;
  }
  std::array<float, 6> torques(const std::vector<rs_msg_t>& replies, uint16_t cmd) {
    std::array<float, 6> p{};
    for (const rs_msg_t& m : of_cmd(replies, cmd)) p[m.src - kJ0] = f32(m, 3);
    return p;
  }
  // Torque mode on every joint with the measured torques as test torques (averaged).
  void enter_torque_mode(std::array<float, 6>* pos, std::array<float, 6>* tau) {
    std::array<double, 6> sum{};
    std::vector<rs_msg_t> r;
    for (int k = 0; k < 20; ++k) {
      r = cycle01();
      const std::array<float, 6> t = torques(r, RS_CMD_SEND_ACTUALPOSITION);
      for (size_t j = 0; j < 6; ++j) sum[j] += t[j];
    }
    *pos = positions(r, RS_CMD_SEND_ACTUALPOSITION);
    for (size_t j = 0; j < 6; ++j) (*tau)[j] = static_cast<float>(sum[j] / 20.0);
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) {
      rs_msg_t m;
      rs_torque_safety_t s{a < kJ0 + 3 ? 30.5f : 6.8f, 1.0f, 0};
      ASSERT_EQ(rs_enc_torque_safety(&m, a, &s), RS_OK);
      const rs_msg_t ack = one(m);
      ASSERT_EQ(ack.cmd, RS_CMD_ACK);
      EXPECT_EQ(u32(ack, 0), RS_CMD_SEND_TORQUE_CONFIG_SAFETY);
    }
    cycle14(*pos, *tau);
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) {
      rs_msg_t m;
      rs_enc_torque_validation_request(&m, a);
      const rs_msg_t v = one(m);
      ASSERT_EQ(v.cmd, RS_CMD_SEND_TORQUE_VALIDATION);
      ASSERT_EQ(u32(v, 0), RS_TORQUE_VALID) << "joint " << int(a - kJ0 + 1);
      rs_enc_switch_mode_request(&m, a, RS_CTRL_MODE_TORQUE);
      const rs_msg_t s = one(m);
      ASSERT_EQ(s.cmd, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
      ASSERT_EQ(u32(s, 0), RS_MODE_REPLY_TORQUE);
    }
  }

  // One cycle of 0x200 (the 2019 client's torque command) with the given torques.
  std::vector<rs_msg_t> cycle200(const std::array<float, 6>& pos, const std::array<float, 6>& tau,
                                 const std::array<uint32_t, 6>& word1 = {}) {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) v.push_back(torque_cmd_200(static_cast<uint8_t>(kJ0 + j), pos[j], tau[j], word1[j]));
    return round(v);
  }
  // 0x203 with u32[0] = mode to one joint; returns 0x204's u32[0].
  uint32_t switch_to(uint8_t a, rs_ctrl_mode_t mode) {
    rs_msg_t m;
    rs_enc_switch_mode_request(&m, a, mode);
    const rs_msg_t r = one(m);
    EXPECT_EQ(r.cmd, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
    return u32(r, 0);
  }
  // Positions and torques from 20 cycles of 0x01, torques averaged (the sensor noise out).
  void measure(std::array<float, 6>* pos, std::array<float, 6>* tau) {
    std::array<double, 6> sum{};
    std::vector<rs_msg_t> r;
    for (int k = 0; k < 20; ++k) {
      r = cycle01();
      const std::array<float, 6> t = torques(r, RS_CMD_SEND_ACTUALPOSITION);
      for (size_t j = 0; j < 6; ++j) sum[j] += t[j];
    }
    *pos = positions(r, RS_CMD_SEND_ACTUALPOSITION);
    for (size_t j = 0; j < 6; ++j) (*tau)[j] = static_cast<float>(sum[j] / 20.0);
  }
  // The 2019 entry: measured torques as 0x200 test torques, then 0x203 (1) with no 0x201.
  void enter_torque_mode_2019(std::array<float, 6>* pos, std::array<float, 6>* tau) {
    measure(pos, tau);
    std::array<uint32_t, 6> word1{};
    for (size_t j = 0; j < 6; ++j) word1[j] = static_cast<uint32_t>(static_cast<int32_t>(std::lround((*tau)[j])));
    cycle200(*pos, *tau, word1);
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) ASSERT_EQ(switch_to(a, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  }
  // A setting to one actuator; returns the answer's command (0x3F or 0x3E), checks word 0.
  uint16_t setting(const rs_msg_t& m) {
    const rs_msg_t r = one(m);
    EXPECT_EQ(u32(r, 0), m.cmd) << "the answer names the command";
    return r.cmd;
  }

  std::unique_ptr<SimRunner> runner_;
  Client client_;
};

TEST_F(Protocol, DiscoveryAnswersEveryJointAtTheInitialAngles) {
  hostsim::SimOptions o;
  o.initial_robot_deg = {275.0, 167.5, 57.5, 600.25, 82.7, -395.5};  // beyond +-360 on purpose
  start(o);
  const std::vector<rs_msg_t> r = cycle01();
  const std::vector<rs_msg_t> p = of_cmd(r, RS_CMD_SEND_ACTUALPOSITION);
  ASSERT_EQ(p.size(), 6u);
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(p[j].src, kJ0 + j) << "replies come in command order";
    EXPECT_EQ(p[j].dst, RS_ADDR_HOST);
    EXPECT_NEAR(f32(p[j], 1), o.initial_robot_deg[j], 2e-3) << "joint " << j + 1;
    EXPECT_TRUE(std::isfinite(f32(p[j], 3)));
  }
  // Fingers answer as position-controlled actuators, outside the cycle.
  const rs_msg_t f = one(req(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_FINGER_FIRST));
  EXPECT_EQ(f.cmd, RS_CMD_SEND_ACTUALPOSITION);
  EXPECT_EQ(f.src, RS_ADDR_FINGER_FIRST);
}

TEST_F(Protocol, AllValuesRepliesComeInOrderAndTheArmHoldsInPositionMode) {
  start();
  const std::array<float, 6> p0 = positions(cycle01(), RS_CMD_SEND_ACTUALPOSITION);
  std::vector<rs_msg_t> r;
  for (int k = 0; k < 250; ++k) r = cycle14(p0, {0, 0, 0, 0, 0, 0});  // 0.5 s
  ASSERT_EQ(r.size(), 18u) << "no error report expected";
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(r[3 * j].cmd, RS_CMD_SEND_ALL_VALUES_1);
    EXPECT_EQ(r[3 * j + 1].cmd, RS_CMD_SEND_ALL_VALUES_2);
    EXPECT_EQ(r[3 * j + 2].cmd, RS_CMD_SEND_ALL_VALUES_3);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r[3 * j + static_cast<size_t>(k)].src, kJ0 + j);
    // Position mode holds the arm against gravity (torque word ignored in position mode).
    EXPECT_NEAR(f32(r[3 * j], 1), p0[j], 0.05) << "joint " << j + 1;
    rs_all_values_2_t v2;
    ASSERT_EQ(rs_dec_all_values_2(&r[3 * j + 1], &v2), RS_OK);
    EXPECT_NEAR(v2.temperature_degC, 23.0, 1.0);
    const float g = std::sqrt(v2.accel_scaled[0] * v2.accel_scaled[0] + v2.accel_scaled[1] * v2.accel_scaled[1] +
                              v2.accel_scaled[2] * v2.accel_scaled[2]);
    EXPECT_NEAR(g, 1.0, 0.01) << "accelerometer at rest reads 1 g";
    EXPECT_EQ(u32(r[3 * j + 2], 3) & 1u, 0u) << "0x17 status: position mode";
  }
}

TEST_F(Protocol, TorqueModeHandshakeAcceptsMatchingTorquesAndRefusesOthers) {
  start();
  // Refused first: joint 2 is told a torque 5 Nm away from what holds it.
  std::array<float, 6> pos{}, tau{};
  std::vector<rs_msg_t> r = cycle01();
  pos = positions(r, RS_CMD_SEND_ACTUALPOSITION);
  tau = torques(r, RS_CMD_SEND_ACTUALPOSITION);
  std::array<float, 6> wrong = tau;
  wrong[1] += 5.0f;
  cycle14(pos, wrong);
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, kJ0 + 1);
  rs_msg_t v = one(m);
  ASSERT_EQ(v.cmd, RS_CMD_SEND_TORQUE_VALIDATION);
  EXPECT_EQ(u32(v, 0), 0u);
  rs_enc_switch_mode_request(&m, kJ0 + 1, RS_CTRL_MODE_TORQUE);
  v = one(m);
  ASSERT_EQ(v.cmd, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
  EXPECT_EQ(u32(v, 0), 0u) << "a refused switch answers 0 and stays in position mode";
  r = cycle14(pos, tau);
  EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 1)[0], 3) & 1u, 0u) << "0x17: still position mode";

  // Accepted on every joint with the measured torques.
  enter_torque_mode(&pos, &tau);
  // In torque mode with the holding torques the arm stays put for 0.4 s (drift from
  // sensor noise only); 0x17 reports torque mode.
  for (int k = 0; k < 200; ++k) {
    r = cycle14(pos, tau);
    ASSERT_GE(r.size(), 18u);
  }
  const std::array<float, 6> p1 = positions(r, RS_CMD_SEND_ALL_VALUES_1);
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_NEAR(p1[j], pos[j], 3.0) << "joint " << j + 1;
    EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + static_cast<int>(j))[0], 3) & 1u, 1u);
  }
  EXPECT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR).empty());
  // Back to position mode on request.
  rs_enc_switch_mode_request(&m, kJ0 + 4, RS_CTRL_MODE_POSITION);
  v = one(m);
  EXPECT_EQ(u32(v, 0), RS_MODE_REPLY_POSITION);
}

TEST_F(Protocol, WatchdogFallsBackReportsCommandErrorAndClears) {
  start();
  std::array<float, 6> pos{}, tau{};
  enter_torque_mode(&pos, &tau);
  // 0x214 sets joint 6's inactivity time to 50 ms; the others keep 200 ms.
  rs_msg_t m;
  rs_torque_params1_t p1{0, 0, 50.0f, 0, 0};
  ASSERT_EQ(rs_enc_torque_params1(&m, kJ0 + 5, &p1), RS_OK);
  EXPECT_EQ(one(m).cmd, RS_CMD_ACK);
  cycle14(pos, tau);  // feeds every watchdog once
  // Now only 0x01 cycles (they advance time but do not feed the torque watchdog).
  int first_j6 = -1, first_j1 = -1;
  for (int k = 1; k <= 130 && first_j1 < 0; ++k) {
    const std::vector<rs_msg_t> r = cycle01();
    for (const rs_msg_t& e : of_cmd(r, RS_CMD_REPORT_ERROR)) {
      EXPECT_EQ(u32(e, 1), static_cast<uint32_t>(RS_ERROR_COMMAND));
      if (e.src == kJ0 + 5 && first_j6 < 0) first_j6 = k;
      if (e.src == kJ0 && first_j1 < 0) first_j1 = k;
    }
  }
  // 2 ms per cycle: 50 ms -> cycle 25..27, 200 ms -> cycle 100..102.
  EXPECT_GE(first_j6, 25);
  EXPECT_LE(first_j6, 27);
  EXPECT_GE(first_j1, 100);
  EXPECT_LE(first_j1, 102);
  // The report repeats on every reply burst until cleared with 0x33.
  std::vector<rs_msg_t> r = cycle01();
  EXPECT_EQ(of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 5).size(), 1u);
  rs_enc_clear_fault(&m, kJ0 + 5, RS_ERROR_COMMAND);
  rs_msg_t ack = one(m);
  EXPECT_EQ(ack.cmd, RS_CMD_ACK);
  EXPECT_EQ(u32(ack, 0), RS_CMD_CLEAR_FAULT_FLAG);
  r = cycle01();
  EXPECT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 5).empty());
  EXPECT_EQ(of_cmd(r, RS_CMD_REPORT_ERROR, kJ0).size(), 1u) << "clearing one joint leaves the others";
  // After the fallback the joint holds: a later 0x14 torque word does not move it.
  r = cycle14(positions(r, RS_CMD_SEND_ACTUALPOSITION), {0, 0, 0, 0, 0, 3.0f});
  EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 5)[0], 3) & 1u, 0u);
}

TEST_F(Protocol, TorqueBeyondTheSafetyLimitIsClampedAndReported) {
  start();
  std::array<float, 6> pos{}, tau{};
  enter_torque_mode(&pos, &tau);
  rs_msg_t m;
  rs_torque_safety_t s{1.0f, 1.0f, 0};
  ASSERT_EQ(rs_enc_torque_safety(&m, kJ0 + 5, &s), RS_OK);
  EXPECT_EQ(one(m).cmd, RS_CMD_ACK);
  std::array<float, 6> t2 = tau;
  t2[5] = 2.5f;
  std::vector<rs_msg_t> r = cycle14(pos, t2);
  const std::vector<rs_msg_t> e = of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 5);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(u32(e[0], 1), static_cast<uint32_t>(RS_ERROR_TORQUE));
  // The motor current (0x15 word 0 = torque / 7.8 Nm/A) settles at the 1 Nm limit.
  for (int k = 0; k < 10; ++k) r = cycle14(pos, t2);
  const float i_A = f32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 5)[0], 0);
  EXPECT_NEAR(i_A, 1.0 / 7.8, 1e-3);
  // A non-finite safety limit is refused with NACK.
  rs_torque_safety_t bad{std::nanf(""), 1.0f, 0};
  ASSERT_EQ(rs_enc_torque_safety(&m, kJ0 + 4, &bad), RS_OK);
  EXPECT_EQ(one(m).cmd, RS_CMD_NACK);
}

TEST_F(Protocol, CalibrationZeroesTheTorqueSensorAndProgramsTheJointZero) {
  start();
  auto mean_torque = [&](size_t j) {
    double s = 0;
    for (int k = 0; k < 50; ++k) s += torques(cycle01(), RS_CMD_SEND_ACTUALPOSITION)[j];
    return s / 50.0;
  };
  const double before = mean_torque(1);
  EXPECT_GT(std::fabs(before), 1.0) << "joint 2 carries the arm at HOME";
  rs_msg_t m;
  rs_raw_payload_t zero{};
  ASSERT_EQ(rs_enc_set_zero_torque_sensor(&m, kJ0 + 1, &zero), RS_OK);
  rs_msg_t ack = one(m);
  EXPECT_EQ(ack.cmd, RS_CMD_ACK);
  EXPECT_EQ(u32(ack, 0), RS_CMD_SET_ZERO_TORQUESENSOR);
  EXPECT_NEAR(mean_torque(1), 0.0, 0.06);

  rs_raw_payload_t p{};
  p.word_raw[0] = rs_f32_to_bits(10.0f);
  ASSERT_EQ(rs_enc_program_joint_zero(&m, kJ0 + 2, &p), RS_OK);
  ack = one(m);
  EXPECT_EQ(ack.cmd, RS_CMD_ACK);
  const std::array<float, 6> pos = positions(cycle01(), RS_CMD_SEND_ACTUALPOSITION);
  EXPECT_NEAR(pos[2], 10.0, 0.01);
  // Position commands now use the new zero: 12 deg is 2 deg away and is reached.
  std::vector<rs_msg_t> r;
  for (int k = 0; k < 300; ++k) {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) v.push_back(position_cmd(static_cast<uint8_t>(kJ0 + j), j == 2 ? 12.0f : pos[j]));
    r = round(v);
  }
  const std::vector<rs_msg_t> pc = of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 2);
  ASSERT_EQ(pc.size(), 1u);
  EXPECT_NEAR(f32(pc[0], 1), 12.0, 0.1);
}

TEST_F(Protocol, PositionCommandMovesTheWristOnATrapezoidAtTheNoLoadSpeed) {
  start();
  const std::array<float, 6> p0 = positions(cycle01(), RS_CMD_SEND_ACTUALPOSITION);
  std::array<float, 6> target = p0;
  target[3] += 60.0f;
  std::vector<rs_msg_t> r;
  float after_100ms = 0, vmax = 0;
  for (int k = 1; k <= 600; ++k) {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) v.push_back(position_cmd(static_cast<uint8_t>(kJ0 + j), target[j]));
    r = round(v);
    const rs_msg_t m = of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 3)[0];
    if (k == 50) after_100ms = f32(m, 1);
    vmax = std::max(vmax, std::fabs(f32(m, 2)));
  }
  // K-58: 20.3 rpm = 121.8 deg/s reached in 0.25 s (4 x v_max / s): 0.1 s covers
  // 0.5 * 487 deg/s^2 * 0.01 s^2 = 2.4 deg; 60 deg takes 0.74 s.
  EXPECT_NEAR(after_100ms - p0[3], 2.4, 0.8);
  EXPECT_GT(vmax, 110.0f);
  EXPECT_LT(vmax, 130.0f);
  EXPECT_NEAR(f32(of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 3)[0], 1), target[3], 0.1);
  EXPECT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR).empty());
}

TEST_F(Protocol, FramedLinkAndTwoReplyFlag) {
  hostsim::SimOptions o;
  o.framing = RS_FRAMING_FRAMED;
  o.reply_flag_word = 1;
  start(o);
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  cfg.reply_flag_word = 1;
  std::vector<rs_msg_t> v;
  for (uint8_t a = kJ0; a < kJ0 + 6; ++a) {
    rs_msg_t m;
    rs_pos_torque_cmd_t c{};
    c.extended_reply = false;  // flag 0: two replies
    ASSERT_EQ(rs_enc_pos_torque_cmd(&m, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, a, &c, &cfg), RS_OK);
    v.push_back(m);
  }
  const std::vector<rs_msg_t> r = round(v);
  EXPECT_EQ(r.size(), 12u);
  EXPECT_TRUE(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3).empty());
  EXPECT_EQ(client_.raw_bytes, 13u * RS_FRAMED_SIZE) << "12 replies and the marker";
  EXPECT_EQ(client_.rx_stats().crc_failures, 0u);
}

TEST_F(Protocol, Command0x200GetsOne0x15AndFeedsTheWatchdog) {
  start();
  std::array<float, 6> pos{}, tau{};
  measure(&pos, &tau);
  std::vector<rs_msg_t> r = cycle200(pos, tau);
  ASSERT_EQ(r.size(), 6u) << "one reply per actuator";
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(r[j].cmd, RS_CMD_SEND_ALL_VALUES_1);
    EXPECT_EQ(r[j].src, kJ0 + j);
    EXPECT_NEAR(f32(r[j], 1), pos[j], 0.05) << "0x15: position deg in f32[1]";
    EXPECT_NEAR(f32(r[j], 3), tau[j], 0.6) << "0x15: torque Nm in f32[3]";
  }
  for (uint8_t a = kJ0; a < kJ0 + 6; ++a) ASSERT_EQ(switch_to(a, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  // 0.3 s of 0x200 alone: longer than the 200 ms inactivity time, so only 0x200 feeds it.
  for (int k = 0; k < 150; ++k) {
    r = cycle200(pos, tau);
    ASSERT_EQ(r.size(), 6u) << "cycle " << k << ": no error report, nothing but 0x15";
    ASSERT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR).empty());
  }
  // The measured test torques still carry the sensor bias (up to 0.3 Nm): the light wrist drifts.
  for (size_t j = 0; j < 6; ++j) EXPECT_NEAR(f32(r[j], 1), pos[j], 8.0) << "holding torques hold, joint " << j + 1;
  // 0x14 keeps its three replies; 0x17 shows torque mode is still on.
  r = cycle14(pos, tau);
  ASSERT_EQ(r.size(), 18u);
  for (size_t j = 0; j < 6; ++j) EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + static_cast<int>(j))[0], 3) & 1u, 1u);
}

TEST_F(Protocol, Command0x200ActsExactlyLikeThe0x14TorqueCommand) {
  // Same seed, same bytes but the command ID: the 0x15 replies must be bit-identical.
  std::vector<std::vector<uint32_t>> words[2];
  for (int run = 0; run < 2; ++run) {
    const uint16_t cmd = run == 0 ? RS_CMD_GET_POSITION_COMMAND_ALL_VALUES : RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
    if (run == 1) TearDown();
    start();
    std::array<float, 6> pos{}, tau{};
    measure(&pos, &tau);
    auto cyc = [&](const std::array<float, 6>& t) {
      std::vector<rs_msg_t> v;
      for (size_t j = 0; j < 6; ++j) {
        rs_msg_t m = torque_cmd_200(static_cast<uint8_t>(kJ0 + j), pos[j], t[j]);
        m.cmd = cmd;
        v.push_back(m);
      }
      for (const rs_msg_t& m : of_cmd(round(v), RS_CMD_SEND_ALL_VALUES_1)) {
        std::vector<uint32_t> w;
        for (unsigned k = 0; k < RS_MSG_WORDS; ++k) w.push_back(u32(m, k));
        words[run].push_back(w);
      }
    };
    cyc(tau);
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) ASSERT_EQ(switch_to(a, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
    std::array<float, 6> push = tau;
    push[5] += 0.3f;  // the wrist turns under the extra torque
    for (int k = 0; k < 100; ++k) cyc(push);
  }
  ASSERT_EQ(words[0].size(), 606u);
  ASSERT_EQ(words[1].size(), words[0].size());
  for (size_t k = 0; k < words[0].size(); ++k) ASSERT_EQ(words[0][k], words[1][k]) << "reply " << k;
  EXPECT_GT(std::fabs(rs_f32_from_bits(words[0].back()[1]) - rs_f32_from_bits(words[0][5][1])), 1.0f) << "the wrist moved";
}

TEST_F(Protocol, SwitchWithout0x201AcceptsAgreeingTorquesAndAnswersZeroOtherwise) {
  start();
  std::array<float, 6> pos{}, tau{};
  measure(&pos, &tau);
  std::array<float, 6> wrong = tau;
  wrong[1] += 3.0f;  // joint 2 (default threshold 1.5 Nm)
  wrong[4] += 1.0f;  // joint 5 (default threshold 0.7 Nm)
  cycle200(pos, wrong);
  EXPECT_EQ(switch_to(kJ0, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE) << "no 0x201 before it";
  EXPECT_EQ(switch_to(kJ0 + 1, RS_CTRL_MODE_TORQUE), 0u) << "refused: 0 (\"False\" to the 2019 client)";
  EXPECT_EQ(switch_to(kJ0 + 4, RS_CTRL_MODE_TORQUE), 0u);
  EXPECT_EQ(switch_to(kJ0 + 3, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  // The client repeats test torques and 0x203 until every joint has switched.
  cycle200(pos, tau);
  EXPECT_EQ(switch_to(kJ0 + 1, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  EXPECT_EQ(switch_to(kJ0 + 4, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  EXPECT_EQ(switch_to(kJ0, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE) << "already in torque mode";
  // Exit: 0x203 (0) -> 0x204 = 1, and 0x17 then reads position mode.
  EXPECT_EQ(switch_to(kJ0 + 3, RS_CTRL_MODE_POSITION), RS_MODE_REPLY_POSITION);
  const std::vector<rs_msg_t> r = cycle14(pos, tau);
  EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 3)[0], 3) & 1u, 0u);
  EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 1)[0], 3) & 1u, 1u);
}

TEST_F(Protocol, RequireValidationRefusesTheSwitchWithout0x201) {
  hostsim::SimOptions o;
  o.require_validation = true;
  o.switch_refusal_answer = RS_MODE_REPLY_POSITION;  // the older reading of a refusal
  start(o);
  std::array<float, 6> pos{}, tau{};
  measure(&pos, &tau);
  cycle200(pos, tau);
  EXPECT_EQ(switch_to(kJ0 + 2, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_POSITION) << "agreeing torques, but no 0x201";
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, kJ0 + 2);
  const rs_msg_t v = one(m);
  ASSERT_EQ(v.cmd, RS_CMD_SEND_TORQUE_VALIDATION);
  EXPECT_EQ(u32(v, 0), RS_TORQUE_VALID);
  EXPECT_EQ(switch_to(kJ0 + 2, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
}

TEST_F(Protocol, SwitchThresholdFrom0x215ChangesTheSwitchDecision) {
  start();
  std::array<float, 6> pos{}, tau{};
  measure(&pos, &tau);
  rs_msg_t m;
  // Joint 2: 3 Nm off is refused at the default 1.5 Nm, accepted after 0x215 sets 5.
  // Joint 3: 1 Nm off would pass the default 1.5 Nm; 0x215 sets 0.5 and it is refused.
  rs_torque_params2_t wide{5.0f, 5.0f, 1.0f, 0.0f, 0}, narrow{0.5f, 5.0f, 1.0f, 0.0f, 0};
  std::array<float, 6> off = tau;
  off[1] += 3.0f;
  off[2] += 1.0f;
  off[0] += 1.0f;  // joint 1 keeps the default: 1 Nm passes
  cycle200(pos, off);
  EXPECT_EQ(switch_to(kJ0 + 1, RS_CTRL_MODE_TORQUE), 0u);
  ASSERT_EQ(rs_enc_torque_params2(&m, kJ0 + 1, &wide), RS_OK);
  EXPECT_EQ(setting(m), RS_CMD_ACK);
  ASSERT_EQ(rs_enc_torque_params2(&m, kJ0 + 2, &narrow), RS_OK);
  EXPECT_EQ(setting(m), RS_CMD_ACK);
  cycle200(pos, off);
  EXPECT_EQ(switch_to(kJ0 + 1, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  EXPECT_EQ(switch_to(kJ0 + 2, RS_CTRL_MODE_TORQUE), 0u);
  EXPECT_EQ(switch_to(kJ0, RS_CTRL_MODE_TORQUE), RS_MODE_REPLY_TORQUE);
  // A threshold that is not a positive number is refused and changes nothing.
  for (const float bad : {0.0f, -1.0f, std::nanf("")}) {
    rs_torque_params2_t p2{bad, 5.0f, 1.0f, 0.0f, 0};
    ASSERT_EQ(rs_enc_torque_params2(&m, kJ0 + 2, &p2), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_NACK) << bad;
  }
  EXPECT_EQ(switch_to(kJ0 + 2, RS_CTRL_MODE_TORQUE), 0u) << "still 0.5 Nm";
}

TEST_F(Protocol, InactivityTimeFrom0x214SetsTheTorqueWatchdog) {
  start();
  std::array<float, 6> pos{}, tau{};
  enter_torque_mode_2019(&pos, &tau);
  rs_msg_t m;
  for (uint8_t a = kJ0; a < kJ0 + 6; ++a) {
    rs_torque_params1_t p1{50.0f, 1.0f, 501.0f, 200.0f, 0};  // the 2019 client's values
    ASSERT_EQ(rs_enc_torque_params1(&m, a, &p1), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_ACK);
  }
  cycle200(pos, tau);  // feeds every watchdog once
  int first = -1;
  for (int k = 1; k <= 300 && first < 0; ++k) {  // 0x01 only: 2 ms a cycle, nothing fed
    const std::vector<rs_msg_t> r = cycle01();
    if (!of_cmd(r, RS_CMD_REPORT_ERROR).empty()) first = k;
    if (k == 150) {
      EXPECT_LT(first, 0) << "no fallback at 300 ms";
    }
  }
  EXPECT_GE(first, 250) << "501 ms: cycle 251";
  EXPECT_LE(first, 252) << "fallback by 600 ms";
  // Values outside 1..10000 ms are refused.
  for (const float bad : {0.5f, 20000.0f, std::nanf("")}) {
    rs_torque_params1_t p1{50.0f, 1.0f, bad, 200.0f, 0};
    ASSERT_EQ(rs_enc_torque_params1(&m, kJ0, &p1), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_NACK) << bad;
  }
}

TEST_F(Protocol, RateLimiterFrom0x212SlewsTheAppliedTorque) {
  start();
  std::array<float, 6> pos{}, tau{};
  enter_torque_mode_2019(&pos, &tau);
  rs_msg_t m;
  // Joint 5 gets abr's 0.02 (Nm per ms: 20 Nm/s); joint 6 stays unlimited.
  rs_torque_limits_t lim{4.0f, 0.02f, 0};
  ASSERT_EQ(rs_enc_torque_limits(&m, kJ0 + 4, &lim), RS_OK);
  EXPECT_EQ(setting(m), RS_CMD_ACK);
  auto current = [](const std::vector<rs_msg_t>& r, int j) { return f32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + j)[0], 0); };
  std::vector<rs_msg_t> r;
  for (int k = 0; k < 5; ++k) r = cycle200(pos, tau);  // the switch's lag settles
  const float i5 = current(r, 4), i6 = current(r, 5);
  std::array<float, 6> step = tau;
  step[4] += 1.0f;
  step[5] += 1.0f;
  for (int k = 0; k < 5; ++k) r = cycle200(pos, step);  // 10 ms
  // 0x15 current = motor torque / 7.8 Nm/A: 0.2 Nm of the step limited, the whole 1 Nm not.
  EXPECT_NEAR((current(r, 4) - i5) * 7.8, 0.2, 0.03);
  EXPECT_NEAR((current(r, 5) - i6) * 7.8, 1.0, 0.03);
  for (const float bad : {-0.01f, std::nanf("")}) {
    rs_torque_limits_t b{4.0f, bad, 0};
    ASSERT_EQ(rs_enc_torque_limits(&m, kJ0, &b), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_NACK) << bad;
  }
}

TEST_F(Protocol, PositionReply0x11HasThe0x02Layout) {
  start();
  const std::vector<rs_msg_t> r02 = of_cmd(cycle01(), RS_CMD_SEND_ACTUALPOSITION);
  ASSERT_EQ(r02.size(), 6u);
  std::vector<rs_msg_t> v;
  for (size_t j = 0; j < 6; ++j) v.push_back(position_cmd(static_cast<uint8_t>(kJ0 + j), f32(r02[j], 1)));
  const std::vector<rs_msg_t> r11 = of_cmd(round(v), RS_CMD_SEND_POSITION_CURRENT);
  ASSERT_EQ(r11.size(), 6u);
  for (size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(r11[j].src, kJ0 + j);
    // At rest, holding: the same reading as 0x02, word for word (torque within its noise).
    EXPECT_NEAR(f32(r11[j], 0), f32(r02[j], 0), 0.05) << "f32[0] current A, joint " << j + 1;
    EXPECT_NEAR(f32(r11[j], 1), f32(r02[j], 1), 0.01) << "f32[1] position deg, joint " << j + 1;
    EXPECT_NEAR(f32(r11[j], 2), 0.0f, 1.0f) << "f32[2] velocity deg/s, joint " << j + 1;
    EXPECT_NEAR(f32(r11[j], 3), f32(r02[j], 3), 0.6) << "f32[3] torque Nm, joint " << j + 1;
  }
  // Fingers answer 0x10 with 0x11 too, position in f32[1]; they move toward the command.
  rs_msg_t f = one(position_cmd(RS_ADDR_FINGER_FIRST + 1, 30.0f));
  EXPECT_EQ(f.cmd, RS_CMD_SEND_POSITION_CURRENT);
  EXPECT_EQ(f.src, RS_ADDR_FINGER_FIRST + 1);
  for (int k = 0; k < 100; ++k) cycle01();  // 0.2 s at 60 deg/s
  f = one(position_cmd(RS_ADDR_FINGER_FIRST + 1, 30.0f));
  EXPECT_NEAR(f32(f, 1), 12.0f, 1.0f) << "f32[1] position deg";
  EXPECT_EQ(f32(f, 0), 0.0f);
  EXPECT_EQ(f32(f, 3), 0.0f);
  const rs_msg_t f02 = one(req(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_FINGER_FIRST + 1));
  EXPECT_EQ(f32(f02, 1), f32(f, 1)) << "as 0x02 reads it";
}

TEST_F(Protocol, TuningMessagesAreAcknowledgedAndRecorded) {
  hostsim::SimOptions o;
  o.record_path = tmp_path("tuning.jsonl");
  start(o);
  rs_msg_t m;
  rs_torque_feedforward_t ff{0.8f, 125.0f, 2.0f, 2.0f, 0};
  rs_torque_params1_t p1{50.0f, 1.0f, 501.0f, 200.0f, 0};
  rs_torque_params2_t p2{5.0f, 5.0f, 1.0f, 0.25f, 0};
  rs_torque_limits_t lim{4.0f, 0.02f, 0};
  for (uint8_t a = kJ0; a <= RS_ADDR_FINGER_LAST; ++a) {  // fingers accept them too
    ASSERT_EQ(rs_enc_torque_feedforward(&m, a, &ff), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_ACK);
    ASSERT_EQ(rs_enc_torque_params1(&m, a, &p1), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_ACK);
    ASSERT_EQ(rs_enc_torque_params2(&m, a, &p2), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_ACK);
    ASSERT_EQ(rs_enc_torque_limits(&m, a, &lim), RS_OK);
    EXPECT_EQ(setting(m), RS_CMD_ACK);
  }
  std::array<float, 6> pos{}, tau{};
  measure(&pos, &tau);
  cycle200(pos, tau, {7, 0xFFFFFFF9u, 0, 0, 0, 0});  // word 1: the measured torque as an integer
  client_.close_port();
  runner_->stop();
  std::ifstream in(o.record_path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string rec = ss.str();
  std::remove(o.record_path.c_str());
  // Recorded with every field, those hostsim does not act on included.
  for (const char* want : {"\"velocity_under_gain\":0.8", "\"current_voltage_conversion\":125",
                           "\"error_resend_time_ms\":200", "\"torque_brake\":0.25", "\"control_gain_max\":4",
                           "\"word1_raw\":7}", "\"word1_raw\":4294967289}"})
    EXPECT_NE(rec.find(want), std::string::npos) << want;
}

TEST(ProtocolRealtime, RepliesArePacedAtTheConfiguredBaud) {
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kRealtime;
  o.baud = 115200;  // 20 bytes = 1.736 ms
  SimRunner run(o);
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  std::vector<rs_msg_t> v;
  for (uint8_t a = kJ0; a < kJ0 + 6; ++a) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(c.send_all(v));
  const std::vector<rs_msg_t> r = c.recv(6, 2.0);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.size(), 6u);
  // 120 bytes in + 120 bytes out at 11520 bytes/s: the last reply cannot be complete before
  // the last command has arrived (10.4 ms) plus its own 20 bytes (1.7 ms).
  EXPECT_GE(dt, 0.0120);
  EXPECT_LT(dt, 0.5);
  run.stop();
  EXPECT_GT(run.sim().time_s(), 0.01) << "realtime physics follows the wall clock";
}

TEST(ProtocolRealtime, WatchdogFiresOnTheWallClock) {
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kRealtime;
  SimRunner run(o);
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const uint8_t a = kJ0 + 5;
  ASSERT_TRUE(c.send(req(RS_CMD_GET_ACTUALPOSITION, a)));
  std::vector<rs_msg_t> r = c.recv(1, 2.0);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(c.send(pos_torque(a, f32(r[0], 1), f32(r[0], 3))));
  ASSERT_EQ(c.recv(3, 2.0).size(), 3u);
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, a);
  ASSERT_TRUE(c.send(m));
  r = c.recv(1, 2.0);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(u32(r[0], 0), RS_TORQUE_VALID);
  rs_enc_switch_mode_request(&m, a, RS_CTRL_MODE_TORQUE);
  ASSERT_TRUE(c.send(m));
  r = c.recv(1, 2.0);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(u32(r[0], 0), RS_MODE_REPLY_TORQUE);
  // From here only 0x01 every ~2 ms: the 200 ms watchdog must fire on wall time.
  const auto t0 = std::chrono::steady_clock::now();
  double fired = -1;
  while (fired < 0) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t > 2.0) break;
    ASSERT_TRUE(c.send(req(RS_CMD_GET_ACTUALPOSITION, a)));
    for (const rs_msg_t& x : c.recv(2, 0.002))
      if (x.cmd == RS_CMD_REPORT_ERROR && u32(x, 1) == RS_ERROR_COMMAND) fired = t;
  }
  EXPECT_GT(fired, 0.19);
  EXPECT_LT(fired, 0.6);
}

// ---- fingers in the joints' write (jaco-fw's fingers: one finger after the six joints)
// In-process lockstep bus (no link): the same bytes a pty carries, deterministic.
class NoLinkBus {
 public:
  explicit NoLinkBus(const std::string& record = "") {
    hostsim::SimOptions o;
    o.no_link = true;
    o.mode = hostsim::SimMode::kLockstep;
    o.model_path = model_path();
    o.record_path = record;
    rs_stream_init(&rx_, RS_FRAMING_RAW);
    std::string err;
    ok = sim.init(o, &err);
    EXPECT_TRUE(ok) << err;
    sim.set_truth_observer([this](const hostsim::Truth& t) { truth = t; });
  }
  std::vector<rs_msg_t> write(const std::vector<rs_msg_t>& v) {
    std::vector<uint8_t> bytes;
    for (const rs_msg_t& m : v) {
      uint8_t b[RS_FRAME_MAX];
      size_t n = 0;
      rs_frame_encode(RS_FRAMING_RAW, &m, b, sizeof b, &n);
      bytes.insert(bytes.end(), b, b + n);
    }
    sim.feed_rx(bytes.data(), bytes.size());
    std::vector<rs_msg_t> out;
    for (uint8_t b : sim.take_tx()) {
      rs_msg_t m;
      if (rs_stream_push(&rx_, b, &m)) out.push_back(m);
    }
    return out;
  }
  hostsim::Sim sim;
  hostsim::Truth truth{};
  bool ok = false;

 private:
  rs_stream_t rx_{};
};

std::vector<rs_msg_t> joints01() {
  std::vector<rs_msg_t> v;
  for (uint8_t a = kJ0; a < kJ0 + 6; ++a) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
  return v;
}

TEST(ProtocolFingers, FingerAfterTheJointsIsAnsweredAfterThemAndChangesNothingOfTheirs) {
  const std::string rec = tmp_path("fingers.jsonl");
  NoLinkBus plain, with(rec);
  ASSERT_TRUE(plain.ok && with.ok);
  const uint8_t f = RS_ADDR_FINGER_FIRST + 2;
  float last_pos = 0.0f;
  for (int c = 0; c < 150; ++c) {
    std::vector<rs_msg_t> v = joints01();
    const std::vector<rs_msg_t> rp = plain.write(v);
    v.push_back(c == 0 ? req(RS_CMD_GET_ACTUALPOSITION, f) : position_cmd(f, 90.0f));
    const std::vector<rs_msg_t> rw = with.write(v);
    ASSERT_EQ(rp.size(), 6u);
    ASSERT_EQ(rw.size(), 7u) << "cycle " << c;
    // The joints' replies are those of the write without the finger, byte for byte (the
    // same step, the same noise draws), and the finger's comes after them.
    for (size_t i = 0; i < 6; ++i) EXPECT_TRUE(rs_msg_equal(&rp[i], &rw[i])) << "cycle " << c << " reply " << i;
    const rs_msg_t& fr = rw[6];
    EXPECT_EQ(fr.src, f);
    EXPECT_EQ(fr.cmd, c == 0 ? RS_CMD_SEND_ACTUALPOSITION : RS_CMD_SEND_POSITION_CURRENT);
    // The 0x02 layout: current 0, position, velocity = the finger's rate, torque 0.
    EXPECT_EQ(f32(fr, 0), 0.0f);
    EXPECT_EQ(f32(fr, 3), 0.0f);
    const float pos = f32(fr, 1), vel = f32(fr, 2);
    if (c == 0) {
      EXPECT_EQ(pos, 0.0f);
      EXPECT_EQ(vel, 0.0f);
    } else if (c >= 2 && pos < 89.0f) {
      EXPECT_NEAR(vel, 60.0f, 1e-3) << "cycle " << c;
      EXPECT_NEAR(pos - last_pos, 60.0f * 0.002f, 1e-4) << "one step per write, cycle " << c;
    }
    last_pos = pos;
    EXPECT_EQ(with.sim.stats().cycles, plain.sim.stats().cycles) << "cycle " << c;
  }
  EXPECT_EQ(with.sim.stats().cycles, 150u);
  // The finger's command is applied after the step its write's joints close: writes 2..149
  // moved it, 148 steps of 2 ms at 60 deg/s.
  EXPECT_NEAR(last_pos, 60.0f * 0.002f * 148.0f, 1e-3f);
  EXPECT_NEAR(with.truth.finger_pos_deg[2], 60.0 * 0.002 * 148.0, 1e-6);
  EXPECT_EQ(with.truth.finger_pos_deg[0], 0.0);
  // At the command the rate reads 0 and 0x01 answers in the same layout.
  // (A finger's message alone steps nothing in lockstep: the joints' cycles do.)
  const float before = f32(with.write({position_cmd(f, 90.0f)})[0], 1);
  EXPECT_EQ(f32(with.write({position_cmd(f, 90.0f)})[0], 1), before);
  for (int c = 0; c < 700; ++c) {
    std::vector<rs_msg_t> v = joints01();
    v.push_back(position_cmd(f, 90.0f));
    with.write(v);
  }
  const std::vector<rs_msg_t> r = with.write({req(RS_CMD_GET_ACTUALPOSITION, f)});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].cmd, RS_CMD_SEND_ACTUALPOSITION);
  EXPECT_NEAR(f32(r[0], 1), 90.0f, 1e-3);
  EXPECT_EQ(f32(r[0], 2), 0.0f);
  with.sim.stop();
  // The command record shows the finger's commands as it shows the joints'.
  std::ifstream in(rec);
  std::string line;
  int finger_lines = 0;
  bool joint_seen = false;
  while (std::getline(in, line)) {
    if (line.find("\"dst\":24") != std::string::npos || line.find("\"dst\":\"0x18\"") != std::string::npos) {
      ++finger_lines;
      EXPECT_NE(line.find("\"mode\":\"position\""), std::string::npos) << line;
    } else if (line.find("\"mode\":") != std::string::npos) {
      joint_seen = true;
    }
  }
  std::remove(rec.c_str());
  EXPECT_TRUE(joint_seen);
  EXPECT_GE(finger_lines, 150);
}

TEST(ProtocolRealtime, FingerAfterTheJointsInOneWriteIsAnsweredLast) {
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kRealtime;
  SimRunner run(o);
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  for (int k = 0; k < 3; ++k) {
    std::vector<rs_msg_t> v = joints01();
    v.push_back(position_cmd(RS_ADDR_FINGER_FIRST, 40.0f));
    ASSERT_TRUE(c.send_all(v));
    const std::vector<rs_msg_t> r = c.recv(7, 2.0);
    ASSERT_EQ(r.size(), 7u);
    for (size_t j = 0; j < 6; ++j) {
      EXPECT_EQ(r[j].src, kJ0 + j);
      EXPECT_EQ(r[j].cmd, RS_CMD_SEND_ACTUALPOSITION);
    }
    EXPECT_EQ(r[6].src, RS_ADDR_FINGER_FIRST);
    EXPECT_EQ(r[6].cmd, RS_CMD_SEND_POSITION_CURRENT);
  }
  run.stop();
}

}  // namespace
