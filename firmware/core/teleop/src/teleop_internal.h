/* Teleoperation: what the module's files share (not part of jaco/teleop.h). */
#ifndef JACO_TELEOP_INTERNAL_H
#define JACO_TELEOP_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "jaco/teleop.h"

/* More presses of one button than this between two cycles (2 ms) is no hand at work:
 * the counter belongs to a new device (or went backwards), so it only sets a baseline. */
#define JC_TP_PRESS_CAP 8u

/* One device value s through the dead band and eq 6.1 to +-out_max (sign kept); sets
 * JC_TP_F_DEADBAND / JC_TP_F_SATURATED in *flags. */
double jc_tp_axis_scale(const jc_tp_cfg *c, double s, double out_max, uint32_t *flags);
/* True if the sample may drive the arm: connected and no older (or newer) than the
 * maximum age. */
bool jc_tp_input_fresh(const jc_tp_cfg *c, const jc_tp_input *in, int64_t now_ns);
/* The FSM on the presses counted since the last sample (baseline rules in teleop_fsm.c). */
void jc_tp_apply_presses(jc_tp *tp, const jc_tp_input *in);

/* Unit quaternions, w x y z (teleop_quat.c). */
void jc_tp_quat_mul(const double a[4], const double b[4], double out[4]);
void jc_tp_quat_normalize(double q[4]);
/* q <- exp(w dt / 2) (x) q: a rotation by w dt about the base-frame axis w. */
void jc_tp_quat_integrate(double q[4], const double w_rad_s[3], double dt_s);
void jc_tp_quat_to_R(const double q[4], double R[9]);
void jc_tp_quat_from_R(const double R[9], double q[4]);
/* Base-frame error of the rotation q_c toward q_d: 2 sign(w) vec(q_d (x) q_c^*). */
void jc_tp_quat_error(const double q_d[4], const double q_c[4], double e[3]);

/* The reference's motion of one cycle (teleop_ref.c): cmd = masked twist. */
void jc_tp_ref_advance(jc_tp *tp, const jc_ctrl_model *m, const double cmd[6], double dt_s);
/* The fingers' references of one cycle (teleop_fingers.c). */
void jc_tp_fingers_advance(jc_tp *tp, double dt_s);

#endif
