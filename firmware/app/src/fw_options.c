#define _GNU_SOURCE
#include "fw_options.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "jaco/core_math.h"
#include "jaco/port/posix/simlink.h"

#define RAD2DEG JC_RAD2DEG /* options in degrees, the core in rad */

static const char *const k_framing[] = {"raw", "framed", NULL};
static const char *const k_clock[] = {"realtime", "lockstep", NULL};
static const char *const k_vel[] = {"actuator", "finite_diff", NULL};
/* Index order of [plan] command (PLAN_CMD below). */
static const char *const k_plan_cmd[] = {"0x200", "0x14", NULL};
/* In the order of jc_model_scalar_t. */
static const char *const k_model_scalar[] = {"double", "float", "fixed", NULL};

/* Counts written in 2 ms cycles (the actuators' documented 500 Hz) into cycles
 * of the configured period, rounded up: 5 misses at 2 ms are 10 at 1 ms. */
#define FW_REF_PERIOD_S 0.002
static uint32_t cycles_at_period(double n_2ms, double period_s)
{
  const double n = ceil(n_2ms * FW_REF_PERIOD_S / period_s - 1e-9);
  return n < 0.0 ? 0u : (uint32_t)n;
}

/* In the order of the core's enums (jc_startup_profile, jc_test_torque, jc_test_word1). */
static const char *const k_profile[] = {"abr2019", "validate", NULL};
static const char *const k_test_torque[] = {"hold", "zero", NULL};
static const char *const k_test_word1[] = {"off", "int", NULL};

/* ------------------------------------------------------------------ table */

/* Per type: range, names and size as the port's key table wants them, and how
 * a value is stored (text is copied). */
#define FW_PORT_DBL PORT_CFG_DOUBLE
#define FW_PORT_INT PORT_CFG_INT
#define FW_PORT_U32 PORT_CFG_UINT32
#define FW_PORT_BOOL PORT_CFG_BOOL
#define FW_PORT_NAMES PORT_CFG_ENUM
#define FW_PORT_TEXT PORT_CFG_STRING
#define FW_LO_DBL(lo) (lo)
#define FW_LO_INT(lo) (lo)
#define FW_LO_U32(lo) (lo)
#define FW_LO_BOOL(lo) 0
#define FW_LO_NAMES(lo) 0
#define FW_LO_TEXT(lo) (lo)
#define FW_HI_DBL(hi) (hi)
#define FW_HI_INT(hi) (hi)
#define FW_HI_U32(hi) (hi)
#define FW_HI_BOOL(hi) 0
#define FW_HI_NAMES(hi) 0
#define FW_HI_TEXT(hi) 0
#define FW_LIST_DBL(hi) NULL
#define FW_LIST_INT(hi) NULL
#define FW_LIST_U32(hi) NULL
#define FW_LIST_BOOL(hi) NULL
#define FW_LIST_NAMES(hi) (hi)
#define FW_LIST_TEXT(hi) NULL
#define FW_CAP_DBL(v) 0
#define FW_CAP_INT(v) 0
#define FW_CAP_U32(v) 0
#define FW_CAP_BOOL(v) 0
#define FW_CAP_NAMES(v) 0
#define FW_CAP_TEXT(v) sizeof(v)
#define FW_PUT_DBL(dst, v) (dst) = (v)
#define FW_PUT_INT(dst, v) (dst) = (v)
#define FW_PUT_U32(dst, v) (dst) = (v)
#define FW_PUT_BOOL(dst, v) (dst) = (v)
#define FW_PUT_NAMES(dst, v) (dst) = (v)
#define FW_PUT_TEXT(dst, v) snprintf((dst), sizeof(dst), "%s", (v))

/* Key names of the per-axis rows and the joint sections. */
#define FW_AXIS_KEY(pre, post) ((const char *const[3]){pre "x" post, pre "y" post, pre "z" post})
static const char *const k_joint_sections[JC_NJ] = {"joint1", "joint2", "joint3",
                                                    "joint4", "joint5", "joint6"};

_Static_assert(FW_OPTIONS_N_KEYS <= PORT_CFG_MAX_KEYS, "more keys than the port's parser takes");

size_t fw_options_keys(fw_options *o, port_cfg_key_t *keys, size_t cap)
{
  size_t n = 0;
#define FW_ADD(type, section, key, alias, dst, lo, hi, help)                                        \
  do {                                                                                             \
    if (n < cap) {                                                                                 \
      keys[n] = (port_cfg_key_t){section, key, alias, FW_PORT_##type, FW_LO_##type(lo),            \
                                 FW_HI_##type(hi), &(dst), FW_CAP_##type(dst), FW_LIST_##type(hi), \
                                 help};                                                            \
    }                                                                                              \
    n++;                                                                                           \
  } while (0);
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) \
  FW_ADD(type, section, key, alias, o->field, lo, hi, help)
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) \
  FW_ADD(type, section, FW_AXIS_KEY(key_pre, key_post)[i], NULL, o->field[i], lo, hi, help)
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) \
  FW_ADD(type, k_joint_sections[j], key, NULL, o->field[j], lo, hi, help)
#define FW_AXES_BEGIN for (int i = 0; i < 3; i++) {
#define FW_AXES_END }
#define FW_JOINTS_BEGIN for (int j = 0; j < JC_NJ; j++) {
#define FW_JOINTS_END }
#include "fw_options_table.h"
#undef FW_ADD
  return n;
}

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
}

/* ------------------------------------------------------------------ parse */

/* The key table of the options being parsed (it points into them). */
static port_cfg_key_t g_keys[FW_OPTIONS_N_KEYS];

static void set_err(char *err, size_t cap, const char *msg)
{
  if (err && cap) {
    snprintf(err, cap, "%s", msg);
  }
}

enum { OPT_CONFIG = 1000, OPT_HELP, OPT_PRINT_CONFIG, OPT_KEY_BASE = 2000 };

int fw_options_parse(fw_options *o, int argc, char **argv, char *err, size_t err_cap)
{
  size_t n_keys = fw_options_keys(o, g_keys, FW_OPTIONS_N_KEYS);
  port_cfg_t cfg;
  if (port_cfg_init(&cfg, g_keys, n_keys) != PORT_OK) {
    set_err(err, err_cap, "internal: option table too large");
    return FW_EXIT_USAGE;
  }
  /* Long options: every key as --section-key, plus its alias. Names live in
   * a static pool (the program parses once, before start-up). */
  static struct option longopts[2 * FW_OPTIONS_N_KEYS + 4];
  static char names[FW_OPTIONS_N_KEYS][64];
  size_t n = 0;
  longopts[n++] = (struct option){"config", required_argument, NULL, OPT_CONFIG};
  longopts[n++] = (struct option){"help", no_argument, NULL, OPT_HELP};
  longopts[n++] = (struct option){"print-config", no_argument, NULL, OPT_PRINT_CONFIG};
  for (size_t i = 0; i < n_keys; i++) {
    const port_cfg_key_t *k = &g_keys[i];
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
        const port_cfg_key_t *k = &g_keys[c - OPT_KEY_BASE];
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

int fw_options_to_core(const fw_options *o, jc_config *c, char *err, size_t err_cap)
{
  char msg[256];
  jc_config_default(c);
  /* The simulation link's name is checked here, so that a bad one is a usage
   * error (nothing opened) like every other bad value. */
  if (port_simlink_is_name(o->device)) {
    char why[160];
    if (port_simlink_check_name(o->device, why, sizeof why) != PORT_OK) {
      snprintf(msg, sizeof msg, "link.device (--device): %s", why);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  }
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
  return design_gains(o, c, err, err_cap);
}

void fw_options_print_help(FILE *f)
{
  fw_options o;
  fw_options_default(&o);
  port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  port_cfg_init(&cfg, keys, fw_options_keys(&o, keys, FW_OPTIONS_N_KEYS));
  fprintf(f,
          "usage: jaco-fw [--config FILE] [--device PATH|sim:PATH|simsock:PATH] [--baud N] [--framing raw|framed]\n"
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
  port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  port_cfg_init(&cfg, keys, fw_options_keys(&copy, keys, FW_OPTIONS_N_KEYS));
  port_cfg_print_ini(&cfg, f);
}
