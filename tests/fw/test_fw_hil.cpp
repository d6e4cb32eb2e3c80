// jaco-fw closed on jaco-hostsim over a pty, lockstep (deterministic): tracking,
// every injected fault, SIGINT, bad arguments. In every run hostsim's record of
// the bus must show no command outside the limits, and the arm must end with
// every actuator in position mode (hostsim's ground truth).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "hil_util.h"

using namespace hil;

namespace {

constexpr int kRunning = 4, kStopping = 5, kSafe = 6, kFault = 7;
const std::vector<std::string> kIdealArm = {"--no-friction", "--no-armature"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string> &b)
{
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// What every run must satisfy, whatever happened in it.
void expect_bus_within_limits(const Hostsim &hs, size_t min_torque_cmds = 1)
{
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_GT(rc.lines, 0u);
  EXPECT_GE(rc.torque_cmds, min_torque_cmds);
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
}

void expect_all_position_mode(const Hostsim &hs)
{
  Truth t = last_truth(hs.truth());
  ASSERT_TRUE(t.ok) << "no ground truth in " << hs.truth();
  for (int j = 0; j < 6; j++) EXPECT_EQ(t.mode[j], 0) << "joint " << j + 1 << " left in torque mode";
}

std::string context(const FwRun &r) { return "stdout:\n" + r.out + "\nstderr:\n" + r.err; }

// ---------------------------------------------------------------- tracking

// Eq 5.3 sinusoid (A = 20 deg, T = 8 s), Table 5.3 gains, 16 s simulated, on
// the arm the model describes (no friction, no rotor inertia in hostsim).
// Measured: RMS 0.003-0.038 deg, max 0.004-0.054 deg per joint.
TEST(FwHil, SinusoidTracksOnTheModelledArm)
{
  TempDir d;
  Hostsim hs(d, kIdealArm);
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "16"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], 0.1) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], 0.2) << "joint " << j + 1;
    EXPECT_GT(s.max_deg[j], 0.0) << "joint " << j + 1 << ": no error at all is implausible";
  }
  expect_bus_within_limits(hs, 6 * 8000);
  expect_all_position_mode(hs);
  // Telemetry: one joint-state message per cycle, nothing dropped.
  FwLog log = read_fw_log(r.log);
  EXPECT_GE(log.joint_msgs, 8000);
  EXPECT_NE(r.out.find("dropped 0,"), std::string::npos) << r.out;
}

// hostsim's full arm: unmodelled Coulomb/viscous friction and rotor inertia,
// with the friction feed-forward of config/jaco-fw-hostsim.ini.
// Measured: RMS 0.14-0.71 deg, max 0.29-1.46 deg per joint.
TEST(FwHil, SinusoidTracksOnTheFullArmWithFrictionFeedForward)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--config", JACO_HOSTSIM_INI, "--trajectory", "sinusoid", "--duration", "16"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], 1.0) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], 2.0) << "joint " << j + 1;
  }
  expect_bus_within_limits(hs, 6 * 8000);
  expect_all_position_mode(hs);
}

// A task trajectory (eq 5.1-5.2, jt_pid, Table 5.2) on hostsim's full arm: the
// status messages carry the flange pose error the task tracking limit checks,
// valid in RUNNING only. 3 s of the 16 s path are enough to see it move.
TEST(FwHil, TaskRunPublishesTheFlangeTrackingError)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--config", JACO_HOSTSIM_INI, "--controller", "jt_pid", "--trajectory",
                                  "task_cubic", "--duration", "3"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  FwLog log = read_fw_log(r.log);
  size_t running = 0, valid = 0, invalid_nonzero = 0, valid_outside_run = 0;
  double pos_max = 0.0, rot_max = 0.0;
  for (const auto &st : log.status) {
    if (st.state == kRunning) {
      running++;
      if (st.task_valid) {
        valid++;
        EXPECT_TRUE(std::isfinite(st.task_pos_err_m) && std::isfinite(st.task_rot_err_rad)) << st.cycle;
        EXPECT_GE(st.task_pos_err_m, 0.0) << st.cycle;
        EXPECT_GE(st.task_rot_err_rad, 0.0) << st.cycle;
        pos_max = std::max(pos_max, st.task_pos_err_m);
        rot_max = std::max(rot_max, st.task_rot_err_rad);
      }
    } else if (st.task_valid) {
      valid_outside_run++;
    }
    if (!st.task_valid && (st.task_pos_err_m != 0.0 || st.task_rot_err_rad != 0.0)) invalid_nonzero++;
  }
  EXPECT_GE(running, 1400u);  // 3 s at 500 Hz
  // Every RUNNING cycle but possibly the one that saw the stop request.
  EXPECT_GE(valid + 1, running);
  EXPECT_EQ(valid_outside_run, 0u);
  EXPECT_EQ(invalid_nonzero, 0u);
  // Within the limits the run passed (50 mm, 20 deg), and not identically zero.
  EXPECT_GT(pos_max, 1e-5);
  EXPECT_LT(pos_max, 0.05);
  EXPECT_GT(rot_max, 1e-5);
  EXPECT_LT(rot_max, 0.35);
  std::printf("task run: max |e_p| %.2f mm, max rot %.3f deg over %zu cycles\n", pos_max * 1e3,
              rot_max * 180.0 / M_PI, valid);
  expect_bus_within_limits(hs, 6 * 1400);
  expect_all_position_mode(hs);
}

// 0.5 kg at the flange that the model is not told about: torque entry
// converges on the measured torque, and the firmware fits the payload mass to
// the entry torques (startup.estimate_payload). Measured: RMS 0.04-0.89 deg.
TEST(FwHil, SinusoidTracksWithAnUnmodelledPayload)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--payload", "0.5"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "8", "--startup-estimate-payload"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], PAYLOAD_RMS_BOUND_DEG) << "joint " << j + 1;
  }
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// hostsim's default arm adds Coulomb/viscous friction and rotor inertia that
// the model lacks. Holding the start pose there is a fair requirement.
TEST(FwHil, HoldKeepsThePoseOnTheRicherArm)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "hold", "--duration", "3"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok);
  for (int j = 0; j < 6; j++) EXPECT_LT(s.max_deg[j], HOLD_MAX_BOUND_DEG) << "joint " << j + 1;
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// The tracking limit is the last line of defence: on the richer arm the
// sinusoid lags (friction), and a tight limit must stop it in a controlled way.
TEST(FwHil, TrackingLimitStopsTheArm)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  std::vector<std::string> args = {"--trajectory", "sinusoid", "--duration", "8"};
  for (int j = 1; j <= 6; j++) args = cat(args, {"--joint" + std::to_string(j) + "-track-err-max-deg", "3"});
  FwRun r = run_fw(d, hs.link(), args);
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, "TRACKING_LIMIT");
  for (int j = 0; j < 6; j++) EXPECT_LT(s.max_deg[j], 3.0 + 0.5) << "joint " << j + 1 << " beyond the limit";
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// ---------------------------------------------------------------- bus plans

// The main job's run (full arm, config/jaco-fw-hostsim.ini, eq 5.3 sinusoid for
// 16 s) at 1 kHz on the bare 0x200 plan, hostsim stepping 1 ms per cycle: every
// limit defined per cycle is scaled to the period, so it must track within the
// main job's bound (RMS < 1 deg, max < 2 deg) with the torque rate limit at
// 250 Nm/s (0.25 Nm per 1 ms cycle) on the bus. The actuators' low level is
// documented at 500 Hz: 1 kHz is an option for arms that allow it.
// Measured: RMS 0.14-0.71 deg, max 0.29-1.46 deg per joint.
TEST(FwHil, OneKilohertzOnThe0x200PlanTracksLikeTheMainJob)
{
  TempDir d;
  Hostsim hs(d, {"--bus-period-ms", "1"});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--config", JACO_HOSTSIM_INI, "--trajectory", "sinusoid", "--duration", "16",
                                  "--run-period-ms", "1", "--plan-command", "0x200"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  EXPECT_NE(r.err.find("lockstep clock, 1000 Hz"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("240 bytes/cycle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("800.0 us half duplex"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("margin against the 1000.0 us period: 20.0 % half"), std::string::npos) << r.err;
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "SAFE");
  EXPECT_NE(r.out.find("over 16000 RUNNING cycles"), std::string::npos) << r.out;
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], 1.0) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], 2.0) << "joint " << j + 1;
    std::printf("1 kHz joint %d: RMS %.4f max %.4f deg\n", j + 1, s.rms_deg[j], s.max_deg[j]);
  }
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate(1.0));
  EXPECT_GE(rc.torque_cmds, 6u * 16000u);
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  expect_all_position_mode(hs);
  // The gravity phase lasts 100 ms at either rate: 100 cycles here.
  FwLog log = read_fw_log(r.log);
  long running_at = -1;
  for (const auto &ev : log.events)
    if (running_at < 0 && ev.to == kRunning) running_at = ev.cycle;
  EXPECT_GE(running_at, 100) << "start-up steps before RUNNING";
}

// Temperatures in telemetry follow the plan: the 0x14 plan brings a 0x16 from
// every joint every cycle; the 0x200 round robin one joint's per cycle (each
// joint every 6th); the bare 0x200 plan none: "not available" (cycle -1, NaN),
// never 0 degC. The start-up report shows each plan's bytes per cycle.
TEST(FwHil, TemperaturesArriveAsThePlanAllows)
{
  struct Case {
    std::vector<std::string> args;
    const char *bytes;
    int max_age;  // cycles between a joint's temperatures in RUNNING; -1: none ever
  } cases[] = {
      {{"--plan-command", "0x14"}, "480 bytes/cycle", 1},
      {{"--plan-command", "0x200", "--plan-round-robin"}, "280 bytes/cycle", 6},
      {{"--plan-command", "0x200"}, "240 bytes/cycle", -1},
  };
  for (const Case &k : cases) {
    TempDir d;
    Hostsim hs(d, kIdealArm);
    ASSERT_TRUE(hs.up());
    FwRun r = run_fw(d, hs.link(), cat({"--trajectory", "sinusoid", "--duration", "1"}, k.args));
    EXPECT_EQ(hs.finish(), 0);
    ASSERT_EQ(r.rc, 0) << context(r);
    EXPECT_NE(r.err.find(k.bytes), std::string::npos) << r.err;
    FwLog log = read_fw_log(r.log);
    size_t running = 0, checked = 0;
    for (const auto &t : log.temps) {
      if (t.state != kRunning) continue;
      if (++running <= 6) continue;  // the round robin's first turn
      checked++;
      for (int j = 0; j < 6; j++) {
        if (k.max_age < 0) {
          ASSERT_EQ(t.temp_cycle[j], -1) << k.bytes << " cycle " << t.cycle << " joint " << j + 1;
          ASSERT_TRUE(std::isnan(t.degC[j])) << k.bytes << " cycle " << t.cycle;
        } else {
          ASSERT_GE(t.temp_cycle[j], 0) << k.bytes << " cycle " << t.cycle << " joint " << j + 1;
          ASSERT_LT(t.cycle - t.temp_cycle[j], k.max_age) << k.bytes << " cycle " << t.cycle << " joint " << j + 1;
          ASSERT_GT(t.degC[j], 5.0) << k.bytes;  // hostsim's frame temperature: ambient and up
          ASSERT_LT(t.degC[j], 100.0) << k.bytes;
        }
      }
    }
    EXPECT_GE(checked, 400u) << k.bytes;
    expect_bus_within_limits(hs);
    expect_all_position_mode(hs);
  }
}

// ---------------------------------------------------------------- faults

// A silent actuator: one miss reuses the last command, N in a row stop the arm.
TEST(FwHil, SilentActuatorStopsWithinTheConfiguredCycles)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "silent:joint=3,t=1"}));
  ASSERT_TRUE(hs.up());
  const int N = 4;
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4",
                                  "--limits-max-consecutive-misses", std::to_string(N),
                                  "--link-reply-timeout-ms", "20",
                                  // The silent actuator hears nothing and falls back by its own
                                  // watchdog; in lockstep simulated time runs only while the stop
                                  // sends, and a stop check (the wrist pushed by the unbraked,
                                  // silent joint: STOP_OVERRUN) may switch the others early, so
                                  // the watchdog is made shorter than any such stop (0x214).
                                  "--startup-torque-inactivity-ms", "150"});
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, "COMM_LOSS");
  EXPECT_NE(r.err.find("COMM_LOSS, joint 3"), std::string::npos) << r.err;
  FwLog log = read_fw_log(r.log);
  long first_miss = -1, fault_cycle = -1;
  for (const auto &ev : log.events) {
    if (fault_cycle < 0 && ev.to == kFault) fault_cycle = ev.cycle;
  }
  // The streak that ended in the fault: joint 3 absent since the last cycle
  // that followed one where it answered (the first RUNNING record collects no
  // exchange: mask 0; a loaded machine may also cost an isolated reply set).
  bool answered = false;
  for (const auto &st : log.status) {
    if (st.cycle > fault_cycle) break;
    bool j3 = (st.replied_mask & (1 << 2)) != 0;
    if (j3) {
      first_miss = -1;
    } else if (answered && first_miss < 0) {
      first_miss = st.cycle;
    }
    answered = answered || j3;
  }
  ASSERT_GE(first_miss, 0);
  ASSERT_GE(fault_cycle, first_miss);
  EXPECT_LE(fault_cycle - first_miss + 1, N) << "first miss at cycle " << first_miss << ", fault at " << fault_cycle;
  // The other joints were commanded back to position mode; the silent one fell
  // back by its own watchdog. Nothing outside the limits meanwhile.
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  for (int j : {0, 1, 3, 4, 5}) EXPECT_GE(rc.mode_switch_to_position[j], 1u) << "joint " << j + 1;
  expect_all_position_mode(hs);
}

// With CRC framing, a few corrupted bytes cost a reply set now and then: counted,
// the last command is reused, the run completes. (Reply timeout 40 ms: each
// lost set costs it; long enough that a busy CI machine adds no misses.)
TEST(FwHil, RareCorruptBytesAreCountedAndTolerated)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--framing", "framed", "--fault", "corrupt:rate=0.0005,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--framing", "framed", "--trajectory", "sinusoid", "--duration", "4",
                                  "--link-reply-timeout-ms", "40"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "SAFE");
  EXPECT_GT(s.corrupt_bytes, 0) << r.out;
  long missing = 0;
  for (long m : s.missing) missing += m;
  EXPECT_GT(missing, 0) << "corruption should have cost some reply sets";
  EXPECT_LT(missing, 6 * 2000 / 10) << "more than 10 % lost at this rate is implausible";
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// Above the threshold the link is unusable: the arm stops.
TEST(FwHil, HeavyCorruptionStopsTheArm)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--framing", "framed", "--fault", "corrupt:rate=0.02,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--framing", "framed", "--trajectory", "sinusoid", "--duration", "4",
                                  "--link-reply-timeout-ms", "20"});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, "COMM_LOSS");
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// Dropped reply messages (1 % each): the reply set of that cycle is missing,
// the last command is reused, the run completes.
TEST(FwHil, RareDroppedRepliesAreTolerated)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "drop:rate=0.01,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4", "--link-reply-timeout-ms", "40"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) EXPECT_GT(s.missing[j], 0) << "joint " << j + 1;
  for (int j = 0; j < 6; j++) EXPECT_LT(s.rms_deg[j], 0.1) << "joint " << j + 1;
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// Replies of joint 2 two cycles late (hostsim lockstep: ceil(3 ms / 2 ms)).
// The protocol has no sequence number and in lockstep the late burst arrives
// inside the next window, from the right source with the right command IDs:
// it cannot be told from a fresh one and is used (data 2 cycles old). What
// must hold: nothing outside the limits, tracking still bounded, a clean stop.
TEST(FwHil, LateRepliesKeepTheArmWithinLimits)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "late:us=3000,joint=2,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4", "--link-reply-timeout-ms", "40"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "SAFE");
  EXPECT_LT(s.rms_deg[1], 0.1);
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// A frozen encoder on joint 5: the actuator's own loop still moves the joint
// while jaco-fw sees it stand still; whichever check fires first (hostsim's
// velocity error report, tracking, velocity or position limit), the arm stops.
TEST(FwHil, StuckEncoderEndsInAControlledStop)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "stuck:joint=5,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4"});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  // The frozen word ("at rest", velocity 0) while the sinusoid's reference moves is named
  // as such, long before the tracking limit (20 deg) would see it.
  EXPECT_EQ(s.fault, "POSITION_FROZEN");
  EXPECT_NE(r.err.find("POSITION_FROZEN, joint 5"), std::string::npos) << r.err;
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

TEST(FwHil, ActuatorErrorReportFaults)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "overheat:joint=2,t=1"}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4"});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, "ACTUATOR_ERROR");
  EXPECT_NE(r.err.find("ACTUATOR_ERROR, joint 2"), std::string::npos) << r.err;
  EXPECT_GT(s.errors[1], 0);
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

TEST(FwHil, NanMeasurementFaults)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", "nan:joint=4,t=1"}));
  ASSERT_TRUE(hs.up());
  std::string dump = d.file("recorder.csv");
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4", "--fault-dump", dump});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, "NONFINITE");
  EXPECT_NE(r.err.find("NONFINITE, joint 4"), std::string::npos) << r.err;
  // The flight recorder: header + the 256 cycles up to the fault: RUNNING
  // before, the last one FAULT with reason NONFINITE (43).
  std::string csv = read_text(dump);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 257) << dump;
  EXPECT_EQ(csv.rfind("cycle,t_ns,", 0), 0u);
  std::vector<std::string> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_GE(rows.size(), 3u);
  auto col = [](const std::string &row, int k) {
    std::istringstream f(row);
    std::string v;
    for (int i = 0; i <= k; i++) std::getline(f, v, ',');
    return v;
  };
  EXPECT_EQ(col(rows.back(), 4), "7") << rows.back();   // state FAULT
  EXPECT_EQ(col(rows.back(), 5), "43") << rows.back();  // NONFINITE
  EXPECT_EQ(col(rows[1], 4), "4") << rows[1];           // RUNNING before it
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// An actuator that drops out of torque mode by itself (here its torque
// watchdog, set to 1 ms, expires between two 2 ms commands). hostsim reports
// it with error 7 after the replies and clears the torque bit of 0x17; the
// supervisor latches whichever it sees first.
TEST(FwHil, ModeFallbackFaults)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--watchdog-ms", "1"}));
  ASSERT_TRUE(hs.up());
  // Both detections on: 0x30 reports and the torque bit of 0x17 (hostsim: word 3 bit 0),
  // which only the 0x14 plan asks for every cycle. No 0x214 from jaco-fw: it would set the
  // inactivity time back to 501 ms.
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "4", "--plan-command", "0x14",
                                  "--plan-mode-status-word-0x17", "3", "--plan-mode-status-torque-bit", "0",
                                  "--startup-torque-inactivity-ms", "0"});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_TRUE(s.fault == "MODE_FALLBACK" || s.fault == "ACTUATOR_ERROR") << s.fault;
  FwLog log = read_fw_log(r.log);
  long running = 0;
  for (const auto &st : log.status) running += st.state == kRunning;
  EXPECT_LT(running, 10) << "the fallback must be caught at once";
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

// ---------------------------------------------------------------- stop

// SIGINT while the arm moves: brake, ramp down, back to position mode, exit 0.
// jaco-fw runs its realtime clock (2 ms wall per cycle) against hostsim in
// lockstep, so simulated time follows the wall clock without hostsim's
// watchdog or physics depending on this machine's scheduling: 2 s after the
// switch to RUNNING the sinusoid is at full speed (A w = 15.7 deg/s).
TEST(FwHil, SigintDuringMotionStopsInPositionMode)
{
  TempDir d;
  Hostsim hs(d, kIdealArm);
  ASSERT_TRUE(hs.up());
  std::string log = d.file("fw.lcmlog");
  pid_t pid = spawn({JACO_FW_EXE, "--device", hs.link(), "--clock", "realtime", "--link-reply-timeout-ms", "100",
                     "--rt-priority", "0", "--allow-non-rt", "--lcm-url", "file://" + log + "?mode=w",
                     "--trajectory", "sinusoid", "--duration", "0"},
                    d.file("fw.out"), d.file("fw.err"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_text(d.file("fw.err"), "-> RUNNING", 30.0)) << read_text(d.file("fw.err"));
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  kill(pid, SIGINT);
  int rc = wait_exit(pid, 60.0);
  std::string out = read_text(d.file("fw.out")), err = read_text(d.file("fw.err"));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(rc, 0) << out << err;
  Summary s = parse_summary(out);
  EXPECT_EQ(s.final_state, "SAFE") << err;
  EXPECT_NE(out.find("stop                   signal"), std::string::npos) << out;
  EXPECT_NE(err.find("RUNNING -> STOPPING (STOP_REQUEST)"), std::string::npos) << err;
  // It was a stop from motion: the arm moved at the request.
  FwLog flog = read_fw_log(log);
  long stop_cycle = -1;
  for (const auto &ev : flog.events)
    if (ev.to == kStopping && stop_cycle < 0) stop_cycle = ev.cycle;
  ASSERT_GE(stop_cycle, 0);
  double qd_at_stop = 0;
  for (const auto &p : flog.qd_max_deg_s)
    if (p.first == stop_cycle) qd_at_stop = p.second;
  EXPECT_GT(qd_at_stop, 2.0) << "the signal came while the arm was (nearly) at rest";
  RecordCheck rc2 = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc2.violations, 0u) << rc2.first_violation;
  for (int j = 0; j < 6; j++) EXPECT_GE(rc2.mode_switch_to_position[j], 1u) << "joint " << j + 1;
  expect_all_position_mode(hs);
}

// ---------------------------------------------------------------- bad input

// Bad values on the command line or in the file, files of the wrong kind and
// output paths that cannot be written: exit 2 with the option (and path) named,
// and hostsim hears nothing.
TEST(FwHil, BadArgumentsExit2AndSendNothing)
{
  TempDir d;
  Hostsim hs(d, kIdealArm);
  ASSERT_TRUE(hs.up());
  std::string ini = d.file("bad.ini");
  const std::string fifo = d.file("fifo.ini");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  struct Case {
    std::vector<std::string> args;
    std::string file;   // written to bad.ini when non-empty
    std::string names;  // must appear in stderr
  };
  std::vector<Case> cases = {
      {{"--baud", "fast"}, "", "--baud"},
      {{"--framing", "hdlc"}, "", "raw|framed"},
      {{"--duration", "nan"}, "", "--duration"},
      {{"--duration", "-1"}, "", "out of range"},
      {{"--joint2-tau-max-Nm", "40"}, "", "tau_max_Nm"},
      {{"--joint5-sign", "0"}, "", "sign"},
      {{"--controller", "pid_magic"}, "", "controller"},
      {{"--trajectory", "circle"}, "", "trajectory"},
      {{"--clock", "fast"}, "", "--clock"},
      {{"--no-such-option", "1"}, "", "--no-such-option"},
      {{"--dur", "3"}, "", "--duration"},
      {{"--config", ini}, "[link]\nbaud = 3000000\nbuad = 1\n", ":3"},
      {{"--config", ini}, "[control]\ncontroller = ct_joint_pd\n[joint3]\nkp = inf\n", "kp"},
      {{"--config", ini}, "[limits]\nmax_consecutive_misses = 0\n", "max_consecutive_misses"},
      {{"--config", d.file("missing.ini")}, "", "missing.ini"},
      {{"--plan-command", "0x15"}, "", "0x200|0x14"},
      {{"--plan-command", "0x14", "--plan-round-robin"}, "", "plan_round_robin"},
      {{"--plan-mode-status-word-0x17", "3"}, "", "no 0x17 in the 0x200 plan"},
      {{"--operator-can-interface", "vcan0", "--operator-pendant-node", "1"}, "", "pendant_node (equal to controller_node)"},
      {{"--operator-pendant-node", "128"}, "", "pendant_node"},
      {{"--operator-heartbeat-timeout-ms", "0"}, "", "heartbeat_timeout_ms"},
      {{"--operator-require-enable=maybe", "--duration", "1"}, "", "require-enable"},
      {{"--config", ini}, "[operator]\ncan_interface = vcan0\nmax_counter_step = 0\n", "max_counter_step"},
      // Files of the wrong kind, a bad header, every output path: refused before the bus.
      {{"--config", d.path}, "", d.path + ": configuration file is a directory"},
      {{"--config", fifo}, "", fifo + ": configuration file is a FIFO"},
      {{"--config", ini}, "[link]\nbaud = 3000000\n[control\ncontroller = hold\n", ini + ":3: malformed section header '[control'"},
      {{"--control-speed-limiter", "maybe"}, "", "unexpected argument 'maybe'"},
      {{"--fault-dump", d.file("no/dump.csv")}, "", "run.fault_dump (--fault-dump) '" + d.file("no/dump.csv") + "': directory"},
      {{"--fault-dump", d.path}, "", "run.fault_dump (--fault-dump) '" + d.path + "': is a directory"},
      {{"--lcm-url", "file://" + d.file("no/fw.lcmlog") + "?mode=w"}, "", "lcm.url (--lcm-url) '" + d.file("no/fw.lcmlog") + "'"},
      {{"--lcm-url", "file://" + d.path + "?mode=w"}, "", "lcm.url (--lcm-url) '" + d.path + "': is a directory"},
      {{"--lcm-url", "file://" + d.file("read.lcmlog")}, "", "add ?mode=w"},
      {{"--trajectory", "teleop", "--teleop-source", "replay", "--teleop-replay", d.path}, "", "teleop.replay (--teleop-replay)"},
      {{"--help", "nosuchsection"}, "", "--help nosuchsection: no such section"},
  };
  for (const auto &c : cases) {
    if (!c.file.empty()) {
      std::ofstream(ini) << c.file;
    }
    FwRun r = run_fw(d, hs.link(), c.args);
    std::string what = c.args[0] + " " + c.args[1];
    EXPECT_EQ(r.rc, 2) << what << "\n" << context(r);
    EXPECT_NE(r.err.find(c.names), std::string::npos) << what << ": message should name it:\n" << r.err;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  struct stat st;
  ASSERT_EQ(stat(hs.record().c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 0) << "something reached the bus:\n" << read_text(hs.record());
  hs.terminate();
}

// Torque control without real-time scheduling is refused unless the user
// explicitly allows it: exit 3, loudly, before the bus is opened.
TEST(FwHil, NonRealtimeIsRefusedWithoutAllowNonRt)
{
  TempDir d;
  Hostsim hs(d, kIdealArm);
  ASSERT_TRUE(hs.up());
  // run_fw passes --allow-non-rt; a later option overrides it.
  FwRun r = run_fw(d, hs.link(), {"--allow-non-rt=false", "--trajectory", "hold", "--duration", "1"});
  EXPECT_EQ(r.rc, 3) << context(r);
  EXPECT_NE(r.err.find("REFUSING TO RUN TORQUE CONTROL"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("SCHED_FIFO: not requested"), std::string::npos) << r.err;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  struct stat st;
  ASSERT_EQ(stat(hs.record().c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 0) << read_text(hs.record());
  hs.terminate();
}

// An operator bus on a kernel without AF_CAN (this machine's): exit 3 with the reason,
// before the arm's bus is opened (the device named does not even exist).
TEST(FwHil, OperatorBusWithoutAfCanExit3BeforeTheArmsBus)
{
  TempDir d;
  FwRun r = run_fw(d, d.file("no-such-tty"), {"--operator-can-interface", "vcan0"});
  EXPECT_EQ(r.rc, 3) << context(r);
  EXPECT_NE(r.err.find("cannot open the operator bus on vcan0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("AF_CAN"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("no-such-tty"), std::string::npos) << "the arm's bus was tried first:\n" << r.err;
}

// A device that is not there: exit 3, nothing sent anywhere.
TEST(FwHil, MissingDeviceExit3)
{
  TempDir d;
  FwRun r = run_fw(d, d.file("no-such-tty"), {});
  EXPECT_EQ(r.rc, 3) << context(r);
  EXPECT_NE(r.err.find("no-such-tty"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------- simulation link

// A short job over the simulation link (--device sim:PATH: the shared-memory
// ring; simsock:PATH: the bytes on the socket; hostsim --link sim:PATH serves
// both): start-up, the sinusoid, the stop, SAFE, every actuator back in
// position mode and the bus within the limits; hostsim ends with the client
// and removes its socket. And both carry the same bytes as the pty: hostsim's
// command record of the same lockstep job is identical over the three.
TEST(FwHil, SimLinkJobEndsSafeWithThePtysBytes)
{
  // The ring twice: spinning (the default), and with no spin on either side
  // (every wait a futex sleep and a wake-up).
  const char *const kind[4] = {"pty", "sim (ring)", "simsock", "sim (ring), no spin"};
  std::string record[4];
  for (int k = 0; k < 4; k++) {
    TempDir d;
    Hostsim hs(d, k == 3 ? cat(kIdealArm, {"--ring-spin-us", "0"}) : kIdealArm, "lockstep", k > 0);
    ASSERT_TRUE(hs.up()) << kind[k];
    std::vector<std::string> args = {"--trajectory", "sinusoid", "--duration", "2"};
    if (k == 3) args = cat(args, {"--link-sim-spin-us", "0"});
    FwRun r = run_fw(d, k == 2 ? hs.socket_link() : hs.link(), args);
    if (r.rc != 0) hs.terminate();
    ASSERT_EQ(r.rc, 0) << kind[k] << "\n" << context(r);
    EXPECT_EQ(hs.finish(), 0) << kind[k];
    if (k > 0) {
      const std::string how = k == 2 ? "bytes on the socket"
                              : k == 1 ? "bytes in a shared-memory ring, spin 100 us"
                                       : "bytes in a shared-memory ring, spin 0 us";
      EXPECT_NE(r.err.find("simulation link (Unix socket " + d.file("sim.sock") + ", " + how), std::string::npos)
          << r.err;
      EXPECT_FALSE(wait_for_path(d.file("sim.sock"), 0.01)) << "hostsim left its socket behind";
    }
    Summary s = parse_summary(r.out);
    ASSERT_TRUE(s.ok) << r.out;
    EXPECT_EQ(s.final_state, "SAFE") << kind[k];
    for (int j = 0; j < 6; j++) EXPECT_EQ(s.missing[j], 0) << kind[k] << " joint " << j + 1;
    RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
    EXPECT_GE(rc.torque_cmds, 6u * 900u) << kind[k];
    EXPECT_EQ(rc.violations, 0u) << kind[k] << ": " << rc.first_violation;
    expect_all_position_mode(hs);
    record[k] = read_text(hs.record());
  }
  EXPECT_FALSE(record[0].empty());
  EXPECT_TRUE(record[0] == record[1]) << "the ring changed what reached the actuators";
  EXPECT_TRUE(record[0] == record[2]) << "the socket changed what reached the actuators";
  EXPECT_TRUE(record[0] == record[3]) << "the ring without spinning changed what reached the actuators";
}

// The simulator dies in the middle of a job over the ring (SIGKILL: nothing
// closed, nothing said): jaco-fw's next read that runs out of time finds the
// socket's end of stream (PORT_ERR_CLOSED), the cycle faults with BUS_IO at
// once and the run ends (exit 1), within a few cycles, not a hang.
TEST(FwHil, SimLinkSimulatorThatDiesEndsTheRunWithABusFault)
{
  TempDir d;
  Hostsim hs(d, kIdealArm, "lockstep", true);
  ASSERT_TRUE(hs.up());
  std::chrono::steady_clock::time_point killed;
  std::thread killer([&] {
    // Into the sinusoid (lockstep runs far faster than real time).
    wait_for_text(d.file("fw.err"), "RUNNING", 20.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    hs.kill_now(SIGKILL);
    killed = std::chrono::steady_clock::now();
  });
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "600"}, {}, 60.0);
  const auto ended = std::chrono::steady_clock::now();
  killer.join();
  EXPECT_EQ(r.rc, 1) << context(r);
  // Its stop sequence meets a closed bus at once, read after read (not one
  // reply timeout each).
  EXPECT_LT(std::chrono::duration<double>(ended - killed).count(), 5.0);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok) << r.out;
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_NE(r.out.find("BUS_IO"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("RUNNING -> FAULT (BUS_IO)"), std::string::npos) << r.err;
}

// Bad simulation link names: no path is a usage error (exit 2), a path nobody
// listens on a set-up failure (exit 3); both say why, and nothing is sent.
TEST(FwHil, SimLinkBadNamesExit2Or3)
{
  TempDir d;
  FwRun r = run_fw(d, "sim:", {});
  EXPECT_EQ(r.rc, 2) << context(r);
  EXPECT_NE(r.err.find("'sim:' needs a socket path"), std::string::npos) << r.err;
  const std::string nobody = "sim:" + d.file("nobody.sock");
  r = run_fw(d, nobody, {});
  EXPECT_EQ(r.rc, 3) << context(r);
  EXPECT_NE(r.err.find("cannot open " + nobody + " (option --device)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nobody listens there"), std::string::npos) << r.err;
  r = run_fw(d, "simsock:", {});
  EXPECT_EQ(r.rc, 2) << context(r);
  EXPECT_NE(r.err.find("'simsock:' needs a socket path"), std::string::npos) << r.err;
  const std::string nobody_sock = "simsock:" + d.file("nobody.sock");
  r = run_fw(d, nobody_sock, {});
  EXPECT_EQ(r.rc, 3) << context(r);
  EXPECT_NE(r.err.find("nobody listens there"), std::string::npos) << r.err;
}

}  // namespace

// ---------------------------------------------------------------- lying actuators

// hostsim's lying-actuator faults against jaco-fw (the trust check, the reply bookkeeping,
// the checking stop): each ends in the fault that names it, on the joint it names, with
// every command inside the limits and every actuator back in position mode.
struct LieCase {
  const char *name;
  const char *fault;
  std::vector<std::string> reasons;  // any of these, first in the log
  std::string joint;                 // the joint the log names ("joint N")
};

class FwHilLies : public ::testing::TestWithParam<LieCase> {};

TEST_P(FwHilLies, EndsInTheNamedFault)
{
  const LieCase &c = GetParam();
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, {"--fault", c.fault}));
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--trajectory", "sinusoid", "--duration", "3", "--link-reply-timeout-ms", "25"});
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_NE(std::find(c.reasons.begin(), c.reasons.end(), s.fault), c.reasons.end()) << s.fault;
  EXPECT_NE(r.err.find(s.fault + ", " + c.joint), std::string::npos) << "expected " << c.joint;
  expect_bus_within_limits(hs);
  expect_all_position_mode(hs);
}

INSTANTIATE_TEST_SUITE_P(
    Kinds, FwHilLies,
    ::testing::Values(LieCase{"Jump3Deg", "jump:joint=2,t=1,deg=3", {"POSITION_JUMP"}, "joint 2"},
                      LieCase{"Jump90Deg", "jump:joint=2,t=1,deg=90", {"POSITION_JUMP"}, "joint 2"},
                      LieCase{"FastCreep", "creep:joint=3,t=1,deg_per_cycle=1.2", {"POSITION_JUMP"}, "joint 3"},
                      LieCase{"SlowCreep", "creep:joint=3,t=1,deg_per_cycle=0.05", {"POSITION_JUMP", "POSITION_DRIFT"},
                              "joint 3"},
                      LieCase{"DifferingDuplicates", "dup:joint=4,t=1,differ=1", {"ADDRESS_CONFLICT"}, "joint 4"},
                      LieCase{"StaleRepeats", "stale:joint=5,t=1", {"STALE_REPLY"}, "joint 5"},
                      LieCase{"WrongSource", "wrongsrc:joint=3,as=4,t=1", {"ADDRESS_CONFLICT"}, "joint 4"},
                      LieCase{"StuckEncoder", "stuck:joint=2,t=1", {"POSITION_FROZEN"}, "joint 2"}),
    [](const ::testing::TestParamInfo<LieCase> &i) { return std::string(i.param.name); });

// ---------------------------------------------------------------- a lost 0x204

// 0x203(1) requests to the joint with address dst (joint 3: 0x12) ("words":[1: torque) in hostsim's record.
size_t torque_switch_requests(const std::string &record, int dst)
{
  std::ifstream in(record);
  std::string line;
  size_t n = 0;
  const std::string to = "\"dst\":" + std::to_string(dst) + ",";
  while (std::getline(in, line))
    if (line.find("\"cmd\":515,") != std::string::npos && line.find(to) != std::string::npos &&
        line.find("\"words\":[1,") != std::string::npos)
      ++n;
  return n;
}

// The answer to joint 3's 0x203(1) lost once, then twice: the start-up keeps feeding the
// joints that may be in torque mode, asks joint 3 again and completes; the run ends SAFE
// (both profiles). On the main job's arm (friction, rotor inertia): while the answer is
// due, the switched joints get their holding torque open loop, which that arm holds; on
// hostsim's ideal arm (neither) the wrist runs into its velocity error within ~10 ms.
TEST(FwHil, LostSwitchAnswerIsAskedAgainAndTheStartupCompletes)
{
  for (const char *profile : {"abr2019", "validate"}) {
    for (int lost : {1, 2}) {
      SCOPED_TRACE(std::string(profile) + ", lost " + std::to_string(lost));
      TempDir d;
      Hostsim hs(d, {"--fault", "lose204:joint=3,n=" + std::to_string(lost)});
      ASSERT_TRUE(hs.up());
      FwRun r = run_fw(d, hs.link(), {"--config", JACO_HOSTSIM_INI, "--startup-profile", profile, "--duration", "1"});
      SCOPED_TRACE(context(r));
      EXPECT_EQ(hs.finish(), 0);
      EXPECT_EQ(r.rc, 0);
      EXPECT_EQ(parse_summary(r.out).final_state, "SAFE");
      EXPECT_EQ(torque_switch_requests(hs.record(), 0x12), static_cast<size_t>(lost) + 1u);
      expect_bus_within_limits(hs);
      expect_all_position_mode(hs);
    }
  }
}

// Never answered: SWITCH_TIMEOUT on joint 3 after startup.switch_attempts asks, and every
// actuator, joint 3 too (it did switch), is back in position mode.
TEST(FwHil, NeverAnsweredSwitchIsSwitchTimeoutAndEveryJointReturns)
{
  TempDir d;
  Hostsim hs(d, {"--fault", "lose204:joint=3,n=0"});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--config", JACO_HOSTSIM_INI, "--duration", "1"});
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1);
  EXPECT_EQ(parse_summary(r.out).fault, "SWITCH_TIMEOUT");
  EXPECT_NE(r.err.find("SWITCH_TIMEOUT, joint 3"), std::string::npos);
  EXPECT_EQ(torque_switch_requests(hs.record(), 0x12), 3u);  // switch_attempts
  expect_bus_within_limits(hs, 0);
  expect_all_position_mode(hs);
}
