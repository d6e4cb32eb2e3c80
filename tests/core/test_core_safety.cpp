// Safety module: the final limit check (including a fuzz over garbage
// torques), the supervisor's transitions and log, the flight recorder ring.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <limits>
#include <random>

extern "C" {
#include "jaco/model.h"
#include "jaco/safety.h"
}

namespace {

jc_limits_cfg lowered() {
  jc_limits_cfg c;
  jc_limits_default(&c);
  for (int j = 0; j < JC_NJ; ++j) {
    c.tau_max_Nm[j] = j < 3 ? 10.0 : 3.0;
    c.tau_rate_Nm_per_cycle[j] = 0.3;
    c.q_min_rad[j] = -2.0;
    c.q_max_rad[j] = 2.0;
    c.track_err_max_rad[j] = 0.2;
  }
  return c;
}

const double kZero[JC_NJ] = {0, 0, 0, 0, 0, 0};

}  // namespace

TEST(CoreSafety, DefaultsArePeakTorquesAndNoLoadSpeeds) {
  jc_limits_cfg c;
  jc_limits_default(&c);
  EXPECT_EQ(jc_limits_validate(&c), 0);
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(c.tau_max_Nm[j], 30.5);
    EXPECT_NEAR(c.qd_max_rad_s[j] * 180.0 / M_PI, 73.2, 0.01);
  }
  for (int j = 3; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(c.tau_max_Nm[j], 6.8);
    EXPECT_NEAR(c.qd_max_rad_s[j] * 180.0 / M_PI, 121.8, 0.01);
  }
}

TEST(CoreSafety, ValidateRejectsAbovePeakNanAndEmptyRanges) {
  jc_limits_cfg c;
  jc_limits_default(&c);
  c.tau_max_Nm[4] = 6.9;
  EXPECT_EQ(jc_limits_validate(&c), 1);
  jc_limits_default(&c);
  c.tau_rate_Nm_per_cycle[0] = std::nan("");
  EXPECT_EQ(jc_limits_validate(&c), 2);
  jc_limits_default(&c);
  c.qd_max_rad_s[2] = -1;
  EXPECT_EQ(jc_limits_validate(&c), 3);
  jc_limits_default(&c);
  c.q_min_rad[1] = c.q_max_rad[1];
  EXPECT_EQ(jc_limits_validate(&c), 4);
  jc_limits_default(&c);
  c.track_err_max_rad[5] = INFINITY;
  EXPECT_EQ(jc_limits_validate(&c), 5);
}

TEST(CoreSafety, PositionOutsideNamesEachJointBeyondItsRange) {
  jc_limits_cfg c;
  jc_limits_default(&c);
  c.q_min_rad[1] = -1.0;
  c.q_max_rad[1] = 1.0;
  double q[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(jc_limits_position_outside(&c, q), 0u);
  q[1] = 1.0;  // on the bound is inside
  EXPECT_EQ(jc_limits_position_outside(&c, q), 0u);
  q[1] = std::nextafter(1.0, 2.0);
  q[4] = -175.0;  // beyond the default -174 rad
  EXPECT_EQ(jc_limits_position_outside(&c, q), (1u << 1) | (1u << 4));
  q[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(jc_limits_position_outside(&c, q), 1u << 4) << "NaN is the finiteness check's";
}

TEST(CoreSafety, ClampsMagnitudeAndRate) {
  jc_limits_cfg c = lowered();
  double prev[JC_NJ] = {9.9, -9.9, 0, 2.9, 0, 0};
  double in[JC_NJ] = {50, -50, 0.1, 2.95, -0.31, 0.29};
  jc_limit_out o;
  jc_limits_apply(&c, in, prev, kZero, kZero, nullptr, true, &o);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[0], 10.0);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[1], -10.0);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[2], 0.1);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[3], 2.95);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[4], -0.3);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[5], 0.29);
  EXPECT_TRUE(o.flags & JC_LIM_TAU_CLAMPED);
  EXPECT_TRUE(o.flags & JC_LIM_RATE_CLAMPED);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
}

TEST(CoreSafety, NonFiniteTorqueKeepsPreviousAndFaults) {
  jc_limits_cfg c = lowered();
  double prev[JC_NJ] = {1, 2, 3, 0.5, 0.5, 0.5};
  double in[JC_NJ] = {1, NAN, 3, INFINITY, 0.5, -INFINITY};
  jc_limit_out o;
  jc_limits_apply(&c, in, prev, kZero, kZero, nullptr, false, &o);
  for (int j = 0; j < JC_NJ; ++j) EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[j], prev[j]) << j;
  EXPECT_EQ(o.fault, JC_REASON_NONFINITE);
  EXPECT_EQ(o.fault_joint, 1);
}

TEST(CoreSafety, StateFaults) {
  jc_limits_cfg c = lowered();
  jc_limit_out o;
  double q[JC_NJ] = {0, 0, 0, 0, 0, 0}, qd[JC_NJ] = {0, 0, 0, 0, 0, 0}, ref[JC_NJ] = {0, 0, 0, 0, 0, 0};
  qd[2] = 1.3;  // above 73.2 deg/s
  jc_limits_apply(&c, kZero, kZero, q, qd, ref, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_VELOCITY_LIMIT);
  EXPECT_EQ(o.fault_joint, 2);
  qd[2] = 0;
  q[4] = 2.1;
  ref[4] = 2.1;
  jc_limits_apply(&c, kZero, kZero, q, qd, ref, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_POSITION_LIMIT);
  EXPECT_EQ(o.fault_joint, 4);
  q[4] = 0;
  ref[4] = 0;
  ref[0] = 0.25;
  jc_limits_apply(&c, kZero, kZero, q, qd, ref, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TRACKING_LIMIT);
  EXPECT_EQ(o.fault_joint, 0);
  // check_state = false: the stop ramp still gets its clamped torques, no fault.
  jc_limits_apply(&c, kZero, kZero, q, qd, ref, false, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  q[3] = NAN;
  jc_limits_apply(&c, kZero, kZero, q, qd, nullptr, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONFINITE);
  EXPECT_EQ(o.fault_joint, 3);
}

TEST(CoreSafety, TaskTrackingDefaultsAndValidation) {
  jc_limits_cfg c;
  jc_limits_default(&c);
  EXPECT_DOUBLE_EQ(c.track_pos_err_max_m, 0.05);
  EXPECT_DOUBLE_EQ(c.track_rot_err_max_rad, 0.35);
  const double bad[] = {0.0, -0.01, NAN, INFINITY};
  for (double v : bad) {
    jc_limits_default(&c);
    c.track_pos_err_max_m = v;
    EXPECT_EQ(jc_limits_validate(&c), 6) << v;
    jc_limits_default(&c);
    c.track_rot_err_max_rad = v;
    EXPECT_EQ(jc_limits_validate(&c), 7) << v;
  }
  EXPECT_STREQ(jc_reason_name(JC_REASON_TASK_TRACKING_LIMIT), "TASK_TRACKING_LIMIT");
}

TEST(CoreSafety, TaskPositionErrorAboveTheLimitFaults) {
  jc_limits_cfg c = lowered();  // 0.05 m
  double prev[JC_NJ] = {1, 1, 1, 0.5, 0.5, 0.5};
  double in[JC_NJ] = {50, 1, 1, 0.5, 0.5, 0.5};
  jc_limit_out o;
  // Every component below the bound, the norm 0.052 m above it: the check is on the norm.
  jc_task_track tt = {{0.03, -0.03, 0.03}, 0.0};
  jc_limits_apply_task(&c, in, prev, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TASK_TRACKING_LIMIT);
  EXPECT_EQ(o.fault_joint, 0xFF);
  EXPECT_TRUE(o.flags & JC_LIM_TASK_TRACKING);
  EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[0], 1.3);  // still clamped (rate 0.3) while faulting
  // Norm 0.0485 m: below, no fault.
  tt = {{0.028, -0.028, 0.028}, 0.0};
  jc_limits_apply_task(&c, in, prev, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  EXPECT_FALSE(o.flags & JC_LIM_TASK_TRACKING);
  // The stop ramp (check_state = false) does not fault on it.
  tt = {{1.0, 0.0, 0.0}, 3.0};
  jc_limits_apply_task(&c, in, prev, kZero, kZero, nullptr, &tt, false, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  // No task input: exactly jc_limits_apply.
  jc_limit_out o2;
  jc_limits_apply_task(&c, in, prev, kZero, kZero, nullptr, nullptr, true, &o);
  jc_limits_apply(&c, in, prev, kZero, kZero, nullptr, true, &o2);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  EXPECT_EQ(o.flags, o2.flags);
  for (int j = 0; j < JC_NJ; ++j) EXPECT_DOUBLE_EQ(o.tau_cmd_Nm[j], o2.tau_cmd_Nm[j]) << j;
}

TEST(CoreSafety, TaskOrientationErrorAboveTheLimitFaults) {
  jc_limits_cfg c = lowered();  // 0.35 rad
  jc_limit_out o;
  jc_task_track tt = {{0.0, 0.0, 0.0}, 0.36};
  jc_limits_apply_task(&c, kZero, kZero, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TASK_TRACKING_LIMIT);
  EXPECT_TRUE(o.flags & JC_LIM_TASK_TRACKING);
  tt.rot_err_rad = 0.34;
  jc_limits_apply_task(&c, kZero, kZero, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  c.track_rot_err_max_rad = 0.3;
  jc_limits_apply_task(&c, kZero, kZero, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TASK_TRACKING_LIMIT);
  // A NaN pose error (e.g. FK of a NaN state) is NONFINITE, which outranks the rest.
  double qd[JC_NJ] = {0, 0, 5.0, 0, 0, 0};  // also too fast
  tt = {{0.0, NAN, 0.0}, 0.0};
  jc_limits_apply_task(&c, kZero, kZero, kZero, qd, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONFINITE);
  EXPECT_TRUE(o.flags & JC_LIM_STATE_NONFINITE);
  tt = {{0.0, 0.0, 0.0}, INFINITY};
  jc_limits_apply_task(&c, kZero, kZero, kZero, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONFINITE);
}

TEST(CoreSafety, WristFullTurnOnThePoseIsNoTaskFault) {
  // The task laws may end joints 4 and 6 a full turn away from the IK joint
  // path in the same flange pose. The pose error comes from the model's FK.
  jcm_d_model_t m;
  jcm_d_data_t d;
  ASSERT_EQ(jcm_d_dbl_init(&m, nullptr), JCM_OK);
  jcm_d_data_reset(&d);
  const double q_ref[JC_NJ] = {-1.2, 2.9, 1.1, -2.1, 1.4, 0.3};
  double q[JC_NJ];
  std::memcpy(q, q_ref, sizeof q);
  q[3] += 2.0 * M_PI;
  q[5] -= 2.0 * M_PI;
  double T[16], Tr[16], R[9], Rr[9], axis[3], theta = -1.0;
  jcm_d_dbl_fk(&m, &d, q, T);
  jcm_d_dbl_fk(&m, &d, q_ref, Tr);
  jc_task_track tt;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      R[3 * r + k] = T[4 * r + k];
      Rr[3 * r + k] = Tr[4 * r + k];
    }
    tt.pos_err_m[r] = Tr[4 * r + 3] - T[4 * r + 3];
  }
  jcm_d_dbl_angle_axis_error(&d, R, Rr, axis, &theta);
  tt.rot_err_rad = theta;
  ASSERT_LT(std::hypot(tt.pos_err_m[0], tt.pos_err_m[1], tt.pos_err_m[2]), 1e-9);
  ASSERT_LT(theta, 1e-6);
  ASSERT_GE(theta, 0.0);
  jc_limits_cfg c;  // defaults: the pose is outside lowered()'s soft position limits
  jc_limits_default(&c);
  jc_limit_out o;
  jc_limits_apply_task(&c, kZero, kZero, q, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_NONE);
  EXPECT_EQ(o.flags, 0u);
  // The joint check on the same state trips on joint 4 (2 pi > 0.35 rad) ...
  jc_limits_apply(&c, kZero, kZero, q, kZero, q_ref, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TRACKING_LIMIT);
  EXPECT_EQ(o.fault_joint, 3);
  // ... and a real pose error of the same joint, 0.4 rad on joint 6, is seen by the task check.
  q[5] += 0.4;
  jcm_d_dbl_fk(&m, &d, q, T);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) R[3 * r + k] = T[4 * r + k];
  jcm_d_dbl_angle_axis_error(&d, R, Rr, axis, &theta);
  EXPECT_NEAR(theta, 0.4, 1e-6);
  tt.rot_err_rad = theta;
  jc_limits_apply_task(&c, kZero, kZero, q, kZero, nullptr, &tt, true, &o);
  EXPECT_EQ(o.fault, JC_REASON_TASK_TRACKING_LIMIT);
}

TEST(CoreSafety, FuzzGarbageTorquesNeverLeaveTheLimits) {
  jc_limits_cfg c = lowered();
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 7);
  double prev[JC_NJ] = {0, 0, 0, 0, 0, 0};
  for (int it = 0; it < 200000; ++it) {
    double in[JC_NJ];
    for (int j = 0; j < JC_NJ; ++j) {
      switch (pick(rng)) {
        case 0: in[j] = NAN; break;
        case 1: in[j] = INFINITY; break;
        case 2: in[j] = -INFINITY; break;
        case 3: in[j] = 1e308 * u(rng); break;
        case 4: in[j] = std::numeric_limits<double>::denorm_min(); break;
        case 5: in[j] = 100 * u(rng); break;
        default: in[j] = prev[j] + u(rng); break;
      }
    }
    jc_limit_out o;
    jc_limits_apply(&c, in, prev, kZero, kZero, nullptr, false, &o);
    for (int j = 0; j < JC_NJ; ++j) {
      ASSERT_TRUE(std::isfinite(o.tau_cmd_Nm[j]));
      ASSERT_LE(std::fabs(o.tau_cmd_Nm[j]), c.tau_max_Nm[j]);
      ASSERT_LE(std::fabs(o.tau_cmd_Nm[j] - prev[j]), c.tau_rate_Nm_per_cycle[j] * (1 + 1e-12));
      if (!std::isfinite(in[j])) {
        ASSERT_EQ(o.fault, JC_REASON_NONFINITE);
      }
    }
    std::memcpy(prev, o.tau_cmd_Nm, sizeof prev);
  }
}

TEST(CoreSafety, GarbagePreviousCommandIsStillBounded) {
  jc_limits_cfg c = lowered();
  double prev[JC_NJ] = {NAN, 1e9, -1e9, INFINITY, 0, 0};
  double in[JC_NJ] = {1e9, 1e9, -1e9, 0, 0, 0};
  jc_limit_out o;
  jc_limits_apply(&c, in, prev, kZero, kZero, nullptr, false, &o);
  for (int j = 0; j < JC_NJ; ++j) EXPECT_LE(std::fabs(o.tau_cmd_Nm[j]), c.tau_max_Nm[j]);
}

TEST(CoreSafety, SupervisorLegalPathAndLog) {
  jc_supervisor sv;
  jc_supervisor_init(&sv);
  EXPECT_EQ(sv.state, JC_STATE_INIT);
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_DISCOVERY, JC_REASON_START, 0xFF, 1));
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_POSITION_HOLD, JC_REASON_DISCOVERED, 0xFF, 2));
  EXPECT_FALSE(jc_supervisor_goto(&sv, JC_STATE_RUNNING, JC_REASON_NONE, 0xFF, 3));  // skips TORQUE_ENTRY
  EXPECT_EQ(sv.rejected_transitions, 1u);
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_TORQUE_ENTRY, JC_REASON_POSE_OK, 0xFF, 4));
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_RUNNING, JC_REASON_TORQUE_MODE, 0xFF, 5));
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_FAULT, JC_REASON_COMM_LOSS, 3, 6));
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_FAULT, JC_REASON_STOP_DONE, 0xFF, 9));
  EXPECT_FALSE(jc_supervisor_goto(&sv, JC_STATE_SAFE, JC_REASON_STOP_DONE, 0xFF, 10));  // a fault stays
  EXPECT_EQ(sv.fault, JC_REASON_COMM_LOSS);
  EXPECT_EQ(sv.fault_joint, 3);
  ASSERT_EQ(sv.n_transitions, 6u);
  jc_transition t;
  ASSERT_TRUE(jc_supervisor_transition(&sv, 4, &t));
  EXPECT_EQ(t.from, JC_STATE_RUNNING);
  EXPECT_EQ(t.to, JC_STATE_FAULT);
  EXPECT_EQ(t.reason, JC_REASON_COMM_LOSS);
  EXPECT_EQ(t.cycle, 6u);
  EXPECT_FALSE(jc_supervisor_transition(&sv, 6, &t));
  EXPECT_STREQ(jc_state_name(JC_STATE_TORQUE_ENTRY), "TORQUE_ENTRY");
  EXPECT_STREQ(jc_reason_name(JC_REASON_MODE_FALLBACK), "MODE_FALLBACK");
  EXPECT_STREQ(jc_state_name(static_cast<jc_state>(99)), "?");
}

TEST(CoreSafety, SafeLeadsOnlyBackToInit) {
  jc_supervisor sv;
  jc_supervisor_init(&sv);
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_SAFE, JC_REASON_STOP_REQUEST, 0xFF, 1));
  for (int to = JC_STATE_DISCOVERY; to <= JC_STATE_FAULT; ++to) {
    EXPECT_FALSE(jc_supervisor_goto(&sv, static_cast<jc_state>(to), JC_REASON_START, 0xFF, 2)) << to;
  }
  EXPECT_TRUE(jc_supervisor_goto(&sv, JC_STATE_INIT, JC_REASON_OP_REARMED, 0xFF, 3));
  EXPECT_EQ(sv.state, JC_STATE_INIT);
}

TEST(CoreSafety, TransitionRingKeepsTheLatest) {
  jc_supervisor sv;
  jc_supervisor_init(&sv);
  jc_supervisor_goto(&sv, JC_STATE_FAULT, JC_REASON_BUS_IO, 0xFF, 0);
  for (uint64_t i = 1; i < 200; ++i) jc_supervisor_goto(&sv, JC_STATE_FAULT, JC_REASON_STOP_DONE, 0xFF, i);
  jc_transition t;
  EXPECT_FALSE(jc_supervisor_transition(&sv, 0, &t));  // overwritten
  ASSERT_TRUE(jc_supervisor_transition(&sv, 199, &t));
  EXPECT_EQ(t.cycle, 199u);
  ASSERT_TRUE(jc_supervisor_transition(&sv, 200 - JC_TRANSITION_LOG_LEN, &t));
  EXPECT_EQ(t.cycle, 200u - JC_TRANSITION_LOG_LEN);
  EXPECT_EQ(sv.fault, JC_REASON_BUS_IO);
}

TEST(CoreSafety, RecorderRingOrderOldestToNewest) {
  auto r = std::make_unique<jc_recorder>();
  jc_recorder_init(r.get());
  EXPECT_EQ(jc_recorder_count(r.get()), 0u);
  EXPECT_EQ(jc_recorder_at(r.get(), 0), nullptr);
  jc_cycle_record rec{};
  for (uint64_t i = 0; i < 10; ++i) {
    rec.cycle = i;
    jc_recorder_push(r.get(), &rec);
  }
  ASSERT_EQ(jc_recorder_count(r.get()), 10u);
  EXPECT_EQ(jc_recorder_at(r.get(), 0)->cycle, 0u);
  EXPECT_EQ(jc_recorder_at(r.get(), 9)->cycle, 9u);
  for (uint64_t i = 10; i < 1000; ++i) {
    rec.cycle = i;
    jc_recorder_push(r.get(), &rec);
  }
  ASSERT_EQ(jc_recorder_count(r.get()), JC_RECORDER_LEN);
  for (size_t i = 0; i < JC_RECORDER_LEN; ++i)
    ASSERT_EQ(jc_recorder_at(r.get(), i)->cycle, 1000u - JC_RECORDER_LEN + i);
  EXPECT_EQ(jc_recorder_at(r.get(), JC_RECORDER_LEN), nullptr);
}
