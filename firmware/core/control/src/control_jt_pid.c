/* jt_pid: Jacobian-transpose task-space PID (thesis section 4.1.1-4.1.2, Fig 4.1,
 * gains Table 5.2), plus the model bias:
 *
 *   f_c = Kp,l (p_d - p) + Ki,l int(p_d - p) + Kd,l (v_d - v)       base frame
 *   mu  = Kp,o r + Ki,o I_o + Kd,o R_c^T (w_d - w)                   flange frame
 *   tau = J_v^T f_c + J_w,flange^T mu + g(q) [+ C qd] [+ friction]   (eq 4.3)
 *
 * r is the orientation error of eq 4.5-4.7 (or the quaternion error), I_o its
 * integral eq 4.8. J_w,flange^T mu = J_w,base^T (R_c mu), so the base Jacobian
 * serves both rows. J^T is bounded everywhere, so this law needs no singularity
 * treatment: near a singular pose it loses authority along the lost direction but
 * stays finite; the wrench saturation bounds the torque when errors are large. */
#include "control_task_internal.h"

void jc_ctrl_gains_default_task(jc_ctrl_gains *g) {
  for (unsigned i = 0; i < 3; ++i) {
    /* Table 5.2 (one value per group, as the thesis tuned them). */
    g->jt_kp_pos_N_m[i] = 400.0;
    g->jt_ki_pos_N_ms[i] = 150.0;
    g->jt_kd_pos_Ns_m[i] = 25.0;
    g->jt_kp_ori_Nm_rad[i] = 20.0;
    g->jt_ki_ori_Nm_rads[i] = 8.0;
    g->jt_kd_ori_Nms_rad[i] = 1.5;
    /* Table 5.5. */
    g->pr_kp_pos_1_s[i] = 80.0;
    g->pr_ki_pos_1_s2[i] = 20.0;
    g->pr_kd_pos[i] = 5.0;
    g->pr_kp_ori_1_s[i] = 25.0;
    g->pr_ki_ori_1_s2[i] = 10.0;
    g->pr_kd_ori[i] = 3.5;
  }
  /* Table 5.4. */
  static const double kv[JC_NJ] = {60.5, 70.5, 87.5, 90.0, 90.0, 600.0};
  memcpy(g->pr_kv_1_s, kv, sizeof(kv));
  /* 80 % of the no-load speeds (Appendix F: 12.2 rpm K-75+, 20.3 rpm K-58). */
  for (unsigned j = 0; j < JC_NJ; ++j)
    g->pr_qd_max_rad_s[j] = 0.8 * JC_ARM_NO_LOAD_SPEED_DPS(j) * JC_PI / 180.0;
  /* 60 N at the flange is ~15 Nm on the shoulder (half the K-75+ peak); 6 Nm is
   * just below the K-58 peak of 6.8 Nm. */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    g->jt_qd_soft_rad_s[j] = 0.8 * JC_ARM_NO_LOAD_SPEED_DPS(j) * JC_PI / 180.0;
    g->jt_kd_soft_Nms_rad[j] = j < 3 ? 2.0 : 0.5; /* wrist: 0.5 / 0.012 kg m^2 = 40 1/s */
  }
  g->jt_f_max_N = 60.0;
  g->jt_mu_max_Nm = 6.0;
  /* Integral bounds: Ki,l 0.1 m s = 15 N and Ki,o 0.25 rad s = 2 Nm with Table 5.2. */
  g->task_i_pos_max_m_s = 0.1;
  g->task_i_ori_max_rad_s = 0.25;
  g->dls_mu0 = 0.02;
  g->dls_lambda_rel = 0.3;
  g->period_s = 0.002;
  g->orient_quat = false;
  g->orient_aa_soft = true;
  g->coriolis = true;
  g->friction_ff = false;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    g->fric_coulomb_Nm[j] = 0.0;
    g->fric_viscous_Nms_rad[j] = 0.0;
  }
  g->fric_eps_rad_s = 0.02;
}

void jc_task_pid_wrench(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                        const jc_reference *ref, jc_task_meas *meas, double f_N[3],
                        double mu_base_Nm[3]) {
  const jc_ctrl_gains *g = &c->gains;
  jc_ctrl_task_state *st = &c->state.task;
  jc_task_des des;
  jc_task_desired(m, ref, &des);
  jc_task_measure(m, s->q_rad, s->qd_rad_s, meas);

  double e_p[3], e_o[3], dw_b[3], dw_f[3], mu[3];
  for (unsigned i = 0; i < 3; ++i) e_p[i] = des.p_m[i] - meas->p_m[i];
  jc_task_pos_integral(g, e_p, st);
  jc_task_orient_error(m, g, meas->R, des.R, st, e_o);
  for (unsigned i = 0; i < 3; ++i) dw_b[i] = des.w_rad_s[i] - meas->w_rad_s[i];
  jc_t_RT_vec(meas->R, dw_b, dw_f);
  for (unsigned i = 0; i < 3; ++i) {
    f_N[i] = g->jt_kp_pos_N_m[i] * e_p[i] + g->jt_ki_pos_N_ms[i] * st->i_pos_m_s[i] +
             g->jt_kd_pos_Ns_m[i] * (des.v_m_s[i] - meas->v_m_s[i]);
    mu[i] = g->jt_kp_ori_Nm_rad[i] * e_o[i] + g->jt_ki_ori_Nm_rads[i] * st->i_ori_rad_s[i] +
            g->jt_kd_ori_Nms_rad[i] * dw_f[i];
  }
  bool sat = jc_task_sat3(f_N, g->jt_f_max_N);
  sat = jc_task_sat3(mu, g->jt_mu_max_Nm) || sat;
  if (sat) st->n_saturated++;
  jc_t_R_vec(meas->R, mu, mu_base_Nm);
}

static jc_ctrl_status jt_init(jc_controller *c) { return jc_task_check_gains(&c->gains); }

static jc_ctrl_status jt_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                              const jc_reference *ref, double tau_Nm[JC_NJ]) {
  const jc_ctrl_status in = jc_task_check_inputs(m, s, ref);
  if (in != JC_CTRL_OK) return in;
  jc_task_meas meas;
  double f[3], mu_b[3];
  jc_task_pid_wrench(c, m, s, ref, &meas, f, mu_b);
  const double wrench[6] = {f[0], f[1], f[2], mu_b[0], mu_b[1], mu_b[2]};
  double bias[JC_NJ];
  jc_task_bias(m, &c->gains, s->q_rad, s->qd_rad_s, bias);
  jc_t_matT_vec(meas.J, 6, 6, wrench, tau_Nm); /* J^T F, eq 4.3 */
  for (unsigned j = 0; j < JC_NJ; ++j) tau_Nm[j] += bias[j];
  c->state.task.n_steps++;
  return JC_CTRL_OK;
}

const jc_controller_ops jc_ctrl_ops_jt_pid = {"jt_pid", jt_init, jc_task_reset, jt_step};
