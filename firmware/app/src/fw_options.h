/* jaco-fw options: every setting of the program, its defaults and the
 * conversion into jc_config, on every target.
 *
 * One table (fw_options_table.h) describes each setting once: this struct,
 * the defaults, the INI keys and long options, --help, --print-config and the
 * conversion into jc_config are all expanded from it. User-facing units are
 * the ones people write down: robot degrees, deg/s, Nm, Nm/s, ms;
 * fw_options_to_core() converts into jc_config (DH rad, rad/s, Nm per cycle,
 * ns). The values stay here in those units, so --print-config gives back
 * exactly what was read.
 *
 * Plain C11 with snprintf and <math.h>: no file, no OS, so it compiles for
 * the MCU too, where the settings come compiled in (fw_config_builtin.h, made
 * by jaco-fw-config-gen). Reading them (INI file, command line, --help,
 * --print-config) is the Linux side's, fw_options_cli.h, which this header
 * includes where it is built (JACO_FW_OPTIONS_CLI, set by jaco_fw_options).
 */
#ifndef JACO_FW_OPTIONS_H
#define JACO_FW_OPTIONS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/arm.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { FW_CLOCK_REALTIME = 0, FW_CLOCK_LOCKSTEP = 1 } fw_clock_mode;
/* [teleop] fingers (auto: on exactly with --trajectory teleop) and source. */
typedef enum { FW_TP_FINGERS_AUTO = 0, FW_TP_FINGERS_ON = 1, FW_TP_FINGERS_OFF = 2 } fw_tp_fingers_mode;
typedef enum { FW_TP_SOURCE_SPNAV = 0, FW_TP_SOURCE_PENDANT = 1, FW_TP_SOURCE_REPLAY = 2 } fw_tp_source;

/* Every setting, in the units of its key (fw_options_table.h): scalars, [3]
 * per task axis (x y z), [JC_NJ] per joint. */
#define FW_DECL_DBL(field, n, hi) double field n;
#define FW_DECL_INT(field, n, hi) int field n;
#define FW_DECL_U32(field, n, hi) uint32_t field n;
#define FW_DECL_BOOL(field, n, hi) bool field n;
#define FW_DECL_NAMES(field, n, hi) int field n; /* index into the key's names */
#define FW_DECL_TEXT(field, n, hi) char field n[hi];

typedef struct fw_options {
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) FW_DECL_##type(field, , hi)
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) \
  FW_DECL_##type(field, [3], hi)
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) FW_DECL_##type(field, [JC_NJ], hi)
#include "fw_options_table.h"
  /* program, not settings */
  char config_path[256];
  bool help;              /* --help, --help SECTION or --help-all */
  bool help_all;
  char help_section[32];  /* --help SECTION */
  bool print_config;
  bool version;
} fw_options;

#undef FW_DECL_DBL
#undef FW_DECL_INT
#undef FW_DECL_U32
#undef FW_DECL_BOOL
#undef FW_DECL_NAMES
#undef FW_DECL_TEXT

/* Number of INI keys (= long options besides the aliases and --config, --help,
 * --print-config), counted from the table. */
enum {
  FW_OPTIONS_N_KEYS = 0
#define FW_KEY(type, section, key, alias, field, conv, core, lo, hi, def, help) +1
#define FW_AXIS(type, section, key_pre, key_post, field, conv, core, lo, hi, def, help) +3
#define FW_JOINT(type, key, field, conv, core, lo, hi, def, help) +JC_NJ
#include "fw_options_table.h"
};

/* Exit codes of jaco-fw. */
enum {
  FW_EXIT_OK = 0,        /* stopped on request (duration, signal) in SAFE */
  FW_EXIT_FAULT = 1,     /* ended in FAULT (the reason is printed) */
  FW_EXIT_USAGE = 2,     /* bad option, configuration or value: nothing opened or sent */
  FW_EXIT_SETUP = 3      /* device, LCM or real-time set-up failed: nothing sent; or the
                          * output of --help / --print-config could not be written */
};

/* Defaults: the core's (jc_config_default) in the units of the keys, and the
 * program's own from the table. */
void fw_options_default(fw_options *o);

/* Builds the core configuration. Returns 0, or FW_EXIT_USAGE with the
 * option named in err (names that the registries do not know, ...).
 * Each target links one definition: Linux's (fw_options_cli.c) first checks the
 * simulation-link names of link.device, the MCU's (fw_options_mcu.c) has no
 * device name to check; both are fw_options_convert after that. */
int fw_options_to_core(const fw_options *o, jc_config *cfg, char *err, size_t err_cap);

/* Every check and conversion of fw_options_to_core but the port's own check
 * of link.device. */
int fw_options_convert(const fw_options *o, jc_config *cfg, char *err, size_t err_cap);

#ifdef __cplusplus
}
#endif

#ifdef JACO_FW_OPTIONS_CLI
#include "fw_options_cli.h"
#endif
#endif
