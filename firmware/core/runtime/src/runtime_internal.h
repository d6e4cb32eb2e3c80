/* Shared between the runtime sources (not installed). */
#ifndef JACO_RUNTIME_INTERNAL_H
#define JACO_RUNTIME_INTERNAL_H

#include "jaco/core_math.h"
#include "jaco/runtime.h"

#define RT_ALL_JOINTS 0x3Fu
#define RT_NO_JOINT 0xFFu


/* The runtime's clock (ns, the port's time base). */
static inline int64_t jc_rt_now_ns(const jc_runtime *rt) { return rt->clock.now_ns(rt->clock.ctx); }

/* What the stages of one cycle hand each other (on jc_runtime_cycle's stack). */
typedef struct jc_rt_cycle_io {
  int64_t t0_ns;              /* cycle start (jc_runtime_cycle) */
  int64_t tc_ns;              /* replies collected, compute begins (jc_rt_estimate) */
  uint8_t replied;            /* joints whose sample the estimate adopted (jc_rt_estimate) */
  uint8_t stale;              /* the others: their state is the last trusted one (jc_rt_estimate) */
  double tau_ctrl_Nm[JC_NJ];  /* upstream torque of this cycle (jc_rt_run, jc_rt_stop) */
  jc_limit_out lim;           /* the final limit check of this cycle (jc_rt_run, jc_rt_stop) */
} jc_rt_cycle_io;

/* ---- the cycle's stages, in order (one file each) */
/* runtime_estimate.c: collect, state estimate, communication checks, g(q). */
void jc_rt_estimate(jc_runtime *rt, jc_rt_cycle_io *io);
/* runtime_run.c: RUN: trajectory, controller, limits; sets tau_cmd_Nm unless it faulted. */
void jc_rt_run(jc_runtime *rt, jc_rt_cycle_io *io);
/* runtime_stop.c: STOP_RAMP: brake, ramp to g(q), limits; sets tau_cmd_Nm. The
 * stop's write stage (0x203(0) in STOP_SWITCH) is jc_rt_stop_switch. */
void jc_rt_stop(jc_runtime *rt, jc_rt_cycle_io *io);
void jc_rt_stop_switch(jc_runtime *rt, const jc_rt_cycle_io *io);
/* The stop's checks on this cycle's estimate (both stop phases): velocity, soft position
 * limits and the bound against the trusted state at the start; sets held_mask and keeps
 * the hold positions on trusted samples that passed. A failure names its reason (90-93). */
void jc_rt_stop_check(jc_runtime *rt, const jc_rt_cycle_io *io);
/* Starts the stop sequence (RELEASED at once if nothing is in torque mode). */
void jc_rt_begin_stop(jc_runtime *rt);

/* runtime_startup.c: discovery, 0x01 -> 0x02 from all six and its checks
 * (also the read-only monitor's first step): BUSY in POSITION_HOLD, or FAILED. */
jc_step jc_rt_discover(jc_runtime *rt);

/* The controlled stop is under way (its ramp or its switch to position mode). */
static inline bool jc_rt_in_stop(const jc_runtime *rt) {
  return rt->seq.phase == JC_PHASE_STOP_RAMP || rt->seq.phase == JC_PHASE_STOP_SWITCH;
}

/* The position word of joint j's torque command (actuator degrees, a setpoint to an
 * actuator in position mode): in the stop the position the stop holds it at (trusted and
 * within the stop's checks), else the last trusted sample. */
static inline double jc_rt_position_word_deg(const jc_runtime *rt, unsigned j) {
  return jc_rt_in_stop(rt) ? rt->stop.hold_pos_deg[j] : rt->est.act_pos_deg[j];
}

/* ---- shared by the stages and the start-up steps */
/* Lowest joint in mask, or RT_NO_JOINT. */
uint8_t jc_rt_first_joint(uint8_t mask);
/* Latches a fault (first reason kept) and starts the stop sequence if any
 * actuator may be in torque mode, else releases. */
void jc_rt_fault(jc_runtime *rt, jc_reason reason, uint8_t joint);
/* Normal transition (logged). */
void jc_rt_goto(jc_runtime *rt, jc_state to, jc_reason reason, uint8_t joint);
/* Reads 0x15 / 0x02 / 0x11 (motion_cmd) of the joints in mask into rt->state, the samples
 * the trust check adopts only (rt->est.unadopted_mask: the others; a trust fault is
 * latched here). Returns the first joint whose reply carried NaN/inf, or RT_NO_JOINT. */
uint8_t jc_rt_update_state(jc_runtime *rt, uint8_t mask, uint16_t motion_cmd);
/* Motion words within physical bounds: |v| within 3x the no-load speed, |torque| within
 * 3x peak (the first gate of every sample: outside it a reply is corrupt, not data). */
bool jc_rt_plausible_bounds(unsigned j, const rs_motion_state_t *ms);
/* The monitor's check: the bounds and the position step since the last sample within 3x
 * the no-load speed (+1 deg). The control runtime uses the trust check instead. */
bool jc_rt_plausible(const jc_runtime *rt, unsigned j, const rs_motion_state_t *ms);

/* runtime_trust.c: the trust check of a sample of joint j that passed the bounds; true if
 * the estimate adopts it. *failed: the sample itself failed a check (a SUSPECT joint's
 * consistent samples before re-trust are not adopted and have not failed). May latch a
 * fault (POSITION_DRIFT, TORQUE_MISMATCH). */
bool jc_rt_trust_sample(jc_runtime *rt, unsigned j, const rs_motion_state_t *ms, bool *failed);
/* Joints SUSPECT for trust.reject_cycles since their failed sample become REJECTED and
 * fault with that sample's reason. Once per read of the states (jc_rt_update_state). */
void jc_rt_trust_tick(jc_runtime *rt);
/* Encodes the plan's torque command with tau_dh_Nm (already limited) for every
 * joint into msgs, with the replies each asks for; word1_raw (NULL: 0) goes into
 * word 1 where the command has it free (0x200). Sends nothing. */
jc_act_status jc_rt_encode_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ], const uint32_t *word1_raw,
                                  rs_msg_t msgs[JC_NJ], uint16_t expect[JC_NJ][JC_ACT_MAX_REPLIES],
                                  uint8_t n_expect[JC_NJ]);
/* jc_rt_encode_torque to every joint (word 1 zero) and opens the exchange. */
jc_act_status jc_rt_send_torque(jc_runtime *rt, const double tau_dh_Nm[JC_NJ]);
/* The fault a failed exchange (jc_rt_send_torque, jc_bm_exchange) stands for:
 * ENCODE for a message refused by rs485_proto or the bus master, else BUS_IO. */
jc_reason jc_rt_send_fault(jc_act_status st);
/* runtime_fingers.c (cfg.fingers): jc_rt_send_torque queues finger rt->fing.rr into the
 * RUN cycle's write (0x01 until it reported a position, then 0x10 with its clamped
 * reference); jc_rt_estimate reads its reply after the collect (check, lost flag). */
void jc_rt_fingers_queue(jc_runtime *rt);
void jc_rt_fingers_collect(jc_runtime *rt);
/* g(q) of the current state into rt->g_last_Nm if q is finite. */
void jc_rt_update_gravity(jc_runtime *rt);
/* Fills a telemetry record from the runtime's current state. */
void jc_rt_fill_record(jc_runtime *rt, jc_cycle_record *r, int64_t t0, int64_t compute_ns, uint8_t replied,
                       uint8_t stale, const double *tau_ctrl, uint32_t flags);
/* Reacts to 0x30 / unsolicited 0x204 seen by the bus master, and to its reply
 * bookkeeping (ADDRESS_CONFLICT, STALE_REPLY); true if a fault fired. */
bool jc_rt_check_events(jc_runtime *rt);

#endif
