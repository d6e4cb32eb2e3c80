// Test client for jaco-hostsim: opens the pty symlink like a firmware would (termios raw),
// or connects to the simulation link ("sim:PATH", a Unix socket), sends messages through
// rs485_proto's framing and collects replies with a timeout.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hostsim/proto.hpp"
#include "hostsim/sim.hpp"

namespace hstest {

inline std::string model_path() { return JACO_HOSTSIM_SOURCE_MODEL; }

inline std::string tmp_path(const std::string& name) {
  return "/tmp/hostsim_test_" + std::to_string(getpid()) + "_" + name;
}

class Client {
 public:
  ~Client() {
    if (fd_ >= 0) close(fd_);
  }
  bool open(const std::string& link, rs_framing_t framing, double timeout_s = 5.0) {
    framing_ = framing;
    rs_stream_init(&rx_, framing);
    const bool sim = link.rfind("sim:", 0) == 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
      fd_ = sim ? connect_sim(link.substr(4)) : ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
      if (fd_ >= 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (fd_ < 0) return false;
    sim_ = sim;
    if (sim) return true;
    termios t;
    if (tcgetattr(fd_, &t) != 0) return false;
    cfmakeraw(&t);
    return tcsetattr(fd_, TCSANOW, &t) == 0;
  }
  /// A connected non-blocking Unix stream socket to path, or -1.
  static int connect_sim(const std::string& path) {
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    if (path.size() >= sizeof sa.sun_path) return -1;
    std::memcpy(sa.sun_path, path.c_str(), path.size() + 1);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0 ||
        fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK) != 0) {
      ::close(fd);
      return -1;
    }
    return fd;
  }
  void close_port() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool send(const rs_msg_t& m) {
    uint8_t buf[RS_FRAME_MAX];
    size_t n = 0;
    if (rs_frame_encode(framing_, &m, buf, sizeof buf, &n) != RS_OK) return false;
    return write_all(buf, n);
  }
  bool send_all(const std::vector<rs_msg_t>& v) {
    std::vector<uint8_t> bytes;
    for (const rs_msg_t& m : v) {
      uint8_t buf[RS_FRAME_MAX];
      size_t n = 0;
      if (rs_frame_encode(framing_, &m, buf, sizeof buf, &n) != RS_OK) return false;
      bytes.insert(bytes.end(), buf, buf + n);
    }
    return write_all(bytes.data(), bytes.size());
  }
  bool write_all(const uint8_t* p, size_t n) {
    size_t off = 0;
    while (off < n) {
      const ssize_t w = sim_ ? ::send(fd_, p + off, n - off, MSG_NOSIGNAL) : ::write(fd_, p + off, n - off);
      if (w > 0) off += static_cast<size_t>(w);
      else if (w < 0 && errno != EAGAIN) return false;
      else std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    return true;
  }
  /// Collects messages until at least n have arrived (all that came with the last read are
  /// returned) or the timeout passes.
  std::vector<rs_msg_t> recv(size_t n, double timeout_s = 2.0) {
    std::vector<rs_msg_t> out;
    const auto t0 = std::chrono::steady_clock::now();
    while (out.size() < n) {
      const double left = timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (left <= 0) break;
      uint8_t buf[4096];
      ssize_t r = -1;
      if (spin_us > 0) {
        // Busy poll: non-blocking reads for up to spin_us before sleeping in poll(); the
        // yield lets the kernel worker that moves pty bytes run on this core.
        const auto t_spin = std::chrono::steady_clock::now();
        do {
          r = ::read(fd_, buf, sizeof buf);
          if (r < 0 && errno == EAGAIN) sched_yield();
        } while (r < 0 && errno == EAGAIN &&
                 std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_spin).count() < spin_us);
      }
      if (r <= 0) {
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) continue;
        r = ::read(fd_, buf, sizeof buf);
      }
      if (r <= 0) continue;
      raw_bytes += static_cast<size_t>(r);
      for (ssize_t k = 0; k < r; ++k) {
        rs_msg_t m;
        if (rs_stream_push(&rx_, buf[k], &m)) out.push_back(m);
      }
    }
    return out;
  }
  /// Bytes that arrive within the window, for tests that expect silence.
  std::vector<rs_msg_t> drain(double window_s) {
    std::vector<rs_msg_t> out;
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < window_s) {
      std::vector<rs_msg_t> got = recv(1000, std::min(0.01, window_s));
      out.insert(out.end(), got.begin(), got.end());
    }
    return out;
  }
  const rs_stream_stats_t& rx_stats() const { return rx_.stats; }
  size_t raw_bytes = 0;
  double spin_us = 0;  ///< recv: busy-poll this long before blocking in poll() (0 = block at once)

 private:
  int fd_ = -1;
  bool sim_ = false;  ///< the simulation link: no SIGPIPE on a write after the sim left
  rs_framing_t framing_ = RS_FRAMING_RAW;
  rs_stream_t rx_{};
};

/// A Sim running its loop in a thread, with a pty link (or, with o.link_socket, the
/// simulation link) at a temporary path.
class SimRunner {
 public:
  explicit SimRunner(hostsim::SimOptions o) : opt_(std::move(o)) {
    if (opt_.link_path.empty()) opt_.link_path = tmp_path("link" + std::to_string(counter()++));
    if (opt_.model_path.empty()) opt_.model_path = model_path();
  }
  ~SimRunner() { stop(); }
  bool start(std::string* err) {
    if (!sim_.init(opt_, err)) return false;
    th_ = std::thread([this] { rc_ = sim_.run(); });
    return true;
  }
  void stop() {
    sim_.stop();
    if (th_.joinable()) th_.join();
  }
  hostsim::Sim& sim() { return sim_; }
  /// What a client opens: the pty symlink, or "sim:PATH".
  std::string link() const { return (opt_.link_socket ? "sim:" : "") + opt_.link_path; }
  int rc() const { return rc_; }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  hostsim::SimOptions opt_;
  hostsim::Sim sim_;
  std::thread th_;
  int rc_ = -1;
};

// --- message builders ----------------------------------------------------------------
inline rs_msg_t req(uint16_t cmd, uint8_t dst) {
  rs_msg_t m;
  rs_enc_request(&m, cmd, dst);
  return m;
}
inline rs_msg_t pos_torque(uint8_t dst, float pos_deg, float torque_Nm) {
  rs_msg_t m;
  rs_pos_torque_cmd_t c{};
  c.position_deg = pos_deg;
  c.torque_Nm = torque_Nm;
  c.extended_reply = true;
  rs_enc_pos_torque_cmd(&m, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, dst, &c, nullptr);
  return m;
}
/// 0x200 as the 2019 client sends it: current position, torque, and word 1 as given (the
/// client writes the measured torque there as an integer during start-up).
inline rs_msg_t torque_cmd_200(uint8_t dst, float pos_deg, float torque_Nm, uint32_t word1 = 0) {
  rs_msg_t m;
  rs_pos_torque_cmd_t c{};
  c.position_deg = pos_deg;
  c.torque_Nm = torque_Nm;
  c.torque_kp = 1750;
  c.control_mode = 1;
  rs_enc_pos_torque_cmd(&m, RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND, dst, &c, nullptr);
  rs_msg_set_u32(&m, 1, word1);
  return m;
}
inline rs_msg_t position_cmd(uint8_t dst, float pos_deg) {
  rs_msg_t m;
  rs_position_cmd_t c{pos_deg, true, 0};
  rs_enc_position_cmd(&m, dst, &c);
  return m;
}
inline float f32(const rs_msg_t& m, unsigned w) {
  float v = 0;
  rs_msg_get_f32(&m, w, &v);
  return v;
}
inline uint32_t u32(const rs_msg_t& m, unsigned w) {
  uint32_t v = 0;
  rs_msg_get_u32(&m, w, &v);
  return v;
}
inline std::vector<rs_msg_t> of_cmd(const std::vector<rs_msg_t>& v, uint16_t cmd, int src = -1) {
  std::vector<rs_msg_t> out;
  for (const rs_msg_t& m : v)
    if (m.cmd == cmd && (src < 0 || m.src == src)) out.push_back(m);
  return out;
}

}  // namespace hstest
