/* Gain design from a bandwidth (the thesis tuned by hand and closes chapter 5
 * asking for critically damped designs). See jaco/control.h and
 * docs/controllers.md for the closed-loop polynomials. */
#include "control_task_internal.h"

static bool bad_w(double w, double dt) {
  return !jcu_is_finite(w) || !(w > 0.0) || !jcu_is_finite(dt) || !(dt > 0.0) ||
         w * dt > JC_GAIN_MAX_W_DT;
}

jc_ctrl_status jc_gain_pd(double w_rad_s, double zeta, double m, double dt_s, double *kp, double *kd) {
  if (kp == NULL || kd == NULL) return JC_CTRL_ERR_NULL;
  if (bad_w(w_rad_s, dt_s) || !jcu_is_finite(zeta) || zeta < 0.0 || !jcu_is_finite(m) || !(m > 0.0))
    return JC_CTRL_ERR_PARAMS;
  *kp = m * w_rad_s * w_rad_s;     /* s^2 + 2 zeta w s + w^2 */
  *kd = m * 2.0 * zeta * w_rad_s;
  return JC_CTRL_OK;
}

jc_ctrl_status jc_gain_pid(double w_rad_s, double m, double dt_s, double *kp, double *ki, double *kd) {
  if (kp == NULL || ki == NULL || kd == NULL) return JC_CTRL_ERR_NULL;
  if (bad_w(w_rad_s, dt_s) || !jcu_is_finite(m) || !(m > 0.0)) return JC_CTRL_ERR_PARAMS;
  /* m s^3 + Kd s^2 + Kp s + Ki = m (s + w)^3 */
  *kd = m * 3.0 * w_rad_s;
  *kp = m * 3.0 * w_rad_s * w_rad_s;
  *ki = m * w_rad_s * w_rad_s * w_rad_s;
  return JC_CTRL_OK;
}

jc_ctrl_status jc_gain_design_joint(const double w_rad_s[JC_NJ], double zeta, double dt_s,
                                    jc_ctrl_gains *g) {
  if (w_rad_s == NULL || g == NULL) return JC_CTRL_ERR_NULL;
  double kp[JC_NJ], kd[JC_NJ];
  /* Computed torque leaves a unit-inertia double integrator per joint (eq 4.19). */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const jc_ctrl_status st = jc_gain_pd(w_rad_s[j], zeta, 1.0, dt_s, &kp[j], &kd[j]);
    if (st != JC_CTRL_OK) return st;
  }
  memcpy(g->kp_1_s2, kp, sizeof(kp));
  memcpy(g->kd_1_s, kd, sizeof(kd));
  return JC_CTRL_OK;
}

jc_ctrl_status jc_gain_design_task(const jc_ctrl_model *m, const double q_rad[JC_NJ],
                                   double w_pos_rad_s, double w_ori_rad_s, double dt_s,
                                   jc_ctrl_gains *g) {
  if (m == NULL || m->model == NULL || m->data == NULL || q_rad == NULL || g == NULL)
    return JC_CTRL_ERR_NULL;
  if (!jcu_all_finite(q_rad, JC_NJ)) return JC_CTRL_ERR_NONFINITE;
  /* The Jacobian-transpose laws see the flange's task inertia Lambda; its diagonal
   * is the mass each axis of the PID pushes (position: per base axis; orientation:
   * the mean of the rotational diagonal, as the orientation axes move with the
   * flange). Away from singularities only (Lambda refuses otherwise). */
  double L[36];
  if (jc_model_task_inertia(m->model, m->data, q_rad, L) != JCM_OK) return JC_CTRL_ERR_MODEL;
  const double m_ori = (L[21] + L[28] + L[35]) / 3.0;
  double kp[6], ki[6], kd[6];
  for (unsigned i = 0; i < 3; ++i) {
    jc_ctrl_status st = jc_gain_pid(w_pos_rad_s, L[7 * i], dt_s, &kp[i], &ki[i], &kd[i]);
    if (st != JC_CTRL_OK) return st;
    st = jc_gain_pid(w_ori_rad_s, m_ori, dt_s, &kp[3 + i], &ki[3 + i], &kd[3 + i]);
    if (st != JC_CTRL_OK) return st;
  }
  for (unsigned i = 0; i < 3; ++i) {
    g->jt_kp_pos_N_m[i] = kp[i];
    g->jt_ki_pos_N_ms[i] = ki[i];
    g->jt_kd_pos_Ns_m[i] = kd[i];
    g->jt_kp_ori_Nm_rad[i] = kp[3 + i];
    g->jt_ki_ori_Nm_rads[i] = ki[3 + i];
    g->jt_kd_ori_Nms_rad[i] = kd[3 + i];
  }
  return JC_CTRL_OK;
}

jc_ctrl_status jc_gain_design_posture(double w_inner_rad_s, double w_outer_rad_s, double dt_s,
                                      jc_ctrl_gains *g) {
  if (g == NULL) return JC_CTRL_ERR_NULL;
  if (bad_w(w_inner_rad_s, dt_s) || bad_w(w_outer_rad_s, dt_s) || w_outer_rad_s * 4.0 > w_inner_rad_s)
    return JC_CTRL_ERR_PARAMS;
  /* Inner: qd' = Kv (qd_r - qd), a first-order loop of bandwidth Kv.
   * Outer, on an ideal inner loop: e' = -Kp e - Ki int e -> s^2 + Kp s + Ki = (s + w)^2. */
  for (unsigned j = 0; j < JC_NJ; ++j) g->pr_kv_1_s[j] = w_inner_rad_s;
  for (unsigned i = 0; i < 3; ++i) {
    g->pr_kp_pos_1_s[i] = g->pr_kp_ori_1_s[i] = 2.0 * w_outer_rad_s;
    g->pr_ki_pos_1_s2[i] = g->pr_ki_ori_1_s2[i] = w_outer_rad_s * w_outer_rad_s;
    g->pr_kd_pos[i] = g->pr_kd_ori[i] = 0.0;
  }
  return JC_CTRL_OK;
}
