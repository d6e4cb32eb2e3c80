// Properties of the task-space laws: the null-space projections of eq 4.10-4.13,
// angle-axis against quaternion errors, the Coriolis option, the gain designer,
// and finite, limited torques through a near-singular pose.
#include <gtest/gtest.h>

#include <random>

#include "test_control_plant.hpp"

using namespace ctrltest;

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Ctx {
  jc_model_t m;
  jc_model_data_t d;
  jc_ctrl_model cm;
  Ctx() {
    jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
    jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
    cm = {&m, &d};
  }
  Mat6 J(const double q[6]) {
    double Jr[36];
    jc_model_jacobian(&m, &d, q, JCM_FRAME_BASE, Jr);
    return Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(Jr);
  }
  Mat6 M(const double q[6]) {
    double Mr[36];
    jc_model_mass_matrix(&m, &d, q, Mr);
    return Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(Mr);
  }
  Vec6 g(const double q[6]) {
    double gr[6];
    jc_model_gravity(&m, &d, q, gr);
    return Eigen::Map<Vec6>(gr);
  }
};

// A random pose near HOME, away from singularities (checked by the caller).
void random_q(std::mt19937_64& rng, double q[6]) {
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  home_q(q);
  for (int j = 0; j < 6; ++j) q[j] += u(rng);
}

double sigma_min_v(Ctx& c, const double q[6]) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(c.J(q).topRows(3))};
  return svd.singularValues()(2);
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double a) {
  return Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix();
}

}  // namespace

// Eq 4.11 with W = M: tau_N = (I - J_v^T J#^T) tau_0 gives no flange acceleration
// along the primary task: J_v M^-1 tau_N = 0. With W = I: J#^T tau_N = 0, i.e.
// J_v tau_N = 0 (tau_N is orthogonal to the rows of J_v).
TEST(ControlProps, NullSpaceProjectionsDoNotDisturbThePrimaryTask) {
  Ctx c;
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  double worst_dyn = 0, worst_pinv = 0;
  int used = 0;
  for (int k = 0; k < 200; ++k) {
    double q[6];
    random_q(rng, q);
    if (sigma_min_v(c, q) < 0.05) continue;  // regular poses: no damping applies
    ++used;
    double tau0[6], tn[6], mu = 0;
    for (double& t : tau0) t = n(rng);
    const Vec6 t0 = Eigen::Map<Vec6>(tau0);
    const Eigen::Matrix<double, 3, 6> Jv = c.J(q).topRows(3);
    const Mat6 Minv = c.M(q).inverse();

    ASSERT_EQ(jc_ctrl_nullspace_project(&c.cm, &g, q, true, tau0, tn, &mu), JC_CTRL_OK);
    Vec6 tN = Eigen::Map<Vec6>(tn);
    const double rel_dyn = (Jv * Minv * tN).norm() / (Jv * Minv * t0).norm();
    worst_dyn = std::max(worst_dyn, rel_dyn);
    EXPECT_GT(tN.norm(), 0.05 * t0.norm());  // not trivially zero
    ASSERT_GT(mu, g.dls_mu0);

    ASSERT_EQ(jc_ctrl_nullspace_project(&c.cm, &g, q, false, tau0, tn, &mu), JC_CTRL_OK);
    tN = Eigen::Map<Vec6>(tn);
    const double rel_pinv = (Jv * tN).norm() / (Jv * t0).norm();
    worst_pinv = std::max(worst_pinv, rel_pinv);
    EXPECT_GT(tN.norm(), 0.05 * t0.norm());
    // And it is not the dynamically consistent one (different W, different projector).
    EXPECT_GT((Jv * Minv * tN).norm() / (Jv * Minv * t0).norm(), 1e-6);
  }
  std::printf("%d poses: max |J_v M^-1 tau_N| / |J_v M^-1 tau_0| = %.2e (W = M), "
              "max |J_v tau_N| / |J_v tau_0| = %.2e (W = I)\n", used, worst_dyn, worst_pinv);
  EXPECT_GT(used, 100);
  EXPECT_LT(worst_dyn, 1e-10);
  EXPECT_LT(worst_pinv, 1e-10);
}

// The same end to end through the controllers: with the position gains zero the
// whole command minus the bias is the projected orientation torque.
TEST(ControlProps, NullspaceControllersOutputOnlyNullSpaceTorqueWithoutPositionGains) {
  Ctx c;
  for (bool dyn : {false, true}) {
    jc_ctrl_gains g;
    jc_ctrl_gains_default(&g);
    g.coriolis = false;
    for (int i = 0; i < 3; ++i) g.jt_kp_pos_N_m[i] = g.jt_ki_pos_N_ms[i] = g.jt_kd_pos_Ns_m[i] = 0.0;
    jc_controller ctl;
    ASSERT_EQ(jc_controller_init(&ctl, dyn ? "nullspace_dyn" : "nullspace_pinv", &g), JC_CTRL_OK);
    jc_joint_state s{};
    home_q(s.q_rad);
    for (int j = 0; j < 6; ++j) s.qd_rad_s[j] = 0.1 * (j - 2.5);
    jc_controller_reset(&ctl, &s);
    // Reference: a rotated orientation at another position.
    double p[3], R[9];
    flange_pose(s.q_rad, p, R);
    jc_reference ref;
    std::memset(&ref, 0, sizeof(ref));
    ref.task_valid = true;
    Eigen::Matrix3d Rd = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R) *
                         rot(Eigen::Vector3d(1, 2, 3), 0.4);
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ref.R_base_ee) = Rd;
    for (int i = 0; i < 3; ++i) ref.x_m[i] = p[i] + 0.05;
    double tau[6];
    ASSERT_EQ(jc_controller_step(&ctl, &c.cm, &s, &ref, tau), JC_CTRL_OK);
    const Vec6 tN = Eigen::Map<Vec6>(tau) - c.g(s.q_rad);
    const Eigen::Matrix<double, 3, 6> Jv = c.J(s.q_rad).topRows(3);
    const Mat6 W = dyn ? Mat6(c.M(s.q_rad).inverse()) : Mat6(Mat6::Identity());
    EXPECT_GT(tN.norm(), 0.1) << "the orientation error must produce torque";
    EXPECT_LT((Jv * W * tN).norm(), 1e-10 * (Jv * W).norm() * tN.norm()) << (dyn ? "W = M" : "W = I");
  }
}

// Recover the flange-frame orientation error e a controller used: with only Kp,o = 1
// (everything else zero, no Coriolis) jt_pid commands tau - g = J^T [0; R_c e].
static Eigen::Vector3d error_used(Ctx& c, const double q[6], const Eigen::Matrix3d& Rd, bool quat,
                                  uint32_t* n_sing, bool soft = false) {
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  g.coriolis = false;
  g.orient_quat = quat;
  g.orient_aa_soft = soft;  // literal eq 4.7 unless asked
  g.jt_mu_max_Nm = 0.0;
  for (int i = 0; i < 3; ++i) {
    g.jt_kp_pos_N_m[i] = g.jt_ki_pos_N_ms[i] = g.jt_kd_pos_Ns_m[i] = 0.0;
    g.jt_kp_ori_Nm_rad[i] = 1.0;
    g.jt_ki_ori_Nm_rads[i] = g.jt_kd_ori_Nms_rad[i] = 0.0;
  }
  jc_controller ctl;
  EXPECT_EQ(jc_controller_init(&ctl, "jt_pid", &g), JC_CTRL_OK);
  jc_joint_state s{};
  std::memcpy(s.q_rad, q, sizeof(s.q_rad));
  jc_controller_reset(&ctl, &s);
  double p[3], R[9];
  flange_pose(q, p, R);
  jc_reference ref;
  std::memset(&ref, 0, sizeof(ref));
  ref.task_valid = true;
  std::memcpy(ref.x_m, p, sizeof(p));
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ref.R_base_ee) = Rd;
  double tau[6];
  EXPECT_EQ(jc_controller_step(&ctl, &c.cm, &s, &ref, tau), JC_CTRL_OK);
  const Vec6 F = c.J(q).transpose().fullPivLu().solve(Eigen::Map<Vec6>(tau) - c.g(q));
  if (n_sing) *n_sing = ctl.state.task.n_orient_singular;
  return Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R).transpose() * F.tail<3>();
}

TEST(ControlProps, QuaternionAndAngleAxisErrorsAgreeAndQuaternionIsDefinedAtPi) {
  Ctx c;
  double q[6];
  home_q(q);
  double p[3], Rr[9];
  flange_pose(q, p, Rr);
  const Eigen::Matrix3d Rc = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(Rr);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d axis_f = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double th = 0.05 + 2.9 * (k / 39.0);  // 0.05 .. 2.95 rad
    const Eigen::Matrix3d Rd = Rc * rot(axis_f, th);  // rotation about a flange axis
    const Eigen::Vector3d ea = error_used(c, q, Rd, false, nullptr);
    const Eigen::Vector3d eq = error_used(c, q, Rd, true, nullptr);
    // Angle-axis: theta nu (eq 4.7); quaternion: 2 sin(theta/2) nu; same axis.
    EXPECT_NEAR((ea - th * axis_f).norm(), 0.0, 1e-8) << th;
    EXPECT_NEAR((eq - 2 * std::sin(th / 2) * axis_f).norm(), 0.0, 1e-8) << th;
    // The continuous dead band: (theta - 0.03) nu.
    const Eigen::Vector3d es = error_used(c, q, Rd, false, nullptr, true);
    EXPECT_NEAR((es - (th - 0.03) * axis_f).norm(), 0.0, 1e-8) << th;
    if (th < 0.3) {
      EXPECT_LT((ea - eq).norm(), th * th * th / 24 + 1e-9) << th;
    }
  }
  // At pi: the quaternion error is well defined (|e| = 2 about the true axis, up to
  // sign, which both are), angle-axis is clamped to pi - 0.03 and counts it.
  const Eigen::Vector3d ax(0.0, 0.6, 0.8);
  uint32_t n_sing = 0;
  const Eigen::Vector3d eq = error_used(c, q, Rc * rot(ax, kPi), true, nullptr);
  const Eigen::Vector3d ea = error_used(c, q, Rc * rot(ax, kPi), false, &n_sing);
  EXPECT_NEAR(eq.norm(), 2.0, 1e-9);
  EXPECT_NEAR(std::fabs(eq.normalized().dot(ax)), 1.0, 1e-9);
  EXPECT_TRUE(ea.allFinite());
  EXPECT_LE(ea.norm(), kPi - 0.03 + 1e-9);
  EXPECT_EQ(n_sing, 1u);
  // Inside the thesis's 0.03 rad dead band angle-axis gives 0, the quaternion does not.
  const Eigen::Vector3d small_a = error_used(c, q, Rc * rot(ax, 0.02), false, nullptr);
  const Eigen::Vector3d small_q = error_used(c, q, Rc * rot(ax, 0.02), true, nullptr);
  EXPECT_LT(small_a.norm(), 1e-12);
  EXPECT_LT(error_used(c, q, Rc * rot(ax, 0.02), false, nullptr, true).norm(), 1e-12);
  // Continuity at the threshold: just above it the soft error is ~0, the literal 0.03.
  EXPECT_LT(error_used(c, q, Rc * rot(ax, 0.0301), false, nullptr, true).norm(), 2e-4);
  EXPECT_GT(error_used(c, q, Rc * rot(ax, 0.0301), false, nullptr, false).norm(), 0.03);
  EXPECT_NEAR(small_q.norm(), 2 * std::sin(0.01), 1e-9);
}

TEST(ControlProps, CoriolisOptionAddsExactlyCqd) {
  Ctx c;
  for (const char* name : {"jt_pid", "nullspace_pinv", "nullspace_dyn", "posture_ref"}) {
    double tau_on[6], tau_off[6];
    jc_joint_state s{};
    home_q(s.q_rad);
    for (int j = 0; j < 6; ++j) s.qd_rad_s[j] = 0.3 * (j % 2 ? 1 : -1);
    for (bool cor : {true, false}) {
      jc_ctrl_gains g;
      jc_ctrl_gains_default(&g);
      g.coriolis = cor;
      jc_controller ctl;
      ASSERT_EQ(jc_controller_init(&ctl, name, &g), JC_CTRL_OK);
      jc_controller_reset(&ctl, &s);
      jc_reference ref;
      std::memset(&ref, 0, sizeof(ref));
      std::memcpy(ref.q_rad, s.q_rad, sizeof(ref.q_rad));
      ref.q_rad[1] += 0.05;
      ASSERT_EQ(jc_controller_step(&ctl, &c.cm, &s, &ref, cor ? tau_on : tau_off), JC_CTRL_OK);
    }
    double cqd[6], zero[6] = {0, 0, 0, 0, 0, 0}, gq[6];
    jc_model_rnea(&c.m, &c.d, s.q_rad, s.qd_rad_s, zero, cqd);
    jc_model_gravity(&c.m, &c.d, s.q_rad, gq);
    double diff = 0;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(tau_on[j] - tau_off[j], cqd[j] - gq[j], 1e-12) << name << " joint " << j;
      diff += std::fabs(cqd[j] - gq[j]);
    }
    EXPECT_GT(diff, 1e-3);  // C qd is not negligible at this speed
  }
}

// A joint quintic from HOME into an outstretched (position-singular) pose and back
// out: every task controller stays finite, within the actuator peaks, and the damped
// inverses engage. The task controllers follow FK of the joint reference.
TEST(ControlProps, NearSingularPoseGivesFiniteLimitedTorques) {
  Ctx c;
  double q0[6];
  home_q(q0);
  // The wrist straight (q5 = -pi: axes 4 and 6 line up; eq 5.2's path crosses it):
  // J loses rank. J_v of this arm keeps its rank there (the wrist offsets give joints
  // 4-6 linear columns), so the position inverses stay regular unless told to damp.
  double qs[6];
  std::memcpy(qs, q0, sizeof(qs));
  qs[4] = -kPi;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(c.J(qs))}, svd0{Eigen::MatrixXd(c.J(q0))};
  std::printf("wrist-singular target: sigma_min(J) = %.2e (HOME %.2e), sigma_min(J_v) = %.2e\n",
              svd.singularValues()(5), svd0.singularValues()(5), sigma_min_v(c, qs));
  ASSERT_LT(svd.singularValues()(5), 0.1 * svd0.singularValues()(5));
  for (const char* name : {"jt_pid", "nullspace_pinv", "nullspace_dyn", "posture_ref"}) {
    RunCfg rc;
    rc.controller = name;
    rc.trajectory = "quintic";
    jc_traj_params_default(&rc.traj);
    rc.traj.duration_s = 3.0;
    std::memcpy(rc.traj.q_f_rad, qs, sizeof(qs));
    rc.traj_set = true;
    rc.t_end_s = 4.0;
    jc_ctrl_gains_default(&rc.gains);
    rc.gains_set = true;
    rc.gains.friction_ff = true;
    for (int j = 0; j < 6; ++j) {
      rc.gains.fric_coulomb_Nm[j] = rc.plant.coulomb_Nm[j];
      rc.gains.fric_viscous_Nms_rad[j] = rc.plant.viscous_Nms[j];
    }
    const RunResult r = run(rc);
    print((std::string(name) + " -> singular").c_str(), r);
    ASSERT_TRUE(r.ok) << name << ": " << r.error;
    EXPECT_LT(r.max_tau_ratio, 1.0) << name;
    EXPECT_LT(r.max_abs_qd, 2.2) << name << ": joint speed beyond the no-load speed";
    EXPECT_LT(r.max_pos_mm, 30.0) << name;
    if (std::string(name) == "posture_ref") {
      EXPECT_GT(r.n_dls_active, 0u) << name << ": damping never engaged";
    }
  }
  // Forced damping everywhere (mu0 = 1): the null-space laws stay finite and bounded
  // while the damped projector leaks into the primary task.
  for (const char* name : {"nullspace_pinv", "nullspace_dyn"}) {
    RunCfg rc;
    rc.controller = name;
    rc.t_end_s = 6.0;
    jc_ctrl_gains_default(&rc.gains);
    rc.gains_set = true;
    rc.gains.dls_mu0 = 1.0;
    const RunResult r = run(rc);
    print((std::string(name) + " mu0=1").c_str(), r);
    ASSERT_TRUE(r.ok) << name << ": " << r.error;
    EXPECT_EQ(r.n_dls_active, static_cast<uint32_t>(r.steps)) << name;
    EXPECT_LT(r.max_tau_ratio, 1.0) << name;
  }
}

TEST(ControlProps, GainDesignIsCriticallyDamped) {
  double kp, kd, ki;
  ASSERT_EQ(jc_gain_pd(10.0, 1.0, 1.0, 0.002, &kp, &kd), JC_CTRL_OK);
  EXPECT_DOUBLE_EQ(kp, 100.0);
  EXPECT_DOUBLE_EQ(kd, 20.0);
  ASSERT_EQ(jc_gain_pid(10.0, 2.0, 0.002, &kp, &ki, &kd), JC_CTRL_OK);
  EXPECT_DOUBLE_EQ(kp, 600.0);
  EXPECT_DOUBLE_EQ(ki, 2000.0);
  EXPECT_DOUBLE_EQ(kd, 60.0);
  EXPECT_EQ(jc_gain_pd(-1.0, 1.0, 1.0, 0.002, &kp, &kd), JC_CTRL_ERR_PARAMS);
  EXPECT_EQ(jc_gain_pd(10.0, -0.1, 1.0, 0.002, &kp, &kd), JC_CTRL_ERR_PARAMS);
  EXPECT_EQ(jc_gain_pd(300.0, 1.0, 1.0, 0.002, &kp, &kd), JC_CTRL_ERR_PARAMS);  // w dt = 0.6
  EXPECT_EQ(jc_gain_pid(NAN, 1.0, 0.002, &kp, &ki, &kd), JC_CTRL_ERR_PARAMS);
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  EXPECT_EQ(jc_gain_design_posture(40.0, 20.0, 0.002, &g), JC_CTRL_ERR_PARAMS);  // loops too close
  ASSERT_EQ(jc_gain_design_posture(80.0, 10.0, 0.002, &g), JC_CTRL_OK);
  EXPECT_DOUBLE_EQ(g.pr_kv_1_s[5], 80.0);
  EXPECT_DOUBLE_EQ(g.pr_kp_pos_1_s[0], 20.0);
  EXPECT_DOUBLE_EQ(g.pr_ki_ori_1_s2[2], 100.0);

  // Task design at HOME: the gains scale with the task inertia.
  Ctx c;
  double q[6];
  home_q(q);
  ASSERT_EQ(jc_gain_design_task(&c.cm, q, 8.0, 10.0, 0.002, &g), JC_CTRL_OK);
  double L[36];
  ASSERT_EQ(jc_model_task_inertia(&c.m, &c.d, q, L), JCM_OK);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g.jt_kp_pos_N_m[i], 3 * 64.0 * L[7 * i], 1e-9);
    EXPECT_GT(g.jt_kp_ori_Nm_rad[i], 0.0);
  }

  // Closed loop: ct_joint_pd with w = 8 rad/s per joint, on the exact model (no
  // armature, no friction), a 0.1 rad step on every joint: no overshoot above 1 %,
  // 2 % settling near the critically damped 5.83 / w.
  const double w[6] = {8, 8, 8, 8, 8, 8};
  jc_ctrl_gains_default(&g);
  ASSERT_EQ(jc_gain_design_joint(w, 1.0, 0.002, &g), JC_CTRL_OK);
  jc_controller ctl;
  ASSERT_EQ(jc_controller_init(&ctl, "ct_joint_pd", &g), JC_CTRL_OK);
  PlantCfg pc;
  pc.armature = false;
  pc.friction = false;
  Plant plant(pc);
  double qs[6], zero[6] = {0, 0, 0, 0, 0, 0};
  for (int j = 0; j < 6; ++j) qs[j] = q[j] - 0.1;
  plant.set(qs, zero);
  jc_joint_state s{};
  std::memcpy(s.q_rad, qs, sizeof(qs));
  jc_controller_reset(&ctl, &s);
  jc_reference ref;
  std::memset(&ref, 0, sizeof(ref));
  std::memcpy(ref.q_rad, q, sizeof(ref.q_rad));
  double overshoot = 0, t_settle = 0;
  for (int k = 0; k < 1500; ++k) {
    std::memcpy(s.q_rad, plant.q(), sizeof(s.q_rad));
    std::memcpy(s.qd_rad_s, plant.qd(), sizeof(s.qd_rad_s));
    double tau[6];
    ASSERT_EQ(jc_controller_step(&ctl, &c.cm, &s, &ref, tau), JC_CTRL_OK);
    double worst = 0;
    for (int j = 0; j < 6; ++j) {
      const double e = (s.q_rad[j] - q[j]) / 0.1;  // -1 at the start, 0 at the goal
      overshoot = std::max(overshoot, e);
      worst = std::max(worst, std::fabs(e));
    }
    if (worst > 0.02) t_settle = k * kDt;
    ASSERT_TRUE(plant.step(tau));
  }
  std::printf("designed w = 8 rad/s: overshoot %.3f %%, 2%% settling %.3f s (ideal %.3f s)\n", 100 * overshoot,
              t_settle, 5.834 / 8.0);
  EXPECT_LT(overshoot, 0.01);
  EXPECT_NEAR(t_settle, 5.834 / 8.0, 0.1);
}
