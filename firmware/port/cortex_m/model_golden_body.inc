/* One build's pass over the golden states (included by model_golden.c with GS = prefix
   letter, GR = scalar, GIN(raw) = the build's value of a Q20 integer). */
#define GCAT_(a, b, c) a##b##c
#define GCAT(a, b, c) GCAT_(a, b, c)
#define GF(name) GCAT(jcm_, GS, _##name)

static int GCAT(golden_, GS, _run)(jcm_golden_emit_fn emit, void *ctx) {
  GF(model_t) m;
  GF(data_t) d;
  if (GF(init)(&m) != JCM_OK) return -1;
  GF(data_reset)(&d);
  /* a payload, so set_payload is part of the golden set */
  const GR pcom[3] = {GIN(10486), GIN(-5243), GIN(83886)}; /* (0.01, -0.005, 0.08) m */
  if (GF(set_payload)(&m, GIN(524288), pcom) != JCM_OK) return -1; /* 0.5 kg */
  uint32_t seed = 0x1234567u;
  int lines = 0;
  for (int s = 0; s < JCM_GOLDEN_STATES; ++s) {
    GR q[6], qd[6], qdd[6], deg[6];
    for (int i = 0; i < 6; ++i) {
      q[i] = GIN(lcg_range(&seed, 3294198));                              /* +-pi */
      qd[i] = GIN(lcg_range(&seed, i < 3 ? 1336000 : 2232000));          /* no-load speed */
      qdd[i] = GIN(lcg_range(&seed, 5242880));                            /* +-5 rad/s^2 */
      deg[i] = GIN(lcg_range(&seed, (int32_t)720 << 20));                 /* +-720 deg */
    }
    line_t L;
    line_begin(&L, GCAT_STR(GS), s);
    GR T[16], J[36], v[6], M[36], qa[6], e3[3], R2[9], th, Jp[18];
    GF(fk)(&m, &d, q, T);
    PUT(&L, T, 12);
    GF(jacobian)(&m, &d, q, JCM_FRAME_BASE, J);
    PUT(&L, J, 36);
    GF(jacobian)(&m, &d, q, JCM_FRAME_FLANGE, J);
    PUT(&L, J + 18, 18);
    GF(jdot_qd)(&m, &d, q, qd, v);
    PUT(&L, v, 6);
    GF(rnea)(&m, &d, q, qd, qdd, v);
    PUT(&L, v, 6);
    GR tau[6];
    memcpy(tau, v, sizeof tau);
    GF(gravity)(&m, &d, q, v);
    PUT(&L, v, 6);
    GF(coriolis)(&m, &d, q, qd, v);
    PUT(&L, v, 6);
    GF(mass_matrix)(&m, &d, q, M);
    for (int r = 0; r < 6; ++r) PUT(&L, &M[6 * r + r], 6 - r);
    line_u32(&L, (uint32_t)GF(forward_dynamics)(&m, &d, q, qd, tau, qa));
    PUT(&L, qa, 6);
    line_u32(&L, (uint32_t)GF(dyn_pinv)(&m, &d, q, Jp));
    PUT(&L, Jp, 18);
    GR Rf[9] = {T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]};
    GF(R_to_euler_xyz)(&d, Rf, e3);
    PUT(&L, e3, 3);
    GR eo[3] = {GIN(314573), GIN(-209715), GIN(104858)}; /* (0.3, -0.2, 0.1) rad */
    GF(euler_xyz_to_R)(&d, eo, R2);
    PUT(&L, R2, 9);
    GF(angle_axis_error)(&d, Rf, R2, e3, &th);
    PUT(&L, e3, 3);
    PUT(&L, &th, 1);
    GF(quat_error)(&d, Rf, R2, e3);
    PUT(&L, e3, 3);
    GF(robot_deg_to_dh_rad)(&d, deg, v);
    PUT(&L, v, 6);
    GF(dh_rad_to_robot_deg)(&d, q, v);
    PUT(&L, v, 6);
    line_u32(&L, d.n_saturations);
    line_u32(&L, d.n_not_spd);
    emit(ctx, L.buf);
    ++lines;
  }
  return lines;
}

#undef GF
#undef GCAT
#undef GCAT_
