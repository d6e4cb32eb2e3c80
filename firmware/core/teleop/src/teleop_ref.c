/* Teleoperation: the reference's motion of one cycle (acceleration limits, workspace box,
 * joint reference by resolved rate with the joint-limit margins, integration on SO(3)). */
#include <string.h>

#include "jaco/core_math.h"
#include "teleop_internal.h"

/* The box brakes each axis at a_max / sqrt(3): three axes braking at once (a corner)
 * together stay within a_max, so the braking never has to wait for the norm's budget. */
#define JC_TP_BRAKE_SHARE 0.57735026918962576

/* The speed toward a face at distance d from which steps of v, v - b dt, v - 2 b dt, ...
 * (the last one shorter than b dt) end exactly on the face. With v = k b dt + r, 0 <= r <
 * b dt, they cover b dt^2 k (k + 1) / 2 + dt (k + 1) r; on this curve the next cycle's
 * bound is exactly b dt lower, and the last step lands on the face. */
static double brake_speed(double d_m, double b, double dt) {
  if (!(d_m > 0.0)) return 0.0;
  const double bdt = b * dt, u = d_m / (bdt * dt);
  if (!(u < 1e15)) return 1e300; /* a face this far away does not bind */
  double k = (double)(int64_t)(0.5 * (-1.0 + jcu_sqrt(1.0 + 8.0 * u)));
  /* The root can land one off either way in floating point. */
  while (k > 0.0 && 0.5 * k * (k + 1.0) > u) k -= 1.0;
  while (0.5 * (k + 1.0) * (k + 2.0) <= u) k += 1.0;
  double r = (d_m - bdt * dt * 0.5 * k * (k + 1.0)) / (dt * (k + 1.0));
  if (r > bdt) r = bdt;
  if (r < 0.0) r = 0.0;
  return k * bdt + r;
}

/* Moves v toward target by at most lim (vector norm); the axes in prio (bits) go first
 * with at most share * lim each, the others share what is left. True if limited. */
static bool step_toward(double v[3], const double target[3], double lim, unsigned prio, double share) {
  double dv[3], n2p = 0.0, n2o = 0.0;
  bool limited = false;
  for (unsigned i = 0; i < 3u; ++i) {
    dv[i] = target[i] - v[i];
    if ((prio & (1u << i)) != 0u) {
      const double m = share * lim;
      if (dv[i] > m || dv[i] < -m) {
        dv[i] = dv[i] > 0.0 ? m : -m;
        limited = true;
      }
      n2p += dv[i] * dv[i];
    } else {
      n2o += dv[i] * dv[i];
    }
  }
  const double left2 = lim * lim - n2p;
  const double left = left2 > 0.0 ? jcu_sqrt(left2) : 0.0;
  const double no = jcu_sqrt(n2o);
  const double k = no > left ? left / no : 1.0;
  for (unsigned i = 0; i < 3u; ++i) v[i] += (prio & (1u << i)) != 0u ? dv[i] : k * dv[i];
  return limited || no > left;
}

/* The gap between the pose reference and FK(q_ref) from which the twist that widens it
 * fades out (gone at twice this). */
#define JC_TP_LAG_POS_M 0.002
#define JC_TP_LAG_ROT_RAD (1.0 * JC_DEG2RAD)

static void clamp_ball(double v[3], double max) {
  const double n = jcu_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n > max)
    for (unsigned i = 0; i < 3u; ++i) v[i] *= max / n;
}

/* The target loses g times its component along the gap e (only where it widens it), g
 * rising from 0 at |e| = e0 to 1 at 2 e0. True if it acted. */
static bool lag_govern(double t[3], const double e[3], double e0) {
  const double n = jcu_sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  if (!(n > e0)) return false;
  const double along = (t[0] * e[0] + t[1] * e[1] + t[2] * e[2]) / n;
  if (!(along > 0.0)) return false;
  const double g = n >= 2.0 * e0 ? 1.0 : (n - e0) / e0;
  for (unsigned i = 0; i < 3u; ++i) t[i] -= g * along * e[i] / n;
  return true;
}

/* A step that would leave the box ends on its face (or, outside, stays): the velocity
 * becomes that of the step actually taken. True if it acted. */
static bool box_clamp(const jc_tp_cfg *c, const double p[3], double v[3], double dt) {
  bool box = false;
  for (unsigned i = 0; i < 3u; ++i) {
    const double pn = p[i] + v[i] * dt;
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
      const double to_face = (face - p[i]) / dt;
      v[i] = (to_face > 0.0) == (v[i] > 0.0) ? to_face : 0.0;
      box = true;
    }
  }
  return box;
}

/* The damped least-squares inverse at q_ref: the Jacobian and the Cholesky factor of
 * J J^T + l^2 I, made once a cycle for both of its uses (the target's joint speeds and the
 * resolved rate); ok is false if J J^T + l^2 I is not positive definite. */
typedef struct dls_inv {
  double J[36], L[36];
  bool ok;
} dls_inv;

static void dls_prepare(dls_inv *d, const jc_ctrl_model *m, const double q[JC_NJ], double l2) {
  double A[36];
  jc_model_jacobian(m->model, m->data, q, JCM_FRAME_BASE, d->J);
  for (unsigned r = 0; r < 6u; ++r)
    for (unsigned c = 0; c < 6u; ++c) {
      double s = 0.0;
      for (unsigned k = 0; k < 6u; ++k) s += d->J[6 * r + k] * d->J[6 * c + k];
      A[6 * r + c] = s;
    }
  d->ok = jcu_chol_factor(d->L, A, 6u, l2);
}

/* qd = J^T (J J^T + l^2 I)^-1 x for nrhs (1 or 2) right-hand sides (x: 6 x nrhs, row-major,
 * overwritten); false without a factor or with a non-finite result. */
static bool dls_apply(const dls_inv *d, double *x, unsigned nrhs, double *qd) {
  if (!d->ok) return false;
  jcu_chol_solve(x, d->L, 6u, nrhs);
  for (unsigned j = 0; j < 6u; ++j)
    for (unsigned h = 0; h < nrhs; ++h) {
      double s = 0.0;
      for (unsigned r = 0; r < 6u; ++r) s += d->J[6 * r + j] * x[nrhs * r + h];
      qd[nrhs * j + h] = s;
    }
  return jcu_all_finite(qd, 6u * nrhs);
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

/* The largest s' in [0, s] with |s' a_j + b_j| <= cap_j for every joint (the pull b
 * alone beyond its cap gives 0; the hard clamp below then bounds it). */
static double speed_scale(const jc_tp *tp, const double a[6], const double b[6], double s) {
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double cap = tp->qd_cap_rad_s[j];
    if (!(cap > 0.0)) continue;
    const double q = s * a[j] + b[j];
    if (q <= cap && q >= -cap) continue;
    /* |s' a + b| <= cap on s' in [0, s]: q is out at s', the bound it crossed decides. */
    const double bound = q > cap ? cap : -cap;
    if (a[j] == 0.0) return 0.0;
    double sj = (bound - b[j]) / a[j];
    if (!(sj >= 0.0)) sj = 0.0;
    if (sj < s) s = sj;
  }
  return s;
}

void jc_tp_ref_advance(jc_tp *tp, const jc_ctrl_model *m, const double cmd[6], double dt) {
  const jc_tp_cfg *c = &tp->cfg;
  double v_old[3], w_old[3], qd_old[JC_NJ];
  memcpy(v_old, tp->v_m_s, sizeof v_old);
  memcpy(w_old, tp->w_rad_s, sizeof w_old);
  memcpy(qd_old, tp->qd_ref_rad_s, sizeof qd_old);

  /* e = pose reference minus FK(q_ref), base frame (position; rotation vector). */
  double T[16], R[9], quat_c[4], e[6];
  jc_model_fk(m->model, m->data, tp->q_ref_rad, T);
  for (unsigned r = 0; r < 3u; ++r)
    for (unsigned k = 0; k < 3u; ++k) R[3 * r + k] = T[4 * r + k];
  jc_tp_quat_from_R(R, quat_c);
  for (unsigned r = 0; r < 3u; ++r) e[r] = tp->p_m[r] - T[4 * r + 3];
  jc_tp_quat_error(tp->quat, quat_c, e + 3);

  /* Where the joints cannot follow (near a singular pose the damped inverse gives up the
   * lost direction) the pose reference would run away from them. Once the gap passes its
   * first bound the part of the target that widens it fades out, gone at twice the bound;
   * the rest, and any motion that closes the gap, stay. On the target, so the limits
   * below still shape the result. Normal use stays well below the bounds. */
  double tv[3] = {cmd[0], cmd[1], cmd[2]}, tw[3] = {cmd[3], cmd[4], cmd[5]};
  const bool lag_v = lag_govern(tv, e, JC_TP_LAG_POS_M);
  if (lag_govern(tw, e + 3, JC_TP_LAG_ROT_RAD) || lag_v) {
    tp->flags |= JC_TP_F_LAG;
    ++tp->n_lag;
  }

  /* The joint speed cap shapes the target too (before the acceleration limit, so the
   * reference slows down within it): the target's joint velocity at q_ref, scaled so no
   * joint passes its cap. The backstop after the limits catches what the change of pose
   * within one cycle adds. */
  dls_inv inv;
  dls_prepare(&inv, m, tp->q_ref_rad, c->dls_lambda * c->dls_lambda);
  {
    double xt[6], qt[6];
    for (unsigned r = 0; r < 6u; ++r) xt[r] = r < 3u ? tv[r] : tw[r - 3u];
    if (dls_apply(&inv, xt, 1u, qt)) {
      double k = 1.0;
      for (unsigned j = 0; j < JC_NJ; ++j) {
        const double cap = tp->qd_cap_rad_s[j], q = qt[j] < 0.0 ? -qt[j] : qt[j];
        /* 90 %: room for the pull toward the pose and the pose's change in a cycle, so
         * the backstop below (which may step the twist) stays a backstop. */
        if (cap > 0.0 && q > 0.9 * cap && 0.9 * cap / q < k) k = 0.9 * cap / q;
      }
      if (k < 1.0) {
        for (unsigned i = 0; i < 3u; ++i) {
          tv[i] *= k;
          tw[i] *= k;
        }
        tp->flags |= JC_TP_F_JOINT_SPEED;
      }
    }
  }

  /* 4-5a. The box shapes the target before the acceleration limit, so the reference
   * brakes into a face instead of hitting it. */
  double want[3] = {tv[0], tv[1], tv[2]};
  bool box = false;
  unsigned braking = 0u;
  const double brake = c->a_max_m_s2 * JC_TP_BRAKE_SHARE;
  for (unsigned i = 0; i < 3u; ++i) {
    const double up = brake_speed(c->box_max_m[i] - tp->p_m[i], brake, dt);
    const double dn = brake_speed(tp->p_m[i] - c->box_min_m[i], brake, dt);
    if (tv[i] > up) {
      tv[i] = up;
      box = true;
    } else if (tv[i] < -dn) {
      tv[i] = -dn;
      box = true;
    }
    /* An axis above its bound must come down by its share this cycle, whatever the
     * target: it goes before the others in the acceleration budget. */
    if (tv[i] != want[i] || v_old[i] > up || v_old[i] < -dn) braking |= 1u << i;
  }
  double v[3], w[3];
  memcpy(v, v_old, sizeof v);
  memcpy(w, w_old, sizeof w);
  if (step_toward(v, tv, c->a_max_m_s2 * dt, braking, JC_TP_BRAKE_SHARE)) tp->flags |= JC_TP_F_ACCEL;
  if (step_toward(w, tw, c->alpha_max_rad_s2 * dt, 0u, 0.0)) tp->flags |= JC_TP_F_ACCEL;
  /* The braking axes go first, so v may leave the segment toward the target and, by a
   * little, the ball |v| <= v_Rm: back onto it. The projection onto a ball that holds the
   * previous v moves no farther from it, so the acceleration limit still holds, and every
   * component only shrinks, so the braking does too. */
  clamp_ball(v, c->v_max_m_s);

  /* 5b. So p and v stay one another's integral, and the component reaches 0 on the face
   * without a jump beyond a dt. */
  if (box_clamp(c, tp->p_m, v, dt)) box = true;
  if (box) {
    tp->flags |= JC_TP_F_BOX;
    ++tp->n_box;
  }

  /* 5c. Resolved rate: qd = J# (twist + K e). */
  double x[12], qd2[12];
  for (unsigned r = 0; r < 6u; ++r) {
    x[2 * r] = r < 3u ? v[r] : w[r - 3u];
    x[2 * r + 1] = c->clik_gain_1_s * e[r];
  }
  double a[JC_NJ], b[JC_NJ], s = 0.0;
  if (dls_apply(&inv, x, 2u, qd2)) {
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
  const double s_margin = s;
  s = speed_scale(tp, a, b, s);
  if (s < s_margin) tp->flags |= JC_TP_F_JOINT_SPEED;
  if ((tp->flags & JC_TP_F_JOINT_SPEED) != 0u) ++tp->n_joint_speed;

  double vr[3], wr[3];
  for (unsigned i = 0; i < 3u; ++i) {
    vr[i] = s * v[i];
    wr[i] = s * w[i];
  }

  /* The joint reference, with the margins as a hard stop for the pull term too. */
  for (unsigned j = 0; j < JC_NJ; ++j) {
    const double lo = tp->q_min_rad[j] + c->joint_margin_rad, hi = tp->q_max_rad[j] - c->joint_margin_rad;
    const double q = tp->q_ref_rad[j];
    double qd_j = s * a[j] + b[j];
    const double cap = tp->qd_cap_rad_s[j];
    if (cap > 0.0 && qd_j > cap) qd_j = cap;
    if (cap > 0.0 && qd_j < -cap) qd_j = -cap;
    double qn = q + qd_j * dt;
    if (qn > hi && qn > q) qn = q < hi ? hi : q;
    if (qn < lo && qn < q) qn = q > lo ? lo : q;
    const double qd = (qn - q) / dt;
    tp->qdd_ref_rad_s2[j] = (qd - qd_old[j]) / dt;
    tp->qd_ref_rad_s[j] = qd;
    tp->q_ref_rad[j] = qn;
  }

  /* 6. Integration of the pose reference with the twist the joints can follow. */
  for (unsigned i = 0; i < 3u; ++i) {
    tp->v_m_s[i] = vr[i];
    tp->w_rad_s[i] = wr[i];
    tp->p_m[i] += tp->v_m_s[i] * dt;
    tp->a_m_s2[i] = (tp->v_m_s[i] - v_old[i]) / dt;
    tp->wd_rad_s2[i] = (tp->w_rad_s[i] - w_old[i]) / dt;
  }
  jc_tp_quat_integrate(tp->quat, tp->w_rad_s, dt);
}
