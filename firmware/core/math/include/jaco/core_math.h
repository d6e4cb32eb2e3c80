/* Core math: the scalar helpers every core module shares (prefix jcu_, pure functions,
 * output first). Freestanding C11, no libm: the core links no math library, and libm is not
 * bit-portable between glibc and newlib (docs/cortex-m.md).
 *
 *   JC_PI, JC_DEG2RAD, JC_RAD2DEG      constants (double)
 *   jcu_is_finite, jcu_is_finite_f     NaN/inf test without libm
 *   jcu_abs                            |x| (NaN stays NaN)
 *   jcu_all_finite                     every element of a vector finite
 *   jcu_nan                            a quiet NaN (for results that must stay bad)
 *   jcu_sqrt                           square root (the model's double build uses it too)
 *   jcu_wrap_pi                        angle difference into (-pi, pi]
 *   jcu_chol_factor, jcu_chol_solve    Cholesky of a small SPD matrix and its solve
 *
 * The model (jaco/model.h) keeps scalar-generic kernels for its float and fixed-point
 * builds; its double build takes sqrt and Cholesky from here, so the double model and the
 * controllers run the same code. */
#ifndef JACO_CORE_MATH_H
#define JACO_CORE_MATH_H

#include <stdbool.h>
#include <stddef.h>

#define JC_PI 3.14159265358979323846
#define JC_DEG2RAD (JC_PI / 180.0) /* rad per degree */
#define JC_RAD2DEG (180.0 / JC_PI) /* degrees per rad */

/* True unless x is NaN or +-inf: x - x is NaN exactly for those (no libm, no classify). */
static inline bool jcu_is_finite(double x) { return (x - x) == 0.0; }
/* The same for a float (no promotion to double: soft-float double on an M4F). */
static inline bool jcu_is_finite_f(float x) { return (x - x) == 0.0f; }

/* |x| without libm's fabs (NaN stays NaN: it compares false). Out of line, like jcu_nan:
 * the model's fixed build includes this header with -mgeneral-regs-only. */
double jcu_abs(double x);

/* True if every one of the n elements is finite (true for n == 0). */
bool jcu_all_finite(const double *v, size_t n);

/* A quiet NaN (0x7FF8000000000000). Out of line: the model's fixed build includes this
 * header with -mgeneral-regs-only, where no inline function may return a double. */
double jcu_nan(void);

/* sqrt(x) for x > 0 (Newton from an exponent-halved seed, 4 steps: the result of the
 * model's double build, within 1 ulp of the correctly rounded root for normal x);
 * 0 for x <= 0, NaN for NaN, +inf for +inf. */
double jcu_sqrt(double x);

/* a wrapped into (-pi, pi] by whole turns (a - 2 pi, a + 2 pi, ... exactly as written up to
 * 1024 turns; beyond, first reduced by a whole number of turns); meant for differences of
 * angles. NaN or +-inf in, or |a| above 4e18 rad: NaN out (never a hang). */
double jcu_wrap_pi(double a);

/* L L^T = A + l2 I for a symmetric n x n A (row-major, only the lower triangle read);
 * L (n x n, row-major) gets the lower factor and zeros above. False if a pivot is not
 * positive and finite (A + l2 I not SPD); L is then partly written. */
bool jcu_chol_factor(double *L, const double *A, unsigned n, double l2);

/* Solves L L^T X = B in place for the nrhs columns of B (n x nrhs, row-major), L from
 * jcu_chol_factor. */
void jcu_chol_solve(double *B, const double *L, unsigned n, unsigned nrhs);

#endif
