// The real-time rule, proven on the running program: after start-up the cycle
// thread ("jaco-fw-cycle") neither allocates nor locks nor makes any blocking
// or stdio call other than its bus I/O (read/write/ppoll; on the simulation
// link's shared-memory ring: futex calls on the ring's own words and the
// yields of its bounded spin) and its period sleep (clock_nanosleep). An
// LD_PRELOAD probe (rt_probe_shim.c) counts every such call made on that
// thread, and tells a futex on the ring's words from any other (a lock's); the
// HIL run must show zero forbidden calls, and must show the bus calls (so the
// probe demonstrably saw the cycle thread).
#include <gtest/gtest.h>

#include <signal.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "hil_util.h"

using namespace hil;

namespace {

std::map<std::string, unsigned long> read_probe(const std::string &path)
{
  std::map<std::string, unsigned long> m;
  std::istringstream in(read_text(path));
  std::string k;
  unsigned long v;
  while (in >> k >> v) m[k] = v;
  return m;
}

enum class Link { kPty, kRing, kSocket };

void expect_clean(const std::map<std::string, unsigned long> &m, bool realtime, unsigned long min_cycles,
                  Link link = Link::kPty)
{
  ASSERT_FALSE(m.empty()) << "the probe wrote nothing";
  for (const char *k : {"malloc", "calloc", "realloc", "free", "memalign", "pthread_mutex_lock",
                        "pthread_mutex_trylock", "pthread_cond_wait", "sem_wait", "open", "close", "stdio",
                        "sleep_other", "poll_other", "socket_io", "futex_other", "syscall_other", "can_io"}) {
    ASSERT_TRUE(m.count(k)) << k;
    EXPECT_EQ(m.at(k), 0u) << k << " called on the cycle thread";
  }
  if (link == Link::kRing) {
    // The ring's bytes are copied, not read or written: the clock reads of its
    // waits show the probe saw the cycle; the socket is read only to see a
    // simulator gone, the futex only when a wait outlasts the spin.
    EXPECT_GT(m.at("clock"), min_cycles);
    EXPECT_LT(m.at("bus_write"), 10u) << "bytes went over the socket, not the ring";
    if (realtime) {
      EXPECT_GT(m.at("bus_futex"), 0u) << "realtime replies come after the spin";
    }
  } else {
    EXPECT_EQ(m.at("bus_futex"), 0u);
    EXPECT_GT(m.at("bus_write"), min_cycles);
    EXPECT_GT(m.at("bus_read"), min_cycles);
    EXPECT_GT(m.at("bus_ppoll"), 0u);
  }
  if (realtime) {
    EXPECT_GT(m.at("period_sleep"), min_cycles);
  } else {
    EXPECT_EQ(m.at("period_sleep"), 0u) << "lockstep must not sleep";
  }
}

// A 4 s lockstep sinusoid over the pty, or over the simulation link.
void lockstep_run_is_clean(Link link, const std::vector<std::string> &extra = {})
{
  TempDir d;
  Hostsim hs(d, {"--no-friction", "--no-armature"}, "lockstep", link != Link::kPty);
  ASSERT_TRUE(hs.up());
  std::string probe = d.file("probe.txt");
  std::vector<std::string> args = {"--trajectory", "sinusoid", "--duration", "4"};
  args.insert(args.end(), extra.begin(), extra.end());
  FwRun r = run_fw(d, link == Link::kSocket ? hs.socket_link() : hs.link(), args,
                   {"LD_PRELOAD=" JACO_RT_PROBE, "JACO_RT_PROBE_OUT=" + probe});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_EQ(r.err.find("simulation link") != std::string::npos, link != Link::kPty) << r.err;
  EXPECT_EQ(r.err.find("shared-memory ring") != std::string::npos, link == Link::kRing) << r.err;
  expect_clean(read_probe(probe), false, 2000, link);
}

TEST(FwRtRule, LockstepCycleMakesNoForbiddenCalls) { lockstep_run_is_clean(Link::kPty); }

// A second provider for watching ([lcm] live_url, here memq:// with its lock) is
// published to by the telemetry thread too, never by the cycle.
TEST(FwRtRule, LockstepCycleWithALiveProviderMakesNoForbiddenCalls)
{
  lockstep_run_is_clean(Link::kPty, {"--lcm-live-url", "memq://"});
}

// The same over the simulation link (--device sim:PATH): the shared-memory
// ring's copies, its bounded spin and its futex waits on the ring's words,
// nothing else.
TEST(FwRtRule, LockstepCycleOverTheSimLinkMakesNoForbiddenCalls) { lockstep_run_is_clean(Link::kRing); }

// simsock:PATH: the socket is read and written with the same read/write/ppoll
// as the pty, nothing else.
TEST(FwRtRule, LockstepCycleOverTheSimLinkSocketMakesNoForbiddenCalls) { lockstep_run_is_clean(Link::kSocket); }

// Realtime clock against hostsim in realtime: 2 s of 2 ms cycles with sleeps.
TEST(FwRtRule, RealtimeCycleMakesNoForbiddenCalls)
{
  TempDir d;
  Hostsim hs(d, {"--no-friction", "--no-armature"}, "realtime");
  ASSERT_TRUE(hs.up());
  std::string probe = d.file("probe.txt");
  // Misses tolerated longer than on an arm: the VM's scheduling is not the subject.
  FwRun r = run_fw(d, hs.link(), {"--clock", "realtime", "--trajectory", "hold", "--duration", "2",
                                  "--limits-max-consecutive-misses", "250"},
                   {"LD_PRELOAD=" JACO_RT_PROBE, "JACO_RT_PROBE_OUT=" + probe});
  hs.terminate();
  // Without SCHED_FIFO on a loaded shared VM, 70 ms wake-up delays happen and
  // can end the run in COMM_LOSS (a correct reaction); the rule is about calls,
  // and it holds in the stop sequence too.
  EXPECT_TRUE(r.rc == 0 || r.rc == 1) << r.out << r.err;
  EXPECT_NE(r.out.find("=== jaco-fw summary ==="), std::string::npos) << r.err;
  expect_clean(read_probe(probe), true, 250);
}

// Realtime over the ring: hostsim times every reply byte as on the pty and
// writes it into the ring when it is due; jaco-fw's reads outlast their spin
// and sleep on the ring's futex up to their deadlines. The rule holds.
TEST(FwRtRule, RealtimeCycleOverTheSimLinkMakesNoForbiddenCalls)
{
  TempDir d;
  Hostsim hs(d, {"--no-friction", "--no-armature"}, "realtime", true);
  ASSERT_TRUE(hs.up());
  std::string probe = d.file("probe.txt");
  FwRun r = run_fw(d, hs.link(), {"--clock", "realtime", "--trajectory", "hold", "--duration", "2",
                                  "--limits-max-consecutive-misses", "250"},
                   {"LD_PRELOAD=" JACO_RT_PROBE, "JACO_RT_PROBE_OUT=" + probe});
  hs.terminate();
  EXPECT_TRUE(r.rc == 0 || r.rc == 1) << r.out << r.err;
  EXPECT_NE(r.out.find("=== jaco-fw summary ==="), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shared-memory ring"), std::string::npos) << r.err;
  expect_clean(read_probe(probe), true, 250, Link::kRing);
}

// Teleoperation with source spnav against the fake spacenavd (tests/tools/
// fake_spacenavd.py) sending motion and button events through the whole run: libspnav
// is read on the reader thread ("jaco-fw-spnav"), and the cycle only copies its
// lock-free slot, so the cycle's calls are what they are without it. The summary
// shows the reader received the events (the probe would otherwise prove nothing).
TEST(FwRtRule, RealtimeTeleopWithTheSpnavReaderMakesNoForbiddenCalls)
{
  TempDir d;
  const std::string sock = d.file("spnav.sock");
  {
    // The fake's own event list: rest, then 3 s of 20 ms repeats with a button press.
    std::ofstream py(d.file("spnavd.py"));
    py << "import sys, time\n"
          "sys.path.insert(0, " << "'" JACO_FAKE_SPACENAVD_DIR "'" << ")\n"
          "from fake_spacenavd import FakeSpacenavd\n"
          "ev = [('sleep', 0.3)]\n"
          "for k in range(150):\n"
          "    ev.append(('motion', (k % 50, 0, -(k % 30), 0, 0, 0)))\n"
          "    if k == 40: ev.append(('press', 1))\n"
          "    if k == 45: ev.append(('release', 1))\n"
          "    ev.append(('sleep', 0.02))\n"
          "d = FakeSpacenavd(sys.argv[1], ev).start()\n"
          "open(sys.argv[2], 'w').close()\n"
          "d.thread.join()\n"
          "sys.exit(1 if d.error else 0)\n";
  }
  const std::string ready = d.file("spnavd.ready");
  pid_t fake = spawn({JACO_PYTHON, d.file("spnavd.py"), sock, ready}, d.file("spnavd.out"), d.file("spnavd.err"));
  ASSERT_GT(fake, 0);
  ASSERT_TRUE(wait_for_path(ready, 20.0)) << read_text(d.file("spnavd.err"));
  Hostsim hs(d, {}, "realtime");
  ASSERT_TRUE(hs.up());
  std::string probe = d.file("probe.txt");
  FwRun r = run_fw(d, hs.link(),
                   {"--config", JACO_HOSTSIM_INI, "--clock", "realtime", "--controller", "nullspace_dyn",
                    "--trajectory", "teleop", "--teleop-source", "spnav", "--teleop-socket", sock,
                    "--teleop-record", d.file("session.txt"), "--duration", "3",
                    "--limits-max-consecutive-misses", "250"},
                   {"LD_PRELOAD=" JACO_RT_PROBE, "JACO_RT_PROBE_OUT=" + probe});
  hs.terminate();
  kill(fake, SIGTERM);
  wait_exit(fake, 10.0);
  EXPECT_TRUE(r.rc == 0 || r.rc == 1) << r.out << r.err;
  EXPECT_NE(r.err.find("spacenavd connected"), std::string::npos) << r.err;
  std::smatch m;
  static const std::regex events(R"(teleop source +spnav: events motion (\d+), press (\d+), release (\d+), ignored \d+; connects (\d+))");
  ASSERT_TRUE(std::regex_search(r.out, m, events)) << r.out;
  EXPECT_GT(std::stol(m[1]), 100) << "the reader got the motion events";
  EXPECT_EQ(std::stol(m[2]), 1);
  EXPECT_EQ(std::stol(m[3]), 1);
  EXPECT_EQ(std::stol(m[4]), 1);
  // The recording, written by the reader thread: the session as received.
  const std::string rec = read_text(d.file("session.txt"));
  EXPECT_EQ(rec.rfind("# jaco-teleop-session 1\n", 0), 0u) << rec.substr(0, 200);
  EXPECT_NE(rec.find(" press 1\n"), std::string::npos);
  expect_clean(read_probe(probe), true, 250);
}

}  // namespace
