/* jaco-fw options on Linux: the INI file and the command line through the
 * port's strict parser, --help, --print-config, and the device-name check. */
#define _GNU_SOURCE
#include "fw_options_cli.h"

#include <getopt.h>
#include <string.h>

#include "jaco/port/posix/simlink.h"

static const char *const k_framing[] = {"raw", "framed", NULL};
static const char *const k_clock[] = {"realtime", "lockstep", NULL};
static const char *const k_vel[] = {"actuator", "finite_diff", NULL};
/* Index order of [plan] command (PLAN_CMD below). */
static const char *const k_plan_cmd[] = {"0x200", "0x14", NULL};
/* In the order of jc_model_scalar_t. */
static const char *const k_model_scalar[] = {"double", "float", "fixed", NULL};

/* In the order of the core's enums (jc_startup_profile, jc_test_torque, jc_test_word1). */
static const char *const k_profile[] = {"abr2019", "validate", NULL};
static const char *const k_test_torque[] = {"hold", "zero", NULL};
static const char *const k_test_word1[] = {"off", "int", NULL};
/* [teleop]: source in the order of fw_tp_source (fw_teleop.h), start_mode in the order of
 * jc_tp_mode, fingers in the order fw_options_core.c reads it. */
static const char *const k_tp_source[] = {"spnav", "pendant", "replay", NULL};
static const char *const k_tp_start_mode[] = {"free", "translation", "rotation", NULL};
static const char *const k_tp_fingers[] = {"auto", "on", "off", NULL};

/* ------------------------------------------------------------------ table */

/* Per type: range, names and size as the port's key table wants them. */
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

/* The simulation link's name is checked here, so that a bad one is a usage
 * error (nothing opened) like every other bad value; the rest is every
 * target's (fw_options_core.c). */
int fw_options_to_core(const fw_options *o, jc_config *c, char *err, size_t err_cap)
{
  char msg[256];
  if (port_simlink_is_name(o->device)) {
    char why[160];
    if (port_simlink_check_name(o->device, why, sizeof why) != PORT_OK) {
      snprintf(msg, sizeof msg, "link.device (--device): %s", why);
      set_err(err, err_cap, msg);
      return FW_EXIT_USAGE;
    }
  }
  return fw_options_convert(o, c, err, err_cap);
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
