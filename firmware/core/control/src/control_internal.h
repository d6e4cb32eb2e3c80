/* Shared between the control sources (not installed). */
#ifndef JACO_CONTROL_INTERNAL_H
#define JACO_CONTROL_INTERNAL_H

#include <stdint.h>
#include <string.h>

#include "jaco/control.h"

extern const jc_controller_ops jc_ctrl_ops_ct_joint_pd;
extern const jc_controller_ops jc_ctrl_ops_hold;
extern const jc_trajectory_ops jc_traj_ops_hold;
extern const jc_trajectory_ops jc_traj_ops_sinusoid;

static inline bool jc_ctrl_is_finite(double x) { return (x - x) == 0.0; }

static inline bool jc_ctrl_finite(const double *v, unsigned n) {
  for (unsigned i = 0; i < n; ++i)
    if (!jc_ctrl_is_finite(v[i])) return false;
  return true;
}

static inline double jc_ctrl_nan(void) {
  const uint64_t bits = 0x7FF8000000000000ull;
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

#endif
