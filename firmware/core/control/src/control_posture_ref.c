/* posture_ref: joint-space control with a task posture reference (thesis section
 * 4.3, Fig 4.4, gains Tables 5.4 and 5.5). Eq 4.20-4.22 were lost in the seed's
 * conversion; docs/controllers.md gives the reconstruction implemented here:
 *
 *   v_r  = v_d + Kp,l e_p + Ki,l I_p + Kd,l (v_d - v)                       (4.20, position)
 *   w_r  = R_c [R_c^T w_d + Kp,o e_o + Ki,o I_o + Kd,o R_c^T (w_d - w)]     (4.20, orientation)
 *   qd_1 = J_v# v_r                                                         (4.21)
 *   qd_r = qd_1 + (J_w N_v)# (w_r - J_w qd_1),  N_v = I - J_v# J_v          (4.22, null space)
 *   w    = Kv (qd_r - qd)                                                    (4.23)
 *   tau  = (M(q) + diag(armature)) w + C(q,qd) qd + g(q) [+ friction(qd_r)]  (4.17)
 *
 * The task-space PID turns pose errors into a velocity reference through the
 * inverse differential kinematics; position is the primary task, orientation acts
 * in the null space of the position (the thesis: "the position control takes
 * precedence over orientation control"), which is the geometric null-space
 * velocity term. All # are damped least-squares inverses (W = I), and qd_r is
 * scaled (direction kept) to pr_qd_max_rad_s, so a singular pose gives a bounded
 * velocity reference and, through Kv and M, a bounded torque. */
#include "control_task_internal.h"

static jc_ctrl_status pr_init(jc_controller *c) { return jc_task_check_gains(&c->gains); }

static jc_ctrl_status pr_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                              const jc_reference *ref, double tau_Nm[JC_NJ]) {
  const jc_ctrl_status in = jc_task_check_inputs(m, s, ref);
  if (in != JC_CTRL_OK) return in;
  const jc_ctrl_gains *g = &c->gains;
  jc_ctrl_task_state *st = &c->state.task;
  jc_task_des des;
  jc_task_meas meas;
  jc_task_desired(m, ref, &des);
  jc_task_measure(m, s->q_rad, s->qd_rad_s, &meas);

  /* 4.20: task-space PID to a velocity reference. */
  double e_p[3], e_o[3], wd_f[3], dw_b[3], dw_f[3], v_r[3], w_r_f[3], w_r[3];
  for (unsigned i = 0; i < 3; ++i) e_p[i] = des.p_m[i] - meas.p_m[i];
  jc_task_pos_integral(g, e_p, st);
  jc_task_orient_error(m, g, meas.R, des.R, st, e_o);
  jc_t_RT_vec(meas.R, des.w_rad_s, wd_f);
  for (unsigned i = 0; i < 3; ++i) dw_b[i] = des.w_rad_s[i] - meas.w_rad_s[i];
  jc_t_RT_vec(meas.R, dw_b, dw_f);
  for (unsigned i = 0; i < 3; ++i) {
    v_r[i] = des.v_m_s[i] + g->pr_kp_pos_1_s[i] * e_p[i] + g->pr_ki_pos_1_s2[i] * st->i_pos_m_s[i] +
             g->pr_kd_pos[i] * (des.v_m_s[i] - meas.v_m_s[i]);
    w_r_f[i] = wd_f[i] + g->pr_kp_ori_1_s[i] * e_o[i] + g->pr_ki_ori_1_s2[i] * st->i_ori_rad_s[i] +
               g->pr_kd_ori[i] * dw_f[i];
  }
  jc_t_R_vec(meas.R, w_r_f, w_r);

  /* 4.21: primary (position) through the damped pseudo-inverse of J_v. */
  double Xv[18];
  bool damped = false, ok = false;
  st->dls_mu = jc_task_dls_pinv(meas.J, NULL, g, Xv, &damped, &ok);
  if (!ok) return JC_CTRL_ERR_MODEL;
  if (damped) st->n_dls_active++;
  double qd1[JC_NJ];
  jc_t_mat_vec(Xv, 6, 3, v_r, qd1);

  /* 4.22: orientation in the null space of the position: N_v = I - Xv J_v,
   * A2 = J_w N_v (3x6), qd_r = qd1 + A2# (w_r - J_w qd1). */
  const double *Jw = meas.J + 18;
  double N[36], A2[18];
  for (unsigned r = 0; r < 6; ++r)
    for (unsigned k = 0; k < 6; ++k) {
      double acc = (r == k) ? 1.0 : 0.0;
      for (unsigned i = 0; i < 3; ++i) acc -= Xv[3 * r + i] * meas.J[6 * i + k];
      N[6 * r + k] = acc;
    }
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned k = 0; k < 6; ++k) {
      double acc = 0.0;
      for (unsigned i = 0; i < 6; ++i) acc += Jw[6 * r + i] * N[6 * i + k];
      A2[6 * r + k] = acc;
    }
  double X2[18], jwq[3], dw[3], qd2[JC_NJ];
  bool damped2 = false, ok2 = false;
  (void)jc_task_dls_pinv(A2, NULL, g, X2, &damped2, &ok2);
  if (damped2 && !damped) st->n_dls_active++; /* the orientation task lost rank */
  jc_t_mat_vec(Jw, 3, 6, qd1, jwq);
  for (unsigned i = 0; i < 3; ++i) dw[i] = w_r[i] - jwq[i];
  if (ok2) {
    jc_t_mat_vec(X2, 6, 3, dw, qd2);
  } else {
    memset(qd2, 0, sizeof(qd2)); /* no orientation authority left: position only */
  }
  double scale = 1.0;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double qr = qd1[j] + qd2[j];
    st->qd_ref_rad_s[j] = qr;
    const double a = qr < 0.0 ? -qr : qr;
    if (a * scale > g->pr_qd_max_rad_s[j]) scale = g->pr_qd_max_rad_s[j] / a;
  }
  if (scale < 1.0) {
    st->n_saturated++;
    for (unsigned j = 0; j < JC_NJ; ++j) st->qd_ref_rad_s[j] *= scale;
  }

  /* 4.23 inner proportional velocity loop, through the computed torque 4.17. */
  double w[JC_NJ];
  for (unsigned j = 0; j < JC_NJ; ++j) w[j] = g->pr_kv_1_s[j] * (st->qd_ref_rad_s[j] - s->qd_rad_s[j]);
  static const double zero[JC_NJ] = {0, 0, 0, 0, 0, 0};
  jc_model_rnea(m->model, m->data, s->q_rad, g->coriolis ? s->qd_rad_s : zero, w, tau_Nm);
  /* (M(q) + diag(armature)) w: the reflected rotor inertia the link model lacks. */
  for (unsigned j = 0; j < JC_NJ; ++j) tau_Nm[j] += g->armature_kgm2[j] * w[j];
  /* Friction feed-forward on the velocity reference qd_r: at rest the measured qd
   * is zero and the smooth sign would give nothing, while the reference already says
   * which way the joint must break away (the wrist's computed torque M w is below its
   * Coulomb friction: the model lacks the rotor inertia). qd_r holds Kd (v_d - v),
   * i.e. the measured velocity with a gain of ~(1 + Kd): over a real bus (sensor lag)
   * fric_eps_rad_s must be wide enough that the sign does not chatter (docs). */
  if (g->friction_ff) jc_ctrl_friction_ff(g, st->qd_ref_rad_s, tau_Nm);
  st->n_steps++;
  return JC_CTRL_OK;
}

const jc_controller_ops jc_ctrl_ops_posture_ref = {"posture_ref", pr_init, jc_task_reset, pr_step};
