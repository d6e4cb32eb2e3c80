/*
 * Golden set of the model self-test: the same deterministic states run through the fixed,
 * float and double builds, every output printed as hex words of its bit pattern. Built for
 * the Cortex-M self-test (qemu) and for the host; tests/cross diffs the two outputs, which
 * must be identical (integer fixed point, float32 with contraction off, IEEE double).
 */
#ifndef JACO_MODEL_GOLDEN_H
#define JACO_MODEL_GOLDEN_H

#include <stdint.h>

#define JCM_GOLDEN_STATES 48

typedef void (*jcm_golden_emit_fn)(void *ctx, const char *line);

/* Emits one line per state and build ("x 3 0012abcd ..."), then "end <lines>".
   Returns the number of lines emitted. */
int jcm_golden_run(jcm_golden_emit_fn emit, void *ctx);

#endif
