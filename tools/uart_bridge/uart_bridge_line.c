/* jaco-uart-bridge, the line: the MCU's telemetry UART as a tty (a USB
 * serial adapter, or the pty qemu's -serial pty makes) or qemu's UART as a
 * Unix stream socket (-chardev socket,path=P,server=on,wait=on: qemu listens,
 * the bridge connects). Non-blocking; every wait is a ppoll with the caller's
 * signal mask, so SIGINT/SIGTERM are only taken while waiting and never lost
 * between a check and a wait. */
#define _GNU_SOURCE
#include "uart_bridge.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "jaco/port/posix/serial.h"

static const char *const kProg = "jaco-uart-bridge";

int64_t ub_now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

/* Time left to deadline_ns as a timespec, NULL for no deadline. */
static const struct timespec *left(int64_t deadline_ns, struct timespec *ts)
{
  if (deadline_ns <= 0) {
    return NULL;
  }
  int64_t d = deadline_ns - ub_now_ns();
  if (d < 0) {
    d = 0;
  }
  ts->tv_sec = (time_t)(d / 1000000000LL);
  ts->tv_nsec = (long)(d % 1000000000LL);
  return ts;
}

static ub_line_status open_tty(ub_line *l, const char *path, uint32_t baud)
{
  port_serial_t s;
  const port_status_t st = port_serial_open(&s, path, baud);
  if (st != PORT_OK) {
    fprintf(stderr, "%s: cannot open %s: %s (%s)\n", kProg, path, port_status_str(st),
            s.last_errno ? strerror(s.last_errno) : "-");
    return UB_LINE_ERR_OPEN;
  }
  char desc[256];
  port_serial_describe(&s, desc, sizeof desc);
  fprintf(stderr, "%s: %s: %s\n", kProg, path, desc);
  /* The port's fd is ours from here on: the bridge waits on it with its own
   * signal mask, which port_serial_read_until has no place for. */
  l->fd = s.fd;
  l->is_socket = false;
  return UB_LINE_OK;
}

static ub_line_status open_unix(ub_line *l, const char *path, double timeout_s, const sigset_t *wait_mask,
                                const volatile sig_atomic_t *interrupted)
{
  struct sockaddr_un sa;
  memset(&sa, 0, sizeof sa);
  sa.sun_family = AF_UNIX;
  if (path[0] == '\0' || strlen(path) >= sizeof sa.sun_path) {
    fprintf(stderr, "%s: unix:%s: the socket path must be 1..%zu bytes\n", kProg, path, sizeof sa.sun_path - 1);
    return UB_LINE_ERR_OPEN;
  }
  memcpy(sa.sun_path, path, strlen(path));
  const int64_t until = ub_now_ns() + (int64_t)(timeout_s * 1e9);
  bool said = false;
  for (;;) {
    const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      fprintf(stderr, "%s: socket: %s\n", kProg, strerror(errno));
      return UB_LINE_ERR_OPEN;
    }
    if (connect(fd, (const struct sockaddr *)&sa, sizeof sa) == 0) {
      (void)fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
      l->fd = fd;
      l->is_socket = true;
      fprintf(stderr, "%s: connected to unix:%s\n", kProg, path);
      return UB_LINE_OK;
    }
    const int e = errno;
    close(fd);
    /* Missing or refusing: the listener (qemu) is not up yet. */
    const bool retry = (e == ENOENT || e == ECONNREFUSED || e == EAGAIN);
    if (!retry || ub_now_ns() >= until) {
      fprintf(stderr, "%s: cannot connect to unix:%s: %s%s\n", kProg, path, strerror(e),
              retry ? " (--connect-timeout passed)" : "");
      return UB_LINE_ERR_OPEN;
    }
    if (!said) {
      fprintf(stderr, "%s: waiting for unix:%s (up to %.1f s)\n", kProg, path, timeout_s);
      said = true;
    }
    struct timespec ts = {0, 50000000L};
    (void)ppoll(NULL, 0, &ts, wait_mask);
    if (*interrupted) {
      return UB_LINE_ERR_INTERRUPTED;
    }
  }
}

ub_line_status ub_line_open(ub_line *l, const char *spec, uint32_t baud, double connect_timeout_s,
                            const sigset_t *wait_mask, const volatile sig_atomic_t *interrupted)
{
  l->fd = -1;
  l->is_socket = false;
  if (strncmp(spec, "unix:", 5) == 0) {
    return open_unix(l, spec + 5, connect_timeout_s, wait_mask, interrupted);
  }
  return open_tty(l, spec, baud);
}

ub_line_status ub_line_read(ub_line *l, uint8_t *buf, size_t cap, int64_t deadline_ns, const sigset_t *wait_mask,
                            size_t *got)
{
  *got = 0;
  for (;;) {
    /* Deadline first and a wait before every read: a line that never pauses
     * must neither outlast --duration nor keep a signal pending. */
    if (deadline_ns > 0 && ub_now_ns() >= deadline_ns) {
      return UB_LINE_TIMEOUT;
    }
    struct pollfd p = {l->fd, POLLIN, 0};
    struct timespec ts;
    const int n = ppoll(&p, 1, left(deadline_ns, &ts), wait_mask);
    if (n == 0) {
      return UB_LINE_TIMEOUT;
    }
    if (n < 0) {
      if (errno == EINTR) {
        return UB_LINE_SIGNAL;
      }
      fprintf(stderr, "%s: poll: %s\n", kProg, strerror(errno));
      return UB_LINE_ERR_IO;
    }
    if (p.revents & POLLNVAL) {
      fprintf(stderr, "%s: the line is not open\n", kProg);
      return UB_LINE_ERR_IO;
    }
    const ssize_t r = read(l->fd, buf, cap);
    if (r > 0) {
      *got = (size_t)r;
      return UB_LINE_OK;
    }
    if (r == 0) {
      /* A socket's end of stream; a tty reads 0 when nothing waits (VMIN =
       * VTIME = 0), so for a tty only a hang-up ends it. */
      if (l->is_socket || (p.revents & POLLHUP) != 0) {
        return UB_LINE_END;
      }
    } else if (errno == EIO || errno == ECONNRESET) {
      /* A pty whose master closed (qemu ended), a socket reset. */
      return UB_LINE_END;
    } else if (errno != EAGAIN && errno != EINTR) {
      fprintf(stderr, "%s: read: %s\n", kProg, strerror(errno));
      return UB_LINE_ERR_IO;
    }
  }
}

ub_line_status ub_line_write(ub_line *l, const uint8_t *buf, size_t n, int64_t deadline_ns)
{
  size_t done = 0;
  while (done < n) {
    const ssize_t w = l->is_socket ? send(l->fd, buf + done, n - done, MSG_NOSIGNAL)
                                   : write(l->fd, buf + done, n - done);
    if (w > 0) {
      done += (size_t)w;
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) {
      if (errno == EPIPE || errno == EIO || errno == ECONNRESET) {
        return UB_LINE_END;
      }
      fprintf(stderr, "%s: write: %s\n", kProg, strerror(errno));
      return UB_LINE_ERR_IO;
    }
    struct pollfd p = {l->fd, POLLOUT, 0};
    struct timespec ts;
    const int r = ppoll(&p, 1, left(deadline_ns, &ts), NULL);
    if (r == 0) {
      return UB_LINE_TIMEOUT;
    }
    if (r < 0 && errno != EINTR) {
      fprintf(stderr, "%s: poll: %s\n", kProg, strerror(errno));
      return UB_LINE_ERR_IO;
    }
    if (r > 0 && (p.revents & POLLOUT) == 0) {
      return UB_LINE_END;
    }
  }
  return UB_LINE_OK;
}

void ub_line_close(ub_line *l)
{
  if (l->fd >= 0) {
    close(l->fd);
    l->fd = -1;
  }
}
