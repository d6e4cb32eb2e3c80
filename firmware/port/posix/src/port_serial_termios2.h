/* Internal: termios2/BOTHER access, kept in its own translation unit because
 * <asm/termbits.h> and glibc's <termios.h> define the same names. */
#ifndef JACO_PORT_SERIAL_TERMIOS2_H
#define JACO_PORT_SERIAL_TERMIOS2_H

#include <stdint.h>

/* Sets input and output rate to baud with BOTHER on fd, leaving every other
 * flag as it is. Returns 0 or an errno. */
int port_termios2_set_baud(int fd, uint32_t baud);

/* Reads the output rate back (c_ospeed). Returns 0 or an errno. */
int port_termios2_get_baud(int fd, uint32_t *baud);

#endif
