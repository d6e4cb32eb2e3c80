/* Linux port, private: the shared-memory rings of the simulation link
 * (jaco/port/posix/simlink.h), shared by jaco-fw's port and jaco-hostsim.
 *
 * One region (a memfd the master creates and passes over the link's Unix
 * socket with SCM_RIGHTS) holds two single-producer single-consumer byte
 * rings: PORT_SIMRING_TO_SIM (master -> simulator) and PORT_SIMRING_TO_MASTER.
 * A byte written is a byte of the bus, in order, nothing framed or added: the
 * same bytes as on the pty or the socket. Each ring's head (bytes written so
 * far, mod 2^32, the producer's), tail (bytes read, the consumer's) and the
 * consumer's "sleeping" word sit on cache lines of their own, so the two ends
 * never write the same line.
 *
 * Waiting: a reader spins on the head up to a bound it is given (on two free
 * cores the other end's bytes are seen within a microsecond; a sched_yield
 * every few microseconds hands the core over when both ends share one),
 * then announces that it sleeps and sleeps on the head word with FUTEX_WAIT
 * up to its absolute deadline (CLOCK_MONOTONIC). A writer makes a FUTEX_WAKE
 * call only when the reader announced it sleeps (a seq_cst fence on both sides
 * orders the announcement against the head, so no wake-up is lost). Nothing
 * allocates or locks after the region exists; a wait never lasts beyond its
 * deadline. The futex words are all in the region's first page, behind
 * PORT_SIMRING_MAGIC at its start: a futex call on such a word is the bus's
 * wait, which a probe can tell from a lock's (tests/fw/rt_probe_shim.c).
 *
 * A side that closes sets its "closed" word and wakes the other; a side that
 * dies without closing is noticed through the socket (simlink.h). */
#ifndef JACO_PORT_POSIX_SIMRING_H
#define JACO_PORT_POSIX_SIMRING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The region's first 8 bytes, and its layout version. */
#define PORT_SIMRING_MAGIC "JACOSIMR"
#define PORT_SIMRING_VERSION 1u

/* Bytes per ring (a power of two): hundreds of cycles of six 0x200 bursts. */
#define PORT_SIMRING_BYTES 65536u

/* The region's size (control page + two rings). */
#define PORT_SIMRING_REGION_BYTES (4096u + 2u * PORT_SIMRING_BYTES)

/* Offsets of the two futex words (the rings' heads) from the region's start;
 * both are inside the first page. */
#define PORT_SIMRING_HEAD_OFFSET(dir) (128u + 256u * (unsigned)(dir))

/* Directions. */
#define PORT_SIMRING_TO_SIM 0
#define PORT_SIMRING_TO_MASTER 1

/* The master's (jaco-fw's) default spin before sleeping, and the bound any
 * spin is held to. */
#define PORT_SIMRING_SPIN_NS_DEFAULT 100000
#define PORT_SIMRING_SPIN_NS_MAX 2000000

typedef struct port_simring port_simring; /* the mapped region */

/* Results of port_simring_wait. */
typedef enum {
  PORT_SIMRING_READY = 0,  /* bytes to read */
  PORT_SIMRING_TIMEOUT,    /* none by the deadline */
  PORT_SIMRING_CLOSED      /* none, and the writer closed its end */
} port_simring_wait_t;

/* Creates an anonymous memfd of PORT_SIMRING_REGION_BYTES, maps it and lays
 * out empty rings. Returns the fd (the caller passes it to the simulator and
 * may close it; the mapping stays) or -1 with errno; *out the mapping. */
int port_simring_create(port_simring **out);

/* Maps the region of fd received from the master: NULL (errno EINVAL) when it
 * is not one (size, magic, version). The fd may be closed afterwards. */
port_simring *port_simring_attach(int fd);

/* Sets this side's closed word (dir: the ring this side writes), wakes the
 * reader, and unmaps. */
void port_simring_detach(port_simring *r, int dir_written);

/* Bytes readable in ring dir. */
size_t port_simring_readable(const port_simring *r, int dir);

/* Copies up to cap readable bytes out of ring dir; returns how many. */
size_t port_simring_get(port_simring *r, int dir, uint8_t *buf, size_t cap);

/* Copies up to n bytes into ring dir (as many as there is room for) and wakes
 * a sleeping reader; returns how many. */
size_t port_simring_put(port_simring *r, int dir, const uint8_t *buf, size_t n);

/* Sets the closed word of ring dir on behalf of its writer, one found dead
 * (its socket ended without it closing): every later wait on the ring, and
 * the check below, then see it at once. */
void port_simring_mark_writer_gone(port_simring *r, int dir);

/* True when the writer of ring dir closed its end (or was marked gone). */
bool port_simring_writer_closed(const port_simring *r, int dir);

/* Waits for bytes in ring dir: spins until spin_until_ns, then sleeps on the
 * futex until deadline_ns (both absolute CLOCK_MONOTONIC ns). A deadline
 * already past only looks. */
port_simring_wait_t port_simring_wait(port_simring *r, int dir, int64_t spin_until_ns, int64_t deadline_ns);

/* Waits (sleeping, up to deadline_ns) for room in ring dir; true if there is. */
bool port_simring_wait_room(port_simring *r, int dir, int64_t deadline_ns);

/* CLOCK_MONOTONIC now, in ns (the clock of every deadline here). */
int64_t port_simring_now_ns(void);

#ifdef __cplusplus
}
#endif
#endif
