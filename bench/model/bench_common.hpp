// Shared by the model benchmark and its peer translation units.
#pragma once
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace bench {

constexpr int kAlgos = 7;
inline const char* const kAlgoNames[kAlgos] = {"forward kinematics", "Jacobian (incl. FK)", "inverse dynamics (RNEA)",
                                               "mass matrix M(q)",   "gravity g(q)",        "C(q,qd) qd",
                                               "forward dynamics"};

struct States {
  std::vector<double> q, qd, qdd, tau;  // n x 6 each; tau = our double RNEA of the state
  size_t n = 0;
};

struct Result {
  std::string name;
  double ns[kAlgos];     // ns per call (min over trials), < 0: not measured
  std::string note[kAlgos];
  double tau_ref_err;    // max |tau - ours| at the peers.md reference state (model check)
};

// Minimum over `trials` of the mean time per call of fn(i) over all states, `reps` passes
// each. The machine is shared (other builds run beside the benchmark): the minimum is the
// estimate least disturbed by them, and every library is measured the same way.
template <class Fn>
double time_ns(const States& s, int reps, int trials, Fn&& fn) {
  std::vector<double> t;
  for (int k = 0; k < trials; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r)
      for (size_t i = 0; i < s.n; ++i) fn(i);
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / (double(reps) * double(s.n)));
  }
  return *std::min_element(t.begin(), t.end());
}

// Keeps results alive so the optimiser cannot drop the calls.
inline volatile double g_sink;
inline void sink(double v) { g_sink = g_sink + v; }

Result run_kdl(const States& s, int reps, int trials);
Result run_pinocchio(const States& s, int reps, int trials);

// peers.md reference state
inline const double kRefQ[6] = {0.3, -0.5, 0.7, 1.1, -0.4, 0.9};
inline const double kRefQd[6] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
inline const double kRefQdd[6] = {0.5, 0.4, -0.3, 0.2, -0.1, 0.6};
inline const double kRefTau[6] = {0.070505, 5.183596, 5.191902, 0.801055, 0.456588, -0.018919};

// Table 3.3 (classic DH) and B.1, for the peers' own model construction.
struct DhLink {
  double alpha, a, d, m, c[3], I[6];  // I: xx yy zz xy xz yz about the COM, DH frame i
};
const DhLink* jaco_links();

}  // namespace bench
