/* jaco-fw options: every setting of the program, its INI key and long option.
 *
 * One table (fw_options.c) describes each setting once; the port's strict
 * parser (jaco/port/config.h) applies it to the INI file and to the command
 * line. User-facing units are the ones people write down: robot degrees,
 * deg/s, Nm, Nm/s, ms; fw_options_to_core() converts into jc_config (DH rad,
 * rad/s, Nm per cycle, ns). Precedence: defaults < --config FILE < options.
 */
#ifndef JACO_FW_OPTIONS_H
#define JACO_FW_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "jaco/port/config.h"
#include "jaco/runtime.h"
#include "jaco/arm.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef enum { FW_CLOCK_REALTIME = 0, FW_CLOCK_LOCKSTEP = 1 } fw_clock_mode;

typedef struct fw_options {
  /* [link] */
  char device[256];
  uint32_t baud;
  int framing;                       /* rs_framing_t */
  double reply_timeout_ms;           /* 0: 1.8 ms realtime, 100 ms lockstep */
  double min_reply_latency_us;
  double startup_timeout_ms;
  /* [plan] */
  int replies;                       /* 2 or 3 replies per 0x14 */
  int mode_status_word_0x17;         /* -1 off, 0..3: 0x17 word with the torque-mode bit */
  int mode_status_torque_bit;
  int reply_flag_word;               /* -1 none, 0..3 */
  int torque_kp, control_mode, damping;
  /* [control] */
  char controller[JC_NAME_LEN];
  char trajectory[JC_NAME_LEN];
  double sinusoid_period_s;
  double sinusoid_phase_deg;
  int velocity_source;               /* jc_vel_source */
  double payload_kg;                 /* what the model assumes at the flange */
  bool friction_ff;                  /* Coulomb + viscous feed-forward */
  double fric_eps_deg_s;             /* smoothing of sign(qd) */
  bool quaternion_error;             /* task laws: unit-quaternion orientation error */
  bool soft_deadband;                /* angle-axis dead band without the 0.03 rad step */
  bool speed_limiter;                /* task wrench laws: joint speed governor (jointN.qd_soft_*) */
  bool coriolis;                     /* task laws add C(q,qd) qd */
  /* [task] jt_pid / nullspace_*: wrench PID, Table 5.2 (x y z: position base axes,
   * orientation flange axes) */
  double task_kp_pos_N_m[3], task_ki_pos_N_ms[3], task_kd_pos_Ns_m[3];
  double task_kp_ori_Nm_rad[3], task_ki_ori_Nm_rads[3], task_kd_ori_Nms_rad[3];
  double task_f_max_N, task_mu_max_Nm;           /* wrench saturation, 0 = none */
  double task_i_pos_max_m_s, task_i_ori_max_rad_s; /* anti-windup (all task laws) */
  /* [posture] posture_ref: outer task PID (Table 5.5) */
  double pr_kp_pos_1_s[3], pr_ki_pos_1_s2[3], pr_kd_pos[3];
  double pr_kp_ori_1_s[3], pr_ki_ori_1_s2[3], pr_kd_ori[3];
  /* [design] gain designer for the selected controller (bandwidth 0: not used) */
  double design_bandwidth_rad_s;
  double design_zeta;
  double design_outer_bandwidth_rad_s; /* posture_ref outer loop, 0: bandwidth / 4 */
  /* [run] */
  int clock;                         /* fw_clock_mode */
  double duration_s;                 /* time in RUNNING before the controlled stop; 0 = until a signal */
  double period_ms;
  char fault_dump[256];              /* CSV of the flight recorder on a fault ("" = stderr digest) */
  /* [limits] */
  int max_consecutive_misses;
  double stop_ramp_ms;
  int stop_switch_attempts;
  double stop_brake_ms;
  double stop_rest_deg_s;
  double track_pos_err_max_mm;       /* task trajectories: flange position error bound */
  double track_rot_err_max_deg;      /* ... and flange orientation error bound */
  /* [startup] */
  int gravity_cycles;
  int gravity_max_misses;
  bool check_start_pose;
  double start_pose_tol_deg;
  double gravity_check_tol_Nm;
  double torque_safety_factor;
  double torque_inactivity_ms;
  bool gravity_from_measured;
  bool estimate_payload;
  double entry_blend_ms;
  /* [jointN] */
  int sign[JC_NJ];
  double offset_deg[JC_NJ];
  int torque_sign[JC_NJ];
  double kp_1_s2[JC_NJ];
  double kd_1_s[JC_NJ];
  double amplitude_deg[JC_NJ];
  double tau_max_Nm[JC_NJ];
  double tau_rate_Nm_s[JC_NJ];
  double qd_max_deg_s[JC_NJ];
  double q_min_deg[JC_NJ];           /* robot degrees; both +-1e6: off */
  double q_max_deg[JC_NJ];
  double track_err_max_deg[JC_NJ];
  double start_pose_deg[JC_NJ];
  double fric_coulomb_Nm[JC_NJ];
  double fric_viscous_Nms_rad[JC_NJ];
  double gravity_meas_max_dev_Nm[JC_NJ];
  double armature_kgm2[JC_NJ];       /* reflected rotor inertia added to M(q) */
  double qd_soft_deg_s[JC_NJ];       /* speed governor threshold */
  double kd_soft_Nms_rad[JC_NJ];     /* speed governor damping */
  double posture_kv_1_s[JC_NJ];      /* posture_ref inner loop Kv (Table 5.4) */
  double posture_qd_max_deg_s[JC_NJ];/* posture_ref joint-velocity reference clamp */
  /* [lcm] */
  char lcm_url[512];                 /* "none": do not publish */
  /* [rt] */
  int rt_priority;                   /* SCHED_FIFO 1..99, 0 = do not ask */
  int rt_cpu;                        /* -1 = any */
  bool rt_lock_memory;
  bool allow_non_rt;
  /* program, not settings */
  char config_path[256];
  bool help;
  bool print_config;
} fw_options;

/* Exit codes of jaco-fw. */
enum {
  FW_EXIT_OK = 0,        /* stopped on request (duration, signal) in SAFE */
  FW_EXIT_FAULT = 1,     /* ended in FAULT (the reason is printed) */
  FW_EXIT_USAGE = 2,     /* bad option, configuration or value: nothing opened or sent */
  FW_EXIT_SETUP = 3      /* device, LCM or real-time set-up failed: nothing sent */
};

/* Defaults (from jc_config_default, converted to user units). */
void fw_options_default(fw_options *o);

/* Parses argv: --config FILE first, then every option (which override the
 * file). Returns 0, or FW_EXIT_USAGE with the message in err. */
int fw_options_parse(fw_options *o, int argc, char **argv, char *err, size_t err_cap);

/* Builds the core configuration. Returns 0, or FW_EXIT_USAGE with the
 * option named in err (names that the registries do not know, ...). */
int fw_options_to_core(const fw_options *o, jc_config *cfg, char *err, size_t err_cap);

void fw_options_print_help(FILE *f);
void fw_options_print_ini(const fw_options *o, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
