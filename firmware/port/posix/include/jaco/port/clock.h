/* Linux port: the monotonic clock and absolute-deadline sleeps.
 * All times are CLOCK_MONOTONIC nanoseconds: immune to wall-clock steps (NTP,
 * settimeofday), which a 2 ms loop must never see. */
#ifndef JACO_PORT_CLOCK_H
#define JACO_PORT_CLOCK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Now, CLOCK_MONOTONIC, ns. */
int64_t port_clock_now_ns(void);

/* Sleeps until the absolute CLOCK_MONOTONIC time t_ns (clock_nanosleep with
 * TIMER_ABSTIME, so a late wake-up never accumulates into the next period).
 * Returns at once when t_ns has passed; a signal does not cut the sleep short
 * (the period is at most a few ms, the stop flag is checked every cycle). */
void port_clock_sleep_until_ns(int64_t t_ns);

#ifdef __cplusplus
}
#endif
#endif
