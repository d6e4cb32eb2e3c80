// The read-only monitor: the allow-list guard in front of the bus (every other
// request refused whole, nothing of it written), discovery with the start-up's
// reasons, polls that report what the arm says without faulting, and the stop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <vector>

#include "fake_arm.hpp"

extern "C" {
#include "jaco/actuator.h"
#include "jaco/runtime.h"
#include "rs485/rs485.h"
}

namespace {

// ---------------------------------------------------------------- guard

// Records what reached it.
struct SinkBus {
  std::vector<std::vector<uint8_t>> writes;
  static int32_t write_cb(void *ctx, const uint8_t *buf, size_t len) {
    static_cast<SinkBus *>(ctx)->writes.emplace_back(buf, buf + len);
    return static_cast<int32_t>(len);
  }
  static int32_t read_cb(void *, uint8_t *, size_t, int64_t) { return 0; }
  jc_bus bus() { return jc_bus{this, &SinkBus::write_cb, &SinkBus::read_cb}; }
};

std::vector<uint8_t> frames(rs_framing_t f, const std::vector<rs_msg_t> &msgs) {
  std::vector<uint8_t> out;
  for (const rs_msg_t &m : msgs) {
    uint8_t buf[RS_FRAME_MAX];
    size_t n = 0;
    EXPECT_EQ(rs_frame_encode(f, &m, buf, sizeof buf, &n), RS_OK);
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

rs_msg_t request(uint16_t cmd, uint8_t dst, uint8_t src = RS_ADDR_HOST) {
  rs_msg_t m;
  rs_msg_init(&m, cmd, src, dst);
  return m;
}

std::vector<rs_msg_t> poll_all() {
  std::vector<rs_msg_t> v;
  for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) v.push_back(request(RS_CMD_GET_ACTUALPOSITION, a));
  return v;
}

struct Guarded {
  SinkBus sink;
  jc_bus_guard guard;
  jc_bus seam;
  explicit Guarded(rs_framing_t f) {
    const jc_guard_rule *rules = nullptr;
    const size_t n = jc_monitor_allow_list(&rules);
    jc_bus inner = sink.bus();
    EXPECT_EQ(jc_bus_guard_init(&guard, &inner, f, rules, n), JC_ACT_OK);
    seam = jc_bus_guard_seam(&guard);
  }
  int32_t write(const std::vector<uint8_t> &b) { return seam.write(seam.ctx, b.data(), b.size()); }
};

TEST(CoreMonitor, AllowListIsGetActualPositionWithZeroDataOnly) {
  const jc_guard_rule *rules = nullptr;
  ASSERT_EQ(jc_monitor_allow_list(&rules), 1u);
  ASSERT_NE(rules, nullptr);
  EXPECT_EQ(rules[0].cmd, RS_CMD_GET_ACTUALPOSITION);
  EXPECT_TRUE(rules[0].zero_data);
}

TEST(CoreMonitor, GuardPassesTheSixPositionRequestsInBothFramings) {
  for (rs_framing_t f : {RS_FRAMING_RAW, RS_FRAMING_FRAMED}) {
    Guarded g(f);
    const std::vector<uint8_t> b = frames(f, poll_all());
    EXPECT_TRUE(jc_bus_guard_allows(&g.guard, b.data(), b.size()));
    ASSERT_EQ(g.write(b), static_cast<int32_t>(b.size()));
    ASSERT_EQ(g.sink.writes.size(), 1u);
    EXPECT_EQ(g.sink.writes[0], b);
    EXPECT_EQ(g.guard.writes_passed, 1u);
    EXPECT_EQ(g.guard.msgs_passed, 6u);
    EXPECT_EQ(g.guard.writes_refused, 0u);
  }
}

// Every other command of the protocol's table, to every joint: refused, and
// nothing at all reaches the port, also when it hides among allowed requests.
TEST(CoreMonitor, GuardRefusesEveryOtherCommandWholeWrite) {
  for (rs_framing_t f : {RS_FRAMING_RAW, RS_FRAMING_FRAMED}) {
    Guarded g(f);
    size_t tried = 0;
    for (size_t i = 0; i < rs_cmd_count(); ++i) {
      const uint16_t cmd = rs_cmd_at(i)->id;
      if (cmd == RS_CMD_GET_ACTUALPOSITION) continue;
      for (uint8_t a = RS_ADDR_JOINT_FIRST; a <= RS_ADDR_JOINT_LAST; ++a) {
        std::vector<rs_msg_t> batch = poll_all();
        batch[a - RS_ADDR_JOINT_FIRST] = request(cmd, a);
        const std::vector<uint8_t> b = frames(f, batch);
        EXPECT_EQ(g.write(b), -1) << "cmd 0x" << std::hex << cmd;
        EXPECT_EQ(g.write(frames(f, {request(cmd, a)})), -1) << "cmd 0x" << std::hex << cmd;
        tried++;
      }
    }
    EXPECT_GT(tried, 6u * 40u);  // the whole table
    EXPECT_TRUE(g.sink.writes.empty());
    EXPECT_EQ(g.guard.writes_refused, 2u * tried);
    EXPECT_TRUE(g.guard.refused_any);
  }
}

TEST(CoreMonitor, GuardRefusesMalformedAndMisaddressedRequests) {
  Guarded g(RS_FRAMING_RAW);
  std::vector<uint8_t> ok = frames(RS_FRAMING_RAW, poll_all());
  // Data in an allowed request.
  rs_msg_t data = request(RS_CMD_GET_ACTUALPOSITION, 0x10);
  data.data[7] = 1;
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {data})), -1);
  // A finger, the host, an actuator as the source, an unknown address.
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_GET_ACTUALPOSITION, 0x16)})), -1);
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_HOST)})), -1);
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_GET_ACTUALPOSITION, RS_ADDR_HOST, 0x10)})), -1);
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_GET_ACTUALPOSITION, 0x30)})), -1);
  // An ID outside the table, partial frames, nothing at all.
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(0x7FFF, 0x10)})), -1);
  EXPECT_EQ(g.write(std::vector<uint8_t>(ok.begin(), ok.end() - 1)), -1);
  std::vector<uint8_t> longer = ok;
  longer.push_back(0);
  EXPECT_EQ(g.write(longer), -1);
  EXPECT_EQ(g.seam.write(g.seam.ctx, ok.data(), 0), -1);
  EXPECT_EQ(g.seam.write(g.seam.ctx, nullptr, 20), -1);
  EXPECT_TRUE(g.sink.writes.empty());

  // Framed: a flipped CRC bit, a wrong length byte, raw bytes on a framed guard.
  Guarded gf(RS_FRAMING_FRAMED);
  std::vector<uint8_t> fr = frames(RS_FRAMING_FRAMED, poll_all());
  std::vector<uint8_t> bad_crc = fr;
  bad_crc[24] ^= 1u;
  EXPECT_EQ(gf.write(bad_crc), -1);
  std::vector<uint8_t> bad_len = fr;
  bad_len[2] = 0x13;
  EXPECT_EQ(gf.write(bad_len), -1);
  std::vector<uint8_t> raw6 = frames(RS_FRAMING_RAW, poll_all());
  raw6.resize(125);  // a multiple of 25: still not frames
  EXPECT_EQ(gf.write(raw6), -1);
  EXPECT_TRUE(gf.sink.writes.empty());
  EXPECT_EQ(gf.write(fr), static_cast<int32_t>(fr.size()));
}

TEST(CoreMonitor, GuardReportsTheFirstRefusedCommandAndPassesReads) {
  Guarded g(RS_FRAMING_RAW);
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_SWITCH_CONTROL_MODE_REQUEST, 0x12)})), -1);
  EXPECT_EQ(g.write(frames(RS_FRAMING_RAW, {request(RS_CMD_GET_POSITION_COMMAND, 0x13)})), -1);
  EXPECT_EQ(g.guard.first_refused_cmd, RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
  EXPECT_EQ(g.guard.first_refused_dst, 0x12);
  uint8_t b[4];
  EXPECT_EQ(g.seam.read(g.seam.ctx, b, sizeof b, 0), 0);
  jc_bus_guard bad;
  jc_bus inner = g.sink.bus();
  EXPECT_EQ(jc_bus_guard_init(&bad, &inner, static_cast<rs_framing_t>(7), nullptr, 0), JC_ACT_ERR_CONFIG);
  EXPECT_EQ(jc_bus_guard_init(nullptr, &inner, RS_FRAMING_RAW, nullptr, 0), JC_ACT_ERR_NULL);
}

// ---------------------------------------------------------------- monitor on the fake arm

struct Mon {
  fake::FakeArm arm;
  jc_config cfg;
  jc_bus_guard guard;
  std::unique_ptr<jc_runtime> rt{new jc_runtime()};
  static constexpr int64_t kTimeout = 5000000;
  Mon() { jc_config_default(&cfg); }
  jc_rt_status init() {
    jc_bus b = arm.bus();
    jc_clock c = arm.clock();
    return jc_runtime_init_monitor(rt.get(), &guard, &cfg, &b, &c);
  }
  jc_step step(jc_monitor_sample *s = nullptr, jc_cycle_record *r = nullptr) {
    arm.advance_to(arm.now + 20000000);  // 50 Hz
    return jc_runtime_monitor(rt.get(), kTimeout, s, r);
  }
  // Everything the arm received was an allowed request.
  void expect_only_position_requests() const {
    for (const rs_msg_t &m : arm.received) {
      EXPECT_EQ(m.cmd, RS_CMD_GET_ACTUALPOSITION);
      EXPECT_EQ(m.src, RS_ADDR_HOST);
      EXPECT_TRUE(rs_addr_is_joint(m.dst));
      for (uint8_t d : m.data) EXPECT_EQ(d, 0u);
    }
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_EQ(arm.mode[j], 0) << "joint " << j;
      EXPECT_EQ(arm.torque_requests[j], 0) << "joint " << j;
    }
  }
};

TEST(CoreMonitor, DiscoversPollsAndStopsSafeSendingOnlyPositionRequests) {
  Mon m;
  ASSERT_EQ(m.init(), JC_RT_OK);
  EXPECT_TRUE(m.arm.received.empty()) << "init must not send anything";
  jc_monitor_sample s;
  jc_cycle_record rec;
  ASSERT_EQ(m.step(&s, &rec), JC_STEP_BUSY) << jc_reason_name(jc_runtime_fault(m.rt.get()));
  EXPECT_EQ(jc_runtime_state(m.rt.get()), JC_STATE_POSITION_HOLD);
  EXPECT_EQ(s.poll, 0u);
  EXPECT_EQ(s.replied_mask, 0x3Fu);
  for (int k = 1; k <= 25; ++k) {
    ASSERT_EQ(m.step(&s, &rec), JC_STEP_BUSY) << k;
    EXPECT_EQ(s.poll, static_cast<uint64_t>(k));
    EXPECT_EQ(s.replied_mask, 0x3Fu);
    EXPECT_EQ(s.missing_mask | s.nonfinite_mask | s.implausible_mask | s.error_mask | s.pose_limit_mask, 0u);
    EXPECT_EQ(rec.state, JC_STATE_POSITION_HOLD);
    EXPECT_EQ(rec.replied_mask, 0x3Fu);
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_NEAR(s.position_deg[j], m.arm.act_deg(j), 1e-4) << j;
      EXPECT_DOUBLE_EQ(s.current_A[j], m.arm.last_current_A[j]);  // the word of the last reply
      EXPECT_EQ(rec.tau_cmd_Nm[j], 0.0);
      EXPECT_EQ(rec.q_ref_rad[j], rec.q_rad[j]);
      // The fake reports g(q) as the measured torque: the gravity check's input is ~0.
      EXPECT_NEAR(s.gravity_dev_Nm[j], 0.0, 1e-4) << j;
    }
  }
  EXPECT_EQ(m.rt->mon.polls, 25u);
  jc_runtime_request_stop(m.rt.get());
  const size_t sent = m.arm.received.size();
  EXPECT_EQ(m.step(&s, &rec), JC_STEP_DONE);
  EXPECT_EQ(m.arm.received.size(), sent) << "the stop sends nothing";
  EXPECT_EQ(jc_runtime_state(m.rt.get()), JC_STATE_SAFE);
  EXPECT_EQ(jc_runtime_fault(m.rt.get()), JC_REASON_NONE);
  EXPECT_EQ(sent, 6u * 26u);
  EXPECT_EQ(m.guard.msgs_passed, 6u * 26u);
  EXPECT_EQ(m.guard.writes_refused, 0u);
  m.expect_only_position_requests();
}

// A bug elsewhere: the torque start-up run on a monitor runtime. The guard
// refuses its first configuration message; the arm never hears anything but 0x01.
TEST(CoreMonitor, TorqueStartupOnAMonitorRuntimeSendsNothingButPositionRequests) {
  Mon m;
  ASSERT_EQ(m.init(), JC_RT_OK);
  jc_step r = JC_STEP_BUSY;
  for (int i = 0; i < 100 && r == JC_STEP_BUSY; ++i) r = jc_runtime_step_startup(m.rt.get());
  EXPECT_EQ(r, JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_state(m.rt.get()), JC_STATE_FAULT);
  EXPECT_GE(m.guard.writes_refused, 1u);
  EXPECT_EQ(m.arm.received.size(), 6u);  // discovery only
  m.expect_only_position_requests();
  for (int i = 0; i < 10; ++i) {
    jc_cycle_record rec;
    if (jc_runtime_cycle(m.rt.get(), &rec) == JC_STEP_DONE) break;
  }
  m.expect_only_position_requests();
}

TEST(CoreMonitor, DiscoveryFailsWithTheStartupReason) {
  Mon m;
  m.arm.silent_joint = 2;
  m.arm.silent_in_startup = true;
  ASSERT_EQ(m.init(), JC_RT_OK);
  EXPECT_EQ(m.step(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_state(m.rt.get()), JC_STATE_FAULT);
  EXPECT_EQ(jc_runtime_fault(m.rt.get()), JC_REASON_DISCOVERY_TIMEOUT);
  EXPECT_EQ(jc_runtime_fault_joint(m.rt.get()), 2u);
  const size_t sent = m.arm.received.size();
  EXPECT_EQ(m.step(), JC_STEP_DONE);
  EXPECT_EQ(m.arm.received.size(), sent);
  m.expect_only_position_requests();
}

TEST(CoreMonitor, RefusedPollIsMonitorRefusedAndNothingIsWritten) {
  Mon m;
  ASSERT_EQ(m.init(), JC_RT_OK);
  ASSERT_EQ(m.step(), JC_STEP_BUSY);
  m.guard.n_rules = 0;  // an empty allow-list: the 0x01 poll itself is refused
  const size_t sent = m.arm.received.size();
  EXPECT_EQ(m.step(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(m.rt.get()), JC_REASON_MONITOR_REFUSED);
  EXPECT_STREQ(jc_reason_name(JC_REASON_MONITOR_REFUSED), "MONITOR_REFUSED");
  EXPECT_EQ(m.arm.received.size(), sent);
  EXPECT_EQ(m.step(), JC_STEP_DONE);
}

TEST(CoreMonitor, NotAMonitorRuntimeAndBadArgumentsAreRefused) {
  fake::FakeArm arm;
  jc_config cfg;
  jc_config_default(&cfg);
  std::unique_ptr<jc_runtime> rt(new jc_runtime());
  jc_bus b = arm.bus();
  jc_clock c = arm.clock();
  ASSERT_EQ(jc_runtime_init(rt.get(), &cfg, &b, &c), JC_RT_OK);
  EXPECT_EQ(jc_runtime_monitor(rt.get(), 1000000, nullptr, nullptr), JC_STEP_FAILED);
  EXPECT_TRUE(arm.received.empty());
  EXPECT_EQ(jc_runtime_monitor(nullptr, 1000000, nullptr, nullptr), JC_STEP_FAILED);
  jc_bus_guard g;
  EXPECT_EQ(jc_runtime_init_monitor(rt.get(), nullptr, &cfg, &b, &c), JC_RT_ERR_NULL);
  cfg.framing = static_cast<rs_framing_t>(9);
  EXPECT_EQ(jc_runtime_init_monitor(rt.get(), &g, &cfg, &b, &c), JC_RT_ERR_CONFIG);
  jc_config_default(&cfg);
  ASSERT_EQ(jc_runtime_init_monitor(rt.get(), &g, &cfg, &b, &c), JC_RT_OK);
  EXPECT_EQ(jc_runtime_monitor(rt.get(), 0, nullptr, nullptr), JC_STEP_FAILED);
  EXPECT_TRUE(arm.received.empty());
}

// ---------------------------------------------------------------- what a poll reports

// Answers 0x01 as told: per joint silent, NaN torque, implausible velocity,
// a 0x30 after the reply. Replies readable 200 us after the write.
struct ScriptArm {
  int64_t now = 1000000000;
  std::array<bool, 6> silent{}, nan_torque{}, implausible{};
  std::array<uint32_t, 6> error{};
  std::array<float, 6> last_current{};
  uint32_t polls = 0;
  std::deque<std::pair<int64_t, std::vector<uint8_t>>> pending;
  rs_stream_t rx;
  ScriptArm() { rs_stream_init(&rx, RS_FRAMING_RAW); }
  static int32_t w(void *ctx, const uint8_t *buf, size_t len) { return static_cast<ScriptArm *>(ctx)->on_write(buf, len); }
  static int32_t r(void *ctx, uint8_t *buf, size_t cap, int64_t dl) { return static_cast<ScriptArm *>(ctx)->on_read(buf, cap, dl); }
  static int64_t t(void *ctx) { return static_cast<ScriptArm *>(ctx)->now; }
  int32_t on_write(const uint8_t *buf, size_t len) {
    rs_msg_t in[16];
    size_t used = 0, n = 0;
    rs_stream_feed(&rx, buf, len, in, 16, &used, &n);
    std::vector<rs_msg_t> out;
    for (size_t i = 0; i < n; ++i) {
      const unsigned j = in[i].dst - RS_ADDR_JOINT_FIRST;
      if (in[i].cmd != RS_CMD_GET_ACTUALPOSITION || j >= 6 || silent[j]) continue;
      // Current noise (a real reading never repeats all 20 bytes: the stale-repeat check).
      last_current[j] = 0.25f + 0.001f * static_cast<float>(polls % 7u);
      rs_motion_state_t s{last_current[j], 100.0f + static_cast<float>(j), implausible[j] ? 1e5f : 1.5f,
                          nan_torque[j] ? std::numeric_limits<float>::quiet_NaN() : -2.0f, 0};
      rs_msg_t m;
      rs_enc_actual_position(&m, in[i].dst, &s);
      out.push_back(m);
      if (error[j] != 0u) {
        rs_error_report_t e{};
        e.error_type = error[j];
        rs_enc_error_report(&m, in[i].dst, &e);
        out.push_back(m);
      }
    }
    polls++;
    pending.emplace_back(now + 200000, frames(RS_FRAMING_RAW, out));
    return static_cast<int32_t>(len);
  }
  int32_t on_read(uint8_t *buf, size_t cap, int64_t deadline) {
    if (pending.empty() || pending.front().first > std::max(now, deadline)) {
      now = std::max(now, deadline);
      return 0;
    }
    auto &c = pending.front();
    now = std::max(now, c.first);
    const size_t n = std::min(cap, c.second.size());
    std::memcpy(buf, c.second.data(), n);
    c.second.erase(c.second.begin(), c.second.begin() + static_cast<long>(n));
    if (c.second.empty()) pending.pop_front();
    return static_cast<int32_t>(n);
  }
};

TEST(CoreMonitor, PollReportsMissingNanImplausibleAndErrorsWithoutFaulting) {
  ScriptArm arm;
  jc_config cfg;
  jc_config_default(&cfg);
  cfg.period_ns = 20000000;
  jc_bus_guard guard;
  std::unique_ptr<jc_runtime> rt(new jc_runtime());
  jc_bus b{&arm, &ScriptArm::w, &ScriptArm::r};
  jc_clock c{&arm, &ScriptArm::t};
  ASSERT_EQ(jc_runtime_init_monitor(rt.get(), &guard, &cfg, &b, &c), JC_RT_OK);
  jc_monitor_sample s;
  ASSERT_EQ(jc_runtime_monitor(rt.get(), 5000000, &s, nullptr), JC_STEP_BUSY);
  arm.silent[1] = true;
  arm.nan_torque[2] = true;
  arm.implausible[3] = true;
  arm.error[4] = RS_ERROR_TEMPERATURE_1;
  // The 0x30 arrives in the poll's window: reported with this poll.
  for (int k = 0; k < 5; ++k) {
    arm.now += 20000000;
    ASSERT_EQ(jc_runtime_monitor(rt.get(), 5000000, &s, nullptr), JC_STEP_BUSY) << k;
    EXPECT_EQ(jc_runtime_state(rt.get()), JC_STATE_POSITION_HOLD);
    EXPECT_EQ(s.missing_mask, 1u << 1);
    EXPECT_EQ(s.nonfinite_mask, 1u << 2);
    EXPECT_EQ(s.implausible_mask, 1u << 3);
    EXPECT_EQ(s.error_mask, 1u << 4);
    EXPECT_EQ(s.error_type[4], static_cast<uint32_t>(RS_ERROR_TEMPERATURE_1));
    EXPECT_EQ(s.replied_mask, (1u << 0) | (1u << 4) | (1u << 5));
    EXPECT_DOUBLE_EQ(s.position_deg[5], 105.0);
    EXPECT_DOUBLE_EQ(s.velocity_deg_s[5], 1.5);
    EXPECT_DOUBLE_EQ(s.torque_Nm[5], -2.0);
    EXPECT_DOUBLE_EQ(s.current_A[0], static_cast<double>(arm.last_current[0]));
    EXPECT_EQ(s.position_deg[1], 0.0) << "no reply, no value";
  }
  EXPECT_EQ(rt->mon.nonfinite[2], 5u);
  EXPECT_EQ(rt->mon.implausible[3], 5u);
  EXPECT_EQ(rt->mon.error_polls[4], 5u);
  EXPECT_EQ(jc_runtime_counters(rt.get(), 1)->missing, 5u);
  EXPECT_EQ(jc_runtime_fault(rt.get()), JC_REASON_NONE);
  jc_runtime_request_stop(rt.get());
  EXPECT_EQ(jc_runtime_monitor(rt.get(), 5000000, &s, nullptr), JC_STEP_DONE);
  EXPECT_EQ(jc_runtime_state(rt.get()), JC_STATE_SAFE);
  EXPECT_EQ(guard.writes_refused, 0u);
}

}  // namespace
