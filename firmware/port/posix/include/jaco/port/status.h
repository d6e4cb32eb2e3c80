/* Linux port: the one status enum shared by every port_ service.
 * OK = 0; every call that can fail returns one of these, and the port keeps the
 * errno of the failing system call next to it where there is one. */
#ifndef JACO_PORT_STATUS_H
#define JACO_PORT_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PORT_OK = 0,
  PORT_ERR_ARG,         /* bad argument (NULL, out of range) */
  PORT_ERR_OPEN,        /* open() of a device failed */
  PORT_ERR_NOT_TTY,     /* the path is not a terminal device */
  PORT_ERR_TERMIOS,     /* tcgetattr/tcsetattr/TCSETS2 failed */
  PORT_ERR_BAUD,        /* the device cannot run at the requested rate */
  PORT_ERR_IO,          /* read/write/poll failed */
  PORT_ERR_TIMEOUT,     /* deadline passed before the operation completed */
  PORT_ERR_CLOSED,      /* the other end hung up (pty master closed, dongle unplugged) */
  PORT_ERR_PERM,        /* not permitted (real-time scheduling, memory locking) */
  PORT_ERR_THREAD,      /* pthread_create failed */
  PORT_ERR_CONFIG       /* configuration rejected; the message names key and line */
} port_status_t;

/* A short constant English name of a status, for logs. */
const char *port_status_str(port_status_t s);

#ifdef __cplusplus
}
#endif
#endif
