/* jaco-fw options on Linux: reading them (the INI file and the command line,
 * through the port's strict parser, jaco/port/config.h), --help and
 * --print-config. The settings themselves, their defaults and the conversion
 * into jc_config are every target's: fw_options.h.
 * Precedence: defaults < --config FILE < options.
 */
#ifndef JACO_FW_OPTIONS_CLI_H
#define JACO_FW_OPTIONS_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "fw_options.h"
#include "jaco/port/config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Parses argv: --config FILE first, then every option (which override the
 * file). Returns 0, or FW_EXIT_USAGE with the message in err. */
int fw_options_parse(fw_options *o, int argc, char **argv, char *err, size_t err_cap);

/* --help: the common options, the forms of the values, the sections, the
 * exit status (short). --help-all: every key by section, each name once.
 * --help SECTION: one section's keys; FW_EXIT_USAGE (nothing printed, the
 * message in err) for a section there is none of. */
void fw_options_print_help(FILE *f);
void fw_options_print_help_all(FILE *f);
int fw_options_print_help_section(const char *section, FILE *f, char *err, size_t err_cap);

/* Every path of o checked before anything is opened (jaco/port/posix/path.h):
 * the outputs (lcm.url's file:// log, kept: LCM creates it at start;
 * run.fault_dump, a new file removed again: it is written only on a fault;
 * operator.log, kept) and the inputs (teleop.replay: a readable regular file;
 * --config is checked as it is read). teleop.record is fw_teleop_check's.
 * Returns 0, or FW_EXIT_USAGE with the key, option and path named in err. */
int fw_options_check_paths(const fw_options *o, char *err, size_t err_cap);
void fw_options_print_ini(const fw_options *o, FILE *f);

/* The project's version (--version). */
const char *fw_options_version(void);

/* The key table of o, in table order: keys[i].dst points into o. Fills at
 * most cap entries and returns FW_OPTIONS_N_KEYS. */
size_t fw_options_keys(fw_options *o, port_cfg_key_t *keys, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
