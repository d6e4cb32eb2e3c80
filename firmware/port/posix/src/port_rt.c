#define _GNU_SOURCE
#include "jaco/port/posix/rt.h"

#include <errno.h>
#include <malloc.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>

/* Touches this much stack once, so that the locked pages exist before the
 * first cycle: a page fault on a deep call in cycle N would cost 10-100 us. */
#define PORT_RT_STACK_PREFAULT_BYTES (256u * 1024u)

static bool read_preempt_rt(void)
{
  FILE *f = fopen("/sys/kernel/realtime", "re");
  if (!f) {
    return false;
  }
  int v = 0;
  bool rt = (fscanf(f, "%d", &v) == 1 && v == 1);
  fclose(f);
  return rt;
}

static void prefault_stack(void)
{
  volatile unsigned char buf[PORT_RT_STACK_PREFAULT_BYTES];
  for (size_t i = 0; i < sizeof buf; i += 4096u) {
    buf[i] = 0;
  }
}

void port_rt_setup(const port_rt_request_t *req, port_rt_report_t *rep)
{
  memset(rep, 0, sizeof *rep);
  rep->kernel_preempt_rt = read_preempt_rt();
  if (!req) {
    return;
  }
  if (req->lock_memory) {
    /* Keep freed memory in the process and never satisfy malloc with mmap:
     * otherwise a free() in a library could return pages that the next
     * allocation faults back in. */
    (void)mallopt(M_TRIM_THRESHOLD, -1);
    (void)mallopt(M_MMAP_MAX, 0);
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      rep->memory_locked = true;
      prefault_stack();
    } else {
      rep->mlock_errno = errno;
    }
  }
  if (req->priority > 0) {
    struct sched_param sp;
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = req->priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      rep->fifo_set = true;
      rep->fifo_priority = req->priority;
    } else {
      rep->fifo_errno = errno;
    }
  }
  if (req->cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET((size_t)req->cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) == 0) {
      rep->affinity_set = true;
    } else {
      rep->affinity_errno = errno;
    }
  }
}

bool port_rt_ok(const port_rt_request_t *req, const port_rt_report_t *rep)
{
  if (!req || !rep) {
    return false;
  }
  if (req->lock_memory && !rep->memory_locked) {
    return false;
  }
  if (req->priority > 0 && !rep->fifo_set) {
    return false;
  }
  if (req->cpu >= 0 && !rep->affinity_set) {
    return false;
  }
  return true;
}

void port_rt_describe(const port_rt_request_t *req, const port_rt_report_t *rep, char *out,
                      size_t cap)
{
  if (!out || cap == 0) {
    return;
  }
  char a[160], b[160], c[160];
  if (!req || !req->lock_memory) {
    snprintf(a, sizeof a, "mlockall: not requested");
  } else if (rep->memory_locked) {
    snprintf(a, sizeof a, "mlockall: ok");
  } else {
    snprintf(a, sizeof a, "mlockall: FAILED (%s; raise 'memlock' in limits.conf)",
             strerror(rep->mlock_errno));
  }
  if (!req || req->priority <= 0) {
    snprintf(b, sizeof b, "SCHED_FIFO: not requested");
  } else if (rep->fifo_set) {
    snprintf(b, sizeof b, "SCHED_FIFO: ok, priority %d", rep->fifo_priority);
  } else {
    snprintf(b, sizeof b, "SCHED_FIFO %d: FAILED (%s; raise 'rtprio' in limits.conf)",
             req->priority, strerror(rep->fifo_errno));
  }
  if (!req || req->cpu < 0) {
    snprintf(c, sizeof c, "affinity: not requested");
  } else if (rep->affinity_set) {
    snprintf(c, sizeof c, "affinity: ok, CPU %d", req->cpu);
  } else {
    snprintf(c, sizeof c, "affinity CPU %d: FAILED (%s)", req->cpu, strerror(rep->affinity_errno));
  }
  snprintf(out, cap, "rt: kernel %s\nrt: %s\nrt: %s\nrt: %s",
           rep->kernel_preempt_rt ? "PREEMPT_RT" : "NOT PREEMPT_RT (latency not bounded)", a, b, c);
}
