/* Teleoperation: the device sample read as a twist (eq 6.1, eq 6.2, dead band, age). */
#include "jaco/core_math.h"
#include "teleop_internal.h"

double jc_tp_axis_scale(const jc_tp_cfg *c, double s, double out_max, uint32_t *flags) {
  const double sm = c->input_range, db = c->dead_band * sm;
  double mag = s < 0.0 ? -s : s;
  if (mag > sm) {
    mag = sm;
    *flags |= JC_TP_F_SATURATED;
  }
  if (mag <= db) {
    /* Only a deflection the band swallowed is worth a flag; a device at rest is not. */
    if (mag > 0.0) *flags |= JC_TP_F_DEADBAND;
    return 0.0;
  }
  /* Rescaled so the output leaves the band at 0 (no step) and still reaches out_max. */
  const double out = (mag - db) / (sm - db) * out_max;
  return s < 0.0 ? -out : out;
}

uint32_t jc_tp_scale(const jc_tp_cfg *c, const int32_t axis[JC_TP_NAXES], double twist[6]) {
  uint32_t flags = 0u;
  for (unsigned i = 0; i < 6u; ++i) {
    /* int32 -> double is exact: INT32_MIN and INT32_MAX need no care beyond the clamp. */
    const double s = (double)axis[c->map[i]] * (double)c->sign[i];
    twist[i] = jc_tp_axis_scale(c, s, i < 3u ? c->v_max_m_s : c->w_max_rad_s, &flags);
  }
  return flags;
}

bool jc_tp_input_fresh(const jc_tp_cfg *c, const jc_tp_input *in, int64_t now_ns) {
  if (in == NULL || !in->connected) return false;
  /* The difference of two int64 fits a uint64 when taken from the larger one: no
   * overflow whatever the clocks say. */
  const uint64_t max_age = (uint64_t)c->input_max_age_ns;
  const uint64_t d = now_ns >= in->t_ns ? (uint64_t)now_ns - (uint64_t)in->t_ns
                                        : (uint64_t)in->t_ns - (uint64_t)now_ns;
  return d <= max_age;
}
