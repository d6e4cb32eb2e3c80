/* The firmware-facing generic names (jc_model_*) from C, in each scalar chosen at run time:
   the peers.md reference state must come out within the build's tolerance; a model and a
   data of different scalars, or an unknown scalar, must give NaN and count, never a value. */
#include <math.h>
#include <stdio.h>

#include "jaco/model.h"

static int check_scalar(jc_model_scalar_t s, double tol_Nm) {
  static jc_model_t m;
  static jc_model_data_t d;
  const jcm_payload_t none = {0.0, {0.0, 0.0, 0.0}};
  if (jc_model_init(&m, s, &none) != JCM_OK) return 1;
  jc_model_data_reset(&d, s);
  const double q[6] = {0.3, -0.5, 0.7, 1.1, -0.4, 0.9}, qd[6] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6},
               qdd[6] = {0.5, 0.4, -0.3, 0.2, -0.1, 0.6};
  const double tau_ref[6] = {0.070505, 5.183596, 5.191902, 0.801055, 0.456588, -0.018919};
  const double g_ref[6] = {0, 5.071131, 5.232393, 0.808746, 0.462636, -0.019408};
  double tau[6], g[6], c[6], M[36], qa[6], T[16];
  jc_model_rnea(&m, &d, q, qd, qdd, tau);
  jc_model_gravity(&m, &d, q, g);
  jc_model_coriolis(&m, &d, q, qd, c);
  jc_model_mass_matrix(&m, &d, q, M);
  jc_model_fk(&m, &d, q, T);
  int bad = 0;
  for (int i = 0; i < 6; ++i) {
    if (fabs(tau[i] - tau_ref[i]) > tol_Nm || fabs(g[i] - g_ref[i]) > tol_Nm) {
      printf("joint %d: tau %.7f (ref %.6f), g %.7f (ref %.6f)\n", i + 1, tau[i], tau_ref[i], g[i], g_ref[i]);
      ++bad;
    }
  }
  /* forward dynamics of the reference torque gives back qdd */
  if (jc_model_forward_dynamics(&m, &d, q, qd, tau, qa) != JCM_OK) ++bad;
  for (int i = 0; i < 6; ++i)
    if (fabs(qa[i] - qdd[i]) > 200 * tol_Nm) {
      printf("qdd[%d] %.6f vs %.6f\n", i, qa[i], qdd[i]);
      ++bad;
    }
  if (T[15] != 1.0) ++bad;
  jc_model_counts_t n;
  jc_model_counts(&d, &n);
  if (n.n_saturations != 0u || n.n_mismatch != 0u || jc_model_saturations(&d) != 0u) ++bad;
  printf("%s: %d mismatches\n", jc_model_scalar_name(s), bad);
  return bad;
}

/* Data of another scalar than the model: NaN out, counted; unknown scalars refused. */
static int check_refusals(void) {
  static jc_model_t m;
  static jc_model_data_t d;
  int bad = 0;
  const double q[6] = {0.3, -0.5, 0.7, 1.1, -0.4, 0.9};
  double g[6], L[36];
  jc_model_init(&m, JC_MODEL_SCALAR_DOUBLE, NULL);
  jc_model_data_reset(&d, JC_MODEL_SCALAR_FIXED);
  jc_model_gravity(&m, &d, q, g);
  for (int i = 0; i < 6; ++i)
    if (!isnan(g[i])) ++bad;
  if (jc_model_task_inertia(&m, &d, q, L) != JCM_ERR_BAD_ARG || !isnan(L[0])) ++bad;
  jc_model_counts_t n;
  jc_model_counts(&d, &n);
  if (n.n_mismatch != 2u) ++bad;
  if (jc_model_init(&m, (jc_model_scalar_t)7, NULL) != JCM_ERR_BAD_ARG) ++bad;
  jc_model_data_reset(&d, (jc_model_scalar_t)7);
  double qr[6];
  const double deg[6] = {0, 0, 0, 0, 0, 0};
  jc_model_robot_deg_to_dh_rad(&d, deg, qr);
  if (!isnan(qr[0])) ++bad;
  jc_model_scalar_t s = JC_MODEL_SCALAR_DOUBLE;
  if (!jc_model_scalar_parse("fixed", &s) || s != JC_MODEL_SCALAR_FIXED) ++bad;
  if (jc_model_scalar_parse("fixe", &s) || jc_model_scalar_parse("", &s) || s != JC_MODEL_SCALAR_FIXED) ++bad;
  if (jc_model_scalar_name((jc_model_scalar_t)3) != NULL) ++bad;
  if (jc_model_scalar_name((jc_model_scalar_t)0) == NULL) ++bad; /* 0 is double */
  printf("refusals: %d mismatches\n", bad);
  return bad;
}

int main(void) {
  int bad = check_scalar(JC_MODEL_SCALAR_DOUBLE, 5e-7);
  bad += check_scalar(JC_MODEL_SCALAR_FLOAT, 1e-5);
  bad += check_scalar(JC_MODEL_SCALAR_FIXED, 1e-4);
  bad += check_refusals();
  return bad == 0 ? 0 : 1;
}
