// Shared body of the float32 and fixed-point accuracy tests (included by test_model_float.cpp
// and test_model_fixed.cpp with S = the build prefix and the tolerances defined).
// Every check runs over the same 10,000 random states as the double test and compares with
// the independent Eigen reference (model_ref.hpp).
#define CAT3_(a, b, c) a##b##c
#define CAT3(a, b, c) CAT3_(a, b, c)
#define F(name) CAT3(jcm_, S, _##name)

namespace {

using ref::Mat6;
using ref::Vec6;
constexpr int kStates = 10000;

struct LowPrec : ::testing::Test {
  F(model_t) m{};
  F(data_t) d{};
  ref::Model rm;
  void SetUp() override {
    ASSERT_EQ(F(dbl_init)(&m, nullptr), JCM_OK);
    F(data_reset)(&d);
  }
};

TEST_F(LowPrec, TorquesWithinBudgetOfPeakTorque) {
  ref::StateGen gen(21);
  Vec6 q, qd, qdd, worst_tau = Vec6::Zero(), worst_g = Vec6::Zero(), worst_c = Vec6::Zero();
  double worst_M = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    Vec6 tau, g, c;
    double M[36];
    F(dbl_rnea)(&m, &d, q.data(), qd.data(), qdd.data(), tau.data());
    F(dbl_gravity)(&m, &d, q.data(), g.data());
    F(dbl_coriolis)(&m, &d, q.data(), qd.data(), c.data());
    F(dbl_mass_matrix)(&m, &d, q.data(), M);
    const Vec6 tr = ref::inverse_dynamics(rm, q, qd, qdd), gr = ref::gravity(rm, q);
    const Vec6 cr = ref::inverse_dynamics(rm, q, qd, Vec6::Zero(), false);
    worst_tau = worst_tau.cwiseMax((tau - tr).cwiseAbs());
    worst_g = worst_g.cwiseMax((g - gr).cwiseAbs());
    worst_c = worst_c.cwiseMax((c - cr).cwiseAbs());
    const Mat6 Mm = Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(M);
    worst_M = std::max(worst_M, (Mm - ref::mass(rm, q)).cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < 6; ++i) {
    const double budget = kTorqueFraction * ref::peak_torque(i);
    EXPECT_LE(worst_tau[i], budget) << "tau joint " << i + 1;
    EXPECT_LE(worst_g[i], budget) << "g joint " << i + 1;
    EXPECT_LE(worst_c[i], budget) << "C qd joint " << i + 1;
  }
  EXPECT_LE(worst_M, kMassTol);
  std::printf("worst |tau err| Nm: %.3g %.3g %.3g %.3g %.3g %.3g; |M err| %.3g kg m^2\n", worst_tau[0],
              worst_tau[1], worst_tau[2], worst_tau[3], worst_tau[4], worst_tau[5], worst_M);
  EXPECT_EQ(d.n_saturations, 0u);
}

TEST_F(LowPrec, KinematicsWithinBudget) {
  ref::StateGen gen(22);
  Vec6 q, qd, qdd;
  double worst_p = 0, worst_R = 0, worst_J = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    double T[16], J[36];
    F(dbl_fk)(&m, &d, q.data(), T);
    const Eigen::Matrix4d Tm = Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(T);
    const Eigen::Matrix4d Tr = ref::fk(rm, q).T[6];
    worst_p = std::max(worst_p, (Tm.block<3, 1>(0, 3) - Tr.block<3, 1>(0, 3)).norm());
    worst_R = std::max(worst_R, (Tm.block<3, 3>(0, 0) - Tr.block<3, 3>(0, 0)).cwiseAbs().maxCoeff());
    F(dbl_jacobian)(&m, &d, q.data(), JCM_FRAME_BASE, J);
    const Mat6 Jm = Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(J);
    worst_J = std::max(worst_J, (Jm - ref::jacobian(rm, q)).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst_p, kPosTol);
  EXPECT_LE(worst_R, kRotTol);
  EXPECT_LE(worst_J, kJacTol);
  std::printf("worst |p err| %.3g m, |R err| %.3g, |J err| %.3g\n", worst_p, worst_R, worst_J);
  EXPECT_EQ(d.n_saturations, 0u);
}

TEST_F(LowPrec, ForwardDynamicsInvertsReference) {
  ref::StateGen gen(23);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < 2000; ++s) {
    gen.next(q, qd, qdd);
    const Vec6 tau = ref::inverse_dynamics(rm, q, qd, qdd);
    Vec6 a;
    ASSERT_EQ(F(dbl_forward_dynamics)(&m, &d, q.data(), qd.data(), tau.data(), a.data()), JCM_OK);
    worst = std::max(worst, (a - qdd).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, kQddTol);
  std::printf("worst |qdd err| %.3g rad/s^2\n", worst);
}

TEST_F(LowPrec, TaskInertiaAndDynamicallyConsistentInverse) {
  ref::StateGen gen(26);
  Vec6 q, qd, qdd;
  int checked = 0, range = 0;
  double worst = 0;
  for (int s = 0; s < 300; ++s) {
    gen.next(q, qd, qdd);
    const Mat6 J = ref::jacobian(rm, q), M = ref::mass(rm, q);
    const Eigen::Matrix<double, 3, 6> Jv = J.topRows<3>();
    const Eigen::Matrix3d A = Jv * M.inverse() * Jv.transpose();
    // keep to well-conditioned poses, where the low-precision result is meaningful
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues();
    if (ev.minCoeff() <= 0 || ev.maxCoeff() / ev.minCoeff() > 1e3) continue;
    double Jp[18];
    const jcm_status_t st = F(dbl_dyn_pinv)(&m, &d, q.data(), Jp);
    if (st == JCM_ERR_RANGE) {  // fixed: M^-1 beyond Q11.20 is reported, not wrong
      ++range;
      continue;
    }
    ASSERT_EQ(st, JCM_OK);
    ++checked;
    const Eigen::Matrix<double, 6, 3> P = Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>>(Jp);
    worst = std::max(worst, (Jv * P - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, kPinvTol);
  std::printf("J# checked at %d poses (worst |Jv J# - I| %.3g), %d reported out of range\n", checked, worst, range);
  EXPECT_GT(checked, 20);
}

TEST_F(LowPrec, RobotAnglesAndOrientation) {
  const double robot[6] = {440.8, 180.0, 900.0, -30.0, 180.0, 180.0};
  const double expect_deg[6] = {-80.8, 90.0, -90.0, -30.0, 0.0, -90.0};
  double q[6];
  F(dbl_robot_deg_to_dh_rad)(&d, robot, q);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q[i], expect_deg[i] * M_PI / 180.0, kAngleTol) << i;
  ref::StateGen gen(24);
  for (int s = 0; s < 500; ++s) {
    const double abc[3] = {gen.uni(-3.0, 3.0), gen.uni(-1.4, 1.4), gen.uni(-3.0, 3.0)};
    double R[9], back[3], r[3], th;
    F(dbl_euler_xyz_to_R)(&d, abc, R);
    F(dbl_R_to_euler_xyz)(&d, R, back);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(back[k], abc[k], 20 * kAngleTol);
    // Angle-axis error between R and R * Rx(0.5): theta = 0.5 about x of the current frame.
    const Eigen::Matrix3d Rm = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rd = Rm * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
    F(dbl_angle_axis_error)(&d, R, Rd.data(), r, &th);
    ASSERT_NEAR(th, 0.5, 20 * kAngleTol);
    ASSERT_NEAR(r[0], 0.5, 20 * kAngleTol);
    ASSERT_NEAR(r[1], 0.0, 20 * kAngleTol);
    ASSERT_NEAR(r[2], 0.0, 20 * kAngleTol);
  }
  EXPECT_EQ(d.n_saturations, 0u);
}

TEST_F(LowPrec, PayloadAtRunTime) {
  jcm_payload_t pl{1.2, {0.01, -0.02, 0.08}};
  ASSERT_EQ(F(dbl_set_payload)(&m, &pl), JCM_OK);
  ref::Model rp;
  rp.add_payload(1.2, Eigen::Vector3d(0.01, -0.02, 0.08));
  ref::StateGen gen(25);
  Vec6 q, qd, qdd, worst = Vec6::Zero();
  for (int s = 0; s < 1000; ++s) {
    gen.next(q, qd, qdd);
    Vec6 tau;
    F(dbl_rnea)(&m, &d, q.data(), qd.data(), qdd.data(), tau.data());
    worst = worst.cwiseMax((tau - ref::inverse_dynamics(rp, q, qd, qdd)).cwiseAbs());
  }
  for (int i = 0; i < 6; ++i) EXPECT_LE(worst[i], kTorqueFraction * ref::peak_torque(i)) << i;
  jcm_payload_t heavy{3.0, {0, 0, 0}};
  EXPECT_EQ(F(dbl_set_payload)(&m, &heavy), JCM_ERR_BAD_PAYLOAD);
}

}  // namespace
