/* Linux port, private: the simulation link behind port_bus (jaco/port/bus.h)
 * for simulation-only runs, without the tty layer.
 *
 * A bus named "sim:PATH" is a connected Unix-domain stream socket to
 * jaco-hostsim --link sim:PATH (socketpair semantics: a reliable byte stream
 * in both directions, the same bytes and framing as on the pty). There are no
 * line settings, no rate and no kernel tty worker between the two ends: a
 * write wakes the reader directly, which is what makes lockstep runs faster
 * than over a pty (docs/hostsim.md "Speed"). The open socket is held in a
 * port_serial_t (its fd, counters, last_errno) so the bus's read and write
 * loops are the serial line's own: read()/write()/ppoll() on a non-blocking
 * fd, nothing allocated or locked per call.
 *
 * Opening ignores SIGPIPE for the process if its disposition is still the
 * default: a write after the simulator went away then fails with EPIPE
 * (PORT_ERR_CLOSED) instead of killing the program. */
#ifndef JACO_PORT_POSIX_SIMLINK_H
#define JACO_PORT_POSIX_SIMLINK_H

#include <stdbool.h>
#include <stddef.h>

#include "jaco/port/posix/serial.h"
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The prefix that selects the simulation link in a bus name. */
#define PORT_SIMLINK_PREFIX "sim:"

/* Longest socket path (sockaddr_un's sun_path less its terminating NUL). */
#define PORT_SIMLINK_PATH_MAX 107u

/* True when name starts with "sim:" (whatever follows). */
bool port_simlink_is_name(const char *name);

/* Checks a "sim:PATH" name without touching the file system: PORT_ERR_ARG with
 * the reason in why (if not NULL) when the path is empty or longer than
 * PORT_SIMLINK_PATH_MAX bytes; PORT_OK otherwise. */
port_status_t port_simlink_check_name(const char *name, char *why, size_t why_cap);

/* Connects to the simulator listening on the path of name ("sim:PATH") and
 * stores the non-blocking socket in s->fd (s->info all false: not a tty).
 * PORT_ERR_ARG for a bad name (port_simlink_check_name), PORT_ERR_OPEN when
 * nobody listens there (s->last_errno: ENOENT no such socket, ECONNREFUSED a
 * socket nobody accepts on, ...). On failure s->fd is -1 and nothing was sent. */
port_status_t port_simlink_open(port_serial_t *s, const char *name);

/* Discards bytes received but not read: non-blocking reads until none are
 * left (a socket has no tcflush). */
port_status_t port_simlink_flush_input(port_serial_t *s);

#ifdef __cplusplus
}
#endif
#endif
