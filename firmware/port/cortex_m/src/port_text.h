/* Bounded text building for the Cortex-M port (private): describe lines and
 * reasons without the C library's formatted output, which pulls in its
 * allocator. */
#ifndef JACO_PORT_CORTEX_M_TEXT_H
#define JACO_PORT_CORTEX_M_TEXT_H

#include <stddef.h>
#include <stdint.h>

/* Appends text to out[cap] at *len, truncating, always terminated. */
void port_text_put(char *out, size_t cap, size_t *len, const char *text);
/* Appends v in decimal. */
void port_text_u32(char *out, size_t cap, size_t *len, uint32_t v);

#endif
