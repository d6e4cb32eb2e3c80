/* Flight recorder: the last JC_RECORDER_LEN cycle records. */
#include <string.h>

#include "jaco/safety.h"

void jc_recorder_init(jc_recorder *r) { memset(r, 0, sizeof(*r)); }

void jc_recorder_push(jc_recorder *r, const jc_cycle_record *rec) {
  r->ring[r->n_pushed % JC_RECORDER_LEN] = *rec;
  r->n_pushed++;
}

size_t jc_recorder_count(const jc_recorder *r) {
  return r->n_pushed < JC_RECORDER_LEN ? (size_t)r->n_pushed : (size_t)JC_RECORDER_LEN;
}

const jc_cycle_record *jc_recorder_at(const jc_recorder *r, size_t i) {
  size_t n = jc_recorder_count(r);
  if (i >= n) return NULL;
  /* Oldest held record has absolute index n_pushed - n. */
  uint64_t abs_idx = r->n_pushed - (uint64_t)n + (uint64_t)i;
  return &r->ring[abs_idx % JC_RECORDER_LEN];
}
