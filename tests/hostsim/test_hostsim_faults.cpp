// Every fault kind observable on the bus, and lockstep determinism (two runs, identical
// bytes, truth and command records). In-process: the Sim without a pty (feed_rx/take_tx),
// the same code path as the link minus the kernel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "client.hpp"

using namespace hstest;

namespace {

constexpr uint8_t kJ0 = RS_ADDR_JOINT_FIRST;

class Bus {
 public:
  explicit Bus(hostsim::SimOptions o) {
    o.no_link = true;
    o.mode = hostsim::SimMode::kLockstep;
    if (o.model_path.empty()) o.model_path = model_path();
    framing_ = static_cast<rs_framing_t>(o.framing);
    rs_stream_init(&rx_, framing_);
    std::string err;
    ok = sim.init(o, &err);
    EXPECT_TRUE(ok) << err;
  }
  void send(const std::vector<rs_msg_t>& v) {
    std::vector<uint8_t> bytes;
    for (const rs_msg_t& m : v) {
      uint8_t b[RS_FRAME_MAX];
      size_t n = 0;
      rs_frame_encode(framing_, &m, b, sizeof b, &n);
      bytes.insert(bytes.end(), b, b + n);
    }
    sim.feed_rx(bytes.data(), bytes.size());
  }
  std::vector<rs_msg_t> recv() {
    const std::vector<uint8_t> tx = sim.take_tx();
    all_tx.insert(all_tx.end(), tx.begin(), tx.end());
    std::vector<rs_msg_t> out;
    for (uint8_t b : tx) {
      rs_msg_t m;
      if (rs_stream_push(&rx_, b, &m)) out.push_back(m);
    }
    return out;
  }
  std::vector<rs_msg_t> cycle(uint16_t cmd, const std::array<float, 6>& pos = {}, const std::array<float, 6>& tau = {}) {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) {
      const uint8_t a = static_cast<uint8_t>(kJ0 + j);
      if (cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES) v.push_back(pos_torque(a, pos[j], tau[j]));
      else if (cmd == RS_CMD_GET_POSITION_COMMAND) v.push_back(position_cmd(a, pos[j]));
      else v.push_back(req(cmd, a));
    }
    send(v);
    return recv();
  }
  rs_msg_t one(const rs_msg_t& m) {
    send({m});
    std::vector<rs_msg_t> r = recv();
    EXPECT_EQ(r.size(), 1u);
    return r.empty() ? rs_msg_t{} : r[0];
  }
  hostsim::Sim sim;
  bool ok = false;
  std::vector<uint8_t> all_tx;
  rs_stream_t rx_{};
  rs_framing_t framing_;
};

hostsim::SimOptions with_fault(const std::string& spec) {
  hostsim::SimOptions o;
  hostsim::FaultSpec f;
  std::string err;
  EXPECT_TRUE(hostsim::parse_fault(spec, &f, &err)) << err;
  o.faults.push_back(f);
  return o;
}

std::array<float, 6> pos_of(const std::vector<rs_msg_t>& r, uint16_t cmd) {
  std::array<float, 6> p{};
  for (const rs_msg_t& m : of_cmd(r, cmd)) p[m.src - kJ0] = f32(m, 1);
  return p;
}

TEST(HostsimFaults, SpecsAreParsedAndBadOnesExplained) {
  hostsim::FaultSpec f;
  std::string err;
  ASSERT_TRUE(hostsim::parse_fault("silent:joint=3,t=2.0", &f, &err));
  EXPECT_EQ(f.kind, hostsim::FaultSpec::kSilent);
  EXPECT_EQ(f.joint, 2);
  EXPECT_DOUBLE_EQ(f.t_s, 2.0);
  ASSERT_TRUE(hostsim::parse_fault("nan:joint=2,t=1.5,field=torque", &f, &err));
  EXPECT_EQ(f.field, "torque");
  ASSERT_TRUE(hostsim::parse_fault("corrupt:rate=1e-4", &f, &err));
  EXPECT_DOUBLE_EQ(f.rate, 1e-4);
  EXPECT_EQ(f.joint, -1);
  for (const char* bad : {"bogus:rate=1", "drop", "drop:rate=2", "silent:t=1", "late:joint=1", "stuck:joint=7",
                          "nan:joint=2,field=pressure", "drop:rate=0.1,speed=3", "overheat:joint=1,t=-1"}) {
    err.clear();
    EXPECT_FALSE(hostsim::parse_fault(bad, &f, &err)) << bad;
    EXPECT_NE(err.find("bad --fault"), std::string::npos) << bad;
  }
}

TEST(HostsimFaults, DropLosesAboutTheRateOfReplies) {
  Bus bus(with_fault("drop:rate=0.3"));
  ASSERT_TRUE(bus.ok);
  size_t got = 0;
  for (int k = 0; k < 200; ++k) got += bus.cycle(RS_CMD_GET_ACTUALPOSITION).size();
  const double lost = 1.0 - static_cast<double>(got) / 1200.0;
  EXPECT_GT(lost, 0.25);
  EXPECT_LT(lost, 0.35);
  EXPECT_EQ(bus.sim.stats().replies_dropped, 1200u - got);
}

TEST(HostsimFaults, CorruptFlipsBitsThatTheFramedDecoderCatches) {
  hostsim::SimOptions o = with_fault("corrupt:rate=0.002,joint=4");
  o.framing = RS_FRAMING_FRAMED;
  Bus bus(o);
  ASSERT_TRUE(bus.ok);
  size_t got = 0;
  for (int k = 0; k < 200; ++k) got += bus.cycle(RS_CMD_GET_ACTUALPOSITION).size();
  EXPECT_GT(bus.sim.stats().bytes_corrupted, 0u);
  EXPECT_GT(bus.rx_.stats.crc_failures, 0u);
  EXPECT_LT(got, 1200u);
  EXPECT_EQ(bus.all_tx.size(), 1200u * RS_FRAMED_SIZE) << "corruption keeps the length";
  EXPECT_GE(got, 1000u) << "only joint 4 is affected";
}

TEST(HostsimFaults, LateRepliesArriveCyclesLater) {
  Bus bus(with_fault("late:joint=2,us=3000"));
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  EXPECT_EQ(r.size(), 5u);
  EXPECT_TRUE(of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0 + 1).empty());
  r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  EXPECT_EQ(r.size(), 5u);
  r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);  // cycle 3: joint 2's reply of cycle 1 (3 ms = 2 cycles)
  EXPECT_EQ(of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0 + 1).size(), 1u);
  EXPECT_EQ(r.size(), 6u);
}

TEST(HostsimFaults, SilentActuatorStopsAnsweringAtT) {
  Bus bus(with_fault("silent:joint=3,t=0.01"));
  ASSERT_TRUE(bus.ok);
  uint32_t faults = 0;
  bus.sim.set_truth_observer([&](const hostsim::Truth& t) { faults = t.faults[2]; });
  for (int k = 0; k < 5; ++k) EXPECT_EQ(bus.cycle(RS_CMD_GET_ACTUALPOSITION).size(), 6u) << k;
  EXPECT_EQ(faults, 0u);
  for (int k = 0; k < 10; ++k) {
    const std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
    EXPECT_EQ(r.size(), 5u);
    EXPECT_TRUE(of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0 + 2).empty());
  }
  EXPECT_EQ(faults, 1u);
  EXPECT_GT(bus.sim.time_s(), 0.025) << "cycles still advance with a silent joint";
}

TEST(HostsimFaults, NanFieldReadsNanFromT) {
  Bus bus(with_fault("nan:joint=2,t=0.004,field=torque"));
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  EXPECT_TRUE(std::isfinite(f32(of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0 + 1)[0], 3)));
  for (int k = 0; k < 3; ++k) r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  const rs_msg_t m = of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0 + 1)[0];
  EXPECT_TRUE(std::isnan(f32(m, 3)));
  EXPECT_TRUE(std::isfinite(f32(m, 1))) << "only the chosen field";
  rs_motion_state_t ms;
  ASSERT_EQ(rs_dec_actual_position(&m, &ms), RS_OK);
  EXPECT_EQ(ms.nonfinite_mask, 1u << 3);
}

TEST(HostsimFaults, OverheatRaisesTemperatureErrorAndDeratesTorque) {
  Bus bus(with_fault("overheat:joint=4,t=0.004,temp=82"));
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
  EXPECT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR).empty());
  const std::array<float, 6> p = pos_of(r, RS_CMD_SEND_ALL_VALUES_1);
  for (int k = 0; k < 3; ++k) r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p);
  const std::vector<rs_msg_t> e = of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 3);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(u32(e[0], 1), static_cast<uint32_t>(RS_ERROR_TEMPERATURE_1));
  rs_all_values_2_t v2;
  ASSERT_EQ(rs_dec_all_values_2(&of_cmd(r, RS_CMD_SEND_ALL_VALUES_2, kJ0 + 3)[0], &v2), RS_OK);
  EXPECT_GE(v2.temperature_degC, 75.0f);
  // Torque mode on joint 4 with a 5 Nm command: the derated actuator applies 3.6 Nm, not 5.
  std::array<float, 6> tau{};
  for (const rs_msg_t& m : of_cmd(r, RS_CMD_SEND_ALL_VALUES_1)) tau[m.src - kJ0] = f32(m, 3);
  bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p, tau);
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, kJ0 + 3);
  EXPECT_EQ(u32(bus.one(m), 0), RS_TORQUE_VALID);
  rs_enc_switch_mode_request(&m, kJ0 + 3, RS_CTRL_MODE_TORQUE);
  EXPECT_EQ(u32(bus.one(m), 0), RS_MODE_REPLY_TORQUE);
  tau[3] = 5.0f;
  double peak = 0;
  for (int k = 0; k < 10; ++k) {
    bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p, tau);
    peak = std::max(peak, std::fabs(bus.sim.actuator(3).tau_applied_dh_Nm()));
  }
  EXPECT_LE(peak, 3.6 + 1e-9);
  EXPECT_GT(peak, 3.5);
}

TEST(HostsimFaults, StuckEncoderFreezesTheReportedPosition) {
  Bus bus(with_fault("stuck:joint=5,t=0.004"));
  ASSERT_TRUE(bus.ok);
  std::array<float, 6> p = pos_of(bus.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_SEND_ACTUALPOSITION);
  p[4] += 10.0f;
  std::vector<rs_msg_t> r;
  float first = 0;
  for (int k = 0; k < 300; ++k) {
    r = bus.cycle(RS_CMD_GET_POSITION_COMMAND, p);
    if (k == 3) first = f32(of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 4)[0], 1);
  }
  const float last = f32(of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 4)[0], 1);
  EXPECT_EQ(first, last) << "reported position frozen";
  EXPECT_EQ(f32(of_cmd(r, RS_CMD_SEND_POSITION_CURRENT, kJ0 + 4)[0], 2), 0.0f) << "velocity reads 0";
  const double true_deg = bus.sim.arm().q_rad()[4] * 180.0 / 3.14159265358979 + 180.0;
  EXPECT_NEAR(true_deg, p[4], 0.5) << "the joint itself moved";
}

TEST(HostsimFaults, TorqueSignFlipInvertsOnlyTheReportedTorque) {
  hostsim::SimOptions a, b;
  b.torque_sign_flip = 1u << 1;  // joint 2
  Bus pa(a), pb(b);
  ASSERT_TRUE(pa.ok && pb.ok);
  const std::vector<rs_msg_t> ra = pa.cycle(RS_CMD_GET_ACTUALPOSITION), rb = pb.cycle(RS_CMD_GET_ACTUALPOSITION);
  ASSERT_EQ(ra.size(), 6u);
  ASSERT_EQ(rb.size(), 6u);
  EXPECT_GT(std::fabs(f32(ra[1], 3)), 1.0f);
  EXPECT_EQ(f32(rb[1], 3), -f32(ra[1], 3)) << "same seed, same noise, opposite sign";
  EXPECT_EQ(f32(rb[2], 3), f32(ra[2], 3));
  EXPECT_EQ(f32(rb[1], 1), f32(ra[1], 1));
}

TEST(HostsimLockstep, CycleRulesRepeatedJointAndCycleSet) {
  {
    Bus bus{hostsim::SimOptions{}};
    ASSERT_TRUE(bus.ok);
    bus.send({req(RS_CMD_GET_ACTUALPOSITION, kJ0)});
    EXPECT_TRUE(bus.recv().empty()) << "an open cycle waits for the other joints";
    EXPECT_EQ(bus.sim.time_s(), 0.0);
    bus.send({req(RS_CMD_GET_ACTUALPOSITION, kJ0)});  // joint 1 again: closes the open cycle
    const std::vector<rs_msg_t> r = bus.recv();
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].src, kJ0);
    EXPECT_NEAR(bus.sim.time_s(), 0.002, 1e-12);
    EXPECT_EQ(bus.sim.stats().cycles, 1u);
    // Settings are answered at once and do not step.
    rs_msg_t m;
    rs_enc_torque_validation_request(&m, kJ0 + 2);
    EXPECT_EQ(bus.one(m).cmd, RS_CMD_SEND_TORQUE_VALIDATION);
    const rs_msg_t t = bus.one(req(RS_CMD_GET_TEMPERATURE, kJ0 + 2));
    EXPECT_EQ(t.cmd, RS_CMD_SET_TEMPERATURE);
    EXPECT_NEAR(f32(t, 0), 23.0, 0.5);
    const rs_msg_t n = bus.one(req(RS_CMD_FEEDTHROUGH, kJ0 + 2));  // not emulated: NACK
    EXPECT_EQ(n.cmd, RS_CMD_NACK);
    EXPECT_EQ(u32(n, 0), static_cast<uint32_t>(RS_CMD_FEEDTHROUGH));
    EXPECT_NEAR(bus.sim.time_s(), 0.002, 1e-12);
  }
  {
    hostsim::SimOptions o;
    o.cycle_set = 1u << 0;  // joint 1 alone closes a cycle
    Bus bus(o);
    ASSERT_TRUE(bus.ok);
    for (int k = 0; k < 10; ++k) {
      bus.send({req(RS_CMD_GET_ACTUALPOSITION, kJ0 + 3)});  // outside the set: at once
      EXPECT_EQ(bus.recv().size(), 1u);
      bus.send({req(RS_CMD_GET_ACTUALPOSITION, kJ0)});
      EXPECT_EQ(bus.recv().size(), 1u);
    }
    EXPECT_NEAR(bus.sim.time_s(), 0.020, 1e-12);
  }
}

TEST(HostsimLockstep, IdleLinkClosesAPartialCycle) {
  hostsim::SimOptions o;
  o.mode = hostsim::SimMode::kLockstep;
  o.lockstep_idle_ms = 20;
  SimRunner run(o);
  std::string err;
  ASSERT_TRUE(run.start(&err)) << err;
  Client c;
  ASSERT_TRUE(c.open(run.link(), RS_FRAMING_RAW));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(c.send(req(RS_CMD_GET_ACTUALPOSITION, kJ0 + 1)));
  const std::vector<rs_msg_t> r = c.recv(1, 3.0);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].src, kJ0 + 1);
  EXPECT_GE(dt, 0.019) << "not before the idle time";
  c.close_port();
  run.stop();
  EXPECT_EQ(run.sim().stats().idle_closed_cycles, 1u);
  EXPECT_NEAR(run.sim().time_s(), 0.002, 1e-12);
}

TEST(HostsimErrors, OverspeedInTorqueModeRaisesVelocityErrorAndHolds) {
  Bus bus{hostsim::SimOptions{}};
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  std::array<float, 6> pos{}, tau{};
  for (const rs_msg_t& m : of_cmd(r, RS_CMD_SEND_ACTUALPOSITION)) {
    pos[m.src - kJ0] = f32(m, 1);
    tau[m.src - kJ0] = f32(m, 3);
  }
  bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, kJ0 + 5);
  ASSERT_EQ(u32(bus.one(m), 0), RS_TORQUE_VALID);
  rs_enc_switch_mode_request(&m, kJ0 + 5, RS_CTRL_MODE_TORQUE);
  ASSERT_EQ(u32(bus.one(m), 0), RS_MODE_REPLY_TORQUE);
  // 6 Nm on the wrist spins it past 1.5 x 122 deg/s within a fraction of a second.
  tau[5] += 6.0f;
  int first = -1;
  for (int k = 0; k < 500 && first < 0; ++k) {
    r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
    for (const rs_msg_t& e : of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 5))
      if (u32(e, 1) == RS_ERROR_VELOCITY) first = k;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(bus.sim.actuator(5).mode(), hostsim::ActMode::kPosition) << "the actuator holds after overspeed";
  EXPECT_EQ(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 5)[0], 3) & 1u, 0u);
  EXPECT_NE(u32(of_cmd(r, RS_CMD_SEND_ALL_VALUES_3, kJ0 + 5)[0], 3) & (1u << (16 + RS_ERROR_VELOCITY)), 0u);
  for (int k = 0; k < 500; ++k) bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
  EXPECT_LT(std::fabs(bus.sim.arm().qd_rads()[5]), 0.05) << "and comes to rest";
}

TEST(HostsimErrors, PositionCommandWithUnequalWordsIsIgnoredAndReported) {
  Bus bus{hostsim::SimOptions{}};
  ASSERT_TRUE(bus.ok);
  std::array<float, 6> p = pos_of(bus.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_SEND_ACTUALPOSITION);
  std::vector<rs_msg_t> v;
  for (size_t j = 0; j < 6; ++j) {
    rs_msg_t m = position_cmd(static_cast<uint8_t>(kJ0 + j), p[j]);
    if (j == 2) rs_msg_set_f32(&m, 1, p[j] + 30.0f);  // word 1 differs from word 0
    v.push_back(m);
  }
  bus.send(v);
  const std::vector<rs_msg_t> r = bus.recv();
  const std::vector<rs_msg_t> e = of_cmd(r, RS_CMD_REPORT_ERROR);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].src, kJ0 + 2);
  EXPECT_EQ(u32(e[0], 1), static_cast<uint32_t>(RS_ERROR_COMMAND));
  EXPECT_EQ(bus.sim.stats().bad_position_words, 1u);
}

TEST(HostsimErrors, PositionLimitBeyond27p7TurnsIsReported) {
  hostsim::SimOptions o;
  o.initial_robot_deg = {275.0, 167.5, 57.5, 240.7, 82.7, 27.7 * 360.0 - 1.0};
  Bus bus(o);
  ASSERT_TRUE(bus.ok);
  std::array<float, 6> p = pos_of(bus.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_SEND_ACTUALPOSITION);
  EXPECT_NEAR(p[5], 27.7 * 360.0 - 1.0, 0.01);
  EXPECT_TRUE(of_cmd(bus.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_REPORT_ERROR).empty());
  p[5] += 3.0f;  // past the limit
  std::vector<rs_msg_t> r;
  for (int k = 0; k < 200; ++k) r = bus.cycle(RS_CMD_GET_POSITION_COMMAND, p);
  const std::vector<rs_msg_t> e = of_cmd(r, RS_CMD_REPORT_ERROR, kJ0 + 5);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(u32(e[0], 1), static_cast<uint32_t>(RS_ERROR_POSITION_LIMITATION));
}

// Joint 1 in torque mode, commanded its holding torque plus 0.3 Nm (below its 0.5 Nm
// Coulomb friction) for 0.5 s; returns how far it turned (deg).
double creep_deg(double friction_comp) {
  hostsim::SimOptions o;
  o.friction_comp = friction_comp;
  Bus bus(o);
  EXPECT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
  std::array<float, 6> pos{}, tau{};
  for (const rs_msg_t& m : of_cmd(r, RS_CMD_SEND_ACTUALPOSITION)) {
    pos[m.src - kJ0] = f32(m, 1);
    tau[m.src - kJ0] = f32(m, 3);
  }
  bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
  rs_msg_t m;
  rs_enc_torque_validation_request(&m, kJ0);
  EXPECT_EQ(u32(bus.one(m), 0), RS_TORQUE_VALID);
  rs_enc_switch_mode_request(&m, kJ0, RS_CTRL_MODE_TORQUE);
  EXPECT_EQ(u32(bus.one(m), 0), RS_MODE_REPLY_TORQUE);
  const double q0 = bus.sim.arm().q_rad()[0];
  tau[0] += 0.3f;
  for (int k = 0; k < 250; ++k) {
    r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
    EXPECT_TRUE(of_cmd(r, RS_CMD_REPORT_ERROR).empty());
  }
  return std::fabs(bus.sim.arm().q_rad()[0] - q0) * 180.0 / 3.14159265358979;
}

TEST(HostsimActuatorLoop, FrictionCompensationLetsTorqueBelowCoulombMove) {
  const double plain = creep_deg(0.0), comp = creep_deg(0.9);
  std::printf("joint 1, Fc - 0.2 Nm for 0.5 s: %.3f deg plain, %.3f deg with 90 %% compensation\n", plain, comp);
  EXPECT_LT(plain, 0.5);
  EXPECT_GT(comp, 10 * plain);
  EXPECT_GT(comp, 1.0);
}

// A scripted run: discovery, torque-mode entry, 1 s of torque commands with a sinusoid
// on top of the measured holding torques; noise, drops and corruption on.
struct Script {
  std::vector<uint8_t> tx;
  std::vector<double> truth;
  std::string record;
};

Script run_script(uint64_t seed) {
  const std::string rec = tmp_path("rec_" + std::to_string(seed) + "_" + std::to_string(std::rand()));
  hostsim::SimOptions o;
  o.seed = seed;
  o.record_path = rec;
  o.arm.perturb_pct = 5;
  o.arm.payload_kg = 0.5;
  for (const char* s : {"drop:rate=0.01", "corrupt:rate=1e-4", "late:joint=6,us=2500,t=0.5"}) {
    hostsim::FaultSpec f;
    std::string err;
    EXPECT_TRUE(hostsim::parse_fault(s, &f, &err));
    o.faults.push_back(f);
  }
  Script out;
  {
    Bus bus(o);
    bus.sim.set_truth_observer([&](const hostsim::Truth& t) {
      out.truth.push_back(t.t_s);
      for (size_t j = 0; j < 6; ++j) {
        out.truth.push_back(t.q_dh_rad[j]);
        out.truth.push_back(t.qd_dh_rads[j]);
        out.truth.push_back(t.tau_motor_Nm[j]);
        out.truth.push_back(t.tau_sensor_Nm[j]);
      }
    });
    std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
    std::array<float, 6> pos{}, tau{};
    for (const rs_msg_t& m : of_cmd(r, RS_CMD_SEND_ACTUALPOSITION)) {
      pos[m.src - kJ0] = f32(m, 1);
      tau[m.src - kJ0] = f32(m, 3);
    }
    bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, tau);
    for (uint8_t a = kJ0; a < kJ0 + 6; ++a) {
      rs_msg_t m;
      rs_enc_torque_validation_request(&m, a);
      bus.send({m});
      rs_enc_switch_mode_request(&m, a, RS_CTRL_MODE_TORQUE);
      bus.send({m});
      bus.recv();
    }
    for (int k = 0; k < 500; ++k) {
      std::array<float, 6> t = tau;
      for (size_t j = 0; j < 6; ++j) t[j] += 0.2f * static_cast<float>(std::sin(0.02 * k + static_cast<double>(j)));
      bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, pos, t);
    }
    out.tx = bus.all_tx;
  }
  std::ifstream f(rec);
  std::stringstream ss;
  ss << f.rdbuf();
  out.record = ss.str();
  std::remove(rec.c_str());
  return out;
}

TEST(HostsimDeterminism, TwoLockstepRunsAreBitIdentical) {
  const Script a = run_script(42), b = run_script(42), c = run_script(43);
  ASSERT_GT(a.tx.size(), 500u * 18u * 20u * 9u / 10u);
  ASSERT_GT(a.truth.size(), 500u * 25u);
  EXPECT_EQ(a.tx, b.tx) << "reply bytes identical";
  ASSERT_EQ(a.truth.size(), b.truth.size());
  EXPECT_EQ(0, std::memcmp(a.truth.data(), b.truth.data(), a.truth.size() * sizeof(double))) << "truth bit-identical";
  EXPECT_EQ(a.record, b.record) << "command records identical";
  EXPECT_GT(std::count(a.record.begin(), a.record.end(), '\n'), 3000);
  // The comparison can fail: another seed gives other noise, drops and parameters.
  EXPECT_NE(a.tx, c.tx);
}

}  // namespace

// ---------------------------------------------------------------- lying actuators
namespace {

TEST(HostsimLyingFaults, SpecsAreParsedAndBadOnesExplained) {
  hostsim::FaultSpec f;
  std::string err;
  ASSERT_TRUE(hostsim::parse_fault("dup:joint=2,t=0.5,differ=1", &f, &err)) << err;
  EXPECT_EQ(f.kind, hostsim::FaultSpec::kDup);
  EXPECT_EQ(f.joint, 1);
  EXPECT_TRUE(f.differ);
  EXPECT_DOUBLE_EQ(f.rate, 1.0) << "dup without rate: every burst";
  ASSERT_TRUE(hostsim::parse_fault("stale:joint=3,t=1,n=4", &f, &err)) << err;
  EXPECT_EQ(f.kind, hostsim::FaultSpec::kStale);
  EXPECT_EQ(f.n, 4);
  ASSERT_TRUE(hostsim::parse_fault("wrongsrc:joint=4,as=5,t=2", &f, &err)) << err;
  EXPECT_EQ(f.as, 4);
  ASSERT_TRUE(hostsim::parse_fault("jump:joint=2,t=1.5,deg=-3,field=position", &f, &err)) << err;
  EXPECT_DOUBLE_EQ(f.deg, -3.0);
  ASSERT_TRUE(hostsim::parse_fault("creep:joint=6,t=1,deg_per_cycle=1.2", &f, &err)) << err;
  EXPECT_DOUBLE_EQ(f.deg_per_cycle, 1.2);
  for (const char* bad :
       {"dup:t=1", "dup:joint=2,differ=2", "dup:joint=2,rate=1.5", "stale:t=1", "stale:joint=1,n=0",
        "stale:joint=1,n=2.5", "wrongsrc:joint=1", "wrongsrc:joint=1,as=1", "wrongsrc:joint=1,as=7",
        "jump:joint=1", "jump:deg=3", "jump:joint=1,deg=3,field=velocity", "jump:joint=1,deg=x",
        "creep:joint=1", "creep:joint=1,deg_per_cycle=nan", "creep:joint=1,deg=1", "stale:joint=1,as=2",
        "drop:rate=0.1,n=3", "jump:joint=1,deg=3,differ=1"}) {
    err.clear();
    EXPECT_FALSE(hostsim::parse_fault(bad, &f, &err)) << bad;
    EXPECT_NE(err.find("bad --fault"), std::string::npos) << bad;
  }
}

TEST(HostsimLyingFaults, DupSendsTheFirstReplyTwiceAndDifferChangesTheCopy) {
  for (const bool differ : {false, true}) {
    Bus bus(with_fault(differ ? "dup:joint=2,t=0.004,differ=1" : "dup:joint=2,t=0.004"));
    ASSERT_TRUE(bus.ok);
    uint32_t bits = 0;
    bus.sim.set_truth_observer([&](const hostsim::Truth& t) { bits = t.faults[1]; });
    std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
    EXPECT_EQ(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 1).size(), 1u) << "not before t";
    const std::array<float, 6> p = pos_of(r, RS_CMD_SEND_ALL_VALUES_1);
    for (int k = 0; k < 3; ++k) r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p);
    const std::vector<rs_msg_t> d = of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 1);
    ASSERT_EQ(d.size(), 2u) << "the same reply type twice in one burst";
    EXPECT_EQ(of_cmd(r, RS_CMD_SEND_ALL_VALUES_2, kJ0 + 1).size(), 1u) << "only the first reply";
    EXPECT_EQ(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 2).size(), 1u) << "only joint 2";
    if (differ) {
      EXPECT_FLOAT_EQ(f32(d[1], 1), f32(d[0], 1) + hostsim::kDupDifferDeg);
      EXPECT_EQ(f32(d[1], 2), f32(d[0], 2)) << "the other words as the first copy";
    } else {
      EXPECT_EQ(0, std::memcmp(d[0].data, d[1].data, sizeof d[0].data)) << "identical copies";
    }
    EXPECT_EQ(bits, static_cast<uint32_t>(hostsim::kFaultDup));
  }
}

TEST(HostsimLyingFaults, StaleResendsThePreviousBurstByteForByteNTimes) {
  Bus bus(with_fault("stale:joint=3,t=0.006,n=3"));
  ASSERT_TRUE(bus.ok);
  std::vector<std::vector<uint8_t>> words;  // joint 3's 0x15 data, per cycle
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
  std::array<float, 6> p = pos_of(r, RS_CMD_SEND_ALL_VALUES_1);
  p[2] += 5.0f;  // joint 3 moves, so every fresh reading differs
  for (int k = 0; k < 8; ++k) {
    r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p);
    const std::vector<rs_msg_t> m = of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 2);
    ASSERT_EQ(m.size(), 1u);
    words.emplace_back(m[0].data, m[0].data + sizeof m[0].data);
  }
  // Cycles 1, 2 fresh (t = 2, 4 ms); the fault is due at 6 ms: the replies of cycles 3..5 are
  // cycle 2's bytes; then fresh again.
  EXPECT_NE(words[0], words[1]);
  EXPECT_EQ(words[1], words[2]);
  EXPECT_EQ(words[1], words[3]);
  EXPECT_EQ(words[1], words[4]);
  EXPECT_NE(words[4], words[5]) << "n = 3: fresh again";
  EXPECT_NE(words[5], words[6]);
}

TEST(HostsimLyingFaults, StaleWithoutNFreezesTheBurstFromT) {
  Bus bus(with_fault("stale:joint=1,t=0.004"));
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> first, last;
  for (int k = 0; k < 50; ++k) {
    const std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_ACTUALPOSITION);
    if (k == 1) first = of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0);  // the last fresh one
    last = of_cmd(r, RS_CMD_SEND_ACTUALPOSITION, kJ0);
  }
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(0, std::memcmp(first[0].data, last[0].data, sizeof first[0].data)) << "noise bits included";
}

TEST(HostsimLyingFaults, WrongSourceAddressesJointRepliesAsAnother) {
  Bus bus(with_fault("wrongsrc:joint=4,as=5,t=0.004"));
  ASSERT_TRUE(bus.ok);
  std::vector<rs_msg_t> r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
  EXPECT_EQ(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 3).size(), 1u);
  const std::array<float, 6> p = pos_of(r, RS_CMD_SEND_ALL_VALUES_1);
  for (int k = 0; k < 2; ++k) r = bus.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES, p);
  EXPECT_TRUE(of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 3).empty()) << "nothing from joint 4's address";
  const std::vector<rs_msg_t> as5 = of_cmd(r, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 4);
  ASSERT_EQ(as5.size(), 2u) << "joint 5's own and joint 4's under its address";
  EXPECT_NEAR(f32(as5[0], 1), p[3], 0.5) << "joint 4's reading (address order: joint 4 answers first)";
  EXPECT_NEAR(f32(as5[1], 1), p[4], 0.5);
  EXPECT_EQ(r.size(), 18u) << "every reply is still sent";
}

TEST(HostsimLyingFaults, JumpOffsetsPositionAndStaysWithTheVelocityWordTrue) {
  hostsim::SimOptions a = with_fault("jump:joint=2,t=0.004,deg=3");
  hostsim::SimOptions b;
  Bus ja(a), jb(b);
  ASSERT_TRUE(ja.ok && jb.ok);
  for (int k = 0; k < 20; ++k) {
    const std::vector<rs_msg_t> ra = ja.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
    const std::vector<rs_msg_t> rb = jb.cycle(RS_CMD_GET_POSITION_COMMAND_ALL_VALUES);
    const rs_msg_t ma = of_cmd(ra, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 1)[0];
    const rs_msg_t mb = of_cmd(rb, RS_CMD_SEND_ALL_VALUES_1, kJ0 + 1)[0];
    // Due at 4 ms: the commands of cycle k arrive at 2k ms, so cycle 2's replies on.
    const double off = k < 2 ? 0.0 : 3.0;
    EXPECT_NEAR(f32(ma, 1) - f32(mb, 1), off, 1e-3) << k;
    EXPECT_EQ(f32(ma, 2), f32(mb, 2)) << "velocity word unchanged, k " << k;
    EXPECT_NEAR(f32(of_cmd(ra, RS_CMD_SEND_ALL_VALUES_2, kJ0 + 1)[0], 1) - f32(mb, 1), off, 1e-3)
        << "optical position too";
  }
}

TEST(HostsimLyingFaults, CreepGrowsTheOffsetEveryCycleWithTheVelocityWordTrue) {
  Bus ja(with_fault("creep:joint=6,t=0.004,deg_per_cycle=1.2")), jb{hostsim::SimOptions{}};
  ASSERT_TRUE(ja.ok && jb.ok);
  uint32_t bits = 0;
  ja.sim.set_truth_observer([&](const hostsim::Truth& t) { bits = t.faults[5]; });
  for (int k = 0; k < 20; ++k) {
    const rs_msg_t ma = of_cmd(ja.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_SEND_ACTUALPOSITION, kJ0 + 5)[0];
    const rs_msg_t mb = of_cmd(jb.cycle(RS_CMD_GET_ACTUALPOSITION), RS_CMD_SEND_ACTUALPOSITION, kJ0 + 5)[0];
    EXPECT_NEAR(f32(ma, 1) - f32(mb, 1), 1.2 * std::max(0, k - 1), 1e-3) << k;  // from cycle 2 on
    EXPECT_EQ(f32(ma, 2), f32(mb, 2)) << k;
  }
  EXPECT_EQ(bits, static_cast<uint32_t>(hostsim::kFaultCreep));
}

}  // namespace

// lose204: joint 2's answer to 0x203(1) is lost the first n times (whatever the request did);
// the others answer every time.
TEST(HostsimLyingFaults, Lose204SwitchesButLosesTheAnswerNTimes) {
  Bus b(with_fault("lose204:joint=2,n=2"));
  ASSERT_TRUE(b.ok);
  b.cycle(RS_CMD_GET_ACTUALPOSITION);
  auto ask = [&b]() {
    std::vector<rs_msg_t> v;
    for (size_t j = 0; j < 6; ++j) {
      rs_msg_t m;
      EXPECT_EQ(rs_enc_switch_mode_request(&m, static_cast<uint8_t>(kJ0 + j), RS_CTRL_MODE_TORQUE), RS_OK);
      v.push_back(m);
    }
    b.send(v);
    return of_cmd(b.recv(), RS_CMD_SWITCH_CONTROL_MODE_REPLY);
  };
  for (int k = 0; k < 3; ++k) {
    const std::vector<rs_msg_t> r = ask();
    bool j2 = false;
    for (const rs_msg_t& m : r) j2 = j2 || m.src == kJ0 + 1;
    EXPECT_EQ(r.size(), k < 2 ? 5u : 6u) << "ask " << k;
    EXPECT_EQ(j2, k >= 2) << "ask " << k;
  }
  hostsim::FaultSpec f;
  std::string err;
  ASSERT_TRUE(hostsim::parse_fault("lose204:joint=1", &f, &err)) << err;
  EXPECT_EQ(f.n, 1);
  ASSERT_TRUE(hostsim::parse_fault("lose204:joint=1,n=0", &f, &err)) << err;
  EXPECT_EQ(f.n, 0);
  for (const char* bad : {"lose204", "lose204:joint=1,n=-1", "lose204:joint=1,n=1.5", "lose204:joint=9"})
    EXPECT_FALSE(hostsim::parse_fault(bad, &f, &err)) << bad;
}
