// hostsim actuator: one emulated JACO2 joint actuator (K-75+ or K-58, seed Appendix F).
//
// It owns what the real actuator owns: the control mode, its internal position loop, the
// first-order lag of its own torque loop, the sensors (encoder quantization, torque sensor
// bias and noise, current from the torque gradient, temperatures), the thermal model, the
// torque-mode handshake state, the torque inactivity watchdog and the latched errors.
// It does not know the protocol: hostsim::Dispatch (dispatch.hpp) turns messages into calls here.
//
// Conventions: "robot" quantities are what the bus carries (degrees, actuator sign, Table
// 3.4); "dh" quantities are what the physics uses (radians, DH sign). q_dh = s*q_robot + o
// with s = (-1, 1, 1, 1, 1, 1), o = (0, -90, 90, 0, -180, 90) deg; tau_robot = s * tau_dh.
#pragma once

#include <cstdint>

#include "jaco/arm.h"

#include "hostsim/rng.hpp"

namespace hostsim {

enum class ActMode : uint8_t { kPosition = 0, kTorque = 1 };

/// What a 0x203 torque request checks before it switches.
enum class SwitchCheck : uint8_t {
  /// The request itself compares the last torque word with the measured torque, as the
  /// 2019 client expects (it sends 0x203 without 0x201).
  kAtSwitch = 0,
  /// The request needs a valid 0x201 before it, used once (older clients' handshake).
  kAfterValidation = 1,
};

/// Error bits (1 << rs_error_type_t value), latched until cleared with 0x33.
enum ActErrorBit : uint32_t {
  kErrTemperature1 = 1u << 1,   ///< frame at or above the overheat temperature (75 C)
  kErrTemperature2 = 1u << 2,   ///< winding above its limit
  kErrVelocity = 1u << 3,       ///< joint faster than the velocity limit
  kErrPositionLimit = 1u << 4,  ///< beyond +-27.7 turns
  kErrCommand = 1u << 7,        ///< torque watchdog fallback or a non-finite command
  kErrTorque = 1u << 9,         ///< torque command beyond the 0x208 limit (clamped)
};

/// Fixed properties of one actuator.
struct ActuatorParams {
  double peak_Nm = JC_ARM_PEAK_TORQUE_BIG_NM;             ///< software torque limit (Appendix F)
  double nominal_Nm = JC_ARM_NOMINAL_TORQUE_BIG_NM;          ///< continuous torque that heats the frame to 75 C
  double torque_gradient_NmA = 13.8; ///< current = torque / gradient
  double counts_per_turn = JC_ARM_COUNTS_PER_TURN_BIG;  ///< encoder resolution at the output
  double noload_speed_rads = JC_ARM_NO_LOAD_SPEED_BIG_RPM * 2 * 3.14159265358979323846 / 60;
  double kp_Nmrad = 400, kd_Nmsrad = 15, ki_Nmrads = 2000;  ///< internal position loop
  double torque_lag_s = 0.001;       ///< first-order lag of the actuator's torque loop
  double switch_threshold_Nm = 1.5;  ///< torque-mode entry: |cmd - measured| limit
  /// Torque mode: fraction of the gear friction measured in the previous step (motor minus
  /// output torque, rotor inertia excluded) that the torque loop adds back (0 = the command
  /// is the motor torque; 1 = the loop closes fully on the output sensor).
  double friction_comp = 0.0;
  double tau_winding_s = 22, tau_frame_s = 39 * 60;  ///< thermal time constants
  double sensor_noise_Nm = 0.1;      ///< torque sensor noise, 1 sigma (+-0.4 Nm class)
  double sensor_bias_max_Nm = 0.3;   ///< seeded bias magnitude bound (removed by 0x41)
  double robot_sign = 1;             ///< s of Table 3.4
  double robot_offset_deg = 0;       ///< o of Table 3.4
  double ambient_C = 23;
  double overheat_C = 75;            ///< frame overheat (Appendix F)
  double winding_limit_C = 125;      ///< winding error (assumed)
  double winding_rise_nominal_K = 20;  ///< winding above frame at nominal torque (assumed)
};

/// Defaults for joint index 0..5 (K-75+ for 0..2, K-58 for 3..5).
ActuatorParams actuator_params_default(int joint);

/// What the bus reports for one actuator (robot convention).
struct ActReading {
  double position_deg, velocity_degps, torque_Nm, current_A;
  double temp_frame_C, temp_winding_C, pwm;
};

class Actuator {
 public:
  void init(const ActuatorParams& p, uint64_t seed, double q_dh_rad, double hold_dh_Nm);

  // --- commands (robot convention) -------------------------------------------------
  /// 0x10 (and 0x14/0x200 in position mode): position setpoint. Non-finite: ignored, error.
  void command_position(double position_deg);
  /// 0x14/0x200 torque word. In torque mode it becomes the torque command; always
  /// remembered for the switch check. Feeds the watchdog. Non-finite in torque mode:
  /// fallback, error.
  void command_torque(double torque_Nm, double now_s);
  /// 0x208: max torque and safety factor (1 = off). False if the values are not usable.
  bool configure_safety(double max_torque_Nm, double safety_factor);
  /// True when a torque word has arrived and it is within the switch threshold of the
  /// measured torque (sensor bias included, noise filtered). No side effect.
  bool torque_agrees() const;
  /// 0x201: torque_agrees() now; a valid answer arms one kAfterValidation switch.
  bool validate_torque();
  /// 0x203: requested mode; returns the mode after the request. A torque request is
  /// refused (position mode stays) unless the check set by set_switch_check passes.
  ActMode request_mode(ActMode m, double now_s);
  void set_switch_check(SwitchCheck c) { switch_check_ = c; }
  SwitchCheck switch_check() const { return switch_check_; }
  void set_watchdog_ms(double ms) { watchdog_s_ = ms / 1000.0; }
  double watchdog_ms() const { return watchdog_s_ * 1000.0; }
  /// 0x215 f32[0]: |torque word - measured| limit of the switch check (Nm, > 0).
  void set_switch_threshold(double Nm) { p_.switch_threshold_Nm = Nm; }
  double switch_threshold_Nm() const { return p_.switch_threshold_Nm; }
  /// 0x212 f32[1]: in torque mode the torque loop's target changes by at most this much
  /// per second (Nm/s); 0 = no limit (the default, as before any 0x212).
  void set_torque_rate_limit(double Nm_per_s) { rate_limit_Nmps_ = Nm_per_s; }
  double torque_rate_limit_Nmps() const { return rate_limit_Nmps_; }
  /// 0x41: the current reading becomes zero.
  void zero_torque_sensor();
  /// 0x26: the current position reads position_deg from now on.
  void program_zero(double position_deg);
  /// 0x33: clears one error type (0 = all). Conditions that persist latch again.
  void clear_errors(uint32_t error_type);

  // --- physics (dh convention) ------------------------------------------------------
  /// Motor torque target for this physics step, given the joint state; advances the loop
  /// states (integral, lag, thermal, watchdog). Returns the applied (lagged) motor torque.
  double update(double q_dh_rad, double qd_dh_rads, double now_s, double dt_s);
  /// Called after the physics step with the friction the joint saw (for the sensor).
  /// tau_rotor_dh_Nm is the rotor-inertia torque (-J_a qdd), which the sensor also sees.
  void after_step(double q_dh_rad, double qd_dh_rads, double tau_friction_dh_Nm, double tau_rotor_dh_Nm = 0.0);

  // --- readings ---------------------------------------------------------------------
  ActReading read();  ///< draws one noise sample (each reply is one measurement)
  ActMode mode() const { return mode_; }
  uint32_t errors() const { return errors_; }
  double tau_applied_dh_Nm() const { return tau_applied_; }
  double tau_sensor_true_dh_Nm() const { return tau_sensor_true_; }
  double temp_frame_C() const { return T_frame_; }
  double temp_winding_C() const { return T_wind_; }
  const ActuatorParams& params() const { return p_; }

  // --- fault injection ----------------------------------------------------------------
  void set_stuck(bool on);
  void force_overheat(double frame_C) {
    if (T_frame_ < frame_C) T_frame_ = frame_C;
    if (T_wind_ < frame_C) T_wind_ = frame_C;
  }

  // --- counters ---------------------------------------------------------------------
  uint32_t watchdog_fallbacks = 0, refused_switches = 0, nonfinite_commands = 0,
           clamped_torques = 0;

 private:
  ActuatorParams p_{};
  Rng rng_{1};
  ActMode mode_ = ActMode::kPosition;
  double sp_dh_ = 0, sp_ramp_dh_ = 0, sp_vel_ = 0, integ_ = 0;   // position loop
  double tau_cmd_dh_ = 0, tau_applied_ = 0;         // torque loop
  double last_torque_robot_ = 0;                    // last 0x14 torque word
  bool have_torque_word_ = false, validated_ = false;
  SwitchCheck switch_check_ = SwitchCheck::kAtSwitch;
  double rate_limit_Nmps_ = 0, tau_cmd_limited_dh_ = 0;  // 0x212 slew of the torque target
  double max_torque_Nm_ = 0, safety_factor_ = 1;
  double watchdog_s_ = 0.2, last_torque_cmd_s_ = 0;
  uint32_t errors_ = 0;
  double T_frame_ = 23, T_wind_ = 23;
  double q_dh_ = 0, qd_dh_ = 0, tau_sensor_true_ = 0, tau_fric_prev_ = 0;
  double bias_Nm_ = 0, zero_Nm_ = 0, pos_zero_deg_ = 0;
  bool stuck_ = false;
  double stuck_deg_ = 0;
  void enter_position_hold();
  double robot_deg(double q_dh_rad) const;
};

}  // namespace hostsim
