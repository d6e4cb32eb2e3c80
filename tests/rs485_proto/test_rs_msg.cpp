// rs_msg: layout, typed views, command table, addresses, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "rs_test_util.h"

using rs_test::hex;
using rs_test::msg_from_hex;
using rs_test::msg_hex;
using rs_test::norm;

// Layout by hand: cmd 0x0214 little-endian "14 02", src 0x00, dst 0x13, then
// word 0 = 0x11223344 -> "44 33 22 11", word 1 = float 1.0 = 0x3F800000 ->
// "00 00 80 3f", int16[4] = -2 = 0xFFFE -> "fe ff", int16[5] = 0x0102 -> "02 01",
// word 3 = 0xA0B0C0D0 -> "d0 c0 b0 a0".
static const char *kLayoutVec =
    "14 02 00 13  44 33 22 11  00 00 80 3f  fe ff 02 01  d0 c0 b0 a0";

TEST(RsMsg, EncodeMatchesHandLayout) {
  rs_msg_t m;
  ASSERT_EQ(rs_msg_init(&m, 0x214, 0x00, 0x13), RS_OK);
  ASSERT_EQ(rs_msg_set_u32(&m, 0, 0x11223344u), RS_OK);
  ASSERT_EQ(rs_msg_set_f32(&m, 1, 1.0f), RS_OK);
  ASSERT_EQ(rs_msg_set_i16(&m, 4, -2), RS_OK);
  ASSERT_EQ(rs_msg_set_i16(&m, 5, 0x0102), RS_OK);
  ASSERT_EQ(rs_msg_set_u32(&m, 3, 0xA0B0C0D0u), RS_OK);
  EXPECT_EQ(msg_hex(m), norm(kLayoutVec));
}

TEST(RsMsg, DecodeMatchesHandLayout) {
  rs_msg_t m = msg_from_hex(kLayoutVec);
  EXPECT_EQ(m.cmd, 0x214);
  EXPECT_EQ(m.src, 0x00);
  EXPECT_EQ(m.dst, 0x13);
  uint32_t u = 0;
  float f = 0;
  int16_t h = 0;
  ASSERT_EQ(rs_msg_get_u32(&m, 0, &u), RS_OK);
  EXPECT_EQ(u, 0x11223344u);
  ASSERT_EQ(rs_msg_get_f32(&m, 1, &f), RS_OK);
  EXPECT_EQ(f, 1.0f);
  ASSERT_EQ(rs_msg_get_i16(&m, 4, &h), RS_OK);
  EXPECT_EQ(h, -2);
  ASSERT_EQ(rs_msg_get_i16(&m, 5, &h), RS_OK);
  EXPECT_EQ(h, 0x0102);
  ASSERT_EQ(rs_msg_get_u32(&m, 3, &u), RS_OK);
  EXPECT_EQ(u, 0xA0B0C0D0u);
  // int16 view of word 0: halves 0 and 1 are 0x3344 and 0x1122.
  ASSERT_EQ(rs_msg_get_i16(&m, 0, &h), RS_OK);
  EXPECT_EQ(h, 0x3344);
  ASSERT_EQ(rs_msg_get_i16(&m, 1, &h), RS_OK);
  EXPECT_EQ(h, 0x1122);
  EXPECT_EQ(m.data[0], 0x44);
}

TEST(RsMsg, HighCommandBitsSurvive) {
  // 0xFFFF is int16 -1 on the wire: kept as a pattern, rejected as unknown.
  rs_msg_t m = msg_from_hex("ff ff 00 10 00000000 00000000 00000000 00000000");
  EXPECT_EQ(m.cmd, 0xFFFF);
  EXPECT_EQ(rs_msg_validate(&m), RS_ERR_CMD_UNKNOWN);
}

TEST(RsMsg, BadArguments) {
  rs_msg_t m;
  uint8_t buf[RS_MSG_SIZE];
  uint32_t u = 7;
  EXPECT_EQ(rs_msg_init(nullptr, 1, 0, 0x10), RS_ERR_NULL);
  ASSERT_EQ(rs_msg_init(&m, 1, 0, 0x10), RS_OK);
  EXPECT_EQ(rs_msg_encode(&m, buf, RS_MSG_SIZE - 1), RS_ERR_BUF_TOO_SMALL);
  EXPECT_EQ(rs_msg_encode(nullptr, buf, sizeof buf), RS_ERR_NULL);
  EXPECT_EQ(rs_msg_decode(buf, RS_MSG_SIZE - 1, &m), RS_ERR_BUF_TOO_SMALL);
  EXPECT_EQ(rs_msg_decode(nullptr, RS_MSG_SIZE, &m), RS_ERR_NULL);
  EXPECT_EQ(rs_msg_get_u32(&m, 4, &u), RS_ERR_ARG);
  EXPECT_EQ(u, 7u);  // untouched on error
  EXPECT_EQ(rs_msg_set_u32(&m, 4, 1), RS_ERR_ARG);
  EXPECT_EQ(rs_msg_set_f32(&m, 4, 1.0f), RS_ERR_ARG);
  int16_t h = 5;
  EXPECT_EQ(rs_msg_get_i16(&m, 8, &h), RS_ERR_ARG);
  EXPECT_EQ(h, 5);
  EXPECT_EQ(rs_msg_set_i16(&m, 8, 1), RS_ERR_ARG);
  EXPECT_EQ(rs_msg_validate(nullptr), RS_ERR_NULL);
  EXPECT_FALSE(rs_msg_equal(&m, nullptr));
  EXPECT_STREQ(rs_status_name(RS_OK), "RS_OK");
  EXPECT_STREQ(rs_status_name(RS_ERR_ROUTE), "RS_ERR_ROUTE");
}

TEST(RsMsg, FloatBitsAreExact) {
  // A NaN with a payload must cross encode/decode bit-exactly (memcpy, no
  // float arithmetic on the way).
  const uint32_t nan_bits = 0x7FC01234u;
  rs_msg_t m;
  ASSERT_EQ(rs_msg_init(&m, 0x15, 0x10, 0x00), RS_OK);
  ASSERT_EQ(rs_msg_set_f32(&m, 2, rs_f32_from_bits(nan_bits)), RS_OK);
  uint32_t back = 0;
  ASSERT_EQ(rs_msg_get_u32(&m, 2, &back), RS_OK);
  EXPECT_EQ(back, nan_bits);
  EXPECT_EQ(rs_f32_to_bits(-0.0f), 0x80000000u);
}

TEST(RsMsg, FiniteCheck) {
  EXPECT_TRUE(rs_f32_is_finite(0.0f));
  EXPECT_TRUE(rs_f32_is_finite(std::numeric_limits<float>::max()));
  EXPECT_TRUE(rs_f32_is_finite(std::numeric_limits<float>::denorm_min()));
  EXPECT_FALSE(rs_f32_is_finite(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(rs_f32_is_finite(-std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(rs_f32_is_finite(std::numeric_limits<float>::quiet_NaN()));
  rs_msg_t m;
  ASSERT_EQ(rs_msg_init(&m, 0x15, 0x10, 0x00), RS_OK);
  ASSERT_EQ(rs_msg_set_f32(&m, 0, std::numeric_limits<float>::infinity()), RS_OK);
  ASSERT_EQ(rs_msg_set_f32(&m, 3, std::numeric_limits<float>::quiet_NaN()), RS_OK);
  ASSERT_EQ(rs_msg_set_f32(&m, 1, 1e38f), RS_OK);
  EXPECT_EQ(rs_msg_nonfinite_mask(&m, 0x0F), 0x09);
  EXPECT_EQ(rs_msg_nonfinite_mask(&m, 0x06), 0x00);  // only words asked for
}

// Every command ID listed in docs/protocol.md, by hand.
static const uint16_t kDocIds[] = {
    0x00, 0x01, 0x02, 0x03, 0x04, 0x09, 0x10, 0x11, 0x14, 0x15, 0x16, 0x17, 0x21, 0x24, 0x25,
    0x26, 0x27, 0x28, 0x29, 0x2A, 0x2E, 0x2F, 0x30, 0x33, 0x3E, 0x3F, 0x40, 0x41, 0x42, 0x43,
    0x44, 0x45, 0x200, 0x201, 0x202, 0x203, 0x204, 0x208, 0x209, 0x212, 0x213, 0x214, 0x215};

TEST(RsMsg, CommandTableComplete) {
  EXPECT_EQ(rs_cmd_count(), sizeof kDocIds / sizeof kDocIds[0]);
  std::set<std::string> names;
  for (size_t i = 0; i < rs_cmd_count(); ++i) {
    const rs_cmd_info_t *c = rs_cmd_at(i);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->id, kDocIds[i]) << "row " << i;  // sorted and complete
    ASSERT_NE(c->name, nullptr);
    EXPECT_TRUE(names.insert(c->name).second) << "duplicate name " << c->name;
    ASSERT_NE(c->source, nullptr);
    EXPECT_GT(std::strlen(c->source), 0u);
    EXPECT_EQ(rs_cmd_find(c->id), c);
    uint16_t id = 0xFFFF;
    ASSERT_EQ(rs_cmd_from_name(c->name, &id), RS_OK);
    EXPECT_EQ(id, c->id);
  }
  EXPECT_EQ(rs_cmd_at(rs_cmd_count()), nullptr);
}

TEST(RsMsg, CommandNames) {
  EXPECT_STREQ(rs_cmd_name(0x14), "GET_POSITION_COMMAND_ALL_VALUES");
  EXPECT_STREQ(rs_cmd_name(0x15), "SEND_ALL_VALUES_1");
  EXPECT_STREQ(rs_cmd_name(0x3F), "ACK");
  EXPECT_STREQ(rs_cmd_name(0x3E), "NACK");
  EXPECT_STREQ(rs_cmd_name(0x30), "REPORT_ERROR");
  EXPECT_STREQ(rs_cmd_name(0x204), "SWITCH_CONTROL_MODE_REPLY");
  EXPECT_STREQ(rs_cmd_name(0x214), "SEND_TORQUE_CONFIG_CONTROL_PARAM_1");
  EXPECT_STREQ(rs_cmd_name(0x12), "UNKNOWN");
  EXPECT_EQ(rs_cmd_find(0x12), nullptr);
  uint16_t id = 0;
  EXPECT_EQ(rs_cmd_from_name("ack", &id), RS_ERR_CMD_UNKNOWN);  // case-sensitive
  EXPECT_EQ(rs_cmd_from_name(nullptr, &id), RS_ERR_NULL);
}

TEST(RsMsg, AddressSet) {
  int host = 0, joints = 0, fingers = 0;
  for (unsigned a = 0; a < 256; ++a) {
    const uint8_t b = static_cast<uint8_t>(a);
    host += rs_addr_is_host(b);
    joints += rs_addr_is_joint(b);
    fingers += rs_addr_is_finger(b);
    EXPECT_EQ(rs_addr_is_valid(b), a == 0 || (a >= 0x10 && a <= 0x18)) << a;
  }
  EXPECT_EQ(host, 1);
  EXPECT_EQ(joints, 6);
  EXPECT_EQ(fingers, 3);
  uint8_t addr = 0;
  ASSERT_EQ(rs_joint_addr(5, &addr), RS_OK);
  EXPECT_EQ(addr, 0x15);
  EXPECT_EQ(rs_joint_addr(6, &addr), RS_ERR_ARG);
}

static rs_status_t validate_hex(const char *s) {
  rs_msg_t m = msg_from_hex(s);
  return rs_msg_validate(&m);
}

TEST(RsMsg, ValidationErrors) {
  EXPECT_EQ(validate_hex(("14 00 00 10" "00000000000000000000000000000000")), RS_OK);
  EXPECT_EQ(validate_hex(("12 00 00 10" "00000000000000000000000000000000")),
            RS_ERR_CMD_UNKNOWN);
  EXPECT_EQ(validate_hex(("14 00 01 10" "00000000000000000000000000000000")),
            RS_ERR_ADDR_SRC);
  EXPECT_EQ(validate_hex(("14 00 00 19" "00000000000000000000000000000000")),
            RS_ERR_ADDR_DST);
  EXPECT_EQ(validate_hex(("21 00 10 11" "00000000000000000000000000000000")),
            RS_ERR_ROUTE);  // actuator to actuator
  EXPECT_EQ(validate_hex(("21 00 00 00" "00000000000000000000000000000000")),
            RS_ERR_ROUTE);  // host to host
  EXPECT_EQ(validate_hex(("14 00 10 00" "00000000000000000000000000000000")),
            RS_ERR_DIRECTION);  // a command sent by an actuator
  EXPECT_EQ(validate_hex(("15 00 00 10" "00000000000000000000000000000000")),
            RS_ERR_DIRECTION);  // a reply sent by the host
  EXPECT_EQ(validate_hex(("21 00 10 00" "00000000000000000000000000000000")), RS_OK);
  EXPECT_EQ(validate_hex(("21 00 00 18" "00000000000000000000000000000000")), RS_OK);
}

// Exhaustive: the number of plausible headers per command is fixed by the
// allowed set: 9 actuators one way (directed) or both ways (either).
TEST(RsMsg, PlausibleHeaderCountExhaustive) {
  size_t total = 0;
  for (size_t i = 0; i < rs_cmd_count(); ++i) {
    const rs_cmd_info_t *c = rs_cmd_at(i);
    size_t ok = 0;
    rs_msg_t m;
    ASSERT_EQ(rs_msg_init(&m, c->id, 0, 0), RS_OK);
    for (unsigned s = 0; s < 256; ++s) {
      for (unsigned d = 0; d < 256; ++d) {
        m.src = static_cast<uint8_t>(s);
        m.dst = static_cast<uint8_t>(d);
        ok += rs_msg_validate(&m) == RS_OK;
      }
    }
    EXPECT_EQ(ok, c->dir == RS_DIR_EITHER ? 18u : 9u) << c->name;
    total += ok;
  }
  // 40 directed commands x 9 + 3 either-way x 18 = 414 of 2^32 headers.
  EXPECT_EQ(total, 414u);
}

TEST(RsMsg, EqualComparesEveryByte) {
  rs_msg_t a = msg_from_hex(kLayoutVec);
  for (size_t i = 0; i < RS_MSG_SIZE; ++i) {
    auto v = hex(kLayoutVec);
    v[i] ^= 0x01;
    rs_msg_t b;
    ASSERT_EQ(rs_msg_decode(v.data(), v.size(), &b), RS_OK);
    EXPECT_FALSE(rs_msg_equal(&a, &b)) << "byte " << i;
  }
  rs_msg_t c = a;
  EXPECT_TRUE(rs_msg_equal(&a, &c));
}
