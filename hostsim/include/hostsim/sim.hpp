// hostsim sim: the simulated JACO2 behind a virtual serial port.
//
// Sim ties together the ODE arm (arm.hpp), nine emulated actuators (six joints 0x10-0x15,
// three position-controlled fingers 0x16-0x18) and their protocol (dispatch.hpp), the pty
// link (or the simulation link: a Unix socket, no tty layer) with baud pacing and framing
// (rs485_proto for every byte), fault injection (faults.hpp), the command record
// (record.hpp), LCM ground truth and OSMesa pictures (render.hpp). The precise bus and
// lockstep contract is in docs/hostsim.md.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hostsim/actuator.hpp"
#include "hostsim/arm.hpp"
#include "hostsim/faults.hpp"

namespace hostsim {

enum class SimMode { kRealtime, kLockstep };

/// Realtime reply timing on the modelled bus (docs/hostsim.md "Reply timing"). Half: one
/// talker at a time, the replies follow the master's last byte after one turnaround latency,
/// back to back in address order. Full: each actuator answers one latency after its own
/// command, while the master may still be sending. Lockstep timing is logical in both.
enum class Duplex { kHalf, kFull };

struct SimOptions {
  std::string link_path;                  ///< symlink to the pty slave (required unless no_link)
  /// The simulation link instead of the pty: listen on a Unix stream socket at link_path
  /// (`--link sim:PATH`; jaco-fw `--device sim:PATH` or `simsock:PATH`). Same bytes, framing
  /// and lockstep rules; realtime byte timing works as on the pty. A client that passes a
  /// shared-memory region first (jaco/port/posix/simring.h: jaco-fw's `sim:`) has its bytes
  /// carried by the region's rings, any other by the socket itself. One client at a time (a
  /// second one is accepted and closed at once); the path must not exist and is removed at
  /// exit.
  bool link_socket = false;
  /// Lockstep on the shared-memory ring: spin on it for up to this long before sleeping on
  /// its futex (a busy core for a wake-up saved per cycle); 0 = sleep at once.
  double ring_spin_us = 100;
  bool no_link = false;                   ///< tests/benchmarks: no pty, feed bytes directly
  int framing = 0;                        ///< rs_framing_t
  uint32_t baud = 3000000;                ///< 8N1: 10 bits per byte
  SimMode mode = SimMode::kRealtime;
  std::string model_path;                 ///< URDF
  ArmConfig arm;                          ///< model_path is copied into arm.urdf_path
  /// Robot angles at start (deg, Table 3.4). Default: Kinova's HOME, flange 2.5 mm from the
  /// thesis's X0 (eq 5.2).
  std::array<double, 6> initial_robot_deg{275.0, 167.5, 57.5, 240.7, 82.7, 75.6};
  double duration_s = 0;                  ///< simulated seconds; 0 = until stopped
  std::string lcm_url;                    ///< empty = no LCM
  std::string lcm_channel = "JACO_SIM_TRUTH";
  std::vector<FaultSpec> faults;
  std::string snapshot_png;
  std::string frames_dir;
  double fps = 25;
  int image_w = 640, image_h = 480;
  uint64_t seed = 1;
  std::string record_path;                ///< JSON lines, one per received command
  double bus_period_s = 0.002;            ///< lockstep: physics per completed cycle
  std::array<double, 9> reply_latency_us{100, 100, 100, 100, 100, 100, 100, 100, 100};
  Duplex duplex = Duplex::kHalf;          ///< realtime reply timing
  uint16_t cycle_set = 0x3F;              ///< bit j: joint j must be commanded to close a cycle
  double lockstep_idle_ms = 100;          ///< close a partial cycle after this link idle time
  /// Lockstep: poll the pty without sleeping for up to this long before blocking in ppoll.
  /// Saves the scheduler wake-up per cycle at the cost of a busy core; 0 = block at once.
  double lockstep_spin_us = 0;
  double watchdog_ms = 200;               ///< torque inactivity time (0x214 changes it)
  double torque_lag_ms = 1.0;             ///< actuator torque-loop lag (all joints)
  double friction_comp = 0.0;             ///< ActuatorParams::friction_comp (all joints)
  int reply_flag_word = 0xFF;             ///< rs_codec_cfg_t::reply_flag_word
  /// Bit j: joint j reports its torque with the opposite sign (abr_jaco2 saw this on joint 2
  /// of one arm); commands are not affected.
  uint16_t torque_sign_flip = 0;
  /// 0x203 needs a prior valid 0x201 (older clients); default: 0x203 checks the torques
  /// itself, as the 2019 client expects.
  bool require_validation = false;
  /// 0x204 u32[0] answered to a refused torque request (the 2019 client reads 0 as refused).
  uint32_t switch_refusal_answer = 0;
  bool verbose = false;
};

/// Live counters (also in the truth message).
struct SimStats {
  uint64_t msgs_rx = 0, msgs_tx = 0, msgs_ignored = 0, replies_dropped = 0, bytes_corrupted = 0;
  uint64_t cycles = 0, idle_closed_cycles = 0, steps = 0, bytes_skipped = 0;
  uint64_t silent_swallowed = 0, bad_position_words = 0;
  /// Realtime, half duplex: master bytes that arrived while a reply was on the line (a
  /// collision on a real half-duplex bus; the simulator still answers both).
  uint64_t bus_collisions = 0;
  /// Simulation link: clients accepted, and those closed at once because one was connected.
  uint64_t link_clients = 0, link_refused = 0;
  /// Simulation link: clients whose bytes went through the shared-memory ring.
  uint64_t link_ring_clients = 0;
  double render_ms_total = 0;
  uint64_t frames = 0;
};

/// One published truth sample, also handed to an observer (tests).
struct Truth {
  double t_s;
  uint64_t cycles;
  Vec6 q_dh_rad, qd_dh_rads, tau_motor_Nm, tau_sensor_Nm, tau_friction_Nm;
  std::array<double, 6> robot_position_deg;
  std::array<int, 6> mode;
  std::array<uint32_t, 6> errors, faults;
  std::array<double, 6> temp_frame_C, temp_winding_C;
  std::array<double, 3> p_base_flange_m;
  std::array<double, 3> finger_pos_deg;  // fingers 0x16..0x18
};

class Sim {
 public:
  Sim();
  ~Sim();
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;

  /// Builds everything; false and a readable message on error.
  bool init(const SimOptions& opt, std::string* err);
  /// Runs until the duration, stop(), or (lockstep) the client closing the port.
  int run();
  /// Async-signal-safe.
  void stop() { stop_.store(true); }
  /// Path of the pty slave (the symlink points here); the socket path on the simulation link.
  const std::string& pty_path() const;

  // --- in-process access (tests, benchmarks) -----------------------------------------
  /// Feeds received bytes as if they came from the link (no_link mode or tests).
  void feed_rx(const uint8_t* data, size_t len);
  /// Takes the bytes the sim has sent (no_link mode).
  std::vector<uint8_t> take_tx();
  /// Lockstep: advances one bus period and sends the pending replies, as a completed cycle.
  void close_cycle();
  void set_truth_observer(std::function<void(const Truth&)> f);
  const SimStats& stats() const;
  const Arm& arm() const;
  const Actuator& actuator(int joint) const;
  double time_s() const;
  /// Renders the current pose to a PNG; false on error.
  bool snapshot(const std::string& png, std::string* err);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace hostsim
