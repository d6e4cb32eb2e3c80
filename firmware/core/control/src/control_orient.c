/* Orientation error and the task-space integrals.
 *
 * Angle-axis (thesis eq 4.5-4.7): r = theta nu of R_c^T R_d, in the flange frame,
 * computed by the model with the thesis's 0.03 rad thresholds (r = 0 below it,
 * theta clamped to pi - 0.03 near pi). Its integral is eq 4.8:
 *     I_k = (I_{k-1} . nu_k) nu_k + theta_k nu_k dt
 * i.e. the accumulated error is projected on the current axis before the new
 * angle is added (the composition of two rotations about nearly the same axis);
 * the component of I off the current axis is dropped, which keeps the integral
 * from pushing about an axis the error no longer has. Inside the dead band
 * (theta < 0.03 rad, r = 0, nu undefined) the integral is held.
 *
 * orient_aa_soft (default): the dead band made continuous, r = (theta - 0.03) nu above
 * the threshold. The literal version steps from 0 to 0.03 rad (0.6 Nm with Kp,o = 20,
 * 0.75 rad/s of velocity reference with Table 5.5) and, with the error resting at the
 * threshold, chatters at the cycle rate over the bus (hostsim, docs/controllers.md).
 *
 * Unit quaternion (thesis chapter 7 asks for it): e = 2 sign(w) v of
 * q_c^* q_d, also in the flange frame; equal to theta nu to O(theta^3), defined
 * everywhere including theta = pi (no dead band, no clamp); integrated by the
 * plain rectangle rule. */
#include "control_task_internal.h"

static void clamp_integral(double v[3], double lim, jc_ctrl_task_state *st) {
  if (!(lim > 0.0)) return;
  bool hit = false;
  for (unsigned i = 0; i < 3; ++i) {
    if (v[i] > lim) {
      v[i] = lim;
      hit = true;
    } else if (v[i] < -lim) {
      v[i] = -lim;
      hit = true;
    }
  }
  if (hit) st->n_windup++;
}

void jc_task_orient_error(const jc_ctrl_model *m, const jc_ctrl_gains *g, const double R_c[9],
                          const double R_d[9], jc_ctrl_task_state *st, double e_rad[3]) {
  const double dt = g->period_s;
  if (g->orient_quat) {
    jc_model_quat_error(m->data, R_c, R_d, e_rad);
    for (unsigned i = 0; i < 3; ++i) st->i_ori_rad_s[i] += e_rad[i] * dt;
  } else {
    jc_model_counts_t before, after;
    jc_model_counts(m->data, &before);
    double theta = 0.0;
    jc_model_angle_axis_error(m->data, R_c, R_d, e_rad, &theta);
    jc_model_counts(m->data, &after);
    if (after.n_singular_orientation != before.n_singular_orientation) st->n_orient_singular++;
    double n = jcu_sqrt(e_rad[0] * e_rad[0] + e_rad[1] * e_rad[1] + e_rad[2] * e_rad[2]);
    if (g->orient_aa_soft && n > 0.0) {
      /* Continuous dead band: shift by the 0.03 rad threshold instead of stepping. */
      const double k = n > JC_T_AA_THRESHOLD_RAD ? (n - JC_T_AA_THRESHOLD_RAD) / n : 0.0;
      for (unsigned i = 0; i < 3; ++i) e_rad[i] *= k;
      n *= k;
    }
    if (n > 0.0) {
      const double nu[3] = {e_rad[0] / n, e_rad[1] / n, e_rad[2] / n};
      const double proj = st->i_ori_rad_s[0] * nu[0] + st->i_ori_rad_s[1] * nu[1] +
                          st->i_ori_rad_s[2] * nu[2];
      for (unsigned i = 0; i < 3; ++i) st->i_ori_rad_s[i] = (proj + n * dt) * nu[i]; /* eq 4.8 */
    }
  }
  clamp_integral(st->i_ori_rad_s, g->task_i_ori_max_rad_s, st);
  memcpy(st->ori_err_rad, e_rad, sizeof(st->ori_err_rad));
}

void jc_task_pos_integral(const jc_ctrl_gains *g, const double e_m[3], jc_ctrl_task_state *st) {
  for (unsigned i = 0; i < 3; ++i) st->i_pos_m_s[i] += e_m[i] * g->period_s;
  clamp_integral(st->i_pos_m_s, g->task_i_pos_max_m_s, st);
  memcpy(st->pos_err_m, e_m, sizeof(st->pos_err_m));
}
