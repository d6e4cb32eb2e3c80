// Independent Eigen double reference of the JACO2 model, written from the thesis with a
// different formulation from the library:
//   - forward kinematics as products of the 4x4 DH matrices of eq 3.4,
//   - M(q) and g(q) in the Euler-Lagrange form (eq 3.35-3.42): sums over links of
//     m Jv_c^T Jv_c + Jw^T R I R^T Jw and -m Jv_c^T g0,
//   - tau(q,qd,qdd) by Newton-Euler of each subtree in the base frame:
//     tau_i = z_{i-1} . sum_{k>=i} [(c_k - p_{i-1}) x m_k a_ck + I_k wd_k + w_k x I_k w_k].
// The constants are typed again here from Tables 3.1-3.3 and B.1, so a typo in the library's
// tables shows up as a mismatch.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>

namespace ref {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;

struct Link {
  double alpha, a, d;  // classic DH (Table 3.3)
  double m;            // Table B.1
  Vector3d c;          // COM in DH frame i
  Matrix3d I;          // about the COM, frame i
};

inline Matrix3d tensor(double xx, double xy, double xz, double yy, double yz, double zz) {
  Matrix3d I;
  I << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  return I;
}

struct Model {
  std::array<Link, 6> L;
  Vector3d g0{0.0, 0.0, -9.81};
  Model() {
    const double D1 = 0.2755, D2 = 0.41, e2 = 0.0098, D3 = 0.2073, D4 = 0.0741, D5 = 0.0741, D6 = 0.16;
    const double aa = M_PI / 6, sa = std::sin(aa), s2a = std::sin(2 * aa);
    const double d4b = D3 + D5 * (sa / s2a), d5b = D4 * (sa / s2a) + D5 * (sa / s2a), d6b = D5 * (sa / s2a) + D6;
    const double al[6] = {M_PI / 2, M_PI, M_PI / 2, 2 * aa, 2 * aa, M_PI};
    const double a[6] = {0, D2, 0, 0, 0, 0};
    const double d[6] = {D1, 0, -e2, -d4b, -d5b, -d6b};
    const double m[6] = {0.767664, 0.99571300239, 0.79668391394, 0.41737, 0.41737, 1.07541};
    const double c[6][3] = {{-0.000063842137053, -0.0958711563339924, 0.002424491386880},
                            {-0.322594959701929, 0.000022679833280, 0.014126962029412},
                            {0.000026085587226, -0.001675695131239, -0.017063936999105},
                            {-0.035652445675323, -0.000016695497999, 0.019913097690161},
                            {-0.022530478339697, 0.000016695497999, 0.023535326664142},
                            {-0.004633704633582, 0.000013801061921, -0.106251253568406}};
    // xx xy xz yy yz zz
    const double I[6][6] = {
        {0.002231083822876, 0.000006815637176, -0.000019787600863, 0.000620733840723, -0.000306288710418, 0.002398007441187},
        {0.004162524943115, -0.000000552736891, -0.001487468585390, 0.025495429281017, -0.000000277011102, 0.021736935450151},
        {0.002861254222538, 0.000000402773293, 0.000000566406981, 0.002738656386387, -0.000344659168888, 0.000351242752544},
        {0.708476728234e-03, 0.008271643300e-03, 0.112833961462e-03, 0.740496291632e-03, 0.000494273498e-03, 0.178193295188e-03},
        {0.827477604255e-03, 0.008281078147e-03, -0.101690165377e-03, 0.852081770282e-03, -0.000054222717e-03, 0.170777897817e-03},
        {0.004833755945304, 0.000004331179432, 0.000361596139440, 0.004841503493061, -0.000002455131406, 0.000199821519482}};
    for (int i = 0; i < 6; ++i) {
      L[i].alpha = al[i];
      L[i].a = a[i];
      L[i].d = d[i];
      L[i].m = m[i];
      L[i].c = Vector3d(c[i][0], c[i][1], c[i][2]);
      L[i].I = tensor(I[i][0], I[i][1], I[i][2], I[i][3], I[i][4], I[i][5]);
    }
  }
  // A point-mass payload at p (flange frame) added to link 6 (about the new COM).
  void add_payload(double mp, const Vector3d& p) {
    Link& l = L[5];
    const double mt = l.m + mp;
    const Vector3d c = (l.m * l.c + mp * p) / mt;
    auto shift = [](double m, const Vector3d& r) {
      return Matrix3d(m * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose()));
    };
    l.I = l.I + shift(l.m, l.c - c) + shift(mp, p - c);
    l.c = c;
    l.m = mt;
  }
};

// eq 3.4
inline Matrix4d dh(double alpha, double a, double d, double theta) {
  Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  T << ct, -ca * st, sa * st, a * ct, st, ca * ct, -sa * ct, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return T;
}

struct Kin {
  std::array<Matrix4d, 7> T;  // T_0^i
  Vector3d z(int i) const { return T[i].block<3, 1>(0, 2); }
  Vector3d p(int i) const { return T[i].block<3, 1>(0, 3); }
  Matrix3d R(int i) const { return T[i].block<3, 3>(0, 0); }
};

inline Kin fk(const Model& m, const Vec6& q) {
  Kin k;
  k.T[0] = Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) k.T[i + 1] = k.T[i] * dh(m.L[i].alpha, m.L[i].a, m.L[i].d, q[i]);
  return k;
}

// eq 3.11, angular rows in the base frame.
inline Mat6 jacobian(const Model& m, const Vec6& q) {
  const Kin k = fk(m, q);
  Mat6 J;
  for (int i = 0; i < 6; ++i) {
    J.block<3, 1>(0, i) = k.z(i).cross(k.p(6) - k.p(i));
    J.block<3, 1>(3, i) = k.z(i);
  }
  return J;
}

inline Vector3d com_world(const Model& m, const Kin& k, int i) {
  return (k.T[i + 1] * m.L[i].c.homogeneous()).head<3>();
}

// Euler-Lagrange mass matrix (eq 3.35-3.38 form).
inline Mat6 mass(const Model& m, const Vec6& q) {
  const Kin k = fk(m, q);
  Mat6 M = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    const Vector3d c = com_world(m, k, i);
    Eigen::Matrix<double, 3, 6> Jv = Eigen::Matrix<double, 3, 6>::Zero(), Jw = Jv;
    for (int j = 0; j <= i; ++j) {
      Jv.col(j) = k.z(j).cross(c - k.p(j));
      Jw.col(j) = k.z(j);
    }
    const Matrix3d Iw = k.R(i + 1) * m.L[i].I * k.R(i + 1).transpose();
    M += m.L[i].m * Jv.transpose() * Jv + Jw.transpose() * Iw * Jw;
  }
  return M;
}

inline double potential(const Model& m, const Vec6& q) {
  const Kin k = fk(m, q);
  double P = 0;
  for (int i = 0; i < 6; ++i) P += -m.L[i].m * m.g0.dot(com_world(m, k, i));  // eq 3.21
  return P;
}

inline Vec6 gravity(const Model& m, const Vec6& q) {
  const Kin k = fk(m, q);
  Vec6 g = Vec6::Zero();
  for (int i = 0; i < 6; ++i) {
    const Vector3d c = com_world(m, k, i);
    for (int j = 0; j <= i; ++j) g[j] += -m.L[i].m * m.g0.dot(k.z(j).cross(c - k.p(j)));
  }
  return g;
}

// Subtree Newton-Euler in the base frame; gravity as base acceleration -g0.
inline Vec6 inverse_dynamics(const Model& m, const Vec6& q, const Vec6& qd, const Vec6& qdd, bool with_gravity = true) {
  const Kin k = fk(m, q);
  Vector3d w = Vector3d::Zero(), wd = Vector3d::Zero(), a = with_gravity ? Vector3d(-m.g0) : Vector3d::Zero();
  std::array<Vector3d, 6> F, N, c;
  for (int i = 0; i < 6; ++i) {
    const Vector3d z = k.z(i);
    const Vector3d w_prev = w;
    w = w + qd[i] * z;
    wd = wd + qdd[i] * z + qd[i] * w_prev.cross(z);
    const Vector3d r = k.p(i + 1) - k.p(i);
    a = a + wd.cross(r) + w.cross(w.cross(r));
    c[i] = com_world(m, k, i);
    const Vector3d rc = c[i] - k.p(i + 1);
    const Vector3d ac = a + wd.cross(rc) + w.cross(w.cross(rc));
    const Matrix3d Iw = k.R(i + 1) * m.L[i].I * k.R(i + 1).transpose();
    F[i] = m.L[i].m * ac;
    N[i] = Iw * wd + w.cross(Iw * w);
  }
  Vec6 tau;
  for (int i = 0; i < 6; ++i) {
    Vector3d n = Vector3d::Zero();
    for (int j = i; j < 6; ++j) n += (c[j] - k.p(i)).cross(F[j]) + N[j];
    tau[i] = k.z(i).dot(n);
  }
  return tau;
}

// Random states over the full joint range, |qd| up to the no-load speed (73 deg/s joints 1-3,
// 122 deg/s joints 4-6), |qdd| up to 5 rad/s^2 (docs/fixed-point.md).
struct StateGen {
  std::mt19937_64 rng;
  explicit StateGen(uint64_t seed) : rng(seed) {}
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  void next(Vec6& q, Vec6& qd, Vec6& qdd) {
    for (int i = 0; i < 6; ++i) {
      const double vmax = (i < 3 ? 73.0 : 122.0) * M_PI / 180.0;
      q[i] = uni(-M_PI, M_PI);
      qd[i] = uni(-vmax, vmax);
      qdd[i] = uni(-5.0, 5.0);
    }
  }
};

inline double peak_torque(int i) { return i < 3 ? 30.5 : 6.8; }

}  // namespace ref
