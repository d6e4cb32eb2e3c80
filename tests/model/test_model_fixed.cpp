// Fixed-point (Q11.20) build: every torque within 1e-3 of that joint's peak torque, FK within
// 0.1 mm, no saturation over the joint range and speeds (docs/fixed-point.md).
#include <gtest/gtest.h>

#include <cstdio>

#include "jaco/model.h"
#include "model_ref.hpp"

#define S x
constexpr double kTorqueFraction = 1e-3;
constexpr double kMassTol = 5e-5;     // kg m^2
constexpr double kPosTol = 1e-4;      // m: 0.1 mm
constexpr double kRotTol = 5e-5;
constexpr double kJacTol = 1e-4;
constexpr double kQddTol = 0.5;       // rad/s^2: 2^-20 resolution on M entries of ~2e-4 kg m^2
constexpr double kAngleTol = 2e-6;    // rad
constexpr double kPinvTol = 5e-3;  // |Jv J# - I|
#include "test_model_lowprec.inc"

namespace {
TEST(FixedModel, SaturationIsCountedAndReported) {
  jcm_x_model_t m{};
  jcm_x_data_t d{};
  ASSERT_EQ(jcm_x_init(&m), JCM_OK);
  jcm_x_data_reset(&d);
  // 1000 rad/s is far beyond the no-load speed and the Q11.20 range of the centripetal terms.
  const double q[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, qd[6] = {1000, 1000, 1000, 1000, 1000, 1000};
  double tau[6];
  jcm_x_dbl_rnea(&m, &d, q, qd, q, tau);
  EXPECT_GT(d.n_saturations, 0u);
  // Inputs beyond +-2048 saturate on entry and are counted too.
  jcm_x_data_reset(&d);
  const double big[6] = {5000, 0, 0, 0, 0, 0};
  double T[16];
  jcm_x_dbl_fk(&m, &d, big, T);
  EXPECT_EQ(d.n_saturations, 1u);
  // Forward dynamics reports the range error instead of a silent wrong answer.
  jcm_x_data_reset(&d);
  const double qd0[6] = {0, 0, 0, 0, 0, 0}, tau_big[6] = {0, 0, 0, 0, 0, 1500.0};
  double qdd[6];
  EXPECT_EQ(jcm_x_dbl_forward_dynamics(&m, &d, q, qd0, tau_big, qdd), JCM_ERR_RANGE);
}

TEST(FixedModel, DoubleLayerConversionIsExactOnGrid) {
  // Values on the 2^-20 grid pass the integer-only double<->Q conversion unchanged.
  jcm_x_model_t m{};
  jcm_x_data_t d{};
  ASSERT_EQ(jcm_x_init(&m), JCM_OK);
  jcm_x_data_reset(&d);
  const double abc[3] = {0.25, -0.5 + 1.0 / 1048576.0, 1.0 / 1024.0};
  double R[9], back[3];
  jcm_x_dbl_euler_xyz_to_R(&d, abc, R);
  for (double v : R) EXPECT_EQ(v * 1048576.0, std::round(v * 1048576.0));  // outputs on the grid
  jcm_x_dbl_R_to_euler_xyz(&d, R, back);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], abc[k], 1e-5);
}
}  // namespace
