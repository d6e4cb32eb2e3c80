// Torque-mode entry by profile (runtime_startup.c) against the in-process fake
// arm: the messages of abr2019 and validate in their order and with their
// values, the holding torque of switched joints in later rounds, each 0x204
// answer and a 0x3E as a named outcome, the 0x3F echo check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "harness.hpp"

using fake::FakeArm;
using fake::Harness;

namespace {

constexpr uint16_t kCmd14 = RS_CMD_GET_POSITION_COMMAND_ALL_VALUES;
constexpr uint16_t kCmd200 = RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;

bool is_torque_cmd(uint16_t c) { return c == kCmd14 || c == kCmd200; }

// Command IDs the host sent to joint j, runs of one ID collapsed (n = run length).
struct CmdRun {
  uint16_t cmd;
  size_t n;
};
std::vector<CmdRun> runs_to(const FakeArm& a, unsigned j, size_t upto) {
  std::vector<CmdRun> out;
  for (size_t i = 0; i < upto && i < a.received.size(); ++i) {
    const rs_msg_t& m = a.received[i];
    if (m.dst != RS_ADDR_JOINT_FIRST + j) continue;
    if (!out.empty() && out.back().cmd == m.cmd) {
      out.back().n++;
    } else {
      out.push_back({m.cmd, 1});
    }
  }
  return out;
}

float f32(const rs_msg_t& m, unsigned w) {
  float v = 0.0f;
  EXPECT_EQ(rs_msg_get_f32(&m, w, &v), RS_OK);
  return v;
}
uint32_t u32(const rs_msg_t& m, unsigned w) {
  uint32_t v = 0;
  EXPECT_EQ(rs_msg_get_u32(&m, w, &v), RS_OK);
  return v;
}

// Number of messages received when start-up ended (READY or FAILED).
size_t startup_until_done(Harness& h, jc_step want) {
  EXPECT_EQ(h.startup(), want) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  return h.arm.received.size();
}

TEST(CoreRuntimeStartup, Abr2019SendsTheConfigurationTestTorquesAndTheSwitchWithout0x201) {
  Harness h;
  ASSERT_EQ(h.cfg.startup_profile, JC_STARTUP_ABR2019) << "the default profile";
  ASSERT_EQ(h.init(), JC_RT_OK);
  const size_t n = startup_until_done(h, JC_STEP_READY);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  // One RUN cycle: its command is the plan's (the test torques must be the same message).
  h.cycles(1);
  ASSERT_GT(h.arm.received.size(), n);
  const uint16_t plan = h.arm.received.back().cmd;
  ASSERT_TRUE(is_torque_cmd(plan));
  for (unsigned j = 0; j < 6; ++j) {
    const std::vector<CmdRun> r = runs_to(h.arm, j, n);
    const uint16_t want[] = {RS_CMD_GET_ACTUALPOSITION,
                             RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED,
                             RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1,
                             RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2,
                             RS_CMD_SEND_TORQUE_CONTROL_LIMITS,
                             RS_CMD_SEND_TORQUE_CONFIG_SAFETY,
                             plan,
                             RS_CMD_SWITCH_CONTROL_MODE_REQUEST};
    ASSERT_EQ(r.size(), sizeof want / sizeof want[0]) << "joint " << j;
    for (size_t k = 0; k < r.size(); ++k) {
      EXPECT_EQ(r[k].cmd, want[k]) << "joint " << j << " step " << k;
      if (r[k].cmd != plan) {
        EXPECT_EQ(r[k].n, 1u) << "joint " << j << " step " << k;
      }
    }
    EXPECT_GE(r[6].n, h.cfg.gravity_cycles) << "the first round's test torques";
    EXPECT_EQ(h.arm.torque_requests[j], 1);
  }
  // The values, each the documented default (abr_jaco2's).
  double g[6];
  jcm_d_model_t mod;
  jcm_d_data_t dat;
  jcm_d_dbl_init(&mod, nullptr);
  jcm_d_data_reset(&dat);
  jcm_d_dbl_gravity(&mod, &dat, h.arm.q.data(), g);
  for (size_t i = 0; i < n; ++i) {
    const rs_msg_t& m = h.arm.received[i];
    const unsigned j = m.dst - RS_ADDR_JOINT_FIRST;
    EXPECT_NE(m.cmd, RS_CMD_GET_TORQUE_VALIDATION_REQUEST) << "abr2019 sends no 0x201";
    switch (m.cmd) {
      case RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED:
        EXPECT_EQ(f32(m, 0), 0.8f);
        EXPECT_EQ(f32(m, 1), 125.0f);
        EXPECT_EQ(f32(m, 2), 2.0f);
        EXPECT_EQ(f32(m, 3), 2.0f);
        break;
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1:
        EXPECT_EQ(f32(m, 0), 50.0f);
        EXPECT_EQ(f32(m, 1), 1.0f);
        EXPECT_EQ(f32(m, 2), 501.0f);
        EXPECT_EQ(f32(m, 3), 200.0f);
        break;
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2:
        EXPECT_EQ(f32(m, 0), 5.0f);
        EXPECT_EQ(f32(m, 1), 5.0f);
        EXPECT_EQ(f32(m, 2), 1.0f);
        EXPECT_EQ(f32(m, 3), 0.0f);
        break;
      case RS_CMD_SEND_TORQUE_CONTROL_LIMITS:
        EXPECT_EQ(f32(m, 0), 4.0f);
        EXPECT_EQ(f32(m, 1), 0.02f);
        EXPECT_EQ(u32(m, 2), 0u);
        EXPECT_EQ(u32(m, 3), 0u);
        break;
      case RS_CMD_SEND_TORQUE_CONFIG_SAFETY:
        // Today's cap: the configured torque limits (abr_jaco2 sends 40 80 40 20 20 20).
        EXPECT_EQ(f32(m, 0), static_cast<float>(h.cfg.limits.tau_max_Nm[j]));
        EXPECT_EQ(f32(m, 1), 1.0f);
        break;
      case RS_CMD_SWITCH_CONTROL_MODE_REQUEST:
        EXPECT_EQ(u32(m, 0), 1u);
        break;
      case kCmd14:
      case kCmd200: {
        rs_pos_torque_cmd_t c;
        ASSERT_EQ(rs_dec_pos_torque_cmd(&m, &c, nullptr), RS_OK);
        EXPECT_NEAR(c.position_deg, h.arm.act_deg(j), 1e-3) << "the current position";
        // Word 1: the measured torque as an integer where the command has it free (0x200,
        // abr's choice); 0x14 keeps it 0 (it may be the reply flag there).
        // (Every joint switches in the first round here: all of these are test torques,
        // and the fake measures g(q) in position mode.)
        const int32_t meas = static_cast<int32_t>(h.arm.act_tau_meas(j, g[j]));
        if (m.cmd == kCmd200) {
          EXPECT_EQ(static_cast<int32_t>(c.word1_raw), meas) << "joint " << j;
        } else {
          EXPECT_EQ(c.word1_raw, 0u);
        }
        break;
      }
      default:
        break;
    }
  }
}

TEST(CoreRuntimeStartup, ValidateKeepsThe0x201Step) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;
  ASSERT_EQ(h.init(), JC_RT_OK);
  const size_t n = startup_until_done(h, JC_STEP_READY);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
  for (unsigned j = 0; j < 6; ++j) {
    const std::vector<CmdRun> r = runs_to(h.arm, j, n);
    const uint16_t want[] = {RS_CMD_GET_ACTUALPOSITION, RS_CMD_SEND_TORQUE_CONFIG_SAFETY,
                             RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1, kCmd14,
                             RS_CMD_GET_TORQUE_VALIDATION_REQUEST, RS_CMD_SWITCH_CONTROL_MODE_REQUEST};
    ASSERT_EQ(r.size(), sizeof want / sizeof want[0]) << "joint " << j;
    for (size_t k = 0; k < r.size(); ++k) {
      if (k == 3) {
        EXPECT_TRUE(is_torque_cmd(r[k].cmd));
        EXPECT_GE(r[k].n, h.cfg.gravity_cycles);
      } else {
        EXPECT_EQ(r[k].cmd, want[k]) << "joint " << j << " step " << k;
        EXPECT_EQ(r[k].n, 1u);
      }
    }
  }
}

// Joint 3 answers 0x204 = 1 twice: three rounds. The joints that switched in the
// first round get their holding torque in every later exchange (the 0x203 one
// included), never the 0 Nm test torque joint 3 keeps getting.
TEST(CoreRuntimeStartup, SwitchedJointsGetTheirHoldingTorqueInLaterRounds) {
  Harness h;
  h.cfg.test_torque = JC_TEST_TORQUE_ZERO;  // abr's bytes: the two kinds are told apart
  h.arm.check_at_switch = false;             // the fake would refuse 0 Nm away from g = 0
  h.arm.refuse_switch_joint = 3;
  h.arm.refuse_switch_value = RS_MODE_REPLY_POSITION;
  h.arm.refuse_switch_times = 2;
  h.arm.set_robot_deg({{180, 200, 160, 30, 160, 0}});  // g far from 0 on joints 2..5
  ASSERT_EQ(h.init(), JC_RT_OK);
  const size_t n = startup_until_done(h, JC_STEP_READY);
  EXPECT_EQ(h.arm.torque_requests[3], 3);
  for (unsigned j = 0; j < 6; ++j)
    if (j != 3) {
      EXPECT_EQ(h.arm.torque_requests[j], 1) << j;
    }
  double g[6];
  jcm_d_model_t m;
  jcm_d_data_t d;
  jcm_d_dbl_init(&m, nullptr);
  jcm_d_data_reset(&d);
  jcm_d_dbl_gravity(&m, &d, h.arm.q.data(), g);
  ASSERT_GT(std::fabs(g[1]), 2.0);
  // Walk the writes in order: after joint j's 0x203, every message to it is a torque
  // command moving from 0 towards g (rate-limited), reaching it, never back to 0.
  std::array<bool, 6> switched{};
  std::array<uint64_t, 6> switch_write{};  // the write of joint j's (last) 0x203(1)
  std::array<double, 6> last{};
  std::array<int, 6> after_switch{};
  bool mixed_seen = false;
  for (size_t i = 0; i < n; ++i) {
    const rs_msg_t& msg = h.arm.received[i];
    const unsigned j = msg.dst - RS_ADDR_JOINT_FIRST;
    if (msg.cmd == RS_CMD_SWITCH_CONTROL_MODE_REQUEST) {
      if (j == 3) {
        // Once the others switched, the same write carries their torque commands.
        if (switched[0] && switch_write[0] < h.arm.received_write[i]) {
          unsigned fed = 0;
          for (size_t k = 0; k < n; ++k)
            if (h.arm.received_write[k] == h.arm.received_write[i] && is_torque_cmd(h.arm.received[k].cmd)) fed++;
          EXPECT_EQ(fed, 5u) << "0x203 to joint 4 and the five switched joints' commands in one write";
          mixed_seen = true;
        }
      } else {
        switched[j] = true;
        switch_write[j] = h.arm.received_write[i];
      }
      continue;
    }
    if (!is_torque_cmd(msg.cmd)) continue;
    rs_pos_torque_cmd_t c;
    ASSERT_EQ(rs_dec_pos_torque_cmd(&msg, &c, nullptr), RS_OK);
    const double tau = h.arm.tau_dh_from_act(j, c.torque_Nm);
    if (j == 3 && !switched[j]) {
      EXPECT_EQ(c.torque_Nm, 0.0f) << "the test torque of a joint still in position mode";
      continue;
    }
    if (!switched[j]) continue;
    after_switch[j]++;
    EXPECT_LE(std::fabs(tau - g[j]), std::fabs(last[j] - g[j]) + 1e-5) << "joint " << j << " moves towards g";
    if (std::fabs(g[j]) > 0.6) {
      EXPECT_NE(c.torque_Nm, 0.0f) << "joint " << j << " never gets the test torque once switched";
    }
    last[j] = tau;
  }
  EXPECT_TRUE(mixed_seen) << "later rounds' 0x203 seen";
  for (unsigned j = 0; j < 6; ++j) {
    if (j == 3) continue;
    EXPECT_GE(after_switch[j], 2) << j;
    EXPECT_NEAR(last[j], g[j], 1e-4) << "joint " << j << " holds g(q) at the end of start-up";
  }
}

struct Outcome {
  uint32_t value;
  jc_reason reason;
  int requests;      // 0x203(1) to the joint before the fault
  int stop_requests; // 0x203(0) to it in the stop
};

TEST(CoreRuntimeStartup, Each0x204AnswerIsANamedOutcome) {
  const Outcome cases[] = {
      {RS_MODE_REPLY_NONE, JC_REASON_SWITCH_REFUSED, 5, 0},
      {RS_MODE_REPLY_POSITION, JC_REASON_SWITCH_STAYED_POSITION, 5, 0},
      {7u, JC_REASON_SWITCH_UNKNOWN_REPLY, 1, 1},  // mode not known: asked in the stop
  };
  for (const Outcome& o : cases) {
    Harness h;
    h.arm.refuse_switch_joint = 2;
    h.arm.refuse_switch_value = o.value;
    ASSERT_EQ(h.init(), JC_RT_OK);
    EXPECT_EQ(h.startup(), JC_STEP_FAILED);
    EXPECT_EQ(jc_runtime_fault(h.rt.get()), o.reason) << o.value;
    EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2) << o.value;
    EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
    EXPECT_EQ(h.arm.torque_requests[2], o.requests) << o.value;
    ASSERT_TRUE(h.finish());
    EXPECT_EQ(h.arm.stop_requests[2], o.stop_requests) << o.value;
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_EQ(h.arm.mode[j], 0) << "joint " << j << " back in position mode";
      if (j != 2) {
        EXPECT_GE(h.arm.stop_requests[j], 1) << j;
      }
    }
    EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
  }
  // validate: the same answers end start-up at the first round.
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;
  h.arm.refuse_switch_joint = 4;
  h.arm.refuse_switch_value = RS_MODE_REPLY_POSITION;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SWITCH_STAYED_POSITION);
  EXPECT_EQ(h.arm.torque_requests[4], 1);
  ASSERT_TRUE(h.finish());
}

// A joint that answers 0 in the first round and 257 in the second enters torque mode.
TEST(CoreRuntimeStartup, Abr2019RetriesARefusedSwitch) {
  Harness h;
  h.arm.refuse_switch_joint = 5;
  h.arm.refuse_switch_times = 1;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_EQ(h.arm.torque_requests[5], 2);
  EXPECT_EQ(h.arm.torque_requests[0], 1);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 1) << j;
}

// A 0x3E is a refusal named at once: no missing reply is counted (the harness
// fails on one) and no timeout passes.
TEST(CoreRuntimeStartup, NackIsANamedRefusalAtOnce) {
  const uint16_t cmds[] = {RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED, RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2,
                           RS_CMD_SEND_TORQUE_CONTROL_LIMITS, RS_CMD_SEND_TORQUE_CONFIG_SAFETY,
                           RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1};
  for (uint16_t cmd : cmds) {
    Harness h;
    h.arm.nack_joint = 2;
    h.arm.nack_cmd = cmd;
    ASSERT_EQ(h.init(), JC_RT_OK);
    const int64_t t0 = h.arm.now;
    EXPECT_EQ(h.startup(), JC_STEP_FAILED);
    EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_CONFIG_NACK) << std::hex << cmd;
    EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2);
    EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), cmd);
    EXPECT_LT(h.arm.now - t0, h.cfg.startup_timeout_ns) << "no exchange waited for its timeout";
    for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.torque_requests[j], 0);
  }
  // validate's 0x208 too.
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;
  h.arm.nack_joint = 0;
  h.arm.nack_cmd = RS_CMD_SEND_TORQUE_CONFIG_SAFETY;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_CONFIG_NACK);
  EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), RS_CMD_SEND_TORQUE_CONFIG_SAFETY);
}

TEST(CoreRuntimeStartup, MissingAcknowledgementNamesTheCommand) {
  Harness h;
  h.expect(fake::kMissing);
  h.arm.no_ack_joint = 1;
  h.arm.no_ack_cmd = RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2;
  ASSERT_EQ(h.init(), JC_RT_OK);
  EXPECT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_CONFIG_TIMEOUT);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 1);
  EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2);
}

// Joint 4's 0x3F echoes 0 instead of the command in word 0.
TEST(CoreRuntimeStartup, AckEchoCheckIsOffByDefaultAndNamesAMismatchWhenOn) {
  {
    Harness h;
    ASSERT_EQ(h.cfg.ack_echo_word, -1);
    h.arm.bad_echo_joint = 4;
    ASSERT_EQ(h.init(), JC_RT_OK);
    EXPECT_EQ(h.startup(), JC_STEP_READY) << "off: the echo is not looked at";
  }
  {
    Harness h;
    h.cfg.ack_echo_word = 0;
    ASSERT_EQ(h.init(), JC_RT_OK);
    EXPECT_EQ(h.startup(), JC_STEP_READY) << "on, every echo right";
  }
  for (int8_t word : {int8_t{0}, int8_t{2}}) {
    Harness h;
    h.cfg.ack_echo_word = word;
    if (word == 0) h.arm.bad_echo_joint = 4;
    ASSERT_EQ(h.init(), JC_RT_OK);
    EXPECT_EQ(h.startup(), JC_STEP_FAILED);
    EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_ACK_MISMATCH);
    EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), word == 0 ? 4 : 0);
    EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED);
  }
}

// The longest gap between two commands to a switched joint (one exchange's
// timeout plus a period) must stay below the actuator's inactivity watchdog.
TEST(CoreRuntimeStartup, StartupTimeoutMustStayInsideTheWatchdog) {
  {
    Harness h;
    h.cfg.torque_inactivity_ms = 0.0f;   // not sent: the documented 200 ms
    h.cfg.startup_timeout_ns = 199000000;
    EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG);
    EXPECT_NE(std::string(h.rt->config_error).find("startup_timeout_ns"), std::string::npos) << h.rt->config_error;
    EXPECT_TRUE(h.arm.received.empty());
  }
  {
    Harness h;
    h.cfg.startup_timeout_ns = 199000000;  // 0x214 sets 501 ms
    EXPECT_EQ(h.init(), JC_RT_OK) << h.rt->config_error;
  }
  const struct {
    const char* what;
    void (*mutate)(jc_config*);
  } bad[] = {
      {"startup_profile", [](jc_config* c) { c->startup_profile = static_cast<jc_startup_profile>(2); }},
      {"ack_echo_word", [](jc_config* c) { c->ack_echo_word = 4; }},
      {"switch_rounds", [](jc_config* c) { c->switch_rounds = 0; }},
      {"test_torque", [](jc_config* c) { c->test_torque = static_cast<jc_test_torque>(5); }},
      {"torque_ff", [](jc_config* c) { c->torque_ff_static_friction = NAN; }},
      {"torque_params2", [](jc_config* c) { c->torque_params2_torque_brake = INFINITY; }},
      {"torque_limits", [](jc_config* c) { c->torque_limits_error_rate = NAN; }},
  };
  for (const auto& b : bad) {
    Harness h;
    b.mutate(&h.cfg);
    EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG) << b.what;
    EXPECT_NE(std::string(h.rt->config_error).find(b.what), std::string::npos) << h.rt->config_error;
  }
}

// The exit confirmation: 0x203(0) answered by 0x204 == 1 (abr2019 entry, stop).
TEST(CoreRuntimeStartup, Abr2019EntryEndsSafeAfterTheStop) {
  Harness h;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY);
  h.cycles(2000, 50);
  EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
  for (unsigned j = 0; j < 6; ++j) {
    EXPECT_EQ(h.arm.mode[j], 0);
    EXPECT_EQ(h.arm.stop_requests[j], 1);
  }
}

}  // namespace

// ---- feeding the joints that may be in torque mode while the switch goes on

namespace feed {

// The longest time any joint spent in torque mode without a torque command, from the
// fake's records (its mode changes and the torque commands it received), up to t_end.
int64_t longest_torque_gap_ns(const FakeArm& a, int64_t t_end, unsigned* worst_joint = nullptr) {
  int64_t worst = 0;
  for (unsigned j = 0; j < 6; ++j) {
    // Merge the joint's mode changes and commands in time order (a command at the
    // instant of the switch counts as after it: the fake switches before it reads on).
    std::vector<std::pair<int64_t, int>> ev;  // (t, 0 cmd / 1 enter / 2 leave)
    for (const fake::ModeChange& m : a.mode_log)
      if (m.joint == j) ev.push_back({m.t_ns, m.mode == 1 ? 1 : 2});
    for (const fake::Sent14& s : a.sent14)
      if (s.joint == j) ev.push_back({s.t_ns, 0});
    std::stable_sort(ev.begin(), ev.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    bool torque = false;
    int64_t last = 0;
    auto gap = [&](int64_t t) {
      if (torque && t - last > worst) {
        worst = t - last;
        if (worst_joint != nullptr) *worst_joint = j;
      }
    };
    for (const auto& e : ev) {
      if (e.second == 1) {
        torque = true;
        last = e.first;
      } else if (e.second == 2) {
        gap(e.first);
        torque = false;
      } else {
        gap(e.first);
        last = e.first;
      }
    }
    gap(t_end);
  }
  return worst;
}

struct Case {
  jc_startup_profile profile;
  int lose_times;  // the first N answers of joint 2 lost (-1: every one)
};

std::string name(const Case& c) {
  return std::string(c.profile == JC_STARTUP_ABR2019 ? "abr2019" : "validate") + ", 0x204 lost " +
         (c.lose_times < 0 ? std::string("always") : std::to_string(c.lose_times) + "x");
}

}  // namespace feed

// Joint 3's answer to 0x203(1) is lost once, twice or always (the switch happens): it may
// be in torque mode, and so may the others, which answered. Every joint in torque mode gets
// a torque command at least every second period (the bound, docs/firmware-core.md) until
// RUN or the stop takes over; the joint is asked again after startup_timeout_ns, and the
// start-up completes, or ends SWITCH_TIMEOUT naming it after switch_attempts asks.
TEST(CoreRuntimeStartup, ALost0x204LeavesNoTorqueModeJointUnfed) {
  const feed::Case cases[] = {{JC_STARTUP_ABR2019, 1}, {JC_STARTUP_ABR2019, 2}, {JC_STARTUP_ABR2019, -1},
                              {JC_STARTUP_VALIDATE, 1}, {JC_STARTUP_VALIDATE, 2}, {JC_STARTUP_VALIDATE, -1}};
  for (const feed::Case& c : cases) {
    SCOPED_TRACE(feed::name(c));
    Harness h;
    h.cfg.startup_profile = c.profile;
    h.expect(fake::kMissing);  // the exchanges the answer is missing from
    h.arm.lose_204_joint = 2;
    h.arm.lose_204_times = c.lose_times;
    ASSERT_EQ(h.init(), JC_RT_OK);
    const bool completes = c.lose_times >= 0 && c.lose_times < static_cast<int>(h.cfg.switch_attempts);
    ASSERT_TRUE(completes || c.lose_times < 0);
    const jc_step r = h.startup();
    if (completes) {
      EXPECT_EQ(r, JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
      EXPECT_EQ(h.arm.torque_requests[2], c.lose_times + 1) << "asked again once per lost answer";
      for (unsigned j = 0; j < 6; ++j) {
        if (j != 2) {
          EXPECT_EQ(h.arm.torque_requests[j], 1) << "joint " << j << " answered: asked once";
        }
        EXPECT_EQ(h.arm.mode[j], 1) << j;
      }
      if (r == JC_STEP_READY) {
        h.cycles(20);
        EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
      } else {
        EXPECT_TRUE(h.finish());  // the longest gap is measured through the stop then
      }
    } else {
      EXPECT_EQ(r, JC_STEP_FAILED);
      EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SWITCH_TIMEOUT);
      EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 2);
      EXPECT_EQ(jc_runtime_fault_command(h.rt.get()), RS_CMD_SWITCH_CONTROL_MODE_REQUEST);
      EXPECT_EQ(h.arm.torque_requests[2], static_cast<int>(h.cfg.switch_attempts));
      ASSERT_TRUE(h.finish());
      for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << "joint " << j << " back in position mode";
    }
    unsigned worst = 0;
    const int64_t gap = feed::longest_torque_gap_ns(h.arm, h.arm.now, &worst);
    std::printf("[ feed     ] %s: longest torque-mode gap %.1f ms (joint %u)\n", feed::name(c).c_str(), gap / 1e6,
                worst + 1);
    EXPECT_LE(gap, 2 * h.cfg.period_ns) << "joint " << worst + 1;
  }
}

// abr2019, two joints at once: joint 5 refuses the first round (0), joint 3's answer is lost:
// the round waits for the answer (feeding everyone), then the second round switches joint 5.
TEST(CoreRuntimeStartup, ALost0x204AndARefusalInOneRound) {
  Harness h;
  h.expect(fake::kMissing);
  h.arm.lose_204_joint = 2;
  h.arm.lose_204_times = 1;
  h.arm.refuse_switch_joint = 4;
  h.arm.refuse_switch_times = 1;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  EXPECT_EQ(h.arm.torque_requests[2], 2);
  EXPECT_EQ(h.arm.torque_requests[4], 2);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 1) << j;
  h.cycles(5);
  EXPECT_LE(feed::longest_torque_gap_ns(h.arm, h.arm.now), 2 * h.cfg.period_ns);
}

// A 0x204 that comes after its exchange's window closed arrives in a feed exchange: it is
// the answer (not a fallback, not LATE: the harness fails on any late count), and the joint
// is not asked again.
TEST(CoreRuntimeStartup, ALate0x204InAFeedExchangeIsTheAnswer) {
  for (jc_startup_profile p : {JC_STARTUP_ABR2019, JC_STARTUP_VALIDATE}) {
    Harness h;
    h.cfg.startup_profile = p;
    h.expect(fake::kMissing);  // missing from the exchange that asked
    h.arm.delay_204_joint = 2;
    h.arm.delay_204_ns = 9000000;  // four to five periods
    ASSERT_EQ(h.init(), JC_RT_OK);
    ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
    EXPECT_EQ(h.arm.torque_requests[2], 1) << "answered late, not asked again";
    EXPECT_EQ(jc_runtime_counters(h.rt.get(), 2)->late, 0u);
    h.cycles(5);
    EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
    EXPECT_LE(feed::longest_torque_gap_ns(h.arm, h.arm.now), 2 * h.cfg.period_ns);
  }
}

// A late answer 1 (position mode) is that joint's outcome, not a MODE_FALLBACK: validate
// ends SWITCH_STAYED_POSITION naming it, and the stop does not ask it.
TEST(CoreRuntimeStartup, ALateRefusalIsTheOutcomeNotAFallback) {
  Harness h;
  h.cfg.startup_profile = JC_STARTUP_VALIDATE;
  h.expect(fake::kMissing);
  h.arm.delay_204_joint = 3;
  h.arm.delay_204_ns = 7000000;
  h.arm.refuse_switch_joint = 3;
  h.arm.refuse_switch_value = RS_MODE_REPLY_POSITION;
  ASSERT_EQ(h.init(), JC_RT_OK);
  ASSERT_EQ(h.startup(), JC_STEP_FAILED);
  EXPECT_EQ(jc_runtime_fault(h.rt.get()), JC_REASON_SWITCH_STAYED_POSITION);
  EXPECT_EQ(jc_runtime_fault_joint(h.rt.get()), 3);
  ASSERT_TRUE(h.finish());
  EXPECT_EQ(h.arm.stop_requests[3], 0);
  for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << j;
  EXPECT_LE(feed::longest_torque_gap_ns(h.arm, h.arm.now), 2 * h.cfg.period_ns);
}

// A stop requested while an answer is due (joints may be in torque mode) runs the stop
// sequence, which feeds them and brings them back to position mode: SAFE.
TEST(CoreRuntimeStartup, AStopWhileAnAnswerIsDueRunsTheStop) {
  for (jc_startup_profile p : {JC_STARTUP_ABR2019, JC_STARTUP_VALIDATE}) {
    Harness h;
    h.cfg.startup_profile = p;
    h.expect(fake::kMissing);
    h.arm.lose_204_joint = 1;
    ASSERT_EQ(h.init(), JC_RT_OK);
    jc_step r = JC_STEP_BUSY;
    for (int i = 0; i < 2000 && r == JC_STEP_BUSY && h.arm.torque_requests[1] == 0; ++i) {
      h.pace();
      r = jc_runtime_step_startup(h.rt.get());
    }
    ASSERT_EQ(r, JC_STEP_BUSY);
    for (int i = 0; i < 5 && r == JC_STEP_BUSY; ++i) {
      h.pace();
      r = jc_runtime_step_startup(h.rt.get());
    }
    ASSERT_EQ(r, JC_STEP_BUSY) << "still waiting for the answer";
    jc_runtime_request_stop(h.rt.get());
    h.pace();
    EXPECT_EQ(jc_runtime_step_startup(h.rt.get()), JC_STEP_FAILED);
    ASSERT_TRUE(h.finish());
    EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_SAFE);
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_EQ(h.arm.mode[j], 0) << j;
      EXPECT_GE(h.arm.stop_requests[j], 1) << j;
    }
    EXPECT_LE(feed::longest_torque_gap_ns(h.arm, h.arm.now), 2 * h.cfg.period_ns);
  }
}

// abr2019, a second round (joint 5 refused the first): joint 1, switched in the first, loses
// every reply set to its holding-torque commands until RUN (the test torques and the 0x203
// write of the second round). Each exchange waits at most one reply timeout once a joint
// may be in torque mode, so its next command is not held up.
TEST(CoreRuntimeStartup, LostRepliesInALaterRoundDoNotHoldUpTheFeed) {
  for (jc_test_torque tt : {JC_TEST_TORQUE_HOLD, JC_TEST_TORQUE_ZERO}) {
    Harness h;
    h.cfg.test_torque = tt;
    h.arm.check_at_switch = tt == JC_TEST_TORQUE_HOLD;
    h.expect(fake::kMissing);
    h.arm.refuse_switch_joint = 4;
    h.arm.refuse_switch_times = 1;
    int dropped = 0;
    h.arm.reply_hook = [&h, &dropped](uint64_t, std::vector<rs_msg_t>& replies) {
      if (h.arm.mode[0] != 1 || jc_runtime_phase(h.rt.get()) == JC_PHASE_RUN) return;
      const size_t n = replies.size();
      replies.erase(std::remove_if(replies.begin(), replies.end(),
                                   [](const rs_msg_t& m) { return m.src == RS_ADDR_JOINT_FIRST; }),
                    replies.end());
      if (replies.size() != n) dropped++;
    };
    ASSERT_EQ(h.init(), JC_RT_OK);
    ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
    EXPECT_GE(dropped, 2);
    EXPECT_EQ(h.arm.torque_requests[4], 2);
    h.cycles(5);
    const int64_t gap = feed::longest_torque_gap_ns(h.arm, h.arm.now);
    std::printf("[ feed     ] later round, %d reply sets lost: longest torque-mode gap %.1f ms\n", dropped, gap / 1e6);
    EXPECT_LE(gap, 2 * h.cfg.period_ns);
  }
}

// With the 0x17 mode status on (the 0x14 plan), the feeds of a joint whose answer is due
// carry its status too: in torque mode it agrees; the lost answer is asked again and the
// start-up completes without a MODE_FALLBACK.
TEST(CoreRuntimeStartup, ALost0x204WithTheModeStatusBitOn) {
  for (jc_startup_profile p : {JC_STARTUP_ABR2019, JC_STARTUP_VALIDATE}) {
    Harness h;
    h.cfg.startup_profile = p;
    h.cfg.plan_command = RS_CMD_GET_POSITION_COMMAND_ALL_VALUES;
    h.cfg.mode_status_word_0x17 = 3;
    h.cfg.mode_status_torque_bit = 0;
    h.expect(fake::kMissing);
    h.arm.lose_204_joint = 5;
    h.arm.lose_204_times = 1;
    ASSERT_EQ(h.init(), JC_RT_OK);
    ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
    EXPECT_EQ(h.arm.torque_requests[5], 2);
    h.cycles(5);
    EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_RUNNING);
    EXPECT_LE(feed::longest_torque_gap_ns(h.arm, h.arm.now), 2 * h.cfg.period_ns);
  }
}
