/* Shared by the task-space controllers and trajectories (not installed).
 *
 * Frames: base = DH frame 0, flange = DH frame 6 (the thesis's end effector:
 * FK(HOME) matches X_0 of eq 5.2 to 2 mm). Matrices row-major like the model. */
#ifndef JACO_CONTROL_TASK_INTERNAL_H
#define JACO_CONTROL_TASK_INTERNAL_H

#include "control_internal.h"

extern const jc_controller_ops jc_ctrl_ops_jt_pid;
extern const jc_controller_ops jc_ctrl_ops_nullspace_pinv;
extern const jc_controller_ops jc_ctrl_ops_nullspace_dyn;
extern const jc_controller_ops jc_ctrl_ops_posture_ref;
extern const jc_trajectory_ops jc_traj_ops_task_cubic;
extern const jc_trajectory_ops jc_traj_ops_task_quintic;
extern const jc_trajectory_ops jc_traj_ops_quintic;

#define JC_T_AA_THRESHOLD_RAD 0.03 /* the thesis's angle-axis threshold (section 4.1.2) */

/* Measured flange state: pose, base-frame Jacobian, twist (base frame). */
typedef struct jc_task_meas {
  double p_m[3];
  double R[9];
  double J[36];          /* rows vx vy vz wx wy wz, angular rows in the base frame */
  double v_m_s[3];
  double w_rad_s[3];
} jc_task_meas;
void jc_task_measure(const jc_ctrl_model *m, const double q[JC_NJ], const double qd[JC_NJ],
                     jc_task_meas *out);

/* Desired flange state from ref (task_valid) or from FK(q_d), J(q_d) qd_d,
 * J qdd_d + Jdot qd_d. */
typedef struct jc_task_des {
  double p_m[3], R[9], v_m_s[3], w_rad_s[3], a_m_s2[3], wd_rad_s2[3];
} jc_task_des;
void jc_task_desired(const jc_ctrl_model *m, const jc_reference *ref, jc_task_des *out);

/* Orientation error of R_d against R_c in the flange frame: angle-axis eq 4.5-4.7
 * (with the model's 0.03 rad thresholds) or the unit-quaternion error, per
 * g->orient_quat. Updates the orientation integral (eq 4.8 for angle-axis, plain
 * rectangle rule for the quaternion) and the counters in st. */
void jc_task_orient_error(const jc_ctrl_model *m, const jc_ctrl_gains *g, const double R_c[9],
                          const double R_d[9], jc_ctrl_task_state *st, double e_rad[3]);
/* Position integral (rectangle rule) with its clamp. */
void jc_task_pos_integral(const jc_ctrl_gains *g, const double e_m[3], jc_ctrl_task_state *st);

/* Damped generalized inverse of a 3x6 A (eq 4.11): X = W^-1 A^T (A W^-1 A^T + l^2 I)^-1
 * (6x3), W^-1 = Winv (6x6) or identity when NULL. Damping per g->dls_mu0/lambda_rel
 * (see jaco/control.h). Returns the conditioning measure mu in [0, 1]; *damped says
 * whether damping was applied. False return in *ok only if A is zero/non-finite. */
double jc_task_dls_pinv(const double A[18], const double *Winv, const jc_ctrl_gains *g,
                        double X[18], bool *damped, bool *ok);

/* Inverse of a 6x6 symmetric positive-definite matrix by Cholesky; false if not SPD. */
bool jc_task_spd_inverse6(const double A[36], double Ainv[36]);
/* Solve (A + l2 I) x = b for a 6x6 symmetric PSD A; false if not SPD. */
bool jc_task_spd_solve6(const double A[36], double l2, const double b[6], double x[6]);
/* Damped least squares through a 6x6 Jacobian J (row-major):
   dq = J^T (J J^T + l2 I)^-1 x; false (dq untouched) if not solvable. */
bool jc_task_dls_solve6(const double J[36], double l2, const double x[6], double dq[6]);

/* The model-based bias every task law adds: g(q), plus C(q,qd) qd with
 * g->coriolis, plus the friction feed-forward with g->friction_ff, minus the joint
 * speed governor's damping (jt_qd_soft_rad_s, jt_kd_soft_Nms_rad). */
void jc_task_bias(const jc_ctrl_model *m, const jc_ctrl_gains *g, const double q[JC_NJ],
                  const double qd[JC_NJ], double tau_Nm[JC_NJ]);

/* Saturates |v| (3-vector) to vmax (vmax <= 0: no limit); true if it did. */
bool jc_task_sat3(double v[3], double vmax);

/* Validation shared by the task controllers: finite, non-negative, sane options. */
jc_ctrl_status jc_task_check_gains(const jc_ctrl_gains *g);
/* Common reset: integrals and counters zeroed. */
void jc_task_reset(jc_controller *c, const jc_joint_state *s);
/* Common input checks of step(). */
jc_ctrl_status jc_task_check_inputs(const jc_ctrl_model *m, const jc_joint_state *s,
                                    const jc_reference *ref);

/* The PID wrench of Fig 4.1 / Table 5.2 shared by jt_pid and nullspace_*:
 * f_c = Kp,l e_p + Ki,l I_p + Kd,l (v_d - v)               (base frame, N)
 * mu  = Kp,o e_o + Ki,o I_o + Kd,o R_c^T (w_d - w)         (flange frame, Nm)
 * each saturated by norm; mu_base = R_c mu. Fills meas (measured state). */
void jc_task_pid_wrench(jc_controller *c, const jc_ctrl_model *m, const jc_joint_state *s,
                        const jc_reference *ref, jc_task_meas *meas, double f_N[3],
                        double mu_base_Nm[3]);

/* Small dense helpers (row-major). */
void jc_t_mat_vec(const double *A, unsigned rows, unsigned cols, const double *x, double *y);
void jc_t_matT_vec(const double *A, unsigned rows, unsigned cols, const double *x, double *y);
void jc_t_R_vec(const double R[9], const double x[3], double y[3]);
void jc_t_RT_vec(const double R[9], const double x[3], double y[3]);

#endif
