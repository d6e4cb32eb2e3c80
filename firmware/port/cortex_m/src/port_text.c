/* Bounded text building (port_text.h). */
#include "port_text.h"

void port_text_put(char *out, size_t cap, size_t *len, const char *text)
{
  if (!out || cap == 0 || !len) {
    return;
  }
  size_t n = *len;
  while (text && *text != '\0' && n + 1u < cap) {
    out[n++] = *text++;
  }
  out[n < cap ? n : cap - 1u] = '\0';
  *len = n;
}

void port_text_u32(char *out, size_t cap, size_t *len, uint32_t v)
{
  char digits[11];
  size_t i = sizeof digits - 1u;
  digits[i] = '\0';
  do {
    digits[--i] = (char)('0' + (char)(v % 10u));
    v /= 10u;
  } while (v != 0u);
  port_text_put(out, cap, len, &digits[i]);
}
