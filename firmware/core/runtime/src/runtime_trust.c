/* Trust in every reading: the checks a motion sample (0x15 / 0x02 / 0x11) passes before
 * the estimate adopts it, and the trust state of each joint (docs/firmware-core.md,
 * "Trust in every reading").
 *
 * The reference of every check is the anchor: the last adopted sample of the joint
 * (rt->est.act_pos_deg, anchor_vel_dps, q_sample_cycle; actuator frame). Raw framing has
 * no integrity check and an actuator may report what it does not do, so a reading is
 * believed only while it agrees with what the last believed one and physics allow:
 *   - position change vs the velocity words x the time between the samples (trapezoid),
 *     within pos_tol + accel_max dt^2 / 4 (the trapezoid's error for |qdd| <= accel_max)
 *     + the velocity word's lag x |dv| + the timing slack x |v|: else POSITION_JUMP;
 *   - velocity change within accel_max x dt + vel_tol: else VELOCITY_MISMATCH;
 *   - the residuals of adopted samples summed over a leaky window (a creep too slow for
 *     one sample): within window_tol + window_rel x the path: else POSITION_DRIFT, at once;
 *   - torque mode: the torque word within the band between the command and its slowest
 *     follower (torque_rate_Nm_s), torque_tol wide: else, torque_cycles in a row,
 *     TORQUE_MISMATCH.
 * A sample that fails the first two makes the joint SUSPECT (not adopted). It is trusted
 * again only by retrust_samples consecutive samples that chain to the anchor (the first
 * passes the checks against the anchor, each later one against the one before) with the
 * residual of the whole chain within what one link from the anchor allows; otherwise,
 * reject_cycles after the failed sample, the joint is REJECTED with that sample's reason.
 * REJECTED latches until the next jc_runtime_init: time passing never re-trusts. */
#include "runtime_internal.h"

/* One link: sample (p, v) at cycle c against the reference (p0, v0) at c0. Returns the
 * failed check (JC_REASON_NONE if none); *resid is the unexplained position change and
 * *bound its allowance. */
static jc_reason link_check(const jc_runtime *rt, double p0, double v0, uint64_t c0, double p, double v, uint64_t c,
                            double *resid, double *bound) {
  const jc_trust_cfg *t = &rt->cfg.trust;
  const double dt = (double)(c - c0) * (double)rt->cfg.period_ns * 1e-9;
  const double dv = jcu_abs(v - v0);
  *resid = p - p0 - 0.5 * (v0 + v) * dt;
  *bound = t->pos_tol_deg + 0.25 * t->accel_max_deg_s2 * dt * dt + t->vel_lag_s * dv +
           t->timing_slack_s * 0.5 * (jcu_abs(v0) + jcu_abs(v));
  if (dv > t->accel_max_deg_s2 * dt + t->vel_tol_deg_s) return JC_REASON_VELOCITY_MISMATCH;
  if (jcu_abs(*resid) > *bound) return JC_REASON_POSITION_JUMP;
  return JC_REASON_NONE;
}

static void reject(jc_runtime *rt, unsigned j, jc_reason why) {
  rt->est.trust[j] = JC_TRUST_REJECTED;
  jc_rt_fault(rt, why, (uint8_t)j);
}

/* Torque mode: the torque word against the band [follower, command] +- the tolerance.
 * The follower starts at the first measured torque (the switch is bumpless) and moves
 * toward the command at torque_rate_Nm_s: an actuator whose torque loop lags or
 * rate-limits stays inside the band; one whose torque word is stuck or offset leaves it
 * as soon as the command moves away by more than the tolerance. */
static void check_torque(jc_runtime *rt, unsigned j, double tau_meas_Nm, double dt_s) {
  jc_rt_estimate_data *e = &rt->est;
  const jc_trust_cfg *t = &rt->cfg.trust;
  if ((rt->seq.torque_mask & (1u << j)) == 0u) {
    e->tau_follow_valid[j] = false;
    e->torque_bad[j] = 0u;
    return;
  }
  const double cmd = rt->ctl.tau_cmd_Nm[j];
  if (!e->tau_follow_valid[j]) {
    e->tau_follow_Nm[j] = tau_meas_Nm;
    e->tau_follow_valid[j] = true;
  } else {
    const double step = t->torque_rate_Nm_s * dt_s;
    double d = cmd - e->tau_follow_Nm[j];
    if (d > step) d = step;
    if (d < -step) d = -step;
    e->tau_follow_Nm[j] += d;
  }
  const double tol = t->torque_tol_Nm + t->torque_tol_peak_frac * JC_ARM_PEAK_TORQUE_NM(j);
  const double f = e->tau_follow_Nm[j];
  const double lo = (f < cmd ? f : cmd) - tol, hi = (f > cmd ? f : cmd) + tol;
  if (tau_meas_Nm >= lo && tau_meas_Nm <= hi) {
    e->torque_bad[j] = 0u;
  } else if (++e->torque_bad[j] >= t->torque_cycles) {
    reject(rt, j, JC_REASON_TORQUE_MISMATCH);
  }
}

/* RUN with a joint trajectory: a position word that does not change by a single count
 * while the joint's reference moves frozen_ref_move_deg (trust.frozen_ref_move_deg). The
 * reference read here is the one the last command was computed for. */
static void check_frozen(jc_runtime *rt, unsigned j, float p_deg) {
  jc_rt_estimate_data *e = &rt->est;
  const double lim_deg = rt->cfg.trust.frozen_ref_move_deg;
  if (lim_deg <= 0.0 || rt->seq.phase != JC_PHASE_RUN || rt->ctl.ref.task_valid) {
    e->frozen_valid[j] = false;
    return;
  }
  const double ref = rt->ctl.ref.q_rad[j];
  if (!e->frozen_valid[j] || p_deg != e->frozen_pos_deg[j]) {
    e->frozen_valid[j] = true;
    e->frozen_pos_deg[j] = p_deg;
    e->frozen_ref_rad[j] = ref;
    return;
  }
  if (jcu_abs(ref - e->frozen_ref_rad[j]) > lim_deg * JC_DEG2RAD) reject(rt, j, JC_REASON_POSITION_FROZEN);
}

/* Adopted: the drift window and the torque band (a trusted joint only). Returns false
 * if either rejected the joint. */
static bool adopt_checks(jc_runtime *rt, unsigned j, const rs_motion_state_t *ms, double resid, double dt_s) {
  jc_rt_estimate_data *e = &rt->est;
  const jc_trust_cfg *t = &rt->cfg.trust;
  const double keep = 1.0 - 1.0 / (double)t->window_cycles;
  const double v = (double)ms->velocity_degps;
  e->drift_deg[j] = keep * e->drift_deg[j] + resid;
  e->drift_path_deg[j] = keep * e->drift_path_deg[j] + 0.5 * (jcu_abs(e->anchor_vel_dps[j]) + jcu_abs(v)) * dt_s;
  if (jcu_abs(e->drift_deg[j]) > t->window_tol_deg + t->window_rel * e->drift_path_deg[j]) {
    reject(rt, j, JC_REASON_POSITION_DRIFT);
    return false;
  }
  check_torque(rt, j, jc_joint_map_tau_meas_Nm(&rt->jmap, j, (double)ms->torque_Nm), dt_s);
  if (e->trust[j] == JC_TRUST_TRUSTED) check_frozen(rt, j, ms->position_deg);
  return e->trust[j] == JC_TRUST_TRUSTED;
}

bool jc_rt_trust_sample(jc_runtime *rt, unsigned j, const rs_motion_state_t *ms, bool *failed) {
  jc_rt_estimate_data *e = &rt->est;
  *failed = false;
  const uint64_t c = rt->seq.cycle;
  const double p = (double)ms->position_deg, v = (double)ms->velocity_degps;
  if (e->trust[j] == JC_TRUST_REJECTED) {
    *failed = true;
    return false;
  }
  if (e->q_sample_cycle[j] == 0u) {
    /* The first sample (discovery): nothing to compare with but the physical gate. */
    e->trust[j] = JC_TRUST_TRUSTED;
    e->drift_deg[j] = 0.0;
    e->drift_path_deg[j] = 0.0;
    return true;
  }
  const double pa = e->act_pos_deg[j], va = e->anchor_vel_dps[j];
  const uint64_t ca = e->q_sample_cycle[j];
  const double h_s = (double)rt->cfg.period_ns * 1e-9;
  double resid = 0.0, bound = 0.0;
  if (e->trust[j] == JC_TRUST_TRUSTED) {
    const jc_reason why = link_check(rt, pa, va, ca, p, v, c, &resid, &bound);
    if (why == JC_REASON_NONE) return adopt_checks(rt, j, ms, resid, (double)(c - ca) * h_s);
    *failed = true;
    e->trust[j] = JC_TRUST_SUSPECT;
    e->untrusted_cycle[j] = c;
    e->suspect_reason[j] = why;
    e->cand_count[j] = 0u;
    return false;
  }
  /* SUSPECT: extend the chain of consistent samples, or start it again from the anchor. */
  jc_reason why = JC_REASON_POSITION_JUMP;
  if (e->cand_count[j] > 0u) {
    why = link_check(rt, e->cand_pos_deg[j], e->cand_vel_dps[j], e->cand_cycle[j], p, v, c, &resid, &bound);
    if (why == JC_REASON_NONE) {
      e->cand_count[j]++;
      e->cand_resid_deg[j] += resid;
    }
  }
  if (why != JC_REASON_NONE) {
    e->cand_count[j] = 0u;
    if (link_check(rt, pa, va, ca, p, v, c, &resid, &bound) == JC_REASON_NONE) {
      e->cand_count[j] = 1u;
      e->cand_resid_deg[j] = resid;
      /* The whole chain must stay explained as well as this first link from the anchor. */
      e->cand_bound_deg[j] = bound;
    }
  }
  if (e->cand_count[j] == 0u) {
    *failed = true;
    return false;
  }
  e->cand_pos_deg[j] = p;
  e->cand_vel_dps[j] = v;
  e->cand_cycle[j] = c;
  if (e->cand_count[j] < rt->cfg.trust.retrust_samples || jcu_abs(e->cand_resid_deg[j]) > e->cand_bound_deg[j])
    return false;
  e->trust[j] = JC_TRUST_TRUSTED;
  e->cand_count[j] = 0u;
  /* The chain's residual belongs to the drift window like any adopted sample's. */
  return adopt_checks(rt, j, ms, e->cand_resid_deg[j], (double)(c - ca) * h_s);
}

void jc_rt_trust_tick(jc_runtime *rt) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (rt->est.trust[j] != JC_TRUST_SUSPECT) continue;
    if (rt->seq.cycle - rt->est.untrusted_cycle[j] >= rt->cfg.trust.reject_cycles)
      reject(rt, j, rt->est.suspect_reason[j]);
  }
}
