/* The simulation link's shared-memory rings: two SPSC byte rings in one memfd
 * region, a bounded spin then a futex sleep up to a deadline. */
#define _GNU_SOURCE
#include "jaco/port/posix/simring.h"

#include <errno.h>
#include <sched.h>
#include <linux/futex.h>
#include <stdatomic.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

/* One ring's control words, each on its own cache line: the producer writes
 * head and closed, the consumer tail and sleeping. */
typedef struct {
  _Alignas(64) _Atomic uint32_t head;
  _Alignas(64) _Atomic uint32_t tail;
  _Alignas(64) _Atomic uint32_t sleeping;
  _Alignas(64) _Atomic uint32_t closed;
} ring_ctl;

struct port_simring {
  char magic[8];
  uint32_t version;
  uint32_t ring_bytes;
  _Alignas(128) ring_ctl ctl[2];
};

_Static_assert(sizeof(ring_ctl) == 256u, "one ring's control words take 256 bytes");
_Static_assert(offsetof(struct port_simring, ctl) + offsetof(ring_ctl, head) == PORT_SIMRING_HEAD_OFFSET(0),
               "head offset of ring 0");
_Static_assert(offsetof(struct port_simring, ctl) + sizeof(ring_ctl) + offsetof(ring_ctl, head) ==
                   PORT_SIMRING_HEAD_OFFSET(1),
               "head offset of ring 1");
_Static_assert(sizeof(struct port_simring) <= 4096u, "every futex word in the first page");
_Static_assert((PORT_SIMRING_BYTES & (PORT_SIMRING_BYTES - 1u)) == 0u, "ring size a power of two");

static uint8_t *ring_data(port_simring *r, int dir)
{
  return (uint8_t *)r + 4096u + (size_t)dir * PORT_SIMRING_BYTES;
}

int64_t port_simring_now_ns(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (int64_t)ts.tv_sec * 1000000000 + (int64_t)ts.tv_nsec;
}

/* A process-shared futex (no FUTEX_PRIVATE_FLAG: the word is in memory two
 * processes map). FUTEX_WAIT_BITSET takes an absolute CLOCK_MONOTONIC time. */
static void futex_wait_until(_Atomic uint32_t *w, uint32_t seen, int64_t deadline_ns)
{
  struct timespec ts;
  ts.tv_sec = (time_t)(deadline_ns / 1000000000);
  ts.tv_nsec = (long)(deadline_ns % 1000000000);
  (void)syscall(SYS_futex, (uint32_t *)w, FUTEX_WAIT_BITSET, seen, &ts, NULL, FUTEX_BITSET_MATCH_ANY);
}

static void futex_wake_all(_Atomic uint32_t *w)
{
  (void)syscall(SYS_futex, (uint32_t *)w, FUTEX_WAKE, 0x7fffffff, NULL, NULL, 0);
}

static void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  __asm__ __volatile__("yield");
#endif
}

int port_simring_create(port_simring **out)
{
  if (!out) {
    errno = EINVAL;
    return -1;
  }
  *out = NULL;
  const int fd = (int)syscall(SYS_memfd_create, "jaco-simlink", MFD_CLOEXEC);
  if (fd < 0) {
    return -1;
  }
  if (ftruncate(fd, (off_t)PORT_SIMRING_REGION_BYTES) != 0) {
    const int e = errno;
    close(fd);
    errno = e;
    return -1;
  }
  void *m = mmap(NULL, PORT_SIMRING_REGION_BYTES, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (m == MAP_FAILED) {
    const int e = errno;
    close(fd);
    errno = e;
    return -1;
  }
  /* A fresh memfd reads zero: every counter and flag starts at 0. */
  port_simring *r = (port_simring *)m;
  r->version = PORT_SIMRING_VERSION;
  r->ring_bytes = PORT_SIMRING_BYTES;
  memcpy(r->magic, PORT_SIMRING_MAGIC, sizeof r->magic);
  atomic_thread_fence(memory_order_seq_cst);
  *out = r;
  return fd;
}

port_simring *port_simring_attach(int fd)
{
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0 || st.st_size != (off_t)PORT_SIMRING_REGION_BYTES) {
    errno = EINVAL;
    return NULL;
  }
  void *m = mmap(NULL, PORT_SIMRING_REGION_BYTES, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (m == MAP_FAILED) {
    return NULL;
  }
  port_simring *r = (port_simring *)m;
  if (memcmp(r->magic, PORT_SIMRING_MAGIC, sizeof r->magic) != 0 || r->version != PORT_SIMRING_VERSION ||
      r->ring_bytes != PORT_SIMRING_BYTES) {
    munmap(m, PORT_SIMRING_REGION_BYTES);
    errno = EINVAL;
    return NULL;
  }
  return r;
}

void port_simring_detach(port_simring *r, int dir_written)
{
  if (!r) {
    return;
  }
  ring_ctl *c = &r->ctl[dir_written & 1];
  atomic_store(&c->closed, 1u);
  /* The head moves by 0 but the word is woken: a reader asleep on it sees
   * the closed word on its way out. */
  futex_wake_all(&c->head);
  munmap(r, PORT_SIMRING_REGION_BYTES);
}

size_t port_simring_readable(const port_simring *r, int dir)
{
  const ring_ctl *c = &r->ctl[dir & 1];
  const uint32_t h = atomic_load_explicit(&c->head, memory_order_acquire);
  const uint32_t t = atomic_load_explicit(&c->tail, memory_order_relaxed);
  return (size_t)(uint32_t)(h - t);
}

void port_simring_mark_writer_gone(port_simring *r, int dir)
{
  atomic_store(&r->ctl[dir & 1].closed, 1u);
}

bool port_simring_writer_closed(const port_simring *r, int dir)
{
  return atomic_load(&r->ctl[dir & 1].closed) != 0u;
}

size_t port_simring_get(port_simring *r, int dir, uint8_t *buf, size_t cap)
{
  ring_ctl *c = &r->ctl[dir & 1];
  const uint32_t h = atomic_load_explicit(&c->head, memory_order_acquire);
  const uint32_t t = atomic_load_explicit(&c->tail, memory_order_relaxed);
  size_t n = (size_t)(uint32_t)(h - t);
  if (n > cap) {
    n = cap;
  }
  const uint8_t *d = ring_data(r, dir & 1);
  const size_t at = (size_t)(t & (PORT_SIMRING_BYTES - 1u));
  const size_t first = n < PORT_SIMRING_BYTES - at ? n : PORT_SIMRING_BYTES - at;
  memcpy(buf, d + at, first);
  memcpy(buf + first, d, n - first);
  atomic_store_explicit(&c->tail, t + (uint32_t)n, memory_order_release);
  return n;
}

size_t port_simring_put(port_simring *r, int dir, const uint8_t *buf, size_t n)
{
  ring_ctl *c = &r->ctl[dir & 1];
  const uint32_t h = atomic_load_explicit(&c->head, memory_order_relaxed);
  const uint32_t t = atomic_load_explicit(&c->tail, memory_order_acquire);
  const size_t room = PORT_SIMRING_BYTES - (size_t)(uint32_t)(h - t);
  if (n > room) {
    n = room;
  }
  if (n == 0) {
    return 0;
  }
  uint8_t *d = ring_data(r, dir & 1);
  const size_t at = (size_t)(h & (PORT_SIMRING_BYTES - 1u));
  const size_t first = n < PORT_SIMRING_BYTES - at ? n : PORT_SIMRING_BYTES - at;
  memcpy(d + at, buf, first);
  memcpy(d, buf + first, n - first);
  atomic_store_explicit(&c->head, h + (uint32_t)n, memory_order_release);
  /* Pairs with the reader's fence between announcing its sleep and looking
   * at the head once more: either it sees the new head, or this sees it sleep. */
  atomic_thread_fence(memory_order_seq_cst);
  if (atomic_load_explicit(&c->sleeping, memory_order_relaxed) != 0u) {
    futex_wake_all(&c->head);
  }
  return n;
}

port_simring_wait_t port_simring_wait(port_simring *r, int dir, int64_t spin_until_ns, int64_t deadline_ns)
{
  ring_ctl *c = &r->ctl[dir & 1];
  const uint32_t t = atomic_load_explicit(&c->tail, memory_order_relaxed);
  if (spin_until_ns > deadline_ns) {
    spin_until_ns = deadline_ns;
  }
  /* The spin: reads of a shared line only; every 8 turns (well under a
   * microsecond) a clock read and a sched_yield. The yield matters: when the
   * scheduler put both ends on one core, a pure spin would burn its whole time
   * slice while the other end, the one that has to write, waits for that core
   * (measured: the rate falls to a sixth); with it the writer runs at once.
   * With a core each it is a system call that returns at once (every 8 turns
   * measured a little faster than every 64 with one core free, the same with
   * two). */
  for (unsigned k = 0;; k++) {
    if (atomic_load_explicit(&c->head, memory_order_acquire) != t) {
      return PORT_SIMRING_READY;
    }
    if ((k & 7u) == 0u) {
      if (port_simring_now_ns() >= spin_until_ns) {
        break;
      }
      if (k > 0u) {
        (void)sched_yield();
      }
    }
    cpu_relax();
  }
  for (;;) {
    if (atomic_load(&c->closed) != 0u) {
      return atomic_load_explicit(&c->head, memory_order_acquire) != t ? PORT_SIMRING_READY : PORT_SIMRING_CLOSED;
    }
    if (port_simring_now_ns() >= deadline_ns) {
      return atomic_load_explicit(&c->head, memory_order_acquire) != t ? PORT_SIMRING_READY : PORT_SIMRING_TIMEOUT;
    }
    atomic_store_explicit(&c->sleeping, 1u, memory_order_relaxed);
    atomic_thread_fence(memory_order_seq_cst);
    const uint32_t h = atomic_load_explicit(&c->head, memory_order_acquire);
    if (h == t && atomic_load(&c->closed) == 0u) {
      futex_wait_until(&c->head, h, deadline_ns);
    }
    atomic_store_explicit(&c->sleeping, 0u, memory_order_relaxed);
    if (atomic_load_explicit(&c->head, memory_order_acquire) != t) {
      return PORT_SIMRING_READY;
    }
  }
}

bool port_simring_wait_room(port_simring *r, int dir, int64_t deadline_ns)
{
  ring_ctl *c = &r->ctl[dir & 1];
  for (;;) {
    const uint32_t h = atomic_load_explicit(&c->head, memory_order_relaxed);
    const uint32_t t = atomic_load_explicit(&c->tail, memory_order_acquire);
    if ((uint32_t)(h - t) < PORT_SIMRING_BYTES) {
      return true;
    }
    const int64_t now = port_simring_now_ns();
    if (now >= deadline_ns) {
      return false;
    }
    /* The reader does not wake writers (a full ring means a stuck
     * simulator): sleep in slices of 200 us on the tail word. */
    const int64_t slice = now + 200000;
    futex_wait_until(&c->tail, t, slice < deadline_ns ? slice : deadline_ns);
  }
}
