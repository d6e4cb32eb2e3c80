// The double build against the independent Eigen reference (model_ref.hpp) and against
// physics identities, over 10,000 random states (joint range, no-load speeds).
#include <gtest/gtest.h>

#include <cmath>

#include "jaco/model.h"
#include "model_ref.hpp"

namespace {

using ref::Mat6;
using ref::Vec6;
constexpr int kStates = 10000;

struct DoubleModel : ::testing::Test {
  jcm_d_model_t m{};
  jcm_d_data_t d{};
  ref::Model rm;
  void SetUp() override {
    ASSERT_EQ(jcm_d_dbl_init(&m, nullptr), JCM_OK);
    jcm_d_data_reset(&d);
  }
  void TearDown() override {
    // No unexpected event in any test.
    EXPECT_EQ(d.n_saturations, 0u);
    EXPECT_EQ(d.n_not_spd, 0u);
  }
  Vec6 rnea(const Vec6& q, const Vec6& qd, const Vec6& qdd) {
    Vec6 t;
    jcm_d_dbl_rnea(&m, &d, q.data(), qd.data(), qdd.data(), t.data());
    return t;
  }
  Vec6 grav(const Vec6& q) {
    Vec6 g;
    jcm_d_dbl_gravity(&m, &d, q.data(), g.data());
    return g;
  }
  Vec6 cor(const Vec6& q, const Vec6& qd) {
    Vec6 c;
    jcm_d_dbl_coriolis(&m, &d, q.data(), qd.data(), c.data());
    return c;
  }
  Mat6 mass(const Vec6& q) {
    double M[36];
    jcm_d_dbl_mass_matrix(&m, &d, q.data(), M);
    return Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(M);
  }
  Mat6 jac(const Vec6& q, jcm_frame_t f = JCM_FRAME_BASE) {
    double J[36];
    jcm_d_dbl_jacobian(&m, &d, q.data(), f, J);
    return Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(J);
  }
  Eigen::Matrix4d fk(const Vec6& q) {
    double T[16];
    jcm_d_dbl_fk(&m, &d, q.data(), T);
    return Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(T);
  }
};

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

TEST_F(DoubleModel, PeersReferenceState) {
  // docs/peers.md: KDL, Pinocchio and MuJoCo agree to 4e-15 at this state.
  Vec6 q, qd, qdd, tau_ref, g_ref;
  q << 0.3, -0.5, 0.7, 1.1, -0.4, 0.9;
  qd << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6;
  qdd << 0.5, 0.4, -0.3, 0.2, -0.1, 0.6;
  tau_ref << 0.070505, 5.183596, 5.191902, 0.801055, 0.456588, -0.018919;
  g_ref << 0, 5.071131, 5.232393, 0.808746, 0.462636, -0.019408;
  const Vec6 tau = rnea(q, qd, qdd), g = grav(q);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(tau[i], tau_ref[i], 5e-7) << "joint " << i + 1;  // reference printed to 1e-6
    EXPECT_NEAR(g[i], g_ref[i], 5e-7) << "joint " << i + 1;
  }
}

TEST_F(DoubleModel, ForwardKinematicsMatchesDhProducts) {
  ref::StateGen gen(1);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    const Eigen::Matrix4d T = fk(q), Tr = ref::fk(rm, q).T[6];
    worst = std::max(worst, (T - Tr).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
}

TEST_F(DoubleModel, JacobianMatchesReferenceAndFiniteDifferences) {
  ref::StateGen gen(2);
  Vec6 q, qd, qdd;
  double worst = 0, worst_fd = 0, worst_ee = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    const Mat6 J = jac(q);
    worst = std::max(worst, (J - ref::jacobian(rm, q)).cwiseAbs().maxCoeff());
    // eq 3.12: angular rows in the flange frame = R^T J_w.
    const Mat6 Je = jac(q, JCM_FRAME_FLANGE);
    const Eigen::Matrix3d R = ref::fk(rm, q).R(6);
    worst_ee = std::max(worst_ee, (Je.bottomRows<3>() - R.transpose() * J.bottomRows<3>()).cwiseAbs().maxCoeff());
    EXPECT_EQ(Je.topRows<3>(), J.topRows<3>());
    if (s % 20 == 0) {  // linear rows = d p_e / d q (central differences)
      for (int j = 0; j < 6; ++j) {
        Vec6 qp = q, qm = q;
        const double h = 1e-6;
        qp[j] += h;
        qm[j] -= h;
        const Eigen::Vector3d dp = (fk(qp).block<3, 1>(0, 3) - fk(qm).block<3, 1>(0, 3)) / (2 * h);
        worst_fd = std::max(worst_fd, (dp - J.block<3, 1>(0, j)).cwiseAbs().maxCoeff());
      }
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_ee, 1e-12);
  EXPECT_LT(worst_fd, 1e-8);
}

TEST_F(DoubleModel, JdotQdMatchesFiniteDifferences) {
  ref::StateGen gen(3);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < 500; ++s) {
    gen.next(q, qd, qdd);
    Vec6 a;
    jcm_d_dbl_jdot_qd(&m, &d, q.data(), qd.data(), a.data());
    const double h = 1e-6;
    const Vec6 fd = (ref::jacobian(rm, q + h * qd) - ref::jacobian(rm, q - h * qd)) / (2 * h) * qd;
    worst = std::max(worst, (a - fd).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-7);
}

TEST_F(DoubleModel, InverseDynamicsMatchesReference) {
  ref::StateGen gen(4);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    worst = std::max(worst, rel_err(rnea(q, qd, qdd), ref::inverse_dynamics(rm, q, qd, qdd)));
  }
  EXPECT_LE(worst, 1e-9);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST_F(DoubleModel, MassMatrixGravityCoriolisMatchReferenceAndIdentities) {
  ref::StateGen gen(5);
  Vec6 q, qd, qdd;
  double wM = 0, wg = 0, wsum = 0, wC = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    const Mat6 M = mass(q);
    const Vec6 g = grav(q), c = cor(q, qd), tau = rnea(q, qd, qdd);
    wM = std::max(wM, rel_err(M, ref::mass(rm, q)));
    wg = std::max(wg, rel_err(g, ref::gravity(rm, q)));
    // C qd from the reference: Newton-Euler with qdd = 0 and no gravity.
    wC = std::max(wC, (c - ref::inverse_dynamics(rm, q, qd, Vec6::Zero(), false)).cwiseAbs().maxCoeff() /
                          std::max(1e-3, c.cwiseAbs().maxCoeff()));
    // eq 3.23 assembled from the pieces equals the Newton-Euler torque.
    wsum = std::max(wsum, rel_err(M * qdd + c + g, tau));
    ASSERT_EQ(M, M.transpose());  // filled symmetrically
    Eigen::LLT<Mat6> llt(M);
    ASSERT_EQ(llt.info(), Eigen::Success);
    ASSERT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(M).eigenvalues().minCoeff(), 0.0);
  }
  EXPECT_LE(wM, 1e-9);
  EXPECT_LE(wg, 1e-9);
  EXPECT_LE(wC, 1e-9);
  EXPECT_LE(wsum, 1e-9);
}

TEST_F(DoubleModel, GravityIsGradientOfPotentialEnergy) {
  ref::StateGen gen(6);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < 1000; ++s) {
    gen.next(q, qd, qdd);
    const Vec6 g = grav(q);
    for (int j = 0; j < 6; ++j) {
      Vec6 qp = q, qm = q;
      const double h = 1e-5;
      qp[j] += h;
      qm[j] -= h;
      const double dP = (ref::potential(rm, qp) - ref::potential(rm, qm)) / (2 * h);
      worst = std::max(worst, std::abs(dP - g[j]));
    }
  }
  EXPECT_LT(worst, 1e-8);  // central differences: O(h^2) ~ 1e-10 plus rounding
}

TEST_F(DoubleModel, KineticEnergyRateEqualsPowerOfNonGravityTorque) {
  // dK/dt = qd^T (tau - g) along q(t) = q + qd t + qdd t^2 / 2 (skew-symmetry of Mdot - 2C).
  ref::StateGen gen(7);
  Vec6 q, qd, qdd;
  double worst = 0;
  auto K = [&](const Vec6& qq, const Vec6& vv) { return 0.5 * vv.dot(mass(qq) * vv); };
  for (int s = 0; s < 1000; ++s) {
    gen.next(q, qd, qdd);
    const Vec6 tau = rnea(q, qd, qdd), g = grav(q);
    const double h = 1e-5;
    const double dK = (K(q + qd * h + 0.5 * qdd * h * h, qd + qdd * h) -
                       K(q - qd * h + 0.5 * qdd * h * h, qd - qdd * h)) / (2 * h);
    const double P = qd.dot(tau - g);
    worst = std::max(worst, std::abs(dK - P) / std::max(1.0, std::abs(P)));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST_F(DoubleModel, ForwardDynamicsInvertsInverseDynamics) {
  ref::StateGen gen(8);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < kStates; ++s) {
    gen.next(q, qd, qdd);
    const Vec6 tau = ref::inverse_dynamics(rm, q, qd, qdd);
    Vec6 a;
    ASSERT_EQ(jcm_d_dbl_forward_dynamics(&m, &d, q.data(), qd.data(), tau.data(), a.data()), JCM_OK);
    worst = std::max(worst, rel_err(a, qdd));
  }
  EXPECT_LE(worst, 1e-7);  // cond(M) reaches ~1e3: 1e-9 on tau is up to ~1e-7 on qdd
}

TEST_F(DoubleModel, TaskInertiaAndDynamicallyConsistentInverse) {
  ref::StateGen gen(9);
  Vec6 q, qd, qdd;
  int checked = 0;
  for (int s = 0; s < 2000; ++s) {
    gen.next(q, qd, qdd);
    const Mat6 J = ref::jacobian(rm, q), M = ref::mass(rm, q);
    if (std::abs(J.determinant()) < 1e-4) continue;  // keep away from singular poses
    ++checked;
    double L[36], Jp[18];
    ASSERT_EQ(jcm_d_dbl_task_inertia(&m, &d, q.data(), L), JCM_OK);
    const Mat6 Lam = Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(L);
    const Mat6 Lref = (J * M.inverse() * J.transpose()).inverse();
    EXPECT_LE(rel_err(Lam, Lref), 1e-7);
    ASSERT_EQ(jcm_d_dbl_dyn_pinv(&m, &d, q.data(), Jp), JCM_OK);
    const Eigen::Matrix<double, 6, 3> P = Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>>(Jp);
    const Eigen::Matrix<double, 3, 6> Jv = J.topRows<3>();
    const Eigen::Matrix<double, 6, 3> Pref =
        M.inverse() * Jv.transpose() * (Jv * M.inverse() * Jv.transpose()).inverse();  // eq 4.11, W = M
    EXPECT_LE(rel_err(P, Pref), 1e-8);
    EXPECT_LT((Jv * P - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_GT(checked, 1000);
}

TEST_F(DoubleModel, PayloadChangesLinkSixAtRunTime) {
  jcm_payload_t pl{1.2, {0.01, -0.02, 0.08}};
  ASSERT_EQ(jcm_d_dbl_set_payload(&m, &pl), JCM_OK);
  ref::Model rp;
  rp.add_payload(1.2, Eigen::Vector3d(0.01, -0.02, 0.08));
  ref::StateGen gen(10);
  Vec6 q, qd, qdd;
  double worst = 0;
  for (int s = 0; s < 2000; ++s) {
    gen.next(q, qd, qdd);
    worst = std::max(worst, rel_err(rnea(q, qd, qdd), ref::inverse_dynamics(rp, q, qd, qdd)));
  }
  EXPECT_LE(worst, 1e-9);
  // Back to no payload gives the bare arm again.
  jcm_payload_t none{0.0, {0, 0, 0}};
  ASSERT_EQ(jcm_d_dbl_set_payload(&m, &none), JCM_OK);
  EXPECT_LE(rel_err(rnea(q, qd, qdd), ref::inverse_dynamics(rm, q, qd, qdd)), 1e-9);
  // Bad payloads are refused and leave the model unchanged.
  jcm_payload_t heavy{3.0, {0, 0, 0}}, far{1.0, {0, 0, 0.7}}, neg{-0.1, {0, 0, 0}};
  EXPECT_EQ(jcm_d_dbl_set_payload(&m, &heavy), JCM_ERR_BAD_PAYLOAD);
  EXPECT_EQ(jcm_d_dbl_set_payload(&m, &far), JCM_ERR_BAD_PAYLOAD);
  EXPECT_EQ(jcm_d_dbl_set_payload(&m, &neg), JCM_ERR_BAD_PAYLOAD);
  EXPECT_EQ(jcm_d_dbl_set_payload(nullptr, &none), JCM_ERR_NULL);
  EXPECT_LE(rel_err(rnea(q, qd, qdd), ref::inverse_dynamics(rm, q, qd, qdd)), 1e-9);
}

TEST_F(DoubleModel, RobotAngleConversionTable34) {
  // Unwrapped actuator readings (440.8 deg = 80.8 deg) map as Table 3.4 says.
  const double robot[6] = {440.8, 180.0, 180.0 + 720.0, -30.0, 180.0, 180.0};
  double q[6], back[6];
  jcm_d_dbl_robot_deg_to_dh_rad(&d, robot, q);
  const double expect_deg[6] = {-80.8, 90.0, -90.0, -30.0, 0.0, -90.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(q[i], expect_deg[i] * M_PI / 180.0, 1e-12) << i;
  jcm_d_dbl_dh_rad_to_robot_deg(&d, q, back);
  const double expect_robot[6] = {80.8, 180.0, 180.0, 330.0, 180.0, 180.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], expect_robot[i], 1e-9) << i;
}

TEST_F(DoubleModel, EulerXyzBothWays) {
  ref::StateGen gen(11);
  for (int s = 0; s < 2000; ++s) {
    const double abc[3] = {gen.uni(-M_PI, M_PI), gen.uni(-1.5, 1.5), gen.uni(-M_PI, M_PI)};
    double R[9], back[3];
    jcm_d_dbl_euler_xyz_to_R(&d, abc, R);
    const Eigen::Matrix3d Rref = (Eigen::AngleAxisd(abc[0], Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(abc[1], Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(abc[2], Eigen::Vector3d::UnitZ())).toRotationMatrix();
    const Eigen::Matrix3d Rm = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R);
    ASSERT_LT((Rm - Rref).cwiseAbs().maxCoeff(), 1e-14);
    jcm_d_dbl_R_to_euler_xyz(&d, R, back);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(back[k], abc[k], 1e-12);
  }
}

TEST_F(DoubleModel, AngleAxisAndQuaternionErrors) {
  ref::StateGen gen(12);
  int near_pi = 0;
  for (int s = 0; s < 2000; ++s) {
    const Eigen::Matrix3d Rc = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    Eigen::Vector3d axis(gen.uni(-1, 1), gen.uni(-1, 1), gen.uni(-1, 1));
    axis.normalize();
    const double th = gen.uni(0.0, M_PI);
    // Desired = current rotated by th about axis, in the current frame (eq 4.5).
    const Eigen::Matrix3d Rd = Rc * Eigen::AngleAxisd(th, axis).toRotationMatrix();
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> Rcr = Rc, Rdr = Rd;
    double r[3], theta, e[3];
    jcm_d_dbl_angle_axis_error(&d, Rcr.data(), Rdr.data(), r, &theta);
    EXPECT_NEAR(theta, th, 1e-9);
    const Eigen::Vector3d rv(r[0], r[1], r[2]);
    if (th < 0.03) {
      EXPECT_EQ(rv.norm(), 0.0);  // below the threshold the error is zero
    } else if (th > M_PI - 0.03) {
      ++near_pi;
      EXPECT_LT((rv - (M_PI - 0.03) * axis).norm(), 1e-6);  // clamped angle, correct axis
    } else {
      EXPECT_LT((rv - th * axis).norm(), 1e-9);
    }
    jcm_d_dbl_quat_error(&d, Rcr.data(), Rdr.data(), e);
    const Eigen::Vector3d ev(e[0], e[1], e[2]);
    EXPECT_LT((ev - 2.0 * std::sin(th / 2) * axis).norm(), 1e-12);
  }
  EXPECT_EQ(d.n_singular_orientation, static_cast<uint32_t>(near_pi));
}

}  // namespace
