/* Status output of the Cortex-M port: the semihosting console through
 * newlib's rdimon stdout, flushed per call so that a fault right after a line
 * does not lose it. */
#include "jaco/port/status.h"

#include <stdarg.h>
#include <stdio.h>

void port_status_print(const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  (void)vfprintf(stdout, fmt, ap);
  va_end(ap);
  (void)fflush(stdout);
}
