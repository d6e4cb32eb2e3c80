/* Control laws and trajectories behind small interfaces chosen by name (prefix jc_).
 *
 * Freestanding C11, no allocation, no globals (the registries are const tables).
 * Joint quantities in the DH frame of the model: rad, rad/s, rad/s^2, Nm.
 *
 * Controllers: jc_controller_find("ct_joint_pd") returns a const ops table;
 * the caller owns a jc_controller (ops + gains + state union) and calls
 * jc_controller_init/reset/step. A new controller adds its state to
 * jc_ctrl_state, its gains to jc_ctrl_gains and one row to the registry.
 *   ct_joint_pd  joint-space computed torque, eq 4.17-4.18:
 *                tau = M(q) (qdd_d + Kp (q_d - q) + Kd (qd_d - qd)) + C(q,qd) qd + g(q)
 *                (eq 4.18 writes w = Kp (q_d - q) - Kd qd, i.e. a set-point law; with a
 *                moving reference we add the feed-forward qdd_d and damp the velocity
 *                error; with qd_d = qdd_d = 0 it is exactly eq 4.18). Gains Table 5.3.
 *   hold         the same law with the reference frozen at the pose of reset().
 *   ---- task-space controllers (docs/controllers.md) ----
 *   jt_pid          Jacobian-transpose PID, Fig 4.1, eq 4.3-4.8, Table 5.2, + g(q) [+ C qd]
 *   nullspace_pinv  position primary, orientation in its null space, eq 4.10-4.13, W = I
 *   nullspace_dyn   the same with W = M(q) (+ armature), dynamically consistent, eq 4.11
 *   posture_ref     task PID -> joint-velocity reference (eq 4.20-4.22 reconstructed),
 *                   inner P loop eq 4.23, computed torque; Tables 5.4-5.5
 *   Options in jc_ctrl_gains: orient_quat, orient_aa_soft, coriolis, friction_ff; damped
 *   least squares near singularities; jc_gain_* designs critically damped gains.
 *
 * Trajectories: jc_trajectory_find("sinusoid") etc.; each evaluates q_d, qd_d,
 * qdd_d analytically at t (s since the trajectory started).
 *   hold      q_d = q0, qd_d = qdd_d = 0.
 *   sinusoid  eq 5.3 around the start pose q0 with a phase phi:
 *             q_d = q0 + A (sin(w t + phi) - sin(phi)),  w = 2 pi / T,
 *             qd_d = A w cos(w t + phi), qdd_d = -A w^2 sin(w t + phi).
 *             phi = 0 is eq 5.3 literally (starts at q0 with a velocity step of A w);
 *             the default phi = -pi/2 starts at rest at q0 (q_d = q0 + A (1 - cos w t)),
 *             swinging between q0 and q0 + 2A, with only an acceleration step A w^2
 *             (0.21 rad/s^2 for A = 20 deg, T = 8 s), which the computed-torque
 *             feed-forward absorbs. Per-joint A (sign = direction).
 *   task_cubic / task_quintic  eq 5.1-5.2 on [p; XYZ Euler eq 4.4] from FK(q0), with the
 *             IK of the path as joint reference; quintic: joint space q0 -> q_f.
 */
#ifndef JACO_CONTROL_H
#define JACO_CONTROL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/model.h"
#include "jaco/arm.h"

#ifdef __cplusplus
extern "C" {
#endif

#define JC_NAME_LEN 32 /* names incl. the terminating NUL */

/* Declared ahead: the gain designers below take the model workspace too. */
typedef struct jc_ctrl_model jc_ctrl_model;

typedef enum jc_ctrl_status {
  JC_CTRL_OK = 0,
  JC_CTRL_ERR_NULL,       /* a required pointer was NULL */
  JC_CTRL_ERR_UNKNOWN,    /* no controller / trajectory of that name */
  JC_CTRL_ERR_GAINS,      /* gains negative, NaN or inf */
  JC_CTRL_ERR_PARAMS,     /* trajectory parameters invalid */
  JC_CTRL_ERR_NONFINITE,  /* input state or output torque not finite */
  JC_CTRL_ERR_MODEL       /* the model refused (e.g. M not positive definite) */
} jc_ctrl_status;

const char *jc_ctrl_status_name(jc_ctrl_status s);

/* Joint state as the controller sees it (DH frame). */
typedef struct jc_joint_state {
  double q_rad[JC_NJ];
  double qd_rad_s[JC_NJ];
  double tau_meas_Nm[JC_NJ];
} jc_joint_state;

/* Reference of one cycle (DH frame). */
typedef struct jc_reference {
  double q_rad[JC_NJ];
  double qd_rad_s[JC_NJ];
  double qdd_rad_s2[JC_NJ];
  /* ---- task-space reference: flange pose in the base frame ----
   * Set by the task trajectories (task_valid = true), which also fill q/qd/qdd above
   * with the inverse kinematics of the path, so joint controllers and the tracking
   * limit see a consistent joint reference. With task_valid = false (joint
   * trajectories) the task controllers derive these from FK(q_d), J(q_d) qd_d. */
  bool task_valid;
  double x_m[3];               /* flange origin p_d, base frame */
  double R_base_ee[9];         /* flange orientation R_d, row-major */
  double euler_xyz_rad[3];     /* R_d as Kinova XYZ Euler angles (eq 4.4), for logs */
  double v_m_s[3];             /* linear velocity, base frame */
  double w_rad_s[3];           /* angular velocity, base frame */
  double a_m_s2[3];            /* linear acceleration, base frame */
  double wd_rad_s2[3];         /* angular acceleration, base frame */
} jc_reference;

/* Gains of every controller (one struct so the configuration file has one place). */
typedef struct jc_ctrl_gains {
  double kp_1_s2[JC_NJ]; /* ct_joint_pd Kp (1/s^2), Table 5.3 */
  double kd_1_s[JC_NJ];  /* ct_joint_pd Kd (1/s), Table 5.3 */
  /* ct_joint_pd/hold: reflected rotor inertia J_rotor G^2 per joint (kg m^2), added to
   * the model's M(q) diagonal (tau += J_a w). Not public for the JACO2; 0 by default.
   * hostsim assumes 0.128 (joints 1-3) / 0.0121 (4-6): without it the wrist, whose link
   * inertia is ~60x smaller, tracks an order of magnitude worse. */
  double armature_kgm2[JC_NJ];
  /* ---- task-space controllers (docs/controllers.md) ----
   * jt_pid, nullspace_pinv, nullspace_dyn: wrench PID, Table 5.2. Position axes are
   * base-frame axes, orientation axes are flange axes (the frame of eq 4.5). */
  double jt_kp_pos_N_m[3];        /* Kp,l = 400 */
  double jt_ki_pos_N_ms[3];       /* Ki,l = 150 */
  double jt_kd_pos_Ns_m[3];       /* Kd,l = 25 */
  double jt_kp_ori_Nm_rad[3];     /* Kp,o = 20 */
  double jt_ki_ori_Nm_rads[3];    /* Ki,o = 8 */
  double jt_kd_ori_Nms_rad[3];    /* Kd,o = 1.5 */
  double jt_f_max_N;              /* |f_c| saturation (norm, keeps direction); 0 = none */
  double jt_mu_max_Nm;            /* |mu_c| saturation; 0 = none */
  /* Joint speed governor of the wrench laws: tau_j -= kd (qd_j - clamp(qd_j, +-qd_soft)).
   * Zero below qd_soft; it damps what the task-space D term cannot see near a
   * singularity (J qd ~ 0 along the lost direction), e.g. the wrist spinning where
   * eq 5.2's path crosses q5 = -pi. kd = 0 turns it off. */
  double jt_qd_soft_rad_s[JC_NJ];   /* 80 % of the no-load speeds */
  double jt_kd_soft_Nms_rad[JC_NJ]; /* 2 (joints 1-3), 0.5 (4-6) */
  /* posture_ref (section 4.3): task PID -> velocity reference (Table 5.5),
   * inner joint-velocity P loop (Table 5.4, eq 4.23). */
  double pr_kp_pos_1_s[3];        /* 80 */
  double pr_ki_pos_1_s2[3];       /* 20 */
  double pr_kd_pos[3];            /* 5 (on the velocity error, dimensionless) */
  double pr_kp_ori_1_s[3];        /* 25 */
  double pr_ki_ori_1_s2[3];       /* 10 */
  double pr_kd_ori[3];            /* 3.5 */
  double pr_kv_1_s[JC_NJ];   /* 60.5 70.5 87.5 90 90 600 */
  double pr_qd_max_rad_s[JC_NJ]; /* clamp of the joint-velocity reference */
  /* Anti-windup: each integral component is clamped to +-these (all controllers). */
  double task_i_pos_max_m_s;      /* integral of the position error, m s */
  double task_i_ori_max_rad_s;    /* integral of the orientation error, rad s */
  /* Singularity handling of every generalized inverse (damped least squares):
   * mu = det(A) / (tr(A)/3)^3 of A = J_v W^-1 J_v^T (1 isotropic, 0 singular);
   * below dls_mu0 the damping lambda^2 = dls_lambda_rel^2 (1 - mu/mu0)^2 tr(A)/3. */
  double dls_mu0;
  double dls_lambda_rel;
  double period_s;                /* control period for the integrals (0.002 = 500 Hz) */
  /* Options. */
  bool orient_quat;               /* unit-quaternion error instead of angle-axis eq 4.5-4.7 */
  bool orient_aa_soft;            /* angle-axis dead band without the step: r = (theta - 0.03) nu
                                     above the threshold (default on; off = the thesis's
                                     literal r = theta nu, which steps 0 -> 0.03 rad there
                                     and makes the loop chatter on the bus) */
  bool coriolis;                  /* add C(q,qd) qd (task controllers; default on) */
  bool friction_ff;               /* add Coulomb + viscous feed-forward (default off) */
  /* ct_joint_pd/hold honour friction_ff too, on the reference velocity (no chatter at
   * rest). Against hostsim's default arm it brings the eq 5.3 sinusoid from a
   * TRACKING_LIMIT fault to 0.14-0.71 deg RMS (docs/firmware-core.md). */
  double fric_coulomb_Nm[JC_NJ];      /* Fc: tau += Fc qd / sqrt(qd^2 + eps^2) */
  double fric_viscous_Nms_rad[JC_NJ]; /* Fv: tau += Fv qd */
  double fric_eps_rad_s;          /* smoothing of sign(qd) (no chatter at rest) */
} jc_ctrl_gains;

/* Table 5.3: Kp = 32.5 40.5 55 65 70 850, Kd = 12.25 15.25 22.5 28.5 30.5 150.
 * Also the task-space defaults (jc_ctrl_gains_default_task). */
void jc_ctrl_gains_default(jc_ctrl_gains *g);
/* ---- task-space controllers ---- */
/* Tables 5.2, 5.4, 5.5 and the option defaults; leaves kp_1_s2/kd_1_s alone. */
void jc_ctrl_gains_default_task(jc_ctrl_gains *g);



/* Per-controller state (a union: the storage is fixed whatever is chosen). */
typedef struct jc_ctrl_hold_state {
  double q_hold_rad[JC_NJ];
} jc_ctrl_hold_state;
/* ---- task-space controllers ---- */
typedef struct jc_ctrl_task_state {
  double i_pos_m_s[3];       /* integral of the position error, base frame */
  double i_ori_rad_s[3];     /* integral of the orientation error (eq 4.8), flange frame */
  double pos_err_m[3];       /* last errors (for logs and tests) */
  double ori_err_rad[3];
  double dls_mu;             /* last conditioning measure of the primary inverse */
  double qd_ref_rad_s[JC_NJ]; /* posture_ref: last joint-velocity reference */
  uint32_t n_steps;
  uint32_t n_dls_active;     /* cycles with damping > 0 (near a singularity) */
  uint32_t n_orient_singular;/* angle-axis near pi (threshold of eq 4.6 used) */
  uint32_t n_saturated;      /* wrench or velocity reference saturated */
  uint32_t n_windup;         /* integral clamped */
} jc_ctrl_task_state;
typedef union jc_ctrl_state {
  jc_ctrl_hold_state hold;
  jc_ctrl_task_state task;
  double reserve[64]; /* room for the controllers to come (integrators, filters) */
} jc_ctrl_state;

/* Workspace handed to step(): the model (constants) and its data (scratch). */
struct jc_ctrl_model {
  const jc_model_t *model;
  jc_model_data_t *data;
};

/* ---- task-space controllers ---- */
/* Gain design (critically damped, the thesis's chapter 5 wish; docs/controllers.md).
 * A decoupled double integrator x'' = u with u = Kp e + Kd e' has the poles of
 * s^2 + 2 zeta w s + w^2: Kp = w^2, Kd = 2 zeta w (zeta = 1: critical). With an
 * integral, the triple pole (s + w)^3 gives Kp = 3 w^2, Ki = w^3, Kd = 3 w.
 * Scaled by an inertia m (kg or kg m^2) for the wrench-level laws. All return
 * JC_CTRL_ERR_PARAMS for w <= 0, zeta < 0, m <= 0, non-finite input, or w dt above
 * JC_GAIN_MAX_W_DT (the discrete loop would no longer behave like the design). */
#define JC_GAIN_MAX_W_DT 0.5
jc_ctrl_status jc_gain_pd(double w_rad_s, double zeta, double m, double dt_s, double *kp, double *kd);
jc_ctrl_status jc_gain_pid(double w_rad_s, double m, double dt_s, double *kp, double *ki, double *kd);
/* ct_joint_pd: Kp_j = w_j^2, Kd_j = 2 zeta w_j per joint. */
jc_ctrl_status jc_gain_design_joint(const double w_rad_s[JC_NJ], double zeta, double dt_s,
                                    jc_ctrl_gains *g);
/* jt_pid / nullspace_*: PID per axis with the task inertia of pose q (diagonal of
 * Lambda = (J M^-1 J^T)^-1, base-frame J, from the model) as m. */
jc_ctrl_status jc_gain_design_task(const jc_ctrl_model *m, const double q_rad[JC_NJ],
                                   double w_pos_rad_s, double w_ori_rad_s, double dt_s,
                                   jc_ctrl_gains *g);
/* posture_ref: inner loop Kv = w_inner (first order, all joints); outer PI on the
 * ideal velocity loop, critically damped: Kp = 2 w_outer, Ki = w_outer^2, Kd = 0.
 * Requires w_outer <= w_inner / 4 so the two loops stay apart. */
jc_ctrl_status jc_gain_design_posture(double w_inner_rad_s, double w_outer_rad_s, double dt_s,
                                      jc_ctrl_gains *g);

struct jc_controller;
typedef struct jc_controller_ops {
  const char *name;
  jc_ctrl_status (*init)(struct jc_controller *c);                 /* validate gains */
  void (*reset)(struct jc_controller *c, const jc_joint_state *s); /* at the switch to RUNNING */
  jc_ctrl_status (*step)(struct jc_controller *c, const jc_ctrl_model *m,
                         const jc_joint_state *s, const jc_reference *ref,
                         double tau_Nm[JC_NJ]);
} jc_controller_ops;

typedef struct jc_controller {
  const jc_controller_ops *ops;
  jc_ctrl_gains gains;
  jc_ctrl_state state;
} jc_controller;

/* Registry: NULL if unknown. Names: "ct_joint_pd", "hold", and the task-space
 * controllers "jt_pid", "nullspace_pinv", "nullspace_dyn", "posture_ref". */
const jc_controller_ops *jc_controller_find(const char *name);
size_t jc_controller_count(void);
const jc_controller_ops *jc_controller_at(size_t i);

/* ---- task-space controllers ---- */
/* Null-space projection of eq 4.10-4.11 at pose q: tau_N = (I - J_v^T J#^T) tau_0 with
 * J# = W^-1 J_v^T (J_v W^-1 J_v^T + l^2 I)^-1, W = M(q) (dyn) or I, damped near a
 * singularity as the gains say. *mu (may be NULL): the conditioning measure. */
jc_ctrl_status jc_ctrl_nullspace_project(const jc_ctrl_model *m, const jc_ctrl_gains *g,
                                         const double q_rad[JC_NJ], bool dyn,
                                         const double tau0_Nm[JC_NJ],
                                         double tau_N_Nm[JC_NJ], double *mu);

/* Binds ops + gains and validates. */
jc_ctrl_status jc_controller_init(jc_controller *c, const char *name, const jc_ctrl_gains *gains);
void jc_controller_reset(jc_controller *c, const jc_joint_state *s);
/* tau_Nm is written in every case; on error it holds NaN, which the final limit
 * check turns into a fault, so an error can never become a command. */
jc_ctrl_status jc_controller_step(jc_controller *c, const jc_ctrl_model *m,
                                  const jc_joint_state *s, const jc_reference *ref,
                                  double tau_Nm[JC_NJ]);

/* ---------------------------------------------------------------- trajectories */

typedef struct jc_traj_params {
  double amplitude_rad[JC_NJ]; /* sinusoid A per joint (default 20 deg each) */
  double period_s;                  /* sinusoid T (default 8 s) */
  double phase_rad;                 /* sinusoid phi (default -pi/2: starts at rest) */
  /* ---- task-space and quintic trajectories ---- */
  double duration_s;                /* t_f of eq 5.1 (default 16 s); hold after it */
  double x_f_m[3];                  /* task_*: final flange position X_f (eq 5.2), base frame */
  double euler_f_rad[3];            /* task_*: final XYZ Euler angles (eq 5.2, eq 4.4) */
  double x_0_m[3];                  /* task_* with start_from_fk = false: X_0 (eq 5.2) */
  double euler_0_rad[3];
  bool start_from_fk;               /* X_0 = FK(q0) (default; no step at the start) */
  double q_f_rad[JC_NJ];       /* quintic: final joint pose (DH, absolute) */
} jc_traj_params;

void jc_traj_params_default(jc_traj_params *p);
/* ---- task-space and quintic trajectories ---- */
/* duration 16 s, X_f and X_0 of eq 5.2, start_from_fk, q_f = 0; called by the above. */
void jc_traj_params_default_task(jc_traj_params *p);

struct jc_trajectory;
typedef struct jc_trajectory_ops {
  const char *name;
  jc_ctrl_status (*init)(struct jc_trajectory *t);  /* validate params */
  void (*eval)(const struct jc_trajectory *t, double t_s, jc_reference *ref);
  /* Optional (NULL: nothing): run by jc_trajectory_start after q0 is set, for
   * trajectories that plan from the start pose (the task trajectories solve their
   * inverse kinematics here, once, outside the cycle, on m: the caller's model and
   * its scratch). */
  void (*start)(struct jc_trajectory *t, const jc_ctrl_model *m);
} jc_trajectory_ops;

/* ---- task-space trajectories: plan made at start ---- */
#define JC_TRAJ_KNOTS 41 /* IK knots over duration_s (0.4 s apart for 16 s) */
typedef struct jc_traj_task_plan {
  double x0_m[3], euler0_rad[3];    /* X_0 actually used */
  double q_knot_rad[JC_TRAJ_KNOTS][JC_NJ];   /* IK of the path at the knots */
  double qd_knot_rad_s[JC_TRAJ_KNOTS][JC_NJ];
  double ik_residual_max;           /* worst pose residual |e_p| + |e_o| of the knots (m + rad) */
  double ik_residual_end;           /* the same at t_f (eq 5.2's X_f is ~1 cm beyond reach) */
  jc_ctrl_status status;            /* OK, or ERR_PARAMS when the path is far out of reach
                                       (residual above 0.05) or not finite: then eval
                                       writes NaN (the controller and limits fault at once) */
} jc_traj_task_plan;

typedef struct jc_trajectory {
  const jc_trajectory_ops *ops;
  jc_traj_params params;
  double q0_rad[JC_NJ]; /* start pose, set by jc_trajectory_start */
  jc_traj_task_plan plan;    /* task trajectories only */
} jc_trajectory;

/* Names: "hold", "sinusoid", and "task_cubic" (eq 5.1-5.2), "task_quintic",
 * "quintic" (joint). */
const jc_trajectory_ops *jc_trajectory_find(const char *name);
size_t jc_trajectory_count(void);
const jc_trajectory_ops *jc_trajectory_at(size_t i);
jc_ctrl_status jc_trajectory_init(jc_trajectory *t, const char *name, const jc_traj_params *p);
/* Sets the start pose and plans from it on m (kinematics only: the payload does not
 * matter). m may be NULL for the trajectories that plan nothing ("hold", "sinusoid",
 * "quintic"); a task trajectory started without one stays unplanned (eval: NaN). */
void jc_trajectory_start(jc_trajectory *t, const jc_ctrl_model *m, const double q0_rad[JC_NJ]);
void jc_trajectory_eval(const jc_trajectory *t, double t_s, jc_reference *ref);

/* ---------------------------------------------------------------- math */
/* sin/cos for double without libm (Cody-Waite reduction by pi/2, degree-13/14
 * Taylor kernels on [-pi/4, pi/4]); |error| < 1e-15 for |x| < 1e5. NaN for
 * non-finite x. */
double jc_sin(double x);
double jc_cos(double x);

#ifdef __cplusplus
}
#endif
#endif /* JACO_CONTROL_H */
