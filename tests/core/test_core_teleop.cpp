// Teleoperation generator (jaco/teleop.h): eq 6.1/6.2 with the dead band, the mode machine of
// Fig 6.4 on counted presses, stale input, the acceleration limits, the workspace box, the
// joint-limit margins, the orientation on SO(3), the joint reference against the pose
// reference, and the fingers. Everything runs on the double model, 2 ms cycles.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <random>

#include "harness.hpp"

extern "C" {
#include "jaco/control.h"
#include "jaco/model.h"
#include "jaco/teleop.h"
#include "teleop_internal.h"  // the quaternion helpers, tested on their own
}

namespace {

constexpr double kDt = 0.002;
constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kDtNs = 2000000;
constexpr double kHomeRobotDeg[6] = {275, 167.5, 57.5, 240.7, 82.7, 75.6};  // hostsim's start

double norm3(const double *v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Angle of R_a^T R_b.
double rot_angle(const double Ra[9], const double Rb[9]) {
  double tr = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) tr += Ra[3 * r + c] * Rb[3 * r + c];
  return std::acos(std::clamp((tr - 1.0) / 2.0, -1.0, 1.0));
}

void rodrigues(const double axis[3], double th, double R[9]) {
  const double n = norm3(axis), x = axis[0] / n, y = axis[1] / n, z = axis[2] / n;
  const double c = std::cos(th), s = std::sin(th), C = 1 - c;
  const double M[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
                       y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
                       z * x * C - y * s, z * y * C + x * s, c + z * z * C};
  std::memcpy(R, M, sizeof M);
}

void matmul3(const double A[9], const double B[9], double C[9]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += A[3 * r + k] * B[3 * k + c];
      C[3 * r + c] = s;
    }
}

class Teleop : public ::testing::Test {
 protected:
  jc_model_t model{};
  jc_model_data_t data{};
  jc_ctrl_model cm{};
  jc_tp_cfg cfg{};
  jc_tp tp{};
  jc_reference ref{};
  jc_tp_input in{};
  double q0[6]{}, q_min[6]{}, q_max[6]{};
  int64_t now = 1000000000;

  void SetUp() override {
    ASSERT_EQ(jc_model_init(&model, JC_MODEL_SCALAR_DOUBLE, nullptr), JCM_OK);
    jc_model_data_reset(&data, JC_MODEL_SCALAR_DOUBLE);
    cm = {&model, &data};
    jc_model_robot_deg_to_dh_rad(&data, kHomeRobotDeg, q0);
    jc_tp_cfg_default(&cfg);
    // The cycle counts of these tests were worked out at 1 m/s^2 and 5 rad/s^2 (the
    // limits scale every ramp; the defaults are slower for what the actuators follow).
    cfg.a_max_m_s2 = 1.0;
    cfg.alpha_max_rad_s2 = 5.0;
    for (int j = 0; j < 6; ++j) {
      q_min[j] = -174.0;
      q_max[j] = 174.0;
    }
    in.connected = true;
  }
  // The joint speed cap (JointSpeedCapScalesTheTwist) is out of the way by default, so
  // the other tests see eq 6.1 and the limits they test on their own.
  bool real_speed_limits = false;
  void start() {
    ASSERT_EQ(jc_tp_init(&tp, &cfg, q_min, q_max), JC_CTRL_OK);
    if (!real_speed_limits) {
      const double huge[6] = {1e3, 1e3, 1e3, 1e3, 1e3, 1e3};
      ASSERT_EQ(jc_tp_set_joint_speed_limits(&tp, huge), JC_CTRL_OK);
    }
    jc_tp_start(&tp, &cm, q0);
    ASSERT_TRUE(tp.started);
  }
  void set_axes(std::initializer_list<int32_t> a) {
    int i = 0;
    for (int32_t v : a) in.axis[i++] = v;
  }
  void axes_zero() { std::memset(in.axis, 0, sizeof in.axis); }
  // One cycle with a fresh sample (event time = now).
  void step() {
    now += kDtNs;
    in.t_ns = now;
    jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  }
  void press(unsigned b) {
    ++in.presses[b];
    step();
  }
  // FK(q_ref) against the pose reference: position (m) and rotation (rad).
  void consistency(double *pos, double *rot) {
    double T[16], R[9], Rd[9];
    jc_model_fk(&model, &data, tp.q_ref_rad, T);
    double e[3];
    for (int r = 0; r < 3; ++r) {
      e[r] = T[4 * r + 3] - ref.x_m[r];
      for (int c = 0; c < 3; ++c) R[3 * r + c] = T[4 * r + c];
    }
    std::memcpy(Rd, ref.R_base_ee, sizeof Rd);
    *pos = norm3(e);
    *rot = rot_angle(R, Rd);
  }
};

double qnorm(const double q[4]) { return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]); }

}  // namespace

// ---------------------------------------------------------------- Fig 6.4
TEST(TeleopFsm, EveryTransitionOfFig64) {
  const jc_tp_mode F = JC_TP_MODE_FREE, T = JC_TP_MODE_TRANSLATION, R = JC_TP_MODE_ROTATION,
                   H = JC_TP_MODE_FINGERS;
  jc_tp_mode before = F;
  // Button 2 (index 1) cycles the motion modes.
  EXPECT_EQ(jc_tp_fsm(F, &before, 1), T);
  EXPECT_EQ(jc_tp_fsm(T, &before, 1), R);
  EXPECT_EQ(jc_tp_fsm(R, &before, 1), F);
  EXPECT_EQ(before, F);  // cycling does not touch the remembered mode
  // Button 1 (index 0) from each motion mode enters FINGERS and remembers the mode.
  for (jc_tp_mode m : {F, T, R}) {
    before = H;
    EXPECT_EQ(jc_tp_fsm(m, &before, 0), H) << jc_tp_mode_name(m);
    EXPECT_EQ(before, m);
  }
  // In FINGERS either button returns to the remembered mode, not the next one.
  for (jc_tp_mode m : {F, T, R})
    for (unsigned b : {0u, 1u}) {
      before = m;
      EXPECT_EQ(jc_tp_fsm(H, &before, b), m) << jc_tp_mode_name(m) << " button " << b + 1;
      EXPECT_EQ(before, m);
    }
  // Not a button of Fig 6.4: nothing happens.
  before = T;
  EXPECT_EQ(jc_tp_fsm(R, &before, 2), R);
  EXPECT_EQ(jc_tp_fsm(H, &before, 7), H);
  EXPECT_STREQ(jc_tp_mode_name(H), "FINGERS");
}

TEST_F(Teleop, PressesDriveTheFsmThroughTheStep) {
  start();
  in.presses[0] = 5;
  in.presses[1] = 7;
  step();  // baseline only
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  EXPECT_EQ(tp.n_transitions, 0u);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  press(0);
  EXPECT_EQ(tp.mode, JC_TP_MODE_FINGERS);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);  // back, not on to FREE
  press(0);
  press(0);
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  EXPECT_EQ(tp.n_transitions, 7u);
  // Three presses of button 2 counted between two cycles: all three act, in order.
  in.presses[1] += 3;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  EXPECT_EQ(tp.n_transitions, 10u);
  in.presses[1] += 2;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
}

TEST_F(Teleop, ButtonCountersWrapAndBaselines) {
  start();
  in.presses[1] = 0xFFFFFFFFu;
  step();  // baseline: a counter near the wrap, no press
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  in.presses[1] = 0u;  // +1 across the wrap
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
  in.presses[1] = 1u;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  // A counter that goes back (a new device: 4 billion "presses") only rebaselines.
  in.presses[1] = 0u;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  in.presses[1] = 1000u;  // a jump no hand makes in 2 ms
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  press(1);  // counting resumes from the new baseline
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  // Disconnected, then back with other counts: the first sample is a baseline.
  in.connected = false;
  in.presses[1] = 50;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  in.connected = true;
  in.presses[1] = 52;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
  // No sample at all (NULL) also forgets the baseline.
  now += kDtNs;
  jc_tp_step(&tp, &cm, nullptr, now, kDt, &ref);
  in.presses[1] += 1;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
  // jc_tp_start makes the next sample a baseline whatever came before.
  jc_tp_start(&tp, &cm, q0);
  in.presses[0] += 1;
  in.presses[1] += 1;
  step();
  EXPECT_EQ(tp.mode, JC_TP_MODE_FREE);
  // A press in a sample too old to move the arm still counts (presses are never lost).
  in.presses[1] += 1;
  now += kDtNs;
  in.t_ns = now - cfg.input_max_age_ns - 1;
  jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  EXPECT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
}

TEST_F(Teleop, StartModeFromConfig) {
  cfg.start_mode = JC_TP_MODE_ROTATION;
  start();
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  step();
  press(0);
  EXPECT_EQ(tp.mode, JC_TP_MODE_FINGERS);
  press(0);
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  cfg.start_mode = JC_TP_MODE_FINGERS;  // the hand has no mode to return to
  EXPECT_EQ(jc_tp_cfg_check(&cfg), JC_CTRL_ERR_PARAMS);
}

// ---------------------------------------------------------------- eq 6.1 / 6.2
TEST(TeleopScale, Eq61Numbers) {
  jc_tp_cfg c;
  jc_tp_cfg_default(&c);
  double tw[6];
  int32_t ax[6] = {350, 0, 0, 350, 0, 0};
  EXPECT_EQ(jc_tp_scale(&c, ax, tw), 0u);
  EXPECT_DOUBLE_EQ(tw[0], 0.2);  // v_Rm at S_m
  EXPECT_DOUBLE_EQ(tw[3], 1.0);  // mu_Rm at S_m
  // S = 175: eq 6.1 alone gives 0.1; the dead band (5 % = 17.5) rescales it to
  // (175 - 17.5) / (350 - 17.5) * 0.2 = 0.0947368...
  ax[0] = 175;
  ax[3] = -175;
  jc_tp_scale(&c, ax, tw);
  EXPECT_NEAR(tw[0], 0.2 * 157.5 / 332.5, 1e-15);
  EXPECT_NEAR(tw[0], 0.094736842105263, 1e-12);
  EXPECT_NEAR(tw[3], -157.5 / 332.5, 1e-15);
  // Without a dead band eq 6.1 is the rule of three exactly.
  c.dead_band = 0.0;
  jc_tp_scale(&c, ax, tw);
  EXPECT_DOUBLE_EQ(tw[0], 0.1);
  EXPECT_DOUBLE_EQ(tw[3], -0.5);
}

TEST(TeleopScale, Eq62Permutation) {
  jc_tp_cfg c;
  jc_tp_cfg_default(&c);
  // device axis (x y z rx ry rz) -> reference axis (vx vy vz wx wy wz), eq 6.2.
  const int expect_ref[6] = {0, 2, 1, 3, 5, 4};
  for (int dev = 0; dev < 6; ++dev)
    for (int32_t sgn : {1, -1}) {
      int32_t ax[6] = {0, 0, 0, 0, 0, 0};
      ax[dev] = 300 * sgn;
      double tw[6];
      jc_tp_scale(&c, ax, tw);
      for (int i = 0; i < 6; ++i) {
        if (i == expect_ref[dev])
          EXPECT_GT(tw[i] * sgn, 0.0) << "device axis " << dev;
        else
          EXPECT_EQ(tw[i], 0.0) << "device axis " << dev << " leaked into " << i;
      }
    }
  // The sign of the configuration flips a reference axis.
  c.sign[2] = -1;
  int32_t ax[6] = {0, 300, 0, 0, 0, 0};
  double tw[6];
  jc_tp_scale(&c, ax, tw);
  EXPECT_LT(tw[2], 0.0);
}

TEST(TeleopScale, DeadBandIsContinuous) {
  jc_tp_cfg c;
  jc_tp_cfg_default(&c);
  double tw[6];
  int32_t ax[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(jc_tp_scale(&c, ax, tw), 0u);  // at rest: no flag
  ax[0] = 17;                              // inside the band (17.5)
  EXPECT_EQ(jc_tp_scale(&c, ax, tw), (uint32_t)JC_TP_F_DEADBAND);
  EXPECT_EQ(tw[0], 0.0);
  // Just above the edge the output is as small as the step of the input: no jump.
  ax[0] = 18;
  jc_tp_scale(&c, ax, tw);
  EXPECT_GT(tw[0], 0.0);
  EXPECT_NEAR(tw[0], 0.5 / 332.5 * 0.2, 1e-15);
  // Monotone with bounded slope across the whole range (continuity at the edge).
  double prev = 0.0, worst_step = 0.0;
  for (int32_t cnt = 0; cnt <= 350; ++cnt) {
    int32_t a[6] = {cnt, 0, 0, 0, 0, 0};
    jc_tp_scale(&c, a, tw);
    EXPECT_GE(tw[0], prev);
    worst_step = std::max(worst_step, tw[0] - prev);
    prev = tw[0];
  }
  EXPECT_LE(worst_step, 1.0 / 332.5 * 0.2 + 1e-15);  // one count never moves more than 1/332.5
  EXPECT_DOUBLE_EQ(prev, 0.2);
}

TEST(TeleopScale, SaturatesWithoutOverflow) {
  jc_tp_cfg c;
  jc_tp_cfg_default(&c);
  double tw[6];
  int32_t ax[6] = {INT32_MAX, INT32_MIN, 351, -351, INT32_MIN, INT32_MAX};
  const uint32_t f = jc_tp_scale(&c, ax, tw);
  EXPECT_TRUE(f & JC_TP_F_SATURATED);
  EXPECT_DOUBLE_EQ(tw[0], 0.2);
  EXPECT_DOUBLE_EQ(tw[2], -0.2);  // device y -> vz
  EXPECT_DOUBLE_EQ(tw[1], 0.2);   // device z -> vy
  EXPECT_DOUBLE_EQ(tw[3], -1.0);
  EXPECT_DOUBLE_EQ(tw[5], -1.0);  // device ry -> wz
  EXPECT_DOUBLE_EQ(tw[4], 1.0);
  int32_t ok[6] = {350, -350, 0, 0, 0, 0};
  EXPECT_EQ(jc_tp_scale(&c, ok, tw) & JC_TP_F_SATURATED, 0u);
}

// ---------------------------------------------------------------- start and reference
TEST_F(Teleop, StartsAtFkAtRest) {
  start();
  double T[16], R[9];
  jc_model_fk(&model, &data, q0, T);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[3 * r + c] = T[4 * r + c];
  step();
  EXPECT_TRUE(ref.task_valid);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(ref.x_m[r], T[4 * r + 3], 1e-12);
    EXPECT_EQ(ref.v_m_s[r], 0.0);
    EXPECT_EQ(ref.w_rad_s[r], 0.0);
  }
  EXPECT_LT(rot_angle(R, ref.R_base_ee), 1e-7);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(ref.q_rad[j], q0[j], 1e-9);
    EXPECT_NEAR(ref.qd_rad_s[j], 0.0, 1e-6);
  }
  double eul[3], Re[9];
  jc_model_R_to_euler_xyz(&data, R, eul);
  jc_model_euler_xyz_to_R(&data, ref.euler_xyz_rad, Re);
  EXPECT_LT(rot_angle(Re, ref.R_base_ee), 1e-9);
  EXPECT_NEAR(qnorm(tp.quat), 1.0, 1e-15);
}

TEST_F(Teleop, InitRejectsBadArguments) {
  EXPECT_EQ(jc_tp_init(nullptr, &cfg, q_min, q_max), JC_CTRL_ERR_NULL);
  EXPECT_EQ(jc_tp_init(&tp, &cfg, nullptr, q_max), JC_CTRL_ERR_NULL);
  double bad[6];
  std::memcpy(bad, q_max, sizeof bad);
  bad[3] = q_min[3];
  EXPECT_EQ(jc_tp_init(&tp, &cfg, q_min, bad), JC_CTRL_ERR_PARAMS);
  bad[3] = NAN;
  EXPECT_EQ(jc_tp_init(&tp, &cfg, q_min, bad), JC_CTRL_ERR_PARAMS);
  jc_tp_cfg c = cfg;
  c.map[1] = 0;  // not a permutation
  EXPECT_EQ(jc_tp_init(&tp, &c, q_min, q_max), JC_CTRL_ERR_PARAMS);
  // Never started: the reference is NaN (refused downstream), never a pose at the origin.
  ASSERT_EQ(jc_tp_init(&tp, &cfg, q_min, q_max), JC_CTRL_OK);
  step();
  EXPECT_TRUE(std::isnan(ref.q_rad[0]));
  EXPECT_FALSE(ref.task_valid);
  // A start pose that is not finite does not start.
  double qn[6];
  std::memcpy(qn, q0, sizeof qn);
  qn[2] = NAN;
  jc_tp_start(&tp, &cm, qn);
  EXPECT_FALSE(tp.started);
}

// ---------------------------------------------------------------- staleness
TEST_F(Teleop, StaleInputReadsZero) {
  start();
  set_axes({350, 0, 0, 0, 0, 0});
  auto step_age = [&](int64_t age) {
    now += kDtNs;
    in.t_ns = now - age;
    jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  };
  step_age(cfg.input_max_age_ns);  // exactly the limit: still fresh
  EXPECT_FALSE(tp.flags & JC_TP_F_STALE);
  EXPECT_GT(tp.twist_cmd[0], 0.19);
  step_age(cfg.input_max_age_ns - 1);
  EXPECT_FALSE(tp.flags & JC_TP_F_STALE);
  step_age(cfg.input_max_age_ns + 1);  // just beyond
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  EXPECT_EQ(tp.twist_cmd[0], 0.0);
  step_age(-cfg.input_max_age_ns - 1);  // from the future
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  EXPECT_EQ(tp.twist_cmd[0], 0.0);
  step_age(-cfg.input_max_age_ns / 2);  // a little ahead (another clock's jitter): fresh
  EXPECT_FALSE(tp.flags & JC_TP_F_STALE);
  // Extreme clocks do not overflow into "fresh".
  now = INT64_MAX - kDtNs;
  in.t_ns = INT64_MIN;
  jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  now = INT64_MIN / 2;
  in.t_ns = INT64_MAX;
  jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  now = 5000000000;
  in.connected = false;
  step();
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  EXPECT_EQ(tp.twist_cmd[0], 0.0);
  in.connected = true;
  now += kDtNs;
  jc_tp_step(&tp, &cm, nullptr, now, kDt, &ref);
  EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
  EXPECT_GE(tp.n_stale, 5u);
}

// A reference at full speed whose input goes stale decelerates at a_max and stops.
TEST_F(Teleop, StaleInputDeceleratesAndStops) {
  start();
  set_axes({350, 0, 0, 0, 0, 0});  // device x -> vx
  for (int k = 0; k < 200; ++k) step();
  ASSERT_NEAR(tp.v_m_s[0], 0.2, 1e-12);
  const int64_t t_last = now;
  double prev = norm3(tp.v_m_s);
  int k_stop = -1;
  for (int k = 0; k < 400; ++k) {
    now += kDtNs;
    in.t_ns = t_last;  // the daemon sent nothing since
    jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
    const double v = norm3(tp.v_m_s);
    const bool stale = (tp.flags & JC_TP_F_STALE) != 0;
    if (now - t_last <= cfg.input_max_age_ns) {
      EXPECT_FALSE(stale);
      EXPECT_NEAR(v, 0.2, 1e-12);  // still fresh: the speed is held
    } else {
      EXPECT_TRUE(stale);
      EXPECT_LE(prev - v, cfg.a_max_m_s2 * kDt + 1e-12);
      EXPECT_LE(v, prev);
      if (v == 0.0 && k_stop < 0) k_stop = k;
    }
    prev = v;
  }
  // 125 fresh cycles (250 ms), then 0.2 / (1 m/s^2 * 2 ms) = 100 cycles of braking.
  EXPECT_EQ(k_stop, 125 + 100 - 1);
  const double x = ref.x_m[0];
  for (int k = 0; k < 10; ++k) {
    now += kDtNs;
    jc_tp_step(&tp, &cm, &in, now, kDt, &ref);
  }
  EXPECT_EQ(ref.x_m[0], x);
}

// The sample holds integers only, so no NaN can come in; a period that is not a number
// (or not positive) is the only non-finite input, and it leaves the reference standing.
TEST_F(Teleop, NonFinitePeriodHoldsTheReference) {
  start();
  set_axes({350, 350, 350, 350, 350, 350});
  for (int k = 0; k < 50; ++k) step();
  const double x = ref.x_m[0];
  for (double dt : {(double)NAN, -kDt, 0.0, (double)INFINITY}) {
    now += kDtNs;
    in.t_ns = now;
    jc_tp_step(&tp, &cm, &in, now, dt, &ref);
    EXPECT_TRUE(tp.flags & JC_TP_F_STALE);
    EXPECT_EQ(ref.x_m[0], x);
    for (int j = 0; j < 6; ++j) EXPECT_TRUE(std::isfinite(ref.q_rad[j]));
    EXPECT_TRUE(std::isfinite(ref.v_m_s[0]));
  }
}

// ---------------------------------------------------------------- limits
TEST_F(Teleop, AccelerationLimitCycleByCycle) {
  start();
  double v_prev[3] = {0, 0, 0}, w_prev[3] = {0, 0, 0}, worst_a = 0, worst_al = 0;
  bool saw_accel = false;
  auto check = [&]() {
    double dv[3], dw[3];
    for (int i = 0; i < 3; ++i) {
      dv[i] = tp.v_m_s[i] - v_prev[i];
      dw[i] = tp.w_rad_s[i] - w_prev[i];
    }
    worst_a = std::max(worst_a, norm3(dv) / kDt);
    worst_al = std::max(worst_al, norm3(dw) / kDt);
    EXPECT_LE(norm3(dv), cfg.a_max_m_s2 * kDt * (1 + 1e-12));
    EXPECT_LE(norm3(dw), cfg.alpha_max_rad_s2 * kDt * (1 + 1e-12));
    // a / wd in the reference are the change of the velocity over the period.
    EXPECT_NEAR(ref.a_m_s2[0], dv[0] / kDt, 1e-9);
    EXPECT_NEAR(ref.wd_rad_s2[2], dw[2] / kDt, 1e-9);
    std::memcpy(v_prev, tp.v_m_s, sizeof v_prev);
    std::memcpy(w_prev, tp.w_rad_s, sizeof w_prev);
    saw_accel = saw_accel || (tp.flags & JC_TP_F_ACCEL);
  };
  // Full deflection steps, reversals, releases.
  const int32_t seq[][6] = {{350, 0, 0, 0, 0, 0},   {-350, 0, 0, 0, 0, 0}, {0, 350, -350, 0, 0, 0},
                            {0, 0, 0, 350, 0, 0},   {0, 0, 0, -350, 350, 0}, {350, 350, 350, 350, 350, 350},
                            {-350, -350, -350, -350, -350, -350}, {0, 0, 0, 0, 0, 0}};
  for (const auto &a : seq) {
    std::memcpy(in.axis, a, sizeof in.axis);
    for (int k = 0; k < 150; ++k) {
      step();
      check();
    }
  }
  EXPECT_TRUE(saw_accel);
  std::printf("worst |a| %.6f m/s^2 (limit %.1f), worst |alpha| %.6f rad/s^2 (limit %.1f)\n", worst_a,
              cfg.a_max_m_s2, worst_al, cfg.alpha_max_rad_s2);
  // The limit is reached, not just respected by standing still.
  EXPECT_GT(worst_a, 0.99 * cfg.a_max_m_s2);
}

// Random deflections (the INT32 extremes included) and mode presses, in a box of +-10 cm
// around the start so that its faces are met often. SEED=n picks another sequence.
TEST_F(Teleop, FuzzNeverExceedsTheSpeedLimits) {
  double T[16];
  jc_model_fk(&model, &data, q0, T);
  for (int r = 0; r < 3; ++r) {
    cfg.box_min_m[r] = T[4 * r + 3] - 0.1;
    cfg.box_max_m[r] = T[4 * r + 3] + 0.1;
  }
  start();
  std::mt19937 rng(std::getenv("SEED") ? std::atoi(std::getenv("SEED")) : 14);
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_int_distribution<int32_t> small(-400, 400);
  std::uniform_int_distribution<int32_t> any(INT32_MIN, INT32_MAX);
  double worst_v = 0, worst_w = 0, v_prev[3] = {0, 0, 0}, worst_dv = 0, worst_pe = 0, worst_re = 0;
  for (int k = 0; k < 40000; ++k) {
    if (k % 200 == 0)
      for (int i = 0; i < 6; ++i) {
        const int p = pick(rng);
        in.axis[i] = p == 0 ? INT32_MAX : p == 1 ? INT32_MIN : p == 2 ? any(rng) : p == 3 ? 0 : small(rng);
      }
    if (k % 1000 == 0) ++in.presses[pick(rng) % 2];
    step();
    worst_v = std::max(worst_v, norm3(ref.v_m_s));
    worst_w = std::max(worst_w, norm3(ref.w_rad_s));
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::fabs(ref.v_m_s[i]), cfg.v_max_m_s + 1e-12);
      ASSERT_LE(std::fabs(ref.w_rad_s[i]), cfg.w_max_rad_s + 1e-12);
    }
    ASSERT_LE(norm3(ref.v_m_s), cfg.v_max_m_s + 1e-12);
    ASSERT_LE(norm3(ref.w_rad_s), cfg.w_max_rad_s + 1e-12);
    ASSERT_TRUE(std::isfinite(ref.x_m[0] + ref.x_m[1] + ref.x_m[2]));
    for (int j = 0; j < 6; ++j) ASSERT_TRUE(std::isfinite(ref.q_rad[j]) && std::isfinite(ref.qd_rad_s[j]));
    ASSERT_NEAR(qnorm(tp.quat), 1.0, 1e-12);
    for (int i = 0; i < 3; ++i) {
      ASSERT_GE(ref.x_m[i], cfg.box_min_m[i] - 1e-12);
      ASSERT_LE(ref.x_m[i], cfg.box_max_m[i] + 1e-12);
    }
    double dv[3] = {tp.v_m_s[0] - v_prev[0], tp.v_m_s[1] - v_prev[1], tp.v_m_s[2] - v_prev[2]};
    worst_dv = std::max(worst_dv, norm3(dv) / kDt);
    double pe, re;
    consistency(&pe, &re);
    worst_pe = std::max(worst_pe, pe);
    worst_re = std::max(worst_re, re);
    // The box brakes within the limit too; only the lag governor may cut the velocity.
    if (!(tp.flags & JC_TP_F_LAG)) {
      ASSERT_LE(norm3(dv), cfg.a_max_m_s2 * kDt * (1 + 1e-9)) << "cycle " << k << " flags " << tp.flags;
    }
    std::memcpy(v_prev, tp.v_m_s, sizeof v_prev);
  }
  std::printf("fuzz: worst |v| %.6f m/s, |w| %.6f rad/s, |a| %.4f m/s^2, box steps %u, margin steps %u, "
              "lag steps %u, FK(q_ref) vs pose %.3f mm %.3f deg\n",
              worst_v, worst_w, worst_dv, tp.n_box, tp.n_margin, tp.n_lag, worst_pe * 1e3, worst_re * 180 / M_PI);
  EXPECT_GT(worst_v, 0.19);  // the fuzz did reach the limits
  EXPECT_GT(tp.n_box, 100u);  // and the box
  EXPECT_GT(worst_w, 0.95);
}

// Each face of a box around the start pose: driven into at full speed the reference brakes,
// stops on the face, never crosses it, and can move back.
TEST_F(Teleop, WorkspaceBoxEveryFace) {
  double T[16];
  jc_model_fk(&model, &data, q0, T);
  // device axis driving base axis i: x -> vx, z -> vy, y -> vz
  const int dev_of[3] = {0, 2, 1};
  for (int i = 0; i < 3; ++i)
    for (int dir : {1, -1}) {
      for (int r = 0; r < 3; ++r) {
        cfg.box_min_m[r] = T[4 * r + 3] - 0.03;
        cfg.box_max_m[r] = T[4 * r + 3] + 0.03;
      }
      start();
      const double face = dir > 0 ? cfg.box_max_m[i] : cfg.box_min_m[i];
      axes_zero();
      in.axis[dev_of[i]] = 350 * dir;
      double v_prev[3] = {0, 0, 0};
      bool saw_box = false;
      for (int k = 0; k < 500; ++k) {
        step();
        ASSERT_LE(dir * (ref.x_m[i] - face), 1e-12) << "axis " << i << " dir " << dir << " cycle " << k;
        double dv[3] = {tp.v_m_s[0] - v_prev[0], tp.v_m_s[1] - v_prev[1], tp.v_m_s[2] - v_prev[2]};
        EXPECT_LE(norm3(dv), cfg.a_max_m_s2 * kDt * (1 + 1e-9)) << "braking into the face, cycle " << k;
        std::memcpy(v_prev, tp.v_m_s, sizeof v_prev);
        saw_box = saw_box || (tp.flags & JC_TP_F_BOX);
      }
      EXPECT_TRUE(saw_box);
      EXPECT_GT(tp.n_box, 0u);
      EXPECT_NEAR(ref.x_m[i], face, 1e-9) << "stops on the face";
      EXPECT_EQ(ref.v_m_s[i], 0.0);
      // The joint reference stays with it (no drift through the face).
      double pe, re;
      consistency(&pe, &re);
      EXPECT_LT(pe, 1e-4);
      // And back.
      in.axis[dev_of[i]] = -350 * dir;
      for (int k = 0; k < 50; ++k) step();
      EXPECT_LT(dir * (ref.x_m[i] - face), -0.001);
    }
}

// A reference already faster than the braking allows (set by hand) still does not cross a
// face: the last step ends on it.
TEST_F(Teleop, BoxHoldsAReferenceTooFastToBrake) {
  double T[16];
  jc_model_fk(&model, &data, q0, T);
  cfg.box_max_m[2] = T[11] + 0.001;
  start();
  tp.v_m_s[2] = 0.2;  // 1 mm from the face at 0.2 m/s: 20 mm of braking needed
  set_axes({0, 350, 0, 0, 0, 0});  // device y -> vz, into the face
  bool saw_box = false;
  for (int k = 0; k < 100; ++k) {
    step();
    ASSERT_LE(ref.x_m[2], cfg.box_max_m[2] + 1e-12) << k;
    saw_box = saw_box || (tp.flags & JC_TP_F_BOX);
  }
  EXPECT_TRUE(saw_box);
  EXPECT_NEAR(ref.x_m[2], cfg.box_max_m[2], 1e-12);
  EXPECT_EQ(tp.v_m_s[2], 0.0);
}

TEST_F(Teleop, StartOutsideTheBoxOnlyMovesBack) {
  double T[16];
  jc_model_fk(&model, &data, q0, T);
  cfg.box_max_m[0] = T[3] - 0.05;  // the start pose is 5 cm beyond +x
  cfg.box_min_m[0] = cfg.box_max_m[0] - 0.5;
  start();
  set_axes({350, 0, 0, 0, 0, 0});
  for (int k = 0; k < 200; ++k) {
    step();
    ASSERT_LE(ref.x_m[0], T[3] + 1e-12);
  }
  EXPECT_NEAR(ref.x_m[0], T[3], 1e-9);
  set_axes({-350, 0, 0, 0, 0, 0});
  for (int k = 0; k < 200; ++k) step();
  EXPECT_LT(ref.x_m[0], T[3] - 0.02);
}

// Tight soft limits around the start pose: whatever is commanded, no joint of q_ref enters
// its margin; and from the margin the reference can move away.
TEST_F(Teleop, JointLimitMargins) {
  const double room = 0.08;  // rad between the start and each margin
  for (int j = 0; j < 6; ++j) {
    q_min[j] = q0[j] - room - cfg.joint_margin_rad;
    q_max[j] = q0[j] + room + cfg.joint_margin_rad;
  }
  const int32_t drives[][6] = {{350, 0, 0, 0, 0, 0}, {0, 350, 0, 0, 0, 0}, {0, 0, 350, 0, 0, 0},
                               {0, 0, 0, 350, 0, 0}, {0, 0, 0, 0, 350, 0}, {0, 0, 0, 0, 0, 350}};
  int reached = 0;
  for (const auto &d : drives)
    for (int sgn : {1, -1}) {
      start();
      for (int i = 0; i < 6; ++i) in.axis[i] = d[i] * sgn;
      bool saw = false;
      for (int k = 0; k < 1500; ++k) {
        step();
        for (int j = 0; j < 6; ++j) {
          ASSERT_GE(tp.q_ref_rad[j], q_min[j] + cfg.joint_margin_rad - 1e-12) << "joint " << j;
          ASSERT_LE(tp.q_ref_rad[j], q_max[j] - cfg.joint_margin_rad + 1e-12) << "joint " << j;
        }
        saw = saw || (tp.flags & JC_TP_F_MARGIN);
      }
      if (!saw) continue;
      ++reached;
      EXPECT_GT(tp.n_margin, 0u);
      // Stopped by the margin (the pose stands), and consistent with the joints.
      const double p_stop[3] = {ref.x_m[0], ref.x_m[1], ref.x_m[2]};
      double pe, re;
      consistency(&pe, &re);
      EXPECT_LT(pe, 2e-3);
      EXPECT_LT(re, 1.0 * M_PI / 180.0);
      // Reverse: it moves away.
      for (int i = 0; i < 6; ++i) in.axis[i] = -d[i] * sgn;
      double speed = 0;
      for (int k = 0; k < 150; ++k) {
        step();
        speed = std::max(speed, norm3(tp.w_rad_s) + norm3(tp.v_m_s));
      }
      double mv[3] = {ref.x_m[0] - p_stop[0], ref.x_m[1] - p_stop[1], ref.x_m[2] - p_stop[2]};
      EXPECT_GT(speed, 0.05) << "the reference stays stuck at the margin";
      if (d[0] + d[1] + d[2] != 0) {
        EXPECT_GT(norm3(mv), 1e-3);
      }
    }
  std::printf("margins: %d of 12 drives reached a margin\n", reached);
  EXPECT_GE(reached, 10);
}

// A start pose already inside a margin: that joint may not go deeper, only back out.
TEST_F(Teleop, StartInsideAMarginOnlyMovesOut) {
  const int jm = 0;  // the base joint: every translation in the base xy plane moves it
  q_max[jm] = q0[jm] + 0.5 * cfg.joint_margin_rad;
  start();
  double q_lo = q0[jm];
  bool out = false;
  for (int32_t sgn : {1, -1})
    for (int dev : {0, 2}) {
      axes_zero();
      in.axis[dev] = 300 * sgn;
      for (int k = 0; k < 200; ++k) {
        step();
        ASSERT_LE(tp.q_ref_rad[jm], q0[jm] + 1e-12) << "deeper into the margin";
        q_lo = std::min(q_lo, tp.q_ref_rad[jm]);
      }
      out = out || q_lo < q0[jm] - 0.01;
      jc_tp_start(&tp, &cm, q0);
    }
  EXPECT_TRUE(out) << "never moved back out of the margin";
}

// ---------------------------------------------------------------- SO(3)
// The integrator itself: 10^5 steps of a constant w stay a unit quaternion and turn by
// |w| T about w exactly (rotations about one axis commute).
TEST(TeleopSo3, QuaternionIntegratorOverLongRuns) {
  const double R0[9] = {0, -1, 0, 0, 0, -1, 1, 0, 0};  // some rotation
  double q[4];
  jc_tp_quat_from_R(R0, q);
  double Rq[9];
  jc_tp_quat_to_R(q, Rq);
  EXPECT_LT(rot_angle(R0, Rq), 1e-12);
  const double w[3] = {0.3, -0.5, 0.8};
  const int N = 100000;
  double worst_norm = 0;
  for (int k = 0; k < N; ++k) {
    jc_tp_quat_integrate(q, w, kDt);
    worst_norm = std::max(worst_norm, std::fabs(qnorm(q) - 1.0));
  }
  const double th = norm3(w) * N * kDt;
  double Rr[9], Rexp[9], R[9];
  rodrigues(w, std::fmod(th, 2 * M_PI), Rr);
  matmul3(Rr, R0, Rexp);
  jc_tp_quat_to_R(q, R);
  const double err = rot_angle(Rexp, R);
  std::printf("SO(3): %d steps, |w| %.4f rad/s, %.1f rad turned, R vs Rodrigues %.3g rad, | |q| - 1 | <= %.3g\n", N,
              norm3(w), th, err, worst_norm);
  EXPECT_LT(worst_norm, 1e-12);
  EXPECT_LT(err, 1e-9);
  // Tiny rates take the series branch and still turn by |w| dt.
  double q1[4] = {1, 0, 0, 0};
  const double wt[3] = {0, 0, 1e-7};
  jc_tp_quat_integrate(q1, wt, 1.0);
  EXPECT_NEAR(2.0 * std::atan2(q1[3], q1[0]), 1e-7, 1e-20);
  // Zero w: the quaternion does not move.
  const double w0[3] = {0, 0, 0};
  double q2[4] = {0.5, 0.5, 0.5, 0.5};
  jc_tp_quat_integrate(q2, w0, kDt);
  EXPECT_EQ(q2[0], 0.5);
  // R -> q -> R through every branch of the conversion (trace and each diagonal largest).
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    double ax[3] = {n(rng), n(rng), n(rng)}, Ra[9], qa[4], Rb[9];
    const double ang = i < 1000 ? M_PI - 1e-3 * (i % 10) : std::fmod(std::fabs(n(rng)) * 2, M_PI);
    rodrigues(ax, ang, Ra);
    jc_tp_quat_from_R(Ra, qa);
    jc_tp_quat_to_R(qa, Rb);
    worst = std::max(worst, rot_angle(Ra, Rb));
    ASSERT_GE(qa[0], 0.0);
  }
  EXPECT_LT(worst, 1e-7);
}

// Through the step: a constant w in ROTATION mode turns the reference by |w| T about w.
TEST_F(Teleop, OrientationOnSo3) {
  cfg.start_mode = JC_TP_MODE_ROTATION;
  start();
  set_axes({0, 0, 0, 150, 250, -80});  // rx ry rz -> wx wz wy, |w| < mu_Rm
  double R0[9];
  int k0 = -1;
  double w0[3] = {0, 0, 0};
  const int N = 600;
  for (int k = 0; k < N; ++k) {
    step();
    ASSERT_NEAR(qnorm(tp.quat), 1.0, 1e-14);
    if (k0 < 0 && !(tp.flags & JC_TP_F_ACCEL) && norm3(tp.w_rad_s) > 0) {
      k0 = k;
      std::memcpy(R0, ref.R_base_ee, sizeof R0);
      std::memcpy(w0, tp.w_rad_s, sizeof w0);
    }
    if (k0 >= 0) {
      ASSERT_EQ(tp.w_rad_s[0], w0[0]) << k;  // constant w once the ramp is over
      ASSERT_EQ(tp.w_rad_s[2], w0[2]) << k;
    }
    ASSERT_EQ(norm3(tp.v_m_s), 0.0);
  }
  ASSERT_GE(k0, 0);
  // From k0 on: a rotation by |w| T about w (base frame): R = Rodrigues(w, |w| T) R0.
  const double T_s = (N - 1 - k0) * kDt, th = norm3(w0) * T_s;
  double Rr[9], Rexp[9];
  rodrigues(w0, th, Rr);
  matmul3(Rr, R0, Rexp);
  EXPECT_LT(rot_angle(Rexp, ref.R_base_ee), 1e-10);
  EXPECT_GT(th, 0.5);
  // Expected w of eq 6.1/6.2 (dead band rescaled), wx wy wz = rx rz ry.
  auto sc = [](double s) { return (std::fabs(s) - 17.5) / 332.5 * (s < 0 ? -1 : 1); };
  EXPECT_NEAR(w0[0], sc(150), 1e-12);
  EXPECT_NEAR(w0[1], sc(-80), 1e-12);
  EXPECT_NEAR(w0[2], sc(250), 1e-12);
  // The Euler angles of the reference describe the same rotation.
  double Re[9];
  jc_model_euler_xyz_to_R(&data, ref.euler_xyz_rad, Re);
  EXPECT_LT(rot_angle(Re, ref.R_base_ee), 1e-9);
  // And the joints did it with the pose (no lag flag, FK within 0.5 deg).
  double pe, re;
  consistency(&pe, &re);
  EXPECT_LT(pe, 1e-3);
  EXPECT_LT(re, 0.5 * kDeg);
  EXPECT_EQ(tp.n_lag, 0u);
}

// ---------------------------------------------------------------- joint vs pose reference
TEST_F(Teleop, JointReferenceFollowsThePose) {
  start();
  step();
  // A square in the base xy plane at full speed, up and down, then rotations.
  const int32_t legs[][6] = {{350, 0, 0, 0, 0, 0},  {0, 0, 350, 0, 0, 0},  {-350, 0, 0, 0, 0, 0},
                             {0, 0, -350, 0, 0, 0}, {0, 350, 0, 0, 0, 0},  {0, -350, 0, 0, 0, 0},
                             {0, 0, 0, 350, 0, 0},  {0, 0, 0, -350, 0, 0}, {0, 0, 0, 0, 350, 0},
                             {0, 0, 0, 0, -350, 0}, {0, 0, 0, 0, 0, 350},  {0, 0, 0, 0, 0, -350},
                             {250, 250, -250, 200, -200, 200}, {0, 0, 0, 0, 0, 0}};
  double worst_p = 0, worst_r = 0, qd_max[6] = {0, 0, 0, 0, 0, 0};
  for (const auto &a : legs) {
    std::memcpy(in.axis, a, sizeof in.axis);
    for (int k = 0; k < 250; ++k) {
      step();
      double pe, re;
      consistency(&pe, &re);
      worst_p = std::max(worst_p, pe);
      worst_r = std::max(worst_r, re);
      // q/qd of the reference are the joint reference's; qd integrates into q.
      ASSERT_EQ(ref.q_rad[0], tp.q_ref_rad[0]);
      for (int j = 0; j < 6; ++j) qd_max[j] = std::max(qd_max[j], std::fabs(ref.qd_rad_s[j]));
    }
  }
  EXPECT_EQ(tp.n_margin, 0u);
  std::printf("FK(q_ref) vs pose reference: worst %.4f mm, %.4f deg; joint speeds (deg/s) %.1f %.1f %.1f %.1f %.1f %.1f\n",
              worst_p * 1e3, worst_r * 180 / M_PI, qd_max[0] / kDeg, qd_max[1] / kDeg, qd_max[2] / kDeg,
              qd_max[3] / kDeg, qd_max[4] / kDeg, qd_max[5] / kDeg);
  EXPECT_LT(worst_p, 1e-3);
  EXPECT_LT(worst_r, 0.5 * M_PI / 180.0);
  // The joint velocity reference maps to the task velocity reference: J(q) qd ~ [v; w].
  double J[36];
  jc_model_jacobian(&model, &data, tp.q_ref_rad, JCM_FRAME_BASE, J);
  set_axes({200, 0, 0, 0, 0, 0});
  for (int k = 0; k < 200; ++k) step();
  jc_model_jacobian(&model, &data, tp.q_ref_rad, JCM_FRAME_BASE, J);
  double tw[6] = {0, 0, 0, 0, 0, 0};
  for (int r = 0; r < 6; ++r)
    for (int j = 0; j < 6; ++j) tw[r] += J[6 * r + j] * ref.qd_rad_s[j];
  EXPECT_NEAR(tw[0], ref.v_m_s[0], 0.01 * cfg.v_max_m_s);
  EXPECT_NEAR(tw[1], 0.0, 0.01 * cfg.v_max_m_s);
  EXPECT_NEAR(tw[5], 0.0, 0.01);
}

// The runtime may run the model in float or Q11.20: the generator works on either.
TEST_F(Teleop, OtherModelScalars) {
  for (jc_model_scalar_t sc : {JC_MODEL_SCALAR_FLOAT, JC_MODEL_SCALAR_FIXED}) {
    ASSERT_EQ(jc_model_init(&model, sc, nullptr), JCM_OK);
    jc_model_data_reset(&data, sc);
    start();
    double worst_p = 0, worst_r = 0;
    const int32_t legs[][6] = {{350, 0, 0, 0, 0, 0}, {0, 0, 350, 0, 0, 0}, {0, 0, 0, 0, 350, 0},
                               {-250, 250, -250, 200, -200, 200}, {0, 0, 0, 0, 0, 0}};
    for (const auto &a : legs) {
      std::memcpy(in.axis, a, sizeof in.axis);
      for (int k = 0; k < 250; ++k) {
        step();
        double pe, re;
        consistency(&pe, &re);
        worst_p = std::max(worst_p, pe);
        worst_r = std::max(worst_r, re);
        ASSERT_TRUE(std::isfinite(ref.q_rad[0]) && std::isfinite(ref.x_m[0]));
      }
    }
    std::printf("%s model: FK(q_ref) vs pose worst %.4f mm, %.4f deg\n", jc_model_scalar_name(sc), worst_p * 1e3,
                worst_r / kDeg);
    EXPECT_LT(worst_p, 1e-3);
    EXPECT_LT(worst_r, 0.5 * kDeg);
  }
}

// The cost of one step (FK, Jacobian, a 6x6 Cholesky and the rest), for the cycle budget.
// Printed; the bound only catches a step gone badly wrong (the machine is shared).
TEST_F(Teleop, StepCost) {
  start();
  set_axes({200, -150, 100, 100, -50, 80});
  const int N = 20000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < N; ++k) {
    if (k % 2000 == 0) in.axis[0] = -in.axis[0];
    step();
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / N;
  std::printf("jc_tp_step: %.2f us per step (double model)\n", us);
  EXPECT_LT(us, 200.0);
}

// ---------------------------------------------------------------- mode masks
TEST_F(Teleop, ModeMasks) {
  start();
  step();
  set_axes({350, 350, 350, 350, 350, 350});
  press(1);  // TRANSLATION
  ASSERT_EQ(tp.mode, JC_TP_MODE_TRANSLATION);
  for (int k = 0; k < 200; ++k) {
    step();
    ASSERT_EQ(norm3(tp.w_rad_s), 0.0);
    ASSERT_EQ(norm3(tp.twist_cmd + 3), 0.0);
  }
  EXPECT_NEAR(norm3(tp.v_m_s), cfg.v_max_m_s, 1e-12);  // the norm held to v_Rm
  axes_zero();
  for (int k = 0; k < 200; ++k) step();
  set_axes({350, 350, 350, 350, 350, 350});
  press(1);  // ROTATION
  ASSERT_EQ(tp.mode, JC_TP_MODE_ROTATION);
  for (int k = 0; k < 200; ++k) {
    step();
    ASSERT_EQ(norm3(tp.v_m_s), 0.0);
  }
  EXPECT_NEAR(norm3(tp.w_rad_s), cfg.w_max_rad_s, 1e-12);
  press(0);  // FINGERS: the reference brakes to rest and stays there
  ASSERT_EQ(tp.mode, JC_TP_MODE_FINGERS);
  for (int k = 0; k < 300; ++k) step();
  EXPECT_EQ(norm3(tp.v_m_s), 0.0);
  EXPECT_EQ(norm3(tp.w_rad_s), 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(tp.twist_cmd[i], 0.0);
  const double x = ref.x_m[0];
  for (int k = 0; k < 100; ++k) step();
  EXPECT_EQ(ref.x_m[0], x);
  press(1);
  EXPECT_EQ(tp.mode, JC_TP_MODE_ROTATION);
}

// ---------------------------------------------------------------- fingers
TEST_F(Teleop, Fingers) {
  start();
  jc_tp_set_finger_measured(&tp, 0, 30.0);
  jc_tp_set_finger_measured(&tp, 2, 60.0);
  jc_tp_set_finger_measured(&tp, 2, 90.0);  // only the first report sets the reference
  jc_tp_set_finger_measured(&tp, 5, 10.0);  // no such finger
  jc_tp_set_finger_measured(&tp, 1, NAN);   // not a position: finger 1 stays unknown
  EXPECT_EQ(tp.finger_known, 0x5u);
  EXPECT_EQ(tp.finger_ref_deg[2], 60.0);
  step();
  // In a motion mode the twist axis turns the flange, not the hand.
  set_axes({0, 0, 0, 0, 350, 0});
  for (int k = 0; k < 100; ++k) step();
  EXPECT_EQ(tp.finger_ref_deg[0], 30.0);
  EXPECT_EQ(tp.finger_v_deg_s, 0.0);
  axes_zero();
  press(0);
  ASSERT_EQ(tp.mode, JC_TP_MODE_FINGERS);
  // Full twist: 60 deg/s; 250 cycles = 0.5 s = 30 deg.
  set_axes({0, 0, 0, 0, 350, 0});
  for (int k = 0; k < 250; ++k) step();
  EXPECT_DOUBLE_EQ(tp.finger_v_deg_s, cfg.finger_v_max_deg_s);
  EXPECT_NEAR(tp.finger_ref_deg[0], 60.0, 1e-9);
  EXPECT_NEAR(tp.finger_ref_deg[2], 90.0, 1e-9);
  EXPECT_EQ(tp.finger_ref_deg[1], 0.0);  // unknown: untouched
  EXPECT_EQ(tp.finger_known, 0x5u);
  // Half twist through the dead band's rescale.
  set_axes({0, 0, 0, 0, -175, 0});
  step();
  EXPECT_NEAR(tp.finger_v_deg_s, -cfg.finger_v_max_deg_s * 157.5 / 332.5, 1e-12);
  // Closed to the end: clamped, flagged.
  set_axes({0, 0, 0, 0, 350, 0});
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_EQ(tp.finger_ref_deg[0], cfg.finger_max_deg);
  EXPECT_EQ(tp.finger_ref_deg[2], cfg.finger_max_deg);
  EXPECT_TRUE(tp.flags & JC_TP_F_FINGER_LIMIT);
  set_axes({0, 0, 0, 0, -350, 0});
  step();
  EXPECT_FALSE(tp.flags & JC_TP_F_FINGER_LIMIT);
  for (int k = 0; k < 2000; ++k) step();
  EXPECT_EQ(tp.finger_ref_deg[0], cfg.finger_min_deg);
  EXPECT_TRUE(tp.flags & JC_TP_F_FINGER_LIMIT);
  // Stale input: the hand stops.
  set_axes({0, 0, 0, 0, 350, 0});
  for (int k = 0; k < 50; ++k) step();
  const double f0 = tp.finger_ref_deg[0];
  in.connected = false;
  for (int k = 0; k < 50; ++k) step();
  EXPECT_EQ(tp.finger_ref_deg[0], f0);
  EXPECT_EQ(tp.finger_v_deg_s, 0.0);
  // Back in a motion mode: the hand holds.
  in.connected = true;
  step();
  press(1);
  ASSERT_EQ(tp.mode, JC_TP_MODE_FREE);
  const double f1 = tp.finger_ref_deg[0];
  for (int k = 0; k < 50; ++k) step();
  EXPECT_EQ(tp.finger_ref_deg[0], f1);
  // A finger reported late joins with its own position.
  jc_tp_set_finger_measured(&tp, 1, 500.0);  // beyond the range: clamped into it
  EXPECT_EQ(tp.finger_ref_deg[1], cfg.finger_max_deg);
}

// ---------------------------------------------------------------- in the runtime
// Trajectory "teleop" through the runtime on the fake arm with physics: the start pose at
// the switch to RUN, a push along base x at full speed, a rotation in ROTATION mode,
// release; the flange follows the reference and the run stays clean.
TEST(TeleopRuntime, DrivesTheArmThroughTheRuntime) {
  fake::Harness h;
  h.arm.physics = true;
  // The joint controller tracks the generator's joint reference, which is what this test is
  // about (the in-process fake has no rotor inertia, and the task controllers are tuned for
  // the arm and hostsim: the HIL runs those).
  std::strcpy(h.cfg.controller, "ct_joint_pd");
  std::strcpy(h.cfg.trajectory, "teleop");
  // The push below was sized at 1 m/s^2 (the ramps' share of the 1 s push).
  h.cfg.teleop.a_max_m_s2 = 1.0;
  h.cfg.teleop.alpha_max_rad_s2 = 5.0;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  jc_tp_input in{};
  in.connected = true;
  double x_first = NAN, x_after_push = NAN;
  double worst_pos = 0, worst_rot = 0, worst_v = 0;
  int run_records = 0;
  for (int i = 0; i < 2000; ++i) {
    std::memset(in.axis, 0, sizeof in.axis);
    if (i >= 100 && i < 600) in.axis[0] = 350;   // +x at 0.2 m/s for 1 s
    if (i == 800) in.presses[1] += 2;            // FREE -> TRANSLATION -> ROTATION
    if (i >= 900 && i < 1400) in.axis[5] = 200;  // rz -> wy
    h.pace();
    in.t_ns = h.arm.now;
    jc_runtime_set_teleop_input(h.rt.get(), &in);
    jc_cycle_record rec;
    ASSERT_EQ(jc_runtime_cycle(h.rt.get(), &rec), JC_STEP_BUSY) << "cycle " << i;
    ASSERT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING) << "cycle " << i;
    h.records.push_back(rec);
    if (!rec.tp_active) continue;
    ++run_records;
    if (std::isnan(x_first)) x_first = rec.tp_x_m[0];
    if (i == 700) x_after_push = rec.tp_x_m[0];
    ASSERT_TRUE(rec.task_valid);
    const double pe = std::sqrt(rec.task_pos_err_m[0] * rec.task_pos_err_m[0] +
                                rec.task_pos_err_m[1] * rec.task_pos_err_m[1] +
                                rec.task_pos_err_m[2] * rec.task_pos_err_m[2]);
    worst_pos = std::max(worst_pos, pe);
    worst_rot = std::max(worst_rot, rec.task_rot_err_rad);
    const double v[3] = {rec.tp_v_m_s[0], rec.tp_v_m_s[1], rec.tp_v_m_s[2]};
    worst_v = std::max(worst_v, norm3(v));
  }
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_NONE);
  EXPECT_GT(run_records, 1900);
  EXPECT_EQ(h.rt->ctl.tp.mode, JC_TP_MODE_ROTATION);
  EXPECT_NEAR(x_after_push - x_first, 0.2 * 1.0, 0.01);  // 1 s at 0.2 m/s (less the ramps' share)
  EXPECT_LE(worst_v, 0.2 + 1e-6);
  std::printf("runtime: flange vs teleop reference worst %.2f mm, %.2f deg; moved %.3f m in x\n", worst_pos * 1e3,
              worst_rot / kDeg, x_after_push - x_first);
  EXPECT_LT(worst_pos, 0.015);
  EXPECT_LT(worst_rot, 3.0 * kDeg);
}

// At HOME a full-deflection rotation asks the wrist for more than its no-load speed
// (~166 deg/s against 122): the cap scales the twist down, direction kept, and no joint
// reference speed passes joint_speed_frac of its limit; with the cap at 1 of a huge limit
// the same input is eq 6.1's full 1 rad/s.
TEST_F(Teleop, JointSpeedCapScalesTheTwist) {
  real_speed_limits = true;
  start();
  // jc_tp_init's own default: joint_speed_frac of the no-load speeds.
  EXPECT_NEAR(tp.qd_cap_rad_s[3], cfg.joint_speed_frac * JC_ARM_NO_LOAD_SPEED_DPS(3) * kDeg, 1e-12);
  const double big[6] = {100, 100, 100, 100, 100, 100};
  double lim[6];
  for (int j = 0; j < 6; ++j) lim[j] = (j < 3 ? 73.0 : 122.0) * kDeg;
  ASSERT_EQ(jc_tp_set_joint_speed_limits(&tp, lim), JC_CTRL_OK);
  const double bad[6] = {1, 1, 1, 0, 1, 1};
  EXPECT_EQ(jc_tp_set_joint_speed_limits(&tp, bad), JC_CTRL_ERR_PARAMS);
  const double nan[6] = {1, 1, 1, std::nan(""), 1, 1};
  EXPECT_EQ(jc_tp_set_joint_speed_limits(&tp, nan), JC_CTRL_ERR_PARAMS);
  step();
  set_axes({0, 0, 0, 0, 350, 0});  // device ry -> w_z (eq 6.2)
  double worst_frac = 0, w_min = 1e9;
  for (int k = 0; k < 500; ++k) {
    step();
    for (int j = 0; j < 6; ++j) worst_frac = std::max(worst_frac, std::fabs(ref.qd_rad_s[j]) / lim[j]);
    if (k > 300) w_min = std::min(w_min, norm3(ref.w_rad_s));
    // Direction kept: only w_z.
    EXPECT_NEAR(ref.w_rad_s[0], 0.0, 1e-9);
    EXPECT_NEAR(ref.w_rad_s[1], 0.0, 1e-9);
  }
  EXPECT_LE(worst_frac, cfg.joint_speed_frac + 1e-9);
  EXPECT_GT(tp.n_joint_speed, 0u);
  EXPECT_LT(w_min, 0.999 * cfg.w_max_rad_s);  // it did bind
  EXPECT_GT(w_min, 0.3);                      // and still moves
  // Without a binding cap the same input reaches the full 1 rad/s.
  real_speed_limits = false;
  start();
  ASSERT_EQ(jc_tp_set_joint_speed_limits(&tp, big), JC_CTRL_OK);
  step();
  for (int k = 0; k < 300; ++k) step();
  EXPECT_NEAR(norm3(ref.w_rad_s), cfg.w_max_rad_s, 1e-9);
  EXPECT_EQ(tp.n_joint_speed, 0u);
}
