// The loop in each scalar build of the model ([model] scalar, jc_config.model_scalar):
// ct_joint_pd on the eq 5.3 sinusoid, closed through the bus on the fake arm's physics
// (the model's own double forward dynamics), must track in float and fixed as in double,
// with a stated bound on the difference; a fixed-point saturation in RUN must end in the
// named fault MODEL_RANGE with every actuator back in position mode; the setting is
// validated like every other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "harness.hpp"

using fake::Harness;

namespace {

struct ScalarRun {
  std::vector<jc_cycle_record> records;
  jc_state state = JC_STATE_INIT;
  jc_reason fault = JC_REASON_NONE;
};

ScalarRun sinusoid(jc_model_scalar_t s, int cycles) {
  Harness h;
  h.arm.physics = true;
  h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
  std::strcpy(h.cfg.trajectory, "sinusoid");
  h.cfg.model_scalar = s;
  EXPECT_EQ(h.init(), JC_RT_OK) << h.rt->config_error;
  EXPECT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
  h.cycles(cycles);
  ScalarRun r;
  r.records = h.records;
  r.state = jc_runtime_state(h.rt.get());
  r.fault = jc_runtime_fault(h.rt.get());
  return r;
}

struct Tracking {
  double rms_deg[6] = {};
  double max_deg[6] = {};
};

Tracking tracking(const ScalarRun& r) {
  Tracking t;
  for (const jc_cycle_record& c : r.records)
    for (unsigned j = 0; j < 6; ++j) {
      const double e = (c.q_ref_rad[j] - c.q_rad[j]) / fake::kDeg;
      t.rms_deg[j] += e * e;
      t.max_deg[j] = std::max(t.max_deg[j], std::fabs(e));
    }
  for (double& v : t.rms_deg) v = std::sqrt(v / static_cast<double>(r.records.size()));
  return t;
}

// Largest |a - b| of q (deg) and of the command (Nm) over the same cycles.
void difference(const ScalarRun& a, const ScalarRun& b, double* dq_deg, double* dtau_Nm) {
  *dq_deg = 0.0;
  *dtau_Nm = 0.0;
  const size_t n = std::min(a.records.size(), b.records.size());
  for (size_t i = 0; i < n; ++i)
    for (unsigned j = 0; j < 6; ++j) {
      *dq_deg = std::max(*dq_deg, std::fabs(a.records[i].q_rad[j] - b.records[i].q_rad[j]) / fake::kDeg);
      *dtau_Nm = std::max(*dtau_Nm, std::fabs(a.records[i].tau_cmd_Nm[j] - b.records[i].tau_cmd_Nm[j]));
    }
}

}  // namespace

// 8 s (one period of eq 5.3) in each build. Bounds: the float build's model error is
// ~1e-6 relative (tests/model), the fixed build's 2^-20 per operation (~1e-5 Nm on g,
// tests/model); the loop turns a torque error into a position error through
// Kp M (Table 5.3) and the fake arm's small wrist inertia. Measured here: float
// 3.1e-5 deg / 1.1e-5 Nm, fixed 1.2e-3 deg / 4.5e-5 Nm (margins x10-x20 below).
TEST(CoreScalar, SinusoidTracksInEveryScalarWithinABoundOfDouble) {
  const ScalarRun d = sinusoid(JC_MODEL_SCALAR_DOUBLE, 4000);
  const ScalarRun f = sinusoid(JC_MODEL_SCALAR_FLOAT, 4000);
  const ScalarRun x = sinusoid(JC_MODEL_SCALAR_FIXED, 4000);
  for (const ScalarRun* r : {&d, &f, &x}) {
    ASSERT_EQ(r->state, JC_STATE_RUNNING) << jc_reason_name(r->fault);
    ASSERT_EQ(r->records.size(), 4000u);
    const Tracking t = tracking(*r);
    for (unsigned j = 0; j < 6; ++j) {
      EXPECT_LT(t.rms_deg[j], 0.5) << "joint " << j + 1;
      EXPECT_LT(t.max_deg[j], 1.0) << "joint " << j + 1;
    }
  }
  double dq = 0.0, dtau = 0.0;
  difference(f, d, &dq, &dtau);
  std::printf("float - double: max |dq| %.3g deg, max |dtau| %.3g Nm\n", dq, dtau);
  EXPECT_GT(dtau, 0.0) << "the float build did not run: the commands are bit-identical to double's";
  EXPECT_LT(dq, 5e-4);
  EXPECT_LT(dtau, 2e-4);
  difference(x, d, &dq, &dtau);
  std::printf("fixed - double: max |dq| %.3g deg, max |dtau| %.3g Nm\n", dq, dtau);
  EXPECT_GT(dtau, 0.0) << "the fixed build did not run: the commands are bit-identical to double's";
  EXPECT_LT(dq, 2e-2);
  EXPECT_LT(dtau, 1e-3);
}

// Gains far beyond what Q11.20 can hold (M w passes 2048 Nm as soon as the tracking
// error is 1e-3 rad): the fixed build clamps, finite and in range, which no limit check
// could tell from a torque. The loop must fault MODEL_RANGE and stop (actuators back in
// position mode). The double build, with the same gains, computes the true (huge) torque,
// which the limits clamp: no MODEL_RANGE there.
TEST(CoreScalar, FixedPointSaturationInRunIsTheFaultModelRange) {
  for (jc_model_scalar_t s : {JC_MODEL_SCALAR_FIXED, JC_MODEL_SCALAR_DOUBLE}) {
    Harness h;
    h.expect(fake::kModel);
    // In double such gains run the wrist away within cycles: the trust check stops it
    // (VELOCITY_MISMATCH, replies of the spinning joint lost in the stop); that run only
    // shows the fault is not MODEL_RANGE.
    if (s == JC_MODEL_SCALAR_DOUBLE) h.expect(fake::kMissing | fake::kCorrupt);
    h.arm.physics = true;
    h.arm.set_robot_deg({{275.35, 200.0, 80.0, 240.9, 82.7, 75.9}});
    std::strcpy(h.cfg.trajectory, "sinusoid");
    h.cfg.model_scalar = s;
    for (unsigned j = 0; j < 6; ++j) h.cfg.gains.kp_1_s2[j] = 1e7;
    ASSERT_EQ(h.init(), JC_RT_OK) << h.rt->config_error;
    ASSERT_EQ(h.startup(), JC_STEP_READY) << jc_reason_name(jc_runtime_fault(h.rt.get()));
    h.cycles(200);
    const jc_reason f = jc_runtime_fault(h.rt.get());
    std::printf("%s: fault %s after %zu cycles\n", jc_model_scalar_name(s), jc_reason_name(f), h.records.size());
    jc_model_counts_t mc;
    jc_model_counts(&h.rt->mdata, &mc);
    if (s == JC_MODEL_SCALAR_FIXED) {
      EXPECT_EQ(f, JC_REASON_MODEL_RANGE) << jc_reason_name(f);
      EXPECT_GT(mc.n_saturations, 0u);
      ASSERT_TRUE(h.finish());
      EXPECT_EQ(jc_runtime_state(h.rt.get()), JC_STATE_FAULT);
      for (unsigned j = 0; j < 6; ++j) EXPECT_EQ(h.arm.mode[j], 0) << "joint " << j + 1;
      // No command the runtime sent was beyond the limits, the saturated cycle included.
      for (const jc_cycle_record& r : h.records)
        for (unsigned j = 0; j < 6; ++j)
          EXPECT_LE(std::fabs(r.tau_cmd_Nm[j]), h.cfg.limits.tau_max_Nm[j] + 1e-9);
    } else {
      EXPECT_NE(f, JC_REASON_MODEL_RANGE);
      EXPECT_EQ(mc.n_saturations, 0u);
      h.finish();
    }
  }
  EXPECT_STREQ(jc_reason_name(JC_REASON_MODEL_RANGE), "MODEL_RANGE");
}

TEST(CoreScalar, InitRejectsAnUnknownScalarAndSendsNothing) {
  for (int bad : {3, 4, -1, 255}) {
    Harness h;
    h.cfg.model_scalar = static_cast<jc_model_scalar_t>(bad);
    EXPECT_EQ(h.init(), JC_RT_ERR_CONFIG);
    EXPECT_STREQ(h.rt->config_error, "model_scalar");
    EXPECT_EQ(h.arm.writes, 0u);
  }
  jc_config c;
  jc_config_default(&c);
  EXPECT_EQ(c.model_scalar, JC_MODEL_SCALAR_DOUBLE);
}

// The joint map (Table 3.4, the actuator boundary) is read in double whatever the scalar:
// the same offsets and scales bit for bit in every build.
TEST(CoreScalar, JointMapIsTheSameInEveryScalar) {
  jc_joint_map ref{};
  for (jc_model_scalar_t s : {JC_MODEL_SCALAR_DOUBLE, JC_MODEL_SCALAR_FLOAT, JC_MODEL_SCALAR_FIXED}) {
    Harness h;
    h.cfg.model_scalar = s;
    ASSERT_EQ(h.init(), JC_RT_OK);
    if (s == JC_MODEL_SCALAR_DOUBLE) ref = h.rt->jmap;
    EXPECT_EQ(std::memcmp(&ref, &h.rt->jmap, sizeof(ref)), 0) << jc_model_scalar_name(s);
    EXPECT_EQ(h.rt->mdata.scalar, s);
    EXPECT_EQ(h.rt->model.scalar, s);
  }
}
