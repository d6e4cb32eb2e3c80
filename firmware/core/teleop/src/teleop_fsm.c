/* Teleoperation: the mode machine of Fig 6.4 and the button counters that drive it. */
#include "teleop_internal.h"

static bool motion_mode(jc_tp_mode m) {
  return m == JC_TP_MODE_FREE || m == JC_TP_MODE_TRANSLATION || m == JC_TP_MODE_ROTATION;
}

jc_tp_mode jc_tp_fsm(jc_tp_mode mode, jc_tp_mode *before, unsigned button) {
  if (button > 1u) return mode;
  if (mode == JC_TP_MODE_FINGERS) {
    /* Either button: back to the motion mode the hand was entered from, not the next one. */
    const jc_tp_mode back = (before != NULL && motion_mode(*before)) ? *before : JC_TP_MODE_FREE;
    return back;
  }
  if (!motion_mode(mode)) return JC_TP_MODE_FREE;
  if (button == 0u) {
    if (before != NULL) *before = mode;
    return JC_TP_MODE_FINGERS;
  }
  switch (mode) {
    case JC_TP_MODE_FREE: return JC_TP_MODE_TRANSLATION;
    case JC_TP_MODE_TRANSLATION: return JC_TP_MODE_ROTATION;
    default: return JC_TP_MODE_FREE;
  }
}

void jc_tp_apply_presses(jc_tp *tp, const jc_tp_input *in) {
  if (in == NULL || !in->connected) {
    /* Whatever comes back (the same device or another) starts with a baseline. */
    tp->presses_valid = false;
    return;
  }
  if (!tp->presses_valid) {
    for (unsigned b = 0; b < JC_TP_NBUTTONS; ++b) tp->presses_seen[b] = in->presses[b];
    tp->presses_valid = true;
    return;
  }
  /* Two counters keep no order between the buttons: button 1's presses go first. Two
   * presses inside one period do not come from a hand, so the order rarely matters. */
  for (unsigned b = 0; b < JC_TP_NBUTTONS; ++b) {
    const uint32_t n = in->presses[b] - tp->presses_seen[b]; /* wraps */
    tp->presses_seen[b] = in->presses[b];
    if (n > JC_TP_PRESS_CAP) continue; /* a new device's counter: a baseline only */
    for (uint32_t k = 0; k < n; ++k) {
      const jc_tp_mode next = jc_tp_fsm(tp->mode, &tp->mode_before_fingers, b);
      if (next != tp->mode) ++tp->n_transitions;
      tp->mode = next;
    }
  }
}
