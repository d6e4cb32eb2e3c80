// hostsim sim: the stepping loop (realtime and lockstep), reply timing, physics and truth
// glue, and the link (the pty, or the simulation link's Unix socket). The protocol is in
// dispatch.cpp, faults in faults.cpp, the command record in record.cpp, pictures in
// render.cpp.
#include "hostsim/sim.hpp"

#include "jaco/port/posix/simring.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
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
#include <limits>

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
constexpr double kNever = std::numeric_limits<double>::infinity();

double mono_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

// A reply burst to be sent: for motion commands the content is built when it is due (after
// the step, with the state then); other replies are built when the command arrives.
struct Job {
  double ready_s = 0;      // realtime, full duplex: command's last byte + latency (monotonic s)
  double lat_s = 0;        // realtime: this actuator's turnaround latency (+ late fault)
  uint64_t due_cycle = 0;  // lockstep: after this many completed cycles
  uint8_t addr = 0;
  uint16_t cmd = 0;
  bool extended = true;
  bool prebuilt = false;
  std::vector<rs_msg_t> msgs;
};

// Realtime: one received byte and the time its last bit is in (monotonic s).
struct RxByte {
  uint8_t b;
  bool completes;  // it completes a message (found ahead by a copy of the decoder)
  double t_s;
};

// Realtime: one reply message on the return line from start_s, one byte per byte time.
struct TxMsg {
  double start_s;
  uint8_t n, done;
  uint8_t b[RS_FRAME_MAX];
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
  // link: the pty master, or the connected socket of the simulation link (-1: no client)
  int master = -1;
  int listen_fd = -1;                               // simulation link: the listening socket
  // Simulation link: the client's shared-memory ring once it passed one (its bytes then go
  // through the ring, the socket only says when the client is gone), and whether its first
  // message (a ring, or bytes of the bus) is still to come.
  port_simring* ring = nullptr;
  bool hello_pending = false;
  double next_socket_check = 0;
  std::string slave_path;
  bool symlinked = false, socket_bound = false, client_seen = false;
  double byte_s = 0;
  std::vector<uint8_t> tx;                          // lockstep: encoded, not yet written
  size_t tx_head = 0;
  std::vector<uint8_t> tx_taken;                    // no_link mode output
  // realtime link timing, all in monotonic seconds (docs/hostsim.md "Reply timing")
  std::deque<RxByte> rx_bytes;                      // read, not yet decoded
  rs_stream_t rx_ahead{};                           // decoder copy run at read time
  double rx_last_arrival = 0;
  double rx_msg_end_s = 0;                          // last byte of the message being handled
  double master_last_s = -kNever;                   // last byte the master put on the bus
  std::deque<TxMsg> txq;                            // replies on (or queued for) the line
  double line_free_s = 0;                           // the return line is free from
  bool tx_blocked = false;                          // the pty is full: wait for POLLOUT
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
    if (ring) port_simring_detach(ring, PORT_SIMRING_TO_MASTER);
    if (master >= 0) close(master);
    if (listen_fd >= 0) close(listen_fd);
    if (symlinked || socket_bound) unlink(opt.link_path.c_str());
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
      const double step = std::max(-s, std::min(s, f.cmd_deg - f.pos_deg));
      f.pos_deg += step;
      f.vel_deg_s = step / dt;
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
    for (size_t k = 0; k < 3; ++k) t.finger_pos_deg[k] = finger[k].pos_deg;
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
    for (size_t k = 0; k < 3; ++k) m.finger_pos_deg[k] = t.finger_pos_deg[k];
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
  // Encodes a burst of replies onto the line, through the reply faults. Realtime: the burst
  // starts at start_s or when the line is free, one byte per byte time.
  void send_msgs(uint8_t addr, const std::vector<rs_msg_t>& msgs, double start_s = 0) {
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
      ++stats.msgs_tx;
      if (realtime_link()) {
        TxMsg t;
        t.start_s = std::max(start_s, line_free_s);
        t.n = static_cast<uint8_t>(n);
        t.done = 0;
        std::memcpy(t.b, buf, n);
        line_free_s = t.start_s + static_cast<double>(n) * byte_s;
        txq.push_back(t);
        continue;
      }
      tx.insert(tx.end(), buf, buf + n);
    }
  }

  void emit(Job& jb, double start_s = 0) {
    if (jb.prebuilt) {
      send_msgs(jb.addr, jb.msgs, start_s);
    } else {
      std::vector<rs_msg_t> msgs;
      dispatch.motion_replies(jb.addr, jb.cmd, jb.extended, &msgs);
      send_msgs(jb.addr, msgs, start_s);
    }
  }

  // Lockstep (and no-link realtime, which has no clock): due jobs after the cycle count.
  void flush_due() {
    std::vector<Job> keep;
    for (Job& jb : jobs) {
      if (jb.due_cycle <= stats.cycles) emit(jb);
      else keep.push_back(std::move(jb));
    }
    jobs.swap(keep);
  }

  // ------------------------------------------------------------------ realtime timing
  // Realtime over the pty: replies are timed by bytes on a modelled bus, not by physics
  // steps; the physics keeps its own stepping and answers with its latest state.
  bool realtime_link() const { return opt.mode == SimMode::kRealtime && !opt.no_link; }

  // The reply that goes on the line next and the time it may start. Half duplex: the lowest
  // address first, one turnaround latency after the master's last byte (a master still
  // talking defers it), then back to back. Full duplex: in the order they became ready,
  // each one latency after its own command. Either way one talker on the return line.
  bool next_reply(size_t* idx, double* t_s) const {
    if (jobs.empty()) return false;
    size_t best = 0;
    for (size_t k = 1; k < jobs.size(); ++k) {
      const bool better = opt.duplex == Duplex::kHalf ? jobs[k].addr < jobs[best].addr
                                                      : jobs[k].ready_s < jobs[best].ready_s;
      if (better) best = k;
    }
    const Job& jb = jobs[best];
    const double ready = opt.duplex == Duplex::kHalf ? master_last_s + jb.lat_s : jb.ready_s;
    *idx = best;
    *t_s = std::max(ready, line_free_s);
    return true;
  }

  // Half duplex: a received byte that started on the line before the reply could start
  // means the master is still talking (a turnaround shorter than a byte time must not slip
  // in between two of its bytes): the reply waits until that byte is in.
  bool master_talking_at(double t_s) const {
    return opt.duplex == Duplex::kHalf && !rx_bytes.empty() && rx_bytes.front().t_s - byte_s < t_s;
  }

  // Runs every event due by `wall` in time order: physics steps (ending at t0 + now + dt),
  // received bytes (at their arrival), reply starts. On a tie the physics goes first, so a
  // command or reply sees the latest state. Returns false if it stopped at its guard.
  bool advance_realtime(double wall) {
    const double dt = arm.dt_s();
    for (int guard = 0; guard < 2000; ++guard) {
      const double t_ph = t0_wall + now() + dt;
      const double t_rx = rx_bytes.empty() ? kNever : rx_bytes.front().t_s;
      size_t ji = 0;
      double t_job = kNever;
      if (!next_reply(&ji, &t_job) || master_talking_at(t_job)) t_job = kNever;
      if (std::min(t_ph, std::min(t_rx, t_job)) > wall + 1e-12) return true;
      if (t_ph <= t_rx && t_ph <= t_job) {
        step_physics();
      } else if (t_rx <= t_job) {
        const RxByte rb = rx_bytes.front();
        rx_bytes.pop_front();
        if (opt.duplex == Duplex::kHalf && !txq.empty() && txq.back().start_s + txq.back().n * byte_s > rb.t_s)
          ++stats.bus_collisions;  // the master talks while a reply is on the line
        master_last_s = rb.t_s;
        rx_msg_end_s = rb.t_s;
        decode_bytes(&rb.b, 1);
      } else {
        Job jb = std::move(jobs[ji]);
        jobs.erase(jobs.begin() + static_cast<long>(ji));
        emit(jb, t_job);
      }
    }
    return false;
  }

  // The next moment the loop has work: a physics step, a received message complete, a reply
  // start, the end of the reply message being sent (whole messages are handed to the pty
  // when their last bit would have left; bytes in between only when woken anyway).
  double next_wake_realtime() const {
    double next = t0_wall + now() + arm.dt_s();
    for (const RxByte& rb : rx_bytes) {
      if (rb.completes) {
        next = std::min(next, rb.t_s);
        break;
      }
    }
    size_t ji = 0;
    double t_job = 0;
    // A reply the master's queued bytes hold back cannot start before the last of them is in.
    if (next_reply(&ji, &t_job)) next = std::min(next, master_talking_at(t_job) ? rx_bytes.back().t_s : t_job);
    if (!txq.empty() && !tx_blocked) next = std::min(next, txq.front().start_s + txq.front().n * byte_s);
    return next;
  }

  // Hands the pty every reply byte whose last bit has left by `wall`, in one write.
  void write_tx_realtime(double wall) {
    if (txq.empty() || tx_blocked) return;
    uint8_t buf[4096];
    size_t len = 0;
    for (const TxMsg& m : txq) {
      const double can = std::floor((wall - m.start_s) / byte_s + 1e-9);
      const size_t upto = static_cast<size_t>(std::max(0.0, std::min(can, static_cast<double>(m.n))));
      if (upto <= m.done || len + (upto - m.done) > sizeof buf) break;
      std::memcpy(buf + len, m.b + m.done, upto - m.done);
      len += upto - m.done;
      if (upto < m.n) break;
    }
    if (len == 0) return;
    const ssize_t w = link_write(buf, len);
    if (w < 0) {
      if (errno == EAGAIN || errno == EINTR) tx_blocked = true;
      else txq.clear();  // nobody can read them
      return;
    }
    size_t left = static_cast<size_t>(w);
    while (left > 0 && !txq.empty()) {
      TxMsg& m = txq.front();
      const size_t take = std::min(left, static_cast<size_t>(m.n - m.done));
      m.done = static_cast<uint8_t>(m.done + take);
      left -= take;
      if (m.done == m.n) txq.pop_front();
    }
    if (static_cast<size_t>(w) < len) tx_blocked = true;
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
    else if (rs_addr_is_finger(m.dst))
      mode = "position";  // the fingers have no other mode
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
      jb.lat_s = (opt.reply_latency_us[idx] + late_us) * 1e-6;
      jb.ready_s = rx_msg_end_s + jb.lat_s;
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
  // Both links take the same bytes; the socket's writes must not raise SIGPIPE in a process
  // that did not ignore it (tests and benchmarks run the Sim in a thread).
  ssize_t link_write(const void* p, size_t n) {
    if (master < 0) {
      errno = EPIPE;
      return -1;
    }
    if (ring) {
      const size_t w = port_simring_put(ring, PORT_SIMRING_TO_MASTER, static_cast<const uint8_t*>(p), n);
      if (w == 0 && n > 0) {
        errno = EAGAIN;
        return -1;
      }
      return static_cast<ssize_t>(w);
    }
    return opt.link_socket ? ::send(master, p, n, MSG_NOSIGNAL) : ::write(master, p, n);
  }

  // The simulation link: a listening Unix stream socket at link_path. It is bound under a
  // temporary name and hard-linked into place once it listens, so a client that sees the
  // path can connect; link() also refuses a path that exists (no silent replacement).
  bool open_socket(std::string* err) {
    const std::string& path = opt.link_path;
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    const std::string tmp = path + ".bind";
    if (tmp.size() >= sizeof sa.sun_path) {
      *err = "sim:" + path + ": socket path too long (at most " + std::to_string(sizeof sa.sun_path - 6) + " bytes)";
      return false;
    }
    struct stat st;
    if (lstat(path.c_str(), &st) == 0) {
      *err = "sim:" + path + " exists; refusing to replace it (a socket left by a killed jaco-hostsim? remove it)";
      return false;
    }
    std::memcpy(sa.sun_path, tmp.c_str(), tmp.size() + 1);
    listen_fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (listen_fd < 0) {
      *err = std::string("socket: ") + std::strerror(errno);
      return false;
    }
    unlink(tmp.c_str());  // a leftover of an earlier run that died between bind and link
    if (::bind(listen_fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
      const int e = errno;
      *err = "sim:" + path + ": bind: " + std::strerror(e) + (e == ENOENT ? " (the directory does not exist)" : "");
      return false;
    }
    if (::listen(listen_fd, 1) != 0 || ::link(tmp.c_str(), path.c_str()) != 0) {
      const int e = errno;
      unlink(tmp.c_str());
      *err = "sim:" + path + ": " + std::strerror(e) + (e == EEXIST ? " (refusing to replace it)" : "");
      return false;
    }
    unlink(tmp.c_str());
    socket_bound = true;
    slave_path = path;
    return true;
  }

  // Simulation link: takes a waiting client. While one is connected another is accepted
  // and closed at once (one master on the bus, as TIOCEXCL gives the pty).
  void accept_client() {
    for (;;) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      if (master >= 0) {
        ++stats.link_refused;
        close(fd);
        continue;
      }
      master = fd;
      hello_pending = true;
      ++stats.link_clients;
    }
  }

  // Simulation link: the client went away. Lockstep ends the run (as on the pty); realtime
  // drops what was queued for it and waits for the next one.
  void drop_client() {
    if (ring) port_simring_detach(ring, PORT_SIMRING_TO_MASTER);
    ring = nullptr;
    hello_pending = false;
    if (master >= 0) close(master);
    master = -1;
    txq.clear();
    tx.clear();
    tx_head = 0;
    tx_blocked = false;
  }

  bool open_link(std::string* err) {
    if (opt.link_socket) return open_socket(err);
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

  // Lockstep and no-link: writes every encoded byte at once (logical time, no pacing).
  void write_tx(double wall_now) {
    if (realtime_link()) {
      write_tx_realtime(wall_now);
      return;
    }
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
    const size_t allow = tx.size() - tx_head;
    const ssize_t w = link_write(tx.data() + tx_head, allow);
    if (w > 0) tx_head += static_cast<size_t>(w);
    if (tx_head >= tx.size()) {
      tx.clear();
      tx_head = 0;
    }
  }

  // Reads what is available; returns false when the client has gone (POLLHUP after use;
  // on the simulation link the end of its stream or a reset).
  // Bytes of the bus from the client, however they came.
  void consume_rx(const uint8_t* buf, size_t n, double wall_now) {
    client_seen = true;
    last_rx_wall = wall_now;
    if (opt.mode == SimMode::kLockstep) {
      decode_bytes(buf, n);
    } else {
      for (size_t k = 0; k < n; ++k) {
        // The bytes came over a line at the configured baud: a byte read now started
        // now at the earliest and each one follows the one before, so its last bit is
        // in one byte time later. The decoder copy marks the bytes that complete a
        // message: the loop wakes for those, not for every byte.
        rx_last_arrival = std::max(wall_now, rx_last_arrival) + byte_s;
        rs_msg_t m;
        const bool completes = rs_stream_push(&rx_ahead, buf[k], &m);
        rx_bytes.push_back(RxByte{buf[k], completes, rx_last_arrival});
      }
    }
  }

  // Simulation link: the client's first message. With a region (SCM_RIGHTS) and the magic,
  // its ring carries the bytes from now on and the client hears 'R'; a region it cannot
  // map closes the client. Without one, what came is bytes of the bus on the socket.
  // False when the client has gone.
  bool take_hello(double wall_now) {
    uint8_t buf[4096];
    iovec iov{buf, sizeof buf};
    alignas(cmsghdr) char ctl[CMSG_SPACE(sizeof(int))];
    msghdr m{};
    m.msg_iov = &iov;
    m.msg_iovlen = 1;
    m.msg_control = ctl;
    m.msg_controllen = sizeof ctl;
    const ssize_t n = ::recvmsg(master, &m, MSG_DONTWAIT | MSG_CMSG_CLOEXEC);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) return true;
    int fd = -1;
    for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_RIGHTS && c->cmsg_len >= CMSG_LEN(sizeof(int))) {
        std::memcpy(&fd, CMSG_DATA(c), sizeof fd);
      }
    }
    if (n <= 0) {
      if (fd >= 0) close(fd);
      drop_client();
      return false;
    }
    hello_pending = false;
    if (fd < 0) {
      consume_rx(buf, static_cast<size_t>(n), wall_now);
      return true;
    }
    const bool hello = n == 8 && std::memcmp(buf, PORT_SIMRING_MAGIC, 8) == 0;
    ring = hello ? port_simring_attach(fd) : nullptr;
    close(fd);
    const char ack = 'R';
    if (!ring || ::send(master, &ack, 1, MSG_NOSIGNAL) != 1) {
      drop_client();
      return false;
    }
    ++stats.link_ring_clients;
    return true;
  }

  bool read_rx(double wall_now, short revents) {
    uint8_t buf[4096];
    if (master < 0) return true;
    if (opt.link_socket && hello_pending) {
      if (!(revents & (POLLIN | POLLHUP | POLLERR))) return true;
      if (!take_hello(wall_now)) return false;
      if (!ring) return true;
      revents = 0;
    }
    if (ring) {
      // The socket says only that the client is gone: its end of stream (or a reset).
      if (revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
          drop_client();
          return false;
        }
      }
      for (;;) {
        const size_t n = port_simring_get(ring, PORT_SIMRING_TO_SIM, buf, sizeof buf);
        if (n == 0) break;
        consume_rx(buf, n, wall_now);
      }
      if (port_simring_writer_closed(ring, PORT_SIMRING_TO_SIM)) {
        drop_client();
        return false;
      }
      return true;
    }
    while (true) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        consume_rx(buf, static_cast<size_t>(n), wall_now);
        // A short read emptied the pty: what comes later is seen by the next poll, so the
        // read that would only return EAGAIN is saved.
        if (static_cast<size_t>(n) < sizeof buf) break;
        continue;
      }
      if (opt.link_socket && (n == 0 || (errno != EAGAIN && errno != EINTR))) {
        drop_client();
        return false;
      }
      break;
    }
    if (opt.link_socket) return true;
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
  if (opt.baud < RS_BAUD_MIN || opt.baud > RS_BAUD_MAX) {
    *err = "baud must be in [" + std::to_string(RS_BAUD_MIN) + ", " + std::to_string(RS_BAUD_MAX) + "] (rs_link.h)";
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
  rs_stream_init(&I.rx_ahead, static_cast<rs_framing_t>(opt.framing));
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
  if (I.opt.no_link || (I.master < 0 && I.listen_fd < 0)) return 1;
  const bool lock = I.opt.mode == SimMode::kLockstep;
  // Realtime: a sleep should end when the next byte is due, not up to the default 50 us
  // of timer slack later.
  if (!lock) prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  I.t0_wall = mono_s();
  const double spin_s = std::max(0.0, I.opt.lockstep_spin_us) * 1e-6;
  int rc = 0;
  while (!stop_.load()) {
    if (I.opt.duration_s > 0 && I.now() + 1e-12 >= I.opt.duration_s) break;
    double wall = mono_s();
    // Wait for bytes (or, in realtime, the next event of the bus model or the physics).
    double timeout_s = lock ? 0.05 : 0.0;
    if (!lock) {
      timeout_s = std::max(0.0, I.next_wake_realtime() - wall);
    } else if (I.partial) {
      timeout_s = std::max(0.0, std::min(0.05, I.last_rx_wall + I.opt.lockstep_idle_ms * 1e-3 - wall));
    }
    // The link (none yet on the simulation link before a client connects: poll skips a
    // negative fd) and, on the simulation link, the listening socket.
    pollfd pf[2] = {{I.master, static_cast<short>(POLLIN | (I.tx_blocked && !I.ring ? POLLOUT : 0)), 0},
                    {I.listen_fd, POLLIN, 0}};
    const nfds_t nfd = I.listen_fd >= 0 ? 2 : 1;
    pollfd& p = pf[0];
    int pr = 0;
    bool ring_ready = false;
    if (I.ring) {
      // The shared-memory ring: spin (lockstep), then sleep on its futex up to the timeout;
      // the sockets are looked at without waiting every 10 ms (a client gone without
      // closing its ring, another one knocking). A full ring is retried every ms.
      const double lim = std::min(timeout_s, I.tx_blocked ? 0.001 : 0.01);
      const int64_t now_ns = port_simring_now_ns();
      const int64_t spin_ns = lock ? static_cast<int64_t>(std::max(0.0, I.opt.ring_spin_us) * 1e3) : 0;
      const port_simring_wait_t w = port_simring_wait(I.ring, PORT_SIMRING_TO_SIM, now_ns + spin_ns,
                                                      now_ns + static_cast<int64_t>(lim * 1e9));
      ring_ready = w != PORT_SIMRING_TIMEOUT;  // bytes, or a closed end to read
      wall = mono_s();
      if (wall >= I.next_socket_check) {
        I.next_socket_check = wall + 0.01;
        const timespec zero{0, 0};
        pr = ppoll(pf, nfd, &zero, nullptr);
      }
      if (I.tx_blocked && port_simring_readable(I.ring, PORT_SIMRING_TO_MASTER) < PORT_SIMRING_BYTES) {
        I.tx_blocked = false;
      }
    } else if (lock && spin_s > 0) {
      // Opt-in busy poll: the client's next bytes usually come within tens of us, and a
      // zero-timeout poll sees them without the sleep and wake-up a blocking ppoll costs.
      // The pty hands bytes over in a kernel worker: yielding between polls lets it run on
      // this core instead of waiting for one. What is read, and when a partial cycle is
      // closed, stays as without it.
      const timespec zero{0, 0};
      const double spin_end = wall + std::min(spin_s, timeout_s);
      do {
        pr = ppoll(pf, nfd, &zero, nullptr);
        if (pr == 0) sched_yield();
      } while (pr == 0 && !stop_.load(std::memory_order_relaxed) && mono_s() < spin_end);
      if (pr == 0) timeout_s = std::max(0.0, timeout_s - (mono_s() - wall));
    }
    if (pr == 0 && !I.ring) {
      timespec ts{static_cast<time_t>(timeout_s), static_cast<long>((timeout_s - std::floor(timeout_s)) * 1e9)};
      pr = ppoll(pf, nfd, &ts, nullptr);
    }
    if (pr < 0 && errno != EINTR) {
      rc = 1;
      break;
    }
    wall = mono_s();
    if (pr > 0 && (pf[1].revents & POLLIN)) I.accept_client();
    if ((pr > 0 && p.fd >= 0 && I.opt.link_socket) || ring_ready) {
      // Simulation link: no permanent hang-up to nap on; the end of the stream is read.
      if (pr > 0 && (p.revents & POLLOUT)) I.tx_blocked = false;
      if (!I.read_rx(wall, pr > 0 ? p.revents : 0) && lock) break;  // the client closed the link
    } else if (pr > 0 && !I.opt.link_socket) {
      if (p.revents & (POLLOUT | POLLHUP)) I.tx_blocked = false;
      if (!lock && (p.revents & POLLHUP)) I.txq.clear();  // no reader for them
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
    // Realtime: replies already on the line first (they are due), then every event up to
    // now in time order, then what those put on the line.
    I.write_tx(wall);
    I.advance_realtime(wall);
    I.write_tx(mono_s());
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
