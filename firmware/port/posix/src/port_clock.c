/* The contract's clock on Linux: CLOCK_MONOTONIC, immune to wall-clock steps
 * (NTP, settimeofday), and clock_nanosleep with TIMER_ABSTIME. */
#define _POSIX_C_SOURCE 200809L
#include "jaco/port/clock.h"

#include <errno.h>
#include <time.h>

port_status_t port_clock_init(void)
{
  /* CLOCK_MONOTONIC runs from boot: nothing to start. */
  return PORT_OK;
}

int64_t port_clock_now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + (int64_t)ts.tv_nsec;
}

port_status_t port_clock_sleep_until_ns(int64_t t_ns)
{
  if (t_ns <= 0) {
    return PORT_OK;
  }
  struct timespec ts;
  ts.tv_sec = (time_t)(t_ns / 1000000000LL);
  ts.tv_nsec = (long)(t_ns % 1000000000LL);
  /* Absolute deadline: an EINTR restart sleeps to the same instant. */
  int e;
  while ((e = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL)) == EINTR) {
  }
  return e == 0 ? PORT_OK : PORT_ERR_ARG;
}
