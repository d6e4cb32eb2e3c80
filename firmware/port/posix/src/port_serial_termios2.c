/* termios2 with BOTHER: arbitrary integer rates (Linux >= 2.6.20). */
#include "port_serial_termios2.h"

#include <asm/termbits.h>
#include <asm/ioctls.h>
#include <errno.h>

/* <sys/ioctl.h> would drag in glibc's termios definitions; declare ioctl. */
extern int ioctl(int fd, unsigned long request, ...);

int port_termios2_set_baud(int fd, uint32_t baud)
{
  struct termios2 t;
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return errno;
  }
  t.c_cflag &= ~(tcflag_t)(CBAUD | (CBAUD << IBSHIFT));
  t.c_cflag |= BOTHER | (BOTHER << IBSHIFT);
  t.c_ispeed = baud;
  t.c_ospeed = baud;
  if (ioctl(fd, TCSETS2, &t) != 0) {
    return errno;
  }
  return 0;
}

int port_termios2_get_baud(int fd, uint32_t *baud)
{
  struct termios2 t;
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return errno;
  }
  *baud = t.c_ospeed;
  return 0;
}
