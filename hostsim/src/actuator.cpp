// hostsim actuator: modes, loops, sensors, thermal model and errors of one joint actuator.
#include "hostsim/actuator.hpp"

#include <algorithm>
#include <cmath>

#include "jaco/arm.h"

namespace hostsim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
constexpr double kTurnLimitDeg = JC_ARM_TURN_LIMIT_DEG;  // joint range after start-up (Appendix E)
double clampd(double v, double lim) { return std::max(-lim, std::min(lim, v)); }
}  // namespace

ActuatorParams actuator_params_default(int joint) {
  ActuatorParams p;
  // Table 3.4: q_dh = s * q_robot + o.
#define SIGN_OF(s, o) s,
#define OFFSET_OF(s, o) o,
  static const double kSign[JC_NJ] = {JC_ARM_TABLE_3_4(SIGN_OF)};
  static const double kOffsetDeg[JC_NJ] = {JC_ARM_TABLE_3_4(OFFSET_OF)};
#undef SIGN_OF
#undef OFFSET_OF
  p.robot_sign = kSign[joint];
  p.robot_offset_deg = kOffsetDeg[joint];
  p.peak_Nm = JC_ARM_PEAK_TORQUE_BIG_NM;
  p.nominal_Nm = JC_ARM_NOMINAL_TORQUE_BIG_NM;
  p.noload_speed_rads = JC_ARM_NO_LOAD_SPEED_BIG_RPM * 2 * kPi / 60;
  if (!JC_ARM_IS_BIG(joint)) {  // K-58
    p.peak_Nm = JC_ARM_PEAK_TORQUE_SMALL_NM;
    p.nominal_Nm = JC_ARM_NOMINAL_TORQUE_SMALL_NM;
    p.torque_gradient_NmA = 7.8;
    p.counts_per_turn = JC_ARM_COUNTS_PER_TURN_SMALL;
    p.noload_speed_rads = JC_ARM_NO_LOAD_SPEED_SMALL_RPM * 2 * kPi / 60;
    // Damping ratio ~0.7 on the wrist with its reflected rotor inertia (~1.2e-2 kg m^2);
    // Sim caps Kd for the physics step when the rotor inertia is off (bare wrist ~2e-4).
    p.kp_Nmrad = 80;
    p.kd_Nmsrad = 1.5;
    p.ki_Nmrads = 400;
    p.switch_threshold_Nm = 0.7;
    p.tau_winding_s = 16;
    p.tau_frame_s = 35 * 60;
  }
  return p;
}

void Actuator::init(const ActuatorParams& p, uint64_t seed, double q_dh_rad, double hold_dh_Nm) {
  p_ = p;
  rng_ = Rng(seed);
  mode_ = ActMode::kPosition;
  q_dh_ = q_dh_rad;
  qd_dh_ = 0;
  sp_dh_ = sp_ramp_dh_ = q_dh_rad;
  // The arm holds itself from power-up: the integral starts at the static hold torque.
  integ_ = clampd(hold_dh_Nm, p_.peak_Nm);
  tau_applied_ = integ_;
  tau_cmd_dh_ = 0;
  tau_sensor_true_ = hold_dh_Nm;
  max_torque_Nm_ = p_.peak_Nm;
  safety_factor_ = 1;
  T_frame_ = T_wind_ = p_.ambient_C;
  bias_Nm_ = p_.sensor_bias_max_Nm * rng_.symmetric();
  zero_Nm_ = 0;
  pos_zero_deg_ = 0;
  errors_ = 0;
}

double Actuator::robot_deg(double q_dh_rad) const {
  return (q_dh_rad * kDeg - p_.robot_offset_deg) / p_.robot_sign;
}

void Actuator::command_position(double position_deg) {
  if (!std::isfinite(position_deg)) {
    ++nonfinite_commands;
    errors_ |= kErrCommand;
    return;
  }
  if (mode_ != ActMode::kPosition) return;  // torque mode follows the torque word only
  const double robot = position_deg - pos_zero_deg_;
  sp_dh_ = (p_.robot_sign * robot + p_.robot_offset_deg) / kDeg;
}

void Actuator::command_torque(double torque_Nm, double now_s) {
  if (!std::isfinite(torque_Nm)) {
    ++nonfinite_commands;
    errors_ |= kErrCommand;
    have_torque_word_ = false;
    if (mode_ == ActMode::kTorque) enter_position_hold();
    return;
  }
  last_torque_robot_ = torque_Nm;
  have_torque_word_ = true;
  if (mode_ != ActMode::kTorque) return;
  const double lim = std::min(max_torque_Nm_, p_.peak_Nm);
  if (std::fabs(torque_Nm) > lim) {
    ++clamped_torques;
    errors_ |= kErrTorque;
  }
  tau_cmd_dh_ = p_.robot_sign * clampd(torque_Nm, lim);
  last_torque_cmd_s_ = now_s;
}

bool Actuator::configure_safety(double max_torque_Nm, double safety_factor) {
  if (!std::isfinite(max_torque_Nm) || !std::isfinite(safety_factor) || max_torque_Nm <= 0 ||
      safety_factor <= 0)
    return false;
  max_torque_Nm_ = std::min(max_torque_Nm, p_.peak_Nm);
  safety_factor_ = safety_factor;
  return true;
}

bool Actuator::validate_torque() {
  // The measured torque the actuator compares against is its own sensor (bias included,
  // noise averaged out by its filter): the firmware must send the torque that actually
  // holds the arm, e.g. g(q) from its model.
  const double measured = p_.robot_sign * (tau_sensor_true_ + bias_Nm_ - zero_Nm_);
  validated_ = have_torque_word_ && std::fabs(last_torque_robot_ - measured) <= p_.switch_threshold_Nm;
  if (!validated_) ++refused_switches;
  return validated_;
}

ActMode Actuator::request_mode(ActMode m, double now_s) {
  if (m == ActMode::kPosition) {
    if (mode_ == ActMode::kTorque) enter_position_hold();
    return mode_;
  }
  if (mode_ == ActMode::kTorque) return mode_;
  // Without a valid 0x201 before it (the 2019 client sends none), the switch itself
  // applies the same torque agreement (validate_torque counts a refusal).
  if (!validated_ && !validate_torque()) return mode_;
  validated_ = false;
  mode_ = ActMode::kTorque;
  const double lim = std::min(max_torque_Nm_, p_.peak_Nm);
  tau_cmd_dh_ = p_.robot_sign * clampd(last_torque_robot_, lim);
  last_torque_cmd_s_ = now_s;
  return mode_;
}

void Actuator::zero_torque_sensor() { zero_Nm_ = tau_sensor_true_ + bias_Nm_; }

void Actuator::program_zero(double position_deg) {
  if (!std::isfinite(position_deg)) {
    ++nonfinite_commands;
    errors_ |= kErrCommand;
    return;
  }
  pos_zero_deg_ = position_deg - robot_deg(q_dh_);
}

void Actuator::clear_errors(uint32_t error_type) {
  if (error_type == 0) {
    errors_ = 0;
  } else if (error_type < 32) {
    errors_ &= ~(1u << error_type);
  }
}

void Actuator::set_stuck(bool on) {
  if (on && !stuck_) stuck_deg_ = robot_deg(q_dh_) + pos_zero_deg_;
  stuck_ = on;
}

void Actuator::enter_position_hold() {
  // Bumpless: hold where the joint is, the integral takes over the torque being applied.
  mode_ = ActMode::kPosition;
  sp_dh_ = sp_ramp_dh_ = q_dh_;
  sp_vel_ = 0.0;
  integ_ = clampd(tau_applied_ + p_.kd_Nmsrad * qd_dh_, p_.peak_Nm);
}

double Actuator::update(double q_dh_rad, double qd_dh_rads, double now_s, double dt_s) {
  q_dh_ = q_dh_rad;
  qd_dh_ = qd_dh_rads;

  // Latching conditions. Velocity and position-limit faults end torque mode (the actuator
  // holds); temperature derates the torque to nominal ("progressive current limitation").
  if (std::fabs(qd_dh_rads) > 1.5 * p_.noload_speed_rads) {
    errors_ |= kErrVelocity;
    if (mode_ == ActMode::kTorque) enter_position_hold();
  }
  if (std::fabs(robot_deg(q_dh_rad)) > kTurnLimitDeg) {
    errors_ |= kErrPositionLimit;
    if (mode_ == ActMode::kTorque) enter_position_hold();
  }
  if (T_frame_ >= p_.overheat_C) errors_ |= kErrTemperature1;
  if (T_wind_ >= p_.winding_limit_C) errors_ |= kErrTemperature2;
  if (mode_ == ActMode::kTorque && now_s - last_torque_cmd_s_ > watchdog_s_) {
    ++watchdog_fallbacks;
    errors_ |= kErrCommand;
    enter_position_hold();
  }

  double lim = p_.peak_Nm;
  if (T_frame_ >= p_.overheat_C || T_wind_ >= p_.winding_limit_C) lim = p_.nominal_Nm;

  double target;
  if (mode_ == ActMode::kPosition) {
    // Setpoint ramp at the no-load speed: the actuator never jumps to a far command.
    // Trapezoidal setpoint profile: at most the no-load speed, reached in 0.25 s, braking so
    // it stops on the command. The actuator never jumps to a far command.
    const double vmax = p_.noload_speed_rads, amax = 4.0 * p_.noload_speed_rads;
    const double d = sp_dh_ - sp_ramp_dh_;
    double v_des = std::min(vmax, std::sqrt(2.0 * amax * std::fabs(d)));
    v_des = d < 0 ? -v_des : v_des;
    sp_vel_ += std::max(-amax * dt_s, std::min(amax * dt_s, v_des - sp_vel_));
    double ds = sp_vel_ * dt_s;
    if ((d >= 0 && ds > d) || (d <= 0 && ds < d)) {  // land exactly on the command
      ds = d;
      sp_vel_ = 0.0;
    }
    sp_ramp_dh_ += ds;
    const double e = sp_ramp_dh_ - q_dh_rad;
    // Conditional integration (anti-windup): the integral only learns the holding torque
    // near the setpoint, so a long move does not wind it up into an overshoot.
    if (std::fabs(e) < 0.02) integ_ = clampd(integ_ + p_.ki_Nmrads * e * dt_s, lim);
    // Damping on the velocity error against the ramp: a ramp is tracked without lag.
    target = p_.kp_Nmrad * e + p_.kd_Nmsrad * (ds / dt_s - qd_dh_rads) + integ_;
  } else {
    // An output-torque loop cancels the friction it measured; the rotor torque it cannot
    // (compensating -J_a qdd one step late is unstable for the wrist's J_a).
    target = tau_cmd_dh_ - p_.friction_comp * tau_fric_prev_;
  }
  target = clampd(target, lim);
  // First-order lag of the actuator's torque loop, exact discretisation.
  const double a = p_.torque_lag_s > 0 ? 1.0 - std::exp(-dt_s / p_.torque_lag_s) : 1.0;
  tau_applied_ += a * (target - tau_applied_);

  // Thermal model: two first-order stages driven by (I / I_nominal)^2. At nominal torque the
  // frame settles at 75 C from 23 C (Appendix F definition of nominal torque) and the winding
  // winding_rise_nominal_K above the frame.
  const double r = tau_applied_ / p_.nominal_Nm;
  const double P = r * r;
  const double rise_frame = p_.overheat_C - p_.ambient_C;
  T_wind_ += dt_s / p_.tau_winding_s * (T_frame_ + p_.winding_rise_nominal_K * P - T_wind_);
  T_frame_ += dt_s / p_.tau_frame_s * (p_.ambient_C + rise_frame * P - T_frame_);
  return tau_applied_;
}

void Actuator::after_step(double q_dh_rad, double qd_dh_rads, double tau_friction_dh_Nm, double tau_rotor_dh_Nm) {
  q_dh_ = q_dh_rad;
  qd_dh_ = qd_dh_rads;
  // The sensor sits at the output, after the gear: it sees the motor torque minus friction
  // minus the torque that accelerates the rotor.
  tau_sensor_true_ = tau_applied_ + tau_friction_dh_Nm + tau_rotor_dh_Nm;
  tau_fric_prev_ = tau_friction_dh_Nm;
}

ActReading Actuator::read() {
  ActReading r{};
  const double res_deg = 360.0 / p_.counts_per_turn;
  const double robot = robot_deg(q_dh_);
  r.position_deg = std::round(robot / res_deg) * res_deg + pos_zero_deg_;
  r.velocity_degps = qd_dh_ * kDeg / p_.robot_sign;
  if (stuck_) {
    r.position_deg = stuck_deg_;
    r.velocity_degps = 0.0;
  }
  r.torque_Nm = p_.robot_sign * (tau_sensor_true_ + bias_Nm_ - zero_Nm_ + p_.sensor_noise_Nm * rng_.normal());
  r.current_A = p_.robot_sign * tau_applied_ / p_.torque_gradient_NmA;
  r.temp_frame_C = T_frame_;
  r.temp_winding_C = T_wind_;
  r.pwm = p_.robot_sign * tau_applied_ / p_.peak_Nm;
  return r;
}

}  // namespace hostsim
