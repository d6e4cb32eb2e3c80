// The angle convention of kinova-ros's j2n6s300 robot description (prefix jrb_).
//
// kinova-ros publishes Kinova's actuator angles (the thesis's robot angles, Table 3.4)
// in radians as the URDF's joint positions; its URDF zeros and axes are laid out for
// exactly those angles. Our telemetry carries DH angles (Table 3.3, unwrapped), so per
// joint i:
//     q_urdf_i = s_i * q_dh_i + o_i,   s_i = sign_i,  o_i = -sign_i * offset_i
// with Table 3.4's q_dh = sign * q_robot + offset (jaco/arm.h, the one place the table is
// written). Rates and torques carry the sign only. No wrapping: kinova-ros passes the
// actuators' unwrapped angles through as they are, and so does this map.
// tests/ros/test_ros_urdf_map.cpp checks it: the URDF's forward kinematics of the mapped
// angles against the model's (jaco::model) at several poses.
#ifndef JACO_ROS_JOINT_MAP_H
#define JACO_ROS_JOINT_MAP_H

#include <array>
#include <string>

#include "jaco/arm.h"

namespace jrb {

constexpr int kArmJoints = JC_NJ;
constexpr int kFingers = 3;
constexpr int kJoints = kArmJoints + kFingers;

struct JointMap {
  std::array<double, kArmJoints> sign;        // s_i (+1 or -1)
  std::array<double, kArmJoints> offset_rad;  // o_i, rad
};

// The map above, built from Table 3.4 (jaco/arm.h).
JointMap joint_map();

// DH angle (rad) -> URDF joint position (rad).
double dh_to_urdf_position(const JointMap& m, int joint, double q_dh_rad);
// DH rate or torque -> the URDF joint's (same units): the sign only.
double dh_to_urdf_rate(const JointMap& m, int joint, double v_dh);

// A finger's reported position (actuator degrees, 0 = open) as its URDF joint angle (rad):
// position_deg * scale * pi / 180. The factor between a real hand's reported degrees and
// its proximal joint is not known; scale = 1 reads them as the joint's degrees.
double finger_to_urdf_position(double position_deg, double scale);

// kinova-ros's joint names: prefix + "_joint_1".."_joint_6", then "_joint_finger_1".."_3".
std::array<std::string, kJoints> joint_names(const std::string& prefix);

}  // namespace jrb

#endif  // JACO_ROS_JOINT_MAP_H
