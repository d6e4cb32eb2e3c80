// Realtime reply timing of jaco-hostsim over the pty (docs/hostsim.md "Reply timing"):
// the order of events on the modelled bus in half and full duplex, never how fast they come
// (a loaded machine delays everything; the timing figures are bench/hostsim's job). The only
// time bounds asserted are ones the model guarantees under any load: a reply never comes
// before its command was written plus the configured latency. Lockstep stays logical.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>

#include "client.hpp"

using namespace hstest;
using Clock = std::chrono::steady_clock;

namespace {

constexpr uint8_t kJ0 = RS_ADDR_JOINT_FIRST;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Arrival {
  uint8_t src;
  double t_s;  // when the read that completed it returned, from the first write
};

// Sends the six 0x01 one write each, `gap_s` apart (0: all in one write), in the given
// address order; collects the six replies with their arrival times. write_t_s[k] is taken
// just before write k, so the simulator cannot have seen command k earlier.
struct SlowRound {
  std::vector<double> write_t_s;
  std::vector<Arrival> got;
  size_t replies_before_last_write = 0;
};

SlowRound slow_round(Client& c, const std::vector<uint8_t>& addrs, double gap_s) {
  SlowRound r;
  const Clock::time_point t0 = Clock::now();
  auto collect = [&](double window_s) {
    for (const rs_msg_t& m : c.recv(1, window_s)) r.got.push_back(Arrival{m.src, since(t0)});
  };
  if (gap_s <= 0) {
    std::vector<rs_msg_t> v;
    for (uint8_t a : addrs) v.push_back(req(RS_CMD_GET_ACTUALPOSITION, a));
    r.write_t_s.assign(addrs.size(), since(t0));
    EXPECT_TRUE(c.send_all(v));
  } else {
    for (size_t k = 0; k < addrs.size(); ++k) {
      const Clock::time_point due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(gap_s * k));
      while (Clock::now() < due) collect(std::chrono::duration<double>(due - Clock::now()).count());
      r.write_t_s.push_back(since(t0));
      EXPECT_TRUE(c.send(req(RS_CMD_GET_ACTUALPOSITION, addrs[k])));
    }
  }
  r.replies_before_last_write = r.got.size();
  while (r.got.size() < addrs.size() && since(t0) < r.write_t_s.back() + 3.0) collect(0.05);
  return r;
}

hostsim::SimOptions realtime(hostsim::Duplex d, double latency_us, uint32_t baud = 3000000) {
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kRealtime;
  o.duplex = d;
  o.baud = baud;
  o.reply_latency_us.fill(latency_us);
  return o;
}

const std::vector<uint8_t> kUp = {kJ0, kJ0 + 1, kJ0 + 2, kJ0 + 3, kJ0 + 4, kJ0 + 5};
const std::vector<uint8_t> kDown = {kJ0 + 5, kJ0 + 4, kJ0 + 3, kJ0 + 2, kJ0 + 1, kJ0};

std::vector<uint8_t> sources(const SlowRound& r) {
  std::vector<uint8_t> s;
  for (const Arrival& a : r.got) s.push_back(a.src);
  return s;
}

}  // namespace

// Half duplex: a master that keeps talking (gaps of 2 ms, well inside the 100 ms turnaround)
// hears nothing until its last byte plus one turnaround, then all six in address order,
// whatever order it asked in.
TEST(TimingHalfDuplex, RepliesFollowTheMastersLastByteInAddressOrder) {
  SimRunner run(realtime(hostsim::Duplex::kHalf, 100000));
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  SlowRound r;
  bool conclusive = false;
  for (int attempt = 0; attempt < 3 && !conclusive; ++attempt) {
    r = slow_round(c, kDown, 0.002);
    // A client descheduled for a whole turnaround between two writes has stopped talking
    // as far as the bus is concerned: such a round says nothing, try again.
    conclusive = true;
    for (size_t k = 1; k < r.write_t_s.size(); ++k)
      if (r.write_t_s[k] - r.write_t_s[k - 1] > 0.030) conclusive = false;
  }
  ASSERT_TRUE(conclusive) << "the client never managed six writes within the turnaround";
  ASSERT_EQ(r.got.size(), 6u);
  EXPECT_EQ(r.replies_before_last_write, 0u) << "a reply came while the master was still sending";
  EXPECT_EQ(sources(r), kUp) << "half duplex answers in address order";
  // No reply before the last command was written plus the turnaround (a bound that holds
  // under any load: the simulator can only be later).
  EXPECT_GE(r.got.front().t_s, r.write_t_s.back() + 0.100);
  EXPECT_LT(r.got.back().t_s, r.write_t_s.back() + 2.0);
}

// Half duplex with a single write: the same, after the wire time of 120 bytes at 9600 baud
// (125 ms) plus the turnaround, plus the first reply's own 20 bytes. The turnaround (0.5 ms)
// is shorter than a byte (1.04 ms): a reply must still not slip in between two bytes of the
// master's.
TEST(TimingHalfDuplex, OneBurstIsAnsweredAfterItsWireTime) {
  SimRunner run(realtime(hostsim::Duplex::kHalf, 500, 9600));
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const SlowRound r = slow_round(c, kDown, 0);
  ASSERT_EQ(r.got.size(), 6u);
  EXPECT_EQ(sources(r), kUp);
  const double byte_s = 10.0 / 9600;
  EXPECT_GE(r.got.front().t_s, 120 * byte_s + 0.0005 + 20 * byte_s);
  EXPECT_GE(r.got.back().t_s, 240 * byte_s + 0.0005) << "six replies back to back after the turnaround";
  EXPECT_EQ(run.sim().stats().bus_collisions, 0u);
}

// A command with three replies (0x14): they follow each other on the line, one message
// time each, not all at once.
TEST(TimingHalfDuplex, ABurstOfRepliesIsPacedMessageByMessage) {
  SimRunner run(realtime(hostsim::Duplex::kHalf, 1000, 9600));
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(c.send(pos_torque(kJ0 + 2, 0.0f, 0.0f)));
  std::vector<double> t;
  while (t.size() < 3 && since(t0) < 3.0)
    for (const rs_msg_t& m : c.recv(1, 0.05)) {
      EXPECT_EQ(m.src, kJ0 + 2);
      t.push_back(since(t0));
    }
  ASSERT_EQ(t.size(), 3u);
  const double byte_s = 10.0 / 9600;
  EXPECT_GE(t[0], 40 * byte_s + 0.001);
  EXPECT_GE(t[2], 80 * byte_s + 0.001) << "the three replies share one line";
}

// Full duplex: each actuator answers one latency after its own command, so a client that
// writes slowly (50 ms apart, latency 1 ms) hears the first reply long before its sixth
// message; replies keep command order.
TEST(TimingFullDuplex, EachReplyFollowsItsOwnCommand) {
  SimRunner run(realtime(hostsim::Duplex::kFull, 1000));
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const SlowRound r = slow_round(c, kDown, 0.050);
  ASSERT_EQ(r.got.size(), 6u);
  EXPECT_EQ(sources(r), kDown) << "full duplex answers in command order";
  EXPECT_GE(r.replies_before_last_write, 1u) << "the first reply should overlap the master's later messages";
  for (size_t k = 0; k < 6; ++k)
    EXPECT_GE(r.got[k].t_s, r.write_t_s[k] + 0.001) << "reply " << k << " before its command plus latency";
}

// Full duplex, one burst in reverse address order at 9600 baud (a message is 20.8 ms on
// the wire): still command order (contrast with the half-duplex test above), the return
// line carries one reply at a time, and the first reply is in while the master's burst is
// still on the wire (46.7 ms against 125 ms: a margin no scheduler hiccup of a loaded
// machine should eat). The latency (5 ms) is longer than a byte time, so only full duplex
// can answer before the master's last byte.
TEST(TimingFullDuplex, OneBurstKeepsCommandOrder) {
  SimRunner run(realtime(hostsim::Duplex::kFull, 5000, 9600));
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const SlowRound r = slow_round(c, kDown, 0);
  ASSERT_EQ(r.got.size(), 6u);
  EXPECT_EQ(sources(r), kDown);
  const double byte_s = 10.0 / 9600;
  EXPECT_GE(r.got.front().t_s, 20 * byte_s + 0.005 + 20 * byte_s) << "first command, latency, first reply";
  EXPECT_LT(r.got.front().t_s, 120 * byte_s) << "the first reply waited for the master's last byte";
  EXPECT_GE(r.got.back().t_s, 140 * byte_s + 0.005) << "the sixth command's end, latency and its reply";
}

// The duplex mode is realtime timing only: lockstep gives the same bytes in both.
TEST(TimingLockstep, DuplexDoesNotChangeLockstepBytes) {
  std::vector<std::vector<uint8_t>> out;
  for (hostsim::Duplex d : {hostsim::Duplex::kHalf, hostsim::Duplex::kFull}) {
    hostsim::SimOptions o;
    o.no_link = true;
    o.mode = hostsim::SimMode::kLockstep;
    o.duplex = d;
    o.model_path = model_path();
    hostsim::Sim sim;
    std::string err;
    ASSERT_TRUE(sim.init(o, &err)) << err;
    std::vector<uint8_t> all;
    for (int cyc = 0; cyc < 50; ++cyc) {
      std::vector<uint8_t> bytes;
      for (uint8_t a : kDown) {
        const rs_msg_t m = pos_torque(a, 0.0f, 0.0f);
        uint8_t b[RS_FRAME_MAX];
        size_t n = 0;
        rs_frame_encode(RS_FRAMING_RAW, &m, b, sizeof b, &n);
        bytes.insert(bytes.end(), b, b + n);
      }
      sim.feed_rx(bytes.data(), bytes.size());
      const std::vector<uint8_t> tx = sim.take_tx();
      all.insert(all.end(), tx.begin(), tx.end());
    }
    EXPECT_EQ(all.size(), 50u * 18u * RS_MSG_SIZE);
    out.push_back(all);
  }
  EXPECT_TRUE(out[0] == out[1]);
}

TEST(TimingCli, DuplexOptionIsListedAndChecked) {
  const std::string exe = JACO_HOSTSIM_EXE;
  FILE* p = popen((exe + " --help").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string help;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) help += buf;
  EXPECT_EQ(pclose(p), 0);
  EXPECT_NE(help.find("--duplex half|full"), std::string::npos);
  const int st = std::system((exe + " --link " + tmp_path("dx") + " --duplex simplex 2>/dev/null").c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 2);
}
