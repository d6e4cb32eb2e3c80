// hostsim arm: the JACO2 as ODE rigid bodies and hinges, built from a URDF.
//
// Angles here are DH angles q_i in radians (Table 3.3, eq 3.4): the shipped URDF is built so
// that the URDF joint angle equals q_i (hostsim/models/gen_jaco2_urdf.py). Torques are joint
// torques in Nm acting positively along q_i. Frames: "base" is the URDF root link, gravity
// -9.81 m/s^2 along base z.
//
// What the arm adds to the rigid-body model (each can be switched off for model tests):
// - Reflected rotor inertia J_a = J_rotor * G^2 (G = 160 / 110) on the hinge's implicit
//   velocity-motor row (target: the rate before the step, CFM = dt / J_a): the joint-space
//   inertia is M(q) + diag(J_a), the usual armature model (the rotor's gyroscopic terms,
//   1/G of it, are left out).
// - Coulomb friction Fc and viscous friction b per joint. With the rotor inertia on, Coulomb
//   is explicit and smooth, Fc tanh(qd / v_s), v_s set per joint for stability at the step
//   (it creeps at v_s atanh(tau / Fc) below Fc). With it off, the hinge's motor row carries
//   Coulomb as target 0 with force limit Fc, solved by ODE's LCP: exact stiction, which an
//   explicit tanh could not give the bare wrist (2e-4 kg m^2) at 2 kHz. Viscous is explicit.
// - Payload: point mass (sphere of radius 3 cm) at the flange frame (DH frame 6).
// - Seeded perturbation of each link's mass and inertia by up to +-pct percent.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "jaco/arm.h"

namespace hostsim {

constexpr int kJoints = 6;
using Vec6 = std::array<double, kJoints>;

/// Physical parameters of the arm that are not in the URDF.
struct ArmConfig {
  std::string urdf_path;            ///< robot description (URDF); required
  double dt_s = 0.0005;             ///< ODE step (2 kHz)
  double gravity_mps2 = 9.81;       ///< along -z of the base
  double payload_kg = 0.0;          ///< point mass at the flange frame
  double perturb_pct = 0.0;         ///< +- percent on each link's mass and inertia
  uint64_t seed = 1;                ///< perturbation seed
  bool friction = true;             ///< Coulomb + viscous friction on
  bool armature = true;             ///< reflected rotor inertia on
  double armature_scale = 1.0;      ///< multiplies the default rotor inertia
  Vec6 coulomb_Nm{0.5, 0.5, 0.4, 0.2, 0.2, 0.2};         ///< Coulomb friction Fc
  Vec6 viscous_Nms{0.3, 0.3, 0.2, 0.05, 0.05, 0.05};     ///< viscous friction b
  /// Rotor inertia at the motor shaft (kg m^2); not published, an assumption.
  Vec6 rotor_inertia_kgm2{5e-6, 5e-6, 5e-6, 1e-6, 1e-6, 1e-6};
  Vec6 gear_ratio{JC_ARM_GEAR_RATIO_BIG,   JC_ARM_GEAR_RATIO_BIG,   JC_ARM_GEAR_RATIO_BIG,
                  JC_ARM_GEAR_RATIO_SMALL, JC_ARM_GEAR_RATIO_SMALL, JC_ARM_GEAR_RATIO_SMALL};        ///< Appendix F
  double erp = 0.8;                 ///< docs/ode-osmesa.md: 0.8 slightly better than 0.2
};

/// Pose of one body for rendering: position of the link frame and its rotation.
struct LinkPose {
  Eigen::Vector3d p_base_link;
  Eigen::Matrix3d R_base_link;
  Eigen::Vector3d p_base_com;
};

enum class ArmStatus { kOk = 0, kUrdfParse, kUrdfChain, kUrdfMass, kBadConfig };
const char* arm_status_str(ArmStatus s);

class Arm {
 public:
  Arm();
  ~Arm();
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  /// Parses the URDF, builds bodies and hinges at q = 0. err gets a readable reason.
  ArmStatus load(const ArmConfig& cfg, std::string* err);

  /// Places the arm at q (DH rad, any magnitude: unwrapped) with joint rates qd (rad/s).
  void set_state(const Vec6& q_rad, const Vec6& qd_rads);

  /// One ODE step of dt_s with motor torques tau_Nm (DH sign) applied on the hinges.
  void step(const Vec6& tau_motor_Nm);

  const Vec6& q_rad() const { return q_; }
  const Vec6& qd_rads() const { return qd_; }
  /// Friction torque the joints saw in the last step (Coulomb + viscous), Nm.
  const Vec6& tau_friction_Nm() const { return tau_fric_; }
  /// Armature (rotor inertia) torque on the link in the last step, -J_a qdd, Nm.
  const Vec6& tau_armature_Nm() const { return tau_arm_; }
  /// Static torque that holds the current pose against gravity (from ODE's bodies), Nm.
  Vec6 gravity_hold_Nm() const;
  /// Smooth-Coulomb velocity scale v_s per joint (0: stiction through the LCP), rad/s.
  const Vec6& coulomb_vs_rads() const { return vs_; }
  /// Reflected inertia added on each joint (0 with armature off), kg m^2.
  const Vec6& armature_kgm2() const { return armature_; }
  double time_s() const { return t_s_; }
  double dt_s() const { return cfg_.dt_s; }
  /// Total kinetic + potential energy of the bodies (J), for tests.
  double energy_J() const;
  /// Link frames (base, links 1..6, flange) for the renderer.
  std::vector<LinkPose> link_poses() const;
  /// Rotation of link j's frame (0..5) in the base frame.
  Eigen::Matrix3d R_base_link(int j) const;
  /// Flange (DH frame 6) pose in the base frame.
  Eigen::Isometry3d T_base_flange() const;
  const ArmConfig& config() const { return cfg_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }

 private:
  struct Impl;
  Impl* impl_ = nullptr;
  ArmConfig cfg_;
  Vec6 q_{}, qd_{}, tau_fric_{}, tau_arm_{}, armature_{}, vs_{};
  std::array<int64_t, kJoints> wraps_{};   // q_ = raw + 2 pi wraps_
  std::array<double, kJoints> raw_prev_{};
  double t_s_ = 0.0;
  std::vector<std::string> joint_names_;
  void read_joints();
};

}  // namespace hostsim
