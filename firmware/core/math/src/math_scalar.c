/* Scalar helpers of jaco/core_math.h: finiteness of a vector, NaN, sqrt, angle wrapping. */
#include "jaco/core_math.h"

#include <stdint.h>
#include <string.h>

bool jcu_all_finite(const double *v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!jcu_is_finite(v[i])) return false;
  return true;
}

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
  while (a > JC_PI) a -= 2.0 * JC_PI;
  while (a <= -JC_PI) a += 2.0 * JC_PI;
  return a;
}
