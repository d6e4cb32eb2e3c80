/* Task-space and quintic trajectories.
 *
 * task_cubic   eq 5.1: X(t) = X_0 + (X_f - X_0) s(t/t_f), s = 3 u^2 - 2 u^3, on the
 *              6-vector X = [p; Kinova XYZ Euler angles (eq 4.4)], t_f = 16 s and
 *              X_f of eq 5.2. X_0 = FK(q0) by default (start_from_fk): at HOME it is
 *              eq 5.2's X_0 to 2 mm / 0.4 deg, and anywhere else the path starts
 *              where the arm is (no step). start_from_fk = false uses x_0/euler_0
 *              (eq 5.2 literally) and steps if the arm is not there.
 *              The Euler differences are wrapped to (-pi, pi] (shortest way per
 *              angle; for eq 5.2 this is the literal X_f - X_0).
 * task_quintic the same with s = 10 u^3 - 15 u^4 + 6 u^5 (rest-to-rest with zero
 *              acceleration at both ends: no acceleration step at t = 0).
 * quintic      joint space, q0 -> q_f with the quintic s; q_f - q0 wrapped to
 *              (-pi, pi] per joint.
 * After t_f every trajectory holds its end point.
 *
 * The task trajectories also give a joint reference (q, qd, qdd), so the joint
 * controllers and the supervisor's tracking limit see where the arm should be: at
 * start (outside the cycle, on the caller's model) the inverse kinematics is solved
 * at JC_TRAJ_KNOTS knots,
 * each warm-started from the previous one, and eval interpolates the knots with
 * cubic Hermite splines (q and qd at each knot; qd from J^-1 X'). */
#include "control_task_internal.h"

void jc_traj_params_default_task(jc_traj_params *p) {
  /* eq 5.2 */
  static const double x0[3] = {0.212444, -0.257293, 0.506643};
  static const double e0[3] = {1.65789, 1.11875, 0.113634};
  static const double xf[3] = {0.312452, -0.407218, 0.706502};
  static const double ef[3] = {2.44364, 0.0715527, 0.637327};
  p->duration_s = 16.0;
  memcpy(p->x_0_m, x0, sizeof(x0));
  memcpy(p->euler_0_rad, e0, sizeof(e0));
  memcpy(p->x_f_m, xf, sizeof(xf));
  memcpy(p->euler_f_rad, ef, sizeof(ef));
  p->start_from_fk = true;
  /* HOME (robot 275, 167.5, 57.5, 240.7, 82.7, 75.6 deg) in DH rad (Table 3.4). */
  static const double qh[JC_NJ] = {1.4835298641951802, 1.3526301702956054, 2.5743606466916362,
                                        -2.0821777976415813, -1.6982053824680385, 2.8902652413026098};
  memcpy(p->q_f_rad, qh, sizeof(qh));
}

/* Time scaling s(u), s', s'' (per second) for u = t / tf clamped to [0, 1]. */
static void scaling(bool quintic, double t_s, double tf, double *s, double *sd, double *sdd) {
  if (t_s <= 0.0) {
    *s = 0.0;
    *sd = 0.0;
    /* The cubic starts with an acceleration step (eq 5.1): its value at 0+. */
    *sdd = (quintic || t_s < 0.0) ? 0.0 : 6.0 / (tf * tf);
    return;
  }
  if (t_s >= tf) {
    *s = 1.0;
    *sd = 0.0;
    *sdd = 0.0;
    return;
  }
  const double u = t_s / tf, u2 = u * u, u3 = u2 * u;
  if (quintic) {
    *s = 10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2;
    *sd = (30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2) / tf;
    *sdd = (60.0 * u - 180.0 * u2 + 120.0 * u3) / (tf * tf);
  } else {
    *s = 3.0 * u2 - 2.0 * u3;
    *sd = (6.0 * u - 6.0 * u2) / tf;
    *sdd = (6.0 - 12.0 * u) / (tf * tf);
  }
}

/* Eq 4.4: R = Rx(a) Ry(b) Rz(c). */
static void euler_to_R(const double e[3], double R[9]) {
  const double sa = jc_sin(e[0]), ca = jc_cos(e[0]);
  const double sb = jc_sin(e[1]), cb = jc_cos(e[1]);
  const double sc = jc_sin(e[2]), cc = jc_cos(e[2]);
  R[0] = cb * cc;
  R[1] = -cb * sc;
  R[2] = sb;
  R[3] = sa * sb * cc + ca * sc;
  R[4] = -sa * sb * sc + ca * cc;
  R[5] = -sa * cb;
  R[6] = -ca * sb * cc + sa * sc;
  R[7] = ca * sb * sc + sa * cc;
  R[8] = ca * cb;
}

/* Angular velocity and acceleration (base frame) of R = Rx(a) Ry(b) Rz(c):
 * w = e_x a' + Rx(a) e_y b' + Rx(a) Ry(b) e_z c'. */
static void euler_rates(const double e[3], const double ed[3], const double edd[3], double w[3],
                        double wd[3]) {
  const double sa = jc_sin(e[0]), ca = jc_cos(e[0]);
  const double sb = jc_sin(e[1]), cb = jc_cos(e[1]);
  const double ad = ed[0], bd = ed[1], cd = ed[2];
  w[0] = ad + sb * cd;
  w[1] = ca * bd - sa * cb * cd;
  w[2] = sa * bd + ca * cb * cd;
  wd[0] = edd[0] + sb * edd[2] + cb * bd * cd;
  wd[1] = ca * edd[1] - sa * ad * bd - sa * cb * edd[2] - (ca * ad * cb - sa * sb * bd) * cd;
  wd[2] = sa * edd[1] + ca * ad * bd + ca * cb * edd[2] + (-sa * ad * cb - ca * sb * bd) * cd;
}

/* Task path at t (flange, base frame) into the task fields of ref. */
static void task_path(const jc_trajectory *t, bool quintic, double t_s, jc_reference *ref) {
  const jc_traj_params *p = &t->params;
  const jc_traj_task_plan *pl = &t->plan;
  double s, sd, sdd;
  scaling(quintic, t_s, p->duration_s, &s, &sd, &sdd);
  double e[3], ed[3], edd[3];
  for (unsigned i = 0; i < 3; ++i) {
    const double dx = p->x_f_m[i] - pl->x0_m[i];
    const double de = jcu_wrap_pi(p->euler_f_rad[i] - pl->euler0_rad[i]);
    ref->x_m[i] = pl->x0_m[i] + dx * s;
    ref->v_m_s[i] = dx * sd;
    ref->a_m_s2[i] = dx * sdd;
    e[i] = pl->euler0_rad[i] + de * s;
    ed[i] = de * sd;
    edd[i] = de * sdd;
  }
  memcpy(ref->euler_xyz_rad, e, sizeof(e));
  euler_to_R(e, ref->R_base_ee);
  euler_rates(e, ed, edd, ref->w_rad_s, ref->wd_rad_s2);
  ref->task_valid = true;
}

static jc_ctrl_status task_init(jc_trajectory *t) {
  const jc_traj_params *p = &t->params;
  if (!jcu_is_finite(p->duration_s) || !(p->duration_s > 0.0) || p->duration_s > 3600.0)
    return JC_CTRL_ERR_PARAMS;
  if (!jcu_all_finite(p->x_f_m, 3) || !jcu_all_finite(p->euler_f_rad, 3) ||
      !jcu_all_finite(p->x_0_m, 3) || !jcu_all_finite(p->euler_0_rad, 3))
    return JC_CTRL_ERR_PARAMS;
  /* The JACO2 reaches 0.9 m; a target beyond 1 m of the base is a unit error. */
  for (unsigned i = 0; i < 3; ++i)
    if (p->x_f_m[i] > 1.0 || p->x_f_m[i] < -1.0 || p->x_0_m[i] > 1.0 || p->x_0_m[i] < -1.0)
      return JC_CTRL_ERR_PARAMS;
  t->plan.status = JC_CTRL_ERR_PARAMS; /* until start() has planned */
  return JC_CTRL_OK;
}

/* Newton IK of one pose from q (in/out); returns the final residual (m + rad). */
static double ik_solve(const jc_model_t *mdl, jc_model_data_t *d, const double x[3], const double R_d[9],
                       double q[JC_NJ]) {
  double res = 1e9;
  for (int it = 0; it < 60; ++it) {
    double T[16], Rc[9], J[36], e[6], eo[3];
    jc_model_fk(mdl, d, q, T);
    for (unsigned r = 0; r < 3; ++r) {
      e[r] = x[r] - T[4 * r + 3];
      for (unsigned c = 0; c < 3; ++c) Rc[3 * r + c] = T[4 * r + c];
    }
    jc_model_quat_error(d, Rc, R_d, eo); /* flange frame; defined everywhere */
    jc_t_R_vec(Rc, eo, e + 3);
    res = jcu_sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) +
          jcu_sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]);
    if (res < 1e-11) break;
    jc_model_jacobian(mdl, d, q, JCM_FRAME_BASE, J);
    /* dq = J^T (J J^T + l2 I)^-1 e (Levenberg-Marquardt). l = 0.01 is small against
     * the singular values of a regular pose (~0.1: fast convergence) and keeps the
     * step bounded where the path grazes a singularity (eq 5.2 crosses the wrist
     * singularity q5 = -pi near t = 5 s and ends at the reach boundary): there the
     * knots are the least-squares closest poses. */
    double dq[JC_NJ];
    if (!jc_task_dls_solve6(J, 1e-4, e, dq)) break;
    double mx = 0.0;
    for (unsigned j = 0; j < JC_NJ; ++j) mx = dq[j] > mx ? dq[j] : (-dq[j] > mx ? -dq[j] : mx);
    const double k = mx > 0.2 ? 0.2 / mx : 1.0; /* keep Newton steps local */
    for (unsigned j = 0; j < JC_NJ; ++j) q[j] += k * dq[j];
  }
  return res;
}

/* Plans on the caller's model: kinematics only (FK, Jacobian), which no payload
 * changes, and every scratch value used is computed here first, so the plan does
 * not depend on what the scratch held before. */
static void task_start(jc_trajectory *t, const jc_ctrl_model *m, bool quintic) {
  jc_traj_task_plan *pl = &t->plan;
  pl->status = JC_CTRL_ERR_PARAMS;
  pl->ik_residual_max = 0.0;
  if (m == NULL || m->model == NULL || m->data == NULL) return;
  const jc_model_t *mdl = m->model;
  jc_model_data_t *d = m->data;
  if (!jcu_all_finite(t->q0_rad, JC_NJ)) return;
  if (t->params.start_from_fk) {
    double T[16], R[9];
    jc_model_fk(mdl, d, t->q0_rad, T);
    for (unsigned r = 0; r < 3; ++r) {
      pl->x0_m[r] = T[4 * r + 3];
      for (unsigned c = 0; c < 3; ++c) R[3 * r + c] = T[4 * r + c];
    }
    jc_model_R_to_euler_xyz(d, R, pl->euler0_rad);
  } else {
    memcpy(pl->x0_m, t->params.x_0_m, sizeof(pl->x0_m));
    memcpy(pl->euler0_rad, t->params.euler_0_rad, sizeof(pl->euler0_rad));
  }
  double q[JC_NJ];
  memcpy(q, t->q0_rad, sizeof(q));
  const double h = t->params.duration_s / (double)(JC_TRAJ_KNOTS - 1);
  for (unsigned k = 0; k < JC_TRAJ_KNOTS; ++k) {
    jc_reference r;
    memset(&r, 0, sizeof(r));
    task_path(t, quintic, (double)k * h, &r);
    const double res = ik_solve(mdl, d, r.x_m, r.R_base_ee, q);
    if (!(res <= pl->ik_residual_max)) pl->ik_residual_max = res; /* also catches NaN */
    pl->ik_residual_end = res;
    memcpy(pl->q_knot_rad[k], q, sizeof(q));
    /* qd = J^-1 [v; w] (lightly damped). */
    double J[36], tw[6] = {r.v_m_s[0], r.v_m_s[1], r.v_m_s[2],
                           r.w_rad_s[0], r.w_rad_s[1], r.w_rad_s[2]};
    jc_model_jacobian(mdl, d, q, JCM_FRAME_BASE, J);
    if (!jc_task_dls_solve6(J, 1e-4, tw, pl->qd_knot_rad_s[k])) return;
  }
  for (unsigned k = 0; k < JC_TRAJ_KNOTS; ++k)
    if (!jcu_all_finite(pl->q_knot_rad[k], JC_NJ) || !jcu_all_finite(pl->qd_knot_rad_s[k], JC_NJ))
      return;
  if (pl->ik_residual_max < 0.05) pl->status = JC_CTRL_OK;
}

static void task_eval(const jc_trajectory *t, bool quintic, double t_s, jc_reference *ref) {
  const jc_traj_task_plan *pl = &t->plan;
  task_path(t, quintic, t_s, ref);
  if (pl->status != JC_CTRL_OK) {
    /* Unplanned or unreachable: NaN, which the controller and limits refuse. */
    const double nan = jcu_nan();
    for (unsigned j = 0; j < JC_NJ; ++j) ref->q_rad[j] = ref->qd_rad_s[j] = ref->qdd_rad_s2[j] = nan;
    ref->x_m[0] = nan;
    return;
  }
  const double tf = t->params.duration_s, h = tf / (double)(JC_TRAJ_KNOTS - 1);
  if (t_s >= tf || t_s <= 0.0) {
    const unsigned k = t_s >= tf ? JC_TRAJ_KNOTS - 1 : 0;
    for (unsigned j = 0; j < JC_NJ; ++j) {
      ref->q_rad[j] = pl->q_knot_rad[k][j];
      ref->qd_rad_s[j] = 0.0;
      ref->qdd_rad_s2[j] = 0.0;
    }
    return;
  }
  unsigned i = (unsigned)(t_s / h);
  if (i > JC_TRAJ_KNOTS - 2) i = JC_TRAJ_KNOTS - 2;
  const double u = (t_s - (double)i * h) / h, u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
  const double s00 = 12 * u - 6, s10 = 6 * u - 4, s01 = -12 * u + 6, s11 = 6 * u - 2;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double q0 = pl->q_knot_rad[i][j], q1 = pl->q_knot_rad[i + 1][j];
    const double v0 = pl->qd_knot_rad_s[i][j], v1 = pl->qd_knot_rad_s[i + 1][j];
    ref->q_rad[j] = h00 * q0 + h10 * h * v0 + h01 * q1 + h11 * h * v1;
    ref->qd_rad_s[j] = (d00 * q0 + d01 * q1) / h + d10 * v0 + d11 * v1;
    ref->qdd_rad_s2[j] = (s00 * q0 + s01 * q1) / (h * h) + (s10 * v0 + s11 * v1) / h;
  }
}

static void cubic_start(jc_trajectory *t, const jc_ctrl_model *m) { task_start(t, m, false); }
static void quintic_task_start(jc_trajectory *t, const jc_ctrl_model *m) { task_start(t, m, true); }
static void cubic_eval(const jc_trajectory *t, double t_s, jc_reference *ref) { task_eval(t, false, t_s, ref); }
static void quintic_task_eval(const jc_trajectory *t, double t_s, jc_reference *ref) {
  task_eval(t, true, t_s, ref);
}

/* ---- quintic in joint space ---- */
static jc_ctrl_status qj_init(jc_trajectory *t) {
  const jc_traj_params *p = &t->params;
  if (!jcu_is_finite(p->duration_s) || !(p->duration_s > 0.0) || p->duration_s > 3600.0)
    return JC_CTRL_ERR_PARAMS;
  if (!jcu_all_finite(p->q_f_rad, JC_NJ)) return JC_CTRL_ERR_PARAMS;
  return JC_CTRL_OK;
}

static void qj_eval(const jc_trajectory *t, double t_s, jc_reference *ref) {
  double s, sd, sdd;
  scaling(true, t_s, t->params.duration_s, &s, &sd, &sdd);
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double dq = jcu_wrap_pi(t->params.q_f_rad[j] - t->q0_rad[j]);
    ref->q_rad[j] = t->q0_rad[j] + dq * s;
    ref->qd_rad_s[j] = dq * sd;
    ref->qdd_rad_s2[j] = dq * sdd;
  }
  ref->task_valid = false;
}

const jc_trajectory_ops jc_traj_ops_task_cubic = {"task_cubic", task_init, cubic_eval, cubic_start};
const jc_trajectory_ops jc_traj_ops_task_quintic = {"task_quintic", task_init, quintic_task_eval,
                                                     quintic_task_start};
const jc_trajectory_ops jc_traj_ops_quintic = {"quintic", qj_init, qj_eval, NULL};
