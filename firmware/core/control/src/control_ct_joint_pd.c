/* Joint-space computed torque PD (thesis eq 4.17-4.18, gains Table 5.3).
 *
 *   w   = qdd_d + Kp (q_d - q) + Kd (qd_d - qd)      (eq 4.18 plus feed-forward)
 *   tau = M(q) w + C(q, qd) qd + g(q)                (eq 4.17)
 *
 * One recursive Newton-Euler pass with qdd = w yields exactly M w + C qd + g,
 * so the law costs one RNEA (no explicit M, no matrix product). */
#include "control_internal.h"

void jc_ctrl_gains_default(jc_ctrl_gains *g) {
  static const double kp[JC_NJ] = {32.5, 40.5, 55.0, 65.0, 70.0, 850.0};
  static const double kd[JC_NJ] = {12.25, 15.25, 22.5, 28.5, 30.5, 150.0};
  memcpy(g->kp_1_s2, kp, sizeof(kp));
  memcpy(g->kd_1_s, kd, sizeof(kd));
  memset(g->armature_kgm2, 0, sizeof(g->armature_kgm2));
  jc_ctrl_gains_default_task(g); /* task-space controllers */
}

static jc_ctrl_status pd_init(jc_controller *c) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!jcu_is_finite(c->gains.kp_1_s2[j]) || c->gains.kp_1_s2[j] < 0.0 ||
        !jcu_is_finite(c->gains.kd_1_s[j]) || c->gains.kd_1_s[j] < 0.0)
      return JC_CTRL_ERR_GAINS;
    if (!jcu_is_finite(c->gains.armature_kgm2[j]) || c->gains.armature_kgm2[j] < 0.0 ||
        c->gains.armature_kgm2[j] > 10.0)
      return JC_CTRL_ERR_GAINS;
    if (!jcu_is_finite(c->gains.fric_coulomb_Nm[j]) || c->gains.fric_coulomb_Nm[j] < 0.0 ||
        !jcu_is_finite(c->gains.fric_viscous_Nms_rad[j]) || c->gains.fric_viscous_Nms_rad[j] < 0.0)
      return JC_CTRL_ERR_GAINS;
  }
  if (c->gains.friction_ff && !(c->gains.fric_eps_rad_s > 0.0 && jcu_is_finite(c->gains.fric_eps_rad_s)))
    return JC_CTRL_ERR_GAINS;
  return JC_CTRL_OK;
}

static void pd_reset(jc_controller *c, const jc_joint_state *s) {
  memcpy(c->state.hold.q_hold_rad, s->q_rad, sizeof(c->state.hold.q_hold_rad));
}

static jc_ctrl_status pd_law(const jc_controller *c, const jc_ctrl_model *m,
                             const jc_joint_state *s, const double q_d[JC_NJ],
                             const double qd_d[JC_NJ], const double qdd_d[JC_NJ],
                             double tau_Nm[JC_NJ]) {
  if (m == NULL || m->model == NULL || m->data == NULL) return JC_CTRL_ERR_NULL;
  if (!jcu_all_finite(s->q_rad, JC_NJ) || !jcu_all_finite(s->qd_rad_s, JC_NJ))
    return JC_CTRL_ERR_NONFINITE;
  double w[JC_NJ];
  for (unsigned j = 0; j < JC_NJ; ++j) {
    w[j] = qdd_d[j] + c->gains.kp_1_s2[j] * (q_d[j] - s->q_rad[j]) +
           c->gains.kd_1_s[j] * (qd_d[j] - s->qd_rad_s[j]);
  }
  jc_model_rnea(m->model, m->data, s->q_rad, s->qd_rad_s, w, tau_Nm);
  /* (M(q) + diag(J_a)) w: the rotor inertia the link model does not carry. */
  for (unsigned j = 0; j < JC_NJ; ++j) tau_Nm[j] += c->gains.armature_kgm2[j] * w[j];
  /* Optional friction feed-forward on the reference velocity (the model has no
   * friction; computed torque's stiffness M(q) Kp is tiny at the wrist, so
   * unmodelled Coulomb friction costs degrees there). The reference, not the
   * measured rate: no chatter at rest, where the PD holds against stiction. */
  if (c->gains.friction_ff) jc_ctrl_friction_ff(&c->gains, qd_d, tau_Nm);
  return JC_CTRL_OK;
}

static jc_ctrl_status pd_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                              const jc_reference *ref, double tau_Nm[JC_NJ]) {
  if (ref == NULL) return JC_CTRL_ERR_NULL;
  return pd_law(c, m, s, ref->q_rad, ref->qd_rad_s, ref->qdd_rad_s2, tau_Nm);
}

/* hold: the same law around the pose captured at reset; ref is ignored. */
static jc_ctrl_status hold_step(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                                const jc_reference *ref, double tau_Nm[JC_NJ]) {
  (void)ref;
  static const double zero[JC_NJ] = {0, 0, 0, 0, 0, 0};
  return pd_law(c, m, s, c->state.hold.q_hold_rad, zero, zero, tau_Nm);
}

const jc_controller_ops jc_ctrl_ops_ct_joint_pd = {"ct_joint_pd", pd_init, pd_reset, pd_step};
const jc_controller_ops jc_ctrl_ops_hold = {"hold", pd_init, pd_reset, hold_step};
