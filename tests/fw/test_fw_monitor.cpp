// jaco-fw --monitor on jaco-hostsim over a pty, lockstep: hostsim's record of
// the bus holds only allow-listed requests, every actuator stays in position
// mode, the printed values are hostsim's truth within the sensors' resolution;
// discovery failures, SIGINT and bad options.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <lcm/eventlog.h>

#include "hil_util.h"

extern "C" {
#include "jaco_sim_truth_t.h"
}

using namespace hil;

namespace {

constexpr int kPositionHold = 2, kSafe = 6;

std::string context(const FwRun &r) { return "stdout:\n" + r.out + "\nstderr:\n" + r.err; }

// One printed poll line (docs/bringup.md, "Reading the monitor").
struct Poll {
  long n = 0;
  int replied = 0;
  std::array<double, 6> q_deg{}, qd_deg_s{}, tau_Nm{}, i_A{};
  std::string err;
};

bool parse_group(std::istringstream &in, const std::string &name, std::array<double, 6> &v)
{
  std::string tok;
  if (!(in >> tok) || tok != name) return false;
  for (int j = 0; j < 6; j++) {
    if (!(in >> tok)) return false;
    char *end = nullptr;
    v[j] = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') return false;
  }
  return true;
}

std::vector<Poll> parse_polls(const std::string &out, size_t *bad_lines)
{
  std::vector<Poll> v;
  *bad_lines = 0;
  std::istringstream all(out);
  std::string line;
  while (std::getline(all, line)) {
    if (line.rfind("monitor ", 0) != 0) continue;
    std::istringstream in(line);
    Poll p;
    std::string w, t_key, rep_key, rep;
    double t;
    bool ok = static_cast<bool>(in >> w >> p.n >> t_key >> t >> rep_key >> rep) && t_key == "t" && rep_key == "replied";
    if (ok) p.replied = static_cast<int>(std::strtol(rep.c_str(), nullptr, 16));
    ok = ok && parse_group(in, "q_deg", p.q_deg) && parse_group(in, "qd_deg_s", p.qd_deg_s) &&
         parse_group(in, "tau_Nm", p.tau_Nm) && parse_group(in, "I_A", p.i_A);
    std::string e;
    ok = ok && static_cast<bool>(in >> e) && e == "err";
    std::getline(in, p.err);
    if (ok) {
      v.push_back(p);
    } else {
      (*bad_lines)++;
    }
  }
  return v;
}

// Hostsim's truth per completed cycle (lockstep: the replies of that cycle's
// commands are built from the state the message carries).
struct TruthRow {
  std::array<double, 6> robot_deg{}, qd_dh{}, tau_sensor_dh{};
  std::array<int, 6> mode{};
};
std::map<long, TruthRow> read_truth(const std::string &path)
{
  std::map<long, TruthRow> rows;
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return rows;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    jaco_sim_truth_t m;
    if (std::string(ev->channel) == "JACO_SIM_TRUTH" && jaco_sim_truth_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
      TruthRow r;
      for (int j = 0; j < 6; j++) {
        r.robot_deg[j] = m.robot_position_deg[j];
        r.qd_dh[j] = m.qd_dh_rads[j];
        r.tau_sensor_dh[j] = m.tau_sensor_Nm[j];
        r.mode[j] = m.mode[j];
      }
      rows[(long)m.cycles] = r;  // the one at exit repeats the last cycle
      jaco_sim_truth_t_decode_cleanup(&m);
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return rows;
}

// Every line of hostsim's record: 0x01 from the host to a joint, zero data,
// the joint in position mode.
struct RecordScan {
  size_t lines = 0, allowed = 0;
  std::string first_other;
};
RecordScan scan_record(const std::string &path)
{
  static const std::regex allowed(
      R"(^\{"t":[^,]+,"mode":"position","msg":\{"v":1,"cmd":1,"name":"GET_ACTUALPOSITION","src":0,"dst":(16|17|18|19|20|21),"words":\[0,0,0,0\],.*\}\}$)");
  RecordScan s;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    s.lines++;
    if (std::regex_match(line, allowed)) {
      s.allowed++;
    } else if (s.first_other.empty()) {
      s.first_other = line;
    }
  }
  return s;
}

std::string summary_value(const std::string &out, const std::string &key)
{
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) {
      size_t p = line.find_first_not_of(' ', key.size());
      return p == std::string::npos ? "" : line.substr(p);
    }
  }
  return "";
}

// Robot convention on the bus: torque_robot = s * tau_DH, s = (-1, 1, 1, 1, 1, 1) (docs/hostsim.md).
constexpr std::array<double, 6> kSign = {-1, 1, 1, 1, 1, 1};

}  // namespace

TEST(FwMonitor, PollsOnlyAllowListedRequestsAndPrintsTheTruth)
{
  TempDir d;
  Hostsim hs(d, {});  // HOME pose: not gravity-neutral, torques far from 0
  ASSERT_TRUE(hs.up());
  const int kPolls = 60;
  FwRun r = run_fw(d, hs.link(), {"--monitor", "--monitor-rate", "50", "--duration", "1.2", "--monitor-print-every", "1"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  EXPECT_EQ(summary_value(r.out, "final state"), "SAFE");
  EXPECT_EQ(summary_value(r.out, "fault"), "NONE");
  EXPECT_EQ(summary_value(r.out, "stop"), "duration");
  EXPECT_EQ(summary_value(r.out, "polls"), std::to_string(kPolls) + " (lockstep, 50 Hz)");
  EXPECT_NE(r.out.find("refused 0\n"), std::string::npos) << r.out;

  // The bus: discovery and the polls, nothing else, every joint in position mode.
  RecordScan rec = scan_record(hs.record());
  EXPECT_EQ(rec.lines, 6u * (kPolls + 1));
  EXPECT_EQ(rec.allowed, rec.lines) << rec.first_other;

  // The printed values against the truth of the cycle each poll closed
  // (discovery is cycle 1, poll k cycle k + 1).
  size_t bad = 0;
  std::vector<Poll> polls = parse_polls(r.out, &bad);
  EXPECT_EQ(bad, 0u) << r.out;
  ASSERT_EQ(polls.size(), static_cast<size_t>(kPolls)) << r.out;
  std::map<long, TruthRow> truth = read_truth(hs.truth());
  ASSERT_GE(truth.size(), static_cast<size_t>(kPolls + 1));
  // Encoder: 3,686,400 / 2,534,400 counts per turn (1e-4 / 1.4e-4 deg), printed
  // to 1e-4 deg. Torque sensor: bias |b| <= 0.3 Nm plus noise sigma 0.1 Nm,
  // printed to 1e-3. Velocity: the true rate, float32, printed to 1e-3.
  const double kPosTol = 1.5e-4 + 5e-5 + 5e-5, kTauTol = 0.3 + 5 * 0.1, kVelTol = 1e-3;
  std::array<double, 6> tau_min{}, tau_max{};
  tau_min.fill(1e9);
  tau_max.fill(-1e9);
  for (size_t i = 0; i < polls.size(); i++) {
    const Poll &p = polls[i];
    EXPECT_EQ(p.n, static_cast<long>(i + 1));
    EXPECT_EQ(p.replied, 0x3F) << "poll " << p.n;
    EXPECT_EQ(p.err, " -") << "poll " << p.n;
    auto it = truth.find(p.n + 1);
    ASSERT_NE(it, truth.end()) << "no truth for poll " << p.n;
    const TruthRow &t = it->second;
    for (int j = 0; j < 6; j++) {
      EXPECT_EQ(t.mode[j], 0) << "joint " << j + 1 << " left position mode at poll " << p.n;
      EXPECT_NEAR(p.q_deg[j], t.robot_deg[j], kPosTol) << "joint " << j + 1 << " poll " << p.n;
      EXPECT_NEAR(p.qd_deg_s[j], kSign[j] * t.qd_dh[j] * 180.0 / M_PI, kVelTol) << "joint " << j + 1;
      EXPECT_NEAR(p.tau_Nm[j], kSign[j] * t.tau_sensor_dh[j], kTauTol) << "joint " << j + 1 << " poll " << p.n;
      tau_min[j] = std::min(tau_min[j], p.tau_Nm[j]);
      tau_max[j] = std::max(tau_max[j], p.tau_Nm[j]);
    }
  }
  // The torque column is read each poll, not printed once: the sensor's noise shows.
  for (int j = 0; j < 6; j++) EXPECT_GT(tau_max[j] - tau_min[j], 0.01) << "joint " << j + 1;
  // Joints 2 and 3 carry the arm at HOME: far from zero, so a sign or word error shows.
  EXPECT_GT(std::fabs(polls[0].tau_Nm[1]) + std::fabs(polls[0].tau_Nm[2]), 3.0);
  for (const auto &kv : truth)
    for (int j = 0; j < 6; j++) EXPECT_EQ(kv.second.mode[j], 0) << "cycle " << kv.first;

  // Telemetry: one joint-state and status message per step (discovery + polls),
  // all in POSITION_HOLD, and the transitions INIT -> DISCOVERY -> POSITION_HOLD -> SAFE.
  FwLog log = read_fw_log(r.log);
  EXPECT_EQ(log.joint_msgs, kPolls + 1);
  ASSERT_EQ(log.status.size(), static_cast<size_t>(kPolls + 1));
  for (const auto &s : log.status) {
    EXPECT_EQ(s.state, kPositionHold) << s.cycle;
    EXPECT_EQ(s.replied_mask, 0x3F) << s.cycle;
  }
  ASSERT_EQ(log.events.size(), 3u);
  EXPECT_EQ(log.events[1].to, kPositionHold);
  EXPECT_EQ(log.events[2].to, kSafe);
}

// The default print interval: one line every rate_hz polls.
TEST(FwMonitor, PrintsOneLineEveryRatePollsByDefault)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--monitor", "--monitor-rate", "20", "--duration", "3"});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  size_t bad = 0;
  std::vector<Poll> polls = parse_polls(r.out, &bad);
  EXPECT_EQ(bad, 0u);
  ASSERT_EQ(polls.size(), 3u) << r.out;
  EXPECT_EQ(polls[0].n, 20);
  EXPECT_EQ(polls[2].n, 60);
  EXPECT_EQ(scan_record(hs.record()).allowed, 6u * 61u);
}

// A silent actuator: discovery fails with the start-up's reason, the bus saw
// only the discovery requests, exit 1.
TEST(FwMonitor, DiscoveryTimeoutNamesTheJoint)
{
  TempDir d;
  Hostsim hs(d, {"--fault", "silent:joint=3"});
  ASSERT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(), {"--monitor", "--duration", "1"});
  EXPECT_EQ(hs.finish(), 0);
  EXPECT_EQ(r.rc, 1) << context(r);
  EXPECT_NE(r.err.find("FAULT DISCOVERY_TIMEOUT on joint 3"), std::string::npos) << r.err;
  EXPECT_EQ(summary_value(r.out, "fault"), "DISCOVERY_TIMEOUT");
  RecordScan rec = scan_record(hs.record());
  EXPECT_EQ(rec.lines, 6u);
  EXPECT_EQ(rec.allowed, rec.lines) << rec.first_other;
}

// Until SIGINT (duration 0): exit 0 in SAFE, stop "signal".
TEST(FwMonitor, StopsOnSigint)
{
  TempDir d;
  Hostsim hs(d, {});
  ASSERT_TRUE(hs.up());
  FwRun r;
  r.log = d.file("fw.lcmlog");
  std::vector<std::string> argv = {JACO_FW_EXE, "--device", hs.link(), "--clock", "lockstep", "--monitor",
                                   "--monitor-print-every", "100", "--lcm-url", "file://" + r.log + "?mode=w"};
  pid_t pid = spawn(argv, d.file("fw.out"), d.file("fw.err"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_text(d.file("fw.out"), "monitor 300 ", 60.0)) << read_text(d.file("fw.err"));
  kill(pid, SIGINT);
  r.rc = wait_exit(pid, 30.0);
  r.out = read_text(d.file("fw.out"));
  r.err = read_text(d.file("fw.err"));
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << context(r);
  EXPECT_EQ(summary_value(r.out, "stop"), "signal");
  EXPECT_EQ(summary_value(r.out, "final state"), "SAFE");
  RecordScan rec = scan_record(hs.record());
  EXPECT_GE(rec.lines, 6u * 300u);
  EXPECT_EQ(rec.allowed, rec.lines) << rec.first_other;
  Truth t = last_truth(hs.truth());
  ASSERT_TRUE(t.ok);
  for (int j = 0; j < 6; j++) EXPECT_EQ(t.mode[j], 0);
}

// Realtime pacing against hostsim in realtime: rate_hz x duration polls in
// about the duration (a functional check, not a timing benchmark).
TEST(FwMonitor, RealtimeClockPacesThePolls)
{
  TempDir d;
  Hostsim hs(d, {}, "realtime");
  ASSERT_TRUE(hs.up());
  const auto t0 = std::chrono::steady_clock::now();
  FwRun r = run_fw(d, hs.link(), {"--clock", "realtime", "--monitor", "--monitor-rate", "100", "--duration", "0.5",
                                  "--monitor-print-every", "10"});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  hs.terminate();
  ASSERT_EQ(r.rc, 0) << context(r);
  EXPECT_EQ(summary_value(r.out, "polls"), "50 (realtime, 100 Hz)");
  EXPECT_GE(wall, 0.45);
  RecordScan rec = scan_record(hs.record());
  EXPECT_EQ(rec.allowed, rec.lines) << rec.first_other;
  EXPECT_EQ(rec.lines, 6u * 51u);
}

// Bad values of the new options: exit 2 naming the option, nothing opened
// (the device does not exist: opening it would be exit 3).
TEST(FwMonitor, BadOptionsAreUsageErrors)
{
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{"--monitor", "--monitor-rate", "0"}, "monitor-rate"},
      {{"--monitor", "--monitor-rate", "1001"}, "monitor-rate"},
      {{"--monitor", "--monitor-rate", "fast"}, "monitor-rate"},
      {{"--monitor", "--monitor-rate", "nan"}, "monitor-rate"},
      {{"--monitor", "--monitor-rate"}, "monitor-rate"},
      {{"--monitor", "--monitor-rate-hz", "-5"}, "monitor-rate-hz"},
      {{"--monitor", "--monitor-print-every", "-1"}, "monitor-print-every"},
      {{"--monitor", "--monitor-print-every", "2.5"}, "monitor-print-every"},
      {{"--monitor=maybe"}, "monitor"},
      {{"--monitor-enabled=2"}, "monitor-enabled"},
      {{"--monitor", "--monitor-rat", "50"}, "monitor-rat"},
      {{"--monitor", "--clock", "realtime", "--monitor-rate", "100", "--link-reply-timeout-ms", "10"},
       "reply-timeout-ms"},
  };
  for (const Case &c : cases) {
    TempDir d;
    FwRun r = run_fw(d, "/nonexistent/jaco-monitor-tty", c.args);
    std::string line;
    for (const auto &a : c.args) line += a + " ";
    EXPECT_EQ(r.rc, 2) << line << "\n" << context(r);
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << line << "\n" << r.err;
  }
  // The options are listed, and a monitor run that cannot open its device is a set-up failure.
  TempDir d;
  FwRun h = run_fw(d, "/dev/null", {"--help", "monitor"});
  EXPECT_EQ(h.rc, 0);
  EXPECT_NE(h.out.find("--monitor-enabled, --monitor"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--monitor-rate-hz, --monitor-rate"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--monitor-print-every"), std::string::npos) << h.out;
  FwRun o = run_fw(d, "/nonexistent/jaco-monitor-tty", {"--monitor", "--duration", "1"});
  EXPECT_EQ(o.rc, 3) << context(o);
}
