// The port's libspnav reader (jaco/port/posix/spnav.h) against an in-process daemon
// that speaks spacenavd's client protocol as libspnav 1.0 expects it (the 4-byte
// protocol request answered, then 8 x int32 event records): events reach the
// lock-free slot, a torn sample is never handed out, the daemon going away reads as
// disconnected with zero axes and is reconnected, the recording is a session file,
// and a held input without repeats gives one warning.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>

extern "C" {
#include "fw_teleop_session.h"
#include "jaco/port/clock.h"
#include "jaco/port/posix/spnav.h"
}

namespace {

struct TempDir {
  std::string path;
  TempDir()
  {
    char t[] = "/tmp/jaco-spnav-XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() { (void)std::system(("rm -rf '" + path + "'").c_str()); }
  std::string file(const std::string &n) const { return path + "/" + n; }
};

// One connection at a time; accept() blocks until libspnav connects.
class Daemon {
 public:
  explicit Daemon(const std::string &path) : path_(path)
  {
    srv_ = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    unlink(path.c_str());
    ok_ = srv_ >= 0 && bind(srv_, (sockaddr *)&a, sizeof a) == 0 && listen(srv_, 2) == 0;
  }
  ~Daemon()
  {
    hang_up();
    if (srv_ >= 0) close(srv_);
    unlink(path_.c_str());
  }
  bool ok() const { return ok_; }
  // Accepts and answers the protocol request; false on a timeout or a bad request.
  bool accept_client(double timeout_s = 5.0)
  {
    timeval tv{(time_t)timeout_s, 0};
    setsockopt(srv_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    conn_ = accept(srv_, nullptr, nullptr);
    if (conn_ < 0) return false;
    setsockopt(conn_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    uint32_t w = 0;
    if (recv(conn_, &w, 4, MSG_WAITALL) != 4) return false;
    request = w;
    if ((w & 0xFFFFFF00u) != 0x7FAA5500u) return false;
    const uint32_t reply = 0x7FAA5501u;
    return send(conn_, &reply, 4, MSG_NOSIGNAL) == 4;
  }
  bool motion(int x, int y, int z, int rx, int ry, int rz)
  {
    const int32_t ev[8] = {0, x, y, z, rx, ry, rz, 16};
    return send(conn_, ev, sizeof ev, MSG_NOSIGNAL) == (ssize_t)sizeof ev;
  }
  bool button(bool press, int bnum)
  {
    const int32_t ev[8] = {press ? 1 : 2, bnum, 0, 0, 0, 0, 0, 0};
    return send(conn_, ev, sizeof ev, MSG_NOSIGNAL) == (ssize_t)sizeof ev;
  }
  void hang_up()
  {
    if (conn_ >= 0) close(conn_);
    conn_ = -1;
  }
  uint32_t request = 0;

 private:
  std::string path_;
  int srv_ = -1, conn_ = -1;
  bool ok_ = false;
};

// Polls the slot until pred holds (or the timeout): the last sample read.
bool wait_sample(port_spnav *s, const std::function<bool(const port_spnav_sample &)> &pred, port_spnav_sample *out,
                 double timeout_s = 3.0)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  port_spnav_sample x{};
  while (std::chrono::steady_clock::now() < end) {
    if (port_spnav_read(s, &x) && pred(x)) {
      *out = x;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  *out = x;
  return false;
}

struct Reader {
  port_spnav *s = nullptr;
  port_status_t st;
  char why[256] = "";
  Reader(const std::string &sock, const char *record = nullptr, int64_t max_age_ns = 250000000, int64_t retry_ns = 100000000)
  {
    port_clock_init();
    port_spnav_config c{sock.c_str(), record, max_age_ns, retry_ns};
    st = port_spnav_start(&s, &c, why, sizeof why);
  }
  ~Reader() { port_spnav_stop(s); }
};

TEST(PortSpnav, EventsReachTheSlot)
{
  TempDir d;
  Daemon dm(d.file("spnav.sock"));
  ASSERT_TRUE(dm.ok());
  Reader r(d.file("spnav.sock"));
  ASSERT_EQ(r.st, PORT_OK) << r.why;
  ASSERT_TRUE(dm.accept_client());
  EXPECT_EQ(dm.request, 0x7FAA5501u) << "libspnav 1.0's protocol request";
  port_spnav_sample x;
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.connected; }, &x));
  const int64_t before = port_clock_now_ns();
  ASSERT_TRUE(dm.motion(10, -20, 30, -40, 50, -60));
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.axis[5] == -60; }, &x));
  const int32_t want[6] = {10, -20, 30, -40, 50, -60};
  for (int i = 0; i < 6; i++) EXPECT_EQ(x.axis[i], want[i]) << i;
  EXPECT_GE(x.t_ns, before) << "the event's time on the port's clock";
  EXPECT_LE(x.t_ns, port_clock_now_ns());
  ASSERT_TRUE(dm.button(true, 1));
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.presses[1] == 1u; }, &x));
  EXPECT_EQ(x.buttons, 2u) << "button 1 held";
  ASSERT_TRUE(dm.button(false, 1));
  ASSERT_TRUE(dm.button(true, 1));
  ASSERT_TRUE(dm.button(false, 1));
  ASSERT_TRUE(dm.button(true, 0));
  ASSERT_TRUE(dm.button(true, 40));  // beyond the counters: ignored
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.presses[0] == 1u; }, &x));
  EXPECT_EQ(x.presses[1], 2u);
  EXPECT_EQ(x.buttons, 1u);
  EXPECT_EQ(x.axis[0], 10) << "buttons leave the axes alone";
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const port_spnav_counters c = port_spnav_counters_get(r.s);
  EXPECT_EQ(c.motion, 1u);
  EXPECT_EQ(c.press, 3u);
  EXPECT_EQ(c.release, 2u);
  EXPECT_EQ(c.ignored, 1u);
  EXPECT_EQ(c.connects, 1u);
}

// Every axis of every event carries the same value: a sample with differing axes
// would be one torn between two events.
TEST(PortSpnav, TheCycleNeverSeesATornSample)
{
  TempDir d;
  Daemon dm(d.file("spnav.sock"));
  ASSERT_TRUE(dm.ok());
  Reader r(d.file("spnav.sock"));
  ASSERT_EQ(r.st, PORT_OK) << r.why;
  ASSERT_TRUE(dm.accept_client());
  std::atomic<bool> done{false};
  std::atomic<long> reads{0}, torn{0}, changes{0};
  std::thread reader([&] {
    int32_t last = 0;
    port_spnav_sample x{};
    while (!done) {
      if (!port_spnav_read(r.s, &x)) continue;
      reads++;
      for (int i = 1; i < 6; i++)
        if (x.axis[i] != x.axis[0]) torn++;
      if (x.axis[0] != last) changes++;
      last = x.axis[0];
    }
  });
  for (int k = 1; k <= 20000; k++) ASSERT_TRUE(dm.motion(k, k, k, k, k, k));
  port_spnav_sample x;
  EXPECT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.axis[0] == 20000; }, &x, 10.0));
  done = true;
  reader.join();
  EXPECT_EQ(torn.load(), 0) << "of " << reads.load() << " reads";
  EXPECT_GT(changes.load(), 10) << "the reader ran while the events came";
  EXPECT_LT(port_spnav_read_misses(r.s), (uint64_t)reads.load());
}

TEST(PortSpnav, DaemonGoneReadsDisconnectedAndIsReconnected)
{
  TempDir d;
  Daemon dm(d.file("spnav.sock"));
  ASSERT_TRUE(dm.ok());
  Reader r(d.file("spnav.sock"));
  ASSERT_EQ(r.st, PORT_OK) << r.why;
  ASSERT_TRUE(dm.accept_client());
  ASSERT_TRUE(dm.motion(100, 0, 0, 0, 0, 0));
  port_spnav_sample x;
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.axis[0] == 100; }, &x));
  dm.hang_up();
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return !v.connected; }, &x));
  for (int i = 0; i < 6; i++) EXPECT_EQ(x.axis[i], 0) << "a gone daemon's axes read zero";
  // The reader tries again (retry 100 ms here): the daemon is there once more.
  ASSERT_TRUE(dm.accept_client());
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.connected; }, &x));
  ASSERT_TRUE(dm.motion(0, 7, 0, 0, 0, 0));
  ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.axis[1] == 7; }, &x));
  const port_spnav_counters c = port_spnav_counters_get(r.s);
  EXPECT_EQ(c.connects, 2u);
  EXPECT_EQ(c.disconnects, 1u);
}

TEST(PortSpnav, NoDaemonYetIsRetried)
{
  TempDir d;
  Reader r(d.file("later.sock"));
  ASSERT_EQ(r.st, PORT_OK) << r.why;
  port_spnav_sample x;
  ASSERT_TRUE(port_spnav_read(r.s, &x));
  EXPECT_FALSE(x.connected);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  Daemon dm(d.file("later.sock"));
  ASSERT_TRUE(dm.ok());
  ASSERT_TRUE(dm.accept_client());
  EXPECT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.connected; }, &x));
}

// The recording is a session file that the replay reads: header, then one line per
// event, t_s from the first event.
TEST(PortSpnav, RecordingIsASessionFile)
{
  TempDir d;
  Daemon dm(d.file("spnav.sock"));
  ASSERT_TRUE(dm.ok());
  const std::string rec = d.file("session.txt");
  {
    Reader r(d.file("spnav.sock"), rec.c_str());
    ASSERT_EQ(r.st, PORT_OK) << r.why;
    ASSERT_TRUE(dm.accept_client());
    ASSERT_TRUE(dm.motion(350, 0, -5, 0, 1, 2));
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
    ASSERT_TRUE(dm.button(true, 1));
    ASSERT_TRUE(dm.button(false, 1));
    port_spnav_sample x;
    ASSERT_TRUE(wait_sample(r.s, [](const port_spnav_sample &v) { return v.presses[1] == 1u && v.buttons == 0u; }, &x));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  fw_tp_session s;
  char err[512];
  ASSERT_EQ(fw_tp_session_load(rec.c_str(), &s, err, sizeof err), 0) << err;
  ASSERT_EQ(s.n, 3u);
  EXPECT_EQ(s.ev[0].kind, FW_TP_EV_MOTION);
  EXPECT_EQ(s.ev[0].t_ns, 0);
  EXPECT_EQ(s.ev[0].axis[0], 350);
  EXPECT_EQ(s.ev[0].axis[2], -5);
  EXPECT_EQ(s.ev[0].axis[5], 2);
  EXPECT_EQ(s.ev[1].kind, FW_TP_EV_PRESS);
  EXPECT_EQ(s.ev[1].bnum, 1u);
  EXPECT_GE(s.ev[1].t_ns, 100000000) << "the time between the events is kept";
  EXPECT_EQ(s.ev[2].kind, FW_TP_EV_RELEASE);
  fw_tp_session_free(&s);
}

TEST(PortSpnav, RecordIntoAMissingDirectoryFailsAtStart)
{
  TempDir d;
  const std::string rec = d.file("no/such/dir/session.txt");
  Reader r(d.file("spnav.sock"), rec.c_str());
  EXPECT_EQ(r.st, PORT_ERR_OPEN);
  EXPECT_NE(std::string(r.why).find("session.txt"), std::string::npos) << r.why;
  EXPECT_EQ(r.s, nullptr);
}

// Held without repeats: one stall once the age limit passed, not one per poll; a
// new event ends it, the next hold is another. The limit (200 ms) is ten repeat
// intervals, so a loaded host's late wake-ups cannot pass for a stall.
TEST(PortSpnav, HeldInputWithoutRepeatsIsAStall)
{
  TempDir d;
  Daemon dm(d.file("spnav.sock"));
  ASSERT_TRUE(dm.ok());
  Reader r(d.file("spnav.sock"), nullptr, 200000000);
  ASSERT_EQ(r.st, PORT_OK) << r.why;
  ASSERT_TRUE(dm.accept_client());
  ASSERT_TRUE(dm.motion(0, 0, 200, 0, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(port_spnav_counters_get(r.s).stalls, 1u);
  // Back at rest: zero axes are never stale news.
  ASSERT_TRUE(dm.motion(0, 0, 0, 0, 0, 0));
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(port_spnav_counters_get(r.s).stalls, 1u);
  // Repeats faster than the limit: no stall.
  for (int k = 0; k < 20; k++) {
    ASSERT_TRUE(dm.motion(0, 30, 0, 0, 0, 0));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(port_spnav_counters_get(r.s).stalls, 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(port_spnav_counters_get(r.s).stalls, 2u) << "the second hold without repeats";
}

}  // namespace
