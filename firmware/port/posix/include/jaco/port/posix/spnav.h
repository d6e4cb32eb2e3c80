/* Linux port: a space mouse through spacenavd (libspnav), read on a background
 * thread into a lock-free slot that the cycle copies (prefix port_spnav_).
 *
 * The thread ("jaco-fw-spnav", SCHED_OTHER) opens libspnav (spnav_open: the daemon's
 * socket from $SPNAV_SOCKET, else /var/run/spnav.sock; port_spnav_start sets the
 * variable from cfg.socket before the thread exists), waits on its descriptor and
 * publishes every event into a single-writer seqlock: the axes as the daemon sent
 * them, a press counter and the held state per button, the event's time on the port's
 * clock (CLOCK_MONOTONIC, the cycle's) and whether the daemon is connected. When the
 * daemon goes away the slot reads disconnected with zero axes and the thread tries
 * again every cfg.retry_ns.
 *
 * spacenavd sends motion only when it changes unless its repeat interval is set, so
 * a held deflection stops producing events: with non-zero axes and no event for
 * cfg.max_age_ns the thread counts a stall and, the first time in the run, prints a
 * warning that says how to set the repeat interval (the cycle reads such a sample as
 * stale, i.e. zero).
 *
 * With cfg.record_path the thread also writes every event it receives to that file
 * (the session format below), t_s counted from its first event. The cycle thread
 * never touches the file or the socket.
 *
 * Session file (shared with tests/tools/fake_spacenavd.py, docs/teleop.md):
 *   # jaco-teleop-session 1
 *   <t_s> motion <x> <y> <z> <rx> <ry> <rz>     libspnav's axis order, integers
 *   <t_s> press <bnum>
 *   <t_s> release <bnum>
 * t_s: seconds since the session's start, non-decreasing; lines starting with '#' and
 * blank lines are ignored.
 */
#ifndef JACO_PORT_POSIX_SPNAV_H
#define JACO_PORT_POSIX_SPNAV_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PORT_SPNAV_NAXES 6u
#define PORT_SPNAV_NBUTTONS 32u       /* bnum 0..31; higher numbers are counted as ignored */
#define PORT_SPNAV_SESSION_HEADER "# jaco-teleop-session 1"

typedef struct port_spnav_sample {
  int32_t axis[PORT_SPNAV_NAXES];        /* x y z rx ry rz of the last motion event */
  uint32_t presses[PORT_SPNAV_NBUTTONS]; /* presses of each bnum since the start (wraps) */
  uint32_t buttons;                      /* bit b: bnum b held */
  int64_t t_ns;                          /* port clock of the last event (or connection change) */
  bool connected;                        /* the daemon is connected */
} port_spnav_sample;

typedef struct port_spnav_config {
  const char *socket;        /* NULL or "": libspnav's own choice */
  const char *record_path;   /* NULL or "": no recording */
  int64_t max_age_ns;        /* held axes without events this long: the warning */
  int64_t retry_ns;          /* between connection attempts (0: 500 ms) */
} port_spnav_config;

typedef struct port_spnav_counters {
  uint64_t motion, press, release;  /* events received */
  uint64_t ignored;                 /* events of another kind or bnum out of range */
  uint64_t connects, disconnects;   /* successful spnav_open calls, daemon losses */
  uint64_t record_errors;           /* lines the recorder could not write */
  uint64_t stalls;                  /* holds that aged past max_age_ns without an event (the
                                       warning is printed for the first one only) */
} port_spnav_counters;

typedef struct port_spnav port_spnav;

/* Allocates the reader (start-up only), opens the recording (its header written) and
 * starts the thread. The daemon need not be there yet. PORT_ERR_* with why filled when
 * the record file cannot be created or the thread cannot start. */
port_status_t port_spnav_start(port_spnav **out, const port_spnav_config *cfg, char *why, size_t why_cap);

/* Cycle thread: copies the latest sample without locking (a bounded number of retries
 * while the writer is inside an update). true: *out holds a consistent sample; false:
 * *out is left as it was (the caller keeps its previous copy). No system call. */
bool port_spnav_read(port_spnav *s, port_spnav_sample *out);

/* Any thread: the counters so far (approximate while the thread runs). */
port_spnav_counters port_spnav_counters_get(const port_spnav *s);
/* Cycle reads that gave up (the writer was busy every retry). */
uint64_t port_spnav_read_misses(const port_spnav *s);

/* Stops and joins the thread, closes the daemon's connection and the recording,
 * frees the reader. NULL: nothing. */
void port_spnav_stop(port_spnav *s);

#ifdef __cplusplus
}
#endif
#endif
