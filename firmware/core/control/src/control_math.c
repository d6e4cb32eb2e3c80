/* sin/cos without libm: the core may not link libm (freestanding builds).
 * Reduction x = k pi/2 + r with pi/2 split in two parts (Cody-Waite: the first
 * part has 33 significant bits, so k * part1 is exact for |k| < 2^20), then
 * Taylor kernels on |r| <= pi/4, whose first dropped terms are below 5e-17. */
#include <stdint.h>
#include <string.h>

#include "jaco/control.h"

#define PIO2_HI 1.57079632673412561417e+00 /* first 33 bits of pi/2 */
#define PIO2_LO 6.07710050650619224932e-11 /* pi/2 - PIO2_HI */
#define TWO_OVER_PI 6.36619772367581382433e-01

static double ksin(double r) {
  double r2 = r * r;
  /* r - r^3/3! + ... + r^15/15! (Horner) */
  double p = -7.6471637318198164759e-13;     /* -1/15! */
  p = p * r2 + 1.6059043836821614599e-10;    /* 1/13! */
  p = p * r2 - 2.5052108385441718775e-08;    /* -1/11! */
  p = p * r2 + 2.7557319223985890653e-06;    /* 1/9! */
  p = p * r2 - 1.9841269841269841270e-04;    /* -1/7! */
  p = p * r2 + 8.3333333333333333333e-03;    /* 1/5! */
  p = p * r2 - 1.6666666666666666667e-01;    /* -1/3! */
  return r + r * r2 * p;
}

static double kcos(double r) {
  double r2 = r * r;
  /* 1 - r^2/2! + ... + r^16/16! */
  double p = 4.7794773323873852974e-14;      /* 1/16! */
  p = p * r2 - 1.1470745597729724714e-11;    /* -1/14! */
  p = p * r2 + 2.0876756987868098979e-09;    /* 1/12! */
  p = p * r2 - 2.7557319223985890653e-07;    /* -1/10! */
  p = p * r2 + 2.4801587301587301587e-05;    /* 1/8! */
  p = p * r2 - 1.3888888888888888889e-03;    /* -1/6! */
  p = p * r2 + 4.1666666666666666667e-02;    /* 1/4! */
  p = p * r2 - 0.5;
  return 1.0 + r2 * p;
}

/* Quiet NaN from its bit pattern (no libm, no division by zero). */
static double nan_value(void) {
  const uint64_t bits = 0x7FF8000000000000ull;
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

/* Quadrant k and remainder r of x = k pi/2 + r. */
static double reduce(double x, unsigned *quadrant) {
  double kf = x * TWO_OVER_PI;
  int64_t k = (int64_t)(kf >= 0.0 ? kf + 0.5 : kf - 0.5);
  double kd = (double)k;
  *quadrant = (unsigned)((uint64_t)k & 3u);
  return (x - kd * PIO2_HI) - kd * PIO2_LO;
}

double jc_sin(double x) {
  if (!((x - x) == 0.0) || x > 1e9 || x < -1e9) return nan_value();
  unsigned q;
  double r = reduce(x, &q);
  switch (q) {
    case 0: return ksin(r);
    case 1: return kcos(r);
    case 2: return -ksin(r);
    default: return -kcos(r);
  }
}

double jc_cos(double x) {
  if (!((x - x) == 0.0) || x > 1e9 || x < -1e9) return nan_value();
  unsigned q;
  double r = reduce(x, &q);
  switch (q) {
    case 0: return kcos(r);
    case 1: return -ksin(r);
    case 2: return -kcos(r);
    default: return ksin(r);
  }
}
