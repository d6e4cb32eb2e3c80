// The fingers 0x16..0x18 in the RUN cycle (jc_config.fingers, runtime_fingers.c) against
// the fake arm's fingers: one finger a cycle in the torque write, 0x01 until it reported,
// then 0x10 with the clamped reference; lost fingers, lying replies, and the bytes with the
// fingers off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <vector>

#include "harness.hpp"

using fake::FakeArm;
using fake::Harness;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Start-up, then the write count at the first RUN cycle.
uint64_t start(Harness& h, bool fingers, bool teleop = false) {
  h.cfg.fingers = fingers;
  if (teleop) std::strcpy(h.cfg.trajectory, "teleop");
  EXPECT_EQ(h.init(), JC_RT_OK) << h.rt->config_error;
  EXPECT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  return h.arm.writes;
}

// The finger messages of the writes after write w0.
std::vector<FakeArm::FingerMsg> finger_msgs_after(const Harness& h, uint64_t w0) {
  std::vector<FakeArm::FingerMsg> out;
  for (const auto& m : h.arm.finger_msgs)
    if (m.write > w0) out.push_back(m);
  return out;
}

// Messages per write, from the fake's log.
std::map<uint64_t, size_t> msgs_per_write(const FakeArm& a) {
  std::map<uint64_t, size_t> n;
  for (uint64_t w : a.received_write) n[w]++;
  return n;
}

}  // namespace

TEST(CoreFingers, OffPutsNoFingerByteOnTheBus) {
  Harness h;
  start(h, false);
  h.cycles(60);
  EXPECT_TRUE(h.arm.finger_msgs.empty());
  for (const rs_msg_t& m : h.arm.received) EXPECT_TRUE(rs_addr_is_joint(m.dst)) << std::hex << int(m.dst);
  for (const auto& r : h.records) EXPECT_EQ(r.finger_mask, 0u);
  EXPECT_EQ(h.rt->fing.known_mask, 0u);
}

TEST(CoreFingers, JointTrafficIsTheSameWithTheFingersOn) {
  // The joints' messages, byte for byte and write for write, are those of a run without
  // fingers: the finger rides after them and changes nothing of theirs.
  Harness off, on;
  const uint64_t w_off = start(off, false), w_on = start(on, true);
  ASSERT_EQ(w_off, w_on);
  off.cycles(45);
  on.cycles(45);
  ASSERT_EQ(off.arm.writes, on.arm.writes);
  std::vector<std::pair<uint64_t, rs_msg_t>> joints_on;
  for (size_t i = 0; i < on.arm.received.size(); ++i)
    if (rs_addr_is_joint(on.arm.received[i].dst)) joints_on.emplace_back(on.arm.received_write[i], on.arm.received[i]);
  ASSERT_EQ(joints_on.size(), off.arm.received.size());
  for (size_t i = 0; i < joints_on.size(); ++i) {
    EXPECT_EQ(joints_on[i].first, off.arm.received_write[i]) << i;
    EXPECT_TRUE(rs_msg_equal(&joints_on[i].second, &off.arm.received[i])) << i;
  }
  for (unsigned j = 0; j < 6; ++j)
    EXPECT_EQ(std::memcmp(jc_runtime_counters(on.rt.get(), j), jc_runtime_counters(off.rt.get(), j),
                          sizeof(jc_act_counters)),
              0)
        << j;
  EXPECT_EQ(on.arm.finger_msgs.size(), 45u);
}

TEST(CoreFingers, RoundRobinAsksFirstThenCommandsTheFirstPosition) {
  Harness h;
  const uint64_t w0 = start(h, true);
  EXPECT_TRUE(h.arm.finger_msgs.empty()) << "start-up carries no finger";
  h.cycles(30);
  const auto fm = finger_msgs_after(h, w0);
  ASSERT_EQ(fm.size(), 30u);
  const auto per_write = msgs_per_write(h.arm);
  for (size_t i = 0; i < fm.size(); ++i) {
    EXPECT_EQ(fm[i].finger, i % 3) << i;                    // 0x16, 0x17, 0x18, 0x16, ...
    EXPECT_EQ(fm[i].write, w0 + 1 + i) << i;                // one a cycle, every RUN write
    EXPECT_EQ(fm[i].index, 6u) << i;                        // after the six joints' messages
    EXPECT_EQ(per_write.at(fm[i].write), 7u) << i;
    if (i < 3) {
      EXPECT_EQ(fm[i].cmd, RS_CMD_GET_ACTUALPOSITION) << i; // 0x01 before any 0x10
    } else {
      ASSERT_EQ(fm[i].cmd, RS_CMD_GET_POSITION_COMMAND) << i;
      EXPECT_TRUE(fm[i].words_equal);
      // Without teleop the finger holds where it first said it was.
      EXPECT_FLOAT_EQ(fm[i].position_deg, 10.0f * static_cast<float>(fm[i].finger + 1)) << i;
    }
  }
  const jc_rt_finger_data& f = h.rt->fing;
  EXPECT_EQ(f.known_mask, 0x7u);
  EXPECT_EQ(f.replied_mask, 0x7u);
  EXPECT_EQ(f.lost_mask, 0u);
  for (unsigned k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(f.pos_deg[k], 10.0 * (k + 1));
    EXPECT_EQ(f.missing[k] + f.rejected[k], 0u);
  }
  // The record carries them.
  const jc_cycle_record& r = h.records.back();
  EXPECT_EQ(r.finger_mask, 0x07u);
  EXPECT_FLOAT_EQ(r.finger_pos_deg[2], 30.0f);
  EXPECT_FLOAT_EQ(r.finger_cmd_deg[1], 20.0f);
}

TEST(CoreFingers, CommandIsClampedToTheRangeWhateverTheReference) {
  Harness h;
  h.arm.finger_pos = {{-3.0, 60.0, 124.0}};  // below and above the range, within its 5 deg slack
  const uint64_t w0 = start(h, true, true);
  h.cycles(6);
  jc_tp& tp = h.rt->ctl.tp;
  // The generator learnt every finger's first position, clamped into the range (its own
  // reference never leaves it either).
  EXPECT_EQ(tp.finger_known, 0x7u);
  EXPECT_DOUBLE_EQ(tp.finger_ref_deg[2], 120.0);
  auto last_cmd = [&](unsigned k) {
    float c = kNaN;
    for (const auto& m : finger_msgs_after(h, w0))
      if (m.finger == k && m.cmd == RS_CMD_GET_POSITION_COMMAND) c = m.position_deg;
    return c;
  };
  // Held where they were, inside the range.
  EXPECT_FLOAT_EQ(last_cmd(0), 0.0f);
  EXPECT_FLOAT_EQ(last_cmd(1), 60.0f);
  EXPECT_FLOAT_EQ(last_cmd(2), 120.0f);
  // References beyond the range, and one that is not a number.
  for (int i = 0; i < 3; ++i) {
    tp.finger_ref_deg[0] = 1e9;
    tp.finger_ref_deg[1] = -500.0;
    tp.finger_ref_deg[2] = kNaN;
    h.cycles(1);
  }
  EXPECT_FLOAT_EQ(last_cmd(0), 120.0f);
  EXPECT_FLOAT_EQ(last_cmd(1), 0.0f);
  EXPECT_FLOAT_EQ(last_cmd(2), 120.0f);  // the last command, never NaN
  for (const auto& m : h.arm.finger_msgs) {
    if (m.cmd != RS_CMD_GET_POSITION_COMMAND) continue;
    ASSERT_TRUE(std::isfinite(m.position_deg));
    EXPECT_GE(m.position_deg, 0.0f);
    EXPECT_LE(m.position_deg, 120.0f);
  }
  // A reference inside the range is followed.
  for (int i = 0; i < 3; ++i) {
    tp.finger_ref_deg[1] = 77.5;
    h.cycles(1);
  }
  EXPECT_FLOAT_EQ(last_cmd(1), 77.5f);
  EXPECT_DOUBLE_EQ(h.rt->fing.cmd_deg[1], 77.5);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
}

TEST(CoreFingers, SilentFingerIsLostAfterNMissesAndBackWhenItAnswersNeverAFault) {
  Harness h;
  h.cfg.finger_lost_misses = 4u;
  start(h, true);
  h.cycles(9);
  const jc_rt_finger_data& f = h.rt->fing;
  ASSERT_EQ(f.known_mask, 0x7u);
  h.arm.finger_silent[1] = true;
  // Finger 1 is asked every third cycle: its fourth miss in a row makes it lost.
  h.cycles(3 * 3 + 1);
  EXPECT_EQ(f.consecutive_missing[1], 3u);
  EXPECT_EQ(f.lost_mask, 0u);
  EXPECT_EQ(f.replied_mask, 0x5u);
  h.cycles(3);
  EXPECT_EQ(f.consecutive_missing[1], 4u);
  EXPECT_EQ(f.lost_mask, 0x2u);
  EXPECT_EQ(h.records.back().finger_mask, 0x25u);  // replied 0, 2; lost 1 (bit 4 + 1)
  h.cycles(30);
  EXPECT_EQ(f.lost_mask, 0x2u);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
  // It keeps being asked (0x10 with its hold), and answering clears the flag.
  h.arm.finger_silent[1] = false;
  h.cycles(3);
  EXPECT_EQ(f.lost_mask, 0u);
  EXPECT_EQ(f.replied_mask, 0x7u);
  EXPECT_EQ(f.consecutive_missing[1], 0u);
  EXPECT_EQ(f.missing[1], 4u + 10u);
  EXPECT_EQ(f.missing[0] + f.missing[2], 0u);
  // The harness checks that no joint counter moved (missing, late, unattributed, ...).
}

TEST(CoreFingers, FingerSilentFromTheStartIsNeverCommanded) {
  Harness h;
  h.arm.finger_silent[2] = true;
  const uint64_t w0 = start(h, true);
  h.cycles(30);
  for (const auto& m : finger_msgs_after(h, w0)) {
    if (m.finger == 2) { EXPECT_EQ(m.cmd, RS_CMD_GET_ACTUALPOSITION); }
  }
  EXPECT_EQ(h.rt->fing.known_mask, 0x3u);
  EXPECT_EQ(h.rt->fing.lost_mask, 0x4u);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
}

TEST(CoreFingers, LyingRepliesAreRejectedNotAdopted) {
  Harness h;
  h.cfg.finger_lost_misses = 100u;
  start(h, true);
  h.cycles(9);
  const jc_rt_finger_data& f = h.rt->fing;
  ASSERT_DOUBLE_EQ(f.pos_deg[0], 10.0);
  h.arm.finger_lies[0] = true;
  h.arm.finger_lie_deg = std::numeric_limits<float>::quiet_NaN();
  h.cycles(3);
  EXPECT_EQ(f.rejected[0], 1u);
  EXPECT_DOUBLE_EQ(f.pos_deg[0], 10.0);
  EXPECT_EQ(f.replied_mask & 1u, 0u);
  h.arm.finger_lie_deg = 125.5f;  // beyond the range + 5 deg
  h.cycles(3);
  h.arm.finger_lie_deg = -5.5f;
  h.cycles(3);
  h.arm.finger_lie_deg = std::numeric_limits<float>::infinity();
  h.cycles(3);
  EXPECT_EQ(f.rejected[0], 4u);
  EXPECT_EQ(f.missing[0], 4u);
  EXPECT_DOUBLE_EQ(f.pos_deg[0], 10.0);
  h.arm.finger_lie_deg = 124.5f;  // within the slack: a reading
  h.cycles(3);
  EXPECT_EQ(f.rejected[0], 4u);
  EXPECT_DOUBLE_EQ(f.pos_deg[0], 124.5);
  EXPECT_EQ(f.replied_mask & 1u, 1u);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
}

TEST(CoreFingers, LyingFirstReplyDoesNotMakeTheFingerKnown) {
  Harness h;
  h.arm.finger_lies[1] = true;
  h.arm.finger_lie_deg = 1000.0f;
  const uint64_t w0 = start(h, true);
  h.cycles(12);
  EXPECT_EQ(h.rt->fing.known_mask, 0x5u);
  EXPECT_EQ(h.rt->fing.rejected[1], 4u);
  for (const auto& m : finger_msgs_after(h, w0)) {
    if (m.finger == 1) { EXPECT_EQ(m.cmd, RS_CMD_GET_ACTUALPOSITION); }
  }
}

TEST(CoreFingers, TheStopSendsNoFingerCommand) {
  Harness h;
  start(h, true);
  h.cycles(20);
  const uint64_t w_stop = h.arm.writes;
  const size_t n_before = h.arm.finger_msgs.size();
  jc_runtime_request_stop(h.rt.get());
  ASSERT_TRUE(h.finish());
  EXPECT_GT(h.arm.writes, w_stop + 2);  // the ramp and the switch went out
  EXPECT_EQ(h.arm.finger_msgs.size(), n_before);
  for (const auto& m : h.arm.finger_msgs) EXPECT_LE(m.write, w_stop);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
}

TEST(CoreFingers, ConfigRefusesZeroLostMisses) {
  Harness h;
  h.cfg.fingers = true;
  h.cfg.finger_lost_misses = 0u;
  EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG);
}
