// Control module: libm-free sin/cos, Table 5.3 gains, the trajectories'
// analytic derivatives, the registries, and ct_joint_pd closing the loop on
// the model's own forward dynamics (no bus).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <cstdio>
#include <chrono>
#include <random>

extern "C" {
#include "jaco/control.h"
#include "jaco/model.h"
}

namespace {
constexpr double kDeg = M_PI / 180.0;
}

TEST(CoreControl, SinCosMatchLibm) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1e4, 1e4);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    double x = i < 1000 ? (i - 500) * M_PI / 8 : u(rng);
    worst = std::max(worst, std::fabs(jc_sin(x) - std::sin(x)));
    worst = std::max(worst, std::fabs(jc_cos(x) - std::cos(x)));
  }
  std::printf("max |jc_sin/cos - libm| over |x| < 1e4: %.3g\n", worst);
  EXPECT_LT(worst, 2e-15 * 1e4 / 1e4 * 10);  // 2e-14 absolute
  EXPECT_TRUE(std::isnan(jc_sin(NAN)));
  EXPECT_TRUE(std::isnan(jc_cos(INFINITY)));
  // Beyond the exact range reduction a value would be silently wrong: NaN instead.
  EXPECT_TRUE(std::isnan(jc_sin(2e6)));
  EXPECT_TRUE(std::isnan(jc_cos(-2e6)));
  EXPECT_FALSE(std::isnan(jc_sin(9e5)));
  EXPECT_EQ(jc_sin(0.0), 0.0);
  EXPECT_EQ(jc_cos(0.0), 1.0);
}

TEST(CoreControl, GainsAreTable53) {
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  const double kp[6] = {32.5, 40.5, 55, 65, 70, 850}, kd[6] = {12.25, 15.25, 22.5, 28.5, 30.5, 150};
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(g.kp_1_s2[j], kp[j]);
    EXPECT_DOUBLE_EQ(g.kd_1_s[j], kd[j]);
  }
}

TEST(CoreControl, RegistriesFindByName) {
  EXPECT_NE(jc_controller_find("ct_joint_pd"), nullptr);
  EXPECT_NE(jc_controller_find("hold"), nullptr);
  EXPECT_EQ(jc_controller_find("nope"), nullptr);
  EXPECT_EQ(jc_controller_find(nullptr), nullptr);
  EXPECT_NE(jc_trajectory_find("sinusoid"), nullptr);
  EXPECT_NE(jc_trajectory_find("hold"), nullptr);
  for (size_t i = 0; i < jc_controller_count(); ++i)
    EXPECT_EQ(jc_controller_find(jc_controller_at(i)->name), jc_controller_at(i));
  EXPECT_EQ(jc_controller_at(jc_controller_count()), nullptr);
  jc_controller c;
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  EXPECT_EQ(jc_controller_init(&c, "nope", &g), JC_CTRL_ERR_UNKNOWN);
  g.kd_1_s[2] = NAN;
  EXPECT_EQ(jc_controller_init(&c, "ct_joint_pd", &g), JC_CTRL_ERR_GAINS);
}

TEST(CoreControl, SinusoidStartsAtRestAndDerivativesAreConsistent) {
  jc_traj_params p;
  jc_traj_params_default(&p);
  EXPECT_DOUBLE_EQ(p.period_s, 8.0);
  EXPECT_NEAR(p.amplitude_rad[0], 20 * kDeg, 1e-15);
  jc_trajectory t;
  ASSERT_EQ(jc_trajectory_init(&t, "sinusoid", &p), JC_CTRL_OK);
  const double q0[6] = {0.1, -0.2, 0.3, 1.0, -1.0, 2.0};
  jc_trajectory_start(&t, nullptr, q0);
  jc_reference r0, ra, rb;
  jc_trajectory_eval(&t, 0.0, &r0);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(r0.q_rad[j], q0[j], 1e-15);
    EXPECT_NEAR(r0.qd_rad_s[j], 0.0, 1e-15);
  }
  const double h = 1e-6;
  for (double ts : {0.3, 1.7, 4.0, 6.5, 12.0}) {
    jc_reference r;
    jc_trajectory_eval(&t, ts, &r);
    jc_trajectory_eval(&t, ts - h, &ra);
    jc_trajectory_eval(&t, ts + h, &rb);
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR((rb.q_rad[j] - ra.q_rad[j]) / (2 * h), r.qd_rad_s[j], 1e-8);
      EXPECT_NEAR((rb.qd_rad_s[j] - ra.qd_rad_s[j]) / (2 * h), r.qdd_rad_s2[j], 1e-8);
      // Swings between q0 and q0 + 2A with the default phase.
      EXPECT_GE(r.q_rad[j] - q0[j], -1e-12);
      EXPECT_LE(r.q_rad[j] - q0[j], 2 * p.amplitude_rad[j] + 1e-12);
    }
  }
  // After a period it is back at q0.
  jc_reference rT;
  jc_trajectory_eval(&t, 8.0, &rT);
  EXPECT_NEAR(rT.q_rad[3], q0[3], 1e-12);
}

TEST(CoreControl, SinusoidPhaseZeroIsEq53) {
  jc_traj_params p;
  jc_traj_params_default(&p);
  p.phase_rad = 0.0;
  jc_trajectory t;
  ASSERT_EQ(jc_trajectory_init(&t, "sinusoid", &p), JC_CTRL_OK);
  const double q0[6] = {0, 0, 0, 0, 0, 0};
  jc_trajectory_start(&t, nullptr, q0);
  jc_reference r;
  jc_trajectory_eval(&t, 1.3, &r);
  const double w = 2 * M_PI / 8.0;
  EXPECT_NEAR(r.q_rad[0], 20 * kDeg * std::sin(w * 1.3), 1e-14);
  jc_trajectory_eval(&t, 0.0, &r);
  EXPECT_NEAR(r.qd_rad_s[0], 20 * kDeg * w, 1e-14);  // the velocity step of literal eq 5.3
}

TEST(CoreControl, TrajectoryRejectsBadParams) {
  jc_traj_params p;
  jc_traj_params_default(&p);
  p.period_s = 0;
  jc_trajectory t;
  EXPECT_EQ(jc_trajectory_init(&t, "sinusoid", &p), JC_CTRL_ERR_PARAMS);
  jc_traj_params_default(&p);
  p.amplitude_rad[4] = NAN;
  EXPECT_EQ(jc_trajectory_init(&t, "sinusoid", &p), JC_CTRL_ERR_PARAMS);
  EXPECT_EQ(jc_trajectory_init(&t, "zigzag", &p), JC_CTRL_ERR_UNKNOWN);
}

TEST(CoreControl, CtJointPdIsComputedTorque) {
  // tau = M(q) (qdd_d + Kp e + Kd ed) + C qd + g, checked against the model's pieces.
  jc_model_t m;
  jc_model_data_t d;
  ASSERT_EQ(jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr), JCM_OK);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_controller c;
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  ASSERT_EQ(jc_controller_init(&c, "ct_joint_pd", &g), JC_CTRL_OK);
  jc_joint_state s{};
  jc_reference ref{};
  const double q[6] = {0.3, -0.5, 0.7, 1.1, -0.4, 0.9}, qd[6] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  for (int j = 0; j < 6; ++j) {
    s.q_rad[j] = q[j];
    s.qd_rad_s[j] = qd[j];
    ref.q_rad[j] = q[j] + 0.01 * (j + 1);
    ref.qd_rad_s[j] = 0.02 * j;
    ref.qdd_rad_s2[j] = -0.1 * j;
  }
  jc_ctrl_model cm{&m, &d};
  double tau[6];
  ASSERT_EQ(jc_controller_step(&c, &cm, &s, &ref, tau), JC_CTRL_OK);
  double M[36], cq[6], gq[6], w[6];
  jc_model_mass_matrix(&m, &d, q, M);
  jc_model_coriolis(&m, &d, q, qd, cq);
  jc_model_gravity(&m, &d, q, gq);
  for (int j = 0; j < 6; ++j)
    w[j] = ref.qdd_rad_s2[j] + g.kp_1_s2[j] * (ref.q_rad[j] - q[j]) + g.kd_1_s[j] * (ref.qd_rad_s[j] - qd[j]);
  for (int i = 0; i < 6; ++i) {
    double want = cq[i] + gq[i];
    for (int k = 0; k < 6; ++k) want += M[6 * i + k] * w[k];
    EXPECT_NEAR(tau[i], want, 1e-9) << i;
  }
  // Rotor inertia adds J_a w on the diagonal.
  jc_controller ca;
  jc_ctrl_gains ga = g;
  for (int j = 0; j < 6; ++j) ga.armature_kgm2[j] = j < 3 ? 0.128 : 0.0121;
  ASSERT_EQ(jc_controller_init(&ca, "ct_joint_pd", &ga), JC_CTRL_OK);
  double tau_a[6];
  ASSERT_EQ(jc_controller_step(&ca, &cm, &s, &ref, tau_a), JC_CTRL_OK);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(tau_a[j] - tau[j], ga.armature_kgm2[j] * w[j], 1e-12) << j;
  ga.armature_kgm2[2] = -1.0;
  EXPECT_EQ(jc_controller_init(&ca, "ct_joint_pd", &ga), JC_CTRL_ERR_GAINS);
  // NaN state -> error and a NaN output (the limit check turns it into a fault).
  s.q_rad[2] = NAN;
  EXPECT_EQ(jc_controller_step(&c, &cm, &s, &ref, tau), JC_CTRL_ERR_NONFINITE);
  EXPECT_TRUE(std::isnan(tau[0]));
}

namespace {
// Closed loop at 500 Hz (zero-order hold) on forward dynamics of a plant
// model (optionally with a payload the controller does not know), 16 s.
// Plant qdd = (M(q) + diag(Ja))^-1 (tau - C qd - g), by Gaussian elimination.
void plant_fd(const jc_model_t* m, jc_model_data_t* d, const double* q, const double* qd, const double* tau,
              const double* ja, double* qdd) {
  double A[36], b[6], zero[6] = {0, 0, 0, 0, 0, 0};
  jc_model_mass_matrix(m, d, q, A);
  jc_model_rnea(m, d, q, qd, zero, b);
  for (int i = 0; i < 6; ++i) {
    A[6 * i + i] += ja[i];
    b[i] = tau[i] - b[i];
  }
  for (int c = 0; c < 6; ++c) {
    for (int r = c + 1; r < 6; ++r) {
      double f = A[6 * r + c] / A[6 * c + c];
      for (int k = c; k < 6; ++k) A[6 * r + k] -= f * A[6 * c + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = 5; r >= 0; --r) {
    double x = b[r];
    for (int k = r + 1; k < 6; ++k) x -= A[6 * r + k] * qdd[k];
    qdd[r] = x / A[6 * r + r];
  }
}

void closed_loop(double plant_payload_kg, double model_payload_kg, double* rms_deg, double* max_deg,
                 const double* plant_ja = nullptr, const double* ctrl_ja = nullptr) {
  jc_model_t ctrl_model, plant;
  jc_model_data_t cd, pd;
  jcm_payload_t mpay{model_payload_kg, {0, 0, 0.05}};
  jc_model_init(&ctrl_model, JC_MODEL_SCALAR_DOUBLE, &mpay);
  jcm_payload_t pay{plant_payload_kg, {0, 0, 0.05}};
  jc_model_init(&plant, JC_MODEL_SCALAR_DOUBLE, &pay);
  jc_model_data_reset(&cd, JC_MODEL_SCALAR_DOUBLE);
  jc_model_data_reset(&pd, JC_MODEL_SCALAR_DOUBLE);
  jc_controller c;
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  if (ctrl_ja != nullptr)
    for (int j = 0; j < 6; ++j) g.armature_kgm2[j] = ctrl_ja[j];
  jc_controller_init(&c, "ct_joint_pd", &g);
  const double no_ja[6] = {0, 0, 0, 0, 0, 0};
  if (plant_ja == nullptr) plant_ja = no_ja;
  jc_traj_params p;
  jc_traj_params_default(&p);
  jc_trajectory t;
  jc_trajectory_init(&t, "sinusoid", &p);
  // HOME-like pose in DH radians.
  double q[6] = {-4.8, 1.9, 2.4, 4.2, -1.7, 2.9}, qd[6] = {0, 0, 0, 0, 0, 0};
  jc_trajectory_start(&t, nullptr, q);
  jc_joint_state s{};
  jc_ctrl_model cm{&ctrl_model, &cd};
  double sq[6] = {}, mx[6] = {};
  const int n = 8000;
  for (int k = 0; k < n; ++k) {
    jc_reference ref;
    jc_trajectory_eval(&t, k * 0.002, &ref);
    for (int j = 0; j < 6; ++j) {
      s.q_rad[j] = q[j];
      s.qd_rad_s[j] = qd[j];
      double e = (ref.q_rad[j] - q[j]) / kDeg;
      sq[j] += e * e;
      mx[j] = std::max(mx[j], std::fabs(e));
    }
    double tau[6];
    jc_controller_step(&c, &cm, &s, &ref, tau);
    for (int sub = 0; sub < 4; ++sub) {
      double qdd[6];
      plant_fd(&plant, &pd, q, qd, tau, plant_ja, qdd);
      for (int j = 0; j < 6; ++j) {
        qd[j] += qdd[j] * 0.0005;
        q[j] += qd[j] * 0.0005;
      }
    }
  }
  for (int j = 0; j < 6; ++j) {
    rms_deg[j] = std::sqrt(sq[j] / n);
    max_deg[j] = mx[j];
  }
}
}  // namespace

TEST(CoreControl, CtJointPdTracksTheSinusoidOnTheModel) {
  double rms[6], mx[6];
  closed_loop(0.0, 0.0, rms, mx);
  for (int j = 0; j < 6; ++j) {
    std::printf("exact model, joint %d: rms %.5f deg, max %.5f deg\n", j + 1, rms[j], mx[j]);
    EXPECT_LT(rms[j], 0.05) << j;
    EXPECT_LT(mx[j], 0.1) << j;
  }
}

TEST(CoreControl, CtJointPdTracksAPayloadTheModelKnows) {
  double rms[6], mx[6];
  closed_loop(0.5, 0.5, rms, mx);
  for (int j = 0; j < 6; ++j) {
    std::printf("0.5 kg in the model, joint %d: rms %.5f deg, max %.5f deg\n", j + 1, rms[j], mx[j]);
    EXPECT_LT(rms[j], 0.05) << j;
  }
}

TEST(CoreControl, CtJointPdWithAnUnmodelledPayloadIsStableButSoftAtTheWrist) {
  // Computed torque turns Kp into a stiffness M(q) Kp: with Table 5.3 gains the
  // wrist (tiny inertia) is soft against a load the model does not know. On the
  // frictionless rigid model a 0.5 kg payload 5 cm beyond the flange costs
  // degrees at joints 1-4 and tens of degrees at joint 5 (measured, printed).
  // Pinned here: the loop stays stable and bounded; configure the payload in
  // the model (jc_config.payload) to track it (previous test).
  double rms[6], mx[6];
  closed_loop(0.5, 0.0, rms, mx);
  for (int j = 0; j < 6; ++j) {
    std::printf("0.5 kg unmodelled, joint %d: rms %.4f deg, max %.4f deg\n", j + 1, rms[j], mx[j]);
    EXPECT_TRUE(std::isfinite(mx[j]));
    EXPECT_LT(mx[j], 90.0) << j;
  }
  EXPECT_GT(mx[4], 5.0);  // the softness is real: joint 5 visibly sags
}

TEST(CoreControl, CtJointPdStepTimePrinted) {
  // A measurement, not a bound: the 2 ms budget is far away either way.
  jc_model_t m;
  jc_model_data_t d;
  jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, nullptr);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_controller c;
  jc_ctrl_gains g;
  jc_ctrl_gains_default(&g);
  ASSERT_EQ(jc_controller_init(&c, "ct_joint_pd", &g), JC_CTRL_OK);
  jc_joint_state s{};
  jc_reference ref{};
  jc_ctrl_model cm{&m, &d};
  double tau[6], sink = 0;
  const int n = 20000;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    s.q_rad[i % 6] = 1e-4 * i;
    jc_controller_step(&c, &cm, &s, &ref, tau);
    sink += tau[1];
  }
  auto t1 = std::chrono::steady_clock::now();
  double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
  std::printf("ct_joint_pd step: %.0f ns per call (sink %.3g)\n", ns, sink);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(CoreControl, RotorInertiaInTheLawRestoresTracking) {
  // hostsim's assumed reflected rotor inertia; the link model does not carry it.
  const double ja[6] = {0.128, 0.128, 0.128, 0.0121, 0.0121, 0.0121};
  double rms0[6], mx0[6], rms1[6], mx1[6];
  closed_loop(0.0, 0.0, rms0, mx0, ja, nullptr);
  closed_loop(0.0, 0.0, rms1, mx1, ja, ja);
  for (int j = 0; j < 6; ++j) {
    std::printf("rotor inertia, joint %d: rms %.4f deg unmodelled, %.5f deg in the law\n", j + 1, rms0[j],
                rms1[j]);
    EXPECT_LT(rms1[j], 0.05) << j;
    EXPECT_LT(rms1[j], rms0[j]) << j;
  }
}
