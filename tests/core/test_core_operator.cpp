// Operator module: the profile's CRC-8 against an independent bit-serial reference,
// every encoder's bytes, and the enable / e-stop state machine (every transition and
// the reason each stop carries, re-arm, the input's age, the configuration's bounds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

extern "C" {
#include "jaco/operator.h"
}

namespace {

constexpr int64_t kMs = 1000000;

// CRC-8 SAE J1850 as a shift register fed one message bit at a time (the
// polynomial division itself), not the byte-wise form of the module.
uint8_t ref_crc8(const std::vector<uint8_t> &msg) {
  uint8_t reg = 0xFF;
  for (uint8_t byte : msg) {
    for (int bit = 7; bit >= 0; --bit) {
      const unsigned in = (byte >> bit) & 1u;
      const unsigned top = (reg >> 7) & 1u;
      reg = static_cast<uint8_t>(reg << 1);
      if (top ^ in) reg ^= 0x1D;
    }
  }
  return static_cast<uint8_t>(reg ^ 0xFF);
}

std::vector<uint8_t> e2e_message(uint32_t id, const uint8_t *data, size_t n) {
  std::vector<uint8_t> m(n + 2);
  m[0] = static_cast<uint8_t>(id & 0xFF);
  m[1] = static_cast<uint8_t>((id >> 8) & 0xFF);
  for (size_t i = 0; i < n; ++i) m[2 + i] = data[i];
  return m;
}

bool sealed_ok(const jc_can_frame &f) {
  return f.len == 8 && f.data[7] == ref_crc8(e2e_message(f.id, f.data, 7));
}

int16_t i16(const jc_can_frame &f, int at) {
  return static_cast<int16_t>(static_cast<uint16_t>(f.data[at] | (f.data[at + 1] << 8)));
}

TEST(OperatorCrc, ReferenceHasThePublishedCheckValue) {
  const char *s = "123456789";
  EXPECT_EQ(ref_crc8(std::vector<uint8_t>(s, s + 9)), 0x4B);
}

TEST(OperatorCrc, CheckValueThroughTheDataId) {
  // The data ID is the first two bytes of the message: "12" as a little-endian id.
  const uint8_t rest[] = {'3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(jc_op_crc8(0x3231u, rest, 7), 0x4B);
}

TEST(OperatorCrc, MatchesTheReferenceOnRandomFrames) {
  std::mt19937 rng(13);
  for (int k = 0; k < 2000; ++k) {
    const uint32_t id = rng() & 0x7FFu;
    const size_t n = rng() % 9;
    uint8_t d[8];
    for (auto &b : d) b = static_cast<uint8_t>(rng());
    ASSERT_EQ(jc_op_crc8(id, d, n), ref_crc8(e2e_message(id, d, n))) << "id " << id << " n " << n;
  }
}

TEST(OperatorCrc, DataIdChangesTheCrc) {
  const uint8_t d[7] = {1, 0, 0, 0, 0, 0, 7};
  EXPECT_NE(jc_op_crc8(0x190, d, 7), jc_op_crc8(0x191, d, 7));
  EXPECT_NE(jc_op_crc8(0x190, d, 7), jc_op_crc8(0x290, d, 7));
  EXPECT_NE(jc_op_crc8(0x190, d, 7), jc_op_crc8(0x590, d, 7));  // the high byte counts too
  EXPECT_EQ(jc_op_crc8(0x190, d, 7), ref_crc8(e2e_message(0x190, d, 7)));
}

TEST(OperatorCrc, NoMoreThanEightBytes) {
  const uint8_t d[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  EXPECT_EQ(jc_op_crc8(0x123, d, 9), jc_op_crc8(0x123, d, 8));
}

TEST(OperatorCrc, SealWritesCounterAndCrc) {
  jc_can_frame f{};
  f.id = 0x190;
  f.len = 3;
  f.data[0] = 0xAB;
  jc_op_seal(&f, 0x42);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[6], 0x42);
  EXPECT_TRUE(sealed_ok(f));
}

// ---- encoders

TEST(OperatorEncode, Heartbeat) {
  jc_can_frame f;
  std::memset(&f, 0xEE, sizeof f);
  jc_op_encode_heartbeat(&f, 0x10, JC_OP_NMT_OPERATIONAL);
  EXPECT_EQ(f.id, 0x710u);
  EXPECT_EQ(f.len, 1);
  EXPECT_EQ(f.data[0], 0x05);
  for (int i = 1; i < 8; ++i) EXPECT_EQ(f.data[i], 0);
  jc_op_encode_heartbeat(&f, 0x7F, JC_OP_NMT_PRE_OPERATIONAL);
  EXPECT_EQ(f.id, 0x77Fu);
  EXPECT_EQ(f.data[0], 0x7F);
}

TEST(OperatorEncode, PendantSafety) {
  jc_can_frame f;
  jc_op_pendant_safety s{JC_OP_SWITCH_ENABLED, 1, 0xA55A};
  jc_op_encode_pendant_safety(&f, 0x10, &s, 7);
  EXPECT_EQ(f.id, 0x190u);
  const uint8_t want[7] = {0x01, 0x01, 0x5A, 0xA5, 0x00, 0x00, 0x07};
  EXPECT_EQ(std::memcmp(f.data, want, 7), 0);
  EXPECT_TRUE(sealed_ok(f));
  // The worked example of docs/can-profile.md.
  jc_op_pendant_safety e{JC_OP_SWITCH_ENABLED, 0, 0x0001};
  jc_op_encode_pendant_safety(&f, 0x10, &e, 0x2A);
  const uint8_t ex[8] = {0x01, 0x00, 0x01, 0x00, 0x00, 0x00, 0x2A, 0xAF};
  EXPECT_EQ(std::memcmp(f.data, ex, 8), 0) << "crc " << int(f.data[7]);
}

TEST(OperatorEncode, PendantAxesAndTheirClamp) {
  const int16_t axes[6] = {350, -350, 1, 400, -32768, -2};
  jc_can_frame f;
  jc_op_encode_pendant_axes(&f, 0x10, false, axes, 200);
  EXPECT_EQ(f.id, 0x290u);
  const uint8_t lin[7] = {0x5E, 0x01, 0xA2, 0xFE, 0x01, 0x00, 200};
  EXPECT_EQ(std::memcmp(f.data, lin, 7), 0);
  EXPECT_TRUE(sealed_ok(f));
  jc_op_encode_pendant_axes(&f, 0x10, true, axes, 201);
  EXPECT_EQ(f.id, 0x390u);
  EXPECT_EQ(i16(f, 0), 350);
  EXPECT_EQ(i16(f, 2), -350);
  EXPECT_EQ(i16(f, 4), -2);
  EXPECT_EQ(f.data[6], 201);
  EXPECT_TRUE(sealed_ok(f));
}

TEST(OperatorEncode, ControllerStatus) {
  jc_op_ctrl_status s{JC_STATE_RUNNING, 0, JC_OP_STATE_ENABLED, JC_REASON_OP_ENABLE_RELEASED & 0xFF,
                      JC_OP_CTRL_PERMIT | JC_OP_CTRL_TORQUE, 3};
  jc_can_frame f;
  jc_op_encode_ctrl_status(&f, 0x01, &s, 9);
  EXPECT_EQ(f.id, 0x181u);
  const uint8_t want[7] = {4, 0, 4, 100, 0x03, 3, 9};
  EXPECT_EQ(std::memcmp(f.data, want, 7), 0);
  EXPECT_TRUE(sealed_ok(f));
}

TEST(OperatorEncode, Joints) {
  const double d2r = M_PI / 180.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double q[6] = {0.0, 90.0 * d2r, -180.0 * d2r, 180.0 * d2r, 725.0 * d2r, nan};
  const double tau[6] = {1.234, -1.236, 400.0, -400.0, inf, -0.004};
  jc_can_frame f[3];
  jc_op_encode_joints(f, 0x01, q, tau);
  EXPECT_EQ(f[0].id, 0x281u);
  EXPECT_EQ(f[1].id, 0x381u);
  EXPECT_EQ(f[2].id, 0x481u);
  for (auto &x : f) EXPECT_EQ(x.len, 8);
  EXPECT_EQ(i16(f[0], 0), 0);
  EXPECT_EQ(i16(f[0], 2), 9000);
  EXPECT_EQ(i16(f[0], 4), -18000);
  EXPECT_EQ(i16(f[0], 6), -18000);  // +180 is -180 on the circle: [-180, 180)
  EXPECT_EQ(i16(f[1], 0), 500);     // two turns and 5 deg
  EXPECT_EQ(i16(f[1], 2), INT16_MIN);
  EXPECT_EQ(i16(f[1], 4), 123);
  EXPECT_EQ(i16(f[1], 6), -124);
  EXPECT_EQ(i16(f[2], 0), 32767);
  EXPECT_EQ(i16(f[2], 2), -32767);  // INT16_MIN stays the marker of a value not sent
  EXPECT_EQ(i16(f[2], 4), INT16_MIN);
  EXPECT_EQ(i16(f[2], 6), 0);

  // Just below +180 rounds to 18000 and is sent as -18000; huge values as the marker.
  const double q2[6] = {179.996 * d2r, -179.996 * d2r, 1e300, -1e300, -540.0 * d2r, 359.0 * d2r};
  const double tau0[6] = {0, 0, 0, 0, 0, 0};
  jc_op_encode_joints(f, 0x01, q2, tau0);
  EXPECT_EQ(i16(f[0], 0), -18000);
  EXPECT_EQ(i16(f[0], 2), -18000);
  EXPECT_EQ(i16(f[0], 4), INT16_MIN);
  EXPECT_EQ(i16(f[0], 6), INT16_MIN);
  EXPECT_EQ(i16(f[1], 0), -18000);
  EXPECT_EQ(i16(f[1], 2), -100);
}

TEST(OperatorEncode, EmcyCodes) {
  struct Row {
    jc_reason r;
    uint16_t code;
  };
  const Row rows[] = {
      {JC_REASON_NONE, 0x0000},
      {JC_REASON_OP_REARMED, 0x0000},
      {JC_REASON_OP_HEARTBEAT_TIMEOUT, 0x8130},
      {JC_REASON_OP_SAFETY_TIMEOUT, 0x8130},
      {JC_REASON_OP_BUS_OFF, 0x8140},
      {JC_REASON_OP_COUNTER, 0x8200},
      {JC_REASON_OP_CRC, 0x8200},
      {JC_REASON_OP_FRAME, 0x8200},
      {JC_REASON_OP_PENDANT_STATE, 0x8100},
      {JC_REASON_OP_ENABLE_RELEASED, 0xFF64},
      {JC_REASON_OP_PANIC, 0xFF65},
      {JC_REASON_OP_ESTOP, 0xFF66},
      {JC_REASON_OP_NOT_ENABLED, 0xFF6F},
      {JC_REASON_COMM_LOSS, 0x1000},
      {JC_REASON_POSITION_LIMIT, 0x1000},
      {JC_REASON_STOP_REQUEST, 0x1000},
  };
  for (const Row &r : rows) EXPECT_EQ(jc_op_emcy_code(r.r), r.code) << jc_reason_name(r.r);
}

TEST(OperatorEncode, EmcyBytes) {
  jc_can_frame f;
  jc_op_encode_emcy(&f, 0x01, JC_REASON_OP_CRC, 0, JC_STATE_STOPPING, 3);
  EXPECT_EQ(f.id, 0x081u);
  const uint8_t crc[7] = {0x00, 0x82, 0x11, 106, 0, 5, 3};
  EXPECT_EQ(std::memcmp(f.data, crc, 7), 0);
  EXPECT_TRUE(sealed_ok(f));
  jc_op_encode_emcy(&f, 0x01, JC_REASON_COMM_LOSS, 4, JC_STATE_FAULT, 4);
  const uint8_t arm[7] = {0x00, 0x10, 0x01, 40, 4, 7, 4};
  EXPECT_EQ(std::memcmp(f.data, arm, 7), 0);
  jc_op_encode_emcy(&f, 0x01, JC_REASON_OP_ESTOP, 0, JC_STATE_STOPPING, 5);
  const uint8_t es[7] = {0x66, 0xFF, 0x01, 102, 0, 5, 5};
  EXPECT_EQ(std::memcmp(f.data, es, 7), 0);
  jc_op_encode_emcy(&f, 0x01, JC_REASON_OP_HEARTBEAT_TIMEOUT, 0, JC_STATE_STOPPING, 6);
  EXPECT_EQ(f.data[2], 0x11);  // communication + generic
  jc_op_encode_emcy(&f, 0x01, JC_REASON_NONE, 0, JC_STATE_INIT, 7);
  const uint8_t reset[7] = {0, 0, 0, 0, 0, 0, 7};
  EXPECT_EQ(std::memcmp(f.data, reset, 7), 0);
  EXPECT_TRUE(sealed_ok(f));
}

TEST(OperatorNames, States) {
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_OFF), "OFF");
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_WAIT), "WAIT");
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_DISARMED), "DISARMED");
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_ARMED), "ARMED");
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_ENABLED), "ENABLED");
  EXPECT_STREQ(jc_op_state_name(JC_OP_STATE_LATCHED), "LATCHED");
  EXPECT_STREQ(jc_op_state_name(static_cast<jc_op_state>(99)), "?");
}

// ---- configuration

TEST(OperatorCfg, DefaultsAndEveryBound) {
  jc_op_cfg d;
  jc_op_cfg_default(&d);
  EXPECT_EQ(d.controller_node, 1);
  EXPECT_EQ(d.pendant_node, 0x10);
  EXPECT_EQ(d.heartbeat_timeout_ns, 25 * kMs);
  EXPECT_EQ(d.safety_timeout_ns, 25 * kMs);
  EXPECT_EQ(d.input_max_age_ns, 50 * kMs);
  EXPECT_EQ(d.max_counter_step, 1);
  EXPECT_EQ(jc_op_cfg_check(&d), nullptr);
  EXPECT_STREQ(jc_op_cfg_check(nullptr), "cfg");

  auto check = [&](auto set) {
    jc_op_cfg c = d;
    set(c);
    const char *r = jc_op_cfg_check(&c);
    return r ? std::string(r) : std::string();
  };
  EXPECT_EQ(check([](jc_op_cfg &c) { c.controller_node = 0; }), "controller_node");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.controller_node = 128; }), "controller_node");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.controller_node = 127; }), "");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.pendant_node = 0; }), "pendant_node");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.pendant_node = 128; }), "pendant_node");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.pendant_node = 1; }), "pendant_node");  // the controller's
  EXPECT_EQ(check([](jc_op_cfg &c) { c.pendant_node = 127; }), "");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.pendant_node = 1; c.controller_node = 2; }), "");
  struct Field {
    int64_t jc_op_cfg::*m;
    const char *name;
  };
  const Field fields[] = {{&jc_op_cfg::heartbeat_timeout_ns, "heartbeat_timeout"},
                          {&jc_op_cfg::safety_timeout_ns, "safety_timeout"},
                          {&jc_op_cfg::input_max_age_ns, "input_max_age"}};
  for (const Field &fl : fields) {
    EXPECT_EQ(check([&](jc_op_cfg &c) { c.*fl.m = 1 * kMs - 1; }), fl.name);
    EXPECT_EQ(check([&](jc_op_cfg &c) { c.*fl.m = 1 * kMs; }), "");
    EXPECT_EQ(check([&](jc_op_cfg &c) { c.*fl.m = 10000 * kMs; }), "");
    EXPECT_EQ(check([&](jc_op_cfg &c) { c.*fl.m = 10000 * kMs + 1; }), fl.name);
    EXPECT_EQ(check([&](jc_op_cfg &c) { c.*fl.m = -25 * kMs; }), fl.name);
  }
  EXPECT_EQ(check([](jc_op_cfg &c) { c.max_counter_step = 0; }), "max_counter_step");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.max_counter_step = 128; }), "max_counter_step");
  EXPECT_EQ(check([](jc_op_cfg &c) { c.max_counter_step = 127; }), "");
}

// ---- the state machine

// A pendant on the bus: its own counter per counted identifier, frames handed to
// the machine with the fixture's clock.
class OperatorFsm : public ::testing::Test {
 protected:
  void SetUp() override { start(); }
  void start(uint8_t max_step = 1) {
    jc_op_cfg_default(&cfg);
    cfg.max_counter_step = max_step;
    ASSERT_EQ(jc_op_cfg_check(&cfg), nullptr);
    jc_op_init(&op, &cfg);
    t = 0;
    cnt_safety = cnt_lin = cnt_rot = 0;
  }

  void deliver(const jc_can_frame &f) { jc_op_frame(&op, &f, t); }
  void hb(uint8_t nmt = JC_OP_NMT_OPERATIONAL, uint8_t node = 0x10) {
    jc_can_frame f;
    jc_op_encode_heartbeat(&f, node, nmt);
    deliver(f);
  }
  jc_can_frame safety_frame(uint8_t sw, bool estop = false, uint16_t buttons = 0) {
    jc_op_pendant_safety s{sw, static_cast<uint8_t>(estop ? 1 : 0), buttons};
    jc_can_frame f;
    jc_op_encode_pendant_safety(&f, 0x10, &s, cnt_safety++);
    return f;
  }
  void safety(uint8_t sw, bool estop = false, uint16_t buttons = 0) { deliver(safety_frame(sw, estop, buttons)); }
  void axes(const int16_t a[6]) {
    jc_can_frame f;
    jc_op_encode_pendant_axes(&f, 0x10, false, a, cnt_lin++);
    deliver(f);
    jc_op_encode_pendant_axes(&f, 0x10, true, a, cnt_rot++);
    deliver(f);
  }
  // One pendant period: heartbeat and safety frame, then the cycle's update.
  void tick(uint8_t sw, bool estop = false) {
    hb();
    safety(sw, estop);
    jc_op_update(&op, t);
    t += 10 * kMs;
  }
  // Silence on the bus for dt: the cycle updates every 2 ms.
  void silence(int64_t dt) {
    for (int64_t end = t + dt; t < end;) {
      t += 2 * kMs;
      jc_op_update(&op, t);
    }
  }
  void enable() {
    tick(JC_OP_SWITCH_RELEASED);
    ASSERT_EQ(op.state, JC_OP_STATE_ARMED);
    tick(JC_OP_SWITCH_ENABLED);
    ASSERT_EQ(op.state, JC_OP_STATE_ENABLED);
    ASSERT_TRUE(jc_op_permit(&op));
    ASSERT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  }
  // The stop must be reported exactly once, with this reason.
  void expect_stop(jc_reason why, jc_op_state now) {
    EXPECT_FALSE(jc_op_permit(&op));
    EXPECT_EQ(op.state, now) << jc_op_state_name(op.state);
    EXPECT_EQ(op.reason, why) << jc_reason_name(op.reason);
    EXPECT_EQ(jc_op_take_stop(&op), why) << jc_reason_name(why);
    EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  }
  // Re-arm only by released, then enabled.
  void expect_rearm_needs_release() {
    tick(JC_OP_SWITCH_ENABLED);
    EXPECT_FALSE(jc_op_permit(&op)) << jc_op_state_name(op.state);
    tick(JC_OP_SWITCH_ENABLED);
    EXPECT_FALSE(jc_op_permit(&op)) << jc_op_state_name(op.state);
    tick(JC_OP_SWITCH_RELEASED);
    EXPECT_EQ(op.state, JC_OP_STATE_ARMED);
    EXPECT_FALSE(jc_op_permit(&op));
    tick(JC_OP_SWITCH_ENABLED);
    EXPECT_TRUE(jc_op_permit(&op));
    EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  }

  jc_op_cfg cfg{};
  jc_operator op{};
  int64_t t = 0;
  uint8_t cnt_safety = 0, cnt_lin = 0, cnt_rot = 0;
};

TEST_F(OperatorFsm, StartsWaitingWithNothingPending) {
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  EXPECT_FALSE(jc_op_permit(&op));
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  EXPECT_EQ(op.reason, JC_REASON_NONE);
  jc_op_update(&op, 1000 * kMs);  // nothing seen: no timeout either
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  EXPECT_EQ(op.counters.timeouts, 0u);
}

TEST_F(OperatorFsm, NeedsHeartbeatAndSafetyFrame) {
  safety(JC_OP_SWITCH_RELEASED);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  hb();
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);  // alive now, but the switch is read from the next frame
  safety(JC_OP_SWITCH_RELEASED);
  EXPECT_EQ(op.state, JC_OP_STATE_ARMED);
  safety(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_ENABLED);
  EXPECT_TRUE(jc_op_permit(&op));
}

TEST_F(OperatorFsm, EnabledAtStartIsNotAPermit) {
  tick(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, PanicAtStartIsNotAPermit) {
  tick(JC_OP_SWITCH_PANIC);
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  tick(JC_OP_SWITCH_ENABLED);  // 3 -> 2 must not enable
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, ReleasedStops) {
  enable();
  tick(JC_OP_SWITCH_ENABLED);
  EXPECT_TRUE(jc_op_permit(&op));
  tick(JC_OP_SWITCH_RELEASED);
  expect_stop(JC_REASON_OP_ENABLE_RELEASED, JC_OP_STATE_ARMED);
  EXPECT_EQ(op.counters.stops, 1u);
  tick(JC_OP_SWITCH_ENABLED);  // released was seen: enabling again is the re-arm
  EXPECT_TRUE(jc_op_permit(&op));
}

TEST_F(OperatorFsm, PanicStops) {
  enable();
  tick(JC_OP_SWITCH_PANIC);
  expect_stop(JC_REASON_OP_PANIC, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, ArmedThenPanicNeedsReleaseAgain) {
  tick(JC_OP_SWITCH_RELEASED);
  ASSERT_EQ(op.state, JC_OP_STATE_ARMED);
  tick(JC_OP_SWITCH_PANIC);  // squeezed through position 2 between two frames
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);  // no permit was withdrawn
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, EstopLatchesUntilReleased) {
  enable();
  tick(JC_OP_SWITCH_ENABLED, true);
  expect_stop(JC_REASON_OP_ESTOP, JC_OP_STATE_LATCHED);
  EXPECT_TRUE(op.estop);
  for (int i = 0; i < 5; ++i) tick(JC_OP_SWITCH_RELEASED, true);
  tick(JC_OP_SWITCH_ENABLED, true);
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  hb(JC_OP_NMT_PRE_OPERATIONAL);
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  jc_op_bus(&op, JC_OP_BUS_OFF, t);
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  jc_op_bus(&op, JC_OP_BUS_ACTIVE, t);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);  // one stop, not one per event
  EXPECT_EQ(op.reason, JC_REASON_OP_ESTOP);
  tick(JC_OP_SWITCH_ENABLED, true);
  tick(JC_OP_SWITCH_ENABLED, false);  // e-stop released, switch held: no permit
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.stops, 1u);
}

TEST_F(OperatorFsm, EstopWhileNotEnabledLatchesToo) {
  tick(JC_OP_SWITCH_RELEASED);
  tick(JC_OP_SWITCH_RELEASED, true);
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  EXPECT_EQ(op.reason, JC_REASON_NONE);
  tick(JC_OP_SWITCH_RELEASED);  // released with the switch released: armed in one frame
  EXPECT_EQ(op.state, JC_OP_STATE_ARMED);
}

TEST_F(OperatorFsm, EstopLatchSurvivesASilentPendant) {
  enable();
  tick(JC_OP_SWITCH_ENABLED, true);
  expect_stop(JC_REASON_OP_ESTOP, JC_OP_STATE_LATCHED);
  silence(200 * kMs);  // the pendant falls silent with the e-stop pressed
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  EXPECT_EQ(op.counters.timeouts, 2u);  // heartbeat and safety, once each
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  hb();
  jc_op_update(&op, t);
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);  // a heartbeat alone does not unlatch
  tick(JC_OP_SWITCH_ENABLED, false);
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, EstopReleasedWithoutHeartbeatWaits) {
  enable();
  tick(JC_OP_SWITCH_ENABLED, true);
  expect_stop(JC_REASON_OP_ESTOP, JC_OP_STATE_LATCHED);
  silence(100 * kMs);
  safety(JC_OP_SWITCH_RELEASED);  // released, but no heartbeat: not alive
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  safety(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  hb();
  safety(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
}

TEST_F(OperatorFsm, HeartbeatTimeout) {
  enable();
  hb();
  const int64_t last_hb = t;
  // Safety frames go on, the heartbeat stops.
  for (; t - last_hb <= 25 * kMs; t += kMs) {
    if ((t - last_hb) % (10 * kMs) == 0) safety(JC_OP_SWITCH_ENABLED);
    jc_op_update(&op, t);
    ASSERT_TRUE(jc_op_permit(&op)) << "at " << (t - last_hb) << " ns";  // 25 ms is still in time
  }
  jc_op_update(&op, last_hb + 25 * kMs + 1);
  expect_stop(JC_REASON_OP_HEARTBEAT_TIMEOUT, JC_OP_STATE_WAIT);
  EXPECT_EQ(op.counters.timeouts, 1u);
  safety(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  expect_rearm_needs_release();
}

// Every withdrawal keeps when its cause happened (the reaction time starts there): the
// frame's arrival, the timeout's deadline, the bus report; the latch keeps its frame's.
TEST_F(OperatorFsm, EachStopKeepsWhenItsCauseHappened) {
  enable();
  const int64_t t_release = t;
  tick(JC_OP_SWITCH_RELEASED);
  EXPECT_EQ(op.pending_t_ns, t_release);
  expect_stop(JC_REASON_OP_ENABLE_RELEASED, JC_OP_STATE_ARMED);

  tick(JC_OP_SWITCH_ENABLED);
  ASSERT_TRUE(jc_op_permit(&op));
  const int64_t last_frames = t - 10 * kMs;
  silence(40 * kMs);
  EXPECT_EQ(op.pending_t_ns, last_frames + 25 * kMs) << "the heartbeat's deadline, not the update's time";
  expect_stop(JC_REASON_OP_HEARTBEAT_TIMEOUT, JC_OP_STATE_WAIT);

  expect_rearm_needs_release();
  const int64_t t_off = t + 3 * kMs;
  jc_op_bus(&op, JC_OP_BUS_OFF, t_off);
  EXPECT_EQ(op.pending_t_ns, t_off);
  expect_stop(JC_REASON_OP_BUS_OFF, JC_OP_STATE_WAIT);

  jc_op_bus(&op, JC_OP_BUS_ACTIVE, t);
  tick(JC_OP_SWITCH_RELEASED);
  tick(JC_OP_SWITCH_RELEASED);
  ASSERT_EQ(op.state, JC_OP_STATE_ARMED);
  const int64_t t_press = t;
  tick(JC_OP_SWITCH_RELEASED, true);  // not enabled: a latch, no withdrawal
  EXPECT_EQ(op.state, JC_OP_STATE_LATCHED);
  EXPECT_EQ(op.latched_t_ns, t_press);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  tick(JC_OP_SWITCH_RELEASED, true);  // still pressed: the latch keeps its first frame
  EXPECT_EQ(op.latched_t_ns, t_press);
}

TEST_F(OperatorFsm, SafetyTimeout) {
  enable();
  const int64_t last = t - 10 * kMs;  // the last tick's safety frame
  for (; t - last <= 25 * kMs; t += kMs) {
    if ((t - last) % (10 * kMs) == 0) hb();
    jc_op_update(&op, t);
    ASSERT_TRUE(jc_op_permit(&op));
  }
  jc_op_update(&op, last + 25 * kMs + 1);
  expect_stop(JC_REASON_OP_SAFETY_TIMEOUT, JC_OP_STATE_WAIT);
  // The pendant went on counting while its frames were lost: no counter error.
  cnt_safety = static_cast<uint8_t>(cnt_safety + 17);
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.counter_errors, 0u);
}

TEST_F(OperatorFsm, CounterRepeat) {
  enable();
  cnt_safety--;
  tick(JC_OP_SWITCH_ENABLED);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
  EXPECT_EQ(op.counters.counter_errors, 1u);
  expect_rearm_needs_release();  // resynchronised: one error, not one per frame
  EXPECT_EQ(op.counters.counter_errors, 1u);
}

TEST_F(OperatorFsm, CounterSkip) {
  enable();
  cnt_safety++;
  tick(JC_OP_SWITCH_ENABLED);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.counter_errors, 1u);
}

TEST_F(OperatorFsm, CounterBackwards) {
  enable();
  cnt_safety = static_cast<uint8_t>(cnt_safety - 5);
  tick(JC_OP_SWITCH_ENABLED);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
}

TEST_F(OperatorFsm, CounterWraps) {
  cnt_safety = 250;
  enable();
  for (int i = 0; i < 10; ++i) tick(JC_OP_SWITCH_ENABLED);  // 252 .. 255, 0 .. 5
  EXPECT_TRUE(jc_op_permit(&op));
  EXPECT_EQ(op.last_counter[0], 5);
  EXPECT_EQ(op.counters.counter_errors, 0u);
}

TEST_F(OperatorFsm, MaxCounterStepAllowsGaps) {
  start(3);
  enable();
  cnt_safety = static_cast<uint8_t>(cnt_safety + 2);  // a step of 3
  tick(JC_OP_SWITCH_ENABLED);
  EXPECT_TRUE(jc_op_permit(&op));
  cnt_safety = static_cast<uint8_t>(cnt_safety + 1);  // 2
  tick(JC_OP_SWITCH_ENABLED);
  EXPECT_TRUE(jc_op_permit(&op));
  cnt_safety = static_cast<uint8_t>(cnt_safety + 3);  // 4: too many lost
  tick(JC_OP_SWITCH_ENABLED);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  cnt_safety--;  // a repeat is never a step
  tick(JC_OP_SWITCH_ENABLED);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
}

TEST_F(OperatorFsm, AxesCountersAreTheirOwn) {
  enable();
  const int16_t a[6] = {1, 2, 3, 4, 5, 6};
  cnt_lin = 100;
  cnt_rot = 200;
  for (int i = 0; i < 3; ++i) {
    axes(a);
    tick(JC_OP_SWITCH_ENABLED);
  }
  EXPECT_TRUE(jc_op_permit(&op));
  cnt_rot--;
  axes(a);
  expect_stop(JC_REASON_OP_COUNTER, JC_OP_STATE_DISARMED);
}

TEST_F(OperatorFsm, CrcErrorStopsAndTheFrameIsNotUsed) {
  enable();
  hb();
  jc_can_frame f = safety_frame(JC_OP_SWITCH_ENABLED, true);
  f.data[7] ^= 0x01;
  deliver(f);
  expect_stop(JC_REASON_OP_CRC, JC_OP_STATE_DISARMED);
  EXPECT_FALSE(op.estop);  // a corrupted frame's e-stop bit is not read
  EXPECT_EQ(op.counters.crc_errors, 1u);
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.counter_errors, 0u);  // one error per fault
}

TEST_F(OperatorFsm, CrcCoversEveryByte) {
  enable();
  for (int byte = 0; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      hb();
      jc_can_frame f = safety_frame(JC_OP_SWITCH_ENABLED);
      f.data[byte] ^= static_cast<uint8_t>(1u << bit);
      const uint32_t before = op.counters.crc_errors;
      deliver(f);
      ASSERT_EQ(op.counters.crc_errors, before + 1) << "byte " << byte << " bit " << bit;
    }
  }
  EXPECT_EQ(op.reason, JC_REASON_OP_CRC);
}

TEST_F(OperatorFsm, FrameOfAnotherIdFailsItsCrc) {
  enable();
  // Valid for the pendant's PDO2 (0x290), sent on its PDO3: the data ID differs.
  const int16_t a[6] = {0, 0, 0, 0, 0, 0};
  jc_can_frame f;
  jc_op_encode_pendant_axes(&f, 0x10, false, a, cnt_rot);
  f.id = 0x390;
  deliver(f);
  expect_stop(JC_REASON_OP_CRC, JC_OP_STATE_DISARMED);
  // A safety frame sealed by node 0x11, replayed as 0x10's.
  enable();
  jc_op_pendant_safety s{JC_OP_SWITCH_ENABLED, 0, 0};
  jc_op_encode_pendant_safety(&f, 0x11, &s, cnt_safety);
  f.id = 0x190;
  deliver(f);
  expect_stop(JC_REASON_OP_CRC, JC_OP_STATE_DISARMED);
}

TEST_F(OperatorFsm, WrongLength) {
  enable();
  jc_can_frame f = safety_frame(JC_OP_SWITCH_ENABLED);
  f.len = 7;
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  jc_op_encode_heartbeat(&f, 0x10, JC_OP_NMT_OPERATIONAL);
  f.len = 2;
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  jc_op_encode_heartbeat(&f, 0x10, JC_OP_NMT_OPERATIONAL);
  f.len = 0;
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  const int16_t a[6] = {0, 0, 0, 0, 0, 0};
  jc_op_encode_pendant_axes(&f, 0x10, false, a, cnt_lin++);
  f.len = 6;
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  EXPECT_EQ(op.counters.frame_errors, 4u);
  // Each bad frame took a counter value: the next good one restarts the count.
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.counter_errors, 0u);
}

TEST_F(OperatorFsm, BadFrameInWaitStaysWait) {
  jc_can_frame f = safety_frame(JC_OP_SWITCH_RELEASED);
  f.data[7] ^= 0xFF;
  deliver(f);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  EXPECT_EQ(op.counters.crc_errors, 1u);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
}

TEST_F(OperatorFsm, InvalidSwitchOrEstopValue) {
  enable();
  hb();
  jc_can_frame f = safety_frame(3);
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  expect_rearm_needs_release();
  jc_op_pendant_safety s{JC_OP_SWITCH_ENABLED, 2, 0};
  jc_op_encode_pendant_safety(&f, 0x10, &s, cnt_safety++);
  deliver(f);
  expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
  EXPECT_FALSE(op.estop);
  EXPECT_EQ(op.counters.frame_errors, 2u);
}

TEST_F(OperatorFsm, AxesOutOfRange) {
  enable();
  const int16_t bad[] = {351, -351, INT16_MIN, INT16_MAX};
  for (int16_t v : bad) {
    jc_can_frame f{};
    f.id = 0x390;
    f.data[2] = static_cast<uint8_t>(static_cast<uint16_t>(v) & 0xFF);
    f.data[3] = static_cast<uint8_t>(static_cast<uint16_t>(v) >> 8);
    jc_op_seal(&f, cnt_rot++);
    deliver(f);
    expect_stop(JC_REASON_OP_FRAME, JC_OP_STATE_DISARMED);
    expect_rearm_needs_release();
  }
  // The limits themselves are valid.
  const int16_t edge[6] = {350, -350, 0, -350, 350, 0};
  axes(edge);
  EXPECT_TRUE(jc_op_permit(&op));
  jc_op_input in;
  jc_op_input_at(&op, t, &in);
  EXPECT_EQ(in.axes[0], 350);
  EXPECT_EQ(in.axes[3], -350);
}

TEST_F(OperatorFsm, PendantNotOperational) {
  const uint8_t states[] = {JC_OP_NMT_BOOT, JC_OP_NMT_STOPPED, JC_OP_NMT_PRE_OPERATIONAL, 0x42};
  for (uint8_t s : states) {
    if (!jc_op_permit(&op)) enable();
    hb(s);
    expect_stop(JC_REASON_OP_PENDANT_STATE, JC_OP_STATE_WAIT);
    EXPECT_EQ(op.pendant_nmt, s);
    // A pendant that rebooted counts from zero: no counter error.
    cnt_safety = 0;
    safety(JC_OP_SWITCH_RELEASED);
    EXPECT_EQ(op.state, JC_OP_STATE_WAIT);  // not alive until OPERATIONAL again
    expect_rearm_needs_release();
  }
  EXPECT_EQ(op.counters.counter_errors, 0u);
  EXPECT_EQ(op.counters.stops, 4u);
}

TEST_F(OperatorFsm, BusOffAndRecovery) {
  enable();
  jc_op_bus(&op, JC_OP_BUS_WARNING, t);
  jc_op_bus(&op, JC_OP_BUS_PASSIVE, t);
  EXPECT_TRUE(jc_op_permit(&op));  // still on the bus
  jc_op_bus(&op, JC_OP_BUS_OFF, t);
  expect_stop(JC_REASON_OP_BUS_OFF, JC_OP_STATE_WAIT);
  jc_op_bus(&op, JC_OP_BUS_OFF, t);  // the same state again is no new entry
  EXPECT_EQ(op.counters.bus_off, 1u);
  tick(JC_OP_SWITCH_RELEASED);  // frames read while off do not count
  tick(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  EXPECT_EQ(op.counters.ignored, 4u);
  jc_op_bus(&op, JC_OP_BUS_ACTIVE, t);
  cnt_safety = static_cast<uint8_t>(cnt_safety + 40);  // frames lost while off: no counter error
  safety(JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);  // needs a heartbeat heard after the recovery
  expect_rearm_needs_release();
  EXPECT_EQ(op.counters.counter_errors, 0u);
  jc_op_bus(&op, JC_OP_BUS_OFF, t);
  EXPECT_EQ(op.counters.bus_off, 2u);
  expect_stop(JC_REASON_OP_BUS_OFF, JC_OP_STATE_WAIT);
}

TEST_F(OperatorFsm, OtherNodesAndIdsAreIgnored) {
  enable();
  const uint32_t frames0 = op.counters.frames;
  jc_can_frame f;
  hb(JC_OP_NMT_STOPPED, 0x11);  // another pendant's heartbeat
  jc_op_pendant_safety s{JC_OP_SWITCH_PANIC, 1, 0};
  jc_op_encode_pendant_safety(&f, 0x11, &s, 0);  // another pendant's e-stop
  deliver(f);
  jc_op_encode_pendant_safety(&f, 0x0F, &s, 0);
  deliver(f);
  jc_op_ctrl_status cs{};
  jc_op_encode_ctrl_status(&f, 0x01, &cs, 0);  // the controller's own status
  deliver(f);
  jc_op_encode_emcy(&f, 0x10, JC_REASON_OP_ESTOP, 0, 0, 0);  // an EMCY on the pendant's node
  deliver(f);
  jc_can_frame nmt{};
  nmt.id = 0x000;  // an NMT command
  nmt.len = 2;
  nmt.data[0] = 0x81;
  deliver(nmt);
  jc_can_frame sdo{};
  sdo.id = 0x610;  // an SDO to the pendant
  sdo.len = 8;
  deliver(sdo);
  EXPECT_TRUE(jc_op_permit(&op));
  EXPECT_EQ(op.counters.frames, frames0 + 7);
  EXPECT_EQ(op.counters.ignored, 7u);
  EXPECT_EQ(op.counters.crc_errors + op.counters.frame_errors + op.counters.counter_errors, 0u);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
}

TEST_F(OperatorFsm, ConfiguredNodes) {
  cfg.pendant_node = 0x22;
  cfg.controller_node = 0x05;
  jc_op_init(&op, &cfg);
  tick(JC_OP_SWITCH_RELEASED);  // node 0x10's frames: not this pendant's
  EXPECT_EQ(op.state, JC_OP_STATE_WAIT);
  EXPECT_EQ(op.counters.ignored, 2u);
  jc_can_frame f;
  jc_op_encode_heartbeat(&f, 0x22, JC_OP_NMT_OPERATIONAL);
  deliver(f);
  jc_op_pendant_safety s{JC_OP_SWITCH_RELEASED, 0, 0};
  jc_op_encode_pendant_safety(&f, 0x22, &s, 0);
  deliver(f);
  EXPECT_EQ(op.state, JC_OP_STATE_ARMED);
}

TEST_F(OperatorFsm, TakeStopOncePerWithdrawal) {
  enable();
  tick(JC_OP_SWITCH_RELEASED);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_OP_ENABLE_RELEASED);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  tick(JC_OP_SWITCH_ENABLED);
  tick(JC_OP_SWITCH_PANIC);
  tick(JC_OP_SWITCH_RELEASED);  // a second event after the stop: nothing new to take
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_OP_PANIC);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  EXPECT_EQ(op.counters.stops, 2u);
  // Errors with no permit to withdraw withdraw nothing.
  jc_can_frame f = safety_frame(JC_OP_SWITCH_RELEASED);
  f.data[0] ^= 1;
  deliver(f);
  EXPECT_EQ(jc_op_take_stop(&op), JC_REASON_NONE);
  EXPECT_EQ(op.reason, JC_REASON_OP_PANIC);
  EXPECT_EQ(op.counters.stops, 2u);
}

TEST_F(OperatorFsm, InputAgeAndStaleness) {
  jc_op_input in;
  jc_op_input_at(&op, t, &in);
  EXPECT_EQ(in.age_ns, INT64_MAX);
  EXPECT_FALSE(in.fresh);
  const int16_t a[6] = {10, -20, 30, -40, 50, -60};
  jc_can_frame f;
  jc_op_encode_pendant_axes(&f, 0x10, false, a, 0);
  jc_op_frame(&op, &f, 100 * kMs);
  jc_op_input_at(&op, 100 * kMs, &in);
  EXPECT_EQ(in.age_ns, INT64_MAX);  // half a sample is no sample
  EXPECT_FALSE(in.fresh);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(in.axes[i], 0);
  jc_op_encode_pendant_axes(&f, 0x10, true, a, 0);
  jc_op_frame(&op, &f, 105 * kMs);
  jc_op_input_at(&op, 110 * kMs, &in);
  EXPECT_EQ(in.age_ns, 10 * kMs);  // the older of the two frames
  EXPECT_TRUE(in.fresh);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(in.axes[i], a[i]);
  jc_op_input_at(&op, 150 * kMs, &in);  // exactly input_max_age
  EXPECT_TRUE(in.fresh);
  jc_op_input_at(&op, 150 * kMs + 1, &in);
  EXPECT_FALSE(in.fresh);
  EXPECT_EQ(in.age_ns, 50 * kMs + 1);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(in.axes[i], 0);
  // A rejected frame does not refresh the sample.
  jc_op_encode_pendant_axes(&f, 0x10, false, a, 1);
  f.data[7] ^= 0x80;
  jc_op_frame(&op, &f, 200 * kMs);
  jc_op_input_at(&op, 200 * kMs, &in);
  EXPECT_FALSE(in.fresh);
  // The buttons come from the safety frame.
  hb();
  safety(JC_OP_SWITCH_RELEASED, false, 0x0105);
  jc_op_input_at(&op, t, &in);
  EXPECT_EQ(in.buttons, 0x0105);
}

}  // namespace
