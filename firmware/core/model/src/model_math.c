/*
 * Scalar math of the model: sin/cos, sqrt, division, atan2, angle wrapping.
 * Own implementations in every build: the core links no libm, and libm is not bit-portable
 * between glibc and newlib (docs/cortex-m.md), so the float build's golden outputs can only be
 * bit-identical on x86-64 and Cortex-M if these are ours. Every operation below is a plain IEEE
 * add/mul/div (contraction is off), or integer arithmetic in the fixed build.
 */
#include "model_scalar.h"

#if !JR_IS_FIXED
/* ------------------------------ double and float ------------------------------ */
#if JCM_SCALAR == JCM_SCALAR_DOUBLE
#define N_ATAN 13 /* t^1 .. t^25 on |t| <= tan(pi/12): next term < 1.4e-17 */
#else
#define N_ATAN 7 /* t^1 .. t^13 */
#endif
#define TWO_PI_R JR_C(2.0 * JC_PI)
#define PIO2_R JR_C(JC_PI / 2.0)
#define PIO6_R JR_C(0.52359877559829887308) /* pi/6 rounded once: JC_PI / 6 is 1 ulp off */
#define SQRT3_R JR_C(1.73205080756887729353)
#define TAN_PIO12 JR_C(0.26794919243112270647)

/* jm_sincos: the inline kernel of model_trig.h, exported for the other sources. */
void jm_sincos(jr x, jr *s, jr *c) { jm_sincos_inl(x, s, c); }

#if JCM_SCALAR == JCM_SCALAR_DOUBLE
/* The core's sqrt (jaco/core_math.h), so the controllers and this build run one kernel;
   NaN reads as 0 here like in the other builds. */
jr jm_sqrt(jr x) { return x > JZERO ? jcu_sqrt(x) : JZERO; }
#else
jr jm_sqrt(jr x) {
  if (!(x > JZERO)) return JZERO;
  /* Initial guess from the exponent (halve the biased exponent), then Newton steps, each
     doubling the correct digits: guess within 6% -> 3 steps for float (the double build's
     jcu_sqrt does the same in 4). */
  uint32_t b;
  memcpy(&b, &x, sizeof b);
  b = (b >> 1) + ((uint32_t)0x1FC << 20);
  jr y;
  memcpy(&y, &b, sizeof y);
  for (int i = 0; i < 3; ++i) y = JR_C(0.5) * (y + x / y);
  return y;
}
#endif

static const jr k_atan[13] = {JR_C(1.0 / 25), JR_C(-1.0 / 23), JR_C(1.0 / 21), JR_C(-1.0 / 19),
                              JR_C(1.0 / 17), JR_C(-1.0 / 15), JR_C(1.0 / 13), JR_C(-1.0 / 11),
                              JR_C(1.0 / 9),  JR_C(-1.0 / 7),  JR_C(1.0 / 5),  JR_C(-1.0 / 3),
                              JR_C(1.0)};

jr jm_atan2(jr y, jr x) {
  jr ax = x < JZERO ? -x : x, ay = y < JZERO ? -y : y;
  if (!(ax > JZERO) && !(ay > JZERO)) return JZERO;
  bool swap = ay > ax;
  jr t = swap ? ax / ay : ay / ax; /* in [0, 1] */
  jr off = JZERO;
  if (t > TAN_PIO12) { /* atan t = pi/6 + atan((sqrt3 t - 1) / (t + sqrt3)) */
    t = (t * SQRT3_R - JONE) / (t + SQRT3_R);
    off = PIO6_R;
  }
  jr t2 = t * t;
  int first = 13 - N_ATAN;
  jr p = k_atan[first];
  for (int i = first + 1; i < 13; ++i) p = p * t2 + k_atan[i];
  jr a = off + t * p;
  if (swap) a = PIO2_R - a;
  if (x < JZERO) a = JR_PI - a;
  return y < JZERO ? -a : a;
}

jr jm_wrap_pi(jr x) {
  if (!(x > JR_C(-1.0e6) && x < JR_C(1.0e6))) return JZERO;
  /* x - 2 pi * round(x / (2 pi)), then fix the boundary to (-pi, pi]. */
  jr kf = x / TWO_PI_R;
  int32_t k = (int32_t)(kf < JZERO ? kf - JR_C(0.5) : kf + JR_C(0.5));
  jr r = x - (jr)k * TWO_PI_R;
  if (r > JR_PI) r -= TWO_PI_R;
  if (!(r > -JR_PI)) r += TWO_PI_R;
  return r;
}

#else
/* ------------------------------ fixed point ------------------------------
 * Angles arrive in Q11.20 rad; trig works internally in Q2.30 (|value| <= 1 fits int32 with
 * 30 fraction bits) with int64 products, then rounds to Q11.20. */
#define Q30 30
#define Q30_ONE ((int64_t)1 << Q30)
#define Q30C(x) ((int64_t)((x) >= 0.0 ? (x) * 1073741824.0 + 0.5 : (x) * 1073741824.0 - 0.5))

static inline int64_t q30_mul(int64_t a, int64_t b) { return (a * b + (1LL << 29)) >> Q30; }

void jm_sincos(jr x, jr *s, jr *c) { jm_sincos_inl(x, s, c); }

/* floor(sqrt(v)) of a uint64, bit by bit (no division, constant 32 iterations). */
static uint64_t isqrt64(uint64_t v) {
  uint64_t res = 0, bit = 1ULL << 62;
  while (bit > v) bit >>= 2;
  while (bit != 0) {
    if (v >= res + bit) {
      v -= res + bit;
      res = (res >> 1) + bit;
    } else {
      res >>= 1;
    }
    bit >>= 2;
  }
  return res;
}

jr jm_sqrt(jr x) {
  if (x <= 0) return 0;
  /* sqrt(x / 2^20) * 2^20 = sqrt(x * 2^20); round to nearest. */
  uint64_t v = (uint64_t)x << JX_FRAC;
  uint64_t r = isqrt64(v);
  if (v - r * r > r) ++r; /* v >= (r + 1/2)^2  <=>  v - r^2 > r (integers) */
  return (jr)r;
}

jr jm_div(jr a, jr b, uint32_t *nsat) {
  if (b == 0) {
    ++*nsat;
    return a >= 0 ? INT32_MAX : INT32_MIN;
  }
  int64_t num = (int64_t)a * JCM_X_ONE;
  /* Round half away from zero: add |b|/2 with the sign of the quotient. */
  int64_t half = (b > 0 ? (int64_t)b : -(int64_t)b) / 2;
  int64_t q = (num + ((num >= 0) ? half : -half)) / b; /* C division truncates toward zero */
  return jx_sat(q, nsat);
}

static const int64_t kx_atan[8] = {Q30C(-1.0 / 15), Q30C(1.0 / 13), Q30C(-1.0 / 11), Q30C(1.0 / 9),
                                   Q30C(-1.0 / 7),  Q30C(1.0 / 5),  Q30C(-1.0 / 3),  Q30C(1.0)};
#define QX_PI20 ((jr)3294199)     /* pi * 2^20 */
#define QX_PIO2_30 1686629713LL   /* pi/2 * 2^30 */
#define QX_PIO6_30 562209904LL    /* pi/6 * 2^30 */
#define QX_SQRT3_30 1859775393LL  /* sqrt(3) * 2^30 */
#define QX_TANPIO12_30 287708255LL

jr jm_atan2(jr y, jr x) {
  int64_t ax = x < 0 ? -(int64_t)x : x, ay = y < 0 ? -(int64_t)y : y;
  if (ax == 0 && ay == 0) return 0;
  bool swap = ay > ax;
  int64_t num = swap ? ax : ay, den = swap ? ay : ax;
  int64_t t = (num * Q30_ONE + den / 2) / den; /* Q30 in [0, 1] */
  int64_t off = 0;
  if (t > QX_TANPIO12_30) {
    int64_t n2 = q30_mul(t, QX_SQRT3_30) - Q30_ONE;
    int64_t d2 = t + QX_SQRT3_30;
    t = (n2 * Q30_ONE + (n2 >= 0 ? d2 / 2 : -d2 / 2)) / d2;
    off = QX_PIO6_30;
  }
  int64_t t2 = q30_mul(t, t);
  int64_t p = kx_atan[0];
  for (int i = 1; i < 8; ++i) p = q30_mul(p, t2) + kx_atan[i];
  int64_t a = off + q30_mul(t, p);
  if (swap) a = QX_PIO2_30 - a;
  if (x < 0) a = 2 * QX_PIO2_30 - a;
  jr a20 = (jr)((a + (1 << 9)) >> 10);
  return y < 0 ? -a20 : a20;
}

jr jm_wrap_pi(jr x) {
  /* 2 pi in Q20 is not exact; wrap in Q40 to keep the error below 2^-20 over +-2048 rad. */
  static const int64_t two_pi_q40 = 6908435304715LL; /* 2 pi * 2^40 */
  int64_t x40 = (int64_t)x * ((int64_t)1 << 20);
  int64_t k = (x40 >= 0 ? x40 + two_pi_q40 / 2 : x40 - two_pi_q40 / 2) / two_pi_q40;
  int64_t r40 = x40 - k * two_pi_q40;
  jr r = (jr)((r40 + (1LL << 19)) >> 20);
  if (r > QX_PI20) r -= (jr)((two_pi_q40 + (1LL << 19)) >> 20);
  if (r <= -QX_PI20) r += (jr)((two_pi_q40 + (1LL << 19)) >> 20);
  return r;
}
#endif
