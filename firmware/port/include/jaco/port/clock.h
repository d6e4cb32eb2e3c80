/* Port contract: the monotonic clock and absolute-deadline waits.
 *
 * All times are nanoseconds of one monotonic time base with an arbitrary
 * origin (CLOCK_MONOTONIC on Linux, the SysTick-extended counter on
 * Cortex-M): never stepped by wall-clock changes, which a 2 ms loop must
 * never see. It is the time base of every deadline_ns in the port and of
 * jc_clock.now_ns in the core. */
#ifndef JACO_PORT_CLOCK_H
#define JACO_PORT_CLOCK_H

#include <stdint.h>

#include "jaco/actuator.h"
#include "jaco/port/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Starts the clock where it needs starting (Cortex-M: programs SysTick; Linux:
 * nothing). Call once before any other port_clock_ call, from the start-up
 * thread; calling it again is harmless. */
port_status_t port_clock_init(void);

/* Now, ns. Any thread (the cycle included); never blocks, no allocation;
 * non-decreasing across calls. */
int64_t port_clock_now_ns(void);

/* Waits until the absolute time t_ns (a late wake-up never accumulates into
 * the next period). Returns at once when t_ns has passed; a stop request does
 * not cut the wait short (the period is at most a few ms and the stop input is
 * polled every cycle). Blocks: the cycle thread's period wait. */
port_status_t port_clock_sleep_until_ns(int64_t t_ns);

/* The clock seam of the core (jc_clock) over port_clock_now_ns. */
jc_clock port_clock_seam(void);

#ifdef __cplusplus
}
#endif
#endif
