// Runtime + fake arm, paced by the virtual clock at the configured period.
#pragma once

#include <memory>

#include "fake_arm.hpp"

namespace fake {

struct Harness {
  FakeArm arm;
  jc_config cfg;
  std::unique_ptr<jc_runtime> rt{new jc_runtime()};
  int64_t t_next = 0;
  std::vector<jc_cycle_record> records;

  Harness() { jc_config_default(&cfg); }

  // Copies the fake's joint conventions into the config and initialises.
  jc_rt_status init() {
    for (unsigned j = 0; j < 6; ++j) {
      cfg.joint_map.sign[j] = static_cast<int8_t>(arm.sign[j]);
      cfg.joint_map.zero_offset_deg[j] = arm.zero_offset_deg[j];
      cfg.joint_map.torque_meas_sign[j] = static_cast<int8_t>(arm.torque_meas_sign[j]);
    }
    arm.replies = cfg.replies_per_cmd;
    arm.framing = cfg.framing;
    jc_bus b = arm.bus();
    jc_clock c = arm.clock();
    t_next = arm.now;
    return jc_runtime_init(rt.get(), &cfg, &b, &c);
  }

  void pace() {
    arm.advance_to(t_next);
    t_next = arm.now + cfg.period_ns;
  }

  // Steps start-up until it is not BUSY (bounded).
  jc_step startup(int max_steps = 2000) {
    jc_step r = JC_STEP_BUSY;
    for (int i = 0; i < max_steps && r == JC_STEP_BUSY; ++i) {
      pace();
      r = jc_runtime_step_startup(rt.get());
    }
    return r;
  }

  // Runs cycles; stop_at >= 0 requests a stop at that cycle. Returns the
  // number of cycles run until DONE (or n).
  int cycles(int n, int stop_at = -1) {
    for (int i = 0; i < n; ++i) {
      if (i == stop_at) jc_runtime_request_stop(rt.get());
      pace();
      jc_cycle_record rec;
      jc_step s = jc_runtime_cycle(rt.get(), &rec);
      records.push_back(rec);
      if (s == JC_STEP_DONE) return i + 1;
    }
    return n;
  }

  // Cycles until DONE (the stop sequence), bounded.
  bool finish(int max_cycles = 5000) {
    for (int i = 0; i < max_cycles; ++i) {
      pace();
      jc_cycle_record rec;
      if (jc_runtime_cycle(rt.get(), &rec) == JC_STEP_DONE) return true;
      records.push_back(rec);
    }
    return false;
  }
};

}  // namespace fake
