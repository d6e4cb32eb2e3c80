/*
 * Private: the sin/cos kernel, inline so that the kinematics and dynamics loops can overlap
 * the six joints' evaluations. Own polynomials (no libm): bit-portable across x86-64 and
 * Cortex-M (every step is an IEEE add/mul with contraction off, or integer arithmetic).
 *   double/float: Cody-Waite reduction to |r| <= pi/4, Taylor polynomials in Horner form
 *   fixed:        reduction in Q50, polynomials in Q2.30 with int64 products, result Q11.20
 */
#ifndef JCM_MODEL_TRIG_H
#define JCM_MODEL_TRIG_H

#if !JR_IS_FIXED
#if JCM_SCALAR == JCM_SCALAR_DOUBLE
/* Cody-Waite split of pi/2: k * PIO2_HI is exact for |k| < 2^20 (33-bit constant). */
#define JM_PIO2_HI 1.57079632673412561417e+00
#define JM_PIO2_LO 6.07710050650619224932e-11
#define JM_N_SIN 8 /* r^1 .. r^15: last omitted term r^17/17! < 5e-17 on |r| <= pi/4 */
#else
#define JM_PIO2_HI 1.5703125f /* 8 significant bits: k * PIO2_HI exact */
#define JM_PIO2_LO 4.8382679e-4f
#define JM_N_SIN 5 /* r^1 .. r^9: next term < 2e-9 */
#endif
#define JM_TWO_OVER_PI JR_C(0.63661977236758134308)
/* Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!, highest order first. */
static const jr jm_k_sin[8] = {JR_C(-7.6471637318198164759e-13), JR_C(1.6059043836821614599e-10),
                            JR_C(-2.5052108385441718775e-8), JR_C(2.7557319223985890653e-6),
                            JR_C(-1.9841269841269841270e-4), JR_C(8.3333333333333333333e-3),
                            JR_C(-1.6666666666666666667e-1), JR_C(1.0)};
static const jr jm_k_cos[9] = {JR_C(4.7794773323873853e-14), JR_C(-1.1470745597729725e-11),
                            JR_C(2.0876756987868099e-9), JR_C(-2.7557319223985891e-7),
                            JR_C(2.4801587301587302e-5), JR_C(-1.3888888888888889e-3),
                            JR_C(4.1666666666666667e-2), JR_C(-5.0e-1), JR_C(1.0)};

static inline void jm_sincos_inl(jr x, jr *s, jr *c) {
  /* Quadrant k = nearest integer of x * 2/pi; |x| is clamped so the int conversion is defined. */
  jr xc = x;
  if (!(xc < JR_C(1.0e6))) xc = (xc == xc) ? JR_C(1.0e6) : JZERO; /* NaN -> 0 */
  if (xc < JR_C(-1.0e6)) xc = JR_C(-1.0e6);
  jr kf = xc * JM_TWO_OVER_PI;
  int32_t k = (int32_t)(kf < JZERO ? kf - JR_C(0.5) : kf + JR_C(0.5));
  jr kr = (jr)k;
  jr r = (xc - kr * (jr)JM_PIO2_HI) - kr * (jr)JM_PIO2_LO;
  jr r2 = r * r;
  /* sin r = r * P(r^2), cos r = Q(r^2), Horner from the highest order. */
  int first_s = 8 - JM_N_SIN, first_c = 9 - (JM_N_SIN + 1);
  jr ps = jm_k_sin[first_s];
  for (int i = first_s + 1; i < 8; ++i) ps = ps * r2 + jm_k_sin[i];
  jr pc = jm_k_cos[first_c];
  for (int i = first_c + 1; i < 9; ++i) pc = pc * r2 + jm_k_cos[i];
  /* Quadrant fix-up without branches (random angles would mispredict a switch):
     q = 0: (s, c) = (sr, cr); 1: (cr, -sr); 2: (-sr, -cr); 3: (-cr, sr). */
  const jr v[2] = {r * ps, pc};
  static const jr sgn[2] = {JR_C(1.0), JR_C(-1.0)};
  const uint32_t q = (uint32_t)k & 3u;
  *s = v[q & 1u] * sgn[(q >> 1) & 1u];
  *c = v[(q & 1u) ^ 1u] * sgn[((q + 1u) >> 1) & 1u];
}

#else
#define JM_Q30 30
#define JM_Q30_ONE ((int64_t)1 << JM_Q30)
#define JM_Q30C(x) ((int64_t)((x) >= 0.0 ? (x) * 1073741824.0 + 0.5 : (x) * 1073741824.0 - 0.5))
static const int64_t jm_k_pio2_q50 = 1768559438007110LL; /* pi/2 * 2^50 */
static const int64_t jm_k_2opi_q30 = 683565276LL;        /* 2/pi * 2^30 */
static inline int64_t jm_q30_mul(int64_t a, int64_t b) { return (a * b + (1LL << 29)) >> JM_Q30; }
static const int64_t jm_kx_sin[6] = {JM_Q30C(-2.5052108385441718775e-8), JM_Q30C(2.7557319223985890653e-6),
                                  JM_Q30C(-1.9841269841269841270e-4), JM_Q30C(8.3333333333333333333e-3),
                                  JM_Q30C(-1.6666666666666666667e-1), JM_Q30C(1.0)};
static const int64_t jm_kx_cos[7] = {JM_Q30C(2.0876756987868099e-9), JM_Q30C(-2.7557319223985891e-7),
                                  JM_Q30C(2.4801587301587302e-5), JM_Q30C(-1.3888888888888889e-3),
                                  JM_Q30C(4.1666666666666667e-2), JM_Q30C(-5.0e-1), JM_Q30C(1.0)};

static inline void jm_sincos_inl(jr x, jr *s, jr *c) {
  /* k = round(x * 2/pi): Q20 * Q30 = Q50. */
  int64_t kq = (int64_t)x * jm_k_2opi_q30;
  int64_t k = (kq + (1LL << 49)) >> 50;
  /* r = x - k pi/2 in Q50 (x << 30 is exact; pi/2 carries 50 fraction bits), then Q30. */
  int64_t r50 = (int64_t)x * JM_Q30_ONE - k * jm_k_pio2_q50;
  int64_t r = (r50 + (1LL << 19)) >> 20; /* Q30, |r| <= pi/4 + tiny */
  int64_t r2 = jm_q30_mul(r, r);
  int64_t ps = jm_kx_sin[0];
  for (int i = 1; i < 6; ++i) ps = jm_q30_mul(ps, r2) + jm_kx_sin[i];
  int64_t pc = jm_kx_cos[0];
  for (int i = 1; i < 7; ++i) pc = jm_q30_mul(pc, r2) + jm_kx_cos[i];
  int64_t sr = jm_q30_mul(r, ps);
  /* Q30 -> Q20 with rounding. */
  jr s20 = (jr)((sr + (1 << 9)) >> 10), c20 = (jr)((pc + (1 << 9)) >> 10);
  /* quadrant fix-up without branches, as in the float kernel */
  const jr v[2] = {s20, c20};
  const uint32_t q = (uint32_t)(k & 3);
  *s = v[q & 1u] * (1 - 2 * (jr)((q >> 1) & 1u));
  *c = v[(q & 1u) ^ 1u] * (1 - 2 * (jr)(((q + 1u) >> 1) & 1u));
}

#endif
#endif
