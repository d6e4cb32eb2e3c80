/* Teleoperation: the hand's references (finger mode of Fig 6.4). */
#include "jaco/core_math.h"
#include "teleop_internal.h"

static double clamp_range(const jc_tp_cfg *c, double x, bool *at_end) {
  if (x >= c->finger_max_deg) {
    *at_end = true;
    return c->finger_max_deg;
  }
  if (x <= c->finger_min_deg) {
    *at_end = true;
    return c->finger_min_deg;
  }
  return x;
}

void jc_tp_set_finger_measured(jc_tp *tp, unsigned finger, double pos_deg) {
  if (tp == NULL || finger >= JC_TP_NFINGERS || (tp->finger_known & (1u << finger)) != 0u) return;
  if (!jcu_is_finite(pos_deg)) return; /* not a position: wait for the next report */
  bool at_end = false;
  tp->finger_ref_deg[finger] = clamp_range(&tp->cfg, pos_deg, &at_end);
  tp->finger_known = (uint8_t)(tp->finger_known | (1u << finger));
}

void jc_tp_fingers_advance(jc_tp *tp, double dt_s) {
  bool at_end = false;
  for (unsigned k = 0; k < JC_TP_NFINGERS; ++k) {
    if ((tp->finger_known & (1u << k)) == 0u) continue; /* no reference before a report */
    tp->finger_ref_deg[k] = clamp_range(&tp->cfg, tp->finger_ref_deg[k] + tp->finger_v_deg_s * dt_s, &at_end);
  }
  if (at_end) tp->flags |= JC_TP_F_FINGER_LIMIT;
}
