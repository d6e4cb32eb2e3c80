#include "jaco/port/status.h"

const char *port_status_str(port_status_t s)
{
  switch (s) {
  case PORT_OK: return "ok";
  case PORT_ERR_ARG: return "bad argument";
  case PORT_ERR_OPEN: return "open failed";
  case PORT_ERR_NOT_TTY: return "not a terminal device";
  case PORT_ERR_TERMIOS: return "terminal settings rejected";
  case PORT_ERR_BAUD: return "baud rate not supported";
  case PORT_ERR_IO: return "I/O error";
  case PORT_ERR_TIMEOUT: return "timeout";
  case PORT_ERR_CLOSED: return "peer closed the line";
  case PORT_ERR_PERM: return "not permitted";
  case PORT_ERR_THREAD: return "thread creation failed";
  case PORT_ERR_CONFIG: return "configuration error";
  }
  return "unknown status";
}
