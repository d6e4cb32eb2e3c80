/* jaco-pendant's frames of one period, with the core's encoders (pendant.h). */
#include <string.h>

#include "pendant.h"

enum { K_SAFETY = 0, K_LIN = 1, K_ROT = 2 };

void pd_tx_init(pd_tx *t, uint8_t node)
{
  memset(t, 0, sizeof *t);
  t->node = node;
  t->nmt = JC_OP_NMT_OPERATIONAL;
  t->safety.enable = JC_OP_SWITCH_RELEASED;
}

static void corrupt_safety(pd_tx *t, jc_can_frame *f)
{
  if (t->bad_counter > 0u) {
    /* The previous frame's counter again: what a stuck sender would repeat. */
    t->bad_counter--;
    t->next_counter[K_SAFETY]--;
    jc_op_seal(f, (uint8_t)(t->next_counter[K_SAFETY] - 1u));
  }
  if (t->bad_crc > 0u) {
    t->bad_crc--;
    f->data[7] = (uint8_t)(f->data[7] ^ 0xA5u);
  }
  if (t->bad_dlc > 0u) {
    t->bad_dlc--;
    f->len = 7u;
  }
}

size_t pd_tx_period(pd_tx *t, jc_can_frame out[4])
{
  if (t->silent) return 0;
  jc_op_encode_heartbeat(&out[0], t->node, t->nmt);
  jc_op_encode_pendant_safety(&out[1], t->node, &t->safety, t->next_counter[K_SAFETY]++);
  corrupt_safety(t, &out[1]);
  jc_op_encode_pendant_axes(&out[2], t->node, false, t->axes, t->next_counter[K_LIN]++);
  jc_op_encode_pendant_axes(&out[3], t->node, true, t->axes, t->next_counter[K_ROT]++);
  return 4;
}
