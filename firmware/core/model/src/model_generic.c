/* The generic jc_model_* names: one switch per call onto the double layer of the build the
 * model (or, for data-only calls, the data) was initialised with. It lives in the model
 * module because it is the model's public face: the control laws and the runtime hold a
 * jc_model_t and never name a build, so the scalar is a setting, not a link-time choice.
 * Compiled once (no JCM_SCALAR) with ordinary code generation: the fixed build's
 * integer-only rule applies to its own objects, not to this switch. */
#include "jaco/core_math.h"
#include "jaco/model.h"

/* What an unknown scalar is stored as: no case of any switch below. */
#define JC_MODEL__SCALAR_NONE ((jc_model_scalar_t)255)

static void nan_fill(double *x, unsigned n) {
  const double nan = jcu_nan();
  for (unsigned i = 0; i < n; ++i) x[i] = nan;
}

/* A model call whose data belongs to another scalar (or neither was initialised) would
 * read one union member through another: refuse it with NaN, which every caller's
 * finiteness check turns into a fault. */
static bool same_scalar(const jc_model_t *m, jc_model_data_t *d) {
  if (m->scalar == d->scalar) return true;
  d->n_mismatch++;
  return false;
}

const char *jc_model_scalar_name(jc_model_scalar_t s) {
  switch (s) {
    case JC_MODEL_SCALAR_DOUBLE: return "double";
    case JC_MODEL_SCALAR_FLOAT: return "float";
    case JC_MODEL_SCALAR_FIXED: return "fixed";
  }
  return NULL;
}

static bool str_eq(const char *a, const char *b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

bool jc_model_scalar_parse(const char *name, jc_model_scalar_t *out) {
  static const jc_model_scalar_t all[] = {JC_MODEL_SCALAR_DOUBLE, JC_MODEL_SCALAR_FLOAT, JC_MODEL_SCALAR_FIXED};
  if (name == NULL || out == NULL) return false;
  for (unsigned i = 0; i < sizeof(all) / sizeof(all[0]); ++i) {
    if (str_eq(name, jc_model_scalar_name(all[i]))) {
      *out = all[i];
      return true;
    }
  }
  return false;
}

jcm_status_t jc_model_init(jc_model_t *m, jc_model_scalar_t scalar, const jcm_payload_t *payload) {
  if (m == NULL) return JCM_ERR_NULL;
  m->scalar = scalar;
  switch (scalar) {
    case JC_MODEL_SCALAR_DOUBLE: return jcm_d_dbl_init(&m->u.d, payload);
    case JC_MODEL_SCALAR_FLOAT: return jcm_f_dbl_init(&m->u.f, payload);
    case JC_MODEL_SCALAR_FIXED: return jcm_x_dbl_init(&m->u.x, payload);
  }
  m->scalar = JC_MODEL__SCALAR_NONE;
  return JCM_ERR_BAD_ARG;
}

jcm_status_t jc_model_set_payload(jc_model_t *m, const jcm_payload_t *payload) {
  if (m == NULL) return JCM_ERR_NULL;
  switch (m->scalar) {
    case JC_MODEL_SCALAR_DOUBLE: return jcm_d_dbl_set_payload(&m->u.d, payload);
    case JC_MODEL_SCALAR_FLOAT: return jcm_f_dbl_set_payload(&m->u.f, payload);
    case JC_MODEL_SCALAR_FIXED: return jcm_x_dbl_set_payload(&m->u.x, payload);
  }
  return JCM_ERR_BAD_ARG;
}

void jc_model_data_reset(jc_model_data_t *d, jc_model_scalar_t scalar) {
  d->scalar = scalar;
  d->n_mismatch = 0;
  switch (scalar) {
    case JC_MODEL_SCALAR_DOUBLE: jcm_d_data_reset(&d->u.d); return;
    case JC_MODEL_SCALAR_FLOAT: jcm_f_data_reset(&d->u.f); return;
    case JC_MODEL_SCALAR_FIXED: jcm_x_data_reset(&d->u.x); return;
  }
  d->scalar = JC_MODEL__SCALAR_NONE;
}

uint32_t jc_model_saturations(const jc_model_data_t *d) {
  return d->scalar == JC_MODEL_SCALAR_FIXED ? d->u.x.n_saturations : 0u;
}

#define JC_MODEL__COUNTS(dd)                               \
  do {                                                     \
    out->n_saturations = (dd).n_saturations;               \
    out->n_not_spd = (dd).n_not_spd;                       \
    out->n_singular_orientation = (dd).n_singular_orientation; \
  } while (0)

void jc_model_counts(const jc_model_data_t *d, jc_model_counts_t *out) {
  out->n_saturations = out->n_not_spd = out->n_singular_orientation = 0u;
  out->n_mismatch = d->n_mismatch;
  switch (d->scalar) {
    case JC_MODEL_SCALAR_DOUBLE: JC_MODEL__COUNTS(d->u.d); return;
    case JC_MODEL_SCALAR_FLOAT: JC_MODEL__COUNTS(d->u.f); return;
    case JC_MODEL_SCALAR_FIXED: JC_MODEL__COUNTS(d->u.x); return;
  }
}

/* ---- data-only calls: the data's scalar ---- */
#define JC_MODEL__DATA_CALL(name, n_out, out, ...)                   \
  switch (d->scalar) {                                               \
    case JC_MODEL_SCALAR_DOUBLE: jcm_d_dbl_##name(&d->u.d, __VA_ARGS__); return; \
    case JC_MODEL_SCALAR_FLOAT: jcm_f_dbl_##name(&d->u.f, __VA_ARGS__); return;  \
    case JC_MODEL_SCALAR_FIXED: jcm_x_dbl_##name(&d->u.x, __VA_ARGS__); return;  \
  }                                                                  \
  d->n_mismatch++;                                                   \
  nan_fill(out, n_out)

void jc_model_robot_deg_to_dh_rad(jc_model_data_t *d, const double robot_deg[JC_NJ], double q_rad[JC_NJ]) {
  JC_MODEL__DATA_CALL(robot_deg_to_dh_rad, JC_NJ, q_rad, robot_deg, q_rad);
}
void jc_model_dh_rad_to_robot_deg(jc_model_data_t *d, const double q_rad[JC_NJ], double robot_deg[JC_NJ]) {
  JC_MODEL__DATA_CALL(dh_rad_to_robot_deg, JC_NJ, robot_deg, q_rad, robot_deg);
}
void jc_model_euler_xyz_to_R(jc_model_data_t *d, const double abc_rad[3], double R[9]) {
  JC_MODEL__DATA_CALL(euler_xyz_to_R, 9u, R, abc_rad, R);
}
void jc_model_R_to_euler_xyz(jc_model_data_t *d, const double R[9], double abc_rad[3]) {
  JC_MODEL__DATA_CALL(R_to_euler_xyz, 3u, abc_rad, R, abc_rad);
}
void jc_model_angle_axis_error(jc_model_data_t *d, const double R_c[9], const double R_d[9], double r[3],
                               double *theta_rad) {
  JC_MODEL__DATA_CALL(angle_axis_error, 3u, r, R_c, R_d, r, theta_rad);
  if (theta_rad != NULL) *theta_rad = jcu_nan();
}
void jc_model_quat_error(jc_model_data_t *d, const double R_c[9], const double R_d[9], double e[3]) {
  JC_MODEL__DATA_CALL(quat_error, 3u, e, R_c, R_d, e);
}

/* ---- model calls: the model's scalar, which the data must share ---- */
#define JC_MODEL__CALL(name, n_out, out, ...)                                          \
  if (same_scalar(m, d)) {                                                             \
    switch (m->scalar) {                                                               \
      case JC_MODEL_SCALAR_DOUBLE: jcm_d_dbl_##name(&m->u.d, &d->u.d, __VA_ARGS__); return; \
      case JC_MODEL_SCALAR_FLOAT: jcm_f_dbl_##name(&m->u.f, &d->u.f, __VA_ARGS__); return;  \
      case JC_MODEL_SCALAR_FIXED: jcm_x_dbl_##name(&m->u.x, &d->u.x, __VA_ARGS__); return;  \
    }                                                                                  \
    d->n_mismatch++;                                                                   \
  }                                                                                    \
  nan_fill(out, n_out)

#define JC_MODEL__STATUS_CALL(name, n_out, out, ...)                                      \
  if (same_scalar(m, d)) {                                                                \
    switch (m->scalar) {                                                                  \
      case JC_MODEL_SCALAR_DOUBLE: return jcm_d_dbl_##name(&m->u.d, &d->u.d, __VA_ARGS__); \
      case JC_MODEL_SCALAR_FLOAT: return jcm_f_dbl_##name(&m->u.f, &d->u.f, __VA_ARGS__);  \
      case JC_MODEL_SCALAR_FIXED: return jcm_x_dbl_##name(&m->u.x, &d->u.x, __VA_ARGS__);  \
    }                                                                                     \
    d->n_mismatch++;                                                                      \
  }                                                                                       \
  nan_fill(out, n_out);                                                                   \
  return JCM_ERR_BAD_ARG

void jc_model_fk(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double T_base_flange[16]) {
  if (T_base_flange == NULL) {
    /* FK with frames only (no pose out): nothing to fill on a refusal. */
    if (!same_scalar(m, d)) return;
    switch (m->scalar) {
      case JC_MODEL_SCALAR_DOUBLE: jcm_d_dbl_fk(&m->u.d, &d->u.d, q, NULL); return;
      case JC_MODEL_SCALAR_FLOAT: jcm_f_dbl_fk(&m->u.f, &d->u.f, q, NULL); return;
      case JC_MODEL_SCALAR_FIXED: jcm_x_dbl_fk(&m->u.x, &d->u.x, q, NULL); return;
    }
    d->n_mismatch++;
    return;
  }
  JC_MODEL__CALL(fk, 16u, T_base_flange, q, T_base_flange);
}
void jc_model_jacobian(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], jcm_frame_t frame,
                       double J[JC_NJ * JC_NJ]) {
  JC_MODEL__CALL(jacobian, JC_NJ * JC_NJ, J, q, frame, J);
}
void jc_model_jdot_qd(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                      double jdqd[JC_NJ]) {
  JC_MODEL__CALL(jdot_qd, JC_NJ, jdqd, q, qd, jdqd);
}
void jc_model_rnea(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                   const double qdd[JC_NJ], double tau_Nm[JC_NJ]) {
  JC_MODEL__CALL(rnea, JC_NJ, tau_Nm, q, qd, qdd, tau_Nm);
}
void jc_model_gravity(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double g_Nm[JC_NJ]) {
  JC_MODEL__CALL(gravity, JC_NJ, g_Nm, q, g_Nm);
}
void jc_model_coriolis(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], const double qd[JC_NJ],
                       double c_Nm[JC_NJ]) {
  JC_MODEL__CALL(coriolis, JC_NJ, c_Nm, q, qd, c_Nm);
}
void jc_model_mass_matrix(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ], double M[JC_NJ * JC_NJ]) {
  JC_MODEL__CALL(mass_matrix, JC_NJ * JC_NJ, M, q, M);
}
jcm_status_t jc_model_forward_dynamics(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                                       const double qd[JC_NJ], const double tau_Nm[JC_NJ], double qdd[JC_NJ]) {
  JC_MODEL__STATUS_CALL(forward_dynamics, JC_NJ, qdd, q, qd, tau_Nm, qdd);
}
jcm_status_t jc_model_task_inertia(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                                   double Lambda[JC_NJ * JC_NJ]) {
  JC_MODEL__STATUS_CALL(task_inertia, JC_NJ * JC_NJ, Lambda, q, Lambda);
}
jcm_status_t jc_model_dyn_pinv(const jc_model_t *m, jc_model_data_t *d, const double q[JC_NJ],
                               double Jv_pinv[JC_NJ * 3]) {
  JC_MODEL__STATUS_CALL(dyn_pinv, JC_NJ * 3u, Jv_pinv, q, Jv_pinv);
}
