// jaco/core_math.h: constants, finiteness, sqrt, angle wrapping and the Cholesky kernel
// that the controllers and the model's double build share.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

extern "C" {
#include "jaco/core_math.h"
}

namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// Distance in units in the last place between two positive doubles.
int64_t ulps(double a, double b) {
  int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof ia);
  std::memcpy(&ib, &b, sizeof ib);
  return ia > ib ? ia - ib : ib - ia;
}

TEST(CoreMath, Constants) {
  EXPECT_EQ(JC_PI, std::acos(-1.0));
  EXPECT_EQ(JC_DEG2RAD * 180.0, JC_PI);
  EXPECT_NEAR(JC_RAD2DEG * JC_PI, 180.0, 1e-13);
  EXPECT_NEAR(90.0 * JC_DEG2RAD, JC_PI / 2.0, 1e-15);
}

TEST(CoreMath, Finiteness) {
  EXPECT_FALSE(jcu_is_finite(kNaN));
  EXPECT_FALSE(jcu_is_finite(-kNaN));
  EXPECT_FALSE(jcu_is_finite(kInf));
  EXPECT_FALSE(jcu_is_finite(-kInf));
  EXPECT_TRUE(jcu_is_finite(DBL_MAX));
  EXPECT_TRUE(jcu_is_finite(-DBL_MAX));
  EXPECT_TRUE(jcu_is_finite(1e300));
  EXPECT_TRUE(jcu_is_finite(DBL_MIN));
  EXPECT_TRUE(jcu_is_finite(std::numeric_limits<double>::denorm_min()));
  EXPECT_TRUE(jcu_is_finite(0.0));
  EXPECT_TRUE(jcu_is_finite(-0.0));

  EXPECT_FALSE(jcu_is_finite_f(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(jcu_is_finite_f(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(jcu_is_finite_f(-std::numeric_limits<float>::infinity()));
  EXPECT_TRUE(jcu_is_finite_f(FLT_MAX));
  EXPECT_TRUE(jcu_is_finite_f(-FLT_MAX));
  EXPECT_TRUE(jcu_is_finite_f(0.0f));

  double v[4] = {1.0, -DBL_MAX, 0.0, 2.0};
  EXPECT_TRUE(jcu_all_finite(v, 4));
  EXPECT_TRUE(jcu_all_finite(v, 0));
  v[3] = kNaN;  // the last element counts
  EXPECT_FALSE(jcu_all_finite(v, 4));
  EXPECT_TRUE(jcu_all_finite(v, 3));
  v[0] = -kInf;
  EXPECT_FALSE(jcu_all_finite(v, 1));

  const double n = jcu_nan();
  EXPECT_TRUE(std::isnan(n));
  uint64_t bits;
  std::memcpy(&bits, &n, sizeof bits);
  EXPECT_EQ(bits, 0x7FF8000000000000ull);
}

TEST(CoreMath, Sqrt) {
  EXPECT_EQ(jcu_sqrt(0.0), 0.0);
  EXPECT_EQ(jcu_sqrt(-0.0), 0.0);
  EXPECT_EQ(jcu_sqrt(-4.0), 0.0);
  EXPECT_EQ(jcu_sqrt(-kInf), 0.0);
  EXPECT_TRUE(std::isnan(jcu_sqrt(kNaN)));
  EXPECT_EQ(jcu_sqrt(kInf), kInf);
  // Perfect squares are exact.
  EXPECT_EQ(jcu_sqrt(1.0), 1.0);
  EXPECT_EQ(jcu_sqrt(4.0), 2.0);
  EXPECT_EQ(jcu_sqrt(0.25), 0.5);
  EXPECT_EQ(jcu_sqrt(144.0), 12.0);
  EXPECT_EQ(jcu_sqrt(1048576.0), 1024.0);
  // Within 1 ulp of the correctly rounded root over the whole normal range.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<uint64_t> mant(0, (1ull << 52) - 1), expo(1, 2046);
  for (int i = 0; i < 200000; ++i) {
    const uint64_t b = (expo(rng) << 52) | mant(rng);
    double x;
    std::memcpy(&x, &b, sizeof x);
    ASSERT_LE(ulps(jcu_sqrt(x), std::sqrt(x)), 1) << x;
  }
  EXPECT_LE(ulps(jcu_sqrt(DBL_MAX), std::sqrt(DBL_MAX)), 1);
  EXPECT_LE(ulps(jcu_sqrt(DBL_MIN), std::sqrt(DBL_MIN)), 1);
}

TEST(CoreMath, WrapPi) {
  // The range is (-pi, pi]: pi stays, -pi becomes pi.
  EXPECT_EQ(jcu_wrap_pi(JC_PI), JC_PI);
  EXPECT_EQ(jcu_wrap_pi(-JC_PI), JC_PI);
  EXPECT_EQ(jcu_wrap_pi(0.0), 0.0);
  EXPECT_EQ(jcu_wrap_pi(2.0 * JC_PI), 0.0);
  EXPECT_EQ(jcu_wrap_pi(-2.0 * JC_PI), 0.0);
  EXPECT_EQ(jcu_wrap_pi(1.0), 1.0);
  EXPECT_EQ(jcu_wrap_pi(-3.0), -3.0);
  // Just past +pi wraps to just above -pi; just below -pi to just below +pi.
  const double above = std::nextafter(JC_PI, 4.0), below = std::nextafter(-JC_PI, -4.0);
  const double wa = jcu_wrap_pi(above), wb = jcu_wrap_pi(below);
  EXPECT_GT(wa, -JC_PI);
  EXPECT_LT(wa, -JC_PI + 1e-15);
  EXPECT_LE(wb, JC_PI);
  EXPECT_GT(wb, JC_PI - 1e-15);
  EXPECT_NEAR(jcu_wrap_pi(1.5 * JC_PI), -0.5 * JC_PI, 1e-15);
  EXPECT_NEAR(jcu_wrap_pi(-1.5 * JC_PI), 0.5 * JC_PI, 1e-15);
  // Several turns: a multiple of 2 pi away and inside the range.
  for (double a = -40.0; a <= 40.0; a += 0.37) {
    const double w = jcu_wrap_pi(a);
    ASSERT_GT(w, -JC_PI) << a;
    ASSERT_LE(w, JC_PI) << a;
    const double turns = (a - w) / (2.0 * JC_PI);
    ASSERT_NEAR(turns, std::round(turns), 1e-12) << a;
  }
}

TEST(CoreMath, WrapPiNeverHangs) {
  // Repeated 2 pi steps never end on inf and take ~1e299 steps on 1e300: a reading or a
  // target that bad must come back at once, as NaN, so the caller's finiteness checks see it.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(jcu_wrap_pi(inf)));
  EXPECT_TRUE(std::isnan(jcu_wrap_pi(-inf)));
  EXPECT_TRUE(std::isnan(jcu_wrap_pi(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(jcu_wrap_pi(1e300)));
  EXPECT_TRUE(std::isnan(jcu_wrap_pi(-1e300)));
  // Far beyond the 1024-turn loop bound, still a whole number of turns away and in range.
  for (double a : {7000.0, -7000.0, 123456.789, -9.87e6, 3.3e12}) {
    const double w = jcu_wrap_pi(a);
    ASSERT_GT(w, -JC_PI) << a;
    ASSERT_LE(w, JC_PI) << a;
    const double turns = (a - w) / (2.0 * JC_PI);
    ASSERT_NEAR(turns, std::round(turns), 1e-12 * std::fabs(a) + 1e-9) << a;
  }
}

// A classic SPD matrix with an integer factor: every step below is exact.
const double kA3[9] = {4, 12, -16, 12, 37, -43, -16, -43, 98};
const double kL3[9] = {2, 0, 0, 6, 1, 0, -8, 5, 3};

TEST(CoreMath, CholeskyKnownFactorAndSolve) {
  double L[9];
  ASSERT_TRUE(jcu_chol_factor(L, kA3, 3, 0.0));
  for (int i = 0; i < 9; ++i) EXPECT_EQ(L[i], kL3[i]) << i;
  // A x = b for x = (1, 2, 3).
  double x[3] = {-20, -43, 192};
  jcu_chol_solve(x, L, 3, 1);
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], 2.0);
  EXPECT_EQ(x[2], 3.0);
  // The damping term enters the diagonal only: (A - I) + 1 I has the same factor.
  double Am[9];
  std::memcpy(Am, kA3, sizeof Am);
  for (int i = 0; i < 3; ++i) Am[4 * i] -= 1.0;
  double L2[9];
  ASSERT_TRUE(jcu_chol_factor(L2, Am, 3, 1.0));
  for (int i = 0; i < 9; ++i) EXPECT_EQ(L2[i], kL3[i]) << i;
  // Two right-hand sides as columns: x1 = (1, 2, 3), x2 = (-1, 0, 1).
  double B[6] = {-20, -20, -43, -55, 192, 114};
  jcu_chol_solve(B, L, 3, 2);
  const double want[6] = {1, -1, 2, 0, 3, 1};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(B[i], want[i], 1e-13) << i;
}

TEST(CoreMath, CholeskyRandomSpd6) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    double G[36], A[36], L[36], b[6], x[6];
    for (double& g : G) g = u(rng);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        double s = r == c ? 0.1 : 0.0;
        for (int k = 0; k < 6; ++k) s += G[6 * r + k] * G[6 * c + k];
        A[6 * r + c] = s;
      }
    for (double& v : b) v = u(rng);
    ASSERT_TRUE(jcu_chol_factor(L, A, 6, 0.0));
    for (int r = 0; r < 6; ++r)
      for (int c = r + 1; c < 6; ++c) ASSERT_EQ(L[6 * r + c], 0.0);
    std::memcpy(x, b, sizeof x);
    jcu_chol_solve(x, L, 6, 1);
    for (int r = 0; r < 6; ++r) {
      double ax = 0.0;
      for (int c = 0; c < 6; ++c) ax += A[6 * r + c] * x[c];
      ASSERT_NEAR(ax, b[r], 1e-9) << "trial " << trial << " row " << r;
    }
  }
}

TEST(CoreMath, CholeskyRefusesNonSpd) {
  double L[9];
  const double indefinite[4] = {1, 2, 2, 1};
  EXPECT_FALSE(jcu_chol_factor(L, indefinite, 2, 0.0));
  const double zero[4] = {0, 0, 0, 0};
  EXPECT_FALSE(jcu_chol_factor(L, zero, 2, 0.0));
  EXPECT_TRUE(jcu_chol_factor(L, zero, 2, 1e-6));  // damping makes it SPD
  const double negdiag[4] = {-1, 0, 0, 1};
  EXPECT_FALSE(jcu_chol_factor(L, negdiag, 2, 0.0));
  double bad[9];
  std::memcpy(bad, kA3, sizeof bad);
  bad[8] = kNaN;
  EXPECT_FALSE(jcu_chol_factor(L, bad, 3, 0.0));
  bad[8] = kInf;
  EXPECT_FALSE(jcu_chol_factor(L, bad, 3, 0.0));
  std::memcpy(bad, kA3, sizeof bad);
  EXPECT_FALSE(jcu_chol_factor(L, bad, 3, kNaN));
}

}  // namespace
