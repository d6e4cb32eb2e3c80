/* The self-tests' semihosting calls (selftest_semihost.h). */
#include "selftest_semihost.h"

#include <stddef.h>

int selftest_semihost(int op, void *arg)
{
  register int r0 __asm__("r0") = op;
  register void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

int64_t selftest_host_elapsed_ns(void)
{
  uint32_t t[2] = {0u, 0u};
  const int hz = selftest_semihost(0x31, NULL);
  if (hz <= 0 || selftest_semihost(0x30, t) != 0) {
    return -1;
  }
  const uint64_t ticks = ((uint64_t)t[1] << 32) | t[0];
  return (int64_t)(ticks / (uint64_t)hz * 1000000000u + ticks % (uint64_t)hz * 1000000000u / (uint64_t)hz);
}
