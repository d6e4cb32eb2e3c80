/*
 * jaco/model.h - JACO2 arm model: kinematics and rigid-body dynamics.
 *
 * One source, three scalar builds (MuJoCo's mjtNum idea, extended to fixed point):
 *   library jaco::model_double  prefix jcm_d_  scalar double
 *   library jaco::model_float   prefix jcm_f_  scalar float   (own sin/cos/sqrt: bit-exact x86 <-> Cortex-M)
 *   library jaco::model_fixed   prefix jcm_x_  scalar int32_t Q11.20 (integer only, no float instruction)
 * Every function and type of a build carries its prefix, so the three libraries link into
 * one binary. This header declares all three by including itself once per scalar
 * (JCM__S = prefix letter, JCM__R = scalar type); the declarations are identical apart
 * from the prefix and the scalar type.
 *
 * Two layers per build:
 *   native   jcm_<s>_fk(), jcm_<s>_rnea(), ...  arguments in the build's scalar
 *            (fixed: Q11.20, i.e. value * 2^20 in an int32_t; see docs/fixed-point.md)
 *   double   jcm_<s>_dbl_*()  the same services with double arrays in and out, for the
 *            firmware runtime; the fixed build converts with integer bit operations on the
 *            IEEE-754 representation (doubles are passed by pointer only), so even this
 *            layer contains no float instruction.
 * Generic names (jc_model_t, jc_model_init(), jc_model_rnea(), ...): the double layer of
 * the build chosen at run time by jc_model_init's scalar; see the end of the file.
 *
 * Conventions (thesis: M. P. Mendes, "Computed torque-control of the Kinova JACO2 Arm", 2017):
 *   - joint angles q are DH angles in rad (Table 3.3, eq 3.4); robot (actuator) angles are
 *     degrees and converted with Table 3.4 (jcm_<s>_robot_deg_to_dh_rad);
 *   - frames: 0 = base, i = DH frame i, 6 = flange; T_base_flange = T_0^6;
 *   - matrices are row-major: R[3*r + c], T[4*r + c], J[6*r + c] (rows vx vy vz wx wy wz),
 *     M[6*r + c];
 *   - dynamics use Table B.1 (mass, COM and inertia about the COM, all in DH frame i;
 *     products of inertia are tensor entries), gravity -9.81 m/s^2 along base z;
 *     tau = M(q) qdd + C(q,qd) qd + g(q) (eq 3.23, with the Coriolis term kept).
 *   - the model struct holds constants (read-only after start-up, except the payload);
 *     the data struct is the per-cycle workspace. No malloc, no globals.
 */
#ifndef JCM__S
#ifndef JACO_MODEL_H
#define JACO_MODEL_H

#include <stdint.h>
#include <stdbool.h>
#include <stddef.h>

#include "jaco/arm.h" /* JC_NJ, the actuators' limits */

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes of every call that can fail (OK = 0). */
typedef enum {
  JCM_OK = 0,
  JCM_ERR_NULL,            /* a required pointer was NULL */
  JCM_ERR_NOT_SPD,         /* a matrix that must be symmetric positive definite was not (M, J M^-1 J^T) */
  JCM_ERR_BAD_PAYLOAD,     /* payload mass < 0 or above JCM_PAYLOAD_MAX_KG, or COM beyond 0.5 m */
  JCM_ERR_BAD_ARG,         /* other argument out of its documented range */
  JCM_ERR_RANGE            /* fixed build: an intermediate left its Q range (saturated); result invalid */
} jcm_status_t;

/* Frame of the angular rows of a Jacobian. */
typedef enum {
  JCM_FRAME_BASE = 0,      /* eq 3.11: angular part in the base frame */
  JCM_FRAME_FLANGE = 1     /* eq 3.12: angular part R_0^6^T J_w (end-effector frame) */
} jcm_frame_t;

/* Payload held at the flange: a point mass at com_flange_m (flange frame = DH frame 6). */
typedef struct {
  double mass_kg;
  double com_flange_m[3];
} jcm_payload_t;

#define JCM_PAYLOAD_MAX_KG 2.6   /* JACO2 rated payload is 2.6 kg at mid-range (Appendix E) */

/* Fixed-point format of the fixed build: value = raw / 2^JCM_X_FRAC_BITS. */
#define JCM_X_FRAC_BITS 20
#define JCM_X_ONE ((int32_t)1 << JCM_X_FRAC_BITS)

#define JCM__S d
#define JCM__R double
#include "jaco/model.h"
#undef JCM__S
#undef JCM__R
#define JCM__S f
#define JCM__R float
#include "jaco/model.h"
#undef JCM__S
#undef JCM__R
#define JCM__S x
#define JCM__R int32_t
#include "jaco/model.h"
#undef JCM__S
#undef JCM__R

/* ---- Generic names for the firmware runtime: one of the three builds, chosen at run time ----
 * library jaco::model (src/model_generic.c) links the three builds and dispatches on the
 * scalar the model was initialised with. Every argument is double (the double layer of
 * the chosen build): the conversion to and from the build's scalar happens inside each
 * call, so the control laws and the runtime never see a float or a Q11.20 value. Data-only
 * calls (angles, orientation) dispatch on the data's scalar. A model and a data of
 * different scalars, or one initialised with an unknown scalar, give NaN outputs (the
 * caller's finiteness check faults on them), counted in the data's n_mismatch. Double is
 * 0, so zeroed structs are the double build (as before the switch existed); the order is
 * that of jaco-fw's [model] scalar names. */
typedef enum {
  JC_MODEL_SCALAR_DOUBLE = 0,  /* jcm_d_: IEEE double (the default) */
  JC_MODEL_SCALAR_FLOAT = 1,   /* jcm_f_: float32 */
  JC_MODEL_SCALAR_FIXED = 2    /* jcm_x_: Q11.20; saturation counts in n_saturations */
} jc_model_scalar_t;

typedef struct {
  jc_model_scalar_t scalar;
  union {
    jcm_d_model_t d;
    jcm_f_model_t f;
    jcm_x_model_t x;
  } u;
} jc_model_t;

typedef struct {
  jc_model_scalar_t scalar;
  uint32_t n_mismatch;         /* calls with a model of another scalar (outputs NaN) */
  union {
    jcm_d_data_t d;
    jcm_f_data_t f;
    jcm_x_data_t x;
  } u;
} jc_model_data_t;

/* "double", "float", "fixed"; NULL for any other value. */
const char *jc_model_scalar_name(jc_model_scalar_t s);
/* The scalar named name (as above); false (and *out untouched) for any other name. */
bool jc_model_scalar_parse(const char *name, jc_model_scalar_t *out);

/* Model constants of the chosen build. JCM_ERR_BAD_ARG for an unknown scalar (m->scalar
   then stays unknown: every later call gives NaN); else as jcm_<s>_dbl_init. */
jcm_status_t jc_model_init(jc_model_t *m, jc_model_scalar_t scalar, const jcm_payload_t *payload);
jcm_status_t jc_model_set_payload(jc_model_t *m, const jcm_payload_t *payload);
/* Workspace of the chosen build, counters cleared (an unknown scalar: every call NaN). */
void jc_model_data_reset(jc_model_data_t *d, jc_model_scalar_t scalar);
/* Results the fixed build clamped to its Q range since the reset (0 for double and
   float): a count that moved over a computation means that result is invalid. */
uint32_t jc_model_saturations(const jc_model_data_t *d);
/* Every counter of the data, whatever its scalar (0 where a build has none). */
typedef struct {
  uint32_t n_saturations;
  uint32_t n_not_spd;
  uint32_t n_singular_orientation;
  uint32_t n_mismatch;
} jc_model_counts_t;
void jc_model_counts(const jc_model_data_t *d, jc_model_counts_t *out);

/* The services of the double layer (see the per-build declarations above). */
void jc_model_robot_deg_to_dh_rad(jc_model_data_t *d, const double robot_deg[JC_NJ], double q_rad[JC_NJ]);
void jc_model_dh_rad_to_robot_deg(jc_model_data_t *d, const double q_rad[JC_NJ], double robot_deg[JC_NJ]);
void jc_model_fk(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double T_base_flange[16]);
void jc_model_jacobian(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], jcm_frame_t frame,
                       double J[JC_NJ * JC_NJ]);
void jc_model_jdot_qd(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                      double jdqd[JC_NJ]);
void jc_model_rnea(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                   const double qdd[JC_NJ], double tau_Nm[JC_NJ]);
void jc_model_gravity(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double g_Nm[JC_NJ]);
void jc_model_coriolis(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                       double c_Nm[JC_NJ]);
void jc_model_mass_matrix(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double M[JC_NJ * JC_NJ]);
jcm_status_t jc_model_forward_dynamics(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                                       const double qd[JC_NJ], const double tau_Nm[JC_NJ], double qdd[JC_NJ]);
jcm_status_t jc_model_task_inertia(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                                   double Lambda[JC_NJ * JC_NJ]);
jcm_status_t jc_model_dyn_pinv(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                               double Jv_pinv[JC_NJ * 3]);
void jc_model_euler_xyz_to_R(jc_model_data_t *d, const double abc_rad[3], double R[9]);
void jc_model_R_to_euler_xyz(jc_model_data_t *d, const double R[9], double abc_rad[3]);
void jc_model_angle_axis_error(jc_model_data_t *d, const double R_c[9], const double R_d[9], double r[3],
                               double *theta_rad);
void jc_model_quat_error(jc_model_data_t *d, const double R_c[9], const double R_d[9], double e[3]);

#ifdef __cplusplus
}
#endif
#endif /* JACO_MODEL_H */

#else /* ---------------- per-scalar declarations (JCM__S, JCM__R set) ---------------- */

#define JCM__C3(a, b, c) a##b##c
#define JCM__X3(a, b, c) JCM__C3(a, b, c)
#define JCM__N(name) JCM__X3(jcm_, JCM__S, _##name)

/* Model: constants, written by init/set_payload only. */
typedef struct {
  /* Classic DH (Table 3.3, eq 3.4): theta_i = q_i. */
  JCM__R dh_a_m[JC_NJ];
  JCM__R dh_d_m[JC_NJ];
  JCM__R dh_cos_alpha[JC_NJ];
  JCM__R dh_sin_alpha[JC_NJ];
  /* Augmented links (Table B.1) with the payload folded into link 6. */
  JCM__R mass_kg[JC_NJ];
  JCM__R com_m[JC_NJ][3];            /* COM in DH frame i */
  JCM__R mass_com_kgm[JC_NJ][3];     /* mass_kg * com_m, precomputed */
  JCM__R inertia_com_kgm2[JC_NJ][6]; /* about the COM, frame i: xx yy zz xy xz yz */
  JCM__R inertia_origin_kgm2[JC_NJ][6]; /* the same about the origin of frame i (for CRBA) */
  /* Link 6 without payload, and the payload (for set_payload). */
  JCM__R link6_mass_kg;
  JCM__R link6_com_m[3];
  JCM__R link6_inertia_com_kgm2[6];
  JCM__R payload_mass_kg;
  JCM__R payload_com_flange_m[3];
  JCM__R gravity_mps2;                /* 9.81, acting along -z of the base */
} JCM__N(model_t);

/* Data: per-cycle workspace, plus event counters. */
typedef struct {
  JCM__R R0[JC_NJ + 1][9];           /* rotation of T_0^i, i = 0..6 (row-major) */
  JCM__R p0_m[JC_NJ + 1][3];         /* origin of frame i in the base frame */
  JCM__R sin_q[JC_NJ], cos_q[JC_NJ];
  JCM__R w[JC_NJ][3], wd[JC_NJ][3], acc[JC_NJ][3]; /* RNEA, frame i */
  JCM__R f[JC_NJ + 1][3], n[JC_NJ + 1][3];         /* RNEA wrenches, frame i */
  JCM__R M[JC_NJ * JC_NJ];          /* last mass matrix */
  JCM__R L[JC_NJ * JC_NJ];          /* last Cholesky factor (lower) */
  JCM__R J[JC_NJ * JC_NJ];          /* last Jacobian */
  JCM__R tmp[JC_NJ * JC_NJ];
  /* Counters (never reset by the model; jcm_<s>_data_reset clears them). */
  uint32_t n_saturations;             /* fixed build: results clamped to the Q range */
  uint32_t n_not_spd;                 /* Cholesky refused a matrix */
  uint32_t n_singular_orientation;    /* angle-axis near pi handled by the threshold */
} JCM__N(data_t);

/* ---- scalar math: the model's own kernels (no libm, bit-portable x86 <-> Cortex-M) ---- */
/* sin and cos of x_rad. double/float: Cody-Waite reduction (exact for |x| < 1.6e6),
   Taylor polynomials on |r| <= pi/4; |x| is clamped to 1e6 and NaN reads as 0.
   Fixed: any Q11.20 angle. */
void JCM__N(m_sincos)(JCM__R x_rad, JCM__R *s, JCM__R *c);

/* ---- set-up ---- */
/* Table 3.1-3.3 and B.1 constants, no payload, gravity 9.81. */
jcm_status_t JCM__N(init)(JCM__N(model_t) *m);
/* Payload (point mass at the flange) folded into link 6 (parallel-axis theorem). */
jcm_status_t JCM__N(set_payload)(JCM__N(model_t) *m, JCM__R mass_kg, const JCM__R com_flange_m[3]);
void JCM__N(data_reset)(JCM__N(data_t) *d);

/* ---- angles (Table 3.4) ---- */
/* Robot angles in degrees (any unwrapped value the actuators report) -> DH rad in (-pi, pi].
   Fixed build: degrees beyond +-2047 saturate (counted); use the double layer for those. */
void JCM__N(robot_deg_to_dh_rad)(JCM__N(data_t) *d, const JCM__R robot_deg[JC_NJ], JCM__R q_rad[JC_NJ]);
/* DH rad -> robot degrees in [0, 360). */
void JCM__N(dh_rad_to_robot_deg)(JCM__N(data_t) *d, const JCM__R q_rad[JC_NJ], JCM__R robot_deg[JC_NJ]);

/* ---- kinematics ---- */
/* All frames T_0^i into d (eq 3.3-3.4); T_base_flange (4x4, may be NULL). */
void JCM__N(fk)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ], JCM__R T_base_flange[16]);
/* Geometric Jacobian of the flange origin (eq 3.11), angular rows in `frame` (eq 3.12). */
void JCM__N(jacobian)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                      jcm_frame_t frame, JCM__R J[JC_NJ * JC_NJ]);
/* Jdot(q,qd) qd of the base-frame Jacobian: flange [a; wdot] with qdd = 0, no gravity. */
void JCM__N(jdot_qd)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                     const JCM__R qd[JC_NJ], JCM__R jdqd[JC_NJ]);

/* ---- orientation (eq 4.4-4.7) ---- */
/* R = Rx(a) Ry(b) Rz(c), Kinova's XYZ convention (eq 4.4). */
void JCM__N(euler_xyz_to_R)(JCM__N(data_t) *d, const JCM__R abc_rad[3], JCM__R R[9]);
/* Inverse of eq 4.4, b in [-pi/2, pi/2]. */
void JCM__N(R_to_euler_xyz)(JCM__N(data_t) *d, const JCM__R R[9], JCM__R abc_rad[3]);
/* Angle-axis error r = theta * nu of R_c^T R_d (eq 4.5-4.7) in the current (flange) frame:
   theta < 0.03 rad -> r = 0; theta > pi - 0.03 -> theta clamped to pi - 0.03 with the axis
   taken from the symmetric part (counted in n_singular_orientation). theta_rad may be NULL. */
void JCM__N(angle_axis_error)(JCM__N(data_t) *d, const JCM__R R_c[9], const JCM__R R_d[9],
                              JCM__R r[3], JCM__R *theta_rad);
/* Unit-quaternion error: e = 2 sign(w) v of q_c^* q_d, current frame (~ theta nu when small). */
void JCM__N(quat_error)(JCM__N(data_t) *d, const JCM__R R_c[9], const JCM__R R_d[9], JCM__R e[3]);

/* ---- dynamics (Table B.1, eq 3.23) ---- */
/* Inverse dynamics by recursive Newton-Euler: tau = M qdd + C qd + g. */
void JCM__N(rnea)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                  const JCM__R qd[JC_NJ], const JCM__R qdd[JC_NJ], JCM__R tau_Nm[JC_NJ]);
/* g(q): gravity-only Newton-Euler pass. */
void JCM__N(gravity)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ], JCM__R g_Nm[JC_NJ]);
/* C(q,qd) qd: Newton-Euler with qdd = 0 and no gravity. */
void JCM__N(coriolis)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                      const JCM__R qd[JC_NJ], JCM__R c_Nm[JC_NJ]);
/* M(q) by the composite-rigid-body algorithm, full symmetric 6x6 (also kept in d->M). */
void JCM__N(mass_matrix)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                         JCM__R M[JC_NJ * JC_NJ]);
/* qdd = M^-1 (tau - C qd - g) by Cholesky. JCM_ERR_NOT_SPD if M is not positive definite. */
jcm_status_t JCM__N(forward_dynamics)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                                      const JCM__R qd[JC_NJ], const JCM__R tau_Nm[JC_NJ],
                                      JCM__R qdd[JC_NJ]);
/* Task-space inertia Lambda = (J M^-1 J^T)^-1 (6x6, base-frame J). JCM_ERR_NOT_SPD near singularities. */
jcm_status_t JCM__N(task_inertia)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                                  JCM__R Lambda[JC_NJ * JC_NJ]);
/* Dynamically consistent generalized inverse of J_v (eq 4.11, W = M):
   J# = M^-1 J_v^T (J_v M^-1 J_v^T)^-1, 6x3 row-major. */
jcm_status_t JCM__N(dyn_pinv)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const JCM__R q[JC_NJ],
                              JCM__R Jv_pinv[JC_NJ * 3]);

/* ---- double layer (same meaning, double arrays; scalars by pointer) ---- */
jcm_status_t JCM__N(dbl_init)(JCM__N(model_t) *m, const jcm_payload_t *payload /* may be NULL */);
jcm_status_t JCM__N(dbl_set_payload)(JCM__N(model_t) *m, const jcm_payload_t *payload);
void JCM__N(dbl_robot_deg_to_dh_rad)(JCM__N(data_t) *d, const double robot_deg[JC_NJ], double q_rad[JC_NJ]);
void JCM__N(dbl_dh_rad_to_robot_deg)(JCM__N(data_t) *d, const double q_rad[JC_NJ], double robot_deg[JC_NJ]);
void JCM__N(dbl_fk)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ], double T_base_flange[16]);
void JCM__N(dbl_jacobian)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                          jcm_frame_t frame, double J[JC_NJ * JC_NJ]);
void JCM__N(dbl_jdot_qd)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                         const double qd[JC_NJ], double jdqd[JC_NJ]);
void JCM__N(dbl_rnea)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                      const double qd[JC_NJ], const double qdd[JC_NJ], double tau_Nm[JC_NJ]);
void JCM__N(dbl_gravity)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ], double g_Nm[JC_NJ]);
void JCM__N(dbl_coriolis)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                          const double qd[JC_NJ], double c_Nm[JC_NJ]);
void JCM__N(dbl_mass_matrix)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                             double M[JC_NJ * JC_NJ]);
jcm_status_t JCM__N(dbl_forward_dynamics)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                                          const double qd[JC_NJ], const double tau_Nm[JC_NJ],
                                          double qdd[JC_NJ]);
jcm_status_t JCM__N(dbl_task_inertia)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                                      double Lambda[JC_NJ * JC_NJ]);
jcm_status_t JCM__N(dbl_dyn_pinv)(const JCM__N(model_t) *m, JCM__N(data_t) *d, const double q[JC_NJ],
                                  double Jv_pinv[JC_NJ * 3]);
void JCM__N(dbl_euler_xyz_to_R)(JCM__N(data_t) *d, const double abc_rad[3], double R[9]);
void JCM__N(dbl_R_to_euler_xyz)(JCM__N(data_t) *d, const double R[9], double abc_rad[3]);
void JCM__N(dbl_angle_axis_error)(JCM__N(data_t) *d, const double R_c[9], const double R_d[9],
                                  double r[3], double *theta_rad);
void JCM__N(dbl_quat_error)(JCM__N(data_t) *d, const double R_c[9], const double R_d[9], double e[3]);

#undef JCM__N
#undef JCM__X3
#undef JCM__C3
#endif
