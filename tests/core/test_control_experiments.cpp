// The thesis experiments in-process: eq 5.1-5.2 from HOME (16 s, run to 20 s) with
// the thesis gains at 500 Hz, on a plant with the JACO2's rotor inertia and joint
// friction that the controller's model lacks, with and without a 0.5 kg payload the
// model does not know about. Bounds: the measured values with a margin (~1.5x);
// docs/controllers.md has the table.
//
// Friction feed-forward (parameters = the plant's, as if identified) is what makes
// the wrist follow: the model's wrist inertia is ~50x below the reflected rotor
// inertia, so the computed torques there are below the 0.2 Nm Coulomb friction.
#include <gtest/gtest.h>

#include "test_control_plant.hpp"

using namespace ctrltest;

namespace {

struct Bounds {
  double rms_pos_mm, max_pos_mm, final_pos_mm, rms_ori_deg, max_ori_deg, final_ori_deg;
};

RunResult run_experiment(const char* ctrl, double payload_kg, bool ff) {
  RunCfg rc;
  rc.controller = ctrl;
  rc.plant.payload_kg = payload_kg;
  jc_ctrl_gains_default(&rc.gains);
  rc.gains_set = true;
  if (ff) {
    rc.gains.friction_ff = true;
    for (int j = 0; j < 6; ++j) {
      rc.gains.fric_coulomb_Nm[j] = rc.plant.coulomb_Nm[j];
      rc.gains.fric_viscous_Nms_rad[j] = rc.plant.viscous_Nms[j];
    }
  }
  return run(rc);
}

void check(const char* ctrl, double payload_kg, bool ff, const Bounds& b) {
  const RunResult r = run_experiment(ctrl, payload_kg, ff);
  char name[64];
  std::snprintf(name, sizeof name, "%s%s%s", ctrl, payload_kg > 0 ? " +0.5kg" : "", ff ? " ff" : "");
  print(name, r);
  ASSERT_TRUE(r.ok) << name << ": " << r.error;
  EXPECT_LT(r.rms_pos_mm, b.rms_pos_mm) << name;
  EXPECT_LT(r.max_pos_mm, b.max_pos_mm) << name;
  EXPECT_LT(r.final_pos_mm, b.final_pos_mm) << name;
  EXPECT_LT(r.rms_ori_deg, b.rms_ori_deg) << name;
  EXPECT_LT(r.max_ori_deg, b.max_ori_deg) << name;
  EXPECT_LT(r.final_ori_deg, b.final_ori_deg) << name;
  EXPECT_LT(r.max_tau_ratio, 0.8) << name << ": torque within 80 % of the actuator peaks";
}

}  // namespace

// Section 5.2, Fig 5.1.
TEST(ControlExperiments, JtPidSection52) {
  check("jt_pid", 0.0, true, {1.6, 6.0, 0.5, 2.6, 5.0, 1.5});
  check("jt_pid", 0.5, true, {5.5, 20, 2.0, 3.0, 5.0, 3.0});
  // Without the friction feed-forward (the thesis's law as is): worse, still bounded.
  check("jt_pid", 0.0, false, {14, 33, 5.0, 8.0, 16, 6.0});
  check("jt_pid", 0.5, false, {16, 32, 7.5, 8.0, 15, 6.0});
}

// Section 5.3, Fig 5.2 (W = I).
TEST(ControlExperiments, NullspacePinvSection53) {
  check("nullspace_pinv", 0.0, true, {0.8, 3.4, 0.5, 2.8, 5.5, 1.7});
  check("nullspace_pinv", 0.5, true, {5.5, 21, 0.5, 2.9, 5.6, 3.0});
  check("nullspace_pinv", 0.0, false, {3.0, 9.5, 1.5, 9.0, 18, 6.5});
}

// Section 5.3, Fig 5.3 (W = M). As the thesis found, no better than W = I: the
// model's wrist inertia is far from the plant's.
TEST(ControlExperiments, NullspaceDynSection53) {
  check("nullspace_dyn", 0.0, true, {1.5, 6.0, 0.5, 2.8, 5.5, 1.9});
  check("nullspace_dyn", 0.5, true, {6.0, 24, 0.5, 2.9, 6.0, 2.8});
  check("nullspace_dyn", 0.0, false, {13, 38, 14, 9.5, 20, 3.0});
}

// Section 5.5, Fig 5.5 (Tables 5.4-5.5).
TEST(ControlExperiments, PostureRefSection55) {
  check("posture_ref", 0.0, true, {0.05, 0.3, 0.05, 3.3, 8.5, 2.6});
  check("posture_ref", 0.5, true, {0.9, 2.0, 0.4, 3.8, 7.8, 2.8});
  // Without the feed-forward the wrist sticks in its friction (the computed torque of
  // the inner loop is below Coulomb there): position holds, orientation is lost.
  const RunResult r = run_experiment("posture_ref", 0.0, false);
  print("posture_ref (no ff)", r);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT(r.rms_pos_mm, 20.0);
  EXPECT_GT(r.rms_ori_deg, 10.0);  // the finding, kept honest: fails without ff
  EXPECT_LT(r.max_tau_ratio, 0.8);
}

// Unit quaternion error (option) on the same experiment.
TEST(ControlExperiments, QuaternionOptionTracksAsWell) {
  for (const char* c : {"jt_pid", "nullspace_pinv", "posture_ref"}) {
    RunCfg rc;
    rc.controller = c;
    jc_ctrl_gains_default(&rc.gains);
    rc.gains_set = true;
    rc.gains.orient_quat = true;
    rc.gains.friction_ff = true;
    for (int j = 0; j < 6; ++j) {
      rc.gains.fric_coulomb_Nm[j] = rc.plant.coulomb_Nm[j];
      rc.gains.fric_viscous_Nms_rad[j] = rc.plant.viscous_Nms[j];
    }
    const RunResult r = run(rc);
    print((std::string(c) + " quat ff").c_str(), r);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(r.rms_pos_mm, 3.0) << c;
    EXPECT_LT(r.rms_ori_deg, 1.9) << c;  // no dead band: below the angle-axis runs
    EXPECT_LT(r.final_ori_deg, 2.0) << c;
    EXPECT_LT(r.max_tau_ratio, 0.8) << c;
  }
}

// With the reflected rotor inertia given to the model (gains.armature_kgm2 = the
// plant's), W = M + diag(armature) is the plant's inertia (up to the payload) and
// nullspace_dyn carries the unknown payload at least as well as with W = M(q).
TEST(ControlExperiments, NullspaceDynWithKnownArmature) {
  RunCfg rc;
  rc.controller = "nullspace_dyn";
  rc.plant.payload_kg = 0.5;
  jc_ctrl_gains_default(&rc.gains);
  rc.gains_set = true;
  rc.gains.friction_ff = true;
  for (int j = 0; j < 6; ++j) {
    rc.gains.fric_coulomb_Nm[j] = rc.plant.coulomb_Nm[j];
    rc.gains.fric_viscous_Nms_rad[j] = rc.plant.viscous_Nms[j];
    rc.gains.armature_kgm2[j] = j < 3 ? 5e-6 * 160 * 160 : 1e-6 * 110 * 110;
  }
  const RunResult with = run(rc);
  for (double& a : rc.gains.armature_kgm2) a = 0.0;
  const RunResult without = run(rc);
  print("nullspace_dyn +0.5kg ff arm", with);
  ASSERT_TRUE(with.ok) << with.error;
  ASSERT_TRUE(without.ok) << without.error;
  EXPECT_LT(with.rms_pos_mm, 6.0);
  EXPECT_LT(with.max_pos_mm, 24.0);
  EXPECT_LT(with.rms_ori_deg, 2.9);
  print("nullspace_dyn +0.5kg ff", without);
  EXPECT_LT(with.rms_pos_mm, 1.05 * without.rms_pos_mm);
  EXPECT_LT(with.max_tau_ratio, 0.8);
}
