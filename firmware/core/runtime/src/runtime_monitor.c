/* The read-only bus monitor: the start-up's discovery, then 0x01 polls behind
 * the allow-list guard (jaco/runtime.h). */
#include <string.h>

#include "runtime_internal.h"

/* 0x01 is what every public client, and our own start-up, sends to read the
 * positions before anything else: it carries no data and the 0x02 answer
 * reports state only. The other GET_* IDs of Kinova's header are left off: the
 * header's names do not establish what a request does (0x10
 * GET_POSITION_COMMAND and 0x14 GET_POSITION_COMMAND_ALL_VALUES move the arm),
 * and no public client sends 0x27, 0x29 or 0x2E. */
static const jc_guard_rule k_monitor_allow[] = {
    {RS_CMD_GET_ACTUALPOSITION, true},
};

size_t jc_monitor_allow_list(const jc_guard_rule **rules) {
  if (rules != NULL) *rules = k_monitor_allow;
  return sizeof(k_monitor_allow) / sizeof(k_monitor_allow[0]);
}

jc_rt_status jc_runtime_init_monitor(jc_runtime *rt, jc_bus_guard *guard, const jc_config *cfg,
                                     const jc_bus *bus, const jc_clock *clock) {
  if (rt == NULL || guard == NULL || cfg == NULL || bus == NULL || clock == NULL) return JC_RT_ERR_NULL;
  const jc_guard_rule *rules = NULL;
  const size_t n = jc_monitor_allow_list(&rules);
  const jc_act_status gs = jc_bus_guard_init(guard, bus, cfg->framing, rules, n);
  if (gs != JC_ACT_OK) {
    memset(rt, 0, sizeof(*rt));
    memcpy(rt->config_error, "framing", sizeof("framing"));
    return gs == JC_ACT_ERR_NULL ? JC_RT_ERR_NULL : JC_RT_ERR_CONFIG;
  }
  const jc_bus seam = jc_bus_guard_seam(guard);
  const jc_rt_status st = jc_runtime_init(rt, cfg, &seam, clock);
  if (st != JC_RT_OK) return st;
  rt->mon.guard = guard;
  return JC_RT_OK;
}

/* The 0x02 words of the joints in mask into out (actuator frame). */
static void fill_values(const jc_runtime *rt, uint8_t mask, jc_monitor_sample *out) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((mask & (1u << j)) == 0u) continue;
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_ACTUALPOSITION);
    rs_motion_state_t ms;
    if (m == NULL || rs_dec_actual_position(m, &ms) != RS_OK) continue;
    out->current_A[j] = (double)ms.current_A;
    out->position_deg[j] = (double)ms.position_deg;
    out->velocity_deg_s[j] = (double)ms.velocity_degps;
    out->torque_Nm[j] = (double)ms.torque_Nm;
  }
}

/* What every step reports besides the values: events since the last poll,
 * the pose against the limits, the gravity deviation; then the record. */
static void finish_step(jc_runtime *rt, int64_t t0, jc_monitor_sample *s, jc_cycle_record *rec) {
  s->error_mask = jc_bm_error_mask(&rt->bm);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if ((s->error_mask & (1u << j)) != 0u) {
      s->error_type[j] = rt->bm.error_type[j];
      rt->mon.error_polls[j]++;
    }
    uint32_t v = 0u;
    if (jc_bm_mode_report(&rt->bm, j, &v)) {
      s->mode_report_mask |= (uint8_t)(1u << j);
      s->mode_report[j] = v;
    }
  }
  jc_bm_clear_events(&rt->bm);
  if (rt->est.have_state) {
    jc_rt_update_gravity(rt);
    s->pose_limit_mask = jc_limits_position_outside(&rt->cfg.limits, rt->est.state.q_rad);
    for (unsigned j = 0; j < JC_NJ; ++j)
      s->gravity_dev_Nm[j] = rt->est.state.tau_meas_Nm[j] - rt->est.g_last_Nm[j];
  }
  /* Position mode: the reference is the measured state, nothing is commanded. */
  memcpy(rt->ctl.ref.q_rad, rt->est.state.q_rad, sizeof(rt->ctl.ref.q_rad));
  memset(rt->ctl.ref.qd_rad_s, 0, sizeof(rt->ctl.ref.qd_rad_s));
  const double zero[JC_NJ] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  jc_cycle_record r;
  jc_rt_fill_record(rt, &r, t0, 0, s->replied_mask, 0u, zero, 0u);
  jc_recorder_push(&rt->record.recorder, &r);
  rt->record.last = r;
  if (rec != NULL) *rec = r;
}

static jc_step discover(jc_runtime *rt, int64_t t0, jc_monitor_sample *s, jc_cycle_record *rec) {
  rt->seq.cycle++;
  jc_rt_goto(rt, JC_STATE_DISCOVERY, JC_REASON_START, RT_NO_JOINT);
  rt->seq.phase = JC_PHASE_DISCOVER;
  const jc_step r = jc_rt_discover(rt);
  if (r == JC_STEP_BUSY) {
    rt->mon.discovered = true;
    s->replied_mask = jc_bm_complete(&rt->bm);
    fill_values(rt, s->replied_mask, s);
  }
  finish_step(rt, t0, s, rec);
  return r == JC_STEP_BUSY ? JC_STEP_BUSY : JC_STEP_FAILED;
}

static jc_step poll(jc_runtime *rt, int64_t t0, int64_t timeout_ns, jc_monitor_sample *s, jc_cycle_record *rec) {
  rt->seq.cycle++;
  s->poll = rt->mon.polls + 1u;
  rs_msg_t msgs[JC_NJ];
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (rs_enc_get_actual_position(&msgs[j], (uint8_t)(RS_ADDR_JOINT_FIRST + j)) != RS_OK) {
      jc_rt_fault(rt, JC_REASON_ENCODE, (uint8_t)j);
      finish_step(rt, t0, s, rec);
      return JC_STEP_FAILED;
    }
  }
  const uint32_t refused_before = rt->mon.guard->writes_refused;
  const uint16_t expect = RS_CMD_SEND_ACTUALPOSITION;
  const jc_act_status xs = jc_bm_exchange(&rt->bm, msgs, RT_ALL_JOINTS, &expect, 1u);
  if (xs != JC_ACT_OK) {
    const jc_reason why =
        rt->mon.guard->writes_refused != refused_before ? JC_REASON_MONITOR_REFUSED : jc_rt_send_fault(xs);
    jc_rt_fault(rt, why, RT_NO_JOINT);
    finish_step(rt, t0, s, rec);
    return JC_STEP_FAILED;
  }
  rt->mon.polls++;
  jc_act_status st = JC_ACT_OK;
  const uint8_t done = jc_bm_collect(&rt->bm, jc_bm_write_ns(&rt->bm) + timeout_ns, &st);
  if (st == JC_ACT_ERR_IO) {
    jc_rt_fault(rt, JC_REASON_BUS_IO, RT_NO_JOINT);
    finish_step(rt, t0, s, rec);
    return JC_STEP_FAILED;
  }
  s->missing_mask = (uint8_t)(~done & RT_ALL_JOINTS);
  /* NaN/inf is reported, not used; the rest goes through the start-up's
   * plausibility check and state update. */
  uint8_t usable = done;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const rs_msg_t *m = jc_bm_reply(&rt->bm, j, RS_CMD_SEND_ACTUALPOSITION);
    rs_motion_state_t ms;
    if ((done & (1u << j)) == 0u || m == NULL || rs_dec_actual_position(m, &ms) != RS_OK) continue;
    if (ms.nonfinite_mask != 0u) {
      s->nonfinite_mask |= (uint8_t)(1u << j);
      rt->mon.nonfinite[j]++;
      usable &= (uint8_t)~(1u << j);
    }
  }
  (void)jc_rt_update_state(rt, usable, RS_CMD_SEND_ACTUALPOSITION);
  s->implausible_mask = rt->est.implausible_mask;
  for (unsigned j = 0; j < JC_NJ; ++j)
    if ((s->implausible_mask & (1u << j)) != 0u) rt->mon.implausible[j]++;
  s->replied_mask = (uint8_t)(usable & ~s->implausible_mask);
  fill_values(rt, s->replied_mask, s);
  finish_step(rt, t0, s, rec);
  return JC_STEP_BUSY;
}

jc_step jc_runtime_monitor(jc_runtime *rt, int64_t poll_timeout_ns, jc_monitor_sample *out, jc_cycle_record *rec) {
  if (rt == NULL || rt->mon.guard == NULL || poll_timeout_ns <= 0) return JC_STEP_FAILED;
  if (rt->seq.phase == JC_PHASE_RELEASED) {
    if (rec != NULL) *rec = rt->record.last;
    return JC_STEP_DONE;
  }
  jc_monitor_sample local;
  jc_monitor_sample *s = out != NULL ? out : &local;
  memset(s, 0, sizeof(*s));
  const int64_t t0 = jc_rt_now_ns(rt);
  s->t_ns = t0;
  if (!rt->mon.discovered) return discover(rt, t0, s, rec);
  return poll(rt, t0, poll_timeout_ns, s, rec);
}
