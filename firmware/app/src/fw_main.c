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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>

#include "fw_monitor.h"
#include "fw_operator.h"
#include "fw_options.h"
#include "fw_run.h"
#include "fw_stats.h"
#include "fw_teleop.h"
#include "fw_telemetry.h"
#include "jaco/port/bus.h"
#include "jaco/port/posix/simlink.h"
#include "jaco/port/clock.h"
#include "jaco/port/opbus.h"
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
static fw_telem_rec g_ring_buf[FW_TELEM_RING_LEN];
static fw_telem_rec g_scratch;
static fw_telem_sink g_sink;
static port_telem *g_telem;
/* The flight recorder as it was when the fault latched: the stop sequence that
 * follows keeps recording and would push the cycles before the fault out. */
static jc_recorder g_fault_snapshot;
/* The operator bus ([operator] can_interface), when configured. */
static fw_operator g_op;
static port_opbus *g_opbus;

/* Teleoperation (--trajectory teleop): its input source. */
static fw_teleop g_tp;
static bool g_tp_on;
static bool g_have_operator;

static void tp_input(void *ctx, jc_runtime *rt, int64_t now_ns)
{
  fw_teleop_input((fw_teleop *)ctx, rt, now_ns);
}

static jc_reason op_step(void *ctx, jc_runtime *rt, int64_t now_ns)
{
  return fw_operator_step((fw_operator *)ctx, rt, now_ns);
}

static bool op_wait(void *ctx, jc_runtime *rt, bool first, bool *timed_out)
{
  return fw_operator_wait((fw_operator *)ctx, rt, first, timed_out);
}

static void extra_summary(void *ctx, FILE *out)
{
  (void)ctx;
  if (g_have_operator) {
    fw_operator_print_summary(&g_op, out);
  }
  if (g_tp_on) {
    fw_teleop_print_summary(&g_tp, &g_stats, &g_rt, out);
  }
}

/* The operator's settings in the core's terms; NULL if valid, else the key at fault. */
static const char *operator_cfg(const fw_options *o, jc_op_cfg *oc)
{
  jc_op_cfg_default(oc);
  oc->controller_node = (uint8_t)o->op_controller_node;
  oc->pendant_node = (uint8_t)o->op_pendant_node;
  oc->heartbeat_timeout_ns = llround(o->op_heartbeat_timeout_ms * 1e6);
  oc->safety_timeout_ns = llround(o->op_safety_timeout_ms * 1e6);
  oc->input_max_age_ns = llround(o->op_input_max_age_ms * 1e6);
  oc->max_counter_step = (uint8_t)o->op_max_counter_step;
  const char *bad = jc_op_cfg_check(oc);
  if (bad && strcmp(bad, "pendant_node") == 0 && oc->pendant_node == oc->controller_node) {
    return "pendant_node (equal to controller_node)";
  }
  return bad;
}

static void close_operator(void)
{
  if (g_op.bus) {
    fw_operator_close(&g_op);
  } else {
    port_opbus_close(g_opbus);
  }
  g_opbus = NULL;
}

/* The cycle thread carries its own name from the end of start-up to the end
 * of the stop. */
static void cycle_phase(void *ctx, bool entering)
{
  (void)ctx;
  prctl(PR_SET_NAME, entering ? FW_THREAD_CYCLE : FW_THREAD_MAIN, 0, 0, 0);
}

static void shutdown_telemetry(lcm_t *lcm)
{
  fw_teleop_stop(&g_tp);
  close_operator();
  port_telem_stop(g_telem);
  if (lcm) {
    lcm_destroy(lcm);
  }
  if (g_sink.live) {
    lcm_destroy(g_sink.live);
    g_sink.live = NULL;
  }
}

/* What --help, --version and --print-config printed, on its way out: a full
 * disk or a closed pipe is an error, not a silent success. */
static int finish_stdout(void)
{
  if (fflush(stdout) != 0 || ferror(stdout) || fclose(stdout) != 0) {
    port_status_print("jaco-fw: cannot write the output to stdout: %s\n", strerror(errno));
    return FW_EXIT_SETUP;
  }
  return FW_EXIT_OK;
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
  if (o.version) {
    printf("jaco-fw %s\n", fw_options_version());
    return finish_stdout();
  }
  if (o.help) {
    if (o.help_all) {
      fw_options_print_help_all(stdout);
    } else if (o.help_section[0]) {
      if (fw_options_print_help_section(o.help_section, stdout, err, sizeof err) != 0) {
        port_status_print("jaco-fw: %s\n", err);
        return FW_EXIT_USAGE;
      }
    } else {
      fw_options_print_help(stdout);
    }
    return finish_stdout();
  }
  static jc_config cfg;
  if (fw_options_to_core(&o, &cfg, err, sizeof err) != 0) {
    port_status_print("jaco-fw: %s\n", err);
    return FW_EXIT_USAGE;
  }
  if (o.print_config) {
    fw_options_print_ini(&o, stdout);
    return finish_stdout();
  }
  /* Every file the run reads or writes, before anything is opened: a bad
   * output path found at its first write would come after the bus was driven. */
  if (fw_options_check_paths(&o, err, sizeof err) != 0) {
    port_status_print("jaco-fw: %s\n", err);
    return FW_EXIT_USAGE;
  }
  if (o.monitor) {
    /* Read-only: its own loop, no torque mode, no real-time scheduling. */
    return fw_monitor_run(&o, &cfg);
  }

  /* Teleoperation: the settings that span keys or need the file system, and a replayed
   * session read and checked, before anything is opened. */
  g_tp_on = strcmp(cfg.trajectory, "teleop") == 0;
  if (g_tp_on) {
    if (fw_teleop_check(&o, err, sizeof err) != 0 || fw_teleop_open(&g_tp, &o, &cfg, err, sizeof err) != 0) {
      port_status_print("jaco-fw: %s\n", err);
      fw_teleop_stop(&g_tp);
      return FW_EXIT_USAGE;
    }
  }

  /* The core validates everything before anything is opened. */
  port_status_t ps = port_clock_init();
  if (ps != PORT_OK) {
    port_status_print("jaco-fw: cannot start the clock: %s\n", port_status_str(ps));
    return FW_EXIT_SETUP;
  }
  if (fw_run_init_runtime(&g_rt, &cfg, &g_bus, "jaco-fw") != FW_EXIT_OK) {
    return FW_EXIT_USAGE;
  }
  const bool realtime = (o.clock == FW_CLOCK_REALTIME);
  const bool have_operator = strcmp(o.op_can_interface, "none") != 0;
  jc_op_cfg op_cfg;
  if (have_operator) {
    const char *bad = operator_cfg(&o, &op_cfg);
    if (bad) {
      port_status_print("jaco-fw: [operator] %s out of range\n", bad);
      return FW_EXIT_USAGE;
    }
  }

  /* Telemetry: LCM and the publisher thread (SCHED_OTHER) before real time. */
  lcm_t *lcm = NULL;
  if (strcmp(o.lcm_url, "none") != 0) {
    lcm = lcm_create(o.lcm_url);
    if (!lcm) {
      port_status_print("jaco-fw: cannot create LCM on '%s' (option --lcm-url)\n", o.lcm_url);
      return FW_EXIT_SETUP;
    }
  }
  if (strcmp(o.lcm_live_url, "none") != 0) {
    g_sink.live = lcm_create(o.lcm_live_url);
    if (!g_sink.live) {
      port_status_print("jaco-fw: cannot create LCM on '%s' (option --lcm-live-url)\n", o.lcm_live_url);
      if (lcm) {
        lcm_destroy(lcm);
      }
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
  /* The operator bus and its thread, before real time (the thread stays SCHED_OTHER)
   * and before anything is sent on the arm's bus: its log path is checked here too. */
  if (have_operator) {
    const uint32_t p = op_cfg.pendant_node;
    const uint32_t ids[4] = {JC_OP_ID_HEARTBEAT + p, JC_OP_ID_PDO1 + p, JC_OP_ID_PDO2 + p, JC_OP_ID_PDO3 + p};
    const port_opbus_config bc = {o.op_can_interface, ids, 4u, o.op_log[0] ? o.op_log : NULL};
    char why[256];
    if (port_opbus_open(&g_opbus, &bc, why, sizeof why) != PORT_OK) {
      port_status_print("jaco-fw: cannot open the operator bus on %s (option --operator-can-interface): %s\n",
                        o.op_can_interface, why);
      shutdown_telemetry(lcm);
      return FW_EXIT_SETUP;
    }
    fw_operator_init(&g_op, &op_cfg, o.op_require_enable, o.op_rearm, o.op_status_rate_hz, o.op_enable_timeout_s,
                     cfg.period_ns, g_opbus, o.op_can_interface);
    port_status_print("jaco-fw: operator bus %s: pendant node %d, controller node %d, heartbeat timeout %g ms, "
                      "safety timeout %g ms, %s%s\n",
                      o.op_can_interface, o.op_pendant_node, o.op_controller_node, o.op_heartbeat_timeout_ms,
                      o.op_safety_timeout_ms,
                      o.op_require_enable ? "torque mode only while enabled" : "the e-stop alone is obeyed",
                      o.op_rearm ? ", re-arm by release then enable" : "");
  }

  /* The teleoperation input's reader thread (SCHED_OTHER) and its recording, before
   * real time and before anything is sent on the arm's bus. */
  if (g_tp_on) {
    if (fw_teleop_start(&g_tp, have_operator ? &g_op : NULL, err, sizeof err) != 0) {
      port_status_print("jaco-fw: cannot start the teleoperation input (%s): %s\n",
                        fw_teleop_source_name(g_tp.source), err);
      shutdown_telemetry(lcm);
      return FW_EXIT_SETUP;
    }
    port_status_print("jaco-fw: teleoperation: source %s, controller %s, fingers %s%s%s\n",
                      fw_teleop_source_name(g_tp.source), cfg.controller, cfg.fingers ? "on" : "off",
                      g_tp.record_path ? ", recording to " : "", g_tp.record_path ? g_tp.record_path : "");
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
  fw_run_print_plan(&cfg, o.baud);
  if (cfg.startup_profile == JC_STARTUP_ABR2019) {
    port_status_print("jaco-fw: start-up profile abr2019: 0x213 0x214 0x215 0x212 0x208, test torques (%s), "
                      "0x203 without 0x201; 0x214 inactivity %g ms\n",
                      cfg.test_torque == JC_TEST_TORQUE_ZERO ? "0 Nm" : "holding torque", (double)cfg.torque_inactivity_ms);
  } else {
    port_status_print("jaco-fw: start-up profile validate: 0x208, 0x214, gravity phase, 0x201 -> 0x202, 0x203\n");
  }

  static fw_run run;
  fw_run_begin(&run, &g_rt, &cfg, &g_stats, g_telem, realtime, o.duration_s, &g_fault_snapshot);
  const fw_run_platform plat = {have_operator ? &g_op : NULL, NULL, NULL, cycle_phase,
                                have_operator ? op_step : NULL, have_operator ? op_wait : NULL,
                                g_tp_on ? &g_tp : NULL, g_tp_on ? tp_input : NULL};
  g_have_operator = have_operator;
  if (have_operator || g_tp_on) {
    run.summary_extra = extra_summary;
    run.summary_ctx = NULL;
  }
  if (have_operator) {
    if (o.op_require_enable) {
      port_status_print("jaco-fw: waiting for the operator: release, then enable\n");
    }
  }
  fw_run_all(&run, &plat);
  const port_bus_counters_t bus_counters = port_bus_counters(g_bus.bus);
  port_bus_close(g_bus.bus);
  shutdown_telemetry(lcm);
  if (g_sink.live_errors) {
    port_status_print("jaco-fw: %llu messages not published on '%s' (option --lcm-live-url; the log is not affected)\n",
                      (unsigned long long)g_sink.live_errors, o.lcm_live_url);
  }
  return fw_run_report(&run, &bus_counters, g_sink.publish_errors, o.fault_dump, stdout);
}
