/* Port contract: the one status enum of every port_ service, and the status
 * text output for the operator.
 *
 * OS-neutral (plain C11, no OS types). Every port (firmware/port/<target>/)
 * implements the whole contract; a service a port cannot provide yet returns
 * PORT_ERR_NOT_SUPPORTED, and that port's header comment says which. OK = 0;
 * every call that can fail returns one of these, and the caller acts on it. */
#ifndef JACO_PORT_STATUS_H
#define JACO_PORT_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  PORT_OK = 0,
  PORT_ERR_ARG,         /* bad argument (NULL, out of range) */
  PORT_ERR_OPEN,        /* the device could not be opened */
  PORT_ERR_NOT_TTY,     /* the named device is not a serial line */
  PORT_ERR_LINE_SETUP,  /* the device rejected its line settings (raw 8N1) */
  PORT_ERR_BAUD,        /* the device cannot run at the requested rate */
  PORT_ERR_IO,          /* a read, write or wait on the device failed */
  PORT_ERR_TIMEOUT,     /* deadline passed before the operation completed */
  PORT_ERR_CLOSED,      /* the other end hung up (simulator gone, dongle unplugged) */
  PORT_ERR_PERM,        /* not permitted (real-time scheduling, memory locking) */
  PORT_ERR_THREAD,      /* a thread (or task) could not be started */
  PORT_ERR_CONFIG,      /* configuration rejected; the message names key and line */
  PORT_ERR_BUSY,        /* every instance of a service is in use (fixed pools) */
  PORT_ERR_NOT_SUPPORTED /* this port does not implement the service (yet) */
} port_status_t;

/* A short constant English name of a status, for logs. Any thread; never
 * blocks. */
const char *port_status_str(port_status_t s);

/* Writes printf-formatted text to the operator's status output (stderr on
 * Linux, the semihosting console on Cortex-M), as given: no newline is added.
 * May block and may allocate: never from the cycle thread. */
void port_status_print(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
