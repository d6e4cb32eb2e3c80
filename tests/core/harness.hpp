// Runtime + fake arm, paced by the virtual clock at the configured period.
//
// Like tests/model's fixture, every Harness fails its test on any event counter
// that is not zero at the end (per-joint missing, late, corrupt, 0x30 errors,
// nonfinite, duplicates, conflicts, stale; the bus's unattributed messages, seam errors and skipped bytes; the
// model's events), unless the test declared that counter with expect(): a fault
// injection says what it provokes, and nothing else may show.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "fake_arm.hpp"

namespace fake {

// Counters a test may declare (bit set).
enum Counter : unsigned {
  kMissing = 1u << 0,       // jc_act_counters.missing (consecutive_missing follows it)
  kLate = 1u << 1,          // jc_act_counters.late
  kCorrupt = 1u << 2,       // jc_act_counters.corrupt
  kErrors = 1u << 3,        // jc_act_counters.errors (0x30)
  kNonfinite = 1u << 4,     // jc_act_counters.nonfinite
  kUnattributed = 1u << 5,  // jc_bus_master: valid messages from no joint
  kSeamErrors = 1u << 6,    // jc_bus_master: io_errors
  kCorruptBytes = 1u << 7,  // jc_bm_corrupt_bytes (garbage, CRC failures)
  kModel = 1u << 8,         // the model scratch's events (saturations, not SPD, orientation near pi)
  kDuplicates = 1u << 9,    // jc_act_counters.duplicates (identical second copies)
  kConflicts = 1u << 10,    // jc_act_counters.conflicts (differing copies in a window)
  kStale = 1u << 11,        // jc_act_counters.stale (byte-identical repeats)
};

struct Harness {
  FakeArm arm;
  jc_config cfg;
  std::unique_ptr<jc_runtime> rt{new jc_runtime()};
  int64_t t_next = 0;
  std::vector<jc_cycle_record> records;
  unsigned expected = 0u;  // counters the test provokes on purpose

  Harness() { jc_config_default(&cfg); }
  Harness(const Harness&) = delete;
  Harness& operator=(const Harness&) = delete;
  ~Harness() { expect_no_unexpected_counters(); }

  // Declares counters that may be non-zero (they are the test's subject).
  void expect(unsigned counters) { expected |= counters; }

  void expect_no_unexpected_counters() const {
    const jc_bus_master* bm = jc_runtime_bus(rt.get());
    auto check = [this](unsigned kind, const char* what, uint64_t value) {
      if ((expected & kind) == 0u) {
        EXPECT_EQ(value, 0u) << "unexpected counter " << what;
      }
    };
    for (unsigned j = 0; j < 6; ++j) {
      const jc_act_counters* c = jc_runtime_counters(rt.get(), j);
      const std::string at = " (joint " + std::to_string(j) + ")";
      check(kMissing, ("missing" + at).c_str(), c->missing);
      check(kLate, ("late" + at).c_str(), c->late);
      check(kCorrupt, ("corrupt" + at).c_str(), c->corrupt);
      check(kErrors, ("errors" + at).c_str(), c->errors);
      check(kNonfinite, ("nonfinite" + at).c_str(), c->nonfinite);
      check(kDuplicates, ("duplicates" + at).c_str(), c->duplicates);
      check(kConflicts, ("conflicts" + at).c_str(), c->conflicts);
      check(kStale, ("stale" + at).c_str(), c->stale);
    }
    check(kUnattributed, "unattributed", bm->unattributed);
    check(kSeamErrors, "io_errors", bm->io_errors);
    check(kCorruptBytes, "corrupt bytes", jc_bm_corrupt_bytes(bm));
    jc_model_counts_t mc;
    jc_model_counts(&rt->mdata, &mc);
    check(kModel, "model n_saturations", mc.n_saturations);
    check(kModel, "model n_not_spd", mc.n_not_spd);
    check(kModel, "model n_singular_orientation", mc.n_singular_orientation);
    check(kModel, "model n_mismatch", mc.n_mismatch);
  }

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
