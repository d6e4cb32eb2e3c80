/* candump -l lines, so candump's own log, canplayer and log2asc read what
 * jaco-pendant and jaco-fw write (pendant.h). */
#include <stdio.h>

#include "pendant.h"

size_t pd_candump_line(char *buf, size_t n, int64_t realtime_ns, const char *ifname, const jc_can_frame *f)
{
  static const char kHex[] = "0123456789ABCDEF";
  int k = snprintf(buf, n, "(%lld.%06lld) %s %03X#", (long long)(realtime_ns / 1000000000LL),
                   (long long)((realtime_ns % 1000000000LL) / 1000LL), ifname, (unsigned)(f->id & 0x7FFu));
  if (k < 0 || (size_t)k >= n) return 0;
  size_t at = (size_t)k;
  unsigned len = f->len > 8u ? 8u : f->len;
  if (at + 2u * len + 2u > n) return 0;
  for (unsigned i = 0; i < len; i++) {
    buf[at++] = kHex[f->data[i] >> 4];
    buf[at++] = kHex[f->data[i] & 0xFu];
  }
  buf[at++] = '\n';
  buf[at] = '\0';
  return at;
}
