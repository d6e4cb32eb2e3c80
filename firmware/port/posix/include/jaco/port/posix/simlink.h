/* Linux port, private: the simulation link behind port_bus (jaco/port/bus.h)
 * for simulation-only runs, without the tty layer.
 *
 * Two names, one listener (jaco-hostsim --link sim:PATH serves both):
 * - "sim:PATH" (the default, the fast one): a connected Unix-domain stream
 *   socket to PATH, over which the master passes a shared-memory region
 *   (memfd, SCM_RIGHTS; jaco/port/posix/simring.h) and waits for the
 *   simulator's one-byte acknowledgement. From then on the bus's bytes go
 *   through the region's two rings: a read spins on the ring up to
 *   PORT_SIMRING_SPIN_NS_DEFAULT, then sleeps on its futex up to its deadline;
 *   a write copies into the ring and wakes a sleeping simulator. The socket
 *   stays open only so that a simulator that dies is noticed: a read that
 *   reaches its deadline with too few bytes looks at the socket once (ppoll
 *   without waiting; read), and its end of stream is PORT_ERR_CLOSED, as a
 *   simulator that closed its end of the ring is at once.
 * - "simsock:PATH": the same socket carrying the bytes itself (socketpair
 *   semantics), read and written by the serial line's own loops
 *   (read()/write()/ppoll() on a non-blocking fd). Slower (two system calls
 *   and a wake-up per direction and cycle) but with nothing shared.
 * Both carry the same bytes and framing as the pty; there are no line
 * settings and no rate. Nothing is allocated or locked per call.
 *
 * Opening ignores SIGPIPE for the process if its disposition is still the
 * default: a write after the simulator went away then fails with EPIPE
 * (PORT_ERR_CLOSED) instead of killing the program. */
#ifndef JACO_PORT_POSIX_SIMLINK_H
#define JACO_PORT_POSIX_SIMLINK_H

#include <stdbool.h>
#include <stddef.h>

#include "jaco/port/posix/serial.h"
#include "jaco/port/posix/simring.h"
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The prefixes that select the simulation link in a bus name: over the
 * shared-memory ring, or over the socket alone. */
#define PORT_SIMLINK_PREFIX "sim:"
#define PORT_SIMLINK_SOCKET_PREFIX "simsock:"

/* Longest socket path (sockaddr_un's sun_path less its terminating NUL). */
#define PORT_SIMLINK_PATH_MAX 107u

/* True when name starts with "sim:" or "simsock:" (whatever follows). */
bool port_simlink_is_name(const char *name);

/* True for "simsock:..." (the socket carries the bytes), false otherwise. */
bool port_simlink_is_socket_name(const char *name);

/* The PATH of a simulation link name (after its prefix), or NULL. */
const char *port_simlink_path(const char *name);

/* Checks a "sim:PATH" or "simsock:PATH" name without touching the file system: PORT_ERR_ARG with
 * the reason in why (if not NULL) when the path is empty or longer than
 * PORT_SIMLINK_PATH_MAX bytes; PORT_OK otherwise. */
port_status_t port_simlink_check_name(const char *name, char *why, size_t why_cap);

/* Connects to the simulator listening on the path of name and stores the
 * non-blocking socket in s->fd (s->info all false: not a tty). For "sim:" it
 * also creates the ring region, passes it and waits up to
 * PORT_SIMLINK_HELLO_TIMEOUT_NS for the simulator to take it: *ring is the
 * mapping (NULL for "simsock:"). PORT_ERR_ARG for a bad name
 * (port_simlink_check_name), PORT_ERR_OPEN when nobody listens there
 * (s->last_errno: ENOENT no such socket, ECONNREFUSED a socket nobody accepts
 * on) or the simulator did not take the ring (ECONNRESET: it closed the link,
 * another master has it; ETIMEDOUT: no answer). On failure s->fd is -1 and
 * *ring NULL. */
port_status_t port_simlink_open(port_serial_t *s, const char *name, port_simring **ring);

#define PORT_SIMLINK_HELLO_TIMEOUT_NS 2000000000

/* Discards bytes received but not read: from the ring if there is one, else
 * non-blocking reads until none are left (a socket has no tcflush). */
port_status_t port_simlink_flush_input(port_serial_t *s, port_simring *ring);

/* The ring's bus I/O, with the contract of port_bus_write_until and
 * port_bus_read_until; counters in s->counters. A read spins up to spin_ns
 * (bounded by its deadline) before it sleeps. */
port_status_t port_simlink_ring_write_until(port_serial_t *s, port_simring *ring, const uint8_t *buf, size_t n,
                                            int64_t deadline_ns, size_t *written);
port_status_t port_simlink_ring_read_until(port_serial_t *s, port_simring *ring, uint8_t *buf, size_t cap,
                                           size_t min, int64_t deadline_ns, int64_t spin_ns, size_t *got);

/* How long a read on bus's ring spins before it sleeps (from the start-up
 * thread, before the cycle starts): ns in [0, PORT_SIMRING_SPIN_NS_MAX];
 * PORT_ERR_ARG otherwise or when bus is not a simulation link. */
struct port_bus;
port_status_t port_bus_set_sim_spin_ns(struct port_bus *bus, int64_t ns);

/* Closes the ring (the simulator sees its end closed at once) and the socket. */
void port_simlink_close(port_serial_t *s, port_simring *ring);

#ifdef __cplusplus
}
#endif
#endif
