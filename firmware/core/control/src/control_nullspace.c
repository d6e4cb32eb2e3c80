/* nullspace_pinv, nullspace_dyn: position as the primary task, orientation in its
 * null space (thesis section 4.1.3, eq 4.9-4.13, Fig 4.2, gains Table 5.2):
 *
 *   tau = J_v^T f_c + (I - J_v^T J#^T) J_w^T mu  + g(q) [+ C qd] [+ friction]  (eq 4.13)
 *   J#  = W^-1 J_v^T (J_v W^-1 J_v^T)^-1                                      (eq 4.11)
 *
 * f_c and mu are the PID wrench of jt_pid. W = I (eq 4.12, Moore-Penrose) for
 * nullspace_pinv, W = M(q) (dynamically consistent) for nullspace_dyn. The
 * projected torque tau_N satisfies J#^T tau_N = 0; with W = M this means
 * J_v M^-1 tau_N = 0: it causes no flange acceleration along the primary task.
 *
 * Near a position singularity J_v W^-1 J_v^T loses rank; the inverse is damped
 * (jc_task_dls_pinv): the projector then leaks a little of tau_0 into the primary
 * task instead of blowing up. The damping is zero away from singularities, so the
 * exact property holds there (tests/core/test_control_task.cpp). */
#include "control_task_internal.h"

static jc_ctrl_status ns_init(jc_controller *c) { return jc_task_check_gains(&c->gains); }

/* tau_N = (I - J_v^T J#^T) tau_0 for the base Jacobian J (6x6, rows v then w). */
static jc_ctrl_status project(const jc_ctrl_model *m, const jc_ctrl_gains *g,
                              const double q[JC_NJ], const double J[36], bool dyn,
                              const double tau0[JC_NJ], double tau_N[JC_NJ],
                              double *mu, bool *damped) {
  double Minv[36];
  if (dyn) {
    double M[36];
    jc_model_mass_matrix(m->model, m->data, q, M);
    /* W = M(q) + diag(armature): the inertia the joints really have. */
    for (unsigned j = 0; j < JC_NJ; ++j) M[7 * j] += g->armature_kgm2[j];
    if (!jc_task_spd_inverse6(M, Minv)) return JC_CTRL_ERR_MODEL;
  }
  double X[18]; /* J#, 6x3 */
  bool ok = false;
  *mu = jc_task_dls_pinv(J, dyn ? Minv : NULL, g, X, damped, &ok);
  if (!ok) return JC_CTRL_ERR_MODEL;
  double y[3], jvty[JC_NJ];
  jc_t_matT_vec(X, 6, 3, tau0, y);
  jc_t_matT_vec(J, 3, 6, y, jvty);
  for (unsigned j = 0; j < JC_NJ; ++j) tau_N[j] = tau0[j] - jvty[j];
  return JC_CTRL_OK;
}

jc_ctrl_status jc_ctrl_nullspace_project(const jc_ctrl_model *m, const jc_ctrl_gains *g,
                                         const double q_rad[JC_NJ], bool dyn,
                                         const double tau0_Nm[JC_NJ],
                                         double tau_N_Nm[JC_NJ], double *mu) {
  if (m == NULL || m->model == NULL || m->data == NULL || g == NULL || q_rad == NULL ||
      tau0_Nm == NULL || tau_N_Nm == NULL)
    return JC_CTRL_ERR_NULL;
  if (!jcu_all_finite(q_rad, JC_NJ) || !jcu_all_finite(tau0_Nm, JC_NJ))
    return JC_CTRL_ERR_NONFINITE;
  double J[36], mu_l = 0.0;
  bool damped = false;
  jc_model_jacobian(m->model, m->data, q_rad, JCM_FRAME_BASE, J);
  const jc_ctrl_status st = project(m, g, q_rad, J, dyn, tau0_Nm, tau_N_Nm, &mu_l, &damped);
  if (mu != NULL) *mu = mu_l;
  return st;
}

static jc_ctrl_status ns_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                              const jc_reference *ref, double tau_Nm[JC_NJ], bool dyn) {
  const jc_ctrl_status in = jc_task_check_inputs(m, s, ref);
  if (in != JC_CTRL_OK) return in;
  jc_ctrl_task_state *st = &c->state.task;
  jc_task_meas meas;
  double f[3], mu_b[3];
  jc_task_pid_wrench(c, m, s, ref, &meas, f, mu_b);

  /* tau_0 = J_w^T mu (eq 4.13), projected; primary J_v^T f_c. */
  double tau0[JC_NJ], tauN[JC_NJ], tp[JC_NJ];
  jc_t_matT_vec(meas.J + 18, 3, 6, mu_b, tau0);
  bool damped = false;
  const jc_ctrl_status ps = project(m, &c->gains, s->q_rad, meas.J, dyn, tau0, tauN, &st->dls_mu, &damped);
  if (ps != JC_CTRL_OK) return ps;
  if (damped) st->n_dls_active++;
  jc_t_matT_vec(meas.J, 3, 6, f, tp);
  double bias[JC_NJ];
  jc_task_bias(m, &c->gains, s->q_rad, s->qd_rad_s, bias);
  for (unsigned j = 0; j < JC_NJ; ++j) tau_Nm[j] = tp[j] + tauN[j] + bias[j];
  st->n_steps++;
  return JC_CTRL_OK;
}

static jc_ctrl_status pinv_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                                const jc_reference *ref, double tau_Nm[JC_NJ]) {
  return ns_step(c, m, s, ref, tau_Nm, false);
}
static jc_ctrl_status dyn_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                               const jc_reference *ref, double tau_Nm[JC_NJ]) {
  return ns_step(c, m, s, ref, tau_Nm, true);
}

const jc_controller_ops jc_ctrl_ops_nullspace_pinv = {"nullspace_pinv", ns_init, jc_task_reset, pinv_step};
const jc_controller_ops jc_ctrl_ops_nullspace_dyn = {"nullspace_dyn", ns_init, jc_task_reset, dyn_step};
