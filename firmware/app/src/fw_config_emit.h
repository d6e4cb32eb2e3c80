/* jaco-fw-config-gen's output: a C file defining fw_config_builtin,
 * fw_config_builtin_ini and fw_config_builtin_source (fw_config_builtin.h)
 * for one configuration. */
#ifndef JACO_FW_CONFIG_EMIT_H
#define JACO_FW_CONFIG_EMIT_H

#include <stdio.h>

#include "fw_options.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Writes the C file for o to f: every field of o exactly (doubles as hex
 * floats), ini as the text of fw_config_builtin_ini, and the n_args
 * arguments it came from as fw_config_builtin_source and in the comment. Returns 0, or -1 when f
 * reports a write error. */
int fw_config_emit(FILE *f, const fw_options *o, const char *ini, const char *const *args, int n_args);

#ifdef __cplusplus
}
#endif
#endif
