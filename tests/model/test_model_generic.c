/* The firmware-facing generic names (jc_model_*) from C, in the build JC_MODEL_SCALAR selects:
   the peers.md reference state must come out within the build's tolerance. */
#include <math.h>
#include <stdio.h>

#include "jaco/model.h"

#ifndef TOL_NM
#error "TOL_NM comes from CMake"
#endif

int main(void) {
  static jc_model_t m;
  static jc_model_data_t d;
  const jcm_payload_t none = {0.0, {0.0, 0.0, 0.0}};
  if (jc_model_init(&m, &none) != JCM_OK) return 1;
  jc_model_data_reset(&d);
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
    if (fabs(tau[i] - tau_ref[i]) > TOL_NM || fabs(g[i] - g_ref[i]) > TOL_NM) {
      printf("joint %d: tau %.7f (ref %.6f), g %.7f (ref %.6f)\n", i + 1, tau[i], tau_ref[i], g[i], g_ref[i]);
      ++bad;
    }
  }
  /* forward dynamics of the reference torque gives back qdd */
  if (jc_model_forward_dynamics(&m, &d, q, qd, tau, qa) != JCM_OK) ++bad;
  for (int i = 0; i < 6; ++i)
    if (fabs(qa[i] - qdd[i]) > 200 * TOL_NM) {
      printf("qdd[%d] %.6f vs %.6f\n", i, qa[i], qdd[i]);
      ++bad;
    }
  if (T[15] != 1.0) ++bad;
  printf("%s: %d mismatches\n", JC_MODEL_SCALAR == JC_MODEL_SCALAR_FIXED ? "fixed" : JC_MODEL_SCALAR == JC_MODEL_SCALAR_FLOAT ? "float" : "double", bad);
  return bad == 0 && d.n_saturations == 0 ? 0 : 1;
}
