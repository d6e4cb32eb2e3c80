/* The simulation link: a Unix-domain stream socket to jaco-hostsim, opened
 * into a port_serial_t so that the serial line's read/write loops carry it. */
#define _GNU_SOURCE
#include "jaco/port/posix/simlink.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

_Static_assert(PORT_SIMLINK_PATH_MAX + 1u == sizeof(((struct sockaddr_un *)0)->sun_path),
               "PORT_SIMLINK_PATH_MAX is sun_path less its NUL");

static const size_t k_prefix_len = sizeof PORT_SIMLINK_PREFIX - 1u;

bool port_simlink_is_name(const char *name)
{
  return name && strncmp(name, PORT_SIMLINK_PREFIX, k_prefix_len) == 0;
}

port_status_t port_simlink_check_name(const char *name, char *why, size_t why_cap)
{
  if (why && why_cap > 0) {
    why[0] = '\0';
  }
  if (!port_simlink_is_name(name)) {
    if (why && why_cap > 0) {
      snprintf(why, why_cap, "not a simulation link name (sim:PATH)");
    }
    return PORT_ERR_ARG;
  }
  const char *path = name + k_prefix_len;
  const size_t n = strlen(path);
  if (n == 0) {
    if (why && why_cap > 0) {
      snprintf(why, why_cap, "'sim:' needs a socket path (sim:PATH, the PATH of jaco-hostsim --link sim:PATH)");
    }
    return PORT_ERR_ARG;
  }
  if (n > PORT_SIMLINK_PATH_MAX) {
    if (why && why_cap > 0) {
      snprintf(why, why_cap, "socket path of %zu bytes is longer than the %u a Unix socket takes", n,
               PORT_SIMLINK_PATH_MAX);
    }
    return PORT_ERR_ARG;
  }
  return PORT_OK;
}

/* A write to a simulator that went away must fail (EPIPE), not kill the
 * process; a handler someone installed is left as it is. */
static void ignore_sigpipe_if_default(void)
{
  struct sigaction old;
  if (sigaction(SIGPIPE, NULL, &old) == 0 && old.sa_handler == SIG_DFL && !(old.sa_flags & SA_SIGINFO)) {
    struct sigaction ign;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    (void)sigaction(SIGPIPE, &ign, NULL);
  }
}

port_status_t port_simlink_open(port_serial_t *s, const char *name)
{
  if (!s) {
    return PORT_ERR_ARG;
  }
  memset(s, 0, sizeof *s);
  s->fd = -1;
  s->info.latency_timer_ms = -1;
  if (port_simlink_check_name(name, NULL, 0) != PORT_OK) {
    s->last_errno = EINVAL;
    return PORT_ERR_ARG;
  }
  struct sockaddr_un sa;
  memset(&sa, 0, sizeof sa);
  sa.sun_family = AF_UNIX;
  memcpy(sa.sun_path, name + k_prefix_len, strlen(name + k_prefix_len) + 1u);

  /* Blocking connect (a Unix socket connects at once or not at all), then
   * non-blocking like the serial line, so the deadline loops apply. */
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    s->last_errno = errno;
    return PORT_ERR_OPEN;
  }
  int r;
  do {
    r = connect(fd, (const struct sockaddr *)&sa, sizeof sa);
  } while (r != 0 && errno == EINTR);
  if (r != 0) {
    s->last_errno = errno;
    close(fd);
    return PORT_ERR_OPEN;
  }
  const int fl = fcntl(fd, F_GETFL);
  if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) != 0) {
    s->last_errno = errno;
    close(fd);
    return PORT_ERR_LINE_SETUP;
  }
  ignore_sigpipe_if_default();
  s->fd = fd;
  return PORT_OK;
}

port_status_t port_simlink_flush_input(port_serial_t *s)
{
  if (!s || s->fd < 0) {
    return PORT_ERR_ARG;
  }
  uint8_t sink[512];
  for (;;) {
    const ssize_t r = read(s->fd, sink, sizeof sink);
    if (r > 0) {
      continue;
    }
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r == 0 || errno == EAGAIN) {
      /* Nothing left (or the simulator hung up: the next read says so). */
      return PORT_OK;
    }
    s->last_errno = errno;
    return PORT_ERR_IO;
  }
}
