/* jaco-fw telemetry, the target-neutral part: the record the cycle hands to
 * the publisher, and its encoding into the LCM messages jaco.fw_joint_state_t,
 * jaco.fw_status_t, jaco.fw_teleop_t and jaco.fw_event_t (lcm-gen's C encoders). jaco-fw's sink
 * (fw_telemetry.h) publishes the bytes with lcm_publish; the MCU's sends them
 * framed on its telemetry UART, where jaco-uart-bridge publishes them
 * unchanged: both produce the same bytes for the same record. */
#ifndef JACO_FW_TELEM_RECORD_H
#define JACO_FW_TELEM_RECORD_H

#include <stddef.h>
#include <stdint.h>

#include "jaco/port/telem.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CH_JOINTS "JACO_FW_JOINTS"
#define FW_CH_STATUS "JACO_FW_STATUS"
#define FW_CH_EVENT "JACO_FW_EVENT"
#define FW_CH_TELEOP "JACO_FW_TELEOP" /* RUNNING cycles of trajectory teleop only */

/* Bytes the largest encoded message needs (jaco.fw_joint_state_t is about
 * 430; an event carries three short names). */
#define FW_TELEM_MSG_MAX 1024u

typedef enum { FW_REC_CYCLE = 1, FW_REC_EVENT = 2 } fw_rec_kind;

/* The clock of the messages' utime (jaco.fw_status_t.time_base). */
typedef enum {
  FW_TIME_MONOTONIC = 0, /* port clock (CLOCK_MONOTONIC): realtime runs, the monitor */
  FW_TIME_SIMULATED = 1  /* cycle x period: lockstep, where cycles run back to back */
} fw_time_base;

typedef struct fw_telem_rec {
  uint8_t kind;                 /* fw_rec_kind */
  uint8_t time_base;            /* fw_time_base of utime; wall_utime is always the port clock */
  uint8_t phase;                /* FW_REC_CYCLE: jc_phase the step or cycle ran in */
  int32_t period_ns;            /* FW_TIME_SIMULATED: the cycle period (utime = cycle x it); the
                                   runtime bounds it to 1 s, so 32 bits keep the record's size */
  int64_t deadline_misses;      /* FW_REC_CYCLE: cumulative */
  uint64_t drops;               /* telemetry drops so far, as the cycle saw them */
  jc_cycle_record cyc;          /* FW_REC_CYCLE */
  jc_transition ev;             /* FW_REC_EVENT */
  int64_t ev_t_ns;
} fw_telem_rec;

/* Receives one encoded message; returns 0 if it went out. */
typedef int (*fw_telem_emit_fn)(void *ctx, const char *channel, const uint8_t *msg, size_t n);

/* Encodes the messages of one record into buf[cap] (FW_TELEM_MSG_MAX is
 * enough) and hands each to emit: a cycle gives JACO_FW_JOINTS then
 * JACO_FW_STATUS (then JACO_FW_TELEOP when its record holds a teleop reference), an
 * event JACO_FW_EVENT. Returns 0, or -1 if an encode or
 * an emit failed (the others are still tried). */
int fw_telem_encode(const fw_telem_rec *r, uint8_t *buf, size_t cap, fw_telem_emit_fn emit, void *ctx);

/* The event's status line ("jaco-fw: cycle N: A -> B (REASON, joint J)"). */
void fw_telem_print_event(const fw_telem_rec *r);

/* Cycle thread: hands the supervisor's transitions from *sent on to the publisher (one
 * FW_REC_EVENT each, stamped now, on the clock time_base / period_ns name as in
 * fw_telem_rec), advancing *sent. No allocation, no system call but the port's clock. */
void fw_telem_push_events(port_telem *t, const jc_supervisor *sv, uint32_t *sent, uint8_t time_base,
                          int32_t period_ns);

/* utime of a record, us: its cycle x period_ns / 1000 (FW_TIME_SIMULATED) or t_ns / 1000. */
int64_t fw_telem_utime(uint8_t time_base, int32_t period_ns, uint64_t cycle, int64_t t_ns);

#ifdef __cplusplus
}
#endif
#endif
