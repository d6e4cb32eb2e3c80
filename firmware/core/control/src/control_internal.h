/* Shared between the control sources (not installed). */
#ifndef JACO_CONTROL_INTERNAL_H
#define JACO_CONTROL_INTERNAL_H

#include <stdint.h>
#include <string.h>

#include "jaco/control.h"
#include "jaco/core_math.h"

extern const jc_controller_ops jc_ctrl_ops_ct_joint_pd;
extern const jc_controller_ops jc_ctrl_ops_hold;
extern const jc_trajectory_ops jc_traj_ops_hold;
extern const jc_trajectory_ops jc_traj_ops_sinusoid;

/* Coulomb + viscous friction feed-forward on the velocity qd (adds to tau): the joint and
 * the task-space laws share it (jaco/control.h, fric_*). */
void jc_ctrl_friction_ff(const jc_ctrl_gains *g, const double qd[JC_NJ], double tau_Nm[JC_NJ]);

#endif
