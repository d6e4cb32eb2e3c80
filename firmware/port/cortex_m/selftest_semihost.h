/* The Cortex-M self-tests' semihosting calls (under qemu or a debugger only):
 * one call, and QEMU's own clock for the tests that time the port's. */
#ifndef JACO_PORT_CORTEX_M_SELFTEST_SEMIHOST_H
#define JACO_PORT_CORTEX_M_SELFTEST_SEMIHOST_H

#include <stdint.h>

/* Semihosting operation op with its argument block arg; the host's r0. */
int selftest_semihost(int op, void *arg);

/* QEMU's clock, ns since start: SYS_ELAPSED (0x30, target ticks, 64-bit) over
 * SYS_TICKFREQ (0x31, their rate); -1 where the host has neither. */
int64_t selftest_host_elapsed_ns(void);

#endif
