// Teleoperation against jaco-hostsim, lockstep, source replay: a session that rests
// for 0.5 s, then pushes the space mouse's x axis to half its range for 0.5 s (with
// spacenavd's repeats every 20 ms), then lets go. With eq 6.2's map, device x is the
// base frame's x: the reference (JACO_FW_TELEOP) and the flange (FK of the measured q
// in JACO_FW_JOINTS) move along +x base and only after the push began, the reference
// never faster than v_Rm, and the run ends SAFE.
#include <gtest/gtest.h>

#include <lcm/lcm.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "hil_util.h"
#include "jaco_fw_joint_state_t.h"
#include "jaco_fw_teleop_t.h"

extern "C" {
#include "jaco/model.h"
}

using namespace hil;

namespace {

constexpr int kRunning = 4;
constexpr double kPeriod = 0.002;

struct Ref {
  long cycle;
  int mode, flags;
  double x[3], v[3];
};
struct Joints {
  long cycle;
  int state;
  double q[6];
};

void read_log(const std::string &path, std::vector<Ref> *refs, std::vector<Joints> *joints)
{
  lcm_eventlog_t *log = lcm_eventlog_create(path.c_str(), "r");
  ASSERT_NE(log, nullptr) << path;
  for (lcm_eventlog_event_t *ev; (ev = lcm_eventlog_read_next_event(log)) != nullptr;) {
    if (std::strcmp(ev->channel, "JACO_FW_TELEOP") == 0) {
      jaco_fw_teleop_t m;
      if (jaco_fw_teleop_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        Ref r{(long)m.cycle, m.mode, (int)(uint8_t)m.flags, {}, {}};
        for (int i = 0; i < 3; i++) {
          r.x[i] = m.x_ref_m[i];
          r.v[i] = m.v_ref_m_s[i];
        }
        refs->push_back(r);
        jaco_fw_teleop_t_decode_cleanup(&m);
      }
    } else if (std::strcmp(ev->channel, "JACO_FW_JOINTS") == 0) {
      jaco_fw_joint_state_t m;
      if (jaco_fw_joint_state_t_decode(ev->data, 0, (int)ev->datalen, &m) >= 0) {
        Joints j{(long)m.cycle, m.state, {}};
        for (int k = 0; k < 6; k++) j.q[k] = m.q_rad[k];
        joints->push_back(j);
        jaco_fw_joint_state_t_decode_cleanup(&m);
      }
    }
    lcm_eventlog_free_event(ev);
  }
  lcm_eventlog_destroy(log);
}

std::string push_session()
{
  std::string s = "# jaco-teleop-session 1\n0.000 motion 0 0 0 0 0 0\n";
  char line[96];
  for (int k = 0; k < 25; k++) {
    snprintf(line, sizeof line, "%.3f motion 175 0 0 0 0 0\n", 0.5 + 0.02 * k);
    s += line;
  }
  s += "1.000 motion 0 0 0 0 0 0\n";
  return s;
}

// jaco-fw replaying the push against hostsim (lockstep) for duration seconds of RUNNING.
FwRun run_push(const TempDir &d, const char *duration)
{
  const std::string session = d.file("push.session");
  {
    std::ofstream f(session);
    f << push_session();
  }
  Hostsim hs(d, {});
  EXPECT_TRUE(hs.up());
  FwRun r = run_fw(d, hs.link(),
                   {"--config", JACO_HOSTSIM_INI, "--controller", "nullspace_dyn", "--trajectory", "teleop",
                    "--teleop-source", "replay", "--teleop-replay", session, "--duration", duration});
  EXPECT_EQ(hs.finish(), 0);
  return r;
}

TEST(FwTeleopHil, ReplayedPushMovesTheFlangeAlongBaseX)
{
  TempDir d;
  FwRun r = run_push(d, "2.5");
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("teleop source          replay: 27 events, 27 replayed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final state            SAFE"), std::string::npos) << r.out;

  std::vector<Ref> refs;
  std::vector<Joints> joints;
  read_log(r.log, &refs, &joints);
  ASSERT_GT(refs.size(), 1200u) << "one JACO_FW_TELEOP per RUNNING cycle";
  std::map<long, const Joints *> by_cycle;
  size_t running = 0;
  for (const Joints &j : joints) {
    by_cycle[j.cycle] = &j;
    running += j.state == kRunning;
  }
  // Only RUNNING cycles carry a teleop reference.
  for (const Ref &x : refs) {
    auto it = by_cycle.find(x.cycle);
    ASSERT_NE(it, by_cycle.end()) << x.cycle;
    EXPECT_EQ(it->second->state, kRunning) << x.cycle;
  }
  EXPECT_LE(refs.size(), running + 1u);

  jc_model_t model;
  ASSERT_EQ(jc_model_init(&model, JC_MODEL_SCALAR_DOUBLE, nullptr), JCM_OK);
  static jc_model_data_t data;
  auto flange = [&](const Joints &j, double p[3]) {
    double T[16];
    jc_model_fk(&model, &data, j.q, T);
    for (int i = 0; i < 3; i++) p[i] = T[4 * i + 3];
  };
  const long c0 = refs.front().cycle;
  ASSERT_TRUE(by_cycle.count(c0));
  double p0[3];
  flange(*by_cycle[c0], p0);
  const Ref &r0 = refs.front();
  // Before the push (t < 0.5 s, the session's age included): nothing moves.
  double ref_rest = 0.0, flange_rest = 0.0, v_max = 0.0;
  for (const Ref &x : refs) {
    const double t = (double)(x.cycle - c0) * kPeriod;
    v_max = std::max(v_max, std::sqrt(x.v[0] * x.v[0] + x.v[1] * x.v[1] + x.v[2] * x.v[2]));
    if (t >= 0.49) continue;
    double p[3];
    flange(*by_cycle[x.cycle], p);
    for (int i = 0; i < 3; i++) {
      ref_rest = std::max(ref_rest, std::fabs(x.x[i] - r0.x[i]));
      flange_rest = std::max(flange_rest, std::fabs(p[i] - p0[i]));
    }
  }
  EXPECT_LT(ref_rest, 1e-6) << "the reference moved before the push";
  EXPECT_LT(flange_rest, 1e-3) << "the flange moved before the push";
  EXPECT_LE(v_max, 0.2 + 1e-6) << "v_Rm of eq 6.1";
  // After it (the last cycles): +x base, by eq 6.1 at half deflection with the dead
  // band (0.0947 m/s) for 0.5 s less the acceleration ramps: about 0.043 m.
  const Ref &rn = refs.back();
  double pn[3];
  flange(*by_cycle[rn.cycle], pn);
  const double ref_dx = rn.x[0] - r0.x[0], fl_dx = pn[0] - p0[0];
  EXPECT_GT(ref_dx, 0.03) << "reference x: " << r0.x[0] << " -> " << rn.x[0];
  EXPECT_LT(ref_dx, 0.06);
  EXPECT_LT(std::fabs(rn.x[1] - r0.x[1]), 0.005);
  EXPECT_LT(std::fabs(rn.x[2] - r0.x[2]), 0.005);
  EXPECT_GT(fl_dx, 0.03) << "flange x: " << p0[0] << " -> " << pn[0];
  EXPECT_GT(fl_dx, 5.0 * std::fabs(pn[1] - p0[1]));
  EXPECT_GT(fl_dx, 5.0 * std::fabs(pn[2] - p0[2]));
}

// jaco-fw-summary recomputes the teleop lines from the log as jaco-fw printed them.
TEST(FwTeleopHil, SummaryToolRecomputesTheTeleopLines)
{
  TempDir d;
  FwRun r = run_push(d, "1.5");
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  int rc = wait_exit(spawn({JACO_SUMMARY_EXE, r.log}, d.file("sum.out"), d.file("sum.err")), 120);
  ASSERT_EQ(rc, 0) << read_text(d.file("sum.err"));
  const std::string text = read_text(d.file("sum.out"));
  auto line = [](const std::string &all, const std::string &head) {
    const size_t p = all.find("\n" + head);
    return p == std::string::npos ? std::string() : all.substr(p + 1, all.find('\n', p + 1) - p - 1);
  };
  for (const char *head : {"teleop modes ", "teleop limited cycles ", "teleop reference max "}) {
    const std::string mine = line("\n" + r.out, head);
    EXPECT_FALSE(mine.empty()) << head << r.out;
    EXPECT_EQ(line("\n" + text, head), mine) << text;
  }
  rc = wait_exit(spawn({JACO_SUMMARY_EXE, r.log, "--period-ms", "0"}, d.file("bad.out"), d.file("bad.err")), 60);
  EXPECT_NE(rc, 0);
  EXPECT_NE(read_text(d.file("bad.err")).find("--period-ms"), std::string::npos);
}

// Refused before anything is opened: exit 2 naming the key, on a device that does
// not exist (opening it would be exit 3) and a record file never created.
TEST(FwTeleopHil, BadTeleopSettingsExitTwoBeforeAnythingIsOpened)
{
  TempDir d;
  const std::string bad_session = d.file("bad.session");
  {
    std::ofstream f(bad_session);
    f << "# jaco-teleop-session 1\n0 motion 1 2 3 4 5 6\n0.5 motion 1 2\n";
  }
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--teleop-source", "pendant"}, "teleop.source"},
      {{"--operator-can-interface", "vcan0", "--operator-require-enable=false"}, "operator.require_enable"},
      {{"--teleop-source", "replay"}, "teleop.replay"},
      {{"--teleop-source", "replay", "--teleop-replay", bad_session}, bad_session + ":3:"},
      {{"--teleop-source", "replay", "--teleop-replay", d.file("none.session")}, "none.session"},
      {{"--teleop-record", d.file("no/dir/rec.session")}, "does not exist"},
      {{"--teleop-map", "0,2,1,3,5,5"}, "teleop.map"},
      {{"--teleop-box-min-x-m", "0.7"}, "teleop.box_min_x_m"},
  };
  for (const Case &c : cases) {
    std::vector<std::string> args = {"--trajectory", "teleop", "--controller", "nullspace_dyn"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    FwRun r = run_fw(d, d.file("no-such-tty"), args);
    EXPECT_EQ(r.rc, 2) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("no-such-tty"), std::string::npos) << "the device was tried: " << r.err;
  }
  EXPECT_FALSE(wait_for_path(d.file("no/dir/rec.session"), 0.01));
}

}  // namespace
