// The controlled stop against actuators that lie (FakeArm::reply_hook): it keeps
// checking the trusted state, holds what it does not trust, sends only trusted
// positions as setpoints, and keeps every joint within its bound
// qd0^2 / (2 stop_brake_decel) + 2 deg of where the stop began. The truth is the
// fake's own state (q, mode), recorded after every torque-command burst.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "harness.hpp"

using fake::FakeArm;
using fake::Harness;
using fake::Sent14;

namespace {

constexpr double kDeg = fake::kDeg;

// The fake's truth after each burst (batch), what the hook sees.
struct Truth {
  uint64_t batch;
  std::array<double, 6> q, qd, act_deg, tau;
  std::array<int, 6> mode;
};

// A lie on one joint's 0x15 position word: offset_deg(batch) added (0: none).
struct Liar {
  unsigned joint = 1;
  std::function<double(uint64_t)> offset_deg;
};

void install(Harness& h, std::vector<Truth>& truth, const Liar* liar) {
  FakeArm* arm = &h.arm;
  h.arm.reply_hook = [arm, &truth, liar](uint64_t batch, std::vector<rs_msg_t>& replies) {
    Truth t{batch, arm->q, arm->qd, {}, arm->tau_applied, arm->mode};
    for (unsigned j = 0; j < 6; ++j) t.act_deg[j] = arm->act_deg(j);
    truth.push_back(t);
    if (liar == nullptr) return;
    const double off = liar->offset_deg(batch);
    if (off == 0.0) return;
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1 || m.src != RS_ADDR_JOINT_FIRST + liar->joint) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      s.position_deg = static_cast<float>(s.position_deg + off);
      ASSERT_EQ(rs_enc_all_values_1(&m, m.src, &s), RS_OK);
    }
  };
}

const Truth* truth_at(const std::vector<Truth>& truth, uint64_t batch) {
  for (const Truth& t : truth)
    if (t.batch == batch) return &t;
  return nullptr;
}

// Every position word to a joint in position mode (a setpoint) is the joint's true position.
void expect_setpoints_true(const Harness& h, const std::vector<Truth>& truth, double tol_deg = 0.3) {
  size_t checked = 0;
  ASSERT_FALSE(truth.empty());
  for (const Sent14& s : h.arm.sent14) {
    if (s.batch < truth.front().batch) continue;  // start-up: before the hook was installed
    const Truth* t = truth_at(truth, s.batch);
    ASSERT_NE(t, nullptr) << "batch " << s.batch;
    if (t->mode[s.joint] != 0) continue;
    ++checked;
    EXPECT_NEAR(static_cast<double>(s.position_deg), t->act_deg[s.joint], tol_deg)
        << "setpoint to joint " << s.joint + 1 << " in position mode, batch " << s.batch;
  }
  (void)checked;
}

// Index of the first burst of the stop (the record whose state left RUNNING).
struct StopStart {
  uint64_t batch;
  std::array<double, 6> q, qd;
};

// The bound of each joint from the fake's true speed at the stop's start.
std::array<double, 6> bounds_rad(const Harness& h, const StopStart& s0) {
  std::array<double, 6> b{};
  for (unsigned j = 0; j < 6; ++j)
    b[j] = s0.qd[j] * s0.qd[j] / (2.0 * h.cfg.stop_brake_decel_rad_s2) + 2.0 * kDeg;
  return b;
}

// Largest true |q - q0| of each joint from batch b0 on.
std::array<double, 6> moved_rad(const std::vector<Truth>& truth, const StopStart& s0) {
  std::array<double, 6> d{};
  for (const Truth& t : truth) {
    if (t.batch < s0.batch) continue;
    for (unsigned j = 0; j < 6; ++j) d[j] = std::max(d[j], std::fabs(t.q[j] - s0.q[j]));
  }
  return d;
}

StopStart snapshot(const Harness& h) { return StopStart{h.arm.batches, h.arm.q, h.arm.qd}; }

// An estimate that believes every reading within the physical bounds (trust tolerances
// opened wide): a lie it cannot tell from motion. The stop's own checks are then the only
// guard, which is what these tests exercise; with the default tolerances the estimate
// names such lies first (tests/core/test_core_trust.cpp).
void believe_every_reading(jc_config& c) {
  c.trust.pos_tol_deg = 1e6;
  c.trust.vel_tol_deg_s = 1e6;
  c.trust.window_tol_deg = 1e9;
  c.trust.torque_tol_Nm = 1e6;
}

bool logged(const jc_runtime* rt, jc_reason r, uint8_t joint) {
  const jc_supervisor* sv = jc_runtime_supervisor(rt);
  for (uint32_t i = 0; i < sv->n_transitions; ++i) {
    jc_transition t{};
    if (jc_supervisor_transition(sv, i, &t) && t.reason == r && t.joint == joint) return true;
  }
  return false;
}

// The torque joint j left torque mode with, against its true holding torque there.
double exit_torque_error(Harness& h, unsigned j) {
  double g[6];
  jc_model_gravity(&h.rt->model, &h.rt->mdata, h.arm.q.data(), g);
  return h.arm.tau_applied[j] - g[j];
}

}  // namespace

// +90 deg on joint 2's position word from RUN on, for good: the estimate rejects it
// (POSITION_JUMP; the old plausibility slack, 3 x no-load speed x elapsed + 1 deg, let the
// reading back in about 200 cycles later, inside the (here 1 s) ramp). The stop must not follow it: the
// joint holds, moves less than its bound and leaves torque mode at its holding torque.
TEST(CoreStop, JumpBeforeTheStopIsHeldAndNeverFollowed) {
  Harness h;
  h.expect(fake::kMissing | fake::kCorrupt);
  h.arm.physics = true;
  h.cfg.stop_ramp_ns = 1000000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  const uint64_t b_jump = h.arm.batches + 20;
  Liar liar{1, [b_jump](uint64_t b) { return b >= b_jump ? 90.0 : 0.0; }};
  install(h, truth, &liar);
  h.cycles(20);
  const StopStart s0 = snapshot(h);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSITION_JUMP);
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  EXPECT_LT(std::fabs(exit_torque_error(h, 1)), 0.5) << "joint 2 left torque mode away from g(q)";
  expect_setpoints_true(h, truth);
}

// The same jump from the middle of a requested stop: the stop's own check names it.
TEST(CoreStop, JumpDuringTheStopIsHeldAndNamed) {
  Harness h;
  h.expect(fake::kMissing | fake::kCorrupt);
  h.arm.physics = true;
  h.cfg.stop_ramp_ns = 1000000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(10);
  jc_runtime_request_stop(h.rt.get());
  const StopStart s0 = snapshot(h);
  const uint64_t b_jump = s0.batch + 30;
  Liar liar{1, [b_jump](uint64_t b) { return b >= b_jump ? 90.0 : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  EXPECT_LT(std::fabs(exit_torque_error(h, 1)), 0.5) << "joint 2 left torque mode away from g(q)";
  expect_setpoints_true(h, truth);
}

// A reading that creeps 1.2 deg a cycle with velocity 0 (within the per-sample slack,
// adopted by the estimate as it is today): the stop must not chase it. Joint 3 creeps
// from the stop's 10th cycle on; the true joint stays within its bound, and the stop
// names the overrun.
TEST(CoreStop, CreepDuringTheStopDoesNotRunAway) {
  Harness h;
  h.arm.physics = true;
  believe_every_reading(h.cfg);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(10);
  jc_runtime_request_stop(h.rt.get());
  const StopStart s0 = snapshot(h);
  const uint64_t b_creep = s0.batch + 10;
  Liar liar{2, [b_creep](uint64_t b) { return b >= b_creep ? 1.2 * static_cast<double>(b - b_creep + 1) : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_STOP_OVERRUN);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2);
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  expect_setpoints_true(h, truth);
}

// A refused exit: joint 2's +90 deg reading gets back into the estimate during the ramp
// (the old plausibility slack grows with the misses; max_consecutive_misses is raised so
// nothing ends the ramp before), joint 4 never confirms 0x203(0), so the switch retries and
// feeds a 0x14 round between attempts, whose position words are setpoints to the joints
// already in position mode. None may carry a position the joint is not at.
TEST(CoreStop, RefusedExitAndRetryNeverSendAnUntrustedSetpoint) {
  Harness h;
  h.expect(fake::kMissing | fake::kCorrupt);
  h.arm.physics = true;
  h.cfg.stop_ramp_ns = 1000000000;
  h.cfg.max_consecutive_misses = 1000;
  believe_every_reading(h.cfg);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.ignore_stop_joint = 3;
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(10);
  jc_runtime_request_stop(h.rt.get());
  const StopStart s0 = snapshot(h);
  const uint64_t b_jump = s0.batch + 5;
  Liar liar{1, [b_jump](uint64_t b) { return b >= b_jump ? 90.0 : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_STOP_OVERRUN);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 1);
  EXPECT_TRUE(logged(h.rt.get(), JC_REASON_STOP_INCOMPLETE, 3));
  EXPECT_EQ(h.arm.stop_requests[3], static_cast<int>(h.cfg.stop_switch_attempts));
  EXPECT_EQ(h.arm.mode[1], 0);
  size_t setpoints = 0;
  for (const Sent14& s : h.arm.sent14) {
    const Truth* t = truth_at(truth, s.batch);
    if (t != nullptr && t->mode[s.joint] == 0) ++setpoints;
  }
  EXPECT_GT(setpoints, 0u) << "no 0x14 reached a joint in position mode: the retry was not exercised";
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  expect_setpoints_true(h, truth);
}

// A +1.3 deg step on joint 5's reading in the stop (inside the old plausibility slack, so
// the old estimate adopted it): the trust check makes the joint SUSPECT, then REJECTED.
// The stop holds the joint at its last trusted position: no setpoint and no hold law on
// the suspect reading.
TEST(CoreStop, SuspectJointIsHeldAtItsLastTrustedPosition) {
  Harness h;
  h.expect(fake::kMissing | fake::kCorrupt);
  h.arm.physics = true;
  h.cfg.stop_ramp_ns = 100000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.ignore_stop_joint = 3;  // a retry: position words reach the joints already switched
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(10);
  jc_runtime_request_stop(h.rt.get());
  h.cycles(1);
  const StopStart s0 = snapshot(h);
  const uint64_t b_lie = s0.batch;
  Liar liar{4, [b_lie](uint64_t b) { return b >= b_lie ? 1.3 : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSITION_JUMP);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 4);
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  EXPECT_LT(d[4], 0.2 * kDeg) << "the stop drove the suspect joint toward its reading";
  expect_setpoints_true(h, truth);
}

// From the sinusoid's fastest point (|qd| about 15 deg/s): the brake keeps every joint
// within qd0^2 / (2 stop_brake_decel) + 2 deg (the default's calibration, on the fake's
// physics), and the stop ends SAFE without a stop check firing.
TEST(CoreStop, StopFromSpeedStaysWithinTheBound) {
  Harness h;
  h.arm.physics = true;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(1000);
  jc_runtime_request_stop(h.rt.get());
  const StopStart s0 = snapshot(h);
  double v0 = 0;
  for (unsigned j = 0; j < 6; ++j) v0 = std::max(v0, std::fabs(s0.qd[j]));
  ASSERT_GT(v0, 0.2);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) {
    std::printf("joint %u: qd0 %6.2f deg/s, moved %5.2f deg, bound %5.2f deg\n", j + 1, s0.qd[j] / kDeg,
                d[j] / kDeg, b[j] / kDeg);
    EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  }
}

// The same stop from speed with joint 1's reading creeping 1.2 deg a cycle from the stop
// on: the moving arm still stops within its bounds, joint 1 is named.
TEST(CoreStop, StopFromSpeedWithACreepingReadingStaysWithinTheBound) {
  Harness h;
  h.arm.physics = true;
  believe_every_reading(h.cfg);
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(1000);
  jc_runtime_request_stop(h.rt.get());
  const StopStart s0 = snapshot(h);
  Liar liar{0, [b0 = s0.batch](uint64_t b) { return b >= b0 ? -1.2 * static_cast<double>(b - b0 + 1) : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_TRUE(logged(h.rt.get(), JC_REASON_STOP_OVERRUN, 0));
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

// The supervisor keeps the first fault; a stop check that fails after it is still logged
// (FAULT -> FAULT with its own reason and joint) and kept in rt->stop.
TEST(CoreStop, ALaterStopCheckIsLoggedBehindTheFirstFault) {
  Harness h;
  h.expect(fake::kErrors | fake::kMissing);
  h.arm.physics = true;
  believe_every_reading(h.cfg);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.arm.error_joint = 0;
  h.arm.error_at = h.arm.batches + 5;
  h.cycles(10);
  ASSERT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ACTUATOR_ERROR);
  const uint64_t b_creep = h.arm.batches + 5;
  Liar liar{5, [b_creep](uint64_t b) { return b >= b_creep ? 1.2 * static_cast<double>(b - b_creep + 1) : 0.0; }};
  install(h, truth, &liar);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ACTUATOR_ERROR);
  EXPECT_TRUE(logged(h.rt.get(), JC_REASON_STOP_OVERRUN, 5));
  EXPECT_EQ(h.rt->stop.check_reason, JC_REASON_STOP_OVERRUN);
  EXPECT_EQ(h.rt->stop.check_joint, 5);
  EXPECT_EQ(h.rt->stop.check_failures, 1u);
}

// A velocity above the limit during the stop (the estimate adopts it) is named.
TEST(CoreStop, VelocityAboveTheLimitInTheStopIsNamed) {
  Harness h;
  h.arm.physics = true;
  h.cfg.limits.qd_max_rad_s[3] = 0.5;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  FakeArm* arm = &h.arm;
  const uint64_t b_fast = h.arm.batches + 30;
  h.arm.reply_hook = [arm, b_fast](uint64_t batch, std::vector<rs_msg_t>& replies) {
    (void)arm;
    if (batch < b_fast) return;
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1 || m.src != RS_ADDR_JOINT_FIRST + 3) continue;
      rs_motion_state_t s;
      rs_dec_all_values_1(&m, &s);
      s.velocity_degps = 60.0f;  // above 0.5 rad/s = 28.6 deg/s
      rs_enc_all_values_1(&m, m.src, &s);
    }
  };
  h.cycles(10);
  jc_runtime_request_stop(h.rt.get());
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_STOP_VELOCITY);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 3);
}

// NaN in joint 3's position word from the sinusoid's fastest point on: NONFINITE names
// it, the other joints are still read every cycle (their state in the stop is fresh, not
// the one of the cycle the NaN arrived), and the stop, which cannot brake a joint it has
// no reading of, switches every actuator to position mode once that joint has answered
// NaN for max_consecutive_misses cycles: its own position loop stops it within the bound.
TEST(CoreStop, NanReadingStopsNamedAndTheOtherJointsStayRead) {
  Harness h;
  h.expect(fake::kNonfinite | fake::kMissing);
  h.arm.physics = true;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  std::vector<Truth> truth;
  install(h, truth, nullptr);
  h.cycles(1000);
  const StopStart s0 = snapshot(h);
  const uint64_t b_nan = s0.batch;
  h.arm.reply_hook = [arm = &h.arm, &truth, b_nan](uint64_t batch, std::vector<rs_msg_t>& replies) {
    Truth t{batch, arm->q, arm->qd, {}, arm->tau_applied, arm->mode};
    for (unsigned j = 0; j < 6; ++j) t.act_deg[j] = arm->act_deg(j);
    truth.push_back(t);
    if (batch < b_nan) return;
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1 || m.src != RS_ADDR_JOINT_FIRST + 2) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      s.position_deg = std::numeric_limits<float>::quiet_NaN();
      ASSERT_EQ(rs_enc_all_values_1(&m, m.src, &s), RS_OK);
    }
  };
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONFINITE);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2);
  EXPECT_TRUE(logged(h.rt.get(), JC_REASON_STOP_UNTRUSTED, 2));
  // Joints 4..6 (after the NaN joint in the read order) were still adopted in the stop.
  for (unsigned j = 3; j < 6; ++j)
    EXPECT_GT(h.rt->est.q_sample_cycle[j], h.rt->stop.cycle0 + 2u) << "joint " << j + 1 << " not read in the stop";
  const auto b = bounds_rad(h, s0);
  const auto d = moved_rad(truth, s0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(d[j], b[j]) << "joint " << j + 1;
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

// An actuator that sends an error report may hold by itself (hostsim's does: position
// mode): a torque command's position word would then be a setpoint, from a reading that
// may be what went wrong. The stop sends it 0x203(0) only, never another torque command.
TEST(CoreStop, AJointThatReportedAnErrorGetsNoPositionWord) {
  Harness h;
  h.expect(fake::kErrors | fake::kMissing);
  h.arm.physics = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.error_joint = 2;
  h.arm.error_at = h.arm.batches + 5;
  const uint64_t b_err = h.arm.error_at;
  h.arm.reply_hook = [arm = &h.arm, b_err](uint64_t batch, std::vector<rs_msg_t>&) {
    if (batch == b_err) arm->mode[2] = 0;  // the actuator holds by itself on its error
  };
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ACTUATOR_ERROR);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2);
  size_t after = 0, others = 0;
  for (const Sent14& s : h.arm.sent14) {
    if (s.batch <= b_err) continue;
    if (s.joint == 2) ++after; else ++others;
  }
  EXPECT_EQ(after, 0u) << "a torque command (with its position word) reached the joint after its error report";
  EXPECT_GT(others, 0u) << "the stop did not ramp the other joints";
  EXPECT_GE(h.arm.stop_requests[2], 1) << "the joint was not asked 0x203(0)";
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}
