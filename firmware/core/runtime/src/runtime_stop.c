/* The controlled stop: its start, the checks it runs every cycle, the brake and
 * torque ramp (compute stage) and the switch to position mode (write stage). */
#include <string.h>

#include "runtime_internal.h"

/* Periods a joint keeps moving after the stop's check trips (see jc_rt_stop_check). */
#define STOP_REACT_PERIODS 5.0
/* The slack of the stop's bound beyond the braking distance (2 deg). */
#define STOP_BOUND_SLACK_RAD (2.0 * JC_DEG2RAD)
/* How far past its soft limit (and past where the stop found it) a joint may go before
 * STOP_POSITION_LIMIT: the encoder's resolution and a settling brake, not a motion. */
#define STOP_LIMIT_SLACK_RAD (0.25 * JC_DEG2RAD)

void jc_rt_begin_stop(jc_runtime *rt) {
  if (jc_rt_in_stop(rt) || rt->seq.phase == JC_PHASE_RELEASED)
    return;
  if (rt->seq.torque_mask == 0u) {
    rt->seq.phase = JC_PHASE_RELEASED;
    return;
  }
  rt->seq.phase = JC_PHASE_STOP_RAMP;
  rt->stop.cycle0 = rt->seq.cycle;
  rt->stop.ramp_cycle0 = rt->seq.cycle;
  rt->stop.braking = rt->cfg.stop_brake_ns > 0;
  rt->stop.pending_mask = rt->seq.torque_mask;
  rt->stop.attempts = 0u;
  memcpy(rt->stop.tau_from_Nm, rt->ctl.tau_cmd_Nm, sizeof(rt->stop.tau_from_Nm));
  /* The brake holds the pose the stop began at. The estimate holds only trusted samples,
   * so q0 and qd0 are each joint's last trusted state (older for a joint not trusted now). */
  jc_controller_reset(&rt->stop.ctrl, &rt->est.state);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double qd0 = rt->est.state.qd_rad_s[j];
    const double v0 = jcu_is_finite(qd0) ? jcu_abs(qd0) : 0.0;
    const double qd_lim = rt->cfg.limits.qd_max_rad_s[j];
    rt->stop.q0_rad[j] = rt->est.state.q_rad[j];
    rt->stop.bound_rad[j] = v0 * v0 / (2.0 * rt->cfg.stop_brake_decel_rad_s2) + STOP_BOUND_SLACK_RAD;
    rt->stop.qd_max_rad_s[j] = v0 > qd_lim ? v0 : qd_lim;
    rt->stop.hold_q_rad[j] = rt->est.state.q_rad[j];
    rt->stop.hold_pos_deg[j] = rt->est.act_pos_deg[j];
  }
  rt->stop.held_mask = 0u;
  memset(rt->stop.untrusted_cycles, 0, sizeof(rt->stop.untrusted_cycles));
  rt->stop.tripped_mask = 0u;
  rt->stop.switch_now = false;
  rt->stop.check_reason = JC_REASON_NONE;
  rt->stop.check_joint = RT_NO_JOINT;
  rt->stop.check_failures = 0u;
}

/* A check failed on joint j: the joint is held for the rest of the stop and the switch
 * to position mode goes out next cycle (the actuator's own position loop then holds on its
 * own encoder, with the held position as its setpoint). The supervisor keeps the first
 * fault; a stop check that fails after another fault is still logged, as FAULT -> FAULT
 * with its own reason and joint (at most one entry per joint and stop). */
static void stop_check_failed(jc_runtime *rt, jc_reason reason, unsigned j) {
  rt->stop.tripped_mask |= (uint8_t)(1u << j);
  rt->stop.switch_now = true;
  rt->stop.check_failures++;
  if (rt->stop.check_reason == JC_REASON_NONE) {
    rt->stop.check_reason = reason;
    rt->stop.check_joint = (uint8_t)j;
  }
  if (rt->sv.state == JC_STATE_FAULT) {
    jc_rt_goto(rt, JC_STATE_FAULT, reason, (uint8_t)j);
  } else {
    jc_rt_fault(rt, reason, (uint8_t)j);
  }
}

void jc_rt_stop_check(jc_runtime *rt, const jc_rt_cycle_io *io) {
  uint8_t held = 0u;
  const uint8_t outside = jc_limits_position_outside(&rt->cfg.limits, rt->est.state.q_rad);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const uint8_t bit = (uint8_t)(1u << j);
    if ((rt->stop.tripped_mask & bit) != 0u) {
      held |= bit;
      continue;
    }
    if ((io->stale & bit) != 0u || rt->est.trust[j] != JC_TRUST_TRUSTED) {
      /* Held on g(q) with no reading to brake it: a joint still moving coasts. One that
       * answers with readings the estimate does not adopt hears us: after as many cycles
       * as stop the arm in RUN (max_consecutive_misses), the switch, so its own loop holds
       * on its own encoder. A silent one would not hear the switch either: its own
       * inactivity watchdog ends its torque mode while the others finish their stop. */
      held |= bit;
      const bool answers = rt->est.trust[j] != JC_TRUST_TRUSTED || ((rt->est.implausible_mask | rt->est.nonfinite_mask) & bit) != 0u;
      rt->stop.untrusted_cycles[j] = answers ? rt->stop.untrusted_cycles[j] + 1u : 0u;
      if (rt->stop.untrusted_cycles[j] >= rt->cfg.max_consecutive_misses && rt->seq.phase == JC_PHASE_STOP_RAMP)
        stop_check_failed(rt, JC_REASON_STOP_UNTRUSTED, j);
      continue;
    }
    rt->stop.untrusted_cycles[j] = 0u;
    const double q = rt->est.state.q_rad[j], qd = rt->est.state.qd_rad_s[j];
    if (!jcu_is_finite(q) || !jcu_is_finite(qd)) { /* NONFINITE faults in the estimate */
      held |= bit;
      continue;
    }
    const double dq = q - rt->stop.q0_rad[j];
    const double q_lo = rt->cfg.limits.q_min_rad[j] < rt->stop.q0_rad[j] ? rt->cfg.limits.q_min_rad[j]
                                                                          : rt->stop.q0_rad[j];
    const double q_hi = rt->cfg.limits.q_max_rad[j] > rt->stop.q0_rad[j] ? rt->cfg.limits.q_max_rad[j]
                                                                          : rt->stop.q0_rad[j];
    /* Where the joint gets to before a switch sent on this verdict holds it: moving away
     * from q0 at qd, it covers qd x STOP_REACT_PERIODS more (the 0x203(0) goes out next
     * cycle, then the actuator's own position loop stops it; hostsim's within about three
     * periods at the wrist's speeds). The check trips on that, so the bound still holds. */
    double reach = jcu_abs(dq);
    if (dq * qd > 0.0) reach += jcu_abs(qd) * STOP_REACT_PERIODS * (double)rt->cfg.period_ns * 1e-9;
    jc_reason r = JC_REASON_NONE;
    if (qd > rt->stop.qd_max_rad_s[j] || qd < -rt->stop.qd_max_rad_s[j]) {
      r = JC_REASON_STOP_VELOCITY;
    } else if (reach > rt->stop.bound_rad[j]) {
      r = JC_REASON_STOP_OVERRUN;
    } else if ((outside & bit) != 0u && (q > q_hi + STOP_LIMIT_SLACK_RAD || q < q_lo - STOP_LIMIT_SLACK_RAD)) {
      r = JC_REASON_STOP_POSITION_LIMIT;
    }
    if (r != JC_REASON_NONE) {
      /* Whether the joint really moved or the reading lies, it is not followed: it holds. */
      stop_check_failed(rt, r, j);
      held |= bit;
      continue;
    }
    rt->stop.hold_q_rad[j] = q;
    rt->stop.hold_pos_deg[j] = rt->est.act_pos_deg[j];
  }
  rt->stop.held_mask = held;
}

/* Stage 3 in STOP_RAMP: brake with the hold law, then ramp from it to g(q)
 * (see jc_config), on the state the stop trusts: a held joint enters at its hold
 * position at rest and gets g(q) of that state (no PD on a stale position, no
 * damping on a stale velocity). If the state is not usable (NaN), ramp from the
 * last command instead. The ramp done and unclamped, or a check failed, the
 * switch goes out next cycle. */
void jc_rt_stop(jc_runtime *rt, jc_rt_cycle_io *io) {
  double *tau_ctrl = io->tau_ctrl_Nm;
  jc_limit_out *lim = &io->lim;
  const double per = (double)rt->cfg.period_ns;
  jc_rt_stop_check(rt, io);
  const uint8_t held = rt->stop.held_mask;
  jc_joint_state st = rt->est.state;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((held & (1u << j)) != 0u) {
      st.q_rad[j] = rt->stop.hold_q_rad[j];
      st.qd_rad_s[j] = 0.0;
    }
  double g[JC_NJ];
  /* A saturated fixed-point result is treated as a non-finite one: the last good g(q),
   * the torque the stop began with for the brake. */
  uint32_t sat0 = jc_model_saturations(&rt->mdata);
  jc_model_gravity(&rt->model, &rt->mdata, st.q_rad, g);
  if (!jcu_all_finite(g, JC_NJ) || jc_model_saturations(&rt->mdata) != sat0)
    memcpy(g, rt->est.g_last_Nm, sizeof(g));
  double hold[JC_NJ];
  jc_ctrl_model cm = {&rt->model, &rt->mdata};
  jc_reference none;
  memset(&none, 0, sizeof(none)); /* the hold law ignores it */
  sat0 = jc_model_saturations(&rt->mdata);
  const bool hold_ok = jc_controller_step(&rt->stop.ctrl, &cm, &st, &none, hold) == JC_CTRL_OK &&
                       jc_model_saturations(&rt->mdata) == sat0;
  if (!hold_ok) memcpy(hold, rt->stop.tau_from_Nm, sizeof(hold));
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((held & (1u << j)) != 0u) hold[j] = g[j];
  if (rt->stop.braking) {
    bool at_rest = hold_ok;
    for (unsigned j = 0; j < JC_NJ; ++j) {
      const double v = st.qd_rad_s[j];
      if (v > rt->cfg.stop_rest_rad_s || v < -rt->cfg.stop_rest_rad_s) at_rest = false;
    }
    if (at_rest || (double)(rt->seq.cycle - rt->stop.cycle0) * per >= (double)rt->cfg.stop_brake_ns) {
      rt->stop.braking = false;
      rt->stop.ramp_cycle0 = rt->seq.cycle;
    }
  }
  const double ramp = (double)rt->cfg.stop_ramp_ns;
  double s = rt->stop.braking ? 0.0
             : (ramp > 0.0 ? (double)(rt->seq.cycle - rt->stop.ramp_cycle0) * per / ramp : 1.0);
  if (s > 1.0) s = 1.0;
  for (unsigned j = 0; j < JC_NJ; ++j) tau_ctrl[j] = (1.0 - s) * hold[j] + s * g[j];
  jc_limits_apply(&rt->cfg.limits, tau_ctrl, rt->ctl.tau_cmd_Nm, st.q_rad, st.qd_rad_s, NULL, false, lim);
  memcpy(rt->ctl.tau_cmd_Nm, lim->tau_cmd_Nm, sizeof(rt->ctl.tau_cmd_Nm));
  if (rt->stop.switch_now ||
      (s >= 1.0 && (lim->flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u))
    rt->seq.phase = JC_PHASE_STOP_SWITCH;
}

/* 0x203(0) to every actuator that has not confirmed position mode yet. */
void jc_rt_stop_switch(jc_runtime *rt, const jc_rt_cycle_io *io) {
  rs_msg_t msgs[JC_NJ];
  const uint16_t expect = RS_CMD_SWITCH_CONTROL_MODE_REPLY;
  uint8_t refused = 0u;
  /* The checks go on (a failure is logged; the switch is under way): they keep the
   * hold positions, the position words of the feed below, on trusted samples. */
  jc_rt_stop_check(rt, io);
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (rs_enc_switch_mode_request(&msgs[j], (uint8_t)(RS_ADDR_JOINT_FIRST + j), RS_CTRL_MODE_POSITION) != RS_OK)
      refused |= (uint8_t)(1u << j);
  rt->stop.attempts++;
  /* A request rs485_proto refuses is a fault (the stop goes on for the others:
   * that actuator's own watchdog is what leaves torque mode then). */
  refused &= rt->stop.pending_mask;
  if (refused != 0u) jc_rt_fault(rt, JC_REASON_ENCODE, jc_rt_first_joint(refused));
  const jc_act_status xs = jc_bm_exchange(&rt->bm, msgs, (uint8_t)(rt->stop.pending_mask & ~refused), &expect, 1u);
  if (xs == JC_ACT_OK) {
    jc_act_status st = JC_ACT_OK;
    uint8_t done = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + rt->cfg.startup_timeout_ns, &st);
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if ((done & (1u << j)) == 0u) continue;
      rs_switch_mode_reply_t r;
      const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
      if (m != NULL && rs_dec_switch_mode_reply(m, &r) == RS_OK && r.value_raw == RS_MODE_REPLY_POSITION) {
        rt->stop.pending_mask &= (uint8_t)~(1u << j);
        rt->seq.torque_mask &= (uint8_t)~(1u << j);
      }
    }
  } else if (xs == JC_ACT_ERR_ENCODE) {
    jc_rt_fault(rt, JC_REASON_ENCODE, RT_NO_JOINT);
  } else {
    jc_bm_count_io_error(&rt->bm);
  }
  (void)jc_rt_check_events(rt);
  if (rt->stop.pending_mask != 0u && rt->stop.attempts < rt->cfg.stop_switch_attempts) {
    /* Keep every actuator fed (g(q), the held positions: a setpoint to those already in
     * position mode) until the next attempt: a torque-mode actuator must not starve, and
     * in lockstep only motion commands advance the simulator that holds a late reply. */
    const jc_act_status fs = jc_rt_send_torque(rt, rt->ctl.tau_cmd_Nm);
    if (fs == JC_ACT_ERR_ENCODE) {
      jc_rt_fault(rt, JC_REASON_ENCODE, RT_NO_JOINT);
    } else if (fs != JC_ACT_OK) {
      jc_bm_count_io_error(&rt->bm);
    }
    return;
  }
  if (rt->stop.pending_mask == 0u) {
    if (rt->sv.state == JC_STATE_STOPPING) {
      jc_rt_goto(rt, JC_STATE_SAFE, JC_REASON_STOP_DONE, RT_NO_JOINT);
    } else {
      jc_rt_goto(rt, JC_STATE_FAULT, JC_REASON_STOP_DONE, RT_NO_JOINT);
    }
    rt->seq.phase = JC_PHASE_RELEASED;
  } else if (rt->stop.attempts >= rt->cfg.stop_switch_attempts) {
    /* Not confirmed: the actuator's own inactivity watchdog (200 ms without a
     * command) is what returns it to position mode now; say so in the log. */
    jc_rt_goto(rt, JC_STATE_FAULT, JC_REASON_STOP_INCOMPLETE, jc_rt_first_joint(rt->stop.pending_mask));
    rt->seq.phase = JC_PHASE_RELEASED;
  }
}
