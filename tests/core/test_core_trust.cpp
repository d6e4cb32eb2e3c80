// The trust check of every reading (runtime_trust.c) against a fake arm whose
// actuators lie: the 0x15 of one joint is decoded, altered and re-encoded in
// FakeArm::reply_hook. Every case ends with a named fault or a documented
// acceptance, never with a false reading in the estimate or in a command.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "harness.hpp"

using fake::Harness;
using fake::kDeg;
using fake::Sent14;

namespace {

// Rewrites the 0x15 of joint j (index) in batches [from, to) with edit(batch, state).
void lie(Harness& h, unsigned j, uint64_t from, uint64_t to,
         std::function<void(uint64_t, rs_motion_state_t&)> edit) {
  h.arm.reply_hook = [j, from, to, edit](uint64_t batch, std::vector<rs_msg_t>& replies) {
    if (batch < from || batch >= to) return;
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1 || m.src != RS_ADDR_JOINT_FIRST + j) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      edit(batch, s);
      ASSERT_EQ(rs_enc_all_values_1(&m, m.src, &s), RS_OK);
    }
  };
}

// The position word sent to joint j in every torque command from batch `from` on stays
// within tol_deg of where the joint really is (the fake's actuator-frame position).
void expect_position_words_true(const Harness& h, unsigned j, uint64_t from, double tol_deg) {
  const double truth = h.arm.act_deg(j);
  for (const Sent14& s : h.arm.sent14) {
    if (s.joint != j || s.batch < from) continue;
    ASSERT_NEAR(static_cast<double>(s.position_deg), truth, tol_deg) << "batch " << s.batch;
  }
}

// Every record from index `from` keeps joint j within tol_rad of q_true.
void expect_records_true(const Harness& h, unsigned j, double q_true, double tol_rad, size_t from = 0) {
  for (size_t i = from; i < h.records.size(); ++i)
    ASSERT_NEAR(h.records[i].q_rad[j], q_true, tol_rad) << "record " << i << " cycle " << h.records[i].cycle;
}

// The cycle of the first transition to FAULT, or 0.
uint64_t fault_cycle(const jc_runtime* rt) {
  const jc_supervisor* sv = jc_runtime_supervisor(rt);
  for (unsigned i = 0; i < sv->n_transitions && i < JC_TRANSITION_LOG_LEN; ++i)
    if (sv->log[i].to == JC_STATE_FAULT) return sv->log[i].cycle;
  return 0;
}

struct LieRun {
  Harness h;
  uint64_t b0 = 0;       // batch of the first lie
  uint64_t c0 = 0;       // cycle before it
  double q_true = 0.0;   // joint j's true DH position
  // The lies are counted (corrupt and missing) where a sample fails a check.
  explicit LieRun(unsigned j, const std::array<double, 6>* robot_deg = nullptr) {
    h.expect(fake::kCorrupt | fake::kMissing);
    if (robot_deg != nullptr) h.arm.set_robot_deg(*robot_deg);
    EXPECT_EQ(h.init(), JC_RT_OK);
    EXPECT_EQ(h.startup(), JC_STEP_READY);
    h.cycles(20);
    b0 = h.arm.batches;
    c0 = h.rt->seq.cycle;
    q_true = h.rt->est.state.q_rad[j];
  }
};

}  // namespace

// +3 deg that stays: the old check allowed 3 x no-load speed x elapsed + 1 deg and adopted
// it after 4 misses. Now the joint is SUSPECT at once, never re-trusted (the offset is
// never explained by the velocity words), and faults POSITION_JUMP within reject_cycles.
TEST(CoreTrust, JumpThatStaysInRunFaultsAndIsNeverAdopted) {
  LieRun r(2);
  lie(r.h, 2, r.b0, ~0ull, [](uint64_t, rs_motion_state_t& s) { s.position_deg += 3.0f; });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_POSITION_JUMP);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 2);
  EXPECT_LE(fault_cycle(r.h.rt.get()), r.c0 + 2 + r.h.cfg.trust.reject_cycles);
  EXPECT_EQ(r.h.rt->est.trust[2], JC_TRUST_REJECTED);
  EXPECT_EQ(jc_runtime_phase(r.h.rt.get()), JC_PHASE_RELEASED);
  expect_records_true(r.h, 2, r.q_true, 1e-4);
  expect_position_words_true(r.h, 2, 0, 1e-3);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(r.h.arm.mode[j], 0) << j;
}

// The same jump in the start-up's gravity phase (validate) and test-torque rounds (abr2019):
// the false position used to go back to the joint as the position word of the torque command.
class CoreTrustStartup : public ::testing::TestWithParam<jc_startup_profile> {};

TEST_P(CoreTrustStartup, JumpBeforeTheSwitchFailsStartupNamed) {
  Harness h;
  h.expect(fake::kCorrupt | fake::kMissing);
  h.cfg.startup_profile = GetParam();
  ASSERT_EQ(h.init(), JC_RT_OK);
  // Batch 5: the sixth torque command of the start-up, well before the switch.
  lie(h, 1, 5, ~0ull, [](uint64_t, rs_motion_state_t& s) { s.position_deg += 3.0f; });
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSITION_JUMP);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 1);
  EXPECT_LE(h.arm.batches, 5u + h.cfg.trust.reject_cycles + 1u);
  expect_position_words_true(h, 1, 0, 1e-3);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

INSTANTIATE_TEST_SUITE_P(Profiles, CoreTrustStartup, ::testing::Values(JC_STARTUP_VALIDATE, JC_STARTUP_ABR2019),
                         [](const ::testing::TestParamInfo<jc_startup_profile>& i) {
                           return i.param == JC_STARTUP_VALIDATE ? std::string("Validate") : std::string("Abr2019");
                         });

// +90 deg: the old check faulted COMM_LOSS after 5 misses and accepted the reading again
// during the stop ramp (its allowance grew with the misses). REJECTED latches: the stop
// never sees it, and the position words stay the true position to the end.
TEST(CoreTrust, HugeJumpIsNotReadoptedDuringTheStop) {
  LieRun r(1);
  lie(r.h, 1, r.b0, ~0ull, [](uint64_t, rs_motion_state_t& s) { s.position_deg += 90.0f; });
  ASSERT_LT(r.h.cycles(5000), 5000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_POSITION_JUMP);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 1);
  EXPECT_EQ(r.h.rt->est.trust[1], JC_TRUST_REJECTED);
  // The stop held joint 2 on its last trusted state and, as the joint kept answering
  // readings it does not trust, switched every actuator to position mode early
  // (STOP_UNTRUSTED, logged behind the first fault) instead of ramping on.
  EXPECT_GT(r.h.records.size(), 20u + r.h.cfg.max_consecutive_misses);
  expect_records_true(r.h, 1, r.q_true, 1e-4);
  expect_position_words_true(r.h, 1, 0, 1e-3);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(r.h.arm.mode[j], 0) << j;
}

// 1.2 deg a cycle with velocity 0: the old 1 deg slack applied per sample, so it passed
// and only the tracking limit stopped it, 17 cycles later. Per sample it is 1.2 deg that
// the velocity words do not explain: POSITION_JUMP, nothing adopted.
TEST(CoreTrust, FastCreepWithZeroVelocityFaults) {
  LieRun r(3);
  const uint64_t b0 = r.b0;
  lie(r.h, 3, b0, ~0ull, [b0](uint64_t b, rs_motion_state_t& s) {
    s.position_deg += static_cast<float>(1.2 * static_cast<double>(b - b0 + 1));
    s.velocity_degps = 0.0f;
  });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_POSITION_JUMP);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 3);
  EXPECT_LE(fault_cycle(r.h.rt.get()), r.c0 + 2 + r.h.cfg.trust.reject_cycles);
  expect_records_true(r.h, 3, r.q_true, 1e-4);
  expect_position_words_true(r.h, 3, 0, 1e-3);
}

// 0.05 deg a cycle with velocity 0 passes every per-sample allowance; the residual
// summed over the window does not: POSITION_DRIFT after window_tol / 0.05 = 10 samples,
// with at most that much of the creep ever in the estimate.
TEST(CoreTrust, SlowCreepWithZeroVelocityFaultsOnTheWindow) {
  LieRun r(4);
  const uint64_t b0 = r.b0;
  lie(r.h, 4, b0, ~0ull, [b0](uint64_t b, rs_motion_state_t& s) {
    s.position_deg += static_cast<float>(0.05 * static_cast<double>(b - b0 + 1));
    s.velocity_degps = 0.0f;
  });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_POSITION_DRIFT);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 4);
  EXPECT_LE(fault_cycle(r.h.rt.get()), r.c0 + 1u + 11u);
  EXPECT_EQ(r.h.rt->est.trust[4], JC_TRUST_REJECTED);
  expect_records_true(r.h, 4, r.q_true, (r.h.cfg.trust.window_tol_deg + 0.05) * kDeg);
  expect_position_words_true(r.h, 4, 0, r.h.cfg.trust.window_tol_deg + 0.05);
}

// A consistent-looking lie: position and velocity agree with each other (the position
// integrates the velocity word) but the velocity steps to 250 deg/s in one cycle while
// the command holds the joint: more than accel_max allows over the cycles within which a
// suspect joint must chain back to its anchor (35,000 deg/s^2 x 4 ms + 10 deg/s = 150).
// VELOCITY_MISMATCH; nothing adopted. (The old check adopted it: 0.5 deg a cycle.)
TEST(CoreTrust, ConsistentLieWithAnImpossibleAccelerationFaults) {
  LieRun r(3);
  const uint64_t b0 = r.b0;
  lie(r.h, 3, b0, ~0ull, [b0](uint64_t b, rs_motion_state_t& s) {
    s.velocity_degps = 250.0f;
    s.position_deg += static_cast<float>(250.0 * 0.002 * static_cast<double>(b - b0 + 1));
  });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_VELOCITY_MISMATCH);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 3);
  expect_records_true(r.h, 3, r.q_true, 1e-4);
  expect_position_words_true(r.h, 3, 0, 1e-3);
}

// What the estimator cannot catch (docs/firmware-core.md): a lie that accelerates within
// accel_max with position and velocity consistent, and a torque word that agrees with the
// command. The estimator adopts it; the velocity and tracking limits end RUN with their own
// named fault before the false motion reaches 10 deg (the documented acceptance).
TEST(CoreTrust, ConsistentLieWithinTheAccelerationBoundEndsInALimitFault) {
  LieRun r(3);
  const uint64_t b0 = r.b0;
  lie(r.h, 3, b0, ~0ull, [b0](uint64_t b, rs_motion_state_t& s) {
    const double t = 0.002 * static_cast<double>(b - b0 + 1);
    const double a = 2000.0;  // deg/s^2, far inside accel_max
    s.velocity_degps = static_cast<float>(a * t);
    s.position_deg += static_cast<float>(0.5 * a * t * t);
  });
  r.h.cycles(2000);
  const jc_reason f = jc_runtime_fault(r.h.rt.get());
  EXPECT_TRUE(f == JC_REASON_VELOCITY_LIMIT || f == JC_REASON_TRACKING_LIMIT) << jc_reason_name(f);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 3);
  const uint64_t cf = fault_cycle(r.h.rt.get());
  ASSERT_GT(cf, 0u);
  for (const jc_cycle_record& rec : r.h.records) {
    if (rec.cycle > cf) break;
    ASSERT_LT(std::fabs(rec.q_rad[3] - r.q_true), 10.0 * kDeg) << rec.cycle;
  }
}

// The torque word off the command by 8 Nm (a stuck or offset torque sensor) in torque
// mode: outside the band for torque_cycles in a row, TORQUE_MISMATCH.
TEST(CoreTrust, TorqueWordOffTheCommandFaults) {
  LieRun r(1);
  lie(r.h, 1, r.b0, ~0ull, [](uint64_t, rs_motion_state_t& s) { s.torque_Nm += 8.0f; });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_TORQUE_MISMATCH);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 1);
  EXPECT_LE(fault_cycle(r.h.rt.get()), r.c0 + 1u + r.h.cfg.trust.torque_cycles);
}

// A torque word stuck at 0 Nm on a joint that holds several Nm: the same fault. (Stuck at
// the value the command keeps is not visible until the command moves away from it by more
// than the band: the documented acceptance.)
TEST(CoreTrust, TorqueWordStuckAtZeroFaults) {
  const std::array<double, 6> stretched{{180, 250, 180, 0, 180, 0}};  // the shoulder holds the arm
  LieRun r(1, &stretched);
  const double tau_hold = r.h.rt->ctl.tau_cmd_Nm[1];
  const double tol = r.h.cfg.trust.torque_tol_Nm + r.h.cfg.trust.torque_tol_peak_frac * 30.5;
  ASSERT_GT(std::fabs(tau_hold), tol) << "the pose must load joint 2";
  lie(r.h, 1, r.b0, ~0ull, [](uint64_t, rs_motion_state_t& s) { s.torque_Nm = 0.0f; });
  r.h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(r.h.rt.get()), JC_REASON_TORQUE_MISMATCH);
  EXPECT_EQ(jc_runtime_fault_joint(r.h.rt.get()), 1);
}

// One corrupt sample (+1 deg, within the old check's 1 deg slack, so it used to be
// adopted), then good ones: SUSPECT, then TRUSTED again after retrust_samples; no fault,
// and the estimate never showed the corrupt value.
TEST(CoreTrust, SingleCorruptSampleIsSuspectThenTrustedAgain) {
  LieRun r(5);
  lie(r.h, 5, r.b0, r.b0 + 1, [](uint64_t, rs_motion_state_t& s) { s.position_deg += 1.0f; });
  std::vector<jc_trust> seen;
  for (int i = 0; i < 10; ++i) {
    r.h.cycles(1);
    seen.push_back(r.h.rt->est.trust[5]);
  }
  r.h.cycles(200);
  EXPECT_EQ(jc_runtime_state(r.h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(r.h.rt.get()));
  // The reply to batch b0 is collected one cycle later: seen[1] is its cycle.
  EXPECT_EQ(seen[0], JC_TRUST_TRUSTED);
  for (unsigned i = 1; i <= r.h.cfg.trust.retrust_samples; ++i) EXPECT_EQ(seen[i], JC_TRUST_SUSPECT) << i;
  EXPECT_EQ(seen[1 + r.h.cfg.trust.retrust_samples], JC_TRUST_TRUSTED);
  EXPECT_EQ(r.h.rt->est.trust[5], JC_TRUST_TRUSTED);
  EXPECT_EQ(jc_runtime_counters(r.h.rt.get(), 5)->corrupt, 1u);
  expect_records_true(r.h, 5, r.q_true, 1e-4);
  expect_position_words_true(r.h, 5, 0, 1e-3);
}

// A single corrupt velocity word (+150 deg/s, below the physical gate) the same way.
TEST(CoreTrust, SingleCorruptVelocityIsSuspectThenTrustedAgain) {
  LieRun r(0);
  lie(r.h, 0, r.b0, r.b0 + 1, [](uint64_t, rs_motion_state_t& s) { s.velocity_degps += 150.0f; });
  r.h.cycles(200);
  EXPECT_EQ(jc_runtime_state(r.h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(r.h.rt.get()));
  EXPECT_EQ(r.h.rt->est.trust[0], JC_TRUST_TRUSTED);
  EXPECT_EQ(jc_runtime_counters(r.h.rt.get(), 0)->corrupt, 1u);
  for (const jc_cycle_record& rec : r.h.records) ASSERT_LT(std::fabs(rec.qd_rad_s[0]), 1e-6);
}

// No false alarm: the arm moving (physics, the sinusoid) with hostsim-like sensors:
// torque noise 0.1 Nm (1 sigma), a bias of 0.3 Nm, a velocity word with 1 deg/s noise,
// through start-up, 8 s of RUN and the controlled stop.
TEST(CoreTrust, NoisySensorsOnAMovingArmRaiseNothing) {
  Harness h;
  h.arm.physics = true;
  std::snprintf(h.cfg.trajectory, sizeof h.cfg.trajectory, "%s", "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  h.arm.reply_hook = [&rng, &n01](uint64_t, std::vector<rs_msg_t>& replies) {
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      s.torque_Nm += static_cast<float>(0.3 + 0.1 * n01(rng));
      s.velocity_degps += static_cast<float>(1.0 * n01(rng));
      ASSERT_EQ(rs_enc_all_values_1(&m, m.src, &s), RS_OK);
    }
  };
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  ASSERT_LT(h.cycles(6000, 4000), 6000);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.rt->est.trust[j], JC_TRUST_TRUSTED) << j;
}

// A stuck encoder as hostsim models it: the position word frozen and the velocity word 0,
// "at rest", while the joint really follows the sinusoid (consistent with itself, and with
// a torque friction could be holding). Nothing but the moving reference can tell it: the
// word does not change by a single count while joint 5's reference moves 1 deg, so
// POSITION_FROZEN names it, before the reading lies by much more than that.
TEST(CoreTrust, StuckEncoderWhileTheReferenceMovesFaultsFrozen) {
  Harness h;
  h.expect(fake::kMissing | fake::kCorrupt);  // a rejected joint's replies count as corrupt
  h.arm.physics = true;
  std::snprintf(h.cfg.trajectory, sizeof h.cfg.trajectory, "%s", "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(500);
  const uint64_t b0 = h.arm.batches;
  const double q0_true = h.arm.q[4];
  float frozen = 0.0f;
  bool have = false;
  double lie_deg = 0.0;
  fake::FakeArm* arm = &h.arm;
  h.arm.reply_hook = [&, arm](uint64_t batch, std::vector<rs_msg_t>& replies) {
    if (batch < b0) return;
    for (rs_msg_t& m : replies) {
      if (m.cmd != RS_CMD_SEND_ALL_VALUES_1 || m.src != RS_ADDR_JOINT_FIRST + 4) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      if (!have) frozen = s.position_deg, have = true;
      lie_deg = std::max(lie_deg, std::fabs(arm->q[4] - q0_true) / fake::kDeg);
      s.position_deg = frozen;
      s.velocity_degps = 0.0f;
      ASSERT_EQ(rs_enc_all_values_1(&m, m.src, &s), RS_OK);
    }
  };
  ASSERT_LT(h.cycles(4000), 4000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSITION_FROZEN);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 4);
  EXPECT_LT(lie_deg, 3.0) << "the reading lied by that much before the fault";
}

// A joint at rest under the hold trajectory keeps its encoder count for seconds: no fault.
TEST(CoreTrust, EncoderAtRestUnderHoldIsNoFrozenFault) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  ASSERT_EQ(h.cycles(3000), 3000);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(h.rt.get()));
}

// The [trust] keys are validated: re-trust must fit before rejection.
TEST(CoreTrust, ConfigRejectsRetrustSlowerThanRejection) {
  Harness h;
  h.cfg.trust.retrust_samples = h.cfg.trust.reject_cycles;
  EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG);
  EXPECT_NE(std::string(h.rt->config_error).find("trust.retrust_samples"), std::string::npos) << h.rt->config_error;
  Harness k;
  k.cfg.trust.accel_max_deg_s2 = 0.0;
  EXPECT_EQ(k.init(), JC_RT_ERR_CONFIG);
}
