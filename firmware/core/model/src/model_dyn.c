/*
 * Dynamics with the augmented links of Table B.1: recursive Newton-Euler (inverse dynamics,
 * g(q), C(q,qd) qd), the composite-rigid-body mass matrix, Cholesky, forward dynamics,
 * task-space inertia and the dynamically consistent generalized inverse (eq 4.11, W = M).
 * tau = M(q) qdd + C(q,qd) qd + g(q)  (eq 3.23; the Coriolis term is kept).
 */
#include "model_scalar.h"

/* Newton-Euler in the link frames (Siciliano et al., sec 7.5, classic DH). With A_i the
   rotation of frame i in frame i-1 (eq 3.4), z_{i-1} in frame i is (0, sa, ca) and the vector
   O_{i-1} -> O_i in frame i is r_i = (a, d sa, d ca). Gravity enters as the base acceleration
   +g z_0. f_i, n_i: force and moment (about O_{i-1}) of link i-1 on link i, frame i.
   qd or qdd may be NULL (zero); use_gravity selects g. */
static void rnea_pass(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], const jr *qd, const jr *qdd,
                      bool use_gravity, jr tau[JC_NJ]) {
  jr w[3] = {JZERO, JZERO, JZERO}, wd[3] = {JZERO, JZERO, JZERO};
  jr acc[3] = {JZERO, JZERO, use_gravity ? m->gravity_mps2 : JZERO};
  jr F[JC_NJ][3], N[JC_NJ][3];
  const bool vel = (qd != NULL);
  for (int i = 0; i < JC_NJ; ++i) jm_sincos_inl(q[i], &d->sin_q[i], &d->cos_q[i]);
  for (int i = 0; i < JC_NJ; ++i) {
    const jr s = d->sin_q[i], c = d->cos_q[i];
    const jr ca = m->dh_cos_alpha[i], sa = m->dh_sin_alpha[i];
    const jr qdi = vel ? qd[i] : JZERO, qddi = qdd != NULL ? qdd[i] : JZERO;
    /* W = w + qd z0, Wd = wd + qdd z0 + qd (w x z0), both in frame i-1, then A^T. */
    jr Wv[3] = {w[0], w[1], JADD(w[2], qdi)};
    jr Wd[3] = {JADD(wd[0], JMUL(qdi, w[1])), JSUB(wd[1], JMUL(qdi, w[0])), JADD(wd[2], qddi)};
    /* A^T x = (u, ca t + sa x2, ca x2 - sa t), u = c x0 + s x1, t = c x1 - s x0 */
#define ROT_T(o, x)                                  \
  do {                                               \
    jr _u = JDOT2(c, (x)[0], s, (x)[1]);             \
    jr _t = JDET2(c, (x)[1], s, (x)[0]);             \
    (o)[0] = _u;                                     \
    (o)[1] = JDOT2(ca, _t, sa, (x)[2]);              \
    (o)[2] = JDET2(ca, (x)[2], sa, _t);              \
  } while (0)
    ROT_T(w, Wv);
    ROT_T(wd, Wd);
    jr a_in[3] = {acc[0], acc[1], acc[2]};
    ROT_T(acc, a_in);
    const jr r[3] = {m->dh_a_m[i], JMUL(m->dh_d_m[i], sa), JMUL(m->dh_d_m[i], ca)};
    jr t1[3], t2[3];
    if (vel || qdd != NULL) {
      /* acc_i = A^T acc_{i-1} + wd x r + w x (w x r) */
      JV_CROSS(t1, wd, r);
      JV_CROSS(t2, w, r);
      JV_CROSS(t2, w, t2);
      for (int k = 0; k < 3; ++k) acc[k] = JADD(acc[k], JADD(t1[k], t2[k]));
    }
    /* F = m a_c = m acc + wd x (m c) + w x (w x (m c)); N = I wd + w x (I w) about the COM. */
    const jr *mc = m->mass_com_kgm[i], *I = m->inertia_com_kgm2[i];
    const jr mi = m->mass_kg[i];
    for (int k = 0; k < 3; ++k) F[i][k] = JMUL(mi, acc[k]);
    if (vel || qdd != NULL) {
      JV_CROSS(t1, wd, mc);
      JV_CROSS(t2, w, mc);
      JV_CROSS(t2, w, t2);
      for (int k = 0; k < 3; ++k) F[i][k] = JADD(F[i][k], JADD(t1[k], t2[k]));
      /* I x with the tensor (xx yy zz xy xz yz) */
#define IMUL(o, x)                                           \
  do {                                                       \
    (o)[0] = JDOT3(I[0], (x)[0], I[3], (x)[1], I[4], (x)[2]); \
    (o)[1] = JDOT3(I[3], (x)[0], I[1], (x)[1], I[5], (x)[2]); \
    (o)[2] = JDOT3(I[4], (x)[0], I[5], (x)[1], I[2], (x)[2]); \
  } while (0)
      IMUL(t1, wd);
      IMUL(t2, w);
      jr wIw[3];
      JV_CROSS(wIw, w, t2);
      for (int k = 0; k < 3; ++k) N[i][k] = JADD(t1[k], wIw[k]);
    } else {
      N[i][0] = N[i][1] = N[i][2] = JZERO;
    }
    memcpy(d->w[i], w, sizeof w);
    memcpy(d->wd[i], wd, sizeof wd);
    memcpy(d->acc[i], acc, sizeof acc);
  }
  /* Backward: f_i = A_{i+1} f_{i+1} + F_i, n_i = A_{i+1} n_{i+1} + r_i x f_i + c_i x F_i + N_i,
     tau_i = n_i . z_{i-1} = sa n_1 + ca n_2. */
  jr f[3] = {JZERO, JZERO, JZERO}, n[3] = {JZERO, JZERO, JZERO};
  for (int i = JC_NJ - 1; i >= 0; --i) {
    if (i < JC_NJ - 1) {
      /* A x = (c x0 - s t, s x0 + c t, sa x1 + ca x2), t = ca x1 - sa x2, with joint i+1 */
      const jr s = d->sin_q[i + 1], c = d->cos_q[i + 1];
      const jr ca = m->dh_cos_alpha[i + 1], sa = m->dh_sin_alpha[i + 1];
#define ROT(o, x)                                 \
  do {                                            \
    jr _t = JDET2(ca, (x)[1], sa, (x)[2]);        \
    jr _o0 = JDET2(c, (x)[0], s, _t);             \
    jr _o1 = JDOT2(s, (x)[0], c, _t);             \
    jr _o2 = JDOT2(sa, (x)[1], ca, (x)[2]);       \
    (o)[0] = _o0;                                 \
    (o)[1] = _o1;                                 \
    (o)[2] = _o2;                                 \
  } while (0)
      ROT(f, f);
      ROT(n, n);
    }
    const jr sa = m->dh_sin_alpha[i], ca = m->dh_cos_alpha[i];
    const jr r[3] = {m->dh_a_m[i], JMUL(m->dh_d_m[i], sa), JMUL(m->dh_d_m[i], ca)};
    for (int k = 0; k < 3; ++k) f[k] = JADD(f[k], F[i][k]);
    jr t1[3], t2[3];
    JV_CROSS(t1, r, f);
    JV_CROSS(t2, m->com_m[i], F[i]);
    for (int k = 0; k < 3; ++k) n[k] = JADD(n[k], JADD(JADD(t1[k], t2[k]), N[i][k]));
    memcpy(d->f[i], f, sizeof f);
    memcpy(d->n[i], n, sizeof n);
    tau[i] = JDOT2(sa, n[1], ca, n[2]);
  }
#undef ROT
#undef ROT_T
#undef IMUL
}

void JCM_N(rnea)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], const jr qd[JC_NJ],
                 const jr qdd[JC_NJ], jr tau[JC_NJ]) {
  rnea_pass(m, d, q, qd, qdd, true, tau);
}

void JCM_N(gravity)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jr g[JC_NJ]) {
  rnea_pass(m, d, q, NULL, NULL, true, g);
}

void JCM_N(coriolis)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], const jr qd[JC_NJ], jr c[JC_NJ]) {
  rnea_pass(m, d, q, qd, NULL, false, c);
}

/* ---------------- mass matrix: composite rigid bodies in the DH frames ----------------
 * Link i (0-based) lives in DH frame i+1 (F_i); joint i turns about z of F_{i-1} through its
 * origin, so in F_{i-1} its motion is simply (e_z, 0). The composite of links k..5 is carried
 * from the tip as (mass, first moment h, inertia about the frame origin), moved from F_k to
 * F_{k-1} by A_k = Rz(q_k) Rx(alpha_k) and the offset p_k = (a c, a s, d). In F_{k-1}:
 *   M_kk = I_zz, and the wrench of unit joint-k motion is n = I e_z, f = e_z x h;
 * carried down to F_{j-1} (f' = A f, n' = A n + p x f'), its z moment is M_jk.
 * No world frames and no division: fewer operations than the base-frame form, and short
 * lever arms for the fixed build. */

/* v <- A_i v with A_i = Rz(q_i) Rx(alpha_i) (frame i+1 -> frame i in DH numbering). */
#define ROT_A(v, s, c, ca, sa)                        \
  do {                                                \
    const jr _w1 = JDET2((ca), (v)[1], (sa), (v)[2]); \
    const jr _w2 = JDOT2((sa), (v)[1], (ca), (v)[2]); \
    const jr _o0 = JDET2((c), (v)[0], (s), _w1);      \
    const jr _o1 = JDOT2((s), (v)[0], (c), _w1);      \
    (v)[0] = _o0;                                     \
    (v)[1] = _o1;                                     \
    (v)[2] = _w2;                                     \
  } while (0)

void JCM_N(mass_matrix)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jr M[JC_NJ * JC_NJ]) {
  for (int i = 0; i < JC_NJ; ++i) jm_sincos_inl(q[i], &d->sin_q[i], &d->cos_q[i]);
  /* composite in F_k: I (xx yy zz xy xz yz) about the origin, first moment h, mass */
  jr I[6], h[3], cm = JZERO;
  for (int e = 0; e < 6; ++e) I[e] = JZERO;
  h[0] = h[1] = h[2] = JZERO;
  for (int k = JC_NJ - 1; k >= 0; --k) {
    for (int e = 0; e < 6; ++e) I[e] = JADD(I[e], m->inertia_origin_kgm2[k][e]);
    for (int r = 0; r < 3; ++r) h[r] = JADD(h[r], m->mass_com_kgm[k][r]);
    cm = JADD(cm, m->mass_kg[k]);
    const jr s = d->sin_q[k], c = d->cos_q[k], ca = m->dh_cos_alpha[k], sa = m->dh_sin_alpha[k];
    /* B = Rx I Rx^T */
    const jr cc = JMUL(ca, ca), ss = JMUL(sa, sa), cs = JMUL(ca, sa);
    const jr Bxx = I[0];
    const jr Bxy = JDET2(ca, I[3], sa, I[4]);
    const jr Bxz = JDOT2(sa, I[3], ca, I[4]);
    const jr Byy = JADD(JDET2(cc, I[1], JDBL(cs), I[5]), JMUL(ss, I[2]));
    const jr Bzz = JADD(JDOT2(ss, I[1], JDBL(cs), I[5]), JMUL(cc, I[2]));
    const jr Byz = JADD(JDET2(cs, I[1], cs, I[2]), JMUL(JSUB(cc, ss), I[5]));
    /* I' = Rz B Rz^T */
    const jr c2 = JMUL(c, c), s2 = JMUL(s, s), sc = JMUL(s, c);
    I[0] = JADD(JDET2(c2, Bxx, JDBL(sc), Bxy), JMUL(s2, Byy));
    I[1] = JADD(JDOT2(s2, Bxx, JDBL(sc), Bxy), JMUL(c2, Byy));
    I[2] = Bzz;
    I[3] = JADD(JDET2(sc, Bxx, sc, Byy), JMUL(JSUB(c2, s2), Bxy));
    I[4] = JDET2(c, Bxz, s, Byz);
    I[5] = JDOT2(s, Bxz, c, Byz);
    ROT_A(h, s, c, ca, sa);
    /* move the origin by p: I += 2 (p.u) 1 - (p u^T + u p^T), u = h + m p / 2; h += m p */
    const jr a = m->dh_a_m[k];
    const jr p[3] = {JMUL(a, c), JMUL(a, s), m->dh_d_m[k]};
    const jr hm = JHALF(cm);
    const jr u[3] = {JADD(h[0], JMUL(hm, p[0])), JADD(h[1], JMUL(hm, p[1])), JADD(h[2], JMUL(hm, p[2]))};
    const jr p0u0 = JMUL(p[0], u[0]), p1u1 = JMUL(p[1], u[1]), p2u2 = JMUL(p[2], u[2]);
    I[0] = JADD(I[0], JDBL(JADD(p1u1, p2u2)));
    I[1] = JADD(I[1], JDBL(JADD(p0u0, p2u2)));
    I[2] = JADD(I[2], JDBL(JADD(p0u0, p1u1)));
    I[3] = JSUB(I[3], JDOT2(p[0], u[1], p[1], u[0]));
    I[4] = JSUB(I[4], JDOT2(p[0], u[2], p[2], u[0]));
    I[5] = JSUB(I[5], JDOT2(p[1], u[2], p[2], u[1]));
    for (int r = 0; r < 3; ++r) h[r] = JADD(h[r], JMUL(cm, p[r]));
    /* column k: unit motion of joint k, wrench in F_{k-1} about its origin */
    M[6 * k + k] = I[2];
    jr n[3] = {I[4], I[5], I[2]}, f[3] = {JNEG(h[1]), h[0], JZERO};
    for (int j = k - 1; j >= 0; --j) {
      const jr sj = d->sin_q[j], cj = d->cos_q[j], caj = m->dh_cos_alpha[j], saj = m->dh_sin_alpha[j];
      ROT_A(f, sj, cj, caj, saj);
      ROT_A(n, sj, cj, caj, saj);
      const jr aj = m->dh_a_m[j];
      const jr pj[3] = {JMUL(aj, cj), JMUL(aj, sj), m->dh_d_m[j]};
      jr pxf[3];
      JV_CROSS(pxf, pj, f);
      for (int r = 0; r < 3; ++r) n[r] = JADD(n[r], pxf[r]);
      M[6 * j + k] = n[2];
      M[6 * k + j] = n[2];
    }
  }
  if (M != d->M) memcpy(d->M, M, sizeof d->M);
}
#undef ROT_A

/* ---------------- Cholesky ---------------- */
/* A = L L^T (n x n, row-major, stride n); L lower. JCM_ERR_NOT_SPD on a non-positive pivot.
   chol_solve: L L^T x = b in place for nrhs right-hand sides stored as columns of B
   (n x nrhs). The double build runs the core's kernel (jaco/core_math.h), the one the
   controllers use; float and fixed run the same arithmetic through the scalar macros. */
#if JCM_SCALAR == JCM_SCALAR_DOUBLE
static jcm_status_t chol(jcm_data *d, int n, const jr *A, jr *L) {
  if (jcu_chol_factor(L, A, (unsigned)n, 0.0)) return JCM_OK;
  ++d->n_not_spd;
  return JCM_ERR_NOT_SPD;
}

static void chol_solve(jcm_data *d, int n, const jr *L, jr *B, int nrhs) {
  (void)d;
  jcu_chol_solve(B, L, (unsigned)n, (unsigned)nrhs);
}
#else
static jcm_status_t chol(jcm_data *d, int n, const jr *A, jr *L) {
  for (int i = 0; i < n * n; ++i) L[i] = JZERO;
  for (int j = 0; j < n; ++j) {
    jr s = A[n * j + j];
    for (int k = 0; k < j; ++k) s = JSUB(s, JMUL(L[n * j + k], L[n * j + k]));
    if (!(s > JZERO)) {
      ++d->n_not_spd;
      return JCM_ERR_NOT_SPD;
    }
    jr ljj = jm_sqrt(s);
    L[n * j + j] = ljj;
    for (int i = j + 1; i < n; ++i) {
      jr t = A[n * i + j];
      for (int k = 0; k < j; ++k) t = JSUB(t, JMUL(L[n * i + k], L[n * j + k]));
      L[n * i + j] = jm_div(t, ljj, JSAT);
    }
  }
  return JCM_OK;
}

static void chol_solve(jcm_data *d, int n, const jr *L, jr *B, int nrhs) {
  for (int c = 0; c < nrhs; ++c) {
    for (int i = 0; i < n; ++i) {
      jr t = B[nrhs * i + c];
      for (int k = 0; k < i; ++k) t = JSUB(t, JMUL(L[n * i + k], B[nrhs * k + c]));
      B[nrhs * i + c] = jm_div(t, L[n * i + i], JSAT);
    }
    for (int i = n - 1; i >= 0; --i) {
      jr t = B[nrhs * i + c];
      for (int k = i + 1; k < n; ++k) t = JSUB(t, JMUL(L[n * k + i], B[nrhs * k + c]));
      B[nrhs * i + c] = jm_div(t, L[n * i + i], JSAT);
    }
  }
}
#endif

static jcm_status_t range_status(const jcm_data *d, uint32_t nsat0) {
  return d->n_saturations != nsat0 ? JCM_ERR_RANGE : JCM_OK;
}

jcm_status_t JCM_N(forward_dynamics)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], const jr qd[JC_NJ],
                                     const jr tau[JC_NJ], jr qdd[JC_NJ]) {
  const uint32_t nsat0 = d->n_saturations;
  jr bias[JC_NJ];
  rnea_pass(m, d, q, qd, NULL, true, bias); /* C qd + g */
  JCM_N(mass_matrix)(m, d, q, d->M);
  jcm_status_t st = chol(d, JC_NJ, d->M, d->L);
  if (st != JCM_OK) return st;
  for (int i = 0; i < JC_NJ; ++i) qdd[i] = JSUB(tau[i], bias[i]);
  chol_solve(d, JC_NJ, d->L, qdd, 1);
  return range_status(d, nsat0);
}

/* X = M^-1 J_rows^T for the first `rows` rows of the base Jacobian (X is 6 x rows), after
   the factorization of M. */
static jcm_status_t minv_jt(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], int rows, jr *X) {
  jr J[JC_NJ * JC_NJ];
  JCM_N(jacobian)(m, d, q, JCM_FRAME_BASE, J);
  JCM_N(mass_matrix)(m, d, q, d->M);
  jcm_status_t st = chol(d, JC_NJ, d->M, d->L);
  if (st != JCM_OK) return st;
  for (int i = 0; i < JC_NJ; ++i)
    for (int r = 0; r < rows; ++r) X[rows * i + r] = d->J[JC_NJ * r + i];
  chol_solve(d, JC_NJ, d->L, X, rows);
  return JCM_OK;
}

/* A = J_rows X (rows x rows). */
static void j_times(jcm_data *d, int rows, const jr *X, jr *A) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < rows; ++c) {
      jr s = JZERO;
      for (int k = 0; k < JC_NJ; ++k) s = JADD(s, JMUL(d->J[JC_NJ * r + k], X[rows * k + c]));
      A[rows * r + c] = s;
    }
  /* symmetrize: both triangles hold the same product in exact arithmetic */
  for (int r = 0; r < rows; ++r)
    for (int c = r + 1; c < rows; ++c) {
      jr avg = JHALF(JADD(A[rows * r + c], A[rows * c + r]));
      A[rows * r + c] = A[rows * c + r] = avg;
    }
}

jcm_status_t JCM_N(task_inertia)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jr Lambda[JC_NJ * JC_NJ]) {
  const uint32_t nsat0 = d->n_saturations;
  jr X[JC_NJ * JC_NJ], A[JC_NJ * JC_NJ], LA[JC_NJ * JC_NJ];
  jcm_status_t st = minv_jt(m, d, q, JC_NJ, X);
  if (st != JCM_OK) return st;
  j_times(d, JC_NJ, X, A);
  st = chol(d, JC_NJ, A, LA);
  if (st != JCM_OK) return st;
  for (int i = 0; i < JC_NJ * JC_NJ; ++i) Lambda[i] = (i % (JC_NJ + 1) == 0) ? JONE : JZERO;
  chol_solve(d, JC_NJ, LA, Lambda, JC_NJ);
  return range_status(d, nsat0);
}

jcm_status_t JCM_N(dyn_pinv)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jr Jp[JC_NJ * 3]) {
  const uint32_t nsat0 = d->n_saturations;
  jr X[JC_NJ * 3], A[9], LA[9], Y[3 * JC_NJ];
  jcm_status_t st = minv_jt(m, d, q, 3, X);
  if (st != JCM_OK) return st;
  j_times(d, 3, X, A);
  st = chol(d, 3, A, LA);
  if (st != JCM_OK) return st;
  /* J# = X A^-1  <=>  A Y = X^T with J# = Y^T (A symmetric). */
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < JC_NJ; ++i) Y[JC_NJ * r + i] = X[3 * i + r];
  chol_solve(d, 3, LA, Y, JC_NJ);
  for (int i = 0; i < JC_NJ; ++i)
    for (int r = 0; r < 3; ++r) Jp[3 * i + r] = Y[JC_NJ * r + i];
  return range_status(d, nsat0);
}
