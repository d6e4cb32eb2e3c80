/* LD_PRELOAD probe for the real-time rule: counts, on the thread named
 * "jaco-fw-cycle" (jaco-fw names its cycle thread so from the end of start-up
 * to the end of the stop), every call to the allocator, to pthread locks and
 * waits, and to blocking or stdio calls; and, separately, the calls the cycle
 * is allowed: read/write (bus), ppoll (bus deadline), clock_nanosleep (period),
 * and on the simulation link's shared-memory ring (jaco/port/posix/simring.h)
 * its bus wait: a futex call on one of the ring's control words (recognised by
 * the ring's magic at the start of the word's page and the word's offset) and
 * the sched_yield of its bounded spin. A futex call anywhere else (a lock's
 * word, a condition variable's) and any other syscall() are counted as
 * forbidden; so is every pthread lock call whether it contends or not.
 * clock_gettime calls are counted too: over the ring they are the sign that
 * the probe saw the cycle thread (its bus I/O makes no read/write calls).
 * Reads and writes on an AF_CAN socket (the operator bus) count as forbidden.
 * Writes "name count" lines to $JACO_RT_PROBE_OUT at exit.
 * Test-only code: never linked into the product. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <malloc.h>
#include <poll.h>
#include <pthread.h>
#include <semaphore.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "jaco/port/posix/simring.h"

extern void *__libc_malloc(size_t);
extern void __libc_free(void *);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);

enum {
  C_MALLOC, C_CALLOC, C_REALLOC, C_FREE, C_MEMALIGN,
  C_MUTEX_LOCK, C_MUTEX_TRYLOCK, C_COND_WAIT, C_SEM_WAIT,
  C_OPEN, C_CLOSE, C_STDIO, C_SLEEP_OTHER, C_POLL_OTHER, C_SOCKET_IO,
  C_FUTEX_OTHER, C_SYSCALL_OTHER, C_CAN_IO,
  C_BUS_READ, C_BUS_WRITE, C_BUS_PPOLL, C_PERIOD_SLEEP, C_BUS_FUTEX, C_BUS_YIELD, C_CLOCK,
  C_N
};
static const char *const k_names[C_N] = {
  "malloc", "calloc", "realloc", "free", "memalign",
  "pthread_mutex_lock", "pthread_mutex_trylock", "pthread_cond_wait", "sem_wait",
  "open", "close", "stdio", "sleep_other", "poll_other", "socket_io",
  "futex_other", "syscall_other", "can_io",
  "bus_read", "bus_write", "bus_ppoll", "period_sleep", "bus_futex", "bus_yield", "clock"};
static _Atomic unsigned long g_count[C_N];

static int on_cycle_thread(void)
{
  char name[17] = {0};
  if (prctl(PR_GET_NAME, name, 0, 0, 0) != 0) {
    return 0;
  }
  return strcmp(name, "jaco-fw-cycle") == 0;
}

static void count(int which)
{
  if (on_cycle_thread()) {
    atomic_fetch_add(&g_count[which], 1);
  }
}

/* dlsym returns an object pointer; copy it into the function pointer (ISO C
 * has no cast between the two). */
#define REAL(ret, name, args) \
  static ret(*real_##name) args; \
  if (!real_##name) { \
    void *sym_ = dlsym(RTLD_NEXT, #name); \
    memcpy(&real_##name, &sym_, sizeof sym_); \
  }

/* ---- allocator (glibc's own entry points: no dlsym recursion) ---- */
void *malloc(size_t n) { count(C_MALLOC); return __libc_malloc(n); }
void *calloc(size_t a, size_t b) { count(C_CALLOC); return __libc_calloc(a, b); }
void *realloc(void *p, size_t n) { count(C_REALLOC); return __libc_realloc(p, n); }
void free(void *p) { if (p) count(C_FREE); __libc_free(p); }
void *memalign(size_t a, size_t n) { count(C_MEMALIGN); return __libc_memalign(a, n); }
void *aligned_alloc(size_t a, size_t n) { count(C_MEMALIGN); return __libc_memalign(a, n); }
int posix_memalign(void **out, size_t a, size_t n)
{
  count(C_MEMALIGN);
  void *p = __libc_memalign(a, n);
  if (!p) return 12; /* ENOMEM */
  *out = p;
  return 0;
}

/* ---- locks and waits ---- */
int pthread_mutex_lock(pthread_mutex_t *m) { count(C_MUTEX_LOCK); REAL(int, pthread_mutex_lock, (pthread_mutex_t *)); return real_pthread_mutex_lock(m); }
int pthread_mutex_trylock(pthread_mutex_t *m) { count(C_MUTEX_TRYLOCK); REAL(int, pthread_mutex_trylock, (pthread_mutex_t *)); return real_pthread_mutex_trylock(m); }
int pthread_cond_wait(pthread_cond_t *c, pthread_mutex_t *m) { count(C_COND_WAIT); REAL(int, pthread_cond_wait, (pthread_cond_t *, pthread_mutex_t *)); return real_pthread_cond_wait(c, m); }
int sem_wait(sem_t *s) { count(C_SEM_WAIT); REAL(int, sem_wait, (sem_t *)); return real_sem_wait(s); }

/* ---- files and stdio ---- */
int open(const char *p, int f, ...)
{
  va_list ap; va_start(ap, f); mode_t m = (mode_t)va_arg(ap, int); va_end(ap);
  count(C_OPEN); REAL(int, open, (const char *, int, ...)); return real_open(p, f, m);
}
int open64(const char *p, int f, ...)
{
  va_list ap; va_start(ap, f); mode_t m = (mode_t)va_arg(ap, int); va_end(ap);
  count(C_OPEN); REAL(int, open64, (const char *, int, ...)); return real_open64(p, f, m);
}
int openat(int d, const char *p, int f, ...)
{
  va_list ap; va_start(ap, f); mode_t m = (mode_t)va_arg(ap, int); va_end(ap);
  count(C_OPEN); REAL(int, openat, (int, const char *, int, ...)); return real_openat(d, p, f, m);
}
FILE *fopen(const char *p, const char *m) { count(C_OPEN); REAL(FILE *, fopen, (const char *, const char *)); return real_fopen(p, m); }
FILE *fopen64(const char *p, const char *m) { count(C_OPEN); REAL(FILE *, fopen64, (const char *, const char *)); return real_fopen64(p, m); }
int close(int fd) { count(C_CLOSE); REAL(int, close, (int)); return real_close(fd); }
int fclose(FILE *f) { count(C_CLOSE); REAL(int, fclose, (FILE *)); return real_fclose(f); }
int vfprintf(FILE *f, const char *fmt, va_list ap) { count(C_STDIO); REAL(int, vfprintf, (FILE *, const char *, va_list)); return real_vfprintf(f, fmt, ap); }
int fprintf(FILE *f, const char *fmt, ...) { va_list ap; va_start(ap, fmt); int r = vfprintf(f, fmt, ap); va_end(ap); return r; }
int vprintf(const char *fmt, va_list ap) { return vfprintf(stdout, fmt, ap); }
int printf(const char *fmt, ...) { va_list ap; va_start(ap, fmt); int r = vfprintf(stdout, fmt, ap); va_end(ap); return r; }
int puts(const char *s) { count(C_STDIO); REAL(int, puts, (const char *)); return real_puts(s); }
int fputs(const char *s, FILE *f) { count(C_STDIO); REAL(int, fputs, (const char *, FILE *)); return real_fputs(s, f); }
int fputc(int c, FILE *f) { count(C_STDIO); REAL(int, fputc, (int, FILE *)); return real_fputc(c, f); }
int putchar(int c) { count(C_STDIO); REAL(int, putchar, (int)); return real_putchar(c); }
size_t fwrite(const void *p, size_t s, size_t n, FILE *f) { count(C_STDIO); REAL(size_t, fwrite, (const void *, size_t, size_t, FILE *)); return real_fwrite(p, s, n, f); }
int fflush(FILE *f) { count(C_STDIO); REAL(int, fflush, (FILE *)); return real_fflush(f); }
int fsync(int fd) { count(C_STDIO); REAL(int, fsync, (int)); return real_fsync(fd); }

/* ---- sleeping and polling ---- */
int nanosleep(const struct timespec *a, struct timespec *b) { count(C_SLEEP_OTHER); REAL(int, nanosleep, (const struct timespec *, struct timespec *)); return real_nanosleep(a, b); }
int usleep(useconds_t u) { count(C_SLEEP_OTHER); REAL(int, usleep, (useconds_t)); return real_usleep(u); }
unsigned sleep(unsigned s) { count(C_SLEEP_OTHER); REAL(unsigned, sleep, (unsigned)); return real_sleep(s); }
int clock_nanosleep(clockid_t c, int f, const struct timespec *a, struct timespec *b)
{
  count(C_PERIOD_SLEEP); REAL(int, clock_nanosleep, (clockid_t, int, const struct timespec *, struct timespec *));
  return real_clock_nanosleep(c, f, a, b);
}
int poll(struct pollfd *p, nfds_t n, int t) { count(C_POLL_OTHER); REAL(int, poll, (struct pollfd *, nfds_t, int)); return real_poll(p, n, t); }
int select(int n, fd_set *r, fd_set *w, fd_set *e, struct timeval *t) { count(C_POLL_OTHER); REAL(int, select, (int, fd_set *, fd_set *, fd_set *, struct timeval *)); return real_select(n, r, w, e, t); }
int ppoll(struct pollfd *p, nfds_t n, const struct timespec *t, const sigset_t *s)
{
  count(C_BUS_PPOLL); REAL(int, ppoll, (struct pollfd *, nfds_t, const struct timespec *, const sigset_t *));
  return real_ppoll(p, n, t, s);
}

/* ---- I/O ---- */
/* The operator bus's CAN socket is the port thread's alone: any I/O on an AF_CAN
 * socket from the cycle thread is counted as forbidden (can_io), not as bus I/O. */
static int is_can_socket(int fd)
{
  struct sockaddr_storage sa;
  socklen_t len = sizeof sa;
  if (getsockname(fd, (struct sockaddr *)&sa, &len) != 0) {
    return 0;
  }
  return sa.ss_family == 29; /* AF_CAN */
}
static void count_io(int fd, int which)
{
  if (on_cycle_thread()) {
    atomic_fetch_add(&g_count[is_can_socket(fd) ? C_CAN_IO : which], 1);
  }
}
ssize_t read(int fd, void *b, size_t n) { count_io(fd, C_BUS_READ); REAL(ssize_t, read, (int, void *, size_t)); return real_read(fd, b, n); }
ssize_t write(int fd, const void *b, size_t n) { count_io(fd, C_BUS_WRITE); REAL(ssize_t, write, (int, const void *, size_t)); return real_write(fd, b, n); }
ssize_t send(int s, const void *b, size_t n, int f) { count(C_SOCKET_IO); REAL(ssize_t, send, (int, const void *, size_t, int)); return real_send(s, b, n, f); }
ssize_t recv(int s, void *b, size_t n, int f) { count(C_SOCKET_IO); REAL(ssize_t, recv, (int, void *, size_t, int)); return real_recv(s, b, n, f); }

/* ---- the simulation link's ring: futex words and the spin's yield ---- */

/* True when a is one of the ring's control words: the page it is in starts
 * with the ring's magic and a sits at a head, tail, sleeping or closed word
 * (PORT_SIMRING_HEAD_OFFSET(dir) + 64 k, k < 4). */
static int is_ring_word(const void *a)
{
  const uintptr_t u = (uintptr_t)a;
  const uintptr_t page = u & ~(uintptr_t)4095u;
  if (memcmp((const void *)page, PORT_SIMRING_MAGIC, 8) != 0) {
    return 0;
  }
  const uintptr_t off = u - page;
  for (unsigned dir = 0; dir < 2u; dir++) {
    const uintptr_t h = PORT_SIMRING_HEAD_OFFSET(dir);
    if (off >= h && off < h + 256u && (off - h) % 64u == 0u) {
      return 1;
    }
  }
  return 0;
}

long syscall(long n, ...)
{
  va_list ap;
  va_start(ap, n);
  long a[6];
  for (int i = 0; i < 6; i++) {
    a[i] = va_arg(ap, long);
  }
  va_end(ap);
  if (n == SYS_futex) {
    count(is_ring_word((const void *)a[0]) ? C_BUS_FUTEX : C_FUTEX_OTHER);
  } else {
    count(C_SYSCALL_OTHER);
  }
  REAL(long, syscall, (long, ...));
  return real_syscall(n, a[0], a[1], a[2], a[3], a[4], a[5]);
}

int sched_yield(void) { count(C_BUS_YIELD); REAL(int, sched_yield, (void)); return real_sched_yield(); }
int clock_gettime(clockid_t c, struct timespec *ts) { count(C_CLOCK); REAL(int, clock_gettime, (clockid_t, struct timespec *)); return real_clock_gettime(c, ts); }

__attribute__((destructor)) static void report(void)
{
  const char *path = getenv("JACO_RT_PROBE_OUT");
  if (!path) {
    return;
  }
  REAL(int, open, (const char *, int, ...));
  REAL(ssize_t, write, (int, const void *, size_t));
  REAL(int, close, (int));
  int fd = real_open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    return;
  }
  char line[96];
  for (int i = 0; i < C_N; i++) {
    int n = snprintf(line, sizeof line, "%s %lu\n", k_names[i], atomic_load(&g_count[i]));
    if (n > 0) {
      (void)real_write(fd, line, (size_t)n);
    }
  }
  real_close(fd);
}
