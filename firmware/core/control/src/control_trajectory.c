/* Trajectories: hold and the joint sinusoid of eq 5.3 (see jaco/control.h). */
#include "control_internal.h"

void jc_traj_params_default(jc_traj_params *p) {
  for (unsigned j = 0; j < JC_NJ; ++j) p->amplitude_rad[j] = 20.0 * JC_DEG2RAD;
  p->period_s = 8.0;
  p->phase_rad = -JC_PI / 2.0;
  jc_traj_params_default_task(p); /* task-space and quintic trajectories */
}

static jc_ctrl_status hold_init(jc_trajectory *t) {
  (void)t;
  return JC_CTRL_OK;
}

static void hold_eval(const jc_trajectory *t, double t_s, jc_reference *ref) {
  (void)t_s;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    ref->q_rad[j] = t->q0_rad[j];
    ref->qd_rad_s[j] = 0.0;
    ref->qdd_rad_s2[j] = 0.0;
  }
  ref->task_valid = false; /* joint reference only */
}

static jc_ctrl_status sin_init(jc_trajectory *t) {
  const jc_traj_params *p = &t->params;
  if (!jcu_is_finite(p->period_s) || p->period_s <= 0.0 || !jcu_is_finite(p->phase_rad))
    return JC_CTRL_ERR_PARAMS;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    /* |A| above 90 deg is no longer "around the start pose". */
    if (!jcu_is_finite(p->amplitude_rad[j]) || p->amplitude_rad[j] > JC_PI / 2.0 ||
        p->amplitude_rad[j] < -JC_PI / 2.0)
      return JC_CTRL_ERR_PARAMS;
  }
  return JC_CTRL_OK;
}

static void sin_eval(const jc_trajectory *t, double t_s, jc_reference *ref) {
  const jc_traj_params *p = &t->params;
  const double w = 2.0 * JC_PI / p->period_s;
  const double ph = w * t_s + p->phase_rad;
  const double s = jc_sin(ph), c = jc_cos(ph), s0 = jc_sin(p->phase_rad);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double a = p->amplitude_rad[j];
    ref->q_rad[j] = t->q0_rad[j] + a * (s - s0);
    ref->qd_rad_s[j] = a * w * c;
    ref->qdd_rad_s2[j] = -a * w * w * s;
  }
  ref->task_valid = false; /* joint reference only */
}

const jc_trajectory_ops jc_traj_ops_hold = {"hold", hold_init, hold_eval, NULL};
const jc_trajectory_ops jc_traj_ops_sinusoid = {"sinusoid", sin_init, sin_eval, NULL};
