// hostsim sim: the stepping loop (realtime and lockstep), reply timing, physics and truth
// glue, and the pty link. The protocol is in dispatch.cpp, faults in faults.cpp, the
// command record in record.cpp, pictures in render.cpp.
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

#include <lcm/lcm.h>

extern "C" {
#include "jaco_sim_truth_t.h"
}
#include "hostsim/proto.hpp"

#include "hostsim/dispatch.hpp"
#include "hostsim/faults.hpp"
#include "hostsim/record.hpp"
#include "hostsim/render.hpp"

namespace hostsim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double mono_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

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

struct Sim::Impl {
  SimOptions opt;
  Arm arm;
  std::array<Actuator, 6> act;
  std::array<Finger, 3> finger;
  Faults faults;
  Dispatch dispatch{act, finger, arm, faults};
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
  // outputs
  Record record;
  lcm_t* lcm = nullptr;
  std::unique_ptr<Renderer> renderer;
  double next_frame_s = 0;
  std::function<void(const Truth&)> observer;
  int steps_per_period = 4;
  double t0_wall = 0;

  ~Impl() {
    if (master >= 0) close(master);
    if (symlinked) unlink(opt.link_path.c_str());
    if (lcm) lcm_destroy(lcm);
  }

  double now() const { return arm.time_s(); }

  // ------------------------------------------------------------------ physics
  void update_faults() { faults.update(now(), &act); }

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
      t.faults[j] = faults.bits(j);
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
  // Encodes a burst of replies onto the line, through the reply faults.
  void send_msgs(uint8_t addr, const std::vector<rs_msg_t>& msgs) {
    const int joint = rs_addr_is_joint(addr) ? addr - RS_ADDR_JOINT_FIRST : -1;
    const double drop = faults.reply_rate(FaultSpec::kDrop, joint);
    const double corrupt = faults.reply_rate(FaultSpec::kCorrupt, joint);
    for (const rs_msg_t& m : msgs) {
      if (drop > 0 && faults.drop_reply(drop)) {
        ++stats.replies_dropped;
        continue;
      }
      uint8_t buf[RS_FRAME_MAX];
      size_t n = 0;
      if (rs_frame_encode(static_cast<rs_framing_t>(opt.framing), &m, buf, sizeof buf, &n) != RS_OK) continue;
      if (corrupt > 0) stats.bytes_corrupted += faults.corrupt(corrupt, buf, n);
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
      dispatch.motion_replies(jb.addr, jb.cmd, jb.extended, &msgs);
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

  // ------------------------------------------------------------------ commands
  void record_cmd(const rs_msg_t& m) {
    if (!record.is_open()) return;
    const char* mode = nullptr;
    if (rs_addr_is_joint(m.dst))
      mode = act[m.dst - RS_ADDR_JOINT_FIRST].mode() == ActMode::kTorque ? "torque" : "position";
    record.write(now(), mode, m, codec);
  }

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
    const bool motion = is_motion_cmd(m.cmd);
    const bool lock = opt.mode == SimMode::kLockstep;
    const bool in_set = joint && motion && (opt.cycle_set & (1u << j));

    // Lockstep: a second motion command to the same joint starts the next cycle.
    if (lock && in_set && (marked & (1u << j))) close_cycle();

    if (joint && faults.silent(j)) {
      ++stats.silent_swallowed;
    } else {
      Job jb;
      jb.addr = a;
      jb.cmd = m.cmd;
      const double late_us = faults.late_us(idx);
      const double lat_s = (opt.reply_latency_us[idx] + late_us) * 1e-6;
      jb.due_s = now() + lat_s;
      const uint64_t late_cycles =
          static_cast<uint64_t>(std::ceil(late_us * 1e-6 / opt.bus_period_s - 1e-9));
      if (motion) {
        if (!dispatch.apply_motion(m, now(), &jb.extended)) ++stats.bad_position_words;
        // Lockstep: replies follow the step that closes this cycle (+ late cycles); a motion
        // command outside the cycle set is answered at once with the current state.
        jb.due_cycle = stats.cycles + (in_set ? 1 : 0) + late_cycles;
      } else {
        jb.prebuilt = true;
        dispatch.apply_setting(m, now(), &jb.msgs);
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
  I.faults.init(opt.faults, opt.seed ^ 0xFA017ull);
  rs_codec_cfg_default(&I.codec);
  I.codec.reply_flag_word = static_cast<uint8_t>(opt.reply_flag_word);
  if (rs_codec_cfg_check(&I.codec) != RS_OK) {
    *err = "reply flag word must be 1 or none";
    return false;
  }
  I.dispatch.configure(I.codec, opt.torque_sign_flip);
  I.dispatch.configure_switch(opt.require_validation, opt.switch_refusal_answer);
  rs_stream_init(&I.rx, static_cast<rs_framing_t>(opt.framing));
  I.byte_s = 10.0 / static_cast<double>(opt.baud);
  if (!opt.record_path.empty() && !I.record.open(opt.record_path, err)) return false;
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
  I.record.flush();
  return rc;
}

}  // namespace hostsim
