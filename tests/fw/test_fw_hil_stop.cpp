// The controlled stop on jaco-hostsim (full arm, friction feed-forward, lockstep): from
// the sinusoid's fastest point at the main job's speed and at four times it, hostsim's
// ground truth keeps every joint within qd0^2 / (2 stop_brake_decel) + 2 deg of where the
// stop began (qd0: jaco-fw's trusted speed at its first stop cycle), and no stop check
// fires. This is also how the default stop_brake_decel_deg_s2 was measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <lcm/eventlog.h>

#include "hil_util.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_sim_truth_t.h"

using namespace hil;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kStopping = 5, kFault = 7;
constexpr double kDefaultDecelDegS2 = 75.0;  // limits.stop_brake_decel_deg_s2

struct Series {
  std::vector<std::array<double, 6>> q;  // truth: q_dh_rad; fw: q_rad
  std::vector<std::array<double, 6>> qd;
  std::vector<std::array<int, 6>> mode;   // truth only
  std::vector<int> state;                 // fw only
};

Series read_series(const std::string &path, bool truth)
{
  Series s;
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return s;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    if (truth && std::strcmp(ev->channel, "JACO_SIM_TRUTH") == 0) {
      jaco_sim_truth_t m;
      if (jaco_sim_truth_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        std::array<double, 6> q{}, qd{};
        std::array<int, 6> md{};
        for (int j = 0; j < 6; j++) {
          q[j] = m.q_dh_rad[j];
          qd[j] = m.qd_dh_rads[j];
          md[j] = m.mode[j];
        }
        s.q.push_back(q);
        s.qd.push_back(qd);
        s.mode.push_back(md);
        jaco_sim_truth_t_decode_cleanup(&m);
      }
    } else if (!truth && std::strcmp(ev->channel, "JACO_FW_JOINTS") == 0) {
      jaco_fw_joint_state_t m;
      if (jaco_fw_joint_state_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        std::array<double, 6> q{}, qd{};
        for (int j = 0; j < 6; j++) {
          q[j] = m.q_rad[j];
          qd[j] = m.qd_rad_s[j];
        }
        s.q.push_back(q);
        s.qd.push_back(qd);
        s.state.push_back(m.state);
        jaco_fw_joint_state_t_decode_cleanup(&m);
      }
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return s;
}

void stop_within_bound(double duration_s, double period_s, double amplitude_deg, double min_qd0_deg_s)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  std::vector<std::string> args = {"--config", JACO_HOSTSIM_INI, "--trajectory", "sinusoid", "--duration",
                                   std::to_string(duration_s), "--control-sinusoid-period-s",
                                   std::to_string(period_s)};
  for (int j = 1; j <= 6; j++) {
    args.push_back("--joint" + std::to_string(j) + "-amplitude-deg");
    args.push_back(std::to_string(amplitude_deg));
  }
  FwRun r = run_fw(d, hs.link(), args);
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  for (const char *check : {"STOP_OVERRUN", "STOP_VELOCITY", "STOP_POSITION_LIMIT", "STOP_UNTRUSTED"})
    EXPECT_EQ(r.err.find(check), std::string::npos) << check << " fired:\n" << r.err;
  const Series fw = read_series(r.log, false);
  const Series tr = read_series(hs.truth(), true);
  ASSERT_FALSE(fw.state.empty());
  ASSERT_FALSE(tr.q.empty());
  // The stop's first cycle and its length in torque-command cycles (the last one sends 0x203(0)).
  size_t i_stop = 0;
  while (i_stop < fw.state.size() && fw.state[i_stop] != kStopping && fw.state[i_stop] != kFault) i_stop++;
  ASSERT_LT(i_stop, fw.state.size());
  const size_t n_stop = fw.state.size() - i_stop;
  // Lockstep: hostsim steps once per torque-command burst, so the truth of the stop is the
  // last n_stop messages before the actuators left torque mode.
  size_t i_last = tr.q.size();
  for (size_t i = 0; i < tr.q.size(); i++)
    if (std::all_of(tr.mode[i].begin(), tr.mode[i].end(), [](int m) { return m == 1; })) i_last = i;
  ASSERT_LT(i_last, tr.q.size());
  ASSERT_GE(i_last + 1, n_stop);
  const size_t i0 = i_last + 1 - n_stop;
  double v_max = 0;
  for (int j = 0; j < 6; j++) {
    const double qd0 = fw.qd[i_stop][j];
    v_max = std::max(v_max, std::fabs(qd0));
    double moved = 0;
    for (size_t i = i0; i < tr.q.size(); i++) moved = std::max(moved, std::fabs(tr.q[i][j] - tr.q[i0][j]));
    const double bound = qd0 * qd0 / (2.0 * kDefaultDecelDegS2 * kDeg) + 2.0 * kDeg;
    std::printf("joint %d: qd0 %6.2f deg/s, moved %6.3f deg (truth), bound %6.2f deg, brake %.0f deg/s^2\n", j + 1,
                qd0 / kDeg, moved / kDeg, bound / kDeg, moved > 0 ? qd0 * qd0 / (2 * moved) / kDeg : 0.0);
    EXPECT_LT(moved, bound) << "joint " << j + 1;
  }
  EXPECT_GT(v_max / kDeg, min_qd0_deg_s) << "the stop did not come at speed";
}

}  // namespace

// The main job's sinusoid (A = 20 deg, T = 8 s) stopped at 2 s, its fastest point (15.7 deg/s).
TEST(FwHilStop, StopAtTheMainJobSpeedStaysWithinTheBound) { stop_within_bound(2.0, 8.0, 20.0, 14.0); }

// A = 40 deg, T = 4 s stopped at 1 s: 63 deg/s, near the big joints' no-load speed.
TEST(FwHilStop, StopAtFourTimesThatSpeedStaysWithinTheBound) { stop_within_bound(1.0, 4.0, 40.0, 55.0); }
