/* Every jc_config field the option table sets, one line each ("name bits"),
 * for comparing the conversion on two targets: the struct's layout differs
 * between x86-64 and Cortex-M, the printed bits must not. */
#ifndef JACO_FW_CONFIG_DUMP_H
#define JACO_FW_CONFIG_DUMP_H

#include "fw_options.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Prints to stdout: fw_options_to_core of o (or its error), the runtime's
 * verdict on it (jc_runtime_init on an unopened link), every converted field
 * (doubles and floats as their bit patterns) and the size and FNV-1a hash of
 * ini. Returns 0 when both accepted it. */
int fw_config_dump(const fw_options *o, const char *ini);

#ifdef __cplusplus
}
#endif
#endif
