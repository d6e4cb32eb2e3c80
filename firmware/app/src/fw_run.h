/* The controller's run, written once for every target: the start-up steps,
 * the 2 ms cycles until the duration, a stop request or a fault, the
 * controlled stop, and the report at the end (fault line, flight recorder,
 * summary). jaco-fw (fw_main.c, Linux) and the MCU image (firmware/mcu) set
 * up their port and hand it the pieces; what differs between them (how a
 * realtime slot is waited for, what runs in a cycle's idle time, thread
 * names) comes in through fw_run_platform.
 *
 * From the first cycle to the end of the stop nothing here allocates, prints
 * or makes a system call beyond the port's bus, clock and telemetry push. */
#ifndef JACO_FW_RUN_H
#define JACO_FW_RUN_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "fw_stats.h"
#include "jaco/port/bus.h"
#include "jaco/port/telem.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a target does around the loop. Every hook may be NULL. */
typedef struct fw_run_platform {
  void *ctx;
  /* Realtime clock only: returns once the cycle that starts at slot_ns may
   * begin (Linux: sleeps until then; MCU: services telemetry, then waits).
   * NULL: port_clock_sleep_until_ns(slot_ns). */
  void (*wait_slot)(void *ctx, int64_t slot_ns);
  /* After every start-up step and cycle, its records pushed (MCU in lockstep:
   * hands telemetry to the link). */
  void (*after_step)(void *ctx);
  /* Entering (true) and leaving (false) the cycles (Linux: the thread name). */
  void (*cycle_phase)(void *ctx, bool entering);
  /* The operator bus (fw_operator.h; both NULL: none). Before every start-up step and
   * cycle: the stop the operator asks for (JC_REASON_NONE: none). */
  jc_reason (*op_step)(void *ctx, jc_runtime *rt, int64_t now_ns);
  /* Before a start-up (first: the run's first): waits for the operator's permit; false
   * ends the run (*timed_out: the enable timeout passed). */
  bool (*op_wait)(void *ctx, jc_runtime *rt, bool first, bool *timed_out);
  /* Teleoperation (fw_teleop.h; NULL: none): before every cycle, after op_step, hands
   * the runtime its input sample (jc_runtime_set_teleop_input). Its own context. */
  void *tp_ctx;
  void (*tp_input)(void *tp_ctx, jc_runtime *rt, int64_t now_ns);
} fw_run_platform;

/* One run: fw_run_begin, fw_run_startup, fw_run_cycles, then fw_run_report. */
typedef struct fw_run {
  /* inputs */
  jc_runtime *rt;
  const jc_config *cfg;
  fw_stats *stats;
  port_telem *telem;            /* records go here (NULL: none) */
  bool realtime;                /* realtime clock, else lockstep (paced by the bus) */
  double duration_s;            /* RUNNING time before the stop; 0 = until a stop request or fault */
  jc_recorder *fault_snapshot;  /* storage for the recorder as it was when a fault latched; NULL: none */
  /* More summary lines, before the final state (Linux: the operator bus); NULL: none.
   * Set after fw_run_begin. */
  void (*summary_extra)(void *ctx, FILE *out);
  void *summary_ctx;
  /* results */
  uint64_t startup_steps;
  bool reached_torque;
  bool stop_requested;
  bool stop_incomplete;
  const char *stop_cause;       /* "signal", "duration", "fault", "operator", "-" */
  jc_reason op_stop_reason;     /* the operator's last stop (NONE: none) */
  uint64_t running_cycles;      /* RUNNING cycles over every start-up of the run */
  uint32_t starts;              /* start-ups begun (1 + re-arms) */
  bool not_enabled;             /* the operator did not enable within the enable timeout */
  uint64_t stop_bound_cycles;
  bool have_snapshot;
  int64_t deadline_misses;
  uint32_t events_sent;
  uint64_t last_pushed_cycle;   /* cycle of the last record handed to telemetry */
} fw_run;

/* Over the port's bus link (not open yet: the seam fails every call until it
 * is) and clock: jc_runtime_init of cfg, its refusal printed after prog.
 * Returns FW_EXIT_OK or FW_EXIT_USAGE. */
int fw_run_init_runtime(jc_runtime *rt, const jc_config *cfg, port_bus_link *link, const char *prog);

/* Sets the inputs of r (the fields above "results"), resets its results and
 * the statistics. */
void fw_run_begin(fw_run *r, jc_runtime *rt, const jc_config *cfg, fw_stats *stats, port_telem *telem,
                  bool realtime, double duration_s, jc_recorder *fault_snapshot);

/* Start-up: one exchange per period until torque mode, a fault or a stop. */
void fw_run_startup(fw_run *r, const fw_run_platform *p);

/* Cycles until the runtime is done (after the duration, a stop request or
 * a fault and its controlled stop), or the stop bound passed. */
void fw_run_cycles(fw_run *r, const fw_run_platform *p);

/* The whole run with an operator bus: [wait for the permit], start-up, cycles; after an
 * operator stop that ended in SAFE, the wait again (re-arm: jc_runtime_rearm) and a new
 * start-up, until the duration, a stop signal, a fault or a wait that ends the run.
 * Without op_wait: fw_run_startup then fw_run_cycles. */
void fw_run_all(fw_run *r, const fw_run_platform *p);

/* The bus plan of the configured cycle and its budget at baud, as status
 * lines (start-up log). */
void fw_run_print_plan(const jc_config *cfg, uint32_t baud);

/* After the bus is closed: the fault line and flight recorder (to the file
 * fault_dump, or the last cycles as status text when it is NULL or empty) on
 * the status output, the summary on out. bus_counters: the bus as it was
 * when it closed; telem_publish_errors: the sink's count. Returns the exit
 * code (FW_EXIT_OK in SAFE after a requested stop, else FW_EXIT_FAULT). */
int fw_run_report(fw_run *r, const port_bus_counters_t *bus_counters, uint64_t telem_publish_errors,
                  const char *fault_dump, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
