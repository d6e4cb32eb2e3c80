/* The runtime (2 ms by default): start-up, the control cycle and the controlled stop (prefix jc_).
 *
 * Freestanding C11, no allocation, no globals, no OS: the port hands over a bus
 * and a clock (jaco/actuator.h) at init and then calls, from its own loop:
 *
 *   jc_runtime_init(rt, &cfg, &bus, &clock);             // validates cfg, sends nothing
 *   while ((r = jc_runtime_step_startup(rt)) == JC_STEP_BUSY) {
 *     wait for the next period (realtime) or nothing (lockstep);
 *   }
 *   for (;;) {                                            // also after JC_STEP_FAILED:
 *     jc_runtime_cycle(rt, &rec) ... port copies rec     // the stop sequence runs here
 *     if (returned JC_STEP_DONE) break;                  // bus released, SAFE or FAULT
 *     if (signal or duration) jc_runtime_request_stop(rt);
 *     wait for the next period (realtime) or nothing (lockstep);
 *   }
 *
 * Cycle order (collect the previous exchange, then send): one cycle is
 *   collect replies to the commands written one period ago (deadline =
 *   write time + reply_timeout_ns) -> estimate state -> controller -> the final
 *   limit check -> drain (late bytes) -> encode -> write.
 * Why: the torque command (0x200 or 0x14) is what makes an actuator measure and answer, so with
 * either order the measurement a command is computed from is one period old.
 * Collect-then-send gives the actuators and the bus the whole period (minus
 * compute, ~10 us) to answer instead of a fixed slice after the write, sends
 * every command at the same phase of the period (low jitter at the actuator),
 * and computes each command from the freshest complete reply set. In lockstep
 * (hostsim) cycle() simply returns as soon as the replies are in.
 * Budget at 500 Hz (rs_plan.h): 6 x 0x200 + 6 replies = 240 bytes = 2,400 bits
 * (8N1), 0.8 ms at 3 Mbaud; 6 x 0x14 + 18 replies = 480 bytes = 4,800 bits, i.e.
 * >= 3 Mbaud for a 20 % margin; with 2 replies 360 bytes (2.25 Mbaud).
 *
 * All timing comes from jc_clock; all blocking is jc_bus.read up to a deadline.
 */
#ifndef JACO_RUNTIME_H
#define JACO_RUNTIME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/actuator.h"
#include "jaco/control.h"
#include "jaco/model.h"
#include "jaco/safety.h"
#include "jaco/teleop.h"
#include "rs485/rs485.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum jc_rt_status {
  JC_RT_OK = 0,
  JC_RT_ERR_NULL,         /* a required pointer was NULL */
  JC_RT_ERR_CONFIG,       /* configuration invalid: see jc_runtime.config_error */
  JC_RT_ERR_STATE         /* call not allowed in the current state */
} jc_rt_status;

const char *jc_rt_status_name(jc_rt_status s);

/* Where the velocity estimate comes from. */
typedef enum jc_vel_source {
  JC_VEL_ACTUATOR = 0,    /* 0x15 velocity word */
  JC_VEL_FINITE_DIFF = 1  /* eq 3.15 with the hold of eq 3.16 */
} jc_vel_source;

/* How torque mode is entered (docs/protocol.md, "The latest public client"). */
typedef enum jc_startup_profile {
  /* abr_jaco2 at its 2019 head, the latest public client that ran on real arms: 0x213,
   * 0x214, 0x215, 0x212, 0x208 (each -> 0x3F), then rounds of test torques in the plan's
   * command and 0x203(1) without 0x201, until every joint answered 0x204 == 257. */
  JC_STARTUP_ABR2019 = 0,
  /* The older sequence: 0x208, 0x214 if configured, the gravity phase, 0x201 -> 0x202
   * == 1, 0x203(1) to all six at once. */
  JC_STARTUP_VALIDATE = 1
} jc_startup_profile;

/* The torque word of abr2019's test torques to the joints still in position mode. */
typedef enum jc_test_torque {
  /* The holding torque (the gravity phase's target: the filtered measured torque, or
   * g(q)), rate-limited from 0: "gravity torques applied", what an actuator that
   * checks measured against applied torque at the switch accepts at any pose. At the
   * gravity-neutral pose abr started from, the same as ZERO within the sensor bias. */
  JC_TEST_TORQUE_HOLD = 0,
  JC_TEST_TORQUE_ZERO = 1   /* 0 Nm, abr_jaco2's bytes (refused away from a neutral pose
                               by an actuator that checks the agreement) */
} jc_test_torque;

/* Word 1 of abr2019's test torques (0x200 only: in 0x14 that word may be the reply
 * flag, whose word is not established, so it stays 0 there). */
typedef enum jc_test_word1 {
  JC_TEST_WORD1_OFF = 0,    /* 0 */
  JC_TEST_WORD1_INT = 1     /* the measured torque (actuator frame, Nm) as a truncated
                               integer, as abr_jaco2 writes it (its comment: written as a
                               float it gave torque errors); its meaning is not public */
} jc_test_word1;

/* The trust check of every motion reading (runtime_trust.c, docs/firmware-core.md "Trust
 * in every reading"). Each sample of a joint is compared with the last adopted one (the
 * anchor): the position change against the velocity words x the time between them
 * (trapezoid), the velocity change against a bounded acceleration, the residual
 * accumulated over a window (a slow creep), and in torque mode the torque word against
 * the command. The defaults are wide of what hostsim's sensors and a filtered real
 * velocity word do (reasons in the comments) and tight on the lies a failing actuator or
 * a raw-framing bit flip tells. */
typedef struct jc_trust_cfg {
  double pos_tol_deg;       /* per-sample |dp - (v_a + v)/2 dt| allowance (0.1 deg): hostsim's
                               encoder quantum is 1e-4 deg, its velocity word exact; a real
                               actuator's position and velocity come from one encoder */
  double vel_tol_deg_s;     /* |v - v_a| allowance beyond accel_max x dt (10 deg/s: velocity
                               word noise of a differentiated, filtered encoder) */
  double accel_max_deg_s2;  /* bound on |qdd| between two samples (35,000 deg/s^2): the wrist's
                               peak torque over its reflected rotor inertia alone (6.8 Nm /
                               0.0121 kg m^2 = 32,000 deg/s^2, hostsim's rotor assumption);
                               every real joint, with its link, accelerates less */
  double vel_lag_s;         /* velocity-word lag allowance x |v - v_a| (5 ms: a filtered
                               velocity word; also covers an integrator that samples the
                               velocity at the end of the step, dt / 2) */
  double timing_slack_s;    /* sampling-time uncertainty x |v| (2 ms: one period of jitter) */
  uint32_t window_cycles;   /* leaky window of the accumulated residual (250 = 0.5 s) */
  double window_tol_deg;    /* |accumulated residual| above it: POSITION_DRIFT (0.5 deg). A
                               creep of r deg per cycle trips after about window_tol / r
                               cycles; below window_tol / window_cycles per cycle never */
  double window_rel;        /* + this fraction of the path in the window (0.05: a velocity
                               word up to 5 % off scale is not a drift) */
  uint32_t retrust_samples; /* K consecutive consistent samples that re-trust a SUSPECT joint (3) */
  uint32_t reject_cycles;   /* a joint not re-trusted this many cycles after its first failed
                               sample is REJECTED and faults with that check's reason (4: below
                               the default COMM_LOSS count of 5, so the fault names the check) */
  double torque_tol_Nm;     /* torque mode: |tau_meas - command| allowance, absolute part
                               (1.5 Nm: sensor noise 0.1 Nm 1 sigma, bias up to 0.3 Nm, friction
                               up to 0.5 Nm + viscous, rotor-inertia torque) ... */
  double torque_tol_peak_frac; /* ... plus this fraction of the joint's peak torque (0.1:
                                  3.05 / 0.68 Nm) */
  double torque_rate_Nm_s;  /* slowest rate the actuator's torque loop is assumed to follow the
                               command at (20 Nm/s: hostsim's reading of abr's 0x212 0.02): the
                               measured torque may lie anywhere between this follower and the
                               command */
  uint32_t torque_cycles;   /* samples in a row outside that band: TORQUE_MISMATCH (25 = 50 ms) */
  double frozen_ref_move_deg; /* RUN with a joint trajectory: a position word that stays
                               bit-identical while the joint's reference moves this far is
                               POSITION_FROZEN (1 deg; 0 = off). hostsim's stuck encoder
                               reports position and velocity 0 "at rest": consistent with
                               itself, and with a torque that friction could be holding, so
                               no other check can tell it; a real joint that tracks a moving
                               reference changes its encoder count many times per degree
                               (the main job's worst tracking error is about 1.5 deg at the
                               wrist, but that is a lag of a moving joint, not a frozen count).
                               A blocked joint trips it too, which is what a user wants. Task
                               trajectories are not checked (their q_ref is only the IK
                               interpolation, which a task law may leave). */
} jc_trust_cfg;

/* Everything the runtime needs; every field has a default (jc_config_default). */
typedef struct jc_config {
  /* link and plan */
  rs_framing_t framing;              /* raw (default) or framed */
  rs_codec_cfg_t codec;              /* where the 0x14 reply-count flag goes */
  uint16_t plan_command;             /* the cycle's torque command: RS_CMD_SEND_POSITION_AND_
                                        TORQUE_COMMAND (0x200, default: one reply 0x15, what the
                                        latest real-arm client sends) or RS_CMD_GET_POSITION_
                                        COMMAND_ALL_VALUES (0x14: replies_per_cmd replies) */
  bool plan_round_robin;             /* 0x200 only: each cycle one joint (1..6 in turn) gets 0x14
                                        with replies_per_cmd replies instead, so its 0x16 / 0x17
                                        arrive every 6th cycle (default false: mixing the two on
                                        one actuator is not evidenced on real arms) */
  uint8_t replies_per_cmd;           /* replies to 0x14: 2 (0x15, 0x16) or 3 (+0x17, default) */
  uint16_t torque_kp;                /* 0x14 word 3 fields (units not public), plan 0x14 */
  uint8_t control_mode;
  uint8_t damping;
  /* 0x200 word 3 fields per joint (abr_jaco2 2019: Kp 1000, 1500, 1000, 1750, 1750, 1750,
   * mode 0x01, damping 0; units not public). The round robin's 0x14 carries them too, so
   * an actuator's torque loop sees the same fields every cycle. */
  uint16_t torque_kp_0x200[JC_NJ];
  uint8_t control_mode_0x200[JC_NJ];
  uint8_t damping_0x200[JC_NJ];
  /* timing (ns, the port's clock) */
  int64_t period_ns;                 /* 2,000,000 (500 Hz): finite differences, RUN and stop
                                        times. The fields counted in cycles (gravity_cycles,
                                        gravity_max_misses, max_consecutive_misses,
                                        limits.tau_rate_Nm_per_cycle) are not rescaled here:
                                        jaco-fw's options convert them with the period, so a
                                        1 kHz run keeps the 500 Hz one's physical values */
  int64_t reply_timeout_ns;          /* write -> collect deadline in the cycle (default
                                        1,800,000; lockstep: raise it, e.g. 100 ms) */
  int64_t min_reply_latency_ns;      /* replies faster than this are stale (0 = off) */
  /* A motion reply (0x02, 0x11, 0x15) byte-identical to the actuator's previous one
   * for the N-th time in a row or later is stale: not used, the set counts missing
   * (jaco/actuator.h, tagging rule 3b); missing that way max_consecutive_misses times
   * in a row -> STALE_REPLY. 0 = off. Default 3: a fresh reading repeats all 20 bytes
   * only if its torque and current words (sensor and ADC noise: hostsim draws 0.1 Nm
   * 1 sigma per reply) come out bit-identical; even with a coarse ADC (p ~ 0.1 per
   * word and pair) that is p ~ 0.01 per reply, so a false stale is ~1e-6 per reply
   * and a false STALE_REPLY (N-1 + max_consecutive_misses repeats) ~1e-14, while a
   * frozen actuator's data is used for at most N-1 = 2 cycles (4 ms). Counted in
   * replies, not time: the repeat chance is per measurement. */
  uint32_t stale_repeat_limit;
  int64_t startup_timeout_ns;        /* per start-up / stop exchange (default 50 ms) */
  /* start-up */
  uint32_t gravity_cycles;           /* 0x14 with g(q) before 0x201: at least this many (default
                                        50 = 100 ms) and until the rate-limited command equals
                                        g(q); more than 4x -> GRAVITY_LIMIT */
  uint32_t gravity_max_misses;       /* missing reply sets tolerated there (default 5) */
  bool gravity_from_measured;        /* gravity phase converges on the measured torque
                                        (filtered, what holds the arm in position mode, the
                                        value 0x201 validates against) instead of the model's
                                        g(q) (default true: an unmodelled payload would be
                                        refused); each joint within gravity_meas_max_dev_Nm of
                                        g(q), else GRAVITY_MISMATCH. gravity_max_misses then
                                        counts consecutive missing sets. */
  double gravity_meas_max_dev_Nm[JC_NJ]; /* default 6 Nm joints 1-3, 2 Nm joints 4-6 */
  bool estimate_payload;             /* at the switch to RUN, fit the payload mass (at
                                        payload.com_flange_m) to the entry torques: one least-
                                        squares parameter over the six joints, clamped to
                                        0..2.6 kg, skipped at poses where a payload makes no
                                        torque; the model then carries it (default false) */
  int64_t entry_blend_ns;            /* RUN: what is left between the entry torque and the
                                        model's g(q) fades out linearly over this. Default 0:
                                        the controller takes over at once (rate-limited); the
                                        difference includes the torque sensors' bias (hostsim:
                                        up to 0.3 Nm), which a soft wrist turns into motion */
  float torque_safety_max_Nm[JC_NJ]; /* 0x208 word 0 (default: the limits' tau_max) */
  float torque_safety_factor;        /* 0x208 word 1 (1.0 = off, default) */
  float torque_inactivity_ms;        /* 0x214 word 2, inactivity time, ms; 0 = do not send
                                        0x214. Default 501, abr_jaco2's value (201 gave them
                                        spurious torque-mode exits); its three other words
                                        default to abr_jaco2's values too. Answered by 0x3F. */
  float torque_params1_velocity_limit_filter; /* 0x214 word 0 */
  float torque_params1_feedforward_filter;    /* 0x214 word 1 */
  float torque_params1_error_resend_ms;       /* 0x214 word 3 */
  /* abr2019 profile (jc_startup_profile); the defaults are the values abr_jaco2 sends
   * (their units and exact effect are not public; hostsim acts on the inactivity time,
   * the switch threshold and the torque-error rate limiter). validate ignores them. */
  jc_startup_profile startup_profile;        /* default JC_STARTUP_ABR2019 */
  float torque_ff_velocity_under_gain;       /* 0x213 word 0 (0.8) */
  float torque_ff_current_voltage_conversion;/* 0x213 word 1 (125) */
  float torque_ff_static_friction;           /* 0x213 word 2 (2) */
  float torque_ff_max_static_friction;       /* 0x213 word 3 (2) */
  float torque_params2_switch_threshold;     /* 0x215 word 0 (5) */
  float torque_params2_position_limit_distance; /* 0x215 word 1 (5) */
  float torque_params2_error_deadband;       /* 0x215 word 2 (1) */
  float torque_params2_torque_brake;         /* 0x215 word 3 (0) */
  float torque_limits_control_gain_max;      /* 0x212 word 0 (4) */
  float torque_limits_error_rate;            /* 0x212 word 1, torque-error rate limiter (0.02) */
  jc_test_torque test_torque;                /* default JC_TEST_TORQUE_HOLD */
  jc_test_word1 test_word1;                  /* default JC_TEST_WORD1_INT (abr's choice) */
  uint32_t switch_rounds;                    /* rounds of test torques + 0x203(1) before the
                                                last 0x204 answer of a joint still in position
                                                mode is its fault (default 5; abr repeats
                                                without bound) */
  uint32_t switch_attempts;                  /* 0x203(1) sends to a joint whose 0x204 has not
                                                come within startup_timeout_ns (both profiles,
                                                default 3): it may be in torque mode, so it is
                                                fed while the answer is due and asked again;
                                                the last missing answer is SWITCH_TIMEOUT */
  /* 0x3F's data word that echoes the acknowledged command ID: -1 off (default: which
   * word, if any, is not public; armms-ros reads word 0, hostsim writes it there), or
   * 0..3: a 0x3F whose word differs from the command is ACK_MISMATCH. Both profiles. */
  int8_t ack_echo_word;
  bool check_start_pose;             /* start pose within start_pose_tol of start_pose */
  double start_pose_robot_deg[JC_NJ];
  double start_pose_tol_deg;
  double gravity_check_tol_Nm;       /* |tau_meas - g(q)| bound at start; 0 = off (default) */
  /* joints */
  jc_joint_map_cfg joint_map;
  /* safety */
  jc_limits_cfg limits;              /* DH frame (jc_config_set_position_limits_robot_deg
                                        converts robot degrees) */
  uint32_t max_consecutive_misses;   /* N: stop after N missing reply sets in a row (5) */
  /* Mode fallback is seen from an unsolicited 0x204 != 257 and, if configured, from a
   * status bit in 0x17 (its content is not public for the real arm; hostsim documents
   * word 3 bit 0 = torque mode). Off by default (-1); needs replies_per_cmd = 3. */
  int8_t mode_status_word_0x17;      /* -1 off, or the data word 0..3 */
  uint8_t mode_status_torque_bit;    /* bit of that word set while in torque mode */
  int64_t stop_ramp_ns;              /* torque ramp to g(q) in the stop (default 500 ms) */
  /* The stop brakes first: the hold law (ct_joint_pd around the pose at the stop, qd_ref
   * = 0, damping active) until every |qd| < stop_rest_rad_s or stop_brake_ns passed; then
   * the torque ramps from the hold law to g(q) over stop_ramp_ns; then 0x203(0). */
  int64_t stop_brake_ns;             /* default 1 s */
  double stop_rest_rad_s;            /* default 0.035 rad/s (2 deg/s) */
  uint32_t stop_switch_attempts;     /* 0x203(0) sends per actuator (default 3) */
  /* The stop's bound: no joint moves more than qd0^2 / (2 a) + 2 deg from where it was when
   * the stop began (qd0 its trusted speed then, a this deceleration, every joint); a trusted
   * state past it is STOP_OVERRUN. Default 75 deg/s^2 (1.309 rad/s^2): half the lowest the
   * brake achieved on hostsim (joint 2 from 64 deg/s: 13.9 deg, 148 deg/s^2; the wrist
   * brakes at 300 deg/s^2 or more); docs/firmware-core.md, "The controlled stop checks
   * what it does". */
  double stop_brake_decel_rad_s2;
  /* state estimate */
  jc_vel_source vel_source;          /* default JC_VEL_ACTUATOR */
  double fd_hold_eps_rad;            /* eq 3.16: |q_k - q_k-1| below it holds qd (1e-7) */
  jc_trust_cfg trust;                /* the trust check of every reading (above) */
  /* control */
  char controller[JC_NAME_LEN];      /* "ct_joint_pd" (default) or "hold" */
  char trajectory[JC_NAME_LEN];      /* "hold" (default) or "sinusoid" */
  jc_ctrl_gains gains;               /* Table 5.3 */
  jc_traj_params traj;               /* A = 20 deg, T = 8 s, phi = -pi/2 */
  jcm_payload_t payload;             /* what the model assumes at the flange. Computed
                                        torque makes the stiffness M(q) Kp, tiny at the wrist:
                                        with Table 5.3 gains an unmodelled 0.5 kg costs tens of
                                        degrees at joint 5 (tests/core); configure it. */
  jc_model_scalar_t model_scalar;    /* the build M, C qd, g and the Jacobians are evaluated in
                                        (double, the default; float; fixed: a saturated result
                                        is the fault MODEL_RANGE). Every call converts from and
                                        to double at the model's boundary (jaco/model.h); the
                                        joint map (Table 3.4) stays double whatever this is */
  /* teleoperation (trajectory "teleop", jaco/teleop.h, docs/teleop.md): the reference comes
   * from jc_runtime_set_teleop_input's samples through cfg.teleop */
  jc_tp_cfg teleop;
  /* The fingers 0x16..0x18 in the cycle (RUN only; off by default, and with it off the
   * bus carries exactly what it did without fingers). Each cycle one finger in turn gets
   * 20 bytes more out and 20 back: 0x01 (reply 0x02) until it has reported a position,
   * then 0x10 with its reference (reply 0x11, read like 0x02), clamped to the teleop
   * finger range whatever the reference says. A finger that misses finger_lost_misses
   * replies in a row is reported lost (a flag, never an arm fault: the hand is not what
   * holds the arm) and keeps being asked. */
  bool fingers;
  uint32_t finger_lost_misses;       /* default 5 */
} jc_config;

void jc_config_default(jc_config *cfg);

/* Soft position limits in robot degrees (what users write) into cfg->limits (DH
 * rad, ordered min < max whatever the joint's sign). */
jc_rt_status jc_config_set_position_limits_robot_deg(jc_config *cfg,
                                                     const double min_robot_deg[JC_NJ],
                                                     const double max_robot_deg[JC_NJ]);

/* Result of step_startup / cycle. */
typedef enum jc_step {
  JC_STEP_BUSY = 0,   /* call again (next period) */
  JC_STEP_READY = 1,  /* step_startup: torque mode entered, call cycle() */
  JC_STEP_FAILED = 2, /* step_startup: FAULT; call cycle() until DONE (stop sequence) */
  JC_STEP_DONE = 3    /* cycle: bus released; state is SAFE or FAULT */
} jc_step;

/* Phases below the supervisor state (internal sequencing, published for logs). */
typedef enum jc_phase {
  JC_PHASE_IDLE = 0,
  JC_PHASE_DISCOVER,
  JC_PHASE_CHECK_POSE,
  JC_PHASE_SAFETY_CONFIG,
  JC_PHASE_INACTIVITY_CONFIG,
  JC_PHASE_GRAVITY,
  JC_PHASE_VALIDATE,
  JC_PHASE_SWITCH_TORQUE,
  JC_PHASE_RUN,
  JC_PHASE_STOP_RAMP,
  JC_PHASE_STOP_SWITCH,
  JC_PHASE_RELEASED,
  /* abr2019 (appended: the values above are in published logs) */
  JC_PHASE_FEEDFORWARD_CONFIG,    /* 0x213 -> 0x3F */
  JC_PHASE_PARAMS2_CONFIG,        /* 0x215 -> 0x3F */
  JC_PHASE_LIMITS_CONFIG,         /* 0x212 -> 0x3F */
  JC_PHASE_TEST_TORQUE            /* the plan's command with the test torques */
} jc_phase;

/* ---- the runtime context, MuJoCo's mjModel / mjData split in one struct: a
 * constant part, written by jc_runtime_init only, and the data of each stage of
 * the sequence, each field naming the functions that write it (all others only
 * read). Fixed arrays only; the port declares it (static). */

/* Where the sequence is. */
typedef struct jc_rt_seq_data {
  jc_phase phase;                 /* the start-up steps, jc_rt_begin_stop, jc_rt_stop,
                                     jc_rt_stop_switch, jc_runtime_request_stop */
  uint64_t cycle;                 /* jc_runtime_step_startup, jc_runtime_cycle: one per call that
                                     steps (cycles and start-up steps so far) */
  uint32_t phase_cycles;          /* step_gravity: cycles spent in the gravity phase */
  uint32_t phase_misses;          /* step_gravity: of them with a missing reply set */
  uint8_t rr_joint;               /* jc_rt_send_torque: joint whose 0x14 the round robin sends
                                     next (0..5) */
  uint8_t torque_mask;            /* joints believed to be in torque mode: step_switch sets it
                                     (bits of the joints asked, cleared again for those that
                                     answered they are in position mode), jc_rt_check_events
                                     and jc_rt_stop_switch clear bits */
  uint8_t switched_mask;          /* step_switch: joints that answered 0x204 == 257 */
  uint8_t no_motion_mask;         /* jc_rt_check_events: joints that sent an error report (0x30)
                                     or reported a fall back to position mode; the stop sends
                                     them 0x203(0) only, never a position word */
  uint32_t switch_round;          /* step_switch: abr2019 rounds of 0x203(1) so far */
  /* The answers to 0x203(1) of the current round (step_switch, and the torque exchanges
   * while an answer is due): a joint whose answer is due may be in torque mode, so every
   * start-up step feeds it (and all others) until the answer comes, startup_timeout_ns
   * counted in steps x period_ns, then it is asked again, up to switch_attempts. */
  uint8_t switch_pending;         /* joints asked whose 0x204 has not come yet */
  uint8_t switch_stayed;          /* joints that answered 1 or 0 in this round */
  uint8_t switch_stayed_joint;    /* the lowest of them (RT_NO_JOINT none) ... */
  jc_reason switch_stayed_reason; /* ... and its outcome (SWITCH_STAYED_POSITION, _REFUSED) */
  uint32_t switch_asks;           /* 0x203(1) sends for the answers still due */
  uint32_t switch_wait;           /* start-up steps since the last of them */
  uint16_t fault_cmd;             /* the start-up step that faulted: the command it sent
                                     (0x208, 0x213, ...; 0 none), for CONFIG_NACK and the
                                     timeouts */
  bool stop_requested;            /* jc_runtime_request_stop */
  jc_reason stop_reason;          /* ... the reason its transition is logged with */
  /* Time inside RUN and the stop counts cycles x period_ns, not the wall
   * clock: identical in realtime, and right in lockstep where cycles run
   * faster than real time. */
  uint64_t run_cycle0;            /* step_switch: cycle RUN began (the trajectory's t = 0) */
} jc_rt_seq_data;

/* How far a joint's readings are believed (jc_rt_estimate_data.trust). The estimate
 * (state, act_pos_deg) is only ever written from TRUSTED samples, so everything that
 * reads it (the controller, the stop, the position word of the torque command) sees
 * the last trusted state of a joint that is not trusted. */
typedef enum jc_trust {
  JC_TRUST_TRUSTED = 0,   /* readings consistent: adopted */
  JC_TRUST_SUSPECT = 1,   /* a reading failed a check: not adopted, the joint holds */
  JC_TRUST_REJECTED = 2   /* readings stay inconsistent: never re-trusted by time alone */
} jc_trust;

/* State estimate, DH frame: jc_rt_update_state (jc_rt_estimate in the cycle, the
 * start-up steps before) unless a field says otherwise. */
typedef struct jc_rt_estimate_data {
  bool have_state;                /* a complete set was read once (also step_discover) */
  jc_joint_state state;
  double act_pos_deg[JC_NJ];      /* last actuator positions (0x14 word 0) */
  double q_prev_rad[JC_NJ];
  uint64_t q_sample_cycle[JC_NJ]; /* cycle of each joint's last sample (eq 3.15 h) */
  uint8_t implausible_mask;       /* joints whose last reply failed the plausibility check */
  uint8_t status_position_mask;   /* joints whose last 0x17 showed position mode (see
                                     mode_status_word_0x17); jc_rt_check_events clears it */
  uint32_t consecutive_bad[JC_NJ];/* cycles in a row without a usable reply set (missing or
                                     implausible): N of them -> COMM_LOSS. jc_rt_estimate and
                                     step_gravity; step_switch clears it */
  double g_last_Nm[JC_NJ];        /* jc_rt_update_gravity: last finite g(q) */
  float temperature_degC[JC_NJ];  /* jc_rt_update_state: last 0x16 temperature (raw x 0.01) */
  uint64_t temperature_cycle[JC_NJ]; /* jc_rt_update_state: cycle of that 0x16; 0 = none yet */
  double tau_meas_filt_Nm[JC_NJ]; /* step_gravity: filtered measured torque */
  jc_trust trust[JC_NJ];          /* per joint (0 = TRUSTED after init); REJECTED latches */
  /* runtime_trust.c: the anchor is the last adopted sample (act_pos_deg, q_sample_cycle
   * and the velocity word below, actuator frame). */
  double anchor_vel_dps[JC_NJ];   /* velocity word of the last adopted sample */
  uint8_t unadopted_mask;         /* joints whose sample this read was not adopted (physical
                                     bounds, NaN/inf or the trust check): they count as missing */
  uint8_t nonfinite_mask;         /* joints whose sample this read carried NaN/inf */
  bool frozen_valid[JC_NJ];       /* runtime_trust.c: a frozen-position run is being timed */
  float frozen_pos_deg[JC_NJ];    /* its position word (compared bit for bit) */
  double frozen_ref_rad[JC_NJ];   /* the joint's reference when the word last changed */
  uint64_t untrusted_cycle[JC_NJ];/* cycle of the first failed sample while not TRUSTED */
  jc_reason suspect_reason[JC_NJ];/* the check that sample failed (the fault it becomes) */
  uint32_t cand_count[JC_NJ];     /* SUSPECT: consecutive consistent samples so far */
  double cand_pos_deg[JC_NJ];     /* ... the last of them (actuator frame) */
  double cand_vel_dps[JC_NJ];
  uint64_t cand_cycle[JC_NJ];
  double cand_resid_deg[JC_NJ];   /* ... residual accumulated from the anchor along them */
  double cand_bound_deg[JC_NJ];   /* ... its allowance: that of the chain's first link */
  double drift_deg[JC_NJ];        /* leaky sum of the adopted samples' residuals */
  double drift_path_deg[JC_NJ];   /* leaky sum of |v| dt over the same window */
  double tau_follow_Nm[JC_NJ];    /* torque mode: the slowest follower of the command (DH) */
  bool tau_follow_valid[JC_NJ];
  uint32_t torque_bad[JC_NJ];     /* samples in a row outside the torque band */
} jc_rt_estimate_data;

/* Control in RUN, and the command. */
typedef struct jc_rt_control_data {
  jc_controller ctrl;             /* bound by jc_runtime_init, reset by step_switch, stepped by
                                     jc_rt_run */
  jc_trajectory traj;             /* bound by jc_runtime_init, planned by step_switch (on the
                                     runtime's model), evaluated by jc_rt_run */
  jc_reference ref;               /* jc_rt_run in RUN; outside it the state at rest
                                     (jc_runtime_cycle, jc_runtime_step_startup) */
  double tau_cmd_Nm[JC_NJ];       /* last command encoded (DH): step_gravity, jc_rt_run, jc_rt_stop */
  double entry_offset_Nm[JC_NJ];  /* step_switch: entry torque minus g(q), faded out in RUN */
  jc_task_track task_track;       /* jc_rt_run: flange pose error of this cycle (task trajectories) */
  bool task_track_valid;          /* jc_rt_run sets it, jc_runtime_cycle clears it each cycle */
  /* Teleoperation (cfg.trajectory "teleop"): the generator replaces the trajectory. */
  bool teleop_on;                 /* jc_runtime_init: cfg.trajectory is "teleop" */
  jc_tp tp;                       /* initialised by jc_runtime_init, started by step_switch,
                                     stepped by jc_rt_run */
  jc_tp_input tp_in;              /* jc_runtime_set_teleop_input: the latest sample */
  bool tp_in_valid;               /* a sample was handed in */
} jc_rt_control_data;

/* The controlled stop: jc_rt_begin_stop, jc_rt_stop (brake, ramp), jc_rt_stop_switch; the
 * checks (jc_rt_stop_check, every cycle of the stop) write the fields below ctrl's group. */
typedef struct jc_rt_stop_data {
  jc_controller ctrl;             /* "hold" with cfg.gains, the brake: bound by jc_runtime_init,
                                     reset by jc_rt_begin_stop, stepped by jc_rt_stop */
  uint8_t pending_mask;           /* joints still to confirm position mode (also
                                     jc_rt_check_events on a late confirmation) */
  uint32_t attempts;              /* jc_rt_stop_switch: 0x203(0) sent so far */
  double tau_from_Nm[JC_NJ];      /* command at the start of the stop (fallback ramp) */
  bool braking;                   /* still braking (s = 0) */
  uint64_t cycle0;                /* cycle the stop began */
  uint64_t ramp_cycle0;           /* cycle the torque ramp began */
  /* The checks: against the trusted state at the start (jc_rt_begin_stop sets these). */
  double q0_rad[JC_NJ];           /* trusted position when the stop began */
  double bound_rad[JC_NJ];        /* qd0^2 / (2 stop_brake_decel) + 2 deg: |q - q0| above it
                                     is STOP_OVERRUN */
  double qd_max_rad_s[JC_NJ];     /* |qd| above it is STOP_VELOCITY: the limit, or |qd0| when
                                     the stop began faster (a VELOCITY_LIMIT stop) */
  /* The last state of each joint that was trusted and passed the checks: what a joint the
   * stop does not trust is held at (g(q) of it, no PD, no damping), and the only positions
   * the stop's 0x14 / 0x200 carry in their position word (a setpoint in position mode). */
  double hold_q_rad[JC_NJ];
  double hold_pos_deg[JC_NJ];     /* actuator degrees (est.act_pos_deg of that sample) */
  uint8_t held_mask;              /* this cycle: joints not trusted (stale, est.trust not
                                     TRUSTED) or tripped */
  uint32_t untrusted_cycles[JC_NJ]; /* cycles in a row each joint answered readings that were
                                     not trusted (est.trust, or implausible) */
  uint8_t tripped_mask;           /* joints that failed a check: held for the rest of the stop */
  bool switch_now;                /* a check failed: 0x203(0) goes out next cycle, no ramp */
  jc_reason check_reason;         /* first check that failed in this stop (NONE: none); it is
                                     also logged (RUNNING/STOPPING -> FAULT, or FAULT -> FAULT
                                     when another fault was latched first) */
  uint8_t check_joint;            /* its joint (0xFF none) */
  uint32_t check_failures;        /* checks failed in this stop (one per joint at most) */
} jc_rt_stop_data;

/* The fingers in the cycle (cfg.fingers; runtime_fingers.c). Index k = finger 0x16 + k. */
typedef struct jc_rt_finger_data {
  uint8_t rr;                     /* the finger this cycle's exchange asks */
  uint8_t known_mask;             /* fingers that reported a position (0x02 or 0x11) */
  uint8_t replied_mask;           /* fingers whose last exchange was answered */
  uint8_t lost_mask;              /* finger_lost_misses in a row missing */
  double pos_deg[JC_TP_NFINGERS]; /* last reported position (actuator degrees) */
  double cmd_deg[JC_TP_NFINGERS]; /* last position commanded (clamped to the range) */
  uint32_t consecutive_missing[JC_TP_NFINGERS];
  uint32_t missing[JC_TP_NFINGERS];   /* cumulative */
  uint32_t rejected[JC_TP_NFINGERS];  /* replies not finite or outside the range (+ 5 deg) */
} jc_rt_finger_data;

/* What is published: jc_rt_fill_record, jc_runtime_cycle, jc_runtime_step_startup. */
typedef struct jc_rt_record_data {
  jc_recorder recorder;           /* the flight recorder */
  jc_cycle_record last;           /* the record of the last start-up step or cycle */
  int64_t last_cycle_ns;          /* t_ns of the last record (its period) */
  uint8_t op_state, op_flags;     /* jc_runtime_set_operator: copied into every record */
  uint16_t op_reason;
} jc_rt_record_data;

/* The read-only monitor: jc_runtime_init_monitor, jc_runtime_monitor. */
typedef struct jc_rt_monitor_data {
  jc_bus_guard *guard;            /* NULL: not a monitor runtime (init_monitor sets it) */
  bool discovered;                /* the first step (discovery) passed */
  uint64_t polls;                 /* polls written */
  uint32_t implausible[JC_NJ];    /* polls whose reply failed the plausibility check */
  uint32_t nonfinite[JC_NJ];      /* polls whose reply carried NaN/inf */
  uint32_t error_polls[JC_NJ];    /* polls during which a 0x30 arrived */
} jc_rt_monitor_data;

typedef struct jc_runtime {
  /* ---- constants: jc_runtime_init (limits: cfg.limits) */
  jc_config cfg;
  char config_error[64];          /* which field jc_runtime_init rejected */
  jc_model_t model;               /* the payload alone is written once more, by the payload
                                     estimate at the switch to RUN (outside the cycle) */
  double payload_est_kg;          /* payload the model carries (configured; estimated as above) */
  jc_joint_map jmap;
  jc_clock clock;                 /* the port's clock: every time the runtime reads */
  /* ---- data of the stages */
  jc_rt_seq_data seq;
  jc_supervisor sv;               /* jc_rt_goto, jc_rt_fault */
  jc_bus_master bm;               /* the bus master's own: written by jc_bm_* only */
  jc_model_data_t mdata;          /* the model's scratch: whoever calls the model */
  jc_rt_estimate_data est;
  jc_rt_control_data ctl;
  jc_rt_stop_data stop;
  jc_rt_record_data record;
  jc_rt_monitor_data mon;
  jc_rt_finger_data fing;
} jc_runtime;

/* Validates cfg (on error writes config_error and returns JC_RT_ERR_CONFIG;
 * nothing is sent on the bus either way), builds the model, joint map, bus
 * master, controller and trajectory. State INIT. */
jc_rt_status jc_runtime_init(jc_runtime *rt, const jc_config *cfg, const jc_bus *bus,
                             const jc_clock *clock);

/* One start-up step (one bus exchange, blocking in jc_bus.read up to
 * startup_timeout_ns): DISCOVERY (0x01 -> 0x02 from all six), POSITION_HOLD (pose
 * checks), TORQUE_ENTRY by cfg.startup_profile:
 *   abr2019:  0x213, 0x214 (if torque_inactivity_ms > 0), 0x215, 0x212, 0x208, each
 *             -> 0x3F; then rounds of [test torques in the plan's command until they
 *             are reached unclamped, 0x203(1) -> 0x204] until every joint answered
 *             257; a switched joint gets its holding torque in every later exchange
 *             (in the 0x203 exchange too), never the test torque.
 * Both: a joint that was sent 0x203(1) may be in torque mode until its 0x204 says
 * otherwise, so from then on every step sends every joint not asked in it its last
 * command (the holding torque) and waits for replies at most reply_timeout_ns: a joint
 * in torque mode gets a torque command at least every second step (2 x period_ns) until
 * RUN or the stop takes over. A 0x204 that comes after its own exchange (in a later
 * one, as the bus master's unsolicited mode report) is the answer; one that has not come
 * after startup_timeout_ns (steps x period_ns) is asked again, up to switch_attempts,
 * then SWITCH_TIMEOUT.
 *   validate: 0x208 -> 0x3F, 0x214 if configured, gravity_cycles of the torque command
 *             with g(q), 0x201 -> 0x202 == 1, 0x203(1) -> 0x204 == 257.
 * 0x204: 257 torque, 1 SWITCH_STAYED_POSITION, 0 SWITCH_REFUSED, else
 * SWITCH_UNKNOWN_REPLY; 0x3E to a configuration message: CONFIG_NACK at once.
 * READY when all six are in torque mode; FAILED with the reason in jc_runtime_fault(). */
jc_step jc_runtime_step_startup(jc_runtime *rt);

/* One control cycle (see the order above). RUNNING: controller + limits.
 * STOPPING / FAULT: the stop sequence (ramp to g(q), then 0x203(0) -> 0x204 == 1,
 * still sent to the actuators that answer when one is silent). rec (may be
 * NULL) receives this cycle's record; it is also pushed to the flight recorder.
 * Returns BUSY, or DONE once the bus is released. */
jc_step jc_runtime_cycle(jc_runtime *rt, jc_cycle_record *rec);

/* Asks for a controlled stop (signal, end of duration). Idempotent. Before
 * torque mode was entered it just releases. */
void jc_runtime_request_stop(jc_runtime *rt);

/* As jc_runtime_request_stop, the transition it causes logged with why (the
 * operator bus's JC_REASON_OP_*) instead of STOP_REQUEST. The first request's
 * reason is kept. */
void jc_runtime_request_stop_for(jc_runtime *rt, jc_reason why);

/* After a stop that ended in SAFE with no fault latched: back to INIT (logged
 * SAFE -> INIT, OP_REARMED), so the next jc_runtime_step_startup begins a whole
 * new start-up (discovery, pose check, torque entry). Keeps the cycle counter,
 * the flight recorder, the transition log, the bus counters and the estimate's
 * last state; resets the sequence, the trust check, the controller, the
 * trajectory and the stop. JC_RT_ERR_STATE (nothing changed) otherwise. */
jc_rt_status jc_runtime_rearm(jc_runtime *rt);

/* The operator bus's state for the records of the next steps and cycles (the
 * port's machine, jaco/operator.h). Without an operator bus it stays 0. */
void jc_runtime_set_operator(jc_runtime *rt, uint8_t op_state, uint8_t op_flags, uint16_t op_reason);

/* The teleoperation input for the next cycles (copied; NULL: none connected). The
 * port's reader fills a lock-free slot outside the cycle; the cycle copies it here. */
void jc_runtime_set_teleop_input(jc_runtime *rt, const jc_tp_input *in);

jc_state jc_runtime_state(const jc_runtime *rt);
jc_reason jc_runtime_fault(const jc_runtime *rt);        /* JC_REASON_NONE if none */
uint8_t jc_runtime_fault_joint(const jc_runtime *rt);    /* 0..5, 0xFF none */
jc_phase jc_runtime_phase(const jc_runtime *rt);
/* The command the faulted start-up step sent (0x208, 0x213, 0x203, ...), 0 if none. */
uint16_t jc_runtime_fault_command(const jc_runtime *rt);
const char *jc_phase_name(jc_phase p);

/* Read-only views for the port's publishers. */
const jc_supervisor *jc_runtime_supervisor(const jc_runtime *rt);  /* transitions */
const jc_recorder *jc_runtime_recorder(const jc_runtime *rt);      /* dump on fault */
const jc_act_counters *jc_runtime_counters(const jc_runtime *rt, unsigned joint);
const jc_bus_master *jc_runtime_bus(const jc_runtime *rt);
/* The record of the last start-up step or cycle (start-up steps are recorded
 * too, in the flight recorder and here, for publishing). */
const jc_cycle_record *jc_runtime_last_record(const jc_runtime *rt);

/* ---- the read-only bus monitor (runtime_monitor.c)
 *
 * Discovery and polling, never torque mode: for a first look at a real arm
 * (docs/bringup.md). Every write of a monitor runtime goes through a jc_bus_guard
 * with the monitor's allow-list, set up by jc_runtime_init_monitor itself, so
 * neither a bug in the monitor nor a start-up or cycle call on this runtime can
 * put anything else on the bus.
 *
 *   jc_runtime_init_monitor(rt, &guard, &cfg, &bus, &clock);
 *   jc_runtime_monitor(rt, timeout, &s, &rec);            // discovery
 *   while (jc_runtime_monitor(rt, timeout, &s, &rec) == JC_STEP_BUSY) {
 *     print / publish s and rec; wait for the next poll (realtime);
 *     if (signal or duration) jc_runtime_request_stop(rt);
 *   }
 */

/* The allow-list: GET_ACTUALPOSITION (0x01) with zero data, to a joint. Only
 * requests whose read-only nature the public sources establish are on it
 * (docs/bringup.md, "The monitor's allow-list", says why 0x27, 0x29 and 0x2E are
 * not). Returns the number of rules; *rules points at constant storage. */
size_t jc_monitor_allow_list(const jc_guard_rule **rules);

/* jc_runtime_init with guard (allow-list above) in front of bus. guard must
 * outlive rt. Nothing is sent. */
jc_rt_status jc_runtime_init_monitor(jc_runtime *rt, jc_bus_guard *guard, const jc_config *cfg,
                                     const jc_bus *bus, const jc_clock *clock);

/* One poll as the actuators reported it (actuator frame, 0x02: no joint map). */
typedef struct jc_monitor_sample {
  uint64_t poll;                  /* 0 = discovery, then 1, 2, ... */
  int64_t t_ns;                   /* clock at the start of the step */
  uint8_t replied_mask;           /* joints whose 0x02 arrived, finite and plausible */
  uint8_t missing_mask;           /* joints without a 0x02 by the deadline */
  uint8_t implausible_mask;       /* 0x02 outside physical bounds (not used) */
  uint8_t nonfinite_mask;         /* 0x02 with NaN/inf (not used) */
  uint8_t error_mask;             /* joints that sent 0x30 since the last poll */
  uint32_t error_type[JC_NJ];     /* its error type (rs_error_type_name), where error_mask */
  uint8_t mode_report_mask;       /* joints that sent an unsolicited 0x204 */
  uint32_t mode_report[JC_NJ];    /* its word 0 (257 torque, 1 position) */
  uint8_t pose_limit_mask;        /* joints outside the soft position limits (a start-up
                                     would refuse: POSE_LIMIT) */
  /* Valid where replied_mask (else the last valid value, or 0). */
  double current_A[JC_NJ];
  double position_deg[JC_NJ];     /* as reported, unwrapped */
  double velocity_deg_s[JC_NJ];
  double torque_Nm[JC_NJ];
  /* DH torque minus the model's g(q) at the measured pose: what the start-up's
   * gravity check (startup.gravity_check_tol_Nm) would test. */
  double gravity_dev_Nm[JC_NJ];
} jc_monitor_sample;

/* One step of a monitor runtime. The first is discovery, exactly the start-up's
 * (0x01 -> 0x02 from all six, within startup_timeout_ns; DISCOVERY_TIMEOUT,
 * NONFINITE, IMPLAUSIBLE, BUS_IO, ENCODE): BUSY in POSITION_HOLD, or FAILED
 * (FAULT). Every later call is one poll: 0x01 to all six, replies collected
 * until the write + poll_timeout_ns; BUSY. A poll does not fault on what the arm
 * answers (missing, implausible or NaN replies, 0x30, 0x204 are reported in out
 * and counted); a failed write faults: MONITOR_REFUSED if the guard refused it,
 * else BUS_IO. After jc_runtime_request_stop: DONE, SAFE, nothing sent. Not a
 * monitor runtime: FAILED, nothing sent. out and rec may be NULL; rec is also
 * pushed to the flight recorder (reference = measured, commands 0). */
jc_step jc_runtime_monitor(jc_runtime *rt, int64_t poll_timeout_ns, jc_monitor_sample *out,
                           jc_cycle_record *rec);

#ifdef __cplusplus
}
#endif
#endif /* JACO_RUNTIME_H */
