// hostsim dispatch: the bus protocol of the nine emulated actuators.
//
// One received message becomes calls on an Actuator (or a finger's setpoint) and the replies
// the real actuator sends: ACK/NACK for settings, the typed replies of the torque handshake,
// and for motion commands the state replies (0x02, 0x11, 0x15-0x17) followed by an error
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

/// A finger actuator (0x16-0x18): position-controlled, no physics.
struct Finger {
  double pos_deg = 0, cmd_deg = 0;
};

/// Motion commands: answered with the state after the physics step that follows them.
bool is_motion_cmd(uint16_t cmd);

class Dispatch {
 public:
  /// The actuators and fingers commanded, the arm (accelerometer frame) and the faults
  /// (nan readings); all outlive the Dispatch.
  Dispatch(std::array<Actuator, 6>& act, std::array<Finger, 3>& fingers, const Arm& arm, const Faults& faults)
      : act_(act), finger_(fingers), arm_(arm), faults_(faults) {}

  /// The codec of the 0x14 reply-flag word, and bit j: joint j reports its torque with the
  /// opposite sign.
  void configure(const rs_codec_cfg_t& codec, uint16_t torque_sign_flip) {
    codec_ = codec;
    torque_sign_flip_ = torque_sign_flip;
  }

  /// Motion command m to an actuator: applies its setpoint at now_s. *extended is set from
  /// the 0x14 reply-flag word when it is configured and known (left as is otherwise).
  /// Returns false when a 0x10's two position words differ (setpoint ignored, command error
  /// latched on a joint).
  bool apply_motion(const rs_msg_t& m, double now_s, bool* extended);
  /// Setting or request m to an actuator: applies it at now_s and appends its reply.
  void apply_setting(const rs_msg_t& m, double now_s, std::vector<rs_msg_t>* out);
  /// The replies of motion command cmd to addr, with the state now (one noise draw per
  /// reading); extended adds 0x17 to the 0x14 replies.
  void motion_replies(uint8_t addr, uint16_t cmd, bool extended, std::vector<rs_msg_t>* out);

 private:
  void error_reports(size_t joint, std::vector<rs_msg_t>* out) const;
  std::array<Actuator, 6>& act_;
  std::array<Finger, 3>& finger_;
  const Arm& arm_;
  const Faults& faults_;
  rs_codec_cfg_t codec_{};
  uint16_t torque_sign_flip_ = 0;
};

}  // namespace hostsim
