// jaco-uart-bridge's frame side (tools/uart_bridge/uart_bridge.c) with a recording publisher:
// every good LCM frame published at once and unchanged, what cannot be published counted, the
// stop request's bytes and sequence numbers, the summary's names.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "uart_bridge.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

struct Rec {
  std::vector<std::pair<std::string, Bytes>> got;
  int fail = 0;  // refuse this many publishes first
};

int record(void *ctx, const char *channel, const uint8_t *payload, size_t n)
{
  auto *r = static_cast<Rec *>(ctx);
  if (r->fail > 0) {
    r->fail--;
    return -1;
  }
  r->got.emplace_back(channel, Bytes(payload, payload + n));
  return 0;
}

Bytes frame(telem_frame_kind kind, uint16_t seq, const std::string &ch, const Bytes &pl)
{
  Bytes out(TELEM_FRAME_MAX);
  size_t n = 0;
  EXPECT_EQ(telem_frame_encode(out.data(), out.size(), &n, kind, seq, ch.data(), ch.size(), pl.data(), pl.size()),
            TELEM_FRAME_OK);
  out.resize(n);
  return out;
}

Bytes pl(size_t n, uint8_t salt)
{
  Bytes p(n);
  for (size_t i = 0; i < n; i++) p[i] = static_cast<uint8_t>((salt + i) % 0xA0u);
  return p;
}

void feed(ub_bridge &b, const Bytes &s) { ub_bridge_feed(&b, s.data(), s.size()); }

TEST(UartBridgeFrames, PublishesEveryFrameUnchanged)
{
  Rec r;
  ub_bridge b;
  ub_bridge_init(&b, record, &r);
  const Bytes p1 = pl(664, 1), p2 = pl(0, 0), p3 = pl(TELEM_FRAME_PAYLOAD_MAX, 3);
  const std::string big(TELEM_FRAME_CHANNEL_MAX, 'Z');
  Bytes s = frame(TELEM_FRAME_LCM, 0, "JACO_FW_STATE", p1);
  const Bytes f2 = frame(TELEM_FRAME_LCM, 1, "EMPTY", p2), f3 = frame(TELEM_FRAME_LCM, 2, big, p3);
  s.insert(s.end(), f2.begin(), f2.end());
  s.insert(s.end(), f3.begin(), f3.end());
  feed(b, s);
  ASSERT_EQ(r.got.size(), 3u);
  EXPECT_EQ(r.got[0].first, "JACO_FW_STATE");
  EXPECT_EQ(r.got[0].second, p1);
  EXPECT_EQ(r.got[1].first, "EMPTY");
  EXPECT_TRUE(r.got[1].second.empty());
  EXPECT_EQ(r.got[2].first, big);
  EXPECT_EQ(r.got[2].second, p3);
  EXPECT_EQ(b.published, 3u);
  EXPECT_EQ(b.bytes_in, s.size());
}

TEST(UartBridgeFrames, FramesCoveredByABrokenLengthArePublishedWithoutWaiting)
{
  Rec r;
  ub_bridge b;
  ub_bridge_init(&b, record, &r);
  Bytes s = frame(TELEM_FRAME_LCM, 0, "LONG", pl(600, 9));
  s.resize(20);  // cut: its 600 claimed bytes cover the next three frames
  for (uint16_t i = 1; i <= 3; i++) {
    const Bytes f = frame(TELEM_FRAME_LCM, i, "F" + std::to_string(i), pl(100, static_cast<uint8_t>(i)));
    s.insert(s.end(), f.begin(), f.end());
  }
  s.resize(telem_frame_size(4, 600), 0x00);  // the line idles up to exactly the claimed length
  feed(b, s);
  ASSERT_EQ(r.got.size(), 3u) << "before the end of the stream";
  EXPECT_EQ(r.got[2].first, "F3");
  ub_bridge_finish(&b);
  EXPECT_EQ(r.got.size(), 3u);
  EXPECT_EQ(b.dec.c.crc_errors, 1u);
}

TEST(UartBridgeFrames, EndOfStreamPublishesWhatWasHeldAndCountsTheRest)
{
  Rec r;
  ub_bridge b;
  ub_bridge_init(&b, record, &r);
  Bytes s = frame(TELEM_FRAME_LCM, 0, "CUT", pl(300, 5));
  s.resize(30);
  const Bytes good = frame(TELEM_FRAME_LCM, 1, "GOOD", pl(10, 1));
  s.insert(s.end(), good.begin(), good.end());
  feed(b, s);
  EXPECT_TRUE(r.got.empty());
  ub_bridge_finish(&b);
  ASSERT_EQ(r.got.size(), 1u);
  EXPECT_EQ(r.got[0].first, "GOOD");
  EXPECT_EQ(b.held_at_end, s.size());
  EXPECT_EQ(b.dec.c.skipped_bytes, 30u);
}

TEST(UartBridgeFrames, WhatCannotBePublishedIsCounted)
{
  Rec r;
  r.fail = 2;
  ub_bridge b;
  ub_bridge_init(&b, record, &r);
  for (uint16_t i = 0; i < 4; i++) feed(b, frame(TELEM_FRAME_LCM, i, "OK", pl(8, 0)));
  feed(b, frame(TELEM_FRAME_LCM, 4, std::string("A\0B", 3), pl(8, 0)));  // would publish on "A"
  feed(b, frame(TELEM_FRAME_STOP, 5, "", {}));                            // not a kind the MCU sends
  EXPECT_EQ(b.published, 2u);
  EXPECT_EQ(b.publish_errors, 3u);
  EXPECT_EQ(b.not_lcm, 1u);
  EXPECT_EQ(b.dec.c.frames, 6u);
  EXPECT_EQ(r.got.size(), 2u);
}

TEST(UartBridgeFrames, CountOnlyWithoutAPublisher)
{
  ub_bridge b;
  ub_bridge_init(&b, nullptr, nullptr);
  feed(b, frame(TELEM_FRAME_LCM, 0, "X", pl(8, 0)));
  EXPECT_EQ(b.dec.c.frames, 1u);
  EXPECT_EQ(b.published, 0u);
  EXPECT_EQ(b.publish_errors, 0u);
}

TEST(UartBridgeFrames, StopFramesCarryTheBridgesOwnSequence)
{
  ub_bridge b;
  ub_bridge_init(&b, nullptr, nullptr);
  feed(b, frame(TELEM_FRAME_LCM, 500, "X", pl(8, 0)));  // the MCU's numbers are not the bridge's
  uint8_t out[TELEM_FRAME_HEADER + TELEM_FRAME_CRC];
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  for (uint16_t want = 0; want < 3; want++) {
    const size_t n = ub_bridge_stop_frame(&b, out, sizeof out);
    ASSERT_EQ(n, sizeof out);
    telem_frame f{};
    bool done = false;
    for (size_t i = 0; i < n; i++) done = telem_frame_push(&d, out[i], &f);
    ASSERT_TRUE(done);
    EXPECT_EQ(f.kind, TELEM_FRAME_STOP);
    EXPECT_EQ(f.seq, want);
    EXPECT_EQ(f.channel_len + f.payload_len, 0u);
  }
  EXPECT_EQ(d.c.seq_gaps, 0u);
  // No room: nothing made, the sequence number not used up.
  EXPECT_EQ(ub_bridge_stop_frame(&b, out, sizeof out - 1), 0u);
  EXPECT_EQ(b.tx_seq, 3u);
}

TEST(UartBridgeFrames, SummaryNamesEveryCounter)
{
  ub_bridge b;
  ub_bridge_init(&b, nullptr, nullptr);
  char buf[2048] = {0};
  FILE *f = fmemopen(buf, sizeof buf - 1, "w");
  ASSERT_NE(f, nullptr);
  ub_bridge_summary(&b, f, "end of stream", 1.5);
  fclose(f);
  const std::string s(buf);
  for (const char *name : {"jaco-uart-bridge summary", "frames published: 0", "CRC errors: 0", "bad headers: 0",
                           "skipped bytes: 0", "frames lost by sequence gaps: 0", "publish errors: 0",
                           "stop requests sent: 0", "ended by: end of stream", "seconds: 1.500"}) {
    EXPECT_NE(s.find(name), std::string::npos) << name << "\n" << s;
  }
}

}  // namespace
