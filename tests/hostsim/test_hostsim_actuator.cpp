// One emulated actuator without the arm: sensor models (encoder quantization, torque noise,
// current from the torque gradient), torque-loop lag, thermal time constants, the torque
// handshake state machine and the Table 3.4 sign convention.
#include <gtest/gtest.h>

#include <cmath>

#include "hostsim/actuator.hpp"

using hostsim::ActMode;
using hostsim::Actuator;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Torque mode with the given command (robot sign), at rest at q_dh.
void to_torque_mode(Actuator* a, double tau_Nm, double q_dh) {
  a->after_step(q_dh, 0.0, 0.0);
  a->command_torque(a->read().torque_Nm, 0.0);
  ASSERT_TRUE(a->validate_torque());
  ASSERT_EQ(a->request_mode(ActMode::kTorque, 0.0), ActMode::kTorque);
  a->command_torque(tau_Nm, 0.0);
}

TEST(HostsimActuator, EncoderQuantizationAndRobotAngles) {
  for (int j : {0, 4}) {
    Actuator a;
    const hostsim::ActuatorParams p = hostsim::actuator_params_default(j);
    const double q_dh = 1.23456789;
    a.init(p, 1, q_dh, 0.0);
    a.after_step(q_dh, 0.0, 0.0);
    const double res = 360.0 / p.counts_per_turn;
    const double pos = a.read().position_deg;
    EXPECT_NEAR(std::remainder(pos, res), 0.0, 1e-9) << "a whole number of counts";
    // Table 3.4: q1 = -robot1, q5 = robot5 - 180.
    const double robot = j == 0 ? -q_dh * 180 / kPi : q_dh * 180 / kPi + 180;
    EXPECT_NEAR(pos, robot, res / 2 + 1e-9);
  }
}

TEST(HostsimActuator, TorqueNoiseBiasZeroAndCurrent) {
  Actuator a;
  hostsim::ActuatorParams p = hostsim::actuator_params_default(1);
  a.init(p, 7, 0.0, 10.0);
  a.after_step(0.0, 0.0, 0.0);  // sensor = applied (hold) torque 10 Nm, no friction
  double s = 0, s2 = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double t = a.read().torque_Nm;
    s += t;
    s2 += t * t;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(sd, p.sensor_noise_Nm, 0.1 * p.sensor_noise_Nm);
  EXPECT_LE(std::fabs(mean - 10.0), p.sensor_bias_max_Nm + 0.01) << "bias within its bound";
  a.zero_torque_sensor();
  s = 0;
  for (int k = 0; k < n; ++k) s += a.read().torque_Nm;
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(a.read().current_A, 10.0 / 13.8, 1e-9) << "current = torque / torque gradient";
}

TEST(HostsimActuator, TorqueLoopIsAFirstOrderLag) {
  Actuator a;
  hostsim::ActuatorParams p = hostsim::actuator_params_default(3);
  p.torque_lag_s = 0.002;
  a.init(p, 1, 0.0, 0.0);
  to_torque_mode(&a, 2.0, 0.0);
  const double dt = 0.0005;
  double t = 0;
  for (int k = 0; k < 4; ++k, t += dt) a.update(0.0, 0.0, t, dt);  // one lag time
  EXPECT_NEAR(a.tau_applied_dh_Nm(), 2.0 * (1 - std::exp(-1.0)), 0.05);
  for (int k = 0; k < 40; ++k, t += dt) {
    a.command_torque(2.0, t);
    a.update(0.0, 0.0, t, dt);
  }
  EXPECT_NEAR(a.tau_applied_dh_Nm(), 2.0, 1e-3);
  // Saturation at the peak torque even when 0x208 allows more.
  EXPECT_TRUE(a.configure_safety(50.0, 1.0));
  a.command_torque(9.0, t);
  for (int k = 0; k < 40; ++k, t += dt) a.update(0.0, 0.0, t, dt);
  EXPECT_NEAR(a.tau_applied_dh_Nm(), 6.8, 1e-3);
  EXPECT_LE(a.tau_applied_dh_Nm(), 6.8);
  EXPECT_NE(a.errors() & hostsim::kErrTorque, 0u);
}

TEST(HostsimActuator, ThermalTimeConstantsAndNominalSteadyState) {
  Actuator a;
  const hostsim::ActuatorParams p = hostsim::actuator_params_default(0);
  a.init(p, 1, 0.0, 0.0);
  to_torque_mode(&a, p.nominal_Nm, 0.0);
  const double dt = 0.25;
  double t = 0;
  auto run = [&](double until) {
    for (; t < until - 1e-9; t += dt) {
      a.command_torque(-p.nominal_Nm, t);  // joint 1: robot sign -1, tau_dh = +nominal
      a.update(0.0, 0.0, t, dt);
    }
  };
  run(p.tau_winding_s);
  // Winding: one time constant of its 20 K rise (the frame has barely moved).
  EXPECT_NEAR(a.temp_winding_C() - a.temp_frame_C(), 20.0 * (1 - std::exp(-1.0)), 1.0);
  run(p.tau_frame_s);
  EXPECT_NEAR(a.temp_frame_C(), 23.0 + 52.0 * (1 - std::exp(-1.0)), 1.0);
  EXPECT_EQ(a.errors() & hostsim::kErrTemperature1, 0u);
  run(8 * p.tau_frame_s);
  EXPECT_NEAR(a.temp_frame_C(), 75.0, 0.1) << "nominal torque heats the frame to 75 C";
  EXPECT_NEAR(a.temp_winding_C(), 95.0, 0.2);
}

TEST(HostsimActuator, HandshakeNeedsAFreshMatchingTorqueWord) {
  Actuator a;
  const hostsim::ActuatorParams p = hostsim::actuator_params_default(2);
  a.init(p, 3, 0.5, 5.0);
  a.set_switch_check(hostsim::SwitchCheck::kAfterValidation);
  a.after_step(0.5, 0.0, 0.0);
  EXPECT_FALSE(a.validate_torque()) << "no 0x14 torque word yet";
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kPosition);
  a.command_torque(5.0 + p.switch_threshold_Nm + 0.5, 0.0);
  EXPECT_FALSE(a.validate_torque());
  a.command_torque(5.0, 0.0);
  EXPECT_TRUE(a.validate_torque());
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kTorque);
  EXPECT_EQ(a.request_mode(ActMode::kPosition, 0.0), ActMode::kPosition);
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kPosition) << "a validation is used once";
  EXPECT_EQ(a.refused_switches, 4u);
  a.command_torque(std::nan(""), 0.0);
  EXPECT_NE(a.errors() & hostsim::kErrCommand, 0u);
  EXPECT_FALSE(a.validate_torque()) << "a NaN word is not a test torque";
  a.clear_errors(0);
  EXPECT_EQ(a.errors(), 0u);
}

TEST(HostsimActuator, SwitchChecksTheTorquesItselfWithoutValidation) {
  Actuator a;
  const hostsim::ActuatorParams p = hostsim::actuator_params_default(4);  // K-58: 0.7 Nm
  a.init(p, 3, 0.5, 1.0);
  ASSERT_EQ(a.switch_check(), hostsim::SwitchCheck::kAtSwitch) << "the 2019 client's switch is the default";
  a.after_step(0.5, 0.0, 0.0);
  a.zero_torque_sensor();  // measured 0 Nm from here
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kPosition) << "no torque word yet";
  a.command_torque(1.0, 0.0);  // beyond 0.7 Nm
  EXPECT_FALSE(a.torque_agrees());
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kPosition);
  // 0x215's threshold replaces the default: 1 Nm of disagreement is now accepted.
  a.set_switch_threshold(1.5);
  EXPECT_TRUE(a.torque_agrees());
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kTorque) << "no 0x201 needed";
  EXPECT_EQ(a.request_mode(ActMode::kPosition, 0.0), ActMode::kPosition);
  EXPECT_EQ(a.request_mode(ActMode::kTorque, 0.0), ActMode::kTorque) << "the check is made at every switch";
  EXPECT_EQ(a.refused_switches, 2u);
}

TEST(HostsimActuator, RateLimitSlewsTheTorqueTarget) {
  for (const double rate : {0.0, 20.0}) {
    Actuator a;
    hostsim::ActuatorParams p = hostsim::actuator_params_default(3);
    p.torque_lag_s = 0;  // the applied torque is the target
    a.init(p, 5, 0.0, 0.0);
    a.set_torque_rate_limit(rate);
    ASSERT_NO_FATAL_FAILURE(to_torque_mode(&a, 0.0, 0.0));
    const double t0 = a.tau_applied_dh_Nm();
    a.command_torque(t0 + 2.0, 0.0);  // robot sign +1 on joint 4
    const double dt = 0.0005;
    double at_50ms = 0;
    for (int k = 1; k <= 300; ++k) {  // 150 ms: 50 ms past the limited ramp's end
      a.update(0.0, 0.0, k * dt, dt);
      if (k == 100) at_50ms = a.tau_applied_dh_Nm() - t0;
    }
    if (rate == 0.0) {
      EXPECT_NEAR(at_50ms, 2.0, 1e-9) << "no limit: the step is applied at once";
    } else {
      EXPECT_NEAR(at_50ms, 1.0, 1e-6) << "20 Nm/s: 1 Nm in 50 ms";
      EXPECT_NEAR(a.tau_applied_dh_Nm() - t0, 2.0, 1e-9) << "the target is reached, not passed";
    }
  }
}

}  // namespace
