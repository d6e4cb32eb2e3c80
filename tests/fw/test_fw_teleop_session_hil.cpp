// Teleoperation HIL (docs/teleop.md, "The HIL"): a recorded space-mouse session, replayed by
// the fake spacenavd through libspnav, drives jaco-fw (trajectory teleop, nullspace_dyn,
// fingers on) against jaco-hostsim in realtime; check_teleop_hil.py then checks the flange
// against the integrated reference, the bounds, the square, the rotation, the fingers, the
// modes and the SAFE end, and writes the PNG into the test's output directory
// (TELEOP_HIL_OUT, kept with the logs so the PNG can be made again by hand).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hil_util.h"

using namespace hil;

namespace {

// jaco-fw's teleop keys as this test uses them (docs/teleop.md, "Configuration").
const std::vector<std::string> kTeleopArgs = {"--trajectory", "teleop",
                                              "--teleop-source", "spnav", "--teleop-fingers", "on"};

std::string shell_quote(const std::string &s) { return "'" + s + "'"; }

bool copy_file(const std::string &from, const std::string &to)
{
  std::string cmd = "cp " + shell_quote(from) + " " + shell_quote(to);
  return std::system(cmd.c_str()) == 0;
}

TEST(FwTeleopSessionHil, ReplayedSessionDrawsTheSquareRotatesAndClosesTheHand)
{
  TempDir d;
  const std::string out_dir = TELEOP_HIL_OUT;
  ASSERT_EQ(std::system(("mkdir -p " + shell_quote(out_dir)).c_str()), 0);
  for (const char *f : {"teleop_hil.png", "metrics.json", "check.txt"}) std::remove((out_dir + "/" + f).c_str());

  // The session, and its length: jaco-fw runs it and one second more.
  const std::string session = d.file("session.txt");
  pid_t gen = spawn({JACO_PYTHON, TELEOP_SESSION_GEN, "-o", session}, d.file("gen.out"), d.file("gen.err"));
  ASSERT_EQ(wait_exit(gen, 60.0), 0) << read_text(d.file("gen.err"));
  const double length_s = std::atof(read_text(d.file("gen.out")).c_str());
  ASSERT_GT(length_s, 10.0);

  Hostsim hs(d, {}, "realtime", true);
  ASSERT_TRUE(hs.up()) << read_text(d.file("hostsim.err"));

  // spacenavd's repeat interval (100 ms) below jaco-fw's input age (250 ms): a held
  // deflection stays fresh, as docs/teleop.md tells a real set-up to do.
  const std::string sock = d.file("spnav.sock");
  pid_t daemon = spawn({JACO_PYTHON, FAKE_SPACENAVD, "--socket", sock, "--session", session, "--repeat-ms", "100",
                        "--hold", "--clients", "1", "--accept-timeout", "60"},
                       d.file("spnavd.out"), d.file("spnavd.err"));
  ASSERT_TRUE(wait_for_path(sock, 20.0)) << read_text(d.file("spnavd.err"));

  char dur[32];
  std::snprintf(dur, sizeof dur, "%.3f", length_s + 1.0);
  // 25 missing reply sets in a row (50 ms) stop the arm here, not the default 5: jaco-fw and
  // hostsim run without real-time priority on a kernel that is not PREEMPT_RT, beside the
  // suite's other processes, and a 10 ms scheduling gap would end the session in COMM_LOSS.
  // fw_hil proves the default's COMM_LOSS; this run measures the teleoperation.
  std::vector<std::string> args = {"--clock", "realtime", "--config", JACO_HOSTSIM_INI, "--duration", dur,
                                   "--limits-max-consecutive-misses", "25"};
  args.insert(args.end(), kTeleopArgs.begin(), kTeleopArgs.end());
  FwRun r = run_fw(d, hs.link(), args, {"SPNAV_SOCKET=" + sock}, length_s + 120.0);
  hs.terminate();
  // A jaco-fw that never connected leaves the daemon waiting for its client.
  if (r.rc != 0) kill(daemon, SIGTERM);
  const int daemon_rc = wait_exit(daemon, 20.0);
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_EQ(daemon_rc, 0) << "the daemon replays the whole session to jaco-fw: " << read_text(d.file("spnavd.err"));
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "SAFE") << r.out;
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;

  // Kept beside the PNG: the inputs of check_teleop_hil.py (docs/teleop.md gives the command).
  bool kept = true;
  for (const auto &[from, to] : std::vector<std::pair<std::string, std::string>>{
           {r.log, "fw.lcmlog"}, {hs.truth(), "truth.lcmlog"}, {session, "session.txt"}, {d.file("fw.out"), "fw.out"},
           {d.file("fw.err"), "fw.err"}})
    kept = copy_file(from, out_dir + "/" + to) && kept;
  EXPECT_TRUE(kept);

  pid_t check = spawn({JACO_PYTHON, TELEOP_HIL_CHECK, "--fw-log", r.log, "--truth-log", hs.truth(), "--session",
                       session, "--summary", d.file("fw.out"), "--out-dir", out_dir, "--metrics",
                       out_dir + "/metrics.json", "--jaco-model", JACO_MODEL_EXE, "--lcmtypes", JACO_LCMTYPES_PY},
                      out_dir + "/check.txt", d.file("check.err"));
  const int check_rc = wait_exit(check, 300.0);
  const std::string report = read_text(out_dir + "/check.txt");
  std::printf("%s", report.c_str());
  EXPECT_EQ(check_rc, 0) << report << read_text(d.file("check.err"));
  struct stat st;
  EXPECT_EQ(stat((out_dir + "/teleop_hil.png").c_str(), &st), 0) << "no PNG in " << out_dir;
}

}  // namespace
