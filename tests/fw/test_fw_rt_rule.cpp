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

#include <map>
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
void lockstep_run_is_clean(Link link)
{
  TempDir d;
  Hostsim hs(d, {"--no-friction", "--no-armature"}, "lockstep", link != Link::kPty);
  ASSERT_TRUE(hs.up());
  std::string probe = d.file("probe.txt");
  FwRun r = run_fw(d, link == Link::kSocket ? hs.socket_link() : hs.link(),
                   {"--trajectory", "sinusoid", "--duration", "4"},
                   {"LD_PRELOAD=" JACO_RT_PROBE, "JACO_RT_PROBE_OUT=" + probe});
  EXPECT_EQ(hs.finish(), 0);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_EQ(r.err.find("simulation link") != std::string::npos, link != Link::kPty) << r.err;
  EXPECT_EQ(r.err.find("shared-memory ring") != std::string::npos, link == Link::kRing) << r.err;
  expect_clean(read_probe(probe), false, 2000, link);
}

TEST(FwRtRule, LockstepCycleMakesNoForbiddenCalls) { lockstep_run_is_clean(Link::kPty); }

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

}  // namespace
