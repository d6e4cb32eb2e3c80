/* Record -> LCM messages (fw_telem_record.h), shared by jaco-fw and the MCU image. */
#include "fw_telem_record.h"

#include <math.h>
#include <string.h>

#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco_fw_event_t.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_fw_status_t.h"
#include "jaco_fw_teleop_t.h"

static int encode_cycle(const fw_telem_rec *r, uint8_t *buf, size_t cap, fw_telem_emit_fn emit, void *ctx)
{
  const jc_cycle_record *c = &r->cyc;
  const int64_t utime = fw_telem_utime(r->time_base, r->period_ns, c->cycle, c->t_ns);
  const int64_t wall_utime = c->t_ns / 1000;
  jaco_fw_joint_state_t js;
  memset(&js, 0, sizeof js);
  js.utime = utime;
  js.wall_utime = wall_utime;
  js.cycle = (int64_t)c->cycle;
  js.state = (int8_t)c->state;
  for (int j = 0; j < 6; j++) {
    js.q_rad[j] = c->q_rad[j];
    js.qd_rad_s[j] = c->qd_rad_s[j];
    js.tau_meas_Nm[j] = c->tau_meas_Nm[j];
    js.q_ref_rad[j] = c->q_ref_rad[j];
    js.qd_ref_rad_s[j] = c->qd_ref_rad_s[j];
    js.tau_ctrl_Nm[j] = c->tau_ctrl_Nm[j];
    js.tau_cmd_Nm[j] = c->tau_cmd_Nm[j];
    const bool have_temp = c->temperature_cycle[j] != 0u;
    js.temperature_degC[j] = have_temp ? (double)c->temperature_degC[j] : NAN;
    js.temperature_cycle[j] = have_temp ? (int64_t)c->temperature_cycle[j] : -1;
  }
  for (int k = 0; k < 3; k++) {
    js.finger_pos_deg[k] = (double)c->finger_pos_deg[k];
    js.finger_cmd_deg[k] = (double)c->finger_cmd_deg[k];
  }
  js.finger_mask = (int8_t)c->finger_mask;
  jaco_fw_status_t st;
  memset(&st, 0, sizeof st);
  st.utime = utime;
  st.wall_utime = wall_utime;
  st.time_base = (int8_t)r->time_base;
  st.cycle = (int64_t)c->cycle;
  st.state = (int8_t)c->state;
  st.phase = (int8_t)r->phase;
  st.fault = (int16_t)c->fault;
  st.period_ns = c->period_ns;
  st.compute_ns = c->compute_ns;
  st.deadline_misses = r->deadline_misses;
  st.missing_total = (int32_t)c->missing_total;
  st.late_total = (int32_t)c->late_total;
  st.corrupt_total = (int32_t)c->corrupt_total;
  st.error_total = (int32_t)c->error_total;
  st.duplicate_total = (int32_t)c->duplicate_total;
  st.conflict_total = (int32_t)c->conflict_total;
  st.stale_total = (int32_t)c->stale_total;
  st.op_state = (int8_t)c->op_state;
  st.op_flags = (int8_t)c->op_flags;
  st.op_reason = (int16_t)c->op_reason;
  st.replied_mask = (int8_t)c->replied_mask;
  st.stale_mask = (int8_t)c->stale_mask;
  st.limit_flags = (int32_t)c->limit_flags;
  st.telemetry_drops = (int64_t)r->drops;
  st.task_valid = (int8_t)(c->task_valid != 0u);
  if (c->task_valid) {
    const double *e = c->task_pos_err_m;
    st.task_pos_err_m = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    st.task_rot_err_rad = c->task_rot_err_rad;
  }
  int rc = 0;
  int n = jaco_fw_joint_state_t_encode(buf, 0, (int)cap, &js);
  if (n < 0 || emit(ctx, FW_CH_JOINTS, buf, (size_t)n) != 0) {
    rc = -1;
  }
  n = jaco_fw_status_t_encode(buf, 0, (int)cap, &st);
  if (n < 0 || emit(ctx, FW_CH_STATUS, buf, (size_t)n) != 0) {
    rc = -1;
  }
  if (c->tp_active) {
    jaco_fw_teleop_t tp;
    memset(&tp, 0, sizeof tp);
    tp.utime = utime;
    tp.wall_utime = wall_utime;
    tp.cycle = (int64_t)c->cycle;
    tp.mode = (int8_t)c->tp_mode;
    tp.flags = (int16_t)c->tp_flags;
    for (int i = 0; i < 3; i++) {
      tp.x_ref_m[i] = (double)c->tp_x_m[i];
      tp.v_ref_m_s[i] = (double)c->tp_v_m_s[i];
      tp.w_ref_rad_s[i] = (double)c->tp_w_rad_s[i];
    }
    for (int i = 0; i < 4; i++) tp.quat_ref[i] = (double)c->tp_quat[i];
    n = jaco_fw_teleop_t_encode(buf, 0, (int)cap, &tp);
    if (n < 0 || emit(ctx, FW_CH_TELEOP, buf, (size_t)n) != 0) {
      rc = -1;
    }
  }
  return rc;
}

void fw_telem_print_event(const fw_telem_rec *r)
{
  const jc_transition *t = &r->ev;
  const char *from = jc_state_name((jc_state)t->from);
  const char *to = jc_state_name((jc_state)t->to);
  const char *why = jc_reason_name((jc_reason)t->reason);
  if (t->joint != 0xFF) {
    port_status_print("jaco-fw: cycle %llu: %s -> %s (%s, joint %u)\n", (unsigned long long)t->cycle,
            from, to, why, (unsigned)t->joint + 1u);
  } else {
    port_status_print("jaco-fw: cycle %llu: %s -> %s (%s)\n", (unsigned long long)t->cycle, from, to, why);
  }
}

static int encode_event(const fw_telem_rec *r, uint8_t *buf, size_t cap, fw_telem_emit_fn emit, void *ctx)
{
  const jc_transition *t = &r->ev;
  const char *from = jc_state_name((jc_state)t->from);
  const char *to = jc_state_name((jc_state)t->to);
  const char *why = jc_reason_name((jc_reason)t->reason);
  jaco_fw_event_t ev;
  memset(&ev, 0, sizeof ev);
  ev.utime = fw_telem_utime(r->time_base, r->period_ns, t->cycle, r->ev_t_ns);
  ev.wall_utime = r->ev_t_ns / 1000;
  ev.cycle = (int64_t)t->cycle;
  ev.from_state = (int8_t)t->from;
  ev.to_state = (int8_t)t->to;
  ev.reason = (int16_t)t->reason;
  ev.joint = t->joint == 0xFF ? (int8_t)-1 : (int8_t)t->joint;
  ev.from_name = (char *)from;
  ev.to_name = (char *)to;
  ev.reason_name = (char *)why;
  int n = jaco_fw_event_t_encode(buf, 0, (int)cap, &ev);
  if (n < 0 || emit(ctx, FW_CH_EVENT, buf, (size_t)n) != 0) {
    return -1;
  }
  return 0;
}

int fw_telem_encode(const fw_telem_rec *r, uint8_t *buf, size_t cap, fw_telem_emit_fn emit, void *ctx)
{
  if (r->kind == FW_REC_EVENT) {
    return encode_event(r, buf, cap, emit, ctx);
  }
  if (r->kind == FW_REC_CYCLE) {
    return encode_cycle(r, buf, cap, emit, ctx);
  }
  return -1;
}

int64_t fw_telem_utime(uint8_t time_base, int32_t period_ns, uint64_t cycle, int64_t t_ns)
{
  if (time_base == FW_TIME_SIMULATED) {
    return (int64_t)cycle * (int64_t)period_ns / 1000;
  }
  return t_ns / 1000;
}

void fw_telem_push_events(port_telem *t, const jc_supervisor *sv, uint32_t *sent, uint8_t time_base,
                          int32_t period_ns)
{
  while (*sent < sv->n_transitions) {
    fw_telem_rec r;
    memset(&r, 0, sizeof r);
    r.kind = FW_REC_EVENT;
    r.time_base = time_base;
    r.period_ns = period_ns;
    r.ev_t_ns = port_clock_now_ns();
    if (jc_supervisor_transition(sv, *sent, &r.ev)) (void)port_telem_push(t, &r);
    (*sent)++;
  }
}
