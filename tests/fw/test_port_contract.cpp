// The port contract (jaco/port/) on Linux, driven only through the contract's
// headers: the clock is monotonic and waits for absolute deadlines, the bus
// carries raw bytes both ways over a pty pair and as the core's jc_bus seam,
// hang-ups and bad names come back as named statuses, and the stop input
// records SIGTERM/SIGINT. The pty pair is the fixture (what hostsim offers);
// a listening Unix socket stands in for hostsim's simulation link (simsock:PATH
// carries the bytes on it; for sim:PATH the fixture takes the master's
// shared-memory ring, as hostsim does, through jaco/port/posix/simring.h).
#include <gtest/gtest.h>

#include "pty_pair.hpp"

#include <fcntl.h>
#include <pty.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

extern "C" {
#include "jaco/port/bus.h"
#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"
#include "jaco/port/posix/simring.h"  // the fixture's end of the ring (hostsim's)
}

namespace {


TEST(PortContractClock, MonotonicAndWaitsForAbsoluteDeadlines)
{
  ASSERT_EQ(port_clock_init(), PORT_OK);
  int64_t prev = port_clock_now_ns();
  EXPECT_GT(prev, 0);
  for (int i = 0; i < 100000; i++) {
    int64_t t = port_clock_now_ns();
    ASSERT_GE(t, prev) << "clock went back at read " << i;
    prev = t;
  }
  const int64_t t0 = port_clock_now_ns();
  const int64_t deadline = t0 + 5000000;  // 5 ms
  EXPECT_EQ(port_clock_sleep_until_ns(deadline), PORT_OK);
  const int64_t t1 = port_clock_now_ns();
  EXPECT_GE(t1, deadline);
  EXPECT_LT(t1 - deadline, 50000000);  // woke within 50 ms of it on a loaded VM

  // A deadline in the past returns at once.
  EXPECT_EQ(port_clock_sleep_until_ns(t0), PORT_OK);
  EXPECT_LT(port_clock_now_ns() - t1, 50000000);

  // The core's clock seam reads the same time base.
  jc_clock c = port_clock_seam();
  ASSERT_NE(c.now_ns, nullptr);
  int64_t a = port_clock_now_ns();
  int64_t s = c.now_ns(c.ctx);
  int64_t b = port_clock_now_ns();
  EXPECT_LE(a, s);
  EXPECT_LE(s, b);
}

TEST(PortContractBus, RawBytesBothWaysOverAPty)
{
  Pty p;
  ASSERT_GE(p.master, 0);
  port_bus *bus = nullptr;
  char why[128] = "x";
  ASSERT_EQ(port_bus_open(&bus, p.slave_path.c_str(), 3000000u, why, sizeof why), PORT_OK) << why;
  ASSERT_NE(bus, nullptr);
  EXPECT_STREQ(why, "");
  EXPECT_FALSE(port_bus_latency_warning(bus)) << "a pty has no adapter buffering";
  char d[512];
  port_bus_describe(bus, d, sizeof d);
  EXPECT_NE(std::string(d).find("pty"), std::string::npos) << d;
  EXPECT_EQ(port_bus_flush_input(bus), PORT_OK);

  // Bytes a line discipline would eat (CR, ^C, ^S, 0x00) pass unchanged.
  const uint8_t out[] = {0x0d, 0x03, 0x13, 0x00, 0x0a, 0xff, 0x7f, 0x11};
  size_t n = 0;
  ASSERT_EQ(port_bus_write_until(bus, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_OK);
  EXPECT_EQ(n, sizeof out);
  std::vector<uint8_t> seen = p.take(sizeof out);
  ASSERT_EQ(seen.size(), sizeof out);
  EXPECT_EQ(0, memcmp(seen.data(), out, sizeof out));

  ASSERT_EQ(write(p.master, out, sizeof out), (ssize_t)sizeof out);
  uint8_t in[16];
  size_t got = 0;
  ASSERT_EQ(port_bus_read_until(bus, in, sizeof in, sizeof out, port_clock_now_ns() + 500000000, &got), PORT_OK);
  EXPECT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out));

  // Nothing there: a timeout at the deadline, counted, with nothing read.
  const int64_t deadline = port_clock_now_ns() + 3000000;
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, deadline, &got), PORT_ERR_TIMEOUT);
  EXPECT_EQ(got, 0u);
  EXPECT_GE(port_clock_now_ns(), deadline);

  port_bus_counters_t c = port_bus_counters(bus);
  EXPECT_EQ(c.bytes_tx, sizeof out);
  EXPECT_EQ(c.bytes_rx, sizeof out);
  EXPECT_EQ(c.read_timeouts, 1u);
  EXPECT_EQ(c.io_errors, 0u);
  port_bus_close(bus);
}

TEST(PortContractBus, SeamSpeaksTheCoresJcBus)
{
  Pty p;
  ASSERT_GE(p.master, 0);
  port_bus_link link{};
  link.write_timeout_ns = 100000000;
  jc_bus seam = port_bus_seam(&link);
  ASSERT_EQ(seam.ctx, &link);
  const uint8_t frame[] = {0x10, 0x20, 0x30, 0x40, 0x50};
  uint8_t in[8];

  // Before the bus is opened every call fails and is counted.
  EXPECT_LT(seam.write(seam.ctx, frame, sizeof frame), 0);
  EXPECT_LT(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns()), 0);
  EXPECT_EQ(link.write_errors, 1u);
  EXPECT_EQ(link.read_errors, 1u);
  EXPECT_EQ(link.last_error, PORT_ERR_ARG);

  ASSERT_EQ(port_bus_open(&link.bus, p.slave_path.c_str(), 2000000u, nullptr, 0), PORT_OK);
  EXPECT_EQ(seam.write(seam.ctx, frame, sizeof frame), (int32_t)sizeof frame);
  std::vector<uint8_t> seen = p.take(sizeof frame);
  ASSERT_EQ(seen.size(), sizeof frame);
  EXPECT_EQ(0, memcmp(seen.data(), frame, sizeof frame));

  // Read: 0 at the deadline when nothing came, the bytes as soon as some did.
  EXPECT_EQ(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 2000000), 0);
  ASSERT_EQ(write(p.master, frame, 3), 3);
  int32_t r = seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 500000000);
  ASSERT_GE(r, 1);
  ASSERT_LE(r, 3);
  EXPECT_EQ(in[0], frame[0]);
  EXPECT_EQ(link.write_errors, 1u);
  EXPECT_EQ(link.read_errors, 1u);

  // The simulator going away is an error of the seam, with the reason kept.
  close(p.master);
  p.master = -1;
  EXPECT_LT(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 50000000), 0);
  EXPECT_EQ(link.read_errors, 2u);
  EXPECT_EQ(link.last_error, PORT_ERR_CLOSED) << port_status_str(link.last_error);
  port_bus_close(link.bus);
}

TEST(PortContractBus, BadNamesAndArgumentsAreNamedStatuses)
{
  port_bus *bus = reinterpret_cast<port_bus *>(&bus);
  char why[128] = "";
  EXPECT_EQ(port_bus_open(&bus, "/nonexistent/ttyUSB9", 115200u, why, sizeof why), PORT_ERR_OPEN);
  EXPECT_EQ(bus, nullptr);
  EXPECT_STRNE(why, "") << "the reason is reported";
  EXPECT_EQ(port_bus_open(&bus, "/dev/null", 115200u, why, sizeof why), PORT_ERR_NOT_TTY);
  EXPECT_EQ(port_bus_open(&bus, "", 115200u, nullptr, 0), PORT_ERR_ARG);
  EXPECT_EQ(port_bus_open(nullptr, "/dev/null", 115200u, nullptr, 0), PORT_ERR_ARG);
  Pty p;
  ASSERT_GE(p.master, 0);
  EXPECT_EQ(port_bus_open(&bus, p.slave_path.c_str(), 0u, nullptr, 0), PORT_ERR_ARG);
  uint8_t b[4] = {0};
  size_t n = 7;
  EXPECT_EQ(port_bus_write_until(nullptr, b, 4, 0, &n), PORT_ERR_ARG);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(port_bus_read_until(nullptr, b, 4, 1, 0, &n), PORT_ERR_ARG);
  EXPECT_EQ(port_bus_flush_input(nullptr), PORT_ERR_ARG);
  port_bus_close(nullptr);
  EXPECT_STREQ(port_status_str(PORT_ERR_NOT_SUPPORTED), "not supported on this port");
}

TEST(PortContractBus, PoolIsFixedAndClosingFreesASlot)
{
  std::vector<Pty> ptys(16);
  std::vector<port_bus *> open;
  port_status_t st = PORT_OK;
  for (auto &p : ptys) {
    ASSERT_GE(p.master, 0);
    port_bus *b = nullptr;
    st = port_bus_open(&b, p.slave_path.c_str(), 115200u, nullptr, 0);
    if (st != PORT_OK) break;
    open.push_back(b);
  }
  EXPECT_EQ(st, PORT_ERR_BUSY) << "no allocation: the pool ends";
  ASSERT_FALSE(open.empty());
  port_bus_close(open.back());
  open.pop_back();
  port_bus *b = nullptr;
  EXPECT_EQ(port_bus_open(&b, ptys.back().slave_path.c_str(), 115200u, nullptr, 0), PORT_OK);
  open.push_back(b);
  for (port_bus *x : open) port_bus_close(x);
}

// A listening Unix socket at a fresh path, as jaco-hostsim --link sim:PATH makes.
struct SimListener {
  std::string path;
  int fd = -1;
  SimListener()
  {
    path = "/tmp/jaco-port-sim-" + std::to_string(getpid()) + "-" + std::to_string(counter()++) + ".sock";
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    memcpy(sa.sun_path, path.c_str(), path.size() + 1);
    fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd >= 0 && (bind(fd, reinterpret_cast<const sockaddr *>(&sa), sizeof sa) != 0 || listen(fd, 4) != 0)) {
      close(fd);
      fd = -1;
    }
  }
  ~SimListener()
  {
    if (fd >= 0) close(fd);
    unlink(path.c_str());
  }
  std::string name() const { return "sim:" + path; }
  std::string socket_name() const { return "simsock:" + path; }
  static int &counter()
  {
    static int c = 0;
    return c;
  }
};

// Blocking reads from fd until n bytes or 1 s.
std::vector<uint8_t> take_fd(int fd, size_t n)
{
  std::vector<uint8_t> v;
  const int64_t until = port_clock_now_ns() + 1000000000;
  while (v.size() < n && port_clock_now_ns() < until) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    uint8_t b[256];
    ssize_t r = read(fd, b, sizeof b);
    if (r <= 0) break;
    v.insert(v.end(), b, b + r);
  }
  return v;
}

TEST(PortContractBus, SimLinkCarriesRawBytesBothWaysWithoutATty)
{
  SimListener l;
  ASSERT_GE(l.fd, 0) << strerror(errno);
  signal(SIGPIPE, SIG_DFL);
  port_bus *bus = nullptr;
  char why[256] = "x";
  ASSERT_EQ(port_bus_open(&bus, l.socket_name().c_str(), 3000000u, why, sizeof why), PORT_OK) << why;
  EXPECT_STREQ(why, "");
  const int peer = accept(l.fd, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  EXPECT_FALSE(port_bus_latency_warning(bus)) << "a socket has no adapter buffering";
  char d[512];
  port_bus_describe(bus, d, sizeof d);
  EXPECT_NE(std::string(d).find("simulation link (Unix socket " + l.path + ", bytes on the socket"), std::string::npos)
      << d;
  struct sigaction sa;
  ASSERT_EQ(sigaction(SIGPIPE, nullptr, &sa), 0);
  EXPECT_EQ(sa.sa_handler, SIG_IGN) << "a write to a vanished simulator must not kill the program";

  // Stale bytes before start-up are discarded; later ones pass unchanged both ways.
  const uint8_t stale[] = {1, 2, 3};
  ASSERT_EQ(write(peer, stale, sizeof stale), (ssize_t)sizeof stale);
  usleep(20000);
  EXPECT_EQ(port_bus_flush_input(bus), PORT_OK);
  const uint8_t out[] = {0x0d, 0x03, 0x13, 0x00, 0x0a, 0xff, 0x7f, 0x11};
  size_t n = 0;
  ASSERT_EQ(port_bus_write_until(bus, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_OK);
  EXPECT_EQ(n, sizeof out);
  std::vector<uint8_t> seen = take_fd(peer, sizeof out);
  ASSERT_EQ(seen.size(), sizeof out);
  EXPECT_EQ(0, memcmp(seen.data(), out, sizeof out));
  ASSERT_EQ(write(peer, out, sizeof out), (ssize_t)sizeof out);
  uint8_t in[16];
  size_t got = 0;
  ASSERT_EQ(port_bus_read_until(bus, in, sizeof in, sizeof out, port_clock_now_ns() + 500000000, &got), PORT_OK);
  EXPECT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out)) << "the stale bytes were not flushed";

  // Nothing there: a timeout at the deadline, counted.
  const int64_t deadline = port_clock_now_ns() + 3000000;
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, deadline, &got), PORT_ERR_TIMEOUT);
  EXPECT_EQ(got, 0u);
  EXPECT_GE(port_clock_now_ns(), deadline);
  port_bus_counters_t c = port_bus_counters(bus);
  EXPECT_EQ(c.bytes_tx, sizeof out);
  EXPECT_EQ(c.bytes_rx, sizeof out);
  EXPECT_EQ(c.read_timeouts, 1u);
  EXPECT_EQ(c.io_errors, 0u);

  // The simulator going away: bytes it sent before are still read, then the
  // read and the next write say PORT_ERR_CLOSED (no SIGPIPE).
  ASSERT_EQ(write(peer, out, 2), 2);
  close(peer);
  ASSERT_EQ(port_bus_read_until(bus, in, sizeof in, 2, port_clock_now_ns() + 500000000, &got), PORT_OK);
  EXPECT_EQ(got, 2u);
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, port_clock_now_ns() + 500000000, &got), PORT_ERR_CLOSED);
  EXPECT_EQ(port_bus_write_until(bus, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_ERR_CLOSED);
  port_bus_close(bus);
}

TEST(PortContractBus, SimLinkSeamSpeaksTheCoresJcBus)
{
  SimListener l;
  ASSERT_GE(l.fd, 0);
  port_bus_link link{};
  link.write_timeout_ns = 100000000;
  jc_bus seam = port_bus_seam(&link);
  ASSERT_EQ(port_bus_open(&link.bus, l.socket_name().c_str(), 3000000u, nullptr, 0), PORT_OK);
  const int peer = accept(l.fd, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  const uint8_t frame[] = {0x10, 0x20, 0x30, 0x40, 0x50};
  uint8_t in[8];
  EXPECT_EQ(seam.write(seam.ctx, frame, sizeof frame), (int32_t)sizeof frame);
  EXPECT_EQ(take_fd(peer, sizeof frame).size(), sizeof frame);
  EXPECT_EQ(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 2000000), 0);
  ASSERT_EQ(write(peer, frame, 3), 3);
  const int32_t r = seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 500000000);
  ASSERT_GE(r, 1);
  EXPECT_EQ(in[0], frame[0]);
  close(peer);
  EXPECT_LT(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 50000000), 0);
  EXPECT_EQ(link.last_error, PORT_ERR_CLOSED) << port_status_str(link.last_error);
  port_bus_close(link.bus);
}

TEST(PortContractBus, SimLinkBadNamesAreNamedStatuses)
{
  port_bus *bus = reinterpret_cast<port_bus *>(&bus);
  char why[256] = "";
  // No path.
  EXPECT_EQ(port_bus_open(&bus, "sim:", 3000000u, why, sizeof why), PORT_ERR_ARG);
  EXPECT_EQ(bus, nullptr);
  EXPECT_NE(std::string(why).find("'sim:' needs a socket path"), std::string::npos) << why;
  EXPECT_EQ(port_bus_open(&bus, "simsock:", 3000000u, why, sizeof why), PORT_ERR_ARG);
  EXPECT_NE(std::string(why).find("'simsock:' needs a socket path (simsock:PATH"), std::string::npos) << why;
  // Nobody listens: no such socket, or a file that is not a listening socket.
  EXPECT_EQ(port_bus_open(&bus, "sim:/nonexistent/jaco-hostsim.sock", 3000000u, why, sizeof why), PORT_ERR_OPEN);
  EXPECT_NE(std::string(why).find("connect: No such file or directory (nobody listens there"), std::string::npos) << why;
  const std::string file = "/tmp/jaco-port-sim-file-" + std::to_string(getpid());
  { FILE *f = fopen(file.c_str(), "w"); ASSERT_NE(f, nullptr); fclose(f); }
  EXPECT_EQ(port_bus_open(&bus, ("sim:" + file).c_str(), 3000000u, why, sizeof why), PORT_ERR_OPEN);
  EXPECT_NE(std::string(why).find("Connection refused (nobody listens there"), std::string::npos) << why;
  EXPECT_EQ(port_bus_open(&bus, ("simsock:" + file).c_str(), 3000000u, why, sizeof why), PORT_ERR_OPEN);
  EXPECT_NE(std::string(why).find("Connection refused (nobody listens there"), std::string::npos) << why;
  unlink(file.c_str());
  // Longer than a socket address takes.
  const std::string longname = "sim:/tmp/" + std::string(110, 'x');
  EXPECT_EQ(port_bus_open(&bus, longname.c_str(), 3000000u, why, sizeof why), PORT_ERR_ARG);
  EXPECT_NE(std::string(why).find("longer than the 107"), std::string::npos) << why;
  // A rate is still required, as for a tty.
  SimListener l;
  EXPECT_EQ(port_bus_open(&bus, l.name().c_str(), 0u, nullptr, 0), PORT_ERR_ARG);
  EXPECT_EQ(bus, nullptr);
  // A listener that closes the link instead of taking the ring (hostsim with
  // another master): the open fails and says so, nothing is left open.
  std::thread refuse([&] {
    const int c = accept(l.fd, nullptr, nullptr);
    if (c >= 0) close(c);
  });
  EXPECT_EQ(port_bus_open(&bus, l.name().c_str(), 3000000u, why, sizeof why), PORT_ERR_OPEN);
  refuse.join();
  EXPECT_EQ(bus, nullptr);
  EXPECT_NE(std::string(why).find("the simulator did not take the shared-memory ring"), std::string::npos) << why;
}

// The simulator's end of the ring, as hostsim takes it: accept, the hello with
// the region (SCM_RIGHTS), map it, answer 'R'. -1 / nullptr on failure.
int accept_ring(int listen_fd, port_simring **ring)
{
  *ring = nullptr;
  const int c = accept(listen_fd, nullptr, nullptr);
  if (c < 0) return -1;
  char hello[16];
  iovec iov{hello, sizeof hello};
  alignas(cmsghdr) char ctl[CMSG_SPACE(sizeof(int))];
  msghdr m{};
  m.msg_iov = &iov;
  m.msg_iovlen = 1;
  m.msg_control = ctl;
  m.msg_controllen = sizeof ctl;
  const ssize_t n = recvmsg(c, &m, 0);
  cmsghdr *h = CMSG_FIRSTHDR(&m);
  int fd = -1;
  if (h && h->cmsg_type == SCM_RIGHTS) memcpy(&fd, CMSG_DATA(h), sizeof fd);
  if (n != 8 || memcmp(hello, PORT_SIMRING_MAGIC, 8) != 0 || fd < 0) {
    close(c);
    return -1;
  }
  *ring = port_simring_attach(fd);
  close(fd);
  const char ack = 'R';
  if (!*ring || write(c, &ack, 1) != 1) {
    close(c);
    return -1;
  }
  return c;
}

// Bytes the master wrote into the ring, up to n within 1 s.
std::vector<uint8_t> take_ring(port_simring *r, size_t n)
{
  std::vector<uint8_t> v;
  const int64_t until = port_clock_now_ns() + 1000000000;
  while (v.size() < n && port_clock_now_ns() < until) {
    uint8_t b[256];
    const size_t k = port_simring_get(r, PORT_SIMRING_TO_SIM, b, sizeof b);
    v.insert(v.end(), b, b + k);
    if (k == 0) port_simring_wait(r, PORT_SIMRING_TO_SIM, 0, port_clock_now_ns() + 10000000);
  }
  return v;
}

// sim:PATH: the bytes both ways through the shared-memory ring, unchanged, with
// the contract's timeouts and counters; nothing on the socket after the 'R';
// the simulator closing its end is PORT_ERR_CLOSED at once, for reads and
// writes, after the bytes it sent before.
TEST(PortContractBus, SimLinkRingCarriesRawBytesBothWays)
{
  SimListener l;
  ASSERT_GE(l.fd, 0) << strerror(errno);
  port_bus *bus = nullptr;
  port_simring *ring = nullptr;
  int peer = -1;
  std::thread sim([&] { peer = accept_ring(l.fd, &ring); });
  char why[256] = "x";
  ASSERT_EQ(port_bus_open(&bus, l.name().c_str(), 3000000u, why, sizeof why), PORT_OK) << why;
  sim.join();
  ASSERT_GE(peer, 0);
  ASSERT_NE(ring, nullptr);
  char d[512];
  port_bus_describe(bus, d, sizeof d);
  EXPECT_NE(std::string(d).find("simulation link (Unix socket " + l.path + ", bytes in a shared-memory ring"),
            std::string::npos) << d;
  EXPECT_FALSE(port_bus_latency_warning(bus));

  // Stale bytes are flushed; then the bytes pass unchanged both ways.
  const uint8_t stale[] = {1, 2, 3};
  EXPECT_EQ(port_simring_put(ring, PORT_SIMRING_TO_MASTER, stale, sizeof stale), sizeof stale);
  EXPECT_EQ(port_bus_flush_input(bus), PORT_OK);
  const uint8_t out[] = {0x0d, 0x03, 0x13, 0x00, 0x0a, 0xff, 0x7f, 0x11};
  size_t n = 0;
  ASSERT_EQ(port_bus_write_until(bus, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_OK);
  EXPECT_EQ(n, sizeof out);
  std::vector<uint8_t> seen = take_ring(ring, sizeof out);
  ASSERT_EQ(seen.size(), sizeof out);
  EXPECT_EQ(0, memcmp(seen.data(), out, sizeof out));
  // A reply that comes while the master sleeps on the futex (after its spin)
  // wakes it well before the deadline.
  std::thread late([&] {
    usleep(20000);
    port_simring_put(ring, PORT_SIMRING_TO_MASTER, out, sizeof out);
  });
  uint8_t in[16];
  size_t got = 0;
  const int64_t t0 = port_clock_now_ns();
  ASSERT_EQ(port_bus_read_until(bus, in, sizeof in, sizeof out, t0 + 2000000000, &got), PORT_OK);
  late.join();
  EXPECT_LT(port_clock_now_ns() - t0, 500000000) << "the writer's wake-up was lost";
  EXPECT_EQ(got, sizeof out);
  EXPECT_EQ(0, memcmp(in, out, sizeof out)) << "the stale bytes were not flushed";

  // Nothing there: a timeout at the deadline, counted; a deadline in the past
  // only collects what is there.
  const int64_t deadline = port_clock_now_ns() + 3000000;
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, deadline, &got), PORT_ERR_TIMEOUT);
  EXPECT_EQ(got, 0u);
  EXPECT_GE(port_clock_now_ns(), deadline);
  port_simring_put(ring, PORT_SIMRING_TO_MASTER, out, 3);
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, port_clock_now_ns() - 1000, &got), PORT_OK);
  EXPECT_EQ(got, 3u);
  port_bus_counters_t c = port_bus_counters(bus);
  EXPECT_EQ(c.bytes_tx, sizeof out);
  EXPECT_EQ(c.bytes_rx, sizeof out + 3u);
  EXPECT_EQ(c.read_timeouts, 1u);
  EXPECT_EQ(c.io_errors, 0u);
  pollfd p{peer, POLLIN, 0};
  EXPECT_EQ(poll(&p, 1, 0), 0) << "the master wrote to the socket after the hello";

  // The simulator closes its end: what it sent first is read, then CLOSED at
  // once (no waiting for the deadline), for the read and the next write.
  port_simring_put(ring, PORT_SIMRING_TO_MASTER, out, 2);
  port_simring_detach(ring, PORT_SIMRING_TO_MASTER);
  ASSERT_EQ(port_bus_read_until(bus, in, sizeof in, 2, port_clock_now_ns() + 500000000, &got), PORT_OK);
  EXPECT_EQ(got, 2u);
  const int64_t t1 = port_clock_now_ns();
  EXPECT_EQ(port_bus_read_until(bus, in, sizeof in, 1, t1 + 2000000000, &got), PORT_ERR_CLOSED);
  EXPECT_LT(port_clock_now_ns() - t1, 500000000);
  EXPECT_EQ(port_bus_write_until(bus, out, sizeof out, port_clock_now_ns() + 100000000, &n), PORT_ERR_CLOSED);
  port_bus_close(bus);
  // The master's close is seen on the simulator's side: its end of stream.
  uint8_t b;
  EXPECT_EQ(read(peer, &b, 1), 0);
  close(peer);
}

// sim:PATH: a simulator that dies without closing its ring (SIGKILL) is seen
// through the socket: the read that runs out of time says PORT_ERR_CLOSED (not
// a timeout), the seam passes it on as the core's bus error.
TEST(PortContractBus, SimLinkRingSimulatorThatDiesIsClosed)
{
  SimListener l;
  ASSERT_GE(l.fd, 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    port_simring *r = nullptr;
    const int c = accept_ring(l.fd, &r);
    if (c < 0) _exit(1);
    const uint8_t hi[] = {0x42, 0x43};
    port_simring_put(r, PORT_SIMRING_TO_MASTER, hi, sizeof hi);
    for (;;) pause();
  }
  port_bus_link link{};
  link.write_timeout_ns = 100000000;
  jc_bus seam = port_bus_seam(&link);
  ASSERT_EQ(port_bus_open(&link.bus, l.name().c_str(), 3000000u, nullptr, 0), PORT_OK);
  uint8_t in[8];
  const int32_t r = seam.read(seam.ctx, in, 2, port_clock_now_ns() + 1000000000);
  EXPECT_EQ(r, 2);
  EXPECT_EQ(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 2000000), 0) << "alive: a timeout";
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_LT(seam.read(seam.ctx, in, sizeof in, port_clock_now_ns() + 20000000), 0);
  EXPECT_EQ(link.last_error, PORT_ERR_CLOSED) << port_status_str(link.last_error);
  // Known gone: the next read and write say so at once, not at their deadlines.
  const int64_t t0 = port_clock_now_ns();
  EXPECT_LT(seam.read(seam.ctx, in, sizeof in, t0 + 2000000000), 0);
  EXPECT_LT(seam.write(seam.ctx, in, 2), 0);
  EXPECT_LT(port_clock_now_ns() - t0, 100000000);
  EXPECT_EQ(link.last_error, PORT_ERR_CLOSED) << port_status_str(link.last_error);
  port_bus_close(link.bus);
}

TEST(PortContractStop, SignalsAreRecordedNotFatal)
{
  ASSERT_EQ(port_stop_install(), PORT_OK);
  EXPECT_EQ(port_stop_requested(), 0);
  EXPECT_EQ(port_stop_count(), 0);
  ASSERT_EQ(std::raise(SIGTERM), 0);
  EXPECT_EQ(port_stop_requested(), SIGTERM);
  EXPECT_EQ(port_stop_count(), 1);
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_EQ(port_stop_requested(), SIGINT);
  EXPECT_EQ(port_stop_count(), 2);
}

}  // namespace
