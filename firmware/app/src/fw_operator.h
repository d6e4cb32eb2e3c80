/* The operator bus in the run (docs/can-profile.md): the port's frames through the
 * core's enable / e-stop machine (jaco/operator.h) into the runtime's stop, and the
 * controller's own frames (heartbeat, status, joints, emergency) out.
 *
 * fw_operator_step runs on the cycle thread before every start-up step and cycle:
 * it copies frames out of and into the port's rings (no system call), steps the
 * machine and returns the stop to request. fw_operator_wait runs between runs of
 * the start-up (before the first one with require_enable, after an operator stop
 * with rearm): it waits in periods for the operator's permit. */
#ifndef JACO_FW_OPERATOR_H
#define JACO_FW_OPERATOR_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "jaco/operator.h"
#include "jaco/port/opbus.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_OP_STEP_HISTORY 8u

typedef struct fw_operator {
  /* configuration */
  jc_op_cfg cfg;
  bool require_enable;           /* torque mode only while ENABLED; else only the e-stop stops */
  bool rearm;                    /* after an operator stop, wait for the permit and start again */
  int64_t status_period_ns;
  int64_t enable_timeout_ns;     /* 0: wait until a stop signal */
  int64_t period_ns;             /* the wait's poll period */
  port_opbus *bus;
  const char *interface;
  /* the machine */
  jc_operator op;
  port_can_state bus_state;
  /* controller frames */
  uint8_t status_counter, emcy_counter;
  int64_t next_status_ns;
  bool have_sent_status;
  jc_op_ctrl_status last_status;
  uint32_t transitions_seen;     /* supervisor log entries already looked at for EMCY */
  /* reactions: the start times of the last steps, and what each stop took */
  int64_t step_t_ns[FW_OP_STEP_HISTORY];
  uint32_t n_steps;
  uint32_t stops;
  uint32_t worst_cycles;         /* steps begun after the event, the acting one included */
  int64_t worst_ns;              /* acting step's start minus the event */
  int64_t last_ns;
  uint32_t last_cycles;
  jc_reason last_reason;         /* the last stop asked for: the status frame, records, summary */
  bool latched_seen;             /* !require_enable: the e-stop latch already acted on */
  uint32_t waits;                /* fw_operator_wait calls that returned with the permit */
  port_opbus_counters final;     /* the port's counters when fw_operator_close closed it */
} fw_operator;

/* cfg passed jc_op_cfg_check; bus is open. Nothing is sent. */
void fw_operator_init(fw_operator *o, const jc_op_cfg *cfg, bool require_enable, bool rearm,
                      double status_rate_hz, double enable_timeout_s, int64_t period_ns, port_opbus *bus,
                      const char *interface);

/* Before every start-up step and cycle, at now_ns (cycle thread): the stop the
 * operator asks for (JC_REASON_NONE: none), and the machine's state handed to the
 * runtime's records. No system call, no allocation. */
jc_reason fw_operator_step(fw_operator *o, jc_runtime *rt, int64_t now_ns);

/* Waits in periods (still sending the controller's frames) until the operator
 * permits torque control: true. false on a stop signal, when the enable timeout
 * passed (*timed_out), or, when first is false, without rearm. */
bool fw_operator_wait(fw_operator *o, jc_runtime *rt, bool first, bool *timed_out);

/* Closes the port's bus (its counters kept for the summary). NULL bus: nothing. */
void fw_operator_close(fw_operator *o);

/* The operator lines of the summary. */
void fw_operator_print_summary(const fw_operator *o, FILE *out);

#ifdef __cplusplus
}
#endif
#endif
