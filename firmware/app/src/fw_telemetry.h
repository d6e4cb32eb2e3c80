/* jaco-fw telemetry: what the cycle hands to the publisher thread, and the
 * sink that encodes it as LCM (jaco.fw_joint_state_t, jaco.fw_status_t,
 * jaco.fw_event_t) and prints supervisor transitions to stderr. The cycle only
 * copies a record into the port's SPSC ring; everything else happens on the
 * publisher thread. */
#ifndef JACO_FW_TELEMETRY_H
#define JACO_FW_TELEMETRY_H

#include <stdbool.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "jaco/port/telem.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CH_JOINTS "JACO_FW_JOINTS"
#define FW_CH_STATUS "JACO_FW_STATUS"
#define FW_CH_EVENT "JACO_FW_EVENT"

/* 4096 records = 8 s at 500 Hz (3 MB, locked): the publisher may stall that
 * long (a slow disk under file://) before the cycle starts to drop. */
#define FW_TELEM_RING_LEN 4096u

typedef enum { FW_REC_CYCLE = 1, FW_REC_EVENT = 2 } fw_rec_kind;

typedef struct fw_telem_rec {
  uint8_t kind;                 /* fw_rec_kind */
  int64_t deadline_misses;      /* FW_REC_CYCLE: cumulative */
  uint64_t drops;               /* telemetry drops so far, as the cycle saw them */
  jc_cycle_record cyc;          /* FW_REC_CYCLE */
  jc_transition ev;             /* FW_REC_EVENT */
  int64_t ev_t_ns;
} fw_telem_rec;

typedef struct fw_telem_sink {
  lcm_t *lcm;                   /* NULL: no publishing (url "none"), events still printed */
  bool print_events;
  uint8_t buf[4096];
  uint64_t publish_errors;
} fw_telem_sink;

/* port_telem_sink_fn for fw_telem_rec. */
int fw_telem_sink_fn(void *ctx, const void *rec);

/* Cycle thread: hands the supervisor's transitions from *sent on to the publisher (one
 * FW_REC_EVENT each, stamped now), advancing *sent. No allocation, no system call but the
 * port's clock. */
void fw_telem_push_events(port_telem *t, const jc_supervisor *sv, uint32_t *sent);

#ifdef __cplusplus
}
#endif
#endif
