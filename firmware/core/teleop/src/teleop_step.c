/* Teleoperation: the per-cycle step (placeholder: the reference holds the start pose). */
#include <string.h>

#include "jaco/core_math.h"
#include "jaco/teleop.h"

jc_ctrl_status jc_tp_init(jc_tp *tp, const jc_tp_cfg *cfg, const double q_min_rad[JC_NJ],
                          const double q_max_rad[JC_NJ]) {
  if (tp == NULL || cfg == NULL || q_min_rad == NULL || q_max_rad == NULL) return JC_CTRL_ERR_NULL;
  if (jc_tp_cfg_check(cfg) != JC_CTRL_OK) return JC_CTRL_ERR_PARAMS;
  memset(tp, 0, sizeof(*tp));
  tp->cfg = *cfg;
  memcpy(tp->q_min_rad, q_min_rad, sizeof(tp->q_min_rad));
  memcpy(tp->q_max_rad, q_max_rad, sizeof(tp->q_max_rad));
  return JC_CTRL_OK;
}

void jc_tp_start(jc_tp *tp, const jc_ctrl_model *m, const double q0_rad[JC_NJ]) {
  double T[16];
  jc_model_fk(m->model, m->data, q0_rad, T);
  for (unsigned r = 0; r < 3; ++r) tp->p_m[r] = T[4 * r + 3];
  tp->quat[0] = 1.0;
  memcpy(tp->q_ref_rad, q0_rad, sizeof(tp->q_ref_rad));
  tp->mode = tp->cfg.start_mode;
  tp->started = true;
}

void jc_tp_set_finger_measured(jc_tp *tp, unsigned finger, double pos_deg) {
  if (tp == NULL || finger >= JC_TP_NFINGERS || (tp->finger_known & (1u << finger)) != 0u) return;
  tp->finger_ref_deg[finger] = pos_deg;
  tp->finger_known = (uint8_t)(tp->finger_known | (1u << finger));
}

uint32_t jc_tp_scale(const jc_tp_cfg *c, const int32_t axis[JC_TP_NAXES], double twist[6]) {
  (void)c;
  (void)axis;
  for (unsigned i = 0; i < 6; ++i) twist[i] = 0.0;
  return 0u;
}

jc_tp_mode jc_tp_fsm(jc_tp_mode mode, jc_tp_mode *before, unsigned button) {
  (void)before;
  (void)button;
  return mode;
}

void jc_tp_step(jc_tp *tp, const jc_ctrl_model *m, const jc_tp_input *in, int64_t now_ns, double dt_s,
                jc_reference *ref) {
  (void)m;
  (void)in;
  (void)now_ns;
  (void)dt_s;
  memset(ref, 0, sizeof(*ref));
  memcpy(ref->q_rad, tp->q_ref_rad, sizeof(ref->q_rad));
  ref->task_valid = true;
  memcpy(ref->x_m, tp->p_m, sizeof(ref->x_m));
  double T[16];
  jc_model_fk(m->model, m->data, tp->q_ref_rad, T);
  for (unsigned r = 0; r < 3; ++r)
    for (unsigned c = 0; c < 3; ++c) ref->R_base_ee[3 * r + c] = T[4 * r + c];
}
