#define _GNU_SOURCE
#include "jaco/port/posix/serial.h"
#include "port_serial_termios2.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/serial.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "jaco/port/clock.h"

/* Unix98 pty slaves (/dev/pts/N) use majors 136..143 (Documentation/admin-guide/devices.txt). */
static bool is_pty_slave(int fd)
{
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) {
    return false;
  }
  unsigned maj = major(st.st_rdev);
  return maj >= 136u && maj <= 143u;
}

static speed_t standard_speed(uint32_t baud)
{
  switch (baud) {
  case 9600: return B9600;
  case 19200: return B19200;
  case 38400: return B38400;
  case 57600: return B57600;
  case 115200: return B115200;
  case 230400: return B230400;
  case 460800: return B460800;
  case 500000: return B500000;
  case 576000: return B576000;
  case 921600: return B921600;
  case 1000000: return B1000000;
  case 1152000: return B1152000;
  case 1500000: return B1500000;
  case 2000000: return B2000000;
  case 2500000: return B2500000;
  case 3000000: return B3000000;
  case 3500000: return B3500000;
  case 4000000: return B4000000;
  default: return 0;
  }
}

/* sysfs latency_timer of an FTDI adapter behind fd, -1 if there is none. */
static int read_latency_timer(int fd)
{
  char link[64], target[256];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  ssize_t n = readlink(link, target, sizeof target - 1);
  if (n <= 0) {
    return -1;
  }
  target[n] = '\0';
  const char *base = strrchr(target, '/');
  base = base ? base + 1 : target;
  char path[320];
  snprintf(path, sizeof path, "/sys/bus/usb-serial/devices/%s/latency_timer", base);
  FILE *f = fopen(path, "re");
  if (!f) {
    return -1;
  }
  int ms = -1;
  if (fscanf(f, "%d", &ms) != 1) {
    ms = -1;
  }
  fclose(f);
  return ms;
}

/* Arbitrary rate through BOTHER on an fd whose termios already carry the
 * nearest standard constant (if any); a pty may reject BOTHER, which is
 * harmless there (no wire), but on a real UART a rate it cannot make is
 * fatal. Fills baud_bother and baud_actual. */
static port_status_t apply_rate(port_serial_t *s, int fd, uint32_t baud, bool have_standard)
{
  s->info.baud_bother = false;
  s->info.baud_actual = 0;
  int e = port_termios2_set_baud(fd, baud);
  if (e == 0) {
    s->info.baud_bother = true;
  } else if (!s->info.is_pty && !have_standard) {
    s->last_errno = e;
    return PORT_ERR_BAUD;
  }
  uint32_t actual = 0;
  if (!s->info.is_pty && port_termios2_get_baud(fd, &actual) == 0) {
    s->info.baud_actual = actual;
    /* UART dividers round; more than 2 % off breaks 8N1 framing. */
    double ratio = (double)actual / (double)baud;
    if (actual != 0 && (ratio < 0.98 || ratio > 1.02)) {
      s->last_errno = EINVAL;
      return PORT_ERR_BAUD;
    }
  }
  return PORT_OK;
}

port_status_t port_serial_open(port_serial_t *s, const char *path, uint32_t baud)
{
  if (!s) {
    return PORT_ERR_ARG;
  }
  memset(s, 0, sizeof *s);
  s->fd = -1;
  s->info.latency_timer_ms = -1;
  if (!path || !path[0] || baud == 0) {
    return PORT_ERR_ARG;
  }
  int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    s->last_errno = errno;
    return PORT_ERR_OPEN;
  }
  if (!isatty(fd)) {
    s->last_errno = ENOTTY;
    close(fd);
    return PORT_ERR_NOT_TTY;
  }
  /* Exclusive: a second master on the same bus would interleave frames. */
  (void)ioctl(fd, TIOCEXCL);

  struct termios t;
  if (tcgetattr(fd, &t) != 0) {
    s->last_errno = errno;
    close(fd);
    return PORT_ERR_LINE_SETUP;
  }
  cfmakeraw(&t);
  t.c_cflag |= (tcflag_t)(CLOCAL | CREAD);
  t.c_cflag &= (tcflag_t) ~(CSTOPB | PARENB | CRTSCTS);
  t.c_iflag &= (tcflag_t) ~(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  s->info.is_pty = is_pty_slave(fd);
  speed_t std = standard_speed(baud);
  if (std != 0) {
    cfsetispeed(&t, std);
    cfsetospeed(&t, std);
  }
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    s->last_errno = errno;
    close(fd);
    return PORT_ERR_LINE_SETUP;
  }
  s->info.baud_standard = (std != 0);

  port_status_t rst = apply_rate(s, fd, baud, std != 0);
  if (rst != PORT_OK) {
    close(fd);
    return rst;
  }

  /* FTDI low latency: the driver then flushes its RX buffer every 1 ms. */
  struct serial_struct ss;
  if (ioctl(fd, TIOCGSERIAL, &ss) == 0) {
    ss.flags = (int)((unsigned)ss.flags | (unsigned)ASYNC_LOW_LATENCY);
    if (ioctl(fd, TIOCSSERIAL, &ss) == 0) {
      s->info.low_latency = true;
    } else {
      s->info.low_latency_errno = errno;
    }
  } else {
    s->info.low_latency_errno = errno;
  }
  s->info.latency_timer_ms = read_latency_timer(fd);

  (void)tcflush(fd, TCIOFLUSH);
  s->fd = fd;
  return PORT_OK;
}

void port_serial_close(port_serial_t *s)
{
  if (s && s->fd >= 0) {
    close(s->fd);
    s->fd = -1;
  }
}

port_status_t port_serial_set_baud(port_serial_t *s, uint32_t baud)
{
  if (!s || s->fd < 0 || baud == 0) {
    return PORT_ERR_ARG;
  }
  struct termios t;
  if (tcgetattr(s->fd, &t) != 0) {
    s->last_errno = errno;
    return PORT_ERR_LINE_SETUP;
  }
  speed_t std = standard_speed(baud);
  if (std != 0) {
    cfsetispeed(&t, std);
    cfsetospeed(&t, std);
  }
  if (tcsetattr(s->fd, TCSANOW, &t) != 0) {
    s->last_errno = errno;
    return PORT_ERR_LINE_SETUP;
  }
  s->info.baud_standard = (std != 0);
  port_status_t st = apply_rate(s, s->fd, baud, std != 0);
  if (st != PORT_OK) {
    return st;
  }
  /* Bytes received at the old rate are noise at the new one. */
  (void)tcflush(s->fd, TCIFLUSH);
  return PORT_OK;
}

port_status_t port_serial_flush_input(port_serial_t *s)
{
  if (!s || s->fd < 0) {
    return PORT_ERR_ARG;
  }
  if (tcflush(s->fd, TCIFLUSH) != 0) {
    s->last_errno = errno;
    return PORT_ERR_IO;
  }
  return PORT_OK;
}

/* Remaining time to an absolute deadline as a relative timespec (>= 0). */
static struct timespec remaining(int64_t deadline_ns)
{
  int64_t left = deadline_ns - port_clock_now_ns();
  if (left < 0) {
    left = 0;
  }
  struct timespec ts = {(time_t)(left / 1000000000LL), (long)(left % 1000000000LL)};
  return ts;
}

static port_status_t wait_fd(port_serial_t *s, short events, int64_t deadline_ns, bool *hup)
{
  for (;;) {
    struct pollfd p = {s->fd, events, 0};
    struct timespec ts = remaining(deadline_ns);
    int r = ppoll(&p, 1, &ts, NULL);
    if (r > 0) {
      if (hup) {
        *hup = (p.revents & POLLHUP) != 0;
      }
      /* Data first: bytes that arrived before a hang-up are still read. */
      if (p.revents & events) {
        return PORT_OK;
      }
      if (p.revents & POLLHUP) {
        return PORT_ERR_CLOSED;
      }
      s->last_errno = EIO;
      s->counters.io_errors++;
      return PORT_ERR_IO;
    }
    if (r == 0) {
      return PORT_ERR_TIMEOUT;
    }
    if (errno != EINTR) {
      s->last_errno = errno;
      s->counters.io_errors++;
      return PORT_ERR_IO;
    }
    if (port_clock_now_ns() >= deadline_ns) {
      return PORT_ERR_TIMEOUT;
    }
  }
}

port_status_t port_serial_write_until(port_serial_t *s, const uint8_t *buf, size_t n,
                                      int64_t deadline_ns, size_t *written)
{
  size_t done = 0;
  if (written) {
    *written = 0;
  }
  if (!s || s->fd < 0 || (!buf && n > 0)) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  while (done < n) {
    ssize_t w = write(s->fd, buf + done, n - done);
    if (w > 0) {
      done += (size_t)w;
      s->counters.writes++;
      continue;
    }
    if (w < 0 && errno == EINTR) {
      continue;
    }
    if (w < 0 && errno != EAGAIN) {
      /* EIO: a pty whose master closed; EPIPE: the simulation link's peer. */
      s->last_errno = errno;
      s->counters.io_errors++;
      st = (errno == EIO || errno == EPIPE) ? PORT_ERR_CLOSED : PORT_ERR_IO;
      break;
    }
    st = wait_fd(s, POLLOUT, deadline_ns, NULL);
    if (st != PORT_OK) {
      if (st == PORT_ERR_TIMEOUT) {
        s->counters.write_timeouts++;
      }
      break;
    }
  }
  s->counters.bytes_tx += done;
  if (written) {
    *written = done;
  }
  return st;
}

port_status_t port_serial_read_until(port_serial_t *s, uint8_t *buf, size_t cap, size_t min,
                                     int64_t deadline_ns, size_t *got)
{
  size_t done = 0;
  if (got) {
    *got = 0;
  }
  if (!s || s->fd < 0 || !buf || cap == 0 || min > cap) {
    return PORT_ERR_ARG;
  }
  port_status_t st = PORT_OK;
  bool hup = false;
  for (;;) {
    ssize_t r = read(s->fd, buf + done, cap - done);
    /* With VMIN = VTIME = 0 a read of nothing returns 0, not EAGAIN; after
     * poll reported a hang-up it means the other end is gone. */
    if (r == 0 && hup) {
      st = PORT_ERR_CLOSED;
      break;
    }
    if (r > 0) {
      done += (size_t)r;
      s->counters.reads++;
      if (done >= min || done == cap) {
        break;
      }
      continue;
    }
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r < 0 && errno != EAGAIN) {
      /* A pty whose master closed reads EIO, the simulation link's socket
       * ECONNRESET: the simulator went away. */
      s->last_errno = errno;
      s->counters.io_errors++;
      st = (errno == EIO || errno == ECONNRESET) ? PORT_ERR_CLOSED : PORT_ERR_IO;
      break;
    }
    if (done >= min) {
      break;
    }
    st = wait_fd(s, POLLIN, deadline_ns, &hup);
    if (st != PORT_OK) {
      break;
    }
  }
  if (st == PORT_ERR_TIMEOUT) {
    s->counters.read_timeouts++;
  }
  s->counters.bytes_rx += done;
  if (got) {
    *got = done;
  }
  return st;
}

void port_serial_describe(const port_serial_t *s, char *out, size_t cap)
{
  if (!s || !out || cap == 0) {
    return;
  }
  const port_serial_info_t *i = &s->info;
  char ll[96];
  if (i->low_latency) {
    snprintf(ll, sizeof ll, "low-latency on");
  } else {
    snprintf(ll, sizeof ll, "low-latency NOT set (%s)", strerror(i->low_latency_errno));
  }
  char lt[128] = "";
  if (i->latency_timer_ms >= 0) {
    snprintf(lt, sizeof lt, ", FTDI latency_timer %d ms%s", i->latency_timer_ms,
             i->latency_timer_ms > 1 ? " (WARNING: > 1 ms, install config/udev/99-jaco-ftdi.rules)" : "");
  }
  if (i->is_pty) {
    snprintf(out, cap, "pty (rate not applicable, %s), %s%s",
             i->baud_bother ? "BOTHER accepted" : "BOTHER rejected", ll, lt);
  } else {
    snprintf(out, cap, "UART %u bit/s via %s, %s%s", i->baud_actual,
             i->baud_bother ? "termios2/BOTHER" : "standard rate", ll, lt);
  }
}
