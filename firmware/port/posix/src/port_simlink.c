/* The simulation link: a Unix-domain stream socket to jaco-hostsim, opened
 * into a port_serial_t; over it the shared-memory rings that carry the bytes
 * ("sim:"), or the serial line's read/write loops on the socket itself
 * ("simsock:"). */
#define _GNU_SOURCE
#include "jaco/port/posix/simlink.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

_Static_assert(PORT_SIMLINK_PATH_MAX + 1u == sizeof(((struct sockaddr_un *)0)->sun_path),
               "PORT_SIMLINK_PATH_MAX is sun_path less its NUL");

static const size_t k_prefix_len = sizeof PORT_SIMLINK_PREFIX - 1u;
static const size_t k_socket_prefix_len = sizeof PORT_SIMLINK_SOCKET_PREFIX - 1u;

bool port_simlink_is_socket_name(const char *name)
{
  return name && strncmp(name, PORT_SIMLINK_SOCKET_PREFIX, k_socket_prefix_len) == 0;
}

bool port_simlink_is_name(const char *name)
{
  return name && (strncmp(name, PORT_SIMLINK_PREFIX, k_prefix_len) == 0 || port_simlink_is_socket_name(name));
}

const char *port_simlink_path(const char *name)
{
  if (port_simlink_is_socket_name(name)) {
    return name + k_socket_prefix_len;
  }
  return port_simlink_is_name(name) ? name + k_prefix_len : NULL;
}

port_status_t port_simlink_check_name(const char *name, char *why, size_t why_cap)
{
  if (why && why_cap > 0) {
    why[0] = '\0';
  }
  if (!port_simlink_is_name(name)) {
    if (why && why_cap > 0) {
      snprintf(why, why_cap, "not a simulation link name (sim:PATH or simsock:PATH)");
    }
    return PORT_ERR_ARG;
  }
  const char *path = port_simlink_path(name);
  const size_t n = strlen(path);
  if (n == 0) {
    if (why && why_cap > 0) {
      const bool sock = port_simlink_is_socket_name(name);
      snprintf(why, why_cap, "'%s' needs a socket path (%sPATH, the PATH of jaco-hostsim --link sim:PATH)",
               sock ? PORT_SIMLINK_SOCKET_PREFIX : PORT_SIMLINK_PREFIX,
               sock ? PORT_SIMLINK_SOCKET_PREFIX : PORT_SIMLINK_PREFIX);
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

/* Passes the ring's fd with the hello and waits for the simulator's 'R'. */
static port_status_t hand_over_ring(port_serial_t *s, int fd, port_simring **ring)
{
  port_simring *r = NULL;
  const int mfd = port_simring_create(&r);
  if (mfd < 0) {
    s->last_errno = errno;
    return PORT_ERR_OPEN;
  }
  char hello[8];
  memcpy(hello, PORT_SIMRING_MAGIC, sizeof hello);
  struct iovec iov = {hello, sizeof hello};
  union {
    struct cmsghdr h;
    char b[CMSG_SPACE(sizeof(int))];
  } ctl;
  memset(&ctl, 0, sizeof ctl);
  struct msghdr m;
  memset(&m, 0, sizeof m);
  m.msg_iov = &iov;
  m.msg_iovlen = 1;
  m.msg_control = ctl.b;
  m.msg_controllen = sizeof ctl.b;
  struct cmsghdr *c = CMSG_FIRSTHDR(&m);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof(int));
  memcpy(CMSG_DATA(c), &mfd, sizeof mfd);
  ssize_t w;
  do {
    w = sendmsg(fd, &m, MSG_NOSIGNAL);
  } while (w < 0 && errno == EINTR);
  const int send_errno = errno;
  close(mfd); /* the simulator holds its own copy, the mapping stays */
  port_status_t st = PORT_OK;
  if (w != (ssize_t)sizeof hello) {
    /* A simulator that closed the link at once (it has another master)
     * reads as a refusal, however early it closed. */
    s->last_errno = w < 0 ? (send_errno == EPIPE ? ECONNRESET : send_errno) : EIO;
    st = PORT_ERR_OPEN;
  } else {
    const int64_t until = port_simring_now_ns() + PORT_SIMLINK_HELLO_TIMEOUT_NS;
    for (;;) {
      const int64_t left = until - port_simring_now_ns();
      if (left <= 0) {
        s->last_errno = ETIMEDOUT;
        st = PORT_ERR_OPEN;
        break;
      }
      struct pollfd p = {fd, POLLIN, 0};
      struct timespec ts = {(time_t)(left / 1000000000), (long)(left % 1000000000)};
      const int pr = ppoll(&p, 1, &ts, NULL);
      if (pr < 0 && errno == EINTR) {
        continue;
      }
      if (pr <= 0) {
        s->last_errno = pr < 0 ? errno : ETIMEDOUT;
        st = PORT_ERR_OPEN;
        break;
      }
      char ack = 0;
      const ssize_t rd = read(fd, &ack, 1);
      if (rd < 0 && (errno == EINTR || errno == EAGAIN)) {
        continue;
      }
      if (rd != 1 || ack != 'R') {
        /* Closed at once: the simulator has another master, or refused the
         * region. */
        s->last_errno = (rd < 0) ? errno : ECONNRESET;
        st = PORT_ERR_OPEN;
      }
      break;
    }
  }
  if (st != PORT_OK) {
    port_simring_detach(r, PORT_SIMRING_TO_SIM);
    return st;
  }
  *ring = r;
  return PORT_OK;
}

port_status_t port_simlink_open(port_serial_t *s, const char *name, port_simring **ring)
{
  if (!s || !ring) {
    return PORT_ERR_ARG;
  }
  *ring = NULL;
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
  const char *path = port_simlink_path(name);
  memcpy(sa.sun_path, path, strlen(path) + 1u);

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
  if (!port_simlink_is_socket_name(name)) {
    const port_status_t st = hand_over_ring(s, fd, ring);
    if (st != PORT_OK) {
      close(fd);
      return st;
    }
  }
  s->fd = fd;
  return PORT_OK;
}

port_status_t port_simlink_flush_input(port_serial_t *s, port_simring *ring)
{
  if (!s || s->fd < 0) {
    return PORT_ERR_ARG;
  }
  if (ring) {
    uint8_t sink[512];
    while (port_simring_get(ring, PORT_SIMRING_TO_MASTER, sink, sizeof sink) > 0) {
    }
    return PORT_OK;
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

/* The ring's peer check, made only when a wait ran out: the simulator never
 * writes to the socket after its 'R', so anything readable there is its end
 * of stream (or a reset): it is gone, and the ring is marked so, so that every
 * later read and write says PORT_ERR_CLOSED at once (as a pty's EIO does)
 * instead of waiting out its deadline first. */
static bool simulator_gone(port_serial_t *s, port_simring *ring)
{
  struct pollfd p = {s->fd, POLLIN, 0};
  const struct timespec zero = {0, 0};
  if (ppoll(&p, 1, &zero, NULL) <= 0) {
    return false;
  }
  uint8_t b;
  const ssize_t r = read(s->fd, &b, 1);
  if (r == 0 || (r < 0 && errno != EAGAIN && errno != EINTR)) {
    s->last_errno = r == 0 ? ECONNRESET : errno;
    port_simring_mark_writer_gone(ring, PORT_SIMRING_TO_MASTER);
    return true;
  }
  return false;
}

port_status_t port_simlink_ring_write_until(port_serial_t *s, port_simring *ring, const uint8_t *buf, size_t n,
                                            int64_t deadline_ns, size_t *written)
{
  size_t done = 0;
  if (written) {
    *written = 0;
  }
  if (!s || !ring || s->fd < 0 || (!buf && n > 0)) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  if (port_simring_writer_closed(ring, PORT_SIMRING_TO_MASTER)) {
    /* The simulator closed its end: nobody reads what would be written. */
    s->last_errno = EPIPE;
    s->counters.io_errors++;
    st = PORT_ERR_CLOSED;
  }
  while (st == PORT_OK && done < n) {
    const size_t w = port_simring_put(ring, PORT_SIMRING_TO_SIM, buf + done, n - done);
    if (w > 0) {
      done += w;
      s->counters.writes++;
      continue;
    }
    if (!port_simring_wait_room(ring, PORT_SIMRING_TO_SIM, deadline_ns)) {
      if (simulator_gone(s, ring)) {
        s->counters.io_errors++;
        st = PORT_ERR_CLOSED;
      } else {
        s->counters.write_timeouts++;
        st = PORT_ERR_TIMEOUT;
      }
    }
  }
  s->counters.bytes_tx += done;
  if (written) {
    *written = done;
  }
  return st;
}

port_status_t port_simlink_ring_read_until(port_serial_t *s, port_simring *ring, uint8_t *buf, size_t cap,
                                           size_t min, int64_t deadline_ns, int64_t spin_ns, size_t *got)
{
  size_t done = 0;
  if (got) {
    *got = 0;
  }
  if (!s || !ring || s->fd < 0 || !buf || cap == 0 || min > cap) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  for (;;) {
    const size_t r = port_simring_get(ring, PORT_SIMRING_TO_MASTER, buf + done, cap - done);
    if (r > 0) {
      done += r;
      s->counters.reads++;
    }
    if (done >= min || done == cap) {
      break;
    }
    const int64_t now = port_simring_now_ns();
    const port_simring_wait_t w = port_simring_wait(ring, PORT_SIMRING_TO_MASTER, now + spin_ns, deadline_ns);
    if (w == PORT_SIMRING_READY) {
      continue;
    }
    /* A read that only looked (its deadline already past: the bus master's
     * drain) does not ask the socket; one that waited in vain does. */
    if (w == PORT_SIMRING_CLOSED || (deadline_ns > now && simulator_gone(s, ring))) {
      if (w == PORT_SIMRING_CLOSED) {
        s->last_errno = ECONNRESET;
      }
      s->counters.io_errors++;
      st = PORT_ERR_CLOSED;
    } else {
      s->counters.read_timeouts++;
      st = PORT_ERR_TIMEOUT;
    }
    break;
  }
  s->counters.bytes_rx += done;
  if (got) {
    *got = done;
  }
  return st;
}

void port_simlink_close(port_serial_t *s, port_simring *ring)
{
  if (ring) {
    port_simring_detach(ring, PORT_SIMRING_TO_SIM);
  }
  if (s) {
    port_serial_close(s);
  }
}
