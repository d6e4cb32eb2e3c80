// Runtime against the in-process fake arm: start-up, cycle tagging, the
// communication rules, faults and the controlled stop, and the final limit
// check seen from the bytes on the bus.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <limits>
#include <random>
#include <string>

#include "harness.hpp"

using fake::FakeArm;
using fake::Harness;
using fake::Sent14;

namespace {

uint8_t joint_of(const jc_runtime* rt) { return jc_runtime_fault_joint(rt); }

// Every 0x14 the fake received obeys the configured torque magnitude and rate
// limits (decoded from the bytes; actuator frame -> DH through the fake's own
// conventions).
void expect_all_commands_within_limits(const Harness& h) {
  std::array<double, 6> prev{};
  std::array<bool, 6> have{};
  for (const Sent14& s : h.arm.sent14) {
    ASSERT_TRUE(std::isfinite(s.torque_Nm)) << "batch " << s.batch;
    ASSERT_TRUE(std::isfinite(s.position_deg)) << "batch " << s.batch;
    const double tau = h.arm.tau_dh_from_act(s.joint, static_cast<double>(s.torque_Nm));
    const double tmax = h.cfg.limits.tau_max_Nm[s.joint];
    const double rate = h.cfg.limits.tau_rate_Nm_per_cycle[s.joint];
    // float32 on the wire: allow its rounding.
    ASSERT_LE(std::fabs(tau), tmax * (1 + 1e-6)) << "joint " << s.joint << " batch " << s.batch;
    if (have[s.joint]) {
      ASSERT_LE(std::fabs(tau - prev[s.joint]), rate * (1 + 1e-5) + 1e-5)
          << "joint " << s.joint << " batch " << s.batch;
    } else {
      // From zero at the start of the gravity phase.
      ASSERT_LE(std::fabs(tau), rate * (1 + 1e-5) + 1e-5);
    }
    prev[s.joint] = tau;
    have[s.joint] = true;
  }
}

int count_stop_requests(const FakeArm& a, unsigned j) { return a.stop_requests[j]; }

// Replies in one joint's set of the bare plan: 0x200 has one (0x15), 0x14 replies_per_cmd.
unsigned replies_per_set(const jc_config& c) {
  return c.plan_command == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES ? c.replies_per_cmd : 1u;
}

}  // namespace

TEST(CoreRuntime, StartupSucceedsAndEntersTorqueMode) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_INIT);
  EXPECT_TRUE(h.arm.received.empty()) << "init must not send anything";
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(h.arm.mode[j], 1);
    EXPECT_EQ(h.arm.torque_requests[j], 1);
  }
  // Gravity phase: at least gravity_cycles batches of 0x14 before 0x201, and
  // the last one carried g(q) (the fake's own gravity of the pose).
  EXPECT_GE(h.arm.batches, h.cfg.gravity_cycles);
  double g[6];
  jcm_d_model_t m;
  jcm_d_data_t d;
  jcm_d_dbl_init(&m, nullptr);
  jcm_d_data_reset(&d);
  jcm_d_dbl_gravity(&m, &d, h.arm.q.data(), g);
  for (const Sent14& s : h.arm.sent14) {
    if (s.batch + 1 != h.arm.batches) continue;
    EXPECT_NEAR(h.arm.tau_dh_from_act(s.joint, s.torque_Nm), g[s.joint], 1e-4) << s.joint;
  }
  // Transition log: INIT->DISCOVERY->POSITION_HOLD->TORQUE_ENTRY->RUNNING.
  const jc_supervisor* sv = jc_runtime_supervisor(h.rt.get());
  ASSERT_EQ(sv->n_transitions, 4u);
  jc_transition t;
  const jc_state want[4] = {JC_STATE_DISCOVERY, JC_STATE_POSITION_HOLD, JC_STATE_TORQUE_ENTRY, JC_STATE_RUNNING};
  for (uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(jc_supervisor_transition(sv, i, &t));
    EXPECT_EQ(t.to, want[i]);
  }
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
}

TEST(CoreRuntime, StartupFailsDiscoveryNamingTheSilentActuator) {
  Harness h;
  h.expect(fake::kMissing);
  h.arm.silent_joint = 3;
  h.arm.silent_in_startup = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_DISCOVERY_TIMEOUT);
  EXPECT_EQ(joint_of(h.rt.get()), 3);
  // Nothing was in torque mode: released at once, no stop traffic.
  jc_cycle_record r;
  EXPECT_EQ(jc_runtime_cycle(h.rt.get(), &r), JC_STEP_DONE);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.torque_requests[j], 0);
}

TEST(CoreRuntime, StartupStepsAreInTheFlightRecorder) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.arm.refuse_validation_joint = 4;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  const jc_recorder* r = jc_runtime_recorder(h.rt.get());
  ASSERT_GE(jc_recorder_count(r), h.cfg.gravity_cycles);
  const jc_cycle_record* last = jc_runtime_last_record(h.rt.get());
  EXPECT_EQ(last->state, JC_STATE_FAULT);
  EXPECT_EQ(last->fault, JC_REASON_VALIDATION_REFUSED);
  EXPECT_EQ(jc_recorder_at(r, jc_recorder_count(r) - 1)->cycle, last->cycle);
  bool entry_seen = false;
  for (size_t i = 0; i < jc_recorder_count(r); ++i) entry_seen |= jc_recorder_at(r, i)->state == JC_STATE_TORQUE_ENTRY;
  EXPECT_TRUE(entry_seen);
}

TEST(CoreRuntime, StartupFailsPoseOutsideSoftLimits) {
  Harness h;
  double lo[6] = {-1e3, 190, -1e3, -1e3, -1e3, -1e3}, hi[6] = {1e3, 200, 1e3, 1e3, 1e3, 1e3};
  ASSERT_EQ(jc_config_set_position_limits_robot_deg(&h.cfg, lo, hi), JC_RT_OK);
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSE_LIMIT);
  EXPECT_EQ(joint_of(h.rt.get()), 1);
}

TEST(CoreRuntime, StartupFailsPoseMismatch) {
  Harness h;
  h.cfg.check_start_pose = true;
  const double pose[6] = {180, 180, 180, 0, 180, 20};  // joint 6 is at 0, not 20
  for (unsigned j = 0; j < 6; ++j) h.cfg.start_pose_robot_deg[j] = pose[j];
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_POSE_MISMATCH);
  EXPECT_EQ(joint_of(h.rt.get()), 5);
}

TEST(CoreRuntime, StartupPoseCheckPassesAtThePose) {
  Harness h;
  h.cfg.check_start_pose = true;
  const double pose[6] = {181, 179, 180, 0, 180, 1};
  for (unsigned j = 0; j < 6; ++j) h.cfg.start_pose_robot_deg[j] = pose[j];
  h.cfg.gravity_check_tol_Nm = 0.5;  // the fake reports g(q) in position mode
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
}

TEST(CoreRuntime, StartupFailsGravityMismatch) {
  Harness h;
  h.arm.torque_meas_sign[1] = -1;  // the fake flips joint 2's reading ...
  ASSERT_EQ(h.init(), JC_RT_OK);   // ... and the config is told so (consistent) ...
  h.rt->jmap.tau_meas_scale[1] = -h.rt->jmap.tau_meas_scale[1];  // ... then broken on purpose
  h.rt->cfg.gravity_check_tol_Nm = 0.5;
  h.arm.set_robot_deg({{180, 230, 180, 0, 180, 0}});  // bent: g2 far from 0
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_GRAVITY_MISMATCH);
  EXPECT_EQ(joint_of(h.rt.get()), 1);
}

TEST(CoreRuntime, StartupFailsSafetyConfigNotAcknowledged) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.expect(fake::kMissing);
  h.arm.no_ack_joint = 2;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SAFETY_CONFIG_TIMEOUT);
  EXPECT_EQ(joint_of(h.rt.get()), 2);
}

TEST(CoreRuntime, StartupFailsInactivityConfigNotAcknowledged) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.expect(fake::kMissing);
  h.cfg.torque_inactivity_ms = 501.0f;
  ASSERT_EQ(h.init(), JC_RT_OK);
  // The fake acknowledges 0x208 and 0x214 alike; make it ignore both for joint 4
  // only after 0x208 went through.
  ASSERT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_BUSY);  // discovery
  ASSERT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_BUSY);  // pose
  ASSERT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_BUSY);  // 0x208
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_INACTIVITY_CONFIG);
  h.arm.no_ack_joint = 4;
  EXPECT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_INACTIVITY_CONFIG_TIMEOUT);
  EXPECT_EQ(joint_of(h.rt.get()), 4);
  // 0x214 carried the configured inactivity time.
  bool seen = false;
  for (const rs_msg_t& m : h.arm.received) {
    if (m.cmd != RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1) continue;
    rs_torque_params1_t p;
    ASSERT_EQ(rs_dec_torque_params1(&m, &p), RS_OK);
    EXPECT_FLOAT_EQ(p.inactivity_time_ms, 501.0f);
    seen = true;
  }
  EXPECT_TRUE(seen);
}

TEST(CoreRuntime, StartupFailsValidationRefused) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.arm.refuse_validation_joint = 0;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_VALIDATION_REFUSED);
  EXPECT_EQ(joint_of(h.rt.get()), 0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.torque_requests[j], 0);
}

TEST(CoreRuntime, StartupFailsValidationTimeout) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.expect(fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  jc_step r = JC_STEP_BUSY;
  while (r == JC_STEP_BUSY && jc_runtime_phase(h.rt.get()) != JC_PHASE_VALIDATE) {
    h.pace();
    r = jc_runtime_step_startup(h.rt.get());
  }
  ASSERT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_VALIDATE);
  h.arm.silent_joint = 5;
  h.arm.silent_in_startup = true;
  EXPECT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_VALIDATION_TIMEOUT);
  EXPECT_EQ(joint_of(h.rt.get()), 5);
}

TEST(CoreRuntime, StartupSwitchRefusedStopsTheOthers) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.arm.refuse_switch_joint = 2;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SWITCH_REFUSED);
  EXPECT_EQ(joint_of(h.rt.get()), 2);
  // Five actuators are in torque mode now: the stop sequence brings them back.
  // Joint 2 answered 0 (it stays in position mode): the stop does not ask it.
  ASSERT_TRUE(h.finish());
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(h.arm.mode[j], 0) << j;
    if (j == 2) {
      EXPECT_EQ(count_stop_requests(h.arm, j), 0) << j;
    } else {
      EXPECT_GE(count_stop_requests(h.arm, j), 1) << j;
    }
  }
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, StartupFailsSwitchTimeout) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.expect(fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  jc_step r = JC_STEP_BUSY;
  while (r == JC_STEP_BUSY && jc_runtime_phase(h.rt.get()) != JC_PHASE_SWITCH_TORQUE) {
    h.pace();
    r = jc_runtime_step_startup(h.rt.get());
  }
  h.arm.silent_joint = 1;
  h.arm.silent_in_startup = true;
  // The others are fed while the answer is due; it is asked switch_attempts times.
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SWITCH_TIMEOUT);
  EXPECT_EQ(joint_of(h.rt.get()), 1);
  EXPECT_EQ(h.arm.torque_requests[1], static_cast<int>(h.cfg.switch_attempts));
  ASSERT_TRUE(h.finish());
  // The silent one was still asked (it may be in torque mode); the others confirmed.
  for (unsigned j = 0; j < 6; ++j) EXPECT_GE(h.arm.stop_requests[j], 1) << j;
  for (unsigned j = 0; j < 6; ++j)
    if (j != 1) {
      EXPECT_EQ(h.arm.mode[j], 0) << j;
    }
}

TEST(CoreRuntime, StartupFailsGravityPhaseMisses) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.expect(fake::kMissing);
  h.arm.silent_joint = 4;
  h.arm.silent_from = 0;  // answers discovery and handshakes? no: silent from batch 0 on
  ASSERT_EQ(h.init(), JC_RT_OK);
  // silent_from = 0 with silent_in_startup = false: the joint stops answering
  // everything once the first 0x14 batch is counted, i.e. during the gravity phase.
  h.arm.silent_from = 1;
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_GRAVITY_PHASE_MISS);
  EXPECT_EQ(joint_of(h.rt.get()), 4);
}

TEST(CoreRuntime, InitRejectsBadConfigAndSendsNothing) {
  struct Case {
    const char* what;
    void (*mutate)(jc_config*);
  };
  const Case cases[] = {
      {"replies_per_cmd", [](jc_config* c) { c->replies_per_cmd = 4; }},
      {"limits.tau_max_Nm", [](jc_config* c) { c->limits.tau_max_Nm[0] = 31.0; }},
      {"limits.tau_max_Nm", [](jc_config* c) { c->limits.tau_max_Nm[4] = std::nan(""); }},
      {"limits.tau_rate_Nm_per_cycle", [](jc_config* c) { c->limits.tau_rate_Nm_per_cycle[2] = 0.0; }},
      {"controller", [](jc_config* c) { std::strcpy(c->controller, "nope"); }},
      {"trajectory", [](jc_config* c) { std::strcpy(c->trajectory, "zigzag"); }},
      {"gains.kp", [](jc_config* c) { c->gains.kp_1_s2[3] = -1.0; }},
      {"joint_map", [](jc_config* c) { c->joint_map.sign[2] = 0; }},
      {"max_consecutive_misses", [](jc_config* c) { c->max_consecutive_misses = 0; }},
      {"stale_repeat_limit", [](jc_config* c) { c->stale_repeat_limit = 1001; }},
      {"torque_safety_max_Nm", [](jc_config* c) { c->torque_safety_max_Nm[1] = 10.0f; }},
      {"mode_status_word_0x17", [](jc_config* c) { c->mode_status_word_0x17 = 4; }},
      {"payload", [](jc_config* c) { c->payload.mass_kg = 100.0; }},
  };
  for (const Case& k : cases) {
    Harness h;
    k.mutate(&h.cfg);
    jc_bus b = h.arm.bus();
    jc_clock c = h.arm.clock();
    EXPECT_EQ(jc_runtime_init(h.rt.get(), &h.cfg, &b, &c), JC_RT_ERR_CONFIG) << k.what;
    EXPECT_NE(std::string(h.rt->config_error).find(k.what), std::string::npos)
        << k.what << " vs " << h.rt->config_error;
    EXPECT_EQ(h.arm.writes, 0u);
  }
}

TEST(CoreRuntime, RequestStopRampsToGravityThenPositionMode) {
  Harness h;
  h.arm.physics = true;
  h.cfg.stop_ramp_ns = 100000000;  // 50 cycles
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  int n = h.cycles(1000, 100);
  EXPECT_LT(n, 1000);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(h.arm.mode[j], 0);
    EXPECT_EQ(h.arm.stop_requests[j], 1);
  }
  // The ramp lasted ~50 cycles and ended at g(q).
  EXPECT_GE(n, 100 + 50);
  EXPECT_LE(n, 100 + 50 + 5);
  const jc_cycle_record& last = h.records[static_cast<size_t>(n) - 2];
  double g[6];
  jc_model_gravity(&h.rt->model, &h.rt->mdata, last.q_rad, g);
  for (unsigned j = 0; j < 6; ++j) EXPECT_NEAR(last.tau_cmd_Nm[j], g[j], 0.05) << j;
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, LateReplyFromThePreviousCycleIsNeverUsed) {
  // Joint 2's replies to batch 100 arrive 2.5 ms late (after the collection
  // deadline, inside the next window, ahead of the fresh set queued behind them)
  // carrying a +30 deg position; they must never appear in the state. Two
  // differing copies of each type in that window: neither is used (tagging
  // rule 3), so the joint misses two cycles, one conflict, nothing late.
  Harness h;
  h.expect(fake::kMissing | fake::kConflicts);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.delay_joint = 2;
  h.arm.delay_at = h.arm.batches + 20;
  h.arm.delay_ns = 2500000;
  const double q_true = h.rt->est.state.q_rad[2];
  h.cycles(100);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  const jc_act_counters* c = jc_runtime_counters(h.rt.get(), 2);
  EXPECT_EQ(c->missing, 2u);
  EXPECT_EQ(c->conflicts, 1u);
  EXPECT_EQ(c->late, 0u);
  for (const jc_cycle_record& r : h.records) ASSERT_NEAR(r.q_rad[2], q_true, 1e-3) << r.cycle;
}

TEST(CoreRuntime, StaleReplyLandingAfterTheNextWriteMakesThatWindowMissing) {
  // The race the drain cannot see: joint 0's replies to one batch land 50 us
  // after the next write, just before that write's own replies. Both sets are
  // in the same window and nothing says which is the fresher: neither is used,
  // the joint misses that cycle too (two in all), and the run goes on.
  Harness h;
  h.expect(fake::kMissing | fake::kConflicts);
  h.arm.latency_ns = 300000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.delay_joint = 0;
  h.arm.delay_at = h.arm.batches + 10;
  h.arm.delay_ns = 2000000 + 50000 - 300000;
  const double q_true = h.rt->est.state.q_rad[0];
  h.cycles(50);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 0)->late, 0u);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 0)->conflicts, 1u);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 0)->missing, 2u);
  for (const jc_cycle_record& r : h.records) ASSERT_NEAR(r.q_rad[0], q_true, 1e-3) << r.cycle;
}

TEST(CoreRuntime, ReorderedRepliesAreMatchedBySource) {
  Harness h;
  h.arm.reorder = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(200);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(jc_runtime_counters(h.rt.get(), j)->missing, 0u);
    EXPECT_EQ(jc_runtime_counters(h.rt.get(), j)->corrupt, 0u);
  }
}

TEST(CoreRuntime, OneMissingReplyReusesTheLastCommand) {
  Harness h;
  h.expect(fake::kMissing);
  h.arm.physics = true;
  h.cfg.trajectory[0] = '\0';
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches;
  h.arm.drop_joint = 3;
  h.arm.drop_batches = {b0 + 50};
  h.cycles(100);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 3)->missing, 1u);
  // The cycle that collected batch b0+50 sends batch b0+51: joint 3's torque in
  // it equals that of batch b0+50, while the sinusoid moves the others.
  float t50 = NAN, t51 = NAN, o50 = NAN, o51 = NAN;
  for (const Sent14& s : h.arm.sent14) {
    if (s.joint == 3 && s.batch == b0 + 50) t50 = s.torque_Nm;
    if (s.joint == 3 && s.batch == b0 + 51) t51 = s.torque_Nm;
    if (s.joint == 1 && s.batch == b0 + 50) o50 = s.torque_Nm;
    if (s.joint == 1 && s.batch == b0 + 51) o51 = s.torque_Nm;
  }
  EXPECT_EQ(t50, t51);
  EXPECT_NE(o50, o51);
  // And the stale mask said so.
  bool stale_seen = false;
  for (const jc_cycle_record& r : h.records) stale_seen |= (r.stale_mask == (1u << 3));
  EXPECT_TRUE(stale_seen);
}

TEST(CoreRuntime, NConsecutiveMissesStopTheArm) {
  Harness h;
  h.expect(fake::kMissing);
  h.cfg.max_consecutive_misses = 4;
  h.cfg.stop_ramp_ns = 20000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches;
  h.arm.silent_joint = 5;
  h.arm.silent_from = b0 + 30;
  h.cycles(400);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_COMM_LOSS);
  EXPECT_EQ(joint_of(h.rt.get()), 5);
  // The fault fired on the 4th consecutive miss: find its cycle in the log.
  const jc_supervisor* sv = jc_runtime_supervisor(h.rt.get());
  jc_transition t{};
  bool found = false;
  for (uint32_t i = 0; i < sv->n_transitions; ++i) {
    ASSERT_TRUE(jc_supervisor_transition(sv, i, &t));
    if (t.to == JC_STATE_FAULT && t.reason == JC_REASON_COMM_LOSS) {
      found = true;
      break;
    }
  }
  ASSERT_TRUE(found);
  // Cycle i (from 0) sends batch b0+i and collects b0+i-1: batch b0+30 is the
  // first miss, seen in cycle 31; the 4th consecutive miss in cycle 34.
  uint64_t fault_cycle = t.cycle;
  uint64_t first_run_cycle = h.records.front().cycle;
  EXPECT_EQ(fault_cycle - first_run_cycle, 34u);
  // The others were returned to position mode; the silent one was still asked.
  for (unsigned j = 0; j < 5; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  EXPECT_GE(h.arm.stop_requests[5], 1);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, NanMeasurementFaultsAndStops) {
  Harness h;
  h.expect(fake::kNonfinite);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.nan_joint = 2;
  h.arm.nan_at = h.arm.batches + 10;
  h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONFINITE);
  EXPECT_EQ(joint_of(h.rt.get()), 2);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  expect_all_commands_within_limits(h);
  for (const jc_cycle_record& r : h.records)
    for (unsigned j = 0; j < 6; ++j) ASSERT_TRUE(std::isfinite(r.tau_cmd_Nm[j]));
}

TEST(CoreRuntime, ErrorReportFaultsAndSendsTheStopSequence) {
  Harness h;
  h.expect(fake::kErrors | fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.error_joint = 4;
  h.arm.error_at = h.arm.batches + 10;
  h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ACTUATOR_ERROR);
  EXPECT_EQ(joint_of(h.rt.get()), 4);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 4)->errors, 1u);
  EXPECT_EQ(h.rt->bm.error_type[4], 0u + RS_ERROR_VELOCITY);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(h.arm.stop_requests[j], 1) << j;
    EXPECT_EQ(h.arm.mode[j], 0) << j;
  }
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, ModeFallbackFaultsAndStops) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.fallback_joint = 0;
  h.arm.fallback_at = h.arm.batches + 10;
  h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_MODE_FALLBACK);
  EXPECT_EQ(joint_of(h.rt.get()), 0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

TEST(CoreRuntime, SilentModeFallbackSeenInThe0x17Status) {
  Harness h;
  h.cfg.plan_command = RS_CMD_GET_POSITION_COMMAND_ALL_VALUES;  // the bare 0x200 plan has no 0x17
  h.cfg.mode_status_word_0x17 = 3;
  h.cfg.mode_status_torque_bit = 0;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(20);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  h.arm.fallback_joint = 4;
  h.arm.fallback_204 = false;
  h.arm.fallback_at = h.arm.batches + 5;
  h.cycles(2000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_MODE_FALLBACK);
  EXPECT_EQ(joint_of(h.rt.get()), 4);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
}

TEST(CoreRuntime, SilentModeFallbackUnseenWithoutTheStatusOption) {
  // Without the (unverified) 0x17 status the runtime cannot see a silent
  // fallback; this pins that the option is what detects it.
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.fallback_joint = 4;
  h.arm.fallback_204 = false;
  h.arm.fallback_at = h.arm.batches + 5;
  h.cycles(100);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
}

TEST(CoreRuntime, StopCompletesWhenOneActuatorNeverConfirms) {
  Harness h;
  h.expect(fake::kMissing);
  h.cfg.stop_ramp_ns = 10000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.ignore_stop_joint = 3;
  h.cycles(500, 10);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_STOP_INCOMPLETE);
  EXPECT_EQ(joint_of(h.rt.get()), 3);
  EXPECT_EQ(h.arm.stop_requests[3], static_cast<int>(h.cfg.stop_switch_attempts));
  for (unsigned j = 0; j < 6; ++j)
    if (j != 3) {
      EXPECT_EQ(h.arm.mode[j], 0) << j;
    }
}

TEST(CoreRuntime, CorruptBytesAreCountedAndTolerated) {
  Harness h;
  h.expect(fake::kCorruptBytes | fake::kMissing);
  h.cfg.framing = RS_FRAMING_FRAMED;
  h.cfg.max_consecutive_misses = 20;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.corrupt_byte_rate = 1e-3;  // ~0.45 corrupted bytes per cycle (18 x 25 bytes)
  h.cycles(2000);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_GT(jc_bm_corrupt_bytes(jc_runtime_bus(h.rt.get())), 0u);
  EXPECT_GT(h.rt->bm.rx.stats.crc_failures, 0u);
  uint32_t missing = 0;
  for (unsigned j = 0; j < 6; ++j) missing += jc_runtime_counters(h.rt.get(), j)->missing;
  EXPECT_GT(missing, 0u);
  expect_all_commands_within_limits(h);
}

// A controller that emits garbage: NaN, inf, huge, random; installed through
// the public ops pointer (the registry is const).
namespace {
struct GarbageState {
  std::mt19937_64 rng{7};
  uint64_t calls = 0;
};
GarbageState g_garbage;  // test-only state for the C callback
jc_ctrl_status garbage_init(jc_controller*) { return JC_CTRL_OK; }
void garbage_reset(jc_controller*, const jc_joint_state*) {}
jc_ctrl_status garbage_step(jc_controller*, const jc_ctrl_model*, const jc_joint_state*, const jc_reference*,
                            double tau[6]) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < 6; ++j) {
    switch (g_garbage.rng() % 6) {
      case 0: tau[j] = 1e300 * u(g_garbage.rng); break;
      case 1: tau[j] = u(g_garbage.rng) > 0 ? INFINITY : -INFINITY; break;
      case 2: tau[j] = 40.0 * u(g_garbage.rng); break;
      case 3: tau[j] = 1e-320; break;
      default: tau[j] = 5.0 * u(g_garbage.rng); break;
    }
  }
  g_garbage.calls++;
  return JC_CTRL_OK;
}
const jc_controller_ops k_garbage = {"garbage", garbage_init, garbage_reset, garbage_step};
}  // namespace

TEST(CoreRuntime, LimitFunctionHoldsAgainstGarbageUpstreamTorques) {
  // Lower configured limits so clamping is exercised; a NaN/inf faults, so
  // runs restart many times with different seeds and garbage mixes.
  int faults = 0;
  for (int run = 0; run < 40; ++run) {
    Harness h;
    h.expect(fake::kCorrupt | fake::kMissing);
    h.arm.physics = true;
    for (unsigned j = 0; j < 6; ++j) {
      h.cfg.limits.tau_max_Nm[j] = j < 3 ? 12.0 : 3.6;  // nominal torques
      h.cfg.limits.tau_rate_Nm_per_cycle[j] = 0.2;
      h.cfg.limits.track_err_max_rad[j] = 100.0;
      h.cfg.limits.qd_max_rad_s[j] = 100.0;
    }
    ASSERT_EQ(h.init(), JC_RT_OK);
    ASSERT_EQ(h.startup(), JC_STEP_READY);
    h.rt->ctl.ctrl.ops = &k_garbage;
    g_garbage.rng.seed(static_cast<uint64_t>(run));
    h.cycles(300);
    if (jc_runtime_fault(h.rt.get()) == JC_REASON_NONFINITE) faults++;
    expect_all_commands_within_limits(h);
  }
  EXPECT_GT(faults, 30);  // almost every run meets a NaN/inf and faults ...
  EXPECT_GT(g_garbage.calls, 40u);  // ... after the controller actually ran
}

TEST(CoreRuntime, FlightRecorderHoldsTheLastCyclesOnAFault) {
  Harness h;
  h.expect(fake::kErrors | fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.error_joint = 1;
  h.arm.error_at = h.arm.batches + 400;
  h.cycles(3000);
  const jc_recorder* r = jc_runtime_recorder(h.rt.get());
  ASSERT_EQ(jc_recorder_count(r), JC_RECORDER_LEN);
  uint64_t prev = 0;
  for (size_t i = 0; i < jc_recorder_count(r); ++i) {
    const jc_cycle_record* c = jc_recorder_at(r, i);
    ASSERT_NE(c, nullptr);
    if (i > 0) {
      ASSERT_EQ(c->cycle, prev + 1);
    }
    prev = c->cycle;
  }
  EXPECT_EQ(jc_recorder_at(r, JC_RECORDER_LEN - 1)->cycle, h.rt->seq.cycle);
  // The fault is inside the window.
  bool running_seen = false, fault_seen = false;
  for (size_t i = 0; i < jc_recorder_count(r); ++i) {
    running_seen |= jc_recorder_at(r, i)->state == JC_STATE_RUNNING;
    fault_seen |= jc_recorder_at(r, i)->state == JC_STATE_FAULT;
  }
  EXPECT_TRUE(running_seen);
  EXPECT_TRUE(fault_seen);
}

TEST(CoreRuntime, JointMapSignsReachTheWire) {
  // Flipped signs, offsets and the joint-2 torque reading flip: the fake uses
  // its own conventions; start-up (gravity check) and the hold must still work.
  Harness h;
  h.arm.physics = true;
  h.arm.sign = {{-1, 1, -1, 1, -1, 1}};
  h.arm.zero_offset_deg = {{10, -20, 30, 0, 5, -5}};
  h.arm.torque_meas_sign = {{1, -1, 1, 1, 1, 1}};
  h.arm.set_robot_deg({{275, 200, 60, 240, 80, 75}});
  h.cfg.gravity_check_tol_Nm = 0.05;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  const std::array<double, 6> q0 = h.arm.q;
  h.cycles(1000);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  for (unsigned j = 0; j < 6; ++j) EXPECT_NEAR(h.arm.q[j], q0[j], 1e-3) << j;
}

TEST(CoreRuntime, ClosedLoopTracksTheSinusoidThroughTheBus) {
  // ct_joint_pd with Table 5.3 gains on the model's own forward dynamics, the
  // whole stack in the loop (joint map, limits, 0x14 float32 encoding, one
  // period of measurement delay). 16 s = two periods of eq 5.3.
  Harness h;
  h.arm.physics = true;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(8000);
  ASSERT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  double sq[6] = {}, mx[6] = {};
  for (const jc_cycle_record& r : h.records) {
    for (unsigned j = 0; j < 6; ++j) {
      double e = (r.q_ref_rad[j] - r.q_rad[j]) / fake::kDeg;
      sq[j] += e * e;
      mx[j] = std::max(mx[j], std::fabs(e));
    }
  }
  for (unsigned j = 0; j < 6; ++j) {
    double rms = std::sqrt(sq[j] / static_cast<double>(h.records.size()));
    std::printf("joint %u: rms %.4f deg, max %.4f deg\n", j + 1, rms, mx[j]);
    EXPECT_LT(rms, 0.5) << j;
    EXPECT_LT(mx[j], 1.0) << j;
  }
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, FiniteDifferenceVelocityEq315And316) {
  Harness h;
  h.arm.physics = true;
  h.cfg.vel_source = JC_VEL_FINITE_DIFF;
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  // At rest (position mode in start-up) eq 3.16 held the estimate at 0.
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.rt->est.state.qd_rad_s[j], 0.0) << j;
  h.cycles(1500);  // 3 s into the sinusoid: joints moving at up to A w = 0.27 rad/s
  ASSERT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  // The estimate is a backward difference over one period of float32
  // positions: within 5e-3 rad/s of the true rate one step earlier.
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_NEAR(h.rt->est.state.qd_rad_s[j], h.arm.qd[j], 5e-3) << j;
    EXPECT_GT(std::fabs(h.arm.qd[j]), 0.05) << j;
  }
}

TEST(CoreRuntime, ImpossibleReadingIsCorruptNotData) {
  Harness h;
  h.expect(fake::kCorrupt | fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const double q_true = h.rt->est.state.q_rad[2];
  h.arm.implausible_joint = 2;
  h.arm.implausible_from = h.arm.batches + 10;
  h.arm.implausible_to = h.arm.batches + 12;  // two cycles: below the miss limit
  h.cycles(100);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 2)->corrupt, 2u);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 2)->missing, 2u);
  for (const jc_cycle_record& r : h.records) ASSERT_NEAR(r.q_rad[2], q_true, 1e-3) << r.cycle;
}

TEST(CoreRuntime, PersistentImpossibleReadingsStopTheArm) {
  Harness h;
  h.expect(fake::kCorrupt | fake::kMissing);
  h.cfg.max_consecutive_misses = 3;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.implausible_joint = 1;
  h.arm.implausible_from = h.arm.batches + 10;
  h.arm.implausible_to = ~0ull;
  h.cycles(1000);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_COMM_LOSS);
  EXPECT_EQ(joint_of(h.rt.get()), 1);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
}

TEST(CoreRuntime, LateStopConfirmationIsAcceptedWhileKeptFed) {
  // Lockstep-like: joint 2 answers 0x203(0) only with the next motion burst.
  Harness h;
  h.expect(fake::kMissing);
  h.cfg.stop_ramp_ns = 10000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.late_stop_joint = 2;
  h.cycles(500, 10);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_EQ(h.arm.stop_requests[2], 1);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

TEST(CoreRuntime, StartupFailsWhenGravityExceedsTheTorqueLimit) {
  Harness h;
  h.arm.set_robot_deg({{180, 250, 180, 0, 180, 0}});  // arm stretched out: g2 large
  h.cfg.limits.tau_max_Nm[1] = 2.0;
  h.cfg.torque_safety_max_Nm[1] = 2.0f;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_GRAVITY_LIMIT);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.torque_requests[j], 0);
}

TEST(CoreRuntime, StartupFailsOnAnImpossibleReading) {
  Harness h;
  h.expect(fake::kCorrupt | fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  // At discovery there is no previous sample, so the velocity word is what can
  // be impossible: 100 rad/s = 5730 deg/s, far above 3x the no-load speed.
  h.arm.qd[3] = 100.0;
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_IMPLAUSIBLE);
  EXPECT_EQ(joint_of(h.rt.get()), 3);
}

TEST(CoreRuntime, BusWriteErrorFailsStartupWithItsReason) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  h.arm.fail_writes = true;
  h.expect(fake::kSeamErrors);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_BUS_IO);
}

TEST(CoreRuntime, StopRequestBeforeTorqueModeReleasesWithoutTraffic) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  h.pace();
  ASSERT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_BUSY);  // discovery done
  const uint64_t writes = h.arm.writes;
  jc_runtime_request_stop(h.rt.get());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  EXPECT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_FAILED);
  jc_cycle_record r;
  EXPECT_EQ(jc_runtime_cycle(h.rt.get(), &r), JC_STEP_DONE);
  EXPECT_EQ(h.arm.writes, writes);
}

TEST(CoreRuntime, UnmodelledPayloadEntersOnTheMeasuredTorque) {
  // 0.5 kg the runtime's model does not know: the gravity phase converges on
  // what the actuators measure, so 0x201 (checked like hostsim) validates, and
  // the difference to g(q) fades out over entry_blend_ns without a fault.
  Harness h;
  h.arm.physics = true;
  h.arm.set_payload(0.5);
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  h.cfg.entry_blend_ns = 500000000;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  double max_off = 0;
  for (unsigned j = 0; j < 6; ++j) max_off = std::max(max_off, std::fabs(h.rt->ctl.entry_offset_Nm[j]));
  EXPECT_GT(max_off, 0.7);  // the payload is visible at entry
  // During the blend (0.5 s) the arm stays where it entered; afterwards the
  // law alone carries the load (soft at the wrist, see core_control's test).
  h.cycles(200);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  double emax = 0;
  for (const jc_cycle_record& r : h.records)
    for (unsigned j = 0; j < 6; ++j) emax = std::max(emax, std::fabs(r.q_ref_rad[j] - r.q_rad[j]));
  std::printf("unmodelled 0.5 kg: max error %.3f deg over the first 0.4 s\n", emax / fake::kDeg);
  // Soft wrist (tens of degrees without the payload in the model): the entry
  // itself is bumpless, the first cycles do not move the arm.
  for (size_t i = 0; i < 10; ++i)
    for (unsigned j = 0; j < 6; ++j)
      EXPECT_LT(std::fabs(h.records[i].q_ref_rad[j] - h.records[i].q_rad[j]), 0.05 * fake::kDeg) << i << " " << j;
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, PayloadEstimatedAtEntryTracksTheSinusoid) {
  Harness h;
  h.arm.physics = true;
  h.arm.set_payload(0.5);
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  h.cfg.estimate_payload = true;
  h.cfg.payload.com_flange_m[2] = 0.05;  // where the payload sits (known), not its mass
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  std::printf("payload estimate %.4f kg (true 0.5)\n", h.rt->payload_est_kg);
  EXPECT_NEAR(h.rt->payload_est_kg, 0.5, 0.01);
  h.cycles(4000);
  ASSERT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  double sq[6] = {};
  for (const jc_cycle_record& r : h.records)
    for (unsigned j = 0; j < 6; ++j) sq[j] += std::pow((r.q_ref_rad[j] - r.q_rad[j]) / fake::kDeg, 2);
  for (unsigned j = 0; j < 6; ++j) {
    double rms = std::sqrt(sq[j] / static_cast<double>(h.records.size()));
    std::printf("estimated payload, joint %u: rms %.4f deg\n", j + 1, rms);
    EXPECT_LT(rms, 0.1) << j;
  }
}

TEST(CoreRuntime, ModelGravityEntryIsRefusedWithAnUnmodelledPayload) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;  // the 0x201 sequence
  h.arm.set_payload(0.5);
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  h.cfg.gravity_from_measured = false;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_VALIDATION_REFUSED);
}

TEST(CoreRuntime, StopMidMotionBrakesBeforeTheRamp) {
  // A stop at the sinusoid's fastest point (t = 2 s, |qd| = A w = 0.27 rad/s):
  // the hold law brakes, the arm comes to rest, then the ramp and the switch.
  Harness h;
  h.arm.physics = true;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(1000);
  double v0 = 0;
  for (unsigned j = 0; j < 6; ++j) v0 = std::max(v0, std::fabs(h.arm.qd[j]));
  EXPECT_GT(v0, 0.2);
  const size_t n0 = h.records.size();
  h.cycles(3000, 0);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  double vmax = 0;
  for (size_t i = n0; i < h.records.size(); ++i)
    for (unsigned j = 0; j < 6; ++j) vmax = std::max(vmax, std::fabs(h.records[i].qd_rad_s[j]));
  std::printf("stop from %.3f rad/s: max %.3f rad/s during the stop, %zu cycles\n", v0, vmax, h.records.size() - n0);
  EXPECT_LE(vmax, v0 * 1.05);
  for (unsigned j = 0; j < 6; ++j) EXPECT_LT(std::fabs(h.arm.qd[j]), 0.05) << j;
  expect_all_commands_within_limits(h);
}

// Task-space tracking: a trajectory installed through the public ops pointer
// whose joint path q_ref has the wrist a full turn away from the arm while
// its flange pose (x_m, R_base_ee) is set by the test. The hold controller
// ignores the reference and the fake has no physics, so the arm stays at q0:
// whatever the limit function says is about the reference alone.
namespace {
jc_reference g_task_ref;  // test-only state for the C callback
jc_ctrl_status task_ref_init(jc_trajectory*) { return JC_CTRL_OK; }
void task_ref_eval(const jc_trajectory*, double, jc_reference* ref) { *ref = g_task_ref; }
const jc_trajectory_ops k_task_ref = {"task_ref", task_ref_init, task_ref_eval, nullptr};

struct TaskRun {
  jc_state state;
  jc_reason fault;
  uint8_t fault_joint;
  uint32_t flags_seen;  // limit flags of the recorded cycles (a fault cycle shows the stop's)
  bool all_position_mode;
  size_t n_running;       // RUNNING records of the 200 cycles
  size_t n_task_valid;    // ... of them with task_valid
  double pos_err_norm_min_m, pos_err_norm_max_m;  // |task_pos_err_m| over the RUNNING records
  double rot_err_min_rad, rot_err_max_rad;
  size_t n_invalid_nonzero;  // records without task_valid whose task fields are not 0
};

// Runs 200 cycles against the reference FK(q0) moved by dz_m along base z
// and turned by rot_rad about the flange z axis, joints 4 and 6 of q_ref a
// full turn off q0, task_valid as given; then the stop (if any) to the end.
TaskRun run_task_ref(bool task_valid, double dz_m, double rot_rad) {
  Harness h;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.controller, "hold");
  std::strcpy(h.cfg.trajectory, "hold");
  EXPECT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_READY);
  const double* q0 = h.rt->est.state.q_rad;
  std::memset(&g_task_ref, 0, sizeof g_task_ref);
  std::memcpy(g_task_ref.q_rad, q0, sizeof g_task_ref.q_rad);
  g_task_ref.q_rad[3] += 2.0 * fake::kPi;
  g_task_ref.q_rad[5] -= 2.0 * fake::kPi;
  g_task_ref.task_valid = task_valid;
  jcm_d_model_t m;
  jcm_d_data_t d;
  EXPECT_EQ(jcm_d_dbl_init(&m, nullptr), JCM_OK);
  jcm_d_data_reset(&d);
  double T[16];
  jcm_d_dbl_fk(&m, &d, q0, T);
  const double c = std::cos(rot_rad), s = std::sin(rot_rad);
  const double Rz[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
  for (int r = 0; r < 3; ++r) {
    g_task_ref.x_m[r] = T[4 * r + 3] + (r == 2 ? dz_m : 0.0);
    for (int k = 0; k < 3; ++k) {
      double v = 0;
      for (int i = 0; i < 3; ++i) v += T[4 * r + i] * Rz[3 * i + k];
      g_task_ref.R_base_ee[3 * r + k] = v;  // R(q0) Rz(rot)
    }
  }
  h.rt->ctl.traj.ops = &k_task_ref;
  h.cycles(200);
  TaskRun out{};
  out.pos_err_norm_min_m = out.rot_err_min_rad = 1e9;
  out.pos_err_norm_max_m = out.rot_err_max_rad = -1.0;
  for (const jc_cycle_record& r : h.records) {
    out.flags_seen |= r.limit_flags;
    if (!r.task_valid) {
      if (r.task_pos_err_m[0] != 0.0 || r.task_pos_err_m[1] != 0.0 || r.task_pos_err_m[2] != 0.0 ||
          r.task_rot_err_rad != 0.0)
        out.n_invalid_nonzero++;
    }
    if (r.state != JC_STATE_RUNNING) continue;
    out.n_running++;
    if (!r.task_valid) continue;
    out.n_task_valid++;
    const double* e = r.task_pos_err_m;
    const double n = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    out.pos_err_norm_min_m = std::min(out.pos_err_norm_min_m, n);
    out.pos_err_norm_max_m = std::max(out.pos_err_norm_max_m, n);
    out.rot_err_min_rad = std::min(out.rot_err_min_rad, r.task_rot_err_rad);
    out.rot_err_max_rad = std::max(out.rot_err_max_rad, r.task_rot_err_rad);
  }
  jc_runtime_request_stop(h.rt.get());
  EXPECT_TRUE(h.finish());
  out.state = jc_runtime_state(h.rt.get());
  out.fault = jc_runtime_fault(h.rt.get());
  out.fault_joint = jc_runtime_fault_joint(h.rt.get());
  out.all_position_mode = true;
  for (unsigned j = 0; j < 6; ++j) out.all_position_mode &= h.arm.mode[j] == 0;
  // The wrist reference of the first cycle really is a full turn off the arm.
  EXPECT_FALSE(h.records.empty());
  if (!h.records.empty()) {
    EXPECT_NEAR(h.records.front().q_ref_rad[3] - h.records.front().q_rad[3], 2.0 * fake::kPi, 1e-3);
    EXPECT_NEAR(h.records.front().q_ref_rad[5] - h.records.front().q_rad[5], -2.0 * fake::kPi, 1e-3);
  }
  return out;
}
}  // namespace

TEST(CoreRuntime, TaskTrajectoryWristFullTurnOnThePoseKeepsRunning) {
  // Exactly on the pose, then within the default 50 mm / 0.35 rad.
  for (const auto& off : {std::pair<double, double>{0.0, 0.0}, {0.045, 0.3}}) {
    TaskRun r = run_task_ref(true, off.first, off.second);
    EXPECT_EQ(r.fault, JC_REASON_NONE) << jc_reason_name(r.fault) << " at " << off.first;
    EXPECT_EQ(r.flags_seen & (JC_LIM_TRACKING | JC_LIM_TASK_TRACKING), 0u);
    EXPECT_EQ(r.state, JC_STATE_SAFE);  // the requested stop after the 200 cycles
    EXPECT_TRUE(r.all_position_mode);
  }
}

TEST(CoreRuntime, TaskTrajectoryRecordsCarryTheFlangeError) {
  // The arm stays at q0 (hold law, no physics): every RUNNING record carries the
  // reference's offset, 45 mm along base z and 0.3 rad about the flange z axis.
  TaskRun r = run_task_ref(true, 0.045, 0.3);
  EXPECT_EQ(r.fault, JC_REASON_NONE) << jc_reason_name(r.fault);
  EXPECT_GE(r.n_running, 150u);
  EXPECT_EQ(r.n_task_valid, r.n_running);
  EXPECT_NEAR(r.pos_err_norm_min_m, 0.045, 1e-3);
  EXPECT_NEAR(r.pos_err_norm_max_m, 0.045, 1e-3);
  EXPECT_NEAR(r.rot_err_min_rad, 0.3, 2e-3);
  EXPECT_NEAR(r.rot_err_max_rad, 0.3, 2e-3);
  EXPECT_EQ(r.n_invalid_nonzero, 0u);
  // A joint trajectory (same reference, task_valid false) never sets them.
  TaskRun j = run_task_ref(false, 0.045, 0.3);
  EXPECT_EQ(j.n_task_valid, 0u);
  EXPECT_EQ(j.n_invalid_nonzero, 0u);
}

TEST(CoreRuntime, TaskTrajectoryFlangePositionErrorFaults) {
  TaskRun r = run_task_ref(true, 0.06, 0.0);
  EXPECT_EQ(r.state, JC_STATE_FAULT);
  EXPECT_EQ(r.fault, JC_REASON_TASK_TRACKING_LIMIT) << jc_reason_name(r.fault);
  EXPECT_EQ(r.fault_joint, 0xFF);
  EXPECT_TRUE(r.all_position_mode);
}

TEST(CoreRuntime, TaskTrajectoryFlangeOrientationErrorFaults) {
  TaskRun r = run_task_ref(true, 0.0, 0.4);
  EXPECT_EQ(r.state, JC_STATE_FAULT);
  EXPECT_EQ(r.fault, JC_REASON_TASK_TRACKING_LIMIT) << jc_reason_name(r.fault);
  EXPECT_TRUE(r.all_position_mode);
}

TEST(CoreRuntime, JointTrajectoryKeepsTheJointTrackingCheck) {
  // The same joint reference without task_valid: the wrist's full turn is a
  // joint tracking fault on joint 4, the first one off.
  TaskRun r = run_task_ref(false, 0.0, 0.0);
  EXPECT_EQ(r.state, JC_STATE_FAULT);
  EXPECT_EQ(r.fault, JC_REASON_TRACKING_LIMIT) << jc_reason_name(r.fault);
  EXPECT_EQ(r.fault_joint, 3);
  EXPECT_TRUE(r.all_position_mode);
}

TEST(CoreRuntime, TaskTrajectoryNonFinitePoseFaults) {
  // An unreachable task path publishes NaN (its x_m among them): NONFINITE at once.
  TaskRun r = run_task_ref(true, std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_EQ(r.state, JC_STATE_FAULT);
  EXPECT_EQ(r.fault, JC_REASON_NONFINITE) << jc_reason_name(r.fault);
  EXPECT_TRUE(r.all_position_mode);
}

TEST(CoreRuntime, HarnessFailsOnAnUndeclaredCounter) {
  // The fixture's own check: a silent actuator's missing replies, undeclared, fail
  // the test; declared, they do not.
  EXPECT_NONFATAL_FAILURE(
      {
        Harness h;
        h.arm.silent_joint = 3;
        h.arm.silent_in_startup = true;
        EXPECT_EQ(h.init(), JC_RT_OK);
        EXPECT_EQ(h.startup(), JC_STEP_FAILED);
      },
      "unexpected counter missing (joint 3)");
  Harness h;
  h.expect(fake::kMissing);
  h.arm.silent_joint = 3;
  h.arm.silent_in_startup = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
}

TEST(CoreRuntime, RefusedEncodeFailsStartupWithItsReasonAndSendsNoTorque) {
  // A codec configuration rs485_proto refuses (set behind init's check): the
  // first 0x14 cannot be encoded, which is ENCODE, not a bus error.
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  h.rt->cfg.codec.reply_flag_word = 2;
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ENCODE);
  EXPECT_STREQ(jc_reason_name(JC_REASON_ENCODE), "ENCODE");
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  EXPECT_EQ(h.arm.batches, 0u);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.torque_requests[j], 0);
}

TEST(CoreRuntime, RefusedEncodeInRunFaultsAndStillSwitchesBack) {
  // The same in RUN: ENCODE, no 0x14 goes out any more, and the stop still
  // returns every actuator to position mode (0x203 encodes without the codec).
  Harness h;
  h.cfg.stop_ramp_ns = 10000000;
  h.cfg.stop_brake_ns = 0;
  h.expect(fake::kMissing);  // the cycle after a refused 0x14 has no replies
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(10);
  const uint64_t b0 = h.arm.batches;
  h.rt->cfg.codec.reply_flag_word = 2;
  h.cycles(200);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ENCODE);
  EXPECT_EQ(jc_runtime_phase(h.rt.get()), JC_PHASE_RELEASED);
  EXPECT_EQ(h.arm.batches, b0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

// ---------------------------------------------------------------- bus plans

namespace {
// Torque commands of each batch (write), in joint order.
std::vector<std::vector<Sent14>> by_batch(const FakeArm& a, uint64_t from_batch) {
  std::vector<std::vector<Sent14>> out;
  for (const Sent14& s : a.sent14) {
    if (s.batch < from_batch) continue;
    const size_t i = static_cast<size_t>(s.batch - from_batch);
    if (out.size() <= i) out.resize(i + 1);
    out[i].push_back(s);
  }
  return out;
}
}  // namespace

TEST(CoreRuntime, DefaultPlanIs0x200WithAbrFieldsAndNoTemperature) {
  Harness h;
  EXPECT_EQ(h.cfg.plan_command, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND);
  EXPECT_FALSE(h.cfg.plan_round_robin);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches;
  h.cycles(60);
  const uint16_t kp[6] = {1000, 1500, 1000, 1750, 1750, 1750};
  size_t n = 0;
  for (const Sent14& s : h.arm.sent14) {
    ASSERT_EQ(s.cmd, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) << "batch " << s.batch;
    EXPECT_EQ(s.torque_kp, kp[s.joint]) << s.joint;
    EXPECT_EQ(s.control_mode, 1u) << s.joint;
    n += s.batch >= b0;
  }
  EXPECT_EQ(n, 6u * 60u);
  // One 0x15 per joint and nothing missing (the fixture checks the counters):
  // every cycle after the first (which has no exchange to collect yet) had all
  // six state updates; no 0x16 ever, so no temperature.
  for (size_t i = 0; i < h.records.size(); ++i) {
    const jc_cycle_record& r = h.records[i];
    if (i > 0) {
      EXPECT_EQ(r.replied_mask, 0x3Fu) << r.cycle;
    }
    for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(r.temperature_cycle[j], 0u) << r.cycle;
  }
  jc_runtime_request_stop(h.rt.get());
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  expect_all_commands_within_limits(h);
}

TEST(CoreRuntime, Plan0x14KeepsItsFieldsAndCarriesTheTemperatureEveryCycle) {
  Harness h;
  h.cfg.plan_command = RS_CMD_GET_POSITION_COMMAND_ALL_VALUES;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(30);
  for (const Sent14& s : h.arm.sent14) {
    ASSERT_EQ(s.cmd, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
    EXPECT_EQ(s.torque_kp, h.cfg.torque_kp);
    EXPECT_EQ(s.control_mode, h.cfg.control_mode);
  }
  for (size_t i = 1; i < h.records.size(); ++i) {  // the first collects nothing yet
    const jc_cycle_record& r = h.records[i];
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_EQ(r.temperature_cycle[j], r.cycle) << j;
      EXPECT_FLOAT_EQ(r.temperature_degC[j], 30.0f + 0.1f * static_cast<float>(j)) << j;
    }
  }
}

TEST(CoreRuntime, RoundRobinSendsOne0x14ACycleInTurnAndEachTemperatureEverySixth) {
  Harness h;
  h.cfg.plan_round_robin = true;
  h.cfg.mode_status_word_0x17 = 3;  // 0x17 arrives (every 6th cycle per joint): allowed
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches;
  h.cycles(36);
  const auto batches = by_batch(h.arm, b0);
  ASSERT_GE(batches.size(), 36u);
  int prev = -1;
  for (size_t b = 0; b < 36; ++b) {
    ASSERT_EQ(batches[b].size(), 6u) << b;
    int n14 = 0, j14 = -1;
    for (const Sent14& s : batches[b]) {
      if (s.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES) {
        n14++;
        j14 = static_cast<int>(s.joint);
      }
      // The 0x14 of the round robin carries the joint's 0x200 fields.
      EXPECT_EQ(s.torque_kp, h.cfg.torque_kp_0x200[s.joint]);
      EXPECT_EQ(s.control_mode, h.cfg.control_mode_0x200[s.joint]);
    }
    ASSERT_EQ(n14, 1) << "batch " << b;
    if (prev >= 0) {
      EXPECT_EQ(j14, (prev + 1) % 6) << "batch " << b;
    }
    prev = j14;
  }
  // Every joint's temperature is refreshed once per 6 cycles, and all replies
  // are in (the fixture fails on any missing set).
  const jc_cycle_record& last = h.records.back();
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_GT(last.temperature_cycle[j], 0u) << j;
    EXPECT_LT(last.cycle - last.temperature_cycle[j], 6u) << j;
    EXPECT_FLOAT_EQ(last.temperature_degC[j], 30.0f + 0.1f * static_cast<float>(j)) << j;
  }
  for (size_t i = 1; i < h.records.size(); ++i) EXPECT_EQ(h.records[i].replied_mask, 0x3Fu) << h.records[i].cycle;
  // The 0x17 status is seen through the round robin too.
  h.arm.fallback_joint = 2;
  h.arm.fallback_204 = false;
  h.arm.fallback_at = h.arm.batches + 1;
  h.cycles(200);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_MODE_FALLBACK);
  EXPECT_EQ(joint_of(h.rt.get()), 2);
}

TEST(CoreRuntime, CommLossOnThe0x200Plan) {
  Harness h;
  h.expect(fake::kMissing);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.arm.silent_joint = 3;
  h.arm.silent_from = h.arm.batches + 10;
  h.cycles(100);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_COMM_LOSS);
  EXPECT_EQ(joint_of(h.rt.get()), 3);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 3)->consecutive_missing >= h.cfg.max_consecutive_misses, true);
}

TEST(CoreRuntime, PlanConfigurationIsChecked) {
  struct Case {
    const char* field;
    void (*set)(jc_config*);
  } cases[] = {
      {"plan_command", [](jc_config* c) { c->plan_command = 0x15; }},
      {"plan_round_robin", [](jc_config* c) {
         c->plan_command = RS_CMD_GET_POSITION_COMMAND_ALL_VALUES;
         c->plan_round_robin = true;
       }},
      {"mode_status_word_0x17 (no 0x17", [](jc_config* c) { c->mode_status_word_0x17 = 3; }},
  };
  for (const Case& k : cases) {
    Harness h;
    k.set(&h.cfg);
    EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG) << k.field;
    EXPECT_EQ(std::string(h.rt->config_error).rfind(k.field, 0), 0u) << h.rt->config_error;
    EXPECT_TRUE(h.arm.received.empty());
  }
}

// ---- reply bookkeeping: lying actuators through FakeArm::reply_hook

namespace {

constexpr uint8_t kSrc(unsigned j) { return static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + j); }

// The transitions logged so far, oldest first.
std::vector<jc_transition> transitions(const jc_runtime* rt) {
  std::vector<jc_transition> out;
  const jc_supervisor* sv = jc_runtime_supervisor(rt);
  for (uint32_t i = 0; i < sv->n_transitions; ++i) {
    jc_transition t;
    if (jc_supervisor_transition(sv, i, &t)) out.push_back(t);
  }
  return out;
}

}  // namespace

TEST(CoreRuntime, IdenticalDuplicateReplyIsUsedOnceAndCounted) {
  // Joint 2 sends every reply twice, byte for byte, for 20 cycles: accepted, one
  // copy used, each second copy counted as a duplicate; nothing missing.
  Harness h;
  h.expect(fake::kDuplicates);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches + 5;
  h.arm.reply_hook = [&](uint64_t batch, std::vector<rs_msg_t>& out) {
    if (batch < b0 || batch >= b0 + 20) return;
    std::vector<rs_msg_t> copies;
    for (const rs_msg_t& m : out)
      if (m.src == kSrc(2)) copies.push_back(m);
    out.insert(out.end(), copies.begin(), copies.end());
  };
  h.cycles(60);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  const jc_act_counters* c = jc_runtime_counters(h.rt.get(), 2);
  EXPECT_EQ(c->duplicates, 20u * replies_per_set(h.cfg));
  EXPECT_EQ(c->missing, 0u);
  EXPECT_EQ(c->late, 0u);
  for (size_t i = 1; i < h.records.size(); ++i) EXPECT_EQ(h.records[i].replied_mask, 0x3F) << i;
}

TEST(CoreRuntime, DifferingDuplicateMakesTheJointMissingThatCycle) {
  // One cycle, joint 2's 0x15 comes twice: the second copy 0.5 deg off (plausible,
  // so the old "later copy wins" would have adopted it). Neither is used: joint 2
  // misses exactly that cycle and its state never shows the offset.
  Harness h;
  h.expect(fake::kMissing | fake::kConflicts);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches + 5;
  h.arm.reply_hook = [&](uint64_t batch, std::vector<rs_msg_t>& out) {
    if (batch != b0) return;
    for (const rs_msg_t& m : out) {
      if (m.src != kSrc(2) || m.cmd != RS_CMD_SEND_ALL_VALUES_1) continue;
      rs_motion_state_t s;
      ASSERT_EQ(rs_dec_all_values_1(&m, &s), RS_OK);
      s.position_deg += 0.5f;
      rs_msg_t other;
      ASSERT_EQ(rs_enc_all_values_1(&other, m.src, &s), RS_OK);
      out.push_back(other);
      break;
    }
  };
  const double q_true = h.rt->est.state.q_rad[2];
  h.cycles(30);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  const jc_act_counters* c = jc_runtime_counters(h.rt.get(), 2);
  EXPECT_EQ(c->conflicts, 1u);
  EXPECT_EQ(c->missing, 1u);
  int missed = 0;
  for (size_t i = 1; i < h.records.size(); ++i) {  // records[0] collects nothing
    const jc_cycle_record& r = h.records[i];
    ASSERT_NEAR(r.q_rad[2], q_true, 1e-4) << r.cycle;
    if ((r.replied_mask & (1u << 2)) == 0u) {
      missed++;
      EXPECT_EQ(r.replied_mask, 0x3F & ~(1u << 2)) << "only joint 2 misses";
    }
  }
  EXPECT_EQ(missed, 1);
}

TEST(CoreRuntime, SecondActuatorOnAnAddressIsAddressConflictNamingIt) {
  // From one cycle on, actuator 5 (joint index 4) answers with joint 2's address
  // (index 1): joint 1 gets two differing copies of every reply, joint 4 goes
  // silent. ADDRESS_CONFLICT names the doubled address (joint 1) before any
  // COMM_LOSS could blame either, and the next log entry names the silent joint 4.
  Harness h;
  h.expect(fake::kMissing | fake::kConflicts);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  const uint64_t b0 = h.arm.batches + 10;
  h.arm.reply_hook = [&](uint64_t batch, std::vector<rs_msg_t>& out) {
    if (batch < b0) return;
    for (rs_msg_t& m : out)
      if (m.src == kSrc(4)) m.src = kSrc(1);
  };
  const uint32_t n_before = jc_runtime_supervisor(h.rt.get())->n_transitions;
  const size_t rec0 = h.records.size();
  h.cycles(40);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ADDRESS_CONFLICT);
  EXPECT_EQ(joint_of(h.rt.get()), 1);
  const std::vector<jc_transition> log = transitions(h.rt.get());
  ASSERT_GE(log.size(), n_before + 2u);
  const jc_transition& t1 = log[n_before];
  const jc_transition& t2 = log[n_before + 1];
  EXPECT_EQ(t1.reason, JC_REASON_ADDRESS_CONFLICT);
  EXPECT_EQ(t1.joint, 1u) << "the doubled address";
  EXPECT_EQ(t2.reason, JC_REASON_ADDRESS_CONFLICT_SILENT);
  EXPECT_EQ(t2.joint, 4u) << "the joint that went silent";
  EXPECT_EQ(t2.to, JC_STATE_FAULT);
  // records[rec0 + 11] collects batch b0, the first conflicting window: named at
  // the third, two cycles before COMM_LOSS (5 misses) would have fired.
  ASSERT_GT(h.records.size(), rec0 + 14u);
  EXPECT_EQ(h.records[rec0 + 10].replied_mask, 0x3F);
  for (size_t i = rec0 + 11; i <= rec0 + 13; ++i) EXPECT_EQ(h.records[i].replied_mask, 0x3F & ~0x12) << i;
  EXPECT_EQ(h.records[rec0 + 12].state, JC_STATE_RUNNING);
  EXPECT_EQ(h.records[rec0 + 13].state, JC_STATE_FAULT);
  EXPECT_EQ(t1.cycle, h.records[rec0 + 13].cycle);
  for (const jc_transition& t : log) EXPECT_NE(t.reason, JC_REASON_COMM_LOSS);
  EXPECT_EQ(jc_runtime_counters(h.rt.get(), 1)->consecutive_conflicts >= 3u, true);
  EXPECT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
}

TEST(CoreRuntime, ReSentStaleReplyIsStaleReplyNotCommLoss) {
  // From one cycle on, joint 3 re-sends the replies it sent then, byte for byte.
  // The first stale_repeat_limit - 1 repeats are accepted (documented: below the
  // limit a repeat is indistinguishable from a quiet sensor), then every set is
  // stale: missing, and after max_consecutive_misses of them STALE_REPLY names
  // joint 3 (not COMM_LOSS: the joint did answer, with old data).
  Harness h;
  h.expect(fake::kMissing | fake::kStale);
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  ASSERT_EQ(h.cfg.stale_repeat_limit, 3u);
  const uint64_t b0 = h.arm.batches + 5;
  std::vector<rs_msg_t> frozen;
  h.arm.reply_hook = [&](uint64_t batch, std::vector<rs_msg_t>& out) {
    if (batch < b0) return;
    std::vector<rs_msg_t> keep;
    for (const rs_msg_t& m : out) {
      if (m.src != kSrc(3)) keep.push_back(m);
      if (batch == b0 && m.src == kSrc(3)) frozen.push_back(m);
    }
    keep.insert(keep.end(), frozen.begin(), frozen.end());
    out = keep;
  };
  h.cycles(40);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_STALE_REPLY);
  EXPECT_EQ(joint_of(h.rt.get()), 3);
  const jc_act_counters* c = jc_runtime_counters(h.rt.get(), 3);
  EXPECT_GE(c->stale, h.cfg.max_consecutive_misses);
  for (const jc_transition& t : transitions(h.rt.get())) EXPECT_NE(t.reason, JC_REASON_COMM_LOSS);
  // records[0] collects nothing (start-up's last exchange is closed); records[k]
  // holds the replies to batch (b0 - 5) + k - 1, so b0's are in records[6]. The
  // repeats in records[7] and [8] (1 and 2, below the limit) are used; the third
  // (records[9]) and every later one are stale.
  size_t first_stale = 0;
  for (size_t i = 1; i < h.records.size() && first_stale == 0; ++i)
    if ((h.records[i].replied_mask & (1u << 3)) == 0u) first_stale = i;
  EXPECT_EQ(first_stale, 6u + h.cfg.stale_repeat_limit);
  for (size_t i = 1; i < first_stale; ++i) EXPECT_EQ(h.records[i].replied_mask, 0x3F) << i;
  ASSERT_GT(h.records.size(), first_stale + h.cfg.max_consecutive_misses);
  EXPECT_EQ(h.records[first_stale + h.cfg.max_consecutive_misses - 2].state, JC_STATE_RUNNING);
  EXPECT_EQ(h.records[first_stale + h.cfg.max_consecutive_misses - 1].state, JC_STATE_FAULT)
      << "STALE_REPLY on the window COMM_LOSS would have fired";
  EXPECT_TRUE(h.finish());
}

TEST(CoreRuntime, SingleIdenticalRepeatBelowTheLimitIsAccepted) {
  // Joint 3 sends the previous cycle's replies once, byte for byte: one repeat is
  // below the default limit (3) and used; with the limit at 1 the same repeat is
  // stale and joint 3 misses that one cycle. Neither faults.
  for (uint32_t limit : {3u, 1u}) {
    Harness h;
    h.cfg.stale_repeat_limit = limit;
    if (limit == 1u) h.expect(fake::kMissing | fake::kStale);
    ASSERT_EQ(h.init(), JC_RT_OK);
    ASSERT_EQ(h.startup(), JC_STEP_READY);
    const uint64_t b0 = h.arm.batches + 5;
    std::vector<rs_msg_t> prev;
    h.arm.reply_hook = [&](uint64_t batch, std::vector<rs_msg_t>& out) {
      if (batch == b0) {
        for (const rs_msg_t& m : out)
          if (m.src == kSrc(3)) prev.push_back(m);
      } else if (batch == b0 + 1) {
        std::vector<rs_msg_t> keep;
        for (const rs_msg_t& m : out)
          if (m.src != kSrc(3)) keep.push_back(m);
        keep.insert(keep.end(), prev.begin(), prev.end());
        out = keep;
      }
    };
    h.cycles(30);
    EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << limit;
    const jc_act_counters* c = jc_runtime_counters(h.rt.get(), 3);
    EXPECT_EQ(c->stale, limit == 1u ? 1u : 0u) << limit;
    EXPECT_EQ(c->missing, limit == 1u ? 1u : 0u) << limit;
  }
}

// The operator bus's stop: the transition carries the operator's reason, the stop is the
// same controlled stop, and the first request's reason is kept.
TEST(CoreRuntime, RequestStopForLogsTheOperatorsReason) {
  Harness h;
  h.arm.physics = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(20);
  jc_runtime_request_stop_for(h.rt.get(), JC_REASON_OP_ESTOP);
  jc_runtime_request_stop_for(h.rt.get(), JC_REASON_OP_ENABLE_RELEASED);
  jc_runtime_request_stop(h.rt.get());
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
  const jc_supervisor* sv = jc_runtime_supervisor(h.rt.get());
  int found = 0;
  for (uint32_t i = 0; i < sv->n_transitions; ++i) {
    jc_transition t;
    ASSERT_TRUE(jc_supervisor_transition(sv, i, &t));
    if (t.from == JC_STATE_RUNNING) {
      EXPECT_EQ(t.to, JC_STATE_STOPPING);
      EXPECT_EQ(t.reason, JC_REASON_OP_ESTOP);
      found++;
    }
    EXPECT_NE(t.reason, JC_REASON_STOP_REQUEST) << i;
  }
  EXPECT_EQ(found, 1);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
}

// Before torque mode an operator stop releases at once, with its reason.
TEST(CoreRuntime, RequestStopForBeforeTorqueModeReleasesWithTheReason) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  jc_runtime_request_stop_for(h.rt.get(), JC_REASON_OP_NOT_ENABLED);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  jc_transition t;
  ASSERT_TRUE(jc_supervisor_transition(jc_runtime_supervisor(h.rt.get()), 0, &t));
  EXPECT_EQ(t.reason, JC_REASON_OP_NOT_ENABLED);
  EXPECT_TRUE(h.arm.received.empty()) << "nothing may be sent";
}

// Re-arm after an operator stop: a whole new start-up into torque mode, the cycle count and
// the flight recorder carried on; refused anywhere but SAFE without a fault.
TEST(CoreRuntime, RearmAfterAStopStartsAgainAndKeepsTheRecord) {
  Harness h;
  h.arm.physics = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(jc_runtime_rearm(h.rt.get()), JC_RT_ERR_STATE) << "INIT";
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  EXPECT_EQ(jc_runtime_rearm(h.rt.get()), JC_RT_ERR_STATE) << "RUNNING";
  h.cycles(30);
  jc_runtime_request_stop_for(h.rt.get(), JC_REASON_OP_ENABLE_RELEASED);
  ASSERT_TRUE(h.finish());
  ASSERT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  const uint64_t cycle_before = jc_runtime_last_record(h.rt.get())->cycle;
  const uint64_t pushed_before = jc_runtime_recorder(h.rt.get())->n_pushed;
  auto discoveries = [&h] {
    return std::count_if(h.arm.received.begin(), h.arm.received.end(),
                         [](const rs_msg_t& m) { return m.cmd == RS_CMD_GET_ACTUALPOSITION; });
  };
  const auto discoveries_before = discoveries();
  const int torque_requests_before = h.arm.torque_requests[0];
  jc_runtime_set_operator(h.rt.get(), 4u, 0x01u, 0u);
  ASSERT_EQ(jc_runtime_rearm(h.rt.get()), JC_RT_OK);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_INIT);
  EXPECT_EQ(jc_runtime_rearm(h.rt.get()), JC_RT_ERR_STATE) << "twice";
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_GT(discoveries(), discoveries_before) << "the new start-up discovers again";
  EXPECT_GT(h.arm.torque_requests[0], torque_requests_before) << "and switches to torque mode again";
  const jc_cycle_record* last = jc_runtime_last_record(h.rt.get());
  EXPECT_GT(last->cycle, cycle_before);
  EXPECT_EQ(last->op_state, 4u);
  EXPECT_EQ(last->op_flags, 0x01u);
  EXPECT_GT(jc_runtime_recorder(h.rt.get())->n_pushed, pushed_before);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 1) << "torque mode again, joint " << j;
  h.cycles(30);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  // The log: ... STOPPING -> SAFE, SAFE -> INIT (OP_REARMED), INIT -> DISCOVERY ...
  const jc_supervisor* sv = jc_runtime_supervisor(h.rt.get());
  int rearms = 0;
  for (uint32_t i = 0; i < sv->n_transitions; ++i) {
    jc_transition t;
    if (jc_supervisor_transition(sv, i, &t) && t.reason == JC_REASON_OP_REARMED) {
      EXPECT_EQ(t.from, JC_STATE_SAFE);
      EXPECT_EQ(t.to, JC_STATE_INIT);
      rearms++;
    }
  }
  EXPECT_EQ(rearms, 1);
  jc_runtime_request_stop(h.rt.get());
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
}

TEST(CoreRuntime, RearmIsRefusedAfterAFault) {
  Harness h;
  h.arm.physics = true;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.expect(fake::kMissing);
  h.arm.silent_joint = 2;  // COMM_LOSS
  h.arm.silent_from = h.arm.batches + 2;
  ASSERT_TRUE(h.finish());
  ASSERT_NE(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
  EXPECT_EQ(jc_runtime_rearm(h.rt.get()), JC_RT_ERR_STATE);
  EXPECT_EQ(jc_runtime_rearm(nullptr), JC_RT_ERR_NULL);
}
