/* The controller's run, shared by jaco-fw and the MCU image (fw_run.h). */
#include "fw_run.h"

#include <errno.h>
#include <inttypes.h>
#include <string.h>

#include "fw_options.h"
#include "fw_telem_record.h"
#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"

/* The messages' clock: realtime stamps the port's clock; lockstep runs the cycles back to
 * back, each one period of the simulator's physics, so its time is cycle x period (the
 * time RUN and the stop already count in). */
static uint8_t time_base(const fw_run *r)
{
  return r->realtime ? (uint8_t)FW_TIME_MONOTONIC : (uint8_t)FW_TIME_SIMULATED;
}

static int32_t period_ns(const fw_run *r)
{
  return (int32_t)r->cfg->period_ns;
}

/* Cycle thread: hand new supervisor transitions to the publisher. */
static void push_events(fw_run *r)
{
  if (r->telem) {
    fw_telem_push_events(r->telem, jc_runtime_supervisor(r->rt), &r->events_sent, time_base(r), period_ns(r));
  }
}

/* Cycle thread (start-up steps and cycles): one record and the phase it ran in, copied
 * into the ring. */
static void push_cycle(fw_run *r, const jc_cycle_record *rec, jc_phase phase)
{
  /* A step that did not step (and DONE) hands back the last record again: publish it once. */
  if (!r->telem || rec->cycle == r->last_pushed_cycle) {
    return;
  }
  r->last_pushed_cycle = rec->cycle;
  fw_telem_rec t;
  t.kind = FW_REC_CYCLE;
  t.time_base = time_base(r);
  t.phase = (uint8_t)phase;
  t.period_ns = period_ns(r);
  t.deadline_misses = r->deadline_misses;
  t.drops = port_telem_dropped(r->telem);
  t.cyc = *rec;
  (void)port_telem_push(r->telem, &t);
}

/* Every start-up step is published like a cycle (its state and phase): the discovery and
 * the gravity torques of torque entry are in the log. The step that enters RUNNING is torque
 * entry's last exchange and goes out as TORQUE_ENTRY, without a teleop reference, so the
 * RUNNING messages are the control cycles jaco-fw counts. A copy on the stack, as a cycle's. */
static void push_startup_step(fw_run *r, jc_phase phase)
{
  jc_cycle_record rec = *jc_runtime_last_record(r->rt);
  if (rec.state == (uint8_t)JC_STATE_RUNNING) {
    rec.state = (uint8_t)JC_STATE_TORQUE_ENTRY;
    rec.tp_active = 0u;
  }
  push_cycle(r, &rec, phase);
}

static void wait_slot(const fw_run_platform *p, int64_t slot)
{
  if (p && p->wait_slot) {
    p->wait_slot(p->ctx, slot);
  } else {
    (void)port_clock_sleep_until_ns(slot);
  }
}

static void after_step(const fw_run_platform *p)
{
  if (p && p->after_step) {
    p->after_step(p->ctx);
  }
}

/* Before a start-up step or cycle: the operator's stop, requested in this very step. */
static void operator_step(fw_run *r, const fw_run_platform *p)
{
  if (!p || !p->op_step) {
    return;
  }
  jc_reason why = p->op_step(p->ctx, r->rt, port_clock_now_ns());
  if (why != JC_REASON_NONE && !r->stop_requested) {
    jc_runtime_request_stop_for(r->rt, why);
    r->stop_requested = true;
    r->stop_cause = "operator";
    r->op_stop_reason = why;
  }
}

/* Before a cycle, after the operator's step: the teleoperation input. */
static void teleop_input(fw_run *r, const fw_run_platform *p)
{
  if (p && p->tp_input) {
    p->tp_input(p->tp_ctx, r->rt, port_clock_now_ns());
  }
}

int fw_run_init_runtime(jc_runtime *rt, const jc_config *cfg, port_bus_link *link, const char *prog)
{
  link->bus = NULL;
  link->write_timeout_ns = cfg->reply_timeout_ns;
  jc_bus bus = port_bus_seam(link);
  jc_clock clk = port_clock_seam();
  jc_rt_status rs = jc_runtime_init(rt, cfg, &bus, &clk);
  if (rs != JC_RT_OK) {
    port_status_print("%s: configuration rejected by the runtime: %s (%s)\n", prog, rt->config_error,
                      jc_rt_status_name(rs));
    return FW_EXIT_USAGE;
  }
  return FW_EXIT_OK;
}

void fw_run_begin(fw_run *r, jc_runtime *rt, const jc_config *cfg, fw_stats *stats, port_telem *telem,
                  bool realtime, double duration_s, jc_recorder *fault_snapshot)
{
  r->rt = rt;
  r->cfg = cfg;
  r->stats = stats;
  r->telem = telem;
  r->realtime = realtime;
  r->duration_s = duration_s;
  r->fault_snapshot = fault_snapshot;
  r->summary_extra = NULL;
  r->summary_ctx = NULL;
  r->startup_steps = 0;
  r->reached_torque = false;
  r->stop_requested = false;
  r->stop_incomplete = false;
  r->stop_cause = "-";
  r->op_stop_reason = JC_REASON_NONE;
  r->running_cycles = 0;
  r->starts = 0;
  r->not_enabled = false;
  r->stop_bound_cycles = 0;
  r->have_snapshot = false;
  r->deadline_misses = 0;
  r->events_sent = 0;
  r->last_pushed_cycle = UINT64_MAX;
  fw_stats_reset(r->stats);
}

void fw_run_startup(fw_run *r, const fw_run_platform *p)
{
  const int64_t period = r->cfg->period_ns;
  int64_t slot = port_clock_now_ns();
  /* One exchange per period (each blocks at most startup_timeout). */
  jc_step st;
  uint64_t steps = 0;
  r->starts++;
  for (;;) {
    operator_step(r, p);
    /* The phase the step runs in; IDLE's step is the discovery. */
    jc_phase phase = jc_runtime_phase(r->rt);
    if (phase == JC_PHASE_IDLE) {
      phase = JC_PHASE_DISCOVER;
    }
    st = jc_runtime_step_startup(r->rt);
    push_startup_step(r, phase);
    if (st != JC_STEP_BUSY) {
      break;
    }
    push_events(r);
    after_step(p);
    if (port_stop_requested() && !r->stop_requested) {
      jc_runtime_request_stop(r->rt);
      r->stop_requested = true;
      r->stop_cause = "signal";
    }
    if (++steps > 100000u) {
      /* The core bounds every start-up exchange; this is the last guard. */
      port_status_print("jaco-fw: start-up did not finish in %" PRIu64 " steps: stopping\n", steps);
      jc_runtime_request_stop(r->rt);
      r->stop_requested = true;
      r->stop_cause = "signal";
      break;
    }
    if (r->realtime) {
      slot += period;
      int64_t now = port_clock_now_ns();
      if (slot < now) {
        slot = now;
      }
      wait_slot(p, slot);
    }
  }
  push_events(r);
  after_step(p);
  r->startup_steps = steps + 1u;
  r->reached_torque = st == JC_STEP_READY;
  if (r->reached_torque) {
    port_status_print("jaco-fw: torque mode on all joints after %" PRIu64 " start-up steps\n", r->startup_steps);
  }
}

void fw_run_cycles(fw_run *r, const fw_run_platform *p)
{
  const jc_config *cfg = r->cfg;
  const int64_t period = cfg->period_ns;
  if (p && p->cycle_phase) {
    p->cycle_phase(p->ctx, true);
  }
  /* From here to the end of the stop nothing allocates or prints. */
  const uint64_t dur_cycles = r->duration_s > 0 ? (uint64_t)(r->duration_s * 1e9 / (double)period + 0.5) : 0;
  /* Stop sequence bound: brake, ramp, the switch attempts and a margin. */
  r->stop_bound_cycles =
      (uint64_t)((cfg->stop_ramp_ns + cfg->stop_brake_ns) / period) + 50u * (uint64_t)cfg->stop_switch_attempts + 5000u;
  uint64_t stop_cycles = 0;
  jc_cycle_record rec;
  memset(&rec, 0, sizeof rec);
  uint64_t last_cycle = UINT64_MAX;
  int64_t slot = port_clock_now_ns();
  for (;;) {
    if (r->realtime) {
      slot += period;
      int64_t now = port_clock_now_ns();
      if (now > slot + period) {
        slot = now; /* more than a whole period behind: re-phase, do not burst */
      }
      wait_slot(p, slot);
      fw_hist_add(&r->stats->wake_late, port_clock_now_ns() - slot);
    }
    operator_step(r, p);
    teleop_input(r, p);
    const jc_phase phase = jc_runtime_phase(r->rt);
    jc_step st = jc_runtime_cycle(r->rt, &rec);
    if (r->realtime) {
      int64_t end = port_clock_now_ns();
      fw_hist_add(&r->stats->cycle_busy, end - slot);
      if (end > slot + period) {
        r->deadline_misses++;
        r->stats->deadline_misses++;
      }
    }
    /* DONE hands back the last cycle's record again: count it once. */
    if (rec.cycle != last_cycle) {
      fw_stats_add_record(r->stats, &rec);
      push_cycle(r, &rec, phase);
      last_cycle = rec.cycle;
    }
    push_events(r);
    after_step(p);
    if (st == JC_STEP_DONE) {
      break;
    }
    if (rec.state == JC_STATE_RUNNING) {
      r->running_cycles++;
    }
    if (!r->stop_requested && (port_stop_requested() || (dur_cycles && r->running_cycles >= dur_cycles))) {
      jc_runtime_request_stop(r->rt);
      r->stop_requested = true;
      r->stop_cause = port_stop_requested() ? "signal" : "duration";
    }
    if (!r->stop_requested && rec.state == JC_STATE_FAULT) {
      r->stop_cause = "fault";
    }
    if (rec.state == JC_STATE_FAULT && !r->have_snapshot && r->fault_snapshot) {
      /* A copy into static storage: no allocation, no system call. */
      *r->fault_snapshot = *jc_runtime_recorder(r->rt);
      r->have_snapshot = true;
    }
    /* Anything but RUNNING (the stop, a fault, a start-up that never reached
     * torque mode) must end by itself within the bound. */
    if (r->stop_requested || rec.state != JC_STATE_RUNNING) {
      if (++stop_cycles > r->stop_bound_cycles) {
        r->stop_incomplete = true;
        break;
      }
    }
  }
  if (p && p->cycle_phase) {
    p->cycle_phase(p->ctx, false);
  }
}

void fw_run_all(fw_run *r, const fw_run_platform *p)
{
  if (!p || !p->op_wait) {
    fw_run_startup(r, p);
    fw_run_cycles(r, p);
    return;
  }
  for (bool first = true;; first = false) {
    bool timed_out = false;
    if (!p->op_wait(p->ctx, r->rt, first, &timed_out)) {
      if (timed_out) {
        port_status_print("jaco-fw: not enabled within the operator's enable timeout: ending the run\n");
        jc_runtime_request_stop_for(r->rt, JC_REASON_OP_NOT_ENABLED);
        r->not_enabled = true;
        r->stop_cause = "operator";
        r->op_stop_reason = JC_REASON_OP_NOT_ENABLED;
      } else if (port_stop_requested()) {
        jc_runtime_request_stop(r->rt);
        r->stop_cause = "signal";
      }
      /* Before the first start-up the request releases at once (nothing was sent). The
       * operator's frames once more: the emergency and status of that end. */
      if (p->op_step) {
        (void)p->op_step(p->ctx, r->rt, port_clock_now_ns());
      }
      push_events(r);
      after_step(p);
      r->stop_requested = true;
      return;
    }
    if (!first) {
      if (jc_runtime_rearm(r->rt) != JC_RT_OK) {
        return;
      }
      port_status_print("jaco-fw: re-armed by the operator: start-up %u\n", (unsigned)r->starts + 1u);
      r->stop_requested = false;
      r->stop_cause = "-";
    }
    fw_run_startup(r, p);
    fw_run_cycles(r, p);
    /* The end of this start-up's stop on the operator bus too (SAFE or FAULT, its
     * emergency): the last step's frames went out before its transition. */
    (void)p->op_step(p->ctx, r->rt, port_clock_now_ns());
    const bool operator_stop = r->stop_requested && strcmp(r->stop_cause, "operator") == 0;
    if (!operator_stop || r->stop_incomplete || jc_runtime_state(r->rt) != JC_STATE_SAFE ||
        jc_runtime_fault(r->rt) != JC_REASON_NONE || port_stop_requested()) {
      return;
    }
  }
}

static void dump_recorder(const fw_run *r, const char *path)
{
  const jc_recorder *rec = r->have_snapshot ? r->fault_snapshot : jc_runtime_recorder(r->rt);
  size_t n = jc_recorder_count(rec);
  FILE *f = NULL;
  if (path && path[0]) {
    f = fopen(path, "w");
    if (!f) {
      port_status_print("jaco-fw: cannot write the flight recorder to %s: %s\n", path, strerror(errno));
    }
  }
  if (f) {
    fprintf(f, "cycle,t_ns,period_ns,compute_ns,state,fault,replied_mask,stale_mask,limit_flags,"
               "missing,late,corrupt,errors");
    const char *groups[] = {"q_rad", "qd_rad_s", "q_ref_rad", "tau_meas_Nm", "tau_ctrl_Nm", "tau_cmd_Nm"};
    for (int g = 0; g < 6; g++) {
      for (int j = 1; j <= 6; j++) {
        fprintf(f, ",%s%d", groups[g], j);
      }
    }
    /* The operator bus's state, then teleoperation and the fingers: the columns before
     * each keep their places. */
    fprintf(f, ",op_state,op_flags,op_reason");
    fprintf(f, ",tp_active,tp_mode,tp_flags,tp_x_m1,tp_x_m2,tp_x_m3,tp_quat_w,tp_quat_x,tp_quat_y,tp_quat_z,"
               "tp_v_m_s1,tp_v_m_s2,tp_v_m_s3,tp_w_rad_s1,tp_w_rad_s2,tp_w_rad_s3");
    fprintf(f, ",finger_mask,finger_pos_deg1,finger_pos_deg2,finger_pos_deg3,finger_cmd_deg1,finger_cmd_deg2,"
               "finger_cmd_deg3\n");
    for (size_t i = 0; i < n; i++) {
      const jc_cycle_record *c = jc_recorder_at(rec, i);
      fprintf(f, "%" PRIu64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%u,%u,%u,%u,%u,%u,%u,%u,%u", c->cycle,
              c->t_ns, c->period_ns, c->compute_ns, (unsigned)c->state, (unsigned)c->fault, (unsigned)c->replied_mask, (unsigned)c->stale_mask,
              (unsigned)c->limit_flags, (unsigned)c->missing_total, (unsigned)c->late_total, (unsigned)c->corrupt_total, (unsigned)c->error_total);
      const double *v[] = {c->q_rad, c->qd_rad_s, c->q_ref_rad, c->tau_meas_Nm, c->tau_ctrl_Nm, c->tau_cmd_Nm};
      for (int g = 0; g < 6; g++) {
        for (int j = 0; j < 6; j++) {
          fprintf(f, ",%.9g", v[g][j]);
        }
      }
      fprintf(f, ",%u,%u,%u", (unsigned)c->op_state, (unsigned)c->op_flags, (unsigned)c->op_reason);
      fprintf(f, ",%u,%u,%u", (unsigned)c->tp_active, (unsigned)c->tp_mode, (unsigned)c->tp_flags);
      const float *tv[] = {c->tp_x_m, c->tp_quat, c->tp_v_m_s, c->tp_w_rad_s};
      const int tn[] = {3, 4, 3, 3};
      for (int g = 0; g < 4; g++) {
        for (int k = 0; k < tn[g]; k++) {
          fprintf(f, ",%.9g", (double)tv[g][k]);
        }
      }
      fprintf(f, ",%u", (unsigned)c->finger_mask);
      for (int k = 0; k < 3; k++) fprintf(f, ",%.9g", (double)c->finger_pos_deg[k]);
      for (int k = 0; k < 3; k++) fprintf(f, ",%.9g", (double)c->finger_cmd_deg[k]);
      fputc('\n', f);
    }
    fclose(f);
    port_status_print("jaco-fw: flight recorder (%lu cycles up to the fault) written to %s\n", (unsigned long)n, path);
    return;
  }
  /* No file: the last few cycles on stderr. */
  size_t first = n > 8 ? n - 8 : 0;
  port_status_print("jaco-fw: flight recorder, last %lu of %lu cycles (--fault-dump FILE for all):\n",
                    (unsigned long)(n - first), (unsigned long)n);
  for (size_t i = first; i < n; i++) {
    const jc_cycle_record *c = jc_recorder_at(rec, i);
    port_status_print("  cycle %" PRIu64 " %s replied 0x%02x stale 0x%02x limits 0x%x miss %u corrupt %u err %u tau_cmd",
            c->cycle, jc_state_name((jc_state)c->state), (unsigned)c->replied_mask, (unsigned)c->stale_mask, (unsigned)c->limit_flags,
            (unsigned)c->missing_total, (unsigned)c->corrupt_total, (unsigned)c->error_total);
    for (int j = 0; j < 6; j++) {
      port_status_print(" %.3f", c->tau_cmd_Nm[j]);
    }
    port_status_print("\n");
  }
}

static void print_bus_summary(const fw_run *r, const port_bus_counters_t *bc, FILE *f)
{
  const jc_bus_master *bm = jc_runtime_bus(r->rt);
  fprintf(f, "bus per joint          exchanges  missing  late  corrupt  errors  nonfinite\n");
  for (unsigned j = 0; j < 6; j++) {
    const jc_act_counters *c = jc_runtime_counters(r->rt, j);
    fprintf(f, "  joint %u              %9u  %7u  %4u  %7u  %6u  %9u\n", j + 1, (unsigned)c->exchanges, (unsigned)c->missing,
            (unsigned)c->late, (unsigned)c->corrupt, (unsigned)c->errors, (unsigned)c->nonfinite);
  }
  /* Reply bookkeeping per joint 1..6 (docs/firmware-core.md, cycle tagging), on lines of
   * their own so the table above keeps its columns. */
  static const char *const k_what[3] = {"duplicates", "conflicts", "stale"};
  for (unsigned k = 0; k < 3; k++) {
    fprintf(f, "bus %-19s", k_what[k]);
    for (unsigned j = 0; j < 6; j++) {
      const jc_act_counters *c = jc_runtime_counters(r->rt, j);
      fprintf(f, " %u", k == 0 ? (unsigned)c->duplicates : k == 1 ? (unsigned)c->conflicts : (unsigned)c->stale);
    }
    fputc('\n', f);
  }
  fprintf(f, "bus totals             corrupt bytes %u, unattributed %u, seam errors %u, writes %u\n",
          (unsigned)jc_bm_corrupt_bytes(bm), (unsigned)bm->unattributed, (unsigned)bm->io_errors, (unsigned)bm->writes);
  fprintf(f, "serial                 tx %" PRIu64 " B, rx %" PRIu64 " B, read timeouts %" PRIu64 ", io errors %" PRIu64 "\n",
          bc->bytes_tx, bc->bytes_rx, bc->read_timeouts,
          bc->io_errors);
}

/* The bus plan of the configured cycle and its budget at the configured baud
 * (the port opens 8N1), for both duplex models: the arm's is not public, and
 * neither is the actuators' reply latency, which comes on top. The round
 * robin's worst cycle (one joint's 0x14 with its reply set) is the one shown. */
void fw_run_print_plan(const jc_config *cfg, uint32_t baud)
{
  rs_budget_params_t p;
  rs_budget_params_default(&p);
  p.baud = baud;
  p.framing = cfg->framing;
  p.rate_Hz = (uint32_t)(1e9 / (double)cfg->period_ns + 0.5);
  rs_budget_t b[2];
  const bool plan_0x200 = cfg->plan_command == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
  const char *what = !plan_0x200 ? "0x14 to each joint"
                     : cfg->plan_round_robin ? "0x200 + round robin (one joint a cycle on 0x14)"
                                             : "0x200 to each joint, one 0x15 reply each";
  for (int d = 0; d < 2; d++) {
    p.duplex = d == 0 ? RS_DUPLEX_HALF : RS_DUPLEX_FULL;
    bool have = false;
    for (unsigned rr = 0; rr < (plan_0x200 && cfg->plan_round_robin ? JC_NJ : 1u); rr++) {
      rs_plan_t plan;
      rs_budget_t one;
      rs_status_t st = !plan_0x200 ? rs_plan_torque(&plan, cfg->replies_per_cmd)
                       : cfg->plan_round_robin ? rs_plan_round_robin(&plan, rr, cfg->replies_per_cmd)
                                               : rs_plan_torque_0x200(&plan);
      if (st != RS_OK || rs_budget_compute(&plan, &p, &one) != RS_OK) {
        port_status_print("jaco-fw: plan budget not computable at %u baud\n", (unsigned)baud);
        return;
      }
      if (!have || one.bus_time_ns > b[d].bus_time_ns) b[d] = one;
      have = true;
    }
  }
  port_status_print("jaco-fw: plan %s%s: %u messages, %u bytes/cycle\n", what,
                    !plan_0x200 ? (cfg->replies_per_cmd == 3u ? ", replies 0x15 0x16 0x17" : ", replies 0x15 0x16") : "",
                    (unsigned)b[0].msgs_per_cycle, (unsigned)b[0].bytes_per_cycle);
  port_status_print("jaco-fw: plan on the wire at %u baud 8N1 %s: %.1f us half duplex, %.1f us full duplex "
                    "(+ the actuators' reply latency, not public)\n",
                    (unsigned)baud, rs_framing_name(cfg->framing), (double)b[0].bus_time_ns / 1e3,
                    (double)b[1].bus_time_ns / 1e3);
  port_status_print("jaco-fw: plan margin against the %.1f us period: %.1f %% half, %.1f %% full duplex; "
                    "highest rate with a 20 %% margin %u / %u Hz\n",
                    (double)b[0].period_ns / 1e3, 100.0 - (double)b[0].load_permille / 10.0,
                    100.0 - (double)b[1].load_permille / 10.0, (unsigned)b[0].max_rate_Hz,
                    (unsigned)b[1].max_rate_Hz);
  if (cfg->fingers) {
    /* One finger a cycle in turn (runtime.h): one 20-byte message out and its 20-byte reply. */
    const double rate_hz = 1e9 / (double)cfg->period_ns;
    const double frame = cfg->framing == RS_FRAMING_RAW ? 20.0 : (double)b[0].bytes_per_cycle / (double)b[0].msgs_per_cycle;
    port_status_print("jaco-fw: plan + fingers 0x16..0x18: one 0x01/0x10 and its reply a cycle, +%.0f bytes/cycle "
                      "(%.1f us more half duplex at %u baud), each finger at %.1f Hz\n",
                      2.0 * frame, 2.0 * frame * 10.0 * 1e6 / (double)baud, (unsigned)baud, rate_hz / 3.0);
  }
  if (!b[0].fits) {
    port_status_print("jaco-fw: WARNING: at %u baud the plan leaves less than 20 %% of the period idle on a half-duplex "
                      "bus (rs485-budget --baud %u)\n", (unsigned)baud, (unsigned)baud);
  }
}

int fw_run_report(fw_run *r, const port_bus_counters_t *bus_counters, uint64_t telem_publish_errors,
                  const char *fault_dump, FILE *out)
{
  int exit_code = FW_EXIT_OK;
  jc_state final = jc_runtime_state(r->rt);
  jc_reason fault = jc_runtime_fault(r->rt);
  if (r->stop_incomplete) {
    port_status_print("jaco-fw: the runtime did not release the bus within %" PRIu64 " cycles after leaving RUNNING\n",
            r->stop_bound_cycles);
  }
  if (final == JC_STATE_FAULT || fault != JC_REASON_NONE) {
    uint8_t fj = jc_runtime_fault_joint(r->rt);
    port_status_print("jaco-fw: FAULT %s%s", jc_reason_name(fault), fj != 0xFF ? " on joint " : "");
    if (fj != 0xFF) {
      port_status_print("%u", (unsigned)fj + 1u);
    }
    /* A start-up refusal or timeout names the message it answered (0x213, 0x208, 0x203...). */
    const uint16_t fcmd = jc_runtime_fault_command(r->rt);
    if (fcmd != 0u) {
      port_status_print(" (command 0x%X %s)", (unsigned)fcmd, rs_cmd_name(fcmd));
    }
    port_status_print("\n");
    dump_recorder(r, fault_dump);
    exit_code = FW_EXIT_FAULT;
  }
  if (r->stop_incomplete || final != JC_STATE_SAFE || r->not_enabled) {
    exit_code = FW_EXIT_FAULT;
  }

  fprintf(out, "=== jaco-fw summary ===\n");
  fw_stats_print(r->stats, r->realtime, out);
  print_bus_summary(r, bus_counters, out);
  fprintf(out, "telemetry              published %" PRIu64 ", dropped %" PRIu64 ", publish errors %" PRIu64 "\n",
          r->telem ? port_telem_published(r->telem) : 0u, r->telem ? port_telem_dropped(r->telem) : 0u,
          telem_publish_errors);
  if (r->summary_extra) {
    r->summary_extra(r->summary_ctx, out);
  }
  if (r->starts > 1u || r->op_stop_reason != JC_REASON_NONE) {
    fprintf(out, "start-ups              %u, last operator stop %s\n", (unsigned)r->starts,
            jc_reason_name(r->op_stop_reason));
  }
  fprintf(out, "final state            %s\n", jc_state_name(final));
  fprintf(out, "fault                  %s\n", jc_reason_name(fault));
  if (!r->stop_requested && jc_runtime_fault(r->rt) != JC_REASON_NONE) {
    r->stop_cause = "fault";
  }
  fprintf(out, "stop                   %s\n", r->stop_cause);
  fprintf(out, "exit code              %d\n", exit_code);
  return exit_code;
}
