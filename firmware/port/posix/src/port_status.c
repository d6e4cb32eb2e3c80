/* Status output of the Linux port: stderr, as given (stderr is unbuffered, so
 * each call is one write and lines from two threads do not interleave within
 * a call). */
#include "jaco/port/status.h"

#include <stdarg.h>
#include <stdio.h>

void port_status_print(const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  (void)vfprintf(stderr, fmt, ap);
  va_end(ap);
}
