/* Start-up: discovery, pose check, torque-mode entry by profile (abr2019 or
 * validate, jc_startup_profile), one bus exchange per step; from the first 0x203(1)
 * on, every step feeds the joints that may be in torque mode. */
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

/* A fault of the step that sent cmd (named with it in the report). */
static jc_step fail_cmd(jc_runtime *rt, jc_reason r, uint8_t joint, uint16_t cmd) {
  rt->seq.fault_cmd = cmd;
  return fail(rt, r, joint);
}

static bool abr2019(const jc_runtime *rt) { return rt->cfg.startup_profile == JC_STARTUP_ABR2019; }

static void enter_phase(jc_runtime *rt, jc_phase p) {
  rt->seq.phase = p;
  rt->seq.phase_cycles = 0u;
  rt->seq.phase_misses = 0u;
}

/* ---- feeding the joints that may be in torque mode
 *
 * From the first 0x203(1) on, a joint may be in torque mode until its 0x204 says
 * otherwise, and its inactivity watchdog (0x214's time, else 200 ms) runs. So every
 * start-up exchange from then on carries a torque command to every joint it does not ask
 * 0x203(1) (their last command: the holding torque), and waits for its replies at most
 * one reply timeout: the next step (one period later) feeds them again. A joint gets a
 * torque command at least every second step (2 x period_ns: the one write without it is
 * the one that asks it again), whatever the others answer, until RUN or the stop takes
 * over. */

/* The longest an exchange waits for its replies while a joint may be in torque mode: the
 * reply timeout, the start-up timeout, and a tenth of the actuators' inactivity watchdog
 * (0x214's time when it is sent, else their 200 ms), so that even with a long lockstep
 * reply timeout two exchanges in a row stay well inside it. */
static int64_t feed_wait_ns(const jc_runtime *rt) {
  const double watchdog_ms = rt->cfg.torque_inactivity_ms > 0.0f ? (double)rt->cfg.torque_inactivity_ms : 200.0;
  int64_t w = rt->cfg.reply_timeout_ns < rt->cfg.startup_timeout_ns ? rt->cfg.reply_timeout_ns : rt->cfg.startup_timeout_ns;
  const int64_t cap = (int64_t)(watchdog_ms * 1e5); /* ms / 10, in ns */
  if (cap > 0 && w > cap) w = cap;
  return w;
}

/* startup_timeout_ns in start-up steps (one period apart: real time, or simulated time in
 * lockstep, as RUN counts its time), at least one: how long a 0x204 is waited for. */
static uint32_t answer_steps(const jc_runtime *rt) {
  const int64_t n = (rt->cfg.startup_timeout_ns + rt->cfg.period_ns - 1) / rt->cfg.period_ns;
  return n < 1 ? 1u : n > 1000000 ? 1000000u : (uint32_t)n;
}

/* The start-up outcome of a 0x204 answer to 0x203(1) (docs/protocol.md): 257 is
 * torque mode (JC_REASON_NONE). */
static jc_reason switch_outcome(uint32_t value) {
  switch (value) {
    case RS_MODE_REPLY_TORQUE: return JC_REASON_NONE;
    case RS_MODE_REPLY_POSITION: return JC_REASON_SWITCH_STAYED_POSITION;
    case RS_MODE_REPLY_NONE: return JC_REASON_SWITCH_REFUSED;
    default: return JC_REASON_SWITCH_UNKNOWN_REPLY;
  }
}

/* Joint j answered 0x203(1) with outcome out. 1 and 0: it says it is in position mode
 * (out of torque_mask: neither fed as torque-mode nor asked by the stop); the lowest such
 * joint names the round's outcome. An unknown value leaves it in torque_mask (the stop
 * asks it); *unknown gets the first such joint. */
static void take_answer(jc_runtime *rt, unsigned j, jc_reason out, uint8_t *unknown) {
  const uint8_t bit = (uint8_t)(1u << j);
  rt->seq.switch_pending &= (uint8_t)~bit;
  if (out == JC_REASON_NONE) {
    rt->seq.switched_mask |= bit;
  } else if (out == JC_REASON_SWITCH_UNKNOWN_REPLY) {
    if (*unknown == RT_NO_JOINT) *unknown = (uint8_t)j;
  } else {
    rt->seq.torque_mask &= (uint8_t)~bit;
    rt->seq.switch_stayed |= bit;
    if (rt->seq.switch_stayed_joint == RT_NO_JOINT || j < rt->seq.switch_stayed_joint) {
      rt->seq.switch_stayed_joint = (uint8_t)j;
      rt->seq.switch_stayed_reason = out;
    }
  }
}

/* The answers of the joints whose 0x204 is due, after an exchange: matched in it (it asked
 * them), or, when one came after the window it was asked in had closed, the bus master's
 * unsolicited mode report (the drain before a write and a feed exchange's window both see
 * it): a late answer is still the answer, not a fallback. Read before the events are
 * checked, so that jc_rt_check_events does not take it for one. Returns the first joint
 * whose answer is unknown, or RT_NO_JOINT. */
static uint8_t take_answers(jc_runtime *rt) {
  uint8_t unknown = RT_NO_JOINT;
  /* A 0x17 (read in an earlier exchange) of a joint whose answer was due showed where the
   * switch stood then, not a fallback: the answer (or its absence) decides. */
  rt->est.status_position_mask &= (uint8_t)~rt->seq.switch_pending;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((rt->seq.switch_pending & (1u << j)) == 0u) continue;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SWITCH_CONTROL_MODE_REPLY);
    uint32_t value = 0u;
    rs_switch_mode_reply_t r;
    if (m != NULL) {
      take_answer(rt, j, rs_dec_switch_mode_reply(m, &r) == RS_OK ? switch_outcome(r.value_raw)
                                                                 : JC_REASON_SWITCH_UNKNOWN_REPLY, &unknown);
    } else if (jc_bm_mode_report(&rt->bm, j, &value)) {
      take_answer(rt, j, switch_outcome(value), &unknown);
    }
  }
  return unknown;
}

/* The events of a switch-phase exchange after take_answers: a 0x30 first (as in every
 * exchange), then an unknown answer, then the others (a fallback of a switched joint). */
static bool switch_events_fail(jc_runtime *rt, uint8_t unknown) {
  if (unknown != RT_NO_JOINT && jc_bm_error_mask(&rt->bm) == 0u) {
    rt->seq.fault_cmd = RS_CMD_SWITCH_CONTROL_MODE_REQUEST;
    jc_rt_fault(rt, JC_REASON_SWITCH_UNKNOWN_REPLY, unknown);
    return true;
  }
  return jc_rt_check_events(rt);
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
  const uint8_t outside = jc_limits_position_outside(&c->limits, rt->est.state.q_rad);
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((outside & (1u << j)) != 0u) return fail(rt, JC_REASON_POSE_LIMIT, (uint8_t)j);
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
  enter_phase(rt, abr2019(rt) ? JC_PHASE_FEEDFORWARD_CONFIG : JC_PHASE_SAFETY_CONFIG);
  return JC_STEP_BUSY;
}

/* ---- configuration messages, each to all six, each answered by 0x3F */

/* The configuration message of phase p for joint j; *cmd gets its ID. */
static rs_status_t encode_config(const jc_runtime *rt, jc_phase p, unsigned j, rs_msg_t *m, uint16_t *cmd) {
  const jc_config *c = &rt->cfg;
  switch (p) {
    case JC_PHASE_FEEDFORWARD_CONFIG: {
      const rs_torque_feedforward_t v = {c->torque_ff_velocity_under_gain, c->torque_ff_current_voltage_conversion,
                                         c->torque_ff_static_friction, c->torque_ff_max_static_friction, 0u};
      *cmd = RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED;
      return rs_enc_torque_feedforward(m, joint_addr(j), &v);
    }
    case JC_PHASE_INACTIVITY_CONFIG: {
      const rs_torque_params1_t v = {c->torque_params1_velocity_limit_filter, c->torque_params1_feedforward_filter,
                                     c->torque_inactivity_ms, c->torque_params1_error_resend_ms, 0u};
      *cmd = RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1;
      return rs_enc_torque_params1(m, joint_addr(j), &v);
    }
    case JC_PHASE_PARAMS2_CONFIG: {
      const rs_torque_params2_t v = {c->torque_params2_switch_threshold, c->torque_params2_position_limit_distance,
                                     c->torque_params2_error_deadband, c->torque_params2_torque_brake, 0u};
      *cmd = RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2;
      return rs_enc_torque_params2(m, joint_addr(j), &v);
    }
    case JC_PHASE_LIMITS_CONFIG: {
      const rs_torque_limits_t v = {c->torque_limits_control_gain_max, c->torque_limits_error_rate, 0u};
      *cmd = RS_CMD_SEND_TORQUE_CONTROL_LIMITS;
      return rs_enc_torque_limits(m, joint_addr(j), &v);
    }
    default: {
      const rs_torque_safety_t v = {c->torque_safety_max_Nm[j], c->torque_safety_factor, 0u};
      *cmd = RS_CMD_SEND_TORQUE_CONFIG_SAFETY;
      return rs_enc_torque_safety(m, joint_addr(j), &v);
    }
  }
}

/* The timeout reason of each configuration message (0x208 and 0x214 keep theirs). */
static jc_reason config_timeout(jc_phase p) {
  switch (p) {
    case JC_PHASE_SAFETY_CONFIG: return JC_REASON_SAFETY_CONFIG_TIMEOUT;
    case JC_PHASE_INACTIVITY_CONFIG: return JC_REASON_INACTIVITY_CONFIG_TIMEOUT;
    default: return JC_REASON_CONFIG_TIMEOUT;
  }
}

/* The phase after configuration phase p. abr2019: 0x213, 0x214, 0x215, 0x212, 0x208
 * (abr_jaco2's order), then the test torques; validate: 0x208, 0x214, gravity.
 * 0x214 only with an inactivity time. */
static jc_phase config_next(const jc_runtime *rt, jc_phase p) {
  const bool send_0x214 = rt->cfg.torque_inactivity_ms > 0.0f;
  if (abr2019(rt)) {
    switch (p) {
      case JC_PHASE_FEEDFORWARD_CONFIG: return send_0x214 ? JC_PHASE_INACTIVITY_CONFIG : JC_PHASE_PARAMS2_CONFIG;
      case JC_PHASE_INACTIVITY_CONFIG: return JC_PHASE_PARAMS2_CONFIG;
      case JC_PHASE_PARAMS2_CONFIG: return JC_PHASE_LIMITS_CONFIG;
      case JC_PHASE_LIMITS_CONFIG: return JC_PHASE_SAFETY_CONFIG;
      default: return JC_PHASE_TEST_TORQUE;
    }
  }
  if (p == JC_PHASE_SAFETY_CONFIG && send_0x214) return JC_PHASE_INACTIVITY_CONFIG;
  return JC_PHASE_GRAVITY;
}

/* Answers of a configuration exchange: a 0x3E from any joint is its refusal
 * (named at once, before any missing answer), then a missing answer, then (if
 * configured) a 0x3F that echoes another command. */
static jc_step check_acks(jc_runtime *rt, uint16_t cmd, uint8_t done, jc_reason timeout) {
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (jc_bm_reply(&rt->bm, j, RS_CMD_NACK) != NULL) return fail_cmd(rt, JC_REASON_CONFIG_NACK, (uint8_t)j, cmd);
  if (done != RT_ALL_JOINTS) return fail_cmd(rt, timeout, jc_rt_first_joint((uint8_t)~done & RT_ALL_JOINTS), cmd);
  if (rt->cfg.ack_echo_word >= 0) {
    for (unsigned j = 0; j < JC_NJ; ++j) {
      const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_ACK);
      uint32_t echoed = 0u;
      if (m == NULL || rs_msg_get_u32(m, (unsigned)rt->cfg.ack_echo_word, &echoed) != RS_OK || echoed != cmd)
        return fail_cmd(rt, JC_REASON_ACK_MISMATCH, (uint8_t)j, cmd);
    }
  }
  return JC_STEP_BUSY;
}

static jc_step step_config(jc_runtime *rt) {
  rs_msg_t msgs[JC_NJ];
  bool io_ok;
  jc_reason why;
  const jc_phase p = rt->seq.phase;
  uint16_t cmd = 0u;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (encode_config(rt, p, j, &msgs[j], &cmd) != RS_OK) return fail_cmd(rt, JC_REASON_ENCODE, (uint8_t)j, cmd);
  uint8_t done = request_all(rt, msgs, RT_ALL_JOINTS, RS_CMD_ACK, &io_ok, &why);
  if (!io_ok) return fail_cmd(rt, why, RT_NO_JOINT, cmd);
  if (check_acks(rt, cmd, done, config_timeout(p)) != JC_STEP_BUSY) return JC_STEP_FAILED;
  enter_phase(rt, config_next(rt, p));
  return JC_STEP_BUSY;
}

/* ---- torque commands before the switch */

/* Gain of the first-order filter on the measured torque in the gravity phase:
 * h / (18 ms + h), 0.1 per 2 ms step, so the filter's time constant (~19 ms)
 * stays the same at any period. */
static double gravity_filter_gain(const jc_runtime *rt) {
  const double h = (double)rt->cfg.period_ns;
  return h / (18e6 + h);
}

/* The holding torque of every joint: the filtered measured torque (what holds the
 * arm in position mode, the value an actuator checks a test torque against),
 * within gravity_meas_max_dev_Nm of g(q), or with gravity_from_measured = false
 * the model's g(q). Returns the joint out of bounds (GRAVITY_MISMATCH) or RT_NO_JOINT. */
static uint8_t hold_torque(const jc_runtime *rt, double hold[JC_NJ]) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!rt->cfg.gravity_from_measured) {
      hold[j] = rt->est.g_last_Nm[j];
      continue;
    }
    /* What holds the arm now, filtered (first order, ~19 ms): the value the
     * actuator validates the test torque against. Bounded by the model. */
    const double d = rt->est.tau_meas_filt_Nm[j] - rt->est.g_last_Nm[j];
    if (d > rt->cfg.gravity_meas_max_dev_Nm[j] || d < -rt->cfg.gravity_meas_max_dev_Nm[j]) return (uint8_t)j;
    hold[j] = rt->est.tau_meas_filt_Nm[j];
  }
  return RT_NO_JOINT;
}

/* Measured torque of joint j as the actuator reported it (its own frame, Nm) as
 * abr_jaco2 puts it into word 1: truncated to an integer, two's complement. */
static uint32_t measured_word(const jc_runtime *rt, unsigned j) {
  const double act = rt->est.state.tau_meas_Nm[j] / rt->jmap.tau_meas_scale[j];
  if (!(act > -1e6 && act < 1e6)) return 0u;
  return (uint32_t)(int32_t)act;
}

/* One exchange of torque commands (target, limited) with word 1 per joint, the
 * replies read into the state. mask_filter: joints whose measured torque feeds
 * the holding-torque filter (those still in position mode, where the measurement
 * is what holds the arm; in torque mode it is what we apply). Returns BUSY, or
 * FAILED with the fault latched; *lim gets the limit check. */
static jc_step torque_exchange(jc_runtime *rt, const double target[JC_NJ], const uint32_t word1[JC_NJ],
                               uint8_t mask_filter, jc_limit_out *lim) {
  jc_limits_apply(&rt->cfg.limits, target, rt->ctl.tau_cmd_Nm, rt->est.state.q_rad, rt->est.state.qd_rad_s, NULL, false,
                  lim);
  if (lim->fault != JC_REASON_NONE) return fail(rt, lim->fault, lim->fault_joint);
  memcpy(rt->ctl.tau_cmd_Nm, lim->tau_cmd_Nm, sizeof(rt->ctl.tau_cmd_Nm));
  rs_msg_t msgs[JC_NJ];
  uint16_t expect[JC_NJ][JC_ACT_MAX_REPLIES];
  uint8_t n_expect[JC_NJ];
  jc_act_status ss = jc_rt_encode_torque(rt, rt->ctl.tau_cmd_Nm, word1, msgs, expect, n_expect);
  if (ss == JC_ACT_OK)
    ss = jc_bm_exchange_each(&rt->bm, msgs, RT_ALL_JOINTS, (const uint16_t(*)[JC_ACT_MAX_REPLIES])expect, n_expect);
  if (ss != JC_ACT_OK) return fail(rt, jc_rt_send_fault(ss), RT_NO_JOINT);
  /* Once a joint may be in torque mode, a missing reply must not hold up its next command. */
  const int64_t wait = rt->seq.torque_mask != 0u ? feed_wait_ns(rt) : rt->cfg.startup_timeout_ns;
  jc_act_status st = JC_ACT_OK;
  uint8_t done = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + wait, &st);
  if (st == JC_ACT_ERR_IO) return fail(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
  if (switch_events_fail(rt, take_answers(rt))) return JC_STEP_FAILED;
  uint8_t bad = jc_rt_update_state(rt, done, RS_CMD_SEND_ALL_VALUES_1);
  if (bad != RT_NO_JOINT) return fail(rt, JC_REASON_NONFINITE, bad);
  if (rt->sv.state == JC_STATE_FAULT) return JC_STEP_FAILED; /* the trust check rejected a joint */
  done &= (uint8_t)~rt->est.unadopted_mask;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((done & (1u << j)) == 0u) {
      /* A joint whose 0x204 is due: its silence is bounded by that wait (SWITCH_TIMEOUT). */
      if ((rt->seq.switch_pending & (1u << j)) != 0u) continue;
      if (++rt->est.consecutive_bad[j] > rt->cfg.gravity_max_misses)
        return fail(rt, JC_REASON_GRAVITY_PHASE_MISS, (uint8_t)j);
      continue;
    }
    rt->est.consecutive_bad[j] = 0u;
    if ((mask_filter & (1u << j)) != 0u)
      rt->est.tau_meas_filt_Nm[j] += gravity_filter_gain(rt) * (rt->est.state.tau_meas_Nm[j] - rt->est.tau_meas_filt_Nm[j]);
  }
  rt->seq.phase_cycles++;
  if (done != RT_ALL_JOINTS) rt->seq.phase_misses++;
  return JC_STEP_BUSY;
}

/* validate: the holding torque at the current position, rate-limited from 0,
 * for at least gravity_cycles and until reached: the real arm refuses torque
 * mode unless applied and measured torques agree. */
static jc_step step_gravity(jc_runtime *rt) {
  jc_rt_update_gravity(rt);
  if (rt->seq.phase_cycles == 0u) memcpy(rt->est.tau_meas_filt_Nm, rt->est.state.tau_meas_Nm, sizeof(rt->est.tau_meas_filt_Nm));
  double target[JC_NJ];
  const uint8_t off = hold_torque(rt, target);
  if (off != RT_NO_JOINT) return fail(rt, JC_REASON_GRAVITY_MISMATCH, off);
  jc_limit_out lim;
  if (torque_exchange(rt, target, NULL, RT_ALL_JOINTS, &lim) != JC_STEP_BUSY) return JC_STEP_FAILED;
  /* Reached: this cycle's command needed no clamping. */
  bool reached = (lim.flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u;
  if (rt->seq.phase_cycles >= rt->cfg.gravity_cycles && reached) {
    rt->seq.phase = JC_PHASE_VALIDATE;
  } else if (rt->seq.phase_cycles >= 4u * rt->cfg.gravity_cycles) {
    return fail(rt, JC_REASON_GRAVITY_LIMIT, RT_NO_JOINT);
  }
  return JC_STEP_BUSY;
}

/* abr2019: test torques in the plan's command, the current position in word 0:
 * joints still in position mode get the test torque (cfg.test_torque) with the
 * measured torque in word 1 (cfg.test_word1), joints already switched their
 * holding torque, never the test torque. Until the command is reached unclamped
 * (the first round: and gravity_cycles have passed), then the 0x203 exchange. */
static jc_step step_test_torque(jc_runtime *rt) {
  jc_rt_update_gravity(rt);
  const uint8_t switched = rt->seq.switched_mask;
  if (rt->seq.phase_cycles == 0u && rt->seq.switch_round == 0u)
    memcpy(rt->est.tau_meas_filt_Nm, rt->est.state.tau_meas_Nm, sizeof(rt->est.tau_meas_filt_Nm));
  double hold[JC_NJ], target[JC_NJ];
  uint32_t word1[JC_NJ];
  const uint8_t off = hold_torque(rt, hold);
  if (off != RT_NO_JOINT) return fail(rt, JC_REASON_GRAVITY_MISMATCH, off);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const bool is_switched = (switched & (1u << j)) != 0u;
    target[j] = is_switched || rt->cfg.test_torque == JC_TEST_TORQUE_HOLD ? hold[j] : 0.0;
    word1[j] = !is_switched && rt->cfg.test_word1 == JC_TEST_WORD1_INT ? measured_word(rt, j) : 0u;
  }
  jc_limit_out lim;
  if (torque_exchange(rt, target, word1, (uint8_t)(RT_ALL_JOINTS & ~switched), &lim) != JC_STEP_BUSY)
    return JC_STEP_FAILED;
  /* The first round lasts gravity_cycles too: the holding torque is a filtered
   * measurement (sensor noise), and the entry torques (the payload fit, the
   * controller's start) are taken from it. */
  const uint32_t min_cycles = rt->seq.switch_round == 0u ? rt->cfg.gravity_cycles : 1u;
  if (rt->seq.phase_cycles >= min_cycles && (lim.flags & (JC_LIM_RATE_CLAMPED | JC_LIM_TAU_CLAMPED)) == 0u) {
    enter_phase(rt, JC_PHASE_SWITCH_TORQUE);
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

/* The replies of the joints fed a torque command in a switch exchange: their state, and
 * their misses count as in the test torques (a joint whose answer is due excepted). */
static jc_step fed_replies(jc_runtime *rt, uint8_t done, uint8_t fed) {
  if (fed == 0u) return JC_STEP_BUSY;
  uint8_t bad = jc_rt_update_state(rt, (uint8_t)(done & fed), RS_CMD_SEND_ALL_VALUES_1);
  if (bad != RT_NO_JOINT) return fail(rt, JC_REASON_NONFINITE, bad);
  if (rt->sv.state == JC_STATE_FAULT) return JC_STEP_FAILED; /* the trust check rejected a joint */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((fed & (1u << j)) == 0u || (rt->seq.switch_pending & (1u << j)) != 0u) continue;
    if ((done & ~rt->est.unadopted_mask & (1u << j)) != 0u) {
      rt->est.consecutive_bad[j] = 0u;
    } else if (++rt->est.consecutive_bad[j] > rt->cfg.gravity_max_misses) {
      return fail(rt, JC_REASON_GRAVITY_PHASE_MISS, (uint8_t)j);
    }
  }
  return JC_STEP_BUSY;
}

static jc_step enter_run(jc_runtime *rt);

/* After each exchange of the switch phase: an answer still due waits (the next step feeds)
 * until startup_timeout_ns, then it is asked again, up to switch_attempts, then
 * SWITCH_TIMEOUT. An answer 1 or 0 ends start-up at once in validate and in abr2019's last
 * round; else the round ends when every answer is in: another round of test torques for
 * the joints that stayed in position mode, or RUN. */
static jc_step switch_decide(jc_runtime *rt) {
  const bool last_round = !abr2019(rt) || rt->seq.switch_round + 1u >= rt->cfg.switch_rounds;
  if (rt->seq.switch_stayed != 0u && last_round) {
    rt->seq.switch_round++;
    return fail_cmd(rt, rt->seq.switch_stayed_reason, rt->seq.switch_stayed_joint, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
  }
  if (rt->seq.switch_pending != 0u) {
    if (++rt->seq.switch_wait >= answer_steps(rt) && rt->seq.switch_asks >= rt->cfg.switch_attempts)
      return fail_cmd(rt, JC_REASON_SWITCH_TIMEOUT, jc_rt_first_joint(rt->seq.switch_pending),
                      RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
    return JC_STEP_BUSY;
  }
  rt->seq.switch_round++;
  if (rt->seq.switch_stayed != 0u) {
    enter_phase(rt, JC_PHASE_TEST_TORQUE);
    return JC_STEP_BUSY;
  }
  return enter_run(rt);
}

/* 0x203(1) to the joints in ask (a new round: every joint not in torque mode yet; again:
 * those whose answer is missing), every other joint its last command (the holding torque
 * of a switched joint; a joint in position mode is held where it is) in the same write. */
static jc_step switch_ask(jc_runtime *rt, uint8_t ask) {
  static const uint16_t k_mode_reply[JC_ACT_MAX_REPLIES] = {RS_CMD_SWITCH_CONTROL_MODE_REPLY, 0u, 0u};
  rs_msg_t msgs[JC_NJ];
  uint16_t expect[JC_NJ][JC_ACT_MAX_REPLIES];
  uint8_t n_expect[JC_NJ];
  memset(n_expect, 0, sizeof(n_expect));
  memset(expect, 0, sizeof(expect));
  const uint8_t fed = (uint8_t)(RT_ALL_JOINTS & ~ask);
  if (fed != 0u) {
    const jc_act_status es = jc_rt_encode_torque(rt, rt->ctl.tau_cmd_Nm, NULL, msgs, expect, n_expect);
    if (es != JC_ACT_OK) return fail(rt, jc_rt_send_fault(es), RT_NO_JOINT);
  }
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((ask & (1u << j)) == 0u) continue;
    if (rs_enc_switch_mode_request(&msgs[j], joint_addr(j), RS_CTRL_MODE_TORQUE) != RS_OK)
      return fail_cmd(rt, JC_REASON_ENCODE, (uint8_t)j, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
    memcpy(expect[j], k_mode_reply, sizeof(k_mode_reply));
    n_expect[j] = 1u;
  }
  /* From here on any actuator asked may be in torque mode: a failure must run the stop,
   * and every step feeds it until its answer says otherwise. */
  rt->seq.torque_mask |= ask;
  rt->seq.switch_pending |= ask;
  rt->seq.switch_asks++;
  rt->seq.switch_wait = 0u;
  const jc_act_status xs =
      jc_bm_exchange_each(&rt->bm, msgs, RT_ALL_JOINTS, (const uint16_t(*)[JC_ACT_MAX_REPLIES])expect, n_expect);
  if (xs != JC_ACT_OK) return fail_cmd(rt, jc_rt_send_fault(xs), RT_NO_JOINT, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
  jc_act_status st = JC_ACT_OK;
  const uint8_t done = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + feed_wait_ns(rt), &st);
  if (st == JC_ACT_ERR_IO) return fail_cmd(rt, JC_REASON_BUS_IO, RT_NO_JOINT, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
  if (switch_events_fail(rt, take_answers(rt))) return JC_STEP_FAILED;
  if (fed_replies(rt, done, fed) != JC_STEP_BUSY) return JC_STEP_FAILED;
  return switch_decide(rt);
}

/* SWITCH_TORQUE: 0x203(1) to every joint not in torque mode yet (validate: all six at
 * once, any answer but 257 ends start-up; abr2019: the joints already switched get their
 * holding torque in the same write, and a joint answering 1 or 0 gets another round of
 * test torques and 0x203, up to switch_rounds, then its last answer is the fault). While
 * an answer is due, each step is a feed (the torque command with the last command to all
 * six, its replies waited for one reply timeout) in which a late 0x204 still counts. */
static jc_step step_switch(jc_runtime *rt) {
  if (rt->seq.switch_pending == 0u) {
    rt->seq.switch_stayed = 0u;
    rt->seq.switch_stayed_joint = RT_NO_JOINT;
    rt->seq.switch_stayed_reason = JC_REASON_NONE;
    rt->seq.switch_asks = 0u;
    return switch_ask(rt, (uint8_t)(RT_ALL_JOINTS & ~rt->seq.switched_mask));
  }
  if (rt->seq.switch_wait >= answer_steps(rt)) return switch_ask(rt, rt->seq.switch_pending);
  jc_limit_out lim;
  if (torque_exchange(rt, rt->ctl.tau_cmd_Nm, NULL, (uint8_t)(RT_ALL_JOINTS & ~rt->seq.torque_mask), &lim) !=
      JC_STEP_BUSY)
    return JC_STEP_FAILED;
  return switch_decide(rt);
}

/* Every joint answered 257: RUN. */
static jc_step enter_run(jc_runtime *rt) {
  jc_rt_goto(rt, JC_STATE_RUNNING, JC_REASON_TORQUE_MODE, RT_NO_JOINT);
  rt->seq.phase = JC_PHASE_RUN;
  jc_controller_reset(&rt->ctl.ctrl, &rt->est.state);
  /* The plan is made on the runtime's model (before the payload estimate: the
   * plan is kinematics only, which a payload does not change). */
  const jc_ctrl_model cm = {&rt->model, &rt->mdata};
  jc_trajectory_start(&rt->ctl.traj, &cm, rt->est.state.q_rad);
  if (rt->ctl.teleop_on) jc_tp_start(&rt->ctl.tp, &cm, rt->est.state.q_rad);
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
    if (rt->seq.torque_mask != 0u) {
      /* Joints may be in torque mode (switched in an earlier round, or an answer due):
       * the stop sequence takes over in the next cycle() and feeds them from there. */
      jc_rt_goto(rt, JC_STATE_STOPPING, rt->seq.stop_reason, RT_NO_JOINT);
      jc_rt_begin_stop(rt);
      return JC_STEP_FAILED;
    }
    /* Nothing was sent 0x203(1) yet. */
    if (rt->sv.state == JC_STATE_TORQUE_ENTRY) jc_rt_goto(rt, JC_STATE_STOPPING, rt->seq.stop_reason, RT_NO_JOINT);
    jc_rt_goto(rt, JC_STATE_SAFE, rt->seq.stop_reason, RT_NO_JOINT);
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
    case JC_PHASE_FEEDFORWARD_CONFIG:
    case JC_PHASE_INACTIVITY_CONFIG:
    case JC_PHASE_PARAMS2_CONFIG:
    case JC_PHASE_LIMITS_CONFIG:
    case JC_PHASE_SAFETY_CONFIG: return step_config(rt);
    case JC_PHASE_GRAVITY: return step_gravity(rt);
    case JC_PHASE_TEST_TORQUE: return step_test_torque(rt);
    case JC_PHASE_VALIDATE: return step_validate(rt);
    case JC_PHASE_SWITCH_TORQUE: return step_switch(rt);
    default: return JC_STEP_FAILED;
  }
}

/* The read-only monitor discovers with exactly the start-up's step. */
jc_step jc_rt_discover(jc_runtime *rt) { return step_discover(rt); }
