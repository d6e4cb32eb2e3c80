/* Safety supervisor, the final limit check and the flight recorder (prefix jc_).
 *
 * Freestanding C11: no allocation, no globals, no OS. Joint quantities are in the
 * DH frame of the model (radians, rad/s, Nm; thesis Table 3.4 maps robot angles
 * to DH angles), index 0 = joint 1 (base) .. 5 = joint 6 (wrist).
 *
 * Three pieces:
 *  - jc_supervisor: the state machine INIT -> DISCOVERY -> POSITION_HOLD ->
 *    TORQUE_ENTRY -> RUNNING -> STOPPING -> SAFE, with FAULT reachable from every
 *    state. Every transition is logged (cycle, from, to, reason) in a ring the
 *    port reads by absolute index to publish it.
 *  - jc_limits_apply() / jc_limits_apply_task(): THE one place every torque
 *    command passes before it is encoded. Whatever upstream computed (NaN, inf,
 *    1e300), its output is finite and within the torque magnitude and torque
 *    rate limits; it also holds the state checks (speed, position, joint or
 *    flange pose tracking).
 *  - jc_recorder: ring of the last JC_RECORDER_LEN cycle records, read oldest
 *    to newest when a fault is dumped.
 */
#ifndef JACO_SAFETY_H
#define JACO_SAFETY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/arm.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Cycles kept by the flight recorder. A build option (CMake JACO_RECORDER_LEN, a
 * public compile definition of the safety library, so every translation unit sees
 * the same ring): a record is about 440 bytes, and 256 of them do not fit a small
 * MCU's RAM. A power of two, so the ring's index is a mask, not a 64-bit division. */
#ifndef JC_RECORDER_LEN
#define JC_RECORDER_LEN 256u
#endif
#ifdef __cplusplus
static_assert(JC_RECORDER_LEN >= 1u && (JC_RECORDER_LEN & (JC_RECORDER_LEN - 1u)) == 0u,
              "JC_RECORDER_LEN is a power of two");
#else
_Static_assert(JC_RECORDER_LEN >= 1u && (JC_RECORDER_LEN & (JC_RECORDER_LEN - 1u)) == 0u,
               "JC_RECORDER_LEN is a power of two");
#endif
#define JC_TRANSITION_LOG_LEN 64u

/* Supervisor states. Numeric values are published (telemetry): append only. */
typedef enum jc_state {
  JC_STATE_INIT = 0,          /* configured, nothing sent yet */
  JC_STATE_DISCOVERY = 1,     /* 0x01 -> 0x02 to every actuator */
  JC_STATE_POSITION_HOLD = 2, /* actuators in position mode, pose checked */
  JC_STATE_TORQUE_ENTRY = 3,  /* configuration, test / gravity torques, (0x201,) 0x203(1) */
  JC_STATE_RUNNING = 4,       /* torque control, controller in the loop */
  JC_STATE_STOPPING = 5,      /* controlled stop in progress (ramp, 0x203(0)) */
  JC_STATE_SAFE = 6,          /* actuators back in position mode, bus released */
  JC_STATE_FAULT = 7          /* a fault was latched; the stop sequence runs in it */
} jc_state;

/* Reason codes of transitions and faults. Append only (published). */
typedef enum jc_reason {
  JC_REASON_NONE = 0,
  JC_REASON_START = 1,               /* start-up requested */
  JC_REASON_DISCOVERED = 2,          /* every actuator answered 0x01 */
  JC_REASON_POSE_OK = 3,             /* pose checked, torque entry begins */
  JC_REASON_TORQUE_MODE = 4,         /* every actuator confirmed 0x204 == 257 */
  JC_REASON_STOP_REQUEST = 5,        /* jc_runtime_request_stop (signal, duration) */
  JC_REASON_STOP_DONE = 6,           /* every reachable actuator in position mode */
  /* faults: */
  JC_REASON_DISCOVERY_TIMEOUT = 20,  /* an actuator did not answer 0x01 */
  JC_REASON_POSE_LIMIT = 21,         /* start pose outside the soft limits */
  JC_REASON_POSE_MISMATCH = 22,      /* start pose too far from the configured one */
  JC_REASON_GRAVITY_MISMATCH = 23,   /* measured torque far from g(q): not neutral */
  JC_REASON_SAFETY_CONFIG_TIMEOUT = 24, /* 0x208 not acknowledged with 0x3F */
  JC_REASON_INACTIVITY_CONFIG_TIMEOUT = 25, /* 0x214 not acknowledged */
  JC_REASON_VALIDATION_TIMEOUT = 26, /* no 0x202 */
  JC_REASON_VALIDATION_REFUSED = 27, /* 0x202 != 1 */
  JC_REASON_SWITCH_TIMEOUT = 28,     /* no 0x204 after 0x203(1) */
  JC_REASON_SWITCH_REFUSED = 29,     /* 0x204 != 257 */
  JC_REASON_GRAVITY_PHASE_MISS = 30, /* replies missing during the gravity cycles */
  JC_REASON_GRAVITY_LIMIT = 31,      /* g(q) not reachable within the torque limits */
  JC_REASON_IMPLAUSIBLE = 32,        /* a start-up reading outside physical bounds */
  JC_REASON_COMM_LOSS = 40,          /* N consecutive missing replies */
  JC_REASON_ACTUATOR_ERROR = 41,     /* 0x30 error report */
  JC_REASON_MODE_FALLBACK = 42,      /* actuator left torque mode by itself */
  JC_REASON_NONFINITE = 43,          /* NaN/inf in a measurement or a command */
  JC_REASON_VELOCITY_LIMIT = 44,     /* |qd| above the no-load speed limit */
  JC_REASON_POSITION_LIMIT = 45,     /* q outside the soft position limits */
  JC_REASON_TRACKING_LIMIT = 46,     /* |q_ref - q| above the tracking limit */
  JC_REASON_CONTROLLER = 47,         /* the controller reported an error */
  JC_REASON_BUS_IO = 48,             /* the bus seam returned an error */
  JC_REASON_STOP_INCOMPLETE = 49,    /* an actuator never confirmed position mode */
  JC_REASON_TASK_TRACKING_LIMIT = 50, /* flange pose error above the task tracking limit */
  JC_REASON_ENCODE = 51,             /* rs485_proto refused to encode a message the runtime built */
  JC_REASON_MODEL_RANGE = 52,        /* the fixed-point model saturated in RUN: that torque is invalid */
  /* torque-mode entry outcomes (docs/protocol.md, "The latest public client"): */
  JC_REASON_CONFIG_NACK = 60,        /* an actuator answered a configuration message with 0x3E
                                        (jc_runtime_fault_command names the message) */
  JC_REASON_CONFIG_TIMEOUT = 61,     /* 0x212 / 0x213 / 0x215 not acknowledged */
  JC_REASON_ACK_MISMATCH = 62,       /* a 0x3F whose echoed-command word names another command */
  JC_REASON_SWITCH_STAYED_POSITION = 63, /* 0x204 == 1 to 0x203(1): still in position mode */
  JC_REASON_SWITCH_UNKNOWN_REPLY = 64,   /* 0x204 with a value other than 0, 1, 257 */
  /* 70-74: reserved. 80-84: trust in the state estimate. 85-89: reply bookkeeping
   * (duplicates, stale repeats, one address answered twice). 90-94: the controlled
   * stop's own checks. 95-99: start-up watchdog feeding. */
  /* 85-89: reply bookkeeping (jaco/actuator.h, tagging rules 3 and 3b) */
  JC_REASON_ADDRESS_CONFLICT = 85,   /* differing copies of one reply type from one address in
                                        several windows in a row: two sources answer with that
                                        address (the joint named is the doubled address) */
  JC_REASON_ADDRESS_CONFLICT_SILENT = 86, /* logged right after ADDRESS_CONFLICT: a joint whose
                                        replies were missing in those same windows (the likely
                                        actuator answering with the doubled address) */
  JC_REASON_STALE_REPLY = 87,        /* max_consecutive_misses reply sets in a row missing because
                                        their motion reply repeated byte-identically */
  /* 90-94: the controlled stop's own checks (on the trusted state, every cycle of the stop;
   * the stop then holds that joint and switches to position mode at once): */
  JC_REASON_STOP_OVERRUN = 90,       /* a joint beyond qd0^2 / (2 stop_brake_decel) + 2 deg from
                                        where the stop began */
  JC_REASON_STOP_VELOCITY = 91,      /* |qd| above the velocity limit (or above |qd0|) in the stop */
  JC_REASON_STOP_POSITION_LIMIT = 92, /* the stop moved a joint further past its soft limit */
  JC_REASON_STOP_UNTRUSTED = 93,     /* a joint answered readings not trusted for
                                        max_consecutive_misses cycles while the stop brakes or
                                        ramps (held on g(q), unbraked) */
  /* 75-79: the read-only bus monitor (jc_runtime_monitor) */
  JC_REASON_MONITOR_REFUSED = 75,    /* the monitor's allow-list guard refused a request: nothing
                                        of it was sent (a bug above the guard) */
  /* 80-84: trust in the state estimate (runtime_trust.c); each names the joint */
  JC_REASON_POSITION_JUMP = 80,      /* position change not explained by the velocity words x
                                        period, and not re-trusted within trust.reject_cycles */
  JC_REASON_VELOCITY_MISMATCH = 81,  /* velocity word changed faster than the acceleration bound
                                        allows, and not re-trusted within trust.reject_cycles */
  JC_REASON_POSITION_DRIFT = 82,     /* residual accumulated over the window: a slow creep */
  JC_REASON_TORQUE_MISMATCH = 83     /* torque mode: torque word outside the band between the
                                        command and its slowest follower, trust.torque_cycles
                                        samples in a row */,
  JC_REASON_POSITION_FROZEN = 84,    /* RUN, joint trajectory: the position word did not change
                                        by a single count while the joint's reference moved
                                        trust.frozen_ref_move_deg: an encoder that reads "at
                                        rest" while the joint moves, or a blocked joint */
  /* The operator bus (jaco/operator.h, docs/can-profile.md): why the operator withdrew the
   * permit. Each starts the controlled stop (a transition reason, not a latched fault). */
  JC_REASON_OP_ENABLE_RELEASED = 100, /* the enabling device was released */
  JC_REASON_OP_PANIC = 101,          /* the enabling device was pressed through (panic) */
  JC_REASON_OP_ESTOP = 102,          /* the pendant's e-stop reads pressed (latches) */
  JC_REASON_OP_HEARTBEAT_TIMEOUT = 103, /* no pendant heartbeat within operator.heartbeat_timeout */
  JC_REASON_OP_SAFETY_TIMEOUT = 104, /* no pendant safety frame within operator.safety_timeout */
  JC_REASON_OP_COUNTER = 105,        /* a pendant frame's counter repeated or skipped */
  JC_REASON_OP_CRC = 106,            /* a pendant frame's CRC-8 did not match */
  JC_REASON_OP_BUS_OFF = 107,        /* the controller's CAN controller went bus-off */
  JC_REASON_OP_FRAME = 108,          /* a pendant frame of the wrong length or an invalid value */
  JC_REASON_OP_PENDANT_STATE = 109,  /* the pendant's heartbeat is not OPERATIONAL (it rebooted) */
  JC_REASON_OP_REARMED = 110,        /* released, then enabled: SAFE -> INIT, a new start-up */
  JC_REASON_OP_NOT_ENABLED = 111     /* operator.require_enable: the start-up was not enabled
                                        within operator.enable_timeout */
} jc_reason;

const char *jc_state_name(jc_state s);   /* "RUNNING"...; "?" for unknown values */
const char *jc_reason_name(jc_reason r); /* "COMM_LOSS"...; "?" for unknown values */

/* ---------------------------------------------------------------- supervisor */

typedef struct jc_transition {
  uint64_t cycle;   /* runtime cycle counter when it happened */
  uint8_t from;     /* jc_state */
  uint8_t to;       /* jc_state */
  uint16_t reason;  /* jc_reason */
  uint8_t joint;    /* joint index 0..5 the reason refers to, 0xFF: none */
} jc_transition;

typedef struct jc_supervisor {
  jc_state state;
  jc_reason fault;          /* first latched fault, JC_REASON_NONE if none */
  uint8_t fault_joint;      /* joint of the first fault, 0xFF: none */
  uint32_t n_transitions;   /* total ever logged (absolute index of the next) */
  jc_transition log[JC_TRANSITION_LOG_LEN];
  uint32_t rejected_transitions; /* illegal transition requests (programming errors) */
} jc_supervisor;

void jc_supervisor_init(jc_supervisor *sv);

/* Moves to `to` if the transition is legal (table in safety_supervisor.c) and
 * logs it. Returns false (and counts it) if it is not. A transition to FAULT
 * latches the first fault reason; once in FAULT only FAULT -> FAULT (logged,
 * reason kept for the first) is accepted: a fault is never cleared. */
bool jc_supervisor_goto(jc_supervisor *sv, jc_state to, jc_reason reason,
                        uint8_t joint, uint64_t cycle);

/* Entry of absolute index idx (0 = first ever). False if idx is not logged yet
 * or already overwritten (ring of JC_TRANSITION_LOG_LEN). */
bool jc_supervisor_transition(const jc_supervisor *sv, uint32_t idx, jc_transition *out);

/* ---------------------------------------------------------------- limits */

/* Limits of the final check (DH frame). All magnitudes, all > 0. */
typedef struct jc_limits_cfg {
  double tau_max_Nm[JC_NJ];            /* |tau_cmd| bound; <= peak 30.5 (1-3) / 6.8 (4-6) */
  double tau_rate_Nm_per_cycle[JC_NJ]; /* |tau_cmd[k] - tau_cmd[k-1]| bound */
  double qd_max_rad_s[JC_NJ];          /* |qd| above -> fault (no-load 73 / 122 deg/s) */
  double q_min_rad[JC_NJ];             /* soft position limits, DH angles */
  double q_max_rad[JC_NJ];
  double track_err_max_rad[JC_NJ];     /* |q_ref - q| above -> fault (joint trajectories) */
  /* Task tracking (task-space trajectories, see jc_task_track): the flange pose,
   * not the joint path, is what those laws track. A wrist joint may end a full
   * turn away from the IK joint path with the pose on the reference. */
  double track_pos_err_max_m;          /* |x_ref - x| above -> fault, base frame */
  double track_rot_err_max_rad;        /* angle of R_ref^T R above -> fault */
} jc_limits_cfg;

/* Peak torques and no-load speeds are the arm's (jaco/arm.h, Appendix F). Configured
 * limits may only be lower. */

/* Defaults: peak torques, 0.5 Nm/cycle (250 Nm/s), the no-load speeds, soft
 * position limits at the actuators' software range, +-27.7 turns (+-174 rad), joint
 * tracking 0.35 rad, task tracking 0.05 m and 0.35 rad. */
void jc_limits_default(jc_limits_cfg *cfg);

/* Rejects NaN/inf/non-positive values, torques above the peaks and empty
 * position ranges. Returns 0 when valid, else the first bad group:
 * 1 tau_max, 2 tau_rate, 3 qd_max, 4 q_min/q_max, 5 track_err_max,
 * 6 track_pos_err_max, 7 track_rot_err_max. */
int jc_limits_validate(const jc_limits_cfg *cfg);

/* Bit j set when joint j's q_rad[j] (DH rad) is outside its soft position limits: the one
 * range test behind POSITION_LIMIT (jc_limits_apply), the start-up's POSE_LIMIT and the
 * monitor's report. A NaN is not outside (finiteness is checked on its own). */
uint8_t jc_limits_position_outside(const jc_limits_cfg *cfg, const double q_rad[JC_NJ]);

/* Bits of jc_limit_out.flags. */
enum {
  JC_LIM_TAU_NONFINITE = 1u << 0,  /* upstream tau NaN/inf: replaced by tau_prev */
  JC_LIM_TAU_CLAMPED = 1u << 1,    /* magnitude clamped */
  JC_LIM_RATE_CLAMPED = 1u << 2,   /* rate clamped */
  JC_LIM_STATE_NONFINITE = 1u << 3,/* q, qd, q_ref or the task error NaN/inf -> fault */
  JC_LIM_VELOCITY = 1u << 4,       /* -> fault */
  JC_LIM_POSITION = 1u << 5,       /* -> fault */
  JC_LIM_TRACKING = 1u << 6,       /* joint tracking -> fault */
  JC_LIM_TASK_TRACKING = 1u << 7   /* flange pose tracking -> fault */
};

/* Task tracking input of the final check: the flange pose error of this cycle,
 * computed by the caller from FK(q) and the task reference (the safety module
 * has no model). Non-finite values fault (NONFINITE). */
typedef struct jc_task_track {
  double pos_err_m[3];  /* x_ref - x(q), flange origin, base frame */
  double rot_err_rad;   /* rotation angle of R_ref^T R(q), in [0, pi] */
} jc_task_track;

typedef struct jc_limit_out {
  double tau_cmd_Nm[JC_NJ]; /* always finite and within the torque and rate limits */
  uint32_t flags;           /* JC_LIM_* of all joints */
  jc_reason fault;          /* JC_REASON_NONE or the fault the check demands */
  uint8_t fault_joint;      /* 0xFF if none */
} jc_limit_out;

/* The final check. tau_prev_Nm is what was last sent (it must itself be within
 * the limits: the caller starts from a clamped gravity torque). q_ref_rad may be
 * NULL (no joint tracking check: start-up and stop phases, task trajectories).
 * check_state=false skips the velocity/position/tracking faults (stop ramp:
 * torques still clamped).
 * Order: non-finite -> tau_prev, clamp magnitude, clamp rate, clamp magnitude. */
void jc_limits_apply(const jc_limits_cfg *cfg, const double tau_in_Nm[JC_NJ],
                     const double tau_prev_Nm[JC_NJ], const double q_rad[JC_NJ],
                     const double qd_rad_s[JC_NJ], const double *q_ref_rad,
                     bool check_state, jc_limit_out *out);

/* The same check with the task tracking input: task may be NULL (then it is
 * jc_limits_apply exactly). With check_state, |task->pos_err_m| above
 * track_pos_err_max_m or task->rot_err_rad above track_rot_err_max_rad is
 * TASK_TRACKING_LIMIT (fault_joint 0xFF). Task trajectories pass q_ref_rad =
 * NULL and their pose error here: joint and task checks may also run together. */
void jc_limits_apply_task(const jc_limits_cfg *cfg, const double tau_in_Nm[JC_NJ],
                          const double tau_prev_Nm[JC_NJ], const double q_rad[JC_NJ],
                          const double qd_rad_s[JC_NJ], const double *q_ref_rad,
                          const jc_task_track *task, bool check_state, jc_limit_out *out);

/* ---------------------------------------------------------------- telemetry + recorder */

/* One cycle as the port publishes it and the flight recorder keeps it. */
typedef struct jc_cycle_record {
  uint64_t cycle;               /* runtime cycle counter (start-up cycles included) */
  int64_t t_ns;                 /* clock at the start of the cycle (port's time base) */
  int64_t period_ns;            /* t_ns minus the previous cycle's t_ns (0 first) */
  int64_t compute_ns;           /* from replies collected to commands written */
  double q_rad[JC_NJ];          /* measured, DH */
  double qd_rad_s[JC_NJ];       /* estimated (0x15 or eq 3.15-3.16) */
  double tau_meas_Nm[JC_NJ];    /* measured torque, DH sign */
  double q_ref_rad[JC_NJ];      /* trajectory reference (measured q outside RUNNING) */
  double qd_ref_rad_s[JC_NJ];
  double tau_cmd_Nm[JC_NJ];     /* what was encoded, DH sign, after jc_limits_apply */
  double tau_ctrl_Nm[JC_NJ];    /* what upstream asked for, before the limits */
  /* Flange pose tracking error of a task trajectory (what the task tracking limit
   * checked this cycle): x_ref - x(q) in the base frame, and the rotation angle of
   * R_ref^T R(q) in [0, pi]. Meaningful only with task_valid; all 0 otherwise
   * (joint trajectories, start-up, the stop). */
  double task_pos_err_m[3];
  double task_rot_err_rad;
  /* Each joint's last temperature from a 0x16 (degC, Kinova's 0.01 scale) and the cycle
   * it arrived in; cycle 0: none received yet (not available: the bare 0x200 plan asks
   * for no 0x16), the temperature is then meaningless. */
  float temperature_degC[JC_NJ];
  uint64_t temperature_cycle[JC_NJ];
  uint8_t state;                /* jc_state after the cycle */
  uint8_t fault;                /* jc_reason latched, 0 none */
  uint8_t replied_mask;         /* bit j: joint j's full reply set arrived this cycle */
  uint8_t stale_mask;           /* bit j: joint j reused its last command */
  uint8_t task_valid;           /* 1: task_pos_err_m / task_rot_err_rad hold this cycle's error */
  uint32_t limit_flags;         /* JC_LIM_* */
  uint32_t missing_total;       /* bus counters summed over the joints (cumulative) */
  uint32_t late_total;
  uint32_t corrupt_total;
  uint32_t error_total;
  uint32_t duplicate_total;     /* reply bookkeeping (jaco/actuator.h rule 3, 3b), cumulative: */
  uint32_t conflict_total;      /* identical second copies, windows with differing copies, */
  uint32_t stale_total;         /* stale repeats */
  /* The operator bus (jaco/operator.h; all 0 without one), as the port set it before this
   * step or cycle (jc_runtime_set_operator). */
  uint8_t op_state;             /* jc_op_state */
  uint8_t op_flags;             /* JC_OP_CTRL_* */
  uint16_t op_reason;           /* jc_reason of the operator's last stop, 0 none */
  /* Teleoperation (trajectory "teleop"; all 0 otherwise): the mode (jc_tp_mode), the
   * step's JC_TP_F_* flags, and the task reference of this cycle (flange, base frame:
   * position, unit quaternion w x y z, twist). Floats: the record is also an MCU's. */
  uint8_t tp_active;            /* 1: the fields below hold this cycle's teleop reference */
  uint8_t tp_mode;
  uint16_t tp_flags;            /* JC_TP_F_* */
  float tp_x_m[3];
  float tp_quat[4];
  float tp_v_m_s[3];
  float tp_w_rad_s[3];
  /* The fingers (cfg.fingers; all 0 otherwise): last reported and last commanded
   * positions (actuator degrees), bit k of finger_mask: finger k answered this cycle,
   * bit 4 + k: finger k lost. */
  uint8_t finger_mask;
  float finger_pos_deg[3];
  float finger_cmd_deg[3];
} jc_cycle_record;

typedef struct jc_recorder {
  jc_cycle_record ring[JC_RECORDER_LEN];
  uint64_t n_pushed;            /* total ever pushed */
} jc_recorder;

void jc_recorder_init(jc_recorder *r);
void jc_recorder_push(jc_recorder *r, const jc_cycle_record *rec);
/* Records held now (<= JC_RECORDER_LEN). */
size_t jc_recorder_count(const jc_recorder *r);
/* i = 0 is the oldest held record, count-1 the newest; NULL if out of range. */
const jc_cycle_record *jc_recorder_at(const jc_recorder *r, size_t i);

#ifdef __cplusplus
}
#endif
#endif /* JACO_SAFETY_H */
