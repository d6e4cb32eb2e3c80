// hostsim dispatch: command -> actuator call -> replies, per the actuator protocol.
#include "hostsim/dispatch.hpp"

#include <algorithm>
#include <cmath>

namespace hostsim {

namespace {

void ack(uint8_t a, uint16_t cmd, bool ok, std::vector<rs_msg_t>* out) {
  rs_ack_t v{cmd, {0, 0, 0}};
  rs_msg_t m;
  if (rs_enc_ack(&m, ok ? RS_CMD_ACK : RS_CMD_NACK, a, &v) == RS_OK) out->push_back(m);
}

// 0x02 and 0x11 share one layout (the 2019 client reads 0x11 exactly like 0x02): f32
// current A, position deg, velocity deg/s, torque Nm. Encoded from raw words so the
// reply keeps this order whatever typed view the codec gives 0x11.
bool enc_state(rs_msg_t* m, uint16_t cmd, uint8_t a, const rs_motion_state_t& s) {
  rs_raw_payload_t p{};
  p.word_raw[0] = rs_f32_to_bits(s.current_A);
  p.word_raw[1] = rs_f32_to_bits(s.position_deg);
  p.word_raw[2] = rs_f32_to_bits(s.velocity_degps);
  p.word_raw[3] = rs_f32_to_bits(s.torque_Nm);
  return rs_enc_raw(m, cmd, a, RS_ADDR_HOST, &p) == RS_OK;
}

// Settings that carry a value hostsim acts on: finite and inside (lo, hi].
bool usable(float v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; }

}  // namespace

bool is_motion_cmd(uint16_t cmd) {
  return cmd == RS_CMD_GET_ACTUALPOSITION || cmd == RS_CMD_GET_POSITION_COMMAND ||
         cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
}

bool Dispatch::apply_motion(const rs_msg_t& m, double now_s, bool* extended) {
  const uint8_t a = m.dst;
  const bool joint = rs_addr_is_joint(a);
  const size_t j = joint ? a - RS_ADDR_JOINT_FIRST : 0;
  if (m.cmd == RS_CMD_GET_POSITION_COMMAND) {
    rs_position_cmd_t c{};
    if (rs_dec_position_cmd(&m, &c) != RS_OK) return true;
    if (!c.words_equal) {
      // Kinova's header: both words must be equal. A mismatch is a firmware bug: the
      // setpoint is ignored and a command error is latched, so the firmware sees it.
      if (joint) act_[j].command_position(std::nan(""));
      return false;
    }
    if (joint) act_[j].command_position(c.position_deg);
    else if (std::isfinite(c.position_deg))
      finger_[a - RS_ADDR_FINGER_FIRST].cmd_deg = std::max(0.0, std::min(120.0, static_cast<double>(c.position_deg)));
  } else if (m.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || m.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
    rs_pos_torque_cmd_t c{};
    if (rs_dec_pos_torque_cmd(&m, &c, &codec_) != RS_OK) return true;
    // 0x200 always answers 0x15 alone; its word 1 (the 2019 client writes the measured
    // torque there as an integer during start-up) is in the record and not acted on.
    if (m.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES && codec_.reply_flag_word != RS_REPLY_FLAG_NONE &&
        c.reply_flag_known)
      *extended = c.extended_reply;
    if (joint) {
      if (act_[j].mode() == ActMode::kPosition) act_[j].command_position(c.position_deg);
      act_[j].command_torque(c.torque_Nm, now_s);
    } else if (std::isfinite(c.position_deg)) {
      finger_[a - RS_ADDR_FINGER_FIRST].cmd_deg = std::max(0.0, std::min(120.0, static_cast<double>(c.position_deg)));
    }
  }
  return true;
}

bool Dispatch::lose_answer(size_t joint) {
  for (size_t i = 0; i < faults_.specs().size(); ++i) {
    const FaultSpec& f = faults_.specs()[i];
    if (!faults_.acts_on(i, FaultSpec::kLose204, joint)) continue;
    if (f.n > 0 && faults_.bursts(i) >= static_cast<uint64_t>(f.n)) continue;
    faults_.count_burst(i);
    return true;
  }
  return false;
}

void Dispatch::apply_setting(const rs_msg_t& m, double now_s, std::vector<rs_msg_t>* out) {
  const uint8_t a = m.dst;
  const bool joint = rs_addr_is_joint(a);
  const size_t j = joint ? a - RS_ADDR_JOINT_FIRST : 0;
  rs_msg_t r;
  if (!joint) {  // fingers accept settings without effect
    ack(a, m.cmd, true, out);
    return;
  }
  Actuator& ac = act_[j];
  switch (m.cmd) {
    case RS_CMD_SEND_TORQUE_CONFIG_SAFETY: {
      rs_torque_safety_t c{};
      const bool ok = rs_dec_torque_safety(&m, &c) == RS_OK && ac.configure_safety(c.max_torque_Nm, c.safety_factor);
      ack(a, m.cmd, ok, out);
      break;
    }
    case RS_CMD_GET_TORQUE_VALIDATION_REQUEST: {
      rs_torque_validation_t v{ac.validate_torque() ? RS_TORQUE_VALID : 0u, false};
      if (rs_enc_torque_validation(&r, a, &v) == RS_OK) out->push_back(r);
      break;
    }
    case RS_CMD_SWITCH_CONTROL_MODE_REQUEST: {
      uint32_t raw = 0;
      bool known = false;
      rs_dec_switch_mode_request(&m, &raw, &known);
      uint32_t reply = RS_MODE_REPLY_NONE;
      if (known) {
        const bool want_torque = raw == RS_CTRL_MODE_TORQUE;
        const ActMode md = ac.request_mode(want_torque ? ActMode::kTorque : ActMode::kPosition, now_s);
        if (md == ActMode::kTorque) reply = RS_MODE_REPLY_TORQUE;
        else reply = want_torque ? refusal_answer_ : static_cast<uint32_t>(RS_MODE_REPLY_POSITION);
      }
      // lose204: the switch to torque mode happens, its answer is lost (the first n times).
      if (known && raw == RS_CTRL_MODE_TORQUE && lose_answer(j)) break;
      if (rs_enc_switch_mode_reply(&r, a, reply) == RS_OK) out->push_back(r);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1: {
      // f32[2] torque inactivity time (ms): the torque-mode watchdog. The velocity and
      // feed-forward filters and the error resend time are recorded only.
      rs_torque_params1_t c{};
      const bool ok = rs_dec_torque_params1(&m, &c) == RS_OK && std::isfinite(c.inactivity_time_ms) &&
                      c.inactivity_time_ms >= 1.0f && c.inactivity_time_ms <= 10000.0f;
      if (ok) ac.set_watchdog_ms(c.inactivity_time_ms);
      ack(a, m.cmd, ok, out);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2: {
      // f32[0] switch threshold, taken as Nm (the unit is not public; abr sends 5, which
      // as Nm admits the 0 Nm test torques at a gravity-neutral pose). The position-limit
      // distance, error dead band and torque brake are recorded only.
      rs_torque_params2_t c{};
      const bool ok = rs_dec_torque_params2(&m, &c) == RS_OK && usable(c.switch_threshold, 0.0, 1000.0);
      if (ok) ac.set_switch_threshold(c.switch_threshold);
      ack(a, m.cmd, ok, out);
      break;
    }
    case RS_CMD_SEND_TORQUE_CONTROL_LIMITS: {
      // f32[1] torque-error rate limiter, taken as Nm per millisecond of the torque loop's
      // target (not public; abr's 0.02 is then 20 Nm/s, while per second it would freeze
      // torque control). 0 = no limit. The control gain max is recorded only.
      rs_torque_limits_t c{};
      const bool ok = rs_dec_torque_limits(&m, &c) == RS_OK && std::isfinite(c.torque_error_rate_Nm) &&
                      c.torque_error_rate_Nm >= 0.0f && c.torque_error_rate_Nm <= 1000.0f;
      if (ok) ac.set_torque_rate_limit(c.torque_error_rate_Nm * 1000.0);
      ack(a, m.cmd, ok, out);
      break;
    }
    case RS_CMD_CLEAR_FAULT_FLAG: {
      uint32_t type = 0;
      rs_dec_clear_fault(&m, &type);
      ac.clear_errors(type);
      ack(a, m.cmd, true, out);
      break;
    }
    case RS_CMD_SET_ZERO_TORQUESENSOR:
      ac.zero_torque_sensor();
      ack(a, m.cmd, true, out);
      break;
    case RS_CMD_PROGRAM_JOINT_ZERO: {
      // Word 0 (float32) is the angle the current position reads from now on; all-zero
      // data (the encoder's default) programs 0 deg.
      float v = 0;
      rs_msg_get_f32(&m, 0, &v);
      ac.program_zero(v);
      ack(a, m.cmd, std::isfinite(v), out);
      break;
    }
    case RS_CMD_GET_TEMPERATURE: {
      rs_raw_payload_t p{};
      p.word_raw[0] = rs_f32_to_bits(static_cast<float>(ac.temp_frame_C()));
      p.word_raw[1] = rs_f32_to_bits(static_cast<float>(ac.temp_winding_C()));
      if (rs_enc_raw(&r, RS_CMD_SET_TEMPERATURE, a, RS_ADDR_HOST, &p) == RS_OK) out->push_back(r);
      break;
    }
    case RS_CMD_STAR_ASSERV:
    case RS_CMD_STOP_ASSERV:
    case RS_CMD_SEND_TORQUE_CONFIG_FILTERS:
    case RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED:
    case RS_CMD_SET_PID_FILTERS:
    case RS_CMD_KP_GAIN:
    case RS_CMD_KI_KD_GAIN:
      // Accepted and recorded; their effect on the real actuator is not public.
      ack(a, m.cmd, true, out);
      break;
    default:
      ack(a, m.cmd, false, out);
      break;
  }
}

void Dispatch::motion_replies(uint8_t a, uint16_t cmd, bool extended, std::vector<rs_msg_t>* out) {
  rs_msg_t m;
  if (rs_addr_is_finger(a)) {
    // The joints' 0x02 layout: no current or torque model, the velocity word is the finger's
    // rate (deg/s) as it moves toward its command.
    const Finger& f = finger_[a - RS_ADDR_FINGER_FIRST];
    rs_motion_state_t ms{0.0f, static_cast<float>(f.pos_deg), static_cast<float>(f.vel_deg_s), 0.0f, 0};
    if (cmd == RS_CMD_GET_ACTUALPOSITION && enc_state(&m, RS_CMD_SEND_ACTUALPOSITION, a, ms)) out->push_back(m);
    if (cmd == RS_CMD_GET_POSITION_COMMAND && enc_state(&m, RS_CMD_SEND_POSITION_CURRENT, a, ms)) out->push_back(m);
    if (cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) {
      if (rs_enc_all_values_1(&m, a, &ms) == RS_OK) out->push_back(m);
    }
    return;
  }
  const size_t j = a - RS_ADDR_JOINT_FIRST;
  const size_t first = out->size();
  Actuator& ac = act_[j];
  ActReading r = ac.read();
  faults_.spoil_reading(j, &r);
  if (torque_sign_flip_ & (1u << j)) r.torque_Nm = -r.torque_Nm;
  rs_motion_state_t ms{static_cast<float>(r.current_A), static_cast<float>(r.position_deg),
                       static_cast<float>(r.velocity_degps), static_cast<float>(r.torque_Nm), 0};
  switch (cmd) {
    case RS_CMD_GET_ACTUALPOSITION:
      if (rs_enc_actual_position(&m, a, &ms) == RS_OK) out->push_back(m);
      break;
    case RS_CMD_GET_POSITION_COMMAND:
      if (enc_state(&m, RS_CMD_SEND_POSITION_CURRENT, a, ms)) out->push_back(m);
      break;
    case RS_CMD_GET_POSITION_COMMAND_ALL_VALUES:
    case RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND: {
      if (rs_enc_all_values_1(&m, a, &ms) == RS_OK) out->push_back(m);
      if (cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND) break;  // fewer replies
      rs_all_values_2_t v2{};
      v2.pwm_raw = static_cast<float>(r.pwm);
      v2.optical_position_deg = ms.position_deg;
      // Accelerometer at rest: the reaction to gravity, +1 g up, in the link frame.
      const Eigen::Vector3d g_link = arm_.R_base_link(static_cast<int>(j)).transpose() * Eigen::Vector3d(0, 0, 1);
      for (int k = 0; k < 3; ++k)
        v2.accel_raw[k] = static_cast<int16_t>(std::lround(std::max(-30.0, std::min(30.0, g_link[k])) * 1000.0));
      v2.temperature_raw = static_cast<int16_t>(std::lround(std::max(-300.0, std::min(300.0, r.temp_frame_C)) * 100.0));
      if (rs_enc_all_values_2(&m, a, &v2) == RS_OK) out->push_back(m);
      if (extended) {
        // 0x17 is not public beyond "motor current and absolute position"; hostsim fills:
        // f32[0] current (A), f32[1] position (deg), f32[2] winding temperature (C),
        // u32[3] status: bit 0 torque mode, bits 16..31 latched error bits >> 0.
        rs_all_values_3_t v3{};
        v3.word_raw[0] = rs_f32_to_bits(ms.current_A);
        v3.word_raw[1] = rs_f32_to_bits(ms.position_deg);
        v3.word_raw[2] = rs_f32_to_bits(static_cast<float>(r.temp_winding_C));
        v3.word_raw[3] = (ac.mode() == ActMode::kTorque ? 1u : 0u) | ((ac.errors() & 0xFFFFu) << 16);
        if (rs_enc_all_values_3(&m, a, &v3) == RS_OK) out->push_back(m);
      }
      break;
    }
    default: break;
  }
  // The burst faults see this joint's replies only, not what an earlier call left in out.
  std::vector<rs_msg_t> burst(out->begin() + static_cast<long>(first), out->end());
  out->erase(out->begin() + static_cast<long>(first), out->end());
  error_reports(j, &burst);
  alter_burst(j, cmd, &burst);
  out->insert(out->end(), burst.begin(), burst.end());
}

void Dispatch::error_reports(size_t j, std::vector<rs_msg_t>* out) const {
  const uint32_t e = act_[j].errors();
  for (uint32_t type = 1; type < RS_ERROR_TYPE_COUNT; ++type) {
    if (!(e & (1u << type))) continue;
    rs_error_report_t er{type, true, 0, 0, 0};
    rs_msg_t m;
    if (rs_enc_error_report(&m, static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + j), &er) == RS_OK) out->push_back(m);
  }
}

void Dispatch::alter_burst(size_t joint, uint16_t cmd, std::vector<rs_msg_t>* msgs) {
  if (msgs->empty()) return;
  // Stale: the fresh burst is built (one noise draw, as always) but the previous one of the
  // same command goes out instead, byte for byte; the kept burst stays the last fresh one.
  bool replaced = false;
  for (size_t i = 0; i < faults_.specs().size() && !replaced; ++i) {
    const FaultSpec& f = faults_.specs()[i];
    if (!faults_.acts_on(i, FaultSpec::kStale, joint)) continue;
    if (last_burst_[joint].empty() || last_cmd_[joint] != cmd) continue;
    if (f.n > 0 && faults_.bursts(i) >= static_cast<uint64_t>(f.n)) continue;
    faults_.count_burst(i);
    *msgs = last_burst_[joint];
    replaced = true;
  }
  if (!replaced) {
    last_burst_[joint] = *msgs;
    last_cmd_[joint] = cmd;
  }
  for (size_t i = 0; i < faults_.specs().size(); ++i) {
    const FaultSpec& f = faults_.specs()[i];
    if (!faults_.acts_on(i, FaultSpec::kWrongSrc, joint)) continue;
    for (rs_msg_t& m : *msgs) m.src = static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + f.as);
  }
  for (size_t i = 0; i < faults_.specs().size(); ++i) {
    const FaultSpec& f = faults_.specs()[i];
    if (!faults_.acts_on(i, FaultSpec::kDup, joint)) continue;
    // rate 1 draws nothing, so the other faults' random sequence is that of a run without it.
    if (f.rate < 1 && !faults_.draw(f.rate)) continue;
    rs_msg_t copy = (*msgs)[0];
    float pos = 0;
    // Word 1 is the position in every state reply (0x02, 0x11, 0x15).
    if (f.differ && rs_msg_get_f32(&copy, 1, &pos) == RS_OK) rs_msg_set_f32(&copy, 1, pos + kDupDifferDeg);
    msgs->insert(msgs->begin() + 1, copy);
  }
}

}  // namespace hostsim
