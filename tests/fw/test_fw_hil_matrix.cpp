// The main job on every bus plan and start-up profile: jaco-fw closed on
// jaco-hostsim's full arm in lockstep, the eq 5.3 sinusoid for 16 s with the
// friction feed-forward of config/jaco-fw-hostsim.ini, for each of
// [plan] command = 0x14 | 0x200 and [startup] profile = abr2019 | validate.
// Each run must end SAFE, track within the bounds of the main-job HIL test
// (FwHil.SinusoidTracksOnTheFullArmWithFrictionFeedForward), keep the bus
// within the limits, leave every actuator in position mode, and show on the
// bus the messages of its plan and profile only (hostsim's command record).
// The main job's own combination (0x200, abr2019) runs over the pty, as
// scripts/main-job.sh does; the other three over the simulation link (--device
// sim:PATH), which carries the same bytes faster.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <map>
#include <ostream>
#include <string>
#include <utility>

#include "hil_util.h"

using namespace hil;

namespace {

// The main-job HIL test's bounds, deg per joint.
constexpr double kRmsBoundDeg = 1.0, kMaxBoundDeg = 2.0;

struct Combo {
  int plan;             // torque command of the cycle
  const char *profile;  // start-up profile
  bool sim_link;        // over the simulation link instead of the pty
};

void PrintTo(const Combo &c, std::ostream *os)
{
  *os << "plan 0x" << std::hex << c.plan << " profile " << c.profile << (c.sim_link ? " sim link" : " pty");
}

std::string name(const Combo &c)
{
  return std::string(c.plan == 0x200 ? "Plan0x200" : "Plan0x14") + "_" + c.profile + (c.sim_link ? "_SimLink" : "_Pty");
}

// Messages per (command, joint index) in hostsim's record (docs/text-format.md:
// one JSON object per line, "cmd" and "dst" decimal, keys unique on a line).
std::map<std::pair<long, int>, long> count_record(const std::string &path)
{
  std::map<std::pair<long, int>, long> n;
  std::ifstream f(path);
  auto num = [](const std::string &line, const char *key, long *out) {
    size_t p = line.find(std::string("\"") + key + "\":");
    if (p == std::string::npos) return false;
    *out = std::strtol(line.c_str() + p + std::char_traits<char>::length(key) + 3, nullptr, 10);
    return true;
  };
  for (std::string line; std::getline(f, line);) {
    long cmd = 0, dst = 0;
    if (num(line, "cmd", &cmd) && num(line, "dst", &dst) && dst >= 0x10 && dst <= 0x15) n[{cmd, (int)(dst - 0x10)}]++;
  }
  return n;
}

class FwHilMatrix : public ::testing::TestWithParam<Combo> {};

TEST_P(FwHilMatrix, MainJobEndsSafeAndTracks)
{
  const Combo c = GetParam();
  char plan[8];
  std::snprintf(plan, sizeof plan, "0x%x", c.plan);
  TempDir d;
  Hostsim hs(d, {}, "lockstep", c.sim_link);
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(),
                   {"--config", JACO_HOSTSIM_INI, "--controller", "ct_joint_pd", "--trajectory", "sinusoid",
                    "--duration", "16", "--plan-command", plan, "--startup-profile", c.profile});
  if (r.rc != 0) hs.terminate();  // it may never have opened the link: do not wait for hostsim
  ASSERT_EQ(r.rc, 0) << "stdout:\n" << r.out << "\nstderr:\n" << r.err;
  EXPECT_EQ(hs.finish(), 0);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], kRmsBoundDeg) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], kMaxBoundDeg) << "joint " << j + 1;
  }
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_GE(rc.torque_cmds, 6u * 8000u);
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  Truth t = last_truth(hs.truth());
  ASSERT_TRUE(t.ok) << "no ground truth in " << hs.truth();
  for (int j = 0; j < 6; j++) EXPECT_EQ(t.mode[j], 0) << "joint " << j + 1 << " left in torque mode";

  // The bus carries this plan's and this profile's messages only.
  auto rec = count_record(hs.record());
  auto n = [&rec](long cmd, int j) { return rec[std::make_pair(cmd, j)]; };
  const int other = c.plan == 0x200 ? 0x14 : 0x200;
  const bool abr = std::string(c.profile) == "abr2019";
  for (int j = 0; j < 6; j++) {
    EXPECT_GE(n(c.plan, j), 8000) << "joint " << j + 1 << ": the plan's command";
    EXPECT_EQ(n(other, j), 0) << "joint " << j + 1 << ": 0x" << std::hex << other << " outside its plan";
    EXPECT_GE(n(0x208, j), 1) << "joint " << j + 1 << ": torque safety configuration";
    EXPECT_GE(n(0x203, j), 2) << "joint " << j + 1 << ": switch in and out";
    if (abr) {
      EXPECT_EQ(n(0x201, j), 0) << "joint " << j + 1 << ": abr2019 sends no 0x201";
      for (int cmd : {0x213, 0x214, 0x215, 0x212})
        EXPECT_GE(n(cmd, j), 1) << "joint " << j + 1 << ": abr2019 configuration 0x" << std::hex << cmd;
    } else {
      EXPECT_GE(n(0x201, j), 1) << "joint " << j + 1 << ": validate asks 0x201";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(PlanByProfile, FwHilMatrix,
                         ::testing::Values(Combo{0x200, "abr2019", false}, Combo{0x200, "validate", true},
                                           Combo{0x14, "abr2019", true}, Combo{0x14, "validate", true}),
                         [](const ::testing::TestParamInfo<Combo> &i) { return name(i.param); });

}  // namespace
