/* Start-up: discovery, pose check, torque-mode entry (one bus exchange per step). */
#include <string.h>

#include "runtime_internal.h"


static uint8_t joint_addr(unsigned j) { return (uint8_t)(RS_ADDR_JOINT_FIRST + j); }

/* One request to all six and the collection of one reply each. Returns the
 * mask of joints that answered with expect; *io_ok false if the exchange failed
 * (*why: BUS_IO for the seam, ENCODE for a message the bus master refused). */
static uint8_t request_all(jc_runtime *rt, const rs_msg_t msgs[JC_NJ], uint8_t mask, uint16_t expect,
                           bool *io_ok, jc_reason *why) {
  *io_ok = true;
  *why = JC_REASON_NONE;
  const jc_act_status xs = jc_bm_exchange(&rt->bm, msgs, mask, &expect, 1u);
  if (xs != JC_ACT_OK) {
    *io_ok = false;
    *why = jc_rt_send_fault(xs);
    return 0u;
  }
  int64_t deadline = jc_bm_write_ns(&rt->bm) + rt->cfg.startup_timeout_ns;
  jc_act_status st = JC_ACT_OK;
  uint8_t done = jc_bm_collect(&rt->bm, deadline, &st);
  if (st == JC_ACT_ERR_IO) {
    *io_ok = false;
    *why = JC_REASON_BUS_IO;
  }
  return done;
}

static jc_step fail(jc_runtime *rt, jc_reason r, uint8_t joint) {
  jc_rt_fault(rt, r, joint);
  return JC_STEP_FAILED;
}

static jc_step step_discover(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (rs_enc_get_actual_position(&msgs[j], joint_addr(j)) != RS_OK) return fail(rt, JC_REASON_ENCODE, (uint8_t)j);
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_SEND_ACTUALPOSITION, &io_ok, &why);
  if (!io_ok) return fail(rt, why, RT_NO_JOINT);
  if (done != RT_ALL_JOINTS) return fail(rt, JC_REASON_DISCOVERY_TIMEOUT, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS));
  uint8_t bad = jc_rt_update_state(rt, RT_ALL_JOINTS, RS_CMD_SEND_ACTUALPOSITION);
  if (bad != RT_NO_JOINT) return fail(rt, JC_REASON_NONFINITE, bad);
  if (rt->est.implausible_mask != 0u) return fail(rt, JC_REASON_IMPLAUSIBLE, jc_rt_first_joint(rt->est.implausible_mask));
  rt->est.have_state = true;
  jc_rt_goto(rt, JC_STATE_POSITION_HOLD, JC_REASON_DISCOVERED, RT_NO_JOINT);
  rt->seq.phase = JC_PHASE_CHECK_POSE;
  return JC_STEP_BUSY;
}

static jc_step step_check_pose(jc_runtime *rt) {
  const jc_config *c = &rt->cfg;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    double q = rt->est.state.q_rad[j];
    if (q < c->limits.q_min_rad[j] || q > c->limits.q_max_rad[j])
      return fail(rt, JC_REASON_POSE_LIMIT, (uint8_t)j);
  }
  if (c->check_start_pose) {
    for (unsigned j = 0; j < JC_NJ; ++j) {
      double q_start = jc_joint_map_robot_deg_to_q_rad(&rt->jmap, j, c->start_pose_robot_deg[j]);
      double e = rt->est.state.q_rad[j] - q_start;
      if (e > c->start_pose_tol_deg * JC_DEG2RAD || e < -c->start_pose_tol_deg * JC_DEG2RAD)
        return fail(rt, JC_REASON_POSE_MISMATCH, (uint8_t)j);
    }
  }
  jc_rt_update_gravity(rt);
  if (c->gravity_check_tol_Nm > 0.0) {
    /* Torque-mode entry is refused unless measured and applied torques agree
     * (docs/protocol.md, "Torque-mode entry"): catch a non-neutral pose here, with a clear reason. */
    for (unsigned j = 0; j < JC_NJ; ++j) {
      double e = rt->est.state.tau_meas_Nm[j] - rt->est.g_last_Nm[j];
      if (e > c->gravity_check_tol_Nm || e < -c->gravity_check_tol_Nm)
        return fail(rt, JC_REASON_GRAVITY_MISMATCH, (uint8_t)j);
    }
  }
  jc_rt_goto(rt, JC_STATE_TORQUE_ENTRY, JC_REASON_POSE_OK, RT_NO_JOINT);
  rt->seq.phase = JC_PHASE_SAFETY_CONFIG;
  return JC_STEP_BUSY;
}

static jc_step step_safety_config(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    rs_torque_safety_t ts = {rt->cfg.torque_safety_max_Nm[j], rt->cfg.torque_safety_factor, 0u};
    if (rs_enc_torque_safety(&msgs[j], joint_addr(j), &ts) != RS_OK) return fail(rt, JC_REASON_ENCODE, (uint8_t)j);
  }
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_ACK, &io_ok, &why);
  if (!io_ok) return fail(rt, why, RT_NO_JOINT);
  if (done != RT_ALL_JOINTS)
    return fail(rt, JC_REASON_SAFETY_CONFIG_TIMEOUT, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS));
  rt->seq.phase = rt->cfg.torque_inactivity_ms > 0.0f ? JC_PHASE_INACTIVITY_CONFIG : JC_PHASE_GRAVITY;
  rt->seq.phase_cycles = 0u;
  rt->seq.phase_misses = 0u;
  return JC_STEP_BUSY;
}

static jc_step step_inactivity(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    rs_torque_params1_t p = {rt->cfg.torque_params1_velocity_limit_filter,
                             rt->cfg.torque_params1_feedforward_filter, rt->cfg.torque_inactivity_ms,
                             rt->cfg.torque_params1_error_resend_ms, 0u};
    if (rs_enc_torque_params1(&msgs[j], joint_addr(j), &p) != RS_OK) return fail(rt, JC_REASON_ENCODE, (uint8_t)j);
  }
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_ACK, &io_ok, &why);
  if (!io_ok) return fail(rt, why, RT_NO_JOINT);
  if (done != RT_ALL_JOINTS)
    return fail(rt, JC_REASON_INACTIVITY_CONFIG_TIMEOUT, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS));
  rt->seq.phase = JC_PHASE_GRAVITY;
  rt->seq.phase_cycles = 0u;
  rt->seq.phase_misses = 0u;
  return JC_STEP_BUSY;
}

/* Gain of the first-order filter on the measured torque in the gravity phase:
 * h / (18 ms + h), 0.1 per 2 ms step, so the filter's time constant (~19 ms)
 * stays the same at any period. */
static double gravity_filter_gain(const jc_runtime *rt) {
  const double h = (double)rt->cfg.period_ns;
  return h / (18e6 + h);
}

/* Gravity torques g(q) in 0x14 at the current position, rate-limited from 0,
 * until they are reached: the real arm refuses torque mode unless applied and
 * measured torques agree. */
static jc_step step_gravity(jc_runtime *rt) {
  jc_rt_update_gravity(rt);
  double target[JC_NJ];
  if (rt->seq.phase_cycles == 0u) memcpy(rt->est.tau_meas_filt_Nm, rt->est.state.tau_meas_Nm, sizeof(target));
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!rt->cfg.gravity_from_measured) {
      target[j] = rt->est.g_last_Nm[j];
      continue;
    }
    /* What holds the arm now, filtered (first order, ~19 ms): the value the
     * actuator validates the test torque against. Bounded by the model. */
    const double d = rt->est.tau_meas_filt_Nm[j] - rt->est.g_last_Nm[j];
    if (d > rt->cfg.gravity_meas_max_dev_Nm[j] || d < -rt->cfg.gravity_meas_max_dev_Nm[j])
      return fail(rt, JC_REASON_GRAVITY_MISMATCH, (uint8_t)j);
    target[j] = rt->est.tau_meas_filt_Nm[j];
  }
  jc_limit_out lim;
  jc_limits_apply(&rt->cfg.limits, target, rt->ctl.tau_cmd_Nm, rt->est.state.q_rad, rt->est.state.qd_rad_s, NULL, false,
                  &lim);
  if (lim.fault != JC_REASON_NONE) return fail(rt, lim.fault, lim.fault_joint);
  memcpy(rt->ctl.tau_cmd_Nm, lim.tau_cmd_Nm, sizeof(rt->ctl.tau_cmd_Nm));
  const jc_act_status ss = jc_rt_send_torque(rt, rt->ctl.tau_cmd_Nm);
  if (ss != JC_ACT_OK) return fail(rt, jc_rt_send_fault(ss), RT_NO_JOINT);
  jc_act_status st = JC_ACT_OK;
  uint8_t done = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + rt->cfg.startup_timeout_ns, &st);
  if (st == JC_ACT_ERR_IO) return fail(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
  if (jc_rt_check_events(rt)) return JC_STEP_FAILED;
  uint8_t bad = jc_rt_update_state(rt, done, RS_CMD_SEND_ALL_VALUES_1);
  if (bad != RT_NO_JOINT) return fail(rt, JC_REASON_NONFINITE, bad);
  done &= (uint8_t)~rt->est.implausible_mask;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((done & (1u << j)) == 0u) {
      if (++rt->est.consecutive_bad[j] > rt->cfg.gravity_max_misses)
        return fail(rt, JC_REASON_GRAVITY_PHASE_MISS, (uint8_t)j);
      continue;
    }
    rt->est.consecutive_bad[j] = 0u;
    rt->est.tau_meas_filt_Nm[j] += gravity_filter_gain(rt) * (rt->est.state.tau_meas_Nm[j] - rt->est.tau_meas_filt_Nm[j]);
  }
  rt->seq.phase_cycles++;
  if (done != RT_ALL_JOINTS) rt->seq.phase_misses++;
  /* Reached: this cycle's command needed no clamping. */
  bool reached = (lim.flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u;
  if (rt->seq.phase_cycles >= rt->cfg.gravity_cycles && reached) {
    rt->seq.phase = JC_PHASE_VALIDATE;
  } else if (rt->seq.phase_cycles >= 4u * rt->cfg.gravity_cycles) {
    return fail(rt, JC_REASON_GRAVITY_LIMIT, RT_NO_JOINT);
  }
  return JC_STEP_BUSY;
}

static jc_step step_validate(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (rs_enc_torque_validation_request(&msgs[j], joint_addr(j)) != RS_OK)
      return fail(rt, JC_REASON_ENCODE, (uint8_t)j);
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_SEND_TORQUE_VALIDATION, &io_ok, &why);
  if (!io_ok) return fail(rt, why, RT_NO_JOINT);
  if (jc_rt_check_events(rt)) return JC_STEP_FAILED;
  if (done != RT_ALL_JOINTS)
    return fail(rt, JC_REASON_VALIDATION_TIMEOUT, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS));
  for (unsigned j = 0; j < JC_NJ; ++j) {
    rs_torque_validation_t v;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_TORQUE_VALIDATION);
    if (m == NULL || rs_dec_torque_validation(m, &v) != RS_OK || !v.valid)
      return fail(rt, JC_REASON_VALIDATION_REFUSED, (uint8_t)j);
  }
  rt->seq.phase = JC_PHASE_SWITCH_TORQUE;
  return JC_STEP_BUSY;
}

/* One-parameter gravity fit at the entry pose: tau_entry - g(q) ~ m s(q), with
 * s = d g / d m for a point mass at the configured payload COM. */
static void estimate_payload(jc_runtime *rt) {
  double g0[JC_NJ], g1[JC_NJ];
  jc_model_t unit = rt->model;
  jcm_payload_t p = rt->cfg.payload;
  p.mass_kg += 1.0;
  if (p.mass_kg > JCM_PAYLOAD_MAX_KG || jc_model_set_payload(&unit, &p) != JCM_OK) return;
  jc_model_gravity(&rt->model, &rt->mdata, rt->est.state.q_rad, g0);
  jc_model_gravity(&unit, &rt->mdata, rt->est.state.q_rad, g1);
  double ss = 0.0, so = 0.0;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double sj = g1[j] - g0[j];
    ss += sj * sj;
    so += sj * (rt->ctl.tau_cmd_Nm[j] - g0[j]);
  }
  /* Below 0.1 Nm/kg over the joints the pose cannot tell a payload apart. */
  if (!(ss > 0.01)) return;
  double m = rt->cfg.payload.mass_kg + so / ss;
  if (m < 0.0) m = 0.0;
  if (m > JCM_PAYLOAD_MAX_KG) m = JCM_PAYLOAD_MAX_KG;
  p.mass_kg = m;
  if (jc_model_set_payload(&rt->model, &p) == JCM_OK) rt->payload_est_kg = m;
}

static jc_step step_switch(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (rs_enc_switch_mode_request(&msgs[j], joint_addr(j), RS_CTRL_MODE_TORQUE) != RS_OK)
      return fail(rt, JC_REASON_ENCODE, (uint8_t)j);
  /* From here on any actuator may be in torque mode: a failure must run the stop. */
  rt->seq.torque_mask = RT_ALL_JOINTS;
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_SWITCH_CONTROL_MODE_REPLY, &io_ok, &why);
  if (!io_ok) return fail(rt, why, RT_NO_JOINT);
  if (jc_rt_check_events(rt)) return JC_STEP_FAILED;
  if (done != RT_ALL_JOINTS)
    return fail(rt, JC_REASON_SWITCH_TIMEOUT, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS));
  for (unsigned j = 0; j < JC_NJ; ++j) {
    rs_switch_mode_reply_t r;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
    if (m == NULL || rs_dec_switch_mode_reply(m, &r) != RS_OK || r.value_raw != RS_MODE_REPLY_TORQUE)
      return fail(rt, JC_REASON_SWITCH_REFUSED, (uint8_t)j);
  }
  jc_rt_goto(rt, JC_STATE_RUNNING, JC_REASON_TORQUE_MODE, RT_NO_JOINT);
  rt->seq.phase = JC_PHASE_RUN;
  jc_controller_reset(&rt->ctl.ctrl, &rt->est.state);
  /* The plan is made on the runtime's model (before the payload estimate: the
   * plan is kinematics only, which a payload does not change). */
  const jc_ctrl_model cm = {&rt->model, &rt->mdata};
  jc_trajectory_start(&rt->ctl.traj, &cm, rt->est.state.q_rad);
  if (rt->cfg.estimate_payload) estimate_payload(rt);
  /* The torque the arm was entered with (measured) minus the model's g(q): the
   * controller takes it over gradually instead of in one step. */
  jc_rt_update_gravity(rt);
  for (unsigned j = 0; j < JC_NJ; ++j) rt->ctl.entry_offset_Nm[j] = rt->ctl.tau_cmd_Nm[j] - rt->est.g_last_Nm[j];
  memset(rt->est.consecutive_bad, 0, sizeof(rt->est.consecutive_bad));
  rt->seq.run_cycle0 = rt->seq.cycle;
  return JC_STEP_READY;
}

static jc_step step_dispatch(jc_runtime *rt);

jc_step jc_runtime_step_startup(jc_runtime *rt) {
  if (rt == NULL) return JC_STEP_FAILED;
  if (rt->sv.state == JC_STATE_FAULT || rt->seq.phase == JC_PHASE_RELEASED) return JC_STEP_FAILED;
  if (rt->seq.phase == JC_PHASE_RUN) return JC_STEP_READY;
  const int64_t t0 = jc_rt_now_ns(rt);
  jc_step r = step_dispatch(rt);
  /* Start-up steps are recorded too: a start-up fault dump shows them. */
  memcpy(rt->ctl.ref.q_rad, rt->est.state.q_rad, sizeof(rt->ctl.ref.q_rad));
  memset(rt->ctl.ref.qd_rad_s, 0, sizeof(rt->ctl.ref.qd_rad_s));
  jc_cycle_record rec;
  jc_rt_fill_record(rt, &rec, t0, 0, jc_bm_window_open(&rt->bm) ? 0u : jc_bm_complete(&rt->bm), 0u, rt->ctl.tau_cmd_Nm, 0u);
  jc_recorder_push(&rt->record.recorder, &rec);
  rt->record.last = rec;
  return r;
}

static jc_step step_dispatch(jc_runtime *rt) {
  rt->seq.cycle++;
  if (rt->sv.state == JC_STATE_FAULT || rt->seq.phase == JC_PHASE_RELEASED) return JC_STEP_FAILED;
  if (rt->seq.phase == JC_PHASE_RUN) return JC_STEP_READY;
  if (rt->seq.stop_requested) {
    /* Nothing was switched to torque mode yet (the switch is one step). */
    if (rt->sv.state == JC_STATE_TORQUE_ENTRY) jc_rt_goto(rt, JC_STATE_STOPPING, JC_REASON_STOP_REQUEST, RT_NO_JOINT);
    jc_rt_goto(rt, JC_STATE_SAFE, JC_REASON_STOP_REQUEST, RT_NO_JOINT);
    rt->seq.phase = JC_PHASE_RELEASED;
    return JC_STEP_FAILED;
  }
  switch (rt->seq.phase) {
    case JC_PHASE_IDLE:
      jc_rt_goto(rt, JC_STATE_DISCOVERY, JC_REASON_START, RT_NO_JOINT);
      rt->seq.phase = JC_PHASE_DISCOVER;
      return step_discover(rt);
    case JC_PHASE_DISCOVER: return step_discover(rt);
    case JC_PHASE_CHECK_POSE: return step_check_pose(rt);
    case JC_PHASE_SAFETY_CONFIG: return step_safety_config(rt);
    case JC_PHASE_INACTIVITY_CONFIG: return step_inactivity(rt);
    case JC_PHASE_GRAVITY: return step_gravity(rt);
    case JC_PHASE_VALIDATE: return step_validate(rt);
    case JC_PHASE_SWITCH_TORQUE: return step_switch(rt);
    default: return JC_STEP_FAILED;
  }
}

/* The read-only monitor discovers with exactly the start-up's step. */
jc_step jc_rt_discover(jc_runtime *rt) { return step_discover(rt); }
