// Actuator module: the joint map (signs, offsets, units, Table 3.4) and the
// bus master's reply matching and cycle tagging, on a scripted bus.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <deque>
#include <random>
#include <vector>

extern "C" {
#include "jaco/actuator.h"
}

namespace {

constexpr double kDeg = M_PI / 180.0;

struct ScriptBus {
  struct Chunk {
    int64_t t;
    std::vector<uint8_t> b;
  };
  int64_t now = 1000;
  std::deque<Chunk> q;
  std::vector<uint8_t> written;
  rs_framing_t framing = RS_FRAMING_RAW;

  void add(int64_t t, const rs_msg_t& m) {
    uint8_t f[RS_FRAME_MAX];
    size_t n = 0;
    rs_frame_encode(framing, &m, f, sizeof f, &n);
    q.push_back({t, std::vector<uint8_t>(f, f + n)});
  }
  static int32_t wr(void* c, const uint8_t* b, size_t n) {
    auto* s = static_cast<ScriptBus*>(c);
    s->written.insert(s->written.end(), b, b + n);
    return static_cast<int32_t>(n);
  }
  static int32_t rd(void* c, uint8_t* b, size_t cap, int64_t dl) {
    auto* s = static_cast<ScriptBus*>(c);
    if (s->q.empty() || s->q.front().t > std::max(s->now, dl)) {
      s->now = std::max(s->now, dl);
      return 0;
    }
    Chunk ch = s->q.front();
    s->q.pop_front();
    s->now = std::max(s->now, ch.t);
    size_t n = std::min(cap, ch.b.size());
    std::memcpy(b, ch.b.data(), n);
    return static_cast<int32_t>(n);
  }
  static int64_t clk(void* c) { return static_cast<ScriptBus*>(c)->now; }
  jc_bus bus() { return {this, wr, rd}; }
  jc_clock clock() { return {this, clk}; }
};

rs_msg_t v1(unsigned j, float pos) {
  rs_msg_t m;
  rs_motion_state_t s{0, pos, 0, 0, 0};
  rs_enc_all_values_1(&m, static_cast<uint8_t>(0x10 + j), &s);
  return m;
}
rs_msg_t v2(unsigned j) {
  rs_msg_t m;
  rs_all_values_2_t s{};
  rs_enc_all_values_2(&m, static_cast<uint8_t>(0x10 + j), &s);
  return m;
}

struct Bm {
  ScriptBus sb;
  jc_bus_master bm;
  int64_t latency = 0;
  Bm() {
    jc_bus b = sb.bus();
    jc_clock c = sb.clock();
    EXPECT_EQ(jc_bm_init(&bm, &b, &c, RS_FRAMING_RAW, nullptr, latency), JC_ACT_OK);
  }
  // 0x14 to the joints in mask, 2 replies each.
  void send(uint8_t mask = 0x3F) {
    rs_msg_t msgs[6];
    for (unsigned j = 0; j < 6; ++j) {
      rs_pos_torque_cmd_t v{};
      rs_enc_pos_torque_cmd(&msgs[j], 0x14, static_cast<uint8_t>(0x10 + j), &v, nullptr);
    }
    const uint16_t ex[2] = {0x15, 0x16};
    ASSERT_EQ(jc_bm_exchange(&bm, msgs, mask, ex, 2), JC_ACT_OK);
  }
};

float pos_of(const jc_bus_master& bm, unsigned j) {
  const rs_msg_t* m = jc_bm_reply(&bm, j, 0x15);
  rs_motion_state_t s{};
  if (m == nullptr) return NAN;
  rs_dec_all_values_1(m, &s);
  return s.position_deg;
}

}  // namespace

TEST(CoreJointMap, IdentityFollowsTable34) {
  jc_joint_map_cfg cfg;
  jc_joint_map_cfg_default(&cfg);
  jc_model_data_t d;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_joint_map jm;
  ASSERT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_OK);
  // Table 3.4: q1 = -r1, q2 = r2 - 90, q3 = r3 + 90, q4 = r4, q5 = r5 - 180, q6 = r6 + 90 (deg).
  const double r[6] = {30, 180, 180, 10, 200, -40};
  const double want[6] = {-30, 90, 270, 10, 20, 50};
  for (unsigned j = 0; j < 6; ++j) {
    double q = jc_joint_map_q_rad(&jm, j, r[j]);
    // Equal modulo 2 pi to the thesis table (the map stays unwrapped).
    double e = std::remainder(q - want[j] * kDeg, 2 * M_PI);
    EXPECT_NEAR(e, 0.0, 1e-12) << j;
    EXPECT_NEAR(jc_joint_map_actuator_deg(&jm, j, q), r[j], 1e-9) << j;
  }
  EXPECT_DOUBLE_EQ(jm.sigma[0], -1.0);
  for (unsigned j = 1; j < 6; ++j) EXPECT_DOUBLE_EQ(jm.sigma[j], 1.0);
  // Torque: DH torque of joint 1 is minus the actuator's (sigma = -1).
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_meas_Nm(&jm, 0, 2.0), -2.0);
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_cmd_actuator_Nm(&jm, 0, 2.0), -2.0);
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_cmd_actuator_Nm(&jm, 1, 2.0), 2.0);
  // Degrees per second -> rad/s with the sign.
  EXPECT_NEAR(jc_joint_map_qd_rad_s(&jm, 0, 90.0), -M_PI / 2, 1e-12);
  EXPECT_NEAR(jc_joint_map_qd_rad_s(&jm, 3, 90.0), M_PI / 2, 1e-12);
}

TEST(CoreJointMap, UnwrappedAnglesStayUnwrapped) {
  jc_joint_map_cfg cfg;
  jc_joint_map_cfg_default(&cfg);
  jc_model_data_t d;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_joint_map jm;
  ASSERT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_OK);
  // kinova-ros #422: 440.8 deg is a valid reading; 0.1 deg later is 0.1 deg later.
  double a = jc_joint_map_q_rad(&jm, 3, 440.8), b = jc_joint_map_q_rad(&jm, 3, 440.9);
  EXPECT_NEAR(b - a, 0.1 * kDeg, 1e-12);
  EXPECT_NEAR(a, 440.8 * kDeg, 1e-12);
}

TEST(CoreJointMap, SignOffsetAndJoint2TorqueFlip) {
  jc_joint_map_cfg cfg;
  jc_joint_map_cfg_default(&cfg);
  cfg.sign[2] = -1;
  cfg.zero_offset_deg[2] = 12.5;
  cfg.torque_meas_sign[1] = -1;  // abr_jaco2: joint 2's torque reading was flipped
  jc_model_data_t d;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_joint_map jm;
  ASSERT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_OK);
  // robot3 = -act + 12.5; q3 = robot3 + 90 deg.
  EXPECT_NEAR(jc_joint_map_q_rad(&jm, 2, 10.0), (-10.0 + 12.5 + 90.0) * kDeg, 1e-12);
  EXPECT_NEAR(jc_joint_map_qd_rad_s(&jm, 2, 10.0), -10.0 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_cmd_actuator_Nm(&jm, 2, 1.5), -1.5);
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_meas_Nm(&jm, 2, 1.5), -1.5);
  // The flip applies to the measured torque of joint 2 only, not to its command.
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_meas_Nm(&jm, 1, 3.0), -3.0);
  EXPECT_DOUBLE_EQ(jc_joint_map_tau_cmd_actuator_Nm(&jm, 1, 3.0), 3.0);
  // Robot degrees to DH ignore the actuator sign and offset (users write limits in robot degrees).
  EXPECT_NEAR(jc_joint_map_robot_deg_to_q_rad(&jm, 2, 0.0), 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(jc_joint_map_robot_deg_to_q_rad(&jm, 0, 10.0), -10.0 * kDeg, 1e-12);
}

TEST(CoreJointMap, RejectsBadConfig) {
  jc_model_data_t d;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_joint_map jm;
  jc_joint_map_cfg cfg;
  jc_joint_map_cfg_default(&cfg);
  cfg.sign[0] = 0;
  EXPECT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_ERR_CONFIG);
  jc_joint_map_cfg_default(&cfg);
  cfg.torque_meas_sign[5] = 2;
  EXPECT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_ERR_CONFIG);
  jc_joint_map_cfg_default(&cfg);
  cfg.zero_offset_deg[3] = NAN;
  EXPECT_EQ(jc_joint_map_init(&jm, &cfg, &d), JC_ACT_ERR_CONFIG);
}

TEST(CoreBusMaster, MatchesBySourceInAnyOrder) {
  Bm t;
  t.send();
  // Replies shuffled across and within actuators.
  for (int j = 5; j >= 0; --j) {
    t.sb.add(t.sb.now + 100, v2(static_cast<unsigned>(j)));
    t.sb.add(t.sb.now + 100, v1(static_cast<unsigned>(j), 10.0f * static_cast<float>(j)));
  }
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000000, &st), 0x3F);
  EXPECT_EQ(st, JC_ACT_OK);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_FLOAT_EQ(pos_of(t.bm, j), 10.0f * static_cast<float>(j));
    EXPECT_EQ(t.bm.act[j].missing, 0u);
  }
}

TEST(CoreBusMaster, WrittenBytesAreTheSixCommands) {
  Bm t;
  t.send();
  ASSERT_EQ(t.sb.written.size(), 6u * RS_MSG_SIZE);
  for (unsigned j = 0; j < 6; ++j) {
    rs_msg_t m;
    ASSERT_EQ(rs_msg_decode(t.sb.written.data() + j * RS_MSG_SIZE, RS_MSG_SIZE, &m), RS_OK);
    EXPECT_EQ(m.cmd, 0x14);
    EXPECT_EQ(m.dst, 0x10 + j);
  }
}

TEST(CoreBusMaster, LateBytesAreDrainedNotUsed) {
  Bm t;
  t.send();
  for (unsigned j = 0; j < 6; ++j) {
    t.sb.add(t.sb.now + 100, v1(j, 1.0f));
    if (j != 2) t.sb.add(t.sb.now + 100, v2(j));
  }
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F & ~0x04);
  EXPECT_EQ(t.bm.act[2].missing, 1u);
  EXPECT_EQ(t.bm.act[2].consecutive_missing, 1u);
  // Joint 2's missing 0x16 turns up after the window closed, with a new 0x15.
  t.sb.add(t.sb.now + 10, v2(2));
  t.sb.add(t.sb.now + 10, v1(2, 99.0f));
  t.sb.now += 50;
  t.send();  // drains first: both are late
  EXPECT_EQ(t.bm.act[2].late, 2u);
  for (unsigned j = 0; j < 6; ++j) t.sb.add(t.sb.now + 100, v1(j, 2.0f)), t.sb.add(t.sb.now + 100, v2(j));
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F);
  EXPECT_FLOAT_EQ(pos_of(t.bm, 2), 2.0f);
  EXPECT_EQ(t.bm.act[2].consecutive_missing, 0u);
}

TEST(CoreBusMaster, UnaskedTypeIsCorruptOtherRepliesSurplusAndUnaskedAreLate) {
  Bm t;
  t.send(0x3F & ~0x20);  // joint 5 not asked
  rs_msg_t odd, ack;
  rs_position_current_t pc{};
  ASSERT_EQ(rs_enc_position_current(&odd, 0x11, &pc), RS_OK);
  t.sb.add(t.sb.now + 100, odd);            // joint 1: 0x11, no exchange asks for it: corrupt
  rs_ack_t a{};
  rs_enc_ack(&ack, RS_CMD_ACK, 0x14, &a);
  t.sb.add(t.sb.now + 100, ack);            // joint 4: an ACK belongs to another exchange: late
  t.sb.add(t.sb.now + 100, v1(0, 1.0f));
  t.sb.add(t.sb.now + 100, v1(0, 5.0f));    // joint 0: a second, different 0x15: neither is used
  t.sb.add(t.sb.now + 100, v1(5, 1.0f));    // joint 5 was not asked
  jc_act_status st;
  jc_bm_collect(&t.bm, t.sb.now + 1000, &st);
  EXPECT_EQ(t.bm.act[1].corrupt, 1u);
  EXPECT_EQ(t.bm.act[4].late, 1u);
  EXPECT_EQ(t.bm.act[4].corrupt, 0u);
  EXPECT_EQ(t.bm.act[0].late, 0u);
  EXPECT_EQ(t.bm.act[0].conflicts, 1u);
  EXPECT_EQ(jc_bm_reply(&t.bm, 0, 0x15), nullptr);  // no copy wins (tagging rule 3)
  EXPECT_EQ(t.bm.act[5].late, 1u);
  EXPECT_EQ(t.bm.act[5].exchanges, 0u);
  EXPECT_EQ(t.bm.act[5].missing, 0u);
}

TEST(CoreBusMaster, RepliesFasterThanTheWireAreStale) {
  ScriptBus sb;
  jc_bus b = sb.bus();
  jc_clock c = sb.clock();
  jc_bus_master bm;
  ASSERT_EQ(jc_bm_init(&bm, &b, &c, RS_FRAMING_RAW, nullptr, 100000), JC_ACT_OK);
  rs_msg_t msgs[6];
  for (unsigned j = 0; j < 6; ++j) rs_enc_get_actual_position(&msgs[j], static_cast<uint8_t>(0x10 + j));
  const uint16_t ex = 0x02;
  ASSERT_EQ(jc_bm_exchange(&bm, msgs, 0x01, &ex, 1), JC_ACT_OK);
  rs_msg_t r;
  rs_motion_state_t s{0, 7.0f, 0, 0, 0};
  rs_enc_actual_position(&r, 0x10, &s);
  uint8_t f[20];
  rs_msg_encode(&r, f, 20);
  sb.q.push_back({sb.now + 10, std::vector<uint8_t>(f, f + 20)});      // 10 us: impossible, stale
  sb.q.push_back({sb.now + 150000, std::vector<uint8_t>(f, f + 20)});  // plausible
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&bm, sb.now + 1000000, &st), 0x01);
  EXPECT_EQ(bm.act[0].late, 1u);
}

TEST(CoreBusMaster, ErrorReportIsFlaggedEvenWhenDrained) {
  Bm t;
  rs_msg_t e;
  rs_error_report_t er{};
  er.error_type = RS_ERROR_TORQUE;
  rs_enc_error_report(&e, 0x13, &er);
  t.sb.add(t.sb.now, e);
  t.send();  // the drain sees it
  EXPECT_EQ(t.bm.error_mask, 1u << 3);
  EXPECT_EQ(t.bm.error_type[3], 0u + RS_ERROR_TORQUE);
  EXPECT_EQ(t.bm.act[3].errors, 1u);
  jc_bm_clear_events(&t.bm);
  EXPECT_EQ(t.bm.error_mask, 0u);
}

TEST(CoreBusMaster, GarbageIsCountedByTheDecoder) {
  Bm t;
  t.send();
  std::vector<uint8_t> junk = {0xFF, 0x13, 0x77, 0x00, 0x42, 0x99, 0x10, 0xEE};
  t.sb.q.push_back({t.sb.now + 50, junk});
  for (unsigned j = 0; j < 6; ++j) t.sb.add(t.sb.now + 100, v1(j, 3.0f)), t.sb.add(t.sb.now + 100, v2(j));
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F);
  EXPECT_GE(jc_bm_corrupt_bytes(&t.bm), 1u);
}

TEST(CoreBusMaster, SeamErrorsAreReported) {
  ScriptBus sb;
  jc_bus b{&sb, [](void*, const uint8_t*, size_t) -> int32_t { return -1; }, ScriptBus::rd};
  jc_clock c = sb.clock();
  jc_bus_master bm;
  ASSERT_EQ(jc_bm_init(&bm, &b, &c, RS_FRAMING_RAW, nullptr, 0), JC_ACT_OK);
  rs_msg_t msgs[6];
  for (unsigned j = 0; j < 6; ++j) rs_enc_get_actual_position(&msgs[j], static_cast<uint8_t>(0x10 + j));
  const uint16_t ex = 0x02;
  EXPECT_EQ(jc_bm_exchange(&bm, msgs, 0x3F, &ex, 1), JC_ACT_ERR_IO);
  EXPECT_EQ(bm.io_errors, 1u);
  jc_bus nb{nullptr, nullptr, nullptr};
  EXPECT_EQ(jc_bm_init(&bm, &nb, &c, RS_FRAMING_RAW, nullptr, 0), JC_ACT_ERR_NULL);
}

TEST(CoreBusMaster, RandomTrafficNeverYieldsAForeignReply) {
  // Valid replies of every kind, from every joint, interleaved with garbage and
  // split anywhere, against random plans: whatever the bus master keeps in a
  // reply set comes from that joint and has a type its plan entry expects.
  std::mt19937_64 rng(99);
  const uint16_t types[] = {0x02, 0x15, 0x16, 0x17, 0x3F, 0x202, 0x204, 0x30, 0x11};
  for (int it = 0; it < 3000; ++it) {
    Bm t;
    const uint8_t mask = static_cast<uint8_t>(rng() & 0x3F);
    const uint16_t plans[3][3] = {{0x15, 0x16, 0x17}, {0x02, 0, 0}, {0x204, 0, 0}};
    const unsigned pi = static_cast<unsigned>(rng() % 3);
    const uint8_t n_exp = pi == 0 ? 3 : 1;
    rs_msg_t msgs[6];
    for (unsigned j = 0; j < 6; ++j) rs_enc_get_actual_position(&msgs[j], static_cast<uint8_t>(0x10 + j));
    ASSERT_EQ(jc_bm_exchange(&t.bm, msgs, mask, plans[pi], n_exp), JC_ACT_OK);
    std::vector<uint8_t> stream;
    for (int k = 0; k < 40; ++k) {
      if (rng() % 4 == 0) {
        for (int g = 0; g < 7; ++g) stream.push_back(static_cast<uint8_t>(rng()));
        continue;
      }
      rs_raw_payload_t p{};
      for (auto& w : p.word_raw) w = static_cast<uint32_t>(rng());
      rs_msg_t m;
      if (rs_enc_raw(&m, types[rng() % 9], static_cast<uint8_t>(0x10 + rng() % 9), 0x00, &p) != RS_OK) continue;
      uint8_t f[20];
      rs_msg_encode(&m, f, 20);
      stream.insert(stream.end(), f, f + 20);
    }
    size_t off = 0;
    while (off < stream.size()) {
      size_t n = std::min(stream.size() - off, static_cast<size_t>(1 + rng() % 50));
      t.sb.q.push_back({t.sb.now + 10, std::vector<uint8_t>(stream.begin() + static_cast<long>(off),
                                                             stream.begin() + static_cast<long>(off + n))});
      off += n;
    }
    jc_act_status st;
    const uint8_t done = jc_bm_collect(&t.bm, t.sb.now + 100000, &st);
    ASSERT_EQ(done & ~mask, 0);
    for (unsigned j = 0; j < 6; ++j) {
      const jc_reply_set& rs = t.bm.reply[j];
      ASSERT_LE(rs.n_got, rs.n_expected);
      for (unsigned k = 0; k < rs.n_got; ++k) {
        ASSERT_EQ(rs.msg[k].src, 0x10 + j);
        bool allowed = false;
        for (unsigned e = 0; e < n_exp; ++e) allowed |= rs.msg[k].cmd == plans[pi][e];
        ASSERT_TRUE(allowed) << std::hex << rs.msg[k].cmd;
        for (unsigned k2 = 0; k2 < k; ++k2) ASSERT_NE(rs.msg[k2].cmd, rs.msg[k].cmd);
      }
      if ((mask & (1u << j)) == 0u) {
        ASSERT_EQ(rs.n_expected, 0u);
      }
    }
  }
}

TEST(CoreBusMaster, QueriesSayWhatTheExchangeAndTheEventsSaw) {
  Bm t;
  EXPECT_FALSE(jc_bm_window_open(&t.bm));
  const int64_t t_write = t.sb.now;
  t.send(0x05);  // joints 0 and 2 asked
  EXPECT_TRUE(jc_bm_window_open(&t.bm));
  EXPECT_EQ(jc_bm_write_ns(&t.bm), t_write);
  t.sb.add(t.sb.now + 100, v1(0, 1.0f));
  t.sb.add(t.sb.now + 100, v2(0));
  t.sb.add(t.sb.now + 100, v1(2, 1.0f));  // joint 2 incomplete
  rs_msg_t mr;
  ASSERT_EQ(rs_enc_switch_mode_reply(&mr, 0x14, RS_MODE_REPLY_POSITION), RS_OK);  // unsolicited 0x204 from joint 4
  t.sb.add(t.sb.now + 100, mr);
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x01);
  EXPECT_FALSE(jc_bm_window_open(&t.bm));
  EXPECT_EQ(jc_bm_complete(&t.bm), 0x01);
  uint32_t mode = 0;
  EXPECT_FALSE(jc_bm_mode_report(&t.bm, 3, &mode));
  ASSERT_TRUE(jc_bm_mode_report(&t.bm, 4, &mode));
  EXPECT_EQ(mode, 0u + RS_MODE_REPLY_POSITION);
  EXPECT_FALSE(jc_bm_mode_report(&t.bm, 6, &mode));
  EXPECT_EQ(jc_bm_error_mask(&t.bm), 0u);
  jc_bm_clear_events(&t.bm);
  EXPECT_FALSE(jc_bm_mode_report(&t.bm, 4, &mode));
  // The caller's verdicts land in the counters.
  ASSERT_NE(jc_bm_counters(&t.bm, 0), nullptr);
  EXPECT_EQ(jc_bm_counters(&t.bm, 6), nullptr);
  const uint32_t missing0 = jc_bm_counters(&t.bm, 0)->missing;
  jc_bm_reject_reply(&t.bm, 0);
  EXPECT_EQ(jc_bm_counters(&t.bm, 0)->corrupt, 1u);
  EXPECT_EQ(jc_bm_counters(&t.bm, 0)->missing, missing0 + 1u);
  const uint32_t io0 = t.bm.io_errors;
  jc_bm_count_io_error(&t.bm);
  EXPECT_EQ(t.bm.io_errors, io0 + 1u);
}

// ---- reply bookkeeping (tagging rules 3 and 3b): duplicates, conflicts, stale repeats

namespace {

rs_msg_t v1t(unsigned j, float pos, float tau) {
  rs_msg_t m;
  rs_motion_state_t s{0.5f, pos, 0, tau, 0};
  rs_enc_all_values_1(&m, static_cast<uint8_t>(0x10 + j), &s);
  return m;
}

// One window of the 0x14 exchange: every joint answers 0x15 (torque word tau[j]) and
// 0x16; extra messages follow. Returns the collect mask.
uint8_t window(Bm& t, const float tau[6], const std::vector<rs_msg_t>& extra = {}) {
  t.send();
  for (unsigned j = 0; j < 6; ++j) {
    t.sb.add(t.sb.now + 100, v1t(j, 1.0f, tau[j]));
    t.sb.add(t.sb.now + 100, v2(j));
  }
  for (const rs_msg_t& m : extra) t.sb.add(t.sb.now + 100, m);  // behind the others, already received
  jc_act_status st;
  const uint8_t done = jc_bm_collect(&t.bm, t.sb.now + 1000, &st);
  EXPECT_EQ(st, JC_ACT_OK);
  return done;
}

}  // namespace

TEST(CoreBusMaster, IdenticalDuplicateIsUsedOnceAndCounted) {
  Bm t;
  const float tau[6] = {1, 2, 3, 4, 5, 6};
  // Joint 3 sends its 0x15 twice, all 20 bytes equal.
  EXPECT_EQ(window(t, tau, {v1t(3, 1.0f, 4.0f)}), 0x3F);
  EXPECT_FLOAT_EQ(pos_of(t.bm, 3), 1.0f);
  const jc_act_counters* c = jc_bm_counters(&t.bm, 3);
  EXPECT_EQ(c->duplicates, 1u);
  EXPECT_EQ(c->conflicts, 0u);
  EXPECT_EQ(c->late, 0u);
  EXPECT_EQ(c->missing, 0u);
  uint32_t d = 0, k = 9, s = 9;
  jc_bm_anomaly_totals(&t.bm, &d, &k, &s);
  EXPECT_EQ(d, 1u);
  EXPECT_EQ(k, 0u);
  EXPECT_EQ(s, 0u);
}

TEST(CoreBusMaster, DifferingDuplicateMakesTheJointMissingThatWindow) {
  Bm t;
  const float tau[6] = {1, 2, 3, 4, 5, 6};
  // Joint 3's second 0x15 differs (one torque bit): nothing says which is the
  // fresher, so neither is used and joint 3 counts as missing this window.
  const uint8_t done = window(t, tau, {v1t(3, 1.0f, std::nextafter(4.0f, 5.0f))});
  EXPECT_EQ(done, 0x3F & ~0x08);
  EXPECT_EQ(jc_bm_reply(&t.bm, 3, 0x15), nullptr);
  EXPECT_NE(jc_bm_reply(&t.bm, 3, 0x16), nullptr);  // the other type is unaffected
  const jc_act_counters* c = jc_bm_counters(&t.bm, 3);
  EXPECT_EQ(c->conflicts, 1u);
  EXPECT_EQ(c->consecutive_conflicts, 1u);
  EXPECT_EQ(c->missing, 1u);
  EXPECT_EQ(c->consecutive_missing, 1u);
  EXPECT_EQ(c->late, 0u);
  // Every window in a row with a conflict is counted; a clean one resets the run.
  const float tau2[6] = {1.5f, 2.5f, 3.5f, 4.5f, 5.5f, 6.5f};
  EXPECT_EQ(window(t, tau2, {v1t(3, 2.0f, 4.5f)}), 0x3F & ~0x08);
  EXPECT_EQ(c->consecutive_conflicts, 2u);
  EXPECT_EQ(c->conflicts, 2u);
  EXPECT_EQ(window(t, tau), 0x3F);
  EXPECT_EQ(c->consecutive_conflicts, 0u);
  EXPECT_EQ(c->consecutive_missing, 0u);
  EXPECT_EQ(c->conflicts, 2u);
}

TEST(CoreBusMaster, DuplicateAcksAreFineAndANackAmongThemWins) {
  Bm t;
  rs_msg_t msgs[6];
  for (unsigned j = 0; j < 6; ++j) {
    rs_torque_safety_t v{};
    v.max_torque_Nm = 10.0f;
    v.safety_factor = 1.0f;
    ASSERT_EQ(rs_enc_torque_safety(&msgs[j], static_cast<uint8_t>(0x10 + j), &v), RS_OK);
  }
  const uint16_t ex = RS_CMD_ACK;
  ASSERT_EQ(jc_bm_exchange(&t.bm, msgs, 0x03, &ex, 1), JC_ACT_OK);
  rs_ack_t a{};
  a.acked_cmd = RS_CMD_SEND_TORQUE_CONFIG_SAFETY;
  rs_msg_t ack0, ack1, nack1;
  rs_enc_ack(&ack0, RS_CMD_ACK, 0x10, &a);
  rs_enc_ack(&ack1, RS_CMD_ACK, 0x11, &a);
  rs_enc_ack(&nack1, RS_CMD_NACK, 0x11, &a);
  t.sb.add(t.sb.now + 100, ack0);
  t.sb.add(t.sb.now + 100, ack0);   // joint 0: the same 0x3F twice: used once
  t.sb.add(t.sb.now + 100, ack1);
  t.sb.add(t.sb.now + 100, nack1);  // joint 1: 0x3F and 0x3E: the refusal is never dropped
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x03);
  EXPECT_NE(jc_bm_reply(&t.bm, 0, RS_CMD_ACK), nullptr);
  EXPECT_EQ(jc_bm_counters(&t.bm, 0)->duplicates, 1u);
  EXPECT_EQ(jc_bm_counters(&t.bm, 0)->conflicts, 0u);
  EXPECT_NE(jc_bm_reply(&t.bm, 1, RS_CMD_NACK), nullptr);
  EXPECT_EQ(jc_bm_reply(&t.bm, 1, RS_CMD_ACK), nullptr);
  EXPECT_EQ(jc_bm_counters(&t.bm, 1)->conflicts, 1u);
}

TEST(CoreBusMaster, StaleRepeatFromTheNthIdenticalReplyOnIsNotUsed) {
  Bm t;
  jc_bm_set_stale_repeats(&t.bm, 3);
  float tau[6] = {1, 2, 3, 4, 5, 6};
  const float tau5 = tau[5];
  // Joint 5 repeats its 0x15 byte for byte; the others carry fresh noise each window.
  for (int w = 0; w < 8; ++w) {
    for (unsigned j = 0; j < 5; ++j) tau[j] += 0.01f;
    tau[5] = tau5;
    const uint8_t done = window(t, tau);
    const jc_act_counters* c = jc_bm_counters(&t.bm, 5);
    if (w < 3) {
      // The first reply and repeats 1 and 2 (below N = 3): accepted.
      EXPECT_EQ(done, 0x3F) << w;
      EXPECT_FLOAT_EQ(pos_of(t.bm, 5), 1.0f) << w;
      EXPECT_EQ(c->stale, 0u) << w;
    } else {
      EXPECT_EQ(done, 0x1F) << w;
      EXPECT_EQ(jc_bm_reply(&t.bm, 5, 0x15), nullptr) << w;
      EXPECT_EQ(c->stale, static_cast<uint32_t>(w - 2)) << w;
      EXPECT_EQ(c->consecutive_stale, static_cast<uint32_t>(w - 2)) << w;
      EXPECT_EQ(c->consecutive_missing, static_cast<uint32_t>(w - 2)) << w;
    }
  }
  for (unsigned j = 0; j < 5; ++j) EXPECT_EQ(jc_bm_counters(&t.bm, j)->stale, 0u) << j;
  // A fresh reading ends it at once.
  tau[5] += 0.01f;
  EXPECT_EQ(window(t, tau), 0x3F);
  EXPECT_EQ(jc_bm_counters(&t.bm, 5)->consecutive_stale, 0u);
  EXPECT_EQ(jc_bm_counters(&t.bm, 5)->stale, 5u);
}

TEST(CoreBusMaster, StaleCheckSkipsSlowRepliesAndIsOffAtZero) {
  // 0x16 (temperature, accelerations at rest) repeats byte for byte every window
  // in window(): never stale. With the limit 0 (jc_bm_init's default) an
  // identical 0x15 is always used.
  Bm t;
  const float tau[6] = {1, 2, 3, 4, 5, 6};
  for (int w = 0; w < 6; ++w) EXPECT_EQ(window(t, tau), 0x3F) << w;
  jc_bm_set_stale_repeats(&t.bm, 1);
  EXPECT_EQ(window(t, tau), 0x00) << "limit 1: the first identical repeat is stale";
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(jc_bm_counters(&t.bm, j)->stale, 1u) << j;
}

// ---- the extra slot (a finger in the joints' exchange, tagging rule 6)
namespace {

rs_msg_t finger_cmd(unsigned k, float deg) {
  rs_msg_t m;
  rs_position_cmd_t v{};
  v.position_deg = deg;
  rs_enc_position_cmd(&m, static_cast<uint8_t>(RS_ADDR_FINGER_FIRST + k), &v);
  return m;
}
rs_msg_t finger_reply(unsigned k, float pos, uint16_t cmd = RS_CMD_SEND_POSITION_CURRENT) {
  rs_msg_t m;
  rs_motion_state_t s{0, pos, 0, 0, 0};
  if (cmd == RS_CMD_SEND_POSITION_CURRENT) {
    rs_enc_position_current(&m, static_cast<uint8_t>(RS_ADDR_FINGER_FIRST + k), &s);
  } else {
    rs_enc_actual_position(&m, static_cast<uint8_t>(RS_ADDR_FINGER_FIRST + k), &s);
  }
  return m;
}
void answer_joints(Bm& t, int64_t dt = 100) {
  for (unsigned j = 0; j < 6; ++j) {
    t.sb.add(t.sb.now + dt, v1(j, static_cast<float>(j)));
    t.sb.add(t.sb.now + dt, v2(j));
  }
}

}  // namespace

TEST(CoreBusMasterExtra, FingerMessageGoesAfterTheJointsInTheSameWrite) {
  Bm plain, with;
  plain.send();
  const rs_msg_t f = finger_cmd(1, 42.0f);
  ASSERT_EQ(jc_bm_set_extra(&with.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  with.send();
  ASSERT_EQ(plain.bm.writes, 1u);
  ASSERT_EQ(with.bm.writes, 1u);
  ASSERT_EQ(with.sb.written.size(), plain.sb.written.size() + RS_MSG_SIZE);
  // The joints' bytes are those of the exchange without it, the finger's follow them.
  EXPECT_TRUE(std::equal(plain.sb.written.begin(), plain.sb.written.end(), with.sb.written.begin()));
  rs_msg_t got;
  ASSERT_EQ(rs_msg_decode(with.sb.written.data() + plain.sb.written.size(), RS_MSG_SIZE, &got), RS_OK);
  EXPECT_TRUE(rs_msg_equal(&got, &f));
  EXPECT_EQ(jc_bm_extra_addr(&with.bm), 0x17u);
  EXPECT_EQ(with.bm.plan.n_entries, 7u);
  // Taken by that exchange: the next one carries no finger.
  with.sb.written.clear();
  with.send();
  EXPECT_EQ(with.sb.written.size(), plain.sb.written.size());
  EXPECT_EQ(jc_bm_extra_addr(&with.bm), 0u);
}

TEST(CoreBusMasterExtra, ReplyIsStoredApartAndCollectWaitsForIt) {
  Bm t;
  const rs_msg_t f = finger_cmd(0, 10.0f);
  ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  t.send();
  answer_joints(t);
  t.sb.add(t.sb.now + 300, finger_reply(0, 11.5f));  // after the joints' set
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000000, &st), 0x3F);
  const rs_msg_t* r = jc_bm_extra_reply(&t.bm);
  ASSERT_NE(r, nullptr);
  rs_motion_state_t s{};
  ASSERT_EQ(rs_dec_position_current(r, &s), RS_OK);
  EXPECT_FLOAT_EQ(s.position_deg, 11.5f);
  EXPECT_EQ(t.sb.now, 1000 + 300);  // collect returned when the finger's reply was in
  EXPECT_EQ(t.bm.extra.count.exchanges, 1u);
  EXPECT_EQ(t.bm.extra.count.missing, 0u);
  EXPECT_EQ(t.bm.unattributed, 0u);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(jc_bm_reply(&t.bm, j, 0x11), nullptr);
    EXPECT_EQ(t.bm.act[j].late + t.bm.act[j].corrupt + t.bm.act[j].missing, 0u) << j;
  }
}

TEST(CoreBusMasterExtra, SilentFingerLeavesTheJointsCountersAsTheyAre) {
  Bm plain, t;
  for (int cyc = 0; cyc < 4; ++cyc) {
    const rs_msg_t f = finger_cmd(2, 5.0f);
    ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
    for (Bm* b : {&plain, &t}) {
      b->send();
      answer_joints(*b);
      jc_act_status st;
      EXPECT_EQ(jc_bm_collect(&b->bm, b->sb.now + 1000000, &st), 0x3F);
      EXPECT_EQ(st, JC_ACT_OK);
    }
    EXPECT_EQ(jc_bm_extra_reply(&t.bm), nullptr);
  }
  EXPECT_EQ(t.bm.extra.count.exchanges, 4u);
  EXPECT_EQ(t.bm.extra.count.missing, 4u);
  EXPECT_EQ(std::memcmp(t.bm.act, plain.bm.act, sizeof t.bm.act), 0);
  EXPECT_EQ(t.bm.unattributed, 0u);
}

TEST(CoreBusMasterExtra, UnaskedLateAndWrongFingerRepliesNeverTouchAJoint) {
  Bm t;
  // No slot: a finger's message is unattributed, as it always was.
  t.send();
  answer_joints(t);
  t.sb.add(t.sb.now + 100, finger_reply(1, 3.0f));
  jc_act_status st;
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000000, &st), 0x3F);
  EXPECT_EQ(t.bm.unattributed, 1u);
  EXPECT_EQ(jc_bm_extra_reply(&t.bm), nullptr);
  // Slot on finger 0: finger 2 answering is unattributed; finger 0 with the wrong type,
  // a second differing copy, and its reply after the window are counted in the slot.
  const rs_msg_t f = finger_cmd(0, 10.0f);
  ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  t.send();
  answer_joints(t);
  t.sb.add(t.sb.now + 100, finger_reply(2, 3.0f));
  t.sb.add(t.sb.now + 100, finger_reply(0, 3.0f, RS_CMD_SEND_ACTUALPOSITION));
  t.sb.add(t.sb.now + 100, finger_reply(0, 3.0f));
  t.sb.add(t.sb.now + 100, finger_reply(0, 3.0f));   // identical: used once
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000000, &st), 0x3F);
  EXPECT_NE(jc_bm_extra_reply(&t.bm), nullptr);
  EXPECT_EQ(t.bm.unattributed, 2u);
  EXPECT_EQ(t.bm.extra.count.late, 1u);
  EXPECT_EQ(t.bm.extra.count.duplicates, 1u);
  // Differing copies: unusable, counted a conflict and missing.
  ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  t.send();
  answer_joints(t);
  t.sb.add(t.sb.now + 100, finger_reply(0, 3.0f));
  t.sb.add(t.sb.now + 100, finger_reply(0, 4.0f));
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000000, &st), 0x3F);
  EXPECT_EQ(jc_bm_extra_reply(&t.bm), nullptr);
  EXPECT_EQ(t.bm.extra.count.conflicts, 1u);
  EXPECT_EQ(t.bm.extra.count.missing, 1u);
  // A reply of the last exchange that comes after its window: drained as the slot's late.
  ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  t.send();
  answer_joints(t);
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F);
  t.sb.add(t.sb.now + 10, finger_reply(0, 3.0f));
  t.sb.now += 100;
  t.send();
  EXPECT_EQ(t.bm.extra.count.late, 2u);
  // A finger's 0x30: the slot's error count, never a joint's error mask.
  answer_joints(t);
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F);
  ASSERT_EQ(jc_bm_set_extra(&t.bm, &f, RS_CMD_SEND_POSITION_CURRENT), JC_ACT_OK);
  t.send();
  answer_joints(t);
  rs_msg_t er;
  rs_error_report_t e{};
  e.error_type = RS_ERROR_VELOCITY;
  rs_enc_error_report(&er, RS_ADDR_FINGER_FIRST, &e);
  t.sb.add(t.sb.now + 100, er);
  EXPECT_EQ(jc_bm_collect(&t.bm, t.sb.now + 1000, &st), 0x3F);
  EXPECT_EQ(t.bm.extra.count.errors, 1u);
  EXPECT_EQ(jc_bm_error_mask(&t.bm), 0u);
  for (unsigned j = 0; j < 6; ++j)
    EXPECT_EQ(t.bm.act[j].late + t.bm.act[j].corrupt + t.bm.act[j].missing + t.bm.act[j].errors, 0u) << j;
}

TEST(CoreBusMasterExtra, RefusesAnythingButARequestToAFinger) {
  Bm t;
  rs_msg_t m = finger_cmd(0, 1.0f);
  EXPECT_EQ(jc_bm_set_extra(nullptr, &m, 0x11), JC_ACT_ERR_NULL);
  EXPECT_EQ(jc_bm_set_extra(&t.bm, nullptr, 0x11), JC_ACT_ERR_NULL);
  EXPECT_EQ(jc_bm_set_extra(&t.bm, &m, 0x10), JC_ACT_ERR_ENCODE);  // a request is no reply
  rs_msg_t j;
  rs_enc_get_actual_position(&j, 0x12);
  EXPECT_EQ(jc_bm_set_extra(&t.bm, &j, 0x02), JC_ACT_ERR_ENCODE);  // a joint
  rs_msg_t back = finger_reply(0, 1.0f);
  EXPECT_EQ(jc_bm_set_extra(&t.bm, &back, 0x11), JC_ACT_ERR_ENCODE);  // from the finger
  EXPECT_FALSE(t.bm.extra.queued);
}
