// rs_link: CRC, frame encoding, streaming decoder against split chunks,
// garbage, truncation, bit flips, and the false-sync rate of raw framing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "rs_test_util.h"

using rs_test::hex;
using rs_test::msg_from_hex;
using rs_test::norm;
using rs_test::Rng;
using rs_test::to_hex;

namespace {

const rs_framing_t kFramings[] = {RS_FRAMING_RAW, RS_FRAMING_FRAMED};

// One 500 Hz cycle of the torque plan: 6 x 0x14 out, 3 replies per joint.
std::vector<rs_msg_t> cycle_messages(Rng &rng) {
  std::vector<rs_msg_t> out;
  for (uint8_t j = 0; j < 6; ++j) {
    const uint8_t a = static_cast<uint8_t>(0x10 + j);
    rs_msg_t m;
    rs_pos_torque_cmd_t c{};
    c.position_deg = static_cast<float>(rng.below(36000)) * 0.01f - 180.0f;
    c.torque_Nm = static_cast<float>(rng.below(4000)) * 0.01f - 20.0f;
    c.torque_kp = 1750;
    c.control_mode = 1;
    EXPECT_EQ(rs_enc_pos_torque_cmd(&m, 0x14, a, &c, nullptr), RS_OK);
    out.push_back(m);
  }
  for (uint8_t j = 0; j < 6; ++j) {
    const uint8_t a = static_cast<uint8_t>(0x10 + j);
    rs_msg_t m;
    rs_motion_state_t s{static_cast<float>(rng.below(300)) * 0.01f,
                        static_cast<float>(rng.below(72000)) * 0.01f - 360.0f,
                        static_cast<float>(rng.below(2000)) * 0.1f - 100.0f,
                        static_cast<float>(rng.below(4000)) * 0.01f - 20.0f, 0};
    EXPECT_EQ(rs_enc_all_values_1(&m, a, &s), RS_OK);
    out.push_back(m);
    rs_all_values_2_t v2{};
    v2.pwm_raw = static_cast<float>(rng.below(100)) * 0.01f;
    v2.optical_position_deg = s.position_deg;
    v2.accel_raw[0] = static_cast<int16_t>(rng.below(2000)) ;
    v2.accel_raw[2] = -981;
    v2.temperature_raw = static_cast<int16_t>(3000 + rng.below(1000));
    EXPECT_EQ(rs_enc_all_values_2(&m, a, &v2), RS_OK);
    out.push_back(m);
    rs_all_values_3_t v3{};
    v3.word_raw[0] = rs_f32_to_bits(s.current_A);
    v3.word_raw[1] = rs_f32_to_bits(s.position_deg);
    EXPECT_EQ(rs_enc_all_values_3(&m, a, &v3), RS_OK);
    out.push_back(m);
  }
  return out;
}

void append_frame(std::vector<uint8_t> &bytes, rs_framing_t f, const rs_msg_t &m) {
  uint8_t buf[RS_FRAME_MAX];
  size_t n = 0;
  ASSERT_EQ(rs_frame_encode(f, &m, buf, sizeof buf, &n), RS_OK);
  bytes.insert(bytes.end(), buf, buf + n);
}

std::vector<uint8_t> encode_all(rs_framing_t f, const std::vector<rs_msg_t> &msgs) {
  std::vector<uint8_t> bytes;
  for (const auto &m : msgs) append_frame(bytes, f, m);
  return bytes;
}

// Counter invariant from rs_link.h.
void expect_consistent(const rs_stream_t &s) {
  const rs_stream_stats_t *st = rs_stream_get_stats(&s);
  ASSERT_NE(st, nullptr);
  const uint32_t unit = static_cast<uint32_t>(rs_frame_size(s.framing));
  EXPECT_EQ(st->bytes_in,
            st->msgs_ok * unit + st->bytes_skipped + static_cast<uint32_t>(rs_stream_pending(&s)));
  EXPECT_LT(rs_stream_pending(&s), unit);
}

// Feed bytes in chunks from chunker(), collect all yielded messages and check
// validity and the counter invariant after every chunk.
template <typename Chunker>
std::vector<rs_msg_t> decode(rs_stream_t &s, const std::vector<uint8_t> &bytes, Chunker chunker) {
  std::vector<rs_msg_t> got;
  rs_msg_t out[4];
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t n = std::min(chunker(), bytes.size() - pos);
    size_t off = 0;
    while (off < n) {
      size_t used = 0, nout = 0;
      EXPECT_EQ(rs_stream_feed(&s, bytes.data() + pos + off, n - off, out, 4, &used, &nout), RS_OK);
      for (size_t i = 0; i < nout; ++i) {
        EXPECT_EQ(rs_msg_validate(&out[i]), RS_OK);
        got.push_back(out[i]);
      }
      if (used == 0 && nout == 0) {
        ADD_FAILURE() << "decoder made no progress";
        return got;
      }
      off += used;
    }
    pos += n;
    expect_consistent(s);
  }
  return got;
}

bool same(const std::vector<rs_msg_t> &a, const std::vector<rs_msg_t> &b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!rs_msg_equal(&a[i], &b[i])) return false;
  return true;
}

// Number of messages of `want` found, in order, in `got` (greedy).
size_t recovered(const std::vector<rs_msg_t> &want, const std::vector<rs_msg_t> &got) {
  size_t found = 0, k = 0;
  for (const auto &g : got) {
    for (size_t j = k; j < want.size(); ++j) {
      if (rs_msg_equal(&g, &want[j])) {
        ++found;
        k = j + 1;
        break;
      }
    }
  }
  return found;
}

}  // namespace

TEST(RsLink, Crc16CheckValue) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(rs_crc16(check, sizeof check), RS_CRC16_CHECK);
  EXPECT_EQ(RS_CRC16_CHECK, 0x29B1u);
  // Chunked update equals one pass.
  uint16_t c = RS_CRC16_INIT;
  c = rs_crc16_update(c, check, 4);
  c = rs_crc16_update(c, check + 4, 5);
  EXPECT_EQ(c, 0x29B1u);
  EXPECT_EQ(rs_crc16(check, 0), 0xFFFFu);  // init, nothing shifted in
}

// Independent bit-by-bit reference (poly 0x1021, MSB first) for the table
// implementation in the library.
static uint16_t crc_ref(uint16_t crc, uint8_t b) {
  crc = static_cast<uint16_t>(crc ^ (b << 8));
  for (int i = 0; i < 8; ++i)
    crc = static_cast<uint16_t>((crc & 0x8000) ? ((crc << 1) ^ 0x1021) : (crc << 1));
  return crc;
}

TEST(RsLink, Crc16MatchesBitwiseReference) {
  // Every byte value from every CRC state.
  for (uint32_t c = 0; c < 65536; ++c) {
    for (uint32_t b = 0; b < 256; b += 1) {
      const uint8_t byte = static_cast<uint8_t>(b);
      const uint16_t got = rs_crc16_update(static_cast<uint16_t>(c), &byte, 1);
      if (got != crc_ref(static_cast<uint16_t>(c), byte)) {
        FAIL() << "crc state " << c << " byte " << b;
      }
    }
  }
}

TEST(RsLink, FramedGolden) {
  // 0x01 to 0x10 framed: sync a5 5a, LEN 0x14, the message, CRC-16/CCITT-FALSE
  // of LEN + message = 0xf51d (computed with an independent bitwise
  // implementation, poly 0x1021 init 0xffff), high byte first.
  rs_msg_t m;
  ASSERT_EQ(rs_enc_get_actual_position(&m, 0x10), RS_OK);
  uint8_t buf[RS_FRAME_MAX];
  size_t n = 0;
  ASSERT_EQ(rs_frame_encode(RS_FRAMING_FRAMED, &m, buf, sizeof buf, &n), RS_OK);
  ASSERT_EQ(n, 25u);
  EXPECT_EQ(to_hex(buf, n),
            norm("a5 5a 14  01 00 00 10  00000000 00000000 00000000 00000000  f5 1d"));
  // The torque command of test_rs_codec: CRC 0x6394.
  rs_msg_t t = msg_from_hex("14 00 00 10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06");
  ASSERT_EQ(rs_frame_encode(RS_FRAMING_FRAMED, &t, buf, sizeof buf, &n), RS_OK);
  EXPECT_EQ(to_hex(buf, n),
            norm("a5 5a 14  14 00 00 10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06  63 94"));
  // Raw is the message itself.
  ASSERT_EQ(rs_frame_encode(RS_FRAMING_RAW, &t, buf, sizeof buf, &n), RS_OK);
  ASSERT_EQ(n, 20u);
  EXPECT_EQ(to_hex(buf, n), norm("14 00 00 10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06"));
  EXPECT_EQ(rs_frame_encode(RS_FRAMING_FRAMED, &t, buf, 24, &n), RS_ERR_BUF_TOO_SMALL);
  EXPECT_EQ(rs_frame_encode(static_cast<rs_framing_t>(7), &t, buf, sizeof buf, &n), RS_ERR_ARG);
}

TEST(RsLink, Names) {
  rs_framing_t f;
  ASSERT_EQ(rs_framing_from_name("framed", &f), RS_OK);
  EXPECT_EQ(f, RS_FRAMING_FRAMED);
  ASSERT_EQ(rs_framing_from_name("raw", &f), RS_OK);
  EXPECT_EQ(f, RS_FRAMING_RAW);
  EXPECT_EQ(rs_framing_from_name("RAW", &f), RS_ERR_PARSE);
  EXPECT_STREQ(rs_framing_name(RS_FRAMING_FRAMED), "framed");
  EXPECT_EQ(rs_frame_size(RS_FRAMING_RAW), 20u);
  EXPECT_EQ(rs_frame_size(RS_FRAMING_FRAMED), 25u);
  rs_stream_t s;
  EXPECT_EQ(rs_stream_init(&s, static_cast<rs_framing_t>(3)), RS_ERR_ARG);
  EXPECT_EQ(rs_stream_init(nullptr, RS_FRAMING_RAW), RS_ERR_NULL);
}

TEST(RsLink, BackToBackEveryChunkSize) {
  Rng rng(1);
  const auto msgs = cycle_messages(rng);
  ASSERT_EQ(msgs.size(), 24u);
  for (rs_framing_t f : kFramings) {
    const auto bytes = encode_all(f, msgs);
    ASSERT_EQ(bytes.size(), 24u * rs_frame_size(f));
    for (size_t chunk = 1; chunk <= bytes.size(); ++chunk) {
      rs_stream_t s;
      ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
      auto got = decode(s, bytes, [chunk] { return chunk; });
      ASSERT_TRUE(same(got, msgs)) << rs_framing_name(f) << " chunk " << chunk;
      EXPECT_EQ(s.stats.bytes_skipped, 0u);
      EXPECT_EQ(s.stats.resyncs, 0u);
      EXPECT_EQ(s.stats.implausible, 0u);
      EXPECT_EQ(rs_stream_pending(&s), 0u);
    }
  }
}

TEST(RsLink, PushOneByteAtATime) {
  Rng rng(2);
  const auto msgs = cycle_messages(rng);
  for (rs_framing_t f : kFramings) {
    const auto bytes = encode_all(f, msgs);
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
    std::vector<rs_msg_t> got;
    for (size_t i = 0; i < bytes.size(); ++i) {
      rs_msg_t m;
      const bool done = rs_stream_push(&s, bytes[i], &m);
      // A message completes exactly on its last byte.
      EXPECT_EQ(done, (i + 1) % rs_frame_size(f) == 0) << i;
      if (done) got.push_back(m);
    }
    EXPECT_TRUE(same(got, msgs));
  }
}

TEST(RsLink, FeedStopsWhenOutputFull) {
  Rng rng(3);
  const auto msgs = cycle_messages(rng);
  for (rs_framing_t f : kFramings) {
    const auto bytes = encode_all(f, msgs);
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
    rs_msg_t one;
    size_t used = 0, n = 0, pos = 0;
    std::vector<rs_msg_t> got;
    while (pos < bytes.size()) {
      ASSERT_EQ(rs_stream_feed(&s, bytes.data() + pos, bytes.size() - pos, &one, 1, &used, &n), RS_OK);
      ASSERT_LE(n, 1u);
      if (n) {
        got.push_back(one);
        // Stops right after the byte that completed a message.
        EXPECT_EQ((pos + used) % rs_frame_size(f), 0u);
      }
      pos += used;
    }
    EXPECT_TRUE(same(got, msgs));
    // Zero capacity consumes nothing.
    ASSERT_EQ(rs_stream_feed(&s, bytes.data(), bytes.size(), nullptr, 0, &used, &n), RS_OK);
    EXPECT_EQ(used, 0u);
    EXPECT_EQ(rs_stream_feed(&s, nullptr, 5, &one, 1, &used, &n), RS_ERR_NULL);
    EXPECT_EQ(rs_stream_feed(&s, bytes.data(), 5, nullptr, 1, &used, &n), RS_ERR_NULL);
  }
}

TEST(RsLink, ZerosAndOnesNeverDecode) {
  // Idle lines (0x00 or 0xFF) must not produce messages: 00 00 00 00 is
  // SET_ADDRESS host->host (bad route), ff ff is no command.
  for (rs_framing_t f : kFramings) {
    for (uint8_t fill : {uint8_t{0x00}, uint8_t{0xFF}}) {
      rs_stream_t s;
      ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
      std::vector<uint8_t> bytes(5000, fill);
      auto got = decode(s, bytes, [] { return size_t{37}; });
      EXPECT_TRUE(got.empty());
      EXPECT_EQ(s.stats.resyncs, 1u);
      EXPECT_GE(s.stats.bytes_skipped, 5000u - rs_frame_size(f));
    }
  }
}

TEST(RsLink, GarbagePrefixThenTraffic) {
  Rng rng(4);
  const auto msgs = cycle_messages(rng);
  for (rs_framing_t f : kFramings) {
    std::vector<uint8_t> bytes;
    for (int i = 0; i < 1000; ++i) bytes.push_back(rng.byte());
    const auto clean = encode_all(f, msgs);
    bytes.insert(bytes.end(), clean.begin(), clean.end());
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
    auto got = decode(s, bytes, [&rng] { return size_t{1} + rng.below(40); });
    EXPECT_TRUE(same(got, msgs)) << rs_framing_name(f) << " got " << got.size();
    EXPECT_EQ(s.stats.resyncs, 1u);
    EXPECT_EQ(s.stats.bytes_skipped, 1000u);
  }
}

TEST(RsLink, RawFragmentBeforeMessage) {
  // The documented raw-framing risk: a cut-off message ("14 00 00") right
  // before a real one forms the plausible header 14 00 00 14.
  Rng rng(5);
  const auto msgs = cycle_messages(rng);
  const auto clean = encode_all(RS_FRAMING_RAW, msgs);

  // Zero padding before a header ("00 00 00" + "15 00 12 00" reads as
  // SET_ADDRESS 00 -> 15 first): the SET_ADDRESS candidate yields to the
  // real header 3 bytes later, nothing lost.
  std::vector<uint8_t> bytes = hex("00 00 00");
  const auto c15 = encode_all(RS_FRAMING_RAW, std::vector<rs_msg_t>(msgs.begin() + 6, msgs.end()));
  bytes.insert(bytes.end(), c15.begin(), c15.end());
  rs_stream_t s;
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
  auto got = decode(s, bytes, [] { return size_t{7}; });
  EXPECT_TRUE(same(got, std::vector<rs_msg_t>(msgs.begin() + 6, msgs.end())));
  EXPECT_EQ(s.stats.bytes_skipped, 3u);

  // A cut-off message is not resolved by the decoder alone: one false
  // message is yielded and the real one is lost, then it realigns on the
  // next header.
  std::vector<uint8_t> b2(clean.begin(), clean.begin() + 20);
  const auto frag = hex("14 00 00");
  b2.insert(b2.end(), frag.begin(), frag.end());
  b2.insert(b2.end(), clean.begin() + 20, clean.end());
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
  got = decode(s, b2, [] { return size_t{7}; });
  ASSERT_GE(got.size(), 2u);
  EXPECT_TRUE(rs_msg_equal(&got[0], &msgs[0]));
  EXPECT_EQ(got[1].cmd, 0x14);
  EXPECT_EQ(got[1].dst, 0x14);  // false: the real second message went to 0x11
  EXPECT_EQ(recovered(msgs, got), msgs.size() - 1);
  EXPECT_EQ(got.size(), msgs.size());  // one false in, one real lost

  // An idle gap after the fragment (what a cut-off transmission leaves on a
  // real bus) discards it: nothing lost.
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
  std::vector<rs_msg_t> got3;
  rs_msg_t m;
  for (size_t i = 0; i < 23; ++i)
    if (rs_stream_push(&s, b2[i], &m)) got3.push_back(m);
  rs_stream_idle(&s);
  EXPECT_EQ(s.stats.truncated, 1u);
  for (size_t i = 23; i < b2.size(); ++i)
    if (rs_stream_push(&s, b2[i], &m)) got3.push_back(m);
  EXPECT_TRUE(same(got3, msgs));
  expect_consistent(s);

  // Framed: the same fragment costs nothing.
  std::vector<uint8_t> fb = hex("a5 5a 14 14 00 00");
  const auto fclean = encode_all(RS_FRAMING_FRAMED, msgs);
  fb.insert(fb.end(), fclean.begin(), fclean.end());
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_FRAMED), RS_OK);
  got = decode(s, fb, [] { return size_t{7}; });
  EXPECT_TRUE(same(got, msgs));
  EXPECT_EQ(s.stats.crc_failures, 1u);
  EXPECT_EQ(s.stats.bytes_skipped, 6u);
}

TEST(RsLink, RawCleanTrafficOfEveryCommandLocksAtStart) {
  // Any request or reply of the command table, back to back, must decode
  // exactly from a fresh (unaligned) decoder: no early false lock.
  std::vector<rs_msg_t> msgs;
  for (size_t i = 0; i < rs_cmd_count(); ++i) {
    const rs_cmd_info_t *c = rs_cmd_at(i);
    rs_msg_t m;
    const bool from = c->dir == RS_DIR_FROM_ACTUATOR;
    ASSERT_EQ(rs_msg_init(&m, c->id, from ? 0x13 : 0x00, from ? 0x00 : 0x13), RS_OK);
    msgs.push_back(m);
  }
  for (size_t first = 0; first < msgs.size(); ++first) {
    std::vector<rs_msg_t> want(msgs.begin() + static_cast<long>(first), msgs.end());
    want.insert(want.end(), msgs.begin(), msgs.begin() + static_cast<long>(first));
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
    auto got = decode(s, encode_all(RS_FRAMING_RAW, want), [] { return size_t{9}; });
    EXPECT_TRUE(same(got, want)) << "starting with " << rs_cmd_name(want[0].cmd);
  }
}

TEST(RsLink, RawJoinMidStream) {
  // A sniffer that starts listening mid-message must lock onto the next
  // real header for every offset into the cycle.
  Rng rng(55);
  auto msgs = cycle_messages(rng);
  auto more = cycle_messages(rng);
  msgs.insert(msgs.end(), more.begin(), more.end());
  const auto clean = encode_all(RS_FRAMING_RAW, msgs);
  size_t worst_lost = 0;
  for (size_t start = 1; start < 24 * 20; ++start) {
    std::vector<uint8_t> bytes(clean.begin() + static_cast<long>(start), clean.end());
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
    auto got = decode(s, bytes, [] { return size_t{13}; });
    const size_t first_full = (start + 19) / 20;
    const std::vector<rs_msg_t> want(msgs.begin() + static_cast<long>(first_full), msgs.end());
    const size_t rec = recovered(want, got);
    worst_lost = std::max(worst_lost, want.size() - rec);
    EXPECT_EQ(got.size(), rec) << "false message when joining at byte " << start;
  }
  std::printf("raw join mid-stream: worst case %zu whole messages lost before lock\n", worst_lost);
  EXPECT_LE(worst_lost, 1u);
}

TEST(RsLink, Truncation) {
  Rng rng(6);
  const auto msgs = cycle_messages(rng);
  for (rs_framing_t f : kFramings) {
    auto bytes = encode_all(f, msgs);
    const size_t cut = bytes.size() - 7;
    bytes.resize(cut);
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
    auto got = decode(s, bytes, [] { return size_t{64}; });
    EXPECT_EQ(got.size(), msgs.size() - 1);
    EXPECT_EQ(rs_stream_pending(&s), rs_frame_size(f) - 7);
    rs_stream_finish(&s);
    EXPECT_EQ(s.stats.truncated, 1u);
    EXPECT_EQ(rs_stream_pending(&s), 0u);
    EXPECT_EQ(s.stats.bytes_skipped, rs_frame_size(f) - 7);
    expect_consistent(s);
    rs_stream_finish(&s);  // nothing pending: no change
    EXPECT_EQ(s.stats.truncated, 1u);
  }
}

TEST(RsLink, FramedEverySingleBitFlipIsCaught) {
  Rng rng(7);
  auto all = cycle_messages(rng);
  const std::vector<rs_msg_t> msgs(all.begin(), all.begin() + 3);
  const auto clean = encode_all(RS_FRAMING_FRAMED, msgs);
  size_t bits = 0;
  for (size_t byte = 25; byte < 50; ++byte) {  // flip inside the middle frame
    for (int b = 0; b < 8; ++b, ++bits) {
      auto bytes = clean;
      bytes[byte] = static_cast<uint8_t>(bytes[byte] ^ (1u << b));
      rs_stream_t s;
      ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_FRAMED), RS_OK);
      auto got = decode(s, bytes, [] { return size_t{3}; });
      // The corrupt frame never comes out; its neighbours always do.
      ASSERT_EQ(got.size(), 2u) << "byte " << byte << " bit " << b;
      EXPECT_TRUE(rs_msg_equal(&got[0], &msgs[0]));
      EXPECT_TRUE(rs_msg_equal(&got[1], &msgs[2]));
      EXPECT_GT(s.stats.crc_failures + s.stats.bad_length + s.stats.bytes_skipped, 0u);
    }
  }
  EXPECT_EQ(bits, 200u);
}

TEST(RsLink, FramedDoubleBitFlipsSeeded) {
  Rng rng(8);
  auto all = cycle_messages(rng);
  const std::vector<rs_msg_t> msgs(all.begin(), all.begin() + 3);
  const auto clean = encode_all(RS_FRAMING_FRAMED, msgs);
  for (int t = 0; t < 5000; ++t) {
    auto bytes = clean;
    for (int k = 0; k < 2; ++k) {
      const size_t bit = 25 * 8 + rng.below(25 * 8);
      bytes[bit / 8] = static_cast<uint8_t>(bytes[bit / 8] ^ (1u << (bit % 8)));
    }
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_FRAMED), RS_OK);
    auto got = decode(s, bytes, [] { return size_t{11}; });
    // CRC-16/CCITT detects every 2-bit error within 32767 bits; if the two
    // flips cancel (same bit twice) the frame is intact and comes out.
    for (const auto &g : got) {
      bool orig = false;
      for (const auto &m : msgs) orig |= rs_msg_equal(&g, &m);
      ASSERT_TRUE(orig) << "corrupt message yielded in trial " << t;
    }
    ASSERT_GE(got.size(), 2u);
  }
}

TEST(RsLink, RawBitFlipsOnlyYieldPlausibleMessages) {
  // Raw has no integrity check: a flipped data bit passes (by design); a
  // flipped header bit is rejected unless it lands on another plausible
  // header. Every yielded message still passes validation (checked in decode()).
  Rng rng(9);
  auto all = cycle_messages(rng);
  const std::vector<rs_msg_t> msgs(all.begin(), all.begin() + 3);
  const auto clean = encode_all(RS_FRAMING_RAW, msgs);
  size_t corrupt_out = 0, header_flips_caught = 0;
  for (size_t bit = 20 * 8; bit < 40 * 8; ++bit) {
    auto bytes = clean;
    bytes[bit / 8] = static_cast<uint8_t>(bytes[bit / 8] ^ (1u << (bit % 8)));
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
    auto got = decode(s, bytes, [] { return size_t{5}; });
    bool mid_ok = false;
    for (const auto &g : got) {
      bool orig = false;
      for (const auto &m : msgs) orig |= rs_msg_equal(&g, &m);
      corrupt_out += !orig;
      mid_ok |= rs_msg_equal(&g, &msgs[1]);
    }
    EXPECT_FALSE(mid_ok);  // the flipped message never comes out unchanged
    if (bit < 24 * 8 && s.stats.implausible > 0) ++header_flips_caught;
  }
  // 128 data bits always pass as corrupt messages; header flips mostly fail.
  EXPECT_GE(corrupt_out, 128u);
  EXPECT_GE(header_flips_caught, 20u);
  std::printf("raw single-bit flips: %zu of 160 yielded a corrupt message, %zu of 32 header flips caught\n",
              corrupt_out, header_flips_caught);
}

TEST(RsLink, PropertyMixedTrafficAndGarbage) {
  // Seeded: cycles of real traffic with random garbage bursts between
  // messages, fed in random chunk sizes; ~1.5 M bytes per framing.
  for (rs_framing_t f : kFramings) {
    Rng rng(1000 + static_cast<uint64_t>(f));
    std::vector<rs_msg_t> want;
    std::vector<uint8_t> bytes;
    size_t garbage = 0;
    while (bytes.size() < 1500000) {
      const auto cyc = cycle_messages(rng);
      for (const auto &m : cyc) {
        if (rng.below(20) == 0) {
          const uint32_t n = 1 + rng.below(60);
          for (uint32_t i = 0; i < n; ++i) bytes.push_back(rng.byte());
          garbage += n;
        }
        append_frame(bytes, f, m);
        want.push_back(m);
      }
    }
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, f), RS_OK);
    auto got = decode(s, bytes, [&rng] { return size_t{1} + rng.below(97); });
    rs_stream_finish(&s);
    expect_consistent(s);
    const size_t rec = recovered(want, got);
    const size_t false_msgs = got.size() - rec;
    std::printf("%s: %zu messages, %zu garbage bytes in bursts: recovered %zu, false %zu, "
                "skipped %u, resyncs %u, implausible %u, crc %u\n",
                rs_framing_name(f), want.size(), garbage, rec, false_msgs, s.stats.bytes_skipped,
                s.stats.resyncs, s.stats.implausible, s.stats.crc_failures);
    if (f == RS_FRAMING_FRAMED) {
      // Garbage never costs an intact frame.
      EXPECT_TRUE(same(got, want));
      EXPECT_EQ(s.stats.bytes_skipped, garbage);
    } else {
      // Raw can lose a message when garbage ends in a plausible partial
      // header; with the overlap check none is lost at this seed (measured
      // 0 of 69672); the bound allows 1 in 10^4.
      EXPECT_GE(rec * 10000, want.size() * 9999);
      EXPECT_LE(false_msgs * 10000, want.size());
    }
  }
}

TEST(RsLink, RawFalseSyncRateOnRandomGarbage) {
  // Exact: 414 of 2^32 headers are plausible (test_rs_msg), so each byte
  // offset of uniform garbage starts a false message with p = 9.64e-8.
  // Measured over 8 M random bytes (expect ~0.8); the bound is loose
  // (Poisson P(X > 8 | 0.8) < 1e-6) so the test fails only on a real defect.
  Rng rng(77);
  rs_stream_t s;
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
  const size_t n = 8u << 20;
  std::vector<uint8_t> chunk(4096);
  size_t yielded = 0;
  rs_msg_t out[8];
  for (size_t done = 0; done < n; done += chunk.size()) {
    for (auto &b : chunk) b = rng.byte();
    size_t off = 0;
    while (off < chunk.size()) {
      size_t used = 0, k = 0;
      ASSERT_EQ(rs_stream_feed(&s, chunk.data() + off, chunk.size() - off, out, 8, &used, &k), RS_OK);
      for (size_t i = 0; i < k; ++i) ASSERT_EQ(rs_msg_validate(&out[i]), RS_OK);
      yielded += k;
      off += used;
    }
  }
  const double p = 414.0 / 4294967296.0;
  std::printf("raw false sync: %zu false messages in %zu random bytes (%.3g per byte; theory %.3g)\n",
              yielded, n, static_cast<double>(yielded) / static_cast<double>(n), p);
  EXPECT_LE(yielded, 8u);
  EXPECT_GT(s.stats.implausible, static_cast<uint32_t>(n - 1000));
}

TEST(RsLink, RawFalseSyncRateOnMisalignedTraffic) {
  // The realistic risk: real traffic with one byte dropped (a UART overrun).
  // The damaged message still has a plausible header, so raw yields it with
  // shifted data (a corrupt message: undetectable without a CRC); then the
  // decoder slides through message data, where floats and zero words could
  // form plausible headers (spurious messages). Measured per dropped byte.
  Rng rng(99);
  size_t events = 0, lost = 0, corrupt = 0, spurious = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<rs_msg_t> msgs = cycle_messages(rng);
    auto more = cycle_messages(rng);
    msgs.insert(msgs.end(), more.begin(), more.end());
    auto bytes = encode_all(RS_FRAMING_RAW, msgs);
    const size_t drop = 20 * 4 + rng.below(20 * 16);
    bytes.erase(bytes.begin() + static_cast<long>(drop));
    rs_stream_t s;
    ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_RAW), RS_OK);
    auto got = decode(s, bytes, [] { return size_t{64}; });
    const size_t rec = recovered(msgs, got);
    ++events;
    lost += msgs.size() - rec;
    for (const auto &g : got) {
      bool exact = false, header = false;
      for (const auto &m : msgs) {
        exact |= rs_msg_equal(&g, &m);
        header |= g.cmd == m.cmd && g.src == m.src && g.dst == m.dst;
      }
      if (!exact) (header ? corrupt : spurious)++;
    }
  }
  const double n = static_cast<double>(events);
  std::printf("raw, one dropped byte in 48 messages (%zu trials), per drop: %.2f real messages "
              "lost, %.3f corrupt messages yielded, %.4f spurious messages yielded\n",
              events, static_cast<double>(lost) / n, static_cast<double>(corrupt) / n,
              static_cast<double>(spurious) / n);
  // At least the damaged message is lost; realignment costs little more.
  EXPECT_GE(static_cast<double>(lost) / n, 1.0);
  EXPECT_LE(static_cast<double>(lost) / n, 2.5);
  EXPECT_LE(static_cast<double>(corrupt) / n, 1.2);
  EXPECT_LE(static_cast<double>(spurious) / n, 0.03);  // measured 0.009
}

TEST(RsLink, FramedImplausibleButIntactFrameDroppedWhole) {
  // A CRC-correct frame carrying a host->host message: counted, dropped.
  rs_msg_t bad;
  ASSERT_EQ(rs_msg_init(&bad, 0x14, 0x00, 0x00), RS_OK);
  rs_msg_t good;
  ASSERT_EQ(rs_enc_get_actual_position(&good, 0x11), RS_OK);
  std::vector<uint8_t> bytes;
  append_frame(bytes, RS_FRAMING_FRAMED, bad);
  append_frame(bytes, RS_FRAMING_FRAMED, good);
  rs_stream_t s;
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_FRAMED), RS_OK);
  auto got = decode(s, bytes, [] { return size_t{1}; });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(rs_msg_equal(&got[0], &good));
  EXPECT_EQ(s.stats.implausible, 1u);
  EXPECT_EQ(s.stats.bytes_skipped, 25u);
  EXPECT_EQ(s.stats.crc_failures, 0u);
}

TEST(RsLink, FramedBadLengthCounted) {
  rs_msg_t good;
  ASSERT_EQ(rs_enc_get_actual_position(&good, 0x11), RS_OK);
  std::vector<uint8_t> bytes = hex("a5 5a 13 a5 5a ff");
  append_frame(bytes, RS_FRAMING_FRAMED, good);
  rs_stream_t s;
  ASSERT_EQ(rs_stream_init(&s, RS_FRAMING_FRAMED), RS_OK);
  auto got = decode(s, bytes, [] { return size_t{2}; });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(s.stats.bad_length, 2u);
  EXPECT_EQ(s.stats.bytes_skipped, 6u);
  EXPECT_EQ(s.stats.resyncs, 1u);
}
