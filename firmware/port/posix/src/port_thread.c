/* The port's background threads (jaco/port/posix/thread.h). */
#include "jaco/port/posix/thread.h"

#include <sched.h>
#include <string.h>

int port_thread_start_background(pthread_t *t, void *(*fn)(void *), void *arg)
{
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
  struct sched_param sp;
  memset(&sp, 0, sizeof sp);
  pthread_attr_setschedparam(&attr, &sp);
  pthread_attr_setstacksize(&attr, 256u * 1024u);
  int e = pthread_create(t, &attr, fn, arg);
  pthread_attr_destroy(&attr);
  return e;
}
