/* The operator bus in the run (fw_operator.h). */
#include "fw_operator.h"

#include <inttypes.h>
#include <string.h>

#include "jaco/port/clock.h"
#include "jaco/port/status.h"
#include "jaco/port/stop.h"

/* Frames taken out of the port's ring per step: the pendant sends 4 frames per 10 ms,
 * so even a 100 ms gap between two steps (a start-up exchange that waited its whole
 * timeout) is drained in one step. */
#define FW_OP_RX_BATCH 64u

void fw_operator_init(fw_operator *o, const jc_op_cfg *cfg, bool require_enable, bool rearm,
                      double status_rate_hz, double enable_timeout_s, int64_t period_ns, port_opbus *bus,
                      const char *interface)
{
  memset(o, 0, sizeof *o);
  o->cfg = *cfg;
  o->require_enable = require_enable;
  o->rearm = rearm;
  o->status_period_ns = (int64_t)(1e9 / status_rate_hz + 0.5);
  o->enable_timeout_ns = (int64_t)(enable_timeout_s * 1e9 + 0.5);
  o->period_ns = period_ns;
  o->bus = bus;
  o->interface = interface;
  o->bus_state = PORT_CAN_ACTIVE;
  o->last_reason = JC_REASON_NONE;
  jc_op_init(&o->op, cfg);
}

static void send(fw_operator *o, const jc_can_frame *f)
{
  port_can_frame p;
  p.id = f->id;
  p.len = f->len;
  memcpy(p.data, f->data, sizeof p.data);
  p.t_ns = 0;
  (void)port_opbus_send(o->bus, &p); /* a full ring is counted by the port */
}

static void frames_in(fw_operator *o, int64_t now_ns)
{
  /* The bus state first: after a bus-off the machine ignores what it is handed, and after
   * the recovery the frames read since count at once. */
  int64_t changed = 0;
  port_can_state bs = port_opbus_state(o->bus, &changed);
  if (bs != o->bus_state) {
    o->bus_state = bs;
    jc_op_bus(&o->op, (jc_op_bus_state)bs, changed != 0 ? changed : now_ns);
  }
  port_can_frame in[FW_OP_RX_BATCH];
  size_t n;
  /* At most the port's whole ring per step (256 frames): a flood cannot hold the cycle. */
  unsigned batches = 0;
  do {
    n = port_opbus_receive(o->bus, in, FW_OP_RX_BATCH);
    for (size_t i = 0; i < n; i++) {
      jc_can_frame f;
      f.id = in[i].id;
      f.len = in[i].len > 8u ? 8u : in[i].len;
      memcpy(f.data, in[i].data, sizeof f.data);
      jc_op_frame(&o->op, &f, in[i].t_ns);
    }
  } while (n == FW_OP_RX_BATCH && ++batches < 4u);
  jc_op_update(&o->op, now_ns);
}

static uint8_t flags_of(const fw_operator *o, const jc_runtime *rt)
{
  uint8_t fl = 0u;
  if (jc_op_permit(&o->op)) fl |= JC_OP_CTRL_PERMIT;
  if (rt->seq.torque_mask != 0u) fl |= JC_OP_CTRL_TORQUE;
  if (o->op.state == JC_OP_STATE_LATCHED) fl |= JC_OP_CTRL_ESTOP_LATCHED;
  if (o->bus_state == PORT_CAN_PASSIVE || o->bus_state == PORT_CAN_WARNING) fl |= JC_OP_CTRL_BUS_PASSIVE;
  return fl;
}

static uint8_t nmt_of(const fw_operator *o, const jc_runtime *rt)
{
  const jc_state s = jc_runtime_state(rt);
  if (s == JC_STATE_FAULT || o->op.state == JC_OP_STATE_LATCHED) return JC_OP_NMT_STOPPED;
  if (s == JC_STATE_RUNNING && (jc_op_permit(&o->op) || !o->require_enable)) return JC_OP_NMT_OPERATIONAL;
  return JC_OP_NMT_PRE_OPERATIONAL;
}

/* Supervisor transitions since the last step: an emergency frame for every fault, every
 * operator stop, and CANopen's "error reset" (code 0) on a re-arm. */
static void emcy_out(fw_operator *o, const jc_runtime *rt)
{
  const jc_supervisor *sv = jc_runtime_supervisor(rt);
  if (sv->n_transitions - o->transitions_seen > JC_TRANSITION_LOG_LEN) {
    o->transitions_seen = sv->n_transitions - JC_TRANSITION_LOG_LEN;
  }
  for (; o->transitions_seen < sv->n_transitions; o->transitions_seen++) {
    jc_transition t;
    if (!jc_supervisor_transition(sv, o->transitions_seen, &t)) continue;
    const jc_reason r = (jc_reason)t.reason;
    const bool op_stop = r >= JC_REASON_OP_ENABLE_RELEASED && r <= JC_REASON_OP_NOT_ENABLED && r != JC_REASON_OP_REARMED;
    const bool fault = t.to == JC_STATE_FAULT && t.from != JC_STATE_FAULT;
    if (!op_stop && !fault && r != JC_REASON_OP_REARMED) continue;
    /* An operator stop is logged twice on the way to SAFE before torque mode (e.g.
     * TORQUE_ENTRY -> STOPPING -> SAFE): one emergency per cause. */
    if (op_stop && t.from == JC_STATE_STOPPING) continue;
    jc_can_frame f;
    jc_op_encode_emcy(&f, o->cfg.controller_node, r == JC_REASON_OP_REARMED ? JC_REASON_NONE : r,
                      t.joint < 6u ? (uint8_t)(t.joint + 1u) : 0u, t.to, o->emcy_counter++);
    send(o, &f);
  }
}

static void status_out(fw_operator *o, const jc_runtime *rt, int64_t now_ns)
{
  jc_op_ctrl_status s;
  s.state = (uint8_t)jc_runtime_state(rt);
  s.fault = (uint8_t)((unsigned)jc_runtime_fault(rt) & 0xFFu);
  s.op_state = (uint8_t)o->op.state;
  s.op_reason = (uint8_t)((unsigned)o->last_reason & 0xFFu);
  s.flags = flags_of(o, rt);
  const uint8_t fj = jc_runtime_fault_joint(rt);
  s.fault_joint = fj < 6u ? (uint8_t)(fj + 1u) : 0u;
  const bool changed = !o->have_sent_status || memcmp(&s, &o->last_status, sizeof s) != 0;
  const bool due = now_ns >= o->next_status_ns;
  if (!changed && !due) return;
  jc_can_frame f;
  jc_op_encode_ctrl_status(&f, o->cfg.controller_node, &s, o->status_counter++);
  send(o, &f);
  o->last_status = s;
  o->have_sent_status = true;
  if (!due) return;
  o->next_status_ns = now_ns + o->status_period_ns;
  jc_op_encode_heartbeat(&f, o->cfg.controller_node, nmt_of(o, rt));
  send(o, &f);
  const jc_cycle_record *rec = jc_runtime_last_record(rt);
  jc_can_frame j[3];
  jc_op_encode_joints(j, o->cfg.controller_node, rec->q_rad, rec->tau_meas_Nm);
  for (int i = 0; i < 3; i++) send(o, &j[i]);
}

/* The machine's state into the runtime's records, and the controller's frames out. */
static void publish(fw_operator *o, jc_runtime *rt, int64_t now_ns)
{
  jc_runtime_set_operator(rt, (uint8_t)o->op.state, flags_of(o, rt), (uint16_t)o->last_reason);
  emcy_out(o, rt);
  status_out(o, rt, now_ns);
}

jc_reason fw_operator_step(fw_operator *o, jc_runtime *rt, int64_t now_ns)
{
  o->step_t_ns[o->n_steps % FW_OP_STEP_HISTORY] = now_ns;
  o->n_steps++;
  frames_in(o, now_ns);
  jc_reason why = jc_op_take_stop(&o->op);
  /* When the cause happened: the machine keeps it with the withdrawal and the latch. */
  int64_t ev = o->op.pending_t_ns;
  if (o->require_enable) {
    if (why == JC_REASON_NONE && !jc_op_permit(&o->op) && !rt->seq.stop_requested &&
        rt->seq.phase != JC_PHASE_RELEASED) {
      /* Not permitted and nothing asked for the stop yet (a start-up begun without the
       * wait): the last reason the machine gave, or "not enabled". */
      why = o->op.reason != JC_REASON_NONE ? o->op.reason : JC_REASON_OP_NOT_ENABLED;
      ev = now_ns;
    }
  } else {
    /* Only the e-stop stops; the enabling device and the pendant's health are shown. */
    why = JC_REASON_NONE;
    if (o->op.state == JC_OP_STATE_LATCHED && !o->latched_seen) {
      o->latched_seen = true;
      why = JC_REASON_OP_ESTOP;
      ev = o->op.latched_t_ns;
    }
    if (o->op.state != JC_OP_STATE_LATCHED) o->latched_seen = false;
  }
  /* A withdrawal while the runtime is already stopping (a signal, a fault, an earlier
   * withdrawal) changes nothing: not counted, no reaction measured. */
  const jc_state st = jc_runtime_state(rt);
  if (why != JC_REASON_NONE && (rt->seq.stop_requested || st == JC_STATE_STOPPING || st == JC_STATE_SAFE ||
                                st == JC_STATE_FAULT)) {
    why = JC_REASON_NONE;
  }
  if (why != JC_REASON_NONE) {
    o->stops++;
    o->last_reason = why;
    /* Steps begun after the event, this one included: 1 = the first step that could. */
    uint32_t cycles = 0;
    const uint32_t n = o->n_steps < FW_OP_STEP_HISTORY ? o->n_steps : FW_OP_STEP_HISTORY;
    for (uint32_t k = 0; k < n; k++) {
      if (o->step_t_ns[(o->n_steps - 1u - k) % FW_OP_STEP_HISTORY] >= ev) cycles++;
    }
    if (cycles == n && n == FW_OP_STEP_HISTORY) cycles = UINT32_MAX; /* older than the history */
    o->last_cycles = cycles;
    o->last_ns = now_ns - ev;
    if (cycles > o->worst_cycles) o->worst_cycles = cycles;
    if (o->last_ns > o->worst_ns) o->worst_ns = o->last_ns;
  }
  /* The stop's own transition is logged by the runtime in this step: its emergency frame
   * goes out with the next step's. */
  publish(o, rt, now_ns);
  return why;
}

bool fw_operator_wait(fw_operator *o, jc_runtime *rt, bool first, bool *timed_out)
{
  *timed_out = false;
  if (!first && !o->rearm) return false;
  if (!first) {
    /* Between the cycles: the cycle thread may print here. */
    port_status_print("jaco-fw: operator stop (%s) done: waiting for %s\n", jc_reason_name(o->last_reason),
                      o->require_enable ? "release, then enable" : "the e-stop released");
  }
  const int64_t t0 = port_clock_now_ns();
  int64_t slot = t0;
  for (;;) {
    const int64_t now = port_clock_now_ns();
    frames_in(o, now);
    publish(o, rt, now);
    /* Nothing runs while waiting: a withdrawal now is not a stop to act on. */
    (void)jc_op_take_stop(&o->op);
    if (o->op.state != JC_OP_STATE_LATCHED) o->latched_seen = false;
    const bool ok = o->require_enable ? jc_op_permit(&o->op) : o->op.state != JC_OP_STATE_LATCHED;
    if (ok) {
      o->waits++;
      return true;
    }
    if (port_stop_requested()) return false;
    if (o->enable_timeout_ns > 0 && now - t0 >= o->enable_timeout_ns) {
      *timed_out = true;
      return false;
    }
    slot += o->period_ns;
    if (slot < now) slot = now;
    (void)port_clock_sleep_until_ns(slot);
  }
}

void fw_operator_close(fw_operator *o)
{
  if (!o->bus) {
    return;
  }
  /* Read before the close: the counters live in the port's object. The close still
   * sends what the cycle queued last, so its frames count as sent but not here. */
  o->final = port_opbus_counters_get(o->bus);
  port_opbus_close(o->bus);
  o->bus = NULL;
}

void fw_operator_print_summary(const fw_operator *o, FILE *out)
{
  const jc_op_counters *c = &o->op.counters;
  const port_opbus_counters pc = o->bus ? port_opbus_counters_get(o->bus) : o->final;
  fprintf(out, "operator               %s, pendant node %u: %s, last stop %s\n", o->interface,
          (unsigned)o->cfg.pendant_node, jc_op_state_name(o->op.state), jc_reason_name(o->last_reason));
  fprintf(out, "operator frames        %u in (%u ignored), crc errors %u, counter errors %u, frame errors %u, "
               "timeouts %u, bus-off %u\n",
          (unsigned)c->frames, (unsigned)c->ignored, (unsigned)c->crc_errors, (unsigned)c->counter_errors,
          (unsigned)c->frame_errors, (unsigned)c->timeouts, (unsigned)c->bus_off);
  fprintf(out, "operator bus           rx %" PRIu64 " (dropped %" PRIu64 "), tx %" PRIu64 " (dropped %" PRIu64
               ", errors %" PRIu64 "), error frames %" PRIu64 "\n",
          pc.rx_frames, pc.rx_dropped, pc.tx_frames, pc.tx_dropped, pc.tx_errors, pc.error_frames);
  if (o->stops == 0u) {
    fprintf(out, "operator stops         0, re-arms %u\n", (unsigned)(o->waits > 0u ? o->waits - 1u : 0u));
    return;
  }
  fprintf(out, "operator stops         %u, re-arms %u; reaction (steps begun after the event, the stop's own "
               "included): worst %u (%.3f ms), last %s %u (%.3f ms)\n",
          (unsigned)o->stops, (unsigned)(o->waits > 0u ? o->waits - 1u : 0u), (unsigned)o->worst_cycles,
          (double)o->worst_ns / 1e6, jc_reason_name(o->last_reason), (unsigned)o->last_cycles,
          (double)o->last_ns / 1e6);
}
