// bench_reply_timing: when do jaco-hostsim's realtime replies reach a client (not a test).
//
// The client of the latest public real-arm client's kind: each cycle it writes 6 x 0x01
// (joints 0x10..0x15) back to back in one write() and
//   phase "arrival": waits in poll() and timestamps each complete reply (delay from the
//                    moment before write(); the sixth reply's delay is the cycle's);
//   phase "fixed read": sleeps until READ_AT_US after the write, reads once without
//                    blocking, and counts the cycles in which all six replies were there.
// Cycles start on a fixed period (absolute sleeps); a cycle waits up to 20 ms for all six
// replies before the next (a cycle without them counts as infinitely late), so cycles never
// overlap. Printed: per-reply p50/p99, the sixth reply's p50/p99/p99.9/max against the
// wire-time bound, the fixed-read share, and how late the client's own sleeps woke.
// First, the floor a pty sets here: one-way latency of 20 bytes from a write() to a reader
// blocked in poll(), both directions, and how late a 500 us absolute sleep wakes.
//
// Usage: bench_reply_timing --link PATH [--cycles N (2000)] [--period-us US (2000)]
//          [--read-at-us US (1250)] [--baud N (3000000)] [--latency-us US (100)]
//          [--duplex half|full (half; only for the printed bound)]
#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <pty.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <thread>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "hostsim/proto.hpp"

namespace {

constexpr int kN = 6;

int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void sleep_until_ns(int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000LL), static_cast<long>(t % 1000000000LL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// One-way pty latency: a thread blocked in poll() on `to` timestamps the 20 bytes written
// on `from`; returns the delays in us.
std::vector<double> pty_one_way(int from, int to, int n) {
  std::vector<double> d;
  std::vector<int64_t> sent(static_cast<size_t>(n));
  std::thread rd([&] {
    uint8_t buf[256];
    size_t got = 0;
    for (int k = 0; k < n;) {
      pollfd p{to, POLLIN, 0};
      if (poll(&p, 1, 1000) <= 0) break;
      const ssize_t r = ::read(to, buf, sizeof buf);
      const int64_t t = now_ns();
      if (r <= 0) continue;
      got += static_cast<size_t>(r);
      for (; k < n && got >= static_cast<size_t>(k + 1) * RS_MSG_SIZE; ++k)
        d.push_back(1e-3 * static_cast<double>(t - sent[static_cast<size_t>(k)]));
    }
  });
  uint8_t msg[RS_MSG_SIZE] = {0};
  int64_t slot = now_ns() + 2000000;
  for (int k = 0; k < n; ++k, slot += 1000000) {
    sleep_until_ns(slot);
    sent[static_cast<size_t>(k)] = now_ns();
    if (::write(from, msg, sizeof msg) != static_cast<ssize_t>(sizeof msg)) break;
  }
  rd.join();
  return d;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

struct Link {
  int fd = -1;
  rs_stream_t rx{};
  // Reads what is there; each complete message is appended with its completion time.
  void read_some(std::vector<std::pair<rs_msg_t, int64_t>>* out) {
    uint8_t buf[4096];
    while (true) {
      const ssize_t r = ::read(fd, buf, sizeof buf);
      if (r <= 0) return;
      const int64_t t = now_ns();
      for (ssize_t k = 0; k < r; ++k) {
        rs_msg_t m;
        if (rs_stream_push(&rx, buf[k], &m)) out->push_back({m, t});
      }
    }
  }
  // Waits in poll() until n messages are in, or the deadline.
  void wait_for(size_t n, int64_t deadline_ns, std::vector<std::pair<rs_msg_t, int64_t>>* out) {
    while (out->size() < n) {
      const int64_t left = deadline_ns - now_ns();
      if (left <= 0) return;
      pollfd p{fd, POLLIN, 0};
      timespec ts{static_cast<time_t>(left / 1000000000LL), static_cast<long>(left % 1000000000LL)};
      if (ppoll(&p, 1, &ts, nullptr) > 0) read_some(out);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string link;
  int cycles = 2000;
  double period_us = 2000, read_at_us = 1250, baud = 3e6, latency_us = 100;
  bool full = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (!v) {
      std::fprintf(stderr, "bench_reply_timing: %s needs a value\n", a.c_str());
      return 2;
    }
    ++i;
    if (a == "--link") link = v;
    else if (a == "--cycles") cycles = std::atoi(v);
    else if (a == "--period-us") period_us = std::atof(v);
    else if (a == "--read-at-us") read_at_us = std::atof(v);
    else if (a == "--baud") baud = std::atof(v);
    else if (a == "--latency-us") latency_us = std::atof(v);
    else if (a == "--duplex") full = std::strcmp(v, "full") == 0;
    else {
      std::fprintf(stderr, "bench_reply_timing: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (link.empty() || cycles < 10 || !(period_us > read_at_us) || !(baud > 0)) {
    std::fprintf(stderr, "usage: bench_reply_timing --link PATH [--cycles N>=10] [--period-us US] [--read-at-us US]"
                         " [--baud N] [--latency-us US] [--duplex half|full]\n");
    return 2;
  }
  // The client's sleeps should end when asked, not up to the default 50 us slack later.
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  std::vector<double> m2s, s2m, late500;
  {
    int pm = -1, ps = -1;
    if (openpty(&pm, &ps, nullptr, nullptr, nullptr) == 0) {
      termios r;
      tcgetattr(ps, &r);
      cfmakeraw(&r);
      tcsetattr(ps, TCSANOW, &r);
      m2s = pty_one_way(pm, ps, 500);
      s2m = pty_one_way(ps, pm, 500);
      close(pm);
      close(ps);
    }
    for (int k = 0; k < 500; ++k) {
      const int64_t target = now_ns() + 500000;
      sleep_until_ns(target);
      late500.push_back(1e-3 * static_cast<double>(now_ns() - target));
    }
  }
  Link L;
  for (int k = 0; k < 200 && L.fd < 0; ++k) {
    L.fd = ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (L.fd < 0) usleep(10000);
  }
  if (L.fd < 0) {
    std::fprintf(stderr, "bench_reply_timing: cannot open %s: %s\n", link.c_str(), std::strerror(errno));
    return 1;
  }
  termios t;
  tcgetattr(L.fd, &t);
  cfmakeraw(&t);
  tcsetattr(L.fd, TCSANOW, &t);
  rs_stream_init(&L.rx, RS_FRAMING_RAW);

  uint8_t out[kN * RS_MSG_SIZE];
  for (int j = 0; j < kN; ++j) {
    rs_msg_t m;
    rs_enc_request(&m, RS_CMD_GET_ACTUALPOSITION, static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + j));
    size_t n = 0;
    rs_frame_encode(RS_FRAMING_RAW, &m, out + j * RS_MSG_SIZE, RS_MSG_SIZE, &n);
  }
  const double byte_us = 10.0 / baud * 1e6;
  const double bound_half_us = 2.0 * kN * RS_MSG_SIZE * byte_us + latency_us;
  // Full duplex: reply k is ready one latency after command k's last byte; the first starts
  // then and each later one when it is ready or the line is free, which on a bus as fast in
  // both directions is the same moment: the sixth ends one message after the sixth command
  // plus the latency.
  const double bound_full_us = (kN + 1) * RS_MSG_SIZE * byte_us + latency_us;
  const double bound_us = full ? bound_full_us : bound_half_us;
  const int64_t period_ns = static_cast<int64_t>(period_us * 1e3);

  std::vector<std::vector<double>> delay(kN);
  std::vector<double> sixth, wake_late;
  int missing = 0, out_of_order = 0, fixed_ok = 0, fixed_ok_on_time = 0, fixed_on_time = 0, fixed_cycles = 0;
  std::vector<std::pair<rs_msg_t, int64_t>> got;
  const int64_t wait_ns = 20000000;
  int64_t slot = now_ns() + 20 * period_ns;
  for (int phase = 0; phase < 2; ++phase) {
    for (int c = -20; c < cycles; ++c) {  // 20 warm-up cycles per phase, not counted
      sleep_until_ns(slot);
      got.clear();
      const int64_t t0 = now_ns();
      if (::write(L.fd, out, sizeof out) != static_cast<ssize_t>(sizeof out)) {
        std::fprintf(stderr, "bench_reply_timing: short write\n");
        return 1;
      }
      if (phase == 1) {
        const int64_t target = t0 + static_cast<int64_t>(read_at_us * 1e3);
        sleep_until_ns(target);
        const int64_t woke = now_ns();
        L.read_some(&got);
        if (c >= 0) {
          const bool on_time = woke - target < 100000;
          ++fixed_cycles;
          wake_late.push_back(1e-3 * static_cast<double>(woke - target));
          fixed_on_time += on_time;
          if (got.size() >= static_cast<size_t>(kN)) {
            ++fixed_ok;
            fixed_ok_on_time += on_time;
          }
        }
      }
      L.wait_for(kN, t0 + wait_ns, &got);
      if (c >= 0 && phase == 0) {
        for (size_t k = 0; k < static_cast<size_t>(kN); ++k) {
          const bool in = k < got.size();
          delay[k].push_back(in ? 1e-3 * static_cast<double>(got[k].second - t0) : HUGE_VAL);
          if (in && got[k].first.src != RS_ADDR_JOINT_FIRST + k) ++out_of_order;
        }
        sixth.push_back(delay[kN - 1].back());
        if (got.size() < static_cast<size_t>(kN)) ++missing;
      }
      if (got.size() != static_cast<size_t>(kN)) {  // lost or extra bytes: resynchronise
        rs_stream_init(&L.rx, RS_FRAMING_RAW);
        got.clear();
        L.wait_for(1000, now_ns() + wait_ns, &got);
        rs_stream_init(&L.rx, RS_FRAMING_RAW);
      }
      slot += period_ns;
      if (now_ns() > slot - period_ns / 4) slot = now_ns() + period_ns;  // fell behind
    }
  }
  std::printf("reply timing: %d cycles per phase every %.0f us, 6 x 0x01 (%d bytes) out, %.0f baud, latency %.0f us\n",
              cycles, period_us, kN * RS_MSG_SIZE, baud, latency_us);
  std::printf("  reply   p50 us   p99 us\n");
  for (int k = 0; k < kN; ++k)
    std::printf("  %d     %7.1f  %7.1f\n", k + 1, pct(delay[static_cast<size_t>(k)], 50), pct(delay[static_cast<size_t>(k)], 99));
  std::printf("  sixth reply: p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us over %zu cycles\n", pct(sixth, 50),
              pct(sixth, 99), pct(sixth, 99.9), pct(sixth, 100), sixth.size());
  std::printf("  wire-time bound (%s duplex) %.1f us: p50 %+.1f us over it (half-duplex formula %.1f us:"
              " 2 x %d bytes x 10 bit / baud + latency)\n",
              full ? "full" : "half", bound_us, pct(sixth, 50) - bound_us, bound_half_us, kN * RS_MSG_SIZE);
  std::printf("  cycles with a reply missing after 20 ms: %d; replies out of address order: %d\n", missing,
              out_of_order);
  std::printf("  fixed read at %.0f us: all six there in %d / %d cycles = %.1f %%; the client woke p50 %.1f us,"
              " p99 %.1f us late; in the %d cycles it woke < 100 us late: %.1f %%\n",
              read_at_us, fixed_ok, fixed_cycles, 100.0 * fixed_ok / std::max(1, fixed_cycles), pct(wake_late, 50),
              pct(wake_late, 99), fixed_on_time, 100.0 * fixed_ok_on_time / std::max(1, fixed_on_time));
  std::printf("  pty floor here: 20 bytes write() -> reader in poll(): master->slave p50 %.1f us p99 %.1f us,"
              " slave->master p50 %.1f us p99 %.1f us; a 500 us sleep wakes p50 %.1f us p99 %.1f us late\n",
              pct(m2s, 50), pct(m2s, 99), pct(s2m, 50), pct(s2m, 99), pct(late500, 50), pct(late500, 99));
  close(L.fd);
  return 0;
}
