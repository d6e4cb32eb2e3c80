/* Configuration defaults, validation and runtime initialisation. */
#include <string.h>

#include "runtime_internal.h"

const char *jc_rt_status_name(jc_rt_status s) {
  switch (s) {
    case JC_RT_OK: return "OK";
    case JC_RT_ERR_NULL: return "ERR_NULL";
    case JC_RT_ERR_CONFIG: return "ERR_CONFIG";
    case JC_RT_ERR_STATE: return "ERR_STATE";
  }
  return "?";
}

const char *jc_phase_name(jc_phase p) {
  switch (p) {
    case JC_PHASE_IDLE: return "IDLE";
    case JC_PHASE_DISCOVER: return "DISCOVER";
    case JC_PHASE_CHECK_POSE: return "CHECK_POSE";
    case JC_PHASE_SAFETY_CONFIG: return "SAFETY_CONFIG";
    case JC_PHASE_INACTIVITY_CONFIG: return "INACTIVITY_CONFIG";
    case JC_PHASE_GRAVITY: return "GRAVITY";
    case JC_PHASE_VALIDATE: return "VALIDATE";
    case JC_PHASE_SWITCH_TORQUE: return "SWITCH_TORQUE";
    case JC_PHASE_RUN: return "RUN";
    case JC_PHASE_STOP_RAMP: return "STOP_RAMP";
    case JC_PHASE_STOP_SWITCH: return "STOP_SWITCH";
    case JC_PHASE_RELEASED: return "RELEASED";
    case JC_PHASE_FEEDFORWARD_CONFIG: return "FEEDFORWARD_CONFIG";
    case JC_PHASE_PARAMS2_CONFIG: return "PARAMS2_CONFIG";
    case JC_PHASE_LIMITS_CONFIG: return "LIMITS_CONFIG";
    case JC_PHASE_TEST_TORQUE: return "TEST_TORQUE";
  }
  return "?";
}

static void copy_name(char *dst, const char *src) {
  size_t i = 0;
  for (; i + 1u < JC_NAME_LEN && src[i] != '\0'; ++i) dst[i] = src[i];
  dst[i] = '\0';
}

void jc_config_default(jc_config *cfg) {
  memset(cfg, 0, sizeof(*cfg));
  cfg->framing = RS_FRAMING_RAW;
  rs_codec_cfg_default(&cfg->codec);
  cfg->plan_command = RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
  cfg->plan_round_robin = false;
  cfg->replies_per_cmd = 3u;
  /* abr_jaco2 at its 2019 head, 0x200 (docs/protocol.md, "Bus plans"). */
  static const uint16_t k_kp_0x200[JC_NJ] = {1000u, 1500u, 1000u, 1750u, 1750u, 1750u};
  for (unsigned j = 0; j < JC_NJ; ++j) {
    cfg->torque_kp_0x200[j] = k_kp_0x200[j];
    cfg->control_mode_0x200[j] = 0x01u;
    cfg->damping_0x200[j] = 0u;
  }
  /* abr_jaco2's torque Kp 1.75 * 1000; mode and damping 0 (their meaning is not public). */
  cfg->torque_kp = 1750u;
  cfg->control_mode = 0u;
  cfg->damping = 0u;
  cfg->period_ns = 2000000;
  cfg->reply_timeout_ns = 1800000;
  cfg->min_reply_latency_ns = 0;
  cfg->stale_repeat_limit = 3u;
  cfg->startup_timeout_ns = 50000000;
  cfg->gravity_cycles = 50u;
  cfg->gravity_max_misses = 5u;
  jc_limits_default(&cfg->limits);
  for (unsigned j = 0; j < JC_NJ; ++j) cfg->torque_safety_max_Nm[j] = (float)cfg->limits.tau_max_Nm[j];
  cfg->torque_safety_factor = 1.0f;
  /* abr_jaco2 at its 2019 head (docs/protocol.md, "The latest public client"). */
  cfg->torque_inactivity_ms = 501.0f;
  cfg->torque_params1_velocity_limit_filter = 50.0f;
  cfg->torque_params1_feedforward_filter = 1.0f;
  cfg->torque_params1_error_resend_ms = 200.0f;
  cfg->startup_profile = JC_STARTUP_ABR2019;
  cfg->torque_ff_velocity_under_gain = 0.8f;
  cfg->torque_ff_current_voltage_conversion = 125.0f;
  cfg->torque_ff_static_friction = 2.0f;
  cfg->torque_ff_max_static_friction = 2.0f;
  cfg->torque_params2_switch_threshold = 5.0f;
  cfg->torque_params2_position_limit_distance = 5.0f;
  cfg->torque_params2_error_deadband = 1.0f;
  cfg->torque_params2_torque_brake = 0.0f;
  cfg->torque_limits_control_gain_max = 4.0f;
  cfg->torque_limits_error_rate = 0.02f;
  cfg->test_torque = JC_TEST_TORQUE_HOLD;
  cfg->test_word1 = JC_TEST_WORD1_INT;
  cfg->switch_rounds = 5u;
  cfg->switch_attempts = 3u;
  cfg->ack_echo_word = -1;
  cfg->check_start_pose = false;
  cfg->start_pose_tol_deg = 5.0;
  cfg->gravity_check_tol_Nm = 0.0;
  jc_joint_map_cfg_default(&cfg->joint_map);
  cfg->max_consecutive_misses = 5u;
  cfg->mode_status_word_0x17 = -1;
  cfg->mode_status_torque_bit = 0u;
  cfg->stop_ramp_ns = 500000000;
  cfg->stop_brake_ns = 1000000000;
  cfg->stop_rest_rad_s = 0.035;
  cfg->stop_brake_decel_rad_s2 = 75.0 * JC_DEG2RAD;
  cfg->gravity_from_measured = true;
  for (unsigned j = 0; j < JC_NJ; ++j) cfg->gravity_meas_max_dev_Nm[j] = j < 3u ? 6.0 : 2.0;
  cfg->entry_blend_ns = 0;
  cfg->stop_switch_attempts = 3u;
  cfg->vel_source = JC_VEL_ACTUATOR;
  cfg->fd_hold_eps_rad = 1e-7;
  /* The trust check (runtime.h, jc_trust_cfg, says why each value). */
  cfg->trust.pos_tol_deg = 0.1;
  cfg->trust.vel_tol_deg_s = 10.0;
  cfg->trust.accel_max_deg_s2 = 35000.0;
  cfg->trust.vel_lag_s = 0.005;
  cfg->trust.timing_slack_s = 0.002;
  cfg->trust.window_cycles = 250u;
  cfg->trust.window_tol_deg = 0.5;
  cfg->trust.window_rel = 0.05;
  cfg->trust.retrust_samples = 3u;
  cfg->trust.reject_cycles = 4u;
  cfg->trust.torque_tol_Nm = 1.5;
  cfg->trust.torque_tol_peak_frac = 0.1;
  cfg->trust.torque_rate_Nm_s = 20.0;
  cfg->trust.torque_cycles = 25u;
  cfg->trust.frozen_ref_move_deg = 1.0;
  copy_name(cfg->controller, "ct_joint_pd");
  copy_name(cfg->trajectory, "hold");
  jc_ctrl_gains_default(&cfg->gains);
  jc_traj_params_default(&cfg->traj);
  cfg->model_scalar = JC_MODEL_SCALAR_DOUBLE;
  jc_tp_cfg_default(&cfg->teleop);
  cfg->fingers = false;
  cfg->finger_lost_misses = 5u;
}

/* The reference generator: the teleop generator for "teleop", else the named trajectory.
 * "teleop" binds "hold" as the trajectory too, so nothing that reads ctl.traj sees an
 * unbound one. */
static const char *init_reference(jc_runtime *rt) {
  const jc_config *cfg = &rt->cfg;
  rt->ctl.teleop_on = strcmp(cfg->trajectory, "teleop") == 0;
  if (rt->ctl.teleop_on) {
    if (jc_trajectory_init(&rt->ctl.traj, "hold", &cfg->traj) != JC_CTRL_OK) return "traj";
    if (jc_tp_init(&rt->ctl.tp, &cfg->teleop, cfg->limits.q_min_rad, cfg->limits.q_max_rad) != JC_CTRL_OK ||
        jc_tp_set_joint_speed_limits(&rt->ctl.tp, cfg->limits.qd_max_rad_s) != JC_CTRL_OK)
      return "teleop";
    return NULL;
  }
  if (jc_trajectory_init(&rt->ctl.traj, cfg->trajectory, &cfg->traj) != JC_CTRL_OK) return "traj";
  return NULL;
}

jc_rt_status jc_config_set_position_limits_robot_deg(jc_config *cfg, const double min_robot_deg[JC_NJ],
                                                     const double max_robot_deg[JC_NJ]) {
  if (cfg == NULL || min_robot_deg == NULL || max_robot_deg == NULL) return JC_RT_ERR_NULL;
  jc_model_data_t d;
  jc_joint_map jm;
  jc_joint_map_cfg id;
  jc_model_data_reset(&d, JC_MODEL_SCALAR_DOUBLE);
  jc_joint_map_cfg_default(&id);
  if (jc_joint_map_init(&jm, &id, &d) != JC_ACT_OK) return JC_RT_ERR_CONFIG;
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!jcu_is_finite(min_robot_deg[j]) || !jcu_is_finite(max_robot_deg[j]) ||
        !(min_robot_deg[j] < max_robot_deg[j]))
      return JC_RT_ERR_CONFIG;
    double a = jc_joint_map_robot_deg_to_q_rad(&jm, j, min_robot_deg[j]);
    double b = jc_joint_map_robot_deg_to_q_rad(&jm, j, max_robot_deg[j]);
    cfg->limits.q_min_rad[j] = a < b ? a : b;
    cfg->limits.q_max_rad[j] = a < b ? b : a;
  }
  return JC_RT_OK;
}

static bool name_ok(const char *s) {
  for (size_t i = 0; i < JC_NAME_LEN; ++i)
    if (s[i] == '\0') return i > 0u;
  return false;
}

/* The name of the first invalid field, or NULL. */
static const char *check_config(const jc_config *c) {
  if (c->framing != RS_FRAMING_RAW && c->framing != RS_FRAMING_FRAMED) return "framing";
  if (rs_codec_cfg_check(&c->codec) != RS_OK) return "codec";
  if (c->replies_per_cmd != 2u && c->replies_per_cmd != 3u) return "replies_per_cmd";
  if (c->plan_command != RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND &&
      c->plan_command != RS_CMD_GET_POSITION_COMMAND_ALL_VALUES)
    return "plan_command";
  if (c->plan_round_robin && c->plan_command != RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND)
    return "plan_round_robin (needs plan_command 0x200)";
  if (c->period_ns <= 0 || c->period_ns > 1000000000) return "period_ns";
  if (c->reply_timeout_ns <= 0) return "reply_timeout_ns";
  if (c->min_reply_latency_ns < 0 || c->min_reply_latency_ns >= c->reply_timeout_ns)
    return "min_reply_latency_ns";
  if (c->startup_timeout_ns <= 0) return "startup_timeout_ns";
  if (c->gravity_cycles < 1u || c->gravity_cycles > 100000u) return "gravity_cycles";
  if (jc_model_scalar_name(c->model_scalar) == NULL) return "model_scalar";
  switch (jc_limits_validate(&c->limits)) {
    case 0: break;
    case 1: return "limits.tau_max_Nm";
    case 2: return "limits.tau_rate_Nm_per_cycle";
    case 3: return "limits.qd_max_rad_s";
    case 4: return "limits.q_min_rad/q_max_rad";
    case 5: return "limits.track_err_max_rad";
    case 6: return "limits.track_pos_err_max_m";
    default: return "limits.track_rot_err_max_rad";
  }
  for (unsigned j = 0; j < JC_NJ; ++j) {
    if (!jcu_is_finite_f(c->torque_safety_max_Nm[j]) || c->torque_safety_max_Nm[j] <= 0.0f ||
        /* float32 on the wire: 6.8 rounds up to 6.8000002, allow that rounding */
        (double)c->torque_safety_max_Nm[j] > JC_ARM_PEAK_TORQUE_NM(j) * (1.0 + 1e-6))
      return "torque_safety_max_Nm";
    /* The actuator's own cap (0x208) must not be below ours, or a command the
     * limits allow is clamped there and reported as error 9. */
    if ((double)c->torque_safety_max_Nm[j] < c->limits.tau_max_Nm[j] * (1.0 - 1e-6))
      return "torque_safety_max_Nm (below limits.tau_max_Nm)";
    if (!jcu_is_finite(c->start_pose_robot_deg[j])) return "start_pose_robot_deg";
    if (!jcu_is_finite(c->gains.kp_1_s2[j]) || c->gains.kp_1_s2[j] < 0.0) return "gains.kp";
    if (!jcu_is_finite(c->gains.kd_1_s[j]) || c->gains.kd_1_s[j] < 0.0) return "gains.kd";
  }
  if (!jcu_is_finite_f(c->torque_safety_factor) || c->torque_safety_factor <= 0.0f) return "torque_safety_factor";
  if (!jcu_is_finite_f(c->torque_inactivity_ms) || c->torque_inactivity_ms < 0.0f ||
      c->torque_inactivity_ms > 60000.0f)
    return "torque_inactivity_ms";
  if (!jcu_is_finite_f(c->torque_params1_velocity_limit_filter) ||
      !jcu_is_finite_f(c->torque_params1_feedforward_filter) || !jcu_is_finite_f(c->torque_params1_error_resend_ms))
    return "torque_params1";
  if (c->startup_profile != JC_STARTUP_ABR2019 && c->startup_profile != JC_STARTUP_VALIDATE) return "startup_profile";
  {
    const float f[] = {c->torque_ff_velocity_under_gain, c->torque_ff_current_voltage_conversion,
                       c->torque_ff_static_friction, c->torque_ff_max_static_friction};
    for (unsigned i = 0; i < 4u; ++i)
      if (!jcu_is_finite_f(f[i])) return "torque_ff (0x213)";
    const float p2[] = {c->torque_params2_switch_threshold, c->torque_params2_position_limit_distance,
                        c->torque_params2_error_deadband, c->torque_params2_torque_brake};
    for (unsigned i = 0; i < 4u; ++i)
      if (!jcu_is_finite_f(p2[i])) return "torque_params2 (0x215)";
    if (!jcu_is_finite_f(c->torque_limits_control_gain_max) || !jcu_is_finite_f(c->torque_limits_error_rate))
      return "torque_limits (0x212)";
  }
  if (c->test_torque != JC_TEST_TORQUE_HOLD && c->test_torque != JC_TEST_TORQUE_ZERO) return "test_torque";
  if (c->test_word1 != JC_TEST_WORD1_OFF && c->test_word1 != JC_TEST_WORD1_INT) return "test_word1";
  if (c->switch_rounds < 1u || c->switch_rounds > 1000u) return "switch_rounds";
  if (c->switch_attempts < 1u || c->switch_attempts > 100u) return "switch_attempts";
  if (c->ack_echo_word < -1 || c->ack_echo_word > 3) return "ack_echo_word";
  {
    /* Start-up feeds a joint that may be in torque mode every step (at most
     * reply_timeout_ns per exchange); the stop's 0x203(0) exchange still waits its whole
     * timeout before the next command, so that plus a period must stay below the
     * actuator's inactivity watchdog (0x214 when sent, else the documented 200 ms). */
    const double watchdog_ns = c->torque_inactivity_ms > 0.0f ? (double)c->torque_inactivity_ms * 1e6 : 200e6;
    if ((double)(c->startup_timeout_ns + c->period_ns) >= watchdog_ns)
      return "startup_timeout_ns (not below the torque inactivity watchdog)";
  }
  if (!jcu_is_finite(c->start_pose_tol_deg) || c->start_pose_tol_deg <= 0.0) return "start_pose_tol_deg";
  if (!jcu_is_finite(c->gravity_check_tol_Nm) || c->gravity_check_tol_Nm < 0.0) return "gravity_check_tol_Nm";
  if (c->max_consecutive_misses < 1u) return "max_consecutive_misses";
  if (c->stale_repeat_limit > 1000u) return "stale_repeat_limit";
  if (c->mode_status_word_0x17 < -1 || c->mode_status_word_0x17 > 3 || c->mode_status_torque_bit > 31u ||
      (c->mode_status_word_0x17 >= 0 && c->replies_per_cmd != 3u))
    return "mode_status_word_0x17";
  /* The bare 0x200 plan never asks for 0x17. */
  if (c->mode_status_word_0x17 >= 0 && c->plan_command == RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND &&
      !c->plan_round_robin)
    return "mode_status_word_0x17 (no 0x17 in the 0x200 plan: plan_command 0x14 or plan_round_robin)";
  if (c->stop_ramp_ns < 0 || c->stop_ramp_ns > 60000000000) return "stop_ramp_ns";
  if (c->stop_brake_ns < 0 || c->stop_brake_ns > 60000000000) return "stop_brake_ns";
  if (!jcu_is_finite(c->stop_rest_rad_s) || c->stop_rest_rad_s <= 0.0) return "stop_rest_rad_s";
  if (!jcu_is_finite(c->stop_brake_decel_rad_s2) || c->stop_brake_decel_rad_s2 <= 0.0)
    return "stop_brake_decel_rad_s2";
  if (c->entry_blend_ns < 0 || c->entry_blend_ns > 60000000000) return "entry_blend_ns";
  for (unsigned j = 0; j < JC_NJ; ++j)
    if (!jcu_is_finite(c->gravity_meas_max_dev_Nm[j]) || c->gravity_meas_max_dev_Nm[j] <= 0.0)
      return "gravity_meas_max_dev_Nm";
  if (c->stop_switch_attempts < 1u || c->stop_switch_attempts > 100u) return "stop_switch_attempts";
  if (c->vel_source != JC_VEL_ACTUATOR && c->vel_source != JC_VEL_FINITE_DIFF) return "vel_source";
  if (!jcu_is_finite(c->fd_hold_eps_rad) || c->fd_hold_eps_rad < 0.0) return "fd_hold_eps_rad";
  {
    const jc_trust_cfg *t = &c->trust;
    const double pos[] = {t->pos_tol_deg,    t->vel_tol_deg_s,  t->accel_max_deg_s2,      t->window_tol_deg,
                          t->torque_tol_Nm, t->torque_rate_Nm_s};
    for (unsigned i = 0; i < sizeof(pos) / sizeof(pos[0]); ++i)
      if (!jcu_is_finite(pos[i]) || pos[i] <= 0.0) return "trust (a tolerance, bound or rate not > 0)";
    const double nonneg[] = {t->vel_lag_s, t->timing_slack_s, t->window_rel, t->torque_tol_peak_frac};
    for (unsigned i = 0; i < sizeof(nonneg) / sizeof(nonneg[0]); ++i)
      if (!jcu_is_finite(nonneg[i]) || nonneg[i] < 0.0) return "trust (a lag, slack or fraction < 0)";
    if (t->window_cycles < 1u || t->torque_cycles < 1u) return "trust.window_cycles / torque_cycles";
    if (!jcu_is_finite(t->frozen_ref_move_deg) || t->frozen_ref_move_deg < 0.0) return "trust.frozen_ref_move_deg";
    /* Re-trust must be possible before the joint is rejected. */
    if (t->retrust_samples < 1u || t->reject_cycles <= t->retrust_samples)
      return "trust.retrust_samples (>= 1 and below trust.reject_cycles)";
  }
  if (!name_ok(c->controller) || jc_controller_find(c->controller) == NULL) return "controller";
  if (!name_ok(c->trajectory) ||
      (jc_trajectory_find(c->trajectory) == NULL && strncmp(c->trajectory, "teleop", JC_NAME_LEN) != 0))
    return "trajectory";
  if (strncmp(c->trajectory, "teleop", JC_NAME_LEN) == 0 && jc_tp_cfg_check(&c->teleop) != JC_CTRL_OK)
    return "teleop";
  /* The hold controller ignores the reference: pairing it with a moving
   * trajectory would make the tracking check fire on purpose. */
  if (strncmp(c->controller, "hold", JC_NAME_LEN) == 0 && strncmp(c->trajectory, "hold", JC_NAME_LEN) != 0)
    return "trajectory (controller hold needs trajectory hold)";
  return NULL;
}

static void set_error(jc_runtime *rt, const char *what) {
  size_t i = 0;
  for (; i + 1u < sizeof(rt->config_error) && what[i] != '\0'; ++i) rt->config_error[i] = what[i];
  rt->config_error[i] = '\0';
}

jc_rt_status jc_runtime_init(jc_runtime *rt, const jc_config *cfg, const jc_bus *bus,
                             const jc_clock *clock) {
  if (rt == NULL || cfg == NULL || bus == NULL || clock == NULL) return JC_RT_ERR_NULL;
  memset(rt, 0, sizeof(*rt));
  const char *bad = check_config(cfg);
  if (bad != NULL) {
    set_error(rt, bad);
    return JC_RT_ERR_CONFIG;
  }
  rt->cfg = *cfg;
  if (jc_model_init(&rt->model, cfg->model_scalar, &cfg->payload) != JCM_OK) {
    set_error(rt, "payload");
    return JC_RT_ERR_CONFIG;
  }
  rt->payload_est_kg = cfg->payload.mass_kg;
  /* The joint map reads Table 3.4 off the model's conversion: in double whatever the
   * scalar, so the actuator boundary (degrees <-> DH rad) is the same in every build. */
  jc_model_data_reset(&rt->mdata, JC_MODEL_SCALAR_DOUBLE);
  if (jc_joint_map_init(&rt->jmap, &cfg->joint_map, &rt->mdata) != JC_ACT_OK) {
    set_error(rt, "joint_map");
    return JC_RT_ERR_CONFIG;
  }
  jc_model_data_reset(&rt->mdata, cfg->model_scalar);
  if (jc_bm_init(&rt->bm, bus, clock, cfg->framing, &cfg->codec, cfg->min_reply_latency_ns) != JC_ACT_OK) {
    set_error(rt, "bus");
    return JC_RT_ERR_CONFIG;
  }
  jc_bm_set_stale_repeats(&rt->bm, cfg->stale_repeat_limit);
  /* The runtime's own time base (the bus master keeps its copy for its windows). */
  rt->clock = *clock;
  if (jc_controller_init(&rt->ctl.ctrl, cfg->controller, &cfg->gains) != JC_CTRL_OK) {
    set_error(rt, "controller");
    return JC_RT_ERR_CONFIG;
  }
  if (jc_controller_init(&rt->stop.ctrl, "hold", &cfg->gains) != JC_CTRL_OK) {
    set_error(rt, "gains (stop brake)");
    return JC_RT_ERR_CONFIG;
  }
  if (cfg->fingers && cfg->finger_lost_misses == 0u) {
    set_error(rt, "finger_lost_misses");
    return JC_RT_ERR_CONFIG;
  }
  const char *bad_ref = init_reference(rt);
  if (bad_ref != NULL) {
    set_error(rt, bad_ref);
    return JC_RT_ERR_CONFIG;
  }
  jc_supervisor_init(&rt->sv);
  jc_recorder_init(&rt->record.recorder);
  rt->seq.phase = JC_PHASE_IDLE;
  return JC_RT_OK;
}

jc_state jc_runtime_state(const jc_runtime *rt) { return rt->sv.state; }
jc_reason jc_runtime_fault(const jc_runtime *rt) { return rt->sv.fault; }
uint8_t jc_runtime_fault_joint(const jc_runtime *rt) { return rt->sv.fault_joint; }
jc_phase jc_runtime_phase(const jc_runtime *rt) { return rt->seq.phase; }
uint16_t jc_runtime_fault_command(const jc_runtime *rt) { return rt->seq.fault_cmd; }
const jc_supervisor *jc_runtime_supervisor(const jc_runtime *rt) { return &rt->sv; }
const jc_recorder *jc_runtime_recorder(const jc_runtime *rt) { return &rt->record.recorder; }
const jc_act_counters *jc_runtime_counters(const jc_runtime *rt, unsigned joint) {
  return jc_bm_counters(&rt->bm, joint);
}
const jc_bus_master *jc_runtime_bus(const jc_runtime *rt) { return &rt->bm; }
const jc_cycle_record *jc_runtime_last_record(const jc_runtime *rt) { return &rt->record.last; }

jc_rt_status jc_runtime_rearm(jc_runtime *rt) {
  if (rt == NULL) return JC_RT_ERR_NULL;
  if (rt->seq.phase != JC_PHASE_RELEASED || rt->sv.state != JC_STATE_SAFE || rt->sv.fault != JC_REASON_NONE ||
      rt->mon.guard != NULL) {
    return JC_RT_ERR_STATE;
  }
  /* Everything a start-up builds on is measured again by it (discovery, pose, torque
   * entry), so the estimate starts empty as after init; what the run has seen so far
   * (cycles, recorder, transitions, bus counters) stays. */
  const uint64_t cycle = rt->seq.cycle;
  memset(&rt->seq, 0, sizeof rt->seq);
  rt->seq.cycle = cycle;
  rt->seq.phase = JC_PHASE_IDLE;
  memset(&rt->est, 0, sizeof rt->est);
  memset(&rt->ctl, 0, sizeof rt->ctl);
  memset(&rt->stop, 0, sizeof rt->stop);
  memset(&rt->fing, 0, sizeof rt->fing);
  /* The configuration passed these at init; they cannot fail now, but a failure must
   * not leave a runtime that would start. */
  if (jc_model_init(&rt->model, rt->cfg.model_scalar, &rt->cfg.payload) != JCM_OK ||
      jc_controller_init(&rt->ctl.ctrl, rt->cfg.controller, &rt->cfg.gains) != JC_CTRL_OK ||
      jc_controller_init(&rt->stop.ctrl, "hold", &rt->cfg.gains) != JC_CTRL_OK || init_reference(rt) != NULL) {
    rt->seq.phase = JC_PHASE_RELEASED;
    return JC_RT_ERR_CONFIG;
  }
  rt->payload_est_kg = rt->cfg.payload.mass_kg;
  jc_model_data_reset(&rt->mdata, rt->cfg.model_scalar);
  jc_rt_goto(rt, JC_STATE_INIT, JC_REASON_OP_REARMED, RT_NO_JOINT);
  return JC_RT_OK;
}

void jc_runtime_set_teleop_input(jc_runtime *rt, const jc_tp_input *in) {
  if (rt == NULL) return;
  rt->ctl.tp_in_valid = in != NULL;
  if (in != NULL) rt->ctl.tp_in = *in;
}

void jc_runtime_set_operator(jc_runtime *rt, uint8_t op_state, uint8_t op_flags, uint16_t op_reason) {
  if (rt == NULL) return;
  rt->record.op_state = op_state;
  rt->record.op_flags = op_flags;
  rt->record.op_reason = op_reason;
}
