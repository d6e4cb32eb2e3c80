#define _GNU_SOURCE
#include "fw_options.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jaco/core_math.h"

#define RAD2DEG JC_RAD2DEG /* options in degrees, the core in rad */

static const char *const k_framing[] = {"raw", "framed", NULL};
static const char *const k_clock[] = {"realtime", "lockstep", NULL};
static const char *const k_vel[] = {"actuator", "finite_diff", NULL};
static const char *const k_joint_sections[JC_NJ] = {"joint1", "joint2", "joint3",
                                                    "joint4", "joint5", "joint6"};

void fw_options_default(fw_options *o)
{
  jc_config c;
  jc_config_default(&c);
  memset(o, 0, sizeof *o);
  snprintf(o->device, sizeof o->device, "/dev/ttyUSB0");
  o->baud = 3000000u;
  o->framing = (int)c.framing;
  o->reply_timeout_ms = 0.0;
  o->min_reply_latency_us = (double)c.min_reply_latency_ns / 1e3;
  o->startup_timeout_ms = (double)c.startup_timeout_ns / 1e6;
  o->replies = c.replies_per_cmd;
  o->mode_status_word_0x17 = c.mode_status_word_0x17;
  o->mode_status_torque_bit = c.mode_status_torque_bit;
  o->reply_flag_word = c.codec.reply_flag_word == RS_REPLY_FLAG_NONE ? -1 : (int)c.codec.reply_flag_word;
  o->torque_kp = c.torque_kp;
  o->control_mode = c.control_mode;
  o->damping = c.damping;
  snprintf(o->controller, sizeof o->controller, "%s", c.controller);
  snprintf(o->trajectory, sizeof o->trajectory, "%s", c.trajectory);
  o->sinusoid_period_s = c.traj.period_s;
  o->sinusoid_phase_deg = c.traj.phase_rad * RAD2DEG;
  o->velocity_source = (int)c.vel_source;
  o->payload_kg = c.payload.mass_kg;
  o->friction_ff = c.gains.friction_ff;
  o->fric_eps_deg_s = c.gains.fric_eps_rad_s * RAD2DEG;
  o->quaternion_error = c.gains.orient_quat;
  o->soft_deadband = c.gains.orient_aa_soft;
  o->coriolis = c.gains.coriolis;
  o->speed_limiter = false;
  for (int i = 0; i < 3; i++) {
    o->task_kp_pos_N_m[i] = c.gains.jt_kp_pos_N_m[i];
    o->task_ki_pos_N_ms[i] = c.gains.jt_ki_pos_N_ms[i];
    o->task_kd_pos_Ns_m[i] = c.gains.jt_kd_pos_Ns_m[i];
    o->task_kp_ori_Nm_rad[i] = c.gains.jt_kp_ori_Nm_rad[i];
    o->task_ki_ori_Nm_rads[i] = c.gains.jt_ki_ori_Nm_rads[i];
    o->task_kd_ori_Nms_rad[i] = c.gains.jt_kd_ori_Nms_rad[i];
    o->pr_kp_pos_1_s[i] = c.gains.pr_kp_pos_1_s[i];
    o->pr_ki_pos_1_s2[i] = c.gains.pr_ki_pos_1_s2[i];
    o->pr_kd_pos[i] = c.gains.pr_kd_pos[i];
    o->pr_kp_ori_1_s[i] = c.gains.pr_kp_ori_1_s[i];
    o->pr_ki_ori_1_s2[i] = c.gains.pr_ki_ori_1_s2[i];
    o->pr_kd_ori[i] = c.gains.pr_kd_ori[i];
  }
  o->task_f_max_N = c.gains.jt_f_max_N;
  o->task_mu_max_Nm = c.gains.jt_mu_max_Nm;
  o->task_i_pos_max_m_s = c.gains.task_i_pos_max_m_s;
  o->task_i_ori_max_rad_s = c.gains.task_i_ori_max_rad_s;
  o->design_bandwidth_rad_s = 0.0;
  o->design_zeta = 1.0;
  o->design_outer_bandwidth_rad_s = 0.0;
  o->clock = FW_CLOCK_REALTIME;
  o->duration_s = 0.0;
  o->period_ms = (double)c.period_ns / 1e6;
  o->max_consecutive_misses = (int)c.max_consecutive_misses;
  o->stop_ramp_ms = (double)c.stop_ramp_ns / 1e6;
  o->stop_switch_attempts = (int)c.stop_switch_attempts;
  o->stop_brake_ms = (double)c.stop_brake_ns / 1e6;
  o->stop_rest_deg_s = c.stop_rest_rad_s * RAD2DEG;
  o->track_pos_err_max_mm = c.limits.track_pos_err_max_m * 1e3;
  o->track_rot_err_max_deg = c.limits.track_rot_err_max_rad * RAD2DEG;
  o->gravity_from_measured = c.gravity_from_measured;
  o->estimate_payload = c.estimate_payload;
  o->entry_blend_ms = (double)c.entry_blend_ns / 1e6;
  o->gravity_cycles = (int)c.gravity_cycles;
  o->gravity_max_misses = (int)c.gravity_max_misses;
  o->check_start_pose = c.check_start_pose;
  o->start_pose_tol_deg = c.start_pose_tol_deg;
  o->gravity_check_tol_Nm = c.gravity_check_tol_Nm;
  o->torque_safety_factor = (double)c.torque_safety_factor;
  o->torque_inactivity_ms = (double)c.torque_inactivity_ms;
  double period_s = (double)c.period_ns / 1e9;
  for (int j = 0; j < JC_NJ; j++) {
    o->sign[j] = c.joint_map.sign[j];
    o->offset_deg[j] = c.joint_map.zero_offset_deg[j];
    o->torque_sign[j] = c.joint_map.torque_meas_sign[j];
    o->kp_1_s2[j] = c.gains.kp_1_s2[j];
    o->kd_1_s[j] = c.gains.kd_1_s[j];
    o->amplitude_deg[j] = c.traj.amplitude_rad[j] * RAD2DEG;
    o->tau_max_Nm[j] = c.limits.tau_max_Nm[j];
    o->tau_rate_Nm_s[j] = c.limits.tau_rate_Nm_per_cycle[j] / period_s;
    o->qd_max_deg_s[j] = c.limits.qd_max_rad_s[j] * RAD2DEG;
    /* The actuators' own software range after start-up, +-27.7 turns (Appendix E/F). */
    o->q_min_deg[j] = -JC_ARM_TURN_LIMIT_DEG;
    o->q_max_deg[j] = JC_ARM_TURN_LIMIT_DEG;
    o->track_err_max_deg[j] = c.limits.track_err_max_rad[j] * RAD2DEG;
    o->start_pose_deg[j] = c.start_pose_robot_deg[j];
    o->fric_coulomb_Nm[j] = c.gains.fric_coulomb_Nm[j];
    o->fric_viscous_Nms_rad[j] = c.gains.fric_viscous_Nms_rad[j];
    o->gravity_meas_max_dev_Nm[j] = c.gravity_meas_max_dev_Nm[j];
    o->armature_kgm2[j] = c.gains.armature_kgm2[j];
    o->qd_soft_deg_s[j] = c.gains.jt_qd_soft_rad_s[j] * RAD2DEG;
    o->kd_soft_Nms_rad[j] = c.gains.jt_kd_soft_Nms_rad[j];
    o->speed_limiter = o->speed_limiter || c.gains.jt_kd_soft_Nms_rad[j] > 0.0;
    o->posture_kv_1_s[j] = c.gains.pr_kv_1_s[j];
    o->posture_qd_max_deg_s[j] = c.gains.pr_qd_max_rad_s[j] * RAD2DEG;
  }
  snprintf(o->lcm_url, sizeof o->lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  o->rt_priority = 80;
  o->rt_cpu = -1;
  o->rt_lock_memory = true;
  o->allow_non_rt = false;
}

/* ------------------------------------------------------------------ table */

#define FW_MAX_KEYS 320

typedef struct {
  port_cfg_key_t keys[FW_MAX_KEYS];
  size_t n;
} key_table;

static void add(key_table *t, const char *sec, const char *key, const char *alias,
                port_cfg_type_t type, double min, double max, void *dst, size_t cap,
                const char *const *names, const char *help)
{
  if (t->n < FW_MAX_KEYS) {
    port_cfg_key_t k = {sec, key, alias, type, min, max, dst, cap, names, help};
    t->keys[t->n++] = k;
  }
}

#define D(sec, key, alias, lo, hi, field, help) \
  add(t, sec, key, alias, PORT_CFG_DOUBLE, lo, hi, &o->field, 0, NULL, help)
#define I(sec, key, alias, lo, hi, field, help) \
  add(t, sec, key, alias, PORT_CFG_INT, lo, hi, &o->field, 0, NULL, help)
#define B(sec, key, alias, field, help) \
  add(t, sec, key, alias, PORT_CFG_BOOL, 0, 0, &o->field, 0, NULL, help)
#define S(sec, key, alias, field, help) \
  add(t, sec, key, alias, PORT_CFG_STRING, 1, 0, o->field, sizeof o->field, NULL, help)
#define E(sec, key, alias, names, field, help) \
  add(t, sec, key, alias, PORT_CFG_ENUM, 0, 0, &o->field, 0, names, help)

static void build_table(key_table *t, fw_options *o)
{
  t->n = 0;
  S("link", "device", "device", device, "serial device of the RS-485 adapter (or hostsim's pty link)");
  add(t, "link", "baud", "baud", PORT_CFG_UINT32, 1200, 12000000, &o->baud, 0, NULL,
      "bus rate, bit/s (any integer: termios2/BOTHER)");
  E("link", "framing", "framing", k_framing, framing, "bytes on the wire: bare 20-byte messages or A5 5A framed with CRC");
  D("link", "reply_timeout_ms", NULL, 0, 10000, reply_timeout_ms,
    "write -> reply deadline in a cycle, ms (0: 1.8 realtime, 100 lockstep)");
  D("link", "min_reply_latency_us", NULL, 0, 100000, min_reply_latency_us,
    "replies faster than this after the write are stale, us (0: off)");
  D("link", "startup_timeout_ms", NULL, 1, 60000, startup_timeout_ms, "per start-up/stop exchange, ms");

  I("plan", "replies", NULL, 2, 3, replies, "replies per 0x14: 2 (0x15 0x16) or 3 (+0x17)");
  I("plan", "reply_flag_word", NULL, -1, 3, reply_flag_word,
    "0x14 data word that carries the reply-count flag, -1: none (not public)");
  I("plan", "mode_status_word_0x17", NULL, -1, 3, mode_status_word_0x17,
    "0x17 data word whose bit says torque mode (-1: not used; hostsim: 3; not public for the arm)");
  I("plan", "mode_status_torque_bit", NULL, 0, 31, mode_status_torque_bit, "that bit (hostsim: 0)");
  I("plan", "torque_kp", NULL, 0, 65535, torque_kp, "0x14 word 3 torque Kp field (units not public)");
  I("plan", "control_mode", NULL, 0, 255, control_mode, "0x14 word 3 control mode field");
  I("plan", "damping", NULL, 0, 255, damping, "0x14 word 3 torque damping field");

  S("control", "controller", "controller", controller, "control law by name (ct_joint_pd, hold, ...)");
  S("control", "trajectory", "trajectory", trajectory, "reference by name (hold, sinusoid, ...)");
  D("control", "sinusoid_period_s", NULL, 0.1, 1000, sinusoid_period_s, "T of eq 5.3, s");
  D("control", "sinusoid_phase_deg", NULL, -360, 360, sinusoid_phase_deg,
    "phase of eq 5.3, deg (-90: starts at rest)");
  E("control", "velocity_source", NULL, k_vel, velocity_source,
    "joint velocity from the actuator (0x15) or by finite differences (eq 3.15-3.16)");
  D("control", "payload_kg", NULL, 0, JCM_PAYLOAD_MAX_KG, payload_kg, "payload the model assumes at the flange, kg");
  B("control", "friction_ff", NULL, friction_ff,
    "add joint friction feed-forward tau += Fc qd/sqrt(qd^2+eps^2) + Fv qd (jointN.fric_*)");
  D("control", "fric_eps_deg_s", NULL, 0, 100, fric_eps_deg_s, "smoothing of sign(qd) in the friction feed-forward, deg/s");
  B("control", "quaternion_error", NULL, quaternion_error,
    "task laws: unit-quaternion orientation error instead of angle-axis (eq 4.5-4.7)");
  B("control", "soft_deadband", NULL, soft_deadband,
    "angle-axis dead band without the step: r = (theta - 0.03) nu above 0.03 rad (off: r = theta nu)");
  B("control", "speed_limiter", NULL, speed_limiter,
    "jt_pid/nullspace_*: damp joint speed beyond jointN.qd_soft_deg_s with jointN.kd_soft_Nms_rad");
  B("control", "coriolis", NULL, coriolis, "task laws add C(q,qd) qd");

  /* Task gains per axis: position along base axes, orientation about flange axes. */
  static const char *const k_tkp[3] = {"kp_pos_x_N_m", "kp_pos_y_N_m", "kp_pos_z_N_m"};
  static const char *const k_tki[3] = {"ki_pos_x_N_ms", "ki_pos_y_N_ms", "ki_pos_z_N_ms"};
  static const char *const k_tkd[3] = {"kd_pos_x_Ns_m", "kd_pos_y_Ns_m", "kd_pos_z_Ns_m"};
  static const char *const k_tkpo[3] = {"kp_ori_x_Nm_rad", "kp_ori_y_Nm_rad", "kp_ori_z_Nm_rad"};
  static const char *const k_tkio[3] = {"ki_ori_x_Nm_rads", "ki_ori_y_Nm_rads", "ki_ori_z_Nm_rads"};
  static const char *const k_tkdo[3] = {"kd_ori_x_Nms_rad", "kd_ori_y_Nms_rad", "kd_ori_z_Nms_rad"};
  for (int i = 0; i < 3; i++) {
    D("task", k_tkp[i], NULL, 0, 1e5, task_kp_pos_N_m[i], "jt_pid/nullspace_* position Kp (base axis), N/m (Table 5.2: 400)");
    D("task", k_tki[i], NULL, 0, 1e5, task_ki_pos_N_ms[i], "position Ki, N/(m s) (Table 5.2: 150)");
    D("task", k_tkd[i], NULL, 0, 1e4, task_kd_pos_Ns_m[i], "position Kd, N s/m (Table 5.2: 25)");
  }
  for (int i = 0; i < 3; i++) {
    D("task", k_tkpo[i], NULL, 0, 1e4, task_kp_ori_Nm_rad[i], "orientation Kp (flange axis), Nm/rad (Table 5.2: 20)");
    D("task", k_tkio[i], NULL, 0, 1e4, task_ki_ori_Nm_rads[i], "orientation Ki, Nm/(rad s) (Table 5.2: 8)");
    D("task", k_tkdo[i], NULL, 0, 1e3, task_kd_ori_Nms_rad[i], "orientation Kd, Nm s/rad (Table 5.2: 1.5)");
  }
  D("task", "f_max_N", NULL, 0, 1e4, task_f_max_N, "|force| saturation of the wrench, N (0: none)");
  D("task", "mu_max_Nm", NULL, 0, 1e3, task_mu_max_Nm, "|moment| saturation of the wrench, Nm (0: none)");
  D("task", "i_pos_max_m_s", NULL, 0, 100, task_i_pos_max_m_s,
    "anti-windup: bound of each position error integral component, m s (all task laws)");
  D("task", "i_ori_max_rad_s", NULL, 0, 100, task_i_ori_max_rad_s,
    "anti-windup: bound of each orientation error integral component, rad s (all task laws)");

  static const char *const k_pkp[3] = {"kp_pos_x_1_s", "kp_pos_y_1_s", "kp_pos_z_1_s"};
  static const char *const k_pki[3] = {"ki_pos_x_1_s2", "ki_pos_y_1_s2", "ki_pos_z_1_s2"};
  static const char *const k_pkd[3] = {"kd_pos_x", "kd_pos_y", "kd_pos_z"};
  static const char *const k_pkpo[3] = {"kp_ori_x_1_s", "kp_ori_y_1_s", "kp_ori_z_1_s"};
  static const char *const k_pkio[3] = {"ki_ori_x_1_s2", "ki_ori_y_1_s2", "ki_ori_z_1_s2"};
  static const char *const k_pkdo[3] = {"kd_ori_x", "kd_ori_y", "kd_ori_z"};
  for (int i = 0; i < 3; i++) {
    D("posture", k_pkp[i], NULL, 0, 1e4, pr_kp_pos_1_s[i], "posture_ref position Kp -> velocity reference, 1/s (Table 5.5: 80)");
    D("posture", k_pki[i], NULL, 0, 1e5, pr_ki_pos_1_s2[i], "position Ki, 1/s^2 (Table 5.5: 20)");
    D("posture", k_pkd[i], NULL, 0, 100, pr_kd_pos[i], "position Kd on the velocity error, dimensionless (Table 5.5: 5)");
  }
  for (int i = 0; i < 3; i++) {
    D("posture", k_pkpo[i], NULL, 0, 1e4, pr_kp_ori_1_s[i], "orientation Kp (flange axis), 1/s (Table 5.5: 25)");
    D("posture", k_pkio[i], NULL, 0, 1e5, pr_ki_ori_1_s2[i], "orientation Ki, 1/s^2 (Table 5.5: 10)");
    D("posture", k_pkdo[i], NULL, 0, 100, pr_kd_ori[i], "orientation Kd, dimensionless (Table 5.5: 3.5)");
  }

  D("design", "bandwidth_rad_s", NULL, 0, 250, design_bandwidth_rad_s,
    "if > 0, replace the selected controller's gains by a design at this bandwidth w, rad/s "
    "(ct_joint_pd/hold: Kp = w^2, Kd = 2 zeta w; posture_ref: inner Kv = w); w x period <= 0.5");
  D("design", "zeta", NULL, 0, 10, design_zeta, "damping ratio of the ct_joint_pd/hold design (1: critical)");
  D("design", "outer_bandwidth_rad_s", NULL, 0, 250, design_outer_bandwidth_rad_s,
    "posture_ref outer task loop: Kp = 2 w, Ki = w^2, Kd = 0, rad/s (0: bandwidth / 4; at most bandwidth / 4)");

  E("run", "clock", "clock", k_clock, clock,
    "realtime: 2 ms absolute-deadline cycles; lockstep: back to back, paced by the bus (hostsim)");
  D("run", "duration_s", "duration", 0, 1e6, duration_s, "time in RUNNING before the controlled stop, s (0: until SIGINT)");
  D("run", "period_ms", NULL, 0.5, 100, period_ms, "control period, ms");
  add(t, "run", "fault_dump", "fault-dump", PORT_CFG_STRING, 0, 0, o->fault_dump, sizeof o->fault_dump,
      NULL, "CSV file for the flight recorder (last 256 cycles) on a fault");

  I("limits", "max_consecutive_misses", NULL, 1, 1000, max_consecutive_misses,
    "missing reply sets in a row that stop the arm (one miss reuses the last command)");
  D("limits", "stop_ramp_ms", NULL, 0, 60000, stop_ramp_ms, "controlled stop: torque ramp to g(q), ms");
  I("limits", "stop_switch_attempts", NULL, 1, 100, stop_switch_attempts, "0x203(0) sends per actuator in the stop");
  D("limits", "stop_brake_ms", NULL, 0, 60000, stop_brake_ms,
    "controlled stop: hold law around the stop pose first, at most this long, ms");
  D("limits", "stop_rest_deg_s", NULL, 0.01, 100, stop_rest_deg_s, "... until every |qd| is below this, deg/s");
  D("limits", "track_pos_err_max_mm", NULL, 0.1, 1000, track_pos_err_max_mm,
    "task trajectories check the flange, not jointN.track_err_max_deg: |x_ref - x| above it faults, mm");
  D("limits", "track_rot_err_max_deg", NULL, 0.01, 180, track_rot_err_max_deg,
    "task trajectories: rotation angle of R_ref^T R of the flange above it faults, deg");

  I("startup", "gravity_cycles", NULL, 1, 100000, gravity_cycles, "cycles of 0x14 with g(q) before validation");
  I("startup", "gravity_max_misses", NULL, 0, 100000, gravity_max_misses, "missing reply sets tolerated there");
  B("startup", "check_start_pose", NULL, check_start_pose, "require the start pose within start_pose_tol_deg of jointN.start_pose_deg");
  D("startup", "start_pose_tol_deg", NULL, 0.001, 360, start_pose_tol_deg, "deg");
  D("startup", "gravity_check_tol_Nm", NULL, 0, 30, gravity_check_tol_Nm,
    "|tau_meas - g(q)| bound at start, Nm (0: off)");
  D("startup", "torque_safety_factor", NULL, 0.001, 100, torque_safety_factor, "0x208 word 1 (1 = off)");
  D("startup", "torque_inactivity_ms", NULL, 0, 60000, torque_inactivity_ms,
    "0x214 torque inactivity time, ms (0: do not send 0x214)");
  B("startup", "gravity_from_measured", NULL, gravity_from_measured,
    "gravity phase converges on the measured torque (an unmodelled payload is not refused)");
  B("startup", "estimate_payload", NULL, estimate_payload,
    "fit the payload mass to the entry torques; the model then carries it");
  D("startup", "entry_blend_ms", NULL, 0, 60000, entry_blend_ms,
    "fade the entry torque minus g(q) out over this at the switch to RUNNING, ms");

  for (int j = 0; j < JC_NJ; j++) {
    const char *s = k_joint_sections[j];
    bool big = JC_ARM_IS_BIG(j);
    I(s, "sign", NULL, -1, 1, sign[j], "actuator -> robot angle sign (+1 or -1)");
    D(s, "offset_deg", NULL, -3600, 3600, offset_deg[j], "robot = sign * actuator + offset, deg");
    I(s, "torque_sign", NULL, -1, 1, torque_sign[j], "extra sign of the measured torque only (+1 or -1)");
    D(s, "kp", NULL, 0, 1e6, kp_1_s2[j], "computed-torque Kp, 1/s^2 (Table 5.3)");
    D(s, "kd", NULL, 0, 1e4, kd_1_s[j], "computed-torque Kd, 1/s (Table 5.3)");
    D(s, "amplitude_deg", NULL, -90, 90, amplitude_deg[j], "sinusoid amplitude A (eq 5.3), deg; sign = direction");
    D(s, "tau_max_Nm", NULL, 0.01, big ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM, tau_max_Nm[j],
      "|torque command| bound, Nm (peak 30.5 joints 1-3, 6.8 joints 4-6)");
    D(s, "tau_rate_Nm_s", NULL, 0.01, 1e5, tau_rate_Nm_s[j], "|torque command| rate bound, Nm/s");
    /* The bound sits 0.05 deg/s above the no-load speed: the default, converted to rad/s
     * and back, must pass. */
    D(s, "qd_max_deg_s", NULL, 0.01,
      (big ? JC_ARM_NO_LOAD_SPEED_BIG_DPS : JC_ARM_NO_LOAD_SPEED_SMALL_DPS) + 0.05, qd_max_deg_s[j],
      "|joint velocity| above it faults, deg/s (no-load speed 73.2 / 121.8)");
    D(s, "q_min_deg", NULL, -1e6, 1e6, q_min_deg[j], "soft position limit, robot deg");
    D(s, "q_max_deg", NULL, -1e6, 1e6, q_max_deg[j], "soft position limit, robot deg");
    D(s, "track_err_max_deg", NULL, 0.01, 360, track_err_max_deg[j],
      "|q_ref - q| above it faults (joint trajectories), deg");
    D(s, "start_pose_deg", NULL, -1e5, 1e5, start_pose_deg[j], "expected start pose, robot deg (check_start_pose)");
    D(s, "fric_coulomb_Nm", NULL, 0, 10, fric_coulomb_Nm[j], "Coulomb friction feed-forward Fc, Nm");
    D(s, "fric_viscous_Nms_rad", NULL, 0, 100, fric_viscous_Nms_rad[j], "viscous friction feed-forward Fv, Nm s/rad");
    D(s, "gravity_meas_max_dev_Nm", NULL, 0, big ? JC_ARM_PEAK_TORQUE_BIG_NM : JC_ARM_PEAK_TORQUE_SMALL_NM,
      gravity_meas_max_dev_Nm[j], "start-up: |measured - g(q)| above it is GRAVITY_MISMATCH, Nm");
    D(s, "armature_kgm2", NULL, 0, 10, armature_kgm2[j],
      "reflected rotor inertia added to M(q) (ct_joint_pd, hold, nullspace_dyn, posture_ref), kg m^2");
    D(s, "qd_soft_deg_s", NULL, 0, 1000, qd_soft_deg_s[j], "speed limiter: damping acts beyond this |qd|, deg/s");
    D(s, "kd_soft_Nms_rad", NULL, 0, 100, kd_soft_Nms_rad[j], "speed limiter damping, Nm s/rad");
    D(s, "posture_kv_1_s", NULL, 0, 1e4, posture_kv_1_s[j], "posture_ref inner joint-velocity loop Kv, 1/s (Table 5.4)");
    D(s, "posture_qd_max_deg_s", NULL, 0.01, 1000, posture_qd_max_deg_s[j],
      "posture_ref clamp of the joint-velocity reference, deg/s");
  }

  add(t, "lcm", "url", "lcm-url", PORT_CFG_STRING, 1, 0, o->lcm_url, sizeof o->lcm_url, NULL,
      "LCM provider for telemetry (udpm://..., file:///log?mode=w, memq://, none)");

  I("rt", "priority", NULL, 0, 99, rt_priority, "SCHED_FIFO priority of the cycle (0: do not ask)");
  I("rt", "cpu", NULL, -1, 1023, rt_cpu, "CPU to pin the cycle to (-1: any; use an isolcpus CPU)");
  B("rt", "lock_memory", NULL, rt_lock_memory, "mlockall and pre-fault the stack");
  B("rt", "allow_non_rt", "allow-non-rt", allow_non_rt,
    "run torque control even when real-time set-up failed (never on a real arm)");
}

/* ------------------------------------------------------------------ parse */

static key_table g_table;   /* the table points into the options being parsed */

static void set_err(char *err, size_t cap, const char *msg)
{
  if (err && cap) {
    snprintf(err, cap, "%s", msg);
  }
}

enum { OPT_CONFIG = 1000, OPT_HELP, OPT_PRINT_CONFIG, OPT_KEY_BASE = 2000 };

int fw_options_parse(fw_options *o, int argc, char **argv, char *err, size_t err_cap)
{
  build_table(&g_table, o);
  port_cfg_t cfg;
  if (port_cfg_init(&cfg, g_table.keys, g_table.n) != PORT_OK) {
    set_err(err, err_cap, "internal: option table too large");
    return FW_EXIT_USAGE;
  }
  /* Long options: every key as --section-key, plus its alias. Names live in
   * a static pool (the program parses once, before start-up). */
  static struct option longopts[2 * FW_MAX_KEYS + 4];
  static char names[FW_MAX_KEYS][64];
  size_t n = 0;
  longopts[n++] = (struct option){"config", required_argument, NULL, OPT_CONFIG};
  longopts[n++] = (struct option){"help", no_argument, NULL, OPT_HELP};
  longopts[n++] = (struct option){"print-config", no_argument, NULL, OPT_PRINT_CONFIG};
  for (size_t i = 0; i < g_table.n; i++) {
    const port_cfg_key_t *k = &g_table.keys[i];
    int has = k->type == PORT_CFG_BOOL ? optional_argument : required_argument;
    port_cfg_option_name(k, names[i], sizeof names[i]);
    longopts[n++] = (struct option){names[i], has, NULL, OPT_KEY_BASE + (int)i};
    if (k->alias) {
      longopts[n++] = (struct option){k->alias, has, NULL, OPT_KEY_BASE + (int)i};
    }
  }
  longopts[n] = (struct option){NULL, 0, NULL, 0};

  char msg[768];
  /* Pass 1: --config and --help only (the file is applied before the options). */
  for (int pass = 1; pass <= 2; pass++) {
    optind = 0;  /* glibc: full re-initialisation */
    opterr = 0;
    int idx = -1;
    int c;
    /* "+": no permutation, so the option token is always argv[at]. */
    for (;;) {
      int at = optind == 0 ? 1 : optind;
      c = getopt_long(argc, argv, "+:", longopts, &idx);
      if (c == -1) {
        break;
      }
      const char *typed = at < argc ? argv[at] : "";
      if (c == '?' || c == ':') {
        snprintf(msg, sizeof msg, c == ':' ? "option %s needs a value" : "unknown option %s", typed);
        set_err(err, err_cap, msg);
        return FW_EXIT_USAGE;
      }
      /* No abbreviations: --dur must not silently mean --duration. */
      if (idx >= 0 && strncmp(typed, "--", 2) == 0) {
        size_t len = strcspn(typed + 2, "=");
        if (len != strlen(longopts[idx].name)) {
          snprintf(msg, sizeof msg, "option %s: write it in full (--%s)", typed, longopts[idx].name);
          set_err(err, err_cap, msg);
          return FW_EXIT_USAGE;
        }
      }
      idx = -1;
      if (pass == 1) {
        if (c == OPT_CONFIG) {
          snprintf(o->config_path, sizeof o->config_path, "%s", optarg);
        } else if (c == OPT_HELP) {
          o->help = true;
        } else if (c == OPT_PRINT_CONFIG) {
          o->print_config = true;
        }
        continue;
      }
      if (c >= OPT_KEY_BASE) {
        const port_cfg_key_t *k = &g_table.keys[c - OPT_KEY_BASE];
        const char *value = optarg ? optarg : "true";
        char origin[96];
        snprintf(origin, sizeof origin, "option --%.*s", (int)strcspn(typed + 2, "="), typed + 2);
        if (port_cfg_set(&cfg, k->section, k->key, value, origin) != PORT_OK) {
          set_err(err, err_cap, cfg.err);
          return FW_EXIT_USAGE;
        }
      }
    }
    if (optind < argc) {
      snprintf(msg, sizeof msg, "unexpected argument '%s' (options are --name VALUE)", argv[optind]);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
    if (pass == 1) {
      if (o->help) {
        return 0;
      }
      if (o->config_path[0] && port_cfg_load_ini(&cfg, o->config_path) != PORT_OK) {
        set_err(err, err_cap, cfg.err);
        return FW_EXIT_USAGE;
      }
    }
  }
  return 0;
}

/* [design]: replaces the selected controller's gains (only when bandwidth_rad_s
 * is given, > 0). The wrench laws' design needs the task inertia at a pose
 * (jc_gain_design_task), which is not known before start-up: refused for them. */
static int design_gains(const fw_options *o, jc_config *c, char *err, size_t err_cap)
{
  char msg[256];
  const double w = o->design_bandwidth_rad_s;
  const double dt = o->period_ms / 1e3;
  if (!(w > 0.0)) {
    return 0;
  }
  if (w * dt > JC_GAIN_MAX_W_DT) {
    snprintf(msg, sizeof msg, "design.bandwidth_rad_s (--design-bandwidth-rad-s): %g rad/s x period %g s is above %g",
             w, dt, JC_GAIN_MAX_W_DT);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  jc_ctrl_status st;
  if (strcmp(c->controller, "ct_joint_pd") == 0 || strcmp(c->controller, "hold") == 0) {
    double wj[JC_NJ];
    for (int j = 0; j < JC_NJ; j++) {
      wj[j] = w;
    }
    st = jc_gain_design_joint(wj, o->design_zeta, dt, &c->gains);
  } else if (strcmp(c->controller, "posture_ref") == 0) {
    double wo = o->design_outer_bandwidth_rad_s > 0.0 ? o->design_outer_bandwidth_rad_s : w / 4.0;
    st = jc_gain_design_posture(w, wo, dt, &c->gains);
    if (st != JC_CTRL_OK) {
      snprintf(msg, sizeof msg,
               "design.outer_bandwidth_rad_s (--design-outer-bandwidth-rad-s): %g rad/s must be at most "
               "design.bandwidth_rad_s / 4 = %g", wo, w / 4.0);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  } else {
    snprintf(msg, sizeof msg,
             "design.bandwidth_rad_s (--design-bandwidth-rad-s): no design for controller %s "
             "(its task inertia depends on the pose); set its [task] gains", c->controller);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  if (st != JC_CTRL_OK) {
    snprintf(msg, sizeof msg, "design.bandwidth_rad_s / design.zeta: design refused (%s)", jc_ctrl_status_name(st));
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  return 0;
}

int fw_options_to_core(const fw_options *o, jc_config *c, char *err, size_t err_cap)
{
  char msg[256];
  jc_config_default(c);
  if (jc_controller_find(o->controller) == NULL) {
    size_t len = (size_t)snprintf(msg, sizeof msg, "control.controller (--controller): '%s' is not one of", o->controller);
    for (size_t i = 0; i < jc_controller_count() && len < sizeof msg; i++) {
      len += (size_t)snprintf(msg + len, sizeof msg - len, " %s", jc_controller_at(i)->name);
    }
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  if (jc_trajectory_find(o->trajectory) == NULL) {
    size_t len = (size_t)snprintf(msg, sizeof msg, "control.trajectory (--trajectory): '%s' is not one of", o->trajectory);
    for (size_t i = 0; i < jc_trajectory_count() && len < sizeof msg; i++) {
      len += (size_t)snprintf(msg + len, sizeof msg - len, " %s", jc_trajectory_at(i)->name);
    }
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  for (int j = 0; j < JC_NJ; j++) {
    if (o->sign[j] == 0 || o->torque_sign[j] == 0) {
      snprintf(msg, sizeof msg, "[joint%d] %s must be +1 or -1", j + 1, o->sign[j] == 0 ? "sign" : "torque_sign");
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
    if (!(o->q_min_deg[j] < o->q_max_deg[j])) {
      snprintf(msg, sizeof msg, "[joint%d] q_min_deg (%g) must be below q_max_deg (%g)", j + 1,
               o->q_min_deg[j], o->q_max_deg[j]);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  }
  c->framing = (rs_framing_t)o->framing;
  c->codec.reply_flag_word = o->reply_flag_word < 0 ? (uint8_t)RS_REPLY_FLAG_NONE : (uint8_t)o->reply_flag_word;
  c->replies_per_cmd = (uint8_t)o->replies;
  c->mode_status_word_0x17 = (int8_t)o->mode_status_word_0x17;
  c->mode_status_torque_bit = (uint8_t)o->mode_status_torque_bit;
  c->torque_kp = (uint16_t)o->torque_kp;
  c->control_mode = (uint8_t)o->control_mode;
  c->damping = (uint8_t)o->damping;
  c->period_ns = (int64_t)llround(o->period_ms * 1e6);
  double rt_ms = o->reply_timeout_ms > 0.0 ? o->reply_timeout_ms
                 : (o->clock == FW_CLOCK_LOCKSTEP ? 100.0 : 0.9 * o->period_ms);
  c->reply_timeout_ns = (int64_t)llround(rt_ms * 1e6);
  c->min_reply_latency_ns = (int64_t)llround(o->min_reply_latency_us * 1e3);
  c->startup_timeout_ns = (int64_t)llround(o->startup_timeout_ms * 1e6);
  if (o->clock == FW_CLOCK_LOCKSTEP && c->startup_timeout_ns < c->reply_timeout_ns) {
    c->startup_timeout_ns = c->reply_timeout_ns;
  }
  c->gravity_cycles = (uint32_t)o->gravity_cycles;
  c->gravity_max_misses = (uint32_t)o->gravity_max_misses;
  c->torque_safety_factor = (float)o->torque_safety_factor;
  c->torque_inactivity_ms = (float)o->torque_inactivity_ms;
  c->check_start_pose = o->check_start_pose;
  c->start_pose_tol_deg = o->start_pose_tol_deg;
  c->gravity_check_tol_Nm = o->gravity_check_tol_Nm;
  c->max_consecutive_misses = (uint32_t)o->max_consecutive_misses;
  c->stop_ramp_ns = (int64_t)llround(o->stop_ramp_ms * 1e6);
  c->stop_switch_attempts = (uint32_t)o->stop_switch_attempts;
  c->stop_brake_ns = (int64_t)llround(o->stop_brake_ms * 1e6);
  c->stop_rest_rad_s = o->stop_rest_deg_s / RAD2DEG;
  c->limits.track_pos_err_max_m = o->track_pos_err_max_mm / 1e3;
  c->limits.track_rot_err_max_rad = o->track_rot_err_max_deg / RAD2DEG;
  c->gravity_from_measured = o->gravity_from_measured;
  c->estimate_payload = o->estimate_payload;
  c->entry_blend_ns = (int64_t)llround(o->entry_blend_ms * 1e6);
  c->vel_source = (jc_vel_source)o->velocity_source;
  snprintf(c->controller, sizeof c->controller, "%s", o->controller);
  snprintf(c->trajectory, sizeof c->trajectory, "%s", o->trajectory);
  c->traj.period_s = o->sinusoid_period_s;
  c->traj.phase_rad = o->sinusoid_phase_deg / RAD2DEG;
  c->payload.mass_kg = o->payload_kg;
  c->gains.friction_ff = o->friction_ff;
  c->gains.fric_eps_rad_s = o->fric_eps_deg_s / RAD2DEG;
  double period_s = o->period_ms / 1e3;
  for (int j = 0; j < JC_NJ; j++) {
    c->joint_map.sign[j] = (int8_t)o->sign[j];
    c->joint_map.zero_offset_deg[j] = o->offset_deg[j];
    c->joint_map.torque_meas_sign[j] = (int8_t)o->torque_sign[j];
    c->gains.kp_1_s2[j] = o->kp_1_s2[j];
    c->gains.kd_1_s[j] = o->kd_1_s[j];
    c->traj.amplitude_rad[j] = o->amplitude_deg[j] / RAD2DEG;
    c->limits.tau_max_Nm[j] = o->tau_max_Nm[j];
    c->torque_safety_max_Nm[j] = (float)o->tau_max_Nm[j];
    c->limits.tau_rate_Nm_per_cycle[j] = o->tau_rate_Nm_s[j] * period_s;
    c->limits.qd_max_rad_s[j] = o->qd_max_deg_s[j] / RAD2DEG;
    c->limits.track_err_max_rad[j] = o->track_err_max_deg[j] / RAD2DEG;
    c->start_pose_robot_deg[j] = o->start_pose_deg[j];
    c->gains.fric_coulomb_Nm[j] = o->fric_coulomb_Nm[j];
    c->gains.fric_viscous_Nms_rad[j] = o->fric_viscous_Nms_rad[j];
    c->gravity_meas_max_dev_Nm[j] = o->gravity_meas_max_dev_Nm[j];
  }
  if (jc_config_set_position_limits_robot_deg(c, o->q_min_deg, o->q_max_deg) != JC_RT_OK) {
    set_err(err, err_cap, "[jointN] q_min_deg/q_max_deg rejected");
    return FW_EXIT_USAGE;
  }
  /* Task-space controllers (jaco/control.h, docs/controllers.md). */
  jc_ctrl_gains *g = &c->gains;
  g->period_s = period_s;  /* what the integrals and the designs assume */
  g->orient_quat = o->quaternion_error;
  g->orient_aa_soft = o->soft_deadband;
  g->coriolis = o->coriolis;
  for (int i = 0; i < 3; i++) {
    g->jt_kp_pos_N_m[i] = o->task_kp_pos_N_m[i];
    g->jt_ki_pos_N_ms[i] = o->task_ki_pos_N_ms[i];
    g->jt_kd_pos_Ns_m[i] = o->task_kd_pos_Ns_m[i];
    g->jt_kp_ori_Nm_rad[i] = o->task_kp_ori_Nm_rad[i];
    g->jt_ki_ori_Nm_rads[i] = o->task_ki_ori_Nm_rads[i];
    g->jt_kd_ori_Nms_rad[i] = o->task_kd_ori_Nms_rad[i];
    g->pr_kp_pos_1_s[i] = o->pr_kp_pos_1_s[i];
    g->pr_ki_pos_1_s2[i] = o->pr_ki_pos_1_s2[i];
    g->pr_kd_pos[i] = o->pr_kd_pos[i];
    g->pr_kp_ori_1_s[i] = o->pr_kp_ori_1_s[i];
    g->pr_ki_ori_1_s2[i] = o->pr_ki_ori_1_s2[i];
    g->pr_kd_ori[i] = o->pr_kd_ori[i];
  }
  g->jt_f_max_N = o->task_f_max_N;
  g->jt_mu_max_Nm = o->task_mu_max_Nm;
  g->task_i_pos_max_m_s = o->task_i_pos_max_m_s;
  g->task_i_ori_max_rad_s = o->task_i_ori_max_rad_s;
  for (int j = 0; j < JC_NJ; j++) {
    g->armature_kgm2[j] = o->armature_kgm2[j];
    g->jt_qd_soft_rad_s[j] = o->qd_soft_deg_s[j] / RAD2DEG;
    /* Off is kd = 0: the governor's law is then exactly zero. */
    g->jt_kd_soft_Nms_rad[j] = o->speed_limiter ? o->kd_soft_Nms_rad[j] : 0.0;
    g->pr_kv_1_s[j] = o->posture_kv_1_s[j];
    g->pr_qd_max_rad_s[j] = o->posture_qd_max_deg_s[j] / RAD2DEG;
  }
  return design_gains(o, c, err, err_cap);
}

void fw_options_print_help(FILE *f)
{
  fw_options o;
  fw_options_default(&o);
  key_table t;
  build_table(&t, &o);
  port_cfg_t cfg;
  port_cfg_init(&cfg, t.keys, t.n);
  fprintf(f,
          "usage: jaco-fw [--config FILE] [--device PATH] [--baud N] [--framing raw|framed]\n"
          "               [--controller NAME] [--trajectory NAME] [--duration S] [--lcm-url URL]\n"
          "               [--clock realtime|lockstep] [--allow-non-rt] [--print-config] [--help]\n"
          "               [--SECTION-KEY VALUE ...]\n\n"
          "Runs the JACO2 arm over its RS-485 bus at 500 Hz: start-up into torque mode,\n"
          "computed-torque control, controlled stop on SIGINT/SIGTERM or after --duration.\n"
          "Every INI key [section] key is also an option --section-key (underscores as\n"
          "dashes); options override the file. Exit: 0 stopped on request, 1 fault,\n"
          "2 bad option/configuration (nothing opened or sent), 3 set-up failed.\n\n"
          "  --config FILE        INI file (config/jaco-fw.ini is an annotated example)\n"
          "  --print-config       print the effective configuration as INI and exit\n"
          "  --help               this text\n");
  port_cfg_print_help(&cfg, f);
}

void fw_options_print_ini(const fw_options *o, FILE *f)
{
  fw_options copy = *o;
  key_table t;
  build_table(&t, &copy);
  port_cfg_t cfg;
  port_cfg_init(&cfg, t.keys, t.n);
  port_cfg_print_ini(&cfg, f);
}
