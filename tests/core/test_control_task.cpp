// Task-space controllers and trajectories: registry, validation, defaults (Tables
// 5.2-5.5), the cubic of eq 5.1-5.2 with its joint reference, the quintics, and an
// unreachable target. Closed-loop experiments: test_control_experiments.cpp.
#include <gtest/gtest.h>

#include "test_control_plant.hpp"

using namespace ctrltest;

namespace {

Eigen::Matrix<double, 6, 6> jac(const double q[6]) {
  jc_model_t m;
  jc_model_data_t d;
  jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  double J[36];
  jc_model_jacobian(&m, &d, q, JCM_FRAME_BASE, J);
  return Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(J);
}

// The model the trajectories plan on: the nominal arm (kinematics only).
const jc_ctrl_model* nominal() {
  static jc_model_t m;
  static jc_model_data_t d;
  static const jc_ctrl_model cm = [] {
    jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
    jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    return jc_ctrl_model{&m, &d};
  }();
  return &cm;
}

}  // namespace

// ---------------------------------------------------------------- registry, validation

TEST(ControlTask, RegistryAndValidation) {
  for (const char* n : {"jt_pid", "nullspace_pinv", "nullspace_dyn", "posture_ref"}) {
    ASSERT_NE(jc_controller_find(n), nullptr) << n;
    jc_ctrl_gains g;
    jc_ctrl_gains_default(&g);
    jc_controller c;
    EXPECT_EQ(jc_controller_init(&c, n, &g), JC_CTRL_OK) << n;
    g.jt_kp_pos_N_m[1] = -1.0;
    EXPECT_EQ(jc_controller_init(&c, n, &g), JC_CTRL_ERR_GAINS) << n;
    jc_ctrl_gains_default(&g);
    g.pr_kv_1_s[5] = NAN;
    EXPECT_EQ(jc_controller_init(&c, n, &g), JC_CTRL_ERR_GAINS) << n;
    jc_ctrl_gains_default(&g);
    g.period_s = 0.0;
    EXPECT_EQ(jc_controller_init(&c, n, &g), JC_CTRL_ERR_GAINS) << n;
    jc_ctrl_gains_default(&g);
    g.friction_ff = true;
    g.fric_eps_rad_s = 0.0;
    EXPECT_EQ(jc_controller_init(&c, n, &g), JC_CTRL_ERR_GAINS) << n;
  }
  for (const char* n : {"task_cubic", "task_quintic", "quintic"}) ASSERT_NE(jc_trajectory_find(n), nullptr) << n;

  // Table 5.2 / 5.4 / 5.5 defaults.
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  EXPECT_EQ(g.jt_kp_pos_N_m[0], 400.0);
  EXPECT_EQ(g.jt_ki_pos_N_ms[1], 150.0);
  EXPECT_EQ(g.jt_kd_pos_Ns_m[2], 25.0);
  EXPECT_EQ(g.jt_kp_ori_Nm_rad[0], 20.0);
  EXPECT_EQ(g.jt_ki_ori_Nm_rads[1], 8.0);
  EXPECT_EQ(g.jt_kd_ori_Nms_rad[2], 1.5);
  EXPECT_EQ(g.pr_kp_pos_1_s[0], 80.0);
  EXPECT_EQ(g.pr_ki_pos_1_s2[0], 20.0);
  EXPECT_EQ(g.pr_kd_pos[0], 5.0);
  EXPECT_EQ(g.pr_kp_ori_1_s[0], 25.0);
  EXPECT_EQ(g.pr_ki_ori_1_s2[0], 10.0);
  EXPECT_EQ(g.pr_kd_ori[0], 3.5);
  const double kv[6] = {60.5, 70.5, 87.5, 90, 90, 600};
  for (int j = 0; j < 6; ++j) EXPECT_EQ(g.pr_kv_1_s[j], kv[j]);
  EXPECT_EQ(g.kp_1_s2[5], 850.0);  // Table 5.3 untouched

  // Non-finite state: error, and the torque is NaN (never a command).
  jc_model_t m;
  jc_model_data_t d;
  jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_ctrl_model cm{&m, &d};
  jc_controller c;
  ASSERT_EQ(jc_controller_init(&c, "jt_pid", &g), JC_CTRL_OK);
  jc_joint_state s{};
  home_q(s.q_rad);
  jc_controller_reset(&c, &s);
  jc_reference ref;
  std::memset(&ref, 0, sizeof(ref));
  std::memcpy(ref.q_rad, s.q_rad, sizeof(ref.q_rad));
  double tau[6];
  EXPECT_EQ(jc_controller_step(&c, &cm, &s, &ref, tau), JC_CTRL_OK);
  s.qd_rad_s[2] = NAN;
  EXPECT_EQ(jc_controller_step(&c, &cm, &s, &ref, tau), JC_CTRL_ERR_NONFINITE);
  for (double t : tau) EXPECT_TRUE(std::isnan(t));
}

// ---------------------------------------------------------------- trajectories

TEST(ControlTask, CubicIsEq51FromFkOfHome) {
  jc_traj_params tp;
  jc_traj_params_default(&tp);
  jc_trajectory tr;
  ASSERT_EQ(jc_trajectory_init(&tr, "task_cubic", &tp), JC_CTRL_OK);
  double q0[6];
  home_q(q0);
  jc_trajectory_start(&tr, nominal(), q0);
  ASSERT_EQ(tr.plan.status, JC_CTRL_OK);
  std::printf("IK of eq 5.1-5.2 from HOME: worst residual %.4f, at t_f %.4f (m + rad)\n",
              tr.plan.ik_residual_max, tr.plan.ik_residual_end);

  // FK(HOME) is eq 5.2's X_0 to 2 mm and 0.5 deg of rotation (Euler components to
  // 1 deg): the flange is the thesis's end effector.
  const double x0[3] = {0.212444, -0.257293, 0.506643}, e0[3] = {1.65789, 1.11875, 0.113634};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(tr.plan.x0_m[i], x0[i], 2e-3);
    EXPECT_NEAR(tr.plan.euler0_rad[i], e0[i], 1.0 * kDeg);
  }
  {
    jc_model_data_t d;
    jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    double Ra[9], Rb[9];
    jc_model_euler_xyz_to_R(&d, e0, Ra);
    jc_model_euler_xyz_to_R(&d, tr.plan.euler0_rad, Rb);
    std::printf("FK(HOME) vs eq 5.2 X_0: rotation %.3f deg\n", rot_angle(Ra, Rb) / kDeg);
    EXPECT_LT(rot_angle(Ra, Rb), 0.5 * kDeg);
  }
  // Eq 5.1 at 0, t_f/2, t_f and beyond.
  const double tf = 16.0;
  for (double t : {0.0, 4.0, 8.0, 12.0, 16.0, 20.0}) {
    jc_reference r;
    std::memset(&r, 0, sizeof(r));
    jc_trajectory_eval(&tr, t, &r);
    ASSERT_TRUE(r.task_valid);
    const double tc = std::min(t, tf);
    const double s = 3 * tc * tc / (tf * tf) - 2 * tc * tc * tc / (tf * tf * tf);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(r.x_m[i], tr.plan.x0_m[i] + (tp.x_f_m[i] - tr.plan.x0_m[i]) * s, 1e-12) << t;
      EXPECT_NEAR(r.euler_xyz_rad[i], tr.plan.euler0_rad[i] + (tp.euler_f_rad[i] - tr.plan.euler0_rad[i]) * s,
                  1e-12) << t;
    }
    // R_d is eq 4.4 of the Euler angles (checked against the model's own).
    jc_model_data_t d;
    jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    double R[9];
    jc_model_euler_xyz_to_R(&d, r.euler_xyz_rad, R);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(r.R_base_ee[k], R[k], 1e-12);
  }
  // Derivatives: central differences of x, R (w from Rdot R^T), v, w.
  const double h = 1e-5;
  for (double t : {1.0, 5.0, 9.3, 15.0}) {
    jc_reference a, b, c;
    jc_trajectory_eval(&tr, t - h, &a);
    jc_trajectory_eval(&tr, t, &c);
    jc_trajectory_eval(&tr, t + h, &b);
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Ra(a.R_base_ee), Rb(b.R_base_ee),
        Rc(c.R_base_ee);
    Eigen::Matrix3d W = (Rb - Ra) / (2 * h) * Rc.transpose();
    const double w_fd[3] = {W(2, 1), W(0, 2), W(1, 0)};
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(c.v_m_s[i], (b.x_m[i] - a.x_m[i]) / (2 * h), 1e-8);
      EXPECT_NEAR(c.a_m_s2[i], (b.v_m_s[i] - a.v_m_s[i]) / (2 * h), 1e-7);
      EXPECT_NEAR(c.w_rad_s[i], w_fd[i], 1e-8);
      EXPECT_NEAR(c.wd_rad_s2[i], (b.w_rad_s[i] - a.w_rad_s[i]) / (2 * h), 1e-7);
    }
  }
  // Joint reference: FK(q_ref) on the path (Hermite between IK knots) where the path
  // is regular, and J q_ref' = [v; w] there.
  for (double t = 0.0; t <= 16.0; t += 0.25) {
    if ((t > 5.0 && t < 7.5) || t > 14.8) continue;  // wrist singularity, reach boundary
    jc_reference r;
    jc_trajectory_eval(&tr, t, &r);
    double p[3], R[9];
    flange_pose(r.q_rad, p, R);
    const double ep = std::sqrt((p[0] - r.x_m[0]) * (p[0] - r.x_m[0]) + (p[1] - r.x_m[1]) * (p[1] - r.x_m[1]) +
                                (p[2] - r.x_m[2]) * (p[2] - r.x_m[2]));
    EXPECT_LT(ep, 2e-4) << "t=" << t;
    EXPECT_LT(rot_angle(R, r.R_base_ee), 1e-3) << "t=" << t;
    Eigen::Matrix<double, 6, 1> tw = jac(r.q_rad) * Eigen::Map<Eigen::Matrix<double, 6, 1>>(r.qd_rad_s);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(tw(i), r.v_m_s[i], 2e-3) << "t=" << t;
      EXPECT_NEAR(tw(3 + i), r.w_rad_s[i], 1e-2) << "t=" << t;
    }
  }
  // Eq 5.2's X_f is just beyond the reach of the nominal kinematics (the IK's best is
  // ~4 mm + mrad away); a fact of the thesis's data the experiments inherit.
  EXPECT_GT(tr.plan.ik_residual_end, 1e-3);
  EXPECT_LT(tr.plan.ik_residual_end, 0.03);
}

TEST(ControlTask, LiteralX0AndQuinticScaling) {
  jc_traj_params tp;
  jc_traj_params_default(&tp);
  tp.start_from_fk = false;
  jc_trajectory tr;
  ASSERT_EQ(jc_trajectory_init(&tr, "task_quintic", &tp), JC_CTRL_OK);
  double q0[6];
  home_q(q0);
  jc_trajectory_start(&tr, nominal(), q0);
  ASSERT_EQ(tr.plan.status, JC_CTRL_OK);
  jc_reference r;
  jc_trajectory_eval(&tr, 0.0, &r);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.x_m[i], tp.x_0_m[i]);
    EXPECT_EQ(r.euler_xyz_rad[i], tp.euler_0_rad[i]);
    EXPECT_EQ(r.a_m_s2[i], 0.0);  // quintic: no acceleration step at the start
    EXPECT_EQ(r.v_m_s[i], 0.0);
  }
  jc_trajectory_eval(&tr, 8.0, &r);  // s(1/2) = 1/2 for both scalings
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.x_m[i], 0.5 * (tp.x_0_m[i] + tp.x_f_m[i]), 1e-12);
  jc_trajectory_eval(&tr, 16.0 - 1e-9, &r);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.a_m_s2[i], 0.0, 1e-6);

  // Joint quintic: q0 -> q_f (wrapped), rest to rest, analytic derivatives.
  jc_traj_params_default(&tp);
  tp.duration_s = 4.0;
  for (int j = 0; j < 6; ++j) tp.q_f_rad[j] = q0[j] + (j % 2 ? 0.3 : -0.4);
  tp.q_f_rad[3] += 2 * kPi;  // one turn more: the short way is taken
  ASSERT_EQ(jc_trajectory_init(&tr, "quintic", &tp), JC_CTRL_OK);
  jc_trajectory_start(&tr, nominal(), q0);
  jc_trajectory_eval(&tr, 4.0, &r);
  EXPECT_FALSE(r.task_valid);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(r.q_rad[j], q0[j] + (j % 2 ? 0.3 : -0.4), 1e-12);
    EXPECT_EQ(r.qd_rad_s[j], 0.0);
  }
  const double h = 1e-5;
  jc_reference a, b, c;
  jc_trajectory_eval(&tr, 1.3 - h, &a);
  jc_trajectory_eval(&tr, 1.3, &c);
  jc_trajectory_eval(&tr, 1.3 + h, &b);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(c.qd_rad_s[j], (b.q_rad[j] - a.q_rad[j]) / (2 * h), 1e-8);
    EXPECT_NEAR(c.qdd_rad_s2[j], (b.qd_rad_s[j] - a.qd_rad_s[j]) / (2 * h), 1e-7);
  }
  tp.duration_s = -1;
  EXPECT_EQ(jc_trajectory_init(&tr, "quintic", &tp), JC_CTRL_ERR_PARAMS);
  jc_traj_params_default(&tp);
  tp.x_f_m[0] = 3.0;  // metres, not millimetres or a typo: refused
  EXPECT_EQ(jc_trajectory_init(&tr, "task_cubic", &tp), JC_CTRL_ERR_PARAMS);
}

TEST(ControlTask, UnreachableTargetFaultsAtTheFirstCycle) {
  jc_traj_params tp;
  jc_traj_params_default(&tp);
  tp.x_f_m[0] = 0.9;
  tp.x_f_m[1] = -0.9;
  tp.x_f_m[2] = 0.0;  // 1.27 m from the base: out of reach
  jc_trajectory tr;
  ASSERT_EQ(jc_trajectory_init(&tr, "task_cubic", &tp), JC_CTRL_OK);
  double q0[6];
  home_q(q0);
  jc_trajectory_start(&tr, nominal(), q0);
  EXPECT_EQ(tr.plan.status, JC_CTRL_ERR_PARAMS);
  jc_reference r;
  jc_trajectory_eval(&tr, 0.1, &r);
  EXPECT_TRUE(std::isnan(r.q_rad[0]));
  jc_model_t m;
  jc_model_data_t d;
  jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_ctrl_model cm{&m, &d};
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  jc_controller c;
  ASSERT_EQ(jc_controller_init(&c, "jt_pid", &g), JC_CTRL_OK);
  jc_joint_state s{};
  std::memcpy(s.q_rad, q0, sizeof(q0));
  jc_controller_reset(&c, &s);
  double tau[6];
  EXPECT_EQ(jc_controller_step(&c, &cm, &s, &r, tau), JC_CTRL_ERR_NONFINITE);
}

TEST(ControlTask, PlanIsTheSameOnAnyModelOfTheArm) {
  // The plan is kinematics only: made on a model carrying a payload, with scratch
  // left over from other calls, it is bit for bit the plan of a fresh nominal model.
  for (const char* name : {"task_cubic", "task_quintic"}) {
    jc_traj_params tp;
    jc_traj_params_default(&tp);
    double q0[6];
    home_q(q0);
    jc_trajectory fresh, used;
    ASSERT_EQ(jc_trajectory_init(&fresh, name, &tp), JC_CTRL_OK);
    ASSERT_EQ(jc_trajectory_init(&used, name, &tp), JC_CTRL_OK);
    jc_trajectory_start(&fresh, nominal(), q0);
    jc_model_t m;
    jc_model_data_t d;
    jcm_payload_t pay{1.3, {0.01, -0.02, 0.07}};
    ASSERT_EQ(jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, &pay), JCM_OK);
    jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    const double qx[6] = {0.3, 2.0, -1.0, 0.5, 2.5, -0.7}, qdx[6] = {1, -1, 0.5, 2, -2, 1};
    double M[36], tau[6];
    jc_model_mass_matrix(&m, &d, qx, M);
    jc_model_rnea(&m, &d, qx, qdx, qdx, tau);
    const jc_ctrl_model cm{&m, &d};
    jc_trajectory_start(&used, &cm, q0);
    ASSERT_EQ(fresh.plan.status, JC_CTRL_OK) << name;
    EXPECT_EQ(std::memcmp(&fresh.plan, &used.plan, sizeof(fresh.plan)), 0) << name;
  }
  // No model: a task trajectory stays unplanned (NaN at eval, refused downstream).
  jc_traj_params tp;
  jc_traj_params_default(&tp);
  jc_trajectory tr;
  ASSERT_EQ(jc_trajectory_init(&tr, "task_cubic", &tp), JC_CTRL_OK);
  double q0[6];
  home_q(q0);
  jc_trajectory_start(&tr, nullptr, q0);
  EXPECT_EQ(tr.plan.status, JC_CTRL_ERR_PARAMS);
}
