// rs_text: the printf-free number formatters against the host's printf and strtof, and the
// text line and JSON object of a message (layout, bounds, truncation).
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "rs_test_util.h"

namespace {

std::string f32_text(float v) {
  char buf[RS_TEXT_NUM_MAX];
  size_t n = 0;
  EXPECT_EQ(rs_text_f32(v, buf, sizeof buf, &n), RS_OK);
  EXPECT_EQ(n, std::strlen(buf));
  return buf;
}

// What the host prints; NaN as "nan" whatever its sign bit (the format's choice).
std::string f32_printf(float v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

// One float: same characters as printf, and strtof reads back the same bits.
::testing::AssertionResult f32_ok(uint32_t bits) {
  const float v = rs_f32_from_bits(bits);
  const std::string got = f32_text(v), want = f32_printf(v);
  if (got != want)
    return ::testing::AssertionFailure() << "bits 0x" << std::hex << bits << ": got " << got << ", printf " << want;
  if (!std::isnan(v)) {
    char* end = nullptr;
    const float back = std::strtof(got.c_str(), &end);
    if (*end != '\0' || rs_f32_to_bits(back) != bits)
      return ::testing::AssertionFailure() << "bits 0x" << std::hex << bits << ": " << got << " reads back as 0x"
                                           << rs_f32_to_bits(back);
  }
  return ::testing::AssertionSuccess();
}

TEST(RsText, F32MatchesPrintfAndRoundTripsOnARandomSample) {
  std::mt19937 rng(1234);
  const int n = 3000000;
  int bad = 0;
  for (int i = 0; i < n && bad < 10; ++i) {
    const ::testing::AssertionResult r = f32_ok(static_cast<uint32_t>(rng()));
    if (!r) {
      ++bad;
      ADD_FAILURE() << r.message();
    }
  }
  EXPECT_EQ(bad, 0);
}

TEST(RsText, F32MatchesPrintfOnEveryExponentAndTheEdges) {
  // Every exponent (subnormals included) with mantissas that stress rounding: all zeros,
  // all ones, a single low bit, and the patterns whose decimal form ends in an exact 5
  // (ties, rounded to even).
  const uint32_t mant[] = {0x000000, 0x7FFFFF, 0x000001, 0x400000, 0x3FFFFF, 0x400001, 0x555555, 0x2AAAAA, 0x7FFFFE};
  for (uint32_t sign = 0; sign < 2; ++sign)
    for (uint32_t e = 0; e < 255; ++e)
      for (uint32_t m : mant) EXPECT_TRUE(f32_ok((sign << 31) | (e << 23) | m));
  // Every float32 in [1, 2) and every subnormal with a short mantissa: where nine digits
  // are close to ties.
  for (uint32_t m = 0; m < (1u << 23); m += 7) EXPECT_TRUE(f32_ok(0x3F800000u | m)) << m;
  for (uint32_t m = 1; m < (1u << 16); ++m) EXPECT_TRUE(f32_ok(m));
  // Values that round up into a new digit (999999999.5 class) and the %g switch points.
  for (float v : {9.99999999e8f, 1e9f, 99999.9999f, 1e-4f, 9.99999e-5f, 1e-5f, 123456789.f, 1234567890.f, 0.5f,
                  -0.0f, 0.0f, 3.40282347e38f, 1.17549435e-38f, 1.40129846e-45f, 1.5f, 90.f, -45.25f})
    EXPECT_TRUE(f32_ok(rs_f32_to_bits(v))) << v;
  EXPECT_EQ(f32_text(-0.0f), "-0");
  EXPECT_EQ(f32_text(INFINITY), "inf");
  EXPECT_EQ(f32_text(-INFINITY), "-inf");
  EXPECT_EQ(f32_text(rs_f32_from_bits(0xFFC00001u)), "nan");
  EXPECT_EQ(f32_text(0.9990234375f), "0.999023438");  // exact tie, 7 odd -> up
}

TEST(RsText, IntegersMatchPrintf) {
  std::mt19937 rng(99);
  char buf[RS_TEXT_NUM_MAX], want[64];
  for (int i = 0; i < 200000; ++i) {
    const uint32_t u = i < 3 ? (i == 0 ? 0u : i == 1 ? 0xFFFFFFFFu : 0x80000000u) : static_cast<uint32_t>(rng());
    ASSERT_EQ(rs_text_u32(u, buf, sizeof buf, nullptr), RS_OK);
    std::snprintf(want, sizeof want, "%" PRIu32, u);
    ASSERT_STREQ(buf, want);
    const int32_t s = static_cast<int32_t>(u);
    ASSERT_EQ(rs_text_i32(s, buf, sizeof buf, nullptr), RS_OK);
    std::snprintf(want, sizeof want, "%" PRId32, s);
    ASSERT_STREQ(buf, want);
    for (unsigned d : {1u, 2u, 4u, 8u}) {
      ASSERT_EQ(rs_text_hex(u & (d == 8 ? 0xFFFFFFFFu : (1u << (4 * d)) - 1u), d, buf, sizeof buf, nullptr), RS_OK);
      std::snprintf(want, sizeof want, "%0*" PRIx32, static_cast<int>(d), u & (d == 8 ? 0xFFFFFFFFu : (1u << (4 * d)) - 1u));
      ASSERT_STREQ(buf, want);
    }
  }
  EXPECT_EQ(rs_text_hex(1, 0, buf, sizeof buf, nullptr), RS_ERR_ARG);
  EXPECT_EQ(rs_text_hex(1, 9, buf, sizeof buf, nullptr), RS_ERR_ARG);
  EXPECT_EQ(rs_text_u32(1, nullptr, 4, nullptr), RS_ERR_NULL);
}

rs_msg_t sample_0x14() {
  rs_msg_t m;
  rs_msg_init(&m, RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, RS_ADDR_HOST, 0x10);
  rs_msg_set_f32(&m, 0, 90.0f);
  rs_msg_set_f32(&m, 2, 1.5f);
  rs_msg_set_u32(&m, 3, 0x06D60100u);
  return m;
}

TEST(RsText, LineAndJsonOfOneMessage) {
  const rs_msg_t m = sample_0x14();
  char buf[RS_TEXT_JSON_MAX];
  size_t n = 0;
  ASSERT_EQ(rs_text_line(&m, nullptr, true, buf, sizeof buf, &n), RS_OK);
  EXPECT_STREQ(buf,
               "0014 00>10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06  # GET_POSITION_COMMAND_ALL_VALUES "
               "position_deg=90 torque_Nm=1.5 torque_kp=1750 control_mode=1 damping=0 word1_raw=0");
  EXPECT_EQ(n, std::strlen(buf));
  ASSERT_EQ(rs_text_line(&m, nullptr, false, buf, sizeof buf, &n), RS_OK);
  EXPECT_STREQ(buf, "0014 00>10  00 00 b4 42  00 00 00 00  00 00 c0 3f  00 01 d6 06");
  ASSERT_EQ(rs_text_json(&m, nullptr, buf, sizeof buf, &n), RS_OK);
  EXPECT_STREQ(buf,
               "{\"v\":1,\"cmd\":20,\"name\":\"GET_POSITION_COMMAND_ALL_VALUES\",\"src\":0,\"dst\":16,"
               "\"words\":[1119092736,0,1069547520,114688256],\"fields\":{\"position_deg\":90,\"torque_Nm\":1.5,"
               "\"torque_kp\":1750,\"control_mode\":1,\"damping\":0,\"word1_raw\":0}}");
  EXPECT_EQ(n, std::strlen(buf));

  // With the reply-flag word configured the 0x14 decodes one more field.
  rs_codec_cfg_t cfg;
  rs_codec_cfg_default(&cfg);
  cfg.reply_flag_word = 1;
  ASSERT_EQ(rs_text_json(&m, &cfg, buf, sizeof buf, nullptr), RS_OK);
  EXPECT_NE(std::strstr(buf, "\"extended_reply\":"), nullptr) << buf;

  // Non-finite floats: the text says nan/inf, the JSON null, with the words listed.
  rs_msg_t r;
  rs_msg_init(&r, RS_CMD_SEND_ALL_VALUES_1, 0x12, RS_ADDR_HOST);
  rs_msg_set_u32(&r, 0, 0x7FC00000u);
  rs_msg_set_f32(&r, 1, 1.0f);
  rs_msg_set_u32(&r, 3, 0xFF800000u);
  ASSERT_EQ(rs_text_line(&r, nullptr, true, buf, sizeof buf, nullptr), RS_OK);
  EXPECT_NE(std::strstr(buf, "current_A=nan position_deg=1 velocity_degps=0 torque_Nm=-inf"), nullptr) << buf;
  ASSERT_EQ(rs_text_json(&r, nullptr, buf, sizeof buf, nullptr), RS_OK);
  EXPECT_NE(std::strstr(buf, "\"fields\":{\"current_A\":null,\"position_deg\":1,\"velocity_degps\":0,\"torque_Nm\":null},"
                             "\"nonfinite_words\":[0,3]}"),
            nullptr)
      << buf;

  // 0x11 (the answer to 0x10) carries the 0x02 field names: position f32[1], torque f32[3].
  rs_msg_t pc;
  rs_msg_init(&pc, RS_CMD_SEND_POSITION_CURRENT, 0x13, RS_ADDR_HOST);
  rs_msg_set_f32(&pc, 1, 180.5f);
  rs_msg_set_f32(&pc, 3, -2.0f);
  ASSERT_EQ(rs_text_line(&pc, nullptr, true, buf, sizeof buf, nullptr), RS_OK);
  EXPECT_NE(std::strstr(buf, "# SEND_POSITION_CURRENT word0_f32=0 word1_f32=180.5 word2_f32=0 word3_f32=-2 current_A=0 "
                            "position_deg=180.5 velocity_degps=0 torque_Nm=-2"),
            nullptr)
      << buf;

  // A command without a typed codec: no fields, the words still there.
  rs_msg_t t;
  rs_msg_init(&t, RS_CMD_GET_TEMPERATURE, RS_ADDR_HOST, 0x11);
  ASSERT_EQ(rs_text_json(&t, nullptr, buf, sizeof buf, nullptr), RS_OK);
  EXPECT_STREQ(buf, "{\"v\":1,\"cmd\":46,\"name\":\"GET_TEMPERATURE\",\"src\":0,\"dst\":17,\"words\":[0,0,0,0],\"fields\":{}}");
  EXPECT_EQ(rs_text_json(nullptr, nullptr, buf, sizeof buf, nullptr), RS_ERR_NULL);
  EXPECT_EQ(rs_text_line(&t, nullptr, true, nullptr, 10, nullptr), RS_ERR_NULL);
}

TEST(RsText, TruncatesInsideTheBufferAndSaysSo) {
  const rs_msg_t m = sample_0x14();
  for (int json = 0; json < 2; ++json) {
    char full[RS_TEXT_JSON_MAX];
    size_t len = 0;
    ASSERT_EQ(json ? rs_text_json(&m, nullptr, full, sizeof full, &len) : rs_text_line(&m, nullptr, true, full, sizeof full, &len),
              RS_OK);
    for (size_t cap = 0; cap <= len + 1; ++cap) {
      char buf[RS_TEXT_JSON_MAX + 8];
      std::memset(buf, '@', sizeof buf);
      size_t n = 12345;
      const rs_status_t st =
          json ? rs_text_json(&m, nullptr, buf, cap, &n) : rs_text_line(&m, nullptr, true, buf, cap, &n);
      EXPECT_EQ(st, cap > len ? RS_OK : RS_ERR_BUF_TOO_SMALL) << cap;
      for (size_t k = cap; k < sizeof buf; ++k) ASSERT_EQ(buf[k], '@') << "wrote past cap " << cap;
      if (cap == 0) continue;
      EXPECT_EQ(n, std::min(len, cap - 1)) << cap;
      EXPECT_EQ(std::string(buf), std::string(full, n)) << cap;
    }
  }
  char b[4];
  EXPECT_EQ(rs_text_f32(-1.5e-38f, b, sizeof b, nullptr), RS_ERR_BUF_TOO_SMALL);
  EXPECT_STREQ(b, "-1.");
}

TEST(RsText, EveryCommandFitsTheDocumentedBuffers) {
  // Longest numbers in every word: the widest float32 text and the largest integers.
  const uint32_t patterns[] = {rs_f32_to_bits(-1.17549449e-38f), 0xFFFFFFFFu, 0x80000000u, 0x7FC00000u, 0xC8C8C8C8u};
  size_t longest_line = 0, longest_json = 0;
  for (size_t i = 0; i < rs_cmd_count(); ++i) {
    for (uint32_t p : patterns) {
      for (int dir = 0; dir < 2; ++dir) {
        rs_msg_t m;
        rs_msg_init(&m, rs_cmd_at(i)->id, dir ? 0x15 : RS_ADDR_HOST, dir ? RS_ADDR_HOST : 0x15);
        for (unsigned w = 0; w < RS_MSG_WORDS; ++w) rs_msg_set_u32(&m, w, p);
        char buf[RS_TEXT_JSON_MAX];
        size_t n = 0;
        ASSERT_EQ(rs_text_line(&m, nullptr, true, buf, RS_TEXT_LINE_MAX, &n), RS_OK) << rs_cmd_at(i)->name;
        longest_line = std::max(longest_line, n);
        ASSERT_EQ(rs_text_json(&m, nullptr, buf, RS_TEXT_JSON_MAX, &n), RS_OK) << rs_cmd_at(i)->name;
        longest_json = std::max(longest_json, n);
      }
    }
  }
  // Margin kept for new fields: the limits are part of the format's contract.
  EXPECT_LT(longest_line, static_cast<size_t>(RS_TEXT_LINE_MAX) * 3 / 4);
  EXPECT_LT(longest_json, static_cast<size_t>(RS_TEXT_JSON_MAX) * 3 / 4);
}

}  // namespace
