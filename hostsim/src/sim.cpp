// hostsim sim: bus emulation, link pacing, lockstep, faults, record, truth.
#include "hostsim/sim.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sched.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <sstream>

#include <lcm/lcm.h>

extern "C" {
#include "jaco_sim_truth_t.h"
}
#include "hostsim/proto.hpp"

#include "hostsim/render.hpp"
#include "hostsim/rng.hpp"

namespace hostsim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint32_t kFaultSilent = 1, kFaultNan = 2, kFaultStuck = 4, kFaultOverheat = 8, kFaultLate = 16;

double mono_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool is_motion(uint16_t cmd) {
  return cmd == RS_CMD_GET_ACTUALPOSITION || cmd == RS_CMD_GET_POSITION_COMMAND ||
         cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
}

bool parse_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(*v);
}

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%02X", v);
  return b;
}

void json_num(std::ostringstream& o, double v) {
  if (std::isfinite(v)) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", v);
    o << b;
  } else {
    o << "null";
  }
}

}  // namespace

bool parse_fault(const std::string& spec, FaultSpec* out, std::string* err) {
  auto bad = [&](const std::string& why) {
    if (err) *err = "bad --fault '" + spec + "': " + why;
    return false;
  };
  FaultSpec f;
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  if (kind == "drop") f.kind = FaultSpec::kDrop;
  else if (kind == "corrupt") f.kind = FaultSpec::kCorrupt;
  else if (kind == "late") f.kind = FaultSpec::kLate;
  else if (kind == "silent") f.kind = FaultSpec::kSilent;
  else if (kind == "nan") f.kind = FaultSpec::kNan;
  else if (kind == "overheat") f.kind = FaultSpec::kOverheat;
  else if (kind == "stuck") f.kind = FaultSpec::kStuck;
  else return bad("unknown kind (drop, corrupt, late, silent, nan, overheat, stuck)");
  bool have_rate = false, have_us = false, have_joint = false;
  if (colon != std::string::npos) {
    std::stringstream ss(spec.substr(colon + 1));
    std::string kv;
    while (std::getline(ss, kv, ',')) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) return bad("expected key=value, got '" + kv + "'");
      const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
      double d = 0;
      if (k == "field") {
        if (v != "position" && v != "velocity" && v != "torque" && v != "current")
          return bad("field is position, velocity, torque or current");
        f.field = v;
        continue;
      }
      if (!parse_double(v, &d)) return bad("value of " + k + " is not a number");
      if (k == "rate") {
        if (d < 0 || d > 1) return bad("rate must be in [0, 1]");
        f.rate = d;
        have_rate = true;
      } else if (k == "joint") {
        if (d != std::floor(d) || d < 1 || d > 6) return bad("joint must be 1..6");
        f.joint = static_cast<int>(d) - 1;
        have_joint = true;
      } else if (k == "t") {
        if (d < 0) return bad("t must be >= 0");
        f.t_s = d;
      } else if (k == "us") {
        if (d < 0 || d > 1e6) return bad("us must be in [0, 1e6]");
        f.us = d;
        have_us = true;
      } else if (k == "temp") {
        if (d < -40 || d > 200) return bad("temp must be in [-40, 200] C");
        f.temp_C = d;
      } else {
        return bad("unknown key '" + k + "'");
      }
    }
  }
  switch (f.kind) {
    case FaultSpec::kDrop:
    case FaultSpec::kCorrupt:
      if (!have_rate) return bad("needs rate=");
      break;
    case FaultSpec::kLate:
      if (!have_us) return bad("needs us=");
      break;
    case FaultSpec::kNan:
      if (!have_joint) return bad("needs joint=");
      if (f.field.empty()) f.field = "torque";
      break;
    case FaultSpec::kSilent:
    case FaultSpec::kOverheat:
    case FaultSpec::kStuck:
      if (!have_joint) return bad("needs joint=");
      break;
  }
  *out = f;
  return true;
}

// A reply burst to be sent: for motion commands the content is built when it is due (after
// the step, with the state then); other replies are built when the command arrives.
struct Job {
  double due_s = 0;        // realtime: simulated (= wall) time
  uint64_t due_cycle = 0;  // lockstep: after this many completed cycles
  uint8_t addr = 0;
  uint16_t cmd = 0;
  bool extended = true;
  bool prebuilt = false;
  std::vector<rs_msg_t> msgs;
};

struct Finger {
  double pos_deg = 0, cmd_deg = 0;
};

struct Sim::Impl {
  SimOptions opt;
  Arm arm;
  std::array<Actuator, 6> act;
  std::array<Finger, 3> finger;
  rs_stream_t rx{};
  rs_codec_cfg_t codec{};
  SimStats stats;
  // link
  int master = -1;
  std::string slave_path;
  bool symlinked = false, client_seen = false;
  double byte_s = 0;
  std::deque<std::pair<uint8_t, double>> rx_bytes;  // byte, arrival time (realtime)
  double rx_last_arrival = 0;
  std::vector<uint8_t> tx;                          // encoded, not yet written
  size_t tx_head = 0;
  double tx_free_at = 0;                            // realtime pacing: line free at
  std::vector<uint8_t> tx_taken;                    // no_link mode output
  // lockstep / replies
  std::vector<Job> jobs;
  uint16_t marked = 0;
  double last_rx_wall = 0;
  bool partial = false;
  // faults
  std::vector<FaultSpec> faults;
  std::vector<bool> fault_on;
  std::array<uint32_t, 6> fault_bits{};
  std::array<std::string, 6> nan_field;
  std::array<double, 9> late_us{};
  Rng fault_rng{1};
  // outputs
  FILE* record = nullptr;
  lcm_t* lcm = nullptr;
  std::unique_ptr<Renderer> renderer;
  double next_frame_s = 0;
  std::function<void(const Truth&)> observer;
  int steps_per_period = 4;
  double t0_wall = 0;

  ~Impl() {
    if (master >= 0) close(master);
    if (symlinked) unlink(opt.link_path.c_str());
    if (record) std::fclose(record);
    if (lcm) lcm_destroy(lcm);
  }

  double now() const { return arm.time_s(); }

  // ------------------------------------------------------------------ faults
  void update_faults() {
    const double t = now();
    for (size_t i = 0; i < faults.size(); ++i) {
      if (fault_on[i] || t < faults[i].t_s) continue;
      fault_on[i] = true;
      const FaultSpec& f = faults[i];
      for (int j = 0; j < 6; ++j) {
        if (f.joint >= 0 && f.joint != j) continue;
        const size_t ju = static_cast<size_t>(j);
        switch (f.kind) {
          case FaultSpec::kSilent: fault_bits[ju] |= kFaultSilent; break;
          case FaultSpec::kNan:
            fault_bits[ju] |= kFaultNan;
            nan_field[ju] = f.field;
            break;
          case FaultSpec::kStuck:
            fault_bits[ju] |= kFaultStuck;
            act[ju].set_stuck(true);
            break;
          case FaultSpec::kOverheat:
            fault_bits[ju] |= kFaultOverheat;
            act[ju].force_overheat(f.temp_C);
            break;
          case FaultSpec::kLate:
            fault_bits[ju] |= kFaultLate;
            late_us[ju] += f.us;
            break;
          default: break;
        }
      }
      if (f.kind == FaultSpec::kLate && f.joint < 0)
        for (size_t k = 6; k < 9; ++k) late_us[k] += f.us;
    }
  }

  bool active_rate(FaultSpec::Kind k, int joint, double* rate) const {
    double r = 0;
    for (size_t i = 0; i < faults.size(); ++i)
      if (fault_on[i] && faults[i].kind == k && (faults[i].joint < 0 || faults[i].joint == joint))
        r = std::max(r, faults[i].rate);
    *rate = r;
    return r > 0;
  }

  // ------------------------------------------------------------------ physics
  void step_physics() {
    update_faults();
    const double t = now();
    const double dt = arm.dt_s();
    Vec6 tau{};
    for (size_t j = 0; j < 6; ++j) tau[j] = act[j].update(arm.q_rad()[j], arm.qd_rads()[j], t, dt);
    arm.step(tau);
    for (size_t j = 0; j < 6; ++j) {
      // The output sensor sees what reaches the link: motor torque minus gear friction minus
      // the torque that accelerates the rotor.
      act[j].after_step(arm.q_rad()[j], arm.qd_rads()[j], arm.tau_friction_Nm()[j], arm.tau_armature_Nm()[j]);
    }
    // Fingers: position-controlled, rate-limited at 60 deg/s, no physics.
    for (Finger& f : finger) {
      const double s = 60.0 * dt;
      f.pos_deg += std::max(-s, std::min(s, f.cmd_deg - f.pos_deg));
    }
    ++stats.steps;
    // Realtime: one truth sample per bus period of physics; lockstep: per completed cycle.
    if (opt.mode == SimMode::kRealtime && stats.steps % static_cast<uint64_t>(steps_per_period) == 0) {
      ++stats.cycles;
      publish_truth();
    }
    if (!opt.frames_dir.empty() && renderer && now() + 1e-12 >= next_frame_s) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%06llu.png", static_cast<unsigned long long>(stats.frames));
      render_to(opt.frames_dir + name, nullptr);
      next_frame_s += 1.0 / opt.fps;
    }
  }

  std::array<int, 6> joint_states() const {
    std::array<int, 6> s{};
    for (size_t j = 0; j < 6; ++j)
      s[j] = act[j].errors() ? 2 : (act[j].mode() == ActMode::kTorque ? 1 : 0);
    return s;
  }

  bool render_to(const std::string& png, std::string* err) {
    if (!renderer) {
      renderer.reset(new Renderer);
      if (!renderer->init(opt.image_w, opt.image_h, err)) {
        renderer.reset();
        return false;
      }
    }
    stats.render_ms_total += renderer->render(arm, joint_states());
    ++stats.frames;
    std::string e;
    if (!renderer->write_png(png, &e)) {
      if (err) *err = e;
      if (opt.verbose) std::fprintf(stderr, "jaco-hostsim: %s\n", e.c_str());
      return false;
    }
    return true;
  }

  Truth make_truth() const {
    Truth t{};
    t.t_s = now();
    t.cycles = stats.cycles;
    t.q_dh_rad = arm.q_rad();
    t.qd_dh_rads = arm.qd_rads();
    t.tau_friction_Nm = arm.tau_friction_Nm();
    for (size_t j = 0; j < 6; ++j) {
      t.tau_motor_Nm[j] = act[j].tau_applied_dh_Nm();
      t.tau_sensor_Nm[j] = act[j].tau_sensor_true_dh_Nm();
      const ActuatorParams& p = act[j].params();
      t.robot_position_deg[j] = (arm.q_rad()[j] * 180.0 / kPi - p.robot_offset_deg) / p.robot_sign;
      t.mode[j] = act[j].mode() == ActMode::kTorque ? 1 : 0;
      t.errors[j] = act[j].errors();
      t.faults[j] = fault_bits[j];
      t.temp_frame_C[j] = act[j].temp_frame_C();
      t.temp_winding_C[j] = act[j].temp_winding_C();
    }
    const Eigen::Vector3d p = arm.T_base_flange().translation();
    t.p_base_flange_m = {p.x(), p.y(), p.z()};
    return t;
  }

  void publish_truth() {
    if (!lcm && !observer) return;
    const Truth t = make_truth();
    if (observer) observer(t);
    if (!lcm) return;
    jaco_sim_truth_t m{};
    m.utime = static_cast<int64_t>(std::llround(t.t_s * 1e6));
    m.cycles = static_cast<int64_t>(t.cycles);
    for (size_t j = 0; j < 6; ++j) {
      m.q_dh_rad[j] = t.q_dh_rad[j];
      m.qd_dh_rads[j] = t.qd_dh_rads[j];
      m.tau_motor_Nm[j] = t.tau_motor_Nm[j];
      m.tau_sensor_Nm[j] = t.tau_sensor_Nm[j];
      m.tau_friction_Nm[j] = t.tau_friction_Nm[j];
      m.robot_position_deg[j] = t.robot_position_deg[j];
      m.mode[j] = static_cast<int8_t>(t.mode[j]);
      m.errors[j] = static_cast<int32_t>(t.errors[j]);
      m.faults[j] = static_cast<int32_t>(t.faults[j]);
      m.temp_frame_C[j] = t.temp_frame_C[j];
      m.temp_winding_C[j] = t.temp_winding_C[j];
    }
    for (size_t k = 0; k < 3; ++k) m.p_base_flange_m[k] = t.p_base_flange_m[k];
    m.msgs_rx = static_cast<int64_t>(stats.msgs_rx);
    m.msgs_tx = static_cast<int64_t>(stats.msgs_tx);
    m.replies_dropped = static_cast<int64_t>(stats.replies_dropped);
    m.bytes_corrupted = static_cast<int64_t>(stats.bytes_corrupted);
    m.bytes_skipped = static_cast<int64_t>(rx.stats.bytes_skipped);
    uint8_t buf[1024];
    const int n = jaco_sim_truth_t_encode(buf, 0, sizeof buf, &m);
    if (n > 0) lcm_publish(lcm, opt.lcm_channel.c_str(), buf, static_cast<unsigned>(n));
  }

  // ------------------------------------------------------------------ replies
  void motion_replies(const Job& jb, std::vector<rs_msg_t>* out) {
    const uint8_t a = jb.addr;
    rs_msg_t m;
    if (rs_addr_is_finger(a)) {
      const Finger& f = finger[a - RS_ADDR_FINGER_FIRST];
      rs_motion_state_t ms{0.0f, static_cast<float>(f.pos_deg), 0.0f, 0.0f, 0};
      if (jb.cmd == RS_CMD_GET_ACTUALPOSITION && rs_enc_actual_position(&m, a, &ms) == RS_OK) out->push_back(m);
      if (jb.cmd == RS_CMD_GET_POSITION_COMMAND) {
        rs_position_current_t pc{{static_cast<float>(f.pos_deg), 0.0f, 0.0f, 0.0f}, 0};
        if (rs_enc_position_current(&m, a, &pc) == RS_OK) out->push_back(m);
      }
      if (jb.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || jb.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
        if (rs_enc_all_values_1(&m, a, &ms) == RS_OK) out->push_back(m);
      }
      return;
    }
    const size_t j = a - RS_ADDR_JOINT_FIRST;
    Actuator& ac = act[j];
    ActReading r = ac.read();
    if (fault_bits[j] & kFaultNan) {
      const double nan = std::nan("");
      if (nan_field[j] == "position") r.position_deg = nan;
      if (nan_field[j] == "velocity") r.velocity_degps = nan;
      if (nan_field[j] == "torque") r.torque_Nm = nan;
      if (nan_field[j] == "current") r.current_A = nan;
    }
    if (opt.torque_sign_flip & (1u << j)) r.torque_Nm = -r.torque_Nm;
    rs_motion_state_t ms{static_cast<float>(r.current_A), static_cast<float>(r.position_deg),
                         static_cast<float>(r.velocity_degps), static_cast<float>(r.torque_Nm), 0};
    switch (jb.cmd) {
      case RS_CMD_GET_ACTUALPOSITION:
        if (rs_enc_actual_position(&m, a, &ms) == RS_OK) out->push_back(m);
        break;
      case RS_CMD_GET_POSITION_COMMAND: {
        rs_position_current_t pc{{ms.position_deg, ms.current_A, ms.velocity_degps, ms.torque_Nm}, 0};
        if (rs_enc_position_current(&m, a, &pc) == RS_OK) out->push_back(m);
        break;
      }
      case RS_CMD_GET_POSITION_COMMAND_ALL_VALUES:
      case RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND: {
        if (rs_enc_all_values_1(&m, a, &ms) == RS_OK) out->push_back(m);
        if (jb.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) break;  // fewer replies
        rs_all_values_2_t v2{};
        v2.pwm_raw = static_cast<float>(r.pwm);
        v2.optical_position_deg = ms.position_deg;
        // Accelerometer at rest: the reaction to gravity, +1 g up, in the link frame.
        const Eigen::Vector3d g_link = arm.R_base_link(static_cast<int>(j)).transpose() * Eigen::Vector3d(0, 0, 1);
        for (int k = 0; k < 3; ++k)
          v2.accel_raw[k] = static_cast<int16_t>(std::lround(std::max(-30.0, std::min(30.0, g_link[k])) * 1000.0));
        v2.temperature_raw = static_cast<int16_t>(std::lround(std::max(-300.0, std::min(300.0, r.temp_frame_C)) * 100.0));
        if (rs_enc_all_values_2(&m, a, &v2) == RS_OK) out->push_back(m);
        if (jb.extended) {
          // 0x17 is not public beyond "motor current and absolute position"; hostsim fills:
          // f32[0] current (A), f32[1] position (deg), f32[2] winding temperature (C),
          // u32[3] status: bit 0 torque mode, bits 16..31 latched error bits >> 0.
          rs_all_values_3_t v3{};
          v3.word_raw[0] = rs_f32_to_bits(ms.current_A);
          v3.word_raw[1] = rs_f32_to_bits(ms.position_deg);
          v3.word_raw[2] = rs_f32_to_bits(static_cast<float>(r.temp_winding_C));
          v3.word_raw[3] = (ac.mode() == ActMode::kTorque ? 1u : 0u) | ((ac.errors() & 0xFFFFu) << 16);
          if (rs_enc_all_values_3(&m, a, &v3) == RS_OK) out->push_back(m);
        }
        break;
      }
      default: break;
    }
    error_reports(j, out);
  }

  void error_reports(size_t j, std::vector<rs_msg_t>* out) {
    const uint32_t e = act[j].errors();
    for (uint32_t type = 1; type < RS_ERROR_TYPE_COUNT; ++type) {
      if (!(e & (1u << type))) continue;
      rs_error_report_t er{type, true, 0, 0, 0};
      rs_msg_t m;
      if (rs_enc_error_report(&m, static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + j), &er) == RS_OK) out->push_back(m);
    }
  }

  void ack(uint8_t a, uint16_t cmd, bool ok, std::vector<rs_msg_t>* out) {
    rs_ack_t v{cmd, {0, 0, 0}};
    rs_msg_t m;
    if (rs_enc_ack(&m, ok ? RS_CMD_ACK : RS_CMD_NACK, a, &v) == RS_OK) out->push_back(m);
  }

  void send_msgs(uint8_t addr, const std::vector<rs_msg_t>& msgs) {
    const int joint = rs_addr_is_joint(addr) ? addr - RS_ADDR_JOINT_FIRST : -1;
    double drop = 0, corrupt = 0;
    active_rate(FaultSpec::kDrop, joint, &drop);
    active_rate(FaultSpec::kCorrupt, joint, &corrupt);
    for (const rs_msg_t& m : msgs) {
      if (drop > 0 && fault_rng.uniform() < drop) {
        ++stats.replies_dropped;
        continue;
      }
      uint8_t buf[RS_FRAME_MAX];
      size_t n = 0;
      if (rs_frame_encode(static_cast<rs_framing_t>(opt.framing), &m, buf, sizeof buf, &n) != RS_OK) continue;
      if (corrupt > 0) {
        for (size_t k = 0; k < n; ++k) {
          if (fault_rng.uniform() < corrupt) {
            buf[k] ^= static_cast<uint8_t>(1u << (fault_rng.next_u64() % 8));
            ++stats.bytes_corrupted;
          }
        }
      }
      // An idle line starts sending now.
      if (opt.mode == SimMode::kRealtime && tx_head >= tx.size()) tx_free_at = std::max(tx_free_at, mono_s());
      tx.insert(tx.end(), buf, buf + n);
      ++stats.msgs_tx;
    }
  }

  void emit(Job& jb) {
    if (jb.prebuilt) {
      send_msgs(jb.addr, jb.msgs);
    } else {
      std::vector<rs_msg_t> msgs;
      motion_replies(jb, &msgs);
      send_msgs(jb.addr, msgs);
    }
  }

  // Lockstep: due jobs after the cycle count; realtime: due jobs by time.
  void flush_due() {
    std::vector<Job> keep;
    for (Job& jb : jobs) {
      const bool due = opt.mode == SimMode::kLockstep ? jb.due_cycle <= stats.cycles : jb.due_s <= now() + 1e-12;
      if (due) emit(jb);
      else keep.push_back(std::move(jb));
    }
    jobs.swap(keep);
  }

  void close_cycle() {
    for (int s = 0; s < steps_per_period; ++s) step_physics();
    ++stats.cycles;
    publish_truth();
    marked = 0;
    partial = false;
    flush_due();
  }

  void record_cmd(const rs_msg_t& m) {
    if (!record) return;
    std::ostringstream o;
    o << "{\"t\":";
    json_num(o, now());
    o << ",\"addr\":\"" << hex(m.dst) << "\",\"cmd\":\"" << hex(m.cmd) << "\",\"name\":\"" << rs_cmd_name(m.cmd) << "\"";
    if (rs_addr_is_joint(m.dst))
      o << ",\"mode\":\"" << (act[m.dst - RS_ADDR_JOINT_FIRST].mode() == ActMode::kTorque ? "torque" : "position") << "\"";
    if (m.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || m.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
      rs_pos_torque_cmd_t c{};
      if (rs_dec_pos_torque_cmd(&m, &c, &codec) == RS_OK) {
        o << ",\"position_deg\":";
        json_num(o, c.position_deg);
        o << ",\"torque_Nm\":";
        json_num(o, c.torque_Nm);
      }
    } else if (m.cmd == RS_CMD_GET_POSITION_COMMAND) {
      rs_position_cmd_t c{};
      if (rs_dec_position_cmd(&m, &c) == RS_OK) {
        o << ",\"position_deg\":";
        json_num(o, c.position_deg);
      }
    } else if (m.cmd == RS_CMD_SEND_TORQUE_CONFIG_SAFETY) {
      rs_torque_safety_t c{};
      if (rs_dec_torque_safety(&m, &c) == RS_OK) {
        o << ",\"max_torque_Nm\":";
        json_num(o, c.max_torque_Nm);
      }
    }
    o << ",\"words\":[";
    for (unsigned w = 0; w < 4; ++w) {
      uint32_t u = 0;
      rs_msg_get_u32(&m, w, &u);
      o << (w ? "," : "") << u;
    }
    o << "]}\n";
    const std::string s = o.str();
    std::fwrite(s.data(), 1, s.size(), record);
  }

  // ------------------------------------------------------------------ commands
  void handle(const rs_msg_t& m) {
    ++stats.msgs_rx;
    update_faults();  // a fault due at t applies to commands arriving at t
    record_cmd(m);
    const uint8_t a = m.dst;
    if (!rs_addr_is_actuator(a) || !rs_addr_is_host(m.src)) {
      ++stats.msgs_ignored;
      return;
    }
    const bool joint = rs_addr_is_joint(a);
    const size_t j = joint ? a - RS_ADDR_JOINT_FIRST : 0;
    const size_t idx = a - RS_ADDR_JOINT_FIRST;
    const bool motion = is_motion(m.cmd);
    const bool lock = opt.mode == SimMode::kLockstep;
    const bool in_set = joint && motion && (opt.cycle_set & (1u << j));

    // Lockstep: a second motion command to the same joint starts the next cycle.
    if (lock && in_set && (marked & (1u << j))) close_cycle();

    if (joint && (fault_bits[j] & kFaultSilent)) {
      ++stats.silent_swallowed;
    } else {
      Job jb;
      jb.addr = a;
      jb.cmd = m.cmd;
      const double lat_s = (opt.reply_latency_us[idx] + late_us[idx]) * 1e-6;
      jb.due_s = now() + lat_s;
      const uint64_t late_cycles =
          static_cast<uint64_t>(std::ceil(late_us[idx] * 1e-6 / opt.bus_period_s - 1e-9));
      if (motion) {
        apply_motion(m, joint, j, a, &jb);
        // Lockstep: replies follow the step that closes this cycle (+ late cycles); a motion
        // command outside the cycle set is answered at once with the current state.
        jb.due_cycle = stats.cycles + (in_set ? 1 : 0) + late_cycles;
      } else {
        jb.prebuilt = true;
        apply_setting(m, joint, j, a, &jb.msgs);
        jb.due_cycle = stats.cycles + late_cycles;
      }
      jobs.push_back(std::move(jb));
      if (lock) flush_due();
    }
    if (lock && in_set) {
      marked = static_cast<uint16_t>(marked | (1u << j));
      partial = true;
      if ((marked & opt.cycle_set) == opt.cycle_set) close_cycle();
    }
  }

  void apply_motion(const rs_msg_t& m, bool joint, size_t j, uint8_t a, Job* jb) {
    if (m.cmd == RS_CMD_GET_POSITION_COMMAND) {
      rs_position_cmd_t c{};
      if (rs_dec_position_cmd(&m, &c) != RS_OK) return;
      if (!c.words_equal) {
        // Kinova's header: both words must be equal. A mismatch is a firmware bug: the
        // setpoint is ignored and a command error is latched, so the firmware sees it.
        ++stats.bad_position_words;
        if (joint) act[j].command_position(std::nan(""));
        return;
      }
      if (joint) act[j].command_position(c.position_deg);
      else if (std::isfinite(c.position_deg)) finger[a - RS_ADDR_FINGER_FIRST].cmd_deg = std::max(0.0, std::min(120.0, static_cast<double>(c.position_deg)));
    } else if (m.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || m.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
      rs_pos_torque_cmd_t c{};
      if (rs_dec_pos_torque_cmd(&m, &c, &codec) != RS_OK) return;
      if (codec.reply_flag_word != RS_REPLY_FLAG_NONE && c.reply_flag_known) jb->extended = c.extended_reply;
      if (joint) {
        if (act[j].mode() == ActMode::kPosition) act[j].command_position(c.position_deg);
        act[j].command_torque(c.torque_Nm, now());
      } else if (std::isfinite(c.position_deg)) {
        finger[a - RS_ADDR_FINGER_FIRST].cmd_deg = std::max(0.0, std::min(120.0, static_cast<double>(c.position_deg)));
      }
    }
  }

  void apply_setting(const rs_msg_t& m, bool joint, size_t j, uint8_t a, std::vector<rs_msg_t>* out) {
    rs_msg_t r;
    if (!joint) {  // fingers accept settings without effect
      ack(a, m.cmd, true, out);
      return;
    }
    Actuator& ac = act[j];
    switch (m.cmd) {
      case RS_CMD_SEND_TORQUE_CONFIG_SAFETY: {
        rs_torque_safety_t c{};
        const bool ok = rs_dec_torque_safety(&m, &c) == RS_OK && ac.configure_safety(c.max_torque_Nm, c.safety_factor);
        ack(a, m.cmd, ok, out);
        break;
      }
      case RS_CMD_GET_TORQUE_VALIDATION_REQUEST: {
        rs_torque_validation_t v{ac.validate_torque() ? RS_TORQUE_VALID : 0u, false};
        if (rs_enc_torque_validation(&r, a, &v) == RS_OK) out->push_back(r);
        break;
      }
      case RS_CMD_SWITCH_CONTROL_MODE_REQUEST: {
        uint32_t raw = 0;
        bool known = false;
        rs_dec_switch_mode_request(&m, &raw, &known);
        uint32_t reply = RS_MODE_REPLY_NONE;
        if (known) {
          const ActMode md = ac.request_mode(raw == RS_CTRL_MODE_TORQUE ? ActMode::kTorque : ActMode::kPosition, now());
          reply = md == ActMode::kTorque ? RS_MODE_REPLY_TORQUE : RS_MODE_REPLY_POSITION;
        }
        if (rs_enc_switch_mode_reply(&r, a, reply) == RS_OK) out->push_back(r);
        break;
      }
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1: {
        rs_torque_params1_t c{};
        const bool ok = rs_dec_torque_params1(&m, &c) == RS_OK && std::isfinite(c.inactivity_time_ms) &&
                        c.inactivity_time_ms >= 1.0f && c.inactivity_time_ms <= 10000.0f;
        if (ok) ac.set_watchdog_ms(c.inactivity_time_ms);
        ack(a, m.cmd, ok, out);
        break;
      }
      case RS_CMD_CLEAR_FAULT_FLAG: {
        uint32_t type = 0;
        rs_dec_clear_fault(&m, &type);
        ac.clear_errors(type);
        ack(a, m.cmd, true, out);
        break;
      }
      case RS_CMD_SET_ZERO_TORQUESENSOR:
        ac.zero_torque_sensor();
        ack(a, m.cmd, true, out);
        break;
      case RS_CMD_PROGRAM_JOINT_ZERO: {
        // Word 0 (float32) is the angle the current position reads from now on; all-zero
        // data (the encoder's default) programs 0 deg.
        float v = 0;
        rs_msg_get_f32(&m, 0, &v);
        ac.program_zero(v);
        ack(a, m.cmd, std::isfinite(v), out);
        break;
      }
      case RS_CMD_GET_TEMPERATURE: {
        rs_raw_payload_t p{};
        p.word_raw[0] = rs_f32_to_bits(static_cast<float>(ac.temp_frame_C()));
        p.word_raw[1] = rs_f32_to_bits(static_cast<float>(ac.temp_winding_C()));
        if (rs_enc_raw(&r, RS_CMD_SET_TEMPERATURE, a, RS_ADDR_HOST, &p) == RS_OK) out->push_back(r);
        break;
      }
      case RS_CMD_STAR_ASSERV:
      case RS_CMD_STOP_ASSERV:
      case RS_CMD_SEND_TORQUE_CONFIG_FILTERS:
      case RS_CMD_SEND_TORQUE_CONTROL_LIMITS:
      case RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED:
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2:
      case RS_CMD_SET_PID_FILTERS:
      case RS_CMD_KP_GAIN:
      case RS_CMD_KI_KD_GAIN:
        // Accepted and recorded; their effect on the real actuator is not public.
        ack(a, m.cmd, true, out);
        break;
      default:
        ack(a, m.cmd, false, out);
        break;
    }
  }

  void decode_bytes(const uint8_t* data, size_t len) {
    size_t off = 0;
    while (off < len) {
      rs_msg_t msgs[8];
      size_t used = 0, n = 0;
      rs_stream_feed(&rx, data + off, len - off, msgs, 8, &used, &n);
      off += used;
      for (size_t k = 0; k < n; ++k) handle(msgs[k]);
      if (used == 0 && n == 0) break;
    }
    stats.bytes_skipped = rx.stats.bytes_skipped;
  }

  // ------------------------------------------------------------------ link
  bool open_link(std::string* err) {
    int slave = -1;
    char name[256];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) {
      *err = std::string("openpty: ") + std::strerror(errno);
      return false;
    }
    termios t;
    tcgetattr(slave, &t);
    cfmakeraw(&t);  // no byte translated, no echo
    tcsetattr(slave, TCSANOW, &t);
    // The slave is not kept open: the master then sees POLLHUP while no client has it open,
    // which is how the end of a lockstep client is detected.
    close(slave);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    slave_path = name;
    struct stat st;
    if (lstat(opt.link_path.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        *err = opt.link_path + " exists and is not a symlink; refusing to replace it";
        return false;
      }
      unlink(opt.link_path.c_str());
    }
    if (symlink(name, opt.link_path.c_str()) != 0) {
      *err = "symlink " + opt.link_path + ": " + std::strerror(errno);
      return false;
    }
    symlinked = true;
    return true;
  }

  // Writes what the pacing allows; returns false on a hard error.
  void write_tx(double wall_now) {
    if (tx_head >= tx.size()) {
      tx.clear();
      tx_head = 0;
      return;
    }
    if (opt.no_link) {
      tx_taken.insert(tx_taken.end(), tx.begin() + static_cast<long>(tx_head), tx.end());
      tx.clear();
      tx_head = 0;
      return;
    }
    size_t allow = tx.size() - tx_head;
    if (opt.mode == SimMode::kRealtime) {
      // The line carries one byte per byte_s from tx_free_at on; a byte is handed to the pty
      // when its last bit would have left, so the client sees it no earlier than on a wire.
      const double can = std::floor((wall_now - tx_free_at) / byte_s + 1e-9);
      allow = std::min(allow, static_cast<size_t>(std::max(0.0, can)));
    }
    if (allow == 0) return;
    const ssize_t w = ::write(master, tx.data() + tx_head, allow);
    if (w > 0) {
      tx_head += static_cast<size_t>(w);
      tx_free_at += static_cast<double>(w) * byte_s;
    }
    if (tx_head >= tx.size()) {
      tx.clear();
      tx_head = 0;
    }
  }

  // Reads what is available; returns false when the client has gone (POLLHUP after use).
  bool read_rx(double wall_now, short revents) {
    uint8_t buf[4096];
    while (true) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        client_seen = true;
        last_rx_wall = wall_now;
        if (opt.mode == SimMode::kLockstep) {
          decode_bytes(buf, static_cast<size_t>(n));
        } else {
          for (ssize_t k = 0; k < n; ++k) {
            // The bytes came over a line at the configured baud: each arrives one byte time
            // after the previous one at the earliest.
            rx_last_arrival = std::max(wall_now, rx_last_arrival + byte_s);
            rx_bytes.emplace_back(buf[k], rx_last_arrival);
          }
        }
        // A short read emptied the pty: what comes later is seen by the next poll, so the
        // read that would only return EAGAIN is saved.
        if (static_cast<size_t>(n) < sizeof buf) break;
        continue;
      }
      break;
    }
    if (revents & POLLHUP) {
      if (client_seen) return false;
    } else {
      client_seen = true;  // a client has the slave open
    }
    return true;
  }
};

Sim::Sim() : impl_(new Impl) {}
Sim::~Sim() = default;

const std::string& Sim::pty_path() const { return impl_->slave_path; }
const SimStats& Sim::stats() const { return impl_->stats; }
const Arm& Sim::arm() const { return impl_->arm; }
const Actuator& Sim::actuator(int joint) const { return impl_->act[static_cast<size_t>(joint)]; }
double Sim::time_s() const { return impl_->now(); }
void Sim::set_truth_observer(std::function<void(const Truth&)> f) { impl_->observer = std::move(f); }
void Sim::close_cycle() {
  impl_->close_cycle();
  impl_->write_tx(mono_s());
}
void Sim::feed_rx(const uint8_t* data, size_t len) {
  impl_->decode_bytes(data, len);
  impl_->write_tx(mono_s());
}
std::vector<uint8_t> Sim::take_tx() {
  impl_->write_tx(mono_s());
  std::vector<uint8_t> out;
  out.swap(impl_->tx_taken);
  return out;
}
bool Sim::snapshot(const std::string& png, std::string* err) { return impl_->render_to(png, err); }

bool Sim::init(const SimOptions& opt, std::string* err) {
  Impl& I = *impl_;
  I.opt = opt;
  std::string e;
  if (opt.baud < 1200 || opt.baud > 50000000) {
    *err = "baud must be in [1200, 50000000]";
    return false;
  }
  if (!(opt.bus_period_s > 0)) {
    *err = "bus period must be > 0";
    return false;
  }
  ArmConfig ac = opt.arm;
  ac.urdf_path = opt.model_path;
  if (I.arm.load(ac, &e) != ArmStatus::kOk) {
    *err = e;
    return false;
  }
  I.steps_per_period = static_cast<int>(std::lround(opt.bus_period_s / ac.dt_s));
  if (I.steps_per_period < 1 || std::fabs(I.steps_per_period * ac.dt_s - opt.bus_period_s) > 1e-9) {
    *err = "bus period must be a whole number of physics steps";
    return false;
  }
  Vec6 q{}, z{};
  for (size_t j = 0; j < 6; ++j) {
    const ActuatorParams p = actuator_params_default(static_cast<int>(j));
    q[j] = (p.robot_sign * opt.initial_robot_deg[j] + p.robot_offset_deg) * kPi / 180.0;
  }
  I.arm.set_state(q, z);
  const Vec6 hold = I.arm.gravity_hold_Nm();
  for (size_t j = 0; j < 6; ++j) {
    ActuatorParams p = actuator_params_default(static_cast<int>(j));
    p.torque_lag_s = opt.torque_lag_ms * 1e-3;
    p.friction_comp = opt.friction_comp;
    // Explicit damping is stable for Kd dt / I < 2: cap it with margin for the lightest
    // inertia the joint can show (2e-4 kg m^2 for the bare hand about joint 6, plus the rotor).
    p.kd_Nmsrad = std::min(p.kd_Nmsrad, 0.8 * (2e-4 + I.arm.armature_kgm2()[j]) / ac.dt_s);
    I.act[j].init(p, opt.seed * 1000003ull + j, q[j], hold[j]);
    I.act[j].set_watchdog_ms(opt.watchdog_ms);
  }
  I.fault_rng = Rng(opt.seed ^ 0xFA017ull);
  I.faults = opt.faults;
  I.fault_on.assign(opt.faults.size(), false);
  rs_codec_cfg_default(&I.codec);
  I.codec.reply_flag_word = static_cast<uint8_t>(opt.reply_flag_word);
  if (rs_codec_cfg_check(&I.codec) != RS_OK) {
    *err = "reply flag word must be 1 or none";
    return false;
  }
  rs_stream_init(&I.rx, static_cast<rs_framing_t>(opt.framing));
  I.byte_s = 10.0 / static_cast<double>(opt.baud);
  if (!opt.record_path.empty()) {
    I.record = std::fopen(opt.record_path.c_str(), "w");
    if (!I.record) {
      *err = "cannot write " + opt.record_path + ": " + std::strerror(errno);
      return false;
    }
  }
  if (!opt.lcm_url.empty()) {
    I.lcm = lcm_create(opt.lcm_url.c_str());
    if (!I.lcm) {
      *err = "LCM URL not usable: " + opt.lcm_url;
      return false;
    }
  }
  if (!opt.frames_dir.empty()) {
    if (!(opt.fps > 0 && opt.fps <= 1000)) {
      *err = "fps must be in (0, 1000]";
      return false;
    }
    mkdir(opt.frames_dir.c_str(), 0755);
    I.renderer.reset(new Renderer);
    if (!I.renderer->init(opt.image_w, opt.image_h, &e)) {
      *err = e;
      return false;
    }
  }
  if (!opt.no_link && !I.open_link(err)) return false;
  I.update_faults();
  return true;
}

int Sim::run() {
  Impl& I = *impl_;
  if (I.opt.no_link || I.master < 0) return 1;
  const bool lock = I.opt.mode == SimMode::kLockstep;
  I.t0_wall = mono_s();
  const double dt = I.arm.dt_s();
  const double spin_s = std::max(0.0, I.opt.lockstep_spin_us) * 1e-6;
  int rc = 0;
  while (!stop_.load()) {
    if (I.opt.duration_s > 0 && I.now() + 1e-12 >= I.opt.duration_s) break;
    double wall = mono_s();
    // Wait for bytes (or the next physics step / byte slot in realtime).
    double timeout_s = lock ? 0.05 : 0.0;
    if (!lock) {
      const double sim_wall = wall - I.t0_wall;
      double next = I.now() + dt;
      if (I.tx_head < I.tx.size()) next = std::min(next, (I.tx_free_at - I.t0_wall) + I.byte_s);
      if (!I.rx_bytes.empty()) next = std::min(next, I.rx_bytes.front().second - I.t0_wall);
      for (const Job& jb : I.jobs) next = std::min(next, jb.due_s);
      timeout_s = std::max(0.0, next - sim_wall);
    } else if (I.partial) {
      timeout_s = std::max(0.0, std::min(0.05, I.last_rx_wall + I.opt.lockstep_idle_ms * 1e-3 - wall));
    }
    pollfd p{I.master, POLLIN, 0};
    int pr = 0;
    if (lock && spin_s > 0) {
      // Opt-in busy poll: the client's next bytes usually come within tens of us, and a
      // zero-timeout poll sees them without the sleep and wake-up a blocking ppoll costs.
      // The pty hands bytes over in a kernel worker: yielding between polls lets it run on
      // this core instead of waiting for one. What is read, and when a partial cycle is
      // closed, stays as without it.
      const timespec zero{0, 0};
      const double spin_end = wall + std::min(spin_s, timeout_s);
      do {
        pr = ppoll(&p, 1, &zero, nullptr);
        if (pr == 0) sched_yield();
      } while (pr == 0 && !stop_.load(std::memory_order_relaxed) && mono_s() < spin_end);
      if (pr == 0) timeout_s = std::max(0.0, timeout_s - (mono_s() - wall));
    }
    if (pr == 0) {
      timespec ts{static_cast<time_t>(timeout_s), static_cast<long>((timeout_s - std::floor(timeout_s)) * 1e9)};
      pr = ppoll(&p, 1, &ts, nullptr);
    }
    if (pr < 0 && errno != EINTR) {
      rc = 1;
      break;
    }
    wall = mono_s();
    if (pr > 0) {
      if (!I.read_rx(wall, p.revents)) {
        if (lock) break;  // the client closed the port
      }
      if (p.revents & POLLHUP) {
        // No client: avoid spinning on the permanent POLLHUP.
        timespec nap{0, lock ? 1000000L : 200000L};
        nanosleep(&nap, nullptr);
      }
    }
    if (lock) {
      if (I.partial && wall - I.last_rx_wall >= I.opt.lockstep_idle_ms * 1e-3) {
        ++I.stats.idle_closed_cycles;
        I.close_cycle();
      }
      I.write_tx(wall);
      continue;
    }
    // Realtime: physics follows the wall clock; bytes are handled when they have arrived.
    const double sim_wall = wall - I.t0_wall;
    int guard = 0;
    while (I.now() + dt <= sim_wall + 1e-12 && guard++ < 200) {
      while (!I.rx_bytes.empty() && I.rx_bytes.front().second - I.t0_wall <= I.now()) {
        const uint8_t b = I.rx_bytes.front().first;
        I.rx_bytes.pop_front();
        I.decode_bytes(&b, 1);
      }
      I.flush_due();
      I.step_physics();
    }
    while (!I.rx_bytes.empty() && I.rx_bytes.front().second - I.t0_wall <= I.now()) {
      const uint8_t b = I.rx_bytes.front().first;
      I.rx_bytes.pop_front();
      I.decode_bytes(&b, 1);
    }
    I.flush_due();
    I.write_tx(wall);
  }
  // One last truth sample at exit: non-motion commands (0x203 back to position
  // mode at the end of a client's stop) close no cycle, so without it the
  // truth log would end before them.
  I.publish_truth();
  if (!I.opt.snapshot_png.empty()) {
    std::string e;
    if (!I.render_to(I.opt.snapshot_png, &e)) {
      std::fprintf(stderr, "jaco-hostsim: snapshot failed: %s\n", e.c_str());
      rc = 1;
    }
  }
  if (I.record) std::fflush(I.record);
  return rc;
}

}  // namespace hostsim
