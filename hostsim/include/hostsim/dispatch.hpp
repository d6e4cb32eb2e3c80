// hostsim dispatch: the bus protocol of the nine emulated actuators.
//
// One received message becomes calls on an Actuator (or a finger's setpoint) and the replies
// the real actuator sends: ACK/NACK for settings, the typed replies of the torque handshake,
// and for motion commands the state replies (0x02, 0x11 in 0x02's layout, 0x15 alone for
// 0x200, 0x15-0x17 for 0x14) followed by an error
// report per latched error. What each command does is tabled in docs/hostsim.md. When the
// replies are sent (latency, lockstep cycles, faults on the bytes) is Sim's business.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hostsim/actuator.hpp"
#include "hostsim/arm.hpp"
#include "hostsim/faults.hpp"
#include "hostsim/proto.hpp"

namespace hostsim {

/// A finger actuator (0x16-0x18): position-controlled, no physics. vel_deg_s is the rate of
/// the last physics step (what its replies report in the velocity word).
struct Finger {
  double pos_deg = 0, cmd_deg = 0, vel_deg_s = 0;
};

/// Motion commands: answered with the state after the physics step that follows them.
bool is_motion_cmd(uint16_t cmd);

class Dispatch {
 public:
  /// The actuators and fingers commanded, the arm (accelerometer frame) and the faults
  /// (nan readings, lying replies: they keep state per burst); all outlive the Dispatch.
  Dispatch(std::array<Actuator, 6>& act, std::array<Finger, 3>& fingers, const Arm& arm, Faults& faults)
      : act_(act), finger_(fingers), arm_(arm), faults_(faults) {}

  /// The codec of the 0x14 reply-flag word, and bit j: joint j reports its torque with the
  /// opposite sign.
  void configure(const rs_codec_cfg_t& codec, uint16_t torque_sign_flip) {
    codec_ = codec;
    torque_sign_flip_ = torque_sign_flip;
  }

  /// The torque-mode switch: with require_validation, 0x203 needs a prior valid 0x201
  /// (SwitchCheck::kAfterValidation); without, 0x203 checks the torques itself
  /// (kAtSwitch, the 2019 client). A refused 0x203 (1) answers 0x204 with refusal_answer.
  void configure_switch(bool require_validation, uint32_t refusal_answer) {
    for (Actuator& a : act_)
      a.set_switch_check(require_validation ? SwitchCheck::kAfterValidation : SwitchCheck::kAtSwitch);
    refusal_answer_ = refusal_answer;
  }

  /// Motion command m to an actuator: applies its setpoint at now_s. *extended is set from
  /// the 0x14 reply-flag word when it is configured and known (left as is otherwise).
  /// Returns false when a 0x10's two position words differ (setpoint ignored, command error
  /// latched on a joint).
  bool apply_motion(const rs_msg_t& m, double now_s, bool* extended);
  /// Setting or request m to an actuator: applies it at now_s and appends its reply.
  void apply_setting(const rs_msg_t& m, double now_s, std::vector<rs_msg_t>* out);
  /// The replies of motion command cmd to addr, with the state now (one noise draw per
  /// reading); extended adds 0x17 to the 0x14 replies. A joint's burst passes through the
  /// reading and burst faults (Faults::spoil_reading, alter_burst).
  void motion_replies(uint8_t addr, uint16_t cmd, bool extended, std::vector<rs_msg_t>* out);

 private:
  void error_reports(size_t joint, std::vector<rs_msg_t>* out) const;
  // Once per reply burst of a joint (error reports included): stale replaces it by the last
  // fresh burst of the same command, wrongsrc re-addresses it, dup repeats its first reply
  // (differ: with the position kDupDifferDeg higher).
  void alter_burst(size_t joint, uint16_t cmd, std::vector<rs_msg_t>* msgs);
  /// lose204: true if joint's answer to this 0x203(1) is to be lost (counts it).
  bool lose_answer(size_t joint);
  std::array<Actuator, 6>& act_;
  std::array<Finger, 3>& finger_;
  const Arm& arm_;
  Faults& faults_;
  rs_codec_cfg_t codec_{};
  uint16_t torque_sign_flip_ = 0;
  uint32_t refusal_answer_ = RS_MODE_REPLY_NONE;
  std::array<std::vector<rs_msg_t>, 6> last_burst_;  // stale: the last fresh burst per joint
  std::array<uint16_t, 6> last_cmd_{};
};

}  // namespace hostsim
