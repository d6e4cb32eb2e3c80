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

void fw_options_print_help(FILE *f);
void fw_options_print_ini(const fw_options *o, FILE *f);

/* The key table of o, in table order: keys[i].dst points into o. Fills at
 * most cap entries and returns FW_OPTIONS_N_KEYS. */
size_t fw_options_keys(fw_options *o, port_cfg_key_t *keys, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
