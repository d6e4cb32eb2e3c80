// In-process fake arm: see fake_arm.hpp.
#include "fake_arm.hpp"

#include <algorithm>
#include <string>
#include <cmath>
#include <cstring>
#include <limits>

namespace fake {

FakeArm::FakeArm() {
  jcm_d_dbl_init(&model_, nullptr);
  jcm_d_data_reset(&data_);
  rs_stream_init(&rx_, framing);
  // Thesis calibration-like pose with the arm bent (robot degrees).
  set_robot_deg({{180.0, 180.0, 180.0, 0.0, 180.0, 0.0}});
}

void FakeArm::set_payload(double kg) {
  jcm_payload_t p{kg, {0, 0, 0.05}};
  jcm_d_dbl_init(&model_, &p);
}

void FakeArm::set_robot_deg(const std::array<double, 6>& r) {
  for (unsigned j = 0; j < 6; ++j) {
    q[j] = (kSigma[j] * r[j] + kOffsetDeg[j]) * kDeg;
    qd[j] = 0.0;
  }
}

jc_bus FakeArm::bus() {
  rs_stream_init(&rx_, framing);  // framing may have been changed after construction
  return jc_bus{this, &FakeArm::write_cb, &FakeArm::read_cb};
}
jc_clock FakeArm::clock() { return jc_clock{this, &FakeArm::now_cb}; }

int32_t FakeArm::write_cb(void* ctx, const uint8_t* buf, size_t len) {
  return static_cast<FakeArm*>(ctx)->on_write(buf, len);
}
int32_t FakeArm::read_cb(void* ctx, uint8_t* buf, size_t cap, int64_t deadline_ns) {
  return static_cast<FakeArm*>(ctx)->on_read(buf, cap, deadline_ns);
}
int64_t FakeArm::now_cb(void* ctx) { return static_cast<FakeArm*>(ctx)->now; }

double FakeArm::act_deg(unsigned j) const {
  double robot = (q[j] / kDeg - kOffsetDeg[j]) / kSigma[j];
  return sign[j] * (robot - zero_offset_deg[j]);
}
double FakeArm::act_vel(unsigned j) const { return sign[j] * (qd[j] / kDeg) / kSigma[j]; }
double FakeArm::act_tau_meas(unsigned j, double tau_dh) const {
  return tau_dh * sign[j] * kSigma[j] * torque_meas_sign[j];
}
double FakeArm::tau_dh_from_act(unsigned j, double act_Nm) const { return act_Nm * sign[j] * kSigma[j]; }

int32_t FakeArm::on_read(uint8_t* buf, size_t cap, int64_t deadline) {
  if (pending_.empty() || pending_.front().t > std::max(now, deadline)) {
    advance_to(deadline);
    return 0;
  }
  Chunk& c = pending_.front();
  advance_to(c.t);
  size_t n = std::min(cap, c.bytes.size());
  std::memcpy(buf, c.bytes.data(), n);
  c.bytes.erase(c.bytes.begin(), c.bytes.begin() + static_cast<long>(n));
  if (c.bytes.empty()) pending_.pop_front();
  return static_cast<int32_t>(n);
}

void FakeArm::step_physics() {
  bool all_torque = std::all_of(mode.begin(), mode.end(), [](int m) { return m == 1; });
  if (!physics || !all_torque) {
    qd.fill(0.0);
    return;
  }
  const double h = 0.0005;  // 4 substeps of a 2 ms cycle, semi-implicit Euler
  for (int s = 0; s < 4; ++s) {
    double qdd[6];
    jcm_d_dbl_forward_dynamics(&model_, &data_, q.data(), qd.data(), tau_applied.data(), qdd);
    for (unsigned j = 0; j < 6; ++j) {
      qd[j] += qdd[j] * h;
      q[j] += qd[j] * h;
    }
  }
}

static void put(std::vector<rs_msg_t>& out, const rs_msg_t& m) { out.push_back(m); }

float FakeArm::current(unsigned j) {
  double a = 0.5;
  if (current_noise_A > 0.0) a += std::normal_distribution<double>(0.0, current_noise_A)(noise_rng_);
  last_current_A[j] = static_cast<float>(a);
  return last_current_A[j];
}

void FakeArm::set_mode(unsigned j, int m) {
  if (mode[j] != m) mode_log.push_back({now, j, m});
  mode[j] = m;
}

int32_t FakeArm::on_write(const uint8_t* buf, size_t len) {
  if (fail_writes) return -1;  // the seam fails: nothing reaches the arm
  writes++;
  std::vector<rs_msg_t> in;
  rs_msg_t tmp[32];
  size_t off = 0;
  while (off < len) {
    size_t used = 0, n = 0;
    rs_stream_feed(&rx_, buf + off, len - off, tmp, 32, &used, &n);
    in.insert(in.end(), tmp, tmp + n);
    off += used;
    if (used == 0 && n == 0) break;
  }
  std::vector<rs_msg_t> out, delayed, delayed204;
  std::vector<unsigned> torque_joints;
  const uint64_t batch = batches;
  bool has14 = false;
  std::array<double, 6> g{};
  jcm_d_dbl_gravity(&model_, &data_, q.data(), g.data());

  std::vector<rs_msg_t> finger_out;
  for (size_t mi = 0; mi < in.size(); ++mi) {
    const rs_msg_t& m = in[mi];
    received.push_back(m);
    received_write.push_back(writes);
    if (rs_addr_is_finger(m.dst)) {
      const unsigned k = m.dst - RS_ADDR_FINGER_FIRST;
      FingerMsg fm{writes, k, m.cmd, std::numeric_limits<float>::quiet_NaN(), false, mi};
      if (m.cmd == RS_CMD_GET_POSITION_COMMAND) {
        rs_position_cmd_t c{};
        if (rs_dec_position_cmd(&m, &c) == RS_OK) {
          fm.position_deg = c.position_deg;
          fm.words_equal = c.words_equal;
          if (c.words_equal && std::isfinite(c.position_deg)) finger_pos[k] = c.position_deg;
        }
      }
      finger_msgs.push_back(fm);
      if (finger_silent[k]) continue;
      rs_motion_state_t s{0.1f, finger_lies[k] ? finger_lie_deg : static_cast<float>(finger_pos[k]), 0.0f,
                          0.01f * static_cast<float>(writes % 7), 0};
      rs_msg_t r;
      if (m.cmd == RS_CMD_GET_ACTUALPOSITION && rs_enc_actual_position(&r, m.dst, &s) == RS_OK) finger_out.push_back(r);
      if (m.cmd == RS_CMD_GET_POSITION_COMMAND && rs_enc_position_current(&r, m.dst, &s) == RS_OK)
        finger_out.push_back(r);
      continue;
    }
    if (!rs_addr_is_joint(m.dst)) continue;
    const unsigned j = m.dst - RS_ADDR_JOINT_FIRST;
    const bool is14 = m.cmd == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES || m.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
    if (is14) has14 = true;
    if (static_cast<int>(j) == silent_joint && (silent_in_startup || batch >= silent_from)) {
      if (is14) {
        rs_pos_torque_cmd_t c;
        rs_dec_pos_torque_cmd(&m, &c, nullptr);
        sent14.push_back({batch, j, c.position_deg, c.torque_Nm, m.cmd, c.torque_kp, c.control_mode, now});
      }
      if (m.cmd == RS_CMD_SWITCH_CONTROL_MODE_REQUEST) {
        uint32_t v;
        rs_dec_switch_mode_request(&m, &v, nullptr);
        (v == 0 ? stop_requests : torque_requests)[j]++;
      }
      continue;
    }
    rs_msg_t r;
    switch (m.cmd) {
      case RS_CMD_GET_ACTUALPOSITION: {
        rs_motion_state_t s{current(j), static_cast<float>(act_deg(j)), static_cast<float>(act_vel(j)),
                            static_cast<float>(act_tau_meas(j, g[j])), 0};
        rs_enc_actual_position(&r, m.dst, &s);
        put(out, r);
        break;
      }
      case RS_CMD_SEND_TORQUE_CONFIG_SAFETY:
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_1:
      case RS_CMD_SEND_TORQUE_CONFIG_CONTROL_PARAM_2:
      case RS_CMD_SEND_TORQUE_CONFIG_FEEDFORWARD_ADVANCED:
      case RS_CMD_SEND_TORQUE_CONTROL_LIMITS: {
        const int ji = static_cast<int>(j);
        if (ji == no_ack_joint && (no_ack_cmd == 0 || no_ack_cmd == m.cmd)) break;
        rs_ack_t a{};
        a.acked_cmd = ji == bad_echo_joint ? 0u : m.cmd;  // word 0, as armms-ros reads it
        rs_enc_ack(&r, ji == nack_joint && nack_cmd == m.cmd ? RS_CMD_NACK : RS_CMD_ACK, m.dst, &a);
        put(out, r);
        break;
      }
      case RS_CMD_GET_TORQUE_VALIDATION_REQUEST: {
        rs_torque_validation_t v{};
        v.value_raw = static_cast<int>(j) == refuse_validation_joint ? 0u : 1u;
        const double meas_act = act_tau_meas(j, g[j]) / torque_meas_sign[j];  // true torque, actuator frame
        if (check_validation && std::fabs(last_cmd_act_[j] - meas_act) > (j < 3 ? 1.5 : 0.7)) v.value_raw = 0u;
        validated_[j] = v.value_raw == 1u;
        rs_enc_torque_validation(&r, m.dst, &v);
        put(out, r);
        break;
      }
      case RS_CMD_SWITCH_CONTROL_MODE_REQUEST: {
        uint32_t v = 0;
        rs_dec_switch_mode_request(&m, &v, nullptr);
        if (v == 1) {
          torque_requests[j]++;
          const double meas_act = act_tau_meas(j, g[j]) / torque_meas_sign[j];  // true torque, actuator frame
          const bool agree = !check_at_switch || validated_[j] || mode[j] == 1 ||
                             std::fabs(last_cmd_act_[j] - meas_act) <= (j < 3 ? 1.5 : 0.7);
          const bool refuse = static_cast<int>(j) == refuse_switch_joint &&
                              (refuse_switch_times < 0 || refused_switches[j] < refuse_switch_times);
          validated_[j] = false;
          if (refuse || !agree) {
            refused_switches[j]++;
            rs_enc_switch_mode_reply(&r, m.dst, refuse ? refuse_switch_value : static_cast<uint32_t>(RS_MODE_REPLY_NONE));
          } else {
            set_mode(j, 1);
            rs_enc_switch_mode_reply(&r, m.dst, RS_MODE_REPLY_TORQUE);
          }
          if (static_cast<int>(j) == lose_204_joint && (lose_204_times < 0 || lost_204[j] < lose_204_times)) {
            lost_204[j]++;
          } else if (static_cast<int>(j) == delay_204_joint) {
            delayed204.push_back(r);
          } else {
            put(out, r);
          }
        } else {
          stop_requests[j]++;
          if (static_cast<int>(j) == ignore_stop_joint) break;
          set_mode(j, 0);
          if (static_cast<int>(j) == late_stop_joint) {
            late_stop_pending_ = true;
            break;
          }
          rs_enc_switch_mode_reply(&r, m.dst, RS_MODE_REPLY_POSITION);
          put(out, r);
        }
        break;
      }
      case RS_CMD_GET_POSITION_COMMAND_ALL_VALUES:
      case RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND: {
        rs_pos_torque_cmd_t c;
        rs_dec_pos_torque_cmd(&m, &c, nullptr);
        sent14.push_back({batch, j, c.position_deg, c.torque_Nm, m.cmd, c.torque_kp, c.control_mode, now});
        last_cmd_act_[j] = static_cast<double>(c.torque_Nm);
        if (mode[j] == 1) tau_applied[j] = tau_dh_from_act(j, static_cast<double>(c.torque_Nm));
        torque_joints.push_back(j);
        only_0x15_[j] = m.cmd == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
        break;
      }
      default:
        break;
    }
  }

  if (has14) {
    batches++;
    step_physics();
    jcm_d_dbl_gravity(&model_, &data_, q.data(), g.data());
    for (unsigned j : torque_joints) {
      const int ji = static_cast<int>(j);
      const uint8_t src = static_cast<uint8_t>(RS_ADDR_JOINT_FIRST + j);
      if (ji == drop_joint && std::find(drop_batches.begin(), drop_batches.end(), batch) != drop_batches.end())
        continue;
      rs_msg_t r;
      if (ji == error_joint && batch == error_at) {
        rs_error_report_t e{};
        e.error_type = RS_ERROR_VELOCITY;
        rs_enc_error_report(&r, src, &e);
        put(out, r);
        continue;
      }
      std::vector<rs_msg_t>& dst = (ji == delay_joint && batch == delay_at) ? delayed : out;
      const double tau_meas = mode[j] == 1 ? tau_applied[j] : g[j];
      rs_motion_state_t s{current(j), static_cast<float>(act_deg(j)), static_cast<float>(act_vel(j)),
                          static_cast<float>(act_tau_meas(j, tau_meas)), 0};
      if (&dst == &delayed) s.position_deg += 30.0f;  // a stale value the test can recognise
      if (ji == implausible_joint && batch >= implausible_from && batch < implausible_to) s.position_deg += 1000.0f;
      if (ji == nan_joint && batch >= nan_at) s.torque_Nm = std::numeric_limits<float>::quiet_NaN();
      rs_enc_all_values_1(&r, src, &s);
      dst.push_back(r);
      if (!only_0x15_[j]) {
        rs_all_values_2_t v2{};
        v2.temperature_raw = static_cast<int16_t>(3000 + 10 * static_cast<int>(j));  // 30.0 + 0.1 j degC
        rs_enc_all_values_2(&r, src, &v2);
        dst.push_back(r);
      }
      if (ji == fallback_joint && batch == fallback_at) set_mode(j, 0);
      if (replies == 3 && !only_0x15_[j]) {
        rs_all_values_3_t v3{};
        v3.word_raw[3] = mode[j] == 1 ? 1u : 0u;  // status, bit 0: torque mode (hostsim's layout)
        rs_enc_all_values_3(&r, src, &v3);
        dst.push_back(r);
      }
      if (ji == late_stop_joint && late_stop_pending_) {
        late_stop_pending_ = false;
        rs_enc_switch_mode_reply(&r, src, RS_MODE_REPLY_POSITION);
        put(out, r);
      }
      if (ji == fallback_joint && batch == fallback_at && fallback_204) {
        rs_enc_switch_mode_reply(&r, src, RS_MODE_REPLY_POSITION);
        put(out, r);
      }
    }
  }
  if (has14 && reply_hook) reply_hook(batch, out);
  out.insert(out.end(), finger_out.begin(), finger_out.end());
  if (reorder) std::shuffle(out.begin(), out.end(), rng_);

  auto serialise = [&](const std::vector<rs_msg_t>& msgs, int64_t t) {
    if (msgs.empty()) return;
    Chunk c{t, {}};
    for (const rs_msg_t& m : msgs) {
      uint8_t fb[RS_FRAME_MAX];
      size_t fl = 0;
      rs_frame_encode(framing, &m, fb, sizeof fb, &fl);
      c.bytes.insert(c.bytes.end(), fb, fb + fl);
    }
    if (corrupt_byte_rate > 0.0) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (uint8_t& b : c.bytes)
        if (u(rng_) < corrupt_byte_rate) b = static_cast<uint8_t>(b ^ (1u << (rng_() % 8)));
    }
    // Keep the queue ordered by time.
    auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Chunk& x) { return x.t > t; });
    pending_.insert(it, std::move(c));
  };
  // One actuator's replies leave in order: while a delayed set of joint j is
  // still in flight, j's newer replies queue behind it.
  const int64_t t_out = now + latency_ns;
  std::vector<rs_msg_t> on_time;
  std::array<std::vector<rs_msg_t>, 6> queued;
  for (const rs_msg_t& m : out) {
    const unsigned j = m.src - RS_ADDR_JOINT_FIRST;
    if (rs_addr_is_joint(m.src) && fifo_until_[j] > t_out) {
      queued[j].push_back(m);
    } else {
      on_time.push_back(m);
    }
  }
  serialise(on_time, t_out);
  for (unsigned j = 0; j < 6; ++j) serialise(queued[j], fifo_until_[j] + 1000);
  serialise(delayed204, t_out + delay_204_ns);
  if (!delayed.empty()) {
    serialise(delayed, t_out + delay_ns);
    fifo_until_[static_cast<unsigned>(delay_joint)] = t_out + delay_ns;
  }
  return static_cast<int32_t>(len);
}

}  // namespace fake
