/* sin/cos without libm (the core may not link it in freestanding builds): the
 * model's own kernel (jcm_d_m_sincos: Cody-Waite reduction, Taylor polynomials
 * on |r| <= pi/4), so the core carries one implementation. That kernel clamps
 * its argument and reads NaN as 0; the controllers want a bad angle to stay
 * bad, so non-finite input and |x| beyond the exact reduction give NaN here. */
#include "control_internal.h"

static bool in_range(double x) { return jcu_is_finite(x) && x <= 1e6 && x >= -1e6; }

double jc_sin(double x) {
  if (!in_range(x)) return jcu_nan();
  double s, c;
  jcm_d_m_sincos(x, &s, &c);
  return s;
}

double jc_cos(double x) {
  if (!in_range(x)) return jcu_nan();
  double s, c;
  jcm_d_m_sincos(x, &s, &c);
  return c;
}
