/* sin/cos without libm (the core may not link it in freestanding builds): the
 * model's own kernel (jcm_d_m_sincos: Cody-Waite reduction, Taylor polynomials
 * on |r| <= pi/4), so the core carries one implementation. That kernel clamps
 * its argument and reads NaN as 0; the controllers want a bad angle to stay
 * bad, so non-finite input and |x| beyond the exact reduction give NaN here. */
#include <stdint.h>
#include <string.h>

#include "jaco/control.h"

/* Quiet NaN from its bit pattern (no libm, no division by zero). */
static double nan_value(void) {
  const uint64_t bits = 0x7FF8000000000000ull;
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

static bool in_range(double x) { return (x - x) == 0.0 && x <= 1e6 && x >= -1e6; }

double jc_sin(double x) {
  if (!in_range(x)) return nan_value();
  double s, c;
  jcm_d_m_sincos(x, &s, &c);
  return s;
}

double jc_cos(double x) {
  if (!in_range(x)) return nan_value();
  double s, c;
  jcm_d_m_sincos(x, &s, &c);
  return c;
}
