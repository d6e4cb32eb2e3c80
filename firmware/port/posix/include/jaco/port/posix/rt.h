/* Linux port, posix-only: real-time set-up of the calling (cycle) thread.
 * Not part of the port contract (jaco/port/): memory locking, the scheduler
 * and CPU affinity are Linux's way of making a thread real-time; an MCU
 * firmware is real-time by construction and has nothing to set up.
 *
 * mlockall(MCL_CURRENT | MCL_FUTURE) against page faults, a pre-faulted stack,
 * malloc tuned never to return memory to the kernel (no trim, no mmap), then
 * SCHED_FIFO at a priority and an affinity to one CPU. Each step is attempted
 * and reported separately; port_rt_ok() says whether all requested ones took.
 * The caller decides (torque control is refused without real-time unless the
 * user explicitly accepts it: --allow-non-rt).
 */
#ifndef JACO_PORT_POSIX_RT_H
#define JACO_PORT_POSIX_RT_H

#include <stdbool.h>
#include <stddef.h>
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int priority;     /* SCHED_FIFO priority 1..99; 0 = leave the scheduler alone */
  int cpu;          /* CPU to pin to; -1 = leave the affinity alone */
  bool lock_memory; /* mlockall + stack pre-fault */
} port_rt_request_t;

typedef struct {
  bool kernel_preempt_rt;  /* /sys/kernel/realtime reads 1 */
  bool memory_locked;
  int mlock_errno;
  bool fifo_set;
  int fifo_priority;       /* priority in effect (0 if not SCHED_FIFO) */
  int fifo_errno;
  bool affinity_set;
  int affinity_errno;
} port_rt_report_t;

/* Applies req to the calling thread (threads created later inherit it: create
 * non-real-time threads before calling this). Always fills *rep. */
void port_rt_setup(const port_rt_request_t *req, port_rt_report_t *rep);

/* True when every step that req asked for succeeded. */
bool port_rt_ok(const port_rt_request_t *req, const port_rt_report_t *rep);

/* Human-readable lines (one per step, each OK or the reason), for the log. */
void port_rt_describe(const port_rt_request_t *req, const port_rt_report_t *rep,
                      char *out, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
