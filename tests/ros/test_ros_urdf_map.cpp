// The bridge's angle map against kinova-ros's j2n6s300 robot description: the URDF's forward
// kinematics (computed here from the joints transcribed in tools/ros/j2n6s300_urdf_joints.csv)
// of the mapped angles equals the model's (jaco::model, what jaco-model computes) at the
// candle, HOME and random poses within the URDF's limits.
//
// Frames compared: the URDF's root (j2n6s300_link_base; joint_base is the identity) against
// DH frame 0, and j2n6s300_end_effector against DH frame 6 (the flange, 0.16 m past the
// wrist: Table 3.1's D6, the URDF's end_effector offset). Both pairs coincide with no extra
// transform: full poses are compared. The descriptions differ by the URDF's wrist numbers
// (0.03703 / 0.06414 m against 0.0741 m at 60 deg): measured below 0.08 mm.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "jaco/model.h"
#include "ros_joint_map.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kPosTolM = 0.2e-3;     // 0.2 mm
constexpr double kRotTolRad = 1e-5;     // 0.0006 deg

struct UrdfJoint {
  std::string name, type;
  Eigen::Vector3d xyz, rpy, axis;
  double lower = 0.0, upper = 0.0;
  bool limited = false;
};

std::map<std::string, UrdfJoint> read_urdf_joints() {
  std::ifstream in(JACO_ROS_URDF_CSV);
  EXPECT_TRUE(in.good()) << JACO_ROS_URDF_CSV;
  std::map<std::string, UrdfJoint> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (line.back() == ',') f.push_back("");
    EXPECT_EQ(f.size(), 14u) << line;
    if (f.size() != 14u) continue;
    UrdfJoint j;
    j.name = f[0];
    j.type = f[1];
    for (int k = 0; k < 3; ++k) {
      j.xyz[k] = std::stod(f[3 + static_cast<size_t>(k)]);
      j.rpy[k] = std::stod(f[6 + static_cast<size_t>(k)]);
      j.axis[k] = std::stod(f[9 + static_cast<size_t>(k)]);
    }
    j.limited = !f[12].empty();
    if (j.limited) {
      j.lower = std::stod(f[12]);
      j.upper = std::stod(f[13]);
    }
    out[j.name] = j;
  }
  return out;
}

Eigen::Isometry3d origin(const UrdfJoint& j) {
  // URDF: rpy is fixed-axis roll about x, pitch about y, yaw about z: R = Rz(y) Ry(p) Rx(r).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = j.xyz;
  T.linear() = (Eigen::AngleAxisd(j.rpy[2], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(j.rpy[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(j.rpy[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

// j2n6s300_link_base -> j2n6s300_end_effector at URDF joint positions q.
Eigen::Isometry3d urdf_fk(const std::map<std::string, UrdfJoint>& J, const double q[6]) {
  Eigen::Isometry3d T = origin(J.at("joint_base"));
  for (int i = 0; i < 6; ++i) {
    const UrdfJoint& j = J.at("joint_" + std::to_string(i + 1));
    T = T * origin(j) * Eigen::Isometry3d(Eigen::AngleAxisd(q[i], j.axis.normalized()));
  }
  return T * origin(J.at("joint_end_effector"));
}

Eigen::Isometry3d model_fk(const double q_dh[6]) {
  jcm_d_model_t m;
  jcm_d_data_t d;
  jcm_d_data_reset(&d);
  EXPECT_EQ(jcm_d_dbl_init(&m, nullptr), JCM_OK);
  double Tr[16];
  jcm_d_dbl_fk(&m, &d, q_dh, Tr);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = Tr[4 * r + c];
    T.translation()[r] = Tr[4 * r + 3];
  }
  return T;
}

void map_all(const jrb::JointMap& m, const double q_dh[6], double q_urdf[6]) {
  for (int i = 0; i < 6; ++i) q_urdf[i] = jrb::dh_to_urdf_position(m, i, q_dh[i]);
}

struct PoseError {
  double pos_m, rot_rad;
};

PoseError compare(const std::map<std::string, UrdfJoint>& J, const jrb::JointMap& m, const double q_dh[6]) {
  double q_urdf[6];
  map_all(m, q_dh, q_urdf);
  const Eigen::Isometry3d A = model_fk(q_dh), B = urdf_fk(J, q_urdf);
  const Eigen::AngleAxisd e(A.linear().transpose() * B.linear());
  return {(A.translation() - B.translation()).norm(), std::abs(e.angle())};
}

// Robot angles (deg, Table 3.4) -> DH rad, with the model's own conversion.
void robot_to_dh(const double robot_deg[6], double q_dh[6]) {
  jcm_d_data_t d;
  jcm_d_data_reset(&d);
  jcm_d_dbl_robot_deg_to_dh_rad(&d, robot_deg, q_dh);
}

TEST(RosUrdfMap, TableIsTheTranscribedDescription) {
  const auto J = read_urdf_joints();
  ASSERT_EQ(J.size(), 11u);
  for (int i = 1; i <= 6; ++i) EXPECT_EQ(J.count("joint_" + std::to_string(i)), 1u);
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(J.count("joint_finger_" + std::to_string(i)), 1u);
  EXPECT_TRUE(J.at("joint_2").limited);
  EXPECT_NEAR(J.at("joint_2").lower, 47.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(J.at("joint_3").upper, 341.0 * kPi / 180.0, 1e-12);
  EXPECT_FALSE(J.at("joint_1").limited);
}

TEST(RosUrdfMap, NamesAreKinovaRos) {
  const auto n = jrb::joint_names("j2n6s300");
  EXPECT_EQ(n[0], "j2n6s300_joint_1");
  EXPECT_EQ(n[5], "j2n6s300_joint_6");
  EXPECT_EQ(n[6], "j2n6s300_joint_finger_1");
  EXPECT_EQ(n[8], "j2n6s300_joint_finger_3");
}

// The stated map: s = -1 1 1 1 1 1, o = 0 90 -90 0 180 -90 deg.
TEST(RosUrdfMap, MapIsTheStatedOne) {
  const jrb::JointMap m = jrb::joint_map();
  const double s[6] = {-1, 1, 1, 1, 1, 1};
  const double o_deg[6] = {0, 90, -90, 0, 180, -90};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(m.sign[static_cast<size_t>(i)], s[i]) << i;
    EXPECT_NEAR(m.offset_rad[static_cast<size_t>(i)], o_deg[i] * kPi / 180.0, 1e-15) << i;
    EXPECT_EQ(jrb::dh_to_urdf_rate(m, i, 0.5), 0.5 * s[i]);
  }
  // Unwrapped angles pass through unwrapped, as kinova-ros passes the actuators' angles.
  EXPECT_NEAR(jrb::dh_to_urdf_position(m, 3, 440.8 * kPi / 180.0), 440.8 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(jrb::finger_to_urdf_position(60.0, 1.0), kPi / 3.0, 1e-15);
  EXPECT_NEAR(jrb::finger_to_urdf_position(60.0, 0.5), kPi / 6.0, 1e-15);
}

// kinova-ros publishes Kinova's actuator angles: the map gives back the robot angles.
TEST(RosUrdfMap, MappedAnglesAreTheActuatorAngles) {
  const jrb::JointMap m = jrb::joint_map();
  const double home[6] = {275.0, 167.5, 57.5, 240.7, 82.7, 75.6};
  double q_dh[6], q_urdf[6];
  robot_to_dh(home, q_dh);
  map_all(m, q_dh, q_urdf);
  for (int i = 0; i < 6; ++i) {
    const double d = std::remainder(q_urdf[i] - home[i] * kPi / 180.0, 2.0 * kPi);
    EXPECT_NEAR(d, 0.0, 1e-12) << "joint " << i + 1;
  }
}

TEST(RosUrdfMap, ForwardKinematicsAgreeAtCandleAndHome) {
  const auto J = read_urdf_joints();
  const jrb::JointMap m = jrb::joint_map();
  const double poses[][6] = {{180, 180, 180, 180, 180, 180},            // candle
                             {275.0, 167.5, 57.5, 240.7, 82.7, 75.6},  // HOME (hostsim, Kinova's)
                             {0, 180, 180, 0, 0, 0},
                             {90, 120, 300, 45, 200, 330}};
  for (const auto& p : poses) {
    double q_dh[6];
    robot_to_dh(p, q_dh);
    const PoseError e = compare(J, m, q_dh);
    EXPECT_LT(e.pos_m, kPosTolM) << p[0] << " " << p[1] << " " << p[2];
    EXPECT_LT(e.rot_rad, kRotTolRad) << p[0] << " " << p[1] << " " << p[2];
  }
}

TEST(RosUrdfMap, ForwardKinematicsAgreeAtRandomPosesWithinLimits) {
  const auto J = read_urdf_joints();
  const jrb::JointMap m = jrb::joint_map();
  std::mt19937_64 rng(20261218);
  double worst_pos = 0.0, worst_rot = 0.0;
  for (int n = 0; n < 2000; ++n) {
    // A URDF pose within its limits (continuous joints: one turn either way), taken back to
    // DH angles through the inverse of the stated map.
    double q_dh[6];
    for (int i = 0; i < 6; ++i) {
      const UrdfJoint& j = J.at("joint_" + std::to_string(i + 1));
      std::uniform_real_distribution<double> u(j.limited ? j.lower : -2.0 * kPi, j.limited ? j.upper : 2.0 * kPi);
      const double qu = u(rng);
      q_dh[i] = m.sign[static_cast<size_t>(i)] * (qu - m.offset_rad[static_cast<size_t>(i)]);
      ASSERT_NEAR(jrb::dh_to_urdf_position(m, i, q_dh[i]), qu, 1e-12);
    }
    const PoseError e = compare(J, m, q_dh);
    worst_pos = std::max(worst_pos, e.pos_m);
    worst_rot = std::max(worst_rot, e.rot_rad);
  }
  EXPECT_LT(worst_pos, kPosTolM);
  EXPECT_LT(worst_rot, kRotTolRad);
  std::printf("worst of 2000 poses: %.4f mm, %.2e deg\n", worst_pos * 1e3, worst_rot * 180.0 / kPi);
}

// The comparison can fail: a map with one sign or one offset wrong is caught.
TEST(RosUrdfMap, AWrongMapIsCaught) {
  const auto J = read_urdf_joints();
  const double home[6] = {275.0, 167.5, 57.5, 240.7, 82.7, 75.6};
  double q_dh[6];
  robot_to_dh(home, q_dh);
  for (int i = 0; i < 6; ++i) {
    jrb::JointMap bad = jrb::joint_map();
    bad.sign[static_cast<size_t>(i)] = -bad.sign[static_cast<size_t>(i)];
    const PoseError e1 = compare(J, bad, q_dh);
    EXPECT_TRUE(e1.pos_m > 10 * kPosTolM || e1.rot_rad > 10 * kRotTolRad) << "sign of joint " << i + 1;
    bad = jrb::joint_map();
    bad.offset_rad[static_cast<size_t>(i)] += kPi / 2.0;
    const PoseError e2 = compare(J, bad, q_dh);
    EXPECT_TRUE(e2.pos_m > 10 * kPosTolM || e2.rot_rad > 10 * kRotTolRad) << "offset of joint " << i + 1;
  }
}

}  // namespace
