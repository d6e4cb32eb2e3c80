/* jaco-fw options on Linux: the INI file and the command line through the
 * port's strict parser, --help, --print-config, and the device-name check. */
#define _GNU_SOURCE
#include "fw_options_cli.h"

#include <getopt.h>
#include <string.h>
#include <unistd.h>

#include "jaco/port/posix/path.h"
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

enum { OPT_CONFIG = 1000, OPT_HELP, OPT_HELP_ALL, OPT_PRINT_CONFIG, OPT_VERSION, OPT_KEY_BASE = 2000 };

/* A boolean option's value in the next argument: --KEY false as --KEY=false.
 * Taken only when it is a boolean word, so a bare --KEY (true) can stand
 * before anything else. */
static const char *next_bool_word(int argc, char **argv)
{
  bool b;
  return optind < argc && port_cfg_parse_bool(argv[optind], &b) ? argv[optind++] : NULL;
}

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
  static struct option longopts[2 * FW_OPTIONS_N_KEYS + 6];
  static char names[FW_OPTIONS_N_KEYS][64];
  size_t n = 0;
  longopts[n++] = (struct option){"config", required_argument, NULL, OPT_CONFIG};
  longopts[n++] = (struct option){"help", optional_argument, NULL, OPT_HELP};
  longopts[n++] = (struct option){"help-all", no_argument, NULL, OPT_HELP_ALL};
  longopts[n++] = (struct option){"print-config", no_argument, NULL, OPT_PRINT_CONFIG};
  longopts[n++] = (struct option){"version", no_argument, NULL, OPT_VERSION};
  for (size_t i = 0; i < n_keys; i++) {
    const port_cfg_key_t *k = &g_keys[i];
    int has = k->type == PORT_CFG_BOOL ? optional_argument : required_argument;
    port_cfg_option_name(k, names[i], sizeof names[i]);
    longopts[n++] = (struct option){names[i], has, NULL, OPT_KEY_BASE + (int)i};
    if (k->alias && strcmp(k->alias, names[i]) != 0) {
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
      /* Both passes step over the same arguments: a boolean's value word too. */
      const char *value = optarg;
      if (c >= OPT_KEY_BASE && g_keys[c - OPT_KEY_BASE].type == PORT_CFG_BOOL && !value) {
        value = next_bool_word(argc, argv);
      }
      /* --help SECTION: the next argument unless it is an option. */
      if (c == OPT_HELP && !value && optind < argc && argv[optind][0] != '-') {
        value = argv[optind++];
      }
      if (pass == 1) {
        if (c == OPT_CONFIG) {
          snprintf(o->config_path, sizeof o->config_path, "%s", value);
        } else if (c == OPT_HELP) {
          o->help = true;
          snprintf(o->help_section, sizeof o->help_section, "%s", value ? value : "");
        } else if (c == OPT_HELP_ALL) {
          o->help = true;
          o->help_all = true;
        } else if (c == OPT_PRINT_CONFIG) {
          o->print_config = true;
        } else if (c == OPT_VERSION) {
          o->version = true;
        }
        continue;
      }
      if (c >= OPT_KEY_BASE) {
        const port_cfg_key_t *k = &g_keys[c - OPT_KEY_BASE];
        char origin[96];
        snprintf(origin, sizeof origin, "option --%.*s", (int)strcspn(typed + 2, "="), typed + 2);
        if (port_cfg_set(&cfg, k->section, k->key, value ? value : "true", origin) != PORT_OK) {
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
      if (o->help || o->version) {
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

/* One path option: checked with the port's rules, the key and the path named.
 * A kept output made here is listed in made[] (removed if the run is refused). */
enum { PATH_IN = 0, PATH_OUT_KEEP = 1, PATH_OUT_REMOVE = 2 };
static int check_path(const char *key, const char *opt, const char *path, int kind, const char **made, size_t *n_made,
                      char *err, size_t err_cap)
{
  char why[320];
  bool created = false;
  bool ok = kind == PATH_IN ? port_path_check_input(path, why, sizeof why)
            : port_path_check_output(path, kind == PATH_OUT_KEEP ? PORT_PATH_KEEP : PORT_PATH_REMOVE, &created, why,
                                     sizeof why);
  if (created) {
    made[(*n_made)++] = path;
  }
  if (!ok) {
    char msg[1200];
    snprintf(msg, sizeof msg, "%s (--%s) '%s': %s", key, opt, path, why);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  return 0;
}

int fw_options_check_paths(const fw_options *o, char *err, size_t err_cap)
{
  int rc = 0;
  static char lcm_path[512];
  bool lcm_writes = false;
  const char *made[2];
  size_t n_made = 0;
  if (o->tp_replay[0]) {
    rc = check_path("teleop.replay", "teleop-replay", o->tp_replay, PATH_IN, made, &n_made, err, err_cap);
  }
  /* Written only at the end of a run with a fault: a new file is removed again. */
  if (rc == 0 && o->fault_dump[0]) {
    rc = check_path("run.fault_dump", "fault-dump", o->fault_dump, PATH_OUT_REMOVE, made, &n_made, err, err_cap);
  }
  if (rc == 0 && port_path_lcm_file(o->lcm_url, lcm_path, sizeof lcm_path, &lcm_writes)) {
    if (!lcm_writes) {
      char msg[768];
      snprintf(msg, sizeof msg, "lcm.url (--lcm-url) '%s': LCM's file provider reads unless told to write: "
               "add ?mode=w (or ?mode=a)", o->lcm_url);
      set_err(err, err_cap, msg);
      rc = FW_EXIT_USAGE;
    } else {
      /* LCM creates the log at start anyway: kept. */
      rc = check_path("lcm.url", "lcm-url", lcm_path, PATH_OUT_KEEP, made, &n_made, err, err_cap);
    }
  }
  /* The operator bus opens its log at once: kept. */
  if (rc == 0 && o->op_log[0] && strcmp(o->op_can_interface, "none") != 0) {
    rc = check_path("operator.log", "operator-log", o->op_log, PATH_OUT_KEEP, made, &n_made, err, err_cap);
  }
  for (size_t i = 0; rc != 0 && i < n_made; i++) {
    (void)unlink(made[i]);
  }
  return rc;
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

const char *fw_options_version(void)
{
  return JACO_FW_VERSION;
}

/* The options of the short --help: what a first run sets. */
static const char *const k_common[][2] = {
    {"link", "device"}, {"link", "baud"}, {"control", "controller"}, {"control", "trajectory"},
    {"run", "clock"}, {"run", "duration_s"}, {"rt", "allow_non_rt"}, {"lcm", "url"}, {"run", "fault_dump"},
};

static void help_table(fw_options *o, port_cfg_key_t *keys, port_cfg_t *cfg)
{
  fw_options_default(o);
  port_cfg_init(cfg, keys, fw_options_keys(o, keys, FW_OPTIONS_N_KEYS));
}

/* The sections in table order, each once, after prefix; wrapped. */
static void print_sections(const port_cfg_t *cfg, FILE *f, const char *prefix)
{
  size_t col = (size_t)fprintf(f, "%s", prefix);
  const char *last = "";
  for (size_t i = 0; i < cfg->n_keys; i++) {
    const char *s = cfg->keys[i].section;
    if (strcmp(s, last) == 0) {
      continue;
    }
    bool seen = false;
    for (size_t j = 0; j < i && !seen; j++) {
      seen = strcmp(cfg->keys[j].section, s) == 0;
    }
    last = s;
    if (seen) {
      continue;
    }
    if (col + strlen(s) + 1 > 78) {
      col = (size_t)fprintf(f, "\n%*s", (int)strlen(prefix), "");
    }
    col += (size_t)fprintf(f, " %s", s);
  }
  fprintf(f, "\n");
}

static void print_usage_head(FILE *f)
{
  fprintf(f,
          "usage: jaco-fw [--config FILE] [--device PATH|sim:PATH|simsock:PATH] [--controller NAME]\n"
          "               [--trajectory NAME] [--clock realtime|lockstep] [--lcm-url URL] [--SECTION-KEY VALUE ...]\n"
          "       jaco-fw --print-config [options] | --help [SECTION] | --help-all | --version\n\n"
          "Runs the JACO2 arm over its RS-485 bus at 500 Hz: start-up into torque mode,\n"
          "computed-torque control, controlled stop on SIGINT/SIGTERM or after --duration.\n");
}

void fw_options_print_help(FILE *f)
{
  static fw_options o;
  static port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  help_table(&o, keys, &cfg);
  print_usage_head(f);
  fprintf(f,
          "\nOptions: every INI key [section] key is also an option --section-key VALUE (or\n"
          "--section-key=VALUE; underscores as dashes); options override the file. Booleans\n"
          "take true|false|yes|no|on|off|1|0 as the next argument or after '='; a bare\n"
          "--KEY means true, and the next argument is its value only if it is such a word.\n"
          "Output files (--fault-dump, --lcm-url file://...?mode=w, [operator] log, [teleop]\n"
          "record) and input files (--config, [teleop] replay) are checked before anything\n"
          "is opened.\n\n"
          "  --config FILE      INI file (config/jaco-fw.ini: the defaults, annotated)\n"
          "  --print-config     print the effective configuration as INI and exit\n"
          "  --help-all         every option, by INI section\n"
          "  --help SECTION     the options of one section (the sections are below)\n"
          "  --version          print the version and exit\n"
          "\nCommon options (--help-all has the rest):\n");
  for (size_t i = 0; i < sizeof k_common / sizeof k_common[0]; i++) {
    for (size_t k = 0; k < cfg.n_keys; k++) {
      if (strcmp(keys[k].section, k_common[i][0]) == 0 && strcmp(keys[k].key, k_common[i][1]) == 0) {
        port_cfg_print_key(&keys[k], f);
      }
    }
  }
  fprintf(f, "\n");
  print_sections(&cfg, f, "Sections (--help SECTION):");
  fprintf(f,
          "\nExit status: %d stopped on request (duration, signal) in SAFE; %d ended in FAULT;\n"
          "%d bad option, configuration, value or path (nothing opened or sent); %d device, LCM\n"
          "or real-time set-up failed (nothing sent), or this text / --print-config could\n"
          "not be written.\n",
          FW_EXIT_OK, FW_EXIT_FAULT, FW_EXIT_USAGE, FW_EXIT_SETUP);
}

void fw_options_print_help_all(FILE *f)
{
  static fw_options o;
  static port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  help_table(&o, keys, &cfg);
  print_usage_head(f);
  fprintf(f, "\nEvery option, by INI section ([section] key = value in the file; jaco-fw --help\n"
             "has the forms of the values and the exit status).\n\n"
             "  --config FILE  INI file;  --print-config  the effective configuration as INI\n");
  port_cfg_print_help(&cfg, f);
}

int fw_options_print_help_section(const char *section, FILE *f, char *err, size_t err_cap)
{
  static fw_options o;
  static port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  help_table(&o, keys, &cfg);
  /* Counted first: an unknown section prints nothing on stdout. */
  size_t n = 0;
  for (size_t k = 0; k < cfg.n_keys; k++) {
    n += strcmp(keys[k].section, section) == 0;
  }
  if (n == 0) {
    char msg[256];
    snprintf(msg, sizeof msg, "--help %s: no such section (jaco-fw --help lists them)", section);
    set_err(err, err_cap, msg);
    return FW_EXIT_USAGE;
  }
  fprintf(f, "jaco-fw: the options of [%s] (as INI keys: [%s] key = value)\n", section, section);
  (void)port_cfg_print_help_section(&cfg, section, f);
  return 0;
}

void fw_options_print_ini(const fw_options *o, FILE *f)
{
  fw_options copy = *o;
  port_cfg_key_t keys[FW_OPTIONS_N_KEYS];
  port_cfg_t cfg;
  port_cfg_init(&cfg, keys, fw_options_keys(&copy, keys, FW_OPTIONS_N_KEYS));
  port_cfg_print_ini(&cfg, f);
}
