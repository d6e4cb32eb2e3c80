/* Linux port: SIGINT/SIGTERM request a controlled stop.
 * The handler only stores to a lock-free atomic flag (async-signal-safe); the
 * cycle polls it and runs the stop sequence itself, so an arm is never left in
 * torque mode because a signal cut the program short. */
#ifndef JACO_PORT_SIGNALS_H
#define JACO_PORT_SIGNALS_H

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Installs the handlers for SIGINT and SIGTERM (and ignores SIGPIPE, so a closed
 * bus or log surfaces as an error code rather than killing the process). */
port_status_t port_signal_install(void);

/* Non-zero once SIGINT or SIGTERM arrived; the value is the signal number. */
int port_signal_stop_requested(void);

/* How many stop signals arrived (a second Ctrl-C does not skip the ramp-down). */
int port_signal_count(void);

#ifdef __cplusplus
}
#endif
#endif
