/* The control cycle: the stages in order (estimate, run or stop, write) and
 * the record; the supervisor transitions every stage uses. */
#include <string.h>

#include "runtime_internal.h"

void jc_rt_goto(jc_runtime *rt, jc_state to, jc_reason reason, uint8_t joint) {
  (void)jc_supervisor_goto(&rt->sv, to, reason, joint, rt->seq.cycle);
}

void jc_rt_fault(jc_runtime *rt, jc_reason reason, uint8_t joint) {
  /* The first fault is logged and latched; later ones only show in the
   * counters (an actuator repeating 0x30 every cycle must not flood the log). */
  if (rt->sv.state != JC_STATE_FAULT) jc_rt_goto(rt, JC_STATE_FAULT, reason, joint);
  jc_rt_begin_stop(rt);
}

jc_reason jc_rt_send_fault(jc_act_status st) {
  return st == JC_ACT_ERR_ENCODE ? JC_REASON_ENCODE : JC_REASON_BUS_IO;
}

/* The torque command of the plan (jc_config.plan_command and plan_round_robin):
 * 0x200 with one reply, 0x14 with replies_per_cmd, or 0x200 with one joint a
 * cycle on 0x14 and its full reply set. word1_raw (NULL: zeros) goes into word 1
 * of 0x200 only (0x14's word 1 may carry the reply flag). */
jc_act_status jc_rt_encode_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ], const uint32_t *word1_raw,
                                  rs_msg_t msgs[JC_NJ], uint16_t expect[JC_NJ][JC_ACT_MAX_REPLIES],
                                  uint8_t n_expect[JC_NJ]) {
  static const uint16_t k_all[JC_ACT_MAX_REPLIES] = {RS_CMD_SEND_ALL_VALUES_1, RS_CMD_SEND_ALL_VALUES_2,
                                                     RS_CMD_SEND_ALL_VALUES_3};
  const jc_config *c = &rt->cfg;
  const bool plan_0x200 = c->plan_command == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
  const unsigned rr = plan_0x200 && c->plan_round_robin ? rt->seq.rr_joint : JC_NJ;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const bool send_0x14 = !plan_0x200 || j == rr;
    rs_pos_torque_cmd_t v;
    memset(&v, 0, sizeof(v));
    v.position_deg = (float)jc_rt_position_word_deg(rt, j);
    v.torque_Nm = (float)jc_joint_map_tau_cmd_actuator_Nm(&rt->jmap, j, tau_dh_Nm[j]);
    if (plan_0x200) {
      v.torque_kp = c->torque_kp_0x200[j];
      v.control_mode = c->control_mode_0x200[j];
      v.damping = c->damping_0x200[j];
    } else {
      v.torque_kp = c->torque_kp;
      v.control_mode = c->control_mode;
      v.damping = c->damping;
    }
    v.extended_reply = c->replies_per_cmd == 3u;
    v.word1_raw = word1_raw != NULL ? word1_raw[j] : 0u;
    const uint16_t cmd = send_0x14 ? RS_CMD_GET_POSITION_COMMAND_ALL_VALUES : RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
    if (rs_enc_pos_torque_cmd(&msgs[j], cmd, (uint8_t)(RS_ADDR_JOINT_FIRST + j), &v, &c->codec) != RS_OK)
      return JC_ACT_ERR_ENCODE;
    n_expect[j] = send_0x14 ? c->replies_per_cmd : 1u;
    memcpy(expect[j], k_all, sizeof(k_all));
  }
  if (rr < JC_NJ) rt->seq.rr_joint = (uint8_t)((rr + 1u) % JC_NJ);
  return JC_ACT_OK;
}

jc_act_status jc_rt_send_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ]) {
  rs_msg_t msgs[JC_NJ];
  uint16_t expect[JC_NJ][JC_ACT_MAX_REPLIES];
  uint8_t n_expect[JC_NJ];
  const jc_act_status es = jc_rt_encode_torque(rt, tau_dh_Nm, NULL, msgs, expect, n_expect);
  if (es != JC_ACT_OK) return es;
  /* In the stop, no torque command goes to a joint whose mode is not known: an actuator
   * that reported a fall back or sent an error report may hold by itself in position mode,
   * where the command's position word is a setpoint, and the reading behind it may be what
   * went wrong (an encoder stuck "at rest" that every check believed). It gets 0x203(0)
   * only; if it is still in torque mode, its own inactivity watchdog ends that. The joints
   * that confirmed 0x203(0) are still fed between attempts, with their held, trusted
   * positions (in lockstep the feed is what advances the simulator holding a late reply). */
  uint8_t send = RT_ALL_JOINTS;
  if (jc_rt_in_stop(rt))
    send = (uint8_t)(RT_ALL_JOINTS & ~rt->seq.no_motion_mask);
  /* The fingers ride in RUN only: the stop commands the arm and nothing else. */
  if (rt->cfg.fingers && rt->seq.phase == JC_PHASE_RUN) jc_rt_fingers_queue(rt);
  return jc_bm_exchange_each(&rt->bm, msgs, send, (const uint16_t(*)[JC_ACT_MAX_REPLIES])expect, n_expect);
}

void jc_rt_fill_record(jc_runtime *rt, jc_cycle_record *r, int64_t t0, int64_t compute_ns,
                        uint8_t replied, uint8_t stale, const double *tau_ctrl, uint32_t flags) {
  memset(r, 0, sizeof(*r));
  r->cycle = rt->seq.cycle;
  r->t_ns = t0;
  r->period_ns = rt->record.last_cycle_ns != 0 ? t0 - rt->record.last_cycle_ns : 0;
  r->compute_ns = compute_ns;
  memcpy(r->q_rad, rt->est.state.q_rad, sizeof(r->q_rad));
  memcpy(r->qd_rad_s, rt->est.state.qd_rad_s, sizeof(r->qd_rad_s));
  memcpy(r->tau_meas_Nm, rt->est.state.tau_meas_Nm, sizeof(r->tau_meas_Nm));
  memcpy(r->q_ref_rad, rt->ctl.ref.q_rad, sizeof(r->q_ref_rad));
  memcpy(r->qd_ref_rad_s, rt->ctl.ref.qd_rad_s, sizeof(r->qd_ref_rad_s));
  memcpy(r->tau_cmd_Nm, rt->ctl.tau_cmd_Nm, sizeof(r->tau_cmd_Nm));
  r->op_state = rt->record.op_state;
  r->op_flags = rt->record.op_flags;
  r->op_reason = rt->record.op_reason;
  memcpy(r->tau_ctrl_Nm, tau_ctrl, sizeof(r->tau_ctrl_Nm));
  r->state = (uint8_t)rt->sv.state;
  r->fault = (uint8_t)rt->sv.fault;
  r->replied_mask = replied;
  r->stale_mask = stale;
  r->limit_flags = flags;
  if (rt->ctl.task_track_valid) {
    memcpy(r->task_pos_err_m, rt->ctl.task_track.pos_err_m, sizeof(r->task_pos_err_m));
    r->task_rot_err_rad = rt->ctl.task_track.rot_err_rad;
    r->task_valid = 1u;
  }
  if (rt->ctl.teleop_on && rt->seq.phase == JC_PHASE_RUN) {
    const jc_tp *tp = &rt->ctl.tp;
    r->tp_active = 1u;
    r->tp_mode = (uint8_t)tp->mode;
    r->tp_flags = (uint16_t)tp->flags;
    for (unsigned i = 0; i < 3u; ++i) {
      r->tp_x_m[i] = (float)tp->p_m[i];
      r->tp_v_m_s[i] = (float)tp->v_m_s[i];
      r->tp_w_rad_s[i] = (float)tp->w_rad_s[i];
    }
    for (unsigned i = 0; i < 4u; ++i) r->tp_quat[i] = (float)tp->quat[i];
  }
  if (rt->cfg.fingers) {
    r->finger_mask = (uint8_t)(rt->fing.replied_mask | (rt->fing.lost_mask << 4));
    for (unsigned k = 0; k < JC_TP_NFINGERS; ++k) {
      r->finger_pos_deg[k] = (float)rt->fing.pos_deg[k];
      r->finger_cmd_deg[k] = (float)rt->fing.cmd_deg[k];
    }
  }
  for (unsigned j = 0; j < JC_NJ; ++j) {
    r->temperature_degC[j] = rt->est.temperature_degC[j];
    r->temperature_cycle[j] = rt->est.temperature_cycle[j];
  }
  jc_bm_totals(&rt->bm, &r->missing_total, &r->late_total, &r->corrupt_total, &r->error_total);
  jc_bm_anomaly_totals(&rt->bm, &r->duplicate_total, &r->conflict_total, &r->stale_total);
  rt->record.last_cycle_ns = t0;
}

/* Outside RUN the reference is the measured state at rest (what the records show). */
static void hold_reference(jc_runtime *rt) {
  memcpy(rt->ctl.ref.q_rad, rt->est.state.q_rad, sizeof(rt->ctl.ref.q_rad));
  memset(rt->ctl.ref.qd_rad_s, 0, sizeof(rt->ctl.ref.qd_rad_s));
  memset(rt->ctl.ref.qdd_rad_s2, 0, sizeof(rt->ctl.ref.qdd_rad_s2));
}

jc_step jc_runtime_cycle(jc_runtime *rt, jc_cycle_record *rec) {
  if (rt == NULL) return JC_STEP_DONE;
  if (rt->seq.phase == JC_PHASE_RELEASED) {
    if (rec != NULL) *rec = rt->record.last;
    return JC_STEP_DONE;
  }
  /* Before torque mode, cycle() has nothing to do (start-up steps drive the bus). */
  if (rt->seq.phase != JC_PHASE_RUN && !jc_rt_in_stop(rt))
    return JC_STEP_BUSY;

  rt->seq.cycle++;
  rt->ctl.task_track_valid = false;
  jc_rt_cycle_io io;
  io.t0_ns = jc_rt_now_ns(rt);

  /* 1-2. Replies of one period ago, state estimate, communication checks. */
  jc_rt_estimate(rt, &io);
  if (rt->seq.phase == JC_PHASE_RUN && rt->seq.stop_requested) {
    jc_rt_goto(rt, JC_STATE_STOPPING, rt->seq.stop_reason, RT_NO_JOINT);
    jc_rt_begin_stop(rt);
  }

  /* 3. Upstream torque and the final limit check: controller (RUN) or the
   * stop ramp (also in the cycle whose RUN stage faulted). */
  const jc_phase ph = rt->seq.phase;
  memcpy(io.tau_ctrl_Nm, rt->ctl.tau_cmd_Nm, sizeof(io.tau_ctrl_Nm));
  memset(&io.lim, 0, sizeof(io.lim));
  if (ph == JC_PHASE_RUN) {
    jc_rt_run(rt, &io);
  } else {
    hold_reference(rt);
  }
  if (rt->seq.phase == JC_PHASE_STOP_RAMP) jc_rt_stop(rt, &io);

  /* 4. Encode and write (the drain of late bytes happens inside the exchange).
   * The cycle that ends the ramp still sends its 0x14; the switch to position
   * mode goes out on the next one, with g(q) applied. */
  const int64_t compute_ns = jc_rt_now_ns(rt) - io.tc_ns;
  if (ph == JC_PHASE_RUN || ph == JC_PHASE_STOP_RAMP) {
    const jc_act_status ss = jc_rt_send_torque(rt, rt->ctl.tau_cmd_Nm);
    if (ss != JC_ACT_OK) jc_rt_fault(rt, jc_rt_send_fault(ss), RT_NO_JOINT);
  } else if (ph == JC_PHASE_STOP_SWITCH) {
    jc_rt_stop_switch(rt, &io);
  }

  jc_cycle_record r;
  jc_rt_fill_record(rt, &r, io.t0_ns, compute_ns, io.replied, io.stale, io.tau_ctrl_Nm, io.lim.flags);
  jc_recorder_push(&rt->record.recorder, &r);
  rt->record.last = r;
  if (rec != NULL) *rec = r;
  return rt->seq.phase == JC_PHASE_RELEASED ? JC_STEP_DONE : JC_STEP_BUSY;
}

void jc_runtime_request_stop(jc_runtime *rt) { jc_runtime_request_stop_for(rt, JC_REASON_STOP_REQUEST); }

void jc_runtime_request_stop_for(jc_runtime *rt, jc_reason why) {
  if (rt == NULL || rt->seq.phase == JC_PHASE_RELEASED) return;
  if (!rt->seq.stop_requested) rt->seq.stop_reason = why;
  rt->seq.stop_requested = true;
  if (rt->seq.phase != JC_PHASE_RUN && !jc_rt_in_stop(rt) &&
      rt->seq.torque_mask == 0u && rt->sv.state != JC_STATE_FAULT) {
    /* Nothing is in torque mode: release now, no bus traffic needed. */
    if (rt->sv.state == JC_STATE_TORQUE_ENTRY) jc_rt_goto(rt, JC_STATE_STOPPING, rt->seq.stop_reason, RT_NO_JOINT);
    jc_rt_goto(rt, JC_STATE_SAFE, rt->seq.stop_reason, RT_NO_JOINT);
    rt->seq.phase = JC_PHASE_RELEASED;
  }
}
