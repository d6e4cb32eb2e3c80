// jaco-pendant's parts on the host: the script parser (every action and every bad input),
// the frames of one period (counters, wrap, the three corruptions, silence), the decoder of
// the controller's frames and the candump -l line.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "pendant.h"

namespace {

pd_parse parse(const char *line, pd_action *a, std::string *why = nullptr)
{
  char buf[200] = "";
  std::memset(a, 0, sizeof *a);
  pd_parse r = pd_parse_line(line, a, buf, sizeof buf);
  if (why) *why = buf;
  return r;
}

std::string text(const pd_action &a)
{
  char buf[128];
  pd_action_text(&a, buf, sizeof buf);
  return buf;
}

TEST(PendantScript, EveryAction)
{
  pd_action a;
  ASSERT_EQ(parse("0.5 enable enabled", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_ENABLE);
  EXPECT_EQ(a.value, JC_OP_SWITCH_ENABLED);
  EXPECT_DOUBLE_EQ(a.delay_s, 0.5);
  ASSERT_EQ(parse("0 enable released", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, JC_OP_SWITCH_RELEASED);
  ASSERT_EQ(parse("0 enable panic", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, JC_OP_SWITCH_PANIC);
  EXPECT_EQ(text(a), "enable=panic");
  ASSERT_EQ(parse("1 estop pressed", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_ESTOP);
  EXPECT_EQ(a.value, 1);
  ASSERT_EQ(parse("1 estop released", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, 0);
  ASSERT_EQ(parse("0 buttons 0x8001", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_BUTTONS);
  EXPECT_EQ(a.value, 0x8001);
  ASSERT_EQ(parse("0 buttons 12", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, 12);
  ASSERT_EQ(parse("0 axes 1 -2 3 -350 350 0", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_AXES);
  EXPECT_EQ(a.axes[0], 1);
  EXPECT_EQ(a.axes[1], -2);
  EXPECT_EQ(a.axes[3], -350);
  EXPECT_EQ(a.axes[4], 350);
  EXPECT_EQ(text(a), "axes=1,-2,3,-350,350,0");
  ASSERT_EQ(parse("0 heartbeat off", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_HEARTBEAT);
  EXPECT_EQ(a.value, 0);
  ASSERT_EQ(parse("0 heartbeat on", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, 1);
  const struct { const char *w; int b; } nmt[] = {{"boot", JC_OP_NMT_BOOT}, {"stopped", JC_OP_NMT_STOPPED},
                                                  {"operational", JC_OP_NMT_OPERATIONAL},
                                                  {"preop", JC_OP_NMT_PRE_OPERATIONAL}};
  for (const auto &n : nmt) {
    ASSERT_EQ(parse((std::string("0 nmt ") + n.w).c_str(), &a), PD_PARSE_ACTION) << n.w;
    EXPECT_EQ(a.kind, PD_NMT);
    EXPECT_EQ(a.value, n.b);
    EXPECT_EQ(text(a), std::string("nmt=") + n.w);
  }
  ASSERT_EQ(parse("0 corrupt crc 1", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_CORRUPT);
  EXPECT_EQ(a.value, PD_CORRUPT_CRC);
  EXPECT_EQ(a.count, 1u);
  ASSERT_EQ(parse("0 corrupt counter 3", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, PD_CORRUPT_COUNTER);
  ASSERT_EQ(parse("0 corrupt dlc 2", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.value, PD_CORRUPT_DLC);
  EXPECT_EQ(a.count, 2u);
  ASSERT_EQ(parse("2 wait state RUNNING", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_WAIT_STATE);
  EXPECT_EQ(a.value, JC_STATE_RUNNING);
  EXPECT_DOUBLE_EQ(a.timeout_s, PD_TIMEOUT_DEFAULT_S);
  EXPECT_EQ(text(a), "wait state=RUNNING");
  ASSERT_EQ(parse("0 wait state safe 5", &a), PD_PARSE_ACTION);  // names are case-insensitive
  EXPECT_EQ(a.value, JC_STATE_SAFE);
  EXPECT_DOUBLE_EQ(a.timeout_s, 5.0);
  ASSERT_EQ(parse("0 wait op ENABLED 1.5", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_WAIT_OP);
  EXPECT_EQ(a.value, JC_OP_STATE_ENABLED);
  ASSERT_EQ(parse("0 wait emcy OP_CRC", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_WAIT_EMCY);
  EXPECT_EQ(a.value, JC_REASON_OP_CRC);
  ASSERT_EQ(parse("0 end   # the end", &a), PD_PARSE_ACTION);
  EXPECT_EQ(a.kind, PD_END);
  ASSERT_EQ(parse("  0.25\tenable\tenabled\r\n", &a), PD_PARSE_ACTION);  // tabs, CRLF
  EXPECT_EQ(a.value, JC_OP_SWITCH_ENABLED);
}

TEST(PendantScript, BlankAndComments)
{
  pd_action a;
  EXPECT_EQ(parse("", &a), PD_PARSE_EMPTY);
  EXPECT_EQ(parse("   \t\n", &a), PD_PARSE_EMPTY);
  EXPECT_EQ(parse("# enable enabled", &a), PD_PARSE_EMPTY);
  EXPECT_EQ(parse("   # indented comment", &a), PD_PARSE_EMPTY);
}

TEST(PendantScript, BadInput)
{
  const struct { const char *line; const char *says; } bad[] = {
    {"0 jump", "unknown action 'jump'"},
    {"0 Enable enabled", "unknown action"},
    {"x enable enabled", "delay 'x'"},
    {"-1 enable enabled", "delay '-1'"},
    {"1e9 enable enabled", "delay"},
    {"nan enable enabled", "delay"},
    {"0.5", "missing action"},
    {"0 enable", "missing argument"},
    {"0 enable halfway", "not released, enabled or panic"},
    {"0 enable enabled now", "too many"},
    {"0 estop maybe", "not released or pressed"},
    {"0 estop", "missing argument"},
    {"0 buttons 0x10000", "not a mask"},
    {"0 buttons -1", "not a mask"},
    {"0 buttons 12abc", "not a mask"},
    {"0 buttons", "missing argument"},
    {"0 axes 1 2 3 4 5", "needs 6 values"},
    {"0 axes 1 2 3 4 5 6 7", "needs 6 values"},
    {"0 axes 1 2 3 4 5 351", "value 6 '351'"},
    {"0 axes -351 0 0 0 0 0", "value 1 '-351'"},
    {"0 axes 1.5 0 0 0 0 0", "value 1"},
    {"0 heartbeat maybe", "not on or off"},
    {"0 nmt running", "not boot, stopped"},
    {"0 nmt", "missing argument"},
    {"0 corrupt crc", "needs crc|counter|dlc N"},
    {"0 corrupt parity 1", "not crc, counter or dlc"},
    {"0 corrupt crc 0", "frame count"},
    {"0 corrupt crc many", "frame count"},
    {"0 wait", "missing what"},
    {"0 wait state", "missing name"},
    {"0 wait op", "missing name"},
    {"0 wait emcy", "missing name"},
    {"0 wait state FLYING", "'FLYING' is not a controller state name"},
    {"0 wait op RUNNING", "not a operator state name"},
    {"0 wait emcy CRC_OP", "not a stop reason name"},
    {"0 wait time 3", "not state, op or emcy"},
    {"0 wait state RUNNING 0", "timeout '0'"},
    {"0 wait state RUNNING -2", "timeout"},
    {"0 wait state RUNNING 3 4", "too many"},
    {"0 end now", "too many"},
  };
  for (const auto &b : bad) {
    pd_action a;
    std::string why;
    EXPECT_EQ(parse(b.line, &a, &why), PD_PARSE_ERROR) << b.line;
    EXPECT_NE(why.find(b.says), std::string::npos) << b.line << " -> " << why;
  }
  std::string lng(600, ' ');
  lng += "0 end";
  pd_action a;
  std::string why;
  EXPECT_EQ(parse(lng.c_str(), &a, &why), PD_PARSE_ERROR);
  EXPECT_NE(why.find("longer"), std::string::npos);
}

TEST(PendantScript, NamesAreTheCores)
{
  for (int v = 0; v <= JC_STATE_FAULT; v++) EXPECT_EQ(pd_state_from_name(jc_state_name((jc_state)v)), v);
  for (int v = JC_OP_STATE_OFF; v <= JC_OP_STATE_LATCHED; v++) {
    EXPECT_EQ(pd_op_state_from_name(jc_op_state_name((jc_op_state)v)), v);
  }
  for (int v = JC_REASON_OP_ENABLE_RELEASED; v <= JC_REASON_OP_NOT_ENABLED; v++) {
    EXPECT_EQ(pd_reason_from_name(jc_reason_name((jc_reason)v)), v);
  }
  EXPECT_EQ(pd_state_from_name("?"), -1);
}

bool crc_ok(const jc_can_frame &f) { return f.len == 8 && jc_op_crc8(f.id, f.data, 7) == f.data[7]; }

TEST(PendantTx, PeriodFramesCountersAndWrap)
{
  pd_tx t;
  pd_tx_init(&t, 16);
  t.safety.enable = JC_OP_SWITCH_ENABLED;
  t.safety.buttons = 0x0102;
  t.axes[0] = 400;  // clamped by the core's encoder
  t.axes[5] = -7;
  jc_can_frame f[4];
  for (int p = 0; p < 600; p++) {
    ASSERT_EQ(pd_tx_period(&t, f), 4u);
    EXPECT_EQ(f[0].id, 0x710u);
    EXPECT_EQ(f[0].len, 1u);
    EXPECT_EQ(f[0].data[0], JC_OP_NMT_OPERATIONAL);
    EXPECT_EQ(f[1].id, 0x190u);
    EXPECT_EQ(f[2].id, 0x290u);
    EXPECT_EQ(f[3].id, 0x390u);
    for (int k = 1; k < 4; k++) {
      EXPECT_TRUE(crc_ok(f[k])) << p << " " << k;
      EXPECT_EQ(f[k].data[6], (uint8_t)p);  // 255 -> 0 twice in 600 periods
    }
  }
  EXPECT_EQ(f[1].data[0], JC_OP_SWITCH_ENABLED);
  EXPECT_EQ(f[1].data[2], 0x02);
  EXPECT_EQ(f[1].data[3], 0x01);
  EXPECT_EQ(f[2].data[0] | (f[2].data[1] << 8), 350);
  EXPECT_EQ((int16_t)(f[3].data[4] | (f[3].data[5] << 8)), -7);
}

TEST(PendantTx, CorruptionsAndSilence)
{
  pd_tx t;
  pd_tx_init(&t, 16);
  jc_can_frame f[4];
  pd_tx_period(&t, f);  // counter 0
  t.bad_crc = 1;
  pd_tx_period(&t, f);
  EXPECT_FALSE(crc_ok(f[1]));
  EXPECT_EQ(f[1].data[6], 1);
  EXPECT_TRUE(crc_ok(f[2]));  // only the safety frame
  pd_tx_period(&t, f);
  EXPECT_TRUE(crc_ok(f[1]));  // exactly one
  EXPECT_EQ(f[1].data[6], 2);

  t.bad_counter = 2;
  pd_tx_period(&t, f);
  EXPECT_TRUE(crc_ok(f[1]));
  EXPECT_EQ(f[1].data[6], 2);  // the previous frame's counter again
  pd_tx_period(&t, f);
  EXPECT_EQ(f[1].data[6], 2);
  pd_tx_period(&t, f);
  EXPECT_EQ(f[1].data[6], 3);  // and on from there

  t.bad_dlc = 1;
  pd_tx_period(&t, f);
  EXPECT_EQ(f[1].len, 7u);
  pd_tx_period(&t, f);
  EXPECT_EQ(f[1].len, 8u);

  t.silent = true;
  EXPECT_EQ(pd_tx_period(&t, f), 0u);
  t.silent = false;
  t.nmt = JC_OP_NMT_PRE_OPERATIONAL;
  ASSERT_EQ(pd_tx_period(&t, f), 4u);
  EXPECT_EQ(f[0].data[0], JC_OP_NMT_PRE_OPERATIONAL);
  EXPECT_EQ(f[1].data[6], 6);  // silence sends nothing, counters do not move
}

TEST(PendantRx, ControllerFrames)
{
  jc_op_ctrl_status s = {JC_STATE_STOPPING, 0, JC_OP_STATE_ARMED, JC_REASON_OP_ENABLE_RELEASED,
                         JC_OP_CTRL_TORQUE, 0};
  jc_can_frame f;
  jc_op_encode_ctrl_status(&f, 1, &s, 9);
  pd_rx_msg m;
  ASSERT_EQ(pd_rx_decode(1, &f, &m), PD_RX_STATUS);
  EXPECT_EQ(m.status.state, JC_STATE_STOPPING);
  EXPECT_EQ(m.status.op_state, JC_OP_STATE_ARMED);
  EXPECT_EQ(m.status.op_reason, JC_REASON_OP_ENABLE_RELEASED);
  EXPECT_EQ(m.counter, 9);
  char buf[200];
  pd_status_text(&m.status, buf, sizeof buf);
  EXPECT_STREQ(buf, "state=STOPPING op=ARMED reason=OP_ENABLE_RELEASED fault=NONE flags=0x02");
  EXPECT_EQ(pd_rx_decode(2, &f, &m), PD_RX_OTHER);  // another controller's
  f.data[0] ^= 1;
  EXPECT_EQ(pd_rx_decode(1, &f, &m), PD_RX_BAD);

  jc_op_encode_emcy(&f, 1, JC_REASON_OP_CRC, 0, JC_STATE_STOPPING, 3);
  ASSERT_EQ(pd_rx_decode(1, &f, &m), PD_RX_EMCY);
  EXPECT_EQ(m.emcy_reason, JC_REASON_OP_CRC);
  EXPECT_EQ(m.emcy_code, 0x8200);
  EXPECT_EQ(m.emcy_state, JC_STATE_STOPPING);

  jc_op_encode_heartbeat(&f, 1, JC_OP_NMT_OPERATIONAL);
  ASSERT_EQ(pd_rx_decode(1, &f, &m), PD_RX_HEARTBEAT);
  EXPECT_EQ(m.nmt, JC_OP_NMT_OPERATIONAL);
  f.len = 2;
  EXPECT_EQ(pd_rx_decode(1, &f, &m), PD_RX_BAD);
}

TEST(PendantLog, CandumpLine)
{
  jc_can_frame f = {0x190, 8, {0x01, 0, 0, 0, 0, 0, 0x2A, 0xFE}};
  char buf[96];
  size_t n = pd_candump_line(buf, sizeof buf, 1702877000123456789LL, "vcan0", &f);
  EXPECT_STREQ(buf, "(1702877000.123456) vcan0 190#0100000000002AFE\n");
  EXPECT_EQ(n, std::strlen(buf));
  jc_can_frame hb = {0x10, 0, {0}};
  pd_candump_line(buf, sizeof buf, 5000000LL, "can0", &hb);
  EXPECT_STREQ(buf, "(0.005000) can0 010#\n");
  EXPECT_EQ(pd_candump_line(buf, 20, 0, "vcan0", &f), 0u);  // too small: nothing half-written counts
}

}  // namespace
