/* jaco-fw settings: the one table. Included several times (no include guard):
 * each includer defines the row macros it needs, and the table expands into
 * the fw_options struct (fw_options.h), the defaults and the conversion
 * into jc_config (fw_options_core.c), the key table behind the INI file, the
 * long options, --help and --print-config (fw_options_cli.c) and the MCU's
 * compiled-in configuration (fw_config_emit.c). Row order is the order of
 * --help and --print-config. A new setting is one row here (plus its
 * jc_config field).
 *
 * Rows (a '-' cell is not used by that row):
 *   FW_KEY  (type, section, key, alias, field, conv, core, lo, hi, def, help)
 *   FW_AXIS (type, section, key_pre, key_post, field, conv, core, lo, hi, def, help)
 *            one key per task axis between FW_AXES_BEGIN/END: key_pre "x" key_post, ...
 *   FW_JOINT(type, key, field, conv, core, lo, hi, def, help)
 *            one key per joint, in [joint1]..[joint6], between FW_JOINTS_BEGIN/END;
 *            lo/hi may use `j` (0-based joint; jaco/arm.h has the per-joint limits)
 *
 *   type   DBL double in [lo, hi]; INT int in [lo, hi]; U32 uint32_t in [lo, hi];
 *          BOOL bool; NAMES int index into the NULL-terminated list hi;
 *          TEXT char[hi], at least lo characters
 *   field  member of fw_options, in the units of the key (user units)
 *   conv   how the value reaches core, a member of jc_config:
 *            SAME       as is (any numeric type, bool, text)
 *            DEG        deg -> rad
 *            MM         mm -> m
 *            MS_NS      ms -> ns (int64, rounded)
 *            US_NS      us -> ns (int64, rounded)
 *            PER_CYCLE  per s -> per control period (run.period_ms)
 *            FLAG_WORD  -1 -> RS_REPLY_FLAG_NONE
 *            PLAN_CMD   name index -> command ID (0x200, 0x14)
 *            CYCLES_2MS a count of 2 ms cycles -> cycles of run.period_ms (rounded up),
 *                       so a count keeps its time at any rate
 *            F32        double -> float32 (a wire word); shown as its shortest decimal
 *          and the default is the core's (jc_config_default), converted back;
 *            APP        stays in the program (fw_main, design, limits): default def
 *            DERIVED    default and effect written out in fw_options_core.c
 *   help   one line with the unit (shown in --help and --print-config)
 */
#ifndef FW_KEY
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help)
#endif
#ifndef FW_AXIS
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help)
#endif
#ifndef FW_JOINT
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help)
#endif
#ifndef FW_AXES_BEGIN
#define FW_AXES_BEGIN
#endif
#ifndef FW_AXES_END
#define FW_AXES_END
#endif
#ifndef FW_JOINTS_BEGIN
#define FW_JOINTS_BEGIN
#endif
#ifndef FW_JOINTS_END
#define FW_JOINTS_END
#endif

FW_KEY(TEXT, "link", "device", "device", device, APP, -, 1, 256, "/dev/ttyUSB0",
       "serial device of the RS-485 adapter, hostsim's pty link, or sim:PATH (hostsim's simulation link: no tty; simsock:PATH its socket alone)")
FW_KEY(U32, "link", "baud", "baud", baud, APP, -, RS_BAUD_MIN, RS_BAUD_MAX, 3000000u,
       "bus rate, bit/s (any integer: termios2/BOTHER)")
FW_KEY(NAMES, "link", "framing", "framing", framing, SAME, framing, -, k_framing, -,
       "bytes on the wire: bare 20-byte messages or A5 5A framed with CRC")
FW_KEY(DBL, "link", "reply_timeout_ms", NULL, reply_timeout_ms, APP, -, 0, 10000, 0.0,
       "write -> reply deadline in a cycle, ms (0: 1.8 realtime, 100 lockstep)")
FW_KEY(DBL, "link", "sim_spin_us", NULL, sim_spin_us, APP, -, 0, 2000, 100.0,
       "simulation link (sim:PATH): a read spins on the ring up to this long, then sleeps on its futex, us (0: at once)")
FW_KEY(DBL, "link", "min_reply_latency_us", NULL, min_reply_latency_us, US_NS, min_reply_latency_ns, 0, 100000, -,
       "replies faster than this after the write are stale, us (0: off)")
FW_KEY(INT, "link", "stale_repeat_limit", NULL, stale_repeat_limit, SAME, stale_repeat_limit, 0, 1000, -,
       "a motion reply byte-identical to the joint's previous one this many times in a row is stale, not used (0: off)")
FW_KEY(DBL, "link", "startup_timeout_ms", NULL, startup_timeout_ms, MS_NS, startup_timeout_ns, 1, 60000, -,
       "per start-up/stop exchange, ms")

FW_KEY(NAMES, "plan", "command", NULL, plan_command, PLAN_CMD, plan_command, -, k_plan_cmd, -,
       "torque command of the cycle: 0x200 (one reply 0x15, abr_jaco2 2019) or 0x14 (replies below)")
FW_KEY(BOOL, "plan", "round_robin", NULL, plan_round_robin, SAME, plan_round_robin, -, -, -,
       "0x200 plan: one joint a cycle (1..6 in turn) gets 0x14 with its replies (0x16 0x17 every 6th cycle)")
FW_KEY(INT, "plan", "replies", NULL, replies, SAME, replies_per_cmd, 2, 3, -,
       "replies per 0x14: 2 (0x15 0x16) or 3 (+0x17)")
FW_KEY(INT, "plan", "reply_flag_word", NULL, reply_flag_word, FLAG_WORD, codec.reply_flag_word, -1, 3, -,
       "0x14 data word that carries the reply-count flag, -1: none (not public)")
FW_KEY(INT, "plan", "mode_status_word_0x17", NULL, mode_status_word_0x17, SAME, mode_status_word_0x17, -1, 3, -,
       "0x17 data word whose bit says torque mode (-1: not used; hostsim: 3; not public for the arm)")
FW_KEY(INT, "plan", "mode_status_torque_bit", NULL, mode_status_torque_bit, SAME, mode_status_torque_bit, 0, 31, -,
       "that bit (hostsim: 0)")
FW_KEY(INT, "plan", "torque_kp", NULL, torque_kp, SAME, torque_kp, 0, 65535, -,
       "0x14 word 3 torque Kp field, plan 0x14 (units not public; 0x200: jointN.torque_kp_0x200)")
FW_KEY(INT, "plan", "control_mode", NULL, control_mode, SAME, control_mode, 0, 255, -,
       "0x14 word 3 control mode field, plan 0x14")
FW_KEY(INT, "plan", "damping", NULL, damping, SAME, damping, 0, 255, -,
       "0x14 word 3 torque damping field, plan 0x14")

FW_KEY(TEXT, "control", "controller", "controller", controller, SAME, controller, 1, JC_NAME_LEN, -,
       "control law by name (ct_joint_pd, hold, ...)")
FW_KEY(TEXT, "control", "trajectory", "trajectory", trajectory, SAME, trajectory, 1, JC_NAME_LEN, -,
       "reference by name (hold, sinusoid, ...)")
FW_KEY(DBL, "control", "sinusoid_period_s", NULL, sinusoid_period_s, SAME, traj.period_s, 0.1, 1000, -,
       "T of eq 5.3, s")
FW_KEY(DBL, "control", "sinusoid_phase_deg", NULL, sinusoid_phase_deg, DEG, traj.phase_rad, -360, 360, -,
       "phase of eq 5.3, deg (-90: starts at rest)")
FW_KEY(NAMES, "control", "velocity_source", NULL, velocity_source, SAME, vel_source, -, k_vel, -,
       "joint velocity from the actuator (0x15) or by finite differences (eq 3.15-3.16)")
FW_KEY(DBL, "control", "payload_kg", NULL, payload_kg, SAME, payload.mass_kg, 0, JCM_PAYLOAD_MAX_KG, -,
       "payload the model assumes at the flange, kg")
FW_KEY(BOOL, "control", "friction_ff", NULL, friction_ff, SAME, gains.friction_ff, -, -, -,
       "add joint friction feed-forward tau += Fc qd/sqrt(qd^2+eps^2) + Fv qd (jointN.fric_*)")
FW_KEY(DBL, "control", "fric_eps_deg_s", NULL, fric_eps_deg_s, DEG, gains.fric_eps_rad_s, 0, 100, -,
       "smoothing of sign(qd) in the friction feed-forward, deg/s")
FW_KEY(BOOL, "control", "quaternion_error", NULL, quaternion_error, SAME, gains.orient_quat, -, -, -,
       "task laws: unit-quaternion orientation error instead of angle-axis (eq 4.5-4.7)")
FW_KEY(BOOL, "control", "soft_deadband", NULL, soft_deadband, SAME, gains.orient_aa_soft, -, -, -,
       "angle-axis dead band without the step: r = (theta - 0.03) nu above 0.03 rad (off: r = theta nu)")
/* Off is jointN.kd_soft_Nms_rad = 0 in the core; on by default when the core's are > 0. */
FW_KEY(BOOL, "control", "speed_limiter", NULL, speed_limiter, DERIVED, -, -, -, -,
       "jt_pid/nullspace_*: damp joint speed beyond jointN.qd_soft_deg_s with jointN.kd_soft_Nms_rad")
FW_KEY(BOOL, "control", "coriolis", NULL, coriolis, SAME, gains.coriolis, -, -, -,
       "task laws add C(q,qd) qd")

/* The model's build (jaco/model.h); the joint map and everything outside the model stay double. */
FW_KEY(NAMES, "model", "scalar", NULL, model_scalar, SAME, model_scalar, -, k_model_scalar, -,
       "scalar M, C qd, g and the Jacobians are evaluated in: double, float (float32) or fixed (Q11.20, a saturation faults MODEL_RANGE)")

/* Task gains per axis: position along base axes, orientation about flange axes (Table 5.2). */
FW_AXES_BEGIN
FW_AXIS(DBL, "task", "kp_pos_", "_N_m", task_kp_pos_N_m, SAME, gains.jt_kp_pos_N_m, 0, 1e5, -,
        "jt_pid/nullspace_* position Kp (base axis), N/m (Table 5.2: 400)")
FW_AXIS(DBL, "task", "ki_pos_", "_N_ms", task_ki_pos_N_ms, SAME, gains.jt_ki_pos_N_ms, 0, 1e5, -,
        "position Ki, N/(m s) (Table 5.2: 150)")
FW_AXIS(DBL, "task", "kd_pos_", "_Ns_m", task_kd_pos_Ns_m, SAME, gains.jt_kd_pos_Ns_m, 0, 1e4, -,
        "position Kd, N s/m (Table 5.2: 25)")
FW_AXES_END
FW_AXES_BEGIN
FW_AXIS(DBL, "task", "kp_ori_", "_Nm_rad", task_kp_ori_Nm_rad, SAME, gains.jt_kp_ori_Nm_rad, 0, 1e4, -,
        "orientation Kp (flange axis), Nm/rad (Table 5.2: 20)")
FW_AXIS(DBL, "task", "ki_ori_", "_Nm_rads", task_ki_ori_Nm_rads, SAME, gains.jt_ki_ori_Nm_rads, 0, 1e4, -,
        "orientation Ki, Nm/(rad s) (Table 5.2: 8)")
FW_AXIS(DBL, "task", "kd_ori_", "_Nms_rad", task_kd_ori_Nms_rad, SAME, gains.jt_kd_ori_Nms_rad, 0, 1e3, -,
        "orientation Kd, Nm s/rad (Table 5.2: 1.5)")
FW_AXES_END
FW_KEY(DBL, "task", "f_max_N", NULL, task_f_max_N, SAME, gains.jt_f_max_N, 0, 1e4, -,
       "|force| saturation of the wrench, N (0: none)")
FW_KEY(DBL, "task", "mu_max_Nm", NULL, task_mu_max_Nm, SAME, gains.jt_mu_max_Nm, 0, 1e3, -,
       "|moment| saturation of the wrench, Nm (0: none)")
FW_KEY(DBL, "task", "i_pos_max_m_s", NULL, task_i_pos_max_m_s, SAME, gains.task_i_pos_max_m_s, 0, 100, -,
       "anti-windup: bound of each position error integral component, m s (all task laws)")
FW_KEY(DBL, "task", "i_ori_max_rad_s", NULL, task_i_ori_max_rad_s, SAME, gains.task_i_ori_max_rad_s, 0, 100, -,
       "anti-windup: bound of each orientation error integral component, rad s (all task laws)")

/* posture_ref: outer task PID (Table 5.5). */
FW_AXES_BEGIN
FW_AXIS(DBL, "posture", "kp_pos_", "_1_s", pr_kp_pos_1_s, SAME, gains.pr_kp_pos_1_s, 0, 1e4, -,
        "posture_ref position Kp -> velocity reference, 1/s (Table 5.5: 80)")
FW_AXIS(DBL, "posture", "ki_pos_", "_1_s2", pr_ki_pos_1_s2, SAME, gains.pr_ki_pos_1_s2, 0, 1e5, -,
        "position Ki, 1/s^2 (Table 5.5: 20)")
FW_AXIS(DBL, "posture", "kd_pos_", "", pr_kd_pos, SAME, gains.pr_kd_pos, 0, 100, -,
        "position Kd on the velocity error, dimensionless (Table 5.5: 5)")
FW_AXES_END
FW_AXES_BEGIN
FW_AXIS(DBL, "posture", "kp_ori_", "_1_s", pr_kp_ori_1_s, SAME, gains.pr_kp_ori_1_s, 0, 1e4, -,
        "orientation Kp (flange axis), 1/s (Table 5.5: 25)")
FW_AXIS(DBL, "posture", "ki_ori_", "_1_s2", pr_ki_ori_1_s2, SAME, gains.pr_ki_ori_1_s2, 0, 1e5, -,
        "orientation Ki, 1/s^2 (Table 5.5: 10)")
FW_AXIS(DBL, "posture", "kd_ori_", "", pr_kd_ori, SAME, gains.pr_kd_ori, 0, 100, -,
        "orientation Kd, dimensionless (Table 5.5: 3.5)")
FW_AXES_END

/* Gain designer for the selected controller (bandwidth 0: not used). */
FW_KEY(DBL, "design", "bandwidth_rad_s", NULL, design_bandwidth_rad_s, APP, -, 0, 250, 0.0,
       "if > 0, replace the selected controller's gains by a design at this bandwidth w, rad/s "
       "(ct_joint_pd/hold: Kp = w^2, Kd = 2 zeta w; posture_ref: inner Kv = w); w x period <= 0.5")
FW_KEY(DBL, "design", "zeta", NULL, design_zeta, APP, -, 0, 10, 1.0,
       "damping ratio of the ct_joint_pd/hold design (1: critical)")
FW_KEY(DBL, "design", "outer_bandwidth_rad_s", NULL, design_outer_bandwidth_rad_s, APP, -, 0, 250, 0.0,
       "posture_ref outer task loop: Kp = 2 w, Ki = w^2, Kd = 0, rad/s (0: bandwidth / 4; at most bandwidth / 4)")

FW_KEY(NAMES, "run", "clock", "clock", clock, APP, -, -, k_clock, FW_CLOCK_REALTIME,
       "realtime: 2 ms absolute-deadline cycles; lockstep: back to back, paced by the bus (hostsim)")
FW_KEY(DBL, "run", "duration_s", "duration", duration_s, APP, -, 0, 1e6, 0.0,
       "time in RUNNING before the controlled stop, s (0: until SIGINT)")
FW_KEY(DBL, "run", "period_ms", NULL, period_ms, MS_NS, period_ns, 0.5, 100, -,
       "control period, ms (2: the actuators' documented 500 Hz; 1: bare 0x200 plan only, for arms that allow it)")
FW_KEY(TEXT, "run", "fault_dump", "fault-dump", fault_dump, APP, -, 0, 256, "",
       "CSV file for the flight recorder (last 256 cycles) on a fault")

FW_KEY(INT, "limits", "max_consecutive_misses", NULL, max_consecutive_misses, CYCLES_2MS, max_consecutive_misses, 1, 1000, -,
       "missing reply sets in a row that stop the arm, in 2 ms cycles (x 2 ms / period_ms at other rates)")
FW_KEY(DBL, "limits", "stop_ramp_ms", NULL, stop_ramp_ms, MS_NS, stop_ramp_ns, 0, 60000, -,
       "controlled stop: torque ramp to g(q), ms")
FW_KEY(INT, "limits", "stop_switch_attempts", NULL, stop_switch_attempts, SAME, stop_switch_attempts, 1, 100, -,
       "0x203(0) sends per actuator in the stop")
FW_KEY(DBL, "limits", "stop_brake_ms", NULL, stop_brake_ms, MS_NS, stop_brake_ns, 0, 60000, -,
       "controlled stop: hold law around the stop pose first, at most this long, ms")
FW_KEY(DBL, "limits", "stop_rest_deg_s", NULL, stop_rest_deg_s, DEG, stop_rest_rad_s, 0.01, 100, -,
       "... until every |qd| is below this, deg/s")
FW_KEY(DBL, "limits", "stop_brake_decel_deg_s2", NULL, stop_brake_decel_deg_s2, DEG, stop_brake_decel_rad_s2, 1, 100000, -,
       "stop bound: no joint moves more than qd0^2 / (2 this) + 2 deg in a stop (else STOP_OVERRUN), deg/s^2")
FW_KEY(DBL, "limits", "track_pos_err_max_mm", NULL, track_pos_err_max_mm, MM, limits.track_pos_err_max_m, 0.1, 1000, -,
       "task trajectories check the flange, not jointN.track_err_max_deg: |x_ref - x| above it faults, mm")
FW_KEY(DBL, "limits", "track_rot_err_max_deg", NULL, track_rot_err_max_deg, DEG, limits.track_rot_err_max_rad, 0.01, 180, -,
       "task trajectories: rotation angle of R_ref^T R of the flange above it faults, deg")

FW_KEY(INT, "startup", "gravity_cycles", NULL, gravity_cycles, CYCLES_2MS, gravity_cycles, 1, 100000, -,
       "validate: torque commands with g(q) before 0x201; abr2019: the first test-torque round; 2 ms cycles (scaled to period_ms)")
FW_KEY(INT, "startup", "gravity_max_misses", NULL, gravity_max_misses, CYCLES_2MS, gravity_max_misses, 0, 100000, -,
       "missing reply sets tolerated there, in 2 ms cycles (scaled like gravity_cycles)")
FW_KEY(BOOL, "startup", "check_start_pose", NULL, check_start_pose, SAME, check_start_pose, -, -, -,
       "require the start pose within start_pose_tol_deg of jointN.start_pose_deg")
FW_KEY(DBL, "startup", "start_pose_tol_deg", NULL, start_pose_tol_deg, SAME, start_pose_tol_deg, 0.001, 360, -,
       "deg")
FW_KEY(DBL, "startup", "gravity_check_tol_Nm", NULL, gravity_check_tol_Nm, SAME, gravity_check_tol_Nm, 0, 30, -,
       "|tau_meas - g(q)| bound at start, Nm (0: off)")
FW_KEY(DBL, "startup", "torque_safety_factor", NULL, torque_safety_factor, SAME, torque_safety_factor, 0.001, 100, -,
       "0x208 word 1 (1 = off, abr_jaco2); word 0 is jointN.tau_max_Nm (abr_jaco2 sends 40 80 40 20 20 20)")
FW_KEY(NAMES, "startup", "profile", NULL, startup_profile, SAME, startup_profile, -, k_profile, -,
       "torque-mode entry: abr2019 (0x213 0x214 0x215 0x212 0x208, test torques, 0x203 without 0x201) or validate (0x201)")
FW_KEY(INT, "startup", "ack_echo_word", NULL, ack_echo_word, SAME, ack_echo_word, -1, 3, -,
       "0x3F data word that must echo the acknowledged command, -1: not checked (not public; hostsim: 0)")
FW_KEY(DBL, "startup", "torque_inactivity_ms", NULL, torque_inactivity_ms, SAME, torque_inactivity_ms, 0, 60000, -,
       "0x214 word 2, torque inactivity time, ms (abr_jaco2: 501; 0: do not send 0x214)")
FW_KEY(DBL, "startup", "velocity_limit_filter", NULL, velocity_limit_filter, F32, torque_params1_velocity_limit_filter, -1e6, 1e6, -,
       "0x214 word 0, velocity safety-limit filter (abr_jaco2: 50; unit not public)")
FW_KEY(DBL, "startup", "feedforward_filter", NULL, feedforward_filter, F32, torque_params1_feedforward_filter, -1e6, 1e6, -,
       "0x214 word 1, feed-forward filter (abr_jaco2: 1)")
FW_KEY(DBL, "startup", "error_resend_ms", NULL, error_resend_ms, F32, torque_params1_error_resend_ms, -1e6, 1e6, -,
       "0x214 word 3, error resend time, ms (abr_jaco2: 200)")
FW_KEY(DBL, "startup", "ff_velocity_under_gain", NULL, ff_velocity_under_gain, F32, torque_ff_velocity_under_gain, -1e6, 1e6, -,
       "abr2019: 0x213 word 0, velocity under-gain (abr_jaco2: 0.8)")
FW_KEY(DBL, "startup", "ff_current_voltage_conversion", NULL, ff_current_voltage_conversion, F32, torque_ff_current_voltage_conversion, -1e6, 1e6, -,
       "abr2019: 0x213 word 1, current-voltage conversion (abr_jaco2: 125)")
FW_KEY(DBL, "startup", "ff_static_friction", NULL, ff_static_friction, F32, torque_ff_static_friction, -1e6, 1e6, -,
       "abr2019: 0x213 word 2, static friction (abr_jaco2: 2)")
FW_KEY(DBL, "startup", "ff_max_static_friction", NULL, ff_max_static_friction, F32, torque_ff_max_static_friction, -1e6, 1e6, -,
       "abr2019: 0x213 word 3, max static friction (abr_jaco2: 2)")
FW_KEY(DBL, "startup", "switch_threshold", NULL, switch_threshold, F32, torque_params2_switch_threshold, -1e6, 1e6, -,
       "abr2019: 0x215 word 0, switch threshold (abr_jaco2: 5; unit not public)")
FW_KEY(DBL, "startup", "position_limit_distance", NULL, position_limit_distance, F32, torque_params2_position_limit_distance, -1e6, 1e6, -,
       "abr2019: 0x215 word 1, position-limit distance (abr_jaco2: 5)")
FW_KEY(DBL, "startup", "error_deadband", NULL, error_deadband, F32, torque_params2_error_deadband, -1e6, 1e6, -,
       "abr2019: 0x215 word 2, error dead band (abr_jaco2: 1)")
FW_KEY(DBL, "startup", "torque_brake", NULL, torque_brake, F32, torque_params2_torque_brake, -1e6, 1e6, -,
       "abr2019: 0x215 word 3, torque brake (abr_jaco2: 0)")
FW_KEY(DBL, "startup", "control_gain_max", NULL, control_gain_max, F32, torque_limits_control_gain_max, -1e6, 1e6, -,
       "abr2019: 0x212 word 0, control gain max (abr_jaco2: 4)")
FW_KEY(DBL, "startup", "torque_error_rate", NULL, torque_error_rate, F32, torque_limits_error_rate, -1e6, 1e6, -,
       "abr2019: 0x212 word 1, torque-error rate limiter (abr_jaco2: 0.02)")
FW_KEY(NAMES, "startup", "test_torque", NULL, test_torque, SAME, test_torque, -, k_test_torque, -,
       "abr2019: test torque to joints in position mode: hold (the holding torque) or zero (abr_jaco2's 0 Nm)")
FW_KEY(NAMES, "startup", "test_word1", NULL, test_word1, SAME, test_word1, -, k_test_word1, -,
       "abr2019: 0x200 word 1 of the test torques: int (measured torque as an integer, abr_jaco2) or off (0)")
FW_KEY(INT, "startup", "switch_rounds", NULL, switch_rounds, SAME, switch_rounds, 1, 1000, -,
       "abr2019: rounds of test torques + 0x203(1) while a joint answers 0x204 = 0 or 1")
FW_KEY(INT, "startup", "switch_attempts", NULL, switch_attempts, SAME, switch_attempts, 1, 100, -,
       "0x203(1) sends to a joint whose 0x204 is missing after startup_timeout_ms (it is fed meanwhile)")
FW_KEY(BOOL, "startup", "gravity_from_measured", NULL, gravity_from_measured, SAME, gravity_from_measured, -, -, -,
       "gravity phase converges on the measured torque (an unmodelled payload is not refused)")
FW_KEY(BOOL, "startup", "estimate_payload", NULL, estimate_payload, SAME, estimate_payload, -, -, -,
       "fit the payload mass to the entry torques; the model then carries it")
FW_KEY(DBL, "startup", "entry_blend_ms", NULL, entry_blend_ms, MS_NS, entry_blend_ns, 0, 60000, -,
       "fade the entry torque minus g(q) out over this at the switch to RUNNING, ms")

FW_JOINTS_BEGIN
FW_JOINT(INT, "torque_kp_0x200", torque_kp_0x200, SAME, torque_kp_0x200, 0, 65535, -,
         "0x200 word 3 torque Kp field (abr_jaco2: 1000 1500 1000 1750 1750 1750; units not public)")
FW_JOINT(INT, "control_mode_0x200", control_mode_0x200, SAME, control_mode_0x200, 0, 255, -,
         "0x200 word 3 control mode field (abr_jaco2: 1)")
FW_JOINT(INT, "damping_0x200", damping_0x200, SAME, damping_0x200, 0, 255, -,
         "0x200 word 3 torque damping field (abr_jaco2: 0)")
FW_JOINT(INT, "sign", sign, SAME, joint_map.sign, -1, 1, -,
         "actuator -> robot angle sign (+1 or -1)")
FW_JOINT(DBL, "offset_deg", offset_deg, SAME, joint_map.zero_offset_deg, -3600, 3600, -,
         "robot = sign * actuator + offset, deg")
FW_JOINT(INT, "torque_sign", torque_sign, SAME, joint_map.torque_meas_sign, -1, 1, -,
         "extra sign of the measured torque only (+1 or -1)")
FW_JOINT(DBL, "kp", kp_1_s2, SAME, gains.kp_1_s2, 0, 1e6, -,
         "computed-torque Kp, 1/s^2 (Table 5.3)")
FW_JOINT(DBL, "kd", kd_1_s, SAME, gains.kd_1_s, 0, 1e4, -,
         "computed-torque Kd, 1/s (Table 5.3)")
FW_JOINT(DBL, "amplitude_deg", amplitude_deg, DEG, traj.amplitude_rad, -90, 90, -,
         "sinusoid amplitude A (eq 5.3), deg; sign = direction")
FW_JOINT(DBL, "tau_max_Nm", tau_max_Nm, SAME, limits.tau_max_Nm,
         0.01, JC_ARM_PEAK_TORQUE_NM(j), -,
         "|torque command| bound, Nm (peak 30.5 joints 1-3, 6.8 joints 4-6)")
FW_JOINT(DBL, "tau_rate_Nm_s", tau_rate_Nm_s, PER_CYCLE, limits.tau_rate_Nm_per_cycle, 0.01, 1e5, -,
         "|torque command| rate bound, Nm/s")
/* The bound sits 0.05 deg/s above the no-load speed: the default, converted to rad/s
 * and back, must pass. */
FW_JOINT(DBL, "qd_max_deg_s", qd_max_deg_s, DEG, limits.qd_max_rad_s,
         0.01, JC_ARM_NO_LOAD_SPEED_DPS(j) + 0.05, -,
         "|joint velocity| above it faults, deg/s (no-load speed 73.2 / 121.8)")
/* The actuators' own software range after start-up, +-27.7 turns (Appendix E/F);
 * converted with the joint map by jc_config_set_position_limits_robot_deg. */
FW_JOINT(DBL, "q_min_deg", q_min_deg, APP, -, -1e6, 1e6, -JC_ARM_TURN_LIMIT_DEG,
         "soft position limit, robot deg")
FW_JOINT(DBL, "q_max_deg", q_max_deg, APP, -, -1e6, 1e6, JC_ARM_TURN_LIMIT_DEG,
         "soft position limit, robot deg")
FW_JOINT(DBL, "track_err_max_deg", track_err_max_deg, DEG, limits.track_err_max_rad, 0.01, 360, -,
         "|q_ref - q| above it faults (joint trajectories), deg")
FW_JOINT(DBL, "start_pose_deg", start_pose_deg, SAME, start_pose_robot_deg, -1e5, 1e5, -,
         "expected start pose, robot deg (check_start_pose)")
FW_JOINT(DBL, "fric_coulomb_Nm", fric_coulomb_Nm, SAME, gains.fric_coulomb_Nm, 0, 10, -,
         "Coulomb friction feed-forward Fc, Nm")
FW_JOINT(DBL, "fric_viscous_Nms_rad", fric_viscous_Nms_rad, SAME, gains.fric_viscous_Nms_rad, 0, 100, -,
         "viscous friction feed-forward Fv, Nm s/rad")
FW_JOINT(DBL, "gravity_meas_max_dev_Nm", gravity_meas_max_dev_Nm, SAME, gravity_meas_max_dev_Nm,
         0, JC_ARM_PEAK_TORQUE_NM(j), -,
         "start-up: |measured - g(q)| above it is GRAVITY_MISMATCH, Nm")
FW_JOINT(DBL, "armature_kgm2", armature_kgm2, SAME, gains.armature_kgm2, 0, 10, -,
         "reflected rotor inertia added to M(q) (ct_joint_pd, hold, nullspace_dyn, posture_ref), kg m^2")
FW_JOINT(DBL, "qd_soft_deg_s", qd_soft_deg_s, DEG, gains.jt_qd_soft_rad_s, 0, 1000, -,
         "speed limiter: damping acts beyond this |qd|, deg/s")
FW_JOINT(DBL, "kd_soft_Nms_rad", kd_soft_Nms_rad, SAME, gains.jt_kd_soft_Nms_rad, 0, 100, -,
         "speed limiter damping, Nm s/rad")
FW_JOINT(DBL, "posture_kv_1_s", posture_kv_1_s, SAME, gains.pr_kv_1_s, 0, 1e4, -,
         "posture_ref inner joint-velocity loop Kv, 1/s (Table 5.4)")
FW_JOINT(DBL, "posture_qd_max_deg_s", posture_qd_max_deg_s, DEG, gains.pr_qd_max_rad_s, 0.01, 1000, -,
         "posture_ref clamp of the joint-velocity reference, deg/s")
FW_JOINTS_END

/* The trust check of every reading (jc_trust_cfg in runtime.h says why each default). */
FW_KEY(DBL, "trust", "pos_tol_deg", NULL, trust_pos_tol_deg, SAME, trust.pos_tol_deg, 0.001, 10, -,
       "per sample: position change beyond the velocity words x period allowed, deg (else POSITION_JUMP)")
FW_KEY(DBL, "trust", "vel_tol_deg_s", NULL, trust_vel_tol_deg_s, SAME, trust.vel_tol_deg_s, 0.01, 1000, -,
       "per sample: velocity change beyond accel_max x period allowed, deg/s (else VELOCITY_MISMATCH)")
FW_KEY(DBL, "trust", "accel_max_deg_s2", NULL, trust_accel_max_deg_s2, SAME, trust.accel_max_deg_s2, 1, 1e7, -,
       "bound on a joint's acceleration between two samples, deg/s^2")
FW_KEY(DBL, "trust", "vel_lag_s", NULL, trust_vel_lag_s, SAME, trust.vel_lag_s, 0, 1, -,
       "lag of the velocity word (its filter), s: allows lag x |velocity change| of position residual")
FW_KEY(DBL, "trust", "timing_slack_s", NULL, trust_timing_slack_s, SAME, trust.timing_slack_s, 0, 1, -,
       "uncertainty of the time between two samples, s: allows slack x |velocity| of position residual")
FW_KEY(INT, "trust", "window_cycles", NULL, trust_window_cycles, CYCLES_2MS, trust.window_cycles, 1, 100000, -,
       "leaky window of the accumulated position residual, 2 ms cycles (scaled to period_ms)")
FW_KEY(DBL, "trust", "window_tol_deg", NULL, trust_window_tol_deg, SAME, trust.window_tol_deg, 0.001, 100, -,
       "accumulated position residual above it is POSITION_DRIFT (a slow creep), deg")
FW_KEY(DBL, "trust", "window_rel", NULL, trust_window_rel, SAME, trust.window_rel, 0, 1, -,
       "... plus this fraction of the path moved in the window (velocity word scale)")
FW_KEY(INT, "trust", "retrust_samples", NULL, trust_retrust_samples, SAME, trust.retrust_samples, 1, 1000, -,
       "consecutive consistent samples that trust a suspect joint again")
FW_KEY(INT, "trust", "reject_cycles", NULL, trust_reject_cycles, CYCLES_2MS, trust.reject_cycles, 2, 1000, -,
       "2 ms cycles after a failed sample within which the joint must be trusted again, else it faults (scaled to period_ms)")
FW_KEY(DBL, "trust", "torque_tol_Nm", NULL, trust_torque_tol_Nm, SAME, trust.torque_tol_Nm, 0.01, 100, -,
       "torque mode: torque word vs the command (and its slowest follower) allowed, Nm ...")
FW_KEY(DBL, "trust", "torque_tol_peak_frac", NULL, trust_torque_tol_peak_frac, SAME, trust.torque_tol_peak_frac, 0, 1, -,
       "... plus this fraction of the joint's peak torque")
FW_KEY(DBL, "trust", "torque_rate_Nm_s", NULL, trust_torque_rate_Nm_s, SAME, trust.torque_rate_Nm_s, 0.01, 1e5, -,
       "slowest rate the actuator's torque is assumed to follow the command at, Nm/s")
FW_KEY(INT, "trust", "torque_cycles", NULL, trust_torque_cycles, CYCLES_2MS, trust.torque_cycles, 1, 100000, -,
       "torque words in a row outside that band: TORQUE_MISMATCH, 2 ms cycles (scaled to period_ms)")
FW_KEY(DBL, "trust", "frozen_ref_move_deg", NULL, trust_frozen_ref_move_deg, SAME, trust.frozen_ref_move_deg, 0, 360, -,
       "RUN, joint trajectories: a position word unchanged while the reference moved this far: POSITION_FROZEN, deg (0 = off)")

FW_KEY(TEXT, "lcm", "url", "lcm-url", lcm_url, APP, -, 1, 512, "udpm://239.255.76.67:7667?ttl=0",
       "LCM provider for telemetry (udpm://..., file:///log?mode=w, memq://, none)")
FW_KEY(TEXT, "lcm", "live_url", "lcm-live-url", lcm_live_url, APP, -, 1, 512, "none",
       "a second LCM provider the same telemetry goes to, for watching while url logs (udpm://..., tcpq://HOST:PORT; none: off)")

FW_KEY(TEXT, "operator", "can_interface", NULL, op_can_interface, APP, -, 1, 32, "none",
       "SocketCAN interface of the operator bus (can0, vcan0; none: no operator bus), docs/can-profile.md")
FW_KEY(INT, "operator", "controller_node", NULL, op_controller_node, APP, -, 1, 127, 1,
       "CANopen node id of the controller (its frames: 0x080/0x180/0x280/0x380/0x480/0x700 + id)")
FW_KEY(INT, "operator", "pendant_node", NULL, op_pendant_node, APP, -, 1, 127, 16,
       "CANopen node id of the pendant (heartbeat 0x700 + id, safety 0x180 + id, axes 0x280/0x380 + id)")
FW_KEY(DBL, "operator", "heartbeat_timeout_ms", NULL, op_heartbeat_timeout_ms, APP, -, 1, 10000, 25.0,
       "pendant heartbeat older than this stops the arm, ms (2.5x its 10 ms period)")
FW_KEY(DBL, "operator", "safety_timeout_ms", NULL, op_safety_timeout_ms, APP, -, 1, 10000, 25.0,
       "pendant safety frame (enable, e-stop) older than this stops the arm, ms")
FW_KEY(DBL, "operator", "input_max_age_ms", NULL, op_input_max_age_ms, APP, -, 1, 10000, 50.0,
       "6-axis input older than this reads as zero, ms")
FW_KEY(INT, "operator", "max_counter_step", NULL, op_max_counter_step, APP, -, 1, 127, 1,
       "accepted counter increments between two pendant frames (1: none may be lost)")
FW_KEY(BOOL, "operator", "require_enable", NULL, op_require_enable, APP, -, -, -, true,
       "torque mode only while the enabling device is held (false: only the e-stop is obeyed)")
FW_KEY(DBL, "operator", "status_rate_hz", NULL, op_status_rate_hz, APP, -, 1, 1000, 100.0,
       "controller status, heartbeat and joint frames per second (and a status frame on every change)")
FW_KEY(DBL, "operator", "enable_timeout_s", NULL, op_enable_timeout_s, APP, -, 0, 86400, 0.0,
       "require_enable: wait at most this long for enable before a start-up, s (0: until a stop signal)")
FW_KEY(BOOL, "operator", "rearm", NULL, op_rearm, APP, -, -, -, true,
       "after an operator stop wait for release-then-enable and start again (false: end the run)")
FW_KEY(TEXT, "operator", "log", NULL, op_log, APP, -, 0, 256, "",
       "candump -l log of every operator-bus frame in and out (empty: none)")

/* Teleoperation (--trajectory teleop; jaco/teleop.h, docs/teleop.md): eq 6.1-6.2, the
 * modes of Fig 6.4, the limits of the reference, the input and its recording. */
FW_KEY(NAMES, "teleop", "source", NULL, tp_source, APP, -, -, k_tp_source, 0,
       "6-axis input: spnav (spacenavd through libspnav), pendant (the operator bus's axes) or replay (a session file)")
FW_KEY(TEXT, "teleop", "socket", NULL, tp_socket, APP, -, 0, 108, "",
       "spacenavd's socket for source spnav (empty: libspnav's own, $SPNAV_SOCKET else /var/run/spnav.sock)")
FW_KEY(TEXT, "teleop", "record", NULL, tp_record, APP, -, 0, 256, "",
       "source spnav: write the session as received to this file (empty: none; docs/teleop.md has the format)")
FW_KEY(TEXT, "teleop", "replay", NULL, tp_replay, APP, -, 0, 256, "",
       "source replay: the session file, fed by time since RUNNING began (cycles x period)")
FW_KEY(DBL, "teleop", "input_range", NULL, tp_input_range, SAME, teleop.input_range, 1, 32767, -,
       "S_m of eq 6.1: device axis value that gives the full speed (SpaceNavigator: 350)")
FW_KEY(DBL, "teleop", "v_max_m_s", NULL, tp_v_max_m_s, SAME, teleop.v_max_m_s, 0.001, 1, -,
       "v_Rm of eq 6.1: reference speed at full deflection, m/s (0.2)")
FW_KEY(DBL, "teleop", "w_max_rad_s", NULL, tp_w_max_rad_s, SAME, teleop.w_max_rad_s, 0.001, 5, -,
       "mu_Rm of eq 6.1: reference angular speed at full deflection, rad/s (1)")
FW_KEY(TEXT, "teleop", "map", NULL, tp_map, DERIVED, -, 11, 32, -,
       "eq 6.2: device axis (0..5 = x y z rx ry rz) of vx vy vz wx wy wz, a permutation (0,2,1,3,5,4)")
FW_KEY(TEXT, "teleop", "sign", NULL, tp_sign, DERIVED, -, 11, 32, -,
       "sign (1 or -1) of each of vx vy vz wx wy wz after the map")
FW_KEY(DBL, "teleop", "dead_band", NULL, tp_dead_band, SAME, teleop.dead_band, 0, 0.99, -,
       "|axis| up to this fraction of input_range reads 0; above it the output starts at 0")
FW_KEY(DBL, "teleop", "a_max_m_s2", NULL, tp_a_max_m_s2, SAME, teleop.a_max_m_s2, 0.001, 100, -,
       "acceleration limit of the reference velocity, m/s^2")
FW_KEY(DBL, "teleop", "alpha_max_rad_s2", NULL, tp_alpha_max_rad_s2, SAME, teleop.alpha_max_rad_s2, 0.001, 500, -,
       "angular acceleration limit of the reference, rad/s^2")
FW_AXES_BEGIN
FW_AXIS(DBL, "teleop", "box_min_", "_m", tp_box_min_m, SAME, teleop.box_min_m, -1, 1, -,
        "workspace box of the flange origin (base frame), lower bound, m")
FW_AXIS(DBL, "teleop", "box_max_", "_m", tp_box_max_m, SAME, teleop.box_max_m, -1, 1, -,
        "workspace box, upper bound, m (above its min)")
FW_AXES_END
FW_KEY(DBL, "teleop", "joint_margin_deg", NULL, tp_joint_margin_deg, DEG, teleop.joint_margin_rad, 0, 90, -,
       "the joint reference stays this far inside the soft position limits, deg")
FW_KEY(DBL, "teleop", "joint_speed_frac", NULL, tp_joint_speed_frac, SAME, teleop.joint_speed_frac, 0.01, 1, -,
       "the joint reference's speed stays within this fraction of each joint's qd_max_deg_s (the twist is scaled down)")
FW_KEY(DBL, "teleop", "clik_gain_1_s", NULL, tp_clik_gain_1_s, SAME, teleop.clik_gain_1_s, 0.001, 1000, -,
       "pull of the joint reference toward the pose reference (resolved rate), 1/s")
FW_KEY(DBL, "teleop", "dls_lambda_m", NULL, tp_dls_lambda_m, SAME, teleop.dls_lambda, 0, 1, -,
       "damping of the resolved-rate inverse, m")
FW_KEY(DBL, "teleop", "input_max_age_ms", NULL, tp_input_max_age_ms, MS_NS, teleop.input_max_age_ns, 1, 10000, -,
       "a sample older than this reads as zero, ms (spacenavd sends on change only unless its repeat interval is set)")
FW_KEY(INT, "teleop", "finger_axis", NULL, tp_finger_axis, SAME, teleop.finger_axis, 0, 5, -,
       "device axis that opens / closes the hand in FINGERS mode (4 = ry, the twist)")
FW_KEY(INT, "teleop", "finger_sign", NULL, tp_finger_sign, SAME, teleop.finger_sign, -1, 1, -,
       "1: a positive finger axis closes, -1: it opens")
FW_KEY(DBL, "teleop", "finger_speed_deg_s", NULL, tp_finger_speed_deg_s, SAME, teleop.finger_v_max_deg_s, 0, 1000, -,
       "finger speed at full deflection, actuator deg/s")
FW_KEY(DBL, "teleop", "finger_min_deg", NULL, tp_finger_min_deg, SAME, teleop.finger_min_deg, -1000, 1000, -,
       "finger range, open end, actuator deg")
FW_KEY(DBL, "teleop", "finger_max_deg", NULL, tp_finger_max_deg, SAME, teleop.finger_max_deg, -1000, 1000, -,
       "finger range, closed end, actuator deg (above finger_min_deg)")
FW_KEY(INT, "teleop", "button_fingers", NULL, tp_button_fingers, SAME, teleop.button_fingers, 0, 31, -,
       "device button (libspnav bnum; pendant: bit of its buttons) that is button 1 of Fig 6.4 (fingers)")
FW_KEY(INT, "teleop", "button_mode", NULL, tp_button_mode, SAME, teleop.button_mode, 0, 31, -,
       "device button that is button 2 of Fig 6.4 (free -> translation -> rotation), not button_fingers")
FW_KEY(NAMES, "teleop", "start_mode", NULL, tp_start_mode, SAME, teleop.start_mode, -, k_tp_start_mode, -,
       "mode at the switch to RUNNING: free, translation or rotation")
/* auto: on exactly with --trajectory teleop (fw_options_core.c). */
FW_KEY(NAMES, "teleop", "fingers", NULL, tp_fingers, DERIVED, -, -, k_tp_fingers, -,
       "fingers 0x16..0x18 in the cycle: auto (with trajectory teleop), on or off")
FW_KEY(U32, "teleop", "finger_lost_misses", NULL, tp_finger_lost_misses, SAME, finger_lost_misses, 1, 1000, -,
       "a finger that misses this many replies in a row is reported lost (never an arm fault)")

FW_KEY(INT, "rt", "priority", NULL, rt_priority, APP, -, 0, 99, 80,
       "SCHED_FIFO priority of the cycle (0: do not ask)")
FW_KEY(INT, "rt", "cpu", NULL, rt_cpu, APP, -, -1, 1023, -1,
       "CPU to pin the cycle to (-1: any; use an isolcpus CPU)")
FW_KEY(BOOL, "rt", "lock_memory", NULL, rt_lock_memory, APP, -, -, -, true,
       "mlockall and pre-fault the stack")
FW_KEY(BOOL, "rt", "allow_non_rt", "allow-non-rt", allow_non_rt, APP, -, -, -, false,
       "run torque control even when real-time set-up failed (never on a real arm)")

FW_KEY(BOOL, "monitor", "enabled", "monitor", monitor, APP, -, -, -, false,
       "read-only bus monitor: discovery, then 0x01 polls only, never torque mode (docs/bringup.md)")
FW_KEY(DBL, "monitor", "rate_hz", "monitor-rate", monitor_rate_hz, APP, -, 1, 1000, 50.0,
       "monitor polls per second (realtime clock; lockstep: back to back)")
FW_KEY(INT, "monitor", "print_every", NULL, monitor_print_every, APP, -, 0, 1000000, 0,
       "monitor: one line every N polls (0: every rate_hz polls, about once a second)")

#undef FW_KEY
#undef FW_AXIS
#undef FW_JOINT
#undef FW_AXES_BEGIN
#undef FW_AXES_END
#undef FW_JOINTS_BEGIN
#undef FW_JOINTS_END
