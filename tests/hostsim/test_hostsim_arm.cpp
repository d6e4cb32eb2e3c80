// The ODE arm against the project's reference dynamics (jaco::model_double) and against the
// independent numbers of docs/peers.md. Friction, armature and lag are off unless a test is
// about them. Bounds are measured values with a margin (measured numbers in comments).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "hostsim/arm.hpp"
#include "hostsim/rng.hpp"

extern "C" {
#include "jaco/model.h"
}

using hostsim::Arm;
using hostsim::ArmConfig;
using hostsim::ArmStatus;
using hostsim::Vec6;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Vec6 kPeerQ{0.3, -0.5, 0.7, 1.1, -0.4, 0.9};
const Vec6 kPeerQd{0.1, -0.2, 0.3, -0.4, 0.5, -0.6};

ArmConfig bare() {
  ArmConfig c;
  c.urdf_path = JACO_HOSTSIM_SOURCE_MODEL;
  c.friction = false;
  c.armature = false;
  return c;
}

struct Ref {
  jcm_d_model_t m;
  jcm_d_data_t d;
  explicit Ref(double payload_kg = 0) {
    jcm_payload_t p{payload_kg, {0, 0, 0}};
    EXPECT_EQ(jcm_d_dbl_init(&m, payload_kg > 0 ? &p : nullptr), JCM_OK);
    jcm_d_data_reset(&d);
  }
  Vec6 g(const Vec6& q) {
    Vec6 out{};
    jcm_d_dbl_gravity(&m, &d, q.data(), out.data());
    return out;
  }
  Vec6 rnea(const Vec6& q, const Vec6& qd, const Vec6& qdd) {
    Vec6 out{};
    jcm_d_dbl_rnea(&m, &d, q.data(), qd.data(), qdd.data(), out.data());
    return out;
  }
};

double max_abs_diff(const Vec6& a, const Vec6& b) {
  double m = 0;
  for (size_t i = 0; i < 6; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

TEST(HostsimArm, StaticGravityEqualsReferenceAndPeers) {
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(bare(), &err), ArmStatus::kOk) << err;
  // docs/peers.md: three libraries agree on this g(q) to 4e-15.
  const Vec6 peer_g{0, 5.071131, 5.232393, 0.808746, 0.462636, -0.019408};
  arm.set_state(kPeerQ, Vec6{});
  EXPECT_LT(max_abs_diff(arm.gravity_hold_Nm(), peer_g), 1e-6);
  Ref ref;
  hostsim::Rng rng(7);
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    Vec6 q{};
    for (double& v : q) v = kPi * rng.symmetric();
    arm.set_state(q, Vec6{});
    worst = std::max(worst, max_abs_diff(arm.gravity_hold_Nm(), ref.g(q)));
  }
  std::printf("static gravity vs reference, 50 poses: max %.3e Nm\n", worst);
  EXPECT_LT(worst, 1e-10);
}

TEST(HostsimArm, FlangePoseEqualsReferenceForwardKinematics) {
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(bare(), &err), ArmStatus::kOk) << err;
  Ref ref;
  hostsim::Rng rng(11);
  double worst_p = 0, worst_R = 0;
  for (int k = 0; k < 50; ++k) {
    Vec6 q{};
    for (double& v : q) v = 2 * kPi * rng.symmetric();
    arm.set_state(q, Vec6{});
    double T[16];
    jcm_d_dbl_fk(&ref.m, &ref.d, q.data(), T);
    const Eigen::Isometry3d F = arm.T_base_flange();
    for (int r = 0; r < 3; ++r) {
      worst_p = std::max(worst_p, std::fabs(F.translation()(r) - T[4 * r + 3]));
      for (int c = 0; c < 3; ++c) worst_R = std::max(worst_R, std::fabs(F.linear()(r, c) - T[4 * r + c]));
    }
  }
  std::printf("flange pose vs reference FK, 50 poses: %.3e m, %.3e (rotation entries)\n", worst_p, worst_R);
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_R, 1e-12);
  // HOME (robot angles 275, 167.5, 57.5, 240.7, 82.7, 75.6) is within 3 mm of the thesis's X0.
  const double deg = kPi / 180;
  arm.set_state({-275 * deg, (167.5 - 90) * deg, (57.5 + 90) * deg, 240.7 * deg, (82.7 - 180) * deg, (75.6 + 90) * deg},
                Vec6{});
  const Eigen::Vector3d x0(0.212444, -0.257293, 0.506643);  // eq 5.2
  EXPECT_LT((arm.T_base_flange().translation() - x0).norm(), 3e-3);  // measured 2.5 mm
}

TEST(HostsimArm, GravityHoldDriftsLessThan1e8RadInOneSecond) {
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(bare(), &err), ArmStatus::kOk) << err;
  Ref ref;
  arm.set_state(kPeerQ, Vec6{});
  for (int k = 0; k < 2000; ++k) arm.step(ref.g(arm.q_rad()));
  double drift = 0;
  for (size_t i = 0; i < 6; ++i) drift = std::max(drift, std::fabs(arm.q_rad()[i] - kPeerQ[i]));
  std::printf("gravity hold drift after 1 s at 2 kHz: %.3e rad\n", drift);
  EXPECT_LT(drift, 1e-8);  // measured 7e-11
  // Without the hold the arm falls: the test can fail.
  arm.set_state(kPeerQ, Vec6{});
  for (int k = 0; k < 200; ++k) arm.step(Vec6{});
  EXPECT_GT(std::fabs(arm.q_rad()[1] - kPeerQ[1]), 1e-3);
}

// Reference forward dynamics qdd = M^-1 (tau - C qd - g) from the model's pieces.
Vec6 ref_fd(Ref& ref, const Vec6& q, const Vec6& qd, const Vec6& tau) {
  Vec6 qdd{};
  EXPECT_EQ(jcm_d_dbl_forward_dynamics(&ref.m, &ref.d, q.data(), qd.data(), tau.data(), qdd.data()), JCM_OK);
  return qdd;
}

TEST(HostsimArm, ComputedTorqueRunMatchesRk4IntegrationOfTheReference) {
  // Joint-space computed torque (thesis sec 4.2): tau = M (qdd_d + Kp e + Kd de) + C qd + g,
  // held over each 0.5 ms step, on sinusoids per joint (eq 5.3 shape, A = 0.3 rad,
  // T = 2..3 s). The same closed loop is integrated twice: by ODE, and by RK4 on the
  // reference forward dynamics. Their difference is ODE's error on this arm.
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(bare(), &err), ArmStatus::kOk) << err;
  Ref ref;
  const double A = 0.3, Kp = 100, Kd = 20;
  Vec6 w{}, ph{};
  for (size_t i = 0; i < 6; ++i) {
    w[i] = 2 * kPi / (2.0 + 0.2 * static_cast<double>(i));
    ph[i] = 0.5 * static_cast<double>(i);
  }
  auto control = [&](double t, const Vec6& q, const Vec6& qd) {
    Vec6 a{}, zero{};
    for (size_t i = 0; i < 6; ++i) {
      const double qd_d = kPeerQ[i] + A * std::sin(w[i] * t + ph[i]);
      const double dqd_d = A * w[i] * std::cos(w[i] * t + ph[i]);
      const double ddqd_d = -A * w[i] * w[i] * std::sin(w[i] * t + ph[i]);
      a[i] = ddqd_d + Kp * (qd_d - q[i]) + Kd * (dqd_d - qd[i]);
    }
    (void)zero;
    return ref.rnea(q, qd, a);  // M a + C qd + g
  };
  Vec6 q0{}, qd0{};
  for (size_t i = 0; i < 6; ++i) {
    q0[i] = kPeerQ[i] + A * std::sin(ph[i]);
    qd0[i] = A * w[i] * std::cos(ph[i]);
  }
  arm.set_state(q0, qd0);
  Vec6 q = q0, qd = qd0;
  const double dt = arm.dt_s();
  double worst = 0, track = 0;
  for (int k = 0; k < 6000; ++k) {  // 3 s
    const double t = k * dt;
    arm.step(control(t, arm.q_rad(), arm.qd_rads()));
    // RK4 with the torque held over the step, like the simulator's zero-order hold.
    const Vec6 tau = control(t, q, qd);
    auto f = [&](const Vec6& x, const Vec6& v, Vec6* dx, Vec6* dv) {
      *dx = v;
      *dv = ref_fd(ref, x, v, tau);
    };
    Vec6 k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v, x, v;
    f(q, qd, &k1x, &k1v);
    for (size_t i = 0; i < 6; ++i) x[i] = q[i] + 0.5 * dt * k1x[i], v[i] = qd[i] + 0.5 * dt * k1v[i];
    f(x, v, &k2x, &k2v);
    for (size_t i = 0; i < 6; ++i) x[i] = q[i] + 0.5 * dt * k2x[i], v[i] = qd[i] + 0.5 * dt * k2v[i];
    f(x, v, &k3x, &k3v);
    for (size_t i = 0; i < 6; ++i) x[i] = q[i] + dt * k3x[i], v[i] = qd[i] + dt * k3v[i];
    f(x, v, &k4x, &k4v);
    for (size_t i = 0; i < 6; ++i) {
      q[i] += dt / 6 * (k1x[i] + 2 * k2x[i] + 2 * k3x[i] + k4x[i]);
      qd[i] += dt / 6 * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
    }
    worst = std::max(worst, max_abs_diff(arm.q_rad(), q));
    for (size_t i = 0; i < 6; ++i)
      track = std::max(track, std::fabs(q[i] - (kPeerQ[i] + A * std::sin(w[i] * (t + dt) + ph[i]))));
  }
  std::printf("computed torque 3 s at 2 kHz: max |q_ode - q_rk4| = %.3e rad (reference tracking %.3e rad)\n",
              worst, track);
  EXPECT_LT(worst, 5e-4);  // measured 2.9e-4 (docs/ode-osmesa.md: 3.3e-4 over 5 s)
  EXPECT_LT(track, 1e-2);
}

TEST(HostsimArm, EnergyIsConservedWithoutTorqueAndFriction) {
  // Zero gravity, no torque: the kinetic energy of free motion at realistic speeds stays.
  ArmConfig c = bare();
  c.gravity_mps2 = 0;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  arm.set_state(kPeerQ, kPeerQd);
  const double e0 = arm.energy_J();
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    arm.step(Vec6{});
    worst = std::max(worst, std::fabs(arm.energy_J() - e0));
  }
  std::printf("energy drift, 2 s free motion (E0 = %.4f J): %.3e J\n", e0, worst);
  EXPECT_GT(e0, 1e-3);
  EXPECT_LT(worst, 1e-3 * e0);
  // With friction on, energy is lost.
  c.friction = true;
  Arm fr;
  ASSERT_EQ(fr.load(c, &err), ArmStatus::kOk) << err;
  fr.set_state(kPeerQ, kPeerQd);
  for (int k = 0; k < 4000; ++k) fr.step(Vec6{});
  EXPECT_LT(fr.energy_J(), 0.5 * e0);
}

TEST(HostsimArm, CoulombFrictionSticksBelowAndSlipsAboveFc) {
  ArmConfig c = bare();
  c.friction = true;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  Ref ref;
  arm.set_state(kPeerQ, Vec6{});
  for (int k = 0; k < 400; ++k) {
    Vec6 tau = ref.g(arm.q_rad());
    tau[0] += 0.8 * c.coulomb_Nm[0];
    arm.step(tau);
  }
  EXPECT_LT(std::fabs(arm.q_rad()[0] - kPeerQ[0]), 1e-6) << "stiction holds joint 1";
  EXPECT_NEAR(arm.tau_friction_Nm()[0], -0.8 * c.coulomb_Nm[0], 1e-3);
  for (int k = 0; k < 400; ++k) {
    Vec6 tau = ref.g(arm.q_rad());
    tau[0] += 1.6 * c.coulomb_Nm[0];
    arm.step(tau);
  }
  EXPECT_GT(arm.qd_rads()[0], 1e-3) << "above Fc joint 1 slips";
  EXPECT_NEAR(arm.tau_friction_Nm()[0], -c.coulomb_Nm[0] - c.viscous_Nms[0] * arm.qd_rads()[0], 2e-3);
}

TEST(HostsimArm, SmoothCoulombWithRotorInertiaCreepsBelowAndSlipsAboveFc) {
  ArmConfig c = bare();
  c.friction = true;
  c.armature = true;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  Ref ref;
  const double vs = arm.coulomb_vs_rads()[0];
  EXPECT_GT(vs, 0.0);
  arm.set_state(kPeerQ, Vec6{});
  for (int k = 0; k < 2000; ++k) {
    Vec6 tau = ref.g(arm.q_rad());
    tau[0] += 0.8 * c.coulomb_Nm[0];
    arm.step(tau);
  }
  // Steady creep where Fc tanh(qd / v_s) + b qd = 0.8 Fc: just below v_s atanh(0.8).
  EXPECT_GT(arm.qd_rads()[0], 0.5 * vs * std::atanh(0.8));
  EXPECT_LT(arm.qd_rads()[0], 1.05 * vs * std::atanh(0.8));
  EXPECT_NEAR(arm.tau_friction_Nm()[0], -0.8 * c.coulomb_Nm[0], 0.02);
  for (int k = 0; k < 400; ++k) {
    Vec6 tau = ref.g(arm.q_rad());
    tau[0] += 1.6 * c.coulomb_Nm[0];
    arm.step(tau);
  }
  EXPECT_GT(arm.qd_rads()[0], 0.1);
}

TEST(HostsimArm, ReflectedRotorInertiaAddsDiagJaToTheMassMatrix) {
  // Armature on: from rest with gravity held, a 0.2 Nm torque on joint k accelerates the arm
  // as (M + diag(J_a))^-1 e_k (computed from the reference M).
  ArmConfig c = bare();
  c.armature = true;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  Vec6 Ja{};
  for (size_t i = 0; i < 6; ++i) {
    Ja[i] = c.rotor_inertia_kgm2[i] * c.gear_ratio[i] * c.gear_ratio[i];
    EXPECT_NEAR(arm.armature_kgm2()[i], Ja[i], 1e-12);
  }
  Ref ref;
  double M[36];
  jcm_d_dbl_mass_matrix(&ref.m, &ref.d, kPeerQ.data(), M);
  Eigen::Matrix<double, 6, 6> Ma;
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) Ma(r, k) = M[6 * r + k] + (r == k ? Ja[static_cast<size_t>(r)] : 0.0);
  const int n = 10;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> e = Eigen::Matrix<double, 6, 1>::Zero();
    e(k) = 0.2;
    const Eigen::Matrix<double, 6, 1> qdd = Ma.ldlt().solve(e);
    arm.set_state(kPeerQ, Vec6{});
    for (int s = 0; s < n; ++s) {
      Vec6 tau = ref.g(arm.q_rad());
      tau[static_cast<size_t>(k)] += 0.2;
      arm.step(tau);
    }
    const double t = n * arm.dt_s();
    for (size_t i = 0; i < 6; ++i)
      EXPECT_NEAR(arm.qd_rads()[i] / t, qdd(static_cast<int>(i)), 0.01 * qdd.cwiseAbs().maxCoeff() + 1e-6)
          << "torque on " << k + 1 << ", joint " << i + 1;
    // The link sees -J_a qdd through the armature row.
    EXPECT_NEAR(arm.tau_armature_Nm()[static_cast<size_t>(k)], -Ja[static_cast<size_t>(k)] * qdd(k),
                0.02 * std::fabs(Ja[static_cast<size_t>(k)] * qdd(k)) + 1e-9);
  }
  // Large wrist armature stays stable under fast motion (no explicit -J qdd feedback).
  arm.set_state(kPeerQ, kPeerQd);
  for (int s = 0; s < 4000; ++s) arm.step(ref.g(arm.q_rad()));
  for (double v : arm.qd_rads()) EXPECT_LT(std::fabs(v), 5.0);
}

TEST(HostsimArm, PayloadMatchesReferencePayloadAndPerturbationIsSeeded) {
  ArmConfig c = bare();
  c.payload_kg = 1.5;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  Ref ref(1.5);
  arm.set_state(kPeerQ, Vec6{});
  EXPECT_LT(max_abs_diff(arm.gravity_hold_Nm(), ref.g(kPeerQ)), 1e-10);

  auto perturbed = [&](uint64_t seed) {
    ArmConfig p = bare();
    p.perturb_pct = 10;
    p.seed = seed;
    Arm a;
    std::string e;
    EXPECT_EQ(a.load(p, &e), ArmStatus::kOk) << e;
    a.set_state(kPeerQ, Vec6{});
    return a.gravity_hold_Nm();
  };
  Ref plain;
  const Vec6 g0 = plain.g(kPeerQ), g1 = perturbed(1), g1b = perturbed(1), g2 = perturbed(2);
  EXPECT_EQ(g1, g1b);
  EXPECT_NE(g1, g2);
  EXPECT_GT(max_abs_diff(g1, g0), 1e-3);
  double gmax = 0;
  for (double v : g0) gmax = std::max(gmax, std::fabs(v));
  EXPECT_LT(max_abs_diff(g1, g0), 0.1 * gmax);
}

TEST(HostsimArm, FixedLinksInAUserDescriptionAreMergedIntoTheirBody) {
  // The shipped URDF plus a 1.5 kg tool fixed to the flange 5 cm out along its z: gravity
  // must equal the reference model with that payload.
  std::ifstream in(JACO_HOSTSIM_SOURCE_MODEL);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  const std::string tool =
      "  <link name='tool'><inertial><origin xyz='0 0 0'/><mass value='1.5'/>"
      "<inertia ixx='1e-3' iyy='1e-3' izz='1e-3' ixy='0' ixz='0' iyz='0'/></inertial></link>\n"
      "  <joint name='tool_joint' type='fixed'><parent link='jaco_flange'/><child link='tool'/>"
      "<origin xyz='0 0 0.05' rpy='0 0 0'/></joint>\n</robot>";
  const size_t end = urdf.rfind("</robot>");
  ASSERT_NE(end, std::string::npos);
  urdf.replace(end, 8, tool);
  const std::string path = "/tmp/hostsim_test_tool_" + std::to_string(::getpid()) + ".urdf";
  {
    std::ofstream f(path);
    f << urdf;
  }
  ArmConfig c = bare();
  c.urdf_path = path;
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(c, &err), ArmStatus::kOk) << err;
  std::remove(path.c_str());
  jcm_d_model_t m;
  jcm_d_data_t d;
  jcm_payload_t p{1.5, {0, 0, 0.05}};
  ASSERT_EQ(jcm_d_dbl_init(&m, &p), JCM_OK);
  jcm_d_data_reset(&d);
  Vec6 g{};
  jcm_d_dbl_gravity(&m, &d, kPeerQ.data(), g.data());
  arm.set_state(kPeerQ, Vec6{});
  EXPECT_LT(max_abs_diff(arm.gravity_hold_Nm(), g), 1e-10);
  EXPECT_GT(max_abs_diff(arm.gravity_hold_Nm(), Ref().g(kPeerQ)), 0.5) << "the tool matters";
}

TEST(HostsimArm, AnglesAreUnwrappedBeyondOneTurn) {
  Arm arm;
  std::string err;
  ASSERT_EQ(arm.load(bare(), &err), ArmStatus::kOk) << err;
  Vec6 q = kPeerQ;
  q[5] = 12.0;   // ~1.9 turns
  q[0] = -9.5;
  arm.set_state(q, Vec6{});
  EXPECT_NEAR(arm.q_rad()[5], 12.0, 1e-12);
  EXPECT_NEAR(arm.q_rad()[0], -9.5, 1e-12);
  // Spin joint 6 with a torque: q follows the integral of qd through several wraps.
  Ref ref;
  double integ = arm.q_rad()[5];
  for (int k = 0; k < 4000; ++k) {
    Vec6 tau = ref.g(arm.q_rad());
    tau[5] += 0.004;
    arm.step(tau);
    integ += arm.qd_rads()[5] * arm.dt_s();  // ODE's semi-implicit Euler uses the new rate
  }
  EXPECT_GT(arm.q_rad()[5] - 12.0, 4 * kPi) << "at least two more turns";
  EXPECT_NEAR(arm.q_rad()[5], integ, 2e-3);  // measured 7.6e-4 over 42 rad; a lost wrap is 6.3
}

TEST(HostsimArm, BadDescriptionsAreRefusedWithAReason) {
  std::string err;
  {
    Arm a;
    ArmConfig c = bare();
    c.urdf_path = "/nonexistent/jaco.urdf";
    EXPECT_EQ(a.load(c, &err), ArmStatus::kUrdfParse);
    EXPECT_NE(err.find("nonexistent"), std::string::npos);
  }
  const std::string path = "/tmp/hostsim_test_branch_" + std::to_string(::getpid()) + ".urdf";
  {
    std::ofstream f(path);
    f << "<robot name='b'><link name='base'/>"
         "<link name='a'><inertial><mass value='1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
         "<link name='b'><inertial><mass value='1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
         "<joint name='j1' type='continuous'><parent link='base'/><child link='a'/><axis xyz='0 0 1'/></joint>"
         "<joint name='j2' type='continuous'><parent link='base'/><child link='b'/><axis xyz='0 0 1'/></joint>"
         "</robot>";
  }
  {
    Arm a;
    ArmConfig c = bare();
    c.urdf_path = path;
    EXPECT_EQ(a.load(c, &err), ArmStatus::kUrdfChain);
    EXPECT_NE(err.find("branch"), std::string::npos) << err;
  }
  std::remove(path.c_str());
  {
    Arm a;
    ArmConfig c = bare();
    c.payload_kg = -1;
    EXPECT_EQ(a.load(c, &err), ArmStatus::kBadConfig);
  }
}

}  // namespace
