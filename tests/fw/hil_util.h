// HIL helpers: run jaco-hostsim on a pty link (or the simulation link, a Unix
// socket: --link sim:PATH) in a temporary directory, run
// jaco-fw against it, and read what both left behind (summary, LCM logs,
// hostsim's command record).
#ifndef JACO_TESTS_FW_HIL_UTIL_H
#define JACO_TESTS_FW_HIL_UTIL_H

#include <sys/types.h>

#include <array>
#include <string>
#include <vector>

namespace hil {

struct TempDir {
  std::string path;
  TempDir();
  ~TempDir();
  std::string file(const std::string &name) const { return path + "/" + name; }
};

// Starts argv[0] with stdout/stderr redirected; extra_env entries "K=V" are added.
pid_t spawn(const std::vector<std::string> &argv, const std::string &out, const std::string &err,
            const std::vector<std::string> &extra_env = {});
// Exit code, 128+signal if killed, or -1 (after SIGKILL) if it outlived timeout_s.
int wait_exit(pid_t pid, double timeout_s);

std::string read_text(const std::string &path);
bool wait_for_path(const std::string &path, double timeout_s);
bool wait_for_text(const std::string &path, const std::string &needle, double timeout_s);

class Hostsim {
 public:
  // Starts jaco-hostsim --link DIR/tty (sim_link: --link sim:DIR/sim.sock)
  // --mode MODE --record DIR/record.jsonl --lcm-url file://DIR/truth.lcmlog
  // plus extra, and waits for the link.
  Hostsim(const TempDir &dir, const std::vector<std::string> &extra, const std::string &mode = "lockstep",
          bool sim_link = false);
  ~Hostsim();
  bool up() const { return up_; }
  // What jaco-fw --device takes: the pty symlink or "sim:PATH".
  std::string link() const { return sim_link_ ? "sim:" + dir_.file("sim.sock") : dir_.file("tty"); }
  // The simulation link with its bytes on the socket itself (no shared ring).
  std::string socket_link() const { return "simsock:" + dir_.file("sim.sock"); }
  std::string record() const { return dir_.file("record.jsonl"); }
  std::string truth() const { return dir_.file("truth.lcmlog"); }
  // Waits for the simulator to exit (lockstep: it exits when jaco-fw closes the port).
  int finish(double timeout_s = 30.0);
  void terminate();
  // Sends sig (SIGKILL: the simulator dies without closing anything) and reaps it.
  void kill_now(int sig);

 private:
  const TempDir &dir_;
  pid_t pid_ = -1;
  bool up_ = false;
  bool sim_link_ = false;
};

struct FwRun {
  int rc = -1;
  std::string out, err;
  std::string log;  // jaco-fw's LCM log
};

// Runs jaco-fw --device LINK --clock lockstep --rt-priority 0 --allow-non-rt
// --lcm-url file://DIR/fw.lcmlog plus extra.
FwRun run_fw(const TempDir &dir, const std::string &link, const std::vector<std::string> &extra,
             const std::vector<std::string> &env = {}, double timeout_s = 120.0);

struct Summary {
  bool ok = false;
  std::array<double, 6> rms_deg{}, max_deg{};
  std::string final_state, fault;
  long corrupt_bytes = -1;
  std::array<long, 6> missing{}, corrupt{}, errors{};
};
Summary parse_summary(const std::string &out);

// Hostsim's record: every command that reached the simulated actuators.
struct RecordCheck {
  size_t lines = 0;
  size_t torque_cmds = 0;     // 0x14 messages to joints
  size_t violations = 0;
  std::string first_violation;
  std::array<size_t, 6> mode_switch_to_position{};  // 0x203 with word 0 == 0
};
RecordCheck check_record(const std::string &path, const std::array<double, 6> &tau_max_Nm,
                         const std::array<double, 6> &tau_rate_Nm_per_cycle);

// Last ground-truth message: actuator modes (0 position, 1 torque) and errors.
struct Truth {
  bool ok = false;
  long n = 0;
  std::array<int, 6> mode{};
  std::array<int, 6> errors{};
};
Truth last_truth(const std::string &lcmlog);

// jaco-fw's own log.
struct FwLog {
  struct Status {
    long cycle; int state; int replied_mask; int fault;
    int task_valid; double task_pos_err_m, task_rot_err_rad;  // flange tracking error
    long long utime, wall_utime; int time_base, phase;          // the clocks, the phase
  };
  struct Event { long cycle; int from, to, reason, joint; long long utime, wall_utime; };
  // Per JACO_FW_JOINTS message, in log order: its cycle, state and both clocks.
  struct Joint { long cycle; int state; long long utime, wall_utime; };
  std::vector<Joint> joints;
  std::vector<Status> status;
  std::vector<Event> events;
  long joint_msgs = 0;
  std::vector<std::pair<long, double>> qd_max_deg_s;  // per cycle: max over joints of |qd|
  // Temperatures as published: per joint message, cycle and each joint's
  // temperature_cycle (-1: not available) and temperature_degC.
  struct Temps { long cycle; int state; std::array<long, 6> temp_cycle; std::array<double, 6> degC; };
  std::vector<Temps> temps;
};
FwLog read_fw_log(const std::string &lcmlog);

// Defaults of jaco-fw's limits (Nm, Nm per cycle of period_ms: 250 Nm/s).
std::array<double, 6> default_tau_max();
std::array<double, 6> default_tau_rate(double period_ms = 2.0);

}  // namespace hil
#endif
