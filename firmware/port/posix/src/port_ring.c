/* The SPSC ring (see jaco/port/posix/ring.h): C11 atomics only. */
#include "jaco/port/posix/ring.h"

#include <string.h>

static bool is_pow2(size_t n)
{
  return n >= 2u && (n & (n - 1u)) == 0u;
}

port_status_t port_ring_init(port_ring_t *r, void *buf, size_t record_size, size_t capacity)
{
  if (!r || !buf || record_size == 0 || !is_pow2(capacity)) {
    return PORT_ERR_ARG;
  }
  r->slots = (uint8_t *)buf;
  r->record_size = record_size;
  r->capacity = capacity;
  atomic_init(&r->head, 0);
  atomic_init(&r->tail, 0);
  atomic_init(&r->pushed, 0);
  atomic_init(&r->dropped, 0);
  return PORT_OK;
}

bool port_ring_push(port_ring_t *r, const void *rec)
{
  size_t head = atomic_load_explicit(&r->head, memory_order_relaxed);
  size_t tail = atomic_load_explicit(&r->tail, memory_order_acquire);
  if (head - tail >= r->capacity) {
    atomic_fetch_add_explicit(&r->dropped, 1, memory_order_relaxed);
    return false;
  }
  memcpy(r->slots + (head & (r->capacity - 1u)) * r->record_size, rec, r->record_size);
  /* Release: the consumer sees the record bytes before the new head. */
  atomic_store_explicit(&r->head, head + 1u, memory_order_release);
  atomic_fetch_add_explicit(&r->pushed, 1, memory_order_relaxed);
  return true;
}

bool port_ring_pop(port_ring_t *r, void *rec)
{
  size_t tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
  size_t head = atomic_load_explicit(&r->head, memory_order_acquire);
  if (head == tail) {
    return false;
  }
  memcpy(rec, r->slots + (tail & (r->capacity - 1u)) * r->record_size, r->record_size);
  /* Release: the producer reuses the slot only after the copy is done. */
  atomic_store_explicit(&r->tail, tail + 1u, memory_order_release);
  return true;
}

uint64_t port_ring_dropped(const port_ring_t *r)
{
  return atomic_load_explicit(&((port_ring_t *)r)->dropped, memory_order_relaxed);
}
