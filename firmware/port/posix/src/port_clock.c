#define _POSIX_C_SOURCE 200809L
#include "jaco/port/clock.h"

#include <errno.h>
#include <time.h>

int64_t port_clock_now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + (int64_t)ts.tv_nsec;
}

void port_clock_sleep_until_ns(int64_t t_ns)
{
  if (t_ns <= 0) {
    return;
  }
  struct timespec ts;
  ts.tv_sec = (time_t)(t_ns / 1000000000LL);
  ts.tv_nsec = (long)(t_ns % 1000000000LL);
  /* Absolute deadline: an EINTR restart sleeps to the same instant. */
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
  }
}
