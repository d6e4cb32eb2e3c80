/* Scalar helpers of jaco/core_math.h: finiteness of a vector, NaN, sqrt, angle wrapping. */
#include "jaco/core_math.h"

#include <stdint.h>
#include <string.h>

bool jcu_all_finite(const double *v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!jcu_is_finite(v[i])) return false;
  return true;
}

double jcu_abs(double x) { return x < 0.0 ? -x : x; }

double jcu_nan(void) {
  const uint64_t bits = 0x7FF8000000000000ull;
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

double jcu_sqrt(double x) {
  if (x != x) return x; /* NaN stays NaN: callers test for it downstream */
  if (x <= 0.0) return 0.0;
  if (!jcu_is_finite(x)) return x;
  /* Initial guess from the exponent (halve the biased exponent), then Newton steps, each
     doubling the correct digits: guess within 6% -> 4 steps. */
  uint64_t b;
  memcpy(&b, &x, sizeof b);
  b = (b >> 1) + ((uint64_t)0x1FF8 << 48);
  double y;
  memcpy(&y, &b, sizeof y);
  for (int i = 0; i < 4; ++i) y = 0.5 * (y + x / y);
  return y;
}

double jcu_wrap_pi(double a) {
  /* A loop of 2 pi steps would never end on +-inf (or, in practice, on 1e300): a non-finite
   * angle stays NaN and angles beyond 1024 turns are first reduced by a whole number of
   * turns. Below that the loop is kept, so results are bit for bit those of repeated
   * subtraction (joint angles are unwrapped, up to +-27.7 turns). */
  if (!jcu_is_finite(a)) return a - a;
  const double turn = 2.0 * JC_PI, big = 1024.0 * turn;
  if (a > big || a < -big) {
    if (a > 4.0e18 || a < -4.0e18) return jcu_nan(); /* no phase left to speak of */
    a -= turn * (double)(int64_t)(a / turn);
  }
  while (a > JC_PI) a -= turn;
  while (a <= -JC_PI) a += turn;
  return a;
}
