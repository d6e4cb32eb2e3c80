/* Linux port, private: the lock-free ring behind port_telem (jaco/port/telem.h).
 *
 * A single-producer single-consumer ring of fixed-size records in a buffer the
 * caller provides: the cycle copies one record in and never waits; if the
 * ring is full the record is dropped and counted. Code that should run on
 * every port uses the contract's port_telem_*; this header is for the Linux
 * port itself and for its tests.
 */
#ifndef JACO_PORT_POSIX_RING_H
#define JACO_PORT_POSIX_RING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "jaco/port/status.h"

/* The same lock-free atomics seen from C and from C++ (tests): identical size
 * and alignment on GCC and Clang. */
#ifdef __cplusplus
#include <atomic>
#define PORT_ATOMIC(T) std::atomic<T>
extern "C" {
#else
#include <stdatomic.h>
#define PORT_ATOMIC(T) _Atomic T
#endif

typedef struct {
  uint8_t *slots;          /* capacity * record_size bytes */
  size_t record_size;
  size_t capacity;         /* power of two */
  PORT_ATOMIC(size_t) head;     /* next slot to write; written by the producer only */
  PORT_ATOMIC(size_t) tail;     /* next slot to read; written by the consumer only */
  PORT_ATOMIC(uint64_t) pushed;
  PORT_ATOMIC(uint64_t) dropped;
} port_ring_t;

/* buf must hold capacity * record_size bytes; capacity a power of two >= 2. */
port_status_t port_ring_init(port_ring_t *r, void *buf, size_t record_size, size_t capacity);

/* Producer: copies one record in. False (and dropped += 1) if full. Wait-free. */
bool port_ring_push(port_ring_t *r, const void *rec);

/* Consumer: copies the oldest record out. False if empty. Wait-free. */
bool port_ring_pop(port_ring_t *r, void *rec);

/* Records dropped so far (either thread). */
uint64_t port_ring_dropped(const port_ring_t *r);

#ifdef __cplusplus
}
#endif
#endif
