// jaco-ros-bridge: jaco-fw's LCM telemetry as ROS 1 topics (docs/ros.md). Its own process:
// it only listens to LCM and only publishes on ROS; it has no command input of any kind.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <lcm/lcm.h>
#include <poll.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "jaco/safety.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_fw_status_t.h"
#include "ros_joint_map.h"

namespace {

// Exit codes (--help repeats them).
constexpr int kExitOk = 0;         // stopped by SIGINT/SIGTERM, or a file:// log ended
constexpr int kExitRuntime = 1;    // LCM failed while running
constexpr int kExitUsage = 2;      // bad option or value, LCM URL refused
constexpr int kExitNoMaster = 3;   // no ROS master within --master-wait

const char* kUsage =
    "usage: jaco-ros-bridge [--lcm-url URL] [--prefix NAME] [--status-rate HZ]\n"
    "                       [--master-wait S] [--finger-scale K] [--help]\n"
    "\n"
    "Republishes jaco-fw's LCM telemetry on ROS 1 (master from ROS_MASTER_URI, default\n"
    "http://localhost:11311):\n"
    "  JACO_FW_JOINTS -> /joint_states   sensor_msgs/JointState, one per message: the six arm\n"
    "                    joints and three fingers with kinova-ros's names (PREFIX_joint_1..6,\n"
    "                    PREFIX_joint_finger_1..3) and angles (its j2n6s300 URDF: Kinova's\n"
    "                    actuator angles in rad), velocity, effort (Nm); stamp = ROS time at\n"
    "                    receipt\n"
    "  JACO_FW_STATUS -> /diagnostics    diagnostic_msgs/DiagnosticArray at --status-rate:\n"
    "                    state, fault, cycle overruns (deadline misses), bus counters\n"
    "This program takes no commands: it never publishes on LCM and subscribes to no ROS topic,\n"
    "so nothing on ROS can move the arm through it.\n"
    "Options:\n"
    "  --lcm-url URL      LCM provider to listen on (default: LCM's default, LCM_DEFAULT_URL);\n"
    "                     file:///LOG?speed=1 replays a log and ends with it\n"
    "  --prefix NAME      joint name prefix, the kinova-ros robot type (default j2n6s300)\n"
    "  --status-rate HZ   /diagnostics rate, 1 .. 10 (default 2)\n"
    "  --master-wait S    wait up to S seconds for the ROS master, 0 .. 3600 (default 10)\n"
    "  --finger-scale K   finger joint rad = reported actuator deg * K * pi/180, 0 .. 100\n"
    "                     (default 1)\n"
    "Exit codes: 0 stopped by SIGINT/SIGTERM or the file:// log ended, 1 LCM failed while\n"
    "running, 2 bad option or value or an LCM URL that cannot be opened, 3 no ROS master.\n";

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Options {
  std::string lcm_url;  // empty: LCM's default
  std::string prefix = "j2n6s300";
  double status_rate_hz = 2.0;
  double master_wait_s = 10.0;
  double finger_scale = 1.0;
};

bool parse_number(const char* s, double lo, double hi, double* v) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) return false;
  *v = x;
  return true;
}

// Returns -1 to go on, else the exit code.
int parse_args(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return std::fflush(stdout) == 0 && !std::ferror(stdout) ? kExitOk : kExitRuntime;
    }
    // roscpp's own remapping arguments (name:=value) are left to ros::init.
    if (a.find(":=") != std::string::npos) continue;
    std::string key = a, val;
    bool have_val = false;
    if (a.rfind("--", 0) == 0 && a.find('=') != std::string::npos) {
      key = a.substr(0, a.find('='));
      val = a.substr(a.find('=') + 1);
      have_val = true;
    }
    const bool known = key == "--lcm-url" || key == "--prefix" || key == "--status-rate" ||
                       key == "--master-wait" || key == "--finger-scale";
    if (!known) {
      std::fprintf(stderr, "jaco-ros-bridge: unknown argument '%s' (see --help)\n", a.c_str());
      return kExitUsage;
    }
    if (!have_val) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "jaco-ros-bridge: %s needs a value (see --help)\n", key.c_str());
        return kExitUsage;
      }
      val = argv[++i];
    }
    bool ok = true;
    if (key == "--lcm-url") {
      ok = !val.empty();
      o->lcm_url = val;
    } else if (key == "--prefix") {
      // A ROS graph name: letters, digits and '_', not starting with a digit.
      ok = !val.empty() && !std::isdigit(static_cast<unsigned char>(val[0]));
      for (char c : val) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
      o->prefix = val;
    } else if (key == "--status-rate") {
      ok = parse_number(val.c_str(), 1.0, 10.0, &o->status_rate_hz);
    } else if (key == "--master-wait") {
      ok = parse_number(val.c_str(), 0.0, 3600.0, &o->master_wait_s);
    } else {
      ok = parse_number(val.c_str(), 0.0, 100.0, &o->finger_scale);
    }
    if (!ok) {
      std::fprintf(stderr, "jaco-ros-bridge: bad value '%s' for %s (see --help)\n", val.c_str(), key.c_str());
      return kExitUsage;
    }
  }
  return -1;
}

// What the last JACO_FW_STATUS said, and the counters at the last /diagnostics message
// (a counter that grew since then raises the level to WARN).
struct StatusSeen {
  bool any = false;
  jaco_fw_status_t last{};
  std::chrono::steady_clock::time_point at{};
  int64_t joints_messages = 0;
  int64_t deadline_misses_reported = 0;
  int64_t telemetry_drops_reported = 0;
  int64_t bus_faults_reported = 0;  // missing + late + corrupt + error
};

struct Bridge {
  Options opt;
  jrb::JointMap map = jrb::joint_map();
  std::array<std::string, jrb::kJoints> names;
  ros::Publisher joints_pub;
  ros::Publisher diag_pub;
  StatusSeen status;
  int64_t decode_errors = 0;
};

// A message that does not decode is counted (in /diagnostics) and named once on stderr: a
// log of another version of the types (their fingerprint) never decodes.
void note_decode_error(Bridge* b, const char* channel) {
  if (b->decode_errors++ == 0)
    std::fprintf(stderr, "jaco-ros-bridge: a %s message does not decode (another version of lcmtypes/?); "
                 "counted in /diagnostics decode_errors\n", channel);
}

void on_joints(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* b = static_cast<Bridge*>(user);
  jaco_fw_joint_state_t m;
  if (jaco_fw_joint_state_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &m) < 0) {
    note_decode_error(b, "JACO_FW_JOINTS");
    return;
  }
  sensor_msgs::JointState js;
  js.header.stamp = ros::Time::now();
  js.name.assign(b->names.begin(), b->names.end());
  js.position.resize(jrb::kJoints);
  js.velocity.resize(jrb::kJoints);
  js.effort.resize(jrb::kJoints);
  for (int j = 0; j < jrb::kArmJoints; ++j) {
    const auto u = static_cast<size_t>(j);
    js.position[u] = jrb::dh_to_urdf_position(b->map, j, m.q_rad[j]);
    js.velocity[u] = jrb::dh_to_urdf_rate(b->map, j, m.qd_rad_s[j]);
    js.effort[u] = jrb::dh_to_urdf_rate(b->map, j, m.tau_meas_Nm[j]);
  }
  // Fingers: position only (no rate or torque on the bus), as kinova-ros publishes them.
  for (int k = 0; k < jrb::kFingers; ++k) {
    const auto u = static_cast<size_t>(jrb::kArmJoints + k);
    js.position[u] = jrb::finger_to_urdf_position(m.finger_pos_deg[k], b->opt.finger_scale);
    js.velocity[u] = 0.0;
    js.effort[u] = 0.0;
  }
  jaco_fw_joint_state_t_decode_cleanup(&m);
  b->joints_pub.publish(js);
  ++b->status.joints_messages;
}

void on_status(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* b = static_cast<Bridge*>(user);
  jaco_fw_status_t m;
  if (jaco_fw_status_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &m) < 0) {
    note_decode_error(b, "JACO_FW_STATUS");
    return;
  }
  b->status.last = m;
  b->status.any = true;
  b->status.at = std::chrono::steady_clock::now();
  jaco_fw_status_t_decode_cleanup(&m);
}

diagnostic_msgs::KeyValue kv(const char* key, const std::string& value) {
  diagnostic_msgs::KeyValue k;
  k.key = key;
  k.value = value;
  return k;
}
diagnostic_msgs::KeyValue kv(const char* key, long long value) { return kv(key, std::to_string(value)); }

// One /diagnostics message: ERROR on a latched fault or FAULT, STALE when no STATUS came in
// the last second, WARN when overruns, telemetry drops or bus faults grew since the last
// message, else OK.
void publish_status(Bridge* b, double joints_rate_hz) {
  StatusSeen& s = b->status;
  diagnostic_msgs::DiagnosticStatus d;
  d.name = "jaco-fw: controller";
  d.hardware_id = b->opt.prefix;
  const auto now = std::chrono::steady_clock::now();
  const bool fresh = s.any && now - s.at < std::chrono::seconds(1);
  if (!s.any) {
    d.level = diagnostic_msgs::DiagnosticStatus::STALE;
    d.message = "no JACO_FW_STATUS received";
  } else {
    const jaco_fw_status_t& m = s.last;
    const int64_t bus = int64_t{m.missing_total} + m.late_total + m.corrupt_total + m.error_total;
    const char* state = jc_state_name(static_cast<jc_state>(m.state));
    const char* fault = jc_reason_name(static_cast<jc_reason>(m.fault));
    d.message = state;
    if (!fresh) {
      d.level = diagnostic_msgs::DiagnosticStatus::STALE;
      d.message += ", no JACO_FW_STATUS for more than 1 s";
    } else if (m.fault != 0 || m.state == JC_STATE_FAULT) {
      d.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      d.message += std::string(", fault ") + fault;
    } else if (m.deadline_misses > s.deadline_misses_reported || m.telemetry_drops > s.telemetry_drops_reported ||
               bus > s.bus_faults_reported) {
      d.level = diagnostic_msgs::DiagnosticStatus::WARN;
      d.message += ", cycle overruns, telemetry drops or bus faults grew";
    } else {
      d.level = diagnostic_msgs::DiagnosticStatus::OK;
    }
    d.values.push_back(kv("state", state));
    d.values.push_back(kv("state_code", m.state));
    d.values.push_back(kv("fault", fault));
    d.values.push_back(kv("fault_code", m.fault));
    d.values.push_back(kv("cycle", static_cast<long long>(m.cycle)));
    d.values.push_back(kv("cycle_overruns", static_cast<long long>(m.deadline_misses)));
    d.values.push_back(kv("period_ns", static_cast<long long>(m.period_ns)));
    d.values.push_back(kv("compute_ns", static_cast<long long>(m.compute_ns)));
    d.values.push_back(kv("missing_total", m.missing_total));
    d.values.push_back(kv("late_total", m.late_total));
    d.values.push_back(kv("corrupt_total", m.corrupt_total));
    d.values.push_back(kv("error_total", m.error_total));
    d.values.push_back(kv("telemetry_drops", static_cast<long long>(m.telemetry_drops)));
    d.values.push_back(kv("op_state", m.op_state));
    s.deadline_misses_reported = m.deadline_misses;
    s.telemetry_drops_reported = m.telemetry_drops;
    s.bus_faults_reported = bus;
  }
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.1f", joints_rate_hz);
  d.values.push_back(kv("joint_states_rate_hz", rate));
  d.values.push_back(kv("decode_errors", static_cast<long long>(b->decode_errors)));
  diagnostic_msgs::DiagnosticArray a;
  a.header.stamp = ros::Time::now();
  a.status.push_back(d);
  b->diag_pub.publish(a);
}

bool wait_for_master(double wait_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (;;) {
    if (ros::master::check()) return true;
    if (g_stop || std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

int main(int argc, char** argv) {
  Bridge b;
  const int rc = parse_args(argc, argv, &b.opt);
  if (rc >= 0) return rc;
  b.names = jrb::joint_names(b.opt.prefix);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // LCM first: a URL it refuses is a usage error, found before any ROS traffic.
  lcm_t* lc = lcm_create(b.opt.lcm_url.empty() ? nullptr : b.opt.lcm_url.c_str());
  if (!lc) {
    std::fprintf(stderr, "jaco-ros-bridge: cannot open LCM URL '%s'\n",
                 b.opt.lcm_url.empty() ? "(LCM's default)" : b.opt.lcm_url.c_str());
    return kExitUsage;
  }

  // roscpp aborts without ROS_MASTER_URI; ROS's own default is what a user expects.
  if (!std::getenv("ROS_MASTER_URI")) setenv("ROS_MASTER_URI", "http://localhost:11311", 1);
  ros::init(argc, argv, "jaco_ros_bridge", ros::init_options::NoSigintHandler);
  // Advertising blocks until a master answers: check for one first, for a bounded time.
  if (!wait_for_master(b.opt.master_wait_s)) {
    std::fprintf(stderr, "jaco-ros-bridge: no ROS master at %s within %g s (start roscore, or set "
                 "ROS_MASTER_URI)\n", ros::master::getURI().c_str(), b.opt.master_wait_s);
    lcm_destroy(lc);
    return g_stop ? kExitOk : kExitNoMaster;
  }
  ros::NodeHandle nh;
  b.joints_pub = nh.advertise<sensor_msgs::JointState>("/joint_states", 50);
  b.diag_pub = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  lcm_subscribe(lc, "JACO_FW_JOINTS", on_joints, &b);
  lcm_subscribe(lc, "JACO_FW_STATUS", on_status, &b);
  std::fprintf(stderr, "jaco-ros-bridge: %s -> /joint_states, /diagnostics on %s\n",
               b.opt.lcm_url.empty() ? "LCM's default URL" : b.opt.lcm_url.c_str(), ros::master::getURI().c_str());

  const auto status_period = std::chrono::duration<double>(1.0 / b.opt.status_rate_hz);
  auto next_status = std::chrono::steady_clock::now();
  auto rate_from = next_status;
  int64_t rate_count = 0;
  int exit_code = kExitOk;
  const bool from_file = b.opt.lcm_url.rfind("file://", 0) == 0;
  while (!g_stop && ros::ok()) {
    pollfd p{lcm_get_fileno(lc), POLLIN, 0};
    const int n = poll(&p, 1, 20);
    if (n < 0 && errno != EINTR) {
      std::fprintf(stderr, "jaco-ros-bridge: poll: %s\n", std::strerror(errno));
      exit_code = kExitRuntime;
      break;
    }
    if (n > 0 && lcm_handle(lc) != 0) {
      if (from_file) {
        std::fprintf(stderr, "jaco-ros-bridge: end of the LCM log\n");
      } else {
        std::fprintf(stderr, "jaco-ros-bridge: LCM failed while receiving\n");
        exit_code = kExitRuntime;
      }
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_status) {
      const double dt = std::chrono::duration<double>(now - rate_from).count();
      const double rate = dt > 0.0 ? static_cast<double>(b.status.joints_messages - rate_count) / dt : 0.0;
      rate_from = now;
      rate_count = b.status.joints_messages;
      publish_status(&b, rate);
      next_status += std::chrono::duration_cast<std::chrono::steady_clock::duration>(status_period);
      if (next_status < now) next_status = now;
    }
  }
  // The last state seen, once more, so a listener sees how the run ended.
  if (b.status.any) publish_status(&b, 0.0);
  ros::shutdown();
  lcm_destroy(lc);
  return exit_code;
}
