/*
 * Kinematics: robot <-> DH angles (Table 3.4), forward kinematics (eq 3.3-3.4), the geometric
 * Jacobian (eq 3.11-3.12), Jdot qd, and orientation: XYZ Euler angles (eq 4.4), the angle-axis
 * error (eq 4.5-4.7) and a unit-quaternion error.
 */
#include "model_scalar.h"

/* Table 3.4: q_DH = sign * q_robot + offset (degrees). */
#define SIGN_OF(s, o) JR_C(s),
#define OFFSET_OF(s, o) JR_C(o),
static const jr k_robot_sign[JC_NJ] = {JC_ARM_TABLE_3_4(SIGN_OF)};
static const jr k_robot_offset_deg[JC_NJ] = {JC_ARM_TABLE_3_4(OFFSET_OF)};
#undef SIGN_OF
#undef OFFSET_OF

/* Degrees wrapped into [-180, 180). */
static jr wrap_deg(jr x) {
#if JR_IS_FIXED
  /* 360 deg is exact in Q11.20. */
  const int32_t full = (int32_t)360 << JX_FRAC, half = (int32_t)180 << JX_FRAC;
  int32_t r = (int32_t)(((int64_t)x + half) % full);
  if (r < 0) r += full;
  return r - half;
#else
  if (!(x > JR_C(-1.0e7) && x < JR_C(1.0e7))) return JZERO;
  jr k = (jr)(int32_t)(x / JR_C(360.0));
  jr r = x - k * JR_C(360.0); /* (-360, 360) */
  if (r >= JR_C(180.0)) r -= JR_C(360.0);
  if (r < JR_C(-180.0)) r += JR_C(360.0);
  return r;
#endif
}

void JCM_N(robot_deg_to_dh_rad)(jcm_data *d, const jr robot_deg[JC_NJ], jr q_rad[JC_NJ]) {
  (void)d; /* used by the fixed build's saturation counter */
  for (int i = 0; i < JC_NJ; ++i) {
    jr r = wrap_deg(robot_deg[i]); /* wrap first: the unwrapped reading may be far out */
    jr deg = JADD(i == 0 ? JNEG(r) : r, k_robot_offset_deg[i]);
#if JR_IS_FIXED
    /* pi/180 in Q20 has a 3e-5 relative error: scale with a Q30 constant instead. */
    q_rad[i] = jx_sat(((int64_t)wrap_deg(deg) * 18740330LL + (1LL << 29)) >> 30, JSAT);
#else
    q_rad[i] = JMUL(wrap_deg(deg), JR_DEG2RAD);
#endif
  }
}

void JCM_N(dh_rad_to_robot_deg)(jcm_data *d, const jr q_rad[JC_NJ], jr robot_deg[JC_NJ]) {
  (void)d; /* used by the fixed build's saturation counter */
  for (int i = 0; i < JC_NJ; ++i) {
    jr deg = JSUB(JMUL(jm_wrap_pi(q_rad[i]), JR_RAD2DEG), k_robot_offset_deg[i]);
    deg = JMUL(deg, k_robot_sign[i]);
    deg = wrap_deg(deg);
    if (deg < JZERO) deg = JADD(deg, JR_C(360.0));
    robot_deg[i] = deg;
  }
}

/* All frames. Classic DH: T_{i-1}^i = Rz(q) Tz(d) Tx(a) Rx(alpha); with u, v the first two
   columns of R_{i-1} rotated by q, R_i = [u, ca v + sa z, -sa v + ca z] and
   p_i = p_{i-1} + a u + d z (z = third column of R_{i-1}): no 4x4 products. */
static void fk_frames(const jcm_model *m, jcm_data *d, const jr q[JC_NJ]) {
  jr *R = d->R0[0], *p = d->p0_m[0];
  memset(R, 0, 9 * sizeof *R);
  R[0] = R[4] = R[8] = JONE;
  p[0] = p[1] = p[2] = JZERO;
  /* the six sin/cos first: independent work the CPU overlaps */
  for (int i = 0; i < JC_NJ; ++i) jm_sincos_inl(q[i], &d->sin_q[i], &d->cos_q[i]);
  for (int i = 0; i < JC_NJ; ++i) {
    const jr s = d->sin_q[i], c = d->cos_q[i];
    const jr ca = m->dh_cos_alpha[i], sa = m->dh_sin_alpha[i], a = m->dh_a_m[i], dd = m->dh_d_m[i];
    const jr *Rp = d->R0[i], *pp = d->p0_m[i];
    jr *Rn = d->R0[i + 1], *pn = d->p0_m[i + 1];
    for (int r = 0; r < 3; ++r) {
      jr x = Rp[3 * r], y = Rp[3 * r + 1], z = Rp[3 * r + 2];
      jr u = JDOT2(x, c, y, s);
      jr v = JDET2(y, c, x, s);
      Rn[3 * r] = u;
      Rn[3 * r + 1] = JDOT2(ca, v, sa, z);
      Rn[3 * r + 2] = JDET2(ca, z, sa, v);
      pn[r] = JADD(pp[r], JDOT2(a, u, dd, z));
    }
  }
}

void JCM_N(fk)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jr T_base_flange[16]) {
  fk_frames(m, d, q);
  if (T_base_flange != NULL) {
    const jr *R = d->R0[JC_NJ], *p = d->p0_m[JC_NJ];
    for (int r = 0; r < 3; ++r) {
      T_base_flange[4 * r] = R[3 * r];
      T_base_flange[4 * r + 1] = R[3 * r + 1];
      T_base_flange[4 * r + 2] = R[3 * r + 2];
      T_base_flange[4 * r + 3] = p[r];
    }
    T_base_flange[12] = T_base_flange[13] = T_base_flange[14] = JZERO;
    T_base_flange[15] = JONE;
  }
}

void JCM_N(jacobian)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], jcm_frame_t frame,
                     jr J[JC_NJ * JC_NJ]) {
  fk_frames(m, d, q);
  const jr *pe = d->p0_m[JC_NJ];
  for (int i = 0; i < JC_NJ; ++i) {
    const jr *R = d->R0[i];
    jr z[3] = {R[2], R[5], R[8]};
    jr r[3] = {JSUB(pe[0], d->p0_m[i][0]), JSUB(pe[1], d->p0_m[i][1]), JSUB(pe[2], d->p0_m[i][2])};
    jr v[3];
    JV_CROSS(v, z, r); /* eq 3.11: z_{i-1} x (p_e - p_{i-1}) */
    for (int k = 0; k < 3; ++k) {
      J[6 * k + i] = v[k];
      J[6 * (k + 3) + i] = z[k];
    }
  }
  if (frame == JCM_FRAME_FLANGE) {
    /* eq 3.12-3.13: J_w^e = (R_0^6)^T J_w^0. */
    const jr *Re = d->R0[JC_NJ];
    for (int i = 0; i < JC_NJ; ++i) {
      jr w0 = J[18 + i], w1 = J[24 + i], w2 = J[30 + i];
      for (int k = 0; k < 3; ++k) J[6 * (k + 3) + i] = JDOT3(Re[k], w0, Re[3 + k], w1, Re[6 + k], w2);
    }
  }
  memcpy(d->J, J, sizeof d->J);
}

/* Jdot qd: acceleration of the flange origin and angular acceleration with qdd = 0, from the
   outward recursion in the base frame (every O_i lies on joint axis i+1, so O_{i+1} - O_i is
   fixed in link i+1). */
void JCM_N(jdot_qd)(const jcm_model *m, jcm_data *d, const jr q[JC_NJ], const jr qd[JC_NJ],
                    jr jdqd[JC_NJ]) {
  fk_frames(m, d, q);
  jr w[3] = {JZERO, JZERO, JZERO}, wd[3] = {JZERO, JZERO, JZERO}, a[3] = {JZERO, JZERO, JZERO};
  for (int i = 0; i < JC_NJ; ++i) {
    const jr *R = d->R0[i];
    jr z[3] = {R[2], R[5], R[8]}, wxz[3], t[3], u[3];
    JV_CROSS(wxz, w, z);
    for (int k = 0; k < 3; ++k) {
      wd[k] = JADD(wd[k], JMUL(qd[i], wxz[k]));
      w[k] = JADD(w[k], JMUL(qd[i], z[k]));
    }
    jr r[3];
    for (int k = 0; k < 3; ++k) r[k] = JSUB(d->p0_m[i + 1][k], d->p0_m[i][k]);
    JV_CROSS(t, w, r);
    JV_CROSS(u, w, t);
    JV_CROSS(t, wd, r);
    for (int k = 0; k < 3; ++k) a[k] = JADD(a[k], JADD(t[k], u[k]));
  }
  for (int k = 0; k < 3; ++k) {
    jdqd[k] = a[k];
    jdqd[k + 3] = wd[k];
  }
}

/* ---------------- orientation ---------------- */

void JCM_N(euler_xyz_to_R)(jcm_data *d, const jr abc[3], jr R[9]) {
  (void)d; /* used by the fixed build's saturation counter */
  jr sa, ca, sb, cb, sg, cg;
  jm_sincos(abc[0], &sa, &ca);
  jm_sincos(abc[1], &sb, &cb);
  jm_sincos(abc[2], &sg, &cg);
  /* eq 4.4 */
  jr sasb = JMUL(sa, sb), casb = JMUL(ca, sb);
  R[0] = JMUL(cb, cg);
  R[1] = JNEG(JMUL(cb, sg));
  R[2] = sb;
  R[3] = JDOT2(sasb, cg, ca, sg);
  R[4] = JDET2(ca, cg, sasb, sg);
  R[5] = JNEG(JMUL(sa, cb));
  R[6] = JDET2(sa, sg, casb, cg);
  R[7] = JDOT2(casb, sg, sa, cg);
  R[8] = JMUL(ca, cb);
}

void JCM_N(R_to_euler_xyz)(jcm_data *d, const jr R[9], jr abc[3]) {
  (void)d; /* used by the fixed build's saturation counter */
  jr cb = jm_sqrt(JDOT2(R[0], R[0], R[1], R[1]));
  abc[1] = jm_atan2(R[2], cb);
  if (cb > JR_C(1.0e-6)) {
    abc[0] = jm_atan2(JNEG(R[5]), R[8]);
    abc[2] = jm_atan2(JNEG(R[1]), R[0]);
  } else {
    /* Gimbal lock (b = +-pi/2): only a +- c is defined; report c = 0. */
    abc[0] = jm_atan2(R[7], R[4]);
    abc[2] = JZERO;
  }
}

/* Rcd = Rc^T Rd (eq 4.5). */
static void rel_rot(jcm_data *d, const jr Rc[9], const jr Rd[9], jr Rcd[9]) {
  (void)d; /* used by the fixed build's saturation counter */
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rcd[3 * r + c] = JDOT3(Rc[r], Rd[c], Rc[3 + r], Rd[3 + c], Rc[6 + r], Rd[6 + c]);
}

#define AA_THRESHOLD JR_C(0.03) /* thesis section 4.1.2 */

void JCM_N(angle_axis_error)(jcm_data *d, const jr Rc[9], const jr Rd[9], jr r[3], jr *theta_out) {
  jr Rm[9];
  rel_rot(d, Rc, Rd, Rm);
  /* eq 4.6 in a robust form: 2 sin(theta) nu = v, 2 cos(theta) = trace - 1. */
  jr v[3] = {JSUB(Rm[7], Rm[5]), JSUB(Rm[2], Rm[6]), JSUB(Rm[3], Rm[1])};
  jr vn = jm_sqrt(JV_DOT(v, v));
  jr cth2 = JSUB(JADD(Rm[0], JADD(Rm[4], Rm[8])), JONE);
  jr theta = jm_atan2(vn, cth2);
  if (theta_out != NULL) *theta_out = theta;
  if (theta < AA_THRESHOLD) {
    r[0] = r[1] = r[2] = JZERO;
    return;
  }
  jr nu[3];
  if (theta > JSUB(JR_PI, AA_THRESHOLD)) {
    /* Near pi the antisymmetric part vanishes: the axis comes from the symmetric part
       (R + R^T)/2 - cos(theta) I = (1 - cos(theta)) nu nu^T, its largest column. */
    ++d->n_singular_orientation;
    jr cth = JHALF(cth2);
    int kmax = 0;
    jr best = JSUB(Rm[0], cth);
    for (int k = 1; k < 3; ++k) {
      jr dk = JSUB(Rm[4 * k], cth);
      if (dk > best) {
        best = dk;
        kmax = k;
      }
    }
    jr col[3];
    for (int k = 0; k < 3; ++k)
      col[k] = (k == kmax) ? JSUB(Rm[4 * k], cth) : JHALF(JADD(Rm[3 * k + kmax], Rm[3 * kmax + k]));
    jr cn = jm_sqrt(JV_DOT(col, col));
    for (int k = 0; k < 3; ++k) nu[k] = jm_div(col[k], cn, JSAT);
    if (JV_DOT(nu, v) < JZERO)
      for (int k = 0; k < 3; ++k) nu[k] = JNEG(nu[k]);
    theta = JSUB(JR_PI, AA_THRESHOLD); /* the largest accepted angle */
  } else {
    for (int k = 0; k < 3; ++k) nu[k] = jm_div(v[k], vn, JSAT);
  }
  for (int k = 0; k < 3; ++k) r[k] = JMUL(theta, nu[k]); /* eq 4.7 */
}

void JCM_N(quat_error)(jcm_data *d, const jr Rc[9], const jr Rd[9], jr e[3]) {
  jr Rm[9];
  rel_rot(d, Rc, Rd, Rm);
  /* Shepperd's method: divide by the largest of 4w^2, 4x^2, 4y^2, 4z^2. */
  jr tr = JADD(Rm[0], JADD(Rm[4], Rm[8]));
  jr w, x, y, z;
  if (tr >= Rm[0] && tr >= Rm[4] && tr >= Rm[8]) {
    jr s = JDBL(jm_sqrt(JADD(tr, JONE))); /* 4 w */
    w = JHALF(JHALF(s));
    x = jm_div(JSUB(Rm[7], Rm[5]), s, JSAT);
    y = jm_div(JSUB(Rm[2], Rm[6]), s, JSAT);
    z = jm_div(JSUB(Rm[3], Rm[1]), s, JSAT);
  } else if (Rm[0] >= Rm[4] && Rm[0] >= Rm[8]) {
    jr s = JDBL(jm_sqrt(JADD(JSUB(JDBL(Rm[0]), tr), JONE))); /* 4 x */
    x = JHALF(JHALF(s));
    w = jm_div(JSUB(Rm[7], Rm[5]), s, JSAT);
    y = jm_div(JADD(Rm[1], Rm[3]), s, JSAT);
    z = jm_div(JADD(Rm[2], Rm[6]), s, JSAT);
  } else if (Rm[4] >= Rm[8]) {
    jr s = JDBL(jm_sqrt(JADD(JSUB(JDBL(Rm[4]), tr), JONE))); /* 4 y */
    y = JHALF(JHALF(s));
    w = jm_div(JSUB(Rm[2], Rm[6]), s, JSAT);
    x = jm_div(JADD(Rm[1], Rm[3]), s, JSAT);
    z = jm_div(JADD(Rm[5], Rm[7]), s, JSAT);
  } else {
    jr s = JDBL(jm_sqrt(JADD(JSUB(JDBL(Rm[8]), tr), JONE))); /* 4 z */
    z = JHALF(JHALF(s));
    w = jm_div(JSUB(Rm[3], Rm[1]), s, JSAT);
    x = jm_div(JADD(Rm[2], Rm[6]), s, JSAT);
    y = jm_div(JADD(Rm[5], Rm[7]), s, JSAT);
  }
  /* Shortest rotation: q and -q are the same attitude. */
  if (w < JZERO) {
    x = JNEG(x);
    y = JNEG(y);
    z = JNEG(z);
  }
  e[0] = JDBL(x);
  e[1] = JDBL(y);
  e[2] = JDBL(z);
}
