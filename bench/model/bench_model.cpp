// Model benchmark: ns per call of FK, Jacobian, RNEA, M, g, C qd and forward dynamics in the
// double, float32 and fixed builds, side by side with Orocos KDL and Pinocchio on the same
// model (when built with JACO_BENCH_PEERS; bench/model/run.sh installs them). Prints ratios.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

#include "bench_common.hpp"
#include "jaco/model.h"

namespace bench {

const DhLink* jaco_links() {
  static DhLink L[6];
  static bool done = false;
  if (!done) {
    // Take the constants from the double model itself so every peer runs the same numbers.
    jcm_d_model_t m;
    jcm_d_init(&m);
    const double al[6] = {M_PI / 2, M_PI, M_PI / 2, M_PI / 3, M_PI / 3, M_PI};
    for (int i = 0; i < 6; ++i) {
      L[i].alpha = al[i];
      L[i].a = m.dh_a_m[i];
      L[i].d = m.dh_d_m[i];
      L[i].m = m.mass_kg[i];
      for (int k = 0; k < 3; ++k) L[i].c[k] = m.com_m[i][k];
      for (int k = 0; k < 6; ++k) L[i].I[k] = m.inertia_com_kgm2[i][k];
    }
    done = true;
  }
  return L;
}

}  // namespace bench

namespace {

using bench::kAlgos;
using bench::Result;
using bench::States;

#define JCM_BENCH(S, R, TOR, FROMR, NAME)                                                          \
  Result bench_##S(const States& st, int reps, int trials) {                                      \
    static jcm_##S##_model_t m;                                                                    \
    static jcm_##S##_data_t d;                                                                     \
    jcm_##S##_init(&m);                                                                            \
    jcm_##S##_data_reset(&d);                                                                      \
    std::vector<R> q(st.n * 6), qd(st.n * 6), qdd(st.n * 6), tau(st.n * 6);                        \
    for (size_t i = 0; i < st.n * 6; ++i) {                                                        \
      q[i] = TOR(st.q[i]);                                                                         \
      qd[i] = TOR(st.qd[i]);                                                                       \
      qdd[i] = TOR(st.qdd[i]);                                                                     \
      tau[i] = TOR(st.tau[i]);                                                                     \
    }                                                                                              \
    R out[36];                                                                                     \
    Result r;                                                                                      \
    r.name = NAME;                                                                                 \
    r.ns[0] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_fk(&m, &d, &q[6 * i], out);                                                        \
      bench::sink(FROMR(out[3]));                                                                  \
    });                                                                                            \
    r.ns[1] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_jacobian(&m, &d, &q[6 * i], JCM_FRAME_BASE, out);                                  \
      bench::sink(FROMR(out[0]));                                                                  \
    });                                                                                            \
    r.ns[2] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_rnea(&m, &d, &q[6 * i], &qd[6 * i], &qdd[6 * i], out);                             \
      bench::sink(FROMR(out[0]));                                                                  \
    });                                                                                            \
    r.ns[3] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_mass_matrix(&m, &d, &q[6 * i], out);                                               \
      bench::sink(FROMR(out[0]));                                                                  \
    });                                                                                            \
    r.ns[4] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_gravity(&m, &d, &q[6 * i], out);                                                   \
      bench::sink(FROMR(out[1]));                                                                  \
    });                                                                                            \
    r.ns[5] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_coriolis(&m, &d, &q[6 * i], &qd[6 * i], out);                                      \
      bench::sink(FROMR(out[0]));                                                                  \
    });                                                                                            \
    r.ns[6] = bench::time_ns(st, reps, trials, [&](size_t i) {                                     \
      jcm_##S##_forward_dynamics(&m, &d, &q[6 * i], &qd[6 * i], &tau[6 * i], out);                 \
      bench::sink(FROMR(out[0]));                                                                  \
    });                                                                                            \
    double t[6];                                                                                   \
    jcm_##S##_dbl_rnea(&m, &d, bench::kRefQ, bench::kRefQd, bench::kRefQdd, t);                     \
    r.tau_ref_err = 0;                                                                             \
    for (int k = 0; k < 6; ++k) r.tau_ref_err = std::max(r.tau_ref_err, std::abs(t[k] - bench::kRefTau[k])); \
    if (d.n_saturations != 0) std::fprintf(stderr, "%s: %u saturations\n", NAME, d.n_saturations);      \
    return r;                                                                                      \
  }

double id(double v) { return v; }
float to_f(double v) { return static_cast<float>(v); }
double from_f(float v) { return v; }
int32_t to_x(double v) { return static_cast<int32_t>(std::lround(v * 1048576.0)); }
double from_x(int32_t v) { return v / 1048576.0; }

JCM_BENCH(d, double, id, id, "jaco double")
JCM_BENCH(f, float, to_f, from_f, "jaco float32")
JCM_BENCH(x, int32_t, to_x, from_x, "jaco fixed Q11.20")

}  // namespace

int main(int argc, char** argv) {
  int n = 256, reps = 8, trials = 25;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      reps = 4;
      trials = 3;
    } else {
      std::fprintf(stderr, "usage: jaco-bench-model [--quick]\n");
      return 2;
    }
  }
  States st;
  st.n = static_cast<size_t>(n);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  jcm_d_model_t m;
  jcm_d_data_t d;
  jcm_d_init(&m);
  jcm_d_data_reset(&d);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 6; ++k) {
      st.q.push_back(M_PI * u(rng));
      st.qd.push_back((k < 3 ? 73.0 : 122.0) * M_PI / 180.0 * u(rng));
      st.qdd.push_back(5.0 * u(rng));
    }
    st.tau.resize(st.q.size());
    jcm_d_rnea(&m, &d, &st.q[6 * i], &st.qd[6 * i], &st.qdd[6 * i], &st.tau[6 * i]);
  }
  std::vector<Result> rs;
  rs.push_back(bench_d(st, reps, trials));
  rs.push_back(bench_f(st, reps, trials));
  rs.push_back(bench_x(st, reps, trials));
#ifdef JCM_HAVE_PINOCCHIO
  rs.push_back(bench::run_pinocchio(st, reps, trials));
#endif
#ifdef JCM_HAVE_KDL
  rs.push_back(bench::run_kdl(st, reps, trials));
#endif
  std::printf("JACO2 model benchmark: ns per call, mean over %d random states x %d passes, best of %d trials\n", n, reps,
              trials);
  std::printf("%-26s", "algorithm");
  for (const auto& r : rs) std::printf(" %18s", r.name.c_str());
  std::printf(" %12s %12s\n", "peer/double", "fixed/double");
  for (int a = 0; a < kAlgos; ++a) {
    std::printf("%-26s", bench::kAlgoNames[a]);
    double best_peer = 0;
    for (size_t k = 0; k < rs.size(); ++k) {
      if (rs[k].ns[a] < 0) {
        std::printf(" %18s", "-");
        continue;
      }
      std::printf(" %15.1f%3s", rs[k].ns[a], rs[k].note[a].empty() ? "" : rs[k].note[a].c_str());
      if (k >= 3 && (best_peer == 0 || rs[k].ns[a] < best_peer)) best_peer = rs[k].ns[a];
    }
    if (best_peer > 0) std::printf(" %11.2fx", best_peer / rs[0].ns[a]);
    else std::printf(" %12s", "-");
    std::printf(" %11.2fx\n", rs[2].ns[a] / rs[0].ns[a]);
  }
  std::printf("peer/double: fastest peer's time over the double build's (>1: ours faster; target >= 1.5)\n");
  std::printf("fixed/double: fixed build's time over the double build's (target <= 5)\n");
  std::printf("notes: * = peer computes C qd + g (nonLinearEffects), not C qd alone\n");
  std::printf("model check, max |tau - peers.md reference| Nm:");
  for (const auto& r : rs) std::printf("  %s %.2g", r.name.c_str(), r.tau_ref_err);
  std::printf("\n");
  return 0;
}
