/* Teleoperation in jaco-fw (--trajectory teleop; docs/teleop.md): the input source
 * ([teleop] source), its sample handed to the runtime before every cycle
 * (jc_runtime_set_teleop_input), the session file's record and replay, and the
 * summary lines.
 *
 * Sources:
 *   spnav    spacenavd through libspnav on the port's reader thread
 *            (jaco/port/posix/spnav.h); the cycle copies its lock-free slot.
 *            libspnav's bnum teleop.button_fingers is Fig 6.4's button 1,
 *            teleop.button_mode its button 2. teleop.record writes the session.
 *   pendant  the operator bus's 6-axis input (jc_op_input_at, its own age limit
 *            [operator] input_max_age_ms): its buttons field's bit
 *            teleop.button_fingers (default bit 0, the pendant's button 1) is Fig 6.4's
 *            button 1 and bit teleop.button_mode (default bit 1, button 2) its button 2;
 *            a press is a 0 -> 1 change of the bit seen by the cycle.
 *   replay   a session file (fw_teleop_session.h), read and checked before anything
 *            goes to the arm and held in memory; fed by time since RUNNING began,
 *            counted in cycles x period (lockstep: simulated time, deterministic);
 *            each sample is dated so its age is the session's.
 *
 * fw_teleop_input runs on the cycle thread: copies only, no system call beyond the
 * port's clock, no allocation. */
#ifndef JACO_FW_TELEOP_H
#define JACO_FW_TELEOP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fw_operator.h"
#include "fw_options.h"
#include "fw_stats.h"
#include "fw_teleop_session.h"
#include "jaco/port/posix/spnav.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fw_teleop {
  fw_tp_source source;
  uint8_t button[JC_TP_NBUTTONS];   /* device button of Fig 6.4's button 1, button 2 */
  int64_t period_ns;
  jc_tp_input in;                   /* the sample handed to the runtime last */
  uint64_t samples;                 /* fw_teleop_input calls */
  /* spnav */
  port_spnav *spnav;
  port_spnav_sample snap;
  port_spnav_config spnav_cfg;
  const char *record_path;
  port_spnav_counters final;        /* the reader's counters when it stopped */
  bool have_final;
  /* replay */
  fw_tp_session session;
  size_t next;                      /* the session's next event */
  size_t session_events;            /* its size, kept when fw_teleop_stop frees it */
  uint64_t run_cycle0;              /* the RUN whose time the replay follows */
  bool replay_started;
  int64_t last_event_ns;            /* session time of the last applied event (-1: none) */
  uint32_t presses_dev[32];         /* per device button */
  uint32_t buttons_dev;
  /* the operator bus, if any: the pendant source reads its axes, and for every source the
   * axes read zero unless its machine is ENABLED */
  const fw_operator *op;
  uint64_t gated;                   /* samples zeroed that way */
  uint16_t pendant_buttons;
} fw_teleop;

/* Checks the settings that span keys or need the file system, before anything is
 * opened (trajectory teleop only; 0 otherwise): source pendant needs [operator]
 * can_interface; an operator bus needs require_enable (motion only while enabled);
 * replay needs a file; record only with source spnav, into a directory that exists
 * and is writable. FW_EXIT_USAGE with the key named in err. */
int fw_teleop_check(const fw_options *o, char *err, size_t err_cap);

/* Prepares the source (replay: reads and checks the session, allocated here). Nothing
 * is started. FW_EXIT_USAGE with file:line in err for a bad session. */
int fw_teleop_open(fw_teleop *t, const fw_options *o, const jc_config *cfg, char *err, size_t err_cap);

/* Starts the source: spnav's reader thread (and its recording), the pendant's link to
 * the operator (op, open). FW_EXIT_SETUP with err filled when it cannot. */
int fw_teleop_start(fw_teleop *t, const fw_operator *op, char *err, size_t err_cap);

/* Cycle thread, before every cycle (after the operator's step): the sample at now_ns
 * into the runtime. */
void fw_teleop_input(fw_teleop *t, jc_runtime *rt, int64_t now_ns);

/* Stops the reader thread, frees the session. Idempotent. */
void fw_teleop_stop(fw_teleop *t);

/* The summary lines: source, modes, limits, reference speeds, fingers. */
void fw_teleop_print_summary(const fw_teleop *t, const fw_stats *st, const jc_runtime *rt, FILE *out);

const char *fw_teleop_source_name(fw_tp_source s);

#ifdef __cplusplus
}
#endif
#endif
