/* Teleoperation: the reference's motion of one cycle (acceleration limits, workspace box,
 * joint reference by resolved rate with the joint-limit margins, integration on SO(3)). */
#include <string.h>

#include "jaco/core_math.h"
#include "teleop_internal.h"

/* The speed toward a face from which the reference still stops at it, decelerating by
 * a dt per cycle: v (v + a dt) / (2 a) <= d, the discrete braking distance. On this curve
 * the next cycle's bound is exactly a dt lower, so following it keeps the limit. */
static double brake_speed(double d_m, double a, double dt) {
  if (!(d_m > 0.0)) return 0.0;
  const double adt = a * dt;
  return 0.5 * (-adt + jcu_sqrt(adt * adt + 8.0 * a * d_m));
}

/* Moves v toward target by at most lim (vector norm); true if it was limited. */
static bool step_toward(double v[3], const double target[3], double lim) {
  double dv[3], n2 = 0.0;
  for (unsigned i = 0; i < 3u; ++i) {
    dv[i] = target[i] - v[i];
    n2 += dv[i] * dv[i];
  }
  const double n = jcu_sqrt(n2);
  const double k = n > lim ? lim / n : 1.0;
  for (unsigned i = 0; i < 3u; ++i) v[i] += k * dv[i];
  return n > lim;
}

/* qd = J^T (J J^T + l^2 I)^-1 x for the two right-hand sides of x (6 x 2, row-major). */
static bool dls_solve(const double J[36], double l2, double x[12], double qd[12]) {
  double A[36], L[36];
  for (unsigned r = 0; r < 6u; ++r)
    for (unsigned c = 0; c < 6u; ++c) {
      double s = 0.0;
      for (unsigned k = 0; k < 6u; ++k) s += J[6 * r + k] * J[6 * c + k];
      A[6 * r + c] = s;
    }
  if (!jcu_chol_factor(L, A, 6u, l2)) return false;
  jcu_chol_solve(x, L, 6u, 2u);
  for (unsigned j = 0; j < 6u; ++j)
    for (unsigned h = 0; h < 2u; ++h) {
      double s = 0.0;
      for (unsigned r = 0; r < 6u; ++r) s += J[6 * r + j] * x[2 * r + h];
      qd[2 * j + h] = s;
    }
  return jcu_all_finite(qd, 12u);
}

/* The largest s in [0, 1] such that q + (s a + b) dt stays out of every margin for the
 * joints the twist part a drives toward it; moving away is never limited. */
static double margin_scale(const jc_tp *tp, const double a[6], const double b[6], double dt) {
  double s = 1.0;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double lo = tp->q_min_rad[j] + tp->cfg.joint_margin_rad;
    const double hi = tp->q_max_rad[j] - tp->cfg.joint_margin_rad;
    const double q_b = tp->q_ref_rad[j] + b[j] * dt, ad = a[j] * dt;
    if (ad > 0.0) {
      const double room = hi - q_b;
      if (room <= 0.0) return 0.0;
      if (ad > room && room / ad < s) s = room / ad;
    } else if (ad < 0.0) {
      const double room = q_b - lo;
      if (room <= 0.0) return 0.0;
      if (-ad > room && room / -ad < s) s = room / -ad;
    }
  }
  return s;
}

void jc_tp_ref_advance(jc_tp *tp, const jc_ctrl_model *m, const double cmd[6], double dt) {
  const jc_tp_cfg *c = &tp->cfg;
  double v_old[3], w_old[3], qd_old[JC_NJ];
  memcpy(v_old, tp->v_m_s, sizeof v_old);
  memcpy(w_old, tp->w_rad_s, sizeof w_old);
  memcpy(qd_old, tp->qd_ref_rad_s, sizeof qd_old);

  /* 4-5a. The box shapes the target before the acceleration limit, so the reference
   * brakes into a face instead of hitting it. */
  double tv[3], tw[3] = {cmd[3], cmd[4], cmd[5]};
  bool box = false;
  for (unsigned i = 0; i < 3u; ++i) {
    tv[i] = cmd[i];
    const double up = brake_speed(c->box_max_m[i] - tp->p_m[i], c->a_max_m_s2, dt);
    const double dn = brake_speed(tp->p_m[i] - c->box_min_m[i], c->a_max_m_s2, dt);
    if (tv[i] > up) {
      tv[i] = up;
      box = true;
    } else if (tv[i] < -dn) {
      tv[i] = -dn;
      box = true;
    }
  }
  double v[3], w[3];
  memcpy(v, v_old, sizeof v);
  memcpy(w, w_old, sizeof w);
  if (step_toward(v, tv, c->a_max_m_s2 * dt)) tp->flags |= JC_TP_F_ACCEL;
  if (step_toward(w, tw, c->alpha_max_rad_s2 * dt)) tp->flags |= JC_TP_F_ACCEL;

  /* 5b. A step that would still leave the box ends on its face (or, outside, stays):
   * that component of the reference velocity is 0 from here. */
  double step[3];
  for (unsigned i = 0; i < 3u; ++i) {
    step[i] = v[i];
    const double pn = tp->p_m[i] + v[i] * dt;
    double face = 0.0;
    bool out = false;
    if (v[i] > 0.0 && pn > c->box_max_m[i]) {
      face = c->box_max_m[i];
      out = true;
    } else if (v[i] < 0.0 && pn < c->box_min_m[i]) {
      face = c->box_min_m[i];
      out = true;
    }
    if (out) {
      const double to_face = (face - tp->p_m[i]) / dt;
      step[i] = (to_face > 0.0) == (v[i] > 0.0) ? to_face : 0.0;
      v[i] = 0.0;
      box = true;
    }
  }
  if (box) {
    tp->flags |= JC_TP_F_BOX;
    ++tp->n_box;
  }

  /* 5c. Resolved rate: qd = J# (twist + K e), e = pose reference minus FK(q_ref). */
  double T[16], R[9], quat_c[4], J[36], x[12], qd2[12];
  jc_model_fk(m->model, m->data, tp->q_ref_rad, T);
  for (unsigned r = 0; r < 3u; ++r)
    for (unsigned k = 0; k < 3u; ++k) R[3 * r + k] = T[4 * r + k];
  jc_tp_quat_from_R(R, quat_c);
  double e[6];
  for (unsigned r = 0; r < 3u; ++r) e[r] = tp->p_m[r] - T[4 * r + 3];
  jc_tp_quat_error(tp->quat, quat_c, e + 3);
  for (unsigned r = 0; r < 6u; ++r) {
    x[2 * r] = r < 3u ? step[r] : w[r - 3u];
    x[2 * r + 1] = c->clik_gain_1_s * e[r];
  }
  jc_model_jacobian(m->model, m->data, tp->q_ref_rad, JCM_FRAME_BASE, J);
  double a[JC_NJ], b[JC_NJ], s = 0.0;
  if (dls_solve(J, c->dls_lambda * c->dls_lambda, x, qd2)) {
    for (unsigned j = 0; j < JC_NJ; ++j) {
      a[j] = qd2[2 * j];
      b[j] = qd2[2 * j + 1];
    }
    s = margin_scale(tp, a, b, dt);
  } else {
    /* No inverse (a model that gives no finite Jacobian): hold everything. */
    memset(a, 0, sizeof a);
    memset(b, 0, sizeof b);
  }
  if (s < 1.0) {
    tp->flags |= JC_TP_F_MARGIN;
    ++tp->n_margin;
  }

  /* The joint reference, with the margins as a hard stop for the pull term too. */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double lo = tp->q_min_rad[j] + c->joint_margin_rad, hi = tp->q_max_rad[j] - c->joint_margin_rad;
    const double q = tp->q_ref_rad[j];
    double qn = q + (s * a[j] + b[j]) * dt;
    if (qn > hi && qn > q) qn = q < hi ? hi : q;
    if (qn < lo && qn < q) qn = q > lo ? lo : q;
    const double qd = (qn - q) / dt;
    tp->qdd_ref_rad_s2[j] = (qd - qd_old[j]) / dt;
    tp->qd_ref_rad_s[j] = qd;
    tp->q_ref_rad[j] = qn;
  }

  /* 6. Integration of the pose reference with the twist the joints can follow. */
  for (unsigned i = 0; i < 3u; ++i) {
    tp->v_m_s[i] = s * v[i];
    tp->w_rad_s[i] = s * w[i];
    tp->p_m[i] += s * step[i] * dt;
    tp->a_m_s2[i] = (tp->v_m_s[i] - v_old[i]) / dt;
    tp->wd_rad_s2[i] = (tp->w_rad_s[i] - w_old[i]) / dt;
  }
  jc_tp_quat_integrate(tp->quat, tp->w_rad_s, dt);
}
