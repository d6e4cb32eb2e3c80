/* Cholesky factorization and solve of jaco/core_math.h (row by row). Every entry is
 * (A_ij - sum_{k<j} L_ik L_jk) / L_jj with k ascending, the order the model's scalar-generic
 * kernel uses too, so its float and fixed builds follow the same arithmetic. */
#include "jaco/core_math.h"

bool jcu_chol_factor(double *L, const double *A, unsigned n, double l2) {
  for (unsigned i = 0; i < n * n; ++i) L[i] = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    for (unsigned j = 0; j <= i; ++j) {
      double s = A[n * i + j];
      if (i == j) s += l2; /* damping before the products, as (A + l2 I)_ii */
      for (unsigned k = 0; k < j; ++k) s -= L[n * i + k] * L[n * j + k];
      if (i == j) {
        if (!(s > 0.0) || !jcu_is_finite(s)) return false;
        L[n * i + i] = jcu_sqrt(s);
      } else {
        L[n * i + j] = s / L[n * j + j];
      }
    }
  }
  return true;
}

void jcu_chol_solve(double *B, const double *L, unsigned n, unsigned nrhs) {
  for (unsigned c = 0; c < nrhs; ++c) {
    /* L y = b, then L^T x = y, both in place in column c */
    for (unsigned i = 0; i < n; ++i) {
      double t = B[nrhs * i + c];
      for (unsigned k = 0; k < i; ++k) t -= L[n * i + k] * B[nrhs * k + c];
      B[nrhs * i + c] = t / L[n * i + i];
    }
    for (unsigned i = n; i-- > 0;) {
      double t = B[nrhs * i + c];
      for (unsigned k = i + 1; k < n; ++k) t -= L[n * k + i] * B[nrhs * k + c];
      B[nrhs * i + c] = t / L[n * i + i];
    }
  }
}
