// Linux port, telemetry: the SPSC ring (posix-private) keeps order and content
// under a real producer/consumer pair, never blocks the producer, counts
// drops; the contract's channel drains everything on stop.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

extern "C" {
#include "jaco/port/posix/ring.h"
#include "jaco/port/telem.h"
}

namespace {

struct Rec {
  uint64_t seq;
  double payload[7];
};

TEST(PortRing, RejectsBadGeometry)
{
  port_ring_t r;
  std::vector<Rec> buf(8);
  EXPECT_EQ(port_ring_init(&r, buf.data(), sizeof(Rec), 6), PORT_ERR_ARG);  // not a power of two
  EXPECT_EQ(port_ring_init(&r, buf.data(), sizeof(Rec), 1), PORT_ERR_ARG);
  EXPECT_EQ(port_ring_init(&r, nullptr, sizeof(Rec), 8), PORT_ERR_ARG);
  EXPECT_EQ(port_ring_init(&r, buf.data(), 0, 8), PORT_ERR_ARG);
  EXPECT_EQ(port_ring_init(&r, buf.data(), sizeof(Rec), 8), PORT_OK);
}

TEST(PortRing, FullRingDropsAndCounts)
{
  port_ring_t r;
  std::vector<Rec> buf(4);
  ASSERT_EQ(port_ring_init(&r, buf.data(), sizeof(Rec), 4), PORT_OK);
  Rec x{};
  for (uint64_t i = 0; i < 4; i++) {
    x.seq = i;
    EXPECT_TRUE(port_ring_push(&r, &x));
  }
  x.seq = 99;
  EXPECT_FALSE(port_ring_push(&r, &x));
  EXPECT_FALSE(port_ring_push(&r, &x));
  EXPECT_EQ(port_ring_dropped(&r), 2u);
  Rec y{};
  for (uint64_t i = 0; i < 4; i++) {
    ASSERT_TRUE(port_ring_pop(&r, &y));
    EXPECT_EQ(y.seq, i);
  }
  EXPECT_FALSE(port_ring_pop(&r, &y));
}

TEST(PortRing, TwoThreadsKeepOrderAndContent)
{
  port_ring_t r;
  std::vector<Rec> buf(64);
  ASSERT_EQ(port_ring_init(&r, buf.data(), sizeof(Rec), 64), PORT_OK);
  constexpr uint64_t kN = 200000;
  std::atomic<bool> done{false};
  uint64_t expected = 0;
  bool ok = true;
  std::thread consumer([&] {
    Rec y{};
    for (;;) {
      if (port_ring_pop(&r, &y)) {
        // Drops leave gaps, never reorder or tear a record.
        if (y.seq < expected) ok = false;
        for (double v : y.payload)
          if (v != (double)y.seq) ok = false;
        expected = y.seq + 1;
      } else if (done.load()) {
        if (!port_ring_pop(&r, &y)) break;
        expected = y.seq + 1;
      }
    }
  });
  uint64_t pushed = 0;
  for (uint64_t i = 0; i < kN; i++) {
    Rec x{};
    x.seq = i;
    for (double &v : x.payload) v = (double)i;
    if (port_ring_push(&r, &x)) pushed++;
  }
  done = true;
  consumer.join();
  EXPECT_TRUE(ok);
  EXPECT_EQ(pushed + port_ring_dropped(&r), kN);
}

struct Sink {
  std::vector<uint64_t> seen;
  static int fn(void *ctx, const void *rec)
  {
    static_cast<Sink *>(ctx)->seen.push_back(static_cast<const Rec *>(rec)->seq);
    return 0;
  }
};

TEST(PortTelem, PublisherDrainsEverythingOnStop)
{
  std::vector<Rec> buf(1024);
  Sink sink;
  Rec scratch{};
  port_telem_config_t cfg = {buf.data(), sizeof(Rec), 1024, Sink::fn, &sink, &scratch, 2000000};
  port_telem *t = nullptr;
  ASSERT_EQ(port_telem_start(&t, &cfg), PORT_OK);
  ASSERT_NE(t, nullptr);
  for (uint64_t i = 0; i < 1000; i++) {
    Rec x{};
    x.seq = i;
    ASSERT_TRUE(port_telem_push(t, &x));
  }
  port_telem_stop(t);
  ASSERT_EQ(sink.seen.size(), 1000u);
  for (uint64_t i = 0; i < 1000; i++) EXPECT_EQ(sink.seen[i], i);
  EXPECT_EQ(port_telem_published(t), 1000u);
  EXPECT_EQ(port_telem_publish_failures(t), 0u);
  EXPECT_EQ(port_telem_dropped(t), 0u);
  cfg.sink = nullptr;
  EXPECT_EQ(port_telem_start(&t, &cfg), PORT_ERR_ARG);
  EXPECT_EQ(t, nullptr);
  cfg.sink = Sink::fn;
  cfg.capacity = 1000;  // not a power of two
  EXPECT_EQ(port_telem_start(&t, &cfg), PORT_ERR_ARG);
  EXPECT_EQ(t, nullptr);
}

}  // namespace
