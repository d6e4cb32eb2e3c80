/* The port's background threads (telemetry publisher, CAN bus): for this port only. */
#ifndef JACO_PORT_POSIX_THREAD_H
#define JACO_PORT_POSIX_THREAD_H

#include <pthread.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Starts fn(arg) on a thread that is explicitly SCHED_OTHER (whatever the creating
 * thread runs at, it never competes with the cycle) with a 256 KiB stack (under
 * mlockall every byte of it stays resident). Returns 0 or pthread_create's errno. */
int port_thread_start_background(pthread_t *t, void *(*fn)(void *), void *arg);

#ifdef __cplusplus
}
#endif
#endif
