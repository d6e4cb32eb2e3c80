/*
 * Private: the scalar switch of the model. Every model source is compiled three times with
 * JCM_SCALAR = JCM_SCALAR_DOUBLE, _FLOAT or _FIXED (see CMakeLists.txt). This header maps
 *   jr            the scalar type
 *   JCM_N(name)   the build's prefixed symbol name (jcm_d_name, jcm_f_name, jcm_x_name)
 *   JR_C(x)       a compile-time constant from a double literal (fixed: rounded Q11.20
 *                 integer, folded by the compiler; the disassembly test proves no float
 *                 instruction is left)
 *   JADD/JSUB/JMUL/JDOT2/JDET2/JDOT3  arithmetic; in the fixed build sums of products are
 *                 accumulated in int64 and rounded once, and every result is clamped to the
 *                 int32 range, counting the clamp in the saturation counter JSAT
 * JSAT is the counter of the data struct: functions using the macros have `d` in scope.
 */
#ifndef JCM_MODEL_SCALAR_H
#define JCM_MODEL_SCALAR_H

#include <stdint.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#define JCM_SCALAR_DOUBLE 1
#define JCM_SCALAR_FLOAT 2
#define JCM_SCALAR_FIXED 3

#ifndef JCM_SCALAR
#error "JCM_SCALAR must be set by the build"
#endif

#include "jaco/core_math.h" /* JC_PI; the double build's sqrt and Cholesky */
#include "jaco/model.h"

#define JCM__CAT3(a, b, c) a##b##c
#define JCM__XCAT3(a, b, c) JCM__CAT3(a, b, c)

#if JCM_SCALAR == JCM_SCALAR_DOUBLE
#define JCM_N(name) jcm_d_##name
typedef double jr;
#define JR_C(x) (x)
#define JR_IS_FIXED 0
#elif JCM_SCALAR == JCM_SCALAR_FLOAT
#define JCM_N(name) jcm_f_##name
typedef float jr;
#define JR_C(x) ((float)(x))
#define JR_IS_FIXED 0
#elif JCM_SCALAR == JCM_SCALAR_FIXED
#define JCM_N(name) jcm_x_##name
typedef int32_t jr;
#define JR_IS_FIXED 1
#define JX_FRAC JCM_X_FRAC_BITS
/* Round-to-nearest of a double constant expression into Q11.20. */
#define JR_C(x) ((jr)((x) >= 0.0 ? (x) * 1048576.0 + 0.5 : (x) * 1048576.0 - 0.5))
#else
#error "unknown JCM_SCALAR"
#endif

typedef JCM_N(model_t) jcm_model;
typedef JCM_N(data_t) jcm_data;

#define JSAT (&d->n_saturations)

#if JR_IS_FIXED
/* Clamp an int64 to int32, counting the event. */
static inline int32_t jx_sat(int64_t v, uint32_t *nsat) {
  if (v > INT32_MAX) {
    ++*nsat;
    return INT32_MAX;
  }
  if (v < INT32_MIN) {
    ++*nsat;
    return INT32_MIN;
  }
  return (int32_t)v;
}
/* Q20 product sum, rounded once: (p + 2^19) >> 20. Right shift of a negative int64 is
   arithmetic on every compiler we build with (gcc, clang; x86-64 and ARM). */
static inline int32_t jx_round(int64_t p, uint32_t *nsat) {
  return jx_sat((p + ((int64_t)1 << (JX_FRAC - 1))) >> JX_FRAC, nsat);
}
static inline int32_t jx_add(int32_t a, int32_t b, uint32_t *nsat) { return jx_sat((int64_t)a + b, nsat); }
static inline int32_t jx_sub(int32_t a, int32_t b, uint32_t *nsat) { return jx_sat((int64_t)a - b, nsat); }
static inline int32_t jx_mul(int32_t a, int32_t b, uint32_t *nsat) { return jx_round((int64_t)a * b, nsat); }
static inline int32_t jx_dot2(int32_t a, int32_t b, int32_t c, int32_t e, uint32_t *nsat) {
  return jx_round((int64_t)a * b + (int64_t)c * e, nsat);
}
static inline int32_t jx_det2(int32_t a, int32_t b, int32_t c, int32_t e, uint32_t *nsat) {
  return jx_round((int64_t)a * b - (int64_t)c * e, nsat);
}
static inline int32_t jx_dot3(int32_t a, int32_t b, int32_t c, int32_t e, int32_t f, int32_t g, uint32_t *nsat) {
  return jx_round((int64_t)a * b + (int64_t)c * e + (int64_t)f * g, nsat);
}
#define JADD(a, b) jx_add((a), (b), JSAT)
#define JSUB(a, b) jx_sub((a), (b), JSAT)
#define JNEG(a) jx_sub(0, (a), JSAT)
#define JMUL(a, b) jx_mul((a), (b), JSAT)
#define JDOT2(a, b, c, e) jx_dot2((a), (b), (c), (e), JSAT)
#define JDET2(a, b, c, e) jx_det2((a), (b), (c), (e), JSAT)
#define JDOT3(a, b, c, e, f, g) jx_dot3((a), (b), (c), (e), (f), (g), JSAT)
#define JHALF(a) ((jr)(((a) + 1) >> 1)) /* rounded a / 2 */
#define JDBL(a) JADD((a), (a))
#else
#define JADD(a, b) ((a) + (b))
#define JSUB(a, b) ((a) - (b))
#define JNEG(a) (-(a))
#define JMUL(a, b) ((a) * (b))
#define JDOT2(a, b, c, e) ((a) * (b) + (c) * (e))
#define JDET2(a, b, c, e) ((a) * (b) - (c) * (e))
#define JDOT3(a, b, c, e, f, g) ((a) * (b) + (c) * (e) + (f) * (g))
#define JHALF(a) ((a) * JR_C(0.5))
#define JDBL(a) ((a) + (a))
#endif

#define JZERO JR_C(0.0)
#define JONE JR_C(1.0)
/* The core's angle constants (jaco/core_math.h) in this build's scalar. */
#define JR_PI JR_C(JC_PI)
#define JR_DEG2RAD JR_C(JC_DEG2RAD)
#define JR_RAD2DEG JR_C(JC_RAD2DEG)
#define JABS(a) ((a) < JZERO ? JNEG(a) : (a))

/* ---- scalar math (model_math.c), own implementations: no libm, bit-portable ---- */
#define jm_sincos JCM_N(m_sincos)
#define jm_sqrt JCM_N(m_sqrt)
#if JR_IS_FIXED
#define jm_div JCM_N(m_div)
#else
#define jm_div(a, b, nsat) ((void)(nsat), (a) / (b))
#endif
#define jm_atan2 JCM_N(m_atan2)
#define jm_wrap_pi JCM_N(m_wrap_pi)
/* sin and cos of x (rad). Fixed: any Q11.20 angle. */
void jm_sincos(jr x, jr *s, jr *c);
/* sqrt(max(x, 0)). */
jr jm_sqrt(jr x);
/* a / b; fixed: saturating, b == 0 gives +-max (counted). */
#if JR_IS_FIXED
jr jm_div(jr a, jr b, uint32_t *nsat);
#endif
/* atan2(y, x) in (-pi, pi], 0 for (0, 0). */
jr jm_atan2(jr y, jr x);
/* x wrapped into (-pi, pi]. */
jr jm_wrap_pi(jr x);

#include "model_trig.h"

/* 3-vector helpers (rows of a row-major 3x3 are R[3r..3r+2]). */
#define JV_CROSS(o, a, b)                          \
  do {                                             \
    jr _c0 = JDET2((a)[1], (b)[2], (a)[2], (b)[1]); \
    jr _c1 = JDET2((a)[2], (b)[0], (a)[0], (b)[2]); \
    jr _c2 = JDET2((a)[0], (b)[1], (a)[1], (b)[0]); \
    (o)[0] = _c0;                                  \
    (o)[1] = _c1;                                  \
    (o)[2] = _c2;                                  \
  } while (0)
#define JV_DOT(a, b) JDOT3((a)[0], (b)[0], (a)[1], (b)[1], (a)[2], (b)[2])

#endif
