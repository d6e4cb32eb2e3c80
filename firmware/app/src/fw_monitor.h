/* jaco-fw --monitor: the read-only bus monitor on Linux.
 *
 * Discovery and 0x01 polls through the core's monitor runtime (every write
 * behind its allow-list guard), printed on stdout and published on LCM; never
 * torque mode, no real-time scheduling needed. docs/bringup.md documents the
 * output. */
#ifndef JACO_FW_MONITOR_H
#define JACO_FW_MONITOR_H

#include "fw_options.h"
#include "jaco/runtime.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Runs the monitor with the parsed options and their core configuration (its
 * period becomes the poll period). Returns the program's exit code: OK after
 * the duration or a signal in SAFE, FAULT (discovery failed, a refused write),
 * USAGE, SETUP. */
int fw_monitor_run(const fw_options *o, jc_config *cfg);

#ifdef __cplusplus
}
#endif
#endif
