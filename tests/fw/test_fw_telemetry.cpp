// jaco-fw's telemetry (fw_telem_record.h, fw_run.c): the clocks of utime and wall_utime
// (encoded from records here, and in a lockstep run against jaco-hostsim) and the start-up
// steps published with their state and phase.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "fw_telem_record.h"
#include "hil_util.h"
#include "jaco_fw_event_t.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_fw_status_t.h"

using namespace hil;

namespace {

constexpr int kPositionHold = 2, kTorqueEntry = 3, kRunning = 4;
constexpr int kPhaseDiscover = 1, kPhaseRun = 8;

struct Captured {
  std::vector<std::string> channels;
  jaco_fw_joint_state_t js{};
  jaco_fw_status_t st{};
  jaco_fw_event_t ev{};
  bool have_ev = false;
};

int capture(void *ctx, const char *channel, const uint8_t *msg, size_t n)
{
  Captured *c = static_cast<Captured *>(ctx);
  c->channels.push_back(channel);
  if (std::strcmp(channel, FW_CH_JOINTS) == 0) {
    return jaco_fw_joint_state_t_decode(msg, 0, (int)n, &c->js) < 0 ? -1 : 0;
  }
  if (std::strcmp(channel, FW_CH_STATUS) == 0) {
    return jaco_fw_status_t_decode(msg, 0, (int)n, &c->st) < 0 ? -1 : 0;
  }
  if (std::strcmp(channel, FW_CH_EVENT) == 0) {
    c->have_ev = true;
    return jaco_fw_event_t_decode(msg, 0, (int)n, &c->ev) < 0 ? -1 : 0;
  }
  return 0;
}

fw_telem_rec cycle_rec(uint8_t time_base)
{
  fw_telem_rec r;
  std::memset(&r, 0, sizeof r);
  r.kind = FW_REC_CYCLE;
  r.time_base = time_base;
  r.phase = 15;  // TEST_TORQUE
  r.period_ns = 2000000;
  r.cyc.cycle = 41;
  r.cyc.t_ns = 123456789012LL;
  r.cyc.state = 3;
  return r;
}

TEST(FwTelemetry, RealtimeStampsThePortClockInBothFields)
{
  fw_telem_rec r = cycle_rec(FW_TIME_MONOTONIC);
  uint8_t buf[FW_TELEM_MSG_MAX];
  Captured c;
  ASSERT_EQ(fw_telem_encode(&r, buf, sizeof buf, capture, &c), 0);
  ASSERT_EQ(c.channels.size(), 2u);
  EXPECT_EQ(c.js.utime, 123456789LL);
  EXPECT_EQ(c.js.wall_utime, 123456789LL);
  EXPECT_EQ(c.st.utime, 123456789LL);
  EXPECT_EQ(c.st.wall_utime, 123456789LL);
  EXPECT_EQ(c.st.time_base, 0);
  EXPECT_EQ(c.st.phase, 15);
  EXPECT_EQ(c.st.state, 3);
}

TEST(FwTelemetry, LockstepStampsCycleTimesPeriodAndKeepsTheWallClock)
{
  fw_telem_rec r = cycle_rec(FW_TIME_SIMULATED);
  uint8_t buf[FW_TELEM_MSG_MAX];
  Captured c;
  ASSERT_EQ(fw_telem_encode(&r, buf, sizeof buf, capture, &c), 0);
  EXPECT_EQ(c.js.utime, 41 * 2000LL);
  EXPECT_EQ(c.js.wall_utime, 123456789LL);
  EXPECT_EQ(c.st.utime, 41 * 2000LL);
  EXPECT_EQ(c.st.time_base, 1);
  // A period that is not a whole number of microseconds does not drift.
  r.period_ns = 2500;
  r.cyc.cycle = 1000001;
  ASSERT_EQ(fw_telem_encode(&r, buf, sizeof buf, capture, &c), 0);
  EXPECT_EQ(c.js.utime, 2500002LL);

  fw_telem_rec e;
  std::memset(&e, 0, sizeof e);
  e.kind = FW_REC_EVENT;
  e.time_base = FW_TIME_SIMULATED;
  e.period_ns = 2000000;
  e.ev.cycle = 58;
  e.ev.from = 3;
  e.ev.to = 4;
  e.ev.joint = 0xFF;
  e.ev_t_ns = 5000000LL;
  ASSERT_EQ(fw_telem_encode(&e, buf, sizeof buf, capture, &c), 0);
  ASSERT_TRUE(c.have_ev);
  EXPECT_EQ(c.ev.utime, 58 * 2000LL);
  EXPECT_EQ(c.ev.wall_utime, 5000LL);
  jaco_fw_event_t_decode_cleanup(&c.ev);
}

// One lockstep run of the main job's kind, read back from its log.
class FwTelemetryRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite()
  {
    dir_ = new TempDir;
    Hostsim hs(*dir_, {"--no-friction", "--no-armature"});
    ASSERT_TRUE(hs.up());
    run_ = new FwRun(run_fw(*dir_, hs.link(), {"--trajectory", "sinusoid", "--duration", "2"}));
    EXPECT_EQ(hs.finish(), 0);
    ASSERT_EQ(run_->rc, 0) << run_->out << run_->err;
    log_ = new FwLog(read_fw_log(run_->log));
  }
  static void TearDownTestSuite()
  {
    delete log_;
    delete run_;
    delete dir_;
  }
  void SetUp() override
  {
    ASSERT_NE(log_, nullptr);
    ASSERT_GT(log_->joints.size(), 1000u);
    ASSERT_EQ(log_->joints.size(), log_->status.size());
  }
  static TempDir *dir_;
  static FwRun *run_;
  static FwLog *log_;
};
TempDir *FwTelemetryRun::dir_ = nullptr;
FwRun *FwTelemetryRun::run_ = nullptr;
FwLog *FwTelemetryRun::log_ = nullptr;

TEST_F(FwTelemetryRun, JointsUtimeStepsByThePeriodAndSpansTheSimulatedRun)
{
  const auto &J = log_->joints;
  long running = 0;
  for (size_t i = 0; i < J.size(); i++) {
    EXPECT_EQ(J[i].utime, J[i].cycle * 2000LL) << "message " << i;
    if (i) {
      ASSERT_EQ(J[i].utime - J[i - 1].utime, 2000LL) << "cycle " << J[i].cycle;
      ASSERT_GE(J[i].wall_utime, J[i - 1].wall_utime) << "cycle " << J[i].cycle;
    }
    running += J[i].state == kRunning;
  }
  // 2 s of RUNNING: 1000 cycles of 2 ms simulated (jaco-fw stops after the duration's
  // last), the span covers them and the start-up and the stop around them.
  EXPECT_EQ(running, 1000);
  EXPECT_GE(J.back().utime - J.front().utime, 2000000LL);
  EXPECT_EQ(J.back().utime - J.front().utime, (long long)(J.size() - 1) * 2000LL);
  for (const auto &s : log_->status) {
    ASSERT_EQ(s.time_base, 1) << "cycle " << s.cycle;
    ASSERT_EQ(s.utime, s.cycle * 2000LL) << "cycle " << s.cycle;
  }
  ASSERT_FALSE(log_->events.empty());
  for (const auto &e : log_->events) EXPECT_EQ(e.utime, e.cycle * 2000LL) << "event at cycle " << e.cycle;
}

TEST_F(FwTelemetryRun, StartupStepsArePublishedWithTheirPhaseNoneMissing)
{
  const auto &S = log_->status;
  // The first message is the discovery, the first start-up step.
  EXPECT_EQ(S.front().cycle, 1);
  EXPECT_EQ(S.front().phase, kPhaseDiscover);
  EXPECT_EQ(S.front().state, kPositionHold);  // the state after the step
  size_t first_run = 0;
  while (first_run < S.size() && S[first_run].state != kRunning) first_run++;
  ASSERT_LT(first_run, S.size());
  ASSERT_GT(first_run, 20u) << "the start-up is tens of steps (discovery .. torque entry)";
  for (size_t i = 1; i <= first_run; i++) {
    ASSERT_EQ(S[i].cycle, S[i - 1].cycle + 1) << "a start-up step is missing before cycle " << S[i].cycle;
  }
  size_t entry = 0;
  for (size_t i = 0; i < first_run; i++) {
    EXPECT_NE(S[i].phase, kPhaseRun) << "cycle " << S[i].cycle;
    entry += S[i].state == kTorqueEntry;
  }
  EXPECT_GT(entry, 10u) << "the torque entry's steps (gravity / test torques) are published";
  // The step that entered RUN is the last start-up record, published as TORQUE_ENTRY (the
  // RUNNING messages are the control cycles); RUN's first cycle follows.
  long to_running = -1;
  for (const auto &e : log_->events)
    if (e.to == kRunning) to_running = e.cycle;
  EXPECT_EQ(to_running, S[first_run - 1].cycle);
  EXPECT_EQ(S[first_run - 1].state, kTorqueEntry);
  EXPECT_EQ(S[first_run].phase, kPhaseRun);
  // As many start-up records as jaco-fw counted start-up steps, as many RUNNING ones as cycles.
  const std::string key = "torque mode on all joints after ";
  const size_t at = run_->err.find(key);
  ASSERT_NE(at, std::string::npos) << run_->err;
  EXPECT_EQ(std::stol(run_->err.substr(at + key.size())), (long)first_run);
}

}  // namespace
