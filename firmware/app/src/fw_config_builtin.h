/* The configuration compiled into an MCU image (it has no file system).
 *
 * jaco-fw-config-gen writes the C file that defines both, from jaco-fw's own
 * options (--config FILE and overrides), after jaco-fw's checks; the build
 * runs it (cmake/JacoMcuConfig.cmake), so a bad INI file fails the build. */
#ifndef JACO_FW_CONFIG_BUILTIN_H
#define JACO_FW_CONFIG_BUILTIN_H

#include "fw_options.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Every setting as jaco-fw would have parsed it (doubles bit for bit);
 * fw_options_to_core() turns it into the runtime's jc_config. */
extern const fw_options fw_config_builtin;

/* jaco-fw --print-config of that configuration, NUL-terminated: the INI text
 * the MCU shows at start-up. */
extern const char fw_config_builtin_ini[];

/* The jaco-fw options it was made from, on one line ("--config FILE
 * --controller NAME ..."), for the start-up log. */
extern const char fw_config_builtin_source[];

#ifdef __cplusplus
}
#endif
#endif
