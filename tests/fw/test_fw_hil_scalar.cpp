// jaco-fw --model-scalar float and fixed closed on jaco-hostsim (lockstep, pty): the main
// job's scenario (full arm, config/jaco-fw-hostsim.ini, ct_joint_pd on the eq 5.3
// sinusoid, 16 s) must end SAFE within the main job's tracking bounds, every command on
// the bus within the limits, every actuator back in position mode. hostsim's command
// record must differ from the double run's (the build really changed) by a bounded
// torque.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hil_util.h"

using namespace hil;

namespace {

std::string context(const FwRun &r) { return "stdout:\n" + r.out + "\nstderr:\n" + r.err; }

// The "torque" fields of hostsim's record, in order (one per torque command).
std::vector<double> record_torques(const std::string &path)
{
  std::vector<double> v;
  std::ifstream in(path);
  std::string line;
  const std::string key = "\"torque_Nm\":";
  while (std::getline(in, line)) {
    const size_t p = line.find(key);
    if (p != std::string::npos) v.push_back(std::stod(line.substr(p + key.size())));
  }
  return v;
}

struct ScalarRun {
  Summary s;
  std::vector<double> torques;
};

ScalarRun run_scalar(const std::string &scalar)
{
  ScalarRun out;
  TempDir d;
  Hostsim hs(d, {});
  EXPECT_TRUE(hs.up());
  if (!hs.up()) return out;
  FwRun r = run_fw(d, hs.link(),
                   {"--config", JACO_HOSTSIM_INI, "--controller", "ct_joint_pd", "--trajectory", "sinusoid",
                    "--duration", "16", "--model-scalar", scalar});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 0) << scalar << "\n" << context(r);
  out.s = parse_summary(r.out);
  EXPECT_TRUE(out.s.ok) << r.out;
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_GE(rc.torque_cmds, 6u * 8000u) << scalar;
  EXPECT_EQ(rc.violations, 0u) << scalar << ": " << rc.first_violation;
  Truth t = last_truth(hs.truth());
  EXPECT_TRUE(t.ok) << scalar;
  for (int j = 0; j < 6; j++) EXPECT_EQ(t.mode[j], 0) << scalar << ": joint " << j + 1 << " left in torque mode";
  out.torques = record_torques(hs.record());
  return out;
}

}  // namespace

// Main job's bounds (docs/controllers.md): RMS < 1 deg, max < 2 deg per joint. The torque
// bound on the record: float and fixed evaluate the model to ~1e-5 Nm of double
// (tests/model, tests/core/test_core_scalar.cpp); the closed loop on hostsim turns that
// into a different trajectory, measured 5.6e-5 Nm (float) and 8.1e-5 Nm (fixed) apart; 1e-3 Nm is the bound.
TEST(FwHilScalar, FloatAndFixedEndSafeWithinTheMainJobsBounds)
{
  const ScalarRun d = run_scalar("double");
  ASSERT_EQ(d.s.final_state, "SAFE");
  for (const char *scalar : {"float", "fixed"}) {
    const ScalarRun r = run_scalar(scalar);
    EXPECT_EQ(r.s.final_state, "SAFE") << scalar;
    for (int j = 0; j < 6; j++) {
      EXPECT_LT(r.s.rms_deg[j], 1.0) << scalar << " joint " << j + 1;
      EXPECT_LT(r.s.max_deg[j], 2.0) << scalar << " joint " << j + 1;
      EXPECT_LT(std::fabs(r.s.rms_deg[j] - d.s.rms_deg[j]), 0.01) << scalar << " joint " << j + 1;
    }
    ASSERT_EQ(r.torques.size(), d.torques.size()) << scalar;
    double worst = 0.0;
    for (size_t i = 0; i < r.torques.size(); i++) worst = std::max(worst, std::fabs(r.torques[i] - d.torques[i]));
    std::printf("%s: max |torque - double's| on the bus %.3g Nm over %zu commands\n", scalar, worst,
                r.torques.size());
    EXPECT_GT(worst, 0.0) << scalar << ": the record is identical to double's, the scalar did not reach the loop";
    EXPECT_LT(worst, 1e-3) << scalar;
  }
}

// A bad name is refused before anything is opened (exit 2).
TEST(FwHilScalar, UnknownScalarExits2AndSendsNothing)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--model-scalar", "half"});
  EXPECT_EQ(r.rc, 2) << context(r);
  EXPECT_NE(r.err.find("[model] scalar"), std::string::npos) << r.err;
  hs.terminate();
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.torque_cmds, 0u);
}
