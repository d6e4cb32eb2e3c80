// In-process fake of six JACO2 joint actuators that speaks the real protocol
// through rs485_proto, behind the runtime's bus and clock seams. Time is
// virtual: reads advance it to the next reply or to their deadline, so tests
// are deterministic and fast. Optional physics: the model's own forward
// dynamics integrates the commanded torques (torque mode only).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <random>
#include <vector>

extern "C" {
#include "jaco/model.h"
#include "jaco/runtime.h"
#include "rs485/rs485.h"
}

namespace fake {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Table 3.4 written out independently of the model: q_dh = sigma * robot + c.
constexpr std::array<double, 6> kSigma = {-1, 1, 1, 1, 1, 1};
constexpr std::array<double, 6> kOffsetDeg = {0, -90, 90, 0, -180, 90};

struct Sent14 {        // one torque command (0x14 or 0x200) as the fake decoded it
  uint64_t batch;      // index of the write it came in
  unsigned joint;
  float position_deg;
  float torque_Nm;     // actuator frame
  uint16_t cmd;        // 0x14 or 0x200
  uint16_t torque_kp;  // word 3 fields
  uint8_t control_mode;
  int64_t t_ns = 0;    // virtual time of the write it came in
};

struct ModeChange {    // an actuator entering (1) or leaving (0) torque mode
  int64_t t_ns;
  unsigned joint;
  int mode;
};

class FakeArm {
 public:
  FakeArm();

  // Seams for jc_runtime_init.
  jc_bus bus();
  jc_clock clock();

  // Configuration (set before start-up).
  rs_framing_t framing = RS_FRAMING_RAW;
  unsigned replies = 3;               // to 0x14: 0x15, 0x16 (+0x17); 0x200 gets 0x15 alone
  int64_t latency_ns = 200000;        // write -> replies readable
  bool physics = false;               // integrate forward dynamics in torque mode
  void set_payload(double kg);        // point mass 5 cm beyond the flange (the runtime's model may not know)
  bool check_validation = true;       // 0x201 valid only if the last 0x14 torque is within
                                      // 1.5 / 0.7 Nm of the measured torque (hostsim's rule)
  std::array<int, 6> sign{{1, 1, 1, 1, 1, 1}};           // must mirror the joint map
  std::array<double, 6> zero_offset_deg{{0, 0, 0, 0, 0, 0}};
  std::array<int, 6> torque_meas_sign{{1, 1, 1, 1, 1, 1}};
  // Current noise on every motion reply (0x02, 0x15), 1 sigma around 0.5 A: a
  // real reading (current loop ripple, ADC noise; hostsim draws torque sensor
  // noise) is never bit-identical twice in a row, and the runtime's stale-repeat
  // check (jc_config.stale_repeat_limit) relies on it. The current word, which
  // the estimate does not read, so the torque and position tolerances of the
  // tests stay as they are. last_current_A: the value of each joint's last reply.
  double current_noise_A = 0.001;
  std::array<float, 6> last_current_A{};

  // Fault injection (joint index, -1 = off; "at" = index of the 0x14 batch).
  int silent_joint = -1;              // never answers anything from batch silent_from
  uint64_t silent_from = 0;
  bool silent_in_startup = false;     // ... or from discovery on
  int drop_joint = -1;                // drops the replies of exactly these batches
  std::vector<uint64_t> drop_batches;
  int delay_joint = -1;               // replies of batch delay_at arrive delay_ns late,
  uint64_t delay_at = 0;              // with a position offset of +30 deg (detectable)
  int64_t delay_ns = 0;
  bool reorder = false;               // shuffle replies (across and within actuators)
  double corrupt_byte_rate = 0.0;     // per reply byte
  int nan_joint = -1;                 // 0x15 torque word NaN from batch nan_at
  uint64_t nan_at = 0;
  int error_joint = -1;               // 0x30 (error type 3) instead of replies at batch error_at
  uint64_t error_at = 0;
  int fallback_joint = -1;            // back to position mode at batch fallback_at,
  uint64_t fallback_at = 0;           // with an unsolicited 0x204 = 1 if fallback_204
  bool fallback_204 = true;           // (0x17 word 3 bit 0 always shows the mode)
  int no_ack_joint = -1;              // no 0x3F to the configuration messages
  uint16_t no_ack_cmd = 0;            // ... to this one only (0: all of them)
  int nack_joint = -1;                // 0x3E instead of 0x3F to nack_cmd
  uint16_t nack_cmd = 0;
  int bad_echo_joint = -1;            // its 0x3F word 0 echoes 0x0000 instead of the command
  int refuse_validation_joint = -1;   // 0x202 = 0
  int refuse_switch_joint = -1;       // 0x204 = refuse_switch_value to 0x203(1) ...
  uint32_t refuse_switch_value = 0;   // (0 refused, 1 position mode, or anything else)
  int refuse_switch_times = -1;       // ... the first N times (-1: always)
  // 0x203(1) without a valid 0x201 before it: the switch itself checks the last
  // command torque against the measured one (check_validation's rule), refused
  // with refuse_switch_value (0) otherwise.
  bool check_at_switch = true;
  std::array<int, 6> refused_switches{};  // 0x203(1) answered with something other than 257
  int lose_204_joint = -1;            // its 0x204 answer to 0x203(1) is lost (the switch
  int lose_204_times = -1;            // itself happens) the first N times (-1: always)
  int delay_204_joint = -1;           // its 0x204 answer to 0x203(1) arrives delay_204_ns
  int64_t delay_204_ns = 0;           // late (its other replies are not held up)
  std::array<int, 6> lost_204{};      // answers lost so far
  int ignore_stop_joint = -1;         // never answers 0x203(0)
  int late_stop_joint = -1;           // answers 0x203(0) only with the next 0x14 burst
  bool fail_writes = false;           // the bus seam's write returns an error
  // Called with every batch of replies to a torque-command burst (batch index), after
  // the built-in faults and before the replies are serialised: a test may alter,
  // duplicate, re-address or remove messages (a lying actuator, a noisy bus).
  std::function<void(uint64_t batch, std::vector<rs_msg_t>& replies)> reply_hook;
  int implausible_joint = -1;         // 0x15 position +1000 deg (a flipped exponent bit)
  uint64_t implausible_from = 0, implausible_to = 0;  // batches [from, to)

  // Fingers 0x16..0x18: 0x01 -> 0x02, 0x10 -> 0x11 (0x02's layout), answered with the
  // joints' replies of the same write, after them. A 0x10 moves the finger to its command
  // at once (position-controlled, no physics). Silenced fingers answer nothing; a lying
  // one answers with finger_lie_deg as its position (NaN, out of range, ...).
  std::array<double, 3> finger_pos{{10.0, 20.0, 30.0}};
  std::array<bool, 3> finger_silent{};
  std::array<bool, 3> finger_lies{};
  float finger_lie_deg = 0.0f;
  struct FingerMsg {
    uint64_t write;      // the write it came in (FakeArm::writes)
    unsigned finger;     // 0..2
    uint16_t cmd;        // 0x01 or 0x10 (or anything else the host sent)
    float position_deg;  // 0x10's word 0 (NaN for another command)
    bool words_equal;    // 0x10: word 1 bit-equal to word 0
    size_t index;        // position of the message in its write (0-based)
  };
  std::vector<FingerMsg> finger_msgs;

  // Arm state, DH frame.
  std::array<double, 6> q{}, qd{}, tau_applied{};
  std::array<int, 6> mode{};          // 0 position, 1 torque
  void set_robot_deg(const std::array<double, 6>& robot_deg);

  // Records.
  uint64_t batches = 0;               // writes that carried 0x14 or 0x200
  std::vector<Sent14> sent14;
  std::vector<ModeChange> mode_log;   // every change of mode[], in time order
  std::vector<rs_msg_t> received;     // every message the host sent
  std::vector<uint64_t> received_write; // ... and the write (1, 2, ...) each came in
  std::array<int, 6> stop_requests{}; // 0x203(0) per joint
  std::array<int, 6> torque_requests{}; // 0x203(1) per joint
  uint64_t writes = 0;

  int64_t now = 1000000000;           // virtual clock (ns)
  void advance_to(int64_t t) { if (t > now) now = t; }

  // Actuator-frame conversions (independent of the runtime's joint map).
  double act_deg(unsigned j) const;
  double act_vel(unsigned j) const;
  double act_tau_meas(unsigned j, double tau_dh) const;
  double tau_dh_from_act(unsigned j, double act_Nm) const;

 private:
  struct Chunk { int64_t t; std::vector<uint8_t> bytes; };
  static int32_t write_cb(void* ctx, const uint8_t* buf, size_t len);
  static int32_t read_cb(void* ctx, uint8_t* buf, size_t cap, int64_t deadline_ns);
  static int64_t now_cb(void* ctx);
  int32_t on_write(const uint8_t* buf, size_t len);
  int32_t on_read(uint8_t* buf, size_t cap, int64_t deadline);
  void reply(std::vector<rs_msg_t>& out, const rs_msg_t& m, bool& step_physics);
  void set_mode(unsigned j, int m);
  void step_physics();

  rs_stream_t rx_;
  std::deque<Chunk> pending_;
  jcm_d_model_t model_;
  jcm_d_data_t data_;
  std::mt19937_64 rng_{12345};
  std::mt19937_64 noise_rng_{777};    // apart from rng_: the noise leaves reorder/corrupt sequences as they were
  float current(unsigned j);          // 0.5 A + current_noise_A * N(0, 1), float32, recorded
  std::array<int64_t, 6> fifo_until_{};
  std::array<bool, 6> only_0x15_{};   // the joint's last torque command was 0x200
  bool late_stop_pending_ = false;
  std::array<bool, 6> validated_{};   // last 0x201 answered valid, not used by a switch yet
  std::array<double, 6> last_cmd_act_{};
};

}  // namespace fake
