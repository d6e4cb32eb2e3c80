/* Interrupt masking and ordering for the generic Cortex-M port (private).
 * One core: the rings between thread mode and an interrupt need only the
 * compiler not to reorder the data past the index that publishes it, and a
 * short masked section where both sides touch the same register. */
#ifndef JACO_PORT_CORTEX_M_IRQ_H
#define JACO_PORT_CORTEX_M_IRQ_H

#include <stdint.h>

/* Masks every configurable interrupt and returns the previous PRIMASK. */
static inline uint32_t port_irq_save(void)
{
  uint32_t primask;
  __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  return primask;
}

static inline void port_irq_restore(uint32_t primask)
{
  __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
}

/* Keeps the compiler from moving memory accesses across it. */
static inline void port_compiler_fence(void) { __asm__ volatile("" ::: "memory"); }

#endif
