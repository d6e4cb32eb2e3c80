/* Pieces shared by the task-space controllers: measured and desired flange state,
 * damped generalized inverses, small SPD solves, the model bias, friction
 * feed-forward, saturation and validation. */
#include "control_task_internal.h"

void jc_t_mat_vec(const double *A, unsigned rows, unsigned cols, const double *x, double *y) {
  for (unsigned r = 0; r < rows; ++r) {
    double acc = 0.0;
    for (unsigned c = 0; c < cols; ++c) acc += A[r * cols + c] * x[c];
    y[r] = acc;
  }
}

void jc_t_matT_vec(const double *A, unsigned rows, unsigned cols, const double *x, double *y) {
  for (unsigned c = 0; c < cols; ++c) {
    double acc = 0.0;
    for (unsigned r = 0; r < rows; ++r) acc += A[r * cols + c] * x[r];
    y[c] = acc;
  }
}

void jc_t_R_vec(const double R[9], const double x[3], double y[3]) { jc_t_mat_vec(R, 3, 3, x, y); }
void jc_t_RT_vec(const double R[9], const double x[3], double y[3]) { jc_t_matT_vec(R, 3, 3, x, y); }

void jc_task_measure(const jc_ctrl_model *m, const double q[JC_NJ], const double qd[JC_NJ],
                     jc_task_meas *out) {
  double T[16];
  jc_model_fk(m->model, m->data, q, T);
  for (unsigned r = 0; r < 3; ++r) {
    out->p_m[r] = T[4 * r + 3];
    for (unsigned c = 0; c < 3; ++c) out->R[3 * r + c] = T[4 * r + c];
  }
  jc_model_jacobian(m->model, m->data, q, JCM_FRAME_BASE, out->J);
  double tw[6];
  jc_t_mat_vec(out->J, 6, 6, qd, tw);
  for (unsigned i = 0; i < 3; ++i) {
    out->v_m_s[i] = tw[i];
    out->w_rad_s[i] = tw[3 + i];
  }
}

void jc_task_desired(const jc_ctrl_model *m, const jc_reference *ref, jc_task_des *out) {
  if (ref->task_valid) {
    memcpy(out->p_m, ref->x_m, sizeof(out->p_m));
    memcpy(out->R, ref->R_base_ee, sizeof(out->R));
    memcpy(out->v_m_s, ref->v_m_s, sizeof(out->v_m_s));
    memcpy(out->w_rad_s, ref->w_rad_s, sizeof(out->w_rad_s));
    memcpy(out->a_m_s2, ref->a_m_s2, sizeof(out->a_m_s2));
    memcpy(out->wd_rad_s2, ref->wd_rad_s2, sizeof(out->wd_rad_s2));
    return;
  }
  /* A joint reference: its image through the kinematics (a = J qdd + Jdot qd). */
  jc_task_meas d;
  jc_task_measure(m, ref->q_rad, ref->qd_rad_s, &d);
  memcpy(out->p_m, d.p_m, sizeof(out->p_m));
  memcpy(out->R, d.R, sizeof(out->R));
  memcpy(out->v_m_s, d.v_m_s, sizeof(out->v_m_s));
  memcpy(out->w_rad_s, d.w_rad_s, sizeof(out->w_rad_s));
  double jq[6], jd[6];
  jc_t_mat_vec(d.J, 6, 6, ref->qdd_rad_s2, jq);
  jc_model_jdot_qd(m->model, m->data, ref->q_rad, ref->qd_rad_s, jd);
  for (unsigned i = 0; i < 3; ++i) {
    out->a_m_s2[i] = jq[i] + jd[i];
    out->wd_rad_s2[i] = jq[3 + i] + jd[3 + i];
  }
}

/* 3x3 symmetric inverse by the adjugate; false when det is not positive. */
static bool inv3_spd(const double S[9], double Si[9], double *det_out) {
  const double a = S[0], b = S[1], c = S[2], d = S[4], e = S[5], f = S[8];
  const double A = d * f - e * e, B = c * e - b * f, C = b * e - c * d;
  const double det = a * A + b * B + c * C;
  *det_out = det;
  if (!(det > 0.0) || !jcu_is_finite(det)) return false;
  const double D = a * f - c * c, E = b * c - a * e, F = a * d - b * b;
  const double k = 1.0 / det;
  Si[0] = A * k; Si[1] = B * k; Si[2] = C * k;
  Si[3] = B * k; Si[4] = D * k; Si[5] = E * k;
  Si[6] = C * k; Si[7] = E * k; Si[8] = F * k;
  return true;
}

double jc_task_dls_pinv(const double A[18], const double *Winv, const jc_ctrl_gains *g,
                        double X[18], bool *damped, bool *ok) {
  double B[18]; /* W^-1 A^T, 6x3 */
  for (unsigned r = 0; r < 6; ++r) {
    for (unsigned c = 0; c < 3; ++c) {
      double acc = 0.0;
      if (Winv == NULL) {
        acc = A[6 * c + r];
      } else {
        for (unsigned k = 0; k < 6; ++k) acc += Winv[6 * r + k] * A[6 * c + k];
      }
      B[3 * r + c] = acc;
    }
  }
  double S[9];
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c) {
      double acc = 0.0;
      for (unsigned k = 0; k < 6; ++k) acc += A[6 * r + k] * B[3 * k + c];
      S[3 * r + c] = acc;
    }
  /* Symmetrize: the products above differ from symmetric by rounding only. */
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = r + 1; c < 3; ++c) {
      const double s = 0.5 * (S[3 * r + c] + S[3 * c + r]);
      S[3 * r + c] = s;
      S[3 * c + r] = s;
    }
  const double tr3 = (S[0] + S[4] + S[8]) / 3.0;
  *damped = false;
  *ok = false;
  memset(X, 0, 18 * sizeof(double));
  if (!(tr3 > 0.0) || !jcu_is_finite(tr3)) return 0.0;
  double Si[9], det;
  (void)inv3_spd(S, Si, &det);
  double mu = det / (tr3 * tr3 * tr3);
  if (!(mu > 0.0)) mu = 0.0;
  if (mu > 1.0) mu = 1.0;
  if (mu < g->dls_mu0) {
    const double s = 1.0 - mu / g->dls_mu0;
    const double l2 = g->dls_lambda_rel * g->dls_lambda_rel * s * s * tr3;
    S[0] += l2;
    S[4] += l2;
    S[8] += l2;
    *damped = l2 > 0.0;
  }
  if (!inv3_spd(S, Si, &det)) return mu; /* exactly singular and no damping configured */
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned c = 0; c < 3; ++c) {
      double acc = 0.0;
      for (unsigned k = 0; k < 3; ++k) acc += B[3 * r + k] * Si[3 * k + c];
      X[3 * r + c] = acc;
    }
  *ok = true;
  return mu;
}

bool jc_task_spd_solve6(const double A[36], double l2, const double b[6], double x[6]) {
  double L[36];
  if (!jcu_chol_factor(L, A, 6, l2)) return false;
  for (unsigned i = 0; i < 6; ++i) x[i] = b[i];
  jcu_chol_solve(x, L, 6, 1);
  return true;
}

bool jc_task_dls_solve6(const double J[36], double l2, const double x[6], double dq[6]) {
  double JJt[36], y[6];
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned c = 0; c < 6; ++c) {
      double acc = 0.0;
      for (unsigned k = 0; k < 6; ++k) acc += J[6 * r + k] * J[6 * c + k];
      JJt[6 * r + c] = acc;
    }
  if (!jc_task_spd_solve6(JJt, l2, x, y)) return false;
  jc_t_matT_vec(J, 6, 6, y, dq);
  return true;
}

bool jc_task_spd_inverse6(const double A[36], double Ainv[36]) {
  double L[36];
  if (!jcu_chol_factor(L, A, 6, 0.0)) return false;
  /* the columns of the identity, solved in place */
  for (unsigned i = 0; i < 36; ++i) Ainv[i] = (i % 7u == 0u) ? 1.0 : 0.0;
  jcu_chol_solve(Ainv, L, 6, 6);
  return true;
}

void jc_ctrl_friction_ff(const jc_ctrl_gains *g, const double qd[JC_NJ], double tau_Nm[JC_NJ]) {
  /* qd / sqrt(qd^2 + eps^2): a smooth sign, so the feed-forward fades out at rest
   * instead of chattering between +-Fc on the velocity noise. */
  const double e2 = g->fric_eps_rad_s * g->fric_eps_rad_s;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double sgn = qd[j] / jcu_sqrt(qd[j] * qd[j] + e2);
    tau_Nm[j] += g->fric_coulomb_Nm[j] * sgn + g->fric_viscous_Nms_rad[j] * qd[j];
  }
}

void jc_task_bias(const jc_ctrl_model *m, const jc_ctrl_gains *g, const double q[JC_NJ],
                  const double qd[JC_NJ], double tau_Nm[JC_NJ]) {
  if (g->coriolis) {
    static const double zero[JC_NJ] = {0, 0, 0, 0, 0, 0};
    jc_model_rnea(m->model, m->data, q, qd, zero, tau_Nm); /* C qd + g in one pass */
  } else {
    jc_model_gravity(m->model, m->data, q, tau_Nm);
  }
  if (g->friction_ff) jc_ctrl_friction_ff(g, qd, tau_Nm);
  /* Speed governor (see jaco/control.h): damping beyond qd_soft only. */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double v = g->jt_qd_soft_rad_s[j];
    const double excess = qd[j] > v ? qd[j] - v : (qd[j] < -v ? qd[j] + v : 0.0);
    tau_Nm[j] -= g->jt_kd_soft_Nms_rad[j] * excess;
  }
}

bool jc_task_sat3(double v[3], double vmax) {
  if (!(vmax > 0.0)) return false;
  const double n = jcu_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n <= vmax) return false;
  const double k = vmax / n;
  for (unsigned i = 0; i < 3; ++i) v[i] *= k;
  return true;
}

static bool nonneg(const double *v, unsigned n) {
  for (unsigned i = 0; i < n; ++i)
    if (!jcu_is_finite(v[i]) || v[i] < 0.0) return false;
  return true;
}

jc_ctrl_status jc_task_check_gains(const jc_ctrl_gains *g) {
  const double *vec3[] = {g->jt_kp_pos_N_m,  g->jt_ki_pos_N_ms,  g->jt_kd_pos_Ns_m,
                          g->jt_kp_ori_Nm_rad, g->jt_ki_ori_Nm_rads, g->jt_kd_ori_Nms_rad,
                          g->pr_kp_pos_1_s,  g->pr_ki_pos_1_s2,  g->pr_kd_pos,
                          g->pr_kp_ori_1_s,  g->pr_ki_ori_1_s2,  g->pr_kd_ori};
  for (unsigned i = 0; i < sizeof(vec3) / sizeof(vec3[0]); ++i)
    if (!nonneg(vec3[i], 3)) return JC_CTRL_ERR_GAINS;
  if (!nonneg(g->jt_qd_soft_rad_s, JC_NJ) || !nonneg(g->jt_kd_soft_Nms_rad, JC_NJ)) return JC_CTRL_ERR_GAINS;
  if (!nonneg(g->pr_kv_1_s, JC_NJ) || !nonneg(g->fric_coulomb_Nm, JC_NJ) ||
      !nonneg(g->armature_kgm2, JC_NJ) ||
      !nonneg(g->fric_viscous_Nms_rad, JC_NJ))
    return JC_CTRL_ERR_GAINS;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (!jcu_is_finite(g->pr_qd_max_rad_s[j]) || !(g->pr_qd_max_rad_s[j] > 0.0))
      return JC_CTRL_ERR_GAINS;
  const double sc[] = {g->jt_f_max_N, g->jt_mu_max_Nm, g->task_i_pos_max_m_s,
                       g->task_i_ori_max_rad_s, g->dls_mu0, g->dls_lambda_rel, g->fric_eps_rad_s};
  if (!nonneg(sc, sizeof(sc) / sizeof(sc[0]))) return JC_CTRL_ERR_GAINS;
  /* mu lives in [0, 1]; the period is what the integrals assume (0 < dt <= 0.1 s). */
  if (g->dls_mu0 > 1.0) return JC_CTRL_ERR_GAINS;
  if (!jcu_is_finite(g->period_s) || !(g->period_s > 0.0) || g->period_s > 0.1)
    return JC_CTRL_ERR_GAINS;
  /* With Coulomb feed-forward on, eps = 0 would be a hard sign (chatter at rest). */
  if (g->friction_ff && !(g->fric_eps_rad_s > 0.0)) return JC_CTRL_ERR_GAINS;
  return JC_CTRL_OK;
}

void jc_task_reset(jc_controller *c, const jc_joint_state *s) {
  (void)s;
  memset(&c->state.task, 0, sizeof(c->state.task));
}

jc_ctrl_status jc_task_check_inputs(const jc_ctrl_model *m, const jc_joint_state *s,
                                    const jc_reference *ref) {
  if (m == NULL || m->model == NULL || m->data == NULL || s == NULL || ref == NULL)
    return JC_CTRL_ERR_NULL;
  if (!jcu_all_finite(s->q_rad, JC_NJ) || !jcu_all_finite(s->qd_rad_s, JC_NJ))
    return JC_CTRL_ERR_NONFINITE;
  if (ref->task_valid) {
    if (!jcu_all_finite(ref->x_m, 3) || !jcu_all_finite(ref->R_base_ee, 9) ||
        !jcu_all_finite(ref->v_m_s, 3) || !jcu_all_finite(ref->w_rad_s, 3))
      return JC_CTRL_ERR_NONFINITE;
  } else if (!jcu_all_finite(ref->q_rad, JC_NJ) || !jcu_all_finite(ref->qd_rad_s, JC_NJ) ||
             !jcu_all_finite(ref->qdd_rad_s2, JC_NJ)) {
    return JC_CTRL_ERR_NONFINITE;
  }
  return JC_CTRL_OK;
}
