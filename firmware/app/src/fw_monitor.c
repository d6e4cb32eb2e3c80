/* jaco-fw --monitor: parse -> open LCM and the bus -> discovery -> polls at
 * [monitor] rate_hz until the duration or a signal -> release -> summary.
 *
 * The core's monitor runtime builds the allow-list guard into its bus seam,
 * so this file never sees a path to the port's write that bypasses it. */
#define _GNU_SOURCE
#include "fw_monitor.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fw_telemetry.h"
#include "jaco/core_math.h"
#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"

/* 256 records: 5 s at the default 50 Hz before the publisher drops. */
#define FW_MON_RING_LEN 256u

static jc_runtime g_mrt;
static jc_bus_guard g_guard;
static port_bus_link g_mbus;
static fw_telem_rec g_mring[FW_MON_RING_LEN];
static fw_telem_rec g_mscratch;
static fw_telem_sink g_msink;

typedef struct fw_mon_totals {
  uint64_t replied[JC_NJ];
  double gravity_dev_max_Nm[JC_NJ];
  uint32_t events_sent;
} fw_mon_totals;

static void push_events(port_telem *t, fw_mon_totals *T)
{
  /* The monitor's polls are stamped on the port's clock in both clocks. */
  fw_telem_push_events(t, jc_runtime_supervisor(&g_mrt), &T->events_sent, FW_TIME_MONOTONIC, 0);
}

static void push_record(port_telem *t, const jc_cycle_record *rec)
{
  fw_telem_rec r;
  memset(&r, 0, sizeof r);
  r.kind = FW_REC_CYCLE;
  r.drops = port_telem_dropped(t);
  r.cyc = *rec;
  (void)port_telem_push(t, &r);
}

/* One group of six values: the value where the joint answered, else why not. */
static void print_group(FILE *f, const char *name, const jc_monitor_sample *s, const double *v, const char *fmt)
{
  fprintf(f, "  %s", name);
  for (unsigned j = 0; j < JC_NJ; j++) {
    const uint8_t bit = (uint8_t)(1u << j);
    if (s->replied_mask & bit) {
      fputc(' ', f);
      fprintf(f, fmt, v[j]);
    } else {
      fputs((s->nonfinite_mask & bit) ? " nan" : (s->implausible_mask & bit) ? " bad" : " -", f);
    }
  }
}

/* The poll line (docs/bringup.md, "Reading the monitor"). */
static void print_poll(FILE *f, const jc_monitor_sample *s, double t_s)
{
  fprintf(f, "monitor %" PRIu64 " t %.3f replied %02x", s->poll, t_s, s->replied_mask);
  print_group(f, "q_deg", s, s->position_deg, "%.4f");
  print_group(f, "qd_deg_s", s, s->velocity_deg_s, "%.3f");
  print_group(f, "tau_Nm", s, s->torque_Nm, "%.3f");
  print_group(f, "I_A", s, s->current_A, "%.3f");
  fputs("  err", f);
  if (s->error_mask == 0u) {
    fputs(" -", f);
  }
  for (unsigned j = 0; j < JC_NJ; j++) {
    if (s->error_mask & (1u << j)) {
      fprintf(f, " j%u:%s", j + 1u, rs_error_type_name(s->error_type[j]));
    }
  }
  for (unsigned j = 0; j < JC_NJ; j++) {
    if (s->mode_report_mask & (1u << j)) {
      fprintf(f, " j%u:0x204=%" PRIu32, j + 1u, s->mode_report[j]);
    }
  }
  fputc('\n', f);
  fflush(f);
}

/* After discovery: what a torque start-up would find at this pose. */
static void print_discovery(const jc_monitor_sample *s, const jc_config *cfg, double rate_hz, int every)
{
  port_status_print("jaco-fw: monitor: all six joints answered 0x01; polling 0x01 only, %g Hz, a line every %d polls\n",
                    rate_hz, every);
  if (s->pose_limit_mask == 0u) {
    port_status_print("jaco-fw: monitor: pose within the soft position limits\n");
  }
  for (unsigned j = 0; j < JC_NJ; j++) {
    if (s->pose_limit_mask & (1u << j)) {
      port_status_print("jaco-fw: monitor: joint %u outside its soft position limits (a start-up refuses: POSE_LIMIT)\n",
                        j + 1u);
    }
  }
  port_status_print("jaco-fw: monitor: tau_meas - g(q), Nm:");
  for (unsigned j = 0; j < JC_NJ; j++) {
    port_status_print(" %.3f", s->gravity_dev_Nm[j]);
  }
  if (cfg->gravity_check_tol_Nm > 0.0) {
    port_status_print(" (startup.gravity_check_tol_Nm %g)\n", cfg->gravity_check_tol_Nm);
  } else {
    port_status_print(" (startup.gravity_check_tol_Nm off)\n");
  }
}

static void print_summary(FILE *f, const fw_mon_totals *T, bool realtime, double rate_hz, const port_bus_counters_t *bc,
                          port_telem *telem, const char *stop_cause, int exit_code)
{
  fprintf(f, "=== jaco-fw monitor summary ===\n");
  fprintf(f, "polls                  %" PRIu64 " (%s, %g Hz)\n", g_mrt.mon.polls, realtime ? "realtime" : "lockstep",
          rate_hz);
  fprintf(f, "per joint              replied  missing  late  corrupt  nonfinite  implausible  0x30  max|tau-g|\n");
  for (unsigned j = 0; j < JC_NJ; j++) {
    const jc_act_counters *c = jc_runtime_counters(&g_mrt, j);
    fprintf(f, "  joint %u              %7" PRIu64 "  %7u  %4u  %7u  %9u  %11u  %4u  %10.3f\n", j + 1u, T->replied[j],
            c->missing, c->late, c->corrupt, g_mrt.mon.nonfinite[j], g_mrt.mon.implausible[j], g_mrt.mon.error_polls[j],
            T->gravity_dev_max_Nm[j]);
  }
  fprintf(f, "bus totals             corrupt bytes %u, unattributed %u\n", jc_bm_corrupt_bytes(jc_runtime_bus(&g_mrt)),
          jc_runtime_bus(&g_mrt)->unattributed);
  fprintf(f, "serial                 tx %" PRIu64 " B, rx %" PRIu64 " B, io errors %" PRIu64 "\n", bc->bytes_tx,
          bc->bytes_rx, bc->io_errors);
  fprintf(f, "allow-list guard       passed %u writes (%u messages), refused %u", g_guard.writes_passed,
          g_guard.msgs_passed, g_guard.writes_refused);
  if (g_guard.refused_any) {
    fprintf(f, " (first: cmd 0x%04x to 0x%02x)", g_guard.first_refused_cmd, g_guard.first_refused_dst);
  }
  fputc('\n', f);
  fprintf(f, "telemetry              published %" PRIu64 ", dropped %" PRIu64 ", publish errors %" PRIu64 "\n",
          port_telem_published(telem), port_telem_dropped(telem), g_msink.publish_errors);
  fprintf(f, "final state            %s\n", jc_state_name(jc_runtime_state(&g_mrt)));
  fprintf(f, "fault                  %s\n", jc_reason_name(jc_runtime_fault(&g_mrt)));
  fprintf(f, "stop                   %s\n", stop_cause);
  fprintf(f, "exit code              %d\n", exit_code);
}

int fw_monitor_run(const fw_options *o, jc_config *cfg)
{
  const bool realtime = (o->clock == FW_CLOCK_REALTIME);
  const int64_t period_ns = (int64_t)llround(1e9 / o->monitor_rate_hz);
  /* The poll window: the configured reply timeout, else most of the period
   * (realtime) or hostsim's lockstep bound. */
  int64_t timeout_ns = o->reply_timeout_ms > 0.0 ? (int64_t)llround(o->reply_timeout_ms * 1e6)
                       : realtime ? period_ns * 9 / 10 : cfg->reply_timeout_ns;
  if (realtime && timeout_ns >= period_ns) {
    port_status_print("jaco-fw: link.reply_timeout_ms (--link-reply-timeout-ms) %g ms must be below the monitor's poll "
                      "period %g ms (monitor.rate_hz %g)\n", o->reply_timeout_ms, (double)period_ns / 1e6,
                      o->monitor_rate_hz);
    return FW_EXIT_USAGE;
  }
  /* The plausibility check's time base is the period between samples. */
  cfg->period_ns = period_ns;
  const int every = o->monitor_print_every > 0 ? o->monitor_print_every
                                                : (int)fmax(1.0, floor(o->monitor_rate_hz + 0.5));

  port_status_t ps = port_clock_init();
  if (ps != PORT_OK) {
    port_status_print("jaco-fw: cannot start the clock: %s\n", port_status_str(ps));
    return FW_EXIT_SETUP;
  }
  g_mbus.bus = NULL;
  g_mbus.write_timeout_ns = timeout_ns;
  const jc_bus bus = port_bus_seam(&g_mbus);
  const jc_clock clk = port_clock_seam();
  jc_rt_status rs = jc_runtime_init_monitor(&g_mrt, &g_guard, cfg, &bus, &clk);
  if (rs != JC_RT_OK) {
    port_status_print("jaco-fw: configuration rejected by the runtime: %s (%s)\n", g_mrt.config_error,
                      jc_rt_status_name(rs));
    return FW_EXIT_USAGE;
  }

  lcm_t *lcm = NULL;
  if (strcmp(o->lcm_url, "none") != 0) {
    lcm = lcm_create(o->lcm_url);
    if (!lcm) {
      port_status_print("jaco-fw: cannot create LCM on '%s' (option --lcm-url)\n", o->lcm_url);
      return FW_EXIT_SETUP;
    }
  }
  g_msink.lcm = lcm;
  g_msink.print_events = true;
  port_telem *telem = NULL;
  const port_telem_config_t tcfg = {g_mring, sizeof g_mring[0], FW_MON_RING_LEN, fw_telem_sink_fn,
                                    &g_msink, &g_mscratch, period_ns < 1000000000 ? period_ns : 999999999};
  if (port_telem_start(&telem, &tcfg) != PORT_OK) {
    port_status_print("jaco-fw: cannot start the telemetry thread\n");
    if (lcm) {
      lcm_destroy(lcm);
    }
    return FW_EXIT_SETUP;
  }
  int exit_code = FW_EXIT_SETUP;
  if (port_stop_install() != PORT_OK) {
    port_status_print("jaco-fw: cannot install the SIGINT/SIGTERM handlers\n");
    goto out_telem;
  }
  char why[256], line[1024];
  ps = port_bus_open(&g_mbus.bus, o->device, o->baud, why, sizeof why);
  if (ps != PORT_OK) {
    port_status_print("jaco-fw: cannot open %s (option --device): %s: %s\n", o->device, port_status_str(ps), why);
    goto out_telem;
  }
  port_bus_describe(g_mbus.bus, line, sizeof line);
  port_status_print("jaco-fw: %s: %s\n", o->device, line);
  port_status_print("jaco-fw: MONITOR (read-only): sends 0x01 GET_ACTUALPOSITION only, never torque mode; %s clock, "
                    "duration %g s\n", realtime ? "realtime" : "lockstep", o->duration_s);

  {
    fw_mon_totals T;
    memset(&T, 0, sizeof T);
    const uint64_t n_polls = o->duration_s > 0 ? (uint64_t)llround(o->duration_s * o->monitor_rate_hz) : 0;
    const char *stop_cause = "-";
    jc_monitor_sample s;
    jc_cycle_record rec;
    int64_t slot = port_clock_now_ns();
    const int64_t t_first = slot;
    bool stop_sent = false;
    jc_step st = jc_runtime_monitor(&g_mrt, timeout_ns, &s, &rec);
    push_events(telem, &T);
    push_record(telem, &rec);
    if (st == JC_STEP_BUSY) {
      print_discovery(&s, cfg, o->monitor_rate_hz, every);
    }
    while (st == JC_STEP_BUSY) {
      if (!stop_sent && (port_stop_requested() || (n_polls && g_mrt.mon.polls >= n_polls))) {
        stop_cause = port_stop_requested() ? "signal" : "duration";
        jc_runtime_request_stop(&g_mrt);
        stop_sent = true;
      }
      if (realtime && !stop_sent) {
        slot += period_ns;
        const int64_t now = port_clock_now_ns();
        if (now > slot + period_ns) {
          slot = now; /* more than a poll behind: re-phase, do not burst */
        }
        (void)port_clock_sleep_until_ns(slot);
      }
      st = jc_runtime_monitor(&g_mrt, timeout_ns, &s, &rec);
      push_events(telem, &T);
      if (st != JC_STEP_BUSY && st != JC_STEP_FAILED) {
        break;
      }
      push_record(telem, &rec);
      for (unsigned j = 0; j < JC_NJ; j++) {
        if (s.replied_mask & (1u << j)) {
          T.replied[j]++;
          T.gravity_dev_max_Nm[j] = fmax(T.gravity_dev_max_Nm[j], fabs(s.gravity_dev_Nm[j]));
        }
      }
      if (st == JC_STEP_BUSY && (s.poll % (uint64_t)every == 0u || s.error_mask || s.mode_report_mask)) {
        print_poll(stdout, &s, (double)(s.t_ns - t_first) * 1e-9);
      }
    }
    if (jc_runtime_fault(&g_mrt) != JC_REASON_NONE) {
      stop_cause = "fault";
    }
    port_bus_counters_t bc = port_bus_counters(g_mbus.bus);
    port_bus_close(g_mbus.bus);
    port_telem_stop(telem);
    const jc_state final = jc_runtime_state(&g_mrt);
    const jc_reason fault = jc_runtime_fault(&g_mrt);
    exit_code = (final == JC_STATE_SAFE && fault == JC_REASON_NONE && g_guard.writes_refused == 0u) ? FW_EXIT_OK
                                                                                                  : FW_EXIT_FAULT;
    if (fault != JC_REASON_NONE) {
      const uint8_t fj = jc_runtime_fault_joint(&g_mrt);
      port_status_print("jaco-fw: FAULT %s", jc_reason_name(fault));
      if (fj != 0xFF) {
        port_status_print(" on joint %u", (unsigned)fj + 1u);
      }
      port_status_print(" (docs/bringup.md, troubleshooting)\n");
    }
    print_summary(stdout, &T, realtime, o->monitor_rate_hz, &bc, telem, stop_cause, exit_code);
    if (lcm) {
      lcm_destroy(lcm);
    }
    return exit_code;
  }

out_telem:
  port_telem_stop(telem);
  if (lcm) {
    lcm_destroy(lcm);
  }
  return exit_code;
}
