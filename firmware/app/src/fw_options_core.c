/* jaco-fw options on every target: defaults and the conversion into
 * jc_config, expanded from the table (fw_options_table.h). */
#include "fw_options.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jaco/core_math.h"

#define RAD2DEG JC_RAD2DEG /* options in degrees, the core in rad */

/* Counts written in 2 ms cycles (the actuators' documented 500 Hz) into cycles
 * of the configured period, rounded up: 5 misses at 2 ms are 10 at 1 ms. */
#define FW_REF_PERIOD_S 0.002
static uint32_t cycles_at_period(double n_2ms, double period_s)
{
  const double n = ceil(n_2ms * FW_REF_PERIOD_S / period_s - 1e-9);
  return n < 0.0 ? 0u : (uint32_t)n;
}

/* How a value is stored (text is copied). */
#define FW_PUT_DBL(dst, v) (dst) = (v)
#define FW_PUT_INT(dst, v) (dst) = (v)
#define FW_PUT_U32(dst, v) (dst) = (v)
#define FW_PUT_BOOL(dst, v) (dst) = (v)
#define FW_PUT_NAMES(dst, v) (dst) = (v)
#define FW_PUT_TEXT(dst, v) snprintf((dst), sizeof(dst), "%s", (v))

/* Defaults of the core's settings: jc_config_default converted back into the
 * units of the keys (the inverse of FW_TO_CORE_* below). */
#define FW_DEFAULT_APP(type, dst, core, def) FW_PUT_##type(dst, def);
#define FW_DEFAULT_DERIVED(type, dst, core, def)
#define FW_DEFAULT_SAME(type, dst, core, def) FW_PUT_##type(dst, core);
#define FW_DEFAULT_DEG(type, dst, core, def) (dst) = (core) * RAD2DEG;
#define FW_DEFAULT_MM(type, dst, core, def) (dst) = (core) * 1e3;
#define FW_DEFAULT_MS_NS(type, dst, core, def) (dst) = (double)(core) / 1e6;
#define FW_DEFAULT_US_NS(type, dst, core, def) (dst) = (double)(core) / 1e3;
#define FW_DEFAULT_PER_CYCLE(type, dst, core, def) (dst) = (core) / period_s;
#define FW_DEFAULT_FLAG_WORD(type, dst, core, def) (dst) = (core) == RS_REPLY_FLAG_NONE ? -1 : (int)(core);
#define FW_DEFAULT_PLAN_CMD(type, dst, core, def) (dst) = (core) == RS_CMD_GET_POSITION_COMMAND_ALL_VALUES ? 1 : 0;
#define FW_DEFAULT_CYCLES_2MS(type, dst, core, def) (dst) = (int)((double)(core) * period_s / FW_REF_PERIOD_S + 0.5);

/* A float32 core value shown as the decimal it was written as (0.02, not 0.0199999996). */
#define FW_DEFAULT_F32(type, dst, core, def) (dst) = f32_decimal(core);

static double f32_decimal(float v)
{
  char b[32];
  snprintf(b, sizeof b, "%.7g", (double)v);
  return strtod(b, NULL);
}

static void format_six_u8(char *out, size_t cap, const uint8_t v[JC_TP_NAXES])
{
  snprintf(out, cap, "%u,%u,%u,%u,%u,%u", (unsigned)v[0], (unsigned)v[1], (unsigned)v[2], (unsigned)v[3],
           (unsigned)v[4], (unsigned)v[5]);
}

static void format_six_i8(char *out, size_t cap, const int8_t v[JC_TP_NAXES])
{
  snprintf(out, cap, "%d,%d,%d,%d,%d,%d", v[0], v[1], v[2], v[3], v[4], v[5]);
}

/* Six comma-separated integers (blanks allowed around them), nothing else. */
static bool parse_six(const char *text, long out[JC_TP_NAXES])
{
  const char *p = text;
  for (unsigned i = 0; i < JC_TP_NAXES; i++) {
    char *end;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0') return false;
    out[i] = strtol(p, &end, 10);
    if (end == p) return false;
    p = end;
    while (*p == ' ' || *p == '\t') p++;
    if (i + 1u < JC_TP_NAXES) {
      if (*p != ',') return false;
      p++;
    }
  }
  return *p == '\0';
}

void fw_options_default(fw_options *o)
{
  jc_config c;
  jc_config_default(&c);
  memset(o, 0, sizeof *o);
  const double period_s = (double)c.period_ns / 1e9;
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) \
  FW_DEFAULT_##conv(type, o->field, c.core, def)
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) \
  FW_DEFAULT_##conv(type, o->field[i], c.core[i], def)
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) \
  FW_DEFAULT_##conv(type, o->field[j], c.core[j], def)
#define FW_AXES_BEGIN for (int i = 0; i < 3; i++) {
#define FW_AXES_END }
#define FW_JOINTS_BEGIN for (int j = 0; j < JC_NJ; j++) {
#define FW_JOINTS_END }
#include "fw_options_table.h"
  /* DERIVED: the core's speed governor is on when any of its dampings is. */
  o->speed_limiter = false;
  for (int j = 0; j < JC_NJ; j++) {
    o->speed_limiter = o->speed_limiter || c.gains.jt_kd_soft_Nms_rad[j] > 0.0;
  }
  /* DERIVED: eq 6.2's map and signs as text, the fingers by the trajectory. */
  format_six_u8(o->tp_map, sizeof o->tp_map, c.teleop.map);
  format_six_i8(o->tp_sign, sizeof o->tp_sign, c.teleop.sign);
  o->tp_fingers = FW_TP_FINGERS_AUTO;
}

static void set_err(char *err, size_t cap, const char *msg)
{
  if (err && cap) {
    snprintf(err, cap, "%s", msg);
  }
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

/* [teleop]: the map and signs of eq 6.2 from their text, the fingers, and every check
 * of jc_tp_cfg_check with the key it is about named. */
static int teleop_convert(const fw_options *o, jc_config *c, char *err, size_t err_cap)
{
  char msg[256];
  long v[JC_TP_NAXES];
  unsigned seen = 0u;
  bool ok = parse_six(o->tp_map, v);
  for (unsigned i = 0; ok && i < JC_TP_NAXES; i++) {
    ok = v[i] >= 0 && v[i] < (long)JC_TP_NAXES && (seen & (1u << v[i])) == 0u;
    if (ok) {
      seen |= 1u << v[i];
      c->teleop.map[i] = (uint8_t)v[i];
    }
  }
  if (!ok) {
    snprintf(msg, sizeof msg, "teleop.map (--teleop-map): '%s' is not a permutation of 0..5 (six device axes "
             "0..5 = x y z rx ry rz for vx vy vz wx wy wz, comma-separated; eq 6.2 is 0,2,1,3,5,4)", o->tp_map);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  ok = parse_six(o->tp_sign, v);
  for (unsigned i = 0; ok && i < JC_TP_NAXES; i++) {
    ok = v[i] == 1 || v[i] == -1;
    if (ok) c->teleop.sign[i] = (int8_t)v[i];
  }
  if (!ok) {
    snprintf(msg, sizeof msg, "teleop.sign (--teleop-sign): '%s' must be six comma-separated 1 or -1", o->tp_sign);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  static const char *const axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; i++) {
    if (!(o->tp_box_min_m[i] < o->tp_box_max_m[i])) {
      snprintf(msg, sizeof msg, "teleop.box_min_%s_m (--teleop-box-min-%s-m) %g must be below teleop.box_max_%s_m %g",
               axis[i], axis[i], o->tp_box_min_m[i], axis[i], o->tp_box_max_m[i]);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  }
  if (o->tp_finger_sign == 0) {
    set_err(err, err_cap, "teleop.finger_sign (--teleop-finger-sign) must be 1 or -1");
    return FW_EXIT_USAGE;
  }
  if (!(o->tp_finger_min_deg < o->tp_finger_max_deg)) {
    snprintf(msg, sizeof msg, "teleop.finger_min_deg (--teleop-finger-min-deg) %g must be below teleop.finger_max_deg %g",
             o->tp_finger_min_deg, o->tp_finger_max_deg);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  if (o->tp_button_fingers == o->tp_button_mode) {
    snprintf(msg, sizeof msg, "teleop.button_mode (--teleop-button-mode) %d is teleop.button_fingers too: "
             "Fig 6.4 needs two buttons", o->tp_button_mode);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  if (jc_tp_cfg_check(&c->teleop) != JC_CTRL_OK) {
    set_err(err, err_cap, "[teleop]: the teleoperation settings are rejected by the core (jc_tp_cfg_check)");
    return FW_EXIT_USAGE;
  }
  c->fingers = o->tp_fingers == FW_TP_FINGERS_ON ||
               (o->tp_fingers == FW_TP_FINGERS_AUTO && strcmp(o->trajectory, "teleop") == 0);
  return 0;
}

/* Into the core's units (the inverse of FW_DEFAULT_* above). */
#define FW_TO_CORE_APP(type, core, v)
#define FW_TO_CORE_DERIVED(type, core, v)
#define FW_TO_CORE_SAME(type, core, v) FW_PUT_##type(core, v);
#define FW_TO_CORE_DEG(type, core, v) (core) = (v) / RAD2DEG;
#define FW_TO_CORE_MM(type, core, v) (core) = (v) / 1e3;
#define FW_TO_CORE_MS_NS(type, core, v) (core) = (int64_t)llround((v) * 1e6);
#define FW_TO_CORE_US_NS(type, core, v) (core) = (int64_t)llround((v) * 1e3);
#define FW_TO_CORE_PER_CYCLE(type, core, v) (core) = (v) * period_s;
#define FW_TO_CORE_F32(type, core, v) (core) = (float)(v);
#define FW_TO_CORE_FLAG_WORD(type, core, v) (core) = (v) < 0 ? (uint8_t)RS_REPLY_FLAG_NONE : (uint8_t)(v);
#define FW_TO_CORE_PLAN_CMD(type, core, v) \
  (core) = (v) == 1 ? (uint16_t)RS_CMD_GET_POSITION_COMMAND_ALL_VALUES : (uint16_t)RS_CMD_SEND_POSITION_AND_TORQUE_COMMAND;
#define FW_TO_CORE_CYCLES_2MS(type, core, v) (core) = cycles_at_period((double)(v), period_s);

int fw_options_convert(const fw_options *o, jc_config *c, char *err, size_t err_cap)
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
  if (jc_trajectory_find(o->trajectory) == NULL && strcmp(o->trajectory, "teleop") != 0) {
    size_t len = (size_t)snprintf(msg, sizeof msg, "control.trajectory (--trajectory): '%s' is not one of", o->trajectory);
    for (size_t i = 0; i < jc_trajectory_count() && len < sizeof msg; i++) {
      len += (size_t)snprintf(msg + len, sizeof msg - len, " %s", jc_trajectory_at(i)->name);
    }
    if (len < sizeof msg) snprintf(msg + len, sizeof msg - len, " teleop");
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
  /* Every row with a core field, converted (the table's conv column). */
  const double period_s = o->period_ms / 1e3;
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) \
  FW_TO_CORE_##conv(type, c->core, o->field)
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) \
  FW_TO_CORE_##conv(type, c->core[i], o->field[i])
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) \
  FW_TO_CORE_##conv(type, c->core[j], o->field[j])
#define FW_AXES_BEGIN for (int i = 0; i < 3; i++) {
#define FW_AXES_END }
#define FW_JOINTS_BEGIN for (int j = 0; j < JC_NJ; j++) {
#define FW_JOINTS_END }
#include "fw_options_table.h"

  /* What no single key decides. */
  double rt_ms = o->reply_timeout_ms > 0.0 ? o->reply_timeout_ms
                 : (o->clock == FW_CLOCK_LOCKSTEP ? 100.0 : 0.9 * o->period_ms);
  c->reply_timeout_ns = (int64_t)llround(rt_ms * 1e6);
  if (o->clock == FW_CLOCK_LOCKSTEP && c->startup_timeout_ns < c->reply_timeout_ns) {
    c->startup_timeout_ns = c->reply_timeout_ns;
  }
  for (int j = 0; j < JC_NJ; j++) {
    c->torque_safety_max_Nm[j] = (float)o->tau_max_Nm[j];  /* 0x208 follows the limit */
    /* Speed limiter off is kd = 0: the governor's law is then exactly zero. */
    if (!o->speed_limiter) {
      c->gains.jt_kd_soft_Nms_rad[j] = 0.0;
    }
  }
  if (jc_config_set_position_limits_robot_deg(c, o->q_min_deg, o->q_max_deg) != JC_RT_OK) {
    set_err(err, err_cap, "[jointN] q_min_deg/q_max_deg rejected");
    return FW_EXIT_USAGE;
  }
  c->gains.period_s = period_s;  /* what the integrals and the designs assume */
  const int tp = teleop_convert(o, c, err, err_cap);
  if (tp != 0) {
    return tp;
  }
  return design_gains(o, c, err, err_cap);
}
