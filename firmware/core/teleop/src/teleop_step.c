/* Teleoperation: set-up, start and the per-cycle step (the order of jaco/teleop.h). */
#include <string.h>

#include "jaco/core_math.h"
#include "teleop_internal.h"

jc_ctrl_status jc_tp_init(jc_tp *tp, const jc_tp_cfg *cfg, const double q_min_rad[JC_NJ],
                          const double q_max_rad[JC_NJ]) {
  if (tp == NULL || cfg == NULL || q_min_rad == NULL || q_max_rad == NULL) return JC_CTRL_ERR_NULL;
  if (jc_tp_cfg_check(cfg) != JC_CTRL_OK) return JC_CTRL_ERR_PARAMS;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (!jcu_is_finite(q_min_rad[j]) || !jcu_is_finite(q_max_rad[j]) || !(q_min_rad[j] < q_max_rad[j]))
      return JC_CTRL_ERR_PARAMS;
  memset(tp, 0, sizeof(*tp));
  tp->cfg = *cfg;
  memcpy(tp->q_min_rad, q_min_rad, sizeof(tp->q_min_rad));
  memcpy(tp->q_max_rad, q_max_rad, sizeof(tp->q_max_rad));
  for (unsigned j = 0; j < JC_NJ; ++j)
    tp->qd_cap_rad_s[j] = cfg->joint_speed_frac * JC_ARM_NO_LOAD_SPEED_DPS(j) * JC_DEG2RAD;
  tp->quat[0] = 1.0;
  tp->mode = cfg->start_mode;
  tp->mode_before_fingers = cfg->start_mode;
  return JC_CTRL_OK;
}

jc_ctrl_status jc_tp_set_joint_speed_limits(jc_tp *tp, const double qd_max_rad_s[JC_NJ]) {
  if (tp == NULL || qd_max_rad_s == NULL) return JC_CTRL_ERR_NULL;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (!jcu_is_finite(qd_max_rad_s[j]) || !(qd_max_rad_s[j] > 0.0)) return JC_CTRL_ERR_PARAMS;
  for (unsigned j = 0; j < JC_NJ; ++j) tp->qd_cap_rad_s[j] = tp->cfg.joint_speed_frac * qd_max_rad_s[j];
  return JC_CTRL_OK;
}

void jc_tp_start(jc_tp *tp, const jc_ctrl_model *m, const double q0_rad[JC_NJ]) {
  if (tp == NULL) return;
  tp->started = false;
  if (m == NULL || m->model == NULL || m->data == NULL || q0_rad == NULL || !jcu_all_finite(q0_rad, JC_NJ))
    return;
  double T[16], R[9];
  jc_model_fk(m->model, m->data, q0_rad, T);
  for (unsigned r = 0; r < 3u; ++r) {
    tp->p_m[r] = T[4 * r + 3];
    for (unsigned c = 0; c < 3u; ++c) R[3 * r + c] = T[4 * r + c];
  }
  jc_tp_quat_from_R(R, tp->quat);
  memset(tp->v_m_s, 0, sizeof tp->v_m_s);
  memset(tp->w_rad_s, 0, sizeof tp->w_rad_s);
  memset(tp->a_m_s2, 0, sizeof tp->a_m_s2);
  memset(tp->wd_rad_s2, 0, sizeof tp->wd_rad_s2);
  memcpy(tp->q_ref_rad, q0_rad, sizeof(tp->q_ref_rad));
  memset(tp->qd_ref_rad_s, 0, sizeof tp->qd_ref_rad_s);
  memset(tp->qdd_ref_rad_s2, 0, sizeof tp->qdd_ref_rad_s2);
  memset(tp->twist_cmd, 0, sizeof tp->twist_cmd);
  tp->finger_v_deg_s = 0.0;
  tp->mode = tp->cfg.start_mode;
  tp->mode_before_fingers = tp->cfg.start_mode;
  tp->presses_valid = false; /* the next sample's counters are the baseline */
  tp->flags = 0u;
  tp->n_steps = tp->n_stale = tp->n_box = tp->n_margin = tp->n_transitions = tp->n_lag = tp->n_joint_speed = 0u;
  tp->started = jcu_all_finite(tp->p_m, 3u) && jcu_all_finite(tp->quat, 4u);
}

static void fill_reference(const jc_tp *tp, const jc_ctrl_model *m, jc_reference *ref) {
  memset(ref, 0, sizeof(*ref));
  if (!tp->started) {
    /* Never started (or from a pose that was not finite): nothing to track; NaN is
     * what the controllers and the limits refuse. */
    const double nan = jcu_nan();
    for (unsigned j = 0; j < JC_NJ; ++j) ref->q_rad[j] = ref->qd_rad_s[j] = ref->qdd_rad_s2[j] = nan;
    ref->x_m[0] = nan;
    return;
  }
  memcpy(ref->q_rad, tp->q_ref_rad, sizeof(ref->q_rad));
  memcpy(ref->qd_rad_s, tp->qd_ref_rad_s, sizeof(ref->qd_rad_s));
  memcpy(ref->qdd_rad_s2, tp->qdd_ref_rad_s2, sizeof(ref->qdd_rad_s2));
  ref->task_valid = true;
  memcpy(ref->x_m, tp->p_m, sizeof(ref->x_m));
  jc_tp_quat_to_R(tp->quat, ref->R_base_ee);
  if (m != NULL && m->data != NULL) jc_model_R_to_euler_xyz(m->data, ref->R_base_ee, ref->euler_xyz_rad);
  memcpy(ref->v_m_s, tp->v_m_s, sizeof(ref->v_m_s));
  memcpy(ref->w_rad_s, tp->w_rad_s, sizeof(ref->w_rad_s));
  memcpy(ref->a_m_s2, tp->a_m_s2, sizeof(ref->a_m_s2));
  memcpy(ref->wd_rad_s2, tp->wd_rad_s2, sizeof(ref->wd_rad_s2));
}

static void clamp_norm(double v[3], double max) {
  const double n = jcu_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n > max)
    for (unsigned i = 0; i < 3u; ++i) v[i] *= max / n;
}

void jc_tp_step(jc_tp *tp, const jc_ctrl_model *m, const jc_tp_input *in, int64_t now_ns, double dt_s,
                jc_reference *ref) {
  if (tp == NULL || ref == NULL) return;
  tp->flags = 0u;
  ++tp->n_steps;
  const bool model_ok = m != NULL && m->model != NULL && m->data != NULL;
  if (!tp->started || !model_ok || !(dt_s > 0.0 && dt_s <= 1.0)) {
    /* No period to integrate over: the reference stays where it is. */
    tp->flags |= JC_TP_F_STALE;
    ++tp->n_stale;
    fill_reference(tp, m, ref);
    return;
  }
  /* 1-2. Presses act whatever the axes' age: they are counted, never lost or repeated. */
  jc_tp_apply_presses(tp, in);
  double twist[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, finger_v = 0.0;
  /* The sample holds integers only; a non-finite twist could only come from the
   * configuration, which jc_tp_init checked, so finiteness is a last guard. */
  bool fresh = jc_tp_input_fresh(&tp->cfg, in, now_ns);
  if (fresh) {
    uint32_t f = jc_tp_scale(&tp->cfg, in->axis, twist);
    const double s = (double)in->axis[tp->cfg.finger_axis] * (double)tp->cfg.finger_sign;
    finger_v = jc_tp_axis_scale(&tp->cfg, s, tp->cfg.finger_v_max_deg_s, &f);
    fresh = jcu_all_finite(twist, 6u) && jcu_is_finite(finger_v);
    if (fresh) tp->flags |= f;
  }
  if (!fresh) {
    memset(twist, 0, sizeof twist);
    finger_v = 0.0;
    tp->flags |= JC_TP_F_STALE;
    ++tp->n_stale;
  }
  /* 3. The mode's mask. */
  const bool keep_v = tp->mode == JC_TP_MODE_FREE || tp->mode == JC_TP_MODE_TRANSLATION;
  const bool keep_w = tp->mode == JC_TP_MODE_FREE || tp->mode == JC_TP_MODE_ROTATION;
  for (unsigned i = 0; i < 6u; ++i) tp->twist_cmd[i] = (i < 3u ? keep_v : keep_w) ? twist[i] : 0.0;
  /* Eq 6.1 bounds each axis; a diagonal deflection would reach sqrt(3) v_Rm. The speed
   * limit Kinova suggests is the flange's speed, so the norm is held to it as well. */
  clamp_norm(tp->twist_cmd, tp->cfg.v_max_m_s);
  clamp_norm(tp->twist_cmd + 3, tp->cfg.w_max_rad_s);
  tp->finger_v_deg_s = tp->mode == JC_TP_MODE_FINGERS ? finger_v : 0.0;
  /* 4-7. */
  jc_tp_ref_advance(tp, m, tp->twist_cmd, dt_s);
  /* 8. */
  jc_tp_fingers_advance(tp, dt_s);
  fill_reference(tp, m, ref);
}
