/* Controllers and trajectories by name: const tables, no globals. */
#include <string.h>

#include "control_internal.h"
#include "control_task_internal.h" /* task-space controllers and trajectories */

const char *jc_ctrl_status_name(jc_ctrl_status s) {
  switch (s) {
    case JC_CTRL_OK: return "OK";
    case JC_CTRL_ERR_NULL: return "ERR_NULL";
    case JC_CTRL_ERR_UNKNOWN: return "ERR_UNKNOWN";
    case JC_CTRL_ERR_GAINS: return "ERR_GAINS";
    case JC_CTRL_ERR_PARAMS: return "ERR_PARAMS";
    case JC_CTRL_ERR_NONFINITE: return "ERR_NONFINITE";
    case JC_CTRL_ERR_MODEL: return "ERR_MODEL";
  }
  return "?";
}

static const jc_controller_ops *const k_controllers[] = {
    &jc_ctrl_ops_ct_joint_pd,
    &jc_ctrl_ops_hold,
    /* ---- task-space controllers ---- */
    &jc_ctrl_ops_jt_pid,
    &jc_ctrl_ops_nullspace_pinv,
    &jc_ctrl_ops_nullspace_dyn,
    &jc_ctrl_ops_posture_ref,
};

static const jc_trajectory_ops *const k_trajectories[] = {
    &jc_traj_ops_hold,
    &jc_traj_ops_sinusoid,
    /* ---- task-space and quintic trajectories ---- */
    &jc_traj_ops_task_cubic,
    &jc_traj_ops_task_quintic,
    &jc_traj_ops_quintic,
};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* Bounded compare: names longer than JC_NAME_LEN never match. */
static bool name_eq(const char *a, const char *b) {
  return strncmp(a, b, JC_NAME_LEN) == 0;
}

size_t jc_controller_count(void) { return COUNT(k_controllers); }
const jc_controller_ops *jc_controller_at(size_t i) {
  return i < COUNT(k_controllers) ? k_controllers[i] : NULL;
}
const jc_controller_ops *jc_controller_find(const char *name) {
  if (name == NULL) return NULL;
  for (size_t i = 0; i < COUNT(k_controllers); ++i)
    if (name_eq(k_controllers[i]->name, name)) return k_controllers[i];
  return NULL;
}

size_t jc_trajectory_count(void) { return COUNT(k_trajectories); }
const jc_trajectory_ops *jc_trajectory_at(size_t i) {
  return i < COUNT(k_trajectories) ? k_trajectories[i] : NULL;
}
const jc_trajectory_ops *jc_trajectory_find(const char *name) {
  if (name == NULL) return NULL;
  for (size_t i = 0; i < COUNT(k_trajectories); ++i)
    if (name_eq(k_trajectories[i]->name, name)) return k_trajectories[i];
  return NULL;
}

jc_ctrl_status jc_controller_init(jc_controller *c, const char *name, const jc_ctrl_gains *gains) {
  if (c == NULL || gains == NULL) return JC_CTRL_ERR_NULL;
  memset(c, 0, sizeof(*c));
  c->ops = jc_controller_find(name);
  if (c->ops == NULL) return JC_CTRL_ERR_UNKNOWN;
  c->gains = *gains;
  return c->ops->init(c);
}

void jc_controller_reset(jc_controller *c, const jc_joint_state *s) { c->ops->reset(c, s); }

jc_ctrl_status jc_controller_step(jc_controller *c, const jc_ctrl_model *m,
                                  const jc_joint_state *s, const jc_reference *ref,
                                  double tau_Nm[JC_NJ]) {
  jc_ctrl_status st = c->ops->step(c, m, s, ref, tau_Nm);
  if (st == JC_CTRL_OK && !jcu_all_finite(tau_Nm, JC_NJ)) st = JC_CTRL_ERR_NONFINITE;
  if (st != JC_CTRL_OK) {
    for (unsigned j = 0; j < JC_NJ; ++j) tau_Nm[j] = jcu_nan();
  }
  return st;
}

jc_ctrl_status jc_trajectory_init(jc_trajectory *t, const char *name, const jc_traj_params *p) {
  if (t == NULL || p == NULL) return JC_CTRL_ERR_NULL;
  memset(t, 0, sizeof(*t));
  t->ops = jc_trajectory_find(name);
  if (t->ops == NULL) return JC_CTRL_ERR_UNKNOWN;
  t->params = *p;
  return t->ops->init(t);
}

void jc_trajectory_start(jc_trajectory *t, const jc_ctrl_model *m, const double q0_rad[JC_NJ]) {
  memcpy(t->q0_rad, q0_rad, sizeof(t->q0_rad));
  if (t->ops != NULL && t->ops->start != NULL) t->ops->start(t, m); /* plans from q0 */
}

void jc_trajectory_eval(const jc_trajectory *t, double t_s, jc_reference *ref) {
  t->ops->eval(t, t_s, ref);
}
