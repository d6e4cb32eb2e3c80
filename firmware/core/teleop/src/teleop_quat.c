/* Teleoperation: unit quaternions (w x y z) for the orientation reference on SO(3). */
#include "jaco/control.h"
#include "jaco/core_math.h"
#include "teleop_internal.h"

void jc_tp_quat_mul(const double a[4], const double b[4], double out[4]) {
  const double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

void jc_tp_quat_normalize(double q[4]) {
  const double n = jcu_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-300) || !jcu_is_finite(n)) {
    q[0] = 1.0;
    q[1] = q[2] = q[3] = 0.0;
    return;
  }
  for (unsigned i = 0; i < 4u; ++i) q[i] /= n;
}

void jc_tp_quat_integrate(double q[4], const double w_rad_s[3], double dt_s) {
  const double th = jcu_sqrt(w_rad_s[0] * w_rad_s[0] + w_rad_s[1] * w_rad_s[1] + w_rad_s[2] * w_rad_s[2]) * dt_s;
  if (!(th > 0.0)) return;
  const double h = 0.5 * th;
  /* sin(h)/|w| without dividing by a tiny norm: below 1e-8 rad the series' first term is
   * exact to double precision. */
  const double k = h > 1e-8 ? jc_sin(h) / th * dt_s : 0.5 * dt_s;
  const double e[4] = {h > 1e-8 ? jc_cos(h) : 1.0, k * w_rad_s[0], k * w_rad_s[1], k * w_rad_s[2]};
  double out[4];
  jc_tp_quat_mul(e, q, out);
  for (unsigned i = 0; i < 4u; ++i) q[i] = out[i];
  jc_tp_quat_normalize(q);
}

void jc_tp_quat_to_R(const double q[4], double R[9]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1.0 - 2.0 * (y * y + z * z);
  R[1] = 2.0 * (x * y - w * z);
  R[2] = 2.0 * (x * z + w * y);
  R[3] = 2.0 * (x * y + w * z);
  R[4] = 1.0 - 2.0 * (x * x + z * z);
  R[5] = 2.0 * (y * z - w * x);
  R[6] = 2.0 * (x * z - w * y);
  R[7] = 2.0 * (y * z + w * x);
  R[8] = 1.0 - 2.0 * (x * x + y * y);
}

void jc_tp_quat_from_R(const double R[9], double q[4]) {
  /* The largest of the four candidates under the root (Shepperd): never a small divisor. */
  const double tr = R[0] + R[4] + R[8];
  if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
    const double s = 2.0 * jcu_sqrt(1.0 + tr);
    q[0] = 0.25 * s;
    q[1] = (R[7] - R[5]) / s;
    q[2] = (R[2] - R[6]) / s;
    q[3] = (R[3] - R[1]) / s;
  } else if (R[0] >= R[4] && R[0] >= R[8]) {
    const double s = 2.0 * jcu_sqrt(1.0 + R[0] - R[4] - R[8]);
    q[0] = (R[7] - R[5]) / s;
    q[1] = 0.25 * s;
    q[2] = (R[1] + R[3]) / s;
    q[3] = (R[2] + R[6]) / s;
  } else if (R[4] >= R[8]) {
    const double s = 2.0 * jcu_sqrt(1.0 + R[4] - R[0] - R[8]);
    q[0] = (R[2] - R[6]) / s;
    q[1] = (R[1] + R[3]) / s;
    q[2] = 0.25 * s;
    q[3] = (R[5] + R[7]) / s;
  } else {
    const double s = 2.0 * jcu_sqrt(1.0 + R[8] - R[0] - R[4]);
    q[0] = (R[3] - R[1]) / s;
    q[1] = (R[2] + R[6]) / s;
    q[2] = (R[5] + R[7]) / s;
    q[3] = 0.25 * s;
  }
  if (q[0] < 0.0)
    for (unsigned i = 0; i < 4u; ++i) q[i] = -q[i];
  jc_tp_quat_normalize(q);
}

void jc_tp_quat_error(const double q_d[4], const double q_c[4], double e[3]) {
  const double conj[4] = {q_c[0], -q_c[1], -q_c[2], -q_c[3]};
  double r[4];
  jc_tp_quat_mul(q_d, conj, r);
  /* q and -q are one rotation: the shorter way round. */
  const double k = r[0] < 0.0 ? -2.0 : 2.0;
  e[0] = k * r[1];
  e[1] = k * r[2];
  e[2] = k * r[3];
}
