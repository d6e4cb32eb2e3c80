/* The final limit check: every torque command passes here before encoding. */
#include <string.h>

#include "jaco/core_math.h"
#include "jaco/safety.h"

static double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

static bool q_outside(const jc_limits_cfg *cfg, unsigned j, double q_rad) {
  return q_rad < cfg->q_min_rad[j] || q_rad > cfg->q_max_rad[j];
}

uint8_t jc_limits_position_outside(const jc_limits_cfg *cfg, const double q_rad[JC_NJ]) {
  uint8_t mask = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (q_outside(cfg, j, q_rad[j])) mask |= (uint8_t)(1u << j);
  return mask;
}

void jc_limits_default(jc_limits_cfg *cfg) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    bool big = JC_ARM_IS_BIG(j);
    cfg->tau_max_Nm[j] = JC_ARM_PEAK_TORQUE_NM(j);
    /* 0.5 Nm per 2 ms cycle = 250 Nm/s: a full peak swing of a big joint in
     * 0.12 s, fast enough for the sinusoid (its torques change by < 0.05 Nm a
     * cycle), slow enough that one bad cycle cannot kick the arm. */
    cfg->tau_rate_Nm_per_cycle[j] = big ? 0.5 : 0.25;
    cfg->qd_max_rad_s[j] = JC_ARM_NO_LOAD_SPEED_DPS(j) * JC_DEG2RAD;
    /* The actuators' own software range after start-up: +-27.7 turns
     * (Appendix E/F); they report unwrapped angles, never folded. */
    cfg->q_min_rad[j] = -174.0;  /* 27.7 turns = 174.05 rad, rounded in */
    cfg->q_max_rad[j] = 174.0;
    cfg->track_err_max_rad[j] = 0.35; /* 20 deg */
  }
  /* 50 mm and 20 deg (the joint check's angle): about ten and three times the
   * worst flange error of the task laws over the bus with friction
   * feed-forward (docs/controllers.md: < 5 mm, < 6 deg). */
  cfg->track_pos_err_max_m = 0.05;
  cfg->track_rot_err_max_rad = 0.35;
}

int jc_limits_validate(const jc_limits_cfg *cfg) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    double peak = JC_ARM_PEAK_TORQUE_NM(j);
    if (!jcu_is_finite(cfg->tau_max_Nm[j]) || cfg->tau_max_Nm[j] <= 0.0 || cfg->tau_max_Nm[j] > peak)
      return 1;
    if (!jcu_is_finite(cfg->tau_rate_Nm_per_cycle[j]) || cfg->tau_rate_Nm_per_cycle[j] <= 0.0)
      return 2;
    if (!jcu_is_finite(cfg->qd_max_rad_s[j]) || cfg->qd_max_rad_s[j] <= 0.0) return 3;
    if (!jcu_is_finite(cfg->q_min_rad[j]) || !jcu_is_finite(cfg->q_max_rad[j]) ||
        !(cfg->q_min_rad[j] < cfg->q_max_rad[j]))
      return 4;
    if (!jcu_is_finite(cfg->track_err_max_rad[j]) || cfg->track_err_max_rad[j] <= 0.0) return 5;
  }
  if (!jcu_is_finite(cfg->track_pos_err_max_m) || cfg->track_pos_err_max_m <= 0.0) return 6;
  if (!jcu_is_finite(cfg->track_rot_err_max_rad) || cfg->track_rot_err_max_rad <= 0.0) return 7;
  return 0;
}

static void set_fault(jc_limit_out *out, jc_reason r, unsigned j) {
  if (out->fault == JC_REASON_NONE) {
    out->fault = r;
    out->fault_joint = (uint8_t)j;
  }
}

void jc_limits_apply(const jc_limits_cfg *cfg, const double tau_in_Nm[JC_NJ],
                     const double tau_prev_Nm[JC_NJ], const double q_rad[JC_NJ],
                     const double qd_rad_s[JC_NJ], const double *q_ref_rad, bool check_state,
                     jc_limit_out *out) {
  jc_limits_apply_task(cfg, tau_in_Nm, tau_prev_Nm, q_rad, qd_rad_s, q_ref_rad, NULL, check_state, out);
}

void jc_limits_apply_task(const jc_limits_cfg *cfg, const double tau_in_Nm[JC_NJ],
                          const double tau_prev_Nm[JC_NJ], const double q_rad[JC_NJ],
                          const double qd_rad_s[JC_NJ], const double *q_ref_rad,
                          const jc_task_track *task, bool check_state, jc_limit_out *out) {
  out->flags = 0u;
  out->fault = JC_REASON_NONE;
  out->fault_joint = 0xFFu;

  /* Non-finite inputs are faults first: they outrank every other reason. */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!jcu_is_finite(tau_in_Nm[j])) {
      out->flags |= JC_LIM_TAU_NONFINITE;
      set_fault(out, JC_REASON_NONFINITE, j);
    }
    if (check_state && (!jcu_is_finite(q_rad[j]) || !jcu_is_finite(qd_rad_s[j]) ||
                        (q_ref_rad != NULL && !jcu_is_finite(q_ref_rad[j])))) {
      out->flags |= JC_LIM_STATE_NONFINITE;
      set_fault(out, JC_REASON_NONFINITE, j);
    }
  }
  bool task_ok = false;
  if (check_state && task != NULL) {
    const double *e = task->pos_err_m;
    task_ok = jcu_is_finite(e[0]) && jcu_is_finite(e[1]) && jcu_is_finite(e[2]) && jcu_is_finite(task->rot_err_rad);
    if (!task_ok) {
      out->flags |= JC_LIM_STATE_NONFINITE;
      set_fault(out, JC_REASON_NONFINITE, 0xFFu);
    }
  }

  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double tmax = cfg->tau_max_Nm[j];
    const double rate = cfg->tau_rate_Nm_per_cycle[j];
    /* The previous command is the anchor of the rate limit; bound it too so
     * the output is within the magnitude limit even if a caller got it wrong. */
    double prev = jcu_is_finite(tau_prev_Nm[j]) ? clamp(tau_prev_Nm[j], -tmax, tmax) : 0.0;
    double t = tau_in_Nm[j];
    if (!jcu_is_finite(t)) t = prev;
    if (t > tmax || t < -tmax) {
      out->flags |= JC_LIM_TAU_CLAMPED;
      t = clamp(t, -tmax, tmax);
    }
    if (t > prev + rate || t < prev - rate) {
      out->flags |= JC_LIM_RATE_CLAMPED;
      t = clamp(t, prev - rate, prev + rate);
    }
    out->tau_cmd_Nm[j] = clamp(t, -tmax, tmax);

    if (!check_state || !jcu_is_finite(q_rad[j]) || !jcu_is_finite(qd_rad_s[j])) continue;
    if (qd_rad_s[j] > cfg->qd_max_rad_s[j] || qd_rad_s[j] < -cfg->qd_max_rad_s[j]) {
      out->flags |= JC_LIM_VELOCITY;
      set_fault(out, JC_REASON_VELOCITY_LIMIT, j);
    }
    if (q_outside(cfg, j, q_rad[j])) {
      out->flags |= JC_LIM_POSITION;
      set_fault(out, JC_REASON_POSITION_LIMIT, j);
    }
    if (q_ref_rad != NULL && jcu_is_finite(q_ref_rad[j])) {
      double e = q_ref_rad[j] - q_rad[j];
      if (e > cfg->track_err_max_rad[j] || e < -cfg->track_err_max_rad[j]) {
        out->flags |= JC_LIM_TRACKING;
        set_fault(out, JC_REASON_TRACKING_LIMIT, j);
      }
    }
  }

  /* Flange pose tracking: after the per-joint reasons (a joint that is too
   * fast or outside its range names that joint). The position bound is on the
   * squared norm, so no square root is needed. */
  if (task_ok) {
    const double *e = task->pos_err_m;
    const double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double pmax = cfg->track_pos_err_max_m;
    const double rot = task->rot_err_rad;
    if (e2 > pmax * pmax || rot > cfg->track_rot_err_max_rad || rot < -cfg->track_rot_err_max_rad) {
      out->flags |= JC_LIM_TASK_TRACKING;
      set_fault(out, JC_REASON_TASK_TRACKING_LIMIT, 0xFFu);
    }
  }
}
