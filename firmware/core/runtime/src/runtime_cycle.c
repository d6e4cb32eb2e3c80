/* The control cycle and the controlled stop. */
#include <string.h>

#include "runtime_internal.h"

static int64_t now_ns(const jc_runtime *rt) { return rt->bm.clock.now_ns(rt->bm.clock.ctx); }

void jc_rt_goto(jc_runtime *rt, jc_state to, jc_reason reason, uint8_t joint) {
  (void)jc_supervisor_goto(&rt->sv, to, reason, joint, rt->cycle);
}

static void begin_stop(jc_runtime *rt) {
  if (rt->phase == JC_PHASE_STOP_RAMP || rt->phase == JC_PHASE_STOP_SWITCH ||
      rt->phase == JC_PHASE_RELEASED)
    return;
  if (rt->torque_mask == 0u) {
    rt->phase = JC_PHASE_RELEASED;
    return;
  }
  rt->phase = JC_PHASE_STOP_RAMP;
  rt->stop_cycle0 = rt->cycle;
  rt->ramp_cycle0 = rt->cycle;
  rt->stop_braking = rt->cfg.stop_brake_ns > 0;
  rt->stop_pending_mask = rt->torque_mask;
  rt->stop_attempts = 0u;
  memcpy(rt->tau_stop_from_Nm, rt->tau_cmd_Nm, sizeof(rt->tau_stop_from_Nm));
  /* The brake holds the pose the stop began at. */
  jc_controller_reset(&rt->stop_ctrl, &rt->state);
}

void jc_rt_fault(jc_runtime *rt, jc_reason reason, uint8_t joint) {
  /* The first fault is logged and latched; later ones only show in the
   * counters (an actuator repeating 0x30 every cycle must not flood the log). */
  if (rt->sv.state != JC_STATE_FAULT) jc_rt_goto(rt, JC_STATE_FAULT, reason, joint);
  begin_stop(rt);
}

bool jc_rt_plausible(const jc_runtime *rt, unsigned j, const rs_motion_state_t *ms) {
  const bool big = JC_ARM_IS_BIG(j);
  const double v_max_deg_s = 3.0 * (big ? JC_ARM_NO_LOAD_SPEED_BIG_DPS : JC_ARM_NO_LOAD_SPEED_SMALL_DPS);  /* 3x the no-load speed */
  const double tau_max_Nm = 3.0 * (big ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM);
  const double v = (double)ms->velocity_degps, t = (double)ms->torque_Nm;
  if (v > v_max_deg_s || v < -v_max_deg_s || t > tau_max_Nm || t < -tau_max_Nm) return false;
  if (rt->have_state && rt->q_sample_cycle[j] != 0u) {
    /* Position step since the last sample at up to 3x the no-load speed, plus 1 deg. */
    const double dt_s = (double)(rt->cycle - rt->q_sample_cycle[j]) * (double)rt->cfg.period_ns * 1e-9;
    const double dp = (double)ms->position_deg - rt->act_pos_deg[j];
    const double dp_max = v_max_deg_s * dt_s + 1.0;
    if (dp > dp_max || dp < -dp_max) return false;
  }
  return true;
}

uint8_t jc_rt_update_state(jc_runtime *rt, uint8_t mask, uint16_t motion_cmd) {
  rt->implausible_mask = 0u;
  const double h_s = (double)rt->cfg.period_ns * 1e-9;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((mask & (1u << j)) == 0u) continue;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, motion_cmd);
    rs_motion_state_t ms;
    if (m == NULL) continue;
    rs_status_t st = motion_cmd == RS_CMD_SEND_ACTUALPOSITION ? rs_dec_actual_position(m, &ms)
                                                               : rs_dec_all_values_1(m, &ms);
    if (st != RS_OK) continue;
    /* NaN or inf anywhere in the motion words is a fault, not a value. */
    if (ms.nonfinite_mask != 0u) return (uint8_t)j;
    /* Physically impossible readings (raw framing has no integrity check: a
     * flipped bit in a float passes the decoder) are corrupt, not data: the
     * reply set counts as missing, so persistent nonsense still stops the arm. */
    if (!jc_rt_plausible(rt, j, &ms)) {
      jc_act_counters *c = &rt->bm.act[j];
      c->corrupt++;
      c->missing++;
      rt->implausible_mask |= (uint8_t)(1u << j);
      continue;
    }
    const double q = jc_joint_map_q_rad(&rt->jmap, j, (double)ms.position_deg);
    double qd;
    if (rt->cfg.vel_source == JC_VEL_ACTUATOR) {
      qd = jc_joint_map_qd_rad_s(&rt->jmap, j, (double)ms.velocity_degps);
    } else if (!rt->have_state || rt->q_sample_cycle[j] == 0u) {
      qd = 0.0;
    } else {
      /* eq 3.15 over the cycles since this joint's last sample; eq 3.16 holds
       * the previous estimate when the position did not change. */
      const double dq = q - rt->q_prev_rad[j];
      const double h = h_s * (double)(rt->cycle - rt->q_sample_cycle[j]);
      if ((dq < rt->cfg.fd_hold_eps_rad && dq > -rt->cfg.fd_hold_eps_rad) || h <= 0.0) {
        qd = rt->state.qd_rad_s[j];
      } else {
        qd = dq / h;
      }
    }
    rt->act_pos_deg[j] = (double)ms.position_deg;
    rt->state.q_rad[j] = q;
    rt->state.qd_rad_s[j] = qd;
    rt->state.tau_meas_Nm[j] = jc_joint_map_tau_meas_Nm(&rt->jmap, j, (double)ms.torque_Nm);
    rt->q_prev_rad[j] = q;
    rt->q_sample_cycle[j] = rt->cycle;
    /* Optional mode status in 0x17 (see jc_config.mode_status_word_0x17). */
    const rs_msg_t *m3 = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_ALL_VALUES_3);
    uint32_t w = 0u;
    if (rt->cfg.mode_status_word_0x17 >= 0 && m3 != NULL && (rt->torque_mask & (1u << j)) != 0u &&
        rs_msg_get_u32(m3, (unsigned)rt->cfg.mode_status_word_0x17, &w) == RS_OK &&
        (w & (1u << rt->cfg.mode_status_torque_bit)) == 0u) {
      rt->bm.mode_report_mask |= (uint8_t)(1u << j);
      rt->bm.mode_report[j] = RS_MODE_REPLY_POSITION;
    }
  }
  if (mask == RT_ALL_JOINTS) rt->have_state = true;
  return RT_NO_JOINT;
}

void jc_rt_update_gravity(jc_runtime *rt) {
  if (!jcu_all_finite(rt->state.q_rad, JC_NJ)) return;
  double g[JC_NJ];
  jc_model_gravity(&rt->model, &rt->mdata, rt->state.q_rad, g);
  if (jcu_all_finite(g, JC_NJ)) memcpy(rt->g_last_Nm, g, sizeof(g));
}

jc_act_status jc_rt_send_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ]) {
  static const uint16_t expect[JC_ACT_MAX_REPLIES] = {RS_CMD_SEND_ALL_VALUES_1, RS_CMD_SEND_ALL_VALUES_2,
                                                      RS_CMD_SEND_ALL_VALUES_3};
  rs_msg_t msgs[JC_NJ];
  for (unsigned j = 0; j < JC_NJ; ++j) {
    rs_pos_torque_cmd_t v;
    memset(&v, 0, sizeof(v));
    v.position_deg = (float)rt->act_pos_deg[j];
    v.torque_Nm = (float)jc_joint_map_tau_cmd_actuator_Nm(&rt->jmap, j, tau_dh_Nm[j]);
    v.torque_kp = rt->cfg.torque_kp;
    v.control_mode = rt->cfg.control_mode;
    v.damping = rt->cfg.damping;
    v.extended_reply = rt->cfg.replies_per_cmd == 3u;
    if (rs_enc_pos_torque_cmd(&msgs[j], RS_CMD_GET_POSITION_COMMAND_ALL_VALUES,
                              (uint8_t)(RS_ADDR_JOINT_FIRST + j), &v, &rt->cfg.codec) != RS_OK)
      return JC_ACT_ERR_ENCODE;
  }
  return jc_bm_exchange(&rt->bm, msgs, RT_ALL_JOINTS, expect, rt->cfg.replies_per_cmd);
}

/* Flange pose error of the measured q against the task reference: one FK
 * (the model's own trigonometry, no libm) and the angle of R_d^T R from the
 * model's angle-axis error (eq 4.5-4.6; its theta is the raw angle, before the
 * dead band and the clamp near pi). A non-finite q gives a non-finite error,
 * which the limit function faults on. */
static void task_tracking_error(jc_runtime *rt, jc_task_track *tt) {
  double T[16], R[9];
  jc_model_fk(&rt->model, &rt->mdata, rt->state.q_rad, T);
  for (unsigned r = 0; r < 3u; ++r) {
    for (unsigned c = 0; c < 3u; ++c) R[3u * r + c] = T[4u * r + c];
    tt->pos_err_m[r] = rt->ref.x_m[r] - T[4u * r + 3u];
  }
  double axis[3];
  double theta = 0.0;
  jc_model_angle_axis_error(&rt->mdata, R, rt->ref.R_base_ee, axis, &theta);
  tt->rot_err_rad = theta;
}

static uint8_t first_joint(uint8_t mask) {
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((mask & (1u << j)) != 0u) return (uint8_t)j;
  return RT_NO_JOINT;
}

bool jc_rt_check_events(jc_runtime *rt) {
  bool fired = false;
  if (rt->bm.error_mask != 0u) {
    jc_rt_fault(rt, JC_REASON_ACTUATOR_ERROR, first_joint(rt->bm.error_mask));
    fired = true;
  }
  uint8_t fallback = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((rt->bm.mode_report_mask & (1u << j)) == 0u || (rt->torque_mask & (1u << j)) == 0u ||
        rt->bm.mode_report[j] == RS_MODE_REPLY_TORQUE)
      continue;
    if (rt->phase == JC_PHASE_STOP_SWITCH && rt->bm.mode_report[j] == RS_MODE_REPLY_POSITION &&
        (rt->stop_pending_mask & (1u << j)) != 0u) {
      /* A late 0x204 == 1 during the switch: the confirmation we asked for. */
      rt->stop_pending_mask &= (uint8_t)~(1u << j);
      rt->torque_mask &= (uint8_t)~(1u << j);
      continue;
    }
    fallback |= (uint8_t)(1u << j);
  }
  if (fallback != 0u) {
    jc_rt_fault(rt, JC_REASON_MODE_FALLBACK, first_joint(fallback));
    fired = true;
  }
  jc_bm_clear_events(&rt->bm);
  return fired;
}

/* 0x203(0) to every actuator that has not confirmed position mode yet. */
static void stop_switch(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  const uint16_t expect = RS_CMD_SWITCH_CONTROL_MODE_REPLY;
  for (unsigned j = 0; j < JC_NJ; ++j)
    rs_enc_switch_mode_request(&msgs[j], (uint8_t)(RS_ADDR_JOINT_FIRST + j), RS_CTRL_MODE_POSITION);
  rt->stop_attempts++;
  if (jc_bm_exchange(&rt->bm, msgs, rt->stop_pending_mask, &expect, 1u) == JC_ACT_OK) {
    jc_act_status st = JC_ACT_OK;
    uint8_t done = jc_bm_collect(&rt->bm, rt->bm.write_ns + rt->cfg.startup_timeout_ns, &st);
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if ((done & (1u << j)) == 0u) continue;
      rs_switch_mode_reply_t r;
      const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
      if (m != NULL && rs_dec_switch_mode_reply(m, &r) == RS_OK && r.value_raw == RS_MODE_REPLY_POSITION) {
        rt->stop_pending_mask &= (uint8_t)~(1u << j);
        rt->torque_mask &= (uint8_t)~(1u << j);
      }
    }
  } else {
    rt->bm.io_errors++;
  }
  (void)jc_rt_check_events(rt);
  if (rt->stop_pending_mask != 0u && rt->stop_attempts < rt->cfg.stop_switch_attempts) {
    /* Keep every actuator fed (g(q), current position) until the next attempt:
     * a torque-mode actuator must not starve, and in lockstep only motion
     * commands advance the simulator that holds a late reply. */
    if (jc_rt_send_torque(rt, rt->tau_cmd_Nm) != JC_ACT_OK) rt->bm.io_errors++;
    return;
  }
  if (rt->stop_pending_mask == 0u) {
    if (rt->sv.state == JC_STATE_STOPPING) {
      jc_rt_goto(rt, JC_STATE_SAFE, JC_REASON_STOP_DONE, RT_NO_JOINT);
    } else {
      jc_rt_goto(rt, JC_STATE_FAULT, JC_REASON_STOP_DONE, RT_NO_JOINT);
    }
    rt->phase = JC_PHASE_RELEASED;
  } else if (rt->stop_attempts >= rt->cfg.stop_switch_attempts) {
    /* Not confirmed: the actuator's own inactivity watchdog (200 ms without a
     * command) is what returns it to position mode now; say so in the log. */
    jc_rt_goto(rt, JC_STATE_FAULT, JC_REASON_STOP_INCOMPLETE, first_joint(rt->stop_pending_mask));
    rt->phase = JC_PHASE_RELEASED;
  }
}

void jc_rt_fill_record(jc_runtime *rt, jc_cycle_record *r, int64_t t0, int64_t compute_ns,
                        uint8_t replied, uint8_t stale, const double *tau_ctrl, uint32_t flags) {
  memset(r, 0, sizeof(*r));
  r->cycle = rt->cycle;
  r->t_ns = t0;
  r->period_ns = rt->last_cycle_ns != 0 ? t0 - rt->last_cycle_ns : 0;
  r->compute_ns = compute_ns;
  memcpy(r->q_rad, rt->state.q_rad, sizeof(r->q_rad));
  memcpy(r->qd_rad_s, rt->state.qd_rad_s, sizeof(r->qd_rad_s));
  memcpy(r->tau_meas_Nm, rt->state.tau_meas_Nm, sizeof(r->tau_meas_Nm));
  memcpy(r->q_ref_rad, rt->ref.q_rad, sizeof(r->q_ref_rad));
  memcpy(r->qd_ref_rad_s, rt->ref.qd_rad_s, sizeof(r->qd_ref_rad_s));
  memcpy(r->tau_cmd_Nm, rt->tau_cmd_Nm, sizeof(r->tau_cmd_Nm));
  memcpy(r->tau_ctrl_Nm, tau_ctrl, sizeof(r->tau_ctrl_Nm));
  r->state = (uint8_t)rt->sv.state;
  r->fault = (uint8_t)rt->sv.fault;
  r->replied_mask = replied;
  r->stale_mask = stale;
  r->limit_flags = flags;
  if (rt->task_track_valid) {
    memcpy(r->task_pos_err_m, rt->task_track.pos_err_m, sizeof(r->task_pos_err_m));
    r->task_rot_err_rad = rt->task_track.rot_err_rad;
    r->task_valid = 1u;
  }
  jc_bm_totals(&rt->bm, &r->missing_total, &r->late_total, &r->corrupt_total, &r->error_total);
  rt->last_cycle_ns = t0;
}

jc_step jc_runtime_cycle(jc_runtime *rt, jc_cycle_record *rec) {
  if (rt == NULL) return JC_STEP_DONE;
  if (rt->phase == JC_PHASE_RELEASED) {
    if (rec != NULL) *rec = rt->last;
    return JC_STEP_DONE;
  }
  /* Before torque mode, cycle() has nothing to do (start-up steps drive the bus). */
  if (rt->phase != JC_PHASE_RUN && rt->phase != JC_PHASE_STOP_RAMP && rt->phase != JC_PHASE_STOP_SWITCH)
    return JC_STEP_BUSY;

  rt->cycle++;
  rt->task_track_valid = false;
  const int64_t t0 = now_ns(rt);
  uint8_t replied = 0u, stale = 0u;
  bool had_exchange = rt->bm.window_open;

  /* 1. Replies to the commands written one period ago. */
  if (had_exchange) {
    jc_act_status st = JC_ACT_OK;
    replied = jc_bm_collect(&rt->bm, rt->bm.write_ns + rt->cfg.reply_timeout_ns, &st);
    stale = (uint8_t)(~replied & RT_ALL_JOINTS);
    if (st == JC_ACT_ERR_IO) jc_rt_fault(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
  }
  const int64_t tc = now_ns(rt);

  /* 2. State estimate and the communication checks. */
  uint8_t bad = jc_rt_update_state(rt, replied, RS_CMD_SEND_ALL_VALUES_1);
  if (bad != RT_NO_JOINT) jc_rt_fault(rt, JC_REASON_NONFINITE, bad);
  if (had_exchange) {
    replied &= (uint8_t)~rt->implausible_mask;
    stale |= rt->implausible_mask;
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if ((replied & (1u << j)) != 0u) {
        rt->consecutive_bad[j] = 0u;
      } else {
        rt->consecutive_bad[j]++;
      }
    }
  }
  (void)jc_rt_check_events(rt);
  if (rt->phase == JC_PHASE_RUN) {
    for (unsigned j = 0; j < JC_NJ; ++j) {
      if (rt->consecutive_bad[j] >= rt->cfg.max_consecutive_misses) {
        jc_rt_fault(rt, JC_REASON_COMM_LOSS, (uint8_t)j);
        break;
      }
    }
  }
  jc_rt_update_gravity(rt);
  if (rt->phase == JC_PHASE_RUN && rt->stop_requested) {
    jc_rt_goto(rt, JC_STATE_STOPPING, JC_REASON_STOP_REQUEST, RT_NO_JOINT);
    begin_stop(rt);
  }

  /* 3. Upstream torque: controller (RUN) or the stop ramp. */
  const jc_phase ph3 = rt->phase;
  double tau_ctrl[JC_NJ];
  memcpy(tau_ctrl, rt->tau_cmd_Nm, sizeof(tau_ctrl));
  jc_limit_out lim;
  memset(&lim, 0, sizeof(lim));
  if (rt->phase == JC_PHASE_RUN) {
    const double t_s = (double)(rt->cycle - rt->run_cycle0) * (double)rt->cfg.period_ns * 1e-9;
    jc_trajectory_eval(&rt->traj, t_s, &rt->ref);
    jc_ctrl_model cm = {&rt->model, &rt->mdata};
    jc_ctrl_status cs = jc_controller_step(&rt->ctrl, &cm, &rt->state, &rt->ref, tau_ctrl);
    /* Entry blend: the torque the arm entered torque mode with, minus g(q), fades out. */
    const double blend = (double)rt->cfg.entry_blend_ns;
    const double fade = blend > 0.0 ? 1.0 - t_s * 1e9 / blend : 0.0;
    if (fade > 0.0)
      for (unsigned j = 0; j < JC_NJ; ++j) tau_ctrl[j] += fade * rt->entry_offset_Nm[j];
    /* One missing reply: that joint keeps its last command (its state is stale). */
    for (unsigned j = 0; j < JC_NJ; ++j)
      if ((stale & (1u << j)) != 0u) tau_ctrl[j] = rt->tau_cmd_Nm[j];
    if (cs != JC_CTRL_OK && cs != JC_CTRL_ERR_NONFINITE) jc_rt_fault(rt, JC_REASON_CONTROLLER, RT_NO_JOINT);
    /* Tracking: a task trajectory's q_ref is only the IK interpolation of its
     * path, and a task law may legitimately leave it (a wrist joint a full turn
     * away in the same pose), so those are checked on the flange pose; joint
     * trajectories keep the per-joint check. */
    if (rt->ref.task_valid) {
      task_tracking_error(rt, &rt->task_track);
      rt->task_track_valid = true;
      jc_limits_apply_task(&rt->cfg.limits, tau_ctrl, rt->tau_cmd_Nm, rt->state.q_rad, rt->state.qd_rad_s,
                           NULL, &rt->task_track, true, &lim);
    } else {
      jc_limits_apply(&rt->cfg.limits, tau_ctrl, rt->tau_cmd_Nm, rt->state.q_rad, rt->state.qd_rad_s,
                      rt->ref.q_rad, true, &lim);
    }
    if (lim.fault != JC_REASON_NONE) jc_rt_fault(rt, lim.fault, lim.fault_joint);
  } else {
    memcpy(rt->ref.q_rad, rt->state.q_rad, sizeof(rt->ref.q_rad));
    memset(rt->ref.qd_rad_s, 0, sizeof(rt->ref.qd_rad_s));
    memset(rt->ref.qdd_rad_s2, 0, sizeof(rt->ref.qdd_rad_s2));
  }
  if (rt->phase == JC_PHASE_STOP_RAMP) {
    /* Brake with the hold law, then ramp from it to g(q) (see jc_config). If the
     * state is not usable (NaN), ramp from the last command instead. */
    const double per = (double)rt->cfg.period_ns;
    double hold[JC_NJ];
    jc_ctrl_model cm = {&rt->model, &rt->mdata};
    jc_reference none;
    memset(&none, 0, sizeof(none)); /* the hold law ignores it */
    const bool hold_ok = jc_controller_step(&rt->stop_ctrl, &cm, &rt->state, &none, hold) == JC_CTRL_OK;
    if (!hold_ok) memcpy(hold, rt->tau_stop_from_Nm, sizeof(hold));
    for (unsigned j = 0; j < JC_NJ; ++j)
      if ((stale & (1u << j)) != 0u) hold[j] = rt->tau_cmd_Nm[j]; /* no fresh state: keep */
    if (rt->stop_braking) {
      bool at_rest = hold_ok;
      for (unsigned j = 0; j < JC_NJ; ++j) {
        const double v = rt->state.qd_rad_s[j];
        if (v > rt->cfg.stop_rest_rad_s || v < -rt->cfg.stop_rest_rad_s) at_rest = false;
      }
      if (at_rest || (double)(rt->cycle - rt->stop_cycle0) * per >= (double)rt->cfg.stop_brake_ns) {
        rt->stop_braking = false;
        rt->ramp_cycle0 = rt->cycle;
      }
    }
    const double ramp = (double)rt->cfg.stop_ramp_ns;
    double s = rt->stop_braking ? 0.0
               : (ramp > 0.0 ? (double)(rt->cycle - rt->ramp_cycle0) * per / ramp : 1.0);
    if (s > 1.0) s = 1.0;
    for (unsigned j = 0; j < JC_NJ; ++j) tau_ctrl[j] = (1.0 - s) * hold[j] + s * rt->g_last_Nm[j];
    jc_limits_apply(&rt->cfg.limits, tau_ctrl, rt->tau_cmd_Nm, rt->state.q_rad, rt->state.qd_rad_s, NULL,
                    false, &lim);
    memcpy(rt->tau_cmd_Nm, lim.tau_cmd_Nm, sizeof(rt->tau_cmd_Nm));
    if (s >= 1.0 && (lim.flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u)
      rt->phase = JC_PHASE_STOP_SWITCH; /* the switch goes out next cycle */
  } else if (rt->phase == JC_PHASE_RUN) {
    memcpy(rt->tau_cmd_Nm, lim.tau_cmd_Nm, sizeof(rt->tau_cmd_Nm));
  }

  /* 4. Encode and write (the drain of late bytes happens inside the exchange).
   * The cycle that ends the ramp still sends its 0x14; the switch to position
   * mode goes out on the next one, with g(q) applied. */
  const int64_t compute_ns = now_ns(rt) - tc;
  if (ph3 == JC_PHASE_RUN || ph3 == JC_PHASE_STOP_RAMP) {
    if (jc_rt_send_torque(rt, rt->tau_cmd_Nm) != JC_ACT_OK) jc_rt_fault(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
  } else if (ph3 == JC_PHASE_STOP_SWITCH) {
    stop_switch(rt);
  }

  jc_cycle_record r;
  jc_rt_fill_record(rt, &r, t0, compute_ns, replied, stale, tau_ctrl, lim.flags);
  jc_recorder_push(&rt->recorder, &r);
  rt->last = r;
  if (rec != NULL) *rec = r;
  return rt->phase == JC_PHASE_RELEASED ? JC_STEP_DONE : JC_STEP_BUSY;
}

void jc_runtime_request_stop(jc_runtime *rt) {
  if (rt == NULL || rt->phase == JC_PHASE_RELEASED) return;
  rt->stop_requested = true;
  if (rt->phase != JC_PHASE_RUN && rt->phase != JC_PHASE_STOP_RAMP && rt->phase != JC_PHASE_STOP_SWITCH &&
      rt->torque_mask == 0u && rt->sv.state != JC_STATE_FAULT) {
    /* Nothing is in torque mode: release now, no bus traffic needed. */
    if (rt->sv.state == JC_STATE_TORQUE_ENTRY) jc_rt_goto(rt, JC_STATE_STOPPING, JC_REASON_STOP_REQUEST, RT_NO_JOINT);
    jc_rt_goto(rt, JC_STATE_SAFE, JC_REASON_STOP_REQUEST, RT_NO_JOINT);
    rt->phase = JC_PHASE_RELEASED;
  }
}
