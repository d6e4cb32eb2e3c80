// The telemetry frame (jaco/port/telem_frame.h): CRC against zlib's value, the
// byte layout against bytes made by zlib (python3 -c "zlib.crc32(...)"), encode
// and decode round trips at the maxima, and the decoder's recovery from
// corrupted, truncated, nested and garbage-separated frames, with its counters.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "jaco/port/telem_frame.h"
}

namespace {

using Bytes = std::vector<uint8_t>;

Bytes encode(telem_frame_kind kind, uint16_t seq, const std::string &channel, const Bytes &payload)
{
  Bytes out(TELEM_FRAME_MAX);
  size_t n = 0;
  EXPECT_EQ(telem_frame_encode(out.data(), out.size(), &n, kind, seq, channel.data(), channel.size(),
                               payload.data(), payload.size()),
            TELEM_FRAME_OK);
  out.resize(n);
  return out;
}

Bytes lcm_frame(uint16_t seq, const std::string &channel, size_t payload_len, uint8_t first = 0)
{
  Bytes p(payload_len);
  for (size_t i = 0; i < payload_len; i++) {
    // Never 0xA5: a payload byte must not look like a sync in the tests that
    // count skipped bytes exactly.
    p[i] = static_cast<uint8_t>((first + i) % 0xA0u);
  }
  return encode(TELEM_FRAME_LCM, seq, channel, p);
}

struct Got {
  telem_frame_kind kind;
  uint16_t seq;
  std::string channel;
  Bytes payload;
};

Got copy(const telem_frame &f)
{
  return Got{f.kind, f.seq, std::string(f.channel, f.channel_len), Bytes(f.payload, f.payload + f.payload_len)};
}

// Feeds every byte, taking every frame as the bridge does (push, then next
// until false), and flushes at the end when asked.
std::vector<Got> feed(telem_frame_decoder &d, const Bytes &stream, bool flush = true)
{
  std::vector<Got> got;
  telem_frame f;
  for (uint8_t b : stream) {
    if (telem_frame_push(&d, b, &f)) {
      got.push_back(copy(f));
      while (telem_frame_next(&d, &f)) {
        got.push_back(copy(f));
      }
    }
  }
  while (flush && telem_frame_flush(&d, &f)) {
    got.push_back(copy(f));
  }
  return got;
}

Bytes cat(std::initializer_list<Bytes> parts)
{
  Bytes out;
  for (const Bytes &p : parts) {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

Bytes payload_of(const Bytes &frame)
{
  const size_t ch = frame[3];
  const size_t pl = static_cast<size_t>(frame[4] | (frame[5] << 8));
  return Bytes(frame.begin() + static_cast<long>(TELEM_FRAME_HEADER + ch),
               frame.begin() + static_cast<long>(TELEM_FRAME_HEADER + ch + pl));
}

TEST(TelemFrame, Crc32IsZlibs)
{
  const char *s = "123456789";
  const auto *p = reinterpret_cast<const uint8_t *>(s);
  EXPECT_EQ(telem_frame_crc32(0u, p, 9), 0xCBF43926u);
  // Continuing from a partial CRC gives the CRC of the whole.
  EXPECT_EQ(telem_frame_crc32(telem_frame_crc32(0u, p, 4), p + 4, 5), 0xCBF43926u);
  EXPECT_EQ(telem_frame_crc32(0u, p, 0), 0u);
}

TEST(TelemFrame, LayoutMatchesBytesMadeWithZlib)
{
  // python3: body = bytes([1, 2]) + struct.pack('<HH', 3, 0x1234) + b'AB' + bytes([1, 2, 3]);
  //          b'\xa5\xc3' + body + struct.pack('<I', zlib.crc32(body))
  const Bytes want = {0xA5, 0xC3, 0x01, 0x02, 0x03, 0x00, 0x34, 0x12, 0x41,
                      0x42, 0x01, 0x02, 0x03, 0x45, 0x18, 0x30, 0x7B};
  EXPECT_EQ(encode(TELEM_FRAME_LCM, 0x1234, "AB", Bytes{1, 2, 3}), want);
  EXPECT_EQ(telem_frame_size(2, 3), want.size());
}

TEST(TelemFrame, RoundTripOneByteAtATime)
{
  const Bytes frame = lcm_frame(7, "JACO_FW_STATE", 664);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  telem_frame f;
  for (size_t i = 0; i + 1 < frame.size(); i++) {
    ASSERT_FALSE(telem_frame_push(&d, frame[i], &f)) << "frame out before its last byte, at " << i;
  }
  ASSERT_TRUE(telem_frame_push(&d, frame.back(), &f));
  EXPECT_EQ(f.kind, TELEM_FRAME_LCM);
  EXPECT_EQ(f.seq, 7);
  EXPECT_EQ(std::string(f.channel, f.channel_len), "JACO_FW_STATE");
  EXPECT_EQ(Bytes(f.payload, f.payload + f.payload_len), payload_of(frame));
  EXPECT_FALSE(telem_frame_next(&d, &f));
  EXPECT_EQ(telem_frame_held(&d), 0u);
  EXPECT_EQ(d.c.frames, 1u);
  EXPECT_EQ(d.c.skipped_bytes, 0u);
  EXPECT_EQ(d.c.crc_errors + d.c.bad_headers + d.c.seq_gaps, 0u);
}

TEST(TelemFrame, StopFrameRoundTrip)
{
  const Bytes stop = encode(TELEM_FRAME_STOP, 41, "", Bytes{});
  ASSERT_EQ(stop.size(), TELEM_FRAME_HEADER + TELEM_FRAME_CRC);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const auto got = feed(d, stop);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].kind, TELEM_FRAME_STOP);
  EXPECT_EQ(got[0].seq, 41);
  EXPECT_TRUE(got[0].channel.empty());
  EXPECT_TRUE(got[0].payload.empty());
}

TEST(TelemFrame, MaximaEncodeAndDecode)
{
  const std::string ch(TELEM_FRAME_CHANNEL_MAX, 'C');
  const Bytes frame = lcm_frame(0, ch, TELEM_FRAME_PAYLOAD_MAX);
  EXPECT_EQ(frame.size(), TELEM_FRAME_MAX);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const auto got = feed(d, cat({frame, frame}));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].channel, ch);
  EXPECT_EQ(got[1].payload, payload_of(frame));
  EXPECT_EQ(d.c.skipped_bytes, 0u);
  // The second has the same seq: 65535 frames lost by the sequence numbers.
  EXPECT_EQ(d.c.seq_gaps, 65535u);
}

TEST(TelemFrame, EncodeRejectsBadArgumentsWithoutWriting)
{
  Bytes out(TELEM_FRAME_MAX + 8, 0xEE);
  const Bytes untouched = out;
  size_t n = 99;
  const std::string big_ch(TELEM_FRAME_CHANNEL_MAX + 1, 'C');
  const Bytes big_pl(TELEM_FRAME_PAYLOAD_MAX + 1, 1);
  const Bytes pl{1, 2};
  auto enc = [&](telem_frame_kind k, const char *ch, size_t chl, const uint8_t *p, size_t pn, size_t cap) {
    return telem_frame_encode(out.data(), cap, &n, k, 0, ch, chl, p, pn);
  };
  EXPECT_EQ(enc(TELEM_FRAME_LCM, big_ch.data(), big_ch.size(), pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(TELEM_FRAME_LCM, "A", 1, big_pl.data(), big_pl.size(), out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(TELEM_FRAME_LCM, "", 0, pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);  // LCM needs a channel
  EXPECT_EQ(enc(TELEM_FRAME_LCM, nullptr, 3, pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(TELEM_FRAME_LCM, "A", 1, nullptr, 2, out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(TELEM_FRAME_STOP, "A", 1, nullptr, 0, out.size()), TELEM_FRAME_ERR_ARG);  // stop: no channel
  EXPECT_EQ(enc(TELEM_FRAME_STOP, nullptr, 0, pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(static_cast<telem_frame_kind>(3), "A", 1, pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(enc(static_cast<telem_frame_kind>(0), "A", 1, pl.data(), 2, out.size()), TELEM_FRAME_ERR_ARG);
  // One byte short of the frame: no room, nothing written.
  EXPECT_EQ(enc(TELEM_FRAME_LCM, "A", 1, pl.data(), 2, telem_frame_size(1, 2) - 1), TELEM_FRAME_ERR_SPACE);
  EXPECT_EQ(out, untouched);
  EXPECT_EQ(n, 99u);
  EXPECT_EQ(telem_frame_encode(nullptr, 64, &n, TELEM_FRAME_LCM, 0, "A", 1, pl.data(), 2), TELEM_FRAME_ERR_ARG);
  EXPECT_EQ(telem_frame_encode(out.data(), 64, nullptr, TELEM_FRAME_LCM, 0, "A", 1, pl.data(), 2),
            TELEM_FRAME_ERR_ARG);
  // Exactly the frame's size is enough.
  EXPECT_EQ(enc(TELEM_FRAME_LCM, "A", 1, pl.data(), 2, telem_frame_size(1, 2)), TELEM_FRAME_OK);
  EXPECT_EQ(n, telem_frame_size(1, 2));
}

// Every byte of the middle frame of three, flipped with each of several
// masks: the outer two always come out intact, the middle never does, the
// gap is seen, and the failure is counted (idle line after them, so a length
// made longer is reached before the stream ends).
TEST(TelemFrame, AnyCorruptedByteCostsOnlyItsFrame)
{
  const Bytes a = lcm_frame(10, "A_CH", 40, 1), b = lcm_frame(11, "B_CH", 40, 2), c = lcm_frame(12, "C_CH", 40, 3);
  for (size_t i = 0; i < b.size(); i++) {
    for (uint8_t mask : {0x01, 0x80, 0xFF, 0x5A}) {
      Bytes bad = b;
      bad[i] ^= mask;
      telem_frame_decoder d;
      telem_frame_decoder_init(&d);
      const Bytes idle(TELEM_FRAME_MAX, 0x00);
      const auto got = feed(d, cat({a, bad, c, idle}));
      SCOPED_TRACE("byte " + std::to_string(i) + " mask " + std::to_string(mask));
      ASSERT_EQ(got.size(), 2u);
      EXPECT_EQ(got[0].channel, "A_CH");
      EXPECT_EQ(got[0].payload, payload_of(a));
      EXPECT_EQ(got[1].channel, "C_CH");
      EXPECT_EQ(got[1].payload, payload_of(c));
      EXPECT_EQ(d.c.frames, 2u);
      EXPECT_EQ(d.c.seq_gaps, 1u);
      EXPECT_EQ(d.c.skipped_bytes, b.size() + idle.size());
      if (i >= 2) {  // past the sync, the broken frame is seen as one
        EXPECT_GE(d.c.crc_errors + d.c.bad_headers, 1u);
      }
      EXPECT_EQ(telem_frame_held(&d), 0u);
    }
  }
}

// A frame cut after k bytes, then a good one: the good one is found (at the
// end of the stream too, by flush), and every byte of the cut one is skipped.
TEST(TelemFrame, TruncatedFrameThenGoodOne)
{
  const Bytes a = lcm_frame(1, "CUT", 300, 5), b = lcm_frame(2, "GOOD", 20, 7);
  for (size_t k = 1; k < a.size(); k++) {
    telem_frame_decoder d;
    telem_frame_decoder_init(&d);
    const auto got = feed(d, cat({Bytes(a.begin(), a.begin() + static_cast<long>(k)), b}));
    SCOPED_TRACE("cut at " + std::to_string(k));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].channel, "GOOD");
    EXPECT_EQ(got[0].payload, payload_of(b));
    EXPECT_EQ(d.c.skipped_bytes, k);
  }
}

TEST(TelemFrame, WithoutFlushTheGoodFrameWaitsForTheBrokenLength)
{
  // The cut frame claims 300 payload bytes; the good one lies inside them and
  // is only known good once the claimed length is in (or at flush).
  const Bytes a = lcm_frame(1, "CUT", 300, 5), b = lcm_frame(2, "GOOD", 20, 7);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const Bytes stream = cat({Bytes(a.begin(), a.begin() + 30), b});
  EXPECT_TRUE(feed(d, stream, false).empty());
  EXPECT_EQ(telem_frame_held(&d), stream.size());
  telem_frame f;
  ASSERT_TRUE(telem_frame_flush(&d, &f));
  EXPECT_EQ(std::string(f.channel, f.channel_len), "GOOD");
  EXPECT_FALSE(telem_frame_flush(&d, &f));
  EXPECT_EQ(telem_frame_held(&d), 0u);
  EXPECT_EQ(d.c.skipped_bytes, 30u);
}

// A broken frame whose length covers several good ones: once its CRC fails,
// every frame inside comes out without waiting for more bytes (next).
TEST(TelemFrame, FramesCoveredByABrokenLengthComeOutAtOnce)
{
  Bytes head = lcm_frame(0, "LONG", 600, 9);
  const Bytes f1 = lcm_frame(1, "F1", 100, 1), f2 = lcm_frame(2, "F2", 100, 2), f3 = lcm_frame(3, "F3", 100, 3);
  // Cut the long frame after 20 bytes: its claimed 600 bytes swallow f1..f3.
  head.resize(20);
  // Idle bytes up to exactly the claimed length: its CRC is checked on the
  // last one, and no later byte pushes the frames inside out one by one.
  Bytes tail(telem_frame_size(4, 600) - head.size() - f1.size() - f2.size() - f3.size(), 0x00);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const auto got = feed(d, cat({head, f1, f2, f3, tail}), false);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].channel, "F1");
  EXPECT_EQ(got[1].channel, "F2");
  EXPECT_EQ(got[2].channel, "F3");
  EXPECT_EQ(d.c.crc_errors, 1u);
}

TEST(TelemFrame, FrameInsideABrokenFramesPayloadIsFound)
{
  const Bytes inner = lcm_frame(5, "INNER", 30, 4);
  Bytes outer = encode(TELEM_FRAME_LCM, 4, "OUTER", cat({Bytes{1, 2, 3}, inner, Bytes{4, 5}}));
  outer.back() ^= 0x10;  // its CRC fails
  const Bytes after = lcm_frame(6, "AFTER", 10, 8);
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const auto got = feed(d, cat({outer, after}));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].channel, "INNER");
  EXPECT_EQ(got[0].payload, payload_of(inner));
  EXPECT_EQ(got[1].channel, "AFTER");
  EXPECT_EQ(d.c.crc_errors, 1u);
  EXPECT_EQ(d.c.seq_gaps, 0u);  // 5 then 6
  EXPECT_EQ(d.c.skipped_bytes, outer.size() - inner.size());
}

TEST(TelemFrame, GarbageBetweenFramesIsSkippedAndCounted)
{
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes stream;
  std::vector<Bytes> frames;
  size_t garbage = 0;
  for (uint16_t s = 0; s < 200; s++) {
    Bytes g(static_cast<size_t>(byte(rng) % 40));
    for (auto &x : g) {
      x = static_cast<uint8_t>(byte(rng));
    }
    if (s % 7 == 0 && g.size() >= 8) {  // a plausible header in the garbage
      g[0] = TELEM_FRAME_SYNC0;
      g[1] = TELEM_FRAME_SYNC1;
      g[2] = TELEM_FRAME_LCM;
      g[3] = 3;
      g[4] = 200;
      g[5] = 0;
    }
    garbage += g.size();
    frames.push_back(lcm_frame(s, "CH" + std::to_string(s % 5), static_cast<size_t>(s % 90), static_cast<uint8_t>(s)));
    stream = cat({stream, g, frames.back()});
  }
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const auto got = feed(d, stream);
  ASSERT_EQ(got.size(), frames.size());
  for (size_t i = 0; i < frames.size(); i++) {
    EXPECT_EQ(got[i].seq, i);
    EXPECT_EQ(got[i].payload, payload_of(frames[i]));
  }
  EXPECT_EQ(d.c.skipped_bytes, garbage);
  EXPECT_EQ(d.c.seq_gaps, 0u);
  EXPECT_GT(d.c.crc_errors + d.c.bad_headers, 0u);
}

TEST(TelemFrame, SequenceGapsAcrossTheWrap)
{
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  // 0 1 2 . . 5 6: two lost; 65534 after 6: 65527 lost; 65535 0: none; 2: one.
  for (uint16_t s : {0, 1, 2, 5, 6}) {
    feed(d, lcm_frame(s, "S", 4));
  }
  EXPECT_EQ(d.c.seq_gaps, 2u);
  feed(d, lcm_frame(65534, "S", 4));
  EXPECT_EQ(d.c.seq_gaps, 2u + 65527u);
  feed(d, lcm_frame(65535, "S", 4));
  feed(d, lcm_frame(0, "S", 4));
  EXPECT_EQ(d.c.seq_gaps, 2u + 65527u);
  feed(d, lcm_frame(2, "S", 4));
  EXPECT_EQ(d.c.seq_gaps, 2u + 65527u + 1u);
  EXPECT_EQ(d.c.frames, 9u);
}

TEST(TelemFrame, ImpossibleHeadersAreBadHeaders)
{
  struct Case {
    uint8_t kind, ch, pl_lo, pl_hi;
  };
  // Payload over the maximum (1025), channel over it (64), unknown kinds, an
  // LCM frame without a channel, a stop with a channel or a payload.
  for (const Case &c : {Case{1, 1, 0x01, 0x04}, Case{1, 64, 0, 0}, Case{0, 1, 0, 0}, Case{3, 1, 0, 0},
                        Case{1, 0, 1, 0}, Case{2, 1, 0, 0}, Case{2, 0, 1, 0}}) {
    telem_frame_decoder d;
    telem_frame_decoder_init(&d);
    const Bytes bad = {TELEM_FRAME_SYNC0, TELEM_FRAME_SYNC1, c.kind, c.ch, c.pl_lo, c.pl_hi, 0, 0};
    const Bytes good = lcm_frame(1, "OK", 8);
    const auto got = feed(d, cat({bad, good}));
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(d.c.bad_headers, 1u) << int(c.kind) << " " << int(c.ch);
    EXPECT_EQ(d.c.crc_errors, 0u);
    EXPECT_EQ(d.c.skipped_bytes, bad.size());
  }
}

TEST(TelemFrame, PushAcceptsANullFrame)
{
  telem_frame_decoder d;
  telem_frame_decoder_init(&d);
  const Bytes f = lcm_frame(3, "X", 5);
  bool done = false;
  for (uint8_t b : f) {
    done = telem_frame_push(&d, b, nullptr);
  }
  EXPECT_TRUE(done);
  EXPECT_FALSE(telem_frame_next(&d, nullptr));
  EXPECT_FALSE(telem_frame_flush(&d, nullptr));
  EXPECT_EQ(d.c.frames, 1u);
}

}  // namespace
