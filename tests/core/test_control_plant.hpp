// Closed loop for the control tests: a plant integrated in-process at 500 Hz
// (zero-order-hold torque, semi-implicit Euler sub-steps), controlled through the
// registry exactly as the runtime does (trajectory eval, then controller step).
//
// The plant is the arm the controller does NOT know exactly: the model with an
// optional payload, plus the reflected rotor inertia (armature) and joint friction
// the real JACO2 has and the rigid-body model lacks (values as hostsim's defaults:
// rotor 5e-6 / 1e-6 kg m^2 through 160:1 / 110:1 gears; Coulomb 0.5 0.5 0.4 0.2 0.2
// 0.2 Nm, viscous 0.3 0.3 0.2 0.05 0.05 0.05 Nm s/rad). Forward dynamics is solved
// here with Eigen, independently of the controller code.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "jaco/control.h"
#include "jaco/model.h"
}

namespace ctrltest {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.002;
constexpr double kPeakNm[6] = {30.5, 30.5, 30.5, 6.8, 6.8, 6.8};
// HOME, robot degrees (hostsim's default start pose).
constexpr double kHomeRobotDeg[6] = {275, 167.5, 57.5, 240.7, 82.7, 75.6};

struct PlantCfg {
  double payload_kg = 0.0;
  double payload_com_m[3] = {0.0, 0.0, 0.05};
  bool armature = true;
  bool friction = true;
  double coulomb_Nm[6] = {0.5, 0.5, 0.4, 0.2, 0.2, 0.2};
  double viscous_Nms[6] = {0.3, 0.3, 0.2, 0.05, 0.05, 0.05};
  int substeps = 4;
};

inline void home_q(double q[6]) {
  jc_model_data_t d;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_model_robot_deg_to_dh_rad(&d, kHomeRobotDeg, q);
}

class Plant {
 public:
  explicit Plant(const PlantCfg& cfg) : cfg_(cfg) {
    jcm_payload_t p{cfg.payload_kg, {cfg.payload_com_m[0], cfg.payload_com_m[1], cfg.payload_com_m[2]}};
    jc_model_init(&m_, JC_MODEL_SCALAR_DOUBLE, cfg.payload_kg > 0 ? &p : nullptr);
    jc_model_data_reset(&d_, JC_MODEL_SCALAR_DOUBLE);
    for (int j = 0; j < 6; ++j) {
      const double rotor = j < 3 ? 5e-6 : 1e-6, n = j < 3 ? 160.0 : 110.0;
      arm_[j] = cfg.armature ? rotor * n * n : 0.0;
    }
  }
  void set(const double q[6], const double qd[6]) {
    std::memcpy(q_, q, sizeof(q_));
    std::memcpy(qd_, qd, sizeof(qd_));
  }
  // One control period with the torque held.
  bool step(const double tau[6]) {
    const double h = kDt / cfg_.substeps;
    for (int k = 0; k < cfg_.substeps; ++k) {
      double M[36], bias[6], zero[6] = {0, 0, 0, 0, 0, 0};
      jc_model_mass_matrix(&m_, &d_, q_, M);
      jc_model_rnea(&m_, &d_, q_, qd_, zero, bias);
      Eigen::Matrix<double, 6, 6> Me;
      Eigen::Matrix<double, 6, 1> rhs;
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < 6; ++c) Me(r, c) = M[6 * r + c];
        Me(r, r) += arm_[r];
        double fr = 0.0;
        if (cfg_.friction) {
          // Smooth Coulomb (20 mrad/s) so the explicit sub-steps stay stable.
          fr = cfg_.coulomb_Nm[r] * std::tanh(qd_[r] / 0.02) + cfg_.viscous_Nms[r] * qd_[r];
        }
        rhs(r) = tau[r] - bias[r] - fr;
      }
      Eigen::Matrix<double, 6, 1> qdd = Me.ldlt().solve(rhs);
      for (int j = 0; j < 6; ++j) {
        qd_[j] += h * qdd(j);
        q_[j] += h * qd_[j];
      }
    }
    for (int j = 0; j < 6; ++j)
      if (!std::isfinite(q_[j]) || !std::isfinite(qd_[j])) return false;
    return true;
  }
  const double* q() const { return q_; }
  const double* qd() const { return qd_; }

 private:
  PlantCfg cfg_;
  jc_model_t m_;
  jc_model_data_t d_;
  double arm_[6];
  double q_[6] = {}, qd_[6] = {};
};

// Pose of the flange: p and R from the (nominal) model.
inline void flange_pose(const double q[6], double p[3], double R[9]) {
  struct Nominal {
    jc_model_t m;
    jc_model_data_t d;
    Nominal() {
      jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
      jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    }
  };
  static Nominal nom;  // kinematics only: constants, and a scratch the tests share
  jc_model_t& m = nom.m;
  jc_model_data_t& d = nom.d;
  double T[16];
  jc_model_fk(&m, &d, q, T);
  for (int r = 0; r < 3; ++r) {
    p[r] = T[4 * r + 3];
    for (int c = 0; c < 3; ++c) R[3 * r + c] = T[4 * r + c];
  }
}

// Rotation angle of Ra^T Rb (rad), from the trace (acos is fine in a test).
inline double rot_angle(const double Ra[9], const double Rb[9]) {
  double tr = 0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) tr += Ra[3 * k + i] * Rb[3 * k + i];
  return std::acos(std::max(-1.0, std::min(1.0, 0.5 * (tr - 1.0))));
}

struct RunResult {
  bool ok = true;                    // no controller error, plant finite
  double rms_pos_mm = 0, max_pos_mm = 0;
  double rms_ori_deg = 0, max_ori_deg = 0;
  double final_pos_mm = 0, final_ori_deg = 0;
  double peak_tau_Nm[6] = {};
  double max_tau_ratio = 0;          // max over joints of |tau| / peak torque
  double max_abs_qd = 0;
  uint32_t n_dls_active = 0, n_saturated = 0, n_windup = 0;
  int steps = 0;
  std::string error;
};

struct RunCfg {
  std::string controller = "jt_pid";
  std::string trajectory = "task_cubic";
  double t_end_s = 20.0;
  PlantCfg plant;
  jc_ctrl_gains gains{};
  bool gains_set = false;
  jc_traj_params traj{};
  bool traj_set = false;
  double q0[6] = {};
  bool q0_set = false;
  // Optional per-cycle hook (time, reference, tau) for extra checks.
  void (*observe)(void* ctx, double t, const jc_reference& ref, const double q[6], const double tau[6]) = nullptr;
  void* ctx = nullptr;
};

inline RunResult run(const RunCfg& rc) {
  RunResult res;
  jc_model_t model;
  jc_model_data_t data;
  jc_model_init(&model, JC_MODEL_SCALAR_DOUBLE, nullptr);  // the controller's model: nominal, no payload
  jc_model_data_reset(&data, JC_MODEL_SCALAR_DOUBLE);
  jc_ctrl_model cm{&model, &data};

  jc_ctrl_gains g;
  if (rc.gains_set) g = rc.gains; else jc_ctrl_gains_default(&g);
  jc_controller c;
  jc_ctrl_status st = jc_controller_init(&c, rc.controller.c_str(), &g);
  if (st != JC_CTRL_OK) {
    res.ok = false;
    res.error = std::string("controller init: ") + jc_ctrl_status_name(st);
    return res;
  }
  jc_traj_params tp;
  if (rc.traj_set) tp = rc.traj; else jc_traj_params_default(&tp);
  jc_trajectory tr;
  st = jc_trajectory_init(&tr, rc.trajectory.c_str(), &tp);
  if (st != JC_CTRL_OK) {
    res.ok = false;
    res.error = std::string("trajectory init: ") + jc_ctrl_status_name(st);
    return res;
  }
  double q0[6], qd0[6] = {0, 0, 0, 0, 0, 0};
  if (rc.q0_set) std::memcpy(q0, rc.q0, sizeof(q0)); else home_q(q0);
  Plant plant(rc.plant);
  plant.set(q0, qd0);
  jc_joint_state s{};
  std::memcpy(s.q_rad, q0, sizeof(q0));
  jc_controller_reset(&c, &s);
  jc_trajectory_start(&tr, &cm, q0);

  jc_reference ref;
  std::memset(&ref, 0, sizeof(ref));
  const int n = static_cast<int>(std::lround(rc.t_end_s / kDt));
  double sum_p2 = 0, sum_o2 = 0;
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    std::memcpy(s.q_rad, plant.q(), sizeof(s.q_rad));
    std::memcpy(s.qd_rad_s, plant.qd(), sizeof(s.qd_rad_s));
    jc_trajectory_eval(&tr, t, &ref);
    double tau[6];
    st = jc_controller_step(&c, &cm, &s, &ref, tau);
    if (st != JC_CTRL_OK) {
      res.ok = false;
      res.error = std::string("step: ") + jc_ctrl_status_name(st) + " at t=" + std::to_string(t);
      return res;
    }
    if (rc.observe) rc.observe(rc.ctx, t, ref, s.q_rad, tau);
    // Errors against the task reference (or FK of the joint reference).
    double p[3], R[9], pd[3], Rd[9];
    flange_pose(s.q_rad, p, R);
    if (ref.task_valid) {
      std::memcpy(pd, ref.x_m, sizeof(pd));
      std::memcpy(Rd, ref.R_base_ee, sizeof(Rd));
    } else {
      flange_pose(ref.q_rad, pd, Rd);
    }
    const double ep = 1e3 * std::sqrt((pd[0] - p[0]) * (pd[0] - p[0]) + (pd[1] - p[1]) * (pd[1] - p[1]) +
                                      (pd[2] - p[2]) * (pd[2] - p[2]));
    const double eo = rot_angle(R, Rd) / kDeg;
    sum_p2 += ep * ep;
    sum_o2 += eo * eo;
    res.max_pos_mm = std::max(res.max_pos_mm, ep);
    res.max_ori_deg = std::max(res.max_ori_deg, eo);
    res.final_pos_mm = ep;
    res.final_ori_deg = eo;
    for (int j = 0; j < 6; ++j) {
      res.peak_tau_Nm[j] = std::max(res.peak_tau_Nm[j], std::fabs(tau[j]));
      res.max_tau_ratio = std::max(res.max_tau_ratio, std::fabs(tau[j]) / kPeakNm[j]);
      res.max_abs_qd = std::max(res.max_abs_qd, std::fabs(plant.qd()[j]));
    }
    if (!plant.step(tau)) {
      res.ok = false;
      res.error = "plant diverged at t=" + std::to_string(t);
      return res;
    }
    res.steps = k + 1;
  }
  res.rms_pos_mm = std::sqrt(sum_p2 / n);
  res.rms_ori_deg = std::sqrt(sum_o2 / n);
  res.n_dls_active = c.state.task.n_dls_active;
  res.n_saturated = c.state.task.n_saturated;
  res.n_windup = c.state.task.n_windup;
  return res;
}

inline void print(const char* name, const RunResult& r) {
  std::printf("%-28s ok=%d pos rms %.2f max %.2f final %.2f mm | ori rms %.2f max %.2f final %.2f deg | "
              "peak tau %.2f %.2f %.2f %.2f %.2f %.2f Nm (%.0f%% of peak) | dls %u sat %u windup %u %s\n",
              name, r.ok, r.rms_pos_mm, r.max_pos_mm, r.final_pos_mm, r.rms_ori_deg, r.max_ori_deg,
              r.final_ori_deg, r.peak_tau_Nm[0], r.peak_tau_Nm[1], r.peak_tau_Nm[2], r.peak_tau_Nm[3],
              r.peak_tau_Nm[4], r.peak_tau_Nm[5], 100 * r.max_tau_ratio, r.n_dls_active, r.n_saturated,
              r.n_windup, r.error.c_str());
}

}  // namespace ctrltest
