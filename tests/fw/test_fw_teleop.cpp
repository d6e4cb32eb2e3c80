// jaco-fw's teleoperation input (fw_teleop.h, fw_teleop_session.h): the session file's
// lines (bad ones named by file and line), the replay fed by RUN time with the
// session's ages, the pendant's buttons counted as presses, and the checks of the
// settings that span keys or need the file system.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "fw_teleop.h"
}

namespace {

std::string temp_file(const std::string &text)
{
  char path[] = "/tmp/jaco-session-XXXXXX";
  int fd = mkstemp(path);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(write(fd, text.data(), text.size()), (ssize_t)text.size());
  close(fd);
  return path;
}

const std::string kHeader = "# jaco-teleop-session 1\n";

TEST(FwTeleopSession, GoodLinesParse)
{
  fw_tp_event ev;
  char why[160];
  ASSERT_EQ(fw_tp_session_parse_line("0.25 motion 1 -2 3 -4 5 -350", &ev, why, sizeof why), 0) << why;
  EXPECT_EQ(ev.t_ns, 250000000);
  EXPECT_EQ(ev.kind, FW_TP_EV_MOTION);
  EXPECT_EQ(ev.axis[1], -2);
  EXPECT_EQ(ev.axis[5], -350);
  ASSERT_EQ(fw_tp_session_parse_line("  1.5\tpress 3  ", &ev, why, sizeof why), 0) << why;
  EXPECT_EQ(ev.kind, FW_TP_EV_PRESS);
  EXPECT_EQ(ev.bnum, 3u);
  ASSERT_EQ(fw_tp_session_parse_line("2 release 31", &ev, why, sizeof why), 0) << why;
  EXPECT_EQ(ev.kind, FW_TP_EV_RELEASE);
  EXPECT_EQ(fw_tp_session_parse_line("# a comment", &ev, why, sizeof why), 1);
  EXPECT_EQ(fw_tp_session_parse_line("   ", &ev, why, sizeof why), 1);
  EXPECT_EQ(fw_tp_session_parse_line("", &ev, why, sizeof why), 1);
}

TEST(FwTeleopSession, BadLinesAreRefused)
{
  fw_tp_event ev;
  char why[160];
  for (const char *bad : {"motion 1 2 3 4 5 6", "-1 motion 0 0 0 0 0 0", "nan press 1", "1 motion 1 2 3 4 5",
                          "1 motion 1 2 3 4 5 6 7", "1 motion 1 2 3 4 5 x", "1 motion 1 2 3 4 5 6.5",
                          "1 motion 99999 0 0 0 0 0", "1 press", "1 press 32", "1 press -1", "1 release two",
                          "1 wiggle 3", "1s press 1", "1 press 1 2"}) {
    EXPECT_EQ(fw_tp_session_parse_line(bad, &ev, why, sizeof why), -1) << bad;
    EXPECT_GT(strlen(why), 5u) << bad;
  }
}

TEST(FwTeleopSession, FileErrorsNameFileAndLine)
{
  struct Case {
    std::string text, where, what;
  };
  const std::vector<Case> cases = {
      {"0 motion 0 0 0 0 0 0\n", ":1:", "first line"},
      {"", ":1:", "empty"},
      {kHeader + "0 motion 0 0 0 0 0 0\n\n# c\n0.5 press 9 9\n", ":5:", "junk"},
      {kHeader + "1 motion 0 0 0 0 0 0\n0.5 press 1\n", ":3:", "time goes back"},
      {kHeader + "0 shake 1\n", ":2:", "unknown event"},
  };
  for (const Case &c : cases) {
    const std::string path = temp_file(c.text);
    fw_tp_session s;
    char err[512];
    EXPECT_EQ(fw_tp_session_load(path.c_str(), &s, err, sizeof err), -1) << c.text;
    EXPECT_NE(std::string(err).find(path + c.where), std::string::npos) << err;
    EXPECT_NE(std::string(err).find(c.what), std::string::npos) << err;
    EXPECT_EQ(s.ev, nullptr);
    unlink(path.c_str());
  }
  fw_tp_session s;
  char err[512];
  EXPECT_EQ(fw_tp_session_load("/nonexistent/x.session", &s, err, sizeof err), -1);
  EXPECT_NE(std::string(err).find("/nonexistent/x.session"), std::string::npos) << err;
}

TEST(FwTeleopSession, ALongSessionLoads)
{
  std::string text = kHeader;
  for (int i = 0; i < 3000; i++) text += std::to_string(i * 0.01) + " motion " + std::to_string(i % 350) + " 0 0 0 0 0\n";
  const std::string path = temp_file(text);
  fw_tp_session s;
  char err[512];
  ASSERT_EQ(fw_tp_session_load(path.c_str(), &s, err, sizeof err), 0) << err;
  EXPECT_EQ(s.n, 3000u);
  EXPECT_EQ(s.ev[2999].axis[0], 2999 % 350);
  EXPECT_EQ(s.ev[2999].t_ns, 29990000000);
  fw_tp_session_free(&s);
  unlink(path.c_str());
}

fw_options teleop_options(std::vector<std::pair<std::string, std::string>> set = {})
{
  fw_options o;
  fw_options_default(&o);
  snprintf(o.trajectory, sizeof o.trajectory, "teleop");
  for (auto &kv : set) {
    if (kv.first == "source") o.tp_source = std::stoi(kv.second);
    if (kv.first == "replay") snprintf(o.tp_replay, sizeof o.tp_replay, "%s", kv.second.c_str());
    if (kv.first == "record") snprintf(o.tp_record, sizeof o.tp_record, "%s", kv.second.c_str());
    if (kv.first == "can") snprintf(o.op_can_interface, sizeof o.op_can_interface, "%s", kv.second.c_str());
    if (kv.first == "require_enable") o.op_require_enable = kv.second == "true";
  }
  return o;
}

// Cycle-by-cycle: the sample the replay hands to the runtime at each RUN cycle.
struct Replay {
  static jc_runtime rt;
  fw_teleop t;
  jc_config cfg;
  int rc;
  char err[512] = "";
  explicit Replay(const std::string &text)
  {
    path = temp_file(text);
    fw_options o = teleop_options({{"source", "2"}, {"replay", path}});
    jc_config_default(&cfg);
    memset(&rt, 0, sizeof rt);
    rc = fw_teleop_open(&t, &o, &cfg, err, sizeof err);
    rt.seq.phase = JC_PHASE_RUN;
    rt.seq.run_cycle0 = 1000;
    rt.seq.cycle = 1000;
  }
  ~Replay()
  {
    fw_teleop_stop(&t);
    unlink(path.c_str());
  }
  // The sample of the cycle after k RUN cycles, at now_ns.
  const jc_tp_input &at(uint64_t k, int64_t now_ns)
  {
    rt.seq.cycle = rt.seq.run_cycle0 + k;
    fw_teleop_input(&t, &rt, now_ns);
    EXPECT_TRUE(rt.ctl.tp_in_valid);
    return rt.ctl.tp_in;
  }
  std::string path;
};
jc_runtime Replay::rt;

TEST(FwTeleopReplay, FedByRunTimeWithTheSessionsAges)
{
  Replay r(kHeader + "0 motion 0 0 0 0 0 0\n0.5 motion 350 0 0 0 0 0\n0.5 press 1\n0.52 press 0\n1.0 motion 0 0 0 0 0 0\n");
  ASSERT_EQ(r.rc, 0) << r.err;
  const int64_t now = 5000000000;
  // The first RUN cycle: the baseline (no event, no press yet).
  jc_tp_input in = r.at(0, now);
  EXPECT_TRUE(in.connected);
  EXPECT_EQ(in.presses[0] + in.presses[1], 0u);
  // 0.498 s: still the rest of t = 0, 0.498 s old.
  in = r.at(249, now);
  EXPECT_EQ(in.axis[0], 0);
  EXPECT_EQ(now - in.t_ns, 498000000);
  // 0.502 s: the push and button 2 (bnum 1 = teleop.button_mode) pressed, 2 ms old.
  in = r.at(251, now);
  EXPECT_EQ(in.axis[0], 350);
  EXPECT_EQ(in.presses[1], 1u);
  EXPECT_EQ(in.presses[0], 0u);
  EXPECT_EQ(in.buttons, 2u);
  EXPECT_EQ(now - in.t_ns, 2000000);
  // 0.9 s: no event since 0.52 s: the sample ages (the generator reads it as zero
  // past input_max_age_ms, as it would from spacenavd without repeats).
  in = r.at(450, now + 1000);
  EXPECT_EQ(in.axis[0], 350);
  EXPECT_EQ(in.presses[0], 1u) << "bnum 0 = teleop.button_fingers at 0.52 s";
  EXPECT_EQ(now + 1000 - in.t_ns, 900000000 - 520000000);
  in = r.at(2000, now);
  EXPECT_EQ(in.axis[0], 0);
  EXPECT_EQ(r.t.next, 5u);
}

TEST(FwTeleopReplay, BeforeRunItHandsARestingDevice)
{
  Replay r(kHeader + "0 press 1\n0 motion 100 0 0 0 0 0\n");
  ASSERT_EQ(r.rc, 0) << r.err;
  Replay::rt.seq.phase = JC_PHASE_GRAVITY;
  fw_teleop_input(&r.t, &Replay::rt, 77);
  EXPECT_EQ(Replay::rt.ctl.tp_in.axis[0], 0);
  EXPECT_EQ(Replay::rt.ctl.tp_in.presses[1], 0u);
  EXPECT_EQ(Replay::rt.ctl.tp_in.t_ns, 77);
  Replay::rt.seq.phase = JC_PHASE_RUN;
  EXPECT_EQ(r.at(0, 100).presses[1], 0u) << "an event at t = 0 is not in the baseline";
  EXPECT_EQ(r.at(1, 100).presses[1], 1u);
  EXPECT_EQ(r.at(1, 100).axis[0], 100);
}

TEST(FwTeleopReplay, ABadSessionIsAUsageError)
{
  Replay r(kHeader + "0 motion 1 2 3\n");
  EXPECT_EQ(r.rc, FW_EXIT_USAGE);
  EXPECT_NE(std::string(r.err).find(":2:"), std::string::npos) << r.err;
}

// The pendant: its axes with their age, and bit button_fingers / button_mode of its
// buttons counted on each 0 -> 1 change.
TEST(FwTeleopPendant, AxesAndButtonPresses)
{
  static jc_runtime rt;
  static fw_operator op;
  memset(&rt, 0, sizeof rt);
  memset(&op, 0, sizeof op);
  jc_op_cfg oc;
  jc_op_cfg_default(&oc);
  jc_op_init(&op.op, &oc);
  fw_options o = teleop_options({{"source", "1"}, {"can", "vcan0"}});
  jc_config cfg;
  jc_config_default(&cfg);
  fw_teleop t;
  char err[256];
  ASSERT_EQ(fw_teleop_open(&t, &o, &cfg, err, sizeof err), 0) << err;
  ASSERT_EQ(fw_teleop_start(&t, &op, err, sizeof err), 0) << err;
  fw_teleop_input(&t, &rt, 1000000000);
  EXPECT_FALSE(rt.ctl.tp_in.connected) << "no axes frame yet";
  op.op.have_axes[0] = op.op.have_axes[1] = true;
  op.op.axes_t_ns[0] = 990000000;
  op.op.axes_t_ns[1] = 995000000;
  const int16_t ax[6] = {1, 2, 3, 4, 5, 6};
  memcpy(op.op.axes, ax, sizeof ax);
  op.op.state = JC_OP_STATE_ENABLED;
  int64_t now = 1000000000;
  uint32_t presses_mode = 0;
  const uint16_t seq[] = {0, 2, 2, 0, 2, 3, 1, 0};
  for (uint16_t b : seq) {
    op.op.buttons = b;
    fw_teleop_input(&t, &rt, now);
  }
  presses_mode = rt.ctl.tp_in.presses[1];
  EXPECT_TRUE(rt.ctl.tp_in.connected);
  EXPECT_EQ(rt.ctl.tp_in.axis[2], 3);
  EXPECT_EQ(now - rt.ctl.tp_in.t_ns, 10000000) << "the older axes frame's age";
  EXPECT_EQ(presses_mode, 2u) << "bit 1 rose twice";
  EXPECT_EQ(rt.ctl.tp_in.presses[0], 1u) << "bit 0 rose once";
  fw_teleop_stop(&t);
}

// With an operator bus, motion only while ENABLED: in every other state of its machine the
// axes reach the generator as zero, whatever the source (here a replayed push), and the
// button presses still count; ENABLED lets the same sample through.
TEST(FwTeleopGate, AxesReadZeroUnlessTheOperatorEnables)
{
  static jc_runtime rt;
  static fw_operator op;
  memset(&rt, 0, sizeof rt);
  memset(&op, 0, sizeof op);
  jc_op_cfg oc;
  jc_op_cfg_default(&oc);
  jc_op_init(&op.op, &oc);
  const int16_t ax[6] = {300, 0, 0, 0, 0, 0};
  memcpy(op.op.axes, ax, sizeof ax);
  op.op.have_axes[0] = op.op.have_axes[1] = true;
  op.op.axes_t_ns[0] = op.op.axes_t_ns[1] = 999000000;
  fw_options o = teleop_options({{"source", "1"}, {"can", "vcan0"}});
  jc_config cfg;
  jc_config_default(&cfg);
  fw_teleop t;
  char err[256];
  ASSERT_EQ(fw_teleop_open(&t, &o, &cfg, err, sizeof err), 0) << err;
  ASSERT_EQ(fw_teleop_start(&t, &op, err, sizeof err), 0) << err;
  for (jc_op_state st : {JC_OP_STATE_WAIT, JC_OP_STATE_DISARMED, JC_OP_STATE_ARMED, JC_OP_STATE_LATCHED}) {
    op.op.state = st;
    op.op.buttons = 0;
    fw_teleop_input(&t, &rt, 1000000000);
    op.op.buttons = 2;
    fw_teleop_input(&t, &rt, 1000000000);
    EXPECT_EQ(rt.ctl.tp_in.axis[0], 0) << "state " << (int)st;
  }
  EXPECT_EQ(rt.ctl.tp_in.presses[1], 4u) << "presses count while gated";
  EXPECT_EQ(t.gated, 8u);
  op.op.state = JC_OP_STATE_ENABLED;
  fw_teleop_input(&t, &rt, 1000000000);
  EXPECT_EQ(rt.ctl.tp_in.axis[0], 300);
  fw_teleop_stop(&t);
}

TEST(FwTeleopCheck, SettingsAcrossKeysAreNamed)
{
  char err[768];
  const std::string plain = temp_file("not a directory\n");
  struct Case {
    std::vector<std::pair<std::string, std::string>> set;
    std::string key;
  };
  const std::vector<Case> bad = {
      {{{"source", "1"}}, "teleop.source"},
      {{{"can", "vcan0"}, {"require_enable", "false"}}, "operator.require_enable"},
      {{{"source", "2"}}, "teleop.replay"},
      {{{"replay", "/tmp/x.session"}}, "teleop.replay"},
      {{{"source", "2"}, {"replay", "/tmp/x.session"}, {"record", "/tmp/y.session"}}, "teleop.record"},
      {{{"record", "/nonexistent-dir/y.session"}}, "does not exist"},
      {{{"record", plain + "/y.session"}}, "not a directory"},
  };
  for (const Case &c : bad) {
    fw_options o = teleop_options(c.set);
    EXPECT_EQ(fw_teleop_check(&o, err, sizeof err), FW_EXIT_USAGE) << c.key;
    EXPECT_NE(std::string(err).find(c.key), std::string::npos) << err;
  }
  const std::vector<std::vector<std::pair<std::string, std::string>>> good = {
      {},
      {{"record", "/tmp/y.session"}},
      {{"record", "y.session"}},
      {{"source", "1"}, {"can", "vcan0"}},
      {{"source", "2"}, {"replay", "/tmp/x.session"}},
  };
  for (const auto &g : good) {
    fw_options o = teleop_options(g);
    EXPECT_EQ(fw_teleop_check(&o, err, sizeof err), 0) << err;
  }
  // Another trajectory: the teleop input is not used, nothing to refuse.
  fw_options o = teleop_options({{"source", "1"}});
  snprintf(o.trajectory, sizeof o.trajectory, "hold");
  EXPECT_EQ(fw_teleop_check(&o, err, sizeof err), 0) << err;
  unlink(plain.c_str());
}

}  // namespace
