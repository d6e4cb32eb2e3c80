/* Port contract: the stop input, an operator's request for a controlled stop.
 *
 * The request is only recorded; the cycle polls it and runs the stop
 * sequence itself, so the arm is never left in torque mode because the
 * program was cut short. Linux: SIGINT and SIGTERM (the handler stores to an
 * async-signal-safe flag). */
#ifndef JACO_PORT_STOP_H
#define JACO_PORT_STOP_H

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Arms the stop input (Linux: installs the SIGINT/SIGTERM handlers and ignores
 * SIGPIPE, so a closed bus or log surfaces as an error code rather than ending
 * the process). Start-up thread, once, before the cycle starts. */
port_status_t port_stop_install(void);

/* Non-zero once a stop was requested; the value names the source (Linux: the
 * signal number). Any thread, the cycle included; never blocks. */
int port_stop_requested(void);

/* How many stop requests arrived (a second Ctrl-C does not skip the
 * ramp-down). Any thread; never blocks. */
int port_stop_count(void);

#ifdef __cplusplus
}
#endif
#endif
