/* Supervisor state machine: the legal transitions and their log. */
#include <string.h>

#include "jaco/safety.h"

void jc_supervisor_init(jc_supervisor *sv) {
  memset(sv, 0, sizeof(*sv));
  sv->state = JC_STATE_INIT;
  sv->fault = JC_REASON_NONE;
  sv->fault_joint = 0xFFu;
}

/* Row = from, bit = to. FAULT is reachable from everywhere; SAFE only through
 * a stop (or before anything was switched). SAFE leads only back to INIT: the
 * operator's re-arm (jc_runtime_rearm), which starts a whole new start-up. */
#define B(s) (1u << (s))
static const uint16_t k_legal[8] = {
    [JC_STATE_INIT] = B(JC_STATE_DISCOVERY) | B(JC_STATE_SAFE) | B(JC_STATE_FAULT),
    [JC_STATE_DISCOVERY] = B(JC_STATE_POSITION_HOLD) | B(JC_STATE_SAFE) | B(JC_STATE_FAULT),
    [JC_STATE_POSITION_HOLD] = B(JC_STATE_TORQUE_ENTRY) | B(JC_STATE_SAFE) | B(JC_STATE_FAULT),
    [JC_STATE_TORQUE_ENTRY] = B(JC_STATE_RUNNING) | B(JC_STATE_STOPPING) | B(JC_STATE_FAULT),
    [JC_STATE_RUNNING] = B(JC_STATE_STOPPING) | B(JC_STATE_FAULT),
    [JC_STATE_STOPPING] = B(JC_STATE_SAFE) | B(JC_STATE_FAULT),
    [JC_STATE_SAFE] = B(JC_STATE_INIT),
    /* FAULT -> FAULT logs the stop's progress; the first reason stays. */
    [JC_STATE_FAULT] = B(JC_STATE_FAULT),
};
#undef B

bool jc_supervisor_goto(jc_supervisor *sv, jc_state to, jc_reason reason, uint8_t joint,
                        uint64_t cycle) {
  if ((unsigned)sv->state > (unsigned)JC_STATE_FAULT || (unsigned)to > (unsigned)JC_STATE_FAULT ||
      (k_legal[sv->state] & (1u << to)) == 0u) {
    sv->rejected_transitions++;
    return false;
  }
  jc_transition *t = &sv->log[sv->n_transitions % JC_TRANSITION_LOG_LEN];
  t->cycle = cycle;
  t->from = (uint8_t)sv->state;
  t->to = (uint8_t)to;
  t->reason = (uint16_t)reason;
  t->joint = joint;
  sv->n_transitions++;
  if (to == JC_STATE_FAULT && sv->fault == JC_REASON_NONE) {
    sv->fault = reason;
    sv->fault_joint = joint;
  }
  sv->state = to;
  return true;
}

bool jc_supervisor_transition(const jc_supervisor *sv, uint32_t idx, jc_transition *out) {
  if (idx >= sv->n_transitions) return false;
  if (sv->n_transitions - idx > JC_TRANSITION_LOG_LEN) return false; /* overwritten */
  *out = sv->log[idx % JC_TRANSITION_LOG_LEN];
  return true;
}
