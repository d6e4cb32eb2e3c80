// hostsim's use of the arm's constants (jaco/arm.h) against the core's: the actuator
// parameters (Table 3.4 sign and offset, Appendix F peak/nominal torques and no-load
// speeds, the turn limit) and the robot <-> DH angle conversions of the simulator against
// the reference model's jcm_d_dbl_robot_deg_to_dh_rad / jcm_d_dbl_dh_rad_to_robot_deg.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "hostsim/actuator.hpp"
#include "hostsim/sim.hpp"
#include "jaco/arm.h"

extern "C" {
#include "jaco/model.h"
}

using hostsim::ActMode;
using hostsim::Actuator;
using hostsim::ActuatorParams;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Difference of two angles, wrapped to (-180, 180] deg.
double wrap_deg_diff(double a, double b) { return std::remainder(a - b, 360.0); }
double wrap_rad_diff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

TEST(HostsimArmConstants, ActuatorParamsAreTheArmHeader) {
#define SIGN_OF(s, o) s,
#define OFFSET_OF(s, o) o,
  const double sign[JC_NJ] = {JC_ARM_TABLE_3_4(SIGN_OF)};
  const double offset[JC_NJ] = {JC_ARM_TABLE_3_4(OFFSET_OF)};
#undef SIGN_OF
#undef OFFSET_OF
  for (int j = 0; j < JC_NJ; ++j) {
    const ActuatorParams p = hostsim::actuator_params_default(j);
    const bool big = JC_ARM_IS_BIG(j);
    EXPECT_EQ(p.robot_sign, sign[j]) << j;
    EXPECT_EQ(p.robot_offset_deg, offset[j]) << j;
    EXPECT_EQ(p.peak_Nm, big ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM) << j;
    EXPECT_EQ(p.nominal_Nm, big ? JC_ARM_NOMINAL_TORQUE_BIG_NM : JC_ARM_NOMINAL_TORQUE_SMALL_NM) << j;
    // The header states the no-load speed in rpm and in deg/s; hostsim's rad/s is both.
    const double dps = big ? JC_ARM_NO_LOAD_SPEED_BIG_DPS : JC_ARM_NO_LOAD_SPEED_SMALL_DPS;
    const double rpm = big ? JC_ARM_NO_LOAD_SPEED_BIG_RPM : JC_ARM_NO_LOAD_SPEED_SMALL_RPM;
    EXPECT_NEAR(p.noload_speed_rads, dps * kPi / 180.0, 1e-12) << j;
    EXPECT_NEAR(p.noload_speed_rads, rpm * 2 * kPi / 60.0, 1e-12) << j;
  }
}

// Torque mode at rest, with the sensor zeroed so the validation sees 0 Nm.
void to_torque_mode(Actuator* a) {
  a->after_step(0.0, 0.0, 0.0);
  a->zero_torque_sensor();
  a->command_torque(0.0, 0.0);
  ASSERT_TRUE(a->validate_torque());
  ASSERT_EQ(a->request_mode(ActMode::kTorque, 0.0), ActMode::kTorque);
}

TEST(HostsimArmConstants, ActuatorClampsAtThePeakTorqueAndLatchesAtTheTurnLimit) {
  for (int j = 0; j < JC_NJ; ++j) {
    const ActuatorParams p = hostsim::actuator_params_default(j);
    const double peak = JC_ARM_IS_BIG(j) ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM;
    Actuator a;
    a.init(p, 7, 0.0, 0.0);
    ASSERT_NO_FATAL_FAILURE(to_torque_mode(&a));
    a.command_torque(peak * 0.999, 0.0);
    EXPECT_EQ(a.clamped_torques, 0u) << j;
    a.command_torque(-peak * 1.001, 0.0);
    EXPECT_EQ(a.clamped_torques, 1u) << j;
    EXPECT_TRUE(a.errors() & hostsim::kErrTorque) << j;

    // Just inside and just beyond JC_ARM_TURN_LIMIT_DEG of robot angle.
    for (double side : {-1.0, 1.0}) {
      for (double margin : {-0.5, 0.5}) {
        const double robot = side * (JC_ARM_TURN_LIMIT_DEG + margin);
        const double q_dh = (p.robot_sign * robot + p.robot_offset_deg) * kPi / 180.0;
        Actuator b;
        b.init(p, 7, q_dh, 0.0);
        b.update(q_dh, 0.0, 0.0, 0.0005);
        EXPECT_EQ((b.errors() & hostsim::kErrPositionLimit) != 0, margin > 0) << j << " robot " << robot;
      }
    }
  }
}

TEST(HostsimArmConstants, RobotToDhConversionsAgreeWithTheCoreModel) {
  jcm_d_data_t d;
  jcm_d_data_reset(&d);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> deg(-30.0, 390.0);
  for (int k = 0; k < 200; ++k) {
    // Start-up pose: hostsim's robot -> DH (Sim::init) against the model's.
    hostsim::SimOptions o;
    o.no_link = true;
    o.mode = hostsim::SimMode::kLockstep;
    o.model_path = JACO_HOSTSIM_SOURCE_MODEL;
    double robot[JC_NJ], q_core[JC_NJ], robot_core[JC_NJ];
    for (int j = 0; j < JC_NJ; ++j) robot[j] = o.initial_robot_deg[static_cast<size_t>(j)] = deg(rng);
    jcm_d_dbl_robot_deg_to_dh_rad(&d, robot, q_core);
    hostsim::Sim sim;
    std::string err;
    ASSERT_TRUE(sim.init(o, &err)) << err;
    for (int j = 0; j < JC_NJ; ++j)
      EXPECT_LT(std::fabs(wrap_rad_diff(sim.arm().q_rad()[static_cast<size_t>(j)], q_core[j])), 1e-12)
          << "joint " << j + 1 << " robot " << robot[j];

    // Truth (DH -> robot) and the actuator's reading (robot angle in counts) after one cycle.
    hostsim::Truth truth{};
    sim.set_truth_observer([&](const hostsim::Truth& t) { truth = t; });
    sim.close_cycle();
    jcm_d_dbl_dh_rad_to_robot_deg(&d, truth.q_dh_rad.data(), robot_core);
    for (int j = 0; j < JC_NJ; ++j) {
      const size_t ju = static_cast<size_t>(j);
      EXPECT_LT(std::fabs(wrap_deg_diff(truth.robot_position_deg[ju], robot_core[j])), 1e-9) << "joint " << j + 1;
      Actuator a = sim.actuator(j);
      const double res_deg = 360.0 / a.params().counts_per_turn;
      EXPECT_LE(std::fabs(wrap_deg_diff(a.read().position_deg, robot_core[j])), res_deg / 2 + 1e-9)
          << "joint " << j + 1;
    }
  }
}

}  // namespace
