/* The controller's frames as jaco-pendant reads them (pendant.h). */
#include <stdio.h>
#include <string.h>

#include "pendant.h"

static bool sealed_ok(const jc_can_frame *f)
{
  return f->len == 8u && jc_op_crc8(f->id, f->data, 7u) == f->data[7];
}

pd_rx_kind pd_rx_decode(uint8_t controller_node, const jc_can_frame *f, pd_rx_msg *out)
{
  memset(out, 0, sizeof *out);
  if (f->id == JC_OP_ID_PDO1 + controller_node) {
    if (!sealed_ok(f)) return PD_RX_BAD;
    out->status.state = f->data[0];
    out->status.fault = f->data[1];
    out->status.op_state = f->data[2];
    out->status.op_reason = f->data[3];
    out->status.flags = f->data[4];
    out->status.fault_joint = f->data[5];
    out->counter = f->data[6];
    return PD_RX_STATUS;
  }
  if (f->id == JC_OP_ID_EMCY + controller_node) {
    if (!sealed_ok(f)) return PD_RX_BAD;
    out->emcy_code = (uint16_t)(f->data[0] | (f->data[1] << 8));
    out->emcy_reason = f->data[3];
    out->emcy_joint = f->data[4];
    out->emcy_state = f->data[5];
    out->counter = f->data[6];
    return PD_RX_EMCY;
  }
  if (f->id == JC_OP_ID_HEARTBEAT + controller_node) {
    if (f->len != 1u) return PD_RX_BAD;
    out->nmt = f->data[0];
    return PD_RX_HEARTBEAT;
  }
  return PD_RX_OTHER;
}

void pd_status_text(const jc_op_ctrl_status *s, char *buf, size_t n)
{
  int k = snprintf(buf, n, "state=%s op=%s reason=%s fault=%s flags=0x%02X", jc_state_name((jc_state)s->state),
                   jc_op_state_name((jc_op_state)s->op_state), jc_reason_name((jc_reason)s->op_reason),
                   jc_reason_name((jc_reason)s->fault), (unsigned)s->flags);
  if (s->fault_joint != 0u && k > 0 && (size_t)k < n) {
    snprintf(buf + k, n - (size_t)k, " joint=%u", (unsigned)s->fault_joint);
  }
}
