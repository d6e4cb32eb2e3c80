#include "hil_util.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <lcm/eventlog.h>

extern "C" {
#include "jaco_fw_event_t.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_fw_status_t.h"
#include "jaco_sim_truth_t.h"
}

extern char **environ;

namespace hil {

TempDir::TempDir()
{
  char tmpl[] = "/tmp/jaco-hil-XXXXXX";
  const char *p = mkdtemp(tmpl);
  path = p ? p : "/tmp";
}

TempDir::~TempDir()
{
  if (getenv("JACO_HIL_KEEP") == nullptr && path.rfind("/tmp/jaco-hil-", 0) == 0) {
    std::string cmd = "rm -rf '" + path + "'";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "could not remove %s\n", path.c_str());
    }
  }
}

pid_t spawn(const std::vector<std::string> &argv, const std::string &out, const std::string &err,
            const std::vector<std::string> &extra_env)
{
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char *> args;
  for (const auto &a : argv) args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> envs;
  for (char **e = environ; *e; e++) {
    if (std::strncmp(*e, "LD_PRELOAD=", 11) != 0) envs.emplace_back(*e);
  }
  for (const auto &e : extra_env) envs.push_back(e);
  std::vector<char *> envp;
  for (auto &e : envs) envp.push_back(const_cast<char *>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = -1;
  int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

int wait_exit(pid_t pid, double timeout_s)
{
  if (pid <= 0) return -1;
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
      return -1;
    }
    if (std::chrono::steady_clock::now() > until) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string read_text(const std::string &path)
{
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool wait_for_path(const std::string &path, double timeout_s)
{
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  struct stat st;
  while (std::chrono::steady_clock::now() < until) {
    if (stat(path.c_str(), &st) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

bool wait_for_text(const std::string &path, const std::string &needle, double timeout_s)
{
  auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (read_text(path).find(needle) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

Hostsim::Hostsim(const TempDir &dir, const std::vector<std::string> &extra, const std::string &mode, bool sim_link)
    : dir_(dir), sim_link_(sim_link)
{
  std::vector<std::string> argv = {JACO_HOSTSIM_EXE, "--link", link(), "--mode", mode, "--record", record(),
                                   "--lcm-url", "file://" + truth() + "?mode=w"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  pid_ = spawn(argv, dir.file("hostsim.out"), dir.file("hostsim.err"));
  up_ = pid_ > 0 && wait_for_path(sim_link_ ? dir.file("sim.sock") : link(), 20.0);
}

Hostsim::~Hostsim() { terminate(); }

int Hostsim::finish(double timeout_s)
{
  if (pid_ <= 0) return -1;
  int rc = wait_exit(pid_, timeout_s);
  pid_ = -1;
  return rc;
}

void Hostsim::terminate()
{
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    wait_exit(pid_, 10.0);
    pid_ = -1;
  }
}

void Hostsim::kill_now(int sig)
{
  if (pid_ > 0) {
    kill(pid_, sig);
    wait_exit(pid_, 10.0);
    pid_ = -1;
  }
}

FwRun run_fw(const TempDir &dir, const std::string &link, const std::vector<std::string> &extra,
             const std::vector<std::string> &env, double timeout_s)
{
  FwRun r;
  r.log = dir.file("fw.lcmlog");
  std::vector<std::string> argv = {JACO_FW_EXE, "--device", link, "--clock", "lockstep", "--rt-priority", "0",
                                   "--allow-non-rt", "--lcm-url", "file://" + r.log + "?mode=w"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  pid_t pid = spawn(argv, dir.file("fw.out"), dir.file("fw.err"), env);
  r.rc = wait_exit(pid, timeout_s);
  r.out = read_text(dir.file("fw.out"));
  r.err = read_text(dir.file("fw.err"));
  return r;
}

Summary parse_summary(const std::string &out)
{
  Summary s;
  std::istringstream in(out);
  std::string line;
  static const std::regex joint_re(R"(^\s+([1-6])\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)(\s+[0-9.eE+-]+)?\s*$)");
  static const std::regex bus_re(R"(^\s+joint ([1-6])\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(\d+)\s*$)");
  static const std::regex corrupt_re(R"(corrupt bytes (\d+))");
  int joints = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, joint_re)) {
      int j = std::stoi(m[1]) - 1;
      s.rms_deg[j] = std::stod(m[2]);
      s.max_deg[j] = std::stod(m[3]);
      joints++;
    } else if (std::regex_match(line, m, bus_re)) {
      int j = std::stoi(m[1]) - 1;
      s.missing[j] = std::stol(m[3]);
      s.corrupt[j] = std::stol(m[5]);
      s.errors[j] = std::stol(m[6]);
    } else if (line.rfind("final state", 0) == 0) {
      s.final_state = line.substr(line.find_last_of(' ') + 1);
    } else if (line.rfind("fault ", 0) == 0) {
      s.fault = line.substr(line.find_last_of(' ') + 1);
    }
    if (std::regex_search(line, m, corrupt_re)) s.corrupt_bytes = std::stol(m[1]);
  }
  s.ok = joints == 6 && !s.final_state.empty();
  return s;
}

static bool field(const std::string &line, const char *key, std::string *out)
{
  std::string k = std::string("\"") + key + "\":";
  size_t p = line.find(k);
  if (p == std::string::npos) return false;
  p += k.size();
  size_t e = p;
  if (line[p] == '"') {
    e = line.find('"', p + 1);
    *out = line.substr(p + 1, e - p - 1);
    return true;
  }
  while (e < line.size() && line[e] != ',' && line[e] != '}') e++;
  *out = line.substr(p, e - p);
  return true;
}

RecordCheck check_record(const std::string &path, const std::array<double, 6> &tau_max,
                         const std::array<double, 6> &tau_rate)
{
  RecordCheck rc;
  std::ifstream f(path);
  std::string line;
  std::array<bool, 6> have_prev{};
  std::array<double, 6> prev{};
  auto violate = [&](const std::string &why) {
    if (rc.violations++ == 0) rc.first_violation = why;
  };
  while (std::getline(f, line)) {
    rc.lines++;
    // {"t":..,"mode":..,"msg":{"v":1,"cmd":20,..,"dst":16,"words":[..],"fields":{..}}}
    // (docs/text-format.md): keys are unique on a line, so the first match is the one.
    std::string ver, dst, cmd_s, v;
    if (!field(line, "v", &ver) || ver != "1" || !field(line, "dst", &dst) || !field(line, "cmd", &cmd_s)) {
      violate("unparsable record line: " + line);
      continue;
    }
    long a = std::strtol(dst.c_str(), nullptr, 10);
    if (a < 0x10 || a > 0x15) continue;
    int j = (int)(a - 0x10);
    long cmd = std::strtol(cmd_s.c_str(), nullptr, 10);
    if (cmd == 0x14 || cmd == 0x200) {
      rc.torque_cmds++;
      if (!field(line, "torque_Nm", &v) || v == "null") {
        violate("non-finite torque: " + line);
        continue;
      }
      double t = std::stod(v);
      // float32 on the wire: allow its rounding, nothing more.
      if (std::fabs(t) > tau_max[j] * (1 + 1e-6) + 1e-6) violate("torque above the limit: " + line);
      double step = have_prev[j] ? std::fabs(t - prev[j]) : std::fabs(t);
      if (step > tau_rate[j] * (1 + 1e-5) + 1e-5) violate("torque step above the rate limit: " + line);
      have_prev[j] = true;
      prev[j] = t;
      if (field(line, "position_deg", &v) && v == "null") violate("non-finite position: " + line);
    } else if (cmd == 0x208) {
      if (!field(line, "max_torque_Nm", &v) || v == "null" || std::stod(v) > tau_max[j] * (1 + 1e-6) + 1e-6)
        violate("0x208 max torque above the limit: " + line);
    } else if (cmd == 0x203) {
      // Word 0 is the requested mode: 0 = position.
      if (field(line, "words", &v) && v == "[0") rc.mode_switch_to_position[j]++;
    } else if (cmd == 0x10) {
      if (field(line, "position_deg", &v) && v == "null") violate("non-finite position: " + line);
    }
  }
  return rc;
}

Truth last_truth(const std::string &path)
{
  Truth t;
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return t;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    jaco_sim_truth_t m;
    if (std::strcmp(ev->channel, "JACO_SIM_TRUTH") == 0 &&
        jaco_sim_truth_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
      for (int j = 0; j < 6; j++) {
        t.mode[j] = m.mode[j];
        t.errors[j] = m.errors[j];
      }
      t.n++;
      t.ok = true;
      jaco_sim_truth_t_decode_cleanup(&m);
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return t;
}

FwLog read_fw_log(const std::string &path)
{
  FwLog L;
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return L;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    if (std::strcmp(ev->channel, "JACO_FW_STATUS") == 0) {
      jaco_fw_status_t m;
      if (jaco_fw_status_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        L.status.push_back({(long)m.cycle, m.state, (int)(uint8_t)m.replied_mask, m.fault, m.task_valid,
                            m.task_pos_err_m, m.task_rot_err_rad, (long long)m.utime, (long long)m.wall_utime,
                            m.time_base, m.phase});
        jaco_fw_status_t_decode_cleanup(&m);
      }
    } else if (std::strcmp(ev->channel, "JACO_FW_EVENT") == 0) {
      jaco_fw_event_t m;
      if (jaco_fw_event_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        L.events.push_back({(long)m.cycle, m.from_state, m.to_state, m.reason, m.joint, (long long)m.utime,
                            (long long)m.wall_utime});
        jaco_fw_event_t_decode_cleanup(&m);
      }
    } else if (std::strcmp(ev->channel, "JACO_FW_JOINTS") == 0) {
      L.joint_msgs++;
      jaco_fw_joint_state_t m;
      if (jaco_fw_joint_state_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        double mx = 0;
        for (int j = 0; j < 6; j++) mx = std::max(mx, std::fabs(m.qd_rad_s[j]) * 180.0 / M_PI);
        L.qd_max_deg_s.emplace_back((long)m.cycle, mx);
        L.joints.push_back({(long)m.cycle, m.state, (long long)m.utime, (long long)m.wall_utime});
        FwLog::Temps t{(long)m.cycle, m.state, {}, {}};
        for (int j = 0; j < 6; j++) {
          t.temp_cycle[j] = (long)m.temperature_cycle[j];
          t.degC[j] = m.temperature_degC[j];
        }
        L.temps.push_back(t);
        jaco_fw_joint_state_t_decode_cleanup(&m);
      }
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
  return L;
}

std::array<double, 6> default_tau_max() { return {30.5, 30.5, 30.5, 6.8, 6.8, 6.8}; }
std::array<double, 6> default_tau_rate(double period_ms)
{
  std::array<double, 6> r;
  r.fill(250.0 * period_ms * 1e-3);  // 250 Nm/s: 0.5 Nm at 2 ms
  return r;
}

}  // namespace hil
