/* Teleoperation (thesis chapter 6): a 6-axis input device (a 3Dconnexion space mouse
 * through spacenavd, or the CAN pendant's axes) becomes a task-space reference that the
 * computed-torque task controllers track (prefix jc_tp_).
 *
 * Freestanding C11, no allocation, no globals. One jc_tp per runtime; the runtime calls
 * jc_tp_start at the switch to RUN and jc_tp_step once per cycle (docs/teleop.md).
 *
 * Per cycle:
 *  1. Staleness: a sample older than cfg.input_max_age_ns (or not connected) reads as
 *     all axes zero (buttons are counted presses, never lost or repeated).
 *  2. The FSM of Fig 6.4 on the button presses since the last cycle (jc_tp_fsm):
 *     button 2 cycles FREE -> TRANSLATION -> ROTATION -> FREE; button 1 enters FINGERS
 *     (from any motion mode) and button 1 or 2 in FINGERS returns to the mode before.
 *  3. Eq 6.1 + eq 6.2 (jc_tp_scale): the dead band, then v_i = S_i v_Rm / S_m and
 *     mu_i = S_i mu_Rm / S_m, with the reference axes taken from the device axes by the
 *     remap of eq 6.2 (cfg.map, cfg.sign). The mode masks it: TRANSLATION keeps v,
 *     ROTATION keeps mu, FINGERS keeps neither (the arm is held) and drives the hand.
 *     A deflection of several axes at once is held to |v| <= v_Rm, |mu| <= mu_Rm (the
 *     norms: eq 6.1 alone would give sqrt(3) v_Rm on a diagonal).
 *  4. The commanded twist is reached under the acceleration limits (the reference's
 *     velocity moves toward it by at most a_max dt, alpha_max dt per cycle).
 *  5. Workspace box (base frame) and joint-limit margins: the reference may not cross
 *     them. Toward a face the target speed is held to what still stops on it at
 *     a_max / sqrt(3) per axis (so it brakes within step 4's limit); a step that would
 *     still leave the box ends on the face (the velocity is that step's, 0 from then on
 *     toward the face). The joint reference q_ref follows the pose reference
 *     by resolved rate (damped least squares of the twist plus a pull toward the pose
 *     reference), and when a joint would enter its margin the whole twist is scaled
 *     down (to zero at the margin) so the pose reference stays what the joints can do.
 *     The joint reference's speed is capped the same way (joint_speed_frac of each joint's
 *     speed limit): the target twist is scaled down, direction kept, before the
 *     acceleration limit; a backstop after it scales the twist (and then may step it)
 *     only where the pose changes the Jacobian faster than the target's margin covers.
 *     Where the joints cannot follow (near a singular pose) and FK(q_ref) falls more
 *     than 2 mm / 1 deg behind the pose reference, the part of the target twist that
 *     widens the gap fades out (gone at twice that; flag LAG).
 *  6. Integration: p += v dt; orientation on SO(3) as a unit quaternion,
 *     q <- exp(w dt / 2) * q (w in the base frame), renormalised.
 *  7. ref: task_valid, x_m, R_base_ee (of the quaternion), v, w, a, wd; q/qd/qdd = the
 *     joint reference, so the supervisor's checks see a consistent joint reference.
 *  8. Fingers (mode FINGERS): finger velocity = S_finger v_f_max / S_m (eq 6.1's rule),
 *     integrated into each finger's reference and clamped to [finger_min, finger_max].
 */
#ifndef JACO_TELEOP_H
#define JACO_TELEOP_H

#include <stdbool.h>
#include <stdint.h>

#include "jaco/arm.h"
#include "jaco/control.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JC_TP_NAXES 6u   /* device axes in libspnav's order: x y z rx ry rz */
#define JC_TP_NFINGERS 3u
#define JC_TP_NBUTTONS 2u /* button 1 (index 0) and button 2 (index 1) of Fig 6.4 */

typedef enum jc_tp_mode {
  JC_TP_MODE_FREE = 0,        /* all six axes */
  JC_TP_MODE_TRANSLATION = 1, /* translation only */
  JC_TP_MODE_ROTATION = 2,    /* rotation only */
  JC_TP_MODE_FINGERS = 3      /* arm held, twisting opens / closes the hand */
} jc_tp_mode;
const char *jc_tp_mode_name(jc_tp_mode m);

/* One input sample as the port's reader left it (a lock-free slot; the cycle copies it). */
typedef struct jc_tp_input {
  int32_t axis[JC_TP_NAXES];          /* raw device axes, +-input_range nominal */
  uint32_t presses[JC_TP_NBUTTONS];   /* presses counted since the device connected
                                         (monotonic, wraps): the FSM acts on the increase.
                                         Index k is Fig 6.4's button k + 1: the reader
                                         counts device button cfg.button_fingers into [0]
                                         and cfg.button_mode into [1]. An increase above 8
                                         in one cycle (or a decrease) is a new device: it
                                         only sets the baseline */
  uint32_t buttons;                   /* bit b: button b held now (for logs) */
  int64_t t_ns;                       /* port clock of the latest event */
  bool connected;                     /* a device / daemon is there */
} jc_tp_input;

/* Flags of the last step (jc_tp.flags). */
#define JC_TP_F_STALE 0x01u       /* the sample was too old (or disconnected): axes read 0 */
#define JC_TP_F_DEADBAND 0x02u    /* at least one deflected axis (not 0) was inside the dead band */
#define JC_TP_F_ACCEL 0x04u       /* the acceleration limit shaped the velocity */
#define JC_TP_F_BOX 0x08u         /* the workspace box braked or clamped the position */
#define JC_TP_F_MARGIN 0x10u      /* a joint-limit margin scaled the twist down */
#define JC_TP_F_SATURATED 0x20u   /* an axis beyond input_range was clamped to it */
#define JC_TP_F_FINGER_LIMIT 0x40u /* a finger reference sits at its range's end */
#define JC_TP_F_LAG 0x80u         /* the joint reference lagged the pose reference (a singular
                                     pose): the twist that would widen the gap was removed */
#define JC_TP_F_JOINT_SPEED 0x100u /* a joint reference speed cap scaled the twist down */

typedef struct jc_tp_cfg {
  /* eq 6.1 */
  double input_range;            /* S_m: 350 (the SpaceNavigator's and the pendant's range) */
  double v_max_m_s;              /* v_Rm: 0.2 m/s (Kinova's suggested maximum) */
  double w_max_rad_s;            /* mu_Rm: 1 rad/s */
  /* eq 6.2: reference axis i (vx vy vz wx wy wz) = sign[i] * device axis map[i].
   * Default map {0, 2, 1, 3, 5, 4}, signs +1 (eq 6.2 literally). */
  uint8_t map[JC_TP_NAXES];
  int8_t sign[JC_TP_NAXES];
  double dead_band;              /* |S_i| <= dead_band * S_m reads 0; above it the axis is
                                    rescaled so the output starts at 0 (no step): 0.05 */
  /* Acceleration limits of the reference (norm of the 3-vector change per cycle). */
  double a_max_m_s2;             /* 0.25 m/s^2 (teleop_cfg.c says why) */
  double alpha_max_rad_s2;       /* 1 rad/s^2 */
  /* Workspace box of the flange origin, base frame (m). */
  double box_min_m[3];
  double box_max_m[3];
  /* The joint reference stays this far inside the soft position limits (rad). */
  double joint_margin_rad;
  /* The joint reference's speed stays within this fraction of each joint's speed limit
   * (jc_tp_set_joint_speed_limits; the no-load speeds until then): 0.5. At HOME a
   * full-deflection rotation asks joints 4 and 6 for ~166 deg/s against their 122 deg/s,
   * which the supervisor's VELOCITY_LIMIT would stop; the twist is scaled down instead,
   * direction kept, so the flange moves slower there rather than the arm stopping. */
  double joint_speed_frac;
  double clik_gain_1_s;          /* pull of the joint reference toward the pose reference */
  double dls_lambda;             /* damping of the resolved-rate inverse (m) */
  int64_t input_max_age_ns;      /* older samples read as zero (see docs/teleop.md) */
  /* Fingers. */
  uint8_t finger_axis;           /* device axis that drives the hand in FINGERS (4 = ry, the
                                    twist of Fig 6.1b) */
  int8_t finger_sign;            /* +1: positive twist closes */
  double finger_v_max_deg_s;     /* finger speed at full deflection (actuator deg/s) */
  double finger_min_deg;         /* finger range (actuator degrees; open .. closed) */
  double finger_max_deg;
  /* Buttons: which device button is Fig 6.4's button 1 and button 2 (libspnav bnum). */
  uint8_t button_fingers;        /* 0 */
  uint8_t button_mode;           /* 1 */
  jc_tp_mode start_mode;         /* FREE */
} jc_tp_cfg;

void jc_tp_cfg_default(jc_tp_cfg *c);
/* JC_CTRL_OK, or JC_CTRL_ERR_PARAMS naming nothing (the port's config names the key). */
jc_ctrl_status jc_tp_cfg_check(const jc_tp_cfg *c);

typedef struct jc_tp {
  jc_tp_cfg cfg;
  double q_min_rad[JC_NJ], q_max_rad[JC_NJ]; /* soft limits (DH), from jc_tp_init */
  bool started;
  jc_tp_mode mode;
  jc_tp_mode mode_before_fingers;
  uint32_t presses_seen[JC_TP_NBUTTONS];
  bool presses_valid;            /* presses_seen holds a sample's counters */
  /* The reference. */
  double p_m[3];
  double quat[4];                /* w x y z, base <- flange */
  double v_m_s[3], w_rad_s[3];   /* reference twist (base frame) */
  double a_m_s2[3], wd_rad_s2[3];
  double q_ref_rad[JC_NJ], qd_ref_rad_s[JC_NJ], qdd_ref_rad_s2[JC_NJ];
  double twist_cmd[6];           /* eq 6.1/6.2 after the mode mask, before the limits */
  /* Fingers: per-finger reference; finger_known bit k: reference k was initialised. */
  double finger_ref_deg[JC_TP_NFINGERS];
  uint8_t finger_known;
  double finger_v_deg_s;
  /* Last step and counters. */
  uint32_t flags;
  uint32_t n_steps, n_stale, n_box, n_margin, n_transitions;
  uint32_t n_lag;                /* steps with JC_TP_F_LAG */
  uint32_t n_joint_speed;        /* steps with JC_TP_F_JOINT_SPEED */
  double qd_cap_rad_s[JC_NJ];    /* joint_speed_frac x the joints' speed limits */
} jc_tp;

/* Copies cfg and the soft limits (DH rad, min < max). ERR_PARAMS if cfg is bad. */
jc_ctrl_status jc_tp_init(jc_tp *tp, const jc_tp_cfg *cfg, const double q_min_rad[JC_NJ],
                          const double q_max_rad[JC_NJ]);
/* The joints' speed limits (rad/s, > 0; e.g. the supervisor's qd_max): the joint reference
 * keeps within joint_speed_frac of them. ERR_PARAMS (nothing changed) if one is not. */
jc_ctrl_status jc_tp_set_joint_speed_limits(jc_tp *tp, const double qd_max_rad_s[JC_NJ]);
/* At the switch to RUN: reference = FK(q0) at rest, q_ref = q0, mode = start_mode, the
 * button counters of the next sample become the baseline (no stale press acts). */
void jc_tp_start(jc_tp *tp, const jc_ctrl_model *m, const double q0_rad[JC_NJ]);
/* A finger's measured position, the first time it is known: its reference starts there. */
void jc_tp_set_finger_measured(jc_tp *tp, unsigned finger, double pos_deg);

/* Eq 6.1 + 6.2 with the dead band (no mode mask): twist = (vx vy vz wx wy wz).
 * Returns JC_TP_F_DEADBAND / JC_TP_F_SATURATED bits. */
uint32_t jc_tp_scale(const jc_tp_cfg *c, const int32_t axis[JC_TP_NAXES], double twist[6]);
/* Fig 6.4: the mode after one press of button (0 = button 1, 1 = button 2);
 * *before is the mode FINGERS returns to (read and written). */
jc_tp_mode jc_tp_fsm(jc_tp_mode mode, jc_tp_mode *before, unsigned button);

/* One cycle: in (NULL = nothing connected), now_ns the port clock, dt_s the period.
 * Writes the whole reference into ref. */
void jc_tp_step(jc_tp *tp, const jc_ctrl_model *m, const jc_tp_input *in, int64_t now_ns,
                double dt_s, jc_reference *ref);

#ifdef __cplusplus
}
#endif
#endif /* JACO_TELEOP_H */
