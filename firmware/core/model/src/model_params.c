/*
 * Model constants: the classic DH table (thesis Tables 3.1-3.3, eq 3.4) and the augmented-link
 * dynamic parameters (Table B.1), as compile-time constants of the build's scalar (integer
 * literals in the fixed build), plus the payload fold into link 6.
 */
#include "model_scalar.h"

/* Table 3.1 (m) */
#define D1 0.2755
#define D2 0.4100
#define E2 0.0098
#define D3 0.2073
#define D4 0.0741
#define D5 0.0741
#define D6 0.1600
/* Table 3.2: aa = pi/6, sa / s2a = sin(pi/6) / sin(pi/3) = 1/sqrt(3). */
#define SA_OVER_S2A 0.57735026918962576451
#define D4B (D3 + D5 * SA_OVER_S2A)
#define D5B (D4 * SA_OVER_S2A + D5 * SA_OVER_S2A)
#define D6B (D5 * SA_OVER_S2A + D6)
#define COS_PI3 0.5
#define SIN_PI3 0.86602540378443864676

/* Table 3.3 read as classic DH rows (alpha_i, a_i, d_i, theta_i = q_i) with eq 3.4:
   alpha = pi/2, pi, pi/2, pi/3, pi/3, pi. */
static const jr k_dh_a[JC_NJ] = {JR_C(0.0), JR_C(D2), JR_C(0.0), JR_C(0.0), JR_C(0.0), JR_C(0.0)};
static const jr k_dh_d[JC_NJ] = {JR_C(D1), JR_C(0.0), JR_C(-E2), JR_C(-D4B), JR_C(-D5B), JR_C(-D6B)};
static const jr k_cos_alpha[JC_NJ] = {JR_C(0.0), JR_C(-1.0), JR_C(0.0), JR_C(COS_PI3), JR_C(COS_PI3), JR_C(-1.0)};
static const jr k_sin_alpha[JC_NJ] = {JR_C(1.0), JR_C(0.0), JR_C(1.0), JR_C(SIN_PI3), JR_C(SIN_PI3), JR_C(0.0)};

/* Table B.1: augmented links (link + actuator + rings), COM and inertia about the COM in DH
   frame i; products of inertia are tensor entries (used as printed). */
static const jr k_mass[JC_NJ] = {JR_C(0.767664), JR_C(0.99571300239), JR_C(0.79668391394),
                                  JR_C(0.41737), JR_C(0.41737), JR_C(1.07541)};
static const jr k_com[JC_NJ][3] = {
    {JR_C(-0.000063842137053), JR_C(-0.0958711563339924), JR_C(0.002424491386880)},
    {JR_C(-0.322594959701929), JR_C(0.000022679833280), JR_C(0.014126962029412)},
    {JR_C(0.000026085587226), JR_C(-0.001675695131239), JR_C(-0.017063936999105)},
    {JR_C(-0.035652445675323), JR_C(-0.000016695497999), JR_C(0.019913097690161)},
    {JR_C(-0.022530478339697), JR_C(0.000016695497999), JR_C(0.023535326664142)},
    {JR_C(-0.004633704633582), JR_C(0.000013801061921), JR_C(-0.106251253568406)}};
/* xx yy zz xy xz yz */
static const jr k_inertia[JC_NJ][6] = {
    {JR_C(0.002231083822876), JR_C(0.000620733840723), JR_C(0.002398007441187),
     JR_C(0.000006815637176), JR_C(-0.000019787600863), JR_C(-0.000306288710418)},
    {JR_C(0.004162524943115), JR_C(0.025495429281017), JR_C(0.021736935450151),
     JR_C(-0.000000552736891), JR_C(-0.001487468585390), JR_C(-0.000000277011102)},
    {JR_C(0.002861254222538), JR_C(0.002738656386387), JR_C(0.000351242752544),
     JR_C(0.000000402773293), JR_C(0.000000566406981), JR_C(-0.000344659168888)},
    {JR_C(0.708476728234e-03), JR_C(0.740496291632e-03), JR_C(0.178193295188e-03),
     JR_C(0.008271643300e-03), JR_C(0.112833961462e-03), JR_C(0.000494273498e-03)},
    {JR_C(0.827477604255e-03), JR_C(0.852081770282e-03), JR_C(0.170777897817e-03),
     JR_C(0.008281078147e-03), JR_C(-0.101690165377e-03), JR_C(-0.000054222717e-03)},
    {JR_C(0.004833755945304), JR_C(0.004841503493061), JR_C(0.000199821519482),
     JR_C(0.000004331179432), JR_C(0.000361596139440), JR_C(-0.000002455131406)}};

/* Product of two model constants; the fixed build keeps a private counter (init has no data). */
static jr pmul(jr a, jr b, uint32_t *nsat) {
#if JR_IS_FIXED
  return jx_mul(a, b, nsat);
#else
  (void)nsat;
  return a * b;
#endif
}

/* m c, and the inertia about the frame origin I_O = I_C + m (|c|^2 1 - c c^T). */
static void update_first_moment(jcm_model *m, int i, uint32_t *nsat) {
  const jr *c = m->com_m[i];
  const jr mi = m->mass_kg[i];
  for (int k = 0; k < 3; ++k) m->mass_com_kgm[i][k] = pmul(mi, c[k], nsat);
  static const int ia[3] = {0, 0, 1}, ib[3] = {1, 2, 2};
  for (int e = 0; e < 3; ++e) {
    const int a1 = (e + 1) % 3, a2 = (e + 2) % 3;
    m->inertia_origin_kgm2[i][e] = m->inertia_com_kgm2[i][e] + pmul(mi, pmul(c[a1], c[a1], nsat) + pmul(c[a2], c[a2], nsat), nsat);
    m->inertia_origin_kgm2[i][3 + e] = m->inertia_com_kgm2[i][3 + e] - pmul(mi, pmul(c[ia[e]], c[ib[e]], nsat), nsat);
  }
}

jcm_status_t JCM_N(init)(jcm_model *m) {
  if (m == NULL) return JCM_ERR_NULL;
  memset(m, 0, sizeof *m);
  uint32_t nsat = 0;
  for (int i = 0; i < JC_NJ; ++i) {
    m->dh_a_m[i] = k_dh_a[i];
    m->dh_d_m[i] = k_dh_d[i];
    m->dh_cos_alpha[i] = k_cos_alpha[i];
    m->dh_sin_alpha[i] = k_sin_alpha[i];
    m->mass_kg[i] = k_mass[i];
    for (int k = 0; k < 3; ++k) m->com_m[i][k] = k_com[i][k];
    for (int k = 0; k < 6; ++k) m->inertia_com_kgm2[i][k] = k_inertia[i][k];
    update_first_moment(m, i, &nsat);
  }
  m->link6_mass_kg = k_mass[5];
  for (int k = 0; k < 3; ++k) m->link6_com_m[k] = k_com[5][k];
  for (int k = 0; k < 6; ++k) m->link6_inertia_com_kgm2[k] = k_inertia[5][k];
  m->gravity_mps2 = JR_C(9.81);
  return nsat == 0 ? JCM_OK : JCM_ERR_RANGE;
}

jcm_status_t JCM_N(set_payload)(jcm_model *m, jr mass_kg, const jr com_flange_m[3]) {
  if (m == NULL || com_flange_m == NULL) return JCM_ERR_NULL;
  if (!(mass_kg >= JZERO && mass_kg <= JR_C(JCM_PAYLOAD_MAX_KG))) return JCM_ERR_BAD_PAYLOAD;
  for (int k = 0; k < 3; ++k)
    if (!(com_flange_m[k] >= JR_C(-0.5) && com_flange_m[k] <= JR_C(0.5))) return JCM_ERR_BAD_PAYLOAD;
  uint32_t nsat = 0;
  uint32_t *ns = &nsat;
  /* Combined link 6: mass, COM, and inertia about the new COM (parallel-axis theorem, the
     payload a point mass): I = I6 + m6 (|d6|^2 1 - d6 d6^T) + mp (|dp|^2 1 - dp dp^T). */
  jr m6 = m->link6_mass_kg, mp = mass_kg;
#if JR_IS_FIXED
  jr mt = jx_add(m6, mp, ns);
#else
  jr mt = m6 + mp;
#endif
  jr c[3], d6[3], dp[3];
  for (int k = 0; k < 3; ++k) {
#if JR_IS_FIXED
    int64_t num = (int64_t)m6 * m->link6_com_m[k] + (int64_t)mp * com_flange_m[k];
    jr mc = jx_round(num, ns);
    c[k] = jm_div(mc, mt, ns);
    d6[k] = jx_sub(m->link6_com_m[k], c[k], ns);
    dp[k] = jx_sub(com_flange_m[k], c[k], ns);
#else
    c[k] = (m6 * m->link6_com_m[k] + mp * com_flange_m[k]) / mt;
    d6[k] = m->link6_com_m[k] - c[k];
    dp[k] = com_flange_m[k] - c[k];
#endif
  }
  /* Tensor entries: diagonal gets m (|d|^2 - d_k^2), off-diagonal -m d_a d_b. */
  static const int ia[6] = {0, 1, 2, 0, 0, 1}, ib[6] = {0, 1, 2, 1, 2, 2};
  for (int e = 0; e < 6; ++e) {
    jr add6, addp;
    if (e < 3) {
      int a1 = (e + 1) % 3, a2 = (e + 2) % 3;
      add6 = pmul(m6, pmul(d6[a1], d6[a1], ns) + pmul(d6[a2], d6[a2], ns), ns);
      addp = pmul(mp, pmul(dp[a1], dp[a1], ns) + pmul(dp[a2], dp[a2], ns), ns);
    } else {
      add6 = pmul(m6, pmul(d6[ia[e]], d6[ib[e]], ns), ns);
      addp = pmul(mp, pmul(dp[ia[e]], dp[ib[e]], ns), ns);
      add6 = -add6;
      addp = -addp;
    }
    m->inertia_com_kgm2[5][e] = m->link6_inertia_com_kgm2[e] + add6 + addp;
  }
  m->mass_kg[5] = mt;
  for (int k = 0; k < 3; ++k) m->com_m[5][k] = c[k];
  update_first_moment(m, 5, ns);
  m->payload_mass_kg = mass_kg;
  for (int k = 0; k < 3; ++k) m->payload_com_flange_m[k] = com_flange_m[k];
  return nsat == 0 ? JCM_OK : JCM_ERR_RANGE;
}

void JCM_N(data_reset)(jcm_data *d) {
  if (d != NULL) memset(d, 0, sizeof *d);
}
