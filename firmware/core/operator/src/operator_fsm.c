/* The enable / e-stop state machine (jaco/operator.h).
 *
 * Re-arming always needs the switch seen released after whatever withdrew the
 * permit, then enabled (IEC 60204-1 10.9: releasing or pressing through an enabling
 * device stops, and re-enabling alone does not restart; CiA 402 quick stop: stay
 * stopped until re-armed). The e-stop latches on its own: even a pendant that falls
 * silent while the e-stop is pressed leaves the machine LATCHED until a frame says
 * released. */
#include "jaco/operator.h"

/* Counted pendant identifiers: index into have_counter / last_counter. */
enum { K_SAFETY = 0, K_LIN = 1, K_ROT = 2 };

const char *jc_op_state_name(jc_op_state s)
{
  switch (s) {
    case JC_OP_STATE_OFF: return "OFF";
    case JC_OP_STATE_WAIT: return "WAIT";
    case JC_OP_STATE_DISARMED: return "DISARMED";
    case JC_OP_STATE_ARMED: return "ARMED";
    case JC_OP_STATE_ENABLED: return "ENABLED";
    case JC_OP_STATE_LATCHED: return "LATCHED";
  }
  return "?";
}

void jc_op_cfg_default(jc_op_cfg *c)
{
  c->controller_node = 0x01u;
  c->pendant_node = 0x10u;
  c->heartbeat_timeout_ns = 25000000;
  c->safety_timeout_ns = 25000000;
  c->input_max_age_ns = 50000000;
  c->max_counter_step = 1u;
}

const char *jc_op_cfg_check(const jc_op_cfg *c)
{
  if (c == NULL) return "cfg";
  if (c->controller_node < 1u || c->controller_node > JC_OP_NODE_MAX) return "controller_node";
  if (c->pendant_node < 1u || c->pendant_node > JC_OP_NODE_MAX) return "pendant_node";
  if (c->pendant_node == c->controller_node) return "pendant_node";
  /* 1 ms .. 10 s: below a millisecond no pendant's frames arrive in time; above 10 s a
   * silent pendant is not noticed while the arm moves. */
  if (c->heartbeat_timeout_ns < 1000000 || c->heartbeat_timeout_ns > 10000000000) return "heartbeat_timeout";
  if (c->safety_timeout_ns < 1000000 || c->safety_timeout_ns > 10000000000) return "safety_timeout";
  if (c->input_max_age_ns < 1000000 || c->input_max_age_ns > 10000000000) return "input_max_age";
  if (c->max_counter_step < 1u || c->max_counter_step > 127u) return "max_counter_step";
  return NULL;
}

void jc_op_init(jc_operator *op, const jc_op_cfg *cfg)
{
  jc_operator z = {0};
  *op = z;
  op->cfg = *cfg;
  op->state = JC_OP_STATE_WAIT;
  op->reason = JC_REASON_NONE;
  op->pending = JC_REASON_NONE;
  op->bus = JC_OP_BUS_ACTIVE;
  op->sw = JC_OP_SWITCH_RELEASED;
}

/* Leaves ENABLED (or any state) for `to`, recording why (and when its cause happened,
 * t_ns) if the permit is withdrawn. */
static void withdraw(jc_operator *op, jc_op_state to, jc_reason why, int64_t t_ns)
{
  if (op->state == JC_OP_STATE_ENABLED) {
    op->reason = why;
    op->pending = why;
    op->pending_t_ns = t_ns;
    op->counters.stops++;
  }
  if (to == JC_OP_STATE_LATCHED && op->state != JC_OP_STATE_LATCHED) op->latched_t_ns = t_ns;
  /* LATCHED is left only by an e-stop that reads released (handle_safety). */
  if (op->state != JC_OP_STATE_LATCHED || to == JC_OP_STATE_LATCHED) op->state = to;
}

/* Errors of a frame's integrity: the pendant must be re-armed (DISARMED, not WAIT:
 * it is alive, its frames are not to be trusted until released-then-enabled again).
 * A machine in WAIT stays there: a bad frame does not make a pendant alive. */
static void frame_error(jc_operator *op, jc_reason why, int64_t t_ns)
{
  if (why == JC_REASON_OP_CRC) op->counters.crc_errors++;
  else if (why == JC_REASON_OP_COUNTER) op->counters.counter_errors++;
  else op->counters.frame_errors++;
  withdraw(op, op->state == JC_OP_STATE_WAIT ? JC_OP_STATE_WAIT : JC_OP_STATE_DISARMED, why, t_ns);
}

/* False (and the error handled) if the frame's CRC or counter is bad. */
static bool check_sealed(jc_operator *op, const jc_can_frame *f, int k, int64_t t_ns)
{
  /* A frame whose length or CRC is bad has no counter to trust, and it took one of
   * the pendant's: the next good frame starts the count again (one error per fault). */
  if (f->len != 8u) {
    op->have_counter[k] = false;
    frame_error(op, JC_REASON_OP_FRAME, t_ns);
    return false;
  }
  if (jc_op_crc8(f->id, f->data, 7u) != f->data[7]) {
    op->have_counter[k] = false;
    frame_error(op, JC_REASON_OP_CRC, t_ns);
    return false;
  }
  uint8_t c = f->data[6];
  if (op->have_counter[k]) {
    uint8_t step = (uint8_t)(c - op->last_counter[k]);
    if (step == 0u || step > op->cfg.max_counter_step) {
      /* Resynchronise on it: one error per fault, not one per frame after it. */
      op->last_counter[k] = c;
      frame_error(op, JC_REASON_OP_COUNTER, t_ns);
      return false;
    }
  }
  op->have_counter[k] = true;
  op->last_counter[k] = c;
  return true;
}

static bool pendant_alive(const jc_operator *op)
{
  return op->have_hb && op->have_safety && op->pendant_nmt == JC_OP_NMT_OPERATIONAL && op->bus != JC_OP_BUS_OFF;
}

static void handle_safety(jc_operator *op, const jc_can_frame *f, int64_t t_ns)
{
  if (!check_sealed(op, f, K_SAFETY, t_ns)) return;
  uint8_t sw = f->data[0], es = f->data[1];
  if (sw > JC_OP_SWITCH_PANIC || es > 1u) {
    frame_error(op, JC_REASON_OP_FRAME, t_ns);
    return;
  }
  op->have_safety = true;
  op->safety_t_ns = t_ns;
  op->sw = sw;
  op->estop = es != 0u;
  op->buttons = (uint16_t)(f->data[2] | (uint16_t)(f->data[3] << 8));
  if (op->estop) {
    withdraw(op, JC_OP_STATE_LATCHED, JC_REASON_OP_ESTOP, t_ns);
    return;
  }
  if (!pendant_alive(op)) {
    /* An e-stop read released unlatches, but a pendant without a heartbeat (or
     * on a bus that is off) is not alive yet: WAIT, never DISARMED. */
    if (op->state == JC_OP_STATE_LATCHED) op->state = JC_OP_STATE_WAIT;
    return;
  }
  if (op->state == JC_OP_STATE_LATCHED) op->state = JC_OP_STATE_DISARMED;
  switch (op->state) {
    case JC_OP_STATE_WAIT:
    case JC_OP_STATE_DISARMED:
      /* This very frame may already show the switch released. */
      op->state = sw == JC_OP_SWITCH_RELEASED ? JC_OP_STATE_ARMED : JC_OP_STATE_DISARMED;
      break;
    case JC_OP_STATE_ARMED:
      /* Pressed through to panic from released: the way back from position 3 to 2
       * must not enable (IEC 60947-5-8), so released has to be seen again. */
      if (sw == JC_OP_SWITCH_ENABLED) op->state = JC_OP_STATE_ENABLED;
      else if (sw == JC_OP_SWITCH_PANIC) op->state = JC_OP_STATE_DISARMED;
      break;
    case JC_OP_STATE_ENABLED:
      if (sw == JC_OP_SWITCH_RELEASED) withdraw(op, JC_OP_STATE_ARMED, JC_REASON_OP_ENABLE_RELEASED, t_ns);
      else if (sw == JC_OP_SWITCH_PANIC) withdraw(op, JC_OP_STATE_DISARMED, JC_REASON_OP_PANIC, t_ns);
      break;
    default:
      break;
  }
}

static void handle_axes(jc_operator *op, const jc_can_frame *f, int64_t t_ns, bool rotation)
{
  int k = rotation ? K_ROT : K_LIN;
  if (!check_sealed(op, f, k, t_ns)) return;
  int16_t v[3];
  for (int i = 0; i < 3; i++) {
    v[i] = (int16_t)(uint16_t)(f->data[2 * i] | (uint16_t)(f->data[2 * i + 1] << 8));
    if (v[i] > JC_OP_AXIS_MAX || v[i] < -JC_OP_AXIS_MAX) {
      frame_error(op, JC_REASON_OP_FRAME, t_ns);
      return;
    }
  }
  for (int i = 0; i < 3; i++) op->axes[(rotation ? 3 : 0) + i] = v[i];
  op->axes_t_ns[rotation ? 1 : 0] = t_ns;
  op->have_axes[rotation ? 1 : 0] = true;
}

void jc_op_frame(jc_operator *op, const jc_can_frame *f, int64_t t_ns)
{
  op->counters.frames++;
  /* A controller that is bus-off receives nothing: frames handed in now were read
   * before it, and the pendant must be heard again after the recovery. */
  if (op->bus == JC_OP_BUS_OFF) {
    op->counters.ignored++;
    return;
  }
  const uint32_t p = op->cfg.pendant_node;
  if (f->id == JC_OP_ID_HEARTBEAT + p) {
    if (f->len != 1u) {
      frame_error(op, JC_REASON_OP_FRAME, t_ns);
      return;
    }
    op->have_hb = true;
    op->hb_t_ns = t_ns;
    op->pendant_nmt = f->data[0];
    if (op->pendant_nmt != JC_OP_NMT_OPERATIONAL) {
      /* A pendant that rebooted or stopped: its counters start again. */
      op->have_counter[K_SAFETY] = op->have_counter[K_LIN] = op->have_counter[K_ROT] = false;
      withdraw(op, JC_OP_STATE_WAIT, JC_REASON_OP_PENDANT_STATE, t_ns);
    }
  } else if (f->id == JC_OP_ID_PDO1 + p) {
    handle_safety(op, f, t_ns);
  } else if (f->id == JC_OP_ID_PDO2 + p) {
    handle_axes(op, f, t_ns, false);
  } else if (f->id == JC_OP_ID_PDO3 + p) {
    handle_axes(op, f, t_ns, true);
  } else {
    op->counters.ignored++;
  }
}

void jc_op_bus(jc_operator *op, jc_op_bus_state s, int64_t t_ns)
{
  if (s == op->bus) return;
  op->bus = s;
  if (s == JC_OP_BUS_OFF) {
    op->counters.bus_off++;
    /* Nothing heard while off the bus counts: wait for fresh frames after recovery. */
    op->have_hb = op->have_safety = false;
    op->have_counter[K_SAFETY] = op->have_counter[K_LIN] = op->have_counter[K_ROT] = false;
    withdraw(op, JC_OP_STATE_WAIT, JC_REASON_OP_BUS_OFF, t_ns);
  }
}

void jc_op_update(jc_operator *op, int64_t now_ns)
{
  if (op->have_hb && now_ns - op->hb_t_ns > op->cfg.heartbeat_timeout_ns) {
    op->have_hb = false;
    op->counters.timeouts++;
    op->have_counter[K_SAFETY] = op->have_counter[K_LIN] = op->have_counter[K_ROT] = false;
    withdraw(op, JC_OP_STATE_WAIT, JC_REASON_OP_HEARTBEAT_TIMEOUT, op->hb_t_ns + op->cfg.heartbeat_timeout_ns);
  }
  if (op->have_safety && now_ns - op->safety_t_ns > op->cfg.safety_timeout_ns) {
    op->have_safety = false;
    op->counters.timeouts++;
    /* The pendant went on counting while its frames were lost: take its next
     * counter as the new start (the re-arm is what guards the restart). */
    op->have_counter[K_SAFETY] = false;
    withdraw(op, JC_OP_STATE_WAIT, JC_REASON_OP_SAFETY_TIMEOUT, op->safety_t_ns + op->cfg.safety_timeout_ns);
  }
}

bool jc_op_permit(const jc_operator *op) { return op->state == JC_OP_STATE_ENABLED; }

jc_reason jc_op_take_stop(jc_operator *op)
{
  jc_reason r = op->pending;
  op->pending = JC_REASON_NONE;
  return r;
}

void jc_op_input_at(const jc_operator *op, int64_t now_ns, jc_op_input *out)
{
  out->buttons = op->buttons;
  if (!op->have_axes[0] || !op->have_axes[1]) {
    out->age_ns = INT64_MAX;
  } else {
    int64_t oldest = op->axes_t_ns[0] < op->axes_t_ns[1] ? op->axes_t_ns[0] : op->axes_t_ns[1];
    out->age_ns = now_ns - oldest;
  }
  out->fresh = out->age_ns <= op->cfg.input_max_age_ns;
  for (int i = 0; i < 6; i++) out->axes[i] = out->fresh ? op->axes[i] : (int16_t)0;
}
