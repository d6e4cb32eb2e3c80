/* The controlled stop: its start, the brake and torque ramp (compute stage)
 * and the switch to position mode (write stage). */
#include <string.h>

#include "runtime_internal.h"

void jc_rt_begin_stop(jc_runtime *rt) {
  if (rt->seq.phase == JC_PHASE_STOP_RAMP || rt->seq.phase == JC_PHASE_STOP_SWITCH ||
      rt->seq.phase == JC_PHASE_RELEASED)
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
  /* The brake holds the pose the stop began at. */
  jc_controller_reset(&rt->stop.ctrl, &rt->est.state);
}

/* Stage 3 in STOP_RAMP: brake with the hold law, then ramp from it to g(q)
 * (see jc_config). If the state is not usable (NaN), ramp from the last
 * command instead. The ramp done and unclamped, the switch goes out next cycle. */
void jc_rt_stop(jc_runtime *rt, jc_rt_cycle_io *io) {
  double *tau_ctrl = io->tau_ctrl_Nm;
  jc_limit_out *lim = &io->lim;
  const double per = (double)rt->cfg.period_ns;
  double hold[JC_NJ];
  jc_ctrl_model cm = {&rt->model, &rt->mdata};
  jc_reference none;
  memset(&none, 0, sizeof(none)); /* the hold law ignores it */
  const bool hold_ok = jc_controller_step(&rt->stop.ctrl, &cm, &rt->est.state, &none, hold) == JC_CTRL_OK;
  if (!hold_ok) memcpy(hold, rt->stop.tau_from_Nm, sizeof(hold));
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((io->stale & (1u << j)) != 0u) hold[j] = rt->ctl.tau_cmd_Nm[j]; /* no fresh state: keep */
  if (rt->stop.braking) {
    bool at_rest = hold_ok;
    for (unsigned j = 0; j < JC_NJ; ++j) {
      const double v = rt->est.state.qd_rad_s[j];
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
  for (unsigned j = 0; j < JC_NJ; ++j) tau_ctrl[j] = (1.0 - s) * hold[j] + s * rt->est.g_last_Nm[j];
  jc_limits_apply(&rt->cfg.limits, tau_ctrl, rt->ctl.tau_cmd_Nm, rt->est.state.q_rad, rt->est.state.qd_rad_s, NULL,
                  false, lim);
  memcpy(rt->ctl.tau_cmd_Nm, lim->tau_cmd_Nm, sizeof(rt->ctl.tau_cmd_Nm));
  if (s >= 1.0 && (lim->flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u)
    rt->seq.phase = JC_PHASE_STOP_SWITCH;
}

/* 0x203(0) to every actuator that has not confirmed position mode yet. */
void jc_rt_stop_switch(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  const uint16_t expect = RS_CMD_SWITCH_CONTROL_MODE_REPLY;
  uint8_t refused = 0u;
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
    /* Keep every actuator fed (g(q), current position) until the next attempt:
     * a torque-mode actuator must not starve, and in lockstep only motion
     * commands advance the simulator that holds a late reply. */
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
