/*
 * The double layer: every service with double arrays in and out, for the firmware runtime.
 * Scalars cross the boundary by pointer only. The fixed build converts with integer
 * operations on the IEEE-754 bits (round to nearest, saturating and counted), so it keeps no
 * float instruction either.
 */
#include "model_scalar.h"

#if JR_IS_FIXED
/* double (by its bits) -> Q11.20 int64, rounded half away from zero; |x| >= 2^42 and NaN
   saturate (NaN to 0), counted. */
static int64_t q20_from_bits(const double *p, uint32_t *nsat) {
  uint64_t b;
  memcpy(&b, p, sizeof b);
  const bool neg = (b >> 63) != 0;
  const int e = (int)((b >> 52) & 0x7FFu);
  uint64_t mant = b & ((1ULL << 52) - 1u);
  if (e == 0x7FF) {
    ++*nsat;
    return mant != 0 ? 0 : (neg ? -((int64_t)1 << 62) : ((int64_t)1 << 62));
  }
  if (e == 0) return 0; /* zero and subnormals are far below 2^-20 */
  mant |= 1ULL << 52;
  /* value * 2^20 = mant * 2^(e - 1075 + 20) */
  const int sh = e - 1055;
  uint64_t mag;
  if (sh >= 10) { /* >= 2^62 */
    ++*nsat;
    mag = (uint64_t)1 << 62;
  } else if (sh >= 0) {
    mag = mant << sh;
  } else if (sh > -64) {
    const int rs = -sh;
    mag = (mant + (1ULL << (rs - 1))) >> rs;
  } else {
    mag = 0;
  }
  return neg ? -(int64_t)mag : (int64_t)mag;
}

static jr to_r(const double *p, uint32_t *nsat) { return jx_sat(q20_from_bits(p, nsat), nsat); }

/* Q11.20 -> double, exact (a 31-bit magnitude fits the 52-bit mantissa). */
static void from_r(jr v, double *out) {
  uint64_t b = 0;
  if (v != 0) {
    const bool neg = v < 0;
    uint64_t mag = neg ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
    int msb = 63;
    while (((mag >> msb) & 1u) == 0) --msb;
    const uint64_t mant = (mag << (52 - msb)) & ((1ULL << 52) - 1u);
    const uint64_t ex = (uint64_t)(msb - JX_FRAC + 1023);
    b = ((uint64_t)neg << 63) | (ex << 52) | mant;
  }
  memcpy(out, &b, sizeof b);
}
#else
static jr to_r(const double *p, uint32_t *nsat) {
  (void)nsat;
  return (jr)*p;
}
static void from_r(jr v, double *out) { *out = (double)v; }
#endif

static void in_vec(const double *x, jr *o, int n, uint32_t *nsat) {
  for (int i = 0; i < n; ++i) o[i] = to_r(&x[i], nsat);
}
static void out_vec(const jr *x, double *o, int n) {
  for (int i = 0; i < n; ++i) from_r(x[i], &o[i]);
}

jcm_status_t JCM_N(dbl_set_payload)(jcm_model *m, const jcm_payload_t *pl) {
  if (m == NULL || pl == NULL) return JCM_ERR_NULL;
  uint32_t nsat = 0;
  jr mass = to_r(&pl->mass_kg, &nsat), com[3];
  in_vec(pl->com_flange_m, com, 3, &nsat);
  if (nsat != 0) return JCM_ERR_BAD_PAYLOAD;
  return JCM_N(set_payload)(m, mass, com);
}

jcm_status_t JCM_N(dbl_init)(jcm_model *m, const jcm_payload_t *pl) {
  jcm_status_t st = JCM_N(init)(m);
  if (st != JCM_OK || pl == NULL) return st;
  return JCM_N(dbl_set_payload)(m, pl);
}

void JCM_N(dbl_robot_deg_to_dh_rad)(jcm_data *d, const double robot_deg[JC_NJ], double q_rad[JC_NJ]) {
  jr in[JC_NJ], out[JC_NJ];
#if JR_IS_FIXED
  /* Unwrapped readings can exceed the Q11.20 range: wrap the int64 Q20 value first. */
  const int64_t full = (int64_t)360 << JX_FRAC;
  for (int i = 0; i < JC_NJ; ++i) {
    int64_t v = q20_from_bits(&robot_deg[i], JSAT) % full;
    in[i] = (jr)v; /* |v| < 360 deg */
  }
#else
  in_vec(robot_deg, in, JC_NJ, JSAT);
#endif
  JCM_N(robot_deg_to_dh_rad)(d, in, out);
  out_vec(out, q_rad, JC_NJ);
}

void JCM_N(dbl_dh_rad_to_robot_deg)(jcm_data *d, const double q_rad[JC_NJ], double robot_deg[JC_NJ]) {
  jr in[JC_NJ], out[JC_NJ];
  in_vec(q_rad, in, JC_NJ, JSAT);
  JCM_N(dh_rad_to_robot_deg)(d, in, out);
  out_vec(out, robot_deg, JC_NJ);
}

void JCM_N(dbl_fk)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], double T[16]) {
  jr qi[JC_NJ], To[16];
  in_vec(q, qi, JC_NJ, JSAT);
  JCM_N(fk)(m, d, qi, To);
  if (T != NULL) out_vec(To, T, 16);
}

void JCM_N(dbl_jacobian)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], jcm_frame_t frame,
                         double J[JC_NJ * JC_NJ]) {
  jr qi[JC_NJ], Jo[JC_NJ * JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  JCM_N(jacobian)(m, d, qi, frame, Jo);
  out_vec(Jo, J, JC_NJ * JC_NJ);
}

void JCM_N(dbl_jdot_qd)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], const double qd[JC_NJ],
                        double jdqd[JC_NJ]) {
  jr qi[JC_NJ], qdi[JC_NJ], o[JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  in_vec(qd, qdi, JC_NJ, JSAT);
  JCM_N(jdot_qd)(m, d, qi, qdi, o);
  out_vec(o, jdqd, JC_NJ);
}

void JCM_N(dbl_rnea)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], const double qd[JC_NJ],
                     const double qdd[JC_NJ], double tau[JC_NJ]) {
  jr qi[JC_NJ], qdi[JC_NJ], qddi[JC_NJ], o[JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  in_vec(qd, qdi, JC_NJ, JSAT);
  in_vec(qdd, qddi, JC_NJ, JSAT);
  JCM_N(rnea)(m, d, qi, qdi, qddi, o);
  out_vec(o, tau, JC_NJ);
}

void JCM_N(dbl_gravity)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], double g[JC_NJ]) {
  jr qi[JC_NJ], o[JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  JCM_N(gravity)(m, d, qi, o);
  out_vec(o, g, JC_NJ);
}

void JCM_N(dbl_coriolis)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], const double qd[JC_NJ],
                         double c[JC_NJ]) {
  jr qi[JC_NJ], qdi[JC_NJ], o[JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  in_vec(qd, qdi, JC_NJ, JSAT);
  JCM_N(coriolis)(m, d, qi, qdi, o);
  out_vec(o, c, JC_NJ);
}

void JCM_N(dbl_mass_matrix)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], double M[JC_NJ * JC_NJ]) {
  jr qi[JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  JCM_N(mass_matrix)(m, d, qi, d->M);
  out_vec(d->M, M, JC_NJ * JC_NJ);
}

jcm_status_t JCM_N(dbl_forward_dynamics)(const jcm_model *m, jcm_data *d, const double q[JC_NJ],
                                         const double qd[JC_NJ], const double tau[JC_NJ], double qdd[JC_NJ]) {
  jr qi[JC_NJ], qdi[JC_NJ], ti[JC_NJ], o[JC_NJ];
  const uint32_t nsat0 = d->n_saturations;
  in_vec(q, qi, JC_NJ, JSAT);
  in_vec(qd, qdi, JC_NJ, JSAT);
  in_vec(tau, ti, JC_NJ, JSAT);
  jcm_status_t st = JCM_N(forward_dynamics)(m, d, qi, qdi, ti, o);
  if (st == JCM_OK && d->n_saturations != nsat0) st = JCM_ERR_RANGE;
  out_vec(o, qdd, JC_NJ);
  return st;
}

jcm_status_t JCM_N(dbl_task_inertia)(const jcm_model *m, jcm_data *d, const double q[JC_NJ],
                                     double Lambda[JC_NJ * JC_NJ]) {
  jr qi[JC_NJ], o[JC_NJ * JC_NJ];
  in_vec(q, qi, JC_NJ, JSAT);
  jcm_status_t st = JCM_N(task_inertia)(m, d, qi, o);
  if (st == JCM_OK) out_vec(o, Lambda, JC_NJ * JC_NJ);
  return st;
}

jcm_status_t JCM_N(dbl_dyn_pinv)(const jcm_model *m, jcm_data *d, const double q[JC_NJ], double Jp[JC_NJ * 3]) {
  jr qi[JC_NJ], o[JC_NJ * 3];
  in_vec(q, qi, JC_NJ, JSAT);
  jcm_status_t st = JCM_N(dyn_pinv)(m, d, qi, o);
  if (st == JCM_OK) out_vec(o, Jp, JC_NJ * 3);
  return st;
}

void JCM_N(dbl_euler_xyz_to_R)(jcm_data *d, const double abc[3], double R[9]) {
  jr a[3], o[9];
  in_vec(abc, a, 3, JSAT);
  JCM_N(euler_xyz_to_R)(d, a, o);
  out_vec(o, R, 9);
}

void JCM_N(dbl_R_to_euler_xyz)(jcm_data *d, const double R[9], double abc[3]) {
  jr Ri[9], o[3];
  in_vec(R, Ri, 9, JSAT);
  JCM_N(R_to_euler_xyz)(d, Ri, o);
  out_vec(o, abc, 3);
}

void JCM_N(dbl_angle_axis_error)(jcm_data *d, const double Rc[9], const double Rd[9], double r[3], double *theta) {
  jr a[9], b[9], o[3], th;
  in_vec(Rc, a, 9, JSAT);
  in_vec(Rd, b, 9, JSAT);
  JCM_N(angle_axis_error)(d, a, b, o, &th);
  out_vec(o, r, 3);
  if (theta != NULL) from_r(th, theta);
}

void JCM_N(dbl_quat_error)(jcm_data *d, const double Rc[9], const double Rd[9], double e[3]) {
  jr a[9], b[9], o[3];
  in_vec(Rc, a, 9, JSAT);
  in_vec(Rd, b, 9, JSAT);
  JCM_N(quat_error)(d, a, b, o);
  out_vec(o, e, 3);
}
