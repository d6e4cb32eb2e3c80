/* jaco-fw: the JACO2 controller on a real-time Linux PC.
 *
 * parse options -> validate with the core (nothing opened yet) -> LCM and the
 * telemetry thread -> real-time set-up (refused loudly unless --allow-non-rt)
 * -> open the bus -> start-up into torque mode -> 2 ms cycles until the
 * duration, a signal or a fault -> controlled stop -> summary and exit code.
 *
 * Bus, clock, telemetry out, stop input and status text go through the port
 * contract (jaco/port/); the real-time set-up (jaco/port/posix/rt.h), the
 * thread names, LCM, the options and the flight-recorder file are Linux's.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>

#include "fw_monitor.h"
#include "fw_options.h"
#include "fw_stats.h"
#include "fw_telemetry.h"
#include "jaco/port/bus.h"
#include "jaco/port/posix/simlink.h"
#include "jaco/port/clock.h"
#include "jaco/port/posix/rt.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"
#include "jaco/port/telem.h"
#include "jaco/runtime.h"

/* Thread names: the cycle thread is called this from the end of start-up to
 * the end of the stop (ps -L, top -H; the allocation test keys on it too). */
#define FW_THREAD_CYCLE "jaco-fw-cycle"
#define FW_THREAD_MAIN "jaco-fw"

/* Everything big is static: sized at build time, no allocation after start-up. */
static jc_runtime g_rt;
static fw_stats g_stats;
static port_bus_link g_bus;
static port_bus_counters_t g_bus_counters; /* as they were when the bus closed */
static fw_telem_rec g_ring_buf[FW_TELEM_RING_LEN];
static fw_telem_rec g_scratch;
static fw_telem_sink g_sink;
static port_telem *g_telem;
/* The flight recorder as it was when the fault latched: the stop sequence that
 * follows keeps recording and would push the cycles before the fault out. */
static jc_recorder g_fault_snapshot;
static bool g_have_snapshot;

typedef struct fw_loop {
  uint32_t events_sent;
  int64_t deadline_misses;
} fw_loop;

/* Cycle thread: hand new supervisor transitions to the publisher. */
static void push_events(fw_loop *L)
{
  fw_telem_push_events(g_telem, jc_runtime_supervisor(&g_rt), &L->events_sent);
}

static void push_cycle(fw_loop *L, const jc_cycle_record *rec)
{
  fw_telem_rec r;
  r.kind = FW_REC_CYCLE;
  r.deadline_misses = L->deadline_misses;
  r.drops = port_telem_dropped(g_telem);
  r.cyc = *rec;
  (void)port_telem_push(g_telem, &r);
}

static void dump_recorder(const char *path)
{
  const jc_recorder *rec = g_have_snapshot ? &g_fault_snapshot : jc_runtime_recorder(&g_rt);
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
    fputc('\n', f);
    for (size_t i = 0; i < n; i++) {
      const jc_cycle_record *c = jc_recorder_at(rec, i);
      fprintf(f, "%" PRIu64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%u,%u,%u,%u,%u,%u,%u,%u,%u", c->cycle,
              c->t_ns, c->period_ns, c->compute_ns, c->state, c->fault, c->replied_mask, c->stale_mask,
              c->limit_flags, c->missing_total, c->late_total, c->corrupt_total, c->error_total);
      const double *v[] = {c->q_rad, c->qd_rad_s, c->q_ref_rad, c->tau_meas_Nm, c->tau_ctrl_Nm, c->tau_cmd_Nm};
      for (int g = 0; g < 6; g++) {
        for (int j = 0; j < 6; j++) {
          fprintf(f, ",%.9g", v[g][j]);
        }
      }
      fputc('\n', f);
    }
    fclose(f);
    port_status_print("jaco-fw: flight recorder (%zu cycles up to the fault) written to %s\n", n, path);
    return;
  }
  /* No file: the last few cycles on stderr. */
  size_t first = n > 8 ? n - 8 : 0;
  port_status_print("jaco-fw: flight recorder, last %zu of %zu cycles (--fault-dump FILE for all):\n", n - first, n);
  for (size_t i = first; i < n; i++) {
    const jc_cycle_record *c = jc_recorder_at(rec, i);
    port_status_print("  cycle %" PRIu64 " %s replied 0x%02x stale 0x%02x limits 0x%x miss %u corrupt %u err %u tau_cmd",
            c->cycle, jc_state_name((jc_state)c->state), c->replied_mask, c->stale_mask, c->limit_flags,
            c->missing_total, c->corrupt_total, c->error_total);
    for (int j = 0; j < 6; j++) {
      port_status_print(" %.3f", c->tau_cmd_Nm[j]);
    }
    port_status_print("\n");
  }
}

static void print_bus_summary(FILE *f)
{
  const jc_bus_master *bm = jc_runtime_bus(&g_rt);
  fprintf(f, "bus per joint          exchanges  missing  late  corrupt  errors  nonfinite\n");
  for (unsigned j = 0; j < 6; j++) {
    const jc_act_counters *c = jc_runtime_counters(&g_rt, j);
    fprintf(f, "  joint %u              %9u  %7u  %4u  %7u  %6u  %9u\n", j + 1, c->exchanges, c->missing,
            c->late, c->corrupt, c->errors, c->nonfinite);
  }
  /* Reply bookkeeping per joint 1..6 (docs/firmware-core.md, cycle tagging), on lines of
   * their own so the table above keeps its columns. */
  static const char *const k_what[3] = {"duplicates", "conflicts", "stale"};
  for (unsigned k = 0; k < 3; k++) {
    fprintf(f, "bus %-19s", k_what[k]);
    for (unsigned j = 0; j < 6; j++) {
      const jc_act_counters *c = jc_runtime_counters(&g_rt, j);
      fprintf(f, " %u", k == 0 ? c->duplicates : k == 1 ? c->conflicts : c->stale);
    }
    fputc('\n', f);
  }
  fprintf(f, "bus totals             corrupt bytes %u, unattributed %u, seam errors %u, writes %u\n",
          jc_bm_corrupt_bytes(bm), bm->unattributed, bm->io_errors, bm->writes);
  fprintf(f, "serial                 tx %" PRIu64 " B, rx %" PRIu64 " B, read timeouts %" PRIu64 ", io errors %" PRIu64 "\n",
          g_bus_counters.bytes_tx, g_bus_counters.bytes_rx, g_bus_counters.read_timeouts,
          g_bus_counters.io_errors);
}

/* The bus plan of the configured cycle and its budget at the configured baud
 * (the port opens 8N1), for both duplex models: the arm's is not public, and
 * neither is the actuators' reply latency, which comes on top. The round
 * robin's worst cycle (one joint's 0x14 with its reply set) is the one shown. */
static void print_plan(const jc_config *cfg, uint32_t baud)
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
  if (!b[0].fits) {
    port_status_print("jaco-fw: WARNING: at %u baud the plan leaves less than 20 %% of the period idle on a half-duplex "
                      "bus (rs485-budget --baud %u)\n", (unsigned)baud, (unsigned)baud);
  }
}

static void shutdown_telemetry(lcm_t *lcm)
{
  port_telem_stop(g_telem);
  if (lcm) {
    lcm_destroy(lcm);
  }
}

int main(int argc, char **argv)
{
  static fw_options o;
  char err[1024];
  fw_options_default(&o);
  if (fw_options_parse(&o, argc, argv, err, sizeof err) != 0) {
    port_status_print("jaco-fw: %s\n(jaco-fw --help lists every option)\n", err);
    return FW_EXIT_USAGE;
  }
  if (o.help) {
    fw_options_print_help(stdout);
    return FW_EXIT_OK;
  }
  static jc_config cfg;
  if (fw_options_to_core(&o, &cfg, err, sizeof err) != 0) {
    port_status_print("jaco-fw: %s\n", err);
    return FW_EXIT_USAGE;
  }
  if (o.print_config) {
    fw_options_print_ini(&o, stdout);
    return FW_EXIT_OK;
  }
  if (o.monitor) {
    /* Read-only: its own loop, no torque mode, no real-time scheduling. */
    return fw_monitor_run(&o, &cfg);
  }

  /* The core validates everything before anything is opened. */
  port_status_t ps = port_clock_init();
  if (ps != PORT_OK) {
    port_status_print("jaco-fw: cannot start the clock: %s\n", port_status_str(ps));
    return FW_EXIT_SETUP;
  }
  g_bus.bus = NULL;
  g_bus.write_timeout_ns = cfg.reply_timeout_ns;
  jc_bus bus = port_bus_seam(&g_bus);
  jc_clock clk = port_clock_seam();
  jc_rt_status rs = jc_runtime_init(&g_rt, &cfg, &bus, &clk);
  if (rs != JC_RT_OK) {
    port_status_print("jaco-fw: configuration rejected by the runtime: %s (%s)\n", g_rt.config_error,
            jc_rt_status_name(rs));
    return FW_EXIT_USAGE;
  }
  const bool realtime = (o.clock == FW_CLOCK_REALTIME);

  /* Telemetry: LCM and the publisher thread (SCHED_OTHER) before real time. */
  lcm_t *lcm = NULL;
  if (strcmp(o.lcm_url, "none") != 0) {
    lcm = lcm_create(o.lcm_url);
    if (!lcm) {
      port_status_print("jaco-fw: cannot create LCM on '%s' (option --lcm-url)\n", o.lcm_url);
      return FW_EXIT_SETUP;
    }
  }
  g_sink.lcm = lcm;
  g_sink.print_events = true;
  const port_telem_config_t tcfg = {g_ring_buf, sizeof g_ring_buf[0], FW_TELEM_RING_LEN, fw_telem_sink_fn,
                                    &g_sink, &g_scratch, cfg.period_ns};
  if (port_telem_start(&g_telem, &tcfg) != PORT_OK) {
    port_status_print("jaco-fw: cannot start the telemetry thread\n");
    if (lcm) {
      lcm_destroy(lcm);
    }
    return FW_EXIT_SETUP;
  }
  if (port_stop_install() != PORT_OK) {
    port_status_print("jaco-fw: cannot install the SIGINT/SIGTERM handlers\n");
    shutdown_telemetry(lcm);
    return FW_EXIT_SETUP;
  }

  /* Real time for this (the cycle) thread. */
  port_rt_request_t req = {o.rt_priority, o.rt_cpu, o.rt_lock_memory};
  port_rt_report_t rep;
  port_rt_setup(&req, &rep);
  char line[1024];
  port_rt_describe(&req, &rep, line, sizeof line);
  port_status_print("%s\n", line);
  bool rt_ok = port_rt_ok(&req, &rep) && o.rt_priority > 0 && o.rt_lock_memory;
  if (!rt_ok && !o.allow_non_rt) {
    port_status_print(
            "jaco-fw: *** REFUSING TO RUN TORQUE CONTROL WITHOUT REAL-TIME SCHEDULING ***\n"
            "jaco-fw: a late cycle in torque mode moves the arm unpredictably. Fix the set-up\n"
            "jaco-fw: (docs/realtime-setup.md: rtprio/memlock limits, PREEMPT_RT) or, for a\n"
            "jaco-fw: simulator only, pass --allow-non-rt.\n");
    shutdown_telemetry(lcm);
    return FW_EXIT_SETUP;
  }
  if (!rt_ok) {
    port_status_print("jaco-fw: *** WARNING: torque control WITHOUT real-time guarantees (--allow-non-rt) ***\n");
  }

  char why[256];
  ps = port_bus_open(&g_bus.bus, o.device, o.baud, why, sizeof why);
  if (ps != PORT_OK) {
    port_status_print("jaco-fw: cannot open %s (option --device): %s: %s\n", o.device, port_status_str(ps), why);
    shutdown_telemetry(lcm);
    return FW_EXIT_SETUP;
  }
  if (port_simlink_is_name(o.device) && !port_simlink_is_socket_name(o.device)) {
    /* In range by the option's own bounds (0..2000 us). */
    (void)port_bus_set_sim_spin_ns(g_bus.bus, (int64_t)llround(o.sim_spin_us * 1e3));
  }
  port_bus_describe(g_bus.bus, line, sizeof line);
  port_status_print("jaco-fw: %s: %s\n", o.device, line);
  if (port_bus_latency_warning(g_bus.bus)) {
    port_status_print("jaco-fw: WARNING: low-latency mode not set on %s: replies may arrive in 16 ms bursts\n", o.device);
  }
  port_status_print("jaco-fw: %s clock, %.0f Hz, controller %s, trajectory %s, duration %g s\n",
          realtime ? "realtime" : "lockstep", 1e9 / (double)cfg.period_ns, cfg.controller, cfg.trajectory,
          o.duration_s);
  print_plan(&cfg, o.baud);
  if (cfg.startup_profile == JC_STARTUP_ABR2019) {
    port_status_print("jaco-fw: start-up profile abr2019: 0x213 0x214 0x215 0x212 0x208, test torques (%s), "
                      "0x203 without 0x201; 0x214 inactivity %g ms\n",
                      cfg.test_torque == JC_TEST_TORQUE_ZERO ? "0 Nm" : "holding torque", (double)cfg.torque_inactivity_ms);
  } else {
    port_status_print("jaco-fw: start-up profile validate: 0x208, 0x214, gravity phase, 0x201 -> 0x202, 0x203\n");
  }

  fw_stats_reset(&g_stats);
  fw_loop L = {0, 0};
  const int64_t period = cfg.period_ns;
  int64_t slot = port_clock_now_ns();
  int exit_code = FW_EXIT_OK;

  /* Start-up: one exchange per period (each blocks at most startup_timeout). */
  jc_step st;
  uint64_t steps = 0;
  bool stop_sent = false;
  while ((st = jc_runtime_step_startup(&g_rt)) == JC_STEP_BUSY) {
    push_events(&L);
    if (port_stop_requested() && !stop_sent) {
      jc_runtime_request_stop(&g_rt);
      stop_sent = true;
    }
    if (++steps > 100000u) {
      /* The core bounds every start-up exchange; this is the last guard. */
      port_status_print("jaco-fw: start-up did not finish in %" PRIu64 " steps: stopping\n", steps);
      jc_runtime_request_stop(&g_rt);
      stop_sent = true;
      break;
    }
    if (realtime) {
      slot += period;
      int64_t now = port_clock_now_ns();
      if (slot < now) {
        slot = now;
      }
      (void)port_clock_sleep_until_ns(slot);
    }
  }
  push_events(&L);
  if (st == JC_STEP_READY) {
    port_status_print("jaco-fw: torque mode on all joints after %" PRIu64 " start-up steps\n", steps + 1);
  }

  /* Cycles: from here to the end of the stop nothing allocates or prints. */
  prctl(PR_SET_NAME, FW_THREAD_CYCLE, 0, 0, 0);
  const uint64_t dur_cycles = o.duration_s > 0 ? (uint64_t)(o.duration_s * 1e9 / (double)period + 0.5) : 0;
  /* Stop sequence bound: brake, ramp, the switch attempts and a margin. */
  const uint64_t stop_bound_cycles =
      (uint64_t)((cfg.stop_ramp_ns + cfg.stop_brake_ns) / period) + 50u * (uint64_t)cfg.stop_switch_attempts + 5000u;
  uint64_t running = 0, stop_cycles = 0;
  bool stop_requested = stop_sent;
  bool stop_incomplete = false;
  const char *stop_cause = stop_sent ? "signal" : "-";
  jc_cycle_record rec;
  memset(&rec, 0, sizeof rec);
  uint64_t last_cycle = UINT64_MAX;
  slot = port_clock_now_ns();
  for (;;) {
    if (realtime) {
      slot += period;
      int64_t now = port_clock_now_ns();
      if (now > slot + period) {
        slot = now; /* more than a whole period behind: re-phase, do not burst */
      }
      (void)port_clock_sleep_until_ns(slot);
      fw_hist_add(&g_stats.wake_late, port_clock_now_ns() - slot);
    }
    st = jc_runtime_cycle(&g_rt, &rec);
    if (realtime) {
      int64_t end = port_clock_now_ns();
      fw_hist_add(&g_stats.cycle_busy, end - slot);
      if (end > slot + period) {
        L.deadline_misses++;
        g_stats.deadline_misses++;
      }
    }
    /* DONE hands back the last cycle's record again: count it once. */
    if (rec.cycle != last_cycle) {
      fw_stats_add_record(&g_stats, &rec);
      push_cycle(&L, &rec);
      last_cycle = rec.cycle;
    }
    push_events(&L);
    if (st == JC_STEP_DONE) {
      break;
    }
    if (rec.state == JC_STATE_RUNNING) {
      running++;
    }
    if (!stop_requested && (port_stop_requested() || (dur_cycles && running >= dur_cycles))) {
      jc_runtime_request_stop(&g_rt);
      stop_requested = true;
      stop_cause = port_stop_requested() ? "signal" : "duration";
    }
    if (!stop_requested && rec.state == JC_STATE_FAULT) {
      stop_cause = "fault";
    }
    if (rec.state == JC_STATE_FAULT && !g_have_snapshot) {
      /* A copy into static storage (~180 kB): no allocation, no system call. */
      g_fault_snapshot = *jc_runtime_recorder(&g_rt);
      g_have_snapshot = true;
    }
    /* Anything but RUNNING (the stop, a fault, a start-up that never reached
     * torque mode) must end by itself within the bound. */
    if (stop_requested || rec.state != JC_STATE_RUNNING) {
      if (++stop_cycles > stop_bound_cycles) {
        stop_incomplete = true;
        break;
      }
    }
  }
  prctl(PR_SET_NAME, FW_THREAD_MAIN, 0, 0, 0);
  g_bus_counters = port_bus_counters(g_bus.bus);
  port_bus_close(g_bus.bus);
  shutdown_telemetry(lcm);

  jc_state final = jc_runtime_state(&g_rt);
  jc_reason fault = jc_runtime_fault(&g_rt);
  if (stop_incomplete) {
    port_status_print("jaco-fw: the runtime did not release the bus within %" PRIu64 " cycles after leaving RUNNING\n",
            stop_bound_cycles);
  }
  if (final == JC_STATE_FAULT || fault != JC_REASON_NONE) {
    uint8_t fj = jc_runtime_fault_joint(&g_rt);
    port_status_print("jaco-fw: FAULT %s%s", jc_reason_name(fault), fj != 0xFF ? " on joint " : "");
    if (fj != 0xFF) {
      port_status_print("%u", (unsigned)fj + 1u);
    }
    /* A start-up refusal or timeout names the message it answered (0x213, 0x208, 0x203...). */
    const uint16_t fcmd = jc_runtime_fault_command(&g_rt);
    if (fcmd != 0u) {
      port_status_print(" (command 0x%X %s)", (unsigned)fcmd, rs_cmd_name(fcmd));
    }
    port_status_print("\n");
    dump_recorder(o.fault_dump);
    exit_code = FW_EXIT_FAULT;
  }
  if (stop_incomplete || final != JC_STATE_SAFE) {
    exit_code = FW_EXIT_FAULT;
  }

  printf("=== jaco-fw summary ===\n");
  fw_stats_print(&g_stats, realtime, stdout);
  print_bus_summary(stdout);
  printf("telemetry              published %" PRIu64 ", dropped %" PRIu64 ", publish errors %" PRIu64 "\n",
         port_telem_published(g_telem), port_telem_dropped(g_telem), g_sink.publish_errors);
  printf("final state            %s\n", jc_state_name(final));
  printf("fault                  %s\n", jc_reason_name(fault));
  if (!stop_requested && jc_runtime_fault(&g_rt) != JC_REASON_NONE) {
    stop_cause = "fault";
  }
  printf("stop                   %s\n", stop_cause);
  printf("exit code              %d\n", exit_code);
  return exit_code;
}
