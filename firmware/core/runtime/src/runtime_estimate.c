/* The state estimate: replies -> joint state (DH) through the trust check
 * (runtime_trust.c), the communication checks and the bus events (0x30, unsolicited
 * 0x204, the 0x17 mode status). */
#include <string.h>

#include "runtime_internal.h"

bool jc_rt_plausible_bounds(unsigned j, const rs_motion_state_t *ms) {
  const double v_max_deg_s = 3.0 * JC_ARM_NO_LOAD_SPEED_DPS(j);  /* 3x the no-load speed */
  const double tau_max_Nm = 3.0 * JC_ARM_PEAK_TORQUE_NM(j);
  const double v = (double)ms->velocity_degps, t = (double)ms->torque_Nm;
  return !(v > v_max_deg_s || v < -v_max_deg_s || t > tau_max_Nm || t < -tau_max_Nm);
}

bool jc_rt_plausible(const jc_runtime *rt, unsigned j, const rs_motion_state_t *ms) {
  if (!jc_rt_plausible_bounds(j, ms)) return false;
  if (rt->est.have_state && rt->est.q_sample_cycle[j] != 0u) {
    /* Position step since the last sample at up to 3x the no-load speed, plus 1 deg. */
    const double v_max_deg_s = 3.0 * JC_ARM_NO_LOAD_SPEED_DPS(j);
    const double dt_s = (double)(rt->seq.cycle - rt->est.q_sample_cycle[j]) * (double)rt->cfg.period_ns * 1e-9;
    const double dp = (double)ms->position_deg - rt->est.act_pos_deg[j];
    const double dp_max = v_max_deg_s * dt_s + 1.0;
    if (dp > dp_max || dp < -dp_max) return false;
  }
  return true;
}

uint8_t jc_rt_update_state(jc_runtime *rt, uint8_t mask, uint16_t motion_cmd) {
  rt->est.implausible_mask = 0u;
  rt->est.unadopted_mask = 0u;
  rt->est.nonfinite_mask = 0u;
  uint8_t first_nonfinite = RT_NO_JOINT;
  /* The read-only monitor reports what the arm answers and never faults: it keeps the
   * plain plausibility check; the control runtime believes only what the trust check
   * adopts (runtime_trust.c). */
  const bool monitor = rt->mon.guard != NULL;
  const double h_s = (double)rt->cfg.period_ns * 1e-9;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((mask & (1u << j)) == 0u) continue;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, motion_cmd);
    rs_motion_state_t ms;
    if (m == NULL) continue;
    /* 0x02, 0x11 (read like 0x02, docs/protocol.md) and 0x15 share the motion layout. */
    rs_status_t st = motion_cmd == RS_CMD_SEND_ACTUALPOSITION     ? rs_dec_actual_position(m, &ms)
                     : motion_cmd == RS_CMD_SEND_POSITION_CURRENT ? rs_dec_position_current(m, &ms)
                                                                  : rs_dec_all_values_1(m, &ms);
    if (st != RS_OK) continue;
    /* NaN or inf anywhere in the motion words is a fault, not a value. The other joints
     * are still read (a stop after it needs their state), and the joint counts as one
     * that answers with readings the estimate does not adopt. */
    if (ms.nonfinite_mask != 0u) {
      if (first_nonfinite == RT_NO_JOINT) first_nonfinite = (uint8_t)j;
      rt->est.nonfinite_mask |= (uint8_t)(1u << j);
      rt->est.unadopted_mask |= (uint8_t)(1u << j);
      continue;
    }
    /* Physically impossible readings (raw framing has no integrity check: a
     * flipped bit in a float passes the decoder) are corrupt, not data: the
     * reply set counts as missing, so persistent nonsense still stops the arm. */
    if (monitor ? !jc_rt_plausible(rt, j, &ms) : !jc_rt_plausible_bounds(j, &ms)) {
      /* Counted as a missing reply; the joint's trust state does not change (the next
       * sample is checked against the same anchor over the longer gap). */
      jc_bm_reject_reply(&rt->bm, j);
      rt->est.implausible_mask |= (uint8_t)(1u << j);
      rt->est.unadopted_mask |= (uint8_t)(1u << j);
      continue;
    }
    /* Not adopted: the estimate keeps the last trusted state (the controller, the stop
     * and the torque command's position word read only that). */
    bool failed = false;
    if (!monitor && !jc_rt_trust_sample(rt, j, &ms, &failed)) {
      /* A failed sample counts like an implausible one did: corrupt and missing. */
      if (failed) jc_bm_reject_reply(&rt->bm, j);
      rt->est.unadopted_mask |= (uint8_t)(1u << j);
      continue;
    }
    const double q = jc_joint_map_q_rad(&rt->jmap, j, (double)ms.position_deg);
    double qd;
    if (rt->cfg.vel_source == JC_VEL_ACTUATOR) {
      qd = jc_joint_map_qd_rad_s(&rt->jmap, j, (double)ms.velocity_degps);
    } else if (!rt->est.have_state || rt->est.q_sample_cycle[j] == 0u) {
      qd = 0.0;
    } else {
      /* eq 3.15 over the cycles since this joint's last sample; eq 3.16 holds
       * the previous estimate when the position did not change. */
      const double dq = q - rt->est.q_prev_rad[j];
      const double h = h_s * (double)(rt->seq.cycle - rt->est.q_sample_cycle[j]);
      if ((dq < rt->cfg.fd_hold_eps_rad && dq > -rt->cfg.fd_hold_eps_rad) || h <= 0.0) {
        qd = rt->est.state.qd_rad_s[j];
      } else {
        qd = dq / h;
      }
    }
    rt->est.act_pos_deg[j] = (double)ms.position_deg;
    rt->est.anchor_vel_dps[j] = (double)ms.velocity_degps;
    rt->est.state.q_rad[j] = q;
    rt->est.state.qd_rad_s[j] = qd;
    rt->est.state.tau_meas_Nm[j] = jc_joint_map_tau_meas_Nm(&rt->jmap, j, (double)ms.torque_Nm);
    rt->est.q_prev_rad[j] = q;
    rt->est.q_sample_cycle[j] = rt->seq.cycle;
    /* Temperature whenever a 0x16 came with the set (plan 0x14: every cycle;
     * round robin: every 6th; bare 0x200: never, the cycle stays 0). */
    const rs_msg_t *m2 = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_ALL_VALUES_2);
    rs_all_values_2_t v2;
    if (m2 != NULL && rs_dec_all_values_2(m2, &v2) == RS_OK) {
      rt->est.temperature_degC[j] = v2.temperature_degC;
      rt->est.temperature_cycle[j] = rt->seq.cycle;
    }
    /* Optional mode status in 0x17 (see jc_config.mode_status_word_0x17). */
    const rs_msg_t *m3 = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_ALL_VALUES_3);
    uint32_t w = 0u;
    if (rt->cfg.mode_status_word_0x17 >= 0 && m3 != NULL && (rt->seq.torque_mask & (1u << j)) != 0u &&
        rs_msg_get_u32(m3, (unsigned)rt->cfg.mode_status_word_0x17, &w) == RS_OK &&
        (w & (1u << rt->cfg.mode_status_torque_bit)) == 0u)
      rt->est.status_position_mask |= (uint8_t)(1u << j);
  }
  if (!monitor) jc_rt_trust_tick(rt);
  if (mask == RT_ALL_JOINTS && first_nonfinite == RT_NO_JOINT) rt->est.have_state = true;
  return first_nonfinite;
}

void jc_rt_update_gravity(jc_runtime *rt) {
  if (!jcu_all_finite(rt->est.state.q_rad, JC_NJ)) return;
  double g[JC_NJ];
  const uint32_t sat0 = jc_model_saturations(&rt->mdata);
  jc_model_gravity(&rt->model, &rt->mdata, rt->est.state.q_rad, g);
  /* A saturated fixed-point g(q) is as unusable as a NaN one: keep the last good one. */
  if (jcu_all_finite(g, JC_NJ) && jc_model_saturations(&rt->mdata) == sat0)
    memcpy(rt->est.g_last_Nm, g, sizeof(g));
}

uint8_t jc_rt_first_joint(uint8_t mask) {
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((mask & (1u << j)) != 0u) return (uint8_t)j;
  return RT_NO_JOINT;
}

/* Windows in a row with differing copies from one address that make it an
 * ADDRESS_CONFLICT (never more than max_consecutive_misses, so it is named before
 * any COMM_LOSS). One such window is tolerated as noise: a reply of an older
 * request that slipped past the drain (tagging rule 3), a corrupt copy. Two
 * sources on one address differ every window (each carries its own sensor
 * noise), so 3 windows (6 ms) tell them apart from a one-off and still beat the
 * COMM_LOSS of the default 5. */
#define RT_CONFLICT_WINDOWS 3u

/* Two sources on one address, or a joint whose replies are stale: named before
 * the misses they cause reach COMM_LOSS (which would name the victim, or say
 * nothing of why). true if a fault fired. */
static bool check_reply_anomalies(jc_runtime *rt) {
  const uint32_t n_conf = rt->cfg.max_consecutive_misses < RT_CONFLICT_WINDOWS ? rt->cfg.max_consecutive_misses
                                                                               : RT_CONFLICT_WINDOWS;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const jc_act_counters *c = jc_bm_counters(&rt->bm, j);
    if (c->consecutive_conflicts < n_conf) continue;
    /* The silent joint: missing in every one of those windows without a conflict of
     * its own (the actuator that answers with j's address instead of its own). */
    uint8_t silent = RT_NO_JOINT;
    for (unsigned i = 0; i < JC_NJ && silent == RT_NO_JOINT; ++i) {
      const jc_act_counters *o = jc_bm_counters(&rt->bm, i);
      if (i != j && o->consecutive_conflicts == 0u && o->consecutive_missing >= c->consecutive_conflicts)
        silent = (uint8_t)i;
    }
    const bool first = rt->sv.state != JC_STATE_FAULT;
    jc_rt_fault(rt, JC_REASON_ADDRESS_CONFLICT, (uint8_t)j);
    /* FAULT -> FAULT keeps the first reason and logs the second entry: the log shows
     * both the doubled address and the joint that went silent. */
    if (first && silent != RT_NO_JOINT) jc_rt_goto(rt, JC_STATE_FAULT, JC_REASON_ADDRESS_CONFLICT_SILENT, silent);
    return true;
  }
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (jc_bm_counters(&rt->bm, j)->consecutive_stale >= rt->cfg.max_consecutive_misses) {
      jc_rt_fault(rt, JC_REASON_STALE_REPLY, (uint8_t)j);
      return true;
    }
  }
  return false;
}

/* The joints in errors whose error report may have ended torque mode or says their position
 * reading is wrong: velocity and position-limit errors (hostsim's actuator then holds in
 * position mode, as docs/hostsim.md models it), an absolute / relative position (encoder)
 * error, a command error (the inactivity watchdog), or a type this runtime does not know.
 * Temperature, current and torque errors derate an actuator that stays in torque mode: the
 * stop keeps ramping those joints to g(q). */
static uint8_t mode_unknown_errors(const jc_runtime *rt, uint8_t errors) {
  uint8_t m = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((errors & (1u << j)) == 0u) continue;
    const uint32_t t = rt->bm.error_type[j];
    if (t != RS_ERROR_TEMPERATURE_1 && t != RS_ERROR_TEMPERATURE_2 && t != RS_ERROR_CURRENT && t != RS_ERROR_TORQUE)
      m |= (uint8_t)(1u << j);
  }
  return m;
}

bool jc_rt_check_events(jc_runtime *rt) {
  bool fired = false;
  const uint8_t errors = jc_bm_error_mask(&rt->bm);
  if (errors != 0u) {
    jc_rt_fault(rt, JC_REASON_ACTUATOR_ERROR, jc_rt_first_joint(errors));
    fired = true;
  }
  if (check_reply_anomalies(rt)) fired = true;
  uint8_t fallback = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    /* A position-mode status in 0x17 says what an unsolicited 0x204 == 1 says,
     * and wins over a report of the same cycle. */
    uint32_t mode = RS_MODE_REPLY_POSITION;
    const bool reported = (rt->est.status_position_mask & (1u << j)) != 0u || jc_bm_mode_report(&rt->bm, j, &mode);
    if (!reported || (rt->seq.torque_mask & (1u << j)) == 0u || mode == RS_MODE_REPLY_TORQUE) continue;
    if (rt->seq.phase == JC_PHASE_STOP_SWITCH && mode == RS_MODE_REPLY_POSITION &&
        (rt->stop.pending_mask & (1u << j)) != 0u) {
      /* A late 0x204 == 1 during the switch: the confirmation we asked for. */
      rt->stop.pending_mask &= (uint8_t)~(1u << j);
      rt->seq.torque_mask &= (uint8_t)~(1u << j);
      continue;
    }
    fallback |= (uint8_t)(1u << j);
  }
  /* Their mode is no longer known: the stop sends them no position word (jc_rt_send_torque). */
  rt->seq.no_motion_mask |= (uint8_t)(mode_unknown_errors(rt, errors) | fallback);
  if (fallback != 0u) {
    jc_rt_fault(rt, JC_REASON_MODE_FALLBACK, jc_rt_first_joint(fallback));
    fired = true;
  }
  jc_bm_clear_events(&rt->bm);
  rt->est.status_position_mask = 0u;
  return fired;
}

/* Stage 1-2 of the cycle: the replies to the commands written one period ago
 * (deadline = write time + reply_timeout_ns), the state estimate, the
 * communication checks (events, N consecutive misses) and g(q). */
void jc_rt_estimate(jc_runtime *rt, jc_rt_cycle_io *io) {
  const bool had_exchange = jc_bm_window_open(&rt->bm);
  io->replied = 0u;
  io->stale = 0u;
  if (had_exchange) {
    jc_act_status st = JC_ACT_OK;
    io->replied = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + rt->cfg.reply_timeout_ns, &st);
    io->stale = (uint8_t)(~io->replied & RT_ALL_JOINTS);
    if (st == JC_ACT_ERR_IO) jc_rt_fault(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
    if (rt->cfg.fingers) jc_rt_fingers_collect(rt);
  }
  io->tc_ns = jc_rt_now_ns(rt);

  uint8_t bad = jc_rt_update_state(rt, io->replied, RS_CMD_SEND_ALL_VALUES_1);
  if (bad != RT_NO_JOINT) jc_rt_fault(rt, JC_REASON_NONFINITE, bad);
  if (had_exchange) {
    io->replied &= (uint8_t)~rt->est.unadopted_mask;
    io->stale |= rt->est.unadopted_mask;
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if ((io->replied & (1u << j)) != 0u) {
        rt->est.consecutive_bad[j] = 0u;
      } else {
        rt->est.consecutive_bad[j]++;
      }
    }
  }
  (void)jc_rt_check_events(rt);
  if (rt->seq.phase == JC_PHASE_RUN) {
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if (rt->est.consecutive_bad[j] >= rt->cfg.max_consecutive_misses) {
        jc_rt_fault(rt, JC_REASON_COMM_LOSS, (uint8_t)j);
        break;
      }
    }
  }
  jc_rt_update_gravity(rt);
}
