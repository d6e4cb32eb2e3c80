/* Teleoperation: configuration defaults and checks, names. */
#include <string.h>

#include "jaco/core_math.h"
#include "jaco/teleop.h"

const char *jc_tp_mode_name(jc_tp_mode m) {
  switch (m) {
    case JC_TP_MODE_FREE: return "FREE";
    case JC_TP_MODE_TRANSLATION: return "TRANSLATION";
    case JC_TP_MODE_ROTATION: return "ROTATION";
    case JC_TP_MODE_FINGERS: return "FINGERS";
  }
  return "INVALID";
}

void jc_tp_cfg_default(jc_tp_cfg *c) {
  static const uint8_t map[JC_TP_NAXES] = {0u, 2u, 1u, 3u, 5u, 4u}; /* eq 6.2 */
  memset(c, 0, sizeof(*c));
  c->input_range = 350.0;
  c->v_max_m_s = 0.2;
  c->w_max_rad_s = 1.0;
  memcpy(c->map, map, sizeof(map));
  for (unsigned i = 0; i < JC_TP_NAXES; ++i) c->sign[i] = 1;
  c->dead_band = 0.05;
  /* What the actuators' torque loops can follow. At HOME a flange acceleration of 1 m/s^2
   * along base x asks joint 1 for ~6 rad/s^2, ~6 Nm with its rotor; an actuator whose
   * torque target slews at 20 Nm/s (hostsim's reading of the 0x212 rate limiter abr_jaco2
   * sends; the real rate is not public) needs 0.3 s for that, while the ramp to 0.1 m/s
   * lasts 0.1 s: the arm overshoots, and brakes too late at the end of a stroke. At
   * 0.25 m/s^2 (0.2 m/s in 0.8 s) and 1 rad/s^2 the torques move at a few Nm/s and the
   * flange tracks within a few mm (docs/teleop.md, "The limits"). */
  c->a_max_m_s2 = 0.25;
  c->alpha_max_rad_s2 = 1.0;
  /* A box in front of the base that holds HOME (FK 0.21, -0.26, 0.51) with room on every
   * side and keeps the flange above the table the base stands on. */
  c->box_min_m[0] = -0.6;
  c->box_min_m[1] = -0.7;
  c->box_min_m[2] = 0.05;
  c->box_max_m[0] = 0.6;
  c->box_max_m[1] = 0.7;
  c->box_max_m[2] = 0.9;
  c->joint_margin_rad = 5.0 * JC_DEG2RAD;
  c->joint_speed_frac = 0.5;
  c->clik_gain_1_s = 20.0;
  c->dls_lambda = 0.01;
  c->input_max_age_ns = 250000000; /* 250 ms */
  c->finger_axis = 4u;
  c->finger_sign = 1;
  c->finger_v_max_deg_s = 60.0;
  c->finger_min_deg = 0.0;
  c->finger_max_deg = 120.0;
  c->button_fingers = 0u;
  c->button_mode = 1u;
  c->start_mode = JC_TP_MODE_FREE;
}

static bool pos_finite(double x) { return jcu_is_finite(x) && x > 0.0; }

jc_ctrl_status jc_tp_cfg_check(const jc_tp_cfg *c) {
  if (c == NULL) return JC_CTRL_ERR_NULL;
  if (!pos_finite(c->input_range) || !pos_finite(c->v_max_m_s) || !pos_finite(c->w_max_rad_s) ||
      !pos_finite(c->a_max_m_s2) || !pos_finite(c->alpha_max_rad_s2) || !pos_finite(c->clik_gain_1_s))
    return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->dead_band) || c->dead_band < 0.0 || c->dead_band >= 1.0) return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->dls_lambda) || c->dls_lambda < 0.0) return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->joint_margin_rad) || c->joint_margin_rad < 0.0) return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->joint_speed_frac) || !(c->joint_speed_frac > 0.0) || c->joint_speed_frac > 1.0)
    return JC_CTRL_ERR_PARAMS;
  unsigned seen = 0u;
  for (unsigned i = 0; i < JC_TP_NAXES; ++i) {
    if (c->map[i] >= JC_TP_NAXES || (c->sign[i] != 1 && c->sign[i] != -1)) return JC_CTRL_ERR_PARAMS;
    seen |= 1u << c->map[i];
  }
  if (seen != (1u << JC_TP_NAXES) - 1u) return JC_CTRL_ERR_PARAMS; /* a permutation */
  for (unsigned i = 0; i < 3; ++i)
    if (!jcu_is_finite(c->box_min_m[i]) || !jcu_is_finite(c->box_max_m[i]) || !(c->box_min_m[i] < c->box_max_m[i]) ||
        c->box_min_m[i] < -1.0 || c->box_max_m[i] > 1.0)
      return JC_CTRL_ERR_PARAMS;
  if (c->input_max_age_ns <= 0) return JC_CTRL_ERR_PARAMS;
  if (c->finger_axis >= JC_TP_NAXES || (c->finger_sign != 1 && c->finger_sign != -1)) return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->finger_v_max_deg_s) || c->finger_v_max_deg_s < 0.0) return JC_CTRL_ERR_PARAMS;
  if (!jcu_is_finite(c->finger_min_deg) || !jcu_is_finite(c->finger_max_deg) ||
      !(c->finger_min_deg < c->finger_max_deg))
    return JC_CTRL_ERR_PARAMS;
  if (c->button_fingers >= 32u || c->button_mode >= 32u || c->button_fingers == c->button_mode)
    return JC_CTRL_ERR_PARAMS;
  if ((unsigned)c->start_mode > (unsigned)JC_TP_MODE_ROTATION) return JC_CTRL_ERR_PARAMS;
  return JC_CTRL_OK;
}
