// The MCU image closed on hostsim: jaco-fw-mcu-*.elf in qemu (mps2-an500,
// Cortex-M7), UART0 on hostsim's simulation link socket (lockstep), UART1 on
// a socket jaco-uart-bridge reads and republishes on LCM (file:// log).
//  - the main job's scenario ends SAFE within the main job's bounds, and
//    hostsim's command record is byte-identical to the PC build's (jaco-fw
//    with the same options);
//  - the telemetry arrives through the bridge as jaco-fw's does: one joint
//    message per cycle, the same measured and commanded values as the PC's;
//  - the fault cases of the Linux HIL suite that apply to the MCU (silent
//    actuator, NaN, comm loss by corruption, stop request from the bridge)
//    end in the same named faults, every actuator back in position mode.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "hil_util.h"

using namespace hil;

namespace {

const std::vector<std::string> kIdealArm = {"--no-friction", "--no-armature"};
constexpr int kFault = 7;

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string> &b)
{
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The board an image runs on: qemu's machine and the tree holding its images.
struct Board {
  const char *machine;
  const char *elf_dir;
  const char *bus_baud;
};
const Board kM7 = {"mps2-an500", JMH_ELF_DIR, JMH_BUS_BAUD};
#ifdef JMH_N2_ELF_DIR
const Board kM4 = {"netduinoplus2", JMH_N2_ELF_DIR, JMH_N2_BUS_BAUD};
#endif

std::string elf(const Board &b, const std::string &name)
{
  return std::string(b.elf_dir) + "/jaco-fw-mcu-" + name + ".elf";
}

struct McuRun {
  int rc = -1;          // qemu's exit code: the image's (semihosting exit)
  int bridge_rc = -1;
  std::string out;      // the image's console (status lines and the summary)
  std::string bridge_out, bridge_err, qemu_err;
  std::string log;      // the bridge's LCM log
};

std::string context(const McuRun &r)
{
  return "console:\n" + r.out + "\nqemu stderr:\n" + r.qemu_err + "\nbridge:\n" + r.bridge_out + r.bridge_err;
}

// Runs the image against the simulator listening at sim_sock. If stop_after_s
// >= 0, the bridge gets SIGINT that long after the image reports RUNNING.
McuRun run_mcu(const TempDir &d, const std::string &image, const std::string &sim_sock, double stop_after_s = -1,
               const Board &board = kM7, double timeout_s = 600)
{
  McuRun r;
  r.log = d.file("mcu.lcmlog");
  const std::string tel = d.file("tel.sock");
  pid_t q = spawn({JMH_QEMU, "-M", board.machine, "-nographic", "-monitor", "none", "-semihosting-config",
                   "enable=on,target=native", "-kernel", elf(board, image), "-chardev",
                   "socket,id=bus,path=" + sim_sock, "-serial", "chardev:bus", "-chardev",
                   "socket,id=tel,path=" + tel + ",server=on,wait=on", "-serial", "chardev:tel"},
                  d.file("qemu.out"), d.file("qemu.err"));
  if (q <= 0) return r;
  pid_t b = -1;
  if (wait_for_path(tel, 30.0)) {
    b = spawn({JMH_BRIDGE, "--device", "unix:" + tel, "--lcm-url", "file://" + r.log + "?mode=w"},
              d.file("bridge.out"), d.file("bridge.err"));
  }
  if (b > 0 && stop_after_s >= 0) {
    if (wait_for_text(d.file("qemu.out"), "-> RUNNING", 120.0)) {
      std::this_thread::sleep_for(std::chrono::duration<double>(stop_after_s));
      kill(b, SIGINT);
    }
  }
  r.rc = wait_exit(q, timeout_s);
  r.bridge_rc = b > 0 ? wait_exit(b, 60.0) : -1;
  r.out = read_text(d.file("qemu.out"));
  r.qemu_err = read_text(d.file("qemu.err"));
  r.bridge_out = read_text(d.file("bridge.out"));
  r.bridge_err = read_text(d.file("bridge.err"));
  return r;
}

// The image counts every heap call (newlib's, through the linker's --wrap): some
// at start-up (stdio's buffers; a count of 0 there would mean the count is not
// wired), none once the cycles run.
void expect_no_heap_in_the_cycles(const McuRun &r)
{
  static const std::regex re(R"(mcu heap calls\s+(\d+) before the cycles, (\d+) during them)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, re)) << "no heap line on the console";
  EXPECT_GT(std::stol(m[1]), 0) << "no heap call at all: the count is not wired";
  EXPECT_EQ(std::stol(m[2]), 0) << "the cycles allocated";
}

void expect_all_position_mode(const Hostsim &hs)
{
  Truth t = last_truth(hs.truth());
  ASSERT_TRUE(t.ok) << "no ground truth in " << hs.truth();
  for (int j = 0; j < 6; j++) EXPECT_EQ(t.mode[j], 0) << "joint " << j + 1 << " left in torque mode";
}

// First line where two records differ, with its number (0: identical).
std::pair<size_t, std::string> first_difference(const std::string &a, const std::string &b)
{
  std::ifstream fa(a), fb(b);
  std::string la, lb;
  size_t n = 0;
  for (;;) {
    n++;
    bool ga = static_cast<bool>(std::getline(fa, la)), gb = static_cast<bool>(std::getline(fb, lb));
    if (!ga && !gb) return {0, ""};
    if (ga != gb || la != lb) return {n, "MCU: " + (ga ? la : "<end>") + "\nPC:  " + (gb ? lb : "<end>")};
  }
}

}  // namespace

// The main job's scenario on the PC (jaco-fw): the record it leaves in dpc.
std::string pc_main_job(const TempDir &dpc, const Board &board, const std::vector<std::string> &extra)
{
  Hostsim hs(dpc, {}, "lockstep", true);
  EXPECT_TRUE(hs.up());
  FwRun r = run_fw(dpc, hs.socket_link(), cat({"--config", JACO_HOSTSIM_INI, "--controller", "ct_joint_pd",
                                               "--trajectory", "sinusoid", "--duration", "16",
                                               "--baud", board.bus_baud}, extra));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 0) << r.out << r.err;
  return hs.record();
}

// The main job's scenario (scripts/main-job.sh): hostsim's full arm, its friction as
// feed-forward, ct_joint_pd on the eq 5.3 sinusoid for 16 s, in lockstep.
TEST(McuHil, MainJobEndsSafeAndCommandsWhatThePcBuildCommands)
{
  TempDir d;
  TempDir dpc;
  const std::string pc_record = pc_main_job(dpc, kM7, {});
  Hostsim hs(d, {}, "lockstep", true);
  ASSERT_TRUE(hs.up());
  McuRun r = run_mcu(d, "mainjob", d.file("sim.sock"));
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.final_state, "SAFE");
  // The main job's bounds (tests/fw: RMS 0.14-0.71 deg measured).
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], 1.0) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], 2.0) << "joint " << j + 1;
  }
  expect_all_position_mode(hs);
  expect_no_heap_in_the_cycles(r);
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  EXPECT_GE(rc.torque_cmds, 6u * 8000u);
  // Both builds compute in IEEE double with contraction off and the model's own
  // sin/cos: the simulated actuators receive the same bytes.
  auto diff = first_difference(hs.record(), pc_record);
  EXPECT_EQ(diff.first, 0u) << "records differ from line " << diff.first << ":\n" << diff.second;
  // Telemetry through the bridge: every cycle's messages, none lost on the way.
  EXPECT_EQ(r.bridge_rc, 0);
  FwLog log = read_fw_log(r.log);
  EXPECT_GE(log.joint_msgs, 8000);
  EXPECT_GE(log.status.size(), 8000u);
  EXPECT_NE(r.out.find("dropped 0,"), std::string::npos);
  EXPECT_NE(log.events.size(), 0u);
}

// A fault case on hostsim's modelled arm: the image ends in the named fault
// (exit 1), nothing beyond the limits reached the bus, and every actuator is
// back in position mode. The run and the record are returned for more checks.
struct FaultRun {
  McuRun r;
  RecordCheck rc;
};
FaultRun expect_fault(const std::vector<std::string> &hostsim_args, const std::string &image, const std::string &fault)
{
  TempDir d;
  Hostsim hs(d, cat(kIdealArm, hostsim_args), "lockstep", true);
  FaultRun f;
  EXPECT_TRUE(hs.up());
  if (!hs.up()) return f;
  f.r = run_mcu(d, image, d.file("sim.sock"));
  SCOPED_TRACE(context(f.r));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(f.r.rc, 1);
  Summary s = parse_summary(f.r.out);
  EXPECT_EQ(s.final_state, "FAULT");
  EXPECT_EQ(s.fault, fault);
  expect_no_heap_in_the_cycles(f.r);
  f.rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(f.rc.violations, 0u) << f.rc.first_violation;
  expect_all_position_mode(hs);
  // The fault transition reached the PC through the bridge.
  FwLog log = read_fw_log(f.r.log);
  bool faulted = false;
  for (const auto &ev : log.events) faulted = faulted || ev.to == kFault;
  EXPECT_TRUE(faulted) << "no transition to FAULT in the bridge's log";
  return f;
}

TEST(McuHil, SilentActuatorIsCommLossAndEveryOtherJointReturnsToPosition)
{
  FaultRun f = expect_fault({"--fault", "silent:joint=3,t=1"}, "faults", "COMM_LOSS");
  EXPECT_NE(f.r.out.find("COMM_LOSS, joint 3"), std::string::npos) << f.r.out;
  for (int j : {0, 1, 3, 4, 5}) EXPECT_GE(f.rc.mode_switch_to_position[j], 1u) << "joint " << j + 1;
}

TEST(McuHil, NanMeasurementIsNonfinite)
{
  FaultRun f = expect_fault({"--fault", "nan:joint=4,t=1"}, "sinus4", "NONFINITE");
  // The flight recorder's last cycles on the console.
  EXPECT_NE(f.r.out.find("flight recorder, last"), std::string::npos) << f.r.out;
}

TEST(McuHil, HeavyCorruptionIsCommLoss)
{
  expect_fault({"--framing", "framed", "--fault", "corrupt:rate=0.02,t=1"}, "sinus4_framed", "COMM_LOSS");
}

// The operator's stop: SIGINT to the bridge sends the stop frame; the image runs
// its controlled stop and ends SAFE, every joint back in position mode.
TEST(McuHil, StopRequestFromTheBridgeEndsSafeInPositionMode)
{
  TempDir d;
  Hostsim hs(d, kIdealArm, "lockstep", true);
  ASSERT_TRUE(hs.up());
  McuRun r = run_mcu(d, "endless", d.file("sim.sock"), 3.0);
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 0);
  Summary s = parse_summary(r.out);
  EXPECT_EQ(s.final_state, "SAFE");
  EXPECT_NE(r.out.find("stop                   signal"), std::string::npos);
  EXPECT_NE(r.out.find("RUNNING -> STOPPING (STOP_REQUEST)"), std::string::npos);
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  for (int j = 0; j < 6; j++) EXPECT_GE(rc.mode_switch_to_position[j], 1u) << "joint " << j + 1;
  expect_all_position_mode(hs);
}

#ifdef JMH_N2_ELF_DIR
// The Cortex-M4F (netduinoplus2, STM32F405: single-precision FPU only) with the
// model in float on its FPU and the rest of the core in double (soft-float):
// it ends SAFE within the main job's bounds, and its commands are the PC's in
// the same configuration, byte for byte (float and double are IEEE on both, with
// contraction off and the model's own sin/cos).
TEST(McuHil, CortexM4MainJobWithTheModelInFloatCommandsWhatThePcFloatBuildCommands)
{
  TempDir d;
  TempDir dpc;
  const std::string pc_record = pc_main_job(dpc, kM4, {"--model-scalar", "float"});
  Hostsim hs(d, {}, "lockstep", true);
  ASSERT_TRUE(hs.up());
  McuRun r = run_mcu(d, "mainjob_float", d.file("sim.sock"), -1, kM4);
  SCOPED_TRACE(context(r));
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("model float"), std::string::npos);
  expect_no_heap_in_the_cycles(r);
  Summary s = parse_summary(r.out);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.final_state, "SAFE");
  for (int j = 0; j < 6; j++) {
    EXPECT_LT(s.rms_deg[j], 1.0) << "joint " << j + 1;
    EXPECT_LT(s.max_deg[j], 2.0) << "joint " << j + 1;
  }
  expect_all_position_mode(hs);
  RecordCheck rc = check_record(hs.record(), default_tau_max(), default_tau_rate());
  EXPECT_EQ(rc.violations, 0u) << rc.first_violation;
  auto diff = first_difference(hs.record(), pc_record);
  EXPECT_EQ(diff.first, 0u) << "records differ from line " << diff.first << ":\n" << diff.second;
  EXPECT_EQ(r.bridge_rc, 0);
  FwLog log = read_fw_log(r.log);
  EXPECT_GE(log.joint_msgs, 8000);
}
#endif
