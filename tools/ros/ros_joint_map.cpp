#include "ros_joint_map.h"

namespace jrb {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
}  // namespace

JointMap joint_map() {
#define JRB_SIGN(sign, offset_deg) (sign),
#define JRB_OFFSET(sign, offset_deg) (-(sign) * (offset_deg) * kDegToRad),
  return JointMap{{JC_ARM_TABLE_3_4(JRB_SIGN)}, {JC_ARM_TABLE_3_4(JRB_OFFSET)}};
#undef JRB_SIGN
#undef JRB_OFFSET
}

double dh_to_urdf_position(const JointMap& m, int joint, double q_dh_rad) {
  const auto j = static_cast<size_t>(joint);
  return m.sign[j] * q_dh_rad + m.offset_rad[j];
}

double dh_to_urdf_rate(const JointMap& m, int joint, double v_dh) { return m.sign[static_cast<size_t>(joint)] * v_dh; }

double finger_to_urdf_position(double position_deg, double scale) { return position_deg * scale * kDegToRad; }

std::array<std::string, kJoints> joint_names(const std::string& prefix) {
  std::array<std::string, kJoints> n;
  for (int i = 0; i < kArmJoints; ++i) n[static_cast<size_t>(i)] = prefix + "_joint_" + std::to_string(i + 1);
  for (int k = 0; k < kFingers; ++k)
    n[static_cast<size_t>(kArmJoints + k)] = prefix + "_joint_finger_" + std::to_string(k + 1);
  return n;
}

}  // namespace jrb
